"""Inverting a 1-port law: when it can be done, in closed form or numerically.

A law ``y = law(x)`` can be evaluated the other way when it is strictly
monotone in ``x``. That is decided from the law itself (sympy's monotonicity
test, else the sign of its derivative), not from how many roots
``sympy.solve`` happens to return. Then:

- an odd law (``k*f*abs(f)``, ``sign(f)*f**2``) is inverted on ``x > 0`` and
  extended by symmetry: ``sign(y) * r(abs(y))``, valid for both signs;
- otherwise a real root of ``sympy.solve`` is used when it checks out at
  sample points, needs no complex arithmetic and is short enough to read;
- otherwise the inverse is numeric: ``x`` becomes an unknown fixed by
  ``law(x) - y = 0``, solved inside the right-hand side.

A law that is not strictly monotone has no unique inverse: the causality must
keep it the way it is written.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import sympy

from ..functions import EACH_INCREASING, INCREASING, TIE, function_of, nodes
from . import budget

__all__ = ["Inverse", "NotMonotoneError", "invert", "is_strictly_monotone"]

_SAMPLES = (-3.0, -1.3, -0.4, 0.0, 0.25, 0.9, 2.2, 4.0)
_SAMPLE_PARAMETER = 1.37  # stands for every parameter when a root is checked
_READABLE_OPS = 20
MONOTONE_NODES = 120
"""Laws with a larger tree are not analysed for monotonicity or roots (declare ``monotone: true``)."""


@dataclass(frozen=True)
class Inverse:
    """How to evaluate ``x`` from ``y`` for a strictly monotone law ``y = law(x)``.

    Attributes
    ----------
    root : sympy.Expr or None
        ``x`` in terms of ``target``, when a closed form is valid everywhere;
        None when the inverse is numeric.
    target : sympy.Symbol
        The symbol standing for ``y`` in ``root``.
    """

    root: sympy.Expr | None
    target: sympy.Symbol

    @property
    def numeric(self) -> bool:
        return self.root is None

    def __call__(self, value: sympy.Expr) -> sympy.Expr:
        assert self.root is not None, "a numeric inverse has no closed form"
        return self.root.xreplace({self.target: value})


def is_strictly_monotone(law: sympy.Expr, x: sympy.Symbol) -> bool | None:
    """True if increasing, False if decreasing, None if neither can be shown, on the real line."""
    if x not in law.free_symbols:
        return None
    shown = _direction(_real_positive(law), x)
    if shown is not None and shown[0] and shown[1]:
        return shown[0] > 0
    if law.has(*_TIES) or not budget.affordable(law, MONOTONE_NODES, MONOTONE_NODES):
        return None  # sympy's tests take minutes on these: the law is kept one-way
    line = sympy.Interval(-sympy.oo, sympy.oo)
    for increasing, test in ((True, sympy.is_strictly_increasing), (False, sympy.is_strictly_decreasing)):
        try:
            if test(law, line, x):
                return increasing
        except (NotImplementedError, TypeError, ValueError, AttributeError):
            pass
    slope = _real_positive(sympy.diff(law, x))
    magnitude = sympy.Dummy("m", positive=True)
    sides = [slope.xreplace({x: magnitude}), slope.xreplace({x: -magnitude})]  # sign, abs settle per side
    if all(_nonnegative(side) for side in sides):
        return True if _not_flat(law, x) else None
    if all(_nonnegative(-side) for side in sides):
        return False if _not_flat(law, x) else None
    return None


#: Functions whose arguments meet at kinks (min, max): sympy's monotonicity tests take minutes on them.
_TIES = nodes(lambda f: f.kink == TIE)


def _direction(law: sympy.Expr, x: sympy.Symbol) -> tuple[int, bool] | None:
    """``(direction, strict)`` of ``law`` in ``x`` read off its structure, or None if not shown.

    Direction +1 is increasing, -1 decreasing, 0 constant. Sums of terms
    going the same way, positive or negative multiples, odd powers,
    increasing functions of the whole line, and min or max of arguments
    going the same way keep it; ``min`` and ``max`` are strict only when
    every argument is.
    """
    if x not in law.free_symbols:
        return 0, False
    if law == x:
        return 1, True
    function = function_of(law)
    monotone = function.monotone if function is not None else None
    if law.is_Add or monotone == EACH_INCREASING:
        parts = [_direction(arg, x) for arg in law.args]
        if any(part is None for part in parts):
            return None
        directions = {d for d, _ in parts if d}  # type: ignore[misc]
        if len(directions) != 1:
            return None
        strict = [s for _, s in parts]  # type: ignore[misc]
        return directions.pop(), any(strict) if law.is_Add else all(strict)
    if law.is_Mul:
        coefficient, rest = law.as_independent(x, as_Add=False)
        inner = _direction(rest, x) if rest != law else None
        sign = 1 if coefficient.is_positive else -1 if coefficient.is_negative else None
        return None if inner is None or sign is None else (sign * inner[0], inner[1])
    if law.is_Pow:
        base, exponent = law.args
        if exponent.is_Integer and exponent > 0 and exponent.is_odd:
            return _direction(base, x)
        return None
    if monotone == INCREASING and function is not None and function.domain is None:  # on the whole line
        return _direction(law.args[0], x)
    return None


class NotMonotoneError(ValueError):
    """A law declared strictly monotone is not, at two sample points."""


def _check_declared(law: sympy.Expr, x: sympy.Symbol) -> None:
    points = [(v, _value(law.xreplace({x: sympy.Float(v)}), x)) for v in _SAMPLES]
    defined = [(v, y) for v, y in points if y is not None]
    steps = [(a, ya, b, yb) for (a, ya), (b, yb) in itertools.pairwise(defined)]
    increasing = sum(yb > ya for _, ya, _, yb in steps) >= sum(yb < ya for _, ya, _, yb in steps)
    for a, ya, b, yb in steps:
        if yb == ya or (yb > ya) != increasing:
            raise NotMonotoneError(
                f"declared strictly monotone, but it gives {ya:.6g} at {a:g} and {yb:.6g} at {b:g} "
                f"(parameters set to {_SAMPLE_PARAMETER})"
            )


def _nonnegative(expression: sympy.Expr) -> bool:
    if expression.is_nonnegative:
        return True
    try:
        return bool(budget.simplify(expression).is_nonnegative)
    except (TypeError, ValueError, RecursionError):
        return False


def invert(law: sympy.Expr, x: sympy.Symbol, declared: bool = False) -> Inverse | None:
    """The inverse of ``y = law(x)``, or None if the law is not strictly monotone.

    ``declared``: the model says the law is strictly monotone; that is taken
    when sympy cannot show it, unless sample points contradict it
    (:class:`NotMonotoneError`).
    """
    if is_strictly_monotone(law, x) is None:
        if not declared:
            return None
        _check_declared(law, x)
    target = sympy.Dummy("y", real=True)
    # a root valid on the whole line first: the odd extension sign(y) r(|y|) of a smooth inverse
    # (y/k for k*f) has a false kink at 0, where its derivative would come out as 0
    for root in _roots(law, x, target):
        if _checks_out(law, x, root, target):
            return Inverse(root, target)
    if _is_odd(law, x):
        positive = sympy.Dummy("x", positive=True)
        level = sympy.Dummy("y", positive=True)
        for root in _roots(law.xreplace({x: positive}), positive, level):
            candidate = sympy.sign(target) * root.xreplace({level: sympy.Abs(target)})
            if _checks_out(law, x, candidate, target):
                return Inverse(candidate, target)
    return Inverse(None, target)


def _roots(law: sympy.Expr, x: sympy.Symbol, target: sympy.Symbol) -> list[sympy.Expr]:
    """Real closed-form roots small enough to read (Cardano's formula is not: it goes numeric).

    ``sympy.solve`` is asked only when a short root can exist, so that it never
    runs for minutes: ``x`` occurs once (the law is peeled function by
    function), or the law is a polynomial of degree at most 2 in ``x``.
    """
    if not budget.affordable(law, MONOTONE_NODES, MONOTONE_NODES) or not _solvable_quickly(law, x):
        return []
    try:
        roots = sympy.solve(sympy.Eq(law, target), x)
    except (NotImplementedError, ValueError, TypeError):
        return []
    return [
        r for r in roots
        if not r.has(sympy.I, sympy.Piecewise, sympy.nan) and sympy.count_ops(r) <= _READABLE_OPS
    ]


def _solvable_quickly(law: sympy.Expr, x: sympy.Symbol) -> bool:
    if sum(1 for node in sympy.preorder_traversal(law) if node == x) <= 1:
        return True
    try:
        return sympy.Poly(law, x).degree() <= 2
    except sympy.PolynomialError:
        return False


def _real_positive(expression: sympy.Expr) -> sympy.Expr:
    """``expression`` with every parameter taken as positive (resistances, stiffnesses ...)."""
    return expression.xreplace(
        {s: sympy.Dummy(s.name, positive=True) for s in expression.free_symbols if not _is_argument(s)}
    )


def _is_argument(symbol: sympy.Basic) -> bool:
    return isinstance(symbol, sympy.Dummy) and not symbol.is_positive


def _is_odd(law: sympy.Expr, x: sympy.Symbol) -> bool:
    """``law(-x) == -law(x)``: refuted at sample points first, shown by ``simplify`` under the budget."""
    sum_of_sides = law.xreplace({x: -x}) + law
    zeros = 0
    for v in _SAMPLES:
        value = _value(sum_of_sides.xreplace({x: sympy.Float(v)}), x)
        if value is not None and abs(value) > 1e-9:
            return False
        zeros += value is not None
    if zeros < 3:
        return False  # too few points evaluate to tell; the inverse is then sought on the whole line
    try:
        return budget.simplify(sum_of_sides) == 0
    except (TypeError, ValueError, RecursionError):
        return False


def _numbers(expression: sympy.Expr) -> sympy.Expr:
    return expression.xreplace({s: sympy.Float(_SAMPLE_PARAMETER) for s in expression.free_symbols})


def _not_flat(law: sympy.Expr, x: sympy.Symbol) -> bool:
    """A nonnegative derivative that is not zero between sample points (no flat stretch)."""
    values = [_value(law.xreplace({x: sympy.Float(v)}), x) for v in _SAMPLES]
    return all(v is not None for v in values) and len(set(values)) == len(values)


def _value(expression: sympy.Expr, x: sympy.Symbol) -> float | None:
    try:
        value = complex(_numbers(expression).evalf())
    except (TypeError, ValueError, OverflowError, MemoryError):  # a power tower overflows even mpmath
        return None
    if abs(value.imag) > 1e-9 * max(1.0, abs(value.real)) or not math.isfinite(value.real):
        return None
    return value.real


def _checks_out(law: sympy.Expr, x: sympy.Symbol, root: sympy.Expr, target: sympy.Symbol) -> bool:
    """``root(law(x0)) == x0`` at sample points, with sample numbers for the parameters."""
    for x0 in _SAMPLES:
        y0 = _value(law.xreplace({x: sympy.Float(x0)}), x)
        if y0 is None:
            continue
        back = _value(root.xreplace({target: sympy.Float(y0)}), x)
        if back is None or abs(back - x0) > 1e-8 * max(1.0, abs(x0)):
            return False
    return True
