"""A claimed form from the derivation's own code: a SymPy object, or text longer than an answer
may be; a decimal in a claim is refused with the rule named."""

from __future__ import annotations

import pytest
import sympy as sp

import controlproofs as cp

x1, x2, x3, u, d = sp.symbols("x1 x2 x3 u d", real=True)
a, b, c = sp.symbols("a b c", real=True)


@pytest.fixture(scope="module")
def third():
    plant = cp.Plant((x1, x2, x3), (x2, x3, u + d), u, d, name="triple integrator")
    loop = cp.close_loop(plant, cp.Law(-a * x1 - b * x2 - c * x3, (a, b, c)))
    poly = cp.derive_characteristic_polynomial(loop)
    return loop, poly, cp.derive_hurwitz(poly["char_poly"])


def _claim(third, claimed):
    loop, poly, hurwitz = third
    return cp.make_claim("mine/third", "stable under the Routh-Hurwitz conditions", loop, results=[poly, hurwitz],
                         parameters=[cp.Parameter(s, -1, 4) for s in (a, b, c)],
                         quantities=[("hurwitz", hurwitz["hurwitz"], claimed, cp.StabilityCondition(),
                                      cp.Comparison.CONDITION)])


def test_a_sympy_object_is_claimed_as_it_is_and_checked_on_both_halves(third):
    claimed = third[2]["hurwitz"]
    assert not isinstance(claimed, str)
    verdict = cp.check_claim(_claim(third, claimed), draws=3)
    assert verdict.passed


def test_a_false_sympy_object_is_rejected_by_each_half(third):
    verdict = cp.check_claim(_claim(third, sp.And(a > 0, b > 0, c > 0)), draws=5)
    q = verdict.quantities[0]
    assert q.symbolic.status.value == "refuted" and q.numeric.status.value == "failed"


def test_text_longer_than_an_answer_may_be_is_read_in_a_claim(third):
    long = " & ".join([str(third[2]["hurwitz"])] * 40)
    assert len(long) > 1000
    assert cp.check_claim(_claim(third, long), draws=2).symbolic.value == "proved"
    with pytest.raises(cp.ExpressionError, match="longer than 1000"):
        cp.parse_expression(long, {"a": a, "b": b, "c": c})


@pytest.mark.parametrize("claimed,message", [
    ("a > 0.5 & b*c > a", "0.5 is a decimal"),
    (sp.And(a > sp.Float(0.5), b * c > a), "has a float"),
    (sp.And(a > 0, sp.Symbol("q", real=True) > 0), "unknown name"),
])
def test_a_decimal_or_an_unknown_name_in_a_claim_is_refused_by_rule(third, claimed, message):
    with pytest.raises(cp.ExpressionError, match=message):
        _claim(third, claimed)
