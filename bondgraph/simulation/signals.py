"""Input signals: what a caller gives as ``u`` becomes one function of time.

Inputs are given by name, as numbers, as functions of ``t`` or as formulas of
``t`` such as ``"2*heaviside(t - 0.1)"`` or ``"sin(3*t)"`` (parsed by
:func:`bondgraph.expr.parse_expression`, never evaluated as Python). A model
with a storage in derivative causality behind a source needs the time
derivative of that input (the input named ``u'``): a formula is
differentiated symbolically, a constant has derivative 0, and for a function
the derivative must be given under the name ``u'``.

Examples
--------
>>> u = input_function(["u", "u'"], {"u": "3*t"}, "demo")
>>> u(2.0).tolist()
[6.0, 3.0]
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
import sympy

from ..checks import check_array, check_entries, check_real, describe, is_real, refusal, shown
from ..errors import BondGraphError, ParameterError, ParameterTypeError
from ..expr import TIME, parse_expression
from ..variables import underived

__all__ = ["InputSpec", "Signal", "input_function", "split_inputs"]

Signal = float | str | Callable[[float], float]
InputSpec = None | float | str | Mapping[str, Signal] | Callable[[float], Any]


def split_inputs(names: Sequence[str]) -> tuple[list[str], dict[str, str]]:
    """The plain inputs, and each derivative name ``u'`` with its input ``u``."""
    derivatives = {n: base for n in names if (base := underived(n)) is not None and base in names}
    return [n for n in names if n not in derivatives], derivatives


def _formula(text: str, where: str) -> sympy.Expr:
    return parse_expression(text, allowed=(), where=where)


def _of_time(expression: sympy.Expr) -> Callable[[float], float]:
    expression = expression.xreplace({d: sympy.S.Zero for d in expression.atoms(sympy.DiracDelta)})
    function = sympy.lambdify(TIME, expression, modules="numpy")

    def value(time: float) -> float:
        with np.errstate(all="ignore"):  # numpy floats: 1/0 is inf, refused where it is used
            return float(function(np.float64(time)))

    return value


def _constant(value: float) -> Callable[[float], float]:
    return lambda time: value


def _signal(name: str, spec: object, model: str) -> tuple[Callable[[float], float], sympy.Expr | None]:
    """A scalar function of time for one input, and its formula when given as text."""
    where = f"model {model!r} input {name!r}"
    if is_real(spec):
        value = check_real(spec, where, names=[name])
        return _constant(value), sympy.Float(value)
    if isinstance(spec, str):
        expression = _formula(spec, where)
        return _of_time(expression), expression
    if callable(spec):
        function = spec

        def value_at(time: float) -> float:
            try:
                found = function(time)
            except BondGraphError:
                raise
            except Exception as error:  # the caller's function: say which input, and when
                raise ParameterError(
                    f"{where}: the function failed at t = {time:.6g}: {type(error).__name__}: {error}", [name]
                ) from error
            if isinstance(found, np.ndarray) and found.size == 1:
                found = found.reshape(-1)[0]
            if not is_real(found):
                raise ParameterTypeError(
                    f"{where}: expected the function to return a number, found {describe(found)} at t = {time:.6g}",
                    [name],
                )
            try:
                return float(found)
            except OverflowError:  # an integer beyond the floats
                return math.inf if found > 0 else -math.inf

        return value_at, None
    raise refusal(where, "a number, a formula of t or a function", spec, names=[name], argument="u", wrong=True)


def input_function(
    names: Sequence[str], u: InputSpec, model: str
) -> Callable[[float], np.ndarray]:
    """``u(t)`` as an array in the order of ``names`` (inputs, then derivatives)."""
    plain, derivatives = split_inputs(names)
    if not names:
        if u is None or (isinstance(u, Mapping) and not u):
            return lambda time: np.zeros(0)
        raise ParameterError.about("u", f"model {model!r} has no inputs, but some were given ({shown(u, 80)})")
    if callable(u) and not isinstance(u, Mapping):
        return _vector_input(names, plain, u, model)
    if u is None:
        raise ParameterError.about(
            "u", f"model {model!r}: no value for input(s) {', '.join(plain)}",
            advice="give u={name: number, formula of t or function}", names=plain,
        )
    if not isinstance(u, Mapping):
        if len(plain) != 1:
            raise ParameterTypeError(
                f"model {model!r} has {len(plain)} inputs ({', '.join(plain)}); "
                f"expected a mapping from input name to signal, found {describe(u)}",
                plain,
            )
        u = {plain[0]: u}
    unknown = [k for k in u if k not in names]
    missing = [k for k in plain if k not in u]
    wrong = [f"{', '.join(map(str, unknown))} are not inputs; expected {', '.join(names)}"] if unknown else []
    check_entries(f"model {model!r}", "input", missing, wrong, missing + [str(k) for k in unknown])
    signals: dict[str, Callable[[float], float]] = {}
    formulas: dict[str, sympy.Expr | None] = {}
    for name in plain:
        signals[name], formulas[name] = _signal(name, u[name], model)
    for name, base in derivatives.items():
        if name in u:
            signals[name], _ = _signal(name, u[name], model)
            continue
        formula = formulas[base]
        if formula is None:
            raise ParameterError(
                f"model {model!r} needs d/dt of input {base!r} (a storage in derivative causality "
                f"follows it); give it as u[{name!r}], or give {base!r} as a formula of t",
                [name],
            )
        signals[name] = _of_time(sympy.diff(formula, TIME))
    order = list(names)
    return lambda time: np.array([signals[n](time) for n in order], dtype=float)


def _vector_input(
    names: Sequence[str], plain: Sequence[str], u: Callable[[float], Any], model: str
) -> Callable[[float], np.ndarray]:
    def call(time: float) -> np.ndarray:
        return check_array(u(time), f"model {model!r}: the input function's value at t = {time:.6g}", finite=False)

    try:
        probe = call(0.0)
    except ParameterError:
        raise
    except Exception as error:  # the size is checked on the first call instead
        raise ParameterError(f"model {model!r}: the input function failed at t = 0: {error}") from error
    if probe.size == len(names):
        return call
    if probe.size == len(plain):
        needed = [n for n in names if n not in plain]
        raise ParameterError(
            f"model {model!r} needs d/dt of input(s) {', '.join(n[:-1] for n in needed)}; the input "
            f"function must return {len(names)} values ({', '.join(names)}), it returns {probe.size}",
            needed,
        )
    raise ParameterError(
        f"model {model!r}: the input function must return {len(plain)} value(s) "
        f"({', '.join(plain)}), it returns {probe.size}",
        list(plain),
    )

