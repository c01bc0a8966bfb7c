"""How claims, verdicts and answers display themselves in Jupyter: HTML with MathML, LaTeX and
Markdown, added to their classes from this side (the view's), as SymPy's printing registers its
printers: the claims know no printer.

Importing this module gives :class:`~controlproofs.claims.Claim`,
:class:`~controlproofs.claims.Verdict` and :class:`~controlproofs.answers.AnswerVerdict` their
``_repr_html_``, ``_repr_latex_`` and ``_repr_markdown_``. ``import controlproofs`` imports it on
the first name it hands out in an IPython session.
"""

from __future__ import annotations

from .answers.judge import AnswerVerdict
from .claims import Claim, Verdict
from .writers.jupyter import render_answer_html, render_claim_html, render_claim_latex_cell, render_verdict_html
from .writers.markdown import md_text
from .prose import forms
from .report import claim_notes, math_forms, verdict_dict
from .typeset import latex


def _sig(x) -> str:
    return "n/a" if x is None else f"{x:.2g}"


def claim_html(claim: Claim) -> str:
    return render_claim_html(claim_notes(claim))


def claim_latex(claim: Claim) -> str:
    return render_claim_latex_cell(claim_notes(claim))


def claim_markdown(claim: Claim) -> str:
    lines = [f"**{claim.id}**: {md_text(forms(claim.statement))}", ""]
    lines += [f"1. {md_text(forms(s.text))} ${math_forms(s.expr)['latex']}$" if s.expr is not None else f"1. {md_text(forms(s.text))}"
              for s in claim.steps]
    lines += [f"- `{q.name}` = ${latex(q.derived)}$" for q in claim.quantities]
    return "\n".join(lines)


def verdict_html(verdict: Verdict) -> str:
    entry = verdict_dict(verdict)
    return render_verdict_html(claim_notes(verdict.claim, entry), entry["answers"])


def verdict_latex(verdict: Verdict) -> str:
    n = verdict.numeric
    rows = [rf"\text{{{q.name.replace('_', ' ')}}} &= {latex(q.derived)} && \text{{symbolic "
            rf"{q.symbolic.status.value}, numeric {q.numeric.status.value}}}" for q in verdict.quantities]
    head = (rf"\text{{{verdict.claim.id}: {verdict.outcome if not verdict.outcome == 'failed' else 'FAILED'} (seed {verdict.seed}, "
            rf"{n.draws} draws)}}")
    return "$$\\begin{aligned}" + head + r" \\ " + r" \\ ".join(rows) + r"\end{aligned}$$"


def verdict_markdown(verdict: Verdict) -> str:
    n = verdict.numeric
    lines = [f"**{verdict.claim.id}**: {verdict.outcome if not verdict.outcome == 'failed' else 'FAILED'} (symbolic {verdict.symbolic.value}, "
             f"numeric {n.status.value}, max error {_sig(n.max_error)}, tolerance {_sig(n.tolerance)}, "
             f"seed {verdict.seed})"]
    lines += [f"- answer `{a.name} = {a.given}`: {a.grade.value}, {a.reason}" for a in verdict.answers]
    return "\n".join(lines)


def answer_html(answer: AnswerVerdict) -> str:
    return render_answer_html(answer.name, {"given": answer.given, "verdict": answer.grade.value, "reason": answer.reason,
                                           "diagnosis": getattr(answer, "diagnosis", "")})


def answer_markdown(answer: AnswerVerdict) -> str:
    return f"**answer `{answer.name} = {answer.given}`: {answer.grade.value.upper()}**: {answer.reason}"


def _as_method(function):
    def method(self):
        return function(self)

    method.__name__ = function.__name__
    method.__doc__ = function.__doc__
    return method


for _cls, _views in ((Claim, (claim_html, claim_latex, claim_markdown)),
                     (Verdict, (verdict_html, verdict_latex, verdict_markdown)),
                     (AnswerVerdict, (answer_html, None, answer_markdown))):
    for _mime, _view in zip(("_repr_html_", "_repr_latex_", "_repr_markdown_"), _views):
        if _view is not None:
            setattr(_cls, _mime, _as_method(_view))
