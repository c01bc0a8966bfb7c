"""Sliding sets and cited conditions for sliding-mode laws.

References
----------
V. Utkin, *Sliding Modes in Control and Optimization*, 1992 (equivalent control);
A. Levant, "Sliding order and sliding accuracy in sliding mode control", Int. J. Control 58(6),
1993 (the super-twisting sufficient condition).
"""

from __future__ import annotations

import sympy as sp

from ..errors import DerivationError
from ..model import ClosedLoop, Step
from .coordinates import rate_along
from .result import Result
from ..prose import maths


def derive_sliding_set(loop: ClosedLoop, sigma: sp.Expr, unknown: sp.Symbol) -> Result:
    """On the second-order sliding set ``sigma = sigma' = 0``, solve ``sigma' = 0`` for ``unknown``.

    ``sigma'`` is computed along the loop; its terms that vanish with ``sigma``
    (``sqrt(|sigma|) sign(sigma)``) drop out on the set.

    Returns
    -------
    Result
        ``sigma_dot`` and ``<unknown>_inf``.

    Examples
    --------
    Super-twisting: on ``sigma = 0`` the integral state cancels the disturbance:

    >>> import controlproofs as cp
    >>> claim = cp.get_claim("double-integrator/super-twisting")
    >>> claim.quantity("phi_inf").derived
    -d
    """
    sigma_dot = sp.expand(rate_along(loop, sigma))
    steps = [Step(f"Along the loop, {maths(sp.Eq(sp.Symbol('sigma'), sigma, evaluate=False))} has", sp.Eq(sp.Symbol("sigma_dot"), sigma_dot))]
    s = sp.Symbol("sigma", real=True)
    free = sigma_dot
    x_last = loop.states[-1]
    for x in loop.states:
        if sigma.has(x) and sp.diff(sigma, x) != 0:
            x_last = x
    (expr_x,) = sp.solve(sp.Eq(sigma, s), x_last)
    in_sigma = sp.expand(free.subs(x_last, expr_x))
    if in_sigma.has(*[x for x in loop.states if x != unknown]):
        raise DerivationError(f"sigma' = {in_sigma} is not a function of sigma and {unknown} alone")
    steps.append(Step("In terms of $sigma$:", sp.Eq(sp.Symbol("sigma_dot"), in_sigma)))
    on_set = sp.limit(in_sigma, s, 0)
    steps.append(Step("On the set $sigma = 0$ the terms that vanish with $sigma$ drop out, and $sigma'$ is", on_set))
    (value,) = sp.solve(sp.Eq(on_set, 0), unknown)
    steps.append(Step(f"Staying on it ($sigma' = 0$) requires that {maths(unknown)} be", value))
    return Result({"sigma_dot": in_sigma, f"{unknown.name}_inf": value}, tuple(steps))


def cite_condition(condition: sp.Basic, reference: str, remark: str = "") -> Result:
    """A condition taken from the literature, not derived here; the step says so and cites it.

    The claim that carries it checks it numerically; the symbolic check then compares the
    lecture's statement with the cited condition.

    Examples
    --------
    A condition taken from the literature, cited rather than derived:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> k1, k2, L = sp.symbols("k1 k2 L", positive=True)
    >>> result = cp.cite_condition(k2 > L, "A. Levant, Int. J. Control 58(6), 1993")
    >>> result["condition"], result.references
    (k2 > L, ('A. Levant, Int. J. Control 58(6), 1993',))
    """
    steps = [Step(f"Cited, not derived: {reference} gives the sufficient condition", condition)]
    if remark:
        steps.append(Step(remark))
    return Result({"condition": condition}, tuple(steps), references=(reference,))


def derive_equivalent_control(loop: ClosedLoop, sigma: sp.Expr, control: sp.Symbol) -> Result:
    """The equivalent control: the ``u`` that keeps ``sigma' = 0`` on ``sigma = 0`` (Utkin).

    ``sigma'`` is computed along the *plant* with ``u`` left free, and solved for ``u``.

    Returns
    -------
    Result
        ``u_eq``.

    Examples
    --------
    The control that keeps ``sigma = x2 + c x1`` at zero:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x1, x2, u, d = sp.symbols("x1 x2 u d", real=True)
    >>> plant = cp.Plant((x1, x2), (x2, u + d), u, d, name="double integrator")
    >>> c, K = sp.symbols("c K", positive=True)
    >>> sigma = x2 + c * x1
    >>> loop = cp.close_loop(plant, cp.Law(-c * x2 - K * sp.sign(sigma), (c, K)))
    >>> cp.derive_equivalent_control(loop, sigma, u)["u_eq"]
    -c*x2 - d
    """
    plant = loop.plant
    sigma_dot = sp.expand(sum(sp.diff(sigma, x) * f for x, f in zip(plant.states, plant.rhs)))
    steps = [Step(f"Along the plant, with {maths(plant.input)} free, $sigma'$ is", sigma_dot)]
    (u_eq,) = sp.solve(sp.Eq(sigma_dot, 0), plant.input)
    steps.append(Step("On $sigma = 0$, $sigma' = 0$ gives the equivalent (average) control:", sp.Eq(sp.Symbol("u_eq"), u_eq)))
    return Result({"u_eq": u_eq}, tuple(steps), references=("Utkin, Sliding Modes in Control and Optimization, 1992",))


def derive_reaching(loop: ClosedLoop, sigma: sp.Expr, D: sp.Symbol, eta: sp.Symbol, gain: sp.Symbol) -> Result:
    """The reaching condition ``sigma sigma' <= -eta |sigma|`` and the reaching-time bound.

    ``sigma'`` along the loop is ``a - gain sign(sigma) + d`` with ``a = 0`` for the law that
    cancels the rest. With ``|d| <= D`` and ``gain = D + eta``: ``sigma sigma' <= -(gain - D)|sigma|
    = -eta |sigma|``, so ``d|sigma|/dt <= -eta`` and ``sigma = 0`` is reached by ``|sigma(0)|/eta``.

    Returns
    -------
    Result
        ``sigma_dot``, ``reach_time_bound`` (in the initial states ``x_0``), ``u_bound`` and the
        sliding dynamics ``sliding`` (the remaining state's rate on ``sigma = 0``).

    Examples
    --------
    Sliding mode with a finite gain ``K = D + eta``: the reaching time and the control bound:

    >>> import controlproofs as cp
    >>> claim = cp.get_claim("sliding-mode/finite-gain")
    >>> claim.quantity("reach_time_bound").derived
    Abs(c*x1_0 + x2_0)/eta
    """
    from .reduction import initial_value

    sigma_dot = sp.expand(rate_along(loop, sigma))
    steps = [Step("Along the loop, $sigma'$ is", sigma_dot)]
    w = sp.Dummy("w", real=True)
    affine = sigma_dot.subs(sp.sign(sigma), w)
    rest = sp.simplify(affine.subs(w, 0) - loop.disturbance)
    if rest != 0 or affine.has(*loop.states):
        raise DerivationError(f"sigma' = {sigma_dot} is not -K sign(sigma) + d")
    K = -sp.diff(affine, w)
    steps.append(Step("Then $sigma sigma' = -K |sigma| + sigma d <= -(K - D) |sigma|$, with $K$ being", K))
    margin = sp.simplify(K - D)
    steps.append(Step("With $K = D + eta$ the margin is", margin))
    if sp.simplify(margin - eta) != 0:
        raise DerivationError(f"the gain {K} is not D + eta")
    steps.append(Step("Hence the rate of $|sigma|$ is at most $-eta$: $sigma$ reaches $0$ by the time $|sigma_0|/eta$, with a bounded control."))
    sigma0 = sigma.subs({x: initial_value(x) for x in loop.states})
    bound = sp.Abs(sigma0) / eta
    steps.append(Step("The reaching-time bound:", sp.Eq(sp.Symbol("t_r"), bound)))
    u = loop.law.control.subs(sp.sign(sigma), w)
    terms = sp.Add.make_args(sp.expand(u))
    u_bound = sum(sp.Abs(term).subs(sp.Abs(w), 1) for term in terms)
    u_bound = sp.simplify(u_bound.subs(w, 1)) if u_bound.has(w) else sp.simplify(u_bound)
    steps.append(Step("$|u|$ is at most the sum of the magnitudes of its terms, with $|sign(sigma)| <= 1$:", u_bound))
    return Result({"sigma_dot": sigma_dot, "reach_time_bound": bound, "u_bound": u_bound}, tuple(steps),
                  references=("Utkin (1992); Shtessel et al. (2014), ch. 2",))
