"""The numeric half of a tuning rule's claim: the ultimate gain and period measured on the loop.

At a draw, the loop's numeric Jacobian (at its operating point) is evaluated with its gain set to
``K`` on a logarithmic grid from 1e-6 to 1e6 (times the draw's value of the gain, or 1): the first
``K`` at which its largest real part of an eigenvalue turns positive is bracketed and refined by
bisection to 1e-12 (relative). The ultimate period is ``2 pi`` over the imaginary part of the
eigenvalue that crosses there. The loop, never the derivation, is measured.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import sympy as sp

from ..errors import ModelError
from ..simulation import loop_jacobian
from .base import Measurement, NumericCheck, candidate_value

#: Points of the gain grid on which the crossing is bracketed.
GRID = 400


def _abscissa(loop, params, name, K) -> tuple:
    eig = np.linalg.eigvals(loop_jacobian(loop, dict(params, **{name: K})))
    i = int(np.argmax(eig.real))
    return float(eig[i].real), abs(float(eig[i].imag))


def ultimate(loop, params, gain: str) -> tuple:
    """``(K_u, T_u)`` of the loop with the parameter ``gain`` as its gain (see the module)."""
    scale = abs(float(params.get(gain, 1.0))) or 1.0
    grid = scale * np.logspace(-6, 6, GRID)
    values = [_abscissa(loop, params, gain, K)[0] for K in grid]
    from scipy.optimize import brentq

    for i in range(len(grid) - 1):
        if values[i] < 0 <= values[i + 1]:
            K_u = brentq(lambda K: _abscissa(loop, params, gain, K)[0], grid[i], grid[i + 1], xtol=1e-15, rtol=1e-12)
            omega = _abscissa(loop, params, gain, K_u)[1]
            return K_u, (2 * math.pi / omega if omega > 1e-12 else math.inf)
    raise ModelError(f"the loop stays {'stable' if values[-1] < 0 else 'unstable'} for {gain} from {grid[0]:.3g} to "
                     f"{grid[-1]:.3g}: no ultimate gain")


@dataclass(frozen=True)
class UltimateGain(NumericCheck):
    """The ultimate gain (``kind="gain"``) or period (``kind="period"``) of the loop whose gain is
    the parameter ``gain``, measured on its numeric Jacobian (see
    :mod:`controlproofs.checks.tuning`). Error relative.

    Examples
    --------
    >>> import numpy as np, sympy as sp
    >>> import controlproofs as cp
    >>> x1, x2, x3, u, d, K = sp.symbols("x1 x2 x3 u d K", real=True)
    >>> plant = cp.Plant((x1, x2, x3), (-x1 + x2, -x2 + x3, -x3 + u + d), u, d)  # 1/(s + 1)^3
    >>> loop = cp.close_loop(plant, cp.Law(-K * x1, (K,)))
    >>> UltimateGain("K").measure(loop, sp.Integer(8), {"K": 1.0}, np.random.default_rng(0)).error < 1e-9
    True
    >>> UltimateGain("K").measure(loop, sp.Integer(9), {"K": 1.0}, np.random.default_rng(0)).error > 1e-6
    True
    """

    gain: str
    kind: str = "gain"
    tolerance: float = 1e-6

    def __post_init__(self):
        if self.kind not in ("gain", "period"):
            raise ModelError(f"UltimateGain: kind is 'gain' or 'period', not {self.kind!r}")

    def measure(self, loop, candidate, params, rng):
        if self.gain not in [p.name for p in loop.parameters]:
            raise ModelError(f"{self.gain!r} is not a parameter of {loop.name}")
        K_u, T_u = ultimate(loop, params, self.gain)
        got = K_u if self.kind == "gain" else T_u
        claimed = complex(candidate_value(sp.sympify(candidate), params)).real
        return Measurement(abs(got - claimed) / max(abs(got), 1e-12),
                           f"ultimate {self.kind} {got:.9g} on the loop's Jacobian, candidate {claimed:.9g}")
