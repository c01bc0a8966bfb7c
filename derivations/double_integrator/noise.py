"""Noise through a differentiator: measuring $x_1 + n$ with $n = a sin(omega t)$.

Differentiating multiplies the noise amplitude by $omega$; the derivative term of a PD law passes
$k_2 a omega$ to $u$, the whole law $a sqrt(k_1^2 + k_2^2 omega^2)$.
"""

import sympy as sp

from controlproofs import (derived_curves, figure, get_claim, DifferentiatedNoise, Law, Parameter, claim, close_loop, derive_noise_through_law,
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
        "differentiating $x_1 + a sin(omega t)$ multiplies the noise by $omega$: $k_2 a omega$ reaches $u$ through "
        "the derivative term, $a sqrt(k_1^2 + k_2^2 omega^2)$ through the whole PD law",
        loop, results=[result],
        parameters=[Parameter(k1, 0.5, 4.0), Parameter(k2, 0.5, 4.0), Parameter(a, 1e-3, 0.1), Parameter(omega, 5.0, 50.0)],
        quantities=[("gain", result["gain"], "omega", DifferentiatedNoise(**check, part="gain")),
                    ("u_noise", result["u_noise"], "k2*a*omega", DifferentiatedNoise(**check, part="derivative")),
                    ("u_noise_total", result["u_noise_total"], "a*sqrt(k1**2 + k2**2*omega**2)",
                     DifferentiatedNoise(**check, part="law"))])


@figure("double-integrator/differentiator-noise")
def noise_figure():
    import numpy as np

    claim = get_claim("double-integrator/differentiator-noise")
    k_1, amplitude = 1.0, 0.01

    def sampled(values, frequency):
        """The PD law on the sampled noise, its derivative by finite differences."""
        ts = np.linspace(0.0, 4 * np.pi / frequency, 4001)
        n = amplitude * np.sin(frequency * ts)
        return float(np.max(np.abs(-k_1 * n - values["k2"] * np.gradient(n, ts))))

    return derived_curves(
        "double-integrator/differentiator-noise", "noise $n = a sin(omega t)$ ($a = 0.01$, $k_1 = 1$) through the PD "
        "law: the amplitude in $u$ grows like $k_2 a omega$", claim.quantity("u_noise_total").derived, omega,
        np.geomspace(0.1, 100.0, 61), {"k1": k_1, "a": amplitude}, (k2, (0.5, 1.0, 2.0)), r"noise frequency $\omega$",
        "amplitude of the noise in $u$", sampled, measured_label="sampled")
