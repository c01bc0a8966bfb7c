"""The figures of the guide's PID design against Ziegler-Nichols: the two loops' unit steps on one
plot, and the Nyquist curve of each loop transfer function with -1 and the sensitivity peak's
circle, drawn from the same derivation as the guide's text. The reference's build runs
``draw(folder)`` (``docs/reference/conf.py``); ``python figures.py FOLDER`` writes them too.
"""

from __future__ import annotations

import sys
from pathlib import Path

import sympy as sp

import controlproofs as cp
from controlproofs.checks.response import step_samples
from controlproofs.plotting import figure_bytes, plot_figure

#: The derivative filter of both designs, and the design of one's own (k_p, k_i, k_d).
N = 20
DESIGNED = (4, 2, 2)


def designs() -> dict:
    """``{name: loop}``: the process ``1/((s + 1)^2 (s/10 + 1))`` under the Ziegler-Nichols PID
    (from its ultimate gain and period, derived) and under the design, both filtered at ``N``."""
    s = cp.s
    plant = cp.Plant.from_transfer_function(1 / ((s + 1) ** 2 * (s / 10 + 1)))
    K = sp.Symbol("K", positive=True)
    r, y = sp.symbols("r y", real=True)
    under_p = cp.close_loop(plant, cp.Law(K * (r - y), (K,), inputs=(r,)))
    ultimate = cp.derive_ultimate_gain(cp.derive_characteristic_polynomial(under_p)["char_poly"], K)
    zn = cp.ziegler_nichols(ultimate["K_u"], ultimate["T_u"])
    gains = {"Ziegler-Nichols": (zn["k_p"], zn["k_i"], zn["k_d"]), "designed": DESIGNED}
    return {name: cp.close_loop(plant, cp.pid(*g, N, reference="r")) for name, g in gains.items()}


def figures() -> dict:
    """``{file stem: figure data}`` of the guide's figures."""
    loops = designs()
    lines, words = [], []
    for name, loop in loops.items():
        t, y = step_samples(loop, {}, "y", "r")
        lines.append((name, tuple(t), tuple(y), "line"))
        measured = cp.step_figures(loop, {}, "y", "r")
        words.append(f"{name}: rise ${measured['rise_time']:.2f}$, overshoot ${100 * measured['overshoot']:.0f}$ %, "
                     f"settling ${measured['settling_time']:.2f}$ (2 %)")
    lines.append(("$r = 1$", (0.0, max(max(line[1]) for line in lines)), (1.0, 1.0), "dashed"))
    steps = cp.LinePlot("guide/pid-steps", "the unit step of $y$ under both designs", "time $t$", "$y$",
                        tuple(lines), caption="; ".join(words) + ", measured on the simulated steps.")
    out = {"pid-steps": steps}
    for name, loop in loops.items():
        stem = "pid-nyquist-" + ("zn" if name == "Ziegler-Nichols" else "designed")
        out[stem] = cp.nyquist_figure(f"guide/{stem}", f"the {name} loop", loop, {})
    return out


def draw(folder) -> list:
    """Write each figure as ``folder/<stem>.svg``; the paths written."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for stem, data in figures().items():
        path = folder / f"{stem}.svg"
        path.write_bytes(figure_bytes(plot_figure(data), "svg"))
        written.append(path)
    return written


if __name__ == "__main__":
    for written in draw(sys.argv[1] if len(sys.argv) > 1 else "."):
        print(written)
