"""Writing files: atomically (an interrupted or concurrent writer never leaves half a file) and
into folders checked before any work is done."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from .errors import InputError


def write_atomic(path, data) -> Path:
    """Write ``data`` (bytes or text, UTF-8) to ``path``: into a uniquely named file beside it,
    then renamed into place. The folder is made if needed."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    body = data.encode("utf-8") if isinstance(data, str) else data
    with tempfile.NamedTemporaryFile(dir=path.parent, prefix=f".{path.name}.", suffix=".partial", delete=False) as f:
        try:
            f.write(body)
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


def output_folder(out, what: str = "--out") -> Path:
    """``out`` as a folder that can be written (it may not exist yet), checked before any work.

    Raises
    ------
    InputError
        When ``out`` is empty, has a name over 255 bytes, is a file, or lies where nothing can be
        written.
    """
    text = str(out)
    if not text.strip():
        raise InputError(f"{what} '': give a folder to write to")
    path = Path(out)
    if any(len(part.encode()) > 255 for part in path.parts):
        raise InputError(f"{what} {text!r}: a name in the path is longer than 255 bytes")
    if path.exists() and not path.is_dir():
        raise InputError(f"{what} {text!r}: is a file, not a folder")
    probe = path.resolve()
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir() or not os.access(probe, os.W_OK | os.X_OK):
        raise InputError(f"{what} {text!r}: {str(probe)!r} cannot be written")
    return path
