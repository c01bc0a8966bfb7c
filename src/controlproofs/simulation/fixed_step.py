"""A stated discretisation for laws whose solutions accumulate switchings (super-twisting).

Explicit Euler with a fixed step ``h``: ``x_{n+1} = x_n + h f(t_n, x_n)``, with ``sign(0) = 0``.
For the super-twisting algorithm this is the standard discretisation: on the second-order
sliding set its accuracy is ``|sigma| = O(h^2)`` and ``|sigma'| = O(h)`` (Levant, 2003), so
``phi + d`` is ``O(h)``. Event location cannot be used there: the switchings of ``sign(sigma)``
accumulate, and the solution then slides with no first-order equivalent control.
"""

from __future__ import annotations

import functools
import math
from typing import Mapping

import numpy as np
import sympy as sp

from ..errors import ModelError
from ..model import ClosedLoop, t
from .smooth import Trajectory, _initial_state, _values, compile_expression


def _shared_terms(rhs: list) -> list:
    """The subexpressions that occur more than once in ``rhs`` and are evaluated as a unit where
    they stand (a function's value, a power, a sum): each is computed once per step, in the order
    that defines what it uses first. A product is never one: the printer orders the factors of a
    product it prints, so a name in place of some of them could change the order of the
    multiplications; a unit's value is the same bits however often it is computed."""
    counts: dict = {}
    for f in rhs:
        for node in sp.preorder_traversal(f):
            if isinstance(node, (sp.Function, sp.Pow, sp.Add)) and not node.is_number:
                counts[node] = counts.get(node, 0) + 1
    shared = [node for node, n in counts.items() if n > 1]
    return sorted(shared, key=sp.count_ops)  # a part before what contains it


class _StepPrinter:
    """Python code of an expression with each shared unit written as its name."""

    def __init__(self, names: dict):
        from sympy.printing.pycode import PythonCodePrinter

        printer = self

        class Printer(PythonCodePrinter):
            def _print(self, expr, **kwargs):
                name = printer.names.get(expr)
                if name is not None and expr is not printer.defining:
                    return name
                return super()._print(expr, **kwargs)

        self.names, self.defining = names, None
        self.printer = Printer({"fully_qualified_modules": True})

    def doprint(self, expr, defining=None) -> str:
        self.defining = defining
        return self.printer.doprint(expr)


@functools.lru_cache(maxsize=64)
def _compiled_run(loop: ClosedLoop, disturbance: sp.Expr):
    """The whole Euler loop as one generated Python function (no call per step):
    ``run(x0, p, t0, h, steps, every) -> (times, states)``; None when an expression has no plain
    Python form, and the step-by-step path runs instead. A subexpression that several rates use
    (the sliding variable, the sign of it) is computed once per step (:func:`_shared_terms`), and
    the steps between two kept points run as a loop of their own: the same arithmetic in the same
    order, so the same trajectory to the bit, in fewer operations."""
    rhs = [sp.sympify(f).subs(loop.disturbance, disturbance) for f in loop.rhs]
    extra = set().union(*(f.free_symbols for f in rhs)) - set(loop.states) - set(loop.parameters) - {t}
    params = list(loop.parameters) + sorted(extra, key=str)
    names = {x: sp.Symbol(f"_x{i}") for i, x in enumerate(loop.states)}
    names.update({q: sp.Symbol(f"_p{i}") for i, q in enumerate(params)})
    names[t] = sp.Symbol("_t")
    rhs = [f.xreplace(names) for f in rhs]
    shared = _shared_terms(rhs)
    printer = _StepPrinter({node: f"_s{i}" for i, node in enumerate(shared)})
    try:
        defined = [f"_s{i} = {printer.doprint(node, defining=node)}" for i, node in enumerate(shared)]
        terms = [printer.doprint(f) for f in rhs]
    except Exception:  # an expression the printer cannot write as Python
        return None
    if any("# Not supported" in line for line in defined + terms) or printer.printer.module_imports.keys() - {"math"}:
        return None
    xs = ", ".join(f"_x{i}" for i in range(len(rhs)))
    uses_time = any(f.has(names[t]) for f in rhs)
    lines = ["def run(x0, p, t0, h, steps, every):",
             f"    {xs}, = x0",
             *(f"    _p{i} = p[{i}]" for i in range(len(params))),
             "    times, states = [t0], [x0]",
             "    done = 0",
             "    while done < steps:",
             "        last = min(done + every, steps)",
             "        for k in range(done, last):",
             *(["            _t = t0 + k * h"] if uses_time else []),
             *(f"            {line}" for line in defined),
             f"            {xs}, = " + ", ".join(f"_x{i} + h*({term})" for i, term in enumerate(terms)) + ",",
             "        done = last",
             "        times.append(t0 + done * h)",
             f"        states.append(({xs},))",
             "    return times, states"]
    namespace = {"math": math}
    exec(compile("\n".join(lines), f"<euler {loop.name}>", "exec"), namespace)  # our printer's code, no user text
    return namespace["run"], [q.name for q in params]


@functools.lru_cache(maxsize=64)
def _compiled_step(loop: ClosedLoop, disturbance: sp.Expr):
    """``x + h f(t, x)`` as one compiled call; symbols of the disturbance become parameters."""
    rhs = [sp.sympify(f).subs(loop.disturbance, disturbance) for f in loop.rhs]
    extra = set().union(*(f.free_symbols for f in rhs)) - set(loop.states) - set(loop.parameters) - {t}
    params = list(loop.parameters) + sorted(extra, key=str)
    H = sp.Symbol("h_step")
    step = compile_expression(sp.Tuple(*[x + H * f for x, f in zip(loop.states, rhs)]), [t, *loop.states, *params, H])
    return step, [q.name for q in params]


def simulate_fixed_step(loop: ClosedLoop, params: Mapping[str, float], x0: Mapping[str, float] | None = None,
                        disturbance: sp.Expr = sp.Integer(0), t_end: float = 10.0, h: float = 1e-4,
                        every: int = 10, t_start: float = 0.0) -> Trajectory:
    """Integrate by explicit Euler with step ``h`` from ``t_start`` (state ``x0``) to ``t_end``;
    keep every ``every``-th point and the last.

    ``disturbance`` may depend on ``t``, the states and the parameters. A run continued from the
    last point of another (``t_start`` its end, ``x0`` its last state) takes the steps of one run
    over both spans (its times equal to rounding).

    Examples
    --------
    A switching loop integrated with a fixed step (for chattering sliding modes):

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x1, x2, u, d = sp.symbols("x1 x2 u d", real=True)
    >>> plant = cp.Plant((x1, x2), (x2, u + d), u, d, name="double integrator")
    >>> loop = cp.close_loop(plant, cp.Law(-x2 - sp.sign(x2 + x1)))
    >>> traj = cp.simulate_fixed_step(loop, {}, {"x1": 1.0, "x2": 0.0}, t_end=0.5, h=1e-3, every=100)
    >>> traj.method, len(traj.t)
    ('explicit Euler, h = 0.001', 6)
    """
    if not (h > 0 and math.isfinite(h)) or not (math.isfinite(t_start) and math.isfinite(t_end)
                                                 and t_end > t_start):
        raise ModelError(f"h must be a positive number and t_end a number after t_start, not h = {h}, "
                         f"t_start = {t_start}, t_end = {t_end}")
    x = tuple(float(v) for v in _initial_state(loop.states, params, x0))
    steps = int(round((t_end - t_start) / h))
    fused = _compiled_run(loop, sp.sympify(disturbance))
    if fused is not None:
        run, names = fused
        out_t, out_y = run(x, _values(names, params, loop.name), float(t_start), h, steps, every)
    else:
        step, names = _compiled_step(loop, sp.sympify(disturbance))
        p = _values(names, params, loop.name)
        out_t, out_y = [float(t_start)], [x]
        for k in range(steps):
            x = step(t_start + k * h, *x, *p, h)
            if (k + 1) % every == 0 or k + 1 == steps:
                out_t.append(t_start + (k + 1) * h)
                out_y.append(x)
    return Trajectory(np.array(out_t), tuple(s.name for s in loop.states), np.array(out_y).T,
                      f"explicit Euler, h = {h:g}", 0.0, 0.0, steps)
