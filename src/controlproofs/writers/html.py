"""The HTML writer: a topic's page and the index as MathML HTML with one stylesheet, and the cells
Jupyter shows for a claim, a verdict and an answer.
"""

from __future__ import annotations

import html

from .common import (
    all_audits, anchor, audit_name, audits_title, capitalised, derivations, distinct_loops,
    has_verdict, holds, intro, page_name, quantity_check, ranges, same_words, settings_lines,
    stated_as, status_class, verdict_line, verdict_word)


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
      text-decoration: none; margin-left: .2rem; font-weight: normal; }
a.id:hover { text-decoration: underline; }
.lede { font-size: 1.1rem; color: #333; margin-top: .2rem; }
code { font-family: ui-monospace, 'DejaVu Sans Mono', monospace; font-size: .9em; }
math { font-size: 1.08em; } td math { math-style: normal; }
tr.topic th { text-align: left; padding-top: .9em; font-weight: bold; }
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


def mathml(forms: dict, display: bool = False) -> str:
    body = forms["mathml"]
    return f'<math display="block">{body}</math>' if display else f"<math>{body}</math>"


def _html_document(title: str, nav: str, body: list) -> str:
    return "\n".join(['<!DOCTYPE html>', '<html lang="en">', "<head>", '<meta charset="utf-8">',
                      '<meta name="viewport" content="width=device-width, initial-scale=1">',
                      f"<title>{h(title)}</title>", f'<link rel="stylesheet" href="{STYLESHEET}">', "</head>",
                      "<body>",
                      *([f"<nav>{nav}</nav>"] if nav else []), "<main>", *body, "</main>", "</body>", "</html>"]) + "\n"


def _html_audit(c: dict, title: str, page: str = "") -> list:
    name = f'<a href="{page}#{anchor(c["id"])}">{h(c["heading"])}</a>' if page else h(c["heading"])
    out = ['<aside class="audit">', f"<h4>{h(title)}: {name}</h4>"]
    for a in c["audit"]:
        shown = "".join(f"<dt>{html_text(s['label'])}</dt><dd>{mathml(s['math'])}</dd>" for s in a["shown"])
        out.append(f'<div class="reading"><p><em>{html_text(a["reading"])}</em></p><dl>{shown}</dl>'
                   f"<p><strong>{holds(a['holds'])}:</strong> {html_text(a['explanation'])}.</p></div>")
    return out + ["</aside>"]


def _html_steps(steps: list, first: int = 1) -> list:
    if not steps:
        return []
    items = [f"<li>{html_text(s['text'])}" + (mathml(s["math"], True) if s["math"] else "") + "</li>" for s in steps]
    return [f'<ol class="steps" start="{first}">', *items, "</ol>"]


def _html_derivation(pieces: list) -> list:
    out = []
    for piece in pieces:
        if piece[0] == "steps":
            out += _html_steps(piece[2], piece[1])
        else:
            before, name, after = same_words(*piece[1:])
            target = "the-loop" if piece[3] == "loop" else anchor(piece[3]["id"])
            out.append(f'<p>{h(before)}<a href="#{target}">{h(name)}</a>{h(after)}</p>')
    return out


def claim_section(c: dict, topic: dict | None = None, plan: dict | None = None, level: int = 3) -> list:
    out = [f'<section id="{anchor(c["id"])}">',
           f'<h{level}>{h(c["heading"])} <a class="id" href="#{anchor(c["id"])}">{h(c["id"])}</a></h{level}>',
           f'<p class="statement">{html_text(c["statement"])}</p>']
    if has_verdict(c):
        out.append(f'<p class="verdict {status_class(c)}">{h(verdict_line(c))}</p>')
    out += ["<h4>Derivation</h4>"] + _html_derivation((plan or derivations(None, [c]))[c["id"]])
    stated = stated_as(topic or {})
    differ = any(not q["same"] for q in c["quantities"])
    head = "<tr><th>quantity</th><th>derived</th>" + (f"<th>{h(stated)}</th>" if differ else "")
    head += "<th>checked</th>" if has_verdict(c) else ""
    out += ["<h4>Quantities</h4>", "<table>" + head + "</tr>"]
    for q in c["quantities"]:
        row = f"<tr><td><code>{h(q['name'])}</code></td><td>{mathml(q['derived'])}</td>"
        if differ:
            row += "<td>the same</td>" if q["same"] else f"<td>{mathml(q['claimed'])}</td>"
        if "symbolic" in q:
            row += f"<td>{h(quantity_check(q))}</td>"
        out.append(row + "</tr>")
    out.append("</table>")
    if not differ:
        out.append(f"<p>Each derived form is {h(stated)}.</p>")
    region = mathml(c["region"]) if c["region"] else "every value the symbols' assumptions allow"
    draws = ", ".join(f"{mathml(p['math'])} in [{lo}, {hi}]" for p, lo, hi in ranges(c))
    out.append(f"<p><strong>Admissible region:</strong> {region}. Draws from {draws}.</p>")
    if c["audit"]:
        out += _html_audit(c, audit_name(topic))
    out += [f"<p><em>Note.</em> {html_text(n)}</p>" for n in c["notes"]]
    if c["references"]:
        out.append(f"<p><strong>References:</strong> {h('; '.join(c['references']))}</p>")
    return [line for line in out if line] + ["</section>"]


def _html_loop(loop: dict) -> list:
    out = [f"<p><strong>{html_text(capitalised(loop['plant_name']))}</strong> under the "
           f"<strong>{html_text(loop['law_name'])}</strong></p>"]
    return out + _html_steps(loop["steps"])  # the last step is the closed loop, with its solvability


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
    body = [f'<h1>{html_text(topic["title"])} <a class="id" href="#">{h(topic["slug"])}</a></h1>']
    if topic["lede"]:
        body.append(f'<p class="lede">{html_text(topic["lede"])}</p>')
    body += [f"<p>{html_text(p)}</p>" for p in topic["text"]]
    body.append('<h2 id="the-loop">The loop</h2>')
    for loop in distinct_loops(topic):
        body += _html_loop(loop)
    body.append("<h2>Claims</h2>")
    plan = derivations(topic, topic["claims"])
    for c in topic["claims"]:
        body += claim_section(c, topic, plan)
    if topic["figures"]:
        body.append("<h2>Figures</h2>")
        for k, f in enumerate(topic["figures"], 1):
            caption = f"<strong>Figure {k}.</strong> {html_text(f['title'])}." + (
                f" {html_text(f['caption'])}" if f["caption"] else "")
            body.append(f'<figure id="figure-{k}"><img src="figures/{h(f["file"])}.svg" alt="{h(f["alt"])}" '
                        f'width="{f["width"]}" height="{f["height"]}"><figcaption>{caption}</figcaption></figure>')
    return _html_document(f"{topic['title']['plain']} · {data['settings']['title']}", _nav(data, topic), body)


def render_html_index(data: dict) -> str:
    body = [f"<h1>{h(data['settings']['title'])}</h1>", f"<p>{h(intro(data))}</p>", "<h2>Topics</h2>"]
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
    for t in data["topics"]:  # a row with each topic's title, then its claims: "Closed loop" says of what
        body.append(f'<tr class="topic"><th colspan="3"><a href="{page_name(t["slug"])}.html">{html_text(t["title"])}</a>'
                    "</th></tr>")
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
    body += ["<h2>Build settings</h2>", "<ul>"] + [f"<li>{h(line)}</li>" for line in settings_lines(data["settings"])]
    body.append("</ul>")
    return _html_document(data["settings"]["title"], _nav(data, None), body)
