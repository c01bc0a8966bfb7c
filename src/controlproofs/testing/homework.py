"""Teaching assertions on homework: a student's value, expression or function is right for their
own numbers of an exercise (:func:`assert_variant`), a design meets every requirement
(:func:`assert_design`). A failure says what the feedback level lets a student see."""

from __future__ import annotations

import inspect

import sympy as sp

from .assertions import _fail, assert_answer, feedback_level


def _value_of(variant, claim, answer):
    """The answer as an expression: text and SymPy as given; a number; a function called with
    the claim's parameters by name, each the student's number where the exercise numbers it and
    its symbol elsewhere (``bound(k_p=31/10, D=9/10)``)."""
    if not callable(answer):
        return answer
    numbers = variant.numbers
    values = {p.name: numbers.get(p.name, p.symbol) for p in claim.parameters}
    try:
        signature = inspect.signature(answer)
    except (TypeError, ValueError):  # a builtin: every parameter, by name
        signature = None
    if signature is None or any(p.kind is p.VAR_KEYWORD for p in signature.parameters.values()):
        kwargs = values
    else:
        unknown = [n for n, p in signature.parameters.items()
                   if n not in values and p.kind is not p.VAR_POSITIONAL and p.default is p.empty]
        if unknown:
            raise TypeError(f"answer: the function asks for {', '.join(unknown)}, which is not a parameter of "
                            f"{claim.id} (its parameters: {', '.join(values)})")
        kwargs = {n: values[n] for n in signature.parameters if n in values}
    result = answer(**kwargs)
    if isinstance(result, bool) or not isinstance(result, (int, float, sp.Basic)):
        raise TypeError(f"answer: the function returned {type(result).__name__} {result!r:.60}, not a number or a "
                        "SymPy expression")
    return sp.nsimplify(result) if isinstance(result, float) else sp.sympify(result)


def assert_variant(variant, answer, *, seed: int = 0, draws: int = 5, feedback=None, exact: bool = False,
                   rtol: float | None = None):
    """``answer`` is right for ``variant``, one student's version of an exercise
    (:func:`~controlproofs.draw_variant`, or an assignment's ``variant(exercise, student)``): text
    or SymPy in which a numbered name stands for the student's number, a number, or a Python
    function of the claim's parameters by name, called with the student's numbers. Judged as
    :func:`assert_answer` judges, on :func:`~controlproofs.variant_claim`; returns the verdict.

    Examples
    --------
    A student's function for the P loop's ultimate bound, tested at their own numbers:

    >>> import controlproofs as cp
    >>> from controlproofs.testing import ClaimFailure, assert_variant
    >>> ada = cp.draw_variant(cp.Exercise("first-order/p/ultimate-bound", "bound", ("k_p", "D")), "ada", 2027)
    >>> assert_variant(ada, lambda k_p, D: D / k_p, draws=2).grade.value
    'right'
    >>> try:
    ...     assert_variant(ada, lambda k_p, D: D / (2 * k_p), draws=2, feedback="diagnosis")
    ... except ClaimFailure as failure:
    ...     print(str(failure).splitlines()[1])
      What is wrong: half the right value.
    """
    __tracebackhide__ = True
    from ..exercises import variant_claim
    from ..registry import get_claim

    claim = get_claim(variant.exercise.claim)
    value = _value_of(variant, claim, answer)
    return assert_answer(variant_claim(variant, claim), variant.exercise.quantity, value, seed=seed, draws=draws,
                         exact=exact, rtol=rtol, feedback=feedback)


def assert_design(design, answer: str, *, seed: int = 0, feedback=None):
    """The numbers ``answer`` (``"k_p = 10, k_i = 1"``, or a mapping ``{"k_p": 10, "k_i": 1}``)
    meet every requirement of ``design`` (:func:`~controlproofs.design_from`), derived and
    simulated (:func:`~controlproofs.judge_design`). Returns the verdict; a failure lists what
    the feedback level lets a student see (at ``answer``, each requirement's value and what the
    simulation measured).

    Examples
    --------
    >>> import controlproofs as cp
    >>> from controlproofs.testing import ClaimFailure, assert_design
    >>> design = cp.design_from({"name": "3", "choose": ["k_p", "k_i"], "given": {"D": 1, "omega": 2},
    ...     "requirements": [{"claim": "first-order/pi/time-varying", "quantity": "amplitude", "at_most": "1/10"}]})
    >>> assert_design(design, {"k_p": 10, "k_i": 1}).grade
    'right'
    >>> try:
    ...     assert_design(design, "k_p = 3, k_i = 2", feedback="diagnosis")
    ... except ClaimFailure as failure:
    ...     print(failure)
    design 3: k_p = 3, k_i = 2 is WRONG
      Not met: amplitude ≤ 1/10.
    """
    __tracebackhide__ = True
    from ..exercises import design_feedback, judge_design
    from ..policy import Level, Policy

    if isinstance(answer, dict):
        answer = ", ".join(f"{name} = {value}" for name, value in answer.items())
    verdict = judge_design(design, answer, seed)
    if verdict.grade == "right":
        return verdict
    level = feedback_level(feedback)
    lines = [f"design {design.name}: {verdict.typed} is {verdict.grade.upper()}"]
    lines += ["  " + line for line in design_feedback(verdict, Policy(level))]
    if level >= Level.ANSWER:
        lines += [f"  {d['requirement'].said()}: derived {d['value']}, simulated: {d['simulated'] or 'not run'}"
                  for d in verdict.details]
    _fail(lines)
