"""Parse user text (``--answer``, ``--disturbance``) into SymPy, safely.

``sympify`` and ``parse_expr`` evaluate Python, so user text never reaches them. Instead the
text is parsed by :mod:`ast` and the tree is rebuilt node by node into SymPy objects, allowing
only numbers, the symbols the caller names, arithmetic, comparisons joined by ``&``, ``|`` and
``~``, lists (of eigenvalues) and the functions in :data:`FUNCTIONS`. Floats become exact
rationals (``0.5`` is ``1/2``), so symbolic comparisons stay exact. ``^`` means power.
"""

from __future__ import annotations

import ast
import operator
from typing import Mapping

import sympy as sp

from .errors import ExpressionError

#: Functions a user expression may call.
FUNCTIONS = {
    "sqrt": sp.sqrt, "exp": sp.exp, "log": sp.log, "sin": sp.sin, "cos": sp.cos, "tan": sp.tan,
    "atan": sp.atan, "sinh": sp.sinh, "cosh": sp.cosh, "tanh": sp.tanh, "Abs": sp.Abs, "abs": sp.Abs,
    "sign": sp.sign, "Max": sp.Max, "Min": sp.Min, "Eq": sp.Eq, "Ne": sp.Ne,
    "re": sp.re, "im": sp.im, "Heaviside": sp.Heaviside,
}
#: Constants a user expression may name.
CONSTANTS = {"pi": sp.pi, "E": sp.E, "I": sp.I, "oo": sp.oo}

MAX_LENGTH = 1000
MAX_DEPTH = 40
MAX_EXPONENT = 64

_BINARY = {
    ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv,
    ast.Pow: operator.pow, ast.BitXor: operator.pow, ast.BitAnd: sp.And, ast.BitOr: sp.Or,
}
_COMPARE = {ast.Lt: sp.Lt, ast.LtE: sp.Le, ast.Gt: sp.Gt, ast.GtE: sp.Ge, ast.Eq: sp.Eq, ast.NotEq: sp.Ne}


def parse_expression(text: str, symbols: Mapping[str, sp.Symbol], what: str = "expression") -> sp.Basic:
    """Parse ``text`` into a SymPy object using only ``symbols``, numbers and :data:`FUNCTIONS`.

    Parameters
    ----------
    text : str
        For example ``"D/(2*k_p)"``, ``"[I*sqrt(k), -I*sqrt(k)]"`` or ``"(k_p > 0) & (k_i > 0)"``.
    symbols : mapping of str to Symbol
        The names the expression may use, bound to the caller's symbols (with their assumptions).
    what : str
        How to name the expression in an error message (``"answer bound"``).

    Raises
    ------
    ExpressionError
        On a syntax error, an unknown name, a call of anything not in :data:`FUNCTIONS`, an
        attribute, subscript, keyword or string, an exponent over :data:`MAX_EXPONENT`, or text
        longer than :data:`MAX_LENGTH`.

    Examples
    --------
    >>> k_p = sp.Symbol("k_p", positive=True)
    >>> parse_expression("D/(2*k_p)", {"k_p": k_p, "D": sp.Symbol("D", positive=True)})
    D/(2*k_p)
    >>> parse_expression("__import__('os')", {})  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    controlproofs.errors.ExpressionError: expression: '__import__' is not an allowed function (allowed: sqrt, ...)
    """
    if not isinstance(text, str) or not text.strip():
        raise ExpressionError(f"{what}: empty expression")
    if len(text) > MAX_LENGTH:
        raise ExpressionError(f"{what}: longer than {MAX_LENGTH} characters")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as err:
        raise ExpressionError(f"{what}: not a valid expression ({err.msg}) in {text!r}") from None
    return _Builder(symbols, what).build(tree.body, 0)


class _Builder:
    def __init__(self, symbols: Mapping[str, sp.Symbol], what: str):
        self.symbols = dict(symbols)
        self.what = what

    def fail(self, message: str):
        raise ExpressionError(f"{self.what}: {message}")

    def build(self, node: ast.AST, depth: int):
        if depth > MAX_DEPTH:
            self.fail(f"nested deeper than {MAX_DEPTH} levels")
        sub = lambda n: self.build(n, depth + 1)  # noqa: E731
        if isinstance(node, ast.Constant):
            if isinstance(node.value, bool) or not isinstance(node.value, (int, float)):
                self.fail(f"only numbers are allowed as constants, not {node.value!r}")
            return sp.Integer(node.value) if isinstance(node.value, int) else sp.Rational(repr(node.value))
        if isinstance(node, ast.Name):
            if node.id in self.symbols:
                return self.symbols[node.id]
            if node.id in CONSTANTS:
                return CONSTANTS[node.id]
            known = ", ".join(sorted(self.symbols)) or "none"
            self.fail(f"unknown name {node.id!r} (known symbols: {known})")
        if isinstance(node, ast.UnaryOp):
            operand = sub(node.operand)
            if isinstance(node.op, ast.USub):
                return -operand
            if isinstance(node.op, ast.UAdd):
                return operand
            if isinstance(node.op, ast.Invert):
                return sp.Not(operand)
            self.fail("unsupported unary operator")
        if isinstance(node, ast.BinOp):
            op = _BINARY.get(type(node.op))
            if op is None:
                self.fail(f"unsupported operator {type(node.op).__name__}")
            left, right = sub(node.left), sub(node.right)
            if op is operator.pow and right.is_number and (not right.is_finite or abs(right) > MAX_EXPONENT):
                self.fail(f"exponent {right} is larger than {MAX_EXPONENT}")
            try:
                return op(left, right)
            except (TypeError, ValueError) as err:
                self.fail(f"cannot combine {left} and {right} ({err})")
        if isinstance(node, ast.BoolOp):
            values = [sub(v) for v in node.values]
            return sp.And(*values) if isinstance(node.op, ast.And) else sp.Or(*values)
        if isinstance(node, ast.Compare):
            terms = [sub(node.left)] + [sub(c) for c in node.comparators]
            relations = []
            for op, a, b in zip(node.ops, terms, terms[1:]):
                if type(op) not in _COMPARE:
                    self.fail(f"unsupported comparison {type(op).__name__}")
                relations.append(_COMPARE[type(op)](a, b))
            return sp.And(*relations)
        if isinstance(node, (ast.List, ast.Tuple)):
            return sp.Tuple(*(sub(e) for e in node.elts))
        if isinstance(node, ast.Call):
            if not isinstance(node.func, ast.Name) or node.func.id not in FUNCTIONS:
                name = node.func.id if isinstance(node.func, ast.Name) else ast.unparse(node.func)
                self.fail(f"{name!r} is not an allowed function (allowed: {', '.join(FUNCTIONS)})")
            if node.keywords:
                self.fail(f"{node.func.id}() takes no keyword arguments")
            try:
                return FUNCTIONS[node.func.id](*(sub(a) for a in node.args))
            except (TypeError, ValueError) as err:
                self.fail(f"{node.func.id}(): {err}")
        self.fail(f"{type(node).__name__} is not allowed in an expression")
