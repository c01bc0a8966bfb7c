"""Switching maps of sign-based laws on the double integrator: the twisting half-turn.

In each quadrant of ``(x1, x2)`` a law ``u = -k1 sign(x1) - k2 sign(x2)`` is constant, so the
trajectory is a parabolic arc. From ``(0, v0)`` the arc in ``x1 > 0, x2 > 0`` reaches the
``x1``-axis, the arc in ``x1 > 0, x2 < 0`` returns to ``x2``-axis at ``(0, -q v0)``: the half-turn
map is linear, ``v -> q v``, and the times of the arcs are proportional to ``v``, so the
crossings form a geometric series whose sum is the finite convergence time.

References
----------
A. Levant, "Sliding order and sliding accuracy in sliding mode control", Int. J. Control 58(6),
1993; Y. Shtessel, C. Edwards, L. Fridman, A. Levant, *Sliding Mode Control and Observation*,
2014, ch. 4 (twisting).
"""

from __future__ import annotations

import sympy as sp

from ..errors import DerivationError
from ..model import ClosedLoop, Step
from ..prose import maths
from .conditions import condition_from_atoms, is_positive_given, normalize_condition, positives_of, simplify_given
from .result import Result

_t = sp.Symbol("t", positive=True)


def _arc(a, x1_start, x2_start):
    """The arc of ``x1' = x2``, ``x2' = a`` (constant) from ``(x1_start, x2_start)``, by integration."""
    x2 = x2_start + sp.integrate(a, (_t, 0, _t))
    return x1_start + sp.integrate(x2, (_t, 0, _t)), x2


def _accelerations(loop: ClosedLoop, x1, x2, d_first, d_second):
    g = loop.rate(x2)
    a1 = g.subs({sp.sign(x1): 1, sp.sign(x2): 1, loop.disturbance: d_first})
    a2 = g.subs({sp.sign(x1): 1, sp.sign(x2): -1, loop.disturbance: d_second})
    if a1.has(x1, x2) or a2.has(x1, x2):
        raise DerivationError(f"{loop.name}: x2' is not constant in each quadrant")
    return a1, a2


def derive_half_turn(loop: ClosedLoop, x1: sp.Symbol, x2: sp.Symbol, region: sp.Basic = sp.true,
                     D: sp.Symbol | None = None) -> Result:
    """The half-turn map ``v -> q v`` of the loop on the ``x2``-axis, and the time it takes.

    With ``D``, the disturbance is any ``|d| <= D`` and the worst one is found: ``q`` as a
    function of the disturbance on each arc is differentiated to find the direction that makes
    it largest. The conditions under which every arc still ends on the next axis, and the worst
    ``q`` is below 1, are then derived.

    Returns
    -------
    Result
        ``q``, ``half_time`` (the time of the half-turn from ``v0 = 1``) and ``accelerations``;
        with ``D`` also ``q_worst`` and ``condition``.

    Examples
    --------
    Twisting: each half turn shrinks the crossing of the ``x2`` axis by ``q``:

    >>> import controlproofs as cp
    >>> claim = cp.get_claim("double-integrator/twisting/zero-crossings")
    >>> claim.quantity("q").derived
    sqrt(k1 - k2)/sqrt(k1 + k2)
    """
    positive = positives_of(region)
    v0 = sp.Symbol("v0", positive=True)
    d1, d2 = sp.symbols("d_1 d_2", real=True)
    a1, a2 = _accelerations(loop, x1, x2, d1 if D is not None else 0, d2 if D is not None else 0)
    steps = [Step(f"In each quadrant the law is constant; with ${x1} > 0$, ${x2}'$ is", sp.Tuple(
        sp.Eq(sp.Symbol("a_1"), a1), sp.Eq(sp.Symbol("a_2"), a2)))]
    A1, A2 = sp.symbols("a_1 a_2", negative=True)
    X1, X2 = _arc(A1, 0, v0)
    steps.append(Step(f"From ${x1} = 0$, ${x2} = v0$ in the quadrant ${x1} > 0$, ${x2} > 0$ the arc is a parabola:", sp.Tuple(X1, X2)))
    (t1,) = sp.solve(X2, _t)
    top = sp.simplify(X1.subs(_t, t1))
    steps.append(Step(f"It reaches ${x2} = 0$ at {maths(sp.Eq(sp.Symbol('t_1'), t1.subs(A1, sp.Symbol('a_1')), evaluate=False))}, where ${x1}$ is", top))
    Y1, Y2 = _arc(A2, top, 0)
    t2 = [r for r in sp.solve(Y1, _t) if r.is_positive is not False][0]
    v1 = sp.simplify(Y2.subs(_t, t2))
    steps.append(Step(f"Then in ${x1} > 0$, ${x2} < 0$ it returns to ${x1} = 0$ at the time $t_2 = sqrt(-2 {x1}/a_2)$, where "
                      f"${x2}$ is", v1))
    q_general = sp.simplify(-v1 / v0)
    steps.append(Step("The half turn maps the crossing $v$ to $q v$, with $q = sqrt(a_2/a_1)$:", q_general))
    steps.append(Step("The law is odd ($u(-x) = -u(x)$), so the next half turn, from the crossing $-q v0$, is its "
                      "mirror image with the same $q$."))
    half_time = sp.simplify((t1 + t2) / v0)
    quantities = {"accelerations": sp.Tuple(a1, a2)}
    nominal = {A1: a1.subs({d1: 0, d2: 0}), A2: a2.subs({d1: 0, d2: 0})}
    q = simplify_given(q_general.subs(nominal), positive)
    steps.append(Step("With $d = 0$, $q$ is", q))
    quantities["q"] = q
    quantities["half_time"] = simplify_given(half_time.subs(nominal), positive)
    steps.append(Step("The half turn from the crossing $v0$ takes the time $v0$ times", quantities["half_time"]))
    if D is not None:
        q_d = q_general.subs({A1: a1, A2: a2})
        worst = {}
        for A, a, di in ((A1, a1, d1), (A2, a2, d2)):
            # on an arc that ends on the next axis a_i < 0, which is A's assumption
            slope = sp.simplify(sp.diff(q_general ** 2, A) * sp.diff(a, di))
            if slope.is_positive:
                worst[di] = D
            elif slope.is_negative:
                worst[di] = -D
            else:
                raise DerivationError(f"the sign of d(q^2)/d{di} = {slope} could not be decided")
            steps.append(Step(f"The derivative of $q^2$ in {maths(di)} is {maths(slope)} (with ${A} < 0$ on the arc), so "
                              f"the worst {maths(di)} is", worst[di]))
        q_worst = sp.simplify(q_d.subs(worst))
        steps.append(Step("The worst disturbance then gives", q_worst))
        reach = [sp.StrictLessThan(a.subs({d1: D, d2: D}), 0) for a in (a1, a2)]
        steps.append(Step("Every arc ends on the next axis, whatever $|d| <= D$, when each $a_i < 0$ at its largest:",
                          sp.And(*reach)))
        shrink = sp.StrictLessThan(q_worst ** 2, 1)
        # where every arc ends on the next axis, -a_i > 0: use that to simplify q_worst < 1
        reached = tuple(-r.lhs for r in reach)
        atoms = normalize_condition(sp.And(*reach), positive) | normalize_condition(shrink, positive + reached)
        atoms = _drop_implied(atoms)
        condition = condition_from_atoms(atoms)
        steps.append(Step("The worst crossing shrinks when $q_worst < 1$; together (dropping what the others imply):",
                          condition))
        quantities["q_worst"] = q_worst
        quantities["condition"] = condition
    return Result(quantities, tuple(steps), references=("Levant (1993); Shtessel et al. (2014), ch. 4",))


def _drop_implied(atoms: frozenset) -> frozenset:
    """Drop ``g > 0`` when another atom ``h > 0`` has ``g - h`` positive by assumption."""
    kept = set(atoms)
    for g in sorted(atoms, key=lambda a: sp.default_sort_key(a[0])):
        if g[1] != ">":
            continue
        for h in kept - {g}:
            if h[1] == ">" and sp.expand(g[0] - h[0]).is_positive:
                kept.discard(g)
                break
    return frozenset(kept)


def derive_convergence_time(half_turn: Result, v0: sp.Symbol, region: sp.Basic = sp.true) -> Result:
    """The finite time to the origin from ``(0, v0)``: the sum of the half-turn times.

    The ``n``-th half-turn starts at speed ``v0 q^n`` and takes ``half_time * v0 q^n``; SymPy sums
    the geometric series, which converges because ``q < 1`` (shown from its square).

    Returns
    -------
    Result
        ``T`` and ``q_below_one`` (True when shown).

    Examples
    --------
    Twisting: the half turns' times summed to the time to reach the origin:

    >>> import controlproofs as cp
    >>> claim = cp.get_claim("double-integrator/twisting/finite-time")
    >>> claim.quantity("T").derived
    x2_0*(k1 + k2 + sqrt(k1**2 - k2**2))/(sqrt(k1 - k2)*(k1 + k2)**(3/2)*(-sqrt(k1 - k2)/sqrt(k1 + k2) + 1))
    """
    positive = positives_of(region)
    q, tau = half_turn["q"], half_turn["half_time"]
    below = is_positive_given(1 - q ** 2, positive)
    if below is not True:
        raise DerivationError(f"q = {q} could not be shown below 1")
    n = sp.Symbol("n", integer=True, nonnegative=True)
    Q = sp.Symbol("q", positive=True)
    geometric = sp.Sum(Q ** n, (n, 0, sp.oo))
    summed = sp.piecewise_fold(geometric.doit())
    if isinstance(summed, sp.Piecewise):
        # the branch of the convergent series: its condition holds for q = 1/2
        summed = next(e for e, c in summed.args if c.subs(Q, sp.Rational(1, 2)) is sp.true)
    steps = [Step("$q < 1$, so the crossing speeds $v0 q^n$ form a convergent geometric series:", sp.Lt(q, 1)),
             Step("The $n$-th half turn takes the time $T_half v0 q^n$; the time to the origin is $T_half v0$ times",
                  sp.Eq(geometric, summed))]
    T = sp.factor_terms(tau * v0 * summed.subs(Q, q))
    steps.append(Step("with this $q$:", T))
    steps.append(Step("The crossings of both axes accumulate at $T$: infinitely many zero crossings in finite time."))
    return Result({"T": T}, tuple(steps))
