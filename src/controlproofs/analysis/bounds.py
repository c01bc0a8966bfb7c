"""Ultimate bounds of a scalar loop ``x' = -a x + b d`` with ``|d| <= D``.

References
----------
H. K. Khalil, *Nonlinear Systems*, 3rd ed., 2002, sec. 4.8, Theorem 4.18 (ultimate boundedness
from a Lyapunov function); ch. 9 (non-vanishing perturbations).
"""

from __future__ import annotations

import sympy as sp

from ..errors import DerivationError
from ..model import ClosedLoop, Step, t
from ..prose import maths
from .conditions import is_positive_given, positives_of, simplify_given
from .result import Result, fresh_symbol, names_in


def _scalar_coefficients(loop: ClosedLoop, region):
    if len(loop.states) != 1:
        raise DerivationError(f"{loop.name}: a scalar bound needs one state, not {len(loop.states)}")
    (x,) = loop.states
    f = sp.expand(loop.rhs[0])
    a, b = -f.diff(x), f.diff(loop.disturbance)
    if sp.expand(f - (-a * x + b * loop.disturbance)) != 0 or a.has(x, loop.disturbance) or b.has(x):
        raise DerivationError(f"{loop.name}: not of the form x' = -a x + b d")
    a = simplify_given(a, positives_of(region))
    b = simplify_given(b, positives_of(region))
    return x, a, b


def bound_ultimate(loop: ClosedLoop, D: sp.Symbol, region: sp.Basic = sp.true) -> Result:
    """The exact worst-case ultimate bound ``limsup |x|`` over all ``|d| <= D``.

    From variation of constants, ``x(t) = exp(-a t) x_0 + int_0^t exp(-a (t - r)) b d(r) dr``;
    the integral is largest for ``d = D sign(b)``, which gives ``|b| D (1 - exp(-a t))/a``, and
    its limit is the bound. The constant ``d = D`` reaches it, so it is tight.

    Returns
    -------
    Result
        ``bound`` and ``decay_rate`` (``a``).

    Examples
    --------
    The exact ultimate bound of a scalar linear loop under ``|d| <= D``:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x, u, d = sp.symbols("x u d", real=True)
    >>> k, D = sp.symbols("k D", positive=True)
    >>> loop = cp.close_loop(cp.Plant((x,), (u + d,), u, d, name="integrator"), cp.Law(-k * x, (k,), name="P law"))
    >>> cp.bound_ultimate(loop, D)["bound"]
    D/k
    """
    x, a, b = _scalar_coefficients(loop, region)
    positive = positives_of(region)
    if is_positive_given(a, positive) is not True:
        raise DerivationError(f"{loop.name}: the decay rate {a} is not positive, so there is no bound")
    taken = names_in(loop, D) | {"t"}
    r = sp.Dummy("r", real=True)
    a_, b_ = fresh_symbol("a", taken), fresh_symbol("b", taken)
    A, B = sp.Symbol(a_.name, positive=True), sp.Symbol(f"|{b_.name}|", positive=True)
    d = loop.disturbance
    steps = [Step(f"The loop is ${x}' = -{a_} {x} + {b_} {d}$ with", sp.Tuple(sp.Eq(a_, a), sp.Eq(b_, b)))]
    forced = sp.Integral(sp.exp(-A * (t - r)) * B * D, (r, 0, t))
    value = forced.doit()
    steps.append(Step(f"Variation of constants; the forced part is largest for ${d} = {D} sign({b_})$:",
                      sp.Eq(forced, sp.factor_terms(value))))
    generic = sp.limit(value, t, sp.oo)
    steps.append(Step("As $t -> oo$ it tends to", generic))
    bound = simplify_given(generic.subs({A: a, B: sp.Abs(b)}), positive)
    steps.append(Step(f"The free part dies out, so with this loop's {maths(a_)} and {maths(b_)} the bound is", bound))
    steps.append(Step(f"The constant ${d} = {D} sign({b_})$ reaches it, so the bound is tight."))
    return Result({"bound": bound, "decay_rate": a}, tuple(steps),
                  references=("Khalil, Nonlinear Systems, ch. 9",))


def bound_ultimate_lyapunov(loop: ClosedLoop, D: sp.Symbol, mu: sp.Symbol, region: sp.Basic = sp.true) -> Result:
    """The Lyapunov estimate of the ultimate bound with ``V = x^2/2`` and fraction ``mu``.

    ``V' <= -a x^2 + |b| D |x| = -(1 - mu) a x^2 - mu a x^2 + |b| D |x|``, and the last two terms
    are ``<= 0`` for ``|x| >= rho = |b| D/(mu a)``; with ``alpha_1 = alpha_2 = r^2/2`` Theorem 4.18
    gives the ultimate bound ``alpha_1^-1(alpha_2(rho)) = rho``.

    Returns
    -------
    Result
        ``lyapunov_bound`` and ``V``.

    Examples
    --------
    Khalil's Lyapunov bound, with the fraction ``mu`` of the decrease kept:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x, u, d = sp.symbols("x u d", real=True)
    >>> k, D = sp.symbols("k D", positive=True)
    >>> loop = cp.close_loop(cp.Plant((x,), (u + d,), u, d, name="integrator"), cp.Law(-k * x, (k,), name="P law"))
    >>> mu = sp.Symbol("mu", positive=True)
    >>> cp.bound_ultimate_lyapunov(loop, D, mu)["lyapunov_bound"]
    D/(k*mu)
    """
    x, a, b = _scalar_coefficients(loop, region)
    positive = positives_of(region)
    taken = names_in(loop, D, mu) | {"t"}
    radius = fresh_symbol("r", taken, positive=True)
    V_, rho_ = fresh_symbol("V", taken), fresh_symbol("rho", taken)
    r, d = radius, loop.disturbance
    V = x ** 2 / 2
    Vdot = sp.expand(V.diff(x) * loop.rhs[0])
    steps = [Step(f"Take ${V_} = {x}^2/2$; along the loop", sp.Eq(sp.Symbol(f"{V_}_dot"), Vdot))]
    worst = sp.expand(-a * radius ** 2 + sp.Abs(b) * D * radius)
    steps.append(Step(f"With $|{d}| <= {D}$ and ${r} = |{x}|$, the rate ${V_}'$ is at most", worst))
    split = -(1 - mu) * a * radius ** 2 + (-mu * a * radius ** 2 + sp.Abs(b) * D * radius)
    steps.append(Step(f"Split off the fraction {maths(mu)} of the decrease:", split))
    roots = [simplify_given(q, positive) for q in sp.solve(-mu * a * radius ** 2 + sp.Abs(b) * D * radius, radius)]
    rho = next((q for q in roots if q != 0), None)
    if rho is None:
        raise DerivationError(f"{loop.name}: no positive radius beyond which {V_} decreases")
    steps.append(Step(f"The bracket is not positive for ${r} >= {rho_}$, with", sp.Eq(rho_, rho)))
    alpha = sp.Lambda(radius, radius ** 2 / 2)
    bound = simplify_given(sp.solve(sp.Eq(alpha(radius), alpha(rho)), radius)[0], positive)
    steps.append(Step(f"With $alpha_1({r}) = alpha_2({r}) = {r}^2/2$, Theorem 4.18 bounds the state by the inverse of "
                      f"$alpha_1$ at $alpha_2({rho_})$, which is",
                      bound))
    return Result({"lyapunov_bound": bound, "V": V}, tuple(steps),
                  references=("Khalil, Nonlinear Systems, sec. 4.8, Theorem 4.18",))
