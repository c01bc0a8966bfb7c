"""Velocity-only feedback: $u = -k x_2$, so $x_2 -> 0$ but $x_1$ stops wherever it is.

Reading: the lecture's law "$u = -k_1 x_1 - k_2 x_2'$" is garbled; its conclusion ("$x_2 -> 0$ ... $x_1$ is
constant") is velocity-only feedback, which is what is derived here.
"""

import functools

import sympy as sp

from controlproofs import (Comparison, Eigenvalues, FinalValue, Law, Parameter, claim, close_loop,
                           derive_characteristic_polynomial, derive_eigenvalues, derive_free_response, derive_limits,
                           figure, initial_value, make_claim, phase_portrait)

from .plant import double_integrator, x1, x2

k = sp.Symbol("k", positive=True)
x1_0, x2_0 = initial_value(x1), initial_value(x2)


@functools.cache
def velocity_loop():
    return close_loop(double_integrator(), Law(-k * x2, (k,), name="velocity-only law"))


@claim("double-integrator/velocity-only/limit")
def limit():
    loop = velocity_loop()
    solution = derive_free_response(loop)
    limits = derive_limits(solution, ["x1", "x2"])
    return make_claim(
        "double-integrator/velocity-only/limit",
        "$x_2 -> 0$ and $x_1 -> x1_0 + x2_0/k$: the origin is reached only from the line $x1_0 + x2_0/k = 0$",
        loop, results=[solution, limits],
        parameters=[Parameter(k, 0.5, 4.0), Parameter(x1_0, -2.0, 2.0), Parameter(x2_0, -2.0, 2.0)],
        quantities=[("x1_inf", limits["x1_inf"], "x1_0 + x2_0/k", FinalValue(x1)),
                    ("x2_inf", limits["x2_inf"], "0", FinalValue(x2))],
        notes=["$x_1$ keeps the value $x1_0 + x2_0/k$: only initial states on the line $x1_0 + x2_0/k = 0$ reach the origin."])


@claim("double-integrator/velocity-only/eigenvalues")
def eigenvalues():
    loop = velocity_loop()
    poly = derive_characteristic_polynomial(loop)
    eig = derive_eigenvalues(poly["char_poly"])
    return make_claim(
        "double-integrator/velocity-only/eigenvalues", "the eigenvalues are $0$ and $-k$: a line of equilibria",
        loop, results=[poly, eig], parameters=[Parameter(k, 0.5, 4.0)],
        quantities=[("eigenvalues", eig["eigenvalues"], "[0, -k]", Eigenvalues(), Comparison.MULTISET)])


@figure("double-integrator/velocity-only")
def portrait():
    starts = [{"x1": a, "x2": b} for a, b in ((1.0, 1.0), (-1.0, 1.5), (0.5, -1.0), (-1.5, 1.5))]
    return phase_portrait("double-integrator/velocity-only", "$u = -k x_2$ ($k = 1$): $x_2 -> 0$, $x_1$ stops at $x1_0 + x2_0/k$",
                          velocity_loop(), {"k": 1.0}, starts, t_end=8.0,
                          curves=[(r"$x_1 + x_2/k = 0$: reaches the origin", "-x1", (-1.5, 1.5))])
