"""Forking: what a forked process inherits, and what it would otherwise make again.

:func:`shared_heap` is where :mod:`controlproofs.limits` forks a bounded child and
:mod:`controlproofs.executor` its pool of workers: the modules each child would import for itself
are imported there once, and the parent's objects are frozen for the children's collector.
"""

from __future__ import annotations

import contextlib
import os
import sys


def can_fork() -> bool:
    """Whether this process can fork (not on Windows)."""
    return hasattr(os, "fork") and sys.platform != "win32"


# What a child imports for itself, each child again, unless the process that forks it has: named
# by the forks whose children do that work, for shared_heap to import once before them.

#: What symbolic work imports: SymPy's ``simplify`` imports ``sympy.physics.units`` (0.2 s) on its
#: first call.
SYMBOLIC_IMPORTS = ("sympy.physics.units",)

#: What a simulation imports (0.4 s in a new process).
SIMULATION_IMPORTS = ("scipy.integrate",)

#: What checking a claim or judging an answer imports: both.
CHECK_IMPORTS = SYMBOLIC_IMPORTS + SIMULATION_IMPORTS


@contextlib.contextmanager
def shared_heap(imports: tuple = ()):
    """Fork inside this block: the children's garbage collector leaves the objects they inherit
    alone (:func:`gc.freeze`), so that it does not copy every page of the parent's heap that it
    would walk; this process's collector has them back when the block ends. The modules
    ``imports`` are imported first, here once rather than in every child."""
    import gc
    import importlib

    for name in imports:
        importlib.import_module(name)
    parent = os.getpid()
    gc.freeze()
    try:
        yield
    finally:
        if os.getpid() == parent:  # a child keeps them frozen
            gc.unfreeze()
