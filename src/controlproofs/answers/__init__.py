"""The answer judge, a room of its own below the claims: read an answer as a teacher means it,
decide it against the derived result, check it by simulation, and diagnose a wrong one.

- :mod:`.reading`: what kind of value an answer is.
- :mod:`.judge`: the verdict on an answer (right, wrong, unproved) with its evidence.
"""

from .judge import AnswerVerdict, Grade, Numeric, NumericVerdict, check_answer, judge_answer, judge_candidate, prepare
from .reading import Kind, kind_of

__all__ = ["AnswerVerdict", "Grade", "Kind", "Numeric", "NumericVerdict", "check_answer", "judge_answer", "judge_candidate",
           "kind_of", "prepare"]
