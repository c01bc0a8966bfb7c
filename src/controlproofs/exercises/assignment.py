"""An assignment: its seed, its class list and its exercises, read from a JSON file, the one
source the sheets and the grading read, so a student's numbers are the same on both.

.. code-block:: json

   {"seed": 2027, "students": ["ada", "bo"],
    "exercises": [{"name": "1", "claim": "first-order/p/ultimate-bound", "quantity": "bound",
                   "numbers": ["k_p", "D"]},
                  {"name": "2", "choose": ["k_p", "k_i"], "given": {"D": 1, "omega": 2},
                   "requirements": [{"claim": "first-order/pi/eigenvalues", "quantity": "hurwitz"},
                                    {"claim": "first-order/pi/time-varying", "quantity": "amplitude",
                                     "at_most": "1/10"}],
                   "example": "k_p = 10, k_i = 1"}]}

An exercise with ``choose`` is a design question (:func:`~controlproofs.exercises.design.design_from`):
its answers file rows name the claim ``design`` and the question's name as the quantity.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from ..classfile import DESIGN
from ..errors import InputError
from .variants import Exercise, Variant, class_variants

#: The largest assignment file read (a class list of thousands fits many times over).
MAX_BYTES = 2_000_000
_KEYS = {"seed", "students", "exercises", "feedback", "visibility", "answer_visibility"}
_EXERCISE_KEYS = {"name", "claim", "quantity", "numbers", "prompt"}


@dataclass(frozen=True)
class Assignment:
    """A seed, a class list and exercises; each student's variants drawn once, on demand."""

    seed: int
    students: tuple
    exercises: tuple
    #: What a student is shown (:class:`~controlproofs.policy.Policy`): the autograder's policy
    policy: object = None
    #: The design questions (:class:`~controlproofs.exercises.design.Design`)
    designs: tuple = ()
    #: Every question's name, in the file's order
    order: tuple = ()
    _drawn: dict = field(default_factory=dict, compare=False, repr=False)

    def questions(self) -> list:
        """Every question, exercises and designs, in the file's order."""
        by_name = {q.name: q for q in self.exercises + self.designs}
        return [by_name[n] for n in self.order] if self.order else list(self.exercises + self.designs)

    def asked(self) -> list:
        """``[(question name, claim column, quantity column)]`` of each question, in order: the
        rows an answers file gives each student (a design's claim column is :data:`DESIGN`)."""
        return [(q.name, DESIGN, q.name) if hasattr(q, "requirements") else (q.name, q.claim, q.quantity)
                for q in self.questions()]

    def design_named(self, name: str):
        """The design question called ``name``, or None."""
        return next((d for d in self.designs if d.name == name), None)

    def exercise_for(self, claim: str, quantity: str) -> Exercise | None:
        """The exercise on ``claim``'s ``quantity``, or None when the assignment asks nothing of it."""
        return next((e for e in self.exercises if e.claim == claim and e.quantity == quantity), None)

    def variants(self, exercise: Exercise) -> dict:
        """``{student: Variant}`` of one exercise for the whole class."""
        if exercise not in self._drawn:
            self._drawn[exercise] = class_variants(exercise, self.students, self.seed)
        return self._drawn[exercise]

    def variant(self, exercise: Exercise, student: str) -> Variant:
        drawn = self.variants(exercise)
        if student not in drawn:
            raise InputError(f"student {student!r} is not on the assignment's class list")
        return drawn[student]


def read_assignment(path) -> Assignment:
    """The assignment in the JSON file ``path``, checked before any work.

    Raises
    ------
    InputError
        Naming what is wrong: a file that cannot be read or is too large, JSON that is not an
        assignment, an unknown key, a seed that is not a whole number from 0, a class list with
        an empty or repeated id, an exercise without its claim, quantity or numbers, or two
        exercises on one quantity or with one name. Claims and quantities are checked when the
        variants are drawn.

    Examples
    --------
    >>> import json, pathlib, tempfile
    >>> import controlproofs as cp
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "homework.json"
    >>> _ = path.write_text(json.dumps({"seed": 2027, "students": ["ada", "bo"], "exercises": [
    ...     {"name": "1", "claim": "first-order/p/ultimate-bound", "quantity": "bound", "numbers": ["k_p", "D"]}]}))
    >>> homework = cp.read_assignment(path)
    >>> homework.students, [q.name for q in homework.questions()]
    (('ada', 'bo'), ['1'])
    >>> homework.variant(homework.exercises[0], "ada").shown()
    'k_p = 31/10, D = 9/10'
    """
    where = f"--assignment {str(path)!r}"
    p = Path(path)
    try:
        if not p.is_file():
            raise InputError(f"{where}: not a file")
        if p.stat().st_size > MAX_BYTES:
            raise InputError(f"{where}: larger than {MAX_BYTES // 1_000_000} MB")
        data = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as err:
        raise InputError(f"{where}: cannot be read ({getattr(err, 'strerror', None) or err})") from None
    except ValueError as err:
        raise InputError(f"{where}: not JSON ({err})") from None
    return assignment_from(data, where)


def assignment_from(data, where: str = "assignment") -> Assignment:
    """An :class:`Assignment` from plain data (what :func:`read_assignment` reads)."""
    if not isinstance(data, dict) or set(data) - _KEYS or not {"seed", "students", "exercises"} <= set(data):
        raise InputError(f"{where}: an object with seed, students and exercises (and optionally feedback, "
                         "visibility, answer_visibility)")
    seed = data["seed"]
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**63:
        raise InputError(f"{where}: seed {seed!r}: a whole number from 0")
    students = data["students"]
    if not isinstance(students, list) or not students or not all(isinstance(s, str) and s.strip() for s in students):
        raise InputError(f"{where}: students: a list of ids (text), one per student")
    if len(set(students)) != len(students):
        raise InputError(f"{where}: students: an id is repeated")
    items = data["exercises"]
    if not isinstance(items, list) or not items:
        raise InputError(f"{where}: exercises: a list of at least one exercise")
    exercises, designs, names, asked = [], [], [], set()
    for i, item in enumerate(items, 1):
        if isinstance(item, dict) and "choose" in item:
            designs.append(_design(item, i, where))
            if designs[-1].name in names:
                raise InputError(f"{where}: exercise {i}: its name is another exercise's")
            names.append(designs[-1].name)
            continue
        required = {"claim", "quantity", "numbers"}
        if not isinstance(item, dict) or set(item) - _EXERCISE_KEYS or not required <= set(item):
            raise InputError(f"{where}: exercise {i}: an object with claim, quantity, numbers and optionally name and "
                             "prompt")
        if not all(isinstance(item[k], str) for k in ("claim", "quantity")) or not isinstance(item["numbers"], list):
            raise InputError(f"{where}: exercise {i}: claim and quantity are text, numbers a list of parameter names")
        name = str(item.get("name", i))
        prompt = item.get("prompt", "")
        if not isinstance(prompt, str) or len(prompt) > 2000:
            raise InputError(f"{where}: exercise {i}: prompt: prose of at most 2000 characters")
        if prompt:
            _prose(prompt, i, where)
        exercise = Exercise(item["claim"], item["quantity"], tuple(item["numbers"]), name, prompt)
        if name in names or (exercise.claim, exercise.quantity) in asked:
            raise InputError(f"{where}: exercise {i}: its name or its quantity is another exercise's")
        names.append(name)
        asked.add((exercise.claim, exercise.quantity))
        exercises.append(exercise)
    from ..policy import Policy

    policy = Policy.read(data.get("feedback"), data.get("visibility"), data.get("answer_visibility"),
                         f"{where}: feedback")
    return Assignment(seed, tuple(students), tuple(exercises), policy, tuple(designs), tuple(names))


def _design(item: dict, i: int, where: str):
    """A design question of the assignment, its prompt checked as prose."""
    from .design import design_from

    design = design_from({"name": str(i), **item}, f"{where}: exercise {i}")
    if design.prompt:
        _prose(design.prompt, i, where)
    return design


def _prose(prompt: str, i: int, where: str) -> None:
    from ..prose import check

    try:
        check(prompt, f"exercise {i}: prompt")
    except Exception as err:  # maths that cannot be read is the file's fault
        raise InputError(f"{where}: {' '.join(str(err).split())}") from None
