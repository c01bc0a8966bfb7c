"""Closing a loop: the law substituted into the plant, the integrators made states, the
algebraic loops solved, each move recorded as a :class:`~controlproofs.model.Step`, with the
condition under which the loop can be solved.
"""

from __future__ import annotations

import sympy as sp

from .errors import DerivationError, ModelError
from .model import ClosedLoop, Law, Plant, Step, _check_declared, _equation, rate, t
from .prose import maths


def _solvability(det: sp.Expr, parameters) -> sp.Basic:
    """``det != 0``, written as ``p != value`` when ``det`` is linear in one parameter; true where
    the parameter's assumptions keep ``det`` from 0 (``1 + k_p`` of a positive ``k_p``)."""
    det = sp.factor(det)
    free = [p for p in parameters if det.has(p)]
    if len(free) == 1 and sp.degree(det, free[0]) == 1:
        roots = sp.solve(det, free[0])  # none where the root is outside what the parameter may be
        if len(roots) == 1:
            return sp.Ne(free[0], roots[0])
    return sp.Ne(det, 0)


#: Seconds closing one loop may take (solving its algebraic loops).
LOOP_SECONDS = 60.0


def close_loop(plant: Plant, law: Law, name: str | None = None) -> ClosedLoop:
    """Substitute ``law`` into ``plant``; add integrator states; solve the algebraic loops.

    A law on an output ``y = h(x, u, d)`` uses ``h``; where ``h`` depends on ``u`` (a direct
    feedthrough, ``D != 0``) the law is an equation in ``u``, solved with its condition. A law on
    a rate uses the plant's equation for it, solved as the lecture's PD ``v'`` loop is. A loop
    that has to be solved so is closed under :data:`LOOP_SECONDS` and a memory limit
    (:func:`~controlproofs.limits.run_bounded`); one that substitution alone closes, in this
    process under the time limit (its work grows with the size of the plant and the law, no more,
    and a child costs more than the work: 10 to 25 ms to fork, the more the larger this process).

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
    from .forks import SYMBOLIC_IMPORTS
    from .limits import run_bounded, time_limit

    what = f"closing the loop of the {plant.name} under the {law.name}"
    if _substitution_alone(plant, law):
        with time_limit(LOOP_SECONDS, what):
            return _close(plant, law, name)
    return run_bounded(_close, plant, law, name, seconds=LOOP_SECONDS, what=what, imports=SYMBOLIC_IMPORTS)


def _substitution_alone(plant: Plant, law: Law) -> bool:
    """Whether substituting ``law`` into ``plant`` closes the loop, with nothing to solve: the
    law and its integrals use neither the input, nor a rate (of a state, of an output, or a name
    that reads as one), nor an output that depends on the input, and the plant's equations have
    no rate in them. Else the closing may have an algebraic loop to solve (see :func:`close_loop`)."""
    exprs = [sp.sympify(law.control)] + [sp.sympify(e) for _, e in law.integrals]
    used = set().union(*(e.free_symbols for e in exprs))
    outputs = {y: sp.sympify(h) for y, h in plant.outputs if y not in plant.states}
    if plant.input in used or any(s.name.endswith("_dot") for s in used):
        return False
    if any(y in used and h.has(plant.input) for y, h in outputs.items()):
        return False
    return not any(s.name.endswith("_dot") for f in plant.rhs for s in sp.sympify(f).free_symbols)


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

    steps = list(plant.steps) + [Step(f"The {plant.name}:", _system(plant.states, plant.rhs))]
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
    steps.append(Step("Substitute the law into the plant:", _system(states, [eq.rhs for eq in equations])))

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
        steps.append(Step("The loop can be solved exactly when", condition))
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
    closed = _system(states, rhs)
    if steps[-1].expr != closed:  # the loop as it is simulated, shown once, after the steps that made it
        steps.append(Step("The closed loop:", closed))
    parameters = tuple(dict.fromkeys(tuple(plant.parameters) + tuple(law.parameters) + tuple(law.inputs)))
    used = set().union(*(sp.sympify(f).free_symbols for f in rhs + [control] + [h for _, h in outputs]))
    used |= {h for _, _, h in law.delays}
    delayed_symbols = {y for y, _, _ in law.delays}
    parameters = tuple(p for p in parameters if p in used) + tuple(
        sorted(used - set(parameters) - set(states) - delayed_symbols - {plant.disturbance, t}, key=str))
    return ClosedLoop(tuple(states), tuple(rhs), plant.disturbance, parameters, control, plant, law,
                      solvable, tuple(steps), name or f"{plant.name} under the {law.name}", tuple(law.delays),
                      outputs, tuple(law.inputs), reference_rates=reference_rates)


def _system(states, rhs):
    """The state equations as a step shows them, their left-hand sides included: ``x' = f`` for
    one state, the column of rates equal to the column of right-hand sides for several."""
    if len(states) == 1:
        return _equation(rate(states[0]), rhs[0])
    return _equation(sp.Matrix([rate(x) for x in states]), sp.Matrix(list(rhs)))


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
    steps.append(Step("The loop can be solved exactly when", condition))
    solved = sp.factor_terms(sp.cancel(control.subs(u, 0) / coefficient))
    steps.append(Step(f"Solve for {maths(u)}:", _equation(u, solved)))
    return solved, condition
