"""Symbolic linear algebra against the size of the system: characteristic polynomial, Hurwitz
conditions and one transfer function, from order 2 to 30, numeric and with 1 to 12 symbolic
parameters, and SymPy's bicycle (test_issue_26161: 5 states, 11 parameters, under u = -y).

Each plant is a chain of first-order lags ``x_i' = -a_i x_i + x_{i-1}`` (``x_0 = u + d``), the
output the last state, under the law ``u = -k y``; with ``p`` symbolic parameters the lags
``a_i`` cycle through ``p`` symbols. Every measurement runs in a bounded child (the toolkit's own
limits, here 30 s); one that hits it prints ``>30``. The fitted growth is the log-log slope of
the time against the order.

    python benchmarks/bench_scaling.py [--orders 2,4,8,12,16,20,30] [--parameters 0,1,3,6,12]
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

os.environ.setdefault("CONTROLPROOFS_CACHE", "off")

import sympy as sp  # noqa: E402

import controlproofs as cp  # noqa: E402
from controlproofs.limits import LimitError, run_bounded  # noqa: E402

LIMIT = 30.0


def chain(order: int, parameters: int):
    """The plant and the loop of ``order`` lags whose rates cycle through ``parameters`` symbols."""
    rng = np.random.default_rng(order * 100 + parameters)
    symbols = sp.symbols(f"a1:{parameters + 1}", positive=True) if parameters else ()
    rates = [symbols[i % parameters] if parameters else sp.Rational(int(rng.integers(1, 20)), int(rng.integers(1, 9)))
             for i in range(order)]
    A = sp.zeros(order, order)
    for i in range(order):
        A[i, i] = -rates[i]
        if i:
            A[i, i - 1] = 1
    B = sp.zeros(order, 1)
    B[0, 0] = 1
    C = sp.zeros(1, order)
    C[0, order - 1] = 1
    plant = cp.Plant.from_state_space(A, B, C, sp.zeros(1, 1))
    k = sp.Symbol("k", real=True) if parameters else sp.Rational(1, 2)
    law = cp.Law(-k * sp.Symbol("y", real=True), (k,) if parameters else ())
    return plant, cp.close_loop(plant, law)


def _char_poly(loop):
    return cp.derive_characteristic_polynomial(loop)["char_poly"]


def _hurwitz(loop):
    return cp.derive_hurwitz(_char_poly(loop))["hurwitz"]


def _transfer(loop):
    return loop.transfer_function("y", "d")


def timed(fn, *args) -> float | None:
    start = time.perf_counter()
    try:
        run_bounded(fn, *args, seconds=LIMIT, what="a measurement")
    except (LimitError, cp.DerivationError, cp.ModelError):
        return None
    return time.perf_counter() - start


def slope(orders, times) -> str:
    points = [(n, t) for n, t in zip(orders, times) if t is not None and t > 0]
    if len(points) < 3:
        return "  n/a"
    x, y = np.log([p[0] for p in points]), np.log([p[1] for p in points])
    return f"{np.polyfit(x, y, 1)[0]:5.2f}"


def bicycle() -> float:
    """SymPy's test_issue_26161: the outer loop of the bicycle, as a plant under u = -y."""
    from sympy.physics.control import Feedback, Series, TransferFunction as TF

    s = sp.Symbol("s")
    Ib, Is, m, h, l2, l1 = sp.symbols("I_b, I_s, m, h, l2, l1", real=True, nonnegative=True)
    KD, KP, v = sp.symbols("K_D, K_P, v", real=True)
    g, c = sp.symbols("g c")
    tau1_sq, tau2, tau3, K = (Ib + m * h ** 2) / m / g / h, l2 / v, v / (l1 + l2), v ** 2 / g / (l1 + l2)
    Ginner = Feedback(TF(KD * s, 1, s) * TF(1, Is * s ** 2 + c * s, s), TF(-K * (tau2 * s + 1), tau1_sq * s ** 2 - 1, s))
    Gouter = Feedback(TF(KP, s, s) * Ginner * TF(1, tau3 * s, s), TF(1, 1, s))
    start = time.perf_counter()
    plant = cp.Plant.from_transfer_function(Series(TF(KP, s, s), Ginner, TF(1, tau3 * s, s)))
    loop = cp.close_loop(plant, cp.Law(-sp.Symbol("y", real=True), ()))
    G = loop.transfer_function()
    elapsed = time.perf_counter() - start
    assert sp.cancel(G.to_expr() - Gouter.to_expr()) == 0, "the bicycle's transfer function is wrong"
    return elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--orders", default="2,4,8,12,16,20,30")
    parser.add_argument("--parameters", default="0,1,3,6,12")
    args = parser.parse_args()
    orders = [int(n) for n in args.orders.split(",")]
    counts = [int(p) for p in args.parameters.split(",")]
    start, total = time.perf_counter(), 0
    for i in range(10_000_000):
        total += i
    print(f"machine: a 1e7-step Python loop takes {time.perf_counter() - start:.2f}s")
    print(f"bicycle (5 states, 11 parameters, u = -y): transfer function and check in {bicycle():.2f} s (goal < 5 s)")
    for what, fn in (("characteristic polynomial", _char_poly), ("Hurwitz conditions", _hurwitz),
                     ("transfer function d -> y", _transfer)):
        print(f"\n{what}: seconds against the order (>{LIMIT:g}: over the limit)")
        print("parameters " + " ".join(f"{n:>7d}" for n in orders) + "   growth")
        for p in counts:
            times = []
            for n in orders:
                _, loop = chain(n, p)
                times.append(timed(fn, loop))
            shown = " ".join(f"{t:7.3f}" if t is not None else f"{'>' + format(LIMIT, 'g'):>7}" for t in times)
            print(f"{p:10d} {shown}   {slope(orders, times)}")


if __name__ == "__main__":
    main()
