"""The numeric-check extension point is public: a course's own check subclasses
``cp.NumericCheck`` and returns ``cp.Measurement``, from a derivation file, and fails a false
candidate on its own."""

from __future__ import annotations

import textwrap

import controlproofs as cp
from interpreters import python

PACK = '''
from dataclasses import dataclass

import numpy as np
import sympy as sp
import controlproofs as cp


@dataclass(frozen=True)
class SettlingTime(cp.NumericCheck):
    """The time after which |x| stays within ``band`` of x(0) = 1, from a simulation."""

    state: str
    band: float = 0.02
    tolerance: float = 0.01

    def measure(self, loop, candidate, params, rng):
        claimed = float(candidate.subs({p: params[p.name] for p in candidate.free_symbols}))
        run = cp.simulate_loop(loop, params, {self.state: 1.0}, t_end=3 * claimed, samples=2001)
        outside = np.nonzero(np.abs(run[self.state]) > self.band)[0]
        measured = float(run.t[outside[-1] + 1])
        return cp.Measurement(abs(measured - claimed) / claimed, f"settles at t = {measured:.4g}, candidate {claimed:.4g}")


x, u, d, T = sp.symbols("x u d T", real=True)
k = sp.Symbol("k", positive=True)


def _claim(cid, claimed):
    loop = cp.close_loop(cp.Plant((x,), (u + d,), u, d), cp.Law(-k * x, (k,)))
    settling = sp.solve(sp.Eq(sp.exp(-k * T), sp.Rational(1, 50)), T)[0]
    return cp.make_claim(cid, f"x settles within 2 % by $T = {claimed}$", loop, parameters=[cp.Parameter(k, 1, 3)],
                         quantities=[("T", settling, claimed, SettlingTime("x"))])


@cp.claim("mine/settling")
def settling():
    return _claim("mine/settling", "log(50)/k")


@cp.claim("mine/settling-wrong")
def settling_wrong():
    return _claim("mine/settling-wrong", "log(50)/(2*k)")
'''


def test_a_check_of_ones_own_runs_from_a_pack_and_fails_a_false_candidate(tmp_path):
    folder = tmp_path / "mine"
    folder.mkdir()
    (folder / "settling.py").write_text(textwrap.dedent(PACK))
    proc = python("-m", "controlproofs.cli", "check", "--derivations", folder, "--no-lecture", "--draws", "4", timeout=600,
                  env={**__import__("os").environ, "CONTROLPROOFS_CACHE": str(tmp_path / "cache")})
    lines = proc.stdout.splitlines()
    assert proc.returncode == 1, proc.stderr
    assert lines[0].startswith("passed  mine/settling:"), proc.stdout
    assert lines[1].startswith("FAILED  mine/settling-wrong: symbolic refuted, numeric failed"), proc.stdout
    assert "settles at t = " in proc.stdout


def test_the_extension_points_are_public_names():
    assert {"NumericCheck", "Measurement", "FrequencyResponse"} <= set(cp.__all__)
    assert cp.Measurement(0.5, "half").error == 0.5
