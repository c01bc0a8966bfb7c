"""The notebook writer: a topic as an nbformat 4.5 notebook that rebuilds its claims with the
public API, saved without outputs.
"""

from __future__ import annotations

import json

from .common import capitalised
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


def _gains(topic: dict, loop: dict) -> dict:
    """A value for each parameter of ``loop``: the middle of the range a claim of the topic draws
    it from, else 1."""
    ranges = {p["name"]: (p["low"], p["high"]) for c in topic["claims"] for p in c["parameters"]}
    return {name: float(f"{(ranges[name][0] + ranges[name][1]) / 2:.3g}") if name in ranges else 1.0
            for name in loop.get("parameters", ())}


def _loop_cells(topic: dict) -> list:
    """The cells that build what the page's loop section derives, one step a cell: the plant, the
    law, the loop closed by substitution, and a simulation at gains the reader can change."""
    cells, seen = [("markdown", "## The loop")], []
    for c in topic["claims"]:
        if c["loop"] in seen:
            continue
        seen.append(c["loop"])
        loop = c["loop"]
        cells += [("markdown", f"**{md_text(capitalised(loop['plant_name']))}** under the **{md_text(loop['law_name'])}**"),
                  ("code", f"loop = cp.get_claim({c['id']!r}).loop\nloop.plant.equations()  # the plant"),
                  ("code", "loop.law.control  # the law"),
                  ("code", "loop.equations()  # the law substituted into the plant: the closed loop")]
        if "parameters" in loop:
            cells.append(("code", f"gains = {_gains(topic, loop)!r}  # change a value and rerun\n"
                                  f"run = cp.simulate_loop(loop, gains, disturbance=0.5, t_end=10.0)  "
                                  f"# {loop['disturbance']} = 0.5, from the first state at 1\n"
                                  "{name: round(float(run[name][-1]), 4) for name in run.names}  # where it ends"))
    return cells


def render_notebook(topic: dict, settings: dict) -> str:
    """A notebook (nbformat 4.5) whose cells build what the page derives, cell by cell, with the
    public API (the plant, the law, the closed loop, a simulation at gains the reader changes, each
    claim's quantities and its check), and draw its figures as images. Saved without outputs."""
    seed, draws = settings["seed"], settings["draws"]
    head = [f"# {md_text(topic['title'])}", f"`{topic['slug']}`"]
    if topic["lede"]:
        head.append(f"*{md_text(topic['lede'])}*")
    head += [md_text(p) for p in topic["text"]]
    cells = [("markdown", "\n\n".join(head)),
             ("code", "import controlproofs as cp" + "".join(
                 f"\ncp.add_derivations({folder!r})  # as given to controlproofs notes --derivations"
                 for folder in settings.get("derivations", ())))]
    cells += _loop_cells(topic)
    for c in topic["claims"]:
        cells += [("markdown", f"## {md_prose(c['heading'])}\n\n`{c['id']}`\n\n> {md_text(c['statement'])}"),
                  ("code", f"claim = cp.get_claim({c['id']!r})\n"
                           "{q.name: q.derived for q in claim.quantities}  # what the analysis derives"),
                  ("code", f"verdict = cp.check_claim(claim, seed={seed}, draws={draws})  # symbolically and by "
                           "simulation\nverdict")]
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
