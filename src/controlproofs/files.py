"""Writing files: atomically (an interrupted or concurrent writer never leaves half a file), with
the modes a user expects, into places checked before any work is done.

A new file follows the umask (``0666 & ~umask``, as ``open`` would make it); a file that is
replaced keeps its mode. Whether a place can be written is found by writing there (a probe
file, removed at once), not from permission bits, which say nothing of a read-only mount.
"""

from __future__ import annotations

import os
import stat
import tempfile
from pathlib import Path

from .errors import InputError

_UMASK: list = []


def umask() -> int:
    """The process's umask (read once: reading it means setting it)."""
    if not _UMASK:
        current = os.umask(0o022)
        os.umask(current)
        _UMASK.append(current)
    return _UMASK[0]


def new_file_mode() -> int:
    return 0o666 & ~umask()


def new_folder_mode() -> int:
    return 0o777 & ~umask()


def mode_of(path: Path, default: int) -> int:
    """The permission bits of ``path`` if it exists, else ``default``."""
    try:
        return stat.S_IMODE(os.stat(path).st_mode)
    except OSError:
        return default


def write_atomic(path, data) -> Path:
    """Write ``data`` (bytes or text, UTF-8) to ``path``: into a uniquely named file beside it,
    then renamed into place. The folder is made if needed. A replaced file keeps its mode; a
    new one follows the umask."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    body = data.encode("utf-8") if isinstance(data, str) else data
    mode = mode_of(path, new_file_mode())
    with tempfile.NamedTemporaryFile(dir=path.parent, prefix=f".{path.name}.", suffix=".partial", delete=False) as f:
        try:
            f.write(body)
            os.fchmod(f.fileno(), mode)
        except BaseException:
            f.close()
            os.unlink(f.name)
            raise
    try:
        os.replace(f.name, path)
    except BaseException:
        os.unlink(f.name)
        raise
    return path


def _nearest_existing(path: Path) -> Path:
    probe = path
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    return probe


def probe_folder(folder: Path, what: str, text: str) -> Path:
    """Raise :class:`InputError` unless a file can be made in ``folder`` (or, when it does not
    exist yet, in its nearest existing ancestor, where it would be made); that ancestor."""
    probe = _nearest_existing(Path(os.path.abspath(folder)))
    if not probe.is_dir():
        raise InputError(f"{what} {text!r}: {str(probe)!r} is a file, not a folder")
    try:
        fd, name = tempfile.mkstemp(dir=probe, prefix=".controlproofs-probe-")
        os.close(fd)
        os.unlink(name)
    except OSError as err:
        raise InputError(f"{what} {text!r}: {str(probe)!r} cannot be written ({err.strerror or err})") from None
    return probe


def _check_name(path: Path, what: str, text: str) -> None:
    if any(len(part.encode()) > 255 for part in path.parts):
        raise InputError(f"{what} {text!r}: a name in the path is longer than 255 bytes")


def output_file(out, what: str = "--out") -> Path:
    """``out`` as a file that can be written (made or replaced), checked before any work.

    Raises
    ------
    InputError
        When ``out`` is empty, a folder or not a regular file, or its folder cannot be written
        (read-only, or a file where a folder is needed).
    """
    text = str(out) if out is not None else ""
    if not text.strip():
        raise InputError(f"{what} {text!r}: give a file name")
    path = Path(out)
    _check_name(path, what, text)
    if path.is_dir():
        raise InputError(f"{what} {text!r}: is a folder; give a file name")
    if path.exists() and not path.is_file():
        raise InputError(f"{what} {text!r}: is not a regular file (a device or a pipe)")
    probe_folder(path.parent, what, text)
    return path


def output_folder(out, what: str = "--out") -> Path:
    """``out`` as a folder that can be written (it may not exist yet), checked before any work.

    Raises
    ------
    InputError
        When ``out`` is empty, has a name over 255 bytes, is a file, or lies where nothing can be
        written.
    """
    text = str(out) if out is not None else ""
    if not text.strip():
        raise InputError(f"{what} '': give a folder to write to")
    path = Path(out)
    _check_name(path, what, text)
    if path.exists() and not path.is_dir():
        raise InputError(f"{what} {text!r}: is a file, not a folder")
    probe_folder(path if path.is_dir() else path.parent, what, text)
    return path
