"""Claims: a statement and its named quantities, bound to a symbolic and a numeric check.

A :class:`Claim` holds the derived quantities (from analyses), what the lecture claims for each
(``claimed``, parsed safely) and how each is checked. :func:`check_claim` judges every claimed
value as a user's answer is judged (:mod:`controlproofs.answers`: symbolically against the derived
one, numerically against simulation at seeded random admissible draws), and a user's answers
with it. The result is a :class:`Verdict`; a false claim is a verdict, never an exception. How
claims and verdicts display themselves in Jupyter is :mod:`controlproofs.views`.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import sympy as sp

from . import bridge  # noqa: F401  (the loop a claim holds offers the bridge's conversions as methods)
from .analysis.audit import AuditEntry  # noqa: F401  (part of a claim)
from .analysis.conditions import positives_of
from .analysis.result import Result
from .answers.judge import (AnswerVerdict, Grade, Numeric, NumericVerdict, check_answer, judge_answer, judge_candidate, typed_text,  # noqa: F401
                            parse_answer, prepare, validate_answers)
from .answers.reading import Kind, kind_of
from .checks import NumericCheck
from .draws import DEFAULT_DRAWS, DEFAULT_SEED, MAX_DRAWS, validate_run  # noqa: F401
from .errors import ExpressionError, InputError, ModelError
from .expressions import parse_expression
from .claimed import CLAIMED_LENGTH, _claimed_form, symbol_table  # noqa: F401  (CLAIMED_LENGTH: documented here)
from .model import ClosedLoop
from .sampling import claim_rng, draw_parameters, validate_fixed  # noqa: F401
from .symbolic import Comparison, Decision, Symbolic

@dataclass(frozen=True)
class Parameter:
    """A parameter of a claim and the box its random draws come from (``[low, high]``).

    Admissibility is the symbol's assumptions (``positive``) and the claim's ``region``; the box
    only says where draws are taken and may reach outside the region's interesting part (a
    Hurwitz claim draws negative gains too).

    Examples
    --------
    A gain drawn from ``[1, 4]``:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> k_p = sp.Symbol("k_p", positive=True)
    >>> p = cp.Parameter(k_p, 1.0, 4.0)
    >>> p.name, p.low, p.high
    ('k_p', 1.0, 4.0)
    """

    symbol: sp.Symbol
    low: float
    high: float

    def __post_init__(self):
        """A box that contradicts the symbol's assumptions (a positive gain drawn from ``[-2, 4]``)
        is refused when the claim is made, naming both, rather than failing its checks later."""
        if not isinstance(self.symbol, sp.Symbol):
            raise ModelError(f"a parameter is a SymPy symbol, not {type(self.symbol).__name__} {self.symbol!r}")
        for bound in (self.low, self.high):
            if isinstance(bound, bool) or not isinstance(bound, numbers.Real) or not math.isfinite(bound):
                raise ModelError(f"parameter {self.symbol}: its box [{self.low}, {self.high}] needs two finite numbers")
        if self.low > self.high:
            raise ModelError(f"parameter {self.symbol}: its box [{self.low:g}, {self.high:g}] is empty (low > high)")
        x = self.symbol
        wrong = ("positive" if x.is_positive and self.low < 0 else "nonnegative" if x.is_nonnegative and self.low < 0
                 else "negative" if x.is_negative and self.high > 0 else "nonpositive" if x.is_nonpositive and
                 self.high > 0 else None)
        if wrong:
            raise ModelError(f"parameter {x}: it is declared {wrong}, and its box [{self.low:g}, {self.high:g}] has "
                             f"values that are not; draw it from a box of {wrong} values, or declare it real")

    @property
    def name(self) -> str:
        return self.symbol.name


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
    """A quantity for :func:`make_claim`, by keyword; ``series=(tau, 2)`` states it to ``O(tau**2)``.

    Examples
    --------
    A quantity given by keyword, here a root stated to first order in ``tau``:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> tau = sp.Symbol("tau", positive=True)
    >>> q = cp.quantity("fast", -1 / tau, "-1/tau", cp.EigenvalueSeries(tau, "fast", 1), series=(tau, 1))
    >>> q
    {'name': 'fast', 'derived': -1/tau, 'claimed': '-1/tau', 'check': EigenvalueSeries(small=tau, branch='fast', order=1, tolerance=0.2), 'comparison': <Comparison.SERIES: 'equal as series to the stated order'>, 'given': True, 'small': tau, 'order': 1}
    """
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
        ``topic/claim``, as the lecture's ids are (``first-order/p/ultimate-bound``).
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

    Examples
    --------
    A claim of the lecture, as the registry builds it:

    >>> import controlproofs as cp
    >>> claim = cp.get_claim("first-order/p/constant-disturbance")
    >>> claim.statement
    'a constant $d$ is not rejected: $v -> d/k_p$'
    >>> [(q.name, q.derived, q.claimed) for q in claim.quantities]
    [('v_inf', d/k_p, d/k_p)]
    >>> [p.name for p in claim.parameters]
    ['k_p', 'd']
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
    #: The claim's heading in the notes, in the author's words (empty: from the last part of its id)
    title: str = ""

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

    def parse(self, text: str, what: str, kind: "Kind | None" = None, decimals: dict | None = None,
              readings: list | None = None) -> sp.Basic:
        """Parse ``text`` with the claim's symbols and definitions (``K`` stands for ``D + eta``);
        with ``decimals``, a decimal written in it is kept as a symbol of its own (see
        :func:`~controlproofs.expressions.parse_expression`).

        Raises
        ------
        ExpressionError
            On malformed or unsafe text, or a value of another ``kind`` than the quantity's.
        """
        names = dict(self.symbols)
        names.update(dict(self.definitions))
        expr = parse_expression(text, names, what, decimals, readings)
        if kind is not None and kind_of(expr) is not kind:
            raise ExpressionError(f"{what}: expected {kind.value}, not {kind_of(expr).value}")
        if kind is Kind.SCALAR and expr.has(sp.oo, -sp.oo, sp.zoo, sp.nan):
            raise ExpressionError(f"{what}: {expr} is not finite")
        if kind is Kind.LIST and any(kind_of(e) is not Kind.SCALAR for e in expr):
            raise ExpressionError(f"{what}: a list of expressions is expected")
        return expr



def make_claim(id: str, statement: str, loop: ClosedLoop, results: Sequence[Result] = (),
               parameters: Sequence[Parameter] = (), quantities: Sequence = (),
               region: sp.Basic = sp.true, audit: Sequence[AuditEntry] = (), notes: Sequence[str] = (),
               definitions: Mapping[str, sp.Expr] | None = None, title: str | None = None) -> Claim:
    """Build a claim from a loop, the analyses' results and its quantities.

    Each quantity is :func:`quantity` (by keyword) or a tuple ``(name, derived, claimed, check[,
    comparison])``. ``claimed`` is text in SymPy syntax (the lecture's statement), parsed with the
    claim's own symbols by the safe parser (up to :data:`CLAIMED_LENGTH` characters; a decimal is
    refused, since a claim states exact values), or a SymPy object the derivation computed (its
    names are bound to the claim's symbols). ``definitions`` are names the lecture defines in the
    claim's setting (``K = D + eta``): an answer may use them. The steps are the loop's followed by
    every result's.

    The statement, the notes and the audit's readings are prose with maths between dollars
    (:mod:`controlproofs.prose`): ``"the bound is $D/k_p$, tight"``. Each is read here, so that
    maths that cannot be read stops the derivation with its text, not the notes build later.

    Parameters
    ----------
    id : str
        The claim's id, ``topic/claim`` (``mine/integrator/rest``): its topic is what comes before
        the last slash.
    statement : str
        One line of prose with its maths between dollars, in the notation of answers.
    loop : ClosedLoop
        The loop the claim is about, from :func:`close_loop` (its steps open the proof).
    results : sequence of Result
        The analyses whose quantities the claim uses (:func:`derive_equilibrium`, ...); their
        steps follow the loop's, in this order.
    parameters : sequence of Parameter
        Every symbol a quantity or check needs a value for, with the range it is drawn from.
    quantities : sequence
        Each a :func:`quantity` or ``(name, derived, claimed, check[, comparison])``: the derived
        expression, the statement's form (text or a SymPy object), the numeric check and how the
        two forms are compared (:class:`Comparison`).
    region : SymPy boolean
        The admissible range beyond the symbols' assumptions (``k_d > -1``); a stability claim
        lets its gains take either sign.
    audit : sequence of AuditEntry
        Readings of the lecture that the derivation confirms or corrects.
    notes : sequence of str
        Prose shown under the claim in the notes.
    definitions : mapping of str to SymPy expression, optional
        Names the lecture defines in the claim's setting (``K = D + eta``), which answers may use.
    title : str, optional
        The claim's heading in the notes, in words (no maths; ``"The characteristic
        polynomial"``); by default the last part of its id in words (``char-poly`` is "Char poly").

    Returns
    -------
    Claim

    Raises
    ------
    DerivationError
        When the prose of a statement, note, step or audit entry cannot be read
        (:class:`~controlproofs.prose.ProseError`), naming which.
    ExpressionError
        When a claimed form cannot be read with the claim's symbols.

    Examples
    --------
    A claim of one's own: a statement, the loop, and each quantity with how it is checked:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x, u, d = sp.symbols("x u d", real=True)
    >>> k, D = sp.symbols("k D", positive=True)
    >>> loop = cp.close_loop(cp.Plant((x,), (u + d,), u, d, name="integrator"), cp.Law(-k * x, (k,), name="P law"))
    >>> rest = cp.derive_equilibrium(loop)
    >>> mine = cp.make_claim("mine/integrator/rest", "a constant $d$ leaves $x -> d/k$", loop, results=[rest],
    ...                      parameters=[cp.Parameter(k, 0.5, 2.0), cp.Parameter(d, -1.0, 1.0)],
    ...                      quantities=[("x_inf", rest["x"], "d/k", cp.FinalValue(x))])
    ...
    >>> cp.check_claim(mine, draws=2).passed
    True
    """
    from .prose import check

    check(statement, f"{id}: statement")
    for i, note in enumerate(notes, 1):
        check(note, f"{id}: note {i}")
    for entry in audit:
        check(entry.reading, f"{id}: audit reading")
        check(entry.explanation, f"{id}: audit explanation")
        for text in entry.labels:
            check(text, f"{id}: audit label")
    for i, step in enumerate(tuple(loop.steps) + tuple(s for r in results for s in r.steps), 1):
        check(step.text, f"{id}: step {i}")
    steps = tuple(loop.steps) + tuple(s for r in results for s in r.steps)
    references = tuple(dict.fromkeys(ref for r in results for ref in r.references))
    specs = [q if isinstance(q, dict) else quantity(*q[:4], **({"comparison": q[4]} if len(q) > 4 else {}))
             for q in quantities]
    symbols = symbol_table(id, loop, [q["derived"] for q in specs], parameters)
    symbols.update(definitions or {})
    made = []
    for q in specs:
        made.append(Quantity(**dict(q, claimed=_claimed_form(q["claimed"], symbols, f"{id}: claimed {q['name']}"))))
    if title is not None:
        if not isinstance(title, str) or not title.strip() or "\n" in title or "$" in title or len(title) > 120:
            raise InputError(f"{id}: title: give one line of words, without maths, of at most 120 characters, "
                             f"not {title!r:.60}")
    return Claim(id, statement, loop, tuple(parameters), tuple(made), steps, region, tuple(audit),
                 tuple(notes), references, tuple(sorted((definitions or {}).items())), (title or "").strip())


# --- verdicts -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class QuantityVerdict:
    name: str
    derived: sp.Basic
    claimed: sp.Basic
    symbolic: Decision
    numeric: NumericVerdict


@dataclass(frozen=True)
class Verdict:
    """The outcome of checking one claim (and any answers given for its quantities).

    Examples
    --------
    The verdict on a claim, with the seed its draws came from:

    >>> import controlproofs as cp
    >>> verdict = cp.check_claim(cp.get_claim("first-order/p/constant-disturbance"), draws=2)
    >>> verdict.passed, verdict.seed, verdict.draws
    (True, 0, 2)
    >>> [(q.name, q.symbolic.status.value, q.numeric.status.value) for q in verdict.quantities]
    [('v_inf', 'proved', 'passed')]
    """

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
        return NumericVerdict(status, worst.max_error, worst.tolerance, self.draws, self.seed, worst.detail, worst.worst,
                              worst.summary)

    @property
    def unsimulated(self) -> tuple:
        """The names of the quantities that have no numeric check."""
        return tuple(q.name for q in self.quantities if q.numeric.status is Numeric.SKIPPED)

    @property
    def passed(self) -> bool:
        """Proved, and confirmed numerically for every quantity: a claim passes on both halves."""
        return self.symbolic is Symbolic.PROVED and all(q.numeric.status is Numeric.PASSED for q in self.quantities)

    @property
    def symbolic_only(self) -> bool:
        """Proved, nothing numeric failed, but some quantity has no numeric check: reported and
        counted apart from the claims that passed."""
        return (self.symbolic is Symbolic.PROVED and bool(self.unsimulated) and
                self.numeric.status is not Numeric.FAILED)

    @property
    def outcome(self) -> str:
        """``passed``, ``symbolic only`` or ``failed``."""
        return "passed" if self.passed else "symbolic only" if self.symbolic_only else "failed"

    @property
    def answers_right(self) -> bool:
        return all(a.right for a in self.answers)



def _ratio(n: NumericVerdict) -> float:
    if n.max_error is None:
        return 0.0
    return n.max_error / n.tolerance if n.tolerance else (math.inf if n.max_error else 0.0)


def check_claim(claim: Claim, seed: int = DEFAULT_SEED, draws: int = DEFAULT_DRAWS,
                fixed: Mapping[str, float] | None = None, answers: Mapping[str, str] | None = None,
                exact: bool = False, rtol: float | None = None) -> Verdict:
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
    exact : bool
        Require exact answers: a decimal answer is not accepted for the exact value it rounds.
        By default (False) a decimal is judged at the figures it was written with (``0.33`` is
        ``1/3`` to two figures).
    rtol : float, optional
        Judge a decimal answer within this relative tolerance of the derived value instead of at
        its written figures. Not with ``exact``.

    Returns
    -------
    Verdict
        Each quantity's symbolic and numeric verdicts with the errors and tolerances, each
        answer's grade, the seed and the number of draws.

    Raises
    ------
    InputError
        On a fixed value outside the admissible range or of an unknown name, an unknown quantity
        or a bad expression; all of them before any work is done.

    Examples
    --------
    Check a claim symbolically and by simulation at seeded random draws:

    >>> import controlproofs as cp
    >>> verdict = cp.check_claim(cp.get_claim("first-order/p/closed-loop"), seed=1, draws=2)
    >>> verdict.passed, verdict.seed
    (True, 1)
    """
    if not isinstance(claim, Claim):
        raise TypeError(f"expected a Claim (from get_claim), not {type(claim).__name__}")
    setup = prepare(claim, seed, draws, fixed)
    parsed = []
    for name, text in (answers or {}).items():
        readings = []
        parsed.append((*parse_answer(setup, name, text, readings), typed_text(name, text), tuple(readings)))
    results = []
    for q in claim.quantities:
        judged = judge_candidate(setup, q, q.claimed, diagnose=False)  # a claim's verdict has no diagnosis
        results.append(QuantityVerdict(q.name, q.derived, q.claimed, judged.symbolic, judged.numeric))
    verdicts = tuple(judge_answer(setup, q, expr, decimals, exact, rtol, typed, readings)
                     for q, expr, decimals, typed, readings in parsed)
    return Verdict(claim, tuple(results), verdicts, setup.seed, setup.count, tuple(sorted(setup.fixed.items())))
