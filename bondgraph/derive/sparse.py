"""The sparse algebra of the substitution: A, B, C, D of large linear models without sympy.

For a model whose laws are linear and whose parameters all have numbers, the
same ordered causal substitution as the symbolic derivation
(:mod:`bondgraph.derive.core`) runs on sparse linear forms (variable ->
coefficient), and the matrices come out as ``scipy.sparse`` arrays.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from enum import Enum
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from ..elements import Element
from ..errors import ModelError, ParameterError
from ..expr import TIME
from ..linear import LinearSystem
from ..model import BondGraph
from .causality import Causality
from .core import check_coordinates, singular, substitute_choosing
from .symbols import SymbolTable, coenergy_name

if TYPE_CHECKING:
    import scipy.sparse as sp

__all__ = ["LinearForm", "Record", "Role", "SparseAlgebra", "sparse_linearize"]

_PLAIN_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")


class Role(Enum):
    """What a variable of a linear form stands for."""

    CONSTANT = "constant term"
    STATE = "state"
    INPUT = "input"
    RATE = "unknown time derivative of a state"
    INPUT_RATE = "time derivative of an input"
    UNKNOWN = "loop unknown"


class Record(NamedTuple):
    """A variable of the linear forms: its role and what it names (a state, input or bond variable)."""

    role: Role
    name: object = None


class LinearForm(dict):
    """``sum(coefficient * variable)``: variable id -> coefficient.

    The ids number the :class:`Record` of one :class:`SparseAlgebra` (see
    :meth:`SparseAlgebra.variable`); id 0 is the constant term.
    """

    __slots__ = ()

    def __add__(self, other: object) -> LinearForm:
        out = LinearForm(self)
        for key, value in _form(other).items():
            out[key] = out.get(key, 0.0) + value
        return out

    __radd__ = __add__

    def __sub__(self, other: object) -> LinearForm:
        return self + (-_form(other))

    def __rsub__(self, other: object) -> LinearForm:
        return _form(other) + (-self)

    def __neg__(self) -> LinearForm:
        return LinearForm({k: -v for k, v in self.items()})

    def __mul__(self, other: object) -> LinearForm:
        factor = _scalar(other)
        return LinearForm({k: v * factor for k, v in self.items()})

    __rmul__ = __mul__

    def __truediv__(self, other: object) -> LinearForm:
        return self * (1.0 / _scalar(other))


def _scalar(value: object) -> float:
    if isinstance(value, (int, float, np.floating)):
        return float(value)
    raise _NotLinearError(f"expected a numeric factor, found {value!r}")


CONSTANT = 0


def _form(value: object) -> LinearForm:
    if isinstance(value, LinearForm):
        return value
    return LinearForm({CONSTANT: _scalar(value)}) if _scalar(value) else LinearForm()


class _NotLinearError(Exception):
    pass


class SparseAlgebra:
    """Values as sparse linear forms with numeric coefficients."""

    def __init__(self, model: BondGraph, states: Sequence[str]) -> None:
        self.table = SymbolTable.of(model, list(states), symbolic=False)
        self.state_names = set(states)
        self._numbers: dict[str, float] = {}
        self.input_rates: dict[str, None] = {}
        self.records: list[Record] = [Record(Role.CONSTANT)]
        self._ids: dict[Record, int] = {Record(Role.CONSTANT): CONSTANT}
        for name in states:
            self.variable(Role.STATE, name)
        for name in self.table.inputs:
            self.variable(Role.INPUT, name)

    def variable(self, role: Role, name: object) -> int:
        """The id of the variable ``(role, name)`` in linear forms."""
        record = Record(role, name)
        found = self._ids.get(record)
        if found is None:
            found = self._ids[record] = len(self.records)
            self.records.append(record)
        return found

    def _names(self, value: LinearForm, *roles: Role) -> list:
        records = self.records
        return [records[k].name for k in value if records[k].role in roles]

    def zero(self) -> LinearForm:
        return LinearForm()

    def total(self, terms: list[LinearForm]) -> LinearForm:
        out = LinearForm()
        for term in terms:
            for key, value in term.items():
                out[key] = out.get(key, 0.0) + value
        return out

    def parameter(self, element: Element) -> float:
        if element.name in self._numbers:
            return self._numbers[element.name]
        raw = element.parameter
        if isinstance(raw, str) and _PLAIN_NUMBER.fullmatch(raw.strip()) and math.isfinite(float(raw)):
            raw = float(raw)
        if isinstance(raw, (int, float)):
            self._numbers[element.name] = _positive(element, float(raw))
            return float(raw)
        value = self.table.value_of(element)
        if value is None:
            raise ModelError(f"element {element.name!r} ({element.kind}): expected a value, found none")
        if value.has(TIME) or any(
            s.name in self.state_names or s.name in self.table.inputs for s in value.free_symbols
        ):
            raise _NotLinearError(f"element {element.name!r} has a value that changes with time, states or inputs")
        known = {s: self.table.values.get(s) for s in value.free_symbols}
        missing = sorted(str(s) for s, v in known.items() if v is None)
        if missing:
            raise ParameterError(f"element {element.name!r}: no numeric value for {', '.join(missing)}", missing)
        number = complex(value.xreplace(known).evalf()) if value.xreplace(known).is_number else math.nan
        if number.imag != 0.0 or not math.isfinite(number.real):
            raise ParameterError(
                f"element {element.name!r} ({element.kind}): its value {raw!r} is not a finite number "
                "with these parameters",
                [element.name],
            )
        self._numbers[element.name] = _positive(element, number.real)
        return self._numbers[element.name]

    def source(self, element: Element) -> LinearForm:
        if element.input is not None:
            return LinearForm({self.variable(Role.INPUT, element.input): 1.0})
        return _form(self.parameter(element))

    def state(self, name: str) -> LinearForm:
        return LinearForm({self.variable(Role.STATE, name): 1.0})

    def apply(self, element: Element, law_field: str, argument: Any) -> LinearForm:
        raise _NotLinearError(f"element {element.name!r} has a nonlinear law")

    apply_inverse = apply

    def rate(self, state: str) -> LinearForm:
        return LinearForm({self.variable(Role.RATE, state): 1.0})

    def rates_in(self, value: LinearForm) -> set[str]:
        return set(self._names(value, Role.RATE))

    def time_derivative(self, value: LinearForm) -> LinearForm:
        out = LinearForm()
        for key, coefficient in value.items():
            role, name = self.records[key]
            if role is Role.STATE:
                out[self.variable(Role.RATE, name)] = coefficient
            elif role is Role.INPUT:
                self.input_rates.setdefault(str(name), None)
                out[self.variable(Role.INPUT_RATE, name)] = coefficient
        return out

    def has_derivatives(self, value: LinearForm) -> bool:
        return bool(self._names(value, Role.RATE, Role.INPUT_RATE))

    def has_unknowns(self, value: LinearForm) -> bool:
        return bool(self._names(value, Role.UNKNOWN))

    def inputs_in(self, value: LinearForm) -> tuple[str, ...]:
        return tuple(self._names(value, Role.INPUT))

    def states_in(self, value: LinearForm) -> set[str]:
        return {str(n) for n in self._names(value, Role.STATE)}

    def unknown(self, variable: object) -> LinearForm:
        return LinearForm({self.variable(Role.UNKNOWN, variable): 1.0})

    def substitute(self, value: LinearForm, pairs: Sequence[tuple[LinearForm, LinearForm]]) -> LinearForm:
        out = LinearForm(value)
        for unknown, solution in pairs:
            coefficient = out.pop(_key(unknown), 0.0)
            if coefficient:
                out = out + solution * coefficient
        return out

    def combine(self, text: str, expression: Any, values: Mapping[Any, LinearForm]) -> LinearForm:
        """A linear output expression over the bond variables, states, inputs and numeric parameters."""
        import sympy

        def walk(node: sympy.Basic) -> LinearForm:
            if node in values:
                return values[node]
            if node.is_Number:
                return _form(float(node))
            if node.is_Symbol:
                if node.name in self.state_names:
                    return self.state(node.name)
                if node.name in self.table.inputs:
                    return LinearForm({self.variable(Role.INPUT, node.name): 1.0})
                value = self.table.values.get(self.table.parameter(node.name))
                if value is not None:
                    return _form(value)
            if node.is_Add:
                return self.total([walk(arg) for arg in node.args])
            if node.is_Mul:
                forms = [walk(arg) for arg in node.args]
                varying = [f for f in forms if set(f) - {CONSTANT}]
                if len(varying) > 1:
                    return _nonlinear(text)
                product = varying[0] if varying else _form(1.0)
                for factor in (f for f in forms if not set(f) - {CONSTANT}):
                    product = product * factor.get(CONSTANT, 0.0)
                return product
            return _nonlinear(text)

        return walk(expression)

    def settle(self, value: LinearForm) -> LinearForm:
        """Without coefficients that are zero to rounding, relative to the largest."""
        top = max((abs(c) for c in value.values()), default=0.0)
        return LinearForm({k: c for k, c in value.items() if abs(c) > 1e-12 * top})

    def solve_linear(
        self, residuals: list[LinearForm], unknowns: list[LinearForm], names: list[str], what: str
    ) -> tuple[list[LinearForm], np.ndarray]:
        keys = [_key(u) for u in unknowns]
        chosen = set(keys)
        matrix = np.array([[r.get(k, 0.0) for k in keys] for r in residuals])
        rests = [LinearForm({k: v for k, v in r.items() if k not in chosen}) for r in residuals]
        scale = max(1.0, float(np.abs(matrix).max(initial=0.0)))
        if np.linalg.matrix_rank(matrix, tol=1e-12 * scale * len(keys)) < len(keys):
            raise singular(what, names)
        inverse = np.linalg.inv(matrix)
        solution = [
            self.total([rests[j] * (-inverse[i, j]) for j in range(len(keys)) if inverse[i, j]])
            for i in range(len(keys))
        ]
        return solution, matrix

    def solve_nonlinear(
        self, residuals: list[LinearForm], unknowns: list[LinearForm], names: list[str]
    ) -> tuple[list[LinearForm], bool]:
        raise _NotLinearError(f"the algebraic loop in {', '.join(names)} is nonlinear")


def _positive(element: Element, value: float) -> float:
    """A storage's or resistor's parameter, refused when it cannot be one (see below)."""
    if element.spec.is_storage and not value > 0.0:
        raise ParameterError(
            f"element {element.name!r} ({element.kind}): expected a positive value, found {value:g}",
            [element.name],
        )
    if element.spec.is_resistor and not value >= 0.0:
        raise ParameterError(
            f"element {element.name!r} ({element.kind}): expected a resistance of 0 or more, found {value:g} "
            "(write an active element as a law, e.g. law: \"-R*f\")",
            [element.name],
        )
    return value


def _nonlinear(text: str) -> LinearForm:
    raise _NotLinearError(f"output {text!r} is not a linear combination with numeric coefficients")


def _key(unknown: LinearForm) -> object:
    (key,) = unknown
    return key


def sparse_linearize(
    bg: BondGraph,
    outputs: Sequence[str] | None = None,
    causality: Causality | None = None,
    *,
    coordinates: str = "energy",
    dense: bool = False,
) -> LinearSystem:
    """``A, B, C, D`` of a linear model with numeric values, without sympy.

    Parameters
    ----------
    bg : BondGraph
    outputs, causality, coordinates
        As for :func:`bondgraph.derive_equations`.
    dense : bool
        Return numpy arrays instead of ``scipy.sparse`` arrays.

    Raises
    ------
    ModelError
        If the model has nonlinear laws or modulated elements (use
        :func:`bondgraph.derive_equations` and ``linearize`` for those).
    ParameterError
        If a parameter has no numeric value.

    Examples
    --------
    >>> from bondgraph import BondGraph, sparse_linearize
    >>> bg = BondGraph().add("V", "Se", input="u").add("J", "1")
    >>> _ = bg.add("R1", "R", value=2.0).add("L1", "I", value=0.5)
    >>> for a, b in [("V", "J"), ("J", "R1"), ("J", "L1")]:
    ...     _ = bg.connect(a, b)
    >>> sparse_linearize(bg, dense=True).A
    array([[-4.]])
    """
    check_coordinates(coordinates)
    for element in bg.elements:
        if element.spec.modulated and element.spec.is_two_port:
            raise ModelError(
                f"element {element.name!r} ({element.kind}) is modulated: the sparse numeric path is "
                "for linear models; use derive_equations(...).linearize(at=...)"
            )
    model = bg.validate().snapshot()
    wanted = list(outputs) if outputs is not None else list(model.outputs)
    try:
        causality, chosen, found, _ = substitute_choosing(
            model, causality, wanted, lambda states: SparseAlgebra(model, states)
        )
        assert isinstance(chosen, SparseAlgebra)
        algebra = chosen
        states = list(found.states)
        scale = _coenergy_scale(model, algebra, states) if coordinates == "coenergy" else np.ones(len(states))
    except _NotLinearError as error:
        raise ModelError(
            f"model {model.name!r}: the sparse numeric path is for linear models ({error}); "
            "use derive_equations(...).linearize(at=...)"
        ) from None
    names = _coenergy_names(model, states) if coordinates == "coenergy" else states
    inputs = list(algebra.table.inputs)
    present = {key for form in (*found.rates, *found.outputs) for key in form}
    derivative_inputs = [
        n for n in inputs if n in algebra.input_rates and algebra.variable(Role.INPUT_RATE, n) in present
    ]
    columns = {algebra.variable(Role.INPUT, n): j for j, n in enumerate(inputs)}
    columns.update({algebra.variable(Role.INPUT_RATE, n): len(inputs) + j for j, n in enumerate(derivative_inputs)})
    index = {algebra.variable(Role.STATE, n): i for i, n in enumerate(states)}
    a, b = _matrices(found.rates, index, columns, scale, scale_rows=True)
    c, d = _matrices(found.outputs, index, columns, scale, scale_rows=False)
    if dense:
        a, b, c, d = (m.toarray() for m in (a, b, c, d))
    return LinearSystem(
        A=a, B=b, C=c, D=d,
        states=tuple(names),
        inputs=tuple(inputs) + tuple(f"{n}'" for n in derivative_inputs),
        outputs=tuple(wanted),
        name=model.name,
    )


def _coenergy_scale(model: BondGraph, algebra: SparseAlgebra, states: list[str]) -> np.ndarray:
    aux = {a.name for a in model.aux_states}
    scale = np.ones(len(states))
    for i, name in enumerate(states):
        if name not in aux:
            scale[i] = algebra.parameter(model.element(name.rsplit(".", 1)[0]))
    return scale


def _coenergy_names(model: BondGraph, states: list[str]) -> list[str]:
    aux = {a.name for a in model.aux_states}
    return [name if name in aux else coenergy_name(model.element(name.rsplit(".", 1)[0])) for name in states]


def _matrices(
    forms: Sequence[LinearForm],
    index: Mapping[int, int],
    columns: Mapping[int, int],
    scale: np.ndarray,
    scale_rows: bool,
) -> tuple[sp.csr_array, sp.csr_array]:
    import scipy.sparse as sp

    rows_x, cols_x, vals_x, rows_u, cols_u, vals_u = [], [], [], [], [], []
    for i, form in enumerate(forms):
        row_scale = 1.0 / scale[i] if scale_rows else 1.0
        for key, value in form.items():
            if value == 0.0:
                continue
            j = index.get(key)
            if j is not None:
                rows_x.append(i)
                cols_x.append(j)
                vals_x.append(value * scale[j] * row_scale)
            elif key in columns:
                rows_u.append(i)
                cols_u.append(columns[key])
                vals_u.append(value * row_scale)
    k = len(forms)
    x = sp.csr_array((vals_x, (rows_x, cols_x)), shape=(k, len(index)))
    u = sp.csr_array((vals_u, (rows_u, cols_u)), shape=(k, len(columns)))
    return x, u
