"""Commands run as a user runs them, each in an interpreter of its own, without paying each time for
Python's start and the import of SymPy, NumPy, SciPy and Matplotlib.

A test that runs ``python -m controlproofs.cli ...`` wants what a user gets: a process that has not
imported controlproofs, with its own environment, folder, arguments, standard streams, exit status
and interpreter shutdown (``atexit``, threads joined, streams flushed). Most of such a process's
time is the import of the libraries beneath the project (about 2 s of a 2.5 s command). So each
test process starts one server that imports those libraries, and nothing of controlproofs, and
forks a child per command: the child takes the command's environment, folder and streams, runs the
module as ``__main__`` as ``-m`` does, and ends as an interpreter ends.

What the server cannot give a child is what an interpreter fixes at its start: the hash seed, the
import path of ``PYTHONPATH``, the BLAS threads, Matplotlib's backend, interpreter options. A
command whose environment changes any of those runs in a real new interpreter, as does every
command when the server cannot be started (no ``fork``).

:func:`python` is :func:`subprocess.run` for ``[sys.executable, *argv]``, with its
``capture_output=True, text=True`` result and :class:`subprocess.TimeoutExpired` on timeout.
"""

from __future__ import annotations

import atexit
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading

#: What an interpreter reads once, at its start (or at the import of a library the server has made):
#: a command whose environment differs from this process's in one of them gets a real interpreter.
AT_START = ("PYTHONHASHSEED", "PYTHONPATH", "PYTHONHOME", "PYTHONSAFEPATH", "PYTHONNOUSERSITE", "PYTHONUSERBASE",
            "PYTHONWARNINGS", "PYTHONDEVMODE", "PYTHONIOENCODING", "PYTHONUTF8", "PYTHONDONTWRITEBYTECODE",
            "PYTHONPYCACHEPREFIX", "PYTHONMALLOC", "PYTHONFAULTHANDLER", "PYTHONTRACEMALLOC", "PYTHONPROFILEIMPORTTIME",
            "OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "NUMEXPR_NUM_THREADS", "MPLBACKEND",
            "MPLCONFIGDIR", "SYMPY_USE_CACHE", "SYMPY_GROUND_TYPES", "SYMPY_DEBUG", "LANG", "LC_ALL", "LC_CTYPE")

SERVER = r'''
import json, os, runpy, sys
import numpy, scipy.integrate, scipy.optimize, sympy, sympy.physics.units, matplotlib  # what commands import
requests = os.fdopen(int(sys.argv[1]), "rb", buffering=0)
replies = os.fdopen(int(sys.argv[2]), "w")


def read_line():
    line = bytearray()
    while not line.endswith(b"\n"):
        byte = requests.read(1)
        if not byte:
            return None
        line += byte
    return json.loads(line)


def serve():
    """Fork a child per request and answer with its pid and, when it ends, its wait status; the
    child returns from here with its request."""
    while True:
        request = read_line()
        if request is None:
            return None
        sys.stdout.flush()
        sys.stderr.flush()
        pid = os.fork()
        if pid == 0:
            return request
        replies.write(json.dumps({"pid": pid}) + "\n")
        replies.flush()
        replies.write(json.dumps({"status": os.waitpid(pid, 0)[1]}) + "\n")
        replies.flush()


request = serve()
if request is None:
    sys.exit(0)
os.setpgid(0, 0)  # the command and what it forks are one group, ended together on a timeout
requests.close()
replies.close()
for fd, name, flags in ((0, "stdin", os.O_RDONLY), (1, "stdout", os.O_WRONLY), (2, "stderr", os.O_WRONLY)):
    opened = os.open(request[name], flags)
    os.dup2(opened, fd)
    os.close(opened)
os.chdir(request["cwd"])
os.environ.clear()
os.environ.update(request["env"])
kind, target, args = request["kind"], request["target"], request["args"]
del json, requests, replies, read_line, serve, fd, name, flags, opened, request
if kind == "-m":  # as -m: the module's file in argv[0] (runpy sets it), the working folder first
    sys.argv, sys.path[0] = [target, *args], os.getcwd()
    runpy.run_module(target, run_name="__main__", alter_sys=True)
elif kind == "-c":
    import types

    sys.argv, sys.path[0] = ["-c", *args], ""
    sys.modules["__main__"] = main = types.ModuleType("__main__")
    exec(compile(target, "<string>", "exec"), main.__dict__)
else:  # a script: its folder first
    sys.argv, sys.path[0] = [target, *args], os.path.dirname(os.path.abspath(target))
    runpy.run_path(target, run_name="__main__")
'''

_LOCK = threading.Lock()
_SERVER: list = []  # [(Popen, requests, replies, pid of this process)] once started


def _server():
    if _SERVER and _SERVER[0][3] == os.getpid() and _SERVER[0][0].poll() is None:
        return _SERVER[0]
    if not hasattr(os, "fork"):
        return None
    to_server, from_client = os.pipe()
    to_client, from_server = os.pipe()
    proc = subprocess.Popen([sys.executable, "-c", SERVER, str(to_server), str(from_server)], stdin=subprocess.DEVNULL,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, pass_fds=(to_server, from_server))
    os.close(to_server)
    os.close(from_server)
    _SERVER[:] = [(proc, os.fdopen(from_client, "w"), _Lines(to_client), os.getpid())]
    atexit.register(_stop)
    return _SERVER[0]


class _Lines:
    """The server's replies, a line at a time, read straight from the pipe (no buffer that
    ``select`` cannot see)."""

    def __init__(self, fd: int):
        self.fd, self.held = fd, b""

    def line(self, timeout: float | None = None):
        """The next line, or None when none came within ``timeout`` seconds."""
        import select
        import time

        end = None if timeout is None else time.monotonic() + timeout
        while b"\n" not in self.held:
            left = None if end is None else max(0.0, end - time.monotonic())
            if not select.select([self.fd], [], [], left)[0]:
                return None
            chunk = os.read(self.fd, 4096)
            if not chunk:
                raise RuntimeError("the command server ended")
            self.held += chunk
        line, self.held = self.held.split(b"\n", 1)
        return json.loads(line)

    def close(self) -> None:
        os.close(self.fd)


def _stop() -> None:
    if _SERVER and _SERVER[0][3] == os.getpid():
        proc, requests, replies, _ = _SERVER.pop()
        requests.close()
        proc.wait(timeout=10)
        replies.close()


def _needs_new_interpreter(env: dict) -> bool:
    return any(env.get(name) != os.environ.get(name) for name in AT_START)


def python(*argv, env: dict | None = None, cwd=None, timeout: float | None = None, input: str | None = None):
    """``python *argv`` as :func:`subprocess.run` with ``capture_output=True, text=True`` runs it,
    for ``argv`` one of ``-m module ...``, ``-c code ...`` and ``script ...``; ``env`` is the whole
    environment (by default this process's). Any other form gets a real interpreter."""
    env = dict(os.environ if env is None else env)
    argv = [str(arg) for arg in argv]
    command = [sys.executable, *argv]
    server = None
    if argv and (argv[0] in ("-m", "-c") and len(argv) > 1 or not argv[0].startswith("-")) \
            and not _needs_new_interpreter(env):
        with _LOCK:
            server = _server()
            if server is not None:
                kind, target, args = (argv[0], argv[1], argv[2:]) if argv[0].startswith("-") else ("", argv[0], argv[1:])
                return _through(server, command, kind, target, args, env, cwd, timeout, input)
    return subprocess.run(command, capture_output=True, text=True, env=env, cwd=cwd, timeout=timeout, input=input)


def _through(server, command, kind, target, args, env, cwd, timeout, input):
    _, requests, replies, _ = server
    with tempfile.TemporaryDirectory(prefix="command-") as folder:
        streams = {name: os.path.join(folder, name) for name in ("stdin", "stdout", "stderr")}
        for name, path in streams.items():
            with open(path, "w") as file:
                file.write(input if name == "stdin" and input is not None else "")
        requests.write(json.dumps({"kind": kind, "target": target, "args": args, "env": env,
                                   "cwd": os.path.abspath(cwd or os.getcwd()), **streams}) + "\n")
        requests.flush()
        pid = replies.line()["pid"]
        status = _wait(replies, pid, timeout, command)
        with open(streams["stdout"]) as out, open(streams["stderr"]) as err:
            stdout, stderr = out.read(), err.read()
    return subprocess.CompletedProcess(command, os.waitstatus_to_exitcode(status), stdout, stderr)


def _wait(replies: _Lines, pid: int, timeout: float | None, argv) -> int:
    """The child's wait status, once the server reports it; past ``timeout``, its group is killed
    and :class:`subprocess.TimeoutExpired` raised, as :func:`subprocess.run` does."""
    reply = replies.line(timeout)
    if reply is None:
        try:
            os.killpg(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        replies.line()  # the server has reaped it
        raise subprocess.TimeoutExpired(argv, timeout)
    return reply["status"]
