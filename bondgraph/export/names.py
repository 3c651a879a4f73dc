"""Names of the engine (``I2.p``, ``motor.La.p``) spelt as identifiers of a target language.

Every character that an identifier cannot hold becomes ``_``, a leading digit
gets a ``_`` before it, a keyword of the target gets a ``_`` after it, and a
name that would then meet another one gets ``_2``, ``_3``, ...: the same
names always give the same identifiers, and the originals are kept beside
them (in comments, name tables and the FMU's model description).

Examples
--------
>>> identifiers(["I2.p", "I2_p", "motor.La.p", "int", "2x"], C_KEYWORDS)
{'I2.p': 'I2_p', 'I2_p': 'I2_p_2', 'motor.La.p': 'motor_La_p', 'int': 'int_', '2x': '_2x'}
"""

from __future__ import annotations

import hashlib
import keyword
import re
from collections.abc import Iterable, Mapping

from ..functions import called_names

__all__ = ["C_KEYWORDS", "MAX_MODEL_IDENTIFIER", "MODELICA_KEYWORDS", "PYTHON_KEYWORDS", "identifier",
           "identifiers", "model_identifier"]


def _words(text: str) -> frozenset[str]:
    return frozenset(text.split())


#: C99 keywords, names of the C library and of the generated code that a name must not take: the
#: functions the table spells (:attr:`bondgraph.functions.Function.c`), those the printer writes
#: for powers (``pow``, ``cbrt``) and those the templates of the generated code call.
C_KEYWORDS = _words("""
auto break case char const continue default do double else enum extern float for goto if inline int long
register restrict return short signed sizeof static struct switch typedef union unsigned void volatile while
_Bool _Complex _Imaginary asm bool true false NULL main
log10 cbrt pow floor ceil isfinite isnan INFINITY NAN abs t x u p z y
""") | called_names(lambda function: function.c)

#: Modelica keywords and the names of the built-in functions the equations use (those the table
#: spells, :attr:`bondgraph.functions.Function.modelica`, and a few more).
MODELICA_KEYWORDS = _words("""
algorithm and annotation assert block break class connect connector constant constrainedby der discrete each
else elseif elsewhen encapsulated end enumeration equation expandable extends external false final flow for
function if import impure in initial inner input loop model not operator or outer output package parameter
partial protected public pure record redeclare replaceable return stream then true type when while within time
Real Integer Boolean String log10 noEvent smooth pre
""") | called_names(lambda function: function.modelica)

#: Python keywords and the names of the generated module.
PYTHON_KEYWORDS = frozenset([*keyword.kwlist, "numpy", "math", "functools", "t", "x", "u", "p", "z"])

_NOT_IDENTIFIER = re.compile(r"[^0-9A-Za-z_]")


def identifier(name: str, keywords: Iterable[str] = C_KEYWORDS) -> str:
    """``name`` as an identifier (ASCII letters, digits and ``_``), not a keyword of ``keywords``.

    >>> identifier("motor.La.p"), identifier("for", PYTHON_KEYWORDS), identifier("K1.q - K2.q")
    ('motor_La_p', 'for_', 'K1_q___K2_q')
    """
    text = _NOT_IDENTIFIER.sub("_", name) or "_"
    if text[0].isdigit():
        text = "_" + text
    if text in set(keywords):
        text += "_"
    return text


#: The longest identifier made from a model's name (the FMU names its files and functions after it).
MAX_MODEL_IDENTIFIER = 40
_HASHED = 8  # hex digits of the name's SHA-256 that end a shortened identifier


def model_identifier(name: str, keywords: Iterable[str] = C_KEYWORDS) -> str:
    """The identifier of a model named ``name``: the prefix of its C functions, its FMU's modelIdentifier.

    It is :func:`identifier` of the name, without leading underscores (C
    reserves them: a model ``_MATH`` would take ``<math.h>``'s guard
    ``_MATH_H``), after ``model_`` when it would start with a digit or be
    empty, and at most :data:`MAX_MODEL_IDENTIFIER` characters: a longer one
    keeps its first 31 and ends in ``_`` and 8 hex digits of the SHA-256 of
    the whole name, so that it stays short, stable and tells long names apart.

    >>> model_identifier("rlc"), model_identifier("2 stage"), model_identifier("_MATH"), model_identifier("π")
    ('rlc', 'model_2_stage', 'MATH', 'model')
    >>> len(model_identifier("x" * 3000)), model_identifier("x" * 3000)[:32]
    (40, 'xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx_')
    """
    words = frozenset(keywords)
    text = identifier(name, ()).lstrip("_")
    if not text or text[0].isdigit():
        text = "model_" + text if text else "model"
    if len(text) > MAX_MODEL_IDENTIFIER:
        digest = hashlib.sha256(name.encode("utf-8", "surrogatepass")).hexdigest()[:_HASHED]
        text = text[: MAX_MODEL_IDENTIFIER - _HASHED - 1] + "_" + digest
    return text + "_" if text in words else text


def identifiers(
    names: Iterable[str], keywords: Iterable[str] = C_KEYWORDS, taken: Iterable[str] = ()
) -> dict[str, str]:
    """One distinct identifier for each of ``names`` (in their order), none of them in ``taken``."""
    words = frozenset(keywords)
    used = {t.lower() for t in taken}
    found: dict[str, str] = {}
    for name in names:
        if name in found:
            continue
        base = identifier(name, words)
        candidate, number = base, 1
        while candidate.lower() in used:  # case-blind: file systems and some linkers ignore case
            number += 1
            candidate = f"{base}_{number}"
        used.add(candidate.lower())
        found[name] = candidate
    return found


def invert(mapping: Mapping[str, str]) -> dict[str, str]:
    """Identifier -> original name."""
    return {v: k for k, v in mapping.items()}
