"""The causality a user sees is the one the equations use: assign_causality, draw and both derivations agree.

The circuit: two nodes Z1 and Z2 (0-junctions) joined by two branches
(1-junctions O1 and O2) holding the capacitors C1 and C2 — a loop of
capacitors through junctions — beside a shunt capacitor C4 from Z1 to ground
and a resistor R from Z2 to ground. C1 and C2 share the voltage v12 = v1 - v2,
so one of them has no state of its own. SCAP, in element order, keeps C1 and
C2 integral and puts the shunt C4 in derivative causality; the loop of
junctions is then singular (v1 = v1 - q1/C1 + q2/C2), and the derivation makes
C2 dependent and keeps C4 integral.

By hand, with v1 = q4/C4 the voltage of Z1 and v2 = v1 - q1/C1 that of Z2:
the branch currents from Z1 to Z2 are dq1/dt and dq2/dt = (C2/C1) dq1/dt
(q2 = C2 q1/C1), KCL at Z2 makes their sum the current v2/R into R, and KCL
at Z1 makes it -dq4/dt. In the states (q1, q4):

    dq1/dt = (q4/C4 - q1/C1) / (R (1 + C2/C1))
    dq4/dt = -(q4/C4 - q1/C1) / R
"""

from __future__ import annotations

import itertools
import random

import numpy as np
import pytest
from hypothesis import assume, given
from strategies import build, fixed, network_specs
from test_causality_order import C1, C2, C4, ELEMENTS, R, circuit

import bondgraph as bgt
from bondgraph import BondGraph, BondGraphError, assign_causality, derive_equations
from bondgraph.derive.causality import scap
from bondgraph.errors import CausalConflictError
from bondgraph.render.dot import to_dot
from bondgraph.render.layout import drawing_geometry

A_BY_HAND = np.array([
    [-1.0 / (C1 * R * (1 + C2 / C1)), 1.0 / (C4 * R * (1 + C2 / C1))],
    [1.0 / (C1 * R), -1.0 / (C4 * R)],
])


def loop_beside_a_shunt(order: tuple[int, ...] = tuple(range(len(ELEMENTS)))) -> BondGraph:
    """The circuit above, its elements in ``order`` (the same model as test_causality_order's)."""
    return circuit(order)


def test_scap_alone_is_greedy_here() -> None:
    """The situation the rest is about: SCAP's first assignment is not the one the equations can use."""
    greedy = scap(loop_beside_a_shunt().validate().snapshot())
    assert greedy.integral == ("C1", "C2") and greedy.dependent == ("C4",)


def test_assign_causality_returns_the_causality_of_the_equations() -> None:
    bg = loop_beside_a_shunt()
    seen = assign_causality(bg)
    eqs = derive_equations(bg)
    assert dict(seen.stroke) == dict(eqs.causality.stroke)
    assert dict(seen.effort_setter) == dict(eqs.causality.effort_setter)
    assert seen.integral == eqs.causality.integral == ("C1", "C4")
    assert seen.dependent == eqs.causality.dependent == ("C2",) and seen.coupled == ("C2",)
    assert "dependent storage C2" in eqs.report() and "C2 made dependent" in eqs.report()
    assert "dependent storage C2 (derivative causality, a loop of junctions ties it" in seen.summary()
    assert "C4" not in seen.summary().split("\n", 1)[1]
    np.testing.assert_allclose(eqs.linearize().A, A_BY_HAND, rtol=1e-13)
    # the causality seen, given back, is the one used: the same equations
    again = derive_equations(bg, causality=seen)
    assert again.causality is seen and again.rhs == eqs.rhs


def test_the_sparse_derivation_uses_it_too() -> None:
    bg = loop_beside_a_shunt()
    seen = assign_causality(bg)
    for system in (bgt.sparse_linearize(bg, dense=True), bgt.sparse_linearize(bg, causality=seen, dense=True)):
        assert system.states == ("C1.q", "C4.q")
        np.testing.assert_allclose(system.A, A_BY_HAND, rtol=1e-13)


def test_the_drawing_marks_the_storage_the_equations_make_dependent() -> None:
    bg = loop_beside_a_shunt()
    used = derive_equations(bg).causality
    geometry = drawing_geometry(bg)
    assert geometry.derivative == ("C2",)
    assert {bond.number: bond.stroke_end for bond in geometry.bonds} == dict(used.stroke)
    assert geometry.legend == (("derivative", "storage in derivative causality (no state of its own): C2"),)
    dot = to_dot(bg)
    highlighted = [line.split()[0] for line in dot.splitlines() if "fontcolor" in line]
    assert highlighted == ['"C2"']


ORDERS = random.Random(26).sample(list(itertools.permutations(range(len(ELEMENTS)))), 6)


def test_the_command_line_check_shows_it(tmp_path, capsys) -> None:
    from bondgraph.cli import main

    path = tmp_path / "loop.yaml"
    path.write_text(bgt.dumps(loop_beside_a_shunt()))
    assert main(["check", str(path)]) == 0
    out = capsys.readouterr().out
    assert "order 2: integral storages C1, C4" in out
    assert "dependent storage C2 (derivative causality, a loop of junctions ties it" in out
    assert "dependent storage C4" not in out


@pytest.mark.parametrize("order", ORDERS)
def test_in_any_element_order_the_strokes_seen_are_those_used(order: tuple[int, ...]) -> None:
    bg = loop_beside_a_shunt(order)
    seen, used = assign_causality(bg), derive_equations(bg).causality
    assert dict(seen.stroke) == dict(used.stroke) and seen.dependent == used.dependent
    assert used.dependent in (("C1",), ("C2",))  # one of the two tied capacitors, never the shunt


def test_a_resistor_law_that_works_one_way_is_seen_with_that_causality() -> None:
    """R2's law f = g e**2 cannot be solved for e, so R2 takes the effort and R1 sets it, in either order.

    SCAP alone, with R2 listed first, gives R2 the resistance causality (it would set the effort).
    """
    bg = BondGraph("one_way").add("R2", "R", conductance_law="g*e**2", params={"g": 0.5})
    bg.add("S", "Sf", input="i").add("J", "0").add("R1", "R", value=2.0)
    for tail, head in [("S", "J"), ("J", "R2"), ("J", "R1")]:
        bg.connect(tail, head)
    assert scap(bg.validate().snapshot()).role(2, "R2") == "e"
    seen, used = assign_causality(bg), derive_equations(bg, outputs=["R1.e"]).causality
    assert seen == used and seen.role(2, "R2") == "f" and seen.role(3, "R1") == "e"


def test_a_law_forced_the_other_way_is_a_conflict_here_too() -> None:
    """An effort source on a friction e = F0 sign(f), which works from the flow only: no causality to see."""
    bg = BondGraph("friction").add("E", "Se", input="u").add("J", "0")
    bg.add("Rf", "R", law="F0*sign(f)", params={"F0": 2.0})
    bg.connect("E", "J")
    bg.connect("J", "Rf")
    with pytest.raises(CausalConflictError, match="Rf"):
        derive_equations(bg)
    with pytest.raises(CausalConflictError, match="Rf"):
        assign_causality(bg)
    assert "no causal strokes" in to_dot(bg)


STORAGE_RINGS = network_specs(kinds=("C", "I", "C", "I", "Se", "Sf"), max_nodes=3, max_branches=4, max_shunts=1)


@pytest.mark.slow
@fixed(15)
@given(STORAGE_RINGS)
def test_networks_of_tied_storages_show_the_causality_of_their_equations(spec) -> None:
    """Rings of capacitors and chains of inertias, many tied: what is seen is what both derivations use."""
    bg = build(spec)
    try:
        eqs = derive_equations(bg)
    except CausalConflictError:
        with pytest.raises(CausalConflictError):
            assign_causality(bg)
        return
    except BondGraphError:
        assume(False)
        return
    seen = assign_causality(bg)
    assert dict(seen.stroke) == dict(eqs.causality.stroke), spec
    assert (seen.integral, seen.dependent, seen.coupled) == (
        eqs.causality.integral, eqs.causality.dependent, eqs.causality.coupled)
    try:
        system = bgt.sparse_linearize(bg)
    except BondGraphError:
        return
    assert system.states == eqs.states, spec
