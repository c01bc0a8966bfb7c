"""The numeric half of a design requirement on a margin ("the margins are acceptable": a gain
margin of at least 2, a phase margin of at least 45 degrees, ``M_s`` at most 2).

The claim's quantity is a condition on the parameters (derived from the closed-form margin, so
``6/k >= 2``, that is ``k <= 3``). At each draw the condition's truth is compared with the
requirement measured on the loop's frequency response (:func:`~controlproofs.checks.frequency.
numeric_margins`, :func:`~controlproofs.checks.frequency.numeric_sensitivity_peak`): they must
agree. A draw whose measured margin is within :data:`EDGE` (relative) of the requirement's limit
says nothing either way and is passed over, as a draw on a stability boundary is.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import ModelError
from .base import Measurement, NumericCheck, condition_at
from .frequency import MARGINS, numeric_margins, numeric_sensitivity_peak, open_loop_parts

#: How near the limit (relative) a measured margin says nothing of the requirement.
EDGE = 1e-6


@dataclass(frozen=True)
class MarginRequirement(NumericCheck):
    """The candidate condition against the requirement that the margin ``kind`` (one of
    :data:`~controlproofs.checks.frequency.MARGINS`, the phase margin in radians, or ``"M_s"``)
    is at least ``limit`` (at most, for ``M_s``), measured on the loop broken at the plant's
    input. Error 1 at a draw where they disagree, else 0.

    Examples
    --------
    A gain margin of at least 2 for three lags under ``k``: ``6/k >= 2``, that is ``k <= 3``.

    >>> import numpy as np, sympy as sp
    >>> import controlproofs as cp
    >>> x1, x2, x3, u, d = sp.symbols("x1 x2 x3 u d", real=True)
    >>> k = sp.Symbol("k", positive=True)
    >>> plant = cp.Plant((x1, x2, x3), (x2, x3, -2 * x2 - 3 * x3 + u + d), u, d)
    >>> loop = cp.close_loop(plant, cp.Law(-k * x1, (k,)))
    >>> check = MarginRequirement("gain_margin", 2)
    >>> check.measure(loop, k <= 3, {"k": 3.5}, np.random.default_rng(0)).error
    0.0
    >>> check.measure(loop, k <= 6, {"k": 3.5}, np.random.default_rng(0)).error
    1.0
    """

    kind: str
    limit: float
    tolerance: float = 0.0
    draw_factor: int = 8

    def __post_init__(self):
        if self.kind not in MARGINS + ("M_s",):
            raise ModelError(f"MarginRequirement: no margin {self.kind!r}; one of {', '.join(MARGINS + ('M_s',))}")
        if isinstance(self.limit, bool) or not isinstance(self.limit, (int, float)) or not math.isfinite(self.limit) \
                or self.limit <= 0:
            raise ModelError(f"MarginRequirement: the limit {self.limit!r} is not a positive number")

    def measure(self, loop, candidate, params, rng):
        holds = condition_at(candidate, params)
        if holds is None:
            return Measurement(math.inf, f"the condition {candidate} has no truth value at this draw")
        parts = open_loop_parts(loop, params)
        if self.kind == "M_s":
            measured = numeric_sensitivity_peak(parts)[0]
        else:
            measured = numeric_margins(parts).get(self.kind, math.nan)
        shown = self.kind.replace("_", " ")
        if math.isnan(measured):
            return Measurement(math.inf, f"the loop's frequency response has no {shown}")
        if math.isfinite(measured) and abs(measured - self.limit) <= EDGE * self.limit:
            return Measurement(0.0, f"{shown} {measured:.9g} is the limit {self.limit:g} itself: this draw says "
                               "nothing of the requirement")
        meets = measured <= self.limit if self.kind == "M_s" else measured >= self.limit
        word = "at most" if self.kind == "M_s" else "at least"
        return Measurement(0.0 if holds == meets else 1.0,
                           f"condition {holds}, {shown} {measured:.6g} ({word} {self.limit:g}: {meets})")

    witness = "the margin measured on the loop"
