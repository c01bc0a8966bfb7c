"""Limits that always hold: work that ignores its alarm is killed within the grace and named;
memory is bounded; the limits nest, survive a fork, and give back values and errors as they were."""

from __future__ import annotations

import os
import time

import pytest
import sympy as sp

from controlproofs.limits import GRACE_SECONDS, WALL_FACTOR, LimitError, run_bounded, step_of_dump, time_limit

needs_fork = pytest.mark.skipif(not hasattr(os, "fork"), reason="the killable limit needs fork")


def _busy():
    while True:
        sum(range(1000))


def _swallows():
    while True:
        try:
            _busy()
        except BaseException:  # noqa: BLE001 - swallows every alarm on purpose
            pass


def _lapack_in_c():
    import numpy as np

    return np.linalg.eigvals(np.random.default_rng(0).random((2500, 2500)))  # seconds in LAPACK, no bytecode


def _grows():
    chunks = []
    while True:
        chunks.append(bytearray(50_000_000))


def _raises():
    raise KeyError("mine")


def _nested():
    return run_bounded(lambda: run_bounded(sum, [1, 2], seconds=5, what="inner"), seconds=5, what="middle")


def _stale_limits():
    # a child of a process inside a limit starts with no limit of its own
    with time_limit(0.5, "the child's own"):
        _busy()


@needs_fork
@pytest.mark.parametrize("work,message", [
    (_busy, r"took longer than 1 s; stopped in _busy \(test_limits.py:\d+\)$"),
    (_swallows, r"stopped in _busy \(test_limits.py:\d+\) \(it did not answer the time limit, so it was killed\)"),
    (_lapack_in_c, r"stopped in eigvals \(_linalg.py:\d+\) \(it did not answer the time limit"),
])
def test_runaway_work_is_stopped_within_the_grace_and_named(work, message):
    start = time.monotonic()
    with pytest.raises(LimitError, match=message):
        run_bounded(work, seconds=1.0, what="the work")
    # the limit counts the work's CPU time: on a loaded machine it takes longer on the clock, but
    # never past the clock's own backstop
    assert time.monotonic() - start < 1.0 * WALL_FACTOR + GRACE_SECONDS + 3.0


@needs_fork
def test_memory_that_grows_is_stopped():
    with pytest.raises(LimitError, match="needed more than .* GiB of memory"):
        run_bounded(_grows, seconds=60, what="growing", memory=300 * 2 ** 20)


@needs_fork
def test_values_and_errors_come_back_as_they_were():
    assert run_bounded(sp.expand, (sp.Symbol("x") + 1) ** 2, seconds=10, what="x") == sp.Symbol("x") ** 2 + 2 * sp.Symbol("x") + 1
    with pytest.raises(KeyError, match="mine"):
        run_bounded(_raises, seconds=10, what="raising")
    assert run_bounded(_nested, seconds=10, what="outer") == 3
    assert run_bounded(lambda: (lambda: 7), seconds=10, what="a lambda")() == 7  # unpicklable: computed here


@needs_fork
def test_a_child_inside_a_limit_gets_limits_of_its_own():
    with time_limit(30, "the parent's"):
        start = time.monotonic()
        with pytest.raises(LimitError, match="the child's own took longer than 0.5 s"):
            run_bounded(_stale_limits, seconds=20, what="the child")
        assert time.monotonic() - start < 10


def test_an_in_process_limit_still_names_its_step():
    with pytest.raises(LimitError, match=r"a sum took longer than 0.3 s; stopped in _busy"):
        with time_limit(0.3, "a sum"):
            _busy()


def test_a_faulthandler_dump_names_the_sympy_step_and_its_caller():
    dump = ('Thread 0x00007f (most recent call first):\n'
            '  File "/venv/lib/python3.11/site-packages/sympy/core/expr.py", line 9 in _eval_is_zero\n'
            '  File "/venv/lib/python3.11/site-packages/sympy/simplify/simplify.py", line 7 in simplify\n'
            '  File "/home/me/course/motor.py", line 21 in derive_motor\n'
            '  File "/venv/lib/python3.11/site-packages/controlproofs/limits.py", line 3 in _child\n')
    assert step_of_dump(dump) == "sympy's simplify, called by derive_motor (motor.py:21)"
    assert step_of_dump("garbage") == ""


@needs_fork
def test_a_runaway_decision_is_unproved_not_a_hang():
    from controlproofs.symbolic import Comparison, Symbolic, decide

    x = sp.Symbol("x", positive=True)
    heavy = sp.Add(*[sp.sin(x * i) ** i for i in range(1, 60)])
    start = time.monotonic()
    decision = decide(heavy, sp.Integer(0), Comparison.EXPRESSION, [], seconds=0.5)
    assert decision.status is Symbolic.UNPROVED and "could not decide within 0.5 s" in decision.reason
    assert time.monotonic() - start < 0.5 * WALL_FACTOR + GRACE_SECONDS + 3.0


def test_a_step_inside_the_standard_library_is_named_by_the_sympy_call_around_it():
    """Where the alarm strikes inside ``random.shuffle`` that SymPy's ``simplify`` called, the
    step is ``simplify``, called by the user's function: never the standard library's frame."""
    import random

    from controlproofs.limits import step_of_dump

    dump = ("Current thread 0x1 (most recent call first):\n"
            f'  File "{random.__file__}", line 376 in shuffle\n'
            '  File "/x/site-packages/sympy/simplify/simplify.py", line 9 in simplify\n'
            '  File "/u/good.py", line 21 in slow\n')
    assert step_of_dump(dump) == "sympy's simplify, called by slow (good.py:21)"
    mine = "Current thread 0x1 (most recent call first):\n" + dump.split("\n", 1)[1].split("\n", 2)[0] + "\n" + \
        '  File "/u/good.py", line 5 in spin\n'
    assert step_of_dump(mine) == "spin (good.py:5)"  # the user's own call into it: the user's line


def test_a_bounded_child_leaves_the_objects_it_inherits_to_the_parent_and_the_parent_collects_them():
    import gc

    from controlproofs.limits import run_bounded

    before = gc.get_freeze_count()
    assert run_bounded(gc.get_freeze_count, seconds=5, what="counting") > before  # frozen in the child
    assert gc.get_freeze_count() == before  # and given back to this process's collector


def _imported(name: str) -> bool:
    import sys

    return name in sys.modules


@pytest.mark.parametrize("fork", ["bounded", "workers"])
def test_what_a_child_would_import_is_imported_once_before_the_fork(tmp_path, monkeypatch, fork):
    """A module named in ``imports`` is in the parent when the children start, each child finding it
    there (not importing it again); one not named is imported by no fork."""
    import sys

    from controlproofs.executor import parallel_map

    for name in ("probe_named", "probe_unnamed"):
        (tmp_path / f"{name}.py").write_text("VALUE = 1\n")
        monkeypatch.delitem(sys.modules, name, raising=False)
    monkeypatch.syspath_prepend(str(tmp_path))
    if fork == "bounded":
        found = [run_bounded(_imported, name, seconds=5, what="probing", imports=("probe_named",))
                 for name in ("probe_named", "probe_unnamed")]
    else:
        found = list(parallel_map(_imported, ["probe_named", "probe_unnamed"], workers=2, imports=("probe_named",)))
    assert found == [True, False]
    assert "probe_named" in sys.modules and "probe_unnamed" not in sys.modules
    monkeypatch.delitem(sys.modules, "probe_named")


def test_a_fork_that_names_nothing_imports_nothing():
    """A fork imports only what its caller names: a pack's files are loaded in bounded children,
    and a warm check of the pack, which reads its verdicts, has no symbolic or numeric work to
    import SymPy's units or SciPy's integrators for."""
    import subprocess
    import sys

    code = ("import sys, controlproofs.discovery, controlproofs.forks as f\n"
            "from controlproofs.limits import run_bounded\n"
            "run_bounded(len, (), seconds=5, what='a fork')\n"
            "print(any(m in sys.modules for m in f.CHECK_IMPORTS))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.stdout.strip() == "False", out.stdout + out.stderr
