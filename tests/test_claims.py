"""Every claim holds; every claim has false variants that both checks reject."""

import math

import pytest
import sympy as sp

import controlproofs as cp
from controlproofs.claims import draw_parameters, claim_rng, validate_fixed
from controlproofs.errors import InputError

#: For each claim, false variants: (quantity, expression). Each must be refuted symbolically and
#: fail numerically. They are the mistakes a student makes: a wrong factor, a wrong sign, a
#: wrong condition, a bound that is valid but not tight.
FALSE_VARIANTS = {
    "first-order/feedforward": [("v_dot", "u_fb + d"), ("v_dot", "(u_fb + d - b*v*Abs(v))/m")],
    "first-order/p/closed-loop": [("v_dot", "k_p*v + d"), ("v_dot", "-k_p*v - d")],
    "first-order/p/ultimate-bound": [("bound", "D/(2*k_p)"), ("bound", "2*D/k_p"),
                                     ("lyapunov_bound", "D/(2*mu*k_p)"), ("lyapunov_bound", "D/k_p")],
    "first-order/p/constant-disturbance": [("v_inf", "-d/k_p"), ("v_inf", "0")],
    "first-order/pi/constant-disturbance": [("v_inf", "d/k_p"), ("z_inf", "-d/k_i"), ("z_inf", "d/k_p")],
    "first-order/pi/eigenvalues": [("char_poly", "s**2 - k_p*s + k_i"), ("char_poly", "s**2 + k_i*s + k_p"),
                                   ("hurwitz", "(k_p > 0) | (k_i > 0)"), ("hurwitz", "k_p > 0")],
    "first-order/pi/time-varying": [("amplitude", "D/sqrt((k_i - omega**2)**2 + k_p**2*omega**2)"),
                                    ("amplitude", "D*omega/sqrt((k_i + omega**2)**2 + k_p**2*omega**2)")],
    "first-order/pd/closed-loop": [("v_dot", "(d - k_p*v)/(1 - k_d)"), ("v_dot", "d - k_p*v/(1 + k_d)")],
    "first-order/pd/ultimate-bound": [("bound", "D/(k_p*(1 + k_d))"), ("decay_rate", "k_p*(1 + k_d)"),
                                      ("amplitude", "D/sqrt(k_p**2 + omega**2)")],
    "first-order/pd/constant-disturbance": [("v_inf", "d/(k_p*(1 + k_d))")],
    "first-order/pid/closed-loop": [("v_dot", "(d - k_p*v + k_i*z)/(1 + k_d)")],
    "first-order/pid/constant-disturbance": [("v_inf", "d/k_p")],
    "first-order/pid/eigenvalues": [("char_poly", "s**2 + k_p*s + k_i"),
                                    ("hurwitz", "(k_p > 0) & (k_i > 0) & (k_d > 0)")],
    "first-order/pid/time-varying": [("amplitude", "D*omega/sqrt((k_i - (1 - k_d)*omega**2)**2 + k_p**2*omega**2)")],
    "first-order/high-gain/closed-loop": [("v_dot", "-v*tau + d"), ("v_dot", "-v/tau")],
    "first-order/high-gain/ultimate-bound": [("bound", "tau*D/2"), ("bound", "D/tau")],
    "first-order/high-gain/order-reduction": [("v_reduced", "v_0*exp(-t)"), ("v_reduced", "D*cos(omega*t)")],
    "first-order/high-gain/control-peak": [("u_peak", "Abs(v_0)*tau"), ("u_peak", "2*Abs(v_0)/tau")],
    "double-integrator/position-only/polar": [("r_dot", "-sqrt(k)*x2"), ("theta_dot", "sqrt(k)"), ("theta_dot", "-k"),
                                              ("period", "pi/sqrt(k)")],
    "double-integrator/position-only/eigenvalues": [("eigenvalues", "[sqrt(k), -sqrt(k)]"),
                                                    ("eigenvalues", "[I*k, -I*k]")],
    "double-integrator/velocity-only/limit": [("x1_inf", "x1_0"), ("x1_inf", "x1_0 - x2_0/k"), ("x2_inf", "x2_0")],
    "double-integrator/velocity-only/eigenvalues": [("eigenvalues", "[0, k]"), ("eigenvalues", "[-k, -k]")],
    "double-integrator/differentiator-noise": [("gain", "1/omega"), ("u_noise", "k2*a"),
                                               ("u_noise_total", "a*(k1 + k2*omega)")],
    "double-integrator/pd/eigenvalues": [("char_poly", "s**2 + k1*s + k2"), ("eigenvalues", "[-k2, -k1]"),
                                         ("omega_n", "k1"), ("zeta", "k2/sqrt(k1)"), ("hurwitz", "k1 > 0")],
    "double-integrator/pd/decoupling": [("xi1", "x2 + (-k2 - sqrt(k2**2 - 4*k1))/2*x1"), ("xi2", "x2 + k2*x1")],
    "double-integrator/pd/constant-disturbance": [("x1_inf", "d/k2"), ("x2_inf", "d/k1")],
    "double-integrator/twisting/zero-crossings": [("q", "(k1 - k2)/(k1 + k2)"), ("q", "sqrt(k2/k1)")],
    "double-integrator/twisting/finite-time": [("T", "x2_0/(k1 + k2)"),
                                               ("T", "x2_0*(1/(k1 + k2) + 1/(k1 - k2))")],
    "double-integrator/twisting/robust": [("condition", "k1 > k2 + D"), ("condition", "(k1 > k2) & (k2 > D)"),
                                          ("q_worst", "sqrt(k1 - k2)/sqrt(k1 + k2)")],
    "double-integrator/relay": [("energy", "x2**2/2 + k*x1**2/2"), ("energy", "x2**2 + k*Abs(x1)")],
    "double-integrator/super-twisting": [("phi_inf", "d"), ("phi_inf", "0"), ("condition", "(k2 > 0) & (k1 > 0)")],
    "high-gain/closed-loop": [("x2_dot", "-(k_p*x1 + k_d*x2)*tau + d"), ("x2_dot", "-(k_p*x1 - k_d*x2)/tau + d")],
    "high-gain/eigenvalues": [("char_poly", "tau*s**2 + k_p*s + k_d"), ("slow", "-k_p/k_d + k_p**2*tau/k_d**3"),
                              ("slow", "-k_p/k_d"), ("fast", "-k_d/tau"), ("fast", "-k_p/tau + k_p/k_d")],
    "high-gain/singular-perturbation": [("manifold", "k_p*x1 - k_d*x2"), ("x1_reduced", "x1_0*exp(-k_d*t/k_p)"),
                                        ("x1_reduced", "x1_0*exp(k_p*t/k_d)")],
    "high-gain/tikhonov": [("error_order", "2"), ("error_order", "1/2")],
    "high-gain/disturbance": [("x1_inf", "d/k_p"), ("x1_inf", "tau*d/k_d")],
    "high-gain/control-peak": [("u_0", "-(k_p*x1_0 + k_d*x2_0)"), ("u_0", "(k_p*x1_0 + k_d*x2_0)/tau")],
    "high-gain/sliding-surface": [("surface", "k_d*x1 + k_p*x2"), ("surface", "x2")],
    "sliding-mode/finite-gain": [("reach_time_bound", "Abs(x2_0 + c*x1_0)/(D + eta)"),
                                 ("reach_time_bound", "2*Abs(x2_0 + c*x1_0)/eta"), ("u_bound", "c*Abs(x2) + eta"),
                                 ("u_bound", "c*Abs(x2) + 2*(D + eta)")],
    "sliding-mode/equivalent-control": [("u_eq", "-c*x2 + d"), ("u_eq", "-c*x2")],
    "actuator/saturation": [("slide_condition", "U > D + k_d*Abs(x2)/k_p"), ("region", "k_d**2*U/k_p**2"),
                            ("region", "k_d*(U - D)/k_p")],
    "actuator/bandwidth-first-order": [("char_poly", "T_a*tau*s**2 + T_a*s + 1"), ("zeta", "sqrt(T_a/tau)/2"),
                                       ("zeta", "sqrt(tau/T_a)")],
    "actuator/bandwidth-double-integrator": [("char_poly", "T_a*tau*s**3 + tau*s**2 + k_p*s + k_d"),
                                             ("hurwitz", "k_d > k_p"), ("hurwitz", "k_d < T_a*k_p")],
    "actuator/delay": [("gain_limit", "pi/h"), ("gain_limit", "pi/(4*h)"), ("gain_limit", "1/h")],
}

ALL_IDS = cp.claim_ids()


def test_every_claim_has_false_variants():
    assert set(FALSE_VARIANTS) == set(ALL_IDS)


@pytest.mark.parametrize("cid", ALL_IDS)
def test_claim_holds(cid):
    verdict = cp.check_claim(cp.get_claim(cid))
    assert verdict.symbolic is cp.Symbolic.PROVED, [q.symbolic.reason for q in verdict.quantities]
    assert verdict.numeric.status is cp.Numeric.PASSED, verdict.numeric.detail
    assert verdict.numeric.max_error <= verdict.numeric.tolerance
    assert verdict.passed


@pytest.mark.parametrize("cid,name,expr", [(c, n, e) for c, vs in FALSE_VARIANTS.items() for n, e in vs])
def test_false_variant_rejected_by_both_checks(cid, name, expr):
    answer = cp.check_answer(cp.get_claim(cid), name, expr, diagnose=False)  # the verdict's two halves, not its words
    assert not answer.right
    assert answer.symbolic.status is cp.Symbolic.REFUTED, answer.symbolic.reason
    assert answer.numeric.status is cp.Numeric.FAILED, answer.numeric.detail
    assert answer.numeric.max_error > answer.numeric.tolerance


def test_claimed_quantities_use_lecture_names():
    names = {c: [q.name for q in cp.get_claim(c).quantities] for c in ALL_IDS if c.startswith("first-order")}
    assert names["first-order/pd/ultimate-bound"] == ["bound", "decay_rate", "amplitude"]
    assert names["first-order/pi/constant-disturbance"] == ["v_inf", "z_inf"]
    assert names["first-order/high-gain/control-peak"] == ["u_peak"]


def test_a_verdict_is_the_same_with_or_without_its_diagnosis():
    claim = cp.get_claim("first-order/pd/ultimate-bound")
    full = cp.check_answer(claim, "bound", "D/(k_p*(1 + k_d))", draws=2)
    bare = cp.check_answer(claim, "bound", "D/(k_p*(1 + k_d))", draws=2, diagnose=False)
    assert full.diagnosis and full.hint is not None
    assert bare.diagnosis == "" and bare.hint is None
    assert (bare.grade, bare.reason, bare.counterexample) == (full.grade, full.reason, full.counterexample)
    with pytest.raises(TypeError, match="diagnose: True or False"):
        cp.check_answer(claim, "bound", "D/k_p", diagnose="no")


def _record_pid(stage, folder):
    """``stage`` that leaves the pid of the process it ran in as a file in ``folder``."""
    import os

    def recorded(*args, **kwargs):
        (folder / f"{stage.__name__}-{os.getpid()}").touch()
        return stage(*args, **kwargs)

    return recorded


def test_the_stages_of_an_answer_share_one_child(tmp_path, monkeypatch):
    import os

    from controlproofs.answers import judge

    for name in ("_decision", "_run_numeric", "_diagnosis"):
        monkeypatch.setattr(judge, name, _record_pid(getattr(judge, name), tmp_path))
    answer = cp.check_answer(cp.get_claim("first-order/pd/ultimate-bound"), "bound", "D/(k_p*(1 + k_d))", draws=2)
    assert answer.grade is cp.Grade.WRONG and answer.diagnosis
    ran = {path.name.rsplit("-", 1)[0]: int(path.name.rsplit("-", 1)[1]) for path in tmp_path.iterdir()}
    assert set(ran) == {"_decision", "_run_numeric", "_diagnosis"}
    assert len(set(ran.values())) == 1 and os.getpid() not in ran.values()


@pytest.mark.parametrize("stage", ["_decision", "_run_numeric"])
def test_a_judging_child_that_is_stopped_keeps_the_stages_it_finished(tmp_path, monkeypatch, stage):
    """A stage kills the process it runs in (one that never yields to its alarm, stopped from
    outside, say): the stages before it stand, it ran out, and those after it did not run; the
    verdict comes at once, within the answer's budget."""
    import os
    import signal

    from controlproofs.answers import judge

    claim = cp.get_claim("first-order/pd/ultimate-bound")
    undisturbed = cp.check_answer(claim, "bound", "D/(k_p*(1 + k_d))", draws=2)

    def killed(*args, **kwargs):
        os.kill(os.getpid(), signal.SIGKILL)

    monkeypatch.setattr(judge, stage, killed)
    stopped = cp.check_answer(claim, "bound", "D/(k_p*(1 + k_d))", draws=2)
    assert stopped.numeric.status is cp.Numeric.UNFINISHED and stopped.hint is None
    if stage == "_decision":
        assert stopped.grade is cp.Grade.UNPROVED and "could not decide" in stopped.symbolic.reason
        assert "did not run" in stopped.numeric.detail
    else:  # the refutation stands
        assert stopped.grade is cp.Grade.WRONG and stopped.symbolic == undisturbed.symbolic
        assert "did not finish" in stopped.numeric.detail


def test_a_record_cut_short_by_the_stop_is_not_a_finished_stage(tmp_path):
    """The judge reads back what a stopped child recorded: a whole record is a finished stage, a
    record the stop cut short is not; a child stopped for its memory says so."""
    import tempfile

    from controlproofs.answers import judge
    from controlproofs.limits import VERDICT_SECONDS
    from controlproofs.pickling import dumps

    claim = cp.get_claim("first-order/pd/ultimate-bound")
    setup = judge.prepare(claim, 0, 2, {})
    q, expr, decimals = judge.parse_answer(setup, "bound", "D/(k_p*(1 + k_d))")
    decided = judge._decision(setup, q, expr, decimals, False, None)
    with tempfile.TemporaryFile(dir=tmp_path) as progress:
        judge._record(progress, "decision", decided)
        numeric = dumps(("numeric", judge._run_numeric(setup, q, decided[1])))
        progress.write(numeric[: len(numeric) // 2])  # the stop came while it was written
        verdict = judge._stopped(progress, True, setup, q, expr, decimals, "", ())
    assert verdict.symbolic == decided[0] and verdict.grade is cp.Grade.WRONG
    assert verdict.numeric.status is cp.Numeric.UNFINISHED and "GiB of memory" in verdict.numeric.detail
    with tempfile.TemporaryFile(dir=tmp_path) as progress:  # stopped before the decision ended
        verdict = judge._stopped(progress, False, setup, q, expr, decimals, "", ())
    assert verdict.grade is cp.Grade.UNPROVED and f"within {VERDICT_SECONDS:g} s" in verdict.symbolic.reason
    assert "did not run" in verdict.numeric.detail


def test_equivalent_answer_is_right():
    claim = cp.get_claim("first-order/pi/time-varying")
    answer = cp.check_answer(claim, "amplitude", "D*omega/sqrt(k_i**2 - 2*k_i*omega**2 + omega**4 + k_p**2*omega**2)")
    assert answer.right and answer.symbolic.status is cp.Symbolic.PROVED


def test_pd_audit_says_where_the_lecture_holds():
    audit = {a.reading.split(":")[0]: a for a in cp.get_claim("first-order/pd/ultimate-bound").audit}
    assert audit["worst case"].holds is False
    assert sp.simplify(audit["worst case"].exact - sp.Symbol("D", positive=True) / sp.Symbol("k_p", positive=True)) == 0
    assert audit["at equal decay rate"].holds is True
    assert audit["a time-varying $d = D sin(omega t)$"].holds is True


def test_pd_closed_loop_records_solvability_and_stability():
    claim = cp.get_claim("first-order/pd/closed-loop")
    k_d = sp.Symbol("k_d", real=True)
    assert claim.loop.solvable == sp.Ne(k_d, -1)
    stability = [s.expr for s in claim.steps if s.text.startswith("No sign change")]
    assert stability == [k_d > -1]


def test_pd_lecture_reading_of_the_bound_fails_numerically_on_both_sides():
    claim = cp.get_claim("first-order/pd/ultimate-bound")
    for k_d, direction in ((2.0, "too small"), (-0.5, "too large")):
        answer = cp.check_answer(claim, "bound", "D/(k_p*(1 + k_d))", fixed={"k_d": k_d})
        assert answer.numeric.status is cp.Numeric.FAILED, direction


def test_seed_changes_draws_and_is_reported():
    claim = cp.get_claim("first-order/p/ultimate-bound")
    a = draw_parameters(claim, claim_rng(claim, 1), 3)
    b = draw_parameters(claim, claim_rng(claim, 2), 3)
    assert a != b
    assert cp.check_claim(claim, seed=7, draws=1).numeric.seed == 7


def test_draws_respect_region():
    claim = cp.get_claim("first-order/pd/ultimate-bound")
    for values in draw_parameters(claim, claim_rng(claim, 0), 50):
        assert values["k_d"] > -1


@pytest.mark.parametrize("cid,fixed,message", [
    ("first-order/pd/closed-loop", {"k_d": -1.0}, "k_d != -1"),
    ("first-order/pd/ultimate-bound", {"k_d": -1.0}, "k_d > -1"),
    ("first-order/pd/ultimate-bound", {"k_d": -2.0}, "k_d > -1"),
    ("first-order/high-gain/ultimate-bound", {"tau": 0.0}, "tau must be positive"),
    ("first-order/p/ultimate-bound", {"mu": 1.5}, "mu < 1"),
    ("first-order/p/ultimate-bound", {"k_p": math.nan}, "not a finite number"),
])
def test_fixed_parameters_outside_admissible_range_are_rejected(cid, fixed, message):
    with pytest.raises(InputError, match=message.replace("(", r"\(")):
        validate_fixed(cp.get_claim(cid), fixed)


def test_fixed_parameter_is_used():
    verdict = cp.check_claim(cp.get_claim("first-order/p/ultimate-bound"), fixed={"k_p": 2.0}, draws=2)
    assert verdict.parameters == (("k_p", 2.0),)
    assert verdict.numeric.worst["k_p"] == 2.0


def test_unknown_quantity_in_answer():
    with pytest.raises(InputError, match="no quantity 'bond'.*bound, lyapunov_bound"):
        cp.check_answer(cp.get_claim("first-order/p/ultimate-bound"), "bond", "D/k_p")


def test_answer_with_unknown_symbol_is_an_input_error():
    with pytest.raises(InputError, match="unknown name 'K'"):
        cp.check_answer(cp.get_claim("first-order/p/ultimate-bound"), "bound", "D/K")


def test_a_check_whose_every_draw_is_skipped_fails():
    """A sufficient-condition check that tests nothing must not pass."""
    claim = cp.get_claim("double-integrator/super-twisting")
    phi_inf = claim.quantity("phi_inf")
    never = type(phi_inf.check)(phi_inf.check.state, phi_inf.check.sigma, phi_inf.check.L, given=sp.false)
    draws = draw_parameters(claim, claim_rng(claim, 0), 3)
    import numpy as np
    out = never.run(claim.loop, phi_inf.claimed, draws, [np.random.default_rng(i) for i in range(3)])
    assert all(m.skipped for m in out[:3]) and max(m.error for m in out) == math.inf


def test_the_answers_to_a_claim_share_its_draws_made_once_and_before_the_children():
    from controlproofs import sampling
    from controlproofs.answers import judge

    claim = cp.get_claim("first-order/p/ultimate-bound")
    setup = judge.prepare(claim, 7, 3, {})
    assert judge.prepare(claim, 7, 3, {}) is setup and judge.prepare(claim, 8, 3, {}) is not setup
    made = []
    real = sampling.draw_parameters

    def counted(*args, **kwargs):
        made.append(args[2])
        return real(*args, **kwargs)

    import unittest.mock

    with unittest.mock.patch.object(sampling, "draw_parameters", counted):
        first = cp.check_answer(claim, "bound", "2*D/k_p", seed=5, draws=3, diagnose=False)
        drawn = len(made)
        second = cp.check_answer(claim, "bound", "D/(3*k_p)", seed=5, draws=3, diagnose=False)
    assert drawn >= 1 and len(made) == drawn  # drawn in this process for the first answer, not again
    assert first.numeric.draws == second.numeric.draws
