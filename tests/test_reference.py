"""The reference a user learns from: every public name documented with a running example, a
page per command of the command line, and the guide's code run as the guide shows it."""

from __future__ import annotations

import inspect
import os
import re
import sys
from pathlib import Path

import pytest

import controlproofs as cp
from interpreters import python

ROOT = Path(__file__).resolve().parent.parent
REFERENCE = ROOT / "docs" / "reference"
GUIDE = REFERENCE / "guide"


@pytest.mark.parametrize("name", cp.__all__)
def test_every_public_name_has_a_docstring_with_an_example(name):
    obj = getattr(cp, name)
    if name in ("s", "t"):  # symbols: their page says what they are, with an example
        assert re.search(rf"^\.\. data:: {name}\n\n.*?>>> ", (REFERENCE / "api" / "models.rst").read_text(), re.S | re.M)
        return
    doc = inspect.getdoc(obj) or ""
    assert doc and ">>> " in doc, f"{name} has no example in its docstring"


def test_every_public_name_is_on_a_page_of_the_api():
    shown = set()
    for page in (REFERENCE / "api").glob("*.rst"):
        shown |= set(re.findall(r"^\.\. (?:autofunction|autoclass|autoexception|data):: (\w+)", page.read_text(), re.M))
    assert set(cp.__all__) - shown == set()
    assert shown - set(cp.__all__) == set()  # and nothing that is not public


def test_every_command_has_a_page_made_from_its_parser():
    sys.path.insert(0, str(REFERENCE / "_ext"))
    try:
        import cliref
    finally:
        sys.path.remove(str(REFERENCE / "_ext"))
    index = (REFERENCE / "cli" / "index.rst").read_text()
    for name in cliref.commands():
        page = REFERENCE / "cli" / f"{name}.rst"
        assert page.is_file(), name
        assert f".. controlproofs-command:: {name}" in page.read_text()
        assert f"   {name}\n" in index


def _run(*args, cwd=ROOT, timeout=600):
    return python(*args, cwd=cwd, timeout=timeout)


def test_the_guides_derivations_check_as_the_guide_shows():
    proc = _run("-m", "controlproofs.cli", "check", "--derivations", str(GUIDE / "course"), "--no-lecture")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[-1] == "2 of 2 claims passed"
    shown = (REFERENCE / "guide.rst").read_text()
    for line in lines:  # the page shows what the command prints, but the last digits of an error
        assert re.sub(r"max error [^,]+", "", line) in re.sub(r"max error [^,]+", "", shown), line


def test_the_guides_second_check_says_it_reused_the_verdicts(tmp_path, monkeypatch):
    monkeypatch.delenv("CONTROLPROOFS_REUSE")
    monkeypatch.setenv("CONTROLPROOFS_CACHE", str(tmp_path / "cache"))
    args = ("-m", "controlproofs.cli", "check", "--derivations", str(GUIDE / "course"), "--no-lecture")
    assert _run(*args).returncode == 0
    again = _run(*args)
    summary = again.stdout.splitlines()[-1]
    assert again.returncode == 0 and "2 verdicts reused" in summary
    assert f"``{summary}``" in " ".join((REFERENCE / "guide.rst").read_text().split())


def test_the_guides_notes_build_as_one_topic(tmp_path):
    proc = _run("-m", "controlproofs.cli", "notes", "--derivations", str(GUIDE / "course"), "--no-lecture", "--out",
                str(tmp_path / "motor-notes"), "--format", "md,html,ipynb")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert ": 1 topic, 2 of 2 claims passed" in proc.stdout
    page = (tmp_path / "motor-notes" / "motor--pi.md").read_text()
    assert page.startswith("# Speed control of a DC motor") and "figures/motor--pi.svg" in page


def test_the_guides_teaching_test_passes_and_catches_the_mistake(tmp_path):
    proc = _run("-m", "pytest", "-q", "-p", "no:cacheprovider", "-p", "no:xdist", "--rootdir", str(GUIDE), "-c",
                os.devnull, "--claims-dir", "course", "test_motor.py", cwd=GUIDE)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "3 passed" in proc.stdout


def test_the_guides_car_checks_as_shown_and_its_origin_polynomial_fails():
    proc = _run("-m", "controlproofs.cli", "check", "--derivations", str(GUIDE / "car"), "--no-lecture")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    shown = (REFERENCE / "guide.rst").read_text()
    for line in proc.stdout.splitlines():
        assert re.sub(r"max error [^,]+", "", line) in re.sub(r"max error [^,]+", "", shown), line
    script = f"""
import sys
sys.path.insert(0, {str(GUIDE / 'car')!r})
import cruise, controlproofs as cp
loop = cp.operating_point(cruise.cruise(), {{cruise.v: cruise.v_r}})
poly = cp.derive_characteristic_polynomial(loop)
claim = cp.make_claim("car/origin", "the origin's polynomial", loop, results=[poly], parameters=cruise.CAR,
                      region=cruise.U > cruise.c * cruise.v_r**2,
                      quantities=[("char_poly", poly["char_poly"], "m*s**2 + k_p*s + k_i",
                                   cp.CharacteristicPolynomial(cp.s), cp.Comparison.POLYNOMIAL)])
q = cp.check_claim(claim).quantities[0]
print(q.symbolic.status.value, q.numeric.status.value)
"""
    proc = _run("-c", script)
    assert proc.stdout.split() == ["refuted", "failed"], proc.stdout + proc.stderr


def test_every_example_of_the_guide_runs_as_it_shows():
    """The guide's doctest blocks (the PID design against Ziegler-Nichols, a check of one's own),
    run as sphinx's doctest runs them, with ``sp`` and ``cp`` set up."""
    import doctest

    import sympy as sp

    text = (REFERENCE / "guide.rst").read_text()
    test = doctest.DocTestParser().get_doctest(text, {"sp": sp, "cp": cp}, "guide.rst", str(REFERENCE / "guide.rst"), 0)
    assert len(test.examples) > 20
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    runner.run(test)
    assert runner.summarize(verbose=False).failed == 0


def test_the_guides_pid_figures_are_drawn_from_the_derivation_and_shown_on_its_page(tmp_path, close_figures):
    """The reference's build draws the guide's figures (conf.py runs guide/pid/figures.py): both
    steps on one plot, captioned with what step_figures measures, and a Nyquist curve per design
    with M_s; the guide shows each file it draws."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("guide_pid_figures", GUIDE / "pid" / "figures.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    written = module.draw(tmp_path)
    assert sorted(p.name for p in written) == ["pid-nyquist-designed.svg", "pid-nyquist-zn.svg", "pid-steps.svg"]
    assert all(p.read_bytes().startswith(b"<?xml") for p in written)
    data = module.figures()
    loops = module.designs()
    measured = cp.step_figures(loops["designed"], {}, "y", "r")
    assert f"overshoot ${100 * measured['overshoot']:.0f}$ %" in data["pid-steps"].caption
    assert [line[0] for line in data["pid-steps"].lines][:2] == ["Ziegler-Nichols", "designed"]
    assert "M_{s}" in data["pid-nyquist-zn"].caption or "M_s" in data["pid-nyquist-zn"].caption
    page = (REFERENCE / "guide.rst").read_text()
    assert all(f"_generated/{p.name}" in page for p in written)
