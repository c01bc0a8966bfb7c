"""Verdicts a student can trust: sound decisions, checks that fail, an answer for every input."""

import json
import os
import re
import signal
import subprocess
import sys
import time

import numpy as np
from pathlib import Path

import pytest
import sympy as sp

import controlproofs as cp
from controlproofs.analysis.linear import derive_hurwitz, s
from controlproofs.cli import main
from controlproofs.errors import DerivationError, ExpressionError, InputError


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def answer(cid, name, text, **kw):
    return cp.check_answer(cp.get_claim(cid), name, text, **kw)


# --- 1. symbolic decisions ------------------------------------------------------------------------

@pytest.mark.parametrize("cid,name,text", [
    ("double-integrator/pd/eigenvalues", "hurwitz", "k1*k2 > 0"),            # both gains negative pass it
    ("double-integrator/pd/eigenvalues", "hurwitz", "(k1 >= 0) & (k2 > 0)"),  # differs only on a boundary
    ("first-order/pi/eigenvalues", "hurwitz", "(k_p >= 0) & (k_i > 0)"),
    ("first-order/pid/eigenvalues", "hurwitz", "(k_p > 0) & (k_i >= 0)"),
    ("actuator/bandwidth-double-integrator", "hurwitz", "k_d >= T_a*k_p"),
])
def test_wrong_conditions_are_refuted_by_both_halves(cid, name, text):
    a = answer(cid, name, text)
    assert a.grade is cp.Grade.WRONG
    assert a.symbolic.status is cp.Symbolic.REFUTED, a.symbolic.reason
    assert a.numeric.status is cp.Numeric.FAILED, a.numeric.detail


def test_boundary_counterexample_is_on_the_boundary():
    a = answer("first-order/pi/eigenvalues", "hurwitz", "(k_p >= 0) & (k_i > 0)")
    assert dict(a.symbolic.counterexample)["k_p"] == "0"


CONDITION_QUANTITIES = [(c, q.name) for c in cp.claim_ids() for q in cp.get_claim(c).quantities
                        if q.kind is cp.Kind.CONDITION]


@pytest.mark.parametrize("cid,name", CONDITION_QUANTITIES)
def test_every_condition_is_false_somewhere_in_its_drawing_box(cid, name):
    """A region that assumed the condition would make it vacuous: among 400 admissible draws (seed
    0), the condition holds at one and fails at another (drawing stops once both are seen)."""
    claim = cp.get_claim(cid)
    q = claim.quantity(name)
    rng = np.random.default_rng(0)
    values = set()
    for _ in range(400):
        point = {p.symbol: rng.uniform(p.low, p.high) for p in claim.parameters}
        point.update({x: rng.uniform(-2, 2) for x in claim.loop.states})
        region = claim.region.subs(point)
        if region is sp.false:
            continue
        values.add(bool(q.derived.subs(point)))
        if len(values) == 2:
            break
    assert values == {True, False}


def test_no_claim_region_assumes_a_stability_condition():
    claim = cp.get_claim("double-integrator/pd/eigenvalues")
    assert claim.region is sp.true and {p.name: p.low for p in claim.parameters} == {"k1": -2.0, "k2": -2.0}
    assert claim.quantity("omega_n").given != sp.true  # only omega_n and zeta need k1 > 0


@pytest.mark.parametrize("cid,name,text,grade", [
    ("first-order/pi/eigenvalues", "char_poly", "(k_p - 1)*(s**2 + k_p*s + k_i)", cp.Grade.WRONG),  # 0 at k_p = 1
    ("first-order/pid/eigenvalues", "char_poly", "(1 + k_d)**2*s**2 + (1 + k_d)*k_p*s + (1 + k_d)*k_i",
     cp.Grade.RIGHT),  # 1 + k_d > 0 in the region
    ("high-gain/singular-perturbation", "manifold", "(k_p*x1 + k_d*x2)/tau", cp.Grade.RIGHT),
    ("high-gain/singular-perturbation", "manifold", "(k_p - 1)*(k_p*x1 + k_d*x2)", cp.Grade.WRONG),
])
def test_a_factor_must_be_shown_non_zero(cid, name, text, grade):
    assert answer(cid, name, text).grade is grade


@pytest.mark.parametrize("name,text,grade", [
    ("slow", "(-k_d + sqrt(k_d**2 - 4*tau*k_p))/(2*tau)", cp.Grade.RIGHT),  # the exact root
    ("slow", "-k_p/k_d - k_p**2*tau/k_d**3 - 2*k_p**3*tau**2/k_d**5", cp.Grade.RIGHT),  # one more term
    ("slow", "-k_p/k_d + k_p**2*tau/k_d**3", cp.Grade.WRONG),
    ("fast", "(-k_d - sqrt(k_d**2 - 4*tau*k_p))/(2*tau)", cp.Grade.RIGHT),
    ("fast", "-k_d/tau", cp.Grade.WRONG),
])
def test_series_are_compared_as_series(name, text, grade):
    a = answer("high-gain/eigenvalues", name, text)
    assert a.grade is grade, a.reason
    if grade is cp.Grade.RIGHT:
        assert a.numeric.status is cp.Numeric.PASSED  # an error at round-off is no slope of 290


def test_unproved_is_never_right(monkeypatch, capsys):
    from controlproofs.answers import judge
    from controlproofs.symbolic import Decision

    monkeypatch.setattr(judge, "decide", lambda *a, **k: Decision(cp.Symbolic.UNPROVED, "SymPy gave up"))
    a = answer("first-order/p/ultimate-bound", "bound", "D/k_p")
    assert a.grade is cp.Grade.UNPROVED and not a.right
    assert "consistent with simulation, not proved" in a.reason
    code, out, _ = run(capsys, "check", "first-order/p/ultimate-bound", "--answer", "bound=D/k_p", "--json",
                       "--jobs", "1")
    assert code == 1 and json.loads(out)["claims"][0]["answers"]["bound"]["verdict"] == "unproved"


@pytest.mark.parametrize("cid,name,text", [
    ("sliding-mode/finite-gain", "u_bound", "c*Abs(x2) + K"),
    ("sliding-mode/finite-gain", "u_bound", "c*sqrt(x2**2) + D + eta"),
    ("double-integrator/twisting/finite-time", "T", "x2_0*(1/(k1 + k2) + q/(k1 - k2))/(1 - q)"),
    ("first-order/pi/eigenvalues", "hurwitz", "Min(k_p, k_i) > 0"),
    ("first-order/pi/eigenvalues", "hurwitz", "k_p > 0 & k_i*k_p > 0"),
    ("actuator/bandwidth-double-integrator", "hurwitz", "T_a < k_d/k_p"),
    ("first-order/pd/ultimate-bound", "amplitude", "D/sqrt(k_p^2 + (1 + k_d)^2*omega^2)"),
    ("double-integrator/twisting/zero-crossings", "q", "sqrt(k1 - k2)*sqrt(k1 + k2)/(k1 + k2)"),
    ("double-integrator/pd/decoupling", "xi1", "x2 - lambda2*x1"),
    ("first-order/p/ultimate-bound", "bound", "asin(sin(D/k_p))*0 + D/k_p"),
])
def test_right_answers_in_other_forms_are_proved(cid, name, text):
    a = answer(cid, name, text)
    assert a.grade is cp.Grade.RIGHT, a.reason


# --- Routh-Hurwitz answers every polynomial -------------------------------------------------------

@pytest.mark.parametrize("poly,stable", [
    (s ** 4 + s ** 3 + 3 * s ** 2 + 3 * s + 3, False),   # a zero in the first column
    ((s ** 2 + 1) ** 2, False),                          # a row of zeros
    (s ** 3 + s ** 2 + 4 * s + 4, False),                # a row of zeros
    (s ** 5 + 2 * s ** 4 + 3 * s ** 3 + 6 * s ** 2 + 5 * s + 3, False),
    (s ** 3 + 6 * s ** 2 + 11 * s + 6, True),
    (s ** 2 + 3 * s + 2, True),
])
def test_routh_hurwitz_of_numeric_polynomials(poly, stable):
    got = derive_hurwitz(poly)["hurwitz"]
    assert bool(got) is stable
    roots = np.roots([float(c) for c in sp.Poly(poly, s).all_coeffs()])
    assert bool(np.max(roots.real) < -1e-9) == stable


def test_routh_hurwitz_refuses_what_has_no_answer():
    with pytest.raises(DerivationError, match="zero polynomial"):
        derive_hurwitz(sp.Integer(0))
    with pytest.raises(DerivationError, match="complex coefficients"):
        derive_hurwitz(s ** 2 + sp.I * s + 1)
    y, z = sp.symbols("y z")
    assert derive_hurwitz(y * s ** 2 + y ** z * s + 2)["hurwitz"] != sp.true  # used to raise a TypeError


def test_routh_hurwitz_of_a_large_symbolic_quartic_is_bounded():
    a = sp.symbols("a0:25")
    derive_hurwitz(sum(a[i] * s ** (i % 5) for i in range(25)))  # SymPy issue 28010: minutes before


# cases of SymPy's own Routh table tests (sympy/physics/control/tests/test_routh_table.py)

B0, B1, B3 = sp.symbols("b_0 b_1 b_3")
A_NONPOS = sp.Symbol("a", nonpositive=True)


@pytest.mark.parametrize("poly,expected", [
    (s ** 6 + 2 * s ** 5 + 8 * s ** 4 + 12 * s ** 3 + 20 * s ** 2 + 16 * s + 16, sp.false),  # a row of zeros
    (B0 + B1 * s ** 2 + B1 * s + B3 * s ** 4 + B3 * s ** 3, sp.false),                    # a symbolic zero
    (-3 * s ** 2 - 2 * s - B0, B0 > 0),
])
def test_routh_cases_of_sympy(poly, expected):
    assert derive_hurwitz(poly)["hurwitz"] == expected


@pytest.mark.parametrize("poly", [B0 * s ** 2 + A_NONPOS * s + 3, B0 * s ** 2 + A_NONPOS * s - 3])
def test_routh_with_a_nonpositive_coefficient_agrees_with_the_roots(poly):
    cond = derive_hurwitz(poly)["hurwitz"]
    for a in (0, -sp.Rational(1, 2), -2):
        for b in (-3, -1, sp.Rational(1, 3), 2):
            coeffs = [float(c) for c in sp.Poly(poly.subs({A_NONPOS: a, B0: b}), s).all_coeffs()]
            stable = bool(np.max(np.roots(coeffs).real) < -1e-12) if coeffs[0] != 0 else False
            assert bool(cond.subs({A_NONPOS: a, B0: b})) == stable, (a, b)


def test_routh_of_sympy_issue_28010_is_bounded():
    """A quartic in 24 symbols that SymPy 1.14's table takes minutes over."""
    nn = dict(nonnegative=True, real=True)
    I_L, I_T, d_L, d_T, l_L, m_L, m_T, g = sp.symbols("I_L I_T d_L d_T l_L m_L m_T g", **nn)
    k = sp.symbols("k_00 k_01 k_02 k_03 k_10 k_11 k_12 k_13")
    S = sp.symbols("s_00 s_01 s_02 s_03 s_10 s_11 s_12 s_13")
    k_00, k_01, k_02, k_03, k_10, k_11, k_12, k_13 = k
    s_00, s_01, s_02, s_03, s_10, s_11, s_12, s_13 = S
    den = I_L*I_T + I_L*d_T**2*m_T + I_T*d_L**2*m_L + I_T*l_L**2*m_T + d_L**2*d_T**2*m_L*m_T
    p7 = (s**4 + s**3/den*(I_L*k_13*s_13 + I_T*k_02*s_02 - I_T*k_03*s_03 - I_T*k_12*s_12 + I_T*k_13*s_13
          + d_L**2*k_13*m_L*s_13 + d_T**2*k_02*m_T*s_02 - d_T**2*k_03*m_T*s_03 - d_T**2*k_12*m_T*s_12
          + d_T**2*k_13*m_T*s_13 - d_T*k_03*l_L*m_T*s_03 - d_T*k_12*l_L*m_T*s_12 + 2*d_T*k_13*l_L*m_T*s_13
          + k_13*l_L**2*m_T*s_13)
          + s**2/den*(I_L*d_T*g*m_T - I_L*k_11*s_11 + I_T*d_L*g*m_L + I_T*g*l_L*m_T - I_T*k_00*s_00
          + I_T*k_01*s_01 + I_T*k_10*s_10 - I_T*k_11*s_11 + d_L**2*d_T*g*m_L*m_T - d_L**2*k_11*m_L*s_11
          + d_L*d_T**2*g*m_L*m_T + d_T**2*g*l_L*m_T**2 - d_T**2*k_00*m_T*s_00 + d_T**2*k_01*m_T*s_01
          + d_T**2*k_10*m_T*s_10 - d_T**2*k_11*m_T*s_11 + d_T*g*l_L**2*m_T**2 + d_T*k_01*l_L*m_T*s_01
          + d_T*k_10*l_L*m_T*s_10 - 2*d_T*k_11*l_L*m_T*s_11 + k_02*k_13*s_02*s_13 - k_03*k_12*s_03*s_12
          - k_11*l_L**2*m_T*s_11)
          + s/den*(d_L*g*k_13*m_L*s_13 + d_T*g*k_02*m_T*s_02 - d_T*g*k_03*m_T*s_03 - d_T*g*k_12*m_T*s_12
          + d_T*g*k_13*m_T*s_13 + g*k_13*l_L*m_T*s_13 - k_00*k_13*s_00*s_13 + k_01*k_12*s_01*s_12
          - k_02*k_11*s_02*s_11 + k_03*k_10*s_03*s_10)
          + 1/den*(d_L*d_T*g**2*m_L*m_T - d_L*g*k_11*m_L*s_11 + d_T*g**2*l_L*m_T**2 - d_T*g*k_00*m_T*s_00
          + d_T*g*k_01*m_T*s_01 + d_T*g*k_10*m_T*s_10 - d_T*g*k_11*m_T*s_11 - g*k_11*l_L*m_T*s_11
          + k_00*k_11*s_00*s_11 - k_01*k_10*s_01*s_10))
    assert derive_hurwitz(p7)["hurwitz"] not in (sp.true, sp.false)


# --- 2. numeric checks that fail by measurement (the contract of every check class) ---------------

def _perturbations(q):
    d = q.claimed
    if q.comparison is cp.Comparison.POLYNOMIAL:
        return [d + 1, d + s]  # a multiple of the polynomial is the same polynomial
    if q.kind is cp.Kind.CONDITION:
        return [sp.Not(d)]
    if q.kind is cp.Kind.LIST:
        return [sp.Tuple(*(1.1 * e for e in d))]
    if isinstance(q.check, (cp.ModalCoordinate,)):
        other = [o for o in cp.get_claim("double-integrator/pd/decoupling").quantities if o.name != q.name][0].claimed
        return [d * sp.Rational(11, 10), d + 1, other, sp.Integer(1)]
    if isinstance(q.check, cp.Conserved):
        return [d * sp.Rational(11, 10), d + 1, sp.Integer(1), sp.Symbol("k", positive=True)]
    if isinstance(q.check, (cp.TikhonovSlope,)):
        return [d * sp.Rational(3, 2)]  # an order: 1.1 is within the slope's resolution
    if isinstance(q.check, (cp.ReducedSolution, cp.VanishingAfterLayer)):
        return [d + sp.Symbol("x1") + 1 if isinstance(q.check, cp.VanishingAfterLayer) else d + 1]
    if isinstance(q.check, cp.EigenvalueSeries):
        return [d * sp.Rational(11, 10)]
    if isinstance(q.check, cp.MatchesTrajectory):
        return [d * sp.Rational(11, 10), d + 1]
    return [d * sp.Rational(11, 10), d + 1] if d != 0 else [d + 1]


CONTRACT = [(c, q.name, type(q.check).__name__) for c in cp.claim_ids() for q in cp.get_claim(c).quantities
            if q.check is not None]


#: Checks no lecture claim uses, each with its own test that false candidates fail by measurement.
OWN_CONTRACT = {"FrequencyResponse": "test_symbolic_only.py::test_a_false_transfer_function_is_rejected_by_each_half",
                "StepFigure": "test_step_figures.py::test_a_false_figure_is_rejected_by_each_half",
                "Margin": "test_margins.py::test_a_false_margin_is_rejected_by_each_half",
                "MarginRequirement": "test_margins.py::test_a_requirement_on_a_margin_is_a_condition_refused_by_each_half_"
                                     "when_false",
                "SensitivityPeak": "test_margins.py::test_a_false_sensitivity_peak_is_rejected_by_each_half",
                "UltimateGain": "test_tuning.py::test_a_false_ultimate_gain_or_period_is_rejected_by_each_half",
                "Outperforms": "test_step_figures.py::test_a_claim_that_one_design_overshoots_less_is_checked_both_ways",
                "SinusoidalResponse": "test_design_rules.py::test_the_gang_of_four_is_the_simulated_steady_state_too"}


def test_every_check_class_is_under_contract():
    assert {c for _, _, c in CONTRACT} | set(OWN_CONTRACT) >= {name for name in cp.checks.__all__
                                                               if name not in ("Measurement", "NumericCheck")}
    here = Path(__file__).parent
    for test in OWN_CONTRACT.values():
        file, name = test.split("::")
        assert f"def {name}" in (here / file).read_text()


@pytest.mark.parametrize("cid,name,cls", CONTRACT)
def test_contract_perturbed_candidates_fail_by_measurement(cid, name, cls):
    """The true value passes (test_claims); perturbed ones fail numerically, symbolic half off."""
    from controlproofs.answers.judge import _run_numeric, prepare as _prepare

    claim = cp.get_claim(cid)
    q = claim.quantity(name)
    setup = _prepare(claim, 0, 3, None)
    assert _run_numeric(setup, q, q.claimed).status is cp.Numeric.PASSED
    for wrong in _perturbations(q):
        verdict = _run_numeric(setup, q, sp.sympify(wrong))
        assert verdict.status is cp.Numeric.FAILED, (wrong, verdict.detail)


def test_ultimate_bound_names_the_disturbance_that_was_worst():
    a = answer("first-order/p/ultimate-bound", "bound", "D/k_p")
    assert "under constant d = D" in a.numeric.detail or "under constant d = -D" in a.numeric.detail


def test_an_internal_error_is_not_a_measurement():
    class Broken(cp.NumericCheck):
        def measure(self, loop, candidate, params, rng):
            raise TypeError("a bug")

    with pytest.raises(TypeError, match="a bug"):
        Broken().run(cp.get_claim("first-order/p/closed-loop").loop, sp.Integer(0), [{"k_p": 1.0}],
                     [np.random.default_rng(0)])


# --- 3. settings ----------------------------------------------------------------------------------

def test_param_is_fixed_in_every_draw_of_a_condition_check():
    v = cp.check_claim(cp.get_claim("first-order/pi/eigenvalues"), fixed={"k_p": 2.0}, draws=2)
    hurwitz = [q for q in v.quantities if q.name == "hurwitz"][0]
    assert hurwitz.numeric.draws == 80 and hurwitz.numeric.worst["k_p"] == 2.0


@pytest.mark.parametrize("seed", [0, 1])
def test_super_twisting_holds_at_many_draws(seed):
    assert cp.check_claim(cp.get_claim("double-integrator/super-twisting"), seed=seed, draws=30).passed


# --- 4. every input gets an answer ----------------------------------------------------------------

BAD = [
    (["check", "first-order/pi/eigenvalues", "--answer", "hurwitz=k_p > 0 & k_i > 0", "--answer", "hurwitz=k_p>0"],
     "given twice"),
    (["check", "first-order/p", "--param", "k_p=1", "--param", "k_p=2"], "given twice"),
    (["check", "--seed", "-1"], "--seed -1"),
    (["check", "--draws", "100000"], "--draws 100000"),
    (["check", "first-order/p", "--param", "k_p=1e308"], "magnitudes"),
    (["check", "first-order/p", "--param", "k_p=1e-308"], "magnitudes"),
    (["check", "first-order/pd/closed-loop", "--param", "k_d=-0.999999999"], "boundary"),
    (["check", "actuator", "--param", "tau=1e-12"], "magnitudes"),
    (["check", "first-order/p/ultimate-bound", "--answer", "bound=1e999"], "not finite"),
    (["check", "first-order/p/ultimate-bound", "--answer", "bound=0/0"], "not a finite number"),
    (["check", "first-order/p/ultimate-bound", "--answer", "bound=D/k_p > 0 & k_p > 0"], "expected an expression"),
    (["check", "first-order/p/ultimate-bound", "--answer", "bound=[D/k_p"], "unclosed bracket"),
    (["check", "first-order/p/ultimate-bound", "--answer", "bound=[D, k_p]"], "expected an expression"),
    (["check", "first-order/p/ultimate-bound", "--answer", "bound=k_p**k_p**k_p**k_p"], "tower"),
    (["check", "first-order/p/ultimate-bound", "--answer", "bound=k_p**(k_p*10**9)"], "larger than 64"),
    (["check", "first-order/pi/eigenvalues", "--answer", "hurwitz=k_p + k_i"], "expected a condition"),
    (["check", "first-order/p", "--param", "k_x=1"], "no selected claim has a parameter 'k_x'"),
    (["simulate", "first-order/p", "--disturbance", "I < t"], "--disturbance"),
    (["simulate", "first-order/p", "--disturbance", "1/(t - 0.5)"], "singular at t = 0.5"),
    (["simulate", "first-order/p", "--disturbance", "oo"], "not finite"),
    (["simulate", "first-order/p", "--disturbance", "sin(1e9*t)"], "oscillates faster"),
    (["simulate", "first-order/p", "--disturbance", "[t, t]"], "not a list"),
    (["simulate", "first-order/p", "--t-end", "1e12"], "--t-end"),
    (["simulate", "first-order/p", "--t-end", "1e-300"], "--t-end"),
    (["simulate", "first-order", "--samples", "3"], "different loops"),
    (["simulate", "double-integrator/super-twisting", "--t-end", "1000"], "at most 200 s"),
    (["simulate", "actuator/delay", "--param", "h=1e-6", "--t-end", "10"], "intervals"),
    (["figures", "double-integrator/relay", "--out", ""], "--out ''"),
    (["figures", "double-integrator/relay", "--out", "/proc/version"], "is a file"),
    (["figures", "double-integrator/relay", "--out", "/proc/nope/x"], "cannot"),
    (["figures", "double-integrator/relay", "--out", "x" * 300], "longer than 255"),
]


@pytest.mark.parametrize("cid,answer,point", [
    ("first-order/p/ultimate-bound", "bound=sqrt(-D)", r"at D=\d"),
    ("double-integrator/pd/eigenvalues", "omega_n=sqrt(k2)", r"at k2=-\d"),
    ("first-order/pi/time-varying", "amplitude=sqrt(k_p - 5)*D", r"at (D=\S+, )?k_p=\d"),
])
def test_a_complex_answer_to_a_real_quantity_is_wrong_at_its_point(capsys, cid, answer, point):
    """Well formed and wrong: WRONG, with the admissible point where it is complex as the counterexample."""
    code, out, err = run(capsys, "check", cid, "--answer", answer, "--jobs", "1")
    assert code == 1 and "WRONG" in out and re.search("is complex " + point, " ".join(out.split())), out + err


@pytest.mark.parametrize("argv,message", BAD)
def test_bad_input_is_one_line_and_exit_2(capsys, argv, message):
    code, out, err = run(capsys, *argv)
    assert (code, out) == (2, ""), err
    assert err.count("\n") == 1 and err.startswith("controlproofs: error: ") and message in err, err


def test_the_answer_is_shown_as_read_never_raw(capsys):
    code, out, _ = run(capsys, "check", "first-order/p/ultimate-bound", "--answer", "bound=D/(2*k_p) # \x1b[8m",
                       "--jobs", "1")
    assert code == 1 and "\x1b" not in out and "answer bound = D/(2*k_p): WRONG" in out


def test_control_characters_are_escaped_in_errors(capsys):
    code, _, err = run(capsys, "check", "first-order/p", "--param", "k_p=\x1b]0;x\x07")
    assert code == 2 and "\x1b" not in err and "\x07" not in err and "\\x1b" in err


@pytest.mark.parametrize("argv", [
    ["simulate", "first-order/p", "--disturbance", "Heaviside(t - 2)", "--samples", "5"],
    ["simulate", "double-integrator/twisting/finite-time", "--disturbance", "0.5*sign(sin(5*t))", "--param", "k1=3",
     "--param", "k2=1", "--samples", "5"],
])
def test_common_disturbances_simulate(capsys, argv):
    code, out, err = run(capsys, *argv)
    assert code == 0 and len(out.splitlines()) == 6, err


def test_a_divergence_is_reported_with_where_and_when(capsys):
    code, out, err = run(capsys, "simulate", "first-order/pd/closed-loop", "--param", "k_d=-2", "--t-end", "1000")
    assert code == 0 and "diverged" in err and "at t = " in err and out.startswith("t,v")


def test_a_fault_of_ours_is_not_bad_input(capsys, monkeypatch):
    from controlproofs import cli

    def broken(args):
        raise KeyError("oops")

    monkeypatch.setitem(cli.COMMANDS, "list", broken)
    code, out, err = run(capsys, "list", "--json")
    assert code == cli.EXIT_BUG and "a bug in controlproofs" in err and err.count("\n") == 1
    assert json.loads(out)["error"]["kind"] == "internal"


def test_broken_pipe_exits_quietly():
    proc = subprocess.run(f"{sys.executable} -m controlproofs.cli list --json | head -c 10", shell=True,
                          capture_output=True, text=True)
    assert "Traceback" not in proc.stderr and proc.stderr == ""


@pytest.mark.parametrize("how", ["SIGTERM", "SIGHUP", "Ctrl-C"])
def test_an_interrupt_ends_the_workers_with_one_line(how):
    """The signal is sent once the run is under way (its worker processes started), never after a
    fixed time, so that a faster run cannot finish first: 100 draws of every claim take far longer
    than starting the workers (and the first claim's line may come last, as the longest checks
    start first)."""
    proc = subprocess.Popen([sys.executable, "-m", "controlproofs.cli", "check", "--jobs", "2", "--draws", "100"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    deadline = time.monotonic() + 300
    children = []
    while len(children) < 2 and time.monotonic() < deadline and proc.poll() is None:
        children = subprocess.run(["pgrep", "-P", str(proc.pid)], capture_output=True, text=True).stdout.split()
        time.sleep(0.02)
    assert proc.poll() is None and len(children) >= 2, "the workers were not running"
    if how == "Ctrl-C":
        os.killpg(proc.pid, signal.SIGINT)  # the terminal sends it to the whole group
    else:
        proc.send_signal(getattr(signal, how))
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130 and "Traceback" not in err and err.strip().count("\n") == 0, err

    def running(pid):
        try:
            return "zombie" not in Path(f"/proc/{pid}/status").read_text().lower()
        except OSError:  # gone
            return False

    deadline = time.monotonic() + 30  # the workers end when their parent does: waited for, never for a fixed time
    while any(running(pid) for pid in children) and time.monotonic() < deadline:
        time.sleep(0.02)
    assert not [pid for pid in children if running(pid)], "a worker outlived the interrupted run"


def test_summary_counts_answers(capsys):
    code, out, _ = run(capsys, "check", "first-order/p/ultimate-bound", "--answer", "bound=2*D/k_p", "--jobs", "1")
    assert code == 1 and out.splitlines()[-1] == "1 of 1 claims passed; 1 answer: 1 wrong"


def test_text_numbers_have_few_digits(capsys):
    _, out, _ = run(capsys, "check", "first-order/p", "--jobs", "1")
    assert all(len(tok) < 12 for line in out.splitlines() for tok in line.replace(",", " ").split()
               if tok[:1].isdigit())


@pytest.mark.parametrize("call,error", [
    (lambda: cp.get_claim(None), (InputError, TypeError)),
    (lambda: cp.check_answer(cp.get_claim("first-order/p/ultimate-bound"), "bound", "1e999"), ExpressionError),
    (lambda: cp.check_claim(cp.get_claim("first-order/p/ultimate-bound"), seed=1.5), TypeError),
    (lambda: cp.check_claim(cp.get_claim("first-order/p/ultimate-bound"), draws="5"), TypeError),
    (lambda: cp.check_claim(cp.get_claim("first-order/p/ultimate-bound"), fixed={"nope": 1.0}), InputError),
    (lambda: cp.check_answer("first-order/p/ultimate-bound", "bound", "D/k_p"), TypeError),
])
def test_the_python_api_names_the_argument(call, error):
    with pytest.raises(error):
        call()


# --- property-based and fuzz tests ----------------------------------------------------------------

hypothesis = pytest.importorskip("hypothesis")
st = hypothesis.strategies

NAMES = ["D", "k_p", "mu", "v", "t", "pi", "I", "oo", "x", "__import__"]
FUNCS = ["sqrt", "exp", "log", "sin", "Abs", "sign", "Max", "asin", "eval", "Heaviside"]
atoms = st.one_of(st.sampled_from(NAMES), st.integers(-10 ** 5, 10 ** 5).map(str),
                  st.floats(allow_nan=True, allow_infinity=True).map(repr))


def _combine(children):
    return st.one_of(
        st.tuples(children, st.sampled_from(["+", "-", "*", "/", "**", "^", ">", ">=", "&", "|", "=="]),
                  children).map(lambda t: f"({t[0]} {t[1]} {t[2]})"),
        st.tuples(st.sampled_from(FUNCS), children).map(lambda t: f"{t[0]}({t[1]})"),
        st.lists(children, max_size=3).map(lambda xs: "[" + ", ".join(xs) + "]"),
        children.map(lambda x: f"~{x}"))


grammar = st.recursive(atoms, _combine, max_leaves=12)


@hypothesis.settings(max_examples=150, deadline=None)
@hypothesis.given(st.one_of(grammar, st.text(max_size=60)))
def test_answers_raise_only_the_toolkits_input_error(text):
    claim = cp.get_claim("first-order/p/ultimate-bound")
    try:
        claim.parse(text, "answer bound", cp.Kind.SCALAR)
    except InputError:
        pass


FUZZ = ["check first-order/p/ultimate-bound --answer bound={}", "check first-order/pi/eigenvalues --answer hurwitz={}",
        "simulate first-order/p --t-end 2 --samples 3 --disturbance {}", "derive {}", "list {}",
        "check first-order/p --param k_p={}"]


@hypothesis.settings(max_examples=60, deadline=None)
@hypothesis.given(st.sampled_from(FUZZ), st.one_of(grammar, st.text(max_size=30)))
def test_cli_fuzz_gives_a_verdict_or_one_line(template, text):
    argv = template.split(" ")
    argv = [a.replace("{}", text) for a in argv] + (["--jobs", "1", "--draws", "1"] if argv[0] == "check" else [])
    import io
    from contextlib import redirect_stderr, redirect_stdout
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        code = main(argv)
    assert code in (0, 1, 2), err.getvalue()
    if code == 2:
        assert err.getvalue().count("\n") == 1 and out.getvalue() == ""
    assert "Traceback" not in err.getvalue()


def test_a_condition_whose_every_draw_is_skipped_is_an_answer(capsys):
    code, out, err = run(capsys, "check", "double-integrator/super-twisting", "--answer", "condition=k1 > 1000",
                         "--jobs", "1")
    assert code == 1 and "WRONG" in out and err == ""


@pytest.mark.parametrize("argv", [
    ["check", "actuator/delay", "--param", "h=1e-6", "--jobs", "1"],
    ["check", "first-order/pd/closed-loop", "--param", "k_d=-2", "--jobs", "1"],
])
def test_edge_values_get_a_verdict(capsys, argv):
    code, out, err = run(capsys, *argv)
    assert code == 0 and out.splitlines()[-1] == "1 of 1 claims passed", err


def test_a_counterexample_names_a_point_or_none():
    a = answer("double-integrator/position-only/polar", "r_dot", "2")
    assert "it is 2, not 0" in a.symbolic.reason and "at  " not in a.symbolic.reason
    for cid, name, text in [("high-gain/singular-perturbation", "x1_reduced", "x1_0*exp(-k_d*t/k_p)")]:
        point = dict(answer(cid, name, text).symbolic.counterexample)
        assert sp.Rational(point.get("t", "0")) >= 0
