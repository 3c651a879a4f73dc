"""The YAML model-file format: round trips, and a clear error for every bad input.

Every bad input must raise ModelFileError whose message names the file and
the line where the problem is, and the element or bond concerned.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import sympy

from bondgraph import BondGraph, ModelFileError, StateEquations, assign_causality, derive_equations, dumps, load, loads
from bondgraph.errors import CausalConflictError
from bondgraph.io import load_expected

MODELS = sorted((Path(__file__).resolve().parent.parent / "models").glob("*.yaml"))
# What each bundled model must give: "derives", or the documented error it must raise. A new
# file needs a line here; where its expected block names an error, the two must agree.
OUTCOMES: dict[str, str | type[Exception]] = {
    "dc_motor": "derives",
    "nonlinear_spring": "derives",
    "pendulum": "derives",
    "quarter_car": "derives",
    "rlc_series": "derives",
    "tilt_conventional": "derives",
    "tilt_mechanism": "derives",
    "tilt_mechanism_components": "derives",
    "tilt_mechanism_paper": "derives",
    "tilt_mechanism_position": "derives",
    "tilt_mechanism_rigid": "derives",
}
ERRORS_BY_NAME = {"causal_conflict": CausalConflictError}  # the values of ``expected: error:``
WITH_EXPECTED = ("dc_motor", "nonlinear_spring", "pendulum", "quarter_car", "rlc_series")
EXPECTED_KEYS = {"at", "error", "order", "states", "inputs", "A", "B", "eigenvalues", "transfer_functions", "causality"}
WHERE = "bad.yaml"

GOOD = """\
name: rc
elements:
  - {name: V, type: Se, input: u}
  - {name: J, type: "0"}
  - {name: C1, type: C, value: 1.0e-3}
  - {name: R1, type: R, value: 100}
bonds:
  - [V, J]
  - [J, C1]
  - [J, R1]
"""


def failure(text: str, where: str = WHERE) -> ModelFileError:
    with pytest.raises(ModelFileError) as caught:
        loads(text, path=where)
    return caught.value


def assert_names_line(error: ModelFileError, line: int, *words: str) -> None:
    """One problem, at ``line`` of the file, mentioning each of ``words``."""
    assert len(error.problems) == 1, error.problems
    assert error.path == WHERE
    assert error.line == line, (error.line, str(error))
    assert str(error).startswith(f"{WHERE} line {line}: "), str(error)
    for word in words:
        assert word in str(error), (word, str(error))


# -- round trips --------------------------------------------------------------------
@pytest.mark.parametrize("path", MODELS, ids=[p.stem for p in MODELS])
def test_every_model_survives_dump_and_loads(path: Path) -> None:
    bg = load(path)
    text = dumps(bg)
    again = loads(text)
    assert again.name == bg.name and again.description == bg.description
    assert again.elements == bg.elements
    assert again.bonds == bg.bonds
    assert dict(again.parameters) == dict(bg.parameters)
    assert again.aux_states == bg.aux_states and again.outputs == bg.outputs
    assert dumps(again) == text


def test_every_bundled_model_has_a_decided_outcome() -> None:
    assert sorted(OUTCOMES) == [p.stem for p in MODELS]
    assert [p.stem for p in MODELS if load_expected(p) is not None] == list(WITH_EXPECTED)


@pytest.mark.parametrize("path", MODELS, ids=[p.stem for p in MODELS])
def test_round_trip_keeps_the_equations(path: Path) -> None:
    bg = load(path)
    outcome = OUTCOMES[path.stem]
    if outcome != "derives":
        assert isinstance(outcome, type)
        with pytest.raises(outcome):
            derive_equations(bg)
        with pytest.raises(outcome):
            derive_equations(loads(dumps(bg)))
        return
    eqs = derive_equations(bg)
    again = derive_equations(loads(dumps(bg)))
    assert eqs.states, "every bundled model has states"
    assert again.states == eqs.states
    assert sympy.srepr(again.rhs) == sympy.srepr(eqs.rhs)
    assert sympy.srepr(again.output_rhs) == sympy.srepr(eqs.output_rhs)


# -- the expected blocks, compared entry by entry -----------------------------------------
def transfer_value(eqs: StateEquations, at: Mapping[str, float] | None, case: Mapping[str, Any], s: complex) -> complex:
    """G(s) = C (sI - A)^-1 B + D for one input and output, from the matrices themselves."""
    if case["output"] not in eqs.outputs:
        eqs = derive_equations(eqs.model, outputs=[case["output"]])
    system = eqs.linearize(at=at)
    row, column = system.outputs.index(case["output"]), system.inputs.index(case["input"])
    n = len(system.states)
    response = np.linalg.solve(s * np.eye(n) - system.A, system.B[:, column])
    return complex(system.C[row] @ response + system.D[row, column])


@pytest.mark.parametrize("name", WITH_EXPECTED)
def test_the_expected_block_matches_the_derived_model(name: str) -> None:
    path = next(p for p in MODELS if p.stem == name)
    expected = load_expected(path)
    assert expected is not None
    assert set(expected) <= EXPECTED_KEYS, f"keys this test does not compare: {set(expected) - EXPECTED_KEYS}"
    error = expected.get("error")
    assert OUTCOMES[name] == (ERRORS_BY_NAME[error] if error else "derives")
    bg = load(path)
    if error:
        with pytest.raises(ERRORS_BY_NAME[error]):
            derive_equations(bg)
        return
    eqs = derive_equations(bg)
    assert eqs.order == expected["order"] == len(expected["states"])
    assert sorted(eqs.states) == sorted(expected["states"])
    assert list(eqs.inputs) == expected["inputs"]
    at = expected.get("at")
    system = eqs.linearize(at=at)
    order = [eqs.states.index(state) for state in expected["states"]]  # the block's order of the states
    np.testing.assert_allclose(system.A[np.ix_(order, order)], expected["A"], rtol=1e-12, atol=1e-12)
    b = np.array(expected["B"], dtype=float).reshape(eqs.order, len(eqs.inputs))  # [[], []] when no inputs
    np.testing.assert_allclose(system.B[order, :], b, rtol=1e-12, atol=1e-12)
    found = sorted(np.linalg.eigvals(system.A), key=lambda z: (round(z.real, 6), z.imag))
    wanted = sorted((complex(re, im) for re, im in expected["eigenvalues"]), key=lambda z: (round(z.real, 6), z.imag))
    np.testing.assert_allclose(found, wanted, rtol=1e-9)
    for case in expected.get("transfer_functions", ()):
        for s in (0.3 + 1.0j, -1.5 + 2.0j, 4.0j):
            want = np.polyval(case["num"], s) / np.polyval(case["den"], s)
            assert transfer_value(eqs, at, case, s) == pytest.approx(want, rel=1e-10), (case, s)
    causality = assign_causality(bg)
    wanted_causality = expected["causality"]
    assert set(wanted_causality) == {"conflict", "dependent_storage", "arbitrary_R"}
    assert wanted_causality["conflict"] is False
    assert list(causality.dependent) == wanted_causality["dependent_storage"]
    assert len(causality.arbitrary) == wanted_causality["arbitrary_R"]


def test_names_that_yaml_would_read_as_booleans_or_null_survive_a_round_trip() -> None:
    bg = BondGraph("m", parameters={"yes": 2.0}).add("on", "C", value=1.0).add("null", "0")
    bg.add("Off", "R", value="yes", params={"true": 1.0})
    bg.connect("null", "on")
    bg.connect("null", "Off")
    again = loads(dumps(bg))
    assert again.elements == bg.elements and again.bonds == bg.bonds
    assert dict(again.parameters) == {"yes": 2.0}


def test_a_bare_boolean_name_gets_a_hint() -> None:
    error = failure(GOOD.replace("{name: R1,", "{name: on,").replace("[J, R1]", "[J, 'on']"))
    assert "element name True" in str(error) and "quote it" in str(error)


def test_the_example_loads_with_its_values() -> None:
    bg = loads(GOOD)
    assert [(e.name, e.kind, e.value) for e in bg.elements] == [
        ("V", "Se", None), ("J", "0", None), ("C1", "C", 1e-3), ("R1", "R", 100),
    ]
    assert [(b.number, b.tail, b.head) for b in bg.bonds] == [(1, "V", "J"), (2, "J", "C1"), (3, "J", "R1")]
    assert bg.element("V").input == "u"


def test_numbers_in_exponent_form_without_a_dot_are_numbers() -> None:
    bg = loads(GOOD.replace("1.0e-3", "1e-3").replace("value: 100", "value: 1E2"))
    assert bg.element("C1").value == 1e-3 and bg.element("R1").value == 100.0


def test_quoted_numbers_stay_text() -> None:
    bg = loads(GOOD.replace("value: 100", 'value: "100"'))
    assert bg.element("R1").value == "100"


def test_bonds_as_mappings_and_junction_kinds_as_integers() -> None:
    bg = loads(GOOD.replace('type: "0"', "type: 0").replace("  - [J, R1]", "  - {from: J, to: R1}"))
    assert bg.element("J").kind == "0"
    assert bg.bonds[2].head == "R1"


def test_load_reads_a_file_and_its_expected_block(tmp_path: Path) -> None:
    target = tmp_path / "rc.yaml"
    target.write_text(GOOD + "expected: {order: 1, states: [C1.q]}\n", encoding="utf-8")
    assert load(target).name == "rc"
    assert load_expected(target) == {"order": 1, "states": ["C1.q"]}
    plain = tmp_path / "plain.yaml"
    plain.write_text(GOOD, encoding="utf-8")
    assert load_expected(plain) is None


def test_a_byte_order_mark_is_accepted(tmp_path: Path) -> None:
    target = tmp_path / "bom.yaml"
    target.write_bytes(b"\xef\xbb\xbf" + GOOD.encode())
    assert len(load(target)) == 4


# -- every bad input ------------------------------------------------------------------
def test_unknown_kind() -> None:
    error = failure(GOOD.replace("type: C,", "type: Q,"))
    assert_names_line(error, 5, "'C1'", "unknown kind 'Q'")


def test_duplicate_name() -> None:
    error = failure(GOOD.replace("{name: R1,", "{name: C1,").replace("[J, R1]", "[V, C1]"))
    messages = "\n".join(error.problems)
    assert f"{WHERE} line 6: element 'C1'" in messages and "already used" in messages


def test_bond_to_an_unknown_element() -> None:
    error = failure(GOOD.replace("[J, R1]", "[J, R2]"))
    assert len(error.problems) == 2  # the missing bond leaves R1 unconnected, too
    assert error.problems[0].startswith(f"{WHERE} line 6: element 'R1'")
    assert error.problems[1] == f"{WHERE} line 10: bond 'J' -> 'R2': unknown element 'R2'"


def test_one_port_with_two_bonds() -> None:
    text = GOOD.replace("bonds:", "  - {name: J2, type: '1'}\n  - {name: R2, type: R, value: 1}\nbonds:")
    error = failure(text + "  - [C1, J2]\n  - [J2, R2]\n")
    assert_names_line(error, 5, "'C1'", "1-port needs exactly 1 bond, found 2")


def test_two_port_without_one_bond_in_and_one_out() -> None:
    text = """\
elements:
  - {name: V, type: Se}
  - {name: T, type: TF, value: 2.0}
  - {name: R1, type: R, value: 1.0}
bonds:
  - [V, T]
  - [R1, T]
"""
    error = failure(text)
    assert_names_line(error, 3, "'T'", "one bond in and one bond out", "found 2 in and 0 out")


def test_junction_with_fewer_than_two_bonds() -> None:
    error = failure(GOOD.replace("  - [J, C1]\n  - [J, R1]\n", "").replace("[V, J]", "[V, C1]")
                    .replace("  - {name: R1, type: R, value: 100}\n", ""))
    assert_names_line(error, 4, "'J'", "junction needs at least 2 bonds, found 0")


def test_parallel_bonds() -> None:
    error = failure(GOOD + "  - [C1, J]\n")
    messages = "\n".join(error.problems)
    assert f"{WHERE} line 11: bond 'C1' -> 'J'" in messages and "insert a 0- or 1-junction" in messages


def test_a_value_that_is_a_list() -> None:
    error = failure(GOOD.replace("value: 100", "value: [1, 2]"))
    assert_names_line(error, 6, "'R1'", "expected a number or a name")


@pytest.mark.parametrize("written", [".nan", ".inf", "-.inf", ".NaN", "1e999"])
def test_values_that_are_not_finite(written: str) -> None:
    error = failure(GOOD.replace("value: 100", f"value: {written}"))
    assert_names_line(error, 6, "'R1'", "finite")


def test_a_parameter_that_is_not_finite() -> None:
    error = failure("parameters:\n  k: .inf\n" + GOOD)
    assert_names_line(error, 2, "parameter 'k'", "finite")


def test_an_empty_file() -> None:
    for text in ("", "\n\n", "# only a comment\n"):
        assert_names_line(failure(text), 1, "empty")


@pytest.mark.parametrize("text", ["[1, 2]\n", "just text\n", "42\n", "~\n"])
def test_a_file_that_is_not_a_mapping(text: str) -> None:
    assert_names_line(failure(text), 1, "expected a mapping")


@pytest.mark.parametrize("version", ["2", "0", "'1'", "true", "[1]"])
def test_a_wrong_convention_version(version: str) -> None:
    error = failure(f"convention_version: {version}\n" + GOOD)
    assert_names_line(error, 1, "convention_version", "expected 1")


def test_the_right_convention_version() -> None:
    assert len(loads("convention_version: 1\n" + GOOD)) == 4


def test_unknown_top_level_and_element_keys() -> None:
    error = failure(GOOD.replace("{name: R1,", "{colour: red, name: R1,") + "extra: 1\n")
    assert [p.split(":")[0] for p in error.problems] == [f"{WHERE} line 6", f"{WHERE} line 11"]
    assert "unknown key 'colour'" in error.problems[0] and "'R1'" in error.problems[0]
    assert "unknown key 'extra'" in error.problems[1]


def test_missing_sections() -> None:
    error = failure("name: nothing\n")
    assert len(error.problems) == 2
    assert all("expected a list" in p and p.startswith(f"{WHERE} line 1:") for p in error.problems)


def test_invalid_yaml_gives_the_line() -> None:
    error = failure(GOOD.replace("  - [J, C1]", "  - [J, C1"))
    assert error.line in (9, 10) and str(error).startswith(f"{WHERE} line {error.line}: not valid YAML")


def test_a_duplicated_key_gives_its_line() -> None:
    error = failure(GOOD.replace("{name: R1, type: R,", "{name: R1, type: R, type: R,"))
    assert_names_line(error, 6, "'type'", "twice")


def test_a_bad_expression_names_the_element_and_the_line() -> None:
    error = failure(GOOD.replace("value: 100", 'law: "2*f +* 3"'))
    assert_names_line(error, 6, "element 'R1' law", "column")


def test_an_element_that_is_not_a_mapping() -> None:
    error = failure(GOOD.replace("  - {name: R1, type: R, value: 100}", "  - R1").replace("  - [J, R1]\n", ""))
    assert_names_line(error, 6, "element 4", "expected a mapping")


def test_an_output_that_is_not_a_name() -> None:
    error = failure(GOOD + "outputs: [C1.e, [1]]\n")
    assert_names_line(error, 11, "outputs")


def test_a_bad_aux_state() -> None:
    error = failure(GOOD + "aux_states:\n  - {name: x, rate: {bond: [J, V], var: f}}\n")
    assert_names_line(error, 12, "auxiliary state 'x'", "existing bond")


# -- several problems, one error -------------------------------------------------------
def test_several_problems_are_reported_together() -> None:
    text = """\
name: broken
elements:
  - {name: V, type: Se, input: u}
  - {name: J, type: "1"}
  - {name: R1, type: R, value: .nan}
  - {name: L1, type: Q, value: 0.5}
  - {name: C1, type: C, value: 0.1}
  - {name: C1, type: C, value: 0.2}
  - {name: K, type: C, law: "__import__('os')"}
bonds:
  - [V, J]
  - [J, R1]
  - [J, L1]
  - [J, C1]
  - [J, Nowhere]
  - [J, K]
"""
    error = failure(text)
    assert len(error.problems) == 5, error.problems
    lines = [int(re.match(rf"{WHERE} line (\d+): ", p).group(1)) for p in error.problems]  # type: ignore[union-attr]
    assert lines == [5, 6, 8, 9, 15]
    assert str(error).startswith(f"5 problems in the model file {WHERE}:")
    assert error.line == 5
    for word in ("'R1'", "'L1'", "'C1'", "'K'", "'Nowhere'"):
        assert word in str(error)


def test_a_failed_load_returns_no_model(tmp_path: Path) -> None:
    target = tmp_path / "bad.yaml"
    target.write_text(GOOD.replace("type: C,", "type: Q,"), encoding="utf-8")
    result: BondGraph | None = None
    with pytest.raises(ModelFileError) as caught:
        result = load(target)
    assert result is None
    assert caught.value.path == str(target) and str(caught.value).startswith(f"{target} line 5: ")


def test_reading_problems_name_the_file(tmp_path: Path) -> None:
    with pytest.raises(ModelFileError, match="cannot read the file"):
        load(tmp_path / "missing.yaml")
    with pytest.raises(ModelFileError, match="found a directory"):
        load(tmp_path)
    bad = tmp_path / "latin1.yaml"
    bad.write_bytes(b"name: caf\xe9\nelements: []\nbonds: []\n")
    with pytest.raises(ModelFileError, match=r"latin1\.yaml line 1: expected UTF-8"):
        load(bad)


def test_loads_accepts_bytes_and_refuses_other_types() -> None:
    assert len(loads(GOOD.encode())) == 4  # type: ignore[arg-type]
    with pytest.raises(ModelFileError, match="expected the model as text"):
        loads(42)  # type: ignore[arg-type]


# -- the shape of the expected block ---------------------------------------------------------------
def test_a_malformed_expected_block_names_the_file_the_line_and_the_key(tmp_path: Path) -> None:
    target = tmp_path / "m.yaml"
    target.write_text(GOOD + "expected:\n  order: 1\n  A: [[1, 2], [3]]\n  eigenvalus: []\n", encoding="utf-8")
    with pytest.raises(ModelFileError) as caught:
        load_expected(target)
    error = caught.value
    assert error.path == str(target) and error.line == 13
    assert [p.split(": ", 1)[1] for p in error.problems] == [
        "expected.A: expected a matrix: a list of rows of numbers, all rows as long, found [[1, 2], [3]]",
        "expected: unknown key 'eigenvalus'; expected one of at, error, order, states, inputs, A, B, eigenvalues, "
        "transfer_functions, causality",
    ]
    assert all(p.startswith(f"{target} line ") for p in error.problems)


def test_an_expected_block_of_another_size_is_a_mismatch_not_a_crash() -> None:
    from bondgraph.io import compare_expected

    eqs = derive_equations(loads(GOOD))
    found = compare_expected(eqs, {"A": [[1.0, 2.0], [3.0, 4.0]], "B": [[1.0, 0.0]], "eigenvalues": [[1, 0], [2, 0]]})
    assert [line.split(":")[0] for line in found] == ["A", "B", "eigenvalues"]
    assert "expected a 2x2 matrix" in found[0] and "found 0x0" in found[0]  # C1 is set by the source
