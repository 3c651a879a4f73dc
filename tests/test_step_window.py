"""Step metrics on a window the response needs, and no NaN for what does not exist.

Expected values are the textbook ones: a first-order lag 1/(tau s + 1) settles
in the 2 % band at tau ln 50; a second-order loop with damping zeta and natural
frequency w overshoots 100 exp(-zeta pi / sqrt(1 - zeta^2)) % at
pi / (w sqrt(1 - zeta^2)); the RLC current i = exp(-2t) sin(4t)/2 peaks where
tan(4t) = 2.
"""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

from bondgraph import BondGraph, derive_equations, load_model, step_metrics, transfer_function


def test_a_slow_lag_settles_within_the_default_window() -> None:
    metrics = step_metrics(control.tf([1.0], [100.0, 1.0]))
    assert metrics.settling_time == pytest.approx(100 * math.log(50), rel=1e-3)
    assert metrics.window > metrics.settling_time
    assert metrics.overshoot == 0.0 and metrics.peak_time is None
    assert "monotonically" in metrics.reasons["peak_time"]


def test_two_time_scales_get_a_window_for_the_slow_one() -> None:
    # 1/((s + 1)(50 s + 1)): the slow pole dominates; y = 1 - (50 e^{-t/50} - e^{-t})/49
    metrics = step_metrics(control.tf([1.0], np.polymul([1.0, 1.0], [50.0, 1.0])))
    t = np.linspace(150.0, 250.0, 200001)
    y = 1 - (50 * np.exp(-t / 50) - np.exp(-t)) / 49
    assert metrics.settling_time == pytest.approx(float(t[np.argmax(y >= 0.98)]), rel=1e-3)


def test_an_underdamped_loop_gives_the_textbook_peak() -> None:
    zeta, w = 0.5, 2.0
    metrics = step_metrics(control.tf([w * w], [1.0, 2 * zeta * w, w * w]))
    assert metrics.overshoot == pytest.approx(100 * math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2)), rel=1e-3)
    assert metrics.peak_time == pytest.approx(math.pi / (w * math.sqrt(1 - zeta**2)), rel=1e-3)
    assert metrics.reasons == {}


def test_a_response_that_returns_to_zero_says_what_is_undefined() -> None:
    eqs = derive_equations(load_model("rlc_series"))
    metrics = step_metrics(eqs, input="u_V", output="L1.f")
    assert metrics.steady_state == 0.0
    assert metrics.overshoot is None and "steady state is 0" in metrics.reasons["overshoot"]
    assert metrics.peak_time == pytest.approx(math.atan(2.0) / 4, rel=1e-3)
    values = [metrics.settling_time, metrics.peak_time, metrics.overshoot, metrics.rise_time, metrics.peak]
    assert all(v is None or math.isfinite(v) for v in values)
    tf = transfer_function(eqs, "u_V", "L1.f")
    np.testing.assert_array_equal(np.asarray(tf.num[0][0])[-1:], [0.0])  # 2 s, no 1e-15 constant
    assert tf.name == "rlc_series: u_V -> L1_f" and tf.input_labels == ["u_V"] and tf.output_labels == ["L1_f"]


def two_masses() -> BondGraph:
    """F on M1; spring K1 to M2; M2 on spring K2 and damper B to ground; x2 = integral of v2.

    By hand: x2/F = K1 / ((M1 s^2 + K1)(M2 s^2 + B s + K1 + K2) - K1^2), so x2 settles at 1/K2.
    """
    bg = BondGraph("two_masses").add("F", "Se", input="F").add("J1", "1").add("M1", "I", value=1.0)
    bg.add("Z", "0").add("K1", "C", value=0.5).add("J2", "1").add("M2", "I", value=2.0)
    bg.add("K2", "C", value=0.25).add("B", "R", value=3.0)
    for tail, head in [("F", "J1"), ("J1", "M1"), ("J1", "Z"), ("Z", "K1"), ("Z", "J2"), ("J2", "M2"),
                       ("J2", "K2"), ("J2", "B")]:
        bg.connect(tail, head)
    bg.add_aux_state("x2", ("J2", "M2"))
    return bg


def test_a_position_kept_as_an_auxiliary_state_adds_no_spurious_mode_to_the_metrics() -> None:
    eqs = derive_equations(two_masses(), outputs=["x2"])
    assert np.sum(np.abs(eqs.linearize().eigenvalues()) < 1e-12) == 1  # the auxiliary angle's mode
    k1, k2 = 1 / 0.5, 1 / 0.25  # stiffnesses 1/C
    metrics = step_metrics(eqs, input="F", output="x2")
    assert metrics.steady_state == pytest.approx(1 / k2, rel=1e-9)
    assert metrics.settling_time is not None and math.isfinite(metrics.settling_time)
    minimal = transfer_function(eqs, "F", "x2", minimal=True)
    m1, m2, b = 1.0, 2.0, 3.0
    expected_den = np.polysub(np.polymul([m1, 0.0, k1], [m2, b, k1 + k2]), [k1 * k1])
    den = np.asarray(minimal.den[0][0], dtype=float)
    num = np.asarray(minimal.num[0][0], dtype=float)
    np.testing.assert_allclose(den / den[0], expected_den / expected_den[0], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(num / den[0], [k1 / expected_den[0]], rtol=1e-9)


def test_the_spare_position_mode_is_named_as_hidden() -> None:
    """x2 and K2.q are the same stretch: x2 - K2.q stays constant, a mode at 0 that F cannot excite."""
    lin = derive_equations(two_masses(), outputs=["M2.f"]).linearize()
    hidden = lin.hidden_modes("F", "M2.f")
    np.testing.assert_allclose(hidden["uncontrollable"], [0.0], atol=1e-12)
    assert np.sum(np.abs(lin.eigenvalues()) < 1e-12) == 1  # the only mode at 0 is that one
