"""The installed package is the source tree: every subpackage is listed in pyproject.toml."""

import pathlib
import re

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _listed() -> set:
    text = (ROOT / "pyproject.toml").read_text()
    block = re.search(r"packages = \[(.*?)\]", text, re.S).group(1)
    return set(re.findall(r'"([\w.]+)"', block))


def test_every_package_is_listed():
    found = {"controlproofs." + ".".join(p.parent.relative_to(ROOT / "src" / "controlproofs").parts)
             for p in (ROOT / "src" / "controlproofs").rglob("__init__.py")}
    found = {f.rstrip(".") for f in found}
    found |= {"controlproofs.derivations" + "".join("." + part for part in p.parent.relative_to(ROOT / "derivations").parts)
              for p in (ROOT / "derivations").rglob("__init__.py")}
    assert found <= _listed(), sorted(found - _listed())


def test_no_room_of_the_library_is_over_500_lines():
    """One writer a format, one command a module: a module that grows past 500 lines is split."""
    sizes = {str(p.relative_to(ROOT)): len(p.read_text().splitlines()) for p in (ROOT / "src").rglob("*.py")}
    assert {p: n for p, n in sizes.items() if n > 500} == {}
