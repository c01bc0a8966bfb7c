"""Every derivation module builds its claims (a smoke test) and holds no algebra of its own."""

import ast
import importlib
import pathlib

import pytest

import controlproofs as cp
from controlproofs.derivations import TOPICS


@pytest.mark.parametrize("topic", TOPICS)
def test_topic_builds(topic):
    module = importlib.import_module(f"controlproofs.derivations.{topic}")
    ids = [c for c in cp.claim_ids() if cp.registry._BUILDERS[c].__module__ == module.__name__]
    assert ids, f"{topic} declares no claims"
    for cid in ids:
        claim = cp.get_claim(cid)
        assert claim.steps and claim.statement


@pytest.mark.parametrize("topic", TOPICS)
def test_derivations_use_only_the_public_api(topic):
    path = pathlib.Path(importlib.import_module(f"controlproofs.derivations.{topic}").__file__)
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("controlproofs"):
            assert node.module == "controlproofs", f"{path.name} imports {node.module}"
        if isinstance(node, ast.Attribute) and node.attr in {"simplify", "solve", "limit", "dsolve", "integrate"}:
            pytest.fail(f"{path.name} does algebra itself ({node.attr})")
