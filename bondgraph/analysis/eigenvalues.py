# (A: the name control theory gives the state matrix.)
"""The stability of an equilibrium, from the eigenvalues of the state matrix.

Examples
--------
>>> report = stability([[0.0, 1.0], [-20.0, -4.0]])
>>> report.classification, report.stable
('stable focus', True)
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..checks import check_matrix, describe, is_real, refusal
from ..derive.equations import StateEquations
from ..errors import ModelError
from ..linear import LinearSystem
from .channels import frozen, linear, sort_complex

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from .channels import System

__all__ = ["Stability", "stability"]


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


def _state_matrix(system: object) -> tuple[np.ndarray, np.ndarray | None]:
    """The eigenvalues and, when there is one, the state matrix of ``system``."""
    import control

    if isinstance(system, (StateEquations, LinearSystem)):
        A = np.asarray(linear(system).A, dtype=float)
    elif isinstance(system, control.StateSpace):
        A = np.asarray(system.A, dtype=float)
    elif isinstance(system, control.TransferFunction):
        return np.asarray(system.poles(), dtype=complex), None
    else:
        expected = "StateEquations, a LinearSystem, a python-control system or a square state matrix"
        if system is None or isinstance(system, (str, bytes, Mapping)):
            raise refusal("stability: system", expected, system, error=ModelError, argument="system", wrong=True)
        try:
            shape = np.shape(system)  # type: ignore[call-overload]
        except (TypeError, ValueError):
            raise refusal("stability: system", expected, system, error=ModelError, argument="system",
                          wrong=True) from None
        if not shape and not is_real(system):
            raise refusal("stability: system", expected, system, error=ModelError, argument="system", wrong=True)
        if len(shape) != 2 or shape[0] != shape[1]:
            raise ModelError(f"stability: expected a square state matrix, found shape {shape} ({describe(system)})")
        A = check_matrix(system, "stability: the state matrix", (shape[0], shape[0]))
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
    >>> stability([[-3.0, 1.0], [0.0, -1.0]]).classification  # eigenvalues -3 and -1
    'stable node'
    """
    raw, A = _state_matrix(system)
    values = sort_complex(raw)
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
        damping_ratios=frozen(damping, float),
        natural_frequencies=frozen(frequencies, float),
    )
