"""The implicit midpoint rule with a fixed step: ``simulate(..., method="midpoint")``.

One step from ``x_n`` at ``t_n`` with the step ``h`` solves

    x_{n+1} = x_n + h f(t_n + h/2, (x_n + x_{n+1})/2, u(t_n + h/2))

The rule is symplectic and keeps every quadratic invariant of the flow: the
energy of a conservative bond graph with linear storages (an LC circuit, a
mass on a spring) stays constant to round-off over any number of periods,
where an explicit method with error control drifts. It is A-stable, and of
second order: the error of a step is ``O(h**3)``, over a span ``O(h**2)``.

* A linear, time-invariant model ``dx/dt = A x + B u`` takes each step as
  one fixed matrix: ``x_{n+1} = P x_n + S u(t_n + h/2)`` with
  ``P = (I - hA/2)^-1 (I + hA/2)`` and ``S = h (I - hA/2)^-1 B``, computed
  once per step size. With inputs constant over the span, the ``k`` steps
  between two report times are one power ``[[P, S u], [0, 1]]**k``.
* Any other model solves each step by Newton's method with the model's
  Jacobian, ``(I - h/2 df/dx) dx = -residual``, until the correction stops
  shrinking at round-off (at most the ``max_iterations`` of the Newton
  table :data:`bondgraph.numeric.loops.NEWTON`), starting from an
  explicit Euler step. (The loop solver's damped Newton solves other
  equations: this one needs no damping, and stops at round-off.)

The step is fixed: every interval between report times is cut into equal
steps no longer than the step asked for. See
:func:`bondgraph.simulation.choice.midpoint_step` for the default. Only the
states at the report times are stored, whatever the number of steps:
without report times, every step is reported up to :data:`REPORTS` steps,
and beyond, :data:`REPORTS` intervals of equally many steps each.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..errors import BondGraphError, DomainError, ParameterError
from ..numeric import loops

__all__ = ["MidpointSolution", "REPORTS", "integrate_linear", "integrate_newton", "step_grid"]

REPORTS = 10_000
"""Without report times: the most intervals reported (every step up to this many steps)."""
_COUNTABLE = 2.0**62  # steps between two report times that an int64 holds

_EPS = float(np.finfo(float).eps)


@dataclass(frozen=True)
class MidpointSolution:
    """The states at the report times, and the work done.

    Attributes
    ----------
    t : numpy.ndarray
        The report times.
    x : numpy.ndarray
        The states there, shape ``(n_states, n_times)``.
    steps, nfev, njev, nlu : int
        Steps taken, right-hand side and Jacobian evaluations, and linear
        solves (LU factorizations).
    """

    t: np.ndarray
    x: np.ndarray
    steps: int
    nfev: int
    njev: int
    nlu: int


def step_grid(
    start: float, end: float, times: np.ndarray | None, step: float, reports: int = REPORTS,
) -> tuple[np.ndarray, np.ndarray]:
    """The report times and the number of equal steps before each one.

    Without report times the span is cut into ``ceil((end - start)/step)``
    equal steps; every step is reported when there are at most ``reports``
    of them, else the span is cut into at most ``reports`` equal intervals
    of equally many steps (so the steps are no longer than ``step``, and
    only ``reports + 1`` states are stored). With report times, the interval
    up to each one is cut into the fewest equal steps no longer than
    ``step`` (0 steps for a report at the start).

    A step so short that an interval would take more than ``2**62`` steps
    is a :class:`~bondgraph.errors.ParameterError` naming ``max_step``.

    Examples
    --------
    >>> report, counts = step_grid(0.0, 1.0, None, 0.3)
    >>> report.round(2).tolist(), counts.tolist()
    ([0.0, 0.25, 0.5, 0.75, 1.0], [0, 1, 1, 1, 1])
    >>> step_grid(0.0, 1.0, np.array([0.5, 1.0]), 0.2)[1].tolist()
    [3, 3]
    >>> report, counts = step_grid(0.0, 1000.0, None, 0.01, reports=4)
    >>> report.tolist(), counts.tolist()
    ([0.0, 250.0, 500.0, 750.0, 1000.0], [0, 25000, 25000, 25000, 25000])
    """
    if times is None:
        count = max(1.0, float(np.ceil(_steps_in(end - start, step, start, end))))
        if count <= reports:
            whole = int(count)
            return np.linspace(start, end, whole + 1), np.array([0] + [1] * whole)
        stride = math.ceil(count / reports)
        intervals = math.ceil(count / stride)
        return np.linspace(start, end, intervals + 1), np.array([0] + [stride] * intervals, dtype=np.int64)
    report = np.asarray(times, dtype=float)
    previous = np.concatenate([[start], report[:-1]])
    spans = report - previous
    wanted = np.ceil(_steps_in(spans, step, start, end))
    counts = np.where(spans > 0, np.maximum(wanted, 1), 0).astype(np.int64)
    return report, counts


def _steps_in(spans: np.ndarray | float, step: float, start: float, end: float) -> np.ndarray:
    """``spans / step`` (a hair less, so that a whole number of steps is not one more), checked countable."""
    with np.errstate(over="ignore"):
        steps = np.asarray(spans, dtype=float) / step * (1 - 1e-12)
    if not np.all(steps <= _COUNTABLE):  # also inf
        raise ParameterError(
            f"max_step: the midpoint step {step:.3g} s is too short for the span [{start:g}, {end:g}]: more than "
            f"2**62 steps between two report times; give a longer max_step or a shorter span", ["max_step"],
        )
    return steps


def integrate_linear(
    a: np.ndarray, b: np.ndarray, x0: np.ndarray, start: float, report: np.ndarray, counts: np.ndarray,
    inputs: Callable[[float], np.ndarray], constant: bool = False,
) -> MidpointSolution:
    """The midpoint rule for ``dx/dt = A x + B u`` with one matrix per step size.

    ``constant``: the inputs are constant over the span (after its start),
    read once at the first midpoint.
    """
    n = x0.size
    eye = np.eye(n)
    x = np.array(x0, dtype=float)
    out = np.empty((n, report.size))
    cache: dict[float, tuple[np.ndarray, np.ndarray]] = {}
    time, steps, nlu = start, 0, 0
    held: np.ndarray | None = None  # the constant inputs
    powers: dict[tuple[float, int], np.ndarray] = {}
    for k, (until, count) in enumerate(zip(report, counts, strict=True)):
        if count:
            h = (until - time) / count
            key = float(f"{h:.13g}")  # equal steps up to round-off share their matrices
            if key not in cache:
                lhs = eye - 0.5 * h * a
                cache[key] = (np.linalg.solve(lhs, eye + 0.5 * h * a), np.linalg.solve(lhs, h * b))
                nlu += 1
            p, s = cache[key]
            if constant:
                if held is None:
                    held = inputs(time + 0.5 * h)
                if (key, count) not in powers:  # count steps at once: [[P, S u], [0, 1]] ** count
                    augmented = np.block([[p, (s @ held).reshape(n, 1)], [np.zeros((1, n)), np.ones((1, 1))]])
                    powers[key, count] = np.linalg.matrix_power(augmented, count)
                whole = powers[key, count]
                x = whole[:n, :n] @ x + whole[:n, n]
            else:
                for j in range(count):
                    x = p @ x + s @ inputs(time + (j + 0.5) * h)
            steps += count
            time = float(until)
        if not np.all(np.isfinite(x)):
            raise DomainError(f"the midpoint solution is not finite at t = {time:.6g} (unstable?)", time=time)
        out[:, k] = x
    return MidpointSolution(report, out, steps, 0, 0, nlu)


def integrate_newton(
    rhs: Callable[[float, np.ndarray, np.ndarray], np.ndarray],
    jacobian: Callable[[float, np.ndarray, np.ndarray], np.ndarray],
    x0: np.ndarray, start: float, report: np.ndarray, counts: np.ndarray,
    inputs: Callable[[float], np.ndarray], states: tuple[str, ...] = (),
) -> MidpointSolution:
    """The midpoint rule for ``dx/dt = f(t, x, u)``, each step by Newton's method to round-off.

    ``rhs`` and ``jacobian`` take finite arguments of the model's sizes;
    a step whose Newton iteration does not converge raises a
    :class:`~bondgraph.errors.BondGraphError` naming the time.
    """
    n = x0.size
    eye = np.eye(n)
    x = np.array(x0, dtype=float)
    out = np.empty((n, report.size))
    time, steps, nfev, njev = start, 0, 0, 0
    for k, (until, count) in enumerate(zip(report, counts, strict=True)):
        if count:
            h = (until - time) / count
            for j in range(count):
                middle = time + (j + 0.5) * h
                u = inputs(middle)
                rate = rhs(time + j * h, x, u)
                nfev += 1
                new = x + h * rate  # explicit Euler as the first guess
                new, evaluations = _newton(rhs, jacobian, x, new, middle, h, u, eye, states)
                nfev += evaluations
                njev += evaluations
                x = new
            steps += count
            time = float(until)
        out[:, k] = x
    return MidpointSolution(report, out, steps, nfev, njev, njev)


def _newton(
    rhs: Callable[[float, np.ndarray, np.ndarray], np.ndarray],
    jacobian: Callable[[float, np.ndarray, np.ndarray], np.ndarray],
    x: np.ndarray, guess: np.ndarray, middle: float, h: float, u: np.ndarray, eye: np.ndarray,
    states: tuple[str, ...],
) -> tuple[np.ndarray, int]:
    """``x_new`` with ``x_new - x - h f(middle, (x + x_new)/2, u) = 0``, and the iterations taken."""
    new = guess
    last = np.inf
    for iteration in range(1, loops.NEWTON.max_iterations + 1):
        mean = 0.5 * (x + new)
        if not np.all(np.isfinite(mean)):
            break
        residual = new - x - h * rhs(middle, mean, u)
        matrix = jacobian(middle, mean, u)
        dense = matrix.toarray() if hasattr(matrix, "toarray") else np.asarray(matrix, dtype=float)
        correction = np.linalg.solve(eye - 0.5 * h * dense, -residual)
        new = new + correction
        size = float(np.max(np.abs(correction), initial=0.0))
        scale = float(np.max(np.abs(new), initial=0.0)) + float(np.max(np.abs(x), initial=0.0))
        floor = 8 * _EPS * max(scale, loops.NEWTON.floor)
        if size <= floor or (size >= last and size <= 1e3 * floor):  # at round-off, or no longer shrinking there
            return new, iteration
        last = size
    bad = [s for s, v in zip(states, new, strict=False) if not np.isfinite(v)]
    detail = f" ({', '.join(bad)} not finite)" if bad else ""
    raise BondGraphError(
        f"the midpoint step at t = {middle - 0.5 * h:.6g} (step {h:.3g}) did not converge in "
        f"{loops.NEWTON.max_iterations} Newton iterations{detail}; give a smaller max_step"
    )
