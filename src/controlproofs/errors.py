"""The error family of controlproofs.

A false claim is not an error: it is a :class:`~controlproofs.claims.Verdict`. These exceptions
are for input that cannot be used (a bad model, a bad parameter, an unsafe expression) and for
computations that could not be carried out. The CLI turns every :class:`InputError` into a
one-line message and exit status 2.
"""


class InputError(ValueError):
    """Input from a user (an id, a parameter value, an expression) that cannot be used.

    Examples
    --------
    Input a user gave that cannot be used (here: an unknown claim id):

    >>> import controlproofs as cp
    >>> try:
    ...     cp.get_claim("first-order/nope")
    ... except cp.InputError as err:
    ...     print(err)
    ...
    unknown claim id 'first-order/nope'; did you mean first-order/p, first-order/pi, first-order/pd?
    """


class ModelError(InputError):
    """A plant, law or closed loop that is inconsistent (an undeclared symbol, a missing state).

    Examples
    --------
    A plant that is not well formed is refused at once:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x, u, d = sp.symbols("x u d", real=True)
    >>> try:
    ...     cp.Plant((x, x), (u, d), u, d)
    ... except cp.ModelError as err:
    ...     print(err)
    ...
    plant: the name x is given twice (state and state); give each its own
    """


class ExpressionError(InputError):
    """An expression that is malformed or uses something outside the allowed vocabulary.

    Examples
    --------
    Text that is not an expression of the known symbols is refused, never evaluated:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> try:
    ...     cp.parse_expression("__import__('os')", {"k": sp.Symbol("k")})
    ... except cp.ExpressionError as err:
    ...     print(str(err)[:45])
    ...
    expression: '__import__' is not an allowed fu
    """


class DerivationError(RuntimeError):
    """A symbolic step that could not be carried out (no solution, a degenerate Routh array).

    Examples
    --------
    A derivation that cannot go on says why (here: a loop that does not decay has no bound):

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x, u, d = sp.symbols("x u d", real=True)
    >>> k, D = sp.symbols("k D", positive=True)
    >>> unstable = cp.close_loop(cp.Plant((x,), (u + d,), u, d), cp.Law(k * x, (k,)))
    >>> try:
    ...     cp.bound_ultimate(unstable, D)
    ... except cp.DerivationError as err:
    ...     print(err)
    ...
    plant under the control law: the decay rate -k is not positive, so there is no bound
    """


class SimulationError(RuntimeError):
    """An integration that failed; it never passes quietly.

    Examples
    --------
    A simulation that cannot be run says why (here: a parameter left out):

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x, u, d = sp.symbols("x u d", real=True)
    >>> k, D = sp.symbols("k D", positive=True)
    >>> loop = cp.close_loop(cp.Plant((x,), (u + d,), u, d, name="integrator"), cp.Law(-k * x, (k,), name="P law"))
    >>> try:
    ...     cp.simulate_loop(loop, {})
    ... except (cp.SimulationError, cp.InputError, cp.ModelError) as err:
    ...     print(type(err).__name__)
    ...
    ModelError
    """
