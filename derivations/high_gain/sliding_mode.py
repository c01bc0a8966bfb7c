"""Sliding-mode control with finite gain: the lecture's homework answer.

With $sigma = x_2 + c x_1$ and $u = -c x_2 - K sign(sigma)$, $K = D + eta$: $sigma sigma' <= -eta |sigma|$,
so $sigma = 0$ is reached in finite time with a bounded control, then
$x_1 = x_1(t_r) exp(-c (t - t_r))$ for every $|d| <= D$. On the surface the average control is the equivalent control.
"""

import functools

import sympy as sp

from controlproofs import (figure, phase_portrait, t, ControlBound, EquivalentControl, Law, Parameter, ReachTime, claim, close_loop,
                           derive_equivalent_control, derive_reaching, initial_value, make_claim)

from ..double_integrator.plant import double_integrator, u, x1, x2

c, D, eta = sp.symbols("c D eta", positive=True)
K = D + eta
sigma = x2 + c * x1
x1_0, x2_0 = initial_value(x1), initial_value(x2)
PARAMS = [Parameter(c, 0.5, 2.0), Parameter(D, 0.1, 1.0), Parameter(eta, 0.2, 1.0)]


@functools.cache
def sliding_loop():
    return close_loop(double_integrator(), Law(-c * x2 - K * sp.sign(sigma), (c, D, eta), name="sliding-mode law"))


@claim("sliding-mode/finite-gain")
def finite_gain():
    loop = sliding_loop()
    reaching = derive_reaching(loop, sigma, D, eta, K)
    return make_claim(
        "sliding-mode/finite-gain", "$sigma sigma' <= -eta |sigma|$: $sigma = 0$ is reached by the time "
        "$|sigma_0|/eta$ with $|u| <= c |x_2| + K$, then $x_1$ decays at the rate $c$, for every $|d| <= D$", loop, results=[reaching],
        parameters=PARAMS + [Parameter(x1_0, -2.0, 2.0), Parameter(x2_0, -2.0, 2.0)],
        definitions={"K": K, "sigma": sigma, "sigma_0": sigma.subs({x1: x1_0, x2: x2_0})},
        quantities=[("reach_time_bound", reaching["reach_time_bound"], "Abs(x2_0 + c*x1_0)/eta", ReachTime(sigma, D)),
                    ("u_bound", reaching["u_bound"], "c*Abs(x2) + D + eta", ControlBound(D))],
        notes=["The bound is reached by the disturbance $d = D sign(sigma)$, which opposes the law throughout."])


@claim("sliding-mode/equivalent-control")
def equivalent_control():
    loop = sliding_loop()
    eq = derive_equivalent_control(loop, sigma, u)
    return make_claim(
        "sliding-mode/equivalent-control", "on $sigma = 0$ the average control is the equivalent control $-c x_2 - d$", loop,
        results=[eq], parameters=PARAMS, definitions={"K": K, "sigma": sigma},
        quantities=[("u_eq", eq["u_eq"], "-c*x2 - d", EquivalentControl(sigma, D, K))])


@figure("sliding-mode/phase-plane")
def phase_plane():
    d = sp.Symbol("D", positive=True) * sp.sin(2 * t)
    return phase_portrait("sliding-mode/phase-plane", "sliding mode with finite gain ($c = 1$, $D = 0.5$, $eta = 0.5$), $d = D sin(2 t)$: "
                          "reach $sigma = 0$, then slide to the origin", sliding_loop(),
                          {"c": 1.0, "D": 0.5, "eta": 0.5}, [{"x1": 1.0, "x2": 1.0}, {"x1": -1.5, "x2": 0.5},
                                                           {"x1": 0.5, "x2": -1.5}], t_end=8.0, disturbance=d,
                          curves=[(r"$\sigma = x_2 + c x_1 = 0$", "-c*x1", (-1.5, 1.5))])
