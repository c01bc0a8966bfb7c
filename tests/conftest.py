import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402


@pytest.fixture
def close_figures():
    """Close every figure a test made (figures are passed explicitly, never through pyplot state)."""
    yield
    plt.close("all")
