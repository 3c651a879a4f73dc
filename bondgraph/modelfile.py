"""Model files: YAML text <-> BondGraph (convention_version 1).

A model file is plain data. It is read defensively, because a model file may
come from anyone:

* Only plain YAML data is accepted: mappings, lists, text, numbers, booleans
  and null. Any tag that would build a Python object (``!!python/...``) or any
  other type (``!!binary``, ``!!set``, local ``!tags``) is refused before
  anything is built from it. Nothing in a file is ever executed.
* Aliases (``*name``) may repeat a scalar only; an alias of a list or mapping
  is refused, so a few lines cannot expand into billions of nodes.
* A file may hold at most :data:`MAX_FILE_BYTES` bytes (no more than that is
  ever read), :data:`MAX_NODES` YAML nodes, nesting :data:`MAX_DEPTH` deep,
  and no line or single scalar longer than :data:`MAX_TEXT_CHARS` characters;
  names are at most :data:`MAX_NAME_CHARS` characters.
* The document is built from the parser's event stream without recursion, so
  deep nesting is refused with a message instead of exhausting the stack. A
  quick scan of the raw text refuses deep ``[[[[...`` or ``{{{{...`` nesting
  before parsing starts.
* Every expression (a law, a modulus, a value or parameter given as text) is
  checked at load time by :func:`bondgraph.expr.expression_names`, the
  whitelisted parser; it is never evaluated.

All problems of a file are collected and raised once as a
:class:`~bondgraph.errors.ModelFileError` whose ``problems`` hold one message
each, and each message names the file, the line and the element or bond.

Numbers follow YAML, with one addition: a plain scalar in exponent notation
without a dot (``1e-6``, ``2E+3``) is a number, not text.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Callable, Mapping
from functools import partial
from pathlib import Path
from typing import Any, NoReturn

import yaml

from .errors import BondGraphError, ModelFileError
from .expr import expression_names
from .model import BondGraph

__all__ = [
    "CONVENTION_VERSION",
    "MAX_DEPTH",
    "MAX_FILE_BYTES",
    "MAX_NAME_CHARS",
    "MAX_NODES",
    "MAX_TEXT_CHARS",
    "dump",
    "load",
    "load_expected",
    "loads",
]

CONVENTION_VERSION = 1
MAX_FILE_BYTES = 2_000_000
MAX_NODES = 50_000
MAX_DEPTH = 40
MAX_TEXT_CHARS = 20_000
MAX_NAME_CHARS = 100

_MAX_LISTED = 50  # problems spelled out in one error message
_MAX_MESSAGE = 400  # characters of one problem message
_QUOTED = 60  # characters of a value quoted in a message

_TOP = {"name", "description", "convention_version", "parameters", "elements", "bonds",
        "aux_states", "outputs", "expected", "notes"}
_ELEMENT = {"name", "type", "value", "input", "law", "conductance_law", "modulus", "params", "notes"}
_EXPRESSION_FIELDS = ("value", "law", "conductance_law", "modulus")

_YAML = "tag:yaml.org,2002:"
_STR, _INT, _FLOAT, _BOOL, _NULL = (_YAML + t for t in ("str", "int", "float", "bool", "null"))
_SEQ, _MAP = _YAML + "seq", _YAML + "map"
_SCALAR_TAGS = {_STR, _INT, _FLOAT, _BOOL, _NULL}
_EXPONENT_FLOAT = re.compile(r"[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9][0-9_]*)[eE][-+]?[0-9]+\Z")
_NON_PRINTABLE = re.compile("[^\x09\x0a\x0d\x20-\x7e\x85\xa0-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")
_FLOW_MARK = re.compile(r"[\[\]{}\"'#]")
_CONSTRUCTOR = yaml.constructor.SafeConstructor()
_CONSTRUCT: dict[str, Callable[[yaml.ScalarNode], Any]] = {
    _INT: _CONSTRUCTOR.construct_yaml_int,
    _FLOAT: _CONSTRUCTOR.construct_yaml_float,
    _BOOL: _CONSTRUCTOR.construct_yaml_bool,
    _NULL: _CONSTRUCTOR.construct_yaml_null,
}
_PARSER: type = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # the C parser when it is installed
_IMPLICIT = {first: tuple(rows) for first, rows in yaml.resolver.Resolver.yaml_implicit_resolvers.items()}
_PLAIN_INT = re.compile(r"[-+]?(?:0|[1-9][0-9]*)\Z")
_PLAIN_FLOAT = re.compile(r"[-+]?(?:[0-9]+\.[0-9]*|\.[0-9]+|[0-9]+(?=[eE]))(?:[eE][-+]?[0-9]+)?\Z")


def _resolve(text: str) -> str:
    """The tag of a plain scalar, as YAML 1.1 resolves it (``1e-6`` is a float too)."""
    for tag, pattern in _IMPLICIT.get(text[:1], ()):
        if pattern.match(text):
            return tag if tag in _SCALAR_TAGS else _STR  # timestamps, '<<' and '=' stay text
    return _FLOAT if _EXPONENT_FLOAT.match(text) else _STR


def _short(value: object, limit: int = _QUOTED) -> str:
    """``repr(value)``, shortened for a message."""
    text = repr(value) if not isinstance(value, (list, dict)) or len(value) < 20 else (
        f"a {type(value).__name__} of {len(value)} items"
    )
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _clip(text: str) -> str:
    return text if len(text) <= _MAX_MESSAGE else text[: _MAX_MESSAGE - 3] + "..."


def _line_at(text: str, offset: int) -> int:
    """The 1-based line of character ``offset`` of ``text``."""
    return text.count("\n", 0, max(0, offset)) + 1


class _Lines:
    """Where each mapping entry and list item stood in the file."""

    def __init__(self) -> None:
        self.of: dict[int, Any] = {}
        self.root = 1

    def line(self, container: object, key: object, default: int | None = None) -> int | None:
        table = self.of.get(id(container))
        if isinstance(table, dict):
            try:
                return table.get(key, default)
            except TypeError:
                return default
        if isinstance(table, list) and isinstance(key, int) and 0 <= key < len(table):
            return table[key]
        return default


# -- reading YAML text into plain data ---------------------------------------------
class _Frame:
    """A list or mapping under construction."""

    __slots__ = ("anchor", "data", "key", "key_line", "line", "table", "waiting")

    def __init__(self, data: list[Any] | dict[Any, Any], line: int, anchor: str | None) -> None:
        self.data = data
        self.table: list[int] | dict[Any, int] = [] if isinstance(data, list) else {}
        self.line = line
        self.anchor = anchor
        self.key: Any = None
        self.key_line = line
        self.waiting = False  # a mapping key was read; its value comes next


class _Composer:
    """Builds plain data from YAML events with an explicit stack (no recursion)."""

    _COLLECTION = object()  # the anchors of lists and mappings

    def __init__(self, where: str, lines: _Lines) -> None:
        self.where = where
        self.lines = lines
        self.stack: list[_Frame] = []
        self.anchors: dict[str, Any] = {}
        self.nodes = 0
        self.documents = 0
        self.root: Any = None
        self.has_root = False

    def fail(self, line: int, text: str) -> ModelFileError:
        return ModelFileError(f"{self.where} line {line}: {text}", path=self.where, line=line)

    def run(self, events: Any) -> tuple[bool, Any]:
        for event in events:
            self.feed(event)
        return self.has_root, self.root

    def feed(self, event: yaml.Event) -> None:
        line = event.start_mark.line + 1 if event.start_mark is not None else 1
        kind = type(event)
        if kind is yaml.ScalarEvent:
            self.count(line)
            value = self.scalar(event, line)
            if event.anchor is not None:
                self.anchors[event.anchor] = value
            self.add(value, line, is_collection=False)
        elif kind is yaml.SequenceEndEvent or kind is yaml.MappingEndEvent:
            frame = self.stack.pop()
            self.lines.of[id(frame.data)] = frame.table
            if frame.anchor is not None:
                self.anchors[frame.anchor] = self._COLLECTION
            self.add(frame.data, frame.line, is_collection=True)
        elif kind is yaml.SequenceStartEvent or kind is yaml.MappingStartEvent:
            self.count(line)
            self.start(event, line)
        elif kind is yaml.AliasEvent:
            self.count(line)
            self.add(self.alias(event, line), line, is_collection=False)
        elif kind is yaml.DocumentStartEvent:
            self.documents += 1
            if self.documents > 1:
                raise self.fail(line, "expected a single YAML document; found a second one ('---')")

    def count(self, line: int) -> None:
        self.nodes += 1
        if self.nodes > MAX_NODES:
            raise self.fail(line, f"expected at most {MAX_NODES} YAML nodes; the file has more")

    def check_tag(self, tag: str | None, allowed: set[str], line: int) -> None:
        if tag is not None and tag != "!" and tag not in allowed:
            raise self.fail(
                line,
                f"YAML tag {_short(tag)} is not allowed; a model file holds plain data only "
                "(mappings, lists, text, numbers, booleans, null)",
            )

    def start(self, event: yaml.CollectionStartEvent, line: int) -> None:
        is_list = isinstance(event, yaml.SequenceStartEvent)
        self.check_tag(event.tag, {_SEQ} if is_list else {_MAP}, line)
        if len(self.stack) >= MAX_DEPTH:
            raise self.fail(
                line, f"expected lists and mappings nested at most {MAX_DEPTH} deep; found deeper"
            )
        self.stack.append(_Frame([] if is_list else {}, line, event.anchor))

    def scalar(self, event: yaml.ScalarEvent, line: int) -> Any:
        text: str = event.value
        if len(text) > MAX_TEXT_CHARS:
            raise self.fail(line, f"expected text of at most {MAX_TEXT_CHARS} characters, found {len(text)}")
        tag = event.tag
        if tag is None:
            if not event.implicit[0]:  # quoted
                return text
            tag = _resolve(text)
        elif tag == "!":
            return text
        elif tag not in _SCALAR_TAGS:
            self.check_tag(tag, _SCALAR_TAGS, line)
        if tag == _STR:
            return text
        if tag == _INT and len(text) < 300 and _PLAIN_INT.match(text):  # below 1e300: a float holds it
            return int(text)
        if tag == _FLOAT and _PLAIN_FLOAT.match(text):
            return float(text)
        return self.construct(tag, text, event, line)

    def too_large(self, line: int, text: str) -> NoReturn:
        raise self.fail(line, f"expected a number below 1.8e308, found a number of {len(text)} digits")

    def construct(self, tag: str, text: str, event: yaml.ScalarEvent, line: int) -> Any:
        """A scalar of one of the other YAML forms (``0x1f``, ``1_000``, ``.inf``, ``yes`` ...)."""
        if tag == _INT and len(text) > 400:
            self.too_large(line, text)
        node = yaml.ScalarNode(tag, text, event.start_mark, event.end_mark, event.style)
        try:
            value = _CONSTRUCT[tag](node)
        except (ArithmeticError, KeyError, TypeError, ValueError, yaml.YAMLError):
            article = "an" if tag == _INT else "a"
            raise self.fail(line, f"expected {article} {tag[len(_YAML):]}, found {_short(text)}") from None
        if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 2**1024:
            raise self.fail(line, f"expected a number below 1.8e308, found {_short(text)}")
        return value

    def alias(self, event: yaml.AliasEvent, line: int) -> Any:
        if event.anchor not in self.anchors:
            raise self.fail(line, f"alias *{_short(event.anchor)} refers to no anchor before it")
        value = self.anchors[event.anchor]
        if value is self._COLLECTION:
            raise self.fail(
                line,
                f"alias *{_short(event.anchor)} repeats a list or mapping; only scalars may be "
                "repeated by an alias (write the data out instead)",
            )
        return value

    def add(self, value: Any, line: int, is_collection: bool) -> None:
        if not self.stack:
            self.root, self.has_root = value, True
            self.lines.root = line
            return
        frame = self.stack[-1]
        if isinstance(frame.data, list):
            frame.data.append(value)
            frame.table.append(line)  # type: ignore[union-attr]
            return
        if not frame.waiting:
            if is_collection:
                raise self.fail(
                    line, "expected a plain key (text or a number); found a list or mapping as a key"
                )
            if value in frame.data:
                raise self.fail(line, f"key {_short(value)} is given twice in the same mapping")
            frame.key, frame.key_line, frame.waiting = value, line, True
            return
        frame.data[frame.key] = value
        frame.table[frame.key] = frame.key_line
        frame.waiting = False


def _check_text(text: str, where: str) -> None:
    """Refuse, before parsing, oversized text, characters YAML forbids, deep flow nesting, long lines."""
    if len(text) > MAX_FILE_BYTES:
        raise ModelFileError(
            f"{where} line 1: expected at most {MAX_FILE_BYTES} characters, found {len(text)}",
            path=where,
            line=1,
        )
    bad = _NON_PRINTABLE.search(text)
    if bad is not None:
        line = _line_at(text, bad.start())
        raise ModelFileError(
            f"{where} line {line}: expected printable text, found the character U+{ord(bad.group()):04X}",
            path=where,
            line=line,
        )
    deep = _too_deep(text)
    if deep is not None:
        line = _line_at(text, deep)
        raise ModelFileError(
            f"{where} line {line}: expected brackets nested at most {MAX_DEPTH} deep; found deeper",
            path=where,
            line=line,
        )
    lengths = [len(row) for row in text.splitlines()] or [0]
    if max(lengths) > MAX_TEXT_CHARS:
        line = next(i for i, size in enumerate(lengths, 1) if size > MAX_TEXT_CHARS)
        raise ModelFileError(
            f"{where} line {line}: expected lines of at most {MAX_TEXT_CHARS} characters, found a longer one",
            path=where,
            line=line,
        )


def _too_deep(text: str) -> int | None:
    """Where ``[`` / ``{`` nesting first exceeds MAX_DEPTH, skipping quoted text and comments.

    A quick look at the raw text, not a parser: it visits only brackets,
    quotes and ``#``. Nesting it cannot see is still counted exactly when
    the document is built.
    """
    if text.count("[") + text.count("{") <= MAX_DEPTH:
        return None
    depth, position, size = 0, 0, len(text)
    for match in _FLOW_MARK.finditer(text):
        i = match.start()
        if i < position:  # inside a quoted scalar or a comment
            continue
        char, before = match.group(), text[i - 1] if i else "\n"
        if char == "]" or char == "}":
            depth = max(0, depth - 1)
        elif char == "[" or char == "{":
            depth += 1
            if depth > MAX_DEPTH:
                return i
        elif char == "#" and before in " \t\n":
            end = text.find("\n", i)
            position = size if end < 0 else end
        elif char in "\"'" and before in " \t\n[{,:?-":
            position = _quote_end(text, i)
    return None


def _quote_end(text: str, start: int) -> int:
    """The position after the quoted scalar that opens at ``start`` (the end if it never closes)."""
    quote, j = text[start], start + 1
    while True:
        j = text.find(quote, j)
        if j < 0:
            return len(text)
        if quote == "'":
            if text.startswith("''", j):
                j += 2
                continue
            return j + 1
        k = j - 1
        while k > start and text[k] == "\\":
            k -= 1
        if (j - 1 - k) % 2 == 0:  # an even number of backslashes: the quote is not escaped
            return j + 1
        j += 1


def _yaml_error(error: yaml.YAMLError, text: str, where: str) -> ModelFileError:
    mark = getattr(error, "problem_mark", None) or getattr(error, "context_mark", None)
    if mark is not None:
        line = mark.line + 1
    elif isinstance(getattr(error, "position", None), int):
        line = _line_at(text, error.position)
    else:
        line = 1
    problem = getattr(error, "problem", None) or getattr(error, "reason", None) or str(error).splitlines()[0]
    text = f"{where} line {line}: not valid YAML ({_clip(str(problem))})"
    return ModelFileError(text, path=where, line=line)


def _document(text: object, where: str, lines: _Lines) -> dict[str, Any]:
    """Parse ``text`` into the top-level mapping of a model file."""
    if isinstance(text, (bytes, bytearray)):
        if len(text) > MAX_FILE_BYTES:
            raise ModelFileError(
                f"{where} line 1: expected at most {MAX_FILE_BYTES} bytes, found {len(text)}", path=where, line=1
            )
        text = _decode(bytes(text), where)
    if not isinstance(text, str):
        raise ModelFileError(f"{where}: expected the model as text, found {type(text).__name__}", path=where)
    _check_text(text, where)
    composer = _Composer(where, lines)
    try:
        found, data = composer.run(yaml.parse(text, Loader=_PARSER))
    except yaml.YAMLError as error:
        raise _yaml_error(error, text, where) from None
    except RecursionError:  # not expected: the composer does not recurse
        raise ModelFileError(f"{where} line 1: YAML nested too deeply", path=where, line=1) from None
    if not found:
        raise ModelFileError(
            f"{where} line 1: the file is empty; expected a mapping with 'elements' and 'bonds'",
            path=where,
            line=1,
        )
    if not isinstance(data, dict):
        found_text = "null" if data is None else f"{type(data).__name__} {_short(data)}"
        raise ModelFileError(
            f"{where} line {lines.root}: expected a mapping with 'elements' and 'bonds', found {found_text}",
            path=where,
            line=lines.root,
        )
    return data


def _decode(data: bytes, where: str) -> str:
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        line = data.count(b"\n", 0, error.start) + 1
        raise ModelFileError(
            f"{where} line {line}: expected UTF-8 text, "
            f"found byte 0x{data[error.start]:02x} ({error.reason})",
            path=where,
            line=line,
        ) from None


def _read_text(path: str | os.PathLike[str]) -> str:
    """The file's text; never reads more than MAX_FILE_BYTES + 1 bytes."""
    where = str(path)
    target = Path(path)
    try:
        if target.is_dir():
            raise ModelFileError(f"{where}: expected a model file, found a directory", path=where)
        with target.open("rb") as stream:
            data = stream.read(MAX_FILE_BYTES + 1)
    except OSError as error:
        raise ModelFileError(f"{where}: cannot read the file ({error.strerror})", path=where) from None
    if len(data) > MAX_FILE_BYTES:
        raise ModelFileError(
            f"{where} line 1: expected a model file of at most {MAX_FILE_BYTES} bytes, found more",
            path=where,
            line=1,
        )
    return _decode(data, where)


# -- the public functions ------------------------------------------------------------
def load(path: str | os.PathLike[str]) -> BondGraph:
    """Read a bond graph from a YAML model file.

    Parameters
    ----------
    path : str or path-like
        The model file (UTF-8 YAML, at most :data:`MAX_FILE_BYTES` bytes).

    Returns
    -------
    BondGraph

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
    return loads(_read_text(path), path=str(path))


def load_expected(path: str | os.PathLike[str]) -> Mapping[str, Any] | None:
    """The ``expected`` block of a model file, or None when it has none.

    The file is read with the same limits as :func:`load`, but the model
    itself is not checked.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from bondgraph.modelfile import load_expected
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "m.yaml"
    >>> _ = target.write_text("elements: []\\nbonds: []\\nexpected: {order: 2}\\n")
    >>> load_expected(target)
    {'order': 2}
    """
    where = str(path)
    document = _document(_read_text(path), where, _Lines())
    expected = document.get("expected")
    return expected if isinstance(expected, Mapping) else None


def loads(text: str, path: str | None = None) -> BondGraph:
    """Read a bond graph from YAML text (see :func:`load`).

    Parameters
    ----------
    text : str
        The model file's text (bytes are decoded as UTF-8).
    path : str, optional
        The file the text came from, named in messages (``<text>`` if not given).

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
    lines = _Lines()
    data = _document(text, where, lines)
    return _Builder(data, lines, where).build()


# -- from plain data to a BondGraph --------------------------------------------------
class _Builder:
    """Turns the top-level mapping into a BondGraph, collecting every problem."""

    def __init__(self, data: dict[Any, Any], lines: _Lines, where: str) -> None:
        self.data = data
        self.lines = lines
        self.where = where
        self.problems: list[tuple[int, str]] = []
        self.element_lines: dict[str, int] = {}
        self.refused: set[str] = set()  # elements not added, or with a bond not added
        self.missing: set[str] = set()  # elements refused, their problems already reported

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
        self.elements(bg)
        self.bonds(bg)
        self.structure(bg)
        self.aux_states(bg)
        self.outputs(bg)
        if self.problems:
            self.raise_problems()
        return bg

    def raise_problems(self) -> None:
        ordered = sorted(self.problems, key=lambda p: p[0])
        texts = [_clip(f"{self.where} line {line}: {text}") for line, text in ordered]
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
                self.problem(self.at(data, key), f"unknown key {_short(key)}; expected one of {expected}")
        version = data.get("convention_version", CONVENTION_VERSION)
        if isinstance(version, bool) or version != CONVENTION_VERSION:
            self.problem(
                self.at(data, "convention_version"),
                f"convention_version: expected {CONVENTION_VERSION}, found {_short(version)}",
            )
        name = data.get("name", Path(self.where).stem if self.where != "<text>" else "model")
        description = data.get("description", "")
        for key, item in (("name", name), ("description", description), ("notes", data.get("notes", ""))):
            if not isinstance(item, str) and item is not None:
                self.problem(self.at(data, key), f"{key}: expected text, found {_short(item)}")
        return BondGraph(
            name if isinstance(name, str) else "model",
            description=description if isinstance(description, str) else "",
        )

    def section(self, key: str, kind: type, required: bool = False) -> Any:
        if key not in self.data:
            if required:
                self.problem(self.lines.root, f"expected a list {key!r} at the top level; the file has none")
            return kind()
        value = self.data[key]
        if value is None:
            return kind()
        if not isinstance(value, kind):
            self.problem(self.at(self.data, key), f"{key}: expected a {kind.__name__}, found {_short(value)}")
            return kind()
        return value

    def expression(self, text: object, where: str, line: int | None) -> bool:
        """Check an expression given as text; True if it is acceptable (or not text)."""
        if not isinstance(text, str):
            return True
        try:
            expression_names(text, where=where)
        except ModelFileError as error:
            self.problem(line, error.message)
            return False
        return True

    def parameters(self, bg: BondGraph) -> None:
        params = self.section("parameters", dict)
        for key, value in params.items():
            line = self.at(params, key)
            if not self.name_ok(key, "parameter", line):
                continue
            if self.expression(value, f"parameter {key!r}", line):
                self.attempt(line, partial(bg.set_parameter, key, value))

    def name_ok(self, name: object, what: str, line: int | None) -> bool:
        """Names must be short text; the graph checks the rest."""
        if not isinstance(name, str):
            hint = " (YAML reads a bare on, off, yes, no, true, false or null as such: quote it)"
            self.problem(
                line,
                f"{what} name {_short(name)}: expected text (a letter, then letters, digits or '_')"
                + (hint if isinstance(name, bool) or name is None else ""),
            )
            return False
        if len(name) > MAX_NAME_CHARS:
            self.problem(
                line,
                f"{what} name {_short(name)}: expected at most {MAX_NAME_CHARS} characters, "
                f"found {len(name)}",
            )
            return False
        return True

    def elements(self, bg: BondGraph) -> None:
        items = self.section("elements", list, required=True)
        for index, item in enumerate(items):
            line = self.at(items, index)
            if not isinstance(item, dict):
                self.problem(
                    line, f"element {index + 1}: expected a mapping with name and type, found {_short(item)}"
                )
                continue
            self.element(bg, item, index, line)

    def element(self, bg: BondGraph, item: dict[Any, Any], index: int, line: int | None) -> None:
        name = item.get("name")
        label = f"element {_short(name) if 'name' in item else index + 1}"
        for key in item:
            if key not in _ELEMENT:
                self.problem(
                    self.at(item, key, line),
                    f"{label}: unknown key {_short(key)}; expected one of {', '.join(sorted(_ELEMENT))}",
                )
        if "name" not in item or "type" not in item:
            self.problem(line, f"{label}: expected both 'name' and 'type'")
            return
        if not self.name_ok(name, "element", line) or not isinstance(name, str):
            if isinstance(name, str) and name not in bg:
                self.missing.add(name)
            return
        params = item.get("params") or {}
        if not isinstance(params, dict):
            self.problem(
                self.at(item, "params", line), f"{label}: params: expected a mapping, found {_short(params)}"
            )
            params = {}
        fine = True
        for key, value in params.items():
            where = f"{label} parameter {_short(key)}"
            fine = self.name_ok(key, f"{label} parameter", self.at(params, key, line)) and fine
            fine = self.expression(value, where, self.at(params, key, line)) and fine
        for key in _EXPRESSION_FIELDS:
            where = f"{label} {key}"
            fine = self.expression(item.get(key), where, self.at(item, key, line)) and fine
        fields = {k: item.get(k) for k in ("value", "input", "law", "conductance_law", "modulus")}
        added = self.attempt(line, partial(bg.add, name, item["type"], params=params, **fields))
        if added:
            self.element_lines[name] = line or self.lines.root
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
                    line, f"bond {index + 1}: expected [from, to] or {{from: A, to: B}}, found {_short(item)}"
                )
                continue
            if any(end in self.missing for end in pair):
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
        """Port counts of the elements whose own entry and bonds were accepted."""
        for message in bg.problems():
            name = message.split("'")[1] if "'" in message else ""
            if name not in self.refused:
                self.problem(self.element_lines.get(name), message)

    def aux_states(self, bg: BondGraph) -> None:
        items = self.section("aux_states", list)
        for index, item in enumerate(items):
            line = self.at(items, index)
            rate = item.get("rate") if isinstance(item, dict) else None
            pair = self.bond_pair(rate.get("bond")) if isinstance(rate, dict) else None
            name = item.get("name") if isinstance(item, dict) else None
            if pair is None or not isinstance(name, str) or not isinstance(rate, dict):
                self.problem(
                    line,
                    f"aux_states item {index + 1}: expected {{name: theta, rate: {{bond: [A, B], var: f}}}}, "
                    f"found {_short(item)}",
                )
                continue
            if not self.name_ok(name, "auxiliary state", line):
                continue
            var = rate.get("var", "f")
            if any(end in self.refused or end not in bg for end in pair):
                continue  # the bond itself was refused and reported
            self.attempt(line, partial(bg.add_aux_state, name, pair, var))

    def outputs(self, bg: BondGraph) -> None:
        items = self.section("outputs", list)
        bad = [x for x in items if not isinstance(x, str) or len(x) > 2 * MAX_NAME_CHARS + 2]
        if bad:
            self.problem(self.at(self.data, "outputs"), f"outputs: expected names, found {_short(bad[0])}")
            return
        bg.set_outputs(items)


# -- writing ---------------------------------------------------------------------------
def dump(bg: BondGraph) -> str:
    """Write ``bg`` as YAML model-file text; :func:`loads` reads it back.

    Numbers are written so that any YAML reader reads them as numbers
    (``1.0e-06``, never ``1e-06``).

    Examples
    --------
    >>> from bondgraph import BondGraph, dump, loads
    >>> bg = BondGraph("lc").add("L", "I", value=1e-6).add("J", "0").add("C", "C", value=2.0)
    >>> _ = bg.connect("J", "L"); _ = bg.connect("J", "C")
    >>> print(dump(bg), end="")
    name: "lc"
    convention_version: 1
    elements:
      - {name: L, type: "I", value: 1.0e-06}
      - {name: J, type: "0"}
      - {name: C, type: "C", value: 2.0}
    bonds:
      - [J, L]
      - [J, C]
    >>> dump(loads(dump(bg))) == dump(bg)
    True
    """
    lines = [f"name: {_quote(bg.name)}"]
    if bg.description:
        lines.append(f"description: {_quote(bg.description)}")
    lines.append(f"convention_version: {CONVENTION_VERSION}")
    if bg.parameters:
        lines.append("parameters: {" + ", ".join(f"{_name(k)}: {_quote(v)}" for k, v in bg.parameters.items()) + "}")
    lines.append("elements:")
    for element in bg.elements:
        fields = [f"name: {_name(element.name)}", f"type: {_quote(element.kind)}"]
        for key in ("value", "input", "law", "conductance_law", "modulus"):
            item = getattr(element, key)
            if item is not None:
                fields.append(f"{key}: {_quote(item)}")
        if element.params:
            params = ", ".join(f"{_name(k)}: {_quote(v)}" for k, v in element.params.items())
            fields.append("params: {" + params + "}")
        lines.append("  - {" + ", ".join(fields) + "}")
    lines.append("bonds:")
    lines.extend(f"  - [{_name(b.tail)}, {_name(b.head)}]" for b in bg.bonds)
    if bg.aux_states:
        lines.append("aux_states:")
        for aux in bg.aux_states:
            tail, head = (_name(end) for end in aux.bond)
            lines.append(f"  - {{name: {_name(aux.name)}, rate: {{bond: [{tail}, {head}], var: {aux.var}}}}}")
    if bg.outputs:
        lines.append("outputs: [" + ", ".join(_quote(o) for o in bg.outputs) + "]")
    return "\n".join(lines) + "\n"


def _name(name: str) -> str:
    """A name as written in a file: bare, unless YAML would read it as something else (``on``, ``null``)."""
    return name if _resolve(name) == _STR else _quote(name)


def _quote(value: object) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return repr(value)
    if isinstance(value, float):
        return _float_text(value)
    return yaml.safe_dump(str(value), default_style='"', width=10_000).strip()


def _float_text(value: float) -> str:
    """A float as YAML 1.1 readers read it back: always a '.', a signed exponent."""
    if math.isnan(value):
        return ".nan"
    if math.isinf(value):
        return ".inf" if value > 0 else "-.inf"
    text = repr(value)
    mantissa, e, exponent = text.partition("e")
    if "." not in mantissa:
        mantissa += ".0"
    if e and exponent[0] not in "+-":
        exponent = "+" + exponent
    return mantissa + (f"e{exponent}" if e else "")
