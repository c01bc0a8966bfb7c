"""Block diagrams as plants and laws: series, parallel, feedback with a dynamic ``H``, references,
PID with a derivative filter, and compensators given as transfer functions.

Each builds a :class:`~controlproofs.model.Plant` or a :class:`~controlproofs.model.Law` like any
other (a compensator's states are the law's integrals, ``z' = A_c z + B_c e``), with a step that
says how, so every analysis and check works on them unchanged. A block is a plant with one output
or anything :func:`~controlproofs.bridge.plant_from_transfer_function` reads.

References
----------
K. J. Astrom, R. M. Murray, *Feedback Systems*, 2nd ed., Princeton, 2021: sec. 9.1 (block
diagrams), sec. 11.5 (the derivative filter ``k_d s/(1 + s/N)``).
"""

from __future__ import annotations

from typing import Sequence

import sympy as sp

from ..errors import InputError
from ..closing import close_loop
from ..model import ClosedLoop, Law, Plant, Step, rate
from ..prose import maths
from .systems import _plant, is_python_control, plant_from_state_space, plant_from_transfer_function, read_transfer_function, \
    realise


def _block(G, name: str) -> Plant:
    """A block as a plant with one output (the first declared, or its only state): a plant, a
    state space or anything :func:`plant_from_transfer_function` reads."""
    from sympy.physics.control import StateSpace

    if isinstance(G, Plant):
        return G
    if isinstance(G, StateSpace) or is_python_control(G, "StateSpace"):
        return plant_from_state_space(G, outputs=[name])
    return plant_from_transfer_function(G, output=name, states=None, name=None)


def _abcd(plant: Plant) -> tuple:
    """``(A, B, C, D)`` of a linear plant from ``u`` to its first output (its only state when it
    declares none), the disturbance aside."""
    if plant.outputs:
        h = sp.sympify(plant.outputs[0][1])
    elif len(plant.states) == 1:
        h = plant.states[0]
    else:
        raise InputError(f"{plant.name} declares no output: a block needs one (give C, or build it from a transfer "
                         "function)")
    X = list(plant.states)
    rhs = sp.Matrix(list(plant.rhs)).subs(plant.disturbance, 0) if X else sp.zeros(0, 1)
    A = rhs.jacobian(X) if X else sp.zeros(0, 0)
    B = rhs.jacobian([plant.input]) if X else sp.zeros(0, 1)
    h = sp.sympify(h).subs(plant.disturbance, 0)
    C = sp.Matrix([[sp.diff(h, x) for x in X]]) if X else sp.zeros(1, 0)
    D = sp.Matrix([[sp.diff(h, plant.input)]])
    moving = X + [plant.input]
    if any(e.has(*moving) for M in (A, B, C, D) for e in M):
        raise InputError(f"{plant.name} is not linear: a block diagram takes linear blocks")
    return A, B, C, D


def _combine(blocks: Sequence[Plant], how: str, output: str, input: str, disturbance: str, name: str | None) -> Plant:
    parts = [_abcd(b) for b in blocks]
    A, B, C, D = parts[0]
    for A2, B2, C2, D2 in parts[1:]:
        n1, n2 = A.rows, A2.rows
        if how == "series":  # the output of the blocks so far drives the next one
            A = sp.BlockMatrix([[A, sp.zeros(n1, n2)], [B2 * C, A2]]).as_explicit() if n1 + n2 else sp.zeros(0, 0)
            B = sp.Matrix.vstack(B, B2 * D) if n1 + n2 else sp.zeros(0, 1)
            C = sp.Matrix.hstack(D2 * C, C2)
            D = D2 * D
        else:  # parallel: one input, outputs added
            A = sp.diag(A, A2) if n1 + n2 else sp.zeros(0, 0)
            B = sp.Matrix.vstack(B, B2)
            C = sp.Matrix.hstack(C, C2)
            D = D + D2
    n = A.rows
    states = [f"x{i}" for i in range(1, n + 1)]
    labels = " then ".join(b.name for b in blocks) if how == "series" else " plus ".join(b.name for b in blocks)
    step = Step(f"In {how}, {labels}: one state space, the disturbance entering with {maths(sp.Symbol(input))}:",
                sp.Tuple(sp.Eq(sp.Symbol("A"), A), sp.Eq(sp.Symbol("B"), B), sp.Eq(sp.Symbol("C"), C),
                         sp.Eq(sp.Symbol("D"), D)))
    return _plant(A, B, C, D, B, D, states, [output], input, disturbance, name or f"{how} connection", [step])


def series(*blocks, output: str = "y", input: str = "u", disturbance: str = "d", name: str | None = None) -> Plant:
    """The plant of ``blocks`` in series, the first one's input first: ``Y = G_k ... G_1 (U + D)``.

    >>> s = sp.Symbol("s")
    >>> from controlproofs.bridge import transfer_function
    >>> transfer_function(series(1/(s + 1), 2/(s + 3)))
    TransferFunction(2, s**2 + 4*s + 3, s)
    """
    if len(blocks) < 2:
        raise InputError("series takes two blocks or more")
    return _combine([_block(G, f"y{i}") for i, G in enumerate(blocks, 1)], "series", output, input, disturbance, name)


def parallel(*blocks, output: str = "y", input: str = "u", disturbance: str = "d", name: str | None = None) -> Plant:
    """The plant of ``blocks`` in parallel: one input, the outputs added, ``Y = (G_1 + ... + G_k)(U + D)``.

    Examples
    --------
    Two plants side by side, their outputs added:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> a = cp.plant_from_transfer_function(1 / (cp.s + 1))
    >>> b = cp.plant_from_transfer_function(2 / (cp.s + 3))
    >>> both = cp.parallel(a, b)
    >>> sp.factor(cp.transfer_function(both))
    TransferFunction(3*s + 5, (s + 1)*(s + 3), s)
    """
    if len(blocks) < 2:
        raise InputError("parallel takes two blocks or more")
    return _combine([_block(G, f"y{i}") for i, G in enumerate(blocks, 1)], "parallel", output, input, disturbance, name)


def _signal(name, what: str) -> sp.Symbol:
    if isinstance(name, sp.Symbol):
        return name
    if not isinstance(name, str) or not name.isidentifier():
        raise InputError(f"{what}: a name such as 'y' or 'r', not {name!r}")
    return sp.Symbol(name, real=True)


def _error(output, reference) -> tuple:
    y = _signal(output, "output")
    r = None if reference is None else _signal(reference, "reference")
    return y, r, (y * -1 if r is None else r - y)


def _gain(value, what: str) -> sp.Expr:
    """A gain: a SymPy expression, a number (made exact), or text read by the safe reader (each
    name in it a real symbol); never text given to ``sympify``, which evaluates Python."""
    from ..expressions import parse_with_names

    if isinstance(value, str):
        gain = parse_with_names(value, f"pid: the gain {what}")
    elif isinstance(value, bool) or not isinstance(value, (int, float, sp.Basic)) and not hasattr(value, "__float__"):
        raise InputError(f"pid: the gain {what} is a number, a SymPy expression or text, not {type(value).__name__}")
    elif isinstance(value, sp.Basic):
        gain = value
    else:
        gain = sp.nsimplify(float(value), rational=True) if not isinstance(value, int) else sp.Integer(value)
    if not isinstance(gain, sp.Expr) or gain.has(sp.nan, sp.oo, -sp.oo, sp.zoo):
        raise InputError(f"pid: the gain {what} is {gain}, not a finite expression")
    return gain


def pid(k_p=0, k_i=0, k_d=0, N=None, output="y", reference=None, integral: str = "z", filtered: str = "w",
        name: str | None = None, b=1, c=1) -> Law:
    """The PID law ``u = k_p e_p + k_i z + D(e_d)`` with ``e = r - y`` (``-y`` without a
    reference), ``z' = e``, and the derivative term filtered, ``D(s) = k_d s/(1 + s/N)`` as the
    filter state ``w' = N (e_d - w)`` and the term ``k_d N (e_d - w)``; without ``N`` it is
    ``k_d e_d'``: ``-k_d y'`` in the simulated loop (a constant reference; an algebraic loop where
    ``y'`` depends on ``u``), and ``k_d (c s r - s y)`` in the transfer function from ``r``, as the
    textbook's ``C(s) = k_p + k_i/s + k_d s`` on the error has it (``c = 0``: on the output only). The set-point weights of the two-degree-of-freedom PID (Astrom and
    Murray, *Feedback Systems*, sec. 11.5) give ``e_p = b r - y`` and ``e_d = c r - y``; ``b = c =
    1`` (the default) acts on the error throughout.

    Gains are symbols (real: their signs are for the analysis to find) or numbers.

    >>> k_p, k_d, N = sp.symbols("k_p k_d N", real=True)
    >>> pid(k_p, 0, k_d, N).integrals
    ((w, N*(-w - y)),)
    >>> pid(k_p, 0, k_d, N, reference="r", b=0, c=0).control
    -N*k_d*w - N*k_d*y - k_p*y
    """
    y, r, e = _error(output, reference)
    gains = [_gain(g, name) for g, name in ((k_p, "k_p"), (k_i, "k_i"), (k_d, "k_d"))]
    kp, ki, kd = gains
    wb, wc = _gain(b, "b"), _gain(c, "c")
    if r is None and (wb != 1 or wc != 1):
        raise InputError("pid: the set-point weights b and c weigh the reference; give reference= too")
    e_p = e if r is None else sp.expand(wb * r - y)
    e_d = e if r is None else sp.expand(wc * r - y)
    control = kp * e_p
    integrals, steps = [], []
    z, w = sp.Symbol(integral, real=True), sp.Symbol(filtered, real=True)
    if ki != 0:
        control += ki * z
        integrals.append((z, e))
    if kd != 0:
        if N is None:
            control += kd * rate(e_d)  # r' is 0 in the simulated loop, s r in the transfer function from r
            steps.append(Step(f"The derivative acts on {maths(e_d)}: its rate is {maths(rate(e_d))}, with "
                              f"${r}' = 0$ for a constant reference (and $s {r}$ in a transfer function from {maths(r)})."
                              if r is not None and e_d != -y else f"The derivative of $e = -{y}$ is $-{y}'$."))
        else:
            N = _gain(N, "N")
            control += kd * N * (e_d - w)
            integrals.append((w, N * (e_d - w)))
            said = "the error" if e_d == e else f"{maths(e_d)}"
            steps.append(Step(f"The derivative term $k_d s/(1 + s/N)$ filters {said}: ${w} = N/(s + N) ({sp.sstr(e_d)})$, "
                              f"and the term is $k_d N ({sp.sstr(e_d)} - {w})$, with", sp.Eq(rate(w), N * (e_d - w))))
    if r is not None and (wb != 1 or wc != 1):
        steps.append(Step(f"The set-point weights {maths(sp.Eq(sp.Symbol('b'), wb))} and {maths(sp.Eq(sp.Symbol('c'), wc))}: "
                          f"the proportional term acts on {maths(e_p)}, the derivative on {maths(e_d)}."))
    weights = [wb, wc] if r is not None else []
    parameters = tuple(sorted(set().union(*(g.free_symbols for g in gains + weights + [_gain(N or 0, "N")])), key=str))
    label = name or ("PID law" + (" with a derivative filter" if N is not None and kd != 0 else ""))
    return Law(sp.expand(control), parameters, tuple(integrals), label, inputs=(r,) if r is not None else (),
               steps=tuple(steps))


def compensator(C, output="y", reference=None, states: Sequence[str] | None = None, name: str | None = None) -> Law:
    """The law of a compensator given as a transfer function ``U = C(s) E``, ``e = r - y``
    (``-y`` without a reference): realised as ``z' = A_c z + B_c e``, ``u = C_c z + D_c e``. An
    improper ``C`` of one degree more (a PID without filter, ``(k_d s^2 + k_p s + k_i)/s``) gives
    its ``s`` term as ``e' = r' - y'``: ``-y'`` in a simulation with a constant reference, and
    ``s R(s)`` in the transfer function from ``r``, which is then the textbook's ``C G/(1 + C G)``.

    Raises
    ------
    InputError
        For a compensator improper by more than one degree, or of a type not accepted.

    >>> s, k = sp.symbols("s k")
    >>> law = compensator(k/s)
    >>> law.control, law.integrals
    (z1, ((z1, -k*y),))
    """
    y, r, e = _error(output, reference)
    b, a, slope = _proper_part(C)
    A, B, Cc, D = realise(b, a)
    n = A.rows
    names = list(states) if states is not None else [f"z{i}" for i in range(1, n + 1)]
    if len(names) != n:
        raise InputError(f"{len(names)} state names for a compensator of order {n}")
    zs = [sp.Symbol(x, real=True) for x in names]
    Z = sp.Matrix(zs) if n else sp.zeros(0, 1)
    control = ((Cc * Z)[0, 0] if n else 0) + D[0, 0] * e + slope * rate(e)  # r' is s r in a transfer function
    integrals = tuple((z, sp.expand(row)) for z, row in zip(zs, (A * Z + B * e) if n else []))
    free = set().union(*(sp.sympify(c).free_symbols for c in b + a)) | sp.sympify(slope).free_symbols
    S = sp.Symbol("s")
    shown = maths(sp.Eq(sp.Function("C")(S), sp.Add(*[c * S ** k for k, c in enumerate(b)]) /
                        sp.Add(*[c * S ** k for k, c in enumerate(a)]) + slope * S, evaluate=False))
    text = f"The compensator {shown} acts on {maths(sp.Eq(sp.Symbol('e'), e, evaluate=False))}, realised in observable canonical form"
    if slope != 0:
        text += (f"; its term in $s$ is {maths(slope * sp.Symbol('e_dot'))}, that is {maths(slope * rate(e))}" +
                 (f", with ${r}' = 0$ for a constant reference (and $s {r}$ in a transfer function from {maths(r)})"
                  if r is not None else ""))
    return Law(sp.expand(control), tuple(sorted(free, key=str)), integrals, name or "compensator",
               inputs=(r,) if r is not None else (), steps=(Step(text + "."),))


def _proper_part(C, what: str = "the compensator") -> tuple:
    """``(b, a, slope)``: the proper part of ``C`` and the coefficient of its ``s`` term (0 when
    ``C`` is proper)."""
    b, a, lam = read_transfer_function(C, proper=False)
    if len(b) <= len(a):
        return b, a, sp.Integer(0)
    num = sp.Poly(list(reversed(b)), lam)
    den = sp.Poly(list(reversed(a)), lam)
    quotient, remainder = sp.div(num, den)
    if quotient.degree() > 1:
        raise InputError(f"{what} is improper by {quotient.degree()} degrees: at most one (a derivative) is "
                         "realisable")
    proper = remainder + quotient.coeff_monomial(1) * den
    coefficients = list(reversed(proper.all_coeffs())) if not proper.is_zero else [sp.Integer(0)]
    return coefficients, a, quotient.coeff_monomial(lam)


def feedback(G, H=1, sign: int = -1, output: str = "y", reference="r", name: str | None = None) -> ClosedLoop:
    """The loop ``u = r + sign H(s) y`` around the plant ``G`` (negative feedback by default),
    with the reference ``r`` an input of the loop: ``loop.transfer_function("y", "r")`` is
    ``G/(1 + G H)``, as python-control's ``feedback(G, H)``. ``H`` is a number, an expression
    free of ``s``, or any block (its states become the law's, ``h1, h2, ...``); a block improper by
    one degree (a PID without filter, SymPy's ``PIDController(k_p, k_i, k_d)``) gives its ``s``
    term as the rate of ``y``.

    >>> s = sp.Symbol("s")
    >>> from controlproofs.bridge import transfer_function
    >>> transfer_function(feedback(1/(s + 1), 2/(s + 2)), "y", "r")
    TransferFunction(s + 2, s**2 + 3*s + 4, s)
    """
    if sign not in (1, -1):
        raise InputError(f"sign: 1 or -1 (positive or negative feedback), not {sign!r}")
    try:
        plant = _block(G, output)
    except InputError as err:
        if "is not proper" not in str(err):
            raise
        raise InputError(f"{err}; G is the plant of the loop (the forward path): a compensator C acts on the error "
                         "as close_loop(plant, compensator(C, reference='r')), or in the feedback path as "
                         "feedback(plant, C)") from None
    y = plant.outputs[0][0] if plant.outputs else plant.states[0]
    r = _signal(reference, "reference")
    if (isinstance(H, (int, float)) and not isinstance(H, bool)) or (isinstance(H, sp.Expr) and not _has_s(H)):
        gain = sp.nsimplify(H, rational=True) if isinstance(H, float) else sp.sympify(H)
        law = Law(r + sign * gain * y, tuple(sorted(gain.free_symbols, key=str)), name=f"feedback by {gain}",
                  inputs=(r,))
        return close_loop(plant, law, name)
    H, slope = _improper_path(H)
    path = _block(H, "y_H")
    A, B, C, D = _abcd(path)
    n = A.rows
    zs = [sp.Symbol(f"h{i}", real=True) for i in range(1, n + 1)]
    Z = sp.Matrix(zs) if n else sp.zeros(0, 1)
    measured = ((C * Z)[0, 0] if n else 0) + D[0, 0] * y + slope * rate(y)
    integrals = tuple((z, sp.expand(row)) for z, row in zip(zs, (A * Z + B * y) if n else []))
    held = ", ".join(maths(z) for z in zs) or "none"
    derivative = f" and its term in $s$ is {maths(slope * rate(y))}" if slope != 0 else ""
    step = Step(f"The feedback path $H$ ({path.name}) acts on {maths(y)}; with its states {held}{derivative}, its "
                "output is", measured)
    gains = tuple(path.parameters) + tuple(sorted(sp.sympify(slope).free_symbols - set(path.parameters), key=str))
    law = Law(sp.expand(r + sign * measured), gains, integrals, name="feedback through H(s)",
              inputs=(r,), steps=(step,))
    return close_loop(plant, law, name)


def _improper_path(H) -> tuple:
    """``(H_p, k)`` with ``H = H_p + k s``: a feedback path improper by one degree (a PID without
    filter on the measured output) as its proper part and the coefficient of its derivative."""
    from sympy.physics.control import StateSpace, TransferFunction

    if isinstance(H, (Plant, ClosedLoop, StateSpace)) or is_python_control(H, "StateSpace"):
        return H, sp.Integer(0)
    try:
        num, den, lam = read_transfer_function(H, proper=False)
    except InputError:
        return H, sp.Integer(0)  # _block names what is wrong with it
    if len(num) <= len(den):
        return H, sp.Integer(0)
    b, a, slope = _proper_part(H, "the feedback path H")
    return TransferFunction(sum(c * lam ** k for k, c in enumerate(b)), sum(c * lam ** k for k, c in enumerate(a)),
                            lam), slope


def _has_s(H) -> bool:
    if isinstance(H, (int, float)):
        return False
    return any(x.name == "s" for x in sp.sympify(H).free_symbols)
