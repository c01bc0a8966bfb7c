"""The time to build and grade an assignment for a class (300 students by default): the guide's
three questions (a symbolic stability condition, an ultimate bound at each student's own numbers,
a design judged by derivation and simulation). Draw every student's numbers, check every key by
its claim at those numbers, write the sheets (Markdown and HTML; then again with PDF, where TeX
is installed), then grade three answers per student against their own variant (most right, some
another student's key, some a wrong form; designs spread over a grid of gains, some too loud,
some unstable). Prints times and the per-student cost.

    python benchmarks/bench_exercises.py [--students 300] [--jobs 2] [--no-pdf]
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

GUIDE = Path(__file__).resolve().parents[1] / "docs" / "reference" / "guide" / "homework" / "homework.json"


def design_answer(i: int) -> str:
    """Gains on a grid: most meet both requirements, some are too loud, a few unstable."""
    k_p, k_i = (5, 10, 20, 3, -1)[i % 5] + i % 7, 1 + i % 4
    return f"k_p = {k_p}, k_i = {k_i}"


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
    parser.add_argument("--no-pdf", action="store_true", help="leave out the build with PDF sheets")
    args = parser.parse_args()
    from controlproofs.notes import tex_engine

    pdf = not args.no_pdf and tex_engine() is not None
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        students = [f"student-{i:04d}" for i in range(args.students)]
        assignment = tmp / "homework.json"
        data = json.loads(GUIDE.read_text())
        data["students"] = students
        assignment.write_text(json.dumps(data))
        build = run("exercises", str(assignment), "--out", str(tmp / "homework"), "--jobs", str(args.jobs),
                    "--format", "md,html")
        with_pdf = run("exercises", str(assignment), "--out", str(tmp / "homework-pdf"), "--jobs", str(args.jobs),
                       "--format", "md,html,pdf") if pdf else None
        keys = {(r["student"], r["question"]): r["key"] for r in csv.DictReader((tmp / "homework" / "key.csv").open())}
        template = list(csv.DictReader((tmp / "homework" / "answers.csv").open()))
        question = {(r["student"], r["claim"], r["quantity"]): r["question"]
                    for r in csv.DictReader((tmp / "homework" / "key.csv").open())}
        answers = tmp / "answers.csv"
        with answers.open("w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["student", "claim", "quantity", "answer"])
            for row in template:
                s, i = row["student"], students.index(row["student"])
                q = question[(s, row["claim"], row["quantity"])]
                if q == "1":
                    answer = "k_p > 0" if i % 9 == 4 else "k_p > 0 & k_i > 0"
                elif q == "2":
                    answer = ("D/k_p" if i % 4 == 0 else keys[(students[(i + 1) % len(students)], q)] if i % 10 == 1
                              else "D/(2*k_p)" if i % 10 == 3 else keys[(s, q)])
                else:
                    answer = design_answer(i)
                w.writerow([s, row["claim"], row["quantity"], answer])
        grade = run("grade", str(answers), "--assignment", str(assignment), "--out", str(tmp / "results.csv"),
                    "--jobs", str(args.jobs))
        verdicts = [r["verdict"] for r in csv.DictReader((tmp / "results.csv").open())]
    n = args.students
    print(f"{n} students, 3 questions (symbolic, numeric variant, design), {args.jobs} workers")
    print(f"build (numbers, keys checked, md and html sheets): {build:7.1f} s  ({build / n * 1000:.0f} ms a student)")
    if with_pdf is not None:
        print(f"build with PDF sheets too:                      {with_pdf:7.1f} s  ({with_pdf / n * 1000:.0f} ms a "
              "student)")
    print(f"grade ({3 * n} answers, each against its own variant): {grade:7.1f} s  ({grade / n * 1000:.0f} ms a "
          "student)")
    print(f"verdicts: {', '.join(f'{v} {verdicts.count(v)}' for v in ('right', 'wrong', 'unproved', 'invalid'))}")


if __name__ == "__main__":
    main()
