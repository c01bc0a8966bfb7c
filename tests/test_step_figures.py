"""Step-response figures: a second-order loop's closed forms (derived), the steady-state errors by
the final-value theorem, and the figures measured on the simulated step; a false statement of
each is rejected by the symbolic and by the numeric half, each on its own."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

import controlproofs as cp
from controlproofs.checks.response import figure_of, step_samples
from controlproofs.symbolic import Comparison, Symbolic, decide

x1, x2, u, d, r = sp.symbols("x1 x2 u d r", real=True)
k_p, k_d = sp.symbols("k_p k_d", positive=True)
RNG_SEED = 20261220


@pytest.fixture(scope="module")
def pd_loop():
    """A double integrator under PD with a reference: s^2 + k_d s + k_p, no zero from r to x1."""
    plant = cp.Plant((x1, x2), (x2, u + d), u, d, name="double integrator")
    return cp.close_loop(plant, cp.Law(k_p * (r - x1) - k_d * x2, (k_p, k_d), inputs=(r,), name="PD law"))


@pytest.fixture(scope="module")
def figures(pd_loop):
    return cp.derive_second_order_step(cp.derive_characteristic_polynomial(pd_loop)["char_poly"])


def underdamped_draws(n: int):
    """Admissible draws (0 < zeta < 1) from a seeded generator."""
    rng = np.random.default_rng(RNG_SEED)
    print(f"seed {RNG_SEED}")
    out = []
    while len(out) < n:
        kp, kd = rng.uniform(0.5, 9), rng.uniform(0.2, 4)
        if 0.1 < kd / (2 * math.sqrt(kp)) < 0.9:
            out.append({"k_p": kp, "k_d": kd})
    return out


def test_the_textbook_forms_follow_from_the_derivation(figures):
    zeta, omega_n = sp.symbols("zeta omega_n", positive=True)
    as_standard = {k_p: omega_n ** 2, k_d: 2 * zeta * omega_n}
    textbook = {"overshoot": sp.exp(-zeta * sp.pi / sp.sqrt(1 - zeta ** 2)),
                "peak_time": sp.pi / (omega_n * sp.sqrt(1 - zeta ** 2))}
    for name, form in textbook.items():
        derived = figures[name].subs(as_standard)
        assert sp.simplify((derived - form).subs(zeta, sp.Rational(1, 3))) == 0, name
        assert decide(form.subs(zeta, sp.Rational(1, 3)), derived.subs(zeta, sp.Rational(1, 3)),
                      Comparison.EXPRESSION, [{omega_n: 2}]).status is Symbolic.PROVED
    bound = figures["settling_bound"].subs(as_standard)
    assert sp.simplify(bound - (sp.log(50) - sp.log(1 - zeta ** 2) / 2) / (zeta * omega_n)) == 0
    assert figures["underdamped"].subs({k_p: 4, k_d: 2}) is sp.true and figures["underdamped"].subs({k_p: 1, k_d: 3}) is sp.false


@pytest.mark.parametrize("name,figure,bound", [("overshoot", "overshoot", False), ("peak_time", "peak_time", False),
                                               ("settling_bound", "settling_time", True)])
def test_each_figure_is_what_the_simulated_step_shows(pd_loop, figures, name, figure, bound):
    check = cp.StepFigure(figure, output="x1", input="r", bound=bound)
    draws = underdamped_draws(3)
    for params in draws:
        m = check.measure(pd_loop, figures[name], params, np.random.default_rng(0))
        assert m.error <= check.tolerance, m.detail


@pytest.mark.parametrize("name,figure,bound,false", [
    ("overshoot", "overshoot", False, lambda f: sp.exp(-sp.pi * k_d / sp.sqrt(4 * k_p))),  # 1 - zeta^2 left out
    ("overshoot", "overshoot", False, lambda f: 2 * f),  # a wrong factor
    ("peak_time", "peak_time", False, lambda f: f / 2),  # pi/(2 omega_d)
    ("peak_time", "peak_time", False, lambda f: sp.pi / sp.sqrt(k_p)),  # pi/omega_n: the damping left out
    ("settling_bound", "settling_time", True, lambda f: 4 * 2 / k_d * sp.Rational(9, 10)),  # below the true time
])
def test_a_false_figure_is_rejected_by_each_half(pd_loop, figures, name, figure, bound, false):
    wrong = false(figures[name])
    point = {k_p: sp.Rational(4), k_d: sp.Rational(2)}
    assert decide(wrong, figures[name], Comparison.EXPRESSION, [point]).status is Symbolic.REFUTED
    check = cp.StepFigure(figure, output="x1", input="r", bound=bound)
    m = check.measure(pd_loop, wrong, {"k_p": 4.0, "k_d": 2.0}, np.random.default_rng(0))
    assert m.error > check.tolerance, m.detail


def test_the_textbook_settling_estimate_is_not_a_bound(pd_loop):
    """4/(zeta omega_n) = 8/k_d is below the 2 % settling time at zeta = 1/2: the check says so."""
    check = cp.StepFigure("settling_time", output="x1", input="r", bound=True)
    m = check.measure(pd_loop, 8 / k_d, {"k_p": 4.0, "k_d": 2.0}, np.random.default_rng(0))
    assert m.error > check.tolerance and "exceeded" in m.detail


def test_rise_time_settling_and_final_value_read_from_a_known_response():
    """A first-order step 1 - e^{-t}: rise 10-90 % is ln 9, 2 % settling ln 50, final value 1."""
    t = np.linspace(0, 40, 400001)
    y = 1 - np.exp(-t)
    assert abs(figure_of(t, y, "rise_time") - math.log(9)) < 1e-6
    assert abs(figure_of(t, y, "settling_time") - math.log(50)) < 1e-6
    assert abs(figure_of(t, y, "final_value") - 1) < 1e-12 and figure_of(t, y, "overshoot") < 1e-12
    with pytest.raises(cp.ModelError, match="StepFigure: no figure .bandwidth."):
        cp.StepFigure("bandwidth")


def test_a_channel_that_is_not_the_loops_is_named(pd_loop):
    with pytest.raises(cp.ModelError, match="'w' is not an input"):
        step_samples(pd_loop, {"k_p": 4.0, "k_d": 2.0}, "x1", "w")
    with pytest.raises(cp.ModelError, match="'q' is not a state, an output or the control"):
        step_samples(pd_loop, {"k_p": 4.0, "k_d": 2.0}, "q", "r")


@pytest.mark.parametrize("L,kind,step,ramp", [
    ("k/(s*(s + 1))", 1, 0, "1/k"), ("k/(s + 1)", 0, "1/(k + 1)", "oo"), ("k/(s**2*(s + 2))", 2, 0, 0),
])
def test_steady_state_errors_by_the_final_value_theorem(L, kind, step, ramp):
    k = sp.Symbol("k", positive=True)
    errors = cp.derive_steady_state_errors(cp.parse_expression(L, {"k": k, "s": cp.s}))
    assert errors["system_type"] == kind
    assert sp.simplify(errors["step_error"] - sp.sympify(step, locals={"k": k})) == 0
    assert errors["ramp_error"] == sp.sympify(ramp, locals={"k": k})


def test_a_step_error_is_the_simulated_one_and_a_false_one_fails_both_halves():
    """P control of 1/(s + 1): the loop's step error is 1/(1 + k); 1/k is refuted and measured wrong."""
    k = sp.Symbol("k", positive=True)
    y = sp.Symbol("y", real=True)
    loop = cp.close_loop(cp.Plant((y,), (-y + u + d,), u, d), cp.Law(k * (r - y), (k,), inputs=(r,)))
    derived = cp.derive_steady_state_errors(k / (cp.s + 1))["step_error"]
    check = cp.StepFigure("steady_state_error", output="y", input="r")
    assert check.measure(loop, derived, {"k": 3.0}, np.random.default_rng(0)).error <= check.tolerance
    assert decide(1 / k, derived, Comparison.EXPRESSION, [{k: 3}]).status is Symbolic.REFUTED
    assert check.measure(loop, 1 / k, {"k": 3.0}, np.random.default_rng(0)).error > check.tolerance


def test_a_polynomial_of_another_degree_is_refused():
    with pytest.raises(cp.DerivationError, match="degree 2"):
        cp.derive_second_order_step(cp.s ** 3 + cp.s + 1)


def test_the_control_is_a_channel_too(pd_loop):
    """r -> u of the PD loop: u(0+) = k_p (the reference's step through k_p), u settles to 0."""
    t, u_ = step_samples(pd_loop, {"k_p": 4.0, "k_d": 2.0}, "u", "r")
    assert abs(u_[0] - 4.0) < 1e-9 and abs(figure_of(t, u_, "final_value")) < 1e-6
    check = cp.StepFigure("final_value", output="u", input="r")
    params = {"k_p": 4.0, "k_d": 2.0}
    assert check.measure(pd_loop, sp.Integer(0), params, np.random.default_rng(0)).error <= check.tolerance
    assert check.measure(pd_loop, sp.Rational(1, 100), params, np.random.default_rng(0)).error > check.tolerance


@pytest.mark.parametrize("law", ["proportional", "derivative-on-the-error"])
def test_a_ramp_error_is_the_final_value_theorems_and_a_false_one_fails(law):
    """A type-1 loop, k/(s(s + 1)) under unity feedback: the ramp error is 1/k, by the theorem and
    on the simulated ramp; 1/(2k) fails both halves. With the derivative on the error (pid without a
    filter) the ramp's rate enters the law, as it must."""
    k = sp.Symbol("k", positive=True)
    y, v = sp.symbols("y v", real=True)
    plant = cp.Plant((y, v), (v, -v + u + d), u, d)
    if law == "proportional":
        loop = cp.close_loop(plant, cp.Law(k * (r - y), (k,), inputs=(r,)))
        derived = cp.derive_steady_state_errors(k / (cp.s * (cp.s + 1)))["ramp_error"]
        params = {"k": 2.0}
    else:  # a PD on the error, k_d the rate of r - y: L = (k + s)/(s (s + 1)), K_v = k
        loop = cp.close_loop(plant, cp.pid(k, 0, 1, reference="r"))
        derived = cp.derive_steady_state_errors((k + cp.s) / (cp.s * (cp.s + 1)))["ramp_error"]
        params = {"k": 2.0}
    assert derived == 1 / k
    check = cp.StepFigure("ramp_error", output="y", input="r")
    assert check.measure(loop, derived, params, np.random.default_rng(0)).error <= check.tolerance
    assert decide(1 / (2 * k), derived, Comparison.EXPRESSION, [{k: 2}]).status is Symbolic.REFUTED
    assert check.measure(loop, 1 / (2 * k), params, np.random.default_rng(0)).error > check.tolerance


def _design(zeta):
    """PD on the double integrator with k_p = omega^2 and k_d = 2 zeta omega (omega a parameter)."""
    omega = sp.Symbol("omega", positive=True)
    plant = cp.Plant((x1, x2), (x2, u + d), u, d, name="double integrator")
    return cp.close_loop(plant, cp.Law(omega ** 2 * (r - x1) - 2 * zeta * omega * x2, (omega,), inputs=(r,),
                                       name=f"PD with zeta = {zeta}")), omega


def test_a_claim_that_one_design_overshoots_less_is_checked_both_ways():
    calm, omega = _design(sp.Rational(7, 10))
    lively, _ = _design(sp.Rational(3, 10))
    overshoots = [cp.derive_second_order_step(cp.derive_characteristic_polynomial(loop)["char_poly"])["overshoot"]
                  for loop in (calm, lively)]
    less = sp.simplify(sp.Lt(overshoots[0], overshoots[1]))
    assert less is sp.true

    def claim(claimed):
        return cp.make_claim("mine/designs", "the design with $zeta = 0.7$ overshoots less than that with $zeta = 0.3$",
                             calm, parameters=[cp.Parameter(omega, 0.5, 3)],
                             quantities=[("less_overshoot", less, claimed,
                                          cp.Outperforms("overshoot", lively, output="x1", input="r"),
                                          Comparison.CONDITION)])

    verdict = cp.check_claim(claim(sp.true), draws=3)
    assert verdict.outcome == "passed", verdict
    wrong = cp.check_claim(claim(sp.false), draws=3).quantities[0]
    assert wrong.symbolic.status is Symbolic.REFUTED and wrong.numeric.status.value == "failed"


def test_the_comparison_measures_margins_and_the_other_way_round():
    calm, _ = _design(sp.Rational(7, 10))
    lively, _ = _design(sp.Rational(3, 10))
    rng = np.random.default_rng(0)
    faster = cp.Outperforms("rise_time", calm, output="x1", input="r")  # the lively design rises sooner
    assert faster.measure(lively, sp.true, {"omega": 2.0}, rng).error == 0
    assert faster.measure(lively, sp.false, {"omega": 2.0}, rng).error == math.inf
    calmer = cp.Outperforms("overshoot", lively, output="x1", input="r", better="more")
    assert calmer.measure(calm, sp.false, {"omega": 2.0}, rng).error == 0
    with pytest.raises(cp.ModelError, match="better is 'less' or 'more'"):
        cp.Outperforms("overshoot", lively, better="sooner")
