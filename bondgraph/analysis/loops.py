# (G, K, P, T: the names control theory gives them.)
"""Closed loops and controllers: gain and PD controllers, feedback loops, root-locus gains.

Examples
--------
>>> import control
>>> T = closed_loop(control.tf([1.0], [1.0, 1.0]), gain_controller(3.0), integrate_output=True)
>>> round(float(T.dcgain()), 12)
1.0
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..checks import check_flag, check_real, is_real, refusal
from ..derive.equations import StateEquations
from ..errors import BondGraphError, ModelError, ParameterError
from ..linear import LinearSystem
from .lti import transfer_function

if TYPE_CHECKING:
    import control

    from .channels import Channel, System

__all__ = ["closed_loop", "gain_controller", "gain_for_damping", "pd_controller"]


def gain_controller(K: float) -> control.TransferFunction:
    """The proportional controller ``K`` as a transfer function.

    Examples
    --------
    >>> complex(gain_controller(2.5)(1j))
    (2.5+0j)
    """
    gain = check_real(K, "K", "a finite gain")
    import control

    return control.tf([gain], [1.0])


def pd_controller(K: float, z: float) -> control.TransferFunction:
    """The PD controller ``K (s + z)`` as a transfer function.

    Examples
    --------
    >>> complex(pd_controller(2.0, 3.0)(0.0)), complex(pd_controller(2.0, 3.0)(1j))  # 2 (s + 3) at s = 0 and s = j
    ((6+0j), (6+2j))
    """
    gain, zero = check_real(K, "K", "a finite gain"), check_real(z, "z", "a finite zero")
    import control

    return control.tf([gain, gain * zero], [1.0])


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
        Numbers are constant gains; see :func:`gain_controller` and :func:`pd_controller`.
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
    >>> T = closed_loop(control.tf([1.0], [1.0, 1.0]), gain_controller(3.0), integrate_output=True)
    >>> complex(T(1j)).real, complex(T(1j)).imag  # 3 / (s^2 + s + 3) at s = j
    (1.2..., -0.6...)
    """
    import control

    integrate = check_flag(integrate_output, "integrate_output")
    parts = [_as_tf(part, name) for part, name in ((controller, "controller"), (sensor, "sensor"),
                                                   (reference, "reference"))]
    P = transfer_function(plant, input, output)
    if integrate:
        P = P * control.tf([1.0], [1.0, 0.0])
    forward = parts[0] * P
    loop = control.feedback(forward, parts[1])
    return parts[2] * loop


def _as_tf(system: object, argument: str) -> control.TransferFunction:
    import control

    if isinstance(system, control.TransferFunction):
        return system
    if is_real(system):
        return control.tf([check_real(system, argument, "a finite gain or a system")], [1.0])
    if not isinstance(system, (control.StateSpace, StateEquations, LinearSystem)):
        raise refusal(argument, "a number (a constant gain), a python-control system, StateEquations or a "
                      "LinearSystem", system, error=ModelError, wrong=True)
    return transfer_function(system)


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
    ParameterError
        If ``zeta`` or ``k_max`` is out of range.
    BondGraphError
        If the dominant pair never reaches ``zeta``.

    Examples
    --------
    >>> import control
    >>> round(gain_for_damping(control.tf([1.0], [1.0, 2.0, 0.0]), 0.5), 6)  # s^2 + 2 s + K
    4.0
    """
    import control
    from scipy.optimize import brentq

    zeta = check_real(zeta, "zeta", "a damping ratio with 0 <= zeta < 1", lambda v: 0.0 <= v < 1.0)
    if k_max is not None:
        k_max = check_real(k_max, "k_max", "a positive, finite gain", lambda v: v > 0)
    G = transfer_function(open_loop, input, output)

    def poles(gains: np.ndarray) -> np.ndarray:
        try:
            with np.errstate(all="ignore"):
                return np.atleast_2d(control.root_locus_map(G, gains=gains).loci)
        except np.linalg.LinAlgError:
            raise ParameterError(
                f"k_max: the closed-loop poles overflow for gains up to {float(np.max(gains)):.6g}; "
                "expected a smaller k_max",
                ["k_max"],
            ) from None

    def excess(K: float) -> float:
        return _dominant_damping(poles(np.array([K]))[0]) - zeta

    gains = np.asarray(control.root_locus_map(G).gains, dtype=float)
    top = float(k_max) if k_max is not None else 1e3 * max(1.0, float(np.max(gains)))
    positive = gains[(gains > 0) & (gains <= top)]
    smallest = float(np.min(positive)) if positive.size else 1e-6 * top
    lowest = max(smallest * 1e-3, float(np.finfo(float).tiny))  # not 0, for the geometric grid
    grid = np.unique(np.concatenate([positive, np.geomspace(lowest, max(top, lowest), 400)]))
    grid = grid[grid <= top]
    if grid.size < 2:
        raise ParameterError(f"k_max: expected a gain large enough to search, above {lowest:.3g}, found {top:.3g}",
                             ["k_max"])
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
