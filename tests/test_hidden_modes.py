"""A factor common to a transfer function's numerator and denominator is a mode of the system:
realised as given, named in a step with its stability, counted by every stability verdict, and
removed only by a minimal realisation asked for."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from sympy.physics.control import TransferFunction

import controlproofs as cp
from optional import Optional

s = sp.Symbol("s")
k = sp.Symbol("k", real=True)
control = Optional("control", reason="python-control is an optional extra: pip install 'controlproofs[control]'")


def _eigenvalues(plant):
    J = sp.Matrix([[sp.diff(f, x) for x in plant.states] for f in plant.rhs])
    values = (complex(v) for v in J.subs({p: 1 for p in J.free_symbols}).eigenvals(multiple=True))
    return sorted(values, key=lambda z: (z.real, z.imag))


@pytest.mark.parametrize("num,den,stable", [
    ([1, -1], [1, 4, -5], False),           # (s - 1)/((s - 1)(s + 5)): an unstable mode hidden
    ([1, 1], [1, 2, 1], True),              # (s + 1)/(s + 1)**2: a stable one
    ([1, 0, 1], [1, 2, 1, 2], False),       # (s**2 + 1)/((s**2 + 1)(s + 2)): an undamped pair
    ([1, 3, 2], [1, 6, 11, 6], True),       # (s + 1)(s + 2)/((s + 1)(s + 2)(s + 3)): two at once
])
def test_the_denominator_is_realised_as_given_as_python_control_keeps_it(num, den, stable):
    G = TransferFunction(sp.Poly(num, s).as_expr(), sp.Poly(den, s).as_expr(), s)
    plant = cp.Plant.from_transfer_function(G)
    theirs = sorted((complex(p) for p in control.tf(num, den).poles()), key=lambda z: (round(z.real, 9), z.imag))
    assert len(plant.states) == len(den) - 1
    assert len(cp.Plant.from_transfer_function(control.tf(num, den)).states) == len(den) - 1
    assert np.allclose(_eigenvalues(plant), theirs, atol=1e-9)
    hidden = [step.text for step in plant.steps if "common to numerator and denominator" in step.text]
    assert hidden and all(("not stable" in text) != stable for text in hidden)
    verdict = cp.classify_stability(sp.Matrix([[sp.diff(f, x) for x in plant.states]
                                               for f in plant.rhs]).eigenvals(multiple=True))
    assert verdict["asymptotically_stable"] == stable


def test_a_loop_around_a_hidden_unstable_mode_is_never_stable():
    plant = cp.Plant.from_transfer_function(TransferFunction(s - 1, s**2 + 4 * s - 5, s))
    loop = cp.close_loop(plant, cp.Law(-k * plant.states[0], (k,)))
    poly = cp.derive_characteristic_polynomial(loop)["char_poly"]
    assert sp.factor(poly).has(s - 1)
    assert cp.derive_hurwitz(poly)["hurwitz"] == sp.false
    minimal = cp.close_loop(cp.Plant.from_transfer_function(TransferFunction(s - 1, s**2 + 4 * s - 5, s),
                                                            minimal=True), cp.Law(-k * sp.Symbol("y", real=True), (k,)))
    assert cp.derive_hurwitz(cp.derive_characteristic_polynomial(minimal)["char_poly"])["hurwitz"] != sp.false


def test_a_minimal_realisation_is_given_only_when_asked_and_says_what_it_removes():
    G = TransferFunction(s - 1, s**2 + 4 * s - 5, s)
    plant = cp.Plant.from_transfer_function(G, minimal=True)
    assert len(plant.states) == 1 and _eigenvalues(plant) == [-5]
    removed = [step.text for step in plant.steps if step.text.startswith("Minimal realisation")]
    assert len(removed) == 1 and "$s = 1$" in removed[0] and "not stable" in removed[0]


def test_a_coprime_function_names_no_hidden_mode_and_a_symbolic_one_is_left_to_its_parameters():
    assert not any("common to" in step.text for step in cp.Plant.from_transfer_function(1 / (s + 2)).steps)
    a = sp.Symbol("a", real=True)
    plant = cp.Plant.from_transfer_function(TransferFunction(s + a, (s + a) * (s + 2), s))
    text = next(step.text for step in plant.steps if "common to" in step.text)
    assert "$s = -a$" in text and "as the parameters decide" in text
    assert len(plant.states) == 2


@pytest.mark.parametrize("sign", [-1, 1])
def test_a_sympy_feedback_has_the_states_of_its_blocks_and_no_more(sign):
    """SymPy's ``Feedback(G1, G2).doit()`` multiplies in a copy of G1's denominator; realised by
    interconnection, the loop has the two blocks' states, as python-control's ``feedback`` has."""
    from sympy.physics.control import Feedback

    G1, G2 = TransferFunction(1, s + 1, s), TransferFunction(3, s**2 + 2 * s + 5, s)
    plant = cp.Plant.from_transfer_function(Feedback(G1, G2, sign))
    assert len(plant.states) == 3
    assert not any("common to" in step.text for step in plant.steps)
    theirs = control.feedback(control.tf([1], [1, 1]), control.tf([3], [1, 2, 5]), sign)
    assert np.allclose(_eigenvalues(plant), sorted((complex(p) for p in theirs.poles()),
                                                   key=lambda z: (round(z.real, 9), z.imag)), atol=1e-9)


def test_the_common_factors_of_sympys_own_sixth_order_case_are_decided_quickly():
    """SymPy's ``test_TransferFunction_functions`` builds this function; seeking a shared factor by
    the gcd in ``s`` over the field of its five parameters ran past 90 s. There is none: the
    denominator is realised as given, all eight states."""
    a2, p, k_, wn, zeta = sp.symbols("a2 p k wn zeta")
    quad = s**2 + 2 * s * wn * zeta + wn**2
    G = TransferFunction(k_**2 * (a2 * s + p)**2 * quad**2 + (a2 * p - s)**2 * quad**2 + (a2 * s + p)**2,
                         (a2 * s + p)**2 * quad**3, s)
    with cp.limits.time_limit(20, "the test's own bound"):
        plant = cp.Plant.from_transfer_function(G)
    assert len(plant.states) == 8
    assert not any("common to" in step.text for step in plant.steps)


@pytest.mark.parametrize("shared,other", [
    (sp.Symbol("a2") * s + sp.Symbol("p"), s**2 + 3 * s + 1),                          # linear, two parameters
    (s**2 + 2 * sp.Symbol("zeta") * sp.Symbol("w") * s + sp.Symbol("w")**2, s + 4),   # a parametric pair
    (s + sp.sqrt(2), s + 1),                                                           # a radical: the field's gcd
    (s + sp.Rational(1, 3) * sp.Symbol("q"), (s + 1) / sp.Symbol("q")),                # a ratio of parameters
])
def test_a_shared_factor_with_parameters_is_found_whatever_its_coefficients(shared, other):
    G = TransferFunction(sp.expand(shared * (s - 7)), sp.expand(shared * other * (s + 9)), s)
    plant = cp.Plant.from_transfer_function(G)
    hidden = [step.text for step in plant.steps if "common to numerator and denominator" in step.text]
    assert len(hidden) == 1
    degree = sp.Poly(sp.expand(shared * other * (s + 9)), s).degree()
    assert len(plant.states) == degree
    values = {x: sp.Rational(3, 2) for x in (shared * other).free_symbols - {s}}
    J = sp.Matrix([[sp.diff(f, x) for x in plant.states] for f in plant.rhs]).subs(plant.disturbance, 0)
    ours = sp.Poly(J.subs(values).charpoly(s).as_expr(), s)
    theirs = sp.Poly(sp.expand(shared * other * (s + 9)).subs(values), s)
    assert sp.simplify(ours.as_expr() - (theirs.monic()).as_expr()) == 0


def test_a_coprime_function_is_not_given_a_shared_factor_by_its_parameters():
    a, b = sp.symbols("a b")
    plant = cp.Plant.from_transfer_function(TransferFunction(a * (s + b), a * (s + 2) * (s + b + 1), s))
    assert not any("common to" in step.text for step in plant.steps)
