# (A, B, C, D: the names control theory gives them.)
"""A time grid for the step metrics of a stable loop, long enough for its slowest pole, fine enough to read them.

``control.step_info`` reads the settling time, peak time and overshoot off
the grid it is given: too short a grid cuts the response before it
settles, too coarse a grid rounds the times. :func:`step_grid` chooses a
grid from the loop itself.

Examples
--------
>>> import control
>>> loop = control.tf([1.0], [1.0, 1.0])  # 1 - exp(-t): 2 % band reached at ln 50 = 3.91 s
>>> grid = step_grid(loop)
>>> float(grid[-1]), len(grid)
(5.9, 4001)
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..errors import BondGraphError
from ..numeric.exact import modes
from .channels import channel, pole_zero
from .stepinfo import check_settling, minimal, read_step_metrics

__all__ = ["step_grid"]

# A first look at the modal step response, then the grid actually used:
# 1.5 times the settling (or later peak) time found, rounded up to two figures.
_POINTS = 4001
_LOOK_POINTS = 20000  # at least, over the first look
_LOOK_LIMIT = 400_000  # at most
_PER_CYCLE = 40  # first-look points per period of the fastest visible oscillation
_FADE = 1e-5  # the first look ends when every transient term is below this, relative to the final value


def _ceil2(x: float) -> float:
    """``x`` rounded up to two significant figures."""
    exponent = math.floor(math.log10(x)) - 1
    unit = 10.0**exponent
    return round(math.ceil(x / unit - 1e-9) * unit, -exponent)


def _modes(loop: Any) -> tuple[np.ndarray, np.ndarray, float] | None:
    """``(lambda, c, y_final)`` with the unit-step response ``y(t) = y_final + Re sum c_i exp(lambda_i t)``.

    None when the state matrix has no well-conditioned basis of eigenvectors (repeated poles).
    """
    import control

    system = control.ss(loop)
    A, B, C, D = (np.atleast_2d(np.asarray(M, dtype=float)) for M in (system.A, system.B, system.C, system.D))
    if A.size == 0:
        return np.zeros(0, complex), np.zeros(0, complex), float(D[0, 0])
    found = modes(A, B[:, 0], np.zeros(A.shape[0]), conditioning=1e10)
    if found is None:
        return None
    return found.values, (C[0] @ found.vectors) * found.weights, float(D[0, 0] + C[0] @ found.steady)


def _first_look(loop: Any, settling: float, slowest: float) -> float:
    """The later of the settling time and (if it overshoots) the peak time, from the modes of ``loop``."""
    found = _modes(loop)
    if found is None:  # repeated poles: python-control's response over 25 slowest time constants
        first = np.linspace(0.0, 25.0 / slowest, _POINTS)
        look = read_step_metrics(minimal(loop), first, None, settling, (0.1, 0.9))
        end = look.settling_time if look.settling_time is not None else look.window
        return max(end, look.peak_time) if look.peak_time is not None else end
    lam, c, final = found
    scale = abs(final) if final != 0.0 else float(np.max(np.abs(c), initial=1.0))
    visible = np.abs(c) > _FADE * scale
    if not np.any(visible):
        return 0.0
    lam, c = lam[visible], c[visible]
    end = float(np.max(np.log(np.abs(c) / (_FADE * scale)) / -lam.real))
    fastest = float(np.max(np.abs(lam.imag)))
    step = end / _LOOK_POINTS
    if fastest > 0.0:
        step = min(step, 2.0 * np.pi / (_PER_CYCLE * fastest))
    t = np.linspace(0.0, end, int(min(_LOOK_LIMIT, math.ceil(end / step))) + 1)
    y = final + np.real(np.exp(np.outer(t, lam)) @ c)
    outside = np.nonzero(np.abs(y - final) >= settling * scale)[0]
    settled = float(t[min(outside[-1] + 1, len(t) - 1)]) if outside.size else 0.0
    peak = int(np.argmax(y if final >= 0 else -y))
    overshoots = abs(y[peak]) > abs(final)
    return max(settled, float(t[peak])) if overshoots else settled


def step_grid(loop: Any, *, settling: float = 0.02) -> np.ndarray:
    """A time grid on which to read the step metrics of a stable one-input one-output loop.

    A first look at the step response, evaluated from the loop's modes
    (``y(t) = y_final + sum c_i exp(lambda_i t)``, finely enough to follow
    its fastest oscillation, until the slowest mode has faded), finds the
    settling time and, if the response overshoots and peaks later, the peak
    time. The grid is 0 to 1.5 times the later of the two, rounded up to
    two significant figures, at 4001 points. Metrics read off this grid
    (``step_metrics(loop, timepts=step_grid(loop))``) are accurate to 1/4000 of
    its length, about 4e-4 of the settling time.

    Parameters
    ----------
    loop : python-control system, StateEquations or LinearSystem
        One input, one output, stable.
    settling : float
        The settling band, relative to the final value (0.02: 2 %).

    Returns
    -------
    numpy.ndarray

    Raises
    ------
    BondGraphError
        If the loop has a pole with a non-negative real part.

    Examples
    --------
    >>> import control
    >>> from bondgraph import step_metrics
    >>> loop = control.tf([4.0], [1.0, 2.0, 4.0])  # zeta 0.5, omega_n 2: Ts about 4 s
    >>> grid = step_grid(loop)
    >>> float(grid[-1]), len(grid)
    (6.1, 4001)
    >>> round(step_metrics(loop, timepts=grid).peak_time, 2)  # pi / sqrt(3)
    1.81
    """
    settling = check_settling(settling)
    loop = channel(loop, None, None)  # one input, one output: a python-control system
    poles = np.asarray(pole_zero(loop).poles, dtype=complex)
    if poles.size and float(np.max(poles.real)) >= 0.0:
        worst = complex(max(poles, key=lambda p: (p.real, p.imag)))
        sign = "-" if worst.imag < 0 else "+"
        raise BondGraphError(
            f"step grid: expected a stable loop, found a pole at {worst.real:.7g} {sign} {abs(worst.imag):.7g}i"
        )
    slowest = float(np.min(np.abs(poles.real))) if poles.size else 1.0
    horizon = _first_look(loop, settling, slowest)
    if not math.isfinite(horizon) or horizon <= 0.0:
        horizon = 1.0 / slowest
    return np.linspace(0.0, _ceil2(1.5 * horizon), _POINTS)
