"""The lecture notes: every format built, reproducible to the byte, checked against a fresh build,
and looked at the way a reader does (a browser, a TeX run, a notebook kernel)."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from controlproofs import cli, notes, notes_folder, pages
from controlproofs.registry import find_claims
from controlproofs.topics import topics

TEXT_FORMATS = "md,html,tex,ipynb"
ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def built(tmp_path_factory) -> Path:
    """The notes in every text format, built once for this module."""
    out = tmp_path_factory.mktemp("notes") / "notes"
    assert cli.main(["notes", "--out", str(out), "--format", TEXT_FORMATS]) == 0
    return out


@pytest.fixture(scope="module")
def data():
    return notes.collect()[0]


# --- what a build writes -------------------------------------------------------------------------


def test_one_page_per_topic_in_every_format_and_an_index(built):
    names = [pages.page_name(t["slug"]) for t in topics()]
    assert len(names) == 16 and len(set(names)) == 16
    for name in names:
        for path in (f"{name}.md", f"{name}.html", f"notebooks/{name}.ipynb"):
            assert (built / path).is_file(), path
    for path in ("index.md", "index.html", "notes.tex", "preamble.tex", notes.MANIFEST):
        assert (built / path).is_file(), path


def test_every_topic_has_a_figure_in_svg_and_pdf(built, data):
    for t in data["topics"]:
        assert t["figures"], f"{t['slug']} has no figure"
        for f in t["figures"]:
            assert (built / "figures" / f"{f['file']}.svg").read_bytes().startswith(b"<?xml")
            assert (built / "figures" / f"{f['file']}.pdf").read_bytes().startswith(b"%PDF")


def test_a_page_carries_the_loop_steps_quantities_verdicts_region_audit_and_references(built):
    page = (built / "first-order--pd.md").read_text()
    claim = find_claims(["first-order/pd/ultimate-bound"])[0]
    for needle in ("## The loop", "**PD law**", "**Closed loop**", "### `first-order/pd/ultimate-bound`",
                   "**Derivation**", "**Quantities**", "**Admissible region:**", "Where the lecture is imprecise",
                   "**References:**", "tolerance", "5 draws, seed 0", "figures/first-order--pd.svg"):
        assert needle in page, needle
    for step in claim.steps:  # every step of the proof, in order
        assert pages.md_prose(step.text) in page
    positions = [page.index(pages.md_prose(s.text)) for s in claim.steps]
    assert positions == sorted(positions)
    # the audit box says what the lecture says, the exact result, and which reading holds
    assert "does not hold" in page and "holds" in page


def test_the_index_lists_every_claim_with_its_verdicts_and_gathers_the_audits(built):
    index = (built / "index.md").read_text()
    for claim in find_claims():
        assert f"[`{claim.id}`]" in index
    assert index.count("> **Where the lecture is imprecise**") == 2  # PD bound, super-twisting tuning
    assert "seed 0, 5 draws per claim" in index and "sympy " in index


def test_markdown_maths_is_balanced_and_prose_has_no_stray_dollar(built):
    for path in built.glob("*.md"):
        text = path.read_text()
        assert text.count("$$") % 2 == 0, path.name
        outside = re.sub(r"\$\$.*?\$\$", "", text, flags=re.S)
        outside = re.sub(r"(?<!\\)\$[^$\n]+?(?<!\\)\$", "", outside)
        assert "$" not in outside.replace("\\$", ""), path.name


def test_html_is_self_contained(built):
    for path in built.glob("*.html"):
        text = path.read_text()
        assert "<script" not in text and "http://" not in text.replace('xmlns="http://www.w3.org', "")
        assert "https://" not in text
        for src in re.findall(r'src="([^"]+)"', text) + re.findall(r'href="([^"#]+)', text):
            assert (built / src).is_file(), src  # images, the stylesheet and the links between pages


def test_notebooks_are_nbformat_4_and_call_the_public_api(built):
    nbformat = pytest.importorskip("nbformat")
    for path in (built / "notebooks").glob("*.ipynb"):
        nb = nbformat.read(path, as_version=4)
        nbformat.validate(nb)
        code = "\n".join(c.source for c in nb.cells if c.cell_type == "code")
        assert "import controlproofs as cp" in code and "cp.check_claim(" in code and "cp.get_claim(" in code


# --- reproducible, checked, incremental -----------------------------------------------------------


def test_two_builds_are_byte_identical_cached_or_not(built, tmp_path, monkeypatch):
    """A fresh build (empty cache, every claim checked and figure drawn) and a cached one give
    the same bytes as the module's build."""
    monkeypatch.setenv("CONTROLPROOFS_CACHE", str(tmp_path / "cache"))
    from controlproofs import cache

    cache.clear()
    try:
        fresh = notes.render(*notes.collect(jobs=2), notes.parse_formats(TEXT_FORMATS))
        again = notes.render(*notes.collect(jobs=2), notes.parse_formats(TEXT_FORMATS))
    finally:
        cache.clear()
    assert fresh == again
    assert notes_folder.differences(fresh, built) == []


def test_check_passes_on_the_build_and_names_what_differs(built, tmp_path, capsys):
    assert cli.main(["notes", "--check", "--out", str(built)]) == 0
    assert "is up to date" in capsys.readouterr().out
    copy = tmp_path / "copy"
    shutil.copytree(built, copy)
    (copy / "first-order--p.md").write_text("edited by hand\n")
    (copy / "index.html").unlink()
    # a file an earlier build wrote (its manifest lists it) that this build no longer writes
    manifest = json.loads((copy / notes.MANIFEST).read_text())
    manifest["files"]["figures/stale.svg"] = "0" * 64
    (copy / notes.MANIFEST).write_text(json.dumps(manifest))
    (copy / "figures" / "stale.svg").write_text("<svg/>")
    (copy / "CNAME").write_text("notes.example.org\n")  # the user's own: kept, never a difference
    assert cli.main(["notes", "--check", "--out", str(copy)]) == 1
    out = capsys.readouterr().out
    assert re.search(r"changed\s+first-order--p\.md", out)
    assert re.search(r"extra\s+figures/stale\.svg", out)
    assert re.search(r"missing\s+index\.html", out)
    assert re.search(r"changed\s+manifest\.json", out) and "CNAME" not in out


def test_a_changed_statement_changes_its_topic_pages_and_the_index(data):
    files = notes.render(data, notes.collect()[1], notes.FORMATS)
    edited = json.loads(json.dumps(data))
    edited["topics"][1]["claims"][0]["statement"] = "the P closed loop is v' = -2 k_p v + d"
    changed = {path for status, path in notes_folder.differences(notes.render(edited, notes.collect()[1], notes.FORMATS),
                                                          _as_folder(files))}
    assert {"first-order--p.md", "first-order--p.html", "notebooks/first-order--p.ipynb", "notes.tex", "index.md",
            "index.html", notes.MANIFEST} <= changed
    assert not any(p.startswith("double-integrator") for p in changed)


def _as_folder(files: dict) -> Path:
    import tempfile

    folder = Path(tempfile.mkdtemp())
    for path, body in files.items():
        (folder / path).parent.mkdir(parents=True, exist_ok=True)
        (folder / path).write_bytes(body)
    return folder


@pytest.mark.skipif(shutil.which("git") is None, reason="needs git to copy the sources")
def test_check_fails_after_a_derivations_statement_is_edited(built, tmp_path):
    """End to end, as a contributor meets it: edit a derivation's statement in a copy of the sources
    and ``notes --check`` against the notes built from the unedited ones exits 1 naming the files."""
    package = tmp_path / "site" / "controlproofs"
    shutil.copytree(ROOT / "src" / "controlproofs", package, ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(ROOT / "derivations", package / "derivations", ignore=shutil.ignore_patterns("__pycache__"))
    source = package / "derivations" / "first_order" / "p.py"
    text = source.read_text()
    assert "a constant d is not rejected: v -> d/k_p" in text
    source.write_text(text.replace("a constant d is not rejected: v -> d/k_p", "a constant d is not rejected: v -> d/k_p!"))
    env = dict(os.environ, PYTHONPATH=str(tmp_path / "site"), CONTROLPROOFS_CACHE=str(tmp_path / "cache"))
    proc = subprocess.run([sys.executable, "-m", "controlproofs.cli", "notes", "--check", "--out", str(built)],
                          capture_output=True, text=True, env=env, cwd=tmp_path, timeout=600)
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert "first-order--p.md" in proc.stdout and "index.md" in proc.stdout
    assert "double-integrator" not in proc.stdout


def test_an_interrupted_write_leaves_the_previous_notes_whole(built, tmp_path):
    out = tmp_path / "notes"
    shutil.copytree(built, out)
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}

    class Boom(dict):
        def items(self):
            yield "index.md", b"half"
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        notes_folder.write(Boom(), out)
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before
    assert [p.name for p in tmp_path.iterdir()] == ["notes"]  # no partial folder left behind


@pytest.mark.parametrize("argv,message", [
    (["--format", "md,docx"], "choose from md, html, tex, pdf, ipynb"),
    (["--format", ","], "choose from"),
    (["--jobs", "0"], "--jobs 0"),
    (["--draws", "0"], "draws"),
])
def test_bad_options_are_refused_before_any_work(argv, message, tmp_path, capsys):
    assert cli.main(["notes", "--out", str(tmp_path / "n"), *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "n").exists()


def test_a_folder_that_is_not_notes_is_never_replaced(tmp_path, capsys):
    (tmp_path / "thesis.tex").write_text("precious")
    assert cli.main(["notes", "--out", str(tmp_path)]) == 2
    assert "not a notes folder" in capsys.readouterr().err
    assert (tmp_path / "thesis.tex").read_text() == "precious"
    (tmp_path / "file").write_text("x")
    assert cli.main(["notes", "--out", str(tmp_path / "file")]) == 2
    assert cli.main(["notes", "--check", "--out", str(tmp_path / "nothing")]) == 2


# --- what a reader sees ----------------------------------------------------------------------------


def _browser():
    webdriver = pytest.importorskip("selenium.webdriver", reason="selenium is not installed")
    from selenium.webdriver.chrome.service import Service

    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    driver = shutil.which("chromedriver")
    if not chromium or not driver:
        pytest.skip("headless Chromium is not installed (Debian: chromium, chromium-driver)")
    options = webdriver.ChromeOptions()
    options.binary_location = chromium
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1200,1000",
                "--allow-file-access-from-files"):
        options.add_argument(arg)
    return webdriver.Chrome(service=Service(driver), options=options)


PROBE = """
const maths = [...document.querySelectorAll('math')];
const empty = maths.filter(m => { const b = m.getBoundingClientRect(); return !(b.width > 0 && b.height > 0); });
const images = [...document.images];
return {maths: maths.length, empty: empty.length, images: images.length,
        broken: images.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.src),
        text: document.body.innerText};
"""


@pytest.mark.parametrize("page", ["index.html", "first-order--pd.html", "double-integrator--twisting.html"])
def test_html_maths_renders_and_images_load_in_chromium(built, page, tmp_path):
    browser = _browser()
    try:
        browser.get((built / page).as_uri())
        seen = browser.execute_script(PROBE)
        browser.save_screenshot(str(tmp_path / f"{page}.png"))
    finally:
        browser.quit()
    assert seen["maths"] > 0 and seen["empty"] == 0
    assert seen["broken"] == []
    if page != "index.html":
        assert seen["images"] >= 1
    for raw in ("$", "\\frac", "\\dot", "&InvisibleTimes;", "&#x", "piecewise"):
        assert raw not in seen["text"], raw


def _tex():
    engine = notes.tex_engine()
    if engine is None:
        pytest.skip("no TeX engine (Debian: texlive-latex-recommended, latexmk)")
    return engine


def test_the_latex_compiles_with_one_section_per_topic_and_nothing_overfull(built):
    engine = _tex()
    files = {str(p.relative_to(built)): p.read_bytes() for p in built.rglob("*") if p.is_file()}
    pdf, log = notes.compile_pdf(files, engine)
    assert pdf.startswith(b"%PDF") and "Output written on notes.pdf" in log
    widths = [float(w) for w in re.findall(r"Overfull \\hbox \(([\d.]+)pt too wide\)", log)]
    assert all(w <= 20 for w in widths), widths
    if shutil.which("pdftotext"):
        text = subprocess.run(["pdftotext", "-", "-"], input=pdf, capture_output=True, check=True).stdout.decode()
        for number, t in enumerate(topics(), 1):
            assert re.search(rf"^{number}\s+{re.escape(t['slug'])}\s*$", text, re.M), t["slug"]


@pytest.mark.parametrize("cid", ["first-order/pd/ultimate-bound", "double-integrator/super-twisting",
                                 "actuator/bandwidth-double-integrator"])
def test_derive_latex_is_a_fragment_that_compiles_in_the_preamble(cid, tmp_path, capsys):
    engine = _tex()
    assert cli.main(["derive", cid, "--format", "latex"]) == 0
    fragment = capsys.readouterr().out
    for needle in ("Admissible region", "Quantities", "Derivation"):
        assert needle in fragment
    (tmp_path / "preamble.tex").write_text(pages.TEX_PREAMBLE)
    (tmp_path / "claim.tex").write_text("\\input{preamble}\n\\begin{document}\n" + fragment + "\\end{document}\n")
    command = [engine[0], *[a for a in engine[1:] if a != "-pdf"]] if engine[0] == "pdflatex" else engine
    proc = subprocess.run(command + ["claim.tex"], cwd=tmp_path, capture_output=True, text=True, timeout=300,
                          stdin=subprocess.DEVNULL)
    assert proc.returncode == 0, proc.stdout[-3000:]
    log = (tmp_path / "claim.log").read_text(errors="replace")
    assert not re.search(r"^! ", log, re.M)
    assert all(float(w) <= 20 for w in re.findall(r"Overfull \\hbox \(([\d.]+)pt", log))


def test_a_generated_notebook_runs_and_shows_the_verdicts(built):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    pytest.importorskip("ipykernel")
    nb = nbformat.read(built / "notebooks" / "first-order--p.ipynb", as_version=4)
    nbclient.NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(built)}}).execute()
    shown = json.dumps([o for c in nb.cells if c.cell_type == "code" for o in c.outputs])
    assert shown.count("symbolic proved") >= 3  # the three claims of first-order/p
    assert "numeric passed" in shown
    assert '"output_type": "error"' not in shown


# --- maths typeset for a reader -------------------------------------------------------------------


def test_every_expression_of_every_claim_is_well_formed_mathml_with_no_named_entities():
    from controlproofs.typeset import mathml

    for claim in find_claims():
        exprs = [s.expr for s in claim.steps if s.expr is not None] + [claim.region]
        exprs += [q.derived for q in claim.quantities] + [q.claimed for q in claim.quantities]
        for expr in exprs:
            element = mathml(expr, display=True)
            ET.fromstring(element)  # parses as XML: no &InvisibleTimes;, no raw <
            assert not re.search(r"&[A-Za-z]+;", element.replace("&lt;", "").replace("&gt;", "").replace("&amp;", ""))
            assert "piecewise" not in element and ">dot<" not in element and "mfenced" not in element


def test_mathml_dots_rates_draws_piecewise_as_cases_and_escapes_relations():
    import sympy as sp

    from controlproofs.typeset import latex, mathml

    v_dot, x1_dot, x = sp.Symbol("v_dot"), sp.Symbol("x1_dot"), sp.Symbol("x", real=True)
    assert '<mover accent="true"><mi>v</mi>' in mathml(v_dot)
    assert "<msub><mover" in mathml(x1_dot) and latex(x1_dot) == r"\dot{x}_{1}"
    cases = mathml(sp.Piecewise((1, x > 0), (0, True)))
    assert "<mo>{</mo><mtable" in cases and "otherwise" in cases
    assert "&lt;" in mathml(x < 1) and "&#x2260;" in mathml(sp.Ne(x, 1))
    assert "<mo>&#x2212;</mo>" in mathml(-x + 1)


def test_jupyter_shows_claims_verdicts_answers_and_results():
    import controlproofs as cp
    import controlproofs.views  # noqa: F401  (what a notebook session imports on the first name it uses)

    claim = cp.get_claim("first-order/p/ultimate-bound")
    assert "<math" in claim._repr_html_() and "$$" in claim._repr_latex_()
    verdict = cp.check_claim(claim, draws=2)
    assert "symbolic proved" in verdict._repr_html_() and "<math" in verdict._repr_html_()
    assert r"\begin{aligned}" in verdict._repr_latex_()
    answer = cp.check_answer(claim, "bound", "D/(2*k_p)")
    assert "WRONG" in answer._repr_html_()
    result = cp.bound_ultimate(cp.get_claim("first-order/p/closed-loop").loop, sp_symbol("D"))
    assert "<math" in result._repr_html_() and "$$" in result._repr_latex_()


def sp_symbol(name):
    import sympy as sp

    return sp.Symbol(name, positive=True)


def test_error_bounds_are_coarse_and_stable():
    assert pages.error_bound(2.2e-10) == "<= 5e-10"
    assert pages.error_bound(2.0000000001e-10) == "<= 2e-10"
    assert pages.error_bound(0.9) == "<= 1" and pages.error_bound(1.5) == "<= 2"
    assert pages.error_bound(3e-16) == pages.error_bound(0.0) == "< 1e-12"
    assert pages.error_bound(None) == "n/a"
