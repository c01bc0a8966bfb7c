"""100 right and 100 wrong answers in new forms (typed text, equations, case splits, decimals,
students' mistakes) through the judge: the counts right / wrong / unproved of each set, and the
diagnosis given for each wrong answer. Then what a student is shown (``SEEN``): conditions
refuted on a boundary, the notes' notation (``k_1``, ``x_{1,0}``, ``π/(2h)``), reciprocals and
wrong powers, with the count of verdicts as expected, of counterexamples that separate the
answer from the derived value, and of diagnoses of the expected kind.

    python benchmarks/judge_forms.py [--draws 2] [--jobs 2]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

from answer_forms import RIGHT, SEEN, WRONG  # noqa: E402


def judge(item):
    import controlproofs as cp
    from controlproofs.answers.counterexample import separates

    cid, name, text = item[:3]
    try:
        a = cp.check_answer(cp.get_claim(cid), name, text, draws=JOB_DRAWS)
    except Exception as err:  # noqa: BLE001 - a refusal is reported as such
        return item, "invalid", f"{type(err).__name__}: {err}", "", None, None
    c = a.counterexample
    separating = None if c is None else separates(a.answer, a.derived, c.values) is not None
    return item, a.grade.value, a.reason, a.diagnosis, a.hint.kind if a.hint else None, separating


JOB_DRAWS = 2


def main() -> None:
    global JOB_DRAWS
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--draws", type=int, default=2)
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    JOB_DRAWS = args.draws
    from controlproofs.executor import parallel_map

    for title, forms, expected in (("right", RIGHT, "right"), ("wrong", WRONG, "wrong")):
        counts, off = {"right": 0, "wrong": 0, "unproved": 0, "invalid": 0}, []
        for item, verdict, reason, diagnosis, _, _ in parallel_map(judge, list(forms), args.jobs):
            counts[verdict] += 1
            if verdict != expected:
                off.append((item, verdict, reason))
            if title == "wrong":
                print(f"  {item[0]} {item[1]} = {item[2]}: {verdict}; diagnosis: {diagnosis or '(none shown)'}")
        print(f"{len(forms)} {title} answers: " + ", ".join(f"{v} {k}" for k, v in counts.items()))
        for item, verdict, reason in off:
            print(f"  NOT {expected.upper()}: {item} -> {verdict}: {reason[:200]}")
    verdicts = separating = kinds = wrong = 0
    for item, verdict, reason, diagnosis, kind, separates in parallel_map(judge, list(SEEN), args.jobs):
        verdicts += verdict == item[3]
        if item[3] == "wrong":
            wrong += 1
            separating += bool(separates)
            kinds += item[4] is None or kind == item[4]
        mark = "" if verdict == item[3] and (item[4] is None or kind == item[4]) else "  <-- NOT AS EXPECTED"
        print(f"  {item[0]} {item[1]} = {item[2]}: {verdict}; diagnosis ({kind}): {diagnosis or '(none)'}{mark}")
    print(f"{len(SEEN)} answers as students see them: {verdicts} verdicts as expected; of {wrong} wrong, "
          f"{separating} with a counterexample that separates, {kinds} with the diagnosis expected")


if __name__ == "__main__":
    main()
