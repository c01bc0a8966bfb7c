"""Whether a number can be evaluated to high precision in bounded time.

``sp.N(sin(exp(exp(60))), 30)`` never returns: the argument has ``10**26`` digits before the
point, and the sine needs them all. Every exact evaluation of an answer at a point (a decision's
sample, a counterexample, a candidate's value at a draw) first asks :func:`evaluable`, which
evaluates the expression in floating point, node by node, and says no when a value on the way
is not finite or too large for a periodic function to be reduced.
"""

from __future__ import annotations

import cmath
import math

import sympy as sp

#: Magnitudes beyond this, anywhere in the expression, are not evaluated exactly.
LARGEST = 1e300
#: A periodic function's argument beyond this needs more digits than an evaluation should spend.
LARGEST_ANGLE = 1e15

_UNARY = {sp.exp: cmath.exp, sp.log: cmath.log, sp.sin: cmath.sin, sp.cos: cmath.cos, sp.tan: cmath.tan,
          sp.sinh: cmath.sinh, sp.cosh: cmath.cosh, sp.tanh: cmath.tanh, sp.asin: cmath.asin, sp.acos: cmath.acos,
          sp.atan: cmath.atan, sp.asinh: cmath.asinh, sp.acosh: cmath.acosh, sp.atanh: cmath.atanh}
_PERIODIC = (sp.sin, sp.cos, sp.tan, sp.cot, sp.sec, sp.csc)


def _value(node: sp.Basic, depth: int = 0, values=None) -> complex | None:
    if depth > 200:
        return None
    if isinstance(node, sp.Symbol) and values is not None and node.name in values:
        value = complex(values[node.name])
        return value if abs(value) <= LARGEST else None
    if node.is_Number or node in (sp.pi, sp.E, sp.I):
        try:
            value = complex(node)
        except (TypeError, OverflowError, ValueError):
            return None
        return value if abs(value) <= LARGEST else None
    if isinstance(node, (sp.logic.boolalg.BooleanAtom, sp.Symbol)):
        return 0j
    if isinstance(node, sp.CRootOf):  # an isolated root of a polynomial with rational coefficients
        return complex(node.evalf(17))
    args = [_value(a, depth + 1, values) for a in node.args]
    if any(a is None for a in args):
        return None
    try:
        if isinstance(node, sp.Add):
            value = sum(args)
        elif isinstance(node, sp.Mul):
            value = math.prod(args) if args else 1
        elif isinstance(node, sp.Pow):
            base, exponent = args
            value = 0j if base == 0 and exponent.real > 0 else base ** exponent
        elif isinstance(node, _PERIODIC) and abs(args[0]) > LARGEST_ANGLE:
            return None
        elif type(node) in _UNARY:
            if type(node) is sp.exp and args[0].real > 690:
                return None
            value = _UNARY[type(node)](args[0])
        else:  # another function of values already known to be moderate: evaluated by SymPy
            value = complex(sp.N(node.func(*[sp.Float(a.real, 17) + sp.I * sp.Float(a.imag, 17) for a in args]), 15))
    except (OverflowError, ZeroDivisionError, ValueError, TypeError, AttributeError,
            sp.polys.polyerrors.BasePolynomialError):
        return None
    if value != value or abs(value) > LARGEST:
        return None
    return value


def evaluable(expr, values=None) -> bool:
    """Whether ``expr`` (with numbers for its symbols, or relationals of such) can be evaluated
    to high precision: every value on the way is finite and moderate. ``values`` gives numbers
    for symbols by name, without putting them into the expression (SymPy evaluates a function of a
    float as it builds it, which is the very work to avoid).

    >>> evaluable(sp.sin(sp.exp(sp.exp(60))))
    False
    >>> evaluable(sp.sqrt(2) + sp.sin(10**12))
    True
    """
    try:
        expr = sp.sympify(expr)
    except (sp.SympifyError, TypeError):
        return False
    if isinstance(expr, sp.core.relational.Relational):
        return evaluable(expr.lhs, values) and evaluable(expr.rhs, values)
    if isinstance(expr, (sp.Tuple, sp.logic.boolalg.BooleanFunction)):
        return all(evaluable(a, values) for a in expr.args)
    return _value(expr, 0, values) is not None
