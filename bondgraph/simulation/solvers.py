"""Simulation: the solve_ivp and exact linear paths, the choice of method, the tolerances.

:func:`simulate` integrates ``dx/dt = f(t, x, u)`` of a
:class:`~bondgraph.StateEquations` with :func:`scipy.integrate.solve_ivp`, or
computes the exact response of a linear model by the matrix exponential
(:mod:`bondgraph.numeric.exact`, inputs linear between report times), or takes fixed steps of the implicit
midpoint rule (``method="midpoint"``, :mod:`bondgraph.simulation.midpoint`),
which keeps the energy of a conservative model. :func:`step_response` is the
usual step test. The inputs are read by :mod:`bondgraph.simulation.signals`.

The choice of the method and of the absolute tolerance when the caller gives
none is described in :mod:`bondgraph.simulation.choice`; the choice and its
reason are kept in :attr:`SimulationResult.method` and
:attr:`SimulationResult.method_reason`.

Examples
--------
>>> from bondgraph import derive_equations, load_model
>>> eqs = derive_equations(load_model("rlc_series"))
>>> simulate(eqs, 5.0, u={"u_V": 1.0}).method
'control'
>>> simulate(eqs, 5.0, u={"u_V": "sin(3*t)"}).method
'RK45'
>>> print(simulate(eqs, 600.0, u={"u_V": "heaviside(t - 1)"}).method_reason)
stiff: fastest decay rate 2 1/s over 600 s: max(-Re lambda)*T = 1.2e+03 exceeds 1000
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import sympy

from ..checks import (
    check_array,
    check_end_time,
    check_flag,
    check_numbers,
    check_real,
    check_times,
    describe,
    is_real,
    refusal,
)
from ..derive.located import located
from ..errors import BondGraphError, BudgetError, DomainError, ParameterError, ParameterTypeError
from ..expr import TIME
from ..functions import FORWARD_STEP, difference_quotient, difference_step
from ..linear import LinearSystem
from ..numeric.core import NumericModel, checked_model, sparse_jacobian_of, unchecked
from ..numeric.exact import LONG_STEP, linear_response
from ..numeric.model import numeric_model
from ..numeric.tape import tape_linearization
from ..numeric.values import check_equations, parameter_values
from ..variables import qualified
from .budget import (
    FLOAT,
    MAX_MEMORY,
    STEP_OVERHEAD,
    Budget,
    StepsExceededError,
    integrate,
    refuse_memory,
    result_bytes,
    steps_advice,
    steps_error,
)
from .choice import (
    CONSERVATIVE_METHOD,
    CONSERVATIVE_RTOL,
    DEFAULT_RTOL,
    EXPLICIT_METHOD,
    MIDPOINT_METHOD,
    SPARSE_STATES,
    SWITCH_METHOD,
    StiffnessWatch,
    choose_method,
    constant_inputs,
    default_atol,
    is_linear_time_invariant,
    midpoint_step,
    nonsmooth_reason,
    start_eigenvalues,
)
from .progress import progress_callback
from .result import SimulationResult
from .signals import InputSpec, input_function, split_inputs

if TYPE_CHECKING:
    from ..derive.equations import StateEquations

__all__ = ["initial_state", "linear_numeric", "simulate", "step_response"]

_SOLVE_IVP_METHODS = ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA")
_IMPLICIT = ("Radau", "BDF", "LSODA")
_CONTROL_POINTS = 1001
_MIDPOINT_DENSE_LIMIT = 2000


def initial_state(states: Sequence[str], x0: object, model: str) -> np.ndarray:
    """The initial state as an array in the order of ``states``.

    ``x0`` is a mapping by name (missing states 0), one value per state, or
    None (all 0); every value must be a finite number.
    """
    where = f"model {model!r} initial state x0"
    if x0 is None:
        return np.zeros(len(states))
    if isinstance(x0, Mapping):
        values = check_numbers(x0, where, list(states), "among the states")
        return np.array([values.get(s, 0.0) for s in states], dtype=float)
    return check_array(x0, where, len(states), list(states))


_END_OR_TIMES = "a positive, finite end time or at least 2 finite, increasing times"


def _time_span(
    t: Any, t_eval: Any, rows: int = 0, budget: Budget | None = None, name: str = "", argument: str = "t",
) -> tuple[float, float, np.ndarray | None]:
    """``(start, end, report times or None)`` of the span ``t`` with the report times ``t_eval``.

    With ``rows`` (t, states, inputs and outputs) and a ``budget``, report
    times too many for the result to hold are refused before they are read.
    ``argument`` is how the caller names ``t`` (``timepts`` for :func:`step_response`).
    """
    if t is None or isinstance(t, (str, bytes, Mapping)):
        raise refusal(argument, _END_OR_TIMES, t, wrong=True)
    if is_real(t) or (isinstance(t, np.ndarray) and t.ndim == 0):
        end = check_end_time(t, argument)
        start = 0.0
        times = None
    else:
        if t_eval is not None:
            raise ParameterError(f"t_eval: the times are already given as the array {argument}; give them once",
                                 ["t_eval"])
        _affordable(t, argument, rows, budget, name)
        times = check_times(t, argument, expected=_END_OR_TIMES)
        start, end = float(times[0]), float(times[-1])
    if t_eval is not None:
        within = f"finite, increasing times within [{start:g}, {end:g}]"
        _affordable(t_eval, "t_eval", rows, budget, name)
        times = check_times(t_eval, "t_eval", least=1, expected=within)
        if times[0] < start or times[-1] > end:
            raise ParameterError(f"t_eval: expected {within}, found times from {times[0]:g} to {times[-1]:g}",
                                 ["t_eval"])
    return start, end, times


def _affordable(value: Any, argument: str, rows: int, budget: Budget | None, name: str) -> None:
    """Refuse report times ``value`` whose result would not fit ``budget``, before reading them."""
    if budget is None or not rows:
        return
    count = value.size if isinstance(value, np.ndarray) else (len(value) if hasattr(value, "__len__") else 1)
    refuse_memory(
        result_bytes(count, rows), budget.max_memory,
        f"model {name!r}: the result at the {count} report times of {argument} ({_rows_text(rows)})",
        f"give fewer report times in {argument}",
    )


def _rows_text(rows: int) -> str:
    return f"{rows} rows: the time, and each state, input and output"


def _rows(eqs: StateEquations | LinearSystem) -> int:
    """The rows of the result of simulating ``eqs``: the time, the states, the inputs (with ``u'``), the outputs."""
    if isinstance(eqs, LinearSystem):
        return 1 + len(eqs.states) + len(eqs.inputs) + len(eqs.outputs)
    return 1 + len(eqs.states) + len(eqs.inputs) + len(eqs.derivative_symbols) + len(eqs.outputs)


def _tolerances(
    rtol: object, atol: object, max_step: object
) -> tuple[float | None, float | np.ndarray | None, float]:
    """The solver's tolerances and largest step, checked (``atol`` per state is checked later)."""
    relative = None if rtol is None else check_real(rtol, "rtol", "a number between 0 and 1", lambda v: 0 < v < 1)
    absolute: float | np.ndarray | None = None
    if atol is not None:
        expected = "a number of 0 or more, or one such number per state"
        if is_real(atol) or (isinstance(atol, np.ndarray) and atol.ndim == 0):
            absolute = check_real(atol, "atol", expected, lambda v: v >= 0)
        else:
            absolute = check_array(atol, "atol", expected=expected)
            if np.any(absolute < 0):
                raise ParameterError(f"atol: expected {expected}, found {absolute.tolist()}", ["atol"])
    step = check_real(max_step, "max_step", "a positive number (or inf)", lambda v: v > 0, finite=False)
    return relative, absolute, step


def _solver_jacobian(model: NumericModel) -> Callable[[float, np.ndarray, np.ndarray], Any]:
    """The Jacobian the solver and the choices use: sparse for a large model that has one.

    Where a sparse one is not finite (a kink), the dense forward differences
    of :func:`_finite_jacobian` replace it.
    """
    sparse = sparse_jacobian_of(model)
    if sparse is None or len(model.states) < SPARSE_STATES:
        return lambda time, x, u: _finite_jacobian(model, time, x, u)

    def jacobian(time: float, x: np.ndarray, u: np.ndarray) -> Any:
        with np.errstate(all="ignore"):
            matrix = sparse(time, x, u)
        return matrix if _all_finite(matrix) else _finite_jacobian(model, time, x, u)

    return jacobian


def _all_finite(matrix: Any) -> bool:
    return bool(np.all(np.isfinite(matrix.data if hasattr(matrix, "tocsr") else matrix)))


def _finite_jacobian(model: NumericModel, time: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
    """The model's Jacobian, or forward difference quotients of its rates where that is not finite (a kink).

    ``time``, ``x`` and ``u`` are finite, of the model's sizes: the model's own checks are skipped.
    """
    rhs = unchecked(model).rhs
    with np.errstate(all="ignore"):  # a kink's 0/0 is replaced below
        jacobian = unchecked(model).jacobian(time, x, u)
    if np.all(np.isfinite(jacobian.data if hasattr(jacobian, "tocsr") else jacobian)):  # sparse or dense
        return jacobian
    base = rhs(time, x, u)
    out = np.empty((x.size, x.size))
    for j in range(x.size):
        step = difference_step(x[j], FORWARD_STEP)
        shifted = np.array(x, dtype=float)
        shifted[j] += step
        quotient = difference_quotient(rhs(time, shifted, u), base, None, step)
        assert quotient is not None  # the rates are given ahead and at the point
        out[:, j] = quotient.slope
    return out


# -- simulation ---------------------------------------------------------------
class _NonFiniteError(Exception):
    def __init__(self, time: float, names: list[str]) -> None:
        super().__init__(time, names)
        self.time = time
        self.names = names


@located
def simulate(
    eqs: StateEquations | LinearSystem,
    t: float | Sequence[float] | np.ndarray,
    x0: Mapping[str, float] | Sequence[float] | np.ndarray | None = None,
    u: InputSpec = None,
    *,
    method: str | None = None,
    rtol: float | None = None,
    atol: float | Sequence[float] | np.ndarray | None = None,
    parameters: Mapping[str, float] | None = None,
    t_eval: Sequence[float] | np.ndarray | None = None,
    max_step: float = math.inf,
    progress: bool | None = None,
    max_steps: float | None = None,
    max_memory: float = MAX_MEMORY,
) -> SimulationResult:
    """Simulate state equations over a time span.

    Parameters
    ----------
    eqs : StateEquations or LinearSystem
        The model. A :class:`~bondgraph.numeric.LinearSystem` is simulated
        exactly by the matrix exponential (unless ``method`` names
        a :func:`scipy.integrate.solve_ivp` method); for a linearization its
        ``x``, ``u``, ``y`` are deviations from the operating point.
    t : float or array_like
        The end time (the span is ``[0, t]``), or the increasing times at
        which to report the response (the span is ``[t[0], t[-1]]``).
    x0 : mapping or array_like, optional
        Initial state: state name -> value (missing states are 0), or one
        value per state in the order of ``eqs.states``. Default: all 0.
    u : mapping, number, str or callable, optional
        The inputs: a mapping from input name to a number, a formula of ``t``
        (``"2*heaviside(t - 0.1)"``) or a function of ``t``; or, for a model
        with one input, that signal alone; or one function ``u(t)`` returning
        an array in the order of ``eqs.inputs`` (followed by the input
        derivatives ``u'`` when the model needs them). Every input must be
        given (a model without inputs takes none).
    method : str, optional
        ``"RK45"``, ``"RK23"``, ``"DOP853"``, ``"Radau"``, ``"BDF"``,
        ``"LSODA"``, ``"control"`` (exact linear response: only for linear,
        time-invariant models) or ``"midpoint"`` (the implicit midpoint rule
        with a fixed step: symplectic, it keeps the energy of a conservative
        model with linear storages to round-off; see
        :mod:`bondgraph.simulation.midpoint`). Default: the exact response for a linear,
        time-invariant model whose inputs are constant over the span, else
        chosen from the stiffness at the start; RK45 chosen so goes on with
        LSODA from where its steps are held by stability, when the model
        grows stiff along the way, each part under its own ``max_steps``
        (see :mod:`bondgraph.simulation.choice`).
    rtol, atol : float
        Tolerances of the solver. Default ``rtol``: ``1e-8``, and ``1e-10``
        for a conservative model when the method is chosen here. Default ``atol``: ``rtol/100`` times each
        state's scale (its initial value, its initial rate over the time the
        model needs to react, its steady state), bounded, so that states of
        very different sizes are each solved accurately.
    parameters : mapping of str to float, optional
        Parameter values that replace the model's own.
    t_eval : array_like, optional
        Times at which to report the response when ``t`` is an end time.
        Default: the solver's own steps (1001 equally spaced times for
        ``"control"``).
    max_step : float
        Largest step of the solver. For ``"midpoint"``, the fixed step (each
        interval between report times is cut into equal steps no longer
        than it); default a hundredth of the period of the fastest
        eigenvalue at the start (see :func:`~bondgraph.simulation.choice.midpoint_step`).
    progress : bool or None
        A progress bar on stderr (simulated time out of the span) for a solve
        that takes longer than about a second: None (the default) shows it
        when stderr is a terminal, True always, False never. It appears only
        after 1 s of wall time, so a short simulation writes nothing, and
        costs one clock reading per evaluation of the right-hand side until
        then. The exact linear response (``"control"``) takes one call and
        shows none, and so does ``"midpoint"``. The results are the same either way.
    max_steps : int, optional
        The most steps the solver may take (default 50 000, and 20 000 for
        Radau, BDF and midpoint, whose steps cost more; see
        :mod:`bondgraph.simulation.budget`: a bound on the time a simulation
        that goes astray can take, far above what a well-posed one needs).
        A solve_ivp solver that reaches it stops with a
        :class:`~bondgraph.errors.BudgetError` saying how far it got; the
        fixed steps of ``"midpoint"`` and the steps the exact response takes
        before its first report time are refused before they are taken
        (``"midpoint"`` on a linear model with constant inputs takes its
        steps as powers of one matrix, which are not counted). ``math.inf``
        sets no bound.
    max_memory : float
        The most memory, in bytes, the result may take (default ``2**30``,
        1 GiB): its arrays at the report times, the steps the solver keeps
        when no report times are given, an implicit solver's matrices.
        Estimated before they are allocated; past it, a
        :class:`~bondgraph.errors.BudgetError` gives the estimate.

    Returns
    -------
    SimulationResult

    Raises
    ------
    ModelError
        If ``eqs`` is neither StateEquations nor a LinearSystem.
    ParameterError
        For an argument of the wrong type or value (the message names it and
        says what was expected): times that are not positive, finite and
        increasing, a state or input that is not a finite number, tolerances
        out of range, a missing or unknown input, an unknown state in ``x0``,
        a missing input derivative, or a missing parameter value.
    BudgetError
        If the solver takes ``max_steps`` steps before the end of the span,
        or the result would take more than ``max_memory`` bytes.
    BondGraphError
        If the solver fails, or a state becomes infinite or NaN (the message
        says when and which), or ``method="control"`` is asked of a
        nonlinear model.

    Examples
    --------
    An RC circuit charged by a unit voltage: ``v_C = 1 - exp(-t/(R C))``.

    >>> from bondgraph import BondGraph, derive_equations
    >>> from bondgraph.simulation import simulate
    >>> bg = BondGraph("rc").add("V", "Se", input="u").add("J", "1")
    >>> _ = bg.add("R1", "R", value=1.0).add("C1", "C", value=0.5)
    >>> for a, b in [("V", "J"), ("J", "R1"), ("J", "C1")]:
    ...     _ = bg.connect(a, b)
    >>> eqs = derive_equations(bg, outputs=["C1.e", "R1.f"])
    >>> result = simulate(eqs, 2.0, u={"u": 1.0})
    >>> round(float(result["C1.e"][-1]), 6)   # 1 - exp(-4)
    0.981684
    >>> result.method   # linear, time-invariant, constant input: the exact response
    'control'
    >>> simulate(eqs, 2.0, u={"u": "sin(t)"}).method
    'RK45'
    >>> exact = simulate(eqs, 2.0, u={"u": "heaviside(t)"}, method="control")
    >>> round(float(exact["C1.e"][-1]), 9) == round(1 - 2.718281828459045 ** -4, 9)
    True
    """
    check_equations(eqs)
    if method is not None and (
        not isinstance(method, str) or method not in (*_SOLVE_IVP_METHODS, "control", MIDPOINT_METHOD)
    ):
        kind = ParameterError if isinstance(method, str) else ParameterTypeError
        raise kind.about(
            "method", f"expected one of {', '.join(_SOLVE_IVP_METHODS)}, control or {MIDPOINT_METHOD}, "
            f"found {describe(method)}", advice="or None, for one chosen for the model", names=["method"],
        )
    rtol, atol, max_step = _tolerances(rtol, atol, max_step)
    progress = check_flag(progress, "progress", optional=True)
    parameters = check_numbers(parameters, "parameters")
    budget = Budget.checked(max_steps, max_memory)
    label = "linear system" if isinstance(eqs, LinearSystem) else eqs.model.name
    _time_span(t, t_eval, _rows(eqs), budget, label)  # refuses bad times, and too many, before any work
    if isinstance(eqs, LinearSystem):
        if parameters:
            raise ParameterError("parameters: a LinearSystem has numeric matrices; give StateEquations",
                                 ["parameters"])
        if method == MIDPOINT_METHOD:
            if hasattr(eqs.A, "tocsr") and eqs.A.shape[0] > _MIDPOINT_DENSE_LIMIT:
                raise ParameterError(
                    f"method 'midpoint': the sparse linear system has {eqs.A.shape[0]} states, more than the "
                    f"{_MIDPOINT_DENSE_LIMIT} its dense step matrices take; use method='BDF'", ["method"],
                )
            a, b, c, d = (np.asarray(m.toarray() if hasattr(m, "toarray") else m, dtype=float)
                          for m in (eqs.A, eqs.B, eqs.C, eqs.D))
            dense = LinearSystem(a, b, c, d, eqs.states, eqs.inputs, eqs.outputs)
            return _simulate_midpoint(linear_numeric(dense), "linear system", t, x0, u, t_eval, max_step, dense,
                                      budget)
        if hasattr(eqs.A, "tocsr"):  # scipy.sparse, from sparse_linearize
            return _simulate_ivp(
                linear_numeric(eqs), "linear system", t, x0, u, method or "BDF",
                rtol, 1e-9 if atol is None else atol, t_eval, max_step,
                reason=None if method else "a large sparse linear system: BDF with the sparse A as Jacobian",
                progress=progress, budget=budget,
            )
        if method in (None, "control"):
            reason = "a LinearSystem is simulated exactly" if method is None else "given by the caller"
            return _simulate_linear(eqs, t, x0, u, t_eval, reason, "linear system", budget)
        return _simulate_ivp(
            linear_numeric(eqs), "linear system", t, x0, u, method, rtol, atol, t_eval, max_step, progress=progress,
            budget=budget,
        )
    if method == MIDPOINT_METHOD:
        linear = _exact_linear(eqs, parameters) if is_linear_time_invariant(eqs) else None
        with _chattering(eqs):
            return _noted(eqs, _simulate_midpoint(numeric_model(eqs, parameters), eqs.model.name, t, x0, u, t_eval,
                                                  max_step, linear, budget))
    if method == "control":
        system, name = _exact_linear(eqs, parameters), eqs.model.name
        return _simulate_linear(system, t, x0, u, t_eval, "given by the caller", name, budget)
    if method is None and is_linear_time_invariant(eqs):
        start = 0.0 if np.ndim(t) == 0 else float(np.asarray(t, dtype=float).reshape(-1)[0])
        held = constant_inputs(eqs.inputs + tuple(s.name for s in eqs.derivative_symbols), u, start)
        if held is not None and _equally_spaced(t, t_eval):
            system = _exact_linear(eqs, parameters)
            return _simulate_linear(
                system, t, x0, held, t_eval,
                "linear, time-invariant, with inputs constant over the span: the exact response "
                "(the matrix exponential)", eqs.model.name, budget,
            )
    model = numeric_model(eqs, parameters)
    lossless = not any(e.spec.is_resistor for e in eqs.model.elements)
    with _chattering(eqs):
        result = _simulate_ivp(
            model, eqs.model.name, t, x0, u, method, rtol, atol, t_eval, max_step, lossless=lossless,
            progress=progress, budget=budget,
        )
    return _noted(eqs, result) if method is None else result


@contextlib.contextmanager
def _chattering(eqs: StateEquations) -> Iterator[None]:
    """A spent budget of steps, said again with the laws of ``eqs`` that jump, where it has any.

    A state held at the switching surface of such a law (a mass stuck under
    dry friction, a relay in a sliding mode) makes every adaptive method
    chatter across it with ever shorter steps: the budget of steps is what
    stops it, and the message names the switching functions to look at.
    """
    try:
        yield
    except BudgetError as error:
        jumps = [switch for switch in eqs.switching if switch.jumps]
        if error.budget != "max_steps" or not jumps:
            raise
        shown = "; ".join(switch.describe() for switch in jumps[:3]) + (
            f" (and {len(jumps) - 3} more)" if len(jumps) > 3 else "")
        detail = (
            f"{error.detail or error}; the model has laws that jump ({shown}): a state held where a switching "
            "function is 0 (sticking under dry friction, a sliding mode of a relay) makes the solver chatter "
            "across it, and switching functions are not yet located as events"
        )
        raise BudgetError(f"{detail}; {steps_advice('give a shorter span')}", error.budget, error.limit,
                          error.needed, detail) from None


def _noted(eqs: StateEquations, result: SimulationResult) -> SimulationResult:
    """``result`` with its method's reason led by the nonsmooth laws of ``eqs``, if it has any."""
    note = nonsmooth_reason(eqs)
    return result if note is None else dataclasses.replace(result, method_reason=f"{note}; {result.method_reason}")


def _simulate_midpoint(
    model: NumericModel, name: str, t: object, x0: object, u: InputSpec, t_eval: object, max_step: float,
    linear: LinearSystem | None, budget: Budget | None = None,
) -> SimulationResult:
    """The implicit midpoint rule: one matrix per step for a linear model, else Newton at each step.

    Only the report times are stored (a bounded grid of them when none are
    given); the steps are counted against ``max_steps`` before the first one,
    except those a linear model with constant inputs takes as matrix powers.
    """
    from .midpoint import integrate_linear, integrate_newton, step_grid

    budget = budget or Budget()
    rows = 1 + len(model.states) + len(model.inputs) + len(model.outputs)
    start, end, times = _time_span(t, t_eval, rows, budget, name)
    state = initial_state(model.states, x0, name)
    inputs = input_function(model.inputs, u, name)
    u0 = inputs(start)
    if not np.all(np.isfinite(u0)):
        raise ParameterError(f"model {name!r}: the inputs at t = {start:g} are not finite: {u0}")
    if math.isfinite(max_step):
        step, why = max_step, "max_step"
    else:
        if linear is not None:
            dense = np.asarray(linear.A, dtype=float)
        else:
            start_jacobian: Any = _finite_jacobian(model, start, state, u0) if state.size else np.zeros((0, 0))
            if hasattr(start_jacobian, "toarray"):
                start_jacobian = start_jacobian.toarray()
            dense = np.asarray(start_jacobian, dtype=float)
        finite = dense.size > 0 and bool(np.all(np.isfinite(dense)))
        step, why = midpoint_step(np.linalg.eigvals(dense) if finite else None, end - start)
    report, counts = step_grid(start, end, times, step)
    refuse_memory(result_bytes(report.size, rows), budget.max_memory,
                  f"model {name!r}: the result at {report.size} report times ({_rows_text(rows)})",
                  "give fewer report times")
    held = linear is not None and constant_inputs(model.inputs, u, start) is not None
    total = float(counts.sum(dtype=float))
    limit = budget.limit(MIDPOINT_METHOD)
    if state.size and not held and total > limit:  # matrix powers cost the same for any count
        detail = (
            f"model {name!r}: the midpoint rule would take {total:.6g} steps of at most h = {step:.4g} s ({why}) "
            f"over [{start:g}, {end:g}], more than the budget max_steps = {limit:g}"
        )
        raise BudgetError(f"{detail}; {steps_advice('give a longer max_step (the fixed step) or a shorter span')}",
                          "max_steps", limit, total, detail)
    if not state.size:  # outputs of the inputs alone
        return _result(model, name, report, np.zeros((0, report.size)), inputs, MIDPOINT_METHOD,
                       "given by the caller; no states", True, "no states")
    if linear is not None:
        a, b = np.asarray(linear.A, dtype=float), np.asarray(linear.B, dtype=float)
        offset = linear.inputs[-1:] == ("1",) and len(linear.inputs) == len(model.inputs) + 1
        drive = (lambda time: np.append(inputs(time), 1.0)) if offset else inputs
        try:
            solution = integrate_linear(a, b, state, start, report, counts, drive, constant=held)
        except BondGraphError as error:
            raise BondGraphError(f"model {name!r}: {error}") from None
        how = "linear: one matrix (I - hA/2)^-1 (I + hA/2) per step"
    else:
        rhs = unchecked(model).rhs

        def jacobian(time: float, x: np.ndarray, u_now: np.ndarray) -> np.ndarray:
            return _finite_jacobian(model, time, x, u_now)

        def rate(time: float, x: np.ndarray, u_now: np.ndarray) -> np.ndarray:
            if not np.all(np.isfinite(u_now)):
                bad = [n for n, v in zip(model.inputs, u_now, strict=True) if not math.isfinite(v)]
                raise ParameterError(f"model {name!r}: input {', '.join(bad)} is not finite at t = {time:.6g}", bad)
            return rhs(time, x, u_now)

        try:
            with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
                solution = integrate_newton(rate, jacobian, state, start, report, counts, inputs, model.states)
        except BondGraphError as error:
            raise BondGraphError(f"model {name!r}: {error}") from None
        how = "Newton's method with the model's Jacobian at each step"
    if not np.all(np.isfinite(solution.x)):
        raise DomainError(f"model {name!r}: the midpoint solution is not finite (unstable over the span?)")
    reason = (
        f"given by the caller: the implicit midpoint rule (symplectic), fixed step h = {step:.4g} ({why}); {how}"
    )
    stats = {"nfev": solution.nfev, "njev": solution.njev, "nlu": solution.nlu, "steps": solution.steps}
    return _result(model, name, solution.t, solution.x, inputs, MIDPOINT_METHOD, reason, True,
                   f"{solution.steps} midpoint steps", stats)


def _equally_spaced(t: Any, t_eval: Any) -> bool:
    """Whether the report times suit the exact response (equally spaced, or chosen by it)."""
    given = t if np.ndim(t) != 0 else t_eval
    if given is None:
        return True
    times = np.asarray(given, dtype=float).reshape(-1)
    if times.size < 3:
        return True
    steps = np.diff(times)
    return bool(np.allclose(steps, steps.mean(), rtol=1e-9, atol=0.0))


def _simulate_ivp(
    model: NumericModel, name: str, t: object, x0: object, u: InputSpec, method: str | None,
    rtol: float | None, atol: float | np.ndarray | None, t_eval: object, max_step: float,
    reason: str | None = None, lossless: bool = False, progress: bool | None = None, budget: Budget | None = None,
) -> SimulationResult:
    budget = budget or Budget()
    rows = 1 + len(model.states) + len(model.inputs) + len(model.outputs)
    start, end, times = _time_span(t, t_eval, rows, budget, name)
    state = initial_state(model.states, x0, name)
    if isinstance(atol, np.ndarray) and atol.size != state.size:
        atol = check_array(atol, "atol", state.size, list(model.states))
    inputs = input_function(model.inputs, u, name)
    u0 = inputs(start)
    if not np.all(np.isfinite(u0)):
        raise ParameterError(f"model {name!r}: the inputs at t = {start:g} are not finite: {u0}")
    slope = _solver_jacobian(model)
    jacobian0: Any = slope(start, state, u0) if state.size else np.zeros((0, 0))
    sparse = hasattr(jacobian0, "tocsr")
    chosen = method is None
    eigenvalues = None  # of the start Jacobian, computed once for the method and the tolerance
    if not sparse:
        jacobian0 = np.asarray(jacobian0, dtype=float)
    if (chosen or atol is None) and jacobian0.shape[0] and _all_finite(jacobian0):
        eigenvalues = start_eigenvalues(jacobian0)
    if method is None:  # a sparse Jacobian's decay rate is bounded there, not read off its largest eigenvalue
        method, reason = choose_method(jacobian0, end - start, lossless, None if sparse else eigenvalues)
    elif reason is None:
        reason = "given by the caller"
    if not state.size:  # outputs of the inputs alone
        grid = times if times is not None else np.linspace(start, end, _CONTROL_POINTS)
        return _result(model, name, grid, np.zeros((0, grid.size)), inputs, method, reason, True, "no states")
    if rtol is None:
        rtol = CONSERVATIVE_RTOL if chosen and method == CONSERVATIVE_METHOD else DEFAULT_RTOL
    tolerance: object = (
        default_atol(model, jacobian0, state, inputs, start, end, rtol, eigenvalues) if atol is None else atol
    )
    steps_budget = _solver_budget(name, budget, method, state.size, rows, times, sparse)
    where: dict[str, Any] = {"t": start, "x": state}
    bar = progress_callback(start, end, progress, description=f"simulating {name} ({method})")
    tick = None if bar is None else bar.tick

    rhs = unchecked(model).rhs

    def inputs_at(time: float) -> np.ndarray:
        u_now = inputs(time)
        if not np.isfinite(u_now).all():  # the method, not np.all: this runs at every evaluation
            bad_inputs = [n for n, v in zip(model.inputs, u_now, strict=True) if not math.isfinite(v)]
            raise ParameterError(f"model {name!r}: input {', '.join(bad_inputs)} is not finite at t = {time:.6g}",
                                 bad_inputs)
        return u_now

    def finite(time: float, x: np.ndarray) -> np.ndarray:
        if not np.isfinite(x).all():
            raise _NonFiniteError(time, [s for s, v in zip(model.states, x, strict=True) if not math.isfinite(v)])
        return x

    def rate(time: float, x: np.ndarray) -> np.ndarray:
        where["t"], where["x"] = time, x
        if tick is not None:
            tick(time)
        u_now = inputs_at(time)
        value = rhs(time, finite(time, x), u_now)  # the arguments are checked here
        if not np.isfinite(value).all():
            pairs = zip(model.states, x, value, strict=True)
            bad = [s for s, v, d in pairs if not (math.isfinite(v) and math.isfinite(d))]
            raise _NonFiniteError(time, bad or list(model.states))
        return value

    options: dict[str, Any] = {"rtol": rtol, "atol": tolerance, "max_step": max_step, "t_eval": times}
    def jac(time: float, x: np.ndarray) -> Any:
        return slope(time, finite(time, x), inputs_at(time))

    if method in _IMPLICIT:
        options["jac"] = jac
    watch = StiffnessWatch(end) if chosen and method == EXPLICIT_METHOD else None
    completed = False
    parts: list[tuple[str, Any]] = []
    try:
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            solution = integrate(rate, (start, end), state, method, steps_budget, watch=watch, **options)
            parts.append((method, solution))
            if watch is not None and solution.status < 0 and math.isfinite(watch.time):
                reason, method = watch.reason(reason), SWITCH_METHOD
                later = None if times is None else times[times > watch.time]
                if later is None or later.size:
                    options.update(jac=jac, t_eval=later)
                    stiff_budget = _solver_budget(name, budget, method, state.size, rows, later, sparse)
                    solution = integrate(rate, (watch.time, end), watch.state, method, stiff_budget, **options)
                    parts.append((method, solution))
                else:  # no report time after the switch: the span ends at the last one
                    solution.status, solution.message = 0, "The solver successfully reached the end of the span."
        completed = solution.status == 0
    except _NonFiniteError as error:
        raise DomainError(
            f"model {name!r}: the solution blew up at t = {error.time:.6g}: "
            f"{', '.join(error.names)} (or its rate) became infinite or NaN ({method})"
        ) from None
    except StepsExceededError as stop:
        raise steps_error(stop, f"model {name!r}", method, (start, end), model.states) from None
    except BondGraphError:
        raise
    except ValueError as error:  # scipy's own: its linear algebra on matrices that overflowed (1/h of a tiny h)
        overflowed = " (its matrices overflowed)" if "infs or NaNs" in str(error) else ""
        raise BondGraphError(
            f"model {name!r}: the solver {method} failed at t = {where['t']:.6g} of [{start:g}, {end:g}]: "
            f"{error}{overflowed}; the solution may blow up there"
        ) from None
    finally:
        if bar is not None:  # also on errors; at the end of the span only if the solver got there
            bar.close(completed=completed)
    if solution.status < 0:
        last = np.abs(np.asarray(where["x"], dtype=float))
        worst = int(np.argmax(last))
        raise BondGraphError(
            f"model {name!r}: the solver {method} failed at t = {where['t']:.6g} of [{start:g}, {end:g}]: "
            f"{solution.message} (largest state then: |{model.states[worst]}| = {last[worst]:.3g}; "
            "the solution may blow up there)"
        )
    stats = _stats(parts, times is None)
    t_all, x_all = _joined(parts, times is None)
    return _result(model, name, t_all, x_all, inputs, method, reason, True, str(solution.message), stats)


def _stats(parts: Sequence[tuple[str, Any]], steps_kept: bool) -> dict[str, int]:
    """The solver statistics of one solution or of the parts of a switched one.

    ``nfev``, ``njev``, ``nlu`` and ``steps`` (-1 when the report times hide
    them) are the totals; after a switch each part's are kept too, as
    ``RK45.nfev``, ``Radau.nfev``, ...
    """
    counts: dict[str, int] = {"nfev": 0, "njev": 0, "nlu": 0, "steps": 0}
    for method, solution in parts:
        own = {"nfev": int(solution.nfev), "njev": int(solution.njev), "nlu": int(solution.nlu),
               "steps": max(0, len(solution.t) - 1) if steps_kept else -1}
        for key, value in own.items():
            counts[key] += value
            if len(parts) > 1:
                counts[qualified(method, key)] = value  # RK45.nfev: the count of a part
    if not steps_kept:
        counts["steps"] = -1
    return counts


def _joined(parts: Sequence[tuple[str, Any]], steps_kept: bool) -> tuple[np.ndarray, np.ndarray]:
    """The times and states of the parts of a solution, one after the other (a switch's time once)."""
    times, states = [], []
    for k, (_, solution) in enumerate(parts):
        skip = 1 if k and steps_kept and solution.t.size else 0  # the first time of a later part is the switch
        times.append(np.asarray(solution.t)[skip:])
        states.append(np.asarray(solution.y).reshape(-1, solution.t.size)[:, skip:])
    return np.concatenate(times), np.concatenate(states, axis=1)


#: Bytes per element of the matrices an implicit solver keeps with a dense Jacobian (the Jacobian, the
#: identity, Radau's real and complex LU factors and a scratch copy: 6 numbers).
_IMPLICIT_MATRICES = 6 * FLOAT


def _solver_budget(
    name: str, budget: Budget, method: str, n: int, rows: int, times: np.ndarray | None, sparse: bool,
) -> Budget:
    """``budget`` for ``method`` on ``n`` states: the result and matrices checked, the kept steps counted."""
    matrices = float(_IMPLICIT_MATRICES * n * n) if method in _IMPLICIT and not sparse else 0.0
    parts = []
    if times is not None:
        parts.append(f"the result at {times.size} report times ({_rows_text(rows)})")
    if matrices:
        parts.append(f"the {n} x {n} matrices of {method}")
    fixed = (result_bytes(times.size, rows) if times is not None else 0.0) + matrices
    if parts:
        refuse_memory(fixed, budget.max_memory, f"model {name!r}: {' and '.join(parts)}",
                      "give fewer report times" if times is not None else "")
    # Without report times solve_ivp keeps every step: the state and its record, then the result's row.
    kept = 0.0 if times is not None else FLOAT * n + STEP_OVERHEAD + result_bytes(1, rows)
    return budget.keeping(fixed, kept)


def _result(
    model: NumericModel, name: str, times: np.ndarray, x: np.ndarray, inputs: Callable[[float], np.ndarray],
    method: str, reason: str, success: bool, message: str, stats: Mapping[str, int] | None = None,
) -> SimulationResult:
    u = np.array([inputs(time) for time in times]).T.reshape(len(model.inputs), len(times))
    y = np.array([model.output(time, x[:, k], u[:, k]) for k, time in enumerate(times)]).T
    y = y.reshape(len(model.outputs), len(times))
    bad = ~np.isfinite(y)
    if bad.any():
        row, column = np.argwhere(bad)[0]
        raise DomainError(
            f"model {name!r}: output {model.outputs[row]} is not finite at t = {times[column]:.6g}",
            time=float(times[column]),
        )
    return SimulationResult(
        t=times, states=model.states, inputs=model.inputs, outputs=model.outputs, x=x, u=u, y=y,
        method=method, method_reason=reason, success=success, message=message, name=name,
        stats=dict(stats or {}),
    )


def linear_numeric(system: LinearSystem) -> NumericModel:
    """A LinearSystem as a NumericModel: ``A x + B u``, ``C x + D u``, Jacobian ``A``."""
    a, b, c, d = (
        m if hasattr(m, "tocsr") else np.asarray(m, dtype=float) for m in (system.A, system.B, system.C, system.D)
    )
    m = len(system.inputs)

    def rhs(t: float, x: np.ndarray, u: np.ndarray | None) -> np.ndarray:
        return np.asarray(a @ x + b @ (np.zeros(m) if u is None else u), dtype=float)

    def output(t: float, x: np.ndarray, u: np.ndarray | None) -> np.ndarray:
        return np.asarray(c @ x + d @ (np.zeros(m) if u is None else u), dtype=float)

    plain = NumericModel(states=system.states, inputs=system.inputs, outputs=system.outputs, rhs=rhs, output=output,
                         jacobian=lambda t, x, u: a)
    return checked_model(plain, system.name, origin=(linear_numeric, (system,)))


def _exact_linear(eqs: StateEquations, parameters: Mapping[str, float] | None) -> LinearSystem:
    """A, B, C, D of a linear time-invariant model; constant terms become the input ``1``."""
    values: dict[sympy.Basic, float | None] = dict(eqs.parameters)
    for symbol in eqs.parameters:
        if parameters and symbol.name in parameters:
            values[symbol] = float(parameters[symbol.name])
    if not is_linear_time_invariant(eqs):
        variables = [*eqs.state_symbols, *eqs.input_symbols, *eqs.derivative_symbols]
        for label, rows, exprs in (("state", eqs.states, eqs.rhs), ("output", eqs.outputs, eqs.output_rhs)):
            for name, expr in zip(rows, exprs, strict=True):
                if not _is_linear(expr.xreplace({s: v for s, v in values.items() if v is not None}), variables):
                    raise BondGraphError.about(
                        "method", f"'control' needs a linear, time-invariant model; model {eqs.model.name!r} has "
                        f"the {label} equation {name}' = {sympy.sstr(expr)}",
                        advice="use a solve_ivp method, or simulate eqs.linearize(at=...) for small deviations",
                    )
    system, f0, y0 = _matrices_and_offsets(eqs, parameters, values)
    if not (np.any(f0) or np.any(y0)):
        return system
    return LinearSystem(
        system.A, np.column_stack([system.B, f0]), system.C, np.column_stack([system.D, y0]),
        system.states, (*system.inputs, "1"), system.outputs,
    )


def _matrices_and_offsets(
    eqs: StateEquations, parameters: Mapping[str, float] | None, values: Mapping[sympy.Basic, float | None]
) -> tuple[LinearSystem, np.ndarray, np.ndarray]:
    """The linear system of an affine model and its rates and outputs at the zero state and inputs.

    From the tape when the model has one (no symbolic Jacobian, no
    substitution row by row), else from ``eqs.linearize``.
    """
    fast = tape_linearization(eqs, parameter_values(eqs, parameters)) if is_linear_time_invariant(eqs) else None
    if fast is not None:
        a, b, c, d, f0, y0 = fast
        inputs = eqs.inputs + tuple(s.name for s in eqs.derivative_symbols)
        point = {name: 0.0 for name in (*eqs.states, *inputs)}
        system = LinearSystem(A=a, B=b, C=c, D=d, states=eqs.states, inputs=inputs, outputs=eqs.outputs,
                              operating_point=point, name=eqs.model.name)
        return system, f0, y0
    system = eqs.linearize(parameters=parameters) if parameters else eqs.linearize()
    zero: dict[sympy.Basic, float | None] = {
        s: 0.0 for s in (*eqs.state_symbols, *eqs.input_symbols, *eqs.derivative_symbols)
    }
    known = {**{s: v for s, v in values.items() if v is not None}, **zero}
    f0 = np.array([float(e.xreplace(known)) for e in eqs.rhs])
    y0 = np.array([float(e.xreplace(known)) for e in eqs.output_rhs])
    return system, f0, y0


def _is_linear(expr: sympy.Expr, variables: Sequence[sympy.Symbol]) -> bool:
    if expr.has(TIME):
        return False
    if not variables:
        return True
    try:
        poly = sympy.Poly(expr, *variables)
    except sympy.PolynomialError:
        return False
    return bool(poly.total_degree() <= 1)


def _control_bytes(times: float, rows: int) -> float:
    """Bytes of the exact response at ``times`` times: the result, and the arrays of the stepping."""
    return result_bytes(times, rows) + FLOAT * rows * float(times)


def _simulate_linear(
    system: LinearSystem, t: object, x0: object, u: InputSpec, t_eval: object, reason: str, name: str,
    budget: Budget | None = None,
) -> SimulationResult:
    budget = budget or Budget()
    rows = 1 + len(system.states) + len(system.inputs) + len(system.outputs)
    start, end, times = _time_span(t, t_eval, rows, budget, name)
    count = times.size if times is not None else _CONTROL_POINTS
    refuse_memory(_control_bytes(count, rows), budget.max_memory,
                  f"model {name!r}: the exact response at {count} report times ({_rows_text(rows)})",
                  "give fewer report times")
    grid = times if times is not None else np.linspace(start, end, _CONTROL_POINTS)
    steps = np.diff(grid)
    if steps.size and not np.allclose(steps, steps.mean(), rtol=1e-9, atol=0.0):
        raise ParameterError(
            "method 'control': the exact response needs equally spaced times; "
            "give t as an end time or as numpy.linspace(...)"
        )
    constant = system.inputs[-1:] == ("1",)
    names = system.inputs[:-1] if constant else system.inputs
    state = initial_state(system.states, x0, name)
    inputs = input_function(names, u, name)
    a, b = np.asarray(system.A, float), np.asarray(system.B, float)
    c, d = np.asarray(system.C, float), np.asarray(system.D, float)

    def signals(times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The inputs at ``times``, and with the constant 1 of an affine model's offset."""
        signal = np.array([inputs(time) for time in times]).T.reshape(len(names), times.size)
        return signal, (np.vstack([signal, np.ones((1, times.size))]) if constant else signal)

    if grid[0] > start:  # the state is given at the start of the span, not at the first report time
        state = _state_at(a, b, start, float(grid[0]), steps, signals, state, budget, name, rows)
    signal, full = signals(grid)
    x = linear_response(a[None], b[None], state, grid, full)[0]
    with np.errstate(over="ignore", invalid="ignore"):  # a response that overflows is diagnosed below
        y = c @ x + d @ full
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        step = float(steps.mean()) if steps.size else end - start
        raise DomainError(
            f"model {name!r}: the exact response over [{start:g}, {end:g}] is not finite: "
            + linear_overflow(a, end - start, step)
        )
    return SimulationResult(
        t=grid, states=system.states, inputs=tuple(names), outputs=system.outputs, x=x, u=signal, y=y,
        method="control", method_reason=reason, success=True,
        message="exact response by the matrix exponential", name=name,
    )


_LARGEST_EXPONENT = math.log(float(np.finfo(float).max))  # exp(709.78) is the largest float


def linear_overflow(a: np.ndarray, span: float, step: float) -> str:
    """Why the exact response of ``dx/dt = A x + B u`` over ``span`` in steps of ``step`` is not finite.

    An unstable mode that grows past the largest float over the span; else
    steps so long that the matrix exponential of one is not taken (a stable
    model over a span of ``1e308``); else inputs or initial values too
    large for floats.

    Examples
    --------
    >>> a = np.array([[-4.0, -10.0], [2.0, 0.0]])   # eigenvalues -2 +/- 4j
    >>> print(linear_overflow(a, 1e308, 1e305))  # doctest: +NORMALIZE_WHITESPACE
    each of its steps is 1e+305 s long, and the matrix exponential exp(A h) of a step that long overflows
    (|lambda| h = 4.47e+305); the model is stable (its slowest mode decays as exp(-2 t), so it settles within
    about 2.5 s): give a shorter span
    """
    eigenvalues = np.linalg.eigvals(a) if a.size and np.all(np.isfinite(a)) else np.zeros(0, complex)
    growth = float(np.max(eigenvalues.real, initial=-math.inf))
    if growth > 0 and growth * span > _LARGEST_EXPONENT:
        worst = eigenvalues[int(np.argmax(eigenvalues.real))]
        return (
            f"the model is unstable (eigenvalue {worst:.4g}): its response grows as exp({growth:.4g} t) and passes "
            f"the largest float (1.8e+308) after about t = {_LARGEST_EXPONENT / growth:.3g} s of the span; "
            "give a shorter span"
        )
    fastest = float(np.max(np.abs(eigenvalues), initial=0.0))
    if a.size and float(np.abs(a).sum(axis=0).max()) * step > LONG_STEP:  # the rule of hold_matrices
        if growth < 0:
            slowest = float(np.min(-eigenvalues.real))
            settles = (
                f"the model is stable (its slowest mode decays as exp(-{slowest:.4g} t), so it settles within "
                f"about {5 / slowest:.3g} s)"
            )
        else:
            settles = "the model has modes that do not decay"
        return (
            f"each of its steps is {step:.3g} s long, and the matrix exponential exp(A h) of a step that long "
            f"overflows (|lambda| h = {fastest * step:.3g}); {settles}: give a shorter span"
        )
    return "its inputs or initial state are too large for floats (a float holds at most 1.8e+308)"


def _state_at(
    a: np.ndarray, b: np.ndarray, start: float, until: float, steps: np.ndarray,
    signals: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]], state: np.ndarray, budget: Budget, name: str,
    rows: int,
) -> np.ndarray:
    """The exact state at ``until`` from ``state`` at ``start``, on a grid as fine as the report times.

    That grid's steps count against ``max_steps``, and its arrays against
    ``max_memory``, before it is made.
    """
    spacing = float(steps.mean()) if steps.size else until - start
    ratio = (until - start) / spacing  # may overflow to inf: too many steps either way
    count = max(1.0, float(math.ceil(ratio)) if math.isfinite(ratio) else math.inf)
    limit = budget.limit("exact")
    if count > limit:
        detail = (
            f"model {name!r}: the exact response steps from the start of the span, t = {start:g}, to the first "
            f"report time, t = {until:g}, as finely as the report times ({spacing:.3g} s apart): {count:.6g} "
            f"steps, more than the budget max_steps = {limit:g}"
        )
        fix = f"give report times from t = {start:g}"
        raise BudgetError(f"{detail}; {steps_advice(fix)}", "max_steps", limit, count, detail)
    refuse_memory(_control_bytes(count + 1, rows), budget.max_memory,
                  f"model {name!r}: the exact response at the {count + 1:.6g} times up to the first report time",
                  f"give report times from t = {start:g}")
    grid = np.linspace(start, until, int(count) + 1)
    return linear_response(a[None], b[None], state, grid, signals(grid)[1])[0, :, -1]


# -- step response ------------------------------------------------------------
@located
def step_response(
    eqs: StateEquations | LinearSystem,
    input: str,
    timepts: float | Sequence[float] | np.ndarray,
    *,
    amplitude: float = 1.0,
    **options: Any,
) -> SimulationResult:
    """The response from rest to a step of one input at ``t = 0``, the others held at 0.

    Parameters
    ----------
    eqs : StateEquations or LinearSystem
    input : str
        The input that steps.
    timepts : float or array_like
        End time or times, as ``t`` of :func:`simulate` (named as
        python-control 0.10 names it).
    amplitude : float
        Height of the step.
    **options
        Passed on to :func:`simulate` (``method``, ``rtol``, ``t_eval``, the budgets ``max_steps`` and
        ``max_memory``, ...).

    Notes
    -----
    The input is held at ``amplitude`` over the whole span, so the
    derivative of an input that a dependent storage needs is 0: the impulse
    at the jump itself is not part of the response.

    Examples
    --------
    >>> from bondgraph import BondGraph, derive_equations
    >>> from bondgraph.simulation import step_response
    >>> bg = BondGraph("rc").add("V", "Se", input="u").add("J", "1")
    >>> _ = bg.add("R1", "R", value=1.0).add("C1", "C", value=0.5)
    >>> for a, b in [("V", "J"), ("J", "R1"), ("J", "C1")]:
    ...     _ = bg.connect(a, b)
    >>> r = step_response(derive_equations(bg, outputs=["C1.e"]), "u", timepts=2.0, amplitude=3.0)
    >>> round(float(r["C1.e"][-1]), 5)   # 3 (1 - exp(-4))
    2.94505
    """
    check_equations(eqs)
    names = eqs.inputs
    plain, _ = split_inputs(names)
    if not isinstance(input, str) or input not in plain:
        shown = repr(input) if isinstance(input, str) else describe(input)
        kind = ParameterError if isinstance(input, str) else ParameterTypeError
        raise kind(
            f"step_response: {shown} is not an input; expected one of {', '.join(plain) or '(none)'}", [str(input)]
        )
    if "x0" in options:
        raise ParameterError("step_response starts from rest; use simulate() for another initial state", ["x0"])
    height = check_real(amplitude, "amplitude", "a finite number")
    _time_span(timepts, options.get("t_eval"), argument="timepts")  # named as the caller names it
    u = {name: (height if name == input else 0.0) for name in plain}
    return simulate(eqs, timepts, None, u, **options)

