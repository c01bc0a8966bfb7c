"""The double integrator $x_1' = x_2$, $x_2' = u + d$."""

import sympy as sp

from controlproofs import (Plant)

x1, x2, u, d = sp.symbols("x1 x2 u d", real=True)


def double_integrator() -> Plant:
    return Plant((x1, x2), (x2, u + d), u, d, name="double integrator")
