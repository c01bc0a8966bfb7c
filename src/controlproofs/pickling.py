"""Pickling of derived objects, for the cache and for work done in a bounded child.

SymPy rebuilds a relation it unpickles by calling its constructor, which decides the relation
again: for the ``Ne(det, 0)`` that says when a loop can be closed, that is the assumptions
system on the whole determinant, and it was most of the time of reading a claim back and of
closing a sixth-order loop. :func:`dumps` stores a relation so that it is rebuilt as it was
stored, without deciding it again; :func:`pickle.loads` reads it.
"""

from __future__ import annotations

import io
import pickle


def _relational(cls, lhs, rhs):
    """A relation rebuilt as it was stored, without deciding it again."""
    return cls(lhs, rhs, evaluate=False)


class _Pickler(pickle.Pickler):
    def reducer_override(self, obj):
        relational = _relational_type()
        if relational is not None and isinstance(obj, relational) and type(obj).__new__ is not object.__new__:
            return _relational, (type(obj), obj.lhs, obj.rhs)
        return NotImplemented


def _relational_type():
    """SymPy's ``Relational``, if SymPy is loaded (nothing to store otherwise)."""
    import sys

    module = sys.modules.get("sympy.core.relational")
    return getattr(module, "Relational", None)


def dumps(obj) -> bytes:
    """``obj`` pickled, its SymPy relations stored as they are (see the module).

    >>> import pickle, sympy as sp
    >>> x = sp.Symbol("x")
    >>> pickle.loads(dumps(sp.Ne(x**2 + 1, 0))) == sp.Ne(x**2 + 1, 0)
    True
    """
    buffer = io.BytesIO()
    _Pickler(buffer, protocol=pickle.HIGHEST_PROTOCOL).dump(obj)
    return buffer.getvalue()
