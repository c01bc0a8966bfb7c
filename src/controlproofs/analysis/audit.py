"""Set a lecture's words against the exact analysis: equal, smaller, decreasing.

Each function returns an :class:`AuditEntry`, data the notes show beside the derivation: the
reading of the lecture's words, the two results compared, whether the words hold (True, False
or None when SymPy cannot decide) and why.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from ..prose import maths, plain
from .conditions import is_positive_given, positives_of, simplify_given


@dataclass(frozen=True)
class AuditEntry:
    """One reading of a lecture's words set against the exact analysis.

    ``reading`` says what is read into the words (prose, maths between dollars); ``lecture`` and
    ``exact`` are the two results compared and ``labels`` name them as the notes show them
    (``("the lecture", "exact")``, ``("PD", "P at the same decay rate")``); ``holds`` is True,
    False, or None when SymPy cannot decide; ``explanation`` says why, in prose.

    Examples
    --------
    The lecture's reading of the PD bound, against the exact one:

    >>> import controlproofs as cp
    >>> entry = cp.get_claim("first-order/pd/ultimate-bound").audit[0]
    >>> entry.reading
    'worst case: the bound is $D/k_p$ scaled by $1/(1 + k_d)$'
    >>> entry.lecture, entry.exact, entry.holds
    (D/(k_p*(k_d + 1)), D/k_p, False)
    >>> entry.labels
    ('the lecture', 'exact')
    """

    reading: str
    lecture: sp.Basic
    exact: sp.Basic
    holds: bool | None
    explanation: str
    labels: tuple = ("as stated", "exact")


def audit_equal(reading: str, lecture: sp.Expr, exact: sp.Expr, region: sp.Basic = sp.true,
                labels: tuple = ("the lecture", "exact")) -> AuditEntry:
    """Does the lecture's result equal the exact one? Reports their ratio when not.

    >>> k = sp.Symbol("k", positive=True)
    >>> audit_equal("the bound is $1/k$", 1 / k, 2 / k).explanation
    'exact over the lecture is $2$, not 1'
    """
    ratio = simplify_given(exact / lecture, positives_of(region))
    holds = ratio == 1
    text = "they are equal" if holds else f"{plain(labels[1])} over {plain(labels[0])} is {maths(ratio)}, not 1"
    return AuditEntry(reading, lecture, exact, holds, text, tuple(labels))


def audit_smaller(reading: str, candidate: sp.Expr, reference: sp.Expr, when: sp.Basic,
                  labels: tuple = ("this one", "the one compared")) -> AuditEntry:
    """Is ``candidate`` smaller than ``reference`` wherever ``when`` holds?

    >>> k = sp.Symbol("k", real=True)
    >>> audit_smaller("halved", 1 / (2 * k), 1 / k, k > 0).explanation
    'the ratio is $1/2$, below 1 for $k > 0$'
    """
    ratio = simplify_given(candidate / reference, positives_of(when))
    holds = is_positive_given(1 - ratio, positives_of(when))
    text = f"the ratio is {maths(ratio)}, " + ("below 1" if holds else "not shown below 1") + f" for {maths(when)}"
    return AuditEntry(reading, candidate, reference, holds, text, tuple(labels))


def audit_decreasing(reading: str, expr: sp.Expr, var: sp.Symbol, region: sp.Basic,
                     labels: tuple | None = None) -> AuditEntry:
    """Does ``expr`` fall as ``var`` grows, inside ``region``? The entry shows ``expr`` and its
    derivative in ``var``.

    >>> k = sp.Symbol("k", real=True)
    >>> audit_decreasing("falls", 1 / k, k, k > 0).explanation
    'negative for $k > 0$'
    """
    slope = simplify_given(sp.diff(expr, var), positives_of(region))
    holds = is_positive_given(-slope, positives_of(region))
    text = ("negative" if holds else "not shown negative") + f" for {maths(region)}"
    return AuditEntry(reading, expr, slope, holds, text,
                      tuple(labels) if labels else ("the quantity", f"its derivative in {maths(var)}"))


def audit_holds_at(reading: str, condition: sp.Basic, values: dict,
                   labels: tuple = ("the condition", "at these values")) -> AuditEntry:
    """Does ``condition`` hold at ``values`` (for example a tuning rule)? Reports what it reduces to.

    >>> k = sp.Symbol("k", positive=True)
    >>> audit_holds_at("k = 2 is enough", k > 1, {k: 2}).explanation
    'at $k = 2$ the condition holds'
    """
    reduced = sp.simplify(condition.subs(values))
    holds = True if reduced is sp.true else False if reduced is sp.false else None
    at = ", ".join(maths(sp.Eq(k, v, evaluate=False)) for k, v in values.items())
    said = {True: "the condition holds", False: "the condition fails"}.get(holds, f"it reduces to {maths(reduced)}")
    with sp.evaluate(False):  # shown with the values put in, before it is decided
        substituted = condition.xreplace({k: sp.sympify(v) for k, v in values.items()})
    return AuditEntry(reading, condition, substituted, holds, f"at {at} {said}", tuple(labels))
