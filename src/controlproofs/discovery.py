"""Where derivations come from, and loading them so that a user's mistakes stay the user's.

Three sources: the package's own derivations (the modules of ``controlproofs.derivations``,
discovered; its ``TOPICS`` only orders them), the modules that installed packages name in the
entry-point group ``controlproofs.derivations``, and folders given with ``--derivations``
(:func:`add_derivations`), each loaded as a package of its own so that its files may import each
other.

Loading a module of one's own runs the user's code, which may raise, call ``sys.exit``, or never
end. Each such module is first imported in a child process under a time and memory limit
(:func:`~controlproofs.limits.run_bounded`); only a module that loaded there is imported here.
A module that fails is recorded as a :class:`LoadError` with its file and line, and the others
still load. The lecture's own modules are imported directly.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import sys
import traceback
from pathlib import Path

from .errors import InputError

ENTRY_POINT_GROUP = "controlproofs.derivations"
#: The package the lecture's derivations are installed as.
LECTURE_PACKAGE = "controlproofs.derivations"
#: Seconds importing one derivation file of one's own may take.
IMPORT_SECONDS = 30.0
#: The prefix of the packages that derivation folders are loaded as.
FOLDER_PREFIX = "controlproofs_user_"

_FOLDERS: list = []
_LOADED: dict = {}  # module name -> None, or the LoadError it raised
_LECTURE = {"on": True}
#: Counts changes of what is loaded: whatever is computed from the sources is keyed by it.
_GENERATION = [0]


class LoadError:
    """A derivation module that raised while loading: where and what."""

    def __init__(self, module: str, where: str, message: str):
        self.module, self.where, self.message = module, where, message

    def __str__(self) -> str:
        return f"{self.where}: {self.message}"


def generation() -> int:
    """A number that changes whenever the set of derivation sources changes."""
    return _GENERATION[0]


def _changed() -> None:
    _GENERATION[0] += 1


def sources_changed() -> None:
    """Say that the derivation sources changed (an entry point installed): whatever was computed
    from them is computed anew."""
    _changed()


def add_derivations(folder, lecture: bool = True) -> None:
    """Load the derivation files (``*.py``) of ``folder`` beside the lecture's (``lecture=False``
    leaves the lecture's own out). A folder is a package: its files may import each other
    (``from .plant import ...``).

    Raises
    ------
    InputError
        When ``folder`` is not a readable folder of Python files.

    Examples
    --------
    Load one's own derivations from a folder (``cp.add_derivations("my_course/")``); a path that is
    no folder is refused:

    >>> import controlproofs as cp
    >>> try:
    ...     cp.add_derivations("/no/such/folder")
    ... except cp.InputError as err:
    ...     print(err)
    ...
    --derivations '/no/such/folder': not a folder
    """
    path = Path(folder).expanduser()
    if not path.is_dir():
        raise InputError(f"--derivations {str(folder)!r}: not a folder")
    try:
        files = [p for p in path.iterdir() if p.suffix == ".py"]
    except OSError as err:
        raise InputError(f"--derivations {str(folder)!r}: cannot be read ({err.strerror or err})") from None
    if not files:
        raise InputError(f"--derivations {str(folder)!r}: holds no .py derivation files")
    path = path.resolve()
    if path not in _FOLDERS:
        _FOLDERS.append(path)
        _changed()
    if _LECTURE["on"] and not lecture:
        _LECTURE["on"] = False
        _changed()


def folders() -> tuple:
    """The derivation folders loaded, resolved, in the order given."""
    return tuple(_FOLDERS)


def lecture_on() -> bool:
    return _LECTURE["on"]


def derivation_sources() -> tuple:
    """The derivation folders loaded and whether the lecture's are: what :func:`use_sources`
    needs to load the same elsewhere (a worker on another machine)."""
    return tuple(str(f) for f in _FOLDERS), _LECTURE["on"]


def use_sources(given, lecture: bool) -> None:
    """Load the derivation folders ``given`` (as :func:`add_derivations`) unless they are loaded."""
    for folder in given:
        if Path(folder) not in _FOLDERS:
            add_derivations(folder, lecture)
    if not lecture and _LECTURE["on"]:
        _LECTURE["on"] = False
        _changed()


def package_of(folder: Path) -> str:
    """The name of the package a derivation folder is loaded as (stable across runs)."""
    return FOLDER_PREFIX + hashlib.sha256(str(folder).encode()).hexdigest()[:10]


def folder_of(module: str) -> Path | None:
    """The derivation folder a module was loaded from, or None (the lecture's, an entry point's)."""
    if not module.startswith(FOLDER_PREFIX):
        return None
    package = module.split(".", 1)[0]
    return next((f for f in _FOLDERS if package_of(f) == package), None)


def is_own(module: str) -> bool:
    """Whether a module is a user's (a folder's or an entry point's), not controlproofs' own."""
    return not module.startswith("controlproofs.") and module != "controlproofs"


def in_use(module: str) -> bool:
    """Whether a module's claims and figures are part of this run (the lecture's may be left out)."""
    return _LECTURE["on"] or not module.startswith(LECTURE_PACKAGE + ".")


def _package_modules() -> list:
    """The modules of the lecture's package that may hold derivations, in lecture order: those
    TOPICS names first, in its order, then any other file (never dropped)."""
    import pkgutil

    package = importlib.import_module(LECTURE_PACKAGE)
    found = [m.name for m in pkgutil.walk_packages(package.__path__, LECTURE_PACKAGE + ".") if not m.ispkg]
    order = {f"{LECTURE_PACKAGE}.{t}": i for i, t in enumerate(getattr(package, "TOPICS", ()))}
    return sorted(found, key=lambda m: (order.get(m, len(order)), m))


def entry_point_modules() -> list:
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
    return (_package_modules() if _LECTURE["on"] else []) + entry_point_modules() + _folder_modules()


def _folder_package(folder: Path) -> str:
    """The package of a derivation folder, made (and its ``__init__.py`` loaded, as a module of
    its own whose failure is recorded) the first time."""
    name = package_of(folder)
    if name in sys.modules:
        return name
    init = folder / "__init__.py"
    spec = importlib.util.spec_from_file_location(name, init, submodule_search_locations=[str(folder)])
    package = importlib.util.module_from_spec(spec)
    sys.modules[name] = package
    if init.is_file():
        _LOADED[name] = _load_safely(name, str(init), lambda: spec.loader.exec_module(package))
    return name


def init_error(folder) -> LoadError | None:
    """The load error of a derivation folder's ``__init__.py``, or None (it loaded, or has none)."""
    path = Path(folder).expanduser().resolve()
    return _LOADED.get(_folder_package(path)) if path in _FOLDERS else None


def _module_file(module: str) -> str | None:
    try:
        spec = importlib.util.find_spec(module)
    except (ImportError, ValueError, AttributeError):
        return None
    return spec.origin if spec is not None else None


def _where(err: BaseException, own_file: str | None) -> str:
    """``file:line`` of the innermost frame in the module's own file (else in the user's code,
    else the last one)."""
    if isinstance(err, SyntaxError) and err.filename:
        return f"{err.filename}:{err.lineno}"
    frames = traceback.extract_tb(err.__traceback__)
    mine = [f for f in frames if own_file and f.filename == own_file]
    theirs = [f for f in frames if "controlproofs" not in Path(f.filename).parts and not f.filename.startswith("<")]
    chosen = mine or theirs or frames
    return f"{chosen[-1].filename}:{chosen[-1].lineno}" if chosen else (own_file or "?")


def _describe_failure(err: BaseException, own_file: str | None) -> tuple:
    if isinstance(err, SystemExit):
        return _where(err, own_file), f"called sys.exit({err.code!r}) while loading; a derivation file only defines"
    return _where(err, own_file), f"{type(err).__name__}: {' '.join(str(err).split())}"


def _attempt(run, own_file: str | None):
    """``run()``; None when it loaded, else ``(where, message)`` (in the child that probes it)."""
    try:
        run()
    except (Exception, SystemExit) as err:
        return _describe_failure(err, own_file)
    return None


#: ``(loaded_before(module) -> bool, record_loaded(module))``: what remembers the modules of one's
#: own that loaded cleanly, by a digest of their sources (set by :mod:`controlproofs.cache`, which
#: sits above this module). A module that loaded in the bounded child before, unchanged, is
#: imported here without that probe again.
_MEMORY: list = []


def remember_loads(loaded_before, record_loaded) -> None:
    """Set what remembers clean loads (see :data:`_MEMORY`)."""
    _MEMORY[:] = [(loaded_before, record_loaded)]


def _load_safely(module: str, own_file: str | None, run) -> LoadError | None:
    """Load a module of one's own: probed in a bounded child, then (if it loaded there) here. The
    probe is skipped for a module whose same sources loaded cleanly before."""
    from .limits import LimitError, run_bounded, time_limit

    shown = own_file or module
    known = bool(_MEMORY) and _MEMORY[0][0](module)
    if not known:
        try:
            failure = run_bounded(_attempt, run, own_file, seconds=IMPORT_SECONDS, what=f"loading {shown}",
                                  in_process_fallback=False)
        except LimitError as err:
            return LoadError(module, shown, str(err))
        if failure is not None:
            return LoadError(module, *failure)
    try:
        with time_limit(IMPORT_SECONDS, f"loading {shown}"):
            failure = _attempt(run, own_file)
    except LimitError as err:
        return LoadError(module, shown, str(err))
    if failure is not None:
        return LoadError(module, *failure)
    if not known and _MEMORY:
        _MEMORY[0][1](module)
    return None


def _import(module: str) -> None:
    if module in _LOADED:
        return
    if not is_own(module):
        importlib.import_module(module)  # the lecture's own: a failure is a fault of controlproofs
        _LOADED[module] = None
        return
    own_file = _module_file(module)
    _LOADED[module] = _load_safely(module, own_file, lambda: importlib.import_module(module))
    if _LOADED[module] is not None:
        sys.modules.pop(module, None)


def load_all() -> list:
    """Import every derivation module (each registers its claims and figures); the modules in order."""
    modules = derivation_modules()
    for module in modules:
        _import(module)
    return modules


def load_errors() -> list:
    """The derivation modules that raised while loading (:class:`LoadError`), in order."""
    load_all()
    return [e for e in _LOADED.values() if e is not None]
