"""A mass-spring-damper under PID control: $m x'' + c x' + k x = u + d$, $u = -k_p x - k_i z - k_d x'$, $z' = x$.

An example of one's own derivations, outside the lecture: a plant and a law of its own, closed by
substitution, with the characteristic polynomial, the Hurwitz condition, the rest under a constant
load (the integral removes the offset) and the steady amplitude under a bounded sinusoidal load.
Run it with ``controlproofs check --derivations examples/``.
"""

import functools

import sympy as sp

from controlproofs import (CharacteristicPolynomial, Comparison, FinalValue, Law, Parameter, Plant, StabilityCondition,
                           SteadyAmplitude, claim, close_loop, derive_amplitude, derive_characteristic_polynomial,
                           derive_equilibrium, derive_hurwitz, figure, make_claim, s, time_responses)

SECTION = "Examples: a course's own derivations"

x, v, z, u, d = sp.symbols("x v z u d", real=True)
m, c, k = sp.symbols("m c k", positive=True)
k_p, k_i, k_d = sp.symbols("k_p k_i k_d", positive=True)
D, omega = sp.symbols("D omega", positive=True)
PLANT_PARAMETERS = [Parameter(m, 0.5, 2.0), Parameter(c, 0.1, 1.0), Parameter(k, 0.5, 2.0)]
GAINS = [Parameter(k_p, 0.5, 4.0), Parameter(k_i, 0.1, 1.0), Parameter(k_d, 1.0, 4.0)]


def plant() -> Plant:
    return Plant((x, v), (v, (u + d - c * v - k * x) / m), u, d, (m, c, k), "mass-spring-damper")


@functools.cache
def pid_loop(gp=k_p, gi=k_i, gd=k_d):
    return close_loop(plant(), Law(-gp * x - gi * z - gd * v, (gp, gi, gd), ((z, x),), name="PID law"))


@functools.cache
def stability(gp=k_p, gi=k_i):
    poly = derive_characteristic_polynomial(pid_loop(gp, gi))
    return poly, derive_hurwitz(poly["char_poly"])


@claim("examples/mass-spring-damper/hurwitz")
def hurwitz():
    gp, gi = sp.symbols("k_p k_i", real=True)
    poly, stable = stability(gp, gi)
    return make_claim(
        "examples/mass-spring-damper/hurwitz",
        "the PID loop has the characteristic polynomial $m s^3 + (c + k_d) s^2 + (k + k_p) s + k_i$ and "
        "is stable if and only if $k_i > 0$ and $(c + k_d) (k + k_p) > m k_i$", pid_loop(gp, gi), results=[poly, stable],
        parameters=PLANT_PARAMETERS + [Parameter(gp, -2.0, 4.0), Parameter(gi, -1.0, 3.0), Parameter(k_d, 0.5, 3.0)],
        quantities=[("char_poly", poly["char_poly"], "m*s**3 + (c + k_d)*s**2 + (k + k_p)*s + k_i",
                     CharacteristicPolynomial(s), Comparison.POLYNOMIAL),
                    ("hurwitz", stable["hurwitz"], "(k_i > 0) & ((c + k_d)*(k + k_p) > m*k_i)", StabilityCondition(),
                     Comparison.CONDITION)])


STABLE = (c + k_d) * (k + k_p) > m * k_i


@claim("examples/mass-spring-damper/constant-load")
def constant_load():
    loop = pid_loop()
    rest = derive_equilibrium(loop, stability()[1])
    return make_claim(
        "examples/mass-spring-damper/constant-load", "under a constant load $d$ the integral removes the offset: "
        "$x -> 0$, and $z -> d/k_i$ carries the load", loop, results=[rest], region=STABLE,
        parameters=PLANT_PARAMETERS + GAINS + [Parameter(d, -2.0, 2.0)],
        quantities=[("x_inf", rest["x"], "0", FinalValue(x)), ("z_inf", rest["z"], "d/k_i", FinalValue(z))])


@claim("examples/mass-spring-damper/bounded-load")
def bounded_load():
    loop = pid_loop()
    amp = derive_amplitude(loop, x, D, omega, STABLE)
    return make_claim(
        "examples/mass-spring-damper/bounded-load", "under a bounded load $d = D sin(omega t)$ the position "
        "stays bounded, with the steady amplitude $D omega/|k_i - (c + k_d) omega^2 + i omega (k + k_p - m omega^2)|$", loop,
        results=[amp], region=STABLE, parameters=PLANT_PARAMETERS + GAINS + [Parameter(D, 0.1, 2.0),
                                                                             Parameter(omega, 0.3, 3.0)],
        quantities=[("amplitude", amp["amplitude"],
                     "D*omega/sqrt((k_i - (c + k_d)*omega**2)**2 + omega**2*(k + k_p - m*omega**2)**2)",
                     SteadyAmplitude(x))])


@figure("examples/mass-spring-damper")
def responses():
    return time_responses("examples/mass-spring-damper", "mass-spring-damper under PID ($m = 1$, $c = 0.2$, $k = 1$, "
                          "$k_p = 2$, $k_d = 2$) and a constant load $d = 1$, from rest: the integral removes the offset",
                          pid_loop(), {"m": 1.0, "c": 0.2, "k": 1.0, "k_p": 2.0, "k_d": 2.0}, "k_i", (0.2, 0.5, 1.0),
                          "x", {"x": 0.0, "v": 0.0, "z": 0.0}, 1.0, t_end=30.0)
