"""Feed-forward cancellation, singular-perturbation order reduction and control peaks.

References
----------
H. K. Khalil, *Nonlinear Systems*, 3rd ed., 2002, ch. 11 (singular perturbation: the reduced
model at ``epsilon = 0`` and the boundary layer); P. Kokotovic, H. K. Khalil, J. O'Reilly,
*Singular Perturbation Methods in Control*, SIAM, 1999, ch. 1 (high-gain feedback).
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from ..errors import DerivationError
from ..model import ClosedLoop, Plant, Step, rate, t
from ..prose import maths
from .result import Result, fresh_symbol, names_in


@dataclass(frozen=True)
class FeedforwardResult(Result):
    """A :class:`Result` that also carries the plant seen by the feedback part of the control."""

    plant: Plant | None = None


def initial_value(x: sp.Symbol) -> sp.Symbol:
    """The symbol of ``x(0)``, named ``x_0`` (``v_0``, ``x1_0``).

    Examples
    --------
    The symbol of a state's initial value:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> cp.initial_value(sp.Symbol("x1", real=True))
    x1_0
    """
    return sp.Symbol(f"{x.name}_0", real=True)


def derive_feedforward(plant: Plant, feedback: sp.Symbol) -> FeedforwardResult:
    """The feed-forward ``u_ff`` that cancels the drift: ``u = u_ff + feedback``.

    ``u_ff`` solves ``f(x, u_ff, 0) = 0``: with no disturbance and no feedback the state rests.

    Returns
    -------
    FeedforwardResult
        ``u_ff``, the rate of each state under ``u = u_ff + feedback`` (named ``v_dot``, ...),
        and ``plant``: the plant with input ``feedback``.

    Examples
    --------
    The feed-forward that cancels a plant's drift:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> v, u, d = sp.symbols("v u d", real=True)
    >>> b, m = sp.symbols("b m", positive=True)
    >>> u_fb = sp.Symbol("u_fb", real=True)
    >>> surge = cp.Plant((v,), ((u - b * v * sp.Abs(v) + d) / m,), u, d, (b, m), name="surge model")
    >>> cp.derive_feedforward(surge, u_fb)["u_ff"]
    b*v*Abs(v)
    """
    u, d = plant.input, plant.disturbance
    driven = [(x, f) for x, f in zip(plant.states, plant.rhs) if sp.sympify(f).has(u)]
    if len(driven) != 1:
        raise DerivationError(f"{plant.name}: feed-forward needs u in exactly one equation")
    x, f = driven[0]
    steps = [Step(f"The drift of {maths(x)} (no control, no disturbance) is", f.subs({u: 0, d: 0}))]
    solutions = sp.solve(sp.Eq(f.subs(d, 0), 0), u)
    if len(solutions) != 1:
        raise DerivationError(f"{plant.name}: no unique feed-forward cancels the drift")
    u_ff = solutions[0]
    steps.append(Step("Choose the feed-forward that makes it vanish:", sp.Eq(sp.Symbol("u_ff"), u_ff)))
    rhs = tuple(sp.factor_terms(sp.cancel(g.subs(u, u_ff + feedback))) for g in plant.rhs)
    steps.append(Step(f"With {maths(sp.Eq(u, sp.Symbol('u_ff') + feedback, evaluate=False))} the drift cancels:", sp.Eq(rate(x), rhs[plant.states.index(x)])))
    used = set().union(*(g.free_symbols for g in rhs))
    reduced = Plant(plant.states, rhs, feedback, d, tuple(p for p in plant.parameters if p in used),
                    f"{plant.name} with feed-forward")
    quantities = {"u_ff": u_ff} | {rate(y).name: g for y, g in zip(plant.states, rhs)}
    return FeedforwardResult(quantities, tuple(steps), plant=reduced)


def reduce_singular_perturbation(loop: ClosedLoop, epsilon: sp.Symbol) -> Result:
    """The reduced model of a loop with small parameter ``epsilon`` (``tau``), at ``epsilon = 0``.

    A state whose rate grows like ``1/epsilon`` is fast: multiplying its equation by
    ``epsilon`` and setting ``epsilon = 0`` leaves an algebraic relation ``g(x) = 0`` (the slow
    manifold), so the order drops by the number of fast states. The slow states follow the
    reduced equations, solved by ``dsolve`` from their initial values.

    Returns
    -------
    Result
        ``manifold`` (``g``, or a tuple of them), ``order`` (of the reduced model) and
        ``<state>_reduced`` for every state, as functions of ``t``.

    Examples
    --------
    High gain on the first-order plant: at ``tau = 0`` the state is algebraic:

    >>> import controlproofs as cp
    >>> claim = cp.get_claim("first-order/high-gain/order-reduction")
    >>> claim.quantity("v_reduced").derived
    0
    """
    fast, algebraic = [], []
    steps = []
    for x, f in zip(loop.states, loop.rhs):
        g = sp.limit(sp.expand(epsilon * f), epsilon, 0)
        if g != 0:
            fast.append(x)
            algebraic.append(sp.factor(g))
            steps.append(Step(f"Multiply the equation of {maths(x)} by {maths(epsilon)}:", sp.Eq(epsilon * rate(x), sp.expand(epsilon * f))))
    if not fast:
        raise DerivationError(f"{loop.name}: no rate grows like 1/{epsilon}; nothing to reduce")
    steps.append(Step(f"At ${epsilon} = 0$ these become algebraic (the order drops by {len(fast)}):",
                      sp.Tuple(*[sp.Eq(0, g) for g in algebraic])))
    solved = sp.solve(algebraic, fast, dict=True)
    if len(solved) != 1:
        raise DerivationError(f"{loop.name}: the slow manifold does not give the fast states uniquely")
    on_manifold = solved[0]
    steps.append(Step("Solve for the fast state:" if len(fast) == 1 else "Solve for the fast states:", sp.Tuple(*[sp.Eq(x, e) for x, e in on_manifold.items()])))
    slow = [x for x in loop.states if x not in fast]
    reduced = {}
    if slow:
        funcs = {x: sp.Function(x.name)(t) for x in slow}
        equations = [sp.Eq(funcs[x].diff(t), sp.limit(f.subs(on_manifold), epsilon, 0).subs(funcs))
                     for x, f in zip(loop.states, loop.rhs) if x in slow]
        steps.append(Step("The reduced model:", sp.Tuple(*equations)))
        ics = {funcs[x].subs(t, 0): initial_value(x) for x in slow}
        solution = sp.dsolve(equations if len(equations) > 1 else equations[0], ics=ics)
        for eq in solution if isinstance(solution, list) else [solution]:
            reduced[next(x for x in slow if funcs[x] == eq.lhs)] = sp.simplify(eq.rhs)
        steps.append(Step("Its solution, from the initial values:", sp.Tuple(*[sp.Eq(x, e) for x, e in reduced.items()])))
    for x in fast:
        reduced[x] = sp.simplify(on_manifold[x].subs(reduced))
    quantities = {f"{x.name}_reduced": reduced[x] for x in loop.states}
    quantities["manifold"] = algebraic[0] if len(algebraic) == 1 else sp.Tuple(*algebraic)
    quantities["order"] = sp.Integer(len(slow))
    if len(fast) == 1 and slow:
        # the boundary layer: g in fast time t/epsilon, with the slow states frozen
        g, G = algebraic[0], fresh_symbol("g", names_in(loop) | {"t"}, real=True)
        g_rate = sp.expand(epsilon * sum(sp.diff(g, x) * f for x, f in zip(loop.states, loop.rhs)))
        (fast_of_g,) = sp.solve(sp.Eq(g, G), fast[0])
        layer = sp.factor(sp.limit(sp.expand(g_rate.subs(fast[0], fast_of_g)), epsilon, 0))
        steps.append(Step(f"In the fast time $t/{epsilon}$, the manifold variable {maths(sp.Eq(G, g, evaluate=False))} obeys, at "
                          f"${epsilon} = 0$ (the boundary layer):", sp.Eq(sp.Symbol(f"{G}_dot_fast"), layer)))
        decay = -sp.diff(layer, G)
        if decay.is_positive and not sp.expand(layer + decay * G).has(G):
            steps.append(Step(f"It decays at the rate {maths(decay)} in the fast time, that is within a time of order {maths(epsilon)}: "
                              "the boundary layer is exponentially stable (Tikhonov's condition)."))
        quantities["boundary_layer"] = layer
    return Result(quantities, tuple(steps), references=("Khalil, Nonlinear Systems, ch. 11",
                                                        "Kokotovic, Khalil, O'Reilly, ch. 1"))


def derive_free_response(loop: ClosedLoop) -> Result:
    """The solution of the loop with ``d = 0`` from ``x(0) = x_0``, by the matrix exponential.

    Examples
    --------
    The free response ``x(t) = exp(A t) x_0``:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x, u, d = sp.symbols("x u d", real=True)
    >>> k, D = sp.symbols("k D", positive=True)
    >>> loop = cp.close_loop(cp.Plant((x,), (u + d,), u, d, name="integrator"), cp.Law(-k * x, (k,), name="P law"))
    >>> cp.derive_free_response(loop)["x"]
    x_0*exp(-k*t)
    """
    A = sp.Matrix(loop.rhs).subs(loop.disturbance, 0).jacobian(loop.states)
    if A.has(*loop.states) or sp.simplify(A * sp.Matrix(loop.states) - sp.Matrix(loop.rhs).subs(loop.disturbance, 0)) != sp.zeros(len(loop.states), 1):
        raise DerivationError(f"{loop.name}: the free response needs a linear loop")
    x0 = sp.Matrix([initial_value(x) for x in loop.states])
    solution = sp.simplify((A * t).exp() * x0)
    steps = (Step("With $d = 0$ the loop is $x' = A x$, so $x(t) = exp(A t) x_0$:", sp.Tuple(*solution)),)
    return Result({x.name: e for x, e in zip(loop.states, solution)}, steps)


def derive_peak(loop: ClosedLoop, signal: sp.Expr, name: str = "u", initial_only: bool = False) -> Result:
    """The value at ``t = 0`` and the peak of ``|signal|`` along the free response (``d = 0``).

    The peak is ``|signal(0)|`` when ``signal(t)^2`` is non-increasing for ``t >= 0`` (shown by
    the sign of its derivative); otherwise only the initial value is returned. With
    ``initial_only`` the free response is not solved (a symbolic matrix exponential is costly):
    the signal is evaluated at the initial state.

    Returns
    -------
    Result
        ``initial`` and, when it could be shown, ``peak``.

    Examples
    --------
    The control at ``t = 0`` of a high-gain loop:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x, u, d = sp.symbols("x u d", real=True)
    >>> k, D = sp.symbols("k D", positive=True)
    >>> loop = cp.close_loop(cp.Plant((x,), (u + d,), u, d, name="integrator"), cp.Law(-k * x, (k,), name="P law"))
    >>> cp.derive_peak(loop, loop.control, initial_only=True)["initial"]
    -k*x_0
    """
    if initial_only:
        initial = sp.factor_terms(signal.subs(loop.disturbance, 0).subs({x: initial_value(x) for x in loop.states}))
        return Result({"initial": initial}, (Step(f"At $t = 0$, with $x = x_0$ and $d = 0$, ${name}$ is", initial),))
    response = derive_free_response(loop)
    along = signal.subs(loop.disturbance, 0).subs({x: response[x.name] for x in loop.states})
    steps = list(response.steps) + [Step(f"Along it, ${name}(t)$ is", sp.simplify(along))]
    initial = sp.simplify(along.subs(t, 0))
    steps.append(Step(f"At $t = 0$, ${name}$ is", initial))
    quantities = {"initial": initial}
    tau = sp.Symbol("t", positive=True)
    slope = sp.simplify(sp.diff(along ** 2, t).subs(t, tau))
    if slope.is_nonpositive:
        steps.append(Step(f"The derivative of ${name}^2$ in $t$ is {maths(sp.factor(slope))}, which is not positive for $t > 0$, "
                          f"so $|{name}|$ is largest at $t = 0$:",
                          sp.Abs(initial)))
        quantities["peak"] = sp.Abs(initial)
    return Result(quantities, tuple(steps))


def derive_error_order(slow_eigenvalue: sp.Expr, reduced_solution: sp.Expr, epsilon: sp.Symbol,
                       state: sp.Symbol) -> Result:
    """The order in ``epsilon`` of the error between the full and the reduced solution.

    The reduced solution decays at ``rate = (x_r)'/x_r``; the slow eigenvalue's series differs from
    it first at some power of ``epsilon``. After the boundary layer the full solution is the slow
    mode, so the error is of that order (Khalil, Theorem 11.1).

    Returns
    -------
    Result
        ``error_order``.

    Examples
    --------
    High gain: the order in ``tau`` of the error of the reduced solution:

    >>> import controlproofs as cp
    >>> claim = cp.get_claim("high-gain/tikhonov")
    >>> claim.quantity("error_order").derived
    1
    """
    reduced_rate = sp.simplify(sp.diff(reduced_solution, t) / reduced_solution)
    steps = [Step(f"The reduced {maths(state)} decays at the rate", reduced_rate)]
    gap = sp.expand(slow_eigenvalue - reduced_rate)
    if gap == 0:
        raise DerivationError("the slow eigenvalue equals the reduced rate; no error order to derive")
    order = min(sp.Poly(gap, epsilon).monoms())[0]
    steps.append(Step(f"The slow eigenvalue differs from it by {maths(gap)}, of order {maths(epsilon ** order)}: the error "
                      "order is", sp.Integer(order)))
    steps.append(Step(f"After the boundary layer the full solution is the slow mode, so it is within {maths(sp.Function('O')(epsilon ** order))} "
                      "of the reduced one (Tikhonov)."))
    return Result({"error_order": sp.Integer(order)}, tuple(steps), references=("Khalil, Nonlinear Systems, "
                                                                               "Theorem 11.1",))
