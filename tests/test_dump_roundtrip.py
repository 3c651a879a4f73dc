"""Writing a model and reading it back gives the same model; what the file refuses, the builder refuses.

``tests/test_element_checks.py`` compares :meth:`BondGraph.add` with the
model-file loader element by element, and :meth:`BondGraph.with_element`
with ``add``. These properties close the circle on whole models:

* every graph ``add`` and ``connect`` build survives ``loads(dumps(bg))``
  unchanged: the same elements with the same fields, the same bonds (number,
  tail and head), parameters and outputs, and the text is a fixed point;
* every element the file loader refuses, ``add`` refuses and
  ``with_element`` refuses too.
"""

from __future__ import annotations

from typing import Any

import pytest
from hypothesis import given

import bondgraph as bgt
from bondgraph import BondGraph, ModelError, ModelFileError
from bondgraph.element_checks import CHANGEABLE
from bondgraph.elements import kind_of
from tests.strategies import bond_graphs, fixed
from tests.test_element_checks import built, elements, file_text, names_are_apart, read_as_yaml


def content(bg: BondGraph) -> tuple[object, ...]:
    """What a model file holds of ``bg``: its elements, bonds, parameters, outputs, ports and name."""
    return (
        bg.name,
        tuple(bg.elements),
        tuple((bond.number, bond.tail, bond.head) for bond in bg.bonds),
        dict(bg.parameters),
        tuple(bg.outputs),
        tuple(bg.ports),
        tuple(bg.aux_states),
    )


def assert_round_trip(bg: BondGraph) -> None:
    text = bgt.dumps(bg)
    again = bgt.loads(text)
    assert content(again) == content(bg), text
    assert bgt.dumps(again) == text


# -- every graph the builder makes ----------------------------------------------------------------------


@fixed(40)
@given(bg=bond_graphs(max_junctions=3))
def test_every_random_graph_survives_dumps_and_loads(bg: BondGraph) -> None:
    assert_round_trip(bg)


@fixed(100)
@given(fields=elements())
def test_every_element_add_accepts_survives_dumps_and_loads_with_its_bonds(fields: dict[str, Any]) -> None:
    if not names_are_apart(fields):
        return
    bg, _ = built(fields)
    if bg is None:
        return
    assert_round_trip(bg)


def test_a_model_with_parameters_outputs_ports_and_local_constants_survives(tmp_path) -> None:
    bg = BondGraph("part", parameters={"k": 2.0, "c": "2*k"})
    bg.add("J", "0").add("K", "C", law="a*q + b*q**3", params={"a": "k", "b": 0.5}).add("R", "R", value="c")
    bg.connect("J", "K")
    bg.connect("J", "R")
    bg.expose("end", "J", domain="translational", power="in")
    bg.set_outputs(["K.e", "J.e", "K.q**2"])
    assert_round_trip(bg)
    file = tmp_path / "part.yaml"
    bgt.dump(bg, file)  # the file holds the same text
    assert content(bgt.load(file)) == content(bg)


def test_a_composed_bundled_model_survives_with_its_components() -> None:
    bg = bgt.load_model("tilt_mechanism_components")
    again = bgt.loads(bgt.dumps(bg))
    assert content(again) == content(bg)
    assert [use.name for use in again.components] == [use.name for use in bg.components]


# -- what the file refuses, the builder refuses -----------------------------------------------------------


@fixed(80)
@given(fields=elements())
def test_every_element_the_file_refuses_add_and_with_element_refuse(fields: dict[str, Any]) -> None:
    if not names_are_apart(fields):
        return
    text = file_text(fields)
    if read_as_yaml(text) is not None:  # the YAML reader refuses the text before any element is read
        return
    try:
        bgt.loads(text)
    except ModelFileError:
        pass
    else:
        return  # the file takes it
    bg, refused = built(fields)
    assert bg is None and refused, text
    kind = kind_of(fields["type"])
    if kind is None or bgt.checks.name_problem(fields["name"], "element"):
        return  # with_element keeps an element's name and kind: only its fields can be wrong
    try:
        existing = BondGraph("m").add(fields["name"], kind.name)
    except ModelError:
        return  # no element of that name and kind, even without fields
    changes = {key: value for key, value in fields.items() if key in CHANGEABLE}
    with pytest.raises(ModelError):
        existing.with_element(fields["name"], **changes)


def test_the_properties_see_a_lost_field() -> None:
    bg = BondGraph("r").add("J", "0").add("R", "R", value=2.0).add("C", "C", value=1.0)
    bg.connect("J", "R")
    bg.connect("J", "C")
    lost = bgt.loads(bgt.dumps(bg).replace(", value: 2.0", ", value: 3.0"))
    assert content(lost) != content(bg)
    swapped = bgt.loads(bgt.dumps(bg).replace("[J, R]", "[R, J]"))
    assert content(swapped) != content(bg)
