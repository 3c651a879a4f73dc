"""Parameter sensitivities of a bond graph's response: local (forward equations) and global (Sobol).

:func:`sensitivity` integrates the forward sensitivity equations derived
symbolically from the state equations ``dx/dt = f(x, u, p)``, ``y = g(x, u, p)``:
``S = dx/dp`` obeys ``dS/dt = (df/dx) S + df/dp`` with ``S(0) = 0`` (the initial
state does not depend on the parameters), and the outputs' sensitivities are
``dy/dp = (dg/dx) S + dg/dp``. The augmented system is lambdified once and
integrated with :func:`scipy.integrate.solve_ivp` at tight tolerances.

:func:`sobol` estimates first-order and total Sobol indices of one output at
one time over boxes of parameter values, with SALib (an optional dependency).

The compiled system (:class:`Compiled`) keeps the chosen parameters as
arguments, so that a fit or a study solves it again at other values without
lambdifying anything again.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import sympy

from ..checks import (
    check_end_time,
    check_integer,
    check_matrix,
    check_names,
    check_numbers,
    check_real,
    check_times,
    describe,
    is_real,
    refusal,
)
from ..derive.equations import StateEquations, jacobian
from ..errors import BondGraphError, ModelError, ParameterError
from ..numeric.compiled import lambdified
from ..numeric.exact import linear_response, modes
from ..numeric.values import check_equations, parameter_values
from ..simulation.budget import (
    FLOAT,
    MAX_MEMORY,
    STEP_OVERHEAD,
    TIME_OVERHEAD,
    Budget,
    StepsExceededError,
    integrate,
    refuse_memory,
    steps_error,
)

if TYPE_CHECKING:
    import xarray

__all__ = ["Compiled", "Sensitivity", "SobolIndices", "compile_sensitivities", "sensitivity", "sobol", "sobol_bytes"]

DEFAULT_RTOL = 1e-10
DEFAULT_METHOD = "LSODA"  # switches between Adams and BDF: tilt-like stiff models and conservative ones alike
_REPORT_POINTS = 501
_METHODS = ("LSODA", "DOP853", "RK45", "RK23", "Radau", "BDF")
_IMPLICIT = ("Radau", "BDF", "LSODA")
_MATRICES = 6 * FLOAT  # bytes per element of an implicit solver's matrices (see simulation.solvers)
_BOOTSTRAP = 100  # SALib's resamples of the Sobol indices
_BOOTSTRAP_BYTES = 8 * FLOAT * _BOOTSTRAP  # per base sample: the resample index and 7 arrays drawn with it


# -- checks shared with the fit ---------------------------------------------------------------------
def check_sensitivity_model(eqs: object, where: str) -> StateEquations:
    """``eqs`` if its sensitivities can be derived here; else a ModelError that says why."""
    check_equations(eqs, linear=False)
    assert isinstance(eqs, StateEquations)
    if eqs.algebraic:
        raise ModelError(
            f"{where}: model {eqs.model.name!r} has implicit algebraic loops in "
            f"{', '.join(map(str, eqs.algebraic))} (solved by Newton iteration): their sensitivities "
            "are not derived; break the loop with a storage or give the law a closed-form inverse"
        )
    if eqs.input_derivatives:
        raise ModelError(
            f"{where}: model {eqs.model.name!r} needs the time derivative of input(s) "
            f"{', '.join(eqs.input_derivatives)} (a storage in derivative causality); its sensitivities "
            "are not derived: make that storage integral (add a compliance or a resistance)"
        )
    return eqs


def parameter_symbols(
    eqs: StateEquations, names: object, where: str, argument: str = "names"
) -> tuple[sympy.Symbol, ...]:
    """The symbols of the parameters ``names`` (the caller's argument ``argument``), each a parameter of ``eqs``."""
    wanted = check_names(names, f"{where}: {argument}")
    by_name = {s.name: s for s in eqs.parameters}
    unknown = [n for n in wanted if n not in by_name]
    if unknown:
        raise ParameterError(
            f"{where}: {', '.join(unknown)} {'is' if len(unknown) == 1 else 'are'} not a parameter of model "
            f"{eqs.model.name!r}; expected some of {', '.join(sorted(by_name)) or '(none)'}",
            unknown,
        )
    twice = sorted({n for n in wanted if wanted.count(n) > 1})
    if twice:
        raise ParameterError(f"{where}: parameter(s) {', '.join(twice)} given more than once", twice)
    if not wanted:
        raise ParameterError(f"{where}: {argument}: expected at least one parameter name, found none",
                             [argument])
    return tuple(by_name[n] for n in wanted)


def output_rows(eqs: StateEquations, outputs: object, where: str) -> tuple[str, ...]:
    """The outputs asked for (default all of ``eqs.outputs``), each an output of ``eqs``."""
    if outputs is None:
        return tuple(eqs.outputs)
    names = (outputs,) if isinstance(outputs, str) else check_names(outputs, f"{where}: outputs")
    unknown = [n for n in names if n not in eqs.outputs]
    if unknown:
        raise ModelError(
            f"{where}: {', '.join(unknown)} {'is' if len(unknown) == 1 else 'are'} not an output of model "
            f"{eqs.model.name!r}; its outputs are {', '.join(eqs.outputs) or '(none)'} (derive the equations "
            "with outputs=[...] to add others)"
        )
    return tuple(names)


# -- the compiled augmented system -------------------------------------------------------------------
def _rows(
    rows: Sequence[sympy.Expr], xs: Sequence[sympy.Symbol], us: Sequence[sympy.Symbol], ps: Sequence[sympy.Symbol]
) -> Callable[..., np.ndarray]:
    """``function(t, x, u, p)`` of the flat ``rows``."""
    return lambdified(rows, xs, us, (len(rows),), ps)


def _dense(matrix: sympy.MatrixBase) -> list[sympy.Expr]:
    return [matrix[i, j] for i in range(matrix.shape[0]) for j in range(matrix.shape[1])]


@dataclass(frozen=True, eq=False)
class Compiled:
    """The augmented state equations of ``eqs`` with the chosen parameters left as arguments.

    Attributes
    ----------
    eqs : StateEquations
    parameters : tuple of str
        The parameters by which the sensitivities are taken, in the order of ``p``.
    outputs : tuple of str
    fixed : mapping of sympy.Symbol to float
        The values of the other parameters.
    nominal : numpy.ndarray
        The values of the chosen parameters (the model's own, or those given).
    """

    eqs: StateEquations
    parameters: tuple[str, ...]
    outputs: tuple[str, ...]
    fixed: Mapping[sympy.Symbol, float]
    nominal: np.ndarray
    _functions: dict[str, Callable[..., np.ndarray]] = field(repr=False)

    @property
    def shape(self) -> tuple[int, int, int]:
        """``(n_x, n_p, n_y)``."""
        return len(self.eqs.states), len(self.parameters), len(self.outputs)

    def solve_bytes(self, times: int, *, sensitivities: bool = True, method: str | None = None) -> float:
        """An upper estimate of the bytes of one :meth:`solve` at ``times`` report times.

        The solver's solution of the augmented state ``z = [x, S]`` and its
        reshaped copy, the outputs and their sensitivities, the read-only
        copies of the result, the small arrays of each time, and an implicit
        solver's ``len(z) x len(z)`` matrices.
        """
        n, k, m = self.shape
        size = n + (n * k if sensitivities else 0)
        numbers = 2 * size + 1 + n + 2 * m * (1 + (k if sensitivities else 0))
        matrices = _MATRICES * size * size if (method or DEFAULT_METHOD) in _IMPLICIT else 0
        return float(times) * (FLOAT * numbers + TIME_OVERHEAD) + matrices

    def _describe(self, times: int, sensitivities: bool) -> str:
        n, k, m = self.shape
        what = f"{n} states x {k} parameters and {m} outputs" if sensitivities else f"{n} states and {m} outputs"
        return f"model {self.eqs.model.name!r}: the sensitivity equations ({what}) at {times} report times"

    def values(self, p: np.ndarray) -> dict[str, float]:
        """All parameter values by name, the chosen ones at ``p``."""
        out = {s.name: v for s, v in self.fixed.items()}
        out.update(zip(self.parameters, (float(v) for v in p), strict=True))
        return out

    def check_values(self, p: np.ndarray, where: str) -> None:
        """Refuse values that make a capacitance, an inertia or a resistance out of range (by name)."""
        try:
            parameter_values(self.eqs, self.values(p))
        except ParameterError as error:
            raise ParameterError(f"{where}: {error.message}", error.names, element=error.element) from None

    def solve(
        self,
        p: np.ndarray,
        times: np.ndarray | None,
        span: tuple[float, float],
        x0: np.ndarray,
        inputs: Callable[[float], np.ndarray],
        *,
        sensitivities: bool = True,
        rtol: float = DEFAULT_RTOL,
        atol: float | np.ndarray | None = None,
        method: str | None = None,
        s0: np.ndarray | None = None,
        tolerances: dict[str, Any] | None = None,
        budget: Budget | None = None,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, np.ndarray, np.ndarray | None, str]:
        """``t, x, S, y, dy`` (``S``, ``dy`` None without ``sensitivities``) and the method used.

        Shapes: ``x (n_t, n_x)``, ``S (n_t, n_x, n_p)``, ``y (n_t, n_y)``, ``dy (n_t, n_y, n_p)``.
        Without ``atol``, each component's absolute tolerance follows its own scale, read from a
        coarse solve first; a ``tolerances`` dict keeps it for the next solves (the runs of a study).
        The solve is refused past ``budget``'s memory (:meth:`solve_bytes`) before it starts, and
        stopped at its ``max_steps`` (a :class:`~bondgraph.errors.BudgetError` either way).
        """
        budget = budget or Budget()
        n, k, m = self.shape
        f, fx, dyn = self._functions["f"], self._functions["fx"], self._functions["dyn"]
        fpx = self._functions["fpx"]
        p = np.asarray(p, dtype=float)
        start, end = span
        size = n + (n * k if sensitivities else 0)
        start_s = np.zeros(n * k) if s0 is None else np.asarray(s0, dtype=float).reshape(-1)
        z0 = np.concatenate([x0, start_s]) if sensitivities else np.array(x0, dtype=float)

        def rate(time: float, z: np.ndarray) -> np.ndarray:
            u = inputs(time)
            x = z[:n]
            if not sensitivities:
                return f(time, x, u, p)
            values = dyn(time, x, u, p)
            ds = values[n:n + n * n].reshape(n, n) @ z[n:].reshape(n, k) + values[n + n * n:].reshape(n, k)
            return np.concatenate([values[:n], ds.reshape(-1)])

        def jac(time: float, z: np.ndarray) -> np.ndarray:
            # Exact for a model linear in the states; else it leaves out d(df/dx)/dx S (the iteration
            # of the implicit solver converges with it all the same, and the error estimate is exact).
            u = inputs(time)
            x = z[:n]
            a = fx(time, x, u, p).reshape(n, n)
            if not sensitivities:
                return a
            out = np.zeros((size, size))
            out[:n, :n] = a
            out[n:, :n] = fpx(time, x, u, p).reshape(n, k, n).reshape(n * k, n)
            out[n:, n:] = np.kron(a, np.eye(k))
            return out

        method = method or DEFAULT_METHOD
        count = 0 if times is None else int(np.size(times))
        needed = self.solve_bytes(count, sensitivities=sensitivities, method=method)
        refuse_memory(needed, budget.max_memory, self._describe(count, sensitivities), "give fewer report times")
        matrices = _MATRICES * size * size if method in _IMPLICIT else 0.0
        # Without report times every step is kept: its row of the result, and the solver's record of it.
        step = self.solve_bytes(1, sensitivities=sensitivities, method="RK45") + STEP_OVERHEAD
        kept = 0.0 if times is not None else step
        tolerance = atol
        if tolerance is None and tolerances is not None:
            tolerance = tolerances.get("atol")
        try:
            if tolerance is None:
                coarse = budget.keeping(matrices, FLOAT * size + STEP_OVERHEAD)  # it keeps its steps
                tolerance = self._atol(rate, z0, start, end, rtol, method, jac, coarse)
                if tolerances is not None:
                    tolerances["atol"] = tolerance
            options: dict[str, Any] = {"rtol": rtol, "atol": tolerance, "t_eval": times}
            if method in _IMPLICIT:
                options["jac"] = jac
            with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
                solution = integrate(rate, (start, end), z0, method, budget.keeping(needed, kept), **options)
        except StepsExceededError as stop:
            where = f"model {self.eqs.model.name!r} (its sensitivity equations)"
            raise steps_error(stop, where, method, (start, end), self.eqs.states) from None
        if solution.status < 0 or not np.all(np.isfinite(solution.y)):
            raise BondGraphError(
                f"model {self.eqs.model.name!r}: the sensitivity equations could not be integrated over "
                f"[{start:g}, {end:g}] ({method}): {solution.message}"
            )
        t = solution.t
        x = solution.y[:n].T
        s_all = solution.y[n:].T.reshape(len(t), n, k) if sensitivities else None
        y = np.empty((len(t), m))
        dy = np.empty((len(t), m, k)) if sensitivities else None
        g, out = self._functions["g"], self._functions["out"]
        for i, time in enumerate(t):
            u = inputs(time)
            if dy is None or s_all is None:
                y[i] = g(time, x[i], u, p)
                continue
            values = out(time, x[i], u, p)
            y[i] = values[:m]
            dy[i] = values[m:m + m * n].reshape(m, n) @ s_all[i] + values[m + m * n:].reshape(m, k)
        return t, x, s_all, y, dy, method

    @staticmethod
    def _atol(
        rate: Callable[[float, np.ndarray], np.ndarray], z0: np.ndarray, start: float, end: float,
        rtol: float, method: str, jac: Callable[..., np.ndarray], budget: Budget,
    ) -> np.ndarray:
        """Each component's own scale, from a coarse solve: states and sensitivities differ by decades."""
        options: dict[str, Any] = {"rtol": 1e-6, "atol": 1e-12 * (1.0 + np.abs(z0))}
        if method in _IMPLICIT:
            options["jac"] = jac
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            coarse = integrate(rate, (start, end), z0, method, budget, **options)
        scale = np.max(np.abs(coarse.y), axis=1) if coarse.y.size else np.abs(z0)
        scale = np.where(np.isfinite(scale), scale, 1.0)
        top = float(np.max(scale, initial=0.0)) or 1.0
        return np.asarray(1e-4 * rtol * np.maximum(scale, 1e-12 * top), dtype=float)


def compile_sensitivities(
    eqs: StateEquations,
    parameters: Sequence[str],
    outputs: Sequence[str] | None = None,
    values: Mapping[str, float] | None = None,
    *,
    where: str = "sensitivity",
) -> Compiled:
    """The augmented system of ``eqs`` for ``parameters`` (names), lambdified once.

    ``values`` replace the model's parameter values (the chosen parameters'
    as the nominal point, the others as fixed). Every check is done here,
    before anything is integrated.
    """
    eqs = check_sensitivity_model(eqs, where)
    ps = parameter_symbols(eqs, parameters, where)
    rows = output_rows(eqs, outputs, where)
    given = check_numbers(values, f"{where}: parameters", [s.name for s in eqs.parameters], "parameters of the model")
    missing = [s.name for s, v in eqs.parameters.items() if v is None and s.name not in given]
    if missing:
        raise ParameterError(
            f"{where}: model {eqs.model.name!r}: no value for parameter(s) {', '.join(missing)}; "
            "give them in parameters={name: number}",
            missing,
        )
    all_values = parameter_values(eqs, given)  # refuses negative resistances and the like, by name
    chosen = set(ps)
    fixed = {s: v for s, v in all_values.items() if s not in chosen}
    nominal = np.array([all_values[s] for s in ps], dtype=float)
    xs, us = list(eqs.state_symbols), list(eqs.input_symbols)
    rhs = [e.xreplace(fixed) for e in eqs.rhs]
    ys = [eqs.output(name).xreplace(fixed) for name in rows]
    fx = sympy.Matrix(jacobian(rhs, xs))
    fp = sympy.Matrix(jacobian(rhs, ps))
    gx = sympy.Matrix(jacobian(ys, xs))
    gp = sympy.Matrix(jacobian(ys, ps))
    fpx = jacobian(_dense(fp), xs)  # d(df/dp)/dx, row-major (n*k) x n
    functions = {
        "f": _rows(rhs, xs, us, ps),
        "fx": _rows(_dense(fx), xs, us, ps),
        "dyn": _rows([*rhs, *_dense(fx), *_dense(fp)], xs, us, ps),  # f, df/dx, df/dp in one call
        "fpx": _rows(_dense(sympy.Matrix(fpx)), xs, us, ps),
        "g": _rows(ys, xs, us, ps),
        "out": _rows([*ys, *_dense(gx), *_dense(gp)], xs, us, ps),
    }
    return Compiled(eqs, tuple(s.name for s in ps), rows, fixed, nominal, functions)


def time_span(t: object, where: str, max_memory: float = MAX_MEMORY) -> tuple[tuple[float, float], np.ndarray]:
    """The span and the report times of ``t``: an end time (501 equally spaced times from 0) or times.

    Times too many for ``max_memory`` (even one number each) are refused before they are read.
    """
    if is_real(t) or (isinstance(t, np.ndarray) and t.ndim == 0):
        end = check_end_time(t, f"{where}: t")
        return (0.0, end), np.linspace(0.0, end, _REPORT_POINTS)
    if t is None or isinstance(t, (str, bytes, Mapping)):
        raise ParameterError(
            f"{where}: t: expected a positive end time or at least 2 increasing times, found {describe(t)}", ["t"]
        )
    count = t.size if isinstance(t, np.ndarray) else (len(t) if hasattr(t, "__len__") else 1)
    refuse_memory(2 * FLOAT * count, max_memory, f"{where}: t: the {count} report times", "give fewer report times")
    times = check_times(t, f"{where}: t", expected="a positive end time or at least 2 finite, increasing times")
    return (float(times[0]), float(times[-1])), times


# -- the result -------------------------------------------------------------------------------------
def frozen_array(array: np.ndarray) -> np.ndarray:
    """``array`` as a read-only float array (the results are immutable)."""
    out = np.array(array, dtype=float)
    out.setflags(write=False)
    return out


@dataclass(frozen=True, eq=False)
class Sensitivity:
    """Local sensitivities of a response to parameters along one trajectory.

    Attributes
    ----------
    t : numpy.ndarray
        The times, shape ``(n_t,)``.
    states, parameters, outputs : tuple of str
    values : mapping of str to float
        The parameter values at which the sensitivities were taken.
    x : numpy.ndarray
        The states, shape ``(n_t, n_x)``.
    S : numpy.ndarray
        ``dx/dp``, shape ``(n_t, n_x, n_p)``.
    y : numpy.ndarray
        The outputs, shape ``(n_t, n_y)``.
    dy : numpy.ndarray
        ``dy/dp``, shape ``(n_t, n_y, n_p)``.
    method : str
        The solver of :func:`scipy.integrate.solve_ivp` that integrated them.

    The arrays are read-only.
    """

    t: np.ndarray
    states: tuple[str, ...]
    parameters: tuple[str, ...]
    outputs: tuple[str, ...]
    values: Mapping[str, float]
    x: np.ndarray
    S: np.ndarray
    y: np.ndarray
    dy: np.ndarray
    method: str = ""

    def __post_init__(self) -> None:
        for name in ("t", "x", "S", "y", "dy"):
            object.__setattr__(self, name, frozen_array(getattr(self, name)))
        object.__setattr__(self, "values", dict(self.values))

    def state(self, state: str, parameter: str) -> np.ndarray:
        """``d(state)/d(parameter)`` over time."""
        return self.S[:, self._index(self.states, state, "state"), self._index(self.parameters, parameter, "parameter")]

    def output(self, output: str, parameter: str) -> np.ndarray:
        """``d(output)/d(parameter)`` over time."""
        return self.dy[:, self._index(self.outputs, output, "output"),
                       self._index(self.parameters, parameter, "parameter")]

    def normalized(self) -> np.ndarray:
        """``(p / y) dy/dp``: the relative change of each output per relative change of each parameter.

        NaN where an output is 0.
        """
        p = np.array([self.values[name] for name in self.parameters])
        with np.errstate(divide="ignore", invalid="ignore"):
            out = self.dy * p[None, None, :] / self.y[:, :, None]
        return np.where(np.isfinite(out), out, np.nan)

    def to_dataset(self) -> xarray.Dataset:
        """The arrays as an :class:`xarray.Dataset` on the coordinates time, state, output, parameter."""
        try:
            import xarray
        except ImportError:  # pragma: no cover - depends on the environment
            raise ModuleNotFoundError("Sensitivity.to_dataset needs xarray: pip install xarray") from None
        return xarray.Dataset(
            {
                "x": (("time", "state"), self.x),
                "S": (("time", "state", "parameter"), self.S),
                "y": (("time", "output"), self.y),
                "dy": (("time", "output", "parameter"), self.dy),
            },
            coords={"time": self.t, "state": list(self.states), "output": list(self.outputs),
                    "parameter": list(self.parameters)},
            attrs={"values": str(dict(self.values)), "method": self.method},
        )

    @staticmethod
    def _index(names: tuple[str, ...], name: str, what: str) -> int:
        if name not in names:
            raise ParameterError(f"{name!r} is not a {what} here; expected one of {', '.join(names)}", [name])
        return names.index(name)

    def __repr__(self) -> str:
        return (f"Sensitivity(parameters={list(self.parameters)}, outputs={list(self.outputs)}, "
                f"states={list(self.states)}, {len(self.t)} times)")


def sensitivity(
    eqs: StateEquations,
    names: Sequence[str],
    t: float | Sequence[float] | np.ndarray,
    *,
    u: Any = None,
    x0: Mapping[str, float] | Sequence[float] | np.ndarray | None = None,
    outputs: Sequence[str] | None = None,
    parameters: Mapping[str, float] | None = None,
    s0: Sequence[Sequence[float]] | np.ndarray | None = None,
    rtol: float = DEFAULT_RTOL,
    method: str | None = None,
    max_steps: float | None = None,
    max_memory: float = MAX_MEMORY,
) -> Sensitivity:
    """The sensitivities ``dx/dp`` and ``dy/dp`` of the response to the parameters ``names``.

    Parameters
    ----------
    eqs : StateEquations
    names : sequence of str
        Parameter names of ``eqs.parameters`` (``"R3"``, ``"K"``, an element's own ``"A.K"``, ...).
    t : float or array_like
        The end time (501 equally spaced report times from 0) or the report
        times (the span starts at the first).
    u : inputs, as for :func:`bondgraph.simulate`.
    x0 : mapping or array_like, optional
        The initial state (default 0).
    s0 : array_like, optional
        ``S(0) = dx0/dp``, shape ``(n_x, n_p)`` in the order of
        ``eqs.states`` and ``names``, for an initial state that depends
        on the parameters (a charge ``C v0`` set by a capacitance). Default
        0: the initial state does not depend on them.
    outputs : sequence of str, optional
        Outputs of ``eqs`` (default all).
    parameters : mapping of str to float, optional
        Parameter values that replace the model's own: the point at which
        the sensitivities are taken.
    rtol : float
        Relative tolerance of the solver (default 1e-10); the absolute
        tolerance follows each state's and each sensitivity's own scale.
    method : str, optional
        A :func:`scipy.integrate.solve_ivp` method; default LSODA (it
        switches to BDF, with the augmented Jacobian, where the model is stiff).
    max_steps : int, optional
        The most steps the solver may take (default as for
        :func:`bondgraph.simulate`).
    max_memory : float
        The most memory, in bytes, the result may take (default ``2**30``, 1
        GiB): the states and sensitivities at the report times, and an
        implicit solver's matrices of the augmented system (``n (1 + k)``
        square), estimated before the solve.

    Raises
    ------
    ParameterError
        An unknown parameter, a parameter without a value, a bad time, input or state.
    ModelError
        A model with implicit algebraic loops or one that needs an input's
        derivative, or an unknown output.
    BudgetError
        A solve past ``max_steps`` steps, or a result past ``max_memory``.
    """
    from ..simulation.signals import input_function
    from ..simulation.solvers import initial_state

    where = "sensitivity"
    budget = Budget.checked(max_steps, max_memory)
    compiled = compile_sensitivities(eqs, names, outputs, parameters, where=where)
    span, times = time_span(t, where, budget.max_memory)
    rtol = check_real(rtol, f"{where}: rtol", "a number between 0 and 1", lambda v: 0 < v < 1)
    if method is not None and method not in _METHODS:
        raise ParameterError(f"{where}: method: expected one of {', '.join(_METHODS)} or None, found "
                             f"{describe(method)}", ["method"])
    n, k, m = compiled.shape
    start_s = None if s0 is None else check_matrix(
        s0, f"{where}: s0", (n, k), what=" (one row per state, one column per parameter)"
    )
    state = initial_state(eqs.states, x0, eqs.model.name)
    inputs = input_function(eqs.inputs, u, eqs.model.name)
    found = compiled.solve(compiled.nominal, times, span, state, inputs, rtol=rtol, method=method, s0=start_s,
                           budget=budget)
    t_out, x, s_all, y, dy, used = found
    return Sensitivity(
        t=t_out, states=eqs.states, parameters=compiled.parameters, outputs=compiled.outputs,
        values=dict(zip(compiled.parameters, compiled.nominal.tolist(), strict=True)),
        x=x, S=s_all if s_all is not None else np.zeros((len(t_out), n, k)),
        y=y, dy=dy if dy is not None else np.zeros((len(t_out), m, k)), method=used,
    )


# -- global sensitivity -----------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class SobolIndices:
    """Sobol indices of one output at one time over boxes of parameter values.

    Attributes
    ----------
    output : str
    time : float
        The time at which the output is read.
    parameters : tuple of str
    bounds : mapping of str to (float, float)
    first, total : mapping of str to float
        First-order (``S1``: the share of the variance due to that parameter
        alone) and total (``ST``: with all its interactions) indices.
    first_conf, total_conf : mapping of str to float
        Half-widths of their 95 % bootstrap confidence intervals.
    runs : int
        The number of model runs.
    """

    output: str
    time: float
    parameters: tuple[str, ...]
    bounds: Mapping[str, tuple[float, float]]
    first: Mapping[str, float]
    total: Mapping[str, float]
    first_conf: Mapping[str, float]
    total_conf: Mapping[str, float]
    runs: int

    def ranking(self) -> tuple[str, ...]:
        """The parameters from the most influential (largest total index) to the least."""
        return tuple(sorted(self.parameters, key=lambda name: -self.total[name]))


def check_bounds(eqs: StateEquations, bounds: object, where: str) -> dict[str, tuple[float, float]]:
    """``{name: (lower, upper)}`` with known parameter names and finite ``lower < upper``."""
    if not isinstance(bounds, Mapping) or not bounds:
        raise refusal(f"{where}: bounds", "a mapping of parameter names to (lower, upper)", bounds,
                      argument="bounds", wrong=not isinstance(bounds, Mapping))
    parameter_symbols(eqs, list(bounds), where, "bounds")
    out: dict[str, tuple[float, float]] = {}
    for name, pair in bounds.items():
        if isinstance(pair, (str, bytes)) or not isinstance(pair, (Sequence, np.ndarray)) or len(pair) != 2:
            raise ParameterError(f"{where}: bounds[{name!r}]: expected (lower, upper), found {describe(pair)}",
                                 [name])
        low = check_real(pair[0], f"{where}: bounds[{name!r}] lower bound", names=[name])
        high = check_real(pair[1], f"{where}: bounds[{name!r}] upper bound", names=[name])
        if not low < high:
            raise ParameterError(
                f"{where}: bounds[{name!r}]: expected a lower bound below the upper, found ({low:g}, {high:g})",
                [name],
            )
        out[name] = (low, high)
    return out


def sobol(
    eqs: StateEquations,
    bounds: Mapping[str, tuple[float, float]],
    *,
    output: str,
    t: float,
    u: Any = None,
    x0: Mapping[str, float] | Sequence[float] | np.ndarray | None = None,
    n: int = 256,
    seed: int | None = None,
    max_steps: float | None = None,
    max_memory: float = MAX_MEMORY,
) -> SobolIndices:
    """First-order and total Sobol indices of ``output`` at time ``t`` over the boxes ``bounds``.

    Each parameter named in ``bounds`` is drawn uniformly between its bounds
    (Saltelli's sampling of SALib: ``n * (len(bounds) + 2)`` runs); the other
    parameters keep the model's values. Each run is a plain solve of the
    state equations, lambdified once with the sampled parameters as
    arguments; a linear, time-invariant model with constant inputs gets its
    exact response (a matrix exponential) instead.

    ``max_steps`` bounds the steps of each run's solver (default as
    for :func:`bondgraph.simulate`); ``max_memory`` (bytes, default
    ``2**30``) the memory of the sample, of the runs' results and of SALib's
    bootstrap of the indices (100 resamples of the ``n`` base samples),
    estimated before anything is sampled (:func:`sobol_bytes`): ``n = 2**30``
    is refused at once, with the estimate.

    Needs SALib (``pip install SALib``).

    Raises
    ------
    ParameterError
        Unknown parameters, bounds with lower >= upper, a bad ``n`` or ``t``.
    ModelError
        An unknown output, implicit algebraic loops, input derivatives.
    BudgetError
        A sample past ``max_memory``, or a run past ``max_steps``.
    ModuleNotFoundError
        Without SALib.
    """
    from ..simulation.choice import constant_inputs, is_linear_time_invariant
    from ..simulation.signals import input_function
    from ..simulation.solvers import initial_state

    where = "sobol"
    check_sensitivity_model(eqs, where)
    boxes = check_bounds(eqs, bounds, where)
    budget = Budget.checked(max_steps, max_memory)
    if not isinstance(output, str):
        raise ModelError(f"{where}: output: expected the name of one output, found {describe(output)}")
    compiled = compile_sensitivities(eqs, list(boxes), [output], where=where)
    end = check_end_time(t, f"{where}: t")
    count = check_integer(n, f"{where}: n", "a power of 2 of at least 8", lambda v: v >= 8 and v & (v - 1) == 0)
    runs = count * (len(boxes) + 2)
    refuse_memory(
        sobol_bytes(count, len(boxes)), budget.max_memory,
        f"{where} of model {eqs.model.name!r}: n = {count} base samples ({runs} runs of {len(boxes)} parameters) "
        "and the bootstrap of the indices", "give a smaller n",
    )
    if seed is not None:
        seed = check_integer(seed, f"{where}: seed", "an integer or None")
    state = initial_state(eqs.states, x0, eqs.model.name)
    inputs = input_function(eqs.inputs, u, eqs.model.name)
    try:
        from SALib.analyze import sobol as sobol_analysis
        from SALib.sample import sobol as sobol_sample
    except ImportError:
        raise ModuleNotFoundError(
            "sobol needs SALib, an optional dependency: pip install SALib"
        ) from None
    names = list(boxes)
    problem = {"num_vars": len(names), "names": names, "bounds": [list(boxes[name]) for name in names]}
    samples = sobol_sample.sample(problem, count, calc_second_order=False, seed=seed)
    held = constant_inputs(eqs.inputs, u, 0.0)
    exact = held is not None and is_linear_time_invariant(eqs)
    for j in range(len(names)):  # every bound, the others at the model's values: a negative resistance is named
        for bound in boxes[names[j]]:
            corner = compiled.nominal.copy()
            corner[j] = bound
            compiled.check_values(corner, where)
    results = np.empty(len(samples))
    kept: dict[str, Any] = {}  # the absolute tolerance of the first run, for all
    for i, p in enumerate(samples):
        if exact:
            results[i] = _linear_value(compiled, p, end, state, inputs(end))
        else:
            _, _, _, y, _, _ = compiled.solve(
                p, np.array([end]), (0.0, end), state, inputs, sensitivities=False, rtol=1e-8, tolerances=kept,
                budget=budget,
            )
            results[i] = y[-1, 0]
    if not np.all(np.isfinite(results)):
        raise BondGraphError(f"{where}: output {output} is not finite for some of the sampled parameter values")
    found = sobol_analysis.analyze(problem, results, calc_second_order=False, seed=seed)
    return SobolIndices(
        output=output, time=end, parameters=tuple(names), bounds=boxes,
        first={name: float(v) for name, v in zip(names, found["S1"], strict=True)},
        total={name: float(v) for name, v in zip(names, found["ST"], strict=True)},
        first_conf={name: float(v) for name, v in zip(names, found["S1_conf"], strict=True)},
        total_conf={name: float(v) for name, v in zip(names, found["ST_conf"], strict=True)},
        runs=len(samples),
    )


def sobol_bytes(n: int, parameters: int) -> float:
    """An upper estimate of the bytes of a Sobol analysis of ``n`` base samples of ``parameters`` parameters.

    Saltelli's sample of ``n (k + 2)`` runs and its base sequence, the
    runs' outputs, and SALib's bootstrap: 100 resamples of the base samples,
    with the index and the arrays drawn with it.

    >>> sobol_bytes(2**30, 3) > 1e12
    True
    """
    runs = n * (parameters + 2)
    return float(FLOAT * (runs * (parameters + 1) + 4 * n * parameters) + n * _BOOTSTRAP_BYTES)


def _linear_value(compiled: Compiled, p: np.ndarray, end: float, x0: np.ndarray, u: np.ndarray) -> float:
    """The output at ``end`` of a linear, time-invariant model with inputs held at ``u``: exact."""
    n = compiled.shape[0]
    functions = compiled._functions
    zero = np.zeros(n)
    a = functions["fx"](0.0, zero, u, p).reshape(n, n)
    b = functions["f"](0.0, zero, u, p)  # A 0 + B u
    found = modes(a, b, x0)  # cheaper than a matrix exponential for the many small solves of a study
    x = None if found is None else found.state(end)
    if x is None or not np.all(np.isfinite(x)):  # A singular, or its eigenvectors nearly dependent
        x = linear_response(a[None], b.reshape(1, n, 1), x0, np.array([0.0, end]), np.ones((1, 2)))[0, :, -1]
    value = float(functions["g"](end, x, u, p)[0])
    return value if math.isfinite(value) else math.nan
