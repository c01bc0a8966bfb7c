"""Plain data for reports: claims and verdicts as JSON-ready dicts.

These dicts are the one format every renderer reads (text, JSON, later the notes), and what a
worker process sends back when claims are checked in parallel. Expressions are ``str()`` of
the SymPy object, so ``sympify`` reads them back.
"""

from __future__ import annotations

import math
from typing import Iterator, Mapping, Sequence

import sympy as sp
from sympy.printing.str import StrPrinter

from .analysis.conditions import describe

from .claims import DEFAULT_DRAWS, DEFAULT_SEED, Claim, Verdict, check_claim, validate_answers, validate_run
from .errors import DerivationError, InputError
from .forks import CHECK_IMPORTS
from .limits import LimitError
from .prose import plain as plain_prose
from .registry import claim_ids, get_claim, resolve
from .typeset import latex


class _PlainPrinter(StrPrinter):
    """Expressions as people write them: ``v_dot = d - k_p*v``, ``k_d != -1``, ``[a, b; c, d]``."""

    def _print_Equality(self, e):
        return f"{self._print(e.lhs)} = {self._print(e.rhs)}"

    def _print_Unequality(self, e):
        return f"{self._print(e.lhs)} != {self._print(e.rhs)}"

    def _print_MatrixBase(self, m):
        return "[" + "; ".join(", ".join(self._print(x) for x in m.row(i)) for i in range(m.rows)) + "]"

    _print_MutableDenseMatrix = _print_ImmutableDenseMatrix = _print_MatrixBase

    def _print_Tuple(self, e):
        return ", ".join(self._print(x) for x in e)

    def _print_And(self, e):
        return " and ".join(self._print(a) for a in e.args)


def plain(expr) -> str:
    """``expr`` in the plain notation of the text reports.

    >>> plain(sp.Eq(sp.Symbol("v_dot"), -sp.Symbol("v")))
    'v_dot = -v'
    """
    return _PlainPrinter().doprint(expr)


def _number(x):
    return x if x is None or math.isfinite(x) else None


def derivation_dict(claim: Claim) -> dict:
    """``{"id", "statement", "steps": [{"text", "latex", "expr"}], "quantities", ...}`` for ``derive``."""
    return {
        "id": claim.id,
        "statement": plain_prose(claim.statement),
        "steps": [{"text": plain_prose(s.text), "latex": latex(s.expr) if s.expr is not None else "",
                   "expr": str(s.expr) if s.expr is not None else None,
                   "plain": plain(s.expr) if s.expr is not None else ""} for s in claim.steps],
        "quantities": {q.name: str(q.derived) for q in claim.quantities},
        "claimed": {q.name: str(q.claimed) for q in claim.quantities},
        "region": describe(claim.region),
        "audit": [{"reading": plain_prose(a.reading), "lecture": str(a.lecture), "exact": str(a.exact),
                   "labels": [plain_prose(x) for x in a.labels], "holds": a.holds,
                   "explanation": plain_prose(a.explanation)} for a in claim.audit],
        "notes": [plain_prose(n) for n in claim.notes],
        "references": list(claim.references),
    }


def verdict_dict(verdict: Verdict) -> dict:
    """One entry of ``check --json``; see the README for the schema."""
    n = verdict.numeric
    return {
        "id": verdict.claim.id,
        "statement": plain_prose(verdict.claim.statement),
        "quantities": {q.name: str(q.derived) for q in verdict.quantities},
        "symbolic": verdict.symbolic.value,
        "numeric": {"status": n.status.value, "max_error": _number(n.max_error), "tolerance": n.tolerance,
                    "draws": n.draws, "seed": n.seed, "summary": n.summary},
        "answers": {a.name: answer_dict(a) for a in verdict.answers},
        "passed": verdict.passed,
        "symbolic_only": verdict.symbolic_only,
        "outcome": verdict.outcome,
        "details": [{"name": q.name, "claimed": str(q.claimed), "symbolic": q.symbolic.status.value,
                     "symbolic_reason": q.symbolic.reason, "numeric": q.numeric.status.value,
                     "max_error": _number(q.numeric.max_error), "tolerance": q.numeric.tolerance,
                     "samples": q.numeric.draws, "evidence": q.numeric.detail, "summary": q.numeric.summary,
                     "worst_parameters": dict(q.numeric.worst or {})} for q in verdict.quantities],
        "parameters": dict(verdict.parameters),
    }


def counterexample_dict(c) -> dict:
    """A checked counterexample as JSON: the point (floats), its exact values, the answer's and the
    derived value there, and what found it."""
    if c is None:
        return {}
    return {"parameters": c.floats(), "exact": {k: str(v) for k, v in c.point}, "answer": _shown_value(c.answer),
            "derived": _shown_value(c.derived), "source": c.source, "evidence": c.evidence}


def _shown_value(value):
    if isinstance(value, bool):
        return value
    if isinstance(value, tuple):
        return [_shown_value(v) for v in value]
    return value.real if abs(value.imag) <= 1e-14 * (1 + abs(value)) else str(value)


def answer_dict(a) -> dict:
    """One answer of ``check --json``: what was typed and read, the verdict, the reason, the
    diagnosis, and the counterexample (a point where the answer and the derived value differ,
    ``{}`` when none was found)."""
    c = counterexample_dict(a.counterexample)
    return {"given": a.given, "typed": a.typed, "verdict": a.grade.value, "reason": a.reason,
            "diagnosis": a.diagnosis, "counterexample": c.get("parameters", {}), "counterexample_detail": c,
            "readings": list(a.readings)}


def _reuse_verdicts() -> bool:
    """Whether ``check`` gives the kept verdict of an identical earlier check (see
    :func:`controlproofs.cache.kept_verdict`): unless ``CONTROLPROOFS_REUSE=off`` (the test suite
    sets it, since it patches code that no source digest sees)."""
    import os

    return os.environ.get("CONTROLPROOFS_REUSE", "").lower() not in ("off", "0", "no", "false")


def _job_key(job) -> tuple:
    """What a check's verdict depends on besides the sources: its arguments, as plain text."""
    _, seed, draws, fixed, answers, tolerance = job
    return ("check", seed, draws, repr(sorted(fixed.items())), repr(sorted(answers.items())),
            repr(sorted(tolerance.items())))


def _reusable(entry: dict) -> bool:
    """A verdict that passed, every answer right: the same check gives it again. A failure, a
    wrong answer, or what SymPy or a limit left undecided, is checked anew each time, its evidence
    with it."""
    return (entry.get("passed") is True and not entry.get("error") and
            all(a.get("verdict") == "right" for a in entry.get("answers", {}).values()))


def _check_one(job) -> dict:
    """Check one claim with the fixed parameters and answers that apply to it."""
    import time

    from .registry import keep_verdict, record_duration

    cid, seed, draws, fixed, answers, tolerance = job
    start = time.perf_counter()
    try:
        claim = get_claim(cid)
    except (DerivationError, LimitError) as err:  # a derivation of one's own that raised or ran away
        return failed_derivation(cid, str(err), seed, draws)
    entry = verdict_dict(check_claim(claim, seed, draws, fixed, answers, **tolerance))
    record_duration(cid, (time.perf_counter() - start) / max(draws, 1))
    if _reuse_verdicts() and _reusable(entry):
        keep_verdict(cid, _job_key(job), entry)
    return entry


def failed_derivation(cid: str, message: str, seed: int, draws: int) -> dict:
    """The entry of a claim whose derivation failed: it did not pass, and ``error`` says why."""
    return {"id": cid, "statement": "", "quantities": {}, "symbolic": "unproved",
            "numeric": {"status": "skipped", "max_error": None, "tolerance": None, "draws": draws, "seed": seed},
            "answers": {}, "passed": False, "details": [], "parameters": {}, "error": " ".join(message.split())}


def plan_check(ids: Sequence[str] = (), seed: int = DEFAULT_SEED, draws: int = DEFAULT_DRAWS,
               fixed: Mapping[str, float] | None = None, answers: Mapping[str, str] | None = None,
               exact: bool = False, rtol: float | None = None) -> list:
    """The jobs of a ``check``, validated before any check runs: one ``(id, seed, draws, fixed,
    answers, tolerance)`` per selected claim, with the fixed parameters and answers that apply to
    it (``tolerance``: how decimal answers are judged, ``exact`` and ``rtol``).

    Raises
    ------
    InputError
        On an unknown id, a parameter outside a claim's admissible range, a bad answer, or a
        parameter or answer name that no selected claim has.
    """
    validate_run(seed, draws)
    tolerance = {"exact": exact, "rtol": rtol}
    selected = resolve(ids) if ids else list(claim_ids())
    fixed, answers = dict(fixed or {}), dict(answers or {})
    if not fixed and not answers:
        # nothing to validate: the workers derive the claims, in parallel
        return [(cid, seed, draws, {}, {}, tolerance) for cid in selected]
    used_params, used_answers, jobs = set(), set(), []
    for cid in selected:
        claim = get_claim(cid)
        mine_fixed = {k: v for k, v in fixed.items() if k in {p.name for p in claim.parameters}}
        mine = {k: v for k, v in answers.items() if k in {q.name for q in claim.quantities}}
        used_params |= set(mine_fixed)
        used_answers |= set(mine)
        jobs.append((cid, seed, draws, mine_fixed, mine, tolerance))
    for name in fixed:
        if name not in used_params:
            raise InputError(f"--param {name}: no selected claim has a parameter {name!r}")
    for name in answers:
        if name not in used_answers:
            raise InputError(f"--answer {name}: no selected claim has a quantity {name!r}")
    for cid, seed_, draws_, mine_fixed, mine, _ in jobs:  # every input error before any work
        validate_answers(get_claim(cid), seed_, draws_, mine_fixed, mine)
    return jobs


def run_checks(jobs: list, workers: int = 1, executor: str = "local", scheduler: str | None = None,
               fresh: bool = False) -> Iterator[dict]:
    """The verdict dicts of :func:`plan_check`'s jobs, in order, each as soon as it and those
    before it are done. ``workers > 1`` checks in that many forked processes; ``executor="dask"``
    on the Dask cluster at ``scheduler``. A claim whose identical check passed before, on the
    same sources, gives that verdict again, marked ``"reused": true``, unless ``fresh``."""
    from .executor import parallel_map
    from .registry import duration, kept_verdict, prebuild

    kept = {}
    if _reuse_verdicts() and not fresh:
        for i, job in enumerate(jobs):
            found = kept_verdict(job[0], _job_key(job))
            if found is not None:
                kept[i] = dict(found, reused=True)
    todo = [job for i, job in enumerate(jobs) if i not in kept]
    if executor == "local":  # the lecture's claims the cache lacks, derived a module at a time
        prebuild([job[0] for job in todo], workers)
    checked = parallel_map(_check_one, todo, workers, cost=lambda job: duration(job[0]) * job[2], executor=executor,
                           scheduler=scheduler, imports=CHECK_IMPORTS)
    for i in range(len(jobs)):
        yield kept[i] if i in kept else next(checked)


def summarize(entries: list) -> dict:
    passed = sum(e["passed"] for e in entries)
    apart = sum(bool(e.get("symbolic_only")) for e in entries)
    grades = [a["verdict"] for e in entries for a in e["answers"].values()]
    return {"passed": passed, "symbolic_only": apart, "failed": len(entries) - passed - apart,
            "answers": {g: grades.count(g) for g in ("right", "wrong", "unproved")},
            "reused": sum(bool(e.get("reused")) for e in entries)}


def check_report(ids: Sequence[str] = (), seed: int = DEFAULT_SEED, draws: int = DEFAULT_DRAWS,
                 fixed: Mapping[str, float] | None = None, answers: Mapping[str, str] | None = None,
                 jobs: int = 1) -> dict:
    """Check the selected claims (all when ``ids`` is empty): ``{"claims": [...], "summary": {...}}``.

    ``jobs > 1`` checks claims in that many forked worker processes; results keep lecture
    order. A fixed parameter or an answer applies to the selected claims that have a parameter
    or quantity of that name. Every input is validated before any check runs (see
    :func:`plan_check`).
    """
    entries = list(run_checks(plan_check(ids, seed, draws, fixed, answers), jobs, fresh=True))
    return {"claims": entries, "summary": summarize(entries)}


# --- the notes: a claim with its derivation typeset and its verdict ------------------------------


def math_forms(expr) -> dict:
    """``expr`` in every notation the notes use: ``plain`` text, ``latex`` (inline),
    ``display`` (LaTeX broken to fit a page) and ``mathml`` (a ``<math>`` element's content)."""
    from .displays import tex_display
    from .typeset import mathml_body

    if isinstance(expr, (tuple, list, sp.Tuple)) and len(expr) == 1:
        return math_forms(expr[0])
    if isinstance(expr, (tuple, list, sp.Tuple)):
        # several equations side by side, as a lecture writes them: no brackets, no trailing comma
        rows = [math_forms(e) for e in expr]
        return {"plain": "; ".join(r["plain"] for r in rows), "latex": r",\quad ".join(r["latex"] for r in rows),
                "display": r",\quad ".join(r["display"] for r in rows),
                "mathml": '<mo separator="true">,</mo><mspace width="1em"/>'.join(
                    f"<mrow>{r['mathml']}</mrow>" for r in rows)}
    expr = sp.sympify(expr)
    return {"plain": plain(expr), "latex": latex(expr), "display": tex_display(expr), "mathml": mathml_body(expr)}


def loop_dict(loop) -> dict:
    """The plant, the law, the steps that close the loop and the closed loop, typeset."""
    from .prose import forms

    return {"name": loop.name, "plant_name": forms(loop.plant.name), "law_name": forms(loop.law.name),
            "steps": [_step_forms(s) for s in loop.steps],
            # what a notebook needs to simulate it: the names of its parameters and of its disturbance
            "parameters": [str(p) for p in loop.parameters], "disturbance": str(loop.disturbance),
            "closed": [math_forms(e) for e in loop.equations()],
            "solvable": None if loop.solvable == sp.true else math_forms(loop.solvable)}


def _step_forms(step) -> dict:
    from .prose import forms

    return {"text": forms(step.text), "math": None if step.expr is None else math_forms(step.expr)}


def heading(cid: str) -> str:
    """A claim's heading in words, from the last part of its id: ``first-order/pd/ultimate-bound``
    is "Ultimate bound".

    >>> heading("first-order/pd/ultimate-bound")
    'Ultimate bound'
    """
    words = cid.rsplit("/", 1)[-1].replace("-", " ").replace("_", " ").strip()
    return words[:1].upper() + words[1:]


def claim_notes(claim: Claim, verdict: dict | None = None) -> dict:
    """Everything a page of the notes shows of one claim: its derivation typeset
    (:func:`math_forms`, prose by :func:`controlproofs.prose.forms`) and ``verdict``, a
    :func:`verdict_dict` (left out when None, as in ``derive``). Plain data, so that the pages are
    rendered (and cached) without SymPy."""
    from .prose import forms

    where = f"{claim.id}"
    quantities = []
    for q in claim.quantities:
        derived, claimed = math_forms(q.derived), math_forms(q.claimed)
        quantities.append({"name": q.name, "derived": derived, "claimed": claimed,
                           "same": derived["latex"] == claimed["latex"]})
    out = {
        "id": claim.id,
        "heading": getattr(claim, "title", "") or heading(claim.id),
        "statement": forms(claim.statement, f"{where}: statement"),
        "loop": loop_dict(claim.loop),
        "steps": [_step_forms(s) for s in claim.steps],
        # how many of the steps close the loop (a topic page shows those once, above its claims)
        "loop_steps": len(claim.loop.steps) if claim.steps[:len(claim.loop.steps)] == tuple(claim.loop.steps) else 0,
        "quantities": quantities,
        "region": None if claim.region == sp.true else math_forms(claim.region),
        "parameters": [{"name": p.name, "math": math_forms(p.symbol), "low": p.low, "high": p.high}
                       for p in claim.parameters],
        "audit": [{"reading": forms(a.reading, f"{where}: audit"),
                   "shown": [{"label": forms(label), "math": math_forms(e)}
                             for label, e in zip(a.labels, (a.lecture, a.exact))],
                   "holds": a.holds, "explanation": forms(a.explanation, f"{where}: audit")} for a in claim.audit],
        "notes": [forms(n, f"{where}: note") for n in claim.notes],
        "references": list(claim.references),
    }
    if verdict is not None:
        details = {q["name"]: q for q in verdict["details"]}
        for q in out["quantities"]:
            q.update({k: details[q["name"]].get(k, "") for k in ("symbolic", "numeric", "tolerance", "samples", "summary")})
        out.update(symbolic=verdict["symbolic"], numeric={k: verdict["numeric"][k] for k in
                                                          ("status", "tolerance", "draws", "seed")},
                   passed=verdict["passed"])
    return out
