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

# sphinx-mathjax-offline: MathJax copied into the site (_static/mathjax), so its maths renders on a
# machine with no network, as the notes' MathML does
extensions = ["sphinx.ext.autodoc", "sphinx.ext.napoleon", "sphinx.ext.doctest", "sphinx.ext.viewcode",
              "sphinx-mathjax-offline", "cliref", "notationref"]
exclude_patterns = ["_build"]
nitpicky = False
# quotes typographic, but two hyphens stay two: an option is --derivations, never an en dash
smartquotes_action = "qe"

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
# ``python -m doctest`` runs it, so they are not run a second time here; a page's examples import what
# they use themselves, in the first block a reader sees (no hidden set-up)
doctest_test_doctest_blocks = ""
doctest_default_flags = doctest.ELLIPSIS

html_theme = "alabaster"
html_theme_options = {"description": "Derive a control lecture's proofs with SymPy, check them by simulation",
                      "fixed_sidebar": True, "page_width": "1100px", "sidebar_width": "230px"}
html_title = f"controlproofs {release}"
# reference.css: a long line of code wraps in its column instead of being cut
html_static_path = ["_static"]
html_css_files = ["reference.css"]

#: Where the guide's figures are drawn at each build, from their derivation (never committed).
GENERATED = HERE / "_generated"


def _draw_guide_figures(app) -> None:
    """The guide's PID figures (``guide/pid/figures.py``), drawn before the pages are read (when
    the pages built are the reference's, with its guide)."""
    import importlib.util

    if Path(app.srcdir).resolve() != HERE:
        return

    spec = importlib.util.spec_from_file_location("guide_pid_figures", HERE / "guide" / "pid" / "figures.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    module.draw(GENERATED)


def setup(app):
    app.connect("builder-inited", _draw_guide_figures)
