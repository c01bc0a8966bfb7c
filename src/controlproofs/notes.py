"""``controlproofs notes``: the lecture notes, built from the derivations, checks and figures.

The build collects plain data, one :func:`~controlproofs.report.claim_notes` dict per claim (the
derivation typeset, the verdicts) and the figures as SVG and PDF bytes, then renders it
(:mod:`controlproofs.writers`, one a format) into Markdown, an offline HTML site, LaTeX (and a PDF where a TeX
engine is present) and notebooks. The data is cached beside the derivation cache, keyed by the
same digest of the sources and library versions, so a second build with nothing changed renders
from the cache without loading SymPy. Every file is a function of the data: two builds give the
same bytes, which is what ``--check`` compares.

Writing the folder, and what of it a build may replace, is :mod:`controlproofs.notes_folder`.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import tempfile
from pathlib import Path
from typing import Callable

from . import __version__
from .errors import InputError
from .notes_folder import GENERATOR, MANIFEST

FORMATS = ("md", "html", "tex", "pdf", "ipynb")
DEFAULT_OUT = "docs/notes"
LIBRARIES = ("sympy", "numpy", "scipy", "matplotlib")
TEX_SECONDS = 300


class NotesError(RuntimeError):
    """The notes could not be built (a TeX run failed)."""


def parse_formats(text: str | None) -> tuple:
    """``"md,html"`` as ``("md", "html")``, in the order of :data:`FORMATS`; all when None."""
    if text is None:
        return FORMATS
    given = [f.strip().lower() for f in text.split(",") if f.strip()]
    unknown = [f for f in given if f not in FORMATS]
    if unknown or not given:
        raise InputError(f"--format {text!r}: choose from {', '.join(FORMATS)} (comma-separated)")
    return tuple(f for f in FORMATS if f in given)


def tex_engine() -> list | None:
    """The command that compiles ``notes.tex``: latexmk, else pdflatex (run twice); None without TeX."""
    if shutil.which("latexmk") and shutil.which("pdflatex"):
        return ["latexmk", "-pdf", "-interaction=nonstopmode", "-halt-on-error", "-file-line-error"]
    if shutil.which("pdflatex"):
        return ["pdflatex", "-interaction=nonstopmode", "-halt-on-error", "-file-line-error"]
    return None


# --- collecting the data -------------------------------------------------------------------------


#: The title of notes that include the lecture, and of notes of one's own derivations alone.
LECTURE_TITLE = "Tuning of PID & high-gain controllers: the derivations, checked"
OWN_TITLE = "Derivations, checked"


def settings(seed: int, draws: int, derivations=(), lecture: bool = True) -> dict:
    return {"seed": seed, "draws": draws, "title": LECTURE_TITLE if lecture else OWN_TITLE,
            "derivations": [str(f) for f in derivations]}


def built_with() -> dict:
    """The versions of controlproofs and its libraries, which the manifest records (and a check
    names when notes differ) but the pages do not carry: the notes are a function of the
    derivations, not of the machine that built them."""
    from importlib import metadata

    return dict(sorted({"controlproofs": __version__, **{lib: metadata.version(lib) for lib in LIBRARIES}}.items()))


def _task(task: tuple):
    """One unit of work of a build, run in a worker: a claim checked and typeset, or a figure drawn."""
    kind, name = task[:2]
    if kind == "claim":
        from .claims import check_claim
        from .registry import get_claim
        from .report import claim_notes, verdict_dict

        claim = get_claim(name)
        return kind, name, claim_notes(claim, verdict_dict(check_claim(claim, *task[2:])))
    from .plotting import figure_bytes, plot_figure
    from .portraits import get_figure

    from .prose import forms

    data = get_figure(name)
    fig = plot_figure(data, titled=False)  # the caption carries the title
    width, height = (round(x * 72) for x in fig.get_size_inches())
    return kind, name, {"title": forms(data.title, f"figure {name}: title"),
                        "caption": forms(data.caption, f"figure {name}: caption") if data.caption else None,
                        "width": width, "height": height, "svg": figure_bytes(fig, "svg"), "pdf": figure_bytes(fig, "pdf")}


def _topic_forms(topic: dict) -> None:
    """A topic's title, lede and paragraphs as prose forms."""
    from .prose import forms

    where = f"topic {topic['slug']}"
    topic["title"] = forms(topic["title"], f"{where}: title")
    topic["lede"] = forms(topic["lede"], f"{where}: title") if topic["lede"] else None
    topic["text"] = [forms(" ".join(p.split()), where) for p in topic["text"].split("\n\n") if p.strip()]
    topic["section"] = forms(topic["section"], f"{where}: section") if topic["section"] else None


def _cache_dir(seed: int, draws: int, derivations=()) -> Path | None:
    from .cache import run_folder

    folder = run_folder()
    given = hashlib.sha256(repr([str(f) for f in derivations]).encode()).hexdigest()[:8]
    return None if folder is None else folder / "notes" / f"seed{seed}-draws{draws}-{given}"


def _load_cached(folder: Path | None):
    if folder is None or not (folder / "data.json").is_file():
        return None
    try:
        data = json.loads((folder / "data.json").read_text(encoding="utf-8"))
        figures = {f["name"]: {"svg": (folder / f"{f['file']}.svg").read_bytes(),
                               "pdf": (folder / f"{f['file']}.pdf").read_bytes()}
                   for t in data["topics"] for f in t["figures"]}
    except (OSError, ValueError, KeyError, TypeError):  # a damaged cache entry is rebuilt
        return None
    return data, figures


def _store_cached(folder: Path | None, data: dict, figures: dict) -> None:
    if folder is None:
        return
    try:
        folder.parent.mkdir(parents=True, exist_ok=True)
        partial = Path(tempfile.mkdtemp(dir=folder.parent, prefix=".partial-"))
        for t in data["topics"]:
            for f in t["figures"]:
                for fmt in ("svg", "pdf"):
                    (partial / f"{f['file']}.{fmt}").write_bytes(figures[f["name"]][fmt])
        (partial / "data.json").write_text(json.dumps(data), encoding="utf-8")
        if folder.exists():
            shutil.rmtree(folder, ignore_errors=True)
        os.replace(partial, folder)
    except OSError:  # a cache that cannot be written only costs time
        shutil.rmtree(partial, ignore_errors=True)


def collect(seed: int = 0, draws: int = 5, jobs: int = 1, progress: Callable | None = None, derivations=(),
            lecture: bool = True) -> tuple:
    """The data of the notes and the figures' bytes: ``(data, {name: {"svg", "pdf"}})``, from the
    cache when the sources have not changed, else checked, typeset and drawn in ``jobs`` workers.
    ``progress(name, total)`` is called as each claim or figure is done. ``derivations`` are the
    folders of one's own derivations as the user gave them (the notebooks load them again)."""
    cache = _cache_dir(seed, draws, derivations)
    cached = _load_cached(cache)
    if cached is not None:
        return cached
    from .outline import topics
    from .executor import parallel_map
    from .forks import CHECK_IMPORTS
    from .registry import prebuild

    found = topics()
    prebuild([cid for t in found for cid in t["claims"]], jobs)  # the claims the cache lacks, a module at a time
    tasks = [("claim", cid, seed, draws) for t in found for cid in t["claims"]]
    tasks += [("figure", name) for t in found for name in t["figures"]]
    results = {}
    for kind, name, value in parallel_map(_task, tasks, jobs, ordered=False,
                                          imports=CHECK_IMPORTS + ("controlproofs.plotting",)):
        results[kind, name] = value
        if progress:
            progress(name, len(tasks))
    figures = {}
    for t in found:
        t["claims"] = [results["claim", cid] for cid in t["claims"]]
        drawn = []
        for name in t["figures"]:
            f = results["figure", name]
            figures[name] = {"svg": f.pop("svg"), "pdf": f.pop("pdf")}
            drawn.append({"name": name, "file": name.replace("/", "--"), "alt": f["title"]["plain"], **f})
        t["figures"] = drawn
        _topic_forms(t)
        del t["module"]
    data = {"settings": settings(seed, draws, derivations, lecture), "topics": found}
    _store_cached(cache, data, figures)
    return data, figures


# --- rendering -----------------------------------------------------------------------------------


def render(data: dict, figures: dict, formats: tuple) -> dict:
    """Every file of the notes in ``formats`` (not the PDF) as ``{relative path: bytes}``."""
    from .writers import html, latex, markdown, notebook
    from .writers.common import page_name

    files = {}
    topics = data["topics"]
    text = lambda s: s.encode("utf-8")  # noqa: E731
    if "md" in formats:
        files["index.md"] = text(markdown.render_md_index(data))
        files.update({f"{page_name(t['slug'])}.md": text(markdown.render_md_page(t)) for t in topics})
    if "html" in formats:
        files[html.STYLESHEET] = text(html.CSS.lstrip())
        files["index.html"] = text(html.render_html_index(data))
        files.update({f"{page_name(t['slug'])}.html": text(html.render_html_page(t, data)) for t in topics})
    if "tex" in formats or "pdf" in formats:
        files["notes.tex"] = text(latex.render_tex_document(data))
        files["preamble.tex"] = text(latex.TEX_PREAMBLE)
    if "ipynb" in formats:
        files.update({f"notebooks/{page_name(t['slug'])}.ipynb": text(notebook.render_notebook(t, data["settings"]))
                      for t in topics})
    for t in topics:
        for f in t["figures"]:
            if {"md", "html"} & set(formats):
                files[f"figures/{f['file']}.svg"] = figures[f["name"]]["svg"]
            if {"tex", "pdf"} & set(formats):
                files[f"figures/{f['file']}.pdf"] = figures[f["name"]]["pdf"]
    # the PDF is left out: whether it is built depends on the TeX installation, not on the notes
    manifest = {"generator": GENERATOR, "settings": data["settings"], "built_with": built_with(),
                "formats": [f for f in formats if f != "pdf"],
                "files": {path: hashlib.sha256(body).hexdigest() for path, body in sorted(files.items())}}
    files[MANIFEST] = text(json.dumps(manifest, indent=1, sort_keys=True) + "\n")
    return dict(sorted(files.items()))


def _first_error(log: str, output: str) -> str:
    """The line of a TeX log that says what stopped it."""
    for line in log.splitlines():
        if line.startswith("!") or ".tex:" in line:
            return line.strip()
    lines = output.strip().splitlines()
    return lines[-1] if lines else "no log"


def compile_pdf(files: dict, engine: list, passes: int | None = None) -> tuple:
    """``(pdf, log)``: ``notes.pdf`` compiled from the rendered LaTeX and the figures by
    ``engine``, and TeX's log; cached by the content of the inputs. The PDF carries no date
    (``SOURCE_DATE_EPOCH``) and no random id. ``passes`` runs the engine that many times
    (default: latexmk once, which runs as often as it needs, pdflatex twice, for the contents).

    Raises
    ------
    NotesError
        When TeX stops with an error; the message gives its first error line.
    """
    from .cache import cache_folder

    inputs = {p: b for p, b in files.items() if p.endswith(".tex") or (p.startswith("figures/") and p.endswith(".pdf"))}
    key = hashlib.sha256(repr((engine[0], passes, sorted((p, hashlib.sha256(b).hexdigest()) for p, b in inputs.items())))
                         .encode()).hexdigest()[:20]
    cached = None if cache_folder() is None else cache_folder() / "pdf" / f"{key}.pdf"
    if cached is not None and cached.is_file() and cached.with_suffix(".log").is_file():
        return cached.read_bytes(), cached.with_suffix(".log").read_text(errors="replace")
    with tempfile.TemporaryDirectory(prefix="controlproofs-tex-") as work:
        work = Path(work)
        for path, body in inputs.items():
            (work / path).parent.mkdir(parents=True, exist_ok=True)
            (work / path).write_bytes(body)
        env = dict(os.environ, SOURCE_DATE_EPOCH="0", FORCE_SOURCE_DATE="1")
        for _ in range(passes or (1 if engine[0] == "latexmk" else 2)):  # pdflatex twice, for the contents
            try:
                proc = subprocess.run(engine + ["notes.tex"], cwd=work, env=env, capture_output=True, text=True,
                                      errors="replace", timeout=TEX_SECONDS, stdin=subprocess.DEVNULL)
            except subprocess.TimeoutExpired:
                raise NotesError(f"{engine[0]} did not finish within {TEX_SECONDS} s") from None
            log = (work / "notes.log").read_text(errors="replace") if (work / "notes.log").exists() else ""
            if proc.returncode != 0:
                raise NotesError(f"{engine[0]} failed on notes.tex: {_first_error(log, proc.stdout)}")
        pdf = (work / "notes.pdf").read_bytes()
    if cached is not None:
        from .files import write_atomic

        try:
            write_atomic(cached.with_suffix(".log"), log)
            write_atomic(cached, pdf)
        except OSError:  # a cache that cannot be written only costs time
            pass
    return pdf, log
