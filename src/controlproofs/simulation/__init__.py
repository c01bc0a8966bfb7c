"""Numerical simulation: the one place that calls ``lambdify`` and ``solve_ivp``.

- :mod:`.smooth`: smooth closed loops (``simulate``) and the unsolved plant-and-law path.
- :mod:`.switching`: laws with ``sign``: exact arcs between switching instants found by event
  location, Filippov sliding on a surface, and a clean stop where trajectories accumulate.
- :mod:`.delay`: delay differential equations by the method of steps.
- :mod:`.fixed_step`: explicit Euler, the stated discretisation where switchings accumulate
  into a second-order sliding mode (super-twisting).
"""

from .smooth import (DIVERGED, DivergenceError, Trajectory, compile_expression, compile_loop, compile_signal, control_along,
                     loop_jacobian, numeric_jacobian, simulate, simulate_unsolved, stop_at_divergence)
from .delay import simulate_delay
from .fixed_step import simulate_fixed_step
from .switching import SwitchingTrajectory, simulate_switching
from ..errors import InputError, SimulationError



def method_for(loop) -> str:
    """How a loop is simulated: ``"smooth"``, ``"switching"`` (exact, for ``sign`` laws) or
    ``"delay"`` (method of steps) or ``"fixed-step"`` (explicit Euler, where a ``sign`` law also has a non-Lipschitz
    ``sqrt(|sigma|)`` term, whose switchings accumulate away from the origin: super-twisting)."""
    import sympy as sp

    rhs = [sp.sympify(f) for f in loop.rhs]
    if loop.delays:
        return "delay"
    if not any(f.has(sp.sign) for f in rhs):
        return "smooth"
    roots = [p for f in rhs for p in f.atoms(sp.Pow) if p.exp.is_Rational and not p.exp.is_integer and p.base.has(sp.Abs)]
    return "fixed-step" if roots else "switching"


#: The most steps the fixed-step scheme takes for ``simulate`` (200 s at ``h = 1e-4``).
MAX_FIXED_STEPS = 2_000_000
#: The most intervals of the method of steps.
MAX_DELAY_INTERVALS = 20_000


def simulate_loop(loop, params, x0=None, disturbance=0.0, t_end: float = 10.0, samples: int = 201) -> Trajectory:
    """Simulate ``loop`` by the method :func:`method_for` picks, at ``samples`` evenly spaced times.

    Raises
    ------
    DivergenceError
        When a state passes :data:`DIVERGED` in magnitude (with the trajectory up to then), by
        whichever method.
    InputError
        When the run would take more steps than its method allows.

    Examples
    --------
    Simulate a loop; the method is chosen for it (stiff, with events for switching laws):

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x, u, d = sp.symbols("x u d", real=True)
    >>> k, D = sp.symbols("k D", positive=True)
    >>> loop = cp.close_loop(cp.Plant((x,), (u + d,), u, d, name="integrator"), cp.Law(-k * x, (k,), name="P law"))
    >>> traj = cp.simulate_loop(loop, {"k": 1.0}, {"x": 1.0}, t_end=1.0, samples=2)
    >>> round(float(traj["x"][-1]), 6)
    0.367879
    """
    import numpy as np

    kind = method_for(loop)
    if kind == "smooth":
        # LSODA in its own compiled stepping loop (odeint), kept where every sample stays within the
        # bound, as the other methods judge a run; a run that passes it, or that the solver gives up
        # on, is integrated again with the bound as a terminal event, which finds where and when
        # (ten times faster for a run of many steps: the event is checked in Python at every step)
        try:
            traj = simulate(loop, params, x0, disturbance, t_end, samples=samples)
        except SimulationError:
            traj = None
        if traj is not None and np.all(np.abs(traj.y) <= DIVERGED):
            return traj

        def blowup(_t, x):
            return DIVERGED - np.max(np.abs(x))
        blowup.terminal, blowup.direction = True, -1
        traj = simulate(loop, params, x0, disturbance, t_end, samples=samples, events=[blowup])
        if len(traj.events[0]):
            where = traj.event_states[0][0]
            i = int(np.argmax(np.abs(where)))
            raise DivergenceError(f"the trajectory diverged: |{traj.names[i]}| passed {DIVERGED:g} at t = "
                                  f"{traj.events[0][0]:.6g} (the loop is unstable at these parameters); rows stop there",
                                  traj)
        return traj
    if kind == "switching":
        return stop_at_divergence(simulate_switching(loop, params, x0, disturbance, t_end, samples=samples))
    if kind == "delay":
        lag = float(params[loop.delays[0][2].name])
        if t_end / lag > MAX_DELAY_INTERVALS:
            raise InputError(f"the method of steps would take {t_end / lag:.3g} intervals of h = {lag:g} (at most "
                             f"{MAX_DELAY_INTERVALS}); shorten --t-end or lengthen h")
        return simulate_delay(loop, params, x0, disturbance, t_end, samples, stop_above=DIVERGED)
    h = 1e-4
    steps = int(round(t_end / h))
    if steps > MAX_FIXED_STEPS:
        raise InputError(f"the fixed-step scheme (explicit Euler, h = {h:g}) takes at most {MAX_FIXED_STEPS * h:g} s; "
                         f"--t-end {t_end:g} is longer")
    every = max(1, steps // (4 * samples))
    traj = simulate_fixed_step(loop, params, x0, disturbance, t_end, h=h, every=every)
    ts = np.linspace(0.0, t_end, samples)
    traj = stop_at_divergence(traj)
    y = np.array([np.interp(ts, traj.t, row) for row in traj.y])
    return Trajectory(ts, traj.names, y, traj.method, 0.0, 0.0, traj.nfev)


def validate_disturbance(disturbance, params, t_end: float, what: str = "disturbance") -> None:
    """Refuse a disturbance that is not a finite real signal the integrators can follow on
    ``[0, t_end]``: a condition or a list, complex, infinite or singular inside the horizon, or
    oscillating faster than any step can follow.

    Raises
    ------
    ExpressionError
        Naming what is wrong and where.
    """
    import numpy as np
    import sympy as sp

    from ..errors import ExpressionError
    from ..expressions import is_condition

    expr = sp.sympify(disturbance)
    if isinstance(expr, sp.Tuple) or is_condition(expr):
        raise ExpressionError(f"{what}: expected an expression in t, not a {'list' if isinstance(expr, sp.Tuple) else 'condition'}")
    if expr.has(sp.oo, -sp.oo, sp.zoo, sp.nan):
        raise ExpressionError(f"{what}: {expr} is not finite")
    values = {s: params[s.name] for s in expr.free_symbols if s.name in params and s.name != "t"}
    signal = expr.subs(values)
    time = next((s for s in signal.free_symbols if s.name == "t"), sp.Symbol("t", real=True))
    if signal.free_symbols - {time}:
        raise ExpressionError(f"{what}: {', '.join(sorted(map(str, signal.free_symbols - {time})))} have no value")
    _, den = sp.fraction(sp.together(signal))
    if den.has(time):
        try:
            poles = [r for r in sp.solve(den, time) if r.is_real and 0 <= float(r) <= t_end]
        except (NotImplementedError, TypeError, ValueError):
            poles = []
        if poles:
            raise ExpressionError(f"{what}: {expr} is singular at t = {float(poles[0]):.6g}, inside [0, {t_end:g}]")
    ts = np.linspace(0.0, t_end, 20001)
    fn = compile_expression(signal, [time], vectorized=True)
    with np.errstate(all="ignore"):
        v = np.broadcast_to(np.asarray(fn(ts), dtype=complex), ts.shape)
    bad = ~np.isfinite(v) | (np.abs(v) > DIVERGED)
    if bad.any():
        raise ExpressionError(f"{what}: {expr} is infinite or singular near t = {ts[np.argmax(bad)]:.6g}")
    if np.max(np.abs(v.imag)) > 1e-12 * (1 + np.max(np.abs(v.real))):
        raise ExpressionError(f"{what}: {expr} is complex; a disturbance is real")
    turns = int(np.count_nonzero(np.diff(np.sign(np.diff(v.real))) != 0))
    if turns > len(ts) // 10:
        raise ExpressionError(f"{what}: {expr} oscillates faster than the simulation can follow on [0, {t_end:g}] "
                              f"({turns} turning points in {len(ts)} samples)")


__all__ = ["DIVERGED", "DivergenceError", "compile_loop", "stop_at_divergence", "validate_disturbance", "method_for", "simulate_delay", "simulate_loop", "Trajectory", "SwitchingTrajectory", "compile_expression", "compile_signal", "control_along",
           "loop_jacobian", "numeric_jacobian", "simulate", "simulate_fixed_step", "simulate_switching",
           "simulate_unsolved"]
