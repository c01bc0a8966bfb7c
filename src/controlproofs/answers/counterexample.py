"""A counterexample that is one: a point where a wrong answer and the derived value disagree.

A verdict gathers candidate points (the exact point that refuted the answer first, then the
points where the simulation disagreed); :func:`first_separating` keeps the first at which the
answer and the derived value are seen to differ, evaluated exactly (a condition's truth, a list
as a multiset, an expression to 30 digits). Only such a point is ever shown: in text, in JSON,
in ``grade``'s column and in a drawn figure. A point that does not separate the two is dropped,
whatever found it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Mapping

import sympy as sp

from ..expressions import is_condition

#: Two values closer than this (relative) do not separate an answer from the derived value.
SEPARATION = 1e-9


@dataclass(frozen=True)
class Counterexample:
    """A point (parameter names to values, exact where they were found exactly) where the
    answer and the derived value differ, and both values there: numbers (complex), truth
    values (a condition) or tuples of numbers (a list).

    ``source`` is ``"symbolic"`` (the exact point that refuted the answer) or ``"numeric"`` (a
    draw where the simulation disagreed), and ``evidence`` what the simulation measured there.
    """

    point: tuple
    answer: object
    derived: object
    source: str
    evidence: str = ""

    @property
    def values(self) -> dict:
        return dict(self.point)

    def floats(self) -> dict:
        """The point as ``{name: float}``, for JSON and for a simulation."""
        return {k: float(v) for k, v in self.point}


def _exact(value):
    if isinstance(value, sp.Basic):
        return value
    if isinstance(value, bool):
        return sp.true if value else sp.false
    if isinstance(value, int):
        return sp.Integer(value)
    if isinstance(value, float):
        return sp.Rational(value) if value == value else None
    return None


def _substitute(expr: sp.Basic, point: Mapping[str, object]):
    """``expr`` at ``point`` (values by symbol name); None when a symbol has no value there."""
    values = {}
    for x in expr.free_symbols:
        value = _exact(point.get(x.name))
        if value is None:
            return None
        values[x] = value
    try:
        return expr.xreplace(values)
    except (TypeError, ValueError, ZeroDivisionError):
        return None


def _number(expr):
    from ..magnitude import evaluable

    if not evaluable(expr):
        return None
    try:
        value = complex(sp.N(expr, 30))
    except (TypeError, ValueError, ZeroDivisionError, AttributeError, OverflowError):
        return None
    if value != value or abs(value) == float("inf"):
        return None
    return value


def _truth(cond):
    """The exact truth of a condition with no free symbols, or None when it has none (the
    symbolic decisions' own reading of a relation at a point)."""
    from ..symbolic import _truth as truth_at

    return truth_at(cond, {})


def _values(expr: sp.Basic, point: Mapping[str, object]):
    """The value of ``expr`` at ``point``: a truth value, a tuple of numbers or a number; None
    when it has none there."""
    at = _substitute(expr, point)
    if at is None:
        return None
    if is_condition(expr):
        return _truth(at)
    if isinstance(at, sp.Tuple):
        numbers = [_number(x) for x in at]
        return None if None in numbers else tuple(numbers)
    return _number(at)


def _close(a: complex, b: complex) -> bool:
    return abs(a - b) <= SEPARATION * (1.0 + abs(b))


def differ(answer_value, derived_value) -> bool:
    """Whether two values (of :func:`_values`) are seen to differ."""
    if isinstance(answer_value, bool) or isinstance(derived_value, bool):
        return answer_value != derived_value
    if isinstance(answer_value, tuple) or isinstance(derived_value, tuple):
        if not (isinstance(answer_value, tuple) and isinstance(derived_value, tuple)):
            return True
        if len(answer_value) != len(derived_value):
            return True
        rest = list(derived_value)
        for a in answer_value:
            match = next((b for b in rest if _close(a, b)), None)
            if match is None:
                return True
            rest.remove(match)
        return False
    return not _close(answer_value, derived_value)


def separates(answer: sp.Basic, derived: sp.Basic, point: Mapping[str, object]) -> tuple | None:
    """``(answer's value, derived value)`` at ``point`` when they differ there, else None."""
    a, d = _values(sp.sympify(answer), point), _values(sp.sympify(derived), point)
    if a is None or d is None or not differ(a, d):
        return None
    return a, d


def first_separating(answer: sp.Basic, derived: sp.Basic,
                     candidates: Iterable[tuple]) -> Counterexample | None:
    """The first of ``candidates`` (each ``(point, source, evidence)``) at which ``answer`` and
    ``derived`` differ, as a :class:`Counterexample` naming only the symbols they use; None
    when no candidate separates them.

    Examples
    --------
    >>> k_p, k_i = sp.symbols("k_p k_i", real=True)
    >>> answer, derived = (k_p >= 0) & (k_i >= 0), (k_p > 0) & (k_i > 0)
    >>> first_separating(answer, derived, [({"k_p": -1.5, "k_i": 1.0}, "numeric", "")]) is None
    True
    >>> c = first_separating(answer, derived, [({"k_p": sp.Rational(9, 16), "k_i": 0}, "symbolic", "")])
    >>> c.values, c.answer, c.derived
    ({'k_i': 0, 'k_p': 9/16}, True, False)
    """
    answer, derived = sp.sympify(answer), sp.sympify(derived)
    used = {x.name for x in answer.free_symbols | derived.free_symbols}
    for point, source, evidence in candidates:
        if not point:
            continue
        point = {str(k): v for k, v in dict(point).items()}
        found = separates(answer, derived, point)
        if found is not None:
            kept = tuple(sorted(((k, _exact(v) if not isinstance(v, float) else v) for k, v in point.items()
                                 if k in used), key=lambda kv: kv[0]))
            return Counterexample(kept, found[0], found[1], source, evidence)
    return None
