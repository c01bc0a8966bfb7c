"""Find claims by id. Claims are built on first use, one builder at a time.

The derivations are the package ``controlproofs.derivations`` (the repository's
``derivations/`` folder). Its ``TOPICS`` lists the modules in lecture order; in each, a function
decorated with :func:`claim` builds one claim. Importing a module only registers its builders,
so ``check first-order/p`` never derives the double integrator.
"""

from __future__ import annotations

import difflib
import functools
import importlib
from typing import Callable

from .errors import InputError

_BUILDERS: dict = {}


def claim(cid: str) -> Callable:
    """Register the decorated function as the builder of claim ``cid``."""

    def register(build: Callable) -> Callable:
        if cid in _BUILDERS:
            raise ValueError(f"claim {cid} is built twice ({_BUILDERS[cid].__module__}, {build.__module__})")
        _BUILDERS[cid] = build
        return build

    return register


@functools.lru_cache(maxsize=None)
def claim_ids() -> tuple:
    """Every claim id, in lecture order."""
    for module in importlib.import_module("controlproofs.derivations").TOPICS:
        importlib.import_module(f"controlproofs.derivations.{module}")
    return tuple(_BUILDERS)


def resolve(ids) -> list:
    """The claim ids selected by ``ids`` (each an id or a prefix such as ``first-order/pd``).

    Raises
    ------
    InputError
        For an id that selects nothing, naming the nearest ids.
    """
    known = claim_ids()
    selected = []
    if isinstance(ids, str):
        raise TypeError("ids must be a list of claim ids or prefixes, not one string")
    for given in ids:
        if not isinstance(given, str):
            raise TypeError(f"a claim id is text such as 'first-order/pd', not {type(given).__name__} {given!r}")
        prefix = given.strip().rstrip("/")
        found = [c for c in known if c == prefix or c.startswith(prefix + "/")]
        if not found:
            topics = sorted({c.rsplit("/", 1)[0] for c in known})
            near = difflib.get_close_matches(prefix, list(known) + topics, 3, 0.6)
            hint = f"; did you mean {', '.join(near)}?" if near else "; 'controlproofs list' shows them"
            raise InputError(f"unknown claim id {given!r}{hint}")
        selected += [c for c in found if c not in selected]
    return selected


@functools.lru_cache(maxsize=None)
def get_claim(cid: str):
    """The claim with id ``cid``, built on first use.

    >>> get_claim("first-order/p/closed-loop").quantity("v_dot").derived
    d - k_p*v
    """
    if not isinstance(cid, str):
        raise TypeError(f"a claim id is text such as 'first-order/p/closed-loop', not {type(cid).__name__} {cid!r}")
    found = resolve([cid])
    if found != [cid]:
        raise InputError(f"{cid!r} names {len(found)} claims; give one of {', '.join(found)}")
    built = _BUILDERS[cid]()
    if built.id != cid:
        raise ValueError(f"the builder of {cid} made {built.id}")
    return built


def find_claims(ids=()) -> list:
    """The claims selected by ``ids`` (all claims when empty), in lecture order."""
    return [get_claim(c) for c in (resolve(ids) if ids else claim_ids())]


def all_claims() -> list:
    return find_claims(())
