"""A counterexample a student can see: the claim's loop simulated at the point where an answer
fails, against what the answer predicts there (data from :func:`~controlproofs.portraits.counterexample`,
drawn by :mod:`controlproofs.plotting`)."""

from __future__ import annotations

from typing import Mapping


def counterexample_svg(claim, name: str, text: str, point: Mapping[str, float]) -> bytes:
    """The SVG of the counterexample of the answer ``text`` for the quantity ``name`` of ``claim``,
    at ``point`` (the middle of each parameter's range where the point gives none)."""
    from .answers.decimals import exact_form
    from .answers.judge import parse_answer, prepare
    from .plotting import figure_bytes, plot_figure
    from .portraits import counterexample

    setup = prepare(claim, 0, 1, {})
    q, expr, decimals = parse_answer(setup, name, text)
    values = {p.name: (p.low + p.high) / 2 for p in claim.parameters}
    values.update({k: float(v) for k, v in point.items()})
    return figure_bytes(plot_figure(counterexample(claim, q, exact_form(expr, decimals), values)), "svg")
