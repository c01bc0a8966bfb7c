"""Prose that carries maths: read as written, typeset, never evaluated, and refused with the place
it stands when it cannot be read."""

from __future__ import annotations

import pytest
import sympy as sp

import controlproofs as cp
from controlproofs.prose import ProseError, check, forms, maths, plain, read, split
from controlproofs.typeset import mathml_body


def parts(text: str) -> list:
    return [p.get("latex", p.get("text")) for p in forms(text)["parts"]]


@pytest.mark.parametrize("written, typeset", [
    ("$u_fb = -k_p v - k_d v'$", r"u_{fb} = - k_{p} v - k_{d} \dot{v}"),
    ("$tau -> 0$", r"\tau \to 0"),
    ("$v' = (d - k_p v)/(1 + k_d)$", r"\dot{v} = \frac{d - k_{p} v}{1 + k_{d}}"),  # kept as written, 1 + k_d
    ("$m x'' + c x' = u$", r"m \ddot{x} + c \dot{x} = u"),
    ("$x1_0 + x2_0/k$", r"x_{1,0} + \frac{x_{2,0}}{k}"),
    ("$0 < k_d < 1$", r"0 < k_{d} < 1"),
    ("$|d| <= D$", r"\left|{d}\right| \leq D"),
    ("$xi_i' = lambda_i xi_i$", r"\dot{\xi}_{\mathrm{i}} = \lambda_{i} \xi_{i}"),
])
def test_maths_in_prose_is_typeset_as_written(written, typeset):
    assert parts(written) == [typeset]


def test_text_and_maths_alternate_and_a_terminal_sees_the_dollars_dropped():
    assert split("v -> $d/k_p$ as $t -> oo$") == [(False, "v -> "), (True, "d/k_p"), (False, " as "), (True, "t -> oo")]
    assert plain("stable iff $k_d > -1$") == "stable iff k_d > -1"
    assert forms("no maths here")["parts"] == [{"text": "no maths here"}]


def test_a_function_of_ones_own_keeps_its_name():
    assert "<mi>G</mi>" in forms("$G(s) = C (s I - A)^(-1) B$")["parts"][0]["mathml"]
    assert "<msub><mi>sat</mi><mi>U</mi></msub>" in forms("$sat_U(x)$")["parts"][0]["mathml"]


@pytest.mark.parametrize("bad, reason", [
    ("stable iff $k_d > -1", r"statement: unbalanced \$"),
    ("$x + $", "cannot read"),
    ("$__import__('os').system('true')$", "cannot read"),
    ("$" + "x + " * 200 + "x$", "longer than"),
    ("$x.real$", "is not maths"),
    ("$f(x=1)$", "cannot read|is not maths"),
])
def test_prose_that_cannot_be_read_is_refused_with_where_it_stands(bad, reason):
    with pytest.raises(ProseError, match=reason):
        check(bad, "first-order/p: statement")


def test_a_claim_with_unreadable_prose_is_a_derivation_error_naming_it():
    k = sp.Symbol("k", positive=True)
    x, u, d = sp.symbols("x u d", real=True)
    loop = cp.close_loop(cp.Plant((x,), (u + d,), u, d), cp.Law(-k * x, (k,)))
    with pytest.raises(cp.DerivationError, match=r"mine/x: statement.*unbalanced"):
        cp.make_claim("mine/x", "the rate is $-k x", loop, parameters=[cp.Parameter(k, 1.0, 2.0)])


def test_code_builds_prose_maths_that_reads_back():
    v_dot, k_p = sp.Symbol("v_dot"), sp.Symbol("k_p")
    assert maths(sp.Eq(v_dot, -k_p ** 2, evaluate=False)) == "$v' = -k_p^2$"
    for expr in (sp.Symbol("x2_0") / 3, sp.sqrt(k_p) + 1, sp.Abs(v_dot), -k_p * sp.Symbol("tau") ** 2):
        written = maths(expr)
        assert len(forms(written)["parts"]) == 1  # one piece of maths, nothing left as text
        assert sp.simplify(read(written[1:-1]) - expr) == 0  # and it reads back as the expression


def test_brackets_around_one_line_are_not_stretched_and_fractions_keep_theirs():
    b, k = sp.symbols("b k_d")
    flat = mathml_body(sp.sign(b))
    assert flat.count('stretchy="false"') == 2 and 'lspace="0"' in flat
    tall = mathml_body(k * (1 + 1 / b))  # a bracket around a fraction stretches to its height
    assert "<mfrac>" in tall and 'stretchy="false"' not in tall


def test_equations_side_by_side_have_no_tuple_brackets_and_subscripts_keep_their_comma():
    from controlproofs.report import math_forms

    x1, x2, k = sp.symbols("x1 x2 k")
    one = math_forms(sp.Tuple(sp.Eq(0, -k * x1)))  # a one-tuple was shown as ( 0 = -k x1 , )
    assert one == math_forms(sp.Eq(0, -k * x1)) and r"\left(" not in one["latex"]
    two = math_forms(sp.Tuple(sp.Eq(x1, 1), sp.Eq(x2, 2)))
    assert two["latex"] == r"x_{1} = 1,\quad x_{2} = 2" and "(" not in two["mathml"]
    assert mathml_body(sp.Symbol("x2_0")) == "<msub><mi>x</mi><mrow><mn>2</mn><mo>,</mo><mn>0</mn></mrow></msub>"
