"""``controlproofs notes``: the lecture notes built, or checked against a fresh build."""

from __future__ import annotations

from ..errors import InputError
from .common import _err, _out, _Progress


def _cmd_notes(args) -> int:
    from ..draws import validate_run
    from ..notes import FORMATS, NotesError, collect, compile_pdf, parse_formats, render, tex_engine
    from ..notes_folder import differences, validate_out, write
    from ..executor import default_jobs

    if args.jobs is not None and not 1 <= args.jobs <= 64:
        raise InputError(f"--jobs {args.jobs}: must be from 1 to 64")
    validate_run(args.seed, args.draws)
    formats = parse_formats(args.format)
    if args.check and args.format is None:
        formats = tuple(f for f in FORMATS if f != "pdf")  # the PDF depends on the TeX installation
    out = validate_out(args.out, check=args.check, report=lambda sentence: _err(f"controlproofs: notice: {sentence}"))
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
    failed = [c["id"] for t in data["topics"] for c in t["claims"] if not c["passed"] and not c.get("symbolic_only")]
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
