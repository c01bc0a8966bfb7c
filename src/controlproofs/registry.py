"""Find claims by id. Claims are built on first use, one builder at a time, and cached on disk.

The derivations are the package ``controlproofs.derivations`` (the repository's
``derivations/`` folder). Its ``TOPICS`` lists the modules in lecture order; in each, a function
decorated with :func:`claim` builds one claim. Importing a module only registers its builders,
so ``check first-order/p`` never derives the double integrator.

A built claim is stored (pickled) in the derivation cache, a folder under
``$XDG_CACHE_HOME/controlproofs`` (``~/.cache/controlproofs``; ``CONTROLPROOFS_CACHE`` names
another, ``CONTROLPROOFS_CACHE=off`` turns it off). Its key is the content of every source file of
the library and of the derivations and the versions of Python, SymPy, NumPy, SciPy and
matplotlib, so a change to any of them derives anew; the folder can be deleted at any time, and
only the newest three versions of the sources keep theirs. Only derivations (and what follows
from them alone, such as symbolic decisions) are cached: numeric checks always run.
"""

from __future__ import annotations

import difflib
import functools
import hashlib
import importlib
import os
import pickle
import sys
import tempfile
from pathlib import Path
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
    cached = _load(cid)
    if cached is not None:
        return cached
    built = _BUILDERS[cid]()
    if built.id != cid:
        raise ValueError(f"the builder of {cid} made {built.id}")
    _store(cid, built)
    return built


# --- the derivation cache -------------------------------------------------------------------------


@functools.lru_cache(maxsize=None)
def cache_folder() -> Path | None:
    """Where built claims are kept for this version of the sources, or None when caching is off."""
    setting = os.environ.get("CONTROLPROOFS_CACHE", "")
    if setting.lower() in ("off", "0", "no", "false"):
        return None
    try:
        base = Path(setting) if setting else Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "controlproofs"
    except RuntimeError:  # no home folder: no cache
        return None
    return base / source_key()


@functools.lru_cache(maxsize=None)
def source_key() -> str:
    """A digest of every source file of the library and the derivations and of the versions of
    Python, SymPy, NumPy, SciPy and matplotlib: what a cached result depends on. Imports none of them."""
    from importlib import metadata, util

    digest = hashlib.sha256()
    for module in ("controlproofs", "controlproofs.derivations"):
        root = Path(util.find_spec(module).origin).parent
        for path in sorted(root.rglob("*.py")):
            digest.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes() + b"\0")
    versions = [sys.version] + [metadata.version(lib) for lib in ("sympy", "numpy", "scipy", "matplotlib")]
    digest.update(repr(versions).encode())
    return digest.hexdigest()[:20]


def _relational(cls, lhs, rhs):
    """A relation rebuilt as it was stored, without deciding it again (which is slow for ``Eq``)."""
    return cls(lhs, rhs, evaluate=False)


class _Pickler(pickle.Pickler):
    """Pickles SymPy relations so that loading them does not re-run their evaluation: that was
    most of the time of reading a claim back."""

    def reducer_override(self, obj):
        import sympy as sp

        if isinstance(obj, sp.core.relational.Relational) and type(obj).__new__ is not object.__new__:
            return _relational, (type(obj), obj.lhs, obj.rhs)
        return NotImplemented


def _dump(obj, f) -> None:
    _Pickler(f, protocol=pickle.HIGHEST_PROTOCOL).dump(obj)


def _cache_path(cid: str) -> Path | None:
    folder = cache_folder()
    return None if folder is None else folder / (cid.replace("/", "--") + ".pickle")


def _load(cid: str):
    path = _cache_path(cid)
    if path is None or not path.is_file():
        return None
    try:
        with open(path, "rb") as f:
            claim = pickle.load(f)
    except Exception:  # a damaged or foreign file is no claim: derive anew
        return None
    return claim if getattr(claim, "id", None) == cid else None


#: How many versions of the sources keep their cache folders (the newest ones).
KEEP_VERSIONS = 3


def _prune(folder: Path) -> None:
    """Delete the cache folders of all but the newest :data:`KEEP_VERSIONS` source versions
    beside ``folder`` (only folders named like a key: 20 hex digits)."""
    import re
    import shutil

    try:
        others = [p for p in folder.parent.iterdir() if p != folder and p.is_dir() and re.fullmatch(r"[0-9a-f]{20}", p.name)]
        others.sort(key=lambda p: p.stat().st_mtime, reverse=True)
        for old in others[KEEP_VERSIONS - 1:]:
            shutil.rmtree(old, ignore_errors=True)
    except OSError:
        pass


def _write(path: Path, obj) -> None:
    """Pickle ``obj`` to ``path`` atomically (beside it, then renamed); a new cache folder prunes
    the old ones. A cache that cannot be written only costs time."""
    try:
        if not path.parent.exists():
            path.parent.mkdir(parents=True, exist_ok=True)
            _prune(path.parent)
        with tempfile.NamedTemporaryFile(dir=path.parent, prefix=".partial-", delete=False) as f:
            _dump(obj, f)
        os.replace(f.name, path)
    except (OSError, pickle.PicklingError, TypeError, AttributeError):
        try:
            os.unlink(f.name)
        except (OSError, NameError, UnboundLocalError):
            pass


def _store(cid: str, claim) -> None:
    path = _cache_path(cid)
    if path is not None:
        _write(path, claim)


_REMEMBERED: dict = {}


def remember(cid: str, key: tuple, compute: Callable):
    """``compute()``, kept in the derivation cache under ``key`` for claim ``cid``: for results
    that follow from the derivation alone (a symbolic decision), never for numeric checks.
    ``key`` must be picklable and say everything the result depends on."""
    memo = _REMEMBERED.get(cid)
    path = _cache_path(cid)
    path = None if path is None else path.with_suffix(".decisions.pickle")
    if memo is None:
        memo = {}
        if path is not None and path.is_file():
            try:
                with open(path, "rb") as f:
                    loaded = pickle.load(f)
                memo = loaded if isinstance(loaded, dict) else {}
            except Exception:  # a damaged file: decide anew
                memo = {}
        _REMEMBERED[cid] = memo
    if key in memo:
        return memo[key]
    value = compute()
    memo[key] = value
    if path is not None:
        _write(path, memo)
    return value


def _durations_path() -> Path | None:
    folder = cache_folder()
    return None if folder is None else folder / "durations"


def record_duration(cid: str, seconds: float) -> None:
    """Keep how long checking ``cid`` took (per draw), to start the long checks first next time.
    One small file per claim, so that parallel workers never write the same file."""
    folder = _durations_path()
    if folder is None:
        return
    try:
        folder.mkdir(parents=True, exist_ok=True)
        (folder / cid.replace("/", "--")).write_text(f"{seconds:.6f}\n")
    except OSError:
        pass


def duration(cid: str) -> float:
    """The last recorded time of checking ``cid``, per draw (0.1 s when none is known)."""
    folder = _durations_path()
    try:
        return float((folder / cid.replace("/", "--")).read_text()) if folder is not None else 0.1
    except (OSError, ValueError):
        return 0.1


def find_claims(ids=()) -> list:
    """The claims selected by ``ids`` (all claims when empty), in lecture order."""
    return [get_claim(c) for c in (resolve(ids) if ids else claim_ids())]


def all_claims() -> list:
    return find_claims(())


# --- topics: one derivation module each, the pages of the notes ----------------------------------


def topics() -> list:
    """The topics in lecture order, one per derivation module: ``{"slug", "module", "title",
    "text", "section", "claims", "figures"}``. The slug is what the module's claim ids share
    (``first-order/pd``); the title and text are the module's docstring; ``section`` is the
    lecture's section the topic opens, or None."""
    import inspect

    from .portraits import figure_modules

    package = importlib.import_module("controlproofs.derivations")
    ids = claim_ids()
    figures = figure_modules()
    sections = getattr(package, "SECTIONS", {})
    out = []
    for module in package.TOPICS:
        name = f"controlproofs.derivations.{module}"
        mine = [c for c in ids if _BUILDERS[c].__module__ == name]
        parts = [c.split("/") for c in mine]
        common = [p[0] for p in zip(*parts) if len(set(p)) == 1] if len(mine) > 1 else parts[0]
        doc = inspect.getdoc(importlib.import_module(name)) or module
        title, _, text = doc.partition("\n\n")
        out.append({"slug": "/".join(common), "module": module, "title": " ".join(title.split()),
                    "text": text.strip(), "section": sections.get(module), "claims": mine,
                    "figures": [f for f, m in figures.items() if m == name]})
    return out
