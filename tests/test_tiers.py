"""The two tiers of the tests: the ``slow`` marker is registered and checked, and every slow list names what exists.

``pytest -m "not slow"`` (the fast tier) leaves out what is marked slow;
tests/conftest.py marks the users of the fixtures a module lists in
``SLOW_FIXTURES`` and the doctests in ``SLOW_DOCTESTS``. A name in those
lists that no longer exists (a fixture renamed, a module moved) would mark
nothing, and its slow tests would come back into the fast tier unseen.
"""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import pytest
from conftest import SLOW_DOCTESTS

TESTS = Path(__file__).resolve().parent


def slow_fixtures(tree: ast.Module) -> tuple[str, ...]:
    """The names a test module lists in ``SLOW_FIXTURES`` (none when it has no such list)."""
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(isinstance(t, ast.Name) and t.id == "SLOW_FIXTURES"
                                                for t in node.targets):
            value = ast.literal_eval(node.value)
            assert isinstance(value, tuple) and all(isinstance(v, str) for v in value), value
            return value
    return ()


def fixtures(tree: ast.Module) -> set[str]:
    """The functions of a test module decorated with ``@pytest.fixture`` (called or not)."""
    found = set()
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            for decorator in node.decorator_list:
                target = decorator.func if isinstance(decorator, ast.Call) else decorator
                if isinstance(target, ast.Attribute) and target.attr == "fixture":
                    found.add(node.name)
    return found


def test_the_slow_marker_is_registered_and_markers_are_strict(pytestconfig: pytest.Config) -> None:
    assert any(line.startswith("slow:") for line in pytestconfig.getini("markers"))
    assert pytestconfig.getoption("strict_markers")  # a misspelt marker is an error, not a quick test


def test_every_slow_fixture_is_a_fixture_of_its_module() -> None:
    listed = {}
    for path in sorted(TESTS.glob("test_*.py")):
        text = path.read_text(encoding="utf-8")
        if "SLOW_FIXTURES" not in text:
            continue
        tree = ast.parse(text)
        names = slow_fixtures(tree)
        if names:
            listed[path.name] = names
            missing = set(names) - fixtures(tree)
            assert not missing, f"{path.name}: SLOW_FIXTURES names {sorted(missing)}, which are no fixtures there"
    assert "test_simulation_budgets.py" in listed  # the lists are found at all


@pytest.mark.parametrize("name", sorted(SLOW_DOCTESTS))
def test_every_slow_doctest_is_a_doctest_of_the_package(name: str) -> None:
    module_name, _, attribute = name.rpartition(".")
    try:
        target: object = importlib.import_module(name)
    except ModuleNotFoundError:
        target = getattr(importlib.import_module(module_name), attribute)
    assert ">>>" in (getattr(target, "__doc__", None) or ""), f"{name} has no examples"
