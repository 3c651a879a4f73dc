r"""A model's text in generated code: one escaper for each lexer the exports write.

Names, descriptions, units and output expressions reach the generated files
only through these functions, and only inside a literal or a comment; a name
that becomes an identifier goes through :mod:`bondgraph.export.names`
instead. Each function returns text that the target's lexer reads back as
exactly the given text (or, for a comment, as one harmless comment):

=====================  ===================================================================
``c_string``           a C99 string literal holding the UTF-8 bytes of the text
``c_comment``          the text for the inside of a C comment: printable ASCII only
``python_string``      a Python string literal (``repr``)
``xml_attribute``      the text itself, checked to be XML 1.0 (ElementTree escapes it)
``modelica_string``    a Modelica string literal
=====================  ===================================================================

Examples
--------
>>> print(c_string('say "hi" ??/ \\ é'))
"say \"hi\" \?\?/ \\ \303\251"
>>> print(c_comment("a */ b *\\\n/ ??/ é"))
a *U+002F b *U+005CU+000A/ ?U+003F/ U+00E9
>>> print(modelica_string('a "b" \\ c\nd'))
"a \"b\" \\ c\nd"
"""

from __future__ import annotations

import re

from ..errors import ModelError

__all__ = ["c_comment", "c_include_problem", "c_string", "fill", "modelica_string", "python_string", "xml_attribute"]

# XML 1.0's Char production, complemented: what no XML 1.0 document can hold, escaped or not.
_NOT_XML = re.compile("[^\t\n\r\x20-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")
_MODELICA_ESCAPES = {'"': '\\"', "\\": "\\\\", "\n": "\\n", "\r": "\\r", "\t": "\\t", "\a": "\\a", "\b": "\\b",
                     "\f": "\\f", "\v": "\\v"}
# What a Modelica string cannot hold even escaped (no numeric escape exists): the other C0 and C1
# controls, DEL, lone surrogates (not UTF-8) and U+FFFE / U+FFFF.
_NOT_MODELICA = re.compile("[\x00-\x06\x0e-\x1f\x7f-\x9f\ud800-\udfff\ufffe\uffff]")
_PLACEHOLDER = re.compile(r"@([A-Z_]+)@")
_C_ESCAPES = {ord('"'): '\\"', ord("\\"): "\\\\", ord("?"): "\\?"}  # "\?": no trigraph can form


def c_string(text: str) -> str:
    r"""A C99 string literal of the UTF-8 bytes of ``text``.

    Printable ASCII stays as it is, except ``"``, ``\`` and ``?`` (escaped, so
    that no trigraph such as ``??/`` can form); every other byte is a
    three-digit octal escape, which never runs on into the next character.
    Any text of a valid model fits; a lone surrogate has no UTF-8 and is a
    ModelError.

    >>> print(c_string("R1\n\\"))
    "R1\012\\"
    """
    try:
        octets = text.encode("utf-8")
    except UnicodeEncodeError as error:
        raise ModelError(f"cannot write {text[:60]!r} as a C string: it holds a lone surrogate "
                         f"(U+{ord(text[error.start]):04X})") from None
    return '"' + "".join(_C_ESCAPES.get(b, chr(b)) if 0x20 <= b < 0x7F else f"\\{b:03o}" for b in octets) + '"'


def c_comment(text: str) -> str:
    r"""``text`` for the inside of a C comment, as readable as it can stay.

    The result holds printable ASCII only: a backslash, every character
    outside printable ASCII (line breaks, tabs, é) and the ``/`` of ``*/``,
    the ``*`` of ``/*`` and the second ``?`` of ``??`` are written
    ``U+XXXX``; nor does it begin or end with ``*``, ``/`` or ``?``. So it
    neither ends the comment, nor splices lines (backslash-newline), nor
    forms a trigraph, wherever it stands in one.

    >>> print(c_comment("x/*y*/ ?"))
    x/U+002Ay*U+002F U+003F
    """
    out: list[str] = []
    for i, char in enumerate(text):
        previous = out[-1][-1] if out else ""
        edge = i == 0 or i == len(text) - 1
        unsafe = (
            not " " <= char <= "~" or char == "\\"
            or (char == "/" and previous == "*") or (char == "*" and previous == "/")
            or (char == "?" and previous == "?") or (edge and char in "*/?")
        )
        out.append(f"U+{ord(char):04X}" if unsafe else char)
    return "".join(out)


def c_include_problem(name: str) -> str | None:
    r"""What in the file name ``name`` cannot stand in ``#include "name"``; None when nothing.

    C99 (6.4.7) reads a q-char-sequence up to the first ``"`` or new-line and
    leaves ``'``, ``\``, ``//`` and ``/*`` in it undefined; a trigraph
    (``??/``) would be replaced before the directive is read; and a control
    character or a lone surrogate is no character a source file can hold.

    >>> c_include_problem("motor.h") is None, c_include_problem('a"b.h'), c_include_problem("a??/b.h")
    (True, '\'"\'', "'??' (a trigraph)")
    """
    for bad in ('"', "'", "\\", "//", "/*", "??"):
        if bad in name:
            return repr(bad) + (" (a trigraph)" if bad == "??" else "")
    odd = re.search("[\x00-\x1f\x7f-\x9f\ud800-\udfff]", name)
    if odd:
        return f"the control character U+{ord(odd.group()):04X}"
    return None


def python_string(text: str) -> str:
    r"""A Python string literal of ``text``: its ``repr``, which Python reads back as ``text``.

    Model text is written only this way: never inside a docstring or a comment.

    >>> print(python_string("it's \u2028"))
    "it's \u2028"
    """
    return repr(text)


def xml_attribute(text: str, what: str) -> str:
    """``text`` for an XML attribute of ``what``, once checked to be XML 1.0 text.

    ElementTree escapes ``&``, ``<``, ``"``, tabs and line breaks; a
    character that XML 1.0 cannot hold at all (NUL, most C0 controls, a lone
    surrogate, U+FFFE, U+FFFF) is a ModelError: the model's checks refuse
    them before an export starts.

    >>> xml_attribute("R & L <1>", "modelName")
    'R & L <1>'
    """
    bad = _NOT_XML.search(text)
    if bad:
        raise ModelError(f"cannot write {what} {text[:60]!r} in XML: XML 1.0 cannot hold the character "
                         f"U+{ord(bad.group()):04X}")
    return text


def modelica_string(text: str) -> str:
    r"""A Modelica string literal of ``text``.

    Modelica's S-CHAR is any Unicode character but ``"`` and ``\``; these and
    the characters with an S-ESCAPE (``\n``, ``\r``, ``\t``, ``\a``, ``\b``,
    ``\f``, ``\v``) are escaped. Modelica has no numeric escape, so the other
    control characters, a lone surrogate or U+FFFE cannot be written: a
    ModelError (the model's checks refuse them before an export starts).

    >>> print(modelica_string("tab\there"))
    "tab\there"
    """
    bad = _NOT_MODELICA.search(text)
    if bad:
        raise ModelError(f"cannot write {text[:60]!r} as a Modelica string: it holds the character "
                         f"U+{ord(bad.group()):04X}, which a Modelica string cannot hold")
    return '"' + "".join(_MODELICA_ESCAPES.get(c, c) for c in text) + '"'


def fill(template: str, values: dict[str, str]) -> str:
    """``template`` with each ``@KEY@`` replaced by ``values[KEY]``, in one pass.

    A value is never read again, so a model's text holding ``@P@`` stays as
    it is; a placeholder without a value is a KeyError (a bug of the template).

    >>> fill("@A@ and @B@", {"A": "@B@", "B": "b"})
    '@B@ and b'
    """
    return _PLACEHOLDER.sub(lambda found: values[found.group(1)], template)
