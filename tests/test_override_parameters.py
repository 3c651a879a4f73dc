"""A parameter written as an expression of others is that expression: the others are set, swept and fitted.

A torque T drives a load (inertia J, friction b) through a gear pair whose
ratio the using model gives as ``n: 2*g``. With the gear's convention
(``w_out = n w_in``, ``T_in = n T_out``) the load seen from the input shaft
is the inertia ``n**2 J`` with the friction ``n**2 b``, so from rest

    w_in(t) = T / (n**2 b) * (1 - exp(-b t / J)),      n = 2 g,

worked out by hand; every study of ``g`` is checked against it.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy

import bondgraph as bgt
from bondgraph import BondGraph, ModelError, ParameterError, derive_equations

J, B, TORQUE = 0.5, 0.1, 3.0
GEARED = """name: geared
convention_version: 1
parameters: {g: 2.0}
components:
  - {name: gear, model: gear_pair, parameters: {n: 2*g}}
  - {name: load, model: rotational_load, parameters: {J: 0.5, b: 0.1}}
elements:
  - {name: T, type: Se, input: T, domain: rotational}
bonds:
  - [T, gear.in]
  - [gear.out, load.shaft]
outputs: [gear.in.f]
"""


def speed(g: float | np.ndarray, times: np.ndarray) -> np.ndarray:
    n = 2.0 * np.asarray(g)
    return TORQUE / (n**2 * B) * (1.0 - np.exp(-B * times / J))


@pytest.fixture(scope="module")
def geared() -> bgt.StateEquations:
    return derive_equations(bgt.loads(GEARED, path="geared.yaml"))


def test_the_parameter_an_override_is_written_in_is_a_parameter_of_the_equations(geared) -> None:  # type: ignore[no-untyped-def]
    assert {s.name: v for s, v in geared.parameters.items()} == {"g": 2.0, "load.J": J, "load.b": B}
    # the response of w_in to T is 1/(n**2 J) / (s + b/J): the inertia J reflected by n**2 = 16
    lin = geared.linearize()
    assert (lin.C @ lin.B)[0, 0] == pytest.approx(1.0 / (16.0 * J))
    unit = geared.linearize(parameters={"g": 0.5})  # n = 1: the inertia as it is
    assert (unit.C @ unit.B)[0, 0] == pytest.approx(1.0 / J)


def test_sweeping_g_scales_the_reflected_inertia_by_n_squared(geared) -> None:  # type: ignore[no-untyped-def]
    times = np.linspace(0.0, 2.0, 5)
    data = bgt.sweep(geared, {"g": [0.5, 1.0, 2.0]}, times, u={"T": TORQUE})
    for g in (0.5, 1.0, 2.0):
        np.testing.assert_allclose(data["gear.in.f"].sel(g=g).values, speed(g, times), rtol=1e-6, atol=1e-12)


def test_setting_simulating_and_fitting_g(geared) -> None:  # type: ignore[no-untyped-def]
    times = np.linspace(0.0, 2.0, 21)
    result = bgt.simulate(geared, times, u={"T": TORQUE}, parameters={"g": 1.5})
    np.testing.assert_allclose(result["gear.in.f"], speed(1.5, times), rtol=1e-6, atol=1e-12)
    changed = derive_equations(bgt.loads(GEARED, path="geared.yaml").set_parameter("g", 1.5))
    assert changed.parameters[sympy.Symbol("g", real=True)] == 1.5
    found = bgt.fit(geared, {"gear.in.f": speed(1.5, times)}, {"g": (0.5, 3.0)}, u={"T": TORQUE}, t=times)
    assert found.estimates["g"] == pytest.approx(1.5, rel=1e-6)


def test_the_sensitivity_to_g_goes_through_the_ratio(geared) -> None:  # type: ignore[no-untyped-def]
    """d w_in / d g = -T / (2 g**3 b) * (1 - exp(-b t / J))."""
    times = np.linspace(0.0, 2.0, 5)
    found = bgt.sensitivity(geared, ["g"], times, u={"T": TORQUE})
    want = -TORQUE / (2.0 * 2.0**3 * B) * (1.0 - np.exp(-B * times / J))
    np.testing.assert_allclose(found.output("gear.in.f", "g"), want, rtol=1e-6, atol=1e-12)


def test_a_parameter_given_by_an_expression_is_set_through_the_names_it_holds(geared) -> None:  # type: ignore[no-untyped-def]
    listed = r"gear\.n is not a parameter of model 'geared'; its parameters are .*\bg\b"
    with pytest.raises(ParameterError, match=listed):
        bgt.sweep(geared, {"gear.n": [1.0, 2.0]}, 1.0, u={"T": TORQUE})


def test_a_shared_parameter_written_in_another_is_swept_through_it() -> None:
    """E -> 1[R = 3 a, L = 1]: dp/dt = E - 3 a p, so the steady current is E/(3 a)."""
    bg = BondGraph("scaled", parameters={"a": 2.0, "r": "3*a"}).add("V", "Se", input="E").add("J", "1")
    bg.add("R", "R", value="r").add("L", "I", value=1.0)
    for tail, head in [("V", "J"), ("J", "R"), ("J", "L")]:
        bg.connect(tail, head)
    eqs = derive_equations(bg)
    assert {s.name for s in eqs.parameters} == {"a", "L"}
    for a in (1.0, 4.0):
        assert bgt.find_equilibrium(eqs, {"E": 6.0}, parameters={"a": a})["L.p"] == pytest.approx(6.0 / (3 * a))


def test_a_definition_that_leads_back_to_itself_is_refused() -> None:
    bg = BondGraph("circle", parameters={"a": "b + 1", "b": "2*a"}).add("V", "Se", input="E").add("J", "1")
    bg.add("R", "R", value="a").add("L", "I", value=1.0)
    for tail, head in [("V", "J"), ("J", "R"), ("J", "L")]:
        bg.connect(tail, head)
    with pytest.raises(ModelError, match=r"parameter 'a': its expression leads back to it \(a -> b -> a\)"):
        derive_equations(bg)
