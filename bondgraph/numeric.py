"""Numbers out of symbolic state equations: linear systems and lambdified models."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import sympy

from .derive.derivatives import at_kink, kink_note, kinks
from .elements import Element
from .errors import AlgebraicLoopError, DomainError, ParameterError
from .expr import TIME
from .linear import LinearSystem

if TYPE_CHECKING:
    from .derive.equations import StateEquations

__all__ = ["NumericModel", "linearize", "numeric_model", "parameter_values"]


def parameter_values(
    eqs: StateEquations, overrides: Mapping[str, float] | None = None
) -> dict[sympy.Symbol, float]:
    """Numeric values of every parameter of ``eqs``; raises if any is missing."""
    overrides = dict(overrides or {})
    values: dict[sympy.Symbol, float] = {}
    missing, bad = [], []
    for symbol, value in eqs.parameters.items():
        chosen = overrides.pop(symbol.name, value)
        if chosen is None:
            missing.append(symbol.name)
        elif not isinstance(chosen, (int, float)) or not math.isfinite(chosen):
            bad.append(f"{symbol.name}={chosen!r}")
        else:
            values[symbol] = float(chosen)
    if overrides:
        bad.extend(f"{name} (not a parameter of this model)" for name in overrides)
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
    try:
        number = complex(sympy.sympify(value).evalf())
    except (TypeError, ValueError, OverflowError):
        return None
    if number.imag != 0.0 or not math.isfinite(number.real):
        return None
    return number.real


def bad_element_value(element: Element, value: float) -> str | None:
    """Why ``value`` cannot be the parameter of a storage or resistor, or None if it can.

    A capacitance or inertia must be positive; a resistance must not be
    negative (0 is no friction). An active element is written as a law.
    """
    if element.spec.is_storage and not value > 0.0:
        return f"element {element.name!r} ({element.kind}): expected a positive value, found {value:g}"
    if element.spec.is_resistor and not value >= 0.0:
        return (
            f"element {element.name!r} ({element.kind}): expected a resistance of 0 or more, found {value:g} "
            "(write an active element as a law, e.g. law: \"-R*f\")"
        )
    return None


def _check_element_values(eqs: StateEquations, values: Mapping[sympy.Symbol, float]) -> None:
    """Capacitances, inertias and resistances must be positive: refuse any other by name."""
    problems, names = [], []
    for name, expression in eqs.element_values.items():
        value = sympy.sympify(sympy.sympify(expression).xreplace(values))
        if not value.is_number:
            continue
        element = eqs.model.element(name)
        number = finite_float(value)
        if number is None:
            problems.append(
                f"element {name!r} ({element.kind}): its value {element.parameter!r} is not a finite "
                f"number with these parameters (found {sympy.sstr(value.evalf(6))})"
            )
            names.append(name)
            continue
        problem = bad_element_value(element, number)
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
    at = dict(at or {})
    point: dict[sympy.Symbol, float] = {}
    by_name = {s.name: s for s in (*eqs.state_symbols, *eqs.input_symbols, *extra_inputs)}
    unknown = [k for k in at if k not in by_name and k != "t"]
    if unknown:
        raise ParameterError(
            f"operating point: {', '.join(unknown)} are not states or inputs; "
            f"expected some of {', '.join(by_name)}",
            unknown,
        )
    for name, symbol in by_name.items():
        value = float(at.get(name, 0.0))
        if not math.isfinite(value):
            raise ParameterError(f"operating point: {name} must be finite, found {value}", [name])
        point[symbol] = value
    point[TIME] = float(at.get("t", 0.0))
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


def _difference(
    row: sympy.Expr, column: sympy.Symbol, at: Mapping[sympy.Basic, float], where: str, notes: list[str]
) -> float:
    x0 = float(at[column])
    step = 1e-6 * (1.0 + abs(x0))

    def value(x: float) -> float | None:
        number = complex(sympy.sympify(row.xreplace({**at, column: x})).evalf())
        return number.real if math.isfinite(abs(number)) and number.imag == 0.0 else None

    centre, ahead, behind = value(x0), value(x0 + step), value(x0 - step)
    if centre is not None and ahead is not None and behind is not None:
        slope, how = (ahead - behind) / (2 * step), "a central difference"
    elif centre is not None and ahead is not None:
        slope, how = (ahead - centre) / step, "a forward difference (the row is not defined below)"
    elif centre is not None and behind is not None:
        slope, how = (centre - behind) / step, "a backward difference (the row is not defined above)"
    else:
        return _to_float(sympy.nan, where)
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
        If a parameter has no value, or a value is not finite.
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
    """Lambdified state equations.

    Attributes
    ----------
    states, inputs, outputs : tuple of str
    rhs : callable
        ``rhs(t, x, u) -> dx/dt`` (numpy arrays).
    output : callable
        ``output(t, x, u) -> y``.
    jacobian : callable
        ``jacobian(t, x, u) -> d(dx/dt)/dx``, for implicit solvers.

    Each callable is a pure function of its arguments: two calls with the
    same ``t, x, u`` give the same result, whatever was called before.
    """

    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    rhs: Callable[[float, np.ndarray, np.ndarray], np.ndarray]
    output: Callable[[float, np.ndarray, np.ndarray], np.ndarray]
    jacobian: Callable[[float, np.ndarray, np.ndarray], np.ndarray]

    def __repr__(self) -> str:
        return f"NumericModel(states={list(self.states)}, inputs={list(self.inputs)})"


def _lambdify(exprs: Sequence[sympy.Expr], t: sympy.Symbol, xs: Sequence[sympy.Symbol],
              us: Sequence[sympy.Symbol], shape: tuple[int, ...]) -> Callable[..., np.ndarray]:
    x = sympy.MatrixSymbol("x", len(xs), 1)
    u = sympy.MatrixSymbol("u", max(len(us), 1), 1)
    mapping: dict[sympy.Basic, sympy.Basic] = {s: x[i, 0] for i, s in enumerate(xs)}
    mapping.update({s: u[i, 0] for i, s in enumerate(us)})
    body = [sympy.sympify(e).xreplace(mapping) for e in exprs]
    function: Any = sympy.lambdify((t, x, u), body, modules="numpy", cse=True)

    def call(time: float, state: np.ndarray, inputs: np.ndarray | None = None) -> np.ndarray:
        xv = np.asarray(state, dtype=float).reshape(-1, 1)
        if inputs is None or len(us) == 0:
            uv = np.zeros((max(len(us), 1), 1))
        else:
            uv = np.asarray(inputs, float).reshape(-1, 1)
        result = function(time, xv, uv)
        return np.array(result, dtype=float).reshape(shape)

    return call


def numeric_model(eqs: StateEquations, parameters: Mapping[str, float] | None = None) -> NumericModel:
    """Lambdify the state equations of ``eqs`` with numeric parameter values.

    Nonlinear algebraic loops without a closed form (``eqs.algebraic``) are
    solved by Newton iteration inside every call, started from zero each
    time, so a call never depends on the calls before it; the Jacobian is the
    total one, ``f_x - f_z g_z^{-1} g_x``.
    """
    values = parameter_values(eqs, parameters)
    jac = eqs.jacobians
    xs = list(eqs.state_symbols)
    us = list(eqs.input_symbols) + list(eqs.derivative_symbols)
    zs = list(eqs.algebraic)
    rhs = [e.xreplace(values) for e in eqs.rhs]
    ys = [e.xreplace(values) for e in eqs.output_rhs]
    n, k = len(xs), len(zs)
    names = eqs.inputs + tuple(s.name for s in eqs.derivative_symbols)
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

        def call(time: float, state: np.ndarray, inputs: np.ndarray | None = None) -> np.ndarray:
            if singular:
                self.refuse_singular(time, state, inputs)
            if guarded:
                with np.errstate(invalid="ignore"):  # a NaN from a law is reported by name below
                    result = function(time, state, inputs)
            else:
                result = function(time, state, inputs)
            if np.isfinite(result).all():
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
                    "(prefer=) may avoid it (see eqs.report())",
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
