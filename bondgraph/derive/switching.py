"""The nonsmooth laws of the state equations: where a law's value or slope jumps.

A law such as ``e = mu*N*sign(f)`` (dry friction) jumps where its flow
changes sign; ``abs``, ``min`` and ``max`` of a variable have a kink there.
The slope the derivatives take for them is 0 or one-sided
(:mod:`bondgraph.derive.derivatives`), exact away from the switching point
only: a model with such a law is not linear, whatever its Jacobian says. The
derivation therefore lists every such point of the equations, with the
element and law it came from, so that no stage takes the model as linear and
:func:`~bondgraph.linearize` can say which law it meets at its switching
point.
"""

from __future__ import annotations

from collections.abc import Collection, Iterable, Mapping
from dataclasses import dataclass

import sympy

from ..functions import NonsmoothPoint, nonsmooth_points
from .domains import LawOrigin

__all__ = ["Switching", "switchings"]


@dataclass(frozen=True)
class Switching:
    """One nonsmooth point of the state equations, with the law it came from.

    Attributes
    ----------
    point : NonsmoothPoint
        The call (or condition), its switching function and whether it jumps
        (:func:`bondgraph.functions.nonsmooth_points`).
    origin : LawOrigin or None
        The element and law it came from, when known.

    Examples
    --------
    >>> v = sympy.Symbol("M.p", real=True)
    >>> switch, = switchings([sympy.sign(v)], {v}, {sympy.sign(v): LawOrigin("Rf", "F*sign(f)")})
    >>> switch.element, switch.function, switch.switching, switch.jumps
    ('Rf', 'sign', M.p, True)
    >>> print(switch.describe())
    the law 'F*sign(f)' of element 'Rf' has sign(M.p), which jumps where M.p = 0
    """

    point: NonsmoothPoint
    origin: LawOrigin | None

    @property
    def element(self) -> str | None:
        """The element whose law it is, when known."""
        return None if self.origin is None else self.origin.element

    @property
    def function(self) -> str:
        """The function's name (``"sign"``), or :data:`~bondgraph.functions.PIECEWISE`."""
        return self.point.function

    @property
    def switching(self) -> sympy.Expr:
        """The switching function: the law is not smooth where it is 0."""
        return self.point.switching

    @property
    def jumps(self) -> bool:
        """True where the law's value jumps, False where only its slope does."""
        return self.point.jumps

    def describe(self) -> str:
        """The law and its point, in words."""
        culprit = "the state equations" if self.origin is None else str(self.origin)
        return f"{culprit} has {self.point.describe()}"


def switchings(
    expressions: Iterable[sympy.Expr],
    variables: Collection[sympy.Basic],
    origins: Mapping[sympy.Expr, LawOrigin],
) -> tuple[Switching, ...]:
    """Every nonsmooth point of ``expressions`` in ``variables``, once, with its origin when known."""
    return tuple(Switching(point, origins.get(point.node)) for point in nonsmooth_points(expressions, variables))
