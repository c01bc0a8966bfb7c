"""A counterexample a student can see: the claim's loop simulated at the point where an answer
fails, against what the answer predicts there (data from :func:`~controlproofs.portraits.counterexample`,
drawn by :mod:`controlproofs.plotting`)."""

from __future__ import annotations

from typing import Mapping


def counterexample_svg(claim, name: str, text: str, point) -> bytes:
    """The SVG of the counterexample of the answer ``text`` for the quantity ``name`` of ``claim``,
    at ``point``: a :class:`~controlproofs.answers.counterexample.Counterexample` (checked to
    separate the answer from the derived value, whose values the title states), or a mapping of
    parameters (the middle of each parameter's range where the point gives none), re-checked
    here: a point where the two agree is drawn without a claim that they differ.
    """
    from .answers.counterexample import Counterexample, separates
    from .answers.decimals import exact_form
    from .answers.judge import parse_answer, prepare
    from .plotting import figure_bytes, plot_figure
    from .portraits import counterexample

    setup = prepare(claim, 0, 1, {})
    q, expr, decimals = parse_answer(setup, name, text)
    answer = exact_form(expr, decimals)
    exact = point.values if isinstance(point, Counterexample) else dict(point)
    values = {p.name: (p.low + p.high) / 2 for p in claim.parameters}
    values.update({k: float(v) for k, v in exact.items()})
    found = separates(answer, q.derived, {**values, **exact})
    return figure_bytes(plot_figure(counterexample(claim, q, answer, values, truths=found)), "svg")
