"""The tape: every row of the state equations at once, in a few numpy calls, with forward slopes."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence, Set
from dataclasses import dataclass
from typing import Any

import numpy as np
import sympy

from ..derive.equations import StateEquations
from ..expr import TIME
from ..functions import FUNCTIONS
from .once import PerEquations
from .values import finite_float

__all__ = ["TAPE_STATES", "TapeFunctions", "affine_by_tape", "tape_linearization", "tape_of"]

# -- the tape: every row at once, in a few numpy calls ---------------------------------------------
# lambdify prints one Python expression per row: a model of a thousand storages becomes some ten
# thousand scalar operations, slow to print and compile and slow to run. A tape holds every distinct
# subexpression of all the rows once (sympy's expressions are hashable: equal subtrees are one
# node) and groups the operations by depth and kind, so that each group is one numpy call over all
# its nodes. The same groups carry derivatives forward, one column of seeds per colour of the
# Jacobian's columns (no two columns of a colour share a row), which gives the sparse Jacobian.
# Expressions with anything else than sums, products, powers and the functions below are compiled
# by lambdify as before.

_ADD, _MUL, _POWER, _VARIABLE_POWER = "add", "mul", "pow", "variable pow"
_CONSTANT, _AFFINE, _NONLINEAR = 0, 1, 2  # how a node depends on the variables


@dataclass(frozen=True)
class _Unary:
    """A function of one argument: its numpy value and its slope from the argument and the value."""

    value: Callable[[np.ndarray], np.ndarray]
    slope: Callable[[np.ndarray, np.ndarray], np.ndarray]


_X = sympy.Symbol("x", real=True)
#: The functions of the function table whose nodes hold one argument, with their numpy values and
#: slopes (a step ``Heaviside(x, 1)`` holds its value at 0 too: it is left to lambdify).
_UNARIES: dict[type, _Unary] = {
    f.node: _Unary(f.numeric, f.slope)
    for f in FUNCTIONS.values()
    if f.node is not None and f.slope is not None and len(f.symbolic(_X).args) == 1
}


class _UnsupportedError(Exception):
    """An expression the tape does not hold: the model is lambdified instead."""


class _Graph:
    """The distinct subexpressions of some expressions, as numbered nodes.

    The first nodes are the leaves given (time, states, inputs, parameters);
    numbers follow as they are met. Sums and products of many terms become
    balanced trees of two-argument operations.
    """

    def __init__(self, leaves: Sequence[sympy.Symbol], variables: Set[sympy.Symbol]) -> None:
        self.slots: dict[sympy.Basic, int] = {}
        self.kinds: list[Any] = []
        self.arguments: list[tuple[int, ...]] = []
        self.levels: list[int] = []
        self.depends: list[frozenset[int]] = []
        self.linearity: list[int] = []
        self.numbers: dict[int, float] = {}
        for leaf in leaves:
            slot = self._append(None, (), 0, frozenset(), _CONSTANT)
            self.slots[leaf] = slot
            if leaf in variables:
                self.depends[slot] = frozenset((slot,))
                self.linearity[slot] = _AFFINE

    def _append(self, kind: Any, arguments: tuple[int, ...], level: int, depends: frozenset[int],
                linearity: int) -> int:
        self.kinds.append(kind)
        self.arguments.append(arguments)
        self.levels.append(level)
        self.depends.append(depends)
        self.linearity.append(linearity)
        return len(self.kinds) - 1

    def node(self, expression: sympy.Basic) -> int:
        """The slot of ``expression``, adding it (and its parts) when new."""
        slot = self.slots.get(expression)
        if slot is None:
            slot = self._build(expression)
            self.slots[expression] = slot
        return slot

    def _build(self, expression: sympy.Basic) -> int:
        if expression.is_Number or expression.is_NumberSymbol:
            number = finite_float(expression)
            if number is None:
                raise _UnsupportedError(expression)
            slot = self._append(None, (), 0, frozenset(), _CONSTANT)
            self.numbers[slot] = number
            return slot
        if isinstance(expression, (sympy.Add, sympy.Mul)):
            kind = _ADD if isinstance(expression, sympy.Add) else _MUL
            return self._fold(kind, [self.node(a) for a in expression.args])
        if isinstance(expression, sympy.Pow):
            base, exponent = (self.node(a) for a in expression.args)
            kind = _VARIABLE_POWER if self.depends[exponent] else _POWER
            return self._operation(kind, (base, exponent))
        unary = _UNARIES.get(type(expression))
        if unary is not None and len(expression.args) == 1:
            return self._operation(unary, (self.node(expression.args[0]),))
        raise _UnsupportedError(expression)  # a symbol not among the leaves, or another function

    def _fold(self, kind: str, slots: list[int]) -> int:
        while len(slots) > 1:  # pairwise, so that a long sum stays shallow
            paired = [self._operation(kind, (a, b)) for a, b in zip(slots[::2], slots[1::2])]
            slots = paired + slots[len(paired) * 2:]
        return slots[0]

    def _operation(self, kind: Any, arguments: tuple[int, ...]) -> int:
        first, second = arguments[0], arguments[-1]  # one argument: the same twice
        levels, depends, linearity = self.levels, self.depends, self.linearity
        level = 1 + max(levels[first], levels[second])
        below = depends[first] | depends[second]
        return self._append(kind, arguments, level, below,
                            self._linearity_of(kind, linearity[first], linearity[second]))

    @staticmethod
    def _linearity_of(kind: Any, first: int, second: int) -> int:
        if first == second == _CONSTANT:
            return _CONSTANT
        if kind is _ADD:
            return max(first, second)
        if kind is _MUL:
            return max(first, second) if min(first, second) == _CONSTANT else _NONLINEAR
        return _NONLINEAR  # a function of a variable: sign too, whose slope is 0 but which jumps


class _Program:
    """The operations that some roots of a graph need, grouped for numpy, and their derivatives."""

    def __init__(self, graph: _Graph, roots: Sequence[int]) -> None:
        needed = self._needed(graph, roots)
        grouped: dict[tuple[int, Any], list[tuple[int, ...]]] = {}
        for slot in sorted(needed):
            kind = graph.kinds[slot]
            if kind is not None:
                grouped.setdefault((graph.levels[slot], id(kind)), []).append((slot, *graph.arguments[slot]))
        self.size = len(graph.kinds)
        self.roots = np.array(roots, dtype=int)
        self.groups: list[tuple[Any, np.ndarray, np.ndarray, np.ndarray]] = []
        for _, rows in sorted(grouped.items(), key=lambda item: item[0][0]):  # by level, stably
            table = np.array(rows, dtype=int)
            kind = graph.kinds[rows[0][0]]
            second = table[:, 2] if table.shape[1] > 2 else table[:, 1]  # a function's second is its first
            self.groups.append((kind, table[:, 0], table[:, 1], second))

    @staticmethod
    def _needed(graph: _Graph, roots: Sequence[int]) -> set[int]:
        needed: set[int] = set()
        stack = list(roots)
        while stack:
            slot = stack.pop()
            if slot not in needed:
                needed.add(slot)
                stack.extend(graph.arguments[slot])
        return needed

    def values(self, v: np.ndarray) -> np.ndarray:
        """Fill the nodes of ``v`` (leaves set) in place, group by group; returns ``v``."""
        for kind, out, a, b in self.groups:
            if kind is _ADD:
                v[out] = v[a] + v[b]
            elif kind is _MUL:
                v[out] = v[a] * v[b]
            elif kind is _POWER or kind is _VARIABLE_POWER:
                v[out] = np.power(v[a], v[b])
            else:
                v[out] = kind.value(v[a])
        return v

    def tangents(self, v: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Carry the seeds ``t`` (one row per node, one column per direction) forward, in place."""
        for kind, out, a, b in self.groups:
            if kind is _ADD:
                t[out] = t[a] + t[b]
            elif kind is _MUL:
                t[out] = t[a] * v[b][:, None] + t[b] * v[a][:, None]
            elif kind is _POWER:
                e = v[b]
                slope = np.where(e == 0.0, 0.0, e * np.power(v[a], e - 1.0))
                t[out] = slope[:, None] * t[a]
            elif kind is _VARIABLE_POWER:  # d(a^b) = a^b (b' log a + b a'/a)
                t[out] = v[out][:, None] * (t[b] * np.log(v[a])[:, None] + (v[b] / v[a])[:, None] * t[a])
            else:
                t[out] = kind.slope(v[a], v[out])[:, None] * t[a]
        return t


_SEED_BUDGET = 4_000_000  # nodes times directions carried forward at once

#: From this many states on, :func:`numeric_model` compiles on the tape. Below it, lambdify's
#: straight-line code is two to three times quicker per call (the tilt mechanism's right-hand
#: side: about 24 us against 62 us), and its compile time is still small.
TAPE_STATES = 64


class _SparseDerivative:
    """``d(roots)/d(columns)`` of a program, its pattern from the graph and its columns coloured."""

    def __init__(self, graph: _Graph, program: _Program, columns: Sequence[int]) -> None:
        index = {slot: j for j, slot in enumerate(columns)}
        rows, cols = [], []
        for i, root in enumerate(program.roots.tolist()):
            for slot in sorted(graph.depends[root] & index.keys(), key=index.__getitem__):
                rows.append(i)
                cols.append(index[slot])
        self.program = program
        self.shape = (len(program.roots), len(columns))
        self.rows, self.cols = np.array(rows, dtype=int), np.array(cols, dtype=int)
        self.columns = np.array(columns, dtype=int)
        self.colours = _colour_columns(rows, cols, len(columns))
        self.count = int(self.colours.max(initial=-1)) + 1

    def __call__(self, v: np.ndarray) -> Any:
        """The derivative as a scipy.sparse CSR matrix, at the node values ``v``."""
        from scipy.sparse import csr_matrix

        data = np.empty(self.rows.size)
        block = max(1, _SEED_BUDGET // max(1, self.program.size))
        with np.errstate(all="ignore"):  # a kink's 0 * inf: the caller sees the NaN and copes
            for first in range(0, self.count, block):
                data = self._block(v, first, min(self.count, first + block), data)
        return csr_matrix((data, (self.rows, self.cols)), shape=self.shape)

    def _block(self, v: np.ndarray, first: int, last: int, data: np.ndarray) -> np.ndarray:
        seeds = np.zeros((self.program.size, last - first))
        chosen = (self.colours >= first) & (self.colours < last)
        seeds[self.columns[chosen], self.colours[chosen] - first] = 1.0
        tangents = self.program.tangents(v, seeds)
        entries = (self.colours[self.cols] >= first) & (self.colours[self.cols] < last)
        data[entries] = tangents[self.program.roots[self.rows[entries]], self.colours[self.cols[entries]] - first]
        return data


def _colour_columns(rows: Sequence[int], cols: Sequence[int], count: int) -> np.ndarray:
    """A colour per column, greedily, so that no two columns of one colour share a row."""
    by_row: dict[int, list[int]] = {}
    by_col: dict[int, list[int]] = {}
    for i, j in zip(rows, cols):
        by_row.setdefault(i, []).append(j)
        by_col.setdefault(j, []).append(i)
    colours = np.full(count, -1, dtype=int)
    for j in range(count):
        taken = {colours[k] for i in by_col.get(j, ()) for k in by_row[i]}
        colour = 0
        while colour in taken:
            colour += 1
        colours[j] = colour
    return colours


class _Tape:
    """The rates and outputs of ``eqs`` on one graph, with the parameters as leaves.

    Leaves: the time, the states, the inputs (with the input derivatives),
    then the parameters. Raises _UnsupportedError for expressions it cannot hold.
    """

    def __init__(self, eqs: StateEquations) -> None:
        self.xs = list(eqs.state_symbols)
        self.us = [*eqs.input_symbols, *eqs.derivative_symbols]
        self.ps = list(eqs.parameters)
        leaves = [TIME, *self.xs, *self.us, *self.ps]
        if len(set(leaves)) != len(leaves):
            raise _UnsupportedError("a symbol is two leaves")
        self.graph = _Graph(leaves, {TIME, *self.xs, *self.us})
        self.rhs = [self.graph.node(e) for e in eqs.rhs]
        self.outputs = [self.graph.node(e) for e in eqs.output_rhs]
        self.n, self.m = len(self.xs), len(self.us)
        self._programs: dict[str, _Program] = {}
        self._derivatives: dict[str, _SparseDerivative] = {}

    def program(self, which: str) -> _Program:
        """The program of the rates (``"rhs"``), the outputs, or ``"both"``."""
        if which not in self._programs:
            roots = {"rhs": self.rhs, "outputs": self.outputs, "both": self.rhs + self.outputs}[which]
            self._programs[which] = _Program(self.graph, roots)
        return self._programs[which]

    def derivative(self, which: str) -> _SparseDerivative:
        """``d(rhs)/dx`` (``"rhs"``), or ``d(rhs, outputs)/d(x, u)`` (``"both"``)."""
        if which not in self._derivatives:
            columns = range(1, 1 + self.n) if which == "rhs" else range(1, 1 + self.n + self.m)
            self._derivatives[which] = _SparseDerivative(self.graph, self.program(which), list(columns))
        return self._derivatives[which]

    def template(self, parameters: Mapping[sympy.Symbol, float]) -> np.ndarray:
        """The node values with the numbers and ``parameters`` filled in (a missing one is NaN)."""
        v = np.full(len(self.graph.kinds), np.nan)
        for slot, number in self.graph.numbers.items():
            v[slot] = number
        first = 1 + self.n + self.m
        v[first:first + len(self.ps)] = [parameters.get(p, np.nan) for p in self.ps]
        return v

    def affine(self) -> bool:
        """Whether every rate and output is affine in the states and inputs with constant coefficients
        and no time."""
        roots = self.rhs + self.outputs
        if any(0 in self.graph.depends[r] for r in roots):  # the time is leaf 0
            return False
        return max((self.graph.linearity[r] for r in roots), default=_CONSTANT) <= _AFFINE


class TapeFunctions:
    """The rates, outputs and sparse Jacobian of a tape at parameter values, as ``f(t, x, u)``."""

    def __init__(self, tape: _Tape, parameters: Mapping[sympy.Symbol, float]) -> None:
        self.tape = tape
        self.base = tape.template(parameters)
        self.rhs_program, self.output_program = tape.program("rhs"), tape.program("outputs")
        self.jacobian_of = tape.derivative("rhs")

    def leaves(self, time: float, state: np.ndarray, inputs: np.ndarray | None) -> np.ndarray:
        v = self.base.copy()
        n, m = self.tape.n, self.tape.m
        v[0] = time
        v[1:1 + n] = np.asarray(state, dtype=float).reshape(-1)
        v[1 + n:1 + n + m] = 0.0 if inputs is None else np.asarray(inputs, dtype=float).reshape(-1)[:m]
        return v

    def rhs(self, time: float, state: np.ndarray, inputs: np.ndarray | None = None) -> np.ndarray:
        program = self.rhs_program
        return program.values(self.leaves(time, state, inputs))[program.roots]

    def output(self, time: float, state: np.ndarray, inputs: np.ndarray | None = None) -> np.ndarray:
        program = self.output_program
        return program.values(self.leaves(time, state, inputs))[program.roots]

    def sparse_jacobian(self, time: float, state: np.ndarray, inputs: np.ndarray | None = None) -> Any:
        """``d(rhs)/dx`` as a scipy.sparse CSR matrix."""
        v = self.rhs_program.values(self.leaves(time, state, inputs))
        return self.jacobian_of(v)

    def jacobian(self, time: float, state: np.ndarray, inputs: np.ndarray | None = None) -> np.ndarray:
        """``d(rhs)/dx`` as a dense array (its :attr:`sparse` is the CSR one)."""
        return np.asarray(self.sparse_jacobian(time, state, inputs).toarray())


_TAPES: PerEquations[_Tape | None] = PerEquations()


def tape_of(eqs: StateEquations) -> _Tape | None:
    """The tape of ``eqs``, built once per equations and process; None if it cannot hold them."""
    return _TAPES.get(eqs, lambda: _built(eqs))


def _built(eqs: StateEquations) -> _Tape | None:
    if eqs.algebraic:
        return None
    try:
        return _Tape(eqs)
    except _UnsupportedError:
        return None


def affine_by_tape(eqs: StateEquations) -> bool | None:
    """Whether the rates and outputs are affine in the states and inputs with constant coefficients
    (no time), read from the tape; None when there is no tape (an algebraic loop, a function it
    does not hold)."""
    tape = tape_of(eqs)
    return None if tape is None else tape.affine()


def tape_linearization(
    eqs: StateEquations, values: Mapping[sympy.Symbol, float]
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
    """``A, B, C, D`` and the rates and outputs at the zero state and inputs, from the tape.

    The derivatives are by the inputs and their derivatives (the columns of
    ``B`` and ``D``). None when there is no tape or a value is not finite.
    """
    tape = tape_of(eqs)
    if tape is None:
        return None
    program = tape.program("both")
    v = tape.template(values)
    v[: 1 + tape.n + tape.m] = 0.0
    with np.errstate(all="ignore"):
        program.values(v)
    derivative = tape.derivative("both")(v).toarray()
    rates = v[program.roots]
    if not (np.all(np.isfinite(derivative)) and np.all(np.isfinite(rates))):
        return None
    n = tape.n
    a, b = derivative[:n, :n], derivative[:n, n:]
    c, d = derivative[n:, :n], derivative[n:, n:]
    return a, b, c, d, rates[:n], rates[n:n + len(tape.outputs)]


