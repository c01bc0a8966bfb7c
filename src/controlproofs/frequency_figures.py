"""The figures of a loop's frequency response that every course draws: the Bode magnitude and
phase of the loop transfer function with its margins marked, its Nyquist curve with the point -1
and the circle of radius ``1/M_s`` about it, and the magnitudes of the Gang of Four.

Each is a :class:`~controlproofs.portraits.LinePlot`, drawn as the lecture's figures are (by
``figures`` and in the notes). The curves are the loop's numeric frequency response (the loop
broken at the plant's input, from the compiled model: :func:`~controlproofs.checks.frequency.open_loop_parts`),
so they show the loop as it is simulated, and the marks are where
:func:`~controlproofs.checks.frequency.numeric_margins` finds the crossings.
"""

from __future__ import annotations

import math
from typing import Mapping

import numpy as np

from .checks.frequency import (_rated, log_grid, loop_gain, numeric_margins, numeric_response_parts, numeric_sensitivity_peak,
                               open_loop_parts, response)
from .portraits import LinePlot

#: Points of each curve.
POINTS = 600


def _grid(parts, omega_range) -> np.ndarray:
    if omega_range is None:
        return log_grid(parts, 100, POINTS)
    low, high = omega_range
    return np.logspace(math.log10(low), math.log10(high), POINTS)


def bode_figures(name: str, title: str, loop, params: Mapping[str, float], omega_range=None) -> tuple:
    """``(magnitude, phase)``: two plots of ``L(j omega)`` against ``omega`` (log axes; the phase in
    degrees, unwrapped), the gain crossover and the phase crossover marked as points, the levels
    ``|L| = 1`` and -180 degrees dashed, the margins in the captions.

    Examples
    --------
    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x1, x2, x3, u, d = sp.symbols("x1 x2 x3 u d", real=True)
    >>> plant = cp.Plant((x1, x2, x3), (x2, x3, -2 * x2 - 3 * x3 + u + d), u, d)
    >>> magnitude, phase = bode_figures("mine/bode", "the loop $2/(s (s + 1) (s + 2))$", cp.close_loop(plant, cp.Law(-2 * x1)), {})
    >>> magnitude.caption
    'Gain margin $3$ ($9.54$ dB) at $omega = 1.414$; phase margin $32.6$ degrees at $omega = 0.7494$.'
    """
    parts = open_loop_parts(loop, params)
    w = _grid(parts, omega_range)
    L = loop_gain(parts, w)
    phase = np.degrees(np.unwrap(np.angle(L)))
    found = numeric_margins(parts)
    mag_lines = [(r"$|L(j\omega)|$", tuple(w), tuple(np.abs(L)), "line"),
                 ("$|L| = 1$", (float(w[0]), float(w[-1])), (1.0, 1.0), "dashed")]
    phase_lines = [(r"$\arg L(j\omega)$ (degrees)", tuple(w), tuple(phase), "line"),
                   ("-180 degrees", (float(w[0]), float(w[-1])), (-180.0, -180.0), "dashed")]
    words = []
    if "phase_crossover" in found:
        w180 = found["phase_crossover"]
        mag_lines.append(("phase crossover", (w180,), (abs(loop_gain(parts, w180)),), "points"))
        phase_lines.append(("phase crossover", (w180,), (-180.0,), "points"))
        gm = found["gain_margin"]
        words.append(f"Gain margin ${gm:.3g}$ (${20 * math.log10(gm):.3g}$ dB) at $omega = {w180:.4g}$")
    else:
        words.append("Gain margin infinite (the phase never reaches -180 degrees)")
    if "gain_crossover" in found:
        wc = found["gain_crossover"]
        mag_lines.append(("gain crossover", (wc,), (1.0,), "points"))
        phase_lines.append(("gain crossover", (wc,), (math.degrees(found["phase_margin"]) - 180.0,), "points"))
        words.append(f"phase margin ${math.degrees(found['phase_margin']):.3g}$ degrees at $omega = {wc:.4g}$")
    caption = "; ".join(words) + "."
    magnitude = LinePlot(f"{name}-magnitude", f"Bode magnitude of {title}", r"frequency $\omega$", r"$|L(j\omega)|$",
                         tuple(mag_lines), logx=True, logy=True, caption=caption)
    phase_plot = LinePlot(f"{name}-phase", f"Bode phase of {title}", r"frequency $\omega$", "phase (degrees)",
                          tuple(phase_lines), logx=True, caption=caption)
    return magnitude, phase_plot


#: The Nyquist curve is drawn where ``|L|`` is at most this many times ``1 + 1/M_s`` (what shows -1
#: and the circle about it): a loop with an integrator runs off to infinity at low frequency, and
#: drawn whole its curve would squash the part near -1 to a dot.
NYQUIST_WINDOW = 2.5


def nyquist_figure(name: str, title: str, loop, params: Mapping[str, float], omega_range=None) -> LinePlot:
    """The Nyquist curve of ``L(j omega)`` (``omega > 0``, and its mirror image dashed) where it
    is near -1 (:data:`NYQUIST_WINDOW`), the point -1, and the circle of radius ``1/M_s`` about
    it that the curve touches.

    Examples
    --------
    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x1, x2, x3, u, d = sp.symbols("x1 x2 x3 u d", real=True)
    >>> plant = cp.Plant((x1, x2, x3), (x2, x3, -2 * x2 - 3 * x3 + u + d), u, d)
    >>> plot = nyquist_figure("mine/nyquist", "$2/(s (s + 1) (s + 2))$", cp.close_loop(plant, cp.Law(-2 * x1)), {})
    >>> plot.caption
    '$M_s = 2.31$ at $omega = 0.9253$: the curve passes within $1/M_s = 0.432$ of $-1$.'
    """
    parts = open_loop_parts(loop, params)
    w = _grid(parts, omega_range)
    L = loop_gain(parts, w)
    peak, at = numeric_sensitivity_peak(parts)
    theta = np.linspace(0, 2 * math.pi, 200)
    shown = np.where(np.abs(L) <= NYQUIST_WINDOW * (1 + 1 / peak), L, complex(np.nan, np.nan))
    lines = [(r"$L(j\omega)$, $\omega > 0$", tuple(shown.real), tuple(shown.imag), "line"),
             (r"$\omega < 0$", tuple(shown.real), tuple(-shown.imag), "dashed"),
             (r"$|1 + L| = 1/M_s$", tuple(-1 + np.cos(theta) / peak), tuple(np.sin(theta) / peak), "dashed"),
             ("$-1$", (-1.0,), (0.0,), "points")]
    caption = f"$M_s = {peak:.3g}$ at $omega = {at:.4g}$: the curve passes within $1/M_s = {1 / peak:.3g}$ of $-1$."
    return LinePlot(name, f"Nyquist curve of {title}", r"$\mathrm{Re}\,L$", r"$\mathrm{Im}\,L$", tuple(lines),
                    caption=caption)


def gang_of_four_figure(name: str, title: str, loop, params: Mapping[str, float], reference: str = "r",
                        output: str = "y", omega_range=None) -> LinePlot:
    """The magnitudes of the Gang of Four against ``omega``: ``|S| = |1/(1 + L)|`` and ``|T| = |L/(1
    + L)|`` from the loop broken at the plant's input, ``|PS|`` the channel ``d -> output`` and
    ``|CS|`` the channel ``reference -> u`` of the closed loop.

    Examples
    --------
    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> k_p, k_i = sp.symbols("k_p k_i", positive=True)
    >>> loop = cp.close_loop(cp.Plant.from_transfer_function(1 / (cp.s**2 + cp.s)), cp.pid(k_p, k_i, 0, reference="r"))
    >>> plot = gang_of_four_figure("mine/gang", "the PI loop", loop, {"k_p": 2.0, "k_i": 1.0})
    >>> [line[0] for line in plot.lines]
    ['$|S|$', '$|T|$', '$|PS|$', '$|CS|$']
    """
    parts = open_loop_parts(loop, params)
    w = _grid(parts, omega_range)
    L = loop_gain(parts, w)
    load = numeric_response_parts(loop, params, output, loop.disturbance.name)
    noise = numeric_response_parts(loop, params, loop.plant.input.name, reference)
    rated = _rated(loop, params, loop.plant.input.name, reference)  # a derivative on the error: its s r
    lines = [("$|S|$", tuple(w), tuple(np.abs(1 / (1 + L))), "line"),
             ("$|T|$", tuple(w), tuple(np.abs(L / (1 + L))), "line"),
             ("$|PS|$", tuple(w), tuple(np.abs(response(load, w)).tolist()), "dashed"),
             ("$|CS|$", tuple(w), tuple(np.abs(response(noise, w, rated)).tolist()), "dashed")]
    return LinePlot(name, f"The Gang of Four of {title}", r"frequency $\omega$", "magnitude", tuple(lines),
                    logx=True, logy=True)
