"""The notes folder: what a build owns, replacing it without losing anything, comparing it.

A build owns exactly the files its manifest (``manifest.json``, written by controlproofs, with
``"generator": "controlproofs notes"``) lists, the manifest itself, and the PDF when the
manifest says the build wrote it. A folder is replaced only when it is new, empty, or such
notes; any other file in it is the user's and is carried into the new notes untouched (a
``CNAME`` or ``.nojekyll`` beside published notes, a ``notes.pdf`` of their own beside an
HTML build), with its mode and the modes of the folders that hold it. A folder with files and
no manifest of ours is refused, as are ``/``, the home folder, the current folder and the
folders that hold it. A ``--out`` that is a symbolic link is followed: the notes are built in
its target, and the link stays.

The new notes are written into a hidden folder beside the target and swapped in: atomically
where the system can exchange two folders (``renameat2``), else by two renames whose
interruption the same build undoes, and the next one repairs (:func:`recover`). Recovery
touches only the hidden folders this program made, each marked by a file inside it; a user's
own ``.notes.old-backup`` is never one of them. A replaced folder, and every replaced file,
keeps its mode; new ones follow the umask.
"""

from __future__ import annotations

import json
import math
import os
import re
import shutil
import tempfile
import zlib
from pathlib import Path, PurePosixPath

from .errors import InputError
from .files import mode_of, new_file_mode, new_folder_mode, output_folder, probe_folder

MANIFEST = "manifest.json"
GENERATOR = "controlproofs notes"
#: Files a build may write that its manifest does not list with a digest (the PDF depends on the
#: TeX installation, so it is not compared); the manifest's ``"unlisted"`` names those it wrote.
UNLISTED = ("notes.pdf",)
#: The file that marks a folder being written by a build (and so safe to remove if left behind).
PARTIAL_MARK = ".controlproofs-partial"
#: The file that marks the hidden folder the previous notes are moved into during a swap.
OLD_MARK = ".controlproofs-old"
#: The subfolders a build writes into; each must be a real folder of the notes, not a link.
FOLDERS = ("figures", "notebooks")


def _relative(path: str) -> bool:
    parts = PurePosixPath(path).parts
    return bool(parts) and not PurePosixPath(path).is_absolute() and ".." not in parts and "\\" not in path


def read_manifest(folder: Path) -> dict | None:
    """The manifest of notes built by controlproofs in ``folder``, or None when it holds none."""
    path = Path(folder) / MANIFEST
    try:
        if not path.is_file() or path.stat().st_size > 10_000_000:
            return None
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict) or data.get("generator") != GENERATOR:
        return None
    files = data.get("files")
    if not isinstance(files, dict) or not all(isinstance(k, str) and _relative(k) for k in files):
        return None
    return data


def _unlisted(manifest: dict) -> set:
    """The files outside the digests that the manifest's build wrote. A manifest from before
    ``"unlisted"`` was recorded owns the PDF, as those builds did."""
    named = manifest.get("unlisted", list(UNLISTED))
    return {name for name in named if name in UNLISTED} if isinstance(named, list) else set()


def owned(folder: Path) -> set:
    """The relative paths in ``folder`` that its build wrote (its manifest, what it lists, and
    the PDF when it says it wrote one)."""
    manifest = read_manifest(folder)
    return set() if manifest is None else set(manifest["files"]) | {MANIFEST} | _unlisted(manifest)


def with_unlisted(manifest_body: bytes, names) -> bytes:
    """The manifest ``manifest_body`` recording that the build also wrote ``names`` (the PDF)."""
    manifest = json.loads(manifest_body)
    manifest["unlisted"] = sorted(names)
    return (json.dumps(manifest, indent=1, sort_keys=True) + "\n").encode("utf-8")


def _walk(folder: Path):
    """Every file, link and empty folder under ``folder`` (relative, POSIX), without following links."""
    for root, dirs, names in os.walk(folder, followlinks=False):
        here = Path(root)
        if here != folder and not dirs and not names:
            yield here.relative_to(folder).as_posix()
        for name in names + [d for d in dirs if (here / d).is_symlink()]:
            yield (here / name).relative_to(folder).as_posix()


def user_files(folder: Path) -> list:
    """The files of ``folder`` that no build wrote (a link where the build wrote a file is the
    user's): kept when the notes are replaced."""
    if not folder.is_dir():
        return []
    mine = owned(folder)
    return sorted(p for p in _walk(folder) if p not in mine or (folder / p).is_symlink())


def _dangerous(path: Path) -> str | None:
    resolved = path.resolve()
    if resolved == Path(resolved.anchor):
        return "the root of the file system"
    try:
        if resolved == Path.home().resolve():
            return "your home folder"
    except RuntimeError:
        pass
    cwd = Path.cwd().resolve()
    if resolved == cwd:
        return "the current folder"
    if resolved in cwd.parents:
        return "a folder that holds the current folder"
    return None


def recover(out: Path) -> list:
    """Repair what an interrupted swap left beside ``out``, touching only the hidden folders this
    program made (each holds :data:`OLD_MARK` or :data:`PARTIAL_MARK`): the previous notes moved
    back when ``out`` is missing, and the rest of a build removed. What was done, one sentence
    each (empty when nothing was left behind)."""
    parent = out.parent
    done = []
    if not parent.is_dir():
        return done
    try:
        siblings = sorted(parent.iterdir())
    except OSError:
        return done
    for hidden in siblings:
        if not hidden.is_dir() or hidden.is_symlink():
            continue
        if hidden.name.startswith(f".{out.name}.old-"):
            kept = hidden / "notes"
            mine = ((hidden / OLD_MARK).is_file() and set(os.listdir(hidden)) <= {"notes", OLD_MARK}
                    and (not kept.exists() or (kept.is_dir() and read_manifest(kept) is not None)))
            if not mine:
                continue
            if kept.is_dir() and not out.exists():
                os.replace(kept, out)
                done.append(f"put back the previous notes {out.name}/ that an interrupted build had left in {hidden.name}/")
            else:
                done.append(f"removed {hidden.name}/, the previous notes an interrupted build left behind")
            shutil.rmtree(hidden, ignore_errors=True)
        elif hidden.name.startswith(f".{out.name}.partial-") and (hidden / PARTIAL_MARK).is_file():
            shutil.rmtree(hidden, ignore_errors=True)
            done.append(f"removed {hidden.name}/, the half-written notes of an interrupted build")
    return done


def _folders_of_the_notes(path: Path, text: str) -> None:
    """Refuse a notes folder whose subfolders the build writes into are links or files."""
    for name in FOLDERS:
        sub = path / name
        if sub.is_symlink():
            raise InputError(f"--out {text!r}: {name}/ is a symbolic link, and a build writes its own {name}/ there; "
                             f"remove the link, or give another folder")
        if sub.exists() and not sub.is_dir():
            raise InputError(f"--out {text!r}: {name} is a file, and a build writes its own {name}/ there; "
                             "move it away, or give another folder")


def validate_out(out, check: bool = False, report=None) -> Path:
    """The folder the notes go to, checked before any work: writable, and so is the folder
    beside which it is swapped in; not a place no build may replace; new, empty or notes built
    before (for ``check``, notes built before), whose subfolders are real folders. A symbolic
    link is followed to its target. What :func:`recover` repaired is passed to ``report``, one
    sentence at a time.

    Raises
    ------
    InputError
        Naming what is wrong with ``out``.
    """
    text = str(out)
    path = output_folder(out)
    danger = _dangerous(path) if text.strip() else None
    if danger:
        raise InputError(f"--out {text!r}: is {danger}; give a folder of its own for the notes (docs/notes)")
    path = Path(os.path.realpath(path))
    if not check:
        probe_folder(path.parent, "--out", text)  # the new notes are made beside it, then swapped in
    for sentence in recover(path):
        if report is not None:
            report(sentence)
    exists = path.is_dir()
    ours = exists and read_manifest(path) is not None
    if check:
        if not ours:
            what = "does not exist" if not exists else "holds no notes built by controlproofs (no manifest.json of ours)"
            raise InputError(f"--out {text!r}: {what}; build the notes with 'controlproofs notes --out {text}' first")
        return path
    if exists and not ours:
        try:
            empty = not any(path.iterdir())
        except OSError as err:
            raise InputError(f"--out {text!r}: cannot be read ({err.strerror or err})") from None
        if not empty:
            raise InputError(f"--out {text!r}: holds files but no manifest.json written by controlproofs, so it is not "
                             "a notes folder; give a new or empty folder (a build replaces the notes it wrote)")
    if exists:
        _folders_of_the_notes(path, text)
    return path


def _exchange(a: Path, b: Path) -> bool:
    """Swap two folders atomically (Linux ``renameat2(RENAME_EXCHANGE)``); False where it cannot."""
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    AT_FDCWD, RENAME_EXCHANGE = -100, 2
    return renameat2(AT_FDCWD, os.fsencode(a), AT_FDCWD, os.fsencode(b), RENAME_EXCHANGE) == 0


def _folders_to(rel: str, old: Path, new: Path) -> None:
    """Make the folders of ``new`` that hold ``rel``, each with the mode of the folder of ``old``
    it stands for (a new one follows the umask)."""
    for folder in reversed(PurePosixPath(rel).parents[:-1]):
        made = new / folder
        if not made.is_dir():
            made.mkdir()
            os.chmod(made, mode_of(old / folder, new_folder_mode()))


def _carry(user: list, old: Path, new: Path, written: set) -> None:
    """The user's files of ``old`` into ``new``, as hard links (the originals stay until the swap)."""
    for rel in user:
        if rel in written or any(str(parent) in written for parent in PurePosixPath(rel).parents):
            raise InputError(f"--out {str(old)!r}: the new notes would replace your file {rel!r}, which no build "
                             "wrote; move it away first")
        source, target = old / rel, new / rel
        _folders_to(rel, old, new)
        if source.is_dir() and not source.is_symlink():
            target.mkdir(exist_ok=True)
            os.chmod(target, mode_of(source, new_folder_mode()))
            continue
        try:
            os.link(source, target, follow_symlinks=False)
        except OSError:
            if source.is_symlink():
                os.symlink(os.readlink(source), target)
            else:
                shutil.copy2(source, target)


def write(files: dict, out: Path, pdf: bytes | None = None) -> None:
    """Write ``files`` (``{relative path: bytes}``, with the manifest) as the folder ``out``,
    keeping the user's files in it; see the module's description."""
    out = Path(os.path.realpath(out))
    recover(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    user = user_files(out) if out.is_dir() else []
    if out.is_dir() and read_manifest(out) is None and any(out.iterdir()):
        raise InputError(f"--out {str(out)!r}: holds files but no manifest.json written by controlproofs")
    partial = Path(tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}.partial-"))
    try:
        (partial / PARTIAL_MARK).write_bytes(b"")
        os.chmod(partial, mode_of(out, new_folder_mode()))
        written = set()
        for rel, body in list(files.items()) + ([(UNLISTED[0], pdf)] if pdf is not None else []):
            if rel == MANIFEST:  # it says whether this build wrote the PDF
                body = with_unlisted(body, [UNLISTED[0]] if pdf is not None else [])
            written.add(rel)
            target = partial / rel
            _folders_to(rel, out, partial)
            target.write_bytes(body)
            os.chmod(target, mode_of(out / rel, new_file_mode()))
        _carry(user, out, partial, written)
        (partial / PARTIAL_MARK).unlink()
        _swap(partial, out)
    finally:
        if partial.exists():
            shutil.rmtree(partial, ignore_errors=True)


def _swap(partial: Path, out: Path) -> None:
    """Put ``partial`` in the place of ``out``; the old notes go, never the user's files (they
    were carried into ``partial``)."""
    if not out.exists():
        os.replace(partial, out)
        return
    if _exchange(partial, out):
        shutil.rmtree(partial, ignore_errors=True)  # the old notes, now at the partial's name
        return
    old = Path(tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}.old-"))
    (old / OLD_MARK).write_bytes(b"")
    os.replace(out, old / "notes")
    try:
        os.replace(partial, out)
    except BaseException:  # interrupted between the two renames: the old notes go back
        if not out.exists():
            os.replace(old / "notes", out)
        raise
    shutil.rmtree(old, ignore_errors=True)


#: How far a number in a figure (a coordinate, in points) may move and the figure still be the same:
#: far below what can be seen (a point is 1/72 inch), far above another machine's rounding.
FIGURE_ABS_TOL = 0.02
FIGURE_REL_TOL = 1e-6
_NUMBER = re.compile(rb"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
_SVG_ID = re.compile(rb'(?<=id=")[^"]+|(?<=href="#)[^"]+|(?<=url\(#)[^)]+')
_PDF_STREAM = re.compile(rb"stream\r?\n(.*?)\r?\nendstream", re.S)
_PDF_LAYOUT = re.compile(rb"/Length \d+|xref\s.*?trailer|startxref\s+\d+", re.S)
_PDF_LENGTH_REF = re.compile(rb"/Length (\d+) 0 R\b")


def _figure_tokens(data: bytes, kind: str) -> tuple:
    """A figure file as ``(text, numbers)``: the bytes with every number taken out, and the
    numbers. A PDF's streams are inflated first and its byte counts dropped (offsets, and the
    lengths of streams, written in place or, as matplotlib writes them, as objects of their own), an
    SVG's ids (which matplotlib derives from hashes of the content) renamed in the order they appear."""
    if kind == ".pdf":
        def inflate(m):
            try:
                return b"stream\n" + zlib.decompress(m.group(1)) + b"\nendstream"
            except zlib.error:
                return m.group(0)
        for ref in set(_PDF_LENGTH_REF.findall(data)):
            data = re.sub(rb"(?<![0-9])" + ref + rb" 0 obj\s*\d+\s*endobj", b"", data)
        data = _PDF_LAYOUT.sub(b"", _PDF_STREAM.sub(inflate, data))
    else:
        names = {}
        data = _SVG_ID.sub(lambda m: names.setdefault(m.group(), b"id%d" % len(names)), data)
    numbers = [float(m.group()) for m in _NUMBER.finditer(data)]
    return _NUMBER.sub(b"#", data), numbers


def same_figure(a: bytes, b: bytes, kind: str) -> bool:
    """Whether two renderings of a figure (``.svg`` or ``.pdf``) draw the same thing: the same
    text, and every number within :data:`FIGURE_ABS_TOL` (points) or :data:`FIGURE_REL_TOL` of
    the other. The last digits of a coordinate that another BLAS computes differently do not
    decide; a curve that moves does.

    >>> same_figure(b'<path d="M 1.000001 2"/>', b'<path d="M 1.000002 2"/>', ".svg")
    True
    >>> same_figure(b'<path d="M 1 2"/>', b'<path d="M 1.5 2"/>', ".svg")
    False
    """
    if a == b:
        return True
    (text_a, num_a), (text_b, num_b) = _figure_tokens(a, kind), _figure_tokens(b, kind)
    return text_a == text_b and len(num_a) == len(num_b) and all(
        math.isclose(x, y, rel_tol=FIGURE_REL_TOL, abs_tol=FIGURE_ABS_TOL) for x, y in zip(num_a, num_b))


def _comparable_manifest(body: bytes) -> dict | None:
    """A manifest as a check compares it: without the versions it was built with, and without
    the digests of the figures (which are compared themselves, with a tolerance)."""
    try:
        manifest = json.loads(body)
    except ValueError:
        return None
    if not isinstance(manifest, dict):
        return None
    manifest.pop("built_with", None)
    manifest.pop("unlisted", None)  # whether TeX was there to build the PDF
    files = manifest.get("files")
    if isinstance(files, dict):
        manifest["files"] = {path: None if path.endswith((".svg", ".pdf")) else digest for path, digest in files.items()}
    return manifest


def same_file(rel: str, a: bytes, b: bytes) -> bool:
    """Whether a file of a fresh build (``a``) and the one in the folder (``b``) are the same
    notes: byte for byte, but a figure within :func:`same_figure`'s tolerance and the manifest
    without what depends on the machine."""
    if a == b:
        return True
    suffix = PurePosixPath(rel).suffix
    if rel == MANIFEST:
        mine = _comparable_manifest(a)
        return mine is not None and mine == _comparable_manifest(b)
    if rel.startswith("figures/") and suffix in (".svg", ".pdf"):
        return same_figure(a, b, suffix)
    return False


def differences(files: dict, out: Path) -> list:
    """``(status, path)`` for every file of the notes that differs between ``files`` and the
    folder ``out``: ``changed``, ``missing`` (in the folder) or ``extra`` (written by the
    folder's build, no longer by this one). The user's own files and the PDF are not compared;
    figures are compared within a tolerance (:func:`same_file`)."""
    listed = owned(out) - {*UNLISTED}
    out_list = []
    for rel in sorted(set(files) | listed):
        if rel in UNLISTED:
            continue
        target = out / rel
        present = target.is_file() and not target.is_symlink()
        if rel not in files:
            if present:
                out_list.append(("extra", rel))
        elif not present:
            out_list.append(("missing", rel))
        elif not same_file(rel, files[rel], target.read_bytes()):
            out_list.append(("changed", rel))
    return out_list
