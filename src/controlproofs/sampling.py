"""Admissible parameters: the draws a numeric check simulates at, the exact points a symbolic
decision tries, and the validation of fixed values.

A claim (anything with ``id``, ``parameters`` of ``(symbol, low, high)``, ``region`` and
``symbols``) is drawn from uniformly in each parameter's box, rejected outside its region; its
exact points are small rationals of the region. Each claim has its own generator, seeded by the
run's seed and its id, so its draws do not depend on which other claims run.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass
from typing import Mapping

import numpy as np
import sympy as sp

from .analysis.conditions import describe
from .checks.base import condition_at, near_boundary
from .draws import validate_run
from .errors import InputError
from .model import t

#: Magnitudes of a fixed parameter that the numeric checks support: beyond them time scales span
#: more than the integrators' tolerances can follow.
NUMERIC_RANGE = (1e-6, 1e6)
#: How close to the boundary of the admissible region a fixed value may lie (relative).
BOUNDARY_MARGIN = 1e-6


def _condition(claim, given: sp.Basic = sp.true) -> sp.Basic:
    return sp.And(claim.region, given)


def _admissible(claim, values: Mapping[str, float], given: sp.Basic = sp.true) -> bool:
    condition = _condition(claim, given)
    if condition is sp.true:
        return True
    holds = condition_at(condition, {p.name: values[p.name] for p in claim.parameters if p.name in values})
    return True if holds is None else holds


def validate_fixed(claim, fixed: Mapping[str, float], strict: bool = False) -> dict:
    """The fixed values that apply to ``claim``, each checked against its admissible range.

    Parameters
    ----------
    strict : bool
        Refuse a name that is not a parameter of ``claim`` (else it is ignored: ``check`` applies
        one ``--param`` to every selected claim that has it).

    Raises
    ------
    InputError
        When a value is not a finite number, breaks the symbol's assumptions, lies outside
        ``region`` or too close to its boundary, or outside :data:`NUMERIC_RANGE` in magnitude.
    """
    if not isinstance(fixed, Mapping):
        raise TypeError(f"fixed must be a mapping of parameter names to numbers, not {type(fixed).__name__}")
    names = {p.name: p for p in claim.parameters}
    out = {}
    for name, value in fixed.items():
        if name not in names:
            if strict:
                raise InputError(f"{claim.id} has no parameter {name!r} (parameters: {', '.join(names) or 'none'})")
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise InputError(f"--param {name}={value!r}: not a finite number")
        value = float(value)
        sym = names[name].symbol
        for assumption, test in (("positive", value > 0), ("nonnegative", value >= 0), ("negative", value < 0)):
            if getattr(sym, f"is_{assumption}") and not test:
                raise InputError(f"--param {name}={value:g} is outside the admissible range of {claim.id}: "
                                 f"{name} must be {assumption}")
        low, high = NUMERIC_RANGE
        if value != 0 and not low <= abs(value) <= high:
            raise InputError(f"--param {name}={value:g}: the numeric checks support magnitudes from {low:g} to "
                             f"{high:g} (time scales would span more than the integrators can follow)")
        out[name] = value
    atoms = claim.region.args if isinstance(claim.region, sp.And) else (claim.region,)
    for atom in atoms:
        if atom is sp.true or not {x.name for x in atom.free_symbols} <= set(out):
            continue
        point = {names[n].symbol: v for n, v in out.items()}
        given = ", ".join(f"{n}={out[n]:g}" for n in sorted(out) if names[n].symbol in atom.free_symbols)
        if not bool(atom.subs(point)):
            raise InputError(f"--param {given} is outside the admissible range of {claim.id}: needs {describe(atom)}")
        if isinstance(atom, (sp.StrictGreaterThan, sp.StrictLessThan, sp.Unequality)):
            gap = abs(float(atom.lhs.subs(point) - atom.rhs.subs(point)))
            scale = 1.0 + abs(float(atom.rhs.subs(point)))
            if gap < BOUNDARY_MARGIN * scale:
                raise InputError(f"--param {given} is within {BOUNDARY_MARGIN:g} of the boundary {describe(atom)} of "
                                 f"{claim.id}, where the loop is singular; the numeric checks cannot follow it there")
    return out


def claim_rng(claim, seed: int, *salt: str) -> np.random.Generator:
    """The claim's own generator: independent of which other claims run (``salt``: a quantity)."""
    return np.random.default_rng([seed, zlib.crc32(claim.id.encode()), *(zlib.crc32(x.encode()) for x in salt)])


def held_references(claim) -> dict:
    """The references of the claim's loop (``theta_d``, ``x_r``) that none of its quantities, their
    hypotheses or its region uses, with the value they are held at instead of being drawn: 0 (the
    loop about its set point), or the middle of a declared box that excludes 0. A stability or a
    characteristic-polynomial claim then needs no value for them, and its checks no noise from them."""
    refs = tuple(getattr(getattr(claim, "loop", None), "inputs", ()) or ())
    if not refs:
        return {}
    used = {x.name for x in getattr(claim.region, "free_symbols", ())}
    for q in getattr(claim, "quantities", ()):
        for part in (q.derived, q.claimed, q.given):
            used |= {x.name for x in getattr(sp.sympify(part), "free_symbols", ())}
    declared = {p.name: p for p in claim.parameters}
    held = {}
    for r in refs:
        if r.name in used:
            continue
        p = declared.get(r.name)
        held[r.name] = 0.0 if p is None or p.low <= 0 <= p.high else (p.low + p.high) / 2
    return held


def draw_parameters(claim, rng: np.random.Generator, count: int, fixed: Mapping[str, float] = (),
                    given: sp.Basic = sp.true) -> list:
    """``count`` admissible draws: uniform in each parameter's box, rejected outside the region
    (and outside ``given``); fixed parameters keep their value in every draw, and a reference no
    quantity uses is held (:func:`held_references`), not drawn."""
    fixed = {**held_references(claim), **dict(fixed)}
    draws = []
    for _ in range(count):
        for _attempt in range(1000):
            values = {p.name: fixed[p.name] if p.name in fixed else float(rng.uniform(p.low, p.high))
                      for p in claim.parameters}
            values.update({name: value for name, value in fixed.items() if name not in values})
            if _admissible(claim, values, given):
                draws.append(values)
                break
        else:
            shown = ", ".join(f"{k}={v:g}" for k, v in sorted(fixed.items())) or "no fixed parameter"
            raise InputError(f"{claim.id}: no admissible parameter draw with {shown}; relax --param")
    return draws


def _exact_point_ok(claim, point: Mapping, given: sp.Basic = sp.true) -> bool:
    """Whether an exact point respects every symbol's assumptions and the region."""
    for x, v in point.items():
        if (x.is_positive and not v > 0) or (x.is_nonnegative and not v >= 0) or (x.is_negative and not v < 0):
            return False
    condition = _condition(claim, given)
    if condition is sp.true:
        return True
    by_name = {x.name: float(v) for x, v in point.items() if getattr(v, "is_real", False)}
    if len(by_name) == len(point) and not near_boundary(condition, by_name):
        holds = condition_at(condition, by_name)  # far from every boundary, floats decide
        if holds is not None:
            return holds
    try:
        return bool(condition.subs(point))
    except (TypeError, ValueError):  # undecidable there: not a point to report
        return False


def _exact_points(claim, rng: np.random.Generator, count: int = 24, given: sp.Basic = sp.true) -> list:
    """Rational points of the admissible region, for symbolic counterexamples (``t >= 0``)."""
    by_name = {p.name: p for p in claim.parameters}
    symbols = [x for x in claim.symbols.values()]
    points = []
    for _ in range(count * 20):
        if len(points) == count:
            break
        point = {}
        for x in symbols:
            p = by_name.get(x.name)
            lo, hi = (p.low, p.high) if p else ((0.1, 3.0) if x.is_positive or x == t else (-2.0, 2.0))
            point[x] = sp.Rational(int(rng.integers(int(lo * 16), int(hi * 16) + 1)), 16)
            if (x.is_positive or x == t) and point[x] <= 0:
                point[x] = sp.Rational(1, 16)
        if _exact_point_ok(claim, point, given):
            points.append(point)
    return points


@dataclass(frozen=True)
class _Sample:
    """The draws and exact points for one hypothesis (the claim's region and a quantity's ``given``)."""

    draws: list
    points: list


class _Setup:
    """Draws and exact points, made once per hypothesis; the same for a claim's statement and answers."""

    def __init__(self, claim, seed: int, draws: int, fixed: Mapping[str, float]):
        self.claim, self.seed, self.count, self.fixed = claim, seed, draws, fixed
        self._samples: dict = {}

    def sample(self, given: sp.Basic) -> _Sample:
        if given not in self._samples:
            rng = claim_rng(self.claim, self.seed) if given is sp.true else claim_rng(self.claim, self.seed, str(given))
            draws = draw_parameters(self.claim, rng, self.count, self.fixed, given)
            self._samples[given] = _Sample(draws, _exact_points(self.claim, rng, given=given))
        return self._samples[given]

    def extra_draws(self, q, count: int) -> list:
        key = ("extra", q.name, count)
        if key not in self._samples:
            rng = claim_rng(self.claim, self.seed, q.name, "extra")
            self._samples[key] = draw_parameters(self.claim, rng, count, self.fixed, q.given)
        return self._samples[key]


#: The setups of the latest runs, by claim, seed, draws and fixed values: the answers to one claim
#: share its draws and points (a setup only ever adds to what it has made).
_SETUPS: dict = {}


def prepare(claim, seed, draws, fixed) -> _Setup:
    """The draws and points of one run of ``claim``, its seed, draws and fixed values checked."""
    if not (hasattr(claim, "quantities") and hasattr(claim, "parse")):
        raise TypeError(f"expected a Claim (from get_claim), not {type(claim).__name__}")
    validate_run(seed, draws)
    fixed = validate_fixed(claim, dict(fixed or {}), strict=True)
    key = (id(claim), int(seed), int(draws), tuple(sorted(fixed.items())))
    kept = _SETUPS.pop(key, None)
    if kept is None or kept.claim is not claim:  # the claim itself is kept with it: its id is not reused
        kept = _Setup(claim, int(seed), int(draws), fixed)
    _SETUPS[key] = kept
    while len(_SETUPS) > 64:
        del _SETUPS[next(iter(_SETUPS))]
    return kept
