"""Checks of sliding-mode control with finite gain and of actuator limits."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import sympy as sp

from ..model import t
from ..simulation import compile_expression, control_along, simulate, simulate_delay, simulate_fixed_step, \
    simulate_switching
from ..analysis.conditions import relational_atoms
from .base import Measurement, NumericCheck, candidate_value, values_at


def _sigma_fn(sigma, loop):
    return compile_expression(sigma, [*loop.states, *loop.parameters], vectorized=True)


@dataclass(frozen=True)
class ReachTime(NumericCheck):
    """The time to reach ``sigma = 0``, simulated exactly, against the candidate bound.

    Disturbances ``D``, ``-D``, ``D sin(3t)`` and the worst ``D sign(sigma)`` (which opposes the
    law and makes the bound tight). The error is the larger of the violation (a measured time above
    the bound) and the slack of the worst case, relative to the bound.

    Examples
    --------
    How ``sliding-mode/finite-gain`` checks its quantity ``reach_time_bound``: measured at one point
    of the admissible region, the derived form passes and a false one fails.

    >>> import numpy as np
    >>> import controlproofs as cp
    >>> claim = cp.get_claim("sliding-mode/finite-gain")
    >>> q = claim.quantity("reach_time_bound")
    >>> q.check
    ReachTime(sigma=c*x1 + x2, D=D, tolerance=1e-06)
    >>> at = {'c': 1.25, 'D': 0.55, 'eta': 0.6, 'x1_0': 1.0, 'x2_0': 0.5}
    >>> bool(q.check.measure(claim.loop, q.derived, at, np.random.default_rng(0)).error <= q.check.tolerance)
    True
    >>> bool(q.check.measure(claim.loop, 2 * q.derived, at, np.random.default_rng(0)).error > q.check.tolerance)
    True
    """

    sigma: sp.Expr
    D: sp.Symbol
    tolerance: float = 1e-6

    def measure(self, loop, candidate, params, rng):
        x0 = {x.name: params[f"{x.name}_0"] for x in loop.states}
        times = []
        for d in (self.D, -self.D, self.D * sp.sin(3 * t), self.D * sp.sign(self.sigma)):
            traj = simulate_switching(loop, params, x0, d, t_end=50.0)
            first = next((tm for tm, _, kind in traj.switches if kind == "slide"), None)
            if first is None:
                return Measurement(math.inf, f"sigma = 0 was not reached under d = {d}")
            times.append(first)
        bound = candidate_value(candidate, params).real
        err = max(max(times) - bound, bound - times[-1]) / max(abs(bound), 1e-12)
        return Measurement(err, f"reaching times {[f'{x:.9g}' for x in times]} (the last under D sign(sigma)), "
                           f"candidate {bound:.9g}")


@dataclass(frozen=True)
class ControlBound(NumericCheck):
    """The candidate bound on ``|u|`` along trajectories: never exceeded, and reached while reaching.

    Simulated by explicit Euler (``h = 1e-4``; the switching control itself, not its average) from
    two states, one with ``sigma > 0`` and ``x2 > 0`` and its mirror image, so that the velocity
    takes both signs, under ``d = D sin(2t)``. Error: the largest excess of ``|u|`` over the bound,
    or the smallest gap of either run (the bound is reached while reaching), relative to the bound.

    Examples
    --------
    How ``sliding-mode/finite-gain`` checks its quantity ``u_bound``: measured at one point of the
    admissible region, the derived form passes and a false one fails.

    >>> import numpy as np
    >>> import controlproofs as cp
    >>> claim = cp.get_claim("sliding-mode/finite-gain")
    >>> q = claim.quantity("u_bound")
    >>> q.check
    ControlBound(D=D, tolerance=1e-09)
    >>> at = {'c': 1.25, 'D': 0.55, 'eta': 0.6, 'x1_0': 1.0, 'x2_0': 0.5}
    >>> bool(q.check.measure(claim.loop, q.derived, at, np.random.default_rng(0)).error <= q.check.tolerance)
    True
    >>> bool(q.check.measure(claim.loop, 2 * q.derived, at, np.random.default_rng(0)).error > q.check.tolerance)
    True
    """

    D: sp.Symbol
    tolerance: float = 1e-9

    def measure(self, loop, candidate, params, rng):
        args = [t, *loop.states, loop.disturbance, *loop.parameters]
        bound_fn = compile_expression(sp.sympify(candidate), args, vectorized=True)
        p = [params[q.name] for q in loop.parameters]
        excess, gap, scale = -math.inf, -math.inf, 0.0
        for sign in (1.0, -1.0):
            x0 = {loop.states[0].name: 0.5 * sign, loop.states[1].name: 1.0 * sign}
            traj = simulate_fixed_step(loop, params, x0, self.D * sp.sin(2 * t), 0.5, 1e-4, every=1)
            u = control_along(loop, params, traj, 0.0)
            bound = np.broadcast_to(bound_fn(traj.t, *traj.y, 0.0, *p), traj.t.shape)
            excess = max(excess, float(np.max(np.abs(u) - bound)))
            gap = max(gap, float(np.min(bound - np.abs(u))))
            scale = max(scale, float(np.max(np.abs(bound))))
        err = max(excess, gap, 0.0) / max(scale, 1e-12)
        return Measurement(err, f"largest |u| - bound {excess:.3g}, smallest gap {gap:.3g} "
                           f"(scale {scale:.3g}; x2 of both signs)")


@dataclass(frozen=True)
class EquivalentControl(NumericCheck):
    """The average of the switching control on the sliding surface against the candidate.

    Explicit Euler with ``h = 2e-5`` (the control chatters between its limits; the average is off by
    about ``100 h``, a fifth of the tolerance); after reaching, the
    control is averaged over moving windows of 0.02 and compared with the candidate along the
    trajectory, under ``d = D sin(w t)`` with a random ``w``. Error relative to the gain ``K``.

    Examples
    --------
    How ``sliding-mode/equivalent-control`` checks its quantity ``u_eq``: measured at one point of
    the admissible region, the derived form passes and a false one fails.

    >>> import numpy as np
    >>> import controlproofs as cp
    >>> claim = cp.get_claim("sliding-mode/equivalent-control")
    >>> q = claim.quantity("u_eq")
    >>> q.check
    EquivalentControl(sigma=c*x1 + x2, D=D, gain=D + eta, tolerance=0.005)
    >>> at = {'c': 1.25, 'D': 0.55, 'eta': 0.6}
    >>> bool(q.check.measure(claim.loop, q.derived, at, np.random.default_rng(0)).error <= q.check.tolerance)
    True
    >>> bool(q.check.measure(claim.loop, 2 * q.derived, at, np.random.default_rng(0)).error > q.check.tolerance)
    True
    """

    sigma: sp.Expr
    D: sp.Symbol
    gain: sp.Expr
    tolerance: float = 5e-3

    def measure(self, loop, candidate, params, rng):
        w = rng.uniform(0.5, 3.0)
        amp, freq = sp.Symbol("d_amplitude"), sp.Symbol("d_frequency")
        p = dict(params, d_amplitude=params[self.D.name], d_frequency=w)
        x0 = {loop.states[0].name: 0.2, loop.states[1].name: -0.2}
        h, T = 2e-5, 0.5
        d_expr = amp * sp.sin(freq * t)
        traj = simulate_fixed_step(loop, p, x0, d_expr, T, h, every=1)
        u = control_along(loop, p, traj, d_expr)
        sig = _sigma_fn(self.sigma, loop)(*traj.y, *[params[q.name] for q in loop.parameters])
        on = np.nonzero(np.abs(sig) < 1e-3)[0]
        if not len(on):
            return Measurement(math.inf, "sigma = 0 was not reached")
        window = int(0.02 / h)
        start = on[0] + window
        kernel = np.ones(window) / window
        average = np.convolve(u[start:], kernel, mode="valid")
        mid = slice(start + window // 2, start + window // 2 + len(average))
        args = [t, *loop.states, loop.disturbance, *[sp.Symbol(n) for n in p]]
        fn = compile_expression(sp.sympify(candidate), args, vectorized=True)
        dv = p["d_amplitude"] * np.sin(w * traj.t[mid])
        want = np.broadcast_to(fn(traj.t[mid], *traj.y[:, mid], dv, *p.values()), dv.shape)
        K = candidate_value(self.gain, params).real
        err = float(np.max(np.abs(average - want))) / K
        return Measurement(err, f"max |window average - candidate| {err * K:.3g} (gain {K:.3g}) over "
                           f"{len(average) * h:.3g} s of sliding, Euler h = {h:g}")


@dataclass(frozen=True)
class LayerInvariance(NumericCheck):
    """Where the candidate says the saturated law slides, the layer ``|sigma| <= U tau`` holds.

    Points on the surface (``sigma = 0``) at ``|position|`` from 0.1 to 3 times the scale
    ``k_d^2 U/k_p^2``, and for a region two points at 0.92 and 1.08 times its boundary (skipping
    points within 5% of the candidate's boundary, relative to the size of its two sides, where a
    finite ``tau`` cannot decide) are simulated at ``tau = 1e-3`` under the worst constant disturbance for
    ``50 tau``; the point stays when ``max |sigma| <= 1.02 U tau``. ``mode`` says what the candidate is:
    ``"condition"`` (in the states) or ``"region"`` (the bound on ``|position|``). Error: the share
    of points where the candidate and the simulation disagree.

    Examples
    --------
    How ``actuator/saturation`` checks its quantity ``slide_condition``: measured at one point of
    the admissible region, the derived form passes and a false one fails.

    >>> import numpy as np
    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> claim = cp.get_claim("actuator/saturation")
    >>> q = claim.quantity("slide_condition")
    >>> q.check
    LayerInvariance(sigma=k_d*x2 + k_p*x1, position=x1, velocity=x2, mode='condition', scale=U*k_d**2/k_p**2, U=U, D=D, tau=tau, tolerance=0.0)
    >>> at = {'k_p': 1.25, 'k_d': 1.25, 'U': 2.0, 'D': 0.45, 'tau': 0.005}
    >>> bool(q.check.measure(claim.loop, q.derived, at, np.random.default_rng(0)).error <= q.check.tolerance)
    True
    >>> bool(q.check.measure(claim.loop, sp.Not(q.derived), at, np.random.default_rng(0)).error > q.check.tolerance)
    True
    """

    sigma: sp.Expr
    position: sp.Symbol
    velocity: sp.Symbol
    mode: str
    scale: sp.Expr
    U: sp.Symbol
    D: sp.Symbol
    tau: sp.Symbol
    tolerance: float = 0.0
    witness = "the simulation on the surface"

    def measure(self, loop, candidate, params, rng):
        p = dict(params, **{self.tau.name: 1e-3})
        (vel,) = sp.solve(sp.Eq(self.sigma, 0), self.velocity)
        vel_fn = compile_expression(vel, [self.position, *loop.parameters], vectorized=False)
        sig = _sigma_fn(self.sigma, loop)
        q = [p[x.name] for x in loop.parameters]
        scale = candidate_value(self.scale, p).real
        U, tau = p[self.U.name], p[self.tau.name]
        disagree, tested = 0, 0
        spots = list(rng.uniform(0.1, 3.0, 6) * scale)
        if self.mode == "region":
            # two points astride the candidate's own boundary: a region off by a few percent fails
            R = candidate_value(candidate, p).real
            spots += [0.92 * R, 1.08 * R]
        for x1 in spots:
            x2 = vel_fn(x1, *q)
            if self.mode == "region":
                R = candidate_value(candidate, p).real
                claimed, margin = abs(x1) < R, abs(abs(x1) - R) / max(R, 1e-12)
            else:
                point = values_at(candidate, {**p, self.position.name: x1, self.velocity.name: x2})
                claimed = bool(candidate.subs(point))
                margin = min((abs(float((r.lhs - r.rhs).subs(point))) /
                              max(abs(float(r.lhs.subs(point))) + abs(float(r.rhs.subs(point))), 1e-12)
                              for r in relational_atoms(candidate)), default=1.0)
            if margin < 0.05:
                continue
            d = -p[self.D.name] * np.sign(x1)  # pushes sigma the way the drift along the surface does
            traj = simulate(loop, p, {self.position.name: x1, self.velocity.name: x2}, d, 50 * tau)
            stays = float(np.max(np.abs(sig(*traj.y, *q)))) <= 1.02 * U * tau
            tested += 1
            disagree += int(stays != claimed)
        if not tested:
            return Measurement(0.0, "no point away from the boundary", skipped=True)
        return Measurement(disagree / tested, f"{disagree} of {tested} points on the surface disagree with the "
                           f"simulated layer at tau = {tau:g}")


@dataclass(frozen=True)
class DelayStability(NumericCheck):
    """The candidate gain limit: ``v' = -a v(t - h)`` decays at ``0.95`` times it and grows at ``1.05``.

    Method of steps (DOP853, ``rtol = 1e-6``: the envelope ratios, about 0.4 and 2.6, are far from 1) from the constant history 1 over ``30 h``; the envelope's growth is the
    ratio of the largest ``|v|`` over the last and the first tenth. Error 1 unless it decays below
    and grows above.

    Examples
    --------
    How ``actuator/delay`` checks its quantity ``gain_limit``: measured at one point of the
    admissible region, the derived form passes and a false one fails.

    >>> import numpy as np
    >>> import controlproofs as cp
    >>> claim = cp.get_claim("actuator/delay")
    >>> q = claim.quantity("gain_limit")
    >>> q.check
    DelayStability(gain=tau, h=h, factors=(0.95, 1.05), tolerance=0.0)
    >>> at = {'h': 0.275, 'tau': 0.55}
    >>> bool(q.check.measure(claim.loop, q.derived, at, np.random.default_rng(0)).error <= q.check.tolerance)
    True
    >>> bool(q.check.measure(claim.loop, 2 * q.derived, at, np.random.default_rng(0)).error > q.check.tolerance)
    True
    """

    gain: sp.Symbol
    h: sp.Symbol
    factors: tuple = (0.95, 1.05)
    tolerance: float = 0.0
    witness = "the simulated response"

    def measure(self, loop, candidate, params, rng):
        limit = candidate_value(candidate, params).real
        if not limit > 0:
            return Measurement(math.inf, f"the gain limit {limit} is not positive")
        h = params[self.h.name]
        ratios = []
        for factor in self.factors:
            p = dict(params, **{self.gain.name: 1.0 / (factor * limit)})
            traj = simulate_delay(loop, p, {loop.states[0].name: 1.0}, 0.0, 30 * h, 1001, rtol=1e-6, atol=1e-8)
            v = np.abs(traj[loop.states[0].name])
            n = len(v) // 10
            ratios.append(float(np.max(v[-n:]) / np.max(v[:n])))
        ok = ratios[0] < 1 < ratios[1]
        return Measurement(0.0 if ok else 1.0, f"envelope ratio over 30 h: {ratios[0]:.3g} at {self.factors[0]:g} x "
                           f"the limit (decays), {ratios[1]:.3g} at {self.factors[1]:g} x the limit (grows)")
