"""State equations compiled once with their parameters as arguments, and bound to values per run."""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..derive.equations import StateEquations
from ..errors import ParameterError
from .core import NumericModel, checked_model, compiled_model
from .once import PerEquations
from .values import check_equations, parameter_values

__all__ = ["ParametricModel", "parametric_model", "rebound"]

# A study runs the same equations at many parameter values. ``numeric_model`` folds the values
# into the expressions before lambdifying them; a ParametricModel lambdifies the expressions once
# with the parameters as arguments (they are appended to the inputs of the compiled functions),
# and binds a vector of values per run.


class ParametricModel:
    """The state equations of ``eqs`` compiled once, with the parameters as arguments.

    :meth:`at` checks a mapping of values and gives a :class:`NumericModel`;
    :meth:`bind` takes a vector in the order of :attr:`parameters`, unchecked
    (for callers that checked the values themselves). Both reuse the compiled
    functions. Use :func:`parametric_model` for the one compiled copy per
    equations and process.

    Attributes
    ----------
    eqs : StateEquations
    parameters : tuple of str
        The parameter names, in the order :meth:`bind` takes them.
    defaults : dict of str to float or None
        The model's own values.
    """

    def __init__(self, eqs: StateEquations) -> None:
        check_equations(eqs, linear=False)
        self.eqs = eqs
        symbols = tuple(eqs.parameters)
        self.parameters: tuple[str, ...] = tuple(s.name for s in symbols)
        self.defaults: dict[str, float | None] = {
            s.name: (None if v is None else float(v)) for s, v in eqs.parameters.items()
        }
        self._m = len(eqs.input_symbols)
        self._d = len(eqs.derivative_symbols)
        widened = dataclasses.replace(
            eqs,
            inputs=eqs.inputs + tuple(f"parameter {name}" for name in self.parameters),
            input_symbols=eqs.input_symbols + symbols,
            parameters={},
        )
        compiled = compiled_model(widened, {})
        self._rhs, self._output, self._jacobian = compiled.rhs, compiled.output, compiled.jacobian
        self.inputs: tuple[str, ...] = eqs.inputs + tuple(s.name for s in eqs.derivative_symbols)

    def __reduce__(self) -> tuple[Any, ...]:
        return parametric_model, (self.eqs,)

    def vector(self, parameters: Mapping[str, float] | None = None) -> np.ndarray:
        """The checked values (the model's own where not given) in the order of :attr:`parameters`."""
        values = parameter_values(self.eqs, parameters)
        return np.array([values[s] for s in self.eqs.parameters], dtype=float)

    def at(self, parameters: Mapping[str, float] | None = None) -> NumericModel:
        """The model at these parameter values (checked as :func:`numeric_model` checks them)."""
        vector = self.vector(parameters)
        given = {name: float(v) for name, v in (parameters or {}).items()}
        return self.bind(vector, given)

    def bind(self, vector: np.ndarray, given: Mapping[str, float] | None = None) -> NumericModel:
        """The model at the values ``vector`` (one per parameter, in order), without checking them.

        ``given`` are the values as the caller named them, kept for pickling
        (default: every value of ``vector``).
        """
        values = np.array(vector, dtype=float).reshape(-1)
        if values.size != len(self.parameters):
            raise ParameterError(
                f"model {self.eqs.model.name!r}: expected {len(self.parameters)} parameter values "
                f"({', '.join(self.parameters)}), found {values.size}", list(self.parameters),
            )
        values.setflags(write=False)
        m, width = self._m, self._m + self._d
        rhs_, output_, jacobian_ = self._rhs, self._output, self._jacobian

        def widen(u: np.ndarray | None) -> np.ndarray:
            inputs = np.zeros(width) if u is None else np.asarray(u, dtype=float).reshape(-1)
            return np.concatenate([inputs[:m], values, inputs[m:]])

        def rhs(time: float, state: np.ndarray, u: np.ndarray | None = None) -> np.ndarray:
            return rhs_(time, state, widen(u))

        def output(time: float, state: np.ndarray, u: np.ndarray | None = None) -> np.ndarray:
            return output_(time, state, widen(u))

        def jacobian(time: float, state: np.ndarray, u: np.ndarray | None = None) -> np.ndarray:
            return jacobian_(time, state, widen(u))

        kept = dict(zip(self.parameters, values.tolist())) if given is None else dict(given)
        eqs = self.eqs
        plain = NumericModel(states=eqs.states, inputs=self.inputs, outputs=eqs.outputs, rhs=rhs, output=output,
                             jacobian=jacobian)
        return checked_model(plain, eqs.model.name, origin=(_parametric_numeric, (eqs, kept or None)),
                             rebind=functools.partial(rebound, eqs, kept or None))

    def __repr__(self) -> str:
        return f"ParametricModel({self.eqs.model.name!r}, parameters={list(self.parameters)})"


_PARAMETRIC: PerEquations[ParametricModel] = PerEquations()


def parametric_model(eqs: StateEquations) -> ParametricModel:
    """The :class:`ParametricModel` of ``eqs``: compiled on the first call in a process, then reused.

    Examples
    --------
    >>> from bondgraph import derive_equations, load_model
    >>> eqs = derive_equations(load_model("rlc_series"))
    >>> model = parametric_model(eqs).at({"R1": 4.0})
    >>> model.rhs(0.0, np.array([1.0, 0.0]), np.array([0.0])).tolist()   # [-R1/L1 p, p/L1]
    [-8.0, 2.0]
    """
    check_equations(eqs, linear=False)
    return _PARAMETRIC.get(eqs, lambda: ParametricModel(eqs))


def _parametric_numeric(eqs: StateEquations, given: Mapping[str, float] | None) -> NumericModel:
    """The model at ``given``, from the compiled copy of this process (how such a model unpickles)."""
    return parametric_model(eqs).at(given)


def rebound(eqs: StateEquations, given: Mapping[str, float] | None, parameters: Mapping[str, float]) -> NumericModel:
    """The model of ``eqs`` at ``given`` updated by ``parameters``, from the compiled copy of this process."""
    return parametric_model(eqs).at({**(given or {}), **dict(parameters)})
