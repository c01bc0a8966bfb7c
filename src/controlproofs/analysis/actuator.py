"""Actuator limits: saturation as a sliding-mode law, and the gain limit a delay imposes.

References
----------
R. Bellman, K. L. Cooke, *Differential-Difference Equations*, 1963: ``v' = -a v(t - h)`` is
asymptotically stable iff ``0 < a h < pi/2``.
"""

from __future__ import annotations

import sympy as sp

from ..errors import DerivationError
from ..model import ClosedLoop, Step
from ..prose import maths
from .result import Result, fresh_symbol, names_in


def saturate(value: sp.Expr, limit: sp.Symbol) -> sp.Expr:
    """``sat_U(value) = Max(-U, Min(U, value))``.

    Examples
    --------
    ``sat_U(value)``: the value held in ``[-U, U]``:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> U = sp.Symbol("U", positive=True)
    >>> cp.saturate(sp.Integer(5), U).subs(U, 2)
    2
    >>> cp.saturate(sp.Rational(1, 2), U).subs(U, 2)
    1/2
    """
    return sp.Max(-limit, sp.Min(limit, value))


def derive_saturated_high_gain(loop: ClosedLoop, sigma: sp.Expr, tau: sp.Symbol, U: sp.Symbol, D: sp.Symbol,
                               position: sp.Symbol, velocity: sp.Symbol) -> Result:
    """``u = sat_U(-sigma/tau)`` as ``tau -> 0``, and where the limit law slides on ``sigma = 0``.

    1. For ``sigma > 0`` (and ``< 0``) SymPy takes ``tau -> 0+``: the law tends to ``-U sign(sigma)``.
    2. Along the plant ``sigma' = a + b u + c d``; the limit law slides where ``sigma sigma' < 0``
       for every ``|d| <= D``: ``|a| + |c| D < b U``.
    3. On the surface (``sigma = 0`` solved for ``velocity``) this is ``|position| < region``.

    Returns
    -------
    Result
        ``limit_law``, ``slide_condition`` and ``region``.

    Examples
    --------
    A saturated high-gain law slides where its limit beats the disturbance:

    >>> import controlproofs as cp
    >>> claim = cp.get_claim("actuator/saturation")
    >>> claim.quantity("slide_condition").derived
    U > D + k_p*Abs(x2)/k_d
    """
    plant = loop.plant
    taken = names_in(loop, sigma, U, D, tau) | {"t"}
    S = sp.Dummy("S", positive=True)
    # sat is continuous and monotone on the extended reals: its limit is sat at the argument's limit
    arg_up, arg_down = sp.limit(-S / tau, tau, 0, "+"), sp.limit(S / tau, tau, 0, "+")
    up, down = saturate(arg_up, U), saturate(arg_down, U)
    if not (up == -U and down == U):
        raise DerivationError(f"sat(-sigma/tau) does not tend to -U sign(sigma): {up}, {down}")
    limit_law = -U * sp.sign(sigma)
    steps = [Step(f"As {maths(tau)} falls to $0$, $-sigma/{tau}$ tends to $-oo$ where $sigma > 0$ (to $oo$ where "
                  "$sigma < 0$), and the saturation is continuous and monotone, so the law tends to",
                  sp.Eq(sp.Symbol("u"), limit_law))]
    rates = [sp.diff(sigma, x) for x in plant.states]
    sigma_dot = sp.expand(sum(r * f for r, f in zip(rates, plant.rhs)))
    a = sigma_dot.subs({plant.input: 0, plant.disturbance: 0})
    b = sp.diff(sigma_dot, plant.input)
    c = sp.diff(sigma_dot, plant.disturbance)
    a_, b_, c_ = (fresh_symbol(n, taken) for n in "abc")
    u, d = plant.input, plant.disturbance
    steps.append(Step(f"Along the plant $sigma' = {a_} + {b_} {u} + {c_} {d}$ with", sp.Tuple(
        sp.Eq(a_, a), sp.Eq(b_, b), sp.Eq(c_, c))))
    if not b.is_positive:
        raise DerivationError(f"{b_} = {b} is not positive")
    condition = sp.StrictGreaterThan(U, sp.expand((sp.Abs(a) + sp.Abs(c) * D) / b))
    steps.append(Step(f"With ${u} = -{U} sign(sigma)$, $sigma sigma' = |sigma| ({a_} sign(sigma) "
                      f"- {b_} {U} + {c_} {d} sign(sigma)) < 0$ for every $|{d}| <= {D}$ exactly when", condition))
    (on_surface,) = sp.solve(sp.Eq(sigma, 0), velocity)
    r = fresh_symbol("r", taken, positive=True)
    rhs = sp.simplify(condition.rhs.subs(velocity, on_surface).subs(sp.Abs(position), r).subs(position, r))
    steps.append(Step(f"On the surface {maths(sp.Eq(velocity, on_surface, evaluate=False))}; with ${r} = |{position}|$ the condition is",
                      sp.StrictGreaterThan(U, rhs)))
    (bound,) = sp.solve(sp.Eq(rhs, U), r)
    region = sp.factor(bound)
    steps.append(Step(f"It holds for $|{position}|$ below", sp.Eq(sp.Symbol("region"), region)))
    steps.append(Step(f"The same condition keeps the layer $|sigma| <= {U} {tau}$ invariant at a finite {maths(tau)}: "
                      f"there the law is the linear $-sigma/{tau}$, and at $|sigma| = {U} {tau}$ it is the "
                      "saturated one."))
    return Result({"limit_law": limit_law, "slide_condition": condition, "region": region}, tuple(steps))


def derive_delay_limit(gain: sp.Symbol, h: sp.Symbol) -> Result:
    """The largest gain ``a`` with ``v' = -a v(t - h)`` stable: roots of ``s + a exp(-s h)`` on ``s = i omega``.

    ``s = 0`` is never a root (``a > 0``), so stability is lost where a root crosses the imaginary
    axis: ``i omega + a exp(-i omega h) = 0``. Its real part gives ``cos(omega h) = 0``, the
    imaginary part ``omega = a sin(omega h)``; the first crossing is ``omega h = pi/2``, so
    ``a = omega = pi/(2 h)``. At ``a -> 0+`` the only root is near ``-a`` (stable), and the roots move
    continuously with ``a`` (Bellman and Cooke, 1963), so the loop is stable for ``a < pi/(2 h)``.

    Returns
    -------
    Result
        ``gain_limit`` and ``crossing_frequency``.

    Examples
    --------
    The largest gain ``a`` for which ``v' = -a v(t - h)`` is stable:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> a, h = sp.symbols("a h", positive=True)
    >>> cp.derive_delay_limit(a, h)["gain_limit"]
    pi/(2*h)
    """
    s, w = sp.Symbol("s"), sp.Symbol("omega", positive=True)
    equation = s + gain * sp.exp(-s * h)
    steps = [Step(f"The characteristic equation of $v' = -{gain} v(t - {h})$:", sp.Eq(equation, 0))]
    on_axis = sp.expand(equation.subs(s, sp.I * w), complex=True)
    re, im = on_axis.as_real_imag()
    steps.append(Step("At $s = i omega$, the real and imaginary parts:", sp.Tuple(sp.Eq(sp.simplify(re), 0),
                                                                              sp.Eq(sp.simplify(im), 0))))
    crossings = sorted(sp.solve(sp.Eq(sp.cos(w * h), 0), w), key=lambda e: sp.N(e.subs(h, 1)))
    first = crossings[0]
    steps.append(Step(f"$cos(omega {h}) = 0$ first at", sp.Eq(w, first)))
    (a_limit,) = sp.solve(sp.Eq(im.subs(w, first), 0), gain)
    steps.append(Step(f"Then $omega = {gain} sin(omega {h})$ gives the gain at which stability is lost:", a_limit))
    return Result({"gain_limit": a_limit, "crossing_frequency": first}, tuple(steps),
                  references=("Bellman and Cooke, Differential-Difference Equations, 1963",))
