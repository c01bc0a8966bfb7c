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
    kp_ratio, ti_ratio, td_ratio = ZIEGLER_NICHOLS[controller]
    K_u, T_u = sp.sympify(K_u), sp.sympify(T_u)
    k_p = kp_ratio * K_u
    T_i = ti_ratio * T_u if ti_ratio is not None else sp.oo
    T_d = td_ratio * T_u if td_ratio is not None else sp.Integer(0)
    k_i = sp.simplify(k_p / T_i) if ti_ratio is not None else sp.Integer(0)
    k_d = sp.simplify(k_p * T_d)
    steps = [Step(f"The closed-loop Ziegler-Nichols rule for a {controller} controller (Ziegler and Nichols, 1942) "
                  f"sets $k_p = {kp_ratio} K_u$" +
                  (f", $T_i = {ti_ratio} T_u$" if ti_ratio is not None else "") +
                  (f", $T_d = {td_ratio} T_u$" if td_ratio is not None else "") + ":",
                  sp.Tuple(sp.Eq(sp.Symbol("k_p"), k_p), sp.Eq(sp.Symbol("T_i"), T_i), sp.Eq(sp.Symbol("T_d"), T_d))),
             Step("With $k_i = k_p/T_i$ and $k_d = k_p T_d$, the gains are",
                  sp.Tuple(sp.Eq(sp.Symbol("k_i"), k_i), sp.Eq(sp.Symbol("k_d"), k_d)))]
    return Result({"k_p": k_p, "k_i": k_i, "k_d": k_d, "T_i": T_i, "T_d": T_d}, tuple(steps))
