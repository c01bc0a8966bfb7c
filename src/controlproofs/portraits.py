"""Phase portraits as data: trajectories of a loop from several initial states (no drawing here).

:func:`phase_portrait` simulates (by :func:`~controlproofs.simulation.simulate_loop`); the
plotting module draws the result. Derivations declare their figures with :func:`figure`.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, replace
from typing import Callable, Mapping, Sequence

import numpy as np
import sympy as sp

from .model import ClosedLoop, t
from .simulation import compile_expression, simulate_loop

_FIGURES: dict = {}


@dataclass(frozen=True)
class PhasePortrait:
    """Trajectories in the plane of two states, with curves to draw beside them (a surface).

    Examples
    --------
    The data of a phase portrait:

    >>> import controlproofs as cp
    >>> portrait = cp.get_figure("double-integrator/twisting")
    >>> type(portrait).__name__, portrait.x, portrait.y
    ('PhasePortrait', 'x1', 'x2')
    """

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
    ``expr`` the ``y`` coordinate as a function of the ``x`` state (a sliding surface).

    Examples
    --------
    Trajectories of a loop in its phase plane:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x1, x2, u, d = sp.symbols("x1 x2 u d", real=True)
    >>> plant = cp.Plant((x1, x2), (x2, u + d), u, d, name="double integrator")
    >>> loop = cp.close_loop(plant, cp.Law(-2 * x1 - x2))
    >>> portrait = cp.phase_portrait("mine/pd", "PD: $u = -2 x_1 - x_2$", loop, {}, [{"x1": 1.0, "x2": 0.0}], t_end=2.0)
    >>> portrait.x, portrait.y, len(portrait.trajectories)
    ('x1', 'x2', 1)
    """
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
    """Register the decorated function (no arguments, returns a :class:`PhasePortrait`) as figure ``name``.

    Examples
    --------
    The decorator of a figure function (``@cp.figure("my-course/motor")`` above a function that
    returns, say, a :func:`phase_portrait`):

    >>> import controlproofs as cp
    >>> callable(cp.figure("my-course/motor"))
    True
    """

    def register(build: Callable) -> Callable:
        _FIGURES[name] = build
        return build

    return register


def figure_names() -> tuple:
    """The names of every registered figure, in lecture order.

    Examples
    --------
    The names of every registered figure:

    >>> import controlproofs as cp
    >>> cp.figure_names()[:2]
    ('first-order/feedforward', 'first-order/p')
    """
    return tuple(figure_modules())


def figure_modules() -> dict:
    """Each figure's name and the module that declares it, in declaration order (those of the
    derivations loaded: the lecture's are left out when it is)."""
    from .discovery import in_use, load_all

    load_all()  # imports every derivation module, which registers its figures
    return {name: build.__module__ for name, build in _FIGURES.items() if in_use(build.__module__)}


#: Seconds drawing the data of one figure may take.
FIGURE_SECONDS = 120.0


@functools.lru_cache(maxsize=None)
def get_figure(name: str) -> PhasePortrait:
    """The data of figure ``name``, computed in a bounded child (:data:`FIGURE_SECONDS`).

    Raises
    ------
    DerivationError
        When a figure of one's own raises or runs past its limit (naming its file and line).

    Examples
    --------
    A figure's data, computed from its derivation:

    >>> import controlproofs as cp
    >>> portrait = cp.get_figure("double-integrator/pd")
    >>> type(portrait).__name__, portrait.x, portrait.y, len(portrait.trajectories)
    ('PhasePortrait', 'x1', 'x2', 3)
    """
    from .discovery import is_own
    from .errors import DerivationError
    from .forks import CHECK_IMPORTS
    from .limits import LimitError, run_bounded

    figure_names()
    build = _FIGURES[name]
    code = getattr(build, "__code__", None)
    where = f"{code.co_filename}:{code.co_firstlineno}" if code else build.__module__
    try:
        return run_bounded(_draw, build, is_own(build.__module__), where, seconds=FIGURE_SECONDS,
                           what=f"the figure {name}", imports=CHECK_IMPORTS + ("controlproofs.plotting",))
    except LimitError as err:
        if is_own(build.__module__):
            raise DerivationError(f"the figure {name} at {where}: {err}") from None
        raise


def _draw(build: Callable, own: bool, where: str):
    from .errors import DerivationError

    try:
        return build()
    except SystemExit as err:
        raise DerivationError(f"the figure at {where} called sys.exit({err.code!r})") from None
    except Exception as err:
        if not own:
            raise
        raise DerivationError(f"the figure at {where} raised {type(err).__name__}: {' '.join(str(err).split())}") \
            from None


@dataclass(frozen=True)
class TimeResponses:
    """One state against time for a sweep of a parameter (the lecture's "slowly decreasing tau").

    Examples
    --------
    The data of time responses:

    >>> import controlproofs as cp
    >>> plot = cp.get_figure("high-gain/tau-sweep")
    >>> type(plot).__name__, plot.parameter, plot.state
    ('TimeResponses', 'tau', 'x1')
    """

    name: str
    title: str
    state: str
    parameter: str
    curves: tuple  # (value, t, y)
    caption: str = ""


@dataclass(frozen=True)
class ErrorSweep:
    """An error against a small parameter on log-log axes, with the fitted slope.

    Examples
    --------
    The data of an error sweep figure:

    >>> import controlproofs as cp
    >>> sweep = cp.get_figure("high-gain/tikhonov")
    >>> type(sweep).__name__, sweep.parameter
    ('ErrorSweep', 'tau')
    """

    name: str
    title: str
    parameter: str
    values: tuple
    errors: tuple
    slope: float
    caption: str = ""
    reference: float | None = None  # the derived order, drawn as a reference slope
    ylabel: str = "max error after the boundary layer"


@dataclass(frozen=True)
class PoleLocus:
    """Eigenvalues of the numeric Jacobian as a parameter sweeps (complex plane).

    Examples
    --------
    The data of a pole locus:

    >>> import controlproofs as cp
    >>> locus = cp.get_figure("actuator/poles")
    >>> type(locus).__name__, locus.parameter
    ('PoleLocus', 'tau')
    """

    name: str
    title: str
    parameter: str
    values: tuple
    poles: tuple  # one tuple of complex eigenvalues per value
    caption: str = ""


def time_responses(name: str, title: str, loop: ClosedLoop, params: Mapping[str, float], parameter: str,
                   values: Sequence[float], state: str, x0: dict, disturbance=0.0, t_end: float = 10.0) -> TimeResponses:
    """The response of ``state`` for each value of ``parameter``: the data of a figure of time responses.

    Examples
    --------
    A state's response for several values of a parameter:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x, u, d = sp.symbols("x u d", real=True)
    >>> k, D = sp.symbols("k D", positive=True)
    >>> loop = cp.close_loop(cp.Plant((x,), (u + d,), u, d, name="integrator"), cp.Law(-k * x, (k,), name="P law"))
    >>> plot = cp.time_responses("mine/k", "$x$ for a few $k$", loop, {}, "k", (0.5, 2.0), "x", {"x": 1.0}, t_end=2.0)
    >>> plot.parameter, len(plot.curves)
    ('k', 2)
    """
    curves = []
    for value in values:
        traj = simulate_loop(loop, dict(params, **{parameter: value}), x0, disturbance, t_end, 1001)
        curves.append((value, traj.t, traj[state]))
    return TimeResponses(name, title, state, parameter, tuple(curves))


def error_sweep(name: str, title: str, loop: ClosedLoop, params: Mapping[str, float], parameter: str,
                values: Sequence[float], state: str, reduced: sp.Expr, x0: dict, t_start: float,
                t_end: float = 4.0, reference: float | None = None) -> ErrorSweep:
    """``max |state - reduced(t)|`` over ``[t_start, t_end]`` for each value, and the log-log slope;
    ``reference`` is the order the derivation predicts, drawn beside it.

    Examples
    --------
    High gain: the error of the reduced solution, measured at several ``tau``:

    >>> import controlproofs as cp
    >>> sweep = cp.get_figure("high-gain/tikhonov")
    >>> sweep.parameter, len(sweep.values), round(sweep.slope, 1)
    ('tau', 4, 1.0)
    """
    from .simulation import simulate

    names = list(dict.fromkeys([*params, parameter])) + [f"{k}_0" for k in x0]
    fn = compile_expression(reduced, [t] + [sp.Symbol(n) for n in names], vectorized=True)
    errors = []
    for value in values:
        p = dict(params, **{parameter: value}, **{f"{k}_0": v for k, v in x0.items()})
        ts = np.linspace(t_start, t_end, 400)
        traj = simulate(loop, p, x0, 0.0, t_end, t_eval=ts)
        ref = np.broadcast_to(fn(ts, *[p[n] for n in names]), ts.shape)
        errors.append(float(np.max(np.abs(traj[state] - ref))))
    slope = float(np.polyfit(np.log(values), np.log(errors), 1)[0])
    from .typeset import latex

    ylabel = f"$\\max\\,|{latex(sp.Symbol(state))} - {latex(sp.Symbol(state))}^{{\\mathrm{{reduced}}}}|$ after the layer"
    return ErrorSweep(name, title, parameter, tuple(values), tuple(errors), slope, reference=reference, ylabel=ylabel)


def pole_locus(name: str, title: str, loop: ClosedLoop, params: Mapping[str, float], parameter: str,
               values: Sequence[float]) -> PoleLocus:
    """The poles of ``loop`` at each value of ``parameter``: the data of a pole-locus figure.

    Examples
    --------
    The poles of a loop as a parameter sweeps:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x1, x2, u, d = sp.symbols("x1 x2 u d", real=True)
    >>> plant = cp.Plant((x1, x2), (x2, u + d), u, d, name="double integrator")
    >>> k = sp.Symbol("k", positive=True)
    >>> loop = cp.close_loop(plant, cp.Law(-k * x1 - x2, (k,)))
    >>> locus = cp.pole_locus("mine/locus", "the poles as $k$ grows", loop, {}, "k", (0.1, 1.0, 10.0))
    >>> locus.parameter, len(locus.poles)
    ('k', 3)
    """
    from .simulation import loop_jacobian

    poles = tuple(tuple(np.linalg.eigvals(loop_jacobian(loop, dict(params, **{parameter: v})))) for v in values)
    return PoleLocus(name, title, parameter, tuple(values), poles)


@dataclass(frozen=True)
class LinePlot:
    """Curves against one variable: responses of several loops, or a derived expression against a
    frequency, with simulated points beside it. ``lines`` are ``(label, xs, ys, style)`` with style
    ``"line"``, ``"dashed"`` (a derived level or bound) or ``"points"`` (measured by simulation);
    labels and axis titles are matplotlib mathtext.

    Examples
    --------
    The data of a figure of lines:

    >>> import controlproofs as cp
    >>> plot = cp.get_figure("first-order/p")
    >>> type(plot).__name__, plot.xlabel
    ('LinePlot', 'time $t$')
    """

    name: str
    title: str
    xlabel: str
    ylabel: str
    lines: tuple
    logx: bool = False
    logy: bool = False
    caption: str = ""

    def with_lines(self, lines) -> "LinePlot":
        """The same plot with ``lines`` added."""
        return replace(self, lines=self.lines + tuple(lines))


def compare_responses(name: str, title: str, state: str, runs: Sequence[tuple], t_end: float = 10.0,
                      levels: Sequence[tuple] = (), ylabel: str | None = None, caption: str = "") -> LinePlot:
    """``state`` against time for each run ``(label, loop, params, x0, disturbance)``, with the
    horizontal ``levels`` ``(label, value)`` dashed (a derived bound or final value).

    Examples
    --------
    Responses of one loop under several disturbances, on one plot:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x, u, d = sp.symbols("x u d", real=True)
    >>> k, D = sp.symbols("k D", positive=True)
    >>> loop = cp.close_loop(cp.Plant((x,), (u + d,), u, d, name="integrator"), cp.Law(-k * x, (k,), name="P law"))
    >>> plot = cp.compare_responses("mine/p", "P control under $d = 1$ and $d = -1$", "x", [("$d = 1$", loop, {"k": 2.0}, {"x": 0.0}, 1), ("$d = -1$", loop, {"k": 2.0}, {"x": 0.0}, -1)], t_end=2.0)
    >>> [line[0] for line in plot.lines]
    ['$d = 1$', '$d = -1$']
    """
    from .typeset import label as math_label

    lines = []
    for label, loop, params, x0, disturbance in runs:
        traj = simulate_loop(loop, params, x0, disturbance, t_end, 2001)
        lines.append((label, tuple(traj.t), tuple(traj[state]), "line"))
    for label, value in levels:
        lines.append((label, (0.0, t_end), (float(value), float(value)), "dashed"))
    return LinePlot(name, title, "time $t$", ylabel or math_label(state), tuple(lines), caption=caption)


def derived_curves(name: str, title: str, expr: sp.Expr, variable: sp.Symbol, values: Sequence[float],
                   params: Mapping[str, float], sweep: tuple, xlabel: str, ylabel: str,
                   measure: Callable | None = None, logx: bool = True, logy: bool = True, caption: str = "",
                   measured_label: str = "simulated") -> LinePlot:
    """The derived ``expr`` against ``variable`` for each value of ``sweep = (symbol, values)``,
    and, when ``measure(params, x)`` is given, the measured value at a few points of each curve.

    Examples
    --------
    A derived expression drawn against a parameter, for a few values of another:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> k, w = sp.symbols("k omega", positive=True)
    >>> plot = cp.derived_curves("mine/amplitude", "the amplitude $1/sqrt(k^2 + omega^2)$", 1 / sp.sqrt(k**2 + w**2),
    ...                          w, [0.1, 1.0, 10.0], {}, (k, (1.0, 2.0)), "frequency", "amplitude")
    >>> [line[0] for line in plot.lines]
    ['$k = 1$ (derived)', '$k = 2$ (derived)']
    """
    from .typeset import latex

    symbol, sweep_values = sweep
    names = sorted(params)
    fn = compile_expression(expr, [variable, symbol] + [sp.Symbol(n) for n in names], vectorized=True)
    xs = np.asarray(values, dtype=float)
    lines = []
    for k, value in enumerate(sweep_values):
        ys = np.broadcast_to(fn(xs, value, *[params[n] for n in names]), xs.shape)
        label = f"${latex(symbol)} = {value:g}$"
        lines.append((f"{label} (derived)", tuple(xs), tuple(float(y) for y in ys), "line"))
        if measure is not None:
            points = xs[:: max(1, len(xs) // 5)]
            measured = [measure({**params, symbol.name: value}, float(x)) for x in points]
            lines.append((f"{label} ({measured_label})", tuple(points), tuple(measured), "points"))
    return LinePlot(name, title, xlabel, ylabel, tuple(lines), logx, logy, caption)


def steady_amplitude(loop: ClosedLoop, params: Mapping[str, float], state: str, disturbance: sp.Expr,
                     frequency: float, periods: int = 30) -> float:
    """The largest ``|state|`` over the last five periods of a run ``periods`` periods long
    under ``disturbance`` at angular ``frequency`` (its transient gone).

    Examples
    --------
    The amplitude a loop settles to under a sinusoidal disturbance, measured:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x, u, d = sp.symbols("x u d", real=True)
    >>> k, D = sp.symbols("k D", positive=True)
    >>> loop = cp.close_loop(cp.Plant((x,), (u + d,), u, d, name="integrator"), cp.Law(-k * x, (k,), name="P law"))
    >>> round(cp.steady_amplitude(loop, {"k": 1.0}, "x", sp.sin(cp.t), 1.0), 4)
    0.7071
    """
    period = 2 * np.pi / frequency
    traj = simulate_loop(loop, params, {x.name: 0.0 for x in loop.states}, disturbance, periods * period, 40 * periods)
    tail = traj.t >= (periods - 5) * period
    return float(np.max(np.abs(np.asarray(traj[state])[tail])))


def counterexample(claim, quantity, answer: sp.Basic, point: Mapping[str, float], t_end: float | None = None,
                   truths: tuple | None = None) -> LinePlot:
    """The claim's loop simulated at ``point`` against what ``answer`` predicts there: a rate
    (``v_dot``) as the trajectory of the loop it would make, a function of ``t`` as its curve, a
    constant (a bound, a final value) as a level beside the derived one, a condition as what it
    says of stability; the derived quantity beside it."""
    from .checks.base import candidate_value
    from .expressions import is_condition

    loop = claim.loop
    check = quantity.check
    state = getattr(check, "state", None) or loop.states[0]
    state = state.name if hasattr(state, "name") else str(state)
    names = {p.name for p in loop.parameters}
    disturbance = getattr(check, "disturbance", None)
    if disturbance is None:
        disturbance = sp.Symbol("D", positive=True) if "D" in point else sp.Integer(0)
    params = {k: float(v) for k, v in point.items()}
    x0 = {x.name: params.get(f"{x.name}_0", 1.0 if i == 0 else 0.0) for i, x in enumerate(loop.states)}
    horizon = t_end or 10.0
    where = ", ".join(f"{k}={v:.4g}" for k, v in sorted(params.items()) if k in names or k in ("D", "omega"))
    traj = simulate_loop(loop, params, x0, disturbance, horizon, 1001)
    lines = [("the loop, simulated", tuple(traj.t), tuple(traj[state]), "line")]
    title = f"{claim.id}: {quantity.name} at {where}"
    answer, derived = sp.sympify(answer), sp.sympify(quantity.derived)
    if is_condition(answer) or isinstance(answer, sp.Tuple):
        # the truths come checked, exactly, from the counterexample (in floats a boundary point
        # falls on either side); a point where the two agree claims no difference
        if truths is not None and is_condition(answer):
            title += f": your answer says {truths[0]}, the derived one {truths[1]}"
        elif truths is None:
            title += ": here your answer and the derived one agree"
    elif quantity.name.endswith("_dot"):
        rated = next((x for x in loop.states if f"{x.name}_dot" == quantity.name), loop.states[0])
        try:
            predicted = simulate_loop(loop.replace(rated, answer), params, x0, disturbance, horizon, 1001)
            lines.append(("what your answer predicts", tuple(predicted.t), tuple(predicted[state]), "line"))
        except Exception:  # noqa: BLE001 - an answer whose loop cannot be simulated predicts nothing drawable
            pass
    elif answer.has(t):
        values = dict(params, **{f"{k}_0": v for k, v in x0.items()})
        fn = compile_expression(answer.xreplace({s: sp.Symbol(s.name) for s in answer.free_symbols}),
                                [sp.Symbol(n) for n in sorted(s.name for s in answer.free_symbols)], vectorized=True)
        order = sorted(s.name for s in answer.free_symbols)
        ys = np.broadcast_to(fn(*[traj.t if n == "t" else values.get(n, 0.0) for n in order]), traj.t.shape)
        lines.append(("what your answer predicts", tuple(traj.t), tuple(float(y) for y in ys), "dashed"))
    else:
        for label, value in (("the derived value", derived), ("your answer", answer)):
            try:
                number = candidate_value(value, {**params, **{f"{k}_0": v for k, v in x0.items()}}).real
            except Exception:  # noqa: BLE001 - a value without a number here is not drawn
                continue
            lines.append((f"{label} {number:.4g}", (0.0, horizon), (number, number), "dashed"))
    from .typeset import label as math_label

    return LinePlot(f"counterexample/{claim.id}", title, "time $t$", math_label(state), tuple(lines))
