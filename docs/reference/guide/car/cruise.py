"""Cruise control: a car's speed $m v' = sat_U(u) - c v^2 + d$ under PI, about its cruising speed.

The engine's force is clipped at $U$, the drag grows with the square of the speed, and the hill
is the disturbance $d$. The loop is analysed as a textbook does: about the operating point
$v = v_r$, where the integral holds the throttle that balances the drag, and the rest state
under a hill is decided by the cases of the clip.
"""

import sympy as sp

from controlproofs import (CharacteristicPolynomial, Comparison, FinalValue, Law, Parameter, Plant, claim, close_loop,
                           derive_characteristic_polynomial, derive_equilibrium, make_claim, operating_point, s, saturate)

v, z, u, d, v_r = sp.symbols("v z u d v_r", real=True)
m, c, U, k_p, k_i = sp.symbols("m c U k_p k_i", positive=True)
CAR = [Parameter(m, 1, 2), Parameter(c, 0.1, 0.3), Parameter(U, 4, 6), Parameter(k_p, 1, 3), Parameter(k_i, 0.5, 1),
       Parameter(v_r, 1, 3)]


def cruise():
    """The car under PI on the speed error: the integral of v_r - v is a state of the loop."""
    car = Plant((v,), ((saturate(u, U) - c * v**2 + d) / m,), u, d, (m, c, U), name="car")
    law = Law(k_p * (v_r - v) + k_i * z, (k_p, k_i), ((z, v_r - v),), inputs=(v_r,), name="PI law")
    return close_loop(car, law)


@claim("car/pi/cruising")
def cruising():
    # linearised about v = v_r: the drag's slope 2 c v_r adds to k_p
    loop = operating_point(cruise(), {v: v_r})
    poly = derive_characteristic_polynomial(loop)
    return make_claim(
        "car/pi/cruising", "About $v = v_r$ the loop's polynomial is $m s^2 + (k_p + 2 c v_r) s + k_i$", loop,
        results=[poly], parameters=CAR, region=U > c * v_r**2,
        quantities=[("char_poly", poly["char_poly"], "m*s**2 + (k_p + 2*c*v_r)*s + k_i",
                     CharacteristicPolynomial(s), Comparison.POLYNOMIAL)])


@claim("car/pi/hill")
def hill():
    # the clip is decided by cases; where the throttle can hold the hill, the car keeps v_r
    loop = cruise()
    rest = derive_equilibrium(loop)
    return make_claim(
        "car/pi/hill", "On a hill $d$ with $|c v_r^2 - d| < U$ the car keeps $v_r$, the integral at $(c v_r^2 - d)/k_i$",
        loop, results=[rest], parameters=CAR + [Parameter(d, -1, 1)],
        region=sp.And(U > c * v_r**2 + 1, d < 1, d > -1),
        quantities=[("v_inf", rest["v"], "v_r", FinalValue(v)),
                    ("z_inf", rest["z"], "(c*v_r**2 - d)/k_i", FinalValue(z))])
