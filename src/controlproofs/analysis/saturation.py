"""Saturations (``Min``/``Max``) decided by cases: each replaced by the argument that is active,
with the region where it is, for the equilibria of a loop with a clipped actuator.
"""

from __future__ import annotations

import itertools

import sympy as sp

from ..errors import DerivationError

#: Saturations (``Min``/``Max``) split into cases at most: 2**n cases.
MAX_SATURATIONS = 4


def _clips(exprs) -> list:
    """The ``Min``/``Max`` terms of ``exprs``, innermost first."""
    found = []
    for e in exprs:
        for node in sp.postorder_traversal(sp.sympify(e), keys=True):
            if isinstance(node, (sp.Min, sp.Max)) and node not in found:
                found.append(node)
    return found


def _branches(term) -> list:
    """``[(value, condition)]`` of one ``Min``/``Max`` of two or more arguments: each argument
    where it is the least (greatest)."""
    args = list(term.args)
    better = (lambda a, b: a <= b) if isinstance(term, sp.Min) else (lambda a, b: a >= b)
    return [(a, sp.And(*[better(a, b) for b in args if b is not a])) for a in args]


def unclip(expr, replace: dict):
    """``expr`` with each saturation replaced by its branch in ``replace``, nested ones too."""
    expr = sp.sympify(expr)
    for _ in range(MAX_SATURATIONS + 2):
        done = expr.xreplace(replace)
        if done == expr:
            return done
        expr = done
    return expr


def equilibrium_cases(equations, unknowns, what: str) -> list:
    """``[(solution, region, active)]``: the solutions of ``equations = 0`` for ``unknowns``, by
    cases of every saturation in them (each ``Min``/``Max`` replaced by the argument that is
    active, ``active`` mapping each to it, the region where it is), the cases whose region is
    empty dropped. Without a saturation, one case per solution, its region ``True``.

    >>> x, k, U, r = sp.symbols("x k U r", positive=True)
    >>> [(s[x], c) for s, c, _ in equilibrium_cases([sp.Min(U, k * (r - x)) - x], [x], "a clipped loop")]
    [(U, U <= k*(-U + r)), (k*r/(k + 1), U >= k*r/(k + 1))]
    """
    equations = [sp.sympify(e) for e in equations]
    clips = _clips(equations)
    if len(clips) > MAX_SATURATIONS:
        raise DerivationError(f"{what}: {len(clips)} saturations would split into {2 ** len(clips)} cases (at most "
                              f"{2 ** MAX_SATURATIONS})")
    found = []
    for choice in itertools.product(*[_branches(c) for c in clips]):
        replace = {c: value for c, (value, _) in zip(clips, choice)}
        smooth = [unclip(e, replace) for e in equations]
        try:
            if unknowns:
                solutions = sp.solve(smooth, unknowns, dict=True)
            else:  # every value given: the point is an equilibrium in this case or not
                solutions = [{}] if all(sp.simplify(e) == 0 for e in smooth) else []
        except NotImplementedError:
            raise DerivationError(f"{what}: SymPy cannot solve {', '.join(sp.sstr(e) for e in smooth)} = 0") from None
        for solution in solutions:
            if not all(x in solution for x in unknowns):
                continue
            region = unclip(sp.And(*[cond for _, cond in choice]), replace).xreplace(solution)
            region = sp.simplify(region) if region not in (sp.true, sp.false) else region
            if region is not sp.false:
                found.append(({x: sp.simplify(solution[x]) for x in unknowns}, region, replace))
    return found
