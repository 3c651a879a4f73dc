"""The exact response of a linear system, one rule for simulation, studies, sensitivities and step grids.

The reference is written here: the matrix exponential of the augmented
matrix ``[[A t, B u t], [0, 0]]`` (scipy's, not the package's), with the
matrices of the model written by hand from its bond graph.
"""

from __future__ import annotations

import control
import numpy as np
import pytest
from scipy.linalg import expm

import bondgraph as bgt
from bondgraph.analysis.timegrid import _modes
from bondgraph.numeric.exact import hold_matrices, linear_response
from bondgraph.studies import sweep
from bondgraph.studies.sensitivities import _linear_value, compile_sensitivities

RNG = np.random.default_rng(2026)
VALUES = {name: float(RNG.uniform(0.5, 2.0)) for name in ("m1", "k1", "m2", "k2", "r1", "r2")}
U = 1.7  # the held input
X0 = np.array([0.3, -0.2, 0.1, 0.4])
TIMES = np.linspace(0.0, 3.0, 31)


def chain() -> bgt.BondGraph:
    """A force on mass 1 (with damper r1), a spring k1 to mass 2 (with damper r2) on a spring k2 to ground."""
    v = VALUES
    bg = bgt.BondGraph("chain").add("F", "Se", input="u").add("J1", "1").add("J0", "0").add("J2", "1")
    bg.add("I1", "I", value=v["m1"]).add("R1", "R", value=v["r1"]).add("C1", "C", value=1.0 / v["k1"])
    bg.add("I2", "I", value=v["m2"]).add("R2", "R", value=v["r2"]).add("C2", "C", value=1.0 / v["k2"])
    for tail, head in [("F", "J1"), ("J1", "I1"), ("J1", "R1"), ("J1", "J0"), ("J0", "C1"), ("J0", "J2"),
                       ("J2", "I2"), ("J2", "R2"), ("J2", "C2")]:
        bg.connect(tail, head)
    return bg


def by_hand() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A, B and the row of I2.f for the states (I1.p, C1.q, I2.p, C2.q), from the junction equations."""
    v = VALUES
    m1, m2, r1, r2, k1, k2 = v["m1"], v["m2"], v["r1"], v["r2"], v["k1"], v["k2"]
    a = np.array([
        [-r1 / m1, -k1, 0.0, 0.0],        # dp1/dt = u - r1 p1/m1 - k1 q1
        [1.0 / m1, 0.0, -1.0 / m2, 0.0],  # dq1/dt = p1/m1 - p2/m2
        [0.0, k1, -r2 / m2, -k2],         # dp2/dt = k1 q1 - r2 p2/m2 - k2 q2
        [0.0, 0.0, 1.0 / m2, 0.0],        # dq2/dt = p2/m2
    ])
    b = np.array([[1.0], [0.0], [0.0], [0.0]])
    c = np.array([[0.0, 0.0, 1.0 / m2, 0.0]])
    return a, b, c


def reference(x0: np.ndarray, u: float, times: np.ndarray) -> np.ndarray:
    """The states at ``times`` (one column each), by scipy's exponential of the augmented matrix."""
    a, b, _ = by_hand()
    n = a.shape[0]
    block = np.zeros((n + 1, n + 1))
    block[:n, :n], block[:n, n] = a, b[:, 0] * u
    return np.array([(expm(block * t) @ np.append(x0, 1.0))[:n] for t in times]).T


@pytest.fixture(scope="module")
def eqs() -> bgt.StateEquations:
    found = bgt.derive_equations(chain(), outputs=["I2.f"])
    assert found.states == ("I1.p", "C1.q", "I2.p", "C2.q")
    a, b, c = by_hand()
    lin = found.linearize()
    np.testing.assert_allclose(lin.A, a, rtol=1e-12, atol=1e-12)  # the model is the one written by hand
    np.testing.assert_allclose(lin.B, b, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(lin.C, c, rtol=1e-12, atol=1e-12)
    return found


def test_the_model_is_stable() -> None:
    assert np.max(np.linalg.eigvals(by_hand()[0]).real) < 0.0


def test_simulate_gives_the_exact_response(eqs: bgt.StateEquations) -> None:
    result = bgt.simulate(eqs, TIMES, dict(zip(eqs.states, X0)), {"u": U})
    assert result.method == "control"
    np.testing.assert_allclose(result.x, reference(X0, U, TIMES), rtol=1e-11, atol=1e-12)


@pytest.mark.slow
def test_a_sweep_gives_the_exact_response(eqs: bgt.StateEquations) -> None:
    ds = sweep(eqs, {"R1": [VALUES["r1"]]}, TIMES, {"u": U}, x0=dict(zip(eqs.states, X0)), outputs=["I2.f"],
               executor="serial")
    _, _, c = by_hand()
    expected = (c @ reference(X0, U, TIMES))[0]
    np.testing.assert_allclose(np.asarray(ds["I2.f"]).reshape(-1), expected, rtol=1e-11, atol=1e-12)


def test_the_sensitivity_studies_give_the_exact_response(eqs: bgt.StateEquations) -> None:
    compiled = compile_sensitivities(eqs, ["R1"], outputs=["I2.f"])
    end = float(TIMES[-1])
    value = _linear_value(compiled, compiled.nominal, end, X0, np.array([U]))
    _, _, c = by_hand()
    assert value == pytest.approx(float((c @ reference(X0, U, [end]))[0, 0]), rel=1e-11, abs=1e-12)


def test_the_step_grid_reads_the_exact_step_response() -> None:
    a, b, c = by_hand()
    lam, weights, final = _modes(control.ss(a, b, c, np.zeros((1, 1))))
    step = final + np.real(np.exp(np.outer(TIMES, lam)) @ weights)
    np.testing.assert_allclose(step, (c @ reference(np.zeros(4), 1.0, TIMES))[0], rtol=1e-10, atol=1e-12)


def test_inputs_between_report_times_are_linear_as_scipy_discretizes_them() -> None:
    """A ramp u = t is exact; with the input held, the hold matrices are scipy.signal's zero-order hold."""
    from scipy.signal import cont2discrete

    a, b, c = by_hand()
    h = 0.1
    ad, bd, *_ = cont2discrete((a, b, c, np.zeros((1, 1))), h, method="zoh")
    mine, b0, b1 = hold_matrices(a[None], b[None], np.array([h]))
    np.testing.assert_allclose(mine[0], ad, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(b0[0] + b1[0], bd, rtol=1e-12, atol=1e-14)

    n = a.shape[0]  # the ramp by the augmented state [x; u; du/dt]: exact
    block = np.zeros((n + 2, n + 2))
    block[:n, :n], block[:n, n], block[n, n + 1] = a, b[:, 0], 1.0
    expected = np.array([(expm(block * t) @ np.concatenate([X0, [0.0, 1.0]]))[:n] for t in TIMES]).T
    found = linear_response(a[None], b[None], X0, TIMES, TIMES[None, :])[0]
    np.testing.assert_allclose(found, expected, rtol=1e-11, atol=1e-12)
