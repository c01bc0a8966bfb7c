"""Actuator limits: saturation, a lag and a delay.

Saturation turns high gain into a sliding-mode law; a first-order actuator lag removes the damping
as $tau -> 0$ and, on the double integrator, bounds the usable gains by Routh-Hurwitz; a pure delay
caps the gain at $pi/(2 h)$.
"""

import functools

import numpy as np
import sympy as sp

from controlproofs import (figure, pole_locus, CharacteristicPolynomial, Comparison, DelayStability, LayerInvariance, Law, Parameter, Plant,
                           SecondOrderParameter, StabilityCondition, claim, close_loop, delayed, derive_characteristic_polynomial,
                           derive_delay_limit, derive_hurwitz, derive_saturated_high_gain, derive_second_order_form,
                           make_claim, s, saturate)

from ..double_integrator.plant import d, double_integrator, u, x1, x2

tau, k_p, k_d, U, D, T_a, h = sp.symbols("tau k_p k_d U D T_a h", positive=True)
v, ua = sp.symbols("v ua", real=True)
sigma = k_p * x1 + k_d * x2


@functools.cache
def saturated_loop():
    return close_loop(double_integrator(), Law(saturate(-sigma / tau, U), (k_p, k_d, tau, U), name="saturated high-gain law"))


@claim("actuator/saturation")
def saturation():
    loop = saturated_loop()
    sat = derive_saturated_high_gain(loop, sigma, tau, U, D, x1, x2)
    common = dict(sigma=sigma, position=x1, velocity=x2, scale=k_d ** 2 * U / k_p ** 2, U=U, D=D, tau=tau)
    return make_claim(
        "actuator/saturation", "as $tau -> 0$, $sat_U(-(k_p x_1 + k_d x_2)/tau) -> -U sign(k_p x_1 + k_d x_2)$: it slides "
        "where $U > D + k_p |x_2|/k_d$, on the surface for $|x_1| < k_d^2 (U - D)/k_p^2$", loop, results=[sat],
        parameters=[Parameter(k_p, 0.5, 2.0), Parameter(k_d, 0.5, 2.0), Parameter(U, 1.0, 3.0), Parameter(D, 0.1, 0.8),
                    Parameter(tau, 1e-3, 1e-2)],
        quantities=[("slide_condition", sat["slide_condition"], "U > D + k_p*Abs(x2)/k_d",
                     LayerInvariance(mode="condition", **common), Comparison.CONDITION),
                    ("region", sat["region"], "k_d**2*(U - D)/k_p**2", LayerInvariance(mode="region", **common))])


def lag_plant() -> Plant:
    return Plant((v, ua), (ua + d, (-ua + u) / T_a), u, d, (T_a,), name="first-order plant with actuator lag")


@claim("actuator/bandwidth-first-order")
def bandwidth_first_order():
    loop = close_loop(lag_plant(), Law(-v / tau, (tau,), name="high-gain law"))
    poly = derive_characteristic_polynomial(loop)
    form = derive_second_order_form(poly["char_poly"])
    return make_claim(
        "actuator/bandwidth-first-order", "with an actuator lag $T_a$ the damping vanishes as $tau -> 0$: "
        "$zeta = sqrt(tau/T_a)/2$, so oscillation and overshoot grow", loop, results=[poly, form],
        parameters=[Parameter(tau, 0.01, 1.0), Parameter(T_a, 0.05, 1.0)],
        quantities=[("char_poly", poly["char_poly"], "T_a*tau*s**2 + tau*s + 1", CharacteristicPolynomial(s),
                     Comparison.POLYNOMIAL),
                    ("zeta", form["zeta"], "sqrt(tau/T_a)/2", SecondOrderParameter("zeta"))])


@functools.cache
def lagged_double_integrator(kd: sp.Symbol = k_d):
    plant = Plant((x1, x2, ua), (x2, ua + d, (-ua + u) / T_a), u, d, (T_a,), name="double integrator with actuator lag")
    return close_loop(plant, Law(-(k_p * x1 + kd * x2) / tau, (k_p, kd, tau), name="high-gain PD law"))


@claim("actuator/bandwidth-double-integrator")
def bandwidth_double_integrator():
    kd = sp.Symbol("k_d", real=True)  # the stability condition is decided with k_d of either sign
    loop = lagged_double_integrator(kd)
    poly = derive_characteristic_polynomial(loop)
    hurwitz = derive_hurwitz(poly["char_poly"])
    return make_claim(
        "actuator/bandwidth-double-integrator", "Routh-Hurwitz: with $k_p > 0$, the loop is stable for every $tau$ if and "
        "only if $k_d > T_a k_p$, while the fast poles' frequency grows like $sqrt(k_d/(T_a tau))$", loop, results=[poly, hurwitz],
        parameters=[Parameter(k_p, 0.5, 3.0), Parameter(kd, -1.0, 3.0), Parameter(T_a, 0.1, 2.0), Parameter(tau, 0.01, 1.0)],
        quantities=[("char_poly", poly["char_poly"], "T_a*tau*s**3 + tau*s**2 + k_d*s + k_p", CharacteristicPolynomial(s),
                     Comparison.POLYNOMIAL),
                    ("hurwitz", hurwitz["hurwitz"], "k_d > T_a*k_p", StabilityCondition(), Comparison.CONDITION)])


@claim("actuator/delay")
def delay():
    y, entry = delayed(v, h)
    loop = close_loop(Plant((v,), (u + d,), u, d, name="first-order plant"),
                      Law(-y / tau, (tau,), delays=(entry,), name="high-gain law on the delayed measurement"))
    limit = derive_delay_limit(1 / tau, h)
    return make_claim(
        "actuator/delay", "$v' = -v(t - h)/tau$ is stable if and only if $h/tau < pi/2$: a delay caps the usable gain "
        "at $pi/(2 h)$",
        loop, results=[limit], parameters=[Parameter(h, 0.05, 0.5), Parameter(tau, 0.1, 1.0)],
        quantities=[("gain_limit", limit["gain_limit"], "pi/(2*h)", DelayStability(tau, h))])


@figure("actuator/poles")
def poles():
    return pole_locus("actuator/poles", "poles of the high-gain PD loop with an actuator lag ($k_p = 1$, $k_d = 1$, $T_a = 0.5$) as "
                      "$tau$ falls from 1 to 0.001: the fast pair's frequency grows, the damping vanishes",
                      lagged_double_integrator(), {"k_p": 1.0, "k_d": 1.0, "T_a": 0.5}, "tau",
                      tuple(float(v) for v in np.geomspace(1.0, 1e-3, 40)))
