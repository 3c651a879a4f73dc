# (A, G, K, T, L, R, ...: the names the formulas give them.)
"""Tests of bondgraph.analysis against values derived by hand or from closed-form formulas."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import control
import numpy as np
import pytest
import sympy
from scipy.optimize import brentq

import bondgraph as bgt
from bondgraph import analysis
from bondgraph.errors import BondGraphError, ModelError, ParameterError
from bondgraph.linear import LinearSystem
from bondgraph.tilt import comparison_table, relative_error

MODELS = Path(__file__).resolve().parent.parent / "models"
POINTS = (0.5 + 1.0j, -0.3 + 2.0j, 3.0 - 0.7j)  # complex test points, away from poles
s = analysis.s


def equations(model: str, outputs: list[str] | None = None) -> bgt.StateEquations:
    return bgt.derive_equations(bgt.load(MODELS / f"{model}.yaml"), outputs=outputs)


def symbols(eqs: bgt.StateEquations) -> dict[str, sympy.Symbol]:
    """The model's own parameter symbols, by name."""
    return {symbol.name: symbol for symbol in eqs.parameters}


def second_order(zeta: float, wn: float) -> control.TransferFunction:
    return control.tf([wn**2], [1.0, 2.0 * zeta * wn, wn**2])


def same(a: sympy.Expr, b: sympy.Expr) -> bool:
    return sympy.simplify(a - b) == 0


# -- step metrics -------------------------------------------------------------------------------------

FINE = np.linspace(0.0, 10.0, 20001)  # dt = 5e-4 s


@pytest.mark.parametrize("zeta", [0.3, 0.5, 0.7])
def test_step_metrics_of_standard_second_order_match_formulas(zeta: float) -> None:
    wn = 2.0
    m = analysis.step_metrics(second_order(zeta, wn), timepts=FINE)
    root = math.sqrt(1.0 - zeta**2)
    overshoot = 100.0 * math.exp(-zeta * math.pi / root)
    peak_time = math.pi / (wn * root)
    assert m.overshoot == pytest.approx(overshoot, rel=1e-3)
    assert m.peak_time == pytest.approx(peak_time, rel=1e-3)
    assert m.steady_state == pytest.approx(1.0, rel=1e-12)
    assert m.peak == pytest.approx(1.0 + overshoot / 100.0, rel=1e-4)
    assert m.undershoot == pytest.approx(0.0, abs=1e-12)
    assert m.settling_band == 0.02
    # the error stays under its envelope exp(-zeta wn t)/sqrt(1 - zeta^2): settled by then
    envelope = math.log(1.0 / (0.02 * root)) / (zeta * wn)
    assert m.peak_time < m.settling_time <= envelope + 1e-3


@pytest.mark.parametrize("zeta", [0.3, 0.5, 0.7])
def test_step_metrics_agree_with_control_step_info(zeta: float) -> None:
    system = second_order(zeta, 3.0)
    m = analysis.step_metrics(system, timepts=FINE[:8001])
    info = control.step_info(system, T=FINE[:8001])
    assert m.settling_time == info["SettlingTime"]
    assert m.rise_time == info["RiseTime"]
    assert m.overshoot == info["Overshoot"]
    assert m.peak_time == info["PeakTime"]
    assert m.settling_min == info["SettlingMin"]
    assert m.settling_max == info["SettlingMax"]


@pytest.mark.slow
def test_five_percent_band_settles_sooner_than_two_percent() -> None:
    system = second_order(0.5, 2.0)
    two = analysis.step_metrics(system, timepts=FINE)
    five = analysis.step_metrics(system, timepts=FINE, settling=0.05)
    assert five.settling_band == 0.05
    assert five.settling_time < two.settling_time
    info = control.step_info(system, T=FINE, SettlingTimeThreshold=0.05)
    assert five.settling_time == info["SettlingTime"]


@pytest.mark.slow
def test_rise_limits_are_passed_on() -> None:
    # first order 1/(s + 1): y = 1 - exp(-t), 10-90 % rise ln 9, 5-95 % rise ln 19 (to 2 dt)
    system = control.tf([1.0], [1.0, 1.0])
    assert analysis.step_metrics(system, timepts=FINE).rise_time == pytest.approx(math.log(9.0), abs=1.1e-3)
    wide = analysis.step_metrics(system, timepts=FINE, rise=(0.05, 0.95))
    assert wide.rise_time == pytest.approx(math.log(19.0), abs=1.1e-3)


def test_step_metrics_of_the_rlc_model() -> None:
    # C1.e / u_V = 20 / (s^2 + 4 s + 20): zeta = 2/sqrt(20), omega_n = sqrt(20)
    eqs = equations("rlc_series")
    zeta, wn = 2.0 / math.sqrt(20.0), math.sqrt(20.0)
    root = math.sqrt(1.0 - zeta**2)
    for system in (eqs, eqs.linearize()):
        m = analysis.step_metrics(system, output="C1.e", timepts=FINE[:8001])
        assert m.overshoot == pytest.approx(100.0 * math.exp(-zeta * math.pi / root), rel=1e-3)
        assert m.peak_time == pytest.approx(math.pi / 4.0, rel=1e-3)
        assert m.steady_state == pytest.approx(1.0)
        assert wn * root == pytest.approx(4.0)


def test_step_metrics_refuse_systems_without_steady_state() -> None:
    with pytest.raises(BondGraphError, match="stable"):
        analysis.step_metrics(control.tf([1.0], [1.0, 2.0, 0.0]))  # integrator
    with pytest.raises(BondGraphError, match="stable"):
        analysis.step_metrics(control.tf([1.0], [1.0, -1.0]))
    with pytest.raises(BondGraphError, match="settling band"):
        analysis.step_metrics(control.tf([1.0], [1.0, 1.0]), settling=2.0)
    with pytest.raises(BondGraphError, match="rise limits"):
        analysis.step_metrics(control.tf([1.0], [1.0, 1.0]), rise=(0.9, 0.1))
    with pytest.raises(BondGraphError, match="longer timepts"):
        analysis.step_metrics(control.tf([1.0], [1.0, 1.0]), timepts=np.linspace(0.0, 0.5, 11))


# -- stability ----------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("A", "expected", "stable"),
    [
        ([[-1.0, 0.0], [0.0, -3.0]], "stable node", True),
        ([[0.0, 1.0], [-2.0, -3.0]], "stable node", True),  # -1, -2
        ([[1.0, 0.0], [0.0, 2.0]], "unstable node", False),
        ([[1.0, 0.0], [0.0, -1.0]], "saddle", False),
        ([[0.0, 1.0], [1.0, 0.0]], "saddle", False),  # +1, -1
        ([[-1.0, 2.0], [-2.0, -1.0]], "stable focus", True),
        ([[1.0, 2.0], [-2.0, 1.0]], "unstable focus", False),
        ([[0.0, 1.0], [-1.0, 0.0]], "centre", False),
        ([[0.0, 0.0], [0.0, -1.0]], "degenerate", False),
    ],
)
def test_stability_classes_of_two_by_two_matrices(A: list[list[float]], expected: str, stable: bool) -> None:
    result = analysis.stability(np.array(A))
    assert result.classification == expected
    assert result.stable is stable


@pytest.mark.parametrize(
    ("A", "expected"),
    [
        (np.diag([-1.0, -2.0, -3.0]), "stable node"),
        (np.diag([1.0, 2.0, 3.0]), "unstable"),
        (np.diag([1.0, -1.0, -2.0]), "saddle"),
        (np.diag([0.0, -1.0, -2.0]), "marginally stable"),
        ([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]], "marginally stable"),
        ([[0.0, 1.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, -1.0]], "unstable"),  # double integrator
        ([[-1.0, 5.0, 0.0], [-5.0, -1.0, 0.0], [0.0, 0.0, -2.0]], "stable focus"),
    ],
)
def test_stability_classes_of_larger_matrices(A: np.ndarray, expected: str) -> None:
    assert analysis.stability(np.array(A)).classification == expected


def block(pairs: list[complex], reals: list[float]) -> np.ndarray:
    """A real matrix with eigenvalues a +- b i (one per pair) and the given reals."""
    blocks = [np.array([[z.real, z.imag], [-z.imag, z.real]]) for z in pairs]
    blocks += [np.array([[r]]) for r in reals]
    n = sum(b.shape[0] for b in blocks)
    A = np.zeros((n, n))
    k = 0
    for b in blocks:
        size = b.shape[0]
        A[k : k + size, k : k + size] = b
        k += size
    return A


def test_stability_of_the_paper_examples() -> None:
    focus = analysis.stability(block([-1731.09 + 621.59j], [-70.19]))
    assert focus.classification == "stable focus"
    assert focus.stable
    assert focus.dominant == pytest.approx((-70.19,))
    node = analysis.stability(np.diag([-1818.07, -5.26]))
    assert node.classification == "stable node"
    assert node.dominant == pytest.approx((-5.26,))


def test_stability_of_the_rlc_model() -> None:
    result = analysis.stability(equations("rlc_series"))
    assert result.classification == "stable focus"
    assert result.stable
    assert result.eigenvalues == pytest.approx([-2.0 - 4.0j, -2.0 + 4.0j])
    assert result.dominant == pytest.approx((-2.0 - 4.0j, -2.0 + 4.0j))
    assert result.damping_ratios == pytest.approx([2.0 / math.sqrt(20.0)] * 2)
    assert result.natural_frequencies == pytest.approx([math.sqrt(20.0)] * 2)


def test_stability_damping_of_real_and_zero_eigenvalues() -> None:
    result = analysis.stability(np.diag([0.0, -1.0, 3.0]))
    assert result.eigenvalues.real.tolist() == [-1.0, 0.0, 3.0]
    assert result.damping_ratios[0] == 1.0 and result.damping_ratios[2] == -1.0
    assert math.isnan(result.damping_ratios[1])
    assert result.natural_frequencies.tolist() == [1.0, 0.0, 3.0]
    assert result.dominant == (3.0 + 0.0j,)


def test_stability_accepts_control_systems_and_no_states() -> None:
    A = [[0.0, 1.0], [-20.0, -4.0]]
    state_space = control.ss(A, [[0.0], [1.0]], [[1.0, 0.0]], [[0.0]])
    for system in (state_space, control.tf([20.0], [1.0, 4.0, 20.0])):
        result = analysis.stability(system)
        assert result.classification == "stable focus"
        assert result.eigenvalues == pytest.approx([-2.0 - 4.0j, -2.0 + 4.0j])
    empty = analysis.stability(np.zeros((0, 0)))
    assert empty.classification == "static" and empty.stable
    with pytest.raises(ModelError, match="square"):
        analysis.stability(np.zeros((2, 3)))


def test_tilt_conventional_poles_as_in_the_paper() -> None:
    result = analysis.stability(equations("tilt_conventional"))
    assert result.classification == "stable node"
    # to the digits the paper prints (section 2.2)
    assert np.round(result.eigenvalues.real, 4).tolist() == [-1818.0676, -5.2566]
    assert np.all(result.eigenvalues.imag == 0.0)
    poles = analysis.pole_zero(equations("tilt_conventional")).poles
    assert np.round(poles.real, 4).tolist() == [-1818.0676, -5.2566]


# -- transfer functions -------------------------------------------------------------------------------


def test_symbolic_transfer_functions_of_the_rlc_model() -> None:
    eqs = equations("rlc_series")
    p = symbols(eqs)
    L1, C1, R1 = p["L1"], p["C1"], p["R1"]
    current = analysis.symbolic_transfer_function(eqs, "u_V", "L1.f")
    assert same(current, C1 * s / (L1 * C1 * s**2 + R1 * C1 * s + 1))
    voltage = analysis.symbolic_transfer_function(eqs, "u_V", "C1.e")
    assert same(voltage, 1 / (L1 * C1 * s**2 + R1 * C1 * s + 1))
    assert current.free_symbols == {s, L1, C1, R1}


def test_symbolic_transfer_function_with_values() -> None:
    eqs = equations("rlc_series")
    G = analysis.symbolic_transfer_function(eqs, "u_V", "L1.f", values=True)
    assert G.free_symbols == {s}
    for z in POINTS:
        assert complex(G.subs(s, z)) == pytest.approx(2 * z / (z**2 + 4 * z + 20), rel=1e-12)
    halved = analysis.symbolic_transfer_function(eqs, "u_V", "C1.e", values={"C1": 0.05})
    for z in POINTS:  # 1 / (L C s^2 + R C s + 1) with L = 0.5, C = 0.05, R = 2
        assert complex(halved.subs(s, z)) == pytest.approx(1 / (0.025 * z**2 + 0.1 * z + 1), rel=1e-12)


def test_symbolic_transfer_function_of_the_dc_motor() -> None:
    eqs = equations("dc_motor")
    p = symbols(eqs)
    K, La, Ra, Jr, bm = p["GY1"], p["La"], p["Ra"], p["Jr"], p["bm"]
    denominator = (La * s + Ra) * (Jr * s + bm) + K**2
    speed = analysis.symbolic_transfer_function(eqs, "u_V", "Jr.f")
    assert same(speed, K / denominator)
    # the load torque's half-arrow points into its source: it brakes the shaft
    load = analysis.symbolic_transfer_function(eqs, "u_TL", "Jr.f")
    assert same(load, -(La * s + Ra) / denominator)


def test_symbolic_transfer_function_of_tilt_conventional_is_equation_4() -> None:
    eqs = equations("tilt_conventional")
    p = symbols(eqs)
    L, R, Kt, Je, fv, N = (p[name] for name in ("L", "R", "Kt", "Je", "fv", "N"))
    Ke = Kt  # one gyrator: the torque and back-emf constants are the same
    equation_4 = (1 / N) * Kt / ((L * s + R) * (Je * s + fv) + Kt * Ke)
    G = analysis.symbolic_transfer_function(eqs, "E", "wo.f")
    assert sympy.simplify(G - equation_4) == 0


def test_symbolic_transfer_function_with_an_input_derivative() -> None:
    # an Se on a 0-junction with C and R: the C is dependent, i = C du/dt + u/R
    bg = bgt.loads(
        """
elements:
  - {name: V, type: Se, input: u}
  - {name: J, type: "0"}
  - {name: C1, type: C, value: 0.5}
  - {name: R1, type: R, value: 2.0}
bonds: [[V, J], [J, C1], [J, R1]]
outputs: [V.f]
"""
    )
    eqs = bgt.derive_equations(bg)
    p = symbols(eqs)
    assert same(analysis.symbolic_transfer_function(eqs), p["C1"] * s + 1 / p["R1"])
    G = analysis.transfer_function(eqs)
    for z in POINTS:
        assert complex(G(z)) == pytest.approx(0.5 * z + 0.5, rel=1e-12)


def test_symbolic_transfer_function_errors() -> None:
    eqs = equations("dc_motor")
    with pytest.raises(ModelError, match="u_V, u_TL"):
        analysis.symbolic_transfer_function(eqs, output="Jr.f")
    with pytest.raises(ModelError, match=r"expected one of Jr\.f, La\.f"):
        analysis.symbolic_transfer_function(eqs, "u_V", "nope")
    nonlinear = bgt.loads(
        """
elements:
  - {name: F, type: Se, input: u}
  - {name: J, type: "1"}
  - {name: m, type: I, value: 1.0}
  - {name: k, type: C, law: "a*q + b*q**3", params: {a: 4.0, b: 1.0}}
bonds: [[F, J], [J, m], [J, k]]
outputs: [m.f]
"""
    )
    with pytest.raises(ModelError, match="linear"):
        analysis.symbolic_transfer_function(bgt.derive_equations(nonlinear))
    symbolic = bgt.loads(
        """
parameters: {c: null}
elements:
  - {name: V, type: Se, input: u}
  - {name: J, type: "1"}
  - {name: R, type: R, value: c}
  - {name: L, type: I, value: 1.0}
bonds: [[V, J], [J, R], [J, L]]
outputs: [L.f]
"""
    )
    eqs = bgt.derive_equations(symbolic)
    assert same(analysis.symbolic_transfer_function(eqs), 1 / (symbols(eqs)["L"] * s + symbols(eqs)["c"]))
    with pytest.raises(ParameterError, match="c"):
        analysis.symbolic_transfer_function(eqs, values=True)


def test_numeric_transfer_function_of_the_rlc_model() -> None:
    eqs = equations("rlc_series")
    for system in (eqs, eqs.linearize()):
        current = analysis.transfer_function(system, "u_V", "L1.f")
        voltage = analysis.transfer_function(system, output="C1.e")
        assert isinstance(current, control.TransferFunction)
        for z in POINTS:
            assert complex(current(z)) == pytest.approx(2 * z / (z**2 + 4 * z + 20), rel=1e-12)
            assert complex(voltage(z)) == pytest.approx(20 / (z**2 + 4 * z + 20), rel=1e-12)


def test_numeric_transfer_function_of_the_dc_motor_load_input() -> None:
    # speed / T_L = -(L s + R) / ((L s + R)(J s + b) + K^2), L = 0.5, R = 1, J = 0.01, b = 0.1, K = 0.01
    G = analysis.transfer_function(equations("dc_motor"), "u_TL", "Jr.f")
    for z in POINTS:
        expected = -(0.5 * z + 1) / ((0.5 * z + 1) * (0.01 * z + 0.1) + 1e-4)
        assert complex(G(z)) == pytest.approx(expected, rel=1e-10)


def test_transfer_function_minimal_cancels_a_hidden_mode() -> None:
    # the mode at -2 is not excited by u: (s + 2) / ((s + 1)(s + 2)) -> 1 / (s + 1)
    lin = LinearSystem(np.diag([-1.0, -2.0]), np.array([[1.0], [0.0]]), np.array([[1.0, 1.0]]),
                       np.zeros((1, 1)), ("x1", "x2"), ("u",), ("y",))
    full = analysis.transfer_function(lin)
    small = analysis.transfer_function(lin, minimal=True)
    assert len(full.den[0][0]) == 3
    assert len(small.den[0][0]) == 2
    for z in POINTS:
        assert complex(small(z)) == pytest.approx(1 / (z + 1), rel=1e-10)


def test_transfer_function_channels_of_control_systems() -> None:
    mimo = control.ss(np.diag([-1.0, -3.0]), np.eye(2), np.eye(2), np.zeros((2, 2)),
                      inputs=["a", "b"], outputs=["x", "y"])
    G = analysis.transfer_function(mimo, "b", "y")
    assert complex(G(1j)) == pytest.approx(1 / (1j + 3), rel=1e-12)
    assert complex(analysis.transfer_function(mimo, 0, 0)(1j)) == pytest.approx(1 / (1j + 1), rel=1e-12)
    with pytest.raises(ModelError, match="2 inputs"):
        analysis.transfer_function(mimo)
    with pytest.raises(ModelError, match="expected one of a, b"):
        analysis.transfer_function(mimo, "c", "x")
    with pytest.raises(ModelError, match="found str"):
        analysis.transfer_function("not a system")


# -- closed loops and root locus ----------------------------------------------------------------------


def test_closed_loop_position_loop_around_a_speed_plant() -> None:
    plant = control.tf([1.0], [1.0, 1.0])
    K = 3.0
    T = analysis.closed_loop(plant, K, integrate_output=True)
    also = analysis.closed_loop(plant, analysis.gain_controller(K), integrate_output=True)
    for z in POINTS:
        expected = K / (z**2 + z + K)
        assert complex(T(z)) == pytest.approx(expected, rel=1e-12)
        assert complex(also(z)) == pytest.approx(expected, rel=1e-12)


def test_closed_loop_with_reference_and_sensor_gain_and_pd() -> None:
    # T = Kt Gc P/s / (1 + Kt Gc P/s), Gc = K (s + z), P = 1/(s + 1)
    plant = control.tf([1.0], [1.0, 1.0])
    Kt, K, zero = 2.0, 1.5, 4.0
    T = analysis.closed_loop(plant, analysis.pd_controller(K, zero), sensor=Kt, reference=Kt, integrate_output=True)
    for z in POINTS:
        loop = Kt * K * (z + zero) / (z * (z + 1))
        assert complex(T(z)) == pytest.approx(loop / (1 + loop), rel=1e-12)
    assert complex(analysis.pd_controller(K, zero)(2.0)) == pytest.approx(K * (2.0 + zero))


def test_closed_loop_of_the_tilt_model_uses_equation_4() -> None:
    L, R, Kt, Je, fv, N = 9.35e-3, 17.0, 0.0436, 9.8204e-4, 0.00505, 36.0009
    K = 13.076
    T = analysis.closed_loop(equations("tilt_conventional"), analysis.pd_controller(K, 12.0), integrate_output=True)
    for z in POINTS:
        plant = Kt / N / ((L * z + R) * (Je * z + fv) + Kt * Kt)
        loop = K * (z + 12.0) * plant / z
        assert complex(T(z)) == pytest.approx(loop / (1 + loop), rel=1e-9)


@pytest.mark.parametrize(("a", "zeta"), [(2.0, 0.5), (2.0, 1 / math.sqrt(2.0)), (5.0, 0.3)])
def test_gain_for_damping_of_a_type_one_plant(a: float, zeta: float) -> None:
    # 1 + K/(s(s + a)) = 0: s^2 + a s + K, zeta = a / (2 sqrt(K)), K = a^2 / (4 zeta^2)
    found = analysis.gain_for_damping(control.tf([1.0], [1.0, a, 0.0]), zeta)
    assert found == pytest.approx(a**2 / (4 * zeta**2), rel=1e-8)


def test_gain_for_damping_of_a_third_order_plant() -> None:
    # G = 1/(s (s + 1)(s + 10)): check the dominant closed-loop pair with numpy's roots
    G = control.tf([1.0], [1.0, 11.0, 10.0, 0.0])
    K = analysis.gain_for_damping(G, 0.6)
    roots = np.roots([1.0, 11.0, 10.0, K])
    pair = roots[np.abs(roots.imag) > 1e-9]
    top = pair[np.argmax(pair.real)]
    assert -top.real / abs(top) == pytest.approx(0.6, abs=1e-8)
    # and it is the first gain: just below it the dominant pair is still better damped
    roots = np.roots([1.0, 11.0, 10.0, 0.99 * K])
    pair = roots[np.abs(roots.imag) > 1e-9]
    assert pair.size == 0 or -pair.real.max() / abs(pair[np.argmax(pair.real)]) > 0.6


def test_gain_for_damping_when_the_open_loop_pair_is_underdamped() -> None:
    # G = (s + 2)/(s^2 + 0.2 s + 1): s^2 + (0.2 + K) s + (1 + 2K), the damping rises from 0.1;
    # zeta = 0.5 when (0.2 + K)^2 = 1 + 2K, i.e. K^2 - 1.6 K - 0.96 = 0
    found = analysis.gain_for_damping(control.tf([1.0, 2.0], [1.0, 0.2, 1.0]), 0.5)
    assert found == pytest.approx((1.6 + math.sqrt(1.6**2 + 4 * 0.96)) / 2, rel=1e-8)


def test_gain_for_damping_errors() -> None:
    with pytest.raises(BondGraphError, match="never reaches"):
        analysis.gain_for_damping(control.tf([1.0], [1.0, 1.0]), 0.5)
    with pytest.raises(BondGraphError, match="0 <= zeta < 1"):
        analysis.gain_for_damping(control.tf([1.0], [1.0, 2.0, 0.0]), 1.5)


# -- responses, frequency response, poles and zeros ---------------------------------------------------


def test_step_and_impulse_responses_of_first_order() -> None:
    G = LinearSystem(np.array([[-1.0]]), np.array([[1.0]]), np.eye(1), np.zeros((1, 1)), ("x",), ("u",), ("y",))
    T = np.linspace(0.0, 5.0, 51)
    response = bgt.step_response(G, "u", timepts=T)
    assert response.t == pytest.approx(T)
    assert response["y"] == pytest.approx(1.0 - np.exp(-T), abs=1e-9)
    impulse = analysis.impulse_response(control.tf([1.0], [1.0, 1.0]), timepts=T)
    assert impulse.y == pytest.approx(np.exp(-T), abs=1e-9)


def test_step_response_of_the_rlc_capacitor_voltage() -> None:
    # 20/(s^2 + 4 s + 20): y = 1 - exp(-2t) (cos 4t + sin(4t)/2)
    T = np.linspace(0.0, 3.0, 301)
    y = bgt.step_response(equations("rlc_series"), "u_V", timepts=T)["C1.e"]
    expected = 1.0 - np.exp(-2.0 * T) * (np.cos(4.0 * T) + 0.5 * np.sin(4.0 * T))
    assert y == pytest.approx(expected, abs=1e-9)


# -- the step-response time grid --------------------------------------------------------------------


def last_crossing(error: Callable[[float], float], band: float, end: float) -> float:
    """The last t in [0, end] with error(t) = band, for an error that falls below the band for good."""
    t = np.linspace(0.0, end, 200_001)
    values = np.array([error(x) for x in t]) - band
    k = int(np.nonzero(values >= 0)[0][-1])
    return float(brentq(lambda x: error(x) - band, t[k], t[k + 1], xtol=1e-14))


@pytest.mark.parametrize(
    ("G", "error", "peak"),
    [
        # 4/(s^2 + 2 s + 4): zeta 0.5, omega_n 2, y = 1 - exp(-t) (cos wt + sin(wt)/w), w = sqrt 3
        (control.tf([4.0], [1.0, 2.0, 4.0]),
         lambda t: math.exp(-t) * abs(math.cos(math.sqrt(3) * t) + math.sin(math.sqrt(3) * t) / math.sqrt(3)),
         math.pi / math.sqrt(3.0)),
        # 1/(s + 1): y = 1 - exp(-t), settled at ln 50
        (control.tf([1.0], [1.0, 1.0]), lambda t: math.exp(-t), None),
        # 1/(s + 1)^2, a repeated pole: y = 1 - exp(-t) (1 + t)
        (control.tf([1.0], [1.0, 2.0, 1.0]), lambda t: math.exp(-t) * (1.0 + t), None),
        # 100/((s + 1)(s + 100)): a fast pole that fades at once next to a slow one
        (control.tf([100.0], [1.0, 101.0, 100.0]),
         lambda t: abs(100.0 / 99.0 * math.exp(-t) - 1.0 / 99.0 * math.exp(-100.0 * t)), None),
    ],
    ids=["second order", "first order", "repeated pole", "fast and slow pole"],
)
def test_step_grid_resolves_the_exact_settling_and_peak_times(
    G: control.TransferFunction, error: Callable[[float], float], peak: float | None
) -> None:
    grid = analysis.step_grid(G)
    dt = float(grid[1] - grid[0])
    assert len(grid) == 4001 and grid[0] == 0.0
    exact = last_crossing(error, 0.02, 20.0)
    # long enough to hold the settling, no longer than twice it: most points go where the response is
    assert 1.5 * exact <= grid[-1] <= 2.0 * max(exact, peak or 0.0)
    m = analysis.step_metrics(G, timepts=grid)
    assert exact <= m.settling_time <= exact + dt
    if peak is None:
        assert m.overshoot == pytest.approx(0.0, abs=1e-9)
    else:
        assert m.peak_time == pytest.approx(peak, abs=dt)


def test_step_grid_follows_the_band() -> None:
    G = control.tf([1.0], [1.0, 1.0])
    assert analysis.step_grid(G, settling=0.05)[-1] == pytest.approx(4.5)  # 1.5 ln 20 = 4.49, two figures up
    assert analysis.step_grid(G)[-1] == pytest.approx(5.9)  # 1.5 ln 50 = 5.87


def test_step_grid_refuses_an_unstable_loop() -> None:
    with pytest.raises(BondGraphError, match="expected a stable loop, found a pole at 1 "):
        analysis.step_grid(control.tf([1.0], [1.0, -1.0]))
    with pytest.raises(BondGraphError, match="stable loop"):
        analysis.step_grid(control.tf([1.0], [1.0, 0.0, 1.0]))  # poles on the imaginary axis


# -- computed against expected values ----------------------------------------------------------------


def test_relative_error() -> None:
    assert relative_error(4.0, 5.0) == 0.25
    assert relative_error(-2.0, -1.0) == 0.5
    assert relative_error(complex(3.0, 4.0), complex(3.0, 4.0) + 0.5) == pytest.approx(0.1)
    assert relative_error(1.0, complex(1.0, 1.0)) == pytest.approx(1.0)
    for expected, computed in ((0.0, 1.0), ("node", "node"), (None, 1.0), (1.0, "unstable"), (True, 1.0),
                               (1.0, math.inf), (1.0, math.nan)):
        assert relative_error(expected, computed) is None


def test_comparison_table_layout() -> None:
    rows = [
        ("eigenvalue", complex(-2.0, 4.0), complex(-2.0, 4.0001), "a pair"),
        ("class", "stable focus", "stable focus", ""),
        ("gain", 1.5, None, "not computed"),
    ]
    lines = comparison_table(rows).splitlines()
    assert lines[0].split() == ["quantity", "expected", "computed", "rel.", "error", "note"]
    assert set(lines[1].replace(" ", "")) == {"-"}
    # the computed value gets one significant figure more than the expected one (at least 7)
    assert lines[2].split()[:8] == ["eigenvalue", "-2", "+", "4i", "-2", "+", "4.0001i", "2.24e-05"]
    assert lines[2].endswith("  a pair")
    assert lines[3].split() == ["class", "stable", "focus", "stable", "focus", "-"]
    assert lines[4].split() == ["gain", "1.5", "-", "-", "not", "computed"]
    starts = {line.index(word) for line, word in zip(lines[2:], ("-2", "stable", "1.5"), strict=True)}
    assert len(starts) == 1  # the expected column is aligned
    plain = comparison_table(rows, names=("paper", "engine"), notes=False).splitlines()
    assert plain[0].split() == ["quantity", "paper", "engine", "rel.", "error"]
    assert all("computed" not in line and not line.endswith(" ") for line in plain)
