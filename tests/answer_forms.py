"""100 right and 100 wrong answers in forms the lecture's tests never used: typed text and
typography, equations, conditions that need a case split, decimals at their figures, and the
mistakes students make. Each is ``(claim, quantity, answer, expected verdict)``. Used by
tests/test_answers.py and benchmarks/judge_forms.py (which prints the counts and diagnoses)."""

P = "first-order/p/ultimate-bound"
PC = "first-order/p/constant-disturbance"
PI = "first-order/pi/eigenvalues"
PIT = "first-order/pi/time-varying"
PD = "first-order/pd/ultimate-bound"
PDC = "first-order/pd/closed-loop"
PID = "first-order/pid/eigenvalues"
HG = "first-order/high-gain/ultimate-bound"
HGP = "first-order/high-gain/control-peak"
DI = "double-integrator/pd/eigenvalues"
DIC = "double-integrator/pd/constant-disturbance"
POL = "double-integrator/position-only/polar"
VEL = "double-integrator/velocity-only/limit"
TW = "double-integrator/twisting/zero-crossings"
TWR = "double-integrator/twisting/robust"
ST = "double-integrator/super-twisting"
HGE = "high-gain/eigenvalues"
SM = "sliding-mode/finite-gain"
ACT = "actuator/bandwidth-double-integrator"
DEL = "actuator/delay"
BW = "actuator/bandwidth-first-order"
NOISE = "double-integrator/differentiator-noise"

RIGHT = [
    (P, "bound", "D·k_p⁻¹"), (P, "bound", "bound = D/k_p"), (P, "bound", "D ÷ k_p"), (P, "bound", "1.0*D/k_p"),
    (P, "bound", "(2*D)/(2*k_p)"), (P, "lyapunov_bound", "D/(μ·k_p)"), (P, "lyapunov_bound", "D*(mu*k_p)^-1"),
    (PC, "v_inf", "d/k_p"), (PC, "v_inf", "v_inf = d·k_p⁻¹"), (PC, "v_inf", "0.5*d/(0.5*k_p)"),
    (PI, "hurwitz", "k_p > 0, k_i > 0"), (PI, "hurwitz", "k_p > 0 && k_i > 0"), (PI, "hurwitz", "k_p > 0 and k_i > 0"),
    (PI, "hurwitz", "k_p*k_i > 0 & k_p + k_i > 0"), (PI, "hurwitz", "Min(k_p, k_i) > 0"),
    (PI, "hurwitz", "not (k_p <= 0 or k_i <= 0)"), (PI, "hurwitz", "k_p ≥ 0 ∧ k_i > 0 ∧ k_p ≠ 0"),
    (PI, "hurwitz", "(k_p*k_i > 0) & (k_i + k_p > 0)"), (PI, "char_poly", "s² + k_p·s + k_i"),
    (PI, "char_poly", "2*s**2 + 2*k_p*s + 2*k_i"), (PI, "char_poly", "char_poly = s^2 + k_p s^1 + k_i".replace(" s^1", "*s")),
    (PIT, "amplitude", "D·ω/√((k_i − ω²)² + k_p²·ω²)"), (PIT, "amplitude", "D*omega*((k_i - omega**2)**2 + (k_p*omega)**2)**-0.5"),
    (PD, "bound", "D/k_p"), (PD, "decay_rate", "k_p/(k_d + 1)"), (PD, "decay_rate", "k_p·(1 + k_d)⁻¹"),
    (PD, "amplitude", "D/√(k_p² + (1 + k_d)²·ω²)"), (PDC, "v_dot", "(d − k_p·v)/(1 + k_d)"),
    (PDC, "v_dot", "d/(1 + k_d) - k_p*v/(1 + k_d)"), (PDC, "v_dot", "v_dot = -(k_p*v - d)/(k_d + 1)"),
    (PID, "hurwitz", "k_p > 0, k_i > 0"), (PID, "hurwitz", "(k_p*k_i > 0) & (k_p + k_i > 0)"),
    (PID, "char_poly", "(1 + k_d)·s² + k_p·s + k_i"), (HG, "bound", "τ·D"), (HG, "bound", "D*tau"),
    (HGP, "u_peak", "|v_0|/τ".replace("|v_0|", "Abs(v_0)")), (HGP, "u_peak", "sqrt(v_0**2)/tau"),
    (DI, "omega_n", "√k1"), (DI, "omega_n", "k1**0.5"), (DI, "zeta", "k2/(2·√k1)"), (DI, "zeta", "0.5*k2/sqrt(k1)"),
    (DI, "hurwitz", "k1 > 0, k2 > 0"), (DI, "hurwitz", "k1*k2 > 0 & k1 + k2 > 0"), (DI, "char_poly", "s² + k2·s + k1"),
    (DI, "eigenvalues", "[(-k2 - sqrt(k2**2 - 4*k1))/2, (-k2 + sqrt(k2**2 - 4*k1))/2]"),
    (DI, "eigenvalues", "(-k2 + √(k2² − 4·k1))/2, (-k2 − √(k2² − 4·k1))/2"),
    (DIC, "x1_inf", "d/k1"), (DIC, "x2_inf", "0"), (DIC, "x1_inf", "x1_inf = d·k1⁻¹"),
    (POL, "theta_dot", "-√k"), (POL, "period", "2π/√k"), (POL, "period", "6.2832/sqrt(k)"), (POL, "r_dot", "0"),
    (VEL, "x1_inf", "x1_0 + x2_0/k"), (VEL, "x1_inf", "(k·x1_0 + x2_0)/k"), (VEL, "x2_inf", "0.0"),
    (TW, "q", "√((k1 − k2)/(k1 + k2))"), (TW, "q", "sqrt(k1 - k2)/sqrt(k1 + k2)"), (TW, "q", "((k1-k2)/(k1+k2))^0.5"),
    (TWR, "condition", "k1 − k2 > D, k2 > D"), (TWR, "condition", "(k2 > D) && (k1 > k2 + D)"),
    (TWR, "condition", "Min(k2, k1 - k2) > D"),
    (ST, "condition", "k2 > L, k1 >= 2*sqrt(L*(k2 + L)/(k2 - L))"),
    (ST, "condition", "(k2 > L) & (k1**2*(k2 - L) >= 4*L*(k2 + L))"), (ST, "phi_inf", "-d"),
    (HGE, "char_poly", "τ·s² + k_d·s + k_p"), (HGE, "slow", "-k_p/k_d - k_p**2*tau/k_d**3"),
    (SM, "reach_time_bound", "|x2_0 + c·x1_0|/η".replace("|x2_0 + c·x1_0|", "Abs(x2_0 + c*x1_0)")),
    (SM, "u_bound", "c·|x2| + K".replace("|x2|", "Abs(x2)")), (SM, "u_bound", "c*Abs(x2) + D + eta"),
    (ACT, "hurwitz", "k_d > T_a·k_p"), (ACT, "hurwitz", "k_d/k_p > T_a"), (ACT, "hurwitz", "k_d - T_a*k_p > 0"),
    (ACT, "char_poly", "T_a·τ·s³ + τ·s² + k_d·s + k_p"), (DEL, "gain_limit", "π/(2·h)"), (DEL, "gain_limit", "1.5708/h"),
    (DEL, "gain_limit", "1.57/h"), (DEL, "gain_limit", "0.5*pi/h"), (DEL, "gain_limit", "gain_limit = 1.570796/h"),
    (BW, "zeta", "√(τ/T_a)/2"), (BW, "zeta", "0.5*sqrt(tau/T_a)"), (BW, "zeta", "sqrt(tau)/(2*sqrt(T_a))"),
    (BW, "char_poly", "T_a·τ·s² + τ·s + 1"), (NOISE, "gain", "ω"), (NOISE, "u_noise", "k2·a·ω"),
    (NOISE, "u_noise_total", "a·√(k1² + k2²·ω²)"), (NOISE, "u_noise_total", "sqrt(a**2*k1**2 + a**2*k2**2*omega**2)"),
    (P, "bound", "D/k_p*(sin(k_p)**2 + cos(k_p)**2)"), (PC, "v_inf", "d/k_p*exp(log(2) - log(2))"),
    (P, "bound", "0.333333333333333*3*D/k_p"), (HG, "bound", "D·τ·cos(0)"), (PI, "hurwitz", "k_i > 0, k_p > 0, True"),
    (PC, "v_inf", "d*k_p/(k_p**2)"), (TW, "q", "sqrt(1 - 2*k2/(k1 + k2))"), (DI, "omega_n", "exp(log(k1)/2)"),
    (DIC, "x2_inf", "0*k1"), (POL, "period", "6.3/sqrt(k)"), (PI, "hurwitz", "k_p ≥ 0, k_p ≠ 0, k_i > 0"),
    (DI, "hurwitz", "k1 > 0 & k2 > 0 | False"), (TW, "q", "√(k1 − k2)·(k1 + k2)^(−1/2)"),
]

WRONG = [
    (P, "bound", "2·D/k_p"), (P, "bound", "D/(2*k_p)"), (P, "bound", "-D/k_p"), (P, "bound", "k_p/D"),
    (P, "bound", "D/k_p + 1"), (P, "bound", "D/(k_p*(1 + k_d))".replace("k_d", "mu")), (P, "lyapunov_bound", "D/k_p"),
    (P, "lyapunov_bound", "mu*D/k_p"), (PC, "v_inf", "0"), (PC, "v_inf", "d"), (PC, "v_inf", "k_p/d"),
    (PC, "v_inf", "0.5*d/k_p"), (PI, "hurwitz", "k_p > 0"), (PI, "hurwitz", "k_p ≥ 0, k_i > 0"),
    (PI, "hurwitz", "k_p > 0 || k_i > 0"), (PI, "hurwitz", "k_p*k_i > 0"), (PI, "hurwitz", "k_p > 1, k_i > 0"),
    (PI, "hurwitz", "k_p + k_i > 0"), (PI, "hurwitz", "k_p**2 > 0, k_i > 0"), (PI, "char_poly", "s² − k_p·s + k_i"),
    (PI, "char_poly", "s² + k_i·s + k_p"), (PI, "char_poly", "s**2 + k_p*s"), (PIT, "amplitude", "D/√((k_i − ω²)² + k_p²·ω²)"),
    (PIT, "amplitude", "D*omega/sqrt((k_p - omega**2)**2 + k_i**2*omega**2)"), (PD, "bound", "D/(k_p*(1 + k_d))"),
    (PD, "bound", "D*(1 + k_d)/k_p"), (PD, "decay_rate", "k_p"), (PD, "decay_rate", "k_p*(1 + k_d)"),
    (PD, "decay_rate", "k_p/k_d"), (PD, "amplitude", "D/√(k_p² + ω²)"), (PDC, "v_dot", "d - k_p*v"),
    (PDC, "v_dot", "(d + k_p*v)/(1 + k_d)"), (PDC, "v_dot", "(d - k_p*v)/(1 - k_d)"), (PDC, "v_dot", "(d - 2*k_p*v)/(1 + k_d)"),
    (PID, "hurwitz", "k_p > 0, k_i > 0, k_d > 0"), (PID, "hurwitz", "k_i > 0"), (PID, "char_poly", "s² + k_p·s + k_i"),
    (PID, "char_poly", "(1 + k_d)*s**2 + k_i*s + k_p"), (HG, "bound", "D/τ"), (HG, "bound", "τ"), (HG, "bound", "2*tau*D"),
    (HGP, "u_peak", "v_0/tau"), (HGP, "u_peak", "Abs(v_0)*tau"), (DI, "omega_n", "k1"), (DI, "omega_n", "√k2"),
    (DI, "zeta", "k2/√k1"), (DI, "zeta", "k1/(2*sqrt(k2))"), (DI, "zeta", "0.55*k2/sqrt(k1)"),
    (DI, "hurwitz", "k1 > 0"), (DI, "hurwitz", "k1 ≥ 0, k2 ≥ 0"), (DI, "hurwitz", "k1 > 0 || k2 > 0"),
    (DI, "char_poly", "s² + k1·s + k2"), (DI, "eigenvalues", "[-k2, -k1]"),
    (DI, "eigenvalues", "[(-k2 + sqrt(k2**2 - 4*k1))/2, (-k2 + sqrt(k2**2 - 4*k1))/2]"), (DIC, "x1_inf", "d/k2"),
    (DIC, "x1_inf", "0"), (DIC, "x2_inf", "d/k1"), (POL, "theta_dot", "√k"), (POL, "theta_dot", "-k"),
    (POL, "period", "π/√k"), (POL, "period", "2π·√k"), (POL, "period", "6.2/sqrt(k)"), (VEL, "x1_inf", "x1_0"),
    (VEL, "x1_inf", "x1_0 + x2_0*k"), (VEL, "x1_inf", "x1_0 - x2_0/k"), (VEL, "x2_inf", "x2_0"),
    (TW, "q", "(k1 − k2)/(k1 + k2)"), (TW, "q", "√((k1 + k2)/(k1 − k2))"), (TW, "q", "sqrt(k2 - k1)/sqrt(k1 + k2)".replace("k2 - k1", "k1 - 2*k2")),
    (TWR, "condition", "k1 > k2, k2 > D"), (TWR, "condition", "k1 − k2 > D"), (TWR, "condition", "k2 > D || k1 - k2 > D"),
    (TWR, "condition", "k1 - k2 >= D, k2 > D"), (ST, "condition", "k2 > L, k1 >= sqrt(L*(k2 + L)/(k2 - L))"),
    (ST, "condition", "k2 > L"), (ST, "condition", "k2 > 1.1*L, k1 > 1.5*sqrt(L)"), (ST, "phi_inf", "d"),
    (ST, "phi_inf", "0"), (HGE, "char_poly", "τ·s² + k_p·s + k_d"), (HGE, "slow", "-k_p/k_d"),
    (HGE, "slow", "-k_d/k_p"), (SM, "reach_time_bound", "Abs(x2_0 + c*x1_0)*eta"), (SM, "reach_time_bound", "Abs(x2_0)/eta"),
    (SM, "u_bound", "c*Abs(x2)"), (SM, "u_bound", "K"), (ACT, "hurwitz", "k_d > k_p"), (ACT, "hurwitz", "k_p > T_a·k_d"),
    (ACT, "hurwitz", "k_d >= T_a*k_p"), (ACT, "char_poly", "T_a·τ·s³ + τ·s² + k_p·s + k_d"), (DEL, "gain_limit", "π/h"),
    (DEL, "gain_limit", "1.58/h"), (DEL, "gain_limit", "2/(pi*h)"), (DEL, "gain_limit", "1.5708/h**2"),
    (BW, "zeta", "√(T_a/τ)/2"), (BW, "zeta", "sqrt(tau/T_a)"), (BW, "char_poly", "T_a·τ·s² + s + τ"), (NOISE, "gain", "ω²"),
    (NOISE, "u_noise", "a·ω"), (NOISE, "u_noise_total", "a·(k1 + k2·ω)"), (HGP, "u_peak", "Abs(v_0)/tau**2"),
]

# --- what a student is shown: conditions refuted on a boundary, the notes' notation, reciprocals and powers
# Each is (claim, quantity, answer, verdict, the diagnosis's kind or None). A wrong one must carry a
# counterexample that separates it from the derived value, and its diagnosis must be of that kind.
SEEN = [
    # conditions whose counterexample is on a boundary (>= where > is meant)
    (PI, "hurwitz", "k_p >= 0 and k_i >= 0", "wrong", "necessary"), (PI, "hurwitz", "k_p > 0 and k_i >= 0", "wrong", "necessary"),
    (PID, "hurwitz", "k_p >= 0, k_i > 0", "wrong", "necessary"), (DI, "hurwitz", "k1 >= 0 & k2 >= 0", "wrong", "necessary"),
    (ACT, "hurwitz", "k_d >= T_a*k_p", "wrong", "necessary"), (TWR, "condition", "(k1 - k2 >= D) & (k2 > D)", "wrong", None),
    (DI, "hurwitz", "k1 > 0 & k2 > 1", "wrong", "sufficient"),
    # the notes' notation, read as they print it
    (TW, "q", "sqrt(k_1 - k_2)/sqrt(k_1 + k_2)", "right", None), (DEL, "gain_limit", "π/(2h)", "right", None),
    (P, "bound", "=D/k_p", "right", None), (HG, "bound", "τ D", "right", None), (DI, "char_poly", "s^2 + k_2 s + k_1", "right", None),
    (VEL, "x1_inf", "x_{1,0} + x_{2,0}/k", "right", None), (DIC, "x1_inf", "d/k_1", "right", None),
    (PDC, "v_dot", "(d - k_p v)/(1 + k_d)", "right", None), (PIT, "amplitude", "D ω/√((k_i − ω²)² + k_p² ω²)", "right", None),
    (DI, "omega_n", "√k_1", "right", None), (HGP, "u_peak", "|v_0|/τ", "right", None),
    # reciprocals and powers
    (TW, "q", "sqrt(k1 + k2)/sqrt(k1 - k2)", "wrong", "reciprocal"), (P, "bound", "k_p/D", "wrong", "reciprocal"),
    (DI, "zeta", "2*sqrt(k1)/k2", "wrong", "reciprocal"), (DEL, "gain_limit", "1.5708/h**2", "wrong", "power"),
    (DEL, "gain_limit", "pi/(2*h**2)", "wrong", "power"), (P, "bound", "D/k_p**2", "wrong", "power"),
    (HG, "bound", "tau**2*D", "wrong", "power"), (DI, "omega_n", "k1", "wrong", "power"),
    (PC, "v_inf", "d*k_p", "wrong", "power"), (DEL, "gain_limit", "2*h/pi", "wrong", "reciprocal"),
]
