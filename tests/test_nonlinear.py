"""Nonlinear laws, modulated elements, fixed causality of the second kind."""

import numpy as np
import pytest
import sympy

from bondgraph import BondGraph, assign_causality, derive_equations, simulate
from bondgraph.derive.symbolic import SympyAlgebra
from bondgraph.errors import CausalConflictError


def S(name):
    return sympy.Symbol(name, real=True)


def crank():
    """A rotor J1 driving a slider of mass m through an MTF of modulus r cos(theta)."""
    bg = BondGraph("crank", parameters={"r": 0.5})
    bg.add("tau", "Se", input="tau").add("w", "1").add("J1", "I", value=2.0)
    bg.add("T", "MTF", modulus="r*cos(theta)").add("v", "1").add("m", "I", value=3.0)
    for a, b in [("tau", "w"), ("w", "J1"), ("w", "T"), ("T", "v"), ("v", "m")]:
        bg.connect(a, b)
    return bg.add_aux_state("theta", ("w", "J1"))


def test_dependent_inertia_behind_an_mtf_gives_the_configuration_dependent_mass_matrix():
    eqs = derive_equations(crank(), outputs=["w.f"])
    assert eqs.states == ("J1.p", "theta") and eqs.causality.dependent == ("m",)
    p, theta = eqs.state_symbols
    tau = eqs.input_symbols[0]
    J1, m, r = S("J1"), S("m"), S("r")
    w = p / J1
    c, s = sympy.cos(theta), sympy.sin(theta)
    # Lagrange: (J1 + m r^2 cos^2) w' = tau + m r^2 cos sin w^2, and p = J1 w
    want = J1 * (tau + m * r**2 * c * s * w**2) / (J1 + m * r**2 * c**2)
    assert sympy.simplify(eqs.rhs[0] - want) == 0
    assert sympy.simplify(eqs.rhs[1] - w) == 0
    assert eqs.mass_matrix is not None and eqs.mass_matrix.has(theta)


def test_crank_conserves_energy_without_friction():
    eqs = derive_equations(crank(), outputs=["w.f"])
    result = simulate(eqs, 5.0, x0={"J1.p": 2.0, "theta": 0.3}, u={"tau": 0.0}, rtol=1e-10, atol=1e-12)
    w = result["J1.p"] / 2.0
    energy = 0.5 * (2.0 + 3.0 * 0.25 * np.cos(result["theta"]) ** 2) * w**2
    assert np.max(np.abs(energy / energy[0] - 1)) < 1e-6


def test_linearization_includes_the_derivative_of_the_modulus():
    # a gravity torque m g l sin(theta) through an MTF: d/dtheta = m g l cos(theta)
    bg = BondGraph("pendulum", parameters={"l": 1.0, "g": 9.81})
    bg.add("w", "1").add("J", "I", value=1.0).add("T", "MTF", modulus="l*sin(theta)")
    bg.add("v", "1").add("G", "Se", value="g")
    for a, b in [("w", "J"), ("w", "T"), ("T", "v"), ("v", "G")]:
        bg.connect(a, b)
    bg.add_aux_state("theta", ("w", "J"))
    eqs = derive_equations(bg)
    hanging = eqs.linearize(at={"theta": 0.0}).A
    inverted = eqs.linearize(at={"theta": np.pi}).A
    assert hanging[0, 1] == pytest.approx(-9.81) and inverted[0, 1] == pytest.approx(9.81)
    assert hanging[1, 0] == pytest.approx(1.0)


def test_nonlinear_spring_law_stays_symbolic():
    bg = BondGraph("spring").add("F", "Se", input="F").add("j", "1").add("M", "I", value=1.0)
    bg.add("K", "C", law="k*q + k3*q**3", params={"k": 4.0, "k3": 1.0})
    for a, b in [("F", "j"), ("j", "M"), ("j", "K")]:
        bg.connect(a, b)
    eqs = derive_equations(bg)
    q = eqs.state_symbols[1]
    assert sympy.simplify(eqs.rhs[0] - (eqs.input_symbols[0] - S("K.k") * q - S("K.k3") * q**3)) == 0
    assert eqs.linearize(at={"K.q": 2.0}).A[0, 1] == pytest.approx(-(4.0 + 3 * 4.0))


def test_conductance_law_and_inverted_resistance_law():
    # a diode-like conductance f = Is*(exp(e/Vt) - 1) in parallel with a capacitor
    bg = BondGraph("diode").add("J", "0").add("C1", "C", value=1e-3)
    bg.add("D", "R", conductance_law="Is*(exp(e/Vt) - 1)", params={"Is": 1e-3, "Vt": 0.5})
    bg.connect("J", "C1")
    bg.connect("J", "D")
    eqs = derive_equations(bg)
    q = eqs.state_symbols[0]
    want = -S("D.Is") * (sympy.exp(q / S("C1") / S("D.Vt")) - 1)
    assert sympy.simplify(eqs.rhs[0] - want) == 0


def test_non_invertible_resistor_gets_fixed_causality_and_a_conflict_is_reported():
    # a Coulomb-like friction e = F0*sign(f) can only be evaluated from the flow;
    # an effort source on the same 0-junction forces it the other way
    bg = BondGraph("friction").add("E", "Se", input="u").add("J", "0")
    bg.add("Rf", "R", law="F0*sign(f)", params={"F0": 2.0})
    bg.connect("E", "J")
    bg.connect("J", "Rf")
    fixed = SympyAlgebra(bg, []).one_way_resistors()
    assert fixed == {"Rf": "e"}
    with pytest.raises(CausalConflictError, match="Rf"):
        assign_causality(bg, fixed=fixed)
    with pytest.raises(CausalConflictError):
        derive_equations(bg)


def test_modulated_source_with_a_time_function():
    bg = BondGraph("rc").add("V", "MSe", value="2*heaviside(t - 0.1)").add("J", "1")
    bg.add("R1", "R", value=1.0).add("C1", "C", value=1.0)
    for a, b in [("V", "J"), ("J", "R1"), ("J", "C1")]:
        bg.connect(a, b)
    eqs = derive_equations(bg, outputs=["C1.e"])
    assert eqs.inputs == ()
    result = simulate(eqs, np.linspace(0, 3, 301), method="RK45", rtol=1e-10, atol=1e-12, max_step=0.01)
    t = result.t
    want = np.where(t > 0.1, 2 * (1 - np.exp(-(t - 0.1))), 0.0)
    np.testing.assert_allclose(result["C1.e"], want, atol=2e-4)


def nonlinear_loop():
    """A capacitor discharging through a linear resistor R1 in series with a cubic resistor.

    Between the capacitor's 0-junction and ground the two resistors carry one
    current i with q/C = R1 i + a i^3: no storage fixes i, so it is an
    algebraic loop, and a cubic has no single real closed form for sympy.
    """
    bg = BondGraph("loop").add("J0", "0").add("C1", "C", value=1.0).add("J1", "1")
    bg.add("R1", "R", value=1.0).add("Rn", "R", law="a*f**3", params={"a": 1.0})
    for a, b in [("J0", "C1"), ("J0", "J1"), ("J1", "R1"), ("J1", "Rn")]:
        bg.connect(a, b)
    return bg


def test_nonlinear_loop_is_solved_by_newton_inside_the_right_hand_side():
    eqs = derive_equations(nonlinear_loop(), outputs=["R1.f"])
    assert eqs.loops and eqs.loops[0].implicit and len(eqs.algebraic) == 1
    assert "Newton" in eqs.report()
    model = eqs.numeric()
    for q in (0.5, 2.0, -3.0):
        roots = np.roots([1.0, 0.0, 1.0, -q])  # i^3 + i = q
        i = float(roots[np.argmin(abs(roots.imag))].real)
        assert model.rhs(0.0, np.array([q]))[0] == pytest.approx(-i, rel=1e-10)
        assert model.output(0.0, np.array([q]))[0] == pytest.approx(i, rel=1e-10)
    # linearization by the implicit-function theorem: di/dq = 1/(1 + 3 a i^2)
    q0 = 2.0  # i = 1
    assert eqs.linearize(at={"C1.q": q0}).A[0, 0] == pytest.approx(-1.0 / (1.0 + 3.0))
    assert model.jacobian(0.0, np.array([q0]))[0, 0] == pytest.approx(-0.25, rel=1e-9)


def test_nonlinear_loop_simulates():
    eqs = derive_equations(nonlinear_loop())
    result = simulate(eqs, 2.0, x0={"C1.q": 2.0}, rtol=1e-10, atol=1e-12)
    q = result["C1.q"]
    assert q[-1] < q[0] and np.all(np.diff(q) <= 1e-12)
