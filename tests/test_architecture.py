"""The package's rooms, the imports allowed between them, and no import cycle (docs/architecture.md).

The test reads every module of every subpackage (without importing it): its
imports at module level, inside functions and under ``TYPE_CHECKING``. It
checks them against the rules, finds every cycle among modules (the hooks
listed in ``HOOKS`` apart), and checks that no module outside the element
table compares element-kind strings.
"""

from __future__ import annotations

import ast
import functools
import re
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

import networkx as nx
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
    "compose": {"checks", "element_checks", "elements", "errors", "expr", "variables"},
    "bulk": {"checks", "element_checks", "elements", "errors"},
    "model": {"bulk", "checks", "compose", "element_checks", "elements", "errors", "variables"},
    "linear": {"checks", "errors"},
    "derive": {"bulk", "checks", "elements", "errors", "expr", "functions", "linear", "model", "variables"},
    "numeric": {"checks", "derive", "elements", "errors", "expr", "functions", "linear", "model"},
    "io": {"checks", "compose", "derive", "element_checks", "elements", "errors", "expr", "functions", "model",
           "variables"},
    "library": {"compose", "io", "model"},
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
#: hooks below, and the lazy public surface.
LAZY: dict[str, set[str]] = {
    "derive": {"numeric", "render"},
    "model": {"render"},
    "cli": {"tilt"},
    "__init__": set(ALLOWED) - {"cli", "tilt", "__init__"},
}

#: The hooks: methods of a model or a result that hand it to a later stage
#: (a notebook's drawing or LaTeX, and the convenience methods ``eqs.latex()``,
#: ``eqs.linearize()``, ``eqs.numeric()``, ``eqs.port_hamiltonian()``). What
#: they import, and what is imported under ``TYPE_CHECKING`` for their
#: signatures only, is no part of an import cycle. Module -> qualified names.
HOOKS: dict[str, set[str]] = {
    "bondgraph.model": {"BondGraph._repr_svg_"},
    "bondgraph.derive.equations": {
        "StateEquations._repr_latex_", "StateEquations.latex", "StateEquations.linearize",
        "StateEquations._linear_system", "StateEquations.numeric", "StateEquations.port_hamiltonian",
    },
    "bondgraph.derive.hamiltonian": {"PortHamiltonian.latex"},
    "bondgraph.linear": {"LinearSystem._repr_latex_"},
}

ENGINE = set(ALLOWED) - {"tilt", "cli", "__init__"}


@dataclass(frozen=True)
class Import:
    """One module importing another: where, and how."""

    module: str  # dotted: bondgraph.derive.core
    target: str  # the module it reaches: bondgraph.model, or a package (bondgraph.analysis)
    line: int
    lazy: bool  # inside a function
    typing: bool  # under TYPE_CHECKING
    hook: bool  # made by a hook (see HOOKS), or for a hook's signature only

    @property
    def room(self) -> str:
        return room_of_module(self.module)

    @property
    def target_room(self) -> str:
        return room_of_module(self.target)


def module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def room_of_module(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def room_of(path: Path) -> str:
    return room_of_module(module_name(path))


MODULES = {module_name(path): path for path in sorted(PACKAGE.rglob("*.py"))}


def _resolved(name: str, modules: Iterable[str]) -> str | None:
    """The longest module of ``modules`` that ``name`` (a module, or a name in one) lies in."""
    known = set(modules)
    while name and name not in known:
        name = name.rpartition(".")[0]
    return name or None


def _targets(module: str, is_package: bool, node: ast.Import | ast.ImportFrom, modules: Iterable[str]) -> list[str]:
    """The modules of bondgraph an import statement reaches (``from . import budget`` reaches the module)."""
    modules = list(modules)
    if isinstance(node, ast.Import):
        names = [alias.name for alias in node.names]
    else:
        if node.level:
            base = (module if is_package else module.rpartition(".")[0]).split(".")
            base = base[: len(base) - (node.level - 1)]
            source = ".".join([*base, *([node.module] if node.module else [])])
        else:
            source = node.module or ""
        names = [f"{source}.{alias.name}" if f"{source}.{alias.name}" in modules else source for alias in node.names]
    found = [_resolved(name, modules) for name in names if name.split(".")[0] == "bondgraph"]
    return list(dict.fromkeys(target for target in found if target and target != module))


def _qualified_functions(tree: ast.Module) -> Iterator[tuple[str, ast.FunctionDef | ast.AsyncFunctionDef]]:
    def walk(node: ast.AST, prefix: str) -> Iterator[tuple[str, ast.FunctionDef | ast.AsyncFunctionDef]]:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                yield prefix + child.name, child
                yield from walk(child, prefix + child.name + ".")
            elif isinstance(child, ast.ClassDef):
                yield from walk(child, prefix + child.name + ".")

    yield from walk(tree, "")


def read_imports(module: str, source: str, is_package: bool, modules: Iterable[str],
                 hooks: set[str] = frozenset()) -> list[Import]:  # type: ignore[assignment]
    """Every import of bondgraph that ``source`` (the text of ``module``) makes."""
    tree = ast.parse(source)
    inside = {id(n) for f in ast.walk(tree) if isinstance(f, (ast.FunctionDef, ast.AsyncFunctionDef))
              for n in ast.walk(f)}
    in_hooks = {id(n) for name, f in _qualified_functions(tree) if name in hooks for n in ast.walk(f)}
    typing = {id(n) for block in ast.walk(tree)
              if isinstance(block, ast.If) and "TYPE_CHECKING" in ast.unparse(block.test) for n in ast.walk(block)}
    names = [n for n in ast.walk(tree) if isinstance(n, ast.Name)]
    used_in_hooks = {n.id for n in names if id(n) in in_hooks}
    used_outside_hooks = {n.id for n in names if id(n) not in in_hooks}
    found = []
    for node in ast.walk(tree):
        if not isinstance(node, (ast.Import, ast.ImportFrom)):
            continue
        hook = id(node) in in_hooks
        if id(node) in typing and not hook:  # imported for annotations: a hook's alone, or anyone's
            bound = {(alias.asname or alias.name).split(".")[0] for alias in node.names}
            hook = bool(bound & used_in_hooks) and not bound & used_outside_hooks
        for target in _targets(module, is_package, node, modules):
            found.append(Import(module, target, node.lineno, id(node) in inside, id(node) in typing, hook))
    return found


@functools.cache
def imports() -> tuple[Import, ...]:
    """Every import of every module of the package (read once)."""
    found = []
    for module, path in MODULES.items():
        found += read_imports(module, path.read_text(encoding="utf-8"), path.name == "__init__.py", MODULES,
                              HOOKS.get(module, set()))
    return tuple(found)


def cycles(edges: Iterable[Import]) -> list[list[Import]]:
    """The import cycles among modules: for each set of modules that reach each other, the imports inside it."""
    graph = nx.DiGraph()
    for edge in edges:
        if not edge.hook:
            graph.add_edge(edge.module, edge.target, edge=edge)
    found = []
    for knot in nx.strongly_connected_components(graph):
        if len(knot) > 1:
            found.append(sorted((graph.edges[a, b]["edge"] for a, b in graph.subgraph(knot).edges),
                                key=lambda e: (e.module, e.target)))
    return found


def test_every_module_belongs_to_a_known_room() -> None:
    rooms = {room_of(p) for p in PACKAGE.rglob("*.py")}
    assert rooms <= set(ALLOWED), f"rooms without rules: {sorted(rooms - set(ALLOWED))}"


@pytest.mark.slow
def test_imports_between_rooms_follow_the_rules() -> None:
    broken = []
    for edge in imports():
        if edge.typing or edge.target_room == edge.room:
            continue
        allowed = ALLOWED[edge.room] | (LAZY.get(edge.room, set()) if edge.lazy else set())
        if edge.target_room not in allowed:
            where = "inside a function" if edge.lazy else "at module level"
            broken.append(f"{MODULES[edge.module].relative_to(PACKAGE)}:{edge.line}: {edge.room} imports "
                          f"{edge.target_room} {where}")
    assert not broken, "\n".join(broken)


@pytest.mark.slow
def test_no_module_reaches_itself_through_imports() -> None:
    found = cycles(imports())
    shown = ["\n".join(f"  {e.module} -> {e.target} (line {e.line}{', inside a function' if e.lazy else ''}"
                       f"{', TYPE_CHECKING' if e.typing else ''})" for e in knot) for knot in found]
    assert not found, "import cycles:\n" + "\n\n".join(shown)


def test_the_cycle_check_sees_lazy_and_typing_imports_and_spares_only_the_hooks() -> None:
    modules = ["bondgraph.a", "bondgraph.b", "bondgraph.c"]
    a = "from .b import f\n"
    b = ("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .c import C\n"
         "class B:\n    def hook(self) -> int:\n        from .a import g\n        return g()\n"
         "    def other(self) -> None:\n        from .a import h\n")
    c = "def late():\n    from .b import B\n"

    def knots(b_source: str, *more: tuple[str, str]) -> list[list[str]]:
        edges = read_imports("bondgraph.a", a, False, modules)
        edges += read_imports("bondgraph.b", b_source, False, modules, {"B.hook"})
        for module, source in more:
            edges += read_imports(module, source, False, modules)
        return [sorted({e.module for e in knot}) for knot in cycles(edges)]

    # a -> b -> a inside a function that is no hook; b -> c under TYPE_CHECKING, c -> b inside a function
    assert knots(b, ("bondgraph.c", c)) == [["bondgraph.a", "bondgraph.b", "bondgraph.c"]]
    hooked = b.replace("    def other(self) -> None:\n        from .a import h\n", "")
    assert knots(hooked, ("bondgraph.c", c)) == [["bondgraph.b", "bondgraph.c"]]  # the hook is spared, typing is not
    for_the_hook = hooked.replace("def hook(self) -> int:", "def hook(self) -> C:")
    assert knots(for_the_hook, ("bondgraph.c", c)) == []  # C is imported for the hook's signature only


@pytest.mark.slow
def test_the_reader_finds_function_level_imports_in_subpackages() -> None:
    found = {(e.module, e.target): e for e in imports()}
    assert found["bondgraph.model", "bondgraph.render"].hook  # _repr_svg_
    assert found["bondgraph.derive.equations", "bondgraph.numeric"].lazy
    assert found["bondgraph.derive.equations", "bondgraph.render.latex"].hook
    assert not found["bondgraph.derive.sparse", "bondgraph.derive.structure"].lazy
    assert found["bondgraph.cli", "bondgraph.tilt"].lazy and not found["bondgraph.cli", "bondgraph.tilt"].hook


@pytest.mark.slow
def test_nothing_in_the_engine_imports_the_paper_or_the_command() -> None:
    offenders = [
        f"{MODULES[e.module].relative_to(PACKAGE)}:{e.line}"
        for e in imports()
        if e.room in ENGINE and e.target_room in {"tilt", "cli"}
    ]
    assert not offenders


def test_the_rules_are_the_ones_the_architecture_page_states() -> None:
    page = (PACKAGE.parent / "docs" / "architecture.md").read_text(encoding="utf-8")
    for room in ALLOWED:
        if room != "__init__":
            assert f"`{room}`" in page, f"docs/architecture.md does not describe the room {room!r}"
    for names in HOOKS.values():
        for name in names:
            assert f"`{name}`" in page, f"docs/architecture.md does not list the hook {name}"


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
