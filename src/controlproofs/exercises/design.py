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

import re
from dataclasses import dataclass

import sympy as sp

from ..errors import InputError

#: How a requirement relates a quantity's value to its limit.
RELATIONS = {"holds": None, "at_most": sp.Le, "at_least": sp.Ge, "below": sp.Lt, "above": sp.Gt}
_SAID = {"at_most": "at most", "at_least": "at least", "below": "below", "above": "above"}


@dataclass(frozen=True)
class Requirement:
    """A claim's quantity and what it must be: ``holds`` (a condition) or a relation to ``limit``."""

    claim: str
    quantity: str
    relation: str = "holds"
    limit: sp.Basic | None = None

    def __post_init__(self):
        if self.relation not in RELATIONS:
            raise InputError(f"requirement {self.claim} {self.quantity}: relation {self.relation!r}: one of "
                             f"{', '.join(RELATIONS)}")
        if (self.relation == "holds") != (self.limit is None):
            raise InputError(f"requirement {self.claim} {self.quantity}: a limit goes with at_most, at_least, below "
                             "or above, and only with them")

    def said(self) -> str:
        return (f"{self.quantity} holds" if self.relation == "holds" else
                f"{self.quantity} {_SAID[self.relation]} {self.limit}")


@dataclass(frozen=True)
class Design:
    """A design question: the parameters chosen, the values given, the requirements."""

    name: str
    choose: tuple
    given: tuple  # ((name, value), ...)
    requirements: tuple
    prompt: str = ""


@dataclass(frozen=True)
class DesignVerdict:
    """``right`` when every requirement is met on both halves; ``wrong`` naming those that fail;
    ``unproved`` when the derivation and the simulation disagree on one. ``details`` holds, per
    requirement, its value at the answer and what each half says."""

    grade: str
    reason: str
    failing: tuple
    details: tuple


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
        if not value.is_number or not value.is_real:
            raise InputError(f"answer {name} = {text.strip()}: a real number")
        values[name] = sp.nsimplify(value) if value.is_Float else value
    missing = [n for n in design.choose if n not in values]
    if missing:
        raise InputError(f"answer: no number for {', '.join(missing)}")
    return values


def _requirement(req: Requirement, point_by_name: dict, seed: int) -> dict:
    from ..claims import check_claim
    from ..registry import get_claim

    claim = get_claim(req.claim)
    q = claim.quantity(req.quantity)
    by_name = {p.name: p.symbol for p in claim.parameters}
    symbols = {x.name: x for x in sp.sympify(q.derived).free_symbols}
    unknown = sorted(set(symbols) - set(point_by_name))
    if unknown:
        raise InputError(f"requirement {req.claim} {req.quantity}: the design gives no value for {', '.join(unknown)}")
    point = {symbols[n]: point_by_name[n] for n in symbols}
    value = sp.simplify(sp.sympify(q.derived).xreplace(point))
    relation = RELATIONS[req.relation]
    decided = value if relation is None else relation(value, req.limit)
    symbolic = bool(decided) if decided in (sp.true, sp.false) else None
    fixed = {n: float(v) for n, v in point_by_name.items() if n in by_name}
    try:
        numeric = check_claim(claim, seed=seed, draws=1, fixed=fixed).passed
    except InputError:  # a point the simulations cannot follow (on a singular boundary)
        numeric = None
    return {"requirement": req.said(), "claim": req.claim, "value": value, "symbolic": symbolic, "numeric": numeric}


def judge_design(design: Design, answer: str, seed: int = 0) -> DesignVerdict:
    """A student's numbers judged against every requirement of ``design``, symbolically and by
    simulation (see the module's description).

    Raises
    ------
    InputError
        When the answer does not give each chosen parameter a number.
    """
    chosen = read_choice(design, answer)
    point = {**dict(design.given), **chosen}
    details, failing, unsure = [], [], []
    for req in design.requirements:
        d = _requirement(req, point, seed)
        details.append(d)
        if d["symbolic"] is False:
            failing.append(f"{d['requirement']} fails: {req.quantity} = {d['value']}")
        elif d["symbolic"] is None or not d["numeric"]:
            unsure.append(d["requirement"])
        if d["symbolic"] is False and req.relation == "holds":
            break  # an unstable loop has no steady amplitude to judge: the rest are not asked
    if failing:
        return DesignVerdict("wrong", "; ".join(failing), tuple(failing), tuple(details))
    if unsure:
        return DesignVerdict("unproved", "not decided on both halves: " + "; ".join(unsure), (), tuple(details))
    return DesignVerdict("right", "every requirement is met, derived and simulated", (), tuple(details))


def design_from(data: dict, where: str = "design") -> Design:
    """A :class:`Design` from plain data: ``{"name", "choose", "given", "requirements", "prompt"}``."""
    from ..expressions import parse_expression

    if not isinstance(data, dict) or set(data) - {"name", "choose", "given", "requirements", "prompt", "design"}:
        raise InputError(f"{where}: an object with name, choose, given, requirements and optionally prompt")
    choose = data.get("choose")
    if not isinstance(choose, list) or not choose or not all(isinstance(c, str) and c for c in choose):
        raise InputError(f"{where}: choose: the names of the parameters a student chooses")
    given = data.get("given", {})
    if not isinstance(given, dict):
        raise InputError(f"{where}: given: an object of names and values")
    values = tuple((n, parse_expression(str(v), {}, f"{where}: given {n}")) for n, v in sorted(given.items()))
    items = data.get("requirements")
    if not isinstance(items, list) or not items:
        raise InputError(f"{where}: requirements: a list of at least one")
    reqs = []
    for i, r in enumerate(items, 1):
        if not isinstance(r, dict) or not {"claim", "quantity"} <= set(r) or set(r) - {"claim", "quantity", *RELATIONS}:
            raise InputError(f"{where}: requirement {i}: claim, quantity and at most one of "
                             f"{', '.join(k for k in RELATIONS if k != 'holds')}")
        relations = [k for k in RELATIONS if k in r and k != "holds"]
        if len(relations) > 1:
            raise InputError(f"{where}: requirement {i}: one relation, not {', '.join(relations)}")
        relation = relations[0] if relations else "holds"
        limit = parse_expression(str(r[relation]), {}, f"{where}: requirement {i} limit") if relations else None
        reqs.append(Requirement(r["claim"], r["quantity"], relation, limit))
    return Design(str(data.get("name", "")), tuple(choose), values, tuple(reqs), str(data.get("prompt", "")))
