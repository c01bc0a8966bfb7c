"""Pickling of derived objects, for the cache and for work done in a bounded child.

SymPy rebuilds what it unpickles by calling its constructors, which do their work again: a
relation is decided again (for the ``Ne(det, 0)`` that says when a loop can be closed, that is
the assumptions system on the whole determinant, most of the time of reading a claim back and of
closing a sixth-order loop), and every sum, product and power is flattened and sorted again
(reading a closed loop back from the child that closed it took longer than closing it).
:func:`dumps` stores each of them so that it is rebuilt as it was stored, its arguments in their
stored order, without that work; :func:`pickle.loads` reads it.
"""

from __future__ import annotations

import io
import pickle


def _relational(cls, lhs, rhs):
    """A relation rebuilt as it was stored, without deciding it again."""
    return cls(lhs, rhs, evaluate=False)


def _unevaluated(cls, args):
    """A sum, product or power rebuilt from its stored (canonical) arguments, as it was stored."""
    return cls(*args, evaluate=False)


class _Pickler(pickle.Pickler):
    def reducer_override(self, obj):
        kinds = _sympy_kinds()
        if kinds is None:
            return NotImplemented
        relational, built = kinds
        cls = type(obj)
        if cls in built:
            return _unevaluated, (cls, obj.args)
        if isinstance(obj, relational) and cls.__new__ is not object.__new__:
            return _relational, (cls, obj.lhs, obj.rhs)
        return NotImplemented


def _sympy_kinds():
    """SymPy's ``Relational`` and the classes stored unevaluated (``Add``, ``Mul``, ``Pow``), if
    SymPy is loaded (nothing to store otherwise)."""
    import sys

    if "sympy.core.relational" not in sys.modules or "sympy.core.power" not in sys.modules:
        return None
    import sympy as sp

    return sp.core.relational.Relational, (sp.Add, sp.Mul, sp.Pow)


def dumps(obj) -> bytes:
    """``obj`` pickled, its SymPy relations stored as they are (see the module).

    >>> import pickle, sympy as sp
    >>> x = sp.Symbol("x")
    >>> pickle.loads(dumps(sp.Ne(x**2 + 1, 0))) == sp.Ne(x**2 + 1, 0)
    True
    >>> e = (x + 1)**2/(2*x - 3) + sp.sqrt(x)
    >>> back = pickle.loads(dumps(e))
    >>> back == e and back.args == e.args and hash(back) == hash(e)
    True
    """
    buffer = io.BytesIO()
    _Pickler(buffer, protocol=pickle.HIGHEST_PROTOCOL).dump(obj)
    return buffer.getvalue()
