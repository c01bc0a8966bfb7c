"""The numeric half of a transfer-function claim: the loop's frequency response, computed from
the compiled model, against the candidate on the imaginary axis.

At a parameter draw the loop's matrices are measured by central differences of its compiled
right-hand side and output (the model as simulated, never the symbolic derivation), and the
response ``C (j w I - A)^{-1} B + D`` is solved at frequencies spread over the loop's own time
scales: a decade below its slowest mode to a decade above its fastest, plus a seeded random one.
A DC gain is the response at ``w = 0``; a high-frequency gain is the feedthrough ``D`` (the limit
of a proper channel as ``w -> oo``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import sympy as sp

from ..errors import ModelError
from ..simulation.smooth import operating_values
from .base import Measurement, NumericCheck, candidate_value

#: Step of the central differences of a linear model (exact up to rounding for a linear one).
STEP = 1e-4


def _channels(loop, output, input):
    """The input symbol and the output expression of one channel of a loop (by name)."""
    from ..bridge.export import _input, _output

    return _input(loop, input), _output(loop, output)[1]


def _compiled(loop, params, w, h):
    """The loop's right-hand side and the channel's output as functions of ``(*states, w)``, the
    parameters and the other inputs bound to their values at the operating point."""
    if getattr(loop, "delays", ()):
        raise ModelError(f"{loop.name} has a delay: its response is not that of a finite state space")
    channels = inputs_of_loop(loop)
    values = {p: params[p.name] for p in loop.parameters if p.name in params and p != w}
    missing = [p.name for p in loop.parameters if p.name not in params and p not in channels]
    if missing:
        raise ModelError(f"no value for {', '.join(missing)} at this draw")
    states, d = operating_values(loop, params)
    values.update({x: values.get(x, 0.0) for x in channels if x != w})
    if w != loop.disturbance:
        values[loop.disturbance] = d
    base = np.append(states, d if w == loop.disturbance else params.get(w.name, 0.0))
    rhs = [sp.sympify(f).xreplace(values) for f in loop.rhs]
    out = sp.sympify(h).xreplace(values)
    args = list(loop.states) + [w]
    return sp.lambdify(args, rhs, "numpy"), sp.lambdify(args, out, "numpy"), base


def inputs_of_loop(loop) -> list:
    return [loop.disturbance] + list(loop.inputs)


def numeric_response_parts(loop, params, output=None, input=None) -> tuple:
    """``(A, B, C, D)`` of one channel of ``loop`` at a draw, by central differences of the
    compiled model about its operating point."""
    w, h = _channels(loop, output, input)
    f, g, base = _compiled(loop, params, w, h)
    n = len(loop.states)

    def diff(fn, i):
        e = np.zeros(n + 1)
        e[i] = STEP * max(1.0, abs(base[i]))
        return (np.asarray(fn(*(base + e)), dtype=float) - np.asarray(fn(*(base - e)), dtype=float)) / (2 * e[i])

    columns = [diff(f, i) for i in range(n + 1)]
    outs = [float(diff(g, i)) for i in range(n + 1)]
    A = np.array(columns[:n]).T.reshape(n, n) if n else np.zeros((0, 0))
    B = np.asarray(columns[n]).reshape(n, 1) if n else np.zeros((0, 1))
    C = np.array(outs[:n]).reshape(1, n)
    D = np.array([[outs[n]]])
    return A, B, C, D


def _rated(loop, params, output, input):
    """The parts of the channel from ``r'`` when the law uses the rate of the input ``r`` (its
    response adds ``j w`` times that channel's), else None."""
    import dataclasses

    if not getattr(loop, "reference_rates", ()):
        return None
    pairs, rhs, control, outputs = loop.reference_rates
    w = _channels(loop, output, input)[0]
    r_dot = dict(pairs).get(w)
    if r_dot is None:
        return None
    kept = dataclasses.replace(loop, rhs=tuple(rhs), control=control, outputs=tuple(outputs),
                               parameters=tuple(loop.parameters) + (r_dot,), inputs=tuple(loop.inputs) + (r_dot,),
                               reference_rates=())
    return numeric_response_parts(kept, dict(params, **{r_dot.name: 0.0}), output, r_dot.name)


def frequency_span(parts, widen: float) -> tuple:
    """``(low, high)``: from the slowest mode's frequency over ``widen`` to the fastest's times
    ``widen`` (the eigenvalues' magnitudes of ``A``; 1 when it has none)."""
    A = parts[0]
    scales = [abs(e) for e in np.linalg.eigvals(A) if abs(e) > 1e-9] if A.size else []
    scales = scales or [1.0]
    return min(scales) / widen, max(scales) * widen


def log_grid(parts, widen: float, points: int) -> np.ndarray:
    """``points`` frequencies spaced logarithmically over :func:`frequency_span`."""
    low, high = frequency_span(parts, widen)
    return np.logspace(np.log10(low), np.log10(high), points)


def response(parts, omega, rated=None):
    """``C (j omega I - A)^{-1} B + D``, plus ``j omega`` times the channel ``rated`` (from a
    reference's rate) when given: a complex number at one frequency, an array at an array of them
    (one batched solve, not one per frequency)."""
    A, B, C, D = parts
    n = A.shape[0]
    w = np.asarray(omega, dtype=float)
    if n == 0:
        value = np.full(w.shape, complex(D[0, 0]))
    else:
        M = 1j * w[..., None, None] * np.eye(n) - A
        value = (C @ np.linalg.solve(M, np.broadcast_to(B, M.shape[:-1] + (1,))))[..., 0, 0] + D[0, 0]
    if rated is not None:
        value = value + 1j * w * response(rated, w)
    return complex(value) if np.ndim(value) == 0 else value


@dataclass(frozen=True)
class FrequencyResponse(NumericCheck):
    """A transfer function (an expression in ``var``) of the channel ``input -> output`` against
    the loop's numeric frequency response at sampled frequencies; with ``at=0`` a DC gain, with
    ``at=sp.oo`` a high-frequency gain (a constant candidate). The error is the largest relative
    difference ``|G_candidate - G_loop| / max(|G_loop|, 1)`` over the frequencies.

    Examples
    --------
    >>> import numpy as np, sympy as sp
    >>> import controlproofs as cp
    >>> s = sp.Symbol("s")
    >>> x, u, d = sp.symbols("x u d", real=True)
    >>> k = sp.Symbol("k", positive=True)
    >>> loop = cp.close_loop(cp.Plant((x,), (u + d,), u, d), cp.Law(-k * x, (k,)))
    >>> check = FrequencyResponse(output="x", input="d")
    >>> check.measure(loop, 1 / (s + k), {"k": 2.0}, np.random.default_rng(0)).error < 1e-6
    True
    >>> check.measure(loop, 1 / (s + 2 * k), {"k": 2.0}, np.random.default_rng(0)).error > 1e-6
    True
    """

    output: str | None = None
    input: str | None = None
    var: sp.Symbol = sp.Symbol("s")
    at: sp.Basic | None = None
    tolerance: float = 1e-6

    witness = "the loop's frequency response"

    def measure(self, loop, candidate, params, rng):
        parts = numeric_response_parts(loop, params, self.output, self.input)
        rated = _rated(loop, params, self.output, self.input)
        candidate = sp.sympify(candidate)
        if self.at is not None and sp.sympify(self.at) is sp.oo:
            got = complex(parts[3][0, 0])
            if rated is not None:  # j w (C (j w I - A)^-1 B' + D') tends to C B' when D' is 0
                A_, B_, C_, D_ = rated
                got = complex("inf") if abs(D_[0, 0]) > 1e-12 else got + complex((C_ @ B_)[0, 0]) if A_.size else got
            claimed = candidate_value(candidate, params)
            return Measurement(_error(claimed, got), f"feedthrough {_shown(got)}, candidate {_shown(claimed)}")
        if self.at is not None:
            omega = float(self.at)
            got, claimed = response(parts, omega, rated), candidate_value(candidate, params)
            return Measurement(_error(claimed, got), f"at w = {omega:g}: {_shown(got)}, candidate {_shown(claimed)}")
        low, high = frequency_span(parts, 10)
        omegas = sorted({low, math.sqrt(low * high), high, float(np.exp(rng.uniform(np.log(low), np.log(high))))})
        named = [x for x in candidate.free_symbols if x.name == self.var.name]
        worst, shown = 0.0, ""
        for omega in omegas:
            got = response(parts, omega, rated)
            claimed = candidate_value(candidate.xreplace({x: sp.I * sp.Float(omega, 17) for x in named}), params)
            err = _error(claimed, got)
            if err >= worst:
                worst, shown = err, f"at w = {omega:.4g}: {_shown(got)}, candidate {_shown(claimed)}"
        return Measurement(worst, shown)


def _error(claimed: complex, got: complex) -> float:
    if not (math.isfinite(abs(claimed)) and math.isfinite(abs(got))):
        return math.inf
    return abs(claimed - got) / max(abs(got), 1.0)


def _shown(z: complex) -> str:
    return f"{z.real:.6g}" if abs(z.imag) < 1e-12 * max(1.0, abs(z)) else f"{z.real:.6g}{z.imag:+.6g}j"


def open_loop_parts(loop, params) -> tuple:
    """``(A, B, C, D)`` of the loop broken at the plant's input: ``u_in`` drives the plant, the
    law's states see the plant, and ``u_out`` is the law's control, so that the loop transfer
    function is ``L = -(C (sI - A)^{-1} B + D)`` (``u = -L u``: ``C G`` for a law ``C`` on the
    error), measured by central differences of the compiled model about its operating point."""
    import dataclasses

    u = loop.plant.input
    w, out = sp.Symbol(f"{u.name}_in", real=True), sp.Symbol(f"{u.name}_out", real=True)
    own = {x: i for i, x in enumerate(loop.states)}
    plant_states = [x for x in loop.plant.states]
    rhs = list(loop.rhs)
    for x, f in zip(plant_states, loop.plant.rhs):
        rhs[own[x]] = sp.sympify(f).xreplace({u: w})
    broken = dataclasses.replace(loop, rhs=tuple(rhs), outputs=((out, loop.control),),
                                 parameters=tuple(loop.parameters) + (w,), inputs=tuple(loop.inputs) + (w,),
                                 reference_rates=())
    return numeric_response_parts(broken, dict(params, **{w.name: 0.0}), out.name, w.name)


def loop_gain(parts, omega):
    """``L(j omega)`` of :func:`open_loop_parts` (an array at an array of frequencies)."""
    return -response(parts, omega)


#: Points of the logarithmic frequency grid on which the crossings are bracketed.
GRID = 4000


def numeric_margins(parts) -> dict:
    """The margins of ``L`` (see :func:`open_loop_parts`) on its frequency response: the first
    gain crossover and phase crossover on a grid from a thousandth of the slowest pole's
    frequency to a thousand times the fastest, each refined by bisection to 1e-12 (relative); the
    phase unwrapped from the lowest frequency."""
    from scipy.optimize import brentq

    grid = log_grid(parts, 1e3, GRID)
    L = loop_gain(parts, grid)
    phase = np.unwrap(np.angle(L))
    found = {}
    mag = np.log(np.abs(L))
    shifted = (phase + math.pi) / (2 * math.pi)  # -180 degrees (mod 360) is an integer here

    def unwrapped(i, x):  # the phase at x, continued from the grid's point i (never across a cut)
        return phase[i] + float(np.angle(loop_gain(parts, x) / L[i]))

    for i in range(len(grid) - 1):
        if "gain_crossover" not in found and mag[i] * mag[i + 1] <= 0 and mag[i] != mag[i + 1]:
            wc = brentq(lambda x: math.log(abs(loop_gain(parts, x))), grid[i], grid[i + 1], xtol=1e-14, rtol=1e-12)
            found["gain_crossover"] = wc
            found["phase_margin"] = math.pi + unwrapped(i, wc)
        if "phase_crossover" not in found and math.floor(shifted[i]) != math.floor(shifted[i + 1]):
            level = math.floor(max(shifted[i], shifted[i + 1])) * 2 * math.pi - math.pi
            w180 = brentq(lambda x, i=i: unwrapped(i, x) - level, grid[i], grid[i + 1], xtol=1e-14, rtol=1e-12)
            found["phase_crossover"] = w180
            found["gain_margin"] = 1 / abs(loop_gain(parts, w180))
    found.setdefault("gain_margin", math.inf)
    return found


MARGINS = ("gain_margin", "phase_margin", "gain_crossover", "phase_crossover")


def control_margins(parts) -> dict | None:
    """Every crossing python-control's ``stability_margins`` finds on ``L`` of the same parts
    (:data:`MARGINS` as lists, the phase margins in radians) and its ``M_s``, an independent
    reckoning of :func:`numeric_margins` and :func:`numeric_sensitivity_peak`; None without
    python-control (an extra)."""
    try:
        import control
    except ImportError:
        return None
    A, B, C, D = parts
    system = control.ss(A, B, C, D) if A.size else control.ss([], [], [], D)
    gm, pm, sm, wpc, wgc, _ = control.stability_margins(-system, returnall=True)
    smallest = float(np.min(sm)) if np.size(sm) else math.nan
    return {"gain_margin": list(np.atleast_1d(gm)), "phase_margin": [math.radians(p) for p in np.atleast_1d(pm)],
            "phase_crossover": list(np.atleast_1d(wpc)), "gain_crossover": list(np.atleast_1d(wgc)),
            "M_s": 1 / smallest if smallest > 0 else math.inf}


def _apart(kind: str, ours: float, theirs: float) -> float:
    """How far python-control's value is from ours: relative, a phase modulo a turn."""
    if kind == "phase_margin":
        return abs((ours - theirs + math.pi) % (2 * math.pi) - math.pi) / max(abs(ours), 1e-12)
    return abs(ours - theirs) / max(abs(ours), 1e-12)


#: How far the simulated sinusoidal steady state may be from the frequency response (relative): a
#: least-squares fit over a few periods, not an evaluation of the model's matrices.
SIMULATED_TOLERANCE = 1e-4


def sensitivity_by_simulation(loop, params, omega: float) -> complex | None:
    """``S(j omega) = 1/(1 + L(j omega))`` at the plant's input from the simulated sinusoidal
    steady state: the closed loop with ``sin(omega t)`` added to its control, and the plant's
    input fitted over the last periods (:func:`~controlproofs.checks.driving.sinusoidal_response`).
    None where that loop has no such steady state (not stable) or the plant's output depends on
    its input directly."""
    import dataclasses

    from .base import loop_jacobian
    from .driving import sinusoidal_response

    u = loop.plant.input
    if any(sp.sympify(h).has(u) for _, h in loop.plant.outputs):
        return None
    at_rest = {**params, **{x.name: 0.0 for x in loop.inputs}, loop.disturbance.name: 0.0}
    if any(e.real >= -1e-9 for e in np.linalg.eigvals(loop_jacobian(loop, at_rest))):
        return None
    v, total = sp.Symbol(f"{u.name}_added", real=True), sp.Symbol(f"{u.name}_plant", real=True)
    own = {x: i for i, x in enumerate(loop.states)}
    rhs = list(loop.rhs)
    for x, f in zip(loop.plant.states, loop.plant.rhs):
        rhs[own[x]] = sp.sympify(f).xreplace({u: loop.control + v})
    added = dataclasses.replace(loop, rhs=tuple(rhs), outputs=((total, loop.control + v),),
                                parameters=tuple(loop.parameters) + (v,), inputs=tuple(loop.inputs) + (v,),
                                reference_rates=())
    return sinusoidal_response(added, dict(params), omega, total.name, v.name)


def _simulated(kind: str, ours: float, found: dict, loop, params) -> tuple:
    """``(disagreement, words)`` of the simulated sinusoidal steady state at the frequency where
    ``ours`` was measured: ``|L| = 1`` at the gain crossover, ``arg L`` the phase margin there,
    ``L = -1/GM`` at the phase crossover, ``|S| = M_s`` at the sensitivity peak."""
    at = {"gain_crossover": "gain_crossover", "phase_margin": "gain_crossover", "gain_margin": "phase_crossover",
          "phase_crossover": "phase_crossover", "M_s": "M_s_omega"}[kind]
    omega = found.get(at)
    if omega is None or not math.isfinite(ours):
        return 0.0, ""
    S = sensitivity_by_simulation(loop, params, omega)
    if S is None:
        return 0.0, "; the closed loop has no sinusoidal steady state to confirm it by"
    L = 1 / S - 1
    if kind == "M_s":
        apart, seen = abs(abs(S) - ours) / ours, f"|S| {abs(S):.6g}"
    elif kind in ("gain_crossover", "phase_margin"):
        margin = math.pi + math.atan2(L.imag, L.real) % (2 * math.pi) - 2 * math.pi
        apart = max(abs(abs(L) - 1), _apart("phase_margin", found["phase_margin"], margin))
        seen = f"|L| {abs(L):.6g}, phase margin {margin:.6g}"
    else:
        apart = max(abs(1 / abs(L) - found["gain_margin"]) / found["gain_margin"], abs(L.imag) / abs(L))
        seen = f"gain margin {1 / abs(L):.6g}, Im L / |L| {L.imag / abs(L):.2g}"
    if apart <= SIMULATED_TOLERANCE:
        return 0.0, f"; the simulated sinusoidal steady state at w = {omega:.6g} agrees ({seen})"
    return apart, f"; the simulated sinusoidal steady state at w = {omega:.6g} differs ({seen})"


def _confirmed(kind: str, ours: float, parts, tolerance: float, found=None, loop=None, params=None) -> tuple:
    """``(disagreement, words)``: 0 and a note when python-control finds ``ours`` among its
    crossings (or, for an infinite gain margin, none), its distance otherwise; without
    python-control, the simulated sinusoidal steady state's (:func:`_simulated`)."""
    theirs = control_margins(parts)
    if theirs is None:
        return _simulated(kind, ours, found, loop, params) if loop is not None else (0.0, "")
    found = theirs[kind] if kind in MARGINS else [theirs[kind]]
    if math.isinf(ours):
        return (0.0, "; python-control finds none either") if not found or all(math.isinf(v) for v in found) else (
            math.inf, f"; python-control finds {', '.join(f'{v:.9g}' for v in found)}")
    apart = min((_apart(kind, ours, v) for v in found if math.isfinite(v)), default=math.inf)
    if apart <= tolerance:
        return 0.0, "; python-control's stability_margins agrees"
    return apart, f"; python-control's stability_margins finds {', '.join(f'{v:.9g}' for v in found) or 'none'}"


@dataclass(frozen=True)
class Margin(NumericCheck):
    """A stability margin (``kind``: one of :data:`MARGINS`, the phase margin in radians) of the
    loop broken at the plant's input, measured on its numeric frequency response (see
    :func:`open_loop_parts` and :func:`numeric_margins`) and, where python-control is installed,
    confirmed by its ``stability_margins`` on the same loop (a disagreement is the error). Error
    relative; a candidate ``oo`` matches a gain margin with no phase crossover.

    Examples
    --------
    >>> import numpy as np, sympy as sp
    >>> import controlproofs as cp
    >>> x1, x2, x3, u, d = sp.symbols("x1 x2 x3 u d", real=True)
    >>> plant = cp.Plant((x1, x2, x3), (x2, x3, -2 * x2 - 3 * x3 + u + d), u, d)  # 1/(s (s + 1) (s + 2))
    >>> loop = cp.close_loop(plant, cp.Law(-2 * x1))
    >>> Margin("gain_margin").measure(loop, sp.Integer(3), {}, np.random.default_rng(0)).error < 1e-6
    True
    >>> Margin("gain_margin").measure(loop, sp.Integer(6), {}, np.random.default_rng(0)).error > 1e-6
    True
    """

    kind: str
    tolerance: float = 1e-6

    def __post_init__(self):
        if self.kind not in MARGINS:
            raise ModelError(f"Margin: no margin {self.kind!r}; one of {', '.join(MARGINS)}")

    def measure(self, loop, candidate, params, rng):
        parts = open_loop_parts(loop, params)
        found = numeric_margins(parts)
        claimed = candidate_value(sp.sympify(candidate), params) if sp.sympify(candidate) is not sp.oo else math.inf
        got = found.get(self.kind)
        shown = self.kind.replace("_", " ")
        if got is None:
            return Measurement(math.inf, f"the loop's frequency response has no {shown}")
        apart, confirmed = _confirmed(self.kind, got, parts, self.tolerance, found, loop, params)
        if math.isinf(got) or (isinstance(claimed, (int, float)) and math.isinf(claimed)):
            same = math.isinf(got) and isinstance(claimed, (int, float)) and math.isinf(claimed)
            return Measurement(max(0.0 if same else math.inf, apart), f"{shown} {got:g}, candidate {claimed}{confirmed}")
        claimed = complex(claimed).real
        return Measurement(max(abs(got - claimed) / max(abs(got), 1e-12), apart),
                           f"{shown} {got:.9g} on the loop's frequency response, candidate {claimed:.9g}{confirmed}")


def numeric_sensitivity_peak(parts) -> tuple:
    """``(M_s, omega_s)``: the largest ``|1/(1 + L(j omega))|`` on the grid of
    :func:`numeric_margins`, refined by bounded scalar minimisation about the largest sample."""
    from scipy.optimize import minimize_scalar

    grid = log_grid(parts, 1e3, GRID)
    S = np.abs(1 / (1 + loop_gain(parts, grid)))
    i = int(np.argmax(S))
    if i in (0, len(grid) - 1):
        return float(S[i]), float(grid[i])
    best = minimize_scalar(lambda x: -abs(1 / (1 + loop_gain(parts, math.exp(x)))),
                           bounds=(math.log(grid[i - 1]), math.log(grid[i + 1])), method="bounded",
                           options={"xatol": 1e-12})
    return float(-best.fun), float(math.exp(best.x))


@dataclass(frozen=True)
class SensitivityPeak(NumericCheck):
    """The sensitivity peak ``M_s = max |1/(1 + L(j omega))|`` of the loop broken at the plant's
    input (see :func:`open_loop_parts`), on its numeric frequency response and, where
    python-control is installed, confirmed by its stability margin ``1/M_s``. Error relative.

    Examples
    --------
    >>> import numpy as np, sympy as sp
    >>> import controlproofs as cp
    >>> x1, x2, x3, u, d = sp.symbols("x1 x2 x3 u d", real=True)
    >>> plant = cp.Plant((x1, x2, x3), (x2, x3, -2 * x2 - 3 * x3 + u + d), u, d)
    >>> loop = cp.close_loop(plant, cp.Law(-2 * x1))
    >>> M_s = cp.derive_sensitivity_peak(2 / (cp.s * (cp.s + 1) * (cp.s + 2)))["M_s"]
    >>> SensitivityPeak().measure(loop, M_s, {}, np.random.default_rng(0)).error < 1e-6
    True
    >>> SensitivityPeak().measure(loop, 1 / M_s, {}, np.random.default_rng(0)).error > 1e-6
    True
    """

    tolerance: float = 1e-6

    def measure(self, loop, candidate, params, rng):
        parts = open_loop_parts(loop, params)
        peak, omega = numeric_sensitivity_peak(parts)
        claimed = complex(candidate_value(sp.sympify(candidate), params)).real
        apart, confirmed = _confirmed("M_s", peak, parts, self.tolerance, {"M_s_omega": omega}, loop, params)
        return Measurement(max(abs(peak - claimed) / max(peak, 1e-12), apart),
                           f"M_s {peak:.9g} at w = {omega:.6g} on the loop's frequency response, candidate "
                           f"{claimed:.9g}{confirmed}")


def loop_margins(loop, params) -> dict:
    """The margins and the sensitivity peak of the loop broken at the plant's input, measured on
    its numeric frequency response: ``gain_margin``, ``phase_margin_degrees``, ``gain_crossover``,
    ``phase_crossover`` and ``M_s``, to compare designs.

    Examples
    --------
    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x1, x2, x3, u, d = sp.symbols("x1 x2 x3 u d", real=True)
    >>> plant = cp.Plant((x1, x2, x3), (x2, x3, -2 * x2 - 3 * x3 + u + d), u, d)
    >>> margins = cp.loop_margins(cp.close_loop(plant, cp.Law(-2 * x1)), {})
    >>> round(margins["gain_margin"], 6), round(margins["phase_margin_degrees"], 4), round(margins["M_s"], 4)
    (3.0, 32.6131, 2.3123)
    """
    parts = open_loop_parts(loop, params)
    found = numeric_margins(parts)
    out = {"gain_margin": found.get("gain_margin", math.inf), "gain_crossover": found.get("gain_crossover", math.nan),
           "phase_crossover": found.get("phase_crossover", math.nan),
           "phase_margin_degrees": math.degrees(found["phase_margin"]) if "phase_margin" in found else math.nan}
    out["M_s"] = numeric_sensitivity_peak(parts)[0]
    return out
