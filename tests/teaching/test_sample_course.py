"""A sample course's test file, as an instructor writes one with controlproofs.testing.

The true statements pass; the false ones are expected to fail, and their messages must carry the
counterexample (run by tests/test_testing.py, which checks exactly that)."""

import sympy as sp

import controlproofs as cp
from controlproofs.testing import (assert_answer, assert_bound, assert_claim, assert_equivalent, assert_hurwitz,
                                   assert_trajectory)


def test_the_p_bound_is_D_over_k_p():
    assert_claim("first-order/p/ultimate-bound", draws=3)
    assert_answer("first-order/p/ultimate-bound", "bound", "D*k_p**-1", draws=3)


def test_pd_bound_with_fixed_gains():
    assert_claim("first-order/pd/ultimate-bound", draws=2, k_p=2.0, k_d=1.0)


def test_pi_is_hurwitz_iff_both_gains_positive():
    assert_hurwitz("s**2 + k_p*s + k_i", "(k_p > 0) & (k_i > 0)")
    assert_hurwitz(sp.Matrix([[0, 1], [-sp.Symbol("k_i"), -sp.Symbol("k_p")]]), "(k_p > 0) & (k_i > 0)")


def test_the_bound_holds_and_is_reached_along_trajectories():
    loop = cp.get_claim("first-order/p/ultimate-bound").loop
    assert_bound(loop, "v", "D/k_p", {"k_p": 2.0, "D": 0.5}, ["D", "-D", "D*sin(3*t)"], tight=True)


def test_the_free_response_is_exponential():
    loop = cp.get_claim("first-order/p/closed-loop").loop
    assert_trajectory(loop, "v_0*exp(-k_p*t)", {"k_p": 1.5}, {"v": 2.0})


def test_identities():
    assert_equivalent("sqrt(x**2)", "x", "x > 0")
    assert_equivalent("(k_p + 1)**2", "k_p**2 + 2*k_p + 1")


# --- false statements: each must fail with a counterexample -----------------------------------------


def wrong_bound():
    assert_answer("first-order/pd/ultimate-bound", "bound", "D/(k_p*(1 + k_d))", draws=3)


def wrong_bound_along_trajectories():
    loop = cp.get_claim("first-order/p/ultimate-bound").loop
    assert_bound(loop, "v", "D/(2*k_p)", {"k_p": 2.0, "D": 0.5}, ["D", "D*sin(3*t)"])


def wrong_eigenvalue():
    assert_answer("double-integrator/pd/eigenvalues", "eigenvalues", "[-k2/2 + sqrt(k2**2 - 4*k1), -k2/2 - sqrt(k2**2 - 4*k1)]",
                  draws=3)


def wrong_condition():
    assert_answer("first-order/pi/eigenvalues", "hurwitz", "(k_p >= 0) & (k_i > 0)", draws=3)


def wrong_hurwitz():
    assert_hurwitz("s**3 + a*s**2 + b*s + c", "(a > 0) & (b > 0) & (c > 0)")


def wrong_trajectory():
    loop = cp.get_claim("first-order/p/closed-loop").loop
    assert_trajectory(loop, "v_0*exp(-2*k_p*t)", {"k_p": 1.5}, {"v": 2.0})


FALSE = [wrong_bound, wrong_bound_along_trajectories, wrong_eigenvalue, wrong_condition, wrong_hurwitz,
         wrong_trajectory]
