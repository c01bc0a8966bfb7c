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


def derive_sliding_set(loop: ClosedLoop, sigma: sp.Expr, unknown: sp.Symbol) -> Result:
    """On the second-order sliding set ``sigma = sigma' = 0``, solve ``sigma' = 0`` for ``unknown``.

    ``sigma'`` is computed along the loop; its terms that vanish with ``sigma``
    (``sqrt(|sigma|) sign(sigma)``) drop out on the set.

    Returns
    -------
    Result
        ``sigma_dot`` and ``<unknown>_inf``.
    """
    sigma_dot = sp.expand(rate_along(loop, sigma))
    steps = [Step(f"Along the loop, sigma = {sigma} has", sp.Eq(sp.Symbol("sigma_dot"), sigma_dot))]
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
    steps.append(Step("In terms of sigma:", sp.Eq(sp.Symbol("sigma_dot"), in_sigma)))
    on_set = sp.limit(in_sigma, s, 0)
    steps.append(Step("On the set sigma = 0 the terms that vanish with sigma drop out: sigma' =", on_set))
    (value,) = sp.solve(sp.Eq(on_set, 0), unknown)
    steps.append(Step(f"Staying on it (sigma' = 0) requires {unknown} =", value))
    return Result({"sigma_dot": in_sigma, f"{unknown.name}_inf": value}, tuple(steps))


def cite_condition(condition: sp.Basic, reference: str, remark: str = "") -> Result:
    """A condition taken from the literature, not derived here; the step says so and cites it.

    The claim that carries it checks it numerically; the symbolic check then compares the
    lecture's statement with the cited condition.
    """
    steps = [Step(f"Cited, not derived: {reference} gives the sufficient condition", condition)]
    if remark:
        steps.append(Step(remark))
    return Result({"condition": condition}, tuple(steps), references=(reference,))
