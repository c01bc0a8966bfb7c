"""A class's answers file: rows of ``student, claim, quantity, answer`` read exactly as the file
says, CSV or JSON Lines, each malformed row costing only itself; the file itself read with a cap,
and only when it is a regular file. :mod:`controlproofs.grading` judges what is read here.
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

from .errors import InputError

COLUMNS = ("student", "claim", "quantity", "answer")
#: The claim column of an assignment's design question in an answers file (a claim id has a ``/``).
DESIGN = "design"
#: Bounds on an answers file: a class, not a denial of service.
MAX_BYTES = 50_000_000
MAX_ROWS = 200_000
MAX_FIELD = 2_000


def format_of(path: Path, what: str) -> str:
    suffix = path.suffix.lower()
    if suffix == ".csv":
        return "csv"
    if suffix in (".jsonl", ".ndjson", ".json"):
        return "jsonl"
    raise InputError(f"{what} {str(path)!r}: give a .csv or a .jsonl (JSON Lines) file")


def read_answers(path, student: str | None = None) -> list:
    """The rows of an answers file, each ``{"row", "student", "claim", "quantity", "answer"}``
    (``row`` counts from 1), or with ``"error"`` for a row that is not well formed (it costs only
    its row: a field too long, a number too large to read, brackets nested too deeply, more or
    fewer fields than the header). With ``student``, every row is that student's, whatever its
    student column holds (Gradescope's autograder: the submitter is known).

    Raises
    ------
    InputError
        When the file is not a regular file (a pipe, a device), cannot be read, holds more than
        :data:`MAX_BYTES` bytes or :data:`MAX_ROWS` rows, is not UTF-8, or (CSV) its header lacks
        a column or names one twice, or a quoted field is never closed.
    """
    path = Path(path)
    fmt = format_of(path, "ANSWERS")
    try:
        text = _read_capped(path).decode("utf-8-sig")
    except UnicodeDecodeError as err:
        raise InputError(f"ANSWERS {str(path)!r}: not UTF-8 text (at byte {err.start})") from None
    rows = _read_csv(text, path, student) if fmt == "csv" else _read_jsonl(text, student)
    if len(rows) > MAX_ROWS:
        raise InputError(f"ANSWERS {str(path)!r}: {len(rows)} rows; at most {MAX_ROWS} are graded at once")
    return rows


def read_answer_files(paths) -> list:
    """The rows of several answers files, in order (one student's file each, say): as
    :func:`read_answers` reads each, every row with its ``"file"`` when there is more than one,
    so that a message says ``ada.csv row 2``.

    Raises
    ------
    InputError
        As :func:`read_answers`, for the first file that cannot be read; when a file is given
        twice, or the files hold more than :data:`MAX_ROWS` rows together.
    """
    import os

    paths = [Path(p) for p in paths]
    seen = {}
    for p in paths:
        key = os.path.realpath(p)
        if key in seen:
            also = f" (also as {str(seen[key])!r})" if str(seen[key]) != str(p) else ""
            raise InputError(f"ANSWERS {str(p)!r}: given twice{also}")
        seen[key] = p
    if len(paths) == 1:
        return read_answers(paths[0])
    rows = []
    for p in paths:
        for row in read_answers(p):
            row = {**row, "file": str(p)}
            if "error" in row:
                row["error"] = f"{p} {row['error']}"
            rows.append(row)
        if len(rows) > MAX_ROWS:
            raise InputError(f"ANSWERS: the files hold more than {MAX_ROWS} rows; at most {MAX_ROWS} are graded at once")
    return rows


def _read_capped(path: Path) -> bytes:
    """The bytes of a regular file, read with a cap: never a pipe or a device, whatever a stat
    of its name reports (``/dev/zero`` behind a link, a FIFO that would block)."""
    import os
    import stat

    shown = repr(str(path))
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except OSError as err:
        raise InputError(f"ANSWERS {shown}: cannot be read ({err.strerror or err})") from None
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            kind = ("a folder" if stat.S_ISDIR(mode) else "a pipe" if stat.S_ISFIFO(mode) else
                    "a device" if stat.S_ISCHR(mode) or stat.S_ISBLK(mode) else "a socket" if stat.S_ISSOCK(mode)
                    else "not a file")
            raise InputError(f"ANSWERS {shown}: is {kind}, not a regular file; give a .csv or .jsonl file")
        chunks, total = [], 0
        while True:
            try:
                chunk = os.read(fd, 1 << 20)
            except OSError as err:
                raise InputError(f"ANSWERS {shown}: cannot be read ({err.strerror or err})") from None
            if not chunk:
                return b"".join(chunks)
            total += len(chunk)
            if total > MAX_BYTES:
                raise InputError(f"ANSWERS {shown}: more than {MAX_BYTES} bytes; at most {MAX_BYTES} are read")
            chunks.append(chunk)
    finally:
        os.close(fd)


def _invalid(number: int, message: str, fields: dict | None = None) -> dict:
    fields = fields or {}
    return {"row": number, **{c: str(fields.get(c) or "")[:80] for c in COLUMNS}, "error": f"row {number}: {message}"}


def _row(number: int, fields: dict, student: str | None = None) -> dict:
    if student is not None:
        fields = {**fields, "student": student}
    missing = [c for c in COLUMNS if not isinstance(fields.get(c), str) or not fields.get(c).strip()]
    if missing:
        return _invalid(number, f"no {', '.join(missing)}", fields)
    long = [c for c in COLUMNS if len(fields[c]) > MAX_FIELD]
    if long:
        return _invalid(number, f"{long[0]} longer than {MAX_FIELD} characters", fields)
    return {"row": number, **{c: fields[c].strip() for c in COLUMNS}}


def csv_header(reader, where: str, required: tuple, allowed: tuple | None = None) -> list:
    """The header of a CSV file, each column named once, the ``required`` ones present and (when
    ``allowed`` is given) no other; else an error naming ``where``."""
    try:
        header = next(reader, None)
    except csv.Error as err:
        raise InputError(f"{where}: the header is not valid CSV ({err})") from None
    columns = ", ".join(allowed or required)
    if not header:
        raise InputError(f"{where}: empty; the header must name the columns {columns}")
    header = [h.strip() for h in header]
    twice = sorted({h for h in header if header.count(h) > 1 and h})
    if twice:
        raise InputError(f"{where}: the header names the column {twice[0]!r} twice; each column once")
    unknown = [h for h in header if allowed is not None and h not in allowed]
    if unknown:
        raise InputError(f"{where}: unknown column {unknown[0]!r} (columns: {columns})")
    missing = [c for c in required if c not in header]
    if missing:
        raise InputError(f"{where}: the header lacks {', '.join(missing)} (columns: {columns})")
    return header


def _read_csv(text: str, path: Path, student: str | None = None) -> list:
    shown = repr(str(path))
    limit = csv.field_size_limit()
    csv.field_size_limit(max(limit, MAX_BYTES))  # a long field costs its row, not the file
    try:
        reader = csv.reader(io.StringIO(text, newline=""), strict=True)
        required = COLUMNS if student is None else tuple(c for c in COLUMNS if c != "student")
        header = csv_header(reader, f"ANSWERS {shown}", required)
        rows, number = [], 0
        while True:
            start = reader.line_num + 1
            try:
                values = next(reader)
            except StopIteration:
                return rows
            except csv.Error as err:
                number += 1
                if "unexpected end of data" in str(err):
                    raise InputError(f"ANSWERS {shown}: line {start}: a quoted field opened there is never closed "
                                     "(it would take in the rest of the file)") from None
                rows.append(_invalid(number, f"line {start} is not valid CSV ({err})"))
                continue
            if not values or values == [""]:
                continue  # a blank line
            number += 1
            if len(values) != len(header):
                rows.append(_invalid(number, f"line {start} has {len(values)} fields where the header has "
                                     f"{len(header)} (a comma inside an answer must be quoted: \"Min(k_p, k_i) > 0\")",
                                     dict(zip(header, values))))
                continue
            rows.append(_row(number, dict(zip(header, values)), student))
    finally:
        csv.field_size_limit(limit)


#: The longest line of JSON Lines that is parsed (a row, not a file).
MAX_LINE = 100_000


def _read_jsonl(text: str, student: str | None = None) -> list:
    """Rows of JSON Lines: lines split at ``\n`` alone (U+2028 and U+0085 are legal inside a
    JSON string), each parsed on its own."""
    rows = []
    lines = (line.rstrip("\r") for line in text.split("\n"))
    for i, line in enumerate((line for line in lines if line.strip()), 1):
        if len(line) > MAX_LINE:
            rows.append(_invalid(i, f"longer than {MAX_LINE} characters"))
            continue
        try:
            fields = json.loads(line, object_pairs_hook=_no_duplicates)
        except _Duplicate as err:
            rows.append(_invalid(i, f"names the key {err.args[0]!r} twice; each key once"))
            continue
        except RecursionError:
            rows.append(_invalid(i, "not a JSON object (nested too deeply)"))
            continue
        except ValueError as err:  # a syntax error, or an integer too long to read (no .msg)
            rows.append(_invalid(i, f"not a JSON object ({getattr(err, 'msg', None) or err})"))
            continue
        if not isinstance(fields, dict):
            rows.append(_invalid(i, "not a JSON object"))
            continue
        try:
            rows.append(_row(i, {c: _json_text(fields.get(c)) for c in COLUMNS}, student))
        except ValueError as err:  # a number too long to write as text
            rows.append(_invalid(i, f"a value cannot be read as text ({err})"))
    return rows


class _Duplicate(ValueError):
    """A JSON object that names a key twice (the last would win, silently)."""


def _no_duplicates(pairs):
    keys = [k for k, _ in pairs]
    twice = next((k for k in keys if keys.count(k) > 1), None)
    if twice is not None:
        raise _Duplicate(twice)
    return dict(pairs)


def _json_text(value):
    if isinstance(value, str):
        return value
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return str(value)
    return None
