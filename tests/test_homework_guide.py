"""The guide's homework for a class of 30, run step by step as the guide shows it: the assignment
of three questions (symbolic, a numeric variant, a design), the sheets built, 30 answer files
graded, and the autograder run on one submission. Each step's output is what the guide says."""

from __future__ import annotations

import csv
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

REFERENCE = Path(__file__).resolve().parents[1] / "docs" / "reference"
GUIDE = (REFERENCE / "guide.rst").read_text()
SECTION = GUIDE.split("Homework for a class of 30\n", 1)[1].split("\nWhere next:", 1)[0]
ASSIGNMENT = REFERENCE / "guide" / "homework" / "homework.json"


def _blocks(kind: str) -> list:
    """The section's ``.. code-block:: kind`` bodies, in order, unindented."""
    out = []
    for m in re.finditer(rf"\.\. code-block:: {kind}\n\n((?:   [^\n]*\n|\n)+)", SECTION):
        out.append("\n".join(line[3:] for line in m.group(1).rstrip().splitlines()))
    return out


def _console() -> list:
    """``[(command, [shown output lines])]`` of the section's console blocks."""
    steps = []
    for block in _blocks("console"):
        for line in block.splitlines():
            if line.startswith("$ "):
                steps.append((line[2:], []))
            elif line.strip():
                steps[-1][1].append(line)
    return steps


STEPS = _console()


def _step(starts: str) -> tuple:
    return next(s for s in STEPS if s[0].startswith(starts))


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    """A folder where the guide's commands run as the guide runs them: docs/ beside them."""
    root = tmp_path_factory.mktemp("homework-guide")
    (root / "docs").symlink_to(REFERENCE.parent, target_is_directory=True)
    return root


def _run(workdir: Path, command: str) -> str:
    env = dict(os.environ, PATH=os.path.dirname(sys.executable) + os.pathsep + os.environ["PATH"])
    proc = subprocess.run(["bash", "-c", command], cwd=workdir, env=env, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, f"{command}\n{proc.stderr}"
    return proc.stdout


@pytest.fixture(scope="module")
def built(workdir):
    from controlproofs.notes import tex_engine

    if tex_engine() is None:
        pytest.skip("the guide's sheets include PDF: no TeX engine here (Debian: texlive-latex-recommended)")
    command, shown = _step("controlproofs exercises")
    return _run(workdir, command), shown


@pytest.fixture(scope="module")
def answered(workdir, built):
    command, shown = _step("python docs/reference/guide/homework/class_answers.py")
    return _run(workdir, command.replace("python ", f"{sys.executable} ", 1)), shown


@pytest.fixture(scope="module")
def graded(workdir, answered):
    command, shown = _step("controlproofs grade")
    return _run(workdir, command), shown


def _results(workdir) -> dict:
    return {(r["student"], r["quantity"]): r for r in csv.DictReader((workdir / "results.csv").open())}


def test_the_assignment_has_three_questions_for_a_class_of_30():
    from controlproofs.exercises import Design, read_assignment

    assignment = read_assignment(ASSIGNMENT)
    assert len(assignment.students) == 30
    kinds = [("design" if isinstance(q, Design) else "symbolic" if not q.numbers else "numeric")
             for q in assignment.questions()]
    assert kinds == ["symbolic", "numeric", "design"]
    assert ".. literalinclude:: guide/homework/homework.json" in SECTION


def test_the_sheets_build_as_the_guide_shows(built, workdir):
    out, shown = built
    assert out.strip().splitlines() == shown
    sheets = sorted(p.suffix for p in (workdir / "homework" / "sheets").iterdir() if p.suffix != ".css")
    assert sheets == [".html"] * 30 + [".md"] * 30 + [".pdf"] * 30
    assert all(p.read_bytes().startswith(b"%PDF") for p in (workdir / "homework" / "sheets").glob("*.pdf"))


def test_the_sheet_the_guide_shows_is_the_one_built_and_states_no_answer(built, workdir):
    excerpt = _blocks("none")[0]
    (sheet,) = (workdir / "homework" / "sheets").glob("s02_example.edu-*.md")
    text = sheet.read_text()
    assert excerpt in text
    key = {(r["student"], r["question"]): r for r in csv.DictReader((workdir / "homework" / "key.csv").open())}
    assert key[("s02@example.edu", "2")]["key"] not in text.replace("17/10", "")
    s01 = key[("s01@example.edu", "2")]
    assert f"``{s01['numbers']}``" in " ".join(SECTION.split()) and f"``{s01['key']}``" in SECTION


def test_the_class_answers_are_30_files(answered, workdir):
    out, shown = answered
    assert out.strip().splitlines() == shown
    assert len(list((workdir / "submissions").glob("*.csv"))) == 30


def test_grading_the_30_files_says_what_the_guide_shows(graded, workdir):
    out, shown = graded
    lines = out.splitlines()
    assert lines[0] == shown[0]
    table = [line for line in lines if line.startswith(("claim quantity", "first-order/", "design "))]
    assert table == shown[1:]


def test_the_feedback_the_guide_shows_is_what_each_mistake_is_shown(graded, workdir):
    results = _results(workdir)
    shown = _blocks("none")[1].split("\n\n")
    got = [results[("s02@example.edu", "bound")], results[("s03@example.edu", "hurwitz")],
           results[("s04@example.edu", "3")]]
    assert [r["feedback"] for r in got] == shown
    assert [r["verdict"] for r in got] == ["wrong"] * 3
    said = " ".join(SECTION.split())
    quoted = re.search(r'"(is the answer for the numbers of [^"]+)"', said).group(1)
    assert quoted in got[0]["diagnosis"]
    assert sum(r["verdict"] == "right" for r in results.values()) == 87


def test_the_evidence_of_the_design_the_guide_names_is_drawn(graded, workdir):
    figures = sorted(p.name for p in (workdir / "why").iterdir())
    assert "s04-row-00003.svg" in SECTION and "s04-row-00003.svg" in figures
    assert figures == ["s02-row-00002.svg", "s03-row-00001.svg", "s04-row-00003.svg"]  # the wrong rows alone


def test_the_autograder_on_one_submission_writes_what_the_guide_says(answered, workdir):
    for command, _ in STEPS[STEPS.index(_step("mkdir -p gradescope")):]:
        _run(workdir, command)
    results = json.loads((workdir / "gradescope" / "results" / "results.json").read_text())
    assert "scores 2 of 3" in " ".join(SECTION.split()) and results["score"] == 2
    graded = [t for t in results["tests"] if t["max_score"]]
    assert [t["name"] for t in graded] == ["Question 1: hurwitz", "Question 2: bound", "Question 3: design"]
    design = graded[2]
    assert design["score"] == 0 and "Not met at your numbers" in design["output"]
    answers = [t for t in results["tests"] if not t["max_score"]]
    assert answers and all(t["visibility"] == "hidden" for t in answers)
