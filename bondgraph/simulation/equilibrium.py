"""Equilibria: the state at which the rates vanish for constant inputs (:func:`find_equilibrium`)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

from ..checks import check_numbers, describe, is_real
from ..derive.located import located
from ..errors import BondGraphError, ParameterError, ParameterTypeError
from ..linear import LinearSystem
from ..numeric import NumericModel, check_equations, numeric_model
from .signals import input_function, split_inputs
from .solvers import initial_state, linear_numeric

if TYPE_CHECKING:
    from ..derive.equations import StateEquations

__all__ = ["find_equilibrium"]


@located
def find_equilibrium(
    eqs: StateEquations | LinearSystem,
    u: Mapping[str, float] | float | None = None,
    *,
    guess: Mapping[str, float] | Sequence[float] | np.ndarray | None = None,
    parameters: Mapping[str, float] | None = None,
) -> dict[str, float]:
    """The state at which ``dx/dt = f(x, u) = 0`` for constant inputs.

    Solved with :func:`scipy.optimize.root` (Powell's hybrid method, with the
    Jacobian) from ``guess``, at ``t = 0``. For a linear model the result is
    ``-A^-1 B u``.

    Parameters
    ----------
    eqs : StateEquations or LinearSystem
    u : mapping of str to float, or float, optional
        Constant input values by name (a number alone for a model with one
        input); default: every input 0. Input derivatives are 0.
    guess : mapping or array_like, optional
        Where to start (state name -> value, missing ones 0). Default: 0.
    parameters : mapping of str to float, optional
        Parameter values that replace the model's own.

    Returns
    -------
    dict of str to float
        State name -> value. A state on which ``f`` does not depend (an
        angle of a free shaft) keeps its guess.

    Raises
    ------
    BondGraphError
        If no equilibrium is found from the guess (the message gives the
        largest remaining rate).
    ParameterError
        For an unknown or missing input, an input that is not a number, an
        unknown state in ``guess`` or a value there that is not a finite number.
    ModelError
        If ``eqs`` is neither StateEquations nor a LinearSystem.

    Examples
    --------
    >>> from bondgraph import BondGraph, derive_equations
    >>> from bondgraph.simulation import find_equilibrium
    >>> bg = BondGraph("rc").add("V", "Se", input="u").add("J", "1")
    >>> _ = bg.add("R1", "R", value=1.0).add("C1", "C", value=0.5)
    >>> for a, b in [("V", "J"), ("J", "R1"), ("J", "C1")]:
    ...     _ = bg.connect(a, b)
    >>> find_equilibrium(derive_equations(bg), {"u": 2.0})   # q = C u
    {'C1.q': 1.0}
    """
    from scipy.optimize import root

    check_equations(eqs)
    if isinstance(eqs, LinearSystem):
        if check_numbers(parameters, "parameters"):
            raise ParameterError("parameters: a LinearSystem has numeric matrices; give StateEquations",
                                 ["parameters"])
        model, name = linear_numeric(eqs), "linear system"
    else:
        model, name = numeric_model(eqs, parameters), eqs.model.name
    plain, derivatives = split_inputs(model.inputs)
    where = f"model {name!r} equilibrium: u"
    if u is None:
        values: dict[str, object] = {n: 0.0 for n in plain}
    elif isinstance(u, Mapping):
        values = dict(u)
    elif len(plain) == 1:
        values = {plain[0]: u}
    else:
        raise ParameterTypeError(
            f"{where}: expected a mapping of the inputs ({', '.join(plain) or 'none'}) to numbers, "
            f"found {describe(u)}",
            list(plain),
        )
    bad = [str(k) for k, v in values.items() if not is_real(v)]
    if bad:
        raise ParameterTypeError(
            f"{where}: constant inputs only; expected numbers, found "
            + ", ".join(f"{k}={describe(values[k])}" for k in values if str(k) in bad),
            bad,
        )
    values = {**{d: 0.0 for d in derivatives}, **values}
    inputs = input_function(model.inputs, values, name)(0.0)  # type: ignore[arg-type]
    start = initial_state(model.states, guess, name)

    def residual(x: np.ndarray) -> np.ndarray:
        return model.rhs(0.0, x, inputs)

    def jacobian(x: np.ndarray) -> np.ndarray:
        return model.jacobian(0.0, x, inputs)

    first = residual(start)
    if not np.all(np.isfinite(first)):
        raise BondGraphError(f"model {name!r} equilibrium: the rates at the guess are not finite: {first}")
    if not np.any(first):
        return {s: float(v) for s, v in zip(model.states, start, strict=True)}
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        solution = root(residual, start, jac=jacobian, method="hybr")
    x, rest = np.asarray(solution.x, float), residual(np.asarray(solution.x, float))
    size = float(np.max(np.abs(first)))
    finite = bool(np.all(np.isfinite(x)) and np.all(np.isfinite(rest)))
    if not finite or float(np.max(np.abs(rest))) > 1e-9 * size:
        worst = _worst_rate(model, x, inputs, rest)
        why = " ".join(str(solution.message).split())
        raise BondGraphError(
            f"model {name!r}: no equilibrium found from the guess ({why}); "
            f"d({model.states[worst]})/dt is still {rest[worst]:.4g}, expected 0 "
            "(a free coordinate driven at a constant rate has none)"
        )
    return {s: float(v) for s, v in zip(model.states, x, strict=True)}


def _worst_rate(model: NumericModel, x: np.ndarray, inputs: np.ndarray, rest: np.ndarray) -> int:
    """The state whose rate is furthest from balance, relative to the terms that make it up."""
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(rest))):
        return int(np.argmax(~np.isfinite(rest))) if not np.all(np.isfinite(rest)) else 0
    terms = np.abs(model.jacobian(0.0, x, inputs)) @ np.abs(x)
    offset = np.abs(model.rhs(0.0, np.zeros_like(x), inputs))
    size = terms + offset
    relative = np.abs(rest) / np.where(size > 0, size, np.inf)
    return int(np.argmax(relative)) if np.any(relative > 0) else int(np.argmax(np.abs(rest)))
