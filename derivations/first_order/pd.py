"""Proportional-derivative control of the first-order plant: $u_fb = -k_p v - k_d v'$.

The law uses $v'$, whose equation contains $u$: an algebraic loop, solved by absorbing the $v'$
term on the left. The lecture says the ultimate bound is smaller because $d$ is scaled by
$1/(1 + k_d)$; the exact analysis says the worst-case bound stays $D/k_p$, since the decay rate
drops to $k_p/(1 + k_d)$ too. The claim carries both, and the readings under which the lecture's
words hold.
"""

import functools

import sympy as sp

from controlproofs import (derived_curves, figure, get_claim, steady_amplitude, t, DecayRate, FinalValue, Law, MatchesTrajectory, Parameter, SteadyAmplitude, UltimateBound,
                           audit_decreasing, audit_equal, audit_smaller, bound_ultimate, claim, close_loop,
                           derive_amplitude, derive_characteristic_polynomial, derive_equilibrium, derive_hurwitz,
                           make_claim, rate)

from .feedforward import feedback_plant
from .p import p_bounds

v, d = sp.symbols("v d", real=True)
k_d = sp.Symbol("k_d", real=True)
k_p, D, omega = sp.symbols("k_p D omega", positive=True)
STABLE = k_d > -1


@functools.cache
def pd_loop():
    return close_loop(feedback_plant(), Law(-k_p * v - k_d * rate(v), (k_p, k_d), name="PD law"))


@claim("first-order/pd/closed-loop")
def closed_loop():
    loop = pd_loop()
    poly = derive_characteristic_polynomial(loop)
    stable = derive_hurwitz(poly["char_poly"])
    return make_claim(
        "first-order/pd/closed-loop",
        "absorbing the $v'$ term gives $v' = (d - k_p v)/(1 + k_d)$: solvable if and only if $k_d != -1$, "
        "stable if and only if $k_d > -1$",
        loop, results=[poly, stable], region=loop.solvable,
        parameters=[Parameter(k_p, 1.0, 4.0), Parameter(k_d, -3.0, 3.0)],
        quantities=[("v_dot", loop.rate(v), "(d - k_p*v)/(1 + k_d)", MatchesTrajectory(v))],
        notes=["At $k_d < -1$ the solved loop diverges: its pole $k_p/|1 + k_d|$ is in the right half-plane, "
               "and the numeric check draws $k_d$ on both sides of $-1$."])


@claim("first-order/pd/ultimate-bound")
def ultimate_bound():
    loop = pd_loop()
    exact = bound_ultimate(loop, D, STABLE)
    amp = derive_amplitude(loop, v, D, omega, STABLE)
    p_bound = p_bounds()[0]["bound"]
    lecture_bound = p_bound / (1 + k_d)
    same_rate = p_bound.subs(k_p, exact["decay_rate"])
    audit = [
        audit_equal("worst case: the bound is $D/k_p$ scaled by $1/(1 + k_d)$", lecture_bound, exact["bound"], STABLE),
        audit_smaller("at equal decay rate: PD against P with the gain $k_p/(1 + k_d)$", exact["bound"], same_rate, k_d > 0,
                      labels=("PD", "P at the same decay rate")),
        audit_decreasing("a time-varying $d = D sin(omega t)$: the amplitude falls as $k_d$ grows", amp["amplitude"], k_d,
                         STABLE, labels=("the amplitude", "its derivative in $k_d$")),
    ]
    return make_claim(
        "first-order/pd/ultimate-bound",
        "the worst-case bound stays $D/k_p$ (the decay rate drops to $k_p/(1 + k_d)$); it is smaller at equal "
        "decay rate and, for a time-varying $d$, in amplitude",
        loop, results=[exact, amp], region=STABLE,
        parameters=[Parameter(k_p, 1.0, 4.0), Parameter(k_d, -0.5, 2.0), Parameter(D, 0.1, 2.0), Parameter(omega, 0.3, 3.0)],
        quantities=[("bound", exact["bound"], "D/k_p", UltimateBound(v)),
                    ("decay_rate", exact["decay_rate"], "k_p/(1 + k_d)", DecayRate(v)),
                    ("amplitude", amp["amplitude"], "D/sqrt(k_p**2 + (1 + k_d)**2*omega**2)", SteadyAmplitude(v))],
        audit=audit)


@claim("first-order/pd/constant-disturbance")
def constant_disturbance():
    loop = pd_loop()
    rest = derive_equilibrium(loop)
    return make_claim("first-order/pd/constant-disturbance", "PD is not insensitive to a constant $d$: $v -> d/k_p$",
                      loop, results=[rest], region=STABLE,
                      parameters=[Parameter(k_p, 1.0, 4.0), Parameter(k_d, -0.5, 2.0), Parameter(d, -2.0, 2.0)],
                      quantities=[("v_inf", rest["v"], "d/k_p", FinalValue(v))])


@figure("first-order/pd")
def amplitude_figure():
    import numpy as np

    claim = get_claim("first-order/pd/ultimate-bound")
    params = {"k_p": 2.0, "D": 1.0}

    def measure(values, frequency):
        return steady_amplitude(pd_loop(), {**values, "omega": frequency}, "v", D * sp.sin(omega * t), frequency)

    plot = derived_curves(
        "first-order/pd", "PD under $d = D sin(omega t)$ ($k_p = 2$, $D = 1$): the amplitude falls with $k_d$ "
        "at every $omega > 0$; at $omega -> 0$ it is the worst-case bound $D/k_p$ for every $k_d$",
        claim.quantity("amplitude").derived, omega, np.geomspace(0.05, 20.0, 61), params, (k_d, (0.0, 1.0, 3.0)),
        r"angular frequency $\omega$", "steady amplitude of $v$", measure)
    bound = claim.quantity("bound").derived
    level = float(bound.subs({k_p: params["k_p"], D: params["D"]}))
    return plot.with_lines([(f"worst-case bound ${sp.latex(bound, fold_short_frac=True)}$", (0.05, 20.0), (level, level), "dashed")])
