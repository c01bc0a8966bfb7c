"""Grading loses nothing and ignores nothing: a file of each student's own, no output that is an input
or another output, a rubric's mistakes named by row, one results.json per student, students keyed by
their exact id, and output names found wanting before any work."""

from __future__ import annotations

import json

import pytest

from controlproofs import cli, grading

BOUND = ("first-order/p/ultimate-bound", "bound")


def run(capsys, *argv):
    code = cli.main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def answers(tmp_path, students, answer="D/k_p", name="class.jsonl"):
    path = tmp_path / name
    path.write_text("".join(json.dumps({"student": s, "claim": BOUND[0], "quantity": BOUND[1], "answer": answer},
                                       ensure_ascii=False) + "\n" for s in students), encoding="utf-8")
    return path


# --- every student a file of their own ---------------------------------------------------------------


@pytest.mark.parametrize("pair", [("a b", "a_b"), ("José", "Josú"), ("张三", "李四"), ("ann", "ann\u200b")])
def test_gradescope_files_never_collide(tmp_path, capsys, pair):
    code, _, _ = run(capsys, "grade", str(answers(tmp_path, pair)), "--format", "gradescope", "--out",
                     str(tmp_path / "out"))
    files = json.loads((tmp_path / "out" / grading.STUDENTS_MAP).read_text(encoding="utf-8"))["files"]
    assert code == 0 and sorted(files.values()) == sorted(pair) and len(set(files)) == 2
    for name in files:
        assert json.loads((tmp_path / "out" / name).read_text())["tests"][0]["name"] == " ".join(BOUND)


def test_a_long_name_gets_a_file_and_a_file_of_the_user_s_is_kept(tmp_path, capsys, no_work):
    long_name = "x" * 300
    out = tmp_path / "out"
    out.mkdir()
    theirs = out / grading.student_file(long_name)
    theirs.write_text("mine")
    code, stdout, err = run(capsys, "grade", str(answers(tmp_path, [long_name])), "--format", "gradescope",
                            "--out", str(out))
    assert code == 2 and "is not a results file of ours" in err and theirs.read_text() == "mine"
    assert len(grading.student_file(long_name)) < 80


def test_a_long_name_is_written_and_a_second_run_replaces_only_its_own(tmp_path, capsys):
    path = answers(tmp_path, ["x" * 300, "bob"])
    out = tmp_path / "out"
    for _ in range(2):
        code, _, _ = run(capsys, "grade", str(path), "--format", "gradescope", "--out", str(out))
        assert code == 0
    assert sorted(p.name for p in out.iterdir()) == sorted([grading.STUDENTS_MAP, grading.student_file("x" * 300),
                                                            grading.student_file("bob")])


def test_a_map_that_is_not_ours_is_kept(tmp_path, capsys, no_work):
    out = tmp_path / "out"
    out.mkdir()
    (out / grading.STUDENTS_MAP).write_text('{"mine": true}')
    code, _, err = run(capsys, "grade", str(answers(tmp_path, ["ann"])), "--format", "gradescope", "--out", str(out))
    assert code == 2 and "did not write" in err and (out / grading.STUDENTS_MAP).read_text() == '{"mine": true}'


def test_several_students_into_one_results_file_is_refused_before_the_work(tmp_path, capsys, no_work):
    code, out, err = run(capsys, "grade", str(answers(tmp_path, ["ann", "bob"])), "--format", "gradescope", "--out",
                         str(tmp_path / "results.json"))
    assert code == 2 and out == "" and "2 students" in err and not (tmp_path / "results.json").exists()


def test_a_read_only_parent_is_refused_before_the_work(tmp_path, read_only_folder, capsys, no_work):
    code, _, err = run(capsys, "grade", str(answers(tmp_path, ["ann"])), "--format", "gradescope", "--out",
                       str(read_only_folder / "out"))
    assert code == 2 and "cannot be written" in err


# --- no output is an input or another output -----------------------------------------------------------


def test_the_rubric_is_never_the_output(tmp_path, capsys, no_work):
    rubric = tmp_path / "rubric.csv"
    rubric.write_text("claim,quantity,weight\nfirst-order/p/ultimate-bound,bound,2\n")
    code, _, err = run(capsys, "grade", str(answers(tmp_path, ["ann"])), "--weights", str(rubric), "--out", str(rubric))
    assert code == 2 and "is also --weights" in err and rubric.read_text().endswith(",2\n")


def test_figures_and_results_are_apart(tmp_path, capsys, no_work):
    both = tmp_path / "both"
    code, _, err = run(capsys, "grade", str(answers(tmp_path, ["ann"])), "--figures", str(both), "--out", str(both))
    assert code == 2 and "is also --figures" in err
    link = tmp_path / "link.csv"
    link.symlink_to(tmp_path / "class.jsonl")
    code, _, err = run(capsys, "grade", str(tmp_path / "class.jsonl"), "--weights", str(link))
    assert code == 2 and "is also --weights" in err or "is the answers file itself" in err


# --- a rubric's mistakes are errors naming the row ------------------------------------------------------


@pytest.mark.parametrize("text,message", [
    ("claim,quantity,weight\nfirst-order/p/ultimate-bound,bonud,1\n", "row 1: first-order/p/ultimate-bound has no "
     "quantity 'bonud'; did you mean 'bound'?"),
    ("claim,quantity,weight\nfirst-order/p,bound,1\n", "row 1: 'first-order/p' is a prefix of 3 claims"),
    ("claim,quantity,weight\nfirst-order/q/ultimate-bound,bound,1\n", "unknown claim 'first-order/q/ultimate-bound'"),
    ("claim,quantity,weight\nfirst-order/p/ultimate-bound,bound,1\nfirst-order/p/ultimate-bound,bound,2\n",
     "row 2: first-order/p/ultimate-bound bound is already given in row 1"),
    ("claim,quantity,weight,weight\nfirst-order/p/ultimate-bound,bound,1,2\n", "names the column 'weight' twice"),
    ('claim,quantity,weight\nfirst-order/p/ultimate-bound,"bound,1\n', "line 2: a quoted field opened there is never "
     "closed"),
    ("claim,quantity,weight\nfirst-order/p/ultimate-bound,bound,inf\n", "weight 'inf' is not a finite number"),
    ("claim,quantity,weight\nfirst-order/p/ultimate-bound,bound,1e400\n", "weight '1e400' is not a finite number"),
    ("claim,quantity,weight\nfirst-order/p/ultimate-bound,bound,1e300\n", "weight '1e300' must lie from 0 to 1e+06"),
    ("claim,quantity,weight\nfirst-order/p/ultimate-bound,bound,nan\n", "weight 'nan' is not a finite number"),
    ("claim,quantity,wieght\nfirst-order/p/ultimate-bound,bound,1\n", "unknown column 'wieght'"),
    ("claim,quantity,feedback\nfirst-order/p/ultimate-bound,bound,everything\n", "feedback 'everything': one of"),
])
def test_a_rubric_mistake_is_an_error_naming_the_row(tmp_path, capsys, no_work, text, message):
    rubric = tmp_path / "rubric.csv"
    rubric.write_text(text)
    code, out, err = run(capsys, "grade", str(answers(tmp_path, ["ann"])), "--weights", str(rubric))
    assert code == 2 and out == "" and message in err, err


def test_a_json_rubric_names_its_mistakes_too(tmp_path, capsys, no_work):
    rubric = tmp_path / "rubric.jsonl"
    rubric.write_text('{"claim": "first-order/p/ultimate-bound", "quantity": "bound", "weight": 1, "weight": 2}\n')
    code, _, err = run(capsys, "grade", str(answers(tmp_path, ["ann"])), "--weights", str(rubric))
    assert code == 2 and "row 1 names the key 'weight' twice" in err


def test_scores_stay_finite_json(tmp_path, capsys):
    rubric = tmp_path / "rubric.csv"
    rubric.write_text("claim,quantity,weight\nfirst-order/p/ultimate-bound,bound,1000000\n")
    code, _, _ = run(capsys, "grade", str(answers(tmp_path, ["ann"])), "--weights", str(rubric), "--format",
                     "gradescope", "--out", str(tmp_path / "r.json"))
    text = (tmp_path / "r.json").read_text()
    assert code == 0 and "Infinity" not in text and json.loads(text)["score"] == 1e6


# --- students keyed by their exact id -------------------------------------------------------------------


def test_names_that_differ_by_invisible_characters_are_seven_rows(tmp_path, capsys):
    names = ["ab", "ab\u200b", "a\u200bb", "ab\u202e", "ab\u2066", "\u200eab", "ab\ufeff"]
    code, out, _ = run(capsys, "grade", str(answers(tmp_path, names)), "--out", str(tmp_path / "r.csv"))
    student_rows = [line for line in out.splitlines() if line.startswith(("ab", "a\\", "\\u"))]
    assert code == 0 and len(student_rows) == 7
    assert not any(ch in out for ch in "\u200b\u202e\u2066\u200e\ufeff")


def test_bidi_marks_do_not_stay_raw_in_the_csv_on_stdout(tmp_path, capsys):
    code, out, _ = run(capsys, "grade", str(answers(tmp_path, ["\u200fann\u200e", "\u061cbob"])))
    assert code == 0 and not any(ch in out for ch in "\u200e\u200f\u061c") and "\\u200f" in out
