"""Checks of claims about ``tau -> 0``, as trends measured over a sweep of ``tau``."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp

from ..model import t
from ..simulation import compile_expression, control_along, loop_jacobian, simulate
from .base import Measurement, NumericCheck, candidate_value, rel_error

#: Errors of a numeric eigenvalue below this (relative) are round-off: the finite-difference
#: Jacobian is accurate to about 1e-10.
ROUND_OFF = 1e-8
#: The decade of the Tikhonov check: tau from 1e-2 down to 1e-3.
TAU_DECADE = (1e-2, 3e-3, 1e-3)


def _slope(xs, ys) -> float:
    return float(np.polyfit(np.log(xs), np.log(ys), 1)[0])


def _errors_against(loop, params, small, smalls, state, reduced, x0, disturbance, t_start, t_end, **tolerances):
    """``max |state(t) - reduced(t)|`` over ``[t_start, t_end]`` for each value of ``small``."""
    names = sorted(set(params) | {small.name} | {f"{k}_0" for k in x0})
    reduced = sp.sympify(reduced).subs(loop.disturbance, disturbance)  # d is the disturbance applied
    fn = compile_expression(reduced, [t] + [sp.Symbol(n) for n in names], vectorized=True)
    ts = np.linspace(t_start, t_end, 300)
    errors = []
    for eps in smalls:
        p = dict(params, **{small.name: eps}, **{f"{k}_0": v for k, v in x0.items()})
        traj = simulate(loop, p, x0, disturbance, t_end, t_eval=ts, **tolerances)
        ref = np.broadcast_to(fn(ts, *[p[n] for n in names]), ts.shape)
        errors.append(max(float(np.max(np.abs(traj[state.name] - ref))), 1e-300))
    return errors


@dataclass(frozen=True)
class ReducedSolution(NumericCheck):
    """The candidate reduced solution of ``state`` against the full loop as ``small -> 0``.

    For ``small`` in ``factors`` times the drawn value the full loop is integrated (LSODA, stiff
    as ``small -> 0``, ``rtol = 1e-8``: far below the errors measured, of order ``small``) under
    ``disturbance``; the error is the largest ``|state - candidate(t)|`` after the boundary layer
    (``t >= 20 small`` for the largest ``small``, the same window for all). The check passes when
    the log-log slope of the error against ``small`` is ``order`` within ``tolerance``: a wrong
    reduced model leaves an error that does not vanish (slope near 0).

    Examples
    --------
    How ``first-order/high-gain/order-reduction`` checks its quantity ``v_reduced``: measured at one
    point of the admissible region, the derived form passes and a false one fails.

    >>> import numpy as np
    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> claim = cp.get_claim("first-order/high-gain/order-reduction")
    >>> q = claim.quantity("v_reduced")
    >>> q.check
    ReducedSolution(state=v, small=tau, disturbance=D*cos(omega*t), order=1.0, factors=(1.0, 0.3, 0.1), t_end=4.0, tolerance=0.15)
    >>> at = {'tau': 0.011, 'D': 1.05, 'omega': 1.65, 'v_0': 1.0}
    >>> bool(q.check.measure(claim.loop, q.derived, at, np.random.default_rng(0)).error <= q.check.tolerance)
    True
    >>> bool(q.check.measure(claim.loop, q.derived + sp.exp(-cp.t), at, np.random.default_rng(0)).error > q.check.tolerance)
    True
    """

    state: sp.Symbol
    small: sp.Symbol
    disturbance: sp.Expr = sp.Integer(0)
    order: float = 1.0
    factors: tuple = (1.0, 0.3, 0.1)
    t_end: float = 4.0
    tolerance: float = 0.15

    def measure(self, loop, candidate, params, rng):
        x0 = {x.name: rng.uniform(0.5, 2) * rng.choice([-1, 1]) for x in loop.states}
        smalls = [params[self.small.name] * f for f in self.factors]
        errors = _errors_against(loop, params, self.small, smalls, self.state, candidate, x0, self.disturbance,
                                 20 * max(smalls), self.t_end, rtol=1e-8, atol=1e-11)
        slope = _slope(smalls, errors)
        return Measurement(abs(slope - self.order), f"errors {[f'{e:.3g}' for e in errors]} at "
                           f"{self.small} = {[f'{e:.3g}' for e in smalls]}: log-log slope {slope:.3f}")


@dataclass(frozen=True)
class EigenvalueSeries(NumericCheck):
    """A series in ``small`` for one branch of eigenvalues, against ``numpy.linalg.eigvals``.

    For ``small`` at the drawn value times ``(1, 1/3, 1/10)``, the numeric eigenvalue of the branch
    (``"slow"``: the smallest magnitude, ``"fast"``: the largest) is compared with the candidate.
    A series correct to ``O(small^order)`` leaves an error of slope ``order`` in ``small``; a wrong
    term leaves a smaller slope. Error: ``|slope - order|``.

    Examples
    --------
    How ``high-gain/eigenvalues`` checks its quantity ``slow``: measured at one point of the
    admissible region, the derived form passes and a false one fails.

    >>> import numpy as np
    >>> import controlproofs as cp
    >>> claim = cp.get_claim("high-gain/eigenvalues")
    >>> q = claim.quantity("slow")
    >>> q.check
    EigenvalueSeries(small=tau, branch='slow', order=2, tolerance=0.2)
    >>> at = {'k_p': 1.75, 'k_d': 2.0, 'tau': 0.013}
    >>> bool(q.check.measure(claim.loop, q.derived, at, np.random.default_rng(0)).error <= q.check.tolerance)
    True
    >>> bool(q.check.measure(claim.loop, 2 * q.derived, at, np.random.default_rng(0)).error > q.check.tolerance)
    True
    """

    small: sp.Symbol
    branch: str
    order: int
    tolerance: float = 0.2

    def measure(self, loop, candidate, params, rng):
        smalls, errors, floor = [], [], []
        for factor in (1.0, 1 / 3, 1 / 10):
            p = dict(params, **{self.small.name: params[self.small.name] * factor})
            eig = np.linalg.eigvals(loop_jacobian(loop, p))
            exact = min(eig, key=abs) if self.branch == "slow" else max(eig, key=abs)
            smalls.append(p[self.small.name])
            errors.append(max(abs(exact - candidate_value(candidate, p)), 1e-300))
            floor.append(ROUND_OFF * (1 + abs(exact)))
        if all(e <= f for e, f in zip(errors, floor)):
            return Measurement(0.0, f"errors {[f'{e:.3g}' for e in errors]} at {self.small} = "
                               f"{[f'{s:.3g}' for s in smalls]}: at round-off, more accurate than O({self.small}^"
                               f"{self.order})")
        slope = _slope(smalls, errors)
        return Measurement(max(self.order - slope, 0.0), f"errors {[f'{e:.3g}' for e in errors]} at {self.small} = "
                           f"{[f'{s:.3g}' for s in smalls]}: slope {slope:.3f} (at least {self.order} expected)")


@dataclass(frozen=True)
class VanishingAfterLayer(NumericCheck):
    """After the boundary layer, the distance to the candidate surface ``g = 0`` is ``O(small)``.

    The loop is integrated (LSODA, stiff as ``tau -> 0``) under ``disturbance`` from a random state;
    the distance ``|g(x(t))|/|grad g(x(t))|`` (invariant to a factor of ``g`` free of the states, as
    the symbolic comparison is) is measured at each ``tau`` in :data:`TAU_DECADE` over the same
    window after the boundary layer, ``t >= 20 max(tau)``. Error: ``|slope - 1|``.

    Examples
    --------
    How ``high-gain/singular-perturbation`` checks its quantity ``manifold``: measured at one point
    of the admissible region, the derived form passes and a false one fails.

    >>> import numpy as np
    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> claim = cp.get_claim("high-gain/singular-perturbation")
    >>> q = claim.quantity("manifold")
    >>> q.check
    VanishingAfterLayer(small=tau, disturbance=0, t_end=3.0, tolerance=0.15)
    >>> at = {'k_p': 1.75, 'k_d': 2.0, 'tau': 0.013}
    >>> bool(q.check.measure(claim.loop, q.derived, at, np.random.default_rng(0)).error <= q.check.tolerance)
    True
    >>> bool(q.check.measure(claim.loop, q.derived + sp.Symbol("x1", real=True), at, np.random.default_rng(0)).error > q.check.tolerance)
    True
    """

    small: sp.Symbol
    disturbance: sp.Expr = sp.Integer(0)
    t_end: float = 3.0
    tolerance: float = 0.15

    def measure(self, loop, candidate, params, rng):
        x0 = {x.name: rng.uniform(0.5, 1.5) * rng.choice([-1, 1]) for x in loop.states}
        smalls, values = [], []
        for eps in TAU_DECADE:
            p = dict(params, **{self.small.name: eps})
            ts = np.linspace(20 * max(TAU_DECADE), self.t_end, 300)
            traj = simulate(loop, p, x0, self.disturbance, self.t_end, t_eval=ts)
            g = sp.sympify(candidate)
            value = control_along(loop, p, traj, self.disturbance, expr=g)
            grad = np.sqrt(sum(control_along(loop, p, traj, self.disturbance, expr=sp.diff(g, x)) ** 2
                               for x in loop.states))
            smalls.append(eps)
            values.append(max(float(np.max(np.abs(value) / np.maximum(grad, 1e-300))), 1e-300))
        slope = _slope(smalls, values)
        return Measurement(abs(slope - 1), f"max |g| after the layer {[f'{v:.3g}' for v in values]} at tau = "
                           f"{list(TAU_DECADE)}: slope {slope:.3f}")


@dataclass(frozen=True)
class TikhonovSlope(NumericCheck):
    """The maximum error of the full solution against the reduced one, after the boundary layer.

    For ``tau`` in :data:`TAU_DECADE` the full loop is integrated (LSODA, ``rtol = 1e-10``) from a
    random state under ``disturbance``; the error is ``max |state(t) - reduced(t)|`` over the
    window after the boundary layer, ``t >= 20 max(tau)``, the same for every ``tau``. The candidate is the order of the error: the fitted log-log slope is compared
    with it (Khalil, Theorem 11.1).

    Examples
    --------
    How ``high-gain/tikhonov`` checks its quantity ``error_order``: measured at one point of the
    admissible region, the derived form passes and a false one fails.

    >>> import numpy as np
    >>> import controlproofs as cp
    >>> claim = cp.get_claim("high-gain/tikhonov")
    >>> q = claim.quantity("error_order")
    >>> q.check
    TikhonovSlope(state=x1, small=tau, reduced=x1_0*exp(-k_p*t/k_d), disturbance=0, t_end=4.0, tolerance=0.1)
    >>> at = {'k_p': 1.75, 'k_d': 2.0, 'tau': 0.013}
    >>> bool(q.check.measure(claim.loop, q.derived, at, np.random.default_rng(0)).error <= q.check.tolerance)
    True
    >>> bool(q.check.measure(claim.loop, 2 * q.derived, at, np.random.default_rng(0)).error > q.check.tolerance)
    True
    """

    state: sp.Symbol
    small: sp.Symbol
    reduced: sp.Expr
    disturbance: sp.Expr = sp.Integer(0)
    t_end: float = 4.0
    tolerance: float = 0.1

    def measure(self, loop, candidate, params, rng):
        x0 = {x.name: rng.uniform(0.5, 1.5) * rng.choice([-1, 1]) for x in loop.states}
        errors = _errors_against(loop, params, self.small, TAU_DECADE, self.state, self.reduced, x0, self.disturbance,
                                 20 * max(TAU_DECADE), self.t_end)
        slope = _slope(TAU_DECADE, errors)
        claimed = candidate_value(candidate, params).real
        return Measurement(abs(slope - claimed), f"max error {[f'{e:.3g}' for e in errors]} at tau = "
                           f"{list(TAU_DECADE)}: fitted slope {slope:.3f}, candidate order {claimed:g}")


@dataclass(frozen=True)
class InitialControl(NumericCheck):
    """The control at ``t = 0`` from the drawn initial state, and its peak staying ``|u_0| + O(1)``.

    The loop is simulated (d = 0) at the drawn ``tau`` and a tenth of it; the control is evaluated
    along each trajectory. Error: the relative difference between the candidate and ``u(0)``
    (at both ``tau``), plus a failure if ``peak - |u(0)|`` grows like ``1/tau``.

    Examples
    --------
    How ``high-gain/control-peak`` checks its quantity ``u_0``: measured at one point of the
    admissible region, the derived form passes and a false one fails.

    >>> import numpy as np
    >>> import controlproofs as cp
    >>> claim = cp.get_claim("high-gain/control-peak")
    >>> q = claim.quantity("u_0")
    >>> q.check
    InitialControl(small=tau, tolerance=1e-09)
    >>> at = {'k_p': 1.75, 'k_d': 2.0, 'tau': 0.013, 'x1_0': 1.0, 'x2_0': -0.5}
    >>> bool(q.check.measure(claim.loop, q.derived, at, np.random.default_rng(0)).error <= q.check.tolerance)
    True
    >>> bool(q.check.measure(claim.loop, 2 * q.derived, at, np.random.default_rng(0)).error > q.check.tolerance)
    True
    """

    small: sp.Symbol
    tolerance: float = 1e-9

    def measure(self, loop, candidate, params, rng):
        errs, excess = [], []
        for factor in (1.0, 0.1):
            p = dict(params, **{self.small.name: params[self.small.name] * factor})
            x0 = {x.name: p[f"{x.name}_0"] for x in loop.states}
            ts = np.concatenate([[0.0], np.geomspace(1e-7, 5.0, 3000)])
            traj = simulate(loop, p, x0, 0.0, 5.0, t_eval=ts)
            u = control_along(loop, p, traj)
            errs.append(rel_error(u[0], candidate_value(candidate, p).real))
            excess.append(float(np.max(np.abs(u)) - abs(u[0])))
        grows = excess[1] > 5 * max(excess[0], 1e-9) and excess[1] > 1.0
        err = max(errs) + (1.0 if grows else 0.0)
        return Measurement(err, f"u(0) matches to {max(errs):.2g}; peak - |u(0)| = {excess[0]:.4g} and {excess[1]:.4g} "
                           f"at tau and tau/10 (bounded)")
