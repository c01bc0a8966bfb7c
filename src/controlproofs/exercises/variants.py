"""Per-student variants of an exercise, as STACK and WeBWorK give them, with a key that is derived.

An :class:`Exercise` names a claim's quantity and which of its parameters take numbers. Each
student's numbers are drawn reproducibly from the student's id and the assignment's seed (a
generator seeded by a digest of both, so nothing else, not the class list nor its order, moves
them). They are exact rationals a student can work with (``3/2``, ``5/4``, ``2``, denominators
from :data:`DENOMINATORS`), kept :data:`MARGIN` of each box's width from its ends and from every
boundary of the claim's region, and away from degenerate cases: a key that is not finite, and a
loop whose linearisation has a repeated eigenvalue. The key is the derived quantity at those
numbers; :func:`check_key` checks the claim at them, symbolically and by simulation, before the
key goes on a sheet.

A student's answer is judged against their own variant (:func:`judge_variant`) with the judge
every claim uses: the claim with the student's numbers put in (:func:`variant_claim`). An answer
that is another student's key is wrong, and its diagnosis says whose numbers it fits.
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
from dataclasses import dataclass
from typing import Sequence

import numpy as np
import sympy as sp

from ..errors import InputError

#: The denominators a student's numbers are written with (a class of 300 needs the tenths).
DENOMINATORS = (1, 2, 4, 5, 10)
#: How far a number keeps from each end of its box and from each boundary of the region, as a
#: share of the box's width (relative, for the region).
MARGIN = 0.1
#: How many random draws a variant takes before it tries every combination left.
TRIES = 400
#: The most combinations tried one by one, past the random draws.
EXHAUSTIVE = 50_000


@dataclass(frozen=True)
class Exercise:
    """A question: a claim's quantity, and the parameters that take each student's own numbers
    (none: a symbolic question, the same for every student).

    >>> import controlproofs as cp
    >>> cp.Exercise("first-order/p/ultimate-bound", "bound", ("k_p", "D")).numbers
    ('k_p', 'D')
    """

    claim: str
    quantity: str
    numbers: tuple
    name: str = ""
    #: What the sheet asks, prose with maths between dollars (default: find the quantity)
    prompt: str = ""

    def __post_init__(self):
        if not isinstance(self.claim, str) or not isinstance(self.quantity, str):
            raise TypeError("an exercise names its claim and quantity as text")
        numbers = (self.numbers,) if isinstance(self.numbers, str) else tuple(self.numbers)
        if not all(isinstance(n, str) and n for n in numbers) or len(set(numbers)) != len(numbers):
            raise InputError(f"exercise {self.claim} {self.quantity}: numbers must name parameters once each, "
                             f"not {self.numbers!r}")
        object.__setattr__(self, "numbers", numbers)


@dataclass(frozen=True)
class Variant:
    """One student's version of an exercise: their numbers (exact) and the key at them."""

    exercise: Exercise
    student: str
    seed: int
    values: tuple  # ((name, Rational), ...) in the exercise's order
    key: sp.Basic

    @property
    def numbers(self) -> dict:
        return dict(self.values)

    def shown(self) -> str:
        """The numbers as a sheet states them: ``k_p = 3/2, D = 1``."""
        return ", ".join(f"{name} = {value}" for name, value in self.values)


def _rng(exercise: Exercise, student: str, seed: int) -> np.random.Generator:
    digest = hashlib.sha256("\0".join((str(seed), exercise.claim, exercise.quantity, str(student))).encode()).digest()
    return np.random.default_rng(int.from_bytes(digest[:16], "big"))


def candidates(low: float, high: float) -> list:
    """The numbers a student may get in ``[low, high]``: rationals with a denominator of
    :data:`DENOMINATORS`, :data:`MARGIN` of the width from each end, 0 left out.

    >>> [str(v) for v in candidates(1, 2)]
    ['6/5', '5/4', '13/10', '7/5', '3/2', '8/5', '17/10', '7/4', '9/5']
    """
    width = high - low
    lo, hi = low + MARGIN * width, high - MARGIN * width
    found = set()
    for q in DENOMINATORS:
        for p in range(int(np.ceil(lo * q)), int(np.floor(hi * q)) + 1):
            value = sp.Rational(p, q)
            if value != 0 and lo <= value <= hi:
                found.add(value)
    return sorted(found)


def _parameters(claim, exercise: Exercise) -> dict:
    by_name = {p.name: p for p in claim.parameters}
    unknown = [n for n in exercise.numbers if n not in by_name]
    if unknown:
        raise InputError(f"exercise {exercise.claim} {exercise.quantity}: {', '.join(unknown)} is not a parameter "
                         f"(parameters: {', '.join(by_name) or 'none'})")
    claim.quantity(exercise.quantity)  # an unknown quantity is named here
    return {n: by_name[n] for n in exercise.numbers}


def _region_clear(claim, point: dict, given: sp.Basic = sp.true) -> bool:
    """Whether the region (and the quantity's hypothesis ``given``) holds at ``point`` with room:
    each of its relations that the numbers decide holds, and keeps :data:`MARGIN` (relative)
    from its boundary."""
    from ..analysis.conditions import relational_atoms

    condition = sp.And(sp.sympify(claim.region), sp.sympify(given))
    if condition.xreplace(point) is sp.false:
        return False
    for atom in relational_atoms(condition):
        if not atom.free_symbols <= set(point):
            continue
        lhs, rhs = float(atom.lhs.xreplace(point)), float(atom.rhs.xreplace(point))
        if not bool(atom.xreplace(point)) or abs(lhs - rhs) < MARGIN * (1.0 + abs(rhs)):
            return False
    return True


def _degenerate(claim, point: dict, key) -> bool:
    """A key that is not finite, or a loop whose linearisation at the origin has a repeated eigenvalue."""
    if key.has(sp.zoo, sp.nan, sp.oo, -sp.oo):
        return True
    loop = claim.loop
    try:
        A = sp.Matrix(loop.rhs).jacobian(loop.states).xreplace({loop.disturbance: 0, **{x: 0 for x in loop.states}})
        A = A.xreplace(point)
    except (TypeError, ValueError, AttributeError):
        return False
    if A.free_symbols or any(e.has(sp.zoo, sp.nan) for e in A):
        return False  # other parameters still free: nothing numeric to say
    values = np.linalg.eigvals(np.array(A.evalf(), dtype=float)) if A.shape[0] else np.array([])
    scale = 1.0 + max((abs(v) for v in values), default=0.0)
    return any(abs(a - b) < 1e-6 * scale for i, a in enumerate(values) for b in values[i + 1:])


def draw_variant(exercise: Exercise, student: str, seed: int, claim=None, taken: frozenset = frozenset()) -> Variant:
    """The variant of ``exercise`` for ``student`` in the assignment of ``seed``: the same
    numbers each time, from the id and the seed alone. Numbers in ``taken`` (another student's)
    are passed over, in the same reproducible sequence of draws.

    Raises
    ------
    InputError
        When the exercise names an unknown quantity or parameter, or no admissible numbers clear
        of the boundaries and degenerate cases are found.

    Examples
    --------
    Ada's numbers for the P loop's ultimate bound, and her key, the bound derived at them:

    >>> import controlproofs as cp
    >>> bound = cp.Exercise("first-order/p/ultimate-bound", "bound", ("k_p", "D"))
    >>> ada = cp.draw_variant(bound, "ada", 2027)
    >>> ada.shown(), ada.key
    ('k_p = 31/10, D = 9/10', 9/31)
    >>> cp.draw_variant(bound, "ada", 2027) == ada  # from the id and the seed alone
    True
    """
    from ..registry import get_claim

    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise InputError(f"seed {seed!r}: a whole number from 0")
    claim = claim if claim is not None else get_claim(exercise.claim)
    parameters = _parameters(claim, exercise)
    choices = {n: candidates(p.low, p.high) for n, p in parameters.items()}
    empty = [n for n, c in choices.items() if not c]
    if empty:
        raise InputError(f"exercise {exercise.claim}: the box of {', '.join(empty)} holds no number a student can "
                         "work with; widen it")
    quantity = claim.quantity(exercise.quantity)
    derived, given = quantity.derived, quantity.given
    rng = _rng(exercise, student, seed)
    names = list(choices)
    sizes = [len(choices[n]) for n in names]
    total = int(np.prod(sizes))

    def tried(values):
        point = {parameters[n].symbol: v for n, v in values.items()}
        if tuple((n, values[n]) for n in exercise.numbers) in taken or not _region_clear(claim, point, given):
            return None
        key = sp.simplify(sp.sympify(derived).xreplace(point))
        return None if _degenerate(claim, point, key) else key

    def combination(i: int) -> dict:
        return {n: choices[n][int(j)] for n, j in zip(names, np.unravel_index(i, sizes))}

    draws = ({n: c[int(rng.integers(len(c)))] for n, c in choices.items()} for _ in range(TRIES))
    # past the random draws, every combination once, in an order of the student's own (a class that
    # fills the grid still finds the numbers left)
    every = (combination(int(i)) for i in (rng.permutation(total) if total <= EXHAUSTIVE else ()))
    for values in itertools.chain(draws, every):
        key = tried(values)
        if key is not None:
            return Variant(exercise, str(student), seed, tuple((n, values[n]) for n in exercise.numbers), key)
    why = "not taken by another student and " if taken else ""
    raise InputError(f"exercise {exercise.claim} {exercise.quantity}: no admissible numbers for "
                     f"{', '.join(exercise.numbers)} {why}clear of the region's boundaries and of degenerate cases")


def variant_claim(variant: Variant, claim=None):
    """The claim with the variant's numbers put in: its derived and claimed forms, its region and
    at those numbers, each numbered parameter drawn at its number alone; in an answer, a numbered
    parameter's name stands for the student's number.

    Examples
    --------
    A teaching test of a student's answer against their own numbers (``D/k_p`` stands for Ada's
    ``(9/10)/(31/10)``; another student's key is wrong for her):

    >>> import controlproofs as cp
    >>> ada = cp.draw_variant(cp.Exercise("first-order/p/ultimate-bound", "bound", ("k_p", "D")), "ada", 2027)
    >>> mine = cp.variant_claim(ada)
    >>> cp.check_answer(mine, "bound", "D/k_p", draws=2).grade.value
    'right'
    >>> cp.check_answer(mine, "bound", "9/30", draws=2).grade.value
    'wrong'
    """
    from ..registry import get_claim

    claim = claim if claim is not None else get_claim(variant.exercise.claim)
    return point_claim(claim, variant.exercise.quantity, variant.numbers)


def point_claim(claim, quantity: str, numbers: dict):
    """``claim``'s ``quantity`` alone with ``numbers`` (``{name: exact value}``) put in: in its
    derived and claimed forms and its region, each numbered parameter drawn at its number alone,
    and each numbered name defined as its number (so an answer may use it)."""
    from ..claims import Claim

    if not isinstance(claim, Claim):
        raise TypeError(f"expected a Claim, not {type(claim).__name__}")
    by_name = {p.name: p.symbol for p in claim.parameters}
    point = {by_name[n]: v for n, v in numbers.items() if n in by_name}
    quantities = tuple(dataclasses.replace(q, derived=sp.sympify(q.derived).xreplace(point),
                                           claimed=sp.sympify(q.claimed).xreplace(point))
                       for q in claim.quantities if q.name == quantity)
    # a numbered name stands for its number in an answer, as a definition does; the simulations
    # draw it at that number alone
    values = {n: v for n, v in numbers.items() if n in by_name}
    definitions = tuple(sorted({**dict(claim.definitions), **values}.items()))
    parameters = tuple(dataclasses.replace(p, low=float(point[p.symbol]), high=float(point[p.symbol]))
                       if p.symbol in point else p for p in claim.parameters)
    return dataclasses.replace(claim, parameters=parameters, quantities=quantities,
                               region=sp.sympify(claim.region).xreplace(point), definitions=definitions)


def check_key(variant: Variant, claim=None, seed: int = 0, draws: int = 5):
    """The exercise's quantity checked at the variant's numbers, symbolically and by simulation:
    the verdict a key must pass before it goes on a sheet."""
    from ..claims import check_claim
    from ..registry import get_claim

    claim = claim if claim is not None else get_claim(variant.exercise.claim)
    # the exercise's quantity alone, at the student's numbers: another quantity's hypothesis (the
    # claim's omega_n needs k1 > 0) does not bind an exercise on its eigenvalues
    return check_claim(variant_claim(variant, claim), seed=seed, draws=draws)


def judge_variant(variant: Variant, answer: str, others: Sequence[Variant] = (), claim=None,
                  seed: int = 0, draws: int = 5, exact: bool = False, rtol: float | None = None):
    """A student's answer judged against their own variant, by the judge every claim uses: the
    answer may use the numbered parameters' names, which stand for the student's numbers. A
    wrong answer that is the key of one of ``others`` (the class's other variants of the same
    exercise) is diagnosed so: "it is the answer for the numbers of ...".

    Returns
    -------
    AnswerVerdict
    """
    from ..answers.judge import check_answer
    from ..registry import get_claim

    claim = claim if claim is not None else get_claim(variant.exercise.claim)
    special = variant_claim(variant, claim)
    verdict = check_answer(special, variant.exercise.quantity, answer, seed=seed, draws=draws, exact=exact, rtol=rtol)
    if verdict.grade.value != "wrong" or not others:
        return verdict
    fits = [o for o in others if o.student != variant.student and o.exercise == variant.exercise and o.values != variant.values
            and _fits(o, answer, claim)]
    if not fits:
        return verdict
    whose = fits[0]
    said = f"it is the answer for the numbers of {whose.student} ({whose.shown()}), not for yours ({variant.shown()})"
    return dataclasses.replace(verdict, diagnosis=said + (f"; {verdict.diagnosis}" if verdict.diagnosis else ""))


def _fits(other: Variant, answer: str, claim) -> bool:
    """Whether ``answer`` is exactly the key of ``other``."""
    from ..expressions import parse_expression

    symbols = dict(claim.symbols)
    try:
        expr = parse_expression(answer, symbols, "answer")
    except InputError:
        return False
    by_name = {p.name: p.symbol for p in claim.parameters}
    expr = sp.sympify(expr).xreplace({by_name[n]: v for n, v in other.values})
    try:
        if isinstance(other.key, sp.Basic) and isinstance(expr, sp.Expr) and isinstance(other.key, sp.Expr):
            return sp.simplify(expr - other.key) == 0
        return bool(sp.simplify(sp.Equivalent(expr, other.key)))
    except (TypeError, ValueError):
        return False


def class_variants(exercise: Exercise, students: Sequence[str], seed: int, claim=None) -> dict:
    """``{student: Variant}`` for a class list, no two students with the same numbers: students
    are drawn in the order of their ids, and one whose numbers an earlier id has drawn draws again
    (reproducibly, from the same id and seed, passing over the numbers taken).

    Raises
    ------
    InputError
        When a student id is repeated or empty, or the exercise has fewer variants than students.
    """
    from ..registry import get_claim

    ids = [str(s) for s in students]
    if any(not s.strip() for s in ids) or len(set(ids)) != len(ids):
        raise InputError("class list: every student needs an id of their own (one is empty or repeated)")
    claim = claim if claim is not None else get_claim(exercise.claim)
    parameters = _parameters(claim, exercise)
    if not parameters:  # a symbolic question: one variant, the claim's own quantity, for everyone
        shared = draw_variant(exercise, "", seed, claim)
        return {s: dataclasses.replace(shared, student=s) for s in ids}
    room = int(np.prod([len(candidates(p.low, p.high)) for p in parameters.values()]))
    if room < len(ids):
        raise InputError(f"exercise {exercise.claim} {exercise.quantity}: at most {room} students can have numbers of "
                         f"their own for {', '.join(exercise.numbers)}, and the class has {len(ids)}; number another "
                         "parameter or widen a box")
    out, taken = {}, set()
    for s in sorted(ids):
        v = draw_variant(exercise, s, seed, claim, frozenset(taken))
        taken.add(v.values)
        out[s] = v
    return {s: out[s] for s in ids}


__all__ = ["DENOMINATORS", "MARGIN", "Exercise", "Variant", "candidates", "check_key", "class_variants", "draw_variant",
           "judge_variant", "variant_claim"]
