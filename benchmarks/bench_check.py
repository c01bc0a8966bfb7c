"""Time ``controlproofs check`` in a cold process (import, derive, simulate), median of N runs.

Usage: python benchmarks/bench_check.py [--runs 5] [--jobs N] [ID ...]

Prints the machine's speed (a fixed pure-Python loop, to compare runs made on different days),
then each run's wall time and the median: with the derivation cache warm (the usual case: it is
filled by the first run after a change of the sources, and the verdicts of the identical check
before are reused), cold (an empty cache folder each run, so every claim is derived and checked),
warm with ``--fresh`` (derivations read, every check run), and that with one worker (the ratio is
the speed-up of the parallel check). Timings are measured here, never asserted in tests.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time


def machine_speed() -> float:
    start = time.perf_counter()
    total = 0
    for i in range(10_000_000):
        total += i
    return time.perf_counter() - start


def time_check(ids, jobs, runs, cold: bool, extra=()) -> tuple:
    cmd = [sys.executable, "-m", "controlproofs.cli", "check", *ids, *extra]
    if jobs:
        cmd += ["--jobs", str(jobs)]
    times = []
    subprocess.run(cmd, capture_output=True, text=True)  # fills the warm cache
    for _ in range(runs):
        env = dict(os.environ)
        with tempfile.TemporaryDirectory() as empty:
            if cold:
                env["CONTROLPROOFS_CACHE"] = empty
            start = time.perf_counter()
            proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
            times.append(time.perf_counter() - start)
        if proc.returncode != 0:
            sys.exit(f"check failed ({proc.returncode}):\n{proc.stdout[-2000:]}{proc.stderr[-2000:]}")
        summary = proc.stdout.strip().splitlines()[-1]
    return times, summary


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("ids", nargs="*", help="claim ids or prefixes (default: every claim)")
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--jobs", type=int, default=None, help="worker processes (default: the CLI's default)")
    args = parser.parse_args()
    print(f"machine: a 1e7-step Python loop takes {machine_speed():.2f}s")
    warm, summary = time_check(args.ids, args.jobs, args.runs, cold=False)
    print(f"controlproofs check {' '.join(args.ids) or '(all claims)'}: {summary}")
    print("warm cache:  " + "  ".join(f"{t:.2f}s" for t in warm) + f"   median {statistics.median(warm):.2f}s")
    cold, _ = time_check(args.ids, args.jobs, args.runs, cold=True)
    print("cold cache:  " + "  ".join(f"{t:.2f}s" for t in cold) + f"   median {statistics.median(cold):.2f}s")
    fresh, _ = time_check(args.ids, args.jobs, args.runs, cold=False, extra=["--fresh"])
    print("warm, --fresh (every check run again):  " + "  ".join(f"{t:.2f}s" for t in fresh) +
          f"   median {statistics.median(fresh):.2f}s")
    serial, _ = time_check(args.ids, 1, args.runs, cold=False, extra=["--fresh"])
    print(f"--jobs 1 (warm, --fresh): median {statistics.median(serial):.2f}s; speed-up "
          f"{statistics.median(serial) / statistics.median(fresh):.2f}x")


if __name__ == "__main__":
    main()
