"""The tilt mechanism of Sarwar, Malik & Sarwar, derived from its bond graphs.

Expected values come from the paper: equations (17)-(19) typed in by hand
from the article, Table II values, the eigenvalues printed in sections 2.2
and 3.2, and the transfer function (4).
"""

import numpy as np
import pytest
import sympy

from bondgraph import derive_equations, load

TABLE_II = {
    "I2": 9.35e-3, "r1": 0.0436, "r2": -0.0436, "R3": 17.0, "I8": 1.6e-6, "R9": 1.4e-6,
    "m1": 1.0, "m2": 0.02778, "R12": 0.002, "I15": 0.0056, "R16": 0.00305,
}


def S(name):
    return sympy.Symbol(name, real=True)


@pytest.fixture(scope="module")
def paper(models_dir=None):
    from conftest import MODELS

    return derive_equations(load(MODELS / "tilt_mechanism_paper.yaml"), coordinates="coenergy")


def paper_matrices():
    I2, r1, r2, R3, I8, R9, m1, m2, R12, I15, R16 = (S(n) for n in TABLE_II)
    a = sympy.Matrix([
        [-R3 / I2, (r2 - r1) / I2, 0],
        [-(r2 - r1) / I8, -(R9 + m1**2 * R12) / I8, m1 * R12 / (I8 * m2)],
        [0, m1 * R12 / (m2 * I15), -(R12 + m2**2 * R16) / (m2**2 * I15)],
    ])  # equations (17)-(19)
    b = sympy.Matrix([1 / I2, 0, 0])  # the 1/I2 of (17); printed as [1; I2; 0] in (20)
    return a, b


def test_paper_graph_gives_equations_17_to_19_symbolically(paper):
    assert paper.states == ("I2.f", "I8.f", "I15.f")
    assert paper.inputs == ("E",)
    a, b = paper_matrices()
    x = sympy.Matrix(paper.state_symbols)
    u = sympy.Matrix(paper.input_symbols)
    expected = a * x + b * u
    for got, want in zip(paper.rhs, expected):
        assert sympy.simplify(got - want) == 0
    assert list(paper.output_rhs) == [paper.state_symbols[2]]  # y = [0 0 1] x, eq. (21)


def test_paper_matrices_entrywise_with_table_ii(paper):
    lin = paper.linearize()
    a, b = paper_matrices()
    values = {S(k): v for k, v in TABLE_II.items()}
    np.testing.assert_allclose(lin.A, np.array(a.xreplace(values), dtype=float), rtol=1e-12)
    np.testing.assert_allclose(lin.B, np.array(b.xreplace(values), dtype=float), rtol=1e-12)
    np.testing.assert_allclose(lin.C, [[0.0, 0.0, 1.0]])


def test_paper_eigenvalues_section_3_2(paper):
    eig = paper.linearize().eigenvalues()
    # printed as -1731.09481 +/- 621.5940i and -70.1949
    assert np.round(eig[0].real, 5) == -1731.09481 and np.round(abs(eig[0].imag), 4) == 621.5940
    assert np.round(eig[2].real, 4) == -70.1949 and eig[2].imag == 0
    np.testing.assert_allclose(eig[0], np.conj(eig[1]))


def test_paper_model_in_energy_variables_has_b_equal_to_one_volt_per_volt(models_dir):
    lin = derive_equations(load(models_dir / "tilt_mechanism_paper.yaml")).linearize()
    assert lin.states == ("I2.p", "I8.p", "I15.p")
    np.testing.assert_allclose(lin.B, [[1.0], [0.0], [0.0]])


def test_single_gyrator_model_entrywise(models_dir):
    lin = derive_equations(load(models_dir / "tilt_mechanism.yaml")).linearize()
    p = dict(TABLE_II, K=0.0436)
    names = ("I2", "R3", "K", "I8", "R9", "m1", "m2", "R12", "I15", "R16")
    I2, R3, K, I8, R9, m1, m2, R12, I15, R16 = (p[n] for n in names)
    # energy variables [p2, p8, p15], by hand: one gyrator K couples current and speed
    want = [
        [-R3 / I2, -K / I8, 0.0],
        [K / I2, -(R9 + m1**2 * R12) / I8, m1 * R12 / (m2 * I15)],
        [0.0, m1 * R12 / (m2 * I8), -(R12 / m2**2 + R16) / I15],
    ]
    np.testing.assert_allclose(lin.A, want, rtol=1e-12)
    np.testing.assert_allclose(lin.B, [[1.0], [0.0], [0.0]])


def test_rigid_belt_reduces_to_two_states_with_reflected_inertia(models_dir):
    eqs = derive_equations(load(models_dir / "tilt_mechanism_rigid.yaml"), coordinates="coenergy")
    assert eqs.states == ("I2.f", "I8.f")
    assert [d.name for d in eqs.dependent] == ["I15"]
    assert "I15" in eqs.report() and "dependent" in eqs.report()
    p = dict(TABLE_II, K=0.0436)
    n = p["m1"] * p["m2"]
    J = p["I8"] + n**2 * p["I15"]  # reflected inertia on the motor shaft
    b = p["R9"] + n**2 * p["R16"]
    L, R, K = p["I2"], p["R3"], p["K"]
    lin = eqs.linearize()
    np.testing.assert_allclose(lin.A, [[-R / L, -K / L], [K / J, -b / J]], rtol=1e-12)
    np.testing.assert_allclose(lin.B, [[1 / L], [0.0]], rtol=1e-12)
    np.testing.assert_allclose(lin.C, [[0.0, n]], rtol=1e-12)  # load speed = m1 m2 motor speed
    m = eqs.mass_matrix
    assert m is not None and sympy.simplify(m[0, 0] - (1 + S("I15") * (S("m1") * S("m2")) ** 2 / S("I8"))) == 0


def test_conventional_model_eigenvalues_section_2_2(models_dir):
    eig = derive_equations(load(models_dir / "tilt_conventional.yaml")).linearize().eigenvalues()
    # printed with four decimals: -1818.0676 and -5.2566
    np.testing.assert_array_equal(np.round(eig.real, 4), [-1818.0676, -5.2566])
    assert not eig.imag.any()


def test_conventional_model_transfer_function_is_equation_4(models_dir):
    lin = derive_equations(load(models_dir / "tilt_conventional.yaml")).linearize()
    tf = lin.transfer_function("E", "wo.f")
    Kt = Ke = 0.0436
    L, R, Je, fv, N = 9.35e-3, 17.0, 9.8204e-4, 0.00505, 36.0009
    for s in (1j, -3.0 + 40j, 100.0):
        want = (1 / N) * Kt / ((L * s + R) * (Je * s + fv) + Kt * Ke)
        assert complex(tf(s)) == pytest.approx(want, rel=1e-10)
