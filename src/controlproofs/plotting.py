"""Drawing: figures from the data that analyses and portraits computed. Nothing is computed here.

Figures are made with ``matplotlib.figure.Figure`` directly (no pyplot state), and written by
:func:`save_figure` as PNG and SVG (:func:`figure_bytes` for the notes' SVG and PDF). Every figure
has a title, axes labelled with the lecture's symbols typeset (mathtext), and a legend when it
shows more than one curve.
"""

from __future__ import annotations

import contextlib
import functools
import re
from pathlib import Path

import numpy as np

from matplotlib.figure import Figure

from .portraits import ErrorSweep, LinePlot, PhasePortrait, PoleLocus, TimeResponses
from .typeset import label


_WORD = re.compile(r"(?:\$[^$]*\$|[^\s$])+")


def wrap_title(text: str, width: int = 60) -> str:
    """``text`` broken into lines of about ``width`` visible characters, never inside ``$...$``
    (a broken mathtext span would print raw).

    >>> print(wrap_title("every $|d| < D$ keeps $|v|$ below", 12))
    every
    $|d| < D$
    keeps $|v|$
    below
    """
    lines, current, length = [], [], 0
    for word in _WORD.findall(text):
        visible = len(re.sub(r"\\[A-Za-z]+|[${}^_]", "", word)) or 1
        if current and length + 1 + visible > width:
            lines.append(" ".join(current))
            current, length = [], 0
        current.append(word)
        length += visible + (1 if len(current) > 1 else 0)
    lines.append(" ".join(current))
    return "\n".join(lines)


_TITLED = {"on": True}


def mathtext(text: str) -> str:
    """Prose with maths between dollars (:mod:`controlproofs.prose`) as matplotlib mathtext:
    each piece of maths in LaTeX.

    >>> mathtext("PD under $d = D sin(omega t)$")
    'PD under $d = D \\\\sin{\\\\left(\\\\omega t \\\\right)}$'
    """
    from .prose import forms

    return "".join(p["text"] if "text" in p else f"${p['latex']}$" for p in forms(text)["parts"])


def _title(ax, text: str, width: int = 60) -> None:
    if _TITLED["on"]:
        ax.set_title(wrap_title(mathtext(text), width), fontsize=9)


def _start(traj, x: str, y: str) -> str:
    return f"from $({label(x)[1:-1]}, {label(y)[1:-1]}) = ({traj[x][0]:g}, {traj[y][0]:g})$"


def plot_phase_portrait(portrait: PhasePortrait) -> Figure:
    fig = Figure(figsize=(5.0, 4.2), layout="constrained")
    ax = fig.add_subplot()
    for k, traj in enumerate(portrait.trajectories):
        xs, ys = traj[portrait.x], traj[portrait.y]
        ax.plot(xs, ys, lw=1.2, color=f"C{k % 10}", label=_start(traj, portrait.x, portrait.y))
        ax.plot(xs[:1], ys[:1], "o", ms=4, color=f"C{k % 10}")
    for name, xs, ys in portrait.curves:
        ax.plot(xs, ys, "k--", lw=1.0, label=name)
    ax.plot([0], [0], "k+", ms=10)
    ax.axhline(0, color="0.8", lw=0.6, zorder=0)
    ax.axvline(0, color="0.8", lw=0.6, zorder=0)
    ax.set_xlabel(label(portrait.x))
    ax.set_ylabel(label(portrait.y))
    _title(ax, portrait.title, 58)
    if len(portrait.trajectories) + len(portrait.curves) > 1:
        ax.legend(fontsize=7, loc="best")
    return fig


def plot_time_responses(data: TimeResponses) -> Figure:
    fig = Figure(figsize=(5.6, 3.8), layout="constrained")
    ax = fig.add_subplot()
    for k, (value, ts, ys) in enumerate(data.curves):
        ax.plot(ts, ys, lw=1.1, color=f"C{k % 10}", label=f"${label(data.parameter)[1:-1]} = {value:g}$")
    ax.axhline(0, color="0.8", lw=0.6, zorder=0)
    ax.set_xlabel("time $t$")
    ax.set_ylabel(label(data.state))
    _title(ax, data.title, 62)
    ax.legend(fontsize=8)
    return fig


def plot_error_sweep(data: ErrorSweep) -> Figure:
    fig = Figure(figsize=(4.8, 3.8), layout="constrained")
    ax = fig.add_subplot()
    ax.loglog(data.values, data.errors, "o-", label=f"measured: fitted slope {data.slope:.3f}")
    if data.reference is not None:
        values = np.array(data.values, dtype=float)
        middle = np.exp(np.mean(np.log(values)))
        scale = np.exp(np.mean(np.log(data.errors))) / middle ** data.reference
        ax.loglog(values, scale * values ** data.reference, "k--", lw=1.0,
                  label=f"reference slope {data.reference:g} (the derived order)")
    ax.set_xlabel(label(data.parameter))
    ax.set_ylabel(data.ylabel)
    _title(ax, data.title, 58)
    ax.legend(fontsize=8)
    ax.grid(True, which="both", color="0.9")
    return fig


def plot_pole_locus(data: PoleLocus) -> Figure:
    fig = Figure(figsize=(5.0, 4.0), layout="constrained")
    ax = fig.add_subplot()
    colours = np.log10(np.repeat(np.array(data.values), [len(p) for p in data.poles]))
    poles = np.concatenate([np.array(p) for p in data.poles])
    scatter = ax.scatter(poles.real, poles.imag, c=colours, cmap="viridis", s=10)
    fig.colorbar(scatter, ax=ax, label=f"$\\log_{{10}} {label(data.parameter)[1:-1]}$")
    ax.axvline(0, color="0.6", lw=0.8)
    ax.set_xlabel(r"$\mathrm{Re}\,\lambda$")
    ax.set_ylabel(r"$\mathrm{Im}\,\lambda$")
    _title(ax, data.title, 58)
    return fig


def plot_lines(data: LinePlot) -> Figure:
    fig = Figure(figsize=(5.6, 3.9), layout="constrained")
    ax = fig.add_subplot()
    colour, dashes = -1, 0
    for name, xs, ys, style in data.lines:
        if style == "dashed":
            ax.plot(xs, ys, ("--", ":", "-.")[dashes % 3], color="0.3", lw=1.0, label=name)
            dashes += name != "_nolegend_"
            continue
        if style == "line" or colour < 0:
            colour += 1
        if style == "points":
            ax.plot(xs, ys, "o", ms=4, mfc="none", color=f"C{colour % 10}", label=name)
        else:
            ax.plot(xs, ys, lw=1.2, color=f"C{colour % 10}", label=name)
    ax.set_xscale("log" if data.logx else "linear")
    ax.set_yscale("log" if data.logy else "linear")
    ax.set_xlabel(data.xlabel)
    ax.set_ylabel(data.ylabel)
    _title(ax, data.title, 62)
    if len(data.lines) > 1:
        ax.legend(fontsize=7)
    ax.grid(True, which="both", color="0.92")
    return fig


def plot_figure(data, titled: bool = True) -> Figure:
    """Draw any figure data by its type; ``titled=False`` leaves the title out (the notes print
    it as the caption).

    >>> import controlproofs as cp
    >>> fig = plot_figure(cp.get_figure("double-integrator/relay"))
    >>> fig.axes[0].get_xlabel()
    '$x_{1}$'
    """
    drawers = {PhasePortrait: plot_phase_portrait, TimeResponses: plot_time_responses, ErrorSweep: plot_error_sweep,
               PoleLocus: plot_pole_locus, LinePlot: plot_lines}
    import matplotlib

    _TITLED["on"] = titled
    try:
        with matplotlib.rc_context({"path.simplify": False}):  # paths take the setting when made
            return drawers[type(data)](data)
    finally:
        _TITLED["on"] = True


#: Settings that make a saved figure a function of its data alone: fixed SVG ids and no dates
#: or versions in the files.
#: Paths are not simplified: which points simplification drops depends on round-off, and the
#: notes compare figures point by point (:func:`controlproofs.notes_folder.same_figure`).
REPRODUCIBLE = {"svg.hashsalt": "controlproofs", "svg.id": "figure", "svg.fonttype": "path", "pdf.compression": 6,
                "path.simplify": False}
_NO_METADATA = {"svg": {"Date": None, "Creator": None}, "pdf": {"CreationDate": None, "Creator": None, "Producer": None},
                "png": {"Software": None}}


def figure_bytes(fig: Figure, fmt: str) -> bytes:
    """``fig`` as ``svg``, ``pdf`` or ``png`` bytes; two calls give the same bytes."""
    import io

    import matplotlib

    buffer = io.BytesIO()
    with matplotlib.rc_context({k: v for k, v in REPRODUCIBLE.items() if k in matplotlib.rcParams}), _one_text_to_path():
        fig.savefig(buffer, format=fmt, metadata=_NO_METADATA[fmt], **({"dpi": 120} if fmt == "png" else {}))
    return buffer.getvalue()


@contextlib.contextmanager
def _one_text_to_path():
    """While a figure is saved, every renderer matplotlib makes takes one converter of text to
    paths, this process's, rather than one of its own (``matplotlib.text.TextToPath()``, which
    each renderer makes in its constructor). A converter holds the mathtext parser, and parsing
    is cached per parser: so each label was parsed again for a figure's SVG, again for its PDF,
    and again for the next figure with the same label ($x_1$, time $t$), a third of the time a
    notes figure takes. The converter keeps nothing else, so the bytes are the same (tested);
    where matplotlib no longer makes its renderers' converters this way, nothing changes."""
    import matplotlib.text as mtext

    made = getattr(mtext, "TextToPath", None)
    if not isinstance(made, type):  # not matplotlib's class: another save is in this block
        yield
        return
    shared = _converter(made)
    mtext.TextToPath = lambda: shared
    try:
        yield
    finally:
        mtext.TextToPath = made


@functools.lru_cache(maxsize=None)
def _converter(cls):
    """This process's one converter of text to paths (see :func:`_one_text_to_path`)."""
    return cls()


def save_figure(fig: Figure, stem: str | Path) -> tuple:
    """Write ``stem.png`` and ``stem.svg``; return their paths."""
    from .files import write_atomic

    stem = Path(stem)
    paths = (stem.with_suffix(".png"), stem.with_suffix(".svg"))
    for path in paths:
        write_atomic(path, figure_bytes(fig, path.suffix[1:]))
    return paths
