"""The relay: $u = -k sign(x_1)$ conserves energy, so the orbits are closed (unlike twisting)."""

import sympy as sp

from controlproofs import (Conserved, Law, Parameter, claim, close_loop, derive_energy, figure, make_claim,
                           phase_portrait)

from .plant import double_integrator, x1, x2

k = sp.Symbol("k", positive=True)


@claim("double-integrator/relay")
def relay():
    loop = close_loop(double_integrator(), Law(-k * sp.sign(x1), (k,), name="relay law"))
    energy = derive_energy(loop, x1, x2)
    return make_claim(
        "double-integrator/relay", "the energy $x_2^2/2 + k |x_1|$ is conserved: periodic orbits, infinitely many "
        "crossings, no convergence", loop, results=[energy], parameters=[Parameter(k, 0.5, 4.0)],
        quantities=[("energy", energy["energy"], "x2**2/2 + k*Abs(x1)", Conserved(x1, x2))])


@figure("double-integrator/relay")
def portrait():
    loop = close_loop(double_integrator(), Law(-k * sp.sign(x1), (k,), name="relay law"))
    return phase_portrait("double-integrator/relay", "relay $u = -k sign(x_1)$ ($k = 1$): closed orbits of constant energy",
                          loop, {"k": 1.0}, [{"x1": a, "x2": 0.0} for a in (0.3, 0.7, 1.2)], t_end=9.0)
