"""A bond graph holds one storage state: its networkx graph, or the columns of ``from_arrays``.

Whichever way a model is held, every reading of it is the same; a model
from columns keeps them (copies and snapshots too) until something needs its
networkx graph; and the package writes a networkx graph only through the
networkx API.
"""

from __future__ import annotations

import re
from pathlib import Path

import networkx as nx
import numpy as np
import pytest
from hypothesis import given
from strategies import build, fixed, graph_specs

import bondgraph
from bondgraph import BondGraph
from bondgraph.bulk import Columns
from bondgraph.errors import ModelTypeError

PACKAGE = Path(bondgraph.__file__).resolve().parent


def from_columns(bg: BondGraph) -> BondGraph:
    """``bg`` (of elements with a kind, a value and an input only) given again as columns."""
    elements = bg.elements
    return BondGraph.from_arrays(
        [e.name for e in elements], [e.kind for e in elements],
        [b.tail for b in bg.bonds], [b.head for b in bg.bonds],
        values=[e.value for e in elements], inputs=[e.input for e in elements], name=bg.name,
    )


def by_hand() -> BondGraph:
    """A series RLC circuit with a transformer to a second loop, written element by element."""
    bg = BondGraph("two loops").add("V", "Se", input="u").add("J", "1").add("R1", "R", value=2.0)
    bg.add("L1", "I", value=0.5).add("T", "TF", value=3.0).add("K", "0").add("C2", "C", value=0.1)
    bg.add("R2", "R", value=4.0)
    for tail, head in [("V", "J"), ("J", "R1"), ("J", "L1"), ("J", "T"), ("T", "K"), ("K", "C2"), ("K", "R2")]:
        bg.connect(tail, head)
    return bg


def readings(bg: BondGraph) -> dict[str, object]:
    """Everything a user can read of a model's graph, as plain values."""
    graph = bg.graph
    tails, heads = bg.end_positions()
    names = [e.name for e in bg.elements]
    return {
        "elements": bg.elements,
        "iterated": tuple(bg),
        "bonds": [(b.number, b.tail, b.head) for b in bg.bonds],
        "positions": (tails.tolist(), heads.tolist()),
        "length": len(bg),
        "repr": repr(bg),
        "contains": [name in bg for name in [*names, "nothing"]],
        "element": [bg.element(name) for name in names],
        "bonds_of": {name: [b.number for b in bg.bonds_of(name)] for name in names},
        "bond": [bg.bond(b.tail, b.head).number for b in bg.bonds],
        "nodes": list(graph.nodes(data=True)),
        "edges": list(graph.edges(data=True)),
        "pred": {name: list(graph.pred[name]) for name in names},
        "graph attributes": dict(graph.graph),
        "problems": bg.problems_by_name(),
    }


def test_a_model_from_columns_and_the_same_model_built_by_hand_read_the_same() -> None:
    slow = by_hand()
    fast = from_columns(slow)
    assert isinstance(fast._state, Columns) and isinstance(slow._state, nx.DiGraph)
    assert readings(fast) == readings(slow)
    assert fast == slow and slow == fast
    assert hash(fast.snapshot()) == hash(slow.snapshot())


def test_the_readings_agree_before_and_after_the_columns_become_a_networkx_graph() -> None:
    fast = from_columns(by_hand())
    before = {key: fast.bonds if key == "bonds" else getattr(fast, key) for key in ("elements", "bonds")}
    positions = [column.tolist() for column in fast.end_positions()]
    fast.element("T")  # a lookup by name makes the networkx graph
    assert isinstance(fast._state, nx.DiGraph)
    assert fast.elements == before["elements"] and fast.bonds == before["bonds"]
    assert [column.tolist() for column in fast.end_positions()] == positions


def test_the_same_changes_to_both_give_the_same_model() -> None:
    slow, fast = by_hand(), from_columns(by_hand())
    for bg in (slow, fast):
        bg.add("R3", "R", value=1.0)
        bg.connect("K", "R3")
        bg.set_parameter("k", 2.0)
    assert readings(fast) == readings(slow)
    assert fast.with_element("R1", value=5.0) == slow.with_element("R1", value=5.0)


@fixed(max_examples=25)
@given(graph_specs())
def test_every_generated_model_reads_the_same_from_columns(spec) -> None:
    slow = build(spec)
    assert readings(from_columns(slow)) == readings(slow)


def test_a_model_holds_one_storage_state() -> None:
    stores = {"_networkx", "_bond_list", "_elements", "_bond_tuple", "_end_positions"}
    for bg in (by_hand(), from_columns(by_hand())):
        assert isinstance(bg._state, (nx.DiGraph, Columns))
        assert not stores & set(vars(bg)), "a second storage field beside the one state"


def test_copies_and_snapshots_of_a_model_from_columns_share_the_columns_until_they_change() -> None:
    fast = from_columns(by_hand())
    copied, frozen = fast.copy(), fast.snapshot()
    assert copied._state is fast._state and frozen._state is fast._state
    copied.add("R3", "R", value=1.0)
    copied.connect("K", "R3")
    assert isinstance(copied._state, nx.DiGraph) and fast._state is frozen._state
    assert len(fast) == len(frozen) == 8 and len(copied) == 9
    assert [b.number for b in fast.bonds_of("K")] == [5, 6, 7]
    assert [b.number for b in copied.bonds_of("K")] == [5, 6, 7, 8]


def test_a_store_of_columns_is_made_only_from_checked_columns_and_is_read_only() -> None:
    for call in (lambda: Columns(), lambda: Columns((), np.zeros(0), np.zeros(0))):
        with pytest.raises(ModelTypeError, match=r"made from checked columns by BondGraph\.from_arrays"):
            call()
    fast = from_columns(by_hand())
    store = fast._state
    assert isinstance(store, Columns)
    with pytest.raises(ValueError):
        store.tails[0] = 1
    np.testing.assert_array_equal(store.heads, [1, 2, 3, 4, 5, 6, 7])


def test_the_public_networkx_graph_carries_no_bookkeeping_and_changes_nothing() -> None:
    bg = by_hand()
    graph = bg.graph
    assert graph.graph == {} and nx.is_frozen(graph)
    with pytest.raises(nx.NetworkXError):
        graph.add_node("X")
    assert "X" not in bg


NETWORKX_INTERNALS = re.compile(r"\._(?:adj|node|succ|pred)\b|\bgraph\.__dict__|\._(?:adj|node)\s*=")


def test_nothing_in_the_package_writes_or_reads_networkx_internals() -> None:
    found = [
        f"{path.relative_to(PACKAGE)}:{number}: {text.strip()}"
        for path in sorted(PACKAGE.rglob("*.py"))
        for number, text in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
        if NETWORKX_INTERNALS.search(text)
    ]
    assert not found, "networkx internals used:\n" + "\n".join(found)


def test_the_internals_check_finds_what_it_looks_for() -> None:
    for text in ("graph._node = {}", "g._succ = g._adj = dict(x)", "self._graph._node.get(name)", "g._pred[v]"):
        assert NETWORKX_INTERNALS.search(text), text
    assert not NETWORKX_INTERNALS.search("self._nodes_seen = 1; graph.nodes.get(name)")
