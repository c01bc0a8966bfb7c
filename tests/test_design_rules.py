"""The Gang of Four, lambda tuning and pole placement: each derived, each checked on the loop it
designs (its frequency response or its numeric Jacobian), a false version refused by each half."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

import controlproofs as cp
from controlproofs.symbolic import Comparison, Symbolic, decide

s = cp.s
u, d = sp.symbols("u d", real=True)
k_p, k_i, k_d = sp.symbols("k_p k_i k_d", positive=True)


@pytest.fixture(scope="module")
def pi_loop():
    """1/(s^2 + s) under PI on the error."""
    plant = cp.Plant.from_transfer_function(1 / (s ** 2 + s))
    return cp.close_loop(plant, cp.pid(k_p, k_i, 0, reference="r"))


@pytest.mark.parametrize("name,output,input", [("T", "y", "r"), ("PS", "y", "d"), ("CS", "u", "r")])
def test_the_gang_of_four_is_the_loops_frequency_response(pi_loop, name, output, input):
    gang = cp.derive_gang_of_four(1 / (s ** 2 + s), k_p + k_i / s)
    check = cp.FrequencyResponse(output=output, input=input)
    params = {"k_p": 2.0, "k_i": 1.0}
    assert check.measure(pi_loop, gang[name], params, np.random.default_rng(0)).error <= check.tolerance
    wrong = gang["S"] if name != "S" else gang["T"]  # another member of the gang
    assert decide(wrong, gang[name], Comparison.EXPRESSION, [{k_p: 2, k_i: 1, s: 3}]).status is Symbolic.REFUTED
    assert check.measure(pi_loop, wrong, params, np.random.default_rng(0)).error > check.tolerance
    assert sp.cancel(gang["S"] + gang["T"] - 1) == 0


def test_lambda_tuning_without_delay_gives_the_first_order_loop_it_asks_for():
    """theta = 0: the tuned PI makes r -> y exactly 1/(lambda s + 1); with k_p doubled it does not."""
    K, tau, lam = sp.symbols("K tau lambda", positive=True)
    tuned = cp.derive_lambda_tuning(K, tau, 0, lam)
    assert sp.simplify(tuned["k_p"] - tau / (K * lam)) == 0 and sp.simplify(tuned["T_i"] - tau) == 0
    y = sp.Symbol("y", real=True)
    plant = cp.Plant((y,), ((-y + K * (u + d)) / tau,), u, d, parameters=(K, tau))
    wanted = 1 / (lam * s + 1)
    check = cp.FrequencyResponse(output="y", input="r")
    params = {"K": 2.0, "tau": 3.0, "lambda": 0.5}
    for k_pp, passes in ((tuned["k_p"], True), (2 * tuned["k_p"], False)):
        loop = cp.close_loop(plant, cp.pid(k_pp, tuned["k_i"], 0, reference="r"))
        closed = sp.cancel(loop.transfer_function("y", "r").to_expr())
        proved = decide(wanted, closed, Comparison.EXPRESSION, [{K: 2, tau: 3, lam: sp.Rational(1, 2), s: 1}]).status
        assert (proved is Symbolic.PROVED) is passes
        assert (check.measure(loop, wanted, params, np.random.default_rng(0)).error <= check.tolerance) is passes


def test_lambda_tuning_with_delay_is_the_textbooks_pi():
    K, tau, theta, lam = sp.symbols("K tau theta lambda", positive=True)
    tuned = cp.derive_lambda_tuning(K, tau, theta, lam)
    assert sp.simplify(tuned["k_p"] - tau / (K * (lam + theta))) == 0
    assert sp.simplify(tuned["k_i"] - 1 / (K * (lam + theta))) == 0


def test_pole_placement_gives_the_loop_the_poles_asked_for():
    """PD on the double integrator: k_p = omega_n^2, k_d = 2 zeta omega_n; the placed loop's
    numeric Jacobian has s^2 + 2 zeta omega_n s + omega_n^2, and k_d = zeta omega_n does not."""
    x1, x2 = sp.symbols("x1 x2", real=True)
    zeta, omega = sp.symbols("zeta omega_n", positive=True)
    plant = cp.Plant((x1, x2), (x2, u + d), u, d)
    loop = cp.close_loop(plant, cp.Law(-k_p * x1 - k_d * x2, (k_p, k_d)))
    desired = s ** 2 + 2 * zeta * omega * s + omega ** 2
    placed = cp.derive_pole_placement(cp.derive_characteristic_polynomial(loop)["char_poly"], [k_p, k_d], desired)
    assert placed["k_p"] == omega ** 2 and placed["k_d"] == 2 * zeta * omega
    check = cp.CharacteristicPolynomial(s)
    params = {"zeta": 0.3, "omega_n": 2.0}
    for gains, passes in ((placed, True), ({"k_p": omega ** 2, "k_d": zeta * omega}, False)):
        law = cp.Law(-gains["k_p"] * x1 - gains["k_d"] * x2, (zeta, omega))
        designed = cp.close_loop(plant, law)
        poly = cp.derive_characteristic_polynomial(designed)["char_poly"]
        status = decide(desired, poly, Comparison.POLYNOMIAL, [{zeta: sp.Rational(3, 10), omega: 2}], var=s).status
        assert (status is Symbolic.PROVED) is passes
        assert (check.measure(designed, desired, params, np.random.default_rng(0)).error <= check.tolerance) is passes
    with pytest.raises(cp.DerivationError, match="degree 3, the loop's 2"):
        cp.derive_pole_placement(s ** 2 + k_d * s + k_p, [k_p, k_d], (s + 1) ** 3)


@pytest.mark.parametrize("name,output,input,derivative", [("T", "y", "r", 0), ("PS", "y", "d", 0), ("CS", "u", "r", 0),
                                                          ("T", "y", "r", 1), ("CS", "u", "r", 1)])
def test_the_gang_of_four_is_the_simulated_steady_state_too(name, output, input, derivative):
    """Without python-control, by simulation alone: the loop driven by sin(omega t) settles to
    G(j omega) of each channel, a derivative on the error (its r' in the law) included; another
    member of the gang fails."""
    plant = cp.Plant.from_transfer_function(1 / (s ** 2 + s))
    loop = cp.close_loop(plant, cp.pid(k_p, k_i, derivative, reference="r"))  # unfiltered: k_d (r' - y')
    C = k_p + k_i / s + derivative * s
    gang = cp.derive_gang_of_four(1 / (s ** 2 + s), C)
    check = cp.SinusoidalResponse(output=output, input=input)
    params = {"k_p": 2.0, "k_i": 1.0}
    assert check.measure(loop, gang[name], params, np.random.default_rng(0)).error <= check.tolerance
    other = gang["S"] if name != "PS" else gang["T"]
    assert check.measure(loop, other, params, np.random.default_rng(0)).error > check.tolerance
