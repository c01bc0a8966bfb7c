"""Time ``controlproofs notes`` in a cold process: a full build and a cached rebuild, median of N.

Usage: python benchmarks/bench_notes.py [--runs 3] [--jobs N]

A full build starts from an empty cache folder, so every claim is derived, checked and typeset and
every figure drawn (and the PDF compiled where TeX is installed). A cached rebuild repeats the
build with nothing changed and renders from the cache. The PDF's page count is printed with
``pdfinfo`` when it is installed. Prints the machine's speed first (a fixed pure-Python loop), to
compare runs made on different days. Timings are measured here, never asserted in tests.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_check import machine_speed  # noqa: E402


def build(out: Path, cache: Path, jobs: int | None) -> float:
    cmd = [sys.executable, "-m", "controlproofs.cli", "notes", "--out", str(out)]
    if jobs:
        cmd += ["--jobs", str(jobs)]
    start = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, env=dict(os.environ, CONTROLPROOFS_CACHE=str(cache)))
    elapsed = time.perf_counter() - start
    if proc.returncode != 0:
        sys.exit(f"notes failed ({proc.returncode}):\n{proc.stdout[-2000:]}{proc.stderr[-2000:]}")
    return elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--jobs", type=int, default=None, help="worker processes (default: the CLI's default)")
    args = parser.parse_args()
    print(f"machine: a 1e7-step Python loop takes {machine_speed():.2f}s")
    full, cached = [], []
    with tempfile.TemporaryDirectory() as work:
        out = Path(work) / "notes"
        for run in range(args.runs):
            cache = Path(work) / f"cache{run}"
            full.append(build(out, cache, args.jobs))
            cached.append(build(out, cache, args.jobs))
            shutil.rmtree(cache)
        pages = "n/a (no PDF: TeX is not installed)"
        if (out / "notes.pdf").is_file() and shutil.which("pdfinfo"):
            info = subprocess.run(["pdfinfo", str(out / "notes.pdf")], capture_output=True, text=True).stdout
            pages = re.search(r"Pages:\s+(\d+)", info).group(1)
        files = sum(1 for p in out.rglob("*") if p.is_file())
    print(f"files written: {files}; PDF pages: {pages}")
    print("full build:      " + "  ".join(f"{t:.2f}s" for t in full) + f"   median {statistics.median(full):.2f}s")
    print("cached rebuild:  " + "  ".join(f"{t:.2f}s" for t in cached) + f"   median {statistics.median(cached):.2f}s")
    print(f"ratio: {statistics.median(full) / statistics.median(cached):.1f}x")


if __name__ == "__main__":
    main()
