"""The tests' quick interpreter (``interpreters.python``) gives a command what a new interpreter
gives it: arguments, import path, environment, folder, standard streams, exit status and
shutdown, and a timeout as :func:`subprocess.run` raises it."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from interpreters import python

PROGRAM = r'''
import atexit, json, os, sys
atexit.register(lambda: print("at exit", flush=True))
print(json.dumps({"argv": sys.argv[1:], "path0": sys.path[0], "cwd": os.getcwd(), "name": __name__,
                  "mine": os.environ.get("MINE"), "stdin": sys.stdin.read(),
                  "own": sorted(m for m in sys.modules if m.startswith("controlproofs"))}))
print("to stderr", file=sys.stderr)
sys.exit(int(os.environ.get("CODE", "0")))
'''


def real(*argv, env=None, cwd=None, input=None):
    return subprocess.run([sys.executable, *map(str, argv)], capture_output=True, text=True, env=env, cwd=cwd,
                          input=input, timeout=120)


@pytest.mark.parametrize("form", ["-c", "script", "-m"])
def test_a_command_sees_what_a_new_interpreter_shows_it(tmp_path, form):
    (tmp_path / "prog.py").write_text(PROGRAM)
    argv = {"-c": ["-c", PROGRAM], "script": [tmp_path / "prog.py"], "-m": ["-m", "prog"]}[form]
    env = dict(os.environ, MINE="yes", CODE="3")
    ours = python(*argv, "a", "b c", env=env, cwd=tmp_path, input="typed")
    theirs = real(*argv, "a", "b c", env=env, cwd=tmp_path, input="typed")
    assert (ours.returncode, ours.stdout, ours.stderr) == (theirs.returncode, theirs.stdout, theirs.stderr)
    assert ours.returncode == 3 and '"own": []' in ours.stdout and ours.stdout.endswith("at exit\n")


def test_an_uncaught_error_is_exit_1_with_its_traceback(tmp_path):
    proc = python("-c", "raise ValueError('no')", cwd=tmp_path)
    assert proc.returncode == 1 and proc.stderr.rstrip().endswith("ValueError: no")


def test_a_command_past_its_timeout_is_killed_as_subprocess_run_kills_it(tmp_path):
    with pytest.raises(subprocess.TimeoutExpired):
        python("-c", "import time; time.sleep(60)", timeout=0.5)
    assert python("-c", "print('next')").stdout == "next\n"  # the server goes on


def test_what_an_interpreter_fixes_at_its_start_gets_a_new_one():
    proc = python("-c", "import sys; print(sys.flags.hash_randomization, 'sympy' in sys.modules)",
                  env=dict(os.environ, PYTHONHASHSEED="0"))
    assert proc.stdout.split() == ["0", "False"]
