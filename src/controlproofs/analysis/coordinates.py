"""Coordinate changes along a closed loop: polar, modal (decoupling), energy; limits of a solution.

Every rate here is computed by the chain rule along the loop, ``F' = grad F . f``, and simplified
by SymPy; nothing is assumed of the result.
"""

from __future__ import annotations

import sympy as sp

from ..errors import DerivationError
from ..model import ClosedLoop, Step, t
from .linear import derive_eigenvalues, linearize, s
from .result import Result
from ..prose import maths


def rate_along(loop: ClosedLoop, F: sp.Expr) -> sp.Expr:
    """``dF/dt`` along the loop: ``sum_i dF/dx_i * x_i'`` (with ``d`` as in the loop).

    Examples
    --------
    The rate of an expression along a loop's trajectories:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x, u, d = sp.symbols("x u d", real=True)
    >>> k, D = sp.symbols("k D", positive=True)
    >>> loop = cp.close_loop(cp.Plant((x,), (u + d,), u, d, name="integrator"), cp.Law(-k * x, (k,), name="P law"))
    >>> cp.rate_along(loop, x**2 / 2)
    x*(d - k*x)
    """
    return sum(sp.diff(F, x) * f for x, f in zip(loop.states, loop.rhs))


def derive_polar(loop: ClosedLoop, x: sp.Symbol, y: sp.Symbol, scale: sp.Expr) -> Result:
    """Polar coordinates ``r = sqrt((scale x)^2 + y^2)``, ``tan(theta) = y/(scale x)`` along the loop.

    ``r'`` comes from the chain rule. ``theta'`` comes from differentiating ``tan(theta)``:
    ``sec(theta)^2 theta' = d/dt (y/(scale x))``, and ``sec^2 = 1 + tan^2`` removes ``theta``.
    When ``theta'`` is a constant the motion is periodic with ``period = 2 pi/|theta'|``.

    Returns
    -------
    Result
        ``r``, ``theta`` (``atan2``), ``r_dot``, ``theta_dot`` and, when ``theta'`` is constant,
        ``period``.

    Examples
    --------
    Position-only feedback turns at a constant rate in polar coordinates:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x1, x2, u, d = sp.symbols("x1 x2 u d", real=True)
    >>> plant = cp.Plant((x1, x2), (x2, u + d), u, d, name="double integrator")
    >>> k = sp.Symbol("k", positive=True)
    >>> loop = cp.close_loop(plant, cp.Law(-k * x1, (k,)))
    >>> polar = cp.derive_polar(loop, x1, x2, sp.sqrt(k))
    >>> polar["r_dot"], polar["theta_dot"]
    (0, -sqrt(k))
    """
    loop = _undisturbed(loop)
    r = sp.sqrt((scale * x) ** 2 + y ** 2)
    tan = y / (scale * x)
    steps = [Step("Polar coordinates:", sp.Tuple(sp.Eq(sp.Symbol("r"), r), sp.Eq(sp.tan(sp.Symbol("theta")), tan)))]
    r_dot = sp.simplify(rate_along(loop, r))
    steps.append(Step(f"By the chain rule along the loop, $r' = ({sp.sstr(scale ** 2)} {x} {x}' + {y} {y}')/r$ is", r_dot))
    tan_dot = sp.simplify(rate_along(loop, tan))
    steps.append(Step("Differentiate $tan(theta)$: $sec(theta)^2 theta'$ is", tan_dot))
    theta_dot = sp.simplify(tan_dot / (1 + tan ** 2))
    steps.append(Step("With $sec(theta)^2 = 1 + tan(theta)^2$, $theta'$ is", theta_dot))
    quantities = {"r": r, "theta": sp.atan2(y, scale * x), "r_dot": r_dot, "theta_dot": theta_dot}
    if not theta_dot.has(*loop.states):
        period = sp.simplify(2 * sp.pi / sp.Abs(theta_dot))
        steps.append(Step("$r$ is constant and $theta$ turns at a constant rate: a closed orbit, of period $2 pi/|theta'|$:", period))
        quantities["period"] = period
    return Result(quantities, tuple(steps))


def _undisturbed(loop: ClosedLoop) -> ClosedLoop:
    rhs = tuple(sp.sympify(f).subs(loop.disturbance, 0) for f in loop.rhs)
    return ClosedLoop(loop.states, rhs, loop.disturbance, loop.parameters, loop.control, loop.plant, loop.law,
                      loop.solvable, loop.steps, loop.name)


def derive_modal_coordinates(loop: ClosedLoop) -> Result:
    """The coordinates ``xi_i = w_i . x`` with ``xi_i' = lambda_i xi_i`` of a linear 2-state loop.

    ``w_i`` is a left eigenvector of ``A`` for ``lambda_i`` (``w_i A = lambda_i w_i``), normalised
    so that its last entry is 1. Each ``xi_i' - lambda_i xi_i`` is shown to vanish by
    substitution. The two coordinates are independent only when the eigenvalues differ: the
    determinant of the change of coordinates is computed, and at a repeated root ``A - lambda I``
    is shown nonzero with ``(A - lambda I)^2 = 0``: a Jordan block, which no coordinates decouple.

    Returns
    -------
    Result
        ``xi1``, ``xi2``, ``lambda1``, ``lambda2``, ``det`` and ``repeated`` (the condition on
        the parameters for a repeated root).

    Examples
    --------
    PD on the double integrator decouples in the coordinates of its eigenvectors:

    >>> import controlproofs as cp
    >>> claim = cp.get_claim("double-integrator/pd/decoupling")
    >>> claim.quantity("xi1").derived
    k2*x1/2 + x1*sqrt(-4*k1 + k2**2)/2 + x2
    """
    A = linearize(loop)
    if A.shape != (2, 2):
        raise DerivationError(f"{loop.name}: modal coordinates are implemented for 2 states")
    poly = sp.collect(sp.expand((s * sp.eye(2) - A).det()), s)
    eig = derive_eigenvalues(poly)["eigenvalues"]
    if len(set(eig)) != 2:
        raise DerivationError(f"{loop.name}: the eigenvalues {eig} are repeated for every parameter value")
    lam1, lam2 = sorted(eig, key=sp.default_sort_key)[::-1]
    steps = [Step("The eigenvalues of A:", sp.Tuple(sp.Eq(sp.Symbol("lambda1"), lam1), sp.Eq(sp.Symbol("lambda2"), lam2)))]
    xs = sp.Matrix(loop.states)
    coords = []
    for k, lam in ((1, lam1), (2, lam2)):
        a = sp.Dummy("a")
        w = sp.Matrix([[a, 1]])
        (sol,) = sp.solve(list(w * A - lam * w), a, dict=True)
        w = w.subs(sol)
        other = lam2 if k == 1 else lam1
        w = w.applyfunc(lambda e: _prefer(e, -other))
        xi = sp.expand((w * xs)[0])
        residual = sp.simplify(rate_along(loop, xi).subs(loop.disturbance, 0) - lam * xi)
        if residual != 0:
            raise DerivationError(f"{loop.name}: xi{k} = {xi} does not decouple (residual {residual})")
        steps.append(Step(f"$xi_{k} = w_{k} x$ with the left eigenvector $w_{k} A = lambda_{k} w_{k}$; along the loop "
                          f"$xi_{k}' - lambda_{k} xi_{k} = 0$:",
                          sp.Eq(sp.Symbol(f"xi{k}"), xi)))
        coords.append((xi, w))
    T = sp.Matrix.vstack(coords[0][1], coords[1][1])
    det = sp.factor(sp.simplify(T.det()))
    steps.append(Step("The change of coordinates to $xi_1$, $xi_2$ has the determinant", det))
    radicand = [b for b in sp.preorder_traversal(det, keys=True) if isinstance(b, sp.Pow) and b.exp == sp.S.Half]
    repeated = sp.Eq(radicand[0].base, 0) if radicand else sp.Eq(det, 0)
    steps.append(Step("It vanishes, and the coordinates coincide, exactly when the root is repeated:", repeated))
    notes = []
    free = sorted(repeated.lhs.free_symbols, key=str)
    if free:
        (at,) = sp.solve(repeated, free[0], dict=True)[:1]
        lam = sp.simplify(lam1.subs(at))
        N = sp.simplify((A - lam * sp.eye(2)).subs(at))
        if N != sp.zeros(2, 2) and sp.simplify(N * N) == sp.zeros(2, 2):
            steps.append(Step(f"There (with {maths(sp.Eq(free[0], at[free[0]], evaluate=False))}) $A - lambda I$ is not zero but its square is: "
                              "a Jordan block, which does not decouple:", N))
            notes.append("At a repeated root the loop does not decouple: x(t) contains t exp(lambda t).")
    return Result({"xi1": coords[0][0], "xi2": coords[1][0], "lambda1": lam1, "lambda2": lam2, "det": det,
                   "repeated": repeated}, tuple(steps), tuple(notes))


def _prefer(e: sp.Expr, form: sp.Expr) -> sp.Expr:
    """``form`` when SymPy shows it equals ``e`` (a tidier way to write the same entry)."""
    return form if sp.simplify(sp.radsimp(e - form)) == 0 else e


def derive_energy(loop: ClosedLoop, position: sp.Symbol, velocity: sp.Symbol) -> Result:
    """The energy of ``position' = velocity``, ``velocity' = g(position)``: ``v^2/2 - int_0^x g``.

    Its rate along the loop is computed and shown to vanish (a conserved quantity).

    Returns
    -------
    Result
        ``energy`` and ``energy_dot``.

    Examples
    --------
    The relay ``u = -k sign(x1)`` conserves an energy:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x1, x2, u, d = sp.symbols("x1 x2 u d", real=True)
    >>> plant = cp.Plant((x1, x2), (x2, u + d), u, d, name="double integrator")
    >>> k = sp.Symbol("k", positive=True)
    >>> loop = cp.close_loop(plant, cp.Law(-k * sp.sign(x1), (k,)))
    >>> cp.derive_energy(loop, x1, x2)["energy"]
    k*Abs(x1) + x2**2/2
    """
    loop = _undisturbed(loop)
    if sp.simplify(loop.rate(position) - velocity) != 0:
        raise DerivationError(f"{loop.name}: {position}' is not {velocity}")
    g = loop.rate(velocity)
    if g.has(velocity):
        raise DerivationError(f"{loop.name}: {velocity}' depends on {velocity}; no energy is conserved")
    xi = sp.Dummy("xi", real=True)
    potential = sp.simplify(-sp.integrate(g.subs(position, xi), (xi, 0, position)))
    potential = _as_abs(potential, position)
    steps = [Step(f"The force is ${velocity}' = g({position})$:", g),
             Step(f"Its potential $P$, minus the integral of $g$ from $0$ to {maths(position)}:", potential)]
    energy = velocity ** 2 / 2 + potential
    energy_dot = sp.simplify(rate_along(loop, energy))
    steps.append(Step(f"The energy $E = {velocity}^2/2 + P$ has, along the loop, the rate $E'$:", energy_dot))
    if energy_dot == 0:
        steps.append(Step("$E$ is therefore conserved: every trajectory stays on its level set, a closed orbit."))
    return Result({"energy": energy, "energy_dot": energy_dot}, tuple(steps))


def _as_abs(expr: sp.Expr, x: sp.Symbol) -> sp.Expr:
    """``Piecewise((-c x, x < 0), (c x, True))``, as integrating ``c sign(x)`` gives, is ``c |x|``."""
    if isinstance(expr, sp.Piecewise) and len(expr.args) == 2:
        (neg, cond), (pos, _) = expr.args
        c = sp.cancel(pos / x)
        if cond == (x < 0) and not c.has(x) and sp.simplify(neg + pos) == 0:
            return c * sp.Abs(x)
    return expr


def derive_limits(solution: Result, names, var: sp.Symbol = t) -> Result:
    """``limit(x(t), t, oo)`` of each named entry of ``solution``, named ``<name>_inf``.

    Examples
    --------
    The limits as ``t -> oo`` of a free response:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x, u, d = sp.symbols("x u d", real=True)
    >>> k, D = sp.symbols("k D", positive=True)
    >>> loop = cp.close_loop(cp.Plant((x,), (u + d,), u, d, name="integrator"), cp.Law(-k * x, (k,), name="P law"))
    >>> limits = cp.derive_limits(cp.derive_free_response(loop), ["x"])
    >>> limits["x_inf"]
    0
    """
    steps, out = [], {}
    for name in names:
        value = sp.limit(solution[name], var, sp.oo)
        steps.append(Step(f"As ${var} -> oo$, ${name}({var})$ tends to", value))
        out[f"{name}_inf"] = sp.simplify(value)
    return Result(out, tuple(steps))
