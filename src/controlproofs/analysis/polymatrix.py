"""Linear algebra on polynomial entries: characteristic polynomials and transfer functions over
SymPy's polynomial domains (``QQ``, ``ZZ[params]``, ``ZZ(params)``), not by generic elimination
on expressions.

A closed loop's matrices hold rational functions of its parameters (a realisation's
``a_i/a_n``, a solved loop's ``1/(1 + k_d)``). ``DomainMatrix`` keeps them as elements of the
field of rational functions of the parameters, where each operation is exact and normalised,
and Berkowitz's algorithm (division free) gives ``det(sI - A)`` (SymPy's
``DomainMatrix.charpoly``); the polynomial returned is that determinant's numerator in lowest
terms. The transfer function of a single-input, single-output realisation then follows from two
such determinants by the matrix determinant lemma,
``C (sI - A)^-1 B = det(sI - A + B C)/det(sI - A) - 1``, its common factors cancelled in
``K[s]`` (one variable over the parameters' field), which stays small.

Entries the polynomial domains cannot hold (``sqrt(k)``, ``Abs``) fall back to SymPy's
expression algebra, which is right but does not scale.

References
----------
S. J. Berkowitz, "On computing the determinant in small parallel time using a small number of
processors", *Information Processing Letters* 18(3), 1984.
T. Kailath, *Linear Systems*, Prentice Hall, 1980, sec. 2.1 (realisations), sec. 6.2 (the
determinant lemma for transfer functions).
"""

from __future__ import annotations

import sympy as sp
from sympy.polys.matrices import DomainMatrix


def _domain_matrices(*matrices):
    """The matrices as ``DomainMatrix`` over one domain of rational functions or polynomials, or
    None when their entries need SymPy's expression domain."""
    try:
        converted = [DomainMatrix.from_Matrix(M) for M in matrices]
    except (sp.PolificationFailed, sp.GeneratorsNeeded, ValueError, TypeError, NotImplementedError):
        return None
    domain = converted[0].domain
    for M in converted[1:]:
        domain = domain.unify(M.domain)
    if domain.is_EX or domain.is_EXRAW or domain.is_RealField or domain.is_ComplexField:
        return None
    return [M.convert_to(domain) for M in converted]


def _expression(coefficients, domain, var) -> tuple:
    """``(polynomial, denominator)``: the polynomial in ``var`` with these coefficients (highest
    first, in ``domain``), its denominators cleared, primitive (no factor common to all its
    coefficients), as SymPy expressions."""
    poly = sp.Poly(list(coefficients), var, domain=domain)
    if domain.is_Field:
        den, poly = poly.clear_denoms(convert=True)
    else:
        den = sp.Integer(1)
    content, primitive = poly.primitive()
    return primitive.as_expr(), sp.sympify(den) / sp.sympify(content)


def characteristic_polynomial(A: sp.Matrix, var: sp.Symbol) -> tuple:
    """``(num, den)``: ``det(var I - A) = num/den`` in lowest terms, ``num`` a polynomial in
    ``var`` and ``den`` free of it (non-zero wherever ``A`` is defined).

    >>> k_p, k_d, s = sp.symbols("k_p k_d s")
    >>> characteristic_polynomial(sp.Matrix([[0, 1], [-k_p/(1 + k_d), 0]]), s)
    (k_d*s**2 + k_p + s**2, k_d + 1)
    """
    A = sp.Matrix(A)
    if A.rows == 0:
        return sp.Integer(1), sp.Integer(1)
    found = _domain_matrices(A)
    if found is None:
        num, den = sp.fraction(sp.factor(sp.together((var * sp.eye(A.rows) - A).det())))
        return sp.expand(num), den
    (M,) = found
    num, den = _expression(M.charpoly(), M.domain, var)
    return sp.expand(num), den


def _coprime_somewhere(num: sp.Poly, den: sp.Poly, var: sp.Symbol, tries: int = 2) -> bool:
    """Whether ``num`` and ``den`` are shown coprime in ``var`` at a random integer point of their
    parameters: a common factor of degree ``m`` in ``var`` stays a common factor of degree ``m`` at
    every point where the leading coefficients do not vanish, so a gcd of degree 0 there proves
    there is none. It replaces the multivariate gcd (seconds to minutes with ten parameters) by a
    univariate one over the rationals; when no point shows it, the caller computes the gcd."""
    import random

    params = sorted((num.free_symbols | den.free_symbols) - {var}, key=str)
    if not params:
        return False
    chooser = random.Random(len(params))  # reproducible: the same points every run
    num_e, den_e = num.as_expr(), den.as_expr()
    for _ in range(tries):
        point = {p: sp.Integer(chooser.randint(2, 97)) for p in params}
        try:
            pn, pd = sp.Poly(num_e.xreplace(point), var, domain="QQ"), sp.Poly(den_e.xreplace(point), var, domain="QQ")
        except (sp.PolynomialError, sp.CoercionFailed, ZeroDivisionError):
            continue
        if pn.degree() != num.degree() or pd.degree() != den.degree() or pn.is_zero:
            continue  # a leading coefficient vanishes there: that point proves nothing
        if pn.gcd(pd).degree() == 0:
            return True
    return False


def transfer_function(A: sp.Matrix, B: sp.Matrix, C: sp.Matrix, D, var: sp.Symbol) -> tuple:
    """``(num, den)`` of ``C (var I - A)^-1 B + D`` for one input and one output, cancelled:
    polynomials in ``var`` with no common factor.

    >>> s, k = sp.symbols("s k")
    >>> transfer_function(sp.Matrix([[-k]]), sp.Matrix([[1]]), sp.Matrix([[2]]), 0, s)
    (2, k + s)
    """
    A, B, C = sp.Matrix(A), sp.Matrix(B), sp.Matrix(C)
    D = sp.sympify(D)
    n = A.rows
    if n == 0 or C.is_zero_matrix or B.is_zero_matrix:
        return sp.fraction(sp.cancel(sp.together(D)))
    found = _domain_matrices(A, A - B * C, sp.Matrix([[D]]))
    if found is None:
        resolvent = var * sp.eye(n) - A
        expr = sp.cancel(sp.together((C * resolvent.adjugate() * B)[0, 0] / resolvent.det() + D))
        return sp.fraction(expr)
    open_, closed, feedthrough = found
    domain, d = open_.domain, feedthrough[0, 0].element
    P, Q = open_.charpoly(), closed.charpoly()  # det(sI - A), det(sI - A + BC)
    num = sp.Poly([Q[k] - P[k] + d * P[k] for k in range(n + 1)], var, domain=domain)
    den = sp.Poly(list(P), var, domain=domain)
    if not _coprime_somewhere(num, den, var):  # a common factor in s may exist: find it
        common = num.gcd(den)
        num, den = num.exquo(common), den.exquo(common)
    (n_expr, n_den), (d_expr, d_den) = _expression(num.all_coeffs(), domain, var), _expression(den.all_coeffs(),
                                                                                               domain, var)
    factor = sp.cancel(d_den / n_den)  # num/den = (n_expr/n_den)/(d_expr/d_den)
    top, bottom = sp.fraction(factor)
    return sp.expand(n_expr * top), sp.expand(d_expr * bottom)
