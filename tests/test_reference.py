"""The reference a user learns from: every public name documented with a running example, a
page per command of the command line, and the guide's code run as the guide shows it."""

from __future__ import annotations

import inspect
import os
import re
import shutil
import sys
from pathlib import Path

import pytest
import textbook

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


def _cliref():
    """The reference's extension that makes the command pages (docs/reference/_ext/cliref.py)."""
    sys.path.insert(0, str(REFERENCE / "_ext"))
    try:
        import cliref
    finally:
        sys.path.remove(str(REFERENCE / "_ext"))
    return cliref


def test_every_command_has_a_page_made_from_its_parser():
    cliref = _cliref()
    index = (REFERENCE / "cli" / "index.rst").read_text()
    for name in cliref.commands():
        page = REFERENCE / "cli" / f"{name}.rst"
        assert page.is_file(), name
        assert f".. controlproofs-command:: {name}" in page.read_text()
        assert f"   {name}\n" in index


def test_every_command_page_has_examples_that_parse_and_its_exit_statuses():
    import shlex

    from controlproofs.cli import _parser

    cliref = _cliref()
    for name, parser in cliref.commands().items():
        examples, statuses = cliref.epilog(parser)
        assert examples and {"0", "2", "3"} <= {code for code, _ in statuses}, name
        for example in examples:
            argv = shlex.split(example.split(" > ")[0])
            assert argv[:2] == ["controlproofs", name], example
            assert _parser().parse_args(argv[1:]).command == name, example
        assert all(what and not what.endswith(".") for _, what in statuses), name  # the page adds the period


def test_an_options_help_and_its_choices_read_as_two_sentences_and_dashes_stay_hyphens():
    cliref = _cliref()
    for name, parser in cliref.commands().items():
        for action in parser._actions:
            if action.choices:
                text = cliref._help(action)
                assert re.search(r"(^|[.):] )One of: ", text), (name, text)  # "... a Dask cluster. One of: ..."
    conf = (REFERENCE / "conf.py").read_text()
    assert re.search(r'^smartquotes_action = "q?e?"', conf, re.M) and "d" not in re.search(
        r'^smartquotes_action = "(\w*)"', conf, re.M)[1]  # "--derivations" is never an en dash


def test_no_docstring_or_page_names_a_file_the_repository_does_not_have():
    named = []
    for path in list((ROOT / "src").rglob("*.py")) + list((ROOT / "derivations").rglob("*.py")) + list(REFERENCE.rglob("*.rst")):
        for name in re.findall(r"\b([A-Z][A-Z_]+\.md)\b", path.read_text()):
            if not (ROOT / name).exists():
                named.append((str(path.relative_to(ROOT)), name))
    assert named == []


def test_check_claim_and_make_claim_describe_each_parameter_on_its_own():
    for function, names in ((cp.check_claim, ("seed", "draws", "fixed", "answers", "exact", "rtol")),
                            (cp.make_claim, ("id", "statement", "loop", "results", "parameters", "quantities", "region",
                                             "audit", "notes", "definitions", "title"))):
        doc = inspect.getdoc(function)
        section = doc.split("Parameters\n----------\n", 1)[1].split("\n\n", 1)[0] if "Parameters\n---" in doc else ""
        described = re.findall(r"^(\w+) :", doc.split("Parameters\n----------\n", 1)[1], re.M) if section else []
        assert [n for n in names if n not in described] == [], function.__name__
        assert set(inspect.signature(function).parameters) - {"claim"} <= set(described), function.__name__


def test_the_guides_listings_end_where_a_definition_ends():
    """A listing cut by lines would end on a dangling ``@claim(...)``: each ends before the next
    definition's decorator, on code of its own."""
    guide = (REFERENCE / "guide.rst").read_text()
    for m in re.finditer(r"\.\. literalinclude:: (\S+)\n((?:   :[^\n]+\n)*)", guide):
        source = (REFERENCE / m[1]).read_text().splitlines()
        options = dict(re.findall(r":(\S+):\s*(.*)", m[2]))
        assert "lines" not in options, m[1]  # a range of line numbers drifts when the file changes
        if "end-before" in options:
            shown = source[:next(i for i, line in enumerate(source) if options["end-before"] in line)]
            last = next(line for line in reversed(shown) if line.strip())
            assert not last.lstrip().startswith("@"), (m[1], last)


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
    assert textbook.page_faults(page) == []  # J s^2 + (b + K k_p) s + K k_i, the plant's equation once
    assert r"J s^{2} + \left(b + K k_{p}\right) s + K k_{i}" in page
    assert "### Stability of the PI loop" in page and "### Constant load" in page  # the author's title, else the id's


def test_the_guides_teaching_test_passes_and_catches_the_mistake(tmp_path):
    proc = _run("-m", "pytest", "-q", "-p", "no:cacheprovider", "-p", "no:xdist", "-p", "no:hypothesispytest",
                "--rootdir", str(GUIDE), "-c", os.devnull, "--claims-dir", "course", "test_motor.py", cwd=GUIDE)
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
    run as sphinx's doctest runs them, from nothing: each name they use, they import in sight."""
    import doctest

    text = (REFERENCE / "guide.rst").read_text()
    test = doctest.DocTestParser().get_doctest(text, {}, "guide.rst", str(REFERENCE / "guide.rst"), 0)
    assert len(test.examples) > 20
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    runner.run(test)
    assert runner.summarize(verbose=False).failed == 0


def test_the_guides_notes_command_says_what_the_run_says(tmp_path):
    """The guide's ``controlproofs notes`` line, run where the guide runs it: the same sentence,
    the number of files included."""
    from controlproofs.notes import tex_engine

    if tex_engine() is None:
        pytest.skip("the guide's run builds the PDF: no TeX engine here (Debian: texlive-latex-recommended, latexmk)")
    block = re.search(r"\$ (controlproofs notes [^\n]+)\n   ([^\n]+)\n", (REFERENCE / "guide.rst").read_text())
    assert block, "the guide shows a notes run"
    (tmp_path / "docs").symlink_to(ROOT / "docs")  # its paths, relative to the repository
    proc = _run("-m", "controlproofs.cli", *block[1].split()[1:], cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == block[2], proc.stdout
    written = [p for p in (tmp_path / "motor-notes").rglob("*") if p.is_file()]
    assert f"wrote {len(written)} files" in block[2]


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


# --- the reference's maths, offline ------------------------------------------------------------------

#: What a reader sees of a page's maths once MathJax has run (waited for, never timed): how many
#: formulas Sphinx wrote, how many MathJax typeset, and whether any TeX is left as text.
MATHJAX_PROBE = """
const done = arguments[arguments.length - 1];
const report = () => {
  const formulas = document.querySelectorAll('span.math, div.math');
  const typeset = document.querySelectorAll('mjx-container');
  const shown = [...typeset].filter(m => { const b = m.getBoundingClientRect(); return b.width > 0 && b.height > 0; });
  const text = [...formulas].map(f => f.innerText).join(' ');
  done({formulas: formulas.length, typeset: typeset.length, shown: shown.length,
        raw: /\\\\\\(|\\\\\\[|\\\\dot|\\\\frac/.test(text) || /\\\\\\(/.test(document.body.innerText),
        loaded: typeof MathJax !== 'undefined' && !!MathJax.startup});
};
if (typeof MathJax !== 'undefined' && MathJax.startup && MathJax.startup.promise) {
  MathJax.startup.promise.then(report, report);
} else {
  report();
}
"""


@pytest.fixture(scope="module")
def maths_page(tmp_path_factory):
    """Pages of the reference with maths and code (the answers' API page, with the guide's first
    formula, and the guide itself), built with the reference's own configuration: ``(html file
    of the answers' page, site folder)``."""
    pytest.importorskip("sphinx", reason="Sphinx is in the test and docs extras")
    source = tmp_path_factory.mktemp("reference-src")
    guide = (REFERENCE / "guide.rst").read_text()
    first = re.search(r":math:`[^`]+`", guide)[0]
    (source / "index.rst").write_text("Maths\n=====\n\nThe guide's plant, " + first + ".\n\n.. toctree::\n\n   guide\n\n"
                                      + (REFERENCE / "api" / "answers.rst").read_text().split("\n", 3)[3])
    (source / "guide.rst").write_text(guide)
    (source / "guide").symlink_to(GUIDE)
    site = tmp_path_factory.mktemp("reference-site")
    proc = python("-m", "sphinx", "-q", "-b", "html", "-c", str(REFERENCE), str(source), str(site), timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return site / "index.html", site


def _maths_seen(browser, page: Path) -> dict:
    browser.get(page.as_uri())
    return browser.execute_async_script(MATHJAX_PROBE)


def test_the_references_maths_renders_in_chromium_with_no_network(maths_page, browser):
    page, site = maths_page
    html = page.read_text()
    assert "cdn.jsdelivr.net" not in html and "_static/mathjax/tex-chtml.js" in html  # MathJax from the site itself
    assert (site / "_static" / "mathjax" / "tex-chtml.js").is_file()
    assert "A student types" in html and "The notes print" in html  # the notation table, read by the program
    seen = _maths_seen(browser, page)
    assert seen["loaded"] and seen["formulas"] >= 2, seen
    assert seen["typeset"] == seen["shown"] >= seen["formulas"] and not seen["raw"], seen


#: Each block of code wider than its column (it would be cut, or need a scroll bar).
CODE_PROBE = """
return [...document.querySelectorAll('pre')].filter(p => p.scrollWidth > p.clientWidth + 1)
  .map(p => p.innerText.split('\\n').reduce((a, b) => a.length >= b.length ? a : b));
"""


def _wide_code(browser, page: Path, width: int) -> list:
    browser.set_window_size(width, 1000)
    browser.get(page.as_uri())
    return browser.execute_script(CODE_PROBE)


def test_no_line_of_the_references_code_is_cut_at_1200_px(maths_page, browser):
    page, site = maths_page
    assert (site / "guide.html").read_text().count("highlight-python") > 5  # the guide's listings are there
    for html in (site / "guide.html", page):
        assert _wide_code(browser, html, 1200) == [], html.name


def test_the_code_probe_finds_a_line_that_is_cut(maths_page, browser, tmp_path):
    page, site = maths_page
    broken = tmp_path / "site"
    shutil.copytree(site, broken)
    (broken / "_static" / "reference.css").write_text("")  # the theme's rule alone: long lines scroll
    assert _wide_code(browser, broken / "guide.html", 1200)


def test_the_maths_probe_sees_raw_tex_where_mathjax_cannot_load(maths_page, browser, tmp_path):
    """The probe fails a page whose MathJax does not load (as a CDN's does offline)."""
    page, site = maths_page
    broken = tmp_path / "site"
    shutil.copytree(site, broken)
    shutil.rmtree(broken / "_static" / "mathjax")
    seen = _maths_seen(browser, broken / page.name)
    assert not seen["loaded"] and seen["typeset"] == 0 and seen["raw"], seen
