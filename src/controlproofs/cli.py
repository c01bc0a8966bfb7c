"""The command line: ``controlproofs list | derive | check | simulate | figures | notes | grade``.

Exit status: 0 when every claim holds and every answer is right, 1 when a claim fails or an
answer is wrong or unproved, 2 on bad input (one line on stderr, no traceback, nothing on
stdout), 3 on a fault of controlproofs itself (one line saying it is a bug; with ``--json`` a
JSON error object on stdout too), 130 when interrupted (Ctrl-C, SIGTERM, SIGHUP), 141 when the
reader of the output went away. Every text printed has its control characters escaped, so no
input can drive the terminal.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import signal
import sys

from . import __version__
from .errors import DerivationError, ExpressionError, InputError, SimulationError

#: Exit statuses beyond 0 (all good), 1 (a claim failed, an answer is not right) and 2 (bad input).
EXIT_BUG, EXIT_INTERRUPTED, EXIT_PIPE = 3, 130, 141

_CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f-\x9f\u061c\u200e\u200f\u2028\u2029\u202a-\u202e\u2066-\u2069]")


def safe(text: str) -> str:
    """``text`` with every control character (ANSI, OSC, backspace, bidirectional overrides)
    written as a visible escape, so that nothing printed can hide or rewrite other output.

    >>> print(safe("D/(2*k_p) \\x1b[8m"))
    D/(2*k_p) \\x1b[8m
    """
    return _CONTROL.sub(lambda m: f"\\x{ord(m.group()):02x}" if ord(m.group()) < 0x100 else f"\\u{ord(m.group()):04x}",
                        text)


def _out(text: str, end: str = "\n") -> None:
    sys.stdout.write(safe(text) + end)
    sys.stdout.flush()


def _err(text: str) -> None:
    sys.stderr.write(safe(text) + "\n")
    sys.stderr.flush()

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
        if name.strip() in out:
            raise InputError(f"{what} {name.strip()!r} is given twice; give it once")
        out[name.strip()] = value.strip()
    return out


def _numbers(items, what: str) -> dict:
    out = {}
    for name, text in _pairs(items, what).items():
        try:
            value = float(text)
        except ValueError:
            raise InputError(f"{what} {name}: {text!r} is not a number") from None
        if not math.isfinite(value):
            raise InputError(f"{what} {name}={text!r}: not a finite number")
        out[name] = value
    return out


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="controlproofs", description="Derive the lecture's results with SymPy and check them "
                "against simulation.", epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--version", action="version", version=f"controlproofs {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    common = _Parser(add_help=False)
    common.add_argument("--derivations", action="append", metavar="DIR",
                        help="also load the derivation files of DIR (repeatable)")
    common.add_argument("--no-lecture", action="store_true",
                        help="leave the lecture's own derivations out (with --derivations)")

    ls = sub.add_parser("list", parents=[common], help="claim ids and their one-line statements")
    ls.add_argument("ids", nargs="*", metavar="ID", help="ids or prefixes (default: all)")
    ls.add_argument("--json", action="store_true", help="print JSON")

    de = sub.add_parser("derive", parents=[common], help="the proof steps and quantities of a claim")
    de.add_argument("id", metavar="ID", help="a claim id or a prefix (first-order/pd)")
    de.add_argument("--format", choices=("text", "latex", "json"), default="text")
    de.add_argument("--json", action="store_true", help="same as --format json")

    ch = sub.add_parser("check", parents=[common], help="derive and verify claims, symbolically and by simulation")
    ch.add_argument("ids", nargs="*", metavar="ID", help="ids or prefixes (default: every claim)")
    ch.add_argument("--param", action="append", metavar="NAME=VALUE", help="fix a parameter instead of drawing it")
    ch.add_argument("--seed", type=int, default=0, help="seed of the random parameter draws (default 0)")
    ch.add_argument("--draws", type=int, default=5, help="random admissible parameter draws (default 5)")
    ch.add_argument("--answer", action="append", metavar="NAME=EXPR", help="check your expression for a quantity")
    _tolerance_options(ch)
    ch.add_argument("--plot", metavar="FILE.svg", help="draw the claim's simulated trajectory at the counterexample "
                    "point against what the answer predicts")
    ch.add_argument("--jobs", type=int, default=None, help="worker processes (default: the cores available, up to 4)")
    ch.add_argument("--json", action="store_true", help="print JSON")
    _executor_options(ch)

    si = sub.add_parser("simulate", parents=[common], help="simulate a claim's closed loop; CSV on stdout")
    si.add_argument("id", metavar="ID", help="a claim id or its topic (first-order/p)")
    si.add_argument("--param", action="append", metavar="NAME=VALUE",
                    help="a parameter value (default: the middle of its sampling range)")
    si.add_argument("--disturbance", default="0", metavar="EXPR", help="d(t), e.g. 'D*sin(omega*t)' (default 0)")
    si.add_argument("--x0", action="append", metavar="NAME=VALUE",
                    help="an initial state (default: 1 for the first state, 0 for the others)")
    si.add_argument("--t-end", type=float, default=10.0, help="final time (default 10)")
    si.add_argument("--samples", type=int, default=201, help="output points from 0 to t-end (default 201)")
    fi = sub.add_parser("figures", parents=[common],
                        help="write the figures (phase portraits, tau sweeps, pole loci) as PNG and SVG")
    fi.add_argument("names", nargs="*", metavar="NAME", help="figure names or prefixes (default: all)")
    fi.add_argument("--out", default="docs/figures", help="folder to write to (default docs/figures)")
    fi.add_argument("--list", action="store_true", help="only list the figure names")

    gr = sub.add_parser("grade", parents=[common], help="grade a class: a verdict for every row of an answers file",
                        description="Grade a CSV or JSON Lines file of student, claim, quantity, answer rows: one "
                        "verdict row per input row, in order (right, wrong, unproved or invalid, the reason and "
                        "the counterexample), written to --out (CSV or JSON Lines by its extension) or, without "
                        "--out, to stdout as CSV. A summary per student and per quantity goes to stdout (to "
                        "stderr when the results do). Each claim is derived once and each distinct answer judged "
                        "once.")
    gr.add_argument("answers", metavar="ANSWERS", help="a .csv or .jsonl file with columns student, claim, quantity, answer")
    gr.add_argument("--out", metavar="RESULTS", help="the results file, .csv or .jsonl")
    gr.add_argument("--jobs", type=int, default=None, help="worker processes (default: the cores available, up to 4)")
    gr.add_argument("--seed", type=int, default=0, help="seed of the parameter draws (default 0)")
    gr.add_argument("--draws", type=int, default=5, help="parameter draws per answer (default 5)")
    _tolerance_options(gr)
    gr.add_argument("--weights", metavar="FILE", help="a rubric: CSV or JSON Lines of claim, quantity, weight and "
                    "optionally exact, rtol (partial credit, and how decimals are judged, per quantity)")
    gr.add_argument("--format", choices=("csv", "jsonl", "gradescope"), default=None,
                    help="the results' format (default: by the extension of --out; gradescope writes Gradescope's "
                    "autograder results.json, one file per student into a folder when there are several)")
    gr.add_argument("--figures", metavar="DIR", help="draw each wrong answer's counterexample into DIR (SVG)")
    gr.add_argument("--feedback", metavar="LEVEL", default=None,
                    help="what a student is shown: verdict, diagnosis, counterexample or answer, each with what the "
                    "one before it shows (default counterexample: never the derived answer); a rubric's feedback "
                    "column sets it per quantity")
    gr.add_argument("--visibility", default=None, metavar="WHEN",
                    help="when Gradescope shows the tests: visible (default), hidden, after_due_date, after_published")
    gr.add_argument("--answer-visibility", default=None, metavar="WHEN",
                    help="when Gradescope shows the derived answer, a test of its own: hidden (default), visible, "
                    "after_due_date, after_published")
    _executor_options(gr)

    no = sub.add_parser("notes", parents=[common],
                        help="build the lecture notes (Markdown, HTML, LaTeX/PDF, notebooks) from the "
                        "derivations", description="Build the lecture notes: one page per topic and an index, in "
                        "every format asked for. The PDF is built where a TeX engine (latexmk or pdflatex) is "
                        "installed. A second build with nothing changed renders from the cache.")
    no.add_argument("--out", default="docs/notes", help="the notes folder, replaced as a whole (default docs/notes)")
    no.add_argument("--format", default=None, metavar="LIST",
                    help="comma-separated formats from md, html, tex, pdf, ipynb (default: all)")
    no.add_argument("--check", action="store_true", help="build afresh and compare with --out: exit 1 listing the "
                    "files that differ (the PDF is not compared, figures within a tolerance far below what can be "
                    "seen, so another machine's last digits never decide)")
    no.add_argument("--jobs", type=int, default=None, help="worker processes (default: the cores available, up to 4)")
    no.add_argument("--seed", type=int, default=0, help="seed of the checks' parameter draws (default 0)")
    no.add_argument("--draws", type=int, default=5, help="parameter draws per claim (default 5)")
    return p


def _tolerance_options(parser) -> None:
    parser.add_argument("--exact", action="store_true", help="require exact answers: a decimal is not accepted for "
                        "the exact value it rounds (by default a decimal is judged at the figures written)")
    parser.add_argument("--rtol", type=float, default=None, metavar="R",
                        help="judge decimals within this relative tolerance instead of their written figures")


def _tolerance(args) -> dict:
    if args.exact and args.rtol is not None:
        raise InputError("--exact and --rtol say different things; give one")
    if args.rtol is not None and not (math.isfinite(args.rtol) and 0 < args.rtol < 1):
        raise InputError(f"--rtol {args.rtol:g}: a relative tolerance between 0 and 1 (1e-3)")
    return {"exact": args.exact, "rtol": args.rtol}


def _executor_options(parser) -> None:
    parser.add_argument("--executor", choices=("local", "dask"), default="local",
                        help="where the work runs: local worker processes (default) or a Dask cluster")
    parser.add_argument("--scheduler", metavar="ADDRESS", help="the Dask scheduler, tcp://host:8786 (with --executor dask)")


def _check_executor(args) -> None:
    if args.jobs is not None and not 1 <= args.jobs <= 64:
        raise InputError(f"--jobs {args.jobs}: must be from 1 to 64")
    if args.executor == "dask" and not args.scheduler:
        raise InputError("--executor dask needs --scheduler ADDRESS (tcp://host:8786)")
    if args.scheduler and args.executor != "dask":
        raise InputError("--scheduler is for --executor dask")


def _same_file(a, b) -> bool:
    """Whether two paths name one file or folder (through links, or as the same path)."""
    from pathlib import Path

    a, b = Path(a), Path(b)
    try:
        if a.exists() and b.exists() and os.path.samefile(a, b):
            return True
    except OSError:
        pass
    return a.resolve() == b.resolve()


def _distinct_files(named: dict) -> None:
    """No output is an input or another output: each pair of ``{option: path}`` named apart."""
    items = [(k, v) for k, v in named.items() if v is not None]
    for i, (what, path) in enumerate(items):
        for other, path2 in items[i + 1:]:
            if _same_file(path, path2):
                a, b = (other, what) if other != "ANSWERS" and what == "ANSWERS" or other == "--out" else (what, other)
                if b == "ANSWERS":
                    raise InputError(f"{a} {str(named[a])!r}: is the answers file itself; give another file for the "
                                     "results")
                raise InputError(f"{a} {str(named[a])!r}: is also {b}; an output is never an input or another output: "
                                 "give another name")


def _cmd_grade(args) -> int:
    from pathlib import Path

    from .executor import connect_executor, default_jobs
    from .policy import Policy
    from .files import output_file, output_folder
    from .classfile import format_of, read_answers
    from .gradescope import plan_gradescope, write_gradescope
    from .grading import grade, render_summary, results_text, summary, write_results
    from .rubric import read_rubric

    _check_executor(args)
    tolerance = _tolerance(args)
    policy = Policy.read(args.feedback, args.visibility, args.answer_visibility, "--feedback")
    fmt = args.format
    folder_out = False
    _distinct_files({"ANSWERS": args.answers, "--weights": args.weights, "--out": args.out, "--figures": args.figures})
    if args.out is not None:  # every output error before any work
        if fmt == "gradescope" and (Path(args.out).is_dir() or not str(args.out).endswith(".json")):
            out = output_folder(args.out, "--out")
            folder_out = True
        else:
            out = output_file(args.out, "--out")
            if fmt is None:
                fmt = format_of(out, "--out")
    elif fmt == "gradescope":
        raise InputError("--format gradescope writes results.json: give --out results.json (or a folder)")
    figures = output_folder(args.figures, "--figures") if args.figures is not None else None
    rubric = read_rubric(args.weights, policy=policy, **tolerance) if args.weights else None
    connect_executor(args.executor, args.scheduler)
    rows = read_answers(args.answers)
    files = None
    if fmt == "gradescope":
        students = list(dict.fromkeys(r.get("student") for r in rows if r.get("student")))
        if not folder_out and len(students) > 1:
            raise InputError(f"--out {args.out!r}: the answers hold {len(students)} students; Gradescope's results "
                             "are one student's: give a folder for one file each")
        files = plan_gradescope(rows, Path(args.out)) if folder_out else None
    progress = _Progress(0, True)

    def step(name, total):
        progress.total = total
        progress.step(name)

    results = grade(rows, args.seed, args.draws, args.jobs or default_jobs(), args.executor, args.scheduler, step,
                    rubric=rubric or _rubric(tolerance, policy), figures=figures is not None)
    progress.clear()
    if figures is not None:
        _write_figures(results, figures)
    text = render_summary(summary(results))
    if args.out is None:
        _out(results_text(results, fmt or "csv"), end="")
        _err(text.rstrip())
        return 0
    if fmt == "gradescope":
        write_gradescope(results, Path(args.out), files)
    else:
        write_results(results, args.out) if fmt == format_of(Path(args.out), "--out") else \
            write_results_as(results, args.out, fmt)
    _out(f"graded {len(results)} rows into {args.out}\n")
    _out(text, end="")
    return 0


def _rubric(tolerance: dict, policy=None):
    from .rubric import Rubric

    return Rubric(exact=tolerance["exact"], rtol=tolerance["rtol"], policy=policy)


def write_results_as(results, path, fmt) -> None:
    from .files import write_atomic
    from .grading import results_text

    write_atomic(path, results_text(results, fmt))


def _write_figures(results, folder) -> None:
    """Each wrong row's counterexample as ``row-N.svg``; the results name the file."""
    from .files import write_atomic

    for r in results:
        svg = r.pop("figure", None)
        if svg is not None:
            path = folder / f"row-{r['row']:05d}.svg"
            write_atomic(path, svg)
            r["figure"] = str(path)


def _cmd_figures(args) -> int:
    from .portraits import figure_names, get_figure

    names = figure_names()
    chosen = [n for n in names if not args.names or any(n == g or n.startswith(g.rstrip("/") + "/") for g in args.names)]
    if args.names and not chosen:
        raise InputError(f"no figure matches {' '.join(args.names)}; figures are {', '.join(names)}")
    if args.list:
        _out("\n".join(chosen))
        return 0
    from .files import output_folder

    folder = output_folder(args.out)
    from .plotting import plot_figure, save_figure

    for name in chosen:
        try:
            paths = save_figure(plot_figure(get_figure(name)), folder / name.replace("/", "--"))
        except OSError as err:
            raise InputError(f"--out {args.out!r}: cannot write {name} ({err.strerror or err})") from None
        for path in paths:
            _out(str(path))
    return 0


def _cmd_notes(args) -> int:
    from .draws import validate_run
    from .notes import FORMATS, NotesError, collect, compile_pdf, parse_formats, render, tex_engine
    from .notes_folder import differences, validate_out, write
    from .executor import default_jobs

    if args.jobs is not None and not 1 <= args.jobs <= 64:
        raise InputError(f"--jobs {args.jobs}: must be from 1 to 64")
    validate_run(args.seed, args.draws)
    formats = parse_formats(args.format)
    if args.check and args.format is None:
        formats = tuple(f for f in FORMATS if f != "pdf")  # the PDF depends on the TeX installation
    out = validate_out(args.out, check=args.check)
    engine = tex_engine() if "pdf" in formats else None
    if "pdf" in formats and engine is None:
        _err("controlproofs: notice: no TeX engine (latexmk or pdflatex) found, so notes.pdf is not built")
    progress = _Progress(0, True)

    def step(name, total):
        progress.total = total
        progress.step(name)

    data, figures = collect(args.seed, args.draws, args.jobs or default_jobs(), step, args.derivations or (),
                            not args.no_lecture)
    progress.clear()
    files = render(data, figures, formats)
    try:
        pdf = compile_pdf(files, engine)[0] if engine else None
    except NotesError as err:
        raise RuntimeError(str(err)) from None
    failed = [c["id"] for t in data["topics"] for c in t["claims"] if not c["passed"]]
    if args.check:
        diff = differences(files, out)
        if diff:
            _out(f"{args.out} differs from a fresh build ({len(diff)} file{'s' if len(diff) > 1 else ''}); "
                 "run 'controlproofs notes' and commit the result:")
            _out("\n".join(f"  {status:8} {path}" for status, path in diff))
            return 1
        _out(f"{args.out} is up to date ({len(files)} files)")
        return 0
    write(files, out, pdf)
    claims = sum(len(t["claims"]) for t in data["topics"])
    built = ", ".join(f for f in formats if f != "pdf" or pdf is not None)
    topics = len(data["topics"])
    _out(f"wrote {len(files) + (pdf is not None)} files to {args.out} ({built}): {topics} topic{'s' if topics != 1 else ''}, "
         f"{claims - len(failed)} of {claims} claim{'s' if claims != 1 else ''} passed")
    for cid in failed:
        _out(f"FAILED  {cid}")
    return 1 if failed else 0


def _cmd_list(args) -> int:
    from .registry import listing
    from .render import render_list

    summaries = listing(args.ids)
    _out(json.dumps(summaries, indent=2) if args.json else render_list(summaries), end="\n" if args.json else "")
    return 2 if any(s.get("error") for s in summaries) else 0


def _cmd_derive(args) -> int:
    from .registry import find_claims
    from .render import render_derivation_text
    from .report import claim_notes, derivation_dict

    fmt = "json" if args.json else args.format
    claims = find_claims([args.id])
    if fmt == "latex":
        # a fragment for the notes' preamble (docs/notes/preamble.tex)
        from .pages import render_tex_claim

        _out("\n".join(render_tex_claim(claim_notes(c)) for c in claims), end="")
        return 0
    data = [derivation_dict(c) for c in claims]
    if fmt == "json":
        _out(json.dumps(data[0] if len(data) == 1 else data, indent=2))
    else:
        _out("\n".join(render_derivation_text(d) for d in data), end="")
    return 0


class _Progress:
    """A bar ``[#####     ] 12/44 id`` on stderr, rewritten in place, only when stderr is a terminal
    (never in piped output or JSON)."""

    WIDTH = 24

    def __init__(self, total: int, enabled: bool):
        self.total, self.enabled, self.done = total, enabled and sys.stderr.isatty(), 0

    def step(self, cid: str) -> None:
        self.done += 1
        if self.enabled:
            filled = self.WIDTH * self.done // max(self.total, 1)
            bar = "#" * filled + " " * (self.WIDTH - filled)
            sys.stderr.write(f"\r\x1b[K[{bar}] {self.done}/{self.total} {safe(cid)}")
            sys.stderr.flush()

    def clear(self) -> None:
        if self.enabled:
            sys.stderr.write("\r\x1b[K")
            sys.stderr.flush()


def _cmd_check(args) -> int:
    from .render import render_check_entry, render_check_summary
    from .executor import connect_executor, default_jobs
    from .report import plan_check, run_checks, summarize

    _check_executor(args)
    connect_executor(args.executor, args.scheduler)
    fixed = _numbers(args.param, "--param")
    answers = _pairs(args.answer, "--answer")
    tolerance = _tolerance(args)
    if args.plot is not None:
        from .files import output_file

        if not answers:
            raise InputError("--plot draws an answer's counterexample: give --answer NAME=EXPR too")
        if not str(args.plot).lower().endswith(".svg"):
            raise InputError(f"--plot {args.plot!r}: give a file name ending in .svg")
        output_file(args.plot, "--plot")
    jobs = plan_check(args.ids, args.seed, args.draws, fixed, answers, **tolerance)
    entries = []
    progress = _Progress(len(jobs), not args.json)
    for entry in run_checks(jobs, args.jobs or default_jobs(), args.executor, args.scheduler):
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
    from .counterexamples import counterexample_svg
    from .files import write_atomic
    from .registry import get_claim

    from .expressions import parse_expression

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


def _cmd_simulate(args) -> int:
    import sympy as sp

    from .sampling import validate_fixed
    from .expressions import parse_expression
    from .limits import SIMULATION_SECONDS, run_bounded
    from .model import t
    from .registry import find_claims
    from .simulation import DivergenceError, simulate_loop, validate_disturbance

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
        _out(err.partial.to_csv(), end="")
        _err(f"controlproofs: {err}")
        return 0
    except SimulationError as err:  # the integrator gave up at these inputs (stiff, accumulating)
        raise InputError(f"simulate {claim.id}: {err}") from None
    _out(traj.to_csv(), end="")
    return 0


COMMANDS = {"list": _cmd_list, "derive": _cmd_derive, "check": _cmd_check, "simulate": _cmd_simulate,
            "figures": _cmd_figures, "notes": _cmd_notes, "grade": _cmd_grade}


class _Stop(BaseException):
    """SIGTERM or SIGHUP: end the run (and its workers) as Ctrl-C does."""


def _on_signal(signum, _frame):
    raise _Stop(signal.Signals(signum).name)


def main(argv=None) -> int:
    wants_json = "--json" in (sys.argv[1:] if argv is None else list(argv))
    for sig in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, _on_signal)
    try:
        args = _parser().parse_args(argv)
        failed_files = _load_derivations(args)
        code = COMMANDS[args.command](args)
        if failed_files and code in (0, 1):  # the user's files: the others were used, and it says so
            _err(f"controlproofs: error: {failed_files} derivation file{'s' if failed_files > 1 else ''} of yours "
                 "did not load (see above); the others were used")
            return 2
        return code
    except InputError as err:
        _err(f"controlproofs: error: {_one_line(err)}")
        return 2
    except DerivationError as err:  # a derivation of one's own that did not give its claim or figure
        _err(f"controlproofs: error: could not derive: {_one_line(err)}")
        return 2
    except (KeyboardInterrupt, _Stop) as err:
        _err(f"controlproofs: interrupted{f' by {err}' if isinstance(err, _Stop) else ''}; stopped")
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        # the reader went away (| head): say nothing more, as other tools do
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return EXIT_PIPE
    except Exception as err:  # a fault of ours: never exit 1 (wrong answer) or 2 (bad input)
        message = f"{type(err).__name__}: {_one_line(err)}"
        if wants_json:
            try:
                _out(json.dumps({"error": {"kind": "internal", "message": message}}))
            except OSError:
                pass
        _err(f"controlproofs: internal error (a bug in controlproofs, please report it): {message}")
        return EXIT_BUG


def _load_derivations(args) -> int:
    """Add the folders of ``--derivations``; say which derivation files failed to load (the
    others load all the same), and return how many did."""
    from .discovery import add_derivations, load_errors

    if args.no_lecture and not args.derivations:
        raise InputError("--no-lecture leaves nothing to work on; give --derivations DIR too")
    for folder in args.derivations or ():
        add_derivations(folder, lecture=not args.no_lecture)
    from .discovery import entry_point_modules

    errors = load_errors() if args.derivations or entry_point_modules() else []
    for error in errors:
        _err(f"controlproofs: warning: a derivation file failed to load: {_one_line(error)}")
    return len(errors)


def _one_line(err: BaseException) -> str:
    text = " ".join(str(err).split())
    return text if len(text) <= 400 else text[:397] + "..."


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
