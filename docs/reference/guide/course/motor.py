"""Speed control of a DC motor: $J w' = -b w + K u + d$ under PI, $u = -k_p w - k_i z$, $z' = w$.

The integral state $z$ removes the offset a constant load $d$ leaves under P control; the loop is
stable exactly when $k_i > 0$ and $b + K k_p > 0$.
"""

import functools

import sympy as sp

from controlproofs import (CharacteristicPolynomial, Comparison, FinalValue, Law, Parameter, Plant, StabilityCondition,
                           claim, close_loop, derive_characteristic_polynomial, derive_equilibrium, derive_hurwitz,
                           figure, make_claim, s, time_responses)

# the symbols: states and signals real, the physical constants positive
w, z, u, d = sp.symbols("w z u d", real=True)
J, b, K = sp.symbols("J b K", positive=True)
k_p, k_i = sp.symbols("k_p k_i", positive=True)
MOTOR = [Parameter(J, 0.5, 2.0), Parameter(b, 0.1, 1.0), Parameter(K, 0.5, 2.0)]


def motor() -> Plant:
    """The plant: its states, their rates, the input, the disturbance and the parameters."""
    return Plant((w,), ((-b * w + K * u + d) / J,), u, d, (J, b, K), name="DC motor")


@functools.cache
def pi_loop(gp=k_p, gi=k_i):
    """The loop is built by substitution: the law's integral state z, with z' = w, joins the states."""
    return close_loop(motor(), Law(-gp * w - gi * z, (gp, gi), ((z, w),), name="PI law"))


@claim("motor/pi/hurwitz")
def hurwitz():
    # a stability condition is decided with the gains of either sign: real, not positive
    gp, gi = sp.symbols("k_p k_i", real=True)
    loop = pi_loop(gp, gi)
    poly = derive_characteristic_polynomial(loop)
    stable = derive_hurwitz(poly["char_poly"])
    return make_claim(
        "motor/pi/hurwitz",
        "the PI loop has the characteristic polynomial $J s^2 + (b + K k_p) s + K k_i$ and is stable if and only "
        "if $k_i > 0$ and $b + K k_p > 0$",
        loop, results=[poly, stable],
        parameters=MOTOR + [Parameter(gp, -2.0, 4.0), Parameter(gi, -1.0, 3.0)],
        quantities=[("char_poly", poly["char_poly"], "J*s**2 + (b + K*k_p)*s + K*k_i", CharacteristicPolynomial(s),
                     Comparison.POLYNOMIAL),
                    ("hurwitz", stable["hurwitz"], "(k_i > 0) & (b + K*k_p > 0)", StabilityCondition(),
                     Comparison.CONDITION)],
        title="Stability of the PI loop")  # the heading in the notes (else "Hurwitz", from the id)


@claim("motor/pi/constant-load")
def constant_load():
    loop = pi_loop()
    rest = derive_equilibrium(loop)
    return make_claim(
        "motor/pi/constant-load",
        "under a constant load $d$ the speed returns to $w -> 0$, and the integral carries the load: "
        "$z -> d/(K k_i)$",
        loop, results=[rest], parameters=MOTOR + [Parameter(k_p, 0.5, 3.0), Parameter(k_i, 0.2, 2.0),
                                                  Parameter(d, -1.0, 1.0)],
        quantities=[("w_inf", rest["w"], "0", FinalValue(w)), ("z_inf", rest["z"], "d/(K*k_i)", FinalValue(z))])


@figure("motor/pi")
def responses():
    return time_responses("motor/pi", "the motor under PI ($J = 1$, $b = 0.2$, $K = 1$, $k_p = 1$) and a constant "
                          "load $d = 1$, from rest: the larger $k_i$, the sooner the speed returns to $0$",
                          pi_loop(), {"J": 1.0, "b": 0.2, "K": 1.0, "k_p": 1.0}, "k_i", (0.2, 0.5, 1.0), "w",
                          {"w": 0.0, "z": 0.0}, 1.0, t_end=25.0)
