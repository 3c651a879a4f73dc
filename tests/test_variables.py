"""The grammar of the variables' names and their units (bondgraph.variables), and that every stage reads it.

The grammar is written once; the tests check it against names written by
hand, then check that the readers that used to hold their own copy (the
symbolic and the sparse derivations, the namespace of a model file, the
units of the plots and of the exports) now agree on every name, and that no
module but bondgraph/variables.py takes these names apart by hand.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import bondgraph
from bondgraph import BondGraph, ModelError, ModelFileError, derive_equations, loads, sparse_linearize
from bondgraph.render import units_of
from bondgraph.simulation.signals import split_inputs
from bondgraph.variables import (
    BOND_QUANTITIES,
    DISPLACEMENT,
    DOMAINS,
    EFFORT,
    FLOW,
    MOMENTUM,
    QUANTITIES,
    RATES,
    bond_name,
    bond_variable,
    derivative_name,
    outermost,
    owner_of,
    port_variable,
    qualified,
    quantity_of,
    split_name,
    split_outermost,
    underived,
    unit_of,
)

PACKAGE = Path(bondgraph.__file__).resolve().parent


def test_the_grammar_reads_back_what_it_writes() -> None:
    for owner in ("C1", "motor.La", "drive.motor.shaft"):
        for quantity in QUANTITIES:
            name = qualified(owner, quantity)
            assert port_variable(name) == (owner, quantity) and quantity_of(name) == quantity
            assert split_name(name) == (owner, quantity) and owner_of(name) == owner
    for quantity in BOND_QUANTITIES:
        for number in (1, 7, 120):
            name = bond_name(quantity, number)
            assert bond_variable(name, 120) == (quantity, number) and quantity_of(name) == quantity
    assert underived(derivative_name("u")) == "u" and underived(derivative_name("C1.q")) == "C1.q"


def test_the_grammar_by_hand() -> None:
    assert (EFFORT, FLOW, MOMENTUM, DISPLACEMENT) == ("e", "f", "p", "q")
    assert qualified("motor", "La") == "motor.La" and bond_name("f", 12) == "f12" and derivative_name("u") == "u'"
    assert split_outermost("drive.motor.La.p") == ("drive", "motor.La.p") and outermost("theta") == "theta"
    assert [port_variable(n) for n in ("theta", "J.x", ".e", "e1", "J.ef")] == [None] * 5
    assert [bond_variable(n, 3) for n in ("e0", "e4", "e", "e1.", "g1", "e-1", " e1", "E1")] == [None] * 8
    assert bond_variable("f3", 3) == ("f", 3) and bond_variable("e01", 3) == ("e", 1)
    assert [quantity_of(n) for n in ("theta", "u", "I8.p'", "e1x")] == [None] * 4
    assert underived("u") is None and underived("u''") == "u'"
    assert RATES == {"p": "e", "q": "f"}  # dp/dt is an effort, dq/dt a flow


@pytest.mark.parametrize("name", ["e²", "e٣", "f١", "e³"])  # digits that are not ASCII: no bond is numbered so
def test_only_ascii_digits_number_a_bond(name: str) -> None:
    assert bond_variable(name, 9) is None and quantity_of(name) is None


def circuit() -> BondGraph:
    """Se -> 1 -> (R1, C1): three bonds, electrical."""
    bg = BondGraph("m").add("S", "Se", input="u", domain="electrical").add("J", "1")
    bg.add("R1", "R", value=1.0).add("C1", "C", value=1.0)
    bg.connect("S", "J")
    bg.connect("J", "R1")
    bg.connect("J", "C1")
    return bg


@pytest.mark.parametrize("name", ["e²", "e٣"])
def test_both_derivations_refuse_a_bond_number_in_digits_that_are_not_ascii(name: str) -> None:
    """``e²`` crashed both derivations with a bare ValueError, ``e٣`` read as bond 3 where model files refuse it."""
    for derive in (derive_equations, sparse_linearize):
        with pytest.raises(ModelError, match=re.escape(f"output {name!r}: expected a state")):
            derive(circuit(), outputs=[name])
    with pytest.raises(ModelFileError, match="non-ASCII"):
        loads("name: m\nelements:\n  - {name: S, type: Se, input: u}\n  - {name: C1, type: C, value: 1.0}\n"
              f"bonds:\n  - [S, C1]\noutputs: [{name}]\n")


def test_both_derivations_read_the_same_names_as_the_same_variables() -> None:
    """By hand, with u = 3 and C1.q = 2 (C1 = R1 = 1): e1 = u = 3, e3 = C1.e = q/C1 = 2, f = (u - e3)/R1 = 1."""
    names = ["e1", "f3", "e01", "C1.e", "R1.f", "J.f", "C1.q", "e2"]
    expected = [3.0, 1.0, 3.0, 2.0, 1.0, 1.0, 2.0, 1.0]
    eqs = derive_equations(circuit(), outputs=names)
    values = {s: {"u": 3.0, "C1.q": 2.0}.get(s.name, 1.0) for s in eqs.output_rhs.free_symbols}
    assert [float(row.subs(values)) for row in eqs.output_rhs] == expected
    lin = sparse_linearize(circuit(), outputs=names)
    assert lin.outputs == tuple(names)
    assert (lin.C.toarray() @ [2.0] + lin.D.toarray() @ [3.0]).tolist() == expected


def test_the_namespace_of_a_model_file_reads_bond_variables_as_the_derivations_do() -> None:
    text = "name: m\nparameters: {{{name}: 2.0}}\nelements:\n  - {{name: S, type: Se, input: u}}\n" \
           "  - {{name: C1, type: C, value: 1.0}}\nbonds:\n  - [S, C1]\n"
    with pytest.raises(ModelFileError, match="clashes with the effort of bond 1"):
        loads(text.format(name="e1"))
    with pytest.raises(ModelFileError, match="clashes with the flow of bond 1"):
        loads(text.format(name="f01"))
    assert loads(text.format(name="e2")).parameters == {"e2": 2.0}  # no bond 2


def motor() -> BondGraph:
    """A voltage source driving an inductor and, through a gyrator, a rotor: two domains."""
    bg = BondGraph("motor").add("V", "Se", input="u", domain="electrical").add("Je", "1")
    bg.add("La", "I", value=0.1, domain="electrical").add("K", "GY", value=0.5).add("Jm", "1")
    bg.add("Jr", "I", value=0.01, domain="rotational")
    for tail, head in (("V", "Je"), ("Je", "La"), ("Je", "K"), ("K", "Jm"), ("Jm", "Jr")):
        bg.connect(tail, head)
    return bg


def test_units_by_hand_in_two_domains() -> None:
    bg = motor()
    expected = {
        "La.p": "V s", "La.f": "A", "La.e": "V", "Jr.p": "N m s", "Jr.f": "rad/s", "Jr.q": "rad",
        "Je.f": "A", "Jm.f": "rad/s",  # a junction without a domain takes that of its neighbours
        "e1": "V", "f2": "A", "e5": "N m", "f5": "rad/s",
        "K.e": None,  # a gyrator between two domains: its bonds' other ends disagree
        "e3": None, "e6": None, "theta": None, "La.x": None, "e²": None,  # bond 3 joins Je to K: no domain
    }
    assert {name: unit_of(bg, name) for name in expected} == expected


def test_the_plots_and_the_exports_give_every_name_the_same_unit() -> None:
    """The plots read ``\\d`` where the exports read [0-9]: ``e١`` had a unit in a plot and none in an FMU."""
    bg = motor()
    names = ["La.p", "Jr.f", "Je.f", "K.e", "e1", "f5", "e01", "e١", "f٥", "e²", "e9", "theta", "u"]
    assert units_of(bg, names) == {name: unit for name in names if (unit := unit_of(bg, name)) is not None}
    assert units_of(bg, ["e١", "f٥"]) == {}


def test_the_rate_of_a_state_has_the_unit_of_its_rate_quantity() -> None:
    bg = motor()
    for state in ("La.p", "Jr.p"):
        owner, quantity = split_name(state)
        rate = unit_of(bg, qualified(owner, RATES[quantity]))
        assert rate == DOMAINS[bg.element(owner).domain][EFFORT]  # dp/dt = e


def test_every_domain_gives_each_quantity_a_unit_and_is_the_one_a_model_accepts() -> None:
    for domain, units in DOMAINS.items():
        assert set(units) == set(QUANTITIES)
        BondGraph().add("R1", "R", value=1.0, domain=domain)
    with pytest.raises(ModelError, match="expected one of " + ", ".join(DOMAINS)):
        BondGraph().add("R1", "R", value=1.0, domain="acoustic")


def test_the_derivative_of_an_input_is_named_and_read_by_the_grammar() -> None:
    bg = BondGraph("d").add("V", "Se", input="u").add("J", "0").add("C1", "C", value=0.5).add("R1", "R", value=2.0)
    bg.connect("V", "J")
    bg.connect("J", "C1")
    bg.connect("J", "R1")
    eqs = derive_equations(bg, outputs=["V.f"])
    inputs = eqs.linearize().inputs
    assert inputs == ("u", derivative_name("u"))
    assert sparse_linearize(bg, outputs=["V.f"]).inputs == inputs
    assert split_inputs(list(inputs)) == (["u"], {"u'": "u"})
    assert r"\dot{u}" in eqs.latex()


#: What a module that takes variable names apart by hand writes.
BY_HAND = re.compile(
    r"""rpartition\(["']\.["']\)|rsplit\(["']\.["']|partition\(["']\.["']\)|split\(["']\.["'],\s*1\)"""
    r"""|\[ef\]|\[pqef\]|\[efpq\]|endswith\(["'](\.[efpq]|')["']\)|rstrip\(["']'["']\)|\[1:\]\.isdigit\(\)"""
    r"""|f"\{[^}"]+\}\.\{[^}"]+\}"|f"\{[^}"]+\}'"|\+ ["']\.["'] \+"""
)


def test_no_module_but_the_grammar_takes_variable_names_apart() -> None:
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        if path == PACKAGE / "variables.py":
            continue
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if BY_HAND.search(line) and not line.lstrip().startswith((">>>", "#")):
                found.append(f"{path.relative_to(PACKAGE)}:{number}: {line.strip()}")
    assert not found, "variable names taken apart outside bondgraph/variables.py:\n" + "\n".join(found)


def test_the_check_of_names_taken_apart_finds_what_it_looks_for() -> None:
    written = ['base, _, var = name.rpartition(".")', "head, rest = rest.split('.', 1)", 'if name.endswith(".p"):',
               're.compile(r"([ef])([0-9]+)")', 'return f"{element}.{self.energy}"', 'return f"{name}\'"',
               "if name[1:].isdigit()", 'symbol.name.rstrip("\'")', 'defaults[use.name + "." + key]']
    assert all(BY_HAND.search(line) for line in written)
    assert not BY_HAND.search("owner = owner_of(name)")
