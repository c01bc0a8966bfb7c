"""The assertions on claims, answers, conditions, bounds and trajectories (see :mod:`controlproofs.testing`)."""

from __future__ import annotations

import math
import textwrap
from typing import Mapping, Sequence

import numpy as np
import sympy as sp

from ..prose import plain

__all__ = ["ClaimFailure", "assert_answer", "assert_bound", "assert_claim", "assert_equivalent", "assert_hurwitz",
           "assert_trajectory"]


class ClaimFailure(AssertionError):
    """A teaching assertion that does not hold; the message is the explanation."""


#: The run's feedback level when a call names none (the pytest option ``--claims-feedback`` sets it).
FEEDBACK = [None]


def feedback_level(feedback=None):
    """The :class:`~controlproofs.policy.Level` of a call: its own, else the run's (the pytest
    option, then ``CONTROLPROOFS_FEEDBACK``), else ``counterexample``."""
    import os

    from ..policy import Level, read_level

    chosen = feedback if feedback is not None else FEEDBACK[0] or os.environ.get("CONTROLPROOFS_FEEDBACK")
    return Level.COUNTEREXAMPLE if chosen in (None, "") else read_level(chosen, "feedback")


def _fail(lines: Sequence[str]) -> None:
    __tracebackhide__ = True  # pytest shows the message, not this library's frames
    raise ClaimFailure("\n".join(textwrap.fill(line, 110, subsequent_indent="    ") if len(line) > 110 else line
                                 for line in lines))


def _claim(cid, what: str = "cid"):
    from ..claims import Claim
    from ..registry import get_claim

    if isinstance(cid, Claim):
        return cid
    if not isinstance(cid, str):
        raise TypeError(f"{what}: a claim id (text such as 'first-order/p/closed-loop') or a Claim, not "
                        f"{type(cid).__name__} {cid!r:.60}")
    return get_claim(cid)


def _text(value, what: str) -> str:
    if not isinstance(value, str):
        raise TypeError(f"{what}: text, not {type(value).__name__} {value!r:.60}")
    return value


def _numbers(values, what: str, optional: bool = False) -> dict:
    """A mapping of names to finite numbers, checked."""
    if values is None and optional:
        return {}
    if not isinstance(values, Mapping):
        raise TypeError(f"{what}: a mapping of names to numbers such as {{'k_p': 2.0}}, not {type(values).__name__}")
    out = {}
    for name, value in values.items():
        if not isinstance(name, str):
            raise TypeError(f"{what}: names are text, not {type(name).__name__} {name!r}")
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) or \
                not math.isfinite(value):
            raise TypeError(f"{what}[{name!r}]: a finite number, not {type(value).__name__} {value!r:.60}")
        out[name] = float(value)
    return out


def _loop(loop, what: str = "loop"):
    from ..model import ClosedLoop

    if not isinstance(loop, ClosedLoop):
        raise TypeError(f"{what}: a ClosedLoop (close_loop(...), or a claim's .loop), not {type(loop).__name__}")
    return loop


# --- claims and answers ---------------------------------------------------------------------------


def assert_claim(cid, *, seed: int = 0, draws: int = 5, **fixed):
    """The claim ``cid`` (an id or a :class:`~controlproofs.Claim`) holds, symbolically and by
    simulation, with ``fixed`` parameters (``k_p=2``) and the others drawn. Returns the verdict."""
    __tracebackhide__ = True
    from ..claims import check_claim
    from ..render import render_check_entry
    from ..report import verdict_dict

    verdict = check_claim(_claim(cid), seed, draws, _numbers(fixed, "fixed parameters"))
    if not verdict.passed:
        _fail([f"claim {verdict.claim.id} does not hold: {plain(verdict.claim.statement)}",
               *render_check_entry(verdict_dict(verdict)).rstrip().splitlines()])
    return verdict


def assert_answer(cid, quantity: str, expr, *, seed: int = 0, draws: int = 5, allow_unproved: bool = False,
                  exact: bool = False, rtol: float | None = None, feedback=None, **fixed):
    """``expr`` (text or a SymPy expression) is right for ``quantity`` of claim ``cid``: proved
    equal to the derived result on the admissible region and confirmed by simulation. Returns
    the :class:`~controlproofs.claims.AnswerVerdict`. A failure says what ``feedback`` (a
    :class:`~controlproofs.policy.Level`, see :func:`feedback_level`) lets a student see."""
    __tracebackhide__ = True
    from ..answers import Grade, check_answer
    from ..policy import Level, Policy, feedback_lines

    claim = _claim(cid)
    _text(quantity, "quantity")
    if not isinstance(expr, (str, sp.Basic, int, float)) or isinstance(expr, bool):
        raise TypeError(f"expr: text or a SymPy expression, not {type(expr).__name__} {expr!r:.60}")
    level = feedback_level(feedback)
    answer = check_answer(claim, quantity, expr if isinstance(expr, str) else str(expr), seed, draws,
                          _numbers(fixed, "fixed parameters"), exact=exact, rtol=rtol)
    if answer.grade is Grade.RIGHT or (answer.grade is Grade.UNPROVED and allow_unproved):
        return answer
    q = claim.quantity(quantity)
    head = f"{claim.id}: the answer {quantity} = {answer.typed} is {answer.grade.value.upper()}"
    hint = ["  SymPy could neither prove nor refute it (pass allow_unproved=True to accept that)"] \
        if answer.grade is Grade.UNPROVED else []
    if level < Level.ANSWER:  # what a student may read: never the derived value
        _fail([head] + hint + ["  " + line for line in feedback_lines(answer, Policy(level), echo=False)])
    lines = [head, f"  expected (derived): {quantity} = {q.derived}",
             f"  given:              {quantity} = {answer.typed}"]
    lines += hint
    if answer.symbolic is not None:
        lines.append(f"  symbolic: {answer.symbolic.status.value}: {answer.symbolic.reason}")
    if answer.diagnosis:
        lines.append(f"  diagnosis: {answer.diagnosis}")
    n = answer.numeric
    if n is not None:
        lines.append(f"  numeric: {n.status.value}: {n.summary or n.detail}")
    c = answer.counterexample
    if c is not None:
        shown = ", ".join(f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}" for k, v in c.point)
        lines.append(f"  counterexample: at {shown}: the answer {_said(c.answer)}, the derived value {_said(c.derived)}"
                     + (f" ({c.evidence})" if c.evidence else ""))
    _fail(lines)


def _said(value) -> str:
    if isinstance(value, bool):
        return "holds" if value else "does not hold"
    if isinstance(value, tuple):
        return "is [" + ", ".join(f"{v.real:.6g}" if abs(v.imag) < 1e-14 else f"{v:.6g}" for v in value) + "]"
    return f"is {value.real:.6g}" if abs(value.imag) <= 1e-14 * (1 + abs(value)) else f"is {value:.6g}"


# --- expressions and conditions --------------------------------------------------------------------


def _as_expr(value, symbols: Mapping | None, what: str, decimals: dict | None = None):
    """A SymPy object from ``value``: as it is, or text parsed by the safe parser with ``symbols``
    (by default each name a real symbol; with ``decimals``, decimals kept as written)."""
    from ..expressions import parse_with_names

    if isinstance(value, (bool, sp.logic.boolalg.BooleanAtom)):
        return sp.true if value else sp.false
    if isinstance(value, sp.Basic):
        return value
    if isinstance(value, (int, float)):
        return sp.nsimplify(value)
    if not isinstance(value, str):
        raise TypeError(f"{what}: a SymPy expression or text, not {type(value).__name__}")
    parsed = parse_with_names(value, what, symbols, decimals)
    from ..errors import ExpressionError
    from ..expressions import is_condition

    if isinstance(parsed, sp.Tuple) and any(is_condition(e) or isinstance(e, sp.Tuple) for e in parsed):
        raise ExpressionError(f"{what}: a list of expressions (eigenvalues, roots) is compared, not a list of "
                              "conditions or lists")
    return parsed


def _region_of(assumptions) -> sp.Basic:
    if assumptions is None:
        return sp.true
    if isinstance(assumptions, str):
        return _as_expr(assumptions, None, "assumptions")
    if isinstance(assumptions, (list, tuple, set)):
        return sp.And(*[_region_of(a) for a in assumptions])
    return sp.sympify(assumptions)


def _rational_points(symbols, region: sp.Basic, count: int = 40, seed: int = 0) -> list:
    """Exact points (small rationals of either sign, positive where a symbol is) in ``region``."""
    rng = np.random.default_rng(seed)
    points, tries = [], 0
    while len(points) < count and tries < 50 * count:
        tries += 1
        point = {}
        for x in symbols:
            value = sp.Rational(int(rng.integers(1, 64)), int(rng.integers(1, 16)))
            point[x] = value if x.is_positive or x.is_nonnegative or rng.random() < 0.5 else -value
        truth = region.xreplace(point) if region is not sp.true else sp.true
        if truth is sp.true:
            points.append(point)
    return points


def _boundary_points(condition: sp.Basic, region: sp.Basic, seed: int = 1) -> list:
    """Exact points on each boundary of ``condition`` (a relation made an equality, solved for one
    symbol with the others at small rationals): where ``>`` and ``>=`` differ."""
    from ..analysis.conditions import relational_atoms
    from ..checks.base import _boundary_roots

    out = []
    for base in _rational_points(sorted(condition.free_symbols, key=str), region, count=3, seed=seed):
        for rel in relational_atoms(condition):
            g = rel.lhs - rel.rhs
            for x in sorted(g.free_symbols, key=str):
                for root in _boundary_roots(g, x):
                    value = root.xreplace({k: v for k, v in base.items() if k != x})
                    if value.is_real and (not x.is_positive or value.is_positive):
                        out.append({**base, x: value})
    return out


def _show(point: Mapping) -> str:
    return ", ".join(f"{k}={v}" for k, v in sorted(point.items(), key=lambda kv: str(kv[0])))


def assert_equivalent(a, b, assumptions=None, *, symbols: Mapping | None = None, allow_unproved: bool = False,
                      exact: bool = False, rtol: float | None = None, feedback=None):
    """``a`` and ``b`` are the same wherever ``assumptions`` hold (a condition such as
    ``"k_p > 0"``, or a list of them): expressions as expressions, equations and inequalities and
    their ``&``/``|``/``~`` combinations as conditions (the same set of points: ``2*x = 4`` is
    ``x = 2``, ``x**2 > 4`` is ``(x > 2) | (x < -2)``), ``True``/``False`` as conditions that
    always or never hold, lists as multisets. Text is read as students type it (``k_p > 0,
    k_i > 0``, ``√``, ``π``); its decimals are judged at the figures written, unless ``exact`` or
    ``rtol`` say otherwise. A difference is shown at an exact point, with what is wrong, as far
    as ``feedback`` allows (see :func:`feedback_level`: ``b`` is the expected value, shown only at
    ``"answer"``). Returns True when proved (None when unproved and allowed)."""
    __tracebackhide__ = True
    from ..analysis.conditions import positives_of
    from ..answers.counterexample import first_separating
    from ..answers.decimals import condition_values, exact_form, judge_precision, list_values, solve_decimals
    from ..expressions import is_condition
    from ..policy import Level, counterexample_line
    from ..symbolic import Comparison, Symbolic, brief, decide

    level = feedback_level(feedback)

    region = _region_of(assumptions)
    decimals_a, decimals_b = {}, {}
    a, b = _as_expr(a, symbols, "a", decimals_a), _as_expr(b, symbols, "b", decimals_b)
    b = exact_form(b, decimals_b)
    if is_condition(a) != is_condition(b) or isinstance(a, sp.Tuple) != isinstance(b, sp.Tuple):
        kinds = lambda e: "a condition" if is_condition(e) else "a list" if isinstance(e, sp.Tuple) else "an expression"  # noqa: E731
        _fail([f"not equivalent: {a} is {kinds(a)} and {b} is {kinds(b)}"])
    comparison = (Comparison.CONDITION if is_condition(a) else Comparison.MULTISET if isinstance(a, sp.Tuple)
                  else Comparison.EXPRESSION)
    free = sorted((a.free_symbols | b.free_symbols) - set(decimals_a), key=str)
    points = _boundary_points(region, sp.true) + _rational_points(free, region) if region is not sp.true \
        else _rational_points(free, region)
    positive = positives_of(region)
    admissible = (lambda point: region.xreplace(point) is sp.true) if region is not sp.true else None
    written = exact_form(a, decimals_a)
    decision = decide(written, b, comparison, points, positive, admissible=admissible)
    where = f" where {brief(region)}" if region is not sp.true else ""

    def shown() -> tuple:
        """The answer and the expected value as a failure shows them: printed only for a failure
        (a proved identity of thousands of terms is not printed only to be cut short)."""
        return brief(_written(a, decimals_a)), brief(b) if level >= Level.ANSWER else "the expected value"

    if decision.status is not Symbolic.PROVED and decimals_a:
        values = (solve_decimals(a, b, decimals_a, points) if comparison is Comparison.EXPRESSION else
                  condition_values(a, b, decimals_a, region) if comparison is Comparison.CONDITION else
                  list_values(a, b, decimals_a, points))
        if values is not None and decide(a.xreplace(values), b, comparison, points, positive).status is Symbolic.PROVED:
            if exact:
                shown_a, expected = shown()
                _fail([f"not exact: {shown_a} is {expected}{where} only to the figures given, and an exact "
                       "answer is asked for"])
            precision = judge_precision(decimals_a, values, rtol)
            if precision.right:
                return True
            shown_a, expected = shown()
            _fail([f"not equivalent{where}: " + (precision.reason if level >= Level.ANSWER else
                                                  "the form is right but a decimal is not"),
                   f"  {shown_a} has the form of {expected}"])
    if decision.status is Symbolic.PROVED:
        return True
    if decision.status is Symbolic.REFUTED:
        shown_a, expected = shown()
        lines = [f"not equivalent: {shown_a} and {expected} differ{where}"]
        if level >= Level.ANSWER:
            lines.append(f"  {decision.reason}")
        found = _bounded_diagnosis(written, b, positive, points) if level >= Level.DIAGNOSIS else None
        if found is not None:
            lines.append(f"  diagnosis: {found.text}" if level >= Level.ANSWER else
                         "  what is wrong: " + "".join(str(p) if isinstance(p, str) else _plain_part(p)
                                                      for p in found.hint))
        c = first_separating(written, b, [(dict(decision.point), "symbolic", "")]) if decision.point else None
        if c is not None and Level.COUNTEREXAMPLE <= level < Level.ANSWER:
            lines.append("  " + counterexample_line(c, ""))
        _fail(lines)
    if allow_unproved:
        return None
    shown_a, expected = shown()
    _fail([f"unproved: SymPy could not show {shown_a} = {expected}{where}"] +
          ([f"  {decision.reason}"] if level >= Level.ANSWER else []))


def _plain_part(part) -> str:
    from .. import mathtext

    return mathtext.point(part) if isinstance(part, dict) else mathtext.text(part)


def _bounded_diagnosis(answer, derived, positive, points):
    """The diagnosis of a wrong answer, within its own time (None when it runs out)."""
    from ..answers.diagnosis import diagnosis_of
    from ..limits import DIAGNOSIS_SECONDS, LimitError, run_bounded

    try:
        return run_bounded(diagnosis_of, answer, derived, positive, points, seconds=DIAGNOSIS_SECONDS,
                           what="the diagnosis")
    except LimitError:
        return None


def _written(expr, decimals: Mapping) -> str:
    return str(sp.sympify(expr).xreplace({m: sp.Symbol(d.text) for m, d in decimals.items()}))


def assert_hurwitz(poly_or_matrix, condition, *, s: sp.Symbol | None = None, region=None, symbols: Mapping | None = None):
    """The polynomial (in ``s``) or the characteristic polynomial of the matrix has all its roots
    in the open left half-plane exactly when ``condition`` holds (Routh-Hurwitz, decided
    symbolically with every parameter of either sign; ``region`` restricts them). A difference
    is shown at a point, with the roots there."""
    __tracebackhide__ = True
    from ..analysis.conditions import condition_clauses, positives_of
    from ..analysis.linear import derive_hurwitz, s as laplace_s
    from ..analysis.conditions import clauses_imply

    s = s or laplace_s
    where = _region_of(region)
    if isinstance(poly_or_matrix, sp.MatrixBase):
        poly = (s * sp.eye(poly_or_matrix.rows) - poly_or_matrix).det()
    else:
        poly = _as_expr(poly_or_matrix, dict(symbols or {}, s=s), "polynomial")
    # the condition's names are the polynomial's symbols (whatever assumptions either was made with)
    names = {x.name: x for x in poly.free_symbols}
    expected = _as_expr(condition, {**names, **dict(symbols or {})}, "condition")
    expected = expected.xreplace({x: names[x.name] for x in expected.free_symbols if x.name in names})
    derived = derive_hurwitz(sp.expand(poly), region=where)["hurwitz"]
    positives = positives_of(where)
    same = (clauses_imply(condition_clauses(derived, positives), condition_clauses(expected, positives))
            and clauses_imply(condition_clauses(expected, positives), condition_clauses(derived, positives)))
    if same:
        return derived
    free = sorted((poly.free_symbols | expected.free_symbols) - {s}, key=str)
    tried = _rational_points(free, where, count=200)
    # a point on the conditions' boundary names only some symbols: the others take a rational point's values
    edges = [{**tried[0], **point} for point in _boundary_points(sp.And(derived, expected), where)] if tried else []
    for point in edges + tried:
        said, truth = expected.xreplace(point), derived.xreplace(point)
        if said in (sp.true, sp.false) and truth in (sp.true, sp.false) and said != truth:
            roots = np.roots([complex(c) for c in sp.Poly(poly.xreplace(point), s).all_coeffs()])
            _fail([f"the Hurwitz condition of {poly} is not {expected}",
                   f"  derived (Routh-Hurwitz): {derived}",
                   f"  at {_show(point)} the condition says {'stable' if said else 'unstable'}, but the roots are "
                   f"{', '.join(f'{r:.4g}' for r in roots)}"])
    _fail([f"unproved: could not show that {poly} is Hurwitz exactly when {expected}",
           f"  derived (Routh-Hurwitz): {derived}; no point tried tells them apart"])


# --- trajectories ----------------------------------------------------------------------------------


def _state(loop, state) -> str:
    names = [x.name for x in loop.states]
    if not isinstance(state, str) or state not in names:
        raise ValueError(f"state: one of {', '.join(names)}, not {state!r:.60}")
    return state


def _disturbance(d, params: Mapping):
    from ..model import t

    if isinstance(d, str):
        return _as_expr(d, {"t": t, **{n: sp.Symbol(n, real=True) for n in params}}, "disturbance")
    if isinstance(d, bool) or not isinstance(d, (int, float, sp.Basic)):
        raise TypeError(f"a disturbance: a number, text or a SymPy expression in t, not {type(d).__name__} {d!r:.60}")
    return sp.sympify(d)


def _at(signal: sp.Basic, params: Mapping) -> str:
    """A disturbance with the parameters' values put in: ``D*sin(3*t) (= 1.0*sin(3*t))``."""
    values = {x: params[x.name] for x in signal.free_symbols if x.name in params}
    return f"{signal} (= {signal.xreplace(values)})" if values else str(signal)


def assert_bound(loop, state: str, bound, params: Mapping[str, float], disturbances: Sequence = (0,), *,
                 x0: Mapping[str, float] | None = None, t_settle: float | None = None, window: float = 20.0,
                 rtol: float = 1e-6, tight: bool = False):
    """``limsup |state| <= bound`` along the loop under each of ``disturbances`` (numbers, SymPy
    expressions or text in ``t`` and the parameters), at ``params``: measured after ``t_settle``
    (default 20 over the slowest decay rate) over ``window`` more. With ``tight``, some
    disturbance must also reach the bound (to ``rtol``). Returns the largest value measured.
    A violation names the parameters, the disturbance, the time and by how much."""
    __tracebackhide__ = True
    from ..checks.base import SETTLE, candidate_value, slowest_rate
    from ..simulation import simulate_loop

    loop = _loop(loop)
    _state(loop, state)
    params = _numbers(params, "params")
    if isinstance(disturbances, (str, sp.Basic, int, float)) or not isinstance(disturbances, Sequence):
        raise TypeError(f"disturbances: a list of disturbances such as [0, 'D', 'D*sin(3*t)'], not "
                        f"{type(disturbances).__name__} {disturbances!r:.60} (wrap one in a list)")
    if not disturbances:
        raise ValueError("disturbances: give at least one")
    if not isinstance(bound, (str, sp.Basic, int, float)) or isinstance(bound, bool):
        raise TypeError(f"bound: text, a number or a SymPy expression, not {type(bound).__name__}")
    if isinstance(bound, str):
        bound = _as_expr(bound, {n: sp.Symbol(n, real=True) for n in params}, "bound")
    limit = candidate_value(sp.sympify(bound), params).real if not isinstance(bound, (int, float)) else float(bound)
    start = SETTLE / slowest_rate(loop, params) if t_settle is None else t_settle
    worst = (-math.inf, None, None)
    for d in disturbances:
        signal = _disturbance(d, params)
        traj = simulate_loop(loop, params, x0, signal, start + window, 4001)
        tail = traj.t >= start
        values = np.abs(np.asarray(traj[state])[tail])
        j = int(np.argmax(values))
        if values[j] > worst[0]:
            worst = (float(values[j]), signal, float(traj.t[tail][j]))
        if values[j] > limit * (1 + rtol) + 1e-12:
            _fail([f"the bound |{state}| <= {bound} (= {limit:.6g}) is violated",
                   f"  at parameters {', '.join(f'{k}={v:g}' for k, v in params.items())}, under d = {_at(signal, params)}:",
                   f"  |{state}| = {values[j]:.6g} at t = {traj.t[tail][j]:.6g}, above the bound by "
                   f"{values[j] - limit:.3g} ({(values[j] - limit) / max(abs(limit), 1e-12):.3g} relative)"])
    if tight and worst[0] < limit * (1 - rtol):
        _fail([f"the bound |{state}| <= {bound} (= {limit:.6g}) holds but is not reached: the largest |{state}| "
               f"after t = {start:.4g} is {worst[0]:.6g} (under d = {_at(worst[1], params)}, at t = {worst[2]:.6g}), "
               f"{(limit - worst[0]) / max(abs(limit), 1e-12):.3g} below it"])
    return worst[0]


def assert_trajectory(loop, formula, params: Mapping[str, float], x0: Mapping[str, float] | None = None,
                      disturbance=0, *, state: str | None = None, t_end: float = 10.0, samples: int = 401,
                      rtol: float = 1e-6):
    """The closed-form ``formula`` (an expression in ``t``, the parameters and the initial values
    ``x1_0``, ...) is the loop's solution for ``state`` (default: the first), to ``rtol`` of the
    solution's size. Returns the largest difference. A difference names the time and its size."""
    __tracebackhide__ = True
    from ..model import t
    from ..simulation import compile_expression, simulate_loop

    loop = _loop(loop)
    state = _state(loop, state or loop.states[0].name)
    params = _numbers(params, "params")
    x0 = _numbers(x0, "x0", optional=True)
    signal = _disturbance(disturbance, params)
    traj = simulate_loop(loop, params, x0, signal, t_end, samples)
    values = {**params, **{f"{k}_0": v for k, v in x0.items()}}
    expr = _as_expr(formula, {"t": t, **{n: sp.Symbol(n, real=True) for n in values}}, "formula") \
        if isinstance(formula, str) else sp.sympify(formula)
    names = sorted(s.name for s in expr.free_symbols if s.name != "t")
    missing = [n for n in names if n not in values]
    if missing:
        raise ValueError(f"the formula uses {', '.join(missing)}, which have no value")
    fn = compile_expression(expr.xreplace({s: sp.Symbol(s.name) for s in expr.free_symbols}),
                            [sp.Symbol("t")] + [sp.Symbol(n) for n in names], vectorized=True)
    expected = np.broadcast_to(fn(traj.t, *[values[n] for n in names]), traj.t.shape)
    error = np.abs(np.asarray(traj[state]) - expected)
    scale = max(float(np.max(np.abs(traj[state]))), 1e-12)
    j = int(np.argmax(error))
    if error[j] > rtol * scale:
        _fail([f"{state}(t) = {formula} is not the solution",
               f"  at parameters {', '.join(f'{k}={v:g}' for k, v in params.items())}, from {x0 or 'the default start'}, "
               f"under d = {signal}:",
               f"  at t = {traj.t[j]:.6g} the simulation gives {traj[state][j]:.6g}, the formula {expected[j]:.6g}: "
               f"off by {error[j]:.3g} ({error[j] / scale:.3g} of the solution's size, tolerance {rtol:g})"])
    return float(error[j])
