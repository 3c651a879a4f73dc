# (T: the name control theory gives it.)
"""The step metrics of a stable channel read off one time grid (``control.step_info``).

:func:`~bondgraph.analysis.step_metrics` checks its arguments and chooses
the grid (:func:`~bondgraph.analysis.step_grid`); the time grid's own first
look, for a loop with repeated poles, reads its metrics here too.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ..checks import check_real, refusal
from ..errors import BondGraphError, ParameterError
from .channels import ss2tf

if TYPE_CHECKING:
    from .channels import LTI

__all__ = ["StepMetrics", "check_settling", "minimal", "read_step_metrics", "rise_limits"]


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


_MINREAL_ORDER = 30  # above this the transfer-function form loses accuracy: keep the state space


def minimal(sub: LTI) -> LTI:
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


def check_settling(settling: object) -> float:
    """The settling band, a fraction between 0 and 1 (0.02: the 2 % band)."""
    expected = "a settling band between 0 and 1 (0.02: the 2 % band)"
    return check_real(settling, "settling", expected, lambda v: 0 < v < 1)


def rise_limits(rise: object) -> tuple[float, float]:
    expected = "rise limits (low, high), fractions with 0 <= low < high <= 1"
    if isinstance(rise, (str, bytes)) or not isinstance(rise, (tuple, list, np.ndarray)) or len(rise) != 2:
        raise refusal("rise", expected, rise, wrong=not isinstance(rise, (tuple, list, np.ndarray)))
    low, high = (check_real(v, "rise", expected) for v in rise)
    if not 0.0 <= low < high <= 1.0:
        raise ParameterError(f"rise: expected {expected}, found ({low:g}, {high:g})", ["rise"])
    return low, high


def read_step_metrics(
    sub: LTI, T: np.ndarray | float, T_num: int | None, settling: float, rise: tuple[float, float]
) -> StepMetrics:
    """The metrics of the unit-step response of ``sub`` on the grid ``T`` (or ``T_num`` points to ``T``).

    ``sub`` is one stable channel, and ``settling`` and ``rise`` have been checked
    (:func:`check_settling`, :func:`rise_limits`).
    """
    import control

    low, high = rise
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
