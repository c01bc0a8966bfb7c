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
