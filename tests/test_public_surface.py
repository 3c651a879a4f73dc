"""The public surface is curated: few names, each one concept, and the README and examples use only them.

The README and the examples reach the rest through its module
(``from bondgraph.library import component``).

``tests/test_public_api.py`` writes the expected names out; these tests
state the rules the names follow: at most 35, none of them also a module,
one definition of each concept, the argument names of the functions that
mirror python-control, ``parameters=`` always a mapping of values, and a
wrong type a TypeError.
"""

from __future__ import annotations

import ast
import functools
import importlib
import inspect
import pkgutil
import re
from pathlib import Path

import pytest

import bondgraph
from bondgraph.errors import ArgumentTypeError, ModelFileError, ParameterError

PACKAGE = Path(bondgraph.__file__).resolve().parent
ROOT = PACKAGE.parent

#: The packages of bondgraph, each with the names of its own modules.
PACKAGES = {
    info.name: {sub.name for sub in pkgutil.iter_modules(importlib.import_module(info.name).__path__)}
    for info in pkgutil.walk_packages(bondgraph.__path__, "bondgraph.")
    if info.ispkg and not info.name.startswith("bondgraph.tilt")
} | {"bondgraph": {sub.name for sub in pkgutil.iter_modules(bondgraph.__path__)}}


def test_at_most_35_public_names():
    assert len(bondgraph.__all__) <= 35, len(bondgraph.__all__)


def test_every_public_name_resolves():
    missing = [name for name in bondgraph.__all__ if getattr(bondgraph, name, None) is None]
    assert missing == []


def test_no_public_name_is_also_a_module_of_the_package():
    assert sorted(set(bondgraph.__all__) & PACKAGES["bondgraph"]) == []


@pytest.mark.parametrize("package", sorted(PACKAGES))
def test_no_name_of_a_package_stands_for_both_a_module_and_something_else(package):
    # bondgraph.export was a function and a package; analysis.stability, studies.sweep and io.dump
    # functions hid the modules of the same name.
    module = importlib.import_module(package)
    clashes = [
        name for name in getattr(module, "__all__", [])
        if name in PACKAGES[package] and not inspect.ismodule(getattr(module, name))
    ]
    assert clashes == []
    assert callable(module) is False  # a package is a module, never a function


@functools.cache
def _package_nodes() -> tuple[tuple[str, ast.AST], ...]:
    """Every node of every module of the package, with the module's path."""
    return tuple(
        (str(path.relative_to(ROOT)), node)
        for path in sorted(PACKAGE.rglob("*.py"))
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8")))
    )


def _definitions(kind: type, name: str) -> list[str]:
    return [path for path, node in _package_nodes() if isinstance(node, kind) and node.name == name]  # type: ignore[attr-defined]


@pytest.mark.slow  # reads every module of the package
@pytest.mark.parametrize(("kind", "name"), [(ast.FunctionDef, "step_response"), (ast.ClassDef, "Port"),
                                            (ast.FunctionDef, "model_names"), (ast.FunctionDef, "load_model")])
def test_one_definition_of_each_concept(kind, name):
    assert len(_definitions(kind, name)) == 1, _definitions(kind, name)


def test_the_controllers_do_not_take_the_name_pandas_goes_by():
    assert "pd" not in bondgraph.__all__ and "pd" not in bondgraph.analysis.__all__
    assert list(_arguments(bondgraph.pd_controller)) == ["K", "z"]


# -- names of arguments --------------------------------------------------------------------------------


def _arguments(function) -> dict[str, inspect.Parameter]:
    return dict(inspect.signature(function).parameters)


@pytest.mark.slow  # imports python-control
@pytest.mark.parametrize(("ours", "theirs"), [
    ("step_response", "step_response"), ("step_metrics", "step_info"), ("analysis.impulse_response",
                                                                        "impulse_response"),
])
def test_time_arguments_are_named_as_python_control_names_them(ours, theirs):
    control = pytest.importorskip("control")
    function = bondgraph
    for part in ours.split("."):
        function = getattr(function, part)
    mine, reference = _arguments(function), _arguments(getattr(control, theirs))
    time_names = {name for name in reference if name.startswith("timepts")}
    assert "timepts" in mine
    assert {name for name in mine if name.startswith("T")} == set()
    assert {name for name in mine if name.startswith("timepts")} <= time_names


def test_parameters_always_means_values_and_bounds_are_bounds():
    functions = [name for name in bondgraph.__all__ if inspect.isfunction(getattr(bondgraph, name))]
    with_parameters = [name for name in functions if "parameters" in _arguments(getattr(bondgraph, name))]
    assert {"simulate", "sweep", "sensitivity", "fit"} <= set(with_parameters)
    for name in with_parameters:
        annotation = str(_arguments(getattr(bondgraph, name))["parameters"].annotation)
        assert annotation.startswith("Mapping[str, float") and "tuple" not in annotation, (name, annotation)
    for name in ("fit", "sobol"):
        assert "tuple[float, float]" in str(_arguments(getattr(bondgraph, name))["bounds"].annotation)


# -- dumps and dump ------------------------------------------------------------------------------------

MODEL = "elements:\n  - {name: C, type: C, value: 2.0}\n  - {name: R, type: R, value: 1.0}\nbonds: [[C, R]]\n"


def test_dumps_returns_the_text_and_dump_writes_it_to_a_file(tmp_path):
    bg = bondgraph.loads(MODEL)
    text = bondgraph.dumps(bg)
    assert isinstance(text, str) and "{name: C, type: \"C\", value: 2.0}" in text
    file = tmp_path / "model.yaml"
    assert bondgraph.dump(bg, file) is None
    assert file.read_text(encoding="utf-8") == text
    assert bondgraph.dumps(bondgraph.load(file)) == text


def test_dump_never_writes_over_the_file_the_model_was_read_from(tmp_path):
    file = tmp_path / "model.yaml"
    file.write_text(MODEL, encoding="utf-8")
    before = file.read_bytes()
    with pytest.raises(ParameterError, match="would overwrite the input file"):
        bondgraph.dump(bondgraph.load(file), file)
    assert file.read_bytes() == before


# -- a wrong type is a TypeError -----------------------------------------------------------------------


@pytest.mark.parametrize("call", [
    lambda: bondgraph.dump(bondgraph.BondGraph("m"), 42),
    lambda: bondgraph.export_code(bondgraph.derive_equations(bondgraph.load_model("rlc_series")), 42),
    lambda: bondgraph.load_model(42),
    lambda: bondgraph.library.path(None),
    lambda: bondgraph.sobol(bondgraph.derive_equations(bondgraph.load_model("rlc_series")), [("R1", 1, 2)],
                            output="C1.e", t=1.0),
    lambda: bondgraph.gain_controller("3"),
], ids=["dump path", "export_code path", "load_model name", "library.path name", "sobol bounds", "gain_controller"])
def test_a_wrong_type_is_a_type_error(call):
    with pytest.raises(ArgumentTypeError) as caught:
        call()
    assert isinstance(caught.value, TypeError)


def test_an_unknown_bundled_model_is_still_a_file_error_that_lists_them():
    with pytest.raises(ModelFileError, match=r"no bundled model 'nosuch'; expected one of .*rlc_series"):
        bondgraph.load_model("nosuch")


# -- the README and the examples -----------------------------------------------------------------------


def _python_blocks(markdown: str) -> list[str]:
    return re.findall(r"^```python\n(.*?)^```", markdown, flags=re.M | re.S)


def _names_used(source: str) -> set[str]:
    """Every X of ``from bondgraph import X`` and of ``bondgraph.X`` (under any alias of the package)."""
    tree = ast.parse(source)
    aliases = {"bondgraph"}
    used = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            aliases |= {alias.asname or alias.name for alias in node.names if alias.name == "bondgraph"}
        elif isinstance(node, ast.ImportFrom) and node.module == "bondgraph" and node.level == 0:
            used |= {alias.name for alias in node.names}
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id in aliases:
            used.add(node.attr)
    return used


def _outside_the_surface(names: set[str]) -> list[str]:
    """Names that are not public names; a module is imported by its own name (``from bondgraph.library ...``)."""
    return sorted(names - set(bondgraph.__all__))


def test_the_readme_uses_only_public_names():
    blocks = _python_blocks((ROOT / "README.md").read_text(encoding="utf-8"))
    assert len(blocks) >= 5
    used = set().union(*(_names_used(block) for block in blocks))
    assert {"BondGraph", "derive_equations", "simulate"} <= used
    assert _outside_the_surface(used) == []


@pytest.mark.parametrize("path", sorted((ROOT / "examples").glob("*.py")), ids=lambda p: p.name)
def test_the_examples_use_only_public_names(path):
    assert _outside_the_surface(_names_used(path.read_text(encoding="utf-8"))) == []


def test_the_check_of_names_sees_old_names():
    assert _outside_the_surface(_names_used("import bondgraph as bgt\nbgt.pd(1, 2)\nbgt.LinearSystem")) == [
        "LinearSystem", "pd"]
    assert _outside_the_surface(_names_used("from bondgraph import model_names, dump")) == ["model_names"]
