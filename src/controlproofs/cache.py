"""The derivation cache: built claims and what follows from them alone, kept on disk.

Deriving every claim takes seconds, so built claims are pickled into a cache folder
(``$XDG_CACHE_HOME/controlproofs``, by default ``~/.cache/controlproofs``; ``CONTROLPROOFS_CACHE``
names another, ``CONTROLPROOFS_CACHE=off`` turns it off). Each set of sources keeps a folder of
its own, so that work with one set never evicts another's:

- ``<key>/``: the lecture's claims (and installed packages' entry points). The key is a digest
  of every source file of the library and the derivations and of the versions of Python, SymPy,
  NumPy, SciPy and matplotlib. The newest :data:`KEEP_VERSIONS` keys are kept.
- ``own-<key>/``: the claims of one file of a ``--derivations`` folder, keyed by that key, the
  file, the folder's ``__init__.py`` and the folder's files it imports (followed through their
  imports): an edit of one file derives only its claims and those of the files that import it
  again. The newest :data:`KEEP_OWN` are kept.
- ``<key>/runs/<run>/``: what depends on the whole set loaded (the listing, the notes' data),
  one folder per set of folders and lecture setting. The newest :data:`KEEP_RUNS` are kept.

Derivations are cached, with what follows from them alone (symbolic decisions), and the verdict
of a ``check`` that passed (:func:`kept_verdict`): it follows from the claim's sources, the
library's, the versions above and the check's arguments (seed, draws, fixed parameters, answers),
all of them in its key, so the same check of the same sources gives it again. A verdict that did
not pass, or that SymPy or a limit left undecided, is never kept: it is checked anew each time.
``check --fresh`` runs every check again. The folder can be deleted at any time.
"""

from __future__ import annotations

import functools
import hashlib
import os
import pickle
import re
import shutil
import sys
from pathlib import Path
from typing import Callable

from . import discovery
from .pickling import dumps

#: How many versions of the library's sources keep their folders (the newest ones).
KEEP_VERSIONS = 3
#: How many versions of derivation folders of one's own keep theirs.
KEEP_OWN = 64
#: How many sets of sources (folders given, lecture in or out) keep their run folders.
KEEP_RUNS = 12
#: How many sets of ``check`` arguments keep their verdict, for each claim.
KEEP_VERDICTS = 8

_KEY = re.compile(r"[0-9a-f]{20}")


@functools.lru_cache(maxsize=None)
def base_folder() -> Path | None:
    """The cache's root folder, or None when caching is off."""
    setting = os.environ.get("CONTROLPROOFS_CACHE", "")
    if setting.lower() in ("off", "0", "no", "false"):
        return None
    try:
        return Path(setting) if setting else Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "controlproofs"
    except RuntimeError:  # no home folder: no cache
        return None


def _digest_files(digest, root: Path) -> None:
    paths = [root] if root.is_file() else sorted(root.rglob("*.py"))
    for path in paths:
        try:
            body = path.read_bytes()
        except OSError:
            body = b""
        digest.update(str(path.relative_to(root.parent if root.is_file() else root)).encode() + b"\0" + body + b"\0")
    digest.update(b"\1")


def source_key() -> str:
    """A digest of the library's and the lecture's sources, the installed entry points' modules
    and the versions of Python, SymPy, NumPy, SciPy and matplotlib: what a cached lecture claim
    depends on. Imports none of them."""
    return _source_key(discovery.generation())


@functools.lru_cache(maxsize=None)
def _source_key(_generation: int) -> str:
    from importlib import metadata, util

    digest = hashlib.sha256()
    roots = [Path(util.find_spec(m).origin).parent for m in ("controlproofs", discovery.LECTURE_PACKAGE)]
    for module in discovery.entry_point_modules():
        try:
            spec = util.find_spec(module)
        except (ImportError, ValueError):
            spec = None
        if spec is not None and spec.origin:
            roots.append(Path(spec.origin).parent if spec.submodule_search_locations else Path(spec.origin))
    for root in roots:
        _digest_files(digest, root)
    versions = [sys.version] + [metadata.version(lib) for lib in ("sympy", "numpy", "scipy", "matplotlib")]
    digest.update(repr(versions).encode())
    return digest.hexdigest()[:20]


def _folder_key(folder: Path) -> str:
    return _folder_key_at(folder, discovery.generation())


@functools.lru_cache(maxsize=None)
def _folder_key_at(folder: Path, _generation: int) -> str:
    digest = hashlib.sha256(source_key().encode() + b"\0" + str(folder).encode() + b"\0")
    _digest_files(digest, folder)
    return digest.hexdigest()[:20]


def cache_folder() -> Path | None:
    """Where the lecture's built claims are kept for this version of the sources (None: off)."""
    base = base_folder()
    return None if base is None else base / source_key()


def folder_for(module: str) -> Path | None:
    """Where the claims built by ``module`` are kept: its derivation folder's own cache folder,
    or the lecture's."""
    base = base_folder()
    if base is None:
        return None
    folder = discovery.folder_of(module)
    return base / source_key() if folder is None else base / f"own-{_module_key(folder, module.rsplit('.', 1)[-1])}"


def _imported_siblings(path: Path, names: set) -> set:
    """The names of the folder's modules that the file at ``path`` imports (``from . import a``,
    ``from .a import b``, ``import a``), read from its syntax tree; an unreadable file imports none."""
    import ast

    try:
        tree = ast.parse(path.read_text(encoding="utf-8"))
    except (OSError, SyntaxError, ValueError, UnicodeDecodeError):
        return set()
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            head = (node.module or "").split(".")[0]
            if node.level and not node.module:
                found |= {a.name for a in node.names}
            elif head:
                found.add(head)
        elif isinstance(node, ast.Import):
            found |= {a.name.split(".")[0] for a in node.names}
    return found & names


def _module_key(folder: Path, stem: str) -> str:
    return _module_key_at(folder, stem, discovery.generation())


@functools.lru_cache(maxsize=None)
def _module_key_at(folder: Path, stem: str, _generation: int) -> str:
    """The key of one module of a derivation folder: the library's sources, the folder, its
    ``__init__.py``, the module's file and every file of the folder it imports, transitively."""
    names = {p.stem for p in folder.glob("*.py")}
    digest = hashlib.sha256(source_key().encode() + b"\0" + str(folder).encode() + b"\0")
    wanted, seen = [stem, "__init__"], set()
    while wanted:
        name = wanted.pop()
        if name in seen or name not in names:
            continue
        seen.add(name)
        wanted += sorted(_imported_siblings(folder / f"{name}.py", names))
    for name in sorted(seen):
        _digest_files(digest, folder / f"{name}.py")
    return digest.hexdigest()[:20]


@functools.lru_cache(maxsize=None)
def _run_key(generation: int) -> str:
    given = [str(f) for f in discovery.folders()]
    digest = hashlib.sha256(repr((given, discovery.lecture_on())).encode())
    for folder in discovery.folders():
        digest.update(_folder_key(folder).encode())
    return digest.hexdigest()[:20]


def run_folder() -> Path | None:
    """Where what depends on the whole set of sources loaded is kept (the listing, the notes)."""
    folder = cache_folder()
    return None if folder is None else folder / "runs" / _run_key(discovery.generation())


LOADS = "loaded.json"


def recorded_loads() -> list | None:
    """The load errors (``[{"where", "message"}]``) this set of sources gave when it was loaded,
    with its listing, or None when either is not kept: ``list`` then needs no import of a
    derivation file of one's own (the run's key digests every file, so the same files load the
    same way)."""
    import json

    folder = run_folder()
    if folder is None or not (folder / "listing.json").is_file() or not (folder / LOADS).is_file():
        return None
    try:
        found = json.loads((folder / LOADS).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    ok = isinstance(found, list) and all(isinstance(e, dict) and {"where", "message"} <= set(e) for e in found)
    return found if ok else None


def record_loads(errors) -> None:
    """Keep the load errors of this set of sources (see :func:`recorded_loads`)."""
    import json

    from .files import write_atomic

    folder = run_folder()
    if folder is None:
        return
    try:
        folder.mkdir(parents=True, exist_ok=True)
        write_atomic(folder / LOADS, json.dumps([{"where": e.where, "message": e.message} for e in errors]))
    except OSError:  # a cache that cannot be written only costs time
        pass


def _prune(parent: Path, keep: int, pattern: re.Pattern, exclude: Path) -> None:
    """Delete all but the newest ``keep`` folders of ``parent`` named by ``pattern`` (never
    ``exclude``, the one being made)."""
    try:
        others = [p for p in parent.iterdir() if p != exclude and p.is_dir() and pattern.fullmatch(p.name)]
        others.sort(key=lambda p: p.stat().st_mtime, reverse=True)
        for old in others[keep - 1:]:
            shutil.rmtree(old, ignore_errors=True)
    except OSError:
        pass


def _made(folder: Path) -> None:
    """A new cache folder: prune its siblings of the same kind."""
    if folder.name.startswith("own-"):
        _prune(folder.parent, KEEP_OWN, re.compile(r"own-[0-9a-f]{20}"), folder)
    elif folder.parent.name == "runs":
        _prune(folder.parent, KEEP_RUNS, _KEY, folder)
    elif _KEY.fullmatch(folder.name):
        _prune(folder.parent, KEEP_VERSIONS, _KEY, folder)


def write(path: Path, obj) -> None:
    """Pickle ``obj`` to ``path`` atomically; a new cache folder prunes the old ones. A cache that
    cannot be written only costs time."""
    from .files import write_atomic

    try:
        if not path.parent.exists():
            path.parent.mkdir(parents=True, exist_ok=True)
            _made(path.parent)
        write_atomic(path, dumps(obj))
    except (OSError, pickle.PicklingError, TypeError, AttributeError):
        pass


def read(path: Path | None):
    """The object pickled at ``path``, or None (no file, a damaged or foreign one)."""
    if path is None or not path.is_file():
        return None
    try:
        with open(path, "rb") as f:
            return pickle.load(f)
    except Exception:  # noqa: BLE001 - a damaged or foreign file is no claim: derive anew
        return None


def claim_path(cid: str, module: str) -> Path | None:
    folder = folder_for(module)
    return None if folder is None else folder / (cid.replace("/", "--") + ".pickle")


_REMEMBERED: dict = {}


def remember(cid: str, module: str, key: tuple, compute: Callable):
    """``compute()``, kept in the derivation cache under ``key`` for claim ``cid`` (built by
    ``module``): for results that follow from the derivation alone (a symbolic decision), never
    for numeric checks. ``key`` must be picklable and say everything the result depends on."""
    path = claim_path(cid, module)
    path = None if path is None else path.with_suffix(".decisions.pickle")
    memo = _REMEMBERED.get(path)
    if memo is None:
        loaded = read(path)
        memo = loaded if isinstance(loaded, dict) else {}
        _REMEMBERED[path] = memo
    if key in memo:
        return memo[key]
    value = compute()
    memo[key] = value
    if path is not None:
        write(path, memo)
    return value


def _verdicts_path(cid: str, module: str) -> Path | None:
    path = claim_path(cid, module)
    return None if path is None else path.with_suffix(".verdicts.pickle")


def kept_verdict(cid: str, module: str, key: tuple) -> dict | None:
    """The verdict of an earlier check of ``cid`` with the arguments ``key`` (see
    :func:`keep_verdict`), or None."""
    kept = read(_verdicts_path(cid, module))
    found = kept.get(key) if isinstance(kept, dict) else None
    return found if isinstance(found, dict) else None


def keep_verdict(cid: str, module: str, key: tuple, verdict: dict) -> None:
    """Keep the verdict (a ``check --json`` entry) of checking ``cid`` with the arguments ``key``.
    One file per claim, so that parallel workers never write the same file; the newest
    :data:`KEEP_VERDICTS` argument sets of a claim are kept."""
    path = _verdicts_path(cid, module)
    if path is None:
        return
    kept = read(path)
    kept = kept if isinstance(kept, dict) else {}
    kept.pop(key, None)
    kept[key] = verdict
    while len(kept) > KEEP_VERDICTS:
        kept.pop(next(iter(kept)))
    write(path, kept)


CLEAN_LOAD = "loaded-cleanly"


def loaded_before(module: str) -> bool:
    """Whether ``module`` (of a derivation folder of one's own) loaded cleanly, in the bounded
    child and here, with the same sources (its key digests them and the files it imports)."""
    folder = folder_for(module)
    return folder is not None and (folder / CLEAN_LOAD).is_file()


def record_loaded(module: str) -> None:
    """Remember that ``module`` loaded cleanly (see :func:`loaded_before`)."""
    folder = folder_for(module)
    if folder is None:
        return
    try:
        if not folder.exists():
            folder.mkdir(parents=True, exist_ok=True)
            _made(folder)
        (folder / CLEAN_LOAD).write_text("")
    except OSError:
        pass


discovery.remember_loads(loaded_before, record_loaded)


def _durations_path(module: str) -> Path | None:
    folder = folder_for(module)
    return None if folder is None else folder / "durations"


def record_duration(cid: str, module: str, seconds: float) -> None:
    """Keep how long checking ``cid`` took (per draw), to start the long checks first next time.
    One small file per claim, so that parallel workers never write the same file."""
    folder = _durations_path(module)
    if folder is None:
        return
    try:
        folder.mkdir(parents=True, exist_ok=True)
        (folder / cid.replace("/", "--")).write_text(f"{seconds:.6f}\n")
    except OSError:
        pass


def duration(cid: str, module: str) -> float:
    """The last recorded time of checking ``cid``, per draw (0.1 s when none is known)."""
    folder = _durations_path(module)
    try:
        return float((folder / cid.replace("/", "--")).read_text()) if folder is not None else 0.1
    except (OSError, ValueError):
        return 0.1


def clear() -> None:
    """Forget the keys computed in this process (the sources changed on disk: a test)."""
    base_folder.cache_clear()
    _source_key.cache_clear()
    _folder_key_at.cache_clear()
    _run_key.cache_clear()
    _REMEMBERED.clear()
