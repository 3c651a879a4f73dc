"""Where the state equations are defined: the domains of the functions in the laws.

A law such as ``f = sqrt(e)`` is defined for ``e >= 0`` only. Evaluated
outside, numpy gives NaN and the NaN flows on through a simulation. The
derivation therefore lists every function with a restricted domain that
appears in the equations, with the element and law it came from, so that a
numeric model that meets a non-finite value can say which law left its
domain, with which value.
"""

from __future__ import annotations

from collections.abc import Collection, Iterable, Mapping
from dataclasses import dataclass

import sympy

from ..functions import FUNCTIONS, NONNEGATIVE, Domain

__all__ = ["DomainGuard", "LawOrigin", "domain_guards", "restricted_nodes"]


@dataclass(frozen=True)
class LawOrigin:
    """The element and law a subexpression of the equations came from.

    ``field`` names what ``law`` is of the element: its ``"law"``, or the
    expression of its ``"value"`` or ``"modulus"``.
    """

    element: str
    law: str
    inverted: bool = False
    field: str = "law"

    def __str__(self) -> str:
        which = f"the inverse of the {self.field}" if self.inverted else f"the {self.field}"
        return f"{which} {self.law!r} of element {self.element!r}"


@dataclass(frozen=True)
class DomainGuard:
    """One function of the equations that is defined only on part of the real line.

    Attributes
    ----------
    argument : sympy.Expr
        The expression whose value must stay in the domain.
    domain : Domain
        The domain of the function (:mod:`bondgraph.functions`).
    node : sympy.Expr
        The restricted subexpression itself (``sqrt(...)``, ``log(...)``).
    origin : LawOrigin or None
        The element and law it came from, when known.
    """

    argument: sympy.Expr
    domain: Domain
    node: sympy.Expr
    origin: LawOrigin | None

    @property
    def condition(self) -> str:
        """The domain, as text over ``x`` (``"x >= 0"``, ``"x > 0"``, ``"-1 <= x <= 1"``)."""
        return self.domain.text

    def holds(self, value: complex) -> bool:
        """True when ``value`` lies in the domain (never for NaN: the argument is undefined already)."""
        if isinstance(value, complex) and value.imag != 0.0:
            return False
        return bool(self.domain.contains(float(value.real if isinstance(value, complex) else value)))

    def describe(self, value: float, where: str = "") -> str:
        """What left the domain, with ``value``, ``where`` (e.g. the time) and how to fix it."""
        culprit = str(self.origin) if self.origin is not None else f"the subexpression {sympy.sstr(self.node)}"
        hint = ""
        if self.domain == NONNEGATIVE and self.origin is not None:
            hint = "; if the variable can change sign, write the law for both signs, e.g. sign(x)*sqrt(abs(x))"
        return (
            f"{culprit} is evaluated outside its domain: {sympy.sstr(self.node)} needs "
            f"{self.condition.replace('x', sympy.sstr(self.argument))}, found {value:.6g}{where}{hint}"
        )


#: The node classes of the functions defined on part of the real line only, with their domains;
#: ``sqrt`` is a power, restricted as every fractional power is.
_FUNCTION_DOMAINS: dict[type, Domain] = {
    f.node: f.domain for f in FUNCTIONS.values() if f.node is not None and f.domain is not None
}


def restricted_nodes(
    expression: sympy.Expr, variables: Collection[sympy.Basic]
) -> list[tuple[sympy.Expr, sympy.Expr, Domain]]:
    """``(node, argument, domain)`` for each restricted-domain function in ``expression``.

    Symbols not among ``variables`` (time, states, inputs, loop unknowns) are
    parameters, taken as positive: ``sqrt(k)`` with a parameter ``k`` is not
    listed, nor is ``sqrt(abs(e)/k)``.

    Examples
    --------
    >>> import sympy
    >>> e, k = sympy.symbols("e k", real=True)
    >>> [(node, argument, domain.text) for node, argument, domain in
    ...  restricted_nodes(sympy.sqrt(e) + sympy.sqrt(sympy.Abs(e) / k), {e})]
    [(sqrt(e), e, 'x >= 0')]
    """
    candidates = [c for c in map(_restriction, expression.atoms(sympy.Pow, *_FUNCTION_DOMAINS)) if c is not None]
    candidates.sort(key=lambda candidate: sympy.default_sort_key(candidate[0]))
    return [c for c in candidates if not _always_inside(c[1], c[2], variables)]


def _restriction(node: sympy.Expr) -> tuple[sympy.Expr, sympy.Expr, Domain] | None:
    """``(node, argument, domain)`` if ``node`` is a power or function whose domain is restricted."""
    if isinstance(node, sympy.Pow):
        base, exponent = node.as_base_exp()
        if exponent.is_integer is not False or not exponent.is_real:
            return None
        if exponent.is_Rational and exponent.q % 2 == 1:  # odd roots are real everywhere
            return None
        return node, base, NONNEGATIVE
    if type(node) in _FUNCTION_DOMAINS:
        return node, node.args[0], _FUNCTION_DOMAINS[type(node)]
    return None


def _always_inside(argument: sympy.Expr, domain: Domain, variables: Collection[sympy.Basic]) -> bool:
    positive = {s: sympy.Dummy(str(s), positive=True) for s in argument.free_symbols - set(variables)}
    return domain.surely_contains(argument.xreplace(positive))


def domain_guards(
    expressions: Iterable[sympy.Expr],
    variables: Collection[sympy.Basic],
    origins: Mapping[sympy.Expr, LawOrigin],
) -> tuple[DomainGuard, ...]:
    """Every restricted-domain function in ``expressions``, once, with its origin when known."""
    guards: dict[sympy.Expr, DomainGuard] = {}
    for expression in expressions:
        for node, argument, domain in restricted_nodes(expression, variables):
            if node not in guards:
                guards[node] = DomainGuard(argument, domain, node, origins.get(node))
    return tuple(guards.values())
