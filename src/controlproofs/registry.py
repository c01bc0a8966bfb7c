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
import importlib.util
import hashlib
import importlib
import os
import pickle
import re
import sys
from pathlib import Path
from typing import Callable

from .errors import InputError

_BUILDERS: dict = {}
_ID = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*(/[A-Za-z0-9][A-Za-z0-9_.-]*)*$")


def claim(cid: str) -> Callable:
    """Register the decorated function as the builder of claim ``cid``; visible at once.

    An id is words of letters, digits, ``-``, ``_`` and ``.`` joined by ``/``
    (``my-course/pid/hurwitz``). The same builder loaded again (its module imported a second
    time) replaces itself; another builder of the same id is an error.
    """
    if not isinstance(cid, str) or not _ID.match(cid) or len(cid) > 200:
        raise ValueError(f"{cid!r} is not a claim id: words of letters, digits, '-', '_', '.' joined by '/'")

    def register(build: Callable) -> Callable:
        old = _BUILDERS.get(cid)
        if old is not None and (_origin(old) != _origin(build)):
            raise ValueError(f"claim {cid} is built twice ({_origin(old)[0]}, {_origin(build)[0]})")
        _BUILDERS[cid] = build
        if old is not None:  # a module imported again: forget the claim its old builder made
            get_claim.cache_clear()
        return build

    return register


def _origin(build: Callable) -> tuple:
    code = getattr(build, "__code__", None)
    return (code.co_filename if code else build.__module__, build.__qualname__)


# --- where derivations come from -----------------------------------------------------------------
#
# The package's own derivations (the modules of controlproofs.derivations, discovered; TOPICS only
# orders them), the modules named by installed packages' entry points (group
# "controlproofs.derivations"), and folders given with --derivations (add_derivations). A module
# that fails to import is recorded with its file and line, and the others still load.

ENTRY_POINT_GROUP = "controlproofs.derivations"
_FOLDERS: list = []
_LOADED: dict = {}  # module name -> None, or the LoadError it raised
_LECTURE = {"on": True}


class LoadError:
    """A derivation module that raised while loading: where and what."""

    def __init__(self, module: str, where: str, message: str):
        self.module, self.where, self.message = module, where, message

    def __str__(self) -> str:
        return f"{self.where}: {self.message}"


def add_derivations(folder, lecture: bool = True) -> None:
    """Load the derivation files (``*.py``) of ``folder`` beside the lecture's (``lecture=False``
    leaves the lecture's own out). A folder is a package: its files may import each other
    (``from .plant import ...``).

    Raises
    ------
    InputError
        When ``folder`` is not a readable folder of Python files.
    """
    path = Path(folder).expanduser()
    if not path.is_dir():
        raise InputError(f"--derivations {str(folder)!r}: not a folder")
    if not any(p.suffix == ".py" for p in path.iterdir()):
        raise InputError(f"--derivations {str(folder)!r}: holds no .py derivation files")
    path = path.resolve()
    if path not in _FOLDERS:
        _FOLDERS.append(path)
    _LECTURE["on"] = _LECTURE["on"] and lecture
    _sources_changed()


def derivation_sources() -> tuple:
    """The derivation folders loaded and whether the lecture's are: what :func:`use_sources`
    needs to load the same elsewhere (a worker on another machine)."""
    return tuple(str(f) for f in _FOLDERS), _LECTURE["on"]


def use_sources(folders, lecture: bool) -> None:
    """Load the derivation ``folders`` (as :func:`add_derivations`) unless they are loaded."""
    for folder in folders:
        if Path(folder) not in _FOLDERS:
            add_derivations(folder, lecture)
    if not lecture and _LECTURE["on"]:
        _LECTURE["on"] = False
        _sources_changed()


def _sources_changed() -> None:
    _loaded_ids.cache_clear()
    source_key.cache_clear()
    cache_folder.cache_clear()


def _folder_package(folder: Path) -> str:
    """The package name a derivation folder is loaded as (one per folder, stable across runs)."""
    name = "controlproofs_user_" + hashlib.sha256(str(folder).encode()).hexdigest()[:10]
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, folder / "__init__.py",
                                                      submodule_search_locations=[str(folder)])
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        if (folder / "__init__.py").is_file():
            spec.loader.exec_module(module)
    return name


def _package_modules() -> list:
    """The modules of controlproofs.derivations that may hold derivations, in lecture order:
    those TOPICS names first, in its order, then any other file (never dropped)."""
    import pkgutil

    package = importlib.import_module("controlproofs.derivations")
    found = [m.name for m in pkgutil.walk_packages(package.__path__, "controlproofs.derivations.") if not m.ispkg]
    order = {f"controlproofs.derivations.{t}": i for i, t in enumerate(getattr(package, "TOPICS", ()))}
    return sorted(found, key=lambda m: (order.get(m, len(order)), m))


def _entry_point_modules() -> list:
    from importlib import metadata

    try:
        points = metadata.entry_points(group=ENTRY_POINT_GROUP)
    except TypeError:  # pragma: no cover - Python < 3.10
        points = metadata.entry_points().get(ENTRY_POINT_GROUP, ())
    return sorted({p.value.split(":")[0] for p in points})


def _folder_modules() -> list:
    out = []
    for folder in _FOLDERS:
        package = _folder_package(folder)
        out += [f"{package}.{p.stem}" for p in sorted(folder.glob("*.py")) if p.stem != "__init__"]
    return out


def derivation_modules() -> list:
    """Every module derivations are loaded from, in order."""
    return (_package_modules() if _LECTURE["on"] else []) + _entry_point_modules() + _folder_modules()


def _import(module: str) -> None:
    if module in _LOADED:
        return
    try:
        importlib.import_module(module)
        _LOADED[module] = None
    except Exception as err:  # a user's file that raises: say where, and load the others
        _LOADED[module] = LoadError(module, _where(err, module), f"{type(err).__name__}: {err}")


def _where(err: BaseException, module: str) -> str:
    """``file:line`` of the innermost frame of the failing module's own file (else the last one)."""
    import traceback

    spec_file = getattr(sys.modules.get(module), "__file__", None)
    frames = traceback.extract_tb(err.__traceback__)
    if isinstance(err, SyntaxError) and err.filename:
        return f"{err.filename}:{err.lineno}"
    mine = [f for f in frames if spec_file and f.filename == spec_file] or frames
    return f"{mine[-1].filename}:{mine[-1].lineno}" if mine else module


def load_errors() -> list:
    """The derivation modules that raised while loading (:class:`LoadError`), in order."""
    claim_ids()
    return [e for e in _LOADED.values() if e is not None]


def _module_of(cid: str) -> str:
    return _BUILDERS[cid].__module__


@functools.lru_cache(maxsize=None)
def _loaded_ids() -> tuple:
    modules = derivation_modules()
    for module in modules:
        _import(module)
    rank = {m: i for i, m in enumerate(modules)}
    order = {c: i for i, c in enumerate(_BUILDERS)}  # registration order within a module
    return tuple(sorted(order, key=lambda c: (rank.get(_module_of(c), len(rank)), order[c])))


def claim_ids() -> tuple:
    """Every claim id: the loaded derivations' in lecture order, then any registered since (a
    claim registered at any time is visible)."""
    ids = _loaded_ids()
    if len(ids) != len(_BUILDERS) or any(c not in _BUILDERS for c in ids):
        extra = [c for c in _BUILDERS if c not in ids]
        ids = tuple(c for c in ids if c in _BUILDERS) + tuple(extra)
    return tuple(c for c in ids if in_use(_module_of(c)))


def in_use(module: str) -> bool:
    """Whether a module's claims and figures are part of this run (the lecture's may be left out)."""
    return _LECTURE["on"] or not module.startswith("controlproofs.derivations.")


def resolve(ids) -> list:
    """The claim ids selected by ``ids`` (each an id or a prefix such as ``first-order/pd``).

    Raises
    ------
    InputError
        For an id that selects nothing, naming the nearest ids.
    """
    return _select(claim_ids(), ids)


def _select(known, ids) -> list:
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
    built = _build(cid)
    if built.id != cid:
        raise ValueError(f"the builder of {cid} made {built.id}")
    _store(cid, built)
    return built


#: Seconds one claim's derivation may take (the lecture's take under 3 s each here).
DERIVE_SECONDS = 60.0


def _build(cid: str):
    """Run the builder of ``cid`` under :data:`DERIVE_SECONDS`. A derivation of one's own that
    raises is a :class:`DerivationError` naming its file and line; the lecture's raising is a
    fault of controlproofs and propagates as it is."""
    from .errors import DerivationError
    from .limits import time_limit

    from .limits import LimitError

    build = _BUILDERS[cid]
    try:
        with time_limit(DERIVE_SECONDS, f"deriving {cid}"):
            return build()
    except LimitError:
        raise
    except Exception as err:
        if build.__module__.startswith("controlproofs."):
            raise
        import traceback

        frames = traceback.extract_tb(err.__traceback__)
        theirs = [f for f in frames if f.filename == _origin(build)[0]] or frames
        where = f"{theirs[-1].filename}:{theirs[-1].lineno}" if theirs else build.__module__
        raise DerivationError(f"{cid}: its derivation raised at {where}: {type(err).__name__}: {err}") from err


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
    """A digest of every source file of the library and the derivations (the package's, the
    folders given, the entry points') and of the versions of Python, SymPy, NumPy, SciPy and
    matplotlib: what a cached result depends on. Imports none of them."""
    from importlib import metadata, util

    digest = hashlib.sha256()
    roots = [Path(util.find_spec(m).origin).parent for m in ("controlproofs", "controlproofs.derivations")]
    roots += list(_FOLDERS)
    for module in _entry_point_modules():
        try:
            spec = util.find_spec(module)
        except (ImportError, ValueError):
            spec = None
        if spec is not None and spec.origin:
            roots.append(Path(spec.origin).parent if spec.submodule_search_locations else Path(spec.origin))
    for root in roots:
        paths = [root] if root.is_file() else sorted(root.rglob("*.py"))
        for path in paths:
            digest.update(str(path.relative_to(root.parent if root.is_file() else root)).encode() + b"\0"
                          + path.read_bytes() + b"\0")
        digest.update(b"\1")
    digest.update(repr(_LECTURE["on"]).encode())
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


def _dumps(obj) -> bytes:
    import io

    buffer = io.BytesIO()
    _Pickler(buffer, protocol=pickle.HIGHEST_PROTOCOL).dump(obj)
    return buffer.getvalue()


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
    from .files import write_atomic

    try:
        if not path.parent.exists():
            path.parent.mkdir(parents=True, exist_ok=True)
            _prune(path.parent)
        write_atomic(path, _dumps(obj))
    except (OSError, pickle.PicklingError, TypeError, AttributeError):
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


def listing(ids=()) -> list:
    """``[{"id", "statement", "quantities"}]`` of the claims ``ids`` select (all when empty), from
    the derivation cache when it has them: ``controlproofs list`` then needs no SymPy.

    Raises
    ------
    InputError
        For an id that selects nothing, naming the nearest ids.
    """
    import json

    folder = cache_folder()
    path = None if folder is None else folder / "listing.json"
    entries = None
    if path is not None and path.is_file():
        try:
            entries = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            entries = None
    if not isinstance(entries, list):
        from .errors import DerivationError
        from .limits import LimitError

        entries = []
        for cid in claim_ids():
            try:
                c = get_claim(cid)
                entries.append({"id": c.id, "statement": c.statement, "quantities": [q.name for q in c.quantities]})
            except (DerivationError, LimitError) as err:  # a derivation of one's own that fails: listed as such
                entries.append({"id": cid, "statement": f"(could not be derived: {' '.join(str(err).split())})",
                                "quantities": []})
        if path is not None:
            from .files import write_atomic

            try:
                write_atomic(path, json.dumps(entries))
            except OSError:  # a cache that cannot be written only costs time
                pass
    if not ids:
        return entries
    by_id = {e["id"]: e for e in entries}
    return [by_id[c] for c in _select(list(by_id), ids)]


def find_claims(ids=()) -> list:
    """The claims selected by ``ids`` (all claims when empty), in lecture order."""
    return [get_claim(c) for c in (resolve(ids) if ids else claim_ids())]


def all_claims() -> list:
    return find_claims(())


# --- topics: one derivation module each, the pages of the notes ----------------------------------


def topics() -> list:
    """The topics in lecture order, one per derivation module with a claim or a figure:
    ``{"slug", "module", "title", "text", "section", "claims", "figures"}``. The slug is what the
    module's claim ids share (``first-order/pd``); the title and text are the module's docstring;
    ``section`` is the section the topic opens (the package's ``SECTIONS``, or a module's own
    ``SECTION``), or None."""
    import inspect

    from .portraits import figure_modules

    ids = claim_ids()
    figures = figure_modules()
    package = importlib.import_module("controlproofs.derivations")
    sections = {f"controlproofs.derivations.{m}": title for m, title in getattr(package, "SECTIONS", {}).items()}
    modules = list(dict.fromkeys([_module_of(c) for c in ids] + list(figures.values())))
    out = []
    for name in modules:
        mine = [c for c in ids if _module_of(c) == name]
        drawn = [f for f, m in figures.items() if m == name]
        if not mine and not drawn:
            continue
        module = sys.modules.get(name) or importlib.import_module(name)
        parts = [c.split("/") for c in mine]
        if len(mine) > 1:
            common = []
            for part in zip(*parts):
                if len(set(part)) > 1:
                    break
                common.append(part[0])
        else:
            common = parts[0] if parts else [name.rsplit(".", 1)[-1].replace("_", "-")]
        doc = inspect.getdoc(module) or name.rsplit(".", 1)[-1]
        title, _, text = doc.partition("\n\n")
        out.append({"slug": "/".join(common) or name.rsplit(".", 1)[-1], "module": name, "title": " ".join(title.split()),
                    "text": text.strip(), "section": getattr(module, "SECTION", None) or sections.get(name),
                    "claims": mine, "figures": drawn})
    return out
