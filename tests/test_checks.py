"""The checking layer: argument checks, the name grammar, the value shortener, and errors with fields.

:mod:`bondgraph.checks` is a leaf that holds every check of an argument or a
value, the one definition of a name and the one rule that cuts a value for a
message; errors carry what they are about as fields, which the command line
and the notes on components read instead of the message.
"""

from __future__ import annotations

import ast
import math
import pathlib
import re

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import bondgraph as bgt
from bondgraph import checks
from bondgraph.checks import (
    check_array,
    check_flag,
    check_mapping,
    check_names,
    check_real,
    describe,
    name_problem,
    shorten,
    shown,
)
from bondgraph.cli import _in_cli_terms, main
from bondgraph.derive.located import located
from bondgraph.errors import (
    ArgumentTypeError,
    BondGraphError,
    ModelError,
    ModelTypeError,
    ParameterError,
    ParameterTypeError,
)
from tests.strategies import fixed

PACKAGE = pathlib.Path(bgt.__file__).resolve().parent


# -- a huge integer keeps its sign ---------------------------------------------------------------------


def test_a_negative_integer_too_large_for_a_float_is_a_negative_infinity() -> None:
    assert check_real(-(10**400), "x", finite=False) == -math.inf
    assert check_real(10**400, "x", finite=False) == math.inf
    assert check_array([-(10**400), 10**400], "x", finite=False).tolist() == [-math.inf, math.inf]
    with pytest.raises(ParameterError, match="max_step: expected a positive step, found a negative integer of 401"):
        check_real(-(10**400), "max_step", "a positive step", lambda v: v > 0, finite=False)
    with pytest.raises(ParameterError, match="found an integer of 401 digits"):
        check_real(10**400, "K")  # finite wanted


def test_a_simulation_with_a_huge_negative_largest_step_is_refused() -> None:
    eqs = bgt.derive_equations(bgt.load_model("rlc_series"))
    with pytest.raises(ParameterError, match="max_step"):
        bgt.simulate(eqs, 1.0, u={"u_V": 1.0}, max_step=-(10**400))
    assert bgt.simulate(eqs, 0.2, u={"u_V": "sin(t)"}, max_step=10**400).success  # no bound: +inf


def test_a_number_too_long_to_write_is_described_by_its_digits() -> None:
    assert describe(10**4000) == "an integer of 4001 digits"
    assert describe(10**5000) == "an integer of about 5001 digits"  # str() of it would raise past 4300 digits
    assert describe(-(10**20000)) == "a negative integer of about 20001 digits"
    assert shown(10**400) == "an integer of 401 digits"


# -- a wrong type is a TypeError ---------------------------------------------------------------------


@pytest.mark.parametrize(
    ("call", "kind"),
    [
        (lambda: check_real("3", "K"), ParameterError),
        (lambda: check_real(None, "K"), ParameterError),
        (lambda: check_flag("yes", "minimal"), ParameterError),
        (lambda: check_array({"a": 1}, "x0"), ParameterError),
        (lambda: check_mapping([1], "parameters"), ParameterError),
        (lambda: check_names({"C1.e": 1}, "outputs"), ModelError),
        (lambda: check_names("C1.e", "outputs"), ModelError),
        (lambda: bgt.derive_equations(None), ModelError),
        (lambda: bgt.simulate(bgt.derive_equations(bgt.load_model("rlc_series")), "1"), ParameterError),
        (lambda: bgt.BondGraph("m").add("R1", "R", value=[1.0]), ModelError),
        (lambda: bgt.load_model("rlc_series").set_outputs({"C1.e": 1}), ModelError),
    ],
)
def test_a_value_of_the_wrong_type_is_a_type_error_of_its_old_class(call: object, kind: type) -> None:
    with pytest.raises(kind) as caught:
        call()  # type: ignore[operator]
    assert isinstance(caught.value, TypeError) and isinstance(caught.value, ArgumentTypeError)
    assert isinstance(caught.value, ValueError)  # every BondGraphError is one, as before


@pytest.mark.parametrize(
    "call",
    [
        lambda: check_real(-1.0, "rtol", "a positive number", lambda v: v > 0),
        lambda: check_real(math.nan, "K"),
        lambda: check_array([1.0, 2.0], "x0", 3),
        lambda: check_mapping({"x": 1.0}, "parameters", ["y"]),
        lambda: bgt.simulate(bgt.derive_equations(bgt.load_model("rlc_series")), -1.0),
    ],
)
def test_a_wrong_value_of_the_right_type_is_no_type_error(call: object) -> None:
    with pytest.raises(BondGraphError) as caught:
        call()  # type: ignore[operator]
    assert not isinstance(caught.value, TypeError)


def test_the_type_errors_are_in_the_tree() -> None:
    assert issubclass(ParameterTypeError, ParameterError) and issubclass(ParameterTypeError, TypeError)
    assert issubclass(ModelTypeError, ModelError) and issubclass(ModelTypeError, ArgumentTypeError)
    assert all(name in bgt.errors.__doc__ for name in ("ArgumentTypeError", "ParameterTypeError", "ModelTypeError"))
    assert "ArgumentTypeError" in (PACKAGE.parent / "README.md").read_text(encoding="utf-8")


# -- errors carry fields, and the command line reads them -------------------------------------------------


def test_an_error_about_an_argument_names_it_in_its_fields() -> None:
    eqs = bgt.derive_equations(bgt.load_model("rlc_series"))
    with pytest.raises(ParameterError) as caught:
        bgt.simulate(eqs, 1.0)
    error = caught.value
    assert error.argument == "u" and error.names == ("u_V",) and error.advice.startswith("give u=")
    assert str(error) == f"u: {error.detail}; {error.advice}" and "give u=" not in error.detail
    with pytest.raises(ParameterError) as caught:
        bgt.simulate(eqs, 1.0, u={"u_V": 1.0}, rtol=2.0)
    assert (caught.value.argument, caught.value.detail) == ("rtol", "expected a number between 0 and 1, found 2.0")


def test_every_field_defaults_to_empty_and_the_old_attributes_stay() -> None:
    error = BondGraphError("m")
    assert (error.argument, error.detail, error.advice, error.element, error.names, error.path, error.line) == (
        "", "m", "", "", (), "", None)
    conflict = bgt.errors.CausalConflictError("c", junction="J", elements=("E1", "E2"), path="E1 -> J <- E2")
    assert (conflict.junction, conflict.elements, conflict.path) == ("J", ("E1", "E2"), "E1 -> J <- E2")
    budget = bgt.errors.BudgetError("m; raise it", "max_steps", 10, 10, "m")
    assert (budget.budget, budget.argument, budget.detail) == ("max_steps", "max_steps", "m")


def test_the_command_line_writes_its_words_from_the_fields_whatever_the_message_says() -> None:
    error = ParameterError.about("u", "the model has inputs u_V, none of them given", advice="give u={...} here")
    assert _in_cli_terms(error, "simulate") == (
        "--input: the model has inputs u_V, none of them given; "
        "give each with --input NAME=EXPR (a number or a formula of t)"
    )
    assert _in_cli_terms(error, "equations") == str(error)  # a command without --input: the message as it is
    step = ParameterError.about("step", "expected a step of at least 1e-12, found 0", where="export")
    assert _in_cli_terms(step, "export") == "--step: expected a step of at least 1e-12, found 0"


def test_the_command_line_names_its_flags(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["simulate", "rlc_series", "--t", "1", "--input", "u_V=1", "--method", "foo"]) == 2
    err = capsys.readouterr().err
    assert "--method: expected one of RK45" in err and "None" not in err


def test_a_component_element_is_located_from_the_fields_not_the_message(tmp_path: pathlib.Path) -> None:
    (tmp_path / "mass.yaml").write_text(
        "elements: [{name: J, type: '1'}, {name: m, type: I, value: 2.0}]\nbonds: [[J, m]]\n"
        "ports: [{name: end, at: J}]\n"
    )
    (tmp_path / "two.yaml").write_text(
        "components: [{name: a, model: mass.yaml}]\nelements: [{name: J, type: '1'}, {name: m, type: I, value: 1.0}]\n"
        "bonds: [[J, m], [J, a.end]]\n"
    )
    model = bgt.load(tmp_path / "two.yaml")

    @located
    def refuse(bg: bgt.BondGraph) -> None:
        raise ModelError("the inertia of the load is too small", element="a.m")  # no name in the words

    with pytest.raises(ModelError) as caught:
        refuse(model)
    note = "[a.m: mass.yaml line 1, component a at two.yaml line 1]"
    assert str(caught.value) == f"the inertia of the load is too small {note}"


# -- one name grammar ------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("name", "what", "words"),
    [
        ("R1", "element", None),
        ("motor.La", "element", "expected a letter followed by letters, digits or '_'"),
        ("2x", "element", "expected a letter followed by letters, digits or '_'"),
        ("t", "parameter", "reserved (t is time, pi the constant, s the Laplace variable)"),
        ("x" * 101, "element", "expected at most 100 characters, found 101"),
        (5, "element", "expected a letter followed by letters, digits or '_'"),
    ],
)
def test_a_name_is_a_letter_then_letters_digits_or_underscores(name: object, what: str, words: str | None) -> None:
    problem = name_problem(name, what)
    assert problem is None if words is None else words in problem  # type: ignore[operator]


@fixed(100)
@given(names=st.lists(st.one_of(st.text(alphabet="abxyzT_019 .", max_size=6), st.sampled_from(["t", "pi", "s"])),
                      min_size=1, max_size=4))
def test_a_column_of_names_is_checked_by_the_same_grammar(names: list[str]) -> None:
    assert checks.all_plain_names(names) == all(name_problem(n, "element") is None for n in names)
    assert all(checks.is_plain_name(n) == bool(re.fullmatch(r"[A-Za-z][A-Za-z0-9_]*", n)) for n in names)


def test_the_name_grammar_is_written_once() -> None:
    """The pattern of a name appears in bondgraph/checks.py only."""
    pattern = "[A-Za-z][A-Za-z0-9_]*"
    holders = [p.relative_to(PACKAGE).as_posix() for p in PACKAGE.rglob("*.py") if pattern in p.read_text()]
    assert holders == ["checks.py"], holders


# -- one shortener ---------------------------------------------------------------------------------------


@fixed(200)
@given(text=st.text(max_size=300), limit=st.integers(10, 120), keep_end=st.booleans())
def test_a_shortened_text_fits_its_limit_and_keeps_its_start(text: str, limit: int, keep_end: bool) -> None:
    cut = shorten(text, limit, keep_end=keep_end)
    assert len(cut) <= limit
    if len(text) <= limit:
        assert cut == text
    elif keep_end:
        head, tail = cut.split(" ... ", 1)
        assert text.startswith(head) and text.endswith(tail)
    else:
        assert cut.endswith("...") and text.startswith(cut[:-3])


@fixed(100)
@given(value=st.one_of(st.text(max_size=200), st.lists(st.integers(), max_size=40), st.integers()))
def test_a_value_is_shown_within_its_limit(value: object) -> None:
    assert len(shown(value)) <= checks.SHOWN


def test_values_are_cut_for_messages_by_one_rule_only() -> None:
    """No module of bondgraph cuts a value for a message by hand: every one goes through bondgraph.checks."""
    by_hand = re.compile(r"!r:\.\d+\}|\[:\s*\d+\]\s*\+\s*\"\.\.\.\"|\[:\s*\w+\s*-\s*3\]\s*\+\s*\"\.\.\.\"")
    found = [
        f"{path.relative_to(PACKAGE)}:{number}"
        for path in PACKAGE.rglob("*.py")
        for number, line in enumerate(path.read_text().splitlines(), 1)
        if by_hand.search(line) and path.name != "checks.py"
    ]
    assert found == [], found


def test_no_message_is_read_back_with_a_regular_expression() -> None:
    """The command line and the notes on components use no regular expression on an error's words."""
    for relative in ("derive/located.py",):
        tree = ast.parse((PACKAGE / relative).read_text())
        imported = {alias.name for node in ast.walk(tree) if isinstance(node, ast.Import) for alias in node.names}
        assert "re" not in imported, relative
    cli = (PACKAGE / "cli.py").read_text()
    assert "_CLI_TERMS" not in cli and "_CHANNEL_TERMS" not in cli and "_NOT_FINITE" not in cli
    assert not re.search(r"re\.(search|sub|match|fullmatch|findall)\([^)]*(error|message)", cli)


def test_the_checks_are_a_leaf() -> None:
    tree = ast.parse((PACKAGE / "checks.py").read_text())
    modules = {node.module for node in ast.walk(tree) if isinstance(node, ast.ImportFrom) and node.level}
    assert modules == {"errors"}


def test_an_array_of_text_is_a_sequence_of_names_and_an_empty_float_array_is_not() -> None:
    assert check_names(np.array(["a", "b"]), "outputs") == ("a", "b")
    with pytest.raises(ModelTypeError):
        check_names(np.zeros(0), "outputs")
