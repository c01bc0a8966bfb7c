"""Wrong answers are WRONG with their reason (never a crash, never refused as bad input), a
parameter the simulation does not use is refused, and every simulator stops a divergent run
the same way."""

from __future__ import annotations

import pytest
import sympy as sp

import controlproofs as cp
from controlproofs.cli import main
from controlproofs.errors import InputError


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("answer", ["v_reduced=tau*d", "v_reduced=d", "v_reduced=tau*D*cos(omega*t)",
                                    "v_reduced=d*sin(t)", "v_reduced=v", "v_reduced=exp(-t/tau)"])
def test_a_wrong_reduced_solution_is_wrong_with_its_reason(capsys, answer):
    code, out, err = run(capsys, "check", "first-order/high-gain/order-reduction", "--answer", answer, "--jobs", "1")
    assert code == 1 and "WRONG" in out and "refuted" in out and "Traceback" not in err, out + err


def _hostile_answers():
    """For every quantity of every claim, an answer of its kind that uses every name the claim
    knows (states, the disturbance, time, s, initial values): whatever has no value somewhere
    must be judged, never crash."""
    for cid in cp.claim_ids():
        claim = cp.get_claim(cid)
        names = sorted(claim.symbols)
        for q in claim.quantities:
            kind = q.kind.name
            everything = " + ".join(names)
            text = {"SCALAR": everything, "LIST": f"[{everything}, 1]", "CONDITION": f"{everything} > 0"}[kind]
            yield pytest.param(cid, q.name, text, id=f"{cid}:{q.name}")


@pytest.mark.parametrize("cid,name,text", list(_hostile_answers()))
def test_an_answer_using_every_name_is_judged_never_a_crash(cid, name, text):
    try:
        verdict = cp.check_answer(cp.get_claim(cid), name, text, draws=1)
    except InputError:
        return  # refused as input (a name with no place in this quantity): also an answer
    assert verdict.grade.value in ("wrong", "unproved")


# --- simulate: every parameter is used, every divergence stops at 1e12 --------------------------------


@pytest.mark.parametrize("argv,message", [
    (["first-order/p/constant-disturbance", "--param", "d=0.5", "--param", "k_p=2"], "give --disturbance 0.5"),
    (["double-integrator/velocity-only/limit", "--param", "x1_0=2"], "give --x0 x1=2"),
    (["first-order/p/ultimate-bound", "--param", "mu=0.5"], "does not use mu"),
    (["first-order/p/ultimate-bound", "--param", "nope=1"], "has a parameter 'nope'"),
])
def test_a_parameter_the_simulation_does_not_use_is_refused(capsys, argv, message):
    code, out, err = run(capsys, "simulate", *argv)
    assert code == 2 and out == "" and message in err


def test_a_parameter_of_the_disturbance_is_used(capsys):
    code, out, _ = run(capsys, "simulate", "first-order/p/constant-disturbance", "--param", "k_p=2", "--param", "d=0.5",
                       "--disturbance", "d", "--samples", "3", "--t-end", "20")
    assert code == 0 and abs(float(out.splitlines()[-1].split(",")[1]) - 0.25) < 1e-6


@pytest.mark.parametrize("argv,state", [
    (["actuator/delay", "--param", "h=2", "--param", "tau=0.5", "--t-end", "100"], "v"),  # method of steps
    (["double-integrator/relay", "--param", "k=1", "--disturbance", "1000", "--t-end", "100000"], "x1"),  # exact arcs
    (["first-order/pd/closed-loop", "--param", "k_d=-3", "--t-end", "100"], "v"),  # smooth, k_d < -1 diverges
])
def test_every_simulator_stops_a_divergent_run_at_the_same_bound(capsys, argv, state):
    code, out, err = run(capsys, "simulate", *argv, "--samples", "201")
    header, *lines = out.splitlines()
    rows = [line.split(",") for line in lines]
    states = [i for i, name in enumerate(header.split(",")) if name not in ("t", "u", "u_fb")]
    assert code == 0 and f"the trajectory diverged: |{state}| passed 1e+12" in err and "rows stop there" in err
    assert rows and all(abs(float(row[i])) <= 1e12 for row in rows for i in states)


def test_the_fixed_step_scheme_stops_a_divergent_run_too():
    from controlproofs import Law, Plant, close_loop
    from controlproofs.simulation import DivergenceError, simulate_loop

    x1, x2, phi, u, d = sp.symbols("x1 x2 phi u d", real=True)
    k = sp.Symbol("k", positive=True)
    # a sign law with a square-root term (simulated by explicit Euler), pushed away by its own gain
    loop = close_loop(Plant((x1, x2), (x2, u + d), u, d), Law(k * x1 + sp.sqrt(sp.Abs(x2)) * sp.sign(x2), (k,)))
    with pytest.raises(DivergenceError, match=r"\|x[12]\| passed 1e\+12 between t = "):
        simulate_loop(loop, {"k": 25.0}, {"x1": 1.0, "x2": 0.0}, 0.0, 100.0, 101)
