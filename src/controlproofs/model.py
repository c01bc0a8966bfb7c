"""Plants, control laws and the closed loop that substitution makes of them.

A :class:`Plant` is ``x' = f(x, u, d)`` with named states, one input ``u``, one disturbance
``d`` and named outputs ``y = h(x, u, d)`` (a state space's ``C x + D u``). A :class:`Law` gives
``u`` as an expression of the states, the outputs, their rates (the symbol ``rate(v)``, printed
``v_dot``), integrals of them (each a new state) and reference inputs. :func:`close_loop`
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

from .errors import DerivationError, ModelError
from .prose import maths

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


def _solvability(det: sp.Expr, parameters) -> sp.Basic:
    """``det != 0``, written as ``p != value`` when ``det`` is linear in one parameter."""
    det = sp.factor(det)
    free = [p for p in parameters if det.has(p)]
    if len(free) == 1 and sp.degree(det, free[0]) == 1:
        (root,) = sp.solve(det, free[0])
        return sp.Ne(free[0], root)
    return sp.Ne(det, 0)


#: Seconds closing one loop may take (solving its algebraic loops).
LOOP_SECONDS = 60.0


def close_loop(plant: Plant, law: Law, name: str | None = None) -> ClosedLoop:
    """Substitute ``law`` into ``plant``; add integrator states; solve the algebraic loops.

    A law on an output ``y = h(x, u, d)`` uses ``h``; where ``h`` depends on ``u`` (a direct
    feedthrough, ``D != 0``) the law is an equation in ``u``, solved with its condition. A law on
    a rate uses the plant's equation for it, solved as the lecture's PD ``v'`` loop is. The work
    runs under :data:`LOOP_SECONDS` and a memory limit (:func:`~controlproofs.limits.run_bounded`).

    Returns
    -------
    ClosedLoop
        With the steps taken and, where a loop had to be solved, the condition ``solvable``.

    Raises
    ------
    ModelError
        When the law uses a symbol that is neither a state, an output, a rate, an integral, a
        reference nor a parameter.
    DerivationError
        When an algebraic loop is not linear or has no solution, or the law needs the rate of an
        output that depends on ``u`` directly (it would need ``u'``).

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
    from .limits import run_bounded

    return run_bounded(_close, plant, law, name, seconds=LOOP_SECONDS,
                       what=f"closing the loop of the {plant.name} under the {law.name}")


def _check_names(plant: Plant, law: Law) -> None:
    """Every name has one use: a reference, a state, a gain or the time named like another signal
    of the loop would be merged with it by substitution (``reference='d'`` with the disturbance,
    ``integral='y'`` with the output, a gain ``y``, a parameter ``t``, a plant's parameter ``r`` with
    a reference ``r``), so each such clash is refused, naming both uses. A parameter the plant
    and the law share (a feed-forward of the plant's ``b``) is one parameter, used twice."""
    uses: dict = {}

    def add(symbol, role, shareable=False):
        name = str(symbol)
        if name == "t":
            raise ModelError(f"{role} is named t, which is the time; give it another name")
        if name in uses:
            other, other_symbol, other_shareable = uses[name]
            if shareable and other_shareable and other_symbol == symbol:
                return
            raise ModelError(f"the name {name!r} has two uses in the loop of the {plant.name} under the {law.name}: "
                             f"{other} and {role}; give one of them another name")
        uses[name] = (role, symbol, shareable)

    for x in plant.states:
        add(x, f"a state of the {plant.name}")
    add(plant.input, f"the input of the {plant.name}")
    add(plant.disturbance, f"the disturbance of the {plant.name}")
    for y, _ in plant.outputs:
        if y not in plant.states:
            add(y, f"an output of the {plant.name}")
    for p in plant.parameters:
        add(p, f"a parameter of the {plant.name}", shareable=True)
    for z, _ in law.integrals:
        add(z, f"a state of the {law.name}")
    for r in law.inputs:
        add(r, f"a reference of the {law.name}")
    for k in law.parameters:
        add(k, f"a gain of the {law.name}", shareable=True)


def _close(plant: Plant, law: Law, name: str | None) -> ClosedLoop:
    _check_names(plant, law)
    integral_states = tuple(z for z, _ in law.integrals)
    states = tuple(plant.states) + integral_states
    rates = {rate(x): x for x in states}
    measured = {y: sp.sympify(h) for y, h in plant.outputs if y not in plant.states}
    declared = set(states) | set(rates) | set(law.parameters) | set(plant.parameters) | {plant.disturbance}
    declared |= {y for y, _, _ in law.delays} | set(law.inputs) | set(measured) | {rate(y) for y in measured}
    constant = {rate(p): 0 for p in tuple(law.inputs) + tuple(law.parameters) + tuple(plant.parameters)}
    _check_declared(law.name, (law.control,) + tuple(e for _, e in law.integrals), declared | set(constant))

    steps = list(plant.steps) + [Step(f"The {plant.name}:", eq) for eq in plant.equations()]
    steps.append(Step(f"The {law.name}:", _equation(plant.input, law.control)))
    steps += list(law.steps)
    for z, e in law.integrals:
        steps.append(Step(f"The integral {maths(z)} becomes a state:", _equation(rate(z), e)))
    for y, x, h in law.delays:
        steps.append(Step(f"{maths(y)} is {maths(x)} delayed by {maths(h)}:", _equation(y, sp.Function(x.name)(t - h))))

    control, integrals = sp.sympify(law.control), [sp.sympify(e) for _, e in law.integrals]
    held = [r for r in constant if control.has(r) or any(e.has(r) for e in integrals)]
    # a reference's rate stays a signal of its own through the closing (its transfer function from
    # r has the term s r'), and is 0 in the loop that is simulated (a constant reference)
    kept = {rate(r): 0 for r in law.inputs if rate(r) in held}
    if held:
        said = ", ".join(f"${r.name[:-4]}' = 0$" for r in held)
        steps.append(Step(f"A reference or a parameter is constant in the loop: {said}."))
        parameters_only = {r: v for r, v in constant.items() if r not in kept}
        control, integrals = control.xreplace(parameters_only), [e.xreplace(parameters_only) for e in integrals]
    control, integrals = _use_outputs(plant, measured, control, integrals, steps)
    solvable = sp.true
    if control.has(plant.input):
        control, solvable = _solve_feedthrough(plant, law, control, steps)

    rhs = [sp.sympify(f).subs(plant.input, control) for f in plant.rhs + tuple(integrals)]
    equations = [_equation(rate(x), f) for x, f in zip(states, rhs)]
    steps.append(Step("Substitute the law into the plant:", equations[0] if len(states) == 1 else sp.Matrix(
        [eq.rhs for eq in equations])))

    unknown = [rate(x) for x in states if any(f.has(rate(x)) for f in rhs)]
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
        condition = _solvability(det, tuple(law.parameters) + tuple(plant.parameters))
        solvable = sp.And(solvable, condition)
        said = " and ".join(maths(r) for r in unknown)
        steps.append(Step(f"The law uses {said}, which then stands on both sides: an algebraic loop. "
                          "Collect (absorb) the rate terms on the left; their coefficient is", det))
        steps.append(Step("so the loop can be solved exactly when", condition))
        (solved,) = sp.solve(list(residual), unknown, dict=True)
        solved = {r: sp.factor_terms(sp.cancel(e)) for r, e in solved.items()}
        rhs = [solved.get(rate(x), sp.sympify(f).subs(solved)) for x, f in zip(states, rhs)]
        for r in unknown:
            steps.append(Step(f"Solve for {maths(r)}:", _equation(r, solved[r])))
    control = control.subs({rate(x): f for x, f in zip(states, rhs)})
    outputs = tuple((y, y if y in plant.states else sp.sympify(h).subs(plant.input, control))
                    for y, h in plant.outputs)
    reference_rates = ()
    if kept:
        reference_rates = (tuple((r, rate(r)) for r in law.inputs if rate(r) in kept), tuple(rhs), control, outputs)
        rhs = [sp.sympify(f).xreplace(kept) for f in rhs]
        control = sp.sympify(control).xreplace(kept)
        outputs = tuple((y, sp.sympify(h).xreplace(kept)) for y, h in outputs)
    parameters = tuple(dict.fromkeys(tuple(plant.parameters) + tuple(law.parameters) + tuple(law.inputs)))
    used = set().union(*(sp.sympify(f).free_symbols for f in rhs + [control] + [h for _, h in outputs]))
    used |= {h for _, _, h in law.delays}
    delayed_symbols = {y for y, _, _ in law.delays}
    parameters = tuple(p for p in parameters if p in used) + tuple(
        sorted(used - set(parameters) - set(states) - delayed_symbols - {plant.disturbance, t}, key=str))
    return ClosedLoop(tuple(states), tuple(rhs), plant.disturbance, parameters, control, plant, law,
                      solvable, tuple(steps), name or f"{plant.name} under the {law.name}", tuple(law.delays),
                      outputs, tuple(law.inputs), reference_rates=reference_rates)


def _use_outputs(plant: Plant, measured: dict, control, integrals: list, steps: list) -> tuple:
    """The law and its integrals with each output it uses replaced by the output's expression,
    and each output's rate by ``dh/dx x'`` (a rate of ``u`` or ``d`` is not available)."""
    used = [y for y in measured if control.has(y, rate(y)) or any(e.has(y, rate(y)) for e in integrals)]
    if not used:
        return control, integrals
    replace = {}
    for y in used:
        h = measured[y]
        steps.append(Step(f"The law uses the output {maths(y)}:", _equation(y, h)))
        if control.has(rate(y)) or any(e.has(rate(y)) for e in integrals):
            direct = [w for w in (plant.input, plant.disturbance) if h.has(w)]
            if direct:
                raise DerivationError(
                    f"the law uses {rate(y)}, but the output {y} = {h} depends on {', '.join(map(str, direct))} "
                    f"directly, so its rate needs {', '.join(str(rate(w)) for w in direct)}, which no state gives; "
                    "filter the derivative (k_d s/(1 + s/N)) or use a state's rate")
            replace[rate(y)] = sum(sp.diff(h, x) * rate(x) for x in plant.states)
            steps.append(Step("Its rate, from the states' rates:", _equation(rate(y), replace[rate(y)])))
        replace[y] = h
    control = sp.sympify(control).xreplace(replace)
    integrals = [sp.sympify(e).xreplace(replace) for e in integrals]
    return control, integrals


def _solve_feedthrough(plant: Plant, law: Law, control, steps: list) -> tuple:
    """``u = c(x, u)`` solved for ``u`` (the law on an output with a direct feedthrough), with its condition."""
    u = plant.input
    slope = sp.diff(control, u)
    if slope.has(u):
        raise DerivationError(f"the law {u} = {control} is not linear in {u}: the loop cannot be solved for {u}")
    coefficient = sp.factor(1 - slope)
    if coefficient == 0:
        raise DerivationError(f"the law {u} = {control} leaves {u} undetermined (its coefficient is 0)")
    condition = _solvability(coefficient, tuple(law.parameters) + tuple(plant.parameters))
    steps.append(Step(f"The output depends on {maths(u)} directly (a feedthrough), so {maths(u)} stands on both sides: "
                      f"an algebraic loop. Collect the {maths(u)} terms on the left; their coefficient is", coefficient))
    steps.append(Step("so the loop can be solved exactly when", condition))
    solved = sp.factor_terms(sp.cancel(control.subs(u, 0) / coefficient))
    steps.append(Step(f"Solve for {maths(u)}:", _equation(u, solved)))
    return solved, condition
