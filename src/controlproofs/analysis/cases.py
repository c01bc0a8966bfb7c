"""Conditions that need a case split, decided exactly.

- **Signs of factors**: ``k_p k_i > 0`` is ``(k_p > 0 & k_i > 0) | (k_p < 0 & k_i < 0)``,
  ``a b = 0`` is ``(a = 0) | (b = 0)``: every atom is split on the signs of its irreducible
  factors, the clauses that contradict themselves are dropped (``k_p < 0 & k_i < 0 & k_p + k_i > 0``),
  and the rest compared clause by clause, both ways.
- **Square roots**: ``p + q sqrt(b) >= 0`` is squared into the cases it means (``a >= 2 sqrt(b)``
  is ``a >= 0 & a^2 >= 4 b``), where ``b >= 0``.
- **One variable**: two conditions in one symbol are compared as sets of the real line
  (SymPy's ``solveset``), the symbol's assumptions and the region included: ``x^2 > 4`` is
  ``(x < -2) | (x > 2)``.

What none of these settles is left to the points (a counterexample) or ``unproved``.
"""

from __future__ import annotations

import itertools
from typing import Iterable

import sympy as sp

from .conditions import clauses_imply, condition_clauses, expand_min_max, implies

_GT = (sp.StrictGreaterThan, sp.GreaterThan, sp.StrictLessThan, sp.LessThan)
#: Atoms with more odd factors than this are not split (2**n cases).
MAX_FACTORS = 4


def _strict(op) -> bool:
    return op in (sp.StrictGreaterThan, sp.StrictLessThan)


def _as_positive_form(rel) -> tuple:
    """``(g, strict)`` with the relation meaning ``g > 0`` (or ``g >= 0``)."""
    if isinstance(rel, (sp.StrictGreaterThan, sp.GreaterThan)):
        return rel.lhs - rel.rhs, isinstance(rel, sp.StrictGreaterThan)
    return rel.rhs - rel.lhs, isinstance(rel, sp.StrictLessThan)


def _roots_of(term: sp.Expr) -> tuple:
    """``(rest, root)``: a term as its factors without square roots and the product of its
    square-root factors (1 when none)."""
    root, rest = sp.Integer(1), sp.Integer(1)
    for factor in sp.Mul.make_args(term):
        base, exponent = factor.as_base_exp()
        if exponent == sp.Rational(1, 2) and base.free_symbols:
            root *= factor
        elif exponent == -sp.Rational(1, 2) and base.free_symbols:
            root *= sp.sqrt(1 / base)
        else:
            rest *= factor
    return rest, root


def _sqrt_term(g: sp.Expr):
    """``(p, q, b)`` with ``g = p + q sqrt(b)``: the terms with square roots share one product of
    them, ``sqrt(b)`` (SymPy splits ``sqrt(L (k2 + L))`` into a product), or None."""
    p, q, R = sp.Integer(0), sp.Integer(0), None
    for term in sp.Add.make_args(sp.expand(g)):
        rest, root = _roots_of(term)
        if root == 1:
            p += term
        elif R is None or root == R:
            R, q = root, q + rest
        else:
            return None
    if R is None:
        return None
    return p, q, sp.expand(R ** 2)


def unroot(cond: sp.Basic, positive: Iterable[sp.Expr] = ()) -> sp.Basic:
    """``cond`` with each inequality ``p + q sqrt(b) > 0`` (``>=``) rewritten without the root,
    where the sign of ``q`` is known: with ``q > 0`` it is ``p > 0 | q^2 b - p^2 > 0`` (``>=``:
    ``p >= 0 | ...``), with ``q < 0`` it is ``p > 0 & p^2 - q^2 b > 0``; ``b >= 0`` is where the
    root is real.

    >>> k1, L = sp.symbols("k1 L", positive=True)
    >>> unroot(k1 >= 2*sp.sqrt(L))
    -4*L + k1**2 >= 0
    """
    from .conditions import is_positive_given

    positive = tuple(positive)
    cond = sp.sympify(cond)
    if isinstance(cond, (sp.And, sp.Or, sp.Not)):
        return cond.func(*(unroot(a, positive) for a in cond.args))
    if not isinstance(cond, _GT):
        return cond
    g, strict = _as_positive_form(cond)
    found = _sqrt_term(sp.expand(g))
    if found is None:
        return cond
    p, q, b = found
    rel = sp.StrictGreaterThan if strict else sp.GreaterThan
    squared = sp.expand(q ** 2 * b - p ** 2)
    if is_positive_given(q, positive):
        return sp.Or(rel(p, 0), rel(squared, 0))
    if is_positive_given(-q, positive):
        return sp.And(rel(p, 0), rel(-squared, 0))
    return cond


def _split_atom(rel) -> sp.Basic:
    """One relation split on the signs of its factors (a condition equivalent to it)."""
    if isinstance(rel, (sp.Equality, sp.Unequality)):
        g = sp.factor(rel.lhs - rel.rhs)
        num, den = sp.fraction(sp.together(g))
        _, factors = sp.factor_list(num)
        parts = [f for f, _ in factors if f.free_symbols]
        if len(parts) < 2:
            return rel
        if isinstance(rel, sp.Equality):
            return sp.Or(*(sp.Eq(f, 0) for f in parts)) & sp.And(*(sp.Ne(f, 0) for f, _ in sp.factor_list(den)[1]))
        return sp.And(*(sp.Ne(f, 0) for f in parts))
    if not isinstance(rel, _GT):
        return rel
    g, strict = _as_positive_form(rel)
    num, den = sp.fraction(sp.together(g))
    coeff, factors = sp.factor_list(sp.expand(num * den))
    odd = [f for f, m in factors if m % 2 == 1 and f.free_symbols]
    even = [f for f, m in factors if m % 2 == 0 and f.free_symbols]
    if len(odd) + len(even) < 2 and not even or len(odd) > MAX_FACTORS:
        return rel
    nonzero = sp.And(*(sp.Ne(f, 0) for f, _ in sp.factor_list(den)[1] if f.free_symbols))
    cases = []
    for signs in itertools.product((1, -1), repeat=len(odd)):
        if (coeff > 0) != (sp.prod(signs) > 0):
            continue
        cases.append(sp.And(*(sp.StrictGreaterThan(s * f, 0) for s, f in zip(signs, odd)),
                            *(sp.Ne(f, 0) for f in even)))
    positive_case = sp.Or(*cases) if cases else sp.false
    if strict:
        return sp.And(positive_case, nonzero)
    return sp.And(sp.Or(positive_case, sp.Eq(sp.expand(num), 0)), nonzero)


def split_signs(cond: sp.Basic) -> sp.Basic:
    """``cond`` with every atom split on the signs of its factors."""
    cond = sp.sympify(cond)
    if isinstance(cond, (sp.And, sp.Or, sp.Not)):
        return cond.func(*(split_signs(a) for a in cond.args))
    if isinstance(cond, sp.core.relational.Relational):
        return _split_atom(cond)
    return cond


def _negation(atom: tuple) -> tuple | None:
    g, op = atom
    return {">": (-g, ">="), ">=": (-g, ">")}.get(op)


def feasible(clause: frozenset) -> bool:
    """False when the atoms of ``clause`` contradict each other, as SymPy shows."""
    for atom in clause:
        negation = _negation(atom)
        if negation is not None and implies(clause - {atom}, negation):
            return False
    return True


def equivalent_by_cases(a: sp.Basic, b: sp.Basic, positive: Iterable[sp.Expr] = ()) -> bool:
    """Whether ``a`` and ``b`` are shown equivalent once split on the signs of their factors and
    without their square roots (False: not shown)."""
    positive = tuple(positive)
    try:
        ca = frozenset(c for c in condition_clauses(split_signs(unroot(expand_min_max(a), positive)), positive)
                       if feasible(c))
        cb = frozenset(c for c in condition_clauses(split_signs(unroot(expand_min_max(b), positive)), positive)
                       if feasible(c))
    except (ValueError, TypeError, AttributeError, NotImplementedError, sp.PolynomialError, RecursionError):
        return False
    return ca == cb or (clauses_imply(ca, cb) and clauses_imply(cb, ca))


def _domain(x: sp.Symbol) -> sp.Set:
    if x.is_positive:
        return sp.Interval.open(0, sp.oo)
    if x.is_nonnegative:
        return sp.Interval(0, sp.oo)
    if x.is_negative:
        return sp.Interval.open(-sp.oo, 0)
    return sp.S.Reals


def _set_of(cond: sp.Basic, x: sp.Symbol, domain: sp.Set) -> sp.Set:
    if cond is sp.true:
        return domain
    if cond is sp.false:
        return sp.S.EmptySet
    if isinstance(cond, sp.And):
        return sp.Intersection(*(_set_of(a, x, domain) for a in cond.args))
    if isinstance(cond, sp.Or):
        return sp.Union(*(_set_of(a, x, domain) for a in cond.args))
    if isinstance(cond, sp.Not):
        return sp.Complement(domain, _set_of(cond.args[0], x, domain))
    return sp.solveset(cond, x, domain)


def solution_set(cond: sp.Basic, x: sp.Symbol, region: sp.Basic = sp.true) -> sp.Set | None:
    """The real ``x`` where ``cond`` (and ``region``) hold, as a set, or None when SymPy cannot say."""
    try:
        found = _set_of(sp.And(expand_min_max(sp.sympify(cond)), region), x, _domain(x))
    except (NotImplementedError, ValueError, TypeError, AttributeError):
        return None
    if found.has(sp.ConditionSet, sp.ImageSet):
        return None
    return found


def same_set(a: sp.Basic, b: sp.Basic, x: sp.Symbol, region: sp.Basic = sp.true) -> bool | None:
    """Whether conditions in the one symbol ``x`` hold for the same real ``x`` (None: not shown)."""
    sa, sb = solution_set(a, x, region), solution_set(b, x, region)
    if sa is None or sb is None:
        return None
    difference = sp.Union(sp.Complement(sa, sb), sp.Complement(sb, sa))
    if difference.is_empty:
        return True
    if difference.is_empty is False:
        return False
    return None
