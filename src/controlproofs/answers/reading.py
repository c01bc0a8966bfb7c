"""Reading an answer: what kind of value it is (an expression, a list, a condition)."""

from __future__ import annotations

import enum

import sympy as sp

from ..expressions import is_condition


class Kind(enum.Enum):
    """What a quantity's value is; an answer must be of the same kind.

    Examples
    --------
    What a quantity's value is:

    >>> import controlproofs as cp
    >>> [k.name for k in cp.Kind]
    ['SCALAR', 'LIST', 'CONDITION']
    """

    SCALAR = "an expression"
    LIST = "a list such as [a, b]"
    CONDITION = "a condition such as (k_p > 0) & (k_i > 0)"


def kind_of(value: sp.Basic) -> Kind:
    if isinstance(value, sp.Tuple):
        return Kind.LIST
    return Kind.CONDITION if is_condition(value) else Kind.SCALAR
