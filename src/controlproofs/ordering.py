"""The order a textbook sets the terms of a sum in, for the printers of :mod:`controlproofs.typeset`.

A polynomial in ``s`` (or ``lambda``) in descending powers, each power's coefficient collected
(``(1 + k_d) s + k_p``, never ``k_d s + k_p + s``), its coefficients with their fewest symbols
first (``b + K k_d``); a number with single symbols first (``1 + k_d``); every sum opening with
a positive term where it has one (``t - r``, never ``-r + t``). A power written in prose keeps
its place in a product (:class:`WrittenPower`: ``C (s I - A)^{-1} B``).
"""

from __future__ import annotations

import sympy as sp


class WrittenPower(sp.Pow):
    """A power as prose writes it, ``(s I - A)^(-1)``: printed as a power, never turned into a
    fraction (which would move it out of its place in a product of matrices)."""


class PowerTerm(sp.Expr):
    """A term ``coefficient * s**k`` of a polynomial in ``s`` as a textbook prints it: the
    coefficient first, in brackets when it is a sum (``(b + K k_d) s``). Only the printers see it."""

    is_commutative = True

    @property
    def coefficient(self):
        return self.args[0]

    @property
    def power(self):
        return self.args[1]

    def could_extract_minus_sign(self) -> bool:
        c = self.coefficient
        return not c.is_Add and c.could_extract_minus_sign()

    def __neg__(self):
        return PowerTerm(-self.coefficient, self.power)


def _degree(term) -> int:
    """How many symbols a term multiplies (``1`` none, ``k_d`` one, ``K k_d`` two)."""
    return sum(int(e) if e.is_Integer and e > 0 else 1 for b, e in term.as_powers_dict().items() if not b.is_Number)


def _positive_first(terms: list) -> list:
    first = next((i for i, term in enumerate(terms) if not term.could_extract_minus_sign()), 0)
    return [terms[first]] + terms[:first] + terms[first + 1:]


def coefficient_terms(expr) -> list:
    """The terms of a coefficient as a textbook writes it: fewest symbols first (``1 + k_d``,
    ``b + K k_d``), ties in SymPy's order, opening with a positive term (``k_d k_p - 2``)."""
    return _positive_first(sorted(expr.as_ordered_terms(order="lex"), key=_degree))


#: The names of the variables a textbook writes polynomials in: Laplace's ``s`` and an
#: eigenvalue's ``lambda``.
POLYNOMIAL_VARIABLES = ("s", "lambda")


def _variable(expr):
    return next((x for name in POLYNOMIAL_VARIABLES for x in sorted(expr.free_symbols, key=str)
                 if isinstance(x, sp.Symbol) and x.name == name), None)


def _polynomial_in_s(expr) -> dict | None:
    """``{k: coefficient}`` of the sum ``expr`` as a polynomial in ``s`` (or ``lambda``) with a
    term of degree one or more, its coefficients as they stand (collected, not expanded); None
    for any other sum."""
    s = _variable(expr)
    if s is None:
        return None
    powers = {}
    for key, c in sp.collect(expr, s, evaluate=False, exact=False).items():
        if c.has(s) or not (key == 1 or key == s or (key.is_Pow and key.base == s and key.exp.is_Integer
                                                      and key.exp > 0)):
            return None
        k = 0 if key == 1 else int(sp.degree(key, s))
        powers[k] = powers.get(k, 0) + c
    return powers if powers and max(powers) >= 1 else None


def textbook_terms(expr, order: str | None = None) -> list:
    """The terms of the sum ``expr`` in a textbook's order: a polynomial in ``s`` (or ``lambda``,
    :data:`POLYNOMIAL_VARIABLES`) in descending powers, each coefficient collected (a :class:`PowerTerm`); a number and single symbols with
    the number first (``1 + k_d``); any other sum in SymPy's order; each opening with a positive
    term where it has one (``t - r``).

    >>> from controlproofs.typeset import latex
    >>> s, k_d, k_p = sp.symbols("s k_d k_p")
    >>> latex(k_d * s + k_p + s)
    '\\\\left(1 + k_{d}\\\\right) s + k_{p}'
    >>> r, t = sp.symbols("r t")
    >>> latex(t - r), latex(k_d + 1)
    ('t - r', '1 + k_{d}')
    """
    powers = _polynomial_in_s(expr)
    if powers is not None:
        s = _variable(expr)
        ordered = []
        for k in sorted(powers, reverse=True):
            if powers[k] != 0:
                ordered += [PowerTerm(powers[k], s**k)] if k else textbook_terms(powers[k], order) \
                    if powers[k].is_Add else [powers[k]]
        return ordered
    terms = list(expr.as_ordered_terms(order=order))
    if any(term.is_Number for term in terms) and all(term.is_Number or _degree(term) == 1 for term in terms):
        terms = sorted(terms, key=lambda term: not term.is_Number)
    return _positive_first(terms)
