"""The outline of the notes: its topics, one derivation module each, the pages of the notes.

A topic is a derivation module with a claim or a figure; its slug is what its claim ids share
(``first-order/pd``), its title and text its docstring.
"""

from __future__ import annotations

import importlib
import inspect
import sys

from .discovery import LECTURE_PACKAGE
from .portraits import figure_modules
from .registry import claim_ids, module_of


def split_title(line: str) -> tuple:
    """A docstring's first line as ``(title, lede)``: the words before the first colon outside
    maths, and what follows it (the law, a one-line summary), without the closing full stop.

    >>> split_title("Proportional control of the first-order plant: $u_fb = -k_p v$.")
    ('Proportional control of the first-order plant', '$u_fb = -k_p v$')
    >>> split_title("The relay $u = -k sign(x1)$.")
    ('The relay $u = -k sign(x1)$', '')
    """
    line = line.strip().rstrip(".")
    in_maths = False
    for i, ch in enumerate(line):
        if ch == "$":
            in_maths = not in_maths
        elif ch == ":" and not in_maths and line[i + 1:i + 2] in (" ", ""):
            return line[:i].strip(), line[i + 1:].strip()
    return line, ""


def topics() -> list:
    """The topics in lecture order, one per derivation module with a claim or a figure:
    ``{"slug", "module", "title", "lede", "text", "lecture", "section", "claims", "figures"}``. The
    slug is what the module's claim ids share (``first-order/pd``); the title, lede and text come
    from the module's docstring (:func:`split_title`, prose with maths between dollars);
    ``lecture`` says whether the topic is the lecture's or one's own;
    ``section`` is the section the topic opens (the package's ``SECTIONS``, or a module's own
    ``SECTION``), or None.

    Examples
    --------
    The notes' topics, in lecture order:

    >>> import controlproofs as cp
    >>> [t["slug"] for t in cp.topics()[:3]]
    ['first-order/feedforward', 'first-order/p', 'first-order/pi']
    >>> cp.topics()[1]["title"]
    'Proportional control of the first-order plant'
    """
    ids = claim_ids()
    figures = figure_modules()
    package = importlib.import_module(LECTURE_PACKAGE)
    sections = {f"{LECTURE_PACKAGE}.{m}": title for m, title in getattr(package, "SECTIONS", {}).items()}
    modules = list(dict.fromkeys([module_of(c) for c in ids] + list(figures.values())))
    out = []
    for name in modules:
        mine = [c for c in ids if module_of(c) == name]
        drawn = [f for f, m in figures.items() if m == name]
        if not mine and not drawn:
            continue
        module = sys.modules.get(name) or importlib.import_module(name)
        parts = [c.split("/") for c in mine]
        if len(mine) > 1:
            common = []
            for part in zip(*parts):
                if len(set(part)) > 1:
                    break
                common.append(part[0])
        else:
            common = parts[0] if parts else [name.rsplit(".", 1)[-1].replace("_", "-")]
        doc = inspect.getdoc(module) or name.rsplit(".", 1)[-1]
        first, _, text = doc.partition("\n\n")
        title, lede = split_title(" ".join(first.split()))
        out.append({"slug": "/".join(common) or name.rsplit(".", 1)[-1], "module": name, "title": title, "lede": lede,
                    "text": text.strip(), "lecture": name.startswith(LECTURE_PACKAGE + "."),
                    "section": getattr(module, "SECTION", None) or sections.get(name),
                    "claims": mine, "figures": drawn})
    return out
