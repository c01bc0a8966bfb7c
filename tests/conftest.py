import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402


@pytest.fixture
def close_figures():
    """Close every figure a test made (figures are passed explicitly, never through pyplot state)."""
    yield
    plt.close("all")


@pytest.fixture(autouse=True)
def instructor_feedback(monkeypatch):
    """The library's own tests read failure messages as an instructor does (``feedback="answer"``:
    the expected value and both checks' evidence); what a student sees by default is tested with
    the level named, and with this run-wide setting taken away."""
    from controlproofs import testing

    monkeypatch.setattr(testing, "FEEDBACK", ["answer"])
    monkeypatch.delenv("CONTROLPROOFS_FEEDBACK", raising=False)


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
