"""The parameter values of state equations, checked: finite numbers, and admissible element values."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import sympy

from ..checks import check_entries, check_instance, check_real, describe, refusal
from ..derive.equations import StateEquations
from ..errors import ParameterError
from ..linear import LinearSystem

__all__ = ["check_equations", "finite_float", "parameter_values"]


def check_equations(value: object, argument: str = "eqs", *, linear: bool = True) -> None:
    """Refuse ``value`` unless it is StateEquations (or a LinearSystem, when ``linear``): a ModelTypeError."""
    kinds = (StateEquations, LinearSystem) if linear else (StateEquations,)
    expected = "StateEquations (from derive_equations)" + (" or a LinearSystem" if linear else "")
    check_instance(value, argument, kinds, expected)


def parameter_values(
    eqs: StateEquations, overrides: Mapping[str, float] | None = None
) -> dict[sympy.Symbol, float]:
    """Numeric values of every parameter of ``eqs``; raises if any is missing.

    ``overrides`` maps parameter names to finite numbers (Python's or numpy's)
    that replace the model's own values.
    """
    check_equations(eqs, linear=False)
    if overrides is not None and not isinstance(overrides, Mapping):
        raise refusal(f"model {eqs.model.name!r}: parameters", "a mapping of parameter names to numbers, or None",
                      overrides, argument="parameters", wrong=True)
    overrides = dict(overrides or {})
    values: dict[sympy.Symbol, float] = {}
    missing, bad = [], []
    for symbol, value in eqs.parameters.items():
        given = symbol.name in overrides
        chosen = overrides.pop(symbol.name, value)
        if chosen is None and not given:
            missing.append(symbol.name)
            continue
        try:
            values[symbol] = check_real(chosen, symbol.name)
        except ParameterError:
            bad.append(f"{symbol.name}={describe(chosen)}")
    if overrides:
        bad.extend(f"{name!s} (not a parameter of this model)" for name in overrides)
    if not missing and not bad:
        _check_element_values(eqs, values)
    wrong = [f"expected finite numbers, found {', '.join(bad)}"] if bad else []
    check_entries(f"model {eqs.model.name!r}", "parameter", missing, wrong, missing or bad)
    return values


def finite_float(value: sympy.Basic) -> float | None:
    """``value`` as a finite real float, or None (infinite, NaN, complex, or overflowing)."""
    if isinstance(value, (sympy.Float, sympy.Rational)):  # the common case, without evalf
        try:
            real = float(value)
        except OverflowError:
            return None
        return real if math.isfinite(real) else None
    try:
        number = complex(sympy.sympify(value).evalf())
    except (TypeError, ValueError, OverflowError):
        return None
    if number.imag != 0.0 or not math.isfinite(number.real):
        return None
    return number.real


def _check_element_values(eqs: StateEquations, values: Mapping[sympy.Symbol, float]) -> None:
    """Capacitances, inertias and resistances must be positive: refuse any other by name."""
    problems, names = [], []
    for name, expression in eqs.element_values.items():
        if isinstance(expression, sympy.Symbol) and expression in values:  # a parameter: its number
            value: Any = values[expression]
            number: float | None = value if math.isfinite(value) else None
        else:
            value = sympy.sympify(sympy.sympify(expression).xreplace(values))
            if not value.is_number:
                continue
            number = finite_float(value)
        element = eqs.model.element(name)
        if number is None:
            problems.append(
                f"element {name!r} ({element.kind}): its value {element.parameter!r} is not a finite "
                f"number with these parameters (found {sympy.sstr(sympy.sympify(value).evalf(6))})"
            )
            names.append(name)
            continue
        problem = element.spec.admissible.problem(element, number)
        if problem:
            problems.append(problem)
            names.append(name)
    if problems:
        raise ParameterError(
            f"model {eqs.model.name!r}: " + "; ".join(problems), names,
        )


