"""The pages of the lecture notes, rendered from plain data: Markdown, HTML, LaTeX and notebooks.

The data is what :mod:`controlproofs.notes` collects (``{"settings", "topics"}``), each claim a
:func:`~controlproofs.report.claim_notes` dict with its maths already typeset and its prose in
parts (text, and maths in LaTeX and MathML: :func:`controlproofs.prose.forms`), so nothing here
computes or imports SymPy: a rebuild from cached data is string work. Every output is a function
of the derivations alone: no dates, no paths of this machine, and no digits of a numerical error
(they move with the machine's round-off); two builds give the same bytes.

The pages read as lecture notes: a topic's title is the lecture's words, with its id as a small
anchor; the steps that close a loop, and the steps several claims share, are shown once; a
quantity whose derived form is the stated one is shown once.
"""

from __future__ import annotations

import html
import json
import re

# --- shared pieces --------------------------------------------------------------------------------


def page_name(slug: str) -> str:
    """The file name (without suffix) of a topic's page: ``first-order--pd``."""
    return slug.replace("/", "--")


def anchor(cid: str) -> str:
    """The fragment that links to a claim: ``first-order-pd-closed-loop``."""
    return cid.replace("/", "-")


_SYMBOLIC = {"proved": "Proved", "refuted": "Refuted", "unproved": "Not proved"}


def verdict_line(c: dict) -> str:
    """A claim's verdict in one short sentence: ``Proved; the simulation agrees (5 draws, seed 0).``

    >>> verdict_line({"passed": True, "symbolic": "proved",
    ...               "numeric": {"status": "passed", "tolerance": 1e-6, "draws": 5, "seed": 0}})
    'Proved; the simulation agrees (5 draws, seed 0).'
    """
    n = c["numeric"]
    said = _SYMBOLIC.get(c["symbolic"], c["symbolic"])
    runs = f"{n['draws']} draw{'s' if n['draws'] != 1 else ''}, seed {n['seed']}"
    simulation = {"passed": f"the simulation agrees ({runs})", "failed": f"the simulation disagrees ({runs})",
                  "skipped": "not simulated"}.get(n["status"], n["status"])
    if c.get("symbolic_only"):
        return f"{said}; symbolic only: some quantity is not simulated."
    return f"{said}; {simulation}." if c["passed"] else f"Failed: {said.lower()}; {simulation}."


def _status_class(c: dict) -> str:
    return "passed" if c["passed"] else "symbolic-only" if c.get("symbolic_only") else "failed"


def verdict_word(c: dict) -> str:
    """A claim's verdict in a word or two, for a table: ``proved``, ``checked`` (simulated, not
    proved), ``failed``.

    >>> verdict_word({"passed": True, "symbolic": "proved", "numeric": {"status": "passed"}})
    'proved'
    """
    if "symbolic" not in c:
        return "not checked"
    if c.get("symbolic_only"):
        return "proved, symbolic only"
    if not c["passed"]:
        return "failed"
    return "proved" if c["symbolic"] == "proved" else "checked by simulation"


def quantity_check(q: dict) -> str:
    """How one quantity was checked: ``proved; simulated within 1e-06``."""
    symbolic = {"proved": "proved", "refuted": "refuted", "unproved": "not proved"}.get(q["symbolic"], q["symbolic"])
    numeric = {"passed": q.get("summary") or f"simulated within {q['tolerance']:g}",
               "failed": "the simulation disagrees", "skipped": "not simulated"}.get(q["numeric"], q["numeric"])
    return f"{symbolic}; {numeric}"


def _holds(value) -> str:
    return {True: "Holds", False: "Does not hold", None: "Undecided"}[value]


def _has_verdict(c: dict) -> bool:
    return "symbolic" in c


def all_audits(data: dict) -> list:
    """``(topic, claim)`` for every claim that carries an audit, in lecture order."""
    return [(t, c) for t in data["topics"] for c in t["claims"] if c["audit"]]


def audits_title(data: dict) -> str:
    """The heading of the audits: the lecture's notes set its words against the analysis; one's
    own derivations' notes have readings checked."""
    return "Where the lecture is imprecise" if _is_lecture(data) else "Readings checked"


def _is_lecture(data: dict) -> bool:
    return any(t.get("lecture", True) for t in data["topics"])


def _stated(topic: dict) -> str:
    """What a claim's own form is called: the lecture's, or the statement's in one's own notes."""
    return "the lecture's form" if topic.get("lecture", True) else "as stated"


def _loops(topic: dict) -> list:
    """The distinct loops of a topic's claims, in order of first use."""
    seen, out = set(), []
    for c in topic["claims"]:
        key = json.dumps(c["loop"], sort_keys=True)
        if key not in seen:
            seen.add(key)
            out.append(c["loop"])
    return out


def _capitalised(prose: dict) -> dict:
    """Prose with its first letter a capital (a plant's name opening a sentence)."""
    parts = [dict(p) for p in prose["parts"]]
    if parts and "text" in parts[0]:
        parts[0]["text"] = parts[0]["text"][:1].upper() + parts[0]["text"][1:]
    return {"plain": prose["plain"][:1].upper() + prose["plain"][1:], "parts": parts}


def derivations(topic: dict | None, claims: list) -> dict:
    """For each claim id, its derivation as the pieces a page shows, in order:
    ``("steps", first, steps)``, steps numbered from ``first``, or ``("same", first, last, source)``,
    a sentence saying that steps ``first`` to ``last`` are shown already: ``source`` is ``"loop"``
    (they close the loop, under "The loop") or the earlier claim that has the same steps at the same
    places. That happens on a topic page (``topic`` given) only; a claim alone shows every step.

    >>> step = {"text": "t", "math": None}
    >>> a, b = {"id": "a", "steps": [step, step], "loop_steps": 1}, {"id": "b", "steps": [step, step, step]}
    >>> [piece[:3] for piece in derivations({}, [a, b])["b"]]  # b's first two steps are a's
    [('same', 1, 2), ('steps', 3, [{'text': 't', 'math': None}])]
    """
    out, earlier = {}, []
    for c in claims:
        steps = c["steps"]
        where = []  # for each step: "loop", an earlier claim, or None (shown here)
        for i, s in enumerate(steps):
            if topic is None:
                where.append(None)
            elif i < c.get("loop_steps", 0):
                where.append("loop")
            else:
                where.append(next((e for e in earlier if i < len(e["steps"]) and e["steps"][i] == s), None))
        pieces, i = [], 0
        while i < len(steps):
            j = i
            while j + 1 < len(steps) and where[j + 1] is where[i]:
                j += 1
            pieces.append(("steps", i + 1, steps[i:j + 1]) if where[i] is None else ("same", i + 1, j + 1, where[i]))
            i = j + 1
        out[c["id"]] = pieces
        earlier.append(c)
    return out


def _same_words(first: int, last: int, source) -> tuple:
    """``(before, name, after)``: the sentence that points to steps shown already, around the name
    of where they are (a link in each format)."""
    if source == "loop":
        steps = f"Step {first} closes" if first == last else f"Steps {first} to {last} close"
        return f"{steps} the loop (under ", "The loop", ", above)."
    steps = f"Step {first} is that" if first == last else f"Steps {first} to {last} are those"
    return f"{steps} of ", source["heading"], ", above."


def _ranges(c: dict) -> list:
    return [(p, f"{p['low']:g}", f"{p['high']:g}") for p in c["parameters"]]


def _plural(n: int, word: str) -> str:
    return f"{n} {word}{'' if n == 1 else 's'}"


def _settings_lines(settings: dict) -> list:
    return [f"seed {settings['seed']}, {_plural(settings['draws'], 'draw')} per claim; each numerical check "
            "passes within the tolerance it names"]


def _intro(data: dict) -> str:
    n = sum(len(t["claims"]) for t in data["topics"])
    what = "the lecture's claims" if _is_lecture(data) else "the claims"
    return (f"{_plural(len(data['topics']), 'topic')}, {_plural(n, 'claim')}: {what} derived with SymPy, step by step, "
            "and each checked by simulation at random admissible parameters. Built by controlproofs notes from the "
            "derivations; rebuild rather than edit.")


# --- Markdown -------------------------------------------------------------------------------------

_MD_SPECIAL = re.compile(r"([\\`*_\[\]<>$|#])")


def md_prose(text: str) -> str:
    """Plain text for Markdown: the characters that would start markup or maths escaped."""
    return _MD_SPECIAL.sub(r"\\\1", text)


def md_text(prose: dict) -> str:
    """Prose for Markdown: the text escaped, the maths inline LaTeX."""
    return "".join(md_prose(p["text"]) if "text" in p else f"${p['latex']}$" for p in prose["parts"])


def _md_math(forms: dict) -> str:
    return f"${forms['latex']}$"


def _md_display(forms: dict) -> str:
    return f"$$\n{forms['display']}\n$$"


def _md_steps(steps: list, first: int = 1) -> list:
    out = []
    for i, s in enumerate(steps, first):
        out.append(f"{i}. {md_text(s['text'])}")
        if s["math"]:
            out += ["", "   " + _md_display(s["math"]).replace("\n", "\n   ")]
        out.append("")
    return out


def _md_derivation(pieces: list) -> list:
    out = []
    for piece in pieces:
        if piece[0] == "steps":
            out += _md_steps(piece[2], piece[1])
        else:
            before, name, after = _same_words(*piece[1:])
            target = "the-loop" if piece[3] == "loop" else anchor(piece[3]["id"])
            out += [f"{md_prose(before)}[{md_prose(name)}](#{target}){md_prose(after)}", ""]
    return out


def _md_claim(c: dict, topic: dict | None = None, plan: dict | None = None) -> list:
    out = [f"### {md_prose(c['heading'])} <a id=\"{anchor(c['id'])}\"></a>", "", f"`{c['id']}`", "",
           f"> {md_text(c['statement'])}", ""]
    if _has_verdict(c):
        out += [f"**{md_prose(verdict_line(c))}**", ""]
    out += ["**Derivation**", ""] + _md_derivation((plan or derivations(None, [c]))[c["id"]])
    stated = _stated(topic or {})
    out += ["**Quantities**", ""]
    for q in c["quantities"]:
        line = f"- `{q['name']}` = {_md_math(q['derived'])}"
        line += f" ({stated})" if q["same"] else f"; {stated}: {_md_math(q['claimed'])}"
        if "symbolic" in q:
            line += f"; {md_prose(quantity_check(q))}"
        out.append(line + ".")
    out.append("")
    region = _md_math(c["region"]) if c["region"] else "every value the symbols' assumptions allow"
    out += [f"**Admissible region:** {region}. Draws from "
            + ", ".join(f"{_md_math(p['math'])} in [{lo}, {hi}]" for p, lo, hi in _ranges(c)) + ".", ""]
    if c["audit"]:
        out += _md_audit(c, _audit_name(topic))
    for note in c["notes"]:
        out += [f"*Note.* {md_text(note)}", ""]
    if c["references"]:
        out += ["**References:** " + md_prose("; ".join(c["references"])), ""]
    return out


def _audit_name(topic: dict | None) -> str:
    return "Where the lecture is imprecise" if (topic or {}).get("lecture", True) else "Readings checked"


def _md_audit(c: dict, title: str, link: str = "") -> list:
    name = f"[{md_prose(c['heading'])}]({link}#{anchor(c['id'])})" if link else md_prose(c["heading"])
    out = [f"> **{title}** ({name})", ">"]
    for a in c["audit"]:
        shown = "; ".join(f"{md_text(s['label'])}: {_md_math(s['math'])}" for s in a["shown"])
        out += [f"> - *{md_text(a['reading'])}*. {shown}. **{_holds(a['holds'])}:** {md_text(a['explanation'])}."]
    return out + [""]


def _md_loop(loop: dict) -> list:
    out = [f"**{md_text(_capitalised(loop['plant_name']))}** under the **{md_text(loop['law_name'])}**", ""]
    out += _md_steps(loop["steps"]) + ["**Closed loop**", ""] + [_md_display(e) for e in loop["closed"]]
    if loop["solvable"]:
        out += ["", f"solvable when {_md_math(loop['solvable'])}"]
    return out + [""]


def _md_figures(topic: dict) -> list:
    out = []
    for k, f in enumerate(topic["figures"], 1):
        caption = f"Figure {k}. {md_text(f['title'])}." + (f" {md_text(f['caption'])}" if f["caption"] else "")
        out += [f"![{md_prose(f['alt'])}](figures/{f['file']}.svg)", "", f"*{caption}*", ""]
    return out


def render_md_page(topic: dict) -> str:
    out = [f"# {md_text(topic['title'])}", "", f"`{topic['slug']}` · [Index](index.md)", ""]
    if topic["lede"]:
        out += [f"*{md_text(topic['lede'])}*", ""]
    for paragraph in topic["text"]:
        out += [md_text(paragraph), ""]
    out += ["## The loop", ""]
    for loop in _loops(topic):
        out += _md_loop(loop)
    out += ["## Claims", ""]
    plan = derivations(topic, topic["claims"])
    for c in topic["claims"]:
        out += _md_claim(c, topic, plan)
    if topic["figures"]:
        out += ["## Figures", ""] + _md_figures(topic)
    return "\n".join(out).rstrip() + "\n"


def render_md_index(data: dict) -> str:
    out = [f"# {md_prose(data['settings']['title'])}", "", md_prose(_intro(data)), "", "## Topics", ""]
    for t in data["topics"]:
        if t["section"]:
            out += ["", f"**{md_text(t['section'])}**", ""]
        lede = f": {md_text(t['lede'])}" if t["lede"] else ""
        out.append(f"- [{md_text(t['title'])}]({page_name(t['slug'])}.md){lede}")
    out += ["", "## The claims", "", "| claim | statement | verdict |", "|---|---|---|"]
    for t in data["topics"]:
        for c in t["claims"]:
            link = f"{page_name(t['slug'])}.md#{anchor(c['id'])}"
            out.append(f"| [{md_prose(c['heading'])}]({link}) `{c['id']}` | {md_text(c['statement'])} | "
                       f"{verdict_word(c)} |")
    audits = all_audits(data)
    if audits:
        out += ["", f"## {audits_title(data)}", ""]
        for t, c in audits:
            out += _md_audit(c, audits_title(data), f"{page_name(t['slug'])}.md")
    out += ["", "## Build settings", ""] + [f"- {md_prose(line)}" for line in _settings_lines(data["settings"])]
    return "\n".join(out).rstrip() + "\n"


# --- HTML -----------------------------------------------------------------------------------------

#: The HTML pages' one stylesheet, written beside them.
STYLESHEET = "notes.css"
CSS = """
body { font: 17px/1.55 Georgia, 'DejaVu Serif', serif; color: #1d1d1f; margin: 0; background: #fdfdfb; }
main { max-width: 50rem; margin: 0 auto; padding: 1rem 1.5rem 4rem; }
nav { max-width: 50rem; margin: 0 auto; padding: .8rem 1.5rem; font-size: .9rem; border-bottom: 1px solid #ddd; }
h1 { font-size: 1.75rem; line-height: 1.25; margin-bottom: .2rem; }
h2 { margin-top: 2.4rem; border-bottom: 1px solid #e4e4e4; }
h3 { margin-top: 2.2rem; font-size: 1.25rem; }
h4 { margin: 1.2rem 0 .4rem; font-size: 1rem; }
.id { font: .78rem ui-monospace, 'DejaVu Sans Mono', monospace; color: #777; white-space: nowrap;
      text-decoration: none; margin-left: .5rem; font-weight: normal; }
a.id:hover { text-decoration: underline; }
.lede { font-size: 1.1rem; color: #333; margin-top: .2rem; }
code { font-family: ui-monospace, 'DejaVu Sans Mono', monospace; font-size: .9em; }
math { font-size: 1.08em; } td math { math-style: normal; }
math[display="block"] { margin: .5rem 0 .8rem; overflow-x: auto; overflow-y: hidden; }
.statement { font-style: italic; border-left: 3px solid #999; padding-left: .8rem; }
.verdict { font-family: system-ui, sans-serif; font-size: .9rem; padding: .35rem .6rem; border-radius: 4px; }
.passed { background: #e8f4ea; } .failed { background: #fbe9e9; } .symbolic-only { background: #fdf6e3; }
.audit { border: 2px solid #c77d00; background: #fff7e6; padding: .2rem 1rem .6rem; margin: 1rem 0; border-radius: 4px; }
.audit h4 { margin: .6rem 0 .3rem; color: #8a5600; }
.audit .reading { margin: .6rem 0; }
.audit dl { display: grid; grid-template-columns: max-content 1fr; gap: .2rem .8rem; margin: .3rem 0 .3rem 1rem; }
.audit dt { color: #555; } .audit dd { margin: 0; }
table { border-collapse: collapse; font-size: .9rem; width: 100%; }
th, td { border-bottom: 1px solid #e2e2e2; padding: .3rem .45rem; text-align: left; vertical-align: top; }
figure { margin: 1.5rem 0; } figure img { width: 100%; height: auto; }
figcaption { font-size: .92rem; color: #333; }
ol.steps li { margin-bottom: .35rem; }
ul.topics li { margin-bottom: .3rem; }
"""


def h(text: str) -> str:
    return html.escape(text, quote=True)


def html_text(prose: dict) -> str:
    """Prose for HTML: the text escaped, the maths inline MathML."""
    return "".join(h(p["text"]) if "text" in p else f"<math>{p['mathml']}</math>" for p in prose["parts"])


def _mathml(forms: dict, display: bool = False) -> str:
    body = forms["mathml"]
    return f'<math display="block">{body}</math>' if display else f"<math>{body}</math>"


def _html_document(title: str, nav: str, body: list) -> str:
    return "\n".join(['<!DOCTYPE html>', '<html lang="en">', "<head>", '<meta charset="utf-8">',
                      '<meta name="viewport" content="width=device-width, initial-scale=1">',
                      f"<title>{h(title)}</title>", f'<link rel="stylesheet" href="{STYLESHEET}">', "</head>",
                      "<body>",
                      f"<nav>{nav}</nav>", "<main>", *body, "</main>", "</body>", "</html>"]) + "\n"


def _html_audit(c: dict, title: str, page: str = "") -> list:
    name = f'<a href="{page}#{anchor(c["id"])}">{h(c["heading"])}</a>' if page else h(c["heading"])
    out = ['<aside class="audit">', f"<h4>{h(title)}: {name}</h4>"]
    for a in c["audit"]:
        shown = "".join(f"<dt>{html_text(s['label'])}</dt><dd>{_mathml(s['math'])}</dd>" for s in a["shown"])
        out.append(f'<div class="reading"><p><em>{html_text(a["reading"])}</em></p><dl>{shown}</dl>'
                   f"<p><strong>{_holds(a['holds'])}:</strong> {html_text(a['explanation'])}.</p></div>")
    return out + ["</aside>"]


def _html_steps(steps: list, first: int = 1) -> list:
    if not steps:
        return []
    items = [f"<li>{html_text(s['text'])}" + (_mathml(s["math"], True) if s["math"] else "") + "</li>" for s in steps]
    return [f'<ol class="steps" start="{first}">', *items, "</ol>"]


def _html_derivation(pieces: list) -> list:
    out = []
    for piece in pieces:
        if piece[0] == "steps":
            out += _html_steps(piece[2], piece[1])
        else:
            before, name, after = _same_words(*piece[1:])
            target = "the-loop" if piece[3] == "loop" else anchor(piece[3]["id"])
            out.append(f'<p>{h(before)}<a href="#{target}">{h(name)}</a>{h(after)}</p>')
    return out


def _html_claim(c: dict, topic: dict | None = None, plan: dict | None = None, level: int = 3) -> list:
    out = [f'<section id="{anchor(c["id"])}">',
           f'<h{level}>{h(c["heading"])}<a class="id" href="#{anchor(c["id"])}">{h(c["id"])}</a></h{level}>',
           f'<p class="statement">{html_text(c["statement"])}</p>']
    if _has_verdict(c):
        out.append(f'<p class="verdict {_status_class(c)}">{h(verdict_line(c))}</p>')
    out += ["<h4>Derivation</h4>"] + _html_derivation((plan or derivations(None, [c]))[c["id"]])
    stated = _stated(topic or {})
    differ = any(not q["same"] for q in c["quantities"])
    head = "<tr><th>quantity</th><th>derived</th>" + (f"<th>{h(stated)}</th>" if differ else "")
    head += "<th>checked</th>" if _has_verdict(c) else ""
    out += ["<h4>Quantities</h4>", "<table>" + head + "</tr>"]
    for q in c["quantities"]:
        row = f"<tr><td><code>{h(q['name'])}</code></td><td>{_mathml(q['derived'])}</td>"
        if differ:
            row += "<td>the same</td>" if q["same"] else f"<td>{_mathml(q['claimed'])}</td>"
        if "symbolic" in q:
            row += f"<td>{h(quantity_check(q))}</td>"
        out.append(row + "</tr>")
    out.append("</table>")
    if not differ:
        out.append(f"<p>Each derived form is {h(stated)}.</p>")
    region = _mathml(c["region"]) if c["region"] else "every value the symbols' assumptions allow"
    draws = ", ".join(f"{_mathml(p['math'])} in [{lo}, {hi}]" for p, lo, hi in _ranges(c))
    out.append(f"<p><strong>Admissible region:</strong> {region}. Draws from {draws}.</p>")
    if c["audit"]:
        out += _html_audit(c, _audit_name(topic))
    out += [f"<p><em>Note.</em> {html_text(n)}</p>" for n in c["notes"]]
    if c["references"]:
        out.append(f"<p><strong>References:</strong> {h('; '.join(c['references']))}</p>")
    return [line for line in out if line] + ["</section>"]


def render_claim_html(c: dict) -> str:
    """One claim as an HTML fragment (its section of a page): what a notebook shows of a claim."""
    return "\n".join(_html_claim(c)) + "\n"


def render_verdict_html(c: dict, answers: dict) -> str:
    """A verdict as an HTML fragment: the outcome, each quantity's verdicts and the answers."""
    status = _status_class(c)
    out = [f'<div><p class="verdict {status}"><strong>{h(c["heading"])}</strong> <code>{h(c["id"])}</code>: '
           f"{h(verdict_line(c))}</p>", "<table><tr><th>quantity</th><th>derived</th><th>checked</th></tr>"]
    for q in c["quantities"]:
        out.append(f"<tr><td><code>{h(q['name'])}</code></td><td>{_mathml(q['derived'])}</td>"
                   f"<td>{h(quantity_check(q))}</td></tr>")
    out.append("</table>")
    for name, a in answers.items():
        out.append(render_answer_html(name, a))
    return "\n".join(out) + "</div>\n"


def render_answer_html(name: str, a: dict) -> str:
    """An answer's grade and the reason, as an HTML fragment."""
    diagnosis = f"<br><em>{h(a['diagnosis'])}</em>" if a.get("diagnosis") else ""
    return (f"<p><strong>answer <code>{h(name)} = {h(a['given'])}</code>: {h(a['verdict'].upper())}</strong><br>"
            f"{h(a['reason'])}{diagnosis}</p>")


def render_claim_latex_cell(c: dict) -> str:
    """A claim for a notebook's ``text/latex`` display, which MathJax typesets: prose with its
    maths inline, the steps and quantities displayed."""
    def prose(p):
        return "".join(part["text"].replace("$", r"\$") if "text" in part else f"${part['latex']}$"
                       for part in p["parts"])

    out = [f"{c['heading']} ({c['id']}): {prose(c['statement'])}"]
    for i, s in enumerate(c["steps"], 1):
        out.append(f"{i}. {prose(s['text'])}" + (f" $$ {s['math']['latex']} $$" if s["math"] else ""))
    out += [rf"$$ \text{{{q['name'].replace('_', ' ')}}} = {q['derived']['latex']} $$" for q in c["quantities"]]
    return "\n\n".join(out)


def _html_loop(loop: dict) -> list:
    out = [f"<p><strong>{html_text(_capitalised(loop['plant_name']))}</strong> under the "
           f"<strong>{html_text(loop['law_name'])}</strong></p>"]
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
            links.append(f'<a href="{page_name(slugs[i - 1])}.html">&#8592; {h(data["topics"][i - 1]["title"]["plain"])}'
                         "</a>")
        if i + 1 < len(slugs):
            links.append(f'<a href="{page_name(slugs[i + 1])}.html">{h(data["topics"][i + 1]["title"]["plain"])} '
                         "&#8594;</a>")
    return " &#183; ".join(links)


def render_html_page(topic: dict, data: dict) -> str:
    body = [f'<h1>{html_text(topic["title"])}<a class="id" href="#">{h(topic["slug"])}</a></h1>']
    if topic["lede"]:
        body.append(f'<p class="lede">{html_text(topic["lede"])}</p>')
    body += [f"<p>{html_text(p)}</p>" for p in topic["text"]]
    body.append('<h2 id="the-loop">The loop</h2>')
    for loop in _loops(topic):
        body += _html_loop(loop)
    body.append("<h2>Claims</h2>")
    plan = derivations(topic, topic["claims"])
    for c in topic["claims"]:
        body += _html_claim(c, topic, plan)
    if topic["figures"]:
        body.append("<h2>Figures</h2>")
        for k, f in enumerate(topic["figures"], 1):
            caption = f"<strong>Figure {k}.</strong> {html_text(f['title'])}." + (
                f" {html_text(f['caption'])}" if f["caption"] else "")
            body.append(f'<figure id="figure-{k}"><img src="figures/{h(f["file"])}.svg" alt="{h(f["alt"])}" '
                        f'width="{f["width"]}" height="{f["height"]}"><figcaption>{caption}</figcaption></figure>')
    return _html_document(f"{topic['title']['plain']} · {data['settings']['title']}", _nav(data, topic), body)


def render_html_index(data: dict) -> str:
    body = [f"<h1>{h(data['settings']['title'])}</h1>", f"<p>{h(_intro(data))}</p>", "<h2>Topics</h2>"]
    listing = []
    for t in data["topics"]:
        if t["section"]:
            if listing:
                body += ['<ul class="topics">', *listing, "</ul>"]
                listing = []
            body.append(f"<h3>{html_text(t['section'])}</h3>")
        lede = f": {html_text(t['lede'])}" if t["lede"] else ""
        listing.append(f'<li><a href="{page_name(t["slug"])}.html">{html_text(t["title"])}</a>{lede}</li>')
    body += ['<ul class="topics">', *listing, "</ul>"]
    body += ["<h2>The claims</h2>", "<table><tr><th>claim</th><th>statement</th><th>verdict</th></tr>"]
    for t in data["topics"]:
        for c in t["claims"]:
            body.append(f'<tr><td><a href="{page_name(t["slug"])}.html#{anchor(c["id"])}">{h(c["heading"])}</a><br>'
                        f'<span class="id">{h(c["id"])}</span></td><td>{html_text(c["statement"])}</td>'
                        f"<td>{h(verdict_word(c))}</td></tr>")
    body.append("</table>")
    audits = all_audits(data)
    if audits:
        body.append(f"<h2>{h(audits_title(data))}</h2>")
        for t, c in audits:
            body += _html_audit(c, t["title"]["plain"], f"{page_name(t['slug'])}.html")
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
\usepackage{flafter}
\usepackage[hidelinks]{hyperref}
\ifdefined\pdftrailerid \pdftrailerid{} \fi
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
            before, name, after = _same_words(*piece[1:])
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
    if _has_verdict(c):
        out += [r"\textbf{" + tex_prose(verdict_line(c)) + "}", ""]
    out += [r"\cphead{Derivation}"] + _tex_derivation((plan or derivations(None, [c]))[c["id"]])
    stated = _stated(topic or {})
    out += [r"\cphead{Quantities}", r"\begin{itemize}"]
    for q in c["quantities"]:
        line = r"  \item \texttt{" + tex_prose(q["name"]) + "} " + _tex_display(q["derived"])
        line += f"({tex_prose(stated)})" if q["same"] else tex_prose(stated) + ": " + _tex_display(q["claimed"])
        if "symbolic" in q:
            line += " " + tex_prose(quantity_check(q).capitalize()) + "."
        out.append(line)
    out.append(r"\end{itemize}")
    region = _tex_math(c["region"]) if c["region"] else "every value the symbols' assumptions allow"
    draws = ", ".join(f"{_tex_math(p['math'])} in [{lo}, {hi}]" for p, lo, hi in _ranges(c))
    out += [r"\textbf{Admissible region:} " + region + ". Draws from " + draws + ".", ""]
    if c["audit"]:
        out += _tex_audit(c, _audit_name(topic))
    out += [r"\emph{Note.} " + tex_text(n) + "\n" for n in c["notes"]]
    if c["references"]:
        out += [r"\textbf{References:} " + tex_prose("; ".join(c["references"])), ""]
    return "\n".join(out) + "\n"


def _tex_audit(c: dict, title: str, link: bool = False) -> list:
    name = (r"\hyperref[claim:" + c["id"] + "]{" + tex_prose(c["heading"]) + "}") if link else tex_prose(c["heading"])
    out = [r"\begin{cpaudit}{" + tex_prose(title) + ": " + name + "}", r"\begin{itemize}"]
    for a in c["audit"]:
        shown = "; ".join(tex_text(s["label"]) + ": " + _tex_math(s["math"]) for s in a["shown"])
        out.append(r"  \item \emph{" + tex_text(a["reading"]) + "}. " + shown + r". \textbf{" + _holds(a["holds"]) +
                   ":} " + tex_text(a["explanation"]) + ".")
    return out + [r"\end{itemize}", r"\end{cpaudit}", ""]


def _tex_loop(loop: dict) -> list:
    out = [r"\textbf{" + tex_text(_capitalised(loop["plant_name"])) + r"} under the \textbf{" +
           tex_text(loop["law_name"]) + "}"] + _tex_steps(loop["steps"])
    out += [r"\cphead{Closed loop}"] + [_tex_display(e) for e in loop["closed"]]
    if loop["solvable"]:
        out.append("solvable when " + _tex_math(loop["solvable"]))
    return out + [""]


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
    out += [r"\cpneed{0.2\textheight}", r"\subsection*{The loop}"] + [line for loop in _loops(topic)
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
           tex_prose(_intro(data)), "", r"\tableofcontents", r"\clearpage", r"\section*{The claims}",
           r"\addcontentsline{toc}{section}{The claims}",
           r"\begin{longtable}{@{}>{\raggedright}p{0.27\linewidth}>{\raggedright}p{0.5\linewidth}"
           r">{\raggedright\arraybackslash}p{0.17\linewidth}@{}}", r"\toprule claim & statement & verdict \\ \midrule \endhead"]
    for t in data["topics"]:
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
                                                                  for line in _settings_lines(data["settings"])]
    out += [r"\end{itemize}", r"\clearpage"]
    section = None
    for t in data["topics"]:
        opens = t["section"] if t["section"] and t["section"] != section else None
        section = t["section"] or section
        out.append(render_tex_topic(t, opens))
    out.append(r"\end{document}")
    return "\n".join(out) + "\n"


# --- notebooks ------------------------------------------------------------------------------------


def _cell(kind: str, source: str, number: int) -> dict:
    cell = {"cell_type": kind, "id": f"cell-{number:03d}", "metadata": {}, "source": source.splitlines(keepends=True)}
    if kind == "code":
        cell.update(execution_count=None, outputs=[])
    return cell


#: The code of a notebook's figure cell: the figure shown as an image (SVG), whatever the
#: notebook's matplotlib backend.
FIGURE_CELL = "show(plot_figure(cp.get_figure({name!r}), titled=False))"
FIGURE_SETUP = """from IPython.display import SVG

from controlproofs.plotting import figure_bytes, plot_figure


def show(fig):
    \"\"\"A figure as the image a notebook shows and saves.\"\"\"
    return SVG(figure_bytes(fig, "svg"))"""


def render_notebook(topic: dict, settings: dict) -> str:
    """A notebook (nbformat 4.5) whose cells rebuild the topic's derivations and run their checks
    with the public API, and draw its figures as images. Saved without outputs."""
    seed, draws = settings["seed"], settings["draws"]
    head = [f"# {md_text(topic['title'])}", f"`{topic['slug']}`"]
    if topic["lede"]:
        head.append(f"*{md_text(topic['lede'])}*")
    head += [md_text(p) for p in topic["text"]]
    cells = [("markdown", "\n\n".join(head)),
             ("code", "import controlproofs as cp" + "".join(
                 f"\ncp.add_derivations({folder!r})  # as given to controlproofs notes --derivations"
                 for folder in settings.get("derivations", ())))]
    for c in topic["claims"]:
        cells += [("markdown", f"## {md_prose(c['heading'])}\n\n`{c['id']}`\n\n> {md_text(c['statement'])}"),
                  ("code", f"claim = cp.get_claim({c['id']!r})\nclaim"),
                  ("code", f"verdict = cp.check_claim(claim, seed={seed}, draws={draws})\nverdict")]
    if topic["figures"]:
        cells.append(("markdown", "## Figures"))
        cells.append(("code", FIGURE_SETUP))
        for k, f in enumerate(topic["figures"], 1):
            cells += [("markdown", f"**Figure {k}.** {md_text(f['title'])}."),
                      ("code", FIGURE_CELL.format(name=f["name"]))]
    notebook = {"cells": [_cell(kind, source, i) for i, (kind, source) in enumerate(cells, 1)],
                "metadata": {"kernelspec": {"display_name": "Python 3", "language": "python", "name": "python3"},
                             "language_info": {"name": "python"}},
                "nbformat": 4, "nbformat_minor": 5}
    return json.dumps(notebook, indent=1, sort_keys=True, ensure_ascii=False) + "\n"
