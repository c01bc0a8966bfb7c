"""The LaTeX writer: the notes as one document (a section a topic) over a preamble of its own, and
a claim's fragment for ``controlproofs derive --latex``.
"""

from __future__ import annotations

import re

from .common import (
    all_audits, audit_name, audits_title, capitalised, derivations, distinct_loops, has_verdict,
    holds, intro, quantity_check, ranges, same_words, settings_lines, stated_as, verdict_line,
    verdict_word)


_TEX_HEAD = r"""% The preamble of the notes (controlproofs notes); a claim's fragment from
% `controlproofs derive ID --format latex` compiles inside \begin{document} after it.
\documentclass[11pt,a4paper]{article}
\usepackage[T1]{fontenc}
\usepackage[utf8]{inputenc}
\usepackage{lmodern}
\usepackage[margin=2.3cm]{geometry}
\usepackage{amsmath,amssymb}
\usepackage{graphicx}
\usepackage{longtable,booktabs,array}
\usepackage{flafter}
"""
#: The package of the notes' cross-references (a topic's claims, a figure named in the text).
_TEX_LINKS = "\\usepackage[hidelinks]{hyperref}\n"
_TEX_BODY = r"""\ifdefined\pdftrailerid \pdftrailerid{} \fi
\setlength{\parindent}{0pt}
\setlength{\parskip}{0.5ex plus 0.3ex}
\setlength{\emergencystretch}{3em}
\allowdisplaybreaks
\clubpenalty=10000 \widowpenalty=10000
% floats: a figure may fill most of a page, never comes before the text it belongs to (flafter),
% and stays in its section: \cpfloatbarrier, before a topic, puts out every figure still waiting
% (what placeins does, in two lines of its own)
\renewcommand{\topfraction}{0.9}\renewcommand{\textfraction}{0.07}\renewcommand{\floatpagefraction}{0.75}
\makeatletter
\newcommand{\cpfloatbarrier}{\par\begingroup\let\@elt\relax\edef\@tempa{\@botlist\@deferlist\@dbldeferlist}%
  \ifx\@tempa\@empty\else\clearpage\fi\endgroup}
\makeatother
% \cpneed{length}: start a new page here unless that much room is left (a heading never ends a page);
% measured as the needspace package does, so that a page is never ended early while room is left
\makeatletter
\newcommand{\cpneed}[1]{\par\penalty-100\begingroup\setlength{\dimen@}{#1}\dimen@ii\pagegoal
  \advance\dimen@ii-\pagetotal\ifdim\dimen@>\dimen@ii\ifdim\dimen@ii>\z@\vfil\fi\break\fi\endgroup}
\makeatother
% \cphead{words}: a run-in heading inside a claim, kept with what follows it
\newcommand{\cphead}[1]{\cpneed{0.18\textheight}\smallskip\textbf{#1}\par\nobreak\smallskip}
% a claim's id beside its heading, small, never broken
% (flush right on the heading's last line if it fits there, else on a line of its own below: the
% TeXbook's \signed, so that a line the id leaves is never stretched)
\newcommand{\cpid}[1]{\unskip\nobreak\hfil\penalty50\hskip1em\hbox{}\nobreak\hfill{\footnotesize\mbox{\texttt{#1}}}}
% \cpfit{maths}: a display that still does not fit the line after splitting is scaled to fit.
\newsavebox{\cpbox}
\newcommand{\cpfit}[1]{\sbox{\cpbox}{$\displaystyle #1$}%
  \ifdim\wd\cpbox>0.97\linewidth\resizebox{0.97\linewidth}{!}{\usebox{\cpbox}}\else\usebox{\cpbox}\fi}
\newcommand{\cpinline}[1]{\sbox{\cpbox}{$#1$}%
  \ifdim\wd\cpbox>0.5\linewidth\resizebox{0.5\linewidth}{!}{\usebox{\cpbox}}\else\usebox{\cpbox}\fi}
% the audit box: the lecture's words against the exact analysis; it may break across pages
\newenvironment{cpaudit}[1]{\par\cpneed{0.2\textheight}\medskip\hrule\smallskip\noindent\textbf{#1}\par\nobreak
  \smallskip}{\par\smallskip\hrule\medskip}
"""
#: The preamble of the notes.
TEX_PREAMBLE = _TEX_HEAD + _TEX_LINKS + _TEX_BODY
#: The preamble of a homework sheet: the notes' without the links, which a sheet has none of
#: (hyperref is a third of a sheet's compile).
SHEET_PREAMBLE = _TEX_HEAD + _TEX_BODY

_TEX_SPECIAL = {"\\": r"\textbackslash{}", "{": r"\{", "}": r"\}", "$": r"\$", "&": r"\&", "#": r"\#",
                "^": r"\textasciicircum{}", "_": r"\_", "%": r"\%", "~": r"\textasciitilde{}"}
_TEX_RE = re.compile("|".join(re.escape(c) for c in _TEX_SPECIAL))


def tex_prose(text: str) -> str:
    """Plain text for a LaTeX document: every special character escaped, lines allowed to break
    after a slash.

    >>> tex_prose("50% of x_1/y")
    '50\\\\% of x\\\\_1/\\\\allowbreak{}y'
    """
    escaped = _TEX_RE.sub(lambda m: _TEX_SPECIAL[m.group()], text)
    return escaped.replace("/", r"/\allowbreak{}")


def tex_text(prose: dict) -> str:
    """Prose for LaTeX: the text escaped, the maths inline (scaled down if it is very wide)."""
    return "".join(tex_prose(p["text"]) if "text" in p else r"\(\cpinline{" + p["latex"] + r"}\)"
                   for p in prose["parts"])


def tex_heading(prose: dict) -> str:
    """Prose for a LaTeX heading, which also goes to the contents and the PDF's bookmarks: the
    maths typeset there and written plainly in the bookmarks."""
    return "".join(tex_prose(p["text"]) if "text" in p else
                   r"\texorpdfstring{\(" + p["latex"] + r"\)}{" + tex_prose(_plain_maths(p)) + "}"
                   for p in prose["parts"])


def _plain_maths(part: dict) -> str:
    """A maths part in plain words for a PDF bookmark: its MathML's text, which is Unicode."""
    return re.sub(r"<[^>]+>", "", part["mathml"]).replace("&#8289;", "").strip()


def _tex_math(forms: dict) -> str:
    return r"\(\cpinline{" + forms["latex"] + r"}\)"


def _tex_display(forms: dict) -> str:
    return r"\[ \cpfit{" + forms["display"] + r"} \]"


def _tex_steps(steps: list, first: int = 1) -> list:
    if not steps:
        return []
    out = [r"\begin{enumerate}", rf"  \setcounter{{enumi}}{{{first - 1}}}"] if first > 1 else [r"\begin{enumerate}"]
    out += [r"  \item " + tex_text(s["text"]) + (" " + _tex_display(s["math"]) if s["math"] else "") for s in steps]
    return out + [r"\end{enumerate}"]


def _tex_derivation(pieces: list) -> list:
    out = []
    for piece in pieces:
        if piece[0] == "steps":
            out += _tex_steps(piece[2], piece[1])
        else:
            before, name, after = same_words(*piece[1:])
            target = "topic-loop" if piece[3] == "loop" else "claim:" + piece[3]["id"]
            named = tex_prose(name) if piece[3] == "loop" else r"\hyperref[" + target + "]{" + tex_prose(name) + "}"
            out += [tex_prose(before) + named + tex_prose(after), ""]
    return out


def render_tex_claim(c: dict, level: str = "subsection", topic: dict | None = None, plan: dict | None = None) -> str:
    """One claim as a LaTeX fragment: statement, verdict, derivation, quantities, region, audit,
    notes and references (what ``derive`` prints as text). On a topic's section (``topic`` and
    ``plan`` given) the steps shown earlier on the page are not repeated."""
    out = [r"\cpneed{0.25\textheight}", rf"\{level}{{{tex_prose(c['heading'])}\cpid{{{tex_prose(c['id'])}}}}}",
           r"\label{claim:" + c["id"] + "}", r"\emph{" + tex_text(c["statement"]) + "}", ""]
    if has_verdict(c):
        out += [r"\textbf{" + tex_prose(verdict_line(c)) + "}", ""]
    out += [r"\cphead{Derivation}"] + _tex_derivation((plan or derivations(None, [c]))[c["id"]])
    stated = stated_as(topic or {})
    out += [r"\cphead{Quantities}", r"\begin{itemize}"]
    for q in c["quantities"]:
        line = r"  \item \texttt{" + tex_prose(q["name"]) + "} " + _tex_display(q["derived"])
        line += f"({tex_prose(stated)})" if q["same"] else tex_prose(stated) + ": " + _tex_display(q["claimed"])
        if "symbolic" in q:
            line += " " + tex_prose(quantity_check(q).capitalize()) + "."
        out.append(line)
    out.append(r"\end{itemize}")
    region = _tex_math(c["region"]) if c["region"] else "every value the symbols' assumptions allow"
    draws = ", ".join(f"{_tex_math(p['math'])} in [{lo}, {hi}]" for p, lo, hi in ranges(c))
    out += [r"\textbf{Admissible region:} " + region + ". Draws from " + draws + ".", ""]
    if c["audit"]:
        out += _tex_audit(c, audit_name(topic))
    out += [r"\emph{Note.} " + tex_text(n) + "\n" for n in c["notes"]]
    if c["references"]:
        out += [r"\textbf{References:} " + tex_prose("; ".join(c["references"])), ""]
    return "\n".join(out) + "\n"


def _tex_audit(c: dict, title: str, link: bool = False) -> list:
    name = (r"\hyperref[claim:" + c["id"] + "]{" + tex_prose(c["heading"]) + "}") if link else tex_prose(c["heading"])
    out = [r"\begin{cpaudit}{" + tex_prose(title) + ": " + name + "}", r"\begin{itemize}"]
    for a in c["audit"]:
        shown = "; ".join(tex_text(s["label"]) + ": " + _tex_math(s["math"]) for s in a["shown"])
        out.append(r"  \item \emph{" + tex_text(a["reading"]) + "}. " + shown + r". \textbf{" + holds(a["holds"]) +
                   ":} " + tex_text(a["explanation"]) + ".")
    return out + [r"\end{itemize}", r"\end{cpaudit}", ""]


def _tex_loop(loop: dict) -> list:
    out = [r"\textbf{" + tex_text(capitalised(loop["plant_name"])) + r"} under the \textbf{" +
           tex_text(loop["law_name"]) + "}"] + _tex_steps(loop["steps"])
    return out + [""]  # the last step is the closed loop, with its solvability


def render_tex_topic(topic: dict, part: dict | None = None) -> str:
    """A topic as a section of the LaTeX document; ``part``, the heading of the lecture's section
    it opens, goes first, kept on the page with the topic's own heading."""
    out = [r"\cpfloatbarrier", r"\cpneed{0.4\textheight}" if part else r"\cpneed{0.3\textheight}"]
    if part:
        out += [r"\part*{" + tex_heading(part) + "}", r"\addcontentsline{toc}{part}{" + tex_heading(part) + "}",
                r"\nopagebreak"]
    out += [r"\section[" + tex_heading(topic["title"]) + "]{" + tex_heading(topic["title"]) + r"\cpid{" +
            tex_prose(topic["slug"]) + "}}", r"\label{topic:" + topic["slug"] + "}"]
    if topic["lede"]:
        out += [r"\emph{" + tex_text(topic["lede"]) + "}", ""]
    out += [tex_text(p) + "\n" for p in topic["text"]]
    out += [r"\cpneed{0.2\textheight}", r"\subsection*{The loop}"] + [line for loop in distinct_loops(topic)
                                                                       for line in _tex_loop(loop)]
    # the figures float from here, near the top of the topic, so that they find a place inside it
    # (the barrier that opens the next topic puts out any still waiting, before that topic begins)
    for k, f in enumerate(topic["figures"], 1):
        caption = tex_text(f["title"]) + "." + (" " + tex_text(f["caption"]) if f["caption"] else "")
        out += [r"\begin{figure}[tbp]", r"\centering", r"\includegraphics[width=0.92\linewidth]{figures/" + f["file"] +
                ".pdf}", r"\caption{" + caption + r"}\label{figure:" + f["file"] + "}", r"\end{figure}", ""]
    plan = derivations(topic, topic["claims"])
    for c in topic["claims"]:
        out.append(render_tex_claim(c, topic=topic, plan=plan))
    return "\n".join(out) + "\n"


def render_tex_document(data: dict) -> str:
    out = [r"\input{preamble}", r"\title{" + tex_prose(data["settings"]["title"]) + "}",
           r"\author{built by \texttt{controlproofs notes}}", r"\date{}", r"\begin{document}", r"\maketitle",
           tex_prose(intro(data)), "", r"\tableofcontents", r"\clearpage", r"\section*{The claims}",
           r"\addcontentsline{toc}{section}{The claims}",
           r"\begin{longtable}{@{}>{\raggedright}p{0.27\linewidth}>{\raggedright}p{0.5\linewidth}"
           r">{\raggedright\arraybackslash}p{0.17\linewidth}@{}}", r"\toprule claim & statement & verdict \\ \midrule \endhead"]
    for t in data["topics"]:  # a row with each topic's title, then its claims: "Closed loop" says of what
        out.append(r"\multicolumn{3}{@{}>{\raggedright\arraybackslash}p{0.96\linewidth}@{}}{\textbf{" + tex_text(t["title"]) + r"}} \\*")
        for c in t["claims"]:
            link = r"\hyperref[claim:" + c["id"] + "]{" + tex_prose(c["heading"]) + "}"
            short = verdict_word(c)
            out.append(" & ".join([link + r" \newline {\footnotesize\texttt{" + tex_prose(c["id"]) + "}}",
                                   tex_text(c["statement"]), short]) + r" \\")
    out += [r"\bottomrule", r"\end{longtable}"]
    audits = all_audits(data)
    if audits:
        out += [r"\section*{" + audits_title(data) + "}", r"\addcontentsline{toc}{section}{" + audits_title(data) + "}"]
        for t, c in audits:
            out += _tex_audit(c, t["title"]["plain"], link=True)
    out += [r"\section*{Build settings}", r"\begin{itemize}"] + [r"  \item " + tex_prose(line)
                                                                  for line in settings_lines(data["settings"])]
    out += [r"\end{itemize}", r"\clearpage"]
    section = None
    for t in data["topics"]:
        opens = t["section"] if t["section"] and t["section"] != section else None
        section = t["section"] or section
        out.append(render_tex_topic(t, opens))
    out.append(r"\end{document}")
    return "\n".join(out) + "\n"
