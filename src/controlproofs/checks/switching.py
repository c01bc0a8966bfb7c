"""Checks of sign-based laws, simulated exactly (:func:`simulate_switching`) or by the stated
fixed-step scheme (:func:`simulate_fixed_step`)."""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
import sympy as sp

from ..model import ClosedLoop, t
from ..simulation import compile_expression, simulate_fixed_step, simulate_switching
from .base import Measurement, NumericCheck, candidate_value, condition_at, rel_error

#: Stopping radii at which the zero crossings are counted, to show them growing without bound.
COUNT_RADII = (1e-2, 1e-4, 1e-6, 1e-8, 1e-10)


def _axis_speeds(traj, surface: int, speed: int):
    """``|x_speed|`` at each crossing of surface ``surface`` (the x2-axis crossings of x1 = 0)."""
    out = []
    for tm, i, kind in traj.switches:
        if i == surface and kind == "cross":
            j = int(np.searchsorted(traj.t, tm))
            out.append(abs(traj.y[speed, min(j, traj.y.shape[1] - 1)]))
    return out


@dataclass(frozen=True)
class CrossingRatio(NumericCheck):
    """The ratio of successive ``|x2|`` where the trajectory crosses ``x1 = 0`` (a half-turn).

    Simulated exactly from ``(0, 1)`` under ``disturbance`` until the origin (or 12 half-turns).
    The detail also counts the crossings of both axes before ``|x|`` falls below each radius in
    :data:`COUNT_RADII`: for a Zeno trajectory they grow without bound as the radius shrinks.

    Examples
    --------
    How ``double-integrator/twisting/zero-crossings`` checks its quantity ``q``: measured at one
    point of the admissible region, the derived form passes and a false one fails.

    >>> import numpy as np
    >>> import controlproofs as cp
    >>> claim = cp.get_claim("double-integrator/twisting/zero-crossings")
    >>> q = claim.quantity("q")
    >>> q.check
    CrossingRatio(position=x1, velocity=x2, disturbance=0, tolerance=1e-08)
    >>> at = {'k1': 3.0, 'k2': 1.6}
    >>> bool(q.check.measure(claim.loop, q.derived, at, np.random.default_rng(0)).error <= q.check.tolerance)
    True
    >>> bool(q.check.measure(claim.loop, 2 * q.derived, at, np.random.default_rng(0)).error > q.check.tolerance)
    True
    """

    position: sp.Symbol
    velocity: sp.Symbol
    disturbance: sp.Expr = sp.Integer(0)
    tolerance: float = 1e-8

    def measure(self, loop, candidate, params, rng):
        x0 = {self.position.name: 0.0, self.velocity.name: 1.0}
        traj = simulate_switching(loop, params, x0, self.disturbance, t_end=200.0)
        surfaces = traj.surfaces
        i1 = surfaces.index(self.position.name)
        v = loop.states.index(self.velocity)
        speeds = [1.0] + _axis_speeds(traj, i1, v)
        ratios = [b / a for a, b in zip(speeds, speeds[1:]) if a > 1e-9][:12]
        if not ratios:
            return Measurement(math.inf, "no half-turn was completed")
        claimed = candidate_value(candidate, params).real
        err = max(rel_error(r, claimed) for r in ratios)
        norms = np.linalg.norm(traj.y, axis=0)
        counts = []
        for radius in COUNT_RADII:
            below = np.nonzero(norms < radius)[0]
            t_r = traj.t[below[0]] if len(below) else np.inf
            counts.append(sum(1 for tm, _, kind in traj.switches if kind == "cross" and tm <= t_r))
        shown = ", ".join(f"{c} by |x| < {r:g}" for c, r in zip(counts, COUNT_RADII))
        return Measurement(err, f"mean ratio {np.mean(ratios):.10g} over {len(ratios)} half-turns, candidate "
                           f"{claimed:.10g}; zero crossings: {shown}")


@dataclass(frozen=True)
class ConvergenceTime(NumericCheck):
    """The time at which the exact simulation from ``(0, x2_0)`` reaches the origin.

    The run stops where ``|x|`` falls below the stopping radius at a switching instant; on the
    ``x2``-axis the time still to go is then of the order of its square root, so the arrival time
    is taken as the limit of the crossing times of ``position = 0``, which accumulate
    geometrically: Aitken's extrapolation of the last three (exact for a geometric sequence).

    Examples
    --------
    How ``double-integrator/twisting/finite-time`` checks its quantity ``T``: measured at one point
    of the admissible region, the derived form passes and a false one fails.

    >>> import numpy as np
    >>> import controlproofs as cp
    >>> claim = cp.get_claim("double-integrator/twisting/finite-time")
    >>> q = claim.quantity("T")
    >>> q.check
    ConvergenceTime(position=x1, velocity=x2, tolerance=1e-09)
    >>> at = {'k1': 3.0, 'k2': 1.6, 'x2_0': 1.6}
    >>> bool(q.check.measure(claim.loop, q.derived, at, np.random.default_rng(0)).error <= q.check.tolerance)
    True
    >>> bool(q.check.measure(claim.loop, 2 * q.derived, at, np.random.default_rng(0)).error > q.check.tolerance)
    True
    """

    position: sp.Symbol
    velocity: sp.Symbol
    tolerance: float = 1e-9

    def measure(self, loop, candidate, params, rng):
        x0 = {self.position.name: 0.0, self.velocity.name: params[f"{self.velocity.name}_0"]}
        traj = simulate_switching(loop, params, x0, 0, t_end=1000.0)
        if traj.stopped != "origin":
            return Measurement(math.inf, f"did not reach the origin by t = {traj.t_stop:.6g}")
        crossings = traj.crossings(traj.surfaces.index(self.position.name))
        arrival = traj.t_stop
        if len(crossings) >= 3:
            a, b, c = crossings[-3:]
            curvature = c - 2 * b + a
            if curvature < 0 and c - b > 0:
                arrival = c - (c - b) ** 2 / curvature
        claimed = candidate_value(candidate, params).real
        return Measurement(rel_error(arrival, claimed), f"reached the origin at t = {arrival:.10g} (extrapolated from "
                           f"{len(traj.switches)} switchings; the run stopped at {traj.t_stop:.10g}), candidate "
                           f"{claimed:.10g}")


@dataclass(frozen=True)
class ConvergenceCondition(NumericCheck):
    """Does the candidate condition say when trajectories reach the origin under every ``|d| <= D``?

    At each draw (many: ``draw_factor``) the loop is simulated exactly from ``(0, 1)`` under each of
    ``disturbances`` (the worst cases), for at most 60 switchings. The law is homogeneous, so it
    converges (in finite time) when the ``x2``-axis crossings contract: it converges when it
    reaches the origin, or when its crossing speeds fall by a mean factor below 0.999 per half
    turn; it does not when it slides on an axis or stops crossing. Error 1 where the candidate and
    the simulation disagree.

    Examples
    --------
    How ``double-integrator/twisting/robust`` checks its quantity ``condition``: measured at one
    point of the admissible region, the derived form passes and a false one fails.

    >>> import numpy as np
    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> claim = cp.get_claim("double-integrator/twisting/robust")
    >>> q = claim.quantity("condition")
    >>> q.check
    ConvergenceCondition(position=x1, velocity=x2, disturbances=(D*sign(x2), D), draw_factor=4, tolerance=0.0)
    >>> at = {'k1': 3.0, 'k2': 1.6, 'D': 1.025}
    >>> bool(q.check.measure(claim.loop, q.derived, at, np.random.default_rng(0)).error <= q.check.tolerance)
    True
    >>> bool(q.check.measure(claim.loop, sp.Not(q.derived), at, np.random.default_rng(0)).error > q.check.tolerance)
    True
    """

    position: sp.Symbol
    velocity: sp.Symbol
    disturbances: tuple = ()
    draw_factor: int = 4
    tolerance: float = 0.0
    witness = "the simulated convergence"

    def _converges(self, loop, params, d) -> bool:
        x0 = {self.position.name: 0.0, self.velocity.name: 1.0}
        traj = simulate_switching(loop, params, x0, d, t_end=60.0, stop_radius=1e-9, max_switches=60, strict=False)
        if traj.stopped == "origin":
            return True
        if any(kind == "slide" for _, _, kind in traj.switches):
            return False
        speeds = _axis_speeds(traj, traj.surfaces.index(self.position.name), loop.states.index(self.velocity))
        if len(speeds) < 4 or min(speeds) <= 0:
            return False
        return float(np.mean(np.diff(np.log(speeds)))) < math.log(0.999)

    def measure(self, loop, candidate, params, rng):
        holds = condition_at(candidate, params)
        if holds is None:
            return Measurement(math.inf, f"the condition {candidate} has no truth value here")
        converges = all(self._converges(loop, params, d) for d in self.disturbances)
        agree = holds == converges
        return Measurement(0.0 if agree else 1.0, f"condition {holds}, simulation "
                           f"{'converges' if converges else 'does not converge'} under "
                           f"{', '.join(map(str, self.disturbances))}")


@functools.lru_cache(maxsize=32)
def _with_disturbance_state(loop: ClosedLoop, d_rate: sp.Expr) -> ClosedLoop:
    """The loop with ``d`` made a state with ``d' = d_rate`` (an adversarial Lipschitz disturbance)."""
    d = sp.Symbol(loop.disturbance.name + "_state", real=True)
    rhs = tuple(sp.sympify(f).subs(loop.disturbance, d) for f in loop.rhs) + (d_rate.subs(loop.disturbance, d),)
    return ClosedLoop(loop.states + (d,), rhs, sp.Dummy("none"), loop.parameters + tuple(
        s for s in d_rate.free_symbols if s not in loop.states and s not in loop.parameters and s != loop.disturbance),
        loop.control, loop.plant, loop.law, name=loop.name)


@dataclass(frozen=True)
class SlidingLimit(NumericCheck):
    """``state -> candidate`` on the sliding set, by the stated fixed-step scheme (explicit Euler).

    Under ``d = (L/omega) sin(omega t)`` (``|d'| <= L``) the loop is integrated with step ``h``;
    the error is ``max |state - candidate(t)|`` over the second half of the horizon, relative to
    ``max(1, max |d|)``. The scheme is accurate to ``O(h)`` there, so the tolerance is
    ``STEP_FACTOR * h``. The convergence time grows without bound as the gains approach the
    boundary of the hypothesis, so the horizon starts at ``t_end`` and doubles (up to
    ``MAX_DOUBLINGS`` times, the run going on from where it stopped) while the error is above the
    tolerance: a true claim passes at every
    draw, and a false one keeps its error however long it runs. Draws where ``given`` (the
    hypothesis) fails are skipped.

    Examples
    --------
    How ``double-integrator/super-twisting`` checks its quantity ``phi_inf``: measured at one point
    of the admissible region, the derived form passes and a false one fails.

    >>> import numpy as np
    >>> import controlproofs as cp
    >>> claim = cp.get_claim("double-integrator/super-twisting")
    >>> q = claim.quantity("phi_inf")
    >>> q.check
    SlidingLimit(state=phi, sigma=c*x1 + x2, L=L, given=(k2 > L) & (k1**2 >= 4*L*(L + k2)/(-L + k2)), h=0.0002, t_end=6.0)
    >>> at = {'c': 1.25, 'L': 0.6, 'k1': 6.5, 'k2': 1.55}
    >>> bool(q.check.measure(claim.loop, q.derived, at, np.random.default_rng(0)).error <= q.check.tolerance)
    True
    >>> bool(q.check.measure(claim.loop, 2 * q.derived, at, np.random.default_rng(0)).error > q.check.tolerance)
    True
    """

    state: sp.Symbol
    sigma: sp.Expr
    L: sp.Symbol
    given: sp.Basic = sp.true
    h: float = 2e-4
    t_end: float = 6.0
    STEP_FACTOR = 50.0
    MAX_DOUBLINGS = 4

    @property
    def tolerance(self) -> float:
        return self.STEP_FACTOR * self.h

    def measure(self, loop, candidate, params, rng):
        if not condition_at(self.given, params):
            return Measurement(0.0, "skipped: the gains do not meet the hypothesis", skipped=True)
        L, w = params[self.L.name], rng.uniform(0.5, 2.0)
        amplitude, frequency = sp.Symbol("d_amplitude"), sp.Symbol("d_frequency")
        x0 = {x.name: rng.uniform(-1, 1) for x in loop.states}
        fn = compile_expression(sp.sympify(candidate), [t, loop.disturbance] + [sp.Symbol(n) for n in params],
                                vectorized=True)
        at = dict(params, d_amplitude=L / w, d_frequency=w)
        reached, times, values = 0.0, [], []
        for doubling in range(self.MAX_DOUBLINGS + 1):
            horizon = self.t_end * 2 ** doubling
            # the run goes on from where the last one stopped: the same steps as a run from 0
            traj = simulate_fixed_step(loop, at, x0, amplitude * sp.sin(frequency * t), horizon, self.h,
                                       t_start=reached)
            x0 = {name: float(traj[name][-1]) for name in traj.names}
            times.append(traj.t[1:] if times else traj.t)
            values.append(traj[self.state.name][1:] if values else traj[self.state.name])
            reached = float(traj.t[-1])
            ts, state = np.concatenate(times), np.concatenate(values)
            late = ts >= horizon / 2
            ts = ts[late]
            dv = (L / w) * np.sin(w * ts)
            want = np.broadcast_to(fn(ts, dv, *params.values()), ts.shape)
            err = float(np.max(np.abs(state[late] - want)) / max(1.0, L / w))
            if err <= self.tolerance:
                break
        return Measurement(err, f"max |{self.state} - candidate| {err:.3g} on [{horizon / 2:g}, {horizon:g}] "
                           f"(explicit Euler, h = {self.h:g})")


@dataclass(frozen=True)
class SufficientCondition(NumericCheck):
    """Where the candidate (sufficient) condition holds, ``sigma`` must reach 0 and stay, under the
    adversarial disturbance ``d' = L sign(sigma)`` (``d`` made a state).

    Explicit Euler with step ``h``; converged when ``max |sigma| <= h`` over the last quarter of a
    chunk of length ``t_end`` (on the sliding set Euler leaves ``|sigma| = O(h^2)``). The
    convergence time grows without bound near the boundary of the condition, so the run goes on,
    chunk after chunk from where it stopped (the adversarial disturbance depends only on the
    state), for at most ``MAX_CHUNKS`` chunks. Draws where the candidate fails assert nothing (a
    sufficient condition). Error 1 where it holds and the simulation does not converge.

    Examples
    --------
    How ``double-integrator/super-twisting`` checks its condition: at a point where it holds, the
    simulated trajectory under the adversarial disturbance converges.

    >>> import numpy as np
    >>> import controlproofs as cp
    >>> claim = cp.get_claim("double-integrator/super-twisting")
    >>> q = claim.quantity("condition")
    >>> q.check
    SufficientCondition(sigma=c*x1 + x2, L=L, draw_factor=4, h=0.001, t_end=8.0, tolerance=0.0)
    >>> at = {'c': 1.25, 'L': 0.6, 'k1': 6.5, 'k2': 1.55}
    >>> bool(q.check.measure(claim.loop, q.derived, at, np.random.default_rng(0)).error <= q.check.tolerance)
    True
    """

    sigma: sp.Expr
    L: sp.Symbol
    draw_factor: int = 4
    h: float = 1e-3
    t_end: float = 8.0
    tolerance: float = 0.0
    witness = "the simulated sliding"
    MAX_CHUNKS = 16

    def measure(self, loop, candidate, params, rng):
        holds = condition_at(candidate, params)
        if holds is None:
            return Measurement(math.inf, f"the condition {candidate} has no truth value here")
        if not holds:
            return Measurement(0.0, "condition false: nothing is claimed", skipped=True)
        adversarial = _with_disturbance_state(loop, self.L * sp.sign(self.sigma))
        x0 = {x.name: rng.uniform(-1, 1) for x in loop.states} | {adversarial.states[-1].name: 0.0}
        sig = compile_expression(self.sigma, [*loop.states, *loop.parameters], vectorized=True)
        p = [params[q.name] for q in loop.parameters]
        for chunk in range(1, self.MAX_CHUNKS + 1):
            traj = simulate_fixed_step(adversarial, params, x0, 0, self.t_end, self.h)
            late = traj.t >= 0.75 * self.t_end
            worst = float(np.max(np.abs(sig(*[traj[x.name][late] for x in loop.states], *p))))
            if worst <= self.h:
                return Measurement(0.0, f"condition true; max |sigma| {worst:.3g} on the last quarter of "
                                   f"[0, {chunk * self.t_end:g}] under d' = L sign(sigma)")
            x0 = {name: float(traj[name][-1]) for name in traj.names}
        return Measurement(1.0, f"condition true, yet max |sigma| is still {worst:.3g} at t = "
                           f"{self.MAX_CHUNKS * self.t_end:g} under d' = L sign(sigma)")
