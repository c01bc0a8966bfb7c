"""The Jupyter writer: what a notebook shows of a claim, a verdict and an answer (their
``_repr_html_`` and ``_repr_latex_``, :mod:`controlproofs.views`), as fragments of the notes' HTML
and LaTeX for MathJax.
"""

from __future__ import annotations

from .common import quantity_check, status_class, verdict_line
from .html import claim_section, h, mathml


def render_claim_html(c: dict) -> str:
    """One claim as an HTML fragment (its section of a page): what a notebook shows of a claim."""
    return "\n".join(claim_section(c)) + "\n"


def render_verdict_html(c: dict, answers: dict) -> str:
    """A verdict as an HTML fragment: the outcome, each quantity's verdicts and the answers."""
    status = status_class(c)
    out = [f'<div><p class="verdict {status}"><strong>{h(c["heading"])}</strong> <code>{h(c["id"])}</code>: '
           f"{h(verdict_line(c))}</p>", "<table><tr><th>quantity</th><th>derived</th><th>checked</th></tr>"]
    for q in c["quantities"]:
        out.append(f"<tr><td><code>{h(q['name'])}</code></td><td>{mathml(q['derived'])}</td>"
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
