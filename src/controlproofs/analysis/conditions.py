"""Conditions on parameters: simplification inside an admissible region, and a normal form.

A condition is a SymPy relational or an ``And`` of them. The admissible region of a claim (for
example ``k_d > -1``) is given as expressions known to be positive there (``k_d + 1``); they are
used to drop positive factors and to resolve ``Abs``. :func:`normalize_condition` turns a
condition into a set of atoms ``(g, op)`` meaning ``g op 0`` with ``op`` one of ``>``, ``>=``,
``!=``, ``==``, which the symbolic checks compare.
"""

from __future__ import annotations

import functools
from typing import Iterable

import sympy as sp

_FLIP = {sp.StrictLessThan: sp.StrictGreaterThan, sp.LessThan: sp.GreaterThan}
_OPS = {sp.StrictGreaterThan: ">", sp.GreaterThan: ">=", sp.Unequality: "!=", sp.Equality: "=="}


def positives_of(region: sp.Basic) -> tuple:
    """Expressions that ``region`` (an ``And`` of strict inequalities) makes positive.

    >>> k_d = sp.Symbol("k_d", real=True)
    >>> positives_of(k_d > -1)
    (k_d + 1,)
    """
    atoms = region.args if isinstance(region, sp.And) else (region,)
    out = []
    for a in atoms:
        if isinstance(a, sp.StrictGreaterThan):
            out.append(a.lhs - a.rhs)
        elif isinstance(a, sp.StrictLessThan):
            out.append(a.rhs - a.lhs)
    return tuple(out)


def region_substitution(positive: Iterable[sp.Expr]) -> tuple[dict, dict]:
    """Maps into and out of the admissible region.

    Each positive expression linear in a symbol ``x`` (``k_d + 1``) gives ``x -> P - 1`` with
    a positive dummy ``P`` (``forward``) and ``P -> k_d + 1`` (``back``); inside, SymPy's
    assumptions know the sign.
    """
    forward, back = {}, {}
    for p in positive:
        for x in sorted(p.free_symbols, key=str):
            if sp.degree(p, x) == 1 and not x.is_positive and x not in forward:
                fresh = sp.Dummy(f"pos_{x.name}", positive=True)
                (value,) = sp.solve(sp.Eq(p, fresh), x)
                forward[x], back[fresh] = value, p
                break
    return forward, back


def chain_substitution(positive: Iterable[sp.Expr]) -> dict:
    """A map into the admissible region that keeps every positive expression positive at once.

    The expressions are taken simplest first; each, with the earlier maps applied, is solved for
    a symbol of positive coefficient (an earlier fresh symbol or a parameter) as ``fresh - rest``
    with a fresh positive symbol: ``k1 - k2 > 0`` gives ``k1 -> k2 + P``, then ``k1 - k2 - D > 0``
    gives ``P -> D + Q``. Inside, ``k1 + k2 - D`` is ``2 k2 + Q``, positive by SymPy's assumptions.
    Proving an identity after the map proves it on the region (the map covers it).
    """
    forward: dict = {}
    for p in sorted(positive, key=lambda e: (len(e.free_symbols), sp.count_ops(e))):
        q = sp.expand(sp.sympify(p).subs(forward))
        choices = [x for x in q.free_symbols if q.is_polynomial(x) and sp.degree(q, x) == 1
                   and q.coeff(x).is_number and q.coeff(x) > 0]
        if not choices:
            continue
        x = sorted(choices, key=lambda y: (not isinstance(y, sp.Dummy), bool(y.is_positive), str(y)))[0]
        fresh = sp.Dummy("pos", positive=True)
        value = sp.expand((fresh - (q - q.coeff(x) * x)) / q.coeff(x))
        forward = {k: sp.expand(v.subs(x, value)) for k, v in forward.items()}
        if not isinstance(x, sp.Dummy):
            forward[x] = value
    return forward


def _in_region(expr: sp.Basic, positive: Iterable[sp.Expr]):
    forward, back = region_substitution(positive)
    return expr.subs(forward), back


def simplify_given(expr: sp.Basic, positive: Iterable[sp.Expr] = ()) -> sp.Basic:
    """Simplify ``expr`` knowing that each expression in ``positive`` is positive.

    Each positive expression that is linear in one symbol is replaced by a fresh positive
    symbol, the expression is simplified (so ``Abs`` and ``sqrt`` resolve) and substituted back.

    >>> k_d = sp.Symbol("k_d", real=True)
    >>> simplify_given(sp.Abs(1/(1 + k_d)), [k_d + 1])
    1/(k_d + 1)
    """
    expr, back = _in_region(expr, positive)
    cheap = sp.factor_terms(sp.cancel(expr))
    expr = cheap if not cheap.has(sp.Abs, sp.Pow, sp.exp, sp.sign) else sp.simplify(expr)
    return sp.factor_terms(expr.subs(back)) if back else expr


def is_positive_given(expr: sp.Basic, positive: Iterable[sp.Expr] = ()) -> bool | None:
    """Whether ``expr`` is positive where every expression in ``positive`` is (None: unknown).

    >>> k_d, k_p = sp.Symbol("k_d", real=True), sp.Symbol("k_p", positive=True)
    >>> is_positive_given(k_p/(1 + k_d), [k_d + 1])
    True
    """
    inside = _in_region(expr, positive)[0]
    sign = sp.cancel(inside).is_positive
    return sign if sign is not None else sp.simplify(inside).is_positive


def _sign_of(f: sp.Expr, positive) -> int:
    """+1 or -1 when the sign of ``f`` is known, 0 otherwise."""
    if f.is_positive:
        return 1
    if f.is_negative:
        return -1
    for p in positive:
        if p == 0:
            continue
        ratio = sp.cancel(f / p)
        if ratio.is_number and ratio.is_finite and ratio.is_real and ratio != 0:
            return 1 if ratio > 0 else -1
    return 0


def _normalize_atom(rel: sp.Basic, positive) -> set:
    if rel is sp.true:
        return set()
    if rel is sp.false:
        return {(sp.Integer(0), ">")}
    if type(rel) in _FLIP:
        rel = _FLIP[type(rel)](rel.rhs, rel.lhs)
    if type(rel) not in _OPS:
        raise ValueError(f"not a relational: {rel}")
    op = _OPS[type(rel)]
    g = sp.together(rel.lhs - rel.rhs)
    num, den = sp.fraction(g)
    coeff, factors = sp.factor_list(sp.expand(num * den) if op in (">", ">=") else num)
    sign = 1 if coeff > 0 else -1
    kept = sp.Integer(1)
    for f, mult in factors:
        s = _sign_of(f, positive)
        if s and op in (">", ">="):
            sign *= s ** mult
        elif s and op in ("!=", "=="):
            continue
        else:
            kept *= f ** (mult if op in ("!=", "==") or mult % 2 == 0 else 1)
    if kept == 1:
        holds = sign > 0 if op in (">", ">=") else op == "!="
        return set() if holds else {(sp.Integer(0), ">")}
    kept = sp.expand(sign * kept) if op in (">", ">=") else sp.expand(kept)
    if op in ("!=", "==") and sp.default_sort_key(-kept) < sp.default_sort_key(kept):
        kept = sp.expand(-kept)
    return {(kept, op)}


def normalize_condition(cond: sp.Basic, positive: Iterable[sp.Expr] = ()) -> frozenset:
    """The atoms ``(g, op)`` of ``cond`` (an ``And`` of relationals), in a normal form.

    Positive factors (by assumption or in ``positive``) are dropped and negative ones flip the
    relation, so ``tau*k_d > tau*T_a*k_p`` and ``k_d - T_a*k_p > 0`` have the same atoms.

    >>> k_p, k_i = sp.symbols("k_p k_i", real=True)
    >>> sorted(normalize_condition((2*k_p > 0) & (k_i > 0)), key=str)
    [(k_i, '>'), (k_p, '>')]
    """
    positive = tuple(positive)
    cond = sp.sympify(cond)
    atoms = cond.args if isinstance(cond, sp.And) else (cond,)
    out = set()
    for a in atoms:
        out |= _normalize_atom(a, positive)
    return frozenset(out)


def condition_from_atoms(atoms: Iterable) -> sp.Basic:
    """Rebuild a readable condition from atoms, solving each linear atom for a lone symbol."""
    rels = []
    for g, op in sorted(atoms, key=lambda a: sp.default_sort_key(a[0])):
        rel = {">": sp.StrictGreaterThan, ">=": sp.GreaterThan, "!=": sp.Unequality, "==": sp.Equality}[op]
        for x in sorted(g.free_symbols, key=str):
            c = g.coeff(x)
            if c in (1, -1) and not (g - c * x).has(x):
                rest = -(g - c * x) / c
                if c == -1 and op in (">", ">="):
                    rel = {">": sp.StrictLessThan, ">=": sp.LessThan}[op]
                rels.append(rel(x, rest))
                break
        else:
            rels.append(rel(g, 0))
    return sp.And(*rels)


def describe(cond: sp.Basic) -> str:
    """A condition as people write it: ``k_d != -1``, ``(k_p > 0) & (k_i > 0)``.

    >>> describe(sp.Ne(sp.Symbol("k_d"), -1))
    'k_d != -1'
    """
    if isinstance(cond, sp.Ne):
        return f"{cond.lhs} != {cond.rhs}"
    if isinstance(cond, sp.Eq):
        return f"{cond.lhs} == {cond.rhs}"
    if isinstance(cond, (sp.And, sp.Or)):
        joiner = " & " if isinstance(cond, sp.And) else " | "
        return joiner.join(f"({describe(a)})" for a in cond.args)
    return str(cond)


# --- deciding conditions exactly ------------------------------------------------------------------

_REL = (sp.StrictGreaterThan, sp.GreaterThan, sp.StrictLessThan, sp.LessThan)


def expand_min_max(cond: sp.Basic) -> sp.Basic:
    """Comparisons of ``Min``/``Max`` as conditions on their arguments.

    ``Min(a, b) > c`` is ``(a > c) & (b > c)``, ``Max(a, b) > c`` is ``(a > c) | (b > c)``, and so
    on for the other relations and for ``Min``/``Max`` on the right.

    >>> a, b = sp.symbols("a b", real=True)
    >>> expand_min_max(sp.Min(a, b) > 0)
    (a > 0) & (b > 0)
    """
    if isinstance(cond, (sp.And, sp.Or, sp.Not)):
        return cond.func(*(expand_min_max(a) for a in cond.args))
    if not isinstance(cond, _REL):
        return cond
    lhs, rhs, rel = cond.lhs, cond.rhs, type(cond)
    if isinstance(rhs, (sp.Min, sp.Max)) and not isinstance(lhs, (sp.Min, sp.Max)):
        lhs, rhs, rel = rhs, lhs, {sp.StrictGreaterThan: sp.StrictLessThan, sp.GreaterThan: sp.LessThan,
                                   sp.StrictLessThan: sp.StrictGreaterThan, sp.LessThan: sp.GreaterThan}[rel]
    if not isinstance(lhs, (sp.Min, sp.Max)) or rhs.has(sp.Min, sp.Max):
        return cond
    above = rel in (sp.StrictGreaterThan, sp.GreaterThan)
    join = sp.And if (isinstance(lhs, sp.Min) == above) else sp.Or
    return join(*(expand_min_max(rel(a, rhs)) for a in lhs.args))


def condition_clauses(cond: sp.Basic, positive: Iterable[sp.Expr] = ()) -> frozenset:
    """``cond`` in disjunctive normal form: a set of clauses, each a set of normalised atoms.

    Equal sets mean equivalent conditions. Raises ``ValueError`` for what is not a condition.
    """
    positive = tuple(positive)
    cond = expand_min_max(sp.sympify(cond))
    if cond.has(sp.Or):
        cond = sp.to_dnf(cond)
    clauses = cond.args if isinstance(cond, sp.Or) else (cond,)
    out = []
    for clause in clauses:
        parts = clause.args if isinstance(clause, sp.And) else (clause,)
        first = [normalize_condition(a, positive) for a in parts]
        # inside a conjunction the other strict atoms are positive too: (k2 > L) & (k1**2 (k2 - L) >= ...)
        # and (k2 > L) & (k1**2 >= .../(k2 - L)) are the same condition
        atoms = set()
        for i, a in enumerate(parts):
            # never an atom's own expression (nor a duplicate of it): that would assume the atom;
            # a factor shared both ways is the same expression, so no two atoms lean on each other
            own = {g for g, _ in first[i]}
            extra = tuple(dict.fromkeys(g for j, other in enumerate(first) if j != i for g, op in other
                                        if op == ">" and g not in own))
            atoms |= normalize_condition(a, positive + extra) if extra else first[i]
        out.append(_tighten(atoms))
    return frozenset(out)


def _tighten(atoms: set) -> frozenset:
    """A clause's atoms with ``g >= 0`` and ``g != 0`` as ``g > 0``, and ``g >= 0`` with
    ``-g >= 0`` as ``g == 0``: one condition, one normal form."""
    atoms = set(atoms)
    for g, op in list(atoms):
        if op == ">=" and ((g, "!=") in atoms or (sp.expand(-g), "!=") in atoms):
            atoms -= {(g, ">="), (g, "!="), (sp.expand(-g), "!=")}
            atoms.add((g, ">"))
        elif op == ">=" and (sp.expand(-g), ">=") in atoms:
            atoms -= {(g, ">="), (sp.expand(-g), ">=")}
            key = g if sp.default_sort_key(g) <= sp.default_sort_key(sp.expand(-g)) else sp.expand(-g)
            atoms.add((key, "=="))
    return frozenset(atoms)


def implies(premises: Iterable, atom: tuple) -> bool:
    """Whether the atoms ``premises`` (``(g, op)``: ``g op 0``) imply ``atom``, shown by SymPy.

    Each premise ``g > 0`` (``>= 0``) linear in a symbol is solved for it with a fresh positive
    (non-negative) symbol, simplest premises first; ``atom`` is implied when its ``g`` is then
    positive (non-negative) by SymPy's assumptions. ``False`` means "not shown", not "false".
    The answer is remembered: a decision asks the same question of its clauses several times.
    """
    return _implies(tuple(premises), atom)


@functools.lru_cache(maxsize=4096)
def _implies(premises: tuple, atom: tuple) -> bool:
    g, op = atom
    if (g, op) in premises or (op == ">=" and (g, ">") in premises):
        return True
    if op not in (">", ">="):
        return False
    forward = {}
    ordered = sorted((p for p in premises if p[1] in (">", ">=")),
                     key=lambda p: (len(p[0].free_symbols), sp.count_ops(p[0])))
    for h, hop in ordered:
        h = sp.expand(h.subs(forward))
        for x in sorted(h.free_symbols, key=str):
            if x in forward or isinstance(x, sp.Dummy) or not h.is_polynomial(x) or sp.degree(h, x) != 1:
                continue
            fresh = sp.Dummy(f"p_{x.name}", positive=True) if hop == ">" else sp.Dummy(f"n_{x.name}", nonnegative=True)
            slope, rest = sp.Poly(h, x).all_coeffs()  # h = slope x + rest, solved for x at h = fresh
            forward[x] = (fresh - rest) / slope
            break
    inside = sp.factor(sp.cancel(g.subs(forward)))
    return bool(inside.is_positive) if op == ">" else bool(inside.is_nonnegative)


def clauses_imply(a: frozenset, b: frozenset) -> bool:
    """Every clause of ``a`` implies some clause of ``b`` (atom by atom), as shown by :func:`implies`."""
    return all(any(all(implies(ca, atom) for atom in cb) for cb in b) for ca in a)


def relational_atoms(cond: sp.Basic) -> list:
    """The relationals inside a condition (after :func:`expand_min_max`)."""
    cond = expand_min_max(sp.sympify(cond))
    return [r for r in sp.preorder_traversal(cond, keys=True) if isinstance(r, sp.core.relational.Relational)]
