"""The package's rooms and the imports allowed between them (docs/architecture.md).

The test reads every module's import statements (without importing it) and
checks them against the rules; it also checks that no module outside the
element table compares element-kind strings.
"""

from __future__ import annotations

import ast
import re
from collections.abc import Iterator
from pathlib import Path

import pytest

import bondgraph

PACKAGE = Path(bondgraph.__file__).resolve().parent

#: room -> the rooms its modules may import at module level.
ALLOWED: dict[str, set[str]] = {
    "errors": set(),
    "functions": set(),
    "variables": set(),
    "checks": {"errors"},
    "elements": {"variables"},
    "expr": {"checks", "errors", "functions", "variables"},
    "element_checks": {"checks", "elements", "errors", "expr", "functions", "variables"},
    "compose": {"checks", "elements", "errors", "expr", "variables"},
    "model": {"checks", "compose", "element_checks", "elements", "errors", "variables"},
    "bulk": {"checks", "element_checks", "elements", "errors"},
    "linear": {"checks", "errors"},
    "derive": {"bulk", "checks", "elements", "errors", "expr", "functions", "linear", "model", "variables"},
    "numeric": {"checks", "derive", "elements", "errors", "expr", "functions", "linear", "model"},
    "io": {"checks", "compose", "derive", "element_checks", "elements", "errors", "expr", "functions", "model",
           "variables"},
    "library": {"checks", "errors"},
    "simulation": {"checks", "derive", "elements", "errors", "expr", "functions", "linear", "model", "numeric",
                   "variables"},
    "analysis": {"checks", "derive", "elements", "errors", "expr", "linear", "model", "numeric", "simulation",
                 "variables"},
    "render": {"checks", "compose", "derive", "elements", "errors", "expr", "io", "linear", "model", "variables"},
    "export": {"checks", "compose", "derive", "elements", "errors", "expr", "functions", "io", "linear", "model",
               "numeric", "variables"},
    "studies": {"analysis", "checks", "derive", "elements", "errors", "expr", "io", "linear", "model", "numeric",
                "simulation"},
    "cli": {"__init__"},
    "tilt": {"__init__"},
    "__init__": set(),
}

#: Imports inside functions that a room may make on top of ``ALLOWED``: the
#: convenience methods of the results (``eqs.linearize()``, ``eqs.latex()``,
#: ``bg._repr_svg_()``) and the lazy public surface.
LAZY: dict[str, set[str]] = {
    "derive": {"numeric", "render"},
    "model": {"bulk", "render"},
    "bulk": {"model"},
    "library": {"io"},
    "io": {"library"},
    "cli": {"tilt"},
    "__init__": set(ALLOWED) - {"cli", "tilt", "__init__"},
}

ENGINE = set(ALLOWED) - {"tilt", "cli", "__init__"}


def room_of(path: Path) -> str:
    relative = path.relative_to(PACKAGE)
    return relative.parts[0].removesuffix(".py")


def _target(path: Path, node: ast.ImportFrom | ast.Import) -> Iterator[str]:
    """The rooms of bondgraph that an import statement reaches."""
    if isinstance(node, ast.Import):
        for alias in node.names:
            parts = alias.name.split(".")
            if parts[0] == "bondgraph":
                yield parts[1] if len(parts) > 1 else "__init__"
        return
    if node.level == 0:
        parts = (node.module or "").split(".")
        if parts[0] == "bondgraph":
            yield parts[1] if len(parts) > 1 else "__init__"
        return
    package = path.parent
    for _ in range(node.level - 1):
        package = package.parent
    base = package.relative_to(PACKAGE.parent).parts  # ("bondgraph", ...)
    parts = [*base, *(node.module.split(".") if node.module else [])]
    yield parts[1] if len(parts) > 1 else "__init__"


def imports() -> Iterator[tuple[Path, str, str, bool, int]]:
    """(module, its room, the room imported, inside a function?, line) for every import."""
    for path in sorted(PACKAGE.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        functions = [n for n in ast.walk(tree) if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))]
        lazy = {id(n) for f in functions for n in ast.walk(f)}
        checking = {
            id(n)
            for block in ast.walk(tree)
            if isinstance(block, ast.If) and "TYPE_CHECKING" in ast.unparse(block.test)
            for n in ast.walk(block)
        }
        for node in ast.walk(tree):
            if isinstance(node, (ast.Import, ast.ImportFrom)) and id(node) not in checking:
                for target in _target(path, node):
                    yield path, room_of(path), target, id(node) in lazy, node.lineno


def test_every_module_belongs_to_a_known_room() -> None:
    rooms = {room_of(p) for p in PACKAGE.rglob("*.py")}
    assert rooms <= set(ALLOWED), f"rooms without rules: {sorted(rooms - set(ALLOWED))}"


@pytest.mark.slow
def test_imports_between_rooms_follow_the_rules() -> None:
    broken = []
    for path, room, target, lazy, line in imports():
        if target == room:
            continue
        allowed = ALLOWED[room] | (LAZY.get(room, set()) if lazy else set())
        if target not in allowed:
            where = "inside a function" if lazy else "at module level"
            broken.append(f"{path.relative_to(PACKAGE)}:{line}: {room} imports {target} {where}")
    assert not broken, "\n".join(broken)


@pytest.mark.slow
def test_nothing_in_the_engine_imports_the_paper_or_the_command() -> None:
    offenders = [
        f"{p.relative_to(PACKAGE)}:{line}"
        for p, room, target, _, line in imports()
        if room in ENGINE and target in {"tilt", "cli"}
    ]
    assert not offenders


def test_the_rules_are_the_ones_the_architecture_page_states() -> None:
    page = (PACKAGE.parent / "docs" / "architecture.md").read_text(encoding="utf-8")
    for room in ALLOWED:
        if room != "__init__":
            assert f"`{room}`" in page, f"docs/architecture.md does not describe the room {room!r}"


BUILT_IN_KINDS = ("Se", "Sf", "MSe", "MSf", "C", "I", "R", "TF", "GY", "MTF", "MGY", "0", "1", "De", "Df")
KIND_NAMES = "|".join(re.escape(k) for k in BUILT_IN_KINDS)
KIND_COMPARISON = re.compile(
    rf"""kind(?:\[[^\]]*\])?\s*(?:==|!=)\s*["'](?:{KIND_NAMES})["']"""
    rf"""|kind(?:\[[^\]]*\])?\s+(?:not\s+)?in\s*[(\[{{]\s*["'](?:{KIND_NAMES})["']"""
    rf"""|["'](?:{KIND_NAMES})["']\s*(?:==|!=)\s*\w*\.?kind\b"""
)


def test_no_module_but_the_element_table_compares_kind_names() -> None:
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        if path.name == "elements.py" and path.parent == PACKAGE:
            continue
        for number, text in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if KIND_COMPARISON.search(text):
                found.append(f"{path.relative_to(PACKAGE)}:{number}: {text.strip()}")
    assert not found, "kind-name comparisons outside the element table:\n" + "\n".join(found)


def test_the_kind_check_finds_what_it_looks_for() -> None:
    caught = ('if element.kind == "C":', "kind in ('TF', 'GY')", 'if e.kind not in ("0", "1")', 'kind[n] in ("Se",)')
    for text in caught:
        assert KIND_COMPARISON.search(text), text
    assert not KIND_COMPARISON.search('token.kind == "name"')
