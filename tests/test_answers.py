"""Answers judged as a teacher means them, in every judge: relations and conditions as sets,
case splits decided exactly, identities, typed text, decimals at their figures, a diagnosis of
each mistake, counterexample plots and Gradescope results."""

from __future__ import annotations

import csv
import io
import json
import sys
from pathlib import Path

import pytest
import sympy as sp

import controlproofs as cp
from controlproofs.cli import main
from controlproofs.testing import ClaimFailure, assert_answer, assert_equivalent

sys.path.insert(0, str(Path(__file__).resolve().parent))
from answer_forms import RIGHT, WRONG  # noqa: E402


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def answer(cid, name, text, **kw):
    return cp.check_answer(cp.get_claim(cid), name, text, draws=kw.pop("draws", 2), **kw)


# --- every kind of answer, in every judge --------------------------------------------------------------


@pytest.mark.parametrize("a,b", [
    ("2*x = 4", "x = 2"), ("Eq(2*x, 4)", "Eq(x, 2)"), ("x = y", "y = x"), ("x - y = 0", "Eq(x, y)"),
    ("x**2 > 4", "(x > 2) | (x < -2)"), ("x**2 <= 1", "(x >= -1) & (x <= 1)"), ("a*b = 0", "(a = 0) | (b = 0)"),
    ("a*b > 0", "(a > 0) & (b > 0) | (a < 0) & (b < 0)"), ("k_p*k_i > 0 & k_p + k_i > 0", "k_p > 0, k_i > 0"),
    ("True", "x**2 >= 0"), ("False", "x**2 < 0"), ("~(x > 1)", "x <= 1"), ("x > 0 | x <= 0", "True"),
    ("(x - 1)*(x - 2) < 0", "1 < x & x < 2"), ("x**3 > 0", "x > 0"),
])
def test_relations_and_conditions_compare_as_sets(a, b):
    assert assert_equivalent(a, b) is True


@pytest.mark.parametrize("a,b,message", [
    ("2*x = 4", "x = 3", "differ"), ("x**2 > 4", "x > 2", "at x=-"), ("a*b = 0", "a = 0", "differ"),
    ("x > 0", "x >= 0", "at x=0"), ("True", "x > 0", "differ"), ("x = 1", "x", "a condition and x is an expression"),
])
def test_relations_that_differ_are_shown_at_a_point(a, b, message):
    with pytest.raises(ClaimFailure, match=message):
        assert_equivalent(a, b)


def test_the_super_twisting_square_root_is_its_square():
    k1, k2, L = sp.symbols("k1 k2 L", positive=True)
    names = {"k1": k1, "k2": k2, "L": L}
    assert assert_equivalent("k1 >= 2*sqrt(L*(k2 + L)/(k2 - L))", "k1**2 >= 4*L*(k2 + L)/(k2 - L)", "k2 > L",
                             symbols=names)
    with pytest.raises(ClaimFailure):
        assert_equivalent("k1 >= sqrt(L*(k2 + L)/(k2 - L))", "k1**2 >= 4*L*(k2 + L)/(k2 - L)", "k2 > L", symbols=names)
    assert answer("double-integrator/super-twisting", "condition",
                  "(k2 > L) & (k1 >= 2*sqrt(L*(k2 + L)/(k2 - L)))").grade is cp.Grade.RIGHT


@pytest.mark.parametrize("a,b", [
    ("cos(x + y)", "cos(x)*cos(y) - sin(x)*sin(y)"), ("sin(2*x)", "2*sin(x)*cos(x)"), ("exp(x + y)", "exp(x)*exp(y)"),
    ("tan(x + y)", "(tan(x) + tan(y))/(1 - tan(x)*tan(y))"), ("cosh(x)**2 - sinh(x)**2", "1"),
    ("sec(x)**2", "1 + tan(x)**2"), ("ln(x*y)", "ln(x) + ln(y)"),
])
def test_identities_are_tried_with_the_simplifications_that_fit(a, b):
    assert assert_equivalent(a, b, "(x > 0) & (y > 0)") is True


@pytest.mark.parametrize("typed,read", [
    ("k_p > 0, k_i > 0", "(k_p > 0) & (k_i > 0)"), ("k_p > 0 && k_i > 0", "(k_p > 0) & (k_i > 0)"),
    ("k_p > 0 || k_i > 0", "(k_p > 0) | (k_i > 0)"), ("k_p > 0 and not k_i <= 0", "(k_p > 0) & (k_i > 0)"),
    ("ln(x)", "log(x)"), ("sec(x) + csc(x) + cot(x)", "1/cos(x) + 1/sin(x) + 1/tan(x)"),
    ("asinh(x) + acosh(x + 2) + atanh(x/9)", "asinh(x) + acosh(x + 2) + atanh(x/9)"),
    ("x \u2212 1", "x - 1"), ("2\u00d7x\u00b7y", "2*x*y"), ("\u03c0/2", "pi/2"), ("2\u03c0", "2*pi"),
    ("\u221ax + \u221a(x + 1)", "sqrt(x) + sqrt(x + 1)"), ("3\u221ax", "3*sqrt(x)"), ("x\u00b2 + x\u00b3", "x**2 + x**3"),
    ("x\u207b\u00b9", "1/x"), ("k\u2081 + k\u2082", "k1 + k2"), ("\u03c4\u00b7\u03c9", "tau*omega"),
    ("x \u2264 1 \u2227 y \u2265 0", "(x <= 1) & (y >= 0)"), ("x \u2260 1", "Ne(x, 1)"),
])
def test_text_as_students_type_it(typed, read):
    assert assert_equivalent(typed, read) is True


def test_an_answer_shows_how_it_was_read(capsys):
    code, out, _ = run(capsys, "check", "first-order/pi/eigenvalues", "--answer", "hurwitz=k_p > 0, k_i > 0", "--jobs", "1")
    # what was typed is echoed, and how it was read beside it
    assert code == 0 and "answer hurwitz = k_p > 0, k_i > 0 (read as (k_i > 0) & (k_p > 0)): RIGHT" in out
    code, out, _ = run(capsys, "check", "actuator/delay", "--answer", "gain_limit=\u03c0/(2\u00b7h)", "--jobs", "1")
    assert code == 0 and "answer gain_limit = \u03c0/(2\u00b7h) (read as pi/(2*h)): RIGHT" in out


def test_every_judge_takes_equations_and_booleans(tmp_path, capsys):
    assert answer("first-order/p/ultimate-bound", "bound", "bound = D/k_p").right
    assert answer("first-order/pi/eigenvalues", "hurwitz", "hurwitz = k_p > 0 & k_i > 0").right
    assert answer("double-integrator/position-only/eigenvalues", "eigenvalues", "[I*sqrt(k), -I*sqrt(k)]").right
    assert assert_answer("first-order/pi/eigenvalues", "hurwitz", "k_p*k_i > 0, k_p + k_i > 0", draws=2).right
    rows = tmp_path / "a.jsonl"
    rows.write_text("".join(json.dumps({"student": "ann", "claim": "first-order/pi/eigenvalues", "quantity": "hurwitz",
                                        "answer": a}) + "\n" for a in ("k_p > 0, k_i > 0", "False", "2*k_p = 0")))
    code, out, _ = run(capsys, "grade", str(rows))
    assert code == 0 and [r["verdict"] for r in csv.DictReader(io.StringIO(out))] == ["right", "wrong", "wrong"]


# --- decimals -------------------------------------------------------------------------------------------


def test_a_decimal_is_judged_at_the_figures_it_was_written_with():
    right = answer("actuator/delay", "gain_limit", "1.5708/h")
    assert right.right and "right to the 5 figures given: 1.5708 for pi/2 = 1.570796" in right.reason
    wrong = answer("actuator/delay", "gain_limit", "1.58/h")
    assert wrong.grade is cp.Grade.WRONG and "wrong in the 3rd figure: 1.58 for pi/2 = 1.5708" in wrong.reason
    third = answer("first-order/p/ultimate-bound", "bound", "0.333333333333333*3*D/k_p")
    assert third.right and "right to the 15 figures given" in third.reason
    assert answer("double-integrator/position-only/polar", "period", "6.3/sqrt(k)").right  # 2 pi = 6.283
    assert not answer("double-integrator/position-only/polar", "period", "6.2/sqrt(k)").right
    assert not answer("actuator/delay", "gain_limit", "1.5708/h**2").right  # the form is wrong, whatever the figures


def test_a_teacher_can_ask_for_exact_answers_or_a_tolerance(capsys):
    exact = answer("actuator/delay", "gain_limit", "1.5708/h", exact=True)
    assert exact.grade is cp.Grade.WRONG and "an exact answer is asked for" in exact.reason
    assert answer("actuator/delay", "gain_limit", "pi/(2*h)", exact=True).right
    assert answer("actuator/delay", "gain_limit", "1.6/h", rtol=0.05).right
    assert not answer("actuator/delay", "gain_limit", "1.6/h", rtol=0.01).right
    code, out, _ = run(capsys, "check", "actuator/delay", "--answer", "gain_limit=1.5708/h", "--exact", "--jobs", "1")
    assert code == 1 and "an exact answer is asked for" in out
    code, _, err = run(capsys, "check", "actuator/delay", "--answer", "gain_limit=1.5708/h", "--rtol", "2")
    assert code == 2 and "--rtol" in err
    with pytest.raises(ClaimFailure, match="an exact answer is asked for|not exact"):
        assert_equivalent("1.5708/h", "pi/(2*h)", exact=True)
    assert assert_equivalent("1.5708/h", "pi/(2*h)") is True


def test_grade_sets_exactness_and_tolerance_per_quantity(tmp_path, capsys):
    rows = tmp_path / "a.jsonl"
    rows.write_text("".join(json.dumps({"student": s, "claim": c, "quantity": q, "answer": a}) + "\n" for s, c, q, a in (
        ("ann", "actuator/delay", "gain_limit", "1.5708/h"), ("ann", "first-order/p/ultimate-bound", "bound", "1.0*D/k_p"),
        ("bob", "actuator/delay", "gain_limit", "3927/(2500*h)"))))
    rubric = tmp_path / "rubric.csv"
    rubric.write_text("claim,quantity,weight,exact,rtol\nactuator/delay,gain_limit,2,true,\n")
    code, out, _ = run(capsys, "grade", str(rows), "--weights", str(rubric), "--out", str(tmp_path / "r.csv"))
    results = list(csv.DictReader(open(tmp_path / "r.csv")))
    assert code == 0 and [r["verdict"] for r in results] == ["wrong", "right", "wrong"]
    assert [r["score"] for r in results] == ["0", "1.0", "0"]


# --- diagnoses ----------------------------------------------------------------------------------------


@pytest.mark.parametrize("cid,name,text,diagnosis", [
    ("first-order/p/ultimate-bound", "bound", "2*D/k_p", "twice the right value"),
    ("first-order/p/ultimate-bound", "bound", "D/(2*k_p)", "half the right value"),
    ("first-order/p/ultimate-bound", "bound", "-D/k_p", "wrong sign"),
    ("first-order/p/ultimate-bound", "bound", "k_p/D", "the reciprocal of the right value"),
    ("first-order/p/ultimate-bound", "bound", "D/k_p + 1", "off by the constant 1"),
    ("first-order/pd/ultimate-bound", "bound", "D/(k_p*(1 + k_d))", "off by the factor 1/(k_d + 1)"),
    ("sliding-mode/finite-gain", "u_bound", "c*Abs(x2)", "lacks the terms"),
    ("first-order/pi/time-varying", "amplitude", "D*omega/sqrt((k_p - omega**2)**2 + k_i**2*omega**2)", "swaps k_i and k_p"),
    ("first-order/pi/eigenvalues", "char_poly", "s**2 + k_i*s + k_p", "swaps k_i and k_p"),
    ("first-order/pi/eigenvalues", "hurwitz", "k_p > 0", "necessary but not sufficient: at "),
    ("first-order/pi/eigenvalues", "hurwitz", "k_p > 1, k_i > 0", "sufficient but not necessary: at "),
    ("first-order/pi/eigenvalues", "hurwitz", "k_p >= 0, k_i > 0", "necessary but not sufficient: at "),
    ("double-integrator/pd/eigenvalues", "eigenvalues", "[-k2, (-k2 + sqrt(k2**2 - 4*k1))/2]", "-k2 is wrong"),
    ("actuator/delay", "gain_limit", "1.58/h", "wrong in the 3rd figure"),
    ("first-order/high-gain/control-peak", "u_peak", "v_0/tau", ""),
    # a cited condition with k2 - L in a denominator: its boundary once made the diagnosis raise
    ("double-integrator/super-twisting", "condition", "k2 > L", "necessary but not sufficient: at "),
])
def test_a_wrong_answer_is_diagnosed_and_keeps_its_counterexample(cid, name, text, diagnosis):
    verdict = answer(cid, name, text)
    assert verdict.grade is cp.Grade.WRONG
    assert diagnosis in verdict.diagnosis
    assert "refuted" in verdict.reason or "failed" in verdict.reason  # the counterexample stays


def test_a_condition_is_called_necessary_or_sufficient_only_where_sympy_shows_it():
    """Points alone show only that a condition is not the right one: the popular super-twisting
    tuning holds where Levant's condition does not, and fails where it holds (at k2 just above L),
    so it is neither; a sample that finds only the first point must not call it necessary."""
    from controlproofs.answers.diagnosis import _holds, diagnose_condition

    k1, k2, L = sp.symbols("k1 k2 L", positive=True)
    levant = (k2 > L) & (k1 ** 2 >= 4 * L * (k2 + L) / (k2 - L))
    popular = (k2 > sp.Rational(11, 10) * L) & (k1 > sp.Rational(3, 2) * sp.sqrt(L))
    only_yours = {L: sp.Rational(15, 16), k1: 2, k2: sp.Rational(9, 8)}
    assert diagnose_condition(popular, levant, (), [only_yours]).startswith("not sufficient: at L=15/16")
    only_levant = {L: 1, k1: 100, k2: sp.Rational(21, 20)}
    assert diagnose_condition(popular, levant, (), [only_yours, only_levant]).startswith("neither sufficient nor")
    assert _holds(levant, {L: 1, k1: 2, k2: 1}) is None  # on k2 = L the condition has no truth value


def test_the_diagnosis_shows_in_check_grade_and_the_testing_api(tmp_path, capsys):
    code, out, _ = run(capsys, "check", "first-order/p/ultimate-bound", "--answer", "bound=2*D/k_p", "--jobs", "1")
    assert code == 1 and "diagnosis: twice the right value" in out
    code, out, _ = run(capsys, "check", "first-order/p/ultimate-bound", "--answer", "bound=2*D/k_p", "--json")
    assert "twice" in json.loads(out)["claims"][0]["answers"]["bound"]["diagnosis"]
    rows = tmp_path / "a.jsonl"
    rows.write_text(json.dumps({"student": "ann", "claim": "first-order/p/ultimate-bound", "quantity": "bound",
                                "answer": "2*D/k_p"}) + "\n")
    code, out, _ = run(capsys, "grade", str(rows))
    (row,) = list(csv.DictReader(io.StringIO(out)))
    assert row["diagnosis"].startswith("twice the right value") and row["counterexample"]
    with pytest.raises(ClaimFailure, match="diagnosis: twice the right value"):
        assert_answer("first-order/p/ultimate-bound", "bound", "2*D/k_p", draws=2)
    with pytest.raises(ClaimFailure, match="diagnosis: twice the right value"):
        assert_equivalent("2*x", "x")


# --- counterexamples a student can see -------------------------------------------------------------------


def test_check_plot_draws_the_counterexample(tmp_path, capsys):
    out_file = tmp_path / "ce.svg"
    code, _, err = run(capsys, "check", "first-order/p/ultimate-bound", "--answer", "bound=2*D/k_p", "--plot",
                       str(out_file), "--jobs", "1")
    svg = out_file.read_text()
    assert code == 1 and svg.startswith("<?xml") and "<svg" in svg and "drew first-order/p/ultimate-bound" in err
    code, _, err = run(capsys, "check", "first-order/p/closed-loop", "--answer", "v_dot=-2*k_p*v + d", "--plot",
                       str(tmp_path / "rate.svg"), "--jobs", "1")
    assert code == 1 and (tmp_path / "rate.svg").is_file()
    code, _, err = run(capsys, "check", "first-order/p/ultimate-bound", "--plot", str(tmp_path / "x.svg"))
    assert code == 2 and "give --answer" in err
    code, _, err = run(capsys, "check", "first-order/p/ultimate-bound", "--answer", "bound=D", "--plot",
                       str(tmp_path / "x.png"))
    assert code == 2 and ".svg" in err


def test_grade_figures_draws_each_wrong_row(tmp_path, capsys):
    rows = tmp_path / "a.jsonl"
    rows.write_text("".join(json.dumps({"student": "ann", "claim": "first-order/p/ultimate-bound", "quantity": "bound",
                                        "answer": a}) + "\n" for a in ("D/k_p", "2*D/k_p")))
    code, _, _ = run(capsys, "grade", str(rows), "--figures", str(tmp_path / "figs"), "--out", str(tmp_path / "r.jsonl"))
    assert code == 0 and [p.name for p in (tmp_path / "figs").iterdir()] == ["row-00002.svg"]


# --- grading a course ---------------------------------------------------------------------------------


def test_gradescope_results_with_weights(tmp_path, capsys):
    rows = tmp_path / "a.jsonl"
    rows.write_text("".join(json.dumps({"student": s, "claim": "first-order/p/ultimate-bound", "quantity": q,
                                        "answer": a}) + "\n"
                            for s, q, a in (("ann", "bound", "D/k_p"), ("ann", "lyapunov_bound", "D/k_p"),
                                            ("bob", "bound", "2*D/k_p"))))
    rubric = tmp_path / "rubric.jsonl"
    rubric.write_text(json.dumps({"claim": "first-order/p/ultimate-bound", "quantity": "bound", "weight": 3}) + "\n")
    code, _, _ = run(capsys, "grade", str(rows), "--format", "gradescope", "--out", str(tmp_path / "graded"),
                     "--weights", str(rubric))
    files = {s: f for f, s in json.loads((tmp_path / "graded" / "students.json").read_text())["files"].items()}
    ann = json.loads((tmp_path / "graded" / files["ann"]).read_text())
    graded = [t for t in ann["tests"] if t["max_score"]]  # each row's derived answer is a test of no points
    assert code == 0 and ann["score"] == 3 and [t["max_score"] for t in graded] == [3, 1]
    assert graded[1]["score"] == 0 and "Wrong." in graded[1]["output"]
    assert json.loads((tmp_path / "graded" / files["bob"]).read_text())["score"] == 0
    code, _, err = run(capsys, "grade", str(rows), "--format", "gradescope", "--out", str(tmp_path / "one.json"))
    assert code == 2 and "one student's" in err
    code, _, err = run(capsys, "grade", str(rows), "--weights", str(tmp_path / "missing.csv"))
    assert code == 2


@pytest.mark.parametrize("text,message", [
    ("claim,quantity,weight\nfirst-order/p/ultimate-bound,bound,heavy\n", "weight 'heavy' is not a number"),
    ("claim,quantity,weight,exact\nfirst-order/p/ultimate-bound,bound,1,maybe\n", "exact 'maybe' is not true or false"),
    ("claim,quantity,rtol\nfirst-order/p/ultimate-bound,bound,3\n", "rtol '3' must lie between 0 and 1"),
    ("quantity,weight\nbound,1\n", "the header lacks claim"),
])
def test_a_bad_rubric_is_refused_naming_the_value(tmp_path, capsys, text, message):
    rubric = tmp_path / "rubric.csv"
    rubric.write_text(text)
    rows = tmp_path / "a.jsonl"
    rows.write_text(json.dumps({"student": "ann", "claim": "first-order/p/ultimate-bound", "quantity": "bound",
                                "answer": "D/k_p"}) + "\n")
    code, _, err = run(capsys, "grade", str(rows), "--weights", str(rubric))
    assert code == 2 and message in err


# --- soundness: new forms, right and wrong ----------------------------------------------------------------


@pytest.mark.parametrize("cid,name,text", RIGHT[::3], ids=[f"{c}:{n}:{t}" for c, n, t in RIGHT[::3]])
def test_right_answers_in_new_forms_are_right(cid, name, text):
    verdict = answer(cid, name, text, draws=1)
    assert verdict.right, verdict.reason


@pytest.mark.parametrize("cid,name,text", WRONG[::3], ids=[f"{c}:{n}:{t}" for c, n, t in WRONG[::3]])
def test_wrong_answers_in_new_forms_are_wrong(cid, name, text):
    verdict = answer(cid, name, text, draws=1)
    assert verdict.grade is cp.Grade.WRONG, verdict.reason


def test_a_mistake_made_by_hand_is_named_and_one_of_thousands_of_terms_is_not_looked_for():
    from controlproofs.answers.diagnosis import LARGE, _larger_than, diagnosis_of_expression

    x, y = sp.symbols("x y", real=True)
    assert diagnosis_of_expression(sp.expand((x + 1) ** 5) + 1, (x + 1) ** 5).kind == "constant"
    huge = sp.expand((x + y + 1) ** 40)
    assert _larger_than(huge, LARGE) and not _larger_than((x + y + 1) ** 40, LARGE)
    assert diagnosis_of_expression(huge + 1, (x + y + 1) ** 40) is None
