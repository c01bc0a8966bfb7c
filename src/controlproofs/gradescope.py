"""Gradescope's autograder results: one ``results.json`` per student, a test per row with what the
row's feedback policy lets the student see, the derived answer as a test of its own with its own
visibility, and one file of each student's own in a folder, with the map from file to student.
"""

from __future__ import annotations

import html
import json
from pathlib import Path

from .errors import InputError


def gradescope(results: list) -> dict:
    """Gradescope's autograder results (``results.json``) of one student's rows: a test per row
    (``name``, ``score``, ``max_score``, and as ``output`` what the row's feedback
    :class:`~controlproofs.policy.Policy` lets the student see, in HTML with its
    ``visibility``), a test of its own per row with the derived answer (no points, with the
    policy's ``answer_visibility``), and the total ``score``."""
    tests = []
    for r in results:
        policy = r.get("policy")
        visibility = policy.visibility if policy is not None else "visible"
        tests.append({"name": test_name(r), "score": r["score"], "max_score": r["max_score"],
                      "output": r.get("feedback_html") or html.escape(r.get("feedback") or r["verdict"]),
                      "output_format": "html", "visibility": visibility})
        if r.get("expected_html"):
            tests.append({"name": f"{test_name(r)}, the derived answer", "score": 0, "max_score": 0,
                          "output": r["expected_html"], "output_format": "html",
                          "visibility": policy.answer_visibility if policy is not None else "hidden"})
    return {"score": sum(t["score"] for t in tests), "tests": tests,
            "output": f"{sum(r['verdict'] == 'right' for r in results)} of {len(results)} answers right"}


def test_name(r: dict) -> str:
    """A row's test as Gradescope lists it: ``Question 2: bound`` (``Question 3: design``) for a
    question of an assignment, else ``claim quantity``."""
    from .classfile import DESIGN

    if r.get("question"):
        return f"Question {r['question']}: {'design' if r['claim'] == DESIGN else r['quantity']}"
    return f"{r['claim']} {r['quantity']}"


#: The map from each Gradescope results file to its student, written beside them.
STUDENTS_MAP = "students.json"


def student_file(student: str) -> str:
    """A results file name of one student's own: the name's letters and digits (at most 40) and a
    digest of the exact id, so that ``a b`` and ``a_b``, ``José`` and ``Josú``, ``张三`` and ``李四``
    never share a file.

    >>> student_file("a b") != student_file("a_b")
    True
    >>> student_file("ann")  # doctest: +ELLIPSIS
    'ann-...json'
    """
    import hashlib
    import re
    import unicodedata

    ascii_name = unicodedata.normalize("NFKD", student).encode("ascii", "ignore").decode()
    stem = re.sub(r"[^A-Za-z0-9._-]+", "_", ascii_name).strip("._")[:40] or "student"
    return f"{stem}-{hashlib.sha256(student.encode('utf-8', 'surrogatepass')).hexdigest()[:12]}.json"


def plan_gradescope(rows: list, out: Path) -> dict:
    """``{file name: student}`` of a Gradescope run into the folder ``out``, checked before any
    work: no file of someone else's is replaced (a file is ours when the folder's
    :data:`STUDENTS_MAP`, written by an earlier run, lists it).

    Raises
    ------
    InputError
        When a results file would replace a file that is not ours, or the map itself is not ours.
    """
    students = list(dict.fromkeys(r.get("student", "") for r in rows if r.get("student")))
    files = {student_file(s): s for s in students}
    ours = set()
    existing = out / STUDENTS_MAP
    if existing.exists():
        try:
            previous = json.loads(existing.read_text(encoding="utf-8"))
            ours = set(previous["files"]) if previous.get("written_by") == "controlproofs grade" else None
        except (OSError, ValueError, KeyError, TypeError, AttributeError):
            ours = None
        if ours is None:
            raise InputError(f"--out {str(out)!r}: holds a {STUDENTS_MAP} that controlproofs did not write; give "
                             "another folder")
    for name in files:
        if (out / name).exists() and name not in ours:
            raise InputError(f"--out {str(out)!r}: {name} exists and is not a results file of ours; give another "
                             "folder")
    return files


def write_gradescope(results: list, out: Path, files: dict | None = None) -> None:
    """One results.json (one student) at ``out``, or one file per student in the folder ``out``
    with the map :data:`STUDENTS_MAP` from file to student."""
    from .files import write_atomic

    if files is None:
        write_atomic(out, json.dumps(gradescope(results), indent=1, ensure_ascii=False) + "\n")
        return
    by_student = {}
    for r in results:
        by_student.setdefault(r["student"], []).append(r)
    for name, student in files.items():
        write_atomic(out / name, json.dumps(gradescope(by_student.get(student, [])), indent=1, ensure_ascii=False)
                     + "\n")
    previous = {}
    try:
        previous = json.loads((out / STUDENTS_MAP).read_text(encoding="utf-8")).get("files", {})
    except (OSError, ValueError, AttributeError):
        previous = {}
    write_atomic(out / STUDENTS_MAP, json.dumps({"written_by": "controlproofs grade", "files": {**previous, **files}},
                                               indent=1, ensure_ascii=False) + "\n")
