"""The edit-check loop of a pack of one's own against the lecture's, warm (median of N runs).

Usage: python benchmarks/bench_edit_loop.py [--runs 3] [--claims 10]

Writes a pack of ``--claims`` claims (one file each: a first-order plant under P control with its
rest state, a PI loop with its Hurwitz condition, alternately) to a temporary folder, with a cache
folder of its own, and prints, each a median wall time in seconds:

- ``lecture check``: ``controlproofs check`` of the 44 lecture claims, warm (the verdicts of the
  identical check before reused), and with ``--fresh`` (every check run again);
- ``pack check``: ``check --derivations PACK --no-lecture``, warm, and its ratio to the lecture's,
  both ways;
- ``pack list``: ``list --derivations PACK --no-lecture``, warm;
- ``edit one file``: ``check`` of the pack after one file's statement is changed (only its claims
  are derived again; the other files' are read from the cache).

Timings are measured here, never asserted in tests.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

P_FILE = '''"""Plant {i}: x' = -{a} x + u + d under P control."""
import sympy as sp
from controlproofs import FinalValue, Law, Parameter, Plant, claim, close_loop, derive_equilibrium, make_claim

x, u, d = sp.symbols("x u d", real=True)
k = sp.Symbol("k", positive=True)


@claim("pack/p{i}")
def rest():
    loop = close_loop(Plant((x,), (-{a} * x + u + d,), u, d, name="plant {i}"), Law(-k * x, (k,), name="P law"))
    eq = derive_equilibrium(loop)
    return make_claim("pack/p{i}", "{words} $x -> d/(k + {a})$", loop, results=[eq],
                      parameters=[Parameter(k, 0.5, 3), Parameter(d, -1, 1)],
                      quantities=[("x_inf", eq["x"], "d/(k + {a})", FinalValue(x))])
'''

PI_FILE = '''"""Plant {i}: x' = -{a} x + u + d under PI control."""
import sympy as sp
from controlproofs import (CharacteristicPolynomial, Comparison, Law, Parameter, Plant, StabilityCondition, claim,
                           close_loop, derive_characteristic_polynomial, derive_hurwitz, make_claim, s)

x, z, u, d = sp.symbols("x z u d", real=True)
k_p, k_i = sp.symbols("k_p k_i", real=True)


@claim("pack/pi{i}")
def hurwitz():
    loop = close_loop(Plant((x,), (-{a} * x + u + d,), u, d, name="plant {i}"),
                      Law(-k_p * x - k_i * z, (k_p, k_i), ((z, x),), name="PI law"))
    poly = derive_characteristic_polynomial(loop)
    stable = derive_hurwitz(poly["char_poly"])
    return make_claim("pack/pi{i}", "{words} stable iff $k_i > 0$ and $k_p > -{a}$", loop, results=[poly, stable],
                      parameters=[Parameter(k_p, -3, 3), Parameter(k_i, -3, 3)],
                      quantities=[("char_poly", poly["char_poly"], "s**2 + (k_p + {a})*s + k_i",
                                   CharacteristicPolynomial(s), Comparison.POLYNOMIAL),
                                  ("hurwitz", stable["hurwitz"], "k_i > 0 and k_p > -{a}", StabilityCondition(),
                                   Comparison.CONDITION)])
'''


def write_pack(folder: Path, claims: int, words: str = "Under P,") -> None:
    for i in range(claims):
        text = (P_FILE if i % 2 == 0 else PI_FILE).format(i=i, a=i + 1, words=words if i else "The loop is")
        (folder / f"plant{i}.py").write_text(text)


def median_time(cmd, env, runs: int) -> float:
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
        times.append(time.perf_counter() - start)
        if proc.returncode != 0:
            raise SystemExit(f"{' '.join(cmd)} failed:\n{proc.stdout}{proc.stderr}")
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--claims", type=int, default=10)
    args = parser.parse_args()
    cli = [sys.executable, "-m", "controlproofs.cli"]
    with tempfile.TemporaryDirectory() as tmp:
        pack, env = Path(tmp) / "pack", dict(os.environ, CONTROLPROOFS_CACHE=str(Path(tmp) / "cache"))
        pack.mkdir()
        write_pack(pack, args.claims)
        own = ["--derivations", str(pack), "--no-lecture"]
        subprocess.run(cli + ["check"], capture_output=True, env=env)  # fills the caches
        subprocess.run(cli + ["check", *own], capture_output=True, env=env)
        lecture = median_time(cli + ["check"], env, args.runs)
        lecture_fresh = median_time(cli + ["check", "--fresh"], env, args.runs)
        checked = median_time(cli + ["check", *own], env, args.runs)
        checked_fresh = median_time(cli + ["check", "--fresh", *own], env, args.runs)
        listed = median_time(cli + ["list", *own], env, args.runs)
        edits = []
        for n in range(args.runs):
            text = (pack / "plant0.py").read_text()
            (pack / "plant0.py").write_text(text.replace("The loop is", f"The loop ({n}) is", 1).replace(
                f"The loop ({n - 1}) is", f"The loop ({n}) is"))
            edits.append(median_time(cli + ["check", *own], env, 1))
        print(f"lecture check (44 claims, warm): {lecture:.2f} s; --fresh {lecture_fresh:.2f} s")
        print(f"pack check ({args.claims} claims, warm): {checked:.2f} s, {checked / lecture:.2f} of the lecture's; "
              f"--fresh {checked_fresh:.2f} s, {checked_fresh / lecture_fresh:.2f} of the lecture's --fresh")
        print(f"pack list (warm): {listed:.2f} s")
        print(f"pack check after editing one file: {statistics.median(edits):.2f} s")


if __name__ == "__main__":
    main()
