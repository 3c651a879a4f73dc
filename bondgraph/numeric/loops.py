"""The unknowns of nonlinear algebraic loops: one damped Newton, with one table of its constants.

The numeric model solves its loops with :class:`LoopSolver`; the C and
Python exports write the same iteration into the generated code with the
numbers of :data:`NEWTON`, so a change of a constant changes all three.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, fields

import numpy as np

from ..errors import AlgebraicLoopError

__all__ = ["NEWTON", "LoopSolver", "NewtonConstants"]


@dataclass(frozen=True)
class NewtonConstants:
    """The constants of the damped Newton iteration for the unknowns ``z`` of ``g(z) = 0``.

    Each iteration solves ``g_z dz = -g`` and cuts the step back by
    ``backtrack`` until the residual norm falls below
    ``(1 - decrease * scale)`` times the last one (``floor`` for a last one
    of zero), at most ``cuts`` times. One unknown that Newton cannot find is
    bracketed: an interval of half-width ``bracket_width`` around the start
    is widened by ``bracket_growth`` (at most ``bracket_widenings`` times,
    and to at most ``bracket_widest``) until the residual changes sign.

    Examples
    --------
    >>> NEWTON.max_iterations, NEWTON.backtrack
    (50, 0.5)
    """

    max_iterations: int = 50
    """Newton iterations before the solve is declared failed."""
    cuts: int = 30
    """Cuts of one step before it is declared failed."""
    backtrack: float = 0.5
    """The factor that cuts a step back."""
    decrease: float = 1e-4
    """The sufficient decrease of the residual norm, per unit of step (Armijo's condition)."""
    floor: float = 1e-300
    """The residual norm a step is compared against when the last one is zero."""
    residual: float = 1e-12
    """A residual norm this small is a solution when no step decreases it further."""
    step: float = 1e-12
    """A step this small relative to ``1 + |z|`` ends the iteration: converged."""
    imaginary: float = 1e-12
    """A residual whose imaginary part is larger than this, relative to ``max(1, |real part|)``, is not real."""
    bracket_width: float = 1.0
    """The half-width of the first bracket around the start, for one unknown."""
    bracket_growth: float = 2.0
    """The factor that widens the bracket."""
    bracket_widenings: int = 200
    """Widenings of the bracket before the search gives up."""
    bracket_widest: float = 1e150
    """The widest half-width of the bracket."""
    bisections: int = 2000
    """Bisections of a bracket in the exported code (the numeric model uses Brent's method)."""

    def literals(self) -> dict[str, str]:
        """The constants as number literals that C and Python both read, keyed ``NEWTON_<NAME>`` for templates.

        >>> NEWTON.literals()["NEWTON_FLOOR"]
        '1e-300'
        """
        return {f"NEWTON_{f.name.upper()}": repr(getattr(self, f.name)) for f in fields(self)}


#: The one table of constants: the numeric model's loop solver and the exported C and Python code read it.
NEWTON = NewtonConstants()


class LoopSolver:
    """Newton iteration for the unknowns of nonlinear algebraic loops.

    It keeps no state between calls: every solve starts from the same guess
    (zero, or the ``guess`` given), so results depend only on the arguments.
    """

    def __init__(
        self,
        residual: Callable[..., np.ndarray],
        jacobian: Callable[..., np.ndarray],
        m: int,
        names: Sequence[str],
    ) -> None:
        self.residual, self.jacobian, self.m = residual, jacobian, m
        self.names = tuple(names)

    def inputs(self, inputs: np.ndarray | None) -> np.ndarray:
        if inputs is None or self.m == 0:
            return np.zeros(self.m)
        return np.asarray(inputs, float).reshape(-1)[: self.m]

    def solve(
        self, time: float, state: np.ndarray, inputs: np.ndarray, guess: np.ndarray | None = None
    ) -> np.ndarray:
        """The unknowns at ``(time, state, inputs)``: damped Newton, then bracketing for one unknown."""
        z = np.zeros(len(self.names)) if guess is None else np.array(guess, dtype=float)
        found, residual = self._newton(time, state, inputs, z)
        if found is not None:
            return found
        if len(self.names) == 1:
            bracketed = self._bracketed(time, state, inputs, float(z[0]))
            if bracketed is not None:
                return bracketed
        raise AlgebraicLoopError(
            f"the nonlinear equations for {', '.join(self.names)} have no solution found at "
            f"t = {time:.6g} (state {np.asarray(state).reshape(-1).tolist()}): damped Newton "
            f"stopped with residual {residual:.3g}"
            + ("; no sign change was found to bracket a root" if len(self.names) == 1 else ""),
            list(self.names),
        )

    def _residual(self, time: float, state: np.ndarray, inputs: np.ndarray, z: np.ndarray) -> np.ndarray:
        with np.errstate(all="ignore"):
            return np.asarray(self.residual(time, state, np.concatenate([inputs, z])), dtype=complex)

    def _newton(
        self, time: float, state: np.ndarray, inputs: np.ndarray, z: np.ndarray
    ) -> tuple[np.ndarray | None, float]:
        """Newton steps cut back until the residual is finite, real and smaller."""
        r = self._residual(time, state, inputs, z)
        norm = _norm(r)
        for _ in range(NEWTON.max_iterations):
            if not math.isfinite(norm):
                return None, norm
            with np.errstate(all="ignore"):
                slope = self.jacobian(time, state, np.concatenate([inputs, z]))
            if not np.all(np.isfinite(slope)):
                return None, norm
            step = np.linalg.lstsq(slope, -r.real, rcond=None)[0]
            scale = 1.0
            for _ in range(NEWTON.cuts):
                trial = z + scale * step
                r_trial = self._residual(time, state, inputs, trial)
                norm_trial = _norm(r_trial)
                if math.isfinite(norm_trial) and norm_trial < max(norm, NEWTON.floor) * (1.0 - NEWTON.decrease * scale):
                    break
                scale *= NEWTON.backtrack
            else:
                return (z, norm) if norm <= NEWTON.residual else (None, norm)
            z, r, norm = trial, r_trial, norm_trial
            if np.linalg.norm(scale * step) <= NEWTON.step * (1.0 + np.linalg.norm(z)) or norm == 0.0:
                return z, norm
        return None, norm

    def _bracketed(self, time: float, state: np.ndarray, inputs: np.ndarray, start: float) -> np.ndarray | None:
        """A root of a single unknown between two points where the residual changes sign."""
        from scipy.optimize import brentq

        def g(value: float) -> float:
            r = self._residual(time, state, inputs, np.array([value]))[0]
            return float(r.real) if abs(r.imag) <= NEWTON.imaginary * max(1.0, abs(r.real)) else math.nan

        width = NEWTON.bracket_width
        for _ in range(NEWTON.bracket_widenings):
            low, high = start - width, start + width
            g_low, g_high = g(low), g(high)
            if math.isfinite(g_low) and math.isfinite(g_high) and g_low * g_high <= 0.0:
                return np.array([brentq(g, low, high, xtol=1e-14, rtol=1e-15, maxiter=500)])
            width *= NEWTON.bracket_growth
            if width > NEWTON.bracket_widest:
                break
        return None


def _norm(r: np.ndarray) -> float:
    """The residual's size; infinite when any entry is not finite or not real."""
    if not np.all(np.isfinite(r)) or np.any(np.abs(r.imag) > NEWTON.imaginary * np.maximum(1.0, np.abs(r.real))):
        return math.inf
    return float(np.linalg.norm(r.real))


