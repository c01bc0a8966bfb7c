"""Decimals in an answer, judged at the precision they were written with.

An engineer's ``1.5708/h`` means ``pi/(2 h)`` to five figures. Each decimal of an answer is read
as a symbol of its own (:func:`~controlproofs.expressions.parse_expression` with ``decimals``);
the judge asks which exact values those symbols must take for the answer to be the derived
result (solved at exact points of the region, then proved), and whether each decimal is that
value rounded to the figures written (or within a teacher's relative tolerance). A decimal answer
whose form is wrong stays wrong whatever its digits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import sympy as sp

from ..expressions import Decimal


@dataclass(frozen=True)
class Precision:
    """The verdict on the decimals of an answer whose form is right: ``right`` and the sentence
    that says so, and the exact values the decimals stand for."""

    right: bool
    reason: str
    values: dict


def exact_form(expr: sp.Basic, decimals: dict) -> sp.Basic:
    """The answer with each decimal as the exact rational it spells (``1.5708`` is ``3927/2500``)."""
    return sp.sympify(expr).xreplace({mark: d.value for mark, d in decimals.items()})


def solve_decimals(expr: sp.Basic, derived: sp.Basic, decimals: dict, points) -> dict | None:
    """The exact values the decimals must take for ``expr`` to equal ``derived`` at the exact
    ``points`` (more points than decimals), or None when no value of them does (the answer's form
    is wrong)."""
    marks = list(decimals)
    others = (sp.sympify(expr).free_symbols | sp.sympify(derived).free_symbols) - set(marks)
    chosen = []
    for point in points:
        values = {k: v for k, v in point.items() if k in others}
        if len(values) == len(others):
            chosen.append(values)
        if len(chosen) >= len(marks) + 3:
            break
    if not chosen and others:
        return None
    equations = [sp.together(sp.sympify(expr - derived).xreplace(p)) for p in (chosen or [{}])]
    equations = [sp.fraction(e)[0] for e in equations]
    try:
        solutions = sp.solve(equations, marks, dict=True)
    except (NotImplementedError, ValueError, TypeError, sp.PolynomialError):
        return None
    for solution in solutions:
        if len(solution) == len(marks) and all(v.is_real and not v.free_symbols for v in solution.values()):
            return solution
    return None


def _ulp(value: sp.Rational, figures: int) -> sp.Rational:
    """A unit in the last written figure of ``value``."""
    exponent = math.floor(math.log10(abs(float(value)))) if value != 0 else 0
    return sp.Integer(10) ** (exponent - figures + 1)


def _figure_wrong(written: Decimal, exact: sp.Expr) -> int:
    """The first significant figure (1-based) in which ``written`` and ``exact`` rounded to its
    figures differ."""
    exponent = math.floor(math.log10(abs(float(written.value)))) if written.value != 0 else 0
    scale = sp.Integer(10) ** (exponent - written.figures + 1)
    a = str(abs(int(sp.floor(written.value / scale + sp.Rational(1, 2)))))
    b = str(abs(int(sp.floor(sp.N(exact / scale, 50) + sp.Rational(1, 2)))))
    if len(a) != len(b):
        return 1
    return next((i + 1 for i, (x, y) in enumerate(zip(a, b)) if x != y), written.figures)


def _ordinal(n: int) -> str:
    return f"{n}{'th' if 10 <= n % 100 <= 20 else {1: 'st', 2: 'nd', 3: 'rd'}.get(n % 10, 'th')}"


def judge_precision(decimals: dict, values: dict, rtol: float | None = None) -> Precision:
    """Whether each decimal is its exact value to the figures written (or within ``rtol``)."""
    right, notes = True, []
    for mark, written in decimals.items():
        exact = values[mark]
        gap = abs(sp.N(exact - written.value, 50))
        shown = sp.N(exact, written.figures + 2)
        if rtol is not None:
            ok = gap <= rtol * abs(sp.N(exact, 50))
            notes.append(f"{written.text} for {exact} = {shown}" + ("" if ok else f", off by more than {rtol:g} relative"))
        else:
            ok = gap <= _ulp(written.value, written.figures) / 2 * (1 + sp.Rational(1, 10 ** 9))
            if ok:
                notes.append(f"{written.text} for {exact} = {shown}")
            else:
                notes.append(f"wrong in the {_ordinal(_figure_wrong(written, exact))} figure: {written.text} for "
                             f"{exact} = {shown}")
        right = right and bool(ok)
    figures = min(d.figures for d in decimals.values())
    if right:
        head = (f"right within the relative tolerance {rtol:g}" if rtol is not None else
                f"right to the {figures} figure{'s' if figures > 1 else ''} given")
    else:
        head = "the form is right but a decimal is not"
    return Precision(right, f"{head}: {'; '.join(notes)}", values)


def _endpoints(found) -> list:
    """The finite boundary values of a set of the real line (interval ends, isolated points)."""
    pieces = found.args if isinstance(found, sp.Union) else (found,)
    out = []
    for piece in pieces:
        if isinstance(piece, sp.Interval):
            out += [e for e in (piece.start, piece.end) if e.is_finite]
        elif isinstance(piece, sp.FiniteSet):
            out += [e for e in piece.args if e.is_real]
    return out


def condition_values(expr: sp.Basic, derived: sp.Basic, decimals: dict, region: sp.Basic = sp.true) -> dict | None:
    """For a condition in one symbol written with decimals (``0 < K < 11.1399``): the exact boundary
    of the derived condition each decimal stands for (the nearest one, an algebraic number such
    as a ``CRootOf`` where it has no radicals), or None when the condition has more symbols or
    SymPy cannot solve the derived one."""
    from ..analysis.cases import solution_set

    free = (sp.sympify(expr).free_symbols | sp.sympify(derived).free_symbols) - set(decimals)
    if len(free) != 1:
        return None
    (x,) = free
    found = solution_set(derived, x, region)
    if found is None:
        return None
    ends = _endpoints(found)
    if not ends:
        return None
    values = {}
    for mark, written in decimals.items():
        values[mark] = min(ends, key=lambda e: abs(sp.N(e - written.value, 30)))
    return values


def list_values(expr: sp.Tuple, derived: sp.Tuple, decimals: dict, points) -> dict | None:
    """For a list (of roots) written with decimals: the exact values its decimals stand for, each
    element matched with the derived element nearest it, or None when the form of an element is
    not that of any derived one."""
    if not isinstance(expr, sp.Tuple) or not isinstance(derived, sp.Tuple) or len(expr) != len(derived):
        return None
    point = points[0] if points else {}
    rest = list(derived)
    values = {}

    def value(e):
        try:
            return complex(sp.N(sp.sympify(e).xreplace({**point, **{m: d.value for m, d in decimals.items()}}), 30))
        except (TypeError, ValueError):
            return None

    for element in expr:
        mine = {m: d for m, d in decimals.items() if element.has(m)}
        v = value(element)
        if v is None:
            return None
        match = min(rest, key=lambda r: abs((value(r) or complex("inf")) - v))
        rest.remove(match)
        if mine:
            solved = solve_decimals(element, match, mine, points)
            if solved is None:
                return None
            values.update(solved)
    return values
