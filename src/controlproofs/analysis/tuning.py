"""Tuning rules: the ultimate gain and period of a loop under proportional control, derived from
the ``j omega`` crossing of its characteristic polynomial, and the Ziegler-Nichols gains that
follow from them.

Ziegler and Nichols, "Optimum settings for automatic controllers", *Trans. ASME* 64 (1942): the
closed-loop (ultimate sensitivity) method; the table as in Astrom and Hagglund, *Advanced PID
Control* (2006), sec. 6.2, and Ogata, *Modern Control Engineering*, 5th ed., sec. 8-2.
"""

from __future__ import annotations

import sympy as sp

from ..errors import DerivationError, InputError
from ..model import Step
from ..prose import maths
from .linear import s
from .result import Result

#: The closed-loop Ziegler-Nichols rule: (k_p/K_u, T_i/T_u, T_d/T_u) of each controller (None: no term).
ZIEGLER_NICHOLS = {"P": (sp.Rational(1, 2), None, None),
                   "PI": (sp.Rational(9, 20), sp.Rational(5, 6), None),
                   "PID": (sp.Rational(3, 5), sp.Rational(1, 2), sp.Rational(1, 8))}


def derive_ultimate_gain(char_poly: sp.Expr, gain: sp.Symbol, var: sp.Symbol = s) -> Result:
    """The ultimate gain ``K_u`` (the smallest positive value of ``gain`` at which the loop has a
    pair of poles on the imaginary axis), its frequency ``omega_u`` and period ``T_u = 2 pi/omega_u``,
    from ``char_poly`` (a polynomial in ``var`` and ``gain``) at ``var = j omega``: its real and
    imaginary parts both vanish there.

    Examples
    --------
    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> K = sp.Symbol("K", positive=True)
    >>> ultimate = cp.derive_ultimate_gain((cp.s + 1)**3 + K, K)
    >>> ultimate["K_u"], ultimate["omega_u"], ultimate["T_u"]
    (8, sqrt(3), 2*sqrt(3)*pi/3)
    """
    w = sp.Symbol("omega", positive=True)
    P = sp.expand(sp.sympify(char_poly).subs(var, sp.I * w))
    re, im = sp.expand(sp.re(P)), sp.expand(sp.im(P))
    steps = [Step("At $s = j omega$ the characteristic polynomial's real and imaginary parts vanish together on the "
                  "imaginary axis:", sp.Tuple(sp.Eq(re, 0), sp.Eq(im, 0)))]
    found = sp.solve([re, im], [gain, w], dict=True)
    crossings = []
    for sol in found:
        K, omega = sol.get(gain), sol.get(w)
        if K is None or omega is None or w in K.free_symbols:
            continue
        if K.is_positive and omega.is_positive:
            crossings.append((K, omega))
    if not crossings:
        raise DerivationError(f"{char_poly} has no crossing of the imaginary axis at a positive {gain}: the loop has "
                              "no ultimate gain (it is stable for every gain, or for none, or SymPy cannot tell which "
                              "crossing is positive for these parameters)")
    if len(crossings) > 1 and any(K.free_symbols for K, _ in crossings):
        raise DerivationError(f"{char_poly} crosses the imaginary axis at {len(crossings)} gains whose order depends on "
                              "the parameters: give them numbers")
    K_u, omega_u = min(crossings, key=lambda pair: float(pair[0]) if not pair[0].free_symbols else 0.0)
    steps.append(Step(f"The smallest positive {maths(gain)} that solves them, and its frequency:",
                      sp.Tuple(sp.Eq(sp.Symbol("K_u"), K_u), sp.Eq(sp.Symbol("omega_u"), omega_u))))
    T_u = sp.simplify(2 * sp.pi / omega_u)
    steps.append(Step("The period of the oscillation at the ultimate gain is", sp.Eq(sp.Symbol("T_u"), T_u)))
    return Result({"K_u": K_u, "omega_u": omega_u, "T_u": T_u}, tuple(steps))


def ziegler_nichols(K_u: sp.Expr, T_u: sp.Expr, controller: str = "PID") -> Result:
    """The closed-loop Ziegler-Nichols gains of a ``"P"``, ``"PI"`` or ``"PID"`` controller from the
    ultimate gain and period: ``k_p``, ``k_i = k_p/T_i`` and ``k_d = k_p T_d`` (0 where the
    controller has no such term), with ``T_i`` and ``T_d``. The rule's table: P ``k_p = K_u/2``;
    PI ``k_p = 0.45 K_u``, ``T_i = T_u/1.2``; PID ``k_p = 0.6 K_u``, ``T_i = T_u/2``, ``T_d = T_u/8``.

    Examples
    --------
    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> gains = cp.ziegler_nichols(8, 2 * sp.pi / sp.sqrt(3))
    >>> gains["k_p"], gains["k_i"], gains["k_d"]
    (24/5, 24*sqrt(3)/(5*pi), 2*sqrt(3)*pi/5)
    """
    if controller not in ZIEGLER_NICHOLS:
        raise InputError(f"ziegler_nichols: the controller is one of {', '.join(ZIEGLER_NICHOLS)}, not {controller!r}")
    return _from_table(ZIEGLER_NICHOLS[controller], sp.sympify(K_u), "K_u", sp.sympify(T_u), "T_u",
                       f"The closed-loop Ziegler-Nichols rule for a {controller} controller (Ziegler and Nichols, 1942)")


def _from_table(row, gain, gain_name: str, time, time_name: str, rule: str) -> Result:
    """A rule's row ``(k_p per gain, T_i per time, T_d per time)`` (None: no such term) applied to
    its gain and time: ``k_p``, ``k_i = k_p/T_i``, ``k_d = k_p T_d``, with the steps."""
    kp_ratio, ti_ratio, td_ratio = row
    k_p = kp_ratio * gain
    T_i = ti_ratio * time if ti_ratio is not None else sp.oo
    T_d = td_ratio * time if td_ratio is not None else sp.Integer(0)
    k_i = sp.simplify(k_p / T_i) if ti_ratio is not None else sp.Integer(0)
    k_d = sp.simplify(k_p * T_d)
    steps = [Step(f"{rule} sets $k_p = {kp_ratio} {gain_name}$" +
                  (f", $T_i = {ti_ratio} {time_name}$" if ti_ratio is not None else "") +
                  (f", $T_d = {td_ratio} {time_name}$" if td_ratio is not None else "") + ":",
                  sp.Tuple(sp.Eq(sp.Symbol("k_p"), k_p), sp.Eq(sp.Symbol("T_i"), T_i), sp.Eq(sp.Symbol("T_d"), T_d))),
             Step("With $k_i = k_p/T_i$ and $k_d = k_p T_d$, the gains are",
                  sp.Tuple(sp.Eq(sp.Symbol("k_i"), k_i), sp.Eq(sp.Symbol("k_d"), k_d)))]
    return Result({"k_p": k_p, "k_i": k_i, "k_d": k_d, "T_i": T_i, "T_d": T_d}, tuple(steps))


def derive_lambda_tuning(K: sp.Expr, tau: sp.Expr, theta: sp.Expr, lam: sp.Expr, var: sp.Symbol = s) -> Result:
    """The lambda (IMC) tuning of the plant ``K e^{-theta s}/(tau s + 1)`` for the closed loop
    ``e^{-theta s}/(lam s + 1)``: ``C = T/(P (1 - T))``, the delay in ``1 - T`` taken to first
    order (``e^{-theta s} = 1 - theta s``), is the PI controller ``k_p = tau/(K (lam + theta))``,
    ``k_i = k_p/tau`` (Rivera, Morari and Skogestad, 1986; Skogestad, *J. Process Control* 13, 2003).

    Examples
    --------
    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> K, tau, theta, lam = sp.symbols("K tau theta lambda", positive=True)
    >>> tuned = cp.derive_lambda_tuning(K, tau, theta, lam)
    >>> tuned["k_p"], tuned["k_i"]
    (tau/(K*(lambda + theta)), 1/(K*(lambda + theta)))
    """
    K, tau, theta, lam = (sp.sympify(x) for x in (K, tau, theta, lam))
    delay = sp.exp(-theta * var)
    P, T = K * delay / (tau * var + 1), delay / (lam * var + 1)
    C = sp.simplify(T / (P * (1 - T)))
    steps = [Step("The controller that makes the closed loop $T$ from the plant $P$ is $C = T/(P (1 - T))$:",
                  sp.Eq(sp.Symbol("C"), C))]
    first = sp.series(delay, var, 0, 2).removeO()
    steps.append(Step("To first order in $s$ the delay is", sp.Eq(delay, first)))
    C1 = sp.factor(sp.cancel((tau * var + 1) / (K * (lam * var + 1 - first))))
    steps.append(Step("With it the controller is", sp.Eq(sp.Symbol("C"), C1)))
    poly = sp.Poly(sp.cancel(C1 * var), var)
    k_i, k_p = (sp.simplify(poly.coeff_monomial(1)), sp.simplify(poly.coeff_monomial(var)))
    if poly.degree() != 1:
        raise DerivationError(f"the lambda tuning did not give a PI controller: {C1}")
    steps.append(Step("This is a PI controller $k_p + k_i/s$ with", sp.Tuple(sp.Eq(sp.Symbol("k_p"), k_p),
                                                                   sp.Eq(sp.Symbol("k_i"), k_i))))
    return Result({"k_p": k_p, "k_i": k_i, "T_i": sp.simplify(k_p / k_i)}, tuple(steps))


def derive_pole_placement(char_poly: sp.Expr, gains, desired: sp.Expr, var: sp.Symbol = s) -> Result:
    """The ``gains`` that make the loop's characteristic polynomial ``char_poly`` the ``desired``
    one (of the same degree, e.g. ``s^2 + 2 zeta omega_n s + omega_n^2``): their coefficients
    matched after both are made monic, and solved.

    Examples
    --------
    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> k_p, k_d = sp.symbols("k_p k_d", real=True)
    >>> zeta, omega = sp.symbols("zeta omega_n", positive=True)
    >>> placed = cp.derive_pole_placement(cp.s**2 + k_d*cp.s + k_p, [k_p, k_d], cp.s**2 + 2*zeta*omega*cp.s + omega**2)
    >>> placed["k_p"], placed["k_d"]
    (omega_n**2, 2*omega_n*zeta)
    """
    gains = list(gains)
    mine, theirs = sp.Poly(sp.expand(char_poly), var), sp.Poly(sp.expand(desired), var)
    if mine.degree() != theirs.degree():
        raise DerivationError(f"the desired polynomial has degree {theirs.degree()}, the loop's {mine.degree()}")
    a = [sp.cancel(c / mine.LC()) for c in mine.all_coeffs()]
    b = [sp.cancel(c / theirs.LC()) for c in theirs.all_coeffs()]
    equations = [sp.Eq(x, y) for x, y in zip(a[1:], b[1:])]
    steps = [Step("Matching the coefficients of the monic characteristic polynomials:", sp.Tuple(*equations))]
    solutions = sp.solve(equations, gains, dict=True)
    if len(solutions) != 1 or set(solutions[0]) != set(gains):
        raise DerivationError(f"the gains {', '.join(map(str, gains))} do not place the poles uniquely "
                              f"({len(solutions)} solutions)")
    sol = {g: sp.simplify(solutions[0][g]) for g in gains}
    steps.append(Step("The gains that solve them are", sp.Tuple(*[sp.Eq(g, v) for g, v in sol.items()])))
    return Result({g.name: v for g, v in sol.items()}, tuple(steps))


#: The step-response (open-loop) Ziegler-Nichols rule: (k_p a, T_i/L, T_d/L) of each controller.
ZIEGLER_NICHOLS_STEP = {"P": (sp.Integer(1), None, None),
                        "PI": (sp.Rational(9, 10), sp.Integer(3), None),
                        "PID": (sp.Rational(6, 5), sp.Integer(2), sp.Rational(1, 2))}


def derive_step_tangent(plant: sp.Expr, var: sp.Symbol = s) -> Result:
    """The steepest tangent of the unit-step response of ``plant`` ``G(s)`` (which must rise with
    an inflection, as a lag of order two or more does): the response ``y = L^{-1}{G/s}``, its
    inflection ``t_i`` (``y'' = 0``), the slope ``m = y'(t_i)``, and where the tangent meets the
    axes: ``L`` (the apparent dead time, on the time axis) and ``-a`` (on the vertical axis),
    ``a = m L``. These are the inputs of the step-response Ziegler-Nichols rule
    (:func:`ziegler_nichols_step`).

    Examples
    --------
    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> K, T = sp.symbols("K T", positive=True)
    >>> tangent = cp.derive_step_tangent(K / (T * cp.s + 1)**2)
    >>> tangent["a"], tangent["L"]
    (-K + 3*K*exp(-1), T*(3 - E))
    """
    t = sp.Symbol("t", positive=True)
    G = sp.sympify(plant)
    y = sp.simplify(sp.inverse_laplace_transform(sp.cancel(G / var), var, t))
    steps = [Step("The unit-step response is the inverse Laplace transform of $G(s)/s$:", sp.Eq(sp.Function("y")(t), y))]
    curvature = sp.simplify(sp.diff(y, t, 2))
    inflections = sorted((r for r in sp.solve(curvature, t) if r.is_positive),
                         key=lambda r: float(sp.N(r)) if not r.free_symbols else 0.0)
    if not inflections:
        raise DerivationError(f"the step response {y} has no inflection at a positive time: the tangent rule needs one "
                              "(a lag of order two or more)")
    t_i = inflections[0]
    steps.append(Step("Its curvature $y''$ first vanishes at the inflection", sp.Eq(sp.Symbol("t_i"), t_i)))
    slope = sp.simplify(sp.diff(y, t).subs(t, t_i))
    at = sp.simplify(y.subs(t, t_i))
    steps.append(Step("There the response and its slope are", sp.Tuple(sp.Eq(sp.Symbol("y_i"), at),
                                                                        sp.Eq(sp.Symbol("m"), slope))))
    a = sp.simplify(slope * t_i - at)
    L = sp.simplify(a / slope)
    steps.append(Step("The tangent $y_i + m (t - t_i)$ meets the vertical axis at $-a$ and the time axis at $L$:",
                      sp.Tuple(sp.Eq(sp.Symbol("a"), a), sp.Eq(sp.Symbol("L"), L))))
    return Result({"a": a, "L": L, "inflection": t_i, "slope": slope}, tuple(steps))


def ziegler_nichols_step(a: sp.Expr, L: sp.Expr, controller: str = "PID") -> Result:
    """The step-response Ziegler-Nichols gains from the steepest tangent's ``a`` and ``L``
    (:func:`derive_step_tangent`): P ``k_p = 1/a``; PI ``k_p = 0.9/a``, ``T_i = 3 L``; PID ``k_p =
    1.2/a``, ``T_i = 2 L``, ``T_d = L/2``; with ``k_i = k_p/T_i`` and ``k_d = k_p T_d``.

    Examples
    --------
    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> gains = cp.ziegler_nichols_step(sp.Rational(1, 10), sp.Rational(1, 4))
    >>> gains["k_p"], gains["k_i"], gains["k_d"]
    (12, 24, 3/2)
    """
    if controller not in ZIEGLER_NICHOLS_STEP:
        raise InputError(f"ziegler_nichols_step: the controller is one of {', '.join(ZIEGLER_NICHOLS_STEP)}, not "
                         f"{controller!r}")
    return _from_table(ZIEGLER_NICHOLS_STEP[controller], 1 / sp.sympify(a), "(1/a)", sp.sympify(L), "L",
                       f"The step-response Ziegler-Nichols rule for a {controller} controller")
