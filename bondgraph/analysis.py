# (A, B, C, D, G, K, T: the names control theory gives them.)
"""Analysis of linear(ized) bond-graph models: transfer functions, step metrics, stability, loops.

Every function takes the system first and returns a new value. A *system* is
any of

- a :class:`~bondgraph.derive.equations.StateEquations` (linearized first with
  ``eqs.linearize()``, i.e. at the zero operating point),
- a :class:`~bondgraph.numeric.LinearSystem`,
- a python-control ``StateSpace`` or ``TransferFunction``.

Inputs and outputs are chosen by name (``input="u_V"``, ``output="L1.f"``);
when the system has only one, it is the default. The numeric work is done by
python-control (``step_info``, ``feedback``, ``frequency_response``,
``root_locus_map``, ...) and the symbolic work by sympy; this module only
chooses the channel, checks the arguments and names the results. It draws
nothing: plots are built from the data returned here.

Examples
--------
>>> import bondgraph as bgt
>>> from bondgraph import analysis
>>> bg = bgt.loads('''
... elements:
...   - {name: V, type: Se, input: u}
...   - {name: J, type: "1"}
...   - {name: R, type: R, value: 2.0}
...   - {name: L, type: I, value: 0.5}
...   - {name: C, type: C, value: 0.1}
... bonds: [[V, J], [J, R], [J, L], [J, C]]
... outputs: [C.e]
... ''')
>>> eqs = bgt.derive_equations(bg)
>>> analysis.symbolic_transfer_function(eqs, "u", "C.e")
1/(C*L*s**2 + C*R*s + 1)
>>> analysis.stability(eqs).classification
'stable focus'
>>> round(analysis.step_metrics(eqs, T=5.0, T_num=5001).overshoot, 1)
20.8
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, NamedTuple, TypeAlias

import numpy as np
import sympy

from .derive.equations import StateEquations
from .errors import BondGraphError, ModelError
from .expr import TIME
from .numeric import LinearSystem, parameter_values

if TYPE_CHECKING:
    import control
    from numpy.typing import ArrayLike

    System: TypeAlias = StateEquations | LinearSystem | control.StateSpace | control.TransferFunction
    LTI: TypeAlias = control.StateSpace | control.TransferFunction

__all__ = [
    "FrequencyResponse",
    "PoleZero",
    "Stability",
    "StepMetrics",
    "TimeResponse",
    "closed_loop",
    "frequency_response",
    "gain",
    "gain_for_damping",
    "impulse_response",
    "pd",
    "pole_zero",
    "s",
    "stability",
    "step_metrics",
    "step_response",
    "symbolic_transfer_function",
    "transfer_function",
]

#: The Laplace variable of :func:`symbolic_transfer_function`.
s = sympy.Symbol("s")

Channel: TypeAlias = str | int | None
"""An input or output: its name, its index, or None for the only one."""


# -- results --------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class StepMetrics:
    """Characteristics of a unit-step response (from ``control.step_info``).

    Attributes
    ----------
    settling_time : float
        The time after which the response stays within ``settling_band`` of
        the steady-state value (band relative to the steady-state value).
    peak_time : float
        The time of the first (absolute) peak.
    overshoot : float
        Percent overshoot of the peak above the steady-state value.
    rise_time : float
        The time from the lower to the upper rise limit (10 % to 90 % of the
        steady-state value by default).
    steady_state : float
        The final value (the DC gain).
    peak : float
        The absolute peak value.
    undershoot : float
        Percent undershoot (a response that first goes the wrong way).
    settling_band : float
        The relative band used for ``settling_time``: 0.02 is the 2 % band.
    settling_min, settling_max : float
        The extreme values after the rise time.
    """

    settling_time: float
    peak_time: float
    overshoot: float
    rise_time: float
    steady_state: float
    peak: float
    undershoot: float
    settling_band: float
    settling_min: float = math.nan
    settling_max: float = math.nan


@dataclass(frozen=True, eq=False)
class Stability:
    """The stability of the equilibrium of ``dx/dt = A x``.

    Attributes
    ----------
    eigenvalues : numpy.ndarray of complex
        Sorted by real part, then imaginary part.
    classification : str
        For two states: ``"stable node"``, ``"unstable node"``, ``"saddle"``,
        ``"stable focus"``, ``"unstable focus"``, ``"centre"`` or
        ``"degenerate"`` (a zero eigenvalue). For one state: ``"stable node"``,
        ``"unstable node"`` or ``"degenerate"``. For more states:
        ``"stable focus"`` (all real parts negative, a complex pair),
        ``"stable node"`` (all negative and real), ``"saddle"`` (real parts of
        both signs), ``"unstable"`` (some positive real part, none negative,
        or a repeated eigenvalue on the imaginary axis with too few
        eigenvectors), ``"marginally stable"`` (eigenvalues on the imaginary
        axis, the others stable). ``"static"`` when there is no state.
    stable : bool
        Asymptotically stable: every real part is negative.
    dominant : tuple of complex
        The eigenvalue, or the complex pair, with the largest real part (for
        a stable system, the one closest to the imaginary axis).
    damping_ratios : numpy.ndarray of float
        ``zeta = -Re(lambda) / |lambda|`` per eigenvalue (NaN for a zero one).
    natural_frequencies : numpy.ndarray of float
        ``omega_n = |lambda|`` per eigenvalue.
    """

    eigenvalues: np.ndarray
    classification: str
    stable: bool
    dominant: tuple[complex, ...]
    damping_ratios: np.ndarray
    natural_frequencies: np.ndarray


@dataclass(frozen=True, eq=False)
class FrequencyResponse:
    """A frequency response of one channel.

    Attributes
    ----------
    omega : numpy.ndarray
        Angular frequencies, rad/s.
    magnitude : numpy.ndarray
        ``|G(j omega)|``.
    phase_deg : numpy.ndarray
        The phase of ``G(j omega)`` in degrees, unwrapped along ``omega``.
    magnitude_db : numpy.ndarray
        ``20 log10 |G(j omega)|``.
    """

    omega: np.ndarray
    magnitude: np.ndarray
    phase_deg: np.ndarray
    magnitude_db: np.ndarray


@dataclass(frozen=True, eq=False)
class PoleZero:
    """The poles and zeros of one channel, each sorted by real then imaginary part."""

    poles: np.ndarray
    zeros: np.ndarray


class TimeResponse(NamedTuple):
    """A time response ``(t, y)`` of one channel; unpacks as a pair."""

    t: np.ndarray
    y: np.ndarray


# -- choosing a channel -----------------------------------------------------------------------------


def _frozen(values: ArrayLike, dtype: type = complex) -> np.ndarray:
    array: np.ndarray = np.array(values, dtype=dtype).reshape(-1)
    array.setflags(write=False)
    return array


def _sorted(values: ArrayLike) -> np.ndarray:
    items = np.asarray(values, dtype=complex).reshape(-1)
    return _frozen(sorted(items, key=lambda z: (z.real, z.imag)))


def _derivative_name(name: str) -> str:
    """The input name the numeric stage gives to the time derivative of input ``name``."""
    return f"{name}'"


def _pick(kind: str, wanted: Channel, names: Sequence[str]) -> int:
    """The index of ``wanted`` among ``names``; the only one when ``wanted`` is None."""
    listed = ", ".join(names) if names else "none"
    if wanted is None:
        if len(names) == 1:
            return 0
        if not names:
            raise ModelError(f"the system has no {kind}s: give the model some {kind}s")
        raise ModelError(
            f"the system has {len(names)} {kind}s ({listed}): name one with {kind}=..."
        )
    if isinstance(wanted, (int, np.integer)) and not isinstance(wanted, bool):
        if 0 <= wanted < len(names):
            return int(wanted)
        raise ModelError(f"{kind} index {wanted}: expected 0 to {len(names) - 1} ({listed})")
    if isinstance(wanted, str) and wanted in names:
        return list(names).index(wanted)
    raise ModelError(f"{kind} {wanted!r}: expected one of {listed}")


def _linear(system: StateEquations | LinearSystem) -> LinearSystem:
    return system.linearize() if isinstance(system, StateEquations) else system


def _channel(system: object, input: Channel, output: Channel) -> LTI:
    """The single-input single-output python-control system from ``input`` to ``output``."""
    import control

    if isinstance(system, (StateEquations, LinearSystem)):
        return _linear_channel(_linear(system), input, output)
    if isinstance(system, (control.StateSpace, control.TransferFunction)):
        i = _pick("input", input, list(system.input_labels))
        j = _pick("output", output, list(system.output_labels))
        if system.ninputs == 1 and system.noutputs == 1:
            return system
        return system[j, i]
    raise ModelError(
        "expected a StateEquations, a LinearSystem or a python-control StateSpace or "
        f"TransferFunction, found {type(system).__name__}"
    )


def _linear_channel(lin: LinearSystem, input: Channel, output: Channel) -> LTI:
    """One channel of a LinearSystem; an input's derivative channel is folded in as ``s G'``."""
    import control

    derivatives = {_derivative_name(u) for u in lin.inputs}
    proper_inputs = [u for u in lin.inputs if u not in derivatives]
    if isinstance(input, str) and input in derivatives:
        proper_inputs = list(lin.inputs)
    i = lin.inputs.index(proper_inputs[_pick("input", input, proper_inputs)])
    j = _pick("output", output, list(lin.outputs))
    sub = _ss(lin, i, j)
    dot = _derivative_name(lin.inputs[i])
    if dot not in lin.inputs:
        return sub
    derivative = _ss(lin, lin.inputs.index(dot), j)
    return _ss2tf(sub) + control.tf([1.0, 0.0], [1.0]) * _ss2tf(derivative)


def _ss(lin: LinearSystem, i: int, j: int) -> control.StateSpace:
    import control

    n, m, p = len(lin.states), len(lin.inputs), len(lin.outputs)
    return control.ss(
        np.reshape(lin.A, (n, n)),
        np.reshape(lin.B, (n, m))[:, [i]],
        np.reshape(lin.C, (p, n))[[j], :],
        np.reshape(lin.D, (p, m))[[j]][:, [i]],
    )


def _ss2tf(system: control.StateSpace) -> control.TransferFunction:
    """``control.ss2tf`` of a one-input one-output system, round-off trimmed.

    The conversion leaves round-off (about 1e-16 relative) where the leading
    numerator coefficients are zero; they would read as spurious zeros far out
    and make scipy warn about badly conditioned coefficients, so they go.
    """
    import control
    from scipy.signal import BadCoefficients

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", BadCoefficients)
        tf = control.ss2tf(system)
    num = np.asarray(tf.num[0][0], dtype=float)
    den = np.asarray(tf.den[0][0], dtype=float)
    tol = 1e-12 * max(float(np.max(np.abs(num), initial=0.0)), float(np.max(np.abs(den), initial=0.0)))
    keep = 0
    while keep < len(num) - 1 and abs(num[keep]) <= tol:
        keep += 1
    return control.tf(num[keep:], den, tf.dt)


def _as_tf(system: object) -> control.TransferFunction:
    import control

    if isinstance(system, control.TransferFunction):
        return system
    if isinstance(system, (int, float, np.integer, np.floating)) and not isinstance(system, bool):
        return control.tf([float(system)], [1.0])
    return transfer_function(system)


# -- transfer functions ---------------------------------------------------------------------------


def transfer_function(
    system: System, input: Channel = None, output: Channel = None, *, minimal: bool = False
) -> control.TransferFunction:
    """The transfer function from one input to one output.

    Parameters
    ----------
    system : StateEquations, LinearSystem or python-control system
    input, output : str or int, optional
        Names (or indices); default: the only one. When the model needs the
        time derivative ``u'`` of the input, its channel is added as ``s G'(s)``.
    minimal : bool
        Cancel common poles and zeros (``TransferFunction.minreal``).

    Returns
    -------
    control.TransferFunction
        ``control.ss2tf`` of the one-input one-output sub-system.

    Raises
    ------
    ModelError
        If the input or output is not named and there are several, or the name
        is unknown (the message lists the names).

    Examples
    --------
    >>> import numpy as np
    >>> from bondgraph.numeric import LinearSystem
    >>> lin = LinearSystem(np.array([[-4.0, -10.0], [2.0, 0.0]]), np.array([[1.0], [0.0]]),
    ...                    np.array([[2.0, 0.0]]), np.zeros((1, 1)), ("L.p", "C.q"), ("u",), ("L.f",))
    >>> G = transfer_function(lin, "u", "L.f")
    >>> complex(G(1j))  # 2 s / (s^2 + 4 s + 20) at s = j
    (0.02122...+0.10079...j)
    """
    import control

    sub = _channel(system, input, output)
    tf = sub if isinstance(sub, control.TransferFunction) else _ss2tf(sub)
    return tf.minreal() if minimal else tf


def symbolic_transfer_function(
    eqs: StateEquations,
    input: str | None = None,
    output: str | None = None,
    *,
    values: bool | Mapping[str, float] = False,
) -> sympy.Expr:
    """``C (s I - A)^{-1} B + D`` in the Laplace variable :data:`s`, exactly.

    ``A, B, C, D`` are the symbolic Jacobians of ``eqs.rhs`` and
    ``eqs.output_rhs``; the result is exact for linear models. It is computed
    with a linear solve of ``(s I - A) X = B`` (never a symbolic inverse) and
    brought to one fraction with ``sympy.cancel``: a polynomial numerator over
    a polynomial denominator, each grouped by powers of ``s``, with the
    product of parameters common to all its terms taken out. When
    the model needs the time derivative ``u'`` of the input, ``u'`` enters as
    ``s u`` (zero initial conditions).

    Parameters
    ----------
    eqs : StateEquations
    input, output : str, optional
        Default: the only one.
    values : bool or mapping of str to float
        ``True`` substitutes the model's parameter values (a mapping: with
        these overrides); the coefficients are then floats and the
        denominator is monic.

    Returns
    -------
    sympy.Expr

    Raises
    ------
    ModelError
        If the model is not linear in its states and inputs, an input or
        output name is unknown, or a parameter is called ``s``.
    ParameterError
        With ``values``, if a parameter has no value.

    Examples
    --------
    >>> import bondgraph as bgt
    >>> bg = bgt.loads('''
    ... elements:
    ...   - {name: V, type: Se, input: u}
    ...   - {name: J, type: "1"}
    ...   - {name: R, type: R, value: 2.0}
    ...   - {name: L, type: I, value: 0.5}
    ... bonds: [[V, J], [J, R], [J, L]]
    ... outputs: [L.f]
    ... ''')
    >>> eqs = bgt.derive_equations(bg)
    >>> symbolic_transfer_function(eqs)
    1/(L*s + R)
    >>> symbolic_transfer_function(eqs, values=True)
    2.0/(s + 4.0)
    """
    u = eqs.input_symbols[_pick("input", input, list(eqs.inputs))]
    y_index = _pick("output", output, list(eqs.outputs))
    clash = sorted({str(x) for x in (*eqs.parameters, *eqs.state_symbols) if str(x) == s.name})
    if clash:
        raise ModelError(
            f"model {eqs.model.name!r}: a parameter or state is called 's', the Laplace variable "
            "of the transfer function; rename it"
        )
    xs = list(eqs.state_symbols)
    rhs = sympy.Matrix(eqs.rhs)
    ys = sympy.Matrix([eqs.output_rhs[y_index]])
    derivative = dict(zip(eqs.input_derivatives, eqs.derivative_symbols, strict=True)).get(u.name)
    A = rhs.jacobian(xs) if xs else sympy.zeros(0, 0)
    B = _input_column(rhs, u, derivative)
    C = ys.jacobian(xs) if xs else sympy.zeros(1, 0)
    D = _input_column(ys, u, derivative)
    _check_linear(eqs, (A, B, C, D))
    if values is not False:
        overrides = values if isinstance(values, Mapping) else None
        exact = {k: sympy.Rational(repr(v)) for k, v in parameter_values(eqs, overrides).items()}
        A, B, C, D = (M.xreplace(exact) for M in (A, B, C, D))
    n = len(xs)
    G = D[0, 0]
    if n:
        X = (s * sympy.eye(n) - A).LUsolve(B)
        G = G + (C * X)[0, 0]
    return _tidy(sympy.cancel(sympy.together(G)), numeric=values is not False)


def _input_column(rows: sympy.Matrix, u: sympy.Symbol, derivative: sympy.Symbol | None) -> sympy.Matrix:
    column = rows.diff(u)
    if derivative is not None:
        column = column + s * rows.diff(derivative)
    return sympy.Matrix(column)


def _check_linear(eqs: StateEquations, matrices: Sequence[sympy.Matrix]) -> None:
    variables = {*eqs.state_symbols, *eqs.input_symbols, *eqs.derivative_symbols, TIME}
    found = set()
    for matrix in matrices:
        found |= matrix.free_symbols & variables
    if found:
        names = ", ".join(sorted(str(v) for v in found))
        raise ModelError(
            f"model {eqs.model.name!r}: a symbolic transfer function needs equations linear in the "
            f"states and inputs, but the Jacobians depend on {names}; linearize at an operating "
            "point and use transfer_function(eqs.linearize(at=...)) instead"
        )


def _tidy(G: sympy.Expr, numeric: bool) -> sympy.Expr:
    """A polynomial in ``s`` over a polynomial in ``s``.

    Symbolic: the monomial common to all terms of the numerator and of the
    denominator is taken out, and the terms are grouped by powers of ``s``.
    Numeric: the denominator is monic and the coefficients are floats.
    """
    num, den = sympy.fraction(G)
    if numeric:
        pn, pd = sympy.Poly(num, s), sympy.Poly(den, s)
        lead = pd.LC()

        def build(p: sympy.Poly) -> sympy.Expr:
            terms = []
            for (k,), c in p.terms():
                c = c / lead
                terms.append((c if c == 1 else sympy.Float(c, 15)) * s**k)
            return sympy.Add(*terms)

        return build(pn) / build(pd)
    cn, num = _monomial_content(sympy.expand(num))
    cd, den = _monomial_content(sympy.expand(den))
    top = _by_powers(num)
    if top and top[max(top)].could_extract_minus_sign():
        cn, top = -cn, {k: -c for k, c in top.items()}
    bottom = _by_powers(den)

    def polynomial(coefficients: dict[int, sympy.Expr]) -> sympy.Expr:
        return sympy.Add(*(c * s**k for k, c in coefficients.items()))

    return (cn / cd) * polynomial(top) / polynomial(bottom)


def _monomial_content(expr: sympy.Expr) -> tuple[sympy.Expr, sympy.Expr]:
    """``(m, rest)`` with ``expr = m * rest`` and ``m`` the symbol powers (not ``s``) every term has."""
    terms = sympy.Add.make_args(expr)
    common: dict[sympy.Basic, sympy.Expr] | None = None
    for term in terms:
        _, monomial = term.as_coeff_Mul()
        powers = {
            base: exponent
            for base, exponent in monomial.as_powers_dict().items()
            if base.is_Symbol and base != s and exponent.is_Integer and exponent > 0
        }
        common = powers if common is None else {b: min(e, powers[b]) for b, e in common.items() if b in powers}
        if not common:
            return sympy.Integer(1), expr
    content = sympy.Mul(*(b**e for b, e in (common or {}).items()))
    return content, sympy.Add(*(term / content for term in terms))


def _by_powers(expr: sympy.Expr) -> dict[int, sympy.Expr]:
    """The coefficients of ``expr``, a polynomial in ``s``, by power."""
    found = sympy.collect(expr, s, evaluate=False)
    coefficients: dict[int, sympy.Expr] = {}
    for key, value in found.items():
        power = sympy.degree(key, s) if key != 1 else 0
        coefficients[int(power)] = coefficients.get(int(power), sympy.Integer(0)) + value
    return coefficients


# -- time responses and step metrics --------------------------------------------------------------


def _unstable_poles(sub: LTI) -> list[complex]:
    import control

    tf = sub if isinstance(sub, control.TransferFunction) else _ss2tf(sub)
    poles = np.asarray(tf.minreal().poles(), dtype=complex)
    scale = max(1.0, float(np.max(np.abs(poles)))) if poles.size else 1.0
    return [complex(p) for p in poles if p.real >= -1e-9 * scale]


DEFAULT_STEP_POINTS = 20001
"""Points of the time grid of :func:`step_metrics` when only the end time (or nothing) is given."""


def step_metrics(
    system: System,
    *,
    input: Channel = None,
    output: Channel = None,
    settling: float = 0.02,
    T: ArrayLike | float | None = None,
    T_num: int | None = None,
    rise: tuple[float, float] = (0.1, 0.9),
) -> StepMetrics:
    """Settling time, peak time, overshoot, rise time of the unit-step response.

    Computed by ``control.step_info(sys, T=T, SettlingTimeThreshold=settling,
    RiseTimeLimits=rise)``.

    Parameters
    ----------
    system : StateEquations, LinearSystem or python-control system
    input, output : str or int, optional
        Default: the only one.
    settling : float
        The settling band, relative to the steady-state value: 0.02 (the 2 %
        band, the default) or e.g. 0.05 for the 5 % band.
    T : array_like or float, optional
        The time grid (or the final time). The metrics are read off this grid,
        so a fine grid gives accurate times; default: python-control's choice.
    T_num : int, optional
        The number of time points when ``T`` is not an array (default
        :data:`DEFAULT_STEP_POINTS`).
    rise : (float, float)
        The rise-time limits, as fractions of the steady-state value.

    Returns
    -------
    StepMetrics

    Raises
    ------
    BondGraphError
        If the channel has a pole with a non-negative real part (no steady
        state), or the band or limits are out of range.

    Examples
    --------
    >>> import control
    >>> m = step_metrics(control.tf([4.0], [1.0, 2.0, 4.0]), T=20.0, T_num=20001)
    >>> round(m.overshoot, 2), round(m.peak_time, 3)  # zeta = 0.5, omega_n = 2
    (16.3, 1.814)
    """
    import control

    if not 0.0 < settling < 1.0:
        raise BondGraphError(f"settling band: expected a fraction between 0 and 1, found {settling}")
    low, high = rise
    if not 0.0 <= low < high <= 1.0:
        raise BondGraphError(f"rise limits: expected 0 <= low < high <= 1, found {rise}")
    sub = _channel(system, input, output)
    unstable = _unstable_poles(sub)
    if unstable:
        listed = ", ".join(f"{p:.6g}" for p in unstable)
        raise BondGraphError(
            f"step metrics need a stable channel with a steady state; found pole(s) {listed} "
            "with non-negative real part"
        )
    if T_num is None and (T is None or np.ndim(T) == 0):
        T_num = DEFAULT_STEP_POINTS
    try:
        info = control.step_info(
            sub, T=T, T_num=T_num, SettlingTimeThreshold=settling, RiseTimeLimits=(low, high)
        )
    except IndexError:
        raise BondGraphError(
            f"step metrics: the response does not reach {100 * high:g} % of its steady state "
            "within the time grid; give a longer T"
        ) from None
    return StepMetrics(
        settling_time=float(info["SettlingTime"]),
        peak_time=float(info["PeakTime"]),
        overshoot=float(info["Overshoot"]),
        rise_time=float(info["RiseTime"]),
        steady_state=float(info["SteadyStateValue"]),
        peak=float(info["Peak"]),
        undershoot=float(info["Undershoot"]),
        settling_band=float(settling),
        settling_min=float(info["SettlingMin"]),
        settling_max=float(info["SettlingMax"]),
    )


def _response(
    call: Callable[..., object], system: object, T: ArrayLike | float | None, input: Channel, output: Channel
) -> TimeResponse:
    sub = _channel(system, input, output)
    result: Any = call(sub, T=T)
    time, values = result
    return TimeResponse(np.ravel(np.asarray(time, dtype=float)), np.ravel(np.asarray(values, dtype=float)))


def step_response(
    system: System, T: ArrayLike | float | None = None, *, input: Channel = None, output: Channel = None
) -> TimeResponse:
    """The unit-step response ``(t, y)`` of one channel (``control.step_response``).

    Examples
    --------
    >>> import control
    >>> t, y = step_response(control.tf([1.0], [1.0, 1.0]), T=[0.0, 1.0])
    >>> round(float(y[-1]), 4)  # 1 - exp(-1)
    0.6321
    """
    import control

    return _response(control.step_response, system, T, input, output)


def impulse_response(
    system: System, T: ArrayLike | float | None = None, *, input: Channel = None, output: Channel = None
) -> TimeResponse:
    """The unit-impulse response ``(t, y)`` of one channel (``control.impulse_response``).

    Examples
    --------
    >>> import control
    >>> t, y = impulse_response(control.tf([1.0], [1.0, 1.0]), T=[0.0, 1.0])
    >>> round(float(y[-1]), 4)  # exp(-1)
    0.3679
    """
    import control

    return _response(control.impulse_response, system, T, input, output)


# -- frequency response, poles and zeros ------------------------------------------------------------


def frequency_response(
    system: System, omega: ArrayLike | None = None, *, input: Channel = None, output: Channel = None
) -> FrequencyResponse:
    """Magnitude and phase of one channel at the frequencies ``omega`` (rad/s).

    Computed by ``control.frequency_response``. ``omega`` is a number or a
    sequence of frequencies (any length; returned sorted), or None for
    python-control's automatic range. The phase is unwrapped along ``omega``.

    Examples
    --------
    >>> import control
    >>> fr = frequency_response(control.tf([1.0], [1.0, 1.0]), [1.0])
    >>> round(float(fr.magnitude_db[0]), 3), round(float(fr.phase_deg[0]), 1)
    (-3.01, -45.0)
    """
    import control

    sub = _channel(system, input, output)
    # an array, never a list: python-control reads a list of two numbers as a range
    grid = None if omega is None else np.atleast_1d(np.asarray(omega, dtype=float)).reshape(-1)
    response = control.frequency_response(sub, grid)
    magnitude = np.asarray(response.magnitude, dtype=float).reshape(-1)
    phase = np.unwrap(np.asarray(response.phase, dtype=float).reshape(-1))
    with np.errstate(divide="ignore"):
        decibels = 20.0 * np.log10(magnitude)
    return FrequencyResponse(
        omega=_frozen(response.omega, float),
        magnitude=_frozen(magnitude, float),
        phase_deg=_frozen(np.degrees(phase), float),
        magnitude_db=_frozen(decibels, float),
    )


def pole_zero(system: System, *, input: Channel = None, output: Channel = None) -> PoleZero:
    """The poles and zeros of one channel (``control.poles`` / ``control.zeros``).

    The poles are those of the realization (every eigenvalue of ``A`` for a
    state-space system), with nothing cancelled.

    Examples
    --------
    >>> import control
    >>> pz = pole_zero(control.tf([1.0, 3.0], [1.0, 3.0, 2.0]))
    >>> pz.poles.real.tolist(), pz.zeros.real.tolist()
    ([-2.0, -1.0], [-3.0])
    """
    import control

    sub = _channel(system, input, output)
    return PoleZero(poles=_sorted(control.poles(sub)), zeros=_sorted(control.zeros(sub)))


# -- stability ------------------------------------------------------------------------------------


def _state_matrix(system: object) -> tuple[np.ndarray, np.ndarray | None]:
    """The eigenvalues and, when there is one, the state matrix of ``system``."""
    import control

    if isinstance(system, (StateEquations, LinearSystem)):
        A = np.asarray(_linear(system).A, dtype=float)
    elif isinstance(system, control.StateSpace):
        A = np.asarray(system.A, dtype=float)
    elif isinstance(system, control.TransferFunction):
        return np.asarray(system.poles(), dtype=complex), None
    else:
        A = np.asarray(system, dtype=float)
        if A.ndim != 2 or A.shape[0] != A.shape[1]:
            raise ModelError(f"stability: expected a square state matrix, found shape {A.shape}")
    n = A.shape[0] if A.ndim == 2 else 0
    A = A.reshape(n, n)
    return (np.linalg.eigvals(A) if n else np.zeros(0, complex)), A


def _defective_on_axis(A: np.ndarray | None, values: np.ndarray, tol: float) -> bool:
    """True if an eigenvalue on the imaginary axis has fewer eigenvectors than its multiplicity."""
    if A is None:
        return False
    n = A.shape[0]
    scale = max(1.0, float(np.max(np.abs(values))))
    cluster = 1e-6 * scale
    seen: list[complex] = []
    for value in values:
        if abs(value.real) > tol or any(abs(value - other) <= cluster for other in seen):
            continue
        seen.append(complex(value))
        multiplicity = int(np.sum(np.abs(values - value) <= cluster))
        if multiplicity == 1:
            continue
        rank = np.linalg.matrix_rank(A - value * np.eye(n), tol=1e-8 * scale)
        if n - rank < multiplicity:
            return True
    return False


def _classify(values: np.ndarray, A: np.ndarray | None, tol: float) -> str:
    n = len(values)
    re, im = values.real, values.imag
    negative, positive = re < -tol, re > tol
    complex_pair = bool(np.any(np.abs(im) > tol))
    if n == 0:
        return "static"
    if n <= 2 and np.any(np.abs(values) <= tol):
        return "degenerate"
    if n == 1:
        return "stable node" if negative.all() else "unstable node"
    if n == 2:
        if complex_pair:
            return "stable focus" if negative.all() else "unstable focus" if positive.all() else "centre"
        if negative.all():
            return "stable node"
        return "unstable node" if positive.all() else "saddle"
    if positive.any():
        return "saddle" if negative.any() else "unstable"
    if not negative.all():
        return "unstable" if _defective_on_axis(A, values, tol) else "marginally stable"
    return "stable focus" if complex_pair else "stable node"


def stability(system: System | ArrayLike) -> Stability:
    """Classify the equilibrium of ``dx/dt = A x`` from the eigenvalues of ``A``.

    Parameters
    ----------
    system : StateEquations, LinearSystem, control system or square array
        A ``StateEquations`` is linearized at the zero operating point; a
        ``TransferFunction`` is judged by its poles.

    Returns
    -------
    Stability
        See :class:`Stability` for the classes. A real part counts as zero
        within ``1e-9 * max(1, max |lambda|)``.

    Examples
    --------
    >>> st = stability([[0.0, 1.0], [-20.0, -4.0]])
    >>> st.classification, st.stable, st.dominant
    ('stable focus', True, ((-2-4j), (-2+4j)))
    >>> stability([[-1818.18, -44.40], [4.663, -5.142]]).classification
    'stable node'
    """
    raw, A = _state_matrix(system)
    values = _sorted(raw)
    scale = max(1.0, float(np.max(np.abs(values)))) if values.size else 1.0
    tol = 1e-9 * scale
    classification = _classify(values, A, tol)
    stable = bool(np.all(values.real < -tol))
    dominant: tuple[complex, ...] = ()
    if values.size:
        top = float(np.max(values.real))
        dominant = tuple(complex(v) for v in values if v.real >= top - tol)
    frequencies = np.abs(values)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratios = -values.real / np.where(frequencies > 0, frequencies, 1.0)
    damping = np.where(frequencies > tol, ratios, np.nan)
    return Stability(
        eigenvalues=values,
        classification=classification,
        stable=stable,
        dominant=dominant,
        damping_ratios=_frozen(damping, float),
        natural_frequencies=_frozen(frequencies, float),
    )


# -- loops and controllers --------------------------------------------------------------------------


def gain(K: float) -> control.TransferFunction:
    """The proportional controller ``K`` as a transfer function.

    Examples
    --------
    >>> complex(gain(2.5)(1j))
    (2.5+0j)
    """
    import control

    return control.tf([float(K)], [1.0])


def pd(K: float, z: float) -> control.TransferFunction:
    """The PD controller ``K (s + z)`` as a transfer function.

    Examples
    --------
    >>> complex(pd(13.076, 12.0)(0.0))
    (156.912+0j)
    """
    import control

    return control.tf([float(K), float(K) * float(z)], [1.0])


def closed_loop(
    plant: System,
    controller: float | System = 1.0,
    *,
    sensor: float | System = 1.0,
    reference: float | System = 1.0,
    integrate_output: bool = False,
    input: Channel = None,
    output: Channel = None,
) -> control.TransferFunction:
    """The closed loop ``reference * feedback(controller * plant', sensor)``.

    ``plant' = plant / s`` when ``integrate_output`` (a position loop around a
    speed output: ``theta = integral of w``). With ``reference = sensor = K``
    this is the loop of a set point ``theta_i`` scaled by ``K``, compared with
    the measured output scaled by ``K``, through the controller and plant::

        T(s) = K G_c(s) P(s)/s / (1 + K G_c(s) P(s)/s)

    Parameters
    ----------
    plant : StateEquations, LinearSystem or python-control system
    controller, sensor, reference : float or python-control system
        Numbers are constant gains; see :func:`gain` and :func:`pd`.
    integrate_output : bool
        Append an integrator ``1/s`` to the plant.
    input, output : str or int, optional
        The plant channel; default: the only one.

    Returns
    -------
    control.TransferFunction

    Examples
    --------
    >>> import control
    >>> T = closed_loop(control.tf([1.0], [1.0, 1.0]), gain(3.0), integrate_output=True)
    >>> complex(T(1j)).real, complex(T(1j)).imag  # 3 / (s^2 + s + 3) at s = j
    (1.2..., -0.6...)
    """
    import control

    P = transfer_function(plant, input, output)
    if integrate_output:
        P = P * control.tf([1.0], [1.0, 0.0])
    forward = _as_tf(controller) * P
    loop = control.feedback(forward, _as_tf(sensor))
    return _as_tf(reference) * loop


def _dominant_damping(poles: np.ndarray) -> float:
    """The damping ratio of the complex pair with the largest real part (1.0 if none)."""
    poles = np.asarray(poles, dtype=complex).reshape(-1)
    scale = max(1.0, float(np.max(np.abs(poles)))) if poles.size else 1.0
    pairs = poles[np.abs(poles.imag) > 1e-9 * scale]
    if pairs.size == 0:
        return 1.0
    top = pairs[np.argmax(pairs.real)]
    return float(-top.real / abs(top))


def gain_for_damping(
    open_loop: System,
    zeta: float,
    *,
    input: Channel = None,
    output: Channel = None,
    k_max: float | None = None,
) -> float:
    """The gain ``K > 0`` at which the root locus of ``K * open_loop`` first meets the ``zeta`` line.

    With unity negative feedback, the closed-loop poles are the roots of
    ``1 + K G(s) = 0``. The gain returned is the smallest one at which the
    dominant closed-loop complex pair (the one with the largest real part)
    has damping ratio exactly ``zeta``. The poles come from
    ``control.root_locus_map``; the crossing is bracketed on its gains and
    refined with ``scipy.optimize.brentq``.

    Parameters
    ----------
    open_loop : StateEquations, LinearSystem or python-control system
    zeta : float
        The damping ratio, ``0 <= zeta < 1``.
    input, output : str or int, optional
        The channel; default: the only one.
    k_max : float, optional
        The largest gain to search; default: beyond python-control's own
        root-locus range.

    Raises
    ------
    BondGraphError
        If ``zeta`` is out of range, or the dominant pair never reaches it.

    Examples
    --------
    >>> import control
    >>> round(gain_for_damping(control.tf([1.0], [1.0, 2.0, 0.0]), 0.5), 6)  # s^2 + 2 s + K
    4.0
    """
    import control
    from scipy.optimize import brentq

    if not 0.0 <= zeta < 1.0:
        raise BondGraphError(f"damping ratio: expected 0 <= zeta < 1, found {zeta}")
    G = transfer_function(open_loop, input, output)

    def poles(gains: np.ndarray) -> np.ndarray:
        return np.atleast_2d(control.root_locus_map(G, gains=gains).loci)

    def excess(K: float) -> float:
        return _dominant_damping(poles(np.array([K]))[0]) - zeta

    gains = np.asarray(control.root_locus_map(G).gains, dtype=float)
    top = float(k_max) if k_max is not None else 1e3 * max(1.0, float(np.max(gains)))
    positive = gains[(gains > 0) & (gains <= top)]
    smallest = float(np.min(positive)) if positive.size else 1e-6 * top
    grid = np.unique(np.concatenate([positive, np.geomspace(smallest * 1e-3, top, 400)]))
    grid = grid[grid <= top]
    damping = np.array([_dominant_damping(row) for row in poles(grid)]) - zeta
    exact = np.nonzero(damping == 0.0)[0]
    changes = np.nonzero(np.sign(damping[1:]) * np.sign(damping[:-1]) < 0)[0]
    for k in changes:
        if exact.size and exact[0] <= k:
            break
        K = float(brentq(excess, grid[k], grid[k + 1], xtol=1e-14, rtol=1e-12))
        if abs(excess(K)) <= 1e-6:
            return K
        # a jump, where another pair becomes dominant: not a meeting with the line
    if exact.size:
        return float(grid[exact[0]])
    raise BondGraphError(
        f"the dominant closed-loop pair never reaches damping ratio {zeta} for 0 < K <= {top:.6g}; "
        f"its damping ranges from {np.min(damping) + zeta:.6g} to {np.max(damping) + zeta:.6g}"
    )
