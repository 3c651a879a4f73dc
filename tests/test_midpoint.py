"""Energy-preserving simulation: ``simulate(..., method="midpoint")``, the implicit midpoint rule.

An LC circuit over 10**4 periods keeps its energy to round-off, where RK45 at
its default tolerances loses more in 10 periods; the discrete solution is the
exact rotation by ``2 atan(h w / 2)`` per step; damped and nonlinear models
agree with solve_ivp to ``O(h**2)``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from bondgraph import BondGraph, derive_equations, load_model, simulate
from bondgraph.errors import ParameterError
from bondgraph.simulation.choice import midpoint_step
from bondgraph.simulation.midpoint import step_grid


def lc(inductance: float = 1.0, capacitance: float = 1.0) -> BondGraph:
    """L1 and C1 on one 0-junction: dp/dt = q/C, dq/dt = -p/L; w = 1/sqrt(L C)."""
    bg = BondGraph("lc").add("J", "0").add("L1", "I", value=inductance).add("C1", "C", value=capacitance)
    bg.connect("J", "L1")
    bg.connect("J", "C1")
    return bg


def _energy(x: np.ndarray, inductance: float = 1.0, capacitance: float = 1.0) -> np.ndarray:
    return x[0] ** 2 / (2 * inductance) + x[1] ** 2 / (2 * capacitance)


@pytest.mark.slow
def test_lc_energy_stays_at_round_off_over_ten_thousand_periods_where_rk45_drifts() -> None:
    inductance, capacitance = 0.5, 2.0
    w = 1 / math.sqrt(inductance * capacitance)
    period = 2 * math.pi / w
    eqs = derive_equations(lc(inductance, capacitance))
    assert eqs.states == ("L1.p", "C1.q")
    periods = 10_000
    times = np.linspace(0.0, periods * period, periods + 1)
    x0 = [1.0, 0.5]
    e0 = float(_energy(np.array(x0), inductance, capacitance))
    midpoint = simulate(eqs, times, x0=x0, method="midpoint", max_step=period / 20)
    assert midpoint.method == "midpoint" and "midpoint" in midpoint.method_reason
    assert midpoint.stats["steps"] == 20 * periods
    error = float(np.max(np.abs(_energy(midpoint.x, inductance, capacitance) - e0))) / e0
    assert error < 1e-10

    short = np.linspace(0.0, 10 * period, 11)
    rk45 = simulate(eqs, short, x0=x0, method="RK45")  # the default tolerances (rtol 1e-8)
    drift = np.abs(_energy(rk45.x, inductance, capacitance) - e0) / e0
    assert drift[-1] > 1e3 * error  # RK45 loses more in 10 periods than the midpoint rule in 10**4
    assert drift[-1] > 5 * drift[1]  # and it keeps losing: a drift, not a bounded oscillation


def test_lc_midpoint_is_the_exact_rotation_of_the_cayley_map() -> None:
    # A = [[0, 1], [-1, 0]] (L = C = 1): (I - hA/2)^-1 (I + hA/2) rotates by theta = 2 atan(h/2)
    # per step, so from (1, 0) the n-th step is (cos(n theta), -sin(n theta)).
    eqs = derive_equations(lc())
    h = 2 * math.pi / 20
    steps = 20 * 1000
    result = simulate(eqs, np.linspace(0.0, steps * h, 1001), x0=[1.0, 0.0], method="midpoint", max_step=h)
    theta = 2 * math.atan(h / 2)
    n = np.arange(0, steps + 1, 20)
    np.testing.assert_allclose(result["L1.p"], np.cos(n * theta), rtol=0, atol=1e-9)
    np.testing.assert_allclose(result["C1.q"], -np.sin(n * theta), rtol=0, atol=1e-9)


def _reference(eqs: object, times: np.ndarray, x0: list[float], u: dict[str, str]) -> np.ndarray:
    return simulate(eqs, times, x0=x0, u=u, method="DOP853", rtol=1e-12, atol=1e-14).x  # type: ignore[arg-type]


@pytest.mark.parametrize(("model", "x0"), [("rlc_series", [0.2, -0.1]), ("nonlinear_spring", [0.0, 0.3])])
def test_damped_models_agree_with_solve_ivp_to_second_order(model: str, x0: list[float]) -> None:
    eqs = derive_equations(load_model(model))
    (name,) = eqs.inputs
    u = {name: "sin(3*t)"}
    times = np.linspace(0.0, 2.0, 11)
    exact = _reference(eqs, times, x0, u)
    errors = []
    for h in (0.02, 0.01):
        result = simulate(eqs, times, x0=x0, u=u, method="midpoint", max_step=h)
        errors.append(float(np.max(np.abs(result.x - exact))))
    scale = float(np.max(np.abs(exact)))
    assert errors[0] < 1e-2 * scale
    assert 3.5 < errors[0] / errors[1] < 4.5  # halving the step quarters the error: O(h^2)


def test_newton_solves_each_step_to_round_off() -> None:
    # A conservative nonlinear spring (no damping): the midpoint equation holds at every step to
    # round-off, and the quartic energy stays bounded near its start (no drift).
    eqs = derive_equations(load_model("nonlinear_spring"), outputs=["K.q"])
    values = {s.name: v for s, v in eqs.parameters.items()}
    params = {"B": 0.0}
    m, k, k3 = values["M"], values["K.k"], values["K.k3"]  # the spring K's own constants
    result = simulate(eqs, 5.0, x0=[0.0, 0.5], u={"F": 0.0}, method="midpoint", max_step=1e-2, parameters=params)
    assert "Newton" in result.method_reason and result.stats["steps"] == 500
    p, q = result.x
    h = np.diff(result.t)
    pm, qm = (p[1:] + p[:-1]) / 2, (q[1:] + q[:-1]) / 2
    residual_p = np.diff(p) - h * (-(k * qm + k3 * qm**3))
    residual_q = np.diff(q) - h * pm / m
    assert np.max(np.abs(residual_p)) < 1e-13 and np.max(np.abs(residual_q)) < 1e-13
    energy = p**2 / (2 * m) + k * q**2 / 2 + k3 * q**4 / 4
    assert np.max(np.abs(energy - energy[0])) / energy[0] < 1e-3


def test_default_step_and_report_times() -> None:
    eqs = derive_equations(load_model("rlc_series"))  # poles -2 +/- 4j: |lambda| = sqrt(20)
    result = simulate(eqs, 5.0, u={"u_V": 1.0}, method="midpoint")
    step = 2 * math.pi / math.sqrt(20) / 100
    assert f"h = {step:.4g}" in result.method_reason
    assert result.stats["steps"] == math.ceil(5.0 / step) and result.t.size == result.stats["steps"] + 1
    np.testing.assert_allclose(result.t[-1], 5.0)
    assert midpoint_step(np.array([-1.0]), 1.0) == (0.01, "span / 100")
    report, counts = step_grid(0.0, 1.0, np.array([0.0, 0.3, 1.0]), 0.1)
    assert counts.tolist() == [0, 3, 7] and report.tolist() == [0.0, 0.3, 1.0]
    exact = simulate(eqs, np.linspace(0.0, 5.0, 51), u={"u_V": 1.0})
    stepped = simulate(eqs, np.linspace(0.0, 5.0, 51), u={"u_V": 1.0}, method="midpoint", max_step=1e-3)
    np.testing.assert_allclose(stepped.y, exact.y, rtol=0, atol=1e-5)


def test_linear_system_and_bad_arguments() -> None:
    eqs = derive_equations(lc())
    system = eqs.linearize()
    result = simulate(system, 2 * math.pi, x0=[1.0, 0.0], method="midpoint", max_step=2 * math.pi / 20)
    assert result.method == "midpoint" and abs(_energy(result.x[:, -1]) - 0.5) < 1e-14
    with pytest.raises(ParameterError, match="midpoint"):
        simulate(eqs, 1.0, method="Midpoint")
    with pytest.raises(ParameterError, match="max_step"):
        simulate(eqs, 1.0, method="midpoint", max_step=-1.0)


def test_time_varying_input_uses_the_midpoint_of_each_step() -> None:
    # dq/dt = u(t) through a flow source into C: the midpoint rule integrates u at t_n + h/2,
    # exact for a linear u: q(T) = T^2 / 2 for u = t.
    bg = BondGraph("integrator").add("S", "Sf", input="u").add("C1", "C", value=1.0)
    bg.connect("S", "C1")
    eqs = derive_equations(bg)
    result = simulate(eqs, 2.0, u={"u": "t"}, method="midpoint", max_step=0.1)
    np.testing.assert_allclose(result["C1.q"], result.t**2 / 2, rtol=0, atol=1e-12)
    reference = solve_ivp(lambda t, x: [t], (0.0, 2.0), [0.0], rtol=1e-12)
    assert abs(reference.y[0, -1] - result["C1.q"][-1]) < 1e-9
