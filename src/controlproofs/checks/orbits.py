"""Checks along trajectories of planar loops: rates of a function, conserved quantities, periods,
modal coordinates, noise through a numerical differentiator, second-order parameters."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import sympy as sp

from ..model import ClosedLoop, t
from ..simulation import Trajectory, compile_expression, loop_jacobian, simulate, simulate_switching
from .base import Measurement, NumericCheck, candidate_value, fastest_rate, rel_error


def _states(loop, rng, params):
    return {x.name: params.get(f"{x.name}_0", rng.uniform(0.5, 2.0) * rng.choice([-1, 1])) for x in loop.states}


def _has_sign(loop: ClosedLoop) -> bool:
    return any(sp.sympify(f).has(sp.sign) for f in loop.rhs)


def _trajectory(loop, params, x0, t_end, samples=2001):
    if _has_sign(loop):
        return simulate_switching(loop, params, x0, 0, t_end, samples=samples)
    return simulate(loop, params, x0, 0.0, t_end, samples=samples, rtol=1e-12, atol=1e-14, method="DOP853")


def _along(expr, loop, params, traj):
    args = [t, *loop.states, *loop.parameters]
    fn = compile_expression(sp.sympify(expr).subs(loop.disturbance, 0), args, vectorized=True)
    p = [params[q.name] for q in loop.parameters]
    return np.broadcast_to(fn(traj.t, *traj.y[:len(loop.states)], *p), traj.t.shape).astype(complex)


@dataclass(frozen=True)
class RateAlongFlow(NumericCheck):
    """The candidate rate of ``F`` along the flow: ``F(x(t)) - F(x(0))`` against ``int_0^t rate``.

    The loop (``d = 0``) is integrated over ``20/rho`` (``rho``: the spectral radius, several
    periods of an oscillation) by ``DOP853`` with ``rtol = 1e-12``, augmented by ``q' = candidate(x)``, so the
    integral is as exact as the trajectory. An angle is unwrapped. Error relative to the largest
    of ``|F|`` and its change.

    Examples
    --------
    How ``double-integrator/position-only/polar`` checks its quantity ``r_dot``: measured at one
    point of the admissible region, the derived form passes and a false one fails.

    >>> import numpy as np
    >>> import controlproofs as cp
    >>> claim = cp.get_claim("double-integrator/position-only/polar")
    >>> q = claim.quantity("r_dot")
    >>> q.check
    RateAlongFlow(F=sqrt(k*x1**2 + x2**2), angle=False, tolerance=1e-08)
    >>> at = {'k': 2.25}
    >>> bool(q.check.measure(claim.loop, q.derived, at, np.random.default_rng(0)).error <= q.check.tolerance)
    True
    >>> bool(q.check.measure(claim.loop, q.derived + 1, at, np.random.default_rng(0)).error > q.check.tolerance)
    True
    """

    F: sp.Expr
    angle: bool = False
    tolerance: float = 1e-8

    def measure(self, loop, candidate, params, rng):
        q = sp.Dummy("q")
        augmented = ClosedLoop(loop.states + (q,), tuple(sp.sympify(f).subs(loop.disturbance, 0) for f in loop.rhs) +
                               (sp.sympify(candidate),), loop.disturbance, loop.parameters, loop.control, loop.plant,
                               loop.law, name=loop.name)
        x0 = _states(loop, rng, params) | {q.name: 0.0}
        T = 20.0 / fastest_rate(loop, params)
        traj = simulate(augmented, params, x0, 0.0, T, samples=1001, rtol=1e-12, atol=1e-14, method="DOP853")
        F = _along(self.F, loop, params, traj).real
        if self.angle:
            F = np.unwrap(F)
        change = F - F[0]
        scale = max(np.max(np.abs(change)), np.max(np.abs(F)), 1e-12)
        err = float(np.max(np.abs(change - traj[q.name])) / scale)
        return Measurement(err, f"F changed by {change[-1]:.10g} over [0, {T:.3g}], the candidate's integral "
                           f"{traj[q.name][-1]:.10g}")


@dataclass(frozen=True)
class Conserved(NumericCheck):
    """The candidate is the energy: constant along trajectories (``d = 0``) and normalised as one.

    Sign-based loops are integrated exactly by :func:`simulate_switching`; smooth ones with
    ``rtol = 1e-12``. Several periods (``t_end = 30`` or 20 over the spectral radius). A constant
    is conserved too, and so is any multiple of the energy, so the candidate is also evaluated at
    rest position (``position = 0``) for several speeds, where an energy is the kinetic
    ``velocity**2/2``. Error: the larger of the drift along the trajectory and the deviation from
    the kinetic energy, relative to the energy.

    Examples
    --------
    How ``double-integrator/relay`` checks its quantity ``energy``: measured at one point of the
    admissible region, the derived form passes and a false one fails.

    >>> import numpy as np
    >>> import controlproofs as cp
    >>> claim = cp.get_claim("double-integrator/relay")
    >>> q = claim.quantity("energy")
    >>> q.check
    Conserved(position=x1, velocity=x2, tolerance=1e-08)
    >>> at = {'k': 2.25}
    >>> bool(q.check.measure(claim.loop, q.derived, at, np.random.default_rng(0)).error <= q.check.tolerance)
    True
    >>> bool(q.check.measure(claim.loop, 2 * q.derived, at, np.random.default_rng(0)).error > q.check.tolerance)
    True
    """

    position: sp.Symbol
    velocity: sp.Symbol
    tolerance: float = 1e-8

    def measure(self, loop, candidate, params, rng):
        x0 = _states(loop, rng, params)
        T = 30.0 if _has_sign(loop) else 20.0 / fastest_rate(loop, params)
        traj = _trajectory(loop, params, x0, T)
        E = _along(candidate, loop, params, traj).real
        scale = max(abs(E[0]), 1e-12)
        drift = float(np.max(np.abs(E - E[0])) / scale)
        speeds = np.linspace(-2.0, 2.0, 9)
        at_rest = np.zeros((len(loop.states), len(speeds)))
        at_rest[loop.states.index(self.velocity)] = speeds
        rest = Trajectory(np.zeros(len(speeds)), traj.names, at_rest, "points", 0.0, 0.0, 0)
        kinetic = _along(candidate, loop, params, rest).real
        normal = float(np.max(np.abs(kinetic - speeds ** 2 / 2)) / max(scale, 1.0))
        crossings = sum(1 for s in getattr(traj, "switches", ()) if s[2] == "cross")
        return Measurement(max(drift, normal), f"relative drift {drift:.3g} over [0, {T:.3g}] ({crossings} switchings); "
                           f"at {self.position} = 0 it differs from {self.velocity}**2/2 by {normal:.3g}")


@dataclass(frozen=True)
class Period(NumericCheck):
    """The time between successive upward crossings of ``x = 0`` (event location), averaged.

    Examples
    --------
    How ``double-integrator/position-only/polar`` checks its quantity ``period``: measured at one
    point of the admissible region, the derived form passes and a false one fails.

    >>> import numpy as np
    >>> import controlproofs as cp
    >>> claim = cp.get_claim("double-integrator/position-only/polar")
    >>> q = claim.quantity("period")
    >>> q.check
    Period(state=x1, tolerance=1e-08)
    >>> at = {'k': 2.25}
    >>> bool(q.check.measure(claim.loop, q.derived, at, np.random.default_rng(0)).error <= q.check.tolerance)
    True
    >>> bool(q.check.measure(claim.loop, 2 * q.derived, at, np.random.default_rng(0)).error > q.check.tolerance)
    True
    """

    state: sp.Symbol
    tolerance: float = 1e-8

    def measure(self, loop, candidate, params, rng):
        i = loop.states.index(self.state)

        def up(time, x):
            return x[i]
        up.terminal, up.direction = False, 1
        T = 40.0 / fastest_rate(loop, params)
        traj = simulate(loop, params, _states(loop, rng, params), 0.0, T, events=[up], rtol=1e-12, atol=1e-14,
                        method="DOP853")
        times = traj.events[0]
        if len(times) < 3:
            return Measurement(math.inf, f"only {len(times)} upward crossings of {self.state} in [0, {T:.3g}]")
        measured = float(np.mean(np.diff(times)))
        claimed = candidate_value(candidate, params).real
        return Measurement(rel_error(measured, claimed), f"period {measured:.10g} over {len(times) - 1} cycles, "
                           f"candidate {claimed:.10g}")


@dataclass(frozen=True)
class ModalCoordinate(NumericCheck):
    """The candidate ``xi(x) = velocity - mu position`` evolves as ``xi(0) exp(lambda t)`` (``d = 0``).

    ``lambda`` is the numeric Jacobian's eigenvalue of ``branch`` (``"upper"``: the larger
    ``(Re, Im)``, the lecture's ``lambda1``; ``"lower"``: ``lambda2``), never fitted from the
    data, so the coordinate of the other mode fails. The lecture's coordinates have a unit
    coefficient on ``velocity``: it is measured by a finite difference of the candidate along the
    trajectory, so a multiple of the coordinate fails too. Error: the larger of the deviation from
    ``xi(0) exp(lambda t)`` relative to ``max |xi|`` and ``|d xi/d velocity - 1|``.

    Examples
    --------
    How ``double-integrator/pd/decoupling`` checks its quantity ``xi1``: measured at one point of
    the admissible region, the derived form passes and a false one fails.

    >>> import numpy as np
    >>> import controlproofs as cp
    >>> claim = cp.get_claim("double-integrator/pd/decoupling")
    >>> q = claim.quantity("xi1")
    >>> q.check
    ModalCoordinate(position=x1, velocity=x2, branch='upper', tolerance=1e-07)
    >>> at = {'k1': 2.25, 'k2': 2.25}
    >>> bool(q.check.measure(claim.loop, q.derived, at, np.random.default_rng(0)).error <= q.check.tolerance)
    True
    >>> bool(q.check.measure(claim.loop, 2 * q.derived, at, np.random.default_rng(0)).error > q.check.tolerance)
    True
    """

    position: sp.Symbol
    velocity: sp.Symbol
    branch: str = "upper"
    tolerance: float = 1e-7

    def measure(self, loop, candidate, params, rng):
        T = 3.0 / fastest_rate(loop, params)
        traj = simulate(loop, params, _states(loop, rng, params), 0.0, T, samples=301, rtol=1e-12, atol=1e-14,
                        method="DOP853")
        args = [t, *loop.states, *loop.parameters]
        fn = compile_expression(sp.sympify(candidate), args, vectorized=True)
        p = [complex(params[q.name]) for q in loop.parameters]
        y = traj.y.astype(complex)
        xi = np.broadcast_to(fn(traj.t.astype(complex), *y, *p), traj.t.shape)
        eig = sorted(np.linalg.eigvals(loop_jacobian(loop, params)), key=lambda z: (round(z.real, 9), z.imag))
        lam = eig[-1] if self.branch == "upper" else eig[0]
        scale = max(float(np.max(np.abs(xi))), 1e-12)
        err = float(np.max(np.abs(xi - xi[0] * np.exp(lam * traj.t))) / scale)
        bump = np.zeros_like(y)
        bump[loop.states.index(self.velocity)] = 1e-6
        slope = (np.broadcast_to(fn(traj.t.astype(complex), *(y + bump), *p), traj.t.shape) - xi) / 1e-6
        unit = float(np.max(np.abs(slope - 1)))
        return Measurement(max(err, unit), f"deviation from xi(0) exp(lambda t) with lambda = "
                           f"{complex(np.round(lam, 8))}: {err:.3g}; d xi/d {self.velocity} - 1: {unit:.3g}")


@dataclass(frozen=True)
class DifferentiatedNoise(NumericCheck):
    """Noise ``n(t)`` on the measurement of ``measured``, through a numerical differentiator.

    The loop is simulated (``d = 0``); ``y = measured + n`` is differentiated numerically by the
    five-point central difference with step ``h = 1e-3/omega`` (error ``O((omega h)^4)``). The
    law is evaluated on ``(y, y')`` and on the true ``(measured, rate_of)``. ``part`` says what is
    measured: ``"gain"`` (amplitude of ``y' - rate_of`` over that of ``n``), ``"derivative"`` (of the
    law's derivative term), ``"law"`` (of the whole law's error). Amplitudes are first Fourier
    coefficients over two whole periods.

    Examples
    --------
    How ``double-integrator/differentiator-noise`` checks its quantity ``gain``: measured at one
    point of the admissible region, the derived form passes and a false one fails.

    >>> import numpy as np
    >>> import controlproofs as cp
    >>> claim = cp.get_claim("double-integrator/differentiator-noise")
    >>> q = claim.quantity("gain")
    >>> q.check
    DifferentiatedNoise(measured=x1, rate_of=x2, noise=a*sin(omega*t), omega=omega, part='gain', tolerance=1e-06)
    >>> at = {'k1': 2.25, 'k2': 2.25, 'a': 0.051, 'omega': 27.5}
    >>> bool(q.check.measure(claim.loop, q.derived, at, np.random.default_rng(0)).error <= q.check.tolerance)
    True
    >>> bool(q.check.measure(claim.loop, 2 * q.derived, at, np.random.default_rng(0)).error > q.check.tolerance)
    True
    """

    measured: sp.Symbol
    rate_of: sp.Symbol
    noise: sp.Expr
    omega: sp.Symbol
    part: str
    tolerance: float = 1e-6

    def measure(self, loop, candidate, params, rng):
        w = params[self.omega.name]
        h = 1e-3 / w
        ts = np.linspace(0, 4 * math.pi / w, 801)
        traj = simulate(loop, params, _states(loop, rng, params), 0.0, float(ts[-1] + 3 * h), dense=True,
                        rtol=1e-12, atol=1e-14, method="DOP853")[1]
        i, j = loop.states.index(self.measured), loop.states.index(self.rate_of)
        noise = compile_expression(self.noise, [t] + [sp.Symbol(n) for n in params], vectorized=True)
        nval = lambda tt: noise(tt, *params.values())  # noqa: E731
        y = lambda tt: traj(tt)[i] + nval(tt)  # noqa: E731
        ts_in = ts + 2 * h
        y_dot = (-y(ts_in + 2 * h) + 8 * y(ts_in + h) - 8 * y(ts_in - h) + y(ts_in - 2 * h)) / (12 * h)
        true = traj(ts_in)
        law = loop.law.control
        args = [*loop.states, *loop.parameters]
        u = compile_expression(law, args, vectorized=True)
        p = [params[q.name] for q in loop.parameters]
        if self.part == "gain":
            err_signal = y_dot - true[j]
            reference = nval(ts_in)
            measured = _amplitude(err_signal, ts_in, w) / _amplitude(reference, ts_in, w)
        else:
            measured_state = true.copy()
            measured_state[i] = y(ts_in)
            measured_state[j] = y_dot
            if self.part == "derivative":
                only = true.copy()
                only[j] = y_dot
                err_signal = u(*only, *p) - u(*true, *p)
            else:
                err_signal = u(*measured_state, *p) - u(*true, *p)
            measured = _amplitude(err_signal, ts_in, w)
        claimed = candidate_value(candidate, params).real
        return Measurement(rel_error(measured, claimed), f"{self.part} amplitude {measured:.9g}, candidate {claimed:.9g}")


def _amplitude(signal, ts, w):
    x, tt = signal[:-1], ts[:-1]
    return math.hypot(2 * np.mean(x * np.sin(w * tt)), 2 * np.mean(x * np.cos(w * tt)))


@dataclass(frozen=True)
class SecondOrderParameter(NumericCheck):
    """``omega_n = sqrt(lambda1 lambda2)`` or ``zeta = -(lambda1 + lambda2)/(2 omega_n)`` from the
    eigenvalues of the numeric Jacobian.

    Examples
    --------
    How ``double-integrator/pd/eigenvalues`` checks its quantity ``omega_n``: measured at one point
    of the admissible region, the derived form passes and a false one fails.

    >>> import numpy as np
    >>> import controlproofs as cp
    >>> claim = cp.get_claim("double-integrator/pd/eigenvalues")
    >>> q = claim.quantity("omega_n")
    >>> q.check
    SecondOrderParameter(which='omega_n', tolerance=1e-06)
    >>> at = {'k1': 1.0, 'k2': 1.0}
    >>> bool(q.check.measure(claim.loop, q.derived, at, np.random.default_rng(0)).error <= q.check.tolerance)
    True
    >>> bool(q.check.measure(claim.loop, 2 * q.derived, at, np.random.default_rng(0)).error > q.check.tolerance)
    True
    """

    which: str
    tolerance: float = 1e-6

    def measure(self, loop, candidate, params, rng):
        lam = np.linalg.eigvals(loop_jacobian(loop, params))
        wn = math.sqrt(abs((lam[0] * lam[1]).real))
        measured = wn if self.which == "omega_n" else -(lam[0] + lam[1]).real / (2 * wn)
        claimed = candidate_value(candidate, params).real
        return Measurement(rel_error(measured, claimed), f"{self.which} {measured:.9g}, candidate {claimed:.9g}")
