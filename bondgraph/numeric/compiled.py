"""The one lambdify path: model expressions compiled as ``f(t, x, u)`` or ``f(t, x, u, p)`` of flat arrays.

Every compiled function of the package is printed here, with common
subexpressions (``cse``) and a printer that indexes the flat state, input
and parameter arrays directly; :func:`checked` wraps such a function with
the checks of its arguments.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import sympy

from ..checks import check_array, check_real
from ..expr import TIME

__all__ = ["FLOAT", "SUMMED", "all_finite", "checked", "lambdified"]

FLOAT = np.dtype(float)
SUMMED = 32  # up to this many values, a Python sum tells finiteness quicker than np.isfinite


def all_finite(vector: np.ndarray) -> bool:
    """Whether every value of the flat float array ``vector`` is finite.

    A short one is summed first: any infinite or NaN term makes the sum
    infinite or NaN, and the sum of finite terms is finite unless it
    overflows. Only when the sum is not finite does numpy look at each value.
    """
    if vector.size <= SUMMED and math.isfinite(sum(vector.tolist())):
        return True
    return bool(np.isfinite(vector).all())


def checked(
    function: Callable[..., np.ndarray], model: tuple[str, Sequence[str], Sequence[str]], what: str
) -> Callable[..., np.ndarray]:
    """``function(t, x, u)`` with its arguments checked first.

    ``model`` is ``(name, states, inputs)``: ``t`` must be a finite number,
    ``x`` one finite value per state, ``u`` one finite value per input or
    None (every input 0; for a model without inputs ``u`` is ignored), else
    a ParameterError names the argument.

    An argument that is already what the check would make of it (a float
    array of one axis and the right length, with finite values) is passed on
    as it is after a few cheap tests; any other goes through
    :func:`check_array`, which converts it or refuses it.
    """
    name, states, inputs = model[0], list(model[1]), list(model[2])
    n, m = len(states), len(inputs)
    state_shape, input_shape = (n,), (m,)
    where = f"model {name!r} {what}"
    isfinite, array = math.isfinite, np.ndarray
    # Up to SUMMED values a finite sum is enough (see all_finite): an overflow only costs the full check.
    summed = max(n, m) <= SUMMED

    def call(time: float, state: np.ndarray, u: np.ndarray | None = None) -> np.ndarray:
        if type(time) is not float or not isfinite(time):
            time = check_real(time, f"{where}: t", "a finite time")
        if not (type(state) is array and state.shape == state_shape and state.dtype is FLOAT
                and (isfinite(sum(state.tolist())) if summed else all_finite(state))):
            state = check_array(state, f"{where}: x", n, states)
        if u is not None and not (type(u) is array and u.shape == input_shape and u.dtype is FLOAT
                                  and (isfinite(sum(u.tolist())) if summed else all_finite(u))):
            if m:
                u = check_array(u, f"{where}: u", m, inputs)
            else:  # a model without inputs ignores them
                check_array(u, f"{where}: u", expected="no inputs (None), or real numbers that are ignored")
                u = None
        return function(time, state, u)

    return call


def lambdified(
    exprs: Sequence[sympy.Expr],
    xs: Sequence[sympy.Symbol],
    us: Sequence[sympy.Symbol],
    shape: tuple[int, ...],
    ps: Sequence[sympy.Symbol] | None = None,
) -> Callable[..., np.ndarray]:
    """``f(t, x, u)`` of ``exprs``, or ``f(t, x, u, p)`` when parameter symbols ``ps`` are given.

    The time is :data:`~bondgraph.expr.TIME`; ``x``, ``u`` and ``p`` are flat
    arrays holding the values of ``xs``, ``us`` and ``ps`` in order (``u``
    may be None: every input 0). The result is a float array of ``shape``.
    Common subexpressions are computed once.

    Examples
    --------
    >>> import numpy as np, sympy
    >>> x, u, k = sympy.symbols("x u k")
    >>> f = lambdified([k * x + u, x**2], [x], [u], (2,), [k])
    >>> f(0.0, np.array([3.0]), np.array([1.0]), np.array([2.0])).tolist()
    [7.0, 9.0]
    """
    columns = [("x", xs), ("u", us)] + ([] if ps is None else [("p", ps)])
    mapping: dict[sympy.Basic, sympy.Basic] = {}
    arguments: list[sympy.Basic] = [TIME]
    for label, symbols in columns:
        column = sympy.MatrixSymbol(label, max(len(symbols), 1), 1)
        mapping.update({s: column[i, 0] for i, s in enumerate(symbols)})
        arguments.append(column)
    body = [sympy.sympify(e).xreplace(mapping) for e in exprs]
    function: Any = sympy.lambdify(arguments, body, modules="numpy", cse=True, printer=_column_printer())
    no_inputs = np.zeros(max(len(us), 1))
    no_inputs.setflags(write=False)  # shared by every call without inputs
    ignores_inputs, flat = not us, len(shape) == 1

    def call(time: float, state: np.ndarray, inputs: np.ndarray | None = None, *values: np.ndarray) -> np.ndarray:
        if not (type(state) is np.ndarray and state.dtype is FLOAT and state.ndim == 1):
            state = np.asarray(state, dtype=float).reshape(-1)
        if inputs is None or ignores_inputs:
            inputs = no_inputs
        elif not (type(inputs) is np.ndarray and inputs.dtype is FLOAT and inputs.ndim == 1):
            inputs = np.asarray(inputs, dtype=float).reshape(-1)
        result = np.array(function(time, state, inputs, *values), dtype=float)
        return result if flat else result.reshape(shape)  # a list of len(exprs) numbers: flat already

    return call


def _column_printer() -> Any:
    """numpy's printer for lambdify (its settings there), printing an element ``x[i, 0]`` of a column as ``x[i]``.

    The compiled functions then index the flat arrays they are given, without
    a reshape per call; the expressions, and so the order of operations, are
    the same as with the default printer.
    """
    return _column_printer_class()(
        {"fully_qualified_modules": False, "inline": True, "allow_unknown_functions": True, "user_functions": {}}
    )


@functools.cache
def _column_printer_class() -> type:
    from sympy.printing.numpy import NumPyPrinter
    from sympy.printing.precedence import PRECEDENCE

    class ColumnPrinter(NumPyPrinter):
        def _print_MatrixElement(self, expr: Any) -> str:
            if expr.parent.shape[1] != 1:
                return str(super()._print_MatrixElement(expr))
            return f"{self.parenthesize(expr.parent, PRECEDENCE['Atom'], strict=True)}[{self._print(expr.i)}]"

    return ColumnPrinter


