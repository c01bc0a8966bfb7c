"""Systems out: transfer functions, DC gains and state spaces of plants and closed loops, and
python-control systems with numbers put in.

Every channel is named. A plant's inputs are its control ``u`` and its disturbance ``d``; a
closed loop's are its disturbance and its references (``r``). The outputs are the plant's
declared outputs (``y``, the real measurement, ``C x + D u``), then the states, then (for a
loop) the control ``u``. The default channel of a loop is ``d -> y`` when the plant declares an
output, else ``d ->`` its first state.

Transfer functions are computed over polynomial domains
(:mod:`controlproofs.analysis.polymatrix`), bounded in time and memory, and are valid where the
loop is: ``loop.solvable`` (an algebraic loop's condition, such as ``k_d != -1``) is kept, never
cancelled away, and a python-control system is refused at parameters that break it.
"""

from __future__ import annotations

from typing import Mapping, Sequence

import sympy as sp

from ..analysis.polymatrix import transfer_function as _polynomial_transfer_function
from ..analysis.result import fresh_symbol, names_in
from ..errors import InputError, ModelError
from ..model import ClosedLoop, Plant
from .systems import control_module

#: Seconds one transfer function may take.
TRANSFER_SECONDS = 60.0


def _is_loop(system) -> bool:
    if not isinstance(system, (Plant, ClosedLoop)):
        raise InputError(f"expected a Plant or a ClosedLoop, not {type(system).__name__}")
    return isinstance(system, ClosedLoop)


def inputs_of(system) -> tuple:
    """The input channels: ``(u, d)`` of a plant; ``(d, *references)`` of a loop."""
    if _is_loop(system):
        return (system.disturbance,) + tuple(system.inputs)
    return (system.input, system.disturbance)


def outputs_of(system) -> tuple:
    """``(name, expression)`` of every output channel: the declared outputs, the other states,
    and a loop's control ``u``."""
    loop = _is_loop(system)
    plant = system.plant if loop else system
    declared = system.outputs if loop else plant.outputs
    out = [(y.name, sp.sympify(h)) for y, h in declared]
    out += [(x.name, x) for x in system.states if x.name not in {n for n, _ in out}]
    if loop:
        out.append((plant.input.name, sp.sympify(system.control)))
    return tuple(out)


def _input(system, name) -> sp.Symbol:
    channels = inputs_of(system)
    if name is None:
        return channels[0]
    for w in channels:
        if w == name or w.name == str(name):
            return w
    raise ModelError(f"{name!r} is not an input of {system.name}; its inputs are {', '.join(w.name for w in channels)}")


def _output(system, name) -> tuple:
    channels = outputs_of(system)
    if name is None:
        return channels[0]
    if isinstance(name, str) or isinstance(name, sp.Symbol):
        key = name if isinstance(name, str) else name.name
        for n, h in channels:
            if n == key:
                return n, h
        if isinstance(name, str):
            raise ModelError(f"{name!r} is not an output of {system.name}; its outputs are "
                             f"{', '.join(n for n, _ in channels)}")
    return str(name), sp.sympify(name)


def linear_parts(system, inputs: Sequence | None = None, outputs: Sequence | None = None) -> tuple:
    """``(A, B, C, D)`` of a linear plant or loop, from ``inputs`` to ``outputs`` (names; every
    channel by default).

    Raises
    ------
    ModelError
        When it is not linear in its states and inputs, or has a delay.
    """
    if getattr(system, "delays", ()):
        raise ModelError(f"{system.name} has a delay: it has no finite state-space model")
    ins = [_input(system, w) for w in (inputs if inputs is not None else inputs_of(system))]
    outs = [_output(system, y)[1] for y in (outputs if outputs is not None else [n for n, _ in outputs_of(system)])]
    states = list(system.states)
    parts = _linear_coefficients(system, states, ins, outs)
    if parts is None:
        parts = _linear_by_jacobians(system, states, ins, outs)
    return tuple(M.applyfunc(sp.cancel) for M in parts)


def _linear_coefficients(system, states: list, ins: list, outs: list) -> tuple | None:
    """``(A, B, C, D)`` read off as the coefficients of the states and inputs (SymPy's
    ``linear_eq_to_matrix``), or None where that reading is not plain: a product it would have
    to expand, or a constant term (then the jacobians decide)."""
    from sympy.solvers.solveset import NonlinearError, linear_eq_to_matrix

    moving = states + [w for w in inputs_of(system) if w not in states]
    rows = [sp.sympify(e) for e in list(system.rhs) + list(outs)]
    if not rows or any(w not in moving for w in ins):
        return None
    try:
        M, b = linear_eq_to_matrix(rows, moving)
    except (NonlinearError, ValueError):
        return None
    if any(e != 0 for e in b):
        return None
    n, cols = len(states), [moving.index(w) for w in ins]
    A, B = M[:n, :n], M[:n, cols] if cols else sp.zeros(n, 0)
    C, D = M[n:, :n], M[n:, cols] if cols else sp.zeros(len(outs), 0)
    return A, B, C, D


def _linear_by_jacobians(system, states: list, ins: list, outs: list) -> tuple:
    """``(A, B, C, D)`` as jacobians at the origin, after checking that they are constant and the
    origin an equilibrium; :class:`ModelError` otherwise."""
    rhs = sp.Matrix(list(system.rhs)) if states else sp.zeros(0, 1)
    A = rhs.jacobian(states) if states else sp.zeros(0, 0)
    B = rhs.jacobian(ins) if states else sp.zeros(0, len(ins))
    Y = sp.Matrix(outs)
    C = Y.jacobian(states) if states else sp.zeros(len(outs), 0)
    D = Y.jacobian(ins)
    moving = states + list(inputs_of(system))
    nonlinear = any(e.has(*moving) for M in (A, B, C, D) for e in M) if moving else False
    origin = {w: 0 for w in moving}
    if nonlinear or any(sp.sympify(e).subs(origin) != 0 for e in list(rhs) + list(Y)):
        raise ModelError(f"{system.name} is not linear in its states and {', '.join(map(str, ins))}: use to_control, "
                         "which exports it as a nonlinear system")
    return A, B, C, D


def _laplace(system) -> sp.Symbol:
    """``s``, unless the system has a symbol named ``s`` (then ``s_1``): never captured."""
    from ..analysis.linear import s

    taken = names_in(system) | {x.name for x in inputs_of(system)}
    return s if "s" not in taken else fresh_symbol("s", taken)


def transfer_function(system, output=None, input=None, s: sp.Symbol | None = None):
    """The ``sympy.physics.control.TransferFunction`` of a linear plant or loop from ``input`` to
    ``output`` (names; the default is the loop's ``d -> y``, the plant's ``u -> y``), cancelled.
    For a loop it is valid where ``loop.solvable`` holds.

    Raises
    ------
    ModelError
        For a nonlinear system, an unknown channel, or one that takes too long (naming the step).

    Examples
    --------
    >>> from controlproofs.bridge import plant_from_state_space
    >>> plant = plant_from_state_space([[-4, -1], [-1, -4]], [[1], [3]], [[3, 1]], [[0]])
    >>> transfer_function(plant)
    TransferFunction(6*s + 14, s**2 + 8*s + 15, s)
    """
    from sympy.physics.control import TransferFunction

    from ..limits import LimitError, run_bounded

    s = s or _laplace(system)
    w = _input(system, input)
    name, _ = _output(system, output)
    rated = dict(system.reference_rates[0]) if isinstance(system, ClosedLoop) and system.reference_rates else {}
    if w in rated:  # the law uses r': the channel from r is G_r + s G_r'
        return _with_reference_rate(system, w, rated[w], output if output is not None else name, s)
    A, B, C, D = linear_parts(system, [w], [output if output is not None else name])
    what = f"the transfer function {w} -> {name} of {system.name} ({A.rows} states)"
    try:
        num, den = run_bounded(_polynomial_transfer_function, A, B, C, D[0, 0], s, seconds=TRANSFER_SECONDS, what=what)
    except LimitError as err:
        raise ModelError(str(err)) from None
    return TransferFunction(sp.expand(num), sp.expand(den), s)


def _with_reference_rate(loop: ClosedLoop, r: sp.Symbol, r_dot: sp.Symbol, output, s: sp.Symbol):
    """The transfer function from ``r`` of a loop whose law uses ``r'``: ``r'`` is ``s r`` in the
    Laplace domain, so the channel is ``G_r(s) + s G_r'(s)``, both from the loop with ``r'`` kept."""
    import dataclasses

    from sympy.physics.control import TransferFunction

    _, rhs, control, outputs = loop.reference_rates
    kept = dataclasses.replace(loop, rhs=tuple(rhs), control=control, outputs=tuple(outputs),
                               parameters=tuple(loop.parameters) + (r_dot,), inputs=tuple(loop.inputs) + (r_dot,),
                               reference_rates=())
    parts = [transfer_function(kept, output, x, s) for x in (r, r_dot)]
    total = sp.cancel(parts[0].to_expr() + s * parts[1].to_expr())
    num, den = sp.fraction(total)
    return TransferFunction(sp.expand(num), sp.expand(den), s)


def dc_gain(system, output=None, input=None):
    """The gain of a channel at ``s = 0`` (``oo`` with a pole there: an integrator), symbolic.

    >>> from controlproofs.bridge import plant_from_transfer_function
    >>> s = sp.Symbol("s")
    >>> dc_gain(plant_from_transfer_function((s + 3)*(s - 1)/((s - 1)*(s + 5))))
    3/5
    """
    G = transfer_function(system, output, input)
    num, den = G.num.subs(G.var, 0), G.den.subs(G.var, 0)
    if sp.simplify(den) == 0:
        return sp.oo if sp.simplify(num) != 0 else sp.nan
    return sp.cancel(num / den)


def state_space(system, output=None, input=None):
    """The SymPy ``StateSpace`` of a linear plant or loop, from ``input`` to ``output`` (every
    channel by default).

    Examples
    --------
    The SymPy state space of a linear loop:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x, u, d = sp.symbols("x u d", real=True)
    >>> k, D = sp.symbols("k D", positive=True)
    >>> loop = cp.close_loop(cp.Plant((x,), (u + d,), u, d, name="integrator"), cp.Law(-k * x, (k,), name="P law"))
    >>> system = cp.state_space(loop)  # from the disturbance to the state and the control
    >>> system.A, system.B, system.C
    (Matrix([[-k]]), Matrix([[1]]), Matrix([
    [ 1],
    [-k]]))
    """
    from sympy.physics.control import StateSpace

    ins = None if input is None else [input]
    outs = None if output is None else [output]
    return StateSpace(*linear_parts(system, ins, outs))


def _values(system, params: Mapping, needed) -> dict:
    if not isinstance(params, Mapping):
        raise InputError(f"params: a mapping of parameter names to numbers, not {type(params).__name__}")
    missing = sorted(p.name for p in needed if p.name not in params)
    if missing:
        raise InputError(f"to_control needs values for {', '.join(missing)}")
    values = {}
    for p in needed:
        value = params[p.name]
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise InputError(f"to_control: {p.name}={value!r} is not a number") from None
        if number != number or number in (float("inf"), float("-inf")):
            raise InputError(f"to_control: {p.name}={value!r} is not a finite number")
        values[p] = sp.nsimplify(number, rational=True) if number == number else number
    solvable = sp.sympify(getattr(system, "solvable", sp.true)).subs(values)
    if solvable is sp.false or solvable == sp.false:
        given = ", ".join(f"{p.name}={float(params[p.name]):g}" for p in needed if system.solvable.has(p))
        raise InputError(f"to_control: at {given} the loop cannot be closed: it needs {system.solvable}")
    return values


def _numeric(M: sp.Matrix, values: dict, what: str):
    import numpy as np

    entries = M.subs(values)
    out = np.zeros(M.shape)
    for (i, j), e in zip([(i, j) for i in range(M.rows) for j in range(M.cols)], entries):
        number = complex(sp.N(e))
        if not (np.isfinite(number.real) and np.isfinite(number.imag)) or abs(number.imag) > 1e-12 * (1 + abs(number)):
            raise InputError(f"to_control: {what}[{i}, {j}] = {sp.sstr(M[i, j])} is {sp.N(e, 6)} at these parameters, "
                             "not a finite real number")
        out[i, j] = number.real
    return out


def control_name(name) -> str | None:
    """A system's name as python-control accepts it: a user's name (``car from control.tf``) with
    the characters python-control refuses (``.`` and the like) written as ``_``.

    >>> control_name("car from control.tf")
    'car from control_tf'
    """
    import re

    if name is None:
        return None
    return re.sub(r"[^A-Za-z0-9_ ()+,-]", "_", str(name)) or None


def to_control(system, params: Mapping[str, float], inputs: Sequence | None = None, outputs: Sequence | None = None):
    """A python-control system of a plant or loop with ``params`` put in: a ``StateSpace`` with
    named channels (see the module) for a linear one, an ``nlsys`` for a nonlinear or switching
    loop (inputs the disturbance, outputs the states), so that ``bode_plot``, ``margin``,
    ``step_info`` and root loci apply.

    Raises
    ------
    InputError
        Without python-control, without a finite value for every parameter, or at values where
        the loop cannot be closed (``k_d = -1``) or a matrix is not finite and real.

    Examples
    --------
    A python-control system of a loop with its parameters put in (python-control is an extra):

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x, u, d = sp.symbols("x u d", real=True)
    >>> k, D = sp.symbols("k D", positive=True)
    >>> loop = cp.close_loop(cp.Plant((x,), (u + d,), u, d, name="integrator"), cp.Law(-k * x, (k,), name="P law"))
    >>> system = cp.to_control(loop, {"k": 2.0})
    >>> system.input_labels, system.output_labels
    (['d'], ['x', 'u'])
    """
    import numpy as np

    control = control_module()
    names = [x.name for x in system.states]
    ins = list(inputs) if inputs is not None else [w.name for w in inputs_of(system)]
    outs = list(outputs) if outputs is not None else [n for n, _ in outputs_of(system)]
    channels = set(inputs_of(system))
    try:
        A, B, C, D = linear_parts(system, ins, outs)
        values = _values(system, params, [p for p in system.parameters if p not in channels])
    except ModelError:
        if getattr(system, "delays", ()) or not _is_loop(system):
            raise
        from ..simulation import compile_loop

        values = _values(system, params, system.parameters)
        rhs, _ = compile_loop(system)
        p = [float(values[q]) for q in system.parameters]

        def update(t, x, u, _params):
            return np.asarray(rhs(t, *x, u[0] if np.ndim(u) else u, *p), dtype=float)

        def output(t, x, u, _params):
            return np.asarray(x, dtype=float)

        return control.nlsys(update, output, inputs=[system.disturbance.name], outputs=names, states=names,
                             name=control_name(system.name))
    numeric = [_numeric(M, values, what) for M, what in ((A, "A"), (B, "B"), (C, "C"), (D, "D"))]
    return control.ss(*numeric, inputs=[str(w) for w in ins], outputs=[str(y) for y in outs], states=names or None,
                      name=control_name(system.name))
