"""A 10 s twisting run: controlproofs' exact switching simulation against python-control.

Usage: python benchmarks/bench_twisting.py [--runs 5] [--pc-runs 1]

The loop is x1' = x2, x2' = -k1 sign(x1) - k2 sign(x2) with k1 = 3, k2 = 1 from (0, 1). Both
are timed (median of the runs), and each is compared with the derived convergence time
T = x2_0 (1/(k1 + k2) + q/(k1 - k2))/(1 - q), q = sqrt((k1 - k2)/(k1 + k2)): ours by the time it
stops at the origin, python-control's (``nlsys`` + ``input_output_response`` with its defaults) by
the first time |x| falls below 1e-6, or below 1e-3 if it never does. python-control is not a
dependency: ``pip install control`` to include it.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import controlproofs as cp
from controlproofs.simulation import simulate_switching

K1, K2, X0, T_END = 3.0, 1.0, (0.0, 1.0), 10.0


def derived_time() -> float:
    T = cp.get_claim("double-integrator/twisting/finite-time").quantity("T").derived
    values = {"k1": K1, "k2": K2, "x2_0": X0[1]}
    return float(T.subs({s: values[s.name] for s in T.free_symbols}))


def ours(runs: int):
    loop = cp.get_claim("double-integrator/twisting/finite-time").loop
    params = {"k1": K1, "k2": K2}
    simulate_switching(loop, params, {"x1": X0[0], "x2": X0[1]}, t_end=T_END)  # compile once
    times, traj = [], None
    for _ in range(runs):
        start = time.perf_counter()
        traj = simulate_switching(loop, params, {"x1": X0[0], "x2": X0[1]}, t_end=T_END, samples=1001)
        times.append(time.perf_counter() - start)
    return statistics.median(times), traj.t_stop, len(traj.switches)


def python_control(runs: int):
    try:
        import control as ct
    except ImportError:
        return None

    def update(t, x, u, params):
        return [x[1], -K1 * np.sign(x[0]) - K2 * np.sign(x[1])]

    system = ct.nlsys(update, None, states=2, inputs=0, outputs=2, name="twisting")
    ts = np.linspace(0, T_END, 1001)
    times, response = [], None
    for _ in range(runs):
        start = time.perf_counter()
        response = ct.input_output_response(system, ts, X0=list(X0))
        times.append(time.perf_counter() - start)
    norms = np.linalg.norm(response.states, axis=0)
    reach = None
    for radius in (1e-6, 1e-3):
        below = np.nonzero(norms < radius)[0]
        if len(below):
            reach = (float(ts[below[0]]), radius)
            break
    return statistics.median(times), reach, ct.__version__


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5, help="runs of ours (median)")
    parser.add_argument("--pc-runs", type=int, default=1, help="runs of python-control (each takes minutes)")
    args = parser.parse_args()
    T = derived_time()
    t_ours, t_stop, switches = ours(args.runs)
    print(f"derived convergence time T = {T:.10f}")
    print(f"controlproofs (events, exact arcs): median {t_ours * 1e3:.2f} ms; stops at the origin at {t_stop:.10f} "
          f"(relative error {abs(t_stop - T) / T:.1e}) after {switches} switchings")
    other = python_control(args.pc_runs) if args.pc_runs > 0 else None
    if other is None:
        print("python-control is not installed: pip install control to compare")
        return
    t_pc, reach, version = other
    if reach is None:
        accuracy = "never within 1e-3 of the origin"
    else:
        accuracy = f"first |x| < {reach[1]:g} at t = {reach[0]:.6f} (relative error {abs(reach[0] - T) / T:.1e})"
    print(f"python-control {version} (nlsys + input_output_response, defaults): median {t_pc:.2f} s; {accuracy}")
    print(f"ratio: {t_pc / t_ours:.0f}x faster")


if __name__ == "__main__":
    main()
