"""Compiled state equations: the :class:`NumericModel` and how its functions are made from the equations."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import sympy

from ..checks import refusal
from ..derive.equations import StateEquations
from ..errors import ParameterError
from . import tape
from .compiled import checked, lambdified
from .guards import DomainCheck
from .loops import LoopSolver

__all__ = ["NumericModel", "checked_model", "compiled_model", "sparse_jacobian_of", "unchecked"]

@dataclass(frozen=True, eq=False)
class NumericModel:
    """Compiled state equations.

    Attributes
    ----------
    states, inputs, outputs : tuple of str
    rhs : callable
        ``rhs(t, x, u) -> dx/dt`` (numpy arrays).
    output : callable
        ``output(t, x, u) -> y``.
    jacobian : callable
        ``jacobian(t, x, u) -> d(dx/dt)/dx``, for implicit solvers.
    origin : (callable, tuple) or None
        How the model is made again: a function and its arguments
        (``numeric_model`` and the equations with their parameter values).
        Pickling and copying send these, not the compiled functions, and
        the copy is rebuilt from them; None for a model built from
        callables of one's own, which are pickled as they are.
    sparse_jacobian : callable or None
        ``sparse_jacobian(t, x, u) -> d(dx/dt)/dx`` as a scipy.sparse matrix,
        unchecked, for a model compiled on the tape; else None.
    unchecked : NumericModel or None
        The same model with functions that skip the checks of their
        arguments, for a caller that has checked them itself (a solver);
        None when the functions check nothing (see :func:`unchecked`).
    rebind : callable or None
        ``rebind(parameters)`` makes the model at other parameter values
        without compiling again (see :meth:`with_parameters`); None for a
        model not made from state equations.

    Each callable is a pure function of its arguments: two calls with the
    same ``t, x, u`` give the same result, whatever was called before. Those
    made by :func:`numeric_model` check their arguments: ``t`` a finite
    number, ``x`` one finite value per state, ``u`` one per input (or None:
    all 0), else a :class:`~bondgraph.errors.ParameterError` naming it.
    """

    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    rhs: Callable[[float, np.ndarray, np.ndarray], np.ndarray]
    output: Callable[[float, np.ndarray, np.ndarray], np.ndarray]
    jacobian: Callable[[float, np.ndarray, np.ndarray], np.ndarray]
    origin: tuple[Callable[..., NumericModel], tuple[Any, ...]] | None = field(default=None, repr=False, kw_only=True)
    rebind: Callable[[Mapping[str, float]], NumericModel] | None = field(default=None, repr=False, kw_only=True)
    sparse_jacobian: Callable[..., Any] | None = field(default=None, repr=False, kw_only=True)
    unchecked: NumericModel | None = field(default=None, repr=False, kw_only=True)

    def __reduce__(self) -> tuple[Any, ...]:
        if self.origin is not None:
            function, arguments = self.origin
            return function, arguments
        return _numeric_model_of, (*(getattr(self, name) for name in _FIELDS), self.sparse_jacobian, self.unchecked)

    def __copy__(self) -> NumericModel:
        return self

    def __deepcopy__(self, memo: dict[int, Any]) -> NumericModel:
        return self  # immutable, and its functions are pure: a copy would behave the same

    def __repr__(self) -> str:
        return f"NumericModel(states={list(self.states)}, inputs={list(self.inputs)})"

    def with_parameters(self, parameters: Mapping[str, float]) -> NumericModel:
        """The same model at other parameter values, without substituting and compiling again.

        The equations are compiled once (per process) with the parameters as
        arguments (:func:`parametric_model`); each call after the first only
        checks the values and binds them. ``parameters`` replace the values
        this model was made with; the others keep theirs. The results agree
        with ``eqs.numeric(parameters=...)`` to rounding (the parameters are
        no longer folded into constants).

        Raises
        ------
        ParameterError
            For a model not made from state equations (a LinearSystem's, or
            one of one's own callables), an unknown parameter or a bad value.
        """
        if self.rebind is None:
            raise ParameterError(
                "with_parameters: this model was not made from state equations (eqs.numeric()); "
                "it has no parameters to change", ["parameters"],
            )
        if parameters is not None and not isinstance(parameters, Mapping):
            raise refusal("parameters", "a mapping of parameter names to numbers", parameters, wrong=True)
        return self.rebind(dict(parameters or {}))


_FIELDS = ("states", "inputs", "outputs", "rhs", "output", "jacobian")


def _numeric_model_of(*values: Any) -> NumericModel:
    *fields_, sparse, plain = values
    return NumericModel(*fields_, sparse_jacobian=sparse, unchecked=plain)


def compiled_model(eqs: StateEquations, values: Mapping[sympy.Symbol, float]) -> NumericModel:
    """The functions of ``eqs`` at the parameter ``values``, unchecked: on the tape or lambdified."""
    xs = list(eqs.state_symbols)
    us = list(eqs.input_symbols) + list(eqs.derivative_symbols)
    zs = list(eqs.algebraic)
    names = eqs.inputs + tuple(s.name for s in eqs.derivative_symbols)
    on_tape = tape.tape_of(eqs) if len(xs) >= tape.TAPE_STATES else None
    if on_tape is not None:
        check = DomainCheck(eqs, values, xs, us, lambda time, state, inputs: inputs)
        fast = tape.TapeFunctions(on_tape, values)
        return NumericModel(
            states=eqs.states, inputs=names, outputs=eqs.outputs,
            rhs=check.wrap(fast.rhs, [f"d({s})/dt" for s in eqs.states]),
            output=check.wrap(fast.output, list(eqs.outputs)),
            jacobian=fast.jacobian,
            sparse_jacobian=fast.sparse_jacobian,
        )
    jac = eqs.jacobians
    rhs = [e.xreplace(values) for e in eqs.rhs]
    ys = [e.xreplace(values) for e in eqs.output_rhs]
    n, k = len(xs), len(zs)
    if not zs:
        check = DomainCheck(eqs, values, xs, us, lambda time, state, inputs: inputs)
        return NumericModel(
            states=eqs.states, inputs=names, outputs=eqs.outputs,
            rhs=check.wrap(lambdified(rhs, xs, us, (n,)), [f"d({s})/dt" for s in eqs.states]),
            output=check.wrap(lambdified(ys, xs, us, (len(ys),)), list(eqs.outputs)),
            jacobian=_sparse_jacobian(jac.A, values, xs, us),
        )
    gs = [g.xreplace(values) for g in eqs.residuals]
    uz = us + zs

    def block(matrix: sympy.ImmutableSparseMatrix) -> Callable[..., np.ndarray]:
        entries = [entry.xreplace(values) for row in matrix.tolist() for entry in row]
        return lambdified(entries, xs, uz, matrix.shape)

    solver = LoopSolver(lambdified(gs, xs, uz, (k,)), block(jac.Gz), len(us), [z.name for z in zs])
    f, h = lambdified(rhs, xs, uz, (n,)), lambdified(ys, xs, uz, (len(ys),))
    fx, fz, gx, gz = block(jac.A), block(jac.Az), block(jac.Gx), block(jac.Gz)

    def joined(time: float, state: np.ndarray, inputs: np.ndarray | None) -> np.ndarray:
        u = solver.inputs(inputs)
        return np.concatenate([u, solver.solve(time, state, u)])

    def with_loops(function: Callable[..., np.ndarray]) -> Callable[..., np.ndarray]:
        def call(time: float, state: np.ndarray, inputs: np.ndarray | None = None) -> np.ndarray:
            return function(time, state, joined(time, state, inputs))

        return call

    def jacobian(time: float, state: np.ndarray, inputs: np.ndarray | None = None) -> np.ndarray:
        point = joined(time, state, inputs)
        correction = np.linalg.solve(gz(time, state, point), gx(time, state, point))
        return fx(time, state, point) - fz(time, state, point) @ correction

    check = DomainCheck(eqs, values, xs, uz, joined)
    return NumericModel(
        states=eqs.states, inputs=names, outputs=eqs.outputs,
        rhs=check.wrap(with_loops(f), [f"d({s})/dt" for s in eqs.states]),
        output=check.wrap(with_loops(h), list(eqs.outputs)),
        jacobian=jacobian,
    )


def checked_model(model: NumericModel, name: str, **fields: Any) -> NumericModel:
    """``model`` (named ``name``) with functions that check their arguments (:func:`checked`) first.

    ``model`` itself is kept as the result's :attr:`NumericModel.unchecked`;
    ``fields`` (``origin``, ``rebind``) are the result's.
    """
    label = (name, model.states, model.inputs)
    return NumericModel(
        states=model.states, inputs=model.inputs, outputs=model.outputs,
        rhs=checked(model.rhs, label, "rhs"),
        output=checked(model.output, label, "output"),
        jacobian=checked(model.jacobian, label, "jacobian"),
        sparse_jacobian=model.sparse_jacobian, unchecked=model, **fields,
    )


def unchecked(model: NumericModel) -> NumericModel:
    """The model whose functions skip the checks of their arguments, for a caller that has checked them (a solver).

    ``model`` itself when its functions check nothing.
    """
    return model.unchecked or model


def sparse_jacobian_of(model: NumericModel) -> Callable[..., Any] | None:
    """``model``'s Jacobian as ``f(t, x, u) -> scipy.sparse`` matrix, unchecked, if it has one.

    Models compiled on a tape have one; the others (lambdified, of one's own
    callables, with algebraic loops) give None.
    """
    return model.sparse_jacobian


def _sparse_jacobian(
    matrix: sympy.ImmutableSparseMatrix,
    values: Mapping[sympy.Symbol, float],
    xs: Sequence[sympy.Symbol],
    us: Sequence[sympy.Symbol],
) -> Callable[..., np.ndarray]:
    """``d(rhs)/dx`` as a dense array, from the nonzero entries of the symbolic Jacobian."""
    places = sorted(matrix.todok().items())
    entries = [entry.xreplace(values) for _, entry in places]
    function = lambdified(entries, xs, us, (len(entries),))
    rows = np.array([i for (i, _), _ in places], dtype=int)
    cols = np.array([j for (_, j), _ in places], dtype=int)
    n = len(xs)

    def jacobian(time: float, state: np.ndarray, inputs: np.ndarray | None = None) -> np.ndarray:
        out = np.zeros((n, n))
        if entries:
            out[rows, cols] = function(time, state, inputs)
        return out

    return jacobian


