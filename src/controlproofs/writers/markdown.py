"""The Markdown writer: a topic's page and the index, maths between dollars (LaTeX).
"""

from __future__ import annotations

import re

from .common import (
    all_audits, anchor, audit_name, audits_title, capitalised, derivations, distinct_loops,
    has_verdict, holds, intro, page_name, quantity_check, ranges, same_words, settings_lines,
    stated_as, verdict_line, verdict_word)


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
            before, name, after = same_words(*piece[1:])
            target = "the-loop" if piece[3] == "loop" else anchor(piece[3]["id"])
            out += [f"{md_prose(before)}[{md_prose(name)}](#{target}){md_prose(after)}", ""]
    return out


def _md_claim(c: dict, topic: dict | None = None, plan: dict | None = None) -> list:
    out = [f"### {md_prose(c['heading'])} <a id=\"{anchor(c['id'])}\"></a>", "", f"`{c['id']}`", "",
           f"> {md_text(c['statement'])}", ""]
    if has_verdict(c):
        out += [f"**{md_prose(verdict_line(c))}**", ""]
    out += ["**Derivation**", ""] + _md_derivation((plan or derivations(None, [c]))[c["id"]])
    stated = stated_as(topic or {})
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
            + ", ".join(f"{_md_math(p['math'])} in [{lo}, {hi}]" for p, lo, hi in ranges(c)) + ".", ""]
    if c["audit"]:
        out += _md_audit(c, audit_name(topic))
    for note in c["notes"]:
        out += [f"*Note.* {md_text(note)}", ""]
    if c["references"]:
        out += ["**References:** " + md_prose("; ".join(c["references"])), ""]
    return out




def _md_audit(c: dict, title: str, link: str = "") -> list:
    name = f"[{md_prose(c['heading'])}]({link}#{anchor(c['id'])})" if link else md_prose(c["heading"])
    out = [f"> **{title}** ({name})", ">"]
    for a in c["audit"]:
        shown = "; ".join(f"{md_text(s['label'])}: {_md_math(s['math'])}" for s in a["shown"])
        out += [f"> - *{md_text(a['reading'])}*. {shown}. **{holds(a['holds'])}:** {md_text(a['explanation'])}."]
    return out + [""]


def _md_loop(loop: dict) -> list:
    out = [f"**{md_text(capitalised(loop['plant_name']))}** under the **{md_text(loop['law_name'])}**", ""]
    return out + _md_steps(loop["steps"]) + [""]  # the last step is the closed loop, with its solvability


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
    for loop in distinct_loops(topic):
        out += _md_loop(loop)
    out += ["## Claims", ""]
    plan = derivations(topic, topic["claims"])
    for c in topic["claims"]:
        out += _md_claim(c, topic, plan)
    if topic["figures"]:
        out += ["## Figures", ""] + _md_figures(topic)
    return "\n".join(out).rstrip() + "\n"


def render_md_index(data: dict) -> str:
    out = [f"# {md_prose(data['settings']['title'])}", "", md_prose(intro(data)), "", "## Topics", ""]
    for t in data["topics"]:
        if t["section"]:
            out += ["", f"**{md_text(t['section'])}**", ""]
        lede = f": {md_text(t['lede'])}" if t["lede"] else ""
        out.append(f"- [{md_text(t['title'])}]({page_name(t['slug'])}.md){lede}")
    out += ["", "## The claims", "", "| claim | statement | verdict |", "|---|---|---|"]
    for t in data["topics"]:  # a row with each topic's title, then its claims: "Closed loop" says of what
        out.append(f"| **[{md_text(t['title'])}]({page_name(t['slug'])}.md)** | | |")
        for c in t["claims"]:
            link = f"{page_name(t['slug'])}.md#{anchor(c['id'])}"
            out.append(f"| [{md_prose(c['heading'])}]({link}) `{c['id']}` | {md_text(c['statement'])} | "
                       f"{verdict_word(c)} |")
    audits = all_audits(data)
    if audits:
        out += ["", f"## {audits_title(data)}", ""]
        for t, c in audits:
            out += _md_audit(c, audits_title(data), f"{page_name(t['slug'])}.md")
    out += ["", "## Build settings", ""] + [f"- {md_prose(line)}" for line in settings_lines(data["settings"])]
    return "\n".join(out).rstrip() + "\n"
