"""The hardened YAML reader of model files: plain data only, within limits, with line numbers.

A model file may come from anyone, so it is read defensively:

* Only plain YAML data is accepted: mappings, lists, text, numbers, booleans
  and null. Any tag that would build a Python object (``!!python/...``) or any
  other type (``!!binary``, ``!!set``, local ``!tags``) is refused before
  anything is built from it. Nothing in a file is ever executed.
* Aliases (``*name``) may repeat a scalar only; an alias of a list or mapping
  is refused, so a few lines cannot expand into billions of nodes.
* A file must be a regular file (never a pipe or a device) of at most
  :data:`MAX_FILE_BYTES` bytes (no more than that is
  ever read), :data:`MAX_NODES` YAML nodes, nesting :data:`MAX_DEPTH` deep,
  and no line or single scalar longer than :data:`MAX_TEXT_CHARS` characters;
  names are at most :data:`~bondgraph.checks.MAX_NAME_CHARS` characters.
* The document is built from the parser's event stream without recursion, so
  deep nesting is refused with a message instead of exhausting the stack. A
  quick scan of the raw text refuses deep ``[[[[...`` or ``{{{{...`` nesting
  before parsing starts.

Every refusal is a :class:`~bondgraph.errors.ModelFileError` naming the file
and the line. :class:`Lines` keeps the line of every mapping entry and list
item, so that later checks (:mod:`bondgraph.io.schema`) can name lines too.

Numbers follow YAML, with one addition: a plain scalar in exponent notation
without a dot (``1e-6``, ``2E+3``) is a number, not text.

Examples
--------
>>> lines = Lines()
>>> data = parse_document("a: 1e-6\\nb: [x, on]\\n", "m.yaml", lines)
>>> data, lines.line(data, "b"), lines.line(data["b"], 0)
({'a': 1e-06, 'b': ['x', True]}, 2, 2)
>>> parse_document("a: !!python/object:os.system x", "m.yaml", Lines())
Traceback (most recent call last):
...
bondgraph.errors.ModelFileError: m.yaml line 1: YAML tag 'tag:yaml.org,2002:python/object:os.system' is not allowed; ...
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable
from typing import Any, NoReturn

import yaml

from ..checks import MESSAGE_CHARS, shorten, shown
from ..errors import ModelFileError
from .reading import decode_utf8, read_limited

__all__ = [
    "MAX_DEPTH",
    "MAX_FILE_BYTES",
    "MAX_NODES",
    "MAX_TEXT_CHARS",
    "Lines",
    "parse_document",
    "read_text",
    "reads_as_text",
]

MAX_FILE_BYTES = 2_000_000
MAX_NODES = 50_000
MAX_DEPTH = 40
MAX_TEXT_CHARS = 20_000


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


def reads_as_text(plain: str) -> bool:
    """True when ``plain``, written without quotes, reads back as this same text.

    Examples
    --------
    >>> reads_as_text("R1"), reads_as_text("on"), reads_as_text("1e-6"), reads_as_text("null")
    (True, False, False, False)
    """
    return _resolve(plain) == _STR


def _line_at(text: str, offset: int) -> int:
    """The 1-based line of character ``offset`` of ``text``."""
    return text.count("\n", 0, max(0, offset)) + 1


class Lines:
    """Where each mapping entry and list item stood in the file.

    Attributes
    ----------
    of : dict
        ``id(container)`` -> the line of each key (a mapping) or item (a list).
    root : int
        The line of the top-level node.
    """

    def __init__(self) -> None:
        self.of: dict[int, Any] = {}
        self.root = 1

    def line(self, container: object, key: object, default: int | None = None) -> int | None:
        """The line of ``container[key]`` (a mapping key or a list index), else ``default``."""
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

    def __init__(self, where: str, lines: Lines) -> None:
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
                f"YAML tag {shown(tag)} is not allowed; a model file holds plain data only "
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
            raise self.fail(line, f"expected {article} {tag[len(_YAML):]}, found {shown(text)}") from None
        if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 2**1024:
            raise self.fail(line, f"expected a number below 1.8e308, found {shown(text)}")
        return value

    def alias(self, event: yaml.AliasEvent, line: int) -> Any:
        if event.anchor not in self.anchors:
            raise self.fail(line, f"alias *{shown(event.anchor)} refers to no anchor before it")
        value = self.anchors[event.anchor]
        if value is self._COLLECTION:
            raise self.fail(
                line,
                f"alias *{shown(event.anchor)} repeats a list or mapping; only scalars may be "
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
                raise self.fail(line, f"key {shown(value)} is given twice in the same mapping")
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
    text = f"{where} line {line}: not valid YAML ({shorten(str(problem), MESSAGE_CHARS, keep_end=True)})"
    return ModelFileError(text, path=where, line=line)


def parse_document(text: object, where: str, lines: Lines) -> dict[str, Any]:
    """Parse ``text`` into the top-level mapping of a model file.

    ``text`` may be bytes (decoded as UTF-8); ``where`` names the file in
    messages; ``lines`` is filled with the line of every key and item.
    Raises :class:`~bondgraph.errors.ModelFileError` for anything beyond
    plain data within the limits, or a document that is not a mapping.
    """
    if isinstance(text, (bytes, bytearray)):
        if len(text) > MAX_FILE_BYTES:
            raise ModelFileError(
                f"{where} line 1: expected at most {MAX_FILE_BYTES} bytes, found {len(text)}", path=where, line=1
            )
        text = decode_utf8(bytes(text), where)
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
        found_text = "null" if data is None else f"{type(data).__name__} {shown(data)}"
        raise ModelFileError(
            f"{where} line {lines.root}: expected a mapping with 'elements' and 'bonds', found {found_text}",
            path=where,
            line=lines.root,
        )
    return data


def read_text(path: str | os.PathLike[str]) -> str:
    """The file's text; never reads more than MAX_FILE_BYTES + 1 bytes (see :func:`~.reading.read_limited`)."""
    return decode_utf8(read_limited(path, MAX_FILE_BYTES, "model file"), str(path))
