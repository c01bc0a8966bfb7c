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
import sympy as sp
import textbook

from controlproofs import cli, notes, notes_folder
from controlproofs.outline import topics
from controlproofs.prose import forms
from controlproofs.registry import find_claims
from controlproofs.writers import common, html as html_writer, latex, markdown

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
    names = [common.page_name(t["slug"]) for t in topics()]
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
    for needle in ("## The loop", "**PD law**", "Substitute the law into the plant", "### Ultimate bound", "`first-order/pd/ultimate-bound`",
                   "**Derivation**", "**Quantities**", "**Admissible region:**", "Where the lecture is imprecise",
                   "**References:**", "simulated within", "5 draws, seed 0", "figures/first-order--pd.svg"):
        assert needle in page, needle
    for step in claim.steps:  # every step of the proof, in order
        assert markdown.md_text(forms(step.text)) in page
    positions = [page.index(markdown.md_text(forms(s.text))) for s in claim.steps]
    assert positions == sorted(positions)
    # the audit box says what the lecture says, the exact result, and which reading holds
    assert "Does not hold:" in page and "Holds:" in page


def test_the_index_lists_every_claim_with_its_verdicts_and_gathers_the_audits(built):
    index = (built / "index.md").read_text()
    for claim in find_claims():
        assert f"`{claim.id}`" in index
    assert index.count("> **Where the lecture is imprecise**") == 2  # PD bound, super-twisting tuning
    assert "seed 0, 5 draws per claim" in index
    # the pages do not depend on the machine: no library versions, no error digits
    assert not re.search(r"sympy \d|numpy|max error|[0-9]e-1[0-9]", index, re.I)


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
    edited["topics"][1]["claims"][0]["statement"] = forms("the P closed loop is $v' = -2 k_p v + d$")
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


def _edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert text.count(old) == 1, old
    path.write_text(text.replace(old, new))


def test_check_fails_on_a_changed_statement_step_or_figure_and_on_nothing_else(built, tmp_path):
    """End to end, as a contributor meets it, on what stands for another machine (another hash
    seed, BLAS thread count and an empty cache folder): in a copy of the sources, change a
    statement, a step of a derivation and a figure's content, all in ``first-order/p``, and
    ``notes --check`` against the notes built from the unedited ones exits 1 naming exactly those
    files: every other file of the fresh build is the module's. Run again, from the cache it
    filled, it gives the same answer: a cached build is the fresh one."""
    package = tmp_path / "site" / "controlproofs"
    shutil.copytree(ROOT / "src" / "controlproofs", package, ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(ROOT / "derivations", package / "derivations", ignore=shutil.ignore_patterns("__pycache__"))
    p = package / "derivations" / "first_order" / "p.py"
    _edit(p, "a constant $d$ is not rejected: $v -> d/k_p$", "a constant $d$ is not rejected: $v -> d/k_p$ (!)")
    _edit(package / "analysis" / "bounds.py", "Split off the fraction", "Split off a fraction")  # first-order/p only
    _edit(p, 'params = {"k_p": 2.0, "D": 1.0}', 'params = {"k_p": 2.0, "D": 1.1}')  # the curves move, not the words
    env = dict(os.environ, PYTHONPATH=str(tmp_path / "site"), CONTROLPROOFS_CACHE=str(tmp_path / "cache"),
               PYTHONHASHSEED="4321", OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    proc = subprocess.run([sys.executable, "-m", "controlproofs.cli", "notes", "--check", "--out", str(built),
                           "--format", TEXT_FORMATS], capture_output=True, text=True, env=env, cwd=tmp_path, timeout=600)
    assert proc.returncode == 1, proc.stdout + proc.stderr
    changed = set(re.findall(r"changed\s+(\S+)", proc.stdout))
    assert {"first-order--p.md", "first-order--p.html", "index.md", "figures/first-order--p.svg",
            "figures/first-order--p.pdf"} <= changed, proc.stdout
    page = (built / "first-order--p.md").read_text()
    assert "Split off the fraction" in page  # the step's words are what changed the page
    # nothing else: the machine's hash seed, BLAS and cache do not decide
    assert not [path for path in changed if "first-order--p" not in path and path not in
                ("index.md", "index.html", "notes.tex", notes.MANIFEST)], proc.stdout
    again = subprocess.run(proc.args, capture_output=True, text=True, env=env, cwd=tmp_path, timeout=600)
    assert (again.returncode, again.stdout) == (proc.returncode, proc.stdout), again.stdout + again.stderr



def test_a_pdf_drawn_again_from_noisy_data_is_the_same_figure_and_one_whose_point_moves_is_not():
    """As another machine draws it: the curve's last digits differ, so do the compressed stream's
    bytes and its length (which matplotlib writes as an object of its own); the figure does not."""
    import numpy as np
    from matplotlib.figure import Figure

    from controlproofs.plotting import figure_bytes

    xs = np.linspace(0.0, 1.0, 50)
    ys = np.sin(3 * xs)

    def pdf(curve):
        fig = Figure(figsize=(3, 2))
        fig.add_subplot().plot(xs, curve)
        return figure_bytes(fig, "pdf")

    body, noisy = pdf(ys), pdf(ys * (1 + 1e-7) + 1e-9)
    moved = pdf(np.where(np.arange(xs.size) == 25, ys + 0.05, ys))
    lengths = re.compile(rb"\n\d+ 0 obj\n(\d+)\nendobj")
    assert lengths.findall(body) != lengths.findall(noisy)  # the streams' own lengths differ
    assert notes_folder.same_file("figures/curve.pdf", body, noisy)
    assert not notes_folder.same_file("figures/curve.pdf", body, moved)

def test_a_figure_is_the_same_under_rounding_noise_and_differs_when_a_curve_moves(built):
    for name in ("figures/first-order--pd.svg", "figures/first-order--pd.pdf"):
        body = (built / name).read_bytes()  # the module's build writes both (md and tex)
        if name.endswith(".pdf"):
            import zlib

            # the same drawing, compressed at another level: other bytes, the same figure
            def recompress(m):
                try:
                    return b"stream\n" + zlib.compress(zlib.decompress(m.group(1)), 1) + b"\nendstream"
                except zlib.error:
                    return m.group(0)

            recompressed = re.sub(rb"stream\r?\n(.*?)\r?\nendstream", recompress, body, flags=re.S)
            assert recompressed != body and notes_folder.same_file(name, body, recompressed)
            continue
        numbers = list(re.finditer(rb"-?\d+\.\d+", body))
        noisy, moved = bytearray(body), bytearray(body)
        for m in reversed(numbers):  # another BLAS: the last digits of every coordinate
            noisy[m.start():m.end()] = b"%.6f" % (float(m.group()) * (1 + 1e-9) + 1e-7)
        m = numbers[len(numbers) // 2]
        moved[m.start():m.end()] = b"%.6f" % (float(m.group()) + 0.5)  # one point of one curve, half a point away
        assert bytes(noisy) != body and notes_folder.same_file(name, body, bytes(noisy))
        assert not notes_folder.same_file(name, body, bytes(moved))
    manifest = json.loads((built / notes.MANIFEST).read_text())
    other = dict(manifest, built_with={"numpy": "0.0"})  # another machine's library versions
    assert notes_folder.same_file(notes.MANIFEST, json.dumps(manifest).encode(), json.dumps(other).encode())
    other = dict(manifest, settings=dict(manifest["settings"], seed=1))
    assert not notes_folder.same_file(notes.MANIFEST, json.dumps(manifest).encode(), json.dumps(other).encode())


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


PROBE = """
const maths = [...document.querySelectorAll('math')];
const empty = maths.filter(m => { const b = m.getBoundingClientRect(); return !(b.width > 0 && b.height > 0); });
const images = [...document.images];
const prose = document.body.cloneNode(true);  // the words a reader reads: no maths, no code, no ids
prose.querySelectorAll('code, .id, nav').forEach(e => e.remove());
prose.querySelectorAll('math').forEach(e => e.replaceWith('M'));
document.body.appendChild(prose); prose.style.position = 'absolute';
const words = prose.innerText; prose.remove();
const figures = images.map(i => ({src: i.src, width: i.getBoundingClientRect().width,
                                  column: i.closest('main').getBoundingClientRect().width}));
return {maths: maths.length, empty: empty.length, images: images.length,
        broken: images.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.src),
        text: document.body.innerText, prose: words, figures: figures};
"""

#: What maths written as code looks like in a sentence: an arrow or an operator spelled in ASCII,
#: a name with an underscore, Python's power, a one-tuple, a solver's name.
ASCII_MATHS = re.compile(r"->|\*\*|\^|<=|>=|!=|==|\b[A-Za-z]+_[A-Za-z0-9]+\b|\bsqrt\(|\bAbs\(|\bdsolve\b|,\s*\)"
                         r"|\biff\b|\btranscript\b|\b[A-Za-z]\w*'\s*=|\(\s|\s\)|\b\d+/[(a-z]")


def ascii_maths(text: str) -> list:
    """The pieces of ``text`` that are maths typed as code, not typeset."""
    return [text[max(0, m.start() - 20):m.end() + 20] for m in ASCII_MATHS.finditer(text)]


@pytest.mark.parametrize("written", ["u_fb = -k_p v - k_d v'", "tau -> 0", "( 0 = -k_d x_2 - k_p x_1 , )",
                                     "d(q^2)/dd_1 = -a_2/a_1**2", "t1 = -v0/a_1", "the law uses v_dot",
                                     "Its solution (dsolve):", "of order tau^", "s ( k_d + 1 )", "scaled by 1/(1 + k_d)",
                                     "the transcript's law"])
def test_the_text_probe_finds_maths_written_as_code(written):
    assert ascii_maths(f"A sentence where {written} is written.")


def test_the_pages_print_maths_as_a_textbook_does_and_steps_read_as_a_proof(built):
    """Each page, read as a reader reads it: polynomials in s in descending, collected powers, a
    decay as a factor, every step with its left-hand side, sentences, labels and the loop once."""
    pages = sorted(built.glob("*.md"))
    assert len(pages) > 10
    for page in pages:
        assert textbook.page_faults(page.read_text()) == [], page.name
    for page in sorted(built.glob("*.html")):
        assert textbook.mathml_reciprocal_exponentials(page.read_text()) == [], page.name


FAULTY = {
    "polynomial not in descending, collected powers of s": ["k_{p} + s \\left(k_{d} + 1\\right)", "k_{d} s + k_{p} + s",
                                                             "J s^{2} + K k_{p} + s \\left(K k_{d} + b\\right)"],
    "a decay written as 1/e^": ["\\frac{x_{1,0}}{e^{\\frac{k_{p} t}{k_{d}}}}"],
    "a minus written as a factor (-1)": ["\\sqrt{\\frac{2 x_{1}}{\\left(-1\\right) a_{2}}}"],
}


@pytest.mark.parametrize("kind,display", [(k, d) for k, ds in FAULTY.items() for d in ds])
def test_the_textbook_probe_finds_maths_out_of_form(kind, display):
    page = f"1. The characteristic polynomial is\n\n   $$\n   {display}\n   $$\n"
    assert [k for k, _ in textbook.page_faults(page)] == [kind]


def _page(*steps_, loop=True):
    body = "".join(f"{i}. {text}\n" + (f"\n   $$\n   {math}\n   $$\n" if math else "") + "\n"
                   for i, (text, math) in enumerate(steps_, 1))
    return ("## The loop\n\n" if loop else "") + body + "\n## Claims\n"


@pytest.mark.parametrize("page,kind", [
    (_page(("Substitute the law into the plant:", "\\left[\\begin{matrix}x_{2}\\\\d - k_{1} x_{1}\\end{matrix}\\right]")),
     "a bare column vector, no left-hand side"),
    (_page(("The plant:", "\\dot{v} = u"), ("so every trajectory tends to this equilibrium.", None)),
     "a step that begins mid-sentence"),
    (_page(("The DC motor servo:", "\\dot{\\theta} = w"), ("The DC motor servo:", "\\dot{w} = u")), "two steps under one label"),
    (_page(("Substitute the law into the plant:", "\\dot{v} = - k v"), ("Closed loop", "\\dot{v} = - k v")),
     "the loop shown twice"),
])
def test_the_textbook_probe_finds_steps_that_do_not_read_as_a_proof(page, kind):
    assert kind in [k for k, _ in textbook.page_faults(page)]


def test_the_textbook_probe_passes_a_textbook_page():
    page = _page(("The DC motor servo:", "\\left[\\begin{matrix}\\dot{\\theta}\\\\\\dot{w}\\end{matrix}\\right] = "
                  "\\left[\\begin{matrix}w\\\\u\\end{matrix}\\right]"),
                 ("Its characteristic polynomial is", "J s^{2} + \\left(b + K k_{d}\\right) s + K k_{p}"),
                 ("The decay:", "x_{1,0} e^{- k_{p} t / k_{d}}"), ("The transfer function is", "\\frac{1}{s^{2} + 3 s + 2}"))
    assert textbook.page_faults(page) == []
    assert textbook.mathml_reciprocal_exponentials("<math><mfrac><mi>x</mi><msup><mi>e</mi><mi>t</mi></msup></mfrac></math>")


def _mathml_reading(expr) -> str:
    """MathML as a reader reads it: the symbols and operators in order, brackets kept."""
    from controlproofs.typeset import mathml_body

    body = mathml_body(expr).replace("&#x2212;", "-").replace("&#x2062;", " ")
    return re.sub(r"\s+", " ", re.sub(r"<[^>]+>", " ", body)).strip()


def test_the_typesetter_prints_a_polynomial_in_s_descending_and_collected_and_a_decay_as_a_factor():
    from controlproofs.typeset import latex

    s, k_d, k_p, J, b, K, r, t, a, x = sp.symbols("s k_d k_p J b K r t a x")
    assert latex(k_d * s + k_p + s) == r"\left(1 + k_{d}\right) s + k_{p}"
    assert _mathml_reading(k_d * s + k_p + s) == "( 1 + k d ) s + k p"
    servo = J * s**2 + K * k_p + s * (K * k_d + b)
    assert latex(servo) == r"J s^{2} + \left(b + K k_{d}\right) s + K k_{p}"
    assert _mathml_reading(servo) == "J s 2 + ( b + K k d ) s + K k p"
    assert latex(s**3 + 2 * k_p * s**2 - s**2 + 4) == r"s^{3} + \left(2 k_{p} - 1\right) s^{2} + 4"
    assert latex(s * (s + 1)) == r"s \left(s + 1\right)"  # a product stays as it is
    assert latex(sp.exp(-a * (t - r))) == r"e^{- a \left(t - r\right)}"
    decay = x * sp.exp(-k_p * t / k_d)
    assert latex(decay) == r"x e^{- k_{p} t / k_{d}}"
    assert _mathml_reading(decay).startswith("x e -") and "<mfrac><mi>x</mi>" not in mathml_body_of(decay)
    lam = sp.Symbol("lambda")
    assert latex(lam**2 + k_d * lam + k_p) == r"\lambda^{2} + k_{d} \lambda + k_{p}"  # an eigenvalue's polynomial too
    assert latex(x**2 + k_d * x + k_p) == r"k_{d} x + k_{p} + x^{2}"  # any other sum in SymPy's order


def test_a_power_written_in_prose_stays_a_power_in_its_place():
    from controlproofs.prose import forms

    (maths,) = [p for p in forms("is $G(s) = C (s I - A)^(-1) B$:")["parts"] if "latex" in p]
    assert maths["latex"] == r"G{\left(s \right)} = C \left(s I - A\right)^{-1} B"
    reading = re.sub(r"\s+", " ", re.sub(r"<[^>]+>", " ", maths["mathml"].replace("&#x2212;", "-").replace("&#x2062;", " ")))
    assert reading.split("=")[1].split() == ["C", "(", "s", "I", "-", "A", ")", "-", "1", "B"]
    ET.fromstring(f"<math>{maths['mathml']}</math>")
    assert "<mfrac>" not in maths["mathml"]
    (division,) = [p for p in forms("scaled by $1/(1 + k_d)$")["parts"] if "latex" in p]
    assert division["latex"] == r"\frac{1}{1 + k_{d}}"  # a division stays a fraction


def mathml_body_of(expr) -> str:
    from controlproofs.typeset import mathml_body

    return mathml_body(expr)


def test_the_text_probe_passes_sentences():
    assert ascii_maths("The lecture's words hold (at equal decay rate): the symbols' assumptions, 5 draws.") == []


@pytest.mark.parametrize("page", ["index.html", "first-order--pd.html", "double-integrator--twisting.html"])
def test_html_maths_renders_and_images_load_in_chromium(built, page, browser, tmp_path):
    browser.get((built / page).as_uri())
    seen = browser.execute_script(PROBE)
    browser.save_screenshot(str(tmp_path / f"{page}.png"))
    assert seen["maths"] > 0 and seen["empty"] == 0
    assert seen["broken"] == []
    if page != "index.html":
        assert seen["images"] >= 1
    for raw in ("$", "\\frac", "\\dot", "&InvisibleTimes;", "&#x", "piecewise"):
        assert raw not in seen["text"], raw
    assert ascii_maths(seen["prose"]) == []
    for f in seen["figures"]:  # a figure fills the column, to be read at page width
        assert f["width"] >= 0.95 * f["column"] - 40, f


def _tex():
    engine = notes.tex_engine()
    if engine is None:
        pytest.skip("no TeX engine (Debian: texlive-latex-recommended, latexmk)")
    return engine


@pytest.fixture(scope="module")
def pdf(built) -> bytes:
    engine = _tex()
    files = {str(p.relative_to(built)): p.read_bytes() for p in built.rglob("*") if p.is_file()}
    pdf, log = notes.compile_pdf(files, engine)
    assert pdf.startswith(b"%PDF") and "Output written on notes.pdf" in log
    widths = [float(w) for w in re.findall(r"Overfull \\hbox \(([\d.]+)pt too wide\)", log)]
    assert all(w <= 20 for w in widths), widths
    return pdf


def test_the_latex_compiles_with_one_section_per_topic_and_nothing_overfull(pdf, data):
    if not shutil.which("pdftotext"):
        pytest.skip("needs pdftotext (Debian: poppler-utils)")
    text = _norm(subprocess.run(["pdftotext", "-", "-"], input=pdf, capture_output=True, check=True).stdout.decode())
    for number, t in enumerate(data["topics"], 1):  # the contents list every topic by its title
        assert f"{number}{_norm(t['title']['plain'])}" in text, t["slug"]


def _norm(text: str) -> str:
    """Text as compared across a PDF's typesetting: letters and digits only (maths sets its own spaces)."""
    return re.sub(r"[^0-9a-z]", "", text.lower())


_PAGE = re.compile(r'<page width="[\d.]+" height="([\d.]+)">(.*?)</page>', re.S)
_LINE = re.compile(r'<line xMin="[\d.]+" yMin="([\d.]+)" xMax="[\d.]+" yMax="([\d.]+)">(.*?)</line>', re.S)
_WORD = re.compile(r"<word [^>]*>(.*?)</word>", re.S)


def pdf_pages(pdf: bytes) -> list:
    """Every page of a PDF as ``(height, [(top, bottom, text), ...])``, its lines top to bottom, the
    page number left out (poppler's ``pdftotext -bbox-layout``)."""
    import html

    layout = subprocess.run(["pdftotext", "-bbox-layout", "-", "-"], input=pdf, capture_output=True,
                            check=True).stdout.decode()
    out = []
    for height, body in _PAGE.findall(layout):
        lines = sorted((float(y0), float(y1), html.unescape(" ".join(_WORD.findall(words))))
                       for y0, y1, words in _LINE.findall(body))
        out.append((float(height), [line for line in lines if not re.fullmatch(r"\d+", line[2])]))
    return out


def layout_faults(pages: list, data: dict) -> list:
    """What a reader of the PDF would see as a fault of layout: a heading alone at the foot of a
    page, a page of a topic left more than half blank, a figure outside its topic's section."""
    headings = {_norm(t["section"]["plain"]) for t in data["topics"] if t["section"]}
    headings |= {_norm(w) for w in ("The loop", "Closed loop", "Derivation", "Quantities")}
    for t in data["topics"]:  # a heading's number and id may stand on lines of their own
        headings |= {_norm(t["title"]["plain"]) + _norm(t["slug"]), _norm(t["title"]["plain"]), _norm(t["slug"])}
        headings |= {x for c in t["claims"] for x in (_norm(c["heading"]) + _norm(c["id"]), _norm(c["heading"]),
                                                      _norm(c["id"]))}
    faults = []
    def opens(text: str, t: dict) -> bool:
        return re.sub(r"^\d+", "", _norm(text)) in (_norm(t["title"]["plain"]), _norm(t["title"]["plain"]) + _norm(t["slug"]))

    # the front matter (contents, the claims, the audits, the build settings) ends a page of its own
    first = 1 + next((i for i, (_, lines) in enumerate(pages) for line in lines if _norm(line[2]) == "buildsettings"), -1)
    top = min(lines[0][0] for _, lines in pages if lines)
    bottom = max(lines[-1][1] for _, lines in pages if lines)
    for i, (_, lines) in enumerate(pages):
        if not lines:
            continue
        # the page's last line, and its last two (a heading that wraps), without a heading's number
        ends = [lines[-1][2]] + ([lines[-2][2] + lines[-1][2]] if len(lines) > 1 else [])
        if i >= first and headings & {re.sub(r"^\d+", "", _norm(text)) for text in ends}:
            faults.append(f"page {i + 1} ends with the heading {lines[-1][2]!r}")
        if first <= i < len(pages) - 1 and (lines[-1][1] - top) / (bottom - top) < 0.5:
            faults.append(f"page {i + 1} is more than half blank")
    # where each topic begins and where each figure's caption stands, as (page, height on it)
    # a long title wraps: its heading is one line or two
    starts = [next(((i, lines[j][0]) for i, (_, lines) in enumerate(pages) if i >= first for j in range(len(lines))
                    if opens(lines[j][2], t) or (j + 1 < len(lines) and opens(lines[j][2] + lines[j + 1][2], t))), None)
              for t in data["topics"]]
    captions = {int(m.group(1)): (i, y0) for i, (_, lines) in enumerate(pages) for y0, _, text in lines
                for m in [re.match(r"Figure (\d+):", text)] if m}
    number = 0
    for k, t in enumerate(data["topics"]):
        for f in t["figures"]:
            number += 1
            at, end = captions.get(number), next((s for s in starts[k + 1:] if s), (len(pages), 0))
            if starts[k] is None or at is None or not starts[k] < at < end:
                faults.append(f"figure {number} ({f['name']}) is not inside its topic {t['slug']}")
    return faults


def test_the_pdf_reads_as_a_book_no_orphaned_heading_no_half_blank_page_no_stray_figure(pdf, data):
    if not shutil.which("pdftotext"):
        pytest.skip("needs pdftotext (Debian: poppler-utils)")
    assert layout_faults(pdf_pages(pdf), data) == []


def test_the_layout_check_finds_each_fault():
    data = {"topics": [{"title": {"plain": "Alpha"}, "slug": "a", "section": None, "claims": [],
                        "figures": [{"name": "a"}]},
                       {"title": {"plain": "Beta"}, "slug": "b", "section": None, "claims": [], "figures": []}]}
    page = 842.0
    good = [(page, [(60, 70, "1 Alpha a"), (100, 700, "text"), (710, 720, "Figure 1: a.")]),
            (page, [(60, 70, "2 Beta b"), (100, 760, "text")])]
    assert layout_faults(good, data) == []
    orphan = [(page, good[0][1] + [(760, 770, "The loop")]), good[1]]
    assert layout_faults(orphan, data) == ["page 1 ends with the heading 'The loop'"]
    blank = [(page, good[0][1][:1] + [(100, 200, "Figure 1: a.")]), good[1]]
    assert layout_faults(blank, data) == ["page 1 is more than half blank"]
    stray = [(page, good[0][1][:2]), (page, good[1][1] + [(770, 780, "Figure 1: a.")])]
    assert layout_faults(stray, data) == ["figure 1 (a) is not inside its topic a"]


@pytest.mark.parametrize("cid", ["first-order/pd/ultimate-bound", "double-integrator/super-twisting",
                                 "actuator/bandwidth-double-integrator"])
def test_derive_latex_is_a_fragment_that_compiles_in_the_preamble(cid, tmp_path, capsys):
    engine = _tex()
    assert cli.main(["derive", cid, "--format", "latex"]) == 0
    fragment = capsys.readouterr().out
    for needle in ("Admissible region", "Quantities", "Derivation"):
        assert needle in fragment
    (tmp_path / "preamble.tex").write_text(latex.TEX_PREAMBLE)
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
    assert shown.count("Proved; the simulation agrees") >= 3  # the three claims of first-order/p
    assert '"output_type": "error"' not in shown
    # what the page derives, a cell a step: the plant, the law, the closed loop, a run at gains to change
    code = [c for c in nb.cells if c.cell_type == "code"]
    plain = [" ".join(o.get("data", {}).get("text/plain", "") for o in c.outputs) for c in code]
    at = next(i for i, c in enumerate(code) if "loop.plant.equations()" in c.source)
    assert "Eq(v_dot, d + u_fb)" in plain[at] and "loop.law.control" in code[at + 1].source
    assert "Eq(v_dot, d - k_p*v)" in plain[at + 2] and "cp.simulate_loop(loop, gains" in code[at + 3].source
    assert code[at + 3].source.startswith("gains = {'k_p': 2.5}") and "{'v': 0.2}" in plain[at + 3]  # d/k_p at rest
    assert figure_cells_without_image(nb) == [] and any("plot_figure(" in c.source for c in nb.cells)


def figure_cells_without_image(nb) -> list:
    """The code cells that draw a figure but show no image: a reader of the notebook sees only
    ``<Figure size 560x390 with 1 Axes>`` there."""
    return [c.source for c in nb.cells if c.cell_type == "code" and "plot_figure(" in c.source
            and not any({"image/svg+xml", "image/png"} & set(o.get("data", {})) for o in c.outputs)]


def test_the_notebook_check_finds_a_figure_cell_without_an_image():
    nbformat = pytest.importorskip("nbformat")
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("plot_figure(cp.get_figure('first-order/p'))")])
    nb.cells[0].outputs = [nbformat.v4.new_output("execute_result", {"text/plain": "<Figure size 560x390 with 1 Axes>"})]
    assert figure_cells_without_image(nb) == [nb.cells[0].source]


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
    assert "Proved; the simulation agrees" in verdict._repr_html_() and "<math" in verdict._repr_html_()
    assert r"\begin{aligned}" in verdict._repr_latex_()
    answer = cp.check_answer(claim, "bound", "D/(2*k_p)")
    assert "WRONG" in answer._repr_html_()
    result = cp.bound_ultimate(cp.get_claim("first-order/p/closed-loop").loop, sp_symbol("D"))
    assert "<math" in result._repr_html_() and "$$" in result._repr_latex_()


def sp_symbol(name):
    import sympy as sp

    return sp.Symbol(name, positive=True)


def test_a_verdict_is_one_short_line_without_the_digits_of_an_error():
    """What another machine computes differently (the last digits of an error) is not on a page:
    the verdict names what was checked and the tolerance it held to."""
    c = {"passed": True, "symbolic": "proved", "numeric": {"status": "passed", "tolerance": 1e-6, "draws": 5, "seed": 0,
                                                          "max_error": 2.2e-11}}
    assert common.verdict_line(c) == "Proved; the simulation agrees (5 draws, seed 0)."
    assert common.quantity_check({"symbolic": "proved", "numeric": "passed", "tolerance": 1e-6}) == \
        "proved; simulated within 1e-06"
    assert common.verdict_word(dict(c, passed=False)) == "failed"


# --- lecture notes, not a report --------------------------------------------------------------------


def test_titles_are_the_lectures_words_with_the_id_a_small_unbroken_anchor(built, data):
    pd = (built / "first-order--pd.html").read_text()
    assert re.search(r'<h1>Proportional-derivative control of the first-order plant <a class="id"[^>]*>first-order/pd</a>',
                     pd)
    assert re.search(r"\.id \{[^}]*white-space: nowrap", (built / "notes.css").read_text())
    assert r"{\footnotesize\mbox{\texttt{#1}}}" in latex.TEX_PREAMBLE  # an mbox never breaks
    assert [t["title"]["plain"] for t in data["topics"][:2]] == ["Feed-forward for the surge model",
                                                                  "Proportional control of the first-order plant"]


def test_the_index_opens_with_the_topics_then_the_claims_typeset(built):
    for name, topics_at, claims_at in (("index.md", "## Topics", "## The claims"),
                                       ("index.html", "<h2>Topics</h2>", "<h2>The claims</h2>")):
        text = (built / name).read_text()
        assert 0 < text.index(topics_at) < text.index(claims_at), name
    table = (built / "index.html").read_text().split("<h2>The claims</h2>")[1]
    assert table.count("<math") > 40  # the statements are typeset, not ASCII


def test_the_index_lists_each_claim_under_its_topic(built, data):
    """"Closed loop" is the heading of five claims: the index says of which loop, by the topic's row
    above each topic's claims, in every format."""
    index = (built / "index.md").read_text().split("## The claims", 1)[1]
    rows = [line for line in index.splitlines() if line.startswith("| ")]
    for t in data["topics"]:
        at = rows.index(f"| **[{markdown.md_text(t['title'])}]({common.page_name(t['slug'])}.md)** | | |")
        assert [r.split("`")[1] for r in rows[at + 1:at + 1 + len(t["claims"])]] == [c["id"] for c in t["claims"]]
    html = (built / "index.html").read_text().split("<h2>The claims</h2>", 1)[1]
    assert html.count('<tr class="topic">') == len(data["topics"])
    tex = latex.render_tex_document(data).split(r"\section*{The claims}", 1)[1].split(r"\end{longtable}")[0]
    assert tex.count(r"\multicolumn{3}") == len(data["topics"])


def test_a_claims_title_and_its_id_read_as_two_words_without_the_pages_stylesheet(data):
    """Jupyter shows a claim's HTML without the notes' CSS: its title and id must not run together
    ("Closed loopfirst-order/pd/closed-loop")."""
    from controlproofs.writers.jupyter import render_claim_html

    c = next(c for t in data["topics"] for c in t["claims"] if c["id"] == "first-order/pd/closed-loop")
    text = re.sub(r"<[^>]+>", "", render_claim_html(c))
    assert "Closed loop first-order/pd/closed-loop" in text and "loopfirst" not in text


def test_a_claim_takes_the_title_its_author_gives_it():
    import controlproofs as cp
    from controlproofs.errors import InputError
    from controlproofs.report import claim_notes

    x, u, d = sp.symbols("x u d", real=True)
    k = sp.Symbol("k", positive=True)
    loop = cp.close_loop(cp.Plant((x,), (u + d,), u, d, name="integrator"), cp.Law(-k * x, (k,), name="P law"))
    kwargs = dict(parameters=[cp.Parameter(k, 1, 2)], quantities=[("x_dot", loop.rate(x), "-k*x + d", cp.MatchesTrajectory(x))])
    titled = cp.make_claim("mine/char-poly", "the loop is $x' = -k x + d$", loop, title="The loop's equation", **kwargs)
    assert claim_notes(titled)["heading"] == "The loop's equation"
    assert claim_notes(cp.make_claim("mine/char-poly", "the loop", loop, **kwargs))["heading"] == "Char poly"
    for bad in ("", "two\nlines", "with $x$", "x" * 121, 3):
        with pytest.raises(InputError, match="title"):
            cp.make_claim("mine/char-poly", "the loop", loop, title=bad, **kwargs)


def test_steps_shared_by_claims_are_shown_once(built, data):
    """Twisting's claims share the half turn's steps (the robust claim derives its own, under a
    disturbance): the page derives them once and the other claim points to it; the loop's steps
    stand once, under The loop."""
    page = (built / "double-integrator--twisting.md").read_text()
    twisting = next(t for t in data["topics"] if t["slug"] == "double-integrator/twisting")
    crossings, finite = twisting["claims"][:2]
    assert finite["steps"][:11] == crossings["steps"][:11]
    for step in crossings["steps"][3:11]:  # the half turn, with its maths
        shown = markdown.md_text(step["text"]) + ("\n\n   $$\n   " + step["math"]["display"] if step["math"] else "\n")
        assert page.count(shown) == 1, step["text"]["plain"]
    assert page.count("Steps 4 to 11 are those of [Zero crossings]") == 1  # finite time
    assert page.count("Steps 5 to 11 are those of [Zero crossings]") == 1  # robust: its own accelerations first
    loop_step = crossings["steps"][1]  # the law, once, under The loop
    assert page.count(markdown.md_text(loop_step["text"]) + "\n\n   $$\n   " + loop_step["math"]["display"]) == 1


def test_a_quantity_whose_derived_form_is_the_lectures_is_shown_once(built, data):
    p = next(t for t in data["topics"] if t["slug"] == "first-order/p")
    bound = next(q for c in p["claims"] for q in c["quantities"] if q["name"] == "bound")
    assert bound["same"]
    html = (built / "first-order--p.html").read_text()
    section = html.split('id="first-order-p-ultimate-bound"')[1].split("</section>")[0]
    row = section.split("<code>bound</code>")[1].split("</tr>")[0]
    assert row.count("<math") == 1  # derived, and not again as the lecture's
    assert "<td>the same</td>" in row or "Each derived form is the lecture&#x27;s form." in section
    pd = (built / "first-order--pd.html").read_text().split('id="first-order-pd-ultimate-bound"')[1].split("</section>")[0]
    assert "Each derived form is the lecture&#x27;s form." in pd  # every form the lecture's: no column of copies
    assert "<th>the lecture&#x27;s form</th>" not in pd


def test_audit_rows_carry_their_own_labels_and_typeset_verdicts(data):
    pd = next(c for t in data["topics"] for c in t["claims"] if c["id"] == "first-order/pd/ultimate-bound")
    labels = [[s["label"]["plain"] for s in a["shown"]] for a in pd["audit"]]
    assert labels == [["the lecture", "exact"], ["PD", "P at the same decay rate"],
                      ["the amplitude", "its derivative in k_d"]]
    for a in pd["audit"]:  # the verdict is a sentence with its maths typeset, never d/dk_d or a bare false
        said = a["explanation"]["plain"]
        assert "d/dk" not in said and said.strip().lower() not in ("true", "false")
        assert any("latex" in part for part in a["explanation"]["parts"])
    st = next(c for t in data["topics"] for c in t["claims"] if c["id"] == "double-integrator/super-twisting")
    assert "the condition" in st["audit"][0]["explanation"]["plain"]


def test_figures_are_captioned_once_by_their_title(built, data, close_figures):
    from controlproofs.plotting import plot_figure
    from controlproofs.portraits import get_figure

    assert plot_figure(get_figure("first-order/p"), titled=False).axes[0].get_title() == ""
    html = (built / "first-order--p.html").read_text()
    title = next(t for t in data["topics"] if t["slug"] == "first-order/p")["figures"][0]["title"]
    assert html.count(html_writer.html_text(title)) == 1 and "<strong>Figure 1.</strong>" in html


def test_no_page_mentions_a_transcript(built):
    for page in built.rglob("*"):
        if page.suffix in (".md", ".html", ".tex", ".ipynb"):
            assert "transcript" not in page.read_text().lower(), page.name
