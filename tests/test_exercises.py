"""Exercises: every student their own numbers, reproducible from the id and the assignment's
seed, exact rationals clear of the region's boundaries and of degenerate cases, each key checked
as its claim is, and each answer judged against the student's own variant."""

from __future__ import annotations

import pytest
import sympy as sp

from controlproofs import exercises as ex
from controlproofs.errors import InputError
from controlproofs.exercises.variants import DENOMINATORS, MARGIN, candidates
from controlproofs.registry import get_claim

BOUND = ex.Exercise("first-order/p/ultimate-bound", "bound", ("k_p", "D"))
CLASS = [f"student-{i:02d}" for i in range(30)]


@pytest.fixture(scope="module")
def bound_claim():
    return get_claim(BOUND.claim)


@pytest.fixture(scope="module")
def class_of_30(bound_claim):
    return ex.class_variants(BOUND, CLASS, seed=2027, claim=bound_claim)


def test_a_variant_reproduces_from_the_id_and_the_seed(bound_claim):
    first = ex.draw_variant(BOUND, "ada", 2027, bound_claim)
    assert ex.draw_variant(BOUND, "ada", 2027, bound_claim) == first
    assert ex.draw_variant(BOUND, "ada", 2027) == first  # the claim fetched by its id: the same
    others = [ex.draw_variant(BOUND, "ada", seed, bound_claim).values for seed in range(5)]
    assert len(set(others)) > 1  # another assignment, other numbers


def test_two_students_variants_differ_and_a_whole_class_has_no_two_alike(bound_claim, class_of_30):
    assert ex.draw_variant(BOUND, "ada", 2027, bound_claim).values != ex.draw_variant(BOUND, "bo", 2027, bound_claim).values
    assert len({v.values for v in class_of_30.values()}) == 30
    assert list(class_of_30) == CLASS
    # the class's order does not move anyone's numbers
    assert ex.class_variants(BOUND, list(reversed(CLASS)), 2027, bound_claim) == class_of_30


def test_numbers_are_rationals_a_student_can_work_with_clear_of_each_boundary(bound_claim, class_of_30):
    boxes = {p.name: (p.low, p.high) for p in bound_claim.parameters}
    for v in class_of_30.values():
        for name, value in v.values:
            low, high = boxes[name]
            assert isinstance(value, sp.Rational) and value.q in DENOMINATORS, v.shown()
            assert low + MARGIN * (high - low) <= value <= high - MARGIN * (high - low), v.shown()
        assert v.key == sp.Rational(dict(v.values)["D"]) / dict(v.values)["k_p"]  # D/k_p at the numbers
    pd = ex.Exercise("first-order/pd/closed-loop", "v_dot", ("k_d",))
    for student in CLASS[:10]:  # solvable when k_d != -1: never within the margin of -1
        k_d = ex.draw_variant(pd, student, 1).numbers["k_d"]
        assert abs(k_d + 1) >= MARGIN * 2, k_d


def test_numbers_within_the_margin_of_the_regions_boundary_are_passed_over():
    claim = get_claim("first-order/pd/closed-loop")  # solvable when k_d != -1
    k_d = next(p.symbol for p in claim.parameters if p.name == "k_d")
    assert not ex.variants._region_clear(claim, {k_d: sp.Rational(-9, 10)})
    assert not ex.variants._region_clear(claim, {k_d: sp.Integer(-1)})
    assert ex.variants._region_clear(claim, {k_d: sp.Rational(-1, 2)})


def test_a_repeated_pole_is_never_a_students_variant():
    """double-integrator/pd with k_1 = 1, k_2 = 2 has the double eigenvalue -1; with numbers
    from a box that holds many such pairs, no student draws one."""
    eig = ex.Exercise("double-integrator/pd/eigenvalues", "eigenvalues", ("k1", "k2"))
    claim = get_claim(eig.claim)
    drawn = [ex.draw_variant(eig, f"s{i}", 3, claim).numbers for i in range(40)]
    assert all(v["k2"] ** 2 != 4 * v["k1"] for v in drawn)
    assert ex.variants._degenerate(claim, {p.symbol: v for p in claim.parameters for n, v in
                                           {"k1": sp.Integer(1), "k2": sp.Integer(2)}.items() if p.name == n}, sp.Integer(1))


def test_candidates_keep_the_margin_and_leave_out_zero():
    assert [str(v) for v in candidates(1, 2)] == ["6/5", "5/4", "13/10", "7/5", "3/2", "8/5", "17/10", "7/4", "9/5"]
    assert sp.Integer(0) not in candidates(-1, 1) and candidates(-1, 1)


def test_every_variants_key_passes_its_claims_checks(bound_claim, class_of_30):
    for student in CLASS[:3]:
        verdict = ex.check_key(class_of_30[student], bound_claim)
        assert verdict.passed, (student, verdict)


def test_an_answer_is_judged_against_the_students_own_numbers(bound_claim, class_of_30):
    mine, theirs = class_of_30[CLASS[0]], class_of_30[CLASS[1]]
    assert ex.judge_variant(mine, str(mine.key), claim=bound_claim).grade.value == "right"
    assert ex.judge_variant(mine, "D/k_p", claim=bound_claim).grade.value == "right"  # names stand for the numbers
    assert ex.judge_variant(mine, "D/(2*k_p)", claim=bound_claim).grade.value == "wrong"
    wrong = ex.judge_variant(mine, str(theirs.key), others=list(class_of_30.values()), claim=bound_claim)
    assert wrong.grade.value == "wrong"
    assert wrong.diagnosis.startswith(f"it is the answer for the numbers of {CLASS[1]} ({theirs.shown()})")


@pytest.mark.parametrize("exercise,message", [
    (ex.Exercise("first-order/p/ultimate-bound", "bound", ("k_q",)), "k_q is not a parameter"),
    (ex.Exercise("first-order/p/ultimate-bound", "nope", ("k_p",)), "no quantity 'nope'"),
])
def test_an_exercise_that_names_what_the_claim_lacks_is_refused(exercise, message):
    with pytest.raises(InputError, match=message):
        ex.draw_variant(exercise, "ada", 1)


def test_a_class_fills_the_numbers_an_exercise_has_and_one_more_is_refused():
    small = ex.Exercise("first-order/p/ultimate-bound", "bound", ("mu",))  # 9 numbers for mu in its box
    claim = get_claim(small.claim)
    mu = next(p for p in claim.parameters if p.name == "mu")
    clear = [v for v in candidates(mu.low, mu.high) if ex.variants._region_clear(claim, {mu.symbol: v})]
    full = ex.class_variants(small, [f"s{i}" for i in range(len(clear))], 1, claim)
    assert sorted(v.numbers["mu"] for v in full.values()) == clear  # every number left is found
    with pytest.raises(InputError, match="not taken by another student"):
        ex.class_variants(small, [f"s{i}" for i in range(len(clear) + 1)], 1, claim)
    with pytest.raises(InputError, match="at most 9 students can have numbers of their own"):
        ex.class_variants(small, [f"s{i}" for i in range(10)], 1, claim)


def test_an_exercise_names_its_numbers_once_and_a_class_needs_ids():
    with pytest.raises(InputError, match="numbers must name parameters"):
        ex.Exercise("first-order/p/ultimate-bound", "bound", ("k_p", "k_p"))
    with pytest.raises(InputError, match="id of their own"):
        ex.class_variants(BOUND, ["ada", "ada"], 1)
    with pytest.raises(InputError, match="seed"):
        ex.draw_variant(BOUND, "ada", -1)


# --- an assignment, graded ---------------------------------------------------------------------------


def _assignment(tmp_path, students, **extra):
    import json

    data = {"seed": 2027, "students": students,
            "exercises": [{"name": "1", "claim": BOUND.claim, "quantity": BOUND.quantity, "numbers": list(BOUND.numbers)}]}
    data.update(extra)
    path = tmp_path / "homework.json"
    path.write_text(json.dumps(data))
    return path


def test_grade_judges_each_students_answer_against_their_own_numbers(tmp_path, capsys):
    import csv

    from controlproofs import cli

    students = ["ada", "bo", "cy"]
    path = _assignment(tmp_path, students)
    keys = {v.student: v for v in ex.read_assignment(path).variants(ex.read_assignment(path).exercises[0]).values()}
    answers = tmp_path / "answers.csv"
    with answers.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["student", "claim", "quantity", "answer"])
        w.writerow(["ada", BOUND.claim, "bound", str(keys["ada"].key)])  # her own number: right
        w.writerow(["bo", BOUND.claim, "bound", "D/k_p"])  # the names stand for his numbers: right
        w.writerow(["cy", BOUND.claim, "bound", str(keys["ada"].key)])  # ada's number: wrong, and said so
        w.writerow(["dee", BOUND.claim, "bound", "1"])  # not on the class list: invalid
    out = tmp_path / "results.csv"
    code = cli.main(["grade", str(answers), "--assignment", str(path), "--out", str(out), "--feedback", "diagnosis",
                     "--jobs", "1"])
    assert code == 0, capsys.readouterr().err  # a class graded: its wrong answers are verdicts, not a failure
    rows = list(csv.DictReader(out.open()))
    assert [r["verdict"] for r in rows] == ["right", "right", "wrong", "invalid"]
    assert f"the numbers of ada ({keys['ada'].shown()})" in rows[2]["diagnosis"]
    assert "not on the assignment's class list" in rows[3]["reason"]


@pytest.mark.parametrize("change,message", [
    ({"seed": -1}, "seed"), ({"seed": True}, "seed"), ({"students": []}, "students"),
    ({"students": ["a", "a"]}, "repeated"), ({"exercises": []}, "exercises"), ({"extra": 1}, "and optionally feedback"), ({"feedback": "all"}, "feedback"),
    ({"exercises": [{"claim": "first-order/p/ultimate-bound", "quantity": "bound"}]}, "exercise 1"),
])
def test_a_malformed_assignment_is_refused_in_one_line_before_the_work(tmp_path, capsys, change, message):
    from controlproofs import cli

    path = _assignment(tmp_path, change.pop("students", ["ada"]), **change)
    answers = tmp_path / "answers.csv"
    answers.write_text("student,claim,quantity,answer\nada,first-order/p/ultimate-bound,bound,1\n")
    code = cli.main(["grade", str(answers), "--assignment", str(path), "--out", str(tmp_path / "r.csv")])
    err = capsys.readouterr().err
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "r.csv").exists()


# --- the sheets ------------------------------------------------------------------------------------


def test_the_sheets_state_each_students_numbers_and_setting_and_no_key(tmp_path, capsys):
    import csv

    from controlproofs import cli

    prompt = "A disturbance with $|d| <= D$ acts on the loop. Find the ultimate bound of $|v|$."
    path = _assignment(tmp_path, ["ada", "b/o"])
    data = __import__("json").loads(path.read_text())
    data["exercises"][0]["prompt"] = prompt
    path.write_text(__import__("json").dumps(data))
    out = tmp_path / "homework"
    code = cli.main(["exercises", str(path), "--out", str(out)])
    said = capsys.readouterr()
    assert code == 0, said.err
    assert "2 sheets of 1 question" in said.out
    variants = ex.read_assignment(path).variants(ex.read_assignment(path).exercises[0])
    from controlproofs.exercises.sheets import file_names

    stems = file_names(["ada", "b/o"])
    assert len(set(stems.values())) == 2 and all("/" not in stem for stem in stems.values())
    for student, stem in stems.items():
        md = (out / "sheets" / f"{stem}.md").read_text()
        v = variants[student]
        assert f"# Homework: {student}" in md and "Find the ultimate bound" in md
        assert all(f"{n} = " in v.shown() for n in ("k_p", "D")) and r"\dot{v} = d + u_{fb}" in md
        from controlproofs.typeset import latex

        assert f"u_{{fb}} = {latex(-dict(v.values)['k_p'] * sp.Symbol('v'))}" in md  # the law at the student's gain
        displays = md.split("$$\n")[1::2]
        assert len(displays) == 2 and latex(v.key) not in displays  # the plant and the law: no key on the sheet
        assert "`bound = ...`" in md
        assert (out / "sheets" / f"{stem}.html").read_text().count("<math") >= 4
    keys = list(csv.DictReader((out / "key.csv").open()))
    assert [(r["student"], r["key"]) for r in keys] == [(s, sp.sstr(variants[s].key)) for s in ("ada", "b/o")]
    template = list(csv.DictReader((out / "answers.csv").open()))
    assert [r["student"] for r in template] == ["ada", "b/o"] and all(r["answer"] == "" for r in template)
    # a second build replaces its own files and keeps the instructor's
    (out / "notes-to-self.txt").write_text("mine")
    assert cli.main(["exercises", str(path), "--out", str(out)]) == 0
    assert (out / "notes-to-self.txt").read_text() == "mine"


def test_sheets_are_refused_into_a_folder_that_is_not_theirs(tmp_path, capsys):
    from controlproofs import cli

    path = _assignment(tmp_path, ["ada"])
    folder = tmp_path / "site"
    folder.mkdir()
    (folder / "index.html").write_text("the user's")
    code = cli.main(["exercises", str(path), "--out", str(folder)])
    err = capsys.readouterr().err
    assert code == 2 and "no manifest.json written by controlproofs exercises" in err
    assert sorted(p.name for p in folder.iterdir()) == ["index.html"]


def test_a_key_that_fails_its_claims_check_stops_the_build_before_any_file(tmp_path, capsys, monkeypatch):
    from controlproofs import cli
    from controlproofs.exercises import sheets

    class Failed:
        passed = False

        def __str__(self):
            return "numeric failed at the student's numbers"

    monkeypatch.setattr(ex.variants, "check_key", lambda variant, *a, **k: Failed())
    path = _assignment(tmp_path, ["ada", "bo"])
    code = cli.main(["exercises", str(path), "--out", str(tmp_path / "homework"), "--jobs", "1"])
    err = capsys.readouterr().err
    assert code == 2 and "fails its claim's check, so no sheet is written" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "homework").exists() or not any((tmp_path / "homework").iterdir())
    assert sheets.GENERATOR == "controlproofs exercises"


# --- Gradescope's autograder ------------------------------------------------------------------------


def test_the_autograder_grades_a_submission_laid_out_as_gradescope_lays_it_out(tmp_path, capsys):
    """The bundle's run_autograder, run in a folder laid out as Gradescope's /autograder
    (source/, submission/, submission_metadata.json, results/), writes results.json with the
    assignment's feedback policy: the student's own numbers decide."""
    import csv
    import json
    import os
    import shutil
    import stat
    import subprocess
    import sys

    from controlproofs import cli

    students = ["ada@uni.edu", "bo@uni.edu"]
    path = _assignment(tmp_path, students, feedback="verdict")
    out = tmp_path / "homework"
    assert cli.main(["exercises", str(path), "--out", str(out), "--autograder", "--jobs", "1"]) == 0, capsys.readouterr().err
    bundle = out / "autograder"
    assert sorted(p.name for p in bundle.iterdir()) == ["homework.json", "run_autograder", "setup.sh"]
    for name in ("run_autograder", "setup.sh"):
        assert os.stat(bundle / name).st_mode & stat.S_IXUSR, name
    assert 'pip3 install "controlproofs==' in (bundle / "setup.sh").read_text()
    keys = {r["student"]: r["key"] for r in csv.DictReader((out / "key.csv").open())}

    def submit(email, answer):
        root = tmp_path / f"autograder-{email}"
        shutil.copytree(bundle, root / "source")
        (root / "submission").mkdir()
        (root / "submission_metadata.json").write_text(json.dumps({"users": [{"email": email, "name": "A", "sid": "7"}]}))
        with (root / "submission" / "answers.csv").open("w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["student", "claim", "quantity", "answer"])
            w.writerow(["", BOUND.claim, BOUND.quantity, answer])
        env = dict(os.environ, AUTOGRADER_ROOT=str(root), PATH=os.path.dirname(sys.executable) + os.pathsep + os.environ["PATH"])
        proc = subprocess.run(["bash", str(root / "source" / "run_autograder")], env=env, capture_output=True, text=True,
                              timeout=600)
        assert proc.returncode == 0, proc.stderr
        return json.loads((root / "results" / "results.json").read_text())

    mine = submit("ada@uni.edu", keys["ada@uni.edu"])
    assert mine["score"] == 1 and mine["tests"][0]["score"] == 1
    theirs = submit("bo@uni.edu", keys["ada@uni.edu"] if keys["ada@uni.edu"] != keys["bo@uni.edu"] else "0")
    assert theirs["score"] == 0 and "wrong" in theirs["tests"][0]["output"].lower()
    assert "numbers of" not in theirs["tests"][0]["output"]  # feedback "verdict": no diagnosis shown
    stranger = submit("eve@uni.edu", "1")
    assert stranger["score"] == 0 and "not on the assignment's class list" in stranger["output"]


def test_an_answers_file_read_for_a_known_student_needs_no_student_column(tmp_path):
    from controlproofs.classfile import read_answers

    path = tmp_path / "answers.csv"
    path.write_text("claim,quantity,answer\nfirst-order/p/ultimate-bound,bound,D/k_p\n")
    assert [r["student"] for r in read_answers(path, student="ada")] == ["ada"]
    path.write_text("student,claim,quantity,answer\nbo,first-order/p/ultimate-bound,bound,D/k_p\n")
    assert [r["student"] for r in read_answers(path, student="ada")] == ["ada"]  # the submitter, whatever it says
    with pytest.raises(InputError, match="lacks student"):
        read_answers(_no_student(tmp_path))  # a class's file names its students


def _no_student(tmp_path):
    path = tmp_path / "plain.csv"
    path.write_text("claim,quantity,answer\nfirst-order/p/ultimate-bound,bound,D/k_p\n")
    return path


def test_the_testing_api_asserts_an_answer_against_a_students_own_variant(bound_claim, class_of_30):
    from controlproofs.testing import ClaimFailure, assert_answer

    mine, theirs = class_of_30[CLASS[0]], class_of_30[CLASS[1]]
    assert assert_answer(ex.variant_claim(mine, bound_claim), "bound", str(mine.key)).grade.value == "right"
    with pytest.raises(ClaimFailure, match="is WRONG"):
        assert_answer(ex.variant_claim(mine, bound_claim), "bound", str(theirs.key))


# --- design questions ---------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def pi_design():
    from controlproofs.exercises.design import design_from

    return design_from({"name": "3", "choose": ["k_p", "k_i"], "given": {"D": 1, "omega": 2},
                        "requirements": [{"claim": "first-order/pi/eigenvalues", "quantity": "hurwitz"},
                                         {"claim": "first-order/pi/time-varying", "quantity": "amplitude",
                                          "at_most": "1/10"}]})


def test_a_design_meeting_every_requirement_is_right_and_one_missing_any_is_wrong_naming_it(pi_design):
    from controlproofs.exercises.design import judge_design

    right = judge_design(pi_design, "k_p = 10, k_i = 1")  # amplitude 2/sqrt(409) < 1/10
    assert right.grade == "right" and all(d["symbolic"] and d["numeric"] for d in right.details)
    slow = judge_design(pi_design, "k_p = 3, k_i = 2")  # stable, amplitude sqrt(10)/10
    assert slow.grade == "wrong" and slow.failing == ("not met at your numbers: amplitude ≤ 1/10 (amplitude = √10/10 ≈ "
                                                      "0.3162)",)
    unstable = judge_design(pi_design, "k_p = -1, k_i = 2")
    assert unstable.grade == "wrong" and unstable.failing == ("not met at your numbers: the condition hurwitz holds",)
    assert len(unstable.details) == 1  # an unstable loop has no steady amplitude to judge


def test_a_design_on_a_requirements_boundary_is_judged_as_its_inequality_says(pi_design):
    import dataclasses

    from controlproofs.exercises.design import judge_design

    assert judge_design(pi_design, "k_p = 10, k_i = 4").grade == "right"  # amplitude exactly 1/10, at most 1/10
    strict = dataclasses.replace(pi_design, requirements=(dataclasses.replace(pi_design.requirements[1],
                                                                                 relation="below"),))
    assert judge_design(strict, "k_p = 10, k_i = 4").grade == "wrong"  # 1/10 is not below 1/10


@pytest.mark.parametrize("answer", ["k_p = 3", "k_p = 3, k_i = 2, k_p = 1", "k_x = 1, k_i = 2", "k_p = I, k_i = 2",
                                    "k_p = __import__('os'), k_i = 1", "k_p 3, k_i 2"])
def test_a_design_answer_that_is_not_a_number_for_each_choice_is_refused(pi_design, answer):
    from controlproofs.exercises.design import judge_design

    with pytest.raises(InputError):
        judge_design(pi_design, answer)


def test_a_key_is_checked_on_its_own_quantity_and_numbers_keep_to_its_hypothesis():
    """The eigenvalues of double-integrator/pd hold for gains of either sign; its omega_n only for
    k1 > 0. A student's eigenvalues at k1 = -9/10 are a key that checks; an exercise on omega_n
    never draws k1 <= 0."""
    eig = ex.Exercise("double-integrator/pd/eigenvalues", "eigenvalues", ("k1", "k2"))
    claim = get_claim(eig.claim)
    negative = next(v for v in (ex.draw_variant(eig, f"s{i}", 2027, claim) for i in range(40)) if v.numbers["k1"] < 0)
    assert ex.check_key(negative, claim).passed
    natural = ex.Exercise("double-integrator/pd/eigenvalues", "omega_n", ("k1", "k2"))
    assert all(ex.draw_variant(natural, f"s{i}", 2027, claim).numbers["k1"] > 0 for i in range(20))


def test_the_testing_api_asserts_a_students_function_or_value_against_their_own_numbers(bound_claim, class_of_30):
    """A student's Python function is called with their own numbers by name; a value, a SymPy
    expression or a number is judged at them; another student's number fails."""
    from controlproofs.testing import ClaimFailure, assert_variant

    mine, theirs = class_of_30[CLASS[0]], class_of_30[CLASS[1]]
    assert assert_variant(mine, lambda k_p, D: D / k_p).grade.value == "right"
    assert assert_variant(mine, lambda **p: p["D"] / p["k_p"]).grade.value == "right"
    assert assert_variant(mine, mine.key).grade.value == "right"
    assert assert_variant(mine, float(mine.key)).grade.value == "right"  # a float read back as the exact key
    with pytest.raises(ClaimFailure, match="is WRONG"):
        assert_variant(mine, theirs.key)
    with pytest.raises(ClaimFailure, match="half the right value"):
        assert_variant(mine, lambda k_p, D: D / (2 * k_p), feedback="diagnosis")
    with pytest.raises(TypeError, match="asks for k_x"):
        assert_variant(mine, lambda k_x: 1)
    with pytest.raises(TypeError, match="returned str"):
        assert_variant(mine, lambda k_p, D: "D/k_p")


def test_the_testing_api_asserts_a_design_and_names_what_it_misses():
    from controlproofs.exercises import design_from
    from controlproofs.testing import ClaimFailure, assert_design

    design = design_from({"name": "3", "choose": ["k_p", "k_i"], "given": {"D": 1, "omega": 2}, "requirements": [
        {"claim": "first-order/pi/eigenvalues", "quantity": "hurwitz", "text": "the loop is stable"},
        {"claim": "first-order/pi/time-varying", "quantity": "amplitude", "at_most": "1/10"}]})
    assert assert_design(design, {"k_p": 10, "k_i": 1}).grade == "right"
    with pytest.raises(ClaimFailure) as failure:
        assert_design(design, "k_p = -1, k_i = 2", feedback="counterexample")
    assert str(failure.value).splitlines() == ["design 3: k_p = -1, k_i = 2 is WRONG",
                                               "  Not met at your numbers: the loop is stable."]
    with pytest.raises(ClaimFailure, match=r"amplitude ≤ 1/10: derived √10/10|amplitude ≤ 1/10: derived sqrt\(10\)/10"):
        assert_design(design, "k_p = 3, k_i = 2", feedback="answer")
