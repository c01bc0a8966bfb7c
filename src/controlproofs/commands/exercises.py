"""``controlproofs exercises``: from an assignment, each student's sheet, the key and the answers
template, every output checked before any work."""

from __future__ import annotations

from ..errors import InputError
from .common import _err, _out

FORMATS = ("md", "html", "pdf")


def build_with(files: dict, extra: dict) -> dict:
    """The sheets' files with ``extra`` added, the manifest listing them too."""
    import hashlib
    import json

    from ..exercises.sheets import MANIFEST

    merged = {**{k: v for k, v in files.items() if k != MANIFEST}, **extra}
    manifest = json.loads(files[MANIFEST])
    manifest["files"] = {p: hashlib.sha256(b).hexdigest() for p, b in sorted(merged.items())}
    merged[MANIFEST] = (json.dumps(manifest, indent=1, sort_keys=True) + "\n").encode()
    return merged


def _cmd_exercises(args) -> int:
    from ..executor import default_jobs
    from ..exercises import read_assignment
    from ..exercises.sheets import build, validate_out, write

    if args.jobs is not None and not 1 <= args.jobs <= 64:
        raise InputError(f"--jobs {args.jobs}: must be from 1 to 64")
    from ..notes import tex_engine

    formats = tuple(f.strip() for f in (args.format or ",".join(FORMATS)).split(","))
    unknown = [f for f in formats if f not in FORMATS]
    if unknown or not formats:
        raise InputError(f"--format {args.format!r}: choose from {', '.join(FORMATS)} (comma-separated)")
    if "pdf" in formats and tex_engine() is None:
        if args.format is not None:
            raise InputError("--format pdf: no TeX engine (latexmk or pdflatex) found; install one, or leave pdf out")
        _err("controlproofs: notice: no TeX engine (latexmk or pdflatex) found, so no PDF sheet is built")
        formats = tuple(f for f in formats if f != "pdf")
    out = validate_out(args.out)
    assignment = read_assignment(args.assignment)
    for exercise in assignment.exercises:  # every variant drawn, and every exercise checked, before any file
        assignment.variants(exercise)
    from ..notes import NotesError

    try:
        files = build(assignment, formats, args.jobs or default_jobs())
    except NotesError as err:  # TeX refused a sheet of ours: a fault of ours, not of the input
        raise RuntimeError(str(err)) from None
    if args.autograder:
        from pathlib import Path

        from ..autograder import bundle

        files = build_with(files, bundle(Path(args.assignment).read_text(encoding="utf-8")))
    write(files, out)
    if args.autograder:
        import os

        for name in ("setup.sh", "run_autograder"):  # Gradescope runs them: executable
            target = out / "autograder" / name
            os.chmod(target, os.stat(target).st_mode | 0o111)
    students, questions = len(assignment.students), len(assignment.questions())
    _out(f"wrote {len(files)} files to {args.out}: {students} sheet{'s' if students != 1 else ''} of "
         f"{questions} question{'s' if questions != 1 else ''} ({', '.join(formats)}), key.csv with every key checked, "
         "answers.csv for grade --assignment" + (", and Gradescope's autograder (autograder/)"
                                                  if args.autograder else ""))
    return 0
