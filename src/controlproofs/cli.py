"""The command line: ``controlproofs list | derive | check | simulate | figures | notes | exercises | grade``.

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
import os
import signal
import sys

from . import __version__
from .commands.check import _cmd_check
from .commands.common import _err, _one_line, _out, safe  # noqa: F401 - safe is the printing rule, named here too
from .commands.derive import _cmd_derive
from .commands.exercises import _cmd_exercises
from .commands.figures import _cmd_figures
from .commands.grade import _cmd_grade
from .commands.listing import _cmd_list
from .commands.notes import _cmd_notes
from .commands.simulate import _cmd_simulate
from .errors import DerivationError, InputError

#: Exit statuses beyond 0 (all good), 1 (a claim failed, an answer is not right) and 2 (bad input).
EXIT_BUG, EXIT_INTERRUPTED, EXIT_PIPE = 3, 130, 141


EPILOG = """examples:
  controlproofs list
  controlproofs derive first-order/pd/ultimate-bound
  controlproofs check first-order/pd
  controlproofs check first-order/p/ultimate-bound --answer 'bound=D/(2*k_p)'
  controlproofs simulate first-order/p --param k_p=2 --disturbance '0.5*sin(3*t)' --t-end 5
"""


#: What each command's help ends with (and its page in the reference shows): examples to copy, and
#: what each exit status means for it. 3 (a fault of ours), 130 (interrupted) and 141 (the reader
#: went away) mean the same for every command.
COMMAND_EPILOGS = {
    "list": (["controlproofs list", "controlproofs list first-order/pd --json",
              "controlproofs list --derivations course --no-lecture"],
             {0: "the claims are listed", 2: "bad input: an unknown id, a folder that is not one of derivations"}),
    "derive": (["controlproofs derive first-order/pd/ultimate-bound", "controlproofs derive first-order/pd --format latex"],
               {0: "the claims are derived", 2: "bad input: an unknown id or format"}),
    "check": (["controlproofs check", "controlproofs check first-order/pd --draws 30 --seed 1",
               "controlproofs check first-order/p/ultimate-bound --answer 'bound=D/(2*k_p)' --plot wrong.svg",
               "controlproofs check --derivations course --no-lecture --json"],
              {0: "every claim holds, on both halves, and every answer is right",
               1: "a claim fails, or an answer is wrong or unproved",
               2: "bad input: an unknown id, a parameter that is not a number or outside its range, an answer "
                  "that cannot be read"}),
    "simulate": (["controlproofs simulate first-order/p --param k_p=2 --disturbance '0.5*sin(3*t)' --t-end 5 > run.csv"],
                 {0: "the trajectory is written", 2: "bad input: an unknown id, parameter or initial state"}),
    "figures": (["controlproofs figures --list", "controlproofs figures double-integrator --out figures"],
                {0: "the figures are written", 2: "bad input: an unknown figure, a folder that cannot be written"}),
    "notes": (["controlproofs notes", "controlproofs notes --format md,html --out site/notes",
               "controlproofs notes --check"],
              {0: "the notes are written (or, with --check, up to date) and every claim passed",
               1: "a claim failed, or (with --check) the folder differs from a fresh build",
               2: "bad input: a folder that is not notes of ours, or that cannot be written; an unknown format"}),
    "exercises": (["controlproofs exercises homework.json --out homework",
                   "controlproofs exercises homework.json --out homework --format html,pdf",
                   "controlproofs exercises homework.json --out homework --autograder"],
                  {0: "the sheets, the key (every key checked) and the answers template are written",
                   2: "bad input: an assignment that cannot be read, an unknown claim, quantity or parameter, a "
                      "folder that is not sheets of ours"}),
    "grade": (["controlproofs grade answers.csv --out results.csv",
               "controlproofs grade answers.csv --weights rubric.csv --feedback diagnosis --figures why/",
               "controlproofs grade answers.csv --format gradescope --out results/",
               "controlproofs grade answers.csv --assignment homework.json --out results.csv",
               "controlproofs grade submissions/*.csv --assignment homework.json --out results.csv"],
              {0: "the class is graded: each row's verdict (right, wrong, unproved, invalid) is in the results",
               2: "bad input: a file that cannot be read, a column or claim that does not exist, an output that "
                  "is an input"}),
}


def _epilog(name: str) -> str:
    examples, statuses = COMMAND_EPILOGS[name]
    lines = ["examples:", *(f"  {e}" for e in examples), "", "exit status:"]
    lines += [f"  {code}  {what}" for code, what in statuses.items()]
    lines.append(f"  {EXIT_BUG}  a fault of controlproofs itself (a bug); 130 interrupted; 141 the reader of the output went away")
    return "\n".join(lines) + "\n"


def _command(sub, name: str, **kwargs) -> argparse.ArgumentParser:
    """A command's parser, its help ending with its examples and exit statuses."""
    return sub.add_parser(name, epilog=_epilog(name), formatter_class=argparse.RawDescriptionHelpFormatter, **kwargs)


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2
        raise InputError(message)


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

    ls = _command(sub, "list", parents=[common], help="claim ids and their one-line statements")
    ls.add_argument("ids", nargs="*", metavar="ID", help="ids or prefixes (default: all)")
    ls.add_argument("--json", action="store_true", help="print JSON")

    de = _command(sub, "derive", parents=[common], help="the proof steps and quantities of a claim")
    de.add_argument("id", metavar="ID", help="a claim id or a prefix (first-order/pd)")
    de.add_argument("--format", choices=("text", "latex", "json"), default="text")
    de.add_argument("--json", action="store_true", help="same as --format json")

    ch = _command(sub, "check", parents=[common], help="derive and verify claims, symbolically and by simulation")
    ch.add_argument("ids", nargs="*", metavar="ID", help="ids or prefixes (default: every claim)")
    ch.add_argument("--param", action="append", metavar="NAME=VALUE",
                    help="fix a parameter instead of drawing it (a decimal, or a ratio such as 3/2)")
    ch.add_argument("--seed", type=int, default=0, help="seed of the random parameter draws (default 0)")
    ch.add_argument("--draws", type=int, default=5, help="random admissible parameter draws (default 5)")
    ch.add_argument("--answer", action="append", metavar="NAME=EXPR", help="check your expression for a quantity")
    _tolerance_options(ch)
    ch.add_argument("--plot", metavar="FILE.svg", help="draw the claim's simulated trajectory at the counterexample "
                    "point against what the answer predicts")
    ch.add_argument("--jobs", type=int, default=None, help="worker processes (default: the cores available, up to 4)")
    ch.add_argument("--json", action="store_true", help="print JSON")
    ch.add_argument("--fresh", action="store_true", help="check every claim again, even one whose identical check "
                    "of the same sources passed before (whose verdict is otherwise given again)")
    _executor_options(ch)

    si = _command(sub, "simulate", parents=[common], help="simulate a claim's closed loop; CSV on stdout")
    si.add_argument("id", metavar="ID", help="a claim id or its topic (first-order/p)")
    si.add_argument("--param", action="append", metavar="NAME=VALUE",
                    help="a parameter value, a decimal or a ratio such as 3/2 (default: the middle of its "
                    "sampling range)")
    si.add_argument("--disturbance", default="0", metavar="EXPR", help="d(t), e.g. 'D*sin(omega*t)' (default 0)")
    si.add_argument("--x0", action="append", metavar="NAME=VALUE",
                    help="an initial state, a decimal or a ratio (default: 1 for the first state, 0 for the others)")
    si.add_argument("--t-end", type=float, default=10.0, help="final time (default 10)")
    si.add_argument("--samples", type=int, default=201, help="output points from 0 to t-end (default 201)")
    fi = _command(sub, "figures", parents=[common],
                        help="write the figures (phase portraits, tau sweeps, pole loci) as PNG and SVG")
    fi.add_argument("names", nargs="*", metavar="NAME", help="figure names or prefixes (default: all)")
    fi.add_argument("--out", default="docs/figures", help="folder to write to (default docs/figures)")
    fi.add_argument("--list", action="store_true", help="only list the figure names")

    gr = _command(sub, "grade", parents=[common], help="grade a class: a verdict for every row of an answers file",
                        description="Grade a CSV or JSON Lines file of student, claim, quantity, answer rows: one "
                        "verdict row per input row, in order (right, wrong, unproved or invalid, the reason and "
                        "the counterexample), written to --out (CSV or JSON Lines by its extension) or, without "
                        "--out, to stdout as CSV. A summary per student and per quantity goes to stdout (to "
                        "stderr when the results do). Each claim is derived once and each distinct answer judged "
                        "once.")
    gr.add_argument("answers", metavar="ANSWERS", nargs="+", help="a .csv or .jsonl file with columns student, claim, "
                    "quantity, answer; or several (one per student, say), graded as one class")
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
    gr.add_argument("--assignment", metavar="FILE", help="an assignment (JSON: seed, students, exercises) whose "
                    "exercises give each student their own numbers: an answer to one is judged against the "
                    "student's own variant")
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

    xe = _command(sub, "exercises", parents=[common],
                  help="each student's sheet, the key and the answers template of an assignment",
                  description="From an assignment (JSON: seed, students, exercises), write each student's sheet "
                  "with their own numbers (sheets/), the instructor's key (key.csv, every key checked by its claim "
                  "symbolically and by simulation first, and every design question's example answer judged right) "
                  "and the answers template that 'grade --assignment' reads (answers.csv). An exercise names a "
                  "claim's quantity and the parameters that take each student's numbers (none: a symbolic "
                  "question); one with 'choose' is a design question, judged by its requirements.")
    xe.add_argument("assignment", metavar="ASSIGNMENT", help="the assignment, a .json file")
    xe.add_argument("--out", required=True, metavar="DIR", help="the folder of sheets: new, empty or written "
                    "before (a build replaces what it wrote and keeps every other file)")
    xe.add_argument("--format", default=None, metavar="LIST", help="comma-separated sheet formats from md, html, "
                    "pdf (default: all three, pdf where a TeX engine, latexmk or pdflatex, is found)")
    xe.add_argument("--jobs", type=int, default=None, help="worker processes checking the keys and compiling the "
                    "PDF sheets (default: the cores available, up to 4)")
    xe.add_argument("--autograder", action="store_true", help="also write Gradescope's autograder (autograder/: "
                    "setup.sh, run_autograder and the assignment; zip the folder's files for Gradescope)")

    no = _command(sub, "notes", parents=[common],
                        help="build the lecture notes (Markdown, HTML, LaTeX/PDF, notebooks) from the "
                        "derivations", description="Build the lecture notes: one page per topic and an index, in "
                        "every format asked for. The PDF is built where a TeX engine (latexmk or pdflatex) is "
                        "installed. A second build with nothing changed renders from the cache.")
    no.add_argument("--out", default="docs/notes", help="the notes folder: a build replaces what it wrote and keeps every other file "
                    "(default docs/notes)")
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


def _executor_options(parser) -> None:
    parser.add_argument("--executor", choices=("local", "dask"), default="local",
                        help="where the work runs: local worker processes (default) or a Dask cluster")
    parser.add_argument("--scheduler", metavar="ADDRESS", help="the Dask scheduler, tcp://host:8786 (with --executor dask)")


COMMANDS = {"list": _cmd_list, "derive": _cmd_derive, "check": _cmd_check, "simulate": _cmd_simulate,
            "figures": _cmd_figures, "notes": _cmd_notes, "exercises": _cmd_exercises, "grade": _cmd_grade}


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

    if not (args.derivations or entry_point_modules()):
        return 0
    from . import cache

    recorded = cache.recorded_loads() if args.command == "list" else None
    if recorded is not None:  # the listing of these very files is kept: no file of yours is imported
        messages = [f"{e['where']}: {e['message']}" for e in recorded]
    else:
        errors = load_errors()
        cache.record_loads(errors)
        messages = [str(e) for e in errors]
    for message in messages:
        _err(f"controlproofs: warning: a derivation file failed to load: {_one_line(message)}")
    return len(messages)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
