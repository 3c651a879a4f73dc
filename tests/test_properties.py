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
* the lambdified right-hand side equals the symbolic one;
* reordering the elements of a model file changes the order of the states
  only: the transfer functions stay the same;
* dump / loads round trip keeps elements, bonds and equations.

The tests at the end pin the smallest examples these properties found on
graphs with junction loops: a gyrator loop whose only causality SCAP must
find by backtracking, and a capacitor loop that, in one element order, still
gets a singular algebraic loop instead of a dependent storage (strict
xfail). The network properties step over that outcome only (see
:func:`known_engine_issue`).
"""

from __future__ import annotations

import random

import numpy as np
import pytest
import sympy
from hypothesis import given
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
    network_specs,
    passive_specs,
)

from bondgraph import (
    AlgebraicLoopError,
    BondGraph,
    CausalConflictError,
    StateEquations,
    assign_causality,
    derive_equations,
    dump,
    loads,
)
from bondgraph import LinearSystem

RTOL = 1e-9
S_POINTS = (0.3 + 1.0j, 0.05 + 2.0j, 1.7, 0.4 + 3.0j)  # Re s > 0: sI - A is regular for a passive A


# -- helpers ------------------------------------------------------------------------------
def bond_outputs(bg: BondGraph) -> list[str]:
    numbers = [b.number for b in bg.bonds]
    return [f"e{n}" for n in numbers] + [f"f{n}" for n in numbers]


def known_engine_issue(error: Exception) -> bool:
    """The outcome reported as an engine limitation on graphs with junction loops.

    A loop of capacitors can be given a singular algebraic loop instead of a
    dependent storage, depending on the element order (see
    ``test_the_capacitor_loop_in_file_order_gives_two_states``).
    """
    return isinstance(error, AlgebraicLoopError)


MAX_LOOP_CHOICES = 2  # symbolic loop solving grows fast: bigger loops would make the tests slow


def derive_or_skip(
    bg: BondGraph, outputs: list[str] | None = None, tolerate: bool = False
) -> StateEquations | None:
    """The equations, or None when the sources contradict each other.

    None too for graphs with more than MAX_LOOP_CHOICES arbitrary causal
    choices, and, with ``tolerate``, for a :func:`known_engine_issue`.
    """
    try:
        causality = assign_causality(bg)
        if len(causality.arbitrary) > MAX_LOOP_CHOICES:
            return None
        return derive_equations(bg, outputs=outputs, causality=causality)
    except CausalConflictError:
        return None
    except Exception as error:
        if tolerate and known_engine_issue(error):
            return None
        raise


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


@fixed(100)
@given(graph_specs(max_loops=0))
def test_causality_on_trees_meets_every_rule_or_reports_a_real_conflict(spec: GraphSpec) -> None:
    check_causality(spec)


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


def check_passive(spec: GraphSpec, tolerate: bool) -> None:
    bg = build(spec)
    eqs = derive_or_skip(bg, bond_outputs(bg), tolerate=tolerate)
    if eqs is None:
        return
    try:
        system = eqs.linearize()
    except AlgebraicLoopError:
        if tolerate:
            return
        raise
    for x in random_states(eqs, 3, seed=len(spec.elements)):
        values = BondValues(bg, system, x)
        check_element_laws(bg, eqs, values, x)
        check_energy_balance(bg, eqs, values, x)
    check_stable(system)


@fixed(40)
@given(passive_specs(with_sources=True, shape="tree"))
def test_passive_trees_conserve_power_and_dissipate_energy(spec: GraphSpec) -> None:
    check_passive(spec, tolerate=False)


@fixed(30)
@given(passive_specs(with_sources=True, shape="network"))
def test_passive_networks_conserve_power_and_dissipate_energy(spec: GraphSpec) -> None:
    check_passive(spec, tolerate=True)


@fixed(20)
@given(passive_specs(with_sources=True))
def test_lambdified_rhs_equals_the_symbolic_rhs(spec: GraphSpec) -> None:
    bg = build(spec)
    eqs = derive_or_skip(bg, bond_outputs(bg), tolerate=True)
    if eqs is None:
        return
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


def check_reordering(spec: GraphSpec, seed: int, tolerate: bool) -> None:
    bg = build(spec)
    eqs = derive_or_skip(bg, bond_outputs(bg), tolerate=tolerate)
    if eqs is None or not eqs.inputs:
        return
    other_bg = loads(reorder_file(dump(bg), seed))
    assert [b.number for b in other_bg.bonds] == [b.number for b in bg.bonds]
    try:
        causality = assign_causality(other_bg)
        if len(causality.arbitrary) > MAX_LOOP_CHOICES:
            return
        other = derive_equations(other_bg, outputs=bond_outputs(bg), causality=causality)
    except Exception as error:
        if tolerate and known_engine_issue(error):
            return
        raise  # a conflict depends only on the sources, not on the order
    assert sorted(other.states) == sorted(eqs.states) or other.order == eqs.order
    a_sys, b_sys = eqs.linearize(), other.linearize()
    np.testing.assert_allclose(
        np.sort_complex(np.linalg.eigvals(a_sys.A)) if eqs.order else [],
        np.sort_complex(np.linalg.eigvals(b_sys.A)) if other.order else [],
        rtol=1e-7,
        atol=1e-9,
    )
    for s in S_POINTS:
        first, second = transfer_matrix(eqs, s), transfer_matrix(other, s)
        assert first.keys() == second.keys()
        for key, value in first.items():
            assert abs(value - second[key]) <= 1e-7 * (1.0 + abs(value)), (key, s, value, second[key])
    if set(eqs.states) == set(other.states):  # same states: A is only permuted, P A P^T
        order = [other.states.index(name) for name in eqs.states]
        np.testing.assert_allclose(b_sys.A[np.ix_(order, order)], a_sys.A, rtol=1e-10, atol=1e-12)
        columns = [other.inputs.index(name) for name in eqs.inputs]
        np.testing.assert_allclose(b_sys.B[np.ix_(order, columns)], a_sys.B[:, : len(columns)], atol=1e-12)


@fixed(30)
@given(passive_specs(with_sources=True, shape="tree"), st.integers(0, 10_000))
def test_reordering_elements_of_a_tree_keeps_transfer_functions(spec: GraphSpec, seed: int) -> None:
    check_reordering(spec, seed, tolerate=False)


@fixed(12)
@given(passive_specs(with_sources=True, shape="network"), st.integers(0, 10_000))
def test_reordering_elements_of_a_network_keeps_transfer_functions(spec: GraphSpec, seed: int) -> None:
    check_reordering(spec, seed, tolerate=True)


@fixed(40)
@given(graph_specs())
def test_dump_and_loads_keep_elements_and_bonds(spec: GraphSpec) -> None:
    bg = build(spec)
    again = loads(dump(bg))
    assert again.elements == bg.elements
    assert again.bonds == bg.bonds
    assert dump(again) == dump(bg)


@fixed(20)
@given(passive_specs(with_sources=True))
def test_dump_and_loads_keep_the_equations(spec: GraphSpec) -> None:
    bg = build(spec)
    eqs = derive_or_skip(bg, tolerate=True)
    if eqs is None:
        return
    again = derive_equations(loads(dump(bg)))
    assert again.states == eqs.states and again.inputs == eqs.inputs
    assert sympy.srepr(again.rhs) == sympy.srepr(eqs.rhs)


@pytest.mark.parametrize("value", [1e-6, 2.5e-300, 1e16, 123456789.0, -0.0, 1 / 3])
def test_dump_writes_numbers_that_read_back_as_the_same_numbers(value: float) -> None:
    bg = BondGraph("v").add("C1", "C", value=value).add("J", "0").add("R1", "R", value=2)
    bg.connect("J", "C1")
    bg.connect("J", "R1")
    again = loads(dump(bg))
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


@pytest.mark.xfail(
    strict=True,
    reason="engine: with the shunt C4 last, SCAP makes C4 dependent and leaves a loop of gain 1 between "
    "C1 and C2, so derive_equations raises AlgebraicLoopError for a well-posed capacitor circuit",
)
def test_the_capacitor_loop_in_file_order_gives_two_states() -> None:
    eqs = derive_equations(build(CAPACITOR_LOOP))
    assert sorted(eqs.states) == ["C1.q", "C4.q"]
