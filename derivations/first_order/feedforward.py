"""Feed-forward: cancel the drag of the surge model, m v' = u - b v|v| + d.

The objective is to stop the vehicle, so the error is e = v. The feed-forward part of
u = u_ff + u_fb cancels the drag; from here on m = 1, as in the lecture, and the feedback
designs act on v' = u_fb + d.
"""

import functools

import sympy as sp

from controlproofs import (Law, MatchesTrajectory, Parameter, Plant, claim, close_loop, derive_feedforward,
                           make_claim)

v, u, u_fb, d = sp.symbols("v u u_fb d", real=True)
m, b = sp.symbols("m b", positive=True)


def surge_plant() -> Plant:
    return Plant((v,), ((u - b * v * sp.Abs(v) + d) / m,), u, d, (m, b), "surge model")


@functools.cache
def feedforward():
    return derive_feedforward(surge_plant(), u_fb)


def feedback_plant() -> Plant:
    """The plant the feedback designs see: v' = u_fb + d (drag cancelled, m = 1)."""
    return feedforward().plant.substitute({m: 1})


@claim("first-order/feedforward")
def drag_cancels():
    ff = feedforward()
    loop = close_loop(surge_plant(), Law(ff["u_ff"] + u_fb, (u_fb,), name="feed-forward law"))
    return make_claim(
        "first-order/feedforward", "the feed-forward u = b v|v| + u_fb cancels the drag, for any u_fb",
        loop, results=[ff],
        parameters=[Parameter(m, 0.5, 3.0), Parameter(b, 0.1, 2.0), Parameter(u_fb, -2.0, 2.0)],
        quantities=[("v_dot", ff["v_dot"], "(u_fb + d)/m", MatchesTrajectory(v))],
    )
