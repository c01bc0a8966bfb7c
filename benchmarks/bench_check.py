"""Time ``controlproofs check`` in a cold process (import, derive, simulate), median of N runs.

Usage: python benchmarks/bench_check.py [--runs 5] [--jobs N] [ID ...]

Prints each run's wall time, the median, and the median with one worker for comparison (the
ratio is the speed-up of the parallel check). Timings are measured here, never asserted in tests.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time


def time_check(ids, jobs, runs) -> list:
    cmd = [sys.executable, "-m", "controlproofs.cli", "check", *ids]
    if jobs:
        cmd += ["--jobs", str(jobs)]
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True)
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
    times, summary = time_check(args.ids, args.jobs, args.runs)
    print(f"controlproofs check {' '.join(args.ids) or '(all claims)'}: {summary}")
    print("runs:   " + "  ".join(f"{t:.2f}s" for t in times))
    median = statistics.median(times)
    print(f"median: {median:.2f}s (default jobs)")
    serial, _ = time_check(args.ids, 1, args.runs)
    print(f"median: {statistics.median(serial):.2f}s (--jobs 1); speed-up {statistics.median(serial) / median:.2f}x")


if __name__ == "__main__":
    main()
