"""Drawing: figures from the data that analyses and portraits computed. Nothing is computed here.

Figures are made with ``matplotlib.figure.Figure`` directly (no pyplot state), and written by
:func:`save_figure` as PNG and SVG.
"""

from __future__ import annotations

import textwrap
from pathlib import Path

from matplotlib.figure import Figure

from .portraits import PhasePortrait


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


def save_figure(fig: Figure, stem: str | Path) -> tuple:
    """Write ``stem.png`` and ``stem.svg``; return their paths."""
    stem = Path(stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    paths = (stem.with_suffix(".png"), stem.with_suffix(".svg"))
    fig.savefig(paths[0], dpi=120)
    fig.savefig(paths[1])
    return paths
