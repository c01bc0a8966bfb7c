"""Design questions: "choose k_p and k_i so that ...", judged by derivation and by simulation.

A :class:`Design` names the parameters a student chooses, the values the question gives, and its
requirements, each a quantity of one of the lecture's claims (or one's own) and what it must be:
a condition that must hold (stability), or a value at most, at least, below or above a limit (an
ultimate bound, an amplitude, a decay rate). A student answers with numbers (``k_p = 3, k_i =
2``). :func:`judge_design` puts them, with the given values, into each requirement's derived
quantity and decides it exactly (an answer on a boundary is judged as the requirement's
inequality says), and checks the claim at those numbers by simulation: a requirement is met
only when both say so. The verdict names each requirement that fails, with its value.
"""

from __future__ import annotations

import html
import re
from dataclasses import dataclass

import sympy as sp

from ..errors import InputError

#: How a requirement relates a quantity's value to its limit.
RELATIONS = {"holds": None, "at_most": sp.Le, "at_least": sp.Ge, "below": sp.Lt, "above": sp.Gt}
_SAID = {"at_most": "at most", "at_least": "at least", "below": "below", "above": "above"}


@dataclass(frozen=True)
class Requirement:
    """A claim's quantity and what it must be: ``holds`` (a condition) or a relation to ``limit``;
    ``text`` is how the sheet says it (default: the relation in the notes' notation)."""

    claim: str
    quantity: str
    relation: str = "holds"
    limit: sp.Basic | None = None
    text: str = ""

    def __post_init__(self):
        if self.relation not in RELATIONS:
            raise InputError(f"requirement {self.claim} {self.quantity}: relation {self.relation!r}: one of "
                             f"{', '.join(RELATIONS)}")
        if (self.relation == "holds") != (self.limit is None):
            raise InputError(f"requirement {self.claim} {self.quantity}: a limit goes with at_most, at_least, below "
                             "or above, and only with them")

    def relational(self) -> sp.Basic | None:
        """``quantity <= limit`` (and so on) as a relation, or None for a condition that holds."""
        relation = RELATIONS[self.relation]
        return None if relation is None else relation(sp.Symbol(self.quantity), self.limit, evaluate=False)

    def said(self, fmt: str = "text") -> str:
        """The requirement in words and the notes' notation: ``amplitude ≤ 1/10``, ``hurwitz holds``."""
        from .. import mathtext

        if self.text:
            return html.escape(self.text) if fmt == "html" else self.text
        if self.relation == "holds":
            return f"the condition {_code(self.quantity, fmt)} holds"
        return (mathtext.html if fmt == "html" else mathtext.text)(self.relational())


def _code(name: str, fmt: str) -> str:
    return f"<code>{html.escape(name)}</code>" if fmt == "html" else name


@dataclass(frozen=True)
class Design:
    """A design question: the parameters chosen, the values given, the requirements, and
    optionally an ``example`` answer the instructor knows meets them (checked before a sheet is
    written, so no question is set that no answer meets). Made by :func:`design_from`.

    Examples
    --------
    >>> import controlproofs as cp
    >>> design = cp.design_from({"choose": ["k_p", "k_i"], "requirements": [
    ...     {"claim": "first-order/pi/eigenvalues", "quantity": "hurwitz"}]})
    >>> design.choose, design.claim
    (('k_p', 'k_i'), 'first-order/pi/eigenvalues')
    """

    name: str
    choose: tuple
    given: tuple  # ((name, value), ...)
    requirements: tuple
    prompt: str = ""
    example: str = ""

    @property
    def claim(self) -> str:
        """The claim whose loop the question sets: its first requirement's."""
        return self.requirements[0].claim


@dataclass(frozen=True)
class DesignVerdict:
    """``right`` when every requirement is met on both halves; ``wrong`` naming those that fail;
    ``unproved`` when one is decided on neither half, or the two disagree. ``details`` holds, per
    requirement judged, its value at the answer and what each half says; ``point`` is the
    answer's numbers with the given values."""

    grade: str
    reason: str
    failing: tuple
    details: tuple
    point: tuple = ()
    typed: str = ""

    @property
    def right(self) -> bool:
        return self.grade == "right"


def read_choice(design: Design, answer: str) -> dict:
    """The student's numbers, ``{name: Rational}``, from ``"k_p = 3, k_i = 5/2"``.

    Raises
    ------
    InputError
        When the text is not ``name = number`` for each chosen parameter exactly once.
    """
    from ..expressions import parse_expression

    if not isinstance(answer, str) or len(answer) > 500:
        raise InputError("answer: give each chosen parameter a number, as k_p = 3, k_i = 5/2")
    values = {}
    for part in (p for p in re.split(r"[,;\n]", answer) if p.strip()):
        name, eq, text = part.partition("=")
        name = name.strip()
        if not eq or name not in design.choose or name in values:
            raise InputError(f"answer {part.strip()!r}: write each of {', '.join(design.choose)} once, as name = number")
        value = parse_expression(text.strip(), {}, f"answer {name}")
        if not value.is_number or not value.is_real or value.has(sp.oo, -sp.oo, sp.zoo, sp.nan):
            raise InputError(f"answer {name} = {text.strip()}: a finite real number")
        values[name] = sp.nsimplify(value) if value.is_Float else value
    missing = [n for n in design.choose if n not in values]
    if missing:
        raise InputError(f"answer: no number for {', '.join(missing)}")
    return values


def _outside(claim, q, point: dict) -> list:
    """Where ``point`` leaves the hypothesis of ``q``: a parameter against its symbol's
    assumptions (a positive ``k_p`` given -1), or the claim's region and the quantity's own."""
    out = [f"{s.name} = {v}" for s, v in point.items()
           if (s.is_positive and not v > 0) or (s.is_nonnegative and not v >= 0) or (s.is_nonzero and v == 0)]
    condition = sp.And(sp.sympify(claim.region), sp.sympify(q.given)).xreplace(point)
    if condition is sp.false:
        out.append(f"the region {sp.sstr(sp.And(sp.sympify(claim.region), sp.sympify(q.given)))}")
    return out


def _requirement(req: Requirement, point_by_name: dict, seed: int) -> dict:
    from ..claims import check_claim
    from ..registry import get_claim
    from .variants import point_claim

    claim = get_claim(req.claim)
    q = claim.quantity(req.quantity)
    by_name = {p.name: p.symbol for p in claim.parameters}
    symbols = {x.name: x for x in sp.sympify(q.derived).free_symbols}
    unknown = sorted(set(symbols) - set(point_by_name))
    if unknown:
        raise InputError(f"requirement {req.claim} {req.quantity}: the design gives no value for {', '.join(unknown)}")
    point = {by_name.get(n, symbols.get(n)): v for n, v in point_by_name.items() if n in by_name or n in symbols}
    out = {"requirement": req, "claim": req.claim, "quantity": req.quantity, "outside": _outside(claim, q, point)}
    if out["outside"]:  # the derivation says nothing there: the requirement is not shown to be met
        return {**out, "value": None, "symbolic": False, "numeric": None, "simulated": ""}
    value = sp.simplify(sp.sympify(q.derived).xreplace(point))
    relation = RELATIONS[req.relation]
    decided = value if relation is None else relation(value, req.limit)
    symbolic = bool(decided) if decided in (sp.true, sp.false) else None
    numbers = {n: v for n, v in point_by_name.items() if n in by_name}
    try:  # the derived value at the answer, measured by simulation there
        verdict = check_claim(point_claim(claim, q.name, numbers), seed=seed, draws=2)
        numeric, simulated = verdict.passed, verdict.quantities[0].numeric.detail or ""
    except InputError as err:  # a point the simulations cannot follow (on a singular boundary)
        numeric, simulated = None, " ".join(str(err).split())
    return {**out, "value": value, "symbolic": symbolic, "numeric": numeric, "simulated": simulated}


def failure_text(d: dict, fmt: str = "text", values: bool = True) -> str:
    """One failing requirement: ``not met: amplitude ≤ 1/10``, and with ``values`` what it is at
    the answer (``not met at your numbers: amplitude ≤ 1/10 (amplitude = √10/10 ≈ 0.3162)``)."""
    from .. import mathtext

    req = d["requirement"]
    said = req.said(fmt)
    if not values:
        return f"not met: {said}"
    if d["outside"]:
        where = ", ".join(d["outside"])
        return (f"not shown at your numbers: {said} (they lie outside where {_code(req.quantity, fmt)} is derived: "
                f"{html.escape(where) if fmt == 'html' else where})")
    if req.relation == "holds":
        return f"not met at your numbers: {said}"
    shown = (mathtext.html if fmt == "html" else mathtext.text)(d["value"])
    number = f" ≈ {float(d['value']):.4g}" if not d["value"].is_Rational else ""
    return f"not met at your numbers: {said} ({_code(req.quantity, fmt)} = {shown}{number})"


def judge_design(design: Design, answer: str, seed: int = 0) -> DesignVerdict:
    """A student's numbers judged against every requirement of ``design``, symbolically and by
    simulation (see the module's description).

    Raises
    ------
    InputError
        When the answer does not give each chosen parameter a number.

    Examples
    --------
    Gains for a stable PI loop whose steady amplitude under ``d = sin(2 t)`` is at most 1/10:

    >>> import controlproofs as cp
    >>> design = cp.design_from({"name": "3", "choose": ["k_p", "k_i"], "given": {"D": 1, "omega": 2},
    ...     "requirements": [{"claim": "first-order/pi/eigenvalues", "quantity": "hurwitz"},
    ...                      {"claim": "first-order/pi/time-varying", "quantity": "amplitude", "at_most": "1/10"}]})
    >>> cp.judge_design(design, "k_p = 10, k_i = 1").grade
    'right'
    >>> verdict = cp.judge_design(design, "k_p = 3, k_i = 2")
    >>> verdict.grade, verdict.reason
    ('wrong', 'not met at your numbers: amplitude ≤ 1/10 (amplitude = √10/10 ≈ 0.3162)')
    """
    chosen = read_choice(design, answer)
    point = {**dict(design.given), **chosen}
    details, failing, unsure = [], [], []
    for req in design.requirements:
        d = _requirement(req, point, seed)
        details.append(d)
        if d["symbolic"] is False:
            failing.append(failure_text(d))
        elif d["symbolic"] is None or not d["numeric"]:
            unsure.append(req.said())
        if d["symbolic"] is False and req.relation == "holds":
            break  # an unstable loop has no steady amplitude to judge: the rest are not asked
    typed = ", ".join(f"{n} = {v}" for n, v in chosen.items())
    common = dict(details=tuple(details), point=tuple(point.items()), typed=typed)
    if failing:
        return DesignVerdict("wrong", "; ".join(failing), tuple(failing), **common)
    if unsure:
        return DesignVerdict("unproved", "not decided on both halves: " + "; ".join(unsure), (), **common)
    return DesignVerdict("right", "every requirement is met, derived and simulated", (), **common)


def design_feedback(verdict: DesignVerdict, policy=None, fmt: str = "text") -> list:
    """The lines a student reads of a design's verdict, as ``policy`` allows: at ``diagnosis``,
    which requirements fail; at ``counterexample`` (the default) and ``answer``, their values at
    the student's numbers too (a design has no single derived answer to show).

    Examples
    --------
    >>> import controlproofs as cp
    >>> design = cp.design_from({"choose": ["k_p", "k_i"], "given": {"D": 1, "omega": 2}, "requirements": [
    ...     {"claim": "first-order/pi/time-varying", "quantity": "amplitude", "at_most": "1/10"}]})
    >>> verdict = cp.judge_design(design, "k_p = 3, k_i = 2")
    >>> cp.design_feedback(verdict, "diagnosis")
    ['Not met: amplitude ≤ 1/10.']
    >>> cp.design_feedback(verdict)
    ['Not met at your numbers: amplitude ≤ 1/10 (amplitude = √10/10 ≈ 0.3162).']
    """
    from ..policy import Level, _policy

    level = _policy(policy).level
    if verdict.grade == "unproved" and level >= Level.DIAGNOSIS:  # say what could not be decided
        unsure = [d["requirement"].said(fmt) for d in verdict.details if d["symbolic"] is None or not d["numeric"]]
        return [f"Not decided at your numbers (the derivation and the simulation do not both confirm it): "
                f"{'; '.join(unsure)}."]
    if verdict.grade != "wrong" or level < Level.DIAGNOSIS:
        return []
    failed = [d for d in verdict.details if d["symbolic"] is False]
    lines = [failure_text(d, fmt, values=level >= Level.COUNTEREXAMPLE) for d in failed]
    return [line[0].upper() + line[1:] + "." for line in lines]


def design_from(data: dict, where: str = "design") -> Design:
    """A :class:`Design` from plain data, as an assignment's design question is written:
    ``{"name", "choose", "given", "requirements", "prompt", "example"}``, each requirement
    ``{"claim", "quantity"}`` and at most one of ``at_most``, ``at_least``, ``below``, ``above``
    (a limit; none: the quantity is a condition that must hold) and optionally ``text``.

    Raises
    ------
    InputError
        Naming what is wrong: an unknown claim or quantity, a condition given a limit or a value
        given none, a limit or a given value that is not a real number, text that does not parse.

    Examples
    --------
    >>> import controlproofs as cp
    >>> design = cp.design_from({"choose": ["k_p"], "requirements": [
    ...     {"claim": "first-order/p/ultimate-bound", "quantity": "bound", "below": "1/2"}], "given": {"D": 1}})
    >>> design.requirements[0].said()
    'bound < 1/2'
    """
    from ..expressions import parse_expression

    if not isinstance(data, dict) or set(data) - {"name", "choose", "given", "requirements", "prompt", "example"}:
        raise InputError(f"{where}: an object with choose, requirements and optionally name, given, prompt, example")
    choose = data.get("choose")
    if not isinstance(choose, list) or not choose or not all(isinstance(c, str) and c for c in choose):
        raise InputError(f"{where}: choose: the names of the parameters a student chooses")
    given = data.get("given", {})
    if not isinstance(given, dict):
        raise InputError(f"{where}: given: an object of names and values")
    values = tuple((n, parse_expression(str(v), {}, f"{where}: given {n}")) for n, v in sorted(given.items()))
    for n, v in values:
        if not v.is_number or not v.is_real or n in choose:
            raise InputError(f"{where}: given {n} = {v}: a real number, of a parameter no student chooses")
    items = data.get("requirements")
    if not isinstance(items, list) or not items:
        raise InputError(f"{where}: requirements: a list of at least one")
    reqs = []
    for i, r in enumerate(items, 1):
        if not isinstance(r, dict) or not {"claim", "quantity"} <= set(r) or set(r) - {"claim", "quantity", "text", *RELATIONS}:
            raise InputError(f"{where}: requirement {i}: claim, quantity and at most one of "
                             f"{', '.join(k for k in RELATIONS if k != 'holds')}")
        relations = [k for k in RELATIONS if k in r and k != "holds"]
        if len(relations) > 1:
            raise InputError(f"{where}: requirement {i}: one relation, not {', '.join(relations)}")
        relation = relations[0] if relations else "holds"
        limit = parse_expression(str(r[relation]), {}, f"{where}: requirement {i} limit") if relations else None
        text = r.get("text", "")
        if not isinstance(text, str) or len(text) > 200 or "\n" in text:
            raise InputError(f"{where}: requirement {i} text: one line of at most 200 characters")
        _known(r["claim"], r["quantity"], relation, f"{where}: requirement {i}", choose, dict(values))
        if limit is not None and (not limit.is_number or not limit.is_real):
            raise InputError(f"{where}: requirement {i}: the limit {limit} is not a real number")
        reqs.append(Requirement(r["claim"], r["quantity"], relation, limit, text))
    named = set().union(*({p.name for p in _claim(r.claim).parameters} for r in reqs))
    stray = [c for c in choose if c not in named]
    if stray:
        raise InputError(f"{where}: choose: {', '.join(stray)} is not a parameter of the requirements' claims")
    prompt, example = data.get("prompt", ""), data.get("example", "")
    if not isinstance(prompt, str) or len(prompt) > 2000 or not isinstance(example, str) or len(example) > 500:
        raise InputError(f"{where}: prompt (at most 2000 characters) and example (an answer) are text")
    return Design(str(data.get("name", "")), tuple(choose), values, tuple(reqs), prompt, example)


def _claim(cid):
    from ..registry import get_claim

    return get_claim(cid)


def _known(cid, name, relation: str, where: str, choose=(), given=None) -> None:
    """A requirement's claim and quantity exist, a condition is asked to hold and a value to
    keep to a limit, every name the quantity uses is chosen or given, and the given values keep
    to its hypothesis (a positive ``D``)."""
    from ..expressions import is_condition
    from ..registry import claim_ids, get_claim

    if not isinstance(cid, str) or cid not in set(claim_ids()):
        raise InputError(f"{where}: unknown claim id {cid!r}")
    claim = get_claim(cid)
    if not isinstance(name, str) or name not in {q.name for q in claim.quantities}:
        raise InputError(f"{where}: {cid} has no quantity {name!r} (its quantities: "
                         f"{', '.join(q.name for q in claim.quantities)})")
    condition = is_condition(sp.sympify(claim.quantity(name).derived))
    if condition != (relation == "holds"):
        raise InputError(f"{where}: {name} is {'a condition: it holds' if condition else 'a value: give it a limit'}"
                         f"{', not ' + relation if condition else ''}")
    q = claim.quantity(name)
    used = {x.name: x for x in sp.sympify(q.derived).free_symbols}
    missing = sorted(set(used) - set(choose) - set(given or {}))
    if missing:
        raise InputError(f"{where}: {name} uses {', '.join(missing)}, which the design neither chooses nor gives")
    by_name = {p.name: p.symbol for p in claim.parameters}
    point = {by_name.get(n, used.get(n)): v for n, v in (given or {}).items() if n in by_name or n in used}
    outside = _outside(claim, q, point)
    if outside:
        raise InputError(f"{where}: the given {', '.join(outside)} lies outside where {name} is derived")
