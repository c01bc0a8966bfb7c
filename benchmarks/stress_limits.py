"""Runaway work against the limits, on a loaded machine: does every limit hold, and at what memory?

100 cases through the toolkit's own entry points: symbolic decisions (``simplify``, ``expand``,
``solve`` that run away), derivations of one's own (SymPy work, a loop that swallows the alarm,
an eigenvalue problem that holds the interpreter in LAPACK, memory that grows), derivation files whose
import never ends, and simulations that never finish. Two busy processes load both cores the
whole time. For each case the time to the answer is measured against its limit plus the grace;
the figures printed are the worst overrun past ``limit + grace`` (the goal: none) and the peak
resident memory of any process (the goal: under 2 GB).

    python benchmarks/stress_limits.py [--cases 100] [--limit 1.0] [--no-load]
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path


def _symbolic_cases(limit):
    import sympy as sp

    from controlproofs.symbolic import Comparison, decide

    x, y, z = sp.symbols("x y z", positive=True)
    heavy = sp.Add(*[sp.sin(x * i) ** i for i in range(1, 60)])
    big = sp.expand((x + y + z + 1) ** 40)
    yield "decision: simplify", lambda: decide(heavy, sp.Integer(0), Comparison.EXPRESSION, [], seconds=limit)
    yield "decision: expand", lambda: decide(big * (x - y) ** 30, big, Comparison.EXPRESSION, [], seconds=limit)
    yield "decision: polynomial", lambda: decide(sp.expand((x ** 3 + y * x + z) ** 25), sp.expand((x + y) ** 70),
                                                Comparison.POLYNOMIAL, [], var=x, seconds=limit)


def _derivation_cases(limit):
    import sympy as sp

    from controlproofs import registry

    y = sp.Symbol("y")
    bodies = {
        "derivation: simplify": lambda: sp.simplify(sp.Add(*[sp.sin(y * i) ** i for i in range(1, 80)])),
        "derivation: swallows the alarm": _swallow,
        "derivation: LAPACK in C": _lapack,
        "derivation: memory grows": _grow,
    }
    for name, body in bodies.items():
        def run(body=body, name=name):
            cid = f"stress/{abs(hash(name)) % 10 ** 8}"
            registry._BUILDERS[cid] = body
            registry.DERIVE_SECONDS = limit
            try:
                registry._build(cid)
            except Exception:  # noqa: BLE001 - the limit's error is the expected outcome
                pass
            finally:
                del registry._BUILDERS[cid]
        yield name, run


def _swallow():
    def busy():
        while True:
            sum(range(1000))

    while True:
        try:
            busy()
        except BaseException:  # noqa: BLE001 - this case swallows every alarm on purpose
            pass


def _lapack():
    import numpy as np

    return np.linalg.eigvals(np.random.default_rng(0).random((2500, 2500)))  # seconds in C, no bytecode


def _grow():
    chunks = []
    while True:
        chunks.append(bytearray(50_000_000))


def _import_cases(limit, folder: Path):
    from controlproofs import discovery

    sources = {
        "import: while True": "while True:\n    pass\n",
        "import: big integer": "x = 10 ** (10 ** 9)\n",
        "import: swallows the alarm": textwrap.dedent('''
            def busy():
                while True:
                    sum(range(1000))
            while True:
                try:
                    busy()
                except BaseException:
                    pass
            '''),
    }
    for i, (name, text) in enumerate(sources.items()):
        path = folder / f"runaway_{i}.py"
        path.write_text(text)

        def run(path=path):
            discovery.IMPORT_SECONDS = limit
            spec_name = f"stress_runaway_{path.stem}"
            import importlib.util

            spec = importlib.util.spec_from_file_location(spec_name, path)
            module = importlib.util.module_from_spec(spec)
            discovery._load_safely(spec_name, str(path), lambda: spec.loader.exec_module(module))
        yield name, run


def _simulation_cases(limit):
    import sympy as sp

    from controlproofs import Law, Plant, close_loop
    from controlproofs.limits import LimitError, run_bounded
    from controlproofs.simulation import simulate_loop

    v, u, d = sp.symbols("v u d", real=True)
    tau = sp.Symbol("tau", positive=True)
    loop = close_loop(Plant((v,), (u + d,), u, d), Law(-v / tau, (tau,)))

    def stiff():
        try:
            run_bounded(simulate_loop, loop, {"tau": 1e-6}, {"v": 1.0}, sp.sin(1e4 * sp.Symbol("t", real=True)), 1e5,
                        201, seconds=limit, what="a stiff simulation")
        except (LimitError, Exception):  # noqa: BLE001
            pass
    yield "simulation: stiff and long", stiff


def _load(on: bool) -> list:
    if not on:
        return []
    return [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(os.cpu_count() or 2)]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=100)
    parser.add_argument("--limit", type=float, default=1.0, help="the time limit of every case, in seconds")
    parser.add_argument("--no-load", action="store_true", help="do not load the cores")
    args = parser.parse_args()
    os.environ.setdefault("CONTROLPROOFS_CACHE", "off")

    from controlproofs.limits import GRACE_SECONDS

    folder = Path(tempfile.mkdtemp(prefix="controlproofs-stress-"))
    kinds = (list(_symbolic_cases(args.limit)) + list(_derivation_cases(args.limit))
             + list(_import_cases(args.limit, folder)) + list(_simulation_cases(args.limit)))
    busy = _load(not args.no_load)
    worst, rows = 0.0, {}
    try:
        for i in range(args.cases):
            name, run = kinds[i % len(kinds)]
            start = time.monotonic()
            run()
            elapsed = time.monotonic() - start
            overrun = max(0.0, elapsed - args.limit - GRACE_SECONDS)
            worst = max(worst, overrun)
            rows.setdefault(name, []).append(elapsed)
    finally:
        for p in busy:
            p.kill()
    print(f"{args.cases} runaway cases, limit {args.limit:g} s, grace {GRACE_SECONDS:g} s, "
          f"{'both cores loaded' if busy else 'no load'}")
    for name, times in rows.items():
        print(f"  {name:34} {len(times):3d} cases   time to the answer: min {min(times):6.2f} s, "
              f"max {max(times):6.2f} s")
    children = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    itself = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"worst overrun past limit + grace: {worst:.3f} s")
    print(f"peak resident memory: {max(children, itself):.0f} MB (largest child {children:.0f} MB, this process "
          f"{itself:.0f} MB)")


if __name__ == "__main__":
    main()
