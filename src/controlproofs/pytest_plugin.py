"""The pytest plugin (entry point ``pytest11``): every claim as a test item, and a checking fixture.

``pytest --claims`` collects every registered claim, and with ``--claims-dir DIR`` (repeatable)
the claims of one's own derivation files too, each as an item named by its id
(``pytest --claims -k first-order/pd``). ``--claims-seed`` and ``--claims-draws`` set the
checks' parameter draws. A failed item reports the claim's verdict as ``controlproofs check``
prints it. The fixture ``claim_checker`` checks a claim with a chosen seed and number of draws:

.. code-block:: python

    def test_pd_bound_for_several_seeds(claim_checker):
        for seed in range(3):
            assert claim_checker("first-order/pd/ultimate-bound", seed=seed, draws=8).passed

Nothing of controlproofs is imported until a claim is collected or the fixture used, so the plugin
costs nothing in test runs that do not ask for it; and the library's modules are imported as they
were installed, not rewritten for pytest's assertions (:func:`_import_as_installed`).
"""

from __future__ import annotations

import pytest


def _import_as_installed(pluginmanager, package: str = "controlproofs") -> None:
    """Leave the modules of ``package`` (the library's) to the ordinary import, as a test run that
    does not load its plugin would.

    pytest rewrites the ``assert`` statements of every package of a distribution that declares a
    plugin, so each module of controlproofs imported in a test run would be parsed, rewritten and
    compiled from its source in every pytest process (about 2 s), where its compiled file sits
    installed beside it, and the library has no ``assert`` to rewrite. Only this module, the
    plugin, imported before this runs, stays rewritten. pytest has no public way to take a mark
    back: where its rewriting hook is not the one this reads, nothing changes, and the modules are
    rewritten as before."""
    hook = getattr(pluginmanager, "rewrite_hook", None)
    marked = getattr(hook, "_must_rewrite", None)
    cache = getattr(hook, "_marked_for_rewrite_cache", None)
    if isinstance(marked, set) and package in marked and isinstance(cache, dict):
        marked.discard(package)
        cache.clear()


def pytest_addoption(parser, pluginmanager):
    _import_as_installed(pluginmanager)
    group = parser.getgroup("controlproofs", "controlproofs claims")
    group.addoption("--claims", action="store_true", help="collect every registered claim as a test item")
    group.addoption("--claims-dir", action="append", default=[], metavar="DIR",
                    help="also load the derivation files of DIR (repeatable; with --claims)")
    group.addoption("--claims-seed", type=int, default=0, help="seed of the claims' parameter draws (default 0)")
    group.addoption("--claims-draws", type=int, default=5, help="parameter draws per claim (default 5)")
    group.addoption("--claims-feedback", default=None, metavar="LEVEL",
                    help="what the teaching assertions' failure messages show of a wrong answer: verdict, diagnosis, "
                    "counterexample (default: never the expected value) or answer")


def pytest_configure(config):
    config.addinivalue_line("markers", "claim(id): a controlproofs claim collected by --claims")
    from .draws import validate_run
    from .errors import InputError

    try:
        validate_run(config.getoption("claims_seed"), config.getoption("claims_draws"), "--claims-seed",
                     "--claims-draws")
    except InputError as err:
        raise pytest.UsageError(str(err)) from None
    level = config.getoption("claims_feedback")
    if level is not None:
        from .policy import read_level
        from .testing.assertions import FEEDBACK

        try:
            FEEDBACK[0] = read_level(level, "--claims-feedback").name.lower()
        except InputError as err:
            raise pytest.UsageError(str(err)) from None
    folders = config.getoption("claims_dir") or ()
    if not folders:
        return
    from .discovery import add_derivations, init_error

    for folder in folders:
        try:
            add_derivations(folder)
        except InputError as err:
            raise pytest.UsageError(str(err).replace("--derivations", "--claims-dir", 1)) from None
        failed = init_error(folder)
        if failed is not None:
            raise pytest.UsageError(f"--claims-dir {folder!r}: its __init__.py does not load: {failed}")


class ClaimFailed(Exception):
    """A claim that did not hold, or a derivation file that did not load; carries the text."""


class ClaimItem(pytest.Item):
    """One claim, checked when run."""

    def __init__(self, *, cid: str, **kwargs):
        super().__init__(**kwargs)
        self.cid = cid
        self.add_marker(pytest.mark.claim(cid))

    def runtest(self):
        from .claims import check_claim
        from .registry import get_claim
        from .render import render_check_entry
        from .report import verdict_dict

        from .errors import DerivationError

        config = self.config
        try:
            claim = get_claim(self.cid)
        except DerivationError as err:
            raise ClaimFailed(f"{self.cid}: could not be derived: {err}") from None
        verdict = check_claim(claim, config.getoption("claims_seed"), config.getoption("claims_draws"))
        if not verdict.passed:
            raise ClaimFailed(render_check_entry(verdict_dict(verdict)).rstrip())

    def repr_failure(self, excinfo, style=None):
        if isinstance(excinfo.value, ClaimFailed):
            return str(excinfo.value)
        return super().repr_failure(excinfo, style)

    def reportinfo(self):
        return self.path, None, f"claim {self.cid}"


class LoadFailure(pytest.Item):
    """A derivation file that did not load: a failing item, so that the run says so."""

    def __init__(self, *, error, **kwargs):
        super().__init__(**kwargs)
        self.error = error

    def runtest(self):
        raise ClaimFailed(f"a derivation file did not load: {self.error}")

    def repr_failure(self, excinfo, style=None):
        return str(excinfo.value) if isinstance(excinfo.value, ClaimFailed) else super().repr_failure(excinfo, style)

    def reportinfo(self):
        return self.path, None, f"derivation file {self.error.where}"


class ClaimsCollector(pytest.Collector):
    """The registered claims, in lecture order (the lecture's, then those of ``--claims-dir``),
    and a failing item for each derivation file that did not load."""

    def collect(self):
        from .discovery import load_errors
        from .registry import claim_ids

        for error in load_errors():
            yield LoadFailure.from_parent(self, name=f"load:{error.where}", error=error)
        for cid in claim_ids():
            yield ClaimItem.from_parent(self, name=cid, cid=cid)


def pytest_collection_modifyitems(session, config, items):
    if not config.getoption("claims"):
        return
    collector = ClaimsCollector.from_parent(session, name="claims")
    items.extend(collector.collect())


@pytest.fixture
def claim_checker(request):
    """``check(id, seed=..., draws=..., **fixed)``: the claim's verdict (a :class:`~controlproofs.Verdict`),
    with the seed and draws of ``--claims-seed`` and ``--claims-draws`` unless given."""
    from .claims import check_claim
    from .registry import get_claim

    def check(cid: str, seed: int | None = None, draws: int | None = None, **fixed):
        seed = request.config.getoption("claims_seed") if seed is None else seed
        draws = request.config.getoption("claims_draws") if draws is None else draws
        return check_claim(get_claim(cid), seed, draws, fixed)

    return check
