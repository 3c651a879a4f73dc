"""Local sensitivities against central finite differences and a closed form; Sobol indices."""

from __future__ import annotations

import math

import numpy as np
import pytest

import bondgraph as bgt
from bondgraph.errors import ModelError, ParameterError
from bondgraph.studies.sensitivities import Sensitivity, sensitivity, sobol


def _value(eqs: bgt.StateEquations, name: str) -> float:
    return next(float(v) for s, v in eqs.parameters.items() if s.name == name)


def _central_difference(eqs, name, t, *, u=None, x0=None, step=1e-4, **options):
    """d(outputs)/d(name) and d(states)/d(name) by central differences of bondgraph.simulate."""
    value = _value(eqs, name)
    h = step * abs(value)
    up = bgt.simulate(eqs, t, x0=x0, u=u, parameters={name: value + h}, **options)
    down = bgt.simulate(eqs, t, x0=x0, u=u, parameters={name: value - h}, **options)
    return ((up.y - down.y) / (2 * h)).T, ((up.x - down.x) / (2 * h)).T


def _relative_error(found: np.ndarray, expected: np.ndarray) -> float:
    """The largest difference over the span, relative to the largest size of the expected curve."""
    return float(np.max(np.abs(found - expected)) / np.max(np.abs(expected)))


@pytest.fixture(scope="module")
def tilt():
    return bgt.derive_equations(bgt.load_model("tilt_mechanism"))


@pytest.fixture(scope="module")
def rc():
    bg = bgt.BondGraph("rc").add("V", "Se", input="u").add("J", "1")
    bg.add("R1", "R", value=2.0).add("C1", "C", value=0.5)
    for tail, head in [("V", "J"), ("J", "R1"), ("J", "C1")]:
        bg.connect(tail, head)
    return bgt.derive_equations(bg, outputs=["C1.q", "C1.e"])


def test_tilt_step_matches_central_differences(tilt):
    # The exact linear response (control) gives the differences to round-off.
    t = np.linspace(0.0, 1.5, 61)
    names = ["R3", "R12", "R16", "K"]
    found = sensitivity(tilt, names, t, u={"E": 12.0})
    assert isinstance(found, Sensitivity)
    assert found.dy.shape == (61, 1, 4) and found.S.shape == (61, 3, 4) and found.x.shape == (61, 3)
    for j, name in enumerate(names):
        expected, _ = _central_difference(tilt, name, t, u={"E": 12.0})
        assert _relative_error(found.dy[:, :, j], expected) < 1e-5, name
        assert np.allclose(found.output("I15.f", name), found.dy[:, 0, j])
    # The response itself is the simulated one.
    plain = bgt.simulate(tilt, t, u={"E": 12.0})
    assert np.allclose(found.y[:, 0], plain["I15.f"], rtol=1e-7, atol=1e-9)


def test_tilt_state_sensitivities_at_other_values(tilt):
    # At R3 = 20 instead of 17: the states' sensitivities, against differences of the states.
    t = np.linspace(0.0, 1.0, 21)
    found = sensitivity(tilt, ["R12"], t, u={"E": 12.0}, parameters={"R3": 20.0})
    h = 1e-4 * 0.002
    up = bgt.simulate(tilt, t, u={"E": 12.0}, parameters={"R3": 20.0, "R12": 0.002 + h})
    down = bgt.simulate(tilt, t, u={"E": 12.0}, parameters={"R3": 20.0, "R12": 0.002 - h})
    for i, state in enumerate(tilt.states):
        expected = (up.x[i] - down.x[i]) / (2 * h)
        assert _relative_error(found.state(state, "R12"), expected) < 1e-5, state
    assert found.values == {"R12": 0.002}


@pytest.mark.slow
def test_nonlinear_pendulum_matches_central_differences():
    eqs = bgt.derive_equations(bgt.load_model("pendulum"))
    t = np.linspace(0.0, 4.0, 81)
    x0 = {"theta": 1.2}  # a large swing: far from the small-angle linearization
    found = sensitivity(eqs, ["l", "g", "m"], t, x0=x0)
    for j, name in enumerate(["l", "g", "m"]):
        outputs, states = _central_difference(eqs, name, t, x0=x0, method="DOP853", rtol=1e-12, atol=1e-14)
        assert _relative_error(found.S[:, :, j], states) < 1e-5, name
        if name != "m":
            assert _relative_error(found.dy[:, :, j], outputs) < 1e-5, name
    # theta'' = -(g/l) sin(theta): the swing does not depend on the mass, its momentum does.
    assert np.max(np.abs(found.output("theta", "m"))) < 1e-8
    assert np.max(np.abs(found.state("Jp.p", "m"))) > 0.1


def test_rc_closed_form(rc):
    # q' = u/R - q/(R C), q(0) = 0, u = U: q = U C (1 - exp(-t/(R C))).
    # dq/dR = -U t / R^2 exp(-t/(R C));  d(C1.e)/dC = d(q/C)/dC = -U t/(R C^2) exp(-t/(R C)).
    R, C, U = 2.0, 0.5, 3.0
    t = np.linspace(0.0, 5.0, 101)
    found = sensitivity(rc, ["R1", "C1"], t, u={"u": U})
    decay = np.exp(-t / (R * C))
    assert np.allclose(found.output("C1.q", "R1"), -U * t / R**2 * decay, rtol=1e-8, atol=1e-11)
    assert np.allclose(found.output("C1.e", "C1"), -U * t / (R * C**2) * decay, rtol=1e-8, atol=1e-11)
    assert np.allclose(found.state("C1.q", "C1"), U * (1 - decay) - U * t / (R * C) * decay, rtol=1e-8, atol=1e-11)
    # Normalized: (R / e) de/dR = -(t/(R C)) exp(-t/(R C)) / (1 - exp(-t/(R C))).
    normalized = found.normalized()[1:, 1, 0]
    tau = t[1:] / (R * C)
    assert np.allclose(normalized, -tau * np.exp(-tau) / (1 - np.exp(-tau)), rtol=1e-6)
    assert math.isnan(found.normalized()[0, 1, 0])


def test_initial_state_set_by_a_parameter(rc):
    # The capacitor starts at the voltage V0: q(0) = C V0, so S(0) = dq0/dC = V0. With u = 0,
    # q = C V0 exp(-t/(R C)) and dq/dC = V0 exp(-t/(R C)) (1 + t/(R C)).
    R, C, V0 = 2.0, 0.5, 1.5
    t = np.linspace(0.0, 4.0, 41)
    found = sensitivity(rc, ["C1"], t, u={"u": 0.0}, x0={"C1.q": C * V0}, s0=[[V0]])
    tau = t / (R * C)
    assert np.allclose(found.state("C1.q", "C1"), V0 * np.exp(-tau) * (1 + tau), rtol=1e-8, atol=1e-11)
    with pytest.raises(ModelError, match="shape"):
        sensitivity(rc, ["C1"], t, u={"u": 0.0}, s0=[[V0, 1.0]])


def test_result_is_read_only(rc):
    found = sensitivity(rc, ["R1"], 1.0, u={"u": 1.0}, outputs=["C1.e"])
    assert found.t.size == 501 and found.outputs == ("C1.e",)
    with pytest.raises(ValueError):
        found.S[0, 0, 0] = 1.0
    with pytest.raises(AttributeError):
        found.t = np.zeros(3)  # type: ignore[misc]


def test_to_dataset(rc):
    xarray = pytest.importorskip("xarray")
    data = sensitivity(rc, ["R1", "C1"], 1.0, u={"u": 1.0}).to_dataset()
    assert isinstance(data, xarray.Dataset)
    assert data["dy"].dims == ("time", "output", "parameter")
    assert list(data.coords["parameter"].values) == ["R1", "C1"]


def test_refusals(rc, tilt):
    with pytest.raises(ParameterError, match="R7 is not a parameter"):
        sensitivity(rc, ["R7"], 1.0, u={"u": 1.0})
    with pytest.raises(ParameterError, match="more than once"):
        sensitivity(rc, ["R1", "R1"], 1.0, u={"u": 1.0})
    with pytest.raises(ModelError, match="not an output"):
        sensitivity(rc, ["R1"], 1.0, u={"u": 1.0}, outputs=["R1.f"])
    with pytest.raises(ParameterError, match="no value for input"):
        sensitivity(rc, ["R1"], 1.0)
    with pytest.raises(ParameterError, match="method"):
        sensitivity(rc, ["R1"], 1.0, u={"u": 1.0}, method="Euler")
    with pytest.raises(ParameterError, match="R3"):
        sensitivity(tilt, ["R12"], 1.0, u={"E": 1.0}, parameters={"R3": -1.0})
    bg = bgt.BondGraph("unvalued", parameters={"k": None}).add("V", "Se", input="u").add("J", "1")
    bg.add("R1", "R", value=2.0).add("L1", "I", value="k")
    for tail, head in [("V", "J"), ("J", "R1"), ("J", "L1")]:
        bg.connect(tail, head)
    unvalued = bgt.derive_equations(bg)
    with pytest.raises(ParameterError, match=r"no value for parameter.*k"):
        sensitivity(unvalued, ["R1"], 1.0, u={"u": 1.0})
    assert sensitivity(unvalued, ["k"], 1.0, u={"u": 1.0}, parameters={"k": 0.5}).values == {"k": 0.5}


def test_refuses_input_derivatives():
    # A capacitor straight across a voltage source: its charge follows du/dt.
    bg = bgt.BondGraph("derivative").add("V", "Se", input="u").add("J", "0")
    bg.add("C1", "C", value=1.0).add("R1", "R", value=1.0)
    for tail, head in [("V", "J"), ("J", "C1"), ("J", "R1")]:
        bg.connect(tail, head)
    eqs = bgt.derive_equations(bg, outputs=["C1.f"])
    assert eqs.input_derivatives
    with pytest.raises(ModelError, match="time derivative"):
        sensitivity(eqs, ["R1"], 1.0, u={"u": "t"})


@pytest.mark.slow
def test_sobol_ranks_the_armature_resistance_first(tilt):
    pytest.importorskip("SALib")
    # The steady load speed is set by the resistances and the gyrator alone: the armature inductance I2 and
    # the load inertia I15 store energy but only set how fast the speed gets there (slowest pole ~ -19 1/s,
    # so at t = 20 s the response is steady). Over these boxes R3 carries all the variance.
    boxes = {"I2": (0.005, 0.015), "R3": (12.0, 22.0), "I15": (0.004, 0.007)}
    found = sobol(tilt, boxes, output="I15.f", t=20.0, u={"E": 12.0}, n=256, seed=1)
    assert found.runs == 256 * 5
    assert found.ranking()[0] == "R3"
    assert found.first["R3"] > 0.8 and found.total["R3"] > 0.8
    for name in ("I2", "I15"):
        assert abs(found.first[name]) < 0.01 and abs(found.total[name]) < 0.01, name


def test_sobol_refusals(tilt):
    with pytest.raises(ParameterError, match="lower bound below the upper"):
        sobol(tilt, {"R3": (20.0, 10.0)}, output="I15.f", t=1.0, u={"E": 1.0})
    with pytest.raises(ParameterError, match="not a parameter"):
        sobol(tilt, {"R99": (1.0, 2.0)}, output="I15.f", t=1.0, u={"E": 1.0})
    with pytest.raises(ModelError, match="not an output"):
        sobol(tilt, {"R3": (1.0, 2.0)}, output="I2.f", t=1.0, u={"E": 1.0})
    with pytest.raises(ParameterError, match="R3"):
        sobol(tilt, {"R3": (-1.0, 2.0)}, output="I15.f", t=1.0, u={"E": 1.0})
    with pytest.raises(ParameterError, match="power of 2"):
        sobol(tilt, {"R3": (1.0, 2.0)}, output="I15.f", t=1.0, u={"E": 1.0}, n=100)


@pytest.mark.slow
def test_sobol_on_the_nonlinear_pendulum():
    pytest.importorskip("SALib")
    # theta'' = -(g/l) sin(theta): the swing depends on g/l only. A 10 % spread of the length outweighs a 1 %
    # spread of gravity (by about (10/1)^2 in variance), and the mass has no part in it.
    eqs = bgt.derive_equations(bgt.load_model("pendulum"))
    boxes = {"l": (0.9, 1.1), "g": (9.71, 9.91), "m": (0.5, 2.0)}
    found = sobol(eqs, boxes, output="theta", t=1.5, x0={"theta": 1.0}, n=64, seed=3)
    assert found.ranking() == ("l", "g", "m")
    assert found.total["l"] > 0.9 and found.total["g"] < 0.1
    assert abs(found.total["m"]) < 1e-6 and abs(found.first["m"]) < 1e-6
