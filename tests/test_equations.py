"""State equations against hand-derived matrices (entry-wise)."""

import numpy as np
import pytest
import sympy
from helpers import graph

from bondgraph import BondGraph, ModelError, ParameterError, derive_equations, load
from bondgraph.io import load_expected

MODELS = ["rlc_series", "dc_motor", "quarter_car"]


def reorder(lin, states):
    index = [lin.states.index(s) for s in states]
    return lin.A[np.ix_(index, index)], lin.B[index, :]


@pytest.mark.parametrize("name", MODELS)
def test_example_models_match_their_hand_derived_matrices(models_dir, name):
    expected = load_expected(models_dir / f"{name}.yaml")
    eqs = derive_equations(load(models_dir / f"{name}.yaml"))
    lin = eqs.linearize()
    assert sorted(eqs.states) == sorted(expected["states"])
    assert list(eqs.inputs) == expected["inputs"]
    a, b = reorder(lin, expected["states"])
    np.testing.assert_allclose(a, expected["A"], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(b, expected["B"], rtol=1e-12, atol=1e-12)
    want = sorted((complex(re, im) for re, im in expected["eigenvalues"]), key=lambda z: (z.real, z.imag))
    np.testing.assert_allclose(lin.eigenvalues(), want, rtol=1e-9)


@pytest.mark.parametrize("name", ["rlc_series", "dc_motor"])
def test_example_transfer_functions(models_dir, name):
    expected = load_expected(models_dir / f"{name}.yaml")
    lin = derive_equations(load(models_dir / f"{name}.yaml")).linearize()
    for case in expected["transfer_functions"]:
        tf = lin.transfer_function(case["input"], case["output"])
        for s in (0.3 + 1j, -1.5 + 2j, 4j):
            want = np.polyval(case["num"], s) / np.polyval(case["den"], s)
            assert complex(tf(s)) == pytest.approx(want, rel=1e-10)


def rlc(reverse_r=False, reverse_c=False):
    resistor = ("R1", "J") if reverse_r else ("J", "R1")
    capacitor = ("C1", "J") if reverse_c else ("J", "C1")
    bonds = [("V", "J"), resistor, ("J", "L1"), capacitor]
    return graph([("V", "Se", "u_V"), ("J", "1"), ("R1", "R", 2.0), ("L1", "I", 0.5), ("C1", "C", 0.1)], bonds)


def test_reversed_resistor_is_still_a_positive_resistor():
    lin = derive_equations(rlc(reverse_r=True)).linearize()
    np.testing.assert_allclose(lin.A, [[-4.0, -10.0], [2.0, 0.0]])
    assert all(z.real < 0 for z in lin.eigenvalues())


def test_reversed_capacitor_flips_the_sign_of_its_state():
    eqs = derive_equations(rlc(reverse_c=True), outputs=["C1.e", "L1.f"])
    lin = eqs.linearize()
    np.testing.assert_allclose(lin.A, [[-4.0, 10.0], [-2.0, 0.0]])
    np.testing.assert_allclose(lin.B, [[1.0], [0.0]])
    # the bond effort keeps its meaning: C1.e = V_C, whatever the arrow
    tf = lin.transfer_function("u_V", "C1.e")
    assert complex(tf(1j)) == pytest.approx(-20.0 / ((1j) ** 2 + 4j + 20.0))


def test_coenergy_coordinates():
    eqs = derive_equations(rlc(), coordinates="coenergy")
    assert eqs.states == ("L1.f", "C1.e")
    lin = eqs.linearize()
    np.testing.assert_allclose(lin.A, [[-4.0, -2.0], [10.0, 0.0]])  # [[-R/L, -1/L], [1/C, 0]]
    np.testing.assert_allclose(lin.B, [[2.0], [0.0]])  # [1/L, 0]


def test_outputs_by_element_junction_and_bond_number():
    eqs = derive_equations(rlc(), outputs=["R1.e", "J.f", "f3", "e1", "C1.q"])
    L1p, C1q = eqs.state_symbols
    R1, L1 = sympy.symbols("R1 L1", real=True)
    u = eqs.input_symbols[0]
    assert sympy.simplify(eqs.output("R1.e") - R1 * L1p / L1) == 0
    assert sympy.simplify(eqs.output("J.f") - L1p / L1) == 0
    assert sympy.simplify(eqs.output("f3") - L1p / L1) == 0
    assert eqs.output("e1") == u
    assert eqs.output("C1.q") == C1q


def test_unknown_output_is_an_error_listing_what_is_allowed():
    with pytest.raises(ModelError, match=r"output 'nope'.*X\.e or X\.f"):
        derive_equations(rlc(), outputs=["nope"])


def test_two_inertias_on_one_shaft_reduce_to_the_sum():
    bg = graph(
        [("T", "Se", "u"), ("w", "1"), ("J1", "I", 1.0), ("J2", "I", 3.0), ("b", "R", 0.5)],
        [("T", "w"), ("w", "J1"), ("w", "J2"), ("w", "b")],
    )
    eqs = derive_equations(bg, outputs=["J2.p", "w.f"])
    assert eqs.states == ("J1.p",)
    J1, J2, b = sympy.symbols("J1 J2 b", real=True)
    p1 = eqs.state_symbols[0]
    u = eqs.input_symbols[0]
    # (J1 + J2) dw/dt = u - b w  with  w = p1/J1
    assert sympy.simplify(eqs.rhs[0] - J1 * (u - b * p1 / J1) / (J1 + J2)) == 0
    assert sympy.simplify(eqs.output("J2.p") - J2 * p1 / J1) == 0
    assert eqs.dependent[0].name == "J2"
    lin = eqs.linearize()
    np.testing.assert_allclose(lin.A, [[-0.5 / 4.0]])  # -b/(J1+J2)
    np.testing.assert_allclose(lin.B, [[0.25]])  # J1/(J1+J2)
    assert "dependent storage J2" in eqs.report()


def test_gear_pair_gives_reflected_inertia_with_n_squared():
    bg = graph(
        [("T", "Se", "u"), ("w1", "1"), ("J1", "I", 2.0), ("n", "TF", 3.0), ("w2", "1"), ("J2", "I", 5.0)],
        [("T", "w1"), ("w1", "J1"), ("w1", "n"), ("n", "w2"), ("w2", "J2")],
    )
    eqs = derive_equations(bg, coordinates="coenergy", outputs=["J2.f"])
    # w2 = n w1, (J1 + n^2 J2) dw1/dt = u
    lin = eqs.linearize()
    np.testing.assert_allclose(lin.A, [[0.0]])
    np.testing.assert_allclose(lin.B, [[1.0 / (2.0 + 9.0 * 5.0)]])
    np.testing.assert_allclose(lin.C, [[3.0]])
    assert eqs.mass_matrix is not None


def test_source_imposed_dependency_needs_the_input_derivative():
    bg = graph(
        [("V", "Se", "u"), ("J", "0"), ("C1", "C", 0.5), ("R1", "R", 2.0)],
        [("V", "J"), ("J", "C1"), ("J", "R1")],
    )
    eqs = derive_equations(bg, outputs=["V.f"])
    assert eqs.states == () and eqs.input_derivatives == ("u",)
    assert "d/dt of u" in str(eqs.dependent[0])
    # source current i = C du/dt + u/R  (i = 0.5 s + 0.5 in the Laplace domain)
    lin = eqs.linearize()
    assert lin.inputs == ("u", "u'")
    np.testing.assert_allclose(lin.D, [[0.5, 0.5]])
    assert "improper" in eqs.report()


@pytest.mark.parametrize("first", ["R1", "R2"])
def test_algebraic_loop_is_solved_exactly_whichever_resistor_is_chosen(first):
    rs = [("R1", "R", 1.0), ("R2", "R", 3.0)]
    if first == "R2":
        rs.reverse()
    bg = graph(
        [("C1", "C", 1.0), ("A", "0"), ("J", "1"), *rs, ("B", "0"), ("C2", "C", 2.0)],
        [("A", "C1"), ("A", "J"), ("J", "B"), ("B", "C2"), ("J", "R1"), ("J", "R2")],
    )
    eqs = derive_equations(bg)
    assert eqs.states == ("C1.q", "C2.q") and len(eqs.loops) == 1
    assert eqs.loops[0].elements == (first,)
    lin = eqs.linearize()
    # i = (q1/C1 - q2/C2)/(R1 + R2); dq1/dt = -i, dq2/dt = i
    np.testing.assert_allclose(lin.A, [[-0.25, 0.125], [0.25, -0.125]])


def test_symbolic_parameter_without_value_stays_symbolic_and_numeric_stage_lists_it():
    bg = BondGraph().add("V", "Se", input="u").add("J", "1").add("R1", "R", value="Rx").add("L1", "I", value=0.5)
    for a, b in [("V", "J"), ("J", "R1"), ("J", "L1")]:
        bg.connect(a, b)
    eqs = derive_equations(bg)
    assert sympy.Symbol("Rx", real=True) in eqs.parameters
    with pytest.raises(ParameterError, match="Rx") as info:
        eqs.linearize()
    assert info.value.names == ("Rx",)
    np.testing.assert_allclose(eqs.linearize(parameters={"Rx": 2.0}).A, [[-4.0]])


def test_parameter_shared_by_name(models_dir):
    eqs = derive_equations(load(models_dir / "tilt_conventional.yaml"))
    assert eqs.parameters[sympy.Symbol("N", real=True)] == 36.0009
