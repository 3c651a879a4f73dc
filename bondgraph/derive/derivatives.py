"""Derivatives that always evaluate: the kinks of ``sign`` and ``abs`` and what sympy leaves undone.

``sympy.diff`` turns ``sign(u)`` into ``2*DiracDelta(u)`` (or leaves
``Derivative(sign(u), x)`` when it cannot show ``u`` real) and ``abs(u)``
into an unevaluated derivative for arguments it cannot show real. Neither
can be evaluated numerically. Here ``sign`` has derivative 0 and ``abs(u)``
has ``sign(u) du`` (both exact away from the kink, one-sided at it), and any
derivative still unevaluated becomes a central difference quotient
(:func:`bondgraph.functions.difference_quotient`) of that entry only. Where
the slopes jump is the function table's (:mod:`bondgraph.functions`).
"""

from __future__ import annotations

import sympy

from ..functions import CORNER, TIE, difference_quotient, difference_step, function_of, nodes

__all__ = ["derivative", "kink_note"]

#: The functions whose arguments meet at their kink (min, max).
_TIES = nodes(lambda f: f.kink == TIE)


def derivative(expression: sympy.Expr, symbol: sympy.Symbol) -> sympy.Expr:
    """``d(expression)/d(symbol)`` that lambdify can always print.

    Examples
    --------
    >>> import sympy
    >>> x = sympy.Symbol("x", real=True)
    >>> derivative(sympy.sign(x) * sympy.sqrt(sympy.Abs(x)), x)
    sign(x)**2/(2*sqrt(Abs(x)))
    """
    if expression.has(*_TIES):
        # sympy's own derivative of min and max weighs every argument by Heaviside steps, which
        # at a tie (Heaviside(0) = 1/2) gives a slope no side has; as a piecewise law the
        # derivative at a tie is that of the first argument reaching it, a one-sided slope
        expression = expression.replace(lambda e: isinstance(e, _TIES), lambda e: e.rewrite(sympy.Piecewise))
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
    """Central difference quotients, step relative to the point, one per derivative taken."""
    total = unevaluated.expr
    for symbol, count in unevaluated.variable_count:
        for _ in range(int(count)):
            step = difference_step(symbol)
            quotient = difference_quotient(total.xreplace({symbol: symbol + step}), total,
                                           total.xreplace({symbol: symbol - step}), step)
            assert quotient is not None  # an expression is defined on both sides
            total = quotient.slope
    return total


def kink_note(node: sympy.Expr) -> str:
    """How the derivative of ``node`` (of a :class:`~bondgraph.functions.NonsmoothPoint`) is taken at its kink."""
    function = function_of(node)
    assert function is not None and function.kink is not None, "a node of kinks()"
    if function.kink == TIE:
        return (
            f"{sympy.sstr(node)} is at a tie of its arguments: its derivative there is that of the "
            "first argument in the tie, the slope on one side only"
        )
    argument = sympy.sstr(node.args[0])
    if function.kink == CORNER:
        return (
            f"{function.name}({argument}) is at its kink ({argument} = 0): its derivative there is taken as 0, "
            "the mean of the one-sided derivatives -1 and 1"
        )
    return (
        f"{sympy.sstr(node)} jumps at {argument} = 0: its derivative there is taken as 0, "
        "its value on either side"
    )
