"""How students type and paste maths, read into the parser's syntax (:mod:`controlproofs.expressions`).

Typography (U+2212 minus, ``×``, ``π``, ``√``, superscript powers, Greek letters), absolute values
as bars (``|x|``), the notes' notation where it is unambiguous (``k_1`` for ``k1``, ``x_{1,0}``
for ``x1_0``), products written side by side (``2h``, ``2 k_p``, ``k_p v``), the operators as a
reader binds them (``^``, ``&``, ``|``, ``~``, ``=``), and brackets checked with their place named.
Nothing here evaluates anything: it rewrites text for :mod:`ast`.
"""

from __future__ import annotations

import io
import itertools
import re
import tokenize
from typing import Mapping

import sympy as sp

from .errors import ExpressionError

#: Functions a user expression may call (``ln`` is ``log``; the reciprocal and hyperbolic
#: functions and their inverses as students write them).
FUNCTIONS = {
    "sqrt": sp.sqrt, "exp": sp.exp, "log": sp.log, "ln": sp.log, "sin": sp.sin, "cos": sp.cos, "tan": sp.tan,
    "sec": sp.sec, "csc": sp.csc, "cot": sp.cot, "asin": sp.asin, "acos": sp.acos, "atan": sp.atan,
    "asec": sp.asec, "acsc": sp.acsc, "acot": sp.acot, "arcsin": sp.asin, "arccos": sp.acos, "arctan": sp.atan,
    "sinh": sp.sinh, "cosh": sp.cosh, "tanh": sp.tanh, "sech": sp.sech, "csch": sp.csch, "coth": sp.coth,
    "asinh": sp.asinh, "acosh": sp.acosh, "atanh": sp.atanh, "asech": sp.asech, "acsch": sp.acsch,
    "acoth": sp.acoth, "arcsinh": sp.asinh, "arccosh": sp.acosh, "arctanh": sp.atanh,
    "Abs": sp.Abs, "abs": sp.Abs, "sign": sp.sign, "Max": sp.Max, "Min": sp.Min, "Eq": sp.Eq, "Ne": sp.Ne,
    "re": sp.re, "im": sp.im, "Heaviside": sp.Heaviside,
}
#: Constants a user expression may name (``True``/``False``: a condition that always or never holds).
CONSTANTS = {"pi": sp.pi, "E": sp.E, "I": sp.I, "oo": sp.oo, "True": sp.true, "False": sp.false}

#: Pasted typography, as it is meant.
_TYPOGRAPHY = {"\u2212": "-", "\u2013": "-", "\u00d7": "*", "\u00b7": "*", "\u22c5": "*", "\u2219": "*",
               "\u00f7": "/", "\u2215": "/", "\u2264": "<=", "\u2265": ">=", "\u2260": "!=", "\u2227": "&",
               "\u2228": "|", "\u00ac": "~", "\u221e": "oo", "\u03c0": "pi", "\u2192": "->", "\u00a0": " "}
#: Greek letters typed as letters, read as their names.
_GREEK = {"\u03b1": "alpha", "\u03b2": "beta", "\u03b3": "gamma", "\u03b4": "delta", "\u03b5": "epsilon",
          "\u03b6": "zeta", "\u03b7": "eta", "\u03b8": "theta", "\u03ba": "kappa", "\u03bb": "lambda",
          "\u03bc": "mu", "\u03bd": "nu", "\u03be": "xi", "\u03c1": "rho", "\u03c3": "sigma", "\u03c4": "tau",
          "\u03c6": "phi", "\u03d5": "phi", "\u03c7": "chi", "\u03c8": "psi", "\u03c9": "omega"}
_SUPERSCRIPT = {"\u2070": "0", "\u00b9": "1", "\u00b2": "2", "\u00b3": "3", "\u2074": "4", "\u2075": "5",
                "\u2076": "6", "\u2077": "7", "\u2078": "8", "\u2079": "9", "\u207b": "-", "\u207a": "+"}
_SUBSCRIPT = {chr(0x2080 + i): str(i) for i in range(10)}


def read_typed(text: str) -> str:
    """Text as students type and paste it, in the parser's syntax: U+2212 minus, ``×`` and ``·``,
    ``π``, ``√x`` and ``√(x + 1)``, superscript powers (``k²``), subscript digits (``k₁``), Greek
    letters, ``≤ ≥ ≠``, ``&&`` and ``||``.

    >>> read_typed("2\u00b7\u03c0/\u221a(k\u2081) \u2212 x\u00b2")
    '2*pi/sqrt(k1) - x**(2)'
    """
    out = text
    for letter, name in list(_GREEK.items()) + [("\u03c0", "pi"), ("\u221e", "oo")]:
        # a letter alone (τ), in a name (τ_1), or after a number or a bracket (2π is 2*pi)
        out = re.sub(rf"(?<=[0-9.)]){letter}", f"*{name}", out)
        out = out.replace(letter, name)
    for typed, meant in _TYPOGRAPHY.items():
        out = out.replace(typed, meant)
    out = out.replace("&&", "&").replace("||", "|")
    out = "".join(_SUBSCRIPT.get(ch, ch) for ch in out)
    # superscripts: a run of them is one exponent, k²³ is k**(23), x⁻¹ is x**(-1)
    pieces, run = [], ""
    for ch in out + "\0":
        if ch in _SUPERSCRIPT:
            run += _SUPERSCRIPT[ch]
            continue
        if run:
            pieces.append(f"**({run})")
            run = ""
        pieces.append(ch)
    out = "".join(pieces[:-1])
    # the square root sign: √(...) and √name or √number
    result, i = [], 0
    while i < len(out):
        if out[i] == "\u221a":
            before = "".join(result).rstrip()
            if before and (before[-1].isalnum() or before[-1] in "_)"):
                result.append("*")  # 2√k is 2*sqrt(k)
            j = i + 1
            if j < len(out) and out[j] == "(":
                result.append("sqrt")
            else:
                k = j
                while k < len(out) and (out[k].isalnum() or out[k] in "_."):
                    k += 1
                result.append(f"sqrt({out[j:k]})")
                i = k
                continue
            i = j
            continue
        result.append(out[i])
        i += 1
    return "".join(result)

def _absolute_bars(text: str, what: str = "expression") -> str:
    """``|x|`` as ``Abs(x)``: a bar where an operand is due opens an absolute value, and a bar after
    an operand closes the one open; any other bar is "or" (``x = y | x = -y``)."""
    if "|" not in text:
        return text
    out, open_bars = [], 0
    for ch in text:
        if ch != "|":
            out.append(ch)
            continue
        before = "".join(out).rstrip()
        after_operand = bool(before) and (before[-1].isalnum() or before[-1] in "_)].'")
        if not after_operand:
            out.append(" Abs(")
            open_bars += 1
        elif open_bars:
            out.append(")")
            open_bars -= 1
        else:
            out.append("|")
    if open_bars:
        raise ExpressionError(f"{what}: cannot read {_clip(text)!r}: an absolute value opened with '|' is never closed")
    return "".join(out)


#: Operators rewritten before parsing, so that they bind as a reader means.
_REWRITE = {"^": "**", "&": "and", "|": "or", "~": "not"}


def _clip(text: str, size: int = 60) -> str:
    text = " ".join(text.split())
    return text if len(text) <= size else text[:size - 3] + "..."


_OPENING, _CLOSING = "([{", ")]}"


def _check_brackets(text: str, what: str) -> None:
    """Brackets that do not pair, named with their place in the text as typed."""
    stack = []
    for i, ch in enumerate(text):
        if ch in _OPENING:
            stack.append((ch, i))
        elif ch in _CLOSING:
            if not stack:
                raise ExpressionError(f"{what}: cannot read {_clip(text)!r}: the {ch!r} at character {i + 1} closes no "
                                      "bracket")
            opening, where = stack.pop()
            if _OPENING.index(opening) != _CLOSING.index(ch):
                raise ExpressionError(f"{what}: cannot read {_clip(text)!r}: the {ch!r} at character {i + 1} does not "
                                      f"match the {opening!r} at character {where + 1}")
    if stack:
        opening, where = stack[-1]
        raise ExpressionError(f"{what}: cannot read {_clip(text)!r}: unclosed bracket: the {opening!r} at character "
                              f"{where + 1} is never closed")


def _syntax_words(err: SyntaxError, source: str, typed: str = "") -> str:
    """Python's syntax error in the project's words, with the place it names (the last character
    typed, where the text stops short)."""
    offset = max((err.offset or 1) - 1, 0)
    end = source.rstrip()
    if offset >= len(end) or end[-1:] in "+-*/^=<>,&|(" or end.endswith((" and", " or", " not")):
        last = (typed or end).rstrip()
        shown = last.split()[-1] if last.endswith(("and", "or", "not")) else last[-1:]
        return f"it ends with {shown!r}, where more is needed" if end else "it is empty"
    near = source[offset:offset + 12].strip() or source[max(offset - 12, 0):].strip()
    return f"something is missing or extra near {near!r} (an operator between two terms?)"


_KEYWORDS = {"and", "or", "not", "in", "is", "if", "else", "for", "lambda", "None", "True", "False"}


def _spellings(name: str) -> list:
    """A name's other spellings with and without underscores between its parts (``k_1``: ``k1``)."""
    parts = name.split("_")
    if len(parts) > 5 or len(parts) < 2 or not all(parts):
        return []
    out = []
    for joins in itertools.product(("", "_"), repeat=len(parts) - 1):
        spelled = parts[0] + "".join(j + p for j, p in zip(joins, parts[1:]))
        if spelled != name:
            out.append(spelled)
    return out


def _alias(name: str, symbols: Mapping, readings: list) -> str:
    """``name`` as a known symbol's name where it is one spelled otherwise, unambiguously."""
    if name in symbols or name in CONSTANTS or name in FUNCTIONS or name in _KEYWORDS:
        return name
    found = [c for c in _spellings(name) if c in symbols]
    if len(found) == 1:
        readings.append(f"{name} as {found[0]}")
        return found[0]
    return name


def _subscripted_names(text: str, symbols: Mapping, readings: list) -> str:
    """``x_{1,0}`` and ``k_{p}`` as the symbols they typeset (``x1_0``, ``k_p``), where one matches."""
    def replace(match):
        letters, inside = match.group(1), [p for p in re.split(r"[,\s]+", match.group(2)) if p]
        spelled = letters + "_" + "_".join(inside)
        found = list(dict.fromkeys(c for c in [spelled] + _spellings(spelled) if c in symbols))
        if len(found) == 1:
            readings.append(f"{match.group(0)} as {found[0]}")
            return found[0]
        return match.group(0)

    return re.sub(r"\b([A-Za-z]+)_\{([A-Za-z0-9,\s]+)\}", replace, text)


def _operand_end(tok) -> bool:
    """Whether a token ends an operand (a number, a name of a value, a closing bracket)."""
    if tok is None:
        return False
    if tok.type == tokenize.NUMBER:
        return True
    if tok.type == tokenize.NAME:
        return tok.string not in _KEYWORDS and tok.string not in FUNCTIONS
    return tok.type == tokenize.OP and tok.string in ")]"


def _operand_start(tok, previous, symbols) -> bool:
    """Whether a token after an operand starts another that multiplies it (``2h``, ``2 k_p``,
    ``k_p v``, ``2(1 + k)``, ``k_p(1 + k_d)`` for a symbol ``k_p``, ``2 sqrt(k)``)."""
    if tok.type == tokenize.NAME:  # an unknown name is then named as such
        return tok.string not in _KEYWORDS
    if tok.type == tokenize.OP and tok.string == "(":
        return previous.type != tokenize.NAME or previous.string in symbols or previous.string in CONSTANTS
    return False


def _rewrite_operators(text: str, what: str, symbols: Mapping | None = None, readings: list | None = None) -> str:
    """``^`` as ``**``, ``&``/``|``/``~`` as ``and``/``or``/``not``, ``=`` as ``==`` (an answer
    assigns nothing: ``2*x = 4`` is an equation), a product written by juxtaposition with its
    ``*``, names spelled otherwise as the symbols they are; comments and line breaks dropped."""
    symbols = symbols if symbols is not None else {}
    readings = readings if readings is not None else []
    out = []
    try:
        brackets, previous = [], None
        for tok in tokenize.generate_tokens(io.StringIO(text.strip()).readline):
            if tok.type == tokenize.NAME:
                name = _alias(tok.string, symbols, readings)
                if name != tok.string:
                    tok = tok._replace(string=name)
            if _operand_end(previous) and _operand_start(tok, previous, symbols) and \
                    not (previous.type == tokenize.NUMBER and tok.type == tokenize.NUMBER):
                out.append("*")
            if tok.type == tokenize.OP and tok.string in "([{":
                called = tok.string == "(" and previous is not None and previous.type == tokenize.NAME and \
                    previous.string not in symbols and previous.string not in CONSTANTS
                brackets.append("call" if called else tok.string)
            elif tok.type == tokenize.OP and tok.string in ")]}" and brackets:
                brackets.pop()
            if tok.type not in (tokenize.NL, tokenize.NEWLINE, tokenize.COMMENT):
                previous = tok
            if tok.type == tokenize.OP and tok.string in _REWRITE:
                out.append(f" {_REWRITE[tok.string]} ")
            elif tok.type == tokenize.OP and tok.string == "=" and (not brackets or brackets[-1] != "call"):
                out.append(" == ")  # an answer assigns nothing: an equation (a keyword argument is refused)
            elif tok.type in (tokenize.COMMENT, tokenize.NL, tokenize.NEWLINE, tokenize.INDENT, tokenize.DEDENT,
                              tokenize.ENDMARKER):
                continue
            elif tok.type == tokenize.ERRORTOKEN and not tok.string.isspace():
                raise ExpressionError(f"{what}: unexpected character {tok.string!r}")
            else:
                out.append(tok.string)
    except (tokenize.TokenError, IndentationError, SyntaxError):
        raise ExpressionError(f"{what}: not a valid expression (unbalanced brackets or quotes)") from None
    return " ".join(out).strip()
