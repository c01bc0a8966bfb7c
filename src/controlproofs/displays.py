"""Displayed equations that fit the page: an equation or sum too wide for a line of the notes'
LaTeX is broken after ``=`` and between its terms, in the typesetter's notation and order."""

from __future__ import annotations

import re

import sympy as sp

from .typeset import _Latex, _rate_names, latex


#: A display wider than this many characters of LaTeX source is split at its top-level terms.
SPLIT_CHARS = 110


def _width(tex: str) -> int:
    """A rough printed width of LaTeX source: commands count as one character, braces as none."""
    tex = re.sub(r"\\(left|right|frac|sqrt|operatorname|mathrm|dot|cdot|quad)\b", "", tex)
    tex = re.sub(r"\\[A-Za-z]+", "x", tex)
    return len(re.sub(r"[{}\s]", "", tex))


def _terms(expr) -> list:
    if isinstance(expr, sp.Add):
        return list(sp.Add.make_args(expr))
    return [expr]


def tex_display(expr) -> str:
    """The LaTeX body of a displayed equation that fits the page: an equation or sum too wide
    for a line is broken after ``=`` and between its terms (``aligned``); the notes' macro
    ``\\cpfit`` scales what still does not fit, as a last resort."""
    expr = sp.sympify(expr)
    whole = latex(expr)
    if _width(whole) <= SPLIT_CHARS:
        return whole
    if isinstance(expr, sp.Equality):
        lhs, rhs = latex(expr.lhs), expr.rhs
    else:
        lhs, rhs = None, expr
    terms = _terms(rhs)
    if len(terms) < 2:
        return whole if lhs is None else rf"\begin{{aligned}}{lhs} &= {latex(rhs)}\end{{aligned}}"
    names = _rate_names(expr)
    lines, current = [], ""
    for term in terms:
        piece = _Latex({"symbol_names": names}).doprint(term)
        if current and not piece.startswith("-"):
            piece = "+ " + piece
        if current and _width(current + piece) > SPLIT_CHARS * 0.7:
            lines.append(current)
            current = piece
        else:
            current = f"{current} {piece}".strip()
    lines.append(current)
    first = f"{lhs} &= " if lhs is not None else "& "
    rows = [first + lines[0]] + [r"&\quad " + line for line in lines[1:]]
    return r"\begin{aligned}" + r" \\ ".join(rows) + r"\end{aligned}"
