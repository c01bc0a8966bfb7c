"""Set a lecture's words against the exact analysis: equal, smaller, decreasing.

Each function returns an :class:`AuditEntry`, data the notes show beside the derivation: the
reading of the lecture's words, the two results compared, whether the words hold (True, False
or None when SymPy cannot decide) and why.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from .conditions import is_positive_given, positives_of, simplify_given


@dataclass(frozen=True)
class AuditEntry:
    reading: str
    lecture: sp.Basic
    exact: sp.Basic
    holds: bool | None
    explanation: str


def audit_equal(reading: str, lecture: sp.Expr, exact: sp.Expr, region: sp.Basic = sp.true) -> AuditEntry:
    """Does the lecture's result equal the exact one? Reports their ratio when not."""
    ratio = simplify_given(exact / lecture, positives_of(region))
    holds = ratio == 1
    text = "they are equal" if holds else f"exact / lecture = {ratio}, not 1"
    return AuditEntry(reading, lecture, exact, holds, text)


def audit_smaller(reading: str, candidate: sp.Expr, reference: sp.Expr, when: sp.Basic) -> AuditEntry:
    """Is ``candidate`` smaller than ``reference`` wherever ``when`` holds?"""
    ratio = simplify_given(candidate / reference, positives_of(when))
    holds = is_positive_given(1 - ratio, positives_of(when))
    text = f"the ratio is {ratio}, " + ("below 1" if holds else "not shown below 1") + f" for {when}"
    return AuditEntry(reading, candidate, reference, holds, text)


def audit_decreasing(reading: str, expr: sp.Expr, var: sp.Symbol, region: sp.Basic) -> AuditEntry:
    """Does ``expr`` fall as ``var`` grows, inside ``region``?"""
    slope = simplify_given(sp.diff(expr, var), positives_of(region))
    holds = is_positive_given(-slope, positives_of(region))
    text = f"d/d{var} = {slope}, " + ("negative" if holds else "not shown negative") + f" for {region}"
    return AuditEntry(reading, expr, slope, holds, text)


def audit_holds_at(reading: str, condition: sp.Basic, values: dict) -> AuditEntry:
    """Does ``condition`` hold at ``values`` (for example a tuning rule)? Reports what it reduces to."""
    reduced = sp.simplify(condition.subs(values))
    holds = True if reduced is sp.true else False if reduced is sp.false else None
    text = f"at {', '.join(f'{k} = {v}' for k, v in values.items())} it reduces to {reduced}"
    return AuditEntry(reading, condition, reduced, holds, text)
