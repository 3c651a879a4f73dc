"""``BondGraph.from_arrays``: the graph ``add`` and ``connect`` would build, or one error listing every problem."""

from __future__ import annotations

import gc

import numpy as np
import pytest
from hypothesis import given
from strategies import build, fixed, graph_specs

from benchmarks.models import chain, chain_arrays
from bondgraph import BondGraph, ModelError, assign_causality, sparse_linearize
from bondgraph.bulk import Columns, paused_collector


def columns(bg: BondGraph) -> dict:
    """The columns of a graph of plain elements (kind, value, input only)."""
    elements = bg.elements
    return {
        "names": [e.name for e in elements],
        "kinds": [e.kind for e in elements],
        "values": [e.value for e in elements],
        "inputs": [e.input for e in elements],
        "tails": [b.tail for b in bg.bonds],
        "heads": [b.head for b in bg.bonds],
    }


def rlc() -> dict:
    return {
        "names": ["V", "J", "R1", "L1", "C1"],
        "kinds": ["Se", "1", "R", "I", "C"],
        "tails": [0, 1, 1, 1],
        "heads": [1, 2, 3, 4],
        "values": [None, None, 2.0, 0.5, 0.1],
        "inputs": ["u", None, None, None, None],
    }


def by_hand() -> BondGraph:
    bg = BondGraph("rlc").add("V", "Se", input="u").add("J", "1")
    bg.add("R1", "R", value=2.0).add("L1", "I", value=0.5).add("C1", "C", value=0.1)
    for a, b in [("V", "J"), ("J", "R1"), ("J", "L1"), ("J", "C1")]:
        bg.connect(a, b)
    return bg


def make(**changes: object) -> BondGraph:
    given = {**rlc(), **changes}
    return BondGraph.from_arrays(
        given.pop("names"), given.pop("kinds"), given.pop("tails"), given.pop("heads"), name="rlc", **given
    )


def test_the_series_rlc_from_columns_is_the_one_built_by_hand() -> None:
    bg = make()
    assert bg.same_as(by_hand())
    assert [str(b) for b in bg.bonds] == [str(b) for b in by_hand().bonds]
    # dp/dt = u - R p/L - q/C, dq/dt = p/L
    np.testing.assert_allclose(sparse_linearize(bg, dense=True).A, [[-4.0, -10.0], [2.0, 0.0]])


def test_ends_by_name_positions_numpy_arrays_and_nan_for_no_value_give_one_graph() -> None:
    names = rlc()["names"]
    by_names = make(tails=[names[i] for i in rlc()["tails"]], heads=[names[i] for i in rlc()["heads"]])
    arrays = make(tails=np.array(rlc()["tails"]), heads=np.array(rlc()["heads"]),
                  values=np.array([np.nan, np.nan, 2.0, 0.5, 0.1]), kinds=np.array(rlc()["kinds"], dtype=object))
    mixed = make(tails=["V", 1, "J", 1], heads=[1, "R1", 3, "C1"])
    for bg in (by_names, arrays, mixed):
        assert bg.same_as(by_hand())
        assert all(type(e.value) in (float, type(None)) for e in bg.elements)


def test_the_defaults_of_add_are_kept() -> None:
    """A source with neither value nor input is driven by its name; 0 and 1 may be integers; MSe keeps a modulus."""
    bg = BondGraph.from_arrays(["F", "J", "M", "C1"], ["Sf", 0, "MSe", "C"], ["F", "J", "J"], ["J", "M", "C1"],
                               values=[None, None, "2*t", 1.0], inputs=None)
    hand = BondGraph().add("F", "Sf").add("J", "0").add("M", "MSe", value="2*t").add("C1", "C", value=1.0)
    for a, b in [("F", "J"), ("J", "M"), ("J", "C1")]:
        hand.connect(a, b)
    assert bg.same_as(hand)
    assert bg.element("F").input == "F"
    assert bg.element("M").modulus == hand.element("M").modulus


@fixed(max_examples=40)
@given(graph_specs(kinds=("C", "I", "R", "Se", "Sf", "MSe", "De", "Df")))
def test_random_graphs_from_columns_equal_the_ones_built_element_by_element(spec) -> None:
    bg = build(spec)
    made = BondGraph.from_arrays(name="random", **columns(bg))
    assert made.same_as(bg)
    assert [e.spec.name for e in made.elements] == [e.spec.name for e in bg.elements]
    for graph in (made, bg):  # the positions given to from_arrays, and the ones found from the names
        tails, heads = graph.end_positions()
        assert [graph.elements[t].name for t in tails] == [b.tail for b in graph.bonds]
        assert [graph.elements[h].name for h in heads] == [b.head for b in graph.bonds]


def test_the_generated_chain_equals_the_one_built_by_add_and_gets_the_same_causality() -> None:
    fast, slow = chain_arrays(301), chain(301)
    assert fast.same_as(slow)
    assert dict(assign_causality(fast).effort_setter) == dict(assign_causality(slow).effort_setter)


@pytest.mark.parametrize(
    ("changes", "words"),
    [
        ({"names": ["V", "J", "R1", "L1", "L1"]}, "'L1' more than once"),
        ({"names": ["V", "J", "R 1", "L1", "C1"]}, "element 2 name 'R 1': expected a letter"),
        ({"names": ["V", "J", "t", "L1", "C1"]}, "element 2 name 't': reserved"),
        ({"kinds": ["Se", "1", "Q", "I", "C"]}, "element 2 ('R1'): unknown kind 'Q'"),
        ({"values": [None, None, float("inf"), 0.5, 0.1]}, "element 2 ('R1') value: expected a finite number"),
        ({"values": [None, None, True, 0.5, 0.1]}, "element 2 ('R1') value: expected a number or a name, found a bool"),
        ({"values": [None, 1.0, 2.0, 0.5, 0.1]}, "element 1 ('J'): a 1 takes no 'value'"),
        ({"inputs": [None, None, "u", None, None]}, "element 2 ('R1'): a R takes no 'input'"),
        ({"inputs": ["2u", None, None, None, None]}, "element 0 ('V') input name '2u'"),
        ({"tails": [0, 1, 1, 9]}, "bond 4 (9 -> 4): unknown element 9; expected a name or a position below 5"),
        ({"heads": [1, 2, 3, "X"]}, "bond 4 (1 -> 'X'): unknown element 'X'"),
        ({"heads": [1, 2, 3, 1]}, "bond 4 ('J' -> 'J'): a bond must join two different elements"),
        ({"tails": [0, 1, 1, 2], "heads": [1, 2, 3, 1]}, "bond 4 ('R1' -> 'J'): 'R1' and 'J' are already bonded"),
        ({"values": [None, None, 2.0]}, "values: expected 5 entries (one per name), found 3"),
        ({"heads": [1, 2, 3]}, "bonds: expected as many tails as heads, found 4 and 3"),
        ({"names": "VJRLC"}, "names: expected a sequence"),
    ],
)
def test_bad_columns_are_refused_naming_the_position_and_the_element(changes: dict, words: str) -> None:
    with pytest.raises(ModelError) as caught:
        make(**changes)
    assert words in str(caught.value)


def test_every_problem_is_listed_at_once_up_to_twenty() -> None:
    count = 30
    with pytest.raises(ModelError) as caught:
        BondGraph.from_arrays([f"x{k}" for k in range(count)], ["Q"] * count, [], [])
    text = str(caught.value)
    assert "element 0 ('x0'): unknown kind 'Q'" in text and "element 19 ('x19')" in text
    assert "element 20 ('x20')" not in text and "... and 10 more" in text


def test_a_structural_problem_is_found_by_validate_as_for_any_graph() -> None:
    bg = make(tails=[0, 1, 1], heads=[1, 2, 3], names=["V", "J", "R1", "L1", "C1"])
    with pytest.raises(ModelError, match="element 'C1' \\(C\\): a 1-port needs exactly 1 bond, found 0"):
        bg.validate()


@pytest.mark.parametrize(
    ("tails", "heads", "words"),
    [
        ([0, 1, 1, 2], [1, 2, 3, 4], "element 'R1' (R): a 1-port needs exactly 1 bond, found 2"),
        ([0, 1, 1, 1, 5], [1, 2, 3, 4, 1], "element 'T' (TF): a two-port needs exactly one bond in and one bond out"),
        ([0, 2, 3, 4], [2, 3, 4, 1], "element 'K' (1): a junction needs at least 2 bonds, found 1"),
    ],
)
def test_every_element_with_the_wrong_bonds_for_its_kind_is_named_by_validate(tails, heads, words) -> None:
    names, kinds = ["V", "K", "R1", "L1", "C1", "T"], ["Se", "1", "R", "I", "C", "TF"]
    values = [None, None, 2.0, 0.5, 0.1, 3.0]
    bg = BondGraph.from_arrays(names, kinds, tails, heads, values=values)
    with pytest.raises(ModelError) as caught:
        bg.validate()
    assert words in str(caught.value)


def test_the_graph_and_its_bonds_are_made_only_when_read_and_are_the_ones_add_and_connect_make() -> None:
    fast, slow = chain_arrays(9), chain(9)
    frozen = fast.snapshot()
    system = sparse_linearize(fast, causality=assign_causality(fast))
    assert system.A.shape == (9, 9)
    assert isinstance(fast._state, Columns) and isinstance(frozen._state, Columns)  # the numeric path reads them
    assert "bonds" not in fast._read and "bonds" not in frozen._read  # nor makes the bond records
    assert repr(fast) == repr(slow) and "bonds" not in fast._read
    assert fast.bonds == slow.bonds and frozen.bonds == slow.bonds
    for made in (fast.graph, frozen.graph):
        assert list(made.nodes(data=True)) == list(slow.graph.nodes(data=True))
        assert list(made.edges(data=True)) == list(slow.graph.edges(data=True))
        assert list(made.pred["s3"]) == list(slow.graph.pred["s3"])
    fast.add("Rx", "R", value=1.0)
    fast.connect("s9", "Rx")
    assert len(fast.bonds_of("s9")) == len(slow.bonds_of("s9")) + 1
    assert len(frozen.bonds_of("s9")) == len(slow.bonds_of("s9"))


def test_a_changed_copy_of_a_graph_from_columns_has_the_changed_element_everywhere() -> None:
    changed = make().with_element("R1", value=4.0)  # nothing read from the graph before
    assert [e.value for e in changed.elements] == [None, None, 4.0, 0.5, 0.1]
    assert changed.element("R1").value == 4.0
    # dp/dt = u - (R/L) p - q/C, dq/dt = p/L with R = 4, L = 0.5, C = 0.1
    np.testing.assert_allclose(sparse_linearize(changed, dense=True).A, [[-8.0, -10.0], [2.0, 0.0]])
    grown = make().copy()
    grown.add("R2", "R", value=1.0)
    grown.connect("J", "R2")
    assert len(grown.elements) == 6 and grown.end_positions()[1].tolist() == [1, 2, 3, 4, 5]


def test_end_positions_follow_the_changes_and_are_read_only() -> None:
    bg = make()
    tails, heads = bg.end_positions()
    assert (tails.tolist(), heads.tolist()) == ([0, 1, 1, 1], [1, 2, 3, 4])
    with pytest.raises(ValueError):
        tails[0] = 3
    frozen = bg.snapshot()
    bg.add("R2", "R", value=1.0)
    bg.connect("J", "R2")
    assert bg.end_positions()[1].tolist() == [1, 2, 3, 4, 5]
    assert frozen.end_positions()[1].tolist() == [1, 2, 3, 4]


def test_the_collector_is_restored_after_a_bulk_stage_even_when_it_fails() -> None:
    assert gc.isenabled()
    with pytest.raises(ModelError):
        make(kinds=["Se", "1", "Q", "I", "C"])
    assert gc.isenabled()
    gc.disable()
    try:
        with paused_collector():
            pass
        assert not gc.isenabled()  # it was off before: it stays off
    finally:
        gc.enable()


def test_a_graph_from_columns_survives_pickling_and_copying() -> None:
    import copy
    import pickle

    bg = chain_arrays(9)
    for clone in (pickle.loads(pickle.dumps(bg)), copy.deepcopy(bg), bg.copy()):
        assert clone.same_as(chain(9))
    assert hash(bg.snapshot()) == hash(chain(9).snapshot())
    assert bg.with_element("R1", value=0.7).element("R1") == chain(9).with_element("R1", value=0.7).element("R1")
