"""Expressions into code: the model's symbols as array entries, common subexpressions, a sympy printer.

The symbols become entries of flat arrays (``x[i]`` states, ``u[i]`` inputs,
``p[i]`` parameters, ``z[i]`` loop unknowns, and ``t`` time), ``sympy.cse``
pulls out the subexpressions shared by the rows of one function, and a
sympy code printer (:class:`C99Printer`, or NumPy's) writes each line.

The functions of the function table are written as its records spell them
for the printer's language (:attr:`~bondgraph.functions.Function.c`,
:attr:`~bondgraph.functions.Function.modelica`).

Constants are numbers in the code: sympy's C printer writes π as ``M_PI``,
``sqrt(2)`` as ``M_SQRT2``, ``log(2)`` as ``M_LN2`` (macros of POSIX's
``math.h`` that neither C99 nor Modelica defines, and that a parameter of the
same name would capture) and EulerGamma as a declaration; :class:`C99Printer`
writes each of them as a literal of 17 significant digits, which is the
double nearest the constant.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import sympy
from sympy.printing.c import C99CodePrinter, get_math_macros
from sympy.printing.codeprinter import CodePrinter

from ..errors import ModelError
from ..expr import TIME
from ..functions import FUNCTIONS, Function, function_of
from .plan import Plan

__all__ = ["C99Printer", "Printed", "array_symbols", "constant_literal", "print_rows"]

#: The names of the arrays in generated code, in the order of the plan's groups.
ARRAYS = {"states": "x", "inputs": "u", "parameters": "p", "unknowns": "z"}


#: The constant expressions that sympy's C printers write as macros of math.h (M_PI, M_SQRT1_2, ...).
_MACRO_CONSTANTS = frozenset(get_math_macros())


def constant_literal(value: sympy.Expr) -> str:
    """A constant as a C (and Modelica) literal: 17 significant digits, always with a point or an exponent.

    >>> constant_literal(sympy.pi), constant_literal(sympy.sqrt(2) / 2), constant_literal(sympy.Integer(3))
    ('3.1415926535897931', '0.70710678118654757', '3.0')
    """
    text = format(float(value), ".17g")
    return text if any(c in text for c in ".en") else text + ".0"


class C99Printer(C99CodePrinter):
    """sympy's C99 printer, with every constant written as a literal and the table's functions as it spells them.

    >>> x = sympy.Symbol("x")
    >>> C99Printer({"strict": True}).doprint(sympy.pi * x + sympy.log(2) + sympy.EulerGamma)
    '3.1415926535897931*x + 0.57721566490153287 + 0.69314718055994529'
    >>> C99Printer({"strict": True}).doprint(sympy.Abs(x) + sympy.sqrt(x) + sympy.Max(x, 1, sympy.sin(x)))
    'sqrt(x) + fabs(x) + fmax(1, fmax(x, sin(x)))'
    """

    def __init__(self, settings: dict[str, Any] | None = None) -> None:
        super().__init__({**(settings or {}), "math_macros": {}})

    def spelling(self, function: Function) -> str:
        """How this printer's language writes ``function``: a template of its arguments."""
        return function.c

    def _print(self, expr: Any, **kwargs: Any) -> str:
        if isinstance(expr, sympy.NumberSymbol) or (isinstance(expr, sympy.Basic) and expr in _MACRO_CONSTANTS):
            return constant_literal(expr)
        function = function_of(expr) if isinstance(expr, sympy.Basic) else None
        if function is not None:
            return function.spell(self.spelling(function), [self._print(a) for a in function.arguments(expr)])
        return str(super()._print(expr, **kwargs))

    def _print_Pow(self, expr: sympy.Pow, rational: bool = False) -> str:
        if expr.exp == sympy.S.Half:
            return self._root(expr.base)
        return str(super()._print_Pow(expr))

    def _root(self, base: sympy.Expr) -> str:
        """The square root of ``base``, which sympy writes as the power ``base**(1/2)``."""
        sqrt = FUNCTIONS["sqrt"]
        return sqrt.spell(self.spelling(sqrt), [self._print(base)])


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
