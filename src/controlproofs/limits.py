"""Bounds on work that can run away: time and memory limits that always hold.

User text and user files can ask for work without end (``simplify`` of a large answer, an
integration that never finishes, ``while True`` at the top of a derivation file) or without
bound in memory (an expansion that grows). Two mechanisms bound it, one inside the other:

- :func:`time_limit` raises :class:`LimitError` (an input error: the input asked for too much)
  from a ``SIGPROF`` in the main thread when the work has used its seconds of CPU time (or a
  ``SIGALRM`` at :data:`WALL_FACTOR` times them on the clock, for work that waits), naming what
  was being done and the SymPy function it was in. Counting CPU time, a limit gives the same
  verdict on a loaded machine as on a quiet one. It is cheap, but an alarm only fires between
  Python bytecodes: a long call into C (a huge integer power, a BLAS call) or code that catches
  every exception can outlast it.
- :func:`run_bounded` runs the work in a forked child process under that alarm, with its address
  space capped (:data:`MEMORY_BYTES` beyond what the parent holds), and kills the child when it
  has not answered within the limit plus :data:`GRACE_SECONDS` of its CPU time (read from
  ``/proc``; elsewhere, and at :data:`WALL_FACTOR` times the limit in any case, of the clock).
  Before it is killed the child's stack is written out by :mod:`faulthandler` on ``SIGUSR1`` (a
  C signal handler, which needs no Python bytecode to run), so the message still names the step.
  Nothing can ignore this one.

Where ``fork`` is not available the work runs in process under :func:`time_limit` alone.
"""

from __future__ import annotations

import contextlib
import os
import pickle
import re
import signal
import struct
import sys
import threading
import time

from .errors import InputError
from .forks import can_fork, shared_heap

#: Seconds a symbolic decision of one answer may take.
DECISION_SECONDS = 8.0
#: Seconds one ``simulate`` command may take.
SIMULATION_SECONDS = 20.0
#: Seconds the verdict on one answer may take: its symbolic decision (decimals read at their
#: figures take two) and the reading of the answer around it. The verdict comes first.
VERDICT_SECONDS = 2 * DECISION_SECONDS + 4.0
#: Seconds the numeric half of judging one answer may take (its simulations).
NUMERIC_SECONDS = 20.0
#: Seconds the diagnosis of a wrong answer may take; past them the verdict stands without one.
DIAGNOSIS_SECONDS = 8.0
#: Seconds judging one answer may take in all: its verdict, its simulations and its diagnosis.
ANSWER_SECONDS = VERDICT_SECONDS + NUMERIC_SECONDS + DIAGNOSIS_SECONDS
#: Seconds a bounded piece of work gets past its limit to answer the alarm before it is killed.
GRACE_SECONDS = 2.0
#: Seconds of the grace given to a child to write its stack before it is killed (a loaded
#: machine may take a while to schedule it).
STACK_SECONDS = 1.0
#: Bytes of memory a bounded piece of work may take beyond what its parent process holds.
MEMORY_BYTES = 1536 * 2 ** 20


class LimitError(InputError):
    """Work stopped at a size, time or memory limit; the message names the limit and what hit it."""


class _Alarm(BaseException):
    """Raised inside the limited block; a BaseException so that no ``except Exception`` swallows it."""


_active: list = []


def _forget_limits() -> None:
    """A forked child has no timer armed: the limits of its parent do not run there."""
    _active.clear()
    _handlers.clear()
    _generation[:] = [0, -1]
    _armed_for.clear()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_forget_limits)


def _public(name: str) -> bool:
    return not name.startswith("_") and not name.endswith(("wrapper", "wrapped")) and name != "inner"


def _describe(frames) -> str:
    """``frames`` (``(module or path, function, file, line)``, innermost first) as the step:
    the outermost public SymPy function, called from outside SymPy, and its caller."""
    inner = None
    for module, name, filename, line in frames:
        if module.startswith(("importlib", "_frozen_importlib")) or filename.startswith("<frozen"):
            continue  # an import under way (SymPy imports lazily): not the step
        if inner is None and _standard_library(module, filename):
            continue  # the standard library called by SymPy (random.shuffle in simplify): look further out
        in_sympy = module.startswith(("sympy", "mpmath")) or re.search(r"[/\\](sympy|mpmath)[/\\]", filename)
        if not in_sympy:
            here = f"{name} ({os.path.basename(filename)}:{line})"
            return f"sympy's {inner}, called by {here}" if inner else here
        if _public(name):
            inner = name  # the outermost public SymPy function (not a decorator's wrapper)
    return inner or ""


def _standard_library(module: str, filename: str) -> bool:
    """Whether a frame is Python's own library (not site-packages, not the user's code)."""
    import sysconfig

    top = module.split(".")[0]
    if top and top in getattr(sys, "stdlib_module_names", ()):
        return True
    stdlib = sysconfig.get_paths().get("stdlib", "")
    return bool(stdlib) and filename.startswith(stdlib) and "site-packages" not in filename


def step_of(frame) -> str:
    """Where work was when a limit hit: the SymPy function (``simplify``, ``solve``, ``roots``)
    called from outside SymPy, and the caller's function, file and line.

    >>> import sys
    >>> step_of(sys._getframe()).startswith("<module>") or "doctest" in step_of(sys._getframe())
    True
    """
    frames = []
    while frame is not None:
        frames.append((frame.f_globals.get("__name__", "") or "", frame.f_code.co_name, frame.f_code.co_filename,
                       frame.f_lineno))
        frame = frame.f_back
    return _describe(frames)


_DUMP_LINE = re.compile(r'^\s*File "(?P<file>[^"]*)", line (?P<line>\d+) in (?P<name>\S+)')


def step_of_dump(text: str) -> str:
    """The step (as :func:`step_of`) of the main thread's stack in a :mod:`faulthandler` dump.

    >>> step_of_dump('Thread 0x1 (most recent call first):\\n  File "/x/sympy/simplify/simplify.py", '
    ...              'line 9 in simplify\\n  File "/u/good.py", line 21 in slow\\n')
    "sympy's simplify, called by slow (good.py:21)"
    """
    blocks = [b for b in re.split(r"\n(?=(?:Current thread|Thread) 0x)", text) if b.startswith(("Current", "Thread"))]
    main = next((b for b in blocks if b.startswith("Current thread")), blocks[0] if blocks else "")
    frames = [("", m["name"], m["file"], m["line"]) for m in map(_DUMP_LINE.match, main.splitlines()) if m]
    return _describe(frames)


def _message(what: str, seconds: float, step: str, killed: bool = False) -> str:
    where = f" in {step}" if step else ""
    how = " (it did not answer the time limit, so it was killed)" if killed else ""
    return f"{what} took longer than {seconds:g} s; stopped{where}{how}"


#: How many times its limit a piece of work may run on the clock. The limits count the CPU time
#: the work itself takes, so that a verdict does not depend on what else the machine is doing; a
#: block that waits rather than computes (a ``sleep``, a blocked read) is stopped by the clock at
#: this multiple of its limit.
WALL_FACTOR = 10.0
_handlers: list = []
#: ``[times armed, the arming an alarm was last raised for]``: one alarm per arming, so that the
#: second timer (or a signal still pending when the first was handled) never raises again.
_generation = [0, -1]
#: ``{signal: the limit whose deadline its timer is armed for}``: an alarm belongs to the limit
#: that armed it (the kernel's CPU timer and ``process_time`` may disagree by a tick or more).
_armed_for: dict = {}


def _fire(signum, frame):
    signal.setitimer(signal.ITIMER_PROF, 0)
    signal.setitimer(signal.ITIMER_REAL, 0)
    if not _active or _generation[1] == _generation[0]:
        return  # a late or second signal of an alarm already raised, or of a limit that has ended
    _generation[1] = _generation[0]
    raise _Alarm(_armed_for.get(signum), step_of(frame), signum == signal.SIGALRM)


def _arm() -> None:
    """Set both timers to the earliest deadline of the limits that are active: the CPU time of
    this process (``ITIMER_PROF``) and the clock (``ITIMER_REAL``)."""
    _generation[0] += 1
    if not _active:
        signal.setitimer(signal.ITIMER_PROF, 0)
        signal.setitimer(signal.ITIMER_REAL, 0)
        return
    cpu = min(_active, key=lambda e: e[0])
    wall = min(_active, key=lambda e: e[1])
    _armed_for.update({signal.SIGPROF: cpu[2], signal.SIGALRM: wall[2]})
    signal.setitimer(signal.ITIMER_PROF, max(cpu[0] - time.process_time(), 1e-3))
    signal.setitimer(signal.ITIMER_REAL, max(wall[1] - time.monotonic(), 1e-3))


@contextlib.contextmanager
def time_limit(seconds: float, what: str):
    """Run the block for at most ``seconds`` of its own CPU time (and :data:`WALL_FACTOR` times
    that on the clock), else raise :class:`LimitError`.

    Nested limits keep the earlier deadline. Outside the main thread the block runs unbounded:
    use :func:`run_bounded` for a limit that holds everywhere.

    >>> with time_limit(5, "a quick sum"):
    ...     1 + 1
    2
    """
    usable = threading.current_thread() is threading.main_thread() and hasattr(signal, "setitimer")
    if not usable:
        yield
        return
    entry = (time.process_time() + seconds, time.monotonic() + seconds * WALL_FACTOR, object())
    if not _active:  # the outermost limit installs the handlers, and gives the previous ones back
        _handlers.append((signal.signal(signal.SIGPROF, _fire), signal.signal(signal.SIGALRM, _fire)))
    _active.append(entry)
    _arm()
    try:
        yield
    except _Alarm as alarm:
        if alarm.args and alarm.args[0] is entry[2]:  # this limit's own deadline, not an outer one's
            step = alarm.args[1] if len(alarm.args) > 1 else ""
            on_clock = len(alarm.args) > 2 and alarm.args[2]
            raise LimitError(_message(what, seconds, step).replace(
                f"than {seconds:g} s", f"than {seconds:g} s ({seconds * WALL_FACTOR:g} s on the clock)", 1)
                if on_clock else _message(what, seconds, step)) from None
        raise
    finally:
        _active.remove(entry)
        _arm()
        if not _active and _handlers:
            prof, alrm = _handlers.pop()
            signal.signal(signal.SIGPROF, prof)
            signal.signal(signal.SIGALRM, alrm)


# --- work in a child that can be killed --------------------------------------------------------------


class _Unpicklable(Exception):
    """The child's result could not be sent back (a lambda in it, say)."""


def _address_space() -> int | None:
    """Bytes of address space this process holds now (Linux), else None."""
    try:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, IndexError):
        return None


def _cap_memory(extra: int | None) -> None:
    import resource

    used = _address_space()
    if extra is None or used is None:
        return
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    cap = used + int(extra)
    if hard != resource.RLIM_INFINITY:
        cap = min(cap, hard)
    if soft == resource.RLIM_INFINITY or cap < soft:
        resource.setrlimit(resource.RLIMIT_AS, (cap, hard))


#: Set in a bounded child: work bounded inside it runs in that child under its own alarm, the
#: child's kill backing every limit inside it (a fork per nested step would cost more than the step).
_IN_CHILD = [False]


def forks_children() -> bool:
    """Whether :func:`run_bounded` forks a child here (it cannot fork, or this is a bounded child
    already, where bounded work runs under an alarm of its own)."""
    return can_fork() and not _IN_CHILD[0]


def _child(fn, args, kwargs, seconds, what, memory, grace, result_fd, dump, dumps) -> None:
    """In the forked child: run, send ``(ok, value)`` back, and end without running any cleanup
    of the parent's (``os._exit``)."""
    code = 0
    _IN_CHILD[0] = True
    me = os.getpid()
    try:
        try:
            os.setpgid(0, 0)  # a group of its own: what the work forks is ended with it
        except OSError:  # pragma: no cover - not permitted here
            pass
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent is told and ends this child
        for sig in (signal.SIGTERM, signal.SIGHUP):
            signal.signal(sig, signal.SIG_DFL)
        try:
            import ctypes

            ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
        except (OSError, AttributeError):  # pragma: no cover - not Linux
            pass
        import faulthandler

        # the parent asks for the stack with SIGUSR1 before it kills: the handler is C, so it
        # runs even where Python does not get back to its bytecode (a watchdog thread would not
        # survive a fork of this child)
        faulthandler.register(signal.SIGUSR1, file=dump, all_threads=True)
        try:
            _cap_memory(memory)
            with time_limit(seconds, what):
                outcome = (True, fn(*args, **kwargs))
        except MemoryError:
            outcome = (False, LimitError(f"{what} needed more than {memory / 2 ** 30:.3g} GiB of memory; stopped"))
        except RecursionError:
            outcome = (False, LimitError(f"{what} nested too deeply (Python's recursion limit); stopped"))
        except BaseException as err:  # noqa: BLE001 - every outcome goes back to the parent
            outcome = (False, err)
        if os.getpid() != me:  # a process the work forked came back here: it has nothing to send
            os._exit(0)
        faulthandler.unregister(signal.SIGUSR1)
        try:
            body = dumps(outcome)
        except Exception as err:  # noqa: BLE001
            body = pickle.dumps((False, _Unpicklable(f"{type(err).__name__}: {err}")))
        view = memoryview(struct.pack("<Q", len(body)) + body)
        while view:
            written = os.write(result_fd, view)
            view = view[written:]
    except BaseException:  # noqa: BLE001 - nothing of the parent's may run in the child
        code = 70
    finally:
        for stream in (sys.stdout, sys.stderr):  # what the work printed, before the child ends
            try:
                stream.flush()
            except Exception:  # noqa: BLE001
                pass
        os._exit(code)


def _cpu_of(pid: int) -> float | None:
    """Seconds of CPU time (user and system) the process ``pid`` has used (Linux ``/proc``), else None."""
    try:
        with open(f"/proc/{pid}/stat", "rb") as f:
            fields = f.read().rsplit(b")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError):
        return None


def _read_all(fd: int, expired) -> bytes | None:
    """The child's message on ``fd`` (its length first): all of it, or what came before the
    child closed ``fd``, or None once ``expired()`` says so (asked at least every 0.2 s). It does
    not wait for the end of the pipe once the message is whole: a process the work forked may hold
    the pipe open long after."""
    import select

    chunks, size, wanted = [], 0, None
    while True:
        if expired():
            return None
        ready, _, _ = select.select([fd], [], [], 0.2)
        if not ready:
            continue
        chunk = os.read(fd, 1 << 20)
        if not chunk:
            return b"".join(chunks)
        chunks.append(chunk)
        size += len(chunk)
        if wanted is None and size >= 8:
            wanted = 8 + struct.unpack("<Q", b"".join(chunks)[:8])[0]
        if wanted is not None and size >= wanted:
            return b"".join(chunks)


def _ask_for_stack(pid: int, dump, wait: float = 0.5) -> None:
    """Send SIGUSR1 (the child's faulthandler writes its stack to ``dump``) and wait until the
    stack is written, at most ``wait`` seconds."""
    try:
        os.kill(pid, signal.SIGUSR1)
    except ProcessLookupError:
        return
    end = time.monotonic() + wait
    while time.monotonic() < end:
        time.sleep(0.02)
        if os.fstat(dump.fileno()).st_size and b"File" in os.pread(dump.fileno(), 1 << 16, 0):
            time.sleep(0.02)
            return


def _reap(pid: int, kill: bool) -> int:
    """Wait for the child (killed first when ``kill``), then end every process it left in its
    group: work that forks leaves no orphan behind."""
    if kill:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    status = 0
    while True:
        try:
            status = os.waitpid(pid, 0)[1]
            break
        except ChildProcessError:
            break
        except InterruptedError:  # pragma: no cover - retried by Python itself
            continue
    try:
        os.killpg(pid, signal.SIGKILL)  # the group keeps the child's id while a member lives
    except (ProcessLookupError, PermissionError):
        pass
    return status


def run_bounded(fn, *args, seconds: float, what: str, memory: int | None = MEMORY_BYTES,
                grace: float = GRACE_SECONDS, dumps=None, in_process_fallback: bool = True, imports: tuple = (),
                **kwargs):
    """``fn(*args, **kwargs)``, in a forked child limited to ``seconds`` and ``memory`` bytes
    beyond the parent's: its value, or the exception it raised (of its own type). A child that
    does not answer within ``seconds + grace`` is killed, and :class:`LimitError` names where its
    stack stood. Inside a bounded child, work runs there under its alarm (the child's own kill
    backs it). A value that cannot be pickled back (with ``dumps``, by default
    :func:`controlproofs.pickling.dumps`, which keeps SymPy's relations as they are) is computed again in this process under :func:`time_limit`, having been
    shown to end in time, unless ``in_process_fallback`` is False. The modules ``imports`` are
    imported before the fork (:func:`~controlproofs.forks.shared_heap`), so that a parent that
    forks many children imports them once.

    Raises
    ------
    LimitError
        When the work ran past its time or memory.

    Examples
    --------
    >>> run_bounded(sum, [1, 2, 3], seconds=5, what="a sum")
    6
    """
    if not forks_children():
        with time_limit(seconds, what):
            return fn(*args, **kwargs)
    import tempfile

    from .pickling import dumps as pickling_dumps

    dumps = dumps or pickling_dumps
    read_fd, write_fd = os.pipe()
    with tempfile.TemporaryFile() as dump:
        sys.stdout.flush()
        sys.stderr.flush()
        with shared_heap(imports):
            pid = os.fork()
        if pid == 0:  # pragma: no cover - runs in the child, which ends with os._exit
            os.close(read_fd)
            _child(fn, args, kwargs, seconds, what, memory, grace, write_fd, dump, dumps)
        os.close(write_fd)
        status = None
        try:
            # the stack is asked for within the grace, so that the kill comes at limit + grace of
            # the child's CPU time (the clock where it cannot be read, and at WALL_FACTOR times
            # the limit in any case: work that waits)
            allowed = seconds + max(grace - STACK_SECONDS, grace / 2)
            wall_end = time.monotonic() + seconds * WALL_FACTOR + grace
            start = time.monotonic()

            def expired() -> bool:
                now = time.monotonic()
                used = _cpu_of(pid)
                return now >= wall_end or (used if used is not None else now - start) >= allowed

            body = _read_all(read_fd, expired)
            if body is None:  # it did not answer its alarm: ask for its stack, then kill it
                _ask_for_stack(pid, dump, STACK_SECONDS)
            status = _reap(pid, kill=body is None)
        except BaseException:  # interrupted, or an outer limit: the child goes with us
            _reap(pid, kill=True)
            raise
        finally:
            os.close(read_fd)
        if body is None:
            dump.seek(0)
            step = step_of_dump(dump.read().decode("utf-8", "replace"))
            raise LimitError(_message(what, seconds, step, killed=True))
    if len(body) < 8 or len(body) - 8 != struct.unpack("<Q", body[:8])[0]:
        if os.WIFSIGNALED(status):
            name = signal.Signals(os.WTERMSIG(status)).name
            raise LimitError(f"{what} ended the process that ran it ({name}; out of memory or stack); stopped")
        raise LimitError(f"{what} ended the process that ran it (exit status {os.waitstatus_to_exitcode(status)}); "
                         "stopped")
    ok, value = pickle.loads(body[8:])
    if ok:
        return value
    if isinstance(value, _Unpicklable) and in_process_fallback:
        with time_limit(seconds, what):
            return fn(*args, **kwargs)
    raise value
