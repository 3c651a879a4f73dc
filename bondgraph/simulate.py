"""Time responses of state equations: simulation, step responses and equilibria.

:func:`simulate` integrates ``dx/dt = f(t, x, u)`` of a
:class:`~bondgraph.derive.equations.StateEquations` with
:func:`scipy.integrate.solve_ivp`, or computes the exact response of a linear
model with :func:`control.forced_response`. :func:`step_response` is the
usual step test, :func:`find_equilibrium` solves ``f(x, u) = 0``.

Inputs are given by name, as numbers, as functions of ``t`` or as formulas of
``t`` such as ``"2*heaviside(t - 0.1)"`` or ``"sin(3*t)"`` (parsed by
:func:`bondgraph.expr.parse_expression`, never evaluated as Python). A model
with a storage in derivative causality behind a source needs the time
derivative of that input (the input named ``u'``): a formula is
differentiated symbolically, a constant has derivative 0, and for a function
the derivative must be given under the name ``u'``.

Choice of the solver (``method=None``): the model is linearized at the
initial state and the inputs at the start time. Let ``lambda_i`` be the
eigenvalues of that Jacobian whose real part is clearly negative (below
``-1e-8 max|lambda|``; the others are rigid-body or undamped modes). The model
is taken to be stiff when

- the stiffness ratio ``max|Re lambda| / min|Re lambda|`` exceeds ``1e3``, or
- ``max|lambda| * T`` exceeds ``1e3`` (``T`` the length of the time span):
  an explicit method is then held at its stability limit, about
  ``2 max|lambda| T`` evaluations of ``f``, while an implicit one is not.

A stiff model is solved with ``"Radau"`` (given the Jacobian), any other one
with ``"RK45"``. The choice and the reason are kept in
:attr:`SimulationResult.method` and :attr:`SimulationResult.method_reason`.

For the camera tilt mechanism with the published two-gyrator motor the
eigenvalues are ``-1731 +/- 622j`` and ``-70.2`` (ratio 24.7,
``max|lambda| = 1840``); with the single gyrator ``-1757 +/- 303j`` and
``-19.1`` (ratio 92, ``max|lambda| = 1783``). The ratio alone does not make
them stiff, but the span does: a simulation longer than about 0.55 s (1 s,
say) gets ``"Radau"``, a shorter one ``"RK45"``. Over 1 s at ``rtol=1e-8``
RK45 needs about 4700 evaluations, Radau about 2900; over 10 s RK45 needs
43000 and Radau still about 2900.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import sympy

from .errors import BondGraphError, ParameterError
from .expr import TIME, parse_expression
from .numeric import LinearSystem, NumericModel, linearize, numeric_model

if TYPE_CHECKING:
    import control
    import pandas

    from .derive.equations import StateEquations

__all__ = ["SimulationResult", "find_equilibrium", "simulate", "step_response"]

STIFFNESS_RATIO = 1e3
"""Above this ratio of the fastest to the slowest decay rate a model is stiff."""
STIFFNESS_SPAN = 1e3
"""Above this value of ``max|lambda| * T`` a model is stiff over the span ``T``."""
EXPLICIT_METHOD = "RK45"
STIFF_METHOD = "Radau"

_SOLVE_IVP_METHODS = ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA")
_IMPLICIT = ("Radau", "BDF", "LSODA")
_CONTROL_POINTS = 1001

Signal = float | str | Callable[[float], float]
InputSpec = None | float | str | Mapping[str, Signal] | Callable[[float], Any]


# -- the result ---------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class SimulationResult:
    """A simulated time response.

    Attributes
    ----------
    t : numpy.ndarray
        The times, shape ``(n_t,)``.
    states, inputs, outputs : tuple of str
        Names of the rows of ``x``, ``u`` and ``y``. ``inputs`` includes the
        input derivatives (``u'``) when the model needs them.
    x : numpy.ndarray
        States, shape ``(n_states, n_t)``.
    u : numpy.ndarray
        Inputs, shape ``(n_inputs, n_t)``.
    y : numpy.ndarray
        Outputs, shape ``(n_outputs, n_t)``.
    method : str
        The solver used (a :func:`scipy.integrate.solve_ivp` method, or
        ``"control"`` for :func:`control.forced_response`).
    method_reason : str
        Why that solver was used.
    success : bool
    message : str
        The solver's message.
    name : str
        The model's name.

    Examples
    --------
    >>> import numpy as np
    >>> from bondgraph.simulate import SimulationResult
    >>> r = SimulationResult(np.array([0.0, 1.0]), ("x",), (), ("x",), np.array([[1.0, 2.0]]),
    ...                      np.zeros((0, 2)), np.array([[1.0, 2.0]]), "RK45", "given")
    >>> r["x"].tolist(), list(r.to_table())
    ([1.0, 2.0], ['t', 'x'])
    """

    t: np.ndarray
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    x: np.ndarray
    u: np.ndarray
    y: np.ndarray
    method: str
    method_reason: str
    success: bool = True
    message: str = ""
    name: str = "model"

    def __post_init__(self) -> None:
        for label in ("t", "x", "u", "y"):
            array = np.array(getattr(self, label), dtype=float)
            array.setflags(write=False)
            object.__setattr__(self, label, array)

    @property
    def names(self) -> tuple[str, ...]:
        """Every name that ``result[name]`` accepts, each once: ``t``, states, inputs, outputs."""
        seen: dict[str, None] = {"t": None}
        for name in (*self.states, *self.inputs, *self.outputs):
            seen.setdefault(name, None)
        return tuple(seen)

    def __getitem__(self, name: str) -> np.ndarray:
        """The time series of a state, input or output (or ``"t"``) by name."""
        if name == "t":
            return self.t
        for names, rows in ((self.outputs, self.y), (self.states, self.x), (self.inputs, self.u)):
            if name in names:
                return rows[names.index(name)]
        raise KeyError(
            f"{name!r} is not a state, input or output of the simulation of {self.name!r}; "
            f"expected one of {', '.join(self.names)}"
        )

    def __contains__(self, name: object) -> bool:
        return name in self.names

    def to_table(self) -> dict[str, np.ndarray]:
        """Columns by name, ``"t"`` first, then states, inputs and outputs (each name once)."""
        return {name: self[name] for name in self.names}

    def to_pandas(self) -> pandas.DataFrame:
        """The table as a :class:`pandas.DataFrame` indexed by row number."""
        try:
            import pandas
        except ImportError:  # pragma: no cover - depends on the environment
            raise ImportError(
                "SimulationResult.to_pandas needs pandas, which is not installed; "
                "install it (pip install pandas) or use to_table()"
            ) from None
        return pandas.DataFrame(self.to_table())

    def to_control(self) -> control.TimeResponseData:
        """The response as :class:`control.TimeResponseData`, with the signal names."""
        import control

        return control.TimeResponseData(
            self.t,
            self.y,
            states=self.x,
            inputs=self.u if self.inputs else None,
            output_labels=list(self.outputs),
            state_labels=list(self.states),
            input_labels=list(self.inputs) if self.inputs else None,
            sysname=self.name,
            success=self.success,
            message=self.message,
        )

    def __repr__(self) -> str:
        span = f"t from {self.t[0]:g} to {self.t[-1]:g}" if self.t.size else "no times"
        return (
            f"SimulationResult({self.name!r}, {self.t.size} times, {span}, "
            f"states={list(self.states)}, inputs={list(self.inputs)}, "
            f"outputs={list(self.outputs)}, method={self.method!r})"
        )


# -- inputs -------------------------------------------------------------------
def _split_inputs(names: Sequence[str]) -> tuple[list[str], dict[str, str]]:
    """The plain inputs, and each derivative name ``u'`` with its input ``u``."""
    plain = [n for n in names if not (n.endswith("'") and n[:-1] in names)]
    derivatives = {n: n[:-1] for n in names if n.endswith("'") and n[:-1] in names}
    return plain, derivatives


def _formula(text: str, where: str) -> sympy.Expr:
    return parse_expression(text, allowed=(), where=where)


def _of_time(expression: sympy.Expr) -> Callable[[float], float]:
    expression = expression.xreplace({d: sympy.S.Zero for d in expression.atoms(sympy.DiracDelta)})
    function = sympy.lambdify(TIME, expression, modules="numpy")
    return lambda time: float(function(time))


def _constant(value: float) -> Callable[[float], float]:
    return lambda time: value


def _signal(name: str, spec: object, model: str) -> tuple[Callable[[float], float], sympy.Expr | None]:
    """A scalar function of time for one input, and its formula when given as text."""
    where = f"model {model!r} input {name!r}"
    if isinstance(spec, bool):
        raise ParameterError(
            f"{where}: expected a number, a formula of t or a function, found {spec!r}", [name]
        )
    if isinstance(spec, (int, float, np.integer, np.floating)):
        value = float(spec)
        if not math.isfinite(value):
            raise ParameterError(f"{where}: expected a finite number, found {value}", [name])
        return _constant(value), sympy.Float(value)
    if isinstance(spec, str):
        expression = _formula(spec, where)
        return _of_time(expression), expression
    if callable(spec):
        return (lambda time: float(spec(time))), None
    raise ParameterError(
        f"{where}: expected a number, a formula of t or a function, found {type(spec).__name__}", [name]
    )


def _input_function(
    names: Sequence[str], u: InputSpec, model: str
) -> Callable[[float], np.ndarray]:
    """``u(t)`` as an array in the order of ``names`` (inputs, then derivatives)."""
    plain, derivatives = _split_inputs(names)
    if not names:
        if u is None or (isinstance(u, Mapping) and not u):
            return lambda time: np.zeros(0)
        raise ParameterError(f"model {model!r} has no inputs, but inputs were given: {u!r:.80}")
    if callable(u) and not isinstance(u, Mapping):
        return _vector_input(names, plain, u, model)
    if u is None:
        raise ParameterError(
            f"model {model!r}: no value for input(s) {', '.join(plain)}; "
            "give u={name: number, formula of t or function}",
            plain,
        )
    if not isinstance(u, Mapping):
        if len(plain) != 1:
            raise ParameterError(
                f"model {model!r} has {len(plain)} inputs ({', '.join(plain)}); "
                f"expected a mapping from input name to signal, found {type(u).__name__}",
                plain,
            )
        u = {plain[0]: u}
    unknown = [k for k in u if k not in names]
    missing = [k for k in plain if k not in u]
    if unknown or missing:
        parts = []
        if missing:
            parts.append(f"no value for input(s) {', '.join(missing)}")
        if unknown:
            parts.append(f"{', '.join(map(str, unknown))} are not inputs; expected {', '.join(names)}")
        raise ParameterError(f"model {model!r}: " + "; ".join(parts), missing + [str(k) for k in unknown])
    signals: dict[str, Callable[[float], float]] = {}
    formulas: dict[str, sympy.Expr | None] = {}
    for name in plain:
        signals[name], formulas[name] = _signal(name, u[name], model)
    for name, base in derivatives.items():
        if name in u:
            signals[name], _ = _signal(name, u[name], model)
            continue
        formula = formulas[base]
        if formula is None:
            raise ParameterError(
                f"model {model!r} needs d/dt of input {base!r} (a storage in derivative causality "
                f"follows it); give it as u[{name!r}], or give {base!r} as a formula of t",
                [name],
            )
        signals[name] = _of_time(sympy.diff(formula, TIME))
    order = list(names)
    return lambda time: np.array([signals[n](time) for n in order], dtype=float)


def _vector_input(
    names: Sequence[str], plain: Sequence[str], u: Callable[[float], Any], model: str
) -> Callable[[float], np.ndarray]:
    def call(time: float) -> np.ndarray:
        return np.atleast_1d(np.asarray(u(time), dtype=float)).reshape(-1)

    try:
        probe = call(0.0)
    except Exception as error:  # the size is checked on the first call instead
        raise ParameterError(f"model {model!r}: the input function failed at t = 0: {error}") from error
    if probe.size == len(names):
        return call
    if probe.size == len(plain):
        needed = [n for n in names if n not in plain]
        raise ParameterError(
            f"model {model!r} needs d/dt of input(s) {', '.join(n[:-1] for n in needed)}; the input "
            f"function must return {len(names)} values ({', '.join(names)}), it returns {probe.size}",
            needed,
        )
    raise ParameterError(
        f"model {model!r}: the input function must return {len(plain)} value(s) "
        f"({', '.join(plain)}), it returns {probe.size}",
        list(plain),
    )


def _initial_state(states: Sequence[str], x0: object, model: str) -> np.ndarray:
    if x0 is None:
        return np.zeros(len(states))
    if isinstance(x0, Mapping):
        unknown = [str(k) for k in x0 if k not in states]
        if unknown:
            raise ParameterError(
                f"model {model!r} initial state: {', '.join(unknown)} are not states; "
                f"expected some of {', '.join(states)}",
                unknown,
            )
        values = np.array([float(x0.get(s, 0.0)) for s in states])
    else:
        values = np.asarray(x0, dtype=float).reshape(-1)
        if values.size != len(states):
            raise ParameterError(
                f"model {model!r} initial state: expected {len(states)} values "
                f"({', '.join(states)}), found {values.size}",
                list(states),
            )
    bad = [s for s, v in zip(states, values, strict=True) if not math.isfinite(v)]
    if bad:
        raise ParameterError(f"model {model!r} initial state: {', '.join(bad)} not finite", bad)
    return values


def _time_span(t: Any, t_eval: Any) -> tuple[float, float, np.ndarray | None]:
    if np.ndim(t) == 0:
        end = float(t)
        if not math.isfinite(end) or end <= 0:
            raise BondGraphError(f"t: expected a positive, finite end time, found {end}")
        start = 0.0
        times = None if t_eval is None else np.asarray(t_eval, dtype=float).reshape(-1)
    else:
        if t_eval is not None:
            raise BondGraphError("t_eval: the times are already given as the array t; give them once")
        times = np.asarray(t, dtype=float).reshape(-1)
        if times.size < 2 or not np.all(np.isfinite(times)) or np.any(np.diff(times) <= 0):
            raise BondGraphError(
                f"t: expected an end time or at least 2 finite, increasing times, found {times[:5]!r}"
            )
        start, end = float(times[0]), float(times[-1])
    if times is not None and (times.size == 0 or times[0] < start or times[-1] > end):
        raise BondGraphError(f"t_eval: expected times within [{start:g}, {end:g}]")
    return start, end, times


# -- the choice of solver -----------------------------------------------------
def _choose_method(jacobian: np.ndarray, span: float) -> tuple[str, str]:
    """Pick RK45 or Radau from the eigenvalues of the Jacobian (see the module docstring)."""
    if jacobian.size == 0:
        return EXPLICIT_METHOD, "no states"
    eigenvalues = np.linalg.eigvals(jacobian)
    if not np.all(np.isfinite(eigenvalues)):
        return STIFF_METHOD, "the Jacobian at the start is not finite; using an implicit method"
    largest = float(np.max(np.abs(eigenvalues)))
    decaying = eigenvalues[eigenvalues.real < -1e-8 * largest] if largest > 0 else eigenvalues[:0]
    if decaying.size == 0:
        return EXPLICIT_METHOD, "no decaying modes at the start (no eigenvalue with Re < 0): not stiff"
    rates = np.abs(decaying.real)
    ratio = float(rates.max() / rates.min())
    fastest = float(np.max(np.abs(decaying)))
    product = fastest * span
    facts = (
        f"decay rates from {rates.min():.4g} to {rates.max():.4g} 1/s (stiffness ratio {ratio:.3g}), "
        f"max|lambda|*T = {fastest:.4g}*{span:.4g} = {product:.3g}"
    )
    if ratio > STIFFNESS_RATIO:
        return STIFF_METHOD, f"stiff: {facts}; the ratio exceeds {STIFFNESS_RATIO:g}"
    if product > STIFFNESS_SPAN:
        return STIFF_METHOD, f"stiff: {facts}; max|lambda|*T exceeds {STIFFNESS_SPAN:g}"
    return EXPLICIT_METHOD, f"not stiff: {facts}"


def _default_atol(
    model: NumericModel, jacobian: np.ndarray, x0: np.ndarray, inputs: Callable[[float], np.ndarray],
    start: float, end: float, rtol: float,
) -> np.ndarray:
    """``rtol`` times each state's expected size, from quasi-static responses along the span.

    The size of state i is estimated as the largest ``|x0_i|`` or ``|x*_i|``,
    with ``x* = x0 - J^+ f(t_k, x0, u(t_k))`` at 11 times ``t_k`` (the linear
    steady state for the inputs then), floored at 1e-6 of the largest size.
    """
    scale = np.abs(x0)
    for time in np.linspace(start, end, 11):
        rate = model.rhs(time, x0, inputs(time))
        if not np.all(np.isfinite(rate)):
            continue
        step = np.linalg.lstsq(jacobian, rate, rcond=None)[0]
        scale = np.maximum(scale, np.abs(x0 - step))
    top = float(np.max(scale)) if scale.size else 0.0
    if not math.isfinite(top) or top == 0.0:
        top = 1.0
    return 1e-2 * rtol * np.maximum(scale, 1e-6 * top)


# -- simulation ---------------------------------------------------------------
class _NonFiniteError(Exception):
    def __init__(self, time: float, names: list[str]) -> None:
        super().__init__(time, names)
        self.time = time
        self.names = names


def simulate(
    eqs: StateEquations | LinearSystem,
    t: float | Sequence[float] | np.ndarray,
    x0: Mapping[str, float] | Sequence[float] | np.ndarray | None = None,
    u: InputSpec = None,
    *,
    method: str | None = None,
    rtol: float = 1e-8,
    atol: float | Sequence[float] | np.ndarray | None = None,
    parameters: Mapping[str, float] | None = None,
    t_eval: Sequence[float] | np.ndarray | None = None,
    max_step: float = math.inf,
) -> SimulationResult:
    """Simulate state equations over a time span.

    Parameters
    ----------
    eqs : StateEquations or LinearSystem
        The model. A :class:`~bondgraph.numeric.LinearSystem` is simulated
        exactly with :func:`control.forced_response` (unless ``method`` names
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
        ``"LSODA"`` or ``"control"`` (exact linear response: only for linear,
        time-invariant models). Default: chosen from the stiffness at the
        start, see the module docstring.
    rtol, atol : float
        Tolerances of the solver. Default ``atol``: ``rtol/100`` times each
        state's expected size (from the quasi-static response to the inputs),
        so that states of very different sizes are each solved accurately.
    parameters : mapping of str to float, optional
        Parameter values that replace the model's own.
    t_eval : array_like, optional
        Times at which to report the response when ``t`` is an end time.
        Default: the solver's own steps (1001 equally spaced times for
        ``"control"``).
    max_step : float
        Largest step of the solver.

    Returns
    -------
    SimulationResult

    Raises
    ------
    ParameterError
        For a missing or unknown input, an unknown state in ``x0``, a missing
        input derivative, or a missing parameter value.
    BondGraphError
        If the solver fails, or a state becomes infinite or NaN (the message
        says when and which), or ``method="control"`` is asked of a
        nonlinear model.

    Examples
    --------
    An RC circuit charged by a unit voltage: ``v_C = 1 - exp(-t/(R C))``.

    >>> from bondgraph import BondGraph, derive_equations
    >>> from bondgraph.simulate import simulate
    >>> bg = BondGraph("rc").add("V", "Se", input="u").add("J", "1")
    >>> _ = bg.add("R1", "R", value=1.0).add("C1", "C", value=0.5)
    >>> for a, b in [("V", "J"), ("J", "R1"), ("J", "C1")]:
    ...     _ = bg.connect(a, b)
    >>> eqs = derive_equations(bg, outputs=["C1.e", "R1.f"])
    >>> result = simulate(eqs, 2.0, u={"u": 1.0})
    >>> round(float(result["C1.e"][-1]), 6)   # 1 - exp(-4)
    0.981684
    >>> result.method
    'RK45'
    >>> exact = simulate(eqs, 2.0, u={"u": "heaviside(t)"}, method="control")
    >>> round(float(exact["C1.e"][-1]), 9) == round(1 - 2.718281828459045 ** -4, 9)
    True
    """
    if isinstance(eqs, LinearSystem):
        if parameters:
            raise BondGraphError("parameters: a LinearSystem has numeric matrices; give StateEquations")
        if hasattr(eqs.A, "tocsr"):  # scipy.sparse, from sparse_linearize
            return _simulate_ivp(
                _linear_numeric(eqs), "linear system", t, x0, u, method or "BDF",
                rtol, 1e-9 if atol is None else atol, t_eval, max_step,
                reason=None if method else "a large sparse linear system: BDF with the sparse A as Jacobian",
            )
        if method in (None, "control"):
            reason = "a LinearSystem is simulated exactly" if method is None else "given by the caller"
            return _simulate_linear(eqs, t, x0, u, t_eval, reason, "linear system")
        return _simulate_ivp(
            _linear_numeric(eqs), "linear system", t, x0, u, method, rtol, atol, t_eval, max_step
        )
    if method == "control":
        system, name = _exact_linear(eqs, parameters), eqs.model.name
        return _simulate_linear(system, t, x0, u, t_eval, "given by the caller", name)
    if method is not None and method not in _SOLVE_IVP_METHODS:
        raise BondGraphError(
            f"method: expected one of {', '.join((*_SOLVE_IVP_METHODS, 'control'))} or None, found {method!r}"
        )
    model = numeric_model(eqs, parameters)
    return _simulate_ivp(model, eqs.model.name, t, x0, u, method, rtol, atol, t_eval, max_step)


def _simulate_ivp(
    model: NumericModel, name: str, t: object, x0: object, u: InputSpec, method: str | None,
    rtol: float, atol: object, t_eval: object, max_step: float, reason: str | None = None,
) -> SimulationResult:
    from scipy.integrate import solve_ivp

    start, end, times = _time_span(t, t_eval)
    state = _initial_state(model.states, x0, name)
    inputs = _input_function(model.inputs, u, name)
    u0 = inputs(start)
    if not np.all(np.isfinite(u0)):
        raise ParameterError(f"model {name!r}: the inputs at t = {start:g} are not finite: {u0}")
    jacobian0 = model.jacobian(start, state, u0) if state.size else np.zeros((0, 0))
    if method is None:
        method, reason = _choose_method(jacobian0, end - start)
    elif reason is None:
        reason = "given by the caller"
    if not state.size:  # outputs of the inputs alone
        grid = times if times is not None else np.linspace(start, end, _CONTROL_POINTS)
        return _result(model, name, grid, np.zeros((0, grid.size)), inputs, method, reason, True, "no states")
    tolerance = _default_atol(model, jacobian0, state, inputs, start, end, rtol) if atol is None else atol
    where: dict[str, Any] = {"t": start, "x": state}

    def rate(time: float, x: np.ndarray) -> np.ndarray:
        where["t"], where["x"] = time, x
        value = model.rhs(time, x, inputs(time))
        if not np.all(np.isfinite(value)):
            pairs = zip(model.states, x, value, strict=True)
            bad = [s for s, v, d in pairs if not (math.isfinite(v) and math.isfinite(d))]
            raise _NonFiniteError(time, bad or list(model.states))
        return value

    options: dict[str, Any] = {"rtol": rtol, "atol": tolerance, "max_step": max_step, "t_eval": times}
    if method in _IMPLICIT:
        options["jac"] = lambda time, x: model.jacobian(time, x, inputs(time))
    try:
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            solution = solve_ivp(rate, (start, end), state, method=method, **options)
    except _NonFiniteError as error:
        raise BondGraphError(
            f"model {name!r}: the solution blew up at t = {error.time:.6g}: "
            f"{', '.join(error.names)} (or its rate) became infinite or NaN ({method})"
        ) from None
    if solution.status < 0:
        last = np.abs(np.asarray(where["x"], dtype=float))
        worst = int(np.argmax(last))
        raise BondGraphError(
            f"model {name!r}: the solver {method} failed at t = {where['t']:.6g} of [{start:g}, {end:g}]: "
            f"{solution.message} (largest state then: |{model.states[worst]}| = {last[worst]:.3g}; "
            "the solution may blow up there)"
        )
    return _result(model, name, solution.t, solution.y, inputs, method, reason, True, str(solution.message))


def _result(
    model: NumericModel, name: str, times: np.ndarray, x: np.ndarray, inputs: Callable[[float], np.ndarray],
    method: str, reason: str, success: bool, message: str,
) -> SimulationResult:
    u = np.array([inputs(time) for time in times]).T.reshape(len(model.inputs), len(times))
    y = np.array([model.output(time, x[:, k], u[:, k]) for k, time in enumerate(times)]).T
    y = y.reshape(len(model.outputs), len(times))
    bad = ~np.isfinite(y)
    if bad.any():
        row, column = np.argwhere(bad)[0]
        raise BondGraphError(
            f"model {name!r}: output {model.outputs[row]} is not finite at t = {times[column]:.6g}"
        )
    return SimulationResult(
        t=times, states=model.states, inputs=model.inputs, outputs=model.outputs, x=x, u=u, y=y,
        method=method, method_reason=reason, success=success, message=message, name=name,
    )


def _linear_numeric(system: LinearSystem) -> NumericModel:
    a, b, c, d = (
        m if hasattr(m, "tocsr") else np.asarray(m, dtype=float) for m in (system.A, system.B, system.C, system.D)
    )
    return NumericModel(
        states=system.states, inputs=system.inputs, outputs=system.outputs,
        rhs=lambda t, x, u: a @ np.asarray(x, float) + b @ np.asarray(u, float).reshape(-1),
        output=lambda t, x, u: c @ np.asarray(x, float) + d @ np.asarray(u, float).reshape(-1),
        jacobian=lambda t, x, u: a,
    )


def _exact_linear(eqs: StateEquations, parameters: Mapping[str, float] | None) -> LinearSystem:
    """A, B, C, D of a linear time-invariant model; constant terms become the input ``1``."""
    values = dict(eqs.parameters)
    for symbol in eqs.parameters:
        if parameters and symbol.name in parameters:
            values[symbol] = float(parameters[symbol.name])
    variables = [*eqs.state_symbols, *eqs.input_symbols, *eqs.derivative_symbols]
    for label, rows in (("state", eqs.states), ("output", eqs.outputs)):
        exprs = eqs.rhs if label == "state" else eqs.output_rhs
        for name, expr in zip(rows, exprs, strict=True):
            known = expr.xreplace({s: v for s, v in values.items() if v is not None})
            if not _is_linear(known, variables):
                raise BondGraphError(
                    f"model {eqs.model.name!r}: method='control' needs a linear, time-invariant model; "
                    f"the {label} equation of {name} is {sympy.sstr(expr)}; use a solve_ivp method, "
                    "or simulate eqs.linearize(at=...) for small deviations"
                )
    system = linearize(eqs, None, parameters)
    model = numeric_model(eqs, parameters)
    zero_x, zero_u = np.zeros(len(model.states)), np.zeros(len(model.inputs))
    f0, y0 = model.rhs(0.0, zero_x, zero_u), model.output(0.0, zero_x, zero_u)
    if not (np.any(f0) or np.any(y0)):
        return system
    return LinearSystem(
        system.A, np.column_stack([system.B, f0]), system.C, np.column_stack([system.D, y0]),
        system.states, (*system.inputs, "1"), system.outputs,
    )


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


def _simulate_linear(
    system: LinearSystem, t: object, x0: object, u: InputSpec, t_eval: object, reason: str, name: str,
) -> SimulationResult:
    import control

    start, end, times = _time_span(t, t_eval)
    grid = times if times is not None else np.linspace(start, end, _CONTROL_POINTS)
    steps = np.diff(grid)
    if not np.allclose(steps, steps.mean(), rtol=1e-9, atol=0.0):
        raise BondGraphError(
            "method 'control': control.forced_response needs equally spaced times; "
            "give t as an end time or as numpy.linspace(...)"
        )
    constant = system.inputs[-1:] == ("1",)
    names = system.inputs[:-1] if constant else system.inputs
    state = _initial_state(system.states, x0, name)
    inputs = _input_function(names, u, name)
    signal = np.array([inputs(time) for time in grid]).T.reshape(len(names), grid.size)
    full = np.vstack([signal, np.ones((1, grid.size))]) if constant else signal
    b, d = np.asarray(system.B, float), np.asarray(system.D, float)
    if full.shape[0] == 0:  # python-control wants at least one input
        b, d = np.zeros((len(system.states), 1)), np.zeros((len(system.outputs), 1))
        full = np.zeros((1, grid.size))
    plant = control.ss(np.asarray(system.A, float), b, np.asarray(system.C, float), d)
    response = control.forced_response(plant, grid, full, state, return_x=True, squeeze=False)
    x = np.asarray(response.states, dtype=float).reshape(len(system.states), grid.size)
    y = np.asarray(response.outputs, dtype=float).reshape(len(system.outputs), grid.size)
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise BondGraphError(f"model {name!r}: the linear response is not finite (unstable over the span?)")
    return SimulationResult(
        t=grid, states=system.states, inputs=tuple(names), outputs=system.outputs, x=x, u=signal, y=y,
        method="control", method_reason=reason, success=True,
        message="exact response by control.forced_response", name=name,
    )


# -- step response and equilibrium -------------------------------------------
def step_response(
    eqs: StateEquations | LinearSystem,
    input: str,
    t: float | Sequence[float] | np.ndarray,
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
    t : float or array_like
        End time or times, as for :func:`simulate`.
    amplitude : float
        Height of the step.
    **options
        Passed on to :func:`simulate` (``method``, ``rtol``, ``t_eval``, ...).

    Notes
    -----
    The input is held at ``amplitude`` over the whole span, so the
    derivative of an input that a dependent storage needs is 0: the impulse
    at the jump itself is not part of the response.

    Examples
    --------
    >>> from bondgraph import BondGraph, derive_equations
    >>> from bondgraph.simulate import step_response
    >>> bg = BondGraph("rc").add("V", "Se", input="u").add("J", "1")
    >>> _ = bg.add("R1", "R", value=1.0).add("C1", "C", value=0.5)
    >>> for a, b in [("V", "J"), ("J", "R1"), ("J", "C1")]:
    ...     _ = bg.connect(a, b)
    >>> r = step_response(derive_equations(bg, outputs=["C1.e"]), "u", 2.0, amplitude=3.0)
    >>> round(float(r["C1.e"][-1]), 5)   # 3 (1 - exp(-4))
    2.94505
    """
    names = eqs.inputs
    plain, _ = _split_inputs(names)
    if input not in plain:
        raise ParameterError(
            f"step_response: {input!r} is not an input; expected one of {', '.join(plain)}", [input]
        )
    if "x0" in options:
        raise BondGraphError("step_response starts from rest; use simulate() for another initial state")
    u = {name: (float(amplitude) if name == input else 0.0) for name in plain}
    return simulate(eqs, t, None, u, **options)


def find_equilibrium(
    eqs: StateEquations | LinearSystem,
    u: Mapping[str, float] | float | None = None,
    *,
    guess: Mapping[str, float] | Sequence[float] | np.ndarray | None = None,
    parameters: Mapping[str, float] | None = None,
) -> dict[str, float]:
    """The state at which ``dx/dt = f(x, u) = 0`` for constant inputs.

    Solved with :func:`scipy.optimize.root` (Powell's hybrid method, with the
    Jacobian) from ``guess``, at ``t = 0``. For a linear model the result is
    ``-A^-1 B u``.

    Parameters
    ----------
    eqs : StateEquations or LinearSystem
    u : mapping of str to float, or float, optional
        Constant input values by name (a number alone for a model with one
        input); default: every input 0. Input derivatives are 0.
    guess : mapping or array_like, optional
        Where to start (state name -> value, missing ones 0). Default: 0.
    parameters : mapping of str to float, optional
        Parameter values that replace the model's own.

    Returns
    -------
    dict of str to float
        State name -> value. A state on which ``f`` does not depend (an
        angle of a free shaft) keeps its guess.

    Raises
    ------
    BondGraphError
        If no equilibrium is found from the guess (the message gives the
        largest remaining rate).
    ParameterError
        For an unknown or missing input, or an unknown state in ``guess``.

    Examples
    --------
    >>> from bondgraph import BondGraph, derive_equations
    >>> from bondgraph.simulate import find_equilibrium
    >>> bg = BondGraph("rc").add("V", "Se", input="u").add("J", "1")
    >>> _ = bg.add("R1", "R", value=1.0).add("C1", "C", value=0.5)
    >>> for a, b in [("V", "J"), ("J", "R1"), ("J", "C1")]:
    ...     _ = bg.connect(a, b)
    >>> find_equilibrium(derive_equations(bg), {"u": 2.0})   # q = C u
    {'C1.q': 1.0}
    """
    from scipy.optimize import root

    if isinstance(eqs, LinearSystem):
        model, name = _linear_numeric(eqs), "linear system"
    else:
        model, name = numeric_model(eqs, parameters), eqs.model.name
    plain, derivatives = _split_inputs(model.inputs)
    if u is None:
        values: Mapping[str, object] = {n: 0.0 for n in plain}
    elif isinstance(u, Mapping):
        values = u
    else:
        values = {plain[0]: u} if len(plain) == 1 else u  # type: ignore[assignment]
    if isinstance(values, Mapping):
        bad = [k for k, v in values.items() if isinstance(v, bool) or not isinstance(v, (int, float))]
        if bad:
            raise ParameterError(
                f"model {name!r} equilibrium: constant inputs only; {', '.join(bad)} are not numbers", bad
            )
        values = {**{d: 0.0 for d in derivatives}, **values}
    inputs = _input_function(model.inputs, values, name)(0.0)  # type: ignore[arg-type]
    start = _initial_state(model.states, guess, name)

    def residual(x: np.ndarray) -> np.ndarray:
        return model.rhs(0.0, x, inputs)

    def jacobian(x: np.ndarray) -> np.ndarray:
        return model.jacobian(0.0, x, inputs)

    first = residual(start)
    if not np.all(np.isfinite(first)):
        raise BondGraphError(f"model {name!r} equilibrium: the rates at the guess are not finite: {first}")
    if not np.any(first):
        return {s: float(v) for s, v in zip(model.states, start, strict=True)}
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        solution = root(residual, start, jac=jacobian, method="hybr")
    x, rest = np.asarray(solution.x, float), residual(np.asarray(solution.x, float))
    size = float(np.max(np.abs(first)))
    finite = bool(np.all(np.isfinite(x)) and np.all(np.isfinite(rest)))
    if not finite or float(np.max(np.abs(rest))) > 1e-9 * size:
        worst = _worst_rate(model, x, inputs, rest)
        why = " ".join(str(solution.message).split())
        raise BondGraphError(
            f"model {name!r}: no equilibrium found from the guess ({why}); "
            f"d({model.states[worst]})/dt is still {rest[worst]:.4g}, expected 0 "
            "(a free coordinate driven at a constant rate has none)"
        )
    return {s: float(v) for s, v in zip(model.states, x, strict=True)}


def _worst_rate(model: NumericModel, x: np.ndarray, inputs: np.ndarray, rest: np.ndarray) -> int:
    """The state whose rate is furthest from balance, relative to the terms that make it up."""
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(rest))):
        return int(np.argmax(~np.isfinite(rest))) if not np.all(np.isfinite(rest)) else 0
    terms = np.abs(model.jacobian(0.0, x, inputs)) @ np.abs(x)
    offset = np.abs(model.rhs(0.0, np.zeros_like(x), inputs))
    size = terms + offset
    relative = np.abs(rest) / np.where(size > 0, size, np.inf)
    return int(np.argmax(relative)) if np.any(relative > 0) else int(np.argmax(np.abs(rest)))
