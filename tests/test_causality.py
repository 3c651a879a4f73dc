"""SCAP outcomes on small hand-built graphs."""

import pytest
from helpers import graph

from bondgraph import assign_causality, load
from bondgraph.errors import CausalConflictError


def test_rlc_all_integral(models_dir):
    c = assign_causality(load(models_dir / "rlc_series.yaml"))
    assert c.integral == ("L1", "C1")
    assert c.dependent == () and c.arbitrary == ()
    assert c.outcome == "integral"
    # V sets the effort on bond 1; L1 receives effort (stroke at L1); C1 sets effort
    assert c.effort_setter[1] == "V" and c.stroke[1] == "J"
    assert c.stroke[3] == "L1"
    assert c.effort_setter[4] == "C1"
    assert c.effort_setter[2] == "R1"  # R1 takes the loop current and gives its voltage


def two_inertias():
    return graph(
        [("T", "Se", "u"), ("w", "1"), ("J1", "I", 1.0), ("J2", "I", 3.0)],
        [("T", "w"), ("w", "J1"), ("w", "J2")],
    )


def test_second_inertia_on_a_shaft_is_dependent():
    c = assign_causality(two_inertias())
    assert (c.integral, c.dependent, c.outcome) == (("J1",), ("J2",), "dependent")
    assert c.paths["J2"][-1] == "J2" and "J1" in c.paths["J2"]


def test_prefer_decides_which_storage_is_dependent():
    c = assign_causality(two_inertias(), prefer=["J2"])
    assert (c.integral, c.dependent) == (("J2",), ("J1",))


def test_inertia_behind_a_transformer_is_dependent():
    bg = graph(
        [("T", "Se", "u"), ("w1", "1"), ("J1", "I", 1.0), ("n", "TF", 2.0), ("w2", "1"), ("J2", "I", 1.0)],
        [("T", "w1"), ("w1", "J1"), ("w1", "n"), ("n", "w2"), ("w2", "J2")],
    )
    c = assign_causality(bg)
    assert c.dependent == ("J2",)
    assert c.role(bg.bond("n", "w2"), "n") == "f"  # the TF passes J1's flow on


def test_source_forces_derivative_causality():
    bg = graph([("V", "Se", "u"), ("J", "0"), ("C1", "C", 2.0)], [("V", "J"), ("J", "C1")])
    c = assign_causality(bg)
    assert c.integral == () and c.dependent == ("C1",)
    assert c.paths["C1"] == ("V", "J", "C1")


def series_resistors_between_capacitors(first="R1"):
    rs = [("R1", "R", 1.0), ("R2", "R", 3.0)]
    if first == "R2":
        rs.reverse()
    return graph(
        [("C1", "C", 1.0), ("A", "0"), ("J", "1"), *rs, ("B", "0"), ("C2", "C", 2.0)],
        [("A", "C1"), ("A", "J"), ("J", "B"), ("B", "C2"), ("J", "R1"), ("J", "R2")],
    )


def test_resistors_in_series_between_capacitors_need_one_loop_variable():
    c = assign_causality(series_resistors_between_capacitors())
    assert c.integral == ("C1", "C2")
    assert c.arbitrary == ("R1",)
    assert c.outcome == "loops"
    # R1 got resistance causality (it sets the effort), so R2 must take conductance
    bg = c.model
    assert c.role(bg.bond("J", "R1"), "R1") == "e"
    assert c.role(bg.bond("J", "R2"), "R2") == "f"


def test_element_order_chooses_the_arbitrary_resistor():
    c = assign_causality(series_resistors_between_capacitors(first="R2"))
    assert c.arbitrary == ("R2",)


@pytest.mark.parametrize(
    ("elements", "bonds", "junction", "path"),
    [
        ([("E1", "Se", "a"), ("J", "0"), ("E2", "Se", "b")], [("E1", "J"), ("J", "E2")], "J", "E1 -> J <- E2"),
        ([("F1", "Sf", "a"), ("J", "1"), ("F2", "Sf", "b")], [("F1", "J"), ("J", "F2")], "J", "F1 -> J <- F2"),
        (
            [("E1", "Se", "a"), ("T1", "TF", 2.0), ("J", "0"), ("E2", "Se", "b")],
            [("E1", "T1"), ("T1", "J"), ("E2", "J")],
            "J",
            "E1 -> T1 -> J <- E2",
        ),
        (
            [("E1", "Se", "a"), ("G", "GY", 2.0), ("J", "1"), ("F2", "Sf", "b"), ("R", "R", 1.0)],
            [("E1", "G"), ("G", "J"), ("F2", "J"), ("J", "R")],
            "J",
            "E1 -> G -> J <- F2",
        ),
    ],
)
def test_conflicts_name_junction_elements_and_path(elements, bonds, junction, path):
    with pytest.raises(CausalConflictError) as info:
        assign_causality(graph(elements, bonds))
    error = info.value
    assert error.junction == junction
    assert error.path == path
    assert set(error.elements) == {path.split(" ")[0], path.split(" ")[-1]}
    assert path in str(error) and "contradict" in str(error)


def test_effort_source_on_effort_source_is_a_conflict():
    with pytest.raises(CausalConflictError, match=r"E1.*E2|E2.*E1"):
        assign_causality(graph([("E1", "Se", "a"), ("E2", "Se", "b")], [("E1", "E2")]))


def test_conflict_hint_is_physical():
    with pytest.raises(CausalConflictError, match="internal resistance"):
        assign_causality(graph([("E1", "Se", "a"), ("J", "0"), ("E2", "Se", "b")], [("E1", "J"), ("J", "E2")]))


def test_effort_source_behind_gyrator_is_a_flow_source_on_a_one_junction():
    bg = graph(
        [("E1", "Se", "a"), ("G", "GY", 2.0), ("J", "1"), ("E2", "Se", "b"), ("R", "R", 1.0)],
        [("E1", "G"), ("G", "J"), ("E2", "J"), ("J", "R")],
    )
    c = assign_causality(bg)
    assert c.integral == () and c.arbitrary == ()
    assert c.role(bg.bond("G", "J"), "G") == "f"  # the gyrator sets the common flow


def test_causality_is_deterministic(models_dir):
    first = assign_causality(load(models_dir / "quarter_car.yaml"))
    second = assign_causality(load(models_dir / "quarter_car.yaml"))
    assert dict(first.effort_setter) == dict(second.effort_setter)
