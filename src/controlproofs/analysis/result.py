"""The value every analysis returns: named quantities and the proof steps that produced them."""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping

import sympy as sp



@dataclass(frozen=True)
class Result:
    """Named results of one analysis, with the steps that derived them.

    The steps come from the same computation that gives the quantities, so the narrative and
    the answer cannot drift apart. ``notes`` hold remarks the renderers show beside the steps
    (a condition used, a reference).

    Examples
    --------
    What an analysis returns: named quantities and the steps that derived them:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> x, u, d = sp.symbols("x u d", real=True)
    >>> k, D = sp.symbols("k D", positive=True)
    >>> loop = cp.close_loop(cp.Plant((x,), (u + d,), u, d, name="integrator"), cp.Law(-k * x, (k,), name="P law"))
    >>> result = cp.derive_equilibrium(loop)
    >>> result["x"]
    d/k
    >>> [step.text for step in result.steps]
    ['With a constant $d$, set every rate to zero:', 'The unique equilibrium is']
    """

    quantities: Mapping[str, sp.Basic]
    steps: tuple = ()
    notes: tuple = ()
    references: tuple = field(default=())

    def __post_init__(self):
        object.__setattr__(self, "quantities", MappingProxyType(dict(self.quantities)))

    def __getitem__(self, name: str) -> sp.Basic:
        return self.quantities[name]

    def _repr_markdown_(self) -> str:
        from ..typeset import latex

        lines = [f"- {s.text} ${latex(s.expr)}$" if s.expr is not None else f"- {s.text}" for s in self.steps]
        lines += [f"- **{k}** = ${latex(v)}$" for k, v in self.quantities.items()]
        return "\n".join(lines)

    def _repr_html_(self) -> str:
        from html import escape

        from ..typeset import mathml

        items = [f"<li>{escape(s.text)} {mathml(s.expr, True) if s.expr is not None else ''}</li>" for s in self.steps]
        items += [f"<li><strong>{escape(k)}</strong> = {mathml(v)}</li>" for k, v in self.quantities.items()]
        return "<ol>" + "".join(items) + "</ol>"

    def _repr_latex_(self) -> str:
        from ..typeset import latex

        rows = [rf"\text{{{k.replace('_', ' ')}}} &= {latex(v)}" for k, v in self.quantities.items()]
        return r"$$\begin{aligned}" + r" \\ ".join(rows) + r"\end{aligned}$$"


def names_in(*context) -> set:
    """The symbol names that ``context`` uses: expressions, and closed loops or plants (their
    states, parameters, disturbance and right-hand sides)."""
    names = set()
    context = list(context)
    context += [part for item in context for part in (getattr(item, "plant", None), getattr(item, "law", None)) if part]
    for item in context:
        if hasattr(item, "control") and hasattr(item, "integrals"):  # a law
            names |= {x.name for x in item.parameters} | {z.name for z, _ in item.integrals}
            continue
        if hasattr(item, "states") and hasattr(item, "rhs"):
            extra = [getattr(item, "disturbance", None), getattr(item, "input", None)]
            exprs = list(item.states) + list(item.rhs) + list(getattr(item, "parameters", ())) + [e for e in extra if e]
        else:
            exprs = [item]
        for e in exprs:
            names |= {x.name for x in sp.sympify(e).free_symbols}
    return names


def fresh_symbol(name: str, taken: set, **assumptions) -> sp.Symbol:
    """A symbol for a proof step, named ``name`` unless ``taken`` (the names of the system at
    hand, :func:`names_in`) has it, then ``name_1``, ``name_2``, ...: an analysis's own names never
    give a user's symbol a second meaning (a plant's friction ``b`` is not the analysis's ``b``).

    >>> fresh_symbol("b", {"b", "J"})
    b_1
    """
    chosen, k = name, 0
    while chosen in taken:
        k += 1
        chosen = f"{name}_{k}"
    return sp.Symbol(chosen, **assumptions)
