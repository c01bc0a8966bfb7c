"""The super-twisting law: on the sliding variable $sigma = x_2 + c x_1$.

The law is $u = -c x_2 - k_1 sqrt(|sigma|) sign(sigma) + phi$ with $phi' = -k_2 sign(sigma)$.

Reading: the lecture never shows its $phi$; this is the standard sliding-mode reading of
"present, past and future". With $|d'| <= L$ and gains meeting Levant's sufficient condition,
$sigma$ reaches 0 in finite time and stays, $phi -> -d$, and then $x_1 -> 0$, $x_2 -> 0$ at rate $c$.
The perturbed condition is cited (Levant, 1993), not derived, and checked numerically. The popular
tuning $k_1 = 1.5 sqrt(L)$, $k_2 = 1.1 L$ lies outside it: it is supported by simulation only.
"""

import functools

import sympy as sp

from controlproofs import (Comparison, Law, Parameter, SlidingLimit, SufficientCondition, audit_holds_at,
                           cite_condition, claim, close_loop, derive_sliding_set, figure, make_claim, phase_portrait,
                           t)

from .plant import double_integrator, x1, x2

c, k1, k2, L = sp.symbols("c k1 k2 L", positive=True)
phi = sp.Symbol("phi", real=True)
sigma = x2 + c * x1
LEVANT = (k2 > L) & (k1 ** 2 >= 4 * L * (k2 + L) / (k2 - L))


@functools.cache
def super_twisting_loop():
    law = Law(-c * x2 - k1 * sp.sqrt(sp.Abs(sigma)) * sp.sign(sigma) + phi, (c, k1, k2),
              ((phi, -k2 * sp.sign(sigma)),), name="super-twisting law")
    return close_loop(double_integrator(), law)


@claim("double-integrator/super-twisting")
def super_twisting():
    loop = super_twisting_loop()
    sliding = derive_sliding_set(loop, sigma, phi)
    cited = cite_condition(LEVANT, "A. Levant, Int. J. Control 58(6), 1993",
                           "It is sufficient, not necessary; it is checked below by simulation under the adversarial "
                           "disturbance $d' = L sign(sigma)$.")
    popular = audit_holds_at("the popular tuning $k_1 = 1.5 sqrt(L)$, $k_2 = 1.1 L$ meets Levant's condition", LEVANT,
                             {k1: sp.Rational(3, 2) * sp.sqrt(L), k2: sp.Rational(11, 10) * L})
    return make_claim(
        "double-integrator/super-twisting",
        "with $|d'| <= L$ and gains meeting Levant's condition, $sigma$ reaches $0$ in finite time and stays, "
        "$phi -> -d$, then $x_1 -> 0$ and $x_2 -> 0$ at the rate $c$", loop, results=[sliding, cited],
        parameters=[Parameter(c, 0.5, 2.0), Parameter(L, 0.2, 1.0), Parameter(k1, 1.0, 12.0), Parameter(k2, 0.1, 3.0)],
        definitions={"sigma": sigma},
        quantities=[("phi_inf", sliding["phi_inf"], "-d", SlidingLimit(phi, sigma, L, given=LEVANT)),
                    ("condition", cited["condition"], "(k2 > L) & (k1**2 >= 4*L*(k2 + L)/(k2 - L))",
                     SufficientCondition(sigma, L), Comparison.CONDITION)],
        audit=[popular],
        notes=["The popular tuning $k_1 = 1.5 sqrt(L)$, $k_2 = 1.1 L$ needs $k_1^2 >= 84 L$ to meet the condition at "
               "$k_2 = 1.1 L$; it converges in simulation (the figure shows it) but is not covered by the proof.",
               "On $sigma = 0$, $x_1' = -c x_1$: $x_1$ and $x_2$ tend to $0$ at the rate $c$."])


@figure("double-integrator/super-twisting")
def portrait():
    params = {"c": 1.0, "k1": 1.5, "k2": 1.1, "L": 1.0}
    return phase_portrait("double-integrator/super-twisting", "super-twisting, $d = sin(t)$ ($c = 1$, $k_1 = 1.5$, $k_2 = 1.1$): reach $sigma = 0$, "
                          "then slide to the origin", super_twisting_loop(), params,
                          [{"x1": 1.0, "x2": 0.0}, {"x1": -1.0, "x2": 1.0}], t_end=10.0, disturbance=sp.sin(t),
                          curves=[(r"$\sigma = x_2 + c x_1 = 0$", "-c*x1", (-1.0, 1.0))])
