# (A, G, K, T: the names control theory gives them.)
"""Linear time-invariant analysis of one channel, by python-control.

Transfer functions (``control.ss2tf``), step metrics (``control.step_info``),
time responses, frequency responses, poles and zeros. Every function takes
the system first (see :mod:`bondgraph.analysis.channels` for what a system
is and how a channel is chosen) and returns a new, immutable value.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from ..checks import check_array, check_flag, check_integer, check_real, check_times, describe, is_real, refusal
from ..errors import BondGraphError, ParameterError
from .channels import Channel, channel, frozen, sort_complex, ss2tf

if TYPE_CHECKING:
    import control
    from numpy.typing import ArrayLike

    from .channels import LTI, System

__all__ = [
    "DEFAULT_STEP_POINTS",
    "FrequencyResponse",
    "PoleZero",
    "StepMetrics",
    "TimeResponse",
    "frequency_response",
    "impulse_response",
    "pole_zero",
    "step_metrics",
    "transfer_function",
]


# -- results --------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class StepMetrics:
    """Characteristics of a unit-step response (from ``control.step_info``).

    A characteristic the response does not have is ``None``, and ``reasons``
    says why (a monotone response has no peak; an overshoot relative to a
    steady state of 0 is not defined); never NaN or infinity.

    Attributes
    ----------
    settling_time : float or None
        The time after which the response stays within ``settling_band`` of
        the steady-state value (band relative to the steady-state value).
    peak_time : float or None
        The time of the first (absolute) peak; None for a monotone response.
    overshoot : float or None
        Percent overshoot of the peak above the steady-state value (0 for a
        monotone response).
    rise_time : float or None
        The time from the lower to the upper rise limit (10 % to 90 % of the
        steady-state value by default).
    steady_state : float
        The final value (the DC gain).
    peak : float or None
        The absolute peak value.
    undershoot : float or None
        Percent undershoot (a response that first goes the wrong way).
    settling_band : float
        The relative band used for ``settling_time``: 0.02 is the 2 % band.
    settling_min, settling_max : float or None
        The extreme values after the rise time.
    reasons : mapping of str to str
        For each characteristic that is None, why.
    window : float
        The end of the time grid the metrics were read from.
    """

    settling_time: float | None
    peak_time: float | None
    overshoot: float | None
    rise_time: float | None
    steady_state: float
    peak: float | None
    undershoot: float | None
    settling_band: float
    settling_min: float | None = None
    settling_max: float | None = None
    reasons: Mapping[str, str] = field(default_factory=dict)
    window: float = math.nan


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
    >>> from bondgraph.linear import LinearSystem
    >>> lin = LinearSystem(np.array([[-4.0, -10.0], [2.0, 0.0]]), np.array([[1.0], [0.0]]),
    ...                    np.array([[2.0, 0.0]]), np.zeros((1, 1)), ("L.p", "C.q"), ("u",), ("L.f",))
    >>> G = transfer_function(lin, "u", "L.f")
    >>> complex(G(1j))  # 2 s / (s^2 + 4 s + 20) at s = j
    (0.02122...+0.10079...j)
    """
    import control

    reduce = check_flag(minimal, "minimal")
    sub = channel(system, input, output)
    tf = sub if isinstance(sub, control.TransferFunction) else ss2tf(sub)
    return tf.minreal() if reduce else tf


# -- time responses and step metrics --------------------------------------------------------------


def _unstable_poles(sub: LTI) -> list[complex]:
    import control

    tf = sub if isinstance(sub, control.TransferFunction) else ss2tf(sub)
    poles = np.asarray(tf.minreal().poles(), dtype=complex)
    scale = max(1.0, float(np.max(np.abs(poles)))) if poles.size else 1.0
    return [complex(p) for p in poles if p.real >= -1e-9 * scale]


_MINREAL_ORDER = 30  # above this the transfer-function form loses accuracy: keep the state space


def _minimal(sub: LTI) -> LTI:
    """The channel without the modes it cannot see or excite (an auxiliary angle, a spare position).

    ``TransferFunction.minreal`` cancels them (the state-space one needs slycot);
    a channel of more than 30 states is kept as it is.
    """
    import control

    if isinstance(sub, control.StateSpace) and sub.nstates > _MINREAL_ORDER:
        return sub
    tf = sub if isinstance(sub, control.TransferFunction) else ss2tf(sub)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return tf.minreal()


DEFAULT_STEP_POINTS = 20001
"""Points of the time grid of :func:`step_metrics` when only the end time (or nothing) is given."""

_MOST_POINTS = 10_000_000  # a grid of timepts_num points is held in memory several times over


def step_metrics(
    system: System,
    *,
    input: Channel = None,
    output: Channel = None,
    settling: float = 0.02,
    timepts: ArrayLike | float | None = None,
    timepts_num: int | None = None,
    rise: tuple[float, float] = (0.1, 0.9),
) -> StepMetrics:
    """Settling time, peak time, overshoot, rise time of the unit-step response.

    Computed by ``control.step_info(sys, timepts, SettlingTimeThreshold=settling,
    RiseTimeLimits=rise)`` on the minimal realization of the channel
    (``control.minreal``): modes the channel cannot excite or see, such as an
    auxiliary position that only integrates a velocity, are removed first.

    Parameters
    ----------
    system : StateEquations, LinearSystem or python-control system
    input, output : str or int, optional
        Default: the only one.
    settling : float
        The settling band, relative to the steady-state value: 0.02 (the 2 %
        band, the default) or e.g. 0.05 for the 5 % band.
    timepts : array_like or float, optional
        The time grid (equally spaced, from 0) or the final time. The metrics
        are read off this grid, so a fine grid gives accurate times; default:
        :func:`step_grid` of the channel, long enough for its slowest pole to
        settle.
    timepts_num : int, optional
        The number of time points (2 to 10 million) when ``timepts`` is not an
        array (default :data:`DEFAULT_STEP_POINTS`).
    rise : (float, float)
        The rise-time limits, as fractions of the steady-state value.

    Returns
    -------
    StepMetrics

    Raises
    ------
    BondGraphError
        If the channel has a pole with a non-negative real part (no steady
        state).
    ParameterError
        If the band, the limits, ``timepts`` or ``timepts_num`` are out of range.

    Examples
    --------
    >>> import control
    >>> m = step_metrics(control.tf([4.0], [1.0, 2.0, 4.0]), timepts=20.0, timepts_num=20001)
    >>> round(m.overshoot, 2), round(m.peak_time, 3)  # zeta = 0.5, omega_n = 2
    (16.3, 1.814)
    """
    import control

    settling = check_settling(settling)
    low, high = _rise_limits(rise)
    T = step_times(timepts, "timepts")
    T_num = timepts_num
    if T_num is not None:
        T_num = check_integer(T_num, "timepts_num", f"an integer from 2 to {_MOST_POINTS:,}",
                              lambda n: 2 <= n <= _MOST_POINTS)
    sub = _minimal(channel(system, input, output))
    unstable = _unstable_poles(sub)
    if unstable:
        listed = ", ".join(f"{p:.6g}" for p in unstable)
        raise BondGraphError(
            f"step metrics need a stable channel with a steady state; found pole(s) {listed} "
            "with non-negative real part"
        )
    if T is None:
        from .timegrid import step_grid

        T = step_grid(sub, settling=settling)  # long enough to settle, fine enough to read the times
    if T_num is None and np.ndim(T) == 0:
        T_num = DEFAULT_STEP_POINTS
    try:
        with np.errstate(divide="ignore", invalid="ignore"):  # a steady state of 0: reported below
            info = control.step_info(
                sub, timepts=T, timepts_num=T_num, SettlingTimeThreshold=settling, RiseTimeLimits=(low, high)
            )
    except IndexError:
        raise BondGraphError(
            f"step metrics: the response does not reach {100 * high:g} % of its steady state "
            "within the time grid; give a longer timepts"
        ) from None
    window = float(np.max(T)) if np.ndim(T) else float(T)
    return _metrics(info, settling, window)


def check_settling(settling: object) -> float:
    """The settling band, a fraction between 0 and 1 (0.02: the 2 % band)."""
    expected = "a settling band between 0 and 1 (0.02: the 2 % band)"
    return check_real(settling, "settling", expected, lambda v: 0 < v < 1)


def _rise_limits(rise: object) -> tuple[float, float]:
    expected = "rise limits (low, high), fractions with 0 <= low < high <= 1"
    if isinstance(rise, (str, bytes)) or not isinstance(rise, (tuple, list, np.ndarray)) or len(rise) != 2:
        raise refusal("rise", expected, rise, wrong=not isinstance(rise, (tuple, list, np.ndarray)))
    low, high = (check_real(v, "rise", expected) for v in rise)
    if not 0.0 <= low < high <= 1.0:
        raise ParameterError(f"rise: expected {expected}, found ({low:g}, {high:g})", ["rise"])
    return low, high


def step_times(T: object, argument: str = "timepts") -> float | np.ndarray | None:
    """``timepts`` of a step response: None, a positive end time, or equally spaced increasing times from 0."""
    if T is None:
        return None
    if is_real(T) or (isinstance(T, np.ndarray) and T.ndim == 0):
        return check_real(T, argument, "a positive, finite end time or equally spaced times from 0", lambda v: v > 0)
    expected = "a positive, finite end time or at least 2 equally spaced, increasing times from 0"
    times = check_times(T, argument, expected=expected)
    steps = np.diff(times)
    if times[0] != 0.0 or not np.allclose(steps, steps.mean(), rtol=1e-9, atol=0.0):
        shown = np.array2string(times[:5], separator=", ") + (" ..." if times.size > 5 else "")
        raise ParameterError(f"{argument}: expected {expected}, found {shown}", [argument])
    return times


def _metrics(info: Mapping[str, float], settling: float, window: float) -> StepMetrics:
    """The metrics of ``control.step_info``, with None and a reason where a value does not exist."""
    reasons: dict[str, str] = {}

    def value(key: str, field_name: str, why: str) -> float | None:
        number = float(info[key])
        if math.isfinite(number):
            return number
        reasons[field_name] = why
        return None

    final = float(info["SteadyStateValue"])
    relative = "undefined: the steady state is 0, and the value is relative to it"
    unsettled = f"not settled within the window (0 to {window:.4g} s)"
    if final == 0.0:
        for key, name in (("Overshoot", "overshoot"), ("SettlingTime", "settling_time"), ("RiseTime", "rise_time"),
                          ("Undershoot", "undershoot")):
            info = {**info, key: math.nan}
            reasons[name] = relative
    overshoot = value("Overshoot", "overshoot", relative)
    settling_time = value("SettlingTime", "settling_time", unsettled if final else relative)
    if settling_time is not None and settling_time >= window * (1 - 1e-12):
        settling_time = None
        reasons["settling_time"] = unsettled
    peak_time = value("PeakTime", "peak_time", relative)
    if overshoot == 0.0:
        peak_time = None
        reasons["peak_time"] = "no peak: the response rises monotonically to its steady state"
    return StepMetrics(
        settling_time=settling_time,
        peak_time=peak_time,
        overshoot=overshoot,
        rise_time=value("RiseTime", "rise_time", relative),
        steady_state=final,
        peak=value("Peak", "peak", relative),
        undershoot=value("Undershoot", "undershoot", relative),
        settling_band=float(settling),
        settling_min=value("SettlingMin", "settling_min", relative),
        settling_max=value("SettlingMax", "settling_max", relative),
        reasons=reasons,
        window=window,
    )


def impulse_response(
    system: System, timepts: ArrayLike | float | None = None, *, input: Channel = None, output: Channel = None
) -> TimeResponse:
    """The unit-impulse response ``(t, y)`` of one channel (``control.impulse_response``).

    ``timepts`` is the end time or equally spaced times from 0, as for
    :func:`step_metrics`; None: python-control's own choice.

    Examples
    --------
    >>> import control
    >>> t, y = impulse_response(control.tf([1.0], [1.0, 1.0]), timepts=[0.0, 1.0])
    >>> round(float(y[-1]), 4)  # exp(-1)
    0.3679
    """
    import control

    grid = step_times(timepts, "timepts")
    sub = channel(system, input, output)
    time, values = control.impulse_response(sub, timepts=grid)
    return TimeResponse(np.ravel(np.asarray(time, dtype=float)), np.ravel(np.asarray(values, dtype=float)))



# -- frequency response, poles and zeros ------------------------------------------------------------


def frequency_response(
    system: System, omega: ArrayLike | None = None, *, input: Channel = None, output: Channel = None
) -> FrequencyResponse:
    """Magnitude and phase of one channel at the frequencies ``omega`` (rad/s).

    Computed by ``control.frequency_response``. ``omega`` is a number or a
    sequence of frequencies of 0 or more (any length; returned sorted), or
    None for python-control's automatic range. The phase is unwrapped along
    ``omega``.

    Examples
    --------
    >>> import control
    >>> fr = frequency_response(control.tf([1.0], [1.0, 1.0]), [1.0])
    >>> round(float(fr.magnitude_db[0]), 3), round(float(fr.phase_deg[0]), 1)
    (-3.01, -45.0)
    """
    import control

    grid = None
    if omega is not None:  # an array, never a list: python-control reads a list of two numbers as a range
        expected = "frequencies: finite numbers of 0 or more, in rad/s"
        if isinstance(omega, np.ndarray) and omega.ndim > 1:
            raise ParameterError(f"omega: expected {expected} in one row, found {describe(omega)}", ["omega"])
        grid = check_array(omega, "omega", expected=expected)
        if grid.size == 0 or np.any(grid < 0):
            raise ParameterError(f"omega: expected {expected}, found {grid[:5].tolist()}", ["omega"])
    sub = channel(system, input, output)
    response = control.frequency_response(sub, grid)
    magnitude = np.asarray(response.magnitude, dtype=float).reshape(-1)
    phase = np.unwrap(np.asarray(response.phase, dtype=float).reshape(-1))
    with np.errstate(divide="ignore"):
        decibels = 20.0 * np.log10(magnitude)
    return FrequencyResponse(
        omega=frozen(response.omega, float),
        magnitude=frozen(magnitude, float),
        phase_deg=frozen(np.degrees(phase), float),
        magnitude_db=frozen(decibels, float),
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

    sub = channel(system, input, output)
    return PoleZero(poles=sort_complex(control.poles(sub)), zeros=sort_complex(control.zeros(sub)))
