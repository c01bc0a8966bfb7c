"""A bridge to ``sympy.physics.control`` and python-control: plants in, closed loops out.

In: :func:`plant_from_transfer_function` takes a ``sympy.physics.control.TransferFunction``
(symbolic coefficients kept), a python-control ``TransferFunction`` (numbers, made exact
rationals), or a SymPy rational function of ``s``, and realises it in observable canonical form
(Kailath, *Linear Systems*, sec. 2.1), whose first state is the output: a law on the output and
its rate is then a law on a state, and ``close_loop`` solves the algebraic loop of a derivative
term as it does for the lecture's PD. :func:`plant_from_state_space` takes ``A, B, C, D`` as SymPy
or python-control ``StateSpace`` or matrices. The disturbance is matched (it enters with the
control, ``u + d``) unless a disturbance matrix is given.

Out: :func:`transfer_function` (a ``TransferFunction`` from the disturbance to an output, cancelled),
:func:`state_space` (a SymPy ``StateSpace``) and :func:`to_control` (a python-control
``StateSpace`` for a linear loop, ``nlsys`` for a nonlinear or switching one, with numbers put in),
so that Bode plots, margins and root loci of python-control work on any claim's loop.

python-control is optional (``pip install 'controlproofs[control]'``); only :func:`to_control`
and reading its systems need it.
"""

from __future__ import annotations

from typing import Mapping, Sequence

import sympy as sp

from .errors import InputError, ModelError
from .model import ClosedLoop, Plant

CONTROL_HINT = "python-control is not installed: pip install 'controlproofs[control]'"


def _control():
    try:
        import control
    except ImportError:
        raise InputError(CONTROL_HINT) from None
    return control


def _is_python_control(obj, kind: str) -> bool:
    return type(obj).__module__.startswith("control.") and type(obj).__name__ == kind


def _exact(value) -> sp.Expr:
    """A number of python-control (a float) as an exact rational, ``0.1`` as ``1/10``."""
    return sp.nsimplify(float(value), rational=True) if not isinstance(value, sp.Basic) else value


def _num_den(G, s: sp.Symbol) -> tuple:
    """Numerator and denominator polynomials in ``s`` of any of the transfer functions accepted."""
    from sympy.physics.control import TransferFunction

    if isinstance(G, TransferFunction):
        return sp.expand(G.num.subs(G.var, s)), sp.expand(G.den.subs(G.var, s))
    if _is_python_control(G, "TransferFunction"):
        if G.ninputs != 1 or G.noutputs != 1:
            raise InputError(f"a transfer function with {G.ninputs} inputs and {G.noutputs} outputs: give a SISO one")
        num, den = G.num[0][0], G.den[0][0]
        return (sum(_exact(c) * s ** k for k, c in enumerate(reversed(list(num)))),
                sum(_exact(c) * s ** k for k, c in enumerate(reversed(list(den)))))
    if isinstance(G, sp.Basic):
        named = [x for x in G.free_symbols if x.name == s.name]
        expr = sp.together(G.xreplace({x: s for x in named}))
        num, den = sp.fraction(expr)
        return sp.expand(num), sp.expand(den)
    raise InputError(f"a transfer function is a sympy.physics.control.TransferFunction, a python-control "
                     f"TransferFunction or a SymPy expression in s, not {type(G).__name__}")


def plant_from_transfer_function(G, output: str = "y", states: Sequence[str] | None = None, input: str = "u",
                                 disturbance: str = "d", s: sp.Symbol | None = None, name: str | None = None) -> Plant:
    """The plant ``Y(s) = G(s) (U(s) + D(s))`` in observable canonical form.

    For a strictly proper ``G`` the first state is the output, named ``output`` (the others
    ``{output}_2``, ...). A biproper ``G`` (direct feedthrough) is realised with states
    ``x1, ..., xn``; its output ``x1 + g (u + d)`` is then not a state.

    Raises
    ------
    InputError
        When ``G`` is not proper, is zero, or is of a type not accepted.
    """
    from .analysis.linear import s as laplace_s

    s = s or laplace_s
    num, den = _num_den(G, s)
    if den == 0 or num == 0:
        raise InputError("the transfer function is zero or has a zero denominator")
    if not (num.is_polynomial(s) and den.is_polynomial(s)):
        raise InputError(f"the transfer function {num}/({den}) is not a ratio of polynomials in {s}")
    n, m = sp.degree(den, s), sp.degree(num, s)
    if m > n:
        raise InputError(f"the transfer function {num}/({den}) is not proper (numerator degree {m} above the "
                         f"denominator's {n}): it has no state-space realisation")
    if n == 0:
        raise InputError("the transfer function is a constant gain: it has no states")
    lead = sp.Poly(den, s).LC()
    a = [sp.cancel(c / lead) for c in reversed(sp.Poly(den, s).all_coeffs())]  # a_0 .. a_n (a_n = 1)
    b = [sp.cancel(c / lead) for c in reversed(sp.Poly(num, s).all_coeffs())] + [0] * (n + 1)
    feedthrough = b[n] if m == n else sp.Integer(0)
    b = [sp.cancel(b[k] - feedthrough * a[k]) for k in range(n)]  # the strictly proper remainder
    strictly = feedthrough == 0
    names = list(states) if states else ([output] + [f"{output}_{i}" for i in range(2, n + 1)] if strictly else
                                         [f"x{i}" for i in range(1, n + 1)])
    if len(names) != n:
        raise InputError(f"{len(names)} state names for a realisation of order {n}")
    xs = sp.symbols(names, real=True)
    xs = (xs,) if n == 1 and not isinstance(xs, (tuple, list)) else tuple(xs)
    u, d = sp.Symbol(input, real=True), sp.Symbol(disturbance, real=True)
    w = u + d
    rhs = [-a[n - 1 - i] * xs[0] + (xs[i + 1] if i + 1 < n else 0) + b[n - 1 - i] * w for i in range(n)]
    parameters = sorted((num.free_symbols | den.free_symbols) - {s}, key=str)
    label = name or "plant given as a transfer function"
    return Plant(xs, tuple(rhs), u, d, tuple(parameters), label)


def _matrix(M) -> sp.Matrix:
    if M is None:
        return None
    if isinstance(M, sp.MatrixBase):
        return sp.Matrix(M)
    try:
        import numpy as np

        array = np.atleast_2d(np.asarray(M, dtype=float))
    except (TypeError, ValueError):
        raise InputError(f"not a matrix: {M!r}") from None
    return sp.Matrix([[_exact(v) for v in row] for row in array])


def plant_from_state_space(A, B=None, C=None, D=None, states: Sequence[str] | None = None, input: str = "u",
                           disturbance: str = "d", E=None, name: str | None = None) -> Plant:
    """The plant ``x' = A x + B (u + d)`` (or ``+ E d`` with a disturbance matrix ``E``), from SymPy
    or numeric matrices, or from ``A`` a SymPy or python-control ``StateSpace``. One control input.

    Raises
    ------
    InputError
        On matrices whose shapes do not fit, or more than one input.
    """
    from sympy.physics.control import StateSpace

    if isinstance(A, StateSpace) or _is_python_control(A, "StateSpace"):
        A, B = A.A, A.B
    A, B, E = _matrix(A), _matrix(B), _matrix(E)
    if A is None or B is None:
        raise InputError("give A and B (or a StateSpace)")
    n = A.rows
    if A.cols != n or B.rows != n or (E is not None and E.rows != n):
        raise InputError(f"A is {A.rows}x{A.cols} and B {B.rows}x{B.cols}: A must be square and B have as many rows")
    if B.cols != 1:
        raise InputError(f"B has {B.cols} columns: one control input is supported")
    names = list(states) if states else [f"x{i}" for i in range(1, n + 1)]
    if len(names) != n:
        raise InputError(f"{len(names)} state names for {n} states")
    xs = sp.Matrix(sp.symbols(names, real=True) if n > 1 else [sp.Symbol(names[0], real=True)])
    u, d = sp.Symbol(input, real=True), sp.Symbol(disturbance, real=True)
    rhs = A * xs + B * u + (E if E is not None else B) * d
    parameters = sorted((A.free_symbols | B.free_symbols | (E.free_symbols if E is not None else set())), key=str)
    return Plant(tuple(xs), tuple(sp.expand(f) for f in rhs), u, d, tuple(parameters),
                 name or "plant given in state space")


# --- out -----------------------------------------------------------------------------------------


def _linear_parts(loop: ClosedLoop, output=None) -> tuple:
    """``A, B, C, D`` of a linear loop from its disturbance to ``output`` (states by default).

    Raises
    ------
    ModelError
        When the loop is not linear in its states and the disturbance, or has a delay.
    """
    if loop.delays:
        raise ModelError(f"{loop.name} has a delay: it has no finite state-space model")
    states = sp.Matrix(loop.states)
    rhs = sp.Matrix(loop.rhs)
    A = rhs.jacobian(states)
    B = rhs.jacobian([loop.disturbance])
    if any(e.has(*loop.states, loop.disturbance) for e in list(A) + list(B)) or \
            any(e != 0 for e in rhs.subs({**{x: 0 for x in loop.states}, loop.disturbance: 0})):
        raise ModelError(f"{loop.name} is not linear in its states and {loop.disturbance}: use to_control, which "
                         "exports it as a nonlinear system")
    outputs = sp.Matrix(loop.states) if output is None else sp.Matrix([_output(loop, output)])
    C = outputs.jacobian(states)
    D = outputs.jacobian([loop.disturbance])
    if any(e.has(*loop.states, loop.disturbance) for e in list(C) + list(D)):
        raise ModelError(f"the output {output} is not linear in the states and {loop.disturbance}")
    return A.applyfunc(sp.cancel), B.applyfunc(sp.cancel), C, D


def _output(loop: ClosedLoop, output):
    if isinstance(output, str):
        for x in loop.states:
            if x.name == output:
                return x
        if output == loop.plant.input.name:
            return loop.control
        raise ModelError(f"{output!r} is neither a state of {loop.name} ({', '.join(x.name for x in loop.states)}) "
                         f"nor its input {loop.plant.input}")
    return sp.sympify(output)


def transfer_function(loop: ClosedLoop, output=None, s: sp.Symbol | None = None):
    """The ``sympy.physics.control.TransferFunction`` of a linear loop from its disturbance to
    ``output`` (a state's name, the control input's name, or an expression; default the first
    state), cancelled. Valid where the loop is: ``loop.solvable`` (an algebraic loop's
    condition, such as ``k_d != -1``) is kept, not cancelled away."""
    from sympy.physics.control import TransferFunction

    from .analysis.linear import s as laplace_s

    s = s or laplace_s
    A, B, C, D = _linear_parts(loop, loop.states[0] if output is None else output)
    n = A.rows
    resolvent = (s * sp.eye(n) - A)
    expr = sp.cancel(sp.together((C * resolvent.adjugate() * B)[0, 0] / resolvent.det() + D[0, 0]))
    num, den = sp.fraction(expr)
    return TransferFunction(sp.expand(num), sp.expand(den), s)


def state_space(loop: ClosedLoop, output=None):
    """The SymPy ``StateSpace`` of a linear loop, input the disturbance, outputs the states (or
    ``output``)."""
    from sympy.physics.control import StateSpace

    return StateSpace(*_linear_parts(loop, output))


def to_control(loop: ClosedLoop, params: Mapping[str, float]):
    """A python-control system of the loop with ``params`` put in: a ``StateSpace`` for a linear
    loop, an ``nlsys`` for a nonlinear or switching one (input the disturbance, outputs the
    states), so that ``control.bode_plot``, margins and root loci apply.

    Raises
    ------
    InputError
        Without python-control, or without a value for every parameter.
    """
    import numpy as np

    control = _control()
    names = [x.name for x in loop.states]
    missing = sorted(p.name for p in loop.parameters if p.name not in params)
    if missing:
        raise InputError(f"to_control needs values for {', '.join(missing)}")
    values = {p: float(params[p.name]) for p in loop.parameters}
    try:
        A, B, C, D = _linear_parts(loop)
    except ModelError:
        if loop.delays:
            raise
        from .simulation.smooth import _compile_loop

        rhs, _ = _compile_loop(loop)
        p = [values[q] for q in loop.parameters]

        def update(t, x, u, _params):
            return np.asarray(rhs(t, *x, u[0] if np.ndim(u) else u, *p), dtype=float)

        def output(t, x, u, _params):
            return np.asarray(x, dtype=float)

        return control.nlsys(update, output, inputs=[loop.disturbance.name], outputs=names, states=names,
                             name=loop.name)
    numeric = [np.array(M.subs(values).evalf(), dtype=float) for M in (A, B, C, D)]
    return control.ss(*numeric, inputs=[loop.disturbance.name], outputs=names, states=names, name=loop.name)
