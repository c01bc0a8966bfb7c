"""Text renderings of the report dicts (:mod:`controlproofs.report`). No computation; the notes' formats
are in :mod:`controlproofs.writers`."""

from __future__ import annotations

import textwrap


def _err(x) -> str:
    return "n/a" if x is None else f"{x:.2g}"


def render_list(summaries) -> str:
    if not summaries:
        return "no claims: the derivations loaded register none\n"
    width = max(len(s["id"]) for s in summaries)
    return "\n".join(f"{s['id']:<{width}}  {s['statement']}" for s in summaries) + "\n"


def render_derivation_text(d: dict) -> str:
    lines = [d["id"], "=" * len(d["id"]), d["statement"], ""]
    for i, s in enumerate(d["steps"], 1):
        lines.append(f"{i:2d}. {s['text']}" + (f"  {s['plain']}" if s["plain"] else ""))
    lines.append("")
    if d["region"] != "True":
        lines.append(f"Admissible range: {d['region']}")
    lines.append("Quantities:")
    lines += [f"  {k} = {v}" for k, v in d["quantities"].items()]
    if d["audit"]:
        lines += ["", "The lecture's words against the exact analysis:"]
        for a in d["audit"]:
            verdict = {True: "holds", False: "does not hold", None: "undecided"}[a["holds"]]
            lines.append(f"  - {a['reading']}: {verdict} ({a['explanation']})")
    for note in d["notes"]:
        lines += textwrap.wrap(f"Note: {note}", 100)
    if d["references"]:
        lines.append("References: " + "; ".join(d["references"]))
    return "\n".join(lines) + "\n"


def render_check_entry(c: dict) -> str:
    """The lines of one claim of a ``check`` report."""
    if c.get("error"):
        return f"FAILED  {c['id']}: could not be derived: {c['error']}\n"
    n = c["numeric"]
    status = "passed" if c["passed"] else "SYMBOLIC ONLY" if c.get("symbolic_only") else "FAILED"
    numeric = n["status"]
    if n["status"] != "skipped":
        said = n.get("summary") or f"max error {_err(n['max_error'])}, tolerance {_err(n['tolerance'])}"
        numeric += f" ({said}, {n['draws']} draws, seed {n['seed']})"
    lines = [f"{status:6}  {c['id']}: symbolic {c['symbolic']}, numeric {numeric}"]
    skipped = [q["name"] for q in c["details"] if q["numeric"] == "skipped"]
    if skipped:
        lines.append(f"        symbolic only: {', '.join(skipped)} {'has' if len(skipped) == 1 else 'have'} no numeric "
                     "check (give each a check, e.g. FrequencyResponse for a transfer function)")
    for q in c["details"]:
        if q["symbolic"] != "proved" or q["numeric"] == "failed":
            lines.append(f"        {q['name']} = {q['claimed']}: {q['symbolic_reason']}; numeric {q['numeric']}: "
                         f"{q.get('summary') or q['evidence']}")
    for name, a in c["answers"].items():
        typed = a.get("typed") or a["given"]
        read = "" if typed.replace(" ", "") == a["given"].replace(" ", "") else f" (read as {a['given']})"
        lines.append(f"        answer {name} = {typed}{read}: {a['verdict'].upper()}")
        lines += ["          " + line for line in textwrap.wrap(a["reason"], 96)]
        if a.get("diagnosis"):
            lines += ["          " + line for line in textwrap.wrap("diagnosis: " + a["diagnosis"], 96)]
    return "\n".join(lines) + "\n"


def render_check_summary(s: dict) -> str:
    """``44 of 44 claims passed``, and how the answers fared."""
    apart = s.get("symbolic_only", 0)
    total = s["passed"] + s["failed"] + apart
    line = (f"{s['passed']} of {total} claims passed" + (f", {apart} symbolic only" if apart else "") +
            (f", {s['failed']} failed" if s["failed"] else ""))
    answers = s.get("answers", {})
    given = sum(answers.values())
    if given:
        parts = [f"{answers[g]} {g}" for g in ("right", "wrong", "unproved") if answers.get(g)]
        line += f"; {given} answer{'s' if given > 1 else ''}: {', '.join(parts)}"
    reused = s.get("reused", 0)
    if reused:
        line += (f" ({reused} verdict{'s' if reused > 1 else ''} reused from an identical check of the same "
                 "sources; --fresh checks again)")
    return line + "\n"


def render_check_text(report: dict) -> str:
    return "".join(render_check_entry(c) for c in report["claims"]) + render_check_summary(report["summary"])
