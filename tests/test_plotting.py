import re

import pytest

import controlproofs as cp
from controlproofs.plotting import plot_phase_portrait, save_figure
from controlproofs.portraits import figure_names, get_figure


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


def _curves(ax):
    """The labelled data an axes shows: lines and scatter sets, not the helper lines at zero."""
    lines = [line for line in ax.get_lines() if len(line.get_xdata()) > 2]
    return lines + list(ax.collections)


@pytest.mark.parametrize("name", figure_names())
def test_every_figure_is_titled_labelled_typeset_and_has_a_legend_for_several_curves(name):
    from controlproofs.plotting import plot_figure
    from controlproofs.outline import topics

    fig = plot_figure(get_figure(name))
    ax = fig.axes[0]
    assert ax.get_title().strip(), "no title"
    for label in (ax.get_xlabel(), ax.get_ylabel()):
        assert label.strip(), "an axis without a label"
        assert "$" in label, f"{label!r}: the lecture's symbols are typeset with mathtext"
    for raw in ("x1", "x2", "sigma", "tau", "omega", "k_p"):
        assert not re.search(rf"(?<![\\{{_$\w]){raw}(?![\w}}])", re.sub(r"\$[^$]*\$", "", ax.get_title())), raw
    if len([c for c in _curves(ax) if c.get_label() and not c.get_label().startswith("_")]) > 1 or \
            len(_curves(ax)) > 2:
        legend = ax.get_legend()
        assert legend is not None and len(legend.get_texts()) >= 2, "several curves and no legend"
    fig.canvas.draw()  # mathtext that does not parse fails here
    assert any(name in t["figures"] for t in topics())


def test_every_topic_has_a_figure():
    from controlproofs.outline import topics

    assert all(t["figures"] for t in topics())


def test_the_measured_order_is_drawn_against_its_reference_slope():
    from controlproofs.plotting import plot_figure

    ax = plot_figure(get_figure("high-gain/tikhonov")).axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("fitted slope" in t for t in labels) and any("reference slope 1" in t for t in labels)


def test_a_figure_is_the_same_bytes_twice():
    from controlproofs.plotting import figure_bytes, plot_figure

    for fmt in ("svg", "pdf"):
        first = figure_bytes(plot_figure(get_figure("double-integrator/relay")), fmt)
        assert first == figure_bytes(plot_figure(get_figure("double-integrator/relay")), fmt)
        assert b"Date" not in first and b"CreationDate" not in first and b"Matplotlib v" not in first


def test_a_figures_labels_are_parsed_once_for_all_its_formats_and_the_bytes_are_matplotlibs():
    """Every renderer lays mathtext out with one converter (one parse cache): a figure's PDF after
    its SVG parses no label again, and the bytes are those of matplotlib's own renderers, each
    with a converter of its own."""
    import contextlib

    import matplotlib.mathtext
    import matplotlib.text

    from controlproofs import plotting
    from controlproofs.plotting import figure_bytes, plot_figure

    made = matplotlib.text.TextToPath
    fig = plot_figure(get_figure("first-order/pd"))
    parses = matplotlib.mathtext.MathTextParser._parse_cached.cache_info
    before = parses().misses
    shared = {fmt: figure_bytes(fig, fmt) for fmt in ("svg", "pdf")}
    svg_and_pdf = parses().misses - before
    before = parses().misses
    figure_bytes(fig, "pdf")
    figure_bytes(plot_figure(get_figure("first-order/pd")), "svg")
    assert svg_and_pdf > 0 and parses().misses == before  # the same labels: nothing parsed again
    assert matplotlib.text.TextToPath is made  # matplotlib's own class again after each save
    with pytest.MonkeyPatch.context() as m:  # each renderer with a converter of its own, as matplotlib makes them
        m.setattr(plotting, "_one_text_to_path", contextlib.nullcontext)
        assert {fmt: figure_bytes(fig, fmt) for fmt in ("svg", "pdf")} == shared
