"""Teaching assertions for tests: a claim holds, an answer is right, two expressions agree, a
polynomial is Hurwitz exactly when a condition holds, a bound holds along simulated trajectories,
a formula is the solution, a student's answer is right for their own numbers of an exercise, a
design meets its requirements.

Each ``assert_*`` returns its evidence when the assertion holds and raises :class:`ClaimFailure`
(an ``AssertionError``) when it does not, with a message that says what was expected, what was
derived or measured and, for a numeric failure, the counterexample: the parameters, the
disturbance, the time and the size of the violation. What SymPy can neither prove nor refute
fails with a message of its own (``unproved``), unless the test allows it with
``allow_unproved=True``.

Where teaching tests run on students' code, a failure message is what a student reads: the
assertions about answers (:func:`assert_answer`, :func:`assert_equivalent`) follow a feedback
:class:`~controlproofs.policy.Level`, set per call (``feedback="answer"``), for a run by the
pytest option ``--claims-feedback`` or the environment variable ``CONTROLPROOFS_FEEDBACK``, and
``counterexample`` by default: the verdict, what is wrong and a point that shows it, never the
expected value. ``feedback="answer"`` adds the expected value and the evidence of both checks.

>>> from controlproofs.testing import assert_answer
>>> assert_answer("first-order/p/ultimate-bound", "bound", "D/k_p", draws=2).grade.value
'right'
"""

from .assertions import (ClaimFailure, assert_answer, assert_bound, assert_claim, assert_equivalent,
                         assert_hurwitz, assert_trajectory, feedback_level)
from .homework import assert_design, assert_variant

__all__ = ["ClaimFailure", "assert_answer", "assert_bound", "assert_claim", "assert_design", "assert_equivalent",
           "assert_hurwitz", "assert_trajectory", "assert_variant", "feedback_level"]
