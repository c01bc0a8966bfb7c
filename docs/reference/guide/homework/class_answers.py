"""A class's answers to the guide's homework, one file per student as each would submit it: made
here from the key, with three students' mistakes (a bound worked at another student's numbers, a
stability condition missing a gain, gains that leave the loop too loud).

    python class_answers.py HOMEWORK SUBMISSIONS

reads HOMEWORK/answers.csv (the template) and HOMEWORK/key.csv, and writes SUBMISSIONS/sNN.csv.
"""

import csv
import sys
from pathlib import Path

MISTAKES = {
    ("s02@example.edu", "2"): "the key of s01",  # worked at a classmate's numbers
    ("s03@example.edu", "1"): "k_p > 0",  # the integral gain forgotten
    ("s04@example.edu", "3"): "k_p = 3, k_i = 2",  # stable, but the amplitude is sqrt(10)/10
}


def answer(student: str, question: str, key: dict) -> str:
    mistake = MISTAKES.get((student, question))
    if mistake == "the key of s01":
        return key[("s01@example.edu", question)]
    if mistake:
        return mistake
    if question == "1":
        return "k_p > 0 & k_i > 0"
    if question == "2":  # half the class gives the number, half the formula at their numbers
        return key[(student, question)] if int(student[1:3]) % 2 else "D/k_p"
    return "k_p = 10, k_i = 1" if int(student[1:3]) % 3 else "k_p = 12, k_i = 3"


def main(homework: Path, submissions: Path) -> None:
    key = {(r["student"], r["question"]): r["key"] for r in csv.DictReader((homework / "key.csv").open())}
    questions = {(r["student"], r["claim"], r["quantity"]): r["question"]
                 for r in csv.DictReader((homework / "key.csv").open())}
    rows = list(csv.DictReader((homework / "answers.csv").open()))
    submissions.mkdir()
    students = list(dict.fromkeys(r["student"] for r in rows))
    for student in students:
        with (submissions / f"{student.split('@')[0]}.csv").open("w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(["student", "claim", "quantity", "answer"])
            for r in (r for r in rows if r["student"] == student):
                question = questions[(student, r["claim"], r["quantity"])]
                writer.writerow([student, r["claim"], r["quantity"], answer(student, question, key)])
    print(f"wrote {len(students)} answer files to {submissions}")


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
