"""One's own derivations (--derivations, the entry-point group), the pytest plugin, grading a
class, and the hardening of user files."""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
import textbook

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
sys.path.insert(0, str(ROOT / "benchmarks"))
from class_file import write_class  # noqa: E402
from interpreters import python  # noqa: E402


def cli(*args, cwd=None, env=None, timeout=600):
    proc = python("-m", "controlproofs.cli", *args, cwd=cwd, env=dict(os.environ, **(env or {})), timeout=timeout)
    return proc.returncode, proc.stdout, proc.stderr


# --- the examples through every command -------------------------------------------------------------


EXAMPLE_IDS = ["examples/mass-spring-damper/hurwitz", "examples/mass-spring-damper/constant-load",
               "examples/mass-spring-damper/bounded-load", "examples/pendulum/open-loop", "examples/pendulum/pd-hurwitz"]


def test_the_examples_list_and_derive():
    code, out, err = cli("list", "--derivations", str(EXAMPLES), "--no-lecture")
    assert code == 0 and [line.split()[0] for line in out.splitlines()] == EXAMPLE_IDS, err
    code, out, _ = cli("list", "examples/pendulum", "--derivations", str(EXAMPLES))
    assert code == 0 and len(out.splitlines()) == 2
    code, out, _ = cli("derive", "examples/pendulum/pd-hurwitz", "--derivations", str(EXAMPLES))
    assert code == 0 and "hurwitz = (k_d > 0) & (g < k_p*l)" in out


def test_the_examples_check_simulate_and_draw():
    code, out, err = cli("check", "--derivations", str(EXAMPLES), "--no-lecture")
    assert code == 0 and out.strip().endswith("5 of 5 claims passed"), out + err
    code, out, _ = cli("simulate", "examples/pendulum/pd-hurwitz", "--derivations", str(EXAMPLES),
                       "--param", "k_p=20", "--param", "k_d=4", "--samples", "3")
    assert code == 0 and out.splitlines()[0] == "t,theta,omega,u"
    code, out, _ = cli("figures", "--derivations", str(EXAMPLES), "--no-lecture", "--list")
    assert code == 0 and out.split() == ["examples/mass-spring-damper", "examples/pendulum"]


def test_the_examples_render_notes(tmp_path):
    code, out, err = cli("notes", "--derivations", str(EXAMPLES), "--no-lecture", "--out", str(tmp_path / "n"),
                         "--format", "md,html,ipynb")
    assert code == 0, err
    assert {p.name for p in (tmp_path / "n").glob("*.md")} == {"index.md", "examples--mass-spring-damper.md",
                                                             "examples--pendulum.md"}
    assert "Derivations, checked" in (tmp_path / "n" / "index.md").read_text()
    notebook = json.loads((tmp_path / "n" / "notebooks" / "examples--pendulum.ipynb").read_text())
    assert "cp.add_derivations(" in "".join(notebook["cells"][1]["source"])
    # one's own notes speak of one's own claims: no lecture, no empty audit heading
    for page in (tmp_path / "n").glob("*.*"):
        if page.suffix in (".md", ".html"):
            text = page.read_text()
            for lecture in ("the lecture's form", "Where the lecture is imprecise", "the lecture's claims"):
                assert lecture not in text, (page.name, lecture)
    assert "as stated" in (tmp_path / "n" / "examples--pendulum.md").read_text()
    for page in (tmp_path / "n").glob("*.md"):  # printed as a textbook prints it, as the lecture's are
        assert textbook.page_faults(page.read_text()) == [], page.name


def test_one_topic_of_ones_own_is_one_topic(tmp_path):
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "pendulum.py").write_text((EXAMPLES / "pendulum.py").read_text())
    code, out, err = cli("notes", "--derivations", str(tmp_path / "mine"), "--no-lecture", "--out", str(tmp_path / "n"),
                         "--format", "md")
    assert code == 0, err
    assert ": 1 topic, 2 of 2 claims passed" in out
    assert "1 topic, 2 claims" in (tmp_path / "n" / "index.md").read_text()


def test_a_wrong_example_answer_is_caught():
    code, out, _ = cli("check", "examples/pendulum/pd-hurwitz", "--derivations", str(EXAMPLES),
                       "--answer", "hurwitz=(k_d > 0) & (k_p > 0)")
    assert code == 1 and "WRONG" in out


# --- the registry ------------------------------------------------------------------------------------


def test_a_claim_registered_later_is_visible():
    import sympy as sp

    import controlproofs as cp
    from controlproofs.registry import _BUILDERS

    before = cp.claim_ids()
    x, u, d = sp.symbols("x u d", real=True)
    k = sp.Symbol("k", positive=True)

    @cp.claim("late/registered")
    def late():
        loop = cp.close_loop(cp.Plant((x,), (u + d,), u, d), cp.Law(-k * x, (k,)))
        return cp.make_claim("late/registered", "x' = -k x + d", loop, parameters=[cp.Parameter(k, 1, 2)],
                             quantities=[("x_dot", loop.rate(x), "d - k*x", cp.MatchesTrajectory(x))])

    try:
        assert "late/registered" not in before and cp.claim_ids()[-1] == "late/registered"
        assert cp.check_claim(cp.get_claim("late/registered"), draws=2).passed
    finally:
        del _BUILDERS["late/registered"]
        cp.get_claim.cache_clear()


def test_claims_derived_ahead_a_module_at_a_time_are_the_claims_and_a_failure_is_left_to_get_claim(
        tmp_path, monkeypatch):
    """prebuild derives a module's claims the cache lacks in one bounded child, each as get_claim
    derives it; a claim that fails there is not kept, and get_claim reports it as it always does."""
    import sympy as sp

    import controlproofs as cp
    from controlproofs import limits, registry
    from controlproofs.errors import DerivationError

    monkeypatch.setenv("CONTROLPROOFS_CACHE", str(tmp_path / "cache"))
    x, u, d = sp.symbols("x u d", real=True)
    k = sp.Symbol("k", positive=True)
    built = []

    def make(cid, statement):
        def build():
            built.append(cid)
            loop = cp.close_loop(cp.Plant((x,), (u + d,), u, d), cp.Law(-k * x, (k,)))
            return cp.make_claim(cid, statement, loop, parameters=[cp.Parameter(k, 1, 2)],
                                 quantities=[("x_dot", loop.rate(x), "d - k*x", cp.MatchesTrajectory(x))])
        return build

    ids = ["ahead/one", "ahead/two", "ahead/wrong"]
    registry.claim("ahead/one")(make("ahead/one", "x' = -k x + d"))
    registry.claim("ahead/two")(make("ahead/two", "x' = d - k x"))
    registry.claim("ahead/wrong")(lambda: 42)
    children = []
    bounded = limits.run_bounded
    monkeypatch.setattr(limits, "run_bounded", lambda fn, *a, **kw: children.append(fn.__name__) or bounded(fn, *a, **kw))
    try:
        registry.prebuild(ids)  # a test's claims are one's own: their builders are not run ahead
        assert children == [] and built == []
        own = registry.is_own
        monkeypatch.setattr(registry, "is_own", lambda cid: not cid.startswith("ahead/") and own(cid))
        registry.prebuild(ids)  # as the lecture's
        assert children == ["_build_in_turn"]  # one child for the module's three claims
        assert [registry.cache.claim_path(c, registry.module_of(c)).is_file() for c in ids] == [True, True, False]
        children.clear()
        ahead = [cp.get_claim(c) for c in ids[:2]]
        assert children == [] and built == []  # read from the cache: nothing derived again here
        assert [c.statement for c in ahead] == ["x' = -k x + d", "x' = d - k x"]
        assert ahead[0] == registry._run_builder("ahead/one")  # the claim get_claim derives
        with pytest.raises(DerivationError, match="returned int 42, not a claim"):
            cp.get_claim("ahead/wrong")
        assert children == ["_run_builder"]  # derived alone, and reported as always
    finally:
        for cid in ids:
            del registry._BUILDERS[cid]
        cp.get_claim.cache_clear()


def test_every_derivation_file_of_the_package_is_found():
    from controlproofs.discovery import _package_modules

    files = sorted(p.relative_to(ROOT / "derivations").with_suffix("").as_posix().replace("/", ".")
                   for p in (ROOT / "derivations").rglob("*.py") if p.name != "__init__.py")
    assert sorted(m.removeprefix("controlproofs.derivations.") for m in _package_modules()) == files


def test_bad_claim_ids_are_refused():
    import controlproofs as cp

    for bad in ("", "a//b", "/a", "a b", "../x", 3):
        with pytest.raises(ValueError):
            cp.claim(bad)


def test_a_broken_file_is_reported_with_its_line_and_the_others_still_load(tmp_path):
    (tmp_path / "good.py").write_text(textwrap.dedent('''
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

        @claim("mine/raises")
        def raises():
            return 1 / 0
        '''))
    (tmp_path / "broken.py").write_text('"""Broken."""\nimport sympy\n\ny = undefined_name + 1\n')
    env = {"CONTROLPROOFS_CACHE": str(tmp_path / "cache")}
    code, out, err = cli("check", "--derivations", str(tmp_path), "--no-lecture", env=env)
    assert f"{tmp_path / 'broken.py'}:4: NameError" in err
    assert "passed  mine/good" in out
    assert f"FAILED  mine/raises: could not be derived: mine/raises: its derivation raised at {tmp_path / 'good.py'}:17: " \
           "ZeroDivisionError" in out
    assert code == 2 and "Traceback" not in err  # the user's files: the others checked, and exit 2
    code, out, err = cli("list", "--derivations", str(tmp_path), "--no-lecture", env=env)
    assert code == 2 and "mine/raises  (could not be derived:" in out


def test_a_runaway_derivation_is_stopped_naming_its_step(monkeypatch):
    import sympy as sp

    import controlproofs as cp
    from controlproofs import registry
    from controlproofs.errors import DerivationError

    monkeypatch.setattr(registry, "DERIVE_SECONDS", 1.0)
    y = sp.Symbol("y")
    heavy = sp.Add(*[sp.sin(y * i) ** i for i in range(1, 80)])  # built fast, simplified slowly

    @cp.claim("late/slow")
    def slow():
        return sp.simplify(heavy)

    try:
        with pytest.raises(DerivationError, match=r"deriving late/slow took longer than 1 s; stopped in sympy's "
                                             r"simplify, called by slow"):
            cp.get_claim("late/slow")
    finally:
        del registry._BUILDERS["late/slow"]


def test_derivations_must_be_a_folder_of_python_files(tmp_path):
    assert cli("list", "--derivations", str(tmp_path / "none"))[0] == 2
    assert cli("list", "--derivations", str(tmp_path))[0] == 2
    assert cli("list", "--no-lecture")[0] == 2


def test_list_needs_no_sympy_once_the_cache_is_warm():
    cli("list")
    code = ("import sys; from controlproofs.cli import main; main(['list']); "
            "assert 'sympy' not in sys.modules and 'scipy' not in sys.modules, sorted(sys.modules)")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-500:]
    assert len(proc.stdout.splitlines()) == 44


# --- the pytest plugin ------------------------------------------------------------------------------


def _pytest(tmp_path, *args):
    """pytest as a user runs it on a folder of their own (Hypothesis's plugin, which imports
    Hypothesis at every session's end, left out: nothing here uses it)."""
    proc = python("-m", "pytest", "-p", "no:cacheprovider", "-p", "no:hypothesispytest", "--rootdir", str(tmp_path), *args, cwd=tmp_path, timeout=900)
    return proc.returncode, proc.stdout


def test_pytest_claims_collects_every_claim_by_its_id(tmp_path):
    code, out = _pytest(tmp_path, "--claims", "--collect-only", "-q")
    ids = [line.split("::")[-1] for line in out.splitlines() if "::claims::" in line]
    import controlproofs as cp

    assert ids == list(cp.claim_ids()), out[-2000:]
    code, out = _pytest(tmp_path, "--claims", "-q", "-k", "first-order/p/ or feedforward", "--claims-draws", "2")
    assert code == 0 and "4 passed" in out, out[-2000:]


def test_pytest_claims_dir_runs_the_examples(tmp_path):
    code, out = _pytest(tmp_path, "--claims", "--claims-dir", str(EXAMPLES), "-q", "-k", "examples")
    assert code == 0 and "5 passed" in out, out[-2000:]


def test_a_failed_claim_item_reports_the_verdict(tmp_path):
    (tmp_path / "wrong.py").write_text(textwrap.dedent('''
        """A wrong statement."""
        import sympy as sp
        from controlproofs import Law, MatchesTrajectory, Parameter, Plant, claim, close_loop, make_claim

        x, u, d = sp.symbols("x u d", real=True)
        k = sp.Symbol("k", positive=True)

        @claim("mine/wrong")
        def wrong():
            loop = close_loop(Plant((x,), (u + d,), u, d), Law(-k * x, (k,)))
            return make_claim("mine/wrong", "x' = -2 k x + d", loop, parameters=[Parameter(k, 1, 2)],
                              quantities=[("x_dot", loop.rate(x), "-2*k*x + d", MatchesTrajectory(x))])
        '''))
    code, out = _pytest(tmp_path, "--claims", "--claims-dir", str(tmp_path), "-q", "-k", "mine")
    assert code == 1 and "FAILED  mine/wrong: symbolic refuted, numeric failed" in out, out[-2000:]


def test_the_claim_checker_fixture_varies_seed_and_draws(tmp_path):
    (tmp_path / "test_fixture.py").write_text(textwrap.dedent('''
        def test_seeds(claim_checker):
            verdicts = [claim_checker("first-order/p/ultimate-bound", seed=seed, draws=2) for seed in (0, 1)]
            assert all(v.passed for v in verdicts)
            assert [v.seed for v in verdicts] == [0, 1] and verdicts[0].numeric.draws == 2
        '''))
    code, out = _pytest(tmp_path, "-q", "test_fixture.py")
    assert code == 0 and "1 passed" in out, out[-2000:]



def test_the_plugin_leaves_the_library_as_installed_and_rewrites_a_users_asserts(tmp_path):
    """pytest would rewrite every module of the distribution that declares the plugin; the
    library's are imported as installed, and a user's test still explains its failed assert."""
    (tmp_path / "test_loaders.py").write_text(textwrap.dedent('''
        import sys

        from _pytest.assertion.rewrite import AssertionRewritingHook

        import controlproofs.claims


        def test_the_library_is_imported_as_installed():
            assert not isinstance(sys.modules["controlproofs.claims"].__loader__, AssertionRewritingHook)


        def test_a_users_assert_is_explained():
            values = [1, 2]
            assert sum(values) == 4
        '''))
    code, out = _pytest(tmp_path, "-q", "test_loaders.py")
    assert code == 1 and "1 failed, 1 passed" in out and "where 3 = sum([1, 2])" in out, out[-2000:]

# --- grading a class -------------------------------------------------------------------------------


def test_grade_gives_the_expected_verdict_on_every_row(tmp_path):
    answers = tmp_path / "class.csv"
    expected = write_class(answers, students=40)
    code, out, err = cli("grade", str(answers), "--out", str(tmp_path / "results.jsonl"))
    assert code == 0, err
    results = [json.loads(line) for line in (tmp_path / "results.jsonl").read_text().splitlines()]
    with open(answers, newline="") as f:
        rows = list(csv.DictReader(f))
    assert [(r["student"], r["answer"]) for r in results] == [(r["student"], r["answer"]) for r in rows]
    assert [r["verdict"] for r in results] == expected
    assert set(expected) == {"right", "wrong", "unproved", "invalid"}
    assert all(r["counterexample"] for r in results if r["verdict"] == "wrong")
    assert "student000" in out and "first-order/p/ultimate-bound bound" in out  # the summary, on stdout
    assert "verdict" not in out.splitlines()[0]


def test_grade_reads_json_lines_and_keeps_bad_rows(tmp_path):
    answers = tmp_path / "a.jsonl"
    answers.write_text("\n".join([
        json.dumps({"student": "ann", "claim": "first-order/p/ultimate-bound", "quantity": "bound", "answer": "D/k_p"}),
        "not json",
        json.dumps({"student": "bob", "claim": "first-order/p/ultimate-bound", "quantity": "bound"}),
        json.dumps(["a", "list"]),
        json.dumps({"student": "cat", "claim": "x/y", "quantity": "bound", "answer": "1"}),
    ]) + "\n")
    code, out, err = cli("grade", str(answers))
    assert code == 0
    rows = list(csv.DictReader(out.splitlines()))
    assert [r["verdict"] for r in rows] == ["right", "invalid", "invalid", "invalid", "invalid"]
    assert "row 2: not a JSON object" in rows[1]["reason"] and "row 3: no answer" in rows[2]["reason"]
    assert "ann" in err  # without --out the summary goes to stderr


@pytest.mark.parametrize("args,message", [
    (["nowhere.csv"], "cannot be read"),
    (["class.txt"], "give a .csv or a .jsonl"),
    (["bad.csv"], "the header lacks"),
    (["class.csv", "--out", "results.xlsx"], "give a .csv or a .jsonl"),
    (["class.csv", "--executor", "dask"], "needs --scheduler"),
    (["class.csv", "--out", "class.csv"], "is the answers file itself"),
])
def test_grade_refuses_bad_input(args, message, tmp_path):
    write_class(tmp_path / "class.csv", students=1)
    (tmp_path / "class.txt").write_text("x")
    (tmp_path / "bad.csv").write_text("name,answer\nann,1\n")
    code, out, err = cli("grade", *args, cwd=tmp_path)
    assert code == 2 and message in err and out == "" and len(err.strip().splitlines()) == 1


def test_grade_and_check_on_a_dask_cluster_match_the_local_run(tmp_path):
    pytest.importorskip("dask.distributed", reason="Dask is an optional extra: pip install 'controlproofs[dask]'")
    from dask.distributed import LocalCluster

    answers = tmp_path / "class.csv"
    write_class(answers, students=6)
    local = cli("grade", str(answers), "--out", str(tmp_path / "local.csv"))
    # a free port for the dashboard (None is the default 8787, which a second run on the machine holds)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster:
        remote = cli("grade", str(answers), "--out", str(tmp_path / "dask.csv"), "--executor", "dask",
                     "--scheduler", cluster.scheduler_address)
        check_local = cli("check", "first-order/p", "--json")
        check_dask = cli("check", "first-order/p", "--json", "--executor", "dask", "--scheduler",
                         cluster.scheduler_address)
    assert local[0] == remote[0] == 0, remote[2]
    assert (tmp_path / "local.csv").read_text() == (tmp_path / "dask.csv").read_text()
    assert check_local[0] == check_dask[0] == 0 and json.loads(check_local[1]) == json.loads(check_dask[1])


def test_an_installed_package_offers_derivations_by_entry_point(tmp_path, monkeypatch):
    from importlib import metadata

    import controlproofs as cp
    from controlproofs import discovery, registry

    (tmp_path / "course_pkg_derivations.py").write_text(textwrap.dedent('''
        """A course's derivations, installed as a package."""
        import sympy as sp
        from controlproofs import Law, MatchesTrajectory, Parameter, Plant, claim, close_loop, make_claim

        x, u, d = sp.symbols("x u d", real=True)
        k = sp.Symbol("k", positive=True)

        @claim("course/installed")
        def installed():
            loop = close_loop(Plant((x,), (u + d,), u, d), Law(-k * x, (k,)))
            return make_claim("course/installed", "x' = -k x + d", loop, parameters=[Parameter(k, 1, 2)],
                              quantities=[("x_dot", loop.rate(x), "-k*x + d", MatchesTrajectory(x))])
        '''))
    monkeypatch.syspath_prepend(str(tmp_path))
    point = metadata.EntryPoint("course", "course_pkg_derivations", discovery.ENTRY_POINT_GROUP)
    real = metadata.entry_points
    monkeypatch.setattr(metadata, "entry_points",
                        lambda **kw: [point] if kw.get("group") == discovery.ENTRY_POINT_GROUP else real(**kw))
    discovery.sources_changed()
    try:
        assert "course/installed" in cp.claim_ids()
        assert cp.check_claim(cp.get_claim("course/installed"), draws=2).passed
    finally:
        monkeypatch.undo()
        registry._BUILDERS.pop("course/installed", None)
        discovery.sources_changed()
