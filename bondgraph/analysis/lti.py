# (A, G, K, T: the names control theory gives them.)
"""Linear time-invariant analysis of one channel, by python-control.

Transfer functions (``control.ss2tf``), step metrics (``control.step_info``),
time responses, frequency responses, poles and zeros. Every function takes
the system first (see :mod:`bondgraph.analysis.channels` for what a system
is and how a channel is chosen) and returns a new, immutable value.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from ..checks import check_array, check_flag, check_integer, check_real, check_times, describe, is_real
from ..errors import BondGraphError, ParameterError
from .channels import Channel, channel, frozen, ss2tf
from .stepinfo import StepMetrics, check_settling, minimal, read_step_metrics, rise_limits
from .timegrid import step_grid

if TYPE_CHECKING:
    import control
    from numpy.typing import ArrayLike

    from .channels import LTI, System

__all__ = [
    "DEFAULT_STEP_POINTS",
    "FrequencyResponse",
    "TimeResponse",
    "frequency_response",
    "impulse_response",
    "step_metrics",
    "transfer_function",
]


# -- results --------------------------------------------------------------------------------------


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
    settling = check_settling(settling)
    low, high = rise_limits(rise)
    T = step_times(timepts, "timepts")
    T_num = timepts_num
    if T_num is not None:
        T_num = check_integer(T_num, "timepts_num", f"an integer from 2 to {_MOST_POINTS:,}",
                              lambda n: 2 <= n <= _MOST_POINTS)
    sub = minimal(channel(system, input, output))
    unstable = _unstable_poles(sub)
    if unstable:
        listed = ", ".join(f"{p:.6g}" for p in unstable)
        raise BondGraphError(
            f"step metrics need a stable channel with a steady state; found pole(s) {listed} "
            "with non-negative real part"
        )
    if T is None:
        T = step_grid(sub, settling=settling)  # long enough to settle, fine enough to read the times
    if T_num is None and np.ndim(T) == 0:
        T_num = DEFAULT_STEP_POINTS
    return read_step_metrics(sub, T, T_num, settling, (low, high))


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
