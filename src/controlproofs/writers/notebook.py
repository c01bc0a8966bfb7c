"""The notebook writer: a topic as an nbformat 4.5 notebook that rebuilds its claims with the
public API, saved without outputs.
"""

from __future__ import annotations

import json

from .markdown import md_prose, md_text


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
