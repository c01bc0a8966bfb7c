"""The error family of controlproofs.

A false claim is not an error: it is a :class:`~controlproofs.claims.Verdict`. These exceptions
are for input that cannot be used (a bad model, a bad parameter, an unsafe expression) and for
computations that could not be carried out. The CLI turns every :class:`InputError` into a
one-line message and exit status 2.
"""


class InputError(ValueError):
    """Input from a user (an id, a parameter value, an expression) that cannot be used."""


class ModelError(InputError):
    """A plant, law or closed loop that is inconsistent (an undeclared symbol, a missing state)."""


class ExpressionError(InputError):
    """An expression that is malformed or uses something outside the allowed vocabulary."""


class DerivationError(RuntimeError):
    """A symbolic step that could not be carried out (no solution, a degenerate Routh array)."""


class SimulationError(RuntimeError):
    """An integration that failed; it never passes quietly."""
