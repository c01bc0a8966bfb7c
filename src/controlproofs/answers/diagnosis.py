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
from dataclasses import dataclass

import sympy as sp

from ..analysis.conditions import clauses_imply, condition_clauses, expand_min_max, simplify_given
from ..expressions import is_condition

#: Expressions larger than this (in operations) are not diagnosed term by term.
SMALL = 80

#: Expressions of more nodes than this are not diagnosed at all: a diagnosis names a mistake made
#: by hand, and the cancellations that look for one take seconds on thousands of terms.
LARGE = 2000


def _larger_than(expr, nodes: int) -> bool:
    """``expr`` has more than ``nodes`` nodes (counted no further than that)."""
    for seen, _ in enumerate(sp.preorder_traversal(expr)):
        if seen >= nodes:
            return True
    return False


@dataclass(frozen=True)
class Diagnosis:
    """A diagnosis: its ``kind`` (``factor``, ``reciprocal``, ``power``, ``constant``, ``missing``,
    ``added``, ``swap``, ``sign``, ``sufficient``, ``necessary``, ``neither``, ``values``,
    ``decimal``), the sentence for the instructor (``text``, which names the derived value) and
    the ``hint`` for a student: words and SymPy objects that name the mistake and never the
    derived value (a feedback policy decides whether a student sees it)."""

    kind: str
    text: str
    hint: tuple

    def __str__(self) -> str:
        return self.text


def _numeric_ratio(answer, derived, points) -> complex | None:
    """``answer/derived`` when it takes one value at every point tried (None otherwise)."""
    from .counterexample import _number

    seen = []
    for point in points[:6]:
        values = {k: v for k, v in point.items() if k in answer.free_symbols | derived.free_symbols}
        a, d = _number(answer.xreplace(values)), _number(derived.xreplace(values))
        if a is None or d is None or abs(d) < 1e-300:
            continue
        seen.append(a / d)
    if not seen or any(abs(r - seen[0]) > 1e-9 * (1 + abs(seen[0])) for r in seen):
        return None
    return seen[0]


def _shown(ratio: sp.Expr, positive) -> sp.Expr:
    """A factor as a reader writes it: the simplest of its cancelled, factored and simplified forms."""
    forms = [ratio, sp.factor(ratio), sp.powsimp(sp.radsimp(ratio))]
    try:
        forms.append(simplify_given(ratio, positive))
    except (TypeError, ValueError, NotImplementedError, sp.PolynomialError):
        pass
    return min(forms, key=lambda f: (sp.count_ops(f), len(str(f))))


def _power_of(ratio: sp.Expr):
    """``(x, n, c)`` when ``ratio`` is a constant ``c`` times ``x**n`` (a wrong power), else None."""
    if not ratio.free_symbols:
        return None
    coeff, rest = ratio.as_independent(*ratio.free_symbols, as_Add=False)
    base, exponent = rest.as_base_exp()
    if isinstance(base, sp.Symbol) and exponent.is_number and exponent != 0 and exponent.is_rational \
            and coeff.is_number:
        return base, exponent, coeff
    return None


def _zero(expr, positive, points=()) -> bool:
    """``expr`` is 0 in the region: seen non-zero at a point (cheap) is enough to say no."""
    from .counterexample import _number

    expr = sp.sympify(expr)
    for point in points[:3]:
        value = _number(expr.xreplace({k: v for k, v in point.items() if k in expr.free_symbols}))
        if value is not None and abs(value) > 1e-9 * (1 + abs(value)):
            return False
    try:
        return simplify_given(expr, positive) == 0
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


def diagnosis_of_expression(answer: sp.Expr, derived: sp.Expr, positive=(), points=()) -> Diagnosis | None:
    """The mistake of a wrong expression, when one of the known kinds is shown; else None."""
    answer, derived = sp.sympify(answer), sp.sympify(derived)
    if derived == 0 or answer == 0:
        words = "zero where the right value is not" if answer == 0 else "not zero, where the right value is 0"
        return Diagnosis("zero", words, (words,))
    if _larger_than(answer, LARGE) or _larger_than(derived, LARGE):
        return None
    positive = tuple(positive)
    points = [p for p in points if all(not isinstance(v, float) for v in p.values())]

    def zero(expr, _positive=None) -> bool:
        return _zero(expr, positive, points)

    decimal = answer.has(sp.Float)
    written = answer
    if decimal:  # decimals as written: each read as the simple number it is close to
        answer = sp.nsimplify(answer, [sp.pi, sp.E], tolerance=1e-4)
    ratio = sp.cancel(answer / derived)
    if sp.count_ops(ratio) <= 2 * SMALL:  # a large ratio is not a factor a reader would name
        ratio = simplify_given(ratio, positive)
    if ratio.is_number and ratio != 1 and ratio != 0:
        words = _factor_words(ratio)
        return Diagnosis("factor", f"{words} (it is {ratio} times {derived})", (words,))
    if isinstance(ratio, sp.sign) or (isinstance(-ratio, sp.sign)):
        x = ratio.args[0] if isinstance(ratio, sp.sign) else (-ratio).args[0]
        where = (x > 0) if isinstance(ratio, sp.sign) else (x < 0)
        return Diagnosis("sign", f"right only where {where}: it is the right value {derived} times {ratio}",
                         ("right only where ", where))
    product = _numeric_ratio(answer * derived, sp.Integer(1), points) if points else None
    if (product is not None and abs(product - 1) < 1e-9) or zero(sp.cancel(answer * derived) - 1, positive):
        if zero(answer * derived - 1, positive) or _reciprocal(answer, derived, positive):
            return Diagnosis("reciprocal", f"the reciprocal of the right value {derived}",
                             ("the reciprocal of the right value",))
    readable = []  # the ratio as a reader writes it, made once: the power and the last resort both read it

    def shown_ratio():
        if not readable:
            readable.append(_shown(ratio, positive) if sp.count_ops(ratio) <= 2 * SMALL else ratio)
        return readable[0]

    power = _power_of(sp.powsimp(sp.cancel(written / derived)) if decimal else shown_ratio())
    if power is not None:
        x, n, coeff = power
        near = coeff == 1 or (decimal and abs(complex(coeff) - 1) < 1e-4)
        if decimal:
            coeff = sp.nsimplify(coeff, [sp.pi, sp.E], tolerance=1e-4)
        has = sp.Mul(*[b ** e for b, e in derived.as_powers_dict().items() if b == x]) if derived.has(x) else 1
        factor = x ** n
        text = (f"the power of {x} is wrong: it is {derived} times {factor}"
                + ("" if near else f" times {coeff}") + f" (the right value has {has})")
        hint = ("the power of ", x, " is wrong: off by the factor ", factor) + (
            () if near else (" and the constant ", coeff))
        return Diagnosis("power", text, hint)
    difference = sp.expand(answer - derived)
    if sp.count_ops(difference) <= 2 * SMALL:
        difference = simplify_given(difference, positive)
    if difference.is_number and difference != 0:
        sign = "+" if difference > 0 else "-"
        return Diagnosis("constant", f"off by the constant {difference} (it is {derived} {sign} {abs(difference)})",
                         ("off by the constant ", difference))
    if sp.count_ops(derived) <= SMALL and sp.count_ops(answer) <= SMALL:
        right_terms = sp.Add.make_args(sp.expand(derived))
        given_terms = sp.Add.make_args(sp.expand(answer))
        missing = [t for t in right_terms if zero(difference + t, positive)]
        if len(right_terms) > 1 and missing:
            return Diagnosis("missing", f"lacks the term {missing[0]} of the right value {derived}",
                             ("a term of the right value is missing",))
        for size in range(2, min(len(right_terms), 4)):
            for subset in itertools.combinations(right_terms, size):
                if len(subset) < len(right_terms) and zero(difference + sp.Add(*subset), positive):
                    return Diagnosis("missing", f"lacks the terms {sp.Add(*subset)} of the right value {derived}",
                                     (f"{size} terms of the right value are missing",))
        extra = [t for t in given_terms if not any(zero(t - r, positive) for r in right_terms)]
        if len(extra) == 1 and zero(difference - extra[0], positive):
            return Diagnosis("added", f"adds the term {extra[0]} to the right value {derived}",
                             ("adds the term ", extra[0], " to the right value"))
        symbols = sorted(derived.free_symbols, key=str)
        for a, b in itertools.combinations(symbols, 2):
            if zero(answer - derived.xreplace({a: b, b: a}), positive):
                return Diagnosis("swap", f"swaps {a} and {b} (it is the right value with {a} and {b} exchanged)",
                                 ("swaps ", a, " and ", b))
    shown = shown_ratio()
    if sp.count_ops(shown) <= 12 and not shown.has(sp.Abs, sp.sign):
        return Diagnosis("factor", f"off by the factor {shown} (it is {shown} times {derived})",
                         ("off by the factor ", shown))
    return None


def _reciprocal(answer, derived, positive) -> bool:
    """``answer * derived = 1``, shown with radicals split where their bases are positive."""
    from ..analysis.conditions import region_substitution

    inside, _ = region_substitution(positive)
    product = (answer * derived).subs(inside)
    for form in (sp.powsimp(sp.powdenest(product, force=False)), sp.radsimp(product), sp.simplify(product)):
        if sp.simplify(form - 1) == 0:
            return True
    return False


def diagnose_expression(answer: sp.Expr, derived: sp.Expr, positive=(), points=()) -> str:
    """The mistake of a wrong expression, when one of the known kinds is proved; else ''.

    >>> k, D = sp.symbols("k D", positive=True)
    >>> diagnose_expression(2*D/k, D/k)
    'twice the right value (it is 2 times D/k)'
    >>> diagnose_expression(k/D, D/k)
    'the reciprocal of the right value D/k'
    """
    found = diagnosis_of_expression(answer, derived, positive, points)
    return found.text if found else ""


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


def diagnosis_of_condition(answer, derived, positive=(), points=()) -> Diagnosis | None:
    """Whether a wrong condition is sufficient but not necessary, necessary but not sufficient, or
    neither, with the points that show it; None when nothing is shown."""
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
        return Diagnosis("sufficient", f"sufficient but not necessary: at {_show(refused)} the derived condition "
                         "holds and yours does not (yours implies it, as SymPy shows)",
                         ("sufficient but not necessary: at ", refused, " yours does not hold, and it should"))
    if allowed is not None and necessary:
        return Diagnosis("necessary", f"necessary but not sufficient: at {_show(allowed)} yours holds and the "
                         "derived condition does not (it implies yours, as SymPy shows)",
                         ("necessary but not sufficient: at ", allowed, " yours holds, and it should not"))
    if refused is not None and allowed is not None:
        return Diagnosis("neither", f"neither sufficient nor necessary: at {_show(refused)} only the derived "
                         f"condition holds, at {_show(allowed)} only yours",
                         ("neither sufficient nor necessary: at ", refused, " yours does not hold and should, at ",
                          allowed, " it holds and should not"))
    if allowed is not None:
        return Diagnosis("neither", f"not sufficient: at {_show(allowed)} yours holds and the derived condition does "
                         "not", ("not sufficient: at ", allowed, " yours holds, and it should not"))
    if refused is not None:
        return Diagnosis("neither", f"not necessary: at {_show(refused)} the derived condition holds and yours does "
                         "not", ("not necessary: at ", refused, " yours does not hold, and it should"))
    return None


def diagnose_condition(answer, derived, positive=(), points=()) -> str:
    """:func:`diagnosis_of_condition` as the instructor's sentence ('' when nothing is shown)."""
    found = diagnosis_of_condition(answer, derived, positive, points)
    return found.text if found else ""


def diagnosis_of_list(answer, derived, positive=()) -> Diagnosis | None:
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
        return None
    parts, hint = [], []
    if unmatched:
        verb = "is" if len(unmatched) == 1 else "are"
        parts.append(f"{', '.join(map(str, unmatched))} {verb} wrong")
        hint += [item for i, x in enumerate(unmatched) for item in ((", " if i else ""), x) if item != ""]
        hint.append(f" {verb} wrong")
    if right:
        parts.append(f"{', '.join(map(str, right))} {'is' if len(right) == 1 else 'are'} missing")
        hint.append(("; " if hint else "") + f"{len(right)} of the right values {'is' if len(right) == 1 else 'are'} "
                    "missing")
    if len(given) != len(derived):
        parts.append(f"{len(given)} values given for {len(derived)}")
        hint.append(f"; {len(given)} values given for {len(derived)}")
    return Diagnosis("values", "; ".join(parts), tuple(hint))


def diagnose_list(answer, derived, positive=()) -> str:
    """:func:`diagnosis_of_list` as the instructor's sentence."""
    found = diagnosis_of_list(answer, derived, positive)
    return found.text if found else ""


def diagnosis_of(answer, derived, positive=(), points=()) -> Diagnosis | None:
    """The diagnosis of a wrong answer of any kind (None when none is shown)."""
    try:
        if isinstance(derived, sp.Tuple) and isinstance(answer, sp.Tuple):
            return diagnosis_of_list(answer, derived, positive)
        if is_condition(derived) and is_condition(answer):
            return diagnosis_of_condition(answer, derived, positive, points)
        if not is_condition(answer) and not isinstance(answer, sp.Tuple):
            return diagnosis_of_expression(answer, derived, positive, points)
    except (TypeError, ValueError, NotImplementedError, AttributeError, sp.PolynomialError, RecursionError):
        return None
    return None


def diagnose(answer, derived, positive=(), points=()) -> str:
    """The diagnosis of a wrong answer of any kind, as the instructor's sentence ('' when none)."""
    found = diagnosis_of(answer, derived, positive, points)
    return found.text if found else ""
