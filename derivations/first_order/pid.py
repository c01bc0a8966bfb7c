"""PID control of the first-order plant: $u_fb = -k_p v - k_i z - k_d v'$, $z' = v$.

As for PD, the $v'$ term is absorbed on the left; the integral is a state. The loop then looks
like PI with the disturbance scaled by $1/(1 + k_d)$.
"""

import functools

import sympy as sp

from controlproofs import (figure, pole_locus, CharacteristicPolynomial, Comparison, FinalValue, Law, MatchesTrajectory, Parameter,
                           StabilityCondition, SteadyAmplitude, claim, close_loop, derive_amplitude,
                           derive_characteristic_polynomial, derive_equilibrium, derive_hurwitz, make_claim, rate, s)

from .feedforward import feedback_plant

v, z, d = sp.symbols("v z d", real=True)
k_d = sp.Symbol("k_d", real=True)
k_p, k_i, D, omega = sp.symbols("k_p k_i D omega", positive=True)
STABLE = k_d > -1


def pid_loop(kp: sp.Symbol = k_p, ki: sp.Symbol = k_i):
    law = Law(-kp * v - ki * z - k_d * rate(v), (kp, ki, k_d), ((z, v),), name="PID law")
    return close_loop(feedback_plant(), law)


@functools.cache
def stability(kp: sp.Symbol = k_p, ki: sp.Symbol = k_i):
    poly = derive_characteristic_polynomial(pid_loop(kp, ki))
    return poly, derive_hurwitz(poly["char_poly"], region=STABLE)


GAINS = [Parameter(k_p, 1.0, 4.0), Parameter(k_i, 0.5, 4.0), Parameter(k_d, -0.5, 2.0)]


@claim("first-order/pid/closed-loop")
def closed_loop():
    loop = pid_loop()
    return make_claim("first-order/pid/closed-loop", "with the integral as a state, $v' = (d - k_p v - k_i z)/(1 + k_d)$",
                      loop, region=loop.solvable,
                      parameters=[Parameter(k_p, 1.0, 4.0), Parameter(k_i, 0.5, 4.0), Parameter(k_d, -3.0, 3.0)],
                      quantities=[("v_dot", loop.rate(v), "(d - k_p*v - k_i*z)/(1 + k_d)", MatchesTrajectory(v))])


@claim("first-order/pid/constant-disturbance")
def constant_disturbance():
    loop = pid_loop()
    rest = derive_equilibrium(loop, stability()[1])
    return make_claim("first-order/pid/constant-disturbance", "a constant $d$ is rejected: $v -> 0$", loop,
                      results=[rest], region=STABLE, parameters=GAINS + [Parameter(d, -2.0, 2.0)],
                      quantities=[("v_inf", rest["v"], "0", FinalValue(v))])


@claim("first-order/pid/eigenvalues")
def eigenvalues():
    kp, ki = sp.symbols("k_p k_i", real=True)
    poly, hurwitz = stability(kp, ki)
    return make_claim(
        "first-order/pid/eigenvalues", "with $k_d > -1$ the PID loop is stable if and only if $k_p > 0$ and $k_i > 0$", pid_loop(kp, ki),
        results=[poly, hurwitz], region=STABLE,
        parameters=[Parameter(kp, -2.0, 4.0), Parameter(ki, -2.0, 4.0), Parameter(k_d, -0.9, 3.0)],
        quantities=[("char_poly", poly["char_poly"], "(1 + k_d)*s**2 + k_p*s + k_i", CharacteristicPolynomial(s),
                     Comparison.POLYNOMIAL),
                    ("hurwitz", hurwitz["hurwitz"], "(k_p > 0) & (k_i > 0)", StabilityCondition(), Comparison.CONDITION)])


@claim("first-order/pid/time-varying")
def time_varying():
    loop = pid_loop()
    amp = derive_amplitude(loop, v, D, omega, STABLE)
    return make_claim(
        "first-order/pid/time-varying", "a time-varying $d$ is ultimately bounded, not rejected", loop, results=[amp],
        region=STABLE, parameters=GAINS + [Parameter(D, 0.1, 2.0), Parameter(omega, 0.3, 3.0)],
        quantities=[("amplitude", amp["amplitude"], "D*omega/sqrt((k_i - (1 + k_d)*omega**2)**2 + k_p**2*omega**2)",
                     SteadyAmplitude(v))])


@figure("first-order/pid")
def poles():
    import numpy as np

    return pole_locus("first-order/pid", "the eigenvalues of the PID loop ($k_p = 2$, $k_d = 0.5$) as $k_i$ grows from "
                      "$0.05$ to $20$: both stay in the left half-plane for every $k_i > 0$", pid_loop(),
                      {"k_p": 2.0, "k_d": 0.5}, "k_i", tuple(float(x) for x in np.geomspace(0.05, 20.0, 40)))
