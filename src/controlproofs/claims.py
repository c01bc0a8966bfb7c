"""Claims: a statement and its named quantities, bound to a symbolic and a numeric check.

A :class:`Claim` holds the derived quantities (from analyses), what the lecture claims for each
(``claimed``, parsed safely) and how each is checked. :func:`check_claim` decides every claimed
value symbolically against the derived one (:mod:`controlproofs.symbolic`) and numerically
against simulation (:mod:`controlproofs.checks`) at seeded random admissible parameter draws,
and checks a user's answers the same way. The result is a :class:`Verdict`; a false claim is a
verdict, never an exception.
"""

from __future__ import annotations

import enum
import math
import zlib
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np
import sympy as sp

from .analysis.audit import AuditEntry  # noqa: F401  (part of a claim)
from .analysis.conditions import describe, positives_of
from .analysis.linear import s as laplace_s
from .analysis.reduction import initial_value
from .analysis.result import Result
from . import bridge  # noqa: F401  (the loop a claim holds offers the bridge's conversions as methods)
from .checks import Measurement, NumericCheck
from .checks.base import condition_at, near_boundary
from .draws import DEFAULT_DRAWS, DEFAULT_SEED, MAX_DRAWS, validate_run  # noqa: F401
from .errors import ExpressionError, InputError, ModelError
from .expressions import is_condition, parse_expression
from .model import ClosedLoop, t
from .symbolic import Comparison, Decision, Symbolic, decide
from .symbolic import decide as symbolic_decide
from .typeset import latex



class Numeric(enum.Enum):
    """The outcome of a numeric check; the value is what reports print."""

    PASSED = "passed"
    FAILED = "failed"
    SKIPPED = "skipped"


@dataclass(frozen=True)
class Parameter:
    """A parameter of a claim and the box its random draws come from (``[low, high]``).

    Admissibility is the symbol's assumptions (``positive``) and the claim's ``region``; the box
    only says where draws are taken and may reach outside the region's interesting part (a
    Hurwitz claim draws negative gains too).
    """

    symbol: sp.Symbol
    low: float
    high: float

    @property
    def name(self) -> str:
        return self.symbol.name


class Kind(enum.Enum):
    """What a quantity's value is; an answer must be of the same kind."""

    SCALAR = "an expression"
    LIST = "a list such as [a, b]"
    CONDITION = "a condition such as (k_p > 0) & (k_i > 0)"


def kind_of(value: sp.Basic) -> Kind:
    if isinstance(value, sp.Tuple):
        return Kind.LIST
    return Kind.CONDITION if is_condition(value) else Kind.SCALAR


@dataclass(frozen=True)
class Quantity:
    """A named result: the derived value, the claimed one, and how both are checked.

    ``given`` is a hypothesis of this quantity alone, added to the claim's region where it is
    decided and drawn (``omega_n = sqrt(k1)`` needs ``k1 > 0``; the claim's stability condition
    does not). ``small`` and ``order`` make a series: the value is stated to ``O(small**order)``.
    """

    name: str
    derived: sp.Basic
    claimed: sp.Basic
    check: NumericCheck | None = None
    comparison: Comparison = Comparison.EXPRESSION
    given: sp.Basic = sp.true
    small: sp.Symbol | None = None
    order: int | None = None

    @property
    def kind(self) -> Kind:
        return kind_of(self.derived)


def quantity(name: str, derived: sp.Basic, claimed: str, check: NumericCheck | None = None,
             comparison: Comparison = Comparison.EXPRESSION, given: sp.Basic = sp.true,
             series: tuple | None = None) -> dict:
    """A quantity for :func:`make_claim`, by keyword; ``series=(tau, 2)`` states it to ``O(tau**2)``."""
    small, order = series if series else (None, None)
    if series:
        comparison = Comparison.SERIES
    return dict(name=name, derived=derived, claimed=claimed, check=check, comparison=comparison, given=given,
                small=small, order=order)


@dataclass(frozen=True)
class Claim:
    """A claim of the lecture, its derivation and its checks.

    Parameters
    ----------
    id : str
        As in LECTURE.md (``first-order/p/ultimate-bound``).
    statement : str
        One line, the lecture's words.
    loop : ClosedLoop
        The closed loop the claim is about (simulated by ``controlproofs simulate``).
    parameters : tuple of Parameter
        Every symbol a quantity or check needs a value for.
    quantities : tuple of Quantity
    steps : tuple of Step
        The proof, in order.
    region : SymPy boolean
        The admissible range beyond the symbols' assumptions (``k_d > -1``).
    """

    id: str
    statement: str
    loop: ClosedLoop
    parameters: tuple
    quantities: tuple
    steps: tuple
    region: sp.Basic = sp.true
    audit: tuple = ()
    notes: tuple = ()
    references: tuple = ()
    definitions: tuple = ()

    @property
    def topic(self) -> str:
        return self.id.rsplit("/", 1)[0] if self.id.count("/") > 1 else self.id

    @property
    def positive(self) -> tuple:
        return positives_of(self.region)

    def quantity(self, name: str) -> Quantity:
        for q in self.quantities:
            if q.name == name:
                return q
        known = ", ".join(q.name for q in self.quantities) or "none"
        raise InputError(f"{self.id} has no quantity {name!r} (quantities: {known})")

    @property
    def symbols(self) -> dict:
        """Every name an answer may use: parameters, states and their initial values, ``t``, ``s``.

        A parameter takes precedence over the initial value of the same name (``x2_0`` positive
        rather than real).

        Raises
        ------
        ModelError
            When two different symbols of the claim share a name (their assumptions differ).
        """
        return symbol_table(self.id, self.loop, [q.derived for q in self.quantities], self.parameters)

    def parse(self, text: str, what: str, kind: "Kind | None" = None) -> sp.Basic:
        """Parse ``text`` with the claim's symbols and definitions (``K`` stands for ``D + eta``).

        Raises
        ------
        ExpressionError
            On malformed or unsafe text, or a value of another ``kind`` than the quantity's.
        """
        names = dict(self.symbols)
        names.update(dict(self.definitions))
        expr = parse_expression(text, names, what)
        if kind is not None and kind_of(expr) is not kind:
            raise ExpressionError(f"{what}: expected {kind.value}, not {kind_of(expr).value}")
        if kind is Kind.SCALAR and expr.has(sp.oo, -sp.oo, sp.zoo, sp.nan):
            raise ExpressionError(f"{what}: {expr} is not finite")
        if kind is Kind.LIST and any(kind_of(e) is not Kind.SCALAR for e in expr):
            raise ExpressionError(f"{what}: a list of expressions is expected")
        return expr

    def _repr_html_(self) -> str:
        from .pages import render_claim_html
        from .report import claim_notes

        return render_claim_html(claim_notes(self))

    def _repr_latex_(self) -> str:
        from .pages import render_claim_latex_cell
        from .report import claim_notes

        return render_claim_latex_cell(claim_notes(self))

    def _repr_markdown_(self) -> str:
        lines = [f"**{self.id}**: {self.statement}", ""]
        lines += [f"1. {s.text} ${sp.latex(s.expr)}$" if s.expr is not None else f"1. {s.text}" for s in self.steps]
        lines += [f"- `{q.name}` = ${sp.latex(q.derived)}$" for q in self.quantities]
        return "\n".join(lines)


def symbol_table(cid: str, loop: ClosedLoop, derived: Sequence[sp.Basic], parameters: Sequence[Parameter]) -> dict:
    """Name -> symbol for a claim: ``t``, ``s``, the loop's states and their initial values, the
    symbols of the derived quantities and the parameters (which take precedence over an initial
    value of the same name).

    Raises
    ------
    ModelError
        When two different symbols share a name (their assumptions differ).
    """
    table = {x.name: x for x in (initial_value(y) for y in loop.states)}
    found = {t, laplace_s, *loop.states, loop.disturbance, *(p.symbol for p in parameters)}
    for e in derived:
        found |= sp.sympify(e).free_symbols
    named = {}
    for x in found:
        if x.name in named and named[x.name] != x:
            raise ModelError(f"{cid}: two symbols are named {x.name} ({named[x.name].assumptions0} and "
                             f"{x.assumptions0}); use one")
        named[x.name] = x
    table.update(named)
    return dict(sorted(table.items()))


def make_claim(id: str, statement: str, loop: ClosedLoop, results: Sequence[Result] = (),
               parameters: Sequence[Parameter] = (), quantities: Sequence = (),
               region: sp.Basic = sp.true, audit: Sequence[AuditEntry] = (), notes: Sequence[str] = (),
               definitions: Mapping[str, sp.Expr] | None = None) -> Claim:
    """Build a claim from a loop, the analyses' results and its quantities.

    Each quantity is :func:`quantity` (by keyword) or a tuple ``(name, derived, claimed, check[,
    comparison])``. ``claimed`` is text in SymPy syntax (the lecture's statement), parsed with the
    claim's own symbols by the safe parser. ``definitions`` are names the lecture defines in the
    claim's setting (``K = D + eta``): an answer may use them. The steps are the loop's followed by
    every result's.
    """
    steps = tuple(loop.steps) + tuple(s for r in results for s in r.steps)
    references = tuple(dict.fromkeys(ref for r in results for ref in r.references))
    specs = [q if isinstance(q, dict) else quantity(*q[:4], **({"comparison": q[4]} if len(q) > 4 else {}))
             for q in quantities]
    symbols = symbol_table(id, loop, [q["derived"] for q in specs], parameters)
    symbols.update(definitions or {})
    made = []
    for q in specs:
        claimed = parse_expression(q["claimed"], symbols, f"{id}: claimed {q['name']}")
        made.append(Quantity(**dict(q, claimed=claimed)))
    return Claim(id, statement, loop, tuple(parameters), tuple(made), steps, region, tuple(audit),
                 tuple(notes), references, tuple(sorted((definitions or {}).items())))


# --- parameter draws ----------------------------------------------------------------------------

#: Magnitudes of a fixed parameter that the numeric checks support: beyond them time scales span
#: more than the integrators' tolerances can follow.
NUMERIC_RANGE = (1e-6, 1e6)
#: How close to the boundary of the admissible region a fixed value may lie (relative).
BOUNDARY_MARGIN = 1e-6


def _condition(claim: Claim, given: sp.Basic = sp.true) -> sp.Basic:
    return sp.And(claim.region, given)


def _admissible(claim: Claim, values: Mapping[str, float], given: sp.Basic = sp.true) -> bool:
    condition = _condition(claim, given)
    if condition is sp.true:
        return True
    holds = condition_at(condition, {p.name: values[p.name] for p in claim.parameters if p.name in values})
    return True if holds is None else holds


def validate_fixed(claim: Claim, fixed: Mapping[str, float], strict: bool = False) -> dict:
    """The fixed values that apply to ``claim``, each checked against its admissible range.

    Parameters
    ----------
    strict : bool
        Refuse a name that is not a parameter of ``claim`` (else it is ignored: ``check`` applies
        one ``--param`` to every selected claim that has it).

    Raises
    ------
    InputError
        When a value is not a finite number, breaks the symbol's assumptions, lies outside
        ``region`` or too close to its boundary, or outside :data:`NUMERIC_RANGE` in magnitude.
    """
    if not isinstance(fixed, Mapping):
        raise TypeError(f"fixed must be a mapping of parameter names to numbers, not {type(fixed).__name__}")
    names = {p.name: p for p in claim.parameters}
    out = {}
    for name, value in fixed.items():
        if name not in names:
            if strict:
                raise InputError(f"{claim.id} has no parameter {name!r} (parameters: {', '.join(names) or 'none'})")
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise InputError(f"--param {name}={value!r}: not a finite number")
        value = float(value)
        sym = names[name].symbol
        for assumption, test in (("positive", value > 0), ("nonnegative", value >= 0), ("negative", value < 0)):
            if getattr(sym, f"is_{assumption}") and not test:
                raise InputError(f"--param {name}={value:g} is outside the admissible range of {claim.id}: "
                                 f"{name} must be {assumption}")
        low, high = NUMERIC_RANGE
        if value != 0 and not low <= abs(value) <= high:
            raise InputError(f"--param {name}={value:g}: the numeric checks support magnitudes from {low:g} to "
                             f"{high:g} (time scales would span more than the integrators can follow)")
        out[name] = value
    atoms = claim.region.args if isinstance(claim.region, sp.And) else (claim.region,)
    for atom in atoms:
        if atom is sp.true or not {x.name for x in atom.free_symbols} <= set(out):
            continue
        point = {names[n].symbol: v for n, v in out.items()}
        given = ", ".join(f"{n}={out[n]:g}" for n in sorted(out) if names[n].symbol in atom.free_symbols)
        if not bool(atom.subs(point)):
            raise InputError(f"--param {given} is outside the admissible range of {claim.id}: needs {describe(atom)}")
        if isinstance(atom, (sp.StrictGreaterThan, sp.StrictLessThan, sp.Unequality)):
            gap = abs(float(atom.lhs.subs(point) - atom.rhs.subs(point)))
            scale = 1.0 + abs(float(atom.rhs.subs(point)))
            if gap < BOUNDARY_MARGIN * scale:
                raise InputError(f"--param {given} is within {BOUNDARY_MARGIN:g} of the boundary {describe(atom)} of "
                                 f"{claim.id}, where the loop is singular; the numeric checks cannot follow it there")
    return out


def claim_rng(claim: Claim, seed: int, *salt: str) -> np.random.Generator:
    """The claim's own generator: independent of which other claims run (``salt``: a quantity)."""
    return np.random.default_rng([seed, zlib.crc32(claim.id.encode()), *(zlib.crc32(x.encode()) for x in salt)])


def draw_parameters(claim: Claim, rng: np.random.Generator, count: int, fixed: Mapping[str, float] = (),
                    given: sp.Basic = sp.true) -> list:
    """``count`` admissible draws: uniform in each parameter's box, rejected outside the region
    (and outside ``given``); fixed parameters keep their value in every draw."""
    fixed = dict(fixed)
    draws = []
    for _ in range(count):
        for _attempt in range(1000):
            values = {p.name: fixed.get(p.name, float(rng.uniform(p.low, p.high))) for p in claim.parameters}
            if _admissible(claim, values, given):
                draws.append(values)
                break
        else:
            shown = ", ".join(f"{k}={v:g}" for k, v in sorted(fixed.items())) or "no fixed parameter"
            raise InputError(f"{claim.id}: no admissible parameter draw with {shown}; relax --param")
    return draws


def _exact_point_ok(claim: Claim, point: Mapping, given: sp.Basic = sp.true) -> bool:
    """Whether an exact point respects every symbol's assumptions and the region."""
    for x, v in point.items():
        if (x.is_positive and not v > 0) or (x.is_nonnegative and not v >= 0) or (x.is_negative and not v < 0):
            return False
    condition = _condition(claim, given)
    if condition is sp.true:
        return True
    by_name = {x.name: float(v) for x, v in point.items() if getattr(v, "is_real", False)}
    if len(by_name) == len(point) and not near_boundary(condition, by_name):
        holds = condition_at(condition, by_name)  # far from every boundary, floats decide
        if holds is not None:
            return holds
    try:
        return bool(condition.subs(point))
    except (TypeError, ValueError):  # undecidable there: not a point to report
        return False


def _exact_points(claim: Claim, rng: np.random.Generator, count: int = 24, given: sp.Basic = sp.true) -> list:
    """Rational points of the admissible region, for symbolic counterexamples (``t >= 0``)."""
    by_name = {p.name: p for p in claim.parameters}
    symbols = [x for x in claim.symbols.values()]
    points = []
    for _ in range(count * 20):
        if len(points) == count:
            break
        point = {}
        for x in symbols:
            p = by_name.get(x.name)
            lo, hi = (p.low, p.high) if p else ((0.1, 3.0) if x.is_positive or x == t else (-2.0, 2.0))
            point[x] = sp.Rational(int(rng.integers(int(lo * 16), int(hi * 16) + 1)), 16)
            if (x.is_positive or x == t) and point[x] <= 0:
                point[x] = sp.Rational(1, 16)
        if _exact_point_ok(claim, point, given):
            points.append(point)
    return points


# --- verdicts -----------------------------------------------------------------------------------


class Grade(enum.Enum):
    """The verdict on an answer; the value is what reports and JSON print."""

    RIGHT = "right"
    WRONG = "wrong"
    UNPROVED = "unproved"


@dataclass(frozen=True)
class NumericVerdict:
    status: Numeric
    max_error: float | None = None
    tolerance: float | None = None
    draws: int = 0
    seed: int | None = None
    detail: str = ""
    worst: Mapping | None = None


@dataclass(frozen=True)
class QuantityVerdict:
    name: str
    derived: sp.Basic
    claimed: sp.Basic
    symbolic: Decision
    numeric: NumericVerdict


@dataclass(frozen=True)
class AnswerVerdict:
    """A user's answer for one quantity: right, wrong or unproved, and why (both checks' evidence).

    ``given`` is the answer as the toolkit read it (the parsed expression), never the raw text.
    ``right`` holds only when SymPy proved the answer and simulation did not contradict it; an
    answer SymPy could neither prove nor refute is ``UNPROVED``, never right.
    """

    name: str
    given: str
    grade: Grade
    reason: str
    symbolic: Decision | None = None
    numeric: NumericVerdict | None = None

    @property
    def right(self) -> bool:
        return self.grade is Grade.RIGHT

    def _repr_html_(self) -> str:
        from .pages import render_answer_html

        return render_answer_html(self.name, {"given": self.given, "verdict": self.grade.value, "reason": self.reason})

    def _repr_markdown_(self) -> str:
        return f"**answer `{self.name} = {self.given}`: {self.grade.value.upper()}**: {self.reason}"


@dataclass(frozen=True)
class Verdict:
    """The outcome of checking one claim (and any answers given for its quantities)."""

    claim: Claim
    quantities: tuple
    answers: tuple = ()
    seed: int = DEFAULT_SEED
    draws: int = DEFAULT_DRAWS
    parameters: tuple = field(default=())

    @property
    def symbolic(self) -> Symbolic:
        statuses = {q.symbolic.status for q in self.quantities}
        for s in (Symbolic.REFUTED, Symbolic.UNPROVED):
            if s in statuses:
                return s
        return Symbolic.PROVED

    @property
    def numeric(self) -> NumericVerdict:
        ran = [q.numeric for q in self.quantities if q.numeric.status is not Numeric.SKIPPED]
        if not ran:
            return NumericVerdict(Numeric.SKIPPED, draws=self.draws, seed=self.seed)
        worst = max(ran, key=lambda n: (n.status is Numeric.FAILED, _ratio(n)))
        status = Numeric.FAILED if any(n.status is Numeric.FAILED for n in ran) else Numeric.PASSED
        return NumericVerdict(status, worst.max_error, worst.tolerance, self.draws, self.seed, worst.detail, worst.worst)

    @property
    def passed(self) -> bool:
        return self.symbolic is Symbolic.PROVED and self.numeric.status is not Numeric.FAILED

    @property
    def answers_right(self) -> bool:
        return all(a.right for a in self.answers)

    def _repr_html_(self) -> str:
        from .pages import render_verdict_html
        from .report import claim_notes, verdict_dict

        entry = verdict_dict(self)
        return render_verdict_html(claim_notes(self.claim, entry), entry["answers"])

    def _repr_latex_(self) -> str:
        n = self.numeric
        rows = [rf"\text{{{q.name.replace('_', ' ')}}} &= {latex(q.derived)} && \text{{symbolic "
                rf"{q.symbolic.status.value}, numeric {q.numeric.status.value}}}" for q in self.quantities]
        head = (rf"\text{{{self.claim.id}: {'passed' if self.passed else 'FAILED'} (seed {self.seed}, "
                rf"{n.draws} draws)}}")
        return "$$\\begin{aligned}" + head + r" \\ " + r" \\ ".join(rows) + r"\end{aligned}$$"

    def _repr_markdown_(self) -> str:
        n = self.numeric
        lines = [f"**{self.claim.id}**: {'passed' if self.passed else 'FAILED'} (symbolic {self.symbolic.value}, "
                 f"numeric {n.status.value}, max error {_sig(n.max_error)}, tolerance {_sig(n.tolerance)}, "
                 f"seed {self.seed})"]
        lines += [f"- answer `{a.name} = {a.given}`: {a.grade.value}, {a.reason}" for a in self.answers]
        return "\n".join(lines)


def _sig(x) -> str:
    return "n/a" if x is None else f"{x:.2g}"


def _ratio(n: NumericVerdict) -> float:
    if n.max_error is None:
        return 0.0
    return n.max_error / n.tolerance if n.tolerance else (math.inf if n.max_error else 0.0)


@dataclass(frozen=True)
class _Sample:
    """The draws and exact points for one hypothesis (the claim's region and a quantity's ``given``)."""

    draws: list
    points: list


class _Setup:
    """Draws and exact points, made once per hypothesis; the same for a claim's statement and answers."""

    def __init__(self, claim: Claim, seed: int, draws: int, fixed: Mapping[str, float]):
        self.claim, self.seed, self.count, self.fixed = claim, seed, draws, fixed
        self._samples: dict = {}

    def sample(self, given: sp.Basic) -> _Sample:
        if given not in self._samples:
            rng = claim_rng(self.claim, self.seed) if given is sp.true else claim_rng(self.claim, self.seed, str(given))
            draws = draw_parameters(self.claim, rng, self.count, self.fixed, given)
            self._samples[given] = _Sample(draws, _exact_points(self.claim, rng, given=given))
        return self._samples[given]

    def extra_draws(self, q: Quantity, count: int) -> list:
        rng = claim_rng(self.claim, self.seed, q.name, "extra")
        return draw_parameters(self.claim, rng, count, self.fixed, q.given)


def _run_numeric(setup: _Setup, q: Quantity, candidate) -> NumericVerdict:
    claim, seed = setup.claim, setup.seed
    if q.check is None:
        return NumericVerdict(Numeric.SKIPPED, seed=seed)
    draws = setup.sample(q.given).draws
    extra = setup.extra_draws(q, len(draws) * (q.check.draw_factor - 1)) if q.check.draw_factor > 1 else []
    samples = list(draws) + extra
    rngs = [np.random.default_rng([seed, zlib.crc32(claim.id.encode()), i]) for i in range(len(samples))]
    measurements: list[Measurement] = q.check.run(claim.loop, candidate, samples, rngs)
    j = int(np.argmax([m.error for m in measurements]))
    worst = measurements[j]
    status = Numeric.PASSED if all(m.error <= q.check.tolerance for m in measurements) else Numeric.FAILED
    return NumericVerdict(status, worst.error, q.check.tolerance, len(samples), seed, worst.detail,
                          samples[min(j, len(samples) - 1)])


def _decide(setup: _Setup, q: Quantity, expr) -> Decision:
    """The symbolic decision on ``expr`` for ``q``: deterministic given the claim, the seed and the
    draws (which pick the exact points tried), so it is kept in the derivation cache."""
    from .registry import remember

    claim = setup.claim

    def compute() -> Decision:
        sample = setup.sample(q.given)
        condition = _condition(claim, q.given)
        return decide(expr, q.derived, q.comparison, sample.points, positives_of(condition), laplace_s,
                      claim.loop.states, admissible=lambda point: _exact_point_ok(claim, point, q.given),
                      small=q.small, order=q.order)

    if claim.id not in _registered() or decide is not symbolic_decide:
        # a claim of one's own (nothing to key it by), or a decision procedure replaced (by a test)
        return compute()
    key = ("decide", q.name, sp.srepr(expr), sp.srepr(q.derived), q.comparison.value, sp.srepr(q.given), str(q.small),
           q.order, sp.srepr(claim.region), tuple((p.name, p.low, p.high) for p in claim.parameters),
           sp.srepr(sp.Tuple(*claim.loop.states)), setup.seed, setup.count, tuple(sorted(setup.fixed.items())))
    return remember(claim.id, key, compute)


def _registered() -> tuple:
    from .registry import claim_ids

    return claim_ids()


def _complex_at(setup: _Setup, q: Quantity, expr) -> Decision | None:
    """A scalar answer to a real quantity that is complex at an admissible exact point is
    refuted there (the point is the counterexample); None when no point shows it."""
    if q.kind is not Kind.SCALAR:
        return None
    for point in setup.sample(q.given).points[:6]:
        try:
            derived = complex(sp.N(q.derived.subs(point)))
            value = complex(sp.N(expr.subs(point)))
        except (TypeError, ValueError, ZeroDivisionError, AttributeError):
            continue
        if abs(derived.imag) <= 1e-12 * (1 + abs(derived)) and abs(value.imag) > 1e-9 * (1 + abs(value)):
            used = {k: v for k, v in point.items() if k in expr.free_symbols}
            where = ", ".join(f"{k}={v}" for k, v in sorted(used.items(), key=lambda kv: str(kv[0])))
            shown = f"{value.imag:.6g}*I" if abs(value.real) < 1e-12 * abs(value) else f"{value.real:.6g} {value.imag:+.6g}*I"
            return Decision(Symbolic.REFUTED, f"{expr} is complex{' at ' + where if where else ''} (it is "
                            f"{shown}), and {q.name} is real there ({derived.real:.6g})",
                            tuple((str(k), str(v)) for k, v in used.items()))
    return None


def _judge(setup: _Setup, q: Quantity, expr) -> AnswerVerdict:
    decision = _complex_at(setup, q, expr) or _decide(setup, q, expr)
    numeric = _run_numeric(setup, q, expr)
    if decision.status is Symbolic.REFUTED or numeric.status is Numeric.FAILED:
        grade = Grade.WRONG
    elif decision.status is Symbolic.PROVED:
        grade = Grade.RIGHT
    else:
        grade = Grade.UNPROVED
    reasons = [f"symbolically {decision.status.value}: {decision.reason}"]
    if grade is Grade.UNPROVED:
        reasons[0] += (" (consistent with simulation, not proved)" if numeric.status is Numeric.PASSED
                       else " (not proved, and not checked by simulation)")
    if numeric.status is not Numeric.SKIPPED:
        where = ", ".join(f"{k}={v:.4g}" for k, v in (numeric.worst or {}).items())
        reasons.append(f"numerically {numeric.status.value} (worst at {where}: {numeric.detail}; "
                       f"error {numeric.max_error:.3g}, tolerance {numeric.tolerance:.3g})")
    return AnswerVerdict(q.name, str(expr), grade, "; ".join(reasons), decision, numeric)




def _answer_text(name, given) -> None:
    if not isinstance(name, str):
        raise TypeError(f"the quantity name must be text, not {type(name).__name__}")
    if not isinstance(given, str):
        raise TypeError(f"the answer for {name} must be text, not {type(given).__name__}")


def _prepare(claim, seed, draws, fixed) -> _Setup:
    if not isinstance(claim, Claim):
        raise TypeError(f"expected a Claim (from get_claim), not {type(claim).__name__}")
    validate_run(seed, draws)
    return _Setup(claim, int(seed), int(draws), validate_fixed(claim, dict(fixed or {}), strict=True))


def _parse_answer(setup: _Setup, name: str, given: str):
    claim = setup.claim
    _answer_text(name, given)
    q = claim.quantity(name)
    return q, claim.parse(given, f"answer {name}", q.kind)


def validate_answers(claim: Claim, seed: int = DEFAULT_SEED, draws: int = DEFAULT_DRAWS,
                     fixed: Mapping[str, float] | None = None, answers: Mapping[str, str] | None = None) -> None:
    """Raise the input error :func:`check_claim` would raise, without checking anything."""
    setup = _prepare(claim, seed, draws, fixed)
    for name, text in (answers or {}).items():
        _parse_answer(setup, name, text)


def check_answer(claim: Claim, name: str, given: str, seed: int = DEFAULT_SEED, draws: int = DEFAULT_DRAWS,
                 fixed: Mapping[str, float] | None = None) -> AnswerVerdict:
    """Check a user's expression for the quantity ``name`` of ``claim``, as the claim's own is checked.

    Raises
    ------
    InputError
        On an unknown quantity, a malformed, unsafe or meaningless expression (of another kind
        than the quantity, not finite, complex where the quantity is real), a bad ``seed``,
        ``draws`` or ``fixed``.
    TypeError
        When an argument is not of the documented type.

    Examples
    --------
    >>> from controlproofs.registry import get_claim
    >>> check_answer(get_claim("first-order/p/ultimate-bound"), "bound", "D/(2*k_p)", draws=2).grade.value
    'wrong'
    """
    setup = _prepare(claim, seed, draws, fixed)
    q, expr = _parse_answer(setup, name, given)
    return _judge_answer(setup, q, expr)


def _judge_answer(setup: _Setup, q: Quantity, expr) -> AnswerVerdict:
    """A user's answer judged in a bounded child: :data:`~controlproofs.limits.ANSWER_SECONDS`
    for its decision and simulations together, and a memory limit.

    Raises
    ------
    LimitError
        When judging ran past them (the answer asked for too much).
    """
    from .limits import ANSWER_SECONDS, run_bounded

    return run_bounded(_judge, setup, q, expr, seconds=ANSWER_SECONDS, what=f"judging the answer {q.name} = {expr}")


def check_claim(claim: Claim, seed: int = DEFAULT_SEED, draws: int = DEFAULT_DRAWS,
                fixed: Mapping[str, float] | None = None, answers: Mapping[str, str] | None = None) -> Verdict:
    """Check every quantity of ``claim`` symbolically and numerically; check ``answers`` too.

    Parameters
    ----------
    seed : int
        Seeds the random admissible parameter draws (reported in the verdict), from 0.
    draws : int
        Number of draws for the numeric checks (1 to :data:`MAX_DRAWS`).
    fixed : mapping of str to float
        Parameters fixed instead of drawn, in every draw (validated against the admissible range).
    answers : mapping of quantity name to text
        A user's expressions, parsed safely and checked like the claim's own.

    Raises
    ------
    InputError
        On a fixed value outside the admissible range or of an unknown name, an unknown quantity
        or a bad expression; all of them before any work is done.
    """
    setup = _prepare(claim, seed, draws, fixed)
    parsed = [(_parse_answer(setup, name, text)) for name, text in (answers or {}).items()]
    results = []
    for q in claim.quantities:
        judged = _judge(setup, q, q.claimed)
        results.append(QuantityVerdict(q.name, q.derived, q.claimed, judged.symbolic, judged.numeric))
    verdicts = tuple(_judge_answer(setup, q, expr) for q, expr in parsed)
    return Verdict(claim, tuple(results), verdicts, setup.seed, setup.count, tuple(sorted(setup.fixed.items())))
