"""The guide's teaching test: what a course asserts about its motor, and a student's mistake."""

import pytest
import sympy as sp

from controlproofs.testing import assert_answer, assert_claim, assert_hurwitz

SYMBOLS = {name: sp.Symbol(name, positive=True) for name in ("J", "b", "K")} | \
    {name: sp.Symbol(name, real=True) for name in ("k_p", "k_i", "s")}


def test_the_motor_claims_hold():
    assert_claim("motor/pi/hurwitz")
    assert_claim("motor/pi/constant-load", k_i=0.5)  # a gain fixed, the other parameters drawn


def test_the_integral_carries_the_load():
    assert_answer("motor/pi/constant-load", "z_inf", "d/(K*k_i)")


def test_forgetting_the_friction_is_caught():
    """A student who drops b from the polynomial finds a condition the motor does not have:
    the message gives the gains where the two disagree."""
    with pytest.raises(AssertionError, match="is not"):
        assert_hurwitz("J*s**2 + K*k_p*s + K*k_i", "(k_i > 0) & (b + K*k_p > 0)", symbols=SYMBOLS)
