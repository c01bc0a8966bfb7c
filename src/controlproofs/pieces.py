"""Values a symbolic decision reads before it compares: the piece of a ``Piecewise`` that the
admissible region selects, and the value of a number with ``CRootOf`` in it.
"""

from __future__ import annotations

import itertools
from typing import Sequence

import sympy as sp

from .analysis.conditions import implies


def _as_atom(rel) -> tuple | None:
    """``(g, op)`` with ``g op 0`` and ``op`` one of ``>``, ``>=``, of a relational, else None."""
    if isinstance(rel, (sp.StrictGreaterThan, sp.GreaterThan)):
        return sp.expand(rel.lhs - rel.rhs), ">" if isinstance(rel, sp.StrictGreaterThan) else ">="
    if isinstance(rel, (sp.StrictLessThan, sp.LessThan)):
        return sp.expand(rel.rhs - rel.lhs), ">" if isinstance(rel, sp.StrictLessThan) else ">="
    return None


def _sum_of(atom: tuple, positive: Sequence[sp.Expr]) -> bool:
    """Whether ``g`` of ``atom`` is a sum of some of the ``positive`` expressions and a remainder
    that SymPy's assumptions show non-negative (``U - c v**2 + d`` is ``(U - c v**2 - 1) + (1 + d)``)."""
    g, op = atom
    terms = [sp.expand(p) for p in positive][:6]
    for size in range(1, len(terms) + 1):
        for chosen in itertools.combinations(terms, size):
            rest = sp.expand(g - sum(chosen))
            if rest.is_nonnegative or rest == 0:
                return True
    return False


def resolve_pieces(expr: sp.Basic, positive: Sequence[sp.Expr]) -> sp.Basic:
    """``expr`` with each ``Piecewise`` replaced by the piece the admissible region selects
    (``positive``: what is positive there), shown by SymPy: a piece whose condition the region
    implies, every piece before it either ruled out by the region or of the same value; a
    Piecewise whose case is not shown is kept."""
    if not expr.has(sp.Piecewise):
        return expr
    premises = [(sp.expand(p), ">") for p in positive]
    orders = list(itertools.islice(itertools.permutations(premises), 24))

    def atom_shown(atom) -> bool:
        return any(implies(list(order), atom) for order in orders or [()]) or _sum_of(atom, positive)

    def atoms(cond):
        return [_as_atom(a) for a in (cond.args if isinstance(cond, sp.And) else (cond,))]

    def holds(cond) -> bool:
        if isinstance(cond, sp.Or):
            return any(holds(c) for c in cond.args)
        parts = atoms(cond)
        return cond is sp.true or (all(p is not None for p in parts) and all(atom_shown(p) for p in parts))

    def ruled_out(cond) -> bool:  # one of its atoms is false on the region: its negation holds there
        return cond is sp.false or any(p is not None and atom_shown((-p[0], ">" if p[1] == ">=" else ">="))
                                       for p in atoms(cond))

    def one(node):
        for i, (value, cond) in enumerate(node.args):
            if holds(cond) and all(ruled_out(c) or sp.simplify(v - value) == 0 for v, c in node.args[:i]):
                return value
        return node

    return expr.replace(lambda e: isinstance(e, sp.Piecewise), one)


def approximately(x) -> complex:
    """A number's value to about 15 digits; each ``CRootOf`` in it by mpmath's root finder (its
    interval refinement can take seconds for a complex root of a high degree)."""
    x = sp.sympify(x)
    roots = {r: sp.sympify(r.eval_approx(15)) for r in x.atoms(sp.CRootOf)}
    return complex(sp.N(x.xreplace(roots) if roots else x, 15))
