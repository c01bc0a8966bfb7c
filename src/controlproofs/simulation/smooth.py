"""Smooth closed loops: ``solve_ivp`` on the lambdified right-hand side.

:func:`simulate` integrates a :class:`~controlproofs.model.ClosedLoop`. :func:`simulate_unsolved`
integrates the plant and the law *without* the symbolic solution of the algebraic loop: at each
evaluation it solves ``x' = f(x, u(x, x'), d)`` for ``x'`` numerically, so it is an independent
path to check a derived closed loop against.

Solver choice (``method="auto"``): ``LSODA``, which detects stiffness by itself and switches
between Adams (non-stiff) and BDF (stiff, as ``tau -> 0``). Measured here: ten times faster than
``Radau`` on the high-gain loop at ``tau = 3e-4`` and twice as fast as ``DOP853`` on the smooth
checks, agreeing with both to 1e-10 relative. Defaults ``rtol=1e-10``, ``atol=1e-12``. Any
``solve_ivp`` method can be named instead.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Callable, Mapping

import numpy as np
import sympy as sp

from ..errors import ModelError, SimulationError
from ..model import ClosedLoop, rate, t

NEWTON_TOL = 1e-13
MAX_NEWTON = 20
def _heaviside(x, at_zero=0.5):
    return 1.0 if x > 0 else (float(at_zero) if x == 0 else 0.0)


_SCALAR = [{"sign": lambda x: float(np.sign(x)), "Heaviside": _heaviside}, "math"]
_ARRAY = [{"sign": np.sign}, "numpy"]

Signal = Callable[[float], float]


@dataclass(frozen=True)
class Trajectory:
    """A simulated trajectory: time ``t`` and one column per state, by name.

    ``method``, ``rtol``, ``atol`` and ``nfev`` say how it was computed; ``events`` holds, per
    event function, the times at which it fired; ``message`` is the solver's.

    Examples
    --------
    A simulated trajectory, its columns by state name:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x, u, d = sp.symbols("x u d", real=True)
    >>> k, D = sp.symbols("k D", positive=True)
    >>> loop = cp.close_loop(cp.Plant((x,), (u + d,), u, d, name="integrator"), cp.Law(-k * x, (k,), name="P law"))
    >>> traj = cp.simulate_loop(loop, {"k": 2.0}, {"x": 1.0}, t_end=1.0, samples=3)
    >>> traj.names
    ('x',)
    >>> [round(float(v), 4) for v in traj["x"]]
    [1.0, 0.3679, 0.1353]
    """

    t: np.ndarray
    names: tuple
    y: np.ndarray
    method: str
    rtol: float
    atol: float
    nfev: int
    message: str = ""
    events: tuple = ()
    event_states: tuple = ()

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.y[self.names.index(name)]
        except ValueError:
            raise KeyError(f"no column {name!r}; columns are t, {', '.join(self.names)}") from None

    def to_dataframe(self):
        """The trajectory as a pandas ``DataFrame``: a column ``t`` and one per state (pandas is
        imported only here: ``pip install pandas``)."""
        try:
            import pandas as pd
        except ImportError:
            from ..errors import InputError

            raise InputError("to_dataframe needs pandas: pip install pandas (or 'controlproofs[control]')") from None
        return pd.DataFrame({"t": self.t, **{name: self.y[i] for i, name in enumerate(self.names)}})

    def with_column(self, name: str, values) -> "Trajectory":
        """The trajectory with one more column (the control ``u`` along it, say)."""
        if name in self.names:
            raise ValueError(f"the trajectory has a column {name!r} already")
        y = np.vstack([self.y, np.asarray(values, dtype=float).reshape(1, -1)])
        return Trajectory(self.t, self.names + (name,), y, self.method, self.rtol, self.atol, self.nfev, self.message,
                          self.events, self.event_states)

    def to_csv(self, digits: int = 12) -> str:
        rows = [",".join(("t",) + self.names)]
        for j, tj in enumerate(self.t):
            rows.append(",".join(f"{v:.{digits}g}" for v in (tj, *self.y[:, j])))
        return "\n".join(rows) + "\n"


#: Where a simulated state counts as diverged.
DIVERGED = 1e12


class DivergenceError(SimulationError):
    """The trajectory left every bound; ``partial`` holds it up to there."""

    def __init__(self, message: str, partial: Trajectory):
        super().__init__(message)
        self.partial = partial

    def __reduce__(self):  # sent back from the process that simulated
        return type(self), (str(self), self.partial)


def divergence(partial: Trajectory, name: str, when: float, after: float | None = None) -> DivergenceError:
    """The error of a run whose state ``name`` passed :data:`DIVERGED` at ``when`` (or between
    the samples at ``after`` and ``when``), with the rows before."""
    at = f"at t = {when:.6g}" if after is None else f"between t = {after:.6g} and t = {when:.6g}"
    return DivergenceError(f"the trajectory diverged: |{name}| passed {DIVERGED:g} {at} (the loop is unstable at "
                           "these parameters); rows stop there", partial)


def stop_at_divergence(traj: Trajectory) -> Trajectory:
    """``traj``, or the :class:`DivergenceError` of its rows up to the first sample where a state
    passes :data:`DIVERGED` or is not finite."""
    size = np.abs(traj.y)
    beyond = ~np.isfinite(size) | (size > DIVERGED)
    if not beyond.any():
        return traj
    j = int(np.argmax(beyond.any(axis=0)))
    i = int(np.argmax(beyond[:, j]))
    partial = Trajectory(traj.t[:j], traj.names, traj.y[:, :j], traj.method, traj.rtol, traj.atol, traj.nfev)
    raise divergence(partial, traj.names[i], float(traj.t[j]), float(traj.t[j - 1]) if j else None)


def sample_arcs(arcs, ts: np.ndarray, n_states: int) -> np.ndarray:
    """States at times ``ts`` from ``(start, stop, interpolant)`` arcs (zero outside them)."""
    Y = np.zeros((n_states, len(ts)))
    for a, b, interpolant in arcs:
        inside = (ts >= a) & (ts <= b)
        if inside.any():
            Y[:, inside] = interpolant(ts[inside])
    return Y


def _values(names, params: Mapping[str, float], what: str) -> list:
    missing = [n for n in names if n not in params]
    if missing:
        raise ModelError(f"{what} needs value(s) for {', '.join(missing)}")
    return [float(params[n]) for n in names]


def compile_expression(expr: sp.Basic, symbols, vectorized: bool = False) -> Callable:
    """``expr`` as a Python function of ``symbols`` (scalar ``math`` code unless ``vectorized``).

    Compiled once per expression and argument list: checks call this at every draw.
    """
    return _lambdify(sp.sympify(expr), tuple(symbols), vectorized)


@functools.lru_cache(maxsize=1024)
def _lambdify(expr: sp.Basic, symbols: tuple, vectorized: bool) -> Callable:
    # lambdify matches symbols by name: a name without an argument would be left symbolic
    missing = sorted({x.name for x in expr.free_symbols} - {getattr(a, "name", None) for a in symbols})
    if missing:
        raise ModelError(f"{expr} uses {', '.join(missing)}, which {'has' if len(missing) == 1 else 'have'} no value "
                         "here")
    return sp.lambdify(list(symbols), expr, modules=_ARRAY if vectorized else _SCALAR)


def compile_signal(signal, params: Mapping[str, float]) -> Signal:
    """A disturbance as a function of time: a number, a callable, or a SymPy expression in ``t``."""
    if callable(signal) and not isinstance(signal, sp.Basic):
        return signal
    if isinstance(signal, str):
        raise TypeError("parse user text with controlproofs.expressions.parse_expression first")
    expr = sp.sympify(signal)
    values = {s: (t if s.name == "t" else params[s.name]) for s in expr.free_symbols if s.name in params or s.name == "t"}
    expr = expr.subs(values)
    extra = expr.free_symbols - {t}
    if extra:
        raise ModelError(f"the disturbance uses {', '.join(sorted(map(str, extra)))}, which have no value")
    if expr.is_number:
        value = float(expr)
        return lambda _t: value
    return compile_expression(expr, [t])


@functools.lru_cache(maxsize=256)
def compile_loop(loop: ClosedLoop) -> tuple:
    """``(rhs, control)``: the loop's right-hand side and its control as compiled functions of
    ``(t, *states, d, *parameters)``, compiled once per loop."""
    args = [t, *loop.states, loop.disturbance, *loop.parameters]
    rhs = compile_expression(sp.Tuple(*loop.rhs), args)
    control = compile_expression(loop.control, args)
    return rhs, control


class _LoopFunction:
    """``f(t, x)`` for ``solve_ivp`` with the parameters and the disturbance bound in."""

    def __init__(self, loop: ClosedLoop, params: Mapping[str, float], disturbance):
        self.rhs, self.control_fn = compile_loop(loop)
        self.p = _values([p.name for p in loop.parameters], params, loop.name)
        self.d = compile_signal(disturbance, params)

    def __call__(self, time, x):
        return self.rhs(time, *x, self.d(time), *self.p)

    def control(self, time, x):
        return self.control_fn(time, *x, self.d(time), *self.p)


def with_control(loop: ClosedLoop, traj: Trajectory, params: Mapping[str, float], disturbance=0.0) -> Trajectory:
    """``traj`` with the control along it as a column named like the plant's input (``u``),
    evaluated from the states, the disturbance and the parameters at each sample. A loop with a
    delay, whose control needs the past, is returned as it is."""
    name = loop.plant.input.name
    if loop.delays or name in traj.names:
        return traj
    f = _LoopFunction(loop, params, disturbance)
    values = [float(np.real(f.control(tj, traj.y[:, j]))) + 0.0 for j, tj in enumerate(traj.t)]  # no -0
    return traj.with_column(name, values)


def numeric_jacobian(f: Callable, x: np.ndarray, time: float = 0.0, h: float = 1e-6) -> np.ndarray:
    """Central-difference Jacobian of ``f(t, x)`` at ``x``."""
    x = np.asarray(x, dtype=float)
    cols = []
    for i in range(x.size):
        e = np.zeros_like(x)
        e[i] = h
        cols.append((np.asarray(f(time, x + e)) - np.asarray(f(time, x - e))) / (2 * h))
    return np.array(cols).T


def operating_values(loop: ClosedLoop, params: Mapping[str, float]) -> tuple:
    """``(x, d)``: the loop's operating point at a draw, as numbers (the origin and ``d = 0``
    unless :func:`~controlproofs.operating_point` set one)."""
    if not getattr(loop, "operating", ()):
        return np.zeros(len(loop.states)), 0.0
    at = loop.point()

    def number(expr) -> float:
        expr = sp.sympify(expr)
        value = sp.sympify(expr.xreplace({p: sp.Float(params[p.name]) for p in expr.free_symbols if p.name in params}))
        if value.free_symbols:
            raise ModelError(f"the operating point needs a value for {', '.join(sorted(map(str, value.free_symbols)))}")
        return float(sp.re(sp.N(value)))

    return np.array([number(at[x]) for x in loop.states]), number(at[loop.disturbance])


def loop_jacobian(loop: ClosedLoop, params: Mapping[str, float], x=None) -> np.ndarray:
    """The numeric Jacobian of the loop at ``x`` (default its operating point: the origin with
    ``d = 0`` unless one was set)."""
    at, d = operating_values(loop, params)
    f = _LoopFunction(loop, params, d)
    return numeric_jacobian(f, at if x is None else x)


def _initial_state(states, params, x0) -> np.ndarray:
    x0 = dict(x0 or {})
    unknown = set(x0) - {x.name for x in states}
    if unknown:
        raise ModelError(f"initial value(s) for unknown state(s) {', '.join(sorted(unknown))}; "
                         f"states are {', '.join(x.name for x in states)}")
    return np.array([float(x0.get(x.name, params.get(f"{x.name}_0", 0.0))) for x in states])


def _integrate(f, names, y0, t_end, t_eval, method, rtol, atol, events, max_step, dense=False):
    if not (t_end > 0 and math.isfinite(t_end)):
        raise ModelError(f"t_end must be a positive number, not {t_end}")
    if method == "auto":
        method = "LSODA"
    if method == "LSODA" and events is None and not dense and t_eval is not None:
        return _integrate_odeint(f, names, y0, t_eval, rtol, atol, max_step)
    from scipy.integrate import solve_ivp  # SciPy's integrators load where a run integrates

    try:
        sol = solve_ivp(f, (0.0, t_end), y0, method=method, t_eval=t_eval, rtol=rtol, atol=atol,
                        events=events, max_step=max_step, dense_output=dense)
    except (ValueError, ZeroDivisionError, OverflowError) as err:
        raise SimulationError(f"the integration failed ({err})") from err
    if sol.status < 0:
        raise SimulationError(f"the integration failed at t = {sol.t[-1]:.6g}: {sol.message}")
    traj = Trajectory(sol.t, tuple(names), sol.y, method, rtol, atol, sol.nfev, sol.message,
                      tuple(sol.t_events or ()), tuple(sol.y_events or ()))
    return (traj, sol.sol) if dense else traj


def _integrate_odeint(f, names, y0, t_eval, rtol, atol, max_step) -> Trajectory:
    """LSODA through ``odeint``, whose stepping loop runs in compiled code: the same method as
    ``solve_ivp(method="LSODA")`` at a fraction of the cost, where no events or dense output are
    needed."""
    import warnings

    from scipy.integrate import odeint

    t_eval = np.asarray(t_eval, dtype=float)
    grid = t_eval if t_eval.size and t_eval[0] == 0.0 else np.concatenate([[0.0], t_eval])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            y, info = odeint(f, y0, grid, tfirst=True, rtol=rtol, atol=atol, full_output=True, mxstep=1_000_000,
                             hmax=0.0 if not math.isfinite(max_step) else max_step)
        except (ValueError, ZeroDivisionError, OverflowError) as err:
            raise SimulationError(f"the integration failed ({err})") from err
    message = info["message"]
    if not message.startswith("Integration successful") or not np.all(np.isfinite(y)):
        reached = grid[min(len(info["tcur"]) - 1, len(grid) - 1)] if len(info.get("tcur", ())) else 0.0
        raise SimulationError(f"the integration failed near t = {reached:.6g}: {message}")
    if grid is not t_eval:
        y = y[1:]
    return Trajectory(t_eval, tuple(names), y.T, "LSODA", rtol, atol, int(info["nfe"][-1]) if len(info["nfe"]) else 0,
                      message)


def simulate(loop: ClosedLoop, params: Mapping[str, float], x0: Mapping[str, float] | None = None,
             disturbance=0.0, t_end: float = 10.0, samples: int | None = None, t_eval=None,
             method: str = "auto", rtol: float = 1e-10, atol: float = 1e-12, events=None,
             max_step: float = np.inf, dense: bool = False):
    """Integrate the closed loop from ``x0`` over ``[0, t_end]``.

    Parameters
    ----------
    loop : ClosedLoop
    params : mapping of str to float
        A value for every parameter of the loop, by name. An initial value missing from ``x0``
        is taken from ``params["<state>_0"]``, else 0.
    disturbance : float, callable or SymPy expression in ``t``
        ``d(t)``; an expression may use the parameters by name (``D*sin(omega*t)``).
    samples : int, optional
        Output at ``samples`` points evenly spaced over ``[0, t_end]`` (else the solver's steps).
    events : list of callables ``g(t, x)``, optional
        Passed to ``solve_ivp`` (with their ``terminal`` and ``direction`` attributes).
    dense : bool
        Also return the dense-output interpolant: ``(trajectory, sol)``.

    Raises
    ------
    ModelError
        On a missing parameter or an unknown state.
    SimulationError
        When the solver fails.

    Examples
    --------
    >>> from controlproofs.model import Plant, Law
    >>> from controlproofs.closing import close_loop
    >>> v, d, u, k_p = sp.symbols("v d u k_p", real=True)
    >>> loop = close_loop(Plant((v,), (u + d,), u, d), Law(-k_p*v, (k_p,)))
    >>> traj = simulate(loop, {"k_p": 2.0}, {"v": 1.0}, t_end=1.0, samples=3)
    >>> [round(x, 9) for x in traj["v"].tolist()]
    [1.0, 0.367879441, 0.135335283]
    """
    f = _LoopFunction(loop, params, disturbance)
    y0 = _initial_state(loop.states, params, x0)
    if samples is not None:
        if samples < 2:
            raise ModelError(f"samples must be at least 2, not {samples}")
        t_eval = np.linspace(0.0, t_end, samples)
    return _integrate(f, [x.name for x in loop.states], y0, t_end, t_eval, method, rtol, atol,
                      events, max_step, dense)


def control_along(loop: ClosedLoop, params: Mapping[str, float], traj: Trajectory, disturbance=0.0,
                  expr: sp.Expr | None = None) -> np.ndarray:
    """``u`` (or another expression of the states and ``d``) along a trajectory, vectorised over time."""
    args = [t, *loop.states, loop.disturbance, *loop.parameters]
    g = compile_expression(loop.control if expr is None else expr, args, vectorized=True)
    if callable(disturbance) and not isinstance(disturbance, sp.Basic):
        d = np.array([disturbance(tj) for tj in traj.t])
    else:
        signal = sp.sympify(disturbance)
        values = {s_: (t if s_.name == "t" else params[s_.name]) for s_ in signal.free_symbols}
        d = np.broadcast_to(compile_expression(signal.subs(values), [t], vectorized=True)(traj.t), traj.t.shape)
    p = _values([q.name for q in loop.parameters], params, loop.name)
    return np.broadcast_to(g(traj.t, *traj.y[:len(loop.states)], d, *p), traj.t.shape).astype(float)


@functools.lru_cache(maxsize=64)
def _compile_unsolved(loop: ClosedLoop):
    plant, law = loop.plant, loop.law
    states = loop.states
    rates = [rate(x) for x in states]
    params = list(loop.parameters) + [p for p in plant.parameters + law.parameters if p not in loop.parameters]
    args = [t, *states, *rates, loop.disturbance, *params]
    u = compile_expression(law.control, args)
    f_args = [t, *plant.states, plant.input, plant.disturbance, *params]
    f = compile_expression(sp.Tuple(*plant.rhs), f_args)
    integrals = compile_expression(sp.Tuple(*[e for _, e in law.integrals]), args)
    implicit = law.control.has(*rates)
    return u, f, integrals, [p.name for p in params], len(plant.states), implicit


def simulate_unsolved(loop: ClosedLoop, params: Mapping[str, float], x0=None, disturbance=0.0,
                      t_end: float = 10.0, t_eval=None, rtol: float = 1e-10, atol: float = 1e-12,
                      method: str = "auto") -> Trajectory:
    """Integrate ``loop.plant`` under ``loop.law`` without the symbolic closed loop.

    The law is evaluated as written; when it uses rates, ``x' = f(x, u(x, x'), d)`` is solved
    for ``x'`` at every evaluation by Newton's method with a finite-difference Jacobian (to a
    residual of ``NEWTON_TOL`` relative), starting from the rates of the previous evaluation.

    Examples
    --------
    A loop whose law uses a rate (an algebraic loop), integrated as an implicit system:

    >>> import controlproofs as cp
    >>> claim = cp.get_claim("first-order/pd/closed-loop")
    >>> traj = cp.simulate_unsolved(claim.loop, {"k_p": 1.0, "k_d": 1.0}, {"v": 1.0}, t_end=1.0)
    >>> round(float(traj["v"][-1]), 4)
    0.6065
    """
    u, f, integrals, names, n_plant, implicit = _compile_unsolved(loop)
    p = _values(names, params, loop.name)
    d = compile_signal(disturbance, params)
    n = len(loop.states)
    guess = np.zeros(n)

    def rates_at(time, x, r):
        dt = d(time)
        uu = u(time, *x, *r, dt, *p)
        plant_rates = f(time, *x[:n_plant], uu, dt, *p)
        return np.concatenate([np.asarray(plant_rates, float), np.asarray(integrals(time, *x, *r, dt, *p), float)])

    def rhs(time, x):
        nonlocal guess
        if not implicit:
            return rates_at(time, x, np.zeros(n))
        residual = lambda r: r - rates_at(time, x, r)  # noqa: E731
        r = guess
        for _ in range(MAX_NEWTON):
            F = residual(r)
            if np.max(np.abs(F)) <= NEWTON_TOL * (1.0 + np.max(np.abs(r))):
                guess = r
                return r
            J = numeric_jacobian(lambda _t, q: residual(q), r, time, h=1e-7 * (1.0 + np.max(np.abs(r))))
            try:
                r = r - np.linalg.solve(J, F)
            except np.linalg.LinAlgError:
                raise SimulationError(f"the algebraic loop is singular at t = {time:.6g} "
                                      "(is the loop solvable at these parameters?)") from None
        raise SimulationError(f"the algebraic loop did not converge at t = {time:.6g}")

    y0 = _initial_state(loop.states, params, x0)
    return _integrate(rhs, [x.name for x in loop.states], y0, t_end, t_eval, method, rtol, atol, None, np.inf)
