"""Bond graphs of any size for benchmarks: a ladder chain and a 2-D mesh.

Both are built with the public Python API (:meth:`BondGraph.add` and
:meth:`BondGraph.connect`) and give every element its own numeric value, so
that each model can be derived symbolically, linearized and simulated.

Examples
--------
>>> from benchmarks.models import chain, mesh
>>> chain(4)
BondGraph('chain4', 12 elements, 11 bonds)
>>> [e.name for e in chain(4).elements if e.kind in ("I", "C")]
['I1', 'C2', 'I3', 'C4']
>>> mesh(2, 2)
BondGraph('mesh2x2', 27 elements, 27 bonds)
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from bondgraph import BondGraph

__all__ = [
    "LOAD_RESISTANCE",
    "chain",
    "chain_arrays",
    "chain_storage_names",
    "chain_values",
    "coupled_loops",
    "cubic_chain",
    "compliance_value",
    "inertia_value",
    "mesh",
    "mesh_counts",
    "resistance_value",
]

LOAD_RESISTANCE = 1.0
"""Value of the load resistor ``RL`` at the end of every chain."""


def inertia_value(k: int) -> float:
    """The value of inertia ``I{k}``: ``1.0 + 0.01 k``."""
    return 1.0 + 0.01 * k


def compliance_value(k: int) -> float:
    """The value of compliance ``C{k}``: ``0.5 + 0.01 k``."""
    return 0.5 + 0.01 * k


def resistance_value(k: int) -> float:
    """The value of resistor ``R{k}``: ``0.3 + 0.001 k``."""
    return 0.3 + 0.001 * k


def chain_storage_names(n: int) -> list[str]:
    """The storages of ``chain(n)`` in element order: ``I1, C2, I3, C4, ...``.

    Examples
    --------
    >>> chain_storage_names(3)
    ['I1', 'C2', 'I3']
    """
    return [f"I{k}" if k % 2 else f"C{k}" for k in range(1, n + 1)]


def chain_values(n: int) -> dict[str, float]:
    """Element name -> value for every storage and resistor of ``chain(n)``.

    Examples
    --------
    >>> chain_values(2)
    {'I1': 1.01, 'R1': 0.301, 'C2': 0.52, 'RL': 1.0}
    """
    values: dict[str, float] = {}
    for k in range(1, n + 1):
        if k % 2:
            values[f"I{k}"] = inertia_value(k)
            values[f"R{k}"] = resistance_value(k)
        else:
            values[f"C{k}"] = compliance_value(k)
    values["RL"] = LOAD_RESISTANCE
    return values


def chain(n: int, *, symbolic: bool = True) -> BondGraph:
    """A ladder of ``n`` storages: ``E -> 1[I1, R1] -> 0[C2] -> 1[I3, R3] -> 0[C4] -> ...``.

    The effort source ``E`` (input ``u``) drives a 1-junction ``s1`` that
    carries inertia ``I1`` and resistor ``R1``; it feeds a 0-junction ``s2``
    with compliance ``C2``, which feeds the 1-junction ``s3`` with ``I3`` and
    ``R3``, and so on: storage ``k`` sits on junction ``s{k}``, an inertia
    with a series resistor on a 1-junction for odd ``k``, a compliance on a
    0-junction for even ``k``. A load resistor ``RL`` closes the last
    junction. Every bond points along the chain (from the source towards
    the load) and from each junction to its elements, so every storage is in
    integral causality and the order is ``n``.

    Values: ``I_k = 1.0 + 0.01 k``, ``C_k = 0.5 + 0.01 k``,
    ``R_k = 0.3 + 0.001 k``, ``RL = 1.0``.

    Parameters
    ----------
    n : int
        Number of storages (at least 1).
    symbolic : bool
        True (the default): every element's value is a number, so it becomes
        its own parameter symbol (``I1``, ``C2`` ...) in the equations, with
        the number attached. False: every value is given as the text of the
        number (``"1.01"``), so the equations carry plain numbers and no
        parameter symbols; the structure and the values are the same.

    Returns
    -------
    BondGraph
        Named ``chain{n}``, with ``2 n + ceil(n / 2) + 2`` elements (the
        source, ``n`` junctions, ``n`` storages, a resistor per inertia and
        ``RL``) and one bond fewer than elements (it is a tree).

    Examples
    --------
    >>> bg = chain(3)
    >>> [str(b) for b in bg.bonds[:4]]
    ['bond 1 (E -> s1)', 'bond 2 (s1 -> I1)', 'bond 3 (s1 -> R1)', 'bond 4 (s1 -> s2)']
    >>> bg.element("C2").value
    0.52
    """
    if not isinstance(n, int) or isinstance(n, bool) or n < 1:
        raise ValueError(f"chain(n): expected a whole number n >= 1, found {n!r}")
    values = chain_values(n)
    bg = BondGraph(f"chain{n}", description=f"ladder of {n} alternating I and C storages")

    def value_of(name: str) -> float | str:
        return values[name] if symbolic else repr(values[name])

    return _ladder(bg, n, lambda name: {"value": value_of(name)})


def _ladder(bg: BondGraph, n: int, fields: Callable[[str], dict[str, object]]) -> BondGraph:
    """Add the ladder of :func:`chain` to ``bg``; ``fields(name)`` gives each storage's and resistor's fields."""
    bg.add("E", "Se", input="u")
    previous = "E"
    for k in range(1, n + 1):
        junction = f"s{k}"
        bg.add(junction, "1" if k % 2 else "0")
        bg.connect(previous, junction)
        ports = [(f"I{k}", "I"), (f"R{k}", "R")] if k % 2 else [(f"C{k}", "C")]
        for name, kind in ports:
            bg.add(name, kind, **fields(name))
            bg.connect(junction, name)
        previous = junction
    bg.add("RL", "R", **fields("RL"))
    bg.connect(previous, "RL")
    return bg


def mesh_counts(rows: int, cols: int) -> dict[str, int]:
    """How many nodes, edges, storages and resistors ``mesh(rows, cols)`` has.

    Examples
    --------
    >>> mesh_counts(2, 3)
    {'nodes': 6, 'edges': 7, 'C': 6, 'I': 7, 'R': 14, 'states': 13}
    """
    nodes = rows * cols
    edges = rows * (cols - 1) + cols * (rows - 1)
    return {"nodes": nodes, "edges": edges, "C": nodes, "I": edges, "R": nodes + edges + 1,
            "states": nodes + edges}


def mesh(rows: int, cols: int) -> BondGraph:
    """A ``rows x cols`` grid network with loops in its junction structure.

    Every grid node ``(i, j)`` is a 0-junction ``n_i_j`` (common effort: a
    node potential) with a compliance ``C_i_j`` and a resistor ``Rg_i_j`` to
    ground. Every edge between two neighbouring nodes is a 1-junction
    (common flow: the edge current) with an inertia and a resistor in series:
    ``h_i_j`` (``Lh_i_j``, ``Rh_i_j``) joins ``(i, j)`` to ``(i, j+1)`` and
    ``v_i_j`` (``Lv_i_j``, ``Rv_i_j``) joins ``(i, j)`` to ``(i+1, j)``.
    An effort source ``E`` (input ``u``) drives the corner node ``(0, 0)``
    through a 1-junction ``src`` with a source resistance ``Rs``, so the
    source does not fix a node potential (which would put ``C_0_0`` in
    derivative causality).

    Every node has a compliance (integral causality sets its effort) and every
    edge an inertia (integral causality sets its flow), so the loops of the
    grid close through storages only: the causality is all integral, with no
    algebraic loop and no dependent storage. The order is
    ``#C + #I = rows*cols + edges`` (see :func:`mesh_counts`). Bond arrows point
    from lower to higher node index through each edge, and from each
    junction to its elements; the network is passive, so every eigenvalue of
    its A matrix has a negative real part.

    Values: compliances ``0.5 + 0.01 k``, inertias ``1.0 + 0.01 k``,
    resistors ``0.3 + 0.001 k`` (node resistors to ground ``2.0 + 0.01 k``),
    with ``k`` counting the elements of each kind in the order they are added.

    Parameters
    ----------
    rows, cols : int
        Grid size, each at least 1 (and at least 2 nodes in all).

    Examples
    --------
    >>> bg = mesh(2, 2)
    >>> sum(e.kind in ("C", "I") for e in bg.elements)
    8
    """
    for label, size in (("rows", rows), ("cols", cols)):
        if not isinstance(size, int) or isinstance(size, bool) or size < 1:
            raise ValueError(f"mesh: expected {label} to be a whole number >= 1, found {size!r}")
    if rows * cols < 2:
        raise ValueError(f"mesh: expected at least 2 nodes, found {rows} x {cols}")
    bg = BondGraph(f"mesh{rows}x{cols}", description=f"{rows} x {cols} grid of RC nodes and RL edges")
    counter = {"C": 0, "I": 0, "R": 0, "G": 0}

    def next_value(kind: str) -> float:
        counter[kind] += 1
        k = counter[kind]
        return {"C": compliance_value, "I": inertia_value, "R": resistance_value}.get(
            kind, lambda k: 2.0 + 0.01 * k
        )(k)

    for i in range(rows):
        for j in range(cols):
            node = f"n_{i}_{j}"
            bg.add(node, "0")
            bg.add(f"C_{i}_{j}", "C", value=next_value("C"))
            bg.add(f"Rg_{i}_{j}", "R", value=next_value("G"))
            bg.connect(node, f"C_{i}_{j}")
            bg.connect(node, f"Rg_{i}_{j}")

    def edge(name: str, inductor: str, resistor: str, tail: str, head: str) -> None:
        bg.add(name, "1")
        bg.add(inductor, "I", value=next_value("I"))
        bg.add(resistor, "R", value=next_value("R"))
        bg.connect(tail, name)
        bg.connect(name, inductor)
        bg.connect(name, resistor)
        bg.connect(name, head)

    bg.add("E", "Se", input="u").add("src", "1").add("Rs", "R", value=next_value("R"))
    bg.connect("E", "src")
    bg.connect("src", "Rs")
    bg.connect("src", "n_0_0")
    for i in range(rows):
        for j in range(cols):
            if j + 1 < cols:
                edge(f"h_{i}_{j}", f"Lh_{i}_{j}", f"Rh_{i}_{j}", f"n_{i}_{j}", f"n_{i}_{j + 1}")
            if i + 1 < rows:
                edge(f"v_{i}_{j}", f"Lv_{i}_{j}", f"Rv_{i}_{j}", f"n_{i}_{j}", f"n_{i + 1}_{j}")
    return bg


def cubic_chain(n: int) -> BondGraph:
    """``chain(n)`` with every compliance a hardening spring: ``e = k q + k3 q**3``.

    The structure, names, bond directions and the inertias and resistors are
    those of :func:`chain`; compliance ``C{k}`` gets the law
    ``k*q + 0.5*q**3`` with its stiffness ``k = 1 / (0.5 + 0.01 k)`` (that of
    the linear chain's compliance) written as a number, since local
    parameters of one name must have one value in a model. The model is
    nonlinear; at ``q = 0`` its linearization is ``chain(n)``'s.

    Examples
    --------
    >>> cubic_chain(2).element("C2").law
    '1.923076923076923*q + 0.5*q**3'
    """
    if not isinstance(n, int) or isinstance(n, bool) or n < 1:
        raise ValueError(f"cubic_chain(n): expected a whole number n >= 1, found {n!r}")
    bg = BondGraph(f"cubic_chain{n}", description=f"ladder of {n} storages with hardening springs")
    values = chain_values(n)

    def fields(name: str) -> dict[str, object]:
        if name.startswith("C"):
            return {"law": f"{1.0 / values[name]!r}*q + 0.5*q**3"}
        return {"value": values[name]}

    return _ladder(bg, n, fields)


def _chain_ends(n: int, count: int) -> tuple[np.ndarray, np.ndarray]:
    """The bonds of ``chain_arrays(n)`` (``count`` elements) as position arrays, cell by cell.

    Cell ``k`` starts with its junction at position ``1 + 3 (k // 2) + 2 ((k - 1) // 2)``
    (odd cells hold three elements, even cells two); its bonds run from the
    previous junction (or the source) to it, then from it to its storage, and
    in odd cells to its resistor.
    """
    k = np.arange(1, n + 1)
    junction = 1 + 3 * (k // 2) + 2 * ((k - 1) // 2)
    previous = np.concatenate([[0], junction[:-1]])
    cell_tails = np.stack([previous, junction, junction], axis=1)
    cell_heads = np.stack([junction, junction + 1, junction + 2], axis=1)
    used = np.stack([np.ones(n, bool), np.ones(n, bool), k % 2 == 1], axis=1)
    tails = np.append(cell_tails[used], junction[-1])
    heads = np.append(cell_heads[used], count - 1)
    return tails, heads


def coupled_loops(loops: int) -> BondGraph:
    """A resistive ladder between two capacitors: ``loops`` coupled algebraic loop unknowns.

    An effort source ``E`` (input ``u``) drives a 1-junction ``src`` with an
    inductor ``L`` and a resistor ``R0``, into node ``n0`` (a 0-junction with
    capacitor ``Ca``). From there ``loops + 1`` sections follow, each a
    1-junction ``j{i}`` with a series resistor ``Rs{i}`` and then a node
    ``n{i}`` (0-junction) with a shunt resistor ``Rp{i}``; the last node also
    carries capacitor ``Cb``. The capacitors fix the efforts of ``n0`` and of
    the last node; the ``loops`` nodes between them have efforts that no
    storage fixes, so the resistors' causality is a free choice and the
    ladder's equations form one strongly connected set: ``loops`` algebraic
    loop unknowns, solved together. Every value is a number attached to its
    own parameter symbol (as in :func:`chain`), so the derivation works with
    symbolic resistances. States: ``L.p``, ``Ca.q``, ``Cb.q``.

    Examples
    --------
    >>> bg = coupled_loops(4)
    >>> sum(e.kind == "R" for e in bg.elements)
    11
    """
    if not isinstance(loops, int) or isinstance(loops, bool) or loops < 1:
        raise ValueError(f"coupled_loops(loops): expected a whole number >= 1, found {loops!r}")
    bg = BondGraph(f"loops{loops}", description=f"resistive ladder with {loops} coupled loop unknowns")
    bg.add("E", "Se", input="u").add("src", "1").add("L", "I", value=1.0).add("R0", "R", value=0.5)
    bg.add("n0", "0").add("Ca", "C", value=0.5)
    for a, b in (("E", "src"), ("src", "L"), ("src", "R0"), ("src", "n0"), ("n0", "Ca")):
        bg.connect(a, b)
    previous = "n0"
    for i in range(1, loops + 2):
        bg.add(f"j{i}", "1").add(f"Rs{i}", "R", value=1.0 + 0.1 * i)
        bg.add(f"n{i}", "0").add(f"Rp{i}", "R", value=2.0 + 0.1 * i)
        for a, b in ((previous, f"j{i}"), (f"j{i}", f"Rs{i}"), (f"j{i}", f"n{i}"), (f"n{i}", f"Rp{i}")):
            bg.connect(a, b)
        previous = f"n{i}"
    bg.add("Cb", "C", value=0.25)
    bg.connect(previous, "Cb")
    return bg


def chain_arrays(n: int) -> BondGraph:
    """``chain(n)``, built in one call of :meth:`BondGraph.from_arrays`.

    The same model (``chain_arrays(n).same_as(chain(n))``): the elements and
    bonds in the same order, with the same values. It is the way to build a
    chain of a million storages in seconds.

    Examples
    --------
    >>> chain_arrays(5).same_as(chain(5))
    True
    """
    if not isinstance(n, int) or isinstance(n, bool) or n < 1:
        raise ValueError(f"chain_arrays(n): expected a whole number n >= 1, found {n!r}")
    names, kinds, values = ["E"], ["Se"], [None]
    for k in range(1, n + 1):
        if k % 2 == 1:
            names += [f"s{k}", f"I{k}", f"R{k}"]
            kinds += ["1", "I", "R"]
            values += [None, inertia_value(k), resistance_value(k)]
        else:
            names += [f"s{k}", f"C{k}"]
            kinds += ["0", "C"]
            values += [None, compliance_value(k)]
    names.append("RL")
    kinds.append("R")
    values.append(LOAD_RESISTANCE)
    inputs: list[str | None] = ["u"] + [None] * (len(names) - 1)
    tails, heads = _chain_ends(n, len(names))
    return BondGraph.from_arrays(
        names, kinds, tails, heads, values=values, inputs=inputs, name=f"chain{n}",
        description=f"ladder of {n} alternating I and C storages",
    )
