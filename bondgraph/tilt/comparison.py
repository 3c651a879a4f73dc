"""Computed values next to expected ones: the relative error, and an aligned text table of both.

A value is a number, a complex number (an eigenvalue), a word (``"stable
node"``) or None (nothing to compare with). The relative error is defined
for two numbers only.

Examples
--------
>>> rows = [("eigenvalue", -2.0, -2.0004, "close"), ("class", "stable node", "stable node", "")]
>>> print(comparison_table(rows))
quantity    expected     computed     rel. error  note
----------  -----------  -----------  ----------  ----
eigenvalue  -2           -2.0004      2.00e-04    close
class       stable node  stable node  -
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable, Mapping, Sequence
from typing import TypeAlias, TypeGuard

import numpy as np

import bondgraph

__all__ = ["Value", "comparison_table", "relative_error"]

Value: TypeAlias = float | complex | str | None
"""A compared value: a number, an eigenvalue, a word, or nothing."""


def _number(value: object) -> TypeGuard[float | complex]:
    return isinstance(value, numbers.Number) and not isinstance(value, (bool, np.bool_))


def _value(value: object, argument: str) -> Value:
    """``value`` if it is a number (Python's or numpy's), a word, a truth value or None; else a ParameterError."""
    if value is None or isinstance(value, (str, bool, np.bool_)) or _number(value):
        return value  # type: ignore[return-value]
    expected = "a number, a complex number, a word, True or False, or None"
    raise bondgraph.checks.refusal(argument, expected, value, wrong=True)


def relative_error(expected: Value, computed: Value) -> float | None:
    """``|computed - expected| / |expected|`` for two numbers (complex ones too), else None.

    None also when ``expected`` is 0 or the error is not finite. numpy numbers
    count as numbers; anything but a number, a word or None is a
    :class:`~bondgraph.errors.ParameterError`.

    Examples
    --------
    >>> round(relative_error(2.0, 2.001), 12)
    0.0005
    >>> relative_error(complex(-1.0, 2.0), complex(-1.0, 2.0)), relative_error("node", "node")
    (0.0, None)
    """
    expected, computed = _value(expected, "expected"), _value(computed, "computed")
    if _number(expected) and _number(computed) and expected != 0:
        try:
            with np.errstate(all="ignore"):
                error = abs(complex(computed) - complex(expected)) / abs(complex(expected))
        except (OverflowError, ZeroDivisionError):
            return None
        return float(error) if math.isfinite(error) else None
    return None


def _complex_text(z: complex, digits: int) -> str:
    sign = "-" if z.imag < 0 else "+"
    return f"{z.real:.{digits}g} {sign} {abs(z.imag):.{digits}g}i"


def significant_figures(value: Value) -> int:
    """The significant figures a number is written with (7 for anything but a number).

    Examples
    --------
    >>> significant_figures(-2.0004), significant_figures(4.70e-4), significant_figures("node")
    (5, 2, 7)
    """
    if _number(value):
        parts = [value.real, value.imag] if isinstance(value, (complex, np.complexfloating)) else [value]
        try:
            counts = [len(f"{abs(float(x)):.10g}".split("e")[0].replace(".", "").lstrip("0")) for x in parts if x]
        except OverflowError:
            return 7
        return max(counts, default=1)
    return 7


def format_value(value: Value, digits: int = 10) -> str:
    """A value as table text: numbers to ``digits`` significant figures, ``a + bi``, words as they are, ``-``.

    Examples
    --------
    >>> format_value(complex(-2.0, -4.0)), format_value(None), format_value(1 / 3, 4)
    ('-2 - 4i', '-', '0.3333')
    """
    if value is None:
        return "-"
    if isinstance(value, str):
        return value
    if isinstance(value, (complex, np.complexfloating)):
        return _complex_text(complex(value), digits)
    try:
        return f"{float(value):.{digits}g}"
    except OverflowError:  # an integer beyond the floats
        return str(value)


def _rows(rows: object) -> list[tuple[object, Value, Value, object]]:
    """The rows of a table, each ``(quantity, expected, computed, note)`` with values checked."""
    if rows is None or isinstance(rows, (str, bytes, Mapping)) or not isinstance(rows, Iterable):
        raise bondgraph.checks.refusal("rows", "rows (quantity, expected, computed, note)", rows, wrong=True)
    listed = []
    for k, row in enumerate(rows):
        if isinstance(row, (str, bytes, Mapping)) or not isinstance(row, Sequence) or len(row) != 4:
            raise bondgraph.checks.refusal(f"rows[{k}]", "(quantity, expected, computed, note)", row, names=["rows"],
                          wrong=not isinstance(row, Sequence) or isinstance(row, (str, bytes, Mapping)))
        quantity, expected, computed, note = row
        listed.append((quantity, _value(expected, f"rows[{k}] expected"), _value(computed, f"rows[{k}] computed"),
                       note))
    return listed


def comparison_table(
    rows: Iterable[Sequence[Value]],
    *,
    names: tuple[str, str] = ("expected", "computed"),
    notes: bool = True,
) -> str:
    """An aligned text table: quantity, expected value, computed value, relative error, note.

    Parameters
    ----------
    rows : iterable of (quantity, expected, computed, note)
        ``quantity`` and ``note`` are text; the values are numbers, complex
        numbers, words or None.
    names : (str, str)
        The headers of the expected and the computed column.
    notes : bool
        Include the notes (the last column, not padded).

    Returns
    -------
    str
        A header line, a line of dashes, one line per row. The expected
        value is written to 10 significant figures; the computed one to one
        figure more than the expected value is written with (at least 7),
        so that the digits where they differ show.

    Examples
    --------
    >>> print(comparison_table([("N", 36.0009, 36.00009, "")], names=("paper", "engine"), notes=False))
    quantity  paper    engine    rel. error
    --------  -------  --------  ----------
    N         36.0009  36.00009  2.25e-05
    """
    if (isinstance(names, (str, bytes)) or not isinstance(names, Sequence) or len(names) != 2
            or not all(isinstance(n, str) for n in names)):
        raise bondgraph.checks.refusal("names", "two column headers (strings)", names,
                      wrong=not isinstance(names, Sequence) or not all(isinstance(n, str) for n in names))
    show_notes = bondgraph.checks.check_flag(notes, "notes")
    header = ("quantity", *names, "rel. error")
    listed = _rows(rows)
    cells = []
    for quantity, expected, computed, _ in listed:
        error = relative_error(expected, computed)
        cells.append((
            str(quantity),
            format_value(expected),
            format_value(computed, max(7, significant_figures(expected) + 1)),
            "-" if error is None else f"{error:.2e}",
        ))
    widths = [max([len(h), *(len(c[i]) for c in cells)]) for i, h in enumerate(header)]

    def line(values: Sequence[str], note: str) -> str:
        text = "  ".join(v.ljust(w) for v, w in zip(values, widths, strict=True))
        return (text + "  " + note).rstrip() if show_notes else text.rstrip()

    out = [line(header, "note"), line(["-" * w for w in widths], "-" * 4)]
    out += [line(c, str(row[3])) for c, row in zip(cells, listed, strict=True)]
    return "\n".join(out)
