"""The tilt-mechanism paper reproduced (bondgraph.tilt), checked against the paper and hand formulas.

The ``paper`` numbers below are copied by hand from the paper; the
independent closed loops are built with python-control from the matrices
written out by hand in ``bondgraph.tilt.reference`` (eqs. (7), (17)-(20), the
one-gyrator and rigid-belt variants), never from the engine, and their step
metrics are computed here in closed form (the modal step response, its
settling time and peak found by root finding), not by the engine.
"""

from __future__ import annotations

import json
import math

import control
import numpy as np
import pytest
import scipy.linalg
from scipy.optimize import brentq

import bondgraph
from bondgraph.tilt import Reproduction, Row, constants, reproduce
from bondgraph.tilt import reference as ref
from bondgraph.tilt.reproduction import K_THETA

s = control.tf("s")
K = 13.076
SLOW_FIXTURES = ("rep",)  # marks its users slow (tests/conftest.py): it reproduces the whole paper
P2 = ref.TABLE_II

# every number the paper prints, copied from its text, figures and tables
PAPER_NUMBERS = [
    1.4161, 1.9802, 0.5926,            # fig. 6, Table III
    0.4058, 0.2614, 14.8603,           # fig. 8
    15.1557, 11.1019, 5.1421,          # fig. 13, Table III
    3.5997, 0.5746, 55.5343,           # fig. 15, K = 13.076
    0.3994, 0.2393, 14.2093,           # fig. 15, K = 130.76
    13.076, 130.76,                    # sec. 2.3, 3.3
    9.8204e-4, 36.0009, 0.00505,       # sec. 2.1: J_e, N, f_v
    -1818.0676, -5.2566,               # sec. 2.2
    complex(-1731.09481, 621.5940), -70.1949,  # sec. 3.2
    0.405, 14.86, 3.599, 55.53, 0.399, 14.20,  # Table IV, rounded
]


@pytest.fixture(scope="module")
def rep() -> Reproduction:
    return reproduce()


def closed(P: control.TransferFunction, C: control.TransferFunction, k_theta: float) -> control.TransferFunction:
    """theta_i -> theta_o: K_theta C P / s over 1 + K_theta C P / s, built with python-control alone."""
    return control.feedback(k_theta * C * P / s, 1)


def plant(A: np.ndarray, B: np.ndarray, C: np.ndarray) -> control.TransferFunction:
    return control.ss2tf(control.ss(A, B, C, 0))


def hand_plants() -> dict[str, control.TransferFunction]:
    n = P2["m1"] * P2["m2"]
    reversed_m2 = dict(P2, m2=1.0 / P2["m2"])
    return {
        "conventional": plant(ref.conventional_A(), ref.conventional_B(), ref.conventional_C()),
        "bond graph": plant(ref.paper_A(), ref.paper_B(), ref.paper_C()),
        "one gyrator": plant(ref.single_gy_A(), ref.single_gy_B(), ref.paper_C()),
        "rigid belt": plant(ref.rigid_belt_A(P2, "single"), ref.rigid_belt_B(), np.array([[0.0, n]])),
        "reversed": plant(ref.single_gy_A(reversed_m2), ref.single_gy_B(reversed_m2), ref.paper_C()),
    }


# -- the paper's numbers ------------------------------------------------------------------------------


def test_every_number_of_the_paper_is_a_paper_value(rep):
    printed = [row.paper for row in rep.rows]
    missing = [x for x in PAPER_NUMBERS if x not in printed]
    assert not missing


def test_eigenvalues_agree_at_the_printed_precision(rep):
    one = rep.find("conventional: eigenvalue 1 (sec. 2.2)").engine
    two = rep.find("conventional: eigenvalue 2 (sec. 2.2)").engine
    assert round(one, 4) == -1818.0676
    assert round(two, 4) == -5.2566
    pair = rep.find("bond graph: eigenvalue pair (sec. 3.2)").engine
    real = rep.find("bond graph: real eigenvalue (sec. 3.2)").engine
    assert round(pair.real, 5) == -1731.09481
    assert round(pair.imag, 4) == 621.5940
    assert round(real, 4) == -70.1949
    # six significant figures where the paper prints at least six (-5.2566 has five)
    for value, printed in ((one, -1818.0676), (real, -70.1949), (pair.real, -1731.09481),
                           (pair.imag, 621.5940)):
        assert f"{value:.6g}" == f"{printed:.6g}"


def test_eigenvalue_rows_are_reproduced(rep):
    for quantity in ("conventional: eigenvalue 1 (sec. 2.2)", "conventional: eigenvalue 2 (sec. 2.2)",
                     "bond graph: eigenvalue pair (sec. 3.2)", "bond graph: real eigenvalue (sec. 3.2)"):
        row = rep.find(quantity)
        assert row.reproduced, row
        assert row.rel_error < 1e-5


def test_stability_classes(rep):
    assert rep.find("conventional: stability (sec. 2.2)").engine == "stable node"
    assert rep.find("bond graph: stability (sec. 3.2)").engine == "stable focus"
    assert rep.find("bond graph: stability (sec. 3.2)").reproduced


def test_one_gyrator_and_rigid_eigenvalues_match_hand_matrices(rep):
    single = np.linalg.eigvals(ref.single_gy_A())
    pair = rep.find("one gyrator: eigenvalue pair").engine
    np.testing.assert_allclose(pair, single[np.argmax(single.imag)], rtol=1e-9)
    rigid = np.sort(np.roots(ref.rigid_belt_charpoly(P2, "single")).real)
    got = [rep.find(f"rigid belt: eigenvalue {k}").engine for k in (1, 2)]
    np.testing.assert_allclose(got, rigid, rtol=1e-9)


# -- constants of section 2.1 and the B matrix ----------------------------------------------------------


def test_constants_against_hand_formulas(rep):
    n = P2["m1"] * P2["m2"]
    row = rep.find("gear ratio N = N1 N2 (sec. 2.1)")
    assert row.engine == pytest.approx(6.3 * 5.7143, rel=1e-12)
    assert row.rel_error == pytest.approx(abs(36.00009 - 36.0009) / 36.0009, rel=1e-6)
    row = rep.find("equivalent inertia J_e on the motor shaft (kg m^2, sec. 2.1)")
    assert row.engine == pytest.approx(P2["I8"] + n**2 * P2["I15"], rel=1e-10)
    assert not row.reproduced and "J_L/N2" in row.note
    row = rep.find("viscous friction f_v on the motor shaft (N m s, sec. 2.1)")
    assert row.engine == pytest.approx(P2["R9"] + n**2 * P2["R16"], rel=1e-10)
    assert not row.reproduced and "R12 + R16" in row.note


def test_doubled_motor_constant(rep):
    row = rep.find("bond graph: motor constant in eq. (17), |r2 - r1| (N m/A)")
    assert row.paper == 0.0436
    assert row.engine == pytest.approx(P2["r1"] - P2["r2"], rel=1e-12)  # 0.0872
    assert row.rel_error == pytest.approx(1.0, rel=1e-9)
    assert "twice" in row.note


def test_b_matrix_misprint(rep):
    row = rep.find("bond graph: B of eq. (20)")
    assert row.paper == "[1; I2; 0]"
    assert row.engine == "[1/I2; 0; 0]"
    assert row.reproduced is False
    assert "1/I2" in row.note and "misprint" in row.note


# -- root locus ---------------------------------------------------------------------------------------


def conventional_poles(gain: float) -> np.ndarray:
    """Roots of s (s^2 + a1 s + a0) + g b = 0: the conventional gain loop, hand coefficients."""
    _, a1, a0 = ref.conventional_charpoly()
    b = ref.conventional_B()[1, 0]
    return np.roots([1.0, a1, a0, gain * b])


def dominant_zeta(poles: np.ndarray) -> float:
    pair = poles[np.abs(poles.imag) > 1e-9]
    top = pair[np.argmax(pair.real)]
    return float(-top.real / abs(top))


def test_root_locus_gain_and_damping(rep):
    k_line = rep.find("root-locus gain K (sec. 2.3)").engine
    assert dominant_zeta(conventional_poles(K_THETA * k_line)) == pytest.approx(0.85, abs=1e-6)
    assert k_line == pytest.approx(13.076, rel=0.01)
    zeta = rep.find("damping ratio of the dominant poles at K = 13.076 (sec. 2.3)").engine
    assert zeta == pytest.approx(dominant_zeta(conventional_poles(K_THETA * K)), rel=1e-6)
    assert zeta == pytest.approx(0.852492, abs=1e-6)


# -- step metrics against independently built loops ---------------------------------------------------


def exact_metrics(T: control.TransferFunction, band: float = 0.02) -> dict[str, float]:
    """Settling time, peak time and percent overshoot of the unit-step response of a stable loop, exactly.

    y(t) = y_f + sum_i w_i exp(lambda_i t) / lambda_i from the eigen-decomposition of a realization of T;
    the last crossing of the band and the zero of dy/dt at the peak are refined with brentq.
    Peak time is NaN when the response never rises above its final value.
    """
    S = control.ss(T)
    A, B, C, D = (np.atleast_2d(np.asarray(M, dtype=float)) for M in (S.A, S.B, S.C, S.D))
    lam, V = np.linalg.eig(A)
    assert np.all(lam.real < 0)
    w = (C[0] @ V) * np.linalg.solve(V, B[:, 0].astype(complex))
    final = float(D[0, 0] - np.sum(w / lam).real)

    def y(t: np.ndarray | float) -> np.ndarray:
        times = np.atleast_1d(np.asarray(t, dtype=float))[:, None]
        return final + np.real(np.exp(times * lam) @ (w / lam))

    # until every mode is below 1e-12 of the final value, at least 60 points per fastest period
    end = float(np.max(np.log(np.maximum(np.abs(w / lam), 1e-300) / (1e-12 * abs(final))) / -lam.real))
    step = min(end / 100_000, 2 * np.pi / (60 * max(float(np.max(np.abs(lam.imag))), 1e-12)))
    t = np.linspace(0.0, end, int(end / step) + 2)
    Y = y(t)
    # a second, independent evaluation of y: C A^-1 (e^{At} - I) B + D
    t_mid = float(t[len(t) // 3])
    by_expm = C @ np.linalg.solve(A, (scipy.linalg.expm(A * t_mid) - np.eye(len(A))) @ B) + D
    assert float(by_expm[0, 0]) == pytest.approx(float(y(t_mid)[0]), rel=1e-9, abs=1e-12)

    def excess(x: float) -> float:
        return abs(float(y(x)[0]) / final - 1.0) - band

    outside = np.nonzero(np.abs(Y / final - 1.0) >= band)[0]
    k = int(outside[-1])
    settling = float(brentq(excess, t[k], t[k + 1], xtol=1e-14))
    top = int(np.argmax(Y * np.sign(final)))
    if abs(Y[top]) <= abs(final) or top in (0, len(t) - 1):
        return {"Ts": settling, "Tp": math.nan, "OS": 0.0}
    def slope(x: float) -> float:  # dy/dt = sum_i w_i exp(lambda_i t): zero at the peak
        return float(np.real(np.exp(x * lam) @ w))

    peak_time = float(brentq(slope, t[top - 1], t[top + 1], xtol=1e-15))
    peak = abs(float(y(peak_time)[0]))
    return {"Ts": settling, "Tp": peak_time, "OS": 100.0 * (peak / abs(final) - 1.0)}


def test_exact_metrics_of_a_standard_second_order_loop():
    """4 / (s^2 + 2 s + 4): zeta 0.5, omega_n 2; y = 1 - exp(-t) (cos wt + sin(wt)/w), w = sqrt 3."""
    w = math.sqrt(3.0)
    found = exact_metrics(control.tf([4.0], [1.0, 2.0, 4.0]))
    assert found["Tp"] == pytest.approx(math.pi / w, rel=1e-9)
    assert found["OS"] == pytest.approx(100.0 * math.exp(-math.pi / w), rel=1e-9)
    # the last time the error reaches 2 %: exp(-t) |cos wt + sin(wt)/w| = 0.02, and never again after it
    def error(x: np.ndarray) -> np.ndarray:
        return np.exp(-x) * np.abs(np.cos(w * x) + np.sin(w * x) / w)

    assert float(error(np.array(found["Ts"]))) == pytest.approx(0.02, rel=1e-9)
    assert np.all(error(found["Ts"] + np.linspace(1e-6, 10.0, 100_001)) < 0.02)


CASES = [
    # (row prefix, figure, plant, controller, K_theta)
    ("conventional, K = 13.076", ", fig. 6", "conventional", K, K_THETA),
    ("conventional, PD 13.076 (s + 12)", ", fig. 8", "conventional", K * (s + 12), K_THETA),
    ("bond graph, K = 13.076", ", fig. 13", "bond graph", K, K_THETA),
    ("bond graph, PD 13.076 (s + 12)", ", fig. 15", "bond graph", K * (s + 12), K_THETA),
    ("one gyrator, K = 13.076", "", "one gyrator", K, K_THETA),
    ("one gyrator, PD 13.076 (s + 12)", "", "one gyrator", K * (s + 12), K_THETA),
    ("rigid belt, K = 13.076", "", "rigid belt", K, K_THETA),
    ("rigid belt, PD 13.076 (s + 12)", "", "rigid belt", K * (s + 12), K_THETA),
    ("one gyrator, TF m2 reversed, K_θ = 1, K = 13.076", ", fig. 13", "reversed", K, 1.0),
    ("one gyrator, TF m2 reversed, K_θ = 1, PD 13.076 (s + 12)", ", fig. 15", "reversed", K * (s + 12), 1.0),
    ("one gyrator, TF m2 reversed, K_θ = 1, PD 130.76 (s + 12)", ", fig. 15", "reversed", 130.76 * (s + 12), 1.0),
]


@pytest.fixture(scope="module")
def exact() -> dict[str, dict[str, float]]:
    plants = hand_plants()
    found = {}
    for prefix, _, plant_name, controller, k_theta in CASES:
        C = controller if isinstance(controller, control.TransferFunction) else control.tf([controller], [1.0])
        found[prefix] = exact_metrics(closed(plants[plant_name], C, k_theta))
    return found


@pytest.mark.parametrize(("prefix", "where"), [(case[0], case[1]) for case in CASES])
def test_step_rows_equal_the_exact_metrics_of_hand_loops(rep, exact, prefix, where):
    want = exact[prefix]
    ts = rep.find(f"{prefix}: settling time (s{where})").engine
    tp = rep.find(f"{prefix}: peak time (s{where})").engine
    os_ = rep.find(f"{prefix}: overshoot (%{where})").engine
    # the engine reads control.step_info off a 4001-point grid over at most 1.65 times the later of
    # Ts and Tp: every time is within one grid step, 4.2e-4 of that span, of the exact one
    span = max(want["Ts"], 0.0 if math.isnan(want["Tp"]) else want["Tp"])
    assert ts == pytest.approx(want["Ts"], abs=4.2e-4 * span)
    assert ts >= want["Ts"] - 1e-12  # step_info gives the first grid point inside the band
    if math.isnan(want["Tp"]):
        assert tp == "none (no overshoot)" and os_ == 0.0
    else:
        assert tp == pytest.approx(want["Tp"], abs=4.2e-4 * span)
        assert os_ <= want["OS"] + 1e-9  # a sampled peak is never above the true one
        assert os_ == pytest.approx(want["OS"], rel=1e-4, abs=1e-6)


def test_paper_columns_of_the_step_rows_are_the_printed_figures(rep):
    printed = ref.PAPER_METRICS
    for prefix, where, key in (
        ("conventional, K = 13.076", "fig. 6", "conventional_gain"),
        ("conventional, PD 13.076 (s + 12)", "fig. 8", "conventional_pd"),
        ("bond graph, K = 13.076", "fig. 13", "bond_graph_gain"),
        ("bond graph, PD 13.076 (s + 12)", "fig. 15", "bond_graph_pd_K13"),
        ("bond graph, PD 130.76 (s + 12)", "fig. 15", "bond_graph_pd_K130"),
    ):
        got = [rep.find(f"{prefix}: {name}, {where})").paper for name in ("settling time (s", "peak time (s",
                                                                          "overshoot (%")]
        assert got == [printed[key]["Ts"], printed[key]["Tp"], printed[key]["OS"]], prefix
    for prefix, key in (("conventional, PD 13.076 (s + 12)", "conventional_K13"),
                        ("bond graph, PD 13.076 (s + 12)", "bond_graph_K13"),
                        ("bond graph, PD 130.76 (s + 12)", "bond_graph_K130")):
        assert rep.find(f"{prefix}: settling time (s, Table IV)").paper == ref.TABLE_IV[key]["Ts"]
        assert rep.find(f"{prefix}: overshoot (%, Table IV)").paper == ref.TABLE_IV[key]["OS"]


def test_the_paper_constants_equal_the_second_hand_copy():
    assert dict(constants.TABLE_I) == ref.TABLE_I
    assert dict(constants.TABLE_II) == ref.TABLE_II
    assert (constants.N_PRINTED, constants.J_E, constants.F_V) == (ref.N_TOTAL, ref.J_E, ref.F_V)
    assert constants.EIGENVALUES_CONVENTIONAL == ref.PAPER_EIG_CONVENTIONAL
    assert (ref.PAPER_EIG_BOND_GRAPH[0], ref.PAPER_EIG_BOND_GRAPH[2]) == constants.EIGENVALUES_BOND_GRAPH
    assert (constants.K_GAIN, constants.K_HIGH, constants.PD_ZERO) == (ref.K_GAIN, ref.K_PD_HIGH, ref.PD_ZERO)
    assert constants.SLOWDOWN == ref.PAPER_SLOWDOWN_FACTOR


def test_bundled_models_carry_table_ii():
    eqs = bondgraph.derive_equations(bondgraph.load_model("tilt_mechanism_paper"))
    values = {symbol.name: value for symbol, value in eqs.parameters.items()}
    assert {name: values[name] for name in ref.TABLE_II} == ref.TABLE_II


def test_fast_pd_loop_is_unstable_with_k_theta_10(rep):
    T = closed(hand_plants()["bond graph"], 130.76 * (s + 12), K_THETA)
    assert np.max(control.poles(T).real) > 0
    row = rep.find("bond graph, PD 130.76 (s + 12): settling time (s, fig. 15)")
    assert row.engine == "unstable" and row.rel_error is None and "unstable" in row.note


# -- the verdicts -------------------------------------------------------------------------------------


def test_conventional_gain_loop_approximately_reproduced_with_k_theta_10(rep):
    for quantity, tolerance in (("settling time (s", 0.04), ("peak time (s", 0.02), ("overshoot (%", 0.006)):
        row = rep.find(f"conventional, K = 13.076: {quantity}, fig. 6)")
        assert row.rel_error < tolerance
        assert "K_θ = 10" in row.note


def test_bond_graph_loops_not_reproduced_and_explained(rep):
    row = rep.find("bond graph, K = 13.076: settling time (s, fig. 13)")
    assert row.rel_error > 0.9 and not row.reproduced
    assert "TF m2 reversed" in row.note
    variant = rep.find("one gyrator, TF m2 reversed, K_θ = 1, K = 13.076: settling time (s, fig. 13)")
    assert variant.rel_error < 0.005


def test_ratio_rows(rep, exact):
    def ts(prefix: str) -> float:
        return exact[prefix]["Ts"]

    gain = rep.find("settling-time ratio bond graph / conventional, gain loops (sec. 3.3)")
    assert gain.paper == 10.0
    want = ts("bond graph, K = 13.076") / ts("conventional, K = 13.076")
    assert gain.engine == pytest.approx(want, rel=1e-3)
    assert gain.engine < 1.0  # faster, not 10 times slower
    pd = rep.find("settling-time ratio bond graph / conventional, PD loops (sec. 3.3)")
    assert pd.engine == pytest.approx(ts("bond graph, PD 13.076 (s + 12)") / ts("conventional, PD 13.076 (s + 12)"),
                                      rel=1e-3)
    one = rep.find("settling-time ratio one gyrator / conventional, gain loops (sec. 4)")
    assert one.engine == pytest.approx(ts("one gyrator, K = 13.076") / ts("conventional, K = 13.076"), rel=1e-3)
    belt = rep.find("distributed mass: settling-time ratio belt / rigid belt, gain loops (sec. 4)")
    assert belt.engine == pytest.approx(ts("one gyrator, K = 13.076") / ts("rigid belt, K = 13.076"), rel=1e-3)
    assert 0.9 < belt.engine < 1.2  # the belt barely matters
    belt_pd = rep.find("distributed mass: settling-time ratio belt / rigid belt, PD loops (sec. 4)")
    want = ts("one gyrator, PD 13.076 (s + 12)") / ts("rigid belt, PD 13.076 (s + 12)")
    assert belt_pd.engine == pytest.approx(want, rel=1e-3)


def test_unreproduced_rows_have_notes(rep):
    for row in rep.rows:
        if row.reproduced is not True:
            assert row.note.strip(), row.quantity


def test_k_theta_row_names_the_choice(rep):
    row = rep.find("K_θ, scaling of set point and sensor (not printed)")
    assert row.engine == 10.0 and row.paper is None
    assert "K_θ = 10" in row.note


def test_rel_error_is_the_relative_difference(rep):
    for row in rep.rows:
        if row.rel_error is not None:
            expected = abs(complex(row.engine) - complex(row.paper)) / abs(complex(row.paper))
            assert row.rel_error == pytest.approx(expected, rel=1e-12)


# -- output -------------------------------------------------------------------------------------------


def test_json_parses_and_equals_rows(rep):
    data = json.loads(rep.to_json())
    assert isinstance(data, list) and len(data) == len(rep.rows)
    assert all(set(d) == {"quantity", "paper", "engine", "rel_error", "note"} for d in data)
    pair = next(d for d in data if d["quantity"] == "bond graph: eigenvalue pair (sec. 3.2)")
    assert pair["paper"] == [-1731.09481, 621.594]
    assert tuple(Row.from_dict(d) for d in data) == rep.rows


def test_table_lists_every_quantity(rep):
    text = rep.table()
    lines = text.splitlines()
    assert lines[0].startswith("quantity")
    assert len(lines) == len(rep.rows) + 2
    for row, line in zip(rep.rows, lines[2:], strict=True):
        assert line.startswith(row.quantity)
    short = rep.table(notes=False)
    assert all(row.note not in short for row in rep.rows if row.note)


def test_find_unknown_quantity(rep):
    with pytest.raises(KeyError, match="closest"):
        rep.find("conventional: eigenvalue 3 (sec. 2.2)")


def test_bad_arguments():
    with pytest.raises(bondgraph.BondGraphError, match="k_theta"):
        reproduce(k_theta=-1.0)
    with pytest.raises(bondgraph.BondGraphError, match="settling"):
        reproduce(settling=2.0)


@pytest.mark.slow
def test_repeated_calls_are_independent(rep):
    again = reproduce()
    assert again is not rep and again.rows == rep.rows
    assert again.loops["conventional_gain"] is not rep.loops["conventional_gain"]


def test_report_starts_with_the_fig_10_equations(rep):
    lines = rep.report(notes=False).splitlines()
    assert lines[0] == "Tilt mechanism, bond graph of Fig. 10 (co-energy variables):"
    assert [line.split(" = ")[0] for line in lines[1:4]] == ["  d(I2.f)/dt", "  d(I8.f)/dt", "  d(I15.f)/dt"]
    assert lines[4] == "  eigenvalues: -1731.094810-621.594016j, -1731.094810+621.594016j, -70.194936+0.000000j"
    assert lines[5] == "" and "\n".join(lines[6:]) == rep.table(notes=False)


@pytest.mark.slow
def test_k_theta_one_gives_a_monotonic_conventional_gain_loop():
    rep1 = reproduce(k_theta=1.0)
    assert rep1.k_theta == 1.0
    row = rep1.find("conventional, K = 13.076: overshoot (%, fig. 6)")
    assert row.engine == 0.0
    assert rep1.find("conventional, K = 13.076: peak time (s, fig. 6)").engine == "none (no overshoot)"
    # the closed loop s^3 + a1 s^2 + a0 s + K b has only real poles for K_theta = 1
    assert np.all(np.abs(conventional_poles(K).imag) < 1e-9)
    assert "no complex pair" in rep1.find("damping ratio of the dominant poles at K = 13.076 (sec. 2.3)").note
