"""What a study runs: the parameter sets, checked before any run, and the settings every run shares.

A study is planned in the calling process: the grid (or the samples, all drawn
up front from one :class:`numpy.random.Generator`), the fixed parameters, the
outputs, the time grid, the initial state and the inputs are checked here, so
that a bad argument is a :class:`~bondgraph.errors.ParameterError` before the
first run. What the runs share is one picklable :class:`Task`; the parameter
values of each run travel with its chunk.

The memory of the study (its grid or sample, and the dataset of its results:
:func:`study_bytes`) is estimated before the grid is built or the sample
drawn, and a study past ``max_memory`` is refused with the estimate
(:func:`study_budget`).
"""

from __future__ import annotations

import math
import uuid
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import sympy

from ..checks import check_array, check_end_time, check_real, check_times, describe, is_real
from ..derive.equations import StateEquations
from ..errors import BondGraphError, ParameterError
from ..numeric.compiled import lambdified
from ..numeric.values import check_equations
from ..simulation.budget import ERROR_CHARACTERS, FLOAT, MAX_MEMORY, Budget, format_bytes, refuse_memory
from ..simulation.choice import MIDPOINT_METHOD, constant_inputs, is_linear_time_invariant
from ..simulation.signals import InputSpec, input_function
from ..simulation.solvers import _tolerances, initial_state

__all__ = [
    "METRICS", "DEFAULT_POINTS", "Plan", "Task", "plan_grid", "plan_samples", "study_budget", "study_bytes", "task_for",
]

#: The step metrics a study can record (fields of :class:`bondgraph.analysis.StepMetrics`).
METRICS = (
    "settling_time", "peak_time", "overshoot", "rise_time", "steady_state", "peak", "undershoot",
    "settling_min", "settling_max",
)
#: Report times when ``t`` is an end time: as many as simulate's exact response gives.
DEFAULT_POINTS = 1001
_RESERVED = ("time", "run", "state", "mode", "output", "error", "final_state", "eigenvalues")
_METHODS = ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA", "control", MIDPOINT_METHOD)


@dataclass(frozen=True, eq=False)
class Task:
    """What every run of one study shares; sent once to each worker (it pickles with the equations).

    ``token`` names the study, so that a worker compiles the equations once
    and reuses them for every chunk of runs it is given.
    """

    eqs: StateEquations
    swept: tuple[str, ...]
    fixed: Mapping[str, float]
    times: np.ndarray
    x0: np.ndarray
    u: Any
    held: Mapping[str, float] | None  # constant inputs, for the exact linear response
    outputs: tuple[str, ...]
    metrics: tuple[str, ...]
    metrics_input: str | None
    final_state: bool
    eigenvalues: bool
    method: str | None
    options: Mapping[str, Any]
    exact: bool  # linear, time-invariant, constant inputs: the exact response by the matrix exponential
    fail_fast: bool
    token: str = field(default_factory=lambda: uuid.uuid4().hex)


@dataclass(frozen=True, eq=False)
class Plan:
    """The runs of a study: ``values[r, j]`` is parameter ``names[j]`` in run ``r``.

    ``dims``/``shape`` are the run dimensions of the dataset (one per swept
    parameter for a full grid, else ``("run",)``), ``coords`` their values.
    """

    names: tuple[str, ...]
    values: np.ndarray
    dims: tuple[str, ...]
    shape: tuple[int, ...]
    coords: Mapping[str, tuple[tuple[str, ...], np.ndarray]]
    notes: Mapping[str, Any] = field(default_factory=dict)

    @property
    def runs(self) -> int:
        return int(self.values.shape[0])


def _model_parameters(eqs: StateEquations) -> dict[str, float | None]:
    return {s.name: (None if v is None else float(v)) for s, v in eqs.parameters.items()}


def _check_names(eqs: StateEquations, names: Sequence[str], argument: str) -> None:
    known = _model_parameters(eqs)
    odd = [n for n in names if not isinstance(n, str)]
    if odd:
        raise ParameterError(f"{argument}: expected parameter names (strings), found {describe(odd[0])}", [argument])
    unknown = [n for n in names if n not in known]
    if unknown:
        raise ParameterError(
            f"{argument}: {', '.join(unknown)} {'is' if len(unknown) == 1 else 'are'} not a parameter of "
            f"model {eqs.model.name!r}; its parameters are {', '.join(known) or '(none)'}", unknown,
        )
    clash = [n for n in names if n in _RESERVED or n in eqs.outputs or n in eqs.states]
    if clash:
        raise ParameterError(
            f"{argument}: the parameter name {clash[0]!r} is also the name of a study's dimension or "
            "variable; rename the parameter", clash,
        )


def _values(name: str, given: object, argument: str) -> np.ndarray:
    if isinstance(given, (str, bytes, Mapping)) or given is None or is_real(given):
        raise ParameterError(
            f"{argument}[{name!r}]: expected a sequence of finite numbers, found {describe(given)}", [name]
        )
    try:
        array = np.asarray(given, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(
            f"{argument}[{name!r}]: expected a sequence of finite numbers, found {describe(given)}", [name]
        ) from None
    if array.ndim != 1:
        raise ParameterError(f"{argument}[{name!r}]: expected a flat sequence of numbers, found shape {array.shape}",
                             [name])
    if array.size == 0:
        raise ParameterError(f"{argument}[{name!r}]: the grid is empty; give at least one value", [name])
    if not np.all(np.isfinite(array)):
        raise ParameterError(f"{argument}[{name!r}]: expected finite numbers, found {array[~np.isfinite(array)][0]}",
                             [name])
    return array


def fixed_values(eqs: StateEquations, swept: Sequence[str], parameters: object) -> dict[str, float]:
    """The values of the parameters not swept: the model's, replaced by ``parameters``; all present."""
    if parameters is not None and not isinstance(parameters, Mapping):
        raise ParameterError(
            f"parameters: expected a mapping of parameter names to numbers, or None, found {describe(parameters)}",
            ["parameters"],
        )
    given = dict(parameters or {})
    _check_names(eqs, list(given), "parameters")
    both = [n for n in given if n in swept]
    if both:
        raise ParameterError(f"parameters: {', '.join(both)} is both swept and fixed; give it once", both)
    fixed: dict[str, float] = {}
    missing = []
    for name, value in _model_parameters(eqs).items():
        if name in swept:
            continue
        chosen = given.get(name, value)
        if chosen is None:
            missing.append(name)
            continue
        fixed[name] = check_real(chosen, f"parameters[{name!r}]", names=[name])
    if missing:
        raise ParameterError(
            f"model {eqs.model.name!r}: no value for parameter(s) {', '.join(missing)}; sweep them or give "
            "them in parameters=", missing,
        )
    return fixed


def study_bytes(
    runs: float, swept: int, times: int, outputs: int, states: int, metrics: int = 0,
) -> float:
    """An upper estimate of the bytes of a study of ``runs`` runs, made before anything is allocated.

    Per run: its ``swept`` parameter values (the grid or the draws, their
    mesh and the coordinates: 4 copies), each recorded output at each
    report time twice (the results gathered, and the dataset's copy), the
    final state and the eigenvalues (complex), the step metrics twice, and
    the message of a failed run (:data:`~bondgraph.simulation.budget.ERROR_CHARACTERS`
    characters of 4 bytes).

    >>> study_bytes(1000**2, 2, 201, 1, 2)   # a 1000 x 1000 sweep of one output at 201 times
    4360000000.0
    """
    numbers = 4 * swept + 2 * outputs * times + 3 * states + 2 * outputs * metrics + 1
    return float(runs) * (FLOAT * numbers + 4 * ERROR_CHARACTERS)


def study_budget(
    eqs: StateEquations, kind: str, swept: Sequence[str], *, t: object, outputs: object, metrics: object,
    max_memory: float,
) -> Callable[[int], None]:
    """The check of a study's size: called with its number of runs before its grid or sample is made.

    ``t``, ``outputs`` and ``metrics`` are read (and checked) when it is
    called, so that an argument of the grid or the sample is refused first.
    """

    def fits(runs: int) -> None:
        times = report_times(t, max_memory)
        rows = recorded_outputs(eqs, outputs)
        asked = metric_names(metrics)
        needed = study_bytes(runs, len(swept), times.size, len(rows), len(eqs.states), len(asked))
        refuse_memory(
            needed, max_memory,
            f"{kind} of model {eqs.model.name!r}: {runs} runs of {len(rows)} output(s) at {times.size} report times "
            f"({format_bytes(needed / max(runs, 1))} a run: the results, their dataset and the parameter values)",
            "give fewer runs or report times",
        )

    return fits


def report_times(t: object, max_memory: float = MAX_MEMORY) -> np.ndarray:
    """The common report times of a study: ``t`` itself, or :data:`DEFAULT_POINTS` from 0 to the end time ``t``."""
    if is_real(t) or (isinstance(t, np.ndarray) and t.ndim == 0):
        return np.linspace(0.0, check_end_time(t, "t"), DEFAULT_POINTS)
    count = t.size if isinstance(t, np.ndarray) else (len(t) if hasattr(t, "__len__") else 1)
    refuse_memory(2 * FLOAT * count, max_memory, f"t: the {count} report times", "give fewer report times")
    return check_times(t, "t", expected="a positive end time or at least 2 finite, increasing times")


def recorded_outputs(eqs: StateEquations, outputs: object) -> tuple[str, ...]:
    """The outputs (or states) a study records: ``outputs``, each one of the model's; default its outputs."""
    name = eqs.model.name
    if outputs is None:
        return tuple(eqs.outputs) or tuple(eqs.states)
    if isinstance(outputs, str) or not isinstance(outputs, Sequence):
        raise ParameterError(f"outputs: expected a list of output or state names, found {describe(outputs)}",
                             ["outputs"])
    chosen = tuple(outputs)
    unknown = [o for o in chosen if not isinstance(o, str) or (o not in eqs.outputs and o not in eqs.states)]
    if unknown:
        raise ParameterError(
            f"outputs: {', '.join(map(str, unknown))} {'is' if len(unknown) == 1 else 'are'} neither an output "
            f"nor a state of model {name!r}; its outputs are {', '.join(eqs.outputs) or '(none)'} and its "
            f"states {', '.join(eqs.states) or '(none)'} (derive the equations with outputs=[...] for others)",
            [str(o) for o in unknown],
        )
    if not chosen:
        raise ParameterError("outputs: expected at least one output or state name", ["outputs"])
    return chosen


def metric_names(metrics: object) -> tuple[str, ...]:
    """The step metrics a study records, each one of :data:`METRICS`."""
    if metrics is None:
        return ()
    if isinstance(metrics, str) or not isinstance(metrics, Sequence):
        raise ParameterError(f"metrics: expected a list of step-metric names, found {describe(metrics)}",
                             ["metrics"])
    chosen = tuple(metrics)
    odd = [m for m in chosen if m not in METRICS]
    if odd:
        raise ParameterError(
            f"metrics: {', '.join(map(str, odd))} not known; expected some of {', '.join(METRICS)}",
            [str(m) for m in odd],
        )
    return chosen


def plan_grid(
    eqs: StateEquations, grid: object, zipped: bool, fits: Callable[[int], None] | None = None,
) -> Plan:
    """The runs of a sweep: every combination of the values (``zipped``: the i-th of each).

    ``fits`` (see :func:`study_budget`) is given the number of runs before
    the grid is built.
    """
    check_equations(eqs, linear=False)
    if not isinstance(grid, Mapping) or not grid:
        raise ParameterError(
            f"grid: expected a mapping of parameter names to sequences of values, found {describe(grid)}",
            ["grid"],
        )
    names = tuple(grid)
    _check_names(eqs, names, "grid")
    columns = [_values(name, grid[name], "grid") for name in names]
    if zipped:
        lengths = {name: c.size for name, c in zip(names, columns)}
        if len(set(lengths.values())) > 1:
            shown = ", ".join(f"{n}: {k}" for n, k in lengths.items())
            raise ParameterError(f"grid: zipped=True needs values of one length for every parameter, found {shown}",
                                 list(names))
        if fits is not None:
            fits(int(columns[0].size))
        values = np.column_stack(columns)
        coords = {name: (("run",), c) for name, c in zip(names, columns)}
        return Plan(names, values, ("run",), (values.shape[0],), {"run": (("run",), np.arange(values.shape[0])),
                                                                    **coords})
    if fits is not None:
        fits(math.prod(c.size for c in columns))  # exact, before anything of that size is made
    mesh = np.meshgrid(*columns, indexing="ij")
    values = np.column_stack([m.reshape(-1) for m in mesh])
    coords = {name: ((name,), c) for name, c in zip(names, columns)}
    return Plan(names, values, names, tuple(c.size for c in columns), coords)


def _sampler(name: str, distribution: object) -> Callable[[np.random.Generator, int], np.ndarray]:
    """A function ``(generator, k) -> k values`` drawing parameter ``name``, which checks what it is given.

    A distribution's ``rvs`` (or the function given) must return ``k`` real,
    finite numbers, as an array of shape ``(k,)``: text, complex numbers,
    booleans, another shape, NaN or an infinity are refused, naming the
    parameter and what was returned, and so is a sampler that raises.
    """
    argument = f"distributions[{name!r}]"
    rvs = getattr(distribution, "rvs", None)
    if callable(rvs):
        def draw(rng: np.random.Generator, n: int) -> object:
            return rvs(size=n, random_state=rng)
    elif callable(distribution):
        draw = distribution
    else:
        raise ParameterError(
            f"{argument}: expected a scipy.stats distribution (with .rvs) or a function "
            f"(generator, n) -> n values, found {describe(distribution)}", [name],
        )

    def sample(rng: np.random.Generator, n: int) -> np.ndarray:
        try:
            returned = draw(rng, n)
        except BondGraphError:
            raise
        except Exception as error:  # the caller's sampler: say which one, and what went wrong
            raise ParameterError(f"{argument}: drawing {n} values raised {type(error).__name__}: {error}",
                                 [name]) from None
        return _drawn(returned, n, argument, name)

    return sample


def _drawn(returned: object, n: int, argument: str, name: str) -> np.ndarray:
    """What a sampler returned, as ``n`` real, finite numbers; else a ParameterError saying what it was."""
    expected = f"{n} real, finite number{'s' if n != 1 else ''} (an array of shape ({n},))"
    given: Any = returned
    try:
        shape = np.shape(given)
    except (TypeError, ValueError):  # ragged nested lists
        shape = None
    if shape != (n,) or isinstance(returned, (str, bytes)):
        plain = shape is None or not shape or isinstance(returned, np.ndarray)  # describe gives an array's shape
        found = describe(returned) if plain else f"{describe(returned)} of shape {shape}"
        raise ParameterError(f"{argument}: expected {expected}, found {found}", [name])
    values = check_array(returned, argument, n, [name], finite=False, expected=expected)
    bad = np.flatnonzero(~np.isfinite(values))
    if bad.size:
        raise ParameterError(
            f"{argument}: expected {expected}, found {values[bad[0]]} (draw {int(bad[0])} of {n}; "
            f"{bad.size} not finite)", [name],
        )
    return values


def plan_samples(
    eqs: StateEquations, distributions: object, n: object, seed: object, fixed: Mapping[str, float],
    truncate: bool, fits: Callable[[int], None] | None = None,
) -> Plan:
    """The runs of a Monte Carlo study: ``n`` parameter sets drawn up front from one generator.

    Each parameter is drawn in the order given, ``n`` values at a time, from
    ``numpy.random.default_rng(seed)``. Sets that give an element a value it
    cannot have (a non-positive capacitance or inertia, a negative
    resistance) are refused, or with ``truncate`` drawn again, whole sets in
    the same order, until every set is valid: the samples then follow the
    distributions truncated to the valid region. ``fits`` (see
    :func:`study_budget`) is given ``n`` before anything is drawn.
    """
    check_equations(eqs, linear=False)
    if not isinstance(distributions, Mapping) or not distributions:
        raise ParameterError(
            f"distributions: expected a mapping of parameter names to distributions, found {describe(distributions)}",
            ["distributions"],
        )
    if not (isinstance(n, (int, np.integer)) and not isinstance(n, bool) and n > 0):
        raise ParameterError(f"n: expected a positive number of runs, found {describe(n)}", ["n"])
    count = int(n)
    names = tuple(distributions)
    _check_names(eqs, names, "distributions")
    samplers = [_sampler(name, distributions[name]) for name in names]
    try:
        rng = np.random.default_rng(seed)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ParameterError(f"seed: expected an integer, a numpy Generator or None, found {describe(seed)}",
                             ["seed"]) from None

    def draw(k: int) -> np.ndarray:  # each sampler's k values are checked as it returns them
        return np.column_stack([sample(rng, k) for sample in samplers])

    if fits is not None:
        fits(count)
    values = draw(count)
    rounds = 0
    while True:
        bad, reasons = element_problems(eqs, names, values, fixed)
        if not bad.any():
            break
        if not truncate:
            raise ParameterError(
                f"model {eqs.model.name!r}: {int(bad.sum())} of {count} parameter sets give values the model "
                f"cannot have: {'; '.join(reasons.values())}; pass truncate=True to draw those sets again",
                list(reasons),
            )
        rounds += 1
        if rounds > 1000:
            raise ParameterError(
                f"model {eqs.model.name!r}: after 1000 draws {int(bad.sum())} parameter sets still give values "
                f"the model cannot have ({'; '.join(reasons.values())}); the distributions put almost no "
                "probability where the model is defined", list(reasons),
            )
        values[bad] = draw(int(bad.sum()))
    coords = {"run": (("run",), np.arange(count))}
    coords.update({name: (("run",), values[:, j].copy()) for j, name in enumerate(names)})
    return Plan(names, values, ("run",), (count,), coords, {"redrawn_rounds": rounds})


_NO_STATES = np.zeros(0)


def element_problems(
    eqs: StateEquations, names: Sequence[str], values: np.ndarray, fixed: Mapping[str, float]
) -> tuple[np.ndarray, dict[str, str]]:
    """Which runs give an element a value it cannot have, and a message per element."""
    symbols = {s.name: s for s in eqs.parameters}
    bad = np.zeros(values.shape[0], dtype=bool)
    reasons: dict[str, str] = {}
    for element_name, expression in eqs.element_values.items():
        expr = sympy.sympify(expression)
        free = {s.name for s in expr.free_symbols}
        if not free or not free <= set(symbols) or not free & set(names):
            continue  # a number (checked when the model was built), a law of the states, or not swept
        used = sorted(free)
        function = lambdified([expr], [], [], (1,), [symbols[k] for k in used])
        arguments = np.array([values[:, list(names).index(k)] if k in names else np.full(values.shape[0], fixed[k])
                              for k in used])  # one row per parameter, one column per run: each run at once
        with np.errstate(all="ignore"):
            numbers = np.broadcast_to(function(0.0, _NO_STATES, None, arguments)[0], (values.shape[0],))
        element = eqs.model.element(element_name)
        problem_of = element.spec.admissible.problem
        here = np.array([not math.isfinite(v) or problem_of(element, float(v)) is not None for v in numbers])
        if here.any():
            first = int(np.argmax(here))
            problem = problem_of(element, float(numbers[first])) if math.isfinite(numbers[first]) else (
                f"element {element_name!r}: its value is not a finite number")
            reasons[element_name] = f"{int(here.sum())} give element {element_name!r} such a value ({problem})"
            bad |= here
    return bad, reasons


def task_for(
    eqs: StateEquations, plan: Plan, fixed: Mapping[str, float], *, t: object, x0: object, u: InputSpec,
    outputs: object, metrics: object, metrics_input: object, final_state: bool, eigenvalues: bool,
    method: object, rtol: object, atol: object, max_step: object, fail_fast: bool,
    max_steps: object = None, max_memory: object = MAX_MEMORY,
) -> Task:
    """The checked settings every run shares; ``max_steps`` and ``max_memory`` bound each run."""
    name = eqs.model.name
    budget = Budget.checked(max_steps, max_memory)
    times = report_times(t, budget.max_memory)
    chosen = recorded_outputs(eqs, outputs)
    if method is not None and method not in _METHODS:
        raise ParameterError(f"method: expected one of {', '.join(_METHODS)} or None, found {describe(method)}",
                             ["method"])
    rtol_, atol_, max_step_ = _tolerances(rtol, atol, max_step)
    state = initial_state(eqs.states, x0, name)
    inputs = eqs.inputs + tuple(s.name for s in eqs.derivative_symbols)
    input_function(inputs, u, name)  # refuses a missing or unknown input now
    linear = is_linear_time_invariant(eqs)
    held = constant_inputs(inputs, u, float(times[0])) if linear else None
    exact = linear and held is not None and method in (None, "control")
    chosen_metrics = metric_names(metrics)
    if chosen_metrics and not linear:
        raise ParameterError(
            f"metrics: step metrics are read from the linear model, and model {name!r} is not linear and "
            "time-invariant; record the outputs instead", ["metrics"],
        )
    if metrics_input is not None and metrics_input not in eqs.inputs:
        raise ParameterError(f"metrics_input: expected one of {', '.join(eqs.inputs) or '(none)'}, found "
                             f"{describe(metrics_input)}", ["metrics_input"])
    if chosen_metrics and metrics_input is None and len(eqs.inputs) != 1:
        raise ParameterError(f"metrics_input: model {name!r} has inputs {', '.join(eqs.inputs) or '(none)'}; "
                             "name the one that steps", ["metrics_input"])
    bad, reasons = element_problems(eqs, plan.names, plan.values, fixed)
    if bad.any():
        raise ParameterError(
            f"model {name!r}: {int(bad.sum())} of {plan.runs} runs give values the model cannot have: "
            + "; ".join(reasons.values()), list(reasons),
        )
    return Task(
        eqs=eqs, swept=plan.names, fixed=dict(fixed), times=times, x0=state, u=u, held=held, outputs=chosen,
        metrics=chosen_metrics, metrics_input=metrics_input if isinstance(metrics_input, str) else None,
        final_state=bool(final_state), eigenvalues=bool(eigenvalues),
        method=method if isinstance(method, str) else None,
        options={"rtol": rtol_, "atol": atol_, "max_step": max_step_, "max_steps": budget.max_steps,
                 "max_memory": budget.max_memory},
        exact=exact, fail_fast=bool(fail_fast),
    )
