"""Systems in: transfer functions and state spaces of ``sympy.physics.control`` and python-control,
read exactly, realised as plants with named outputs.

A transfer function ``G`` becomes the plant ``Y = G (U + D)`` in observable canonical form
(Kailath, *Linear Systems*, sec. 2.1). Strictly proper, its first state is the output, named
``output`` (the others ``{output}_2``, ...), so a law on ``y`` and ``y'`` closes like the lecture's
PD; biproper, its states are ``x1 ... xn`` and its output ``y = x1 + g (u + d)`` feeds through; a
constant is a plant with no state. A state space gives ``x' = A x + B u + E d`` and
``y = C x + D u + F d`` (``E = B`` and ``F = D`` unless given: the disturbance enters with the
control).

Everything is read as it is meant or refused naming the value: a discrete-time system (``dt``
other than 0), several inputs, an improper or non-rational function, a coefficient that is not a
finite real number, two states of one name. The polynomial variable of a SymPy transfer function
is replaced by a variable of its own, so a parameter named ``s`` stays a parameter.
"""

from __future__ import annotations

import math
from typing import Sequence

import sympy as sp

from ..errors import InputError
from ..model import Plant, Step
from ..prose import maths

CONTROL_HINT = "python-control is not installed: pip install 'controlproofs[control]'"


def control_module():
    try:
        import control
    except ImportError:
        raise InputError(CONTROL_HINT) from None
    return control


def is_python_control(obj, *kinds: str) -> bool:
    return type(obj).__module__.startswith("control.") and type(obj).__name__ in kinds


def exact(value, what: str) -> sp.Expr:
    """A coefficient as an exact SymPy number or expression, refused unless it is finite and real
    (``0.1`` is ``1/10``)."""
    if isinstance(value, sp.Basic):
        value = sp.sympify(value)
        if value.has(sp.nan, sp.oo, -sp.oo, sp.zoo):
            raise InputError(f"{what} is {value}, not a finite number")
        if value.has(sp.I) or value.is_real is False:
            raise InputError(f"{what} is {value}, not a real number: a system's coefficients are real")
        return value
    try:
        number = complex(value)
    except (TypeError, ValueError):
        raise InputError(f"{what} is {value!r}, not a number") from None
    if not (math.isfinite(number.real) and math.isfinite(number.imag)):
        raise InputError(f"{what} is {value!r}, not a finite number")
    if number.imag != 0:
        raise InputError(f"{what} is {value!r}, not a real number: a system's coefficients are real")
    real = number.real
    if real == int(real) and abs(real) < 2 ** 53:
        return sp.Integer(int(real))
    return sp.Rational(repr(real))  # the shortest decimal that is this float: 0.1 is 1/10


def _continuous(G, kind: str) -> None:
    dt = getattr(G, "dt", 0)
    if dt not in (0, None) or getattr(G, "is_continuous", True) is False:
        raise InputError(f"a discrete-time {kind} (dt = {dt}): controlproofs analyses continuous-time systems "
                         "(dt = 0); give the continuous-time model")


def _shown(num, den) -> str:
    return f"({sp.sstr(num)})/({sp.sstr(den)})"


def _polynomial(expr, lam, what: str) -> list:
    """The coefficients of a polynomial in ``lam``, lowest power first, each checked."""
    try:
        poly = sp.Poly(sp.expand(expr), lam)
    except sp.PolynomialError:
        raise InputError(f"{what} {sp.sstr(expr)} is not a polynomial in the transfer function's variable") from None
    coeffs = list(reversed(poly.all_coeffs()))
    return [exact(c, f"the coefficient of s**{k} in {what}") for k, c in enumerate(coeffs)]


def _sympy_function(G):
    """A SymPy SISO system (TransferFunction, Series, Parallel, Feedback, a PIDController, a 1x1
    TransferFunctionMatrix) as ``(num, den, var)``, or None when ``G`` is none of them."""
    from sympy.physics import control as spc

    if isinstance(G, spc.TransferFunctionMatrix):
        if G.shape != (1, 1):
            raise InputError(f"a {G.shape[0]}x{G.shape[1]} transfer function matrix: one input and one output are "
                             "supported (a SISO system); give one entry")
        G = G.args[0][0][0]
    mimo = tuple(getattr(spc, n) for n in ("MIMOSeries", "MIMOParallel", "MIMOFeedback") if hasattr(spc, n))
    if mimo and isinstance(G, mimo):
        raise InputError(f"a {type(G).__name__}: one input and one output are supported (a SISO system)")
    siso = tuple(getattr(spc, n) for n in ("TransferFunction", "Series", "Parallel", "Feedback") if hasattr(spc, n))
    if not isinstance(G, siso) and not isinstance(G, getattr(spc, "SISOLinearTimeInvariant", ())):
        return None
    _continuous(G, "transfer function")
    if isinstance(G, spc.Feedback) and hasattr(G, "sys1") and not isinstance(G, mimo or ()):
        # by interconnection, N1 D2/(D1 D2 - sign N1 N2): the loop's states are both blocks' and no
        # more (SymPy's doit() multiplies in a copy of D1, a mode the loop does not have)
        parts = [_sympy_function(block) for block in (G.sys1, G.sys2)]
        if all(p is not None for p in parts):
            (n1, d1, v1), (n2, d2, v2) = parts
            n2, d2 = sp.sympify(n2).xreplace({v2: v1}), sp.sympify(d2).xreplace({v2: v1})
            sign = sp.sympify(getattr(G, "sign", -1))
            return sp.expand(n1 * d2), sp.expand(d1 * d2 - sign * n1 * n2), v1
    try:
        tf = G.doit()  # a Series, Parallel, Feedback or PIDController as one TransferFunction
        if not isinstance(tf, spc.TransferFunction):
            tf = spc.TransferFunction.from_rational_expression(sp.cancel(G.to_expr()), G.var)
    except (ValueError, TypeError, ZeroDivisionError) as err:  # SymPy's own refusal of the block
        raise InputError(f"SymPy cannot form the transfer function of this {type(G).__name__} ({err})") from None
    num, den = sp.sympify(tf.num), sp.sympify(tf.den)
    (nn, nd), (dn, dd) = sp.fraction(sp.together(num)), sp.fraction(sp.together(den))
    if nd.has(tf.var) or dd.has(tf.var):  # a numerator or denominator that is itself a ratio
        # (k_p + k_i/s): one fraction, each factor kept (a common one is a mode, never cancelled)
        num, den = sp.expand(nn * dd), sp.expand(dn * nd)
    return num, den, tf.var


def read_transfer_function(G, s: sp.Symbol | None = None, proper: bool = True, minimal: bool = False) -> tuple:
    """``(num, den, lam)`` of any transfer function accepted: coefficient lists (lowest power
    first) in a variable ``lam`` of its own, each coefficient checked; an improper one is refused
    unless ``proper`` is False. The denominator is the one given: a factor common to it and the
    numerator is a mode of the system (hidden from the output, not gone) and is cancelled only
    when ``minimal`` is True.

    Raises
    ------
    InputError
        For a discrete-time, MIMO, improper, zero or non-rational function, a coefficient that is
        not a finite real number, or a type not accepted.
    """
    lam = sp.Dummy("lambda")
    found = _sympy_function(G)
    if found is not None:
        num, den, var = found
        num, den = sp.sympify(num).xreplace({var: lam}), sp.sympify(den).xreplace({var: lam})
    elif is_python_control(G, "TransferFunction"):
        _continuous(G, "transfer function")
        if G.ninputs != 1 or G.noutputs != 1:
            raise InputError(f"a transfer function with {G.ninputs} inputs and {G.noutputs} outputs: one input and one "
                             "output are supported (a SISO system); give one channel, G[i, j]")
        num = sum(exact(c, "a numerator coefficient") * lam ** k for k, c in enumerate(reversed(list(G.num[0][0]))))
        den = sum(exact(c, "a denominator coefficient") * lam ** k for k, c in enumerate(reversed(list(G.den[0][0]))))
    elif isinstance(G, (sp.Basic, int, float)) and not isinstance(G, bool):
        expr = sp.sympify(G)
        named = [x for x in expr.free_symbols if x.name == (s.name if s is not None else "s")]
        num, den = sp.fraction(sp.together(expr.xreplace({x: lam for x in named})))
    else:
        raise InputError(f"a transfer function is a sympy.physics.control TransferFunction (or Series, Parallel, "
                         f"Feedback), a python-control TransferFunction or a SymPy expression in s, not "
                         f"{type(G).__name__}")
    num, den = sp.sympify(num), sp.sympify(den)
    for part, what in ((num, "the numerator"), (den, "the denominator")):
        if part.has(sp.nan, sp.oo, -sp.oo, sp.zoo):
            raise InputError(f"{what} {sp.sstr(part.xreplace({lam: sp.Symbol('s')}))} is not finite")
    if not (num.is_polynomial(lam) and den.is_polynomial(lam)):
        shown = _shown(num, den).replace(str(lam), "s")
        raise InputError(f"the transfer function {shown} is not a ratio of polynomials in s (a delay or a "
                         "non-rational term has no finite realisation)")
    if den == 0:
        raise InputError("the transfer function has a zero denominator")
    if minimal:
        num, den = sp.fraction(sp.cancel(num / den))
    else:
        num, den = sp.expand(num), sp.expand(den)
    a = _polynomial(den, lam, "the denominator")
    b = _polynomial(num, lam, "the numerator") if num != 0 else [sp.Integer(0)]
    while len(b) > 1 and b[-1] == 0:
        b.pop()
    if len(b) > len(a) and proper:
        shown = _shown(num, den).replace(str(lam), "s")
        raise InputError(f"the transfer function {shown} is not proper (numerator degree {len(b) - 1} above the "
                         f"denominator's {len(a) - 1}): it has no state-space realisation")
    return b, a, lam


def common_factors(b: list, a: list) -> list:
    """The irreducible factors (with multiplicity) common to the numerator ``b`` and the
    denominator ``a`` (lowest power first), as polynomials in ``s``: each is a mode that the
    transfer function hides."""
    lam = sp.Symbol("s")
    num = sp.Add(*[c * lam ** k for k, c in enumerate(b)])
    den = sp.Add(*[c * lam ** k for k, c in enumerate(a)])
    if num == 0:
        return []
    shared = _greatest_common_divisor(num, den, lam)
    if shared.degree() < 1:
        return []
    found = []
    for factor, times in sp.factor_list(shared.as_expr(), lam)[1]:
        if sp.Poly(factor, lam).degree() >= 1:
            found += [sp.expand(factor)] * times
    return found


def _greatest_common_divisor(num, den, lam) -> sp.Poly:
    """The greatest common divisor of two polynomials in ``lam``, as a polynomial in ``lam``.

    Where every coefficient is a polynomial in the parameters with rational coefficients, the
    divisor is sought in all the symbols at once (SymPy's multivariate heuristic gcd: 0.04 s for a
    sixth-order denominator in five parameters whose gcd in ``lam`` over the parameters' field ran
    past 90 s). By Gauss's lemma its factors in ``lam`` are those of the gcd over the field. Other
    coefficients (radicals, ratios of parameters) take the gcd over their field, within
    :data:`~controlproofs.limits.DECISION_SECONDS`.
    """
    from ..limits import DECISION_SECONDS, time_limit

    gens = [lam] + sorted((num.free_symbols | den.free_symbols) - {lam}, key=sp.default_sort_key)
    try:
        P, Q = sp.Poly(num, *gens), sp.Poly(den, *gens)
    except sp.PolynomialError:
        P = Q = None
    if P is not None and all(poly.domain.is_ZZ or poly.domain.is_QQ for poly in (P, Q)):
        return sp.Poly(sp.gcd(P, Q).as_expr(), lam)
    with time_limit(DECISION_SECONDS, "seeking the factors the numerator and denominator share"):
        return sp.gcd(sp.Poly(num, lam), sp.Poly(den, lam))


def _mode_words(factor) -> str:
    """Where the mode of one hidden factor lies, and whether it is stable, as a clause."""
    lam = sp.Symbol("s")
    poly = sp.Poly(factor, lam)
    roots = sp.roots(poly, lam) if poly.degree() <= 2 else {}
    where = (", ".join(maths(sp.Eq(lam, r, evaluate=False)) for r in roots) if roots and sum(roots.values()) == poly.degree()
             else f"the roots of {maths(factor)}")
    if roots and sum(roots.values()) == poly.degree():
        parts = [sp.re(r) for r in roots]
        if all(p.is_negative for p in parts):
            verdict = "stable"
        elif any(p.is_nonnegative for p in parts):
            verdict = "not stable: the system is not (internally) stable, whatever the output shows"
        else:
            verdict = "stable or not as the parameters decide"
    else:
        verdict = "counted in every stability verdict"
    return f"{where}, {verdict}"


def realise(b: list, a: list) -> tuple:
    """``(A, B, C, D)`` of ``sum b_k s^k / sum a_k s^k`` (lowest power first, proper) in
    observable canonical form: the first state is the output when ``D = 0``."""
    n = len(a) - 1
    lead = a[n]
    a = [sp.cancel(c / lead) for c in a]
    b = [sp.cancel(c / lead) for c in b] + [sp.Integer(0)] * (n + 1 - len(b))
    feedthrough = b[n]
    rest = [sp.cancel(b[k] - feedthrough * a[k]) for k in range(n)]  # the strictly proper remainder
    A = sp.zeros(n, n)
    for i in range(n):
        A[i, 0] = -a[n - 1 - i]
        if i + 1 < n:
            A[i, i + 1] = 1
    B = sp.Matrix([rest[n - 1 - i] for i in range(n)]) if n else sp.zeros(0, 1)
    C = sp.Matrix([[1] + [0] * (n - 1)]) if n else sp.zeros(1, 0)
    return A, B, C, sp.Matrix([[feedthrough]])


def _names(given, default: list, what: str, n: int) -> list:
    names = list(given) if given is not None else default
    if isinstance(given, str):
        raise InputError(f"{what}: a list of names, not one string {given!r}")
    if len(names) != n:
        raise InputError(f"{len(names)} {what} for {n}")
    if len(set(names)) != len(names):
        twice = next(x for x in names if names.count(x) > 1)
        raise InputError(f"{what}: the name {twice!r} is given twice; give each its own")
    return [str(x) for x in names]


def _plant(A, B, C, D, E, F, states, outputs, input: str, disturbance: str, name: str, steps=()) -> Plant:
    """The plant of matrices (outputs ``C x + D u + F d``; ``outputs`` names them, ``None``: none)."""
    n = A.rows
    xs = [sp.Symbol(x, real=True) for x in states]
    u, d = sp.Symbol(input, real=True), sp.Symbol(disturbance, real=True)
    X = sp.Matrix(xs) if n else sp.zeros(0, 1)
    rhs = tuple(sp.expand(f) for f in (A * X + B * u + E * d)) if n else ()
    made = []
    for i, y in enumerate(outputs or ()):
        h = sp.expand((C[i, :] * X)[0, 0] + D[i, 0] * u + F[i, 0] * d) if n else sp.expand(D[i, 0] * u + F[i, 0] * d)
        symbol = next((x for x in xs if x.name == y), None)
        if symbol is not None and h != symbol:
            raise InputError(f"the output {y} is named like a state but is {h}; give the output another name")
        made.append((symbol or sp.Symbol(y, real=True), symbol or h))
    every = [A, B, C, D, E, F]
    symbols = set().union(*(M.free_symbols for M in every if M is not None))
    parameters = tuple(sorted(symbols, key=str))
    return Plant(tuple(xs), rhs, u, d, parameters, name, tuple(made), tuple(steps))


def plant_from_transfer_function(G, output: str = "y", states: Sequence[str] | None = None, input: str = "u",
                                 disturbance: str = "d", s: sp.Symbol | None = None, name: str | None = None,
                                 minimal: bool = False) -> Plant:
    """The plant ``Y(s) = G(s) (U(s) + D(s))``, with its output named ``output``.

    The denominator is realised as given: a factor common to the numerator and the denominator
    of a ``TransferFunction`` (``(s - 1)/(s**2 + 4*s - 5)``) is a mode of the plant, hidden from
    its output, and every stability verdict counts it; a proof step names it and says whether it
    is stable. ``minimal=True`` cancels such factors (a minimal realisation) and the step says
    which modes that removes. (A SymPy *expression* cancels equal factors itself as it is
    written: give a ``TransferFunction`` to keep them.)

    ``G`` is a ``sympy.physics.control`` ``TransferFunction``, ``Series``, ``Parallel``,
    ``Feedback``, ``PIDController`` or 1x1 ``TransferFunctionMatrix`` (symbolic coefficients
    kept), a python-control ``TransferFunction`` (numbers made exact rationals), or a SymPy
    expression in ``s``. See the module for the realisation.

    Raises
    ------
    InputError
        When ``G`` is not proper, is zero, discrete-time, MIMO, has a coefficient that is not a
        finite real number, or is of a type not accepted.

    Examples
    --------
    >>> s = sp.Symbol("s")
    >>> plant = plant_from_transfer_function(3*(s + 10)/(s + 2))
    >>> plant.outputs
    ((y, 3*d + 3*u + x1),)
    """
    b, a, lam = read_transfer_function(G, s)
    if all(c == 0 for c in b):
        raise InputError("the transfer function is zero: it has no input to output")
    hidden = common_factors(b, a)
    if minimal and hidden:
        b, a, lam = read_transfer_function(G, s, minimal=True)
    n = len(a) - 1
    A, B, C, D = realise(b, a)
    strictly = D[0, 0] == 0 and n > 0
    default = [output] + [f"{output}_{i}" for i in range(2, n + 1)] if strictly else [f"x{i}" for i in range(1, n + 1)]
    names = _names(states, default, "state names", n)
    if not strictly and output in names:
        raise InputError(f"the output {output!r} is named like a state; the output of a biproper function is not a state")
    shown = maths(sp.Eq(sp.Function("G")(sp.Symbol("s")), sp.Add(*[c * sp.Symbol("s") ** k for k, c in enumerate(b)]) /
                        sp.Add(*[c * sp.Symbol("s") ** k for k, c in enumerate(a)]), evaluate=False))
    kind = ("a constant gain: a plant with no state" if n == 0 else
            "strictly proper: in observable canonical form, its first state is the output" if strictly else
            "biproper: in observable canonical form, the output feeds through from $u + d$")
    steps = [Step(f"The transfer function {shown} is {kind}.")]
    for factor in hidden:
        if minimal:
            steps.append(Step(f"Minimal realisation, as asked: the factor {maths(factor)} common to numerator and "
                              f"denominator cancels, which removes the mode at {_mode_words(factor)}."))
        else:
            steps.append(Step(f"The factor {maths(factor)} is common to numerator and denominator: it cancels from "
                              f"the output but is a mode of the plant, at {_mode_words(factor)}."))
    plant = _plant(A, B, C, D, B, D, names, [names[0] if strictly else output], input, disturbance,
                   name or "plant given as a transfer function", steps)
    return plant


def _matrix(M, what: str) -> sp.Matrix | None:
    if M is None:
        return None
    if isinstance(M, sp.MatrixBase):
        M = sp.Matrix(M)
        return M.applyfunc(lambda v: exact(v, f"an entry of {what}"))
    try:
        import numpy as np

        array = np.atleast_2d(np.asarray(M))
    except (TypeError, ValueError):
        raise InputError(f"{what} is not a matrix: {M!r}") from None
    if array.size == 0:
        return sp.zeros(*array.shape) if array.ndim == 2 else sp.zeros(0, 0)
    if array.ndim != 2:
        raise InputError(f"{what} has {array.ndim} dimensions, not 2")
    return sp.Matrix([[exact(v, f"{what}[{i}, {j}]") for j, v in enumerate(row)] for i, row in enumerate(array)])


def plant_from_state_space(A, B=None, C=None, D=None, states: Sequence[str] | None = None, input: str = "u",
                           disturbance: str = "d", E=None, F=None, outputs: Sequence[str] | None = None,
                           name: str | None = None) -> Plant:
    """The plant ``x' = A x + B u + E d``, ``y = C x + D u + F d`` from SymPy or numeric
    matrices, or from ``A`` a SymPy or python-control ``StateSpace`` (one control input). ``E``
    and ``F`` default to ``B`` and ``D``: the disturbance enters with the control. The outputs
    are named ``y`` (one) or ``y1 ... yp``, or by ``outputs``; without ``C`` the plant declares
    none and its states are what is measured.

    Raises
    ------
    InputError
        On matrices whose shapes do not fit, several inputs, a discrete-time system, an entry that
        is not a finite real number, or two states of one name.

    Examples
    --------
    >>> plant = plant_from_state_space([[-4, -1], [-1, -4]], [[1], [3]], [[3, 1]], [[0]])
    >>> plant.outputs
    ((y, 3*x1 + x2),)
    """
    from sympy.physics.control import StateSpace

    if isinstance(A, StateSpace) or is_python_control(A, "StateSpace", "LinearIOSystem"):
        _continuous(A, "state space")
        system = A
        A, B, C, D = system.A, system.B, system.C, system.D
        if is_python_control(system, "StateSpace", "LinearIOSystem") and system.ninputs != 1:
            raise InputError(f"a state space with {system.ninputs} inputs: one control input is supported; give one "
                             "column of B and D (system[:, j])")
    A, B, C, D = _matrix(A, "A"), _matrix(B, "B"), _matrix(C, "C"), _matrix(D, "D")
    E, F = _matrix(E, "E"), _matrix(F, "F")
    if A is None or B is None:
        raise InputError("give A and B (or a StateSpace)")
    n = A.rows
    if A.cols != n:
        raise InputError(f"A is {A.rows}x{A.cols}: it must be square")
    if B.rows != n:
        raise InputError(f"B has {B.rows} rows and A {n}: give B one row per state")
    if B.cols != 1:
        raise InputError(f"B has {B.cols} columns: one control input is supported; give one column")
    p = C.rows if C is not None else (D.rows if D is not None else 0)
    C = C if C is not None else sp.zeros(p, n)
    D = D if D is not None else sp.zeros(p, 1)
    E = E if E is not None else B
    F = F if F is not None else D
    for M, what, shape in ((C, "C", (p, n)), (D, "D", (p, 1)), (E, "E", (n, 1)), (F, "F", (p, 1))):
        if M.shape != shape and not (M.shape[0] == 0 and shape[0] == 0):
            raise InputError(f"{what} is {M.shape[0]}x{M.shape[1]}; it must be {shape[0]}x{shape[1]}")
    names = _names(states, [f"x{i}" for i in range(1, n + 1)], "state names", n)
    declared = outputs if outputs is not None else (["y"] if p == 1 else [f"y{i}" for i in range(1, p + 1)])
    declared = _names(declared, [], "output names", p) if p else None
    return _plant(A, B, C, D, E, F, names, declared, input, disturbance, name or "plant given in state space")
