"""Position-only feedback: $u = -k x_1$, harmonic motion that never reaches the origin.

The lecture's argument: with $r = sqrt(k x_1^2 + x_2^2)$ and $tan(theta) = x_2/(sqrt(k) x_1)$, $r$ is
constant and $theta$ turns at the constant rate $-sqrt(k)$ (using $sec(theta)^2 = 1 + tan(theta)^2$).
"""

import functools

import sympy as sp

from controlproofs import (Comparison, Eigenvalues, Law, Parameter, Period, RateAlongFlow, claim, classify_stability,
                           close_loop, derive_characteristic_polynomial, derive_eigenvalues, derive_polar, figure,
                           make_claim, phase_portrait)

from .plant import double_integrator, x1, x2

k = sp.Symbol("k", positive=True)
GAIN = [Parameter(k, 0.5, 4.0)]


@functools.cache
def position_loop():
    return close_loop(double_integrator(), Law(-k * x1, (k,), name="position-only law"))


@claim("double-integrator/position-only/polar")
def polar():
    loop = position_loop()
    p = derive_polar(loop, x1, x2, sp.sqrt(k))
    return make_claim(
        "double-integrator/position-only/polar",
        "$r = sqrt(k x_1^2 + x_2^2)$ is constant and $theta$ turns at $-sqrt(k)$: harmonic motion that never reaches "
        "the origin",
        loop, results=[p], parameters=GAIN, definitions={"r": p["r"]},
        quantities=[("r_dot", p["r_dot"], "0", RateAlongFlow(p["r"])),
                    ("theta_dot", p["theta_dot"], "-sqrt(k)", RateAlongFlow(p["theta"], angle=True)),
                    ("period", p["period"], "2*pi/sqrt(k)", Period(x1))])


@claim("double-integrator/position-only/eigenvalues")
def eigenvalues():
    loop = position_loop()
    poly = derive_characteristic_polynomial(loop)
    eig = derive_eigenvalues(poly["char_poly"])
    stable = classify_stability(eig["eigenvalues"])
    return make_claim(
        "double-integrator/position-only/eigenvalues", "the eigenvalues are $i sqrt(k)$ and $-i sqrt(k)$: not "
        "asymptotically stable for any $k$", loop, results=[poly, eig, stable], parameters=GAIN,
        quantities=[("eigenvalues", eig["eigenvalues"], "[I*sqrt(k), -I*sqrt(k)]", Eigenvalues(), Comparison.MULTISET)])


@figure("double-integrator/position-only")
def portrait():
    return phase_portrait("double-integrator/position-only", "$u = -k x_1$ ($k = 2$): ellipses, never the origin",
                          position_loop(), {"k": 2.0}, [{"x1": a, "x2": 0.0} for a in (0.5, 1.0, 1.5)], t_end=4.5)
