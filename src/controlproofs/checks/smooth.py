"""Checks of smooth loops: trajectories, final values, amplitudes, bounds, eigenvalues, peaks."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import sympy as sp

from ..model import t
from ..simulation import compile_expression, loop_jacobian, simulate, simulate_unsolved
from .base import (SETTLE, Measurement, NumericCheck, boundary_draws, candidate_value, condition_at, fastest_rate,
                   rel_error, slowest_rate)


@dataclass(frozen=True)
class MatchesTrajectory(NumericCheck):
    """The candidate right-hand side of ``state`` against the loop integrated without it.

    Both are integrated from the same random initial state under ``d = a0 + a1 sin(w t)`` (random
    ``a0, a1, w``): the candidate loop by :func:`simulate`, the plant and law as written by
    :func:`simulate_unsolved`. Error: the largest difference relative to the largest ``|state|``.

    Examples
    --------
    How ``first-order/feedforward`` checks its quantity ``v_dot``: measured at one point of the
    admissible region, the derived form passes and a false one fails.

    >>> import numpy as np
    >>> import controlproofs as cp
    >>> claim = cp.get_claim("first-order/feedforward")
    >>> q = claim.quantity("v_dot")
    >>> q.check
    MatchesTrajectory(state=v, tolerance=1e-07)
    >>> at = {'m': 1.75, 'b': 1.05, 'u_fb': 0.0}
    >>> bool(q.check.measure(claim.loop, q.derived, at, np.random.default_rng(0)).error <= q.check.tolerance)
    True
    >>> bool(q.check.measure(claim.loop, 2 * q.derived, at, np.random.default_rng(0)).error > q.check.tolerance)
    True
    """

    state: sp.Symbol
    tolerance: float = 1e-7

    def measure(self, loop, candidate, params, rng):
        a0, a1, w = rng.uniform(-1, 1), rng.uniform(0.2, 1), rng.uniform(0.5, 3)
        d = a0 + a1 * sp.sin(w * t)
        x0 = {x.name: rng.uniform(-2, 2) for x in loop.states}
        horizon = min(3.0, 5.0 / fastest_rate(loop, params))
        t_eval = np.linspace(0, horizon, 60)
        reference = simulate_unsolved(loop, params, x0, d, horizon, t_eval=t_eval)
        mine = simulate(loop.replace(self.state, candidate), params, x0, d, horizon, t_eval=t_eval)
        ref, got = reference[self.state.name], mine[self.state.name]
        err = float(np.max(np.abs(ref - got)) / max(np.max(np.abs(ref)), 1e-12))
        return Measurement(err, f"max |{self.state}| difference {err:.3g} (relative) over [0, {horizon:.3g}]")


@dataclass(frozen=True)
class FinalValue(NumericCheck):
    """The value of ``state`` after the transient, under the constant disturbance ``d``.

    Integrates from the drawn initial state (``<state>_0``, else random) to ``t = SETTLE/rate``
    (``rate``: the slowest non-zero decay rate of the numeric Jacobian at the operating point), or
    to ``horizon`` when the claim sets it (a number, or an expression in the parameters). Where
    the Jacobian does not describe the whole run (a loop with a saturation, ``Min``/``Max``, or
    another kink) the horizon is chosen from the simulation: doubled until the state moves by
    less than a tenth of the tolerance over the last doubling (at most :data:`MAX_DOUBLINGS`
    times, else the error is infinite, "not settled"). Error relative to ``max(1, |value|)``.

    Examples
    --------
    How ``first-order/p/constant-disturbance`` checks its quantity ``v_inf``: measured at one point
    of the admissible region, the derived form passes and a false one fails.

    >>> import numpy as np
    >>> import controlproofs as cp
    >>> claim = cp.get_claim("first-order/p/constant-disturbance")
    >>> q = claim.quantity("v_inf")
    >>> q.check
    FinalValue(state=v, tolerance=1e-06, horizon=None)
    >>> at = {'k_p': 2.5, 'd': 1.0}
    >>> bool(q.check.measure(claim.loop, q.derived, at, np.random.default_rng(0)).error <= q.check.tolerance)
    True
    >>> bool(q.check.measure(claim.loop, 2 * q.derived, at, np.random.default_rng(0)).error > q.check.tolerance)
    True
    """

    state: sp.Symbol
    tolerance: float = 1e-6
    horizon: object = None

    def measure(self, loop, candidate, params, rng):
        x0 = {x.name: params.get(f"{x.name}_0", rng.uniform(-2, 2)) for x in loop.states}
        d = params.get(loop.disturbance.name, 0.0)
        claimed = candidate_value(candidate, params).real
        if self.horizon is not None:
            t_end = candidate_value(sp.sympify(self.horizon), params).real
            if not (t_end > 0 and math.isfinite(t_end)):
                return Measurement(math.inf, f"the horizon {self.horizon} is {t_end:g} at this draw, not a positive time")
            measured = simulate(loop, params, x0, d, t_end, t_eval=[0.0, t_end])[self.state.name][-1]
        else:
            t_end = SETTLE / slowest_rate(loop, params)
            measured = simulate(loop, params, x0, d, t_end, t_eval=[0.0, t_end])[self.state.name][-1]
            if _kinked(loop):
                for _ in range(MAX_DOUBLINGS):
                    later = simulate(loop, params, x0, d, 2 * t_end, t_eval=[0.0, 2 * t_end])[self.state.name][-1]
                    settled = abs(later - measured) <= self.tolerance / 10 * max(1.0, abs(later))
                    t_end, measured = 2 * t_end, later
                    if settled:
                        break
                else:
                    return Measurement(math.inf, f"{self.state} had not settled by t = {t_end:.3g} "
                                       f"({self.state} = {measured:.9g}); set the claim's horizon")
        err = abs(measured - claimed) / max(1.0, abs(measured))
        return Measurement(err, f"{self.state}({t_end:.3g}) = {measured:.9g}, candidate {claimed:.9g}")


#: How many times :class:`FinalValue` doubles its horizon on a loop its Jacobian does not describe.
MAX_DOUBLINGS = 10


def _kinked(loop) -> bool:
    """Whether the loop has a saturation or another kink, where the Jacobian at one point does not
    give the decay of the whole run."""
    return any(sp.sympify(f).has(sp.Min, sp.Max, sp.Abs, sp.sign, sp.Heaviside, sp.Piecewise) for f in loop.rhs)


def _steady_window(loop, params, disturbance, omega, periods=2, per_period=128):
    t0 = SETTLE / slowest_rate(loop, params)
    period = 2 * math.pi / omega
    t0 = period * math.ceil(t0 / period)
    t_eval = np.linspace(t0, t0 + periods * period, periods * per_period + 1)
    traj = simulate(loop, params, None, disturbance, t_eval[-1], t_eval=t_eval)
    return traj, t_eval, period


@dataclass(frozen=True)
class SteadyAmplitude(NumericCheck):
    """The steady-state amplitude of ``state`` under ``d = D sin(omega t)``.

    After the transient (``SETTLE/rate``), the first Fourier coefficient over two whole periods
    (trapezoid rule, exact to rounding for a periodic signal) gives the amplitude.

    Examples
    --------
    How ``first-order/pi/time-varying`` checks its quantity ``amplitude``: measured at one point of
    the admissible region, the derived form passes and a false one fails.

    >>> import numpy as np
    >>> import controlproofs as cp
    >>> claim = cp.get_claim("first-order/pi/time-varying")
    >>> q = claim.quantity("amplitude")
    >>> q.check
    SteadyAmplitude(state=v, tolerance=1e-06)
    >>> at = {'k_p': 2.5, 'k_i': 2.25, 'D': 1.05, 'omega': 1.65}
    >>> bool(q.check.measure(claim.loop, q.derived, at, np.random.default_rng(0)).error <= q.check.tolerance)
    True
    >>> bool(q.check.measure(claim.loop, 2 * q.derived, at, np.random.default_rng(0)).error > q.check.tolerance)
    True
    """

    state: sp.Symbol
    tolerance: float = 1e-6

    def measure(self, loop, candidate, params, rng):
        omega = params["omega"]
        traj, ts, period = _steady_window(loop, params, sp.Symbol("D") * sp.sin(sp.Symbol("omega") * t), omega)
        x = traj[self.state.name][:-1]
        tt = ts[:-1]
        a = 2 * np.mean(x * np.sin(omega * tt))
        b = 2 * np.mean(x * np.cos(omega * tt))
        measured = math.hypot(a, b)
        claimed = candidate_value(candidate, params).real
        return Measurement(rel_error(measured, claimed), f"amplitude {measured:.9g}, candidate {claimed:.9g}")


@dataclass(frozen=True)
class UltimateBound(NumericCheck):
    """``limsup |state|`` over disturbances with ``|d| <= D``, and its tightness.

    Disturbances: ``D``, ``-D`` (constant: the worst case of a scalar linear loop) and
    ``D sin(w t)`` for a random ``w``. The measured limsup is the largest
    ``|state|`` after the transient. Error: the larger of the violation
    ``(largest limsup - candidate)`` and the slack ``(candidate - largest limsup)``, relative to
    the candidate, so a bound that is too small or too large fails.

    Examples
    --------
    How ``first-order/p/ultimate-bound`` checks its quantity ``bound``: measured at one point of the
    admissible region, the derived form passes and a false one fails.

    >>> import numpy as np
    >>> import controlproofs as cp
    >>> claim = cp.get_claim("first-order/p/ultimate-bound")
    >>> q = claim.quantity("bound")
    >>> q.check
    UltimateBound(state=v, tolerance=1e-06)
    >>> at = {'k_p': 2.5, 'D': 1.05, 'mu': 0.5}
    >>> bool(q.check.measure(claim.loop, q.derived, at, np.random.default_rng(0)).error <= q.check.tolerance)
    True
    >>> bool(q.check.measure(claim.loop, 2 * q.derived, at, np.random.default_rng(0)).error > q.check.tolerance)
    True
    """

    state: sp.Symbol
    tolerance: float = 1e-6

    def measure(self, loop, candidate, params, rng):
        D = params["D"]
        rate = slowest_rate(loop, params)
        t0 = SETTLE / rate
        window = 10.0 / rate
        w = rng.uniform(0.3, 3) * rate
        disturbances = [("constant d = D", D), ("constant d = -D", -D), (f"d = D sin({w:.4g} t)", D * sp.sin(w * t))]
        measured = []
        for name, d in disturbances:
            traj = simulate(loop, params, None, d, t0 + window, t_eval=np.linspace(t0, t0 + window, 200))
            values = np.abs(traj[self.state.name])
            j = int(np.argmax(values))
            measured.append((float(values[j]), name, float(traj.t[j])))
        worst, name, when = max(measured)
        claimed = candidate_value(candidate, params).real
        err = max(worst - claimed, claimed - worst) / max(abs(claimed), 1e-12)
        return Measurement(err, f"largest limsup |{self.state}| {worst:.9g} (under {name}, at t = {when:.4g}), "
                           f"candidate {claimed:.9g}")


@dataclass(frozen=True)
class LyapunovRadius(NumericCheck):
    """The radius beyond which ``V' <= -(1 - mu) W`` for every ``|d| <= D``, along a trajectory.

    ``W = -V'`` with ``d = 0`` is the nominal decrease. The loop is integrated from far outside
    under the worst constant disturbance ``d = D`` (for ``state > 0``) until ``V'(D) + (1 - mu) W``
    changes sign (event location); ``|state|`` there is the measured radius.

    Examples
    --------
    How ``first-order/p/ultimate-bound`` checks its quantity ``lyapunov_bound``: measured at one
    point of the admissible region, the derived form passes and a false one fails.

    >>> import numpy as np
    >>> import controlproofs as cp
    >>> claim = cp.get_claim("first-order/p/ultimate-bound")
    >>> q = claim.quantity("lyapunov_bound")
    >>> q.check
    LyapunovRadius(state=v, V=v**2/2, tolerance=1e-08)
    >>> at = {'k_p': 2.5, 'D': 1.05, 'mu': 0.5}
    >>> bool(q.check.measure(claim.loop, q.derived, at, np.random.default_rng(0)).error <= q.check.tolerance)
    True
    >>> bool(q.check.measure(claim.loop, 2 * q.derived, at, np.random.default_rng(0)).error > q.check.tolerance)
    True
    """

    state: sp.Symbol
    V: sp.Expr
    tolerance: float = 1e-8

    def measure(self, loop, candidate, params, rng):
        D, mu = params["D"], params["mu"]
        args = [t, *loop.states, loop.disturbance, *loop.parameters]
        Vdot = compile_expression(sp.diff(self.V, self.state) * loop.rate(self.state), args)
        p = [params[q.name] for q in loop.parameters]
        start = 100.0 * D / slowest_rate(loop, params)

        def gap(time, x):
            return Vdot(time, *x, D, *p) - (1 - mu) * Vdot(time, *x, 0.0, *p)
        gap.terminal, gap.direction = True, 0
        traj = simulate(loop, params, {self.state.name: start}, D, 200.0 / slowest_rate(loop, params), events=[gap])
        if not len(traj.events[0]):
            return Measurement(math.inf, "V' + (1 - mu) W never changed sign")
        measured = abs(float(traj.event_states[0][0][loop.states.index(self.state)]))
        claimed = candidate_value(candidate, params).real
        return Measurement(rel_error(measured, claimed), f"radius {measured:.10g}, candidate {claimed:.10g}")


@dataclass(frozen=True)
class DecayRate(NumericCheck):
    """The exponential decay rate of ``state`` with ``d = 0``: ``ln(x(T/2)/x(T))/(T/2)``.

    Examples
    --------
    How ``first-order/pd/ultimate-bound`` checks its quantity ``decay_rate``: measured at one point
    of the admissible region, the derived form passes and a false one fails.

    >>> import numpy as np
    >>> import controlproofs as cp
    >>> claim = cp.get_claim("first-order/pd/ultimate-bound")
    >>> q = claim.quantity("decay_rate")
    >>> q.check
    DecayRate(state=v, tolerance=1e-06)
    >>> at = {'k_p': 2.5, 'k_d': 0.75, 'D': 1.05, 'omega': 1.65}
    >>> bool(q.check.measure(claim.loop, q.derived, at, np.random.default_rng(0)).error <= q.check.tolerance)
    True
    >>> bool(q.check.measure(claim.loop, 2 * q.derived, at, np.random.default_rng(0)).error > q.check.tolerance)
    True
    """

    state: sp.Symbol
    tolerance: float = 1e-6

    def measure(self, loop, candidate, params, rng):
        T = 6.0 / fastest_rate(loop, params)
        traj = simulate(loop, params, {self.state.name: 1.0}, 0.0, T, t_eval=[T / 2, T])
        x = traj[self.state.name]
        measured = math.log(x[0] / x[1]) / (T / 2)
        claimed = candidate_value(candidate, params).real
        return Measurement(rel_error(measured, claimed), f"decay rate {measured:.9g}, candidate {claimed:.9g}")


@dataclass(frozen=True)
class Eigenvalues(NumericCheck):
    """The candidate eigenvalues against ``numpy.linalg.eigvals`` of the numeric Jacobian.

    Examples
    --------
    How ``double-integrator/position-only/eigenvalues`` checks its quantity ``eigenvalues``:
    measured at one point of the admissible region, the derived form passes and a false one fails.

    >>> import numpy as np
    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> claim = cp.get_claim("double-integrator/position-only/eigenvalues")
    >>> q = claim.quantity("eigenvalues")
    >>> q.check
    Eigenvalues(tolerance=1e-06)
    >>> at = {'k': 2.25}
    >>> bool(q.check.measure(claim.loop, q.derived, at, np.random.default_rng(0)).error <= q.check.tolerance)
    True
    >>> bool(q.check.measure(claim.loop, sp.Tuple(*[2 * e for e in q.derived]), at, np.random.default_rng(0)).error > q.check.tolerance)
    True
    """

    tolerance: float = 1e-6

    def measure(self, loop, candidate, params, rng):
        got = np.sort_complex(np.linalg.eigvals(loop_jacobian(loop, params)))
        items = list(candidate) if isinstance(candidate, sp.Tuple) else [candidate]
        claimed = np.sort_complex(np.array([candidate_value(e, params) for e in items]))
        if len(claimed) != len(got):
            return Measurement(math.inf, f"{len(claimed)} eigenvalue(s) given, the Jacobian has {len(got)}")
        err = float(np.max(np.abs(_match(got, claimed) - got)) / (1 + np.max(np.abs(got))))
        return Measurement(err, f"numeric eigenvalues {np.round(got, 8).tolist()}, candidate {np.round(claimed, 8).tolist()}")


def _match(reference: np.ndarray, values: np.ndarray) -> np.ndarray:
    """``values`` reordered to pair greedily with the nearest entries of ``reference``."""
    rest = list(values)
    out = []
    for r in reference:
        j = int(np.argmin([abs(r - v) for v in rest]))
        out.append(rest.pop(j))
    return np.array(out)


@dataclass(frozen=True)
class CharacteristicPolynomial(NumericCheck):
    """The candidate's monic coefficients against those of the numeric Jacobian's polynomial.

    Examples
    --------
    How ``first-order/pi/eigenvalues`` checks its quantity ``char_poly``: measured at one point of
    the admissible region, the derived form passes and a false one fails.

    >>> import numpy as np
    >>> import controlproofs as cp
    >>> claim = cp.get_claim("first-order/pi/eigenvalues")
    >>> q = claim.quantity("char_poly")
    >>> q.check
    CharacteristicPolynomial(var=s, tolerance=1e-06)
    >>> at = {'k_p': 1.0, 'k_i': 1.0}
    >>> bool(q.check.measure(claim.loop, q.derived, at, np.random.default_rng(0)).error <= q.check.tolerance)
    True
    >>> bool(q.check.measure(claim.loop, q.derived + 1, at, np.random.default_rng(0)).error > q.check.tolerance)
    True
    """

    var: sp.Symbol
    tolerance: float = 1e-6

    def measure(self, loop, candidate, params, rng):
        J = loop_jacobian(loop, params)
        got = np.real_if_close(np.poly(J))
        coeffs = sp.Poly(candidate, self.var).all_coeffs()
        claimed = np.array([candidate_value(c, params) for c in coeffs])
        if len(claimed) != len(got) or claimed[0] == 0:
            return Measurement(math.inf, f"degree {len(claimed) - 1}, the loop has order {len(got) - 1}")
        claimed = np.real_if_close(claimed / claimed[0])
        err = float(np.max(np.abs(claimed - got)) / (1 + np.max(np.abs(got))))
        return Measurement(err, f"numeric coefficients {np.round(got, 8).tolist()}, candidate {np.round(claimed, 8).tolist()}")


@dataclass(frozen=True)
class StabilityCondition(NumericCheck):
    """The candidate condition against numeric asymptotic stability (every eigenvalue in Re < 0).

    Runs on many draws (``draw_factor``) over a box that includes unstable gains, and at a share
    ``BOUNDARY_SHARE`` of them (chosen by the draw's seeded generator) also on the candidate's own boundaries (the draw moved onto ``g = 0`` of each relational), where
    a strict and a non-strict inequality differ: there the loop is marginal, which is not stable.
    An eigenvalue with ``|Re| <= MARGINAL`` (relative to the spectral radius; the finite-difference
    Jacobian is accurate to about 1e-10) counts as marginal. Error 1 at a point where the condition
    and the eigenvalues disagree, else 0.

    Examples
    --------
    How ``first-order/pi/eigenvalues`` checks its quantity ``hurwitz``: measured at one point of the
    admissible region, the derived form passes and a false one fails.

    >>> import numpy as np
    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> claim = cp.get_claim("first-order/pi/eigenvalues")
    >>> q = claim.quantity("hurwitz")
    >>> q.check
    StabilityCondition(tolerance=0.0, draw_factor=40)
    >>> at = {'k_p': 1.0, 'k_i': 1.0}
    >>> bool(q.check.measure(claim.loop, q.derived, at, np.random.default_rng(0)).error <= q.check.tolerance)
    True
    >>> bool(q.check.measure(claim.loop, sp.Not(q.derived), at, np.random.default_rng(0)).error > q.check.tolerance)
    True
    """

    tolerance: float = 0.0
    draw_factor: int = 40
    MARGINAL = 1e-7
    #: The share of draws also moved onto the candidate's boundaries (exact arithmetic is slow).
    BOUNDARY_SHARE = 0.15

    def measure(self, loop, candidate, params, rng):
        holds = condition_at(candidate, params)
        if holds is None:
            return Measurement(math.inf, f"the condition {candidate} has no truth value at this draw")
        on_boundary = boundary_draws(candidate, params) if rng.uniform() < self.BOUNDARY_SHARE else []
        for point, holds in [(params, holds)] + on_boundary:
            eig = np.linalg.eigvals(loop_jacobian(loop, point))
            top = float(np.max(eig.real))
            stable = top < -self.MARGINAL * (1 + float(np.max(np.abs(eig))))
            if holds != stable:
                # the point where they disagree is the one reported (a boundary point, not the draw)
                where = "" if point is params else " on its boundary"
                return Measurement(1.0, f"condition {holds}{where}, max Re(eig) {top:.6g}", tuple(point.items()))
        return Measurement(0.0, f"condition {holds}, max Re(eig) {top:.6g} (and on the condition's boundaries)")

    witness = "the eigenvalues"

    def describe(self, measurements) -> str:
        text = super().describe(measurements)
        return text + ", and on the boundaries" if text.startswith("agrees") else text


@dataclass(frozen=True)
class Peak(NumericCheck):
    """The largest ``|signal|`` along the free response (``d = 0``) from the drawn initial state.

    Examples
    --------
    How ``first-order/high-gain/control-peak`` checks its quantity ``u_peak``: measured at one point
    of the admissible region, the derived form passes and a false one fails.

    >>> import numpy as np
    >>> import controlproofs as cp
    >>> claim = cp.get_claim("first-order/high-gain/control-peak")
    >>> q = claim.quantity("u_peak")
    >>> q.check
    Peak(signal=-v/tau, tolerance=1e-06)
    >>> at = {'tau': 0.055, 'v_0': 1.0}
    >>> bool(q.check.measure(claim.loop, q.derived, at, np.random.default_rng(0)).error <= q.check.tolerance)
    True
    >>> bool(q.check.measure(claim.loop, 2 * q.derived, at, np.random.default_rng(0)).error > q.check.tolerance)
    True
    """

    signal: sp.Expr
    tolerance: float = 1e-6

    def measure(self, loop, candidate, params, rng):
        T = 10.0 / slowest_rate(loop, params)
        ts = np.concatenate([[0.0], np.geomspace(1e-6 * T, T, 2000)])
        traj = simulate(loop, params, None, 0.0, T, t_eval=ts)
        args = [t, *loop.states, loop.disturbance, *loop.parameters]
        g = compile_expression(self.signal, args)
        p = [params[q.name] for q in loop.parameters]
        measured = max(abs(g(tj, *traj.y[:, j], 0.0, *p)) for j, tj in enumerate(traj.t))
        claimed = candidate_value(candidate, params).real
        return Measurement(rel_error(measured, claimed), f"peak {measured:.9g}, candidate {claimed:.9g}")
