"""grade reads exactly what the file says, row by row; one bad row costs only its row; the
results open safely in a spreadsheet; outputs and executors are checked before any work."""

from __future__ import annotations

import csv
import io
import json
import os
import subprocess
import sys
import time

import pytest

from controlproofs import classfile, cli, grading
from controlproofs.errors import InputError

GOOD = {"student": "ann", "claim": "first-order/p/ultimate-bound", "quantity": "bound", "answer": "D/k_p"}


def run(capsys, *argv):
    code = cli.main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def jsonl(*rows) -> str:
    return "".join((r if isinstance(r, str) else json.dumps(r)) + "\n" for r in rows)


def write_csv(path, header, *rows):
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    writer.writerows(rows)
    path.write_text(buffer.getvalue())
    return path


# --- only regular files, read with a cap --------------------------------------------------------------


def test_a_fifo_is_refused_at_once(tmp_path):
    fifo = tmp_path / "fifo.csv"
    os.mkfifo(fifo)
    proc = subprocess.run([sys.executable, "-m", "controlproofs.cli", "grade", str(fifo)], capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 2 and "is a pipe, not a regular file" in proc.stderr


@pytest.mark.parametrize("device,name", [("/dev/zero", "zero.csv"), ("/dev/urandom", "random.jsonl"),
                                         ("/dev/null", "null.csv")])
def test_a_device_behind_a_link_is_refused(tmp_path, device, name):
    link = tmp_path / name
    link.symlink_to(device)
    with pytest.raises(InputError, match="is a device, not a regular file"):
        grading.read_answers(link)


def test_a_folder_named_like_a_file_is_refused(tmp_path):
    (tmp_path / "answers.csv").mkdir()
    with pytest.raises(InputError, match="is a folder"):
        grading.read_answers(tmp_path / "answers.csv")


def test_a_file_past_the_cap_is_refused_without_reading_it_all(tmp_path, monkeypatch):
    monkeypatch.setattr(classfile, "MAX_BYTES", 1000)
    big = tmp_path / "big.jsonl"
    big.write_text(jsonl(*[GOOD] * 100))
    with pytest.raises(InputError, match="more than 1000 bytes"):
        grading.read_answers(big)


# --- the header and the structure of CSV ----------------------------------------------------------------


@pytest.mark.parametrize("header,column", [
    (["student", "claim", "quantity", "answer", "answer"], "answer"),
    (["student", "student", "claim", "quantity", "answer"], "student"),
    (["student", "claim", "quantity", "answer", " claim "], "claim"),
])
def test_a_column_named_twice_is_refused_naming_it(tmp_path, header, column):
    path = write_csv(tmp_path / "a.csv", header, ["ann", "first-order/p/ultimate-bound", "bound", "D/k_p", "x"])
    with pytest.raises(InputError, match=f"names the column '{column}' twice"):
        grading.read_answers(path)


def test_an_unterminated_quote_names_its_line(tmp_path):
    path = tmp_path / "a.csv"
    path.write_text('student,claim,quantity,answer\nann,first-order/p/ultimate-bound,bound,D/k_p\n'
                    'bob,first-order/p/ultimate-bound,bound,"D/k_p\ncat,x,y,z\n')
    with pytest.raises(InputError, match="line 3: a quoted field opened there is never closed"):
        grading.read_answers(path)


def test_rows_with_more_or_fewer_fields_than_the_header_say_so(tmp_path):
    path = tmp_path / "a.csv"
    path.write_text("student,claim,quantity,answer\n"
                    "ann,first-order/pi/eigenvalues,hurwitz,Min(k_p, k_i) > 0\n"
                    "bob,first-order/p/ultimate-bound,bound\n"
                    'cat,first-order/pi/eigenvalues,hurwitz,"Min(k_p, k_i) > 0"\n')
    rows = grading.read_answers(path)
    assert "has 5 fields where the header has 4" in rows[0]["error"] and "must be quoted" in rows[0]["error"]
    assert "has 3 fields where the header has 4" in rows[1]["error"]
    assert "error" not in rows[2] and rows[2]["answer"] == "Min(k_p, k_i) > 0"


def test_a_bad_quote_in_one_row_costs_only_that_row(tmp_path):
    path = tmp_path / "a.csv"
    path.write_text('student,claim,quantity,answer\nann,first-order/p/ultimate-bound,bound,"D"/k_p\n'
                    "bob,first-order/p/ultimate-bound,bound,D/k_p\n")
    rows = grading.read_answers(path)
    assert "not valid CSV" in rows[0]["error"] and rows[1]["student"] == "bob" and "error" not in rows[1]


def test_a_huge_field_costs_only_its_row(tmp_path):
    path = write_csv(tmp_path / "a.csv", grading.COLUMNS, ["ann", "first-order/p/ultimate-bound", "bound", "D" * 1_000_000],
                     ["bob", "first-order/p/ultimate-bound", "bound", "D/k_p"])
    rows = grading.read_answers(path)
    assert "longer than" in rows[0]["error"] and "error" not in rows[1]


def test_extra_columns_crlf_a_bom_and_blank_lines_are_read(tmp_path):
    path = tmp_path / "a.csv"
    path.write_bytes("\ufeffsection,student,claim,quantity,answer\r\n\r\nA,ann,first-order/p/ultimate-bound,bound,"
                     "D/k_p\r\n".encode())
    (row,) = grading.read_answers(path)
    assert row["student"] == "ann" and row["answer"] == "D/k_p"


# --- JSON Lines ---------------------------------------------------------------------------------------


def test_json_lines_split_at_newline_alone(tmp_path):
    path = tmp_path / "a.jsonl"
    path.write_text(jsonl({**GOOD, "student": "ann\u2028line"}, {**GOOD, "student": "bob\u0085x"}, {**GOOD, "student": "c\rd"}))
    rows = grading.read_answers(path)
    assert [r["student"] for r in rows] == ["ann\u2028line", "bob\u0085x", "c\rd"] and not any("error" in r for r in rows)


@pytest.mark.parametrize("line,message", [
    ('{"student": "ann", "claim": "c", "quantity": "q", "answer": ' + "9" * 5000 + "}", "not a JSON object"),
    ("[" * 100_000 + "]" * 100_000, "longer than"),
    ("[" * 50_000 + "]" * 50_000, "nested too deeply"),
    ('{"student": "ann", "claim": "c", "quantity": "q", "answer": "1", "answer": "2"}', "names the key 'answer' twice"),
    ('{"student": "ann"', "not a JSON object"),
    ('"just text"', "not a JSON object"),
])
def test_one_bad_json_line_costs_only_its_row(tmp_path, line, message, monkeypatch):
    monkeypatch.setattr(classfile, "MAX_LINE", 150_000 if "nested" in message else classfile.MAX_LINE)
    path = tmp_path / "a.jsonl"
    path.write_text(jsonl(GOOD, line, {**GOOD, "student": "bob"}))
    rows = grading.read_answers(path)
    assert message in rows[1]["error"] and rows[1]["error"].startswith("row 2: ")
    assert "error" not in rows[0] and "error" not in rows[2]


def test_a_class_with_bad_rows_is_graded_row_by_row(tmp_path, capsys):
    path = tmp_path / "a.jsonl"
    path.write_text(jsonl(GOOD, '{"answer": ' + "9" * 5000 + "}", "[" * 3000 + "]" * 3000, {**GOOD, "answer": "D/(2*k_p)"}))
    code, out, err = run(capsys, "grade", str(path))
    assert code == 0, err
    verdicts = [r["verdict"] for r in csv.DictReader(io.StringIO(out))]
    assert verdicts == ["right", "invalid", "invalid", "wrong"]


def test_an_answer_nested_too_deeply_is_invalid_not_a_crash(tmp_path, capsys):
    path = tmp_path / "a.jsonl"
    path.write_text(jsonl({**GOOD, "answer": "(" * 900 + "D" + ")" * 900}, GOOD))
    code, out, _ = run(capsys, "grade", str(path))
    assert code == 0 and [r["verdict"] for r in csv.DictReader(io.StringIO(out))] == ["invalid", "right"]


# --- results open safely in a spreadsheet; names print safely ------------------------------------------


def test_csv_cells_that_a_spreadsheet_would_run_are_neutralised(tmp_path, capsys):
    path = tmp_path / "a.jsonl"
    names = ["=HYPERLINK(\"x\")", "+1", "-2", "@SUM(A1)", "\tTAB", "\rCR", "plain"]
    path.write_text(jsonl(*[{**GOOD, "student": n, "answer": "-(-D/k_p)"} for n in names]))
    for out_file in (tmp_path / "r.csv", None):
        args = ["grade", str(path)] + (["--out", str(out_file)] if out_file else [])
        code, out, _ = run(capsys, *args)
        text = out_file.read_text() if out_file else out
        rows = list(csv.DictReader(io.StringIO(text)))
        # a leading tab or carriage return is whitespace, stripped on reading; the rest get a quote
        assert code == 0 and [r["student"] for r in rows] == ["'" + n for n in names[:4]] + ["TAB", "CR", "plain"]
        assert all(not r[c].startswith(grading.FORMULA_STARTS) for r in rows for c in r)
    code, _, _ = run(capsys, "grade", str(path), "--out", str(tmp_path / "r.jsonl"))
    rows = [json.loads(line) for line in (tmp_path / "r.jsonl").read_text().splitlines()]
    assert [r["student"] for r in rows] == names[:4] + ["TAB", "CR", "plain"]  # JSON is data, unchanged


def test_names_in_the_summary_lose_invisible_characters(tmp_path, capsys):
    path = tmp_path / "a.jsonl"
    path.write_text(jsonl({**GOOD, "student": "ev\u202eil\u200b\u2066x\x1b[2J"}))
    code, out, err = run(capsys, "grade", str(path), "--out", str(tmp_path / "r.jsonl"))
    # shown with each invisible character made visible, so that ids that differ by one are told apart
    assert code == 0 and "ev\\u202eil\\u200b\\u2066x\\x1b[2J" in out
    assert not any(ch in out + err for ch in "\u202e\u200b\u2066\x1b")


# --- outputs and executors before any work --------------------------------------------------------------


@pytest.fixture
def answers(tmp_path):
    path = tmp_path / "class.jsonl"
    path.write_text(jsonl(GOOD))
    return path


@pytest.mark.parametrize("out,message", [
    ("", "give a file name"),
    ("afile/x.csv", "is a file, not a folder"),
    ("adir", "is a folder"),
    ("class.jsonl", "is the answers file itself"),
    ("link.jsonl", "is the answers file itself"),
    ("results.xlsx", "give a .csv or a .jsonl"),
])
def test_an_output_that_cannot_be_written_is_refused_first(tmp_path, answers, capsys, no_work, out, message,
                                                           monkeypatch):
    (tmp_path / "afile").write_text("x")
    (tmp_path / "adir").mkdir()
    (tmp_path / "link.jsonl").symlink_to(answers)
    monkeypatch.chdir(tmp_path)
    code, stdout, err = run(capsys, "grade", str(answers), "--out", out)
    assert code == 2 and stdout == "" and message in err


def test_a_read_only_output_folder_is_refused_first(read_only_folder, answers, capsys, no_work):
    code, out, err = run(capsys, "grade", str(answers), "--out", str(read_only_folder / "results.csv"))
    assert code == 2 and "cannot be written" in err


@pytest.mark.parametrize("scheduler", ["not a url", "tcp://", "http://example.org/x", "tcp://host:99999", "a b:1"])
def test_a_scheduler_that_is_not_an_address_is_refused_at_once(answers, capsys, no_work, scheduler):
    pytest.importorskip("dask.distributed")
    start = time.monotonic()
    code, out, err = run(capsys, "grade", str(answers), "--executor", "dask", "--scheduler", scheduler)
    assert code == 2 and out == "" and "not a Dask scheduler address" in err and len(err.splitlines()) == 1
    assert time.monotonic() - start < 5, "refused only after trying to connect"


def test_a_scheduler_that_does_not_answer_is_refused_before_the_work(answers, capsys, no_work):
    pytest.importorskip("dask.distributed")
    code, out, err = run(capsys, "grade", str(answers), "--executor", "dask", "--scheduler", "tcp://127.0.0.1:9")
    assert code == 2 and "no Dask scheduler answers there" in err and len(err.splitlines()) == 1
    assert "nothing listens at 127.0.0.1:9: the connection is refused" in err  # said at once, not after 5 s of retries
    code, _, err = run(capsys, "check", "first-order/p", "--executor", "dask", "--scheduler", "not a url")
    assert code == 2 and "not a Dask scheduler address" in err


# --- several answers files: one per student, graded as one class ------------------------------------


def test_several_answers_files_are_graded_as_one_class_each_message_naming_its_file(tmp_path, capsys):
    ann = write_csv(tmp_path / "ann.csv", list(GOOD), list(GOOD.values()))
    bob = write_csv(tmp_path / "bob.csv", list(GOOD), ["bob", GOOD["claim"], "bound", "D*k_p"],
                    ["bob", "nope/x", "bound", "1"])
    out, figures = tmp_path / "results.csv", tmp_path / "why"
    code, _, err = run(capsys, "grade", str(ann), str(bob), "--out", str(out), "--figures", str(figures), "--jobs", "1")
    assert code == 0, err
    rows = list(csv.DictReader(out.open()))
    assert [(r["student"], r["verdict"]) for r in rows] == [("ann", "right"), ("bob", "wrong"), ("bob", "invalid")]
    assert rows[2]["reason"] == f"{bob} row 2: unknown claim id 'nope/x'"
    assert sorted(p.name for p in figures.iterdir()) == ["bob-row-00001.svg"]  # named after its file and row


def test_several_answers_files_are_refused_when_one_is_given_twice_or_is_an_output(tmp_path, capsys):
    ann = write_csv(tmp_path / "ann.csv", list(GOOD), list(GOOD.values()))
    other = tmp_path / "sub"
    other.mkdir()
    twin = write_csv(other / "ann.csv", list(GOOD), list(GOOD.values()))
    code, out, err = run(capsys, "grade", str(ann), str(tmp_path / "." / "ann.csv"))
    assert code == 2 and out == "" and "given twice" in err
    code, out, err = run(capsys, "grade", str(ann), str(twin), "--out", str(twin))
    assert code == 2 and "is one of the answers files" in err
    code, out, err = run(capsys, "grade", str(ann), str(twin), "--figures", str(tmp_path / "why"))
    assert code == 2 and "two answers files are named 'ann'" in err and not (tmp_path / "why").exists()
