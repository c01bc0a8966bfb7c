"""The twisting controller: $u = -k_1 sign(x_1) - k_2 sign(x_2)$ with $k_1 > k_2 > 0$.

Reading: the lecture's "$sign(x_1)$ ... present and future information ... $x_1$ and $x_2$ equal 0 an
infinite number of times" is the twisting controller. In each quadrant the control is constant,
so the trajectory is made of parabolic arcs; each half turn shrinks the crossing of the $x_2$ axis by $q$,
and the geometric series of arc times sums to a finite convergence time.
"""

import functools

import sympy as sp

from controlproofs import (Comparison, ConvergenceCondition, ConvergenceTime, CrossingRatio, Law, Parameter, claim,
                           close_loop, derive_convergence_time, derive_half_turn, figure, make_claim, phase_portrait,
                           quantity)

from .plant import double_integrator, x1, x2

k1, k2, D = sp.symbols("k1 k2 D", positive=True)
x2_0 = sp.Symbol("x2_0", positive=True)  # the claim starts from (0, x2_0) with x2_0 > 0
TWISTING = k1 > k2
GAINS = [Parameter(k1, 1.0, 5.0), Parameter(k2, 0.2, 3.0)]


@functools.cache
def twisting_loop():
    return close_loop(double_integrator(), Law(-k1 * sp.sign(x1) - k2 * sp.sign(x2), (k1, k2), name="twisting law"))


@functools.cache
def half_turn():
    return derive_half_turn(twisting_loop(), x1, x2, TWISTING)


@claim("double-integrator/twisting/zero-crossings")
def zero_crossings():
    loop = twisting_loop()
    turn = half_turn()
    return make_claim(
        "double-integrator/twisting/zero-crossings",
        "each half turn shrinks the crossing of the $x_2$ axis by $q = sqrt((k_1 - k_2)/(k_1 + k_2))$: both states "
        "cross zero infinitely many times", loop, results=[turn], parameters=GAINS, region=TWISTING,
        quantities=[("q", turn["q"], "sqrt((k1 - k2)/(k1 + k2))", CrossingRatio(x1, x2))])


@claim("double-integrator/twisting/finite-time")
def finite_time():
    loop = twisting_loop()
    time = derive_convergence_time(half_turn(), x2_0, TWISTING)
    return make_claim(
        "double-integrator/twisting/finite-time",
        "the crossings accumulate: from $x_1 = 0$, $x_2 = x2_0 > 0$ the origin is reached in a finite time $T$", loop,
        results=[half_turn(), time], parameters=GAINS + [Parameter(x2_0, 0.2, 3.0)], definitions={"q": half_turn()["q"]},
        region=TWISTING,
        quantities=[("T", time["T"], "x2_0*(1/(k1 + k2) + sqrt((k1 - k2)/(k1 + k2))/(k1 - k2))/"
                     "(1 - sqrt((k1 - k2)/(k1 + k2)))", ConvergenceTime(x1, x2))])


@claim("double-integrator/twisting/robust")
def robust():
    loop = twisting_loop()
    worst = derive_half_turn(loop, x1, x2, TWISTING, D=D)
    return make_claim(
        "double-integrator/twisting/robust",
        "with $|d| <= D$ twisting converges if and only if $k_1 - k_2 > D$ and $k_2 > D$; the worst disturbance "
        "shrinks the crossing only by $q_worst$", loop, results=[worst], region=TWISTING,
        parameters=GAINS + [Parameter(D, 0.05, 2.0)],
        quantities=[("condition", worst["condition"], "(k1 - k2 > D) & (k2 > D)",
                     ConvergenceCondition(x1, x2, disturbances=(D * sp.sign(x2), D)), Comparison.CONDITION),
                    quantity("q_worst", worst["q_worst"], "sqrt(k1 - k2 + D)/sqrt(k1 + k2 - D)",
                             CrossingRatio(x1, x2, disturbance=D * sp.sign(x2)), given=D < k1 - k2)],
        notes=["$q_worst$ is the crossing ratio under $d = D sign(x_2)$; it is stated, decided and checked for "
               "$D < k_1 - k_2$, where the arcs exist."])


@figure("double-integrator/twisting")
def portrait():
    return phase_portrait("double-integrator/twisting", "twisting ($k_1 = 3$, $k_2 = 1$): parabolic arcs, each half turn shrunk by $q$, into the "
                          "origin in finite time", twisting_loop(), {"k1": 3.0, "k2": 1.0},
                          [{"x1": 0.0, "x2": 1.0}, {"x1": -0.3, "x2": -0.8}], t_end=4.0, samples=4001)
