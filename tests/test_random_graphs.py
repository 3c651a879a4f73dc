"""Properties every bond graph must have, checked on random graphs.

The graphs come from ``strategies.py``: junction trees, networks with loops,
TF and GY two-ports, 1-ports of every kind with random half-arrows. What is
checked:

* causality: SCAP either returns an assignment that meets every junction,
  two-port and source rule, or raises CausalConflictError, and then an
  exhaustive search confirms that no assignment exists; nothing else;
* passive linear graphs (positive R, C, I; sources at zero): every bond
  variable obeys its element's law, power is conserved at every junction and
  two-port, the stored energy falls exactly as fast as the resistors
  dissipate it, and no eigenvalue has a positive real part;
* where every storage is independent, A, B, C, D of the symbolic and of the
  sparse path equal those of the junction structure solved directly as one
  linear system (:func:`strategies.linear_model`, which does not use the
  engine);
* the lambdified right-hand side equals the symbolic one;
* reordering the elements of a model file changes the order of the states
  only: the transfer functions stay the same;
* dump / loads round trip keeps elements, bonds and equations.

The tests at the end pin the smallest examples these properties found on
graphs with junction loops: a gyrator loop whose only causality SCAP must
find by backtracking, a capacitor loop that in one element order used to get
a singular algebraic loop instead of a dependent storage, and a capacitor
loop beside an inertia fed by a flow source, whose dependent storages' rates
once formed a loop the derivation refused.

A random graph may have no model at all; the properties accept exactly two
outcomes without a model, each only where a computation independent of the
engine confirms its cause (see :func:`derive`): a causal conflict where an
exhaustive search finds no causal assignment, and an algebraic-loop error
where the junction structure, solved as a linear system, shows that no model
exists. Anything else fails, also on graphs of tied storages
(:func:`tied_storages`), which must be derived like any other.
"""

from __future__ import annotations

import random

import numpy as np
import pytest
import sympy
from hypothesis import currently_in_test_context, event, given
from hypothesis import strategies as st
from strategies import (
    EFFORT_FIXED,
    FLOW_FIXED,
    ONE_PORTS,
    GraphSpec,
    build,
    causality_exists,
    fixed,
    graph_specs,
    has_model,
    junction_ring,
    linear_model,
    network_specs,
    passive_specs,
)

from bondgraph import BondGraph, StateEquations, assign_causality, derive_equations, dumps, loads, sparse_linearize
from bondgraph.errors import AlgebraicLoopError, CausalConflictError
from bondgraph.linear import LinearSystem

RTOL = 1e-9
S_POINTS = (0.3 + 1.0j, 0.05 + 2.0j, 1.7, 0.4 + 3.0j)  # Re s > 0: sI - A is regular for a passive A


# -- helpers ------------------------------------------------------------------------------
def bond_outputs(bg: BondGraph) -> list[str]:
    numbers = [b.number for b in bg.bonds]
    return [f"e{n}" for n in numbers] + [f"f{n}" for n in numbers]


def tied_storages(spec: GraphSpec) -> bool:
    """Whether junctions close a ring and the storages in ``spec`` are not independent.

    With every C and I given its state the junction structure has no unique
    solution (two capacitors in a loop, an inertia fed by a flow source), so
    some storages must be dependent; SCAP alone may leave them integral. Both
    conditions are computed without the engine.
    """
    return junction_ring(spec) and linear_model(spec) is None


def singular_loop_allowed(spec: GraphSpec) -> bool:
    """Whether an AlgebraicLoopError is an accepted outcome for ``spec``.

    Right when no model exists (:func:`strategies.has_model`: sources that
    contradict each other, a variable nothing fixes), and nowhere else.
    """
    return not has_model(spec)


def note(what: str) -> None:
    """Count ``what`` in the statistics of a property test (pytest --hypothesis-show-statistics)."""
    if currently_in_test_context():
        event(what)


def derive(
    spec: GraphSpec, outputs: list[str] | None = None, bg: BondGraph | None = None
) -> tuple[StateEquations, LinearSystem] | None:
    """The equations of ``spec`` (built as ``bg`` if given) and their linearization.

    None only where no model can be had, and that is asserted independently:
    a CausalConflictError where no causal assignment exists at all, an
    AlgebraicLoopError where :func:`singular_loop_allowed`.
    """
    bg = build(spec) if bg is None else bg
    try:
        eqs = derive_equations(bg, outputs=outputs)
        system = eqs.linearize()
    except CausalConflictError as error:
        assert not causality_exists(spec), f"SCAP reports a conflict, but a causality exists: {spec}: {error}"
        note("no causality exists")
        return None
    except AlgebraicLoopError as error:
        assert singular_loop_allowed(spec), f"a singular loop, but the graph has a model: {spec}: {error}"
        note("no model exists")
        return None
    note("derived")
    return eqs, system


def values_of(eqs: StateEquations) -> dict[sympy.Symbol, float]:
    """Every numeric element value (by the element's symbol) and the parameters of ``eqs``."""
    found = {
        sympy.Symbol(e.name, real=True): float(e.value)
        for e in eqs.model.elements
        if isinstance(e.value, (int, float))
    }
    found.update({s: float(v) for s, v in eqs.parameters.items() if v is not None})
    return found


def close(a: float, b: float, scale: float) -> bool:
    return abs(a - b) <= RTOL * (1.0 + scale)


class BondValues:
    """Efforts and flows of every bond at one state, with all inputs at zero (y = C x)."""

    def __init__(self, bg: BondGraph, system: LinearSystem, x: np.ndarray) -> None:
        y = system.C @ x if len(x) else np.zeros(len(system.outputs))
        n = len(bg.bonds)
        self.e = {b.number: float(y[i]) for i, b in enumerate(bg.bonds)}
        self.f = {b.number: float(y[n + i]) for i, b in enumerate(bg.bonds)}
        self.bg = bg

    def sigma(self, number: int, name: str) -> int:
        """+1 if bond ``number`` points at ``name``, else -1."""
        return 1 if self.bg.bonds[number - 1].head == name else -1

    def flow_in(self, name: str) -> float:
        (bond,) = self.bg.bonds_of(name)
        return self.sigma(bond.number, name) * self.f[bond.number]


def random_states(eqs: StateEquations, count: int, seed: int) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    return [rng.uniform(-2.0, 2.0, len(eqs.states)) for _ in range(count)]


# -- causality ------------------------------------------------------------------------------
def check_causality(spec: GraphSpec) -> None:
    bg = build(spec)
    try:
        c = assign_causality(bg)
    except CausalConflictError as error:
        assert error.junction in bg, (spec, error)
        assert set(error.elements) <= {e.name for e in bg.elements}
        assert error.path and "<-" in error.path
        assert not causality_exists(spec), f"SCAP reports a conflict, but a causality exists: {spec}"
        return
    kinds = spec.kinds()
    for bond in bg.bonds:
        assert c.effort_setter[bond.number] in (bond.tail, bond.head)
        assert c.stroke[bond.number] == bond.other(c.effort_setter[bond.number])
    for element in bg.elements:
        roles = [c.role(b, element.name) for b in bg.bonds_of(element.name)]
        kind = element.kind
        if kind == "0":  # exactly one bond brings the common effort in
            assert roles.count("f") == 1, (spec, element.name, roles)
        elif kind == "1":  # exactly one bond brings the common flow in
            assert roles.count("e") == 1, (spec, element.name, roles)
        elif kind in ("TF", "MTF"):
            assert roles[0] != roles[1], (spec, element.name)
        elif kind in ("GY", "MGY"):
            assert roles[0] == roles[1], (spec, element.name)
        elif kind in EFFORT_FIXED:
            assert roles == ["e"], (spec, element.name)
        elif kind in FLOW_FIXED:
            assert roles == ["f"], (spec, element.name)
    storages = [n for n, k in kinds.items() if k in ("C", "I")]
    assert sorted(c.integral + c.dependent) == sorted(storages)
    for name in c.integral:  # integral: C gives the effort, I gives the flow
        assert c.role(bg.bonds_of(name)[0], name) == ("e" if kinds[name] == "C" else "f")
    for name in c.dependent:
        assert c.role(bg.bonds_of(name)[0], name) == ("f" if kinds[name] == "C" else "e")
    assert all(kinds.get(n) == "R" or n.startswith("bond ") for n in c.arbitrary)
    again = assign_causality(build(spec))
    assert dict(again.effort_setter) == dict(c.effort_setter)


@pytest.mark.slow
@fixed(100)
@given(graph_specs(max_loops=0))
def test_causality_on_trees_meets_every_rule_or_reports_a_real_conflict(spec: GraphSpec) -> None:
    check_causality(spec)


@pytest.mark.slow
@fixed(100)
@given(st.one_of(graph_specs(max_loops=3, min_ports=1), network_specs(kinds=ONE_PORTS)))
def test_causality_on_graphs_with_loops_meets_every_rule_or_reports_a_real_conflict(spec: GraphSpec) -> None:
    check_causality(spec)


# -- passive graphs -------------------------------------------------------------------------
def check_element_laws(bg: BondGraph, eqs: StateEquations, v: BondValues, x: np.ndarray) -> None:
    """Every junction, two-port and 1-port law, and power conservation."""
    params = {s.name: val for s, val in values_of(eqs).items()}
    state = dict(zip(eqs.states, x))
    for element in bg.elements:
        name, kind = element.name, element.kind
        bonds = bg.bonds_of(name)
        numbers = [b.number for b in bonds]
        if kind in ("0", "1"):
            power = sum(v.sigma(n, name) * v.e[n] * v.f[n] for n in numbers)
            scale = sum(abs(v.e[n] * v.f[n]) for n in numbers)
            assert close(power, 0.0, scale), (name, power)
            common, other = (v.e, v.f) if kind == "0" else (v.f, v.e)
            first = common[numbers[0]]
            assert all(close(common[n], first, abs(first)) for n in numbers), (name, "common variable")
            total = sum(v.sigma(n, name) * other[n] for n in numbers)
            assert close(total, 0.0, sum(abs(other[n]) for n in numbers)), (name, "sum rule")
        elif kind in ("TF", "GY"):
            a, b = sorted(bonds, key=lambda bond: bond.head != name)  # a points in, b out
            m = params[name]
            if kind == "TF":
                assert close(v.e[a.number], m * v.e[b.number], abs(v.e[a.number])), (name, "e_a = m e_b")
                assert close(v.f[b.number], m * v.f[a.number], abs(v.f[b.number])), (name, "f_b = m f_a")
            else:
                assert close(v.e[a.number], m * v.f[b.number], abs(v.e[a.number])), (name, "e_a = r f_b")
                assert close(v.e[b.number], m * v.f[a.number], abs(v.e[b.number])), (name, "e_b = r f_a")
            power_in, power_out = v.e[a.number] * v.f[a.number], v.e[b.number] * v.f[b.number]
            assert close(power_in, power_out, abs(power_in)), (name, "power through")
        elif kind == "R":
            n = numbers[0]
            assert close(v.e[n], params[name] * v.flow_in(name), abs(v.e[n])), (name, "e = R f_in")
        elif kind == "C" and f"{name}.q" in state:
            assert close(v.e[numbers[0]], state[f"{name}.q"] / params[name], abs(v.e[numbers[0]]))
        elif kind == "I" and f"{name}.p" in state:
            assert close(v.flow_in(name), state[f"{name}.p"] / params[name], abs(v.flow_in(name)))
        elif kind == "Se":
            assert v.e[numbers[0]] == 0.0
        elif kind == "Sf":
            assert v.f[numbers[0]] == 0.0


def stored_energy(bg: BondGraph, eqs: StateEquations) -> sympy.Expr:
    """H over the states plus the dependent storages, with the parameter values in."""
    values = values_of(eqs)
    energy = sympy.Integer(0)
    for name, symbol in zip(eqs.states, eqs.state_symbols):
        element = bg.element(name.rsplit(".", 1)[0])
        energy += symbol**2 / (2 * float(element.value))  # type: ignore[arg-type]
    for dep in eqs.dependent:
        energy += dep.constraint.xreplace(values) ** 2 / (2 * float(bg.element(dep.name).value))  # type: ignore[arg-type]
    return energy


def check_energy_balance(bg: BondGraph, eqs: StateEquations, v: BondValues, x: np.ndarray) -> None:
    """dH/dt = P_in - P_dissipated, with P_in = 0 (sources at zero)."""
    values = values_of(eqs)
    energy = stored_energy(bg, eqs)
    zero_inputs = {s: 0.0 for s in (*eqs.input_symbols, *eqs.derivative_symbols)}
    point = {**values, **zero_inputs, **dict(zip(eqs.state_symbols, x))}
    rate = sum(
        float(sympy.diff(energy, s).xreplace(point)) * float(r.xreplace(point))
        for s, r in zip(eqs.state_symbols, eqs.rhs)
    )
    dissipated = [v.e[bg.bonds_of(e.name)[0].number] * v.flow_in(e.name) for e in bg.elements if e.kind == "R"]
    assert all(p >= -1e-12 for p in dissipated), dissipated
    total = sum(dissipated)
    assert close(rate, -total, abs(rate) + total), (rate, total)


def check_stable(system: LinearSystem) -> None:
    if not system.states:
        return
    eigenvalues = np.linalg.eigvals(system.A)
    tolerance = 1e-9 * max(1.0, float(np.max(np.abs(eigenvalues))))
    assert np.all(eigenvalues.real <= tolerance), eigenvalues


def check_passive(spec: GraphSpec) -> None:
    bg = build(spec)
    derived = derive(spec, bond_outputs(bg), bg)
    if derived is None:
        return
    eqs, system = derived
    for x in random_states(eqs, 3, seed=len(spec.elements)):
        values = BondValues(bg, system, x)
        check_element_laws(bg, eqs, values, x)
        check_energy_balance(bg, eqs, values, x)
    check_stable(system)
    check_linear_model(spec, system)


def check_linear_model(spec: GraphSpec, system: LinearSystem) -> None:
    """With every storage independent, the matrices of the junction structure solved directly."""
    expected = linear_model(spec)
    if expected is None:
        note("dependent storages: no direct solution to compare")
        return
    assert system.states == expected.states, (spec, system.states, expected.states)
    assert sorted(system.inputs) == sorted(expected.inputs), (spec, system.inputs)
    columns = [system.inputs.index(name) for name in expected.inputs]
    for key, got, want in (
        ("A", system.A, expected.A),
        ("B", system.B[:, columns], expected.B),
        ("C", system.C, expected.C),
        ("D", system.D[:, columns], expected.D),
    ):
        np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9, err_msg=f"{key} of {spec}")


@pytest.mark.slow
@fixed(40)
@given(passive_specs(with_sources=True, shape="tree"))
def test_passive_trees_conserve_power_and_dissipate_energy(spec: GraphSpec) -> None:
    assert not junction_ring(spec)
    check_passive(spec)


@pytest.mark.slow
@fixed(15)
@given(passive_specs(with_sources=True, shape="network"))
def test_passive_networks_conserve_power_and_dissipate_energy(spec: GraphSpec) -> None:
    check_passive(spec)


@pytest.mark.slow
@fixed(20)
@given(passive_specs(with_sources=True))
def test_lambdified_rhs_equals_the_symbolic_rhs(spec: GraphSpec) -> None:
    bg = build(spec)
    derived = derive(spec, bond_outputs(bg), bg)
    if derived is None:
        return
    eqs, _ = derived
    model = eqs.numeric()
    inputs = (*eqs.input_symbols, *eqs.derivative_symbols)
    rng = np.random.default_rng(7)
    for _ in range(3):
        x = rng.uniform(-2.0, 2.0, len(eqs.states))
        u = rng.uniform(-1.0, 1.0, len(inputs))
        point = {**values_of(eqs), **dict(zip(eqs.state_symbols, x)), **dict(zip(inputs, u))}
        expected = np.array([float(r.xreplace(point)) for r in eqs.rhs])
        given = u if len(u) else np.zeros(1)
        np.testing.assert_allclose(model.rhs(0.0, x, given), expected, rtol=1e-10, atol=1e-12)
        expected_y = np.array([float(r.xreplace(point)) for r in eqs.output_rhs])
        np.testing.assert_allclose(model.output(0.0, x, given), expected_y, rtol=1e-10, atol=1e-12)


@pytest.mark.slow
@fixed(40)
@given(passive_specs(with_sources=True))
def test_sparse_path_equals_the_junction_structure_solved_directly(spec: GraphSpec) -> None:
    bg = build(spec)
    try:
        system = sparse_linearize(bg, outputs=bond_outputs(bg), dense=True)
    except CausalConflictError as error:
        assert not causality_exists(spec), f"SCAP reports a conflict, but a causality exists: {spec}: {error}"
        note("no causality exists")
        return
    except AlgebraicLoopError as error:
        assert singular_loop_allowed(spec), f"a singular loop, but the graph has a model: {spec}: {error}"
        note("no model exists")
        return
    note("derived")
    check_linear_model(spec, system)


# -- reordering and round trips ---------------------------------------------------------------
def reorder_file(text: str, seed: int) -> str:
    """The model file text with its element lines shuffled."""
    lines = text.splitlines()
    start, stop = lines.index("elements:") + 1, lines.index("bonds:")
    rows = lines[start:stop]
    random.Random(seed).shuffle(rows)
    return "\n".join(lines[:start] + rows + lines[stop:]) + "\n"


def transfer_matrix(eqs: StateEquations, s: complex) -> dict[tuple[str, str], complex]:
    """(output, input) -> G(s), with each input derivative u' folded in as s u."""
    sys = eqs.linearize()
    n = len(sys.states)
    G = sys.C @ np.linalg.solve(s * np.eye(n) - sys.A, sys.B) + sys.D if n else sys.D.astype(complex)
    table: dict[tuple[str, str], complex] = {}
    for j, name in enumerate(sys.inputs):
        base, factor = (name[:-1], s) if name.endswith("'") else (name, 1.0)
        for i, out in enumerate(sys.outputs):
            table[(out, base)] = table.get((out, base), 0.0) + factor * G[i, j]
    return table


def check_reordering(spec: GraphSpec, seed: int) -> None:
    bg = build(spec)
    other_bg = loads(reorder_file(dumps(bg), seed))
    assert [b.number for b in other_bg.bonds] == [b.number for b in bg.bonds]
    first, second = derive(spec, bond_outputs(bg), bg), derive(spec, bond_outputs(bg), other_bg)
    if first is None or second is None:  # a conflict depends only on the sources, not on the order
        assert (first is None) == (second is None), spec
        return
    (eqs, a_sys), (other, b_sys) = first, second
    assert sorted(other.states) == sorted(eqs.states) or other.order == eqs.order
    np.testing.assert_allclose(
        np.sort_complex(np.linalg.eigvals(a_sys.A)) if eqs.order else [],
        np.sort_complex(np.linalg.eigvals(b_sys.A)) if other.order else [],
        rtol=1e-7,
        atol=1e-9,
    )
    for s in S_POINTS if eqs.inputs else ():
        first_g, second_g = transfer_matrix(eqs, s), transfer_matrix(other, s)
        assert first_g.keys() == second_g.keys()
        for key, value in first_g.items():
            assert abs(value - second_g[key]) <= 1e-7 * (1.0 + abs(value)), (key, s, value, second_g[key])
    if set(eqs.states) == set(other.states):  # same states: A is only permuted, P A P^T
        order = [other.states.index(name) for name in eqs.states]
        np.testing.assert_allclose(b_sys.A[np.ix_(order, order)], a_sys.A, rtol=1e-10, atol=1e-12)
        columns = [other.inputs.index(name) for name in eqs.inputs]
        np.testing.assert_allclose(b_sys.B[np.ix_(order, columns)], a_sys.B[:, : len(columns)], atol=1e-12)


@pytest.mark.slow
@fixed(30)
@given(passive_specs(with_sources=True, shape="tree"), st.integers(0, 10_000))
def test_reordering_elements_of_a_tree_keeps_transfer_functions(spec: GraphSpec, seed: int) -> None:
    assert not junction_ring(spec)
    check_reordering(spec, seed)


@pytest.mark.slow
@fixed(8)
@given(passive_specs(with_sources=True, shape="network"), st.integers(0, 10_000))
def test_reordering_elements_of_a_network_keeps_transfer_functions(spec: GraphSpec, seed: int) -> None:
    check_reordering(spec, seed)


@pytest.mark.slow
@fixed(40)
@given(graph_specs())
def test_dump_and_loads_keep_elements_and_bonds(spec: GraphSpec) -> None:
    bg = build(spec)
    again = loads(dumps(bg))
    assert again.elements == bg.elements
    assert again.bonds == bg.bonds
    assert dumps(again) == dumps(bg)


@pytest.mark.slow
@fixed(20)
@given(passive_specs(with_sources=True))
def test_dump_and_loads_keep_the_equations(spec: GraphSpec) -> None:
    bg = build(spec)
    derived = derive(spec, bg=bg)
    if derived is None:
        return
    eqs, _ = derived
    again = derive_equations(loads(dumps(bg)))
    assert again.states == eqs.states and again.inputs == eqs.inputs
    assert sympy.srepr(again.rhs) == sympy.srepr(eqs.rhs)


@pytest.mark.parametrize("value", [1e-6, 2.5e-300, 1e16, 123456789.0, -0.0, 1 / 3])
def test_dump_writes_numbers_that_read_back_as_the_same_numbers(value: float) -> None:
    bg = BondGraph("v").add("C1", "C", value=value).add("J", "0").add("R1", "R", value=2)
    bg.connect("J", "C1")
    bg.connect("J", "R1")
    again = loads(dumps(bg))
    assert isinstance(again.element("C1").value, float)
    assert again.element("C1").value == value
    assert again.element("R1").value == 2 and isinstance(again.element("R1").value, int)


# -- the smallest examples found on graphs with junction loops ------------------------------------
GY_LOOP = GraphSpec(
    (("Z1", "0", None), ("Z2", "0", None), ("O1", "1", None), ("GY1", "GY", 0.5), ("C1", "C", 0.25)),
    (("Z1", "GY1"), ("Z1", "Z2"), ("GY1", "O1"), ("O1", "Z2"), ("C1", "O1")),
)


def test_the_gyrator_loop_has_exactly_one_valid_causality() -> None:
    """Checked by hand: C1 must take derivative causality (the only assignment)."""
    assert causality_exists(GY_LOOP)
    assert not causality_exists(GraphSpec(GY_LOOP.elements[:4], GY_LOOP.bonds[:4]))


def test_scap_finds_the_causality_of_the_gyrator_loop() -> None:
    c = assign_causality(build(GY_LOOP))
    assert c.dependent == ("C1",)


CAPACITOR_LOOP = GraphSpec(  # C4 from node Z1 to ground; C1 and C2 in two branches from Z1 to Z2
    (("Z1", "0", None), ("Z2", "0", None), ("O1", "1", None), ("C1", "C", 1.0), ("O2", "1", None),
     ("C2", "C", 2.0), ("C4", "C", 4.0)),
    (("Z1", "O1"), ("O1", "Z2"), ("O1", "C1"), ("Z1", "O2"), ("O2", "Z2"), ("O2", "C2"), ("Z1", "C4")),
)


def test_the_capacitor_loop_with_the_shunt_first_gives_two_states() -> None:
    # C1 and C2 in parallel branches must share one voltage: one of them is dependent,
    # q2 = C2/C1 q1; no resistor, so nothing moves: dx/dt = 0.
    eqs = derive_equations(build(CAPACITOR_LOOP.reordered([6, 0, 1, 2, 3, 4, 5])))
    assert eqs.states == ("C4.q", "C1.q")
    assert [d.name for d in eqs.dependent] == ["C2"]
    assert list(eqs.rhs) == [0, 0]


def test_the_capacitor_loop_in_file_order_gives_two_states() -> None:
    # with the shunt C4 last, SCAP made C4 dependent and left a loop of gain 1 between C1 and C2
    eqs = derive_equations(build(CAPACITOR_LOOP))
    assert sorted(eqs.states) == ["C1.q", "C4.q"]
    assert [d.name for d in eqs.dependent] == ["C2"]
    assert list(eqs.rhs) == [0, 0]


# C2 and C3 in two branches from Z1 to Z2 (one voltage), the flow source Sf1 in a third branch, the
# inertia I1 from Z1 to ground
TIED_STORAGES = GraphSpec(
    (("Z1", "0", None), ("Z2", "0", None), ("O1", "1", None), ("Sf1", "Sf", None), ("O2", "1", None),
     ("C2", "C", 1.0), ("O3", "1", None), ("C3", "C", 0.25), ("I1", "I", 1.0)),
    (("C2", "O2"), ("Z2", "O3"), ("Z2", "O2"), ("O1", "Z2"), ("O3", "Z1"), ("C3", "O3"), ("O2", "Z1"),
     ("O1", "Sf1"), ("I1", "Z1"), ("O1", "Z1")),
)


def test_the_tied_storages_have_a_model() -> None:
    # By hand (bond numbers in the order above): O2 gives e_C2 = e_Z1 - e_Z2 and O3 e_C3 = e_Z1 - e_Z2,
    # so q3/C3 = q2/C2; O1 carries the source flow u out to Z2 and Z1. Z2: i2 + i3 = u (the branch
    # flows of O2, O3); Z1: i2 + i3 + f9 + u = 0, so f9 = -2u and I1, whose bond points away,
    # takes p = 2 I u. C2 and C3 both point away: dq2/dt + dq3/dt = -u, hence with C2 integral
    # (1 + C3/C2) dq2/dt = -u: dq2/dt = -0.8 u.
    assert junction_ring(TIED_STORAGES) and has_model(TIED_STORAGES) and linear_model(TIED_STORAGES) is None
    assert tied_storages(TIED_STORAGES)


def test_a_capacitor_loop_beside_an_inertia_fed_by_a_flow_source() -> None:
    eqs = derive_equations(build(TIED_STORAGES))
    assert eqs.order == 1 and {d.name for d in eqs.dependent} == {"I1", "C2", "C3"} - {eqs.states[0][:-2]}
    rate = {"C2.q": -1.0 / (1.0 + 0.25 / 1.0), "C3.q": -0.25 / (1.0 + 0.25)}[eqs.states[0]]  # -u C_i/(C2 + C3)
    lin = eqs.linearize()
    np.testing.assert_allclose(lin.A, [[0.0]], atol=1e-12)
    np.testing.assert_allclose(lin.B[0, lin.inputs.index("Sf1")], rate, rtol=1e-12)


# -- the direct solution itself, against hand derivations -----------------------------------------
def test_the_direct_solution_reproduces_a_hand_derived_gyrator_circuit() -> None:
    # tests/test_sparse.py derives it: dq1/dt = q2, dq2/dt = -2 q1 - q2 + u/2 (r = 2)
    spec = GraphSpec(
        (("V", "Se", None), ("J1", "1", None), ("R1", "R", 1.0), ("C1", "C", 0.25), ("G", "GY", 2.0),
         ("Z2", "0", None), ("C2", "C", 0.5), ("R2", "R", 4.0)),
        (("V", "J1"), ("J1", "R1"), ("J1", "C1"), ("J1", "G"), ("G", "Z2"), ("Z2", "C2"), ("Z2", "R2")),
    )
    model = linear_model(spec)
    assert model is not None and model.states == ("C1.q", "C2.q") and model.inputs == ("V",)
    np.testing.assert_allclose(model.A, [[0.0, 1.0], [-2.0, -1.0]], atol=1e-12)
    np.testing.assert_allclose(model.B, [[0.0], [0.5]], atol=1e-12)
    first_bond = [0, len(spec.bonds)]  # e1 = u, f1 = i = q2/(r C2) = q2
    np.testing.assert_allclose(model.C[first_bond], [[0.0, 0.0], [0.0, 1.0]], atol=1e-12)
    np.testing.assert_allclose(model.D[first_bond], [[1.0], [0.0]], atol=1e-12)


def test_tied_storages_are_decided_without_the_engine() -> None:
    # both charges of the capacitor loop given: its two voltages contradict, no unique solution
    assert junction_ring(CAPACITOR_LOOP) and linear_model(CAPACITOR_LOOP) is None
    assert tied_storages(CAPACITOR_LOOP)
    # C2 replaced by a resistor: still a ring, but the storages are independent. Z2 gives
    # i1 + i2 = 0 and Z1 then i4 = 0; O2: v1 = R2 i2 = -R2 i1, so dq1/dt = -q1/(C1 R2), C4 stays.
    damped = GraphSpec(
        tuple(("R2", "R", 2.0) if row[0] == "C2" else row for row in CAPACITOR_LOOP.elements),
        tuple((tail, "R2" if head == "C2" else head) for tail, head in CAPACITOR_LOOP.bonds),
    )
    assert junction_ring(damped) and not tied_storages(damped)
    model = linear_model(damped)
    assert model is not None and model.states == ("C1.q", "C4.q")
    np.testing.assert_allclose(model.A, [[-0.5, 0.0], [0.0, 0.0]], atol=1e-12)
    check_passive(damped)  # the engine must derive it, and agree
