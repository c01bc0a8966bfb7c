"""The evidence of a design's verdict: the loop simulated at the student's numbers.

For each requirement judged, the claim's loop is simulated at the answer (with the given values,
under the disturbance its check uses: ``D sin(omega t)`` for an amplitude, ``D`` for a constant
one), from its first state at 1; a limit on a state's size (an ultimate bound, a steady
amplitude) is drawn beside the response as the band it must stay in. The data is a
:class:`~controlproofs.portraits.LinePlot`, drawn as the notes' figures are.
"""

from __future__ import annotations

import math

import sympy as sp

#: The longest horizon drawn (in the loop's time units).
MAX_HORIZON = 200.0


def _disturbance(check, point: dict) -> sp.Basic:
    from ..checks.smooth import SteadyAmplitude

    given = getattr(check, "disturbance", None)
    if given is not None:
        return sp.sympify(given)
    D, omega, t = sp.Symbol("D"), sp.Symbol("omega"), sp.Symbol("t")
    if "D" in point and (isinstance(check, SteadyAmplitude) or "omega" in point):
        return D * sp.sin(omega * t)
    return D if "D" in point else sp.Integer(0)


def _horizon(loop, params: dict, omega: float | None) -> float:
    from ..checks.base import slowest_rate

    try:
        rate = slowest_rate(loop, params)
    except Exception:  # noqa: BLE001 - a Jacobian that cannot be taken: the default horizon
        rate = 1.0
    horizon = 8.0 / rate
    if omega:
        horizon = max(horizon, 6 * 2 * math.pi / omega)
    return min(max(horizon, 1.0), MAX_HORIZON)


def design_plot(design, verdict, index: int = -1):
    """The :class:`~controlproofs.portraits.LinePlot` of requirement ``index`` of those judged in
    ``verdict`` (default: the last judged, the first that failed when one did)."""
    from ..checks.smooth import SteadyAmplitude, UltimateBound
    from ..portraits import LinePlot
    from ..registry import get_claim
    from ..simulation import simulate_loop
    from ..simulation.smooth import DivergenceError
    from ..typeset import label

    details = verdict.details
    failed = [d for d in details if d["symbolic"] is False]
    d = failed[0] if failed and index == -1 else details[index]
    req = d["requirement"]
    claim = get_claim(req.claim)
    q = claim.quantity(req.quantity)
    loop = claim.loop
    names = {p.name for p in claim.parameters}
    point = dict(verdict.point)
    params = {p.name: (p.low + p.high) / 2 for p in claim.parameters}
    params.update({n: float(v) for n, v in point.items() if n in names})
    state = getattr(q.check, "state", None) or loop.states[0]
    state = getattr(state, "name", str(state))
    x0 = {x.name: 1.0 if i == 0 else 0.0 for i, x in enumerate(loop.states)}
    horizon = _horizon(loop, params, params.get("omega"))
    disturbance = _disturbance(q.check, params)
    try:
        traj = simulate_loop(loop, params, x0, disturbance, horizon, 1201)
        note = ""
    except DivergenceError as err:
        traj, note = err.partial, " (it diverges)"
    lines = [(f"the loop at your numbers{note}", tuple(traj.t), tuple(traj[state]), "line")]
    if req.limit is not None and isinstance(q.check, (SteadyAmplitude, UltimateBound)):
        limit = float(req.limit)
        span = (float(traj.t[0]), float(traj.t[-1]))
        lines.append(("_nolegend_", span, (-limit, -limit), "dashed"))  # first: both in one style
        lines.append((f"the limit ±{req.limit}", span, (limit, limit), "dashed"))
    yours = ", ".join(f"{n} = {v}" for n, v in point.items() if n in design.choose)
    outcome = "met" if d["symbolic"] and d["numeric"] else "not met" if d["symbolic"] is False else "not decided"
    title = f"Question {design.name} at {yours}: {outcome}: {req.said()}"
    return LinePlot(f"design/{design.name}", title, "time $t$", label(state), tuple(lines))


def design_svg(design, verdict) -> bytes:
    """The SVG of :func:`design_plot`."""
    from ..plotting import figure_bytes, plot_figure

    return figure_bytes(plot_figure(design_plot(design, verdict)), "svg")
