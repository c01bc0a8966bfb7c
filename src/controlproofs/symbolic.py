"""Symbolic decisions: is a candidate (a claim's statement, a user's answer) the derived result?

Three-valued, as SymPy's own predicates are: ``proved`` when SymPy shows the two equal (up to
a non-zero factor for polynomials, as multisets for eigenvalue lists, as equivalent conditions
inside the admissible region), ``refuted`` when they differ at an exact rational point of the
admissible region (the point is reported), ``unproved`` when neither could be shown. "Could
not decide" is never reported as "false".
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Sequence

import sympy as sp

from .analysis.conditions import normalize_condition, region_substitution, simplify_given


class Symbolic(enum.Enum):
    """The outcome of a symbolic check; the value is what reports print."""

    PROVED = "proved"
    REFUTED = "refuted"
    UNPROVED = "unproved"


class Comparison(enum.Enum):
    """How two results are compared."""

    EXPRESSION = "equal expressions"
    POLYNOMIAL = "polynomials equal up to a non-zero factor"
    MULTISET = "equal as multisets"
    CONDITION = "equivalent conditions in the admissible region"
    PROPORTIONAL = "equal up to a non-zero factor (a manifold, a surface)"


@dataclass(frozen=True)
class Decision:
    status: Symbolic
    reason: str = ""
    counterexample: tuple = ()


def _fmt_point(point) -> str:
    return ", ".join(f"{k}={v}" for k, v in sorted(((str(k), v) for k, v in point.items())))


def _value(expr, point):
    try:
        return complex(sp.N(expr.subs(point), 30))
    except (TypeError, ValueError, ZeroDivisionError):
        return None


def _is_zero(expr, positive) -> bool:
    """SymPy shows ``expr == 0``: by ``cancel``, by ``simplify`` inside the admissible region, or by
    ``Expr.equals`` (which ``simplify`` alone does not always settle for nested radicals)."""
    if sp.cancel(sp.together(expr)) == 0:
        return True
    try:
        if simplify_given(expr, positive) == 0:
            return True
        inside, _ = region_substitution(positive)
        return bool(sp.sympify(expr).subs(inside).equals(0))
    except (ValueError, TypeError, NotImplementedError):
        return False


def _restrict(points, *exprs) -> list:
    """The points, keeping only the symbols that ``exprs`` use (so reports name only those)."""
    used = set().union(*(sp.sympify(e).free_symbols for e in exprs))
    return [{k: v for k, v in p.items() if k in used} for p in points]


def _differ_at(a, b, points) -> tuple:
    """The first point where ``a`` and ``b`` have clearly different values, with both values."""
    for point in _restrict(points, a, b):
        va, vb = _value(a, point), _value(b, point)
        if va is None or vb is None:
            continue
        if abs(va - vb) > 1e-12 * (1.0 + abs(vb)):
            return point, va, vb
    return None


def _show(z: complex) -> str:
    return f"{z.real:.6g}" if abs(z.imag) < 1e-14 * (1 + abs(z)) else f"{z:.6g}"


def decide(candidate: sp.Basic, derived: sp.Basic, comparison: Comparison, points: Sequence[dict],
           positive: Sequence[sp.Expr] = (), var: sp.Symbol | None = None, variables: Sequence[sp.Symbol] = ()) -> Decision:
    """Decide whether ``candidate`` is ``derived``.

    Parameters
    ----------
    candidate, derived : SymPy objects
    comparison : Comparison
    points : sequence of dict
        Exact rational points of the admissible region (values for every free symbol), used to
        find a counterexample when SymPy cannot show equality.
    positive : sequence of Expr
        Expressions positive in the admissible region (see ``analysis.conditions``).
    var : Symbol
        The polynomial variable, for ``POLYNOMIAL``.
    variables : sequence of Symbol
        The states, for ``PROPORTIONAL``: the factor must be free of them.

    Examples
    --------
    >>> k, D = sp.symbols("k D", positive=True)
    >>> decide(D/k, D/k, Comparison.EXPRESSION, []).status
    <Symbolic.PROVED: 'proved'>
    >>> decide(D/(2*k), D/k, Comparison.EXPRESSION, [{k: 1, D: 1}]).reason
    'differs from D/k: at D=1, k=1 it is 0.5, not 1'
    """
    handler = {Comparison.EXPRESSION: _decide_expression, Comparison.POLYNOMIAL: _decide_polynomial,
               Comparison.MULTISET: _decide_multiset, Comparison.CONDITION: _decide_condition,
               Comparison.PROPORTIONAL: _decide_proportional}[comparison]
    if comparison is Comparison.PROPORTIONAL:
        return _decide_proportional(sp.sympify(candidate), sp.sympify(derived), points, tuple(variables))
    return handler(sp.sympify(candidate), sp.sympify(derived), points, tuple(positive), var)


def _decide_expression(a, b, points, positive, _var):
    if isinstance(a, sp.Tuple) != isinstance(b, sp.Tuple):
        return Decision(Symbolic.REFUTED, f"expected {'a list' if isinstance(b, sp.Tuple) else 'one expression'}")
    if _is_zero(a - b, positive):
        return Decision(Symbolic.PROVED, f"SymPy shows it equals the derived {b}")
    found = _differ_at(a, b, points)
    if found:
        point, va, vb = found
        return Decision(Symbolic.REFUTED, f"differs from {b}: at {_fmt_point(point)} it is {_show(va)}, not {_show(vb)}",
                        tuple((str(k), str(v)) for k, v in point.items()))
    return Decision(Symbolic.UNPROVED, f"SymPy could not show it equals {b}, and no sample point tells them apart")


def _decide_polynomial(a, b, points, positive, var):
    ratio = sp.cancel(sp.together(a / b))
    if var is not None and not ratio.has(var) and ratio != 0:
        return Decision(Symbolic.PROVED, f"equals the derived {b} times the non-zero factor {ratio}")
    if var is not None and ratio.has(var):
        return Decision(Symbolic.REFUTED, f"is not a constant multiple of {b}: the ratio {ratio} depends on {var}")
    return _decide_expression(a, b, points, positive, var)


def _decide_proportional(a, b, points, variables):
    """``a = c b`` with ``c`` non-zero and free of the ``variables`` (the states)."""
    ratio = sp.cancel(sp.together(a / b))
    if ratio != 0 and not ratio.free_symbols & set(variables):
        return Decision(Symbolic.PROVED, f"equals the derived {b} times the non-zero factor {ratio}")
    values = [_value(ratio, p) for p in _restrict(points, ratio)]
    values = [v for v in values if v is not None]
    if len({round(v.real, 9) for v in values}) > 1 or any(abs(v) < 1e-12 for v in values):
        return Decision(Symbolic.REFUTED, f"is not a constant multiple of {b}: the ratio {ratio} varies")
    return Decision(Symbolic.UNPROVED, f"SymPy could not show {a} proportional to {b}")


def _decide_multiset(a, b, points, positive, var):
    a_items = list(a) if isinstance(a, sp.Tuple) else [a]
    b_items = list(b) if isinstance(b, sp.Tuple) else [b]
    if len(a_items) != len(b_items):
        return Decision(Symbolic.REFUTED, f"has {len(a_items)} element(s), the derived {b} has {len(b_items)}")
    rest = list(b_items)
    for x in a_items:
        match = next((y for y in rest if _is_zero(x - y, positive)), None)
        if match is None:
            break
        rest.remove(match)
    else:
        return Decision(Symbolic.PROVED, f"SymPy shows it equals the derived {b} as a multiset")
    for point in _restrict(points, a, b):
        va = [_value(x, point) for x in a_items]
        vb = [_value(y, point) for y in b_items]
        if None in va or None in vb:
            continue
        va.sort(key=lambda z: (round(z.real, 9), z.imag))
        vb.sort(key=lambda z: (round(z.real, 9), z.imag))
        if max(abs(p - q) for p, q in zip(va, vb)) > 1e-12 * (1 + max(abs(q) for q in vb)):
            return Decision(Symbolic.REFUTED, f"differs from {b}: at {_fmt_point(point)} the values are "
                            f"[{', '.join(map(_show, va))}], not [{', '.join(map(_show, vb))}]",
                            tuple((str(k), str(v)) for k, v in point.items()))
    return Decision(Symbolic.UNPROVED, f"SymPy could not match it with {b}, and no sample point tells them apart")


def _truth(cond, point):
    value = cond.subs(point)
    if value in (sp.true, sp.false):
        return bool(value)
    try:
        return bool(sp.simplify(value))
    except TypeError:
        return None


def _decide_condition(a, b, points, positive, _var):
    try:
        if normalize_condition(a, positive) == normalize_condition(b, positive):
            return Decision(Symbolic.PROVED, f"has the same normal form as the derived {b}")
    except (ValueError, TypeError, sp.PolynomialError):
        pass
    for point in _restrict(points, a, b):
        ta, tb = _truth(a, point), _truth(b, point)
        if ta is not None and tb is not None and ta != tb:
            return Decision(Symbolic.REFUTED, f"differs from {b}: at {_fmt_point(point)} it is {ta}, the derived "
                            f"condition is {tb}", tuple((str(k), str(v)) for k, v in point.items()))
    return Decision(Symbolic.UNPROVED, f"SymPy could not show it equivalent to {b}, and no sample point tells them apart")
