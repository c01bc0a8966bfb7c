"""Sinusoidal signals through a law: the amplitude of ``A sin(omega t) + B cos(omega t)``."""

from __future__ import annotations

import sympy as sp

from ..errors import DerivationError
from ..model import Step, t
from .result import Result


def sinusoid_amplitude(signal: sp.Expr, omega: sp.Symbol) -> sp.Expr:
    """The amplitude ``sqrt(A^2 + B^2)`` of ``signal = A sin(omega t) + B cos(omega t)``.

    >>> a, w = sp.symbols("a omega", positive=True)
    >>> sinusoid_amplitude(a*w*sp.cos(w*t), w)
    a*omega
    """
    expanded = sp.expand(sp.expand_trig(signal))
    A = expanded.coeff(sp.sin(omega * t))
    B = expanded.coeff(sp.cos(omega * t))
    rest = sp.simplify(expanded - A * sp.sin(omega * t) - B * sp.cos(omega * t))
    if rest != 0 or A.has(t) or B.has(t):
        raise DerivationError(f"{signal} is not A sin(omega t) + B cos(omega t)")
    return sp.simplify(sp.sqrt(A ** 2 + B ** 2))


def derive_noise_through_law(law: sp.Expr, measured: sp.Symbol, measured_rate: sp.Symbol, noise: sp.Expr,
                             omega: sp.Symbol, derivative_gain: sp.Symbol) -> Result:
    """What a sinusoidal measurement noise ``n(t)`` becomes through a differentiator and a law.

    The law uses the measured signal ``y = x + n`` and its derivative ``y' = x' + n'``; its
    noise part is the law evaluated at ``(n, n')``, by linearity.

    Returns
    -------
    Result
        ``gain`` (the amplitude of ``n'`` over that of ``n``), ``u_noise`` (the amplitude of the
        derivative term alone) and ``u_noise_total`` (the whole law's noise).

    Examples
    --------
    What noise ``a sin(omega t)`` on a measured ``y`` does through a PD law:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> y, y_dot = sp.symbols("y y_dot", real=True)
    >>> k1, k2, a, omega = sp.symbols("k1 k2 a omega", positive=True)
    >>> noise = cp.derive_noise_through_law(-k1 * y - k2 * y_dot, y, y_dot, a * sp.sin(omega * cp.t), omega, k2)
    >>> noise["gain"], noise["u_noise"]
    (omega, a*k2*omega)
    """
    n_dot = sp.diff(noise, t)
    steps = [Step("The noise and its derivative:", sp.Tuple(sp.Eq(sp.Symbol("n"), noise), sp.Eq(sp.Symbol("n_dot"), n_dot)))]
    gain = sp.simplify(sinusoid_amplitude(n_dot, omega) / sinusoid_amplitude(noise, omega))
    steps.append(Step("Differentiating multiplies the amplitude by", gain))
    in_law = sp.expand(law.subs({measured: noise, measured_rate: n_dot}))
    derivative_part = sp.expand(law.diff(measured_rate) * measured_rate).subs(measured_rate, n_dot)
    u_noise = sinusoid_amplitude(derivative_part, omega)
    steps.append(Step("The law is linear, so its noise part is the law at the noise $n$ and its rate $n'$:", in_law))
    steps.append(Step("The derivative term alone passes an amplitude", u_noise))
    total = sinusoid_amplitude(in_law, omega)
    steps.append(Step("The whole law, since $|A sin(omega t) + B cos(omega t)| <= sqrt(A^2 + B^2)$ with equality somewhere:", total))
    return Result({"gain": gain, "u_noise": u_noise, "u_noise_total": total}, tuple(steps))
