"""The tilt-mechanism paper reproduced (bondgraph.report), checked against the paper and hand formulas.

The ``paper`` numbers below are copied by hand from the paper; the
independent closed loops are built from the matrices written out by hand in
``tilt_reference.py`` (eqs. (7), (17)-(20), the one-gyrator and rigid-belt
variants), never from the engine.
"""

from __future__ import annotations

import json
import math

import control
import numpy as np
import pytest
import tilt_reference as ref

from bondgraph import analysis
from bondgraph.errors import BondGraphError
from bondgraph.report import K_THETA, Reproduction, Row, reproduce, step_grid

s = control.tf("s")
K = 13.076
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


CASES = [
    # (row prefix, plant, controller, K_theta)
    ("conventional, K = 13.076", "conventional", K, K_THETA),
    ("conventional, PD 13.076 (s + 12)", "conventional", K * (s + 12), K_THETA),
    ("bond graph, K = 13.076", "bond graph", K, K_THETA),
    ("bond graph, PD 13.076 (s + 12)", "bond graph", K * (s + 12), K_THETA),
    ("one gyrator, K = 13.076", "one gyrator", K, K_THETA),
    ("one gyrator, PD 13.076 (s + 12)", "one gyrator", K * (s + 12), K_THETA),
    ("rigid belt, K = 13.076", "rigid belt", K, K_THETA),
    ("rigid belt, PD 13.076 (s + 12)", "rigid belt", K * (s + 12), K_THETA),
    ("one gyrator, TF m2 reversed, K_θ = 1, K = 13.076", "reversed", K, 1.0),
    ("one gyrator, TF m2 reversed, K_θ = 1, PD 130.76 (s + 12)", "reversed", 130.76 * (s + 12), 1.0),
]
FIGURE = {
    "conventional, K = 13.076": ", fig. 6",
    "conventional, PD 13.076 (s + 12)": ", fig. 8",
    "bond graph, K = 13.076": ", fig. 13",
    "bond graph, PD 13.076 (s + 12)": ", fig. 15",
    "one gyrator, TF m2 reversed, K_θ = 1, K = 13.076": ", fig. 13",
    "one gyrator, TF m2 reversed, K_θ = 1, PD 130.76 (s + 12)": ", fig. 15",
}


@pytest.mark.parametrize(("prefix", "plant_name", "controller", "k_theta"), CASES)
def test_step_rows_equal_step_metrics_of_hand_loops(rep, prefix, plant_name, controller, k_theta):
    C = controller if isinstance(controller, control.TransferFunction) else control.tf([controller], [1.0])
    T = closed(hand_plants()[plant_name], C, k_theta)
    m = analysis.step_metrics(T, T=step_grid(T), settling=0.02)
    where = FIGURE.get(prefix, "")
    ts = rep.find(f"{prefix}: settling time (s{where})").engine
    tp = rep.find(f"{prefix}: peak time (s{where})").engine
    os_ = rep.find(f"{prefix}: overshoot (%{where})").engine
    assert ts == pytest.approx(m.settling_time, rel=1e-6)
    assert os_ == pytest.approx(m.overshoot, rel=1e-6, abs=1e-9)
    if m.overshoot > 0:
        assert tp == pytest.approx(m.peak_time, rel=1e-6)
    else:
        assert tp == "none (no overshoot)"


def test_fast_pd_loop_is_unstable_with_k_theta_10(rep):
    T = closed(hand_plants()["bond graph"], 130.76 * (s + 12), K_THETA)
    assert np.max(control.poles(T).real) > 0
    row = rep.find("bond graph, PD 130.76 (s + 12): settling time (s, fig. 15)")
    assert row.engine == "unstable" and row.rel_error is None and "unstable" in row.note


def exact_settling_time() -> float:
    """4 / (s^2 + 2 s + 4): the last time |y - 1| = 0.02, from the closed form of y."""
    from scipy.optimize import brentq

    w = math.sqrt(3.0)

    def excess(t: float) -> float:
        return math.exp(-t) * abs(math.cos(w * t) + math.sin(w * t) / w) - 0.02

    t = np.linspace(0.0, 10.0, 100001)
    values = np.array([excess(x) for x in t])
    last = int(np.nonzero(values >= 0)[0][-1])
    return float(brentq(excess, t[last], t[last + 1]))


def test_step_grid_resolves_the_settling_time():
    T = control.tf([4.0], [1.0, 2.0, 4.0])  # zeta = 0.5, omega_n = 2
    grid = step_grid(T)
    m = analysis.step_metrics(T, T=grid)
    assert m.settling_time == pytest.approx(exact_settling_time(), abs=2.0 * grid[1])
    assert m.peak_time == pytest.approx(math.pi / math.sqrt(3.0), abs=grid[1])
    with pytest.raises(BondGraphError, match="stable"):
        step_grid(control.tf([1.0], [1.0, -1.0]))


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


def test_ratio_rows(rep):
    def ts(prefix: str) -> float:
        return rep.find(f"{prefix}: settling time (s)").engine

    gain = rep.find("settling-time ratio bond graph / conventional, gain loops (sec. 3.3)")
    assert gain.paper == 10.0
    bg = rep.find("bond graph, K = 13.076: settling time (s, fig. 13)").engine
    conv = rep.find("conventional, K = 13.076: settling time (s, fig. 6)").engine
    assert gain.engine == pytest.approx(bg / conv, rel=1e-12)
    assert gain.engine < 1.0  # faster, not 10 times slower
    belt = rep.find("distributed mass: settling-time ratio belt / rigid belt, gain loops (sec. 4)")
    assert belt.engine == pytest.approx(ts("one gyrator, K = 13.076") / ts("rigid belt, K = 13.076"))
    assert 0.9 < belt.engine < 1.2  # the belt barely matters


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
    with pytest.raises(BondGraphError, match="k_theta"):
        reproduce(k_theta=-1.0)
    with pytest.raises(BondGraphError, match="settling"):
        reproduce(settling=2.0)


def test_k_theta_one_gives_a_monotonic_conventional_gain_loop():
    rep1 = reproduce(k_theta=1.0)
    assert rep1.k_theta == 1.0
    row = rep1.find("conventional, K = 13.076: overshoot (%, fig. 6)")
    assert row.engine == 0.0
    assert rep1.find("conventional, K = 13.076: peak time (s, fig. 6)").engine == "none (no overshoot)"
    # the closed loop s^3 + a1 s^2 + a0 s + K b has only real poles for K_theta = 1
    assert np.all(np.abs(conventional_poles(K).imag) < 1e-9)
    assert "no complex pair" in rep1.find("damping ratio of the dominant poles at K = 13.076 (sec. 2.3)").note
