"""The notes folder: nothing a user owns is deleted or lost, modes are kept, an interrupted swap
is repaired, and an output that cannot be written is found before the work."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import stat
import subprocess
import sys
from pathlib import Path

import pytest

from controlproofs import cli, notes, notes_folder
from controlproofs.errors import InputError


def notes_files(pages: dict) -> dict:
    """A build's files (``{path: bytes}``) with the manifest a build writes."""
    files = {path: text.encode() for path, text in pages.items()}
    manifest = {"generator": notes_folder.GENERATOR, "files": {p: hashlib.sha256(b).hexdigest() for p, b in files.items()}}
    return {**files, notes_folder.MANIFEST: json.dumps(manifest).encode()}


def tree(folder: Path) -> dict:
    return {p.relative_to(folder).as_posix(): (p.read_bytes() if p.is_file() else None)
            for p in sorted(folder.rglob("*"))}


def mode(path: Path) -> int:
    return stat.S_IMODE(path.stat().st_mode)


@pytest.fixture
def no_work(monkeypatch):
    """A notes build that fails if it gets as far as collecting: the refusal came first."""
    def boom(*args, **kwargs):
        raise AssertionError("the build started work before refusing its output")

    monkeypatch.setattr(notes, "collect", boom)


def run(capsys, *argv):
    code = cli.main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


# --- a folder that is not ours is never replaced ----------------------------------------------------


def test_a_browser_extension_with_a_manifest_is_refused_and_kept(tmp_path, capsys, no_work):
    ext = tmp_path / "ext"
    (ext / "icons").mkdir(parents=True)
    (ext / "manifest.json").write_text('{"manifest_version": 3}')
    (ext / "background.js").write_text("js")
    before = tree(ext)
    code, out, err = run(capsys, "notes", "--format", "md", "--out", str(ext))
    assert code == 2 and out == "" and "no manifest.json written by controlproofs" in err
    assert tree(ext) == before


@pytest.mark.parametrize("manifest", [
    '{"generator": "controlproofs notes"}',  # no list of files
    '{"generator": "controlproofs notes", "files": {"../outside.txt": "0"}}',  # a path out of the folder
    '{"generator": "controlproofs notes", "files": {"/etc/passwd": "0"}}',
    '{"generator": "something else", "files": {}}',
    '[1, 2]', 'not json', '',
])
def test_a_manifest_that_is_not_a_builds_own_is_not_trusted(tmp_path, manifest, no_work, capsys):
    folder = tmp_path / "site"
    folder.mkdir()
    (folder / "manifest.json").write_text(manifest)
    (folder / "page.html").write_text("mine")
    assert notes_folder.read_manifest(folder) is None
    code, _, err = run(capsys, "notes", "--format", "md", "--out", str(folder))
    assert code == 2 and (folder / "page.html").read_text() == "mine"


@pytest.mark.parametrize("where", ["root", "home", "cwd", "parent of cwd"])
def test_places_no_build_may_replace_are_refused(tmp_path, monkeypatch, capsys, no_work, where):
    (tmp_path / "work" / "deep").mkdir(parents=True)
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    (tmp_path / "home").mkdir()
    monkeypatch.chdir(tmp_path / "work" / "deep")
    target = {"root": "/", "home": str(tmp_path / "home"), "cwd": ".", "parent of cwd": ".."}[where]
    code, out, err = run(capsys, "notes", "--format", "md", "--out", target)
    assert code == 2 and out == "" and "give a folder of its own" in err


def test_check_refuses_a_folder_that_is_not_notes_at_once(tmp_path, capsys, no_work):
    code, _, err = run(capsys, "notes", "--check", "--out", "/")
    assert code == 2 and "root of the file system" in err
    (tmp_path / "plain").mkdir()
    (tmp_path / "plain" / "a.txt").write_text("x")
    code, _, err = run(capsys, "notes", "--check", "--out", str(tmp_path / "plain"))
    assert code == 2 and "holds no notes built by controlproofs" in err
    code, _, err = run(capsys, "notes", "--check", "--out", str(tmp_path / "missing"))
    assert code == 2 and "does not exist" in err


# --- the user's files in notes are kept ------------------------------------------------------------


def test_the_users_files_survive_a_rebuild_and_are_not_differences(tmp_path):
    out = tmp_path / "notes"
    notes_folder.write(notes_files({"index.md": "one", "figures/a.svg": "<svg/>"}), out)
    (out / "CNAME").write_text("notes.example.org\n")
    (out / ".nojekyll").write_text("")
    (out / "figures" / "mine.png").write_bytes(b"png")
    (out / "extra" / "deep").mkdir(parents=True)
    (out / "extra" / "deep" / "x.txt").write_text("x")
    (out / "empty").mkdir()
    (out / "link").symlink_to("CNAME")
    again = notes_files({"index.md": "two", "figures/b.svg": "<svg/>"})
    notes_folder.write(again, out)
    assert (out / "index.md").read_text() == "two"
    assert not (out / "figures" / "a.svg").exists()  # written by the old build, no longer by this one
    assert (out / "CNAME").read_text() == "notes.example.org\n" and (out / ".nojekyll").exists()
    assert (out / "figures" / "mine.png").read_bytes() == b"png"
    assert (out / "extra" / "deep" / "x.txt").read_text() == "x" and (out / "empty").is_dir()
    assert os.readlink(out / "link") == "CNAME"
    assert notes_folder.differences(again, out) == []


def test_a_new_page_that_would_overwrite_a_users_file_is_refused_before_writing(tmp_path):
    out = tmp_path / "notes"
    notes_folder.write(notes_files({"index.md": "one"}), out)
    (out / "new.md").write_text("the user's")
    before = tree(out)
    with pytest.raises(InputError, match="would replace your file 'new.md'"):
        notes_folder.write(notes_files({"index.md": "one", "new.md": "generated"}), out)
    assert tree(out) == before
    assert [p.name for p in tmp_path.iterdir()] == ["notes"]


def test_check_reports_stale_generated_files_but_not_the_users(tmp_path):
    out = tmp_path / "notes"
    notes_folder.write(notes_files({"index.md": "one", "old.md": "old"}), out)
    (out / "mine.txt").write_text("mine")
    diff = notes_folder.differences(notes_files({"index.md": "one"}), out)
    assert ("extra", "old.md") in diff and not any(path == "mine.txt" for _, path in diff)


# --- modes ---------------------------------------------------------------------------------------------


def test_a_replaced_folder_and_files_keep_their_modes(tmp_path):
    out = tmp_path / "notes"
    notes_folder.write(notes_files({"index.md": "one", "figures/a.svg": "x"}), out)
    os.chmod(out, 0o755)
    os.chmod(out / "index.md", 0o640)
    os.chmod(out / "figures", 0o750)
    notes_folder.write(notes_files({"index.md": "two", "figures/a.svg": "y"}), out)
    assert mode(out) == 0o755 and mode(out / "index.md") == 0o640 and mode(out / "figures") == 0o750


def test_new_notes_follow_the_umask(tmp_path):
    script = ("import os, sys; os.umask(0o027); from pathlib import Path; from controlproofs import notes_folder; "
              "sys.path.insert(0, %r); from test_notes_folder import notes_files; "
              "notes_folder.write(notes_files({'index.md': 'x', 'figures/a.svg': 'y'}), Path(%r))"
              % (str(Path(__file__).parent), str(tmp_path / "new")))
    subprocess.run([sys.executable, "-c", script], check=True)
    new = tmp_path / "new"
    assert mode(new) == 0o750 and mode(new / "index.md") == 0o640 and mode(new / "figures") == 0o750


def test_grade_results_follow_the_umask_and_keep_a_replaced_files_mode(tmp_path):
    from controlproofs.files import write_atomic

    out = tmp_path / "results.csv"
    out.write_text("old")
    os.chmod(out, 0o664)
    write_atomic(out, "new")
    assert mode(out) == 0o664 and out.read_text() == "new"
    script = f"import os; os.umask(0o022); from controlproofs.files import write_atomic; write_atomic({str(tmp_path / 'fresh.csv')!r}, 'x')"
    subprocess.run([sys.executable, "-c", script], check=True)
    assert mode(tmp_path / "fresh.csv") == 0o644


# --- an interrupted swap is undone or repaired -------------------------------------------------------


def test_an_interrupt_between_the_two_renames_puts_the_old_notes_back(tmp_path, monkeypatch):
    out = tmp_path / "notes"
    notes_folder.write(notes_files({"index.md": "old"}), out)
    (out / "CNAME").write_text("kept")
    before = tree(out)
    monkeypatch.setattr(notes_folder, "_exchange", lambda a, b: False)  # a system without renameat2
    real = os.replace
    calls = []

    def interrupted(src, dst):
        calls.append((src, dst))
        if len(calls) == 2:  # the new notes into place: interrupted
            raise KeyboardInterrupt
        return real(src, dst)

    monkeypatch.setattr(notes_folder.os, "replace", interrupted)
    with pytest.raises(KeyboardInterrupt):
        notes_folder.write(notes_files({"index.md": "new"}), out)
    monkeypatch.setattr(notes_folder.os, "replace", real)
    assert tree(out) == before


def test_notes_left_in_a_hidden_folder_are_restored_by_the_next_build(tmp_path):
    out = tmp_path / "notes"
    notes_folder.write(notes_files({"index.md": "old"}), out)
    hidden = tmp_path / ".notes.old-abc123"
    hidden.mkdir()
    (hidden / notes_folder.OLD_MARK).write_bytes(b"")  # made by the swap, before it moves the notes
    os.replace(out, hidden / "notes")  # what a kill between the two renames leaves
    (tmp_path / ".notes.partial-xyz").mkdir()
    (tmp_path / ".notes.partial-xyz" / notes_folder.PARTIAL_MARK).write_text("")
    (tmp_path / ".notes.old-users").mkdir()  # not ours: left alone
    (tmp_path / ".notes.old-users" / "x").write_text("x")
    said = []
    notes_folder.validate_out(out, report=said.append)  # before any work
    assert (out / "index.md").read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == [".notes.old-users", "notes"]
    assert len(said) == 2 and "put back the previous notes" in said[0] and "half-written" in said[1]


def test_a_users_own_backup_of_the_notes_beside_them_is_never_recovered(tmp_path, capsys):
    """A hidden folder named as the swap names its own, holding notes of ours, but made by the
    user (no mark of ours inside): the next build neither deletes it nor moves it back."""
    out = tmp_path / "notes"
    notes_folder.write(notes_files({"index.md": "old"}), out)
    backup = tmp_path / ".notes.old-mybackup"
    backup.mkdir()
    shutil.copytree(out, backup / "notes")
    partial = tmp_path / ".notes.partial-mine"
    shutil.copytree(out, partial)  # notes of ours, but no build is writing them
    before = {p.name: tree(p) for p in (backup, partial)}
    code, _, err = run(capsys, "notes", "--format", "md", "--out", str(out))
    assert code == 0, err
    assert {p.name: tree(p) for p in (backup, partial)} == before
    assert "notice" not in err  # nothing was recovered, so nothing is said
    shutil.rmtree(out)  # and with the notes gone, the backup is still not taken for them
    notes_folder.validate_out(out)
    assert not out.exists() and tree(backup) == before[backup.name]


def test_the_command_says_what_it_recovered(tmp_path, capsys):
    out = tmp_path / "notes"
    notes_folder.write(notes_files({"index.md": "old"}), out)
    hidden = tmp_path / ".notes.old-k1ll3d"
    hidden.mkdir()
    (hidden / notes_folder.OLD_MARK).write_bytes(b"")
    os.replace(out, hidden / "notes")
    code, _, err = run(capsys, "notes", "--format", "md", "--out", str(out))
    assert code == 0, err
    assert err.count("controlproofs: notice:") == 1 and "put back the previous notes notes/" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes"]


# --- what a build writes and what it keeps ------------------------------------------------------------


def test_a_users_own_pdf_is_kept_by_a_build_that_writes_no_pdf(tmp_path, capsys):
    out = tmp_path / "notes"
    code, _, err = run(capsys, "notes", "--format", "md", "--out", str(out))
    assert code == 0, err
    (out / "notes.pdf").write_bytes(b"%PDF-1.5 the user's own")
    code, _, err = run(capsys, "notes", "--format", "md,html", "--out", str(out))
    assert code == 0, err
    assert (out / "notes.pdf").read_bytes() == b"%PDF-1.5 the user's own"
    assert json.loads((out / "manifest.json").read_text())["unlisted"] == []


def test_a_pdf_the_build_wrote_is_its_own_and_goes_when_no_longer_built(tmp_path):
    out = tmp_path / "notes"
    notes_folder.write(notes_files({"notes.tex": "tex"}), out, pdf=b"%PDF ours")
    assert json.loads((out / "manifest.json").read_text())["unlisted"] == ["notes.pdf"]
    assert "notes.pdf" in notes_folder.owned(out) and notes_folder.user_files(out) == []
    notes_folder.write(notes_files({"index.md": "md only"}), out)
    assert not (out / "notes.pdf").exists()  # stale, and ours
    (out / "notes.pdf").write_bytes(b"%PDF theirs")
    with pytest.raises(InputError, match="would replace your file 'notes.pdf'"):
        notes_folder.write(notes_files({"notes.tex": "tex"}), out, pdf=b"%PDF ours")
    assert (out / "notes.pdf").read_bytes() == b"%PDF theirs"


def test_a_manifest_from_before_unlisted_was_recorded_owns_its_pdf(tmp_path):
    out = tmp_path / "notes"
    out.mkdir()
    for rel, body in {**notes_files({"index.md": "old"}), "notes.pdf": b"%PDF"}.items():
        (out / rel).write_bytes(body)
    assert "unlisted" not in json.loads((out / "manifest.json").read_text())
    assert notes_folder.user_files(out) == []


def test_a_users_private_subfolder_keeps_its_mode(tmp_path):
    out = tmp_path / "notes"
    notes_folder.write(notes_files({"index.md": "one", "figures/a.svg": "x"}), out)
    (out / "private" / "deeper").mkdir(parents=True)
    (out / "private" / "deeper" / "answers.txt").write_text("key")
    (out / "figures" / "mine").mkdir()
    (out / "figures" / "mine" / "sketch.png").write_bytes(b"png")
    os.chmod(out / "private" / "deeper", 0o700)
    os.chmod(out / "private", 0o700)
    os.chmod(out / "figures" / "mine", 0o750)
    os.chmod(out / "private" / "deeper" / "answers.txt", 0o600)
    notes_folder.write(notes_files({"index.md": "two", "figures/a.svg": "y"}), out)
    assert mode(out / "private") == 0o700 and mode(out / "private" / "deeper") == 0o700
    assert mode(out / "figures" / "mine") == 0o750
    assert mode(out / "private" / "deeper" / "answers.txt") == 0o600
    assert (out / "private" / "deeper" / "answers.txt").read_text() == "key"


def test_a_symlinked_out_builds_into_its_target_and_stays_a_link(tmp_path, capsys):
    target = tmp_path / "site" / "notes"
    target.mkdir(parents=True)
    link = tmp_path / "notes"
    link.symlink_to(target)
    for _ in range(2):  # new, then notes built before
        code, _, err = run(capsys, "notes", "--format", "md", "--out", str(link))
        assert code == 0, err
        assert link.is_symlink() and os.readlink(link) == str(target)
        assert (target / "index.md").is_file() and notes_folder.read_manifest(target) is not None
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes", "site"]
    assert sorted(p.name for p in (tmp_path / "site").iterdir()) == ["notes"]
    code, out, err = run(capsys, "notes", "--check", "--format", "md", "--out", str(link))
    assert code == 0 and "up to date" in out, err


@pytest.mark.parametrize("name", notes_folder.FOLDERS)
def test_a_subfolder_of_the_notes_that_is_a_users_link_is_refused_first(tmp_path, capsys, name):
    out = tmp_path / "notes"
    notes_folder.write(notes_files({"index.md": "one", f"{name}/a.txt": "x"}), out)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "keep.txt").write_text("mine")
    shutil.rmtree(out / name)
    (out / name).symlink_to(elsewhere)
    before = tree(out), tree(elsewhere)
    monkey = pytest.MonkeyPatch()
    monkey.setattr(notes, "collect", lambda *a, **k: pytest.fail("the build started work before refusing"))
    try:
        code, _, err = run(capsys, "notes", "--format", "md", "--out", str(out))
    finally:
        monkey.undo()
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert f"{name}/ is a symbolic link" in err
    assert (tree(out), tree(elsewhere)) == before


def test_notes_whose_parent_cannot_be_written_are_refused_first(read_only_parent, capsys, no_work):
    out = read_only_parent / "notes"
    code, _, err = run(capsys, "notes", "--format", "md", "--out", str(out))
    assert code == 2 and len(err.strip().splitlines()) == 1 and "cannot be written" in err
    assert str(read_only_parent) in err


def test_the_cli_build_keeps_a_folders_mode(tmp_path, capsys):
    out = tmp_path / "site"
    out.mkdir()
    os.chmod(out, 0o755)
    code, _, err = run(capsys, "notes", "--format", "md", "--out", str(out))
    assert code == 0, err
    assert mode(out) == 0o755 and mode(out / "index.md") == 0o666 & ~_umask()


def _umask() -> int:
    current = os.umask(0)
    os.umask(current)
    return current


# --- an output that cannot be written is found before the work ---------------------------------------


def _made_read_only(folder: Path):
    """``folder`` made read-only while the test runs (immutable when running as root), else a skip."""
    if os.geteuid() != 0:
        os.chmod(folder, 0o555)
        yield folder
        os.chmod(folder, 0o755)
        return
    if subprocess.run(["chattr", "+i", str(folder)], capture_output=True).returncode != 0:
        pytest.skip("running as root without chattr: no folder is read-only")
    try:
        yield folder
    finally:
        subprocess.run(["chattr", "-i", str(folder)], capture_output=True)


@pytest.fixture
def read_only(tmp_path):
    """A folder nothing can be written in, even by root (an immutable one), else a skip."""
    (tmp_path / "ro").mkdir()
    yield from _made_read_only(tmp_path / "ro")


@pytest.fixture
def read_only_parent(tmp_path):
    """A read-only folder that holds a writable notes folder built before, else a skip."""
    notes_folder.write(notes_files({"index.md": "one"}), tmp_path / "ro" / "notes")
    yield from _made_read_only(tmp_path / "ro")


def test_notes_into_a_folder_that_cannot_be_written_are_refused_first(read_only, capsys, no_work):
    code, out, err = run(capsys, "notes", "--format", "md", "--out", str(read_only / "new"))
    assert code == 2 and out == "" and "cannot be written" in err


def test_notes_under_a_file_are_refused_first(tmp_path, capsys, no_work):
    (tmp_path / "afile").write_text("x")
    code, _, err = run(capsys, "notes", "--format", "md", "--out", str(tmp_path / "afile" / "new"))
    assert code == 2 and "is a file, not a folder" in err
    code, _, err = run(capsys, "notes", "--format", "md", "--out", "")
    assert code == 2 and "give a folder" in err
