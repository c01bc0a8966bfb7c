"""Find claims by id. Claims are built on first use, one builder at a time, and cached on disk.

A function decorated with :func:`claim` builds one claim. Derivation modules are found and
loaded by :mod:`controlproofs.discovery`; importing a module only registers its builders, so
``check first-order/p`` never derives the double integrator. A built claim is kept in the
derivation cache (:mod:`controlproofs.cache`).

A builder runs in a child process under :data:`DERIVE_SECONDS` and a memory limit
(:func:`~controlproofs.limits.run_bounded`). A derivation of one's own that raises, returns
something other than its claim, or runs away is the user's error (:class:`DerivationError`,
naming its file and line); the lecture's raising is a fault of controlproofs and propagates as
it is.
"""

from __future__ import annotations

import difflib
import functools
import re
from typing import Callable

from . import cache, discovery
from .discovery import add_derivations, derivation_sources, in_use, load_errors, use_sources  # noqa: F401
from .errors import DerivationError, InputError
from .prose import plain

_BUILDERS: dict = {}
_ID = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*(/[A-Za-z0-9][A-Za-z0-9_.-]*)*$")
#: Seconds one claim's derivation may take (the lecture's take under 3 s each here).
DERIVE_SECONDS = 60.0


def claim(cid: str) -> Callable:
    """Register the decorated function as the builder of claim ``cid``; visible at once.

    An id is words of letters, digits, ``-``, ``_`` and ``.`` joined by ``/``
    (``my-course/pid/hurwitz``). The same builder loaded again (its module imported a second
    time) replaces itself; another builder of the same id is an error naming both.

    Examples
    --------
    The decorator of a derivation function (``@cp.claim("my-course/pid/hurwitz")`` above it); an id
    is words joined by ``/``:

    >>> import controlproofs as cp
    >>> callable(cp.claim("my-course/pid/hurwitz"))
    True
    >>> try:
    ...     cp.claim("not an id")
    ... except ValueError as err:
    ...     print(err)
    ...
    'not an id' is not a claim id: words of letters, digits, '-', '_', '.' joined by '/'
    """
    if not isinstance(cid, str) or not _ID.match(cid) or len(cid) > 200:
        raise ValueError(f"{cid!r} is not a claim id: words of letters, digits, '-', '_', '.' joined by '/'")

    def register(build: Callable) -> Callable:
        old = _BUILDERS.get(cid)
        if old is not None and _origin(old) != _origin(build):
            raise ValueError(f"claim {cid} is built twice: by {_place(build)} and before by {_place(old)}")
        _BUILDERS[cid] = build
        if old is not None:  # a module imported again: forget the claim its old builder made
            get_claim.cache_clear()
        return build

    return register


def _origin(build: Callable) -> tuple:
    code = getattr(build, "__code__", None)
    return (code.co_filename if code else build.__module__, build.__qualname__)


def _place(build: Callable) -> str:
    """``file:line`` of a builder's definition."""
    code = getattr(build, "__code__", None)
    return f"{code.co_filename}:{code.co_firstlineno}" if code else build.__module__


def module_of(cid: str) -> str:
    """The module whose builder makes claim ``cid``."""
    return _BUILDERS[cid].__module__


@functools.lru_cache(maxsize=None)
def _loaded_ids(generation: int) -> tuple:
    modules = discovery.load_all()
    rank = {m: i for i, m in enumerate(modules)}
    order = {c: i for i, c in enumerate(_BUILDERS)}  # registration order within a module
    return tuple(sorted(order, key=lambda c: (rank.get(module_of(c), len(rank)), order[c])))


def claim_ids() -> tuple:
    """Every claim id: the loaded derivations' in lecture order, then any registered since (a
    claim registered at any time is visible).

    Examples
    --------
    The ids of every registered claim, in lecture order:

    >>> import controlproofs as cp
    >>> cp.claim_ids()[:3]
    ('first-order/feedforward', 'first-order/p/closed-loop', 'first-order/p/ultimate-bound')
    """
    ids = _loaded_ids(discovery.generation())
    if len(ids) != len(_BUILDERS) or any(c not in _BUILDERS for c in ids):
        extra = [c for c in _BUILDERS if c not in ids]
        ids = tuple(c for c in ids if c in _BUILDERS) + tuple(extra)
    return tuple(c for c in ids if in_use(module_of(c)))


def is_own(cid: str) -> bool:
    """Whether claim ``cid`` comes from a derivation of one's own (not the lecture's)."""
    return cid in _BUILDERS and discovery.is_own(module_of(cid))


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

    Raises
    ------
    InputError
        For an id that names no claim, or several.
    DerivationError
        When a derivation of one's own raised, returned something other than its claim, or ran
        past its time or memory limit (the message names its file and line).
    """
    if not isinstance(cid, str):
        raise TypeError(f"a claim id is text such as 'first-order/p/closed-loop', not {type(cid).__name__} {cid!r}")
    found = resolve([cid])
    if found != [cid]:
        raise InputError(f"{cid!r} names {len(found)} claims; give one of {', '.join(found)}")
    path = cache.claim_path(cid, module_of(cid))
    cached = cache.read(path)
    if getattr(cached, "id", None) == cid:
        return cached
    built = _build(cid)
    if path is not None:
        cache.write(path, built)
    return built


def _build(cid: str):
    """Run the builder of ``cid`` in a bounded child (:data:`DERIVE_SECONDS`)."""
    from .forks import SYMBOLIC_IMPORTS
    from .limits import LimitError, run_bounded

    try:
        return run_bounded(_run_builder, cid, seconds=DERIVE_SECONDS, what=f"deriving {cid}", imports=SYMBOLIC_IMPORTS)
    except LimitError as err:
        if is_own(cid):
            raise DerivationError(f"{cid}: its derivation at {_place(_BUILDERS[cid])}: {err}") from None
        raise


def prebuild(ids, workers: int = 1) -> None:
    """Derive ahead the lecture's claims among ``ids`` that the cache lacks: one bounded child per
    derivation module (``workers`` at a time) builds that module's claims in turn, the module
    under :data:`DERIVE_SECONDS` as one claim is, so that what they share (the loops a module's
    helpers make once) is derived once, not again in a child of its own for each claim (the
    lecture's 44 claims from an empty cache: ``list`` 8.3 -> 5.1 s here). For a run that needs
    them all (a check, the notes, the listing). A claim that fails there, or the rest of a module
    whose child ran out of time, is left to :func:`get_claim`, which derives it alone and reports
    it as it always does. A derivation of one's own is not built ahead: its builder is the user's
    code, run as often as :func:`get_claim` runs it."""
    from .executor import parallel_map

    modules: dict = {}
    for cid in ids:
        if cid not in _BUILDERS or is_own(cid):
            continue
        path = cache.claim_path(cid, module_of(cid))
        if path is not None and not path.is_file():  # not kept yet, and a cache to keep it in
            modules.setdefault(module_of(cid), []).append(cid)
    if modules:
        for _ in parallel_map(_prebuild_module, list(modules.values()), workers):
            pass


def _prebuild_module(ids: list) -> None:
    from .forks import SYMBOLIC_IMPORTS
    from .limits import LimitError, run_bounded

    try:
        run_bounded(_build_in_turn, ids, seconds=DERIVE_SECONDS, what=f"deriving {module_of(ids[0])}",
                    imports=SYMBOLIC_IMPORTS)
    except LimitError:  # what it did not build, get_claim builds, each claim in a child of its own
        pass


def _build_in_turn(ids: list) -> None:
    """In the module's child (under its limit): each claim built and kept in the cache."""
    from .limits import LimitError

    for cid in ids:
        try:
            built = _run_builder(cid)
        except (DerivationError, LimitError):  # get_claim derives it again, and says why it fails
            continue
        cache.write(cache.claim_path(cid, module_of(cid)), built)


def _run_builder(cid: str):
    """The builder's claim, checked to be the claim ``cid``; a user's mistake as a
    :class:`DerivationError` naming the file and line."""
    import traceback

    build = _BUILDERS[cid]
    own = is_own(cid)
    try:
        built = build()
    except SystemExit as err:
        raise DerivationError(f"{cid}: its derivation at {_place(build)} called sys.exit({err.code!r}); a "
                              "derivation returns its claim") from None
    except Exception as err:
        if not own:
            raise
        frames = traceback.extract_tb(err.__traceback__)
        theirs = [f for f in frames if f.filename == _origin(build)[0]] or frames
        where = f"{theirs[-1].filename}:{theirs[-1].lineno}" if theirs else build.__module__
        raise DerivationError(f"{cid}: its derivation raised at {where}: {type(err).__name__}: "
                              f"{' '.join(str(err).split())}") from None
    made = getattr(built, "id", None)
    if not isinstance(made, str) or not hasattr(built, "quantities"):
        shown = repr(built)
        shown = shown if len(shown) <= 60 else shown[:57] + "..."
        raise DerivationError(f"{cid}: its derivation at {_place(build)} returned {type(built).__name__} {shown}, "
                              "not a claim; return make_claim(...)")
    if made != cid:
        raise DerivationError(f"{cid}: its derivation at {_place(build)} made the claim {made!r}; give make_claim "
                              f"the id {cid!r}")
    return built


def record_duration(cid: str, seconds: float) -> None:
    """Keep how long checking ``cid`` took (per draw), to start the long checks first next time."""
    if cid in _BUILDERS:
        cache.record_duration(cid, module_of(cid), seconds)


def duration(cid: str) -> float:
    """The last recorded time of checking ``cid``, per draw (0.1 s when none is known)."""
    return cache.duration(cid, module_of(cid)) if cid in _BUILDERS else 0.1


def kept_verdict(cid: str, key: tuple) -> dict | None:
    """The verdict an earlier check of ``cid`` with arguments ``key`` gave; see
    :func:`controlproofs.cache.kept_verdict`."""
    return cache.kept_verdict(cid, module_of(cid), key) if cid in _BUILDERS else None


def keep_verdict(cid: str, key: tuple, verdict: dict) -> None:
    """Keep the verdict of checking ``cid`` with arguments ``key``."""
    if cid in _BUILDERS:
        cache.keep_verdict(cid, module_of(cid), key, verdict)


def remember(cid: str, key: tuple, compute: Callable):
    """``compute()``, kept in the derivation cache of claim ``cid`` under ``key``; see
    :func:`controlproofs.cache.remember`."""
    return cache.remember(cid, module_of(cid), key, compute)


def listing(ids=()) -> list:
    """``[{"id", "statement", "quantities"}]`` of the claims ``ids`` select (all when empty), from
    the derivation cache when it has them: ``controlproofs list`` then needs no SymPy. A claim
    of one's own that cannot be derived is listed with why, and ``"error": True``.

    Raises
    ------
    InputError
        For an id that selects nothing, naming the nearest ids.
    """
    import json

    folder = cache.run_folder()
    path = None if folder is None else folder / "listing.json"
    entries = None
    if path is not None and path.is_file():
        try:
            entries = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            entries = None
    if not isinstance(entries, list):
        entries, failed = [], False
        prebuild(claim_ids())
        for cid in claim_ids():
            try:
                c = get_claim(cid)
                entries.append({"id": c.id, "statement": plain(c.statement), "quantities": [q.name for q in c.quantities]})
            except DerivationError as err:  # a derivation of one's own that fails: listed as such
                failed = True
                entries.append({"id": cid, "statement": f"(could not be derived: {' '.join(str(err).split())})",
                                "quantities": [], "error": True})
        if path is not None and not failed:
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
    """The claims selected by ``ids`` (all claims when empty), in lecture order.

    Examples
    --------
    Claims by id or by the prefix they share:

    >>> import controlproofs as cp
    >>> [c.id for c in cp.find_claims(["first-order/p"])]
    ['first-order/p/closed-loop', 'first-order/p/ultimate-bound', 'first-order/p/constant-disturbance']
    """
    return [get_claim(c) for c in (resolve(ids) if ids else claim_ids())]


def all_claims() -> list:
    """Every registered claim, built, in lecture order.

    Examples
    --------
    Every claim, built:

    >>> import controlproofs as cp
    >>> claims = cp.all_claims()
    >>> claims[0].id
    'first-order/feedforward'
    """
    return find_claims(())
