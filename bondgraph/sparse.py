"""A numeric path for large linear models: A, B, C, D straight from the causal graph.

For a model whose laws are linear and whose parameters all have numbers, the
same ordered causal substitution as :mod:`bondgraph.equations` is carried out
on sparse linear forms (variable -> coefficient) instead of sympy
expressions, and the matrices come out as ``scipy.sparse`` arrays. Algebraic
loops and dependent storages are solved over their own variables only.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

from .causality import Causality
from .elements import Element
from .equations import DependentStorage, Node, _Deriver, singular
from .errors import ModelError, ParameterError
from .expr import TIME
from .model import BondGraph
from .numeric import LinearSystem
from .symbols import SymbolTable, coenergy_name, state_name

if TYPE_CHECKING:
    import scipy.sparse as sp

__all__ = ["sparse_linearize", "LinearForm"]

CONSTANT = -1


class LinearForm(dict):
    """``sum(coefficient * variable)``: variable index -> coefficient."""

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


def _form(value: object) -> LinearForm:
    if isinstance(value, LinearForm):
        return value
    return LinearForm({CONSTANT: _scalar(value)}) if _scalar(value) else LinearForm()


class _NotLinearError(Exception):
    pass


class _SparseDeriver(_Deriver):
    """The causal substitution of :class:`_Deriver`, on numeric linear forms."""

    def __init__(self, bg: BondGraph, causality: Causality, table: SymbolTable) -> None:
        super().__init__(bg, causality, table)
        self.n = len(table.states)
        self.m = len(table.inputs)
        self.input_index = {name: self.n + j for j, name in enumerate(table.inputs)}
        self.next_unknown = 10 * (self.n + self.m) + 10
        self._numbers: dict[str, float] = {}
        self._indices = {name: i for i, name in enumerate(self.state_names)}

    def zero(self) -> LinearForm:
        return LinearForm()

    def total(self, terms: list) -> LinearForm:
        out: LinearForm = LinearForm()
        for term in terms:
            for key, value in term.items():
                out[key] = out.get(key, 0.0) + value
        return out

    def param(self, element: Element) -> float:
        if element.name in self._numbers:
            return self._numbers[element.name]
        raw = element.modulus if element.kind in ("MTF", "MGY") else element.value
        if isinstance(raw, (int, float)):
            self._numbers[element.name] = float(raw)
            return float(raw)
        value = super().param(element)
        if value.has(TIME) or any(
            s.name in self._indices or s.name in self.input_index for s in value.free_symbols
        ):
            raise _NotLinearError(f"element {element.name!r} has a value that changes with time, states or inputs")
        known = {s: self.table.values.get(s) for s in value.free_symbols}
        missing = sorted(str(s) for s, v in known.items() if v is None)
        if missing:
            raise ParameterError(f"element {element.name!r}: no numeric value for {', '.join(missing)}", missing)
        self._numbers[element.name] = float(value.xreplace(known))
        return self._numbers[element.name]

    def source(self, element: Element) -> LinearForm:
        if element.input is not None:
            return LinearForm({self.input_index[element.input]: 1.0})
        return _form(self.param(element))

    def one_port(self, element: Element, var: str, bond, sign: int):
        if element.law is not None or element.conductance_law is not None:
            raise _NotLinearError(f"element {element.name!r} has a nonlinear law")
        integral = (element.kind, var) in (("C", "e"), ("I", "f"))
        if integral:
            index = self._indices[state_name(element)]
            out = LinearForm({index: 1.0 / self.param(element)})
            return [], lambda _: out if element.kind == "C" else out * sign
        return super().one_port(element, var, bond, sign)

    def dependent_storage(self, element: Element, sign: int, given: LinearForm) -> LinearForm:
        coenergy = given if element.kind == "C" else given * sign
        energy = coenergy * self.param(element)
        if any(k >= self.n + self.m for k in energy):
            raise ModelError(
                f"element {element.name!r}: derivative causality behind another derivative "
                "causality needs second derivatives; add a compliance or resistance"
            )
        needed = tuple(name for name, k in self.input_index.items() if k in energy)
        self.dependent.append(DependentStorage(element.name, state_name(element), energy, needed))
        for name in needed:
            self.udot.setdefault(name, None)
        rate = LinearForm({self.derivative_of(k): v for k, v in energy.items() if k != CONSTANT})
        return rate if element.kind == "I" else rate * sign

    def derivative_of(self, key: int) -> int:
        """The variable index of d/dt of state or input ``key``."""
        return key + 4 * (self.n + self.m) + 4

    def unknown(self, node: Node) -> LinearForm:
        self.next_unknown += 1
        return LinearForm({self.next_unknown: 1.0})

    def loop_mapping(self, unknowns: list, solution: list) -> dict:
        return {next(iter(u)): s for u, s in zip(unknowns, solution)}

    def substitute(self, value: LinearForm, mapping: Mapping) -> LinearForm:
        out = LinearForm(value)
        for key, solution in mapping.items():
            coefficient = out.pop(key, 0.0)
            if coefficient:
                out = out + solution * coefficient
        return out

    def solve_linear(
        self, residuals: list[LinearForm], unknowns: list[LinearForm], names: list[str], what: str
    ) -> tuple[list[LinearForm], np.ndarray]:
        keys = [next(iter(u)) for u in unknowns]
        matrix = np.array([[r.get(k, 0.0) for k in keys] for r in residuals])
        rests = [LinearForm({k: v for k, v in r.items() if k not in keys}) for r in residuals]
        scale = max(1.0, float(np.abs(matrix).max(initial=0.0)))
        if np.linalg.matrix_rank(matrix, tol=1e-12 * scale * len(keys)) < len(keys):
            raise singular(what, names)
        inverse = np.linalg.inv(matrix)
        solution = [self.total([rests[j] * (-inverse[i, j]) for j in range(len(keys)) if inverse[i, j]])
                    for i in range(len(keys))]
        return solution, matrix

    def run_sparse(self, outputs: list[str], coordinates: str) -> LinearSystem:
        state_nodes = self.state_nodes()
        targets = [
            LinearForm({self._indices[name]: 1.0}) if name in self._indices else self.output_target(name)
            for name in outputs
        ]
        self.evaluate(list(state_nodes.values()) + [t for t in targets if isinstance(t, tuple)])
        raw = [self.state_rate(name, node) for name, node in state_nodes.items()]
        rhs = self.eliminate(raw)
        ys = []
        for target in targets:
            value = self.values[target] if isinstance(target, tuple) else target
            ys.append(self.substitute_rates(value, rhs))
        states = list(self.state_names)
        scale = np.ones(self.n)
        if coordinates == "coenergy":
            states, scale = self.coenergy_scale(states)
        derivative_inputs = [name for name in self.table.inputs if name in self.udot]
        columns = {self.input_index[n]: j for j, n in enumerate(self.table.inputs)}
        for j, name in enumerate(derivative_inputs):
            columns[self.derivative_of(self.input_index[name])] = self.m + j
        a, b = _matrices(rhs, self.n, columns, len(columns), scale, scale_rows=True)
        c, d = _matrices(ys, self.n, columns, len(columns), scale, scale_rows=False)
        return LinearSystem(
            A=a, B=b, C=c, D=d,
            states=tuple(states),
            inputs=tuple(self.table.inputs) + tuple(f"{n}'" for n in derivative_inputs),
            outputs=tuple(outputs),
        )

    def eliminate(self, raw: list[LinearForm]) -> list[LinearForm]:
        low = 4 * (self.n + self.m) + 4
        involved = [i for i, form in enumerate(raw) if any(low <= k < low + self.n for k in form)]
        if not involved:
            return raw
        rows = set(involved)
        for i in involved:
            rows |= {k - low for k in raw[i] if low <= k < low + self.n}
        ordered = sorted(rows)
        unknowns = [LinearForm({low + i: 1.0}) for i in ordered]
        residuals = [unknowns[k] - raw[i] for k, i in enumerate(ordered)]
        names = [f"d({self.state_names[i]})/dt" for i in ordered]
        solution, _ = self.solve_linear(residuals, unknowns, names, "mass-matrix system of the dependent storages")
        out = list(raw)
        for k, i in enumerate(ordered):
            out[i] = solution[k]
        return out

    def substitute_rates(self, form: LinearForm, rhs: list[LinearForm]) -> LinearForm:
        low = 4 * (self.n + self.m) + 4
        if not any(low <= k < low + self.n for k in form):
            return form
        return self.substitute(form, {low + i: rhs[i] for i in range(self.n) if low + i in form})

    def coenergy_scale(self, states: list[str]) -> tuple[list[str], np.ndarray]:
        scale = np.ones(self.n)
        names = []
        aux = {a.name for a in self.bg.aux_states}
        for i, name in enumerate(states):
            element = self.elements.get(name.rsplit(".", 1)[0])
            if element is None or name in aux:
                names.append(name)
                continue
            scale[i] = self.param(element)
            names.append(coenergy_name(element))
        return names, scale


def _matrices(
    forms: Sequence[LinearForm], n: int, columns: Mapping[int, int], m: int, scale: np.ndarray, scale_rows: bool
) -> tuple[sp.csr_array, sp.csr_array]:
    import scipy.sparse as sp

    rows_x, cols_x, vals_x, rows_u, cols_u, vals_u = [], [], [], [], [], []
    for i, form in enumerate(forms):
        row_scale = 1.0 / scale[i] if scale_rows else 1.0
        for key, value in form.items():
            if value == 0.0:
                continue
            if 0 <= key < n:
                rows_x.append(i)
                cols_x.append(key)
                vals_x.append(value * scale[key] * row_scale)
            elif key in columns:
                rows_u.append(i)
                cols_u.append(columns[key])
                vals_u.append(value * row_scale)
    k = len(forms)
    x = sp.csr_array((vals_x, (rows_x, cols_x)), shape=(k, n))
    u = sp.csr_array((vals_u, (rows_u, cols_u)), shape=(k, m))
    return x, u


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
    >>> from bondgraph import load
    >>> bg = load("models/rlc_series.yaml")  # doctest: +SKIP
    >>> sparse_linearize(bg, dense=True).A  # doctest: +SKIP
    array([[ -4., -10.],
           [  2.,   0.]])
    """
    from .causality import assign_causality

    for element in bg.elements:
        if element.kind in ("MTF", "MGY"):
            raise ModelError(
                f"element {element.name!r} ({element.kind}) is modulated: the sparse numeric path is "
                "for linear models; use derive_equations(...).linearize(at=...)"
            )
    if causality is None:
        causality = assign_causality(bg)  # validates the graph
    else:
        bg.validate()
    state_names = [state_name(bg.element(n)) for n in causality.integral] + [a.name for a in bg.aux_states]
    table = SymbolTable.of(bg, state_names, symbolic=False)
    deriver = _SparseDeriver(bg, causality, table)
    try:
        system = deriver.run_sparse(list(outputs) if outputs is not None else list(bg.outputs), coordinates)
    except _NotLinearError as error:
        raise ModelError(
            f"model {bg.name!r}: the sparse numeric path is for linear models ({error}); "
            "use derive_equations(...).linearize(at=...)"
        ) from None
    if dense:
        a, b, c, d = (m.toarray() for m in (system.A, system.B, system.C, system.D))  # type: ignore[attr-defined]
        return LinearSystem(
            a, b, c, d,
            system.states, system.inputs, system.outputs,
        )
    return system

