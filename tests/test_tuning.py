"""The ultimate gain and period (derived from the j omega crossing, measured on the loop) and the
closed-loop Ziegler-Nichols gains; false statements are rejected by each half."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

import controlproofs as cp
from controlproofs.symbolic import Comparison, Symbolic, decide

x1, x2, x3, u, d = sp.symbols("x1 x2 x3 u d", real=True)
K = sp.Symbol("K", positive=True)
a = sp.Symbol("a", positive=True)


@pytest.fixture(scope="module")
def lags():
    """a/(s + 1)^3 under P control with the gain K: s^3 + 3 s^2 + 3 s + 1 + a K."""
    plant = cp.Plant((x1, x2, x3), (-x1 + x2, -x2 + x3, -x3 + a * (u + d)), u, d, parameters=(a,), name="three lags")
    return cp.close_loop(plant, cp.Law(-K * x1, (K,), name="P law"))


@pytest.fixture(scope="module")
def ultimate(lags):
    return cp.derive_ultimate_gain(cp.derive_characteristic_polynomial(lags)["char_poly"], K)


def test_the_ultimate_gain_and_period_are_derived_with_the_plants_gain(ultimate):
    assert sp.simplify(ultimate["K_u"] - 8 / a) == 0
    assert ultimate["omega_u"] == sp.sqrt(3) and sp.simplify(ultimate["T_u"] - 2 * sp.pi / sp.sqrt(3)) == 0


def test_the_ultimate_gain_is_where_python_controls_closed_loop_reaches_the_axis():
    control = pytest.importorskip("control")
    G = control.tf([2], [1, 3, 3, 1])  # a = 2: K_u = 4
    poles = control.feedback(4.0 * G, 1).poles()
    assert abs(max(poles.real)) < 1e-9 and abs(max(abs(poles.imag)) - np.sqrt(3)) < 1e-9


@pytest.mark.parametrize("kind,false", [("gain", lambda q: 4 / a), ("gain", lambda q: 8 * a),
                                        ("period", lambda q: sp.pi / sp.sqrt(3)), ("period", lambda q: 2 * sp.pi / 3)])
def test_a_false_ultimate_gain_or_period_is_rejected_by_each_half(lags, ultimate, kind, false):
    derived = ultimate["K_u" if kind == "gain" else "T_u"]
    check = cp.UltimateGain("K", kind=kind)
    rng = np.random.default_rng(0)
    for value in (0.5, 2.0):
        assert check.measure(lags, derived, {"a": value, "K": 1.0}, rng).error <= check.tolerance
    wrong = false(derived)
    assert decide(wrong, derived, Comparison.EXPRESSION, [{a: 2}]).status is Symbolic.REFUTED
    assert check.measure(lags, wrong, {"a": 2.0, "K": 1.0}, rng).error > check.tolerance


@pytest.mark.parametrize("controller,k_p,T_i,T_d", [("P", sp.Rational(1, 2), None, None),
                                                    ("PI", sp.Rational(9, 20), sp.Rational(5, 6), None),
                                                    ("PID", sp.Rational(3, 5), sp.Rational(1, 2), sp.Rational(1, 8))])
def test_the_ziegler_nichols_gains_follow_the_table(ultimate, controller, k_p, T_i, T_d):
    gains = cp.ziegler_nichols(ultimate["K_u"], ultimate["T_u"], controller)
    T_u = ultimate["T_u"]
    assert sp.simplify(gains["k_p"] - k_p * 8 / a) == 0
    assert sp.simplify(gains["k_i"] - (k_p * 8 / a / (T_i * T_u) if T_i else 0)) == 0
    assert sp.simplify(gains["k_d"] - (k_p * 8 / a * T_d * T_u if T_d else 0)) == 0


def test_the_ziegler_nichols_pid_stabilises_the_loop_it_was_tuned_on():
    """Its gains, closed around 1/(s + 1)^3, give a stable loop (a check of the table's use, both
    halves: the Hurwitz condition at the gains, and the simulated loop's eigenvalues)."""
    ultimate = cp.derive_ultimate_gain((cp.s + 1) ** 3 + K, K)
    gains = cp.ziegler_nichols(ultimate["K_u"], ultimate["T_u"])
    y = sp.Symbol("y", real=True)
    plant = cp.Plant((x1, x2, x3), (-x1 + x2, -x2 + x3, -x3 + u + d), u, d, outputs=((y, x1),))
    loop = cp.close_loop(plant, cp.pid(gains["k_p"], gains["k_i"], gains["k_d"]))
    poly = cp.derive_characteristic_polynomial(loop)["char_poly"]
    assert cp.derive_hurwitz(poly)["hurwitz"] is sp.true
    assert max(np.linalg.eigvals(np.array(cp.derive_characteristic_polynomial(loop)["A"], dtype=float)).real) < 0


def test_bad_requests_are_named():
    with pytest.raises(cp.DerivationError, match="no ultimate gain"):
        cp.derive_ultimate_gain(cp.s ** 2 + cp.s + K, K)
    with pytest.raises(cp.InputError, match="the controller is one of P, PI, PID"):
        cp.ziegler_nichols(8, 1, "PD")
    with pytest.raises(cp.ModelError, match="kind is 'gain' or 'period'"):
        cp.UltimateGain("K", kind="phase")


@pytest.fixture(scope="module")
def two_lags():
    """K/(T s + 1)^2 in open loop, driven by r (u = r): its step response has one inflection."""
    K, T = sp.symbols("K T", positive=True)
    r = sp.Symbol("r", real=True)
    plant = cp.Plant.from_transfer_function(K / (T * cp.s + 1) ** 2)
    return cp.close_loop(plant, cp.Law(r, (), inputs=(r,), name="open loop")), cp.derive_step_tangent(
        K / (T * cp.s + 1) ** 2), (K, T)


def test_the_steepest_tangent_is_derived_at_the_inflection(two_lags):
    _, tangent, (K, T) = two_lags
    assert tangent["inflection"] == T
    assert sp.simplify(tangent["a"] - K * (3 / sp.E - 1)) == 0 and sp.simplify(tangent["L"] - T * (3 - sp.E)) == 0


@pytest.mark.parametrize("figure,key,false", [("tangent_a", "a", lambda K, T: K / sp.E), ("dead_time", "L", lambda K, T: T),
                                              ("dead_time", "L", lambda K, T: T * (3 - sp.E) / 2)])
def test_a_false_tangent_is_rejected_by_each_half(two_lags, figure, key, false):
    loop, tangent, (K, T) = two_lags
    check = cp.StepFigure(figure, output="y", input="r")
    rng = np.random.default_rng(0)
    for params in ({"K": 2.0, "T": 0.5}, {"K": 0.5, "T": 3.0}):
        assert check.measure(loop, tangent[key], params, rng).error <= check.tolerance
    wrong = false(K, T)
    assert decide(wrong, tangent[key], Comparison.EXPRESSION, [{K: 2, T: sp.Rational(1, 2)}]).status is Symbolic.REFUTED
    assert check.measure(loop, wrong, {"K": 2.0, "T": 0.5}, rng).error > check.tolerance


@pytest.mark.parametrize("controller,k_p,T_i,T_d", [("P", 1, None, None), ("PI", sp.Rational(9, 10), 3, None),
                                                    ("PID", sp.Rational(6, 5), 2, sp.Rational(1, 2))])
def test_the_step_response_rule_follows_its_table(controller, k_p, T_i, T_d):
    a_, L_ = sp.symbols("a L", positive=True)
    gains = cp.ziegler_nichols_step(a_, L_, controller)
    assert sp.simplify(gains["k_p"] - k_p / a_) == 0
    assert sp.simplify(gains["k_i"] - (k_p / a_ / (T_i * L_) if T_i else 0)) == 0
    assert sp.simplify(gains["k_d"] - (k_p / a_ * T_d * L_ if T_d else 0)) == 0
    with pytest.raises(cp.InputError, match="one of P, PI, PID"):
        cp.ziegler_nichols_step(a_, L_, "PD")
