"""Every quantity of LECTURE.md written in two other forms a student would use: never wrong.

The forms change the algebra, not the value: expanded or factored, rationalised, nested radicals,
``sqrt(x**2)`` for ``Abs(x)``, ``Min``/``Max`` conditions, conditions solved for another symbol,
the lecture's defined names (``K``, ``q``, ``lambda2``). Each must be judged right; the closing
note of the trust issue reports how many SymPy proves (the rest would be ``unproved``, never
``wrong``, and this test lists them).
"""

import pytest

import controlproofs as cp

OTHER_FORMS = {
    ("first-order/feedforward", "v_dot"): ["u_fb/m + d/m", "(2*u_fb + 2*d)/(2*m)"],
    ("first-order/p/closed-loop", "v_dot"): ["-(k_p*v - d)", "d - v*k_p^1"],
    ("first-order/p/ultimate-bound", "bound"): ["D*k_p**(-1)", "sqrt(D**2/k_p**2)"],
    ("first-order/p/ultimate-bound", "lyapunov_bound"): ["(D/k_p)/mu", "D*mu**(-1)*k_p**(-1)"],
    ("first-order/p/constant-disturbance", "v_inf"): ["d*k_p**-1", "(d*k_p)/k_p**2"],
    ("first-order/pi/constant-disturbance", "v_inf"): ["0*d", "d/k_p - d/k_p"],
    ("first-order/pi/constant-disturbance", "z_inf"): ["d*k_i**(-1)", "(d*k_p)/(k_i*k_p)"],
    ("first-order/pi/eigenvalues", "char_poly"): ["s*(s + k_p) + k_i", "2*s**2 + 2*k_p*s + 2*k_i"],
    ("first-order/pi/eigenvalues", "hurwitz"): ["Min(k_p, k_i) > 0", "k_i > 0 & 0 < k_p"],
    ("first-order/pi/time-varying", "amplitude"): [
        "D*omega/sqrt(k_i**2 - 2*k_i*omega**2 + omega**4 + k_p**2*omega**2)",
        "D/sqrt((k_i/omega - omega)**2 + k_p**2)"],
    ("first-order/pd/closed-loop", "v_dot"): ["d/(1 + k_d) - k_p*v/(1 + k_d)", "-(k_p*v - d)/(k_d + 1)"],
    ("first-order/pd/ultimate-bound", "bound"): ["D*(1 + k_d)/(k_p*(1 + k_d))", "Abs(D/k_p)"],
    ("first-order/pd/ultimate-bound", "decay_rate"): ["k_p*(1 + k_d)**(-1)", "1/((1 + k_d)/k_p)"],
    ("first-order/pd/ultimate-bound", "amplitude"): ["D*(k_p**2 + (1 + k_d)**2*omega**2)**(-1/2)",
                                                    "D/sqrt(k_p^2 + omega^2 + 2*k_d*omega^2 + k_d^2*omega^2)"],
    ("first-order/pd/constant-disturbance", "v_inf"): ["d*k_p**(-1)", "2*d/(2*k_p)"],
    ("first-order/pid/closed-loop", "v_dot"): ["d/(1 + k_d) - (k_p*v + k_i*z)/(1 + k_d)",
                                               "-(k_i*z + k_p*v - d)/(k_d + 1)"],
    ("first-order/pid/constant-disturbance", "v_inf"): ["0", "0*k_i"],
    ("first-order/pid/eigenvalues", "char_poly"): ["s**2 + k_p*s/(1 + k_d) + k_i/(1 + k_d)",
                                                   "k_d*s**2 + s**2 + k_p*s + k_i"],
    ("first-order/pid/eigenvalues", "hurwitz"): ["Min(k_i, k_p) > 0", "(k_i > 0) & (k_p*k_i > 0)"],
    ("first-order/pid/time-varying", "amplitude"): [
        "D/sqrt((k_i/omega - (1 + k_d)*omega)**2 + k_p**2)",
        "D*omega*((k_i - omega**2 - k_d*omega**2)**2 + k_p**2*omega**2)**(-1/2)"],
    ("first-order/high-gain/closed-loop", "v_dot"): ["(tau*d - v)/tau", "d - v*tau**(-1)"],
    ("first-order/high-gain/ultimate-bound", "bound"): ["D/(1/tau)", "tau*sqrt(D**2)"],
    ("first-order/high-gain/order-reduction", "v_reduced"): ["0*tau", "tau - tau"],
    ("first-order/high-gain/control-peak", "u_peak"): ["sqrt(v_0**2)/tau", "Max(v_0, -v_0)/tau"],
    ("double-integrator/position-only/polar", "r_dot"): ["0*k", "k - k"],
    ("double-integrator/position-only/polar", "theta_dot"): ["-k**(1/2)", "-k/sqrt(k)"],
    ("double-integrator/position-only/polar", "period"): ["2*pi*k**(-1/2)", "2*pi*sqrt(k)/k"],
    ("double-integrator/position-only/eigenvalues", "eigenvalues"): ["[-I*sqrt(k), I*sqrt(k)]",
                                                                     "[sqrt(-k), -sqrt(-k)]"],
    ("double-integrator/velocity-only/limit", "x1_inf"): ["(k*x1_0 + x2_0)/k", "x1_0 + x2_0*k**(-1)"],
    ("double-integrator/velocity-only/limit", "x2_inf"): ["0", "0*x2_0"],
    ("double-integrator/velocity-only/eigenvalues", "eigenvalues"): ["[-k, 0]", "[0*k, -k]"],
    ("double-integrator/differentiator-noise", "gain"): ["sqrt(omega**2)", "omega**2/omega"],
    ("double-integrator/differentiator-noise", "u_noise"): ["k2*(a*omega)", "a*omega*k2"],
    ("double-integrator/differentiator-noise", "u_noise_total"): ["sqrt(a**2*k1**2 + a**2*k2**2*omega**2)",
                                                                  "a*k1*sqrt(1 + (k2*omega/k1)**2)"],
    ("double-integrator/pd/eigenvalues", "char_poly"): ["(s + k2/2)**2 + k1 - k2**2/4", "3*s**2 + 3*k2*s + 3*k1"],
    ("double-integrator/pd/eigenvalues", "eigenvalues"): [
        "[(-k2 - sqrt(k2**2 - 4*k1))/2, (-k2 + sqrt(k2**2 - 4*k1))/2]",
        "[-k2/2 + sqrt(k2**2/4 - k1), -k2/2 - sqrt(k2**2/4 - k1)]"],
    ("double-integrator/pd/eigenvalues", "omega_n"): ["k1**(1/2)", "k1/sqrt(k1)"],
    ("double-integrator/pd/eigenvalues", "zeta"): ["k2*sqrt(k1)/(2*k1)", "k2/sqrt(4*k1)"],
    ("double-integrator/pd/eigenvalues", "hurwitz"): ["Min(k1, k2) > 0", "(k2 > 0) & (k1*k2 > 0)"],
    ("double-integrator/pd/decoupling", "xi1"): ["x2 - lambda2*x1", "x2 + (k2 + sqrt(k2**2 - 4*k1))*x1/2"],
    ("double-integrator/pd/decoupling", "xi2"): ["x2 - lambda1*x1", "x2 + (k2 - sqrt(k2**2 - 4*k1))*x1/2"],
    ("double-integrator/pd/constant-disturbance", "x1_inf"): ["d*k1**(-1)", "(2*d)/(2*k1)"],
    ("double-integrator/pd/constant-disturbance", "x2_inf"): ["0", "0*d"],
    ("double-integrator/twisting/zero-crossings", "q"): ["sqrt((k1 - k2)/(k1 + k2))",
                                                         "sqrt(k1**2 - k2**2)/(k1 + k2)"],
    ("double-integrator/twisting/finite-time", "T"): ["x2_0*(1/(k1 + k2) + q/(k1 - k2))/(1 - q)",
                                                      "x2_0*(1/(k1 + k2) + 1/sqrt(k1**2 - k2**2))/(1 - q)"],
    ("double-integrator/twisting/robust", "condition"): ["(k1 > k2 + D) & (k2 > D)", "Min(k1 - k2, k2) > D"],
    ("double-integrator/twisting/robust", "q_worst"): ["sqrt((k1 - k2 + D)/(k1 + k2 - D))",
                                                       "sqrt((D + k1 - k2)*(k1 + k2 - D))/(k1 + k2 - D)"],
    ("double-integrator/relay", "energy"): ["(x2**2 + 2*k*Abs(x1))/2", "x2**2/2 + k*sqrt(x1**2)"],
    ("double-integrator/super-twisting", "phi_inf"): ["-1*d", "0 - d"],
    ("double-integrator/super-twisting", "condition"): ["(L < k2) & (k1**2*(k2 - L) >= 4*L*(k2 + L))",
                                                        "(k2 - L > 0) & (k1**2 >= 4*L*(k2 + L)/(k2 - L))"],
    ("high-gain/closed-loop", "x2_dot"): ["d - k_p*x1/tau - k_d*x2/tau", "(tau*d - k_p*x1 - k_d*x2)/tau"],
    ("high-gain/eigenvalues", "char_poly"): ["s**2 + k_d*s/tau + k_p/tau", "tau*(s**2 + (k_d*s + k_p)/tau)"],
    ("high-gain/eigenvalues", "slow"): ["(-k_d + sqrt(k_d**2 - 4*tau*k_p))/(2*tau)",
                                        "-(k_p*k_d**2 + k_p**2*tau)/k_d**3"],
    ("high-gain/eigenvalues", "fast"): ["(-k_d - sqrt(k_d**2 - 4*tau*k_p))/(2*tau)", "(k_p*tau - k_d**2)/(k_d*tau)"],
    ("high-gain/singular-perturbation", "manifold"): ["sigma", "x1 + k_d*x2/k_p"],
    ("high-gain/singular-perturbation", "x1_reduced"): ["x1_0/exp(k_p*t/k_d)", "x1_0*exp(-t*k_p/k_d)"],
    ("high-gain/tikhonov", "error_order"): ["2 - 1", "k_p/k_p"],
    ("high-gain/disturbance", "x1_inf"): ["d/(k_p/tau)", "tau*d*k_p**(-1)"],
    ("high-gain/control-peak", "u_0"): ["-k_p*x1_0/tau - k_d*x2_0/tau", "-(k_p*x1_0 + k_d*x2_0)*tau**(-1)"],
    ("high-gain/sliding-surface", "surface"): ["sigma", "2*k_p*x1 + 2*k_d*x2"],
    ("sliding-mode/finite-gain", "reach_time_bound"): ["Abs(sigma_0)/eta", "sqrt((x2_0 + c*x1_0)**2)/eta"],
    ("sliding-mode/finite-gain", "u_bound"): ["c*Abs(x2) + K", "c*sqrt(x2**2) + D + eta"],
    ("sliding-mode/equivalent-control", "u_eq"): ["-(c*x2 + d)", "-d - x2*c"],
    ("actuator/saturation", "slide_condition"): ["U - D > k_p*Abs(x2)/k_d", "k_d*(U - D) > k_p*Abs(x2)"],
    ("actuator/saturation", "region"): ["(U - D)*(k_d/k_p)**2", "k_d**2*U/k_p**2 - k_d**2*D/k_p**2"],
    ("actuator/bandwidth-first-order", "char_poly"): ["s**2 + s/T_a + 1/(T_a*tau)", "tau*s*(T_a*s + 1) + 1"],
    ("actuator/bandwidth-first-order", "zeta"): ["sqrt(tau/T_a)/2", "sqrt(tau*T_a)/(2*T_a)"],
    ("actuator/bandwidth-double-integrator", "char_poly"): ["s**3 + s**2/T_a + k_d*s/(T_a*tau) + k_p/(T_a*tau)",
                                                             "tau*s**2*(T_a*s + 1) + k_d*s + k_p"],
    ("actuator/bandwidth-double-integrator", "hurwitz"): ["k_d/k_p > T_a", "T_a < k_d/k_p"],
    ("actuator/delay", "gain_limit"): ["pi/h/2", "asin(1)/h"],
}


def test_every_quantity_has_two_other_forms():
    quantities = {(c, q.name) for c in cp.claim_ids() for q in cp.get_claim(c).quantities}
    assert set(OTHER_FORMS) == quantities and all(len(v) == 2 for v in OTHER_FORMS.values())


FORMS = [(c, n, f) for (c, n), forms in OTHER_FORMS.items() for f in forms]


@pytest.mark.parametrize("cid,name,text", FORMS)
def test_a_right_answer_in_another_form_is_right(cid, name, text):
    a = cp.check_answer(cp.get_claim(cid), name, text, draws=2)
    assert a.grade is not cp.Grade.WRONG, a.reason
    assert a.grade is cp.Grade.RIGHT, a.reason
