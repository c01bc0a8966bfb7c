"""Numerical simulation: the one place that calls ``lambdify`` and ``solve_ivp``.

- :mod:`.smooth`: smooth closed loops (``simulate``) and the unsolved plant-and-law path.
- :mod:`.switching`: laws with ``sign``: exact arcs between switching instants found by event
  location, Filippov sliding on a surface, and a clean stop where trajectories accumulate.
- :mod:`.delay`: delay differential equations by the method of steps.
- :mod:`.fixed_step`: explicit Euler, the stated discretisation where switchings accumulate
  into a second-order sliding mode (super-twisting).
"""

from .smooth import (Trajectory, compile_expression, compile_signal, control_along, loop_jacobian, numeric_jacobian,
                     simulate, simulate_unsolved)
from .delay import simulate_delay
from .fixed_step import simulate_fixed_step
from .switching import SwitchingTrajectory, simulate_switching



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


def simulate_loop(loop, params, x0=None, disturbance=0.0, t_end: float = 10.0, samples: int = 201) -> Trajectory:
    """Simulate ``loop`` by the method :func:`method_for` picks, at ``samples`` evenly spaced times."""
    import numpy as np

    kind = method_for(loop)
    if kind == "smooth":
        return simulate(loop, params, x0, disturbance, t_end, samples=samples)
    if kind == "switching":
        return simulate_switching(loop, params, x0, disturbance, t_end, samples=samples)
    if kind == "delay":
        return simulate_delay(loop, params, x0, disturbance, t_end, samples)
    traj = simulate_fixed_step(loop, params, x0, disturbance, t_end, h=1e-4, every=1)
    ts = np.linspace(0.0, t_end, samples)
    y = np.array([np.interp(ts, traj.t, row) for row in traj.y])
    return Trajectory(ts, traj.names, y, traj.method, 0.0, 0.0, traj.nfev)


__all__ = ["method_for", "simulate_delay", "simulate_loop", "Trajectory", "SwitchingTrajectory", "compile_expression", "compile_signal", "control_along",
           "loop_jacobian", "numeric_jacobian", "simulate", "simulate_fixed_step", "simulate_switching",
           "simulate_unsolved"]
