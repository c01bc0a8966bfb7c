"""An operating point: the equilibrium a loop's linear analyses are taken about.

A textbook linearises a plant about where it runs (a car at its cruising speed, a pendulum
upright), not about the origin. :func:`operating_point` takes the states (and the disturbance)
that are given there, solves the equilibrium equations for the others, checks that every rate
vanishes, and returns the same loop, in the user's own variables, with that point recorded: the
characteristic polynomial, the eigenvalues and every numeric Jacobian are then taken about it.
The steps say what was given, what was solved for and which input holds the point
(Khalil, *Nonlinear Systems*, sec. 4.3: the linearisation about an equilibrium).
"""

from __future__ import annotations

import dataclasses
from typing import Mapping

import sympy as sp

from ..errors import DerivationError, InputError
from ..model import ClosedLoop, Step
from ..prose import maths

#: Seconds solving for an operating point may take.
OPERATING_SECONDS = 30.0


def _value(value, what: str) -> sp.Expr:
    if isinstance(value, bool):
        raise InputError(f"{what}: a number or an expression, not {value!r}")
    if isinstance(value, float):
        return sp.Rational(repr(value))
    if isinstance(value, (int, sp.Expr)):
        return sp.sympify(value)
    raise InputError(f"{what}: a number or a SymPy expression, not {type(value).__name__} (text is read with "
                     "cp.parse_expression first)")


def _symbol(loop: ClosedLoop, key) -> sp.Symbol:
    name = key.name if isinstance(key, sp.Symbol) else key
    for x in tuple(loop.states) + (loop.disturbance,):
        if x.name == name:
            return x
    raise InputError(f"{name!r} is neither a state nor the disturbance of {loop.name}; its states are "
                     f"{', '.join(x.name for x in loop.states)}")


def _solve(equations, unknowns, what):
    from .saturation import equilibrium_cases

    return equilibrium_cases(equations, unknowns, what)


def operating_point(loop: ClosedLoop, at: Mapping) -> ClosedLoop:
    """``loop`` with its analyses taken about the equilibrium where the states in ``at`` (by
    symbol or name, with the disturbance if it is not 0 there) have the values given and the
    others are solved for.

    Raises
    ------
    InputError
        For a name that is not a state or the disturbance, or a value that is not a number or an
        expression.
    DerivationError
        When the point is no equilibrium, the equations have no solution or several (give more
        states), or solving takes longer than :data:`OPERATING_SECONDS`.

    Examples
    --------
    A car's speed ``v' = (u - c v**2)/m`` under PI about its cruising speed ``v = v_r``:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> v, z, u, d, v_r = sp.symbols("v z u d v_r", real=True)
    >>> m, c, k_p, k_i = sp.symbols("m c k_p k_i", positive=True)
    >>> car = cp.Plant((v,), ((u - c * v**2 + d) / m,), u, d, (m, c), name="car")
    >>> loop = cp.close_loop(car, cp.Law(k_p * (v_r - v) + k_i * z, (k_p, k_i), ((z, v_r - v),), inputs=(v_r,)))
    >>> cruising = cp.operating_point(loop, {v: v_r})
    >>> cruising.point()[z]
    c*v_r**2/k_i
    >>> cp.derive_characteristic_polynomial(cruising)["char_poly"]
    k_i + m*s**2 + s*(2*c*v_r + k_p)
    """
    from ..limits import LimitError, run_bounded

    if not isinstance(loop, ClosedLoop):
        raise InputError(f"operating_point takes a ClosedLoop (close_loop(...)), not {type(loop).__name__}")
    if not isinstance(at, Mapping) or not at:
        raise InputError("operating_point: give the states that are known there, as {state: value}")
    given = {}
    for key, value in at.items():
        x = _symbol(loop, key)
        given[x] = _value(value, f"the value of {x.name} at the operating point")
    given.setdefault(loop.disturbance, sp.Integer(0))
    unknown = [x for x in loop.states if x not in given]
    equations = [sp.sympify(f).xreplace(given) for f in loop.rhs]
    what = f"solving for the operating point of {loop.name}"
    try:
        cases = run_bounded(_solve, equations, unknown, what, seconds=OPERATING_SECONDS, what=what)
    except LimitError as err:
        raise DerivationError(str(err)) from None
    if not cases:
        unknowns = f"no value of {', '.join(x.name for x in unknown)}" if unknown else "not every rate is zero there"
        raise DerivationError(f"{_shown(given)} is no equilibrium of {loop.name}: {unknowns}"
                              + (" makes every rate zero" if unknown else ""))
    if len(cases) != 1:
        found = "; ".join(_shown(s) + (f" where {maths(r)}" if r is not sp.true else "") for s, r, _ in cases)
        raise DerivationError(f"{loop.name} has {len(cases)} equilibria with {_shown(given)} ({found}): give "
                              "the states that tell them apart")
    solved, region, active = cases[0]
    point = {**given, **solved}
    held = sp.simplify(sp.sympify(loop.control).xreplace(point))
    steps = [Step(f"Analyse about the operating point {_shown({x: v for x, v in given.items() if x != loop.disturbance})}"
                  f", with {maths(sp.Eq(loop.disturbance, given[loop.disturbance]))}.")]
    if solved:
        steps.append(Step("Every rate vanishes there when", sp.Tuple(*[sp.Eq(x, v) for x, v in solved.items()])
                          if len(solved) > 1 else sp.Eq(*next(iter(solved.items())))))
    if region is not sp.true:
        steps.append(Step(f"It is an equilibrium where the active branch of the saturation holds: {maths(region)}."))
    steps.append(Step("The input that holds it is", sp.Eq(loop.plant.input, held)))
    operating = tuple((x, point[x]) for x in tuple(loop.states) + (loop.disturbance,))
    operating += tuple(_active_branches(loop.rhs, given, active).items())
    return dataclasses.replace(loop, operating=operating, steps=tuple(loop.steps) + tuple(steps))


def _active_branches(rhs, given, active) -> dict:
    """Each saturation of the loop's ``rhs`` with its argument that is active in the case chosen
    (``active`` is keyed by the saturations with the given values put in): a linearisation is of
    that branch."""
    from .saturation import _clips

    out = {}
    for clip in _clips(rhs):
        value = active.get(clip.xreplace(given))
        match = [a for a in clip.args if value is not None and sp.simplify(a.xreplace(given) - value) == 0]
        if match:
            out[clip] = match[0]
    return out


def _shown(values: Mapping) -> str:
    return ", ".join(maths(sp.Eq(x, v)) for x, v in values.items())
