import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402


#: The quick tier, ``pytest -m quick``: the library's units (the safe reader, the model and its
#: loops, the analyses, the symbolic decisions, the numeric checks' contract, the limits), run
#: first; the rest (commands end to end, notes, grading, the lecture's every claim) in the full run.
QUICK = {"test_expressions.py", "test_model.py", "test_simulation.py", "test_safe_gains.py", "test_switching.py",
         "test_hidden_modes.py", "test_symbolic.py", "test_claimed_forms.py", "test_analysis.py",
         "test_symbolic_only.py", "test_signals_and_rates.py", "test_limits.py", "test_grade_input.py"}


def pytest_configure(config):
    """Hypothesis is imported as installed, as the library is: its plugin's distribution is marked
    for pytest's assertion rewriting, which would parse and compile each of its modules anew in
    every worker (0.7 s)."""
    from controlproofs.pytest_plugin import _import_as_installed

    _import_as_installed(config.pluginmanager, "hypothesis")


#: The modules whose few tests build much (notes, sheets, a cluster, commands end to end): sent to
#: the workers first, longest first, and the rest after them by their number of tests (pytest-xdist's
#: own order, which would send these last, so that one worker ran the last of them while the other
#: waited). Only the order of the run changes; a module missing here is run with the rest.
FIRST = ("test_own_derivations.py", "test_notes.py", "test_own_mistakes.py", "test_homework_guide.py",
         "test_bridge_cases.py", "test_bridge.py", "test_reuse.py", "test_margins.py", "test_testing.py",
         "test_limits.py", "test_soundness.py")


def pytest_collection_modifyitems(config, items):
    for item in items:
        if item.path.name in QUICK:
            item.add_marker(pytest.mark.quick)
    counts = {}
    for item in items:
        counts[item.path] = counts.get(item.path, 0) + 1

    def rank(item):
        name = item.path.name
        return (0, FIRST.index(name), "") if name in FIRST else (1, -counts[item.path], str(item.path))

    items.sort(key=rank)  # stable: a module's own tests keep their order


@pytest.fixture
def close_figures():
    """Close every figure a test made (figures are passed explicitly, never through pyplot state)."""
    yield
    plt.close("all")


@pytest.fixture(autouse=True)
def fresh_checks(monkeypatch):
    """Every ``check`` of a test runs its checks (a test patches code that no source digest sees,
    so a verdict kept from another run could be another code's); the reuse itself is tested with
    this taken away."""
    monkeypatch.setenv("CONTROLPROOFS_REUSE", "off")


@pytest.fixture(autouse=True)
def instructor_feedback(monkeypatch):
    """The library's own tests read failure messages as an instructor does (``feedback="answer"``:
    the expected value and both checks' evidence); what a student sees by default is tested with
    the level named, and with this run-wide setting taken away."""
    from controlproofs import testing

    monkeypatch.setattr(testing.assertions, "FEEDBACK", ["answer"])
    monkeypatch.delenv("CONTROLPROOFS_FEEDBACK", raising=False)


@pytest.fixture(scope="module")
def browser():
    """One headless Chromium with no network for a module's pages (each test loads its own page
    into it; a browser takes a second to start). A skip where Chromium or selenium is missing."""
    from browsers import chromium

    started = chromium()
    started.set_script_timeout(120)
    yield started
    started.quit()


@pytest.fixture
def no_work(monkeypatch):
    """grade refuses its input or output before judging anything: judging fails the test."""
    from controlproofs import grading

    def boom(*args, **kwargs):
        raise AssertionError("grade judged answers before refusing its input or output")

    monkeypatch.setattr(grading, "grade", boom)


@pytest.fixture
def read_only_folder(tmp_path):
    """A folder nothing can be written into, even by root (chattr +i); skipped where none can be made."""
    import os
    import subprocess

    folder = tmp_path / "ro"
    folder.mkdir()
    if os.geteuid() == 0:
        if subprocess.run(["chattr", "+i", str(folder)], capture_output=True).returncode != 0:
            pytest.skip("running as root without chattr: no folder is read-only")
    else:
        os.chmod(folder, 0o555)
    yield folder
    subprocess.run(["chattr", "-i", str(folder)], capture_output=True)
    os.chmod(folder, 0o755)
