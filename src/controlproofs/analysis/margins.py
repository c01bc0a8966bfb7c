"""Gain and phase margins of a loop transfer function ``L(s)``, derived on the imaginary axis.

With ``L = N/D`` at ``s = j omega``: the gain crossover solves ``|N(j omega)|^2 = |D(j omega)|^2``
(a polynomial in ``omega``), the phase crossover ``Im(N(j omega) D(-j omega)) = 0`` with the real
part negative; the gain margin is ``1/|L(j omega_180)|`` and the phase margin ``pi + arg
L(j omega_c)``. Astrom and Murray, *Feedback Systems*, 2nd ed., sec. 10.3 (stability margins);
Ogata, *Modern Control Engineering*, 5th ed., sec. 7-6.
"""

from __future__ import annotations

import sympy as sp

from ..errors import DerivationError
from ..model import Step
from ..prose import maths
from .linear import s
from .result import Result


def _positive_roots(poly: sp.Expr, w: sp.Symbol) -> list | None:
    """The positive real roots of a polynomial in ``w``, exact, smallest first; None when a
    root's sign or the roots' order depends on the parameters in a way SymPy does not decide
    (the crossing has no closed form)."""
    found = sp.solve(sp.expand(poly), w)
    roots = []
    for r in found:
        if r.free_symbols - {w}:
            if r.is_positive:
                roots.append(r)
            elif r.is_positive is None and not (r.is_real is False or r.is_nonpositive):
                return None
            continue
        value = sp.N(r, 30)
        if abs(sp.im(value)) < 1e-25 and sp.re(value) > 0:
            roots.append(sp.re(sp.simplify(r)) if sp.im(r) != 0 else sp.simplify(r))
    if len(roots) > 1 and any(r.free_symbols for r in roots):
        return None
    return sorted(roots, key=lambda r: float(sp.N(r)) if not r.free_symbols else 0.0)


def derive_margins(open_loop: sp.Expr, var: sp.Symbol = s) -> Result:
    """The stability margins of the loop transfer function ``open_loop`` ``L(s)`` (numbers, or
    parameters where SymPy solves the crossover equations): ``phase_crossover`` ``omega_180`` and
    ``gain_margin`` ``1/|L(j omega_180)|`` (``oo`` when the phase never reaches -180 degrees);
    ``gain_crossover`` ``omega_c`` and ``phase_margin`` ``pi + arg L(j omega_c)`` in radians
    (``phase_margin_degrees`` beside it). The first crossing of each kind is taken.

    Examples
    --------
    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> k = sp.Symbol("k", positive=True)
    >>> margins = cp.derive_margins(k / (cp.s * (cp.s + 1) * (cp.s + 2)))
    >>> margins["phase_crossover"], margins["gain_margin"]
    (sqrt(2), 6/k)
    """
    w = sp.Symbol("omega", positive=True)
    L = sp.cancel(sp.together(sp.sympify(open_loop)))
    num, den = sp.fraction(L)
    N, D = sp.expand(num.subs(var, sp.I * w)), sp.expand(den.subs(var, sp.I * w))
    Nc, Dc = sp.expand(num.subs(var, -sp.I * w)), sp.expand(den.subs(var, -sp.I * w))
    cross = sp.expand(N * Dc)  # L(j w) |D|^2: its argument is L's
    re, im = sp.expand(sp.re(cross)), sp.expand(sp.im(cross))
    steps = [Step("On the imaginary axis $s = j omega$, $L(j omega) |D(j omega)|^2 = N(j omega) D(-j omega)$, whose "
                  "real and imaginary parts are", sp.Tuple(re, im))]
    figures = {}
    phase = _positive_roots(im, w)
    phase = None if phase is None else [r for r in phase if _negative(re.subs(w, r))]
    if phase is None:
        steps.append(Step("The phase crossover has no closed form in the parameters: give them numbers."))
    elif phase:
        w180 = phase[0]
        gm = sp.simplify(1 / sp.Abs(L.subs(var, sp.I * w180)))
        steps.append(Step("The phase first reaches -180 degrees (imaginary part 0, real part negative) at",
                          sp.Eq(sp.Symbol("omega_180"), w180)))
        steps.append(Step(f"where {maths(sp.Eq(sp.Symbol('GM'), sp.Symbol('1') / sp.Symbol('|L|')))}:",
                          sp.Eq(sp.Symbol("GM"), gm)))
        figures.update(phase_crossover=w180, gain_margin=gm)
    else:
        steps.append(Step("The phase never reaches -180 degrees at a positive frequency: the gain margin is infinite."))
        figures.update(phase_crossover=sp.nan, gain_margin=sp.oo)
    magnitude = sp.expand(N * Nc - D * Dc)
    gain = _positive_roots(magnitude, w)
    if gain is None:
        steps.append(Step("The gain crossover has no closed form in the parameters: give them numbers."))
    elif gain:
        wc = gain[0]
        value = L.subs(var, sp.I * wc)
        pm = sp.simplify(sp.pi + sp.arg(sp.simplify(value)))
        pm = pm - 2 * sp.pi if float(sp.N(pm)) > float(sp.N(sp.pi)) else pm
        steps.append(Step("The gain first crosses 1 where $|N(j omega)|^2 = |D(j omega)|^2$:", sp.Eq(magnitude, 0)))
        steps.append(Step("at", sp.Eq(sp.Symbol("omega_c"), wc)))
        steps.append(Step("The phase margin is $pi + arg L(j omega_c)$:", sp.Eq(sp.Symbol("PM"), pm)))
        figures.update(gain_crossover=wc, phase_margin=pm, phase_margin_degrees=sp.simplify(pm * 180 / sp.pi))
    else:
        steps.append(Step("The gain never crosses 1: the phase margin is not defined."))
        figures.update(gain_crossover=sp.nan, phase_margin=sp.nan, phase_margin_degrees=sp.nan)
    return Result(figures, tuple(steps))


def _negative(value) -> bool:
    value = sp.simplify(value)
    if value.is_negative is not None:
        return bool(value.is_negative)
    if value.free_symbols:
        raise DerivationError(f"the sign of {value} at the phase crossover depends on the parameters: give them numbers")
    return float(sp.N(value)) < 0


def derive_sensitivity_peak(open_loop: sp.Expr, var: sp.Symbol = s) -> Result:
    """The sensitivity peak ``M_s = max |S(j omega)|``, ``S = 1/(1 + L)``, of the loop around
    ``open_loop`` (numeric coefficients), and the frequency ``omega_s`` where it is reached: the
    critical points of ``|S(j omega)|^2`` (a ratio of polynomials in ``omega``) solved exactly,
    with the limits at 0 and infinity. ``1/M_s`` is the shortest distance from the Nyquist curve
    to -1 (Astrom and Murray, *Feedback Systems*, sec. 12.2).

    Examples
    --------
    >>> import controlproofs as cp
    >>> peak = cp.derive_sensitivity_peak(2 / (cp.s * (cp.s + 1) * (cp.s + 2)))
    >>> round(float(peak["M_s"]), 6), round(float(peak["omega_s"]), 6)
    (2.312314, 0.92529)
    """
    w = sp.Symbol("omega", positive=True)
    L = sp.cancel(sp.together(sp.sympify(open_loop)))
    if L.free_symbols - {var}:
        raise DerivationError(f"the sensitivity peak is derived for numbers: {L} has the parameters "
                              f"{', '.join(sorted(str(x) for x in L.free_symbols - {var}))}")
    num, den = sp.fraction(L)
    closed = sp.expand(num + den)

    def squared(p):
        return sp.expand(p.subs(var, sp.I * w) * p.subs(var, -sp.I * w))

    S2 = squared(den) / squared(closed)
    steps = [Step("With $L = N/D$, the sensitivity is $S = D/(D + N)$; on $s = j omega$ its squared magnitude is",
                  sp.Eq(sp.Symbol("|S|^2"), S2))]
    top, bottom = squared(den), squared(closed)
    critical = sp.Poly(sp.expand(sp.diff(top, w) * bottom - top * sp.diff(bottom, w)), w)
    candidates = [r for r in critical.real_roots() if r > 0]
    steps.append(Step("Its rate in $omega$ vanishes where", sp.Eq(critical.as_expr(), 0)))
    values = [(r, sp.sqrt(S2.subs(w, r))) for r in candidates]
    ends = [(sp.Integer(0), sp.sqrt(sp.limit(S2, w, 0))), (sp.oo, sp.sqrt(sp.limit(S2, w, sp.oo)))]
    best = max(values + ends, key=lambda pair: float(sp.N(pair[1], 30)))
    steps.append(Step("The largest of its values there and at $omega = 0$ and $omega -> oo$ is",
                      sp.Eq(sp.Symbol("M_s"), best[1])))
    return Result({"M_s": best[1], "omega_s": best[0]}, tuple(steps))


def derive_gang_of_four(plant: sp.Expr, controller: sp.Expr, var: sp.Symbol = s) -> Result:
    """The Gang of Four of the loop of ``plant`` ``P(s)`` under ``controller`` ``C(s)`` on the
    error: ``S = 1/(1 + PC)``, ``T = PC/(1 + PC)``, ``PS = P/(1 + PC)`` and ``CS = C/(1 + PC)``,
    each cancelled (Astrom and Murray, *Feedback Systems*, sec. 12.1). In a loop built with
    :func:`~controlproofs.pid` or :func:`~controlproofs.compensator`, ``T`` is the channel ``r -> y``,
    ``PS`` ``d -> y`` and ``CS`` ``r -> u``: :class:`~controlproofs.FrequencyResponse` checks each.

    Examples
    --------
    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> k = sp.Symbol("k", positive=True)
    >>> gang = cp.derive_gang_of_four(1 / (cp.s + 1), k)
    >>> gang["S"], gang["T"]
    ((s + 1)/(k + s + 1), k/(k + s + 1))
    """
    P, C = sp.sympify(plant), sp.sympify(controller)
    L = sp.cancel(P * C)
    gang = {"S": sp.cancel(1 / (1 + L)), "T": sp.cancel(L / (1 + L)), "PS": sp.cancel(P / (1 + L)),
            "CS": sp.cancel(C / (1 + L))}
    steps = (Step("With the loop transfer function", sp.Eq(sp.Symbol("L"), L)),
             Step("the sensitivity, the complementary sensitivity, the load sensitivity and the noise sensitivity are",
                  sp.Tuple(*[sp.Eq(sp.Symbol(k), v) for k, v in gang.items()])))
    return Result(dict(gang, L=L), steps)
