"""A student's sheet as LaTeX, in the notes' preamble (without the links, which a sheet has none
of) and notation, and as a PDF compiled by the notes' TeX engine
(:func:`~controlproofs.notes.compile_pdf`: latexmk or pdflatex, no date and no random id in the
file, cached by content)."""

from __future__ import annotations


def render_sheet_tex(sheet: dict) -> str:
    """The sheet (:func:`~controlproofs.exercises.sheets.sheet_data`) as a LaTeX document: the
    notes' preamble without hyperref (:data:`~controlproofs.writers.latex.SHEET_PREAMBLE`), each
    question as a section with its prompt, setting, numbers, requirements and the form of its
    answer."""
    from ..writers.latex import SHEET_PREAMBLE, _tex_display, _tex_math, tex_prose, tex_text

    out = [SHEET_PREAMBLE, r"\begin{document}", r"\section*{Homework: " + tex_prose(sheet["student"]) + "}"]
    for q in sheet["questions"]:
        out += [r"\subsection*{Question " + tex_prose(q["name"]) + "}", tex_text(q["prompt"]), "",
                "The loop: " + tex_prose(q["loop"]) + "."]
        out += [_tex_display(s) for s in q["setting"]]
        if q["numbers"]:
            out += [("Your numbers: " if q["quantity"] else "Given: ") + ", ".join(_tex_math(n) for n in q["numbers"])
                    + ".", ""]
        if q["requirements"]:
            out += ["Requirements:", r"\begin{itemize}"] + [r"  \item " + tex_text(r) for r in q["requirements"]]
            out.append(r"\end{itemize}")
        out += [r"Answer: \texttt{" + tex_prose(q["answer"]) + "}", ""]
    out.append(r"\end{document}")
    return "\n".join(out) + "\n"


def compile_sheet(tex: str) -> bytes:
    """The PDF of one sheet (in a worker).

    Raises
    ------
    NotesError
        When there is no TeX engine, or TeX stops with an error (its first error line).
    """
    from ..notes import NotesError, compile_pdf, tex_engine

    import shutil

    if tex_engine() is None:
        raise NotesError("no TeX engine (latexmk or pdflatex) found, so no PDF sheet can be built")
    # a sheet has no contents nor references: one pass of pdflatex (latexmk's own checks cost twice that)
    engine = ["pdflatex", "-interaction=nonstopmode", "-halt-on-error", "-file-line-error"] if shutil.which(
        "pdflatex") else tex_engine()
    pdf, _ = compile_pdf({"notes.tex": tex.encode()}, engine, passes=1)
    return pdf
