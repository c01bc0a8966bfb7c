import controlproofs as cp
from controlproofs.plotting import plot_phase_portrait, save_figure


def test_every_section_b_controller_has_a_portrait():
    names = cp.figure_names()
    for topic in ("position-only", "velocity-only", "pd", "twisting", "relay", "super-twisting"):
        assert f"double-integrator/{topic}" in names


def test_portrait_is_drawn_and_saved(tmp_path, close_figures):
    portrait = cp.get_figure("double-integrator/twisting")
    assert all(traj["x1"][-1] == 0 and traj["x2"][-1] == 0 for traj in portrait.trajectories)
    fig = plot_phase_portrait(portrait)
    assert len(fig.axes[0].lines) >= 2 * len(portrait.trajectories)
    png, svg = save_figure(fig, tmp_path / "twisting")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and b"<svg" in svg.read_bytes()[:400]


def test_section_c_and_d_figures(tmp_path, close_figures):
    from controlproofs.plotting import plot_figure

    sweep = cp.get_figure("high-gain/tikhonov")
    assert abs(sweep.slope - 1) < 0.1 and list(sweep.errors) == sorted(sweep.errors, reverse=True)
    locus = cp.get_figure("actuator/poles")
    assert all(max(p.real for p in poles) < 0 for poles in locus.poles)  # k_d > T_a k_p: stable for every tau
    assert max(abs(p.imag) for p in locus.poles[-1]) > 10 * max(abs(p.imag) for p in locus.poles[0])
    for name in ("high-gain/tau-sweep", "high-gain/tikhonov", "sliding-mode/phase-plane", "actuator/poles"):
        png, svg = save_figure(plot_figure(cp.get_figure(name)), tmp_path / name.replace("/", "--"))
        assert png.stat().st_size > 1000 and svg.stat().st_size > 1000
