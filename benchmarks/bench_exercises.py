"""The time to build and grade an assignment for a class (300 students by default): draw every
student's numbers, check every key by its claim at those numbers, write the sheets, then grade
one answer per student against their own variant (most right, some another student's key, some
a wrong form). Prints times and the per-student cost.

    python benchmarks/bench_exercises.py [--students 300] [--jobs 2]
"""

from __future__ import annotations

import argparse
import csv
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

EXERCISE = {"name": "1", "claim": "first-order/p/ultimate-bound", "quantity": "bound", "numbers": ["k_p", "D"],
            "prompt": "A disturbance with $|d| <= D$ acts on the loop. Find the ultimate bound of $|v|$."}


def run(*argv) -> float:
    start = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "controlproofs.cli", *argv], capture_output=True, text=True)
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(argv)}: exit {proc.returncode}\n{proc.stderr}")
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--students", type=int, default=300)
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        students = [f"student-{i:04d}" for i in range(args.students)]
        assignment = tmp / "homework.json"
        assignment.write_text(json.dumps({"seed": 2027, "students": students, "exercises": [EXERCISE]}))
        build = run("exercises", str(assignment), "--out", str(tmp / "homework"), "--jobs", str(args.jobs))
        keys = {r["student"]: r["key"] for r in csv.DictReader((tmp / "homework" / "key.csv").open())}
        answers = tmp / "answers.csv"
        with answers.open("w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["student", "claim", "quantity", "answer"])
            for i, s in enumerate(students):
                answer = ("D/k_p" if i % 4 == 0 else keys[students[(i + 1) % len(students)]] if i % 10 == 1
                          else "D/(2*k_p)" if i % 10 == 3 else keys[s])
                w.writerow([s, EXERCISE["claim"], EXERCISE["quantity"], answer])
        grade = run("grade", str(answers), "--assignment", str(assignment), "--out", str(tmp / "results.csv"),
                    "--jobs", str(args.jobs))
        verdicts = [r["verdict"] for r in csv.DictReader((tmp / "results.csv").open())]
    n = args.students
    print(f"{n} students, 1 question, {args.jobs} workers")
    print(f"build (numbers, {n} keys checked, sheets): {build:7.1f} s  ({build / n * 1000:.0f} ms a student)")
    print(f"grade ({n} answers, each against its own variant): {grade:7.1f} s  ({grade / n * 1000:.0f} ms a student)")
    print(f"verdicts: {', '.join(f'{v} {verdicts.count(v)}' for v in ('right', 'wrong', 'unproved', 'invalid'))}")


if __name__ == "__main__":
    main()
