"""Where work runs: forked local processes, or a Dask distributed cluster; chosen at the edge.

:func:`parallel_map` applies a module-level function to items in worker processes (``fork``:
they inherit what this process derived) or on the Dask cluster at a scheduler's address, whose
workers load the same derivation folders. :func:`connect_executor` checks the address and
reaches the scheduler before any work, so that a wrong address is a one-line error at once.
"""

from __future__ import annotations

import multiprocessing
import os
import re
import signal
from typing import Iterator

from .errors import InputError

EXECUTORS = ("local", "dask")
#: Seconds to reach a Dask scheduler before the address counts as wrong.
CONNECT_SECONDS = 5.0
_ADDRESS = re.compile(r"^(?:(?:tcp|tls|ucx|ws|wss)://)?(?:\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9][A-Za-z0-9.-]*)(?::(\d{1,5}))?$"
                      r"|^inproc://\S+$")


def _worker_start() -> None:
    """A worker ignores Ctrl-C (the parent ends it) and dies with its parent (Linux)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGHUP, signal.SIG_DFL)
    try:
        import ctypes

        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):  # pragma: no cover - not Linux
        pass




class _Indexed:
    """``fn`` applied to ``(index, item)``, returning ``(index, result)`` (picklable for a pool)."""

    def __init__(self, fn):
        self.fn = fn

    def __call__(self, pair):
        index, item = pair
        return index, self.fn(item)


class _WithSources:
    """``fn`` run where the derivation folders of this process are loaded too (a Dask worker)."""

    def __init__(self, fn):
        from .discovery import derivation_sources

        self.fn, self.sources = fn, derivation_sources()

    def __call__(self, item):
        from .discovery import use_sources

        use_sources(*self.sources)
        return self.fn(item)


EXECUTORS = ("local", "dask")


def validate_scheduler(scheduler: str | None) -> str:
    """``scheduler`` if it reads as a Dask scheduler's address (``tcp://host:8786``, ``host:8786``,
    ``tls://...``), else :class:`InputError` naming it.

    >>> validate_scheduler("tcp://127.0.0.1:8786")
    'tcp://127.0.0.1:8786'
    """
    text = (scheduler or "").strip()
    match = _ADDRESS.match(text)
    if not text or match is None or (match.group(1) and not 0 < int(match.group(1)) < 65536):
        raise InputError(f"--scheduler {scheduler!r}: not a Dask scheduler address; give one such as "
                         "tcp://host:8786")
    return text


def _refused(scheduler: str) -> str | None:
    """``host:port`` of a TCP address where nothing listens (the connection is refused at once),
    else None: Dask would try it again until :data:`CONNECT_SECONDS` pass. Any other outcome (an
    answer, no route, a name that does not resolve, another protocol) is left to Dask."""
    import socket

    scheme, _, rest = scheduler.rpartition("://")
    if scheme not in ("", "tcp") or rest.startswith("["):
        return None
    host, _, port = rest.partition(":")
    try:
        socket.create_connection((host, int(port or 8786)), timeout=CONNECT_SECONDS).close()
    except ConnectionRefusedError:
        return f"{host}:{port or 8786}"
    except (OSError, ValueError):
        pass
    return None


def _client(scheduler: str):
    try:
        from dask.distributed import Client
    except ImportError:
        raise InputError("--executor dask needs Dask: pip install 'controlproofs[dask]'") from None
    refused = _refused(scheduler)
    if refused is not None:
        raise InputError(f"--scheduler {scheduler!r}: no Dask scheduler answers there (nothing listens at "
                         f"{refused}: the connection is refused)")
    try:
        return Client(scheduler, timeout=CONNECT_SECONDS, set_as_default=False)
    except Exception as err:  # noqa: BLE001 - whatever Dask raises for an address it cannot reach
        reason = " ".join(str(err).split()) or type(err).__name__
        raise InputError(f"--scheduler {scheduler!r}: no Dask scheduler answers there within "
                         f"{CONNECT_SECONDS:g} s ({reason[:160]})") from None


def connect_executor(executor: str, scheduler: str | None) -> None:
    """Check, before any work, that the executor can run: for Dask, that the address is one and
    a scheduler answers there.

    Raises
    ------
    InputError
        Naming the option that is wrong.
    """
    if executor != "dask":
        return
    if not scheduler:
        raise InputError("--executor dask needs --scheduler ADDRESS (tcp://host:8786)")
    _client(validate_scheduler(scheduler)).close()


def _dask_map(fn, items: list, scheduler: str | None, ordered: bool) -> Iterator:
    """``fn`` of each item on a Dask distributed cluster (``scheduler`` is its address)."""
    if not scheduler:
        raise InputError("--executor dask needs --scheduler ADDRESS (tcp://host:8786)")
    from dask.distributed import as_completed

    client = _client(validate_scheduler(scheduler))
    try:
        futures = client.map(_WithSources(fn), items, pure=False)
        if ordered:
            for future in futures:
                yield future.result()
        else:
            for future in as_completed(futures):
                yield future.result()
    finally:
        client.close()


def parallel_map(fn, items: list, workers: int = 1, ordered: bool = True, cost=None, executor: str = "local",
                 scheduler: str | None = None, imports: tuple = ()) -> Iterator:
    """``fn`` of each item, in ``workers`` forked processes when ``workers > 1``: in the items'
    order when ``ordered`` (each as soon as it and those before it are done), else as they finish.
    ``cost(item)`` estimates each item's time: the costly ones are started first, so that no
    worker is left with a long item at the end. ``fn`` must be a module-level function. The
    workers ignore Ctrl-C (the parent ends them) and die with the parent; the modules ``imports``
    are imported before they are forked, once for all of them. ``executor="dask"``
    sends the work to the Dask cluster at ``scheduler`` instead."""
    if executor == "dask":
        yield from _dask_map(fn, items, scheduler, ordered)
        return
    workers = max(1, min(workers, len(items)))
    if workers == 1 or "fork" not in multiprocessing.get_all_start_methods():
        # without fork the workers would not inherit what this process derived: work here
        yield from map(fn, items)
        return
    order = list(range(len(items)))
    if cost is not None:
        order.sort(key=lambda i: -cost(items[i]))
    from .forks import shared_heap

    with shared_heap(imports):  # the workers are forked here, each sharing what this process derived
        pool = multiprocessing.get_context("fork").Pool(workers, initializer=_worker_start)
    try:
        done, next_index = {}, 0
        for index, result in pool.imap_unordered(_Indexed(fn), [(i, items[i]) for i in order], chunksize=1):
            if not ordered:
                yield result
                continue
            done[index] = result
            while next_index in done:
                yield done.pop(next_index)
                next_index += 1
        pool.close()
    finally:
        pool.terminate()
        pool.join()


def default_jobs() -> int:
    """Worker processes for ``check``: the cores this process may use, at most 4."""
    try:
        return max(1, min(4, len(os.sched_getaffinity(0))))
    except AttributeError:  # pragma: no cover - not on Linux
        return max(1, min(4, os.cpu_count() or 1))
