"""Gains given as text go through the safe reader, never through sympify (which evaluates Python)."""

from __future__ import annotations

import pytest
import sympy as sp

import controlproofs as cp
from controlproofs.errors import ExpressionError, InputError


def test_a_gain_as_text_is_never_evaluated(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ExpressionError, match="is not an allowed function"):
        cp.pid("__import__('os').system('touch pwned') or 1", 0, 0)
    with pytest.raises(ExpressionError, match="is not an allowed function"):
        cp.pid(1, 0, 1, N="__import__('os').system('touch pwned')")
    assert not (tmp_path / "pwned").exists()


def test_gains_as_text_numbers_and_expressions_mean_the_same():
    K = sp.Symbol("K", real=True)
    y = sp.Symbol("y", real=True)
    assert cp.pid("2*K", 0, 0).control == cp.pid(2 * K, 0, 0).control == -2 * K * y
    assert cp.pid(0.5, 0, 0).control == -y / 2


@pytest.mark.parametrize("gain", [object(), [1, 2], "k_p > 0", float("inf"), True])
def test_a_gain_that_is_not_one_is_refused(gain):
    with pytest.raises((InputError, ExpressionError, TypeError)):
        cp.pid(gain, 0, 0)


# --- names that clash are refused, never merged -----------------------------------------------------------

from controlproofs.errors import ModelError  # noqa: E402

s = cp.s


def _plant():
    return cp.Plant.from_transfer_function(2 / (s + 1))


@pytest.mark.parametrize("law,message", [
    (lambda: cp.pid(1, 1, 0, reference="d"), "'d' has two uses"),
    (lambda: cp.pid(1, 1, 0, reference="u"), "'u' has two uses"),
    (lambda: cp.pid(1, 1, 0, reference="y"), "'y' has two uses"),
    (lambda: cp.pid(1, 1, 0, integral="y", reference="r"), "'y' has two uses"),
    (lambda: cp.pid(1, 1, 1, N=10, integral="z", filtered="z"), "'z' has two uses"),
    (lambda: cp.pid(sp.Symbol("y", real=True), 0, 0), "'y' has two uses"),
    (lambda: cp.pid(sp.Symbol("t", real=True), 0, 0), "named t, which is the time"),
])
def test_a_name_with_two_uses_is_refused_naming_both(law, message):
    with pytest.raises(ModelError, match=message) as failure:
        cp.close_loop(_plant(), law())
    assert " and " in str(failure.value) or "the time" in str(failure.value)


def test_a_plant_parameter_named_like_the_reference_is_refused():
    r = sp.Symbol("r", positive=True)
    arm = cp.Plant.from_transfer_function(r / (s + 1))
    with pytest.raises(ModelError, match="'r' has two uses"):
        cp.feedback(arm, 1)


def test_a_shared_parameter_is_one_parameter():
    b = sp.Symbol("b", positive=True)
    plant = cp.Plant.from_transfer_function(b / (s + b))
    loop = cp.close_loop(plant, cp.pid(b, 0, 0))
    assert b in loop.parameters


def test_the_linearisation_names_the_loop_s_own_disturbance():
    theta, u, x, k = sp.symbols("theta u x k", real=True)
    loop = cp.close_loop(cp.Plant((x,), (u + theta,), u, theta), cp.Law(-k * x, (k,)))
    step = cp.derive_characteristic_polynomial(loop).steps[0]
    assert "theta = 0" in step.text and "d = 0" not in step.text


def test_a_user_s_name_goes_to_python_control():
    pytest.importorskip("control")
    plant = cp.Plant.from_transfer_function(2 / (s + 1))
    loop = cp.close_loop(plant, cp.pid(1, 0, 0), name="car from control.tf")
    system = loop.to_control({})
    assert system.name == "car from control_tf"


@pytest.mark.parametrize("symbol,low,high,message", [
    (sp.Symbol("k", positive=True), -2.0, 4.0, "declared positive"),
    (sp.Symbol("k", negative=True), -2.0, 4.0, "declared negative"),
    (sp.Symbol("k", real=True), 4.0, 2.0, "is empty"),
    (sp.Symbol("k", real=True), 0.0, float("inf"), "two finite numbers"),
])
def test_a_box_that_contradicts_the_symbol_is_refused_when_the_claim_is_made(symbol, low, high, message):
    with pytest.raises(ModelError, match=message):
        cp.Parameter(symbol, low, high)
