"""Each student's sheet, the instructor's key and the answers template, from an assignment.

A sheet states each question's setting at the student's own numbers (the plant and the law, as the
notes' loop section opens, never the closed loop or anything derived from it) and the instructor's
prompt; it shows no key. The key lists, for every student and question, the numbers and the
derived answer at them, each checked by :func:`~controlproofs.exercises.check_key` first. The
template is the answers file ``controlproofs grade --assignment`` reads, one empty row per student
and question. Sheets are data first (:func:`sheet_data`), then Markdown and HTML (MathML, the
notes' stylesheet), so a sheet reads as the notes do.
"""

from __future__ import annotations

import csv
import html
import io

import sympy as sp

from .assignment import DESIGN, Assignment
from .design import Design
from .variants import Variant

#: The prompt of a question whose exercise gives none.
DEFAULT_PROMPT = "Find {quantity} for this loop, at your numbers."


#: The prompt of a question whose numbers are the same for everyone (its parameters symbols).
SYMBOLIC_PROMPT = "Find {quantity} for this loop."
#: The prompt of a design question that gives none.
DESIGN_PROMPT = "Choose {choose} so that every requirement below is met."


def _setting(values: dict, claim) -> list:
    """The plant's equations and the law at the student's numbers: ``[math_forms, ...]``."""
    from ..report import math_forms

    by_name = {p.name: p.symbol for p in claim.parameters}
    point = {by_name[n]: v for n, v in values.items() if n in by_name}
    loop = claim.loop
    shown = [sp.Eq(e.lhs, sp.sympify(e.rhs).xreplace(point), evaluate=False) for e in loop.plant.equations()]
    shown.append(sp.Eq(loop.plant.input, sp.sympify(loop.law.control).xreplace(point), evaluate=False))
    from ..model import rate

    # the law's own states: each integral z' = e
    shown += [sp.Eq(rate(z), sp.sympify(e).xreplace(point), evaluate=False) for z, e in loop.law.integrals]
    return [math_forms(e) for e in shown]


def sheet_data(assignment: Assignment, student: str) -> dict:
    """A student's sheet as plain data: ``{"student", "questions": [...]}``, each question with
    its name, prompt (prose parts), the student's numbers, the setting, what is asked (the
    quantity, or a design's requirements) and the form of the answer."""
    questions = []
    for question in assignment.questions():
        if isinstance(question, Design):
            questions.append(_design_question(question))
        else:
            questions.append(_exercise_question(assignment, question, student))
    return {"student": student, "seed": assignment.seed, "questions": questions}


def _exercise_question(assignment: Assignment, exercise, student: str) -> dict:
    from ..prose import forms
    from ..registry import get_claim
    from ..report import math_forms

    claim = get_claim(exercise.claim)
    variant = assignment.variant(exercise, student)
    by_name = {p.name: p.symbol for p in claim.parameters}
    prompt = exercise.prompt or (DEFAULT_PROMPT if exercise.numbers else SYMBOLIC_PROMPT).format(
        quantity=f"`{exercise.quantity}`")
    return {"name": exercise.name, "prompt": forms(prompt.replace("`", ""), f"exercise {exercise.name}: prompt"),
            "quantity": exercise.quantity, "loop": claim.loop.name, "requirements": [],
            "numbers": [math_forms(sp.Eq(by_name[n], v, evaluate=False)) for n, v in variant.values],
            "setting": _setting(variant.numbers, claim), "answer": f"{exercise.quantity} = ..."}


_WORDS = {"at_most": "at most", "at_least": "at least", "below": "below", "above": "above"}


def _said(requirement, given: dict) -> str:
    """A requirement as the sheet's prose: the instructor's words, or its relation as maths, and
    the disturbance it is judged under (``under d = D sin(omega t)``)."""
    from ..registry import get_claim
    from .evidence import _disturbance

    claim = get_claim(requirement.claim)
    q = claim.quantity(requirement.quantity)
    d = _disturbance(q.check, given) if requirement.relation != "holds" else sp.Integer(0)
    under = f", under ${claim.loop.disturbance} = {sp.sstr(d)}$" if d != 0 else ""
    if requirement.text:
        return requirement.text + under
    if requirement.relation == "holds":
        return f"the condition {requirement.quantity} holds"
    return f"{requirement.quantity} {_WORDS[requirement.relation]} ${sp.sstr(requirement.limit)}${under}"


def _design_question(design) -> dict:
    from ..prose import forms
    from ..registry import get_claim
    from ..report import math_forms

    claim = get_claim(design.claim)
    symbols = {p.name: p.symbol for p in claim.parameters}
    prompt = design.prompt or DESIGN_PROMPT.format(choose=" and ".join(f"${n}$" for n in design.choose))
    return {"name": design.name, "prompt": forms(prompt.replace("`", ""), f"exercise {design.name}: prompt"),
            "quantity": "", "loop": claim.loop.name,
            "requirements": [forms(_said(r, dict(design.given)), f"exercise {design.name}: requirement") for r in design.requirements],
            "numbers": [math_forms(sp.Eq(symbols.get(n, sp.Symbol(n)), v, evaluate=False)) for n, v in design.given],
            "setting": _setting(dict(design.given), claim),
            "answer": ", ".join(f"{n} = ..." for n in design.choose)}


def render_sheet_md(sheet: dict) -> str:
    from ..writers.markdown import md_prose, md_text

    out = [f"# Homework: {md_prose(sheet['student'])}", ""]
    for q in sheet["questions"]:
        out += [f"## Question {md_prose(q['name'])}", "", md_text(q["prompt"]), "",
                f"The loop: {md_prose(q['loop'])}.", ""]
        out += [f"$$\n{s['display']}\n$$" for s in q["setting"]] + [""]
        if q["numbers"]:
            out += [("Your numbers: " if q["quantity"] else "Given: ")
                    + ", ".join(f"${n['latex']}$" for n in q["numbers"]) + ".", ""]
        if q["requirements"]:
            out += ["Requirements:", ""] + [f"- {md_text(r)}" for r in q["requirements"]] + [""]
        out += [f"Answer: `{q['answer']}`", ""]
    return "\n".join(out).rstrip() + "\n"


def render_sheet_html(sheet: dict) -> str:
    from ..writers.html import _html_document, html_text

    body = [f"<h1>Homework: {html.escape(sheet['student'])}</h1>"]
    for q in sheet["questions"]:
        body += [f"<h2>Question {html.escape(q['name'])}</h2>", f"<p>{html_text(q['prompt'])}</p>",
                 f"<p>The loop: {html.escape(q['loop'])}.</p>"]
        body += [f'<math display="block">{s["mathml"]}</math>' for s in q["setting"]]
        if q["numbers"]:
            body.append(f"<p>{'Your numbers' if q['quantity'] else 'Given'}: "
                        + ", ".join(f"<math>{n['mathml']}</math>" for n in q["numbers"]) + ".</p>")
        if q["requirements"]:
            body.append("<p>Requirements:</p><ul>" + "".join(f"<li>{html_text(r)}</li>" for r in q["requirements"])
                        + "</ul>")
        body.append(f"<p>Answer: <code>{html.escape(q['answer'])}</code></p>")
    return _html_document(f"Homework: {sheet['student']}", "", body)


def _checked(variant: Variant) -> tuple:
    """``(passed, verdict text)`` of a key's check (in a worker)."""
    from .variants import check_key

    verdict = check_key(variant)
    return verdict.passed, str(verdict)


def key_rows(assignment: Assignment, check: bool = True, workers: int = 1) -> list:
    """``[{"student", "question", "claim", "quantity", "numbers", "key"}]``, each key checked
    (symbolically and by simulation, at the student's numbers, in ``workers`` processes) when
    ``check``.

    Raises
    ------
    DerivationError
        When a key fails its claim's check: it never goes on a sheet.
    """
    from ..errors import DerivationError
    from ..executor import parallel_map
    from ..forks import CHECK_IMPORTS

    pairs = [(exercise, student, variant) for exercise in assignment.exercises
             for student, variant in assignment.variants(exercise).items()]
    if check:  # each distinct variant once (a symbolic question is one for the whole class)
        distinct = {}
        for exercise, student, variant in pairs:
            distinct.setdefault((exercise, variant.values), (exercise, student, variant))
        for (exercise, student, variant), (passed, text) in zip(
                distinct.values(), parallel_map(_checked, [v for _, _, v in distinct.values()], workers,
                                                           imports=CHECK_IMPORTS)):
            if not passed:
                raise DerivationError(f"the key of question {exercise.name} for {student} ({variant.shown()}) fails "
                                      f"its claim's check, so no sheet is written: {' '.join(text.split())[:300]}")
    rows = [{"student": student, "question": exercise.name, "claim": exercise.claim, "quantity": exercise.quantity,
             "numbers": variant.shown(), "key": sp.sstr(variant.key)} for exercise, student, variant in pairs]
    for design in assignment.designs:
        key = _design_key(design, check)
        given = ", ".join(f"{n} = {v}" for n, v in design.given)
        rows += [{"student": student, "question": design.name, "claim": DESIGN, "quantity": design.name,
                  "numbers": given, "key": key} for student in assignment.students]
    order = {name: i for i, name in enumerate(assignment.order)}
    return sorted(rows, key=lambda r: order.get(r["question"], 0))  # stable: students keep their order


def _design_key(design, check: bool) -> str:
    """A design's key: its requirements, and the instructor's example answer, judged right first.

    Raises
    ------
    DerivationError
        When the example does not meet every requirement: no sheet sets a question it would mark wrong.
    """
    from ..errors import DerivationError
    from .design import judge_design

    said = "; ".join(r.said() for r in design.requirements)
    if not design.example:
        return f"any numbers that meet: {said}"
    if check:
        verdict = judge_design(design, design.example)
        if verdict.grade != "right":
            raise DerivationError(f"the example answer of question {design.name} ({design.example}) is "
                                  f"{verdict.grade}, so no sheet is written: {verdict.reason}")
    return f"{design.example} (meets: {said})"


def key_csv(rows: list) -> str:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=["student", "question", "claim", "quantity", "numbers", "key"],
                            lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return buffer.getvalue()


def answers_template(assignment: Assignment) -> str:
    """The answers file grade reads: ``student, claim, quantity, answer``, the answers empty."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["student", "claim", "quantity", "answer"])
    for student in assignment.students:
        for _, claim, quantity in assignment.asked():
            writer.writerow([student, claim, quantity, ""])
    return buffer.getvalue()


# --- the folder of sheets ---------------------------------------------------------------------------

#: What marks a folder of sheets as written by this program (and lists what it wrote).
GENERATOR = "controlproofs exercises"
MANIFEST = "manifest.json"


def file_names(students) -> dict:
    """``{student: file stem}``, as Gradescope's results are named (:func:`~controlproofs.gradescope.student_file`):
    the id's letters and a digest of the exact id, so no two students share a sheet.

    >>> names = file_names(["a b", "a_b"])
    >>> names["a b"] != names["a_b"], names["a b"].startswith("a_b-")
    (True, True)
    """
    from ..gradescope import student_file

    return {s: student_file(s)[:-len(".json")] for s in students}


def build(assignment: Assignment, formats=("md", "html"), workers: int = 1) -> dict:
    """Every file of the sheets folder, ``{relative path: bytes}``: a sheet per student in each
    format (``md``, ``html``, ``pdf``: compiled by the notes' TeX engine), ``key.csv`` (checked),
    ``answers.csv`` (the template) and the manifest."""
    import hashlib
    import json

    from ..writers.html import CSS, STYLESHEET

    from ..executor import parallel_map
    from .pdf import compile_sheet, render_sheet_tex

    files, texs = {}, {}
    names = file_names(assignment.students)
    for student in assignment.students:
        sheet = sheet_data(assignment, student)
        if "md" in formats:
            files[f"sheets/{names[student]}.md"] = render_sheet_md(sheet).encode()
        if "html" in formats:
            files[f"sheets/{names[student]}.html"] = render_sheet_html(sheet).encode()
        if "pdf" in formats:
            texs[f"sheets/{names[student]}.pdf"] = render_sheet_tex(sheet)
    files.update(zip(texs, parallel_map(compile_sheet, list(texs.values()), workers)))
    if "html" in formats:
        files[f"sheets/{STYLESHEET}"] = CSS.lstrip().encode()
    files["key.csv"] = key_csv(key_rows(assignment, workers=workers)).encode()
    files["answers.csv"] = answers_template(assignment).encode()
    manifest = {"generator": GENERATOR, "seed": assignment.seed,
                "files": {p: hashlib.sha256(b).hexdigest() for p, b in sorted(files.items())}}
    files[MANIFEST] = (json.dumps(manifest, indent=1, sort_keys=True) + "\n").encode()
    return files


def _ours(out) -> set | None:
    """The files a previous build listed in ``out``'s manifest, or None when it is not ours."""
    import json

    try:
        data = json.loads((out / MANIFEST).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict) or data.get("generator") != GENERATOR or not isinstance(data.get("files"), dict):
        return None
    return set(data["files"]) | {MANIFEST}


def validate_out(out):
    """The sheets folder, checked before any work: new, empty, or sheets written before (whose
    files a build replaces, keeping every other file).

    Raises
    ------
    InputError
    """
    from pathlib import Path

    from ..errors import InputError
    from ..files import output_folder

    path = Path(output_folder(out, "--out"))
    if path.is_dir() and any(path.iterdir()) and _ours(path) is None:
        raise InputError(f"--out {str(out)!r}: holds files but no manifest.json written by controlproofs exercises; "
                         "give a new or empty folder")
    for sub in ("sheets",):
        if (path / sub).is_symlink() or ((path / sub).exists() and not (path / sub).is_dir()):
            raise InputError(f"--out {str(out)!r}: {sub} is not a folder of the sheets (a link or a file)")
    return path


def write(files: dict, out) -> list:
    """Write the sheets into ``out``: each file atomically; a file of a previous build no
    longer written is removed; a file no build wrote is never touched (one the new build would
    replace is refused, before anything is written). The paths written."""
    from ..errors import InputError
    from ..files import write_atomic

    previous = _ours(out) if out.is_dir() else set()
    previous = previous or set()
    for rel in files:
        target = out / rel
        if (target.exists() or target.is_symlink()) and rel not in previous:
            raise InputError(f"--out {str(out)!r}: the sheets would replace your file {rel!r}, which no build wrote; "
                             "move it away first")
    written = [write_atomic(out / rel, body) for rel, body in files.items() if rel != MANIFEST]
    for rel in sorted(previous - set(files)):
        stale = out / rel
        if stale.is_file() and not stale.is_symlink():
            stale.unlink()
    written.append(write_atomic(out / MANIFEST, files[MANIFEST]))  # last: it names what the folder holds
    return written
