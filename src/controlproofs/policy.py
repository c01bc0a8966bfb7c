"""What a student is shown of a verdict: chosen by the instructor, right in every point it shows.

The judge's verdict carries everything (the derived value, the counterexample, the diagnosis);
a :class:`Policy` decides how much of it reaches a student, one step at a time:

- ``verdict``: right, wrong or not decided, and the answer as the student typed it;
- ``diagnosis``: and what kind of mistake it is (never the derived value);
- ``counterexample``: and a point where the answer and the derived value differ, with both
  values there (checked to separate them before it is shown, see
  :mod:`controlproofs.answers.counterexample`);
- ``answer``: and the derived answer itself.

The default, for anything a student reads, is ``counterexample``: it never shows the derived
answer. Gradescope's ``visibility`` values say when a student sees a test, and when the derived
answer (a test of its own) becomes visible. Every line is mathematics in the notes' notation
(:mod:`controlproofs.mathtext`), as text or as HTML.
"""

from __future__ import annotations

import enum
import html as _html
from dataclasses import dataclass, replace

import sympy as sp

from . import mathtext
from .errors import InputError


class Level(enum.IntEnum):
    """How much of a verdict a student sees; each level shows what the one before it does, and more.

    Examples
    --------
    >>> import controlproofs as cp
    >>> [level.name.lower() for level in cp.Level]
    ['verdict', 'diagnosis', 'counterexample', 'answer']
    """

    VERDICT = 0
    DIAGNOSIS = 1
    COUNTEREXAMPLE = 2
    ANSWER = 3


#: When Gradescope shows a test to a student (its ``visibility`` values).
VISIBILITIES = ("visible", "hidden", "after_due_date", "after_published")


@dataclass(frozen=True)
class Policy:
    """What a student sees: a :class:`Level`, when Gradescope shows the tests (``visibility``) and
    when it shows the derived answer, as a test of its own (``answer_visibility``).

    Examples
    --------
    >>> import controlproofs as cp
    >>> cp.Policy()
    Policy(level=<Level.COUNTEREXAMPLE: 2>, visibility='visible', answer_visibility='hidden')
    >>> cp.Policy.read("answer", answer_visibility="after_due_date").level
    <Level.ANSWER: 3>
    """

    level: Level = Level.COUNTEREXAMPLE
    visibility: str = "visible"
    answer_visibility: str = "hidden"

    @classmethod
    def read(cls, level=None, visibility=None, answer_visibility=None, what: str = "feedback") -> "Policy":
        """A policy from text (a command-line option, a rubric's cell); ``None`` keeps the default.

        Raises
        ------
        InputError
            Naming the value and the choices.
        """
        policy = cls()
        if level not in (None, ""):
            policy = replace(policy, level=read_level(level, what))
        for name, value in (("visibility", visibility), ("answer_visibility", answer_visibility)):
            if value in (None, ""):
                continue
            if not isinstance(value, str) or value.strip().lower() not in VISIBILITIES:
                raise InputError(f"{what}: {name.replace('_', ' ')} {value!r} is not one of {', '.join(VISIBILITIES)}")
            policy = replace(policy, **{name: value.strip().lower()})
        return policy


def read_level(value, what: str = "feedback") -> Level:
    """A :class:`Level` from its name (``"diagnosis"``) or itself."""
    if isinstance(value, Level):
        return value
    names = [level.name.lower() for level in Level]
    if not isinstance(value, str) or value.strip().lower() not in names:
        raise InputError(f"{what} {value!r}: one of {', '.join(names)} (each shows what the one before it does, "
                         "and more)")
    return Level[value.strip().upper()]


def _maths(part, fmt: str) -> str:
    if isinstance(part, str):
        return _html.escape(part) if fmt == "html" else part
    if isinstance(part, dict):
        return mathtext.point(part, fmt)
    return mathtext.html(part) if fmt == "html" else mathtext.text(part)


def _typed(text: str, fmt: str) -> str:
    return f"<code>{_html.escape(text)}</code>" if fmt == "html" else text


def _value(value, fmt: str) -> str:
    if isinstance(value, bool):
        return "holds" if value else "does not hold"
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(_value(v, fmt) for v in value) + "]"
    if isinstance(value, complex):
        real = f"{value.real:.6g}".replace("-", "−")
        if abs(value.imag) <= 1e-14 * (1 + abs(value)):
            return real
        imag = f"{abs(value.imag):.6g}"
        if abs(value.real) <= 1e-14 * abs(value):
            return f"{'−' if value.imag < 0 else ''}{imag} i"
        return f"{real} {'−' if value.imag < 0 else '+'} {imag} i"
    return _maths(sp.sympify(value), fmt) if isinstance(value, (int, float, sp.Basic)) else _maths(str(value), fmt)


def counterexample_line(c, kind: str, fmt: str = "text") -> str:
    """A counterexample in words: ``at k_i = 0, k_p = 9/16 yours holds; the right condition does
    not``, ``at D = 1, k_p = 2 yours is 0.25; the right value is 0.5``."""
    where = mathtext.point(c.values, fmt) or "your numbers"  # a variant's numbers are all given
    if isinstance(c.answer, bool):
        return (f"At {where} your condition {_value(c.answer, fmt)}, and the right condition "
                f"{_value(c.derived, fmt)}.")
    if isinstance(c.answer, tuple):
        return f"At {where} your values are {_value(c.answer, fmt)}; the right ones are {_value(c.derived, fmt)}."
    return f"At {where} yours is {_value(c.answer, fmt)}; the right value is {_value(c.derived, fmt)}."


_VERDICT_WORDS = {"right": "Right.", "wrong": "Wrong.", "unproved": "Not decided: it could be neither proved nor refuted.",
                  "invalid": "Not read."}


def echo_line(name: str, typed: str, grade: str, fmt: str = "text") -> str:
    """The first line: the answer as the student typed it (``name = ...``, or the numbers of a
    design, ``name`` empty), and the verdict."""
    return f"{_typed(f'{name} = {typed}' if name else typed, fmt)}: {_VERDICT_WORDS[grade]}"


def _policy(policy) -> Policy:
    """A policy from a :class:`Policy`, a :class:`Level` or a level's name; None is the default."""
    if policy is None:
        return Policy()
    if isinstance(policy, Policy):
        return policy
    if isinstance(policy, (Level, str)):
        return Policy(read_level(policy, "policy"))
    raise TypeError(f"policy: a Policy, a Level or a level's name such as 'diagnosis', not {type(policy).__name__}")


def feedback_lines(verdict, policy: Policy | None = None, fmt: str = "text", echo: bool = True) -> list:
    """The lines a student reads of an answer's verdict (an
    :class:`~controlproofs.answers.AnswerVerdict`), as the policy allows (a :class:`Policy`, a
    :class:`Level` or its name), in ``fmt`` (``"text"`` or ``"html"``); without ``echo``, all but
    the first (the answer as typed and the verdict)."""
    policy = _policy(policy)
    if fmt not in ("text", "html"):
        raise ValueError(f"fmt: 'text' or 'html', not {fmt!r}")
    if not hasattr(verdict, "grade") or not hasattr(verdict, "typed"):
        raise TypeError(f"verdict: an AnswerVerdict (from check_answer), not {type(verdict).__name__}")
    name = verdict.name
    grade = verdict.grade.value
    lines = [echo_line(name, verdict.typed or verdict.given, grade, fmt)] if echo else []
    for reading in verdict.readings:
        lines.append(_maths(f"(Read {reading}.)", fmt))
    if grade == "wrong" and policy.level >= Level.DIAGNOSIS and verdict.hint is not None:
        lines.append("What is wrong: " + "".join(_maths(p, fmt) for p in verdict.hint.hint) + ".")
    if grade == "wrong" and policy.level >= Level.COUNTEREXAMPLE and verdict.counterexample is not None:
        lines.append(counterexample_line(verdict.counterexample, "", fmt))
    if policy.level >= Level.ANSWER and verdict.derived is not None:
        lines.append(answer_text(name, verdict.derived, fmt))
    return lines


def joined(lines, fmt: str = "text") -> str:
    return ("<br>\n" if fmt == "html" else "\n").join(lines)


def feedback_text(verdict, policy: Policy | None = None, fmt: str = "text", echo: bool = True) -> str:
    """:func:`feedback_lines` joined: by newlines in text, by ``<br>`` in HTML.

    Examples
    --------
    What a student reads of a wrong answer under the default policy: the verdict, what is wrong
    and a point that shows it, never the derived answer:

    >>> import controlproofs as cp
    >>> claim = cp.get_claim("first-order/p/constant-disturbance")
    >>> print(cp.feedback_text(cp.check_answer(claim, "v_inf", "d/(2*k_p)", draws=2)))  # doctest: +ELLIPSIS
    v_inf = d/(2*k_p): Wrong.
    What is wrong: half the right value.
    At d = ..., k_p = ... yours is ...; the right value is ...
    """
    return joined(feedback_lines(verdict, policy, fmt, echo), fmt)


def answer_text(name: str, derived, fmt: str = "text") -> str:
    """The derived answer as a line of its own (Gradescope's answer test)."""
    return f"The derived answer: {_typed(name, fmt)} = {_maths(derived, fmt)}."
