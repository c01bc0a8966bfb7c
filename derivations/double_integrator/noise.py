"""Noise through a differentiator: measuring x1 + n with n = a sin(omega t).

Differentiating multiplies the noise amplitude by omega; the derivative term of a PD law passes
k2 a omega to u, the whole law a sqrt(k1^2 + k2^2 omega^2).
"""

import sympy as sp

from controlproofs import (DifferentiatedNoise, Law, Parameter, claim, close_loop, derive_noise_through_law,
                           make_claim, rate, t)

from .plant import double_integrator, x1, x2

k1, k2, a, omega = sp.symbols("k1 k2 a omega", positive=True)
y = sp.Symbol("y", real=True)


@claim("double-integrator/differentiator-noise")
def differentiator_noise():
    loop = close_loop(double_integrator(), Law(-k1 * x1 - k2 * x2, (k1, k2), name="PD law"))
    noise = a * sp.sin(omega * t)
    result = derive_noise_through_law(-k1 * y - k2 * rate(y), y, rate(y), noise, omega, k2)
    check = dict(measured=x1, rate_of=x2, noise=noise, omega=omega)
    return make_claim(
        "double-integrator/differentiator-noise",
        "differentiating x1 + a sin(omega t) multiplies the noise by omega: k2 a omega reaches u through the "
        "derivative term, a sqrt(k1^2 + k2^2 omega^2) through the whole PD law",
        loop, results=[result],
        parameters=[Parameter(k1, 0.5, 4.0), Parameter(k2, 0.5, 4.0), Parameter(a, 1e-3, 0.1), Parameter(omega, 5.0, 50.0)],
        quantities=[("gain", result["gain"], "omega", DifferentiatedNoise(**check, part="gain")),
                    ("u_noise", result["u_noise"], "k2*a*omega", DifferentiatedNoise(**check, part="derivative")),
                    ("u_noise_total", result["u_noise_total"], "a*sqrt(k1**2 + k2**2*omega**2)",
                     DifferentiatedNoise(**check, part="law"))])
