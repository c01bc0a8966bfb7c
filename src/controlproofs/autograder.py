"""A Gradescope autograder for an assignment, laid out as Gradescope's documentation describes it.

The bundle (``controlproofs exercises --autograder``) holds ``setup.sh`` (run once when Gradescope
builds the image: it installs controlproofs), ``run_autograder`` (run for each submission) and
the assignment itself. For a submission, :func:`run` reads ``submission_metadata.json`` for the
student (their email, or their ``sid`` when the assignment's class list holds ids), reads the
student's ``answers.csv`` from ``submission/`` (the template's rows, with the answers filled in),
judges each answer against the student's own variant and writes ``results/results.json`` with
the assignment's feedback policy. A submission that cannot be read is a results file that says
why, with no points, never a crash: Gradescope shows the student that file.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

#: The file a student submits, in Gradescope's submission folder.
SUBMISSION = "answers.csv"
ASSIGNMENT = "homework.json"

SETUP_SH = """#!/usr/bin/env bash
# Run once by Gradescope when it builds the autograder's image (Ubuntu, Python 3).
set -euo pipefail
apt-get update -qq && apt-get install -y -qq python3-pip >/dev/null
# controlproofs {version}; a course that hosts its own wheel installs that file here instead
pip3 install "controlproofs=={version}"
"""

RUN_AUTOGRADER = """#!/usr/bin/env bash
# Run by Gradescope for each submission: results/results.json from submission/answers.csv.
set -euo pipefail
ROOT="${AUTOGRADER_ROOT:-/autograder}"
exec python3 -m controlproofs.autograder "$ROOT"
"""


def bundle(assignment_text: str) -> dict:
    """The autograder's files, ``{relative path: bytes}``: ``setup.sh``, ``run_autograder`` (both
    executable once written) and the assignment."""
    from . import __version__

    return {"autograder/setup.sh": SETUP_SH.format(version=__version__).encode(),
            "autograder/run_autograder": RUN_AUTOGRADER.encode(),
            f"autograder/{ASSIGNMENT}": assignment_text.encode()}


def _student(root: Path, students) -> str:
    """The submitting student's id on the class list: their email, else their sid."""
    from .errors import InputError

    try:
        users = json.loads((root / "submission_metadata.json").read_text(encoding="utf-8"))["users"]
    except (OSError, ValueError, KeyError, TypeError) as err:
        raise InputError(f"submission_metadata.json cannot be read ({err})") from None
    for user in users if isinstance(users, list) else ():
        for key in ("email", "sid"):
            value = user.get(key) if isinstance(user, dict) else None
            if isinstance(value, str) and value in students:
                return value
    raise InputError("the submitter is not on the assignment's class list (by email or sid)")


def _failed(root: Path, message: str) -> None:
    from .files import write_atomic

    results = {"score": 0, "output": f"Your submission could not be graded: {message}", "tests": []}
    write_atomic(root / "results" / "results.json", json.dumps(results, indent=1, ensure_ascii=False) + "\n")


def run(root) -> int:
    """Grade the submission in the Gradescope folder ``root`` (``/autograder``); 0 when a results
    file was written (whatever the score)."""
    from .classfile import read_answers
    from .errors import InputError
    from .gradescope import write_gradescope
    from .grading import grade
    from .exercises.assignment import read_assignment

    root = Path(root)
    (root / "results").mkdir(parents=True, exist_ok=True)
    try:
        assignment = read_assignment(root / "source" / ASSIGNMENT)
        student = _student(root, assignment.students)
        rows = read_answers(root / "submission" / SUBMISSION, student=student)  # the submitter's, whatever it says
    except InputError as err:
        _failed(root, " ".join(str(err).split()))
        return 0
    asked = {(claim, quantity) for _, claim, quantity in assignment.asked()}
    rows = [r for r in rows if (r.get("claim"), r.get("quantity")) in asked or "error" in r]
    answered = {(r.get("claim"), r.get("quantity")) for r in rows}
    for name, claim, quantity in assignment.asked():  # a question left out is a question answered wrong
        if (claim, quantity) not in answered:
            rows.append({"row": len(rows) + 2, "student": student, "claim": claim, "quantity": quantity,
                         "answer": "", "error": f"question {name}: no answer"})
    from .rubric import Rubric

    results = grade(rows, rubric=Rubric(policy=assignment.policy), assignment=assignment)
    write_gradescope(results, root / "results" / "results.json")
    return 0


if __name__ == "__main__":
    sys.exit(run(sys.argv[1] if len(sys.argv) > 1 else "/autograder"))
