"""What is wrong with a wrong answer, derived and proved, without a rule written for the mistake.

For an expression: off by a constant factor (``twice the right value``, ``the wrong sign``) or a
factor in the symbols, off by a constant term, the reciprocal, one term of the right answer
missing or one added, two symbols swapped. For a condition: sufficient but not necessary (with a
point the truth allows and the answer refuses), necessary but not sufficient (the reverse), or
neither. For a list of eigenvalues: which of them are wrong. Each is established exactly (a
ratio that simplifies to a number, a difference to a term, an implication SymPy shows) or not
said; a diagnosis adds to the counterexample, never replaces it.
"""

from __future__ import annotations

import itertools

import sympy as sp

from ..analysis.conditions import clauses_imply, condition_clauses, expand_min_max, simplify_given
from ..expressions import is_condition

#: Expressions larger than this (in operations) are not diagnosed term by term.
SMALL = 80


def _zero(expr, positive) -> bool:
    try:
        return simplify_given(sp.sympify(expr), positive) == 0
    except (TypeError, ValueError, NotImplementedError, sp.PolynomialError):
        return False


def _factor_words(ratio: sp.Expr) -> str:
    words = {2: "twice the right value", sp.Rational(1, 2): "half the right value", -1: "the right value with the "
             "wrong sign", 3: "three times the right value", sp.Rational(1, 3): "a third of the right value",
             4: "four times the right value", sp.Rational(1, 4): "a quarter of the right value"}
    if ratio in words:
        return words[ratio]
    if ratio.is_number and ratio.is_negative:
        return f"{-ratio} times the right value, with the wrong sign"
    return f"{ratio} times the right value"


def diagnose_expression(answer: sp.Expr, derived: sp.Expr, positive=()) -> str:
    """The mistake of a wrong expression, when one of the known kinds is proved; else ''.

    >>> k, D = sp.symbols("k D", positive=True)
    >>> diagnose_expression(2*D/k, D/k)
    'twice the right value (it is 2 times D/k)'
    >>> diagnose_expression(k/D, D/k)
    'the reciprocal of the right value D/k'
    """
    answer, derived = sp.sympify(answer), sp.sympify(derived)
    if derived == 0 or answer == 0:
        return "zero where the right value is not" if answer == 0 else "not zero, and the right value is 0"
    positive = tuple(positive)
    if answer.has(sp.Float):  # decimals as written: each read as the simple number it is close to
        answer = sp.nsimplify(answer, [sp.pi, sp.E], tolerance=1e-4)
    ratio = simplify_given(sp.cancel(answer / derived), positive)
    if ratio.is_number and ratio != 1 and ratio != 0:
        return f"{_factor_words(ratio)} (it is {ratio} times {derived})"
    if isinstance(ratio, sp.sign) or (isinstance(-ratio, sp.sign)):
        x = ratio.args[0] if isinstance(ratio, sp.sign) else (-ratio).args[0]
        where = ">" if isinstance(ratio, sp.sign) else "<"
        return f"right only where {x} {where} 0: it is the right value {derived} times {ratio}"
    if _zero(sp.cancel(answer * derived) - 1, positive):
        return f"the reciprocal of the right value {derived}"
    difference = simplify_given(sp.expand(answer - derived), positive)
    if difference.is_number and difference != 0:
        return f"off by the constant {difference} (it is {derived} {'+' if difference > 0 else '-'} {abs(difference)})"
    if sp.count_ops(derived) <= SMALL and sp.count_ops(answer) <= SMALL:
        right_terms = sp.Add.make_args(sp.expand(derived))
        given_terms = sp.Add.make_args(sp.expand(answer))
        missing = [t for t in right_terms if _zero(difference + t, positive)]
        if len(right_terms) > 1 and missing:
            return f"lacks the term {missing[0]} of the right value {derived}"
        for size in range(2, min(len(right_terms), 4)):
            for subset in itertools.combinations(right_terms, size):
                if len(subset) < len(right_terms) and _zero(difference + sp.Add(*subset), positive):
                    return f"lacks the terms {sp.Add(*subset)} of the right value {derived}"
        extra = [t for t in given_terms if not any(_zero(t - r, positive) for r in right_terms)]
        if len(extra) == 1 and _zero(difference - extra[0], positive):
            return f"adds the term {extra[0]} to the right value {derived}"
        symbols = sorted(derived.free_symbols, key=str)
        for a, b in itertools.combinations(symbols, 2):
            if _zero(answer - derived.xreplace({a: b, b: a}), positive):
                return f"swaps {a} and {b} (it is the right value with {a} and {b} exchanged)"
    if sp.count_ops(ratio) <= 12 and not ratio.has(sp.Abs, sp.sign):
        return f"off by the factor {ratio} (it is {ratio} times {derived})"
    return ""


def _holds(cond, point):
    """Whether ``cond`` holds at ``point`` (exactly); None where it has no truth value (on the
    boundary ``k2 = L`` a condition with ``k2 - L`` in a denominator compares ``zoo``)."""
    try:
        value = sp.sympify(cond).xreplace(point)
    except (TypeError, ValueError, ZeroDivisionError):
        return None
    if value in (sp.true, sp.false):
        return bool(value)
    try:
        value = value.subs({r: type(r)(sp.N(r.lhs - r.rhs, 30), 0) for r in value.atoms(sp.core.relational.Relational)})
        return bool(value) if value in (sp.true, sp.false) else None
    except (TypeError, ValueError):
        return None


def _show(point) -> str:
    return ", ".join(f"{k}={v}" for k, v in sorted(point.items(), key=lambda kv: str(kv[0])))


def diagnose_condition(answer, derived, positive=(), points=()) -> str:
    """Whether a wrong condition is sufficient but not necessary, necessary but not sufficient, or
    neither, with the points that show it; '' when nothing is shown."""
    answer, derived = expand_min_max(sp.sympify(answer)), expand_min_max(sp.sympify(derived))
    positive = tuple(positive)
    try:
        ca, cd = condition_clauses(answer, positive), condition_clauses(derived, positive)
        sufficient, necessary = clauses_imply(ca, cd), clauses_imply(cd, ca)
    except (ValueError, TypeError, AttributeError, NotImplementedError, sp.PolynomialError):
        sufficient = necessary = False
    used = (answer.free_symbols | derived.free_symbols)
    refused = allowed = None
    for point in points:
        point = {k: v for k, v in point.items() if k in used}
        a, d = _holds(answer, point), _holds(derived, point)
        if a is None or d is None:
            continue
        if d and not a and refused is None:
            refused = point
        if a and not d and allowed is None:
            allowed = point
    # "sufficient" and "necessary" are said only where SymPy shows the implication; a point alone
    # shows only that the answer is not the other one
    if refused is not None and sufficient:
        return (f"sufficient but not necessary: at {_show(refused)} the derived condition holds and yours does not"
                " (yours implies it, as SymPy shows)")
    if allowed is not None and necessary:
        return (f"necessary but not sufficient: at {_show(allowed)} yours holds and the derived condition does not"
                " (it implies yours, as SymPy shows)")
    if refused is not None and allowed is not None:
        return (f"neither sufficient nor necessary: at {_show(refused)} only the derived condition holds, at "
                f"{_show(allowed)} only yours")
    if allowed is not None:
        return f"not sufficient: at {_show(allowed)} yours holds and the derived condition does not"
    if refused is not None:
        return f"not necessary: at {_show(refused)} the derived condition holds and yours does not"
    return ""


def diagnose_list(answer, derived, positive=()) -> str:
    """Which eigenvalues of a wrong list are wrong, and which right ones it lacks."""
    given, right = list(answer), list(derived)
    unmatched = []
    for x in given:
        match = next((y for y in right if _zero(x - y, positive)), None)
        if match is None:
            unmatched.append(x)
        else:
            right.remove(match)
    if not unmatched and not right:
        return ""
    parts = []
    if unmatched:
        parts.append(f"{', '.join(map(str, unmatched))} {'is' if len(unmatched) == 1 else 'are'} wrong")
    if right:
        parts.append(f"{', '.join(map(str, right))} {'is' if len(right) == 1 else 'are'} missing")
    if len(given) != len(derived):
        parts.append(f"{len(given)} values given for {len(derived)}")
    return "; ".join(parts)


def diagnose(answer, derived, positive=(), points=()) -> str:
    """The diagnosis of a wrong answer of any kind ('' when none is shown)."""
    try:
        if isinstance(derived, sp.Tuple) and isinstance(answer, sp.Tuple):
            return diagnose_list(answer, derived, positive)
        if is_condition(derived) and is_condition(answer):
            return diagnose_condition(answer, derived, positive, points)
        if not is_condition(answer) and not isinstance(answer, sp.Tuple):
            return diagnose_expression(answer, derived, positive)
    except (TypeError, ValueError, NotImplementedError, AttributeError, sp.PolynomialError, RecursionError):
        return ""
    return ""
