"""A rubric: per quantity, its weight (partial credit), how decimals are judged and what a student is
shown (a :class:`~controlproofs.policy.Policy`); every mistake in the file is an error naming its row,
found before any answer is judged.
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

from .classfile import _Duplicate, _no_duplicates, _read_capped, csv_header, format_of
from .errors import InputError


class Rubric:
    """Per ``(claim, quantity)``: its weight (partial credit; 1 by default), how a decimal answer
    is judged (at its figures, ``exact``, or within ``rtol``) and the feedback :class:`Policy` a
    student gets, with the run's defaults for the rest."""

    def __init__(self, rows: dict | None = None, exact: bool = False, rtol: float | None = None, policy=None):
        from .policy import Policy

        self.rows, self.exact, self.rtol = dict(rows or {}), exact, rtol
        self.default_policy = policy or Policy()

    def weight(self, cid: str, quantity: str) -> float:
        return self.rows.get((cid, quantity), {}).get("weight", 1.0)

    def tolerance(self, cid: str, quantity: str) -> tuple:
        row = self.rows.get((cid, quantity), {})
        return row.get("exact", self.exact), row.get("rtol", self.rtol)

    def policy(self, cid: str, quantity: str):
        from dataclasses import replace

        row = self.rows.get((cid, quantity), {})
        changes = {k: row[k] for k in ("level", "visibility", "answer_visibility") if k in row}
        return replace(self.default_policy, **changes) if changes else self.default_policy


#: The columns a rubric may have (``claim`` and ``quantity`` are required).
RUBRIC_COLUMNS = ("claim", "quantity", "weight", "exact", "rtol", "feedback", "visibility", "answer_visibility")
#: The largest weight a rubric row may give (points are added up and written as JSON numbers).
MAX_WEIGHT = 1e6


def _rubric_entries(text: str, fmt: str, shown: str) -> list:
    """``(row number, {column: text})`` of a rubric file, every malformed line an error naming it."""
    if fmt == "csv":
        reader = csv.reader(io.StringIO(text, newline=""), strict=True)
        header = csv_header(reader, f"--weights {shown}", ("claim", "quantity"), RUBRIC_COLUMNS)
        entries, number = [], 0
        while True:
            line = reader.line_num + 1
            try:
                values = next(reader)
            except StopIteration:
                return entries
            except csv.Error as err:
                if "unexpected end of data" in str(err):
                    raise InputError(f"--weights {shown}: line {line}: a quoted field opened there is never closed") \
                        from None
                raise InputError(f"--weights {shown}: line {line} is not valid CSV ({err})") from None
            if not values or values == [""]:
                continue
            number += 1
            if len(values) != len(header):
                raise InputError(f"--weights {shown}: row {number} (line {line}) has {len(values)} fields where the "
                                 f"header has {len(header)}")
            entries.append((number, dict(zip(header, values))))
    entries = []
    for i, line in enumerate((line for line in text.split("\n") if line.strip()), 1):
        try:
            entry = json.loads(line, object_pairs_hook=_no_duplicates)
        except _Duplicate as err:
            raise InputError(f"--weights {shown}: row {i} names the key {err.args[0]!r} twice; each key once") from None
        except (ValueError, RecursionError):
            raise InputError(f"--weights {shown}: row {i} is not a JSON object") from None
        if not isinstance(entry, dict):
            raise InputError(f"--weights {shown}: row {i} is not a JSON object")
        unknown = [k for k in entry if k not in RUBRIC_COLUMNS]
        if unknown:
            raise InputError(f"--weights {shown}: row {i}: unknown key {unknown[0]!r} (keys: {', '.join(RUBRIC_COLUMNS)})")
        entries.append((i, {k: v if isinstance(v, str) else json.dumps(v) if v is not None else "" for k, v in
                            entry.items()}))
    return entries


def _rubric_number(value: str, name: str, where: str) -> float:
    import math

    try:
        number = float(value)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"{where}: {name} {value!r} is not a number") from None
    if not math.isfinite(number):
        raise InputError(f"{where}: {name} {value!r} is not a finite number")
    return number


def _known_quantities() -> dict:
    from .registry import listing

    return {entry["id"]: list(entry["quantities"]) for entry in listing() if not entry.get("error")}


def read_rubric(path, exact: bool = False, rtol: float | None = None, policy=None) -> Rubric:
    """A rubric file (CSV or JSON Lines) of ``claim, quantity, weight`` and, optionally, ``exact``
    (true/false), ``rtol``, ``feedback`` (a :class:`~controlproofs.policy.Level`),
    ``visibility`` and ``answer_visibility`` (Gradescope's) per row. Each claim and quantity must
    exist, each pair be named once, and each value be valid.

    Raises
    ------
    InputError
        Naming the row and the value that is wrong, before any answer is judged.
    """
    import difflib

    from .policy import read_level, Policy

    path = Path(path)
    fmt = format_of(path, "--weights")
    shown = repr(str(path))
    try:
        text = _read_capped(path).decode("utf-8-sig")
    except UnicodeDecodeError as err:
        raise InputError(f"--weights {shown}: not UTF-8 text (at byte {err.start})") from None
    except InputError as err:
        raise InputError(str(err).replace("ANSWERS", "--weights", 1)) from None
    known = _known_quantities()
    rows, seen, total = {}, {}, 0.0
    for number, entry in _rubric_entries(text, fmt, shown):
        where = f"--weights {shown}: row {number}"
        cid, quantity = str(entry.get("claim") or "").strip(), str(entry.get("quantity") or "").strip()
        if not cid or not quantity:
            raise InputError(f"{where}: give claim and quantity")
        if cid not in known:
            inside = [c for c in known if c.startswith(cid.rstrip("/") + "/")]
            if inside:
                raise InputError(f"{where}: {cid!r} is a prefix of {len(inside)} claims; a rubric row names one claim "
                                 f"({', '.join(inside[:3])}{', ...' if len(inside) > 3 else ''})")
            near = difflib.get_close_matches(cid, list(known), 3, 0.6)
            raise InputError(f"{where}: unknown claim {cid!r}" + (f"; did you mean {', '.join(near)}?" if near else ""))
        if quantity not in known[cid]:
            near = difflib.get_close_matches(quantity, known[cid], 1, 0.5)
            raise InputError(f"{where}: {cid} has no quantity {quantity!r}" + (f"; did you mean {near[0]!r}?" if near
                             else "") + f" (its quantities: {', '.join(known[cid])})")
        if (cid, quantity) in seen:
            raise InputError(f"{where}: {cid} {quantity} is already given in row {seen[(cid, quantity)]}; "
                             "give each quantity once")
        seen[(cid, quantity)] = number
        row = {}
        if entry.get("weight") not in (None, ""):
            row["weight"] = _rubric_number(entry["weight"], "weight", where)
            if not 0 <= row["weight"] <= MAX_WEIGHT:
                raise InputError(f"{where}: weight {entry['weight']!r} must lie from 0 to {MAX_WEIGHT:g}")
            total += row["weight"]
        if entry.get("exact") not in (None, ""):
            value = str(entry["exact"]).strip().lower()
            if value not in ("true", "false", "1", "0", "yes", "no"):
                raise InputError(f"{where}: exact {entry['exact']!r} is not true or false")
            row["exact"] = value in ("true", "1", "yes")
        if entry.get("rtol") not in (None, ""):
            row["rtol"] = _rubric_number(entry["rtol"], "rtol", where)
            if not 0 < row["rtol"] < 1:
                raise InputError(f"{where}: rtol {entry['rtol']!r} must lie between 0 and 1")
        if entry.get("feedback") not in (None, ""):
            row["level"] = read_level(entry["feedback"], f"{where}: feedback")
        for name in ("visibility", "answer_visibility"):
            if entry.get(name) not in (None, ""):
                row[name] = getattr(Policy.read(**{name: entry[name]}, what=where), name)
        rows[(cid, quantity)] = row
    return Rubric(rows, exact, rtol, policy)
