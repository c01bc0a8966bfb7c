"""Design questions ("choose k_p and k_i so that ..."): read from an assignment, set on the
sheets, judged at the student's numbers by derivation and by simulation, with what a student is
shown chosen by the feedback policy and the simulated response as the evidence."""

from __future__ import annotations

import csv
import dataclasses
import json

import numpy as np
import pytest
import sympy as sp

from controlproofs import cli
from controlproofs.errors import InputError
from controlproofs.exercises import assignment_from, design_from, judge_design
from controlproofs.exercises.design import design_feedback

STABLE = {"claim": "first-order/pi/eigenvalues", "quantity": "hurwitz", "text": "the loop is stable"}
QUIET = {"claim": "first-order/pi/time-varying", "quantity": "amplitude", "at_most": "1/10"}
DESIGN = {"name": "3", "choose": ["k_p", "k_i"], "given": {"D": 1, "omega": 2}, "requirements": [STABLE, QUIET],
          "example": "k_p = 10, k_i = 1"}
RIGHT, SLOW, UNSTABLE = "k_p = 10, k_i = 1", "k_p = 3, k_i = 2", "k_p = -1, k_i = 2"


@pytest.fixture(scope="module")
def design():
    return design_from(DESIGN)


@pytest.fixture(scope="module")
def verdicts(design):
    return {answer: judge_design(design, answer) for answer in (RIGHT, SLOW, UNSTABLE)}


def _write(path, data) -> str:
    path.write_text(json.dumps(data))
    return str(path)


# --- what a student is shown ------------------------------------------------------------------------


def test_feedback_shows_what_the_policy_allows_and_never_an_answer_that_meets_them(design, verdicts):
    slow = verdicts[SLOW]
    assert design_feedback(slow, "verdict") == []
    assert design_feedback(slow, "diagnosis") == ["Not met: amplitude ≤ 1/10."]
    assert design_feedback(slow) == ["Not met at your numbers: amplitude ≤ 1/10 (amplitude = √10/10 ≈ 0.3162)."]
    assert design_feedback(verdicts[UNSTABLE], "diagnosis") == ["Not met: the loop is stable."]
    for level in ("verdict", "diagnosis", "counterexample", "answer"):
        shown = " ".join(design_feedback(slow, level) + design_feedback(slow, level, "html"))
        assert design.example not in shown and "10, k_i" not in shown
    assert design_feedback(verdicts[RIGHT], "answer") == []  # nothing fails: nothing to say beyond "Right."


def test_numbers_outside_where_a_quantity_is_derived_do_not_meet_it(design):
    """The amplitude is derived for k_p > 0 (a positive symbol): at k_p = -1 the formula says a
    number, but nothing was derived there, so the requirement is not shown to be met."""
    alone = dataclasses.replace(design, requirements=design.requirements[1:])
    verdict = judge_design(alone, UNSTABLE)
    assert verdict.grade == "wrong"
    assert verdict.failing == ("not shown at your numbers: amplitude ≤ 1/10 (they lie outside where amplitude is "
                               "derived: k_p = -1)",)


def test_a_requirement_is_judged_on_both_halves_so_a_false_derivation_is_never_right(design, monkeypatch):
    """The numeric half measures the derived value at the answer by simulation: a derivation off
    by a factor of 2 (its derived and claimed forms alike, so no symbolic check sees it) is
    caught by the simulation, and the verdict is never ``right``. A false limit is caught by the
    symbolic half alone: the simulation confirms the value, the inequality refutes it."""
    from controlproofs import registry

    real = registry.get_claim

    def doubled(cid):
        claim = real(cid)
        if cid != QUIET["claim"]:
            return claim
        qs = tuple(dataclasses.replace(q, derived=2 * q.derived, claimed=2 * q.claimed) if q.name == "amplitude" else q
                   for q in claim.quantities)
        return dataclasses.replace(claim, quantities=qs)

    monkeypatch.setattr(registry, "get_claim", doubled)
    right_gains = "k_p = 20, k_i = 1"  # amplitude 2/sqrt(1601) ~ 0.05; doubled ~ 0.1 still meets 1/10
    verdict = judge_design(design, right_gains)
    amplitude = verdict.details[1]
    assert amplitude["symbolic"] is True and amplitude["numeric"] is False
    assert verdict.grade == "unproved"
    monkeypatch.setattr(registry, "get_claim", real)
    tight = dataclasses.replace(design, requirements=(design.requirements[0], dataclasses.replace(
        design.requirements[1], limit=sp.Rational(1, 100))))
    refuted = judge_design(tight, right_gains)
    assert refuted.details[1]["numeric"] is True and refuted.details[1]["symbolic"] is False
    assert refuted.grade == "wrong"


def test_the_evidence_is_the_loop_simulated_at_the_answer_with_the_limit_beside_it(design, verdicts):
    """The figure's response is the loop at the student's numbers: its steady amplitude is the
    derived one (sqrt(10)/10 at k_p = 3, k_i = 2, not the limit 1/10), and the band is the limit."""
    from controlproofs.exercises.evidence import design_plot, design_svg

    plot = design_plot(design, verdicts[SLOW])
    (_, ts, ys, _), *bands = plot.lines
    ts, ys = np.asarray(ts), np.asarray(ys)
    last = ts >= ts[-1] - np.pi  # the last whole period of sin(2 t)
    assert abs(np.max(np.abs(ys[last])) - np.sqrt(10) / 10) < 2e-3
    assert sorted(b[2][0] for b in bands) == [-0.1, 0.1]
    assert "not met" in plot.title and "amplitude ≤ 1/10" in plot.title and "k_p = 3, k_i = 2" in plot.title
    unstable = design_plot(design, verdicts[UNSTABLE])
    assert "the loop is stable" in unstable.title and np.max(np.abs(unstable.lines[0][2])) > 10
    assert design_svg(design, verdicts[RIGHT]).startswith(b"<?xml")


# --- read from an assignment ---------------------------------------------------------------------------


@pytest.mark.parametrize("change,message", [
    ({"requirements": [{"claim": "nope/x", "quantity": "hurwitz"}]}, "unknown claim id 'nope/x'"),
    ({"requirements": [{"claim": STABLE["claim"], "quantity": "nope"}]}, "has no quantity 'nope'"),
    ({"requirements": [{**STABLE, "at_most": "1"}]}, "a condition: it holds"),
    ({"requirements": [{"claim": QUIET["claim"], "quantity": "amplitude"}]}, "a value: give it a limit"),
    ({"requirements": [{**QUIET, "at_most": "k_p"}]}, "unknown name 'k_p'"),
    ({"requirements": [{**QUIET, "at_most": "1 + I"}]}, "is not a real number"),
    ({"requirements": [{**QUIET, "at_most": "__import__('os').system('true')"}]}, "limit"),
    ({"given": {"D": "x + 1"}}, "given D"),
    ({"given": {"k_p": 1}}, "no student chooses"),
    ({"choose": []}, "choose"),
    ({"requirements": []}, "at least one"),
    ({"requirements": [{**QUIET, "at_most": "1", "above": "0"}]}, "one relation"),
    ({"colour": "red"}, "optionally name"),
    ({"given": {"D": 1}}, "amplitude uses omega, which the design neither chooses nor gives"),
    ({"given": {"D": -1, "omega": 2}}, "the given D = -1 lies outside where amplitude is derived"),
    ({"choose": ["k_p", "k_i", "k_x"]}, "k_x is not a parameter of the requirements' claims"),
])
def test_a_malformed_design_is_refused_in_one_line_before_the_work(tmp_path, capsys, change, message):
    path = _write(tmp_path / "homework.json", {"seed": 1, "students": ["ada"], "exercises": [{**DESIGN, **change}]})
    code = cli.main(["exercises", path, "--out", str(tmp_path / "out"), "--format", "md"])
    err = capsys.readouterr().err
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "out").exists()


def test_a_design_whose_example_misses_a_requirement_writes_no_sheet(tmp_path, capsys):
    path = _write(tmp_path / "homework.json", {"seed": 1, "students": ["ada"],
                                               "exercises": [{**DESIGN, "example": SLOW}]})
    code = cli.main(["exercises", path, "--out", str(tmp_path / "out"), "--format", "md", "--jobs", "1"])
    err = capsys.readouterr().err
    assert code == 2 and "example answer of question 3" in err and "amplitude ≤ 1/10" in err, err
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


# --- on the sheets, in the key, graded ----------------------------------------------------------------


@pytest.fixture(scope="module")
def homework(tmp_path_factory):
    """A built folder of sheets for three students: a numeric variant and the design question."""
    root = tmp_path_factory.mktemp("design-homework")
    data = {"seed": 7, "students": ["ada", "bo", "cy"],
            "exercises": [{"name": "2", "claim": "first-order/p/ultimate-bound", "quantity": "bound",
                           "numbers": ["k_p", "D"]}, DESIGN]}
    path = _write(root / "homework.json", data)
    assert cli.main(["exercises", path, "--out", str(root / "out"), "--format", "md,html", "--jobs", "1"]) == 0
    return root, path


def test_the_sheet_sets_the_design_and_its_requirements_and_the_key_its_example(homework):
    root, _ = homework
    sheet = next((root / "out" / "sheets").glob("ada-*.md")).read_text()
    design_part = sheet.split("## Question 3", 1)[1]
    assert "Choose $k_p$ and $k_i$ so that every requirement below is met." not in design_part  # typeset, not raw
    assert "Choose $k_{p}$ and $k_{i}$" in design_part
    assert "Given: $D = 1$, $\\omega = 2$." in design_part
    assert "- the loop is stable" in design_part
    assert "- amplitude at most $\\frac{1}{10}$, under $d = D \\sin{\\left(\\omega t \\right)}$" in design_part
    assert "\\dot{z} = v" in design_part  # the PI law's own state
    assert "Answer: `k_p = ..., k_i = ...`" in design_part and RIGHT not in sheet
    keys = [r for r in csv.DictReader((root / "out" / "key.csv").open()) if r["question"] == "3"]
    assert [r["student"] for r in keys] == ["ada", "bo", "cy"]
    assert all(r["claim"] == "design" and r["key"].startswith(RIGHT) for r in keys)
    template = list(csv.reader((root / "out" / "answers.csv").open()))
    assert ["ada", "design", "3", ""] in template and template.index(["ada", "design", "3", ""]) == 2


def test_grade_judges_design_rows_and_draws_each_as_its_evidence(homework, tmp_path, capsys):
    root, path = homework
    answers = tmp_path / "answers.csv"
    answers.write_text("student,claim,quantity,answer\n"
                       f"ada,design,3,\"{RIGHT}\"\n"
                       f"bo,design,3,\"{SLOW}\"\n"
                       f"cy,design,3,\"{UNSTABLE}\"\n"
                       "ada,design,9,\"k_p = 1, k_i = 1\"\n"
                       "dee,design,3,\"k_p = 1, k_i = 1\"\n"
                       "bo,design,3,k_p = 1\n")
    out, figures = tmp_path / "results.csv", tmp_path / "figures"
    code = cli.main(["grade", str(answers), "--assignment", path, "--out", str(out), "--figures", str(figures),
                     "--jobs", "1"])
    assert code == 0, capsys.readouterr().err
    rows = list(csv.DictReader(out.open()))
    assert [r["verdict"] for r in rows] == ["right", "wrong", "wrong", "invalid", "invalid", "invalid"]
    assert rows[0]["feedback"] == "k_p = 10, k_i = 1: Right."
    assert rows[1]["diagnosis"] == "not met: amplitude ≤ 1/10"
    assert rows[1]["feedback"].splitlines() == ["k_p = 3, k_i = 2: Wrong.", "Not met at your numbers: amplitude ≤ 1/10 "
                                                "(amplitude = √10/10 ≈ 0.3162)."]
    assert rows[2]["diagnosis"] == "not met: the loop is stable"
    assert "no design question '9'" in rows[3]["reason"]
    assert "not on the assignment's class list" in rows[4]["reason"]
    assert "no number for k_i" in rows[5]["reason"]
    drawn = sorted(p.name for p in figures.iterdir())
    assert drawn == ["row-00002.svg", "row-00003.svg"]  # the evidence of each design answer not right


def test_the_same_numbers_are_judged_once_however_they_are_written(design):
    from controlproofs.grading import plan
    from controlproofs.rubric import Rubric

    assignment = assignment_from({"seed": 1, "students": ["ada", "bo"], "exercises": [DESIGN]})
    rows = [{"row": 2, "student": "ada", "claim": "design", "quantity": "3", "answer": "k_p = 10, k_i = 1"},
            {"row": 3, "student": "bo", "claim": "design", "quantity": "3", "answer": "k_i=1.0; k_p=20/2"}]
    jobs, keys = plan(rows, 0, 2, Rubric(), assignment=assignment)
    assert len(jobs) == 1 and keys == [0, 0]


def test_gains_the_simulation_cannot_confirm_are_not_decided_and_the_student_is_told(design):
    """k_p = 10^5, k_i = 10^-5: stable by the derivation, but its slow mode decays at about
    10^-10, which no simulation of a bounded horizon confirms; the answer is not right, and not
    called wrong."""
    verdict = judge_design(design, "k_p = 1e5, k_i = 1e-5")
    assert verdict.grade == "unproved" and verdict.details[0]["symbolic"] is True
    assert design_feedback(verdict, "diagnosis")[0].startswith("Not decided at your numbers")
    assert design_feedback(verdict, "verdict") == []


def test_a_design_answer_gives_each_choice_one_finite_real_number(design):
    for answer in ("k_p = oo, k_i = 1", "k_p = zoo, k_i = 1", "k_p = 1 + I, k_i = 1", "k_p = k_i, k_i = 1"):
        with pytest.raises(InputError):
            judge_design(design, answer)
