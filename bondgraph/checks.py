"""Checks of arguments and values, the grammar of names, and how a message shows a value.

Every public function checks what it is given with the functions here, so
that a wrong argument is refused with a message that names it, says what was
expected and what was found: a :class:`~bondgraph.errors.ParameterError`
for a wrong value, raised as a :class:`~bondgraph.errors.ParameterTypeError`
(also a :class:`TypeError`) for a value of the wrong type, and a
:class:`~bondgraph.errors.ModelError` (a
:class:`~bondgraph.errors.ModelTypeError`) for what is not a model or not
names. Each error carries the argument and the rest of its message as fields
(``argument``, ``detail``), so that the command line names its own flags.
numpy scalars are numbers like Python's own; a boolean is not a number.

This module is a leaf: it imports only :mod:`bondgraph.errors`, numpy and
the standard library.

* Values in messages: :func:`shorten` is the one rule that cuts a text for a
  message; :func:`shown` quotes a value (its ``repr``), :func:`describe`
  names its type too, :func:`shown_text` shows a path or a name as it is
  when it can.
* Names: :func:`is_plain_name`, :func:`is_hierarchical_name` and
  :func:`name_problem` are the one definition of what a name is (a letter,
  then letters, digits or ``_``; at most :data:`MAX_NAME_CHARS` characters;
  ``t``, ``pi`` and ``s`` are reserved, and names read in expressions are
  not Python keywords).
* Arguments: :func:`check_real`, :func:`check_integer`, :func:`check_flag`,
  :func:`check_text`, :func:`check_mapping`, :func:`check_numbers`,
  :func:`check_array`, :func:`check_matrix`, :func:`check_names`,
  :func:`check_distinct`, :func:`check_instance`, :func:`check_times` and
  :func:`check_end_time`.

Examples
--------
>>> check_real(np.int64(3), "K")
3.0
>>> check_real(-(10**400), "max_step", "a positive step", lambda v: v > 0, finite=False)
Traceback (most recent call last):
...
bondgraph.errors.ParameterError: max_step: expected a positive step, found a negative integer of 401 digits
>>> check_real("3", "K")
Traceback (most recent call last):
...
bondgraph.errors.ParameterTypeError: K: expected a finite number, found str '3'
>>> name_problem("2x", "element")
"element name '2x': expected a letter followed by letters, digits or '_'"
"""

from __future__ import annotations

import keyword
import math
import numbers
import re
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from .errors import BondGraphError, ModelError, ParameterError, wrong_type

__all__ = [
    "KEYWORDS",
    "MAX_NAME_CHARS",
    "MESSAGE_CHARS",
    "RESERVED",
    "SHORTEST_SPAN",
    "SHOWN",
    "all_plain_names",
    "check_array",
    "check_distinct",
    "check_end_time",
    "check_entries",
    "check_flag",
    "check_instance",
    "check_integer",
    "check_mapping",
    "check_matrix",
    "check_names",
    "check_numbers",
    "check_real",
    "check_text",
    "check_times",
    "describe",
    "is_hierarchical_name",
    "is_plain_name",
    "is_real",
    "name_problem",
    "refusal",
    "shorten",
    "shown",
    "shown_text",
]


# -- values in messages ---------------------------------------------------------------------------

#: Characters of a value quoted in a message.
SHOWN = 60
#: Characters of one problem of a list of problems (a model file's): a longer one loses its middle.
MESSAGE_CHARS = 400
_NUMBER_SHOWN = 24  # characters of a number shown as it is
_LONG_CONTAINER = 20  # a list or mapping of this many items is counted, not written out
_HUGE_BITS = 256  # an integer longer than this is described by its number of digits


def shorten(text: str, limit: int = SHOWN, *, keep_end: bool = False) -> str:
    """``text`` cut to at most ``limit`` characters for a message, marked ``...`` where it is cut.

    The end goes, or with ``keep_end`` the middle: a message's start says
    where (the file and line) and its end what is wrong, and the middle of a
    long one is a chain of components or a long value.

    Examples
    --------
    >>> shorten("abcdefghij", 8), shorten("abcdefghij", 9, keep_end=True), shorten("abc", 8)
    ('abcde...', 'ab ... ij', 'abc')
    >>> text = "top.yaml line 3: " + "component 'a' (a.yaml): " * 40 + "element 'R': unknown kind 'Q'"
    >>> cut = shorten(text, MESSAGE_CHARS, keep_end=True)
    >>> len(cut) <= 400, cut.startswith("top.yaml line 3: "), cut.endswith("element 'R': unknown kind 'Q'")
    (True, True, True)
    """
    if len(text) <= limit:
        return text
    if not keep_end:
        return text[: max(limit - 3, 0)] + "..."
    head = 2 * limit // 3 if limit >= 30 else (limit - 5) // 2
    return text[:head] + " ... " + text[len(text) - max(limit - head - 5, 0):]


def _integer_text(value: int) -> str | None:
    """``"an integer of 401 digits"`` for an integer too long to write in a message; None for others."""
    if value.bit_length() <= _HUGE_BITS:
        return None
    exact = value.bit_length() < 14_000  # str() of an int is refused past 4300 digits
    digits = len(str(abs(value))) if exact else int(value.bit_length() * math.log10(2)) + 1
    about = "" if exact else "about "
    return f"{'a negative' if value < 0 else 'an'} integer of {about}{digits} digits"


def shown(value: object, limit: int = SHOWN) -> str:
    """``value`` quoted for a message: its ``repr``, cut to ``limit`` characters.

    A text is cut inside its quotes (``'abc'...``); a list or a mapping of 20
    items or more is counted instead of written out; a huge integer is
    described by its number of digits.

    Examples
    --------
    >>> shown("on"), shown(list(range(30))), shown("x" * 100, 12)
    ("'on'", 'a list of 30 items', "'xxxxxxx'...")
    """
    if isinstance(value, (list, dict, tuple, set)) and len(value) >= _LONG_CONTAINER:
        return f"a {type(value).__name__} of {len(value)} items"
    if isinstance(value, int) and not isinstance(value, bool):
        huge = _integer_text(value)
        if huge is not None:
            return huge
    text = repr(value)
    if isinstance(value, str) and len(text) > limit:
        cut = value[: max(limit - 5, 1)]
        while len(repr(cut)) > limit - 3 and len(cut) > 1:
            cut = cut[:-1]
        return repr(cut) + "..."
    return shorten(text, limit)


def describe(value: object) -> str:
    """``value`` as a message shows what was found: numbers as they are, anything else with its type.

    Examples
    --------
    >>> describe(None), describe("ab"), describe(float("nan")), describe(np.zeros((3, 3)))
    ('None', "str 'ab'", 'nan', 'an array of shape (3, 3)')
    >>> describe(10**400), describe(True)
    ('an integer of 401 digits', 'bool True')
    """
    if value is None:
        return "None"
    if isinstance(value, (bool, np.bool_)):
        return f"bool {bool(value)}"
    if isinstance(value, np.ndarray):
        return f"an array of shape {value.shape}" + ("" if value.dtype.kind in "iuf" else f" of {value.dtype}")
    if isinstance(value, numbers.Number):
        huge = _integer_text(value) if isinstance(value, int) else None
        return huge or shorten(str(value), _NUMBER_SHOWN)
    return f"{type(value).__name__} {shown(value)}"


def shown_text(text: str, limit: int = SHOWN) -> str:
    """A path or a name as a message shows it: as it is, or quoted and cut when unprintable or long.

    Examples
    --------
    >>> shown_text("models/rlc.yaml"), shown_text("a\\nb"), shown_text("x" * 30, 12)
    ('models/rlc.yaml', "'a\\\\nb'", "'xxxxxxx'... (30 characters)")
    """
    if text.isprintable() and len(text) <= limit:
        return text
    return shown(text, limit) + (f" ({len(text)} characters)" if len(text) > limit else "")


# -- names ----------------------------------------------------------------------------------------

#: The longest name, in characters: of an element, a parameter, an input, a state, a port, a component.
MAX_NAME_CHARS = 100

#: Names no element, parameter, input or state may take, and what each is.
RESERVED: Mapping[str, str] = {"t": "time", "pi": "the constant", "s": "the Laplace variable"}

#: Python's keywords (and ``exec``, ``eval``): an expression cannot read them as names.
KEYWORDS = frozenset(keyword.kwlist) | {"exec", "eval"}

_PLAIN = "[A-Za-z][A-Za-z0-9_]*"
_PLAIN_NAME = re.compile(f"{_PLAIN}\\Z")
_HIERARCHICAL_NAME = re.compile(f"{_PLAIN}(?:\\.{_PLAIN})+\\Z")
_PLAIN_LINES = re.compile(f"(?:{_PLAIN}\n)*{_PLAIN}\\Z")


def is_plain_name(text: object) -> bool:
    """True for a plain name: a letter, then letters, digits or ``_`` (not ``X.e``, not an expression).

    Examples
    --------
    >>> is_plain_name("R1"), is_plain_name("motor.La"), is_plain_name("2x")
    (True, False, False)
    """
    return isinstance(text, str) and _PLAIN_NAME.match(text) is not None


def is_hierarchical_name(text: object) -> bool:
    """True for plain names joined by dots, ``a.b.c``: an element of a component, or a variable ``X.e``.

    Examples
    --------
    >>> is_hierarchical_name("motor.La"), is_hierarchical_name("motor.La.p"), is_hierarchical_name("La")
    (True, True, False)
    """
    return isinstance(text, str) and _HIERARCHICAL_NAME.match(text) is not None


def name_problem(name: object, what: str, *, in_expressions: bool = False, reserved: bool = True) -> str | None:
    """Why ``name`` cannot name a ``what`` (``"element"``, ``"parameter"``, ...); None if it can.

    A name is a plain name (see :func:`is_plain_name`) of at most
    :data:`MAX_NAME_CHARS` characters, and none of :data:`RESERVED` (unless
    ``reserved=False``: the name of a port, read only after its component's,
    ``motor.t``). A name ``in_expressions`` (a parameter, an input, an
    auxiliary state: read alone in expressions, where an element is read as
    ``X.e``) is not a Python keyword either.

    Examples
    --------
    >>> name_problem("R1", "element") is None
    True
    >>> name_problem("t", "parameter")
    "parameter name 't': reserved (t is time, pi the constant, s the Laplace variable)"
    >>> name_problem("lambda", "input", in_expressions=True)
    "input name 'lambda': 'lambda' is a Python keyword, which an expression cannot use as a name"
    """
    if not isinstance(name, str) or _PLAIN_NAME.match(name) is None:
        return f"{what} name {shown(name)}: expected a letter followed by letters, digits or '_'"
    if len(name) > MAX_NAME_CHARS:
        return f"{what} name {shown(name)}: expected at most {MAX_NAME_CHARS} characters, found {len(name)}"
    if reserved and name in RESERVED:
        return f"{what} name {name!r}: reserved (t is time, pi the constant, s the Laplace variable)"
    if in_expressions and name in KEYWORDS:
        return f"{what} name {name!r}: {name!r} is a Python keyword, which an expression cannot use as a name"
    return None


def all_plain_names(names: Sequence[object]) -> bool:
    """True when every entry is a name :func:`name_problem` accepts: one pass, for a column of many names.

    Examples
    --------
    >>> all_plain_names(["C1", "R_2"]), all_plain_names(["C1", "t"]), all_plain_names(["C1", 5])
    (True, False, False)
    """
    if not set(map(type, names)) <= {str}:
        return False
    joined = "\n".join(names)  # type: ignore[arg-type]
    return (
        _PLAIN_LINES.match(joined) is not None
        and max(map(len, names), default=0) <= MAX_NAME_CHARS  # type: ignore[arg-type]
        and RESERVED.keys().isdisjoint(names)
    )


# -- arguments ------------------------------------------------------------------------------------


def is_real(value: object) -> bool:
    """True for a real number: Python's, numpy's or sympy's, but not a boolean."""
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def refusal(
    label: str,
    expected: str,
    value: object,
    *,
    error: type[BondGraphError] = ParameterError,
    names: Sequence[str] | None = None,
    argument: str | None = None,
    wrong: bool = False,
    found: str | None = None,
) -> BondGraphError:
    """The error for ``value`` of argument ``label``: ``"{label}: expected {expected}, found {value}"``.

    ``wrong`` marks a value of the wrong type, raised as the
    :class:`~bondgraph.errors.ArgumentTypeError` kind of ``error``.
    ``argument`` is the field ``argument`` (default: ``label`` when it is an
    identifier, ``"t"`` for ``"t"``, else none); ``names`` the names of a
    ParameterError (default: the argument, or the label); ``found`` replaces
    the description of ``value``.

    Examples
    --------
    >>> error = refusal("export: step", "a positive step", -1.0, argument="step")
    >>> str(error), error.argument, error.detail
    ('export: step: expected a positive step, found -1.0', 'step', 'expected a positive step, found -1.0')
    """
    field = argument if argument is not None else (label if label.isidentifier() else "")
    detail = f"expected {expected}, found {describe(value) if found is None else found}"
    kind = wrong_type(error) if wrong else error
    message = f"{label}: {detail}"
    if issubclass(kind, ParameterError):
        return kind(message, list(names) if names is not None else [field or label], argument=field, detail=detail)
    return kind(message, argument=field, detail=detail)


def check_real(
    value: object,
    argument: str,
    expected: str = "a finite number",
    accept: Callable[[float], bool] | None = None,
    *,
    finite: bool = True,
    names: Sequence[str] | None = None,
    field: str | None = None,
) -> float:
    """``value`` as a float, if it is a real number that ``accept`` accepts; else a ParameterError.

    ``finite=False`` lets infinities through (never NaN). A 0-d numpy array
    counts as its number. An integer too large for a float becomes an
    infinity of its sign, refused unless ``finite=False``. ``argument`` names
    the value in the message; ``field`` is the error's ``argument`` when that
    is not ``argument`` itself (see :func:`refusal`). A value that is not a
    real number is a :class:`~bondgraph.errors.ParameterTypeError`.

    Examples
    --------
    >>> check_real(np.int64(3), "K")
    3.0
    >>> check_real(-1.0, "rtol", "a positive number", lambda v: v > 0)
    Traceback (most recent call last):
    ...
    bondgraph.errors.ParameterError: rtol: expected a positive number, found -1.0
    >>> check_real(10**400, "max_step", finite=False)
    inf
    """
    number = value.item() if isinstance(value, np.ndarray) and value.ndim == 0 else value
    if not is_real(number):
        raise refusal(argument, expected, value, names=names, argument=field, wrong=True)
    try:
        result = float(number)  # type: ignore[arg-type]
    except OverflowError:  # an integer beyond the floats: an infinity of its sign
        result = math.inf if number > 0 else -math.inf  # type: ignore[operator]
    if (math.isfinite(result) or (not finite and not math.isnan(result))) and (accept is None or accept(result)):
        return result
    raise refusal(argument, expected, value, names=names, argument=field)


def check_integer(
    value: object,
    argument: str,
    expected: str = "an integer",
    accept: Callable[[int], bool] | None = None,
    *,
    field: str | None = None,
) -> int:
    """``value`` as an int, if it is an integer (Python's or numpy's) that ``accept`` accepts.

    Examples
    --------
    >>> check_integer(np.int32(4), "n"), check_integer(10**30, "n")
    (4, 1000000000000000000000000000000)
    """
    if not isinstance(value, numbers.Integral) or isinstance(value, (bool, np.bool_)):
        raise refusal(argument, expected, value, argument=field, wrong=True)
    result = int(value)
    if accept is None or accept(result):
        return result
    raise refusal(argument, expected, value, argument=field)


def check_flag(value: object, argument: str, *, optional: bool = False, field: str | None = None) -> bool | None:
    """``value`` as a bool (``numpy.bool_`` too); None as well when ``optional``.

    Examples
    --------
    >>> check_flag(np.bool_(True), "minimal"), check_flag(None, "progress", optional=True)
    (True, None)
    """
    if optional and value is None:
        return None
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    raise refusal(argument, "True or False" + (" or None" if optional else ""), value, argument=field, wrong=True)


def check_text(
    value: object,
    argument: str,
    expected: str = "a string",
    *,
    error: type[BondGraphError] = ParameterError,
    field: str | None = None,
) -> str:
    """``value`` if it is a string, else ``error`` (a ParameterError unless told), of the wrong type.

    Examples
    --------
    >>> check_text("RK45", "method")
    'RK45'
    """
    if isinstance(value, str):
        return value
    raise refusal(argument, expected, value, error=error, argument=field, wrong=True)


def check_instance(
    value: object,
    argument: str,
    kinds: type | tuple[type, ...],
    expected: str,
    *,
    error: type[BondGraphError] = ModelError,
    field: str | None = None,
) -> Any:
    """``value`` itself if it is an instance of ``kinds``, else ``error`` (a ModelError unless told), of the wrong type.

    Examples
    --------
    >>> check_instance([1.0], "rows", list, "a list of rows")
    [1.0]
    >>> check_instance(None, "derive_equations", dict, "a BondGraph", field="bg")
    Traceback (most recent call last):
    ...
    bondgraph.errors.ModelTypeError: derive_equations: expected a BondGraph, found None
    """
    if isinstance(value, kinds):
        return value
    raise refusal(argument, expected, value, error=error, argument=field, wrong=True)


def check_mapping(
    value: object,
    argument: str,
    known: Sequence[str] | None = None,
    what: str = "known names",
    *,
    field: str | None = None,
) -> dict[str, Any]:
    """``value`` as a dict with string keys (None: empty); each key among ``known`` when given.

    Examples
    --------
    >>> check_mapping({"R1": 2.0}, "parameters", ["R1", "C1"]), check_mapping(None, "parameters")
    ({'R1': 2.0}, {})
    """
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise refusal(argument, "a mapping of names to values, or None", value, argument=field, wrong=True)
    keys = [k for k in value if not isinstance(k, str)]
    if keys:
        raise refusal(argument, "names (strings) as keys", value, argument=field, wrong=True, found=describe(keys[0]))
    if known is not None:
        unknown = [k for k in value if k not in known]
        if unknown:
            detail = (
                f"{', '.join(unknown)} {'is' if len(unknown) == 1 else 'are'} not {what}; "
                f"expected some of {', '.join(known) if known else '(none)'}"
            )
            name = field if field is not None else (argument if argument.isidentifier() else "")
            raise ParameterError(f"{argument}: {detail}", unknown, argument=name, detail=detail)
    return dict(value)


def check_entries(label: str, what: str, missing: Sequence[str], wrong: Sequence[str], names: Sequence[str]) -> None:
    """One :class:`~bondgraph.errors.ParameterError` for the entries of a mapping of values, if any is wrong.

    ``missing`` are the names given no value (a ``what``: "parameter",
    "input"); ``wrong`` says, a part each, what is wrong with the others.

    Examples
    --------
    >>> check_entries("model 'rc'", "input", ["u"], ["w are not inputs; expected u"], ["u", "w"])
    Traceback (most recent call last):
    ...
    bondgraph.errors.ParameterError: model 'rc': no value for input(s) u; w are not inputs; expected u
    """
    parts = [f"no value for {what}(s) {', '.join(missing)}"] if missing else []
    parts.extend(wrong)
    if parts:
        raise ParameterError(f"{label}: " + "; ".join(parts), list(names))


def check_numbers(
    value: object, argument: str, known: Sequence[str] | None = None, what: str = "known names"
) -> dict[str, float]:
    """``value`` as a dict of names to finite floats (see :func:`check_mapping`).

    Examples
    --------
    >>> check_numbers({"L1.p": np.float32(0.5)}, "x0")
    {'L1.p': 0.5}
    """
    field = argument if argument.isidentifier() else ""
    return {
        key: check_real(item, f"{argument}[{key!r}]", names=[key], field=field)
        for key, item in check_mapping(value, argument, known, what).items()
    }


def check_array(
    value: object,
    argument: str,
    length: int | None = None,
    names: Sequence[str] | None = None,
    *,
    finite: bool = True,
    expected: str | None = None,
    field: str | None = None,
) -> np.ndarray:
    """``value`` as a flat float array of real numbers (of ``length`` values, when given).

    A vector in any orientation (shape ``(n,)``, ``(n, 1)``, ``(1, n)``)
    is accepted; a number alone is one value. ``names`` name the values in
    messages. An integer too large for a float is an infinity of its sign.

    Examples
    --------
    >>> check_array([[1], [2]], "x0", 2).tolist()
    [1.0, 2.0]
    >>> check_array([1.0, None], "x0", 2, ("L1.p", "C1.q"))
    Traceback (most recent call last):
    ...
    bondgraph.errors.ParameterTypeError: x0: expected 2 values (L1.p, C1.q), found None among them
    """
    wanted = expected or (
        "real numbers" if length is None
        else f"{length} value{'s' if length != 1 else ''}" + (f" ({', '.join(names)})" if names else "")
    )
    labels = list(names or [argument])

    def refuse(found: str | None = None, wrong: bool = True) -> BondGraphError:
        return refusal(argument, wanted, value, names=labels, argument=field, wrong=wrong, found=found)

    if value is None or isinstance(value, (str, bytes, Mapping)):
        raise refuse()
    try:
        array = np.asarray(value)
    except (TypeError, ValueError, OverflowError):
        raise refuse() from None
    if array.dtype.kind == "O":
        odd = [v for v in array.reshape(-1) if not is_real(v)]
        if odd and array.ndim == 0:
            raise refuse()
        if odd:
            raise refuse(f"{describe(odd[0])} among them")
        try:
            array = array.astype(float)
        except OverflowError:  # an integer beyond the floats: an infinity of its sign
            array = np.array([v if abs(v) < 1e308 else (math.inf if v > 0 else -math.inf) for v in array.reshape(-1)],
                             dtype=float).reshape(array.shape)
    elif array.dtype.kind not in "iuf":
        first = array.reshape(-1)[0] if array.size else None
        shown_first = first.item() if isinstance(first, np.generic) else first
        first_text = f" (first {describe(shown_first)})" if array.size else ""
        raise refuse(f"an array of {array.dtype}" + (f" ({describe(value)})" if array.ndim == 0 else first_text))
    array = np.asarray(array, dtype=float)
    if array.ndim > 1 and sum(n > 1 for n in array.shape) > 1:
        raise refuse(describe(array), wrong=False)
    flat = array.reshape(-1)
    if length is not None and flat.size != length:
        count = f"{flat.size} value{'s' if flat.size != 1 else ''}"
        raise refuse(count + (f" (shape {array.shape})" if array.ndim > 1 else ""), wrong=False)
    if finite and not np.all(np.isfinite(flat)):
        bad = np.nonzero(~np.isfinite(flat))[0]
        named = names is not None and len(names) == flat.size
        bad_labels = [names[int(i)] if named else str(i) for i in bad]  # type: ignore[index]
        which = ", ".join(f"{label} = {flat[i]}" for label, i in zip(bad_labels[:5], bad[:5], strict=True))
        more = f" ... ({bad.size} in all)" if bad.size > 5 else ""
        detail = f"expected finite numbers, found {which}{more}"
        name = field if field is not None else (argument if argument.isidentifier() else "")
        raise ParameterError(f"{argument}: {detail}", bad_labels, argument=name, detail=detail)
    return flat


def check_matrix(
    value: object,
    argument: str,
    shape: tuple[int, int],
    *,
    finite: bool = True,
    what: str = "",
    expected: str | None = None,
) -> np.ndarray:
    """``value`` as a 2-D float array of ``shape`` (a copy).

    A ParameterError for values that are not real numbers (or not finite,
    when ``finite``), a ModelError for another shape (``what`` says what the
    shape follows from, or ``expected`` says what was expected instead).

    Examples
    --------
    >>> check_matrix([[1, 2]], "D", (1, 2)).tolist()
    [[1.0, 2.0]]
    >>> check_matrix([[1, 2]], "D", (2, 1), expected="a 2 x 1 matrix")
    Traceback (most recent call last):
    ...
    bondgraph.errors.ModelError: D: expected a 2 x 1 matrix, found shape (1, 2)
    """
    wanted = expected or f"a {shape[0]} x {shape[1]} array of real numbers"
    if value is None or isinstance(value, (str, bytes, Mapping)):
        raise refusal(argument, wanted, value, wrong=True)
    try:
        array = np.asarray(value)
    except (TypeError, ValueError, OverflowError):
        raise refusal(argument, wanted, value, wrong=True) from None
    if array.dtype.kind not in "iuf" and array.size:
        flat = check_array(array.reshape(-1), argument, finite=False, expected=wanted)
        array = flat.reshape(array.shape)
    array = np.array(array, dtype=float)
    if array.shape != shape and not (array.size == 0 and shape[0] * shape[1] == 0):
        detail = f"expected {expected or f'shape {shape}{what}'}, found shape {array.shape}"
        raise ModelError(f"{argument}: {detail}", argument=argument if argument.isidentifier() else "",
                         detail=detail)
    array = array.reshape(shape)
    if finite and not np.all(np.isfinite(array)):
        raise refusal(argument, "finite numbers", value, found=str(array[~np.isfinite(array)][0]))
    return array


def check_names(
    value: object,
    argument: str,
    *,
    expected: str = "a sequence of names (strings)",
    error: type[BondGraphError] = ModelError,
    field: str | None = None,
) -> tuple[str, ...]:
    """``value`` as a tuple of strings: a sequence of names (a list, a tuple, an array of text), not a string.

    Anything else (a string, a mapping, a set, None, numbers) is ``error`` (a
    ModelError unless told), of the wrong type.

    Examples
    --------
    >>> check_names(np.array(["L1.f", "C1.e"]), "outputs")
    ('L1.f', 'C1.e')
    >>> check_names({"C1.e": 1}, "outputs")
    Traceback (most recent call last):
    ...
    bondgraph.errors.ModelTypeError: outputs: expected a sequence of names (strings), found dict {'C1.e': 1}
    """
    if isinstance(value, np.ndarray):
        sequence: Iterable[object] | None = value.tolist() if value.dtype.kind in "UO" and value.ndim == 1 else None
    else:
        sequence = value if isinstance(value, Sequence) and not isinstance(value, (str, bytes)) else None
    if sequence is None:
        raise refusal(argument, expected, value, error=error, argument=field, wrong=True)
    items = list(sequence)
    odd = [v for v in items if not isinstance(v, str)]
    if odd:
        raise refusal(argument, "names (strings)", value, error=error, argument=field, wrong=True,
                      found=f"{describe(odd[0])} among them")
    return tuple(items)  # type: ignore[arg-type]


def check_distinct(argument: str, names: Iterable[str], *, where: str = "") -> list[str]:
    """``names`` as a list when no name is given twice; else a ModelError naming each repeated one.

    Examples
    --------
    >>> check_distinct("outputs", ["C1.e", "L1.f", "C1.e"], where="derive_equations")
    Traceback (most recent call last):
    ...
    bondgraph.errors.ModelError: derive_equations: outputs: expected each name once, found 'C1.e' 2 times
    """
    listed = list(names)
    seen: dict[str, int] = {}
    for name in listed:
        seen[name] = seen.get(name, 0) + 1
    repeated = [name for name, count in seen.items() if count > 1]
    if repeated:
        detail = "expected each name once, found " + ", ".join(f"{name!r} {seen[name]} times" for name in repeated)
        raise ModelError.about(argument, detail, where=where, names=repeated)
    return listed


SHORTEST_SPAN = 1e-300
"""The shortest span of time (s) a simulation or a set of times may cover.

Its report times and its solver's steps are then floats of full precision.
Below, they would be subnormal numbers (under ``2.2e-308``), which have lost
their digits: an end time of ``1e-320`` has three significant digits, and
1001 equally spaced times up to it cannot be written."""
_NORMAL = float(np.finfo(float).tiny)


def check_times(value: object, argument: str, *, least: int = 2, expected: str | None = None) -> np.ndarray:
    """``value`` as a flat array of at least ``least`` finite, strictly increasing times (a finite span).

    Two or more times must span at least :data:`SHORTEST_SPAN`, each apart
    from the next by a normal float (at least ``2.2e-308``).

    Examples
    --------
    >>> check_times([0.0, 0.5, 1.0], "t").tolist()
    [0.0, 0.5, 1.0]
    >>> check_times([0.0, 1e-320], "t")
    Traceback (most recent call last):
    ...
    bondgraph.errors.ParameterError: t: expected at least 2 finite, increasing times spanning at least 1e-300 s, \
found [0.e+000, 1.e-320]: times this close make subnormal steps, floats that have lost their digits
    """
    wanted = expected or f"at least {least} finite, increasing times"
    if isinstance(value, np.ndarray) and value.ndim > 1:
        raise refusal(argument, wanted, value)
    times = check_array(value, argument, finite=False, expected=wanted)
    with np.errstate(over="ignore"):
        steps = np.diff(times)
    found = np.array2string(times[:5], separator=", ") + (" ..." if times.size > 5 else "")
    if times.size < least or not (np.all(np.isfinite(times)) and np.all(np.isfinite(steps))) or np.any(steps <= 0):
        raise refusal(argument, wanted, value, found=found)
    if steps.size and (times[-1] - times[0] < SHORTEST_SPAN or float(np.min(steps)) < _NORMAL):
        raise refusal(
            argument, f"{wanted} spanning at least {SHORTEST_SPAN:g} s", value,
            found=f"{found}: times this close make subnormal steps, floats that have lost their digits",
        )
    return times


def check_end_time(value: object, argument: str) -> float:
    """``value`` as the end of a span from 0: a finite time of at least :data:`SHORTEST_SPAN`.

    Examples
    --------
    >>> check_end_time(2, "t")
    2.0
    >>> check_end_time(1e-320, "t")
    Traceback (most recent call last):
    ...
    bondgraph.errors.ParameterError: t: expected a finite end time of at least 1e-300 s, found 1e-320: \
a span this short cannot be cut into report times or solver steps, which would be subnormal floats \
(below 2.2e-308) that have lost their digits
    """
    end = check_real(value, argument, "a positive, finite end time", lambda v: v > 0)
    if end < SHORTEST_SPAN:
        raise refusal(
            argument, f"a finite end time of at least {SHORTEST_SPAN:g} s", value,
            found=f"{describe(value)}: a span this short cannot be cut into report times or solver steps, which "
            f"would be subnormal floats (below {_NORMAL:.2g}) that have lost their digits",
        )
    return end
