"""The command line: outputs, exit statuses and every kind of bad input."""

import csv
import io
import json
import math

import pytest
import sympy as sp

from controlproofs.cli import main
from interpreters import python


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_list(capsys):
    code, out, _ = run(capsys, "list")
    assert code == 0 and "first-order/pd/ultimate-bound" in out
    code, out, _ = run(capsys, "list", "--json")
    ids = [c["id"] for c in json.loads(out)]
    assert "first-order/feedforward" in ids


def test_derive_json_schema(capsys):
    code, out, _ = run(capsys, "derive", "first-order/pd/ultimate-bound", "--format", "json")
    data = json.loads(out)
    assert code == 0 and data["id"] == "first-order/pd/ultimate-bound"
    assert all(set(s) >= {"text", "latex"} for s in data["steps"])
    assert sp.sympify(data["quantities"]["bound"]) == sp.sympify("D/k_p")
    assert [a["holds"] for a in data["audit"]] == [False, True, True]


@pytest.mark.parametrize("fmt,needle", [("text", "Quantities:"), ("latex", r"\begin{enumerate}")])
def test_derive_formats(capsys, fmt, needle):
    code, out, _ = run(capsys, "derive", "first-order/pd/closed-loop", "--format", fmt)
    assert code == 0 and needle in out


def test_check_json_schema(capsys):
    code, out, _ = run(capsys, "check", "first-order/p", "--json", "--draws", "2", "--seed", "3")
    report = json.loads(out)
    assert code == 0 and report["summary"] == {"passed": 3, "symbolic_only": 0, "failed": 0, "answers": {"right": 0, "wrong": 0, "unproved": 0}, "reused": 0}
    claim = report["claims"][0]
    assert set(claim) >= {"id", "statement", "quantities", "symbolic", "numeric", "answers", "passed"}
    assert set(claim["numeric"]) == {"status", "max_error", "tolerance", "draws", "seed", "summary"}
    assert claim["numeric"]["seed"] == 3 and claim["numeric"]["draws"] == 2
    assert claim["symbolic"] == "proved" and claim["numeric"]["status"] == "passed"


def test_wrong_answer_exits_1_and_says_why(capsys):
    code, out, _ = run(capsys, "check", "first-order/p/ultimate-bound", "--answer", "bound=D/(2*k_p)")
    assert code == 1
    assert "WRONG" in out and "refuted" in out and "candidate" in out


def test_right_answer_exits_0(capsys):
    code, out, _ = run(capsys, "check", "first-order/p/ultimate-bound", "--answer", "bound=D/k_p")
    assert code == 0 and "RIGHT" in out


def test_answer_json(capsys):
    code, out, _ = run(capsys, "check", "first-order/p/ultimate-bound", "--answer", "bound=2*D/k_p", "--json")
    answer = json.loads(out)["claims"][0]["answers"]["bound"]
    assert code == 1 and answer["verdict"] == "wrong" and answer["given"] == "2*D/k_p"


def test_check_with_fixed_parameter(capsys):
    code, out, _ = run(capsys, "check", "first-order/pd/ultimate-bound", "--param", "k_d=2", "--json", "--jobs", "1")
    assert code == 0
    assert json.loads(out)["claims"][0]["details"][0]["worst_parameters"]["k_d"] == 2.0


def test_a_parameter_may_be_a_ratio_as_written(capsys):
    """``--param k_d=3/2`` is the number 1.5, as ``--param k_d=1.5`` is (and ``--x0`` alike)."""
    code, out, _ = run(capsys, "check", "first-order/pd/ultimate-bound", "--param", "k_d=3/2", "--json", "--jobs", "1")
    assert code == 0 and json.loads(out)["claims"][0]["details"][0]["worst_parameters"]["k_d"] == 1.5
    runs = [run(capsys, "simulate", "first-order/p", "--param", f"k_p={k}", "--x0", f"v={v}", "--samples", "5")
            for k, v in (("3/2", "-1/4"), ("1.5", "-0.25"))]
    assert runs[0][0] == 0 and runs[0][1] == runs[1][1]


def test_check_in_parallel_keeps_order(capsys):
    code, out, _ = run(capsys, "check", "first-order/pi", "first-order/p", "--json", "--jobs", "2", "--draws", "1")
    ids = [c["id"] for c in json.loads(out)["claims"]]
    assert code == 0 and ids[0].startswith("first-order/pi/") and ids[-1].startswith("first-order/p/")


def test_simulate_p_loop_against_closed_form(capsys):
    code, out, _ = run(capsys, "simulate", "first-order/p", "--param", "k_p=2", "--disturbance", "0.5",
                       "--x0", "v=1", "--t-end", "3", "--samples", "31")
    assert code == 0
    rows = list(csv.DictReader(io.StringIO(out)))
    assert list(rows[0]) == ["t", "v", "u_fb"] and len(rows) == 31
    for row in rows:
        t = float(row["t"])
        exact = math.exp(-2 * t) + 0.25 * (1 - math.exp(-2 * t))
        assert abs(float(row["v"]) - exact) < 1e-8
        assert abs(float(row["u_fb"]) + 2 * exact) < 2e-8  # the control along the run: -k_p v


def test_simulate_with_a_disturbance_expression(capsys):
    code, out, _ = run(capsys, "simulate", "first-order/pid/closed-loop", "--disturbance", "D*sin(omega*t)",
                       "--param", "D=1", "--param", "omega=2", "--samples", "5")
    assert code == 0 and out.splitlines()[0] == "t,v,z,u_fb"


def test_simulate_twisting_ends_at_the_origin_at_the_derived_time(capsys):
    code, out, _ = run(capsys, "simulate", "double-integrator/twisting/finite-time", "--param", "k1=3", "--param",
                       "k2=1", "--x0", "x1=0", "--x0", "x2=1", "--samples", "1001")
    rows = [(float(r["t"]), float(r["x1"]), float(r["x2"])) for r in csv.DictReader(io.StringIO(out))]
    q = math.sqrt(2 / 4)
    T = (1 / 4 + q / 2) / (1 - q)
    assert code == 0 and rows[-1][0] == 10.0
    assert all(x == 0 and y == 0 for t, x, y in rows if t > T + 1e-6)
    assert max(abs(x) + abs(y) for t, x, y in rows if t < T - 0.05) > 1e-4


def test_figures_command(capsys, tmp_path, close_figures):
    code, out, _ = run(capsys, "figures", "double-integrator/relay", "--out", str(tmp_path))
    assert code == 0 and out.count("\n") == 2
    assert (tmp_path / "double-integrator--relay.svg").exists()


BAD = [
    (["check", "first-order/px"], "unknown claim id 'first-order/px'; did you mean"),
    (["derive", "nothing/here"], "unknown claim id"),
    (["check", "first-order/p", "--param", "k_p=abc"], "'abc' is not a number"),
    (["check", "first-order/p", "--param", "k_p=1/0"], "'1/0' is not a number"),
    (["check", "first-order/p", "--param", "k_p=3/2/1"], "'3/2/1' is not a number"),
    (["check", "first-order/p", "--param", "k_p=nan"], "not a finite number"),
    (["check", "first-order/p", "--param", "k_p"], "expected NAME=VALUE"),
    (["check", "first-order/p", "--param", "k_x=1"], "no selected claim has a parameter 'k_x'"),
    (["check", "first-order/high-gain", "--param", "tau=0"], "tau must be positive"),
    (["check", "first-order/high-gain", "--param", "tau=-1"], "tau must be positive"),
    (["check", "first-order/pd/closed-loop", "--param", "k_d=-1"], "needs k_d != -1"),
    (["check", "first-order/pd/ultimate-bound", "--param", "k_d=-1"], "needs k_d > -1"),
    (["check", "first-order/pd/ultimate-bound", "--param", "k_d=-3"], "needs k_d > -1"),
    (["check", "first-order/p/ultimate-bound", "--answer", "bound=D/("], "unclosed bracket"),
    (["check", "first-order/p/ultimate-bound", "--answer", "bound=__import__('os')"], "not an allowed function"),
    (["check", "first-order/p/ultimate-bound", "--answer", "bound=D.real"], "Attribute is not allowed"),
    (["check", "first-order/p/ultimate-bound", "--answer", "bound=D/K"], "unknown name 'K'"),
    (["check", "first-order/p/ultimate-bound", "--answer", "bond=D/k_p"], "no selected claim has a quantity 'bond'"),
    (["check", "--draws", "0"], "--draws 0"),
    (["check", "--seed", "x"], "invalid int value"),
    (["simulate", "first-order/p", "--disturbance", "open('f')"], "not an allowed function"),
    (["simulate", "first-order/p", "--disturbance", "q*t"], "unknown name 'q'"),
    (["simulate", "first-order/p", "--x0", "w=1"], "not a state"),
    (["simulate", "first-order/p", "--param", "k_q=1"], "nor the disturbance has a parameter 'k_q'"),
    (["simulate", "first-order/p", "--disturbance", "D*sin(t)"], "unknown name 'D'"),
    (["simulate", "first-order/high-gain", "--param", "tau=0"], "tau must be positive"),
    (["simulate", "first-order/p", "--t-end", "-1"], "--t-end"),
    (["simulate", "first-order/p", "--samples", "1"], "--samples"),
    (["figures", "nothing/here"], "no figure matches"),
    (["frobnicate"], "invalid choice"),
    ([], "required"),
]


@pytest.mark.parametrize("argv,message", BAD)
def test_bad_input_is_one_line_and_exit_2(capsys, argv, message):
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert out == ""
    assert err.count("\n") == 1 and err.startswith("controlproofs: error: ")
    assert message in err


def test_console_script_bad_input_has_no_traceback():
    proc = python("-m", "controlproofs.cli", "check", "first-order/pd/closed-loop", "--param", "k_d=-1")
    assert proc.returncode == 2 and "Traceback" not in proc.stderr and proc.stdout == ""
