"""Parse user text (``--answer``, ``--disturbance``) into SymPy, safely.

``sympify`` and ``parse_expr`` evaluate Python, so user text never reaches them. Instead the
text is tokenised, three operators are given the meaning a reader gives them, and the text is
parsed by :mod:`ast`; the tree is rebuilt node by node into SymPy objects, allowing only
numbers, the symbols the caller names, arithmetic, comparisons joined by ``&``, ``|`` and ``~``,
lists (of eigenvalues) and the functions in :data:`FUNCTIONS`. Floats become exact rationals
(``0.5`` is ``1/2``), so symbolic comparisons stay exact.

What a reader means, not what Python binds:

- ``^`` is a power and binds as ``**`` does (``k_p^2 + 1`` is ``k_p**2 + 1``);
- ``&`` and ``|`` join conditions and bind more loosely than comparisons
  (``k_p > 0 & k_i > 0`` is ``(k_p > 0) & (k_i > 0)``), ``~`` negates one.

Work that could run away is refused while parsing: a number too large to write down
(``((9**64)**64)**64``), an exponent over :data:`MAX_EXPONENT`, a tower of powers or of ``exp``,
a power of a sum that would expand to more than :data:`MAX_TERMS` terms.
"""

from __future__ import annotations

import ast
import io
import itertools
import math
import operator
import re
import tokenize
from dataclasses import dataclass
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

def _absolute_bars(text: str) -> str:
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
    return "".join(out)


MAX_LENGTH = 1000
#: Nesting depth; a flat chain ``a + b + c + ...`` counts as one level.
MAX_DEPTH = 40
MAX_EXPONENT = 64
#: Decimal digits of the largest number an expression may contain (numerator or denominator).
MAX_DIGITS = 100
#: Terms a power of a sum may expand to.
MAX_TERMS = 10_000
#: Levels of exponentiation (``exp``, or a power with a symbolic exponent) one inside another.
MAX_TOWER = 2

_BINARY = {
    ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv,
    ast.Pow: operator.pow,
}
_COMPARE = {ast.Lt: sp.Lt, ast.LtE: sp.Le, ast.Gt: sp.Gt, ast.GtE: sp.Ge, ast.Eq: sp.Eq, ast.NotEq: sp.Ne}
#: Operators rewritten before parsing, so that they bind as a reader means.
_REWRITE = {"^": "**", "&": "and", "|": "or", "~": "not"}
_FAMILY = {ast.Add: "sum", ast.Sub: "sum", ast.Mult: "product", ast.Div: "product"}
#: How many arguments each function takes (SymPy's own take options positionally, so this matters).
_ARITY = {"Max": (1, 16), "Min": (1, 16), "Eq": (2, 2), "Ne": (2, 2), "log": (1, 2)}


def is_condition(x) -> bool:
    """A relational or a logical combination of them (a SymPy ``Symbol`` is also a ``Boolean``)."""
    return isinstance(x, (sp.core.relational.Relational, sp.logic.boolalg.BooleanFunction,
                          sp.logic.boolalg.BooleanAtom))


def _not_scalar(x) -> bool:
    return isinstance(x, sp.Tuple) or is_condition(x)


@dataclass(frozen=True)
class Decimal:
    """A decimal number as written (``1.5708``): its exact value and its significant figures."""

    text: str
    value: sp.Rational
    figures: int


def _figures(text: str) -> int:
    """Significant figures of a decimal as written: ``1.5708`` 5, ``0.0012`` 2, ``1.50`` 3, ``2e-3`` 1."""
    mantissa = text.lower().split("e")[0].lstrip("+-")
    digits = mantissa.replace(".", "").lstrip("0")
    return max(len(digits), 1)


def parse_expression(text: str, symbols: Mapping[str, sp.Symbol], what: str = "expression",
                     decimals: dict | None = None, readings: list | None = None) -> sp.Basic:
    """Parse ``text`` into a SymPy object using only ``symbols``, numbers and :data:`FUNCTIONS`.

    Parameters
    ----------
    text : str
        For example ``"D/(2*k_p)"``, ``"[I*sqrt(k), -I*sqrt(k)]"`` or ``"k_p > 0 & k_i > 0"``.
    symbols : mapping of str to Symbol or Expr
        The names the expression may use, bound to the caller's symbols (with their assumptions);
        a name bound to an expression (a definition, ``K = D + eta``) stands for it.
    what : str
        How to name the expression in an error message (``"answer bound"``).
    decimals : dict, optional
        When given, each decimal number written in the text stands in the result for a symbol of
        its own, and this dict maps that symbol to its :class:`Decimal` (the figures it was
        written with), so that an answer can be judged at the precision it was written with.
        Without it, a decimal is the exact rational it spells (``0.5`` is ``1/2``).
    readings : list, optional
        When given, each place where the text was read in another notation than the symbols'
        (``k_1`` for ``k1``, ``x_{1,0}`` for ``x1_0``) is appended to it as ``"k_1 as k1"``.

    The notation of the notes is read where it is unambiguous: a subscripted name that matches one
    symbol (``k_1``, ``x_{1,0}``), a product written as a juxtaposition of numbers, names and
    brackets (``2h``, ``2 k_p``, ``k_p v``, ``k_p(1 + k_d)`` when ``k_p`` is a symbol), and a
    leading ``=`` (``=D/k_p``).

    Raises
    ------
    ExpressionError
        On a syntax error, an unknown name, a call of anything not in :data:`FUNCTIONS`, an
        attribute, subscript, keyword or string, a number that is not finite or too large, an
        exponent over :data:`MAX_EXPONENT`, or text longer than :data:`MAX_LENGTH`.

    Examples
    --------
    >>> k_p = sp.Symbol("k_p", positive=True)
    >>> parse_expression("D/(2*k_p)", {"k_p": k_p, "D": sp.Symbol("D", positive=True)})
    D/(2*k_p)
    >>> parse_expression("k_p^2 + 1", {"k_p": k_p})
    k_p**2 + 1
    >>> parse_expression("__import__('os')", {})  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    controlproofs.errors.ExpressionError: expression: '__import__' is not an allowed function (allowed: sqrt, ...)
    """
    if not isinstance(text, str):
        raise ExpressionError(f"{what}: expected text, not {type(text).__name__}")
    if not text.strip():
        raise ExpressionError(f"{what}: empty expression")
    if len(text) > MAX_LENGTH:
        raise ExpressionError(f"{what}: longer than {MAX_LENGTH} characters")
    text = re.sub(r"^\s*=(?!=)", "", text, count=1)  # "=D/k_p", as a spreadsheet's user types it
    if not text.strip():
        raise ExpressionError(f"{what}: empty expression")
    readings = readings if readings is not None else []
    typed = _subscripted_names(_absolute_bars(read_typed(text.split("#", 1)[0])), symbols, readings)
    if not typed.strip():
        raise ExpressionError(f"{what}: empty expression")
    _check_brackets(typed, what)
    source = _rewrite_operators(typed, what, symbols, readings)
    try:
        tree = ast.parse(source, mode="eval")
    except SyntaxError as err:
        raise ExpressionError(f"{what}: cannot read {_clip(text)!r}: {_syntax_words(err, source)}") from None
    except (ValueError, MemoryError, RecursionError):
        raise ExpressionError(f"{what}: cannot read {_clip(text)!r}: it is nested too deeply") from None
    readings[:] = list(dict.fromkeys(readings))
    result = _Builder(symbols, what, decimals, source).build(tree.body, 0)
    if isinstance(result, sp.Tuple) and result and all(is_condition(e) for e in result):
        result = sp.And(*result)  # a comma between comparisons means "and"
    return result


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


def _syntax_words(err: SyntaxError, source: str) -> str:
    """Python's syntax error in the project's words, with the place it names."""
    offset = max((err.offset or 1) - 1, 0)
    end = source.rstrip()
    if offset >= len(end) or end[-1:] in "+-*/^=<>,&|(" or end.endswith((" and", " or", " not")):
        return f"it ends with {end.split()[-1]!r}, where more is needed" if end else "it is empty"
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


def _digits(x: sp.Rational) -> int:
    p, q = abs(int(x.p)), int(x.q)
    return max(len(str(p)) if p < 10 ** MAX_DIGITS else MAX_DIGITS + 1, len(str(q)) if q < 10 ** MAX_DIGITS else MAX_DIGITS + 1)


def _tower(expr: sp.Basic) -> int:
    """Levels of exponentiation one inside another (``exp(exp(x))`` is 2)."""
    best = 0
    stack = [(expr, 0)]
    while stack:
        node, level = stack.pop()
        if isinstance(node, sp.exp) or (isinstance(node, sp.Pow) and not node.exp.is_number):
            level += 1
            best = max(best, level)
        stack.extend((a, level) for a in node.args)
    return best


class _Builder:
    def __init__(self, symbols: Mapping[str, sp.Basic], what: str, decimals: dict | None = None, source: str = ""):
        self.symbols = dict(symbols)
        self.what = what
        self.decimals = decimals
        self.source = source
        self.exponent = 0  # inside an exponent a decimal is the exact number it spells (k**0.5 is sqrt(k))

    def fail(self, message: str):
        raise ExpressionError(f"{self.what}: {message}")

    def build(self, node: ast.AST, depth: int):
        if depth > MAX_DEPTH:
            self.fail(f"nested deeper than {MAX_DEPTH} levels")
        if isinstance(node, ast.Constant):
            if isinstance(node.value, bool):
                return sp.true if node.value else sp.false
            return self._number(node.value, ast.get_source_segment(self.source, node) or repr(node.value))
        if isinstance(node, ast.Name):
            if node.id in self.symbols:
                return self.symbols[node.id]
            if node.id in CONSTANTS:
                return CONSTANTS[node.id]
            known = ", ".join(sorted(self.symbols)) or "none"
            self.fail(f"unknown name {node.id!r} (known symbols: {known})")
        if isinstance(node, ast.UnaryOp):
            operand = self.build(node.operand, depth + 1)
            if isinstance(node.op, (ast.USub, ast.UAdd)) and _not_scalar(operand):
                sign = "-" if isinstance(node.op, ast.USub) else "+"
                self.fail(f"a sign {sign!r} takes an expression, not {'a list' if isinstance(operand, sp.Tuple) else 'a condition'}"
                          + (" (negate a condition with ~ or not)" if is_condition(operand) else ""))
            if isinstance(node.op, ast.USub):
                return self._checked(-operand)
            if isinstance(node.op, ast.UAdd):
                return operand
            if isinstance(node.op, ast.Not):
                return self._logic(sp.Not, [operand])
            self.fail("unsupported unary operator")
        if isinstance(node, ast.BinOp):
            return self._binary(node, depth)
        if isinstance(node, ast.BoolOp):
            values = [self.build(v, depth + 1) for v in node.values]
            return self._logic(sp.And if isinstance(node.op, ast.And) else sp.Or, values)
        if isinstance(node, ast.Compare):
            terms = [self.build(node.left, depth + 1)] + [self.build(c, depth + 1) for c in node.comparators]
            relations = []
            for op, a, b in zip(node.ops, terms, terms[1:]):
                if type(op) not in _COMPARE:
                    self.fail(f"unsupported comparison {type(op).__name__}")
                if _not_scalar(a) or _not_scalar(b):
                    self.fail("a comparison takes two expressions, not conditions or lists")
                try:
                    relations.append(_COMPARE[type(op)](a, b))
                except TypeError as err:
                    self.fail(f"cannot compare {a} and {b} ({_plain_message(err)})")
            return sp.And(*relations)
        if isinstance(node, (ast.List, ast.Tuple)):
            return sp.Tuple(*(self.build(e, depth + 1) for e in node.elts))
        if isinstance(node, ast.Call):
            return self._call(node, depth)
        self.fail(f"{type(node).__name__} is not allowed in an expression")

    def _number(self, value, written: str = ""):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(f"only numbers are allowed as constants, not {value!r}")
        if isinstance(value, float) and not math.isfinite(value):
            self.fail("a number is not finite (too large to be a float)")
        number = sp.Integer(value) if isinstance(value, int) else sp.Rational(repr(value))
        number = self._checked(number)
        if isinstance(value, float) and self.decimals is not None and not self.exponent and not number.is_Integer:
            written = written.strip() or repr(value)
            mark = sp.Dummy(f"decimal{len(self.decimals)}", real=True)
            self.decimals[mark] = Decimal(written, number, _figures(written))
            return mark
        return number

    def _checked(self, value):
        """Refuse a number too large to handle (a size limit on the result, not on the text)."""
        if isinstance(value, sp.Rational) and _digits(value) > MAX_DIGITS:
            self.fail(f"a number with more than {MAX_DIGITS} digits")
        return value

    def _binary(self, node: ast.BinOp, depth: int):
        op = _BINARY.get(type(node.op))
        if op is None:
            self.fail(f"unsupported operator {type(node.op).__name__}")
        family = _FAMILY.get(type(node.op))
        # a flat chain a + b + c (or a*b*c) is one level, however long
        chained = family is not None and isinstance(node.left, ast.BinOp) and _FAMILY.get(type(node.left.op)) == family
        left = self.build(node.left, depth if chained else depth + 1)
        if op is operator.pow:
            self.exponent += 1
        try:
            right = self.build(node.right, depth + 1)
        finally:
            if op is operator.pow:
                self.exponent -= 1
        for side in (left, right):
            if _not_scalar(side):
                self.fail("arithmetic takes expressions, not conditions or lists")
        if op is operator.pow:
            self._check_power(left, right)
        try:
            result = op(left, right)
        except (TypeError, ValueError, ZeroDivisionError) as err:
            self.fail(f"cannot combine {left} and {right} ({_plain_message(err)})")
        if isinstance(result, sp.Basic) and result.has(sp.nan, sp.zoo):
            self.fail(f"{ast.unparse(node)} is not a finite number")
        return self._checked(result)

    def _check_power(self, base, exponent):
        if exponent.is_number:
            if not exponent.is_finite or (exponent.is_real and abs(exponent) > MAX_EXPONENT):
                self.fail(f"exponent {exponent} is larger than {MAX_EXPONENT}")
            if not exponent.is_real:
                self.fail(f"exponent {exponent} is not real")
            if base.is_number and base.is_real and base != 0:
                size = abs(float(exponent)) * abs(math.log10(abs(float(base)))) if abs(base) < 10 ** 300 else math.inf
                if size > MAX_DIGITS:
                    self.fail(f"{base}**{exponent} has more than {MAX_DIGITS} digits")
            if isinstance(base, sp.Add) and exponent.is_Integer and abs(exponent) > 1:
                terms = math.comb(int(abs(exponent)) + len(base.args) - 1, len(base.args) - 1)
                if terms > MAX_TERMS:
                    self.fail(f"({base})**{exponent} would expand to {terms} terms (at most {MAX_TERMS})")
            return
        for n in exponent.atoms(sp.Number):
            if n.is_finite and abs(n) > MAX_EXPONENT:
                self.fail(f"the exponent {exponent} has a number larger than {MAX_EXPONENT}")
        if _tower(base) + _tower(exponent) + 1 > MAX_TOWER:
            self.fail(f"a tower of powers ({base})**({exponent}): at most {MAX_TOWER} levels")

    def _call(self, node: ast.Call, depth: int):
        if not isinstance(node.func, ast.Name) or node.func.id not in FUNCTIONS:
            name = node.func.id if isinstance(node.func, ast.Name) else ast.unparse(node.func)
            self.fail(f"{name!r} is not an allowed function (allowed: {', '.join(FUNCTIONS)})")
        name = node.func.id
        if node.keywords:
            self.fail(f"{name}() takes no keyword arguments")
        if any(isinstance(a, ast.Starred) for a in node.args):
            self.fail(f"{name}() takes no starred arguments")
        low, high = _ARITY.get(name, (1, 1))
        if not low <= len(node.args) <= high:
            count = f"{low}" if low == high else f"{low} to {high}"
            self.fail(f"{name}() takes {count} argument{'s' if high > 1 else ''}, not {len(node.args)}")
        args = [self.build(a, depth + 1) for a in node.args]  # errors inside an argument say so once
        if name not in ("Eq", "Ne") and any(_not_scalar(a) for a in args):
            self.fail(f"{name}() takes expressions, not conditions or lists")
        if name == "exp" and args and _tower(args[0]) + 1 > MAX_TOWER:
            self.fail(f"a tower of exp: at most {MAX_TOWER} levels")
        try:
            result = FUNCTIONS[name](*args)
        except (TypeError, ValueError, ArithmeticError) as err:
            self.fail(f"{name}() {_plain_message(err)}")
        if isinstance(result, sp.Basic) and result.has(sp.nan, sp.zoo):
            self.fail(f"{ast.unparse(node)} is not a finite number")
        return result

    def _logic(self, op, values):
        for v in values:
            if not is_condition(v):
                self.fail(f"{'&' if op is sp.And else '|' if op is sp.Or else '~'} joins conditions, and {v} is not one")
        try:
            return op(*values)
        except TypeError as err:
            self.fail(_plain_message(err))


def _plain_message(err: Exception) -> str:
    """A SymPy or Python message in words a student can use."""
    text = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
    if "truth value" in text:
        return "its truth value cannot be decided"
    if "takes" in text and "argument" in text:
        return "has the wrong number of arguments"
    return text
