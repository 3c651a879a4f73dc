"""The order of a derived model equals the dynamic order of its bond graph, found without SCAP.

A linear bond graph with numeric values is a linear DAE ``E z' = A z + B u``
in the effort and flow of every bond and the state of every storage
(convention_version 1, README.md "Conventions"): a 0-junction equal efforts
and a signed flow sum of zero, a 1-junction equal flows and a signed effort
sum of zero, a TF (bond a in, b out) ``e_a = m e_b, f_b = m f_a``, a GY
``e_a = r f_b, e_b = r f_a``, an R ``e = R f_in``, a C ``dq/dt = f_in,
e = q/C``, an I ``dp/dt = e, f_in = p/I``, an Se / Df a given effort and an
Sf / De a given flow. Every end of a bond gives one equation and each storage
one more, so the pencil ``s E - A`` is square. It is assembled in
``strategies.py`` (:func:`strategies.pencil`), which ``test_oracle.py`` shares
to compare transfer functions as well.

The oracle (:func:`pencil_order`) knows nothing of causality: the graph has a
model for arbitrary inputs exactly when the pencil is regular
(``det(s E - A)`` is not identically zero), and then its dynamic order, the
number of independent storages, is the degree of that determinant. The degree
is computed exactly: every float is a dyadic rational, so the determinant of
the pencil is a polynomial with rational coefficients; it is evaluated at
``s = 0, 1, ..., n`` (n storages bound the degree) modulo a large prime and
the degree read off the forward differences. A numeric rank or eigenvalue
count would have to tell the infinite eigenvalues of a higher-index pencil
(a storage tied to a source: ``q = C u``) from large finite ones.

The dynamics are then compared entry-wise independently of the state
coordinates: the finite generalized eigenvalues of ``(A, E)`` (by QZ, the
``order`` smallest in modulus) with the eigenvalues of ``A`` of the symbolic
path (``derive_equations(bg).linearize()``) and of the sparse path
(``sparse_linearize(bg, dense=True)``), and ``det(s E - A)`` with
``det(s I - A_engine)`` at a few complex ``s`` (their ratio is one constant).

Values are redrawn uniformly from [0.5, 2] (moduli with either sign) so that
no loop of transformers has gain exactly one and no two branches cancel.

Outcomes accepted, each decided by the pencil, not by the engine:

* regular pencil: a model of exactly its order and spectrum, on both paths;
* singular pencil: a :class:`bondgraph.BondGraphError`, even when no output
  is asked for (a short-circuited source must not pass unseen).

The smallest graphs that once broke these rules are pinned at the end: storages
tied in a ring of junctions (an inertia a lossless gyrator ring holds at zero,
a capacitor a bare branch holds at zero voltage) and a shorted source.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import currently_in_test_context, event, given
from hypothesis import strategies as st
from strategies import (
    GraphSpec,
    build,
    check_dynamics,
    finite_eigenvalues,
    fixed,
    graph_specs,
    junction_ring,
    network_specs,
    pencil,
    pencil_order,
    revalued,
    states_determined,
)
from test_random_graphs import CAPACITOR_LOOP, GY_LOOP, TIED_STORAGES

from bondgraph import BondGraphError, derive_equations, sparse_linearize
from bondgraph.linear import LinearSystem

KINDS = ("Se", "Sf", "R", "C", "I", "De", "Df")


# -- the graphs -----------------------------------------------------------------------------------
def tied_ring(spec: GraphSpec) -> bool:
    """Storages tied in a ring of junctions, decided without the engine.

    The junctions close a ring and the storages are not all independent: the
    pencil is regular but of lower order than the number of C and I (two
    capacitors in a loop beside an inertia fed by a flow source, an inertia
    whose flow a lossless gyrator ring holds at zero). The engine once refused
    this class; the graphs pinned below keep it derived.
    """
    order = pencil_order(spec)
    return junction_ring(spec) and order is not None and order < pencil(spec).storages


# -- the comparison -------------------------------------------------------------------------------
def note(what: str) -> None:
    if currently_in_test_context():
        event(what)


def bond_outputs(spec: GraphSpec) -> list[str]:
    return [f"{kind}{i + 1}" for i in range(len(spec.bonds)) for kind in "ef"]


def derive(spec: GraphSpec, path: str, outputs: list[str] | None = None) -> LinearSystem:
    bg = build(spec)
    if path == "symbolic":
        return derive_equations(bg, outputs=outputs).linearize()
    return sparse_linearize(bg, outputs=outputs, dense=True)


def check(spec: GraphSpec) -> None:
    """Both paths: a model of the pencil's order and spectrum where it is regular, a refusal where not."""
    order = pencil_order(spec)
    note("regular pencil" if order is not None else "singular pencil")
    for path in ("symbolic", "sparse"):
        try:
            system = derive(spec, path)
        except BondGraphError as error:
            if order is not None:
                raise AssertionError(
                    f"{path}: refused, but the pencil is regular of order {order}: {spec}: {error}"
                ) from error
            note(f"{path}: singular pencil, refused ({type(error).__name__})")
            continue
        assert order is not None, f"{path}: a model of {len(system.states)} states for a singular pencil: {spec}"
        note(f"{path}: derived")
        check_dynamics(spec, order, system, path)


@pytest.mark.slow
@fixed(140)
@given(graph_specs(kinds=KINDS, max_junctions=4, max_loops=2, max_ports=2), st.integers(0, 2**32))
def test_junction_graphs_have_the_order_of_their_pencil(spec: GraphSpec, seed: int) -> None:
    check(revalued(spec, seed))


@pytest.mark.slow
@fixed(20)
@given(
    network_specs(
        kinds=("C", "I", "R", "Se", "Sf"), max_nodes=2, max_branches=3, max_shunts=1, max_transformers=1,
        max_resistors=3,
    ),
    st.integers(0, 2**32),
)
def test_networks_have_the_order_of_their_pencil(spec: GraphSpec, seed: int) -> None:
    check(revalued(spec, seed))


# -- the oracle on hand-derived graphs ----------------------------------------------------------------
def spec_of(elements: list[tuple[str, str, float | None]], bonds: list[tuple[str, str]]) -> GraphSpec:
    return GraphSpec(tuple(elements), tuple(bonds))


# Z1 and Z2 share one effort e (the bare bond Z2 -> Z1); the gyrator between them gives e = r f_b and
# e = r f_a, so f_a = f_b = e/r, and Z1 passes f_a on through the bare bond: Z2 receives f_b, returns
# f_a, and nothing is left for I1. Its flow p/I is 0, so p = 0 and e = dp/dt = 0: one storage, no state.
GY_RING = spec_of(
    [("Z1", "0", None), ("Z2", "0", None), ("GY1", "GY", 1.5), ("I1", "I", 0.8)],
    [("Z1", "GY1"), ("GY1", "Z2"), ("Z2", "Z1"), ("I1", "Z2")],
)

# nodes Z1, Z2; branches O1 (I1), O3 (C2), O4 (R1) and O2, a bare 1-junction with both bonds out
# (e_Z1 + e_Z2 = 0). C2 points into O3 and so do both node bonds: e_C2 = -(e_Z1 + e_Z2) = 0, so q2 = 0
# and C2 is dependent. I1 and R1 close a loop through the nodes: dp/dt = -(R1/I1) p.
HELD_CAPACITOR = spec_of(
    [("Z1", "0", None), ("Z2", "0", None), ("O1", "1", None), ("I1", "I", 1.25), ("O2", "1", None),
     ("O3", "1", None), ("C2", "C", 1.5), ("O4", "1", None), ("R1", "R", 0.75)],
    [("O1", "Z2"), ("I1", "O1"), ("O2", "Z1"), ("O2", "Z2"), ("Z1", "O3"), ("Z2", "O3"), ("C2", "O3"),
     ("O4", "Z1"), ("Z2", "O4"), ("R1", "O4"), ("Z1", "O1")],
)

# Se1 on O1, whose other two bonds Z1 -> O1 -> Z2 are short-circuited by the bare bond Z2 -> Z1:
# O1 gives u + e_Z1 - e_Z2 = u = 0, a constraint on the input, and leaves the common effort free.
SHORTED_SOURCE = spec_of(
    [("Z1", "0", None), ("O1", "1", None), ("Z2", "0", None), ("Se1", "Se", None)],
    [("Z1", "O1"), ("O1", "Z2"), ("Z2", "Z1"), ("Se1", "O1")],
)


def test_the_pencil_counts_independent_storages() -> None:
    assert pencil_order(CAPACITOR_LOOP) == 2  # C1 and C2 share a voltage: C4 and one of them
    assert pencil_order(TIED_STORAGES) == 1  # C2, C3 tied, and I1 fed by the flow source
    assert pencil_order(GY_LOOP) == 0  # C1 in derivative causality
    assert pencil_order(GY_RING) == 0 and tied_ring(GY_RING)
    assert pencil_order(HELD_CAPACITOR) == 1 and tied_ring(HELD_CAPACITOR)
    assert pencil_order(SHORTED_SOURCE) is None and states_determined(SHORTED_SOURCE)
    np.testing.assert_allclose(finite_eigenvalues(HELD_CAPACITOR, 1), [-0.75 / 1.25], rtol=1e-12)


def test_the_symbolic_path_derives_the_held_capacitor() -> None:
    eqs = derive_equations(build(HELD_CAPACITOR))
    assert eqs.states == ("I1.p",) and [d.name for d in eqs.dependent] == ["C2"]
    np.testing.assert_allclose(eqs.linearize().A, [[-0.75 / 1.25]], rtol=1e-12)


def test_the_sparse_path_derives_the_held_capacitor() -> None:
    system = sparse_linearize(build(HELD_CAPACITOR), dense=True)
    np.testing.assert_allclose(system.A, [[-0.75 / 1.25]], rtol=1e-12)


@pytest.mark.parametrize("path", ["symbolic", "sparse"])
def test_an_inertia_held_by_a_gyrator_ring_has_no_state(path: str) -> None:
    assert len(derive(GY_RING, path).states) == 0


@pytest.mark.parametrize("path", ["symbolic", "sparse"])
def test_a_shorted_source_is_refused_when_its_bond_variables_are_asked_for(path: str) -> None:
    with pytest.raises(BondGraphError):
        derive(SHORTED_SOURCE, path, bond_outputs(SHORTED_SOURCE))


@pytest.mark.parametrize("path", ["symbolic", "sparse"])
def test_a_shorted_source_is_refused(path: str) -> None:
    with pytest.raises(BondGraphError):
        derive(SHORTED_SOURCE, path)
