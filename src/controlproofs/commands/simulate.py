"""``controlproofs simulate``: a claim's closed loop simulated, CSV on stdout."""

from __future__ import annotations

import math

from ..errors import ExpressionError, InputError, SimulationError
from .common import _err, _numbers, _out


def _cmd_simulate(args) -> int:
    import sympy as sp

    from ..sampling import validate_fixed
    from ..expressions import parse_expression
    from ..limits import SIMULATION_SECONDS, run_bounded
    from ..model import t
    from ..registry import find_claims
    from ..simulation import DivergenceError, simulate_loop, validate_disturbance
    from ..simulation.smooth import with_control

    claims = find_claims([args.id])
    loops = {c.loop for c in claims}
    if len(loops) > 1:
        raise InputError(f"{args.id!r} selects {len(claims)} claims with {len(loops)} different loops; simulate one of "
                         f"them: {', '.join(c.id for c in claims)}")
    claim = claims[0]
    loop = claim.loop
    fixed = _numbers(args.param, "--param")
    known = {p.name: p.symbol for p in claim.parameters} | {p.name: p for p in loop.parameters}
    symbols = {"t": t} | known | {n: sp.Symbol(n, real=True) for n in fixed if n not in known}
    try:
        disturbance = parse_expression(args.disturbance, symbols, "--disturbance")
    except ExpressionError as err:
        hint = "; give its value with --param NAME=VALUE" if "unknown name" in str(err) else ""
        raise ExpressionError(f"{err}{hint}") from None
    used = {x.name for x in disturbance.free_symbols}
    simulated = {p.name for p in loop.parameters} | used
    for name in fixed:
        if name in simulated:
            continue
        if name == loop.disturbance.name:
            raise InputError(f"--param {name}: {name} is the disturbance of {claim.id}, which the simulation takes "
                             f"from --disturbance: give --disturbance {fixed[name]:g}")
        starts = {f"{x.name}_0": x.name for x in loop.states}
        if name in starts:
            raise InputError(f"--param {name}: the simulation starts from --x0; give --x0 {starts[name]}={fixed[name]:g}")
        if name in known:
            raise InputError(f"--param {name}: the simulation of {claim.id} does not use {name} (it uses "
                             f"{', '.join(sorted(p.name for p in loop.parameters)) or 'no parameter'}, and the "
                             "disturbance's); use it in --disturbance or leave it out")
        raise InputError(f"--param {name}: neither {claim.id} nor the disturbance has a parameter {name!r} "
                         f"(parameters: {', '.join(sorted(known))})")
    params = {p.name: (p.low + p.high) / 2 for p in claim.parameters}
    params.update(fixed)
    params.update(validate_fixed(claim, fixed))
    missing = sorted(({p.name for p in loop.parameters} | used) - {"t"} - set(params))
    if missing:
        raise InputError(f"simulate {claim.id} needs --param for {', '.join(missing)}")
    x0 = _numbers(args.x0, "--x0")
    states = [x.name for x in loop.states]
    for name in x0:
        if name not in states:
            raise InputError(f"--x0 {name}: not a state of {claim.id} (states: {', '.join(states)})")
        if abs(x0[name]) > 1e6:
            raise InputError(f"--x0 {name}={x0[name]:g}: initial states up to 1e6 in magnitude are supported")
    x0 = {name: x0.get(name, 1.0 if i == 0 else 0.0) for i, name in enumerate(states)}
    if not (math.isfinite(args.t_end) and 1e-6 <= args.t_end <= 1e5):
        raise InputError(f"--t-end {args.t_end:g}: must be from 1e-06 to 1e+05")
    if not 2 <= args.samples <= 1_000_000:
        raise InputError(f"--samples {args.samples}: must be from 2 to 1000000")
    validate_disturbance(disturbance, params, args.t_end, "--disturbance")
    try:
        traj = run_bounded(simulate_loop, loop, params, x0, disturbance, args.t_end, args.samples,
                           seconds=SIMULATION_SECONDS, what=f"simulating {claim.id} to t = {args.t_end:g}")
    except DivergenceError as err:
        _out(with_control(loop, err.partial, params, disturbance).to_csv(), end="")
        _err(f"controlproofs: {err}")
        return 0
    except SimulationError as err:  # the integrator gave up at these inputs (stiff, accumulating)
        raise InputError(f"simulate {claim.id}: {err}") from None
    _out(with_control(loop, traj, params, disturbance).to_csv(), end="")
    return 0
