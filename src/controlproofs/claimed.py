"""What a claim's quantities are written with: the claim's symbol table (every name an answer or a
claimed form may use) and a claimed form read from the statement's text or taken from the
derivation's own SymPy objects."""

from __future__ import annotations

from typing import Mapping, Sequence

import sympy as sp

from .analysis.linear import s as laplace_s
from .analysis.reduction import initial_value
from .errors import ExpressionError, ModelError
from .expressions import parse_expression
from .model import ClosedLoop, t


def symbol_table(cid: str, loop: ClosedLoop, derived: Sequence[sp.Basic], parameters: Sequence) -> dict:
    """Name -> symbol for a claim: ``t``, ``s``, the loop's states and their initial values, the
    symbols of the derived quantities and the parameters (which take precedence over an initial
    value of the same name).

    Raises
    ------
    ModelError
        When two different symbols share a name (their assumptions differ).
    """
    table = {x.name: x for x in (initial_value(y) for y in loop.states)}
    found = {t, laplace_s, *loop.states, loop.disturbance, *(p.symbol for p in parameters)}
    for e in derived:
        found |= sp.sympify(e).free_symbols
    named = {}
    for x in found:
        if x.name in named and named[x.name] != x:
            raise ModelError(f"{cid}: two symbols are named {x.name} ({named[x.name].assumptions0} and "
                             f"{x.assumptions0}); use one")
        named[x.name] = x
    table.update(named)
    return dict(sorted(table.items()))



#: The longest claimed form read from text: a derivation's own (a 6th-order stability condition
#: runs to several thousand characters), far beyond what an answer may be.
CLAIMED_LENGTH = 200_000


def _claimed_form(claimed, symbols: Mapping, what: str) -> sp.Basic:
    """A quantity's claimed form: text read by the safe parser (a decimal refused: a claim states
    exact values), or a SymPy object of the derivation's own, its names bound to the claim's
    symbols."""
    if isinstance(claimed, sp.Basic):
        unknown = sorted(x.name for x in claimed.free_symbols if x.name not in symbols)
        if unknown:
            raise ExpressionError(f"{what}: unknown name(s) {', '.join(unknown)} (the claim's symbols: "
                                  f"{', '.join(sorted(symbols))})")
        if claimed.has(sp.Float):
            raise ExpressionError(f"{what}: a claim states exact values, and {sp.sstr(claimed)[:80]} has a float; give "
                                  "the exact form (sp.Rational, sp.sqrt, ...)")
        return claimed.xreplace({x: symbols[x.name] for x in claimed.free_symbols})
    decimals: dict = {}
    expr = parse_expression(claimed, symbols, what, decimals=decimals, max_length=CLAIMED_LENGTH)
    if decimals:
        written = ", ".join(v.text for v in decimals.values())
        raise ExpressionError(f"{what}: a claim states exact values, and {written} is a decimal (read as an answer is, "
                              "it would stand for every value that rounds to it); write the exact form, such as "
                              "1817/5000 or sqrt(64695)/700")
    return expr
