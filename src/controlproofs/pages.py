"""The pages of the lecture notes, rendered from plain data: Markdown, HTML, LaTeX and notebooks.

The data is what :mod:`controlproofs.notes` collects (``{"settings", "topics"}``), each claim a
:func:`~controlproofs.report.claim_notes` dict with its maths already typeset, so nothing here
computes or imports SymPy: a rebuild from cached data is string work. Every output is a
function of the data alone (no dates, no paths of this machine, sorted keys), which makes two
builds byte-identical.
"""

from __future__ import annotations

import html
import json
import math
import re

# --- shared pieces --------------------------------------------------------------------------------

#: Errors below this are round-off; the notes say so instead of printing digits that vary by machine.
ROUND_OFF = 1e-12  # printed as "< 1e-12"


def error_bound(x: float | None) -> str:
    """An error as a bound on the 1-2-5 grid (``2.2e-10`` reads ``<= 5e-10``), the same on every
    machine of a kind: round-off moves an error, rarely across a step of this grid.

    >>> error_bound(2.2e-10), error_bound(0.03), error_bound(3e-17)
    ('<= 5e-10', '<= 0.05', '< 1e-12')
    """
    if x is None:
        return "n/a"
    if x < ROUND_OFF:
        return "< 1e-12"
    exponent = math.floor(math.log10(x))
    for step in (1, 2, 5, 10):
        if x <= step * 10.0 ** exponent * (1 + 1e-9):
            mantissa, power = (step, exponent) if step < 10 else (1, exponent + 1)
            value = f"{mantissa * 10.0 ** power:g}" if -3 <= power <= 3 else f"{mantissa}e{power}"
            return f"<= {value}"
    raise AssertionError(x)  # pragma: no cover


def page_name(slug: str) -> str:
    """The file name (without suffix) of a topic's page: ``first-order--pd``."""
    return slug.replace("/", "--")


def numeric_text(n: dict) -> str:
    """``passed (max error <= 5e-10, tolerance 1e-07, 5 draws, seed 0)``."""
    if n["status"] == "skipped":
        return "skipped"
    return (f"{n['status']} (max error {error_bound(n['max_error'])}, tolerance {n['tolerance']:g}, "
            f"{n['draws']} draws, seed {n['seed']})")


def numeric_short(n: dict) -> str:
    """``passed (max error <= 5e-10, tolerance 1e-07)``: the index gives draws and seed once."""
    if n["status"] == "skipped":
        return "skipped"
    return f"{n['status']} (max error {error_bound(n['max_error'])}, tolerance {n['tolerance']:g})"


def verdict_text(c: dict) -> str:
    return f"symbolic {c['symbolic']}; numeric {numeric_text(c['numeric'])}"


def _holds(value) -> str:
    return {True: "holds", False: "does not hold", None: "undecided"}[value]


def _has_verdict(c: dict) -> bool:
    return "symbolic" in c


def all_audits(data: dict) -> list:
    """``(topic, claim)`` for every claim that carries an audit, in lecture order."""
    return [(t, c) for t in data["topics"] for c in t["claims"] if c["audit"]]


def _loops(topic: dict) -> list:
    """The distinct loops of a topic's claims, in order of first use."""
    seen, out = set(), []
    for c in topic["claims"]:
        key = json.dumps(c["loop"], sort_keys=True)
        if key not in seen:
            seen.add(key)
            out.append(c["loop"])
    return out


def _heading(name: str) -> str:
    """``PD law`` stays ``PD law``; ``surge model`` becomes ``Surge model``."""
    return name[:1].upper() + name[1:]


def _own_steps(c: dict, on_page: bool) -> tuple:
    """``(first number, steps, lead)``: on a topic page the steps that close the loop are shown
    once under "The loop", and a claim's derivation goes on from there."""
    skip = c.get("loop_steps", 0) if on_page else 0
    if not skip:
        return 1, c["steps"], ""
    rest = c["steps"][skip:]
    lead = (f"Steps 1 to {skip} close the loop (under the loop, above); the derivation goes on from there."
            if rest else f"The derivation is the {skip} steps that close the loop (under the loop, above).")
    return skip + 1, rest, lead


def _ranges(c: dict) -> list:
    return [(p, f"{p['low']:g}", f"{p['high']:g}") for p in c["parameters"]]


# --- Markdown -------------------------------------------------------------------------------------

_MD_SPECIAL = re.compile(r"([\\`*_\[\]<>$|#])")


def md_prose(text: str) -> str:
    """Prose for Markdown: the characters that would start markup or maths escaped."""
    return _MD_SPECIAL.sub(r"\\\1", text)


def _md_math(forms: dict) -> str:
    return f"${forms['latex']}$"


def _md_display(forms: dict) -> str:
    return f"$$\n{forms['display']}\n$$"


def _md_steps(steps: list, first: int = 1) -> list:
    out = []
    for i, s in enumerate(steps, first):
        out.append(f"{i}. {md_prose(s['text'])}")
        if s["math"]:
            out += ["", "   " + _md_display(s["math"]).replace("\n", "\n   ")]
        out.append("")
    return out


def _md_claim(c: dict, on_page: bool = True) -> list:
    out = [f"### `{c['id']}`", "", f"> {md_prose(c['statement'])}", ""]
    if _has_verdict(c):
        out += [f"**Verdict:** {'passed' if c['passed'] else 'FAILED'}: {md_prose(verdict_text(c))}.", ""]
    first, steps, lead = _own_steps(c, on_page)
    out += ["**Derivation**", ""] + ([lead, ""] if lead else []) + _md_steps(steps, first)
    out += ["**Quantities**", ""]
    for q in c["quantities"]:
        line = f"- `{q['name']}` = {_md_math(q['derived'])}; the lecture's form: {_md_math(q['claimed'])}"
        if "symbolic" in q:
            line += (f". Symbolic {q['symbolic']}; numeric {q['numeric']} (max error "
                     f"{error_bound(q['max_error'])}, tolerance {q['tolerance']:g}).")
        out.append(line)
    out.append("")
    out += ["**Admissible region:** " + (_md_math(c["region"]) if c["region"] else "every value the symbols' "
                                         "assumptions allow") + ". Draws from "
            + ", ".join(f"{_md_math(p['math'])} in [{lo}, {hi}]" for p, lo, hi in _ranges(c)) + ".", ""]
    if c["audit"]:
        out += _md_audit(c)
    for note in c["notes"]:
        out += [f"*Note.* {md_prose(note)}", ""]
    if c["references"]:
        out += ["**References:** " + md_prose("; ".join(c["references"])), ""]
    return out


def _md_audit(c: dict) -> list:
    out = [f"> **Where the lecture is imprecise** (`{c['id']}`)", ">"]
    for a in c["audit"]:
        out += [f"> - *{md_prose(a['reading'])}*: the lecture {_md_math(a['lecture'])}, the exact analysis "
                f"{_md_math(a['exact'])}: **{_holds(a['holds'])}** ({md_prose(a['explanation'])})."]
    return out + [""]


def _md_loop(loop: dict) -> list:
    out = [f"**{md_prose(_heading(loop['plant_name']))}** under the **{md_prose(loop['law_name'])}**", ""]
    out += _md_steps(loop["steps"]) + ["**Closed loop**", ""] + [_md_display(e) for e in loop["closed"]]
    if loop["solvable"]:
        out += ["", f"solvable when {_md_math(loop['solvable'])}"]
    return out + [""]


def render_md_page(topic: dict) -> str:
    out = [f"# {md_prose(topic['slug'])}: {md_prose(topic['title'])}", ""]
    for paragraph in topic["text"].split("\n\n"):
        if paragraph.strip():
            out += [md_prose(" ".join(paragraph.split())), ""]
    out += ["[Index](index.md)", "", "## The loop", ""]
    for loop in _loops(topic):
        out += _md_loop(loop)
    out += ["## Claims", ""]
    for c in topic["claims"]:
        out += _md_claim(c)
    if topic["figures"]:
        out += ["## Figures", ""]
        for f in topic["figures"]:
            out += [f"![{md_prose(f['alt'])}](figures/{f['file']}.svg)", "", f"*{md_prose(f['caption'])}*", ""]
    return "\n".join(out).rstrip() + "\n"


def _settings_lines(settings: dict) -> list:
    versions = ", ".join(f"{k} {v}" for k, v in settings["versions"].items())
    return [f"seed {settings['seed']}, {settings['draws']} draws per claim", f"versions: {versions}"]


def render_md_index(data: dict) -> str:
    out = [f"# {md_prose(data['settings']['title'])}", "",
           "Built by `controlproofs notes` from the derivations; every claim is derived with SymPy and "
           "checked by simulation. Do not edit: rebuild.", ""]
    for t in data["topics"]:
        if t["section"]:
            out += [f"## {md_prose(t['section'])}", "", "| claim | statement | symbolic | numeric |", "|---|---|---|---|"]
        for c in t["claims"]:
            link = f"{page_name(t['slug'])}.md#{c['id'].replace('/', '').lower()}"
            out.append(f"| [`{c['id']}`]({link}) | {md_prose(c['statement'])} | {c['symbolic']} | "
                       f"{md_prose(numeric_short(c['numeric']))} |")
        if t is not data["topics"][-1] and data["topics"][data["topics"].index(t) + 1]["section"]:
            out.append("")
    out += ["", "## Where the lecture is imprecise", ""]
    for t, c in all_audits(data):
        out += _md_audit(c)
    out += ["## Topics", ""] + [f"- [{md_prose(t['slug'])}]({page_name(t['slug'])}.md): {md_prose(t['title'])}"
                                for t in data["topics"]]
    out += ["", "## Build settings", ""] + [f"- {md_prose(line)}" for line in _settings_lines(data["settings"])]
    return "\n".join(out).rstrip() + "\n"


# --- HTML -----------------------------------------------------------------------------------------

#: The HTML pages' one stylesheet, written beside them.
STYLESHEET = "notes.css"
CSS = """
body { font: 17px/1.55 Georgia, 'DejaVu Serif', serif; color: #1d1d1f; margin: 0; background: #fdfdfb; }
main { max-width: 52rem; margin: 0 auto; padding: 1rem 1.5rem 4rem; }
nav { max-width: 52rem; margin: 0 auto; padding: .8rem 1.5rem; font-size: .9rem; border-bottom: 1px solid #ddd; }
h1 { font-size: 1.7rem; line-height: 1.25; } h2 { margin-top: 2.2rem; border-bottom: 1px solid #e4e4e4; }
h3 { margin-top: 2rem; font-family: ui-monospace, 'DejaVu Sans Mono', monospace; font-size: 1.05rem; }
code, .id { font-family: ui-monospace, 'DejaVu Sans Mono', monospace; font-size: .92em; }
math { font-size: 1.08em; } td math { math-style: normal; }
math[display="block"] { margin: .5rem 0 .8rem; overflow-x: auto; overflow-y: hidden; }
.statement { font-style: italic; border-left: 3px solid #999; padding-left: .8rem; }
.verdict { font-family: system-ui, sans-serif; font-size: .9rem; padding: .35rem .6rem; border-radius: 4px; }
.passed { background: #e8f4ea; } .failed { background: #fbe9e9; }
.audit { border: 2px solid #c77d00; background: #fff7e6; padding: .2rem 1rem .6rem; margin: 1rem 0; border-radius: 4px; }
.audit h4 { margin: .6rem 0 .3rem; color: #8a5600; }
table { border-collapse: collapse; font-size: .88rem; width: 100%; }
th, td { border-bottom: 1px solid #e2e2e2; padding: .3rem .45rem; text-align: left; vertical-align: top; }
figure { margin: 1.5rem 0; } figure img { max-width: 100%; height: auto; }
figcaption { font-size: .9rem; color: #444; }
ol.steps li { margin-bottom: .35rem; }
"""


def h(text: str) -> str:
    return html.escape(text, quote=True)


def _mathml(forms: dict, display: bool = False) -> str:
    body = forms["mathml"]
    return f'<math display="block">{body}</math>' if display else f"<math>{body}</math>"


def _html_document(title: str, nav: str, body: list) -> str:
    return "\n".join(['<!DOCTYPE html>', '<html lang="en">', "<head>", '<meta charset="utf-8">',
                      '<meta name="viewport" content="width=device-width, initial-scale=1">',
                      f"<title>{h(title)}</title>", f'<link rel="stylesheet" href="{STYLESHEET}">', "</head>",
                      "<body>",
                      f"<nav>{nav}</nav>", "<main>", *body, "</main>", "</body>", "</html>"]) + "\n"


def anchor(cid: str) -> str:
    return cid.replace("/", "-")


def _html_audit(c: dict) -> list:
    out = ['<aside class="audit">', f"<h4>Where the lecture is imprecise: <span class=\"id\">{h(c['id'])}</span></h4>",
           "<table><tr><th>reading of the lecture's words</th><th>the lecture</th><th>the exact analysis</th>"
           "<th>verdict</th></tr>"]
    for a in c["audit"]:
        out.append(f"<tr><td>{h(a['reading'])}</td><td>{_mathml(a['lecture'])}</td><td>{_mathml(a['exact'])}</td>"
                   f"<td><strong>{_holds(a['holds'])}</strong>: {h(a['explanation'])}</td></tr>")
    return out + ["</table>", "</aside>"]


def _html_steps(steps: list, first: int = 1) -> list:
    if not steps:
        return []
    items = [f"<li>{h(s['text'])}" + (_mathml(s["math"], True) if s["math"] else "") + "</li>" for s in steps]
    return [f'<ol class="steps" start="{first}">', *items, "</ol>"]


def _html_claim(c: dict, on_page: bool = True) -> list:
    out = [f'<section id="{anchor(c["id"])}">', f"<h3>{h(c['id'])}</h3>", f'<p class="statement">{h(c["statement"])}</p>']
    if _has_verdict(c):
        status = "passed" if c["passed"] else "failed"
        out.append(f'<p class="verdict {status}"><strong>{status}</strong>: {h(verdict_text(c))}</p>')
    first, steps, lead = _own_steps(c, on_page)
    out += ["<h4>Derivation</h4>"] + ([f"<p>{h(lead)}</p>"] if lead else []) + _html_steps(steps, first)
    out += ["<h4>Quantities</h4>", "<table><tr><th>quantity</th><th>derived</th><th>the lecture's form</th>"
            + ("<th>symbolic</th><th>numeric</th>" if _has_verdict(c) else "") + "</tr>"]
    for q in c["quantities"]:
        row = f"<tr><td><code>{h(q['name'])}</code></td><td>{_mathml(q['derived'])}</td><td>{_mathml(q['claimed'])}</td>"
        if "symbolic" in q:
            row += (f"<td>{h(q['symbolic'])}</td><td>{h(q['numeric'])} (max error {h(error_bound(q['max_error']))}, "
                    f"tolerance {q['tolerance']:g})</td>")
        out.append(row + "</tr>")
    out.append("</table>")
    region = _mathml(c["region"]) if c["region"] else "every value the symbols' assumptions allow"
    draws = ", ".join(f"{_mathml(p['math'])} in [{lo}, {hi}]" for p, lo, hi in _ranges(c))
    out.append(f"<p><strong>Admissible region:</strong> {region}. Draws from {draws}.</p>")
    if c["audit"]:
        out += _html_audit(c)
    out += [f"<p><em>Note.</em> {h(n)}</p>" for n in c["notes"]]
    if c["references"]:
        out.append(f"<p><strong>References:</strong> {h('; '.join(c['references']))}</p>")
    return out + ["</section>"]


def render_claim_html(c: dict) -> str:
    """One claim as an HTML fragment (its section of a page): what a notebook shows of a claim."""
    return "\n".join(_html_claim(c, on_page=False)) + "\n"


def render_verdict_html(c: dict, answers: dict) -> str:
    """A verdict as an HTML fragment: the outcome, each quantity's verdicts and the answers."""
    status = "passed" if c["passed"] else "failed"
    out = [f'<div><p class="verdict {status}"><strong>{h(c["id"])}: {status}</strong>: {h(verdict_text(c))}</p>',
           "<table><tr><th>quantity</th><th>derived</th><th>symbolic</th><th>numeric</th></tr>"]
    for q in c["quantities"]:
        out.append(f"<tr><td><code>{h(q['name'])}</code></td><td>{_mathml(q['derived'])}</td>"
                   f"<td>{h(q['symbolic'])}</td><td>{h(q['numeric'])} (max error {h(error_bound(q['max_error']))}, "
                   f"tolerance {q['tolerance']:g})</td></tr>")
    out.append("</table>")
    for name, a in answers.items():
        out.append(render_answer_html(name, a))
    return "\n".join(out) + "</div>\n"


def render_answer_html(name: str, a: dict) -> str:
    """An answer's grade and the reason, as an HTML fragment."""
    return (f"<p><strong>answer <code>{h(name)} = {h(a['given'])}</code>: {h(a['verdict'].upper())}</strong><br>"
            f"{h(a['reason'])}</p>")


def render_claim_latex_cell(c: dict) -> str:
    """A claim for a notebook's ``text/latex`` display, which MathJax typesets: prose stays plain
    text (only ``$`` escaped), the steps and quantities are displayed maths."""
    prose = lambda text: text.replace("$", r"\$")  # noqa: E731
    out = [f"{prose(c['id'])}: {prose(c['statement'])}"]
    for i, s in enumerate(c["steps"], 1):
        out.append(f"{i}. {prose(s['text'])}" + (f" $$ {s['math']['latex']} $$" if s["math"] else ""))
    out += [rf"$$ \text{{{q['name'].replace('_', ' ')}}} = {q['derived']['latex']} $$" for q in c["quantities"]]
    return "\n\n".join(out)


def _html_loop(loop: dict) -> list:
    out = [f"<p><strong>{h(_heading(loop['plant_name']))}</strong> under the <strong>{h(loop['law_name'])}</strong></p>"]
    out += _html_steps(loop["steps"]) + ["<p><strong>Closed loop</strong></p>"]
    out += [_mathml(e, True) for e in loop["closed"]]
    if loop["solvable"]:
        out.append(f"<p>solvable when {_mathml(loop['solvable'])}</p>")
    return out


def _nav(data: dict, topic: dict | None) -> str:
    links = ['<a href="index.html">Index</a>']
    if topic is not None:
        slugs = [t["slug"] for t in data["topics"]]
        i = slugs.index(topic["slug"])
        if i > 0:
            links.append(f'<a href="{page_name(slugs[i - 1])}.html">&#8592; {h(slugs[i - 1])}</a>')
        if i + 1 < len(slugs):
            links.append(f'<a href="{page_name(slugs[i + 1])}.html">{h(slugs[i + 1])} &#8594;</a>')
    return " &#183; ".join(links)


def render_html_page(topic: dict, data: dict) -> str:
    body = [f"<h1>{h(topic['slug'])}: {h(topic['title'])}</h1>"]
    body += [f"<p>{h(' '.join(p.split()))}</p>" for p in topic["text"].split("\n\n") if p.strip()]
    body.append("<h2>The loop</h2>")
    for loop in _loops(topic):
        body += _html_loop(loop)
    body.append("<h2>Claims</h2>")
    for c in topic["claims"]:
        body += _html_claim(c)
    if topic["figures"]:
        body.append("<h2>Figures</h2>")
        for f in topic["figures"]:
            body.append(f'<figure><img src="figures/{h(f["file"])}.svg" alt="{h(f["alt"])}" width="{f["width"]}" '
                        f'height="{f["height"]}"><figcaption>{h(f["caption"])}</figcaption></figure>')
    return _html_document(f"{topic['slug']} · controlproofs notes", _nav(data, topic), body)


def render_html_index(data: dict) -> str:
    body = [f"<h1>{h(data['settings']['title'])}</h1>",
            "<p>Built by <code>controlproofs notes</code> from the derivations; every claim is derived with SymPy "
            "and checked by simulation.</p>"]
    for t in data["topics"]:
        if t["section"]:
            if len(body) > 2:
                body.append("</table>")
            body += [f"<h2>{h(t['section'])}</h2>",
                     "<table><tr><th>claim</th><th>statement</th><th>symbolic</th><th>numeric</th></tr>"]
        for c in t["claims"]:
            body.append(f'<tr><td><a class="id" href="{page_name(t["slug"])}.html#{anchor(c["id"])}">{h(c["id"])}</a>'
                        f"</td><td>{h(c['statement'])}</td><td>{h(c['symbolic'])}</td>"
                        f"<td>{h(numeric_short(c['numeric']))}</td></tr>")
    body += ["</table>", "<h2>Where the lecture is imprecise</h2>"]
    for t, c in all_audits(data):
        body += _html_audit(c)
    body += ["<h2>Topics</h2>", "<ul>"] + [f'<li><a href="{page_name(t["slug"])}.html">{h(t["slug"])}</a>: '
                                           f"{h(t['title'])}</li>" for t in data["topics"]] + ["</ul>"]
    body += ["<h2>Build settings</h2>", "<ul>"] + [f"<li>{h(line)}</li>" for line in _settings_lines(data["settings"])]
    body.append("</ul>")
    return _html_document(data["settings"]["title"], _nav(data, None), body)


# --- LaTeX ----------------------------------------------------------------------------------------

TEX_PREAMBLE = r"""% The preamble of the notes (controlproofs notes); a claim's fragment from
% `controlproofs derive ID --format latex` compiles inside \begin{document} after it.
\documentclass[11pt,a4paper]{article}
\usepackage[T1]{fontenc}
\usepackage[utf8]{inputenc}
\usepackage{lmodern}
\usepackage[margin=2.3cm]{geometry}
\usepackage{amsmath,amssymb}
\usepackage{graphicx}
\usepackage{longtable,booktabs,array}
\usepackage[hidelinks]{hyperref}
\ifdefined\pdftrailerid \pdftrailerid{} \fi
\setlength{\parindent}{0pt}
\setlength{\parskip}{0.5ex plus 0.3ex}
\setlength{\emergencystretch}{3em}
\allowdisplaybreaks
% \cpfit{maths}: a display that still does not fit the line after splitting is scaled to fit.
\newsavebox{\cpbox}
\newcommand{\cpfit}[1]{\sbox{\cpbox}{$\displaystyle #1$}%
  \ifdim\wd\cpbox>0.97\linewidth\resizebox{0.97\linewidth}{!}{\usebox{\cpbox}}\else\usebox{\cpbox}\fi}
\newcommand{\cpinline}[1]{\sbox{\cpbox}{$#1$}%
  \ifdim\wd\cpbox>0.5\linewidth\resizebox{0.5\linewidth}{!}{\usebox{\cpbox}}\else\usebox{\cpbox}\fi}
% the audit box: the lecture's words against the exact analysis
\newenvironment{cpaudit}[1]{\par\medskip\noindent\begin{minipage}{\linewidth}\hrule\smallskip
  \textbf{Where the lecture is imprecise} (\texttt{#1})\par\smallskip}{\smallskip\hrule\end{minipage}\par\medskip}
"""

_TEX_SPECIAL = {"\\": r"\textbackslash{}", "{": r"\{", "}": r"\}", "$": r"\$", "&": r"\&", "#": r"\#",
                "^": r"\textasciicircum{}", "_": r"\_", "%": r"\%", "~": r"\textasciitilde{}"}
_TEX_RE = re.compile("|".join(re.escape(c) for c in _TEX_SPECIAL))


def tex_prose(text: str) -> str:
    """Prose for a LaTeX document: every special character escaped, lines allowed to break after
    a slash.

    >>> tex_prose("limsup |v| <= D/k_p, 50% of x^2")
    'limsup |v| <= D/\\\\allowbreak{}k\\\\_p, 50\\\\% of x\\\\textasciicircum{}2'
    """
    escaped = _TEX_RE.sub(lambda m: _TEX_SPECIAL[m.group()], text)
    return escaped.replace("/", r"/\allowbreak{}")


def tex_caption(title: str) -> str:
    """A figure's mathtext title as LaTeX: its ``$...$`` kept as maths, the prose between escaped."""
    parts = re.split(r"(\$[^$]*\$)", title)
    return "".join(part if part.startswith("$") and part.endswith("$") and len(part) > 1 else tex_prose(part)
                   for part in parts)


def _tex_id(cid: str) -> str:
    return r"\texttt{" + tex_prose(cid).replace("-", r"-\allowbreak{}") + "}"


def _tex_math(forms: dict) -> str:
    return r"\(\cpinline{" + forms["latex"] + r"}\)"


def _tex_display(forms: dict) -> str:
    return r"\[ \cpfit{" + forms["display"] + r"} \]"


def _tex_steps(steps: list, first: int = 1) -> list:
    if not steps:
        return []
    out = [r"\begin{enumerate}", rf"  \setcounter{{enumi}}{{{first - 1}}}"] if first > 1 else [r"\begin{enumerate}"]
    out += [r"  \item " + tex_prose(s["text"]) + (" " + _tex_display(s["math"]) if s["math"] else "") for s in steps]
    return out + [r"\end{enumerate}"]


def render_tex_claim(c: dict, level: str = "subsection", on_page: bool = False) -> str:
    """One claim as a LaTeX fragment: statement, verdict, derivation, quantities, region, audit,
    notes and references (what ``derive`` prints as text). ``on_page``: within its topic's section,
    where the steps that close the loop stand once above."""
    out = [rf"\{level}{{{_tex_id(c['id'])}}}", r"\label{claim:" + c["id"] + "}",
           r"\emph{" + tex_prose(c["statement"]) + "}",
           ""]
    if _has_verdict(c):
        out += [r"\textbf{Verdict:} " + ("passed" if c["passed"] else "FAILED") + ": " + tex_prose(verdict_text(c)) + ".",
                ""]
    first, steps, lead = _own_steps(c, on_page)
    out += [r"\textbf{Derivation}"] + ([tex_prose(lead)] if lead else []) + _tex_steps(steps, first)
    out += [r"\textbf{Quantities}", r"\begin{itemize}"]
    for q in c["quantities"]:
        line = (r"  \item \texttt{" + tex_prose(q["name"]) + "}, derived: " + _tex_display(q["derived"]) +
                "the lecture's form: " + _tex_display(q["claimed"]))
        if "symbolic" in q:
            line += tex_prose(f"Symbolic {q['symbolic']}; numeric {q['numeric']} (max error "
                              f"{error_bound(q['max_error'])}, tolerance {q['tolerance']:g}).")
        out.append(line)
    out.append(r"\end{itemize}")
    region = _tex_math(c["region"]) if c["region"] else "every value the symbols' assumptions allow"
    draws = ", ".join(f"{_tex_math(p['math'])} in [{lo}, {hi}]" for p, lo, hi in _ranges(c))
    out += [r"\textbf{Admissible region:} " + region + ". Draws from " + draws + ".", ""]
    if c["audit"]:
        out += _tex_audit(c)
    out += [r"\emph{Note.} " + tex_prose(n) + "\n" for n in c["notes"]]
    if c["references"]:
        out += [r"\textbf{References:} " + tex_prose("; ".join(c["references"])), ""]
    return "\n".join(out) + "\n"


def _tex_audit(c: dict) -> list:
    out = [r"\begin{cpaudit}{" + tex_prose(c["id"]) + "}", r"\begin{itemize}"]
    for a in c["audit"]:
        out.append(r"  \item \emph{" + tex_prose(a["reading"]) + "}: the lecture " + _tex_display(a["lecture"]) +
                   "the exact analysis " + _tex_display(a["exact"]) + r"\textbf{" + _holds(a["holds"]) + "} (" +
                   tex_prose(a["explanation"]) + ").")
    return out + [r"\end{itemize}", r"\end{cpaudit}", ""]


def _tex_loop(loop: dict) -> list:
    out = [r"\textbf{" + tex_prose(_heading(loop["plant_name"])) + r"} under the \textbf{" +
           tex_prose(loop["law_name"]) + "}"] + _tex_steps(loop["steps"])
    out += [r"\textbf{Closed loop}"] + [_tex_display(e) for e in loop["closed"]]
    if loop["solvable"]:
        out.append("solvable when " + _tex_math(loop["solvable"]))
    return out + [""]


def render_tex_topic(topic: dict) -> str:
    out = [r"\section{" + tex_prose(topic["slug"]) + "}", r"\label{topic:" + topic["slug"] + "}",
           r"\textbf{" + tex_prose(topic["title"]) + "}", ""]
    out += [tex_prose(" ".join(p.split())) + "\n" for p in topic["text"].split("\n\n") if p.strip()]
    out += [r"\subsection*{The loop}"] + _tex_loop_all(topic)
    for c in topic["claims"]:
        out.append(render_tex_claim(c, on_page=True))
    for f in topic["figures"]:
        out += [r"\begin{figure}[htbp]", r"\centering", r"\includegraphics[width=0.8\linewidth]{figures/" + f["file"] +
                ".pdf}", r"\caption{" + tex_caption(f["title"]) + "}", r"\end{figure}", ""]
    return "\n".join(out) + "\n"


def _tex_loop_all(topic: dict) -> list:
    return [line for loop in _loops(topic) for line in _tex_loop(loop)]


def render_tex_document(data: dict) -> str:
    out = [r"\input{preamble}", r"\title{" + tex_prose(data["settings"]["title"]) + "}",
           r"\author{built by \texttt{controlproofs notes}}", r"\date{}", r"\begin{document}", r"\maketitle",
           r"\tableofcontents", r"\clearpage", r"\section*{The claims}", r"\addcontentsline{toc}{section}{The claims}",
           r"\begin{longtable}{@{}>{\raggedright}p{0.29\linewidth}>{\raggedright}p{0.41\linewidth}p{0.1\linewidth}"
           r"p{0.1\linewidth}@{}}", r"\toprule claim & statement & symbolic & numeric \\ \midrule \endhead"]
    for t in data["topics"]:
        for c in t["claims"]:
            link = r"\hyperref[claim:" + c["id"] + "]{" + _tex_id(c["id"]) + "}"
            out.append(" & ".join([link, tex_prose(c["statement"]), c["symbolic"], c["numeric"]["status"]]) + r" \\")
    out += [r"\bottomrule", r"\end{longtable}", r"\section*{Where the lecture is imprecise}",
            r"\addcontentsline{toc}{section}{Where the lecture is imprecise}"]
    for _, c in all_audits(data):
        out += _tex_audit(c)
    out += [r"\section*{Build settings}", r"\begin{itemize}"] + [r"  \item " + tex_prose(line)
                                                                  for line in _settings_lines(data["settings"])]
    out += [r"\end{itemize}", r"\clearpage"]
    section = None
    for t in data["topics"]:
        if t["section"] and t["section"] != section:
            section = t["section"]
            out.append(r"\part*{" + tex_prose(section) + "}")
        out.append(render_tex_topic(t))
    out.append(r"\end{document}")
    return "\n".join(out) + "\n"


# --- notebooks ------------------------------------------------------------------------------------


def _cell(kind: str, source: str, number: int) -> dict:
    cell = {"cell_type": kind, "id": f"cell-{number:03d}", "metadata": {}, "source": source.splitlines(keepends=True)}
    if kind == "code":
        cell.update(execution_count=None, outputs=[])
    return cell


def render_notebook(topic: dict, settings: dict) -> str:
    """A notebook (nbformat 4.5) whose cells rebuild the topic's derivations and run their checks
    with the public API, and draw its figures. Saved without outputs."""
    seed, draws = settings["seed"], settings["draws"]
    cells = [("markdown", f"# {md_prose(topic['slug'])}: {md_prose(topic['title'])}\n\n" +
              "\n\n".join(md_prose(" ".join(p.split())) for p in topic["text"].split("\n\n") if p.strip())),
             ("code", "import controlproofs as cp" + "".join(
                 f"\ncp.add_derivations({folder!r})  # as given to controlproofs notes --derivations"
                 for folder in settings.get("derivations", ())))]
    for c in topic["claims"]:
        cells += [("markdown", f"## `{c['id']}`\n\n> {md_prose(c['statement'])}"),
                  ("code", f"claim = cp.get_claim({c['id']!r})\nclaim"),
                  ("code", f"verdict = cp.check_claim(claim, seed={seed}, draws={draws})\nverdict")]
    if topic["figures"]:
        cells.append(("code", "from controlproofs.plotting import plot_figure"))
        cells += [("code", f"plot_figure(cp.get_figure({f['name']!r}))") for f in topic["figures"]]
    notebook = {"cells": [_cell(kind, source, i) for i, (kind, source) in enumerate(cells, 1)],
                "metadata": {"kernelspec": {"display_name": "Python 3", "language": "python", "name": "python3"},
                             "language_info": {"name": "python"}},
                "nbformat": 4, "nbformat_minor": 5}
    return json.dumps(notebook, indent=1, sort_keys=True, ensure_ascii=False) + "\n"
