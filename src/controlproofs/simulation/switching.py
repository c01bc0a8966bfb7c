"""Exact simulation of laws with ``sign``: events between smooth arcs, and Filippov sliding.

The closed loop's ``sign(sigma_i(x))`` terms (and ``Abs(sigma_i)``, written ``sign*sigma``)
make the right-hand side piecewise smooth. The method:

1. In a *mode* every ``sign(sigma_i)`` is a constant ``s_i`` in ``{-1, +1}``, so the arcs are
   smooth. Where the mode is affine, ``x' = A x + b`` with ``A`` nilpotent, and the surfaces are
   linear (twisting and relay: constant accelerations, parabolas), the arc is the exact
   polynomial ``sum_k (A^k x0 + A^(k-1) b) t^k/k!`` and the next switching instant is a root of
   a polynomial (closed form up to degree 2). Other arcs are integrated with ``DOP853`` at
   ``rtol=1e-12``, ``atol=1e-13``.
2. On integrated arcs each ``sigma_i = 0`` is a terminal event, located by ``solve_ivp``'s root
   finder on the dense output (to about 4 machine epsilons in time).
3. At an event the rates ``sigma_i'`` under ``s_i = +1`` and ``s_i = -1`` decide what follows
   (Filippov, *Differential Equations with Discontinuous Righthand Sides*, 1988): a crossing
   when both point the same way; *sliding* when both point into the surface. The law is affine
   in ``sign(sigma_i)``, so on the surface the sign is replaced by its equivalent value ``w`` that
   makes ``sigma_i' = 0``; sliding ends when ``|w|`` reaches 1.
4. The run stops cleanly when ``|x|`` is below ``stop_radius`` at a switching instant: where
   the crossings accumulate in finite time (twisting is Zeno), the state is then held at the
   origin, which is an equilibrium (``sign(0) = 0``). The test is made at switching instants.
   Where a position is of the order of the speed squared (on the ``x2``-axis of the double
   integrator) the time still to go is of the order of ``sqrt(stop_radius)``: about ``1e-7``
   for the default ``1e-14``.

Accuracy: the switching instants and states are exact to rounding, up to the ``rtol`` of the
smooth arcs; there is no chattering of a fixed step, so a 10 s twisting run takes some hundred
arcs, not millions of steps.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np
import sympy as sp

from ..errors import ModelError, SimulationError
from ..model import ClosedLoop, t
from .smooth import Trajectory, _initial_state, _values, compile_expression, sample_arcs

RTOL, ATOL = 1e-12, 1e-13


@dataclass(frozen=True)
class SwitchingTrajectory(Trajectory):
    """A :class:`Trajectory` with its switching record.

    ``switches``: ``(time, surface, kind)`` for every event, ``kind`` one of ``"cross"``,
    ``"slide"`` (sliding starts), ``"leave"`` (sliding ends). ``surfaces``: the ``sigma_i`` as
    text. ``stopped``: why the run ended (``"t_end"``, ``"origin"``, ``"max_switches"``);
    ``t_stop``: when.
    """

    switches: tuple = ()
    surfaces: tuple = ()
    stopped: str = "t_end"
    t_stop: float = 0.0

    def crossings(self, surface: int) -> list:
        """Times at which the trajectory crossed surface ``surface``."""
        return [tm for tm, i, kind in self.switches if i == surface and kind == "cross"]


class _Modes:
    """The loop with ``sign(sigma_i)`` replaced by placeholders, compiled mode by mode."""

    def __init__(self, loop: ClosedLoop, disturbance: sp.Expr):
        rhs = [sp.sympify(f).subs(loop.disturbance, disturbance) for f in loop.rhs]
        signs = sorted(set().union(*(f.atoms(sp.sign) for f in rhs)), key=sp.default_sort_key)
        self.sigmas = [s.args[0] for s in signs]
        self.w = [sp.Dummy(f"w{i}") for i in range(len(signs))]
        subs = {}
        for sg, sigma, w in zip(signs, self.sigmas, self.w):
            subs[sg] = w
            subs[sp.Abs(sigma)] = w * sigma
        self.rhs = [f.subs(subs) for f in rhs]
        if any(f.has(sp.sign, sp.Abs) for f in self.rhs):
            raise ModelError(f"{loop.name}: a sign() or Abs() of an expression not of the form sign(sigma)")
        self.states = loop.states
        extra = set().union(*(f.free_symbols for f in rhs)) - set(loop.states) - set(loop.parameters) - {t}
        self.params = list(loop.parameters) + sorted(extra, key=str)
        args = [t, *loop.states, *self.params, *self.w]
        self.f = compile_expression(sp.Tuple(*self.rhs), args)
        grads = [sp.Matrix([sp.diff(sigma, x) for x in loop.states]) for sigma in self.sigmas]
        self.sigma_fns = [compile_expression(sigma, [t, *loop.states, *self.params]) for sigma in self.sigmas]
        # sigma_i' = a_i + b_i w_i: the rate of each surface, affine in its own sign; a surface of the
        # disturbance (sign(sin(5 t))) moves with time, so its rate has a time derivative too
        rates = [(grads[i].T * sp.Matrix(self.rhs))[0] + sp.diff(self.sigmas[i], t) for i in range(len(signs))]
        self.rate = [compile_expression(r, args) for r in rates]
        # x' = J x + b in a mode, with J and b free of the states: candidates for closed-form arcs
        X = sp.Matrix(loop.states)
        J = sp.Matrix(self.rhs).jacobian(loop.states)
        b = sp.expand(sp.Matrix(self.rhs) - J * X)
        coeff_args = [*self.params, *self.w]
        self.affine = not (J.free_symbols | b.free_symbols) & (set(loop.states) | {t})
        self.J = compile_expression(J, coeff_args, vectorized=True) if self.affine else None
        self.b = compile_expression(b, coeff_args, vectorized=True) if self.affine else None
        lin = []
        for sigma in self.sigmas:
            g = sp.Matrix([sp.diff(sigma, x) for x in loop.states])
            h = sp.expand(sigma - (g.T * X)[0])
            ok = not (g.free_symbols | h.free_symbols) & (set(loop.states) | {t})
            lin.append((compile_expression(g, self.params, vectorized=True), compile_expression(h, self.params)) if ok else None)
        self.linear = lin if all(v is not None for v in lin) else None
        self.equivalent = []
        for i in range(len(signs)):
            sdot = sp.expand(rates[i])
            coeff = sdot.coeff(self.w[i])
            if coeff == 0 or coeff.has(self.w[i]):
                self.equivalent.append(None)
            else:
                w_eq = sp.cancel(-(sdot - coeff * self.w[i]) / coeff)
                self.equivalent.append(compile_expression(w_eq, args))


def _polynomial_arc(A: np.ndarray, b: np.ndarray, x0: np.ndarray):
    """Coefficients ``c_k`` of ``x(t) = sum_k c_k t^k`` for ``x' = A x + b`` with ``A`` nilpotent."""
    n = len(x0)
    coeffs, v, fact = [x0.copy()], A @ x0 + b, 1.0
    for k in range(1, n + 1):
        fact *= k
        coeffs.append(v / fact)
        v = A @ v
    return np.array(coeffs)  # (n + 1, n)


def _real_roots(c: np.ndarray) -> list:
    """Real roots of ``sum_k c[k] t^k``: closed form up to degree 2 (stable quadratic formula)."""
    while len(c) and c[-1] == 0.0:
        c = c[:-1]
    if len(c) <= 1:
        return []
    if len(c) == 2:
        return [-c[0] / c[1]]
    if len(c) == 3:
        a, b, c0 = c[2], c[1], c[0]
        disc = b * b - 4 * a * c0
        if disc < 0:
            return []
        q = -0.5 * (b + math.copysign(math.sqrt(disc), b))
        return [r for r in ((q / a) if a else None, (c0 / q) if q else None) if r is not None]
    return [r.real for r in np.roots(c[::-1]) if abs(r.imag) <= 1e-12 * max(1.0, abs(r.real))]


def _first_crossing(poly: np.ndarray, side: float, on_surface: bool):
    """The first ``t > 0`` at which ``sum_k poly[k] t^k`` crosses to the side opposite ``side``."""
    p = np.array(poly, dtype=float)
    if on_surface:
        p[0] = 0.0
        # divide out the root t = 0 where the arc starts
        while len(p) > 1 and p[0] == 0.0:
            p = p[1:]
    best = None
    for tr in _real_roots(p):
        if tr <= 0:
            continue
        after = np.polyval(p[::-1], tr * (1 + 1e-9))
        if side * after < 0:
            best = tr if best is None else min(best, tr)
    return best


def _sgn(x: float) -> float:
    return 1.0 if x > 0 else -1.0


def simulate_switching(loop: ClosedLoop, params: Mapping[str, float], x0: Mapping[str, float] | None = None,
                       disturbance: sp.Expr = sp.Integer(0), t_end: float = 10.0, samples: int | None = None,
                       stop_radius: float = 1e-14, max_switches: int = 100_000,
                       strict: bool = True) -> SwitchingTrajectory:
    """Integrate a loop with ``sign`` terms exactly: arcs, events, sliding, and a clean stop.

    Parameters
    ----------
    loop : ClosedLoop
        ``sign(sigma(x))`` may appear in the law, and in ``disturbance``.
    disturbance : SymPy expression
        ``d`` in ``t``, the states and the parameters (``D*sign(x2)``: a worst case).
    samples : int, optional
        Output at evenly spaced times from 0 to ``t_end`` (else the arcs' own steps).
    stop_radius : float
        Stop when ``|x|`` is below it at a switching instant; afterwards the state is the origin.
    max_switches : int
        At most this many switchings; then ``strict`` raises, otherwise the run ends with
        ``stopped == "max_switches"``.

    Raises
    ------
    SimulationError
        On a failed arc, or when ``max_switches`` is reached before ``t_end`` (the message says
        whether the trajectory was accumulating).

    Examples
    --------
    A switching law integrated from switch to switch, by event location:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x1, x2, u, d = sp.symbols("x1 x2 u d", real=True)
    >>> plant = cp.Plant((x1, x2), (x2, u + d), u, d, name="double integrator")
    >>> loop = cp.close_loop(plant, cp.Law(-sp.sign(x1)))
    >>> traj = cp.simulate_switching(loop, {}, {"x1": 1.0, "x2": 0.0}, t_end=1.0)
    >>> traj.method
    'exact arcs and events'
    """
    from scipy.integrate import solve_ivp  # SciPy's integrators load where a run integrates

    if not (t_end > 0 and np.isfinite(t_end)):
        raise ModelError(f"t_end must be a positive number, not {t_end}")
    symbols = {p.name: p for p in loop.parameters} | {x.name: x for x in loop.states} | {"t": t}
    d_expr = sp.sympify(disturbance).subs({s: symbols.get(s.name, s) for s in sp.sympify(disturbance).free_symbols})
    modes = _compiled(loop, d_expr)
    p = _values([q.name for q in modes.params], params, loop.name)
    x = _initial_state(loop.states, params, x0)
    n_s = len(modes.sigmas)

    def signs_at(time, y, on=()):
        """The mode at ``y``: each sign from its surface's value, except on the surfaces ``on``
        (the one whose event fired, or those through the initial state), where the flow's
        direction decides, or Filippov sliding (``None``) when both sides point into it."""
        w = [(_sgn(v) if v != 0 else 1.0) for v in (modes.sigma_fns[i](time, *y, *p) for i in range(n_s))]
        for i in on:
            plus = modes.rate[i](time, *y, *p, *[1.0 if j == i else w[j] for j in range(n_s)])
            minus = modes.rate[i](time, *y, *p, *[-1.0 if j == i else w[j] for j in range(n_s)])
            if plus > 0 and minus > 0:
                w[i] = 1.0
            elif plus < 0 and minus < 0:
                w[i] = -1.0
            elif plus <= 0 <= minus and modes.equivalent[i] is not None:
                w[i] = None  # sliding
            else:
                w[i] = _sgn(plus + minus)
        return w

    times, states, switches, arcs = [0.0], [x.copy()], [], []
    time, stopped = 0.0, "t_end"
    w = signs_at(time, x, on=[i for i in range(n_s) if modes.sigma_fns[i](0.0, *x, *p) == 0])
    nfev = 0
    while time < t_end:
        if np.linalg.norm(x) <= stop_radius:
            stopped = "origin"
            break
        if len(switches) >= max_switches:
            if not strict:
                stopped = "max_switches"
                break
            raise SimulationError(f"{loop.name}: {max_switches} switches before t = {time:.6g} (chattering or "
                                  "accumulation); raise stop_radius or max_switches")
        sliding = [i for i in range(n_s) if w[i] is None]

        def current_w(tm, y):
            out = list(w)
            for i in sliding:
                out[i] = modes.equivalent[i](tm, *y, *p, *[0.0 if v is None else v for v in w])
            return out

        def rhs(tm, y):
            return modes.f(tm, *y, *p, *current_w(tm, y))

        events = []
        for i in range(n_s):
            if i in sliding:
                def leave(tm, y, i=i):
                    return 1.0 - abs(current_w(tm, y)[i])
                leave.terminal, leave.direction = True, -1
                events.append(leave)
            else:
                def cross(tm, y, i=i):
                    return modes.sigma_fns[i](tm, *y, *p)
                # on side w_i only a crossing towards the other side counts, so a start on the
                # surface (sigma = 0, moving away) is not an event
                cross.terminal, cross.direction = True, -w[i]
                events.append(cross)

        if not sliding and modes.affine and modes.linear is not None:
            A = np.asarray(modes.J(*p, *w), dtype=float)
            if not np.any(np.linalg.matrix_power(A, len(x))):
                b = np.asarray(modes.b(*p, *w), dtype=float).ravel()
                C = _polynomial_arc(A, b, x)
                hits = []
                for i in range(n_s):
                    g, h = modes.linear[i]
                    g = np.asarray(g(*p), dtype=float).ravel()
                    poly = C @ g
                    poly[0] += h(*p)
                    on = modes.sigma_fns[i](time, *x, *p) == 0 or (switches and switches[-1][1] == i and
                                                                   switches[-1][0] == time)
                    tc = _first_crossing(poly, w[i], on)
                    if tc is not None:
                        hits.append((tc, i))
                tc, k = min(hits) if hits else (np.inf, None)
                t_next = min(time + tc, t_end)
                tau = t_next - time
                powers = tau ** np.arange(C.shape[0])
                x_new = powers @ C
                if samples is not None:
                    arcs.append((time, t_next, lambda tt, C=C, t0=time: (C.T @ ((tt - t0) ** np.arange(C.shape[0])[:, None]))))
                nfev += 1
                times.append(t_next)
                states.append(x_new)
                time = t_next
                x = x_new
                if k is None or t_next >= t_end:
                    break
                if np.linalg.norm(x) <= stop_radius:
                    switches.append((time, k, "cross"))
                    stopped = "origin"
                    break
                kept = list(w)
                decided = signs_at(time, x, on=[k])
                w = [decided[k] if j == k else kept[j] for j in range(n_s)]
                switches.append((time, k, "slide" if w[k] is None else "cross"))
                continue
        sol = solve_ivp(rhs, (time, t_end), x, method="DOP853", rtol=RTOL, atol=ATOL, events=events,
                        dense_output=samples is not None)
        if samples is not None:
            arcs.append((time, float(sol.t[-1]), sol.sol))
        nfev += sol.nfev
        if sol.status < 0:
            raise SimulationError(f"{loop.name}: an arc failed at t = {sol.t[-1]:.6g}: {sol.message}")
        times += list(sol.t[1:])
        states += list(sol.y[:, 1:].T)
        time, x = float(sol.t[-1]), sol.y[:, -1].copy()
        if sol.status == 0:
            break
        k = next(j for j, te in enumerate(sol.t_events) if len(te))
        if k in sliding:
            switches.append((time, k, "leave"))
            w[k] = _sgn(current_w(time, x)[k])
            # leaving: the side is the sign the equivalent value reached
            continue
        # surface k was reached: decide between crossing and sliding there
        kept = list(w)
        decided = signs_at(time, x, on=[k])
        w = [decided[k] if j == k else kept[j] for j in range(n_s)]
        switches.append((time, k, "slide" if w[k] is None else "cross"))

    t_stop = time
    if stopped == "origin" and time < t_end:
        times.append(t_end)
        states.append(np.zeros_like(x))
    T = np.array(times)
    Y = np.array(states).T
    if samples is not None:
        T = np.linspace(0.0, t_end, samples)
        Y = sample_arcs(arcs, T, len(loop.states))
    return SwitchingTrajectory(T, tuple(x.name for x in loop.states), Y, "exact arcs and events", RTOL, ATOL, nfev,
                               stopped, (), (), tuple(switches), tuple(str(s) for s in modes.sigmas),
                               stopped, t_stop)


@functools.lru_cache(maxsize=64)
def _compiled(loop: ClosedLoop, disturbance: sp.Expr) -> _Modes:
    return _Modes(loop, disturbance)
