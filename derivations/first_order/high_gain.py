"""High-gain feedback on the first-order plant: $u_fb = -v/tau$ with $tau -> 0$.

Multiplying by $tau$ shows a singular perturbation: $tau v' = -v + tau d$. As $tau -> 0$ any
bounded $d$ is rejected, the order drops by one ($v = 0$ is algebraic), and the price is a
control that peaks at $|v_0|/tau$.
"""

import functools

import sympy as sp

from controlproofs import (figure, time_responses, Law, MatchesTrajectory, Parameter, Peak, ReducedSolution, UltimateBound, bound_ultimate,
                           claim, close_loop, derive_peak, initial_value, make_claim, maths, reduce_singular_perturbation, t)

from .feedforward import feedback_plant

v, d = sp.symbols("v d", real=True)
tau, D, omega = sp.symbols("tau D omega", positive=True)
v_0 = initial_value(v)
TAU = Parameter(tau, 0.01, 0.1)


@functools.cache
def high_gain_loop():
    return close_loop(feedback_plant(), Law(-v / tau, (tau,), name="high-gain law"))


@claim("first-order/high-gain/closed-loop")
def closed_loop():
    loop = high_gain_loop()
    return make_claim("first-order/high-gain/closed-loop", "the high-gain closed loop is $v' = -v/tau + d$", loop,
                      parameters=[TAU], quantities=[("v_dot", loop.rate(v), "-v/tau + d", MatchesTrajectory(v))])


@claim("first-order/high-gain/ultimate-bound")
def ultimate_bound():
    loop = high_gain_loop()
    exact = bound_ultimate(loop, D)
    return make_claim(
        "first-order/high-gain/ultimate-bound",
        "any bounded $d$ is rejected as $tau -> 0$: $limsup(|v|) <= tau D$, reached in a time of order $tau$", loop, results=[exact],
        parameters=[TAU, Parameter(D, 0.1, 2.0)], quantities=[("bound", exact["bound"], "tau*D", UltimateBound(v))],
        notes=[f"The decay rate is {maths(exact['decay_rate'])}, so the bound is reached in a time of order $tau$."])


@claim("first-order/high-gain/order-reduction")
def order_reduction():
    loop = high_gain_loop()
    reduced = reduce_singular_perturbation(loop, tau)
    return make_claim(
        "first-order/high-gain/order-reduction",
        "at $tau = 0$, $tau v' = -v + tau d$ becomes the algebraic $v = 0$: the order drops by one", loop, results=[reduced],
        parameters=[Parameter(tau, 0.002, 0.02), Parameter(D, 0.1, 2.0), Parameter(omega, 0.3, 3.0)],
        quantities=[("v_reduced", reduced["v_reduced"], "0",
                     ReducedSolution(v, tau, disturbance=D * sp.cos(omega * t)))])


@claim("first-order/high-gain/control-peak")
def control_peak():
    loop = high_gain_loop()
    peak = derive_peak(loop, loop.control, "u_fb")
    return make_claim(
        "first-order/high-gain/control-peak",
        "the price is an unbounded control: with $d = 0$, $u_fb = -v/tau$ peaks at $|v_0|/tau$ at $t = 0$", loop,
        results=[peak], parameters=[TAU, Parameter(v_0, -2.0, 2.0)],
        quantities=[("u_peak", peak["peak"], "Abs(v_0)/tau", Peak(loop.control))],
        notes=["With $d != 0$ the peak is $|v_0|/tau$ only while $|v_0| >= tau D$."])


@figure("first-order/high-gain")
def tau_sweep():
    return time_responses("first-order/high-gain", "high gain $u_fb = -v/tau$ under $d = sin(t)$, from $v = 1$: "
                          "the smaller $tau$, the faster $v$ falls and the smaller it stays", high_gain_loop(), {},
                          "tau", (0.3, 0.1, 0.03, 0.01), "v", {"v": 1.0}, sp.sin(t), t_end=6.0)
