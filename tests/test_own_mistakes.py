"""Derivations of one's own: their mistakes are reported as theirs (file and line, exit 2), the
other files still load and are checked, nothing hangs, and their cache never evicts the
lecture's. The pytest plugin and the testing API name what is wrong with their arguments."""

from __future__ import annotations

import os
import sys
import textwrap
import time
from pathlib import Path

import pytest
import sympy as sp
from interpreters import python

ROOT = Path(__file__).resolve().parent.parent

GOOD = textwrap.dedent('''
    """A good one."""
    import sympy as sp
    from controlproofs import Law, MatchesTrajectory, Parameter, Plant, claim, close_loop, make_claim

    x, u, d = sp.symbols("x u d", real=True)
    k = sp.Symbol("k", positive=True)

    @claim("mine/good")
    def good():
        loop = close_loop(Plant((x,), (u + d,), u, d), Law(-k * x, (k,)))
        return make_claim("mine/good", "x' = -k x + d", loop, parameters=[Parameter(k, 1, 2)],
                          quantities=[("x_dot", loop.rate(x), "-k*x + d", MatchesTrajectory(x))])
    ''')


def cli(*args, env=None, timeout=600, cwd=None):
    proc = python("-m", "controlproofs.cli", *args,
                          env=dict(os.environ, **(env or {})), timeout=timeout, cwd=cwd)
    return proc.returncode, proc.stdout, proc.stderr


def folder_with(tmp_path, name: str, files: dict) -> Path:
    folder = tmp_path / name
    folder.mkdir()
    (folder / "good.py").write_text(GOOD)
    for file, text in files.items():
        (folder / file).write_text(textwrap.dedent(text))
    return folder


@pytest.fixture
def sources():
    """Derivation folders loaded in this process, forgotten afterwards."""
    from controlproofs import discovery, registry

    saved = (list(discovery._FOLDERS), dict(discovery._LECTURE), dict(discovery._LOADED), dict(registry._BUILDERS))
    yield discovery
    discovery._FOLDERS[:] = saved[0]
    discovery._LECTURE.clear()
    discovery._LECTURE.update(saved[1])
    discovery._LOADED.clear()
    discovery._LOADED.update(saved[2])
    registry._BUILDERS.clear()
    registry._BUILDERS.update(saved[3])
    registry.get_claim.cache_clear()
    discovery.sources_changed()


# --- what a derivation function returns, raises or calls ----------------------------------------------


@pytest.mark.parametrize("body,message", [
    ("return 42", "returned int 42, not a claim"),
    ("return None", "returned NoneType None, not a claim"),
    ("return get_claim('mine/good')", "made the claim 'mine/good'; give make_claim the id 'mine/bad'"),
    ("import sys; sys.exit(0)", "called sys.exit(0)"),
    ("raise SystemExit(3)", "called sys.exit(3)"),
    ("return 1/0", "its derivation raised at"),
])
def test_a_derivation_that_does_not_give_its_claim_is_the_users_error(tmp_path, body, message):
    folder = folder_with(tmp_path, "mine", {"bad.py": f'''
        from controlproofs import claim, get_claim

        @claim("mine/bad")
        def bad():
            {body}
        '''})
    code, out, err = cli("check", "--derivations", str(folder), "--no-lecture",
                         env={"CONTROLPROOFS_CACHE": str(tmp_path / "cache")})
    assert code == 2 and "Traceback" not in err, out + err
    assert "passed  mine/good" in out  # the others are still checked
    line = next(line for line in out.splitlines() if "mine/bad" in line)
    assert message in line and f"{folder / 'bad.py'}:" in line


@pytest.mark.parametrize("files,where,message", [
    ({"__init__.py": 'raise RuntimeError("init fails")\n'}, "__init__.py:1", "RuntimeError: init fails"),
    ({"__init__.py": "def (:\n"}, "__init__.py:1", "SyntaxError"),
    ({"bad.py": "import sys\nsys.exit(0)\n"}, "bad.py:2", "called sys.exit(0) while loading"),
    ({"bad.py": "x = 1\nraise KeyError('k')\n"}, "bad.py:2", "KeyError"),
    ({"bad.py": "import os\nos._exit(0)\n"}, "bad.py", "ended the process that ran it"),
    ({"twice.py": "from controlproofs import claim\n\n@claim('mine/good')\ndef again():\n    return None\n"},
     "twice.py:3", "claim mine/good is built twice: by"),
])
def test_a_file_that_does_not_load_is_named_and_the_others_are_checked(tmp_path, files, where, message):
    folder = folder_with(tmp_path, "mine", files)
    code, out, err = cli("check", "--derivations", str(folder), "--no-lecture",
                         env={"CONTROLPROOFS_CACHE": str(tmp_path / "cache")})
    assert code == 2 and "Traceback" not in err, out + err
    assert "passed  mine/good" in out and "1 of 1 claims passed" in out
    warning = next(line for line in err.splitlines() if "failed to load" in line)
    assert f"{folder}/{where}" in warning and message in warning
    assert "registry.py" not in warning and "discovery.py" not in warning


def test_a_duplicate_id_names_both_files_and_lines(tmp_path):
    folder = folder_with(tmp_path, "mine", {"twice.py": "from controlproofs import claim\n\n\n@claim('mine/good')\n"
                                                        "def again():\n    return None\n"})
    _, _, err = cli("list", "--derivations", str(folder), "--no-lecture",
                    env={"CONTROLPROOFS_CACHE": str(tmp_path / "cache")})
    assert f"by {folder / 'twice.py'}:4 and before by {folder / 'good.py'}:9" in err


def test_a_file_whose_import_never_ends_is_stopped_and_named(tmp_path, sources, monkeypatch):
    monkeypatch.setattr(sources, "IMPORT_SECONDS", 1.0)
    folder = folder_with(tmp_path, "mine", {"spin.py": "while True:\n    pass\n",
                                            "swallow.py": '''
        def busy():
            while True:
                sum(range(1000))
        while True:
            try:
                busy()
            except BaseException:
                pass
        '''})
    sources.add_derivations(folder, lecture=False)
    errors = {Path(e.where.split(":")[0]).name: e.message for e in sources.load_errors()}
    assert "took longer than 1 s" in errors["spin.py"] and "spin.py:1" in errors["spin.py"]
    assert "killed" in errors["swallow.py"] and "swallow.py" in errors["swallow.py"]
    from controlproofs.registry import claim_ids

    assert claim_ids() == ("mine/good",)


def test_three_derivation_folders_keep_the_lectures_cache(tmp_path):
    cache = tmp_path / "cache"
    env = {"CONTROLPROOFS_CACHE": str(cache)}
    assert cli("derive", "first-order/p/closed-loop", env=env)[0] == 0  # the lecture's cache, begun
    lecture = [p for p in cache.iterdir() if len(p.name) == 20]
    assert len(lecture) == 1 and (lecture[0] / "first-order--p--closed-loop.pickle").is_file()
    for i in range(4):
        folder = tmp_path / f"course{i}"
        folder.mkdir()
        (folder / "good.py").write_text(GOOD.replace("mine/good", f"course{i}/good"))
        assert cli("list", "--derivations", str(folder), "--no-lecture", env=env)[0] == 0
    assert (lecture[0] / "first-order--p--closed-loop.pickle").is_file()  # not evicted
    assert len([p for p in cache.iterdir() if p.name.startswith("own-")]) == 4


# --- internal names never collide with the user's ---------------------------------------------------


def test_the_bound_analysis_never_reuses_a_plants_names():
    """A motor J w' = -b w + K u + d under P: its friction b and gain K are not the analysis's b."""
    from controlproofs import Law, Plant, bound_ultimate, bound_ultimate_lyapunov, close_loop

    w, u, d = sp.symbols("w u d", real=True)
    J, b, K, k_p, D, mu, a, r = sp.symbols("J b K k_p D mu a r", positive=True)
    loop = close_loop(Plant((w,), ((-b * w + K * u + d) / J,), u, d, (J, b, K, a, r)), Law(-k_p * w, (k_p,)))
    exact = bound_ultimate(loop, D)
    lyapunov = bound_ultimate_lyapunov(loop, D, mu)
    user = {"w", "d", "J", "b", "K", "k_p", "D", "a", "r", "mu"}
    for step in exact.steps + lyapunov.steps:
        if step.expr is None:
            continue
        defined = [e.lhs for e in (step.expr if isinstance(step.expr, sp.Tuple) else [step.expr])
                   if isinstance(e, sp.Eq) and isinstance(e.lhs, sp.Symbol)]
        assert not {x.name for x in defined} & user, step
    assert sp.simplify(exact["bound"] - D / (K * k_p + b)) == 0
    assert "a_1" in exact.steps[0].text and "b_1" in exact.steps[0].text and "$w' = " in exact.steps[0].text


def test_the_reduction_layer_variable_avoids_a_plants_g():
    from controlproofs import Law, Plant, close_loop, reduce_singular_perturbation

    x1, x2, u, d = sp.symbols("x1 x2 u d", real=True)
    g, tau, k = sp.symbols("g tau k", positive=True)
    loop = close_loop(Plant((x1, x2), (x2, u + d - g * x1), u, d, (g,)), Law(-(x1 + x2) / tau, (tau,)))
    reduced = reduce_singular_perturbation(loop, tau)
    assert "boundary_layer" in reduced.quantities
    names = {x.name for x in reduced["boundary_layer"].free_symbols}
    assert "g_1" in names and names.isdisjoint({"g"} - {"g"}) and reduced["boundary_layer"].has(sp.Symbol("g_1", real=True))


# --- the pytest plugin ------------------------------------------------------------------------------------


def _pytest(tmp_path, *args):
    proc = python("-m", "pytest", "-p", "no:cacheprovider", "-p", "no:hypothesispytest", *args, cwd=tmp_path, timeout=600, env=dict(os.environ, CONTROLPROOFS_CACHE=str(tmp_path / "c")))
    return proc.returncode, proc.stdout + proc.stderr


@pytest.mark.parametrize("args,message", [
    (["--claims", "--claims-dir", "/nonexistent"], "--claims-dir '/nonexistent': not a folder"),
    (["--claims", "--claims-draws", "0"], "--claims-draws 0: must be from 1 to 200"),
    (["--claims", "--claims-seed", "-5"], "--claims-seed -5: must be a whole number"),
])
def test_bad_plugin_options_are_usage_errors_naming_them(tmp_path, args, message):
    code, out = _pytest(tmp_path, *args)
    assert code == 4 and message in out and "INTERNALERROR" not in out and "Traceback" not in out, out[-3000:]


def test_a_claims_dir_whose_init_raises_is_a_usage_error(tmp_path):
    folder = folder_with(tmp_path, "mine", {"__init__.py": "raise RuntimeError('init fails')\n"})
    code, out = _pytest(tmp_path, "--claims", "--claims-dir", str(folder))
    assert code == 4 and "its __init__.py does not load" in out and "init fails" in out and "INTERNALERROR" not in out


def test_a_file_that_does_not_load_is_a_failing_item(tmp_path):
    folder = folder_with(tmp_path, "mine", {"broken.py": "y = undefined_name\n"})
    code, out = _pytest(tmp_path, "--claims", "--claims-dir", str(folder), "-q", "-k", "mine or load")
    assert code == 1 and "1 failed, 1 passed" in out and "broken.py:1: NameError" in out, out[-3000:]


def test_a_failed_teaching_assertion_shows_its_message_not_the_librarys_frames(tmp_path):
    (tmp_path / "test_course.py").write_text(textwrap.dedent('''
        from controlproofs.testing import assert_answer

        def test_bound():
            assert_answer("first-order/p/ultimate-bound", "bound", "D/(2*k_p)", draws=2)
        '''))
    code, out = _pytest(tmp_path, "-q", "test_course.py")
    assert code == 1 and "ClaimFailure: first-order/p/ultimate-bound: the answer bound = D/(2*k_p) is WRONG" in out
    assert "testing.py" not in out and "lines = " not in out and "_fail(" not in out, out[-3000:]


# --- the testing API names a wrong argument ---------------------------------------------------------------


@pytest.fixture(scope="module")
def p_loop():
    import controlproofs as cp

    return cp.get_claim("first-order/p/ultimate-bound").loop


@pytest.mark.parametrize("call,error,message", [
    (lambda loop, t: t.assert_claim(["first-order/p/closed-loop"]), TypeError, "cid: a claim id"),
    (lambda loop, t: t.assert_claim(3), TypeError, "cid: a claim id"),
    (lambda loop, t: t.assert_claim("first-order/p/closed-loop", k_p="2"), TypeError, "fixed parameters['k_p']"),
    (lambda loop, t: t.assert_answer("first-order/p/ultimate-bound", ["bound"], "D/k_p"), TypeError, "quantity: text"),
    (lambda loop, t: t.assert_answer("first-order/p/ultimate-bound", "bound", ["D/k_p"]), TypeError, "expr: text"),
    (lambda loop, t: t.assert_bound(loop, "v", "D/k_p", {"k_p": 2.0, "D": 0.5}, "DD"), TypeError,
     "disturbances: a list of disturbances"),
    (lambda loop, t: t.assert_bound(loop, "v", "D/k_p", {"k_p": 2.0, "D": 0.5}, []), ValueError, "give at least one"),
    (lambda loop, t: t.assert_bound(loop, "x", "D/k_p", {"k_p": 2.0, "D": 0.5}, ["D"]), ValueError, "state: one of v"),
    (lambda loop, t: t.assert_bound(loop, "v", "D/k_p", [("k_p", 2.0)], ["D"]), TypeError, "params: a mapping"),
    (lambda loop, t: t.assert_bound(loop, "v", "D/k_p", {"k_p": float("nan")}, ["D"]), TypeError, "a finite number"),
    (lambda loop, t: t.assert_bound(loop, "v", "__import__('os')", {"k_p": 2.0, "D": 0.5}, ["D"]), Exception,
     "not an allowed function"),
    (lambda loop, t: t.assert_bound("first-order/p", "v", "D/k_p", {"k_p": 2.0}, ["D"]), TypeError, "loop: a ClosedLoop"),
    (lambda loop, t: t.assert_trajectory(loop, "v_0*exp(-k_p*t)", "k_p=2"), TypeError, "params: a mapping"),
    (lambda loop, t: t.assert_trajectory(loop, "v_0*exp(-k_p*t)", {"k_p": 1.5}, [("v", 2.0)]), TypeError, "x0: a mapping"),
    (lambda loop, t: t.assert_equivalent(["x"], "x"), TypeError, "a: a SymPy expression or text"),
])
def test_the_testing_api_names_the_wrong_argument(p_loop, call, error, message):
    from controlproofs import testing

    with pytest.raises(error, match=__import__("re").escape(message)):
        call(p_loop, testing)


def test_a_bound_given_as_a_string_of_one_disturbance_is_not_iterated(p_loop):
    """'DD' once passed, iterated as the disturbances 'D' and 'D'."""
    from controlproofs import testing

    with pytest.raises(TypeError, match="wrap one in a list"):
        testing.assert_bound(p_loop, "v", "D/k_p", {"k_p": 2.0, "D": 0.5}, "D")


def _gone(pid: int) -> bool:
    """Whether ``pid`` has ended (a zombie no one reaps has ended too)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] in ("Z", "X")
    except FileNotFoundError:
        return True


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("how", ["fork", "subprocess"])
def test_a_builder_that_forks_is_built_at_once_and_leaves_no_process_behind(tmp_path, sources, how):
    started = tmp_path / "started"
    spawn = ("pid = os.fork()\n            if pid == 0:\n                time.sleep(300)\n                os._exit(0)"
             if how == "fork" else "pid = subprocess.Popen(['sleep', '300']).pid")
    folder = folder_with(tmp_path, "mine", {"forks.py": f'''
        import os, subprocess, time
        import sympy as sp
        from controlproofs import Law, MatchesTrajectory, Parameter, Plant, claim, close_loop, make_claim

        @claim("mine/forks")
        def forks():
            {spawn}
            open({str(started)!r}, "w").write(str(pid))
            x, u, d = sp.symbols("x u d", real=True)
            k = sp.Symbol("k", positive=True)
            loop = close_loop(Plant((x,), (u + d,), u, d), Law(-k * x, (k,)))
            return make_claim("mine/forks", "x' = -k x + d", loop, parameters=[Parameter(k, 1, 2)],
                              quantities=[("x_dot", loop.rate(x), "-k*x + d", MatchesTrajectory(x))])
        '''})
    sources.add_derivations(folder, lecture=False)
    assert not sources.load_errors()
    from controlproofs.registry import get_claim

    assert get_claim("mine/forks").id == "mine/forks"  # built, not waited out to a time limit
    pid, waited = int(started.read_text()), time.monotonic()
    while not _gone(pid) and time.monotonic() - waited < 120:  # SIGKILL is sent; wait for it to land
        time.sleep(0.05)
    assert _gone(pid)


def test_a_warm_list_of_ones_own_imports_nothing_and_still_names_the_broken_file(tmp_path):
    marker = tmp_path / "imported"
    folder = folder_with(tmp_path, "mine", {"bad.py": "raise KeyError('oops')\n",
                                            "mark.py": f"open({str(marker)!r}, 'a').write('x')\n"})
    env = {"CONTROLPROOFS_CACHE": str(tmp_path / "cache")}
    first = cli("list", "--derivations", str(folder), "--no-lecture", env=env)
    assert first[0] == 2 and "mine/good" in first[1] and "bad.py:1" in first[2] and marker.exists()
    marker.unlink()
    second = cli("list", "--derivations", str(folder), "--no-lecture", env=env)
    assert second == first and not marker.exists()  # the same answer, from the cache
    (folder / "good.py").write_text(GOOD.replace("x' = -k x + d", "x' = d - k x"))
    third = cli("list", "--derivations", str(folder), "--no-lecture", env=env)
    assert third[0] == 2 and "x' = d - k x" in third[1] and marker.exists()  # an edit is seen at once


def _built_marking(cid: str, marker: Path, extra: str = "") -> str:
    return f'''
import sympy as sp
from controlproofs import Law, MatchesTrajectory, Parameter, Plant, claim, close_loop, make_claim
{extra}

@claim("{cid}")
def build():
    open({str(marker)!r}, "a").write("x")
    x, u, d = sp.symbols("x u d", real=True)
    k = sp.Symbol("k", positive=True)
    loop = close_loop(Plant((x,), (u + d,), u, d), Law(-k * x, (k,)))
    return make_claim("{cid}", "x' = -k x + d", loop, parameters=[Parameter(k, 1, 2)],
                      quantities=[("x_dot", loop.rate(x), "-k*x + d", MatchesTrajectory(x))])
'''


def test_an_edit_of_one_file_derives_only_its_claims_and_those_that_import_it(tmp_path):
    marks = {name: tmp_path / f"built-{name}" for name in ("a", "b")}
    folder = tmp_path / "mine"
    folder.mkdir()
    (folder / "helper.py").write_text("GAIN = 1\n")
    (folder / "a.py").write_text(_built_marking("mine/a", marks["a"]))
    (folder / "b.py").write_text(_built_marking("mine/b", marks["b"], "from .helper import GAIN"))
    env = {"CONTROLPROOFS_CACHE": str(tmp_path / "cache")}
    args = ("check", "--derivations", str(folder), "--no-lecture", "--draws", "1")
    assert cli(*args, env=env)[0] == 0 and all(m.exists() for m in marks.values())

    def rebuilt_after(edit) -> set:
        for m in marks.values():
            m.unlink(missing_ok=True)
        edit()
        assert cli(*args, env=env)[0] == 0
        return {name for name, m in marks.items() if m.exists()}

    assert rebuilt_after(lambda: None) == set()  # warm: nothing derived
    assert rebuilt_after(lambda: (folder / "a.py").write_text((folder / "a.py").read_text() + "\n# edited\n")) == {"a"}
    assert rebuilt_after(lambda: (folder / "helper.py").write_text("GAIN = 2\n")) == {"b"}
