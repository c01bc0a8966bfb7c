"""Sphinx configuration of the controlproofs reference: the API from the docstrings (NumPy style),
a guide, and a page per command of the command line, from its argparse parser.

Build it with ``sphinx-build -W -b html docs/reference docs/reference/_build/html``; the examples
of its pages run with ``-b doctest``, those of the docstrings in the test suite.
"""

import doctest
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))

from controlproofs import __version__  # noqa: E402  (the installed package documents itself)

project = "controlproofs"
author = "the controlproofs developers"
copyright = "the controlproofs developers"
version = release = __version__

extensions = ["sphinx.ext.autodoc", "sphinx.ext.napoleon", "sphinx.ext.doctest", "sphinx.ext.viewcode", "cliref"]
exclude_patterns = ["_build"]
nitpicky = False

# the docstrings: NumPy style, signatures with their annotations, members in source order
napoleon_google_docstring = False
napoleon_numpy_docstring = True
napoleon_use_rtype = False
autodoc_member_order = "bysource"
autodoc_typehints = "signature"
autodoc_default_options = {"members": False, "undoc-members": False}
add_module_names = False

# the pages' examples (``.. doctest::``) run under `sphinx-build -b doctest`; the docstrings'
# examples run in the test suite (tests/test_doctests.py), each in its module's namespace as
# ``python -m doctest`` runs it, so they are not run a second time here
doctest_test_doctest_blocks = ""
doctest_global_setup = "import sympy as sp\nimport controlproofs as cp\n"
doctest_default_flags = doctest.ELLIPSIS

html_theme = "alabaster"
html_theme_options = {"description": "Derive a control lecture's proofs with SymPy, check them by simulation",
                      "fixed_sidebar": True, "page_width": "1100px", "sidebar_width": "230px"}
html_title = f"controlproofs {release}"
html_static_path = []

#: Where the guide's figures are drawn at each build, from their derivation (never committed).
GENERATED = HERE / "_generated"


def _draw_guide_figures(app) -> None:
    """The guide's PID figures (``guide/pid/figures.py``), drawn before the pages are read."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("guide_pid_figures", HERE / "guide" / "pid" / "figures.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    module.draw(GENERATED)


def setup(app):
    app.connect("builder-inited", _draw_guide_figures)
