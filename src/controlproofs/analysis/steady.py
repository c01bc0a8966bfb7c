"""Steady state of a closed loop: equilibria under constant ``d``, amplitude under ``D sin(omega t)``."""

from __future__ import annotations

import sympy as sp

from ..errors import DerivationError
from ..model import ClosedLoop, Step
from ..prose import maths
from .conditions import positives_of, simplify_given
from .linear import linearize, s
from .result import Result
from .saturation import _clips, equilibrium_cases


def derive_equilibrium(loop: ClosedLoop, stability: Result | None = None) -> Result:
    """The equilibrium of the loop under a constant disturbance ``d``: all rates set to zero.

    With ``stability`` (a Hurwitz result) the equilibrium is also the final value of every
    trajectory, and the step says so. A loop with a saturation (``Min``/``Max``, a clipped
    throttle) is decided by cases: each case's equilibrium with the region where its active
    branch holds; the quantity is then a ``Piecewise`` of the cases.

    Returns
    -------
    Result
        One quantity per state, named by the state (``v``, ``z``, ...).

    Examples
    --------
    The rest state under a constant disturbance:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x, u, d = sp.symbols("x u d", real=True)
    >>> k, D = sp.symbols("k D", positive=True)
    >>> loop = cp.close_loop(cp.Plant((x,), (u + d,), u, d, name="integrator"), cp.Law(-k * x, (k,), name="P law"))
    >>> cp.derive_equilibrium(loop)["x"]
    d/k
    """
    steps = [Step("With a constant $d$, set every rate to zero:", sp.Tuple(*[sp.Eq(f, 0) for f in loop.rhs]))]
    if _clips(loop.rhs):
        return _equilibrium_by_cases(loop, steps, stability)
    solutions = sp.solve(list(loop.rhs), list(loop.states), dict=True)
    if len(solutions) != 1:
        raise DerivationError(f"{loop.name}: expected one equilibrium, found {len(solutions)}")
    sol = {x: sp.simplify(solutions[0].get(x, x)) for x in loop.states}
    steps.append(Step("The unique equilibrium is", sp.Tuple(*[sp.Eq(x, sol[x]) for x in loop.states])))
    if stability is not None:
        steps.append(Step("The loop is asymptotically stable when", stability["hurwitz"]))
        steps.append(Step("Every trajectory therefore tends to this equilibrium."))
    return Result({x.name: sol[x] for x in loop.states}, tuple(steps))


def _equilibrium_by_cases(loop: ClosedLoop, steps: list, stability: Result | None) -> Result:
    cases = equilibrium_cases(loop.rhs, list(loop.states), f"the equilibrium of {loop.name}")
    if not cases:
        raise DerivationError(f"{loop.name}: no case of its saturation has an equilibrium")
    found = _clips(loop.rhs)
    clips = ", ".join(maths(c) for c in found)
    several = len(found) > 1
    steps.append(Step(f"The saturation{'s' if several else ''} {clips} {'are' if several else 'is'} one of "
                      f"{'their' if several else 'its'} arguments in each case: solve each case, and keep the region "
                      "where its branch is active."))
    for i, (solution, region, _) in enumerate(cases, 1):
        steps.append(Step(f"Case {i}, where {maths(region) if region is not sp.true else 'always'}:",
                          sp.Tuple(*[sp.Eq(x, solution[x]) for x in loop.states])))
    if stability is not None:
        steps.append(Step("The loop is asymptotically stable when", stability["hurwitz"]))
        steps.append(Step("Every trajectory therefore tends to the equilibrium of its case."))
    values = {}
    for x in loop.states:
        pieces = [(solution[x], region) for solution, region, _ in cases]
        values[x.name] = pieces[0][0] if len(pieces) == 1 and pieces[0][1] is sp.true else sp.Piecewise(*pieces)
    return Result(values, tuple(steps))


def derive_transfer(loop: ClosedLoop, state: sp.Symbol) -> Result:
    """The transfer function from ``d`` to ``state`` of the loop linearised at the origin.

    Examples
    --------
    The transfer function from the disturbance to a state:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x, u, d = sp.symbols("x u d", real=True)
    >>> k, D = sp.symbols("k D", positive=True)
    >>> loop = cp.close_loop(cp.Plant((x,), (u + d,), u, d, name="integrator"), cp.Law(-k * x, (k,), name="P law"))
    >>> cp.derive_transfer(loop, x)["G"]
    1/(k + s)
    """
    A = linearize(loop)
    B = sp.Matrix(loop.rhs).diff(loop.disturbance).subs({x: 0 for x in loop.states})
    C = sp.Matrix([[1 if x == state else 0 for x in loop.states]])
    G = sp.factor(sp.simplify((C * (s * sp.eye(A.shape[0]) - A).inv() * B)[0]))
    return Result({"G": G}, (Step(f"The transfer function from $d$ to {maths(state)} is $G(s) = C (s I - A)^(-1) B$:", G),))


def derive_amplitude(loop: ClosedLoop, state: sp.Symbol, D: sp.Symbol, omega: sp.Symbol,
                     region: sp.Basic = sp.true) -> Result:
    """The steady-state amplitude of ``state`` for ``d = D sin(omega t)``: ``D |G(i omega)|``.

    Valid when the loop is asymptotically stable (the transient dies out), so ``region`` should
    contain the stability condition.

    Examples
    --------
    The steady amplitude of a state under ``d = D sin(omega t)``:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x, u, d = sp.symbols("x u d", real=True)
    >>> k, D = sp.symbols("k D", positive=True)
    >>> loop = cp.close_loop(cp.Plant((x,), (u + d,), u, d, name="integrator"), cp.Law(-k * x, (k,), name="P law"))
    >>> omega = sp.Symbol("omega", positive=True)
    >>> cp.derive_amplitude(loop, x, D, omega)["amplitude"]
    D/sqrt(k**2 + omega**2)
    """
    transfer = derive_transfer(loop, state)
    num, den = sp.fraction(sp.together(transfer["G"]))
    steps = list(transfer.steps)
    mags = []
    for part in (num, den):
        re, im = sp.expand(part.subs(s, sp.I * omega)).as_real_imag()
        mags.append(sp.sqrt(sp.factor(re) ** 2 + sp.factor(im) ** 2))
    steps.append(Step("Substitute $s = i omega$ and take the modulus $|a + i b| = sqrt(a^2 + b^2)$ of the numerator and the "
                      "denominator:",
                      mags[0] / mags[1]))
    amplitude = simplify_given(D * mags[0] / mags[1], positives_of(region))
    steps.append(Step("The steady-state amplitude is $D |G(i omega)|$:", amplitude))
    return Result({"amplitude": amplitude, "G": transfer["G"]}, tuple(steps))
