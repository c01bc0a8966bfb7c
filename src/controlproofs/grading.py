"""Grading a class: many students' answers, one verdict row each.

:func:`read_answers` reads CSV or JSON Lines rows of ``student, claim, quantity, answer``;
:func:`grade` judges them as ``check --answer`` does, with each claim derived once and each
distinct answer (after parsing: ``D/k_p`` and ``D*k_p**-1`` are one) judged once, in parallel;
:func:`write_results` writes one row per input row, in input order. A row that cannot be judged
(an unknown claim or quantity, an answer that does not parse) is ``invalid`` with its message and
never stops the run.
"""

from __future__ import annotations

import csv
import html
import io
import json
from pathlib import Path
from typing import Iterable

from .errors import InputError

COLUMNS = ("student", "claim", "quantity", "answer")
RESULT_COLUMNS = COLUMNS + ("verdict", "reason", "counterexample", "diagnosis", "score", "feedback")
VERDICTS = ("right", "wrong", "unproved", "invalid")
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


def read_answers(path) -> list:
    """The rows of an answers file, each ``{"row", "student", "claim", "quantity", "answer"}``
    (``row`` counts from 1), or with ``"error"`` for a row that is not well formed (it costs only
    its row: a field too long, a number too large to read, brackets nested too deeply, more or
    fewer fields than the header).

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
    rows = _read_csv(text, path) if fmt == "csv" else _read_jsonl(text)
    if len(rows) > MAX_ROWS:
        raise InputError(f"ANSWERS {str(path)!r}: {len(rows)} rows; at most {MAX_ROWS} are graded at once")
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


def _row(number: int, fields: dict) -> dict:
    missing = [c for c in COLUMNS if not isinstance(fields.get(c), str) or not fields.get(c).strip()]
    if missing:
        return _invalid(number, f"no {', '.join(missing)}", fields)
    long = [c for c in COLUMNS if len(fields[c]) > MAX_FIELD]
    if long:
        return _invalid(number, f"{long[0]} longer than {MAX_FIELD} characters", fields)
    return {"row": number, **{c: fields[c].strip() for c in COLUMNS}}


def _read_csv(text: str, path: Path) -> list:
    shown = repr(str(path))
    limit = csv.field_size_limit()
    csv.field_size_limit(max(limit, MAX_BYTES))  # a long field costs its row, not the file
    try:
        reader = csv.reader(io.StringIO(text, newline=""), strict=True)
        try:
            header = next(reader, None)
        except csv.Error as err:
            raise InputError(f"ANSWERS {shown}: the header is not valid CSV ({err})") from None
        if not header:
            raise InputError(f"ANSWERS {shown}: empty; the header must name the columns {', '.join(COLUMNS)}")
        header = [h.strip() for h in header]
        twice = sorted({h for h in header if header.count(h) > 1 and h})
        if twice:
            raise InputError(f"ANSWERS {shown}: the header names the column {twice[0]!r} twice; each column once")
        missing = [c for c in COLUMNS if c not in header]
        if missing:
            raise InputError(f"ANSWERS {shown}: the header lacks {', '.join(missing)} (columns: {', '.join(COLUMNS)})")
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
            rows.append(_row(number, dict(zip(header, values))))
    finally:
        csv.field_size_limit(limit)


#: The longest line of JSON Lines that is parsed (a row, not a file).
MAX_LINE = 100_000


def _read_jsonl(text: str) -> list:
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
            rows.append(_row(i, {c: _json_text(fields.get(c)) for c in COLUMNS}))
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


# --- judging ---------------------------------------------------------------------------------------


def _judge(job) -> dict:
    """One distinct answer, judged in a worker: ``{"verdict", "reason", "counterexample",
    "diagnosis"}`` (and the counterexample's SVG, ``"figure"``, when asked for)."""
    from .answers import check_answer
    from .registry import get_claim

    from .policy import answer_text, feedback_text
    from .report import counterexample_dict

    cid, quantity, text, seed, draws, exact, rtol, figure, policy = job
    try:
        answer = check_answer(get_claim(cid), quantity, text, seed, draws, exact=exact, rtol=rtol)
    except InputError as err:  # too costly to decide, complex where real: the row is invalid
        return _invalid_result(" ".join(str(err).split()))
    c = counterexample_dict(answer.counterexample)
    out = {"verdict": answer.grade.value, "reason": answer.reason,
           "counterexample": json.dumps(c, ensure_ascii=False) if c else "", "diagnosis": answer.diagnosis,
           "feedback": feedback_text(answer, policy, echo=False),
           "feedback_html": feedback_text(answer, policy, "html", echo=False),
           "expected": answer_text(quantity, answer.derived), "expected_html": answer_text(quantity, answer.derived,
                                                                                           "html")}
    if figure and answer.counterexample is not None:
        from .counterexamples import counterexample_svg

        try:
            out["figure"] = counterexample_svg(get_claim(cid), quantity, text, answer.counterexample)
        except Exception as err:  # noqa: BLE001 - a counterexample that cannot be drawn is said so
            out["figure_error"] = f"{type(err).__name__}: {' '.join(str(err).split())}"[:200]
    return out


def _invalid_result(reason: str) -> dict:
    return {"verdict": "invalid", "reason": reason, "counterexample": "", "diagnosis": "",
            "feedback": f"This answer could not be read: {reason}", "feedback_html": "This answer could not be read: "
            + html.escape(reason), "expected": "", "expected_html": ""}


def plan(rows: list, seed: int, draws: int, rubric: "Rubric | None" = None, figures: bool = False) -> tuple:
    """``(jobs, keys)``: the distinct answers to judge (as written: ``1.5708`` and ``3927/2500``
    are judged apart), and for each row its job's index or an ``invalid`` result. Claims are
    derived here, once each."""
    from .answers.judge import _as_written, parse_answer, prepare
    from .draws import validate_run
    from .registry import claim_ids, get_claim

    validate_run(seed, draws)
    rubric = rubric or Rubric()
    known = set(claim_ids())
    jobs, index, keys, setups = [], {}, [], {}
    for row in rows:
        if "error" in row:
            keys.append(_invalid_result(row["error"]))
            continue
        cid, name = row["claim"], row["quantity"]
        if cid not in known:
            keys.append(_invalid_result(f"row {row['row']}: unknown claim id {cid!r}"))
            continue
        try:
            if cid not in setups:
                setups[cid] = prepare(get_claim(cid), seed, draws, {})
            _, parsed, decimals = parse_answer(setups[cid], name, row["answer"])
        except InputError as err:
            message = " ".join(str(err).split()).replace("answer ", f"row {row['row']}: answer ", 1)
            prefix = f"row {row['row']}: "
            keys.append(_invalid_result(message if message.startswith(prefix) else prefix + message))
            continue
        exact, rtol = rubric.tolerance(cid, name)
        policy = rubric.policy(cid, name)
        key = (cid, name, _as_written(parsed, decimals), exact, rtol, policy)
        if key not in index:
            index[key] = len(jobs)
            jobs.append((cid, name, row["answer"], seed, draws, exact, rtol, figures, policy))
        keys.append(index[key])
    return jobs, keys


def grade(rows: list, seed: int = 0, draws: int = 5, workers: int = 1, executor: str = "local",
          scheduler: str | None = None, progress=None, rubric: "Rubric | None" = None, figures: bool = False) -> list:
    """One result per row, in order: the row with ``verdict``, ``reason``, ``counterexample``,
    ``diagnosis`` and ``score`` (the quantity's weight when right, else 0); with ``figures``, a
    wrong row's counterexample drawn (``"figure"``: SVG bytes)."""
    from .executor import parallel_map

    rubric = rubric or Rubric()
    jobs, keys = plan(rows, seed, draws, rubric, figures)
    judged = []
    for result in parallel_map(_judge, jobs, workers, executor=executor, scheduler=scheduler):
        judged.append(result)
        if progress:
            progress(f"{len(judged)} distinct answers judged", len(jobs))
    out = []
    for row, key in zip(rows, keys):
        result = {**{c: row.get(c, "") for c in COLUMNS}, **(judged[key] if isinstance(key, int) else key),
                  "row": row.get("row")}
        weight = rubric.weight(result["claim"], result["quantity"])
        result["policy"] = rubric.policy(result["claim"], result["quantity"])
        _echo(result)
        result["max_score"] = weight
        result["score"] = weight if result["verdict"] == "right" else 0
        out.append(result)
    return out


def _echo(result: dict) -> None:
    """A row's feedback opens with its own answer as typed (identical answers are judged once)."""
    from .answers.judge import typed_text
    from .policy import echo_line, joined

    name = result.get("quantity") or "answer"
    typed = typed_text(name, result.get("answer") or "")
    for key, fmt in (("feedback", "text"), ("feedback_html", "html")):
        body = [line for line in (result.get(key) or "").split("<br>\n" if fmt == "html" else "\n") if line]
        result[key] = joined([echo_line(name, typed, result["verdict"], fmt)] + body, fmt)


# --- a rubric: weights and how decimals are judged, per quantity ------------------------------------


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
        try:
            header = [h.strip() for h in next(reader, [])]
        except csv.Error as err:
            raise InputError(f"--weights {shown}: the header is not valid CSV ({err})") from None
        twice = sorted({h for h in header if header.count(h) > 1 and h})
        if twice:
            raise InputError(f"--weights {shown}: the header names the column {twice[0]!r} twice; each column once")
        unknown = [h for h in header if h not in RUBRIC_COLUMNS]
        if unknown:
            raise InputError(f"--weights {shown}: unknown column {unknown[0]!r} (columns: {', '.join(RUBRIC_COLUMNS)})")
        missing = [c for c in ("claim", "quantity") if c not in header]
        if missing:
            raise InputError(f"--weights {shown}: the header lacks {', '.join(missing)} (columns: "
                             f"{', '.join(RUBRIC_COLUMNS)})")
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


# --- results ---------------------------------------------------------------------------------------


#: What a spreadsheet reads as the start of a formula (or a command), in the first character of a cell.
FORMULA_STARTS = ("=", "+", "-", "@", "\t", "\r")


def spreadsheet_safe(cell: str) -> str:
    """A CSV cell that a spreadsheet shows as text: one that begins as a formula would gets a
    leading ``'`` (the convention spreadsheets' users know; ``-k_p`` reads ``'-k_p``).

    >>> spreadsheet_safe("=HYPERLINK(1)"), spreadsheet_safe("D/k_p")
    ("'=HYPERLINK(1)", 'D/k_p')
    """
    return "'" + cell if cell.startswith(FORMULA_STARTS) else cell


def results_text(results: list, fmt: str) -> str:
    """The results as JSON Lines (each value as it is) or CSV (each cell spreadsheet-safe)."""
    if fmt == "jsonl":
        return "".join(json.dumps({c: r.get(c, "") for c in RESULT_COLUMNS}, ensure_ascii=False) + "\n"
                       for r in results)
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(RESULT_COLUMNS)
    writer.writerows([spreadsheet_safe(str(r.get(c, ""))) for c in RESULT_COLUMNS] for r in results)
    return out.getvalue()


def shown_name(name: str) -> str:
    r"""A student's name as a terminal shows it: control, format (bidirectional, zero-width) and
    other invisible characters written as visible escapes, so that two ids that differ only by
    them are shown apart.

    >>> shown_name("ann\u202e\u200bx\x1b[31m")
    'ann\\u202e\\u200bx\\x1b[31m'
    """
    import unicodedata

    def visible(ch: str) -> str:
        if unicodedata.category(ch) not in ("Cc", "Cf", "Co", "Cn", "Zl", "Zp"):
            return ch
        return f"\\x{ord(ch):02x}" if ord(ch) < 0x100 else f"\\u{ord(ch):04x}" if ord(ch) < 0x10000 else \
            f"\\U{ord(ch):08x}"

    return "".join(visible(ch) for ch in name)


def write_results(results: list, path) -> None:
    """Write the results as CSV or JSON Lines (by the extension), atomically."""
    from .files import write_atomic

    path = Path(path)
    write_atomic(path, results_text(results, format_of(path, "--out")))


def gradescope(results: list) -> dict:
    """Gradescope's autograder results (``results.json``) of one student's rows: a test per row
    (``name``, ``score``, ``max_score``, and as ``output`` what the row's feedback
    :class:`~controlproofs.policy.Policy` lets the student see, in HTML with its
    ``visibility``), a test of its own per row with the derived answer (no points, with the
    policy's ``answer_visibility``), and the total ``score``."""
    tests = []
    for r in results:
        policy = r.get("policy")
        visibility = policy.visibility if policy is not None else "visible"
        tests.append({"name": f"{r['claim']} {r['quantity']}", "score": r["score"], "max_score": r["max_score"],
                      "output": r.get("feedback_html") or html.escape(r.get("feedback") or r["verdict"]),
                      "output_format": "html", "visibility": visibility})
        if r.get("expected_html"):
            tests.append({"name": f"{r['claim']} {r['quantity']}: the derived answer", "score": 0, "max_score": 0,
                          "output": r["expected_html"], "output_format": "html",
                          "visibility": policy.answer_visibility if policy is not None else "hidden"})
    return {"score": sum(t["score"] for t in tests), "tests": tests,
            "output": f"{sum(r['verdict'] == 'right' for r in results)} of {len(results)} answers right"}


#: The map from each Gradescope results file to its student, written beside them.
STUDENTS_MAP = "students.json"


def student_file(student: str) -> str:
    """A results file name of one student's own: the name's letters and digits (at most 40) and a
    digest of the exact id, so that ``a b`` and ``a_b``, ``José`` and ``Josú``, ``张三`` and ``李四``
    never share a file.

    >>> student_file("a b") != student_file("a_b")
    True
    >>> student_file("ann")  # doctest: +ELLIPSIS
    'ann-...json'
    """
    import hashlib
    import re
    import unicodedata

    ascii_name = unicodedata.normalize("NFKD", student).encode("ascii", "ignore").decode()
    stem = re.sub(r"[^A-Za-z0-9._-]+", "_", ascii_name).strip("._")[:40] or "student"
    return f"{stem}-{hashlib.sha256(student.encode('utf-8', 'surrogatepass')).hexdigest()[:12]}.json"


def plan_gradescope(rows: list, out: Path) -> dict:
    """``{file name: student}`` of a Gradescope run into the folder ``out``, checked before any
    work: no file of someone else's is replaced (a file is ours when the folder's
    :data:`STUDENTS_MAP`, written by an earlier run, lists it).

    Raises
    ------
    InputError
        When a results file would replace a file that is not ours, or the map itself is not ours.
    """
    students = list(dict.fromkeys(r.get("student", "") for r in rows if r.get("student")))
    files = {student_file(s): s for s in students}
    ours = set()
    existing = out / STUDENTS_MAP
    if existing.exists():
        try:
            previous = json.loads(existing.read_text(encoding="utf-8"))
            ours = set(previous["files"]) if previous.get("written_by") == "controlproofs grade" else None
        except (OSError, ValueError, KeyError, TypeError, AttributeError):
            ours = None
        if ours is None:
            raise InputError(f"--out {str(out)!r}: holds a {STUDENTS_MAP} that controlproofs did not write; give "
                             "another folder")
    for name in files:
        if (out / name).exists() and name not in ours:
            raise InputError(f"--out {str(out)!r}: {name} exists and is not a results file of ours; give another "
                             "folder")
    return files


def write_gradescope(results: list, out: Path, files: dict | None = None) -> None:
    """One results.json (one student) at ``out``, or one file per student in the folder ``out``
    with the map :data:`STUDENTS_MAP` from file to student."""
    from .files import write_atomic

    if files is None:
        write_atomic(out, json.dumps(gradescope(results), indent=1, ensure_ascii=False) + "\n")
        return
    by_student = {}
    for r in results:
        by_student.setdefault(r["student"], []).append(r)
    for name, student in files.items():
        write_atomic(out / name, json.dumps(gradescope(by_student.get(student, [])), indent=1, ensure_ascii=False)
                     + "\n")
    previous = {}
    try:
        previous = json.loads((out / STUDENTS_MAP).read_text(encoding="utf-8")).get("files", {})
    except (OSError, ValueError, AttributeError):
        previous = {}
    write_atomic(out / STUDENTS_MAP, json.dumps({"written_by": "controlproofs grade", "files": {**previous, **files}},
                                               indent=1, ensure_ascii=False) + "\n")


def summary(results: Iterable[dict]) -> dict:
    """Counts of each verdict per student and per ``claim quantity``, and the points scored of
    the points possible (the rubric's weights; one a quantity by default)."""
    students, quantities = {}, {}
    for r in results:  # keyed by the exact id; shown with its invisible characters made visible
        for table, key in ((students, r["student"] or "(no student)"), (quantities, f"{r['claim']} {r['quantity']}")):
            counts = table.setdefault(key, {**dict.fromkeys(VERDICTS, 0), "points": 0.0, "of": 0.0})
            counts[r["verdict"]] += 1
            counts["points"] += float(r.get("score", r["verdict"] == "right"))
            counts["of"] += float(r.get("max_score", 1))
    return {"students": students, "quantities": quantities}


def render_summary(s: dict) -> str:
    lines = []
    for title, table in (("student", s["students"]), ("claim quantity", s["quantities"])):
        shown = {key: shown_name(key) for key in table}
        width = max([len(title)] + [len(k) for k in shown.values()])
        lines.append(f"{title:<{width}}  " + "  ".join(f"{v:>8}" for v in VERDICTS) + "     score")
        for key, counts in table.items():
            lines.append(f"{shown[key]:<{width}}  " + "  ".join(f"{counts[v]:>8}" for v in VERDICTS)
                         + f"  {counts['points']:>4g}/{counts['of']:g}")
        lines.append("")
    return "\n".join(lines)
