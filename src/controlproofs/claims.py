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
from .checks import Measurement, NumericCheck
from .errors import InputError, ModelError
from .expressions import parse_expression
from .model import ClosedLoop, t
from .symbolic import Comparison, Decision, Symbolic, decide

DEFAULT_SEED = 0
DEFAULT_DRAWS = 5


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


@dataclass(frozen=True)
class Quantity:
    """A named result: the derived value, the claimed one, and how both are checked."""

    name: str
    derived: sp.Basic
    claimed: sp.Basic
    check: NumericCheck | None = None
    comparison: Comparison = Comparison.EXPRESSION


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

    def parse(self, text: str, what: str) -> sp.Basic:
        return parse_expression(text, self.symbols, what)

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
               parameters: Sequence[Parameter] = (), quantities: Sequence[tuple] = (),
               region: sp.Basic = sp.true, audit: Sequence[AuditEntry] = (), notes: Sequence[str] = ()) -> Claim:
    """Build a claim from a loop, the analyses' results and ``(name, derived, claimed, check[, comparison])``.

    ``claimed`` is text in SymPy syntax (the lecture's statement), parsed with the claim's own
    symbols by the safe parser. The steps are the loop's followed by every result's.
    """
    steps = tuple(loop.steps) + tuple(s for r in results for s in r.steps)
    references = tuple(dict.fromkeys(ref for r in results for ref in r.references))
    symbols = symbol_table(id, loop, [q[1] for q in quantities], parameters)
    made = []
    for q in quantities:
        name, derived, claimed = q[0], q[1], q[2]
        check = q[3] if len(q) > 3 else None
        comparison = q[4] if len(q) > 4 else Comparison.EXPRESSION
        made.append(Quantity(name, derived, parse_expression(claimed, symbols, f"{id}: claimed {name}"), check,
                             comparison))
    return Claim(id, statement, loop, tuple(parameters), tuple(made), steps, region, tuple(audit),
                 tuple(notes), references)


# --- parameter draws ----------------------------------------------------------------------------


def _admissible(claim: Claim, values: Mapping[str, float]) -> bool:
    point = {p.symbol: values[p.name] for p in claim.parameters if p.name in values}
    region = claim.region.subs(point) if claim.region is not sp.true else sp.true
    return bool(region) if region in (sp.true, sp.false) else True


def validate_fixed(claim: Claim, fixed: Mapping[str, float]) -> dict:
    """The fixed values that apply to ``claim``, each checked against its admissible range.

    Raises
    ------
    InputError
        When a value is not finite, breaks the symbol's assumptions, or lies outside ``region``.
    """
    names = {p.name: p for p in claim.parameters}
    out = {}
    for name, value in fixed.items():
        if name not in names:
            continue
        if not isinstance(value, (int, float)) or not math.isfinite(value):
            raise InputError(f"--param {name}={value}: not a finite number")
        sym = names[name].symbol
        for assumption, test in (("positive", value > 0), ("nonnegative", value >= 0), ("negative", value < 0)):
            if getattr(sym, f"is_{assumption}") and not test:
                raise InputError(f"--param {name}={value:g} is outside the admissible range of {claim.id}: "
                                 f"{name} must be {assumption}")
        out[name] = float(value)
    atoms = claim.region.args if isinstance(claim.region, sp.And) else (claim.region,)
    for atom in atoms:
        if atom is sp.true or not {x.name for x in atom.free_symbols} <= set(out):
            continue
        if not bool(atom.subs({names[n].symbol: v for n, v in out.items()})):
            given = ", ".join(f"{n}={out[n]:g}" for n in sorted(out) if names[n].symbol in atom.free_symbols)
            raise InputError(f"--param {given} is outside the admissible range of {claim.id}: needs {describe(atom)}")
    return out


def claim_rng(claim: Claim, seed: int) -> np.random.Generator:
    """The claim's own generator: independent of which other claims run."""
    return np.random.default_rng([seed, zlib.crc32(claim.id.encode())])


def draw_parameters(claim: Claim, rng: np.random.Generator, count: int, fixed: Mapping[str, float] = ()) -> list:
    """``count`` admissible draws: uniform in each parameter's box, rejected outside the region."""
    fixed = dict(fixed)
    draws = []
    for _ in range(count):
        for _attempt in range(1000):
            values = {p.name: fixed.get(p.name, float(rng.uniform(p.low, p.high))) for p in claim.parameters}
            if _admissible(claim, values):
                draws.append(values)
                break
        else:
            raise InputError(f"{claim.id}: no admissible parameter draw with {fixed}; relax --param")
    return draws


def _exact_points(claim: Claim, rng: np.random.Generator, count: int = 12) -> list:
    """Rational points of the admissible region, for symbolic counterexamples."""
    by_name = {p.name: p for p in claim.parameters}
    symbols = [x for x in claim.symbols.values()]
    points = []
    for _ in range(count * 20):
        if len(points) == count:
            break
        point = {}
        for x in symbols:
            p = by_name.get(x.name)
            lo, hi = (p.low, p.high) if p else ((0.1, 3.0) if x.is_positive else (-2.0, 2.0))
            point[x] = sp.Rational(int(rng.integers(int(lo * 16), int(hi * 16) + 1)), 16)
            if x.is_positive and point[x] <= 0:
                point[x] = sp.Rational(1, 16)
        region = claim.region.subs(point)
        if region is sp.true or (region is not sp.false and bool(region)):
            points.append(point)
    return points


# --- verdicts -----------------------------------------------------------------------------------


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
    """A user's answer for one quantity: right or wrong, and why (both checks' evidence)."""

    name: str
    given: str
    right: bool
    reason: str
    symbolic: Decision | None = None
    numeric: NumericVerdict | None = None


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

    def _repr_markdown_(self) -> str:
        n = self.numeric
        lines = [f"**{self.claim.id}**: {'passed' if self.passed else 'FAILED'} (symbolic {self.symbolic.value}, "
                 f"numeric {n.status.value}, max error {n.max_error}, tolerance {n.tolerance}, seed {self.seed})"]
        lines += [f"- answer `{a.name} = {a.given}`: {'right' if a.right else 'wrong'}, {a.reason}" for a in self.answers]
        return "\n".join(lines)


def _ratio(n: NumericVerdict) -> float:
    if n.max_error is None:
        return 0.0
    return n.max_error / n.tolerance if n.tolerance else (math.inf if n.max_error else 0.0)


def _run_numeric(claim: Claim, q: Quantity, candidate, draws, rng, seed) -> NumericVerdict:
    if q.check is None:
        return NumericVerdict(Numeric.SKIPPED, seed=seed)
    extra = draw_parameters(claim, rng, len(draws) * (q.check.draw_factor - 1)) if q.check.draw_factor > 1 else []
    samples = list(draws) + extra
    rngs = [np.random.default_rng([seed, zlib.crc32(claim.id.encode()), i]) for i in range(len(samples))]
    measurements: list[Measurement] = q.check.run(claim.loop, candidate, samples, rngs)
    j = int(np.argmax([m.error for m in measurements]))
    worst = measurements[j]
    status = Numeric.PASSED if all(m.error <= q.check.tolerance for m in measurements) else Numeric.FAILED
    return NumericVerdict(status, worst.error, q.check.tolerance, len(samples), seed, worst.detail, samples[j])


@dataclass(frozen=True)
class _Setup:
    fixed: dict
    sample: list
    points: list
    rng: np.random.Generator


def _setup(claim: Claim, seed: int, draws: int, fixed) -> _Setup:
    if draws < 1:
        raise InputError(f"--draws must be at least 1, not {draws}")
    fixed = validate_fixed(claim, dict(fixed or {}))
    rng = claim_rng(claim, seed)
    sample = draw_parameters(claim, rng, draws, fixed)
    return _Setup(fixed, sample, _exact_points(claim, rng), rng)


def _judge(claim: Claim, q: Quantity, name: str, given: str, expr, setup: _Setup, seed: int) -> AnswerVerdict:
    decision = decide(expr, q.derived, q.comparison, setup.points, claim.positive, laplace_s, claim.loop.states)
    numeric = _run_numeric(claim, q, expr, setup.sample, setup.rng, seed)
    right = decision.status is not Symbolic.REFUTED and numeric.status is not Numeric.FAILED
    reasons = [f"symbolically {decision.status.value}: {decision.reason}"]
    if numeric.status is not Numeric.SKIPPED:
        where = ", ".join(f"{k}={v:.4g}" for k, v in (numeric.worst or {}).items())
        reasons.append(f"numerically {numeric.status.value} (worst at {where}: {numeric.detail}; "
                       f"error {numeric.max_error:.3g}, tolerance {numeric.tolerance:g})")
    return AnswerVerdict(name, given, right, "; ".join(reasons), decision, numeric)


def check_answer(claim: Claim, name: str, given: str, seed: int = DEFAULT_SEED, draws: int = DEFAULT_DRAWS,
                 fixed: Mapping[str, float] | None = None) -> AnswerVerdict:
    """Check a user's expression for the quantity ``name`` of ``claim``, as the claim's own is checked.

    Examples
    --------
    >>> from controlproofs.registry import get_claim
    >>> check_answer(get_claim("first-order/p/ultimate-bound"), "bound", "D/(2*k_p)", draws=2).right
    False
    """
    q = claim.quantity(name)
    expr = claim.parse(given, f"answer {name}")
    return _judge(claim, q, name, given, expr, _setup(claim, seed, draws, fixed), seed)


def check_claim(claim: Claim, seed: int = DEFAULT_SEED, draws: int = DEFAULT_DRAWS,
                fixed: Mapping[str, float] | None = None, answers: Mapping[str, str] | None = None) -> Verdict:
    """Check every quantity of ``claim`` symbolically and numerically; check ``answers`` too.

    Parameters
    ----------
    seed : int
        Seeds the random admissible parameter draws (reported in the verdict).
    draws : int
        Number of draws for the numeric checks.
    fixed : mapping of str to float
        Parameters fixed instead of drawn (validated against the admissible range).
    answers : mapping of quantity name to text
        A user's expressions, parsed safely and checked like the claim's own.

    Raises
    ------
    InputError
        On a fixed value outside the admissible range, an unknown quantity or a bad expression.
    """
    setup = _setup(claim, seed, draws, fixed)
    parsed = {name: (claim.quantity(name), claim.parse(text, f"answer {name}")) for name, text in (answers or {}).items()}
    results = []
    for q in claim.quantities:
        judged = _judge(claim, q, q.name, str(q.claimed), q.claimed, setup, seed)
        results.append(QuantityVerdict(q.name, q.derived, q.claimed, judged.symbolic, judged.numeric))
    verdicts = tuple(_judge(claim, q, name, answers[name], expr, setup, seed) for name, (q, expr) in parsed.items())
    return Verdict(claim, tuple(results), verdicts, seed, draws, tuple(sorted(setup.fixed.items())))
