"""``controlproofs grade``: a class's answers judged, each student's results written where the options say, every output checked before any work."""

from __future__ import annotations

import os

from ..errors import InputError
from .common import _check_executor, _err, _out, _Progress, _tolerance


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


def _distinct_files(named: dict, answers=()) -> None:
    """No output is an input or another output: each pair of ``{option: path}`` and each of the
    ``answers`` files named apart (answers files among themselves are read, not written)."""
    items = [("ANSWERS", a) for a in answers] + [(k, v) for k, v in named.items() if v is not None]
    for i, (what, path) in enumerate(items):
        for other, path2 in items[i + 1:]:
            if what == other == "ANSWERS":
                continue
            if _same_file(path, path2):
                a, b = (other, what) if other != "ANSWERS" and what == "ANSWERS" or other == "--out" else (what, other)
                shown = path2 if a == other else path
                if b == "ANSWERS":
                    itself = "the answers file itself" if len(answers) == 1 else "one of the answers files"
                    raise InputError(f"{a} {str(shown)!r}: is {itself}; give another file for the results")
                raise InputError(f"{a} {str(shown)!r}: is also {b}; an output is never an input or another output: "
                                 "give another name")


def _cmd_grade(args) -> int:
    from pathlib import Path

    from ..executor import connect_executor, default_jobs
    from ..policy import Policy
    from ..files import output_file, output_folder
    from ..classfile import format_of, read_answer_files
    from ..gradescope import plan_gradescope, write_gradescope
    from ..grading import grade, render_summary, results_text, summary, write_results
    from ..rubric import read_rubric

    _check_executor(args)
    tolerance = _tolerance(args)
    policy = Policy.read(args.feedback, args.visibility, args.answer_visibility, "--feedback")
    fmt = args.format
    folder_out = False
    answers = args.answers if isinstance(args.answers, list) else [args.answers]
    _distinct_files({"--weights": args.weights, "--out": args.out, "--figures": args.figures,
                     "--assignment": args.assignment}, answers)
    if args.figures is not None and len(answers) > 1:  # a figure is named after its file
        stems = [Path(a).stem for a in answers]
        twice = sorted({s for s in stems if stems.count(s) > 1})
        if twice:
            raise InputError(f"--figures: two answers files are named {twice[0]!r}; each file's figures are named "
                             "after it, so give files of distinct names")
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
    if args.assignment is not None:
        from ..exercises import read_assignment

        assignment = read_assignment(args.assignment)
        for exercise in assignment.exercises:  # every exercise drawn for the whole class before the work
            assignment.variants(exercise)
    else:
        assignment = None
    connect_executor(args.executor, args.scheduler)
    rows = read_answer_files(answers)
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
                    rubric=rubric or _rubric(tolerance, policy), figures=figures is not None, assignment=assignment)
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
    from ..rubric import Rubric

    return Rubric(exact=tolerance["exact"], rtol=tolerance["rtol"], policy=policy)


def write_results_as(results, path, fmt) -> None:
    from ..files import write_atomic
    from ..grading import results_text

    write_atomic(path, results_text(results, fmt))


def _write_figures(results, folder) -> None:
    """Each wrong row's counterexample (each design answer's response) as ``row-N.svg``, or
    ``FILE-row-N.svg`` when the answers came from several files; the results name the file."""
    from pathlib import Path

    from ..files import write_atomic

    for r in results:
        svg = r.pop("figure", None)
        if svg is not None:
            stem = f"{Path(r['file']).stem}-" if r.get("file") else ""
            path = folder / f"{stem}row-{r['row']:05d}.svg"
            write_atomic(path, svg)
            r["figure"] = str(path)
