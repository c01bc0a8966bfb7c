"""Symbolic decisions: is a candidate (a claim's statement, a user's answer) the derived result?

Three-valued, as SymPy's own predicates are: ``proved`` when SymPy shows the two equal on the
whole admissible region, boundaries included (up to a factor shown non-zero there for
polynomials and surfaces, as multisets for eigenvalue lists, as equivalent conditions, to the
stated order for series), ``refuted`` when they differ at an exact point of the admissible region
(the point is reported; for conditions the points include each boundary), ``unproved`` when
neither could be shown. "Could not decide" is never reported as "false", nor as "true".
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Sequence

import sympy as sp

from .analysis.conditions import clauses_imply, condition_clauses, expand_min_max, is_positive_given, relational_atoms
from .analysis.cases import equivalent_by_cases, same_set
from .pieces import approximately, resolve_pieces
from .zeros import is_zero as _is_zero
from .identities import brief, equal_constants, numbers_apart, polynomial_identity, same_zero_set
from .forks import SYMBOLIC_IMPORTS
from .limits import DECISION_SECONDS, MEMORY_BYTES, LimitError, run_bounded, time_limit


class Symbolic(enum.Enum):
    """The outcome of a symbolic check; the value is what reports print.

    Examples
    --------
    The outcomes of a symbolic check:

    >>> import controlproofs as cp
    >>> [s.value for s in cp.Symbolic]
    ['proved', 'refuted', 'unproved']
    """

    PROVED = "proved"
    REFUTED = "refuted"
    UNPROVED = "unproved"


class Comparison(enum.Enum):
    """How two results are compared.

    Examples
    --------
    How a quantity's derived form is compared with what is claimed or answered:

    >>> import controlproofs as cp
    >>> [c.name for c in cp.Comparison]
    ['EXPRESSION', 'POLYNOMIAL', 'MULTISET', 'CONDITION', 'PROPORTIONAL', 'SERIES']
    >>> cp.get_claim("first-order/pi/eigenvalues").quantity("hurwitz").comparison
    <Comparison.CONDITION: 'equivalent conditions in the admissible region'>
    """

    EXPRESSION = "equal expressions"
    POLYNOMIAL = "polynomials equal up to a non-zero factor"
    MULTISET = "equal as multisets"
    CONDITION = "equivalent conditions in the admissible region"
    PROPORTIONAL = "equal up to a non-zero factor (a manifold, a surface)"
    SERIES = "equal as series to the stated order"


@dataclass(frozen=True)
class Decision:
    """A symbolic decision: its status, the reason in words and, when refuted, the point that
    refutes it (``counterexample`` as text pairs, ``point`` with the exact values)."""

    status: Symbolic
    reason: str = ""
    counterexample: tuple = ()
    point: tuple = ()


def _fmt_point(point) -> str:
    return ", ".join(f"{k}={v}" for k, v in sorted(((str(k), v) for k, v in point.items())))


def _at(point) -> str:
    """``"at k=1, D=2 "`` or nothing when the point names no symbol (two constants differ)."""
    return f"at {_fmt_point(point)} " if point else ""


def _value(expr, point):
    from .magnitude import evaluable

    try:
        at = sp.sympify(expr).subs(point)
        if not evaluable(at):
            return None
        value = complex(sp.N(at, 30))
    except (TypeError, ValueError, ZeroDivisionError, AttributeError):
        return None
    return value if value == value and abs(value) != float("inf") else None


def _restrict(points, *exprs) -> list:
    """The points, keeping only the symbols that ``exprs`` use (so reports name only those)."""
    used = set().union(*(sp.sympify(e).free_symbols for e in exprs))
    return [{k: v for k, v in p.items() if k in used} for p in points]


#: How many of the sample points are tried before SymPy seeks an identity: a wrong answer is then
#: refuted without the work of failing to prove it.
EARLY_POINTS = 3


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


def _refuted(text: str, point) -> Decision:
    return Decision(Symbolic.REFUTED, text, tuple((str(k), str(v)) for k, v in point.items()),
                    tuple((str(k), v) for k, v in point.items()))


def decide(candidate: sp.Basic, derived: sp.Basic, comparison: Comparison, points: Sequence[dict],
           positive: Sequence[sp.Expr] = (), var: sp.Symbol | None = None, variables: Sequence[sp.Symbol] = (),
           admissible=None, small: sp.Symbol | None = None, order: int | None = None,
           seconds: float = DECISION_SECONDS, isolated: bool = True) -> Decision:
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
    admissible : callable, optional
        ``admissible(point) -> bool``: whether an exact point lies in the admissible region (for
        the boundary points of conditions and the zeros of a factor).
    small, order : Symbol, int
        For ``SERIES``: the candidate must equal ``derived`` up to ``O(small**order)``.
    seconds : float
        SymPy gets this long; after it the decision is ``unproved``.
    isolated : bool
        Decide in a bounded child process (:func:`~controlproofs.limits.run_bounded`: its time
        and memory limits hold even where SymPy ignores the alarm). ``False`` decides here under
        the alarm alone: cheaper, for a caller that is bounded already or decides many small
        things (a property test).

    Examples
    --------
    >>> k, D = sp.symbols("k D", positive=True)
    >>> decide(D/k, D/k, Comparison.EXPRESSION, []).status
    <Symbolic.PROVED: 'proved'>
    >>> decide(D/(2*k), D/k, Comparison.EXPRESSION, [{k: 1, D: 1}]).reason
    'differs from D/k: at D=1, k=1 it is 0.5, not 1'
    """
    admissible = admissible or (lambda point: True)
    candidate, derived = sp.sympify(candidate), sp.sympify(derived)
    arguments = (candidate, derived, comparison, points, tuple(positive), var, tuple(variables), admissible, small, order)
    try:
        if not isolated:
            with time_limit(seconds, "the symbolic decision"):
                return _decide_now(*arguments)
        return run_bounded(_decide_now, *arguments, seconds=seconds, what="the symbolic decision",
                           imports=SYMBOLIC_IMPORTS)
    except LimitError as err:
        if "memory" in str(err) or "ended the process" in str(err):
            return Decision(Symbolic.UNPROVED, f"SymPy could not decide within {MEMORY_BYTES / 2 ** 30:.3g} GiB of "
                            "memory")
        return Decision(Symbolic.UNPROVED, f"SymPy could not decide within {seconds:g} s")


def _decide_now(candidate, derived, comparison, points, positive, var, variables, admissible, small, order) -> Decision:
    if candidate == derived:  # the same object (oo and oo, True and True): nothing to show
        return Decision(Symbolic.PROVED, f"is the derived {brief(derived)} itself")
    if comparison is Comparison.PROPORTIONAL:
        return _decide_proportional(candidate, derived, points, variables, positive, admissible)
    if comparison is Comparison.POLYNOMIAL:
        return _decide_polynomial(candidate, derived, points, positive, var, admissible)
    if comparison is Comparison.MULTISET:
        return _decide_multiset(candidate, derived, points, positive)
    if comparison is Comparison.CONDITION:
        return _decide_condition(candidate, derived, points, positive, admissible)
    if comparison is Comparison.SERIES:
        return _decide_series(candidate, derived, points, positive, small, order)
    return _decide_expression(candidate, derived, points, positive)


def _decide_expression(a, b, points, positive):
    a, b = resolve_pieces(sp.sympify(a), positive), resolve_pieces(sp.sympify(b), positive)
    if isinstance(a, sp.Tuple) != isinstance(b, sp.Tuple):
        return Decision(Symbolic.REFUTED, f"expected {'a list' if isinstance(b, sp.Tuple) else 'one expression'}")
    apart = numbers_apart(a, b)
    if apart is not None:  # two numbers that differ at 30 digits: no identity to look for
        return Decision(Symbolic.REFUTED, f"differs from {brief(b)}: it is {_show(apart[0])}, not {_show(apart[1])}")
    identity = polynomial_identity(a, b, points)
    if identity is not None and identity[0]:
        return Decision(Symbolic.PROVED, f"SymPy shows it equals the derived {brief(b)} (as polynomials)")
    if identity is not None and identity[1] is not None:
        point = identity[1]
        va, vb = sp.sympify(a).xreplace(point), sp.sympify(b).xreplace(point)
        shown_a, shown_b = _show(complex(sp.N(va, 30))), _show(complex(sp.N(vb, 30)))
        exactly = f" (exactly, they differ by {brief(va - vb)})" if shown_a == shown_b else ""
        return _refuted(f"differs from {brief(b)}: {_at(point)}it is {shown_a}, not {shown_b}{exactly}", point)
    # a wrong answer differs at one of the first points as a rule: it is refuted there before an
    # identity is sought (the same first point as the search of every point finds)
    found = _differ_at(a, b, points[:EARLY_POINTS]) if identity is None else None
    if identity is None and not found and (_is_zero(a - b, positive) or equal_constants(a, b)):
        return Decision(Symbolic.PROVED, f"SymPy shows it equals the derived {brief(b)}")
    found = found or _differ_at(a, b, points)
    if found:
        point, va, vb = found
        return _refuted(f"differs from {brief(b)}: {_at(point)}it is {_show(va)}, not {_show(vb)}", point)
    return Decision(Symbolic.UNPROVED, f"SymPy could not show it equals {brief(b)}, and no sample point tells them "
                    "apart")


def _zeros(expr, bases, admissible):
    """Admissible exact points where ``expr`` vanishes: ``expr = 0`` solved for one symbol at a
    time, the others at a base point's rational values."""
    for base in bases:
        for x in sorted(expr.free_symbols, key=str):
            rest = {k: v for k, v in base.items() if k != x}
            try:
                roots = sp.solve(sp.Eq(expr.subs(rest), 0), x)
            except (NotImplementedError, ValueError, TypeError):
                continue
            for r in roots:
                if getattr(r, "is_real", False) and not r.free_symbols:
                    point = {**base, x: r}
                    if admissible(point):
                        yield point


def _zero_of(factor, points, admissible) -> dict | None:
    """An admissible exact point where ``factor`` vanishes."""
    return next(_zeros(factor, points[:4], admissible), None)


def _nonzero_factor(ratio, derived, points, positive, admissible, free_of) -> Decision:
    """``candidate = ratio * derived``: proved when ``ratio`` is shown non-zero in the region."""
    if ratio == 0:
        return Decision(Symbolic.REFUTED, "is identically zero")
    if ratio.is_number or is_positive_given(ratio, positive) or is_positive_given(-ratio, positive) \
            or ratio.is_nonzero:
        return Decision(Symbolic.PROVED, f"equals the derived {derived} times the factor {brief(ratio)}, non-zero in "
                        "the admissible region")
    zero = _zero_of(ratio, points, admissible)
    if zero is not None:
        zero = {k: v for k, v in zero.items() if k in ratio.free_symbols}
        return _refuted(f"equals the derived {derived} times {brief(ratio)}, which vanishes {_at(zero)}(the candidate is "
                        f"then 0{free_of})", zero)
    return Decision(Symbolic.UNPROVED, f"equals the derived {derived} times {brief(ratio)}, which SymPy could not show "
                    "non-zero in the admissible region")


def _decide_polynomial(a, b, points, positive, var, admissible):
    if a.has(sp.Tuple) or b.has(sp.Tuple):
        return Decision(Symbolic.REFUTED, "expected one polynomial, not a list")
    ratio = sp.cancel(sp.together(a / b))
    if var is not None and ratio.has(var):
        return Decision(Symbolic.REFUTED, f"is not a constant multiple of {brief(b)}: the ratio {brief(ratio)} depends on {var}")
    if var is not None:
        return _nonzero_factor(ratio, b, points, positive, admissible, "")
    return _decide_expression(a, b, points, positive)


def _decide_proportional(a, b, points, variables, positive, admissible):
    """``a = c b`` with ``c`` non-zero and free of the ``variables`` (the states)."""
    ratio = sp.cancel(sp.together(a / b))
    if not ratio.free_symbols & set(variables):
        return _nonzero_factor(ratio, b, points, positive, admissible, " everywhere")
    values = [_value(ratio, p) for p in _restrict(points, ratio)]
    values = [v for v in values if v is not None]
    if len({round(v.real, 9) for v in values}) > 1 or any(abs(v) < 1e-12 for v in values):
        return Decision(Symbolic.REFUTED, f"is not a constant multiple of {brief(b)}: the ratio {brief(ratio)} varies with the state")
    return Decision(Symbolic.UNPROVED, f"SymPy could not show {brief(a)} proportional to {brief(b)}")


def _decide_multiset(a, b, points, positive):
    a_items = list(a) if isinstance(a, sp.Tuple) else [a]
    b_items = list(b) if isinstance(b, sp.Tuple) else [b]
    if len(a_items) != len(b_items):
        return Decision(Symbolic.REFUTED, f"has {len(a_items)} element(s), the derived {brief(b)} has {len(b_items)}")
    if not any(sp.sympify(x).free_symbols for x in a_items + b_items):
        # numbers (radicals, CRootOf): values to 30 digits separate two lists at once, where matching
        # each pair symbolically can take long; lists that agree numerically are still matched below
        try:
            va = sorted((approximately(x) for x in a_items), key=lambda z: (round(z.real, 9), z.imag))
            vb = sorted((approximately(y) for y in b_items), key=lambda z: (round(z.real, 9), z.imag))
        except (TypeError, ValueError, ArithmeticError):
            va = vb = None
        if va is not None and max(abs(p - q) for p, q in zip(va, vb)) > 1e-9 * (1 + max(abs(q) for q in vb)):
            return _refuted(f"differs from {brief(b)}: the values are [{', '.join(map(_show, va))}], not "
                            f"[{', '.join(map(_show, vb))}]", {})
    rest = list(b_items)
    for x in a_items:
        match = next((y for y in rest if _is_zero(x - y, positive)), None)
        if match is None:
            break
        rest.remove(match)
    else:
        return Decision(Symbolic.PROVED, f"SymPy shows it equals the derived {brief(b)} as a multiset")
    for point in _restrict(points, a, b):
        va = [_value(x, point) for x in a_items]
        vb = [_value(y, point) for y in b_items]
        if None in va or None in vb:
            continue
        va.sort(key=lambda z: (round(z.real, 9), z.imag))
        vb.sort(key=lambda z: (round(z.real, 9), z.imag))
        if max(abs(p - q) for p, q in zip(va, vb)) > 1e-12 * (1 + max(abs(q) for q in vb)):
            return _refuted(f"differs from {brief(b)}: {_at(point)}the values are [{', '.join(map(_show, va))}], not "
                            f"[{', '.join(map(_show, vb))}]", point)
    return Decision(Symbolic.UNPROVED, f"SymPy could not match it with {brief(b)}, and no sample point tells them apart")


def _decide_series(a, b, points, positive, small, order):
    """``a - b = O(small**order)``: every term of lower order in the expansion of ``a - b`` vanishes."""
    diff = sp.sympify(a - b)
    expansion = sp.expand(sp.series(diff, small, 0, order).removeO())
    terms = sp.collect(expansion, small, evaluate=False) if expansion != 0 else {}
    wrong = []
    for power, coeff in terms.items():
        if _is_zero(coeff, positive):
            continue
        wrong.append((power, coeff))
    if not wrong:
        return Decision(Symbolic.PROVED, f"agrees with the derived {brief(b)} to O({small}**{order})")
    def exponent(power):
        base, e = power.as_base_exp()
        return e if base == small else 0

    power, coeff = min(wrong, key=lambda pc: exponent(pc[0]))
    term = sp.Mul(power, coeff)
    for point in _restrict(points, coeff):
        value = _value(coeff, point)
        if value is not None and abs(value) > 1e-12:
            return _refuted(f"differs from {brief(b)} below O({small}**{order}): by {brief(term)}, which {_at(point)}is "
                            f"{_show(value)} times {power}", point)
    return Decision(Symbolic.UNPROVED, f"differs from {brief(b)} by {brief(term)} below O({small}**{order}), which SymPy could "
                    "not show to be zero or not")


def _truths_differ(a, b, a_, b_, candidates) -> Decision | None:
    """Refuted at the first point of ``candidates`` where the conditions (``a_``, ``b_``: with
    ``Min``/``Max`` written out) have different truths; None when no point tells them apart."""
    for point in _restrict(candidates, a, b):
        ta, tb = _truth(a_, point), _truth(b_, point)
        if ta is not None and tb is not None and ta != tb:
            return _refuted(f"differs from {brief(b)}: {_at(point)}it is {ta}, the derived condition is {tb}", point)
    return None


def _univariate(a, b, positive) -> Decision | None:
    """Conditions in one symbol, compared as sets of the real line: proved, or refuted at a point
    of their difference; None when SymPy cannot say."""
    free = sp.sympify(a).free_symbols | sp.sympify(b).free_symbols
    if len(free) != 1:
        return None
    (x,) = free
    region = sp.And(*(p > 0 for p in positive if p.free_symbols <= {x}))
    same = same_set(a, b, x, region)
    if same is True:
        return Decision(Symbolic.PROVED, f"holds for the same {x} as the derived {brief(b)} (SymPy solves both)")
    if same is False:
        point = _point_between(a, b, x, region)
        if point is not None:
            ta = _truth(a, {x: point})
            return _refuted(f"differs from {brief(b)}: at {x}={point} it is {ta}, the derived condition is {not ta}",
                            {x: point})
    return None


def _point_between(a, b, x, region):
    """An exact point where exactly one of the conditions in ``x`` holds."""
    from .analysis.cases import solution_set

    sa, sb = solution_set(a, x, region), solution_set(b, x, region)
    difference = sp.Union(sp.Complement(sa, sb), sp.Complement(sb, sa))
    for piece in (difference.args if isinstance(difference, sp.Union) else (difference,)):
        if isinstance(piece, sp.FiniteSet) and piece.args and piece.args[0].is_real:
            return piece.args[0]
        if isinstance(piece, sp.Interval):
            low, high = piece.start, piece.end
            if low.is_finite and high.is_finite:
                return (low + high) / 2
            if low.is_finite:
                return low + 1
            if high.is_finite:
                return high - 1
            return sp.Integer(0)
    return None


def _truth(cond, point):
    """The truth of ``cond`` at an exact point, or None when it cannot be decided."""
    from .magnitude import evaluable

    value = cond.subs(point)
    if value in (sp.true, sp.false):
        return bool(value)
    if not evaluable(value):
        return None
    try:
        decided = {}
        for rel in relational_atoms(value):
            g = sp.simplify(rel.lhs - rel.rhs)
            decided[rel] = type(rel)(0 if g == 0 else sp.N(g, 50), 0)
        value = value.subs(decided)
        return bool(value) if value in (sp.true, sp.false) else None
    except (TypeError, ValueError, AttributeError):
        return None


def boundary_points(conditions, points, admissible, limit: int = 24) -> list:
    """Exact points on the boundary of each relational in ``conditions``.

    For each relational ``g op h``, at the first base points, ``g = h`` is solved for each of its
    symbols in turn with the others at the base point's rational values; admissible real roots give
    points where a strict and a non-strict inequality differ.
    """
    out = []
    for rel in dict.fromkeys(r for c in conditions for r in relational_atoms(c)):
        for point in _zeros(rel.lhs - rel.rhs, points[:3], admissible):
            out.append(point)
            if len(out) >= limit:
                return out
    return out


def _decide_condition(a, b, points, positive, admissible):
    if same_zero_set(a, b):
        return Decision(Symbolic.PROVED, f"holds at the same points as the derived {brief(b)} (the same equation, "
                        "up to a non-zero factor)")
    if isinstance(a, sp.logic.boolalg.BooleanAtom) and isinstance(b, sp.logic.boolalg.BooleanAtom):
        return Decision(Symbolic.PROVED if a == b else Symbolic.REFUTED,
                        f"{'is' if a == b else 'is not'} the derived {brief(b)}")
    a_, b_ = expand_min_max(a), expand_min_max(b)
    if len(sp.sympify(a).free_symbols | sp.sympify(b).free_symbols) != 1:  # one symbol: compared as sets first
        # a wrong condition differs at one of the first points as a rule: refuted there before any
        # proof is sought (the same first point as the search of every point finds)
        differs = _truths_differ(a, b, a_, b_, points[:EARLY_POINTS])
        if differs is not None:
            return differs
    try:
        ca, cb = condition_clauses(a, positive), condition_clauses(b, positive)
        if ca == cb:
            return Decision(Symbolic.PROVED, f"has the same normal form as the derived {brief(b)}")
        if clauses_imply(ca, cb) and clauses_imply(cb, ca):
            return Decision(Symbolic.PROVED, f"implies the derived {brief(b)} and is implied by it (SymPy)")
    except (ValueError, TypeError, AttributeError, NotImplementedError, sp.PolynomialError):
        pass
    if equivalent_by_cases(a, b, positive):
        return Decision(Symbolic.PROVED, f"is the derived {brief(b)}, case by case on the signs of its factors (SymPy)")
    single = _univariate(a, b, positive)
    if single is not None:
        return single
    candidates = list(points) + boundary_points([a_, b_], list(points), admissible)
    differs = _truths_differ(a, b, a_, b_, candidates)
    if differs is not None:
        return differs
    return Decision(Symbolic.UNPROVED, f"SymPy could not show it equivalent to {brief(b)}, and no point tried (boundaries "
                    "included) tells them apart")
