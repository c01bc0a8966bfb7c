"""Feed-forward for the surge model: $m v' = u - b v |v| + d$, its drag cancelled.

The objective is to stop the vehicle, so the error is $e = v$. The feed-forward part of
$u = u_ff + u_fb$ cancels the drag; from here on $m = 1$, as in the lecture, and the feedback
designs act on $v' = u_fb + d$.
"""

import functools

import sympy as sp

from controlproofs import (compare_responses, figure, Law, MatchesTrajectory, Parameter, Plant, claim, close_loop, derive_feedforward,
                           make_claim)

v, u, u_fb, d = sp.symbols("v u u_fb d", real=True)
m, b = sp.symbols("m b", positive=True)


def surge_plant() -> Plant:
    return Plant((v,), ((u - b * v * sp.Abs(v) + d) / m,), u, d, (m, b), "surge model")


@functools.cache
def feedforward():
    return derive_feedforward(surge_plant(), u_fb)


def feedback_plant() -> Plant:
    """The plant the feedback designs see: ``v' = u_fb + d`` (drag cancelled, ``m = 1``)."""
    return feedforward().plant.substitute({m: 1})


@claim("first-order/feedforward")
def drag_cancels():
    ff = feedforward()
    loop = close_loop(surge_plant(), Law(ff["u_ff"] + u_fb, (u_fb,), name="feed-forward law"))
    return make_claim(
        "first-order/feedforward", "the feed-forward $u = b v |v| + u_fb$ cancels the drag, for any $u_fb$",
        loop, results=[ff],
        parameters=[Parameter(m, 0.5, 3.0), Parameter(b, 0.1, 2.0), Parameter(u_fb, -2.0, 2.0)],
        quantities=[("v_dot", ff["v_dot"], "(u_fb + d)/m", MatchesTrajectory(v))],
    )


@figure("first-order/feedforward")
def responses():
    with_ff = close_loop(surge_plant(), Law(feedforward()["u_ff"] + u_fb, (u_fb,), name="feed-forward law"))
    without = close_loop(surge_plant(), Law(u_fb, (u_fb,), name="no feed-forward"))
    params = {"m": 1.0, "b": 1.0, "u_fb": 0.0}
    u_ff = sp.latex(feedforward()["u_ff"])
    return compare_responses(
        "first-order/feedforward", "the surge model ($m = 1$, $b = 1$) coasting from $v = 1$ with $u_fb = 0$ and $d = 0$: "
        "the feed-forward cancels the drag", "v",
        [(f"with feed-forward $u = {u_ff} + u_{{fb}}$", with_ff, params, {"v": 1.0}, 0.0),
         ("without: $u = u_{fb}$, the drag slows the vehicle", without, params, {"v": 1.0}, 0.0)], t_end=5.0)
