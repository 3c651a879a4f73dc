"""The tilt mechanism built from library parts is the tilt mechanism.

models/tilt_mechanism_components.yaml joins the library's DC motor,
gear pair, belt drive and rotational load; its state equations must be
those of the flat models/tilt_mechanism.yaml, state for state.
"""

from __future__ import annotations

import numpy as np

from bondgraph import derive_equations, dumps, load_model, loads, sparse_linearize
from bondgraph.library import model_path

#: The flat model's elements and the library parts' elements that are the same physical thing.
SAME = {
    "I2": "motor.La", "R3": "motor.Ra", "K": "motor.K", "I8": "motor.Jr", "R9": "motor.br",
    "m1": "gearbox.n", "R12": "belt.R", "m2": "belt.n", "I15": "load.J", "R16": "load.b",
}


def _states(names: tuple[str, ...]) -> list[str]:
    back = {part: flat for flat, part in SAME.items()}
    return [back[name.rsplit(".", 1)[0]] + "." + name.rsplit(".", 1)[1] for name in names]


def test_the_tilt_mechanism_from_parts_has_the_flat_models_a_b_c_d() -> None:
    parts = derive_equations(load_model("tilt_mechanism_components"))
    flat = derive_equations(load_model("tilt_mechanism"))
    assert _states(parts.states) == list(flat.states) == ["I2.p", "I8.p", "I15.p"]
    assert parts.inputs == flat.inputs == ("E",)
    a, b = parts.linearize(), flat.linearize()
    for name in "ABCD":
        np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(sparse_linearize(load_model("tilt_mechanism_components"), dense=True).A, b.A,
                               rtol=1e-13)


def test_every_part_keeps_the_value_of_the_flat_model() -> None:
    parts, flat = load_model("tilt_mechanism_components"), load_model("tilt_mechanism")
    values = {**{k: v for k, v in parts.parameters.items()}}
    for flat_name, part_name in SAME.items():
        assert parts.element(part_name).kind == flat.element(flat_name).kind
        assert values[part_name] == flat.element(flat_name).value, part_name


def test_the_parts_model_dumps_with_its_components_and_reloads_to_the_same_equations() -> None:
    text = dumps(load_model("tilt_mechanism_components"))
    assert "components:\n  - {name: motor, model: \"dc_motor\"}" in text
    assert "motor.La" not in text
    again = derive_equations(loads(text, path=str(model_path("tilt_mechanism_components")))).linearize()
    np.testing.assert_array_equal(again.A, derive_equations(load_model("tilt_mechanism_components")).linearize().A)


def test_the_equations_are_written_in_the_parts_names() -> None:
    """dp_La/dt = -(Ra/La) p_La - (K/Jr) p_Jr + E, with each part's name upright before its element's."""
    text = derive_equations(load_model("tilt_mechanism_components")).latex(matrices=False)
    first = text.splitlines()[1]
    assert first.startswith(r"\dot{p}_{\mathrm{motor.}La} &= ")
    assert r"- \frac{\mathrm{motor.}Ra}{\mathrm{motor.}La} p_{\mathrm{motor.}La}" in first
    assert r"- \frac{\mathrm{motor.}K}{\mathrm{motor.}Jr} p_{\mathrm{motor.}Jr} + E" in first
