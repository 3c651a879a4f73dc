"""Numbers out of symbolic state equations: linear systems and compiled models (a tape or lambdify)."""

from __future__ import annotations

import functools
import math
import threading
import weakref
from collections.abc import Callable, Mapping, Sequence, Set
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import sympy

from .checks import check_array, check_instance, check_numbers, check_real, describe, refusal
from .derive.derivatives import at_kink, kink_note, kinks
from .derive.equations import StateEquations
from .derive.located import located
from .errors import AlgebraicLoopError, DomainError, ParameterError
from .expr import TIME
from .functions import FUNCTIONS, STEP, difference_quotient, difference_step
from .linear import LinearSystem

__all__ = [
    "TAPE_STATES",
    "NumericModel",
    "ParametricModel",
    "affine_by_tape",
    "check_equations",
    "checked",
    "linearize",
    "numeric_model",
    "parameter_values",
    "parametric_model",
    "sparse_jacobian_of",
    "tape_linearization",
    "unchecked",
]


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
    if missing or bad:
        parts = []
        if missing:
            parts.append(f"no value for parameter(s) {', '.join(missing)}")
        if bad:
            parts.append(f"expected finite numbers, found {', '.join(bad)}")
        raise ParameterError(f"model {eqs.model.name!r}: " + "; ".join(parts), missing or bad)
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


def _operating_point(
    eqs: StateEquations, at: Mapping[str, float] | None, extra_inputs: Sequence[sympy.Symbol]
) -> dict[sympy.Symbol, float]:
    by_name = {s.name: s for s in (*eqs.state_symbols, *eqs.input_symbols, *extra_inputs)}
    if at is not None and not isinstance(at, Mapping):
        raise refusal("operating point at", "a mapping of state and input names (and t) to numbers, or None", at,
                      argument="at", wrong=True)
    numbers = check_numbers(at, "operating point at", [*by_name, "t"], "among the states and inputs (or t)")
    point: dict[sympy.Symbol, float] = {symbol: numbers.get(name, 0.0) for name, symbol in by_name.items()}
    point[TIME] = numbers.get("t", 0.0)
    return point


def _evaluate_derivatives(
    matrix: sympy.ImmutableSparseMatrix,
    at: Mapping[sympy.Basic, float],
    what: str,
    rows: Sequence[sympy.Expr],
    columns: Sequence[sympy.Symbol],
    notes: list[str],
) -> np.ndarray:
    """The Jacobian ``d(rows)/d(columns)`` at ``at``; an entry with no value there becomes a difference.

    An entry has no value where the derivative is not defined (``sqrt(abs(v))``
    at ``v = 0``, ``abs(v)`` times a vanishing factor's infinite slope): the
    difference quotient of the row itself is used then, central where the row
    is defined on both sides, one-sided where it is not, and ``notes`` says so.
    """
    out = np.zeros(matrix.shape)
    for (i, j), entry in matrix.todok().items():
        value = sympy.sympify(entry.xreplace(at))
        where = f"{what}[{i}, {j}]"
        if value.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo) and not rows[i].xreplace(at).has(
            sympy.zoo, sympy.nan, sympy.oo, -sympy.oo
        ):
            out[i, j] = _difference(rows[i], columns[j], at, where, notes)
        else:
            out[i, j] = _to_float(value, where)
    return out


_UNDEFINED_SIDE = {"central": "", "forward": " (the row is not defined below)",
                   "backward": " (the row is not defined above)"}


def _difference(
    row: sympy.Expr, column: sympy.Symbol, at: Mapping[sympy.Basic, float], where: str, notes: list[str]
) -> float:
    x0 = float(at[column])
    step = difference_step(x0)

    def value(x: float) -> float | None:
        number = complex(sympy.sympify(row.xreplace({**at, column: x})).evalf())
        return number.real if math.isfinite(abs(number)) and number.imag == 0.0 else None

    quotient = difference_quotient(value(x0 + step), value(x0), value(x0 - step), step)
    if quotient is None:
        return _to_float(sympy.nan, where)
    slope, how = quotient.slope, f"a {quotient.side} difference{_UNDEFINED_SIDE[quotient.side]}"
    notes.append(
        f"{where} = d/d({column}) has no value at the operating point ({column} = {x0:.6g}): "
        f"{how} with step {step:.1e} gives {slope:.6g}"
    )
    return slope


def _to_float(value: sympy.Basic, where: str) -> float:
    value = sympy.sympify(value)
    if value.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo):
        raise AlgebraicLoopError(
            f"{where}: a denominator vanishes at these parameter values; an algebraic loop or "
            "a dependent-storage system is singular there (a loop gain of exactly 1)"
        )
    try:
        number = float(value)
    except TypeError:
        names = sorted(str(s) for s in value.free_symbols)
        raise ParameterError(f"{where}: no numeric value for {', '.join(names)}", names) from None
    if not math.isfinite(number):
        raise ParameterError(f"{where}: the value is {number}, expected a finite number")
    return number


@located
def linearize(
    eqs: StateEquations,
    at: Mapping[str, float] | None = None,
    parameters: Mapping[str, float] | None = None,
) -> LinearSystem:
    """The linear system of ``eqs``: exact if linear, else the Jacobian at ``at``.

    Parameters
    ----------
    eqs : StateEquations
    at : mapping of str to float, optional
        State and input values (and ``t``); missing ones are 0.
    parameters : mapping of str to float, optional
        Values that replace the model's own.

    Raises
    ------
    ParameterError
        If a parameter has no value, a value is not a finite number (numpy's
        count), ``at`` or ``parameters`` is not a mapping, or names something
        the model does not have.
    """
    values: dict[sympy.Basic, float] = dict(parameter_values(eqs, parameters))
    extra = list(eqs.derivative_symbols)
    values.update(_operating_point(eqs, at, extra))
    states = list(eqs.state_symbols)
    inputs = list(eqs.input_symbols) + extra
    jac = eqs.jacobians
    if eqs.algebraic:
        values.update(zip(eqs.algebraic, _loop_values(eqs, values, states, inputs)))
    notes = [kink_note(node) for node in kinks([*eqs.rhs, *eqs.output_rhs, *eqs.residuals])
             if at_kink(node, values)]
    rhs, ys, gs = list(eqs.rhs), list(eqs.output_rhs), list(eqs.residuals)
    a, b, c, d = (
        _evaluate_derivatives(m, values, name, rows, columns, notes)
        for m, name, rows, columns in (
            (jac.A, "A", rhs, states), (jac.B, "B", rhs, inputs), (jac.C, "C", ys, states), (jac.D, "D", ys, inputs)
        )
    )
    if eqs.algebraic:
        zs = list(eqs.algebraic)
        gz = _evaluate_derivatives(jac.Gz, values, "dg/dz", gs, zs, notes)
        gx = _evaluate_derivatives(jac.Gx, values, "dg/dx", gs, states, notes)
        gu = _evaluate_derivatives(jac.Gu, values, "dg/du", gs, inputs, notes)
        try:
            dz_dx, dz_du = -np.linalg.solve(gz, gx), -np.linalg.solve(gz, gu)
        except np.linalg.LinAlgError:
            raise AlgebraicLoopError(
                f"model {eqs.model.name!r}: the algebraic loop in {', '.join(map(str, zs))} is singular "
                "at the operating point (its Jacobian dg/dz is not invertible there)",
                [str(z) for z in zs],
            ) from None
        fz = _evaluate_derivatives(jac.Az, values, "df/dz", rhs, zs, notes)
        hz = _evaluate_derivatives(jac.Cz, values, "dy/dz", ys, zs, notes)
        a, b, c, d = a + fz @ dz_dx, b + fz @ dz_du, c + hz @ dz_dx, d + hz @ dz_du
    for matrix in (a, b, c, d):
        matrix.setflags(write=False)
    return LinearSystem(
        A=a, B=b, C=c, D=d,
        states=eqs.states,
        inputs=eqs.inputs + tuple(s.name for s in extra),
        outputs=eqs.outputs,
        operating_point={str(k): values[k] for k in (*states, *inputs)},
        notes=tuple(notes),
        name=eqs.model.name,
    )


def _loop_values(
    eqs: StateEquations, values: Mapping[sympy.Basic, float], states: list[sympy.Symbol], inputs: list[sympy.Symbol]
) -> np.ndarray:
    """The unknowns of the implicit loops at the operating point, by Newton iteration."""
    zs = list(eqs.algebraic)
    known = {k: v for k, v in values.items() if k not in set(states) | set(inputs) and k != TIME}
    gs = [g.xreplace(known) for g in eqs.residuals]
    gz = [entry.xreplace(known) for entry in eqs.jacobians.Gz.tolist() for entry in entry]
    uz = inputs + zs
    solver = _LoopSolver(
        _lambdify(gs, TIME, states, uz, (len(zs),)),
        _lambdify(gz, TIME, states, uz, (len(zs), len(zs))),
        len(inputs), [z.name for z in zs],
    )
    x = np.array([values[s] for s in states])
    u = np.array([values[s] for s in inputs])
    return solver.solve(float(values[TIME]), x, u)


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

    def __reduce__(self) -> tuple[Any, ...]:
        if self.origin is not None:
            function, arguments = self.origin
            return function, arguments
        return _numeric_model_of, tuple(getattr(self, name) for name in _FIELDS)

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
        origin = self.origin
        if origin is None or origin[0] not in (numeric_model, _parametric_numeric):
            raise ParameterError(
                "with_parameters: this model was not made from state equations (eqs.numeric()); "
                "it has no parameters to change", ["parameters"],
            )
        eqs, given = origin[1]
        if parameters is not None and not isinstance(parameters, Mapping):
            raise refusal("parameters", "a mapping of parameter names to numbers", parameters, wrong=True)
        return parametric_model(eqs).at({**(given or {}), **dict(parameters or {})})


_FIELDS = ("states", "inputs", "outputs", "rhs", "output", "jacobian")


def _numeric_model_of(*values: Any) -> NumericModel:
    return NumericModel(*values)


_FLOAT = np.dtype(float)
_SUMMED = 32  # up to this many values, a Python sum tells finiteness quicker than np.isfinite


def _all_finite(vector: np.ndarray) -> bool:
    """Whether every value of the flat float array ``vector`` is finite.

    A short one is summed first: any infinite or NaN term makes the sum
    infinite or NaN, and the sum of finite terms is finite unless it
    overflows. Only when the sum is not finite does numpy look at each value.
    """
    if vector.size <= _SUMMED and math.isfinite(sum(vector.tolist())):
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
    # Up to _SUMMED values a finite sum is enough (see _all_finite): an overflow only costs the full check.
    summed = max(n, m) <= _SUMMED

    def call(time: float, state: np.ndarray, u: np.ndarray | None = None) -> np.ndarray:
        if type(time) is not float or not isfinite(time):
            time = check_real(time, f"{where}: t", "a finite time")
        if not (type(state) is array and state.shape == state_shape and state.dtype is _FLOAT
                and (isfinite(sum(state.tolist())) if summed else _all_finite(state))):
            state = check_array(state, f"{where}: x", n, states)
        if u is not None and not (type(u) is array and u.shape == input_shape and u.dtype is _FLOAT
                                  and (isfinite(sum(u.tolist())) if summed else _all_finite(u))):
            if m:
                u = check_array(u, f"{where}: u", m, inputs)
            else:  # a model without inputs ignores them
                check_array(u, f"{where}: u", expected="no inputs (None), or real numbers that are ignored")
                u = None
        return function(time, state, u)

    call.unchecked = function  # type: ignore[attr-defined]
    return call


def unchecked(function: Callable[..., np.ndarray]) -> Callable[..., np.ndarray]:
    """The function :func:`checked` wraps, for a caller that has checked the arguments itself (a solver)."""
    return getattr(function, "unchecked", function)


def _lambdify(exprs: Sequence[sympy.Expr], t: sympy.Symbol, xs: Sequence[sympy.Symbol],
              us: Sequence[sympy.Symbol], shape: tuple[int, ...]) -> Callable[..., np.ndarray]:
    x = sympy.MatrixSymbol("x", len(xs), 1)
    u = sympy.MatrixSymbol("u", max(len(us), 1), 1)
    mapping: dict[sympy.Basic, sympy.Basic] = {s: x[i, 0] for i, s in enumerate(xs)}
    mapping.update({s: u[i, 0] for i, s in enumerate(us)})
    body = [sympy.sympify(e).xreplace(mapping) for e in exprs]
    function: Any = sympy.lambdify((t, x, u), body, modules="numpy", cse=True, printer=_column_printer())
    no_inputs = np.zeros(max(len(us), 1))
    no_inputs.setflags(write=False)  # shared by every call without inputs
    ignores_inputs, flat = not us, len(shape) == 1

    def call(time: float, state: np.ndarray, inputs: np.ndarray | None = None) -> np.ndarray:
        if not (type(state) is np.ndarray and state.dtype is _FLOAT and state.ndim == 1):
            state = np.asarray(state, dtype=float).reshape(-1)
        if inputs is None or ignores_inputs:
            inputs = no_inputs
        elif not (type(inputs) is np.ndarray and inputs.dtype is _FLOAT and inputs.ndim == 1):
            inputs = np.asarray(inputs, dtype=float).reshape(-1)
        result = np.array(function(time, state, inputs), dtype=float)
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


# -- the tape: every row at once, in a few numpy calls ---------------------------------------------
# lambdify prints one Python expression per row: a model of a thousand storages becomes some ten
# thousand scalar operations, slow to print and compile and slow to run. A tape holds every distinct
# subexpression of all the rows once (sympy's expressions are hashable: equal subtrees are one
# node) and groups the operations by depth and kind, so that each group is one numpy call over all
# its nodes. The same groups carry derivatives forward, one column of seeds per colour of the
# Jacobian's columns (no two columns of a colour share a row), which gives the sparse Jacobian.
# Expressions with anything else than sums, products, powers and the functions below are compiled
# by lambdify as before.

_ADD, _MUL, _POWER, _VARIABLE_POWER = "add", "mul", "pow", "variable pow"
_CONSTANT, _AFFINE, _NONLINEAR, _UNDECIDED = 0, 1, 2, 3  # how a node depends on the variables


@dataclass(frozen=True)
class _Unary:
    """A function of one argument: its numpy value and its slope from the argument and the value."""

    value: Callable[[np.ndarray], np.ndarray]
    slope: Callable[[np.ndarray, np.ndarray], np.ndarray]
    kink: bool = False  # slope 0 by the kink-safe convention: affine models may still hold it


_X = sympy.Symbol("x", real=True)
#: The functions of the function table whose nodes hold one argument, with their numpy values and
#: slopes (a step ``Heaviside(x, 1)`` holds its value at 0 too: it is left to lambdify).
_UNARIES: dict[type, _Unary] = {
    f.node: _Unary(f.numeric, f.slope, kink=f.kink == STEP)
    for f in FUNCTIONS.values()
    if f.node is not None and f.slope is not None and len(f.symbolic(_X).args) == 1
}


class _UnsupportedError(Exception):
    """An expression the tape does not hold: the model is lambdified instead."""


class _Graph:
    """The distinct subexpressions of some expressions, as numbered nodes.

    The first nodes are the leaves given (time, states, inputs, parameters);
    numbers follow as they are met. Sums and products of many terms become
    balanced trees of two-argument operations.
    """

    def __init__(self, leaves: Sequence[sympy.Symbol], variables: Set[sympy.Symbol]) -> None:
        self.slots: dict[sympy.Basic, int] = {}
        self.kinds: list[Any] = []
        self.arguments: list[tuple[int, ...]] = []
        self.levels: list[int] = []
        self.depends: list[frozenset[int]] = []
        self.linearity: list[int] = []
        self.numbers: dict[int, float] = {}
        for leaf in leaves:
            slot = self._append(None, (), 0, frozenset(), _CONSTANT)
            self.slots[leaf] = slot
            if leaf in variables:
                self.depends[slot] = frozenset((slot,))
                self.linearity[slot] = _AFFINE

    def _append(self, kind: Any, arguments: tuple[int, ...], level: int, depends: frozenset[int],
                linearity: int) -> int:
        self.kinds.append(kind)
        self.arguments.append(arguments)
        self.levels.append(level)
        self.depends.append(depends)
        self.linearity.append(linearity)
        return len(self.kinds) - 1

    def node(self, expression: sympy.Basic) -> int:
        """The slot of ``expression``, adding it (and its parts) when new."""
        slot = self.slots.get(expression)
        if slot is None:
            slot = self._build(expression)
            self.slots[expression] = slot
        return slot

    def _build(self, expression: sympy.Basic) -> int:
        if expression.is_Number or expression.is_NumberSymbol:
            number = finite_float(expression)
            if number is None:
                raise _UnsupportedError(expression)
            slot = self._append(None, (), 0, frozenset(), _CONSTANT)
            self.numbers[slot] = number
            return slot
        if isinstance(expression, (sympy.Add, sympy.Mul)):
            kind = _ADD if isinstance(expression, sympy.Add) else _MUL
            return self._fold(kind, [self.node(a) for a in expression.args])
        if isinstance(expression, sympy.Pow):
            base, exponent = (self.node(a) for a in expression.args)
            kind = _VARIABLE_POWER if self.depends[exponent] else _POWER
            return self._operation(kind, (base, exponent))
        unary = _UNARIES.get(type(expression))
        if unary is not None and len(expression.args) == 1:
            return self._operation(unary, (self.node(expression.args[0]),))
        raise _UnsupportedError(expression)  # a symbol not among the leaves, or another function

    def _fold(self, kind: str, slots: list[int]) -> int:
        while len(slots) > 1:  # pairwise, so that a long sum stays shallow
            paired = [self._operation(kind, (a, b)) for a, b in zip(slots[::2], slots[1::2])]
            slots = paired + slots[len(paired) * 2:]
        return slots[0]

    def _operation(self, kind: Any, arguments: tuple[int, ...]) -> int:
        first, second = arguments[0], arguments[-1]  # one argument: the same twice
        levels, depends, linearity = self.levels, self.depends, self.linearity
        level = 1 + max(levels[first], levels[second])
        below = depends[first] | depends[second]
        return self._append(kind, arguments, level, below,
                            self._linearity_of(kind, linearity[first], linearity[second]))

    @staticmethod
    def _linearity_of(kind: Any, first: int, second: int) -> int:
        if first == second == _CONSTANT:
            return _CONSTANT
        if kind is _ADD:
            return max(first, second)
        if kind is _MUL:
            if _UNDECIDED in (first, second):
                return _UNDECIDED
            return max(first, second) if min(first, second) == _CONSTANT else _NONLINEAR
        if kind is _POWER and first == _UNDECIDED:
            return _UNDECIDED
        if isinstance(kind, _Unary) and kind.kink:
            return _UNDECIDED
        return _NONLINEAR


class _Program:
    """The operations that some roots of a graph need, grouped for numpy, and their derivatives."""

    def __init__(self, graph: _Graph, roots: Sequence[int]) -> None:
        needed = self._needed(graph, roots)
        grouped: dict[tuple[int, Any], list[tuple[int, ...]]] = {}
        for slot in sorted(needed):
            kind = graph.kinds[slot]
            if kind is not None:
                grouped.setdefault((graph.levels[slot], id(kind)), []).append((slot, *graph.arguments[slot]))
        self.size = len(graph.kinds)
        self.roots = np.array(roots, dtype=int)
        self.groups: list[tuple[Any, np.ndarray, np.ndarray, np.ndarray]] = []
        for _, rows in sorted(grouped.items(), key=lambda item: item[0][0]):  # by level, stably
            table = np.array(rows, dtype=int)
            kind = graph.kinds[rows[0][0]]
            second = table[:, 2] if table.shape[1] > 2 else table[:, 1]  # a function's second is its first
            self.groups.append((kind, table[:, 0], table[:, 1], second))

    @staticmethod
    def _needed(graph: _Graph, roots: Sequence[int]) -> set[int]:
        needed: set[int] = set()
        stack = list(roots)
        while stack:
            slot = stack.pop()
            if slot not in needed:
                needed.add(slot)
                stack.extend(graph.arguments[slot])
        return needed

    def values(self, v: np.ndarray) -> np.ndarray:
        """Fill the nodes of ``v`` (leaves set) in place, group by group; returns ``v``."""
        for kind, out, a, b in self.groups:
            if kind is _ADD:
                v[out] = v[a] + v[b]
            elif kind is _MUL:
                v[out] = v[a] * v[b]
            elif kind is _POWER or kind is _VARIABLE_POWER:
                v[out] = np.power(v[a], v[b])
            else:
                v[out] = kind.value(v[a])
        return v

    def tangents(self, v: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Carry the seeds ``t`` (one row per node, one column per direction) forward, in place."""
        for kind, out, a, b in self.groups:
            if kind is _ADD:
                t[out] = t[a] + t[b]
            elif kind is _MUL:
                t[out] = t[a] * v[b][:, None] + t[b] * v[a][:, None]
            elif kind is _POWER:
                e = v[b]
                slope = np.where(e == 0.0, 0.0, e * np.power(v[a], e - 1.0))
                t[out] = slope[:, None] * t[a]
            elif kind is _VARIABLE_POWER:  # d(a^b) = a^b (b' log a + b a'/a)
                t[out] = v[out][:, None] * (t[b] * np.log(v[a])[:, None] + (v[b] / v[a])[:, None] * t[a])
            else:
                t[out] = kind.slope(v[a], v[out])[:, None] * t[a]
        return t


_SEED_BUDGET = 4_000_000  # nodes times directions carried forward at once

#: From this many states on, :func:`numeric_model` compiles on the tape. Below it, lambdify's
#: straight-line code is two to three times quicker per call (the tilt mechanism's right-hand
#: side: about 24 us against 62 us), and its compile time is still small.
TAPE_STATES = 64


class _SparseDerivative:
    """``d(roots)/d(columns)`` of a program, its pattern from the graph and its columns coloured."""

    def __init__(self, graph: _Graph, program: _Program, columns: Sequence[int]) -> None:
        index = {slot: j for j, slot in enumerate(columns)}
        rows, cols = [], []
        for i, root in enumerate(program.roots.tolist()):
            for slot in sorted(graph.depends[root] & index.keys(), key=index.__getitem__):
                rows.append(i)
                cols.append(index[slot])
        self.program = program
        self.shape = (len(program.roots), len(columns))
        self.rows, self.cols = np.array(rows, dtype=int), np.array(cols, dtype=int)
        self.columns = np.array(columns, dtype=int)
        self.colours = _colour_columns(rows, cols, len(columns))
        self.count = int(self.colours.max(initial=-1)) + 1

    def __call__(self, v: np.ndarray) -> Any:
        """The derivative as a scipy.sparse CSR matrix, at the node values ``v``."""
        from scipy.sparse import csr_matrix

        data = np.empty(self.rows.size)
        block = max(1, _SEED_BUDGET // max(1, self.program.size))
        with np.errstate(all="ignore"):  # a kink's 0 * inf: the caller sees the NaN and copes
            for first in range(0, self.count, block):
                data = self._block(v, first, min(self.count, first + block), data)
        return csr_matrix((data, (self.rows, self.cols)), shape=self.shape)

    def _block(self, v: np.ndarray, first: int, last: int, data: np.ndarray) -> np.ndarray:
        seeds = np.zeros((self.program.size, last - first))
        chosen = (self.colours >= first) & (self.colours < last)
        seeds[self.columns[chosen], self.colours[chosen] - first] = 1.0
        tangents = self.program.tangents(v, seeds)
        entries = (self.colours[self.cols] >= first) & (self.colours[self.cols] < last)
        data[entries] = tangents[self.program.roots[self.rows[entries]], self.colours[self.cols[entries]] - first]
        return data


def _colour_columns(rows: Sequence[int], cols: Sequence[int], count: int) -> np.ndarray:
    """A colour per column, greedily, so that no two columns of one colour share a row."""
    by_row: dict[int, list[int]] = {}
    by_col: dict[int, list[int]] = {}
    for i, j in zip(rows, cols):
        by_row.setdefault(i, []).append(j)
        by_col.setdefault(j, []).append(i)
    colours = np.full(count, -1, dtype=int)
    for j in range(count):
        taken = {colours[k] for i in by_col.get(j, ()) for k in by_row[i]}
        colour = 0
        while colour in taken:
            colour += 1
        colours[j] = colour
    return colours


class _Tape:
    """The rates and outputs of ``eqs`` on one graph, with the parameters as leaves.

    Leaves: the time, the states, the inputs (with the input derivatives),
    then the parameters. Raises _UnsupportedError for expressions it cannot hold.
    """

    def __init__(self, eqs: StateEquations) -> None:
        self.xs = list(eqs.state_symbols)
        self.us = [*eqs.input_symbols, *eqs.derivative_symbols]
        self.ps = list(eqs.parameters)
        leaves = [TIME, *self.xs, *self.us, *self.ps]
        if len(set(leaves)) != len(leaves):
            raise _UnsupportedError("a symbol is two leaves")
        self.graph = _Graph(leaves, {TIME, *self.xs, *self.us})
        self.rhs = [self.graph.node(e) for e in eqs.rhs]
        self.outputs = [self.graph.node(e) for e in eqs.output_rhs]
        self.n, self.m = len(self.xs), len(self.us)
        self._programs: dict[str, _Program] = {}
        self._derivatives: dict[str, _SparseDerivative] = {}

    def program(self, which: str) -> _Program:
        """The program of the rates (``"rhs"``), the outputs, or ``"both"``."""
        if which not in self._programs:
            roots = {"rhs": self.rhs, "outputs": self.outputs, "both": self.rhs + self.outputs}[which]
            self._programs[which] = _Program(self.graph, roots)
        return self._programs[which]

    def derivative(self, which: str) -> _SparseDerivative:
        """``d(rhs)/dx`` (``"rhs"``), or ``d(rhs, outputs)/d(x, u)`` (``"both"``)."""
        if which not in self._derivatives:
            columns = range(1, 1 + self.n) if which == "rhs" else range(1, 1 + self.n + self.m)
            self._derivatives[which] = _SparseDerivative(self.graph, self.program(which), list(columns))
        return self._derivatives[which]

    def template(self, parameters: Mapping[sympy.Symbol, float]) -> np.ndarray:
        """The node values with the numbers and ``parameters`` filled in (a missing one is NaN)."""
        v = np.full(len(self.graph.kinds), np.nan)
        for slot, number in self.graph.numbers.items():
            v[slot] = number
        first = 1 + self.n + self.m
        v[first:first + len(self.ps)] = [parameters.get(p, np.nan) for p in self.ps]
        return v

    def affine(self) -> bool | None:
        """Whether every rate and output is affine in the states and inputs with constant coefficients
        and no time; None when a kink (``sign``) leaves it to the symbolic Jacobian."""
        roots = self.rhs + self.outputs
        if any(0 in self.graph.depends[r] for r in roots):  # the time is leaf 0
            return False
        linearity = max((self.graph.linearity[r] for r in roots), default=_CONSTANT)
        return None if linearity == _UNDECIDED else linearity <= _AFFINE


class _TapeFunctions:
    """The rates, outputs and sparse Jacobian of a tape at parameter values, as ``f(t, x, u)``."""

    def __init__(self, tape: _Tape, parameters: Mapping[sympy.Symbol, float]) -> None:
        self.tape = tape
        self.base = tape.template(parameters)
        self.rhs_program, self.output_program = tape.program("rhs"), tape.program("outputs")
        self.jacobian_of = tape.derivative("rhs")

    def leaves(self, time: float, state: np.ndarray, inputs: np.ndarray | None) -> np.ndarray:
        v = self.base.copy()
        n, m = self.tape.n, self.tape.m
        v[0] = time
        v[1:1 + n] = np.asarray(state, dtype=float).reshape(-1)
        v[1 + n:1 + n + m] = 0.0 if inputs is None else np.asarray(inputs, dtype=float).reshape(-1)[:m]
        return v

    def rhs(self, time: float, state: np.ndarray, inputs: np.ndarray | None = None) -> np.ndarray:
        program = self.rhs_program
        return program.values(self.leaves(time, state, inputs))[program.roots]

    def output(self, time: float, state: np.ndarray, inputs: np.ndarray | None = None) -> np.ndarray:
        program = self.output_program
        return program.values(self.leaves(time, state, inputs))[program.roots]

    def sparse_jacobian(self, time: float, state: np.ndarray, inputs: np.ndarray | None = None) -> Any:
        """``d(rhs)/dx`` as a scipy.sparse CSR matrix."""
        v = self.rhs_program.values(self.leaves(time, state, inputs))
        return self.jacobian_of(v)

    def jacobian(self, time: float, state: np.ndarray, inputs: np.ndarray | None = None) -> np.ndarray:
        """``d(rhs)/dx`` as a dense array (its :attr:`sparse` is the CSR one)."""
        return np.asarray(self.sparse_jacobian(time, state, inputs).toarray())


_TAPES: dict[int, tuple[Any, _Tape | None]] = {}
_TAPES_LOCK = threading.Lock()


def _tape_of(eqs: StateEquations) -> _Tape | None:
    """The tape of ``eqs``, built once per equations and process; None if it cannot hold them."""
    key = id(eqs)
    with _TAPES_LOCK:
        entry = _TAPES.get(key)
        if entry is not None and entry[0]() is eqs:
            return entry[1]
    tape: _Tape | None
    if eqs.algebraic:
        tape = None
    else:
        try:
            tape = _Tape(eqs)
        except _UnsupportedError:
            tape = None
    with _TAPES_LOCK:
        _TAPES[key] = (weakref.ref(eqs), tape)
        weakref.finalize(eqs, _TAPES.pop, key, None)
    return tape


def affine_by_tape(eqs: StateEquations) -> bool | None:
    """Whether the rates and outputs are affine in the states and inputs with constant coefficients
    (no time), read from the tape; None when the tape cannot tell (an algebraic loop, a function it
    does not hold, or a kink)."""
    tape = _tape_of(eqs)
    return None if tape is None else tape.affine()


def tape_linearization(
    eqs: StateEquations, values: Mapping[sympy.Symbol, float]
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
    """``A, B, C, D`` and the rates and outputs at the zero state and inputs, from the tape.

    The derivatives are by the inputs and their derivatives (the columns of
    ``B`` and ``D``). None when there is no tape or a value is not finite.
    """
    tape = _tape_of(eqs)
    if tape is None:
        return None
    program = tape.program("both")
    v = tape.template(values)
    v[: 1 + tape.n + tape.m] = 0.0
    with np.errstate(all="ignore"):
        program.values(v)
    derivative = tape.derivative("both")(v).toarray()
    rates = v[program.roots]
    if not (np.all(np.isfinite(derivative)) and np.all(np.isfinite(rates))):
        return None
    n = tape.n
    a, b = derivative[:n, :n], derivative[:n, n:]
    c, d = derivative[n:, :n], derivative[n:, n:]
    return a, b, c, d, rates[:n], rates[n:n + len(tape.outputs)]


@located
def numeric_model(eqs: StateEquations, parameters: Mapping[str, float] | None = None) -> NumericModel:
    """Compile the state equations of ``eqs`` with numeric parameter values.

    Equations of :data:`TAPE_STATES` states or more made of sums, products,
    powers and the elementary functions (with ``abs`` and ``sign``), without
    algebraic loops, are compiled on a tape: every distinct subexpression once, evaluated by a few numpy calls
    over all the rows, with a sparse Jacobian carried forward on the same
    tape (:func:`sparse_jacobian_of` gives it; ``jacobian`` gives it dense).
    A model of a thousand storages compiles in a fraction of a second. Other
    equations, and smaller models, are lambdified.

    Nonlinear algebraic loops without a closed form (``eqs.algebraic``) are
    solved by Newton iteration inside every call, started from zero each
    time, so a call never depends on the calls before it; the Jacobian is the
    total one, ``f_x - f_z g_z^{-1} g_x``.

    The model pickles as ``eqs`` and ``parameters``, and is compiled again
    when unpickled (in another process too).
    """
    values = parameter_values(eqs, parameters)
    given = {name: float(v) for name, v in (parameters or {}).items()}  # checked: finite numbers
    model = _numeric_model(eqs, values)
    label = (eqs.model.name, model.states, model.inputs)
    return NumericModel(
        states=model.states, inputs=model.inputs, outputs=model.outputs,
        rhs=checked(model.rhs, label, "rhs"),
        output=checked(model.output, label, "output"),
        jacobian=checked(model.jacobian, label, "jacobian"),
        origin=(numeric_model, (eqs, given or None)),
    )


def _numeric_model(eqs: StateEquations, values: Mapping[sympy.Symbol, float]) -> NumericModel:
    """The lambdified functions of ``eqs`` at the parameter ``values``, unchecked."""
    xs = list(eqs.state_symbols)
    us = list(eqs.input_symbols) + list(eqs.derivative_symbols)
    zs = list(eqs.algebraic)
    names = eqs.inputs + tuple(s.name for s in eqs.derivative_symbols)
    tape = _tape_of(eqs) if len(xs) >= TAPE_STATES else None
    if tape is not None:
        check = _DomainCheck(eqs, values, xs, us, lambda time, state, inputs: inputs)
        fast = _TapeFunctions(tape, values)
        return NumericModel(
            states=eqs.states, inputs=names, outputs=eqs.outputs,
            rhs=check.wrap(fast.rhs, [f"d({s})/dt" for s in eqs.states]),
            output=check.wrap(fast.output, list(eqs.outputs)),
            jacobian=_dense_and_sparse(fast),
        )
    jac = eqs.jacobians
    rhs = [e.xreplace(values) for e in eqs.rhs]
    ys = [e.xreplace(values) for e in eqs.output_rhs]
    n, k = len(xs), len(zs)
    if not zs:
        check = _DomainCheck(eqs, values, xs, us, lambda time, state, inputs: inputs)
        return NumericModel(
            states=eqs.states, inputs=names, outputs=eqs.outputs,
            rhs=check.wrap(_lambdify(rhs, TIME, xs, us, (n,)), [f"d({s})/dt" for s in eqs.states]),
            output=check.wrap(_lambdify(ys, TIME, xs, us, (len(ys),)), list(eqs.outputs)),
            jacobian=_sparse_jacobian(jac.A, values, xs, us),
        )
    gs = [g.xreplace(values) for g in eqs.residuals]
    uz = us + zs

    def block(matrix: sympy.ImmutableSparseMatrix) -> Callable[..., np.ndarray]:
        entries = [entry.xreplace(values) for row in matrix.tolist() for entry in row]
        return _lambdify(entries, TIME, xs, uz, matrix.shape)

    solver = _LoopSolver(_lambdify(gs, TIME, xs, uz, (k,)), block(jac.Gz), len(us), [z.name for z in zs])
    f, h = _lambdify(rhs, TIME, xs, uz, (n,)), _lambdify(ys, TIME, xs, uz, (len(ys),))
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

    check = _DomainCheck(eqs, values, xs, uz, joined)
    return NumericModel(
        states=eqs.states, inputs=names, outputs=eqs.outputs,
        rhs=check.wrap(with_loops(f), [f"d({s})/dt" for s in eqs.states]),
        output=check.wrap(with_loops(h), list(eqs.outputs)),
        jacobian=jacobian,
    )


def _dense_and_sparse(functions: _TapeFunctions) -> Callable[..., np.ndarray]:
    """The dense Jacobian of ``functions``, carrying the sparse one as its ``sparse`` attribute."""

    def jacobian(time: float, state: np.ndarray, inputs: np.ndarray | None = None) -> np.ndarray:
        return functions.jacobian(time, state, inputs)

    jacobian.sparse = functions.sparse_jacobian  # type: ignore[attr-defined]
    return jacobian


def sparse_jacobian_of(model: NumericModel) -> Callable[..., Any] | None:
    """``model``'s Jacobian as ``f(t, x, u) -> scipy.sparse`` matrix, unchecked, if it has one.

    Models compiled on a tape have one; the others (lambdified, of one's own
    callables, with algebraic loops) give None.
    """
    return getattr(unchecked(model.jacobian), "sparse", None)


_SINGULAR = 1e-9  # a denominator this small, relative to its terms, is zero to rounding


def _scale(denominator: sympy.Expr) -> sympy.Expr:
    """The size of ``denominator``'s terms, against which its value is judged to vanish."""
    return sympy.Add(*(sympy.Abs(term) for term in sympy.Add.make_args(denominator)))


class _DomainCheck:
    """Refuses a non-finite result, naming the law that left its domain when there is one."""

    def __init__(
        self,
        eqs: StateEquations,
        values: Mapping[sympy.Basic, float],
        xs: Sequence[sympy.Symbol],
        us: Sequence[sympy.Symbol],
        point: Callable[[float, np.ndarray, np.ndarray | None], np.ndarray | None],
    ) -> None:
        self.guards = eqs.domains
        self.model = eqs.model.name
        self._arguments = [g.argument.xreplace(values) for g in self.guards]
        self._xs, self._us, self._point = list(xs), list(us), point
        self._evaluate: Callable[..., np.ndarray] | None = None
        self._denominators = [(d.xreplace(values), _scale(d).xreplace(values)) for d in eqs.singular_where]
        self._singular: Callable[..., np.ndarray] | None = None

    def wrap(self, function: Callable[..., np.ndarray], rows: Sequence[str]) -> Callable[..., np.ndarray]:
        guarded, singular = bool(self.guards), bool(self._denominators)
        if not (guarded or singular):
            return self._wrap_plain(function, rows)

        def call(time: float, state: np.ndarray, inputs: np.ndarray | None = None) -> np.ndarray:
            if singular:
                self.refuse_singular(time, state, inputs)
            if guarded:
                with np.errstate(invalid="ignore"):  # a NaN from a law is reported by name below
                    result = function(time, state, inputs)
            else:
                result = function(time, state, inputs)
            if _all_finite(result):
                return result
            raise self.error(time, state, inputs, result, rows)

        return call

    def _wrap_plain(self, function: Callable[..., np.ndarray], rows: Sequence[str]) -> Callable[..., np.ndarray]:
        """:meth:`wrap` for equations without laws that may leave their domain and without singular points."""

        isfinite, summed = math.isfinite, len(rows) <= _SUMMED

        def call(time: float, state: np.ndarray, inputs: np.ndarray | None = None) -> np.ndarray:
            result = function(time, state, inputs)
            if (summed and isfinite(sum(result.tolist()))) or _all_finite(result):  # see _all_finite
                return result
            raise self.error(time, state, inputs, result, rows)

        return call

    def refuse_singular(self, time: float, state: np.ndarray, inputs: np.ndarray | None) -> None:
        """Raise where a denominator of ``eqs.singular_where`` is zero to rounding.

        There the equations are 0/0 in floating point: finite, and wrong.
        """
        if self._singular is None:
            self._singular = _lambdify(
                [d for d, _ in self._denominators] + [s for _, s in self._denominators],
                TIME, self._xs, self._us, (2, len(self._denominators)),
            )
        with np.errstate(all="ignore"):
            values, scales = self._singular(time, state, self._point(time, state, inputs))
        for (denominator, _), value, scale in zip(self._denominators, values, scales):
            if abs(value) <= _SINGULAR * max(1.0, abs(scale)):
                raise DomainError(
                    f"model {self.model!r}: the state equations are singular at t = {time:.6g} "
                    f"(state {np.asarray(state, dtype=float).reshape(-1).tolist()}): they divide by "
                    f"{sympy.sstr(denominator)} = {value:.3g}; another choice of integral storages "
                    "(prefer=) may avoid it (see the report of the equations)",
                    time=time, value=float(value),
                )

    def error(
        self, time: float, state: np.ndarray, inputs: np.ndarray | None, result: np.ndarray, rows: Sequence[str]
    ) -> DomainError:
        where = f"at t = {time:.6g} (state {np.asarray(state, dtype=float).reshape(-1).tolist()})"
        for guard, value in zip(self.guards, self._argument_values(time, state, inputs)):
            if math.isfinite(value) and not guard.holds(value):
                origin = guard.origin
                return DomainError(
                    f"model {self.model!r}: {guard.describe(value, ' ' + where)}",
                    element=origin.element if origin else "", law=origin.law if origin else "",
                    value=value, time=time,
                )
        bad = [name for name, v in zip(rows, np.asarray(result).reshape(-1)) if not math.isfinite(v)]
        return DomainError(
            f"model {self.model!r}: {', '.join(bad)} is not finite {where}: the equations divide by "
            "zero or overflow there", time=time,
        )

    def _argument_values(self, time: float, state: np.ndarray, inputs: np.ndarray | None) -> list[float]:
        if not self.guards:
            return []
        if self._evaluate is None:
            self._evaluate = _lambdify(self._arguments, TIME, self._xs, self._us, (len(self._arguments),))
        with np.errstate(all="ignore"):
            try:
                point = self._point(time, state, inputs)
            except AlgebraicLoopError:
                return [math.nan] * len(self.guards)
            return [float(v) for v in self._evaluate(time, state, point)]


def _sparse_jacobian(
    matrix: sympy.ImmutableSparseMatrix,
    values: Mapping[sympy.Symbol, float],
    xs: Sequence[sympy.Symbol],
    us: Sequence[sympy.Symbol],
) -> Callable[..., np.ndarray]:
    """``d(rhs)/dx`` as a dense array, from the nonzero entries of the symbolic Jacobian."""
    places = sorted(matrix.todok().items())
    entries = [entry.xreplace(values) for _, entry in places]
    function = _lambdify(entries, TIME, xs, us, (len(entries),))
    rows = np.array([i for (i, _), _ in places], dtype=int)
    cols = np.array([j for (_, j), _ in places], dtype=int)
    n = len(xs)

    def jacobian(time: float, state: np.ndarray, inputs: np.ndarray | None = None) -> np.ndarray:
        out = np.zeros((n, n))
        if entries:
            out[rows, cols] = function(time, state, inputs)
        return out

    return jacobian


class _LoopSolver:
    """Newton iteration for the unknowns of nonlinear algebraic loops.

    It keeps no state between calls: every solve starts from the same guess
    (zero, or the ``guess`` given), so results depend only on the arguments.
    """

    def __init__(
        self,
        residual: Callable[..., np.ndarray],
        jacobian: Callable[..., np.ndarray],
        m: int,
        names: Sequence[str],
        max_iterations: int = 50,
    ) -> None:
        self.residual, self.jacobian, self.m = residual, jacobian, m
        self.names = tuple(names)
        self.max_iterations = max_iterations

    def inputs(self, inputs: np.ndarray | None) -> np.ndarray:
        if inputs is None or self.m == 0:
            return np.zeros(self.m)
        return np.asarray(inputs, float).reshape(-1)[: self.m]

    def solve(
        self, time: float, state: np.ndarray, inputs: np.ndarray, guess: np.ndarray | None = None
    ) -> np.ndarray:
        """The unknowns at ``(time, state, inputs)``: damped Newton, then bracketing for one unknown."""
        z = np.zeros(len(self.names)) if guess is None else np.array(guess, dtype=float)
        found, residual = self._newton(time, state, inputs, z)
        if found is not None:
            return found
        if len(self.names) == 1:
            bracketed = self._bracketed(time, state, inputs, float(z[0]))
            if bracketed is not None:
                return bracketed
        raise AlgebraicLoopError(
            f"the nonlinear equations for {', '.join(self.names)} have no solution found at "
            f"t = {time:.6g} (state {np.asarray(state).reshape(-1).tolist()}): damped Newton "
            f"stopped with residual {residual:.3g}"
            + ("; no sign change was found to bracket a root" if len(self.names) == 1 else ""),
            list(self.names),
        )

    def _residual(self, time: float, state: np.ndarray, inputs: np.ndarray, z: np.ndarray) -> np.ndarray:
        with np.errstate(all="ignore"):
            return np.asarray(self.residual(time, state, np.concatenate([inputs, z])), dtype=complex)

    def _newton(
        self, time: float, state: np.ndarray, inputs: np.ndarray, z: np.ndarray
    ) -> tuple[np.ndarray | None, float]:
        """Newton steps cut back until the residual is finite, real and smaller."""
        r = self._residual(time, state, inputs, z)
        norm = _norm(r)
        for _ in range(self.max_iterations):
            if not math.isfinite(norm):
                return None, norm
            with np.errstate(all="ignore"):
                slope = self.jacobian(time, state, np.concatenate([inputs, z]))
            if not np.all(np.isfinite(slope)):
                return None, norm
            step = np.linalg.lstsq(slope, -r.real, rcond=None)[0]
            scale = 1.0
            for _ in range(30):
                trial = z + scale * step
                r_trial = self._residual(time, state, inputs, trial)
                norm_trial = _norm(r_trial)
                if math.isfinite(norm_trial) and norm_trial < max(norm, 1e-300) * (1.0 - 1e-4 * scale):
                    break
                scale /= 2.0
            else:
                return (z, norm) if norm <= 1e-12 else (None, norm)
            z, r, norm = trial, r_trial, norm_trial
            if np.linalg.norm(scale * step) <= 1e-12 * (1.0 + np.linalg.norm(z)) or norm == 0.0:
                return z, norm
        return None, norm

    def _bracketed(self, time: float, state: np.ndarray, inputs: np.ndarray, start: float) -> np.ndarray | None:
        """A root of a single unknown between two points where the residual changes sign."""
        from scipy.optimize import brentq

        def g(value: float) -> float:
            r = self._residual(time, state, inputs, np.array([value]))[0]
            return float(r.real) if abs(r.imag) <= 1e-12 * max(1.0, abs(r.real)) else math.nan

        width = 1.0
        low = high = start
        g_low = g_high = g(start)
        for _ in range(200):
            low, high = start - width, start + width
            g_low, g_high = g(low), g(high)
            if math.isfinite(g_low) and math.isfinite(g_high) and g_low * g_high <= 0.0:
                return np.array([brentq(g, low, high, xtol=1e-14, rtol=1e-15, maxiter=500)])
            width *= 2.0
            if width > 1e150:
                break
        return None


def _norm(r: np.ndarray) -> float:
    """The residual's size; infinite when any entry is not finite or not real."""
    if not np.all(np.isfinite(r)) or np.any(np.abs(r.imag) > 1e-12 * np.maximum(1.0, np.abs(r.real))):
        return math.inf
    return float(np.linalg.norm(r.real))


# -- compiled once, re-parameterised per run --------------------------------------------------------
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
        import dataclasses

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
        compiled = _numeric_model(widened, {})
        self._rhs, self._output, self._jacobian = compiled.rhs, compiled.output, compiled.jacobian
        self.inputs: tuple[str, ...] = eqs.inputs + tuple(s.name for s in eqs.derivative_symbols)
        self._label = (eqs.model.name, eqs.states, self.inputs)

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
        return NumericModel(
            states=eqs.states, inputs=self.inputs, outputs=eqs.outputs,
            rhs=checked(rhs, self._label, "rhs"),
            output=checked(output, self._label, "output"),
            jacobian=checked(jacobian, self._label, "jacobian"),
            origin=(_parametric_numeric, (eqs, kept or None)),
        )

    def __repr__(self) -> str:
        return f"ParametricModel({self.eqs.model.name!r}, parameters={list(self.parameters)})"


_PARAMETRIC: dict[int, tuple[Any, ParametricModel]] = {}
_PARAMETRIC_LOCK = threading.Lock()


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
    key = id(eqs)
    with _PARAMETRIC_LOCK:
        entry = _PARAMETRIC.get(key)
        if entry is not None and entry[0]() is eqs:
            return entry[1]
    model = ParametricModel(eqs)
    with _PARAMETRIC_LOCK:
        entry = _PARAMETRIC.get(key)
        if entry is not None and entry[0]() is eqs:
            return entry[1]
        _PARAMETRIC[key] = (weakref.ref(eqs), model)
        weakref.finalize(eqs, _PARAMETRIC.pop, key, None)
    return model


def _parametric_numeric(eqs: StateEquations, given: Mapping[str, float] | None) -> NumericModel:
    """The model at ``given``, from the compiled copy of this process (how such a model unpickles)."""
    return parametric_model(eqs).at(given)
