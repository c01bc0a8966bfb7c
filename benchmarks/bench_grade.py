"""Time ``controlproofs grade`` on a generated class of 1,000 rows (200 students, 5 quantities),
in a cold process: first with an empty cache, then with it warm (median of N runs; the numeric
checks run every time); check every verdict.

Usage: python benchmarks/bench_grade.py [--runs 3] [--students 200] [--jobs N]

Prints the machine's speed first (a fixed pure-Python loop), the number of distinct answers
(what is judged), each run's time and the median. Timings are measured here, never asserted in
tests.
"""

from __future__ import annotations

import argparse
import csv
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_check import machine_speed  # noqa: E402
from class_file import write_class  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--students", type=int, default=200)
    parser.add_argument("--jobs", type=int, default=None)
    args = parser.parse_args()
    print(f"machine: a 1e7-step Python loop takes {machine_speed():.2f}s")
    with tempfile.TemporaryDirectory() as work:
        answers, results = Path(work) / "class.csv", Path(work) / "results.csv"
        expected = write_class(answers, args.students)
        cmd = [sys.executable, "-m", "controlproofs.cli", "grade", str(answers), "--out", str(results)]
        cmd += ["--jobs", str(args.jobs)] if args.jobs else []
        env = dict(os.environ, CONTROLPROOFS_CACHE=str(Path(work) / "cache"))
        start = time.perf_counter()
        subprocess.run(cmd, capture_output=True, env=env)  # an empty cache: derives the claims, decides every answer
        first = time.perf_counter() - start
        times = []
        for _ in range(args.runs):
            start = time.perf_counter()
            proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
            times.append(time.perf_counter() - start)
            if proc.returncode != 0:
                sys.exit(f"grade failed ({proc.returncode}): {proc.stderr[-2000:]}")
        with open(answers, newline="") as f:
            distinct = len({(r["claim"], r["quantity"], r["answer"]) for r in csv.DictReader(f)})
        with open(results, newline="") as f:
            got = [r["verdict"] for r in csv.DictReader(f)]
    wrong = sum(g != e for g, e in zip(got, expected))
    print(f"{len(expected)} rows, {distinct} distinct answer texts; verdicts as expected: {len(expected) - wrong} "
          f"of {len(expected)}")
    print(f"first run, empty cache (claims derived, every answer decided): {first:.2f}s")
    print("again, cache warm:  " + "  ".join(f"{t:.2f}s" for t in times) + f"   median {statistics.median(times):.2f}s")
    if wrong:
        sys.exit(f"{wrong} verdicts differ from the expected ones")


if __name__ == "__main__":
    main()
