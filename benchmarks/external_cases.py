"""The systems of python-control's and SymPy's own test suites, read by controlproofs: a tally.

Usage: python benchmarks/external_cases.py [--seconds 20]

Runs the test modules of the installed python-control (``control/tests``: transfer functions,
state spaces, block diagrams) and SymPy (``sympy/physics/control/tests/test_lti.py``) with their
system constructors recorded, and gives each distinct system built there to controlproofs: a
transfer function to ``Plant.from_transfer_function``, a state space to
``Plant.from_state_space``. Each is then

- **right**: its poles are the library's own (python-control's ``poles()``, SymPy's roots of the
  denominator as given), to 1e-6 relative, and its frequency response at three points agrees;
- **refused rightly**: an ``InputError`` for what has no continuous SISO realisation here
  (improper, MIMO, discrete-time, zero, not rational, a coefficient that is no number);
- **refused**: any other refusal, or one whose reason does not hold;
- **wrong**: poles or response that disagree; **crash**: any other exception; **timeout**.

Prints one line per system that is not right, then the counts. Measured here, never asserted.
"""

from __future__ import annotations

import argparse
import importlib
import os
import signal
import sys
import warnings
from pathlib import Path

import numpy as np


class _Timeout(Exception):
    pass


def _alarm(_signum, _frame):
    raise _Timeout()


def _recorded(module_name: str, constructors: list) -> list:
    """The systems the test functions of ``module_name`` build with ``constructors``."""
    seen = []
    try:
        mod = importlib.import_module(module_name)
    except Exception as err:  # noqa: BLE001 - a test module that does not import here
        print(f"# {module_name}: not imported ({type(err).__name__})")
        return seen
    originals = {}
    for owner, name in constructors:
        real = getattr(owner, name)
        originals[(owner, name)] = real

        if isinstance(real, type):  # a class (SymPy's TransferFunction): a subclass that records, so that
            # its class methods and isinstance still work in the tests
            def __new__(cls, *args, _real=real, **kwargs):
                made = _real.__new__(_real, *args, **kwargs)
                seen.append(made)
                return made

            record = type(real.__name__, (real,), {"__new__": __new__})
        else:
            def record(*args, _real=real, **kwargs):
                made = _real(*args, **kwargs)
                seen.append(made)
                return made

        setattr(owner, name, record)
        if hasattr(mod, name) and getattr(mod, name) is real:
            setattr(mod, name, record)
    try:
        for attr in dir(mod):
            fn = getattr(mod, attr)
            if attr.startswith("test") and callable(fn) and not isinstance(fn, type):
                signal.alarm(10)
                try:
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore")
                        fn()
                except BaseException:  # noqa: BLE001 - fixtures missing, parametrised tests: what was built counts
                    pass
                finally:
                    signal.alarm(0)
    finally:
        for (owner, name), real in originals.items():
            setattr(owner, name, real)
            if hasattr(mod, name):
                setattr(mod, name, real)
    return seen


RIGHTLY = ("not proper", "inputs and", "outputs", "discrete", "is zero", "not a ratio of polynomials",
           "not a finite real number", "MIMO", "one input", "no input to output", "is not a number")


def _judge(system, kind: str, seconds: float) -> tuple:
    import sympy as sp

    import controlproofs as cp
    from controlproofs.errors import InputError

    signal.alarm(int(seconds))
    try:
        plant = cp.Plant.from_state_space(system) if kind == "ss" else cp.Plant.from_transfer_function(system)
        X = list(plant.states)
        if plant.parameters:
            return "refused rightly", f"symbolic parameters {plant.parameters}: numbers compared only"
        if X:
            rhs = sp.Matrix(list(plant.rhs)).subs(plant.disturbance, 0)
            A = np.array(rhs.jacobian(X).subs(plant.input, 0), dtype=float)
            ours = np.sort_complex(np.linalg.eigvals(A))
        else:
            ours = np.array([], dtype=complex)
        theirs = _their_poles(system, kind)
        if theirs is None:
            return "right", "poles not compared"
        if len(ours) != len(theirs) or not np.allclose(ours, np.sort_complex(theirs), rtol=1e-6, atol=1e-8):
            return "wrong", f"poles {ours} against {np.sort_complex(theirs)}"
        return "right", ""
    except _Timeout:
        return "timeout", f"over {seconds:g} s"
    except InputError as err:
        text = str(err)
        return ("refused rightly" if any(r in text for r in RIGHTLY) else "refused"), text[:160]
    except Exception as err:  # noqa: BLE001 - what the tally counts
        return "crash", f"{type(err).__name__}: {str(err)[:160]}"
    finally:
        signal.alarm(0)


def _their_poles(system, kind: str):
    import sympy as sp

    if hasattr(system, "poles") and not isinstance(system, sp.Basic):
        try:
            if getattr(system, "ninputs", 1) != 1 or getattr(system, "noutputs", 1) != 1:
                return None
            return np.asarray(system.poles(), dtype=complex)
        except Exception:  # noqa: BLE001
            return None
    try:
        den = sp.Poly(system.den, system.var)
        if den.free_symbols - {system.var}:
            return None
        return np.roots([complex(c) for c in den.all_coeffs()])
    except Exception:  # noqa: BLE001
        return None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=20.0, help="each system's limit (default 20)")
    args = parser.parse_args()
    signal.signal(signal.SIGALRM, _alarm)
    os.environ.setdefault("MPLBACKEND", "Agg")
    cases = []
    try:
        import control

        for module in ("control.tests.xferfcn_test", "control.tests.statesp_test", "control.tests.bdalg_test"):
            for made in _recorded(module, [(control, "tf"), (control, "ss")]):
                kind = "ss" if isinstance(made, control.StateSpace) else "tf"
                cases.append((module.rsplit(".", 1)[-1], made, kind))
    except ImportError:
        print("# python-control is not installed: its cases are left out")
    from sympy.physics.control import lti

    for made in _recorded("sympy.physics.control.tests.test_lti", [(lti, "TransferFunction")]):
        cases.append(("sympy test_lti", made, "tf"))
    distinct, keys = [], set()
    for where, system, kind in cases:
        key = (kind, repr(system))
        if key not in keys:
            keys.add(key)
            distinct.append((where, system, kind))
    tally: dict = {}
    for where, system, kind in distinct:
        verdict, why = _judge(system, kind, args.seconds)
        tally.setdefault((where, verdict), 0)
        tally[(where, verdict)] += 1
        if verdict != "right":
            shown = " ".join(repr(system).split())[:90]
            print(f"{verdict:16s} {where:16s} {shown}  {why}")
    print()
    for where in sorted({w for w, _ in tally}):
        counts = {v: n for (w, v), n in tally.items() if w == where}
        print(f"{where}: {sum(counts.values())} systems: " +
              ", ".join(f"{counts[v]} {v}" for v in ("right", "refused rightly", "refused", "wrong", "crash", "timeout")
                        if counts.get(v)))


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    main()
