"""What a student is shown: counterexamples that are, evidence in words, diagnoses of reciprocals and
powers, the instructor's feedback policy, the notes' notation, a judge within its budgets, and
equivalences an answer checker decides."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest
import sympy as sp

import controlproofs as cp
from controlproofs import cli, mathtext, testing
from controlproofs import policy as feedback
from controlproofs.answers import judge as judge_module
from controlproofs.answers.counterexample import first_separating, separates
from controlproofs.errors import ExpressionError
from controlproofs.expressions import parse_expression
from controlproofs.portraits import counterexample as portrait_counterexample
from controlproofs.testing import ClaimFailure, assert_answer, assert_equivalent

sys.path.insert(0, str(Path(__file__).resolve().parent))
from answer_forms import SEEN  # noqa: E402

PI = "first-order/pi/eigenvalues"


def run(capsys, *argv):
    code = cli.main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def answer(cid, name, text, **kw):
    return cp.check_answer(cp.get_claim(cid), name, text, draws=2, **kw)


# --- 1. a counterexample is a point where the answer and the derived value disagree -------------------


def test_the_boundary_counterexample_separates_in_text_json_and_the_figure(capsys):
    code, out, _ = run(capsys, "check", PI, "--answer", "hurwitz=k_p >= 0 and k_i >= 0", "--json", "--jobs", "1")
    a = json.loads(out)["claims"][0]["answers"]["hurwitz"]
    assert code == 1 and a["verdict"] == "wrong"
    # the symbolic point comes first, and both values there are shown: yours holds, the derived does not
    assert a["counterexample_detail"]["source"] == "symbolic"
    assert a["counterexample_detail"]["exact"] == {"k_i": "0", "k_p": "9/16"}
    assert a["counterexample_detail"]["answer"] is True and a["counterexample_detail"]["derived"] is False
    assert a["counterexample"] == {"k_i": 0.0, "k_p": 0.5625}
    # the numeric failure names the boundary point where the eigenvalues disagree, not the draw
    worst = a["reason"].split("worst at ", 1)[1].split(":", 1)[0]
    assert "k_p=0," in worst or worst.endswith("k_p=0") or "k_i=0" in worst
    claim = cp.get_claim(PI)
    verdict = answer(PI, "hurwitz", "k_p >= 0 and k_i >= 0")
    for point, _ in verdict.numeric.failures:
        k_p, k_i = point["k_p"], point["k_i"]
        holds, right = k_p >= 0 and k_i >= 0, k_p > 0 and k_i > 0
        assert holds != right, f"a numeric failure at {point} where the answer and the truth agree"
    plot = portrait_counterexample(claim, claim.quantity("hurwitz"), verdict.answer,
                                       verdict.counterexample.floats(),
                                       truths=(verdict.counterexample.answer, verdict.counterexample.derived))
    assert plot.title.endswith("your answer says True, the derived one False")


@pytest.mark.parametrize("item", [i for i in SEEN if i[3] == "wrong"], ids=lambda i: f"{i[1]}={i[2]}")
def test_every_wrong_answer_shows_only_a_point_that_separates(item):
    cid, name, text, _, _ = item
    verdict = answer(cid, name, text)
    assert verdict.grade is cp.Grade.WRONG
    c = verdict.counterexample
    if c is not None:
        assert separates(verdict.answer, verdict.derived, c.values) is not None


def test_a_point_where_the_two_agree_is_never_a_counterexample():
    k_p, k_i = sp.symbols("k_p k_i", real=True)
    wrong, right = (k_p >= 0) & (k_i >= 0), (k_p > 0) & (k_i > 0)
    agreeing = [({"k_p": -1.534, "k_i": 1.018}, "numeric", ""), ({"k_p": 2, "k_i": 3}, "numeric", "")]
    assert first_separating(wrong, right, agreeing) is None
    found = first_separating(wrong, right, agreeing + [({"k_p": 0, "k_i": 1}, "numeric", "")])
    assert found.values == {"k_i": 1, "k_p": 0} and (found.answer, found.derived) == (True, False)
    D, k = sp.symbols("D k", positive=True)
    assert first_separating(2 * D / k, D / k, [({"D": 0, "k": 1}, "symbolic", "")]) is None  # both 0 there
    assert first_separating(2 * D / k, D / k, [({"D": 1, "k": 2}, "symbolic", "")]).answer == pytest.approx(1)


def test_a_figure_at_a_point_that_does_not_separate_claims_no_difference():
    from controlproofs.counterexamples import counterexample_svg  # noqa: F401 - the drawing path

    claim = cp.get_claim(PI)
    q = claim.quantity("hurwitz")
    k_p, k_i = q.derived.free_symbols
    plot = portrait_counterexample(claim, q, sp.And(k_p >= 0, k_i >= 0), {"k_p": 1.5, "k_i": 1.0}, truths=None)
    assert "agree" in plot.title and "says" not in plot.title


def test_a_condition_s_evidence_reads_as_what_it_is(capsys):
    code, out, _ = run(capsys, "check", PI, "--answer", "hurwitz=k_p > 0 & k_i > 0", "--jobs", "1")
    out = " ".join(out.split())
    assert code == 0 and "agrees with the eigenvalues at 200 of 200 draws, and on the boundaries" in out
    assert "tolerance 0" not in out
    code, out, _ = run(capsys, "check", PI, "--json", "--jobs", "1")
    hurwitz = [q for q in json.loads(out)["claims"][0]["details"] if q["name"] == "hurwitz"][0]
    assert hurwitz["summary"].startswith("agrees with the eigenvalues at 200 of 200 draws")
    from controlproofs.writers.common import quantity_check

    assert quantity_check({"symbolic": "proved", "numeric": "passed", "tolerance": 0.0,
                           "summary": hurwitz["summary"]}) == f"proved; {hurwitz['summary']}"


def test_a_disagreement_is_counted_in_words():
    wrong = answer(PI, "hurwitz", "k_p > 0 & k_i > 1")
    assert "disagrees with the eigenvalues at" in wrong.reason and "tolerance 0" not in wrong.reason


# --- diagnoses: reciprocals and powers named, factors simplified, what was typed echoed -------------------


def test_a_reciprocal_is_named_as_one():
    v = answer("double-integrator/twisting/zero-crossings", "q", "sqrt(k1 + k2)/sqrt(k1 - k2)")
    assert v.hint.kind == "reciprocal" and v.diagnosis.startswith("the reciprocal of the right value")
    assert "(k1 + k2)*sqrt(1/(k1 - k2))" not in v.diagnosis


def test_a_wrong_power_is_named_and_the_factor_simplified():
    v = answer("actuator/delay", "gain_limit", "1.5708/h**2")
    assert v.hint.kind == "power" and "the power of h is wrong" in v.diagnosis
    assert "19280" not in v.diagnosis and "6137" not in v.diagnosis
    v = answer("first-order/p/ultimate-bound", "bound", "D/k_p**2")
    assert v.hint.kind == "power"


def test_the_given_line_echoes_what_was_typed(capsys):
    with pytest.raises(ClaimFailure) as failure:
        assert_answer("first-order/pd/ultimate-bound", "bound", "D/(k_p*(1 + k_d))", draws=2)
    assert "given:              bound = D/(k_p*(1 + k_d))" in str(failure.value)
    code, out, _ = run(capsys, "check", "first-order/pd/ultimate-bound", "--answer", "bound=D/(k_p (1 + k_d))",
                       "--jobs", "1")
    assert "answer bound = D/(k_p (1 + k_d)) (read as D/(k_p*(k_d + 1))): WRONG" in out


# --- student text is mathematics -------------------------------------------------------------------------


def test_feedback_is_mathematics_not_python():
    k_p, k1, k2, D = sp.symbols("k_p k1 k2 D", positive=True)
    assert mathtext.text(k_p**2 + 1) == "k_p² + 1"
    assert mathtext.text(sp.sqrt(k1 - k2) / sp.sqrt(k1 + k2)) == "√(k₁ − k₂)/√(k₁ + k₂)"
    assert mathtext.html(k_p**2) == "k<sub>p</sub><sup>2</sup>"
    assert mathtext.text(sp.Symbol("x", real=True) >= 0) == "x ≥ 0"
    for cid, name, text in (("first-order/pd/ultimate-bound", "bound", "k_p**2*D"), (PI, "hurwitz", "k_p >= 0, k_i >= 0"),
                            ("double-integrator/position-only/eigenvalues", "eigenvalues", "[k, -k]")):
        shown = feedback.feedback_text(answer(cid, name, text), feedback.Policy(feedback.Level.ANSWER), echo=False)
        assert "**" not in shown and "sqrt(" not in shown and ">=" not in shown and "*" not in shown, shown
    html = feedback.feedback_text(answer(PI, "hurwitz", "k_p >= 0 & k_i >= 0"), fmt="html")
    assert "&gt;=" in html and "<code>" in html and "<sub>p</sub>" in html  # typed text escaped, maths as HTML


# --- 2. the instructor decides what a student sees ------------------------------------------------------


@pytest.fixture(scope="module")
def bound_answer():
    return cp.check_answer(cp.get_claim("first-order/p/constant-disturbance"), "v_inf", "k_p**2*d/k_p", draws=2)


def test_each_level_shows_what_the_one_before_does_and_more(bound_answer):
    shown = {level: feedback.feedback_lines(bound_answer, feedback.Policy(level)) for level in feedback.Level}
    assert shown[feedback.Level.VERDICT] == ["v_inf = k_p**2*d/k_p: Wrong."]
    for lower, higher in zip(list(feedback.Level), list(feedback.Level)[1:]):
        assert shown[higher][:len(shown[lower])] == shown[lower] and len(shown[higher]) > len(shown[lower])
    assert any(line.startswith("What is wrong:") for line in shown[feedback.Level.DIAGNOSIS])
    assert any(line.startswith("At ") for line in shown[feedback.Level.COUNTEREXAMPLE])
    assert shown[feedback.Level.ANSWER][-1] == "The derived answer: v_inf = d/k_p."


def test_the_default_never_reveals_the_derived_answer(bound_answer):
    text = feedback.feedback_text(bound_answer)
    assert "d/k_p" not in text.replace("k_p**2*d/k_p", "") and "derived answer" not in text
    assert "k_p² times" not in text and "(it is" not in text


def _class(tmp_path, rows):
    path = tmp_path / "class.jsonl"
    path.write_text("".join(json.dumps(dict(zip(("student", "claim", "quantity", "answer"), r))) + "\n" for r in rows))
    return path


def test_gradescope_shows_by_default_no_solution_and_the_answer_hidden(tmp_path, capsys):
    rows = _class(tmp_path, [("ann", "first-order/p/constant-disturbance", "v_inf", "k_p**2*d/k_p")])
    code, _, _ = run(capsys, "grade", str(rows), "--format", "gradescope", "--out", str(tmp_path / "r.json"))
    tests = json.loads((tmp_path / "r.json").read_text())["tests"]
    visible = [t for t in tests if t["visibility"] == "visible"]
    assert code == 0 and len(visible) == 1 and visible[0]["output_format"] == "html"
    assert "d/k<sub>p</sub>" not in visible[0]["output"].replace("k_p**2*d/k_p", "")
    assert "refuted" not in visible[0]["output"] and "times" not in visible[0]["output"]
    hidden = [t for t in tests if t["visibility"] == "hidden"]
    assert len(hidden) == 1 and hidden[0]["max_score"] == 0 and "d/k<sub>p</sub>" in hidden[0]["output"]


def test_the_policy_is_set_per_run_and_per_quantity(tmp_path, capsys):
    rows = _class(tmp_path, [("ann", "first-order/p/constant-disturbance", "v_inf", "2*d/k_p"),
                             ("ann", "first-order/p/ultimate-bound", "bound", "2*D/k_p")])
    rubric = tmp_path / "rubric.csv"
    rubric.write_text("claim,quantity,feedback,answer_visibility\nfirst-order/p/ultimate-bound,bound,verdict,"
                      "after_due_date\n")
    code, _, _ = run(capsys, "grade", str(rows), "--format", "gradescope", "--out", str(tmp_path / "r.json"),
                     "--weights", str(rubric), "--feedback", "answer", "--visibility", "after_published")
    tests = json.loads((tmp_path / "r.json").read_text())["tests"]
    v_inf, v_ans, bound, b_ans = tests
    assert code == 0 and v_inf["visibility"] == "after_published" and "The derived answer" in v_inf["output"]
    assert bound["output"] == "<code>bound = 2*D/k_p</code>: Wrong." and b_ans["visibility"] == "after_due_date"
    assert v_ans["visibility"] == "hidden"


@pytest.mark.parametrize("argv,message", [
    (["--feedback", "all"], "--feedback 'all': one of verdict, diagnosis, counterexample, answer"),
    (["--visibility", "soon"], "visibility 'soon' is not one of visible, hidden, after_due_date, after_published"),
    (["--answer-visibility", "never"], "answer visibility 'never' is not one of"),
])
def test_a_policy_that_is_not_one_is_refused(tmp_path, capsys, argv, message):
    rows = _class(tmp_path, [("ann", "first-order/p/ultimate-bound", "bound", "D/k_p")])
    code, out, err = run(capsys, "grade", str(rows), *argv)
    assert code == 2 and out == "" and message in err


def test_the_testing_api_follows_the_policy(monkeypatch):
    monkeypatch.setattr(testing.assertions, "FEEDBACK", [None])  # what a student's run gets: the default
    with pytest.raises(ClaimFailure) as failure:
        assert_answer("first-order/pd/ultimate-bound", "bound", "D/(k_p*(1 + k_d))", draws=2)
    text = str(failure.value)
    assert "WRONG" in text and "At D = " in text and "expected" not in text and "D/k_p" not in text
    with pytest.raises(ClaimFailure) as failure:
        assert_answer("first-order/pd/ultimate-bound", "bound", "D/(k_p*(1 + k_d))", draws=2, feedback="verdict")
    assert str(failure.value) == "first-order/pd/ultimate-bound: the answer bound = D/(k_p*(1 + k_d)) is WRONG"
    monkeypatch.setenv("CONTROLPROOFS_FEEDBACK", "answer")
    with pytest.raises(ClaimFailure, match=r"expected \(derived\): bound = D/k_p"):
        assert_answer("first-order/pd/ultimate-bound", "bound", "D/(k_p*(1 + k_d))", draws=2)
    monkeypatch.delenv("CONTROLPROOFS_FEEDBACK")
    with pytest.raises(ClaimFailure) as failure:
        assert_equivalent("2*x + 1", "2*x")
    assert "the expected value" in str(failure.value) and "2*x differ" not in str(failure.value)


def test_the_plugin_option_sets_the_run_s_level(monkeypatch):
    from controlproofs import pytest_plugin

    class Config:
        def __init__(self, level):
            self.options = {"claims_seed": 0, "claims_draws": 5, "claims_feedback": level, "claims_dir": []}

        def addinivalue_line(self, *args):
            pass

        def getoption(self, name):
            return self.options[name]

    monkeypatch.setattr(testing.assertions, "FEEDBACK", [None])
    pytest_plugin.pytest_configure(Config("diagnosis"))
    assert testing.feedback_level() is feedback.Level.DIAGNOSIS
    with pytest.raises(pytest.UsageError, match="--claims-feedback 'lots'"):
        pytest_plugin.pytest_configure(Config("lots"))


# --- 3. the notes' notation -------------------------------------------------------------------------------


def test_the_notes_notation_is_read_and_said(capsys):
    assert_answer("double-integrator/twisting/zero-crossings", "q", "sqrt(k_1 - k_2)/sqrt(k_1 + k_2)", draws=2)
    code, out, _ = run(capsys, "check", "double-integrator/velocity-only/limit", "--answer",
                       "x1_inf=x_{1,0} + x_{2,0}/k", "--json", "--jobs", "1")
    a = json.loads(out)["claims"][0]["answers"]["x1_inf"]
    assert code == 0 and a["verdict"] == "right" and a["readings"] == ["x_{1,0} as x1_0", "x_{2,0} as x2_0"]
    line = feedback.feedback_text(answer("double-integrator/twisting/zero-crossings", "q", "sqrt(k_1 - k_2)/sqrt(k_1 + k_2)"))
    assert "(Read k_1 as k1.)" in line


@pytest.mark.parametrize("text,read", [
    ("π/(2h)", "pi/(2*h)"), ("=D/k_p", "D/k_p"), ("2 k_p", "2*k_p"), ("k_p v", "k_p*v"), ("2h", "2*h"),
    ("k_p(1 + k_d)", "k_p*(k_d + 1)"), ("(1 + k_p)(1 + k_d)", "(k_d + 1)*(k_p + 1)"), ("2 sqrt(h)", "2*sqrt(h)"),
    ("|v| + 1", "Abs(v) + 1"), ("k_{p} h", "h*k_p"),
])
def test_implicit_products_and_typed_forms(text, read):
    k_p, k_d, h, v, D = sp.symbols("k_p k_d h v D", real=True)
    names = {"k_p": k_p, "k_d": k_d, "h": h, "v": v, "D": D}
    assert parse_expression(text, names) == parse_expression(read, names)


def test_a_name_that_could_be_two_symbols_is_not_guessed():
    a, b = sp.Symbol("k1_0"), sp.Symbol("k_10")
    with pytest.raises(ExpressionError, match="unknown name 'k_1_0'"):
        parse_expression("k_1_0", {"k1_0": a, "k_10": b})


@pytest.mark.parametrize("text,message", [
    ("D/(k_p", "cannot read 'D/(k_p': unclosed bracket: the '(' at character 3 is never closed"),
    ("D/k_p)", "the ')' at character 6 closes no bracket"),
    ("D/(k_p]", "the ']' at character 7 does not match the '(' at character 3"),
    ("D/k_p +", "it ends with '+', where more is needed"),
    ("=", "empty expression"),
])
def test_a_parse_error_is_one_line_in_our_words_with_the_place(text, message, capsys):
    code, out, err = run(capsys, "check", "first-order/p/ultimate-bound", "--answer", f"bound={text}")
    assert code == 2 and out == "" and message in err and len(err.strip().splitlines()) == 1
    assert "Perhaps you forgot" not in err and "invalid syntax" not in err


# --- 4. the judge answers within its limit, whatever the answer ---------------------------------------------


def _slow(*args, **kwargs):
    """Work that computes past any limit (the limits count CPU time: work that only waited would
    be stopped by the clock's backstop, at ten times the limit)."""
    while True:
        pass


def test_a_diagnosis_that_runs_out_leaves_the_verdict(monkeypatch):
    from controlproofs import limits

    monkeypatch.setattr(limits, "DIAGNOSIS_SECONDS", 0.5)
    monkeypatch.setattr(judge_module, "_diagnosis", _slow)
    verdict = answer("first-order/p/ultimate-bound", "bound", "2*D/k_p")
    assert verdict.grade is cp.Grade.WRONG and verdict.diagnosis == "" and verdict.counterexample is not None


def test_simulations_that_run_out_say_so_and_leave_the_symbolic_verdict(monkeypatch):
    from controlproofs import limits

    monkeypatch.setattr(limits, "NUMERIC_SECONDS", 0.5)
    monkeypatch.setattr(judge_module, "_run_numeric", _slow)
    wrong = answer("first-order/p/ultimate-bound", "bound", "2*D/k_p")
    assert wrong.grade is cp.Grade.WRONG and wrong.numeric.status is cp.Numeric.UNFINISHED
    assert "numerically unfinished (the simulations did not finish within 0.5 s)" in wrong.reason
    right = answer("first-order/p/ultimate-bound", "bound", "D/k_p")
    assert right.grade is cp.Grade.UNPROVED  # a proof the simulation did not confirm is not yet right


def test_polynomial_identities_are_decided_and_messages_bounded():
    x, y, z = sp.symbols("x y z", real=True)
    with pytest.raises(ClaimFailure, match="differ"):
        assert_equivalent("14336000000*x^13", "512*(2*x+5)^7*(5*x-1)^5*(70*x+67)")
    assert assert_equivalent(sp.expand((x + y + z + 1) ** 30), (x + y + z + 1) ** 30) is True
    with pytest.raises(ClaimFailure) as failure:
        assert_equivalent(sp.expand((x + y + z + 1) ** 30) + 1, (x + y + z + 1) ** 30)
    assert "differ" in str(failure.value) and len(str(failure.value)) < 1500


@pytest.mark.parametrize("text,message", [
    ("bound=-[1, 2]", "a sign '-' takes an expression, not a list"),
    ("bound=-(k_p > 1)", "a sign '-' takes an expression, not a condition"),
    ("bound=" + "+".join(["k_p"] * 10_000), "longer than 1000 characters"),
])
def test_regressions_are_bad_input(text, message, capsys):
    code, out, err = run(capsys, "check", "first-order/p/ultimate-bound", "--answer", text)
    assert code == 2 and message in err


def test_a_huge_periodic_argument_gets_an_answer():
    verdict = answer("first-order/p/ultimate-bound", "bound", "D/k_p + sin(exp(exp(30*k_p)))")
    assert verdict.grade in (cp.Grade.WRONG, cp.Grade.UNPROVED)
    with pytest.raises(ExpressionError, match="longer than 1000"):
        assert_equivalent("+".join(["x"] * 10_000), "10000*x")


@pytest.mark.parametrize("a,b", [
    ("a*(2+I) = b", "a = b*(2-I)/5"), ("(1+I)*(x+y) = 0", "y = -x"), ("|x| = |y|", "x = y | x = -y"),
    ("atan(1/2)", "pi/2 - atan(2)"), ("asinh(x)", "log(x + sqrt(x^2 + 1))"), ("oo", "oo"),
    ("x = 1 | x = 2", "(x - 1)*(x - 2) = 0"), ("acot(3)", "atan(1/3)"), ("atan(1) + atan(2)", "pi - atan(3)"),
])
def test_equations_and_identities_a_checker_decides(a, b):
    assert assert_equivalent(a, b) is True


@pytest.mark.parametrize("a,b", [
    ("|x| = |y|", "x = y"), ("atan(1/2)", "pi/2 - atan(3)"), ("(1+I)*(x+y) = 0", "y = x"), ("oo", "-oo"),
    ("atan(2)", "atan(2) + pi"),
])
def test_their_false_twins_are_refused(a, b):
    with pytest.raises(ClaimFailure):
        assert_equivalent(a, b)


def test_decimals_in_conditions_and_root_lists_are_read_at_their_figures():
    bound = "(K > 0) & (K**6 - 10*K**5 - 15*K - 20 < 0)"  # its bound is a root of degree 6, 10.00169881...
    assert assert_equivalent("0 < K < 10.0017", bound) is True
    assert assert_equivalent("0 < K < 10.00169881", bound) is True
    with pytest.raises(ClaimFailure, match="wrong in the 4th figure"):
        assert_equivalent("0 < K < 10.02", bound)
    with pytest.raises(ClaimFailure, match="an exact answer is asked for"):
        assert_equivalent("0 < K < 10.0017", bound, exact=True)
    roots = "[-1/2 + sqrt(3)*I/2, -1/2 - sqrt(3)*I/2]"
    assert assert_equivalent("[-0.5 + 0.866*I, -0.5 - 0.866*I]", roots) is True
    with pytest.raises(ClaimFailure):
        assert_equivalent("[-0.5 + 0.876*I, -0.5 - 0.866*I]", roots)


def test_a_decimal_hurwitz_bound_of_a_claim_is_read_at_its_figures():
    right = answer("actuator/bandwidth-double-integrator", "hurwitz", "k_d > T_a*k_p*1.0")
    assert right.grade is cp.Grade.RIGHT


def test_a_list_of_conditions_is_refused_not_a_crash():
    with pytest.raises(ExpressionError, match="a list of expressions"):
        assert_equivalent("[1, x > 2]", "[1, 2 < x]")


def test_the_feedback_api_names_a_wrong_argument(bound_answer):
    assert feedback.feedback_text(bound_answer, "verdict") == "v_inf = k_p**2*d/k_p: Wrong."
    assert feedback.feedback_text(bound_answer, feedback.Level.VERDICT) == "v_inf = k_p**2*d/k_p: Wrong."
    with pytest.raises(TypeError, match="policy: a Policy, a Level or a level's name"):
        feedback.feedback_text(bound_answer, 3)
    with pytest.raises(TypeError, match="verdict: an AnswerVerdict"):
        feedback.feedback_text("v_inf = 1")
    with pytest.raises(ValueError, match="fmt: 'text' or 'html'"):
        feedback.feedback_text(bound_answer, fmt="pdf")
