"""Step-response figures: the closed forms of a second-order loop, and the steady-state errors of
a unity-feedback loop by the final-value theorem.

A loop whose characteristic polynomial is ``a_2 s^2 + a_1 s + a_0`` is read in the standard form
``s^2 + 2 zeta omega_n s + omega_n^2``; its unit-step response (of ``omega_n^2/(s^2 + 2 zeta
omega_n s + omega_n^2)``, no zero) is solved from its differential equation, and the peak time,
the overshoot and the settling time follow from it by SymPy: the first zero of ``y'``, the value
there, and the time the decay envelope takes to fall into the band. Ogata, *Modern Control
Engineering*, 5th ed., sec. 5-3 (transient-response specifications of second-order systems) and
sec. 5-8 (static error constants and the system type); Franklin, Powell and Emami-Naeini,
*Feedback Control of Dynamic Systems*, sec. 3.4.
"""

from __future__ import annotations

import sympy as sp

from ..errors import DerivationError
from ..model import Step
from ..prose import maths
from .linear import derive_second_order_form, s
from .result import Result

#: The band of the settling time, as a fraction of the final value (2 %).
SETTLING_BAND = sp.Rational(1, 50)


def derive_second_order_step(char_poly: sp.Expr, var: sp.Symbol = s, band: sp.Expr = SETTLING_BAND) -> Result:
    """The step-response figures of a loop with the characteristic polynomial ``char_poly`` (of
    degree 2) and no zero: ``omega_n``, ``zeta``, ``peak_time``, ``overshoot`` (a fraction of the
    final value) and ``settling_bound``, the time after which the response stays within ``band``
    of its final value. ``underdamped`` is the condition ``0 < zeta < 1`` they assume.

    The settling bound is exact: the response's distance from 1 is at most its envelope
    ``e^{-zeta omega_n t}/sqrt(1 - zeta^2)``. The textbook's ``4/(zeta omega_n)`` leaves out the
    factor ``1/sqrt(1 - zeta^2)`` and rounds ``ln 50 = 3.91`` up to 4; the steps say so.

    Examples
    --------
    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> k_p, k_d = sp.symbols("k_p k_d", positive=True)
    >>> figures = cp.derive_second_order_step(cp.s**2 + k_d*cp.s + k_p)
    >>> figures["peak_time"]
    2*pi/sqrt(-k_d**2 + 4*k_p)
    >>> figures["overshoot"]
    exp(-pi*k_d/sqrt(-k_d**2 + 4*k_p))
    """
    poly = sp.Poly(sp.expand(char_poly), var)
    if poly.degree() != 2:
        raise DerivationError(f"a second-order loop's figures need a polynomial of degree 2 in {var}, not degree "
                              f"{poly.degree()} ({char_poly})")
    form = derive_second_order_form(char_poly, var)
    omega_n, zeta = form["omega_n"], form["zeta"]
    t = sp.Symbol("t", positive=True)
    Z, W, Wd = sp.symbols("zeta omega_n omega_d", positive=True)
    steps = list(form.steps)
    y = sp.Function("y")
    ode = sp.Eq(y(t).diff(t, 2) + 2 * Z * W * y(t).diff(t) + (Z ** 2 * W ** 2 + Wd ** 2) * y(t), Z ** 2 * W ** 2 + Wd ** 2)
    response = sp.dsolve(ode, ics={y(0): 0, y(t).diff(t).subs(t, 0): 0}).rhs
    steps.append(Step("For $0 < zeta < 1$ its roots are $-zeta omega_n + j omega_d$ and $-zeta omega_n - j omega_d$, with",
                      sp.Eq(Wd, W * sp.sqrt(1 - Z ** 2))))
    steps.append(Step("The unit-step response from rest ($y(0) = y'(0) = 0$) solves", ode))
    steps.append(Step("Its solution is", sp.Eq(y(t), sp.expand(response))))
    rate = sp.simplify(response.diff(t))
    peaks = sorted(r for r in sp.solve(rate, t) if r.is_positive)
    if not peaks:
        raise DerivationError("the step response has no peak: SymPy found no positive zero of its rate")
    peak = peaks[0]
    steps.append(Step("Its rate is", sp.Eq(sp.Derivative(y(t), t), rate)))
    steps.append(Step("The rate first vanishes at the peak time", sp.Eq(sp.Symbol("t_p"), peak)))
    overshoot = sp.simplify(response.subs(t, peak) - 1)
    steps.append(Step("The overshoot is the value there less the final value 1:", sp.Eq(sp.Symbol("M_p"), overshoot)))
    envelope = sp.exp(-Z * W * t) / sp.sqrt(1 - Z ** 2)
    steps.append(Step("The response's distance from 1 is at most its envelope", envelope))
    settle = sp.solve(sp.Eq(envelope, band), t)
    if len(settle) != 1:
        raise DerivationError("the envelope's time to the band is not unique")
    settle = sp.expand_log(settle[0], force=True)
    steps.append(Step(f"The envelope is {maths(band)} of the final value at", sp.Eq(sp.Symbol("t_s"), settle)))
    textbook = sp.solve(sp.Eq(sp.exp(-Z * W * t), band), t)[0]
    steps.append(Step(f"Without the factor $1/sqrt(1 - zeta^2)$ this is {maths(textbook)}: the textbook's "
                      f"$4/(zeta omega_n)$, with $log({1 / band}) = {float(sp.log(1 / band)):.3g}$ rounded to 4, is an "
                      "estimate, not a bound."))
    at = {Wd: W * sp.sqrt(1 - Z ** 2)}
    values = {W: omega_n, Z: zeta}

    def in_parameters(expr):
        return sp.simplify(sp.sympify(expr).subs(at).subs(values))

    figures = {"omega_n": omega_n, "zeta": zeta, "peak_time": in_parameters(peak), "overshoot": in_parameters(overshoot),
               "settling_bound": in_parameters(settle)}
    underdamped = sp.And(zeta > 0, zeta < 1)
    steps.append(Step("The figures hold where the loop is underdamped:", underdamped))
    steps.append(Step("In the loop's parameters they are", sp.Tuple(*[sp.Eq(sp.Symbol(k), v) for k, v in figures.items()
                                                   if k not in ("omega_n", "zeta")])))
    return Result(dict(figures, underdamped=underdamped), tuple(steps))


def derive_steady_state_errors(open_loop: sp.Expr, var: sp.Symbol = s) -> Result:
    """The steady-state errors of the unity-feedback loop around ``open_loop`` ``L(s)`` (the
    error ``e = r - y``, ``E = R/(1 + L)``), by the final-value theorem: ``system_type`` (the
    number of poles of ``L`` at 0), ``K_p = lim L``, ``K_v = lim s L``, ``step_error = 1/(1 +
    K_p)`` and ``ramp_error = 1/K_v`` (0 or ``oo`` where the type makes them so). The theorem
    holds when the closed loop is stable; the step says so.

    Examples
    --------
    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> k = sp.Symbol("k", positive=True)
    >>> errors = cp.derive_steady_state_errors(k / (cp.s * (cp.s + 1)))
    >>> errors["system_type"], errors["step_error"], errors["ramp_error"]
    (1, 0, 1/k)
    """
    L = sp.cancel(sp.together(sp.sympify(open_loop)))
    num, den = sp.fraction(L)
    at_zero = 0
    while sp.expand(den).subs(var, 0) == 0 and den.has(var):
        den = sp.cancel(den / var)
        at_zero += 1
    steps = [Step(f"The open loop $L({var})$ has {at_zero} pole{'s' if at_zero != 1 else ''} at {maths(sp.Eq(var, 0))}: "
                  f"the loop is of type {at_zero}.", sp.Eq(sp.Function("L")(var), L))]
    E_step = sp.limit(var * (1 / var) / (1 + L), var, 0)
    E_ramp = sp.limit(var * (1 / var ** 2) / (1 + L), var, 0)
    K_p = sp.limit(L, var, 0)
    K_v = sp.limit(var * L, var, 0)
    e_step, e_ramp = sp.Symbol("e_step"), sp.Symbol("e_ramp")
    steps.append(Step(f"By the final-value theorem (the closed loop stable), the error to a unit step $R = 1/{var}$ is "
                      f"the limit as ${var} -> 0$ of ${var} E = 1/(1 + L)$; with {maths(sp.Eq(sp.Symbol('K_p'), K_p))}, "
                      "the limit of $L$,", sp.Eq(e_step, E_step)))
    steps.append(Step(f"To a unit ramp $R = 1/{var}^2$ it is the limit of $1/({var} + {var} L)$; with "
                      f"{maths(sp.Eq(sp.Symbol('K_v'), K_v))}, the limit of ${var} L$,", sp.Eq(e_ramp, E_ramp)))
    return Result({"system_type": sp.Integer(at_zero), "K_p": K_p, "K_v": K_v, "step_error": sp.simplify(E_step),
                   "ramp_error": sp.simplify(E_ramp)}, tuple(steps))
