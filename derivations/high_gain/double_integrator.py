"""High-gain feedback on the double integrator: $u = -(k_p x_1 + k_d x_2)/tau$ with $tau$ small.

Multiplying by $tau$ exposes a singular perturbation. In the fast time $t/tau$ the variable
$sigma = k_p x_1 + k_d x_2$ dies out (the boundary layer); at $tau = 0$ the algebraic relation
$sigma = 0$ remains, a differential-algebraic system whose reduced model is $x_1' = -(k_p/k_d) x_1$.
That manifold is the sliding surface of sliding-mode control.
"""

import functools

import sympy as sp

from controlproofs import (error_sweep, figure, get_claim, time_responses, CharacteristicPolynomial, Comparison, EigenvalueSeries, FinalValue, InitialControl, Law,
                           MatchesTrajectory, Parameter, ReducedSolution, TikhonovSlope, VanishingAfterLayer, claim,
                           close_loop, derive_characteristic_polynomial, derive_error_order, derive_eigenvalue_series, derive_equilibrium,
                           derive_hurwitz, derive_peak, initial_value, make_claim, quantity, reduce_singular_perturbation,
                           s, t)

from ..double_integrator.plant import d, double_integrator, x1, x2

tau, k_p, k_d, D, omega = sp.symbols("tau k_p k_d D omega", positive=True)
x1_0, x2_0 = initial_value(x1), initial_value(x2)
GAINS = [Parameter(k_p, 0.5, 3.0), Parameter(k_d, 1.0, 3.0)]
TAU = Parameter(tau, 0.005, 0.02)


@functools.cache
def high_gain_loop():
    return close_loop(double_integrator(), Law(-(k_p * x1 + k_d * x2) / tau, (k_p, k_d, tau), name="high-gain PD law"))


@functools.cache
def reduction():
    return reduce_singular_perturbation(high_gain_loop(), tau)


@claim("high-gain/closed-loop")
def closed_loop():
    loop = high_gain_loop()
    return make_claim("high-gain/closed-loop", "the closed loop, for any bounded $d$, is $x_2' = -(k_p x_1 + k_d x_2)/tau + d$",
                      loop, parameters=GAINS + [TAU],
                      quantities=[("x2_dot", loop.rate(x2), "-(k_p*x1 + k_d*x2)/tau + d", MatchesTrajectory(x2))])


@claim("high-gain/eigenvalues")
def eigenvalues():
    loop = high_gain_loop()
    poly = derive_characteristic_polynomial(loop)
    series = derive_eigenvalue_series(poly["char_poly"], tau)
    return make_claim(
        "high-gain/eigenvalues", "the roots of $tau s^2 + k_d s + k_p$ split into a slow $-k_p/k_d - k_p^2 tau/k_d^3$ "
        "and a fast $-k_d/tau + k_p/k_d$", loop, results=[poly, series], parameters=GAINS + [TAU],
        quantities=[("char_poly", poly["char_poly"], "tau*s**2 + k_d*s + k_p", CharacteristicPolynomial(s),
                     Comparison.POLYNOMIAL),
                    quantity("slow", series["slow"], "-k_p/k_d - k_p**2*tau/k_d**3", EigenvalueSeries(tau, "slow", 2),
                             series=(tau, 2)),
                    quantity("fast", series["fast"], "-k_d/tau + k_p/k_d", EigenvalueSeries(tau, "fast", 1),
                             series=(tau, 1))],
        notes=["The slow root is stated to $O(tau^2)$ and the fast one to $O(tau)$: an answer is right when it agrees "
               "to that order (the exact root included), wrong when a term below it differs."])


@claim("high-gain/singular-perturbation")
def singular_perturbation():
    loop = high_gain_loop()
    reduced = reduction()
    return make_claim(
        "high-gain/singular-perturbation",
        "in the fast time $t/tau$, $sigma = k_p x_1 + k_d x_2$ dies out in $O(tau)$; $tau = 0$ leaves $sigma = 0$, "
        "a differential-algebraic system with the reduced model $x_1' = -(k_p/k_d) x_1$", loop, results=[reduced], parameters=GAINS + [TAU],
        definitions={"sigma": k_p * x1 + k_d * x2},
        quantities=[("manifold", reduced["manifold"], "k_p*x1 + k_d*x2", VanishingAfterLayer(tau), Comparison.PROPORTIONAL),
                    ("x1_reduced", reduced["x1_reduced"], "x1_0*exp(-k_p*t/k_d)", ReducedSolution(x1, tau))],
        notes=["The exact slow mode starts at $x1_0 + tau (k_p x1_0 + k_d x2_0)/k_d^2 + O(tau^2)$, so the reduced "
               "solution matches the full one to $O(tau)$ after the boundary layer."])


@claim("high-gain/tikhonov")
def tikhonov():
    loop = high_gain_loop()
    reduced = reduction()
    series = derive_eigenvalue_series(derive_characteristic_polynomial(loop)["char_poly"], tau)
    order = derive_error_order(series["slow"], reduced["x1_reduced"], tau, x1)
    return make_claim(
        "high-gain/tikhonov", "after the boundary layer the full solution stays within $O(tau)$ of the reduced one: "
        "the maximum error falls linearly with $tau$", loop, results=[reduced, order], parameters=GAINS + [TAU],
        quantities=[("error_order", order["error_order"], "1",
                     TikhonovSlope(x1, tau, reduced["x1_reduced"], disturbance=sp.Integer(0)))])


@claim("high-gain/disturbance")
def disturbance():
    loop = high_gain_loop()
    rest = derive_equilibrium(loop, derive_hurwitz(derive_characteristic_polynomial(loop)["char_poly"]))
    return make_claim(
        "high-gain/disturbance", "a constant $d$ is rejected as $tau -> 0$: $x_1 -> tau d/k_p$; a bounded $d$ leaves "
        "an $O(tau)$ bound", loop, results=[rest], parameters=GAINS + [TAU, Parameter(d, -2.0, 2.0)],
        quantities=[("x1_inf", rest["x1"], "tau*d/k_p", FinalValue(x1))])


@claim("high-gain/control-peak")
def control_peak():
    loop = high_gain_loop()
    peak = derive_peak(loop, loop.control, initial_only=True)
    return make_claim(
        "high-gain/control-peak", "the control is unbounded as $tau -> 0$: it starts at "
        "$u_0 = -(k_p x1_0 + k_d x2_0)/tau$, and its peak is $|u_0| + O(1)$", loop, results=[peak],
        parameters=GAINS + [TAU, Parameter(x1_0, -2.0, 2.0), Parameter(x2_0, -2.0, 2.0)],
        quantities=[("u_0", peak["initial"], "-(k_p*x1_0 + k_d*x2_0)/tau", InitialControl(tau))],
        notes=["From a point on the manifold $u_0 = 0$, yet $u$ still moves: the peak is $|u_0| + O(1)$, not $|u_0|$."])


@claim("high-gain/sliding-surface")
def sliding_surface():
    loop = high_gain_loop()
    reduced = reduction()
    return make_claim(
        "high-gain/sliding-surface", "the manifold is the sliding surface: reach it, then slide with dynamics one "
        "order lower; for a finite $tau$, $d$ still enters at $O(tau)$", loop, results=[reduced],
        parameters=GAINS + [TAU, Parameter(D, 0.1, 1.0), Parameter(omega, 0.5, 3.0)],
        definitions={"sigma": k_p * x1 + k_d * x2},
        quantities=[("surface", reduced["manifold"], "k_p*x1 + k_d*x2",
                     VanishingAfterLayer(tau, disturbance=D * sp.sin(omega * t)), Comparison.PROPORTIONAL)],
        notes=["Under $d$ the surface variable stays $O(tau)$ after the layer (the numeric check uses "
               "$d = D sin(omega t)$); it vanishes only in the limit, or under the discontinuous law of sliding-mode "
               "control."])


@figure("high-gain/tau-sweep")
def tau_sweep():
    return time_responses("high-gain/tau-sweep", "high-gain PD on the double integrator under $d = sin(t)$ ($k_p = 1$, $k_d = 1$): "
                          "$x_1$ for a slowly decreasing $tau$", high_gain_loop(), {"k_p": 1.0, "k_d": 1.0},
                          "tau", (0.3, 0.1, 0.03, 0.01), "x1", {"x1": 1.0, "x2": 0.0}, sp.sin(t), t_end=10.0)


@figure("high-gain/tikhonov")
def tikhonov_figure():
    return error_sweep("high-gain/tikhonov", "Tikhonov: the error of the full solution against the reduced one "
                       "($k_p = 1$, $k_d = 1$, from $x_1 = 1$, $x_2 = 0$)", high_gain_loop(), {"k_p": 1.0, "k_d": 1.0}, "tau",
                       (1e-2, 5e-3, 2e-3, 1e-3), "x1", reduction()["x1_reduced"], {"x1": 1.0, "x2": 0.0}, t_start=0.2,
                       reference=float(get_claim("high-gain/tikhonov").quantity("error_order").derived))
