"""Fitting parameters of the tilt mechanism to its own simulated, noisy step response."""

from __future__ import annotations

import numpy as np
import pytest

import bondgraph as bgt
from bondgraph.errors import ModelError, ParameterError
from bondgraph.studies import sensitivities as sensitivity_module
from bondgraph.studies.fitting import FitResult, fit

TRUE = {"R12": 0.002, "R16": 0.00305, "R3": 17.0}  # the model's own values (Table II of the paper)
STEP = {"E": 12.0}


@pytest.fixture(scope="module")
def tilt():
    return bgt.derive_equations(bgt.load_model("tilt_mechanism"))


@pytest.fixture(scope="module")
def measured(tilt):
    """The step response on 101 times over 1 s, with Gaussian noise of 1 % of its peak (seed 0)."""
    t = np.linspace(0.0, 1.0, 101)
    clean = bgt.simulate(tilt, t, u=STEP)["I15.f"]
    sigma = 0.01 * float(np.max(np.abs(clean)))
    noisy = clean + np.random.default_rng(0).normal(0.0, sigma, t.size)
    return t, clean, noisy, sigma


@pytest.mark.slow
def test_recovers_belt_and_load_friction_within_the_interval(tilt, measured):
    pandas = pytest.importorskip("pandas")
    t, _, noisy, sigma = measured
    data = pandas.DataFrame({"t": t, "I15.f": noisy})
    found = fit(tilt, data, {"R12": (1e-4, 0.02), "R16": (1e-4, 0.02)}, u=STEP,
                initial={"R12": 0.006, "R16": 0.0006})
    assert isinstance(found, FitResult) and found.success and found.status > 0
    assert found.dof == 101 - 2 and found.outputs == ("I15.f",)
    for name in ("R12", "R16"):
        low, high = found.confidence_intervals[name]
        assert low < TRUE[name] < high, (name, low, high)
    # Not absurdly wide: the load friction sets the steady speed, the belt's slip only the transient.
    assert found.standard_errors["R16"] < 0.1 * TRUE["R16"]
    assert found.standard_errors["R12"] < 0.3 * TRUE["R12"]
    # The residuals are the noise: their spread is the noise level given.
    assert abs(np.sqrt(found.rss / found.dof) / sigma - 1.0) < 0.2
    assert found.residuals.shape == (101, 1) and not found.residuals.flags.writeable
    assert "R12" in found.summary()


@pytest.mark.slow
def test_noise_free_data_give_the_value_back(tilt, measured):
    t, clean, _, _ = measured
    found = fit(tilt, clean, {"R3": (5.0, 40.0)}, ["I15.f"], u=STEP, t=t, initial={"R3": 30.0})
    assert abs(found.estimates["R3"] / TRUE["R3"] - 1.0) < 1e-6
    assert found.standard_errors["R3"] < 1e-4


@pytest.mark.slow
def test_standard_errors_match_a_finite_difference_jacobian(tilt, measured):
    # cov = s^2 (J^T J)^-1 with J from central differences of bondgraph.simulate, not from the sensitivities.
    t, _, noisy, _ = measured
    found = fit(tilt, {"I15.f": noisy}, {"R3": (5.0, 40.0), "R16": (1e-4, 0.02)}, u=STEP, t=t)
    columns = []
    for name in ("R3", "R16"):
        point = dict(found.estimates)
        h = 1e-5 * point[name]
        up = bgt.simulate(tilt, t, u=STEP, parameters={**point, name: point[name] + h})["I15.f"]
        down = bgt.simulate(tilt, t, u=STEP, parameters={**point, name: point[name] - h})["I15.f"]
        columns.append((up - down) / (2 * h))
    J = np.column_stack(columns)
    covariance = found.rss / (t.size - 2) * np.linalg.inv(J.T @ J)
    for i, name in enumerate(("R3", "R16")):
        assert found.standard_errors[name] == pytest.approx(np.sqrt(covariance[i, i]), rel=1e-4)
    assert found.correlation[0, 1] == pytest.approx(covariance[0, 1] / np.sqrt(covariance[0, 0] * covariance[1, 1]),
                                                    rel=1e-3)


def test_missing_values_and_weights(tilt, measured):
    t, _, noisy, sigma = measured
    holes = noisy.copy()
    holes[::10] = np.nan
    found = fit(tilt, {"I15.f": holes}, {"R3": (5.0, 40.0)}, u=STEP, t=t, sigma={"I15.f": sigma})
    assert found.dof == 101 - 11 - 1
    assert np.isnan(found.residuals[0, 0]) and np.isfinite(found.residuals[1, 0])
    low, high = found.confidence_intervals["R3"]
    assert low < TRUE["R3"] < high


def test_bad_input_is_refused_before_any_run(tilt, measured, monkeypatch):
    t, _, noisy, _ = measured

    def no_run(*args, **kwargs):
        raise AssertionError("a simulation was run before the arguments were checked")

    monkeypatch.setattr(sensitivity_module.Compiled, "solve", no_run)
    bounds = {"R3": (5.0, 40.0)}
    with pytest.raises(ModelError, match="speed is not an output"):
        fit(tilt, {"speed": noisy}, bounds, u=STEP, t=t)
    with pytest.raises(ModelError, match=r"no column for output.*I15\.f"):
        fit(tilt, {"speed": noisy}, bounds, ["I15.f"], u=STEP, t=t)
    with pytest.raises(ParameterError, match="lower bound below the upper"):
        fit(tilt, {"I15.f": noisy}, {"R3": (40.0, 5.0)}, u=STEP, t=t)
    with pytest.raises(ParameterError, match="lower bound below the upper"):
        fit(tilt, {"I15.f": noisy}, {"R3": (5.0, 5.0)}, u=STEP, t=t)
    with pytest.raises(ParameterError, match="R99 is not a parameter"):
        fit(tilt, {"I15.f": noisy}, {"R99": (1.0, 2.0)}, u=STEP, t=t)
    with pytest.raises(ParameterError, match="outside its bounds"):
        fit(tilt, {"I15.f": noisy}, bounds, u=STEP, t=t, initial={"R3": 50.0})
    with pytest.raises(ParameterError, match="R3"):
        fit(tilt, {"I15.f": noisy}, {"R3": (-1.0, 40.0)}, u=STEP, t=t)
    with pytest.raises(ParameterError, match="shape"):
        fit(tilt, np.column_stack([noisy, noisy]), bounds, u=STEP, t=t)
    with pytest.raises(ParameterError, match="no value for input"):
        fit(tilt, {"I15.f": noisy}, bounds, t=t)
    with pytest.raises(ParameterError, match="t"):
        fit(tilt, {"I15.f": noisy}, bounds, u=STEP)


def test_dataframe_with_a_time_index(tilt, measured):
    pandas = pytest.importorskip("pandas")
    t, _, noisy, _ = measured
    data = pandas.DataFrame({"I15.f": noisy, "E": 12.0}, index=pandas.Index(t, name="time"))
    with pytest.raises(ModelError, match="E is not an output"):
        fit(tilt, data, {"R3": (5.0, 40.0)}, u=STEP)
    found = fit(tilt, data, {"R3": (5.0, 40.0)}, ["I15.f"], u=STEP)
    assert np.array_equal(found.t, t)
