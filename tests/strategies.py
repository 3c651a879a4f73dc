"""Hypothesis strategies for random valid bond graphs.

A graph is drawn as a :class:`GraphSpec` (plain rows of elements and bonds)
and built with :func:`build`, so a test can reorder, print or dump it. The
shapes covered:

* a tree of 0- and 1-junctions, plus up to a few extra junction-to-junction
  connections that close loops;
* each junction-to-junction connection either a bond with a random half-arrow
  or a TF / GY with one bond in and one bond out;
* 1-ports of the chosen kinds on the junctions, with random half-arrows
  (sources pointing either way), at least two bonds on every junction;
* now and then no junction at all: two 1-ports bonded directly or through a
  chain of two-ports;
* networks (:func:`network_specs`): nodes and branches as in an electric
  circuit, with loops.

Values of R, C and I are positive; TF and GY moduli may have either sign.
Sources have no value, so each is driven by an input named after itself.

The oracles that check the engine without using it live here too: the
junction structure solved as one linear system (:func:`junction_system`,
:func:`linear_model`) and the descriptor system ``E z' = A z + B u`` of a
graph (:func:`pencil`, :func:`pencil_order`, :func:`finite_eigenvalues`,
:func:`check_dynamics`), shared by ``test_structural_rank.py`` and
``test_oracle.py``.
"""

from __future__ import annotations

import itertools
import random
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
from hypothesis import Phase, settings
from hypothesis import strategies as st

from bondgraph import BondGraph
from bondgraph.linear import LinearSystem


def fixed(max_examples: int, shrink: bool = True) -> settings:
    """Settings for a reproducible property test: derandomized, no deadline, bounded.

    ``shrink=False`` skips shrinking, for a test whose failure is known.
    """
    phases = tuple(Phase) if shrink else (Phase.explicit, Phase.generate)
    return settings(derandomize=True, deadline=None, max_examples=max_examples, database=None, phases=phases)


SOURCES = ("Se", "Sf", "MSe", "MSf")
DETECTORS = ("De", "Df")
STORAGES = ("C", "I")
PASSIVE = ("C", "I", "R")
ONE_PORTS = SOURCES + DETECTORS + PASSIVE

EFFORT_FIXED = ("Se", "MSe", "Df")  # set the effort on their bond
FLOW_FIXED = ("Sf", "MSf", "De")  # set the flow on their bond
MULTIPORTS = ("0", "1", "TF", "GY", "MTF", "MGY")

_VALUES = st.sampled_from([0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0])
_MODULI = st.sampled_from([0.5, 2.0, 3.0, -0.5, -2.0, 1.5])
_LOOP_MODULI = (1.7, -2.3, 0.6, 3.1, -0.45, 1.3, 2.9, -0.7)


@dataclass(frozen=True)
class GraphSpec:
    """Rows of a bond graph: ``elements`` as (name, kind, value), ``bonds`` as (tail, head)."""

    elements: tuple[tuple[str, str, float | None], ...]
    bonds: tuple[tuple[str, str], ...]

    def kinds(self) -> dict[str, str]:
        return {name: kind for name, kind, _ in self.elements}

    def reordered(self, order: Sequence[int]) -> GraphSpec:
        """The same graph with the elements in another order (bonds unchanged)."""
        return GraphSpec(tuple(self.elements[i] for i in order), self.bonds)

    def __str__(self) -> str:
        rows = ", ".join(f"{n}:{k}" + (f"={v}" if v is not None else "") for n, k, v in self.elements)
        return f"GraphSpec([{rows}], bonds={list(self.bonds)})"


def build(spec: GraphSpec, name: str = "random") -> BondGraph:
    """The BondGraph of ``spec``."""
    bg = BondGraph(name)
    for element, kind, value in spec.elements:
        bg.add(element, kind, value=value)
    for tail, head in spec.bonds:
        bg.connect(tail, head)
    return bg


class _Names:
    def __init__(self) -> None:
        self.count: dict[str, int] = {}

    def __call__(self, kind: str) -> str:
        prefix = {"0": "Z", "1": "O"}.get(kind, kind)
        self.count[prefix] = self.count.get(prefix, 0) + 1
        return f"{prefix}{self.count[prefix]}"


def _value(draw: st.DrawFn, kind: str) -> float | None:
    if kind in PASSIVE:
        return draw(_VALUES)
    if kind in ("TF", "GY"):
        return draw(_MODULI)
    return None


@st.composite
def graph_specs(
    draw: st.DrawFn,
    kinds: Sequence[str] = ONE_PORTS,
    max_junctions: int = 4,
    max_loops: int = 2,
    max_ports: int = 3,
    two_ports: bool = True,
    min_ports: int = 0,
) -> GraphSpec:
    """Random valid bond graphs whose 1-ports are of ``kinds``.

    Every junction gets at least ``min_ports`` 1-ports (and at least two
    bonds); ``max_loops`` extra junction-to-junction connections close loops.
    """
    if draw(st.integers(0, 9)) == 0:
        return draw(_bare_pair(kinds, two_ports))
    names = _Names()
    elements: list[tuple[str, str, float | None]] = []
    bonds: list[tuple[str, str]] = []
    junctions = [names(draw(st.sampled_from("01"))) for _ in range(draw(st.integers(1, max_junctions)))]
    kind_of = {j: ("0" if j.startswith("Z") else "1") for j in junctions}
    elements += [(j, kind_of[j], None) for j in junctions]
    pairs = [(j, draw(st.sampled_from(junctions[:i]))) for i, j in enumerate(junctions) if i]
    candidates = [(a, b) for i, a in enumerate(junctions) for b in junctions[i + 1 :]]
    extra = draw(st.lists(st.sampled_from(candidates), max_size=max_loops, unique=True)) if candidates else []
    linked = {frozenset(p) for p in pairs}
    for a, b in extra:
        if frozenset((a, b)) not in linked:
            pairs.append((a, b))
            linked.add(frozenset((a, b)))
    degree = dict.fromkeys(junctions, 0)
    for a, b in pairs:
        tail, head = (a, b) if draw(st.booleans()) else (b, a)
        degree[a] += 1
        degree[b] += 1
        middle = draw(st.sampled_from(["", "TF", "GY"])) if two_ports else ""
        if middle:
            two = names(middle)
            elements.append((two, middle, _value(draw, middle)))
            bonds += [(tail, two), (two, head)]
        else:
            bonds.append((tail, head))
    for j in junctions:
        wanted = max(draw(st.integers(min_ports, max(min_ports, max_ports))), 2 - degree[j])
        for _ in range(wanted):
            kind = draw(st.sampled_from(list(kinds)))
            port = names(kind)
            elements.append((port, kind, _value(draw, kind)))
            bonds.append((j, port) if draw(st.booleans()) else (port, j))
    order = draw(st.permutations(range(len(elements))))
    bond_order = draw(st.permutations(range(len(bonds))))
    return GraphSpec(tuple(elements[i] for i in order), tuple(bonds[i] for i in bond_order))


@st.composite
def _bare_pair(draw: st.DrawFn, kinds: Sequence[str], two_ports: bool) -> GraphSpec:
    """Two 1-ports bonded directly, or through a chain of TF / GY."""
    names = _Names()
    first, second = (draw(st.sampled_from(list(kinds))) for _ in range(2))
    a, b = names(first), names(second)
    elements = [(a, first, _value(draw, first)), (b, second, _value(draw, second))]
    chain = [a]
    for _ in range(draw(st.integers(0, 2 if two_ports else 0))):
        kind = draw(st.sampled_from(["TF", "GY"]))
        two = names(kind)
        elements.append((two, kind, _value(draw, kind)))
        chain.append(two)
    chain.append(b)
    bonds = list(itertools.pairwise(chain))
    if draw(st.booleans()):  # the whole chain the other way round
        bonds = [(h, t) for t, h in reversed(bonds)]
    return GraphSpec(tuple(elements), tuple(bonds))


@st.composite
def network_specs(
    draw: st.DrawFn,
    kinds: Sequence[str] = PASSIVE,
    max_nodes: int = 3,
    max_branches: int = 4,
    max_shunts: int = 2,
    max_transformers: int = 4,
    max_resistors: int | None = None,
) -> GraphSpec:
    """Networks with loops: 0-junctions as nodes, 1-junctions as branches.

    Every branch is a 1-junction holding one or two 1-ports in series, bonded
    to two nodes (directly or through a TF), so any two nodes are joined only
    through elements, as in an electric circuit; each node may hold shunt
    1-ports too (one node at least, so the circuit does not float: a circuit
    that touches no element to ground leaves the level of every node effort
    undetermined). Branches close loops once there are more of them than a
    tree needs; two branches may join the same two nodes. At most
    ``max_resistors`` of the 1-ports are R (the equations of a network with
    many resistors in loops are slow to solve symbolically).
    """
    names = _Names()
    nodes = [names("0") for _ in range(draw(st.integers(2, max_nodes)))]
    elements: list[tuple[str, str, float | None]] = [(n, "0", None) for n in nodes]
    bonds: list[tuple[str, str]] = []
    ends = [(n, draw(st.sampled_from(nodes[:i]))) for i, n in enumerate(nodes) if i]
    extra = draw(st.integers(0, max(0, max_branches - len(ends))))
    ends += [tuple(draw(st.permutations(nodes))[:2]) for _ in range(extra)]  # type: ignore[misc]
    degree = dict.fromkeys(nodes, 0)
    # distinct moduli with no product of them or their inverses equal to 1: a loop of
    # transformers of total ratio exactly 1 would be singular at that one value
    moduli = list(draw(st.permutations(_LOOP_MODULI)))

    def join(a: str, b: str) -> None:
        bonds.append((a, b) if draw(st.booleans()) else (b, a))

    resistors = 0

    def port_kind() -> str:
        nonlocal resistors
        full = max_resistors is not None and resistors >= max_resistors
        kind = draw(st.sampled_from([k for k in kinds if not (full and k == "R")]))
        resistors += kind == "R"
        return kind

    for a, b in ends:
        branch = names("1")
        elements.append((branch, "1", None))
        join(a, branch)
        if len(moduli) > len(_LOOP_MODULI) - max_transformers and draw(st.integers(0, 3)) == 0:  # a TF
            tf = names("TF")
            elements.append((tf, "TF", moduli.pop()))
            bonds += [(branch, tf), (tf, b)] if draw(st.booleans()) else [(b, tf), (tf, branch)]
        else:
            join(branch, b)
        degree[a] += 1
        degree[b] += 1
        for _ in range(draw(st.integers(1, 2))):
            kind = port_kind()
            port = names(kind)
            elements.append((port, kind, _value(draw, kind)))
            join(branch, port)
    grounded = draw(st.sampled_from(nodes))  # one node at least has a shunt: no floating circuit
    for node in nodes:
        least = max(2 - degree[node], 1 if node == grounded else 0)
        for _ in range(max(draw(st.integers(0, max_shunts)), least)):
            kind = port_kind()
            port = names(kind)
            elements.append((port, kind, _value(draw, kind)))
            join(node, port)
    order = draw(st.permutations(range(len(elements))))
    bond_order = draw(st.permutations(range(len(bonds))))
    return GraphSpec(tuple(elements[i] for i in order), tuple(bonds[i] for i in bond_order))


def passive_specs(with_sources: bool = False, shape: str = "any") -> st.SearchStrategy[GraphSpec]:
    """Well-posed graphs of C, I and R (and Se, Sf when ``with_sources``), kept small.

    ``shape`` is ``"tree"`` (a junction tree with TF / GY two-ports),
    ``"network"`` (:func:`network_specs`, with loops) or ``"any"``. Neither
    holds a ring of bonds between junctions with no element on it, whose
    bond variables no model could determine.
    """
    kinds = PASSIVE + (("Se", "Sf") if with_sources else ())
    tree = graph_specs(kinds=kinds, max_junctions=3, max_loops=0, max_ports=2)
    network = network_specs(
        kinds=kinds, max_nodes=2, max_branches=3, max_shunts=1, max_transformers=1, max_resistors=3
    )
    return {"tree": tree, "network": network}.get(shape, st.one_of(tree, network))


def bond_graphs(**options: object) -> st.SearchStrategy[BondGraph]:
    """Random valid BondGraph objects (see :func:`graph_specs`)."""
    return graph_specs(**options).map(build)  # type: ignore[arg-type]


def causality_exists(spec: GraphSpec) -> bool:
    """Whether any causal assignment meets every junction, two-port and source rule.

    A depth-first search over the bonds, independent of SCAP: a junction is
    pruned as soon as two of its bonds bring in its common variable, every
    other element once all its bonds are assigned. Meant for small graphs.
    """
    kinds = spec.kinds()
    bonds = spec.bonds
    at: dict[str, list[int]] = {name: [] for name in kinds}
    for i, (tail, head) in enumerate(bonds):
        at[tail].append(i)
        at[head].append(i)
    closing: dict[int, list[str]] = {}
    for name, indices in at.items():
        closing.setdefault(max(indices), []).append(name)
    single = {"0": "f", "1": "e"}  # the role a junction has on the bond that brings its common variable
    count = dict.fromkeys(kinds, 0)
    setter: list[str] = []

    def role(i: int, name: str) -> str:
        return "e" if setter[i] == name else "f"

    def fine(name: str) -> bool:
        roles = [role(i, name) for i in at[name]]
        kind = kinds[name]
        if kind in single:
            return roles.count(single[kind]) == 1
        if kind in ("TF", "MTF"):
            return roles[0] != roles[1]
        if kind in ("GY", "MGY"):
            return roles[0] == roles[1]
        if kind in EFFORT_FIXED:
            return roles == ["e"]
        if kind in FLOW_FIXED:
            return roles == ["f"]
        return True

    def search(i: int) -> bool:
        if i == len(bonds):
            return True
        for end in bonds[i]:
            setter.append(end)
            bumped = [n for n in bonds[i] if kinds[n] in single and role(i, n) == single[kinds[n]]]
            for n in bumped:
                count[n] += 1
            if all(count[n] <= 1 for n in bumped) and all(fine(n) for n in closing.get(i, ())) and search(i + 1):
                return True
            for n in bumped:
                count[n] -= 1
            setter.pop()
        return False

    return search(0)


def junction_ring(spec: GraphSpec) -> bool:
    """Whether the bonds between junctions and two-ports close a ring.

    Examples
    --------
    >>> ring = GraphSpec((("A", "0", None), ("B", "1", None), ("T", "TF", 2.0)), (("A", "B"), ("B", "T"), ("T", "A")))
    >>> junction_ring(ring), junction_ring(GraphSpec(ring.elements, ring.bonds[:2]))
    (True, False)
    """
    parent = {name: name for name, kind in spec.kinds().items() if kind in MULTIPORTS}

    def root(name: str) -> str:
        while parent[name] != name:
            name = parent[name]
        return name

    for tail, head in spec.bonds:
        if tail in parent and head in parent:
            a, b = root(tail), root(head)
            if a == b:
                return True
            parent[a] = b
    return False


@dataclass(frozen=True)
class JunctionSystem:
    """Every bond's effort and flow tied by one square linear system, ``matrix z = selection g``.

    ``z`` holds ``e1, f1, e2, f2, ...``; ``g`` the given variables, one for each
    C (its effort q/C), I (its flow in, p/I), Se (its effort) and Sf (its
    flow), named in ``given``.
    """

    matrix: np.ndarray
    selection: np.ndarray
    given: tuple[str, ...]
    storages: tuple[int, ...]  # the positions in ``given`` of the C and I
    sources: tuple[int, ...]


def junction_system(spec: GraphSpec) -> JunctionSystem:
    """The laws of ``spec`` as a :class:`JunctionSystem`, derived without the engine.

    Every end of a bond gives one equation (convention_version 1): a junction
    its common variable and its signed sum, a TF ``e_a = m e_b, f_b = m f_a``,
    a GY ``e_a = r f_b, e_b = r f_a``, an R ``e = R f_in``, a detector a zero
    flow (De) or effort (Df), and each C, I and source the variable it is
    given. Linear elements with numeric values only.
    """
    kinds, values = spec.kinds(), {name: value for name, _, value in spec.elements}
    at: dict[str, list[int]] = {name: [] for name in kinds}
    for i, (tail, head) in enumerate(spec.bonds):
        at[tail].append(i)
        at[head].append(i)

    def sign(i: int, name: str) -> float:  # +1 if bond i points at name
        return 1.0 if spec.bonds[i][1] == name else -1.0

    def e(i: int) -> int:
        return 2 * i

    def f(i: int) -> int:
        return 2 * i + 1

    rows: list[dict[int, float]] = []
    given: list[tuple[str, int]] = []  # (element, its row)
    for name, kind in kinds.items():
        bonds = at[name]
        if kind in ("0", "1"):
            common, other = (e, f) if kind == "0" else (f, e)
            rows += [{common(bonds[0]): 1.0, common(b): -1.0} for b in bonds[1:]]
            rows.append({other(b): sign(b, name) for b in bonds})
        elif kind in ("TF", "GY"):
            a, b = sorted(bonds, key=lambda i: spec.bonds[i][1] != name)  # a points in, b out
            m = float(values[name])  # type: ignore[arg-type]
            if kind == "TF":
                rows += [{e(a): 1.0, e(b): -m}, {f(b): 1.0, f(a): -m}]
            else:
                rows += [{e(a): 1.0, f(b): -m}, {e(b): 1.0, f(a): -m}]
        elif kind == "R":
            rows.append({e(bonds[0]): 1.0, f(bonds[0]): -float(values[name]) * sign(bonds[0], name)})  # type: ignore[arg-type]
        elif kind in ("C", "Se", "Df"):
            rows.append({e(bonds[0]): 1.0})
        elif kind in ("I", "Sf", "De"):  # an I is given its flow in, Sf and De the flow along the bond
            rows.append({f(bonds[0]): sign(bonds[0], name) if kind == "I" else 1.0})
        else:
            raise ValueError(f"junction_system: expected linear elements with numeric values, found {name!r} ({kind})")
        if kind in ("C", "I", "Se", "Sf"):
            given.append((name, len(rows) - 1))
    matrix = np.zeros((len(rows), len(rows)))
    for r, row in enumerate(rows):
        for column, value in row.items():
            matrix[r, column] += value
    selection = np.zeros((len(rows), len(given)))
    for k, (_, row_index) in enumerate(given):
        selection[row_index, k] = 1.0
    names = tuple(name for name, _ in given)
    return JunctionSystem(
        matrix,
        selection,
        names,
        tuple(k for k, name in enumerate(names) if kinds[name] in STORAGES),
        tuple(k for k, name in enumerate(names) if kinds[name] not in STORAGES),
    )


def _rank(matrix: np.ndarray, tolerance: float = 1e-9) -> int:
    if matrix.size == 0:
        return 0
    singular = np.linalg.svd(matrix, compute_uv=False)
    return int(np.sum(singular > tolerance * max(1.0, float(singular[0]))))


def has_model(spec: GraphSpec) -> bool:
    """Whether ``spec`` has state equations for arbitrary inputs, possibly with dependent storages.

    Where the junction system (:func:`junction_system`) is singular, each
    combination of its laws that vanishes is an equation between the given
    values. It is harmless when it ties storages (a dependent storage:
    two capacitors in a loop, a capacitor across a source), but a model does
    not exist when one ties only sources to each other (two efforts imposed
    on one loop) or ties nothing and leaves a variable free (a ring of bonds
    with no element on it). So a model exists exactly when the storage
    columns of those equations have full rank.

    Examples
    --------
    >>> two = GraphSpec((("V", "Se", None), ("J", "0", None), ("W", "Se", None)), (("V", "J"), ("J", "W")))
    >>> has_model(two)
    False
    >>> tied = GraphSpec((("V", "Se", None), ("J", "0", None), ("C1", "C", 1.0)), (("V", "J"), ("J", "C1")))
    >>> has_model(tied)  # C1 is tied to V: a dependent storage
    True
    """
    system = junction_system(spec)
    u, singular, _ = np.linalg.svd(system.matrix)
    left_null = u[:, singular <= 1e-9 * max(1.0, float(singular[0]))]
    constraints = left_null.T @ system.selection  # rows: combinations of the given values that must vanish
    return _rank(constraints[:, list(system.storages)]) == left_null.shape[1]


@dataclass(frozen=True)
class LinearModel:
    """The state-space matrices of a graph whose storages are all independent.

    Derived without the engine, from :func:`junction_system`.
    """

    states: tuple[str, ...]
    inputs: tuple[str, ...]
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray  # the outputs e1 ... eN, f1 ... fN of the bonds in order
    D: np.ndarray


def linear_model(spec: GraphSpec, tolerance: float = 1e9) -> LinearModel | None:
    """A, B, C, D of ``spec`` with every C and I a state, or None when that is not unique.

    The junction system (:func:`junction_system`) is regular exactly when the
    graph needs no dependent storage, its sources do not constrain each other
    and none of its loops is singular; then ``dq/dt = f_in`` of each C and
    ``dp/dt = e`` of each I follow from its solution. Otherwise (condition
    number above ``tolerance``) the result is None.

    Examples
    --------
    >>> rc = GraphSpec(
    ...     (("V", "Se", None), ("J", "1", None), ("R1", "R", 2.0), ("C1", "C", 0.5)),
    ...     (("V", "J"), ("J", "R1"), ("J", "C1")),
    ... )
    >>> model = linear_model(rc)
    >>> model.states, model.A.tolist(), model.B.tolist()  # dq/dt = (u - q/C)/R
    (('C1.q',), [[-1.0]], [[0.5]])
    >>> linear_model(GraphSpec(rc.elements, (("V", "J"), ("R1", "J"), ("J", "C1")))).A.tolist()
    [[-1.0]]
    >>> tied = GraphSpec((("V", "Se", None), ("J", "0", None), ("C1", "C", 0.5)), (("V", "J"), ("J", "C1")))
    >>> linear_model(tied) is None  # C1 across the source: a dependent storage
    True
    """
    system = junction_system(spec)
    if np.linalg.cond(system.matrix) > tolerance:
        return None
    kinds, values = spec.kinds(), {name: value for name, _, value in spec.elements}
    n = len(spec.bonds)
    solution = np.linalg.solve(system.matrix, system.selection)  # every bond variable as a map of g
    storages, sources = list(system.storages), list(system.sources)
    names = [system.given[k] for k in storages]
    scale = np.array([1.0 / float(values[name]) for name in names])  # type: ignore[arg-type]
    rates = np.zeros((len(storages), 2 * n))  # dq/dt = f_in of a C, dp/dt = e of an I
    for row, name in enumerate(names):
        (i,) = [i for i, bond in enumerate(spec.bonds) if name in bond]
        if kinds[name] == "C":
            rates[row, 2 * i + 1] = 1.0 if spec.bonds[i][1] == name else -1.0
        else:
            rates[row, 2 * i] = 1.0
    outputs = solution[[2 * i for i in range(n)] + [2 * i + 1 for i in range(n)]]
    return LinearModel(
        states=tuple(f"{name}.{'q' if kinds[name] == 'C' else 'p'}" for name in names),
        inputs=tuple(system.given[k] for k in sources),
        A=(rates @ solution)[:, storages] * scale,
        B=(rates @ solution)[:, sources],
        C=outputs[:, storages] * scale,
        D=outputs[:, sources],
    )


# -- the descriptor-system oracle --------------------------------------------------------------------
# A linear bond graph with numeric values is a linear DAE ``E z' = A z + B u`` in the effort and flow
# of every bond and the state of every storage, assembled here from the laws of convention_version 1
# (README.md "Conventions") without the engine: a 0-junction equal efforts and a signed flow sum of
# zero, a 1-junction equal flows and a signed effort sum of zero, a TF (bond a in, b out)
# ``e_a = m e_b, f_b = m f_a``, a GY ``e_a = r f_b, e_b = r f_a``, an R ``e = R f_in``, a C
# ``dq/dt = f_in, e = q/C``, an I ``dp/dt = e, f_in = p/I``, an Se / Df a given effort and an Sf / De
# a given flow (the flow along the bond, whichever way it points). Every end of a bond gives one
# equation and each storage one more, so the pencil ``s E - A`` is square.

PRIME = 2**61 - 1  # a Mersenne prime: the pencil's rational determinant, reduced modulo it
S0 = 0.37 + 1.1j  # a generic point, off the real axis


def s_points(count: int) -> list[complex]:
    """``count`` generic points on a spiral around the origin, none on the real axis."""
    return [(0.6 + 0.2 * k) * complex(np.exp(1j * (0.7 + 2.1 * k))) for k in range(count)]


@dataclass(frozen=True)
class Pencil:
    """``s E - A`` of a linear bond graph, exact, and its inputs ``B``.

    Unknowns: ``e_i = 2 i`` and ``f_i = 2 i + 1`` for bond i (0-based), then
    one state per C and I in element order (named in ``states``). ``rows``
    are the rows of ``A`` (sparse); ``dynamic[k]`` is the row
    ``x_k' = A[row] z`` of the k-th storage, where ``E`` has its one entry,
    and every other row reads ``0 = A[row] z + B[row] u``. ``owner`` names
    the element of each row. ``sources`` pairs each Se and Sf, in element
    order, with its row ``0 = e - u`` (``f - u``): the input named after the
    source (:func:`build` drives each source by an input of its name).
    """

    rows: tuple[dict[int, Fraction], ...]
    dynamic: tuple[int, ...]
    owner: tuple[str, ...]
    bonds: int
    states: tuple[str, ...] = ()
    sources: tuple[tuple[str, int], ...] = ()

    @property
    def size(self) -> int:
        return len(self.rows)

    @property
    def storages(self) -> int:
        return len(self.dynamic)

    @property
    def inputs(self) -> tuple[str, ...]:
        return tuple(name for name, _ in self.sources)

    def numeric(self) -> tuple[np.ndarray, np.ndarray]:
        """``E`` and ``A`` as floats."""
        A = np.zeros((self.size, self.size))
        E = np.zeros((self.size, self.size))
        for r, row in enumerate(self.rows):
            for c, x in row.items():
                A[r, c] += float(x)
        for k, r in enumerate(self.dynamic):
            E[r, 2 * self.bonds + k] = 1.0
        return E, A

    def input_matrix(self) -> np.ndarray:
        """``B``: a source's row reads ``0 = e - u`` (or ``f - u``), so ``B`` holds -1 there."""
        B = np.zeros((self.size, len(self.sources)))
        for j, (_, r) in enumerate(self.sources):
            B[r, j] = -1.0
        return B

    def column(self, output: str) -> int:
        """The unknown an output names: ``eN`` / ``fN`` (bond N, 1-based) or a storage's ``X.q`` / ``X.p``."""
        if output in self.states:
            return 2 * self.bonds + self.states.index(output)
        return 2 * (int(output[1:]) - 1) + (output[0] == "f")

    def response(self, s: complex, outputs: Sequence[str]) -> np.ndarray:
        """``G(s)``: each output's response to each input, ``(s E - A)^{-1} B`` at those unknowns."""
        E, A = self.numeric()
        z = np.linalg.solve(s * E - A, self.input_matrix().astype(complex))
        return z[[self.column(name) for name in outputs], :]


def pencil(spec: GraphSpec) -> Pencil:
    """The laws of ``spec`` (convention_version 1) as a :class:`Pencil`, without the engine."""
    kinds = spec.kinds()
    values = {name: value for name, _, value in spec.elements}
    at: dict[str, list[int]] = {name: [] for name in kinds}
    for i, (tail, head) in enumerate(spec.bonds):
        at[tail].append(i)
        at[head].append(i)

    def inward(i: int, name: str) -> Fraction:  # +1 if bond i points at name
        return Fraction(1) if spec.bonds[i][1] == name else Fraction(-1)

    def value(name: str) -> Fraction:
        return Fraction(float(values[name]))  # type: ignore[arg-type]  # exact: a float is a dyadic rational

    n = len(spec.bonds)
    storages = [name for name, kind in kinds.items() if kind in ("C", "I")]
    state = {name: 2 * n + k for k, name in enumerate(storages)}
    rows: list[dict[int, Fraction]] = []
    owner: list[str] = []
    dynamic: dict[str, int] = {}
    sources: list[tuple[str, int]] = []
    one = Fraction(1)
    for name, kind in kinds.items():
        bonds = at[name]
        if kind in ("0", "1"):
            common, other = (0, 1) if kind == "0" else (1, 0)  # 0: efforts equal, 1: flows equal
            rows += [{2 * bonds[0] + common: one, 2 * b + common: -one} for b in bonds[1:]]
            rows.append({2 * b + other: inward(b, name) for b in bonds})
        elif kind in ("TF", "GY"):
            (a,) = [b for b in bonds if spec.bonds[b][1] == name]  # a points in
            (b,) = [b for b in bonds if spec.bonds[b][0] == name]  # b points out
            m = value(name)
            if kind == "TF":  # e_a = m e_b, f_b = m f_a
                rows += [{2 * a: one, 2 * b: -m}, {2 * b + 1: one, 2 * a + 1: -m}]
            else:  # e_a = r f_b, e_b = r f_a
                rows += [{2 * a: one, 2 * b + 1: -m}, {2 * b: one, 2 * a + 1: -m}]
        else:
            (i,) = bonds
            e, f, sign = 2 * i, 2 * i + 1, inward(i, name)
            if kind == "R":  # e = R f_in
                rows.append({e: one, f: -value(name) * sign})
            elif kind in ("Se", "Df"):  # the effort is given (zero in the homogeneous pencil)
                if kind == "Se":
                    sources.append((name, len(rows)))
                rows.append({e: one})
            elif kind in ("Sf", "De"):  # the flow is given
                if kind == "Sf":
                    sources.append((name, len(rows)))
                rows.append({f: one})
            elif kind == "C":  # e = q/C, dq/dt = f_in
                rows.append({e: one, state[name]: -one / value(name)})
                owner.append(name)
                dynamic[name] = len(rows)
                rows.append({f: sign})
            elif kind == "I":  # f_in = p/I, dp/dt = e
                rows.append({f: sign, state[name]: -one / value(name)})
                owner.append(name)
                dynamic[name] = len(rows)
                rows.append({e: one})
            else:
                raise ValueError(f"pencil: a linear element with a numeric value expected, found {name!r} ({kind})")
        owner += [name] * (len(rows) - len(owner))
    assert len(rows) == 2 * n + len(storages), "every bond end gives one equation and every storage one more"
    names = tuple(f"{name}.{'q' if kinds[name] == 'C' else 'p'}" for name in storages)
    return Pencil(tuple(rows), tuple(dynamic[name] for name in storages), tuple(owner), n, names, tuple(sources))


def _modular(x: Fraction) -> int:
    return x.numerator % PRIME * pow(x.denominator % PRIME, -1, PRIME) % PRIME


def _det_mod(matrix: list[list[int]]) -> int:
    """The determinant modulo PRIME, by Gaussian elimination (rows are consumed)."""
    det = 1
    size = len(matrix)
    for column in range(size):
        pivot = next((r for r in range(column, size) if matrix[r][column]), None)
        if pivot is None:
            return 0
        if pivot != column:
            matrix[column], matrix[pivot] = matrix[pivot], matrix[column]
            det = -det
        top = matrix[column]
        det = det * top[column] % PRIME
        inverse = pow(top[column], -1, PRIME)
        for r in range(column + 1, size):
            row = matrix[r]
            if row[column]:
                factor = row[column] * inverse % PRIME
                for c in range(column, size):
                    if top[c]:
                        row[c] = (row[c] - factor * top[c]) % PRIME
    return det % PRIME


def pencil_order(spec: GraphSpec | Pencil) -> int | None:
    """``deg det(s E - A)``, or None when the pencil is singular (no model for arbitrary inputs).

    Exact over the rationals up to the (negligible) chance that PRIME divides
    the leading coefficient: ``det(s E - A)`` has degree at most the number n
    of storages (the rank of E), so its values at ``s = 0 .. n`` decide it, and
    the degree is the last k with a nonzero k-th forward difference at 0. A
    numeric rank or eigenvalue count would have to tell the infinite
    eigenvalues of a higher-index pencil (a storage tied to a source:
    ``q = C u``) from large finite ones.

    Examples
    --------
    >>> rlc = GraphSpec(
    ...     (("V", "Se", None), ("J", "1", None), ("R1", "R", 2.0), ("L1", "I", 0.5), ("C1", "C", 0.1)),
    ...     (("V", "J"), ("J", "R1"), ("J", "L1"), ("J", "C1")),
    ... )
    >>> pencil_order(rlc)
    2
    >>> across = GraphSpec((("V", "Se", None), ("J", "0", None), ("C1", "C", 1.0)), (("V", "J"), ("J", "C1")))
    >>> pencil_order(across)  # q = C u: no dynamics
    0
    >>> two = GraphSpec((("V", "Se", None), ("J", "1", None), ("W", "Se", None)), (("V", "J"), ("J", "W")))
    >>> pencil_order(two) is None  # the common flow is free
    True
    """
    p = spec if isinstance(spec, Pencil) else pencil(spec)
    base = [[0] * p.size for _ in range(p.size)]
    for r, row in enumerate(p.rows):
        for c, x in row.items():
            base[r][c] = (base[r][c] - _modular(x)) % PRIME  # the rows of -A
    samples = []
    for s in range(p.storages + 1):
        matrix = [list(row) for row in base]
        for k, r in enumerate(p.dynamic):
            column = 2 * p.bonds + k
            matrix[r][column] = (matrix[r][column] + s) % PRIME
        samples.append(_det_mod(matrix))
    if not any(samples):
        return None
    degree = 0
    differences = samples
    for k in range(1, p.storages + 1):
        differences = [(b - a) % PRIME for a, b in itertools.pairwise(differences)]
        if differences[0]:
            degree = k
    return degree


def finite_eigenvalues(spec: GraphSpec | Pencil, order: int) -> np.ndarray:
    """The ``order`` finite generalized eigenvalues of ``(A, E)`` (QZ): the smallest in modulus.

    The count comes from :func:`pencil_order`, so no threshold has to tell
    an infinite eigenvalue, perturbed by rounding, from a large finite one.
    """
    import scipy.linalg

    if order == 0:
        return np.zeros(0, dtype=complex)
    E, A = (spec if isinstance(spec, Pencil) else pencil(spec)).numeric()
    alpha, beta = scipy.linalg.eig(A, E, right=False, homogeneous_eigvals=True)
    modulus = np.abs(alpha) / np.maximum(np.abs(beta), 1e-300)
    chosen = np.argsort(modulus)[:order]
    return (alpha[chosen] / beta[chosen]).astype(complex)


def states_determined(spec: GraphSpec) -> bool:
    """For a singular pencil: whether its free directions leave every storage state alone.

    The right kernel of ``s E - A`` at a generic ``s``, found by SVD. Where it
    has no component on a state, the states are fixed and the free variables
    are bond variables only (the common effort of a floating circuit, a flow
    circulating in a ring of bare bonds): the bond variables have no unique
    value, and the engine refuses the graph even when no output needs them.
    """
    p = pencil(spec)
    E, A = p.numeric()
    _, singular, vh = np.linalg.svd(S0 * E - A)
    kernel = vh[singular <= 1e-9 * singular[0]]
    return bool(np.all(np.abs(kernel[:, 2 * p.bonds :]) <= 1e-9))


def revalued(spec: GraphSpec, seed: int) -> GraphSpec:
    """``spec`` with generic values: R, C, I uniform in [0.5, 2], TF / GY moduli of either sign.

    Generic values keep a loop of two-ports from having a gain of exactly one
    (TF 2 and TF 0.5 in one ring), which makes the pencil singular at those
    values only.
    """
    rng = random.Random(seed)
    rows = []
    for name, kind, value in spec.elements:
        if kind in ("R", "C", "I"):
            value = rng.uniform(0.5, 2.0)
        elif kind in ("TF", "GY"):
            value = rng.choice((-1.0, 1.0)) * rng.uniform(0.5, 2.0)
        rows.append((name, kind, value))
    return GraphSpec(tuple(rows), spec.bonds)


def check_dynamics(spec: GraphSpec, order: int, system: LinearSystem, path: str, rtol: float = 1e-7) -> None:
    """``system`` has ``order`` states and the finite spectrum of the pencil.

    ``rtol`` bounds the spread of ``det(s E - A) / det(s I - A_engine)`` over a
    few ``s``; eigenvalues, which move with the square root of a perturbation
    where they are double, get ``1e-6`` at the default and more with it.
    """
    assert len(system.states) == order, f"{path}: {len(system.states)} states, the pencil {order}: {spec}"
    if not order:
        return
    from scipy.optimize import linear_sum_assignment

    found_A = np.asarray(system.A, dtype=float)
    expected = finite_eigenvalues(spec, order)
    found = np.linalg.eigvals(found_A)
    cost = np.abs(expected[:, None] - found[None, :])
    rows, columns = linear_sum_assignment(cost)
    spread = 1e-6 * max(1.0, float(np.sqrt(rtol / 1e-7)))
    assert np.all(cost[rows, columns] <= spread * (1.0 + np.abs(expected[rows]))), (path, spec, expected, found)
    # det(s E - A) = c det(s I - A_engine): the same characteristic polynomial up to a constant
    E, A = pencil(spec).numeric()
    ratios = [np.linalg.det(s * E - A) / np.linalg.det(s * np.eye(order) - found_A) for s in s_points(order + 2)]
    assert abs(ratios[0]) > 1e-12, (path, spec, ratios)
    np.testing.assert_allclose(ratios, ratios[0], rtol=rtol, err_msg=f"{path}: det(sE - A) / det(sI - A): {spec}")
