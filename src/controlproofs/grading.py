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
import io
import json
from pathlib import Path
from typing import Iterable

from .errors import InputError

COLUMNS = ("student", "claim", "quantity", "answer")
RESULT_COLUMNS = COLUMNS + ("verdict", "reason", "counterexample")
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
    (``row`` counts from 1), or ``{"row", "error"}`` for a row that is not well formed.

    Raises
    ------
    InputError
        When the file cannot be read, is too large, is not CSV or JSON Lines, or (CSV) lacks one
        of the columns.
    """
    path = Path(path)
    fmt = format_of(path, "ANSWERS")
    try:
        size = path.stat().st_size
        if size > MAX_BYTES:
            raise InputError(f"ANSWERS {str(path)!r}: {size} bytes; at most {MAX_BYTES} are read")
        text = path.read_bytes().decode("utf-8-sig")
    except UnicodeDecodeError:
        raise InputError(f"ANSWERS {str(path)!r}: not UTF-8 text") from None
    except OSError as err:
        raise InputError(f"ANSWERS {str(path)!r}: cannot be read ({err.strerror or err})") from None
    rows = _read_csv(text, path) if fmt == "csv" else _read_jsonl(text)
    if len(rows) > MAX_ROWS:
        raise InputError(f"ANSWERS {str(path)!r}: {len(rows)} rows; at most {MAX_ROWS} are graded at once")
    return rows


def _row(number: int, fields: dict) -> dict:
    missing = [c for c in COLUMNS if not isinstance(fields.get(c), str) or not fields.get(c).strip()]
    if missing:
        return {"row": number, **{c: str(fields.get(c) or "") for c in COLUMNS},
                "error": f"row {number}: no {', '.join(missing)}"}
    long = [c for c in COLUMNS if len(fields[c]) > MAX_FIELD]
    if long:
        return {"row": number, **{c: fields[c][:80] for c in COLUMNS},
                "error": f"row {number}: {long[0]} longer than {MAX_FIELD} characters"}
    return {"row": number, **{c: fields[c].strip() for c in COLUMNS}}


def _read_csv(text: str, path: Path) -> list:
    try:
        reader = csv.DictReader(io.StringIO(text))
        header = reader.fieldnames or []
        missing = [c for c in COLUMNS if c not in header]
        if missing:
            raise InputError(f"ANSWERS {str(path)!r}: the header lacks {', '.join(missing)} "
                             f"(columns: {', '.join(COLUMNS)})")
        return [_row(i, row) for i, row in enumerate(reader, 1)]
    except csv.Error as err:
        raise InputError(f"ANSWERS {str(path)!r}: not valid CSV ({err})") from None


def _read_jsonl(text: str) -> list:
    rows = []
    for i, line in enumerate((line for line in text.splitlines() if line.strip()), 1):
        try:
            fields = json.loads(line)
        except ValueError as err:
            rows.append({"row": i, **{c: "" for c in COLUMNS}, "error": f"row {i}: not a JSON object ({err.msg})"})
            continue
        if not isinstance(fields, dict):
            rows.append({"row": i, **{c: "" for c in COLUMNS}, "error": f"row {i}: not a JSON object"})
            continue
        rows.append(_row(i, {c: fields.get(c) if isinstance(fields.get(c), str) else
                             (str(fields[c]) if isinstance(fields.get(c), (int, float)) else None) for c in COLUMNS}))
    return rows


# --- judging ---------------------------------------------------------------------------------------


def _judge(job) -> dict:
    """One distinct answer, judged in a worker: ``{"verdict", "reason", "counterexample"}``."""
    from .claims import check_answer
    from .registry import get_claim

    cid, quantity, text, seed, draws = job
    try:
        answer = check_answer(get_claim(cid), quantity, text, seed, draws)
    except InputError as err:  # too costly to decide, complex where real: the row is invalid
        return {"verdict": "invalid", "reason": " ".join(str(err).split()), "counterexample": ""}
    n = answer.numeric
    counterexample = ""
    if n is not None and n.status.value == "failed" and n.worst:
        counterexample = json.dumps({"parameters": {k: round(float(v), 9) for k, v in n.worst.items()},
                                     "error": n.max_error, "tolerance": n.tolerance, "evidence": n.detail})
    elif answer.symbolic is not None and answer.symbolic.status.value == "refuted":
        counterexample = answer.symbolic.reason
    return {"verdict": answer.grade.value, "reason": answer.reason, "counterexample": counterexample}


def plan(rows: list, seed: int, draws: int) -> tuple:
    """``(jobs, keys)``: the distinct answers to judge, and for each row its job's index or an
    ``invalid`` result. Claims are derived here, once each."""
    import sympy as sp

    from .claims import validate_run
    from .registry import claim_ids, get_claim

    validate_run(seed, draws)
    known = set(claim_ids())
    jobs, index, keys = [], {}, []
    for row in rows:
        if "error" in row:
            keys.append({"verdict": "invalid", "reason": row["error"], "counterexample": ""})
            continue
        cid, name = row["claim"], row["quantity"]
        if cid not in known:
            keys.append({"verdict": "invalid", "reason": f"row {row['row']}: unknown claim id {cid!r}",
                         "counterexample": ""})
            continue
        try:
            claim = get_claim(cid)
            q = claim.quantity(name)
            parsed = claim.parse(row["answer"], f"row {row['row']}: answer {name}", q.kind)
        except InputError as err:
            message = " ".join(str(err).split())
            prefix = f"row {row['row']}: "
            keys.append({"verdict": "invalid", "reason": message if message.startswith(prefix) else prefix + message,
                         "counterexample": ""})
            continue
        key = (cid, name, sp.srepr(parsed))
        if key not in index:
            index[key] = len(jobs)
            jobs.append((cid, name, row["answer"], seed, draws))
        keys.append(index[key])
    return jobs, keys


def grade(rows: list, seed: int = 0, draws: int = 5, workers: int = 1, executor: str = "local",
          scheduler: str | None = None, progress=None) -> list:
    """One result per row, in order: the row with ``verdict``, ``reason`` and ``counterexample``."""
    from .report import parallel_map

    jobs, keys = plan(rows, seed, draws)
    judged = []
    for result in parallel_map(_judge, jobs, workers, executor=executor, scheduler=scheduler):
        judged.append(result)
        if progress:
            progress(f"{len(judged)} distinct answers judged", len(jobs))
    return [{**{c: row.get(c, "") for c in COLUMNS}, **(judged[key] if isinstance(key, int) else key)}
            for row, key in zip(rows, keys)]


# --- results ---------------------------------------------------------------------------------------


def results_text(results: list, fmt: str) -> str:
    if fmt == "jsonl":
        return "".join(json.dumps({c: r[c] for c in RESULT_COLUMNS}, ensure_ascii=False) + "\n" for r in results)
    out = io.StringIO()
    writer = csv.DictWriter(out, RESULT_COLUMNS, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    writer.writerows(results)
    return out.getvalue()


def write_results(results: list, path) -> None:
    """Write the results as CSV or JSON Lines (by the extension), atomically."""
    from .files import write_atomic

    path = Path(path)
    write_atomic(path, results_text(results, format_of(path, "--out")))


def summary(results: Iterable[dict]) -> dict:
    """Counts of each verdict per student and per ``claim quantity``."""
    students, quantities = {}, {}
    for r in results:
        for table, key in ((students, r["student"] or "(no student)"), (quantities, f"{r['claim']} {r['quantity']}")):
            counts = table.setdefault(key, dict.fromkeys(VERDICTS, 0))
            counts[r["verdict"]] += 1
    return {"students": students, "quantities": quantities}


def render_summary(s: dict) -> str:
    lines = []
    for title, table in (("student", s["students"]), ("claim quantity", s["quantities"])):
        width = max([len(title)] + [len(k) for k in table])
        lines.append(f"{title:<{width}}  " + "  ".join(f"{v:>8}" for v in VERDICTS) + "     score")
        for key, counts in table.items():
            total = sum(counts.values())
            lines.append(f"{key:<{width}}  " + "  ".join(f"{counts[v]:>8}" for v in VERDICTS)
                         + f"  {counts['right']:>4}/{total}")
        lines.append("")
    return "\n".join(lines)
