"""What a reproduction of the tilt-mechanism paper returns: rows, loops, and the table of both.

Examples
--------
>>> from bondgraph.tilt import relative_error
>>> row = Row("x", 2.0, 2.001, relative_error(2.0, 2.001))
>>> round(row.rel_error, 6), row.reproduced
(0.0005, True)
"""

from __future__ import annotations

import difflib
import json
import math
import re
import textwrap
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import sympy

import bondgraph

from .comparison import Value, comparison_table

if TYPE_CHECKING:
    from bondgraph.analysis import StepMetrics

__all__ = ["TOLERANCE", "Loop", "Reproduction", "Row", "complex_text", "metric"]

#: A numeric row counts as reproduced when ``rel_error <= TOLERANCE``.
TOLERANCE = 1e-3


def complex_text(z: complex, digits: int = 7) -> str:
    """``"-1731.095 + 621.594i"``: a complex number to ``digits`` significant figures.

    Examples
    --------
    >>> complex_text(complex(-2.0, -4.0))
    '-2 - 4i'
    """
    sign = "-" if z.imag < 0 else "+"
    return f"{z.real:.{digits}g} {sign} {abs(z.imag):.{digits}g}i"


def metric(metrics: StepMetrics | None, name: str) -> float | None:
    """The step metric ``name`` of ``metrics`` as a finite float, or None where it does not exist.

    None for no metrics (an unstable loop), for a metric given as None (one
    that does not exist, such as the peak time of a response without
    overshoot) and for a NaN or an infinity.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> m = SimpleNamespace(settling_time=1.5, peak_time=None, overshoot=float("nan"))
    >>> metric(m, "settling_time"), metric(m, "peak_time"), metric(m, "overshoot"), metric(None, "peak_time")
    (1.5, None, None, None)
    """
    value = getattr(metrics, name, None) if metrics is not None else None
    if value is None or isinstance(value, bool):
        return None
    value = float(value)
    return value if math.isfinite(value) else None


@dataclass(frozen=True)
class Row:
    """One quantity of the paper, its printed value and the engine's.

    Attributes
    ----------
    quantity : str
        What it is, with the section, figure or table of the paper.
    paper : float, complex, str or None
        The value as printed (None for a quantity the paper does not give,
        such as the one-gyrator rows).
    engine : float, complex, str or None
        The value computed from the bond graphs; a word such as
        ``"unstable"`` or ``"none (no overshoot)"`` where there is no number.
    rel_error : float or None
        ``|engine - paper| / |paper|`` for two numbers, else None.
    note : str
        Why a value is or is not reproduced, with the evidence.

    Examples
    --------
    >>> Row("class", "stable node", "stable node", None).reproduced
    True
    >>> Row("one gyrator: real eigenvalue", None, -19.15, None).reproduced is None
    True
    """

    quantity: str
    paper: Value
    engine: Value
    rel_error: float | None
    note: str = ""

    @property
    def reproduced(self) -> bool | None:
        """True when the engine gives the paper's value (``rel_error <= TOLERANCE``, or the same word).

        None when the paper gives no value to compare with.
        """
        if self.paper is None:
            return None
        if isinstance(self.paper, str):
            return self.paper == self.engine
        return self.rel_error is not None and self.rel_error <= TOLERANCE

    def to_dict(self) -> dict[str, Any]:
        """The row as JSON-ready data: a complex number becomes ``[re, im]``."""
        return {
            "quantity": self.quantity,
            "paper": _json_value(self.paper),
            "engine": _json_value(self.engine),
            "rel_error": self.rel_error,
            "note": self.note,
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Row:
        """The row back from :meth:`to_dict` (``[re, im]`` becomes a complex number).

        Examples
        --------
        >>> row = Row("pair", complex(-1.0, 2.0), complex(-1.0, 2.0), 0.0)
        >>> Row.from_dict(json.loads(json.dumps(row.to_dict()))) == row
        True
        """
        return cls(
            quantity=str(data["quantity"]),
            paper=_from_json(data["paper"]),
            engine=_from_json(data["engine"]),
            rel_error=None if data["rel_error"] is None else float(data["rel_error"]),
            note=str(data.get("note", "")),
        )


def _wrapped(text: str, width: int, indent: str) -> list[str]:
    """``text`` in lines of at most ``width`` characters, the ones after the first indented by ``indent``."""
    if len(text) <= width:
        return [text]
    lead = text[: len(text) - len(text.lstrip())]
    return textwrap.wrap(
        text, width, initial_indent="", subsequent_indent=lead + indent,
        break_long_words=True, break_on_hyphens=False,
    ) or [text[:width]]


_KEEP = "\u00a0"  # a space that textwrap does not break at


def _wrapped_quantity(quantity: str, width: int) -> list[str]:
    """``quantity`` in lines of ``width``, never breaking ``K = 13.076``, ``peak time`` or a short ``(s, fig. 6)``."""
    kept = re.sub(r"\([^()]{1,24}\)", lambda m: m.group(0).replace(" ", _KEEP), quantity)
    kept = re.sub(r"(\S+) = (\S+)", lambda m: f"{m.group(1)}{_KEEP}={_KEEP}{m.group(2)}", kept)
    kept = re.sub(r"\b(settling|peak|rise) time\b", lambda m: f"{m.group(1)}{_KEEP}time", kept)
    lines = textwrap.wrap(kept, width, subsequent_indent="  ", break_on_hyphens=False) or [""]
    return [line.replace(_KEEP, " ") for line in lines]


def _fitted_table(cells: list[tuple[str, Value, Value, str]], width: int, notes: bool) -> str:
    """:func:`comparison_table` fitted into ``width`` columns (see :meth:`Reproduction.table`)."""
    # The value columns as comparison_table writes them, with an empty quantity column.
    plain = comparison_table(
        [("", paper, engine, "") for _, paper, engine, _ in cells], names=("paper", "engine"), notes=False
    ).splitlines()
    skip = plain[1].index(" ") + 2  # the width of the (empty) quantity column and its gap
    values = [line[skip:] for line in plain]
    room = max(16, width - 2 - max(len(v) for v in values))
    column = min(room, max(len("quantity"), *(len(q) for q, *_ in cells)))
    out = ["quantity".ljust(column) + "  " + values[0], "-" * column + "  " + values[1]]
    for k, ((quantity, _, _, note), value) in enumerate(zip(cells, values[2:], strict=True)):
        if notes and k:
            out.append("")  # with notes, a blank line between rows
        lines = _wrapped_quantity(quantity, column)
        out.append((lines[0].ljust(column) + "  " + value).rstrip())
        out += lines[1:]
        if notes and note:
            out += textwrap.wrap(
                note, width, initial_indent="    ", subsequent_indent="    ", break_on_hyphens=False
            )
    return "\n".join(out)


def _json_value(value: Value) -> Any:
    if isinstance(value, complex):
        return [value.real, value.imag]
    return value


def _from_json(value: Any) -> Value:
    if isinstance(value, list):
        return complex(float(value[0]), float(value[1]))
    return value


@dataclass(frozen=True, eq=False)
class Loop:
    """One closed position loop of the reproduction and its unit-step metrics.

    Attributes
    ----------
    key : str
        ``"conventional_gain"``, ``"bond_graph_pd"``, ...
    label : str
        For legends: ``"conventional, K = 13.076"``.
    model : str
        The bundled model of the plant.
    k_theta : float
        The reference and sensor scaling.
    transfer : control.TransferFunction
        θ_i -> θ_o.
    poles : numpy.ndarray
        The closed-loop poles.
    metrics : StepMetrics or None
        None when the loop is unstable.
    grid : numpy.ndarray
        The time grid the metrics were read on (:func:`bondgraph.analysis.step_grid`; empty when unstable).
    """

    key: str
    label: str
    model: str
    k_theta: float
    transfer: Any = field(repr=False)
    poles: np.ndarray = field(repr=False)
    metrics: StepMetrics | None = field(repr=False)
    grid: np.ndarray = field(repr=False)

    @property
    def stable(self) -> bool:
        """True when every closed-loop pole has a negative real part (there are metrics)."""
        return self.metrics is not None

    @property
    def overshoots(self) -> bool:
        """True when the response rises above its final value (so it has a peak time)."""
        overshoot = metric(self.metrics, "overshoot")
        return overshoot is not None and overshoot > 0.0

    def describe(self) -> str:
        """``"Ts 1.369 s, Tp 1.952 s, 0.5956 %"``, ``"Ts 0.9012 s, no overshoot"`` or ``"unstable"``.

        A settling time that does not exist reads ``"not settled within the window"``.
        """
        m = self.metrics
        if m is None:
            worst = max(self.poles, key=lambda p: (p.real, p.imag))
            return f"unstable (closed-loop pole {complex_text(complex(worst), 4)})"
        ts = metric(m, "settling_time")
        settled = "not settled within the window" if ts is None else f"Ts {ts:.4g} s"
        tp = metric(m, "peak_time")
        if not self.overshoots or tp is None:
            return f"{settled}, no overshoot"
        return f"{settled}, Tp {tp:.4g} s, {metric(m, 'overshoot'):.4g} %"


@dataclass(frozen=True, eq=False)
class Reproduction:
    """Every number of the tilt-mechanism paper next to the engine's.

    Attributes
    ----------
    rows : tuple of Row
        In the order of the paper, then the physically consistent models and
        the claims.
    k_theta : float
        The K_θ used for the loops.
    settling : float
        The settling band (0.02: 2 %).
    loops : mapping of str to Loop
        The closed loops behind the step-metric rows (for figures).
    equations : StateEquations or None
        The bond graph of Fig. 10 in co-energy variables, as derived: the
        head of :meth:`report`.

    Examples
    --------
    >>> from bondgraph.tilt import relative_error
    >>> rows = (Row("gear ratio N", 36.0009, 36.00009, relative_error(36.0009, 36.00009), "a typo"),
    ...         Row("class", "stable node", "stable node", None))
    >>> rep = Reproduction(rows, k_theta=10.0, settling=0.02, loops={})
    >>> print(rep.table(notes=False))
    quantity      paper        engine       rel. error
    ------------  -----------  -----------  ----------
    gear ratio N  36.0009      36.00009     2.25e-05
    class         stable node  stable node  -
    >>> [Row.from_dict(d) for d in json.loads(rep.to_json())] == list(rows)
    True
    """

    rows: tuple[Row, ...]
    k_theta: float
    settling: float
    loops: Mapping[str, Loop] = field(repr=False)
    equations: bondgraph.StateEquations | None = field(default=None, repr=False)

    def find(self, quantity: str) -> Row:
        """The row of ``quantity`` (exact text, as in :attr:`Row.quantity`).

        Raises
        ------
        KeyError
            With the closest quantities, when there is no such row.
        """
        for row in self.rows:
            if row.quantity == quantity:
                return row
        close = difflib.get_close_matches(quantity, [r.quantity for r in self.rows], n=3, cutoff=0.3)
        hint = f"; closest: {'; '.join(close)}" if close else ""
        raise KeyError(f"no row {quantity!r}{hint}")

    def table(self, *, notes: bool = True, width: int | None = None) -> str:
        """An aligned text table: quantity, paper, engine, relative error (and note).

        The engine's value is written to one significant figure more than the
        paper prints (at least 7), so the digits where the two differ show.

        Parameters
        ----------
        notes : bool
            Include the notes.
        width : int, optional
            Fit the table into lines of at most ``width`` characters (a
            terminal of ``width`` columns): the quantity is wrapped in its
            column, and each note is wrapped on the lines under its row,
            indented by four spaces, with a blank line between rows. Without
            it, one line per row with the note at its end.

        Examples
        --------
        >>> from bondgraph.tilt import relative_error
        >>> rows = (Row("gear ratio N = N1 N2, as printed in the paper", 36.0009, 36.00009,
        ...             relative_error(36.0009, 36.00009), "a typo: the printed value drops a 0"),)
        >>> print(Reproduction(rows, k_theta=10.0, settling=0.02, loops={}).table(width=60))
        quantity                       paper    engine    rel. error
        -----------------------------  -------  --------  ----------
        gear ratio N = N1 N2, as       36.0009  36.00009  2.25e-05
          printed in the paper
            a typo: the printed value drops a 0
        """
        cells = [(r.quantity, r.paper, r.engine, r.note) for r in self.rows]
        if width is None:
            return comparison_table(cells, names=("paper", "engine"), notes=notes)
        return _fitted_table(cells, width, notes)

    def report(self, *, notes: bool = True, width: int | None = None) -> str:
        """The state equations and eigenvalues of the Fig. 10 bond graph, then :meth:`table`.

        With ``width``, every line is at most ``width`` characters: long
        equations continue on indented lines, and the table is :meth:`table`
        with that ``width``.
        """
        head: list[str] = []
        if self.equations is not None:
            eqs = self.equations
            head.append("Tilt mechanism, bond graph of Fig. 10 (co-energy variables):")
            head += [f"  d({name})/dt = {sympy.sstr(rhs)}" for name, rhs in zip(eqs.states, eqs.rhs, strict=True)]
            head.append("  eigenvalues: " + ", ".join(f"{z:.6f}" for z in eqs.linearize().eigenvalues()))
            if width is not None:
                head = [part for line in head for part in _wrapped(line, width, "      ")]
            head.append("")
        return "\n".join([*head, self.table(notes=notes, width=width)])

    def to_json(self) -> str:
        """The rows as a JSON list of ``{quantity, paper, engine, rel_error, note}``.

        A complex value (an eigenvalue) is written ``[re, im]``; a missing
        value or relative error is ``null``; words stay strings.
        :meth:`Row.from_dict` reads a row back.
        """
        return json.dumps([row.to_dict() for row in self.rows], indent=2, ensure_ascii=False)
