"""Model files as bond graphs (convention_version 1): :func:`load` and :func:`loads`.

The text is read by :mod:`bondgraph.io.yamlsafe` (plain data only, within
limits); this module turns that data into a
:class:`~bondgraph.model.BondGraph`, checking every key, name, element, bond,
auxiliary state and output on the way.

* Every expression (a law, a modulus, a value or parameter given as text) is
  checked at load time by :func:`bondgraph.expr.expression_names`, the
  whitelisted parser; it is never evaluated.
* Element names, shared and local parameters, inputs, auxiliary states and
  outputs share one namespace (:mod:`bondgraph.io.namespace`): a name
  defined as two different things is refused, naming both definitions and
  their lines.
* All problems of a file are collected and raised once as a
  :class:`~bondgraph.errors.ModelFileError` whose ``problems`` hold one
  message each, and each message names the file, the line and the element or
  bond.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import Any

from ..checks import MAX_NAME_CHARS, MESSAGE_CHARS, is_plain_name, name_problem, shorten, shown
from ..compose import MAX_COMPONENT_DEPTH, unknown_override_names
from ..element_checks import KIND_FIELDS, element_problems, output_problem, value_problem
from ..errors import BondGraphError, ModelFileError
from ..expr import expression_names
from ..model import BondGraph, model_text_problem
from ..variables import outermost, owner_of
from .namespace import Definition, clashes
from .references import Loading, Use, resolve
from .yamlsafe import Lines, parse_document, read_text

__all__ = ["CONVENTION_VERSION", "load", "loads"]

CONVENTION_VERSION = 1

_MAX_LISTED = 50  # problems spelled out in one error message

_TOP = {"name", "description", "convention_version", "parameters", "elements", "bonds",
        "aux_states", "outputs", "expected", "notes", "components", "ports"}
_COMPONENT = {"name", "model", "parameters", "notes"}
_PORT = {"name", "at", "domain", "power", "notes"}
_ELEMENT = {"name", "type", "value", "input", "law", "conductance_law", "modulus", "params", "monotone", "domain",
            "notes"}
_AUX = {"name", "rate", "notes"}
_RATE = {"bond", "var"}
_EXPRESSION_FIELDS = ("value", "law", "conductance_law", "modulus")


def load(path: str | os.PathLike[str], *, allow_outside: bool = False) -> BondGraph:
    """Read a bond graph from a YAML model file.

    Parameters
    ----------
    path : str or path-like
        The model file (UTF-8 YAML, at most :data:`MAX_FILE_BYTES` bytes).
    allow_outside : bool, optional
        Let ``components:`` name files outside the model's folder (absolute
        paths, ``..``, symbolic links out of it). Off by default, so that a
        model file from elsewhere cannot make the loader read other files.

    Returns
    -------
    BondGraph
        It remembers the files it was read from, this one and every
        component file (:attr:`~bondgraph.BondGraph.files`), so that no
        export or command writes over them.

    Raises
    ------
    ModelFileError
        For anything wrong in the file; every message names the file, the
        line, and the element or bond. All problems are reported together,
        one per item of ``error.problems``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from bondgraph import load
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (folder / "lc.yaml").write_text(
    ...     "elements: [{name: L, type: I, value: 1.0}, {name: J, type: '0'},\\n"
    ...     "           {name: C, type: C, value: 2.0}]\\n"
    ...     "bonds: [[J, L], [J, C]]\\n")
    >>> load(folder / "lc.yaml")
    BondGraph('lc', 3 elements, 2 bonds)
    """
    text = read_text(path)
    bg = _read(text, str(path), _top(str(path), allow_outside))
    bg.note_file(path)
    return bg


def loads(text: str, path: str | None = None, *, allow_outside: bool = False) -> BondGraph:
    """Read a bond graph from YAML text (see :func:`load`).

    Parameters
    ----------
    text : str
        The model file's text (bytes are decoded as UTF-8).
    path : str, optional
        The file the text came from, named in messages (``<text>`` if not
        given); paths of ``components:`` are relative to its folder. It is
        not read, so it is not among the graph's
        :attr:`~bondgraph.BondGraph.files`; the component files read are.
    allow_outside : bool, optional
        As :func:`load`.

    Raises
    ------
    ModelFileError
        As :func:`load`.

    Examples
    --------
    >>> from bondgraph import loads
    >>> bg = loads('''
    ... name: rc
    ... elements:
    ...   - {name: V, type: Se, input: u}
    ...   - {name: J, type: "0"}
    ...   - {name: C1, type: C, value: 1e-3}
    ...   - {name: R1, type: R, value: 100}
    ... bonds: [[V, J], [J, C1], [J, R1]]
    ... ''')
    >>> bg, [e.kind for e in bg.elements], bg.element("C1").value
    (BondGraph('rc', 4 elements, 3 bonds), ['Se', '0', 'C', 'R'], 0.001)
    >>> loads("elements: [{name: R1, type: Q}]\\nbonds: []", path="bad.yaml")
    Traceback (most recent call last):
    ...
    bondgraph.errors.ModelFileError: bad.yaml line 1: element 'R1': unknown kind 'Q'; ...
    """
    where = path or "<text>"
    return _read(text, where, _top(where, allow_outside))


class _TooDeepError(ModelFileError):
    """Components nested past :data:`~bondgraph.compose.MAX_COMPONENT_DEPTH`: raised at once, with the whole chain.

    It passes through every level up to the top file unchanged, so that its
    message names every link of the chain instead of being cut short under
    one prefix per level. It names the top file and the line of its first link.
    """

    def __init__(self, loading: Loading, use: Use) -> None:
        first = loading.uses[0] if loading.uses else use
        message = (
            f"{first.where} line {first.line}: components nest deeper than {MAX_COMPONENT_DEPTH} levels "
            f"(expected at most {MAX_COMPONENT_DEPTH}): {loading.nesting(use)}"
        )
        super().__init__(message, path=first.where, line=first.line)


def _read(text: str, where: str, loading: Loading) -> BondGraph:
    lines = Lines()
    data = parse_document(text, where, lines)
    return _Builder(data, lines, where, loading).build()


# -- from plain data to a BondGraph --------------------------------------------------
class _Builder:
    """Turns the top-level mapping into a BondGraph, collecting every problem."""

    def __init__(self, data: dict[Any, Any], lines: Lines, where: str, loading: Loading) -> None:
        self.loading = loading
        self.data = data
        self.lines = lines
        self.where = where
        self.problems: list[tuple[int, str]] = []
        self.element_lines: dict[str, int] = {}
        self.refused: set[str] = set()  # elements not added, or with a bond not added
        self.missing: set[str] = set()  # elements refused, their problems already reported
        self.names: list[Definition] = []  # every name the file defines, for the one namespace
        self.overrides: list[tuple[str, dict[Any, Any], int]] = []  # each component's overrides, and its line

    def problem(self, line: int | None, text: str) -> None:
        self.problems.append((line or self.lines.root, text))

    def at(self, container: object, key: object, default: int | None = None) -> int | None:
        return self.lines.line(container, key, default)

    def attempt(self, line: int | None, action: Callable[[], object]) -> bool:
        """Run ``action``; record the problems of a BondGraphError it raises."""
        try:
            action()
        except BondGraphError as error:
            for text in error.problems:
                self.problem(line, text)
            return False
        return True

    def build(self) -> BondGraph:
        bg = self.header()
        self.parameters(bg)
        self.components(bg)
        self.elements(bg)
        self.ports(bg)
        self.bonds(bg)
        self.structure(bg)
        aux = self.aux_states(bg)
        self.outputs(bg)
        self.override_names(bg)
        clashing = self.namespace(bg)
        for name, pair, var, line in aux:
            if name not in clashing:
                self.attempt(line, partial(bg.add_aux_state, name, pair, var))
        if self.problems:
            self.raise_problems()
        return bg

    def raise_problems(self) -> None:
        ordered = sorted(self.problems, key=lambda p: p[0])
        texts = [shorten(f"{self.where} line {line}: {text}", MESSAGE_CHARS, keep_end=True) for line, text in ordered]
        if len(texts) == 1:
            message = texts[0]
        else:
            shown = texts[:_MAX_LISTED]
            more = f"\n  ... and {len(texts) - len(shown)} more" if len(texts) > len(shown) else ""
            message = (
                f"{len(texts)} problems in the model file {self.where}:\n"
                + "\n".join(f"  - {t}" for t in shown)
                + more
            )
        raise ModelFileError(message, texts, path=self.where, line=ordered[0][0])

    def header(self) -> BondGraph:
        data = self.data
        for key in data:
            if key not in _TOP:
                expected = ", ".join(sorted(_TOP))
                self.problem(self.at(data, key), f"unknown key {shown(key)}; expected one of {expected}")
        version = data.get("convention_version", CONVENTION_VERSION)
        if not isinstance(version, int) or isinstance(version, bool) or version != CONVENTION_VERSION:
            self.problem(
                self.at(data, "convention_version"),
                f"convention_version: expected {CONVENTION_VERSION}, found {shown(version)}",
            )
        stem = Path(self.where).stem if self.where != "<text>" else "model"
        name = data.get("name", stem if model_text_problem(stem, "", one_line=True) is None else "model")
        description = data.get("description", "")
        for key, item in (("name", name), ("description", description), ("notes", data.get("notes", ""))):
            if not isinstance(item, str) and item is not None:
                self.problem(self.at(data, key), f"{key}: expected text, found {shown(item)}")
        kept = {"name": "model", "description": ""}  # in place of text refused, to read on
        for key, item in (("name", name), ("description", description)):
            if isinstance(item, str):
                problem = model_text_problem(item, key, one_line=key == "name")
                if problem is None:
                    kept[key] = item
                else:
                    self.problem(self.at(data, key), problem)
        return BondGraph(kept["name"], description=kept["description"])

    def section(self, key: str, kind: type, required: bool = False) -> Any:
        if key not in self.data:
            if required:
                self.problem(self.lines.root, f"expected a list {key!r} at the top level; the file has none")
            return kind()
        value = self.data[key]
        if value is None:
            return kind()
        if not isinstance(value, kind):
            self.problem(self.at(self.data, key), f"{key}: expected a {kind.__name__}, found {shown(value)}")
            return kind()
        return value

    def parameters(self, bg: BondGraph) -> None:
        params = self.section("parameters", dict)
        for key, value in params.items():
            line = self.at(params, key)
            if self.name_ok(key, "parameter", line) and self.attempt(line, partial(bg.set_parameter, key, value)):
                self.names.append(Definition("parameter", key, line or self.lines.root))

    def name_ok(self, name: object, what: str, line: int | None) -> bool:
        """A name must be text (YAML reads some bare words as others); the grammar checks the rest."""
        if isinstance(name, str):
            return True
        hint = " (YAML reads a bare on, off, yes, no, true, false or null as such: quote it)"
        self.problem(line, f"{name_problem(name, what)}{hint if isinstance(name, bool) or name is None else ''}")
        return False

    def elements(self, bg: BondGraph) -> None:
        items = self.section("elements", list, required=True)
        for index, item in enumerate(items):
            line = self.at(items, index)
            if not isinstance(item, dict):
                self.problem(
                    line, f"element {index + 1}: expected a mapping with name and type, found {shown(item)}"
                )
                continue
            self.element(bg, item, index, line)

    def element(self, bg: BondGraph, item: dict[Any, Any], index: int, line: int | None) -> None:
        name = item.get("name")
        label = f"element {shown(name) if 'name' in item else index + 1}"
        for key in item:
            if key not in _ELEMENT:
                self.problem(
                    self.at(item, key, line),
                    f"{label}: unknown key {shown(key)}; expected one of {', '.join(sorted(_ELEMENT))}",
                )
        if "name" not in item or "type" not in item:
            self.problem(line, f"{label}: expected both 'name' and 'type'")
            return
        if not self.name_ok(name, "element", line) or not isinstance(name, str):
            return
        fine = True
        if item.get("notes") is not None and not isinstance(item["notes"], str):
            self.problem(self.at(item, "notes", line), f"{label}: notes: expected text, found {shown(item['notes'])}")
            fine = False
        fields = {key: item.get(key) for key in (*KIND_FIELDS, "params", "domain")}
        fields.update(name=name, monotone=item.get("monotone", False))
        problems = element_problems(item["type"], fields)
        for problem in problems:
            key = "type" if problem.field == "kind" else problem.field
            container = item.get("params") if problem.key is not None else item
            self.problem(self.at(container, problem.key if problem.key is not None else key, line), problem.text)
        given = {key: value for key, value in fields.items() if key != "name"}
        added = not problems and self.attempt(line, partial(bg.add, name, item["type"], **given))  # type: ignore[arg-type]
        if added:
            self.element_lines[name] = line or self.lines.root
            bg.note_origin(name, f"{self.where} line {line or self.lines.root}")
            self.define_element(bg, name, item, item.get("params") or {}, line or self.lines.root)
        elif name not in bg:
            self.missing.add(name)
        if not added or not fine:
            self.refused.add(name)

    def bonds(self, bg: BondGraph) -> None:
        items = self.section("bonds", list, required=True)
        for index, item in enumerate(items):
            line = self.at(items, index)
            pair = self.bond_pair(item)
            if pair is None:
                self.problem(
                    line, f"bond {index + 1}: expected [from, to] or {{from: A, to: B}}, found {shown(item)}"
                )
                continue
            if any(outermost(end) in self.missing for end in pair):
                self.refused.update(pair)  # the element's own problem says why
            elif not self.attempt(line, partial(bg.connect, *pair)):
                self.refused.update(pair)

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

    def structure(self, bg: BondGraph) -> None:
        """Port counts of the elements whose own entry and bonds were accepted.

        An element at one of the file's own ports may lack the bond from
        outside: the model using this one as a component brings it.
        """
        at_ports = {bg.port_element(p.name) for p in bg.ports}
        for name, message in bg.problems_by_name():
            if name in self.refused or name in at_ports:
                continue
            owner = outermost(name)
            if owner in self.component_lines and name in bg.origins:
                message += f" (defined at {bg.origins[name]})"
            self.problem(self.element_lines.get(name, self.component_lines.get(owner)), message)

    def components(self, bg: BondGraph) -> None:
        """Read and add each component of ``components:``, collecting the problems of all of them."""
        self.component_lines: dict[str, int] = {}
        items = self.section("components", list)
        for index, item in enumerate(items):
            line = self.at(items, index) or self.lines.root
            if not isinstance(item, dict) or not isinstance(item.get("name"), str) or "model" not in item:
                self.problem(
                    line, f"component {index + 1}: expected {{name: motor, model: dc_motor}}, found {shown(item)}"
                )
                continue
            name = item["name"]
            label = f"component {shown(name)}"
            for key in item:
                if key not in _COMPONENT:
                    self.problem(self.at(item, key, line),
                                 f"{label}: unknown key {shown(key)}; expected one of {', '.join(sorted(_COMPONENT))}")
            overrides = item.get("parameters") or {}
            if not isinstance(overrides, dict):
                found = shown(overrides)
                where = self.at(item, "parameters", line)
                self.problem(where, f"{label}: parameters: expected a mapping, found {found}")
                continue
            fine = True
            for key, value in overrides.items():
                problem = value_problem(value, f"{label} parameter {shown(key)}")
                if problem:
                    self.problem(self.at(overrides, key, line), problem.text)
                    fine = False
            if not self.name_ok(name, "component", line) or not fine:
                continue
            model = self.component_model(label, item["model"], self.at(item, "model", line) or line)
            if model is None:
                self.missing.add(name)
                continue
            self.names.append(Definition("component", name, line))
            if self.attempt(line, partial(bg.add_component, name, model, parameters=overrides,
                                          source=item["model"], where=f"{self.where} line {line}")):
                self.component_lines[name] = line
                self.overrides.append((name, overrides, line))
            else:
                self.missing.add(name)

    def override_names(self, bg: BondGraph) -> None:
        """Every name an override expression uses is one the file defines (once all of them are read)."""
        for name, overrides, line in self.overrides:
            for key, unknown in unknown_override_names(bg, overrides).items():
                unknown = tuple(n for n in unknown if outermost(n) not in self.missing)  # reported already
                if not unknown:
                    continue
                listed = ", ".join(repr(n) for n in unknown)
                self.problem(
                    self.at(overrides, key, line),
                    f"component {shown(name)} parameter {shown(key)}: {shown(overrides[key])} names {listed}, "
                    f"which model {bg.name!r} does not define; expected its parameters, elements or inputs",
                )

    def component_model(self, label: str, text: object, line: int) -> BondGraph | None:
        """The graph a ``model:`` reference names, read once per load; None after reporting why not."""
        if not isinstance(text, str) or not text.strip():
            self.problem(line, f"{label}: model: expected a library name or a path, found {shown(text)}")
            return None
        found = resolve(text, self.where, self.loading)
        if isinstance(found, str):
            self.problem(line, f"{label}: {found}")
            return None
        cycle = self.loading.cycle(found)
        if cycle is not None:
            self.problem(line, f"{label}: the component uses itself: {cycle}; expected components that do not")
            return None
        use = Use(self.where, line, label.removeprefix("component "), found.shown)
        if self.loading.too_deep():
            raise _TooDeepError(self.loading, use)
        if found.key not in self.loading.cache and found.key not in self.loading.failed:
            try:
                model = _read(read_text(found.file), str(found.file), self.loading.inside(found, use))
            except _TooDeepError:
                raise  # the whole chain, once, from the top: not one prefix per level
            except ModelFileError as error:
                self.loading.failed[found.key] = error.problems
            else:
                model.source = found.shown
                model.note_file(found.file)
                self.loading.cache[found.key] = model.snapshot()
        if found.key in self.loading.failed:
            for text_ in self.loading.failed[found.key]:
                self.problem(line, f"{label} ({found.shown}): {text_}")
            return None
        return self.loading.cache[found.key]

    def ports(self, bg: BondGraph) -> None:
        items = self.section("ports", list)
        for index, item in enumerate(items):
            line = self.at(items, index) or self.lines.root
            if not (isinstance(item, dict) and isinstance(item.get("name"), str) and isinstance(item.get("at"), str)):
                self.problem(
                    line, f"port {index + 1}: expected {{name: shaft, at: J, domain: rotational}}, found {shown(item)}"
                )
                continue
            for key in item:
                if key not in _PORT:
                    allowed = ", ".join(sorted(_PORT))
                    label = f"port {shown(item['name'])}"
                    where = self.at(item, key, line)
                    self.problem(where, f"{label}: unknown key {shown(key)}; expected one of {allowed}")
            if outermost(item["at"]) in self.missing:
                continue
            self.attempt(line, partial(bg.expose, item["name"], item["at"], domain=item.get("domain"),
                                       power=item.get("power")))

    def define_element(
        self, bg: BondGraph, name: str, item: dict[Any, Any], params: dict[Any, Any], line: int
    ) -> None:
        """Record the names element ``name`` defines: its own, its input's, its local parameters'."""
        element = bg.element(name)
        if element.input is not None:  # first: a source named after its input clashes as that input
            where = self.at(item, "input", line) if "input" in item else line
            self.names.append(Definition("input", element.input, where or line, owner=name))
        self.names.append(Definition("element", name, line, value=element))
        for key, value in params.items():
            if isinstance(key, str):
                self.names.append(
                    Definition("local parameter", key, self.at(params, key, line) or line, owner=name, value=value)
                )

    def aux_states(self, bg: BondGraph) -> list[tuple[str, tuple[str, str], str, int | None]]:
        """The auxiliary states, checked; they are added once their names are known not to clash."""
        items = self.section("aux_states", list)
        found: list[tuple[str, tuple[str, str], str, int | None]] = []
        for index, item in enumerate(items):
            line = self.at(items, index)
            rate = item.get("rate") if isinstance(item, dict) else None
            pair = self.bond_pair(rate.get("bond")) if isinstance(rate, dict) else None
            name = item.get("name") if isinstance(item, dict) else None
            if pair is None or not isinstance(name, str) or not isinstance(rate, dict):
                self.problem(
                    line,
                    f"aux_states item {index + 1}: expected {{name: theta, rate: {{bond: [A, B], var: f}}}}, "
                    f"found {shown(item)}",
                )
                continue
            label = f"auxiliary state {shown(name)}"
            unknown = [(item, key, _AUX) for key in item if key not in _AUX]
            unknown += [(rate, key, _RATE) for key in rate if key not in _RATE]
            for container, key, allowed in unknown:
                where = "" if container is item else " rate"
                self.problem(
                    self.at(container, key, line),
                    f"{label}{where}: unknown key {shown(key)}; expected one of {', '.join(sorted(allowed))}",
                )
            notes = item.get("notes")
            if notes is not None and not isinstance(notes, str):
                self.problem(self.at(item, "notes", line), f"{label}: notes: expected text, found {shown(notes)}")
            if not self.name_ok(name, "auxiliary state", line) or unknown:
                continue
            var = rate.get("var", "f")
            if any(end in self.refused or end not in bg for end in pair):
                continue  # the bond itself was refused and reported
            self.names.append(Definition("auxiliary state", name, line or self.lines.root))
            found.append((name, pair, var, line))
        return found

    def outputs(self, bg: BondGraph) -> None:
        items = self.section("outputs", list)
        bad = [x for x in items if not isinstance(x, str) or len(x) > 2 * MAX_NAME_CHARS + 2]
        if bad:
            self.problem(self.at(self.data, "outputs"), f"outputs: expected names, found {shown(bad[0])}")
            return
        fine = True
        for index, text in enumerate(items):
            line = self.at(items, index) or self.lines.root
            self.names.append(Definition("output", text.strip(), line))
            if is_plain_name(text.strip()):
                continue  # a state, a bond variable, or a name the namespace refuses
            problem = output_problem(text)
            if problem:
                self.problem(line, problem)
                fine = False
                continue
            for name in expression_names(text):
                if name in bg.parameters or name in bg:
                    continue  # a component's parameter (motor.K) or element
                owner = owner_of(name)
                hidden = outermost(owner) in self.missing or owner in bg.ports_inside
                if owner and owner not in bg and owner not in self.missing and not hidden:
                    self.problem(
                        line,
                        f"output {text!r}: {name!r} names element {owner!r}, which the model does not have",
                    )
        if fine:
            self.attempt(self.at(self.data, "outputs"), partial(bg.set_outputs, items))

    def namespace(self, bg: BondGraph) -> set[str]:
        """Report every clash of names (see :mod:`bondgraph.io.namespace`); the clashing names."""
        names: set[str] = set()
        for line, name, text in clashes(self.names, bonds=len(bg.bonds)):
            self.problem(line, text)
            names.add(name)
        return names


def _top(where: str, allow_outside: bool) -> Loading:
    """The loading state of a top file (or text): its folder is the one components must stay in."""
    real = os.path.realpath(where) if where != "<text>" else where
    root = Path(where).parent if where != "<text>" else None
    return Loading(root, allow_outside=bool(allow_outside), stack=(real,), shown=(Path(where).name,))
