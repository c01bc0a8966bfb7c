"""A claim passes only on both halves: a quantity with no numeric check makes its claim
"symbolic only" in every output, counted apart; a transfer function, a DC gain and a
high-frequency gain have a numeric check of their own (the loop's frequency response)."""

from __future__ import annotations

import json

import numpy as np
import pytest
import sympy as sp

import controlproofs as cp
from controlproofs.render import render_check_entry, render_check_summary
from controlproofs.report import summarize, verdict_dict

s = sp.Symbol("s")
x, u, d, r = sp.symbols("x u d r", real=True)
k = sp.Symbol("k", positive=True)


@pytest.fixture(scope="module")
def loop():
    """``x' = u + d`` under ``u = k (r - x)``: from ``r`` to ``u`` the gain is ``k s/(s + k)``."""
    return cp.close_loop(cp.Plant((x,), (u + d,), u, d), cp.Law(k * (r - x), (k,), inputs=(r,)))


def _claim(loop, check, claimed="k*s/(s + k)", name="G_ru"):
    derived = sp.cancel(loop.transfer_function("u", "r").to_expr())
    return cp.make_claim("mine/tf", "from r to u the loop passes k s/(s + k)", loop,
                         parameters=[cp.Parameter(k, 1, 3), cp.Parameter(r, -1, 1)],
                         quantities=[cp.quantity(name, derived, claimed, check)])


def test_a_quantity_without_a_numeric_check_is_symbolic_only_in_every_output(loop):
    verdict = cp.check_claim(_claim(loop, None), draws=3)
    assert verdict.symbolic.value == "proved"
    assert not verdict.passed and verdict.symbolic_only and verdict.outcome == "symbolic only"
    entry = json.loads(json.dumps(verdict_dict(verdict)))
    assert entry["passed"] is False and entry["symbolic_only"] is True and entry["outcome"] == "symbolic only"
    text = render_check_entry(entry)
    assert text.startswith("SYMBOLIC ONLY") and "G_ru has no numeric check" in text
    summary = summarize([entry])
    assert summary["passed"] == 0 and summary["symbolic_only"] == 1 and summary["failed"] == 0
    assert render_check_summary(summary) == "0 of 1 claims passed, 1 symbolic only\n"
    from controlproofs.writers.common import verdict_line, verdict_word

    assert "symbolic only" in verdict_line(entry) and verdict_word(entry) == "proved, symbolic only"


def test_a_transfer_function_with_its_frequency_response_check_passes_on_both_halves(loop):
    verdict = cp.check_claim(_claim(loop, cp.FrequencyResponse("u", "r")), draws=3)
    assert verdict.passed and not verdict.symbolic_only and verdict.outcome == "passed"


@pytest.mark.parametrize("false", ["2*k*s/(s + k)", "-k*s/(s + k)", "k*s/(s + 2*k)", "k/(s + k)", "k*s/(s - k)"])
def test_a_false_transfer_function_is_rejected_by_each_half_on_its_own(loop, false):
    claim = _claim(loop, cp.FrequencyResponse("u", "r"), claimed=false)
    verdict = cp.check_claim(claim, draws=3)
    q = verdict.quantities[0]
    assert q.symbolic.status.value == "refuted"
    assert q.numeric.status.value == "failed"
    assert not verdict.passed and not verdict.symbolic_only


@pytest.mark.parametrize("at,right,wrongs", [(0, "0", ["k", "1"]), (sp.oo, "k", ["2*k", "0", "-k"])])
def test_a_dc_and_a_high_frequency_gain_are_measured_on_the_loop(loop, at, right, wrongs):
    check = cp.FrequencyResponse("u", "r", at=at)
    rng = np.random.default_rng(0)
    assert check.measure(loop, sp.sympify(right), {"k": 2.0, "r": 0.3}, rng).error <= check.tolerance
    for wrong in wrongs:
        assert check.measure(loop, sp.sympify(wrong).subs("k", k), {"k": 2.0, "r": 0.3}, rng).error > check.tolerance


def test_a_check_that_fails_names_the_frequency_and_both_values(loop):
    check = cp.FrequencyResponse("u", "r")
    m = check.measure(loop, 2 * k * s / (s + k), {"k": 2.0}, np.random.default_rng(1))
    assert m.error > 0.5 and m.detail.startswith("at w = ") and "candidate" in m.detail


def test_a_check_on_an_unknown_channel_is_refused_by_name(loop):
    with pytest.raises(cp.ModelError, match="'v' is not an output"):
        cp.FrequencyResponse("v", "r").measure(loop, k, {"k": 2.0}, np.random.default_rng(0))
