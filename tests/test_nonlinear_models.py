"""The nonlinear example models: pendulum, cubic spring, tilt mechanism with load angle."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import sympy
from scipy.special import ellipk

from bondgraph import StateEquations, derive_equations, load
from bondgraph.errors import BondGraphError
from bondgraph.io import load_expected
from bondgraph.numeric import parameter_values
from bondgraph.simulation import find_equilibrium, simulate, step_response

MODELS = Path(__file__).resolve().parent.parent / "models"
G, M, L = 9.81, 1.0, 1.0          # pendulum: gravity, mass, length
K, K3, B, MASS = 4.0, 1.0, 0.2, 1.0   # spring: k, k3, damping, mass


@pytest.fixture(scope="module")
def pendulum() -> StateEquations:
    return derive_equations(load(MODELS / "pendulum.yaml"))


@pytest.fixture(scope="module")
def spring() -> StateEquations:
    return derive_equations(load(MODELS / "nonlinear_spring.yaml"))


def crossing_times(times: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Times where ``values`` changes sign, by linear interpolation between samples."""
    index = np.nonzero(np.sign(values[:-1]) * np.sign(values[1:]) < 0)[0]
    t0, t1, v0, v1 = times[index], times[index + 1], values[index], values[index + 1]
    return t0 - v0 * (t1 - t0) / (v1 - v0)


def period(eqs: StateEquations, theta0: float, periods: int = 3, dt: float = 2e-3) -> float:
    span = periods * 2.4
    times = np.arange(0.0, span + dt / 2, dt)
    result = simulate(eqs, times, x0={"theta": theta0}, rtol=1e-10, atol=1e-13)
    crossings = crossing_times(times, result["theta"])
    return float(2 * (crossings[-1] - crossings[0]) / (len(crossings) - 1))


# -- pendulum -----------------------------------------------------------------------
def test_pendulum_structure(pendulum: StateEquations) -> None:
    assert pendulum.states == ("Jp.p", "theta")
    assert pendulum.inputs == ()
    assert pendulum.outputs == ("theta", "Jp.f")
    p, theta = pendulum.state_symbols
    values = parameter_values(pendulum)
    rhs = [sympy.simplify(e.xreplace(values)) for e in pendulum.rhs]
    # dp/dt = -m g l sin(theta), d(theta)/dt = p/(m l^2), by hand
    assert sympy.simplify(rhs[0] - (-M * G * L * sympy.sin(theta))) == 0
    assert sympy.simplify(rhs[1] - p / (M * L**2)) == 0


def test_pendulum_small_angle_period(pendulum: StateEquations) -> None:
    expected = 2 * math.pi * math.sqrt(L / G)
    assert expected == pytest.approx(2.00607, abs=1e-5)
    assert period(pendulum, 0.01) == pytest.approx(expected, rel=1e-4)


def test_pendulum_large_angle_period(pendulum: StateEquations) -> None:
    theta0 = math.pi / 2
    expected = 4 * math.sqrt(L / G) * float(ellipk(math.sin(theta0 / 2) ** 2))
    assert expected == pytest.approx(2.3678, abs=1e-4)
    assert period(pendulum, theta0) == pytest.approx(expected, rel=1e-4)


@pytest.mark.parametrize(("theta", "sign"), [(0.0, -1.0), (math.pi, 1.0)])
def test_pendulum_linearization(pendulum: StateEquations, theta: float, sign: float) -> None:
    # d(-m g l sin theta)/d theta = -m g l cos theta: -9.81 hanging, +9.81 inverted.
    system = pendulum.linearize(at={"theta": theta})
    np.testing.assert_allclose(system.A, [[0.0, sign * M * G * L], [1 / (M * L**2), 0.0]], atol=1e-12)
    eigenvalues = np.sort_complex(system.eigenvalues())
    root = math.sqrt(G / L)
    if sign < 0:
        np.testing.assert_allclose(eigenvalues, [-1j * root, 1j * root], atol=1e-9)
    else:
        np.testing.assert_allclose(eigenvalues, [-root, root], atol=1e-9)
    assert root == pytest.approx(3.1321, abs=1e-4)


def test_pendulum_expected_block(pendulum: StateEquations) -> None:
    expected = load_expected(MODELS / "pendulum.yaml")
    assert expected is not None
    assert list(pendulum.states) == expected["states"]
    system = pendulum.linearize(at=expected["at"])
    np.testing.assert_allclose(system.A, expected["A"], atol=1e-12)
    assert system.B.shape == np.array(expected["B"]).shape == (2, 0)
    wanted = [complex(re, im) for re, im in expected["eigenvalues"]]
    found = np.sort_complex(system.eigenvalues())
    np.testing.assert_allclose(found, np.sort_complex(np.array(wanted)), atol=1e-8)


@pytest.mark.slow
def test_pendulum_conserves_energy(pendulum: StateEquations) -> None:
    theta0 = 1.0
    span = 20 * 4 * math.sqrt(L / G) * float(ellipk(math.sin(theta0 / 2) ** 2))
    times = np.linspace(0.0, span, 2001)
    result = simulate(pendulum, times, x0={"theta": theta0}, rtol=1e-10, atol=1e-12)
    energy = result["Jp.p"] ** 2 / (2 * M * L**2) - M * G * L * np.cos(result["theta"])
    start = -M * G * L * math.cos(theta0)
    assert np.max(np.abs(energy - start)) / abs(start) < 1e-6
    np.testing.assert_allclose(result["Jp.f"], result["Jp.p"] / (M * L**2), atol=1e-12)


def test_pendulum_equilibria(pendulum: StateEquations) -> None:
    hanging = find_equilibrium(pendulum, guess={"theta": 0.3})
    assert hanging["theta"] == pytest.approx(0.0, abs=1e-10)
    assert hanging["Jp.p"] == pytest.approx(0.0, abs=1e-10)
    inverted = find_equilibrium(pendulum, guess={"theta": 2.9})
    assert inverted["theta"] == pytest.approx(math.pi, abs=1e-10)


# -- cubic spring ---------------------------------------------------------------------
def test_spring_structure(spring: StateEquations) -> None:
    assert spring.states == ("M.p", "K.q")
    assert spring.inputs == ("F",)


def test_spring_expected_block(spring: StateEquations) -> None:
    expected = load_expected(MODELS / "nonlinear_spring.yaml")
    assert expected is not None
    assert list(spring.states) == expected["states"]
    assert list(spring.inputs) == expected["inputs"]
    system = spring.linearize(at=expected["at"])
    np.testing.assert_allclose(system.A, expected["A"], atol=1e-12)
    np.testing.assert_allclose(system.B, expected["B"], atol=1e-12)
    for case in expected["transfer_functions"]:
        row, column = system.outputs.index(case["output"]), system.inputs.index(case["input"])
        for s in (0.3 + 1j, -1.5 + 2j, 4j):
            resolvent = np.linalg.solve(s * np.eye(2) - system.A, system.B[:, column])
            found = system.C[row] @ resolvent + system.D[row, column]
            want = np.polyval(case["num"], s) / np.polyval(case["den"], s)
            assert complex(found) == pytest.approx(want, rel=1e-10)


@pytest.mark.parametrize("q0", [0.0, 0.5, -1.0, 2.0])
def test_spring_tangent_stiffness(spring: StateEquations, q0: float) -> None:
    # dp/dt = F - (k q + k3 q^3) - b p/m, dq/dt = p/m: A[p, q] = -(k + 3 k3 q0^2).
    system = spring.linearize(at={"K.q": q0})
    np.testing.assert_allclose(system.A, [[-B / MASS, -(K + 3 * K3 * q0**2)], [1 / MASS, 0.0]], atol=1e-12)
    np.testing.assert_allclose(system.B, [[1.0], [0.0]], atol=1e-12)


def test_spring_lambdified_rhs_equals_the_symbolic_one(spring: StateEquations) -> None:
    model = spring.numeric()
    values = parameter_values(spring)
    rhs = spring.rhs.xreplace(values)
    p, q = spring.state_symbols
    (force,) = spring.input_symbols
    rng = np.random.default_rng(7)
    for _ in range(20):
        pv, qv, fv = rng.uniform(-3, 3, size=3)
        symbolic = np.array([float(e) for e in rhs.xreplace({p: pv, q: qv, force: fv})])
        numeric = model.rhs(0.0, np.array([pv, qv]), np.array([fv]))
        np.testing.assert_allclose(numeric, symbolic, rtol=1e-12, atol=1e-12)
        by_hand = [fv - (K * qv + K3 * qv**3) - B * pv / MASS, pv / MASS]
        np.testing.assert_allclose(numeric, by_hand, rtol=1e-12, atol=1e-12)
        jacobian = [[-B / MASS, -(K + 3 * K3 * qv**2)], [1 / MASS, 0.0]]
        np.testing.assert_allclose(model.jacobian(0.0, np.array([pv, qv]), np.array([fv])), jacobian,
                                   rtol=1e-12, atol=1e-12)


def test_spring_equilibrium_under_a_constant_force(spring: StateEquations) -> None:
    roots = np.roots([K3, 0.0, K, -5.0])
    (q_star,) = [r.real for r in roots if abs(r.imag) < 1e-9]
    found = find_equilibrium(spring, {"F": 5.0})
    assert found["K.q"] == pytest.approx(q_star, rel=1e-12)
    assert found["M.p"] == pytest.approx(0.0, abs=1e-12)
    assert q_star == pytest.approx(1.0, rel=1e-12)


@pytest.mark.slow
def test_spring_settles_to_the_equilibrium(spring: StateEquations) -> None:
    # Damping b/(2m) = 0.1 1/s: after 150 s the transient is below exp(-15).
    result = step_response(spring, "F", 150.0, amplitude=5.0, t_eval=[150.0], rtol=1e-7)
    assert result["K.q"][-1] == pytest.approx(1.0, abs=1e-5)
    assert result["K.e"][-1] == pytest.approx(5.0, abs=1e-4)


# -- tilt mechanism with the load angle ------------------------------------------------
def tilt_steady_speed(voltage: float) -> float:
    """Load speed at rest after a constant voltage, from the steady-state balances by hand.

    Armature: E = R3 i + K w_m. Motor shaft: K i = R9 w_m + tau (m1 = 1).
    Belt 0-junction: tau = m2 R16 w_l, and w_l = m2 (w_m - tau/R12).
    """
    r3, k, r9, r12, m2, r16 = 17.0, 0.0436, 1.4e-6, 0.002, 0.02778, 0.00305
    ratio = m2 / (1 + m2**2 * r16 / r12)            # w_l = ratio * w_m
    load = r9 + m2 * r16 * ratio                     # torque per unit motor speed
    motor_speed = voltage * k / (r3 * load + k**2)  # from E = R3 (load w_m)/K + K w_m
    return ratio * motor_speed


def test_tilt_position_linearization() -> None:
    eqs = derive_equations(load(MODELS / "tilt_mechanism_position.yaml"))
    assert eqs.states == ("I2.p", "I8.p", "I15.p", "theta_o")
    assert eqs.outputs == ("theta_o", "I15.f")
    system = eqs.linearize()
    # d(theta_o)/dt = I15.p/I15, and no rate depends on theta_o.
    np.testing.assert_allclose(system.A[3], [0.0, 0.0, 1 / 0.0056, 0.0], rtol=1e-12)
    np.testing.assert_allclose(system.A[:, 3], 0.0)
    eigenvalues = system.eigenvalues()
    assert np.sum(np.abs(eigenvalues) < 1e-9) == 1     # the free load angle


def test_tilt_position_integrates_the_load_speed() -> None:
    eqs = derive_equations(load(MODELS / "tilt_mechanism_position.yaml"))
    times = np.linspace(0.0, 2.0, 4001)
    result = step_response(eqs, "E", times)
    assert result.method == "control"  # linear, with a constant input: the exact response
    speed = tilt_steady_speed(1.0)
    assert result["I15.f"][-1] == pytest.approx(speed, rel=1e-6)
    speeds = result["I15.f"]
    integral = np.concatenate([[0.0], np.cumsum(np.diff(times) * (speeds[1:] + speeds[:-1]) / 2)])
    np.testing.assert_allclose(result["theta_o"], integral, atol=1e-6 * result["theta_o"][-1])
    slope = (result["theta_o"][-1] - result["theta_o"][-101]) / (times[-1] - times[-101])
    assert slope == pytest.approx(speed, rel=1e-6)


def test_tilt_position_has_no_equilibrium_under_a_voltage() -> None:
    eqs = derive_equations(load(MODELS / "tilt_mechanism_position.yaml"))
    with pytest.raises(BondGraphError, match="theta_o"):
        find_equilibrium(eqs, {"E": 1.0})
    assert find_equilibrium(eqs, {"E": 0.0}, guess={"theta_o": 0.7})["theta_o"] == 0.7
