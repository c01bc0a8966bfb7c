"""What a reader of the notes' Markdown would circle in red: maths not in the form a textbook
prints it, and steps that do not read as a proof. Each function takes a page's Markdown and
returns the faults it finds, each with the text around it, so a failing test shows where."""

from __future__ import annotations

import re

_STEP = re.compile(r"^(\d+)\. (.*?)\n(?:\n   \$\$\n   (.*?)\n   \$\$\n)?", re.M | re.S)
_DISPLAY = re.compile(r"\$\$\n\s*(.*?)\n\s*\$\$", re.S)
_SUBSCRIPT = re.compile(r"_\{[^{}]*\}|_[A-Za-z0-9]")
_S_POWER = re.compile(r"(?<![A-Za-z\\])s(?:\^\{(\d+)\})?(?![A-Za-z])")


def steps(page: str) -> list:
    """``(number, text, display or None)`` of every numbered step of a page."""
    return [(int(m[1]), m[2].strip(), m[3]) for m in _STEP.finditer(page)]


def _groups(tex: str) -> list:
    """``tex`` and every group in it (``{...}``, ``\\left(...\\right)``), innermost included."""
    tex = tex.replace(r"\left(", "\x01").replace(r"\right)", "\x02").replace(r"\left[", "\x03").replace(r"\right]", "\x04")
    out, stack = [tex], []
    for i, ch in enumerate(tex):
        if ch in "{\x01\x03":
            stack.append(i)
        elif ch in "}\x02\x04" and stack:
            out.append(tex[stack.pop() + 1:i])
    return out


def _top_terms(group: str) -> list:
    """The terms of a group at its own level (``+`` and ``-`` outside any inner group)."""
    terms, depth, start = [], 0, 0
    for i, ch in enumerate(group):
        if ch in "{\x01\x03":
            depth += 1
        elif ch in "}\x02\x04":
            depth -= 1
        elif depth == 0 and ch in "+-" and i > 0 and group[i - 1] == " " and group[i + 1:i + 2] == " ":
            terms.append(group[start:i])
            start = i + 1
        elif depth == 0 and group[i:i + 1] in "&=<>\\" and group[i:i + 2] in ("&", "=", "\\\\", "<", ">"):
            terms.append(group[start:i])
            start = i + 1
    terms.append(group[start:])
    return [t.strip() for t in terms if t.strip()]


def _flat(term: str) -> str:
    """A term without what lies inside its groups (only its own factors count)."""
    depth, out = 0, []
    for ch in term:
        if ch in "{\x01\x03":
            depth += 1
        elif ch in "}\x02\x04":
            depth -= 1
        elif depth == 0:
            out.append(ch)
    return "".join(out)


def _s_power(term: str) -> int | None:
    """The power of ``s`` a term multiplies (``s^{2}`` 2, ``s`` 1, none 0); a subscript's s is a name."""
    found = [m for m in _S_POWER.finditer(_SUBSCRIPT.sub("", term))]
    if not found:
        return 0
    m = found[-1]
    return int(m[1]) if m[1] else 1


def polynomial_faults(tex: str) -> list:
    """Each sum in ``tex`` whose powers of ``s`` do not descend, or repeat (not collected)."""
    faults = []
    for group in _groups(tex):
        powers = []
        for term in _top_terms(group):
            flat = _flat(term)
            # the exponent of s^{k} is inside braces: read it from the term itself
            power = _s_power(term) if "s^" in term and "s^" not in flat.replace("s^", "s^", 1) else _s_power(flat)
            if power is None:
                continue
            if "s^{" in term and _S_POWER.search(_SUBSCRIPT.sub("", term)):
                power = _s_power(term) if _S_POWER.search(_SUBSCRIPT.sub("", flat)) else 0
            powers.append(power)
        if any(p > 0 for p in powers) and (powers != sorted(powers, reverse=True)
                                            or len([p for p in powers if p]) != len({p for p in powers if p})):
            faults.append(group.replace("\x01", r"\left(").replace("\x02", r"\right)")[:120])
    return faults


def reciprocal_exponentials(tex: str) -> list:
    """Each ``\\frac{...}{e^{...}}``: a decay written as a division by a growth."""
    return [m.group(0)[:80] for m in re.finditer(r"\\frac\{", tex) if _denominator(tex, m.end() - 1).startswith("e^{")]


def _denominator(tex: str, start: int) -> str:
    depth = 0
    for i in range(start, len(tex)):
        depth += {"{": 1, "}": -1}.get(tex[i], 0)
        if depth == 0:
            return tex[i + 2:] if tex[i + 1:i + 2] == "{" else ""
    return ""


def page_faults(page: str) -> list:
    """Every fault of a page: ``(kind, where)``."""
    faults = []
    for display in _DISPLAY.findall(page):
        faults += [("polynomial not in descending, collected powers of s", f) for f in polynomial_faults(display)]
        faults += [("a decay written as 1/e^", f) for f in reciprocal_exponentials(display)]
    for maths in _DISPLAY.findall(page) + re.findall(r"(?<!\$)\$([^$\n]+)\$(?!\$)", page):
        if r"\left(-1\right)" in maths:
            faults.append(("a minus written as a factor (-1)", maths[:80]))
    found = steps(page)
    for number, text, display in found:
        if display and display.startswith(r"\left[\begin{matrix}") and "=" not in display and "&" not in display:
            faults.append(("a bare column vector, no left-hand side", f"{number}. {text}"))
        if re.match(r"(so|and|which)\b", text):
            faults.append(("a step that begins mid-sentence", f"{number}. {text}"))
    for (n1, t1, _), (n2, t2, _) in zip(found, found[1:]):
        if n2 == n1 + 1 and t1 == t2:
            faults.append(("two steps under one label", f"{n1}. {t1}"))
    section = page.split("## The loop", 1)[1].split("\n## ", 1)[0] if "## The loop" in page else ""
    for loop in re.split(r"\n(?=\*\*[^\n]+\*\* under the)", section):  # each loop of the topic on its own
        shown = _DISPLAY.findall(loop)
        faults += [("the loop shown twice", d[:80]) for i, d in enumerate(shown) if d in shown[:i]]
    return faults


def mathml_reciprocal_exponentials(page: str) -> list:
    """Each ``<mfrac>`` of a page's MathML whose denominator is ``e`` to a power (``x/e^{t}``)."""
    import xml.etree.ElementTree as ET

    found = []
    for m in re.finditer(r"<math[^>]*>.*?</math>", page, re.S):
        try:
            root = ET.fromstring(m.group(0))
        except ET.ParseError:
            continue
        for frac in root.iter("mfrac"):
            under = list(frac)[1] if len(frac) == 2 else None
            while under is not None and under.tag == "mrow" and len(under) == 1:
                under = under[0]
            if under is not None and under.tag == "msup" and (under[0].text or "").strip() == "e":
                found.append(m.group(0)[:120])
    return found
