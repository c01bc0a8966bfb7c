"""Phase portraits as data: trajectories of a loop from several initial states (no drawing here).

:func:`phase_portrait` simulates (by :func:`~controlproofs.simulation.simulate_loop`); the
plotting module draws the result. Derivations declare their figures with :func:`figure`.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

import numpy as np
import sympy as sp

from .model import ClosedLoop
from .simulation import compile_expression, simulate_loop

_FIGURES: dict = {}


@dataclass(frozen=True)
class PhasePortrait:
    """Trajectories in the plane of two states, with curves to draw beside them (a surface)."""

    name: str
    title: str
    x: str
    y: str
    trajectories: tuple
    curves: tuple = ()
    caption: str = ""


def phase_portrait(name: str, title: str, loop: ClosedLoop, params: Mapping[str, float], starts: Sequence[dict],
                   t_end: float = 10.0, x: str | None = None, y: str | None = None, disturbance=0.0,
                   curves: Sequence[tuple] = (), caption: str = "", samples: int = 2001) -> PhasePortrait:
    """Simulate ``loop`` from each of ``starts``; ``curves`` are ``(label, expr, (lo, hi))`` with
    ``expr`` the ``y`` coordinate as a function of the ``x`` state (a sliding surface)."""
    x = x or loop.states[0].name
    y = y or loop.states[1].name
    trajectories = tuple(simulate_loop(loop, params, s, disturbance, t_end, samples) for s in starts)
    drawn = []
    for label, expr, (lo, hi) in curves:
        xs = np.linspace(lo, hi, 200)
        fn = compile_expression(sp.sympify(expr), [sp.Symbol(x, real=True)] + [sp.Symbol(n) for n in params],
                                vectorized=True)
        drawn.append((label, xs, np.broadcast_to(fn(xs, *params.values()), xs.shape)))
    return PhasePortrait(name, title, x, y, trajectories, tuple(drawn), caption)


def figure(name: str) -> Callable:
    """Register the decorated function (no arguments, returns a :class:`PhasePortrait`) as figure ``name``."""

    def register(build: Callable) -> Callable:
        _FIGURES[name] = build
        return build

    return register


def figure_names() -> tuple:
    from .registry import claim_ids

    claim_ids()  # imports every derivation module, which registers its figures
    return tuple(_FIGURES)


@functools.lru_cache(maxsize=None)
def get_figure(name: str) -> PhasePortrait:
    figure_names()
    return _FIGURES[name]()
