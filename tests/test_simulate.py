"""Simulation: responses against analytic solutions and exact linear responses."""

from __future__ import annotations

import math
from pathlib import Path

import control
import numpy as np
import pytest

from bondgraph import BondGraph, derive_equations, load
from bondgraph.errors import BondGraphError, ParameterError
from bondgraph.linear import LinearSystem
from bondgraph.simulation import SimulationResult, find_equilibrium, simulate, step_response

MODELS = Path(__file__).resolve().parent.parent / "models"


def rc_circuit(r: float = 2.0, c: float = 0.5) -> BondGraph:
    """A voltage source u charging C1 through R1 (all on one 1-junction)."""
    bg = BondGraph("rc").add("V", "Se", input="u").add("J", "1")
    bg.add("R1", "R", value=r).add("C1", "C", value=c)
    for tail, head in [("V", "J"), ("J", "R1"), ("J", "C1")]:
        bg.connect(tail, head)
    return bg


def source_on_capacitor() -> BondGraph:
    """u across C1 (derivative causality: i_C = C du/dt) in parallel with R1 + L1."""
    bg = BondGraph("dep").add("V", "Se", input="u").add("Z", "0").add("C1", "C", value=0.5)
    bg.add("J", "1").add("R1", "R", value=2.0).add("L1", "I", value=0.5)
    for tail, head in [("V", "Z"), ("Z", "C1"), ("Z", "J"), ("J", "R1"), ("J", "L1")]:
        bg.connect(tail, head)
    return bg


def exact_response(system: LinearSystem, times: np.ndarray, inputs: np.ndarray) -> np.ndarray:
    plant = control.ss(system.A, system.B, system.C, system.D)
    return np.asarray(control.forced_response(plant, times, inputs, squeeze=False).outputs)


# -- RC and RLC against their analytic solutions ------------------------------------
@pytest.mark.parametrize(("r", "c"), [(2.0, 0.5), (1.0, 0.25), (10.0, 0.3)])
def test_rc_step_matches_the_exponential(r: float, c: float) -> None:
    eqs = derive_equations(rc_circuit(r, c), outputs=["C1.e", "R1.f"])
    times = np.linspace(0.0, 5 * r * c, 201)
    result = simulate(eqs, times, u={"u": 1.0})
    tau = r * c
    np.testing.assert_allclose(result["C1.e"], 1 - np.exp(-times / tau), rtol=0, atol=1e-6)
    np.testing.assert_allclose(result["R1.f"], np.exp(-times / tau) / r, rtol=0, atol=1e-6 / r)
    np.testing.assert_allclose(result["C1.q"], c * (1 - np.exp(-times / tau)), rtol=0, atol=1e-6 * c)
    assert result.method == "control" and "exact" in result.method_reason


def test_rlc_step_matches_the_damped_oscillation() -> None:
    # R = 2, L = 0.5, C = 0.1: s^2 + 4 s + 20, poles -2 +/- 4j. For a unit step,
    # v_C = 1 - exp(-2t) (cos 4t + sin(4t)/2) and i = C dv_C/dt = exp(-2t) sin(4t)/2.
    eqs = derive_equations(load(MODELS / "rlc_series.yaml"))
    times = np.linspace(0.0, 4.0, 401)
    result = simulate(eqs, times, u={"u_V": 1.0})
    decay = np.exp(-2 * times)
    np.testing.assert_allclose(result["C1.e"], 1 - decay * (np.cos(4 * times) + np.sin(4 * times) / 2),
                               rtol=0, atol=1e-6)
    np.testing.assert_allclose(result["L1.f"], decay * np.sin(4 * times) / 2, rtol=0, atol=1e-6)


@pytest.mark.parametrize("model", ["rc", "rlc_series"])
def test_control_path_agrees_with_solve_ivp(model: str) -> None:
    bg = rc_circuit() if model == "rc" else load(MODELS / f"{model}.yaml")
    eqs = derive_equations(bg)
    name = eqs.inputs[0]
    times = np.linspace(0.0, 3.0, 301)
    numeric = simulate(eqs, times, u={name: lambda t: 1.0})  # a function: not shown constant
    exact = simulate(eqs, times, u={name: 1.0}, method="control")
    assert exact.method == "control" and numeric.method == "RK45"
    for output in eqs.outputs:
        # relative to the final value, or to the peak for a current that decays to 0
        scale = max(abs(exact[output][-1]), np.max(np.abs(exact[output])))
        assert np.max(np.abs(numeric[output] - exact[output])) < 1e-6 * scale


def test_linear_system_is_simulated_exactly() -> None:
    # dx/dt = -x + u, y = x, from x0 = 2 with u = 1: y = 1 + exp(-t).
    system = LinearSystem(np.array([[-1.0]]), np.array([[1.0]]), np.eye(1), np.zeros((1, 1)),
                          ("x",), ("u",), ("y",))
    times = np.linspace(0.0, 2.0, 41)
    result = simulate(system, times, x0=[2.0], u={"u": 1.0})
    assert result.method == "control"
    np.testing.assert_allclose(result["y"], 1 + np.exp(-times), rtol=0, atol=1e-12)
    by_solver = simulate(system, times, x0=[2.0], u=1.0, method="RK45")
    np.testing.assert_allclose(by_solver["y"], 1 + np.exp(-times), rtol=0, atol=1e-6)


def test_control_path_refuses_a_nonlinear_model() -> None:
    eqs = derive_equations(load(MODELS / "nonlinear_spring.yaml"))
    with pytest.raises(BondGraphError, match="linear"):
        simulate(eqs, 1.0, u={"F": 1.0}, method="control")


def test_control_path_with_a_constant_source() -> None:
    # A constant source enters as an affine term: RC charged by a fixed 3 V.
    bg = BondGraph("rc3").add("V", "Se", value=3.0).add("J", "1")
    bg.add("R1", "R", value=1.0).add("C1", "C", value=1.0)
    for tail, head in [("V", "J"), ("J", "R1"), ("J", "C1")]:
        bg.connect(tail, head)
    eqs = derive_equations(bg, outputs=["C1.e"])
    times = np.linspace(0.0, 2.0, 21)
    exact = simulate(eqs, times, method="control")
    np.testing.assert_allclose(exact["C1.e"], 3 * (1 - np.exp(-times)), rtol=0, atol=1e-10)


# -- the stiff tilt mechanism ------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("model", ["tilt_mechanism_paper", "tilt_mechanism"])
def test_tilt_step_against_the_exact_linear_response(model: str) -> None:
    eqs = derive_equations(load(MODELS / f"{model}.yaml"))
    times = np.linspace(0.0, 1.0, 1001)
    assert step_response(eqs, "E", times).method == "control"
    # a step given as a function is integrated: the fastest decay (1840 1/s) over 1 s is stiff
    result = simulate(eqs, times, u={"E": lambda t: 1.0})
    assert result.method == "Radau", result.method_reason
    assert "stiff" in result.method_reason
    exact = exact_response(eqs.linearize(), times, np.ones_like(times))[0]
    assert np.max(np.abs(result["I15.f"] - exact)) < 1e-6 * abs(exact[-1])


def test_tilt_over_a_short_span_is_not_stiff() -> None:
    # the fastest decay rate is 1840 1/s: over 0.3 s, 552 < 1e3.
    eqs = derive_equations(load(MODELS / "tilt_mechanism_paper.yaml"))
    result = simulate(eqs, 0.3, u={"E": lambda t: 1.0})
    assert result.method == "RK45"
    assert "not stiff" in result.method_reason


def test_a_fast_decay_over_a_long_span_picks_an_implicit_method() -> None:
    # Two RC branches with time constants 1 s and 1e-4 s: over 0.5 s, 1e4 * 0.5 = 5e3 > 1e3.
    bg = BondGraph("two_rc").add("V", "Se", input="u").add("Z", "0")
    bg.add("Ja", "1").add("Ra", "R", value=1.0).add("Ca", "C", value=1.0)
    bg.add("Jb", "1").add("Rb", "R", value=1.0).add("Cb", "C", value=1e-4)
    for tail, head in [("V", "Z"), ("Z", "Ja"), ("Ja", "Ra"), ("Ja", "Ca"),
                       ("Z", "Jb"), ("Jb", "Rb"), ("Jb", "Cb")]:
        bg.connect(tail, head)
    eqs = derive_equations(bg, outputs=["Ca.e", "Cb.e"])
    times = np.linspace(0.0, 0.5, 51)
    result = simulate(eqs, times, u={"u": lambda t: 1.0})
    assert result.method == "Radau"
    assert "stiff: fastest decay rate 1e+04 1/s" in result.method_reason
    np.testing.assert_allclose(result["Ca.e"], 1 - np.exp(-times), atol=1e-7)
    np.testing.assert_allclose(result["Cb.e"], 1 - np.exp(-times / 1e-4), atol=1e-7)


# -- inputs -------------------------------------------------------------------------
def test_text_input_with_a_delayed_step() -> None:
    eqs = derive_equations(rc_circuit(1.0, 1.0), outputs=["C1.e"])
    times = np.linspace(0.0, 3.0, 61)
    result = simulate(eqs, times, u={"u": "2*heaviside(t - 0.1)"}, max_step=0.01)
    expected = np.where(times > 0.1, 2 * (1 - np.exp(-(times - 0.1))), 0.0)
    np.testing.assert_allclose(result["C1.e"], expected, rtol=0, atol=1e-6)
    np.testing.assert_allclose(result["u"], np.where(times >= 0.1, 2.0, 0.0))


def test_input_forms_give_the_same_response() -> None:
    # RC = 1 driven by sin(3t): dv/dt = sin(3t) - v, v(0) = 0, so
    # v = (sin 3t - 3 cos 3t + 3 exp(-t)) / 10.
    eqs = derive_equations(rc_circuit(1.0, 1.0), outputs=["C1.e"])
    times = np.linspace(0.0, 4.0, 81)
    analytic = (np.sin(3 * times) - 3 * np.cos(3 * times) + 3 * np.exp(-times)) / 10
    forms: list[object] = [
        {"u": "sin(3*t)"},                          # a formula, by name
        "sin(3*t)",                                 # the formula alone (one input)
        {"u": lambda t: math.sin(3 * t)},           # a function, by name
        lambda t: np.array([np.sin(3 * t)]),        # one function for all inputs
    ]
    for form in forms:
        result = simulate(eqs, times, u=form)  # type: ignore[arg-type]
        np.testing.assert_allclose(result["C1.e"], analytic, rtol=0, atol=1e-6)


def test_input_derivative_from_a_formula() -> None:
    # u = sin 3t across C1 = 0.5: i_C = C du/dt = 1.5 cos 3t; and L di/dt = u - R i.
    eqs = derive_equations(source_on_capacitor(), outputs=["C1.f", "L1.f"])
    assert eqs.input_derivatives == ("u",)
    times = np.linspace(0.0, 2.0, 41)
    result = simulate(eqs, times, u={"u": "sin(3*t)"})
    np.testing.assert_allclose(result["C1.f"], 1.5 * np.cos(3 * times), rtol=0, atol=1e-9)
    # L di/dt = u - R i: di/dt = 2 sin 3t - 4 i, i(0) = 0, so i = (2/25)(4 sin 3t - 3 cos 3t + 3 exp(-4t)).
    current = 2 / 25 * (4 * np.sin(3 * times) - 3 * np.cos(3 * times) + 3 * np.exp(-4 * times))
    np.testing.assert_allclose(result["L1.f"], current, rtol=0, atol=1e-6)
    given = simulate(eqs, times, u={"u": lambda t: math.sin(3 * t), "u'": lambda t: 3 * math.cos(3 * t)})
    np.testing.assert_allclose(given["C1.f"], 1.5 * np.cos(3 * times), rtol=0, atol=1e-9)


def test_missing_input_derivative_is_named() -> None:
    eqs = derive_equations(source_on_capacitor(), outputs=["C1.f"])
    with pytest.raises(ParameterError, match="d/dt of input 'u'") as info:
        simulate(eqs, 1.0, u={"u": lambda t: math.sin(t)})
    assert "u'" in info.value.names
    with pytest.raises(ParameterError, match="d/dt"):
        simulate(eqs, 1.0, u=lambda t: np.array([math.sin(t)]))


def test_missing_input_is_named() -> None:
    eqs = derive_equations(load(MODELS / "dc_motor.yaml"))
    with pytest.raises(ParameterError, match="u_TL") as info:
        simulate(eqs, 1.0, u={"u_V": 1.0})
    assert info.value.names == ("u_TL",)
    with pytest.raises(ParameterError, match="u_V"):
        simulate(eqs, 1.0)


def test_unknown_input_is_named() -> None:
    eqs = derive_equations(rc_circuit())
    with pytest.raises(ParameterError, match=r"Vin .*not inputs"):
        simulate(eqs, 1.0, u={"u": 1.0, "Vin": 2.0})


def test_unknown_initial_state_is_named_with_the_states() -> None:
    eqs = derive_equations(load(MODELS / "rlc_series.yaml"))
    with pytest.raises(ParameterError, match=r"C1\.x.*L1\.p, C1\.q") as info:
        simulate(eqs, 1.0, x0={"C1.x": 1.0}, u={"u_V": 0.0})
    assert info.value.names == ("C1.x",)
    with pytest.raises(ParameterError, match="expected 2 values"):
        simulate(eqs, 1.0, x0=[1.0, 2.0, 3.0], u={"u_V": 0.0})


def test_initial_state_by_name_and_by_array() -> None:
    # Free discharge of RC = 1 from q0 = 0.5 (C = 0.5, v0 = 1): v = exp(-t).
    eqs = derive_equations(rc_circuit(2.0, 0.5), outputs=["C1.e"])
    times = np.linspace(0.0, 2.0, 21)
    by_name = simulate(eqs, times, x0={"C1.q": 0.5}, u={"u": 0.0})
    by_array = simulate(eqs, times, x0=np.array([0.5]), u={"u": 0.0})
    np.testing.assert_allclose(by_name["C1.e"], np.exp(-times), atol=1e-6)
    np.testing.assert_allclose(by_array["C1.e"], by_name["C1.e"], atol=1e-12)


def test_parameters_override_the_model() -> None:
    eqs = derive_equations(rc_circuit(2.0, 0.5), outputs=["C1.e"])
    times = np.linspace(0.0, 1.0, 11)
    result = simulate(eqs, times, u={"u": 1.0}, parameters={"R1": 0.5})
    np.testing.assert_allclose(result["C1.e"], 1 - np.exp(-times / 0.25), atol=1e-6)


def test_end_time_with_t_eval_and_bad_times() -> None:
    eqs = derive_equations(rc_circuit(), outputs=["C1.e"])
    result = simulate(eqs, 2.0, u={"u": 1.0}, t_eval=[0.5, 1.0, 2.0])
    np.testing.assert_allclose(result.t, [0.5, 1.0, 2.0])
    np.testing.assert_allclose(result["C1.e"], 1 - np.exp(-result.t), atol=1e-6)
    with pytest.raises(BondGraphError, match="positive"):
        simulate(eqs, -1.0, u={"u": 1.0})
    with pytest.raises(BondGraphError, match="increasing"):
        simulate(eqs, [0.0, 2.0, 1.0], u={"u": 1.0})
    with pytest.raises(BondGraphError, match="method"):
        simulate(eqs, 1.0, u={"u": 1.0}, method="Euler")


def test_blow_up_says_when_and_which_state() -> None:
    # d(L1.p)/dt = L1.p^2 from 1: L1.p = 1/(1 - t) blows up at t = 1.
    bg = BondGraph("blow").add("S", "MSe", value="L1.p**2").add("J", "1").add("L1", "I", value=1.0)
    bg.connect("S", "J")
    bg.connect("J", "L1")
    eqs = derive_equations(bg)
    with pytest.raises(BondGraphError, match=r"t = (0\.99|1\b).*L1\.p"):
        simulate(eqs, 2.0, x0={"L1.p": 1.0})


# -- the result -------------------------------------------------------------------
def test_result_access_and_conversions() -> None:
    eqs = derive_equations(load(MODELS / "rlc_series.yaml"))
    result = simulate(eqs, np.linspace(0.0, 1.0, 11), u={"u_V": 1.0})
    assert isinstance(result, SimulationResult)
    assert result.x.shape == (2, 11) and result.u.shape == (1, 11) and result.y.shape == (2, 11)
    np.testing.assert_allclose(result["L1.f"], result["L1.p"] / 0.5, atol=1e-12)
    np.testing.assert_allclose(result["u_V"], 1.0)
    with pytest.raises(KeyError, match=r"L1\.p, C1\.q, u_V, L1\.f, C1\.e"):
        result["nope"]
    table = result.to_table()
    assert list(table) == ["t", "L1.p", "C1.q", "u_V", "L1.f", "C1.e"]
    frame = result.to_pandas()
    assert list(frame.columns) == list(table)
    np.testing.assert_allclose(frame["C1.e"].to_numpy(), result["C1.e"])
    response = result.to_control()
    assert isinstance(response, control.TimeResponseData)
    assert list(response.output_labels) == ["L1.f", "C1.e"]
    assert list(response.state_labels) == ["L1.p", "C1.q"]
    np.testing.assert_allclose(np.asarray(response.outputs)[1], result["C1.e"])
    text = repr(result)
    assert "rlc_series" in text and "11 times" in text and "method=" in text
    with pytest.raises(ValueError, match="read-only"):
        result.x[0, 0] = 1.0


# -- step response and equilibrium ---------------------------------------------------
def test_step_response_amplitude_and_other_inputs_zero() -> None:
    # DC motor: speed/voltage = 0.01 / (0.005 s^2 + 0.06 s + 0.1001); steady gain 0.01/0.1001.
    eqs = derive_equations(load(MODELS / "dc_motor.yaml"))
    result = step_response(eqs, "u_V", 15.0, amplitude=2.0)
    np.testing.assert_allclose(result["u_TL"], 0.0)
    assert result["Jr.f"][-1] == pytest.approx(2 * 0.01 / 0.1001, rel=1e-6)
    with pytest.raises(ParameterError, match="not an input"):
        step_response(eqs, "u_X", 1.0)


def test_equilibrium_of_a_linear_model_is_minus_a_inverse_b_u() -> None:
    # Hand-derived DC motor matrices (models/dc_motor.yaml, expected block).
    a = np.array([[-2.0, -1.0], [0.02, -10.0]])
    b = np.array([[1.0, 0.0], [0.0, -1.0]])
    u = np.array([3.0, 0.5])
    eqs = derive_equations(load(MODELS / "dc_motor.yaml"))
    found = find_equilibrium(eqs, {"u_V": 3.0, "u_TL": 0.5})
    expected = -np.linalg.solve(a, b @ u)
    np.testing.assert_allclose([found["La.p"], found["Jr.p"]], expected, rtol=1e-12)
    system = LinearSystem(a, b, np.eye(2), np.zeros((2, 2)), ("x1", "x2"), ("u1", "u2"), ("x1", "x2"))
    found = find_equilibrium(system, {"u1": 3.0, "u2": 0.5})
    np.testing.assert_allclose([found["x1"], found["x2"]], expected, rtol=1e-12)
    assert find_equilibrium(eqs) == {"La.p": 0.0, "Jr.p": 0.0}


def test_equilibrium_rejects_missing_or_non_constant_inputs() -> None:
    eqs = derive_equations(load(MODELS / "dc_motor.yaml"))
    with pytest.raises(ParameterError, match="u_TL"):
        find_equilibrium(eqs, {"u_V": 1.0})
    with pytest.raises(ParameterError, match="constant"):
        find_equilibrium(eqs, {"u_V": "sin(t)", "u_TL": 0.0})  # type: ignore[dict-item]


@pytest.mark.slow
@pytest.mark.parametrize("model", ["tilt_mechanism_paper", "tilt_mechanism"])
def test_tilt_step_against_control_step_response(model: str) -> None:
    eqs = derive_equations(load(MODELS / f"{model}.yaml"))
    times = np.linspace(0.0, 2.0, 2001)
    exact = np.squeeze(control.step_response(eqs.linearize().to_control(), times).outputs)
    result = simulate(eqs, times, u={"E": lambda t: 1.0})
    assert result.method == "Radau"
    assert np.max(np.abs(result["I15.f"] - exact)) < 1e-6 * abs(exact[-1])


def test_an_input_that_is_not_finite_is_named_with_its_time() -> None:
    eqs = derive_equations(load(MODELS / "rlc_series.yaml"))
    with pytest.raises(ParameterError, match="inputs at t = 0 are not finite"):
        simulate(eqs, 1.0, u={"u_V": "1/t"})
