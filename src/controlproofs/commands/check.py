"""``controlproofs check``: claims derived and verified, answers judged, a counterexample drawn."""

from __future__ import annotations

import json

from ..errors import InputError
from .common import _check_executor, _err, _numbers, _out, _pairs, _Progress, _tolerance


def _cmd_check(args) -> int:
    from ..render import render_check_entry, render_check_summary
    from ..executor import connect_executor, default_jobs
    from ..report import plan_check, run_checks, summarize

    _check_executor(args)
    connect_executor(args.executor, args.scheduler)
    fixed = _numbers(args.param, "--param")
    answers = _pairs(args.answer, "--answer")
    tolerance = _tolerance(args)
    if args.plot is not None:
        from ..files import output_file

        if not answers:
            raise InputError("--plot draws an answer's counterexample: give --answer NAME=EXPR too")
        if not str(args.plot).lower().endswith(".svg"):
            raise InputError(f"--plot {args.plot!r}: give a file name ending in .svg")
        output_file(args.plot, "--plot")
    jobs = plan_check(args.ids, args.seed, args.draws, fixed, answers, **tolerance)
    entries = []
    progress = _Progress(len(jobs), not args.json)
    for entry in run_checks(jobs, args.jobs or default_jobs(), args.executor, args.scheduler, args.fresh):
        entries.append(entry)
        progress.step(entry["id"])
        if not args.json:
            progress.clear()
            _out(render_check_entry(entry), end="")
    progress.clear()
    summary = summarize(entries)
    if args.json:
        _out(json.dumps({"claims": entries, "summary": summary}, indent=2))
    else:
        _out(render_check_summary(summary), end="")
    if args.plot is not None:
        _plot_counterexample(entries, answers, args)
    if any(e.get("error") for e in entries):  # a derivation of one's own did not give its claim
        return 2
    ok = summary["failed"] == 0 and summary["answers"]["wrong"] == 0 and summary["answers"]["unproved"] == 0
    return 0 if ok else 1


def _plot_counterexample(entries, answers, args) -> None:
    """The first answer's counterexample (or its worst draw) drawn into ``--plot``."""
    from ..counterexamples import counterexample_svg
    from ..files import write_atomic
    from ..registry import get_claim

    from ..expressions import parse_expression

    for entry in entries:
        for name, answer in entry["answers"].items():
            claim = get_claim(entry["id"])
            exact = (answer.get("counterexample_detail") or {}).get("exact") or {}
            # the checked counterexample, its values exact (numbers read by the safe reader); else
            # the worst draw, drawn as what it is: a point where the answer agrees
            point = {k: parse_expression(v, {}, "counterexample") for k, v in exact.items()} or next(
                (q["worst_parameters"] for q in entry["details"] if q["name"] == name and q["worst_parameters"]), {})
            svg = counterexample_svg(claim, name, answers[name], point)
            write_atomic(args.plot, svg)
            shown = ", ".join(f"{k}={v}" if not isinstance(v, float) else f"{k}={v:.4g}" for k, v in sorted(point.items()))
            _err(f"controlproofs: drew {entry['id']} {name} at {shown or 'the middle of its ranges'} into {args.plot}")
            return
