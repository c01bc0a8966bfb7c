"""The numeric half of a step-response claim: the figure measured on the simulated step.

At a parameter draw the loop is simulated from rest (every state 0) with the channel's input held
at 1 from ``t = 0`` (a reference, or the disturbance), the other inputs at 0, for ``SETTLE`` over
its slowest decay rate (``exp(-20)`` of the transient left), on a grid of :data:`SAMPLES` points
(LSODA, rtol 1e-10, atol 1e-12). The figure is read from the output's samples, each crossing
interpolated linearly and the peak by a parabola through its three samples, so that its error is
far below the check's tolerance of 1e-4 (relative):

- ``final_value``: the output at the end; ``steady_state_error``: ``1 - final_value``;
- ``ramp_error``: ``t - y`` at the end, with the input following the ramp ``t`` instead;
- ``overshoot``: ``(max y - y_inf)/|y_inf|``; ``peak_time``: the time of that maximum;
- ``rise_time``: from 10 % to 90 % of ``y_inf`` (first crossings);
- ``settling_time``: the last time the output is outside ``band`` (2 % by default) of ``y_inf``;
- ``tangent_a``, ``dead_time``: where the steepest tangent meets the axes, ``-a`` and ``L`` (the
  inputs of the step-response Ziegler-Nichols rule), its point the largest sampled rate refined by
  a parabola.

A time's error is relative; a value's (final value, error, overshoot) is relative to ``max(|value|,
1)``, so that a value of 0 is measured as well. With ``bound=True`` the candidate is a bound the
figure must not exceed (a settling bound): the error is then the relative excess ``max(0,
measured - candidate)/candidate``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import sympy as sp

from ..errors import ModelError
from ..simulation import simulate
from .base import SETTLE, Measurement, NumericCheck, candidate_value, slowest_rate
from .driving import channel, driven, sinusoidal_response

#: Samples of the simulated step.
SAMPLES = 40001
FIGURES = ("final_value", "steady_state_error", "ramp_error", "overshoot", "peak_time", "rise_time", "settling_time",
           "tangent_a", "dead_time")


def step_samples(loop, params, output: str | None, input: str | None, ramp: bool = False) -> tuple:
    """``(t, y)``: the output ``output`` (the loop's first output, else its first state; a state,
    an output, or the control ``u``) of the loop from rest with ``input`` (a reference of the loop,
    or its disturbance) held at 1."""
    names = [x.name for x in loop.inputs]
    chosen = input or (names[0] if names else loop.disturbance.name)
    if chosen != loop.disturbance.name and chosen not in names:
        raise ModelError(f"{chosen!r} is not an input of {loop.name} (its inputs: "
                         f"{', '.join(names + [loop.disturbance.name])})")
    values = dict(params)
    for name in names:
        values[name] = 1.0 if name == chosen else 0.0
    d = 1.0 if chosen == loop.disturbance.name else 0.0
    t_end = SETTLE / slowest_rate(loop, dict(values, **{loop.disturbance.name: d}))
    if ramp and chosen == loop.disturbance.name:
        from ..model import t as time

        d = time  # a ramp disturbance d = t
    elif ramp:
        from ..model import t as time

        loop = driven(loop, next(x for x in loop.inputs if x.name == chosen), time)
    t = np.linspace(0.0, t_end, SAMPLES)
    run = simulate(loop, values, {x.name: 0.0 for x in loop.states}, d, t_end, t_eval=t)
    return t, channel(loop, run, values, d, output, t)


def _crossing(t, y, level: float, start: int = 0) -> float:
    """The first time after sample ``start`` that ``y`` reaches ``level``, interpolated."""
    above = (y[start:] >= level) if level >= y[start] else (y[start:] <= level)
    hits = np.nonzero(above)[0]
    if not len(hits):
        return math.nan
    i = start + int(hits[0])
    if i == 0:
        return float(t[0])
    return float(t[i - 1] + (level - y[i - 1]) * (t[i] - t[i - 1]) / (y[i] - y[i - 1]))


def _vertex(t, z) -> tuple:
    """``(time, value)`` of the largest sample of ``z``, refined to the vertex of the parabola
    through it and its two neighbours (an even grid)."""
    i = int(np.argmax(z))
    if not 0 < i < len(t) - 1:
        return float(t[i]), float(z[i])
    a, b, c = z[i - 1], z[i], z[i + 1]
    offset = 0.5 * (a - c) / (a - 2 * b + c) if (a - 2 * b + c) != 0 else 0.0
    return float(t[i] + offset * (t[i + 1] - t[i])), float(b - 0.25 * (a - c) * offset)


def figure_of(t, y, figure: str, band: float = 0.02) -> float:
    """One figure of the sampled step response ``(t, y)`` (see the module's docstring)."""
    final = float(y[-1])
    if figure == "final_value":
        return final
    if figure == "steady_state_error":
        return 1.0 - final
    if figure == "ramp_error":
        return float(t[-1]) - final
    sign = 1.0 if final >= 0 else -1.0
    z = sign * y
    if figure in ("overshoot", "peak_time"):
        peak_t, peak = _vertex(t, z)
        return float(peak_t) if figure == "peak_time" else float((peak - abs(final)) / abs(final))
    if figure == "rise_time":
        low = _crossing(t, z, 0.1 * abs(final))
        high = _crossing(t, z, 0.9 * abs(final))
        return high - low
    if figure == "settling_time":
        outside = np.nonzero(np.abs(z - abs(final)) > band * abs(final))[0]
        if not len(outside):
            return 0.0
        i = int(outside[-1])
        if i + 1 >= len(t):
            return math.inf
        level = abs(final) * (1 + band if z[i] > abs(final) else 1 - band)
        return float(t[i] + (level - z[i]) * (t[i + 1] - t[i]) / (z[i + 1] - z[i]))
    if figure in ("tangent_a", "dead_time"):  # the steepest tangent: its intercepts -a and L
        t_i, slope = _vertex(t, np.gradient(y, t, edge_order=2))
        y_i = float(np.interp(t_i, t, y))
        a = slope * t_i - y_i
        return float(a) if figure == "tangent_a" else float(a / slope)
    raise ModelError(f"no step figure {figure!r}: one of {', '.join(FIGURES)}")


@dataclass(frozen=True)
class StepFigure(NumericCheck):
    """A figure of the unit-step response of the channel ``input -> output``, measured on the
    simulated step (see :mod:`controlproofs.checks.response`): ``figure`` one of
    :data:`FIGURES`, ``band`` the settling band, ``bound=True`` for a candidate that bounds it.

    Examples
    --------
    >>> import numpy as np, sympy as sp
    >>> import controlproofs as cp
    >>> x1, x2, u, d, r = sp.symbols("x1 x2 u d r", real=True)
    >>> plant = cp.Plant((x1, x2), (x2, u + d), u, d)
    >>> loop = cp.close_loop(plant, cp.Law(4 * (r - x1) - 2 * x2, (), inputs=(r,)))
    >>> check = StepFigure("overshoot", output="x1", input="r")
    >>> overshoot = sp.exp(-sp.pi / sp.sqrt(3))  # zeta = 1/2
    >>> check.measure(loop, overshoot, {}, np.random.default_rng(0)).error < 1e-4
    True
    >>> check.measure(loop, 2 * overshoot, {}, np.random.default_rng(0)).error > 1e-4
    True
    """

    figure: str
    output: str | None = None
    input: str | None = None
    band: float = 0.02
    bound: bool = False
    tolerance: float = 1e-4

    def __post_init__(self):
        if self.figure not in FIGURES:
            raise ModelError(f"StepFigure: no figure {self.figure!r}; one of {', '.join(FIGURES)}")

    def measure(self, loop, candidate, params, rng):
        t, y = step_samples(loop, params, self.output, self.input, ramp=self.figure == "ramp_error")
        measured = figure_of(t, y, self.figure, self.band)
        claimed = candidate_value(sp.sympify(candidate), params).real
        if not math.isfinite(measured):
            return Measurement(math.inf, f"the {self.figure.replace('_', ' ')} could not be read from the step "
                                         f"(t up to {t[-1]:.3g})")
        shown = f"{self.figure.replace('_', ' ')} {measured:.7g} on the simulated step, candidate {claimed:.7g}"
        if self.bound:
            excess = max(0.0, measured - claimed) / max(abs(claimed), 1e-12)
            return Measurement(excess, shown + (" (a bound)" if excess == 0 else " (exceeded)"))
        scale = max(abs(measured), 1e-9) if self.figure.endswith("_time") else max(abs(measured), 1.0)
        return Measurement(abs(measured - claimed) / scale, shown)


def step_figures(loop, params, output: str | None = None, input: str | None = None, band: float = 0.02) -> dict:
    """Every figure of the simulated unit step of the channel ``input -> output`` (see the
    module's docstring for how each is read): ``{"final_value", "steady_state_error", "overshoot",
    "peak_time", "rise_time", "settling_time"}``, to compare designs.

    Examples
    --------
    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x1, x2, u, d, r = sp.symbols("x1 x2 u d r", real=True)
    >>> loop = cp.close_loop(cp.Plant((x1, x2), (x2, u + d), u, d), cp.Law(4 * (r - x1) - 2 * x2, (), inputs=(r,)))
    >>> figures = cp.step_figures(loop, {}, "x1", "r")
    >>> round(figures["overshoot"], 4), round(figures["peak_time"], 4)
    (0.163, 1.8138)
    """
    t, y = step_samples(loop, params, output, input)
    return {f: figure_of(t, y, f, band) for f in ("final_value", "steady_state_error", "overshoot", "peak_time",
                                                 "rise_time", "settling_time")}


@dataclass(frozen=True)
class Outperforms(NumericCheck):
    """A comparison of two designs: the candidate (a condition, ``True`` when the claim states it)
    says whether the claim's loop has a smaller (``better="less"``) or larger (``"more"``)
    ``figure`` than the loop ``other`` at each draw; the figure is a step figure
    (:data:`FIGURES`, of the channel ``input -> output``), a margin (``gain_margin``,
    ``phase_margin_degrees``) or ``M_s``, measured on both loops (see :func:`step_figures` and
    :func:`~controlproofs.loop_margins`). A yes-or-no check: each draw agrees or not.

    Examples
    --------
    >>> import numpy as np, sympy as sp
    >>> import controlproofs as cp
    >>> x1, x2, u, d, r = sp.symbols("x1 x2 u d r", real=True)
    >>> plant = cp.Plant((x1, x2), (x2, u + d), u, d)
    >>> calm = cp.close_loop(plant, cp.Law(4 * (r - x1) - 4 * x2, (), inputs=(r,)))
    >>> lively = cp.close_loop(plant, cp.Law(4 * (r - x1) - 1 * x2, (), inputs=(r,)))
    >>> check = Outperforms("overshoot", lively, output="x1", input="r")
    >>> check.measure(calm, sp.true, {}, np.random.default_rng(0)).error
    0.0
    >>> check.measure(calm, sp.false, {}, np.random.default_rng(0)).error
    inf
    """

    figure: str
    other: object
    output: str | None = None
    input: str | None = None
    better: str = "less"
    tolerance: float = 0.0

    witness = "the two simulated designs"

    def __post_init__(self):
        if self.better not in ("less", "more"):
            raise ModelError(f"Outperforms: better is 'less' or 'more', not {self.better!r}")
        if self.figure not in FIGURES + ("gain_margin", "phase_margin_degrees", "M_s"):
            raise ModelError(f"Outperforms: no figure {self.figure!r}")

    def _figure(self, loop, params) -> float:
        if self.figure in FIGURES:
            t, y = step_samples(loop, params, self.output, self.input, ramp=self.figure == "ramp_error")
            return figure_of(t, y, self.figure)
        from .frequency import loop_margins

        return loop_margins(loop, params)[self.figure]

    def measure(self, loop, candidate, params, rng):
        mine, theirs = self._figure(loop, params), self._figure(self.other, params)
        holds = mine < theirs if self.better == "less" else mine > theirs
        claimed = sp.sympify(candidate)
        if claimed not in (sp.true, sp.false):
            claimed = claimed.subs({sp.Symbol(k): v for k, v in params.items()})
        if claimed not in (sp.true, sp.false):
            return Measurement(math.inf, f"the candidate {candidate} is not true or false at this draw")
        agrees = bool(claimed) == holds
        word = self.figure.replace("_", " ")
        return Measurement(0.0 if agrees else math.inf,
                           f"{word} {mine:.6g} against the other design's {theirs:.6g}: "
                           f"{'less' if mine < theirs else 'more'}, the candidate says {'so' if claimed else 'not'}")


@dataclass(frozen=True)
class SinusoidalResponse(NumericCheck):
    """A transfer function (an expression in ``var``) of the channel ``input -> output`` against
    the simulated sinusoidal steady state (:func:`~controlproofs.checks.driving.sinusoidal_response`) at two frequencies, a
    decade apart about the loop's slowest rate: the check of a frequency claim by simulation
    alone, beside :class:`~controlproofs.FrequencyResponse` (the compiled model's response) and
    python-control. Error ``|G_candidate - G| / max(|G|, 1)``.

    Examples
    --------
    >>> import numpy as np, sympy as sp
    >>> import controlproofs as cp
    >>> s = sp.Symbol("s")
    >>> x, u, d = sp.symbols("x u d", real=True)
    >>> k = sp.Symbol("k", positive=True)
    >>> loop = cp.close_loop(cp.Plant((x,), (u + d,), u, d), cp.Law(-k * x, (k,)))
    >>> check = SinusoidalResponse(output="x", input="d")
    >>> check.measure(loop, 1 / (s + k), {"k": 2.0}, np.random.default_rng(0)).error < 1e-4
    True
    >>> check.measure(loop, 1 / (s + 2 * k), {"k": 2.0}, np.random.default_rng(0)).error > 1e-4
    True
    """

    output: str | None = None
    input: str | None = None
    var: sp.Symbol = sp.Symbol("s")
    tolerance: float = 1e-4

    def measure(self, loop, candidate, params, rng):
        rate = slowest_rate(loop, {**params, **{x.name: 0.0 for x in loop.inputs}, loop.disturbance.name: 0.0})
        candidate = sp.sympify(candidate)
        named = [x for x in candidate.free_symbols if x.name == self.var.name]
        worst, shown = 0.0, ""
        for omega in (rate / 3, rate * 3):
            got = sinusoidal_response(loop, params, omega, self.output, self.input)
            claimed = complex(candidate_value(candidate.xreplace({x: sp.I * sp.Float(omega, 17) for x in named}), params))
            err = abs(claimed - got) / max(abs(got), 1.0)
            if err >= worst:
                worst, shown = err, f"at w = {omega:.4g}: {got:.6g} on the simulated steady state, candidate {claimed:.6g}"
        return Measurement(worst, shown)
