"""Building graphs in Python, and the structural errors."""

import math

import pytest
from helpers import graph

from bondgraph import BondGraph, ModelError
from bondgraph.elements import KINDS


def test_all_kinds_are_in_the_table():
    assert set(KINDS) == {"Se", "Sf", "MSe", "MSf", "C", "I", "R", "TF", "GY", "MTF", "MGY", "0", "1", "De", "Df"}
    assert KINDS["TF"].ports == 2 and KINDS["0"].ports is None and KINDS["Se"].ports == 1


def test_bonds_are_numbered_in_order_and_keep_direction():
    bg = graph([("V", "Se", "u"), ("J", "1"), ("R", "R", 1.0)], [("V", "J"), ("J", "R")])
    assert [(b.number, b.tail, b.head) for b in bg.bonds] == [(1, "V", "J"), (2, "J", "R")]
    assert bg.graph.has_edge("V", "J") and not bg.graph.has_edge("J", "V")
    assert [e.name for e in bg.elements] == ["V", "J", "R"]


def test_junction_kind_accepts_integers():
    bg = BondGraph().add("J", 0).add("K", 1)
    assert [e.kind for e in bg.elements] == ["0", "1"]


def test_source_without_value_is_driven_by_an_input_named_after_it():
    assert BondGraph().add("E", "Se").element("E").input == "E"


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda bg: bg.add("X", "Q"), "unknown kind 'Q'"),
        (lambda bg: bg.add("R1", "R", value=1.0), "already used"),
        (lambda bg: bg.add("R2", "R", value=[1, 2]), "expected a number or a name"),
        (lambda bg: bg.add("R2", "R", value=math.nan), "finite"),
        (lambda bg: bg.add("R2", "R", value=math.inf), "finite"),
        (lambda bg: bg.add("2R", "R", value=1.0), "expected a letter"),
        (lambda bg: bg.connect("J", "nowhere"), "unknown element 'nowhere'"),
        (lambda bg: bg.connect("R1", "J"), "insert a 0- or 1-junction"),
        (lambda bg: bg.add("R3", "R", input="u"), "takes no 'input'"),
    ],
)
def test_bad_building_steps(call, message):
    bg = graph([("J", "1"), ("R1", "R", 1.0)], [("J", "R1")])
    with pytest.raises(ModelError, match=message):
        call(bg)


def test_structural_problems_are_collected_together():
    bg = BondGraph()
    bg.add("A", "1").add("R1", "R", value=1.0).add("R2", "R", value=1.0).add("T", "TF", value=2.0)
    bg.add("B", "0").add("C1", "C", value=1.0)
    bg.connect("A", "R1")  # A: a junction with one bond
    bg.connect("T", "R2")  # T: a two-port with an outgoing bond ...
    bg.connect("T", "B")  # ... and a second outgoing one
    bg.connect("B", "C1")
    bg.connect("C1", "R2")  # C1 and R2: 1-ports with two bonds
    with pytest.raises(ModelError) as info:
        bg.validate()
    problems = info.value.problems
    text = "\n".join(problems)
    assert "'A' (1): a junction needs at least 2 bonds, found 1" in text
    assert "'T' (TF): a two-port needs exactly one bond in and one bond out" in text
    assert "'C1' (C): a 1-port needs exactly 1 bond, found 2" in text
    assert "'R2' (R): a 1-port needs exactly 1 bond, found 2" in text
    assert len(problems) == 4


def test_with_element_returns_a_changed_copy():
    bg = graph([("J", "1"), ("R1", "R", 1.0), ("R2", "R", 2.0)], [("J", "R1"), ("J", "R2")])
    changed = bg.with_element("R1", value=5.0)
    assert changed.element("R1").value == 5.0 and bg.element("R1").value == 1.0


def test_a_two_port_given_both_a_value_and_a_modulus_is_refused() -> None:
    import pytest

    from bondgraph import BondGraph, ModelError

    with pytest.raises(ModelError, match=r"give either value \(2.0\) or modulus \(3.0\), not both"):
        BondGraph().add("T", "TF", value=2.0, modulus=3.0)


def test_a_local_parameter_or_an_auxiliary_state_that_takes_another_name_is_refused() -> None:
    import pytest

    from bondgraph import BondGraph, ModelError, derive_equations, sparse_linearize

    shadow = BondGraph("shadow").add("V", "Se", input="u").add("J", "1")
    shadow.add("R1", "R", law="k*f", params={"k": 2.0, "u": 3.0}).add("C1", "C", value=1.0)
    for tail, head in [("V", "J"), ("J", "R1"), ("J", "C1")]:
        shadow.connect(tail, head)
    with pytest.raises(ModelError, match="local parameter 'u' has the name of an input"):
        derive_equations(shadow)
    angle = BondGraph("angle", parameters={"m": 2.0}).add("V", "Se", input="u").add("J", "1")
    angle.add("R1", "R", value=1.0).add("I1", "I", value=1.0)
    for tail, head in [("V", "J"), ("J", "R1"), ("J", "I1")]:
        angle.connect(tail, head)
    angle.add_aux_state("m", ("J", "I1"))
    for derive in (derive_equations, sparse_linearize):
        with pytest.raises(ModelError, match="auxiliary state 'm' has the name of a parameter"):
            derive(angle)
