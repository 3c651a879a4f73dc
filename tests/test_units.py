"""Physical domains give variables their units in plots (volts and amperes, newtons and m/s, ...)."""

from __future__ import annotations

import pytest

from bondgraph import BondGraph, ModelError, dumps, load_model, loads
from bondgraph.render import units_of


def test_the_bundled_circuit_has_electrical_units() -> None:
    bg = load_model("rlc_series")
    assert units_of(bg, ["L1.p", "C1.q", "C1.e", "L1.f", "e1", "J.f"]) == {
        "L1.p": "V s", "C1.q": "C", "C1.e": "V", "L1.f": "A", "e1": "V", "J.f": "A",
    }


def test_a_motor_has_electrical_and_rotational_units() -> None:
    bg = load_model("dc_motor")
    assert units_of(bg, ["La.f", "Jr.f", "Jr.p", "bm.e"]) == {
        "La.f": "A", "Jr.f": "rad/s", "Jr.p": "N m s", "bm.e": "N m",
    }


def test_names_without_a_domain_get_no_unit() -> None:
    bg = BondGraph().add("V", "Se", input="u").add("R1", "R", value=1.0)
    bg.connect("V", "R1")
    assert units_of(bg, ["R1.e", "theta", "R1.e*R1.f"]) == {}


def test_a_domain_survives_the_file_and_an_unknown_one_is_refused() -> None:
    bg = BondGraph().add("V", "Se", input="u", domain="hydraulic").add("R1", "R", value=1.0)
    bg.connect("V", "R1")
    assert loads(dumps(bg)).element("V").domain == "hydraulic"
    with pytest.raises(ModelError, match="unknown domain 'hydro'; expected one of electrical"):
        BondGraph().add("R1", "R", value=1.0, domain="hydro")
