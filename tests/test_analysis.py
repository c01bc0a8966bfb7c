"""Analyses against a catalogue of systems with known answers."""

import pytest
import sympy as sp

import controlproofs as cp
from controlproofs import DerivationError, Law, Plant, close_loop, s
from controlproofs.analysis.conditions import normalize_condition, simplify_given

x1, x2, v, d, u = sp.symbols("x1 x2 v d u", real=True)
k1, k2, k_p, k_d, tau, T_a, D, mu = sp.symbols("k1 k2 k_p k_d tau T_a D mu", positive=True)
DOUBLE = Plant((x1, x2), (x2, u + d), u, d, name="double integrator")
SCALAR = Plant((v,), (u + d,), u, d, name="scalar plant")


def test_characteristic_polynomial_of_a_double_integrator():
    loop = close_loop(DOUBLE, Law(-k1 * x1 - k2 * x2, (k1, k2)))
    poly = cp.derive_characteristic_polynomial(loop)["char_poly"]
    assert sp.expand(poly - (s ** 2 + k2 * s + k1)) == 0


def test_denominators_are_cleared():
    loop = close_loop(DOUBLE, Law(-(k_p * x1 + k_d * x2) / tau, (k_p, k_d, tau)))
    poly = cp.derive_characteristic_polynomial(loop)["char_poly"]
    assert sp.expand(poly - (tau * s ** 2 + k_d * s + k_p)) == 0


def test_eigenvalues_are_a_multiset():
    eig = cp.derive_eigenvalues((s + 1) ** 2 * (s + 2))["eigenvalues"]
    assert sorted(eig) == [-2, -1, -1]


@pytest.mark.parametrize("poly,region,expected", [
    (s ** 2 + sp.Symbol("a", real=True) * s + sp.Symbol("b", real=True), sp.true,
     (sp.Symbol("a", real=True) > 0) & (sp.Symbol("b", real=True) > 0)),
    (T_a * tau * s ** 3 + tau * s ** 2 + sp.Symbol("kd", real=True) * s + k_p, sp.true,
     sp.Symbol("kd", real=True) > T_a * k_p),
])
def test_routh_hurwitz(poly, region, expected):
    got = cp.derive_hurwitz(poly, region=region)["hurwitz"]
    assert normalize_condition(got) == normalize_condition(expected)


def test_routh_hurwitz_fourth_order_matches_the_textbook():
    a = sp.symbols("a0:5", positive=True)
    poly = sum(a[i] * s ** i for i in range(5))
    column = cp.derive_hurwitz(poly)["routh_column"]
    # first column of the Routh array for a4 s^4 + ... + a0
    b1 = (a[3] * a[2] - a[4] * a[1]) / a[3]
    c1 = (b1 * a[1] - a[3] * a[0]) / b1
    assert [sp.simplify(x - y) for x, y in zip(column, [a[4], a[3], b1, c1, a[0]])] == [0] * 5


def test_routh_degenerate_first_column():
    """s^3 + s^2 + s + 1 = (s + 1)(s^2 + 1): a row of zeros, roots on the imaginary axis."""
    result = cp.derive_hurwitz(s ** 3 + s ** 2 + s + 1)
    assert result["hurwitz"] is sp.false
    assert any("row of zeros" in step.text for step in result.steps)


def test_equilibrium_and_amplitude():
    loop = close_loop(SCALAR, Law(-k_p * v, (k_p,)))
    assert cp.derive_equilibrium(loop)["v"] == d / k_p
    omega = sp.Symbol("omega", positive=True)
    amp = cp.derive_amplitude(loop, v, D, omega)["amplitude"]
    assert sp.simplify(amp - D / sp.sqrt(k_p ** 2 + omega ** 2)) == 0


def test_ultimate_bounds():
    loop = close_loop(SCALAR, Law(-k_p * v, (k_p,)))
    exact = cp.bound_ultimate(loop, D)
    assert exact["bound"] == D / k_p and exact["decay_rate"] == k_p
    assert sp.simplify(cp.bound_ultimate_lyapunov(loop, D, mu)["lyapunov_bound"] - D / (mu * k_p)) == 0


def test_no_bound_for_an_unstable_loop():
    with pytest.raises(DerivationError, match="not positive"):
        cp.bound_ultimate(close_loop(SCALAR, Law(k_p * v, (k_p,))), D)


def test_singular_perturbation_of_the_double_integrator():
    loop = close_loop(DOUBLE, Law(-(k_p * x1 + k_d * x2) / tau, (k_p, k_d, tau)))
    reduced = cp.reduce_singular_perturbation(loop, tau)
    x1_0 = cp.initial_value(x1)
    assert sp.simplify(reduced["x1_reduced"] - x1_0 * sp.exp(-k_p * cp.t / k_d)) == 0
    assert sp.simplify(reduced["manifold"] / (k_p * x1 + k_d * x2)).is_number
    assert reduced["order"] == 1


def test_peak_of_a_decaying_signal():
    loop = close_loop(SCALAR, Law(-v / tau, (tau,)))
    peak = cp.derive_peak(loop, loop.control)
    assert peak["peak"] == sp.Abs(cp.initial_value(v)) / tau


def test_simplify_inside_the_region():
    kd = sp.Symbol("k_d", real=True)
    assert simplify_given(sp.Abs(1 / (1 + kd)), [kd + 1]) == 1 / (kd + 1)


def test_feedforward_cancels_the_drag():
    m, b, u_fb = sp.Symbol("m", positive=True), sp.Symbol("b", positive=True), sp.Symbol("u_fb", real=True)
    ff = cp.derive_feedforward(Plant((v,), ((u - b * v * sp.Abs(v) + d) / m,), u, d, (m, b)), u_fb)
    assert ff["u_ff"] == b * v * sp.Abs(v)
    assert ff.plant.parameters == (m,)


def test_a_static_loop_has_no_mode():
    """A plant that is a gain (SymPy's TransferFunction(6, 1, s)) closed by feedback: no state,
    characteristic polynomial 1, no eigenvalue, stable; its loop from r is the gain 6/7."""
    from controlproofs.bridge import feedback

    loop = feedback(cp.Plant.from_transfer_function(sp.Integer(6)))
    poly = cp.derive_characteristic_polynomial(loop)
    assert poly["char_poly"] == 1 and poly["A"].shape == (0, 0)
    assert cp.derive_eigenvalues(poly["char_poly"])["eigenvalues"] == sp.Tuple()
    assert cp.derive_hurwitz(poly["char_poly"])["hurwitz"] is sp.true
    assert sp.cancel(loop.transfer_function("y", "r").to_expr() - sp.Rational(6, 7)) == 0


def test_eigenvalues_name_what_they_take_and_why_roots_are_missing():
    from controlproofs.bridge import feedback

    loop = feedback(cp.Plant.from_transfer_function(1 / (cp.s + 1)))
    with pytest.raises(cp.InputError, match=r"takes a characteristic polynomial in s .* not a ClosedLoop"):
        cp.derive_eigenvalues(loop)
    a0 = sp.Symbol("a0")
    with pytest.raises(cp.DerivationError, match=r"found 1 of the 10 roots .*parameters \(a0\) has in general no "
                                                 r"roots in radicals; give them numbers"):
        cp.derive_eigenvalues(a0 * cp.s ** 10 + 2 * cp.s ** 2 + cp.s)
    roots = cp.derive_eigenvalues(3 * cp.s ** 6 + 2 * cp.s ** 2 + cp.s)["eigenvalues"]  # numbers: every root
    assert any(isinstance(r, sp.CRootOf) for r in roots)  # 3 s^5 + 2 s + 1 has none in radicals
    values = [complex(r.evalf(20)) for r in roots]
    assert len(roots) == 6 and all(abs(3 * z ** 6 + 2 * z ** 2 + z) < 1e-12 for z in values)
    assert len({round(z.real, 9) + 1j * round(z.imag, 9) for z in values}) == 6  # six distinct roots
