"""Proportional-integral control of the first-order plant: $u_fb = -k_p v - k_i z$, $z' = v$."""

import functools

import sympy as sp

from controlproofs import (compare_responses, figure, get_claim, CharacteristicPolynomial, Comparison, FinalValue, Law, Parameter, StabilityCondition,
                           SteadyAmplitude, claim, close_loop, derive_amplitude, derive_characteristic_polynomial,
                           derive_equilibrium, derive_hurwitz, make_claim, s)

from .feedforward import feedback_plant

v, z, d = sp.symbols("v z d", real=True)
k_p, k_i, D, omega = sp.symbols("k_p k_i D omega", positive=True)


def pi_loop(kp: sp.Symbol = k_p, ki: sp.Symbol = k_i):
    """The PI loop, with the integral of v as the state z."""
    return close_loop(feedback_plant(), Law(-kp * v - ki * z, (kp, ki), ((z, v),), name="PI law"))


@functools.cache
def stability(kp: sp.Symbol = k_p, ki: sp.Symbol = k_i):
    poly = derive_characteristic_polynomial(pi_loop(kp, ki))
    return poly, derive_hurwitz(poly["char_poly"])


@claim("first-order/pi/constant-disturbance")
def constant_disturbance():
    loop = pi_loop()
    rest = derive_equilibrium(loop, stability()[1])
    return make_claim("first-order/pi/constant-disturbance", "a constant $d$ is rejected: $v -> 0$, $z -> d/k_i$", loop,
                      results=[rest], parameters=[Parameter(k_p, 1.0, 4.0), Parameter(k_i, 0.5, 4.0), Parameter(d, -2.0, 2.0)],
                      quantities=[("v_inf", rest["v"], "0", FinalValue(v)), ("z_inf", rest["z"], "d/k_i", FinalValue(z))])


@claim("first-order/pi/eigenvalues")
def eigenvalues():
    kp, ki = sp.symbols("k_p k_i", real=True)
    poly, hurwitz = stability(kp, ki)
    return make_claim(
        "first-order/pi/eigenvalues", "the PI loop is stable if and only if $k_p > 0$ and $k_i > 0$", pi_loop(kp, ki),
        results=[poly, hurwitz], parameters=[Parameter(kp, -2.0, 4.0), Parameter(ki, -2.0, 4.0)],
        quantities=[("char_poly", poly["char_poly"], "s**2 + k_p*s + k_i", CharacteristicPolynomial(s), Comparison.POLYNOMIAL),
                    ("hurwitz", hurwitz["hurwitz"], "(k_p > 0) & (k_i > 0)", StabilityCondition(), Comparison.CONDITION)])


@claim("first-order/pi/time-varying")
def time_varying():
    loop = pi_loop()
    amp = derive_amplitude(loop, v, D, omega)
    return make_claim(
        "first-order/pi/time-varying", "a time-varying $d$ is only ultimately bounded: $v$ keeps a steady amplitude",
        loop, results=[amp],
        parameters=[Parameter(k_p, 1.0, 4.0), Parameter(k_i, 0.5, 4.0), Parameter(D, 0.1, 2.0), Parameter(omega, 0.3, 3.0)],
        quantities=[("amplitude", amp["amplitude"], "D*omega/sqrt((k_i - omega**2)**2 + k_p**2*omega**2)", SteadyAmplitude(v))])


@figure("first-order/pi")
def responses():
    from .p import p_loop

    p_final = get_claim("first-order/p/constant-disturbance").quantity("v_inf").derived
    pi_final = get_claim("first-order/pi/constant-disturbance").quantity("v_inf").derived
    values = {k_p: 2.0, k_i: 2.0, d: 1.0}
    return compare_responses(
        "first-order/pi", "a constant $d = 1$ from $v = 0$ ($k_p = 2$, $k_i = 2$): P settles at $d/k_p$, PI rejects it",
        "v", [("P", p_loop(), {"k_p": 2.0}, {"v": 0.0}, 1.0),
              ("PI", pi_loop(), {"k_p": 2.0, "k_i": 2.0}, {"v": 0.0, "z": 0.0}, 1.0)], t_end=8.0,
        levels=[(f"P: derived $v_\\infty = {sp.latex(p_final, fold_short_frac=True)}$", float(p_final.subs(values))),
                (f"PI: derived $v_\\infty = {sp.latex(pi_final)}$", float(pi_final.subs(values)))])
