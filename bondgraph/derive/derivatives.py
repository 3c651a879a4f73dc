"""Derivatives that always evaluate: the kinks of ``sign`` and ``abs`` and what sympy leaves undone.

``sympy.diff`` turns ``sign(u)`` into ``2*DiracDelta(u)`` (or leaves
``Derivative(sign(u), x)`` when it cannot show ``u`` real) and ``abs(u)``
into an unevaluated derivative for arguments it cannot show real. Neither
can be evaluated numerically. Here ``sign`` has derivative 0 and ``abs(u)``
has ``sign(u) du`` (both exact away from the kink, one-sided at it), and any
derivative still unevaluated becomes a central difference of that entry only.
"""

from __future__ import annotations

import itertools

import sympy

__all__ = ["at_kink", "derivative", "kink_note", "kinks"]

_STEP = sympy.Float(1e-6)


def derivative(expression: sympy.Expr, symbol: sympy.Symbol) -> sympy.Expr:
    """``d(expression)/d(symbol)`` that lambdify can always print.

    Examples
    --------
    >>> import sympy
    >>> x = sympy.Symbol("x", real=True)
    >>> derivative(sympy.sign(x) * sympy.sqrt(sympy.Abs(x)), x)
    sign(x)**2/(2*sqrt(Abs(x)))
    """
    if expression.has(sympy.Min, sympy.Max):
        # sympy's own derivative of min and max weighs every argument by Heaviside steps, which
        # at a tie (Heaviside(0) = 1/2) gives a slope no side has; as a piecewise law the
        # derivative at a tie is that of the first argument reaching it, a one-sided slope
        expression = expression.replace(
            lambda e: isinstance(e, (sympy.Min, sympy.Max)), lambda e: e.rewrite(sympy.Piecewise)
        )
    result = sympy.diff(expression, symbol)
    if not result.has(sympy.DiracDelta, sympy.Derivative):
        return result
    result = result.replace(lambda e: isinstance(e, sympy.DiracDelta), lambda e: sympy.Integer(0))
    return result.replace(lambda e: isinstance(e, sympy.Derivative), _evaluate)


def _evaluate(unevaluated: sympy.Derivative) -> sympy.Expr:
    inner, variables = unevaluated.expr, unevaluated.variable_count
    if len(variables) != 1 or variables[0][1] != 1:
        return _difference(unevaluated)
    (symbol, _), = variables
    if isinstance(inner, sympy.sign):
        return sympy.Integer(0)
    if isinstance(inner, sympy.Abs):
        (argument,) = inner.args
        return sympy.sign(argument) * derivative(argument, symbol)
    return _difference(unevaluated)


def _difference(unevaluated: sympy.Derivative) -> sympy.Expr:
    """A central difference, step relative to the point, for one first derivative."""
    inner = unevaluated.expr
    total = inner
    for symbol, count in unevaluated.variable_count:
        for _ in range(int(count)):
            step = _STEP * (1 + sympy.Abs(symbol))
            total = (total.xreplace({symbol: symbol + step}) - total.xreplace({symbol: symbol - step})) / (2 * step)
    return total


_KINKS = (sympy.Abs, sympy.sign, sympy.Heaviside, sympy.Min, sympy.Max)


def kinks(expressions: list[sympy.Expr]) -> list[sympy.Expr]:
    """The ``abs``, ``sign`` and ``Heaviside`` nodes of ``expressions``: where derivatives jump.

    Examples
    --------
    >>> import sympy
    >>> v = sympy.Symbol("v", real=True)
    >>> kinks([v * sympy.Abs(v) + sympy.sign(v - 1)])
    [Abs(v), sign(v - 1)]
    """
    found: dict[sympy.Expr, None] = {}
    for expression in expressions:
        for node in sorted(expression.atoms(*_KINKS), key=sympy.default_sort_key):
            found.setdefault(node, None)
    return list(found)


def at_kink(node: sympy.Expr, values: dict[sympy.Basic, float]) -> bool:
    """True when the kink ``node`` (of :func:`kinks`) is exactly at its kink at ``values``."""
    if isinstance(node, (sympy.Min, sympy.Max)):
        points = [arg.xreplace(values) for arg in node.args]
        if not all(p.is_number and p.is_real for p in points):
            return False
        numbers = sorted(float(p) for p in points)
        return any(b - a <= 1e-12 * max(1.0, abs(a)) for a, b in itertools.pairwise(numbers))
    argument = node.args[0]
    return bool(argument.free_symbols) and argument.xreplace(values) == 0


def kink_note(node: sympy.Expr) -> str:
    """How the derivative of ``node`` is taken at its kink, in words."""
    if isinstance(node, (sympy.Min, sympy.Max)):
        return (
            f"{sympy.sstr(node)} is at a tie of its arguments: its derivative there is that of the "
            "first argument in the tie, the slope on one side only"
        )
    argument = sympy.sstr(node.args[0])
    if isinstance(node, sympy.Abs):
        return (
            f"abs({argument}) is at its kink ({argument} = 0): its derivative there is taken as 0, "
            "the mean of the one-sided derivatives -1 and 1"
        )
    return (
        f"{sympy.sstr(node)} jumps at {argument} = 0: its derivative there is taken as 0, "
        "its value on either side"
    )
