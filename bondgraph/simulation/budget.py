"""The budgets of solver steps and of memory that every simulation and study runs under.

Arguments short to write can ask for unbounded work: an input of ``1e300``,
or a hardening spring forced at ``1e100``, makes a solver take steps of
``1e-35`` s that never reach the end of the span; a long span without report
times keeps every step; ``t_eval`` of ``10**9`` times, a ``1000**3``
parameter grid or a Monte Carlo study of ``10**9`` runs asks for arrays of
gigabytes. Two budgets bound them, with the same names everywhere
(:func:`~bondgraph.simulate`, :func:`~bondgraph.step_response`,
:func:`~bondgraph.sweep`, :func:`~bondgraph.monte_carlo`,
:func:`~bondgraph.sensitivity`, :func:`~bondgraph.sobol`, :func:`~bondgraph.fit`):

``max_steps`` (default :data:`MAX_STEPS`)
    The steps one solver may take over one simulation. The steps of
    :func:`scipy.integrate.solve_ivp` are counted as they are taken (one
    count per call of the solver's ``step``, a fraction of a microsecond
    against the tens of microseconds of a step); a solver that reaches the
    budget stops with a :class:`~bondgraph.errors.BudgetError` that says
    how far it got. The midpoint rule's fixed steps and the steps of the
    exact linear response before its first report time are known before
    they are taken, and are refused then. Steps taken together as one power
    of a matrix (the midpoint rule on a linear model with constant inputs)
    cost one matrix power, whatever their number, and are not counted.
``max_memory`` (default :data:`MAX_MEMORY`, in bytes)
    The memory of one result: a simulation's arrays and the steps its solver
    keeps, a study's dataset with its grid or sample, the sensitivities and
    Jacobians of a fit, the sample and the bootstrap of a Sobol analysis. It
    is estimated before anything large is allocated (the functions below),
    and a result that would not fit is refused with the estimate; the steps
    a solver keeps are counted against it as they are kept.

A span shorter than :data:`~bondgraph.checks.SHORTEST_SPAN` (``1e-300``
s) is refused as well (:func:`~bondgraph.checks.check_end_time`): its
report times and steps would be subnormal floats, which have lost their
digits.

The defaults suit a machine of two cores and a few gigabytes. A step of
:func:`~scipy.integrate.solve_ivp` takes 20 µs (LSODA on a small model) to
about 0.2 ms (RK45 with its six evaluations and the checks of each), and
0.25 ms (BDF) to 0.6 ms (Radau, whose collocation system is solved in
Python) for the implicit methods: :data:`MAX_STEPS` (explicit methods and
LSODA) and :data:`MAX_IMPLICIT_STEPS` (Radau, BDF, the midpoint rule) bound a
simulation that goes astray to about 1 to 12 s of CPU. A well-posed
simulation needs far fewer: the longest of the examples and tests take under
2 500 steps, and a conservative oscillator over a thousand periods, with the
default ``DOP853`` at ``rtol = 1e-10``, some 33 000.

The estimates count the arrays a result holds and the copies made while it is built, generously: with
:data:`MAX_MEMORY` at 1 GiB a refused request is never allocated, and a
sweep, an exact response and an RK45 solve estimated at the budget itself
peaked at 0.7 to 0.8 GB of the process's memory, the interpreter included.

Examples
--------
>>> format_bytes(3.5e9), format_bytes(2048)
('3.5 GB', '2.05 kB')
>>> check_max_steps(1e6), check_max_steps(math.inf)
(1000000.0, inf)
>>> refuse_memory(2 * MAX_MEMORY, MAX_MEMORY, "model 'm': the result", "give fewer report times")
Traceback (most recent call last):
...
bondgraph.errors.BudgetError: model 'm': the result needs about 2.15 GB, more than the budget max_memory = 1.07 GB; \
give fewer report times, or raise max_memory= (bytes; the default 1073741824 = 1 GiB bounds a result)
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..checks import SHORTEST_SPAN, check_end_time, check_real
from ..errors import BudgetError

__all__ = [
    "ERROR_CHARACTERS",
    "FLOAT",
    "MAX_MEMORY",
    "IMPLICIT_METHODS",
    "MAX_IMPLICIT_STEPS",
    "MAX_STEPS",
    "STEP_OVERHEAD",
    "TIME_OVERHEAD",
    "SHORTEST_SPAN",
    "Budget",
    "StepsExceededError",
    "check_end_time",
    "check_max_memory",
    "check_max_steps",
    "default_steps",
    "format_bytes",
    "integrate",
    "memory_advice",
    "refuse_memory",
    "result_bytes",
    "steps_advice",
    "steps_error",
]

MAX_STEPS = 50_000
"""Default ``max_steps`` of the explicit methods and LSODA: the steps one solver may take over one simulation."""
MAX_IMPLICIT_STEPS = 20_000
"""Default ``max_steps`` of the methods whose steps solve a system of equations (Radau, BDF, midpoint)."""
IMPLICIT_METHODS = frozenset({"Radau", "BDF", "midpoint"})
"""The methods :data:`MAX_IMPLICIT_STEPS` bounds by default."""


def default_steps(method: str) -> int:
    """The default ``max_steps`` of ``method``.

    >>> default_steps("RK45"), default_steps("Radau")
    (50000, 20000)
    """
    return MAX_IMPLICIT_STEPS if method in IMPLICIT_METHODS else MAX_STEPS
MAX_MEMORY = 2**30
"""Default ``max_memory``, bytes (1 GiB): the memory one result may take."""

FLOAT = 8
"""Bytes of one number (float64)."""
STEP_OVERHEAD = 160
"""Bytes solve_ivp keeps per step besides the state's numbers, when no report times are given:
the state's array object, the time as a Python float, and two list slots."""
TIME_OVERHEAD = 300
"""Bytes a simulation result needs per report time besides its numbers: the small arrays of one
time's inputs and outputs made while it is filled (numpy arrays of a few numbers, 120 bytes or more
each, held in lists until they are stacked)."""
ERROR_CHARACTERS = 256
"""Characters a study's dataset is assumed to hold per run for the message of a failed run (the
text column is as wide as its longest message: 4 bytes a character)."""

_DEFAULT_MEMORY_TEXT = f"the default {MAX_MEMORY} = 1 GiB bounds a result"
_DEFAULT_STEPS_TEXT = (f"the default {MAX_STEPS}, {MAX_IMPLICIT_STEPS} for {', '.join(sorted(IMPLICIT_METHODS))}, "
                       "bounds the time a simulation can take")


def check_max_steps(value: object, argument: str = "max_steps") -> float | None:
    """``value`` as a number of steps: a whole number of at least 1, ``math.inf`` (no budget) or None (the default).

    An integer too large for a float is no budget (``math.inf``).
    """
    if value is None:
        return None
    return check_real(value, argument, "a whole number of steps of at least 1 (or math.inf)",
                      lambda steps: steps == math.inf or (steps >= 1 and steps.is_integer()), finite=False)


def check_max_memory(value: object, argument: str = "max_memory") -> float:
    """``value`` as a number of bytes: a positive number, or ``math.inf`` (no budget)."""
    return check_real(value, argument, "a positive number of bytes (or math.inf)", lambda size: size > 0, finite=False)


def format_bytes(count: float) -> str:
    """``count`` bytes for a message, in decimal units (``"3.5 GB"``)."""
    if not math.isfinite(count):
        return "unbounded"
    for unit, size in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if count >= size:
            return f"{count / size:.3g} {unit}"
    return f"{count:.0f} bytes"


def memory_advice(fix: str = "") -> str:
    """How to get under ``max_memory``: ``fix``, or raising the budget."""
    return (f"{fix}, or " if fix else "") + f"raise max_memory= (bytes; {_DEFAULT_MEMORY_TEXT})"


def steps_advice(fix: str = "") -> str:
    """How to get under ``max_steps``: ``fix``, or raising the budget."""
    return (f"{fix}, or " if fix else "") + f"raise max_steps= ({_DEFAULT_STEPS_TEXT})"


def refuse_memory(needed: float, limit: float, what: str, fix: str = "") -> None:
    """A :class:`~bondgraph.errors.BudgetError` when ``needed`` bytes exceed ``limit``.

    ``what`` names the result (``"model 'm': the result at 10 report times"``), ``fix``
    what the caller can give instead of raising the budget.
    """
    if needed <= limit:
        return
    detail = f"{what} needs about {format_bytes(needed)}, more than the budget max_memory = {format_bytes(limit)}"
    raise BudgetError(f"{detail}; {memory_advice(fix)}", "max_memory", limit, needed, detail)


def result_bytes(times: float, rows: int) -> float:
    """Bytes of a simulation result at ``times`` report times with ``rows`` rows (t, states, inputs, outputs).

    Its arrays are built and then copied into the read-only result (twice
    the numbers), and each time needs :data:`TIME_OVERHEAD` bytes while the
    outputs are filled in.

    >>> result_bytes(1001, 4)
    364364.0
    """
    return float(times) * (2 * FLOAT * rows + TIME_OVERHEAD)


@dataclass(frozen=True)
class Budget:
    """The budgets of one simulation, and what its solver keeps against them.

    Attributes
    ----------
    max_steps : float or None
        The steps a solver may take; None for the default of its method (:func:`default_steps`).
    max_memory : float
        The bytes a result may take (see the module docstring).
    fixed : float
        Bytes needed whatever the number of steps (the result at given report times, the
        solver's matrices); they have been checked against ``max_memory`` already.
    kept : float
        Bytes kept per step: the state and its record when no report times are given, and the
        result's numbers at that step; 0 when only given report times are kept.
    """

    max_steps: float | None = None
    max_memory: float = MAX_MEMORY
    fixed: float = 0.0
    kept: float = 0.0

    @classmethod
    def checked(cls, max_steps: object = None, max_memory: object = MAX_MEMORY) -> Budget:
        """The budgets given as arguments, checked (a ParameterError names a bad one)."""
        return cls(check_max_steps(max_steps), check_max_memory(max_memory))

    def keeping(self, fixed: float = 0.0, kept: float = 0.0) -> Budget:
        """These budgets for a solver that needs ``fixed`` bytes, and ``kept`` more at each step."""
        return Budget(self.max_steps, self.max_memory, fixed, kept)

    @property
    def by_memory(self) -> float:
        """The steps the memory budget leaves room for (inf when no step is kept)."""
        if self.kept <= 0:
            return math.inf
        return float(max(0, math.floor((self.max_memory - self.fixed) / self.kept)))

    def limit(self, method: str) -> float:
        """The budget ``max_steps`` of a solver ``method``: as given, or the method's default."""
        return default_steps(method) if self.max_steps is None else self.max_steps

    def steps(self, method: str) -> float:
        """The steps the solver ``method`` may take."""
        return min(self.limit(method), self.by_memory)

    def binding(self, method: str) -> str:
        """The budget that sets :meth:`steps`: ``"max_steps"`` or ``"max_memory"``."""
        return "max_memory" if self.by_memory < self.limit(method) else "max_steps"


class StepsExceededError(Exception):
    """Raised out of :func:`integrate` when the solver has spent its steps; see :func:`steps_error`."""

    def __init__(self, time: float, steps: int, state: np.ndarray, budget: Budget) -> None:
        super().__init__(time, steps)
        self.time = time
        self.steps = steps
        self.state = state
        self.budget = budget


def _counted(method: str, budget: Budget, watch: Callable[[Any], bool] | None = None) -> type:
    """The solve_ivp method class ``method`` that stops after ``budget.steps`` steps.

    With ``watch``, the solver is shown to it before each step; when it
    answers True the solver stops there, as failed, with what it has solved.
    """
    import scipy.integrate

    base: Any = getattr(scipy.integrate, method)
    allowed = budget.steps(method)
    taken = 0

    class Counted(base):
        def step(self) -> str | None:
            nonlocal taken
            if taken >= allowed:  # the next step would be one too many
                raise StepsExceededError(float(self.t), taken, np.array(self.y, dtype=float), budget)
            if watch is not None and watch(self):
                self.status = "failed"
                return "stopped by its watch"
            taken += 1
            return base.step(self)

    Counted.__name__ = Counted.__qualname__ = method
    return Counted


def integrate(
    fun: Callable[[float, np.ndarray], np.ndarray], span: tuple[float, float], y0: np.ndarray, method: str,
    budget: Budget, watch: Callable[[Any], bool] | None = None, **options: Any,
) -> Any:
    """:func:`scipy.integrate.solve_ivp` with ``method`` under ``budget``.

    Raises :class:`StepsExceededError` when the solver would take a step past
    :attr:`Budget.steps`; the caller turns it into a
    :class:`~bondgraph.errors.BudgetError` with :func:`steps_error`.
    ``watch(solver)``, if given, is asked before each step whether to stop
    there (status -1, the solution so far kept).
    """
    from scipy.integrate import solve_ivp

    return solve_ivp(fun, span, y0, method=_counted(method, budget, watch), **options)


def steps_error(
    stop: StepsExceededError, where: str, method: str, span: tuple[float, float], names: Sequence[str] = (),
) -> BudgetError:
    """The :class:`~bondgraph.errors.BudgetError` of a solver stopped by its budget, in one wording.

    ``where`` names the simulation (``"model 'm'"``), ``names`` the
    components of the state (for the largest one).
    """
    budget = stop.budget
    reached = f"reached only t = {stop.time:.6g} of [{span[0]:g}, {span[1]:g}]"
    state = np.abs(stop.state)
    largest = ""
    if state.size and names:
        worst = int(np.argmax(state))
        if worst < len(names):
            largest = f" (largest state then: |{names[worst]}| = {state[worst]:.3g})"
    if budget.binding(method) == "max_memory":
        per_step = format_bytes(budget.kept)
        detail = (
            f"{where}: the solver {method} keeps each of its steps when no report times are given "
            f"({per_step} a step), and {stop.steps} steps fill the budget max_memory = "
            f"{format_bytes(budget.max_memory)}: it {reached}"
        )
        advice = memory_advice("give report times (t_eval=)")
        return BudgetError(f"{detail}; {advice}", "max_memory", budget.max_memory,
                           budget.fixed + stop.steps * budget.kept, detail)
    detail = (
        f"{where}: the solver {method} spent its budget of {stop.steps} steps (max_steps) and {reached}{largest}: "
        "its steps are too short for the span, where the solution may blow up or change too fast"
    )
    advice = steps_advice("give a shorter span")
    return BudgetError(f"{detail}; {advice}", "max_steps", budget.limit(method), stop.steps, detail)
