"""Simulations with the default method and tolerances, against independent references.

* The pendulum (models/pendulum.yaml, m = l = 1, g = 9.81) released from rest
  at theta0 has the period 4 sqrt(l/g) K(k), k = sin(theta0/2), with K the
  complete elliptic integral of the first kind (scipy.special.ellipk takes
  m = k**2): 2.3678419 s from 90 degrees.
* Without resistors the energy is constant: p**2/(2 m l**2) - m g l cos(theta)
  for the pendulum, p**2/(2 m) + q**2/2 + q**4/4 for a mass on a spring with
  the law e = q + q**3.
* A linear network with a constant input u has the exact response
  exp(M t) [x0; u] with M = [[A, B], [0, 0]] (scipy.linalg.expm).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given
from hypothesis import strategies as st
from scipy.special import ellipk
from strategies import build, fixed, passive_specs

from bondgraph import BondGraph, derive_equations, load_model, simulate
from bondgraph.simulation.choice import default_atol

G = 9.81


def pendulum_period(theta0: float) -> float:
    return 4.0 * math.sqrt(1.0 / G) * float(ellipk(math.sin(theta0 / 2) ** 2))


def measured_period(times: np.ndarray, theta: np.ndarray) -> float:
    """Twice the mean time between zero crossings of theta (interpolated; theta'' = 0 there)."""
    i = np.where(np.sign(theta[:-1]) != np.sign(theta[1:]))[0]
    crossings = times[i] - theta[i] * (times[i + 1] - times[i]) / (theta[i + 1] - theta[i])
    return float(2.0 * np.mean(np.diff(crossings)))


@pytest.fixture(scope="module")
def pendulum():  # type: ignore[no-untyped-def]
    return derive_equations(load_model("pendulum"))


@pytest.mark.slow
@pytest.mark.parametrize(("degrees", "tolerance"), [(90.0, 1e-6), (170.0, 1e-5)])
def test_the_pendulum_period_with_defaults_is_the_elliptic_one(pendulum, degrees: float, tolerance: float) -> None:  # type: ignore[no-untyped-def]
    theta0 = math.radians(degrees)
    times = np.linspace(0.0, 20.0, 20001)
    result = simulate(pendulum, times, x0={"theta": theta0})
    assert pendulum_period(math.pi / 2) == pytest.approx(2.3678419, abs=1e-7)
    assert measured_period(times, result["theta"]) == pytest.approx(pendulum_period(theta0), abs=tolerance)


@pytest.mark.slow
def test_the_pendulum_keeps_its_energy_over_fifty_periods(pendulum) -> None:  # type: ignore[no-untyped-def]
    span = 50 * pendulum_period(math.pi / 2)
    result = simulate(pendulum, np.linspace(0.0, span, 5001), x0={"theta": math.pi / 2})
    energy = result["Jp.p"] ** 2 / 2 - G * np.cos(result["theta"])
    assert np.max(np.abs(energy - energy[0])) <= 1e-6 * G  # relative to m g l
    assert result.method == "DOP853" and "conservative" in result.method_reason


@pytest.mark.slow
def test_a_cubic_spring_keeps_its_energy_over_fifty_periods() -> None:
    bg = BondGraph("cubic").add("J", "0").add("M", "I", value=1.0).add("K", "C", law="q + q**3")
    bg.connect("J", "M")
    bg.connect("J", "K")
    eqs = derive_equations(bg)
    result = simulate(eqs, np.linspace(0.0, 50 * 2 * math.pi / 1.6, 5001), x0={"K.q": 1.0})
    p, q = result["M.p"], result["K.q"]
    energy = p**2 / 2 + q**2 / 2 + q**4 / 4
    assert np.max(np.abs(energy - 0.75)) <= 1e-6 * 0.75
    assert np.max(q) == pytest.approx(1.0, abs=1e-6)


def test_the_default_tolerance_stays_sane_where_the_jacobian_is_singular(pendulum) -> None:  # type: ignore[no-untyped-def]
    """From 90 degrees d(dp/dt)/d(theta) = -m g l cos(theta) = 6e-17: no step through it."""
    model = pendulum.numeric()
    x0 = np.array([0.0, math.pi / 2])
    atol = default_atol(model, model.jacobian(0.0, x0, None), x0, lambda t: np.zeros(0), 0.0, 20.0, 1e-8)
    assert np.all(atol <= 1e-10 * 20 * G) and np.all(atol > 0)


def expm_response(a: np.ndarray, b: np.ndarray, x0: np.ndarray, u: np.ndarray, times: np.ndarray) -> np.ndarray:
    n, m = b.shape
    big = np.zeros((n + m, n + m))
    big[:n, :n], big[:n, n:] = a, b
    start = np.concatenate([x0, u])
    return np.array([(scipy.linalg.expm(big * t) @ start)[:n] for t in times]).T


@pytest.mark.slow
@fixed(18)
@given(passive_specs(with_sources=True), st.integers(0, 2**32))
def test_random_passive_networks_follow_the_matrix_exponential(spec, seed: int) -> None:  # type: ignore[no-untyped-def]
    bg = build(spec)
    try:
        eqs = derive_equations(bg)
    except ValueError:
        return  # a graph with no model is the business of tests/test_random_graphs.py
    if not eqs.states or eqs.input_derivatives:
        return
    rng = np.random.default_rng(seed)
    lin = eqs.linearize()
    a, b = np.asarray(lin.A), np.asarray(lin.B)
    rates = np.abs(np.linalg.eigvals(a))
    span = 3.0 / max(float(np.min(rates[rates > 1e-9], initial=1.0)), 1e-3)
    span = min(span, 50.0)
    times = np.linspace(0.0, span, 41)
    x0 = rng.uniform(-1.0, 1.0, len(eqs.states))
    u = rng.uniform(-1.0, 1.0, len(eqs.inputs))
    expected = expm_response(a, b, x0, u, times)
    size = 1.0 + np.max(np.abs(expected))
    exact = simulate(eqs, times, x0=x0, u=dict(zip(eqs.inputs, u)))
    assert exact.method == "control"
    np.testing.assert_allclose(exact.x, expected, rtol=0, atol=1e-9 * size)
    # a function is not shown constant: the default solver and tolerances (RK45 without inputs)
    functions = {n: (lambda t, v=v: v) for n, v in zip(eqs.inputs, u)}
    integrated = simulate(eqs, times, x0=x0, u=functions, method=None if functions else "RK45")
    assert integrated.method != "control"
    np.testing.assert_allclose(integrated.x, expected, rtol=0, atol=1e-6 * size)
