"""``check`` gives again the verdict of an identical check of the same sources that passed, and
checks anew whatever changed, failed or was left undecided."""

from __future__ import annotations

import json
import os
import textwrap

import pytest

from interpreters import python

CLAIM = '''
import sympy as sp
from controlproofs import Law, MatchesTrajectory, Parameter, Plant, claim, close_loop, make_claim

x, u, d = sp.symbols("x u d", real=True)
k = sp.Symbol("k", positive=True)


@claim("mine/{name}")
def build():
    loop = close_loop(Plant((x,), (u + d,), u, d), Law(-{gain} * x, (k,)))
    return make_claim("mine/{name}", "x' = -{gain} x + d", loop, parameters=[Parameter(k, 1, 2)],
                      quantities=[("x_dot", loop.rate(x), "{claimed}", MatchesTrajectory(x))])
'''


def write(folder, name: str, gain: str = "k", claimed: str = "-k*x + d") -> None:
    (folder / f"{name}.py").write_text(textwrap.dedent(CLAIM.format(name=name, gain=gain, claimed=claimed)))


@pytest.fixture
def pack(tmp_path, monkeypatch):
    """A folder of two claims, checked with the reuse on and a cache of the test's own."""
    monkeypatch.delenv("CONTROLPROOFS_REUSE")
    folder = tmp_path / "mine"
    folder.mkdir()
    write(folder, "one")
    write(folder, "two")
    return folder


def check(pack, *args, env=None):
    env = dict(os.environ, CONTROLPROOFS_CACHE=str(pack.parent / "cache"), **(env or {}))
    proc = python("-m", "controlproofs.cli", "check", "--derivations", pack, "--no-lecture", "--json", *args, env=env,
                  timeout=600)
    assert proc.returncode in (0, 1), proc.stderr
    report = json.loads(proc.stdout)
    return proc.returncode, {c["id"]: c for c in report["claims"]}, report["summary"]


def test_an_identical_check_gives_the_verdict_again_and_fresh_checks_anew(pack):
    code, first, summary = check(pack)
    assert code == 0 and summary["reused"] == 0 and not any(c.get("reused") for c in first.values())
    code, again, summary = check(pack)
    assert code == 0 and summary["reused"] == 2
    assert all(c.pop("reused") is True for c in again.values())
    assert again == first  # the verdict itself, its evidence and figures, as it was checked
    _, fresh, summary = check(pack, "--fresh")
    assert summary["reused"] == 0 and fresh == first
    _, off, summary = check(pack, env={"CONTROLPROOFS_REUSE": "off"})
    assert summary["reused"] == 0


def test_the_text_summary_says_how_many_were_reused(pack):
    check(pack)
    env = dict(os.environ, CONTROLPROOFS_CACHE=str(pack.parent / "cache"))
    out = python("-m", "controlproofs.cli", "check", "--derivations", pack, "--no-lecture", env=env, timeout=600).stdout
    assert out.splitlines()[-1] == ("2 of 2 claims passed (2 verdicts reused from an identical check of the same "
                                    "sources; --fresh checks again)")


def test_other_arguments_are_another_check(pack):
    check(pack)
    _, _, summary = check(pack, "--seed", "1")
    assert summary["reused"] == 0


@pytest.mark.parametrize("changed", [{"seed": 1}, {"draws": 3}, {"fixed": {"k": 1.5}}, {"answers": {"x_dot": "d - k*x"}},
                                     {"tolerance": {"exact": True, "rtol": None}},
                                     {"tolerance": {"exact": False, "rtol": 1e-3}}])
def test_every_argument_of_a_check_is_in_its_key(changed):
    from controlproofs.report import _job_key

    base = {"seed": 0, "draws": 5, "fixed": {}, "answers": {}, "tolerance": {"exact": False, "rtol": None}}
    job = lambda a: ("mine/one", a["seed"], a["draws"], a["fixed"], a["answers"], a["tolerance"])  # noqa: E731
    assert _job_key(job(base)) == _job_key(job(dict(base)))
    assert _job_key(job(dict(base, **changed))) != _job_key(job(base))


def test_an_edit_checks_only_the_claims_of_the_file_edited(pack):
    check(pack)
    write(pack, "two", gain="2*k", claimed="-2*k*x + d")
    _, claims, summary = check(pack)
    assert summary["reused"] == 1 and claims["mine/one"].get("reused") and not claims["mine/two"].get("reused")
    assert claims["mine/two"]["quantities"]["x_dot"] == "d - 2*k*x"


def test_a_claim_made_false_by_an_edit_fails_and_a_failure_is_never_reused(pack):
    check(pack)
    write(pack, "two", claimed="-2*k*x + d")  # a wrong factor: the loop is still -k x + d
    for _ in range(2):
        code, claims, summary = check(pack)
        assert code == 1 and not claims["mine/two"]["passed"] and not claims["mine/two"].get("reused")
        assert claims["mine/two"]["symbolic"] == "refuted" and claims["mine/two"]["numeric"]["status"] == "failed"
        assert summary["reused"] == 1


def test_a_wrong_answer_is_judged_anew_each_time(pack):
    check(pack)
    for _ in range(2):
        code, claims, summary = check(pack, "--answer", "x_dot=-2*k*x + d")
        assert code == 1 and summary["reused"] == 0 and summary["answers"]["wrong"] == 2
        assert all(c["answers"]["x_dot"]["verdict"] == "wrong" and "reused" not in c for c in claims.values())


@pytest.mark.parametrize("entry,kept", [
    ({"passed": True, "answers": {}}, True),
    ({"passed": True, "answers": {"a": {"verdict": "right"}}}, True),
    ({"passed": True, "answers": {"a": {"verdict": "right"}, "b": {"verdict": "wrong"}}}, False),
    ({"passed": True, "answers": {"a": {"verdict": "unproved"}}}, False),
    ({"passed": False, "answers": {}}, False),  # failed, or symbolic only
    ({"passed": False, "symbolic_only": True, "answers": {}}, False),
    ({"passed": True, "answers": {}, "error": "its derivation raised"}, False),
])
def test_only_a_verdict_that_passed_with_every_answer_right_is_kept(entry, kept):
    from controlproofs.report import _reusable

    assert _reusable(entry) is kept


def test_a_file_that_loaded_cleanly_is_probed_again_only_when_it_changes(pack):
    """A derivation file of one's own is first loaded in a bounded child (a probe), then here; the
    same file, loaded cleanly before, is loaded here only. Each import writes its process id."""
    log = pack.parent / "imports.log"
    source = (pack / "one.py").read_text()
    (pack / "one.py").write_text(f"import os\nwith open({str(log)!r}, 'a') as f:\n    f.write(f'{{os.getpid()}}\\n')\n"
                                 + source)
    check(pack)
    assert len(set(log.read_text().split())) == 2  # the probe's child and the check's process
    log.unlink()
    check(pack, "--fresh")
    assert len(log.read_text().split()) == 1
    log.unlink()
    (pack / "one.py").write_text((pack / "one.py").read_text() + "\n# an edit\n")
    check(pack)
    assert len(set(log.read_text().split())) == 2
