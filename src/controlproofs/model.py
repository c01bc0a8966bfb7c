"""Plants, control laws and the closed loop that substitution makes of them.

A :class:`Plant` is ``x' = f(x, u, d)`` with named states, one input ``u``, one disturbance
``d`` and named outputs ``y = h(x, u, d)`` (a state space's ``C x + D u``). A :class:`Law` gives
``u`` as an expression of the states, the outputs, their rates (the symbol ``rate(v)``, printed
``v_dot``), integrals of them (each a new state) and reference inputs. :func:`~controlproofs.closing.close_loop`
substitutes the law into the plant, adds the integrator states, and solves the algebraic loops
(a law on an output that depends on ``u`` directly; a law that uses ``v'`` on a plant whose ``v'``
depends on ``u``), recording each move as a :class:`Step` and the condition under which the loop
can be solved.

The model knows no other tool: conversions from and to ``sympy.physics.control`` and
python-control are :mod:`controlproofs.bridge`, the layer above.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import sympy as sp

from .errors import ModelError

#: Time, shared by every model.
t = sp.Symbol("t", real=True)


@dataclass(frozen=True)
class Step:
    """One step of a proof: a sentence and, optionally, the expression it produced.

    Examples
    --------
    One step of a derivation: a sentence, with its maths between dollars, and a display:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> step = cp.Step("Solve for $x$:", sp.Eq(sp.Symbol("x"), 2))
    >>> step.text, step.expr
    ('Solve for $x$:', Eq(x, 2))
    """

    text: str
    expr: sp.Basic | None = None


def _equation(lhs, rhs) -> sp.Eq:
    """``lhs = rhs`` as a step shows it: never decided (deciding a large equation costs more than
    the step)."""
    return sp.Eq(lhs, rhs, evaluate=False)


def rate(x) -> sp.Expr:
    """The symbol that stands for ``x'`` in a law or an equation, named ``x_dot``; of an
    expression, its rate by the chain rule (``rate(y_d - y)`` is ``y_d_dot - y_dot``). A
    reference's or a parameter's rate is 0 in a loop (they are constant there).

    >>> rate(sp.Symbol("v"))
    v_dot
    >>> y, y_d = sp.symbols("y y_d", real=True)
    >>> rate(y_d - 2 * y)
    y_d_dot - 2*y_dot
    """
    if isinstance(x, sp.Symbol):
        return sp.Symbol(f"{x.name}_dot", real=True)
    expr = sp.sympify(x)
    if not isinstance(expr, sp.Expr) or expr.has(t):
        raise ModelError(f"rate of {x!r}: give a symbol or an expression in symbols (a signal's rate), not "
                         f"{type(x).__name__}" + (" in the time t" if isinstance(expr, sp.Expr) else ""))
    return sp.expand(sum((sp.diff(expr, s) * rate(s) for s in sorted(expr.free_symbols, key=str)), sp.Integer(0)))


def _check_declared(what: str, exprs, declared: set) -> None:
    undeclared = set().union(*(sp.sympify(e).free_symbols for e in exprs)) - declared - {t}
    if undeclared:
        names = ", ".join(sorted(s.name for s in undeclared))
        raise ModelError(f"{what} uses undeclared symbol(s) {names}; declare them as states or parameters")


def _check_distinct(what: str, groups) -> None:
    """Every name once across ``groups`` (``(kind, symbols)``): two symbols of one name would be
    merged by any printer and parser, and a state named like a parameter is no state."""
    seen = {}
    for kind, symbols in groups:
        for x in symbols:
            if not isinstance(x, sp.Symbol):
                raise ModelError(f"{what}: the {kind} {x!r} is not a symbol")
            if x.name in seen:
                other = seen[x.name]
                raise ModelError(f"{what}: the name {x.name} is given twice ({other} and {kind}); give each its own")
            seen[x.name] = kind


@dataclass(frozen=True)
class Plant:
    """A plant ``x' = f(x, u, d)``.

    Parameters
    ----------
    states : tuple of Symbol
        The state variables, in order.
    rhs : tuple of Expr
        ``f``, one entry per state, in ``states``, ``input``, ``disturbance`` and ``parameters``.
    input, disturbance : Symbol
        The control input ``u`` and the disturbance ``d``.
    parameters : tuple of Symbol
        The plant's constants, with their assumptions (``m`` positive, ...).
    name : str
        A short description used in the proof steps.
    outputs : tuple of (Symbol, Expr)
        Named outputs ``y = h(x, u, d)``; a law may use an output and its rate. An output may be
        a state itself (``(y, y)``: a transfer function's realisation whose first state is its
        output). None declared: the states are what is measured.
    steps : tuple of Step
        How the plant was made (a realisation, an interconnection), shown before the loop's.

    Examples
    --------
    The double integrator, with its input and disturbance:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x1, x2, u, d = sp.symbols("x1 x2 u d", real=True)
    >>> plant = cp.Plant((x1, x2), (x2, u + d), u, d, name="double integrator")
    >>> plant.states, plant.rhs
    ((x1, x2), (x2, d + u))
    >>> plant.equations()
    (Eq(x1_dot, x2), Eq(x2_dot, d + u))
    """

    states: tuple
    rhs: tuple
    input: sp.Symbol
    disturbance: sp.Symbol
    parameters: tuple = ()
    name: str = "plant"
    outputs: tuple = ()
    steps: tuple = field(default=(), compare=False)

    def __post_init__(self):
        if len(self.states) != len(self.rhs):
            raise ModelError(f"{self.name}: {len(self.states)} states but {len(self.rhs)} right-hand sides")
        measured = [y for y, _ in self.outputs if y not in self.states]
        _check_distinct(self.name, [("state", self.states), ("input", (self.input,)),
                                    ("disturbance", (self.disturbance,)), ("parameter", self.parameters),
                                    ("output", measured)])
        declared = set(self.states) | {self.input, self.disturbance} | set(self.parameters)
        _check_declared(self.name, self.rhs, declared)
        for y, h in self.outputs:
            _check_declared(f"{self.name}: the output {y}", (h,), declared)
            if y in self.states and sp.sympify(h) != y:
                raise ModelError(f"{self.name}: the output {y} is a state, so it is {y} itself, not {h}")

    def output(self, name) -> tuple:
        """``(y, h)``: the output named ``name`` (a name or the symbol) and its expression."""
        for y, h in self.outputs:
            if y == name or y.name == name:
                return y, h
        known = ", ".join(y.name for y, _ in self.outputs) or "none (the states are measured)"
        raise ModelError(f"{self.name} has no output {name!r}; its outputs: {known}")

    def substitute(self, values: Mapping[sp.Symbol, sp.Expr]) -> "Plant":
        """The plant with some parameters replaced (``m = 1``); they leave ``parameters``."""
        rhs = tuple(sp.sympify(f).subs(values) for f in self.rhs)
        outputs = tuple((y, sp.sympify(h).subs(values)) for y, h in self.outputs)
        params = tuple(p for p in self.parameters if p not in values)
        extra = set().union(*(sp.sympify(v).free_symbols for v in values.values())) - set(params)
        extra -= set(self.states) | {self.input, self.disturbance, t}
        return Plant(self.states, rhs, self.input, self.disturbance, params + tuple(sorted(extra, key=str)), self.name,
                     outputs, self.steps)

    def equations(self) -> tuple:
        return tuple(_equation(rate(x), f) for x, f in zip(self.states, self.rhs))


@dataclass(frozen=True)
class Law:
    """A control law ``u = control``.

    Parameters
    ----------
    control : Expr
        In the plant's states, their rates (``rate(v)``), integral states and ``parameters``.
    parameters : tuple of Symbol
        The gains, with their assumptions.
    integrals : tuple of (Symbol, Expr)
        Each ``(z, e)`` makes ``z`` a new state with ``z' = e`` (``z`` is the integral of ``e``).
    name : str
        A short description used in the proof steps.
    delays : tuple of (Symbol, Symbol, Symbol)
        Each ``(y, x, h)`` makes ``y`` stand for ``x(t - h)`` in the law (see :func:`delayed`).
    inputs : tuple of Symbol
        Reference inputs (``r``): signals from outside the loop, constant in a simulation (given
        as parameters), and inputs of its transfer functions.
    steps : tuple of Step
        How the law was made (a compensator's realisation), shown after the law.

    Examples
    --------
    A proportional law with its gain:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x = sp.Symbol("x", real=True)
    >>> k = sp.Symbol("k", positive=True)
    >>> law = cp.Law(-k * x, (k,), name="P law")
    >>> law.control, law.parameters
    (-k*x, (k,))
    """

    control: sp.Expr
    parameters: tuple = ()
    integrals: tuple = ()
    name: str = "control law"
    delays: tuple = ()
    inputs: tuple = ()
    steps: tuple = field(default=(), compare=False)


@dataclass(frozen=True)
class ClosedLoop:
    """The closed loop ``x' = F(x, d)`` made by :func:`close_loop`.

    ``control`` is ``u`` along the loop, in the states and ``d``. ``solvable`` is the condition on
    the parameters under which the algebraic loop (if any) has a solution; ``True`` when there was
    none. ``steps`` are the moves that built it. ``plant`` and ``law`` are kept so that a numeric
    check can evaluate the loop without the symbolic solution. ``outputs`` are the plant's outputs
    along the loop (in the states, ``d`` and the references), ``inputs`` the law's references.
    ``operating`` is the point its analyses linearise about, ``(symbol, value)`` for each state
    and the disturbance, and ``(saturation, active argument)`` for each ``Min``/``Max`` decided
    there (see :func:`~controlproofs.operating_point`); empty, the origin with ``d = 0``.

    Examples
    --------
    A plant closed by a law, by substitution:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x, u, d = sp.symbols("x u d", real=True)
    >>> k, D = sp.symbols("k D", positive=True)
    >>> loop = cp.close_loop(cp.Plant((x,), (u + d,), u, d, name="integrator"), cp.Law(-k * x, (k,), name="P law"))
    >>> loop.states, loop.rhs
    ((x,), (d - k*x,))
    >>> loop.equations()
    (Eq(x_dot, d - k*x),)
    """

    states: tuple
    rhs: tuple
    disturbance: sp.Symbol
    parameters: tuple
    control: sp.Expr
    plant: Plant
    law: Law
    solvable: sp.Basic = sp.true
    steps: tuple = field(default=(), compare=False)
    name: str = "closed loop"
    delays: tuple = ()
    outputs: tuple = ()
    inputs: tuple = ()
    operating: tuple = ()
    reference_rates: tuple = field(default=(), compare=False)

    def __post_init__(self):
        declared = set(self.states) | {self.disturbance} | set(self.parameters) | {y for y, _, _ in self.delays}
        _check_declared(self.name, self.rhs + (self.control,) + tuple(h for _, h in self.outputs), declared)

    def rate(self, x: sp.Symbol) -> sp.Expr:
        """The right-hand side of ``x'``."""
        try:
            return self.rhs[self.states.index(x)]
        except ValueError:
            raise ModelError(f"{x} is not a state of {self.name}; states are {self.states}") from None

    def equations(self) -> tuple:
        return tuple(_equation(rate(x), f) for x, f in zip(self.states, self.rhs))

    def replace(self, state: sp.Symbol, rhs: sp.Expr) -> "ClosedLoop":
        """The same loop with the right-hand side of one state replaced (to test a candidate)."""
        new = tuple(rhs if x == state else f for x, f in zip(self.states, self.rhs))
        return ClosedLoop(self.states, new, self.disturbance, self.parameters, self.control,
                          self.plant, self.law, self.solvable, self.steps, self.name, self.delays, self.outputs,
                          self.inputs, self.operating, self.reference_rates)

    def point(self) -> dict:
        """``{symbol: value}`` of the operating point (every state and the disturbance): the
        origin with ``d = 0`` unless :func:`~controlproofs.operating_point` set one."""
        at = {x: sp.Integer(0) for x in self.states} | {self.disturbance: sp.Integer(0)}
        at.update({x: v for x, v in self.operating if isinstance(x, sp.Symbol)})
        return at

    def branches(self) -> dict:
        """Each saturation (``Min``/``Max``) of the loop with its argument active at the operating
        point: what the linearisation there differentiates."""
        return {c: v for c, v in self.operating if not isinstance(c, sp.Symbol)}


def delayed(x: sp.Symbol, h: sp.Symbol) -> tuple:
    """The symbol standing for ``x(t - h)`` and the ``Law.delays`` entry that declares it.

    >>> v, h = sp.symbols("v h", real=True)
    >>> delayed(v, h)
    (v_delayed, (v_delayed, v, h))
    """
    y = sp.Symbol(f"{x.name}_delayed", real=True)
    return y, (y, x, h)
