"""The answer judge: a user's answer for a quantity, decided symbolically and checked by
simulation, as the claim's own statement is; the verdict and its evidence.

One judge serves ``check --answer``, ``grade``, the testing API and the claims' own statements:
:func:`judge` decides an expression against the derived value (:mod:`controlproofs.symbolic`) at
the claim's exact points and measures it with the quantity's numeric check at its draws
(:mod:`controlproofs.sampling`). An answer is ``right`` only when proved and not contradicted by
simulation, ``wrong`` when refuted or failed, else ``unproved``. A user's answer is judged in a
bounded child (time and memory, :func:`~controlproofs.limits.run_bounded`).
"""

from __future__ import annotations

import re
import zlib
from dataclasses import replace
from typing import Mapping

import numpy as np
import sympy as sp

from ..analysis.conditions import positives_of
from ..analysis.linear import s as laplace_s
from ..checks import Measurement
from ..draws import DEFAULT_DRAWS, DEFAULT_SEED
from ..sampling import _condition, _exact_point_ok, _Setup, prepare  # noqa: F401 - prepare: imported from here too
from ..identities import brief
from ..symbolic import Decision, Symbolic, decide
from ..symbolic import decide as symbolic_decide
from ..errors import InputError
from .decimals import condition_values, exact_form, judge_precision, list_values, solve_decimals
from .counterexample import first_separating
from .diagnosis import Diagnosis, diagnosis_of
from .reading import Kind
from .verdicts import AnswerVerdict, Grade, Numeric, NumericVerdict


def _sample(setup: _Setup, q) -> list:
    """The draws of ``q``'s numeric check (with its extra draws), and its exact points: made once
    per setup, and kept by it."""
    draws = setup.sample(q.given).draws
    if q.check is None or q.check.draw_factor <= 1:
        return list(draws)
    return list(draws) + setup.extra_draws(q, len(draws) * (q.check.draw_factor - 1))


def _run_numeric(setup: _Setup, q, candidate) -> NumericVerdict:
    claim, seed = setup.claim, setup.seed
    if q.check is None:
        return NumericVerdict(Numeric.SKIPPED, seed=seed)
    samples = _sample(setup, q)
    rngs = [np.random.default_rng([seed, zlib.crc32(claim.id.encode()), i]) for i in range(len(samples))]
    measurements: list[Measurement] = q.check.run(claim.loop, candidate, samples, rngs)

    def point(j: int) -> dict:  # where a measurement was taken: its own point (a boundary), or its draw
        return dict(measurements[j].params) if measurements[j].params else dict(samples[min(j, len(samples) - 1)])

    order = sorted(range(len(measurements)), key=lambda j: -measurements[j].error)
    worst = measurements[order[0]]
    status = Numeric.PASSED if all(m.error <= q.check.tolerance for m in measurements) else Numeric.FAILED
    failures = tuple((point(j), measurements[j].detail) for j in order[:8]
                     if measurements[j].error > q.check.tolerance)
    return NumericVerdict(status, worst.error, q.check.tolerance, len(samples), seed, worst.detail, point(order[0]),
                          q.check.describe(measurements), failures)


def _decide(setup: _Setup, q, expr) -> Decision:
    """The symbolic decision on ``expr`` for ``q``: deterministic given the claim, the seed and the
    draws (which pick the exact points tried), so it is kept in the derivation cache."""
    from ..registry import remember

    claim = setup.claim

    def compute() -> Decision:
        sample = setup.sample(q.given)
        condition = _condition(claim, q.given)
        return decide(expr, q.derived, q.comparison, sample.points, positives_of(condition), laplace_s,
                      claim.loop.states, admissible=lambda point: _exact_point_ok(claim, point, q.given),
                      small=q.small, order=q.order)

    if claim.id not in _registered() or decide is not symbolic_decide:
        # a claim of one's own (nothing to key it by), or a decision procedure replaced (by a test)
        return compute()
    key = ("decide", q.name, sp.srepr(expr), sp.srepr(q.derived), q.comparison.value, sp.srepr(q.given), str(q.small),
           q.order, sp.srepr(claim.region), tuple((p.name, p.low, p.high) for p in claim.parameters),
           sp.srepr(sp.Tuple(*claim.loop.states)), setup.seed, setup.count, tuple(sorted(setup.fixed.items())))
    return remember(claim.id, key, compute)


def _registered() -> tuple:
    from ..registry import claim_ids

    return claim_ids()


def _complex_at(setup: _Setup, q, expr) -> Decision | None:
    """A scalar answer to a real quantity that is complex at an admissible exact point is
    refuted there (the point is the counterexample); None when no point shows it."""
    if q.kind is not Kind.SCALAR or expr == q.derived:  # the derived form itself is as real as it is
        return None
    from ..magnitude import evaluable

    for point in setup.sample(q.given).points[:6]:
        try:
            at_derived, at_expr = sp.sympify(q.derived).xreplace(point), sp.sympify(expr).xreplace(point)
            if not (evaluable(at_derived) and evaluable(at_expr)):
                continue
            derived = complex(sp.N(at_derived))
            value = complex(sp.N(at_expr))
        except (TypeError, ValueError, ZeroDivisionError, AttributeError):
            continue
        if abs(derived.imag) <= 1e-12 * (1 + abs(derived)) and abs(value.imag) > 1e-9 * (1 + abs(value)):
            used = {k: v for k, v in point.items() if k in expr.free_symbols}
            where = ", ".join(f"{k}={v}" for k, v in sorted(used.items(), key=lambda kv: str(kv[0])))
            shown = f"{value.imag:.6g}*I" if abs(value.real) < 1e-12 * abs(value) else f"{value.real:.6g} {value.imag:+.6g}*I"
            return Decision(Symbolic.REFUTED, f"{expr} is complex{' at ' + where if where else ''} (it is "
                            f"{shown}), and {q.name} is real there ({derived.real:.6g})",
                            tuple((str(k), str(v)) for k, v in used.items()), tuple((str(k), v) for k, v in used.items()))
    return None


def _decision(setup: _Setup, q, expr, decimals: Mapping, exact: bool, rtol) -> tuple:
    """``(decision, candidate)``: the symbolic half, and the exact form the simulation checks."""
    as_written = exact_form(expr, decimals)
    decision = _complex_at(setup, q, as_written) or _decide(setup, q, as_written)
    candidate = as_written
    if decimals and decision.status is not Symbolic.PROVED:
        decision, candidate = _judge_decimals(setup, q, expr, decimals, decision, exact, rtol)
    return decision, candidate


def _grade(decision: Decision, numeric: NumericVerdict) -> Grade:
    if decision.status is Symbolic.REFUTED or numeric.status is Numeric.FAILED:
        return Grade.WRONG
    if decision.status is Symbolic.PROVED and numeric.status in (Numeric.PASSED, Numeric.SKIPPED):
        return Grade.RIGHT
    return Grade.UNPROVED


def _reasons(decision: Decision, numeric: NumericVerdict, grade: Grade) -> str:
    reasons = [f"symbolically {decision.status.value}: {decision.reason}"]
    if grade is Grade.UNPROVED and decision.status is not Symbolic.PROVED:
        reasons[0] += (" (consistent with simulation, not proved)" if numeric.status is Numeric.PASSED
                       else " (not proved, and not checked by simulation)")
    if numeric.status is Numeric.UNFINISHED:
        reasons.append(f"numerically unfinished ({numeric.detail})")
    elif numeric.status is not Numeric.SKIPPED:
        where = ", ".join(f"{k}={v:.4g}" for k, v in (numeric.worst or {}).items())
        said = numeric.summary or f"error {numeric.max_error:.3g}, tolerance {numeric.tolerance:.3g}"
        reasons.append(f"numerically {numeric.status.value} (worst at {where}: {numeric.detail}; {said})"
                       if numeric.status is Numeric.FAILED else f"numerically {numeric.status.value} ({said})")
    return "; ".join(reasons)


def _counterexample(setup: _Setup, q, candidate, decision: Decision, numeric: NumericVerdict):
    """The first point that separates the answer from the derived value: the exact point that
    refuted it, then the points where the simulation disagreed (see :mod:`.counterexample`)."""
    candidates = [(dict(decision.point), "symbolic", "")] if decision.point else []
    candidates += [(point, "numeric", detail) for point, detail in numeric.failures]
    return first_separating(candidate, q.derived, candidates)


def judge_candidate(setup: _Setup, q, expr, decimals: Mapping | None = None, exact: bool = False,
                    rtol: float | None = None, typed: str = "", diagnose: bool = True) -> AnswerVerdict:
    """The verdict on ``expr`` (a statement or an answer) for the quantity ``q``, in this process.

    ``decimals`` maps the symbols that stand for the decimals written in the answer to their
    :class:`~controlproofs.expressions.Decimal`: an answer whose form is right is then right to
    the figures given (or within ``rtol``, relative), unless ``exact`` asks for an exact answer.
    A wrong answer carries its diagnosis (unless ``diagnose`` is False) and its counterexample (a
    point that separates it from the derived value, or none).
    """
    decimals = dict(decimals or {})
    decision, candidate = _decision(setup, q, expr, decimals, exact, rtol)
    numeric = _run_numeric(setup, q, candidate)
    return _verdict(setup, q, expr, decimals, decision, candidate, numeric, typed,
                    (lambda: _diagnosis(setup, q, expr, decimals, decision)) if diagnose else (lambda: None))


def _verdict(setup, q, expr, decimals, decision, candidate, numeric, typed, diagnose_it) -> AnswerVerdict:
    grade = _grade(decision, numeric)
    diagnosis = diagnose_it() if grade is Grade.WRONG else None
    counterexample = _counterexample(setup, q, candidate, decision, numeric) if grade is Grade.WRONG else None
    given = _as_written(expr, decimals)
    text = diagnosis.text if isinstance(diagnosis, Diagnosis) else (diagnosis or "")
    return AnswerVerdict(q.name, given, grade, _reasons(decision, numeric, grade), decision, numeric, text,
                         typed or given, counterexample, diagnosis if isinstance(diagnosis, Diagnosis) else None,
                         candidate, q.derived)


def _as_written(expr, decimals: Mapping) -> str:
    """The answer as read, its decimals as they were written."""
    return str(sp.sympify(expr).xreplace({m: sp.Symbol(d.text) for m, d in decimals.items()})) if decimals else str(expr)


def _judge_decimals(setup: _Setup, q, expr, decimals: dict, decision: Decision, exact: bool, rtol):
    """``(decision, candidate)`` for an answer with decimals that is not the derived value as
    written: right to its figures when its form is right and each decimal rounds to the exact
    value it stands for (the candidate simulated is then that exact form)."""
    points = setup.sample(q.given).points
    if q.kind is Kind.SCALAR:
        values = solve_decimals(expr, q.derived, decimals, points)
    elif q.kind is Kind.CONDITION:  # decimals in a condition or a list of roots: read at their figures too
        values = condition_values(expr, q.derived, decimals, _condition(setup.claim, q.given))
    else:
        values = list_values(expr, q.derived, decimals, points)
    if values is None:
        return decision, exact_form(expr, decimals)
    form = sp.sympify(expr).xreplace(values)
    proved = _decide(setup, q, form)
    if proved.status is not Symbolic.PROVED:
        return decision, exact_form(expr, decimals)
    shown = form if sp.count_ops(form) < 40 else q.derived
    if exact:
        return Decision(Symbolic.REFUTED, f"an exact answer is asked for, and {_as_written(expr, decimals)} is not "
                        f"exact (it stands for {shown})", decision.counterexample, decision.point), exact_form(expr, decimals)
    precision = judge_precision(decimals, values, rtol)
    if precision.right:
        return Decision(Symbolic.PROVED, f"{precision.reason} (its form is {shown}, as SymPy shows)"), form
    return Decision(Symbolic.REFUTED, f"{precision.reason}; its form {shown} is right", decision.counterexample,
                    decision.point), \
        exact_form(expr, decimals)


def _diagnosis(setup: _Setup, q, expr, decimals: Mapping, decision: Decision) -> Diagnosis | None:
    """What is wrong with a wrong answer (see :mod:`.diagnosis`), at the claim's exact points. An
    answer whose form is right and a decimal wrong says so; otherwise its decimals are read at
    the figures written."""
    from ..sampling import _condition

    if decimals and "its form" in decision.reason and "is right" in decision.reason:
        wrong = decision.reason.split("; its form")[0]
        figure = re.search(r"wrong in the \w+ figure", wrong)
        return Diagnosis("decimal", "the right form, with a decimal wrong: " + wrong.split(": ", 1)[-1],
                         ("the right form, with a decimal " + (figure.group(0) if figure else "wrong"),))
    written = sp.sympify(expr).xreplace({m: sp.Float(d.value, d.figures + 1) for m, d in decimals.items()})
    sample = setup.sample(q.given)
    points = list(sample.points)
    # the point that refuted the answer shows the diagnosis first (a condition SymPy refuted at a
    # point the sample does not hold, as for a cited condition with a square root)
    names = {str(x): x for x in sp.sympify(written).free_symbols | sp.sympify(q.derived).free_symbols}
    try:
        found = {names[k]: sp.Rational(v) for k, v in decision.counterexample if k in names}
    except (TypeError, ValueError):
        found = {}
    if found:
        points.insert(0, {**(points[0] if points else {}), **found})
    if q.kind is Kind.CONDITION:  # a boundary is where >= and > differ
        from ..symbolic import boundary_points

        points += boundary_points([written, q.derived], points,
                                  lambda point: _exact_point_ok(setup.claim, point, q.given))
    try:
        return diagnosis_of(written, q.derived, positives_of(_condition(setup.claim, q.given)), points)
    except Exception:  # noqa: BLE001 - a diagnosis that cannot be made is simply not given
        return None


def _answer_text(name, given) -> None:
    if not isinstance(name, str):
        raise TypeError(f"the quantity name must be text, not {type(name).__name__}")
    if not isinstance(given, str):
        raise TypeError(f"the answer for {name} must be text, not {type(given).__name__}")


def parse_answer(setup: _Setup, name: str, given: str, readings: list | None = None) -> tuple:
    """``(q, expr, decimals)``: the quantity, the answer as read and its decimals (kept as symbols,
    see :mod:`.decimals`). ``name = value`` is read as ``value``; where the text used the notes'
    notation (``k_1`` for ``k1``), ``readings`` (when given) says how it was read."""
    claim = setup.claim
    _answer_text(name, given)
    q = claim.quantity(name)
    text = _without_name(name, given)  # "bound = D/k_p" names its quantity
    decimals = {}
    expr = claim.parse(text, f"answer {name}", q.kind, decimals, readings)
    return q, expr, decimals


def _without_name(name: str, given: str) -> str:
    return re.sub(rf"^\s*{re.escape(name)}\s*=(?!=)", "", given, count=1)


def typed_text(name: str, given: str) -> str:
    """What a user typed for ``name``, as feedback echoes it: ``name =``, a comment, invisible and
    control characters and extra space taken off, and at most 200 characters.

    >>> typed_text("bound", " bound =  D/(k_p*(1 + k_d)) # mine")
    'D/(k_p*(1 + k_d))'
    """
    import unicodedata

    text = _without_name(name, given).split("#", 1)[0]
    text = "".join(ch for ch in text if unicodedata.category(ch) not in ("Cc", "Cf", "Co", "Cn", "Zl", "Zp")
                   or ch in "\t\n")
    text = " ".join(text.split())
    return text if len(text) <= 200 else text[:197] + "..."


def validate_answers(claim, seed: int = DEFAULT_SEED, draws: int = DEFAULT_DRAWS,
                     fixed: Mapping[str, float] | None = None, answers: Mapping[str, str] | None = None) -> None:
    """Raise the input error :func:`check_claim` would raise, without checking anything."""
    setup = prepare(claim, seed, draws, fixed)
    for name, text in (answers or {}).items():
        parse_answer(setup, name, text)


def check_answer(claim, name: str, given: str, seed: int = DEFAULT_SEED, draws: int = DEFAULT_DRAWS,
                 fixed: Mapping[str, float] | None = None, exact: bool = False,
                 rtol: float | None = None, diagnose: bool = True) -> AnswerVerdict:
    """Check a user's expression for the quantity ``name`` of ``claim``, as the claim's own is checked.

    Raises
    ------
    InputError
        On an unknown quantity, a malformed, unsafe or meaningless expression (of another kind
        than the quantity, not finite, complex where the quantity is real), a bad ``seed``,
        ``draws`` or ``fixed``.
    TypeError
        When an argument is not of the documented type.

    A decimal answer is judged at the figures it was written with, unless ``exact`` asks for an
    exact one or ``rtol`` sets a relative tolerance. A wrong answer is diagnosed (what kind of
    mistake it is) unless ``diagnose`` is False: where only the verdict is wanted, the diagnosis is
    work no one reads; the grade, the reasons and the counterexample are the same either way.

    Examples
    --------
    >>> from controlproofs.registry import get_claim
    >>> check_answer(get_claim("first-order/p/ultimate-bound"), "bound", "D/(2*k_p)", draws=2).grade.value
    'wrong'
    """
    setup = prepare(claim, seed, draws, fixed)
    _check_tolerance(exact, rtol)
    if not isinstance(diagnose, bool):
        raise TypeError(f"diagnose: True or False, not {type(diagnose).__name__}")
    readings = []
    q, expr, decimals = parse_answer(setup, name, given, readings)
    return judge_answer(setup, q, expr, decimals, exact, rtol, typed_text(name, given), tuple(readings), diagnose)


def _check_tolerance(exact, rtol) -> None:
    if not isinstance(exact, bool):
        raise TypeError(f"exact: True or False, not {type(exact).__name__}")
    if rtol is not None and (isinstance(rtol, bool) or not isinstance(rtol, (int, float)) or not 0 < rtol < 1):
        raise InputError(f"rtol {rtol!r}: a relative tolerance between 0 and 1 (1e-3)")


def judge_answer(setup: _Setup, q, expr, decimals: Mapping | None = None, exact: bool = False,
                 rtol: float | None = None, typed: str = "", readings: tuple = (),
                 diagnose: bool = True) -> AnswerVerdict:
    """A user's answer judged in a bounded child, one stage at a time, each with its own budget:
    the verdict's symbolic half (:data:`~controlproofs.limits.VERDICT_SECONDS`), the simulations
    (:data:`~controlproofs.limits.NUMERIC_SECONDS`) and, for a wrong answer, the diagnosis
    (:data:`~controlproofs.limits.DIAGNOSIS_SECONDS`), under a memory limit. A stage that runs out
    of time says so and leaves what came before it: a symbolic decision that ran out is
    ``unproved``, simulations that ran out leave the symbolic verdict (a proof unchecked by
    simulation is ``unproved``), a diagnosis that ran out is not given, nor one that ``diagnose``
    (False) does not ask for.

    The stages share one child, each under its own alarm there, the child itself stopped at
    :data:`~controlproofs.limits.ANSWER_SECONDS`: where it is (a stage that never yields to its
    alarm, or runs out of memory), the stages it finished stand, the one it was in ran out, and
    those after it did not run.
    """
    import tempfile

    from ..forks import CHECK_IMPORTS
    from ..limits import ANSWER_SECONDS, LimitError, forks_children, run_bounded

    decimals = dict(decimals or {})
    _sample(setup, q)  # here, once for every answer to the claim: each child inherits the draws
    arguments = (setup, q, expr, decimals, exact, rtol, typed, tuple(readings), diagnose)
    if not forks_children():
        return _judge_stages(*arguments)
    with tempfile.TemporaryFile() as progress:  # the stages the child finished, should it be stopped
        try:
            return run_bounded(_judge_stages, *arguments, progress, seconds=ANSWER_SECONDS,
                               what=f"judging the answer {q.name} = {brief(expr)}", imports=CHECK_IMPORTS)
        except LimitError as err:
            return _stopped(progress, "memory" in str(err), setup, q, expr, decimals, typed, readings)


def _record(progress, stage: str, value) -> None:
    """One finished stage, appended to ``progress`` (a pickle each: the stream delimits them)."""
    from ..pickling import dumps

    if progress is not None:
        progress.write(dumps((stage, value)))
        progress.flush()


def _undecided(expr, decimals: Mapping, within: str) -> tuple:
    """``(decision, candidate)`` of a symbolic decision that ran out of ``within``."""
    return Decision(Symbolic.UNPROVED, f"SymPy could not decide within {within}"), exact_form(expr, decimals)


def _unfinished(setup: _Setup, detail: str) -> NumericVerdict:
    """The numeric half of simulations that did not finish, ``detail`` saying why."""
    return NumericVerdict(Numeric.UNFINISHED, draws=setup.count, seed=setup.seed, detail=detail)


def _stopped(progress, out_of_memory: bool, setup: _Setup, q, expr, decimals: dict, typed: str,
             readings: tuple) -> AnswerVerdict:
    """The verdict of a judging child that was stopped, from the stages it recorded as finished (a
    record cut short by the stop is not one)."""
    import pickle

    from ..limits import MEMORY_BYTES, NUMERIC_SECONDS, VERDICT_SECONDS

    progress.seek(0)
    done = {}
    while True:
        try:
            stage, value = pickle.load(progress)
        except (EOFError, pickle.UnpicklingError):
            break
        done[stage] = value
    def within(seconds: float) -> str:  # what the stage that was running ran out of
        return f"{MEMORY_BYTES / 2 ** 30:.3g} GiB of memory" if out_of_memory else f"{seconds:g} s"

    if "decision" not in done:
        decision, candidate = _undecided(expr, decimals, within(VERDICT_SECONDS))
        numeric = _unfinished(setup, "the simulations did not run: the symbolic decision did not end")
    else:
        decision, candidate = done["decision"]
        numeric = done.get("numeric") or _unfinished(
            setup, f"the simulations did not finish within {within(NUMERIC_SECONDS)}")
    return replace(_verdict(setup, q, expr, decimals, decision, candidate, numeric, typed, lambda: None),
                   readings=tuple(readings))


def _judge_stages(setup: _Setup, q, expr, decimals: dict, exact: bool, rtol, typed: str, readings: tuple,
                  diagnose: bool, progress=None) -> AnswerVerdict:
    """The stages of :func:`judge_answer`, each bounded (in a bounded child: under its own alarm),
    each finished one recorded in ``progress``."""
    from ..forks import SIMULATION_IMPORTS
    from ..limits import DIAGNOSIS_SECONDS, NUMERIC_SECONDS, VERDICT_SECONDS, LimitError, run_bounded

    what = f"judging the answer {q.name} = {brief(expr)}"
    try:
        decision, candidate = run_bounded(_decision, setup, q, expr, decimals, exact, rtol, seconds=VERDICT_SECONDS,
                                          what=what)
    except LimitError:
        decision, candidate = _undecided(expr, decimals, f"{VERDICT_SECONDS:g} s")
    _record(progress, "decision", (decision, candidate))
    try:
        numeric = run_bounded(_run_numeric, setup, q, candidate, seconds=NUMERIC_SECONDS, what=f"simulating {what}",
                              imports=SIMULATION_IMPORTS)
    except LimitError:
        numeric = _unfinished(setup, f"the simulations did not finish within {NUMERIC_SECONDS:g} s")
    _record(progress, "numeric", numeric)

    def diagnosed():
        if not diagnose:
            return None
        try:
            return run_bounded(_diagnosis, setup, q, expr, decimals, decision, seconds=DIAGNOSIS_SECONDS,
                               what=f"diagnosing {what}")
        except LimitError:
            return None

    return replace(_verdict(setup, q, expr, decimals, decision, candidate, numeric, typed, diagnosed),
                   readings=tuple(readings))
