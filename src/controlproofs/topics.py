"""Topics: one derivation module each, the pages of the notes.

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


def topics() -> list:
    """The topics in lecture order, one per derivation module with a claim or a figure:
    ``{"slug", "module", "title", "text", "section", "claims", "figures"}``. The slug is what the
    module's claim ids share (``first-order/pd``); the title and text are the module's docstring;
    ``section`` is the section the topic opens (the package's ``SECTIONS``, or a module's own
    ``SECTION``), or None."""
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
        title, _, text = doc.partition("\n\n")
        out.append({"slug": "/".join(common) or name.rsplit(".", 1)[-1], "module": name, "title": " ".join(title.split()),
                    "text": text.strip(),
                    "section": getattr(module, "SECTION", None) or sections.get(name),
                    "claims": mine, "figures": drawn})
    return out
