"""A verdict on an answer: its grade, its numeric half and the evidence of both, as the judge
(:mod:`controlproofs.answers.judge`) gives it and every report shows it."""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Mapping

import sympy as sp

from ..symbolic import Decision
from .counterexample import Counterexample
from .diagnosis import Diagnosis


class Numeric(enum.Enum):
    """The outcome of a numeric check; the value is what reports print.

    Examples
    --------
    The outcomes of a numeric check:

    >>> import controlproofs as cp
    >>> [n.value for n in cp.Numeric]
    ['passed', 'failed', 'skipped', 'unfinished']
    """

    PASSED = "passed"
    FAILED = "failed"
    SKIPPED = "skipped"
    #: The simulation did not finish within its own time (the symbolic verdict stands).
    UNFINISHED = "unfinished"


class Grade(enum.Enum):
    """The verdict on an answer; the value is what reports and JSON print.

    Examples
    --------
    The three verdicts on an answer:

    >>> import controlproofs as cp
    >>> [g.value for g in cp.Grade]
    ['right', 'wrong', 'unproved']
    """

    RIGHT = "right"
    WRONG = "wrong"
    UNPROVED = "unproved"


@dataclass(frozen=True)
class NumericVerdict:
    """The numeric half of a verdict: the status, the worst error against the tolerance, the
    worst point (where the check disagreed most) and its evidence; ``summary`` says in words
    what a yes-or-no check found ("agrees with the eigenvalues at 200 of 200 draws"), and
    ``failures`` holds each point where the check failed, worst first, with its evidence."""

    status: Numeric
    max_error: float | None = None
    tolerance: float | None = None
    draws: int = 0
    seed: int | None = None
    detail: str = ""
    worst: Mapping | None = None
    summary: str = ""
    failures: tuple = ()


@dataclass(frozen=True)
class AnswerVerdict:
    """A user's answer for one quantity: right, wrong or unproved, and why (both checks' evidence).

    ``given`` is the answer as the toolkit read it (the parsed expression), never the raw text.
    ``diagnosis`` says what is wrong with a wrong answer, where that is shown (see
    :mod:`.diagnosis`); it adds to the counterexample in ``reason``.
    ``right`` holds only when SymPy proved the answer and simulation did not contradict it; an
    answer SymPy could neither prove nor refute is ``UNPROVED``, never right.

    Examples
    --------
    An answer judged against a claim's quantity:

    >>> import controlproofs as cp
    >>> claim = cp.get_claim("first-order/p/constant-disturbance")
    >>> verdict = cp.check_answer(claim, "v_inf", "d/(2*k_p)")
    >>> verdict.grade
    <Grade.WRONG: 'wrong'>
    >>> verdict.given
    'd/(2*k_p)'
    >>> verdict.diagnosis
    'half the right value (it is 1/2 times d/k_p)'
    """

    name: str
    given: str
    grade: Grade
    reason: str
    symbolic: Decision | None = None
    numeric: NumericVerdict | None = None
    diagnosis: str = ""
    #: What the user typed (``name =`` and surrounding space taken off), as feedback echoes it.
    typed: str = ""
    #: The point where the answer and the derived value differ (checked), for a wrong answer.
    counterexample: Counterexample | None = None
    #: The diagnosis for a student: it names the mistake and never the derived value.
    hint: Diagnosis | None = None
    #: The answer as judged and the derived value (SymPy), for what feedback shows of them.
    answer: sp.Basic | None = None
    derived: sp.Basic | None = None
    #: How the text was read where it used another notation (``k_1`` read as ``k1``).
    readings: tuple = ()

    @property
    def right(self) -> bool:
        return self.grade is Grade.RIGHT
