"""A, B, C, D of a large linear model as one sparse system over its bond variables.

Under a causality with every storage integral and no algebraic loop, each
bond variable is computed by one element from other bond variables, a
state or an input: ``w = L w + X x + U u``, with ``L`` strictly triangular in
causal order. So ``w = (I + L + L^2 + ...) (X x + U u)``, and the series
ends after as many terms as the longest causal path is long (a handful for
ladders, meshes and lines). The rates are signed bond variables, so ``A``
and ``B`` are rows of that sum. Every step is a ``scipy.sparse`` product:
no Python work per bond variable beyond writing its row once.

It gives the matrices of :func:`bondgraph.sparse_linearize` for the models
it covers and declines the rest (dependent storages, algebraic loops,
nonlinear or modulated elements, auxiliary states, output expressions),
which the ordered substitution of :mod:`bondgraph.derive.sparse` then
derives.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cached_property
from operator import attrgetter, eq
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from ..elements import KINDS, Element, PortBatch
from ..linear import LinearSystem
from ..model import BondGraph
from ..variables import BOND_QUANTITIES, EFFORT, bond_variable, port_variable
from .causality import BondMap, Causality
from .symbols import SymbolTable, coenergy_name

if TYPE_CHECKING:
    import scipy.sparse as sp

__all__ = ["MAX_CAUSAL_DEPTH", "Numbers", "structure_system"]

#: Longest causal path (in bond variables) the series is summed over; a deeper
#: model is left to the ordered substitution.
MAX_CAUSAL_DEPTH = 200

# Sums this small against the sum of the magnitudes of their terms are what is left
# of terms that cancel: zero, as the ordered substitution finds them.
_CANCEL = 1e-12


class Numbers(Protocol):
    """What the junction structure reads of the sparse algebra (:class:`~bondgraph.derive.sparse.SparseAlgebra`).

    The elements' numeric parameters and the sources' inputs, checked and
    ordered as the ordered substitution checks and orders them.
    """

    table: SymbolTable

    def parameter(self, element: Element) -> float: ...

    def source(self, element: Element) -> Any: ...

    def input_terms(self, value: Any) -> list[tuple[str, float]]: ...


def structure_system(
    model: BondGraph,
    causality: Causality,
    outputs: Sequence[str],
    coordinates: str,
    algebra: Numbers,
    states: Sequence[str],
) -> LinearSystem | None:
    """The linear system of ``model`` from its junction structure, or None where this does not apply.

    Parameters
    ----------
    model : BondGraph
        A validated snapshot.
    causality : Causality
        Its causality.
    outputs : sequence of str
        Output names: states, ``X.e``/``X.f`` of a 1-port or a junction's common
        variable, or ``eN``/``fN``.
    coordinates : str
        ``"energy"`` or ``"coenergy"``.
    algebra : Numbers
        The sparse algebra: it gives the elements' numeric parameters (checked as the ordered
        substitution checks them) and the inputs in their order.
    states : sequence of str
        The state of each storage in ``causality.integral`` (``C2.q``).

    Returns
    -------
    LinearSystem or None
        None when the model has a dependent storage, an algebraic loop, an
        auxiliary state, a modulated element, a law, a kind whose law writes
        no rows (see :class:`~bondgraph.elements.Law`), an output this does
        not read, or a causal path longer than :data:`MAX_CAUSAL_DEPTH`.
    """
    if causality.dependent or causality.choices or model.aux_states:
        return None
    elements = model.elements
    specs = [KINDS[kind] for kind in set(map(attrgetter("kind"), elements))]
    if any(getattr(spec.law, "write_rows", None) is None or spec.modulated for spec in specs):
        return None
    if any(e.law is not None or e.conductance_law is not None for e in elements):
        return None
    system = _System(model, causality, algebra, states)
    rows = system.output_rows(outputs)
    if rows is None:
        return None
    solved = system.solve()
    if solved is None:
        return None
    return system.linear_system(solved, rows, outputs, coordinates)


class _System:
    """The bond variables (effort of bond i: 2i, flow: 2i + 1) and the row that computes each.

    It is the :class:`~bondgraph.elements.SparseRows` each kind's law writes its rows into.
    """

    @cached_property
    def position(self) -> dict[str, int]:
        """Element name -> its position in :attr:`elements` (for the few lookups by name)."""
        return {e.name: k for k, e in enumerate(self.elements)}

    def __init__(self, model: BondGraph, causality: Causality, algebra: Numbers, states: Sequence[str]) -> None:
        self.model = model
        self.algebra = algebra
        self.elements = model.elements
        self.element_count = len(self.elements)
        tails, heads = model.end_positions()
        count = len(tails)
        self.size = 2 * count
        names = list(map(attrgetter("name"), self.elements))
        tail_names = map(names.__getitem__, tails.tolist())
        setters = causality.effort_setter
        by_name = setters.values() if isinstance(setters, BondMap) else [setters[b] for b in range(1, count + 1)]
        by_tail = np.fromiter(map(eq, by_name, tail_names), dtype=bool, count=count)
        numbers = np.arange(count)
        # every port: element, bond, sign (+1 where the half-arrow points at it), sets the effort
        self.port_element = np.concatenate([tails, heads])
        self.port_bond = np.concatenate([numbers, numbers])
        self.port_sign = np.concatenate([-np.ones(count), np.ones(count)])
        self.port_sets_effort = np.concatenate([by_tail, ~by_tail])
        order = np.argsort(self.port_element, kind="stable")
        for key in ("port_element", "port_bond", "port_sign", "port_sets_effort"):
            setattr(self, key, getattr(self, key)[order])
        self.states = list(causality.integral)
        self.state_names = list(states)
        self.state_column = {name: j for j, name in enumerate(self.states)}
        self.inputs = list(algebra.table.inputs)
        self.input_column = {name: j for j, name in enumerate(self.inputs)}
        self.rate_parts: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []
        self.declined = False
        self.triplets: dict[str, tuple[list[np.ndarray], list[np.ndarray], list[np.ndarray]]] = {
            key: ([], [], []) for key in ("L", "X", "U")
        }

    # -- writing the rows: what each kind's law asks (SparseRows) ----------------------------
    def add(self, key: str, rows: Sequence | np.ndarray, columns: Sequence | np.ndarray,
            values: Sequence | np.ndarray) -> None:
        found = self.triplets[key]
        found[0].append(np.asarray(rows, dtype=np.int64))
        found[1].append(np.asarray(columns, dtype=np.int64))
        found[2].append(np.asarray(values, dtype=float))

    def link(self, rows: np.ndarray, columns: np.ndarray, values: np.ndarray) -> None:
        self.add("L", rows, columns, values)

    def from_states(self, rows: np.ndarray, owners: np.ndarray, values: np.ndarray) -> None:
        self.add("X", rows, self.state_columns(owners), values)

    def rates(self, variables: np.ndarray, signs: np.ndarray, owners: np.ndarray, parameters: np.ndarray) -> None:
        self.rate_parts.append((np.asarray(variables, dtype=np.int64), np.asarray(signs, dtype=float),
                                self.state_columns(owners), np.asarray(parameters, dtype=float)))

    def drive(self, variable: int, owner: int) -> None:
        driver = self.algebra.source(self.elements[owner])  # refuses a value that is not a constant
        for name, coefficient in self.algebra.input_terms(driver):
            self.add("U", [variable], [self.input_column[name]], [coefficient])

    def state_columns(self, owners: np.ndarray) -> np.ndarray:
        return np.array([self.state_column[self.elements[k].name] for k in owners.tolist()], dtype=np.int64)

    def write_rows(self) -> None:
        """Each kind's law writes the rows of its elements, the kinds in the order of the table."""
        present = set(map(attrgetter("kind"), self.elements))
        kinds = [name for name in KINDS if name in present]
        number = {name: k for k, name in enumerate(kinds)}
        of_element = np.fromiter((number[e.kind] for e in self.elements), dtype=np.int64, count=self.element_count)
        of_port = of_element[self.port_element]
        for k, name in enumerate(kinds):
            ports = np.flatnonzero(of_port == k)
            batch = PortBatch(self.port_element[ports], self.port_bond[ports], self.port_sign[ports],
                              self.port_sets_effort[ports])
            KINDS[name].law.write_rows(self, batch)  # type: ignore[attr-defined]  # checked by structure_system
        empty = (np.zeros(0, dtype=np.int64), np.zeros(0), np.zeros(0, dtype=np.int64), np.zeros(0))
        columns = zip(*self.rate_parts) if self.rate_parts else ([part] for part in empty)
        self.rate_variable, self.rate_sign, self.rate_state, self.storage_parameter = map(np.concatenate, columns)

    def parameters(self, owners: np.ndarray) -> np.ndarray:
        """The numeric parameter of each element, checked as the ordered substitution checks it.

        Plain numbers that its kind admits are read as they are; every other
        value (a parameter name, an expression, a number out of range) goes
        through the algebra, which evaluates it or raises its error. The
        elements are of one kind (the rows are written kind by kind).
        """
        elements = self.elements
        raw = [elements[k].value for k in owners.tolist()]
        plain = np.fromiter((type(v) is float for v in raw), dtype=bool, count=len(raw))
        values = np.array([v if type(v) is float else np.nan for v in raw], dtype=float)
        if len(owners):
            plain &= elements[int(owners[0])].spec.admissible.admitted(values)
        for k in np.flatnonzero(~plain).tolist():
            values[k] = self.algebra.parameter(elements[int(owners[k])])
        return values

    def decline(self) -> None:
        self.declined = True

    # -- solving --------------------------------------------------------------------------
    def solve(self) -> tuple[sp.csr_array, sp.csr_array] | None:
        """``W`` with ``w = W [x; u]``, or None if the causal paths do not end."""
        import scipy.sparse as sp

        self.write_rows()
        if self.declined:
            return None
        size, n, m = self.size, len(self.states), len(self.inputs)
        link = _matrix(self.triplets["L"], (size, size))
        given = sp.hstack([_matrix(self.triplets["X"], (size, n)), _matrix(self.triplets["U"], (size, m))],
                          format="csr")
        term, magnitude_term = given, abs(given)
        total, magnitude = given, magnitude_term
        link_magnitude = abs(link)
        for _ in range(MAX_CAUSAL_DEPTH):
            term = link @ term
            if term.nnz == 0:
                return total, magnitude
            magnitude_term = link_magnitude @ magnitude_term
            total, magnitude = total + term, magnitude + magnitude_term
        return None

    # -- reading the results ------------------------------------------------------------
    def output_rows(self, outputs: Sequence[str]) -> list[tuple[str, int]] | None:
        """For each output, ``("state", column)`` or ``("variable", index)``; None if one is not plain."""
        found: list[tuple[str, int]] = []
        state_names = dict(zip(self.state_names, self.states))
        for text in outputs:
            if text in state_names:
                found.append(("state", self.state_column[state_names[text]]))
                continue
            port = port_variable(text)
            if port is not None and port.quantity in BOND_QUANTITIES and port.owner in self.position:
                element = self.elements[self.position[port.owner]]
                if element.spec.is_one_port or element.spec.common == port.quantity:
                    bond = self.model.bonds_of(port.owner)[0].number - 1
                    found.append(("variable", 2 * bond + (0 if port.quantity == EFFORT else 1)))
                    continue
                return None
            numbered = bond_variable(text, self.size // 2)
            if numbered is not None:
                quantity, number = numbered
                found.append(("variable", 2 * (number - 1) + (0 if quantity == EFFORT else 1)))
                continue
            return None
        return found

    def linear_system(
        self,
        solved: tuple[sp.csr_array, sp.csr_array],
        rows: list[tuple[str, int]],
        outputs: Sequence[str],
        coordinates: str,
    ) -> LinearSystem:
        import scipy.sparse as sp

        total, magnitude = solved
        n = len(self.states)
        order = np.argsort(self.rate_state)
        rates = _settled(total[self.rate_variable[order]], magnitude[self.rate_variable[order]])
        rates = sp.diags_array(self.rate_sign[order]) @ rates
        output_rows = []
        for what, index in rows:
            if what == "state":
                output_rows.append(sp.csr_array(([1.0], ([0], [index])), shape=(1, total.shape[1])))
            else:
                output_rows.append(_settled(total[[index]], magnitude[[index]]))
        width = total.shape[1]
        outs = sp.vstack(output_rows, format="csr") if output_rows else sp.csr_array((0, width))
        a, b = rates[:, :n], rates[:, n:]
        c, d = outs[:, :n], outs[:, n:]
        names = list(self.state_names)
        if coordinates == "coenergy":
            scale = self.storage_parameter[order]
            a = sp.diags_array(1.0 / scale) @ a @ sp.diags_array(scale)
            b = sp.diags_array(1.0 / scale) @ b
            c = c @ sp.diags_array(scale)
            names = [coenergy_name(self.elements[self.position[s]]) for s in self.states]
        return LinearSystem(
            A=sp.csr_array(a), B=sp.csr_array(b), C=sp.csr_array(c), D=sp.csr_array(d),
            states=tuple(names),
            inputs=tuple(self.inputs),
            outputs=tuple(outputs),
            name=self.model.name,
        )


def _matrix(triplets: tuple[list[np.ndarray], list[np.ndarray], list[np.ndarray]], shape: tuple[int, int]):
    import scipy.sparse as sp

    rows, columns, values = (np.concatenate(part) if part else np.zeros(0) for part in triplets)
    return sp.csr_array((values, (rows.astype(np.int64), columns.astype(np.int64))), shape=shape)


def _settled(value: sp.csr_array, magnitude: sp.csr_array) -> sp.csr_array:
    """``value`` without the entries that are what is left of terms that cancel."""
    import scipy.sparse as sp

    value = sp.csr_array(value)
    margin = abs(value) - _CANCEL * sp.csr_array(magnitude)
    kept = sp.csr_array(value.multiply(margin > 0))
    kept.eliminate_zeros()
    return kept
