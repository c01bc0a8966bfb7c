"""A textbook plant as a textbook writes it: linearised about its operating point (given, the
rest solved for, as a recorded step, in the user's own variables), a saturation's equilibrium
decided by cases with each case's region, and a final value whose horizon the Jacobian does not
give."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

import controlproofs as cp

v, z, u, d, v_r, x = sp.symbols("v z u d v_r x", real=True)
m, c, k_p, k_i, U, k = sp.symbols("m c k_p k_i U k", positive=True)
s = cp.s


@pytest.fixture(scope="module")
def car():
    """A car's speed with quadratic drag under PI about its cruising speed."""
    plant = cp.Plant((v,), ((u - c * v**2 + d) / m,), u, d, (m, c), name="car")
    return cp.close_loop(plant, cp.Law(k_p * (v_r - v) + k_i * z, (k_p, k_i), ((z, v_r - v),), inputs=(v_r,),
                                       name="PI law"))


PARAMS = [cp.Parameter(m, 1, 2), cp.Parameter(c, sp.Rational(1, 10), sp.Rational(1, 2)), cp.Parameter(k_p, 1, 3),
          cp.Parameter(k_i, sp.Rational(1, 2), 2), cp.Parameter(v_r, 1, 3)]


def test_the_operating_point_is_solved_for_and_recorded_in_the_users_variables(car):
    cruising = cp.operating_point(car, {v: v_r})
    assert cruising.point() == {v: v_r, z: c * v_r**2 / k_i, d: 0}
    texts = [step.text for step in cruising.steps[-3:]]
    assert texts[0].startswith("Analyse about the operating point $v = v_r$")
    assert cruising.steps[-1].expr == sp.Eq(u, c * v_r**2)  # the input that holds it
    assert cruising.states == car.states and cruising.rhs == car.rhs
    poly = cp.derive_characteristic_polynomial(cruising)
    assert sp.expand(poly["char_poly"] - (m * s**2 + (2 * c * v_r + k_p) * s + k_i)) == 0
    assert "about the operating point $v = v_r$" in poly.steps[0].text


@pytest.mark.parametrize("claimed", ["m*s**2 + (2*c*v_r + k_p)*s + k_i"])
def test_a_claim_about_the_operating_point_passes_and_the_origins_polynomial_fails_both_halves(car, claimed):
    cruising = cp.operating_point(car, {v: v_r})
    poly = cp.derive_characteristic_polynomial(cruising)

    def claim(form):
        return cp.make_claim("car/cruise", "about $v = v_r$ the loop's polynomial is " + f"${form}$", cruising,
                             results=[poly], parameters=PARAMS,
                             quantities=[("char_poly", poly["char_poly"], form, cp.CharacteristicPolynomial(s),
                                          cp.Comparison.POLYNOMIAL)])

    assert cp.check_claim(claim(claimed), draws=4).passed
    for false in ("m*s**2 + k_p*s + k_i", "m*s**2 + (c*v_r + k_p)*s + k_i"):
        q = cp.check_claim(claim(false), draws=4).quantities[0]
        assert q.symbolic.status.value == "refuted" and q.numeric.status.value == "failed", false


def test_an_operating_point_that_is_no_equilibrium_or_names_no_state_is_refused(car):
    with pytest.raises(cp.DerivationError, match="no equilibrium"):
        cp.operating_point(car, {v: v_r, z: 0})
    with pytest.raises(cp.InputError, match="neither a state nor the disturbance"):
        cp.operating_point(car, {"speed": 3})
    with pytest.raises(cp.InputError, match="give the states"):
        cp.operating_point(car, {})
    pendulum = cp.close_loop(cp.Plant((x,), (sp.sin(x) + u + d,), u, d), cp.Law(sp.Integer(0)))
    with pytest.raises(cp.DerivationError, match="equilibria|no equilibrium"):
        cp.operating_point(pendulum, {d: 0})


@pytest.fixture(scope="module")
def clipped():
    """``x' = sat_U(k (r - x)) - x``: the clip is active or not at rest, by case."""
    r = sp.Symbol("r", positive=True)
    plant = cp.Plant((x,), (cp.saturate(u, U) - x + d,), u, d, (U,), name="clipped lag")
    return cp.close_loop(plant, cp.Law(k * (r - x), (k,), inputs=(r,))), r


def test_a_saturations_equilibrium_is_decided_by_cases_with_each_region(clipped):
    loop, r = clipped
    rest = cp.derive_equilibrium(loop)
    value = rest["x"]
    assert isinstance(value, sp.Piecewise)
    cases = [step.text for step in rest.steps if step.text.startswith("Case ")]
    assert len(cases) >= 2
    at = {U: 1, k: 2, r: 3, d: 0}  # k (r - x) > U at rest: clipped, x = U + d
    assert value.xreplace(at) == 1
    at = {U: 10, k: 2, r: 3, d: 0}  # unclipped: x = k r/(k + 1)
    assert value.xreplace(at) == 2


def test_a_claim_on_the_unclipped_case_is_proved_where_its_region_implies_it(clipped):
    loop, r = clipped
    rest = cp.derive_equilibrium(loop)
    params = [cp.Parameter(k, 1, 2), cp.Parameter(r, sp.Rational(1, 2), 1), cp.Parameter(U, 3, 4),
              cp.Parameter(d, sp.Rational(-1, 2), sp.Rational(1, 2))]
    region = sp.And(U > k * r + 1, d < 1, d > -1)

    def claim(form):
        return cp.make_claim("clip/rest", f"unclipped, the lag rests at ${form}$", loop, results=[rest],
                             parameters=params, region=region,
                             quantities=[("x_inf", rest["x"], form, cp.FinalValue(x))])

    assert cp.check_claim(claim("(k*r + d)/(k + 1)"), draws=4).passed
    q = cp.check_claim(claim("(k*r - d)/(k + 1)"), draws=4).quantities[0]
    assert q.symbolic.status.value == "refuted" and q.numeric.status.value == "failed"


def test_a_final_value_on_a_saturated_run_waits_for_the_simulation_to_settle():
    plant = cp.Plant((x,), (cp.saturate(u, U) + d,), u, d, (U,), name="clipped integrator")
    loop = cp.close_loop(plant, cp.Law(-k * x, (k,)))
    params = {"k": 10.0, "U": 1.0, "d": 0.5, "x_0": 50.0}  # the Jacobian's rate 10 says 2 s; the clip takes 50
    rng = np.random.default_rng(0)
    right = cp.FinalValue(x).measure(loop, d / k, params, rng)
    assert right.error <= 1e-6, right.detail
    assert cp.FinalValue(x).measure(loop, 2 * d / k, params, rng).error > 1e-6
    short = cp.FinalValue(x, horizon=sp.Integer(2)).measure(loop, d / k, params, rng)
    assert short.error > 0.5 and short.detail.startswith("x(2)")  # a horizon the claim set is kept


def test_a_piece_is_taken_only_where_the_region_selects_it():
    from controlproofs.pieces import resolve_pieces

    a, b = sp.symbols("a b", real=True)
    pieces = sp.Piecewise((1, a > 0), (2, b > 0), (3, True))
    assert resolve_pieces(pieces, [b]) == pieces  # b > 0 holds, but a > 0 may hold first
    assert resolve_pieces(pieces, [b, -a]) == 2  # a > 0 is ruled out: the second piece
    assert resolve_pieces(pieces, [a]) == 1
    same = sp.Piecewise((b + 1, a > 0), (b + 1, b > 0), (0, True))
    assert resolve_pieces(same, [b]) == b + 1  # the earlier piece has the same value
