"""The functions an expression may call: one record each, read by every stage.

A law, a modulus or a signal may call the functions of :data:`FUNCTIONS`
and no other. Each record says everything the engine knows about its
function: its name in model files, the sympy function the parser builds, the
numpy function and slope the compiled models evaluate, where its slope jumps
(its kink), where it is defined (its domain), which way it goes (its
monotonicity), its range when bounded, and how C and Modelica write it. The
parser, the derivations, the numeric models and the exporters all read this
table; nothing else lists function names.

Where a slope has no value (at a kink, or where a derivative is infinite),
it is taken as a difference quotient, by :func:`difference_step` and
:func:`difference_quotient`.

Examples
--------
>>> import numpy as np
>>> sqrt = FUNCTIONS["sqrt"]
>>> sqrt.domain.text, sqrt.monotone, float(sqrt.numeric(np.float64(4.0)))
('x >= 0', 'increasing', 2.0)
>>> abs_ = FUNCTIONS["abs"]
>>> abs_.kink, abs_.c, abs_.modelica
('corner', 'fabs({0})', 'abs({0})')
>>> FUNCTIONS["min"].spell("fmin({0}, {1})", ["a", "b", "c"])
'fmin(a, fmin(b, c))'
"""

from __future__ import annotations

import functools
import math
import re
from collections.abc import Callable, Collection, Iterable, Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, NamedTuple, TypeVar

import numpy as np
import sympy

__all__ = [
    "CENTRAL_STEP",
    "CORNER",
    "DECREASING",
    "EACH_INCREASING",
    "FORWARD_STEP",
    "FUNCTIONS",
    "INCREASING",
    "NONNEGATIVE",
    "STEP",
    "TIE",
    "Domain",
    "Function",
    "Growth",
    "NonsmoothPoint",
    "PIECEWISE",
    "Quotient",
    "called_names",
    "difference_quotient",
    "difference_step",
    "function_of",
    "nodes",
    "nonsmooth_points",
]

#: Kinks: where the slope of a function jumps. ``CORNER``: the slope jumps where the argument is 0
#: (``abs``); ``STEP``: the value itself jumps there and the slope is 0 on both sides (``sign``,
#: ``heaviside``); ``TIE``: the slope jumps where two arguments meet (``min``, ``max``).
CORNER, STEP, TIE = "corner", "step", "tie"

#: Monotonicity. ``INCREASING`` and ``DECREASING``: strictly so in the one argument, on the whole
#: domain; ``EACH_INCREASING``: increasing in every argument, and strictly so only where every
#: argument is (``min``, ``max``).
INCREASING, DECREASING, EACH_INCREASING = "increasing", "decreasing", "increasing in each argument"


@dataclass(frozen=True)
class Domain:
    """An interval of the real line on which a function is defined.

    Attributes
    ----------
    low, high : float
        The ends (``-inf`` and ``inf`` for an unbounded side).
    strict : bool
        True when the finite ends are left out (``x > 0``).

    Examples
    --------
    >>> Domain(0.0, strict=True).text, Domain(-1.0, 1.0).text
    ('x > 0', '-1 <= x <= 1')
    >>> Domain(-1.0, 1.0).contains(1.0), Domain(0.0, strict=True).contains(0.0)
    (True, False)
    """

    low: float = -math.inf
    high: float = math.inf
    strict: bool = False

    @property
    def text(self) -> str:
        """The domain as a condition on ``x``: ``"x >= 0"``, ``"x > 0"``, ``"-1 <= x <= 1"``."""
        sign = "<" if self.strict else "<="
        low, high = f"{self.low:g}", f"{self.high:g}"
        if math.isinf(self.high):
            return f"x {sign.replace('<', '>')} {low}"
        if math.isinf(self.low):
            return f"x {sign} {high}"
        return f"{low} {sign} x {sign} {high}"

    def contains(self, x: Any) -> Any:
        """True where ``x`` (a float or a numpy array) lies in the domain; False for NaN.

        An unbounded side sets no condition: ``inf`` lies in ``x > 0``.
        """
        above = True if math.isinf(self.low) else (x > self.low) if self.strict else (x >= self.low)
        below = True if math.isinf(self.high) else (x < self.high) if self.strict else (x <= self.high)
        return above & below

    def surely_contains(self, value: sympy.Expr) -> bool:
        """True when sympy shows that ``value`` lies in the domain, whatever its symbols are.

        A half-line is shown from the sign of ``value`` minus its end (with
        the assumptions of the symbols); a bounded interval for a number only.
        """
        if math.isinf(self.high):
            offset = value - self.low if self.low else value
            return bool(offset.is_positive if self.strict else offset.is_nonnegative)
        if math.isinf(self.low):
            offset = self.high - value if self.high else -value
            return bool(offset.is_positive if self.strict else offset.is_nonnegative)
        interval = sympy.Interval(self.low, self.high, left_open=self.strict, right_open=self.strict)
        return bool(value.is_number and interval.contains(value))


#: ``x >= 0``: the domain of ``sqrt``, and of every power of a real base with a fractional exponent.
NONNEGATIVE = Domain(0.0)


class Growth(NamedTuple):
    """How a function outgrows a double: with the ``part`` of its argument (``"real"`` or
    ``"imaginary"``), on the positive side only or on ``both_sides``."""

    part: str
    both_sides: bool


@dataclass(frozen=True)
class Function:
    """One function expressions may call.

    Attributes
    ----------
    name : str
        Its name in model files (``abs``).
    symbolic : callable
        The sympy function: what the parser calls with the arguments to
        build the expression.
    node : type or None
        The class of the sympy node it builds (``sympy.Abs``); None for
        ``sqrt``, which sympy writes as a power (``x**(1/2)``) and every
        stage handles as one.
    numeric : callable
        The numpy function: the same function of numpy arrays.
    arity : (int, int or None)
        The fewest and most arguments (None: any number).
    slope : callable or None
        For a function of one argument, its derivative as numpy computes it
        from the argument ``a`` and the value ``v``; at a kink, the slope the
        engine takes there (0 for ``sign``, ``sign(a)`` for ``abs``). None
        for functions of several arguments, which sympy differentiates.
    kink : str or None
        :data:`CORNER`, :data:`STEP`, :data:`TIE`, or None where the slope
        never jumps. A :data:`STEP` is where the value itself jumps
        (:attr:`jumps`); at a :data:`CORNER` or a :data:`TIE` the value is
        continuous and only the slope jumps.
    domain : Domain or None
        Where it is real; None for the whole real line.
    monotone : str or None
        :data:`INCREASING`, :data:`DECREASING`, :data:`EACH_INCREASING`, or
        None.
    bounds : (sympy.Expr, sympy.Expr) or None
        The smallest and largest values it takes, exactly (``-pi/2``,
        ``pi/2``), when both are finite.
    growth : Growth or None
        Where a constant argument would overflow a double.
    c, modelica : str
        How C and Modelica write it: a template with ``{0}``, ``{1}`` for the
        arguments (for a function of any number of arguments, the template
        of two, nested to the right).
    """

    name: str
    symbolic: Callable[..., sympy.Expr]
    node: type | None
    numeric: Callable[..., Any]
    c: str
    modelica: str
    arity: tuple[int, int | None] = (1, 1)
    slope: Callable[[Any, Any], Any] | None = None
    kink: str | None = None
    domain: Domain | None = None
    monotone: str | None = None
    bounds: tuple[sympy.Expr | int, sympy.Expr | int] | None = None
    growth: Growth | None = None

    @property
    def jumps(self) -> bool:
        """True when the value itself jumps at the kink (``sign``, ``heaviside``), not only the slope.

        >>> FUNCTIONS["sign"].jumps, FUNCTIONS["abs"].jumps, FUNCTIONS["max"].jumps
        (True, False, False)
        """
        return self.kink == STEP

    @property
    def variadic(self) -> bool:
        """True for a function of any number of arguments (``min``, ``max``)."""
        return self.arity[1] is None

    def arguments(self, node: sympy.Basic) -> tuple[sympy.Basic, ...]:
        """The arguments a model file writes, of a sympy node built by this function.

        >>> FUNCTIONS["heaviside"].arguments(sympy.Heaviside(sympy.Symbol("x"), 1))
        (x,)
        """
        return tuple(node.args) if self.variadic else tuple(node.args[: self.arity[1]])

    def spell(self, template: str, arguments: Sequence[str]) -> str:
        """``template`` (one of :attr:`c`, :attr:`modelica`) filled with the printed ``arguments``."""
        if self.variadic:
            if len(arguments) == 1:
                return arguments[0]
            return template.format(arguments[0], self.spell(template, arguments[1:]))
        return template.format(*arguments)


def _heaviside(x: sympy.Expr) -> sympy.Expr:
    """Unit step that is already 1 at zero, so a step starts at its time."""
    return sympy.Heaviside(x, 1)


def _minimum(*values: Any) -> Any:
    return functools.reduce(np.minimum, values)


def _maximum(*values: Any) -> Any:
    return functools.reduce(np.maximum, values)


#: The functions an expression may call, by name, read-only.
FUNCTIONS: Mapping[str, Function] = MappingProxyType({f.name: f for f in (
    Function("sin", sympy.sin, sympy.sin, np.sin, "sin({0})", "sin({0})",
             slope=lambda a, v: np.cos(a), bounds=(-1, 1), growth=Growth("imaginary", True)),
    Function("cos", sympy.cos, sympy.cos, np.cos, "cos({0})", "cos({0})",
             slope=lambda a, v: -np.sin(a), bounds=(-1, 1), growth=Growth("imaginary", True)),
    Function("tan", sympy.tan, sympy.tan, np.tan, "tan({0})", "tan({0})", slope=lambda a, v: 1.0 + v * v),
    Function("asin", sympy.asin, sympy.asin, np.arcsin, "asin({0})", "asin({0})",
             slope=lambda a, v: 1.0 / np.sqrt(1.0 - a * a), domain=Domain(-1.0, 1.0), monotone=INCREASING,
             bounds=(-sympy.pi / 2, sympy.pi / 2)),
    Function("acos", sympy.acos, sympy.acos, np.arccos, "acos({0})", "acos({0})",
             slope=lambda a, v: -1.0 / np.sqrt(1.0 - a * a), domain=Domain(-1.0, 1.0), monotone=DECREASING,
             bounds=(0, sympy.pi)),
    Function("atan", sympy.atan, sympy.atan, np.arctan, "atan({0})", "atan({0})",
             slope=lambda a, v: 1.0 / (1.0 + a * a), monotone=INCREASING, bounds=(-sympy.pi / 2, sympy.pi / 2)),
    Function("atan2", sympy.atan2, sympy.atan2, np.arctan2, "atan2({0}, {1})", "atan2({0}, {1})",
             arity=(2, 2), bounds=(-sympy.pi, sympy.pi)),
    Function("sinh", sympy.sinh, sympy.sinh, np.sinh, "sinh({0})", "sinh({0})",
             slope=lambda a, v: np.cosh(a), monotone=INCREASING, growth=Growth("real", True)),
    Function("cosh", sympy.cosh, sympy.cosh, np.cosh, "cosh({0})", "cosh({0})",
             slope=lambda a, v: np.sinh(a), growth=Growth("real", True)),
    Function("tanh", sympy.tanh, sympy.tanh, np.tanh, "tanh({0})", "tanh({0})",
             slope=lambda a, v: 1.0 - v * v, monotone=INCREASING, bounds=(-1, 1)),
    Function("exp", sympy.exp, sympy.exp, np.exp, "exp({0})", "exp({0})",
             slope=lambda a, v: v, monotone=INCREASING, growth=Growth("real", False)),
    Function("log", sympy.log, sympy.log, np.log, "log({0})", "log({0})",
             slope=lambda a, v: 1.0 / a, domain=Domain(0.0, strict=True), monotone=INCREASING),
    Function("sqrt", sympy.sqrt, None, np.sqrt, "sqrt({0})", "sqrt({0})",
             slope=lambda a, v: 0.5 / v, domain=NONNEGATIVE, monotone=INCREASING),
    Function("abs", sympy.Abs, sympy.Abs, np.abs, "fabs({0})", "abs({0})",
             slope=lambda a, v: np.sign(a), kink=CORNER),
    Function("sign", sympy.sign, sympy.sign, np.sign, "((({0}) > 0) - (({0}) < 0))", "sign({0})",
             slope=lambda a, v: np.zeros_like(a), kink=STEP, bounds=(-1, 1)),
    Function("min", sympy.Min, sympy.Min, _minimum, "fmin({0}, {1})", "min({0}, {1})",
             arity=(2, None), kink=TIE, monotone=EACH_INCREASING),
    Function("max", sympy.Max, sympy.Max, _maximum, "fmax({0}, {1})", "max({0}, {1})",
             arity=(2, None), kink=TIE, monotone=EACH_INCREASING),
    Function("heaviside", _heaviside, sympy.Heaviside, lambda x: np.heaviside(x, 1.0),
             "((({0}) < 0) ? 0.0 : 1.0)", "(if {0} < 0 then 0.0 else 1.0)",
             slope=lambda a, v: np.zeros_like(a), kink=STEP, bounds=(0, 1)),
)})

_BY_NODE: Mapping[type, Function] = MappingProxyType(
    {f.node: f for f in FUNCTIONS.values() if f.node is not None}
)


def function_of(node: sympy.Basic) -> Function | None:
    """The record of the function that built ``node``, or None (a sum, a power, a symbol ...).

    >>> function_of(sympy.Abs(sympy.Symbol("x"))).name, function_of(sympy.Symbol("x"))
    ('abs', None)
    """
    return _BY_NODE.get(type(node))


def nodes(wanted: Callable[[Function], bool]) -> tuple[type, ...]:
    """The sympy node classes of the functions for which ``wanted`` is true, in the table's order.

    >>> nodes(lambda f: f.kink == TIE)
    (Min, Max)
    """
    return tuple(node for node, function in _BY_NODE.items() if wanted(function))


#: The nodes :func:`nonsmooth_points` looks at: the functions with a kink, and piecewise expressions.
_NONSMOOTH_NODES = (*nodes(lambda f: f.kink is not None), sympy.Piecewise)

_CALLED = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)\(")


def called_names(spelling: Callable[[Function], str]) -> frozenset[str]:
    """The names of the functions a target language calls in the spellings ``spelling`` gives.

    >>> sorted(called_names(lambda f: f.c))[:4]
    ['acos', 'asin', 'atan', 'atan2']
    """
    return frozenset(name for f in FUNCTIONS.values() for name in _CALLED.findall(spelling(f)))


# -- where an expression is not smooth -----------------------------------------------------------------

#: The name :func:`nonsmooth_points` gives the conditions of a piecewise expression (which sympy may
#: build, though no model file calls it).
PIECEWISE = "piecewise"

#: Two arguments of ``min`` or ``max`` are at a tie when they differ by at most this, relative.
_TIE_TOLERANCE = 1e-12


@dataclass(frozen=True)
class NonsmoothPoint:
    """Where an expression is not smooth: one call of a function with a kink, or one condition.

    Attributes
    ----------
    node : sympy.Expr
        The call (``sign(v)``), or the piecewise expression.
    function : str
        The function's name in model files, or :data:`PIECEWISE`.
    switching : sympy.Expr
        The switching function: the expression is not smooth where it is 0.
        The argument of a function of one argument; ``a - b`` for two
        arguments ``a``, ``b`` of ``min`` or ``max``; ``lhs - rhs`` of a
        condition of a piecewise expression.
    jumps : bool
        True where the value itself jumps there (``sign``, ``heaviside``, a
        condition of a piecewise expression), False where only the slope does
        (``abs``, ``min``, ``max``).

    Examples
    --------
    >>> v = sympy.Symbol("v", real=True)
    >>> point, = nonsmooth_points([sympy.sign(v - 1)], {v})
    >>> point.function, point.switching, point.jumps, point.at({v: 1.0}), point.at({v: 2.0})
    ('sign', v - 1, True, True, False)
    """

    node: sympy.Expr
    function: str
    switching: sympy.Expr
    jumps: bool

    def at(self, values: Mapping[sympy.Basic, float]) -> bool:
        """True when ``values`` put the switching function at 0 (two tied arguments: to a relative 1e-12)."""
        value = sympy.sympify(self.switching.xreplace(values))
        if not (value.is_number and value.is_real):
            return False
        if FUNCTIONS.get(self.function) is None or FUNCTIONS[self.function].kink != TIE:
            return bool(value == 0)
        scale = max([1.0, *(abs(float(a)) for a in (sympy.sympify(a.xreplace(values)) for a in self.node.args)
                            if a.is_number and a.is_real)])
        return abs(float(value)) <= _TIE_TOLERANCE * scale

    def branch(self, side: str) -> sympy.Expr | None:
        """The smooth expression :attr:`node` equals on one side of the switching point, or None.

        ``side`` is ``"right"`` (the switching function just above 0) or
        ``"left"`` (just below). None for a piecewise condition and for a tie
        of more than two arguments, whose sides are not one expression.

        >>> a, b = sympy.symbols("a b", real=True)
        >>> point, = nonsmooth_points([sympy.Min(a, b)], {a, b})
        >>> point.switching, point.branch("right"), point.branch("left")
        (a - b, b, a)
        """
        above = side == "right"
        function = FUNCTIONS.get(self.function)
        if function is None:
            return None
        if function.kink == TIE:
            if len(self.node.args) != 2:
                return None
            first, second = self.node.args  # the switching function is first - second
            larger, smaller = (first, second) if above else (second, first)
            takes_larger = float(function.numeric(np.float64(1.0), np.float64(0.0))) == 1.0
            return larger if takes_larger else smaller
        unit = 1.0 if above else -1.0
        if function.kink == CORNER and function.slope is not None:  # straight on either side of 0
            slope = float(function.slope(np.float64(unit), function.numeric(np.float64(unit))))
            return function.symbolic(sympy.Integer(0)) + sympy.Integer(round(slope)) * self.switching
        return function.symbolic(sympy.Integer(round(unit)))  # a step: its value on that side

    @property
    def call(self) -> str:
        """The call as a model file writes it: ``"abs(v)"``, ``"heaviside(v)"``."""
        function = FUNCTIONS.get(self.function)
        if function is None:
            return sympy.sstr(self.node)
        return f"{function.name}({', '.join(sympy.sstr(a) for a in function.arguments(self.node))})"

    def describe(self) -> str:
        """The point in words: ``"sign(v - 1), which jumps where v - 1 = 0"``."""
        what = "jumps" if self.jumps else "has a kink"
        return f"{self.call}, which {what} where {sympy.sstr(self.switching)} = 0"


def nonsmooth_points(
    expressions: Iterable[sympy.Expr], variables: Collection[sympy.Basic]
) -> tuple[NonsmoothPoint, ...]:
    """The points where ``expressions`` are not smooth in ``variables``, each once, in a fixed order.

    Every call of a function with a kink (:attr:`Function.kink`) whose
    switching function depends on ``variables`` (states, inputs, loop
    unknowns), and every condition of a piecewise expression that does;
    a call of constants only (``abs(K)`` of a parameter ``K``) is smooth.

    Examples
    --------
    >>> v, K = sympy.symbols("v K", real=True)
    >>> [(p.function, p.switching, p.jumps) for p in
    ...  nonsmooth_points([K * sympy.sign(v) + sympy.Abs(K) * v, sympy.Max(v, 1)], {v})]
    [('sign', v, True), ('max', 1 - v, False)]
    """
    wanted = set(variables)
    found: dict[tuple[sympy.Expr, sympy.Expr], NonsmoothPoint] = {}
    for expression in expressions:
        nodes_ = sorted(expression.atoms(*_NONSMOOTH_NODES), key=sympy.default_sort_key)
        for node in nodes_:
            for point in _points_of(node):
                if point.switching.free_symbols & wanted:
                    found.setdefault((point.node, point.switching), point)
    return tuple(found.values())


def _points_of(node: sympy.Basic) -> list[NonsmoothPoint]:
    if isinstance(node, sympy.Piecewise):
        relations = [r for _, condition in node.args for r in sympy.sympify(condition).atoms(sympy.Rel)]
        return [NonsmoothPoint(node, PIECEWISE, r.lhs - r.rhs, True) for r in relations]
    function = function_of(node)
    assert function is not None and function.kink is not None, "a node of _NONSMOOTH_NODES"
    arguments = function.arguments(node)
    if function.kink == TIE:
        return [NonsmoothPoint(node, function.name, a - b, False)
                for i, a in enumerate(arguments) for b in arguments[i + 1:]]
    return [NonsmoothPoint(node, function.name, arguments[0], function.jumps)]


# -- slopes where a derivative has no value ----------------------------------------------------------
# At a kink, or where a derivative is infinite (sqrt(abs(v)) at v = 0), a slope is taken as a
# difference quotient over a step relative to the point. A central quotient is exact to the
# second order and wants a step near the cube root of the rounding error (about 6e-6); a forward
# one is exact to the first order and wants one near its square root (about 1.5e-8).

#: The relative step of a central difference quotient.
CENTRAL_STEP = 1e-6
#: The relative step of a forward difference quotient.
FORWARD_STEP = 1e-7

T = TypeVar("T")


def difference_step(x: Any, relative: float = CENTRAL_STEP) -> Any:
    """The step of a difference quotient at ``x``: ``relative * (1 + |x|)``.

    Relative to ``x`` for a large ``x``, absolute near 0; ``x`` may be a
    number, a numpy array or a sympy expression.

    >>> difference_step(2.0), difference_step(sympy.Symbol("v"))
    (3e-06, 1.0e-6*Abs(v) + 1.0e-6)
    """
    return relative * (1 + abs(x))


class Quotient(NamedTuple):
    """A difference quotient and the side it was taken on: ``"central"``, ``"forward"`` or ``"backward"``."""

    slope: Any
    side: str


def difference_quotient(ahead: T | None, centre: T | None, behind: T | None, step: Any) -> Quotient | None:
    """The slope from the values a ``step`` ahead of a point, at it and a ``step`` behind it.

    A value is None where the function is not defined. With the value at
    the point, the quotient is central where the values on both sides are
    given, forward or backward where only one side's is; it is None without
    the value at the point or on either side. The values may be numbers,
    numpy arrays or sympy expressions.

    Examples
    --------
    >>> difference_quotient(4.0, 1.0, 0.0, 1.0)
    Quotient(slope=2.0, side='central')
    >>> difference_quotient(4.0, 1.0, None, 1.0)
    Quotient(slope=3.0, side='forward')
    >>> difference_quotient(None, 1.0, 0.0, 1.0)
    Quotient(slope=1.0, side='backward')
    >>> difference_quotient(4.0, None, 0.0, 1.0) is None
    True
    """
    if centre is None:
        return None
    if ahead is not None and behind is not None:
        return Quotient((ahead - behind) / (2 * step), "central")  # type: ignore[operator]
    if ahead is not None:
        return Quotient((ahead - centre) / step, "forward")  # type: ignore[operator]
    if behind is not None:
        return Quotient((centre - behind) / step, "backward")  # type: ignore[operator]
    return None
