"""Numerical simulation: the one place that calls ``lambdify`` and ``solve_ivp``.

- :mod:`.smooth`: smooth closed loops (``simulate``) and the unsolved plant-and-law path.
- :mod:`.switching`: laws with ``sign``: exact arcs between switching instants found by event
  location, Filippov sliding on a surface, and a clean stop where trajectories accumulate.
- :mod:`.fixed_step`: explicit Euler, the stated discretisation where switchings accumulate
  into a second-order sliding mode (super-twisting).
"""

from .smooth import (Trajectory, compile_expression, compile_signal, control_along, loop_jacobian, numeric_jacobian,
                     simulate, simulate_unsolved)
from .fixed_step import simulate_fixed_step
from .switching import SwitchingTrajectory, simulate_switching

__all__ = ["Trajectory", "SwitchingTrajectory", "compile_expression", "compile_signal", "control_along",
           "loop_jacobian", "numeric_jacobian", "simulate", "simulate_fixed_step", "simulate_switching",
           "simulate_unsolved"]
