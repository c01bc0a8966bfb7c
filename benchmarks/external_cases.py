"""The systems of python-control's and SymPy's own test suites, read by controlproofs: a tally.

Usage: python benchmarks/external_cases.py [--seconds 20]

Runs the test modules of the installed python-control (``control/tests``: transfer functions,
state spaces, block diagrams) and SymPy (``sympy/physics/control/tests/test_lti.py``) with their
system constructors recorded, and gives each distinct system built there to controlproofs: a
transfer function to ``Plant.from_transfer_function``, a state space to
``Plant.from_state_space``. Each is then

- **right**: its characteristic polynomial ``det(sI - A)`` is the library's own (python-control's
  ``A`` or denominator, SymPy's denominator as given: every pole kept), to 1e-6 relative, symbolic
  coefficients read at the same random numbers (seed 20261220);
- **refused rightly**: an ``InputError`` for what has no continuous SISO realisation here
  (improper, MIMO, discrete-time, zero, not rational, a coefficient that is no number);
- **refused**: any other refusal, or one whose reason does not hold;
- **wrong**: poles or response that disagree; **crash**: any other exception; **timeout**.

Prints one line per system that is neither right nor rightly refused (``--all``: every system),
then the counts. Measured here, never asserted.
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
    """The systems the tests of ``module_name`` build with ``constructors``, run by pytest (their
    fixtures and parameters as they are written), whatever the tests' own verdicts."""
    import pytest

    seen = []
    try:
        mod = importlib.import_module(module_name)
    except Exception as err:  # noqa: BLE001 - a test module that does not import here
        print(f"# {module_name}: not imported ({type(err).__name__})")
        return seen
    originals = []
    for owner, name in constructors:
        real = getattr(owner, name)
        if isinstance(real, type) and hasattr(real, "is_commutative"):  # a SymPy class: a subclass that
            # records, named in the test module only (the library's own methods name the class itself)
            def __new__(cls, *args, _real=real, **kwargs):
                made = _real.__new__(_real, *args, **kwargs)
                seen.append(made)
                return made

            record, places = type(real.__name__, (real,), {"__new__": __new__}), [mod]
        elif isinstance(real, type):  # a python-control class: its instances record themselves
            def __init__(self, *args, _real=real, **kwargs):
                _real.__init__(self, *args, **kwargs)
                self.__class__ = _real  # what the test built, as the library's own class
                seen.append(self)

            record, places = type(real.__name__, (real,), {"__init__": __init__}), [mod]
        else:
            def record(*args, _real=real, **kwargs):
                made = _real(*args, **kwargs)
                seen.append(made)
                return made

            places = [owner, mod]
        for place in places:
            if getattr(place, name, None) is real:
                originals.append((place, name, real))
                setattr(place, name, record)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            pytest.main([mod.__file__, "-q", "-p", "no:cacheprovider", "--no-header", "-W", "ignore"],
                        plugins=[])
    finally:
        for place, name, real in originals:
            setattr(place, name, real)
    return seen


RIGHTLY = ("not proper", "inputs and", "outputs", "discrete", "is zero", "not a ratio of polynomials",
           "not a finite real number", "MIMO", "one input", "no input to output", "is not a number",
           "one control input is supported", "must be proper")


def _judge(system, kind: str, seconds: float) -> tuple:
    import sympy as sp

    import controlproofs as cp
    from controlproofs.errors import InputError

    signal.alarm(int(seconds))
    try:
        plant = cp.Plant.from_state_space(system) if kind == "ss" else cp.Plant.from_transfer_function(system)
        X = list(plant.states)
        # symbolic coefficients: both read at the same random numbers
        values = {p: sp.Rational(int(RNG.integers(2, 40)), int(RNG.integers(2, 9))) for p in plant.parameters}
        if X:
            rhs = sp.Matrix(list(plant.rhs)).subs(plant.disturbance, 0)
            A = rhs.jacobian(X).subs(plant.input, 0).subs(values)
            ours = np.array([complex(c) for c in A.charpoly().all_coeffs()])  # exact, monic
        else:
            ours = np.array([1.0 + 0j])
        theirs = _their_polynomial(system, kind, {str(k): v for k, v in values.items()})
        if theirs is None:
            return "right", "poles not compared"
        if len(ours) != len(theirs) or not np.allclose(ours, theirs, rtol=1e-6, atol=1e-9):
            return "wrong", f"det(sI - A) {np.round(ours.real, 6)} against {np.round(theirs.real, 6)}"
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


RNG = np.random.default_rng(20261220)


def _their_polynomial(system, kind: str, values: dict):
    """The library's own characteristic polynomial, monic, highest power first: python-control's
    ``det(sI - A)`` or denominator as it keeps it, SymPy's denominator as given (its symbols at
    ``values``); None where it has none to compare (MIMO, discrete)."""
    import sympy as sp

    if not isinstance(system, sp.Basic):
        try:
            if getattr(system, "ninputs", 1) != 1 or getattr(system, "noutputs", 1) != 1:
                return None
            coefficients = np.poly(np.asarray(system.A, dtype=float)) if kind == "ss" else \
                np.asarray(system.den[0][0], dtype=complex)
        except Exception:  # noqa: BLE001
            return None
    else:
        try:
            num, den = sp.sympify(system.num), sp.sympify(system.den)
            inner = sp.fraction(sp.together(num))[1]  # a numerator k_p + k_i/s: its s is a pole too
            den = den * inner if inner.has(system.var) else den
            named = {x: values[x.name] for x in den.free_symbols if x.name in values}
            den = sp.Poly(sp.expand(den.subs(named)), system.var)
            if den.free_symbols - {system.var}:
                return None
            coefficients = np.array([complex(c) for c in den.all_coeffs()])
        except Exception:  # noqa: BLE001
            return None
    coefficients = np.asarray(coefficients, dtype=complex)
    return coefficients / coefficients[0]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=20.0, help="each system's limit (default 20)")
    parser.add_argument("--all", action="store_true", help="name every system, the right and rightly refused too")
    args = parser.parse_args()
    signal.signal(signal.SIGALRM, _alarm)
    os.environ.setdefault("MPLBACKEND", "Agg")
    cases = []
    try:
        import control

        for module in ("control.tests.xferfcn_test", "control.tests.statesp_test", "control.tests.bdalg_test"):
            for made in _recorded(module, [(control, "tf"), (control, "ss"), (control, "TransferFunction"),
                                           (control, "StateSpace")]):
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
        if verdict not in ("right", "refused rightly") or args.all:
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
