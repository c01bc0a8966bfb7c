"""A generated class: 200 students answering 5 quantities, with the repetition of a real class
(most give one of a few right forms, some the same wrong answer, a few something unproved or
malformed). Each answer carries the verdict it must get. Used by bench_grade.py and the tests."""

from __future__ import annotations

import csv
import random

#: (claim, quantity) -> [(answer, expected verdict, weight)]
FORMS = {
    ("first-order/p/ultimate-bound", "bound"): [
        ("D/k_p", "right", 40), ("D*k_p**-1", "right", 8), ("(2*D)/(2*k_p)", "right", 4), ("D/k_p^1", "right", 3),
        ("D/(2*k_p)", "wrong", 12), ("D*k_p", "wrong", 5), ("k_p/D", "wrong", 3),
        ("D/k_p*(1 + atan(tan(k_p/8)) - k_p/8)", "unproved", 2), ("D/k_p +", "invalid", 2), ("D/x", "invalid", 2)],
    ("first-order/pd/ultimate-bound", "decay_rate"): [
        ("k_p/(1 + k_d)", "right", 40), ("k_p/(k_d + 1)", "right", 10), ("k_p*(1 + k_d)**-1", "right", 4),
        ("k_p", "wrong", 15), ("k_p*(1 + k_d)", "wrong", 6), ("k_p/(1 + k_d", "invalid", 2)],
    ("first-order/pi/eigenvalues", "hurwitz"): [
        ("k_p > 0 & k_i > 0", "right", 40), ("(k_i > 0) & (k_p > 0)", "right", 8), ("Min(k_p, k_i) > 0", "right", 4),
        ("k_p >= 0 & k_i > 0", "wrong", 10), ("k_p > 0", "wrong", 6), ("k_p", "invalid", 2)],
    ("double-integrator/twisting/zero-crossings", "q"): [
        ("sqrt((k1 - k2)/(k1 + k2))", "right", 40), ("sqrt(k1 - k2)/sqrt(k1 + k2)", "right", 10),
        ("(k1 - k2)/(k1 + k2)", "wrong", 12), ("sqrt(k1 - k2)", "wrong", 4), ("__import__('os')", "invalid", 1)],
    ("first-order/p/constant-disturbance", "v_inf"): [
        ("d/k_p", "right", 45), ("d*k_p**-1", "right", 8), ("0", "wrong", 15), ("d", "wrong", 5),
        ("d/k_p $", "invalid", 1)],
}


def class_rows(students: int = 200, seed: int = 0) -> list:
    """``(student, claim, quantity, answer, expected)`` for every student and quantity."""
    rng = random.Random(seed)
    rows = []
    for n in range(students):
        for (claim, quantity), forms in FORMS.items():
            answer, expected, _ = rng.choices(forms, weights=[w for *_, w in forms])[0]
            rows.append((f"student{n:03d}", claim, quantity, answer, expected))
    return rows


def write_class(path, students: int = 200, seed: int = 0) -> list:
    """Write the class as CSV (columns student, claim, quantity, answer); return the expected verdicts."""
    rows = class_rows(students, seed)
    with open(path, "w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(["student", "claim", "quantity", "answer"])
        writer.writerows(row[:4] for row in rows)
    return [row[4] for row in rows]
