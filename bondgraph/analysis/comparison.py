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
from collections.abc import Iterable, Sequence
from typing import TypeAlias, TypeGuard

__all__ = ["Value", "comparison_table", "relative_error"]

Value: TypeAlias = float | complex | str | None
"""A compared value: a number, an eigenvalue, a word, or nothing."""


def _number(value: Value) -> TypeGuard[float | complex]:
    return isinstance(value, (int, float, complex)) and not isinstance(value, bool)


def relative_error(expected: Value, computed: Value) -> float | None:
    """``|computed - expected| / |expected|`` for two numbers (complex ones too), else None.

    None also when ``expected`` is 0 or the error is not finite.

    Examples
    --------
    >>> round(relative_error(2.0, 2.001), 12)
    0.0005
    >>> relative_error(complex(-1.0, 2.0), complex(-1.0, 2.0)), relative_error("node", "node")
    (0.0, None)
    """
    if _number(expected) and _number(computed) and expected != 0:
        error = abs(complex(computed) - complex(expected)) / abs(complex(expected))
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
        parts = [value.real, value.imag] if isinstance(value, complex) else [value]
        counts = [len(f"{abs(x):.10g}".split("e")[0].replace(".", "").lstrip("0")) for x in parts if x]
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
    if isinstance(value, complex):
        return _complex_text(value, digits)
    return f"{value:.{digits}g}"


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
    header = ("quantity", *names, "rel. error")
    listed = [tuple(row) for row in rows]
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
        return (text + "  " + note).rstrip() if notes else text.rstrip()

    out = [line(header, "note"), line(["-" * w for w in widths], "-" * 4)]
    out += [line(c, str(row[3])) for c, row in zip(cells, listed, strict=True)]
    return "\n".join(out)
