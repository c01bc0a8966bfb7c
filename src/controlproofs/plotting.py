"""Drawing: figures from the data that analyses and portraits computed. Nothing is computed here.

Figures are made with ``matplotlib.figure.Figure`` directly (no pyplot state), and written by
:func:`save_figure` as PNG and SVG.
"""

from __future__ import annotations

import os
import textwrap
from pathlib import Path

import numpy as np

from matplotlib.figure import Figure

from .portraits import ErrorSweep, PhasePortrait, PoleLocus, TimeResponses


def plot_phase_portrait(portrait: PhasePortrait) -> Figure:
    fig = Figure(figsize=(5.0, 4.2), layout="constrained")
    ax = fig.add_subplot()
    for k, traj in enumerate(portrait.trajectories):
        xs, ys = traj[portrait.x], traj[portrait.y]
        ax.plot(xs, ys, lw=1.2, color=f"C{k % 10}")
        ax.plot(xs[:1], ys[:1], "o", ms=4, color=f"C{k % 10}")
    for label, xs, ys in portrait.curves:
        ax.plot(xs, ys, "k--", lw=1.0, label=label)
    ax.plot([0], [0], "k+", ms=10)
    ax.axhline(0, color="0.8", lw=0.6, zorder=0)
    ax.axvline(0, color="0.8", lw=0.6, zorder=0)
    ax.set_xlabel(portrait.x)
    ax.set_ylabel(portrait.y)
    ax.set_title(textwrap.fill(portrait.title, 58), fontsize=9)
    if portrait.curves:
        ax.legend(fontsize=8, loc="upper right")
    return fig


def plot_time_responses(data: TimeResponses) -> Figure:
    fig = Figure(figsize=(5.6, 3.8), layout="constrained")
    ax = fig.add_subplot()
    for k, (value, ts, ys) in enumerate(data.curves):
        ax.plot(ts, ys, lw=1.1, color=f"C{k % 10}", label=f"{data.parameter} = {value:g}")
    ax.axhline(0, color="0.8", lw=0.6, zorder=0)
    ax.set_xlabel("t")
    ax.set_ylabel(data.state)
    ax.set_title(textwrap.fill(data.title, 62), fontsize=9)
    ax.legend(fontsize=8)
    return fig


def plot_error_sweep(data: ErrorSweep) -> Figure:
    fig = Figure(figsize=(4.8, 3.8), layout="constrained")
    ax = fig.add_subplot()
    ax.loglog(data.values, data.errors, "o-", label=f"fitted slope {data.slope:.3f}")
    ax.set_xlabel(data.parameter)
    ax.set_ylabel("max error after the boundary layer")
    ax.set_title(textwrap.fill(data.title, 58), fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(True, which="both", color="0.9")
    return fig


def plot_pole_locus(data: PoleLocus) -> Figure:
    fig = Figure(figsize=(5.0, 4.0), layout="constrained")
    ax = fig.add_subplot()
    colours = np.log10(np.repeat(np.array(data.values), [len(p) for p in data.poles]))
    poles = np.concatenate([np.array(p) for p in data.poles])
    scatter = ax.scatter(poles.real, poles.imag, c=colours, cmap="viridis", s=10)
    fig.colorbar(scatter, ax=ax, label=f"log10 {data.parameter}")
    ax.axvline(0, color="0.6", lw=0.8)
    ax.set_xlabel("Re")
    ax.set_ylabel("Im")
    ax.set_title(textwrap.fill(data.title, 58), fontsize=9)
    return fig


def plot_figure(data) -> Figure:
    """Draw any figure data by its type."""
    drawers = {PhasePortrait: plot_phase_portrait, TimeResponses: plot_time_responses, ErrorSweep: plot_error_sweep,
               PoleLocus: plot_pole_locus}
    return drawers[type(data)](data)


def save_figure(fig: Figure, stem: str | Path) -> tuple:
    """Write ``stem.png`` and ``stem.svg``; return their paths."""
    stem = Path(stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    paths = (stem.with_suffix(".png"), stem.with_suffix(".svg"))
    for path, options in zip(paths, ({"dpi": 120}, {})):
        # written beside the target and renamed into place: an interrupted run leaves no half file
        partial = path.with_name(f".{path.name}.partial")
        try:
            fig.savefig(partial, format=path.suffix[1:], **options)
            os.replace(partial, path)
        finally:
            if partial.exists():
                partial.unlink()
    return paths
