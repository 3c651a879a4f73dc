"""An oracle for the linear derivations that knows nothing of causality: the descriptor system.

Every random linear bond graph here is derived three ways, and the three must agree:

* the symbolic path, ``derive_equations(bg, outputs).linearize()``;
* the sparse path, ``sparse_linearize(bg, outputs, dense=True)``;
* the descriptor system ``E z' = A z + B u`` assembled straight from the laws
  of the elements and junctions (:func:`strategies.pencil`, convention_version 1):
  an effort and a flow unknown for every bond, a state for every C and I,
  each source's input on the right-hand side. No causality, no substitution.

What is compared:

* the outcome: the engine derives a model exactly when the pencil ``s E - A``
  is regular (``det(s E - A)`` not identically zero: decided exactly by
  :func:`strategies.pencil_order`); a graph whose pencil is singular must be
  refused with a :class:`bondgraph.BondGraphError`, and a graph with a regular
  pencil must be derived;
* the dynamics: as many states as the degree of ``det(s E - A)``, and the
  eigenvalues of the engine's ``A`` equal to the finite generalized
  eigenvalues of ``(A, E)`` (:func:`strategies.check_dynamics`);
* the transfer functions from every input to every bond effort and flow and
  every storage's energy variable at ``s = 0.37j, 1.3 + 2j, 5j``, entry by entry:
  the oracle's ``(s E - A)^{-1} B`` against ``C (s I - A)^{-1} B + D`` of the
  engine (an input derivative ``u'`` counts as ``s u``). Transfer functions
  do not depend on the state coordinates, so half the graphs are derived in
  co-energy coordinates; in half, every other value is a model parameter
  (``value: k_R1``) rather than a number;
* the two paths against each other: the same states, inputs and outputs, and
  ``A``, ``B``, ``C``, ``D`` equal entry by entry.

The graphs come from ``strategies.py`` (junction trees with loops, TF and GY
two-ports, every linear 1-port with both half-arrows; networks of nodes and
branches), with their values redrawn generic (:func:`strategies.revalued`), so
that no loop of two-ports has a gain of exactly one by coincidence. The seeds
are fixed (:func:`strategies.fixed`). ``scripts/oracle_nightly.py`` runs the
same check over many more graphs.

Tolerances are relative, entry by entry, and grow with ``||A|| ||(sI - A)^-1||``
(a loop of two-ports with a gain near one makes any elimination lose digits).
A result right to within 1000 times the tolerance but not within it is a lack
of precision, reported as such (kind "precision") and not failed on.

The graphs where the engine and the oracle disagreed are pinned at the end:
the ones fixed as regression tests, the others as strict xfails with their
reason (:data:`KNOWN`), which the random graphs note instead of failing on.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import pytest
from hypothesis import currently_in_test_context, event, given
from hypothesis import strategies as st
from strategies import (
    S0,
    GraphSpec,
    Pencil,
    build,
    check_dynamics,
    fixed,
    graph_specs,
    network_specs,
    pencil,
    pencil_order,
    revalued,
)

from bondgraph import BondGraph, BondGraphError, derive_equations, sparse_linearize
from bondgraph.linear import LinearSystem

KINDS = ("Se", "Sf", "R", "C", "I", "De", "Df")
FREQUENCIES = (0.37j, 1.3 + 2.0j, 5.0j)
RTOL = 1e-7  # entry-wise, relative to the oracle's entry, for a well-conditioned model
FLOOR = 1e-9  # relative to the largest entry of the same output: what is zero to rounding
ACCURACY = 1e-10  # of the engine's A relative to its norm: a loop gain near one costs digits
LOOSE = 1e3  # a result right to within LOOSE times the tolerance is imprecise, not wrong
PATHS = ("symbolic", "sparse")


class DisagreementError(AssertionError):
    """The engine and the oracle, or the engine's two paths, do not agree on a graph.

    ``kind`` names what disagreed (one of :data:`KINDS_OF_DISAGREEMENT`), ``path``
    the path ("symbolic", "sparse" or "both").
    """

    def __init__(self, kind: str, path: str, message: str) -> None:
        super().__init__(f"{path}: {message}")
        self.kind = kind
        self.path = path


KINDS_OF_DISAGREEMENT = {
    "refused": "refused a graph whose pencil is regular",
    "derived": "derived a model of a graph whose pencil is singular",
    "dynamics": "states or eigenvalues other than the pencil's",
    "response": "transfer functions other than the oracle's",
    "paths": "the two paths gave different systems",
    "precision": "right to within 1000 times the tolerance, but not within it",
}
# What is known and pinned below (xfail), as (kind, path, words of the message):
KNOWN = (
    # the symbolic path keeps the parameters as symbols, so a loop that is singular only at the
    # values given (two gyrators of equal modulus in a ring) is derived there; the sparse path,
    # with the numbers, refuses it
    ("derived", "symbolic", "the pencil is singular"),
    # a dependent storage whose energy, once a loop is solved, holds no derivative: the symbolic
    # path does not simplify it after the loop's unknowns are put in, and refuses it
    # (SOURCE_BEHIND_TIED_CAPACITORS); both paths refuse one whose energy still held the loop's
    # unknowns when it was checked (TIED_BEHIND_A_LOOP)
    ("refused", "symbolic", "derivative causality behind another derivative causality"),
    ("refused", "sparse", "derivative causality behind another derivative causality"),
    # the symbolic path names an input's derivative when it meets the input in an expression it has
    # not simplified, where its coefficient is zero; the sparse path when the coefficient is not
    ("paths", "both", "order the input derivatives differently"),
    # the sparse path loses digits where a loop of two-ports has a gain near one: the system of the
    # dependent storages' rates has entries of 1e5 for a result of 1e-3
    ("precision", "sparse", ""),
)


def known(disagreement: DisagreementError) -> bool:
    """Whether ``disagreement`` is of a kind pinned below."""
    return any(
        (disagreement.kind, disagreement.path) == (kind, path) and words in str(disagreement)
        for kind, path, words in KNOWN
    )


@dataclass(frozen=True)
class Verdict:
    """What one graph gave: the pencil's order (None: singular) and each path's outcome."""

    spec: GraphSpec
    coordinates: str
    order: int | None
    outcomes: tuple[str, ...]  # per path: "derived" or the name of the error


# -- the engine ----------------------------------------------------------------------------------
def outputs_of(p: Pencil) -> list[str]:
    """Every bond's effort and flow (``e1`` ... ``fN``), then every storage's energy variable."""
    return [f"{v}{i + 1}" for i in range(p.bonds) for v in "ef"] + list(p.states)


def model_of(spec: GraphSpec, named: bool = False) -> BondGraph:
    """``build(spec)``; with ``named``, every other value is a model parameter ``k_X`` instead of a number."""
    if not named:
        return build(spec)
    bg = BondGraph("random")
    for i, (element, kind, value) in enumerate(spec.elements):
        if value is not None and i % 2 == 0:
            bg.set_parameter(f"k_{element}", value)
            bg.add(element, kind, value=f"k_{element}")
        else:
            bg.add(element, kind, value=value)
    for tail, head in spec.bonds:
        bg.connect(tail, head)
    return bg


def derive(
    spec: GraphSpec, path: str, outputs: Sequence[str], coordinates: str, named: bool = False
) -> LinearSystem:
    bg = model_of(spec, named)
    if path == "symbolic":
        return derive_equations(bg, outputs=list(outputs), coordinates=coordinates).linearize()
    return sparse_linearize(bg, outputs=list(outputs), coordinates=coordinates, dense=True)


def engine_response(system: LinearSystem, s: complex, inputs: Sequence[str]) -> np.ndarray:
    """``C (s I - A)^{-1} B + D`` with each input's columns, ``u`` plus ``s`` times ``u'``."""
    A, B, C, D = (np.asarray(getattr(system, key), dtype=float) for key in "ABCD")
    n = A.shape[0]
    full = (C @ np.linalg.solve(s * np.eye(n) - A, B.astype(complex)) if n else 0.0) + D
    columns = []
    for name in inputs:
        column = full[:, system.inputs.index(name)].astype(complex)
        if f"{name}'" in system.inputs:
            column = column + s * full[:, system.inputs.index(f"{name}'")]
        columns.append(column)
    return np.array(columns).T.reshape(len(system.outputs), len(inputs))


# -- the comparisons -----------------------------------------------------------------------------
def sensitivity(system: LinearSystem, s: complex) -> float:
    """``||A|| ||(s I - A)^{-1}||``: how much a relative error in ``A`` grows in ``(s I - A)^{-1}``.

    It is large where the engine's realization is much larger than its
    dynamics (a loop of two-ports whose gain is near one: entries in the
    hundreds for eigenvalues near one), and then any elimination loses digits.
    """
    A = np.asarray(system.A, dtype=float)
    if not A.size:
        return 1.0
    return max(1.0, float(np.linalg.norm(A, 2) / np.linalg.svd(s * np.eye(len(A)) - A, compute_uv=False)[-1]))


def tolerance(system: LinearSystem, s: complex) -> float:
    return max(RTOL, ACCURACY * sensitivity(system, s))


def well_posed_at(p: Pencil, s: complex) -> bool:
    """``s E - A`` far from singular at ``s``: ``s`` is no eigenvalue (a lossless graph's are imaginary)."""
    E, A = p.numeric()
    return bool(np.linalg.cond(s * E - A) < 1e10)


def check_response(spec: GraphSpec, p: Pencil, system: LinearSystem, path: str, loose: float = 1.0) -> None:
    """The engine's transfer functions equal the oracle's at every frequency, entry by entry."""
    if set(system.inputs) - {f"{u}'" for u in p.inputs} != set(p.inputs):
        raise DisagreementError("response", path, f"inputs {system.inputs}, the graph's sources {p.inputs}: {spec}")
    for s in FREQUENCIES:
        n = len(system.states)
        if not well_posed_at(p, s) or (n and not np.linalg.cond(s * np.eye(n) - system.A) < 1e10):
            note(f"s = {s} is (nearly) an eigenvalue: skipped")
            continue
        expected = p.response(s, system.outputs)
        found = engine_response(system, s, p.inputs)
        scale = np.max(np.abs(expected), axis=1, keepdims=True, initial=0.0)
        error = np.abs(found - expected)
        rtol = loose * tolerance(system, s)
        bad = error > rtol * (np.abs(expected) + FLOOR / RTOL * np.maximum(scale, 1.0))
        if bad.any():
            rows, columns = np.nonzero(bad)
            details = "; ".join(
                f"{system.outputs[i]} / {p.inputs[j]}: oracle {expected[i, j]:.10g}, engine {found[i, j]:.10g}"
                for i, j in zip(rows[:6], columns[:6])
            )
            raise DisagreementError("response", path, f"transfer functions at s = {s}: {details}: {spec}")


def check_same_system(spec: GraphSpec, symbolic: LinearSystem, sparse: LinearSystem, loose: float = 1.0) -> None:
    """The two paths give the same names and the same A, B, C, D, entry by entry.

    Where they name the same inputs in another order, the matrices are compared with the sparse
    path's columns put in the symbolic path's order first, and the order is reported after.
    """
    names = ("states", "inputs", "outputs")
    reordered = None
    columns = list(range(len(sparse.inputs)))
    same_signals = (symbolic.states, symbolic.outputs) == (sparse.states, sparse.outputs)
    if same_signals and symbolic.inputs != sparse.inputs and sorted(symbolic.inputs) == sorted(sparse.inputs):
        columns = [sparse.inputs.index(name) for name in symbolic.inputs]
        reordered = DisagreementError(
            "paths", "both",
            f"the paths order the input derivatives differently: {symbolic.inputs} and {sparse.inputs}: {spec}",
        )
    elif any(getattr(symbolic, k) != getattr(sparse, k) for k in names):
        raise DisagreementError(
            "paths",
            "both",
            "the paths name their signals differently: "
            + "; ".join(f"{k}: {getattr(symbolic, k)} and {getattr(sparse, k)}" for k in names)
            + f": {spec}",
        )
    rtol = loose * tolerance(symbolic, S0)
    for key in "ABCD":
        a, b = (np.asarray(getattr(system, key), dtype=float) for system in (symbolic, sparse))
        if key in "BD":
            b = b[:, columns]
        scale = max(1.0, float(np.max(np.abs(a), initial=0.0)))
        if a.shape != b.shape or not np.allclose(a, b, rtol=rtol, atol=rtol * FLOOR / RTOL * scale):
            raise DisagreementError("paths", "both", f"{key}: symbolic {a.tolist()}, sparse {b.tolist()}: {spec}")
    if reordered is not None:
        raise reordered


def note(what: str) -> None:
    if currently_in_test_context():
        event(what)


def examine(
    spec: GraphSpec, coordinates: str = "energy", named: bool = False
) -> tuple[Verdict, list[DisagreementError]]:
    """Derive ``spec`` on both paths and compare them with the descriptor system and each other.

    ``named``: every other value given as a model parameter (see :func:`model_of`).
    """
    p = pencil(spec)
    order = pencil_order(p)
    outputs = outputs_of(p)
    systems: dict[str, LinearSystem] = {}
    outcomes = []
    found: list[DisagreementError] = []
    for path in PATHS:
        try:
            system = derive(spec, path, outputs, coordinates, named)
        except BondGraphError as error:
            outcomes.append(type(error).__name__)
            if order is not None:
                found.append(DisagreementError(
                    "refused", path,
                    f"refused ({type(error).__name__}: {error}), but the pencil is regular of order {order}: {spec}",
                ))
            continue
        outcomes.append("derived")
        if order is None:
            found.append(DisagreementError(
                "derived", path,
                f"a model of {len(system.states)} states, but the pencil is singular "
                f"(det(sE - A) = 0 for every s): {spec}",
            ))
            continue
        wrong = graded(
            lambda loose: _dynamics(spec, order, system, path, loose),  # noqa: B023
            lambda loose: check_response(spec, p, system, path, loose),  # noqa: B023
        )
        found += wrong
        if not any(d.kind != "precision" for d in wrong):
            systems[path] = system
    if len(systems) == 2:
        found += graded(lambda loose: check_same_system(spec, systems["symbolic"], systems["sparse"], loose))
    elif len(set(outcomes)) > 1 and "derived" in outcomes and not found:
        found.append(
            DisagreementError("paths", "both", f"one path derived the graph, the other refused it ({outcomes}): {spec}")
        )
    note(("regular" if order is not None else "singular") + " pencil: " + ", ".join(sorted(set(outcomes))))
    return Verdict(spec, coordinates, order, tuple(outcomes)), found


def _dynamics(spec: GraphSpec, order: int, system: LinearSystem, path: str, loose: float) -> None:
    try:
        check_dynamics(spec, order, system, path, rtol=loose * tolerance(system, S0))
    except AssertionError as error:
        raise DisagreementError("dynamics", path, f"the dynamics differ from the pencil's: {error}") from None


def graded(*checks: Callable[[float], None]) -> list[DisagreementError]:
    """The first disagreement of ``checks``; one that passes ``LOOSE`` times looser is of kind "precision"."""
    imprecise = []
    for one in checks:
        try:
            one(1.0)
        except DisagreementError as precise:
            try:
                one(LOOSE)
            except DisagreementError as disagreement:
                return [disagreement]
            imprecise.append(DisagreementError("precision", precise.path, str(precise).split(": ", 1)[1]))
    return imprecise[:1]


def check(
    spec: GraphSpec, coordinates: str = "energy", named: bool = False, precise: bool = False, pinned: bool = False
) -> Verdict:
    """:func:`examine`, raising the first disagreement found.

    A lack of precision is raised with ``precise`` only; with ``pinned``, a disagreement of a kind
    pinned at the end of this file (:data:`KNOWN`) is noted, not raised: the random graphs fail on
    new disagreements, the pinned ones stand for the known.
    """
    verdict, found = examine(spec, coordinates, named)
    for disagreement in found:
        if pinned and known(disagreement):
            note(f"known: {disagreement.kind} on the {disagreement.path} path")
        elif precise or disagreement.kind != "precision":
            raise disagreement
        else:
            note(f"{disagreement.path}: imprecise")
    return verdict


# -- the random graphs ---------------------------------------------------------------------------
def junction_graphs() -> st.SearchStrategy[GraphSpec]:
    return graph_specs(kinds=KINDS, max_junctions=4, max_loops=2, max_ports=2)


def networks() -> st.SearchStrategy[GraphSpec]:
    return network_specs(
        kinds=("C", "I", "R", "Se", "Sf"), max_nodes=3, max_branches=4, max_shunts=1, max_transformers=2,
        max_resistors=2,
    )


def storage_rings() -> st.SearchStrategy[GraphSpec]:
    """Networks of storages and sources only: rings of capacitors and chains of inertias, many dependent."""
    return network_specs(kinds=("C", "I", "C", "I", "Se", "Sf"), max_nodes=3, max_branches=4, max_shunts=1)


def drawn(strategy: st.SearchStrategy[GraphSpec]) -> st.SearchStrategy[tuple[GraphSpec, str, bool]]:
    """A graph of ``strategy`` with generic values, the coordinates to derive it in, and whether
    some values are model parameters."""
    return st.tuples(
        strategy, st.integers(0, 2**32 - 1), st.sampled_from(["energy", "coenergy"]), st.booleans()
    ).map(lambda t: (revalued(t[0], t[1]), t[2], t[3]))


@pytest.mark.slow
@fixed(100)  # the nightly run (scripts/oracle_nightly.py) draws many more
@given(drawn(junction_graphs()))
def test_junction_graphs_agree_with_the_descriptor_system(case: tuple[GraphSpec, str, bool]) -> None:
    check(*case, pinned=True)


@pytest.mark.slow
@fixed(20)  # the nightly run (scripts/oracle_nightly.py) draws many more
@given(drawn(networks()))
def test_networks_agree_with_the_descriptor_system(case: tuple[GraphSpec, str, bool]) -> None:
    check(*case, pinned=True)


@pytest.mark.slow
@fixed(18)
@given(drawn(storage_rings()))
def test_storage_rings_agree_with_the_descriptor_system(case: tuple[GraphSpec, str, bool]) -> None:
    check(*case, pinned=True)


# -- for scripts/oracle_nightly.py ---------------------------------------------------------------
STRATEGIES: dict[str, Callable[[], st.SearchStrategy[GraphSpec]]] = {
    "junction graphs": junction_graphs,
    "networks": networks,
    "storage rings": storage_rings,
}


# -- the graphs where the engine and the oracle disagreed ----------------------------------------
def spec_of(elements: list[tuple[str, str, float | None]], bonds: list[tuple[str, str]]) -> GraphSpec:
    return GraphSpec(tuple(elements), tuple(bonds))


# Two 0-junctions tied by the bare bond Z2 -> Z1 (one effort a), each the far side of a gyrator whose
# other side is the 1-junction O1 (one flow c). With b the flow of the bare bond, GY1 gives
# a = r1 c and e2 = r1 b, GY2 gives a = r2 c and e3 = r2 b, and O1 needs e2 = e3: (r1 - r2) b = 0
# and (r1 - r2) c = 0. For r1 = r2 = 0.5 the flows b, c and the effort a are free: no model exists
# (det(sE - A) = 0 for every s), and the sparse path says so. The symbolic path keeps r1, r2 as
# symbols, solves the loop for r1 != r2 and returns every bond variable as 0.
EQUAL_GYRATORS = spec_of(
    [("O1", "1", None), ("Z1", "0", None), ("Z2", "0", None), ("GY1", "GY", 0.5), ("GY2", "GY", 0.5)],
    [("Z1", "GY1"), ("GY1", "O1"), ("O1", "GY2"), ("GY2", "Z2"), ("Z2", "Z1")],
)

# The same with a resistor: Z1 -> GY2 -> Z3 -> Z2 -> GY1 -> Z1 and R1 on Z1. Around the ring the
# gyrators give e_Z1 = r2 f and f = e_Z1 / r1, so the flow is free for r1 = r2 = 1.5.
EQUAL_GYRATORS_AND_R = spec_of(
    [("Z3", "0", None), ("Z2", "0", None), ("GY2", "GY", 1.5), ("Z1", "0", None), ("R1", "R", 1.0),
     ("GY1", "GY", 1.5)],
    [("GY1", "Z1"), ("Z2", "GY1"), ("Z3", "Z2"), ("Z1", "GY2"), ("Z1", "R1"), ("GY2", "Z3")],
)


@pytest.mark.xfail(
    strict=True,
    reason="the symbolic path decides loops with the parameters as symbols: a loop singular only at "
    "the values given (two gyrators of equal modulus in a ring) is derived, the sparse path refuses it",
)
@pytest.mark.parametrize("spec", [EQUAL_GYRATORS, EQUAL_GYRATORS_AND_R], ids=["bare ring", "with R1"])
def test_a_ring_of_equal_gyrators_is_refused_on_both_paths(spec: GraphSpec) -> None:
    check(spec)


@pytest.mark.parametrize("spec", [EQUAL_GYRATORS, EQUAL_GYRATORS_AND_R], ids=["bare ring", "with R1"])
def test_the_sparse_path_refuses_a_ring_of_equal_gyrators(spec: GraphSpec) -> None:
    assert pencil_order(spec) is None
    _, found = examine(spec)
    assert [(d.kind, d.path) for d in found] == [("derived", "symbolic")] and all(map(known, found))


# Nodes Z1, Z2 (efforts v1, v2), the bare branch O2 with both bonds out (v1 + v2 = 0), the branches
# O3 (I1) and O1 (C1) with both node bonds in or out (each sees -(v1 + v2) = 0), O4 (I3) seeing
# v1 - v2 = 2 v1, and I4 from Z1 to ground. So dp1/dt = 0, q1 = 0 (C1 dependent, held at zero),
# dp3/dt = 2 v1, dp4/dt = v1. The nodes' flow sums (g the bare branch's flow, p for p/I, all I = 1):
#   Z1: g - p3 + p1 - p4 + dq1/dt = 0,  Z2: g + p3 + p1 + dq1/dt = 0,  so p4 = -2 p3:
# I4 is dependent behind C1 (its energy is fixed through C1's rate, which is zero). Then
# dp4/dt = -2 dp3/dt gives v1 = -4 v1, v1 = 0: two states p1, p3, both constant; A = 0.
HELD_CAPACITOR_RING = spec_of(
    [("C1", "C", 1.0), ("O2", "1", None), ("O4", "1", None), ("Z2", "0", None), ("O3", "1", None),
     ("I1", "I", 1.0), ("Z1", "0", None), ("O1", "1", None), ("I4", "I", 1.0), ("I3", "I", 1.0)],
    [("Z2", "O4"), ("O2", "Z1"), ("O1", "Z2"), ("I3", "O4"), ("Z2", "O3"), ("O4", "Z1"), ("I1", "O3"),
     ("Z1", "O3"), ("I4", "Z1"), ("O1", "C1"), ("O2", "Z2"), ("O1", "Z1")],
)


@pytest.mark.parametrize("coordinates", ["energy", "coenergy"])
def test_a_storage_behind_a_capacitor_held_at_zero_is_derived_on_both_paths(coordinates: str) -> None:
    # the symbolic path refused it once: 'derivative causality behind another derivative causality
    # needs second derivatives' (C1's rate, zero, was a named unknown in I4's energy)
    check(HELD_CAPACITOR_RING, coordinates, precise=True)


def test_both_paths_derive_a_storage_behind_a_capacitor_held_at_zero() -> None:
    # C1 is held at zero, so its rate is 0 and I4 behind it needs no second derivative
    assert pencil_order(HELD_CAPACITOR_RING) == 2
    _, found = examine(HELD_CAPACITOR_RING)
    assert found == []


# Two nodes, five branches of C1, C3, I1, I2, I4 with random half-arrows: SCAP left every storage
# integral, the loop of the nodes was singular, and a state held with a coefficient x - x = 0 made
# the sparse path choose the wrong storage to be dependent and refuse the graph. Its pencil has
# det(sE - A) = s (s^2 + 1) up to a constant: three states, eigenvalues 0 and +-j.
FIVE_BRANCHES = spec_of(
    [("Z1", "0", None), ("Z2", "0", None), ("O1", "1", None), ("C1", "C", 1.0), ("O2", "1", None),
     ("O3", "1", None), ("I1", "I", 1.0), ("I2", "I", 1.0), ("I4", "I", 1.0), ("O5", "1", None),
     ("C3", "C", 1.0), ("O4", "1", None)],
    [("O5", "Z2"), ("O5", "Z1"), ("C3", "O5"), ("O2", "Z2"), ("O3", "I2"), ("O4", "Z2"), ("O4", "I4"),
     ("O4", "Z1"), ("O2", "C1"), ("Z2", "O1"), ("O2", "Z1"), ("O1", "I1"), ("Z1", "O3"), ("O3", "Z2"),
     ("Z1", "O1")],
)

# Flow sources on four branches and in shunts: both paths derived it, but named the input
# derivatives in different orders (the sparse path in the order of the inputs, the symbolic path
# in the order the equations need them).
DERIVATIVE_ORDER = spec_of(
    [("F2", "Sf", None), ("w2", "1", None), ("L2", "I", 2.0), ("F1", "Sf", None), ("w1", "1", None),
     ("L1", "I", 0.5), ("R", "R", 1.0), ("Z", "0", None)],
    [("F2", "w2"), ("w2", "L2"), ("w2", "Z"), ("F1", "w1"), ("w1", "L1"), ("w1", "Z"), ("Z", "R")],
)

# A transformer of modulus -1.007 closes a loop with a gain near one: A has entries near 190 for
# eigenvalues 0 and +-0.66j, and the sparse path's A is accurate to 5e-10 only; the tolerance grows
# with ||A|| ||(sI - A)^-1|| (about 5e4 here) instead of failing it.
NEAR_UNIT_LOOP = spec_of(
    [("C1", "C", 1.1945110367225322), ("I1", "I", 1.059967897092563), ("C2", "C", 0.7078091187716828),
     ("TF1", "TF", -1.0074882675273202), ("C3", "C", 1.1955823030132573), ("C4", "C", 1.4070482337565866),
     ("O1", "1", None), ("O2", "1", None), ("Z2", "0", None), ("Z1", "0", None)],
    [("C4", "Z2"), ("O2", "Z1"), ("Z1", "TF1"), ("TF1", "O1"), ("Z2", "O1"), ("Z2", "O2"), ("C3", "Z1"),
     ("C2", "O2"), ("C1", "O1"), ("Z2", "I1")],
)


@pytest.mark.parametrize(
    ("spec", "coordinates"),
    [(FIVE_BRANCHES, "energy"), (FIVE_BRANCHES, "coenergy"), (DERIVATIVE_ORDER, "energy"),
     (DERIVATIVE_ORDER, "coenergy"), pytest.param(NEAR_UNIT_LOOP, "energy", marks=pytest.mark.slow),
     pytest.param(NEAR_UNIT_LOOP, "coenergy", marks=pytest.mark.slow)],
    ids=["five branches", "five branches, co-energy", "u' order", "u' order, co-energy", "near-unit loop",
         "near-unit loop, co-energy"],
)
def test_graphs_that_once_disagreed(spec: GraphSpec, coordinates: str) -> None:
    verdict = check(spec, coordinates)
    assert verdict.outcomes == ("derived", "derived")


def test_the_oracle_by_hand() -> None:
    # u -R- node (C to ground): dq/dt = (u - q/C)/R, so q/u = 1/(R s + 1/C) and the node effort
    # e = q/C; the resistor's flow is the source's, (u - e)/R. R = 2, C = 0.5: q/u = 1/(2 s + 2).
    rc = spec_of(
        [("V", "Se", None), ("J", "1", None), ("R1", "R", 2.0), ("Z", "0", None), ("C1", "C", 0.5)],
        [("V", "J"), ("J", "R1"), ("J", "Z"), ("Z", "C1")],
    )
    p = pencil(rc)
    assert pencil_order(p) == 1 and p.inputs == ("V",) and p.states == ("C1.q",)
    for s in FREQUENCIES:
        q, e_c, f_r = p.response(s, ["C1.q", "e4", "f2"])[:, 0]
        assert q == pytest.approx(1.0 / (2.0 * s + 2.0), rel=1e-12)
        assert e_c == pytest.approx(q / 0.5, rel=1e-12)
        assert f_r == pytest.approx((1.0 - e_c) / 2.0, rel=1e-12)
    check(rc)


# Nodes Z1, Z2 (v1, v2); bonds 1 O2->Z2, 2 Z2->Sf1, 3 Z1->O1, 4 Z1->I1, 5 Z2->O1, 6 O2->C2, 7 C1->O1,
# 8 O2->Z1; every value 1, u the input of Sf1.
#   O2 (C2), all bonds out: e_C2 = -(v1 + v2), dq2/dt = g;  O1 (C1), all in: e_C1 = -(v1 + v2),
#   dq1/dt = -h; I1 on Z1: dp1/dt = v1;  Z1: g - h - p1 = 0;  Z2: g - u - h = 0.
# So p1 = u (I1 is fixed by the source: v1 = u'), q1 = q2 = q (C1, C2 tied), and -h = u + h:
# h = -u/2, g = u/2, dq/dt = u/2, v2 = -q - u'. One state, A = 0, B = 1/2. The symbolic path makes
# C1 dependent with the energy C1 (-I1 u' - (-C2 I1 u' - q2)/C2) = C1 q2/C2 once the loop at the
# nodes is solved, but keeps it unsimplified (SympyAlgebra.settle simplifies only values that
# still hold the loop's unknowns), sees u' in it and refuses the model.
SOURCE_BEHIND_TIED_CAPACITORS = spec_of(
    [("Z2", "0", None), ("C2", "C", 1.0), ("O2", "1", None), ("Z1", "0", None), ("I1", "I", 1.0),
     ("C1", "C", 1.0), ("O1", "1", None), ("Sf1", "Sf", None)],
    [("O2", "Z2"), ("Z2", "Sf1"), ("Z1", "O1"), ("Z1", "I1"), ("Z2", "O1"), ("O2", "C2"), ("C1", "O1"),
     ("O2", "Z1")],
)

# Nodes Z1, Z2; bonds 1 I3->Z2, 2 O1->Z2, 3 O2->Z1, 4 O1->C1, 5 O1->Z1, 6 I1->O2, 7 O2->Z2, 8 Z1->O3,
# 9 Z2->O3, 10 C2->O3; every value 1.
#   O1 (C1), all out: e_C1 = -(v1 + v2), dq1/dt = h1;  O3 (C2), all in: e_C2 = -(v1 + v2),
#   dq2/dt = -h3;  O2 (I1): dp1/dt = v1 + v2, its flow -p1;  I3 on Z2: dp3/dt = v2, its flow -p3;
#   Z1: -p1 + h1 - h3 = 0;  Z2: -p3 + h1 - p1 - h3 = 0.
# So p3 = 0 (I3 held at zero, v2 = 0), q1 = q2 = q (tied), h1 = -h3 = p1/2: dp1/dt = -q,
# dq/dt = p1/2, A = [[0, -1], [1/2, 0]], eigenvalues +-j/sqrt(2). Both paths refuse it: the energy
# of I1, made dependent, holds the rate of C2 beside unknowns of the loop at the nodes, which cancel
# it once solved, but _Substitution.dependent checks for derivatives before it defers an energy
# that holds a loop's unknowns. With the two checks the other way round, both paths derive it.
TIED_BEHIND_A_LOOP = spec_of(
    [("Z1", "0", None), ("O2", "1", None), ("O3", "1", None), ("I3", "I", 1.0), ("C2", "C", 1.0),
     ("Z2", "0", None), ("I1", "I", 1.0), ("O1", "1", None), ("C1", "C", 1.0)],
    [("I3", "Z2"), ("O1", "Z2"), ("O2", "Z1"), ("O1", "C1"), ("O1", "Z1"), ("I1", "O2"), ("O2", "Z2"),
     ("Z1", "O3"), ("Z2", "O3"), ("C2", "O3")],
)


@pytest.mark.xfail(
    strict=True,
    reason="the symbolic path checks a dependent storage's energy for derivatives without simplifying "
    "it once the loop's unknowns are put in (C1 (-I1 u' - (-C2 I1 u' - q2)/C2) holds no u')",
)
def test_a_source_behind_tied_capacitors_is_derived_on_both_paths() -> None:
    check(SOURCE_BEHIND_TIED_CAPACITORS)


def test_the_sparse_path_derives_a_source_behind_tied_capacitors() -> None:
    assert pencil_order(SOURCE_BEHIND_TIED_CAPACITORS) == 1
    _, found = examine(SOURCE_BEHIND_TIED_CAPACITORS)
    assert [(d.kind, d.path) for d in found] == [("refused", "symbolic")] and all(map(known, found))
    system = sparse_linearize(build(SOURCE_BEHIND_TIED_CAPACITORS), outputs=["I1.p", "Z1.e", "Z2.e"], dense=True)
    assert system.states == ("C2.q",) and system.inputs == ("Sf1", "Sf1'")
    np.testing.assert_allclose(system.A, [[0.0]], atol=1e-12)
    np.testing.assert_allclose(system.B, [[0.5, 0.0]], atol=1e-12)
    np.testing.assert_allclose(system.C, [[0.0], [0.0], [-1.0]], atol=1e-12)  # p1 = u, v1 = u', v2 = -q - u'
    np.testing.assert_allclose(system.D, [[1.0, 0.0], [0.0, 1.0], [0.0, -1.0]], atol=1e-12)


@pytest.mark.xfail(
    strict=True,
    reason="both paths refuse a dependent storage whose energy holds a rate beside a loop's unknowns "
    "that cancel it: _Substitution.dependent checks for derivatives before deferring to the loop",
)
def test_a_storage_tied_behind_a_loop_is_derived_on_both_paths() -> None:
    check(TIED_BEHIND_A_LOOP)


# Both paths derive the same model, but the symbolic path names the input derivatives Sf2', Sf1' and
# the sparse path Sf1', Sf2': I1 is dependent with the energy I1 (-Sf1 + Sf2 - (2 I3 Sf2 + p3)/(2 I3)),
# which is I1 (-Sf1 - p3/(2 I3)); the symbolic path differentiates it unsimplified and notes Sf2'
# first (its coefficient there is 0), the sparse path notes it only where an output needs it.
INPUT_CANCELLED_IN_A_RATE = spec_of(
    [("O2", "1", None), ("O3", "1", None), ("Z1", "0", None), ("O1", "1", None), ("Sf2", "Sf", None),
     ("I2", "I", 1.0), ("Z2", "0", None), ("Sf1", "Sf", None), ("I3", "I", 1.0), ("I1", "I", 1.0),
     ("O4", "1", None)],
    [("Z2", "O2"), ("Sf1", "O2"), ("O3", "Z1"), ("O4", "Z2"), ("I3", "Z1"), ("Z1", "O1"), ("Z1", "O4"),
     ("Sf2", "O4"), ("O4", "I2"), ("Z1", "O2"), ("Z2", "O3"), ("Z2", "O1"), ("O1", "I1")],
)


@pytest.mark.xfail(
    strict=True,
    reason="the symbolic path orders the input derivatives as it meets the inputs in unsimplified "
    "expressions, also where their coefficient is 0 (Sf2 in Sf2 - (2 I3 Sf2 + p3)/(2 I3))",
)
def test_an_input_that_cancels_in_a_rate_leaves_the_input_derivatives_in_one_order() -> None:
    check(INPUT_CANCELLED_IN_A_RATE)


# TF1 = 1.42 and TF2 = 0.708 close a loop of gain TF1 TF2 = 1.005 between the nodes Z1, Z2; C2 and C3
# are dependent and the system of their rates has entries near 1e5 (condition 1.5e5). The pencil is
# well conditioned (condition 33 at s = 0.37j), and the symbolic path is right to 1e-11, but the
# sparse path gives d(C1.q)/dt / Sf1 = -0.001620577652 for -0.001620577333 (oracle and symbolic
# path), 2e-7 relative: the rates are formed from terms of 1e5 that cancel to 1e-3. At 74128e1,
# whose mass-matrix system was in the states' rates, the sparse path was right to 3e-12.
NEAR_UNIT_TRANSFORMERS = spec_of(
    [("Z1", "0", None), ("Z2", "0", None), ("O1", "1", None), ("TF1", "TF", 1.4198228497800818),
     ("Se1", "Se", None), ("O2", "1", None), ("TF2", "TF", 0.7078091187716828), ("C1", "C", 1.799842774979512),
     ("O3", "1", None), ("C2", "C", 0.509652581121685), ("Sf1", "Sf", None), ("C3", "C", 1.2541731200783126)],
    [("O1", "Z2"), ("O1", "TF1"), ("TF1", "Z1"), ("Se1", "O1"), ("O2", "Z1"), ("O2", "TF2"), ("TF2", "Z2"),
     ("C1", "O2"), ("O3", "Z1"), ("Z2", "O3"), ("C2", "O3"), ("Sf1", "Z1"), ("C3", "Z2")],
)


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason="the sparse path is right to 2e-7 only where two transformers close a loop of gain 1.005 "
    "(the symbolic path to 1e-11): the system of the dependent storages' rates is ill-conditioned",
)
def test_transformers_in_a_loop_of_gain_near_one_are_precise_on_both_paths() -> None:
    check(NEAR_UNIT_TRANSFORMERS, precise=True)


@pytest.mark.slow
def test_transformers_in_a_loop_of_gain_near_one_are_right_on_both_paths() -> None:
    _, found = examine(NEAR_UNIT_TRANSFORMERS)
    assert [(d.kind, d.path) for d in found] == [("precision", "sparse")] and all(map(known, found))
