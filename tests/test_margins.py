"""Stability margins: derived on the imaginary axis, measured on the loop's numeric frequency
response, and both against python-control's ``margin``; a false margin is rejected by each half."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

import controlproofs as cp
from controlproofs.checks.frequency import numeric_margins, numeric_sensitivity_peak, open_loop_parts
from controlproofs.symbolic import Comparison, Symbolic, decide
from interpreters import python

x1, x2, x3, u, d = sp.symbols("x1 x2 x3 u d", real=True)
k = sp.Symbol("k", positive=True)


@pytest.fixture(scope="module")
def third_order():
    """1/(s (s + 1) (s + 2)) under the gain k: L = k/(s (s + 1) (s + 2))."""
    plant = cp.Plant((x1, x2, x3), (x2, x3, -2 * x2 - 3 * x3 + u + d), u, d, name="three lags")
    return cp.close_loop(plant, cp.Law(-k * x1, (k,), name="P law"))


def test_the_gain_margin_is_derived_with_the_parameter_and_matches_python_control(third_order):
    margins = cp.derive_margins(k / (cp.s * (cp.s + 1) * (cp.s + 2)))
    assert margins["phase_crossover"] == sp.sqrt(2) and margins["gain_margin"] == 6 / k
    control = pytest.importorskip("control")
    for gain in (0.5, 2.0, 4.0):
        gm, pm, w180, wc = control.margin(control.tf([gain], [1, 3, 2, 0]))
        assert abs(float(margins["gain_margin"].subs(k, gain)) - gm) < 1e-9
        found = numeric_margins(open_loop_parts(third_order, {"k": gain}))
        assert abs(found["gain_margin"] - gm) < 1e-9 and abs(found["phase_crossover"] - w180) < 1e-9
        assert abs(math.degrees(found["phase_margin"]) - pm) < 1e-7 and abs(found["gain_crossover"] - wc) < 1e-9


def test_the_phase_margin_of_a_numeric_loop_is_exact():
    margins = cp.derive_margins(2 / (cp.s * (cp.s + 1) * (cp.s + 2)))
    assert abs(float(margins["phase_margin_degrees"]) - 32.6130970477744) < 1e-9
    assert sp.simplify(margins["gain_crossover"] ** 2 - (sp.sqrt(17) - 3) / 2) == 0


@pytest.mark.parametrize("kind,false", [("gain_margin", 3 / k), ("gain_margin", 6 * k),
                                        ("phase_crossover", sp.Integer(2)), ("phase_crossover", sp.sqrt(3))])
def test_a_false_margin_is_rejected_by_each_half(third_order, kind, false):
    derived = cp.derive_margins(k / (cp.s * (cp.s + 1) * (cp.s + 2)))[kind]
    check = cp.Margin(kind)
    params = {"k": 2.0}
    assert check.measure(third_order, derived, params, np.random.default_rng(0)).error <= check.tolerance
    assert decide(false, derived, Comparison.EXPRESSION, [{k: 2}]).status is Symbolic.REFUTED
    assert check.measure(third_order, false, params, np.random.default_rng(0)).error > check.tolerance


@pytest.mark.parametrize("kind", ["gain_margin", "phase_margin", "gain_crossover", "phase_crossover", "M_s"])
def test_python_control_confirms_each_margin_and_catches_a_wrong_reckoning_of_ours(third_order, kind, monkeypatch):
    """With python-control installed, a margin and M_s are confirmed by its stability_margins on
    the same loop; were our own search to find a wrong value (patched here), equal to a candidate
    made to match it, python-control's disagreement alone fails the check."""
    pytest.importorskip("control")
    from controlproofs.checks import frequency

    params = {"k": 2.0}
    check = cp.SensitivityPeak() if kind == "M_s" else cp.Margin(kind)
    parts = open_loop_parts(third_order, params)
    right = (frequency.numeric_sensitivity_peak(parts)[0] if kind == "M_s" else numeric_margins(parts)[kind])
    good = check.measure(third_order, sp.Float(right, 15), params, np.random.default_rng(0))
    assert good.error <= check.tolerance and "python-control" in good.detail and "agrees" in good.detail
    wrong = right * 1.01
    if kind == "M_s":
        monkeypatch.setattr(frequency, "numeric_sensitivity_peak", lambda p: (wrong, 1.0))
    else:
        monkeypatch.setattr(frequency, "numeric_margins", lambda p: dict(numeric_margins(p), **{kind: wrong}))
    bad = check.measure(third_order, sp.Float(wrong, 15), params, np.random.default_rng(0))
    assert bad.error > check.tolerance and "python-control's stability_margins finds" in bad.detail


@pytest.mark.parametrize("kind", ["gain_margin", "phase_margin", "gain_crossover", "phase_crossover", "M_s"])
def test_without_python_control_the_simulated_steady_state_confirms_each_margin_and_catches_ours(
        third_order, kind, monkeypatch):
    """Without python-control, each margin and M_s is confirmed by the simulated sinusoidal steady
    state of the closed loop with a sinusoid added to its control (S = 1/(1 + L) at the frequency
    it was measured at); were our own search wrong (patched), the simulation alone fails it."""
    from controlproofs.checks import frequency

    monkeypatch.setattr(frequency, "control_margins", lambda parts: None)
    params = {"k": 2.0}
    check = cp.SensitivityPeak() if kind == "M_s" else cp.Margin(kind)
    parts = open_loop_parts(third_order, params)
    peak, at = frequency.numeric_sensitivity_peak(parts)
    right = peak if kind == "M_s" else numeric_margins(parts)[kind]
    good = check.measure(third_order, sp.Float(right, 15), params, np.random.default_rng(0))
    assert good.error <= check.tolerance and "python-control" not in good.detail
    assert "simulated sinusoidal steady state" in good.detail and "agrees" in good.detail
    wrong = right * 1.01
    if kind == "M_s":
        monkeypatch.setattr(frequency, "numeric_sensitivity_peak", lambda p: (wrong, at))
    else:
        monkeypatch.setattr(frequency, "numeric_margins", lambda p: dict(numeric_margins(p), **{kind: wrong}))
    bad = check.measure(third_order, sp.Float(wrong, 15), params, np.random.default_rng(0))
    assert bad.error > check.tolerance and "differs" in bad.detail, bad.detail


def test_an_unstable_loop_has_no_steady_state_to_confirm_a_margin_by(monkeypatch):
    """k = 8 > 6: the loop of three lags is unstable; its margin (0.75) is measured on the frequency
    response, and the check says the simulation had nothing to confirm it by."""
    from controlproofs.checks import frequency

    monkeypatch.setattr(frequency, "control_margins", lambda parts: None)
    plant = cp.Plant((x1, x2, x3), (x2, x3, -2 * x2 - 3 * x3 + u + d), u, d)
    got = cp.Margin("gain_margin").measure(cp.close_loop(plant, cp.Law(-8 * x1)), sp.Rational(3, 4), {},
                                           np.random.default_rng(0))
    assert got.error <= 1e-6 and "no sinusoidal steady state" in got.detail


def test_a_false_phase_margin_fails_the_numeric_half():
    """k = 2: the phase margin 0.5692 rad; in degrees given as radians, or off by 1 %, it fails."""
    plant = cp.Plant((x1, x2, x3), (x2, x3, -2 * x2 - 3 * x3 + u + d), u, d)
    loop = cp.close_loop(plant, cp.Law(-2 * x1))
    derived = cp.derive_margins(2 / (cp.s * (cp.s + 1) * (cp.s + 2)))["phase_margin"]
    check = cp.Margin("phase_margin")
    rng = np.random.default_rng(0)
    assert check.measure(loop, derived, {}, rng).error <= check.tolerance
    assert check.measure(loop, derived * 180 / sp.pi, {}, rng).error > check.tolerance
    assert check.measure(loop, derived * sp.Rational(101, 100), {}, rng).error > check.tolerance


def test_a_loop_whose_phase_never_reaches_180_has_an_infinite_gain_margin():
    y = sp.Symbol("y", real=True)
    loop = cp.close_loop(cp.Plant((y,), (-y + u + d,), u, d), cp.Law(-k * y, (k,)))
    derived = cp.derive_margins(k / (cp.s + 1))
    assert derived["gain_margin"] is sp.oo
    check = cp.Margin("gain_margin")
    assert check.measure(loop, sp.oo, {"k": 3.0}, np.random.default_rng(0)).error == 0
    assert check.measure(loop, sp.Integer(10), {"k": 3.0}, np.random.default_rng(0)).error > check.tolerance
    with pytest.raises(cp.ModelError, match="no margin 'delay_margin'"):
        cp.Margin("delay_margin")


def test_a_false_sensitivity_peak_is_rejected_by_each_half():
    """k = 2: M_s = 2.3123 at omega = 0.9253, as python-control's |S(j omega)| on a fine grid
    gives; its inverse (the distance to -1) and a 1 % error are refused by both halves."""
    plant = cp.Plant((x1, x2, x3), (x2, x3, -2 * x2 - 3 * x3 + u + d), u, d)
    loop = cp.close_loop(plant, cp.Law(-2 * x1))
    peak = cp.derive_sensitivity_peak(2 / (cp.s * (cp.s + 1) * (cp.s + 2)))
    control = pytest.importorskip("control")
    S = 1 / (1 + control.tf([2], [1, 3, 2, 0]))
    w = np.linspace(0.9, 0.95, 20001)
    assert abs(max(abs(S(1j * w))) - float(peak["M_s"])) < 1e-9
    check = cp.SensitivityPeak()
    rng = np.random.default_rng(0)
    assert check.measure(loop, peak["M_s"], {}, rng).error <= check.tolerance
    for false in (1 / peak["M_s"], peak["M_s"] * sp.Rational(101, 100)):
        assert decide(false, peak["M_s"], Comparison.EXPRESSION, [{}]).status is Symbolic.REFUTED
        assert check.measure(loop, false, {}, rng).error > check.tolerance
    with pytest.raises(cp.DerivationError, match="derived for numbers"):
        cp.derive_sensitivity_peak(k / (cp.s + 1))


def test_the_bode_and_nyquist_figures_mark_the_margins_where_they_are(close_figures):
    from controlproofs.plotting import figure_bytes, plot_figure

    plant = cp.Plant((x1, x2, x3), (x2, x3, -2 * x2 - 3 * x3 + u + d), u, d)
    loop = cp.close_loop(plant, cp.Law(-2 * x1))
    magnitude, phase = cp.bode_figures("mine/bode", "the loop", loop, {})
    marks = {label: (xs[0], ys[0]) for label, xs, ys, style in magnitude.lines if style == "points"}
    assert abs(marks["gain crossover"][0] - 0.7493682758222622) < 1e-9 and marks["gain crossover"][1] == 1.0
    assert abs(marks["phase crossover"][0] - math.sqrt(2)) < 1e-9
    assert abs(marks["phase crossover"][1] - 1 / 3) < 1e-9  # |L| = 1/GM there
    phase_marks = {label: ys[0] for label, xs, ys, style in phase.lines if style == "points"}
    assert abs(phase_marks["gain crossover"] - (32.61309704777443 - 180)) < 1e-7
    curve = next(line for line in phase.lines if line[3] == "line")
    assert curve[2][0] > -100 and curve[2][-1] < -250  # unwrapped: -90 at low frequency to -270
    nyquist = cp.nyquist_figure("mine/nyquist", "the loop", loop, {})
    assert "$M_s = 2.31$" in nyquist.caption
    gang = cp.gang_of_four_figure("mine/gang", "the loop", cp.close_loop(
        cp.Plant.from_transfer_function(1 / (cp.s ** 2 + cp.s)), cp.pid(2, 1, 0, reference="r")), {})
    S, T, PS = (np.array(line[2]) for line in gang.lines[:3])
    assert S[0] < 1e-2 and abs(T[0] - 1) < 1e-2 and abs(S[-1] - 1) < 1e-2 and T[-1] < 1e-2  # a type-2 loop
    assert PS[0] < 1e-2  # the integral term rejects a load at low frequency
    for plot in (magnitude, phase, nyquist, gang):
        assert figure_bytes(plot_figure(plot), "svg").startswith(b"<?xml")


def test_a_nyquist_figure_of_ones_own_is_drawn_by_figures_and_the_notes(tmp_path):
    """A pack's topic with a claim (its gain margin) and a figure (its Nyquist curve): `figures`
    writes the SVG, and the notes page shows the figure with its caption."""
    import os
    import textwrap

    pack = tmp_path / "mine"
    pack.mkdir()
    (pack / "lags.py").write_text(textwrap.dedent('''
        """Three lags: the margins of a loop of three lags under a gain."""
        import sympy as sp
        import controlproofs as cp

        x1, x2, x3, u, d = sp.symbols("x1 x2 x3 u d", real=True)
        k = sp.Symbol("k", positive=True)


        def loop():
            plant = cp.Plant((x1, x2, x3), (x2, x3, -2 * x2 - 3 * x3 + u + d), u, d, name="three lags")
            return cp.close_loop(plant, cp.Law(-k * x1, (k,), name="P law"))


        @cp.claim("mine/lags")
        def margin():
            found = cp.derive_margins(k / (cp.s * (cp.s + 1) * (cp.s + 2)))
            return cp.make_claim("mine/lags", "the gain margin is $6/k$", loop(), results=[found],
                                 parameters=[cp.Parameter(k, 0.5, 4)],
                                 quantities=[("gain_margin", found["gain_margin"], "6/k", cp.Margin("gain_margin"))])


        @cp.figure("mine/lags")
        def nyquist():
            return cp.nyquist_figure("mine/lags", "the loop of three lags under $k = 2$", loop(), {"k": 2.0})
        '''))
    env = dict(os.environ, CONTROLPROOFS_CACHE=str(tmp_path / "cache"))
    run = ["-m", "controlproofs.cli"]
    own = ["--derivations", str(pack), "--no-lecture"]
    proc = python(*run, "check", *own, env=env, timeout=600)
    assert proc.returncode == 0 and "1 of 1 claims passed" in proc.stdout, proc.stdout + proc.stderr
    proc = python(*run, "figures", *own, "--out", tmp_path / "figs", env=env, timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "figs" / "mine--lags.svg").read_bytes().startswith(b"<?xml")
    proc = python(*run, "notes", *own, "--out", tmp_path / "notes", "--format", "md", env=env, timeout=600)
    assert proc.returncode == 0, proc.stderr
    page = (tmp_path / "notes" / "mine--lags.md").read_text()
    assert "figures/mine--lags.svg" in page and "$M_{s} = 2.31$ at $\\omega = 0.9253$" in page, page


def test_a_nyquist_curve_with_an_integrator_is_drawn_near_minus_one_with_its_labels_typeset():
    """Under PI the loop transfer function runs off to infinity as omega -> 0: the figure keeps the
    part near -1 (|L| within the window, the rest left out as gaps), and its labels are mathtext."""
    from controlproofs.frequency_figures import NYQUIST_WINDOW

    loop = cp.close_loop(cp.Plant.from_transfer_function(1 / ((cp.s + 1) ** 2)), cp.pid(2, 1, 0, reference="r"))
    plot = cp.nyquist_figure("mine/pi", "the PI loop", loop, {})
    label, xs, ys, _ = plot.lines[0]
    points = np.array(xs) + 1j * np.array(ys)
    finite = points[np.isfinite(points)]
    peak = numeric_sensitivity_peak(open_loop_parts(loop, {}))[0]
    assert len(finite) > 100 and np.isnan(points).any()  # the far part is cut, the near part kept
    assert np.max(np.abs(finite)) <= NYQUIST_WINDOW * (1 + 1 / peak) * (1 + 1e-9)
    assert "\\omega" in label and plot.xlabel == "$\\mathrm{Re}\\,L$"


def test_a_requirement_on_a_margin_is_a_condition_refused_by_each_half_when_false():
    """"The margins are acceptable": a gain margin of at least 2 is 6/k >= 2, so k <= 3; stated as
    a claim it is proved and passes on the measured margins; k <= 6 (a requirement of 1) is refuted
    by the symbolic half and fails the numeric half, and so does a strict k < 2."""
    plant = cp.Plant((x1, x2, x3), (x2, x3, -2 * x2 - 3 * x3 + u + d), u, d, name="three lags")
    loop = cp.close_loop(plant, cp.Law(-k * x1, (k,)))
    margins = cp.derive_margins(k / (cp.s * (cp.s + 1) * (cp.s + 2)))
    required = margins["gain_margin"] >= 2

    def claim(form):
        return cp.make_claim("mine/acceptable", "a gain margin of at least 2", loop, results=[margins],
                             parameters=[cp.Parameter(k, 1, 4)],
                             quantities=[("acceptable", required, form, cp.MarginRequirement("gain_margin", 2),
                                          Comparison.CONDITION)])

    right = cp.check_claim(claim("k <= 3"), draws=3).quantities[0]
    assert (right.symbolic.status.value, right.numeric.status.value) == ("proved", "passed")
    for false in ("k <= 6", "k < 2"):
        q = cp.check_claim(claim(false), draws=3).quantities[0]
        assert (q.symbolic.status.value, q.numeric.status.value) == ("refuted", "failed"), (false, q)


@pytest.mark.parametrize("kind,limit,at,meets", [("phase_margin", math.pi / 4, 0.5, True),
                                                 ("phase_margin", math.pi / 4, 2.0, False),
                                                 ("M_s", 2.0, 0.5, True), ("M_s", 2.0, 2.0, False)])
def test_a_margin_requirement_is_measured_on_the_loop_and_a_bad_one_is_refused(third_order, kind, limit, at, meets):
    check = cp.MarginRequirement(kind, limit)
    says = check.measure(third_order, sp.true, {"k": at}, np.random.default_rng(0))
    assert (says.error == 0.0) is meets, says.detail
    with pytest.raises(cp.ModelError, match="no margin"):
        cp.MarginRequirement("bandwidth", 1)
    with pytest.raises(cp.ModelError, match="not a positive number"):
        cp.MarginRequirement("gain_margin", -1)
