"""Parameter sweeps and Monte Carlo studies of state equations.

:func:`sweep` runs a model over a grid of parameter values, :func:`monte_carlo`
over parameter sets drawn from distributions; both return an
``xarray.Dataset`` (see :mod:`bondgraph.studies.dataset`). The equations are
compiled once per process with the parameters as arguments
(:func:`bondgraph.numeric.parametric_model`), and every run binds its values.
Everything is checked before the first run (:mod:`bondgraph.studies.plan`);
the runs go to the executor asked for (:mod:`bondgraph.studies.executors`).
The same study gives the same numbers on every executor: the parameter sets
are fixed up front, a Monte Carlo study's drawn in this process from one
``numpy.random.Generator``, and each run is computed alone.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ..checks import check_flag, check_real
from ..derive.equations import StateEquations
from ..numeric import check_equations
from ..simulation.budget import MAX_MEMORY, Budget
from ..simulation.signals import InputSpec
from .dataset import to_dataset
from .executors import connect, run_study
from .plan import Plan, fixed_values, plan_grid, plan_samples, study_budget, task_for

__all__ = ["monte_carlo", "sweep"]

_SCHEMES = ("tcp://", "dask://", "tls://", "ws://", "wss://", "inproc://")


def _flag(value: object, argument: str) -> bool:
    return bool(check_flag(value, argument))


def _run(eqs: StateEquations, plan: Plan, fixed: Mapping[str, float], kind: str, *, executor: object,
         progress: object, timeout: object, extra: Mapping[str, Any], **settings: Any) -> Any:
    task = task_for(eqs, plan, fixed, **settings)
    wait = check_real(timeout, "timeout", "a positive number of seconds", lambda v: v > 0)
    client = None
    if isinstance(executor, str) and executor.startswith(_SCHEMES):
        client = executor = connect(executor, wait)
    if progress is not None and not callable(progress):
        check_flag(progress, "progress", optional=True)
    try:
        outcome = run_study(task, plan.values, plan.names, executor, progress, f"{kind} {eqs.model.name}")
    finally:
        if client is not None:
            client.close()
    return to_dataset(task, plan, outcome, kind, extra)


def sweep(
    eqs: StateEquations,
    grid: Mapping[str, Sequence[float] | np.ndarray],
    t: float | Sequence[float] | np.ndarray,
    u: InputSpec = None,
    *,
    x0: Mapping[str, float] | Sequence[float] | np.ndarray | None = None,
    outputs: Sequence[str] | None = None,
    parameters: Mapping[str, float] | None = None,
    zipped: bool = False,
    metrics: Sequence[str] | None = None,
    metrics_input: str | None = None,
    final_state: bool = True,
    eigenvalues: bool = False,
    method: str | None = None,
    rtol: float | None = None,
    atol: float | None = None,
    max_step: float = float("inf"),
    executor: object = None,
    fail_fast: bool = False,
    progress: object = None,
    timeout: float = 10.0,
    max_steps: float | None = None,
    max_memory: float = MAX_MEMORY,
) -> Any:
    """Simulate ``eqs`` at every point of a parameter grid.

    Parameters
    ----------
    eqs : StateEquations
    grid : mapping of str to sequence of float
        Parameter name (a name of ``eqs.parameters``: ``R3``, ``motor.K``,
        an element's own constant ``A.K``) -> its values. Every combination is run (dims: the
        parameters, in this order), or with ``zipped=True`` the i-th value of
        each together (one dim ``"run"``; every sequence of one length).
    t : float or array_like
        The common report times, or an end time (1001 equally spaced times from 0).
    u : as for :func:`bondgraph.simulate`
        The inputs, the same in every run (numbers, formulas of ``t``, picklable functions).
    x0 : as for :func:`bondgraph.simulate`
        The initial state of every run.
    outputs : list of str, optional
        The outputs (or states) to record; default the model's outputs.
    parameters : mapping of str to float, optional
        Values of parameters not swept that replace the model's own.
    metrics : list of str, optional
        Step metrics of each output's unit step from ``metrics_input`` (default
        the only input), per run (linear models only): ``settling_time``,
        ``peak_time``, ``overshoot``, ``rise_time``, ``steady_state``, ``peak``,
        ``undershoot``, ``settling_min``, ``settling_max``
        (:func:`bondgraph.step_metrics` of the model at the run's parameters;
        a metric that does not exist is NaN).
    final_state : bool
        Record the state at the last time (variable ``final_state``).
    eigenvalues : bool
        Record the eigenvalues of ``A`` (a nonlinear model: of the Jacobian at
        the initial state) in variable ``eigenvalues``.
    method, rtol, atol, max_step
        As for :func:`bondgraph.simulate`. By default a linear, time-invariant
        model with constant inputs gets its exact response by the matrix
        exponential; any other the method simulate would choose.
    executor : "serial", "processes", concurrent.futures.Executor, dask.distributed.Client or str
        Where the runs go (see :mod:`bondgraph.studies.executors`); a string
        ``"tcp://host:port"`` or ``"dask://host:port"`` connects to that Dask
        scheduler (within ``timeout`` seconds, else an error; an address that
        is not of that form is refused before any connection). Default: a
        process pool for more than 8 runs, else this process; the exact
        response of a linear model without ``metrics`` (batched, thousands of
        runs a second), and a study with an input that cannot be pickled
        (a lambda), always run in this process. A pool or an Executor named
        explicitly refuses such an input, by name, before any run.
    fail_fast : bool
        Raise at the first failed run. Otherwise a failed run is recorded
        (NaN values, its message in variable ``error``) and the study goes on.
    progress : bool, None or callable
        A bar of runs done (rate, ETA) on stderr: None shows it when stderr is
        a terminal, True always, False never. A function is called as
        ``progress(done, total)`` after each chunk instead.
    max_steps : int, optional
        The most steps the solver of each run may take (default as
        for :func:`bondgraph.simulate`): a run that reaches it fails with a
        :class:`~bondgraph.errors.BudgetError` of its own (recorded in
        ``error``, or raised with ``fail_fast``).
    max_memory : float
        The most memory, in bytes, the study may take (default ``2**30``, 1
        GiB; see :mod:`bondgraph.simulation.budget`), and each run. The
        study's grid and dataset are estimated before the grid is built
        (:func:`bondgraph.studies.plan.study_bytes`): past it, a
        :class:`~bondgraph.errors.BudgetError` gives the estimate and
        nothing is run.

    Returns
    -------
    xarray.Dataset
        Interrupted (Ctrl-C, or a ``KeyboardInterrupt`` from ``progress``), it
        holds the runs done so far, ``attrs["complete"]`` is False,
        ``attrs["interrupted"]`` is True and the runs not done have error
        ``"not run ..."``. A worker lost under its chunk also leaves
        ``complete`` False (with ``interrupted`` False, and a RuntimeWarning).

    Raises
    ------
    ParameterError
        Before any run: an unknown parameter (the message lists the model's),
        an empty grid, zipped grids of different lengths, values that give an
        element a value it cannot have, an output the model does not have, ...
    BudgetError
        Before any run: a study too large for ``max_memory`` (a ``1000**3``
        grid, a ``1000**2`` sweep of 201 report times).
    BondGraphError
        With ``fail_fast``, for the first failed run; for a Dask scheduler
        that does not answer.
    """
    check_equations(eqs, linear=False)
    zipped_ = check_flag(zipped, "zipped")
    budget = Budget.checked(max_steps, max_memory)
    swept = tuple(grid) if isinstance(grid, Mapping) else ()
    fits = study_budget(eqs, "sweep", swept, t=t, outputs=outputs, metrics=metrics, max_memory=budget.max_memory)
    plan = plan_grid(eqs, grid, bool(zipped_), fits)
    fixed = fixed_values(eqs, plan.names, parameters)
    return _run(
        eqs, plan, fixed, "sweep", executor=executor, progress=progress, timeout=timeout, extra={},
        t=t, x0=x0, u=u, outputs=outputs, metrics=metrics, metrics_input=metrics_input,
        final_state=_flag(final_state, "final_state"), eigenvalues=_flag(eigenvalues, "eigenvalues"),
        method=method, rtol=rtol, atol=atol, max_step=max_step, fail_fast=_flag(fail_fast, "fail_fast"),
        max_steps=budget.max_steps, max_memory=budget.max_memory,
    )


def monte_carlo(
    eqs: StateEquations,
    distributions: Mapping[str, Any],
    t: float | Sequence[float] | np.ndarray,
    u: InputSpec = None,
    *,
    n: int = 100,
    seed: int | np.random.Generator | None = None,
    truncate: bool = False,
    x0: Mapping[str, float] | Sequence[float] | np.ndarray | None = None,
    outputs: Sequence[str] | None = None,
    parameters: Mapping[str, float] | None = None,
    metrics: Sequence[str] | None = None,
    metrics_input: str | None = None,
    final_state: bool = True,
    eigenvalues: bool = False,
    method: str | None = None,
    rtol: float | None = None,
    atol: float | None = None,
    max_step: float = float("inf"),
    executor: object = None,
    fail_fast: bool = False,
    progress: object = None,
    timeout: float = 10.0,
    max_steps: float | None = None,
    max_memory: float = MAX_MEMORY,
) -> Any:
    """Simulate ``eqs`` at ``n`` parameter sets drawn from ``distributions``.

    ``distributions`` maps parameter names to frozen ``scipy.stats``
    distributions (``scipy.stats.norm(17, 0.5)``) or to functions
    ``(generator, n) -> n values``. All ``n`` sets are drawn before any run,
    parameter by parameter in the order given, from
    ``numpy.random.default_rng(seed)``: the same seed gives the same study on
    every executor. The dataset has one run dim ``"run"``, with the drawn
    values as coordinates along it, and ``attrs["seed"]``.

    Sets that give an element a value it cannot have (a capacitance or
    inertia of 0 or less, a negative resistance) are refused with their
    count, or with ``truncate=True`` drawn again (whole sets, from the same
    generator) until valid: the distributions truncated to where the model is
    defined (``attrs["redrawn_rounds"]`` says how many rounds it took).

    The number of runs ``n`` is checked against ``max_memory`` with the
    study's results before anything is drawn: ``n = 10**9`` is a
    :class:`~bondgraph.errors.BudgetError` at once, with the estimate.

    The other arguments are those of :func:`sweep`.
    """
    check_equations(eqs, linear=False)
    names = tuple(distributions) if isinstance(distributions, Mapping) else ()
    budget = Budget.checked(max_steps, max_memory)
    fixed = fixed_values(eqs, names, parameters)
    fits = study_budget(eqs, "monte_carlo", names, t=t, outputs=outputs, metrics=metrics,
                        max_memory=budget.max_memory)
    plan = plan_samples(eqs, distributions, n, seed, fixed, bool(check_flag(truncate, "truncate")), fits)
    extra = {"seed": "None" if seed is None else (int(seed) if isinstance(seed, (int, np.integer)) else repr(seed)),
             "redrawn_rounds": int(plan.notes.get("redrawn_rounds", 0))}
    return _run(
        eqs, plan, fixed, "monte_carlo", executor=executor, progress=progress, timeout=timeout, extra=extra,
        t=t, x0=x0, u=u, outputs=outputs, metrics=metrics, metrics_input=metrics_input,
        final_state=_flag(final_state, "final_state"), eigenvalues=_flag(eigenvalues, "eigenvalues"),
        method=method, rtol=rtol, atol=atol, max_step=max_step, fail_fast=_flag(fail_fast, "fail_fast"),
        max_steps=budget.max_steps, max_memory=budget.max_memory,
    )
