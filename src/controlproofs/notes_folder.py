"""The notes folder: what a build owns, replacing it without losing anything, comparing it.

A build owns exactly the files its manifest (``manifest.json``, written by controlproofs, with
``"generator": "controlproofs notes"``) lists, the manifest itself and the PDF. A folder is
replaced only when it is new, empty, or such notes; any other file in it is the user's and is
carried into the new notes untouched (a ``CNAME`` or ``.nojekyll`` beside published notes).
A folder with files and no manifest of ours is refused, as are ``/``, the home folder, the
current folder and the folders that hold it.

The new notes are written into a hidden folder beside the target and swapped in: atomically
where the system can exchange two folders (``renameat2``), else by two renames whose
interruption the same build undoes, and the next one repairs (:func:`recover`). A replaced
folder, and every replaced file, keeps its mode; new ones follow the umask.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from pathlib import Path, PurePosixPath

from .errors import InputError
from .files import mode_of, new_file_mode, new_folder_mode, output_folder

MANIFEST = "manifest.json"
GENERATOR = "controlproofs notes"
#: Files a build may write that its manifest does not list with a digest (the PDF depends on the
#: TeX installation, so it is not compared).
UNLISTED = ("notes.pdf",)
#: The file that marks a folder being written by a build (and so safe to remove if left behind).
PARTIAL_MARK = ".controlproofs-partial"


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


def owned(folder: Path) -> set:
    """The relative paths in ``folder`` that its build wrote (its manifest, what it lists, the PDF)."""
    manifest = read_manifest(folder)
    return set() if manifest is None else set(manifest["files"]) | {MANIFEST, *UNLISTED}


def _walk(folder: Path):
    """Every file, link and empty folder under ``folder`` (relative, POSIX), without following links."""
    for root, dirs, names in os.walk(folder, followlinks=False):
        here = Path(root)
        if here != folder and not dirs and not names:
            yield here.relative_to(folder).as_posix()
        for name in names + [d for d in dirs if (here / d).is_symlink()]:
            yield (here / name).relative_to(folder).as_posix()


def user_files(folder: Path) -> list:
    """The files of ``folder`` that no build wrote: kept when the notes are replaced."""
    if not folder.is_dir():
        return []
    mine = owned(folder)
    return sorted(p for p in _walk(folder) if p not in mine)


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


def recover(out: Path) -> None:
    """Repair what an interrupted swap left beside ``out``: the previous notes moved back when
    ``out`` is missing, and the hidden folders of a build (marked, or holding only notes of ours)
    removed otherwise."""
    parent = out.parent
    if not parent.is_dir():
        return
    try:
        siblings = sorted(parent.iterdir())
    except OSError:
        return
    for hidden in siblings:
        if not hidden.is_dir() or hidden.is_symlink():
            continue
        if hidden.name.startswith(f".{out.name}.old-"):
            kept = hidden / "notes"
            mine = kept.is_dir() and read_manifest(kept) is not None and set(os.listdir(hidden)) == {"notes"}
            if not mine:
                continue
            if not out.exists():
                os.replace(kept, out)
            shutil.rmtree(hidden, ignore_errors=True)
        elif hidden.name.startswith(f".{out.name}.partial-") and (
                (hidden / PARTIAL_MARK).is_file() or read_manifest(hidden) is not None):
            shutil.rmtree(hidden, ignore_errors=True)


def validate_out(out, check: bool = False) -> Path:
    """The folder the notes go to, checked before any work: writable, not a place no build may
    replace, and new, empty or notes built before (for ``check``, notes built before).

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
    path = Path(os.path.abspath(path))
    recover(path)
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


def _carry(user: list, old: Path, new: Path, written: set) -> None:
    """The user's files of ``old`` into ``new``, as hard links (the originals stay until the swap)."""
    for rel in user:
        if rel in written:
            raise InputError(f"--out {str(old)!r}: the new notes would replace your file {rel!r}, which no build "
                             "wrote; move it away first")
        source, target = old / rel, new / rel
        target.parent.mkdir(parents=True, exist_ok=True)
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
    out = Path(os.path.abspath(out))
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
            written.add(rel)
            target = partial / rel
            for folder in reversed(target.relative_to(partial).parents[:-1]):
                made = partial / folder
                if not made.is_dir():
                    made.mkdir()
                    os.chmod(made, mode_of(out / folder, new_folder_mode()))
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
    os.replace(out, old / "notes")
    try:
        os.replace(partial, out)
    except BaseException:  # interrupted between the two renames: the old notes go back
        if not out.exists():
            os.replace(old / "notes", out)
        raise
    shutil.rmtree(old, ignore_errors=True)


def differences(files: dict, out: Path) -> list:
    """``(status, path)`` for every file of the notes that differs between ``files`` and the
    folder ``out``: ``changed``, ``missing`` (in the folder) or ``extra`` (written by the
    folder's build, no longer by this one). The user's own files and the PDF are not compared."""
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
        elif target.read_bytes() != files[rel]:
            out_list.append(("changed", rel))
    return out_list
