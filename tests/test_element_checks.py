"""One element check: the Python builder and the model file accept and refuse the same elements, in the same words.

:meth:`BondGraph.add`, :meth:`BondGraph.with_element`,
:meth:`BondGraph.from_arrays` and the model-file loader all check an element
with :func:`bondgraph.element_checks.check_element`. The property tests draw
elements of every kind with fields right and wrong, write each as a model
file by hand (not by :func:`bondgraph.dump`), and compare.
"""

from __future__ import annotations

import json
import math
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st

import bondgraph as bgt
from bondgraph import BondGraph, ModelError, ModelFileError
from bondgraph.element_checks import CHANGEABLE, check_element
from bondgraph.elements import KINDS
from bondgraph.io.yamlsafe import Lines, parse_document
from tests.strategies import fixed

WHERE = "element.yaml"


def tf_model() -> BondGraph:
    bg = BondGraph("tf").add("V", "Se", input="u").add("A", "1").add("T", "TF", value=2.0).add("B", "1")
    bg.add("R", "R", value=1.0)
    for tail, head in [("V", "A"), ("A", "T"), ("T", "B"), ("B", "R")]:
        bg.connect(tail, head)
    return bg


def file_problems(text: str) -> list[str]:
    """The problems the loader reports for ``text``, without their file and line."""
    with pytest.raises(ModelFileError) as caught:
        bgt.loads(text, path=WHERE)
    return [problem.split(": ", 1)[1] for problem in caught.value.problems]


# -- the three disagreements there were --------------------------------------------------------------


def test_a_transformer_changed_to_have_a_law_is_refused_as_the_file_refuses_it() -> None:
    with pytest.raises(ModelError) as caught:
        tf_model().with_element("T", law="q*2")
    words = "element 'T': a TF takes no 'law'; 'law' is for C, I, R"
    assert str(caught.value) == words
    text = bgt.dumps(tf_model()).replace("type: \"TF\", value: 2.0", "type: \"TF\", value: 2.0, law: \"q*2\"")
    assert file_problems(text) == [words]


def test_a_value_and_a_law_together_are_refused_and_the_law_no_longer_wins() -> None:
    bg = BondGraph("r").add("R", "R", value=1.0)
    with pytest.raises(ModelError) as caught:
        bg.with_element("R", value=2.0, law="f**3")
    words = "element 'R': give either a value or a law, not both"
    assert str(caught.value) == words
    assert file_problems("elements: [{name: R, type: R, value: 2.0, law: 'f**3'}]\nbonds: []\n") == [words]
    changed = bg.with_element("R", value=None, law="f**3").element("R")  # to replace the value, give it as None
    assert (changed.value, changed.law) == (None, "f**3")


def test_a_source_given_a_value_and_an_input_is_refused_as_the_file_refuses_it() -> None:
    with pytest.raises(ModelError) as caught:
        BondGraph("m").add("V", "Se", value=2.0, input="u")
    words = "element 'V': give either value (2.0) or input ('u'), not both: a Se is driven by one of them"
    assert str(caught.value) == words
    assert file_problems("elements: [{name: V, type: Se, value: 2.0, input: u}]\nbonds: []\n") == [words]
    with pytest.raises(ModelError, match="give either value"):  # a source driven by its own name, given a value
        BondGraph("m").add("V", "Se").with_element("V", value=2.0)
    assert BondGraph("m").add("V", "Se").with_element("V", value=2.0, input=None).element("V").value == 2.0


def test_the_bulk_builder_refuses_the_same_source() -> None:
    with pytest.raises(ModelError, match=r"element 0 \('V'\): give either value \(2.0\) or input \('u'\), not both"):
        BondGraph.from_arrays(["V", "J", "R"], ["Se", "1", "R"], [0, 1], [1, 2], values=[2.0, None, 1.0],
                              inputs=["u", None, None])


def test_a_wrong_type_in_a_field_is_a_type_error_and_a_model_error() -> None:
    for call in (lambda: BondGraph("m").add("R", "R", value=[1.0]), lambda: BondGraph("m").add("R", "R", params=[1]),
                 lambda: BondGraph("m").add(5, "R"), lambda: BondGraph("m").add("R", "R", domain=3)):
        with pytest.raises(ModelError) as caught:
            call()
        assert isinstance(caught.value, TypeError), caught.value
    with pytest.raises(ModelError) as caught:
        BondGraph("m").add("R", "R", value=math.inf)
    assert not isinstance(caught.value, TypeError)


def test_an_expression_is_parsed_when_the_element_is_added_as_when_it_is_read() -> None:
    with pytest.raises(ModelError) as caught:
        BondGraph("m").add("R", "R", law="f**(")
    assert str(caught.value).startswith("element 'R' law: ")
    assert file_problems("elements: [{name: R, type: R, law: 'f**('}]\nbonds: []\n") == [str(caught.value)]


def test_names_an_expression_cannot_read_are_refused_in_python_as_in_a_file() -> None:
    for call, words in [
        (lambda: BondGraph("m").add("V", "Se", input="exp"), "clashes with the function exp()"),
        (lambda: BondGraph("m").add("R", "R", law="k*f", params={"lambda": 1.0}), "'lambda' is a Python keyword"),
        (lambda: BondGraph("m").set_parameter("sin", 1.0), "clashes with the function sin()"),
        (lambda: BondGraph("m").add("R" * 101, "R"), "expected at most 100 characters, found 101"),
    ]:
        with pytest.raises(ModelError, match=words):
            call()


def test_check_element_gives_the_element_add_makes() -> None:
    made = check_element("MTF", {"name": "M", "value": "x"})
    assert (made.value, made.modulus) == (None, "x")  # a modulated transformer keeps its value as its modulus
    assert made == BondGraph("m").add("M", "MTF", value="x").element("M")


# -- the property: the builder and the file agree -------------------------------------------------------

NAMES = st.one_of(st.sampled_from(["el", "q1", "motor_a"]), st.sampled_from(["if", "t", "9z", "", "a b", "x" * 101]))
PARAMETER_NAMES = st.one_of(st.sampled_from(["k", "gain", "r_2"]), st.sampled_from(["lambda", "exp", "pi", "2k", ""]))
EXPRESSIONS = st.one_of(
    st.sampled_from(["k*f", "q/k", "e + 1", "2", "sin(t)", "k**2*q"]),
    st.sampled_from(["f**(", "import", "", " ", "1e999"]),
)
NUMBERS = st.one_of(
    st.sampled_from([0.5, 2.0, -1.5, 3]),
    st.sampled_from([10**400, -(10**400), True, False]),
    st.floats(allow_nan=True, allow_infinity=True, width=32),
)
VALUES = st.one_of(st.none(), NUMBERS, EXPRESSIONS, st.lists(NUMBERS, max_size=2))
LAWS = st.one_of(st.none(), EXPRESSIONS, NUMBERS)
PARAMS = st.one_of(
    st.none(), st.dictionaries(PARAMETER_NAMES, st.one_of(NUMBERS, EXPRESSIONS), max_size=2),
    st.lists(st.integers(), max_size=1),
)


@st.composite
def elements(draw: st.DrawFn) -> dict[str, Any]:
    """An element's fields as a model file and add() take them, right or wrong, with its kind.

    Each field is given one time in three, so that many elements drawn are ones the kind takes.
    """
    fields: dict[str, Any] = {"name": draw(NAMES), "type": draw(st.sampled_from([*KINDS, "Q", 0, 1]))}
    for key, values in (("value", VALUES), ("input", st.one_of(st.none(), PARAMETER_NAMES)), ("law", LAWS),
                        ("conductance_law", LAWS), ("modulus", VALUES), ("params", PARAMS),
                        ("monotone", st.sampled_from([False, True, "maybe"])),
                        ("domain", st.sampled_from([None, "electrical", "acoustic", 7]))):
        if draw(st.integers(0, 2)) == 0:
            fields[key] = draw(values)
    return fields


def yaml_of(value: object) -> str:
    """``value`` as YAML flow text, every string quoted (so that ``1e5`` stays text)."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return ".nan" if math.isnan(value) else (".inf" if value > 0 else "-.inf") if math.isinf(value) else repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(yaml_of(v) for v in value) + "]"
    assert isinstance(value, dict)
    return "{" + ", ".join(f"{yaml_of(k)}: {yaml_of(v)}" for k, v in value.items()) + "}"


def surroundings(name: object, kind: object) -> tuple[list[tuple[str, str]], list[tuple[object, object]]]:
    """Elements (name, kind; a resistor's value 1) and bonds that give the element the bonds its kind needs.

    Their names are ones no element drawn takes.
    """
    spec = bgt.elements.kind_of(kind)
    ports = spec.ports if spec is not None else 1
    if ports == 1:
        return [("ZJ", "0"), ("ZR", "R")], [("ZJ", "ZR"), ("ZJ", name)]
    if ports == 2:
        return [("ZA", "1"), ("ZB", "1"), ("ZRA", "R"), ("ZRB", "R")], [("ZA", "ZRA"), ("ZA", name), (name, "ZB"),
                                                                        ("ZB", "ZRB")]
    return [("ZR1", "R"), ("ZR2", "R")], [(name, "ZR1"), (name, "ZR2")]


def built(fields: dict[str, Any]) -> tuple[BondGraph | None, list[str]]:
    """The graph add() and connect() make of the element in its surroundings, or add()'s problems."""
    name, kind = fields["name"], fields["type"]
    others, bonds = surroundings(name, kind)
    bg = BondGraph("element")
    for other, other_kind in others:
        bg.add(other, other_kind, value=1.0 if other_kind == "R" else None)
    try:
        bg.add(name, kind, **{key: value for key, value in fields.items() if key not in ("name", "type")})
    except ModelError as error:
        return None, list(error.problems)
    for tail, head in bonds:
        bg.connect(tail, head)  # type: ignore[arg-type]
    return bg, []


def file_text(fields: dict[str, Any]) -> str:
    others, bonds = surroundings(fields["name"], fields["type"])
    rows = [f"{{name: {n}, type: '{k}'" + (", value: 1.0}" if k == "R" else "}") for n, k in others]
    rows.append("{" + ", ".join(f"{key}: {yaml_of(value)}" for key, value in fields.items()) + "}")
    bond_text = ", ".join(f"[{yaml_of(a)}, {yaml_of(b)}]" for a, b in bonds)
    return "name: element\nelements:\n" + "".join(f"  - {row}\n" for row in rows) + f"bonds: [{bond_text}]\n"


def read_as_yaml(text: str) -> str | None:
    """Why the YAML reader refuses ``text`` before any element is read (None if it reads it)."""
    try:
        parse_document(text, WHERE, Lines())
    except ModelFileError as error:
        return error.message
    return None


def names_are_apart(fields: dict[str, Any]) -> bool:
    """The element's name, its input and its local parameters are different names.

    Whether one name may be defined as two things is the model's namespace
    (:mod:`bondgraph.io.namespace`, and the derivation's checks), which
    applies to a model of many elements, not to one element.
    """
    params = fields.get("params")
    keys = list(params) if isinstance(params, dict) else []
    names = [fields["name"], fields.get("input"), *keys]
    return len({repr(n) for n in names if n is not None}) == len([n for n in names if n is not None])


@pytest.mark.slow
@fixed(250)
@given(fields=elements())
def test_the_builder_and_the_file_accept_and_refuse_the_same_elements_in_the_same_words(
    fields: dict[str, Any],
) -> None:
    if not names_are_apart(fields):
        return
    bg, refused = built(fields)
    text = file_text(fields)
    if read_as_yaml(text) is not None:  # the reader refuses it first: a number no float holds
        assert bg is None, text
        return
    if bg is None:
        assert file_problems(text) == refused, text
        return
    loaded = bgt.loads(text, path=WHERE)
    name = fields["name"]
    assert loaded.element(name) == bg.element(name), text
    again = bgt.loads(bgt.dumps(bg), path=WHERE)  # every element add accepts survives the writer and the reader
    assert again.element(name) == bg.element(name)


@fixed(150)
@given(fields=elements())
def test_with_element_refuses_what_add_refuses_and_makes_what_add_makes(fields: dict[str, Any]) -> None:
    kind = bgt.elements.kind_of(fields["type"])
    if kind is None or bgt.checks.name_problem(fields["name"], "element") or not names_are_apart(fields):
        return  # with_element keeps an element's name and kind
    try:
        existing = BondGraph("m").add(fields["name"], kind.name)  # an element of the kind given no field
    except ModelError:
        return  # a source named so that the input named after it could not be read ('if')
    changes = {key: fields.get(key, False if key == "monotone" else None) for key in CHANGEABLE}
    try:
        made = BondGraph("m").add(fields["name"], kind.name, **changes).element(fields["name"])
    except ModelError as error:
        with pytest.raises(ModelError) as caught:
            existing.with_element(fields["name"], **changes)
        assert caught.value.problems == error.problems
        return
    assert existing.with_element(fields["name"], **changes).element(fields["name"]) == made
