"""Expressions into code: the model's symbols as array entries, common subexpressions, a sympy printer.

The symbols become entries of flat arrays (``x[i]`` states, ``u[i]`` inputs,
``p[i]`` parameters, ``z[i]`` loop unknowns, and ``t`` time), ``sympy.cse``
pulls out the subexpressions shared by the rows of one function, and a
sympy code printer (C99 or NumPy) writes each line.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import sympy
from sympy.printing.codeprinter import CodePrinter

from ..errors import ModelError
from ..expr import TIME
from .plan import Plan

__all__ = ["Printed", "array_symbols", "print_rows"]

#: The names of the arrays in generated code, in the order of the plan's groups.
ARRAYS = {"states": "x", "inputs": "u", "parameters": "p", "unknowns": "z"}


def array_symbols(plan: Plan) -> dict[sympy.Basic, sympy.Basic]:
    """Each symbol of ``plan`` -> its array entry (``x[0]``), and time -> ``t``."""
    mapping: dict[sympy.Basic, sympy.Basic] = {TIME: sympy.Symbol("t")}
    for group, array in ARRAYS.items():
        quantities = getattr(plan, group)
        base = sympy.IndexedBase(array, shape=(max(len(quantities), 1),))
        for i, quantity in enumerate(quantities):
            mapping[quantity.symbol] = base[i]
    return mapping


class Printed:
    """The code of a set of rows: temporaries ``(name, code)`` first, then one code per row."""

    def __init__(self, temporaries: list[tuple[str, str]], rows: list[str]) -> None:
        self.temporaries = temporaries
        self.rows = rows


def print_rows(
    rows: Sequence[sympy.Expr],
    mapping: Mapping[sympy.Basic, sympy.Basic],
    printer: CodePrinter,
    target: str,
    model: str,
    *,
    cse: bool = True,
) -> Printed:
    """``rows`` printed by ``printer`` (after ``sympy.cse``); a ModelError names a function it cannot write."""
    replaced = [sympy.sympify(row).xreplace(dict(mapping)) for row in rows]
    if not replaced:
        return Printed([], [])
    temporaries: list[tuple[sympy.Symbol, sympy.Expr]] = []
    reduced = replaced
    if cse:
        temporaries, reduced = sympy.cse(replaced, symbols=sympy.numbered_symbols("w"), order="none")
    try:
        return Printed(
            [(str(name), printer.doprint(value)) for name, value in temporaries],
            [printer.doprint(row) for row in reduced],
        )
    except Exception as error:  # sympy's printers raise their own kinds, PrintMethodNotImplementedError among them
        raise ModelError(
            f"model {model!r}: cannot export to {target}: the code printer cannot write a function of the "
            f"equations ({str(error).splitlines()[0]})"
        ) from None
