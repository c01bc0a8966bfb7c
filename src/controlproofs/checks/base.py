"""The contract of a numeric check, and helpers shared by the checks.

A check is a small strategy object. :meth:`NumericCheck.run` takes the closed loop, the
candidate expression (a claim's statement or a user's answer) and the admissible parameter
draws, and returns one :class:`Measurement` per draw: the error (relative unless said
otherwise) and a sentence that says what was measured. The check passes when every error is at
most ``tolerance``. A subclass must:

1. measure from trajectories or numeric Jacobians only, never from the symbolic derivation;
2. make a false candidate fail (a wrong factor, sign or condition gives an error above
   ``tolerance``), which the tests show for every claim;
3. say in its docstring what it integrates, with which method and tolerance.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
import sympy as sp

from ..errors import ModelError, SimulationError
from ..model import ClosedLoop
from ..simulation import compile_expression, loop_jacobian

#: Transients are integrated for SETTLE / (slowest decay rate): exp(-20) ~ 2e-9 of them is left.
SETTLE = 20.0


@dataclass(frozen=True)
class Measurement:
    """What a check's ``measure`` returns for one draw: the ``error`` (relative unless the check
    says otherwise; ``inf`` when nothing could be measured) and ``detail``, a sentence saying what
    was measured. ``params`` is the point measured when it is not the draw itself (a check that
    moved the draw onto a boundary), as ``(name, value)`` pairs; ``skipped`` marks a draw that lies
    outside the check's hypothesis (a sufficient condition that does not hold there).

    >>> Measurement(0.002, "settles at t = 1.96, candidate 1.956").error <= 0.01
    True
    """

    error: float
    detail: str
    params: tuple = ()
    skipped: bool = False


class NumericCheck:
    """Base class. Subclasses set ``tolerance`` and implement ``measure``.

    ``draw_factor`` multiplies the number of parameter draws (conditions need many samples).

    Examples
    --------
    Every numeric check is one: ``measure`` takes the loop, a candidate and one draw:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> issubclass(cp.FinalValue, cp.NumericCheck)
    True
    >>> cp.FinalValue(sp.Symbol("v", real=True)).tolerance
    1e-06
    """

    tolerance: float = 1e-6
    draw_factor: int = 1

    def run(self, loop: ClosedLoop, candidate: sp.Basic, draws: Sequence[dict], rngs) -> list:
        """One measurement per draw. A candidate that has no value at a draw, or a simulation that
        fails (a divergence, a stiff stall), is measured as an infinite error with its reason; any
        other exception is a fault of the check and is raised, never read as evidence."""
        out = []
        for params, rng in zip(draws, rngs):
            try:
                with np.errstate(all="ignore"):
                    out.append(self.measure(loop, candidate, params, rng))
            except (ModelError, SimulationError, ZeroDivisionError, OverflowError) as err:
                out.append(Measurement(math.inf, f"could not be measured: {err}"))
        if out and all(m.skipped for m in out):
            # a check that tested nothing must not pass
            out.append(Measurement(math.inf, f"every one of the {len(out)} draws was skipped: nothing was checked"))
        return out

    def measure(self, loop, candidate, params, rng) -> Measurement:  # pragma: no cover - abstract
        raise NotImplementedError

    #: What a yes-or-no check (tolerance 0: each draw agrees or not) compares the candidate with.
    witness = "the simulation"

    def describe(self, measurements) -> str:
        """The evidence of ``measurements`` in words: for a yes-or-no check, at how many draws the
        candidate and :attr:`witness` agree; '' when the error and the tolerance say it."""
        if self.tolerance:
            return ""
        counted = [m for m in measurements if not m.skipped]
        bad = sum(m.error > self.tolerance for m in counted)
        if bad:
            return f"disagrees with {self.witness} at {bad} of {len(counted)} draws"
        return f"agrees with {self.witness} at {len(counted)} of {len(counted)} draws"


def slowest_rate(loop, params) -> float:
    """The smallest non-zero ``|Re(eigenvalue)|`` of the numeric Jacobian (at least 1e-3)."""
    eig = np.linalg.eigvals(loop_jacobian(loop, params))
    rates = [abs(e.real) for e in eig if abs(e.real) > 1e-9]
    return max(min(rates), 1e-3) if rates else 1.0


def fastest_rate(loop, params) -> float:
    """The spectral radius of the numeric Jacobian (at least 1e-3)."""
    return max(max(abs(np.linalg.eigvals(loop_jacobian(loop, params)))), 1e-3)


def rel_error(measured: float, claimed: float) -> float:
    return abs(measured - claimed) / max(abs(measured), 1e-12)


def values_at(expr, values) -> dict:
    """``{symbol: value}`` for every free symbol of ``expr``, from ``values`` (by name).

    Raises
    ------
    ModelError
        When a symbol has no value there (an answer using a name the check cannot give a value).
    """
    expr = sp.sympify(expr)
    missing = sorted(s.name for s in expr.free_symbols if values.get(s.name) is None)
    if missing:
        raise ModelError(f"{expr} uses {', '.join(missing)}, which {'has' if len(missing) == 1 else 'have'} no "
                         "value here")
    return {s: values[s.name] for s in expr.free_symbols}


def candidate_value(expr, params) -> complex:
    """A candidate constant evaluated at a parameter draw (by name).

    Raises
    ------
    ModelError
        When the candidate has no finite value there (an unknown symbol, a pole).
    """
    from ..magnitude import evaluable

    expr = sp.sympify(expr)
    if all(s.name in params for s in expr.free_symbols) and not evaluable(expr, params):
        raise ModelError(f"{expr} has no value that can be computed at this draw (it is too large, or not finite)")
    fast = _fast_value(expr, tuple(sorted(s.name for s in expr.free_symbols)), params)
    if fast is not None:
        return fast
    value = sp.N(expr.xreplace({s: params[s.name] for s in expr.free_symbols if s.name in params}))
    if value.free_symbols:
        raise ModelError(f"{expr} has no value at this draw: {', '.join(map(str, value.free_symbols))} unknown")
    if value.has(sp.nan, sp.zoo, sp.oo, -sp.oo):
        raise ModelError(f"{expr} is not finite at this draw")
    return complex(value)


def _fast_value(expr: sp.Basic, names: tuple, params) -> complex | None:
    """``expr`` at ``params``, compiled once per expression and evaluated with mpmath at 20 and at
    40 digits: the value when the two agree, else None (a symbol without a value, a pole, a
    cancellation that 20 digits cannot carry), and the exact evaluation decides."""
    if any(n not in params for n in names):
        return None
    import mpmath

    try:
        fn = _compiled_value(expr, names)
        values = []
        for digits in (20, 40):
            with mpmath.workdps(digits):
                values.append(complex(fn(*[mpmath.mpf(float(params[n])) for n in names])))
    except (ArithmeticError, ValueError, TypeError, NameError, KeyError, AttributeError):
        return None
    low, high = values
    if not (np.isfinite(high.real) and np.isfinite(high.imag)) or abs(low - high) > 1e-15 * (1 + abs(high)):
        return None
    return high


@functools.lru_cache(maxsize=1024)
def _compiled_value(expr: sp.Basic, names: tuple):
    renamed = expr.xreplace({s: sp.Symbol(s.name) for s in expr.free_symbols})
    return sp.lambdify([sp.Symbol(n) for n in names], renamed, modules="mpmath")


@functools.lru_cache(maxsize=256)
def _boundary_roots(g: sp.Expr, x: sp.Symbol) -> tuple:
    """The solutions of ``g = 0`` for ``x``, in the other symbols (solved once per relational)."""
    try:
        return tuple(sp.solve(g, x))
    except (NotImplementedError, ValueError, TypeError):
        return ()


def boundary_draws(condition: sp.Basic, params: dict, limit: int = 4) -> list:
    """The draw moved onto the boundary of each relational of ``condition``: ``g = 0`` solved
    exactly for one parameter at a time, the others at the draw's values rounded to small rationals (real roots
    that keep the symbol's sign). Each entry is ``(draw, truth)``: the draw in floats, for the
    simulation, and the truth of ``condition`` there, decided exactly (in floats a point on a
    boundary falls on either side of it)."""
    from ..analysis.conditions import relational_atoms

    condition = sp.sympify(condition)
    # the draw rounded to nearby small rationals, so the exact arithmetic stays cheap
    exact = {s: sp.Rational(params[s.name]).limit_denominator(1000) for s in condition.free_symbols if s.name in params}
    out = []
    for rel in relational_atoms(condition):
        g = rel.lhs - rel.rhs
        for x in sorted(g.free_symbols, key=str):
            if x not in exact or any(o not in exact for o in g.free_symbols - {x}):
                continue
            for root in _boundary_roots(g, x):
                r = root.xreplace({o: v for o, v in exact.items() if o != x})
                value = complex(sp.N(r))
                if abs(value.imag) > 1e-12 or (x.is_positive and not value.real > 0):
                    continue
                truth = condition.xreplace({**exact, x: r})
                if truth not in (sp.true, sp.false):
                    continue
                moved = {**params, **{o.name: float(v) for o, v in exact.items()}, x.name: value.real}
                out.append((moved, bool(truth)))
                if len(out) >= limit:
                    return out
    return out
def condition_at(condition: sp.Basic, params: dict, extra: dict | None = None) -> bool | None:
    """The truth of a condition at a draw (and ``extra`` values, such as states), compiled.

    ``None`` when a symbol of the condition has no value.
    """
    condition = sp.sympify(condition)
    if condition in (sp.true, sp.false):
        return bool(condition)
    values = dict(params, **(extra or {}))
    names, compiled, _ = _compiled_condition(condition)
    if any(n not in values for n in names):
        return None
    return bool(compiled(*[values[n] for n in names]))


def near_boundary(condition: sp.Basic, values: dict, margin: float = 1e-9) -> bool:
    """Whether a point (by name) lies within ``margin`` (relative) of a boundary of ``condition``,
    where floating point cannot tell its side."""
    names, _, gaps = _compiled_condition(sp.sympify(condition))
    if any(n not in values for n in names):
        return True
    return any(abs(g) <= margin * (1.0 + abs(h)) for g, h in gaps(*[values[n] for n in names]))


@functools.lru_cache(maxsize=512)
def _compiled_condition(condition: sp.Basic):
    """The names, the compiled truth and the compiled ``(lhs - rhs, rhs)`` of each relational."""
    from ..analysis.conditions import relational_atoms

    names = tuple(sorted(s.name for s in condition.free_symbols))
    renaming = {s: sp.Symbol(s.name) for s in condition.free_symbols}
    renamed = condition.subs(renaming)
    symbols = [sp.Symbol(n) for n in names]
    truth = compile_expression(renamed, symbols, vectorized=True)
    pairs = sp.Tuple(*(sp.Tuple(r.lhs - r.rhs, r.rhs) for r in relational_atoms(renamed)))
    return names, truth, compile_expression(pairs, symbols)
