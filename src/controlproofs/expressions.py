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
import math
import operator
import re
from dataclasses import dataclass
from typing import Mapping

import sympy as sp

from .errors import ExpressionError

from .notation import (CONSTANTS, FUNCTIONS, _absolute_bars, _check_brackets, _clip, _rewrite_operators,  # noqa: F401
                       _subscripted_names, _syntax_words, read_typed)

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
                     decimals: dict | None = None, readings: list | None = None,
                     max_length: int = MAX_LENGTH) -> sp.Basic:
    """Parse ``text`` into a SymPy object using only ``symbols``, numbers and :data:`FUNCTIONS`.

    The notation of the notes is read where it is unambiguous: a subscripted name that matches one
    symbol (``k_1``, ``x_{1,0}``), a product written by juxtaposition of numbers, names and
    brackets (``2h``, ``2 k_p``, ``k_p v``, and ``k_p(1 + k_d)`` when ``k_p`` is a symbol), and a
    leading equals sign, as in ``=D/k_p``.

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
    max_length : int
        The longest text read (:data:`MAX_LENGTH` for untrusted text such as answers; a
        derivation's own claimed forms may be longer).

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
    if len(text) > max_length:
        raise ExpressionError(f"{what}: longer than {max_length} characters")
    text = re.sub(r"^\s*=(?!=)", "", text, count=1)  # "=D/k_p", as a spreadsheet's user types it
    if not text.strip():
        raise ExpressionError(f"{what}: empty expression")
    readings = readings if readings is not None else []
    read = read_typed(text.split("#", 1)[0])
    if not read.strip():
        raise ExpressionError(f"{what}: empty expression")
    _check_brackets(read, what)  # brackets as typed, before bars become Abs( ... )
    typed = _subscripted_names(_absolute_bars(read, what), symbols, readings)
    _check_brackets(typed, what)
    source = _rewrite_operators(typed, what, symbols, readings)
    try:
        tree = ast.parse(source, mode="eval")
    except SyntaxError as err:
        raise ExpressionError(f"{what}: cannot read {_clip(text)!r}: {_syntax_words(err, source, read)}") from None
    except (ValueError, MemoryError, RecursionError):
        raise ExpressionError(f"{what}: cannot read {_clip(text)!r}: it is nested too deeply") from None
    readings[:] = list(dict.fromkeys(readings))
    result = _Builder(symbols, what, decimals, source).build(tree.body, 0)
    if isinstance(result, sp.Tuple) and result and all(is_condition(e) for e in result):
        result = sp.And(*result)  # a comma between comparisons means "and"
    return result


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


def parse_with_names(text: str, what: str = "expression", symbols: Mapping | None = None,
                     decimals: dict | None = None) -> sp.Basic:
    """Parse ``text`` with the safe reader, each name it uses as a value (not a function or a
    constant) a real symbol unless ``symbols`` binds it: for text given where no claim says which
    names exist (a gain typed as ``"2*K"``, the testing API's expressions).

    >>> parse_with_names("k_p*(1 + a)")
    k_p*(a + 1)
    >>> parse_with_names("__import__('os')")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    controlproofs.errors.ExpressionError: expression: '__import__' is not an allowed function (allowed: sqrt, ...)
    """
    if not isinstance(text, str):
        raise ExpressionError(f"{what}: expected text, not {type(text).__name__}")
    if len(text) > MAX_LENGTH:  # before anything reads it (a 10,000-term sum nests too deeply for ast)
        raise ExpressionError(f"{what}: longer than {MAX_LENGTH} characters")
    table = dict(symbols or {})
    for name in _value_names(read_typed(text)) - set(table) - set(FUNCTIONS) - set(CONSTANTS):
        table[name] = sp.Symbol(name, real=True)
    return parse_expression(text, table, what, decimals)


def _value_names(text: str) -> set:
    """The names a text uses as values (never the name of a call), read from its syntax tree."""
    source = text.replace("^", "**").replace("&", " and ").replace("|", " or ").replace("~", " not ")
    source = re.sub(r"(?<![<>=!])=(?!=)", "==", source)
    try:
        tree = ast.parse(source, mode="eval")
    except (SyntaxError, ValueError, RecursionError, MemoryError):
        return set(re.findall(r"[A-Za-z_][A-Za-z0-9_]*", text))
    called = {id(node.func) for node in ast.walk(tree) if isinstance(node, ast.Call)}
    return {node.id for node in ast.walk(tree) if isinstance(node, ast.Name) and id(node) not in called}
