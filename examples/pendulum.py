"""A pendulum balanced upright under PD: $theta'' = (g/l) sin(theta) + u$, linearised about the top.

The top is an unstable equilibrium: the linearisation $theta'' = (g/l) theta$ has a root in the
right half-plane. PD, $u = -k_p theta - k_d theta'$, stabilises it if and only if $k_d > 0$ and
$k_p > g/l$: the proportional gain must beat gravity. Run it with ``controlproofs check --derivations examples/``.
"""

import functools

import sympy as sp

from controlproofs import (CharacteristicPolynomial, Comparison, Eigenvalues, Law, Parameter, Plant, StabilityCondition,
                           claim, close_loop, derive_characteristic_polynomial, derive_eigenvalues, derive_hurwitz,
                           figure, make_claim, phase_portrait, s)

theta, omega, u, d = sp.symbols("theta omega u d", real=True)
g, l = sp.symbols("g l", positive=True)


def linearised() -> Plant:
    """The pendulum near the top: sin(theta) ~ theta."""
    full = (sp.sin(theta) * g / l + u + d)
    rhs = full.subs(sp.sin(theta), sp.series(sp.sin(theta), theta, 0, 2).removeO())
    return Plant((theta, omega), (omega, rhs), u, d, (g, l), "pendulum linearised about the top")


@functools.cache
def pd_loop(gp, gd):
    return close_loop(linearised(), Law(-gp * theta - gd * omega, (gp, gd), name="PD law"))


@claim("examples/pendulum/open-loop")
def open_loop():
    loop = close_loop(linearised(), Law(sp.Integer(0), name="no control"))
    poly = derive_characteristic_polynomial(loop)
    eig = derive_eigenvalues(poly["char_poly"])
    return make_claim(
        "examples/pendulum/open-loop", "without control the top is unstable: the eigenvalues are $sqrt(g/l)$ and $-sqrt(g/l)$", loop,
        results=[poly, eig], parameters=[Parameter(g, 9.0, 10.0), Parameter(l, 0.2, 2.0)],
        quantities=[("eigenvalues", eig["eigenvalues"], "[sqrt(g/l), -sqrt(g/l)]", Eigenvalues(), Comparison.MULTISET)])


@claim("examples/pendulum/pd-hurwitz")
def pd_hurwitz():
    gp, gd = sp.symbols("k_p k_d", real=True)
    loop = pd_loop(gp, gd)
    poly = derive_characteristic_polynomial(loop)
    stable = derive_hurwitz(poly["char_poly"])
    return make_claim(
        "examples/pendulum/pd-hurwitz", "PD balances the pendulum if and only if $k_d > 0$ and $k_p > g/l$", loop,
        results=[poly, stable],
        parameters=[Parameter(g, 9.0, 10.0), Parameter(l, 0.2, 2.0), Parameter(gp, -10.0, 60.0),
                    Parameter(gd, -3.0, 6.0)],
        quantities=[("char_poly", poly["char_poly"], "s**2 + k_d*s + k_p - g/l", CharacteristicPolynomial(s),
                     Comparison.POLYNOMIAL),
                    ("hurwitz", stable["hurwitz"], "(k_d > 0) & (k_p > g/l)", StabilityCondition(),
                     Comparison.CONDITION)])


@figure("examples/pendulum")
def portrait():
    gp, gd = sp.symbols("k_p k_d", positive=True)
    return phase_portrait("examples/pendulum", "the linearised pendulum under PD ($g/l = 10$, $k_p = 20$, $k_d = 4$): "
                          "every start returns to the top", pd_loop(gp, gd), {"g": 10.0, "l": 1.0, "k_p": 20.0, "k_d": 4.0},
                          [{"theta": a, "omega": b} for a, b in ((0.3, 0.0), (-0.2, 1.0), (0.0, -1.5))], t_end=5.0)
