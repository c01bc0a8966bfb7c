"""Bounds on work that can run away: a wall-clock limit for a block of SymPy or simulation work.

User text can ask for work without end (``simplify`` of a large answer, an integration that never
finishes). Such work runs under :func:`time_limit`, which raises :class:`LimitError` (an input
error: the input asked for too much) naming what was being done. The limit uses ``SIGALRM`` and so
applies in the main thread of a process (the CLI and its worker processes); elsewhere (a thread of
a user's program) the block runs unbounded.
"""

from __future__ import annotations

import contextlib
import signal
import threading
import time

from .errors import InputError

#: Seconds a symbolic decision of one answer may take.
DECISION_SECONDS = 8.0
#: Seconds one ``simulate`` command may take.
SIMULATION_SECONDS = 20.0


class LimitError(InputError):
    """Work stopped at a size or time limit; the message names the limit and what hit it."""


class _Alarm(BaseException):
    """Raised inside the limited block; a BaseException so that no ``except Exception`` swallows it."""


_active: list = []


def step_of(frame) -> str:
    """Where work was when a limit hit: the SymPy function (``simplify``, ``solve``, ``roots``)
    called from outside SymPy, and the caller's function, file and line.

    >>> import sys
    >>> step_of(sys._getframe()).startswith("<module>") or "doctest" in step_of(sys._getframe())
    True
    """
    import os

    inner = None
    while frame is not None:
        module = frame.f_globals.get("__name__", "") or ""
        if module.startswith(("importlib", "_frozen_importlib")) or frame.f_code.co_filename.startswith("<frozen"):
            frame = frame.f_back  # an import under way (SymPy imports lazily): not the step
            continue
        if not module.startswith(("sympy", "mpmath")):
            here = f"{frame.f_code.co_name} ({os.path.basename(frame.f_code.co_filename)}:{frame.f_lineno})"
            return f"sympy's {inner}, called by {here}" if inner else here
        name = frame.f_code.co_name
        if not name.startswith("_") and not name.endswith(("wrapper", "wrapped")) and name != "inner":
            inner = name  # the outermost public SymPy function (not a decorator's wrapper)
        frame = frame.f_back
    return inner or ""


@contextlib.contextmanager
def time_limit(seconds: float, what: str):
    """Run the block for at most ``seconds`` of wall-clock time, else raise :class:`LimitError`.

    Nested limits keep the earlier deadline.

    >>> with time_limit(5, "a quick sum"):
    ...     1 + 1
    2
    """
    usable = threading.current_thread() is threading.main_thread() and hasattr(signal, "setitimer")
    if not usable:
        yield
        return
    deadline = time.monotonic() + seconds
    outer = _active[-1] if _active else None
    if outer is not None and outer[0] <= deadline:
        _active.append(outer)
        try:
            yield
        finally:
            _active.pop()
        return
    token = object()

    def _fire(_signum, frame):
        raise _Alarm(token, step_of(frame))

    previous = signal.signal(signal.SIGALRM, _fire)
    _active.append((deadline, token))
    signal.setitimer(signal.ITIMER_REAL, max(seconds, 1e-3))
    try:
        yield
    except _Alarm as alarm:
        if alarm.args and alarm.args[0] is token:
            step = f" in {alarm.args[1]}" if len(alarm.args) > 1 and alarm.args[1] else ""
            raise LimitError(f"{what} took longer than {seconds:g} s; stopped{step}") from None
        raise
    finally:
        _active.pop()
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
        if _active:
            remaining = _active[-1][0] - time.monotonic()
            signal.setitimer(signal.ITIMER_REAL, max(remaining, 1e-3))
