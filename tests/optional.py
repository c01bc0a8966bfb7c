"""An optional library (python-control, an extra) imported where a test first uses it, not where its
module is collected: every test process collects every module, and only the one that runs a
module's tests needs the library (python-control takes 2 s to import). A test that uses it where it
is not installed is skipped with the reason given, as ``pytest.importorskip`` at the top of the
module skipped them all."""

from __future__ import annotations

import pytest


class Optional:
    """The module ``name``, imported at the first attribute a test reads of it."""

    def __init__(self, name: str, reason: str | None = None):
        self._name, self._reason = name, reason

    def __getattr__(self, attribute: str):
        if attribute.startswith("_"):  # what collection asks of every name in a module (pytest's fixtures, mocks)
            raise AttributeError(attribute)
        return getattr(pytest.importorskip(self._name, reason=self._reason), attribute)
