"""Delay differential equations by the method of steps.

On each interval ``[k h, (k + 1) h]`` the delayed states ``x(t - h)`` are known from the previous
interval's dense output (the constant history before ``t = 0``), so the equation is an ordinary
one, integrated by ``DOP853`` at ``rtol = 1e-10``, ``atol = 1e-12``. One delay per loop.
"""

from __future__ import annotations

from typing import Mapping

import numpy as np
import sympy as sp

from ..errors import ModelError, SimulationError
from ..model import ClosedLoop, t
from .smooth import Trajectory, _initial_state, _values, compile_expression, compile_signal, divergence, sample_arcs


def simulate_delay(loop: ClosedLoop, params: Mapping[str, float], x0: Mapping[str, float] | None = None,
                   disturbance=0.0, t_end: float = 10.0, samples: int = 201, rtol: float = 1e-10,
                   atol: float = 1e-12, stop_above: float | None = None) -> Trajectory:
    """Integrate a loop with ``delays`` from the constant history ``x(t) = x0`` for ``t <= 0``.

    With ``stop_above``, the run stops in the interval where a state passes it in magnitude
    and raises :class:`~controlproofs.simulation.DivergenceError` with the rows before.
    """
    from scipy.integrate import solve_ivp  # SciPy's integrators load where a run integrates

    if len(loop.delays) != 1:
        raise ModelError(f"{loop.name}: the method of steps here takes exactly one delay, not {len(loop.delays)}")
    (y, x_of, lag), = loop.delays
    h = float(params[lag.name])
    if not h > 0:
        raise ModelError(f"the delay {lag} must be positive, not {h}")
    names = [p.name for p in loop.parameters]
    f = compile_expression(sp.Tuple(*loop.rhs), [t, *loop.states, y, loop.disturbance, *loop.parameters])
    p = _values(names, params, loop.name)
    d = compile_signal(disturbance, params)
    i = loop.states.index(x_of)
    x = _initial_state(loop.states, params, x0)
    history = lambda s: x[i]  # noqa: E731  the constant history before t = 0
    pieces, start, nfev = [], 0.0, 0
    previous = history
    state = x.copy()
    while start < t_end:
        stop = min(start + h, t_end)
        past = previous

        def rhs(tm, z, past=past):
            return f(tm, *z, past(tm - h), d(tm), *p)

        sol = solve_ivp(rhs, (start, stop), state, method="DOP853", rtol=rtol, atol=atol, dense_output=True)
        if sol.status < 0:
            raise SimulationError(f"{loop.name}: the method of steps failed at t = {start:.6g}: {sol.message}")
        nfev += sol.nfev
        pieces.append((start, stop, sol.sol))
        if stop_above is not None and np.max(np.abs(sol.y)) > stop_above:
            _diverged(loop, pieces, sol, start, stop, samples, t_end, stop_above, rtol, atol, nfev)
        previous = (lambda tm, s=_component(sol.sol, i), a=start, prev=past: s(tm) if tm >= a else prev(tm))
        state, start = sol.y[:, -1], stop
    ts = np.linspace(0.0, t_end, samples)
    Y = sample_arcs(pieces, ts, len(loop.states))
    return Trajectory(ts, tuple(s.name for s in loop.states), Y, "method of steps, DOP853", rtol, atol, nfev)


def _diverged(loop, pieces, sol, start, stop, samples, t_end, bound, rtol, atol, nfev):
    """Raise the divergence of the interval ``[start, stop]``: where, by bisection on its dense
    output, the largest state passes ``bound``; the rows sampled before it."""
    size = lambda tm: float(np.max(np.abs(sol.sol(tm))))  # noqa: E731
    low, high = start, stop
    for _ in range(60):
        middle = (low + high) / 2
        low, high = (middle, high) if size(middle) <= bound else (low, middle)
    name = loop.states[int(np.argmax(np.abs(sol.sol(high))))].name
    ts = np.linspace(0.0, t_end, samples)
    ts = ts[ts < high]
    partial = Trajectory(ts, tuple(s.name for s in loop.states), sample_arcs(pieces, ts, len(loop.states)),
                         "method of steps, DOP853", rtol, atol, nfev)
    raise divergence(partial, name, high)


def _component(solution, i: int):
    """``t -> x_i(t)`` on one interval's dense output, as ``solution(t)[i]`` gives it: for
    ``DOP853``'s interpolants the same arithmetic in floats, in the same order, without NumPy's
    cost per call (the delayed state is read at every evaluation of the right-hand side)."""
    import bisect

    pieces = []
    for interpolant in solution.interpolants:
        F, y_old = getattr(interpolant, "F", None), getattr(interpolant, "y_old", None)
        if F is None or y_old is None or not hasattr(interpolant, "h"):
            return lambda tm: solution(tm)[i]  # another integrator's dense output: read it as it is
        pieces.append((float(interpolant.t_old), float(interpolant.h), tuple(float(f) for f in reversed(F[:, i])),
                       float(y_old[i])))
    ts, last = [float(x) for x in solution.ts], len(pieces) - 1

    def value(tm: float) -> float:
        t_old, h, F, y_old = pieces[min(max(bisect.bisect_left(ts, tm) - 1, 0), last)]
        x = (tm - t_old) / h
        y = 0.0
        for k, f in enumerate(F):  # as scipy's Dop853DenseOutput._call_impl
            y += f
            y *= x if k % 2 == 0 else 1 - x
        return y + y_old

    return value
