"""A loop driven by a signal, and the samples of any of its channels along a run: the step and
the ramp of :mod:`~controlproofs.checks.response`, and the simulated sinusoidal steady state from
which :class:`~controlproofs.checks.response.SinusoidalResponse` checks a transfer function and
:mod:`~controlproofs.checks.frequency` confirms a margin without python-control.
"""

from __future__ import annotations

import math

import numpy as np
import sympy as sp

from ..errors import ModelError
from ..simulation import compile_expression, simulate
from .base import SETTLE, slowest_rate


def driven(loop, r, signal):
    """The loop with its reference ``r`` following ``signal`` (an expression in ``t``), its rate
    ``signal'`` where the law differentiates ``r``."""
    import dataclasses

    from ..model import t as time

    rhs, control, outputs = loop.rhs, loop.control, loop.outputs
    rates = dict(loop.reference_rates[0]) if loop.reference_rates else {}
    extra = {}
    if r in rates:  # the law differentiates r: its rate is the signal's, not the 0 of a step
        _, rhs, control, outputs = loop.reference_rates
        extra = {rates[r]: sp.diff(signal, time)}
    swap = {**extra, r: signal}
    return dataclasses.replace(
        loop, rhs=tuple(sp.sympify(f).xreplace(swap) for f in rhs), control=sp.sympify(control).xreplace(swap),
        outputs=tuple((o, sp.sympify(h).xreplace(swap)) for o, h in outputs),
        parameters=tuple(p for p in loop.parameters if p != r and p not in extra),
        inputs=tuple(x for x in loop.inputs if x != r), reference_rates=())


def channel(loop, run, values, d, output, t) -> np.ndarray:
    """The samples of ``output`` (a state, an output or the control ``u``; the loop's first output,
    else its first state, when None) along the run, ``d`` the disturbance (a number or a signal)."""
    shown = output or (loop.outputs[0][0].name if loop.outputs else loop.states[0].name)
    if shown in [x.name for x in loop.states]:
        return np.asarray(run[shown], dtype=float)
    outputs = dict((o.name, h) for o, h in loop.outputs)
    outputs[loop.plant.input.name] = loop.control  # the control u: the channel r -> u
    expr = outputs.get(shown)
    if expr is None:
        raise ModelError(f"{shown!r} is not a state, an output or the control of {loop.name}")
    from ..model import t as time

    f = compile_expression(expr, [time, *loop.states, loop.disturbance, *loop.parameters], vectorized=True)
    fixed = [values.get(p.name, 0.0) for p in loop.parameters]
    if isinstance(d, sp.Basic):
        dist = compile_expression(d, [time], vectorized=True)(t) * np.ones_like(t)
    else:
        dist = np.full_like(t, d)
    y = f(t, *[np.asarray(run[x.name], dtype=float) for x in loop.states], dist, *fixed)
    return np.broadcast_to(np.asarray(y, dtype=float), t.shape).copy()


#: Periods over which a sinusoidal steady state is fitted.
FIT_PERIODS = 5


def sinusoidal_response(loop, params, omega: float, output: str | None = None, input: str | None = None) -> complex:
    """``G(j omega)`` of the channel ``input -> output`` from the simulated sinusoidal steady
    state: the loop from rest driven by ``sin(omega t)`` (a reference, or the disturbance) for
    ``SETTLE`` over its slowest decay rate, then :data:`FIT_PERIODS` periods over which the output
    is fitted by least squares as ``A sin(omega t) + B cos(omega t)``: ``G = A + j B``."""
    from ..model import t as time

    names = [x.name for x in loop.inputs]
    chosen = input or (names[0] if names else loop.disturbance.name)
    if chosen != loop.disturbance.name and chosen not in names:
        raise ModelError(f"{chosen!r} is not an input of {loop.name}")
    values = {**params, **{name: 0.0 for name in names}}
    settle = SETTLE / slowest_rate(loop, dict(values, **{loop.disturbance.name: 0.0}))
    period = 2 * math.pi / omega
    t_end = settle + FIT_PERIODS * period
    wave = sp.sin(sp.Float(omega, 17) * time)
    if chosen == loop.disturbance.name:
        run_loop, d = loop, wave
    else:
        run_loop, d = driven(loop, next(x for x in loop.inputs if x.name == chosen), wave), 0.0
    t = np.linspace(settle, t_end, 40 * FIT_PERIODS + 1)
    run = simulate(run_loop, values, {x.name: 0.0 for x in run_loop.states}, d, t_end, t_eval=np.concatenate(([0.0], t)))
    y = channel(run_loop, run, values, d, output, np.concatenate(([0.0], t)))[1:]
    basis = np.column_stack([np.sin(omega * t), np.cos(omega * t)])
    (A, B), *_ = np.linalg.lstsq(basis, y, rcond=None)
    return complex(A, B)
