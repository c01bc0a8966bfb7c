"""A plant given as a python-control transfer function, closed through controlproofs, handed back.

G(s) = 2/(s + 0.5) is typed once, in python-control; controlproofs realises it (its state is the
output y), closes it under the PID law of section A, derives the characteristic polynomial, the
Hurwitz condition and, under P, the ultimate bound, and checks all of them. The closed loop goes
back to python-control for a Bode plot::

    controlproofs check --derivations examples/bridge --no-lecture
    python examples/bridge/pid_from_python_control.py bode.svg

Needs python-control: ``pip install 'controlproofs[control]'``.
"""

import functools

import control
import sympy as sp

from controlproofs import (CharacteristicPolynomial, Comparison, Law, Parameter, Plant, StabilityCondition,
                           UltimateBound, bound_ultimate, claim, close_loop, derive_characteristic_polynomial,
                           derive_hurwitz, make_claim, rate, s)

SECTION = "Examples: a plant from python-control"

G = control.tf([2.0], [1.0, 0.5])
z = sp.Symbol("z", real=True)
D = sp.Symbol("D", positive=True)


@functools.cache
def plant() -> Plant:
    return Plant.from_transfer_function(G, output="y", name="plant G(s) = 2/(s + 1/2) from python-control")


def pid_loop(k_p, k_i, k_d):
    y = plant().states[0]
    return close_loop(plant(), Law(-k_p * y - k_i * z - k_d * rate(y), (k_p, k_i, k_d), ((z, y),), name="PID law"))


@claim("bridge/pid/hurwitz")
def hurwitz():
    k_p, k_i, k_d = sp.symbols("k_p k_i k_d", real=True)
    loop = pid_loop(k_p, k_i, k_d)
    poly = derive_characteristic_polynomial(loop)
    stable = derive_hurwitz(poly["char_poly"], region=loop.solvable & (2 * k_d + 1 > 0))
    return make_claim(
        "bridge/pid/hurwitz", "with k_d > -1/2 the PID loop of G = 2/(s + 1/2) is stable iff 1 + 4 k_p > 0 and k_i > 0",
        loop, results=[poly, stable], region=2 * k_d + 1 > 0,
        parameters=[Parameter(k_p, -2.0, 4.0), Parameter(k_i, -2.0, 4.0), Parameter(k_d, -0.4, 3.0)],
        quantities=[("char_poly", poly["char_poly"], "(1 + 2*k_d)*s**2 + (1/2 + 2*k_p)*s + 2*k_i",
                     CharacteristicPolynomial(s), Comparison.POLYNOMIAL),
                    ("hurwitz", stable["hurwitz"], "(1 + 4*k_p > 0) & (k_i > 0)", StabilityCondition(),
                     Comparison.CONDITION)])


@claim("bridge/p/ultimate-bound")
def ultimate_bound():
    k_p = sp.Symbol("k_p", positive=True)
    y = plant().states[0]
    loop = close_loop(plant(), Law(-k_p * y, (k_p,), name="P law"))
    exact = bound_ultimate(loop, D)
    return make_claim(
        "bridge/p/ultimate-bound", "under P the output of G = 2/(s + 1/2) stays within 4 D/(1 + 4 k_p) for |d| <= D",
        loop, results=[exact], parameters=[Parameter(k_p, 0.5, 4.0), Parameter(D, 0.1, 2.0)],
        quantities=[("bound", exact["bound"], "4*D/(1 + 4*k_p)", UltimateBound(y))])


def bode(path: str, gains=None) -> None:
    """The PID loop (disturbance to output) handed back to python-control for a Bode plot."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    k_p, k_i, k_d = sp.symbols("k_p k_i k_d", real=True)
    loop = pid_loop(k_p, k_i, k_d)
    system = loop.to_control(gains or {"k_p": 2.0, "k_i": 1.0, "k_d": 0.5})[0, 0]
    control.bode_plot(system, omega_limits=(1e-2, 1e2), title="disturbance to output under PID (python-control)")
    plt.savefig(path)
    plt.close("all")


if __name__ == "__main__":
    import sys

    bode(sys.argv[1] if len(sys.argv) > 1 else "bode.svg")
    print(sys.argv[1] if len(sys.argv) > 1 else "bode.svg")
