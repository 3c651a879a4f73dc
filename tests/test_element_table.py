"""The element table is the one place that says what a kind is."""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
import pytest

import bondgraph
from bondgraph import BondGraph, derive_equations
from bondgraph.elements import KINDS, CausalRule, ElementKind, ResistorLaw, StorageLaw, register_kind, unregister_kind


def test_every_kind_has_ports_fields_a_rule_and_a_law() -> None:
    for name, kind in KINDS.items():
        assert kind.name == name and kind.description
        assert kind.ports in (None, 1, 2)
        assert callable(kind.law.rule)
        assert set(kind.default_laws) <= set(kind.law_arguments)
    assert {n for n, k in KINDS.items() if k.is_storage} >= {"C", "I"}
    assert (KINDS["C"].energy, KINDS["C"].coenergy, KINDS["I"].energy, KINDS["I"].coenergy) == ("q", "e", "p", "f")
    assert KINDS["0"].common == "e" and KINDS["1"].common == "f"
    assert KINDS["Se"].fixed_role == "e" and KINDS["Sf"].fixed_role == "f"
    assert KINDS["De"].fixed_role == "f" and KINDS["Df"].fixed_role == "e"  # detectors draw no power


def test_the_table_cannot_be_changed_behind_its_back() -> None:
    with pytest.raises(TypeError):
        KINDS["X"] = KINDS["R"]  # type: ignore[index]
    with pytest.raises(ValueError, match="exists already"):
        register_kind(KINDS["R"])
    with pytest.raises(ValueError, match="built in"):
        unregister_kind("R")


DIODE = "Dtest"


@pytest.fixture(scope="module")
def diode_kind() -> Iterator[ElementKind]:
    kind = register_kind(
        ElementKind(
            DIODE, 1, CausalRule.FREE, ResistorLaw(), "exponential diode, f = Is (exp(e/Vt) - 1)",
            fields=frozenset({"conductance_law"}),
            law_arguments={"conductance_law": "e"},
            default_laws={"conductance_law": "Is*(exp(e/Vt) - 1)"},
        )
    )
    yield kind
    unregister_kind(DIODE)
    assert DIODE not in KINDS


def test_a_registered_kind_works_from_python_and_from_a_file(diode_kind: ElementKind) -> None:
    """A capacitor discharging through a diode: dq/dt = -Is (exp(q/(C Vt)) - 1), by hand."""
    bg = BondGraph("diode").add("J", "0").add("C1", "C", value=2.0)
    bg.add("D1", DIODE, params={"Is": 1e-3, "Vt": 0.5})
    bg.connect("J", "C1")
    bg.connect("J", "D1")
    assert bg.element("D1").conductance_law == "Is*(exp(e/Vt) - 1)"
    eqs = derive_equations(bg)
    rate = eqs.numeric().rhs(0.0, np.array([0.6]))[0]
    assert rate == pytest.approx(-1e-3 * (math.exp(0.6 / (2.0 * 0.5)) - 1.0), rel=1e-12)
    text = bondgraph.dumps(bg)
    assert DIODE in text
    again = derive_equations(bondgraph.loads(text))
    assert again.numeric().rhs(0.0, np.array([0.6]))[0] == pytest.approx(rate, rel=1e-12)


def test_a_registered_kind_is_refused_fields_it_does_not_take(diode_kind: ElementKind) -> None:
    with pytest.raises(bondgraph.ModelError, match="takes no 'input'"):
        BondGraph().add("D1", DIODE, input="u")


def test_a_storage_kind_with_its_own_law() -> None:
    """A hardening spring kind, e = k q + k3 q**3: the rate of the mass's momentum at q = 0.1 is -(k q + k3 q**3)."""
    name = "Chard"
    register_kind(
        ElementKind(
            name, 1, CausalRule.STORAGE, StorageLaw("q", "e"), "hardening spring",
            fields=frozenset({"law"}), energy="q", coenergy="e", law_arguments={"law": "q"},
            default_laws={"law": "k*q + k3*q**3"},
        )
    )
    try:
        bg = BondGraph("spring").add("J", "1").add("M", "I", value=1.0)
        bg.add("K", name, params={"k": 4.0, "k3": 100.0})
        bg.connect("J", "M")
        bg.connect("J", "K")
        eqs = derive_equations(bg)
    finally:
        unregister_kind(name)
    assert eqs.states == ("M.p", "K.q")
    dp, dq = eqs.numeric().rhs(0.0, np.array([0.5, 0.1]))
    assert dp == pytest.approx(-(4.0 * 0.1 + 100.0 * 0.1**3)) and dq == pytest.approx(0.5)
