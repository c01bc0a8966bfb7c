"""Plants, control laws and the closed loop that substitution makes of them.

A :class:`Plant` is ``x' = f(x, u, d)`` with named states, one input ``u`` and one disturbance
``d``. A :class:`Law` gives ``u`` as an expression of the states, of their rates (the symbol
``rate(v)``, printed ``v_dot``) and of integrals of them (each a new state). :func:`close_loop`
substitutes the law into the plant, adds the integrator states, and solves an algebraic loop
(a law that uses ``v'`` on a plant whose ``v'`` depends on ``u``) for the rates, recording each
move as a :class:`Step` and the condition under which the loop can be solved.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import sympy as sp

from .errors import DerivationError, ModelError

#: Time, shared by every model.
t = sp.Symbol("t", real=True)


@dataclass(frozen=True)
class Step:
    """One step of a proof: a sentence and, optionally, the expression it produced."""

    text: str
    expr: sp.Basic | None = None


def rate(x: sp.Symbol) -> sp.Symbol:
    """The symbol that stands for ``x'`` in a law or an equation, named ``x_dot``.

    >>> rate(sp.Symbol("v"))
    v_dot
    """
    return sp.Symbol(f"{x.name}_dot", real=True)


def _check_declared(what: str, exprs, declared: set) -> None:
    undeclared = set().union(*(sp.sympify(e).free_symbols for e in exprs)) - declared - {t}
    if undeclared:
        names = ", ".join(sorted(s.name for s in undeclared))
        raise ModelError(f"{what} uses undeclared symbol(s) {names}; declare them as states or parameters")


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
    """

    states: tuple
    rhs: tuple
    input: sp.Symbol
    disturbance: sp.Symbol
    parameters: tuple = ()
    name: str = "plant"

    def __post_init__(self):
        if len(self.states) != len(self.rhs):
            raise ModelError(f"{self.name}: {len(self.states)} states but {len(self.rhs)} right-hand sides")
        declared = set(self.states) | {self.input, self.disturbance} | set(self.parameters)
        _check_declared(self.name, self.rhs, declared)

    def substitute(self, values: Mapping[sp.Symbol, sp.Expr]) -> "Plant":
        """The plant with some parameters replaced (``m = 1``); they leave ``parameters``."""
        rhs = tuple(sp.sympify(f).subs(values) for f in self.rhs)
        params = tuple(p for p in self.parameters if p not in values)
        extra = set().union(*(sp.sympify(v).free_symbols for v in values.values())) - set(params)
        extra -= set(self.states) | {self.input, self.disturbance, t}
        return Plant(self.states, rhs, self.input, self.disturbance, params + tuple(sorted(extra, key=str)), self.name)

    def equations(self) -> tuple:
        return tuple(sp.Eq(rate(x), f) for x, f in zip(self.states, self.rhs))

    @classmethod
    def from_transfer_function(cls, G, **options) -> "Plant":
        """The plant ``Y = G (U + D)`` of a ``sympy.physics.control`` or python-control transfer
        function, or a SymPy expression in ``s``; see :func:`controlproofs.bridge.plant_from_transfer_function`."""
        from .bridge import plant_from_transfer_function

        return plant_from_transfer_function(G, **options)

    @classmethod
    def from_state_space(cls, A, B=None, C=None, D=None, **options) -> "Plant":
        """The plant ``x' = A x + B (u + d)``; see :func:`controlproofs.bridge.plant_from_state_space`."""
        from .bridge import plant_from_state_space

        return plant_from_state_space(A, B, C, D, **options)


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
    """

    control: sp.Expr
    parameters: tuple = ()
    integrals: tuple = ()
    name: str = "control law"
    delays: tuple = ()


@dataclass(frozen=True)
class ClosedLoop:
    """The closed loop ``x' = F(x, d)`` made by :func:`close_loop`.

    ``control`` is ``u`` along the loop, in the states and ``d``. ``solvable`` is the condition on
    the parameters under which the algebraic loop (if any) has a solution; ``True`` when there was
    none. ``steps`` are the moves that built it. ``plant`` and ``law`` are kept so that a numeric
    check can evaluate the loop without the symbolic solution.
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

    def __post_init__(self):
        declared = set(self.states) | {self.disturbance} | set(self.parameters) | {y for y, _, _ in self.delays}
        _check_declared(self.name, self.rhs + (self.control,), declared)

    def rate(self, x: sp.Symbol) -> sp.Expr:
        """The right-hand side of ``x'``."""
        try:
            return self.rhs[self.states.index(x)]
        except ValueError:
            raise ModelError(f"{x} is not a state of {self.name}; states are {self.states}") from None

    def equations(self) -> tuple:
        return tuple(sp.Eq(rate(x), f) for x, f in zip(self.states, self.rhs))

    def transfer_function(self, output=None):
        """The ``sympy.physics.control.TransferFunction`` from the disturbance to ``output`` (a linear loop)."""
        from .bridge import transfer_function

        return transfer_function(self, output)

    def state_space(self, output=None):
        """The SymPy ``StateSpace`` of a linear loop (input the disturbance)."""
        from .bridge import state_space

        return state_space(self, output)

    def to_control(self, params):
        """A python-control ``StateSpace`` (linear) or ``nlsys`` (nonlinear, switching) at ``params``."""
        from .bridge import to_control

        return to_control(self, params)

    def replace(self, state: sp.Symbol, rhs: sp.Expr) -> "ClosedLoop":
        """The same loop with the right-hand side of one state replaced (to test a candidate)."""
        new = tuple(rhs if x == state else f for x, f in zip(self.states, self.rhs))
        return ClosedLoop(self.states, new, self.disturbance, self.parameters, self.control,
                          self.plant, self.law, self.solvable, self.steps, self.name, self.delays)


def delayed(x: sp.Symbol, h: sp.Symbol) -> tuple:
    """The symbol standing for ``x(t - h)`` and the ``Law.delays`` entry that declares it.

    >>> v, h = sp.symbols("v h", real=True)
    >>> delayed(v, h)
    (v_delayed, (v_delayed, v, h))
    """
    y = sp.Symbol(f"{x.name}_delayed", real=True)
    return y, (y, x, h)


def _solvability(det: sp.Expr, parameters) -> sp.Basic:
    """``det != 0``, written as ``p != value`` when ``det`` is linear in one parameter."""
    det = sp.factor(det)
    free = [p for p in parameters if det.has(p)]
    if len(free) == 1 and sp.degree(det, free[0]) == 1:
        (root,) = sp.solve(det, free[0])
        return sp.Ne(free[0], root)
    return sp.Ne(det, 0)


def close_loop(plant: Plant, law: Law, name: str | None = None) -> ClosedLoop:
    """Substitute ``law`` into ``plant``; add integrator states; solve an algebraic loop.

    Returns
    -------
    ClosedLoop
        With the steps taken and, where the law used a rate, the condition ``solvable``.

    Raises
    ------
    ModelError
        When the law uses a symbol that is neither a state, a rate, an integral nor a parameter.
    DerivationError
        When the algebraic loop is not linear in the rates or has no solution.

    Examples
    --------
    >>> v, d, u, k_p, k_d = sp.symbols("v d u k_p k_d", real=True)
    >>> loop = close_loop(Plant((v,), (u + d,), u, d), Law(-k_p*v - k_d*rate(v), (k_p, k_d)))
    >>> loop.rate(v)
    (d - k_p*v)/(k_d + 1)
    >>> loop.solvable
    Ne(k_d, -1)
    """
    if not isinstance(plant, Plant):
        raise ModelError(f"close_loop takes a Plant, not {type(plant).__module__}.{type(plant).__name__}: make one "
                         "with Plant.from_transfer_function(G) (a sympy.physics.control or python-control transfer "
                         "function, or an expression in s) or Plant.from_state_space(A, B)")
    if not isinstance(law, Law):
        raise ModelError(f"close_loop takes a Law as its second argument, not {type(law).__name__}")
    integral_states = tuple(z for z, _ in law.integrals)
    states = tuple(plant.states) + integral_states
    rates = {rate(x): x for x in states}
    declared = set(states) | set(rates) | set(law.parameters) | set(plant.parameters) | {plant.disturbance}
    declared |= {y for y, _, _ in law.delays}
    _check_declared(law.name, (law.control,) + tuple(e for _, e in law.integrals), declared)

    steps = [Step(f"The {plant.name}:", eq) for eq in plant.equations()]
    steps.append(Step(f"The {law.name}:", sp.Eq(plant.input, law.control)))
    for z, e in law.integrals:
        steps.append(Step(f"The integral {z} becomes a state:", sp.Eq(rate(z), e)))
    for y, x, h in law.delays:
        steps.append(Step(f"{y} is {x} delayed by {h}:", sp.Eq(y, sp.Function(x.name)(t - h))))

    rhs = [sp.sympify(f).subs(plant.input, law.control) for f in plant.rhs] + [e for _, e in law.integrals]
    equations = [sp.Eq(rate(x), f) for x, f in zip(states, rhs)]
    steps.append(Step("Substitute the law into the plant:", equations[0] if len(states) == 1 else sp.Matrix(
        [eq.rhs for eq in equations])))

    unknown = [rate(x) for x in states if any(f.has(rate(x)) for f in rhs)]
    solvable = sp.true
    if unknown:
        names = ", ".join(map(str, unknown))
        rows = [states.index(rates[r]) for r in unknown]
        residual = sp.Matrix([rate(states[i]) - rhs[i] for i in rows])
        jac = residual.jacobian(unknown)
        if any(entry.has(*unknown) for entry in jac):
            raise DerivationError(f"the algebraic loop in {names} is not linear in the rates")
        det = sp.factor(jac.det())
        if det == 0:
            raise DerivationError(f"the algebraic loop in {names} has no unique solution")
        solvable = _solvability(det, tuple(law.parameters) + tuple(plant.parameters))
        steps.append(Step(f"The law uses {names}, which then stands on both sides: an algebraic loop. "
                          "Collect ('absorb') the rate terms on the left; their coefficient is", det))
        steps.append(Step("so the loop can be solved exactly when", solvable))
        (solved,) = sp.solve(list(residual), unknown, dict=True)
        solved = {r: sp.factor_terms(sp.cancel(e)) for r, e in solved.items()}
        rhs = [solved.get(rate(x), sp.sympify(f).subs(solved)) for x, f in zip(states, rhs)]
        for r in unknown:
            steps.append(Step(f"Solve for {r}:", sp.Eq(r, solved[r])))
    control = law.control.subs({rate(x): f for x, f in zip(states, rhs)})
    parameters = tuple(dict.fromkeys(tuple(plant.parameters) + tuple(law.parameters)))
    used = set().union(*(sp.sympify(f).free_symbols for f in rhs + [control])) | {h for _, _, h in law.delays}
    delayed_symbols = {y for y, _, _ in law.delays}
    parameters = tuple(p for p in parameters if p in used) + tuple(
        sorted(used - set(parameters) - set(states) - delayed_symbols - {plant.disturbance, t}, key=str))
    return ClosedLoop(tuple(states), tuple(rhs), plant.disturbance, parameters, control, plant, law,
                      solvable, tuple(steps), name or f"{plant.name} under the {law.name}", tuple(law.delays))
