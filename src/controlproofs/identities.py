"""Identities decided at once, before the general simplifications: a polynomial identity in the
polynomial ring (``expand((x + y + z + 1)**30)`` against the power), two equations as the sets
where they hold (complex coefficients, ``|A| = |B|``, unions of equations), constants with inverse
trigonometric and hyperbolic functions (``atan(1/2)`` and ``pi/2 - atan(2)``), and every message
kept short (:func:`brief`). Each answers True (shown), False (shown not) or None (not decided
here), as the decisions of :mod:`controlproofs.symbolic` do.
"""

from __future__ import annotations

import sympy as sp


#: Characters of an expression a reason shows; a longer one is shown by its start and its size.
SHOWN = 200


def brief(expr) -> str:
    """An expression for a message: whole when short, else its start and its size (every message
    stays short, whatever the answer).

    >>> brief(sp.Symbol("x") + 1)
    'x + 1'
    """
    text = str(expr)
    if len(text) <= SHOWN:
        return text
    terms = len(sp.Add.make_args(expr)) if isinstance(expr, sp.Basic) else 0
    return f"{text[:SHOWN - 60]}... ({len(text):,} characters{f', {terms:,} terms' if terms > 1 else ''})"


def polynomial_identity(a, b, points=()):
    """``(True, None)`` or ``(False, point)`` when ``a`` and ``b`` are rational functions with exact
    coefficients (their difference's numerator, expanded as a polynomial, decides at once; the
    point, of small integers, is where it is exactly non-zero), None otherwise."""
    free = sorted(sp.sympify(a).free_symbols | sp.sympify(b).free_symbols, key=str)
    if not free or a.has(sp.Float) or b.has(sp.Float):
        return None
    try:
        polys = as_poly(a, free), as_poly(b, free)
        if None not in polys:  # polynomials, built in the polynomial ring (a power is a power there)
            poly, bottom = polys[0] - polys[1], sp.Poly(1, *free)
        else:
            if not (a.is_rational_function(*free) and b.is_rational_function(*free)):
                return None
            numer, denom = sp.fraction(sp.together(a - b))
            poly, bottom = sp.Poly(numer, *free), sp.Poly(denom, *free)
        if poly.is_zero:
            return True, None
        for point in points:  # the region's own points first, evaluated exactly in the ring
            if all(x in point for x in free):
                values = [sp.Rational(point[x]) if not isinstance(point[x], sp.Basic) else point[x] for x in free]
                if poly.eval(values) != 0 and bottom.eval(values) != 0:
                    return False, {x: point[x] for x in free}
        if points:
            return False, None
        for k in range(1, 60):
            point = {x: sp.Integer((k * (i + 3)) % 17 - 8) for i, x in enumerate(free)}
            point = {x: (abs(v) + 1 if x.is_positive or x.is_nonnegative else v) for x, v in point.items()}
            values = [point[x] for x in free]
            if poly.eval(values) != 0 and bottom.eval(values) != 0:
                return False, point
        return False, None
    except (sp.PolynomialError, ValueError, TypeError, NotImplementedError, ZeroDivisionError):
        return None


def _from_terms(expr, gens):
    """An expanded polynomial with rational coefficients as a :class:`~sympy.Poly`, read from its
    terms' exponents (far cheaper than the constructor's general reading); None for anything else."""
    index = {g: i for i, g in enumerate(gens)}
    terms: dict = {}
    for monomial, coeff in expr.as_coefficients_dict().items():
        if not coeff.is_Rational:
            return None
        exponents = [0] * len(gens)
        for base, power in monomial.as_powers_dict().items():
            if base == 1:
                continue
            if base not in index or not (power.is_Integer and power >= 0):
                return None
            exponents[index[base]] += int(power)
        key = tuple(exponents)
        terms[key] = terms.get(key, 0) + coeff
    return sp.Poly.from_dict(terms, *gens, domain="QQ")


def as_poly(expr, gens, depth: int = 0):
    """``expr`` as a :class:`~sympy.Poly` in ``gens`` with rational (or Gaussian) coefficients,
    built node by node in the ring, or None when it is not a polynomial."""
    if depth > 60:
        return None
    if not any(isinstance(p.base, sp.Add) for p in expr.atoms(sp.Pow)):  # read at once, term by term
        poly = _from_terms(expr, gens)
        if poly is not None:
            return poly
        if not expr.is_polynomial(*gens):
            return None
        poly = sp.Poly(expr, *gens)
        exact = poly.domain.is_ZZ or poly.domain.is_QQ or poly.domain.is_GaussianRing or poly.domain.is_GaussianField
        return poly if exact else None
    if expr.is_Number or expr is sp.I:
        return sp.Poly(expr, *gens, domain="QQ_I" if expr.has(sp.I) else "QQ")
    if isinstance(expr, sp.Symbol):
        return sp.Poly(expr, *gens, domain="QQ") if expr in gens else None
    if isinstance(expr, (sp.Add, sp.Mul)):
        parts = [as_poly(x, gens, depth + 1) for x in expr.args]
        if None in parts:
            return None
        out = parts[0]
        for p in parts[1:]:
            out = out + p if isinstance(expr, sp.Add) else out * p
        return out
    if isinstance(expr, sp.Pow) and expr.exp.is_Integer and expr.exp >= 0:
        base = as_poly(expr.base, gens, depth + 1)
        return None if base is None else _power(base, int(expr.exp))
    return None


def _power(base, n: int):
    """``base**n`` in the sparse ring: a power of a sum of few terms is many times faster there than
    in the dense representation :class:`~sympy.Poly` keeps."""
    from sympy.polys.rings import ring

    R = ring([str(g) for g in base.gens], base.domain)[0]
    power = R.from_dict(dict(base.as_dict())) ** n
    return sp.Poly.from_dict(dict(power), *base.gens, domain=base.domain)


_INVERSE = (sp.atan, sp.acot, sp.asin, sp.acos, sp.asinh, sp.acosh, sp.atanh, sp.acoth)


def equal_constants(a, b) -> bool:
    """Two constants shown equal: by their logarithmic forms, or (for angles) by equal tangents
    while they differ by less than pi, which the tangent's period leaves only equal."""
    a, b = sp.sympify(a), sp.sympify(b)
    if not (a.has(*_INVERSE) or b.has(*_INVERSE)):
        return False
    try:
        if not (a.free_symbols or b.free_symbols):  # numbers: 50 digits and the tangents, before logarithms
            if abs(complex(sp.N(a - b, 50))) > 1e-30:
                return False
            if sp.simplify(sp.expand_trig(sp.tan(a)) - sp.expand_trig(sp.tan(b))) == 0:
                return True
        return sp.simplify((a - b).rewrite(sp.log)) == 0
    except (TypeError, ValueError, NotImplementedError, AttributeError, ZeroDivisionError):
        return False


def numbers_apart(a, b):
    """``(a, b)`` as complex numbers when both are numbers that differ clearly at 30 digits (a
    root of a polynomial included), else None."""
    if isinstance(a, sp.Tuple) or not isinstance(a, sp.Expr) or not isinstance(b, sp.Expr):
        return None
    if a.free_symbols or b.free_symbols or a.has(sp.oo, -sp.oo, sp.zoo, sp.nan) or b.has(sp.oo, -sp.oo, sp.zoo, sp.nan):
        return None
    try:
        va, vb = complex(sp.N(a, 30)), complex(sp.N(b, 30))
    except (TypeError, ValueError, ZeroDivisionError):
        return None
    return (va, vb) if abs(va - vb) > 1e-20 * (1 + abs(vb)) else None


def _equation_polynomial(c):
    """``p`` with ``c`` the equation ``p = 0``: an equation (``|A| = |B|`` of real ``A``, ``B`` as
    ``A² = B²``), or a union of equations as their product; None for anything else."""
    if isinstance(c, sp.Eq):
        lhs, rhs = c.lhs, c.rhs
        if isinstance(lhs, sp.Abs) and isinstance(rhs, sp.Abs) and lhs.args[0].is_real and rhs.args[0].is_real:
            return lhs.args[0] ** 2 - rhs.args[0] ** 2
        if c.has(sp.Abs):
            return None
        return lhs - rhs
    if isinstance(c, sp.Or):
        parts = [_equation_polynomial(x) for x in c.args]
        return None if any(p is None for p in parts) else sp.Mul(*parts)
    return None


def same_zero_set(a, b) -> bool:
    """Two equations that hold at the same points: the square-free parts of their polynomials
    differ by a non-zero constant factor (complex coefficients included)."""
    p, q = _equation_polynomial(a), _equation_polynomial(b)
    if p is None or q is None:
        return False
    free = sorted(p.free_symbols | q.free_symbols, key=str)
    if not free:
        return False
    try:
        (pn, pd), (qn, qd) = sp.fraction(sp.together(p)), sp.fraction(sp.together(q))
        if pd.free_symbols or qd.free_symbols or not (pn.is_polynomial(*free) and qn.is_polynomial(*free)):
            return False
        P, Q = sp.Poly(sp.expand(pn), *free, extension=True), sp.Poly(sp.expand(qn), *free, extension=True)
        if P.is_zero or Q.is_zero:
            return False
        ratio = sp.cancel(P.sqf_part().as_expr() / Q.sqf_part().as_expr())
        return bool(ratio.is_number and ratio != 0)
    except (sp.PolynomialError, ValueError, TypeError, NotImplementedError, sp.polys.polyerrors.PolificationFailed):
        return False
