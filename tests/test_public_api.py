"""The public surface of ``bondgraph``: what ``import bondgraph`` offers, and what it costs.

The expected names are written out here, so that adding or removing a
public name is a decision made in this file, not a side effect.
"""

from __future__ import annotations

import ast
import importlib
import inspect
import json
import subprocess
import sys
from pathlib import Path

import pytest

import bondgraph

PACKAGE = Path(bondgraph.__file__).resolve().parent
ROOT = PACKAGE.parent

EXPECTED = {
    "BondGraph",
    "BondGraphError",
    "ModelError",
    "ModelFileError",
    "ParameterError",
    "StateEquations",
    "assign_causality",
    "closed_loop",
    "derive_equations",
    "draw",
    "dump",
    "dumps",
    "export_code",
    "find_equilibrium",
    "fit",
    "frequency_response",
    "gain_controller",
    "gain_for_damping",
    "load",
    "load_model",
    "loads",
    "monte_carlo",
    "pd_controller",
    "pole_zero",
    "sensitivity",
    "simulate",
    "sobol",
    "sparse_linearize",
    "stability",
    "step_metrics",
    "step_response",
    "sweep",
    "symbolic_transfer_function",
    "transfer_function",
}

HEAVY = ("scipy", "control", "matplotlib", "pandas", "xarray", "dask", "distributed", "bondgraph.tilt")


def run(code: str) -> object:
    """The JSON printed by ``code`` in a fresh interpreter."""
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=False,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_all_is_sorted_unique_and_exactly_the_expected_names():
    assert bondgraph.__all__ == sorted(bondgraph.__all__)
    assert len(set(bondgraph.__all__)) == len(bondgraph.__all__)
    assert set(bondgraph.__all__) == EXPECTED


def test_no_private_names():
    assert [name for name in bondgraph.__all__ if name.startswith("_")] == []


def test_dir_lists_the_public_names():
    assert dir(bondgraph) == sorted(bondgraph.__all__)


def test_the_tilt_application_is_not_a_top_level_name():
    for name in ("reproduce", "Reproduction", "Row", "paper_figures"):
        with pytest.raises(AttributeError, match=name):
            getattr(bondgraph, name)


def test_an_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="has no attribute 'nosuch'"):
        bondgraph.nosuch  # noqa: B018


def _documented_in_source(module: object, name: str) -> bool:
    """A ``#:`` comment above the assignment of ``name``, or a string right after it."""
    source = inspect.getsource(module)  # type: ignore[arg-type]
    tree = ast.parse(source)
    lines = source.splitlines()
    body = tree.body
    for k, node in enumerate(body):
        targets = node.targets if isinstance(node, ast.Assign) else [node.target] if isinstance(
            node, ast.AnnAssign) else []
        if not any(isinstance(t, ast.Name) and t.id == name for t in targets):
            continue
        above = lines[node.lineno - 2].strip() if node.lineno >= 2 else ""
        after = body[k + 1] if k + 1 < len(body) else None
        string_after = (isinstance(after, ast.Expr) and isinstance(after.value, ast.Constant)
                        and isinstance(after.value.value, str))
        return above.startswith("#:") or string_after
    return False


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_every_name_resolves_and_is_documented(name):
    value = getattr(bondgraph, name)
    if inspect.isclass(value) or inspect.isfunction(value):
        doc = value.__doc__ or ""
        # a dataclass without a docstring gets its signature, "Name(field, ...)", as __doc__
        assert doc.strip() and not doc.startswith(f"{value.__name__}("), f"{name} has no docstring"
    else:
        module = importlib.import_module(bondgraph._LAZY[name], "bondgraph")
        assert _documented_in_source(module, name), f"{name}: no '#:' comment or docstring in {module.__name__}"


def test_each_name_comes_from_the_module_its_table_line_names():
    for name, module in bondgraph._LAZY.items():
        assert getattr(importlib.import_module(module, "bondgraph"), name) is getattr(bondgraph, name), name


def test_the_type_checking_imports_match_the_table():
    tree = ast.parse((PACKAGE / "__init__.py").read_text(encoding="utf-8"))
    block = next(node for node in tree.body if isinstance(node, ast.If) and ast.unparse(node.test) == "TYPE_CHECKING")
    imported = {
        alias.name: "." * node.level + (node.module or "")
        for node in block.body if isinstance(node, ast.ImportFrom)
        for alias in node.names
    }
    assert imported == bondgraph._LAZY
    assert set(imported) == set(bondgraph.__all__)


def test_import_bondgraph_leaves_the_heavy_libraries_and_the_tilt_application_out():
    code = f"import json, sys, bondgraph; print(json.dumps([m for m in {HEAVY!r} if m in sys.modules]))"
    assert run(code) == []


@pytest.mark.slow
def test_no_public_name_pulls_in_plotting_or_the_tilt_application():
    code = (
        "import json, sys, bondgraph\n"
        "for name in bondgraph.__all__: getattr(bondgraph, name)\n"
        "print(json.dumps([m for m in ('matplotlib', 'bondgraph.tilt') if m in sys.modules]))"
    )
    assert run(code) == []


# -- who imports what ---------------------------------------------------------------------------------


def _imports(path: Path) -> list[tuple[ast.ImportFrom | ast.Import, bool]]:
    """Every import of ``path``, with whether it sits under ``if TYPE_CHECKING:``."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    typing_only = {
        id(inner)
        for node in ast.walk(tree)
        if isinstance(node, ast.If) and ast.unparse(node.test) == "TYPE_CHECKING"
        for inner in ast.walk(node)
    }
    imports = [node for node in ast.walk(tree) if isinstance(node, (ast.Import, ast.ImportFrom))]
    return [(node, id(node) in typing_only) for node in imports]


def _absolute(path: Path, node: ast.ImportFrom) -> str:
    """The absolute module of a ``from ... import`` in ``path`` (a file of the package)."""
    if node.level == 0:
        return node.module or ""
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    base = parts[: len(parts) - node.level]
    return ".".join([*base, node.module] if node.module else base)


def _modules(path: Path) -> set[str]:
    found = set()
    for node, _ in _imports(path):
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
        else:
            found.add(_absolute(path, node))
            found |= {f"{_absolute(path, node)}.{alias.name}" for alias in node.names}
    return found


@pytest.mark.slow
def test_nothing_in_the_engine_imports_the_tilt_application():
    engine = [p for p in PACKAGE.rglob("*.py") if "tilt" not in p.relative_to(PACKAGE).parts and p.name != "cli.py"]
    offenders = {
        str(p.relative_to(ROOT)): sorted(m for m in _modules(p) if m.split(".")[:2] == ["bondgraph", "tilt"])
        for p in engine
    }
    assert {k: v for k, v in offenders.items() if v} == {}


def _attributes_of(path: Path, alias: str) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    return {
        node.attr for node in ast.walk(tree)
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id == alias
    }


@pytest.mark.parametrize("path", sorted((PACKAGE / "tilt").glob("*.py")), ids=lambda p: p.name)
def test_the_tilt_application_uses_public_names_only(path):
    for node, typing_only in _imports(path):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names if alias.name.split(".")[0] == "bondgraph"]
            assert all(name == "bondgraph" for name in names), (path.name, names)
        elif not typing_only:
            module = _absolute(path, node)
            assert module == "bondgraph.tilt" or module.startswith("bondgraph.tilt.") or \
                module.split(".")[0] != "bondgraph", (path.name, module)
    used = _attributes_of(path, "bondgraph")
    allowed = set(bondgraph.__all__) | set(bondgraph._SUBPACKAGES)  # like the command line
    assert used <= allowed, sorted(used - allowed)


def test_the_command_line_uses_public_names_only():
    path = PACKAGE / "cli.py"
    for node, _ in _imports(path):
        if isinstance(node, ast.ImportFrom):
            assert node.level == 0 and (node.module or "").split(".")[0] != "bondgraph", ast.unparse(node)
        else:
            names = [alias.name for alias in node.names if alias.name.split(".")[0] == "bondgraph"]
            assert set(names) <= {"bondgraph", "bondgraph.tilt"}, names
    used = _attributes_of(path, "bgt")
    allowed = set(bondgraph.__all__) | set(bondgraph._SUBPACKAGES)
    assert used <= allowed, sorted(used - allowed)
