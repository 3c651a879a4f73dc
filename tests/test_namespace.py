"""One namespace at load time: a name defined as two different things is refused with both lines.

Element names, shared parameters, local parameters, inputs, auxiliary states
and outputs that are plain names are checked together when a model file is
read; the message names both definitions and their lines. Mistyped or
ambiguous fields are refused with their line too. The derivation keeps its
own checks for models built in Python.
"""

from __future__ import annotations

import re

import pytest

from bondgraph import BondGraph, ModelError, ModelFileError, derive_equations, loads
from bondgraph.io.namespace import Definition, clashes

WHERE = "ns.yaml"

# line 1..8; additions start at line 9
BASE = """\
name: ns
elements:
  - {name: V, type: Se, input: u}
  - {name: J, type: "1"}
  - {name: C, type: C, value: 0.1}
  - {name: L, type: I, value: 0.5}
  - {name: R, type: R, law: "k*f", params: {k: 2.0}}
bonds: [[V, J], [J, C], [J, L], [J, R]]
"""


def refused(text: str) -> ModelFileError:
    with pytest.raises(ModelFileError) as caught:
        loads(text, path=WHERE)
    return caught.value


def only_problem(error: ModelFileError) -> str:
    assert len(error.problems) == 1, error.problems
    return error.problems[0]


def test_the_base_model_loads_and_derives() -> None:
    eqs = derive_equations(loads(BASE, path=WHERE))
    assert eqs.inputs == ("u",)


CLASHES = [
    # (what the file does, the changed text, the line reported, words in the message)
    (
        "a local parameter named like an input",
        BASE.replace("params: {k: 2.0}", "params: {k: 2.0, u: 1.0}"),
        7,
        "local parameter 'u' of element 'R' clashes with input 'u' of element 'V' (line 3)",
    ),
    (
        "a shared parameter named like an input",
        BASE + "parameters: {u: 3.0}\n",
        9,
        "parameter 'u' clashes with input 'u' of element 'V' (line 3)",
    ),
    (
        "a shared parameter named like an element with a number",
        BASE + "parameters: {C: 3.0}\n",
        9,
        "parameter 'C' clashes with element 'C' (line 5)",
    ),
    (
        "a shared parameter named like a junction",
        BASE + "parameters: {J: 3.0}\n",
        9,
        "parameter 'J' clashes with element 'J' (line 4)",
    ),
    (
        "a local parameter named like an element",
        BASE.replace("params: {k: 2.0}", "params: {k: 2.0, C: 1.0}"),
        7,
        "local parameter 'C' of element 'R' clashes with element 'C' (line 5)",
    ),
    (
        "a local parameter named like its own element",
        BASE.replace("params: {k: 2.0}", "params: {k: 2.0, R: 1.0}"),
        7,
        "local parameter 'R' of element 'R' clashes with element 'R' (line 7)",
    ),
    (
        "an input named like another element",
        BASE.replace("input: u", "input: L"),
        6,
        "element 'L' clashes with input 'L' of element 'V' (line 3)",
    ),
    (
        "a source driven by its own name, and a parameter of that name",
        BASE.replace("input: u", "").replace("{name: V, type: Se, }", "{name: V, type: Se}")
        + "parameters: {V: 1.0}\n",
        9,
        "parameter 'V' clashes with input 'V' of element 'V' (line 3)",
    ),
    (
        "an auxiliary state named like a parameter",
        BASE + "parameters: {m: 1.0}\naux_states:\n  - {name: m, rate: {bond: [J, L]}}\n",
        11,
        "auxiliary state 'm' clashes with parameter 'm' (line 9)",
    ),
    (
        "an auxiliary state named like an input",
        BASE + "aux_states:\n  - {name: u, rate: {bond: [J, L]}}\n",
        10,
        "auxiliary state 'u' clashes with input 'u' of element 'V' (line 3)",
    ),
    (
        "an auxiliary state named like an element",
        BASE + "aux_states:\n  - {name: J, rate: {bond: [J, L]}}\n",
        10,
        "auxiliary state 'J' clashes with element 'J' (line 4)",
    ),
    (
        "an auxiliary state named like a local parameter",
        BASE + "aux_states:\n  - {name: k, rate: {bond: [J, L]}}\n",
        10,
        "auxiliary state 'k' clashes with local parameter 'k' of element 'R' (line 7)",
    ),
    (
        "two auxiliary states of one name",
        BASE + "aux_states:\n  - {name: x, rate: {bond: [J, L]}}\n  - {name: x, rate: {bond: [J, C]}}\n",
        11,
        "auxiliary state 'x' is defined twice (lines 10 and 11)",
    ),
    (
        "an output that would shadow an input",
        BASE + "outputs:\n  - C.e\n  - u\n",
        11,
        "output 'u' clashes with input 'u' of element 'V' (line 3): the output would shadow the input",
    ),
    (
        "an output that would shadow a parameter",
        BASE + "parameters: {m: 1.0}\noutputs: [m]\n",
        10,
        "output 'm' clashes with parameter 'm' (line 9): the output would shadow the parameter",
    ),
    (
        "an output that is an element's name",
        BASE + "outputs: [L]\n",
        9,
        "output 'L' clashes with element 'L' (line 6): an output names a variable of an element, L.e or L.f",
    ),
    (
        "an output listed twice",
        BASE + "outputs:\n  - C.e\n  - L.f\n  - C.e\n",
        12,
        "output 'C.e' is listed twice (lines 10 and 12)",
    ),
]


@pytest.mark.parametrize(("text", "line", "message"), [c[1:] for c in CLASHES], ids=[c[0] for c in CLASHES])
def test_a_clash_names_both_definitions_and_their_lines(text: str, line: int, message: str) -> None:
    error = refused(text)
    problem = only_problem(error)
    assert problem.startswith(f"{WHERE} line {line}: "), problem
    assert message in problem, problem
    assert error.line == line and error.path == WHERE


def test_the_message_of_the_issue() -> None:
    problem = only_problem(refused(BASE.replace("params: {k: 2.0}", "params: {k: 2.0, u: 1.0}")))
    assert problem == (
        f"{WHERE} line 7: local parameter 'u' of element 'R' clashes with input 'u' of element 'V' (line 3); "
        "rename one of them"
    )


def test_the_later_definition_is_reported_whatever_the_order_of_the_sections() -> None:
    text = "parameters: {u: 3.0}\n" + BASE
    problem = only_problem(refused(text))
    assert problem.startswith(f"{WHERE} line 4: input 'u' of element 'V' clashes with parameter 'u' (line 1)")


@pytest.mark.parametrize(
    ("addition", "line", "named"),
    [
        ("parameters: {exp: 1.0}\n", 9, "parameter 'exp' clashes with the function exp()"),
        ("parameters: {lambda: 1.0}\n", 9, "'lambda' is a Python keyword"),
        ("parameters: {f2: 1.0}\n", 9, "parameter 'f2' clashes with the flow of bond 2"),
        ("aux_states:\n  - {name: e1, rate: {bond: [J, L]}}\n", 10,
         "auxiliary state 'e1' clashes with the effort of bond 1"),
    ],
)
def test_names_an_expression_cannot_read_as_names_are_refused(addition: str, line: int, named: str) -> None:
    problem = only_problem(refused(BASE + addition))
    assert problem.startswith(f"{WHERE} line {line}: ") and named in problem, problem


def test_bond_variable_names_beyond_the_bonds_are_names() -> None:
    bg = loads(BASE + "parameters: {f9: 1.0}\n", path=WHERE)
    assert bg.parameters["f9"] == 1.0


@pytest.mark.parametrize(
    "text",
    [
        # one input driving two sources
        BASE.replace("{name: L, type: I, value: 0.5}", "{name: W, type: Se, input: u}").replace("[J, L]", "[W, J]"),
        # a source named after its own input, given or by default
        BASE.replace("{name: V, type: Se, input: u}", "{name: V, type: Se, input: V}"),
        BASE.replace("{name: V, type: Se, input: u}", "{name: V, type: Se}"),
        # an element whose parameter is the shared parameter of its name
        BASE.replace("value: 0.1", "value: C") + "parameters: {C: 0.1}\n",
        # the same numeric local parameter, with the same value, in two elements
        BASE.replace("{name: C, type: C, value: 0.1}", '{name: C, type: C, law: "q/k", params: {k: 2.0}}'),
        # an expression local parameter beside a numeric one of the same name
        BASE.replace("{name: C, type: C, value: 0.1}", '{name: C, type: C, law: "q/k", params: {k: "0.1*2"}}'),
        # an output that is an auxiliary state, and outputs that use an input and a parameter
        BASE + "parameters: {m: 2.0}\naux_states:\n  - {name: x, rate: {bond: [J, L]}}\n"
        "outputs: [x, 'u - C.e', 'm*L.f']\n",
    ],
    ids=["shared input", "source named after its input", "default input", "element value is its parameter",
         "same local parameter", "expression local parameter", "output is an auxiliary state"],
)
def test_one_name_defined_as_one_thing_is_fine(text: str) -> None:
    derive_equations(loads(text, path=WHERE))


def test_a_clashing_auxiliary_state_is_one_problem_not_two() -> None:
    error = refused(BASE + "aux_states:\n  - {name: C, rate: {bond: [J, L]}}\n")
    assert "already used" not in only_problem(error)


def test_every_clash_of_a_file_is_reported_together() -> None:
    text = BASE.replace("params: {k: 2.0}", "params: {k: 2.0, u: 1.0}") + (
        "parameters: {J: 1.0}\naux_states:\n  - {name: k, rate: {bond: [J, L]}}\noutputs: [u]\n"
    )
    error = refused(text)
    lines = [int(re.match(rf"{WHERE} line (\d+): ", p).group(1)) for p in error.problems]  # type: ignore[union-attr]
    assert lines == [7, 9, 11, 12], error.problems


def test_models_built_in_python_are_still_refused_by_the_derivation() -> None:
    bg = BondGraph("py").add("V", "Se", input="u").add("J", "1").add("C", "C", value=0.1)
    bg.add("R", "R", law="k*f", params={"k": 2.0, "u": 1.0})
    for tail, head in (("V", "J"), ("J", "C"), ("J", "R")):
        bg.connect(tail, head)
    with pytest.raises(ModelError, match="local parameter 'u' has the name of an input"):
        derive_equations(bg)


@pytest.mark.parametrize(
    ("change", "words"),
    [
        (lambda bg: bg.add("u", "R", value=1.0), "its name is its parameter's symbol, but 'u' is also an input"),
        (lambda bg: bg.set_parameter("u", 2.0), "parameter 'u' has the same name as an input"),
        (lambda bg: bg.set_parameter("C", 2.0), "parameter 'C' has the same name as element 'C'"),
        (lambda bg: bg.add("R2", "R", law="C*f", params={"C": 3.0}), "local parameter 'C' has the name of element 'C'"),
    ],
)
def test_names_that_clash_in_a_model_built_in_python_are_refused(change, words: str) -> None:
    bg = BondGraph("py").add("V", "Se", input="u").add("J", "1").add("C", "C", value=0.1)
    bg.add("R", "R", law="k*f", params={"k": 2.0})
    change(bg)
    for tail, head in (("V", "J"), ("J", "C"), ("J", "R")):
        bg.connect(tail, head)
    for extra in ("u", "R2"):
        if extra in bg:
            bg.connect("J", extra)
    with pytest.raises(ModelError, match=re.escape(words)):
        derive_equations(bg)


def test_clashes_is_a_function_of_the_definitions() -> None:
    found = clashes(
        [Definition("auxiliary state", "x", 4), Definition("parameter", "x", 2), Definition("output", "x", 9)],
        bonds=0,
    )
    assert [(line, name) for line, name, _ in found] == [(4, "x"), (9, "x")]
    assert found[0][2] == "auxiliary state 'x' clashes with parameter 'x' (line 2); rename one of them"
    assert found[1][2].startswith("output 'x' clashes with parameter 'x' (line 2): the output would shadow")
    with pytest.raises(ValueError, match="Definition kind"):
        Definition("state", "x", 1)


# -- mistyped or ambiguous fields ---------------------------------------------------------------

MISTYPED = [
    # (what, the changed text, the line, words in the message)
    ("a domain given as a list", BASE.replace("value: 0.5}", "value: 0.5, domain: [electrical]}"), 6,
     "element 'L': domain: expected text, found ['electrical']"),
    ("a domain given as a mapping", BASE.replace("value: 0.5}", "value: 0.5, domain: {a: 1}}"), 6,
     "element 'L': domain: expected text"),
    ("element notes given as a list", BASE.replace("value: 0.5}", "value: 0.5, notes: [a, b]}"), 6,
     "element 'L': notes: expected text"),
    ("an unknown key of an auxiliary state", BASE + "aux_states:\n  - {name: x, rate: {bond: [J, L]}, gain: 2}\n",
     10, "auxiliary state 'x': unknown key 'gain'"),
    ("an unknown key of a rate", BASE + "aux_states:\n  - {name: x, rate: {bond: [J, L], scale: 2}}\n",
     10, "auxiliary state 'x' rate: unknown key 'scale'; expected one of bond, var"),
    ("a convention version given as a float", "convention_version: 1.0\n" + BASE, 1,
     "convention_version: expected 1, found 1.0"),
    ("an output that is not an expression", BASE + "outputs: ['C.e +']\n", 9, "output 'C.e +'"),
    ("an output of an element the model lacks", BASE + "outputs: ['Z.e - C.e']\n", 9,
     "'Z.e' names element 'Z', which the model does not have"),
    ("a source given both a value and an input", BASE.replace("input: u}", "input: u, value: 1.0}"), 3,
     "element 'V': give either value (1.0) or input ('u'), not both: a Se is driven by one of them"),
    ("a source given both a modulus and an input", BASE.replace("input: u}", "input: u, modulus: 2}"), 3,
     "element 'V': give either modulus (2) or input ('u'), not both"),
    # already refused before, kept so
    ("a boolean kind", BASE.replace('type: "1"', "type: true"), 4, "unknown kind True"),
    ("both value and modulus", BASE.replace("value: 0.5}", "value: 0.5, modulus: 2}"), 6, "modulus"),
    ("an input on an element that is not a source", BASE.replace("value: 0.5}", "value: 0.5, input: w}"), 6,
     "a I takes no 'input'"),
    ("a number given as a boolean", BASE.replace("value: 0.5", "value: true"), 6, "found a boolean True"),
    ("a local parameter given as a boolean", BASE.replace("k: 2.0", "k: yes"), 7, "found a boolean True"),
    ("params given as a list", BASE.replace("params: {k: 2.0}", "params: [k, 2.0]"), 7,
     "params: expected a mapping"),
    ("parameters given as a list", BASE + "parameters: [k, 2.0]\n", 9, "parameters: expected a dict"),
    ("a rate given as a list", BASE + "aux_states:\n  - {name: x, rate: [J, L]}\n", 10, "aux_states item 1"),
]


@pytest.mark.parametrize(("text", "line", "words"), [c[1:] for c in MISTYPED], ids=[c[0] for c in MISTYPED])
def test_mistyped_fields_are_refused_with_their_line(text: str, line: int, words: str) -> None:
    error = refused(text)
    assert any(p.startswith(f"{WHERE} line {line}: ") and words in p for p in error.problems), error.problems
