"""Model files: YAML text <-> BondGraph (convention_version 1).

Files are read with PyYAML's safe composer only: no tags that build Python
objects, no aliases expanding without bound, limits on size, depth and node
count. Expressions inside the file are parsed later by the project's own
whitelisted parser, never evaluated.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from .errors import BondGraphError, ModelFileError
from .model import BondGraph

__all__ = ["load", "loads", "dump", "load_expected", "CONVENTION_VERSION", "MAX_FILE_BYTES", "MAX_NODES", "MAX_DEPTH"]

CONVENTION_VERSION = 1
MAX_FILE_BYTES = 2_000_000
MAX_NODES = 200_000
MAX_DEPTH = 40

_TOP = {"name", "description", "convention_version", "parameters", "elements", "bonds",
        "aux_states", "outputs", "expected", "notes"}
_ELEMENT = {"name", "type", "value", "input", "law", "conductance_law", "modulus", "params", "notes"}
_STANDARD_TAGS = {
    "tag:yaml.org,2002:" + t for t in ("str", "int", "float", "bool", "null", "map", "seq")
}


class _Lines:
    """Where each mapping entry and list item stood in the file."""

    def __init__(self) -> None:
        self.of: dict[int, Any] = {}

    def line(self, container: object, key: object, default: int | None = None) -> int | None:
        table = self.of.get(id(container))
        if isinstance(table, dict):
            return table.get(key, default)  # type: ignore[no-any-return]
        if isinstance(table, list) and isinstance(key, int) and 0 <= key < len(table):
            return table[key]  # type: ignore[no-any-return]
        return default


def _convert(root: yaml.Node, lines: _Lines, where: str) -> Any:
    """Turn composed YAML nodes into plain data, bounded in depth and size."""
    count = 0
    seen: set[int] = set()
    constructor = yaml.SafeLoader("")

    def fail(node: yaml.Node, text: str) -> ModelFileError:
        line = node.start_mark.line + 1
        return ModelFileError(f"{where} line {line}: {text}", path=where, line=line)

    def walk(node: yaml.Node, depth: int) -> Any:
        nonlocal count
        count += 1
        if count > MAX_NODES:
            raise fail(node, f"expected at most {MAX_NODES} YAML nodes; the file has more")
        if depth > MAX_DEPTH:
            raise fail(node, f"expected nesting at most {MAX_DEPTH} deep; found deeper")
        if node.tag not in _STANDARD_TAGS:
            raise fail(node, f"YAML tag {node.tag!r} is not allowed; only plain data is")
        if isinstance(node, yaml.ScalarNode):
            return constructor.construct_object(node, deep=False)
        if id(node) in seen:
            raise fail(node, "YAML aliases of collections are not allowed; write the data out")
        seen.add(id(node))
        if isinstance(node, yaml.SequenceNode):
            items = [walk(child, depth + 1) for child in node.value]
            lines.of[id(items)] = [child.start_mark.line + 1 for child in node.value]
            return items
        mapping: dict[Any, Any] = {}
        table: dict[Any, int] = {}
        for key_node, value_node in node.value:
            key = walk(key_node, depth + 1)
            if not isinstance(key, (str, int, float, bool)) and key is not None:
                raise fail(key_node, "expected a plain key")
            if key in mapping:
                raise fail(key_node, f"key {key!r} is given twice")
            mapping[key] = walk(value_node, depth + 1)
            table[key] = key_node.start_mark.line + 1
        lines.of[id(mapping)] = table
        return mapping

    return walk(root, 0)


def _read_text(path: str | os.PathLike[str]) -> str:
    where = str(path)
    target = Path(path)
    if target.is_dir():
        raise ModelFileError(f"{where}: expected a model file, found a directory", path=where)
    try:
        size = target.stat().st_size
    except OSError as error:
        raise ModelFileError(f"{where}: cannot read the file ({error.strerror})", path=where) from None
    if size > MAX_FILE_BYTES:
        raise ModelFileError(
            f"{where}: expected a model file of at most {MAX_FILE_BYTES} bytes, found {size}", path=where
        )
    try:
        return target.read_text(encoding="utf-8")
    except UnicodeDecodeError as error:
        raise ModelFileError(f"{where}: expected UTF-8 text ({error.reason})", path=where) from None
    except OSError as error:
        raise ModelFileError(f"{where}: cannot read the file ({error.strerror})", path=where) from None


def load(path: str | os.PathLike[str]) -> BondGraph:
    """Read a bond graph from a YAML model file.

    Raises
    ------
    ModelFileError
        For anything wrong in the file; the message names the file, the
        line, and the element or bond. All problems are reported together.
    """
    return loads(_read_text(path), path=str(path))


def load_expected(path: str | os.PathLike[str]) -> Mapping[str, Any] | None:
    """The ``expected`` block of a model file, or None."""
    document = _document(_read_text(path), str(path), _Lines())
    expected = document.get("expected")
    return expected if isinstance(expected, Mapping) else None


def _document(text: str, where: str, lines: _Lines) -> dict[str, Any]:
    if len(text) > MAX_FILE_BYTES:
        raise ModelFileError(f"{where}: expected at most {MAX_FILE_BYTES} characters, found {len(text)}")
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        line = mark.line + 1 if mark is not None else None
        problem = getattr(error, "problem", None) or str(error).splitlines()[0]
        at = f" line {line}" if line else ""
        raise ModelFileError(f"{where}{at}: not valid YAML ({problem})", path=where, line=line) from None
    except RecursionError:
        raise ModelFileError(f"{where}: YAML nested too deeply", path=where) from None
    if root is None:
        raise ModelFileError(f"{where}: the file is empty; expected a mapping with 'elements' and 'bonds'", path=where)
    data = _convert(root, lines, where)
    if not isinstance(data, dict):
        raise ModelFileError(
            f"{where} line 1: expected a mapping with 'elements' and 'bonds', found {type(data).__name__}",
            path=where,
            line=1,
        )
    return data


def loads(text: str, path: str | None = None) -> BondGraph:
    """Read a bond graph from YAML text (see :func:`load`).

    Examples
    --------
    >>> from bondgraph import loads
    >>> bg = loads('''
    ... name: rc
    ... elements:
    ...   - {name: V, type: Se, input: u}
    ...   - {name: J, type: "0"}
    ...   - {name: C1, type: C, value: 1.0e-3}
    ...   - {name: R1, type: R, value: 100}
    ... bonds: [[V, J], [J, C1], [J, R1]]
    ... ''')
    >>> bg, [e.kind for e in bg.elements]
    (BondGraph('rc', 4 elements, 3 bonds), ['Se', '0', 'C', 'R'])
    """
    where = path or "<text>"
    lines = _Lines()
    data = _document(text, where, lines)
    return _Builder(data, lines, where).build()


class _Builder:
    def __init__(self, data: dict[str, Any], lines: _Lines, where: str) -> None:
        self.data = data
        self.lines = lines
        self.where = where
        self.problems: list[tuple[int | None, str]] = []

    def problem(self, line: int | None, text: str) -> None:
        self.problems.append((line, text))

    def at(self, container: object, key: object) -> int | None:
        return self.lines.line(container, key)

    def build(self) -> BondGraph:
        data = self.data
        for key in data:
            if key not in _TOP:
                self.problem(self.at(data, key), f"unknown key {key!r}; expected one of {', '.join(sorted(_TOP))}")
        version = data.get("convention_version", CONVENTION_VERSION)
        if version != CONVENTION_VERSION or isinstance(version, bool):
            self.problem(
                self.at(data, "convention_version"),
                f"convention_version: expected {CONVENTION_VERSION}, found {version!r}",
            )
        name = data.get("name", Path(self.where).stem if self.where != "<text>" else "model")
        description = data.get("description", "")
        for key, item in (("name", name), ("description", description)):
            if not isinstance(item, str):
                self.problem(self.at(data, key), f"{key}: expected text, found {item!r}")
        bg = BondGraph(str(name), description=str(description) if isinstance(description, str) else "")
        self.parameters(bg)
        element_lines = self.elements(bg)
        self.bonds(bg)
        if not self.problems:
            for message in bg.problems():
                element = message.split("'")[1] if "'" in message else ""
                self.problem(element_lines.get(element), message)
        self.aux_states(bg)
        self.outputs(bg)
        if self.problems:
            self.raise_problems()
        return bg

    def raise_problems(self) -> None:
        ordered = sorted(self.problems, key=lambda p: (p[0] is None, p[0] or 0))
        texts = [f"{self.where} line {line}: {text}" if line else f"{self.where}: {text}" for line, text in ordered]
        first = ordered[0][0]
        error = ModelFileError.collected(texts, what=f"model file {self.where}")
        raise ModelFileError(error.message, error.problems, path=self.where, line=first)

    def section(self, key: str, kind: type, required: bool = False) -> Any:
        if key not in self.data:
            if required:
                self.problem(None, f"expected a list {key!r}; the file has none")
            return kind()
        value = self.data[key]
        if value is None:
            return kind()
        if not isinstance(value, kind):
            self.problem(self.at(self.data, key), f"{key}: expected a {kind.__name__}, found {value!r:.60}")
            return kind()
        return value

    def parameters(self, bg: BondGraph) -> None:
        params = self.section("parameters", dict)
        for key, value in params.items():
            self.attempt(self.at(params, key), lambda: bg.set_parameter(str(key), value), key)

    def attempt(self, line: int | None, action: Any, key: object = None) -> bool:
        try:
            action()
        except BondGraphError as error:
            for text in error.problems:
                self.problem(line, text)
            return False
        return True

    def elements(self, bg: BondGraph) -> dict[str, int | None]:
        items = self.section("elements", list, required=True)
        where_is: dict[str, int | None] = {}
        for index, item in enumerate(items):
            line = self.at(items, index)
            if not isinstance(item, dict):
                self.problem(line, f"element {index + 1}: expected a mapping with name and type, found {item!r:.60}")
                continue
            label = f"element {item.get('name', index + 1)!r}"
            for key in item:
                if key not in _ELEMENT:
                    self.problem(self.at(item, key) or line, f"{label}: unknown key {key!r}; expected one of {', '.join(sorted(_ELEMENT))}")
            if "name" not in item or "type" not in item:
                self.problem(line, f"{label}: expected both 'name' and 'type'")
                continue
            params = item.get("params") or {}
            if not isinstance(params, dict):
                self.problem(line, f"{label}: params: expected a mapping, found {params!r:.60}")
                continue
            kind = item["type"]
            fields = {k: item.get(k) for k in ("value", "input", "law", "conductance_law", "modulus")}
            if self.attempt(line, lambda: bg.add(item["name"], kind, params=params, **fields)):
                where_is[str(item["name"])] = line
        return where_is

    def bonds(self, bg: BondGraph) -> None:
        items = self.section("bonds", list, required=True)
        for index, item in enumerate(items):
            line = self.at(items, index)
            pair = self.bond_pair(item)
            if pair is None:
                self.problem(line, f"bond {index + 1}: expected [from, to] or {{from: A, to: B}}, found {item!r:.60}")
                continue
            self.attempt(line, lambda: bg.connect(*pair))

    @staticmethod
    def bond_pair(item: object) -> tuple[str, str] | None:
        if isinstance(item, list) and len(item) == 2:
            pair = item
        elif isinstance(item, dict) and set(item) == {"from", "to"}:
            pair = [item["from"], item["to"]]
        else:
            return None
        if not all(isinstance(x, str) for x in pair):
            return None
        return pair[0], pair[1]

    def aux_states(self, bg: BondGraph) -> None:
        items = self.section("aux_states", list)
        for index, item in enumerate(items):
            line = self.at(items, index)
            rate = item.get("rate") if isinstance(item, dict) else None
            pair = self.bond_pair(rate.get("bond")) if isinstance(rate, dict) else None
            if not isinstance(item, dict) or pair is None or not isinstance(item.get("name"), str):
                self.problem(
                    line,
                    f"aux_states item {index + 1}: expected {{name: theta, rate: {{bond: [A, B], var: f}}}}",
                )
                continue
            var = rate.get("var", "f")  # type: ignore[union-attr]
            if not self.problems:
                self.attempt(line, lambda: bg.add_aux_state(item["name"], pair, var))

    def outputs(self, bg: BondGraph) -> None:
        items = self.section("outputs", list)
        bad = [x for x in items if not isinstance(x, str)]
        if bad:
            self.problem(self.at(self.data, "outputs"), f"outputs: expected names, found {bad[0]!r:.60}")
            return
        bg.set_outputs(items)


def dump(bg: BondGraph) -> str:
    """Write ``bg`` as YAML model-file text; :func:`loads` reads it back.

    Examples
    --------
    >>> from bondgraph import BondGraph, dump, loads
    >>> bg = BondGraph("lc").add("L", "I", value=1.0).add("J", "0").add("C", "C", value=2.0)
    >>> _ = bg.connect("J", "L"); _ = bg.connect("J", "C")
    >>> dump(loads(dump(bg))) == dump(bg)
    True
    """
    lines = [f"name: {_quote(bg.name)}"]
    if bg.description:
        lines.append(f"description: {_quote(bg.description)}")
    lines.append(f"convention_version: {CONVENTION_VERSION}")
    if bg.parameters:
        lines.append("parameters: {" + ", ".join(f"{k}: {_quote(v)}" for k, v in bg.parameters.items()) + "}")
    lines.append("elements:")
    for element in bg.elements:
        fields = [f"name: {element.name}", f"type: {_quote(element.kind)}"]
        for key in ("value", "input", "law", "conductance_law", "modulus"):
            item = getattr(element, key)
            if item is not None:
                fields.append(f"{key}: {_quote(item)}")
        if element.params:
            fields.append("params: {" + ", ".join(f"{k}: {_quote(v)}" for k, v in element.params.items()) + "}")
        lines.append("  - {" + ", ".join(fields) + "}")
    lines.append("bonds:")
    lines.extend(f"  - [{b.tail}, {b.head}]" for b in bg.bonds)
    if bg.aux_states:
        lines.append("aux_states:")
        for aux in bg.aux_states:
            lines.append(f"  - {{name: {aux.name}, rate: {{bond: [{aux.bond[0]}, {aux.bond[1]}], var: {aux.var}}}}}")
    if bg.outputs:
        lines.append("outputs: [" + ", ".join(_quote(o) for o in bg.outputs) + "]")
    return "\n".join(lines) + "\n"


def _quote(value: object) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    return yaml.safe_dump(str(value), default_style='"', width=10_000).strip()

