"""Symbolic work under a size budget.

``cancel``, ``factor``, ``simplify`` and ``expand`` can take minutes and
gigabytes on expressions that are short to write: ``(k + 1)**1000``, a
product of eight sums, a sum of four hundred parameters, twenty nested
exponentials. Each runs here only when a cheap estimate of its work stays
under a budget; otherwise the expression is kept as it is. That form is
correct, only less tidy.

Whether a symbolic matrix is singular for every value of its symbols is
decided the same way: exactly when the determinant is affordable, else by its
rank at random points (a matrix of rational functions that is regular at one
point is regular almost everywhere).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TypeVar

import numpy as np
import sympy

__all__ = [
    "FACTOR_NODES",
    "FACTOR_TERMS",
    "NODES",
    "SYMBOLS",
    "TERMS",
    "affordable",
    "bounded",
    "cancel",
    "coefficient",
    "expand",
    "expanded_terms",
    "factor",
    "identically_singular",
    "is_monomial",
    "simplify",
    "tree_size",
]

NODES = 400
"""Largest expression tree (nodes) given to cancel, simplify or expand."""
TERMS = 400
"""Largest number of terms the expanded form may have (estimated before expanding)."""
FACTOR_NODES, FACTOR_TERMS, SYMBOLS = 150, 60, 8
"""The tighter budget of ``factor``: multivariate factoring grows fast with terms and symbols."""

_SAMPLES = 3
_RANK_TOLERANCE = 1e-9

Expr = TypeVar("Expr", bound=sympy.Basic)


def tree_size(expression: sympy.Basic, limit: int = NODES) -> int:
    """Nodes of ``expression``'s tree, counted up to ``limit + 1`` (then the count stops)."""
    count = 0
    for _ in sympy.preorder_traversal(expression):
        count += 1
        if count > limit:
            break
    return count


def expanded_terms(expression: sympy.Basic, limit: int = TERMS) -> int:
    """An upper estimate of the terms of ``expand(together(expression))``, capped at ``limit + 1``."""
    if expression.is_Add:
        total = 0
        denominators = 1
        for arg in expression.args:
            if is_monomial(arg):
                total += 1  # its numerator and denominator are one term each
                continue
            numerator, denominator = sympy.fraction(arg)
            total += expanded_terms(numerator, limit)
            denominators = min(limit + 1, denominators * expanded_terms(denominator, limit))
        return min(limit + 1, total * denominators)
    if expression.is_Mul:
        product = 1
        for arg in expression.args:
            product = min(limit + 1, product * expanded_terms(arg, limit))
        return product
    if expression.is_Pow:
        base, exponent = expression.args
        if exponent.is_Integer:
            n = abs(int(exponent))
            inner = expanded_terms(base, limit)
            if inner == 1:
                return 1
            if n > limit:
                return limit + 1
            return min(limit + 1, math.comb(inner + n - 1, n))
        return 1
    return 1


def affordable(expression: sympy.Basic, nodes: int = NODES, terms: int = TERMS) -> bool:
    """True when simplifying ``expression`` stays under the budget."""
    return tree_size(expression, nodes) <= nodes and expanded_terms(expression, terms) <= terms


def bounded(operation: Callable[[Expr], Expr], expression: Expr) -> Expr:
    """``operation(expression)`` when affordable, else ``expression`` unchanged."""
    return operation(expression) if affordable(expression) else expression


def cancel(expression: Expr) -> Expr:
    """``sympy.cancel`` under the budget."""
    return bounded(sympy.cancel, expression)


def expand(expression: Expr) -> Expr:
    """``sympy.expand`` under the budget."""
    return bounded(sympy.expand, expression)


def simplify(expression: Expr) -> Expr:
    """``sympy.simplify`` under the budget."""
    return bounded(sympy.simplify, expression)


def factor(expression: Expr) -> Expr:
    """``sympy.factor`` under the budget, and only with few distinct symbols."""
    if is_monomial(expression):
        return expression  # what sympy.factor gives for it, without its polynomial machinery
    if len(expression.free_symbols) > SYMBOLS or not affordable(expression, FACTOR_NODES, FACTOR_TERMS):
        return expression
    return sympy.factor(expression)


def is_monomial(expression: sympy.Basic) -> bool:
    """True for a rational or float number, or its product with integer powers of symbols (``-3 R/L**2``)."""
    return all(_is_monomial_factor(f) for f in sympy.Mul.make_args(expression))


def coefficient(term: sympy.Expr, symbol: sympy.Symbol) -> sympy.Expr | None:
    """``term / symbol`` when ``symbol`` is a factor of the product ``term`` and nowhere else in it.

    The other factors of a monomial are already in sympy's canonical order,
    so they are put together again without flattening them anew (other
    products are flattened: a number times a sum distributes). None when
    ``symbol`` is not such a factor (``symbol**2``, ``sin(symbol)``).
    """
    factors = sympy.Mul.make_args(term)
    if symbol not in factors:
        return None
    others = tuple(f for f in factors if f != symbol)
    if len(others) != len(factors) - 1 or any(symbol in f.free_symbols for f in others):
        return None
    if not term.is_Mul:
        return sympy.Integer(1)
    if is_monomial(term):
        return term._new_rawargs(*others)
    return sympy.Mul(*others)


def _is_monomial_factor(factor: sympy.Basic) -> bool:
    if factor.is_Rational or factor.is_Float or factor.is_Symbol:
        return True
    return bool(factor.is_Pow and factor.base.is_Symbol and factor.exp.is_Integer)


def identically_singular(matrix: sympy.Matrix) -> bool:
    """True when the square ``matrix`` is singular whatever values its symbols take.

    Exact for a small affordable determinant; otherwise the rank is taken at
    random positive values of the symbols. Regular at one point means regular
    (the determinant is not the zero function); singular at every sample
    means singular.
    """
    if matrix.rows == 0:
        return False
    if matrix.rows <= 2 and all(affordable(entry) for entry in matrix):
        return sympy.simplify(matrix.det()) == 0
    symbols = sorted(matrix.free_symbols, key=sympy.default_sort_key)
    rng = np.random.default_rng(20261215)
    sampled = 0
    for _ in range(4 * _SAMPLES):
        point = {symbol: sympy.Float(value) for symbol, value in zip(symbols, rng.uniform(0.6, 1.9, len(symbols)))}
        values = _numbers(matrix.xreplace(point))
        if values is None:
            continue
        singular_values = np.linalg.svd(values, compute_uv=False)
        if singular_values[-1] > _RANK_TOLERANCE * max(singular_values[0], 1e-300):
            return False
        sampled += 1
        if sampled == _SAMPLES:
            return True
    return False  # no point where it evaluates: let the solution's own checks speak


def _numbers(matrix: sympy.Matrix) -> np.ndarray | None:
    try:
        values = np.array([[complex(entry.evalf()) for entry in matrix.row(i)] for i in range(matrix.rows)])
    except (TypeError, ValueError, ZeroDivisionError, OverflowError):
        return None
    return values if np.all(np.isfinite(values)) else None
