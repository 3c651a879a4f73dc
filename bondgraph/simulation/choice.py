"""What :func:`~bondgraph.simulate` does when the caller names no method or tolerance.

The method
    A linear, time-invariant model whose inputs are constant over the span
    (a step at the start, a constant load) has an exact response, by the
    matrix exponential (:mod:`bondgraph.numeric.exact`). Otherwise the model
    is linearized at the initial state; with ``r`` the fastest decay rate
    (``max -Re lambda``) and ``T`` the span, the model is stiff when
    ``r T > 1e3``: an explicit method would be held at its stability limit,
    about ``2 r T`` evaluations of the right-hand side, where an implicit one
    (``"Radau"``, given the Jacobian) is not. A model without resistors is
    conservative: its energy changes only through its sources, and
    ``"DOP853"``, a high-order explicit method, keeps it at tight tolerance
    (``rtol = 1e-10`` unless the caller gives one).
    Any other model gets ``"RK45"``.

Switching along the way
    The start is not the whole span: a model can grow stiff as it moves (a
    tank whose level law steepens as it empties). ``"RK45"`` chosen here is
    watched (:class:`StiffnessWatch`): after each step, ``h |lambda|`` is
    estimated from the last two stages, as Hairer's DOPRI5 does,
    ``h |f(y_7) - f(y_6)| / |y_7 - y_6|`` (at one step in :data:`SAMPLED`
    until one is at the limit, then at each); when it stays near the method's
    stability limit (above :data:`STABILITY_LIMIT`) for :data:`STIFF_STEPS` steps
    out of a run, and more than :data:`SWITCH_STEPS` steps of that length
    would remain, the steps are held by stability, not by accuracy, and the
    simulation goes on from that time and state with :data:`SWITCH_METHOD`,
    ``"LSODA"``, given the model's Jacobian: it takes BDF steps while the
    model stays stiff and Adams steps where it is not. Over the nonlinear
    models of ``benchmarks/bench_stiffness.py`` it was the fastest of
    scipy's methods on every one at the default's accuracy; after a switch
    on Van der Pol's oscillator at ``mu = 200`` the simulation took 98 ms,
    against 322 ms with BDF and 663 ms with Radau.

The step of ``method="midpoint"``
    The implicit midpoint rule takes fixed steps (see
    :mod:`bondgraph.simulation.midpoint`): ``max_step`` when it is finite,
    else :func:`midpoint_step`, a hundredth of the period of the fastest
    eigenvalue of the Jacobian at the start (``2 pi / (100 max|lambda|)``),
    and at most a hundredth of the span.

The absolute tolerance
    ``rtol/100`` times each state's scale: the largest of its initial value,
    how far its rate from the initial state, with the inputs at 11 times
    along the span, moves it over the time the model needs to react (the
    span, or ``1/max|lambda|`` if shorter), and its steady state for those
    inputs when the Jacobian can be trusted to give one (condition number
    below ``1e8``). The scale is floored at ``1e-6`` of the
    largest one, and never larger than ``1e6`` times the largest initial value
    or 1: a nearly singular Jacobian cannot make the tolerance absurd.

Large models
    From :data:`SPARSE_STATES` states on, a model compiled on a tape gives
    its Jacobian as a scipy.sparse matrix, and a dense eigen-decomposition
    (seconds at a thousand states) is avoided where a sparse computation gives
    the same decision: the fastest decay rate is first bounded by the
    Gershgorin discs (``max_i (-a_ii + sum_j!=i |a_ij|)``, by rows and by
    columns); only when the bound makes the model stiff are the eigenvalues
    computed. The largest ``|lambda|`` comes from ARPACK, the condition number
    from the largest singular values of the matrix and of its inverse (a
    sparse LU), and the steady states from that LU.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import sympy

from ..checks import check_real, is_real
from ..expr import TIME
from ..numeric.core import NumericModel
from ..numeric.tape import affine_by_tape
from ..numeric.values import finite_float
from .signals import InputSpec, split_inputs

if TYPE_CHECKING:
    from ..derive.equations import StateEquations

__all__ = [
    "CONSERVATIVE_METHOD",
    "CONSERVATIVE_RTOL",
    "DEFAULT_RTOL",
    "EXPLICIT_METHOD",
    "MIDPOINT_METHOD",
    "MIDPOINT_STEPS_PER_PERIOD",
    "SPARSE_STATES",
    "STABILITY_LIMIT",
    "STIFFNESS_SPAN",
    "SAMPLED",
    "STIFF_METHOD",
    "STIFF_STEPS",
    "SWITCH_METHOD",
    "SWITCH_STEPS",
    "StiffnessWatch",
    "choose_method",
    "constant_inputs",
    "default_atol",
    "is_linear_time_invariant",
    "midpoint_step",
    "nonsmooth_reason",
    "start_eigenvalues",
]

STIFFNESS_SPAN = 1e3
"""Above this value of ``max(-Re lambda) * T`` a model is stiff over the span ``T``."""
EXPLICIT_METHOD = "RK45"
STIFF_METHOD = "Radau"
CONSERVATIVE_METHOD = "DOP853"
SWITCH_METHOD = "LSODA"
"""The method a watched RK45 gives way to when the model grows stiff (see :class:`StiffnessWatch`)."""
MIDPOINT_METHOD = "midpoint"
"""The implicit midpoint rule: fixed steps, symplectic, for energy-preserving simulation."""
MIDPOINT_STEPS_PER_PERIOD = 100
"""Default midpoint steps per period of the fastest eigenvalue."""
DEFAULT_RTOL = 1e-8
CONSERVATIVE_RTOL = 1e-10
"""A conservative model's energy drifts with the local errors: its default ``rtol`` is tighter."""

SPARSE_STATES = 200
"""From this many states on, a sparse Jacobian is kept sparse for the choices and the solver."""

STABILITY_LIMIT = 2.5
"""``h |lambda|`` above which RK45 is held by its stability (its boundary is at 3.3 on the real axis).

An accurate step at the default tolerances has ``h |lambda|`` of a few hundredths; a step held by
stability settles near 3.
"""
STIFF_STEPS = 15
"""Steps at the stability limit, each fewer than 6 steps after the one before, that make a model stiff."""
SWITCH_STEPS = 500
"""The least steps of the current length still needed to the end of the span for a switch to pay."""
SAMPLED = 8
"""Outside a run of steps at the stability limit, one step in this many is looked at (each costs some 20 us)."""

_CONDITION_LIMIT = 1e8
_SCALE_FLOOR = 1e-6
_SCALE_CAP = 1e6


def choose_method(
    jacobian: np.ndarray, span: float, lossless: bool = False, eigenvalues: np.ndarray | None = None
) -> tuple[str, str]:
    """The solve_ivp method for a model with this Jacobian at the start, and why.

    Parameters
    ----------
    jacobian : ndarray or scipy.sparse matrix
        ``d(dx/dt)/dx`` at the initial state; a sparse one has its decay rate
        bounded first (see the module docstring).
    span : float
        The length of the time span.
    lossless : bool
        The model has no resistor (its energy changes only through sources).

    Examples
    --------
    >>> import numpy as np
    >>> choose_method(np.array([[-2.0, 4.0], [-4.0, -2.0]]), 5.0)[0]
    'RK45'
    >>> choose_method(np.array([[-2.0, 4.0], [-4.0, -2.0]]), 1000.0)[0]
    'Radau'
    >>> choose_method(np.array([[0.0, 1.0], [-9.0, 0.0]]), 10.0, lossless=True)[0]
    'DOP853'
    """
    if jacobian.shape[0] == 0:
        return EXPLICIT_METHOD, "no states"
    if not _finite(jacobian):
        return STIFF_METHOD, "the Jacobian at the start is not finite; using an implicit method"
    bound = _decay_bound(jacobian) if eigenvalues is None and _is_sparse(jacobian) else None
    if bound is not None and bound * span <= STIFFNESS_SPAN:
        fastest, which = bound, "at most "
    else:
        if eigenvalues is None:
            eigenvalues = np.linalg.eigvals(_dense(jacobian))
        fastest, which = float(np.max(-eigenvalues.real, initial=0.0)), ""
    product = fastest * span
    facts = (
        f"fastest decay rate {which}{fastest:.4g} 1/s over {span:.4g} s: "
        f"max(-Re lambda)*T {'<' if which else ''}= {product:.3g}"
    )
    if product > STIFFNESS_SPAN:
        return STIFF_METHOD, f"stiff: {facts} exceeds {STIFFNESS_SPAN:g}"
    if lossless:
        return CONSERVATIVE_METHOD, (
            f"conservative (no resistor), not stiff ({facts}): a high-order explicit method "
            "keeps the energy"
        )
    return EXPLICIT_METHOD, f"not stiff: {facts}, at most {STIFFNESS_SPAN:g}"


class StiffnessWatch:
    """Watches RK45 for steps held by stability; answers True when it should give way to :data:`SWITCH_METHOD`.

    Called with the solver before each of its steps (see
    :func:`~bondgraph.simulation.budget.integrate`); when it answers True,
    :attr:`time`, :attr:`state`, :attr:`step` and :attr:`estimate` say
    where and why. See the module docstring.

    Examples
    --------
    ``dx/dt = -1000 (x - cos t)``, smooth after its first milliseconds, holds
    RK45 at ``h |lambda| = 3``, ``h = 3e-3`` s:

    >>> import numpy as np
    >>> from scipy.integrate import RK45
    >>> solver = RK45(lambda t, x: -1000 * (x - np.cos(t)), 0.0, np.array([0.0]), 10.0, rtol=1e-6)
    >>> watch = StiffnessWatch(10.0)
    >>> while not watch(solver):
    ...     _ = solver.step()
    >>> f"{watch.estimate:.2g}", f"{watch.step:.2g}", watch.time < 0.1
    ('3', '0.003', True)
    """

    def __init__(self, end: float) -> None:
        self.end = end
        self.time = math.nan
        self.state = np.zeros(0)
        self.step = math.nan
        self.estimate = math.nan
        self._stiff = 0  # steps at the limit in the current run
        self._since = 0  # steps since the last one at the limit
        self._calls = 0

    def __call__(self, solver: Any) -> bool:
        self._calls += 1
        if self._stiff == 0 and self._calls % SAMPLED:  # outside a run at the limit, a step in SAMPLED
            return False
        h = getattr(solver, "h_previous", None)
        if h is None or getattr(solver, "K", None) is None:
            return False
        stages = solver.K
        last = solver.A[-1]  # the coefficients of the last stage, whose point is at t + h
        apart = solver.y - (solver.y_old + h * (last @ stages[: last.size]))
        rates = stages[-1] - stages[-2]
        denominator, numerator = float(apart @ apart), float(rates @ rates)
        if not (denominator > 0 and math.isfinite(numerator)):
            return False
        estimate = abs(h) * math.sqrt(numerator / denominator)
        if estimate > STABILITY_LIMIT:
            self._stiff, self._since = self._stiff + 1, 0
        else:
            self._since += 1
            if self._since >= 6:
                self._stiff = 0
        if self._stiff < STIFF_STEPS or (self.end - solver.t) < SWITCH_STEPS * abs(h):
            return False
        self.time, self.state = float(solver.t), np.array(solver.y, dtype=float)
        self.step, self.estimate = abs(float(h)), estimate
        return True

    def reason(self, before: str) -> str:
        """The method reason of a simulation that switched here, after the reason ``before`` of the start."""
        return (
            f"switched from {EXPLICIT_METHOD} to {SWITCH_METHOD} at t = {self.time:.6g}: the step fell to "
            f"{self.step:.3g} s, held at the stability limit (h |lambda| = {self.estimate:.3g} for "
            f"{STIFF_STEPS} steps; stiff); at the start, {before}"
        )


def midpoint_step(eigenvalues: np.ndarray | None, span: float) -> tuple[float, str]:
    """The default fixed step of the midpoint rule, and why.

    A hundredth of the period ``2 pi / max|lambda|`` of the fastest
    eigenvalue at the start, and at most a hundredth of the span.

    Examples
    --------
    >>> import numpy as np
    >>> step, why = midpoint_step(np.array([2j * np.pi, -2j * np.pi]), 10.0)
    >>> round(step, 12), why
    (0.01, 'period of the fastest eigenvalue (|lambda| = 6.283 1/s) / 100')
    >>> midpoint_step(np.zeros(2), 5.0)
    (0.05, 'span / 100')
    """
    fastest = 0.0 if eigenvalues is None or not eigenvalues.size else float(np.max(np.abs(eigenvalues)))
    by_span = span / MIDPOINT_STEPS_PER_PERIOD
    if fastest > 0 and math.isfinite(fastest):
        by_mode = 2 * math.pi / fastest / MIDPOINT_STEPS_PER_PERIOD
        if by_mode < by_span:
            return by_mode, (
                f"period of the fastest eigenvalue (|lambda| = {fastest:.4g} 1/s) / {MIDPOINT_STEPS_PER_PERIOD}"
            )
    return by_span, f"span / {MIDPOINT_STEPS_PER_PERIOD}"


def default_atol(
    model: NumericModel, jacobian: np.ndarray, x0: np.ndarray, inputs: Callable[[float], np.ndarray],
    start: float, end: float, rtol: float, eigenvalues: np.ndarray | None = None,
) -> np.ndarray:
    """``rtol/100`` times each state's scale (see the module docstring).

    Examples
    --------
    A pendulum released from the horizontal: the Jacobian at the start is
    singular, yet the momentum gets the scale of its rate over the span.

    >>> import numpy as np
    >>> from bondgraph.numeric import NumericModel
    >>> rhs = lambda t, x, u: np.array([-9.81 * np.sin(x[1]), x[0]])
    >>> model = NumericModel(("p", "theta"), (), (), rhs, rhs, lambda t, x, u: None)
    >>> jacobian = np.array([[0.0, -9.81 * np.cos(np.pi / 2)], [1.0, 0.0]])
    >>> atol = default_atol(model, jacobian, np.array([0.0, np.pi / 2]), lambda t: np.zeros(0), 0.0, 20.0, 1e-8)
    >>> [f"{a:.2g}" for a in atol]
    ['2e-08', '1.6e-10']
    """
    span = end - start
    if not _is_sparse(jacobian):
        jacobian = np.asarray(jacobian, dtype=float)
    scale = np.abs(x0).astype(float)
    trusted = jacobian.shape[0] > 0 and _finite(jacobian)
    if trusted and eigenvalues is None:
        eigenvalues = start_eigenvalues(jacobian)
    largest = float(np.max(np.abs(eigenvalues), initial=0.0)) if trusted and eigenvalues is not None else 0.0
    reacts = span if largest * span <= 1.0 else 1.0 / largest
    solve = _regular_solver(jacobian) if trusted else None
    for time in np.linspace(start, end, 11):  # the inputs along the span, from the initial state
        u = inputs(time)
        if not np.all(np.isfinite(u)):
            continue  # the simulation names the input if it meets it there
        rate = model.rhs(time, x0, u)
        if not np.all(np.isfinite(rate)):
            continue
        scale = np.maximum(scale, np.abs(rate) * reacts)
        if solve is not None:
            scale = np.maximum(scale, np.abs(x0 - solve(rate)))
    nominal = max(1.0, float(np.max(np.abs(x0), initial=0.0)))
    scale = np.minimum(scale, _SCALE_CAP * nominal)
    top = float(np.max(scale, initial=0.0))
    if not math.isfinite(top) or top == 0.0:
        top = 1.0
    return 1e-2 * rtol * np.maximum(scale, _SCALE_FLOOR * top)


def _is_sparse(matrix: Any) -> bool:
    return hasattr(matrix, "tocsr")


def _dense(matrix: Any) -> np.ndarray:
    return np.asarray(matrix.toarray() if _is_sparse(matrix) else matrix, dtype=float)


def _finite(matrix: Any) -> bool:
    return bool(np.all(np.isfinite(matrix.data if _is_sparse(matrix) else matrix)))


def _start_vector(n: int) -> np.ndarray:
    """ARPACK's first vector: fixed, so that a run gives the same tolerances as the one before."""
    return np.random.default_rng(0).standard_normal(n)


def start_eigenvalues(jacobian: Any) -> np.ndarray:
    """The eigenvalues of the start Jacobian that the choices read.

    All of them for a dense Jacobian; for a sparse one (a large model), the
    one of largest magnitude, by ARPACK (all of them, densely, if it does not
    converge). :func:`choose_method` bounds the decay rate of a sparse
    Jacobian itself.
    """
    if not _is_sparse(jacobian):
        return np.linalg.eigvals(np.asarray(jacobian, dtype=float))
    from scipy.sparse.linalg import ArpackError, ArpackNoConvergence, eigs

    n = jacobian.shape[0]
    if n < 4 or jacobian.nnz == 0:
        return np.linalg.eigvals(_dense(jacobian))
    try:
        return np.asarray(eigs(jacobian.astype(float), k=1, which="LM", v0=_start_vector(n),
                               return_eigenvectors=False))
    except (ArpackError, ArpackNoConvergence):
        return np.linalg.eigvals(_dense(jacobian))


def _decay_bound(jacobian: Any) -> float:
    """An upper bound of ``max(-Re lambda, 0)``: the Gershgorin discs by rows and by columns."""
    matrix = jacobian.tocsr()
    diagonal = matrix.diagonal()
    magnitudes = abs(matrix)
    by_rows = np.asarray(magnitudes.sum(axis=1)).reshape(-1) - np.abs(diagonal)
    by_cols = np.asarray(magnitudes.sum(axis=0)).reshape(-1) - np.abs(diagonal)
    bound = min(float(np.max(-diagonal + by_rows)), float(np.max(-diagonal + by_cols)))
    return max(bound, 0.0)


def _regular_solver(jacobian: Any) -> Callable[[np.ndarray], np.ndarray] | None:
    """``r -> J^-1 r`` when the condition number of ``J`` is below the limit, else None."""
    if not _is_sparse(jacobian) or jacobian.shape[0] < 4:
        dense = _dense(jacobian)
        if np.linalg.cond(dense) >= _CONDITION_LIMIT:
            return None
        return lambda rate: np.linalg.solve(dense, rate)
    from scipy.sparse.linalg import ArpackError, ArpackNoConvergence, LinearOperator, splu, svds

    matrix = jacobian.tocsc().astype(float)
    try:
        factors = splu(matrix)
    except RuntimeError:  # exactly singular
        return None
    inverse = LinearOperator(matrix.shape, matvec=factors.solve, dtype=float,
                             rmatvec=lambda r: factors.solve(r, trans="T"))
    start = _start_vector(matrix.shape[0])
    try:
        largest = svds(matrix, k=1, v0=start, return_singular_vectors=False)[0]
        inverse_largest = svds(inverse, k=1, v0=start, return_singular_vectors=False)[0]
    except (ArpackError, ArpackNoConvergence):
        return _regular_solver(_dense(jacobian))
    if not largest * inverse_largest < _CONDITION_LIMIT:
        return None
    return lambda rate: factors.solve(np.asarray(rate, dtype=float))


def is_linear_time_invariant(eqs: StateEquations) -> bool:
    """True when the rates and outputs are affine in the states and inputs, with constant coefficients.

    Never for a model with a nonsmooth law (:attr:`StateEquations.switching`):
    the slope of ``sign`` is 0 on either side of its jump, yet the model is
    not linear.
    """
    if eqs.switching:
        return False
    verdict = affine_by_tape(eqs)  # no symbolic Jacobian for a model the tape holds
    if verdict is not None:
        return verdict
    if eqs.algebraic or any(e.has(TIME) for e in (*eqs.rhs, *eqs.output_rhs)):
        return False
    variables = {*eqs.state_symbols, *eqs.input_symbols, *eqs.derivative_symbols}
    jac = eqs.jacobians
    for matrix in (jac.A, jac.B, jac.C, jac.D):
        for entry in matrix.todok().values():
            if entry.free_symbols & variables:
                return False
    return True


def nonsmooth_reason(eqs: StateEquations) -> str | None:
    """Why ``eqs`` is not linear although its Jacobian may look constant: its nonsmooth laws; None if none.

    Examples
    --------
    >>> from bondgraph import BondGraph, derive_equations
    >>> bg = BondGraph("dry").add("J", "1").add("M", "I", value=1.0).add("Rf", "R", law="0.1*sign(f)")
    >>> for a, b in [("J", "M"), ("J", "Rf")]:
    ...     _ = bg.connect(a, b)
    >>> print(nonsmooth_reason(derive_equations(bg)))
    nonsmooth, never linear: the law '0.1*sign(f)' of element 'Rf' has sign(M.p/M), which jumps where M.p/M = 0
    """
    if not eqs.switching:
        return None
    first, more = eqs.switching[0].describe(), len(eqs.switching) - 1
    return f"nonsmooth, never linear: {first}" + (f" (and {more} more)" if more else "")


def constant_inputs(names: Sequence[str], u: InputSpec, start: float) -> dict[str, float] | None:
    """Each input's value on ``(start, end]`` when every one is shown constant there, else None.

    Numbers are constant, and formulas of ``t`` that are constant after
    ``start`` (``"heaviside(t)"`` for a start at 0); functions cannot be
    shown constant. The derivative ``u'`` of a constant input is 0.

    Examples
    --------
    >>> constant_inputs(["u"], {"u": "3*heaviside(t)"}, 0.0)
    {'u': 3.0}
    >>> constant_inputs(["u"], {"u": "sin(t)"}, 0.0) is None
    True
    """
    from ..expr import parse_expression

    plain, derivatives = split_inputs(names)
    if u is None:
        return {} if not plain else None
    if not isinstance(u, Mapping):
        if callable(u) or len(plain) != 1:
            return None
        u = {plain[0]: u}
    if any(key not in names for key in u):
        return None  # the simulation names the unknown input
    after = sympy.Dummy("s", positive=True)
    values: dict[str, float] = {}
    for name in plain:
        spec = u.get(name)
        if isinstance(spec, bool) or spec is None:
            return None
        if is_real(spec):
            try:
                values[name] = check_real(spec, name)
            except ValueError:  # not finite: the simulation names it
                return None
            continue
        if not isinstance(spec, str):
            return None
        try:
            expression = parse_expression(spec, allowed=(), where=f"input {name!r}")
        except ValueError:
            return None
        later = expression.xreplace({TIME: start + after})
        if later.free_symbols or not later.is_number:
            return None
        number = finite_float(later)
        if number is None:
            return None
        values[name] = number
    for name in derivatives:
        if name in u:
            return None
        values[name] = 0.0
    return values
