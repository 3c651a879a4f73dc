"""The guards of compiled state equations: a law outside its domain, a singular point, a non-finite row."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence

import numpy as np
import sympy

from ..derive.equations import StateEquations
from ..errors import AlgebraicLoopError, DomainError
from .compiled import SUMMED, all_finite, lambdified

__all__ = ["DomainCheck"]

_SINGULAR = 1e-9  # a denominator this small, relative to its terms, is zero to rounding


def _scale(denominator: sympy.Expr) -> sympy.Expr:
    """The size of ``denominator``'s terms, against which its value is judged to vanish."""
    return sympy.Add(*(sympy.Abs(term) for term in sympy.Add.make_args(denominator)))


class DomainCheck:
    """Refuses a non-finite result, naming the law that left its domain when there is one."""

    def __init__(
        self,
        eqs: StateEquations,
        values: Mapping[sympy.Basic, float],
        xs: Sequence[sympy.Symbol],
        us: Sequence[sympy.Symbol],
        point: Callable[[float, np.ndarray, np.ndarray | None], np.ndarray | None],
    ) -> None:
        self.guards = eqs.domains
        self.model = eqs.model.name
        self._arguments = [g.argument.xreplace(values) for g in self.guards]
        self._xs, self._us, self._point = list(xs), list(us), point
        self._evaluate: Callable[..., np.ndarray] | None = None
        self._denominators = [(d.xreplace(values), _scale(d).xreplace(values)) for d in eqs.singular_where]
        self._singular: Callable[..., np.ndarray] | None = None

    def wrap(self, function: Callable[..., np.ndarray], rows: Sequence[str]) -> Callable[..., np.ndarray]:
        guarded, singular = bool(self.guards), bool(self._denominators)
        if not (guarded or singular):
            return self._wrap_plain(function, rows)

        def call(time: float, state: np.ndarray, inputs: np.ndarray | None = None) -> np.ndarray:
            if singular:
                self.refuse_singular(time, state, inputs)
            if guarded:
                with np.errstate(invalid="ignore"):  # a NaN from a law is reported by name below
                    result = function(time, state, inputs)
            else:
                result = function(time, state, inputs)
            if all_finite(result):
                return result
            raise self.error(time, state, inputs, result, rows)

        return call

    def _wrap_plain(self, function: Callable[..., np.ndarray], rows: Sequence[str]) -> Callable[..., np.ndarray]:
        """:meth:`wrap` for equations without laws that may leave their domain and without singular points."""

        isfinite, summed = math.isfinite, len(rows) <= SUMMED

        def call(time: float, state: np.ndarray, inputs: np.ndarray | None = None) -> np.ndarray:
            result = function(time, state, inputs)
            if (summed and isfinite(sum(result.tolist()))) or all_finite(result):  # see all_finite
                return result
            raise self.error(time, state, inputs, result, rows)

        return call

    def refuse_singular(self, time: float, state: np.ndarray, inputs: np.ndarray | None) -> None:
        """Raise where a denominator of ``eqs.singular_where`` is zero to rounding.

        There the equations are 0/0 in floating point: finite, and wrong.
        """
        if self._singular is None:
            self._singular = lambdified(
                [d for d, _ in self._denominators] + [s for _, s in self._denominators],
                self._xs, self._us, (2, len(self._denominators)),
            )
        with np.errstate(all="ignore"):
            values, scales = self._singular(time, state, self._point(time, state, inputs))
        for (denominator, _), value, scale in zip(self._denominators, values, scales):
            if abs(value) <= _SINGULAR * max(1.0, abs(scale)):
                raise DomainError(
                    f"model {self.model!r}: the state equations are singular at t = {time:.6g} "
                    f"(state {np.asarray(state, dtype=float).reshape(-1).tolist()}): they divide by "
                    f"{sympy.sstr(denominator)} = {value:.3g}; another choice of integral storages "
                    "(prefer=) may avoid it (see the report of the equations)",
                    time=time, value=float(value),
                )

    def error(
        self, time: float, state: np.ndarray, inputs: np.ndarray | None, result: np.ndarray, rows: Sequence[str]
    ) -> DomainError:
        where = f"at t = {time:.6g} (state {np.asarray(state, dtype=float).reshape(-1).tolist()})"
        for guard, value in zip(self.guards, self._argument_values(time, state, inputs)):
            if math.isfinite(value) and not guard.holds(value):
                origin = guard.origin
                return DomainError(
                    f"model {self.model!r}: {guard.describe(value, ' ' + where)}",
                    element=origin.element if origin else "", law=origin.law if origin else "",
                    value=value, time=time,
                )
        bad = [name for name, v in zip(rows, np.asarray(result).reshape(-1)) if not math.isfinite(v)]
        return DomainError(
            f"model {self.model!r}: {', '.join(bad)} is not finite {where}: the equations divide by "
            "zero or overflow there", time=time,
        )

    def _argument_values(self, time: float, state: np.ndarray, inputs: np.ndarray | None) -> list[float]:
        if not self.guards:
            return []
        if self._evaluate is None:
            self._evaluate = lambdified(self._arguments, self._xs, self._us, (len(self._arguments),))
        with np.errstate(all="ignore"):
            try:
                point = self._point(time, state, inputs)
            except AlgebraicLoopError:
                return [math.nan] * len(self.guards)
            return [float(v) for v in self._evaluate(time, state, point)]


