"""The command line: ``controlproofs list | derive | check | simulate``.

Exit status: 0 when every claim holds and every answer is right, 1 when a claim fails or an
answer is wrong, 2 on bad input (one line on stderr, no traceback, nothing on stdout).
"""

from __future__ import annotations

import argparse
import json
import math
import sys

from . import __version__
from .errors import DerivationError, ExpressionError, InputError, SimulationError

EPILOG = """examples:
  controlproofs list
  controlproofs derive first-order/pd/ultimate-bound
  controlproofs check first-order/pd
  controlproofs check first-order/p/ultimate-bound --answer 'bound=D/(2*k_p)'
  controlproofs simulate first-order/p --param k_p=2 --disturbance '0.5*sin(3*t)' --t-end 5
"""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2
        raise InputError(message)


def _pairs(items, what: str) -> dict:
    out = {}
    for item in items or ():
        name, sep, value = item.partition("=")
        if not sep or not name.strip() or not value.strip():
            raise InputError(f"{what} {item!r}: expected NAME=VALUE")
        out[name.strip()] = value.strip()
    return out


def _numbers(items, what: str) -> dict:
    out = {}
    for name, text in _pairs(items, what).items():
        try:
            value = float(text)
        except ValueError:
            raise InputError(f"{what} {name}={text}: {text!r} is not a number") from None
        if not math.isfinite(value):
            raise InputError(f"{what} {name}={text}: not a finite number")
        out[name] = value
    return out


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="controlproofs", description="Derive the lecture's results with SymPy and check them "
                "against simulation.", epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--version", action="version", version=f"controlproofs {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True

    ls = sub.add_parser("list", help="claim ids and their one-line statements")
    ls.add_argument("ids", nargs="*", metavar="ID", help="ids or prefixes (default: all)")
    ls.add_argument("--json", action="store_true", help="print JSON")

    de = sub.add_parser("derive", help="the proof steps and quantities of a claim")
    de.add_argument("id", metavar="ID", help="a claim id or a prefix (first-order/pd)")
    de.add_argument("--format", choices=("text", "latex", "json"), default="text")
    de.add_argument("--json", action="store_true", help="same as --format json")

    ch = sub.add_parser("check", help="derive and verify claims, symbolically and by simulation")
    ch.add_argument("ids", nargs="*", metavar="ID", help="ids or prefixes (default: every claim)")
    ch.add_argument("--param", action="append", metavar="NAME=VALUE", help="fix a parameter instead of drawing it")
    ch.add_argument("--seed", type=int, default=0, help="seed of the random parameter draws (default 0)")
    ch.add_argument("--draws", type=int, default=5, help="random admissible parameter draws (default 5)")
    ch.add_argument("--answer", action="append", metavar="NAME=EXPR", help="check your expression for a quantity")
    ch.add_argument("--jobs", type=int, default=None, help="worker processes (default: the cores available, up to 4)")
    ch.add_argument("--json", action="store_true", help="print JSON")

    si = sub.add_parser("simulate", help="simulate a claim's closed loop; CSV on stdout")
    si.add_argument("id", metavar="ID", help="a claim id or its topic (first-order/p)")
    si.add_argument("--param", action="append", metavar="NAME=VALUE",
                    help="a parameter value (default: the middle of its sampling range)")
    si.add_argument("--disturbance", default="0", metavar="EXPR", help="d(t), e.g. 'D*sin(omega*t)' (default 0)")
    si.add_argument("--x0", action="append", metavar="NAME=VALUE",
                    help="an initial state (default: 1 for the first state, 0 for the others)")
    si.add_argument("--t-end", type=float, default=10.0, help="final time (default 10)")
    si.add_argument("--samples", type=int, default=201, help="output points from 0 to t-end (default 201)")
    fi = sub.add_parser("figures", help="write the figures (phase portraits, tau sweeps, pole loci) as PNG and SVG")
    fi.add_argument("names", nargs="*", metavar="NAME", help="figure names or prefixes (default: all)")
    fi.add_argument("--out", default="docs/figures", help="folder to write to (default docs/figures)")
    fi.add_argument("--list", action="store_true", help="only list the figure names")
    return p


def _cmd_figures(args) -> int:
    from .portraits import figure_names, get_figure

    names = figure_names()
    chosen = [n for n in names if not args.names or any(n == g or n.startswith(g.rstrip("/") + "/") for g in args.names)]
    if args.names and not chosen:
        raise InputError(f"no figure matches {' '.join(args.names)}; figures are {', '.join(names)}")
    if args.list:
        print("\n".join(chosen))
        return 0
    from .plotting import plot_figure, save_figure

    for name in chosen:
        for path in save_figure(plot_figure(get_figure(name)), f"{args.out}/{name.replace('/', '--')}"):
            print(path)
    return 0


def _cmd_list(args) -> int:
    from .registry import find_claims
    from .render import render_list
    from .report import claim_summary

    summaries = [claim_summary(c) for c in find_claims(args.ids)]
    print(json.dumps(summaries, indent=2) if args.json else render_list(summaries), end="\n" if args.json else "")
    return 0


def _cmd_derive(args) -> int:
    from .registry import find_claims
    from .render import render_derivation_latex, render_derivation_text
    from .report import derivation_dict

    fmt = "json" if args.json else args.format
    data = [derivation_dict(c) for c in find_claims([args.id])]
    if fmt == "json":
        print(json.dumps(data[0] if len(data) == 1 else data, indent=2))
    else:
        render = render_derivation_text if fmt == "text" else render_derivation_latex
        print("\n".join(render(d) for d in data), end="")
    return 0


def _cmd_check(args) -> int:
    from .render import render_check_text
    from .report import check_report, default_jobs

    if args.draws < 1:
        raise InputError(f"--draws {args.draws}: must be at least 1")
    if args.jobs is not None and args.jobs < 1:
        raise InputError(f"--jobs {args.jobs}: must be at least 1")
    fixed = _numbers(args.param, "--param")
    answers = _pairs(args.answer, "--answer")
    report = check_report(args.ids, args.seed, args.draws, fixed, answers, args.jobs or default_jobs())
    print(json.dumps(report, indent=2) if args.json else render_check_text(report), end="\n" if args.json else "")
    ok = report["summary"]["failed"] == 0 and all(
        a["verdict"] == "right" for c in report["claims"] for a in c["answers"].values())
    return 0 if ok else 1


def _cmd_simulate(args) -> int:
    import sympy as sp

    from .claims import validate_fixed
    from .expressions import parse_expression
    from .model import t
    from .registry import find_claims
    from .simulation import simulate_loop

    claim = find_claims([args.id])[0]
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
    for name in fixed:
        if name not in known and name not in used:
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
    x0 = {name: x0.get(name, 1.0 if i == 0 else 0.0) for i, name in enumerate(states)}
    if not (math.isfinite(args.t_end) and args.t_end > 0):
        raise InputError(f"--t-end {args.t_end}: must be a positive number")
    if not 2 <= args.samples <= 1_000_000:
        raise InputError(f"--samples {args.samples}: must be from 2 to 1000000")
    traj = simulate_loop(loop, params, x0, disturbance, args.t_end, args.samples)
    sys.stdout.write(traj.to_csv())
    return 0


COMMANDS = {"list": _cmd_list, "derive": _cmd_derive, "check": _cmd_check, "simulate": _cmd_simulate,
            "figures": _cmd_figures}


def main(argv=None) -> int:
    try:
        args = _parser().parse_args(argv)
        return COMMANDS[args.command](args)
    except InputError as err:
        print(f"controlproofs: error: {err}", file=sys.stderr)
        return 2
    except (DerivationError, SimulationError) as err:
        print(f"controlproofs: {type(err).__name__}: {err}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
