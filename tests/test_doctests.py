import doctest
import importlib
import pkgutil

import pytest

import controlproofs

MODULES = sorted(m.name for m in pkgutil.walk_packages(controlproofs.__path__, "controlproofs.")
                 if ".derivations" not in m.name)


@pytest.mark.parametrize("name", ["controlproofs"] + MODULES)
def test_doctests(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0
