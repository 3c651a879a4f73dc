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
from typing import TYPE_CHECKING

import numpy as np

from ..elements import (
    KINDS,
    DetectorLaw,
    GyratorLaw,
    JunctionLaw,
    ResistorLaw,
    SourceLaw,
    StorageLaw,
    TransformerLaw,
)
from ..linear import LinearSystem
from ..model import BondGraph
from ..variables import BOND_QUANTITIES, EFFORT, bond_variable, port_variable
from .causality import BondMap, Causality
from .symbols import coenergy_name

if TYPE_CHECKING:
    import scipy.sparse as sp

    from .sparse import SparseAlgebra

__all__ = ["MAX_CAUSAL_DEPTH", "structure_system"]

#: Longest causal path (in bond variables) the series is summed over; a deeper
#: model is left to the ordered substitution.
MAX_CAUSAL_DEPTH = 200

# Sums this small against the sum of the magnitudes of their terms are what is left
# of terms that cancel: zero, as the ordered substitution finds them.
_CANCEL = 1e-12

_HANDLED = (DetectorLaw, GyratorLaw, JunctionLaw, ResistorLaw, SourceLaw, StorageLaw, TransformerLaw)


def structure_system(
    model: BondGraph,
    causality: Causality,
    outputs: Sequence[str],
    coordinates: str,
    algebra: SparseAlgebra,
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
    algebra : SparseAlgebra
        Gives the elements' numeric parameters (checked as the ordered
        substitution checks them) and the inputs in their order.
    states : sequence of str
        The state of each storage in ``causality.integral`` (``C2.q``).

    Returns
    -------
    LinearSystem or None
        None when the model has a dependent storage, an algebraic loop, an
        auxiliary state, an element outside the linear kinds, an output this
        does not read, or a causal path longer than :data:`MAX_CAUSAL_DEPTH`.
    """
    if causality.dependent or causality.choices or model.aux_states:
        return None
    elements = model.elements
    specs = [KINDS[kind] for kind in set(map(attrgetter("kind"), elements))]
    if any(not isinstance(spec.law, _HANDLED) or spec.modulated for spec in specs):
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
    """The bond variables (effort of bond i: 2i, flow: 2i + 1) and the row that computes each."""

    @cached_property
    def position(self) -> dict[str, int]:
        """Element name -> its position in :attr:`elements` (for the few lookups by name)."""
        return {e.name: k for k, e in enumerate(self.elements)}

    def __init__(self, model: BondGraph, causality: Causality, algebra: SparseAlgebra, states: Sequence[str]) -> None:
        self.model = model
        self.algebra = algebra
        self.elements = model.elements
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
        self.rate_variable = self.rate_state = np.zeros(0, dtype=np.int64)
        self.rate_sign = self.storage_parameter = np.zeros(0)
        self.declined = False
        self.triplets: dict[str, tuple[list[np.ndarray], list[np.ndarray], list[np.ndarray]]] = {
            key: ([], [], []) for key in ("L", "X", "U")
        }

    # -- writing the rows -----------------------------------------------------------------
    def add(self, key: str, rows: Sequence | np.ndarray, columns: Sequence | np.ndarray,
            values: Sequence | np.ndarray) -> None:
        found = self.triplets[key]
        found[0].append(np.asarray(rows, dtype=np.int64))
        found[1].append(np.asarray(columns, dtype=np.int64))
        found[2].append(np.asarray(values, dtype=float))

    def ports_of(self, kind_mask: np.ndarray) -> np.ndarray:
        """The ports (indices into the port arrays) of the elements marked in ``kind_mask``."""
        return np.flatnonzero(kind_mask[self.port_element])

    def write_rows(self) -> None:
        law_of = {kind: KINDS[kind].law for kind in set(map(attrgetter("kind"), self.elements))}
        type_of = {kind: _HANDLED.index(type(law)) for kind, law in law_of.items()}
        laws = [law_of[e.kind] for e in self.elements]
        law_type = np.array([type_of[e.kind] for e in self.elements], dtype=np.int64)
        marks = {kind: law_type == _HANDLED.index(kind) for kind in _HANDLED}
        self._junctions(laws, marks[JunctionLaw])
        self._storages(marks[StorageLaw])
        self._resistors(marks[ResistorLaw])
        self._two_ports(marks[TransformerLaw], transformer=True)
        self._two_ports(marks[GyratorLaw], transformer=False)
        self._sources(marks[SourceLaw])

    def _junctions(self, laws: list, mark: np.ndarray) -> None:
        ports = self.ports_of(mark)
        if not len(ports):
            return
        owner = self.port_element[ports]
        common_is_effort = np.array([getattr(law, "common", "e") == "e" for law in laws])[owner]
        bond, sign = self.port_bond[ports], self.port_sign[ports]
        # the single bond brings the common variable in: the junction does not set it there
        single = self.port_sets_effort[ports] != common_is_effort
        single_bond = np.full(len(self.elements), -1)
        single_sign = np.zeros(len(self.elements))
        single_bond[owner[single]] = bond[single]
        single_sign[owner[single]] = sign[single]
        common = np.where(common_is_effort, 0, 1)
        others = ~single
        # the common variable of every other bond is the single bond's
        self.add("L", 2 * bond[others] + common[others], 2 * single_bond[owner[others]] + common[others],
                 np.ones(int(others.sum())))
        # the single bond's other variable balances the others': -sign_s * sum(sign_p * var_p)
        rest = 1 - common[others]
        self.add("L", 2 * single_bond[owner[others]] + rest, 2 * bond[others] + rest,
                 -single_sign[owner[others]] * sign[others])

    def _storages(self, mark: np.ndarray) -> None:
        ports = self.ports_of(mark)
        owner, bond, sign = self.port_element[ports], self.port_bond[ports], self.port_sign[ports]
        parameter = self.parameters(owner)
        sets_effort = self.port_sets_effort[ports]  # C in integral causality sets e, I sets f
        columns = np.array([self.state_column[self.elements[k].name] for k in owner], dtype=np.int64)
        self.add("X", 2 * bond + np.where(sets_effort, 0, 1), columns,
                 np.where(sets_effort, 1.0, sign) / parameter)
        self.rate_variable = 2 * bond + np.where(sets_effort, 1, 0)  # C: q' = sign f; I: p' = e
        self.rate_sign = np.where(sets_effort, sign, 1.0)
        self.rate_state = columns
        self.storage_parameter = parameter

    def _resistors(self, mark: np.ndarray) -> None:
        ports = self.ports_of(mark)
        owner, bond, sign = self.port_element[ports], self.port_bond[ports], self.port_sign[ports]
        resistance = self.parameters(owner)
        sets_effort = self.port_sets_effort[ports]
        if np.any(~sets_effort & (resistance == 0.0)):
            return self.decline()
        # e = R sign f, or f = sign e / R
        divisor = np.where(sets_effort, 1.0, np.where(resistance == 0.0, 1.0, resistance))
        self.add("L", 2 * bond + np.where(sets_effort, 0, 1), 2 * bond + np.where(sets_effort, 1, 0),
                 np.where(sets_effort, resistance * sign, sign / divisor))
        return None

    def _two_ports(self, mark: np.ndarray, *, transformer: bool) -> None:
        ports = self.ports_of(mark)
        if not len(ports):
            return
        owner, bond, sign = self.port_element[ports], self.port_bond[ports], self.port_sign[ports]
        sets_effort = self.port_sets_effort[ports]
        modulus = self.parameters(owner)
        far = np.empty(len(ports), dtype=np.int64)  # the two ports of each element are next to each other
        far[0::2], far[1::2] = bond[1::2], bond[0::2]
        if transformer:
            # on bond a (pointing in): e_a = m e_b, f_a = f_b / m; on b: f_b = m f_a, e_b = e_a / m
            own = np.where(sets_effort, 0, 1)
            up = (sign > 0) == sets_effort
            self.add("L", 2 * bond + own, 2 * far + own, np.where(up, modulus, 1.0 / modulus))
        else:
            # e_x = r f_far, f_x = e_far / r
            self.add("L", 2 * bond + np.where(sets_effort, 0, 1), 2 * far + np.where(sets_effort, 1, 0),
                     np.where(sets_effort, modulus, 1.0 / modulus))

    def _sources(self, mark: np.ndarray) -> None:
        from .sparse import Role

        for port in self.ports_of(mark):
            element = self.elements[self.port_element[port]]
            if not isinstance(element.spec.law, SourceLaw):
                continue
            driver = self.algebra.source(element)  # refuses a value that is not a constant
            variable = 2 * self.port_bond[port] + (0 if self.port_sets_effort[port] else 1)
            for key, coefficient in driver.items():
                record = self.algebra.records[key]
                if record.role is Role.INPUT:
                    self.add("U", [variable], [self.input_column[str(record.name)]], [coefficient])

    def parameters(self, owners: np.ndarray) -> np.ndarray:
        """The numeric parameter of each element, checked as the ordered substitution checks it.

        Plain numbers that are valid for their kind are read as they are; every
        other value (a parameter name, an expression, a number out of range)
        goes through the algebra, which evaluates it or raises its error.
        """
        elements = self.elements
        raw = [elements[k].value for k in owners.tolist()]
        plain = np.fromiter((type(v) is float for v in raw), dtype=bool, count=len(raw))
        values = np.array([v if type(v) is float else np.nan for v in raw], dtype=float)
        if len(owners):
            spec = elements[int(owners[0])].spec
            valid = values > 0.0 if spec.is_storage else values >= 0.0 if spec.is_resistor else values != 0.0
            plain &= valid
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
