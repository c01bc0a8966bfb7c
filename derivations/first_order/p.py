"""Proportional control of the first-order plant: $u_fb = -k_p v$."""

import functools

import sympy as sp

from controlproofs import (compare_responses, figure, t, FinalValue, Law, LyapunovRadius, MatchesTrajectory, Parameter, UltimateBound,
                           bound_ultimate, bound_ultimate_lyapunov, claim, close_loop, derive_equilibrium,
                           make_claim)

from .feedforward import feedback_plant

v, d = sp.symbols("v d", real=True)
k_p, D, mu = sp.symbols("k_p D mu", positive=True)


@functools.cache
def p_loop():
    return close_loop(feedback_plant(), Law(-k_p * v, (k_p,), name="P law"))


@functools.cache
def p_bounds():
    """The exact worst-case bound and the Lyapunov estimate of the P loop (shared with PD)."""
    return bound_ultimate(p_loop(), D), bound_ultimate_lyapunov(p_loop(), D, mu)


@claim("first-order/p/closed-loop")
def closed_loop():
    loop = p_loop()
    return make_claim("first-order/p/closed-loop", "the P closed loop is $v' = -k_p v + d$", loop,
                      parameters=[Parameter(k_p, 1.0, 4.0)],
                      quantities=[("v_dot", loop.rate(v), "-k_p*v + d", MatchesTrajectory(v))])


@claim("first-order/p/ultimate-bound")
def ultimate_bound():
    loop = p_loop()
    exact, lyapunov = p_bounds()
    return make_claim(
        "first-order/p/ultimate-bound",
        "$limsup(|v|) <= D/k_p$, tight (a constant $d = D$ reaches it); the Lyapunov function $V = v^2/2$ gives "
        "$D/(mu k_p)$",
        loop, results=[exact, lyapunov],
        parameters=[Parameter(k_p, 1.0, 4.0), Parameter(D, 0.1, 2.0), Parameter(mu, 0.1, 0.9)],
        region=mu < 1,
        quantities=[("bound", exact["bound"], "D/k_p", UltimateBound(v)),
                    ("lyapunov_bound", lyapunov["lyapunov_bound"], "D/(mu*k_p)", LyapunovRadius(v, lyapunov["V"]))],
    )


@claim("first-order/p/constant-disturbance")
def constant_disturbance():
    loop = p_loop()
    rest = derive_equilibrium(loop)
    return make_claim("first-order/p/constant-disturbance", "a constant $d$ is not rejected: $v -> d/k_p$", loop,
                      results=[rest], parameters=[Parameter(k_p, 1.0, 4.0), Parameter(d, -2.0, 2.0)],
                      quantities=[("v_inf", rest["v"], "d/k_p", FinalValue(v))])


@figure("first-order/p")
def responses():
    loop = p_loop()
    bound = p_bounds()[0]["bound"]
    params = {"k_p": 2.0, "D": 1.0}
    level = float(bound.subs({k_p: params["k_p"], D: params["D"]}))
    return compare_responses(
        "first-order/p", "P control ($k_p = 2$, $D = 1$) from $v = 0$: every $|d| <= D$ keeps $|v|$ below the "
        "derived bound, which a constant $d = D$ reaches", "v",
        [("$d = D$", loop, params, {"v": 0.0}, D), (r"$d = D \sin 2t$", loop, params, {"v": 0.0}, D * sp.sin(2 * t)),
         (r"$d = D\,\mathrm{sign}(\sin t)$", loop, params, {"v": 0.0}, D * sp.sign(sp.sin(t)))],
        t_end=8.0, levels=[(f"derived bound $\\pm {sp.latex(bound, fold_short_frac=True)}$", level), ("_nolegend_", -level)])
