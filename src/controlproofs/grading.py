"""Grading a class: many students' answers, one verdict row each.

:func:`read_answers` reads CSV or JSON Lines rows of ``student, claim, quantity, answer``;
:func:`grade` judges them as ``check --answer`` does, with each claim derived once and each
distinct answer (after parsing: ``D/k_p`` and ``D*k_p**-1`` are one) judged once, in parallel;
:func:`write_results` writes one row per input row, in input order. A row that cannot be judged
(an unknown claim or quantity, an answer that does not parse) is ``invalid`` with its message and
never stops the run.
"""

from __future__ import annotations

import csv
import html
import io
import json
from pathlib import Path
from typing import Iterable

from .classfile import (COLUMNS, DESIGN, MAX_BYTES, MAX_FIELD, MAX_LINE, MAX_ROWS, _read_capped, format_of,  # noqa: F401
                        read_answers)
from .errors import InputError
from .gradescope import STUDENTS_MAP, gradescope, plan_gradescope, student_file, write_gradescope  # noqa: F401
from .rubric import MAX_WEIGHT, RUBRIC_COLUMNS, Rubric, read_rubric  # noqa: F401

RESULT_COLUMNS = COLUMNS + ("verdict", "reason", "counterexample", "diagnosis", "score", "feedback")
VERDICTS = ("right", "wrong", "unproved", "invalid")

# --- judging ---------------------------------------------------------------------------------------


def _judge(job) -> dict:
    """One distinct answer, judged in a worker: ``{"verdict", "reason", "counterexample",
    "diagnosis"}`` (and the counterexample's SVG, ``"figure"``, when asked for)."""
    from .answers import check_answer
    from .registry import get_claim

    from .policy import answer_text, feedback_text
    from .report import counterexample_dict

    if job[0] == DESIGN:
        return _judge_design(job)
    cid, quantity, text, seed, draws, exact, rtol, figure, policy, variant, others = job
    claim = get_claim(cid)
    try:
        if variant is None:
            answer = check_answer(claim, quantity, text, seed, draws, exact=exact, rtol=rtol)
        else:  # the student's own numbers: judged against their variant, and told whose numbers it fits
            from .exercises import judge_variant, variant_claim

            answer = judge_variant(variant, text, others, claim, seed, draws, exact, rtol)
            claim = variant_claim(variant, claim)
    except InputError as err:  # too costly to decide, complex where real: the row is invalid
        return _invalid_result(" ".join(str(err).split()))
    c = counterexample_dict(answer.counterexample)
    out = {"verdict": answer.grade.value, "reason": answer.reason,
           "counterexample": json.dumps(c, ensure_ascii=False) if c else "", "diagnosis": answer.diagnosis,
           "feedback": feedback_text(answer, policy, echo=False),
           "feedback_html": feedback_text(answer, policy, "html", echo=False),
           "expected": answer_text(quantity, answer.derived), "expected_html": answer_text(quantity, answer.derived,
                                                                                           "html")}
    if figure and answer.counterexample is not None:
        from .counterexamples import counterexample_svg

        try:
            out["figure"] = counterexample_svg(claim, quantity, text, answer.counterexample)
        except Exception as err:  # noqa: BLE001 - a counterexample that cannot be drawn is said so
            out["figure_error"] = f"{type(err).__name__}: {' '.join(str(err).split())}"[:200]
    return out


def _judge_design(job) -> dict:
    """A design question's answer, judged in a worker (see :mod:`controlproofs.exercises.design`):
    its verdict, the requirements that fail (``diagnosis``), the feedback the policy allows, and
    for an answer that is not right the loop simulated at it (``"figure"``, when asked for)."""
    from .exercises.design import design_feedback, failure_text, judge_design
    from .policy import joined

    _, design, text, seed, figure, policy = job
    try:
        verdict = judge_design(design, text, seed)
    except InputError as err:  # a requirement that cannot be decided at these numbers
        return _invalid_result(" ".join(str(err).split()))
    failed = [d for d in verdict.details if d["symbolic"] is False]
    out = {"verdict": verdict.grade, "reason": verdict.reason, "counterexample": "",
           "diagnosis": "; ".join(failure_text(d, values=False) for d in failed),
           "feedback": joined(design_feedback(verdict, policy)), "feedback_html": joined(design_feedback(
               verdict, policy, "html"), "html"), "expected": "", "expected_html": "", "typed": verdict.typed}
    if figure and verdict.grade != "right":  # the evidence of what is not met, as a counterexample is
        from .exercises.evidence import design_svg

        try:
            out["figure"] = design_svg(design, verdict)
        except Exception as err:  # noqa: BLE001 - a response that cannot be drawn is said so
            out["figure_error"] = f"{type(err).__name__}: {' '.join(str(err).split())}"[:200]
    return out


def _design_job(row: dict, assignment, seed: int, figures: bool, rubric, index: dict, jobs: list):
    """A design row's job index (a new job for a new answer), or its ``invalid`` result."""
    from .exercises.design import read_choice

    design = assignment.design_named(row["quantity"])
    if design is None:
        return _invalid_result(f"{where(row)}: the assignment has no design question {row['quantity']!r}")
    if row.get("student", "") not in assignment.students:
        return _invalid_result(f"{where(row)}: student {row.get('student', '')!r} is not on the assignment's "
                               "class list")
    try:
        chosen = read_choice(design, row["answer"])
    except InputError as err:
        return _invalid_result(f"{where(row)}: {' '.join(str(err).split())}")
    policy = rubric.policy(DESIGN, design.name)
    key = (DESIGN, design.name, tuple(sorted(chosen.items())), policy)
    if key not in index:
        index[key] = len(jobs)
        jobs.append((DESIGN, design, row["answer"], seed, figures, policy))
    return index[key]


def where(row: dict) -> str:
    """Where a row is, for a message: ``row 3``, or ``ada.csv row 3`` when answers came from
    several files."""
    return f"{row['file']} row {row['row']}" if row.get("file") else f"row {row['row']}"


def _invalid_result(reason: str) -> dict:
    return {"verdict": "invalid", "reason": reason, "counterexample": "", "diagnosis": "",
            "feedback": f"This answer could not be read: {reason}", "feedback_html": "This answer could not be read: "
            + html.escape(reason), "expected": "", "expected_html": ""}


def plan(rows: list, seed: int, draws: int, rubric: "Rubric | None" = None, figures: bool = False,
         assignment=None) -> tuple:
    """``(jobs, keys)``: the distinct answers to judge (as written: ``1.5708`` and ``3927/2500``
    are judged apart), and for each row its job's index or an ``invalid`` result. Claims are
    derived here, once each. With an ``assignment``, a row on one of its exercises is judged
    against the student's own variant (the same text for two students is two answers)."""
    from .answers.judge import _as_written, parse_answer, prepare
    from .draws import validate_run
    from .registry import claim_ids, get_claim

    validate_run(seed, draws)
    rubric = rubric or Rubric()
    known = set(claim_ids())
    jobs, index, keys, setups = [], {}, [], {}
    for row in rows:
        if "error" in row:
            keys.append(_invalid_result(row["error"]))
            continue
        cid, name = row["claim"], row["quantity"]
        if assignment is not None and cid == DESIGN:
            keys.append(_design_job(row, assignment, seed, figures, rubric, index, jobs))
            continue
        if cid not in known:
            keys.append(_invalid_result(f"{where(row)}: unknown claim id {cid!r}"))
            continue
        try:
            if cid not in setups:
                setups[cid] = prepare(get_claim(cid), seed, draws, {})
            _, parsed, decimals = parse_answer(setups[cid], name, row["answer"])
        except InputError as err:
            message = " ".join(str(err).split()).replace("answer ", f"{where(row)}: answer ", 1)
            prefix = f"{where(row)}: "
            keys.append(_invalid_result(message if message.startswith(prefix) else prefix + message))
            continue
        exact, rtol = rubric.tolerance(cid, name)
        policy = rubric.policy(cid, name)
        exercise = assignment.exercise_for(cid, name) if assignment is not None else None
        variant = others = None
        if exercise is not None:
            try:
                variant = assignment.variant(exercise, row.get("student", ""))
            except InputError as err:
                keys.append(_invalid_result(f"{where(row)}: {' '.join(str(err).split())}"))
                continue
            others = tuple(assignment.variants(exercise).values())
        key = (cid, name, _as_written(parsed, decimals), exact, rtol, policy, variant and variant.values)
        if key not in index:
            index[key] = len(jobs)
            jobs.append((cid, name, row["answer"], seed, draws, exact, rtol, figures, policy, variant, others))
        keys.append(index[key])
    return jobs, keys


def grade(rows: list, seed: int = 0, draws: int = 5, workers: int = 1, executor: str = "local",
          scheduler: str | None = None, progress=None, rubric: "Rubric | None" = None, figures: bool = False,
          assignment=None) -> list:
    """One result per row, in order: the row with ``verdict``, ``reason``, ``counterexample``,
    ``diagnosis`` and ``score`` (the quantity's weight when right, else 0); with ``figures``, a
    wrong row's counterexample drawn (``"figure"``: SVG bytes); with an ``assignment``
    (:mod:`controlproofs.exercises`), each answer to one of its exercises judged against the
    student's own numbers."""
    from .executor import parallel_map
    from .forks import CHECK_IMPORTS

    rubric = rubric or Rubric()
    jobs, keys = plan(rows, seed, draws, rubric, figures, assignment)
    judged = []
    for result in parallel_map(_judge, jobs, workers, executor=executor, scheduler=scheduler,
                               imports=CHECK_IMPORTS):
        judged.append(result)
        if progress:
            progress(f"{len(judged)} distinct answers judged", len(jobs))
    out = []
    asked = {(claim, quantity): name for name, claim, quantity in assignment.asked()} if assignment else {}
    for row, key in zip(rows, keys):
        result = {**{c: row.get(c, "") for c in COLUMNS}, **(judged[key] if isinstance(key, int) else key),
                  "row": row.get("row"), **({"file": row["file"]} if row.get("file") else {})}
        weight = rubric.weight(result["claim"], result["quantity"])
        result["policy"] = rubric.policy(result["claim"], result["quantity"])
        _echo(result)
        result["max_score"] = weight
        if (result["claim"], result["quantity"]) in asked:  # the assignment's name of the question
            result["question"] = asked[(result["claim"], result["quantity"])]
        result["score"] = weight if result["verdict"] == "right" else 0
        out.append(result)
    return out


def _echo(result: dict) -> None:
    """A row's feedback opens with its own answer as typed (identical answers are judged once)."""
    from .answers.judge import typed_text
    from .policy import echo_line, joined

    name = result.get("quantity") or "answer"
    if result.get("claim") == DESIGN:  # a design's answer is its numbers, echoed without a name
        name, typed = "", result.pop("typed", None) or typed_text("", result.get("answer") or "")
    else:
        typed = typed_text(name, result.get("answer") or "")
    for key, fmt in (("feedback", "text"), ("feedback_html", "html")):
        body = [line for line in (result.get(key) or "").split("<br>\n" if fmt == "html" else "\n") if line]
        result[key] = joined([echo_line(name, typed, result["verdict"], fmt)] + body, fmt)


# --- a rubric: weights and how decimals are judged, per quantity ------------------------------------


# --- results ---------------------------------------------------------------------------------------


#: What a spreadsheet reads as the start of a formula (or a command), in the first character of a cell.
FORMULA_STARTS = ("=", "+", "-", "@", "\t", "\r")


def spreadsheet_safe(cell: str) -> str:
    """A CSV cell that a spreadsheet shows as text: one that begins as a formula would gets a
    leading ``'`` (the convention spreadsheets' users know; ``-k_p`` reads ``'-k_p``).

    >>> spreadsheet_safe("=HYPERLINK(1)"), spreadsheet_safe("D/k_p")
    ("'=HYPERLINK(1)", 'D/k_p')
    """
    return "'" + cell if cell.startswith(FORMULA_STARTS) else cell


def results_text(results: list, fmt: str) -> str:
    """The results as JSON Lines (each value as it is) or CSV (each cell spreadsheet-safe)."""
    if fmt == "jsonl":
        return "".join(json.dumps({c: r.get(c, "") for c in RESULT_COLUMNS}, ensure_ascii=False) + "\n"
                       for r in results)
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(RESULT_COLUMNS)
    writer.writerows([spreadsheet_safe(str(r.get(c, ""))) for c in RESULT_COLUMNS] for r in results)
    return out.getvalue()


def shown_name(name: str) -> str:
    r"""A student's name as a terminal shows it: control, format (bidirectional, zero-width) and
    other invisible characters written as visible escapes, so that two ids that differ only by
    them are shown apart.

    >>> shown_name("ann\u202e\u200bx\x1b[31m")
    'ann\\u202e\\u200bx\\x1b[31m'
    """
    import unicodedata

    def visible(ch: str) -> str:
        if unicodedata.category(ch) not in ("Cc", "Cf", "Co", "Cn", "Zl", "Zp"):
            return ch
        return f"\\x{ord(ch):02x}" if ord(ch) < 0x100 else f"\\u{ord(ch):04x}" if ord(ch) < 0x10000 else \
            f"\\U{ord(ch):08x}"

    return "".join(visible(ch) for ch in name)


def write_results(results: list, path) -> None:
    """Write the results as CSV or JSON Lines (by the extension), atomically."""
    from .files import write_atomic

    path = Path(path)
    write_atomic(path, results_text(results, format_of(path, "--out")))


def summary(results: Iterable[dict]) -> dict:
    """Counts of each verdict per student and per ``claim quantity``, and the points scored of
    the points possible (the rubric's weights; one a quantity by default)."""
    students, quantities = {}, {}
    for r in results:  # keyed by the exact id; shown with its invisible characters made visible
        for table, key in ((students, r["student"] or "(no student)"), (quantities, f"{r['claim']} {r['quantity']}")):
            counts = table.setdefault(key, {**dict.fromkeys(VERDICTS, 0), "points": 0.0, "of": 0.0})
            counts[r["verdict"]] += 1
            counts["points"] += float(r.get("score", r["verdict"] == "right"))
            counts["of"] += float(r.get("max_score", 1))
    return {"students": students, "quantities": quantities}


def render_summary(s: dict) -> str:
    lines = []
    for title, table in (("student", s["students"]), ("claim quantity", s["quantities"])):
        shown = {key: shown_name(key) for key in table}
        width = max([len(title)] + [len(k) for k in shown.values()])
        lines.append(f"{title:<{width}}  " + "  ".join(f"{v:>8}" for v in VERDICTS) + "     score")
        for key, counts in table.items():
            lines.append(f"{shown[key]:<{width}}  " + "  ".join(f"{counts[v]:>8}" for v in VERDICTS)
                         + f"  {counts['points']:>4g}/{counts['of']:g}")
        lines.append("")
    return "\n".join(lines)
