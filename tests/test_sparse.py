"""The sparse numeric path against hand-derived matrices, and the symbolic path against it.

Every expected matrix here is derived by hand from the laws of
convention_version 1, and checked a second time by the circuit or mechanics
law it stands for (often in the test itself: a characteristic polynomial, a
nodal matrix, a change of coordinates):

* 1-ports for the power into the element, ``f_in = +f`` when the bond points
  at it: C ``dq/dt = f_in, e = q/C``; I ``dp/dt = e_in, f_in = p/I``;
  R ``e = R f_in``; Se sets the effort, Sf the flow;
* TF (bond a in, bond b out, modulus m): ``e_a = m e_b, f_b = m f_a``;
  GY: ``e_a = r f_b, e_b = r f_a``;
* 0-junction: common effort, signed flows sum to 0 (+ for bonds pointing
  in); 1-junction: common flow, signed efforts sum to 0;
* states X.q, X.p of the integral storages in element order; an output X.e
  or X.f is the effort or flow on X's bond, the flow positive along its arrow.
"""

from pathlib import Path
from typing import Any, cast

import numpy as np
import pytest
import scipy.sparse
import yaml
from helpers import graph

from bondgraph import (
    ModelError,
    ParameterError,
    assign_causality,
    derive_equations,
    load,
    load_model,
    simulate,
    sparse_linearize,
)
from bondgraph.errors import AlgebraicLoopError
from bondgraph.linear import LinearSystem

MODELS = sorted((Path(__file__).resolve().parent.parent / "models").glob("*.yaml"))
# models the sparse path must refuse, with the words its ModelError must say
NONLINEAR = {
    "nonlinear_spring": "element 'K' has a nonlinear law",  # e = k q + k3 q^3
    "pendulum": "element 'T' (MTF) is modulated",  # v = l sin(theta) w
}


def check(system: LinearSystem, states, inputs, outputs, A, B, C, D) -> None:
    """Names in order, then A, B, C, D entry by entry to 1e-12."""
    assert (system.states, system.inputs, system.outputs) == (tuple(states), tuple(inputs), tuple(outputs))
    for key, want in zip("ABCD", (A, B, C, D)):
        got = np.asarray(getattr(system, key), dtype=float)
        want = np.asarray(want, dtype=float)
        assert got.shape == want.shape, (key, got.shape, want.shape)
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12, err_msg=f"matrix {key}")


def sorted_eigenvalues(a: np.ndarray) -> np.ndarray:
    return np.array(sorted(np.linalg.eigvals(a), key=lambda z: (z.real, z.imag)))


# -- series RLC ------------------------------------------------------------------------------
@pytest.mark.parametrize("reverse_r", [False, True], ids=["J->R1", "R1->J"])
@pytest.mark.parametrize("reverse_c", [False, True], ids=["J->C1", "C1->J"])
def test_series_rlc_with_either_half_arrow(reverse_r: bool, reverse_c: bool) -> None:
    # One 1-junction J, common flow i = p/L. Efforts signed +V (V -> J points in), and -e for
    # bonds pointing out of J, +e for bonds pointing in.
    #   L (J -> L):  dp/dt = e_L = u - e_R -/+ e_C
    #   R:  f_in = +i (J -> R) or -i (R -> J), e_R = R f_in; the junction sign flips with it,
    #       so the resistor always takes -R i from dp/dt: a positive resistor either way.
    #   C:  f_in = +i (J -> C) or -i (C -> J), dq/dt = f_in, e_C = q/C, junction sign -/+ e_C.
    # With s = +1 (J -> C) or -1 (C -> J):  dp/dt = u - R p/L - s q/C,  dq/dt = s p/L.
    # Kirchhoff: u = R i + L di/dt + v_C, C dv_C/dt = i, with v_C = s q/C: the same.
    # R = 3, L = 0.25, C = 0.2: R/L = 12, 1/L = 4, 1/C = 5.
    R, L, Cap = 3.0, 0.25, 0.2
    s = -1.0 if reverse_c else 1.0
    r_sign = -1.0 if reverse_r else 1.0  # R1.e is the bond effort: R f_in = -R i for R1 -> J
    bonds = [("V", "J"), ("R1", "J") if reverse_r else ("J", "R1"), ("J", "L1"),
             ("C1", "J") if reverse_c else ("J", "C1")]
    bg = graph([("V", "Se", "u"), ("J", "1"), ("R1", "R", R), ("L1", "I", L), ("C1", "C", Cap)], bonds)
    outputs = ["R1.e", "C1.e", "L1.f", "V.f", "C1.f"]
    check(
        sparse_linearize(bg, outputs=outputs, dense=True),
        ["L1.p", "C1.q"], ["u"], outputs,
        A=[[-R / L, -s / Cap], [s / L, 0.0]],
        B=[[1.0], [0.0]],
        C=[[r_sign * R / L, 0.0],  # R1.e = R f_in
           [0.0, 1.0 / Cap],       # C1.e = q/C whatever the arrow
           [1.0 / L, 0.0],         # L1.f = i
           [1.0 / L, 0.0],         # V.f = i (V -> J)
           [1.0 / L, 0.0]],        # C1.f = i: every bond of a 1-junction carries the common flow
        D=np.zeros((5, 1)),
    )
    # s^2 + (R/L) s + 1/(LC) = s^2 + 12 s + 20 = (s + 2)(s + 10), whatever the arrows
    a = sparse_linearize(bg, dense=True).A
    np.testing.assert_allclose(sorted_eigenvalues(a), [-10.0, -2.0], rtol=1e-12)


# -- ladders: two storages -------------------------------------------------------------------
def rc_ladder():
    # u -R1- node 1 (C1 to ground) -R2- node 2 (C2 to ground)
    return graph(
        [("V", "Se", "u"), ("A1", "1"), ("R1", "R", 2.0), ("Z1", "0"), ("C1", "C", 0.5),
         ("B1", "1"), ("R2", "R", 4.0), ("Z2", "0"), ("C2", "C", 0.25)],
        [("V", "A1"), ("A1", "R1"), ("A1", "Z1"), ("Z1", "C1"), ("Z1", "B1"), ("B1", "R2"), ("B1", "Z2"),
         ("Z2", "C2")],
    )


def test_rc_ladder_in_energy_coordinates() -> None:
    # A1: u - R1 i1 - q1/C1 = 0, so i1 = (u - q1/C1)/R1 (the flow of A1, bonds 1-3).
    # Z1: effort q1/C1; i1 - dq1/dt - i2 = 0.  B1: q1/C1 - R2 i2 - q2/C2 = 0.  Z2: dq2/dt = i2.
    #   dq1/dt = (u - q1/C1)/R1 - (q1/C1 - q2/C2)/R2,  dq2/dt = (q1/C1 - q2/C2)/R2
    # R1 = 2, C1 = 0.5, R2 = 4, C2 = 0.25: 1/(R1 C1) = 1, 1/(R2 C1) = 0.5, 1/(R2 C2) = 1.
    outputs = ["C2.e", "R2.f", "V.f"]
    check(
        sparse_linearize(rc_ladder(), outputs=outputs, dense=True),
        ["C1.q", "C2.q"], ["u"], outputs,
        A=[[-1.5, 1.0], [0.5, -1.0]],
        B=[[0.5], [0.0]],
        C=[[0.0, 4.0],    # C2.e = q2/C2
           [0.5, -1.0],   # R2.f = i2 = (2 q1 - 4 q2)/4
           [-1.0, 0.0]],  # V.f = i1 = (u - 2 q1)/2
        D=[[0.0], [0.0], [0.5]],
    )


def test_rc_ladder_in_coenergy_coordinates_is_the_nodal_analysis() -> None:
    # Node voltages v = (v1, v2): diag(C1, C2) dv/dt = -G v + [u/R1, 0] with the nodal
    # conductance matrix G = [[1/R1 + 1/R2, -1/R2], [-1/R2, 1/R2]].
    outputs = ["C2.e", "R2.f", "V.f"]
    capacitance, g = np.diag([0.5, 0.25]), np.array([[0.5 + 0.25, -0.25], [-0.25, 0.25]])
    a = -np.linalg.solve(capacitance, g)
    np.testing.assert_allclose(a, [[-1.5, 0.5], [1.0, -1.0]], rtol=1e-15)  # the nodal form by hand
    check(
        sparse_linearize(rc_ladder(), outputs=outputs, coordinates="coenergy", dense=True),
        ["C1.e", "C2.e"], ["u"], outputs,
        A=a,
        B=[[1.0 / (2.0 * 0.5)], [0.0]],  # 1/(R1 C1)
        C=[[0.0, 1.0], [0.25, -0.25], [-0.5, 0.0]],  # v2, (v1 - v2)/R2, (u - v1)/R1
        D=[[0.0], [0.0], [0.5]],
    )


def lc_ladder():
    # u - R1 - L1 in series, into C1 with a load R2 across it
    return graph(
        [("V", "Se", "u"), ("J", "1"), ("R1", "R", 1.0), ("L1", "I", 0.5), ("Z", "0"), ("C1", "C", 0.25),
         ("R2", "R", 2.0)],
        [("V", "J"), ("J", "R1"), ("J", "L1"), ("J", "Z"), ("Z", "C1"), ("Z", "R2")],
    )


def test_lc_ladder_in_both_coordinates() -> None:
    # J: i = p/L, dp/dt = u - R1 i - v with v = q/C (Z's effort).  Z: i - dq/dt - v/R2 = 0.
    #   dp/dt = u - (R1/L) p - q/C,  dq/dt = p/L - q/(R2 C)
    # R1 = 1, L = 0.5, C = 0.25, R2 = 2: R1/L = 2, 1/C = 4, 1/L = 2, 1/(R2 C) = 2.
    outputs = ["C1.e", "R2.f", "V.f"]
    energy = sparse_linearize(lc_ladder(), outputs=outputs, dense=True)
    check(
        energy, ["L1.p", "C1.q"], ["u"], outputs,
        A=[[-2.0, -4.0], [2.0, -2.0]],
        B=[[1.0], [0.0]],
        C=[[0.0, 4.0], [0.0, 2.0], [2.0, 0.0]],  # v = q/C, v/R2, i = p/L
        D=np.zeros((3, 1)),
    )
    # co-energy x = (i, v) = S (p, q) with S = diag(1/L, 1/C): A' = S A S^-1, B' = S B, C' = C S^-1.
    # By the circuit: L di/dt = u - R1 i - v, C dv/dt = i - v/R2.
    coenergy = sparse_linearize(lc_ladder(), outputs=[*outputs, "C1.q", "L1.p"], coordinates="coenergy", dense=True)
    check(
        coenergy, ["L1.f", "C1.e"], ["u"], [*outputs, "C1.q", "L1.p"],
        A=[[-2.0, -2.0], [4.0, -2.0]],  # [[-R1/L, -1/L], [1/C, -1/(R2 C)]]
        B=[[2.0], [0.0]],  # [1/L, 0]
        C=[[0.0, 1.0], [0.0, 0.5], [1.0, 0.0], [0.0, 0.25], [0.5, 0.0]],  # ..., q = C v, p = L i
        D=np.zeros((5, 1)),
    )
    scale = np.diag([2.0, 4.0])
    np.testing.assert_allclose(coenergy.A, scale @ energy.A @ np.linalg.inv(scale), rtol=1e-12)


# -- an algebraic loop -----------------------------------------------------------------------
def divider_in_a_tree():
    # R2 || R3 as a 0-junction P on the one current of the series circuit u, R1, C1
    return graph(
        [("V", "Se", "u"), ("J", "1"), ("R1", "R", 1.0), ("C1", "C", 0.5), ("P", "0"), ("R2", "R", 3.0),
         ("R3", "R", 6.0)],
        [("V", "J"), ("J", "R1"), ("J", "C1"), ("J", "P"), ("P", "R2"), ("P", "R3")],
    )


def divider_in_two_branches():
    # u -R1- node A; R2 and R3 as two branches from A to node B; C1 from B to ground
    return graph(
        [("V", "Se", "u"), ("S", "1"), ("R1", "R", 1.0), ("A", "0"), ("B2", "1"), ("R2", "R", 3.0),
         ("B3", "1"), ("R3", "R", 6.0), ("B", "0"), ("C1", "C", 0.5)],
        [("V", "S"), ("S", "R1"), ("S", "A"), ("A", "B2"), ("B2", "R2"), ("B2", "B"), ("A", "B3"),
         ("B3", "R3"), ("B3", "B"), ("B", "C1")],
    )


@pytest.mark.parametrize("build", [divider_in_a_tree, divider_in_two_branches])
def test_resistors_between_junctions_give_a_loop_solved_in_closed_form(build) -> None:
    # No storage between R1 and the pair R2 || R3: whichever causality R1 takes, its flow
    # depends on the pair's effort, which depends on R1's flow (an algebraic loop).
    # Closed form: one current i through R1 and the pair, the pair as R23 = R2 R3/(R2 + R3):
    #   i = (u - q/C)/(R1 + R23),  dq/dt = i,  i2 = R3/(R2 + R3) i,  i3 = R2/(R2 + R3) i.
    # Check by the node equation at A: (u - vA)/R1 = (vA - vB)/R2 + (vA - vB)/R3.
    # R1 = 1, R2 = 3, R3 = 6, C = 0.5: R23 = 2, i = (u - 2 q)/3, i2 = 2 i/3, i3 = i/3.
    R1, R2, R3, Cap = 1.0, 3.0, 6.0, 0.5
    total = R1 + R2 * R3 / (R2 + R3)
    bg = build()
    assert assign_causality(bg).arbitrary, "the graph is meant to hold an algebraic loop"
    outputs = ["R1.f", "R2.f", "R3.f", "C1.e"]
    i = np.array([-1.0 / (total * Cap), 1.0 / total])  # i as (coefficient of q, of u)
    check(
        sparse_linearize(bg, outputs=outputs, dense=True),
        ["C1.q"], ["u"], outputs,
        A=[[i[0]]],
        B=[[i[1]]],
        C=[[i[0]], [R3 / (R2 + R3) * i[0]], [R2 / (R2 + R3) * i[0]], [1.0 / Cap]],
        D=[[i[1]], [R3 / (R2 + R3) * i[1]], [R2 / (R2 + R3) * i[1]], [0.0]],
    )
    # the node equation at A holds with vA = u - R1 i and vB = q/C, for any q and u
    for q, u in ((1.0, 0.0), (0.0, 1.0), (0.7, -2.0)):
        current = i @ [q, u]
        va, vb = u - R1 * current, q / Cap
        assert (u - va) / R1 == pytest.approx((va - vb) / R2 + (va - vb) / R3, rel=1e-12, abs=1e-12)


# -- dependent storages ----------------------------------------------------------------------
def two_inertias_on_one_shaft():
    return graph(
        [("T", "Se", "u"), ("w", "1"), ("J1", "I", 1.5), ("J2", "I", 2.5), ("b", "R", 0.8)],
        [("T", "w"), ("w", "J1"), ("w", "J2"), ("w", "b")],
    )


def test_two_inertias_on_one_shaft_are_one_reflected_inertia() -> None:
    # w: common speed w = p1/J1 = p2/J2, so J2 is dependent: p2 = J2 p1/J1.
    # Torques: u - dp1/dt - dp2/dt - b w = 0, dp2/dt = (J2/J1) dp1/dt, hence
    #   (J1 + J2) dw/dt = u - b w   (Newton on the one shaft), dp1/dt = J1/(J1 + J2) (u - b p1/J1).
    # J1 = 1.5, J2 = 2.5, b = 0.8: J = 4.
    J1, J2, b = 1.5, 2.5, 0.8
    J = J1 + J2
    outputs = ["J2.p", "w.f", "b.e", "J2.e"]
    check(
        sparse_linearize(two_inertias_on_one_shaft(), outputs=outputs, dense=True),
        ["J1.p"], ["u"], outputs,
        A=[[-b / J]],
        B=[[J1 / J]],
        C=[[J2 / J1],                # J2.p = J2 w
           [1.0 / J1],               # w
           [b / J1],                 # friction torque b w
           [-(J2 / J) * b / J1]],    # J2.e = dp2/dt = J2 dw/dt = (J2/J)(u - b w)
        D=[[0.0], [0.0], [0.0], [J2 / J]],
    )
    coenergy = sparse_linearize(two_inertias_on_one_shaft(), outputs=["J2.p"], coordinates="coenergy", dense=True)
    check(coenergy, ["J1.f"], ["u"], ["J2.p"], A=[[-b / J]], B=[[1.0 / J]], C=[[J2]], D=[[0.0]])


def gear_pair(shaft_one_first: bool):
    # shaft 1 (J1, friction b1, driven by u) and shaft 2 (J2, b2) joined by a TF of modulus 3;
    # bond a of the TF comes from shaft 1, or from shaft 2
    tf = [("w1", "n"), ("n", "w2")] if shaft_one_first else [("w2", "n"), ("n", "w1")]
    return graph(
        [("T", "Se", "u"), ("w1", "1"), ("J1", "I", 2.0), ("b1", "R", 0.5), ("n", "TF", 3.0), ("w2", "1"),
         ("J2", "I", 5.0), ("b2", "R", 0.25)],
        [("T", "w1"), ("w1", "J1"), ("w1", "b1"), *tf, ("w2", "J2"), ("w2", "b2")],
    )


@pytest.mark.parametrize("shaft_one_first", [True, False], ids=["w1->TF->w2", "w2->TF->w1"])
def test_gear_pair_reflects_inertia_and_friction_with_the_square_of_the_ratio(shaft_one_first: bool) -> None:
    # TF: f_b = m f_a, e_a = m e_b. With bond a from shaft 1: w2 = n w1; from shaft 2: w1 = n w2.
    # Either way w2 = k w1 with k = n or 1/n, and J2 is dependent: p2 = J2 k w1.
    # Shaft 2: tau2 = J2 dw2/dt + b2 w2 (the torque the TF gives it); shaft 1 gets k tau2 back
    # (e_a = m e_b, or e_b = e_a/m). Newton on shaft 1:
    #   J1 dw1/dt = u - b1 w1 - k tau2  =>  (J1 + k^2 J2) dw1/dt = u - (b1 + k^2 b2) w1.
    # Energy check: (1/2) J1 w1^2 + (1/2) J2 (k w1)^2 = (1/2)(J1 + k^2 J2) w1^2.
    # J1 = 2, J2 = 5, n = 3, b1 = 0.5, b2 = 0.25: with k = 3, J = 47, b = 2.75 (the wrong
    # convention k = 1/3 would give J = 2.556, b = 0.528: the other direction's numbers).
    J1, J2, b1, b2, n = 2.0, 5.0, 0.5, 0.25, 3.0
    k = n if shaft_one_first else 1.0 / n
    J, b = J1 + k**2 * J2, b1 + k**2 * b2
    outputs = ["J2.f", "J2.p", "J2.e"]
    check(
        sparse_linearize(gear_pair(shaft_one_first), outputs=outputs, dense=True),
        ["J1.p"], ["u"], outputs,
        A=[[-b / J]],
        B=[[J1 / J]],
        C=[[k / J1],                 # w2 = k w1 = k p1/J1
           [J2 * k / J1],            # p2 = J2 w2
           [-J2 * k * b / (J * J1)]],  # J2.e = J2 dw2/dt = J2 k (u - b w1)/J
        D=[[0.0], [0.0], [J2 * k / J]],
    )
    coenergy = sparse_linearize(gear_pair(shaft_one_first), outputs=["J2.f"], coordinates="coenergy", dense=True)
    check(coenergy, ["J1.f"], ["u"], ["J2.f"], A=[[-b / J]], B=[[1.0 / J]], C=[[k]], D=[[0.0]])


def test_a_loop_and_a_dependent_storage_together() -> None:
    # T drives shaft w with J1 and J2 (J2 dependent: p2 = J2 p1/J1); the 0-junction A on w holds
    # C1 (effort q1/C1) and, through the 1-junction K with R1 and R2 in series (a loop), the
    # 0-junction B with C2.  w: u - dp1/dt - dp2/dt - q1/C1 = 0  =>  dp1/dt = J1/(J1+J2) (u - q1/C1)
    # K: q1/C1 - (R1 + R2) i - q2/C2 = 0.  A: p1/J1 - dq1/dt - i = 0.  B: dq2/dt = i.
    # J1 = 1, J2 = 3, C1 = 0.5, R1 = 1, R2 = 2, C2 = 0.25: i = (2 q1 - 4 q2)/3.
    bg = graph(
        [("T", "Se", "u"), ("w", "1"), ("J1", "I", 1.0), ("J2", "I", 3.0), ("A", "0"), ("C1", "C", 0.5),
         ("K", "1"), ("R1", "R", 1.0), ("R2", "R", 2.0), ("B", "0"), ("C2", "C", 0.25)],
        [("T", "w"), ("w", "J1"), ("w", "J2"), ("w", "A"), ("A", "C1"), ("A", "K"), ("K", "R1"), ("K", "R2"),
         ("K", "B"), ("B", "C2")],
    )
    outputs = ["J2.p", "R1.f", "w.f"]
    fast = sparse_linearize(bg, outputs=outputs, dense=True)
    check(
        fast, ["J1.p", "C1.q", "C2.q"], ["u"], outputs,
        A=[[0.0, -0.5, 0.0], [1.0, -2.0 / 3.0, 4.0 / 3.0], [0.0, 2.0 / 3.0, -4.0 / 3.0]],
        B=[[0.25], [0.0], [0.0]],
        C=[[3.0, 0.0, 0.0], [0.0, 2.0 / 3.0, -4.0 / 3.0], [1.0, 0.0, 0.0]],
        D=np.zeros((3, 1)),
    )
    slow = derive_equations(bg, outputs=outputs).linearize()
    for key in "ABCD":
        np.testing.assert_allclose(getattr(slow, key), getattr(fast, key), rtol=1e-12, atol=1e-12)


def test_source_imposed_dependency_in_the_sparse_path() -> None:
    # Se on the 0-junction of C1 and R1: C1 is fixed by the input, q = C u, so its current
    # needs du/dt: i = C du/dt + u/R (a Laplace admittance C s + 1/R).
    elements = [("V", "Se", "u"), ("J", "0"), ("C1", "C", 0.5), ("R1", "R", 2.0)]
    bg = graph(elements, [("V", "J"), ("J", "C1"), ("J", "R1")])
    fast = sparse_linearize(bg, outputs=["V.f"], dense=True)
    assert fast.states == () and fast.inputs == ("u", "u'")
    np.testing.assert_allclose(fast.D, [[0.5, 0.5]], rtol=1e-12)


# -- two-ports between storages --------------------------------------------------------------
def test_transformer_between_an_inductor_and_a_capacitor() -> None:
    # Bonds: 1 V->J1, 2 J1->R1, 3 J1->L1, 4 J1->T (a), 5 T->Z2 (b), 6 Z2->C2, 7 Z2->R2.
    # J1: i = p/L, dp/dt = u - R1 i - e4;  T: e4 = m e5 = m q/C2, f5 = m i;
    # Z2: m i - dq/dt - q/(R2 C2) = 0.
    #   dp/dt = u - (R1/L) p - (m/C2) q,  dq/dt = (m/L) p - q/(R2 C2)
    # m = 2, L = 0.5, R1 = 1, C2 = 0.25, R2 = 2.
    m, L, R1, C2, R2 = 2.0, 0.5, 1.0, 0.25, 2.0
    bg = graph(
        [("V", "Se", "u"), ("J1", "1"), ("R1", "R", R1), ("L1", "I", L), ("T", "TF", m), ("Z2", "0"),
         ("C2", "C", C2), ("R2", "R", R2)],
        [("V", "J1"), ("J1", "R1"), ("J1", "L1"), ("J1", "T"), ("T", "Z2"), ("Z2", "C2"), ("Z2", "R2")],
    )
    outputs = ["C2.e", "e4", "f5", "V.f"]
    system = sparse_linearize(bg, outputs=outputs, dense=True)
    check(
        system, ["L1.p", "C2.q"], ["u"], outputs,
        A=[[-2.0, -8.0], [4.0, -2.0]],
        B=[[1.0], [0.0]],
        C=[[0.0, 4.0], [0.0, 8.0], [4.0, 0.0], [2.0, 0.0]],  # q/C2, m q/C2, m p/L, p/L
        D=np.zeros((4, 1)),
    )
    # the secondary seen from the primary (v1 = m v2, i1 = i2/m): C2/m^2 across m^2 R2, in
    # series with R1 and L: s^2 + (R1/L + 1/(R' C')) s + (1 + R1/R')/(L C')
    c_ref, r_ref = C2 / m**2, m**2 * R2
    np.testing.assert_allclose(
        np.poly(system.A), [1.0, R1 / L + 1.0 / (r_ref * c_ref), (1.0 + R1 / r_ref) / (L * c_ref)], rtol=1e-12
    )


def test_gyrator_turns_a_capacitor_into_an_inductor() -> None:
    # Bonds: 1 V->J1, 2 J1->R1, 3 J1->C1, 4 J1->G (a), 5 G->Z2 (b), 6 Z2->C2, 7 Z2->R2.
    # Z2: effort q2/C2 (C2 integral) = e5 = r f4, so the current of J1 is i = q2/(r C2).
    # J1: e4 = u - R1 i - q1/C1;  G: e4 = r f5;  Z2: f5 - dq2/dt - q2/(R2 C2) = 0.
    #   dq1/dt = i = q2/(r C2),  dq2/dt = (u - R1 q2/(r C2) - q1/C1)/r - q2/(R2 C2)
    # r = 2, C2 = 0.5, R2 = 4, R1 = 1, C1 = 0.25: i = q2.
    r, C2, R2, R1, C1 = 2.0, 0.5, 4.0, 1.0, 0.25
    bg = graph(
        [("V", "Se", "u"), ("J1", "1"), ("R1", "R", R1), ("C1", "C", C1), ("G", "GY", r), ("Z2", "0"),
         ("C2", "C", C2), ("R2", "R", R2)],
        [("V", "J1"), ("J1", "R1"), ("J1", "C1"), ("J1", "G"), ("G", "Z2"), ("Z2", "C2"), ("Z2", "R2")],
    )
    outputs = ["V.f", "e4", "f5", "R2.f"]
    system = sparse_linearize(bg, outputs=outputs, dense=True)
    check(
        system, ["C1.q", "C2.q"], ["u"], outputs,
        A=[[0.0, 1.0], [-2.0, -1.0]],
        B=[[0.0], [0.5]],
        C=[[0.0, 1.0],     # i
           [-4.0, -1.0],   # e4 = u - R1 i - q1/C1
           [-2.0, -0.5],   # f5 = e4/r
           [0.0, 0.5]],    # q2/(C2 R2)
        D=[[0.0], [1.0], [0.5], [0.0]],
    )
    # seen from the primary, the gyrator gives impedance r^2 (1/R2 + s C2): a resistor r^2/R2
    # in series with an inductor r^2 C2, so the primary is a series RLC:
    # s^2 + (R/L) s + 1/(L C1) with R = R1 + r^2/R2, L = r^2 C2
    resistance, inductance = R1 + r**2 / R2, r**2 * C2
    np.testing.assert_allclose(np.poly(system.A), [1.0, resistance / inductance, 1.0 / (inductance * C1)], rtol=1e-12)


# -- the bundled models ----------------------------------------------------------------------
@pytest.mark.parametrize("path", MODELS, ids=[p.stem for p in MODELS])
@pytest.mark.parametrize("coordinates", ["energy", "coenergy"])
def test_sparse_and_symbolic_paths_agree_on_every_linear_model(path: Path, coordinates: str) -> None:
    bg = load(path)
    outputs = [*bg.outputs, *(f"{v}{b.number}" for b in bg.bonds for v in "ef")]
    if path.stem in NONLINEAR:
        with pytest.raises(ModelError, match="use derive_equations") as caught:
            sparse_linearize(bg, outputs=outputs, coordinates=coordinates)
        assert NONLINEAR[path.stem] in str(caught.value)
        return
    fast = sparse_linearize(bg, outputs=outputs, coordinates=coordinates, dense=True)
    slow = derive_equations(bg, outputs=outputs, coordinates=coordinates).linearize()
    assert (fast.states, fast.inputs, fast.outputs) == (slow.states, slow.inputs, slow.outputs)
    assert fast.states, "a model with no states says little"
    for key in "ABCD":
        np.testing.assert_allclose(getattr(fast, key), getattr(slow, key), rtol=1e-12, atol=1e-12, err_msg=key)


def test_matrices_are_sparse_by_default_and_match_the_hand_derived_quarter_car() -> None:
    path = next(p for p in MODELS if p.stem == "quarter_car")
    expected = yaml.safe_load(path.read_text(encoding="utf-8"))["expected"]
    lin = sparse_linearize(load(path))
    a, b = cast(Any, lin.A), cast(Any, lin.B)  # scipy.sparse arrays where LinearSystem names ndarray
    assert scipy.sparse.issparse(a) and scipy.sparse.issparse(b)
    assert a.nnz == np.count_nonzero(expected["A"]) == 10
    order = [lin.states.index(name) for name in expected["states"]]
    np.testing.assert_allclose(a.toarray()[np.ix_(order, order)], expected["A"], rtol=1e-12)
    np.testing.assert_allclose(b.toarray()[order, :], expected["B"], rtol=1e-12)


@pytest.mark.slow
def test_sparse_linear_simulation_matches_the_dense_one() -> None:
    lin = sparse_linearize(load_model("quarter_car"))
    dense = sparse_linearize(load_model("quarter_car"), dense=True)
    bump = {"u_vr": "heaviside(t) - heaviside(t - 0.05)"}
    fast = simulate(lin, 1.0, u=bump, max_step=0.01)
    assert fast.method == "BDF"
    # an explicit method at tight tolerances as the reference: independent of BDF, and a seventh of Radau's time
    exact = simulate(dense, 1.0, u=bump, method="DOP853", t_eval=fast.t, rtol=1e-10, atol=1e-12, max_step=0.01)
    scale = np.max(np.abs(exact.x), axis=1, keepdims=True)
    assert np.max(np.abs(fast.x - exact.x) / scale) < 1e-4


# -- models the sparse path once refused -------------------------------------------------------
def branches_on_two_nodes(with_r1: bool = True):
    # Two 0-junctions Z1, Z2 (efforts v1, v2) joined by four 1-junction branches; the half-arrows
    # say how each branch sees the nodes:
    #   B0, bare, both bonds out of it:              -v1 - v2 = 0, so v1 + v2 = 0; its flow g
    #   B1 with I1, Z2 -> B1 -> Z1:                  e_I1 = v2 - v1; flow i1 = p1/I1
    #   BR with R1, both node bonds out of it:       e_R1 = -(v1 + v2) = 0, so its flow is 0
    #   B3 with Se1 (in), I3, R2, C1 and both node bonds out of it:
    #       u - v1 - v2 - e_I3 - e_R2 - e_C1 = 0, so dp3/dt = u - R2 i3 - q/C1 (as v1 + v2 = 0)
    return graph(
        [("Z1", "0"), ("Z2", "0"), ("B0", "1"), ("B1", "1"), ("I1", "I", 0.5), ("B3", "1"), ("I3", "I", 2.0),
         ("R2", "R", 4.0), ("C1", "C", 0.25), ("Se1", "Se", "u"), *([("BR", "1"), ("R1", "R", 3.0)] * with_r1)],
        [("B0", "Z1"), ("B0", "Z2"), ("Z2", "B1"), ("B1", "Z1"), ("B1", "I1"), ("B3", "Z1"), ("B3", "Z2"),
         ("B3", "I3"), ("B3", "R2"), ("B3", "C1"), ("Se1", "B3"),
         *([("BR", "Z2"), ("BR", "Z1"), ("BR", "R1")] * with_r1)],
    )


@pytest.mark.parametrize("with_r1", [True, False], ids=["with R1", "without R1"])
def test_an_inertia_that_a_ring_of_branches_holds_at_zero(with_r1: bool) -> None:
    # The nodes' flow sums (every branch bond points into the nodes but B1 -> Z1 ... Z2 -> B1):
    #   Z1: g + i1 + i3 + 0 = 0,  Z2: g - i1 + i3 + 0 = 0,  so i1 = 0 and g = -i3.
    # I1 carries no flow: p1 = 0 (I1 is dependent), so dp1/dt = v2 - v1 = 0 and with v1 + v2 = 0
    # both node efforts are 0. What is left is the series circuit of B3:
    #   dp3/dt = u - (R2/I3) p3 - q/C1,  dq/dt = i3 = p3/I3
    # R2 = 4, I3 = 2, C1 = 0.25: R2/I3 = 2, 1/C1 = 4, 1/I3 = 0.5; s^2 + 2 s + 2: -1 +- j.
    # SCAP leaves I1 and I3 integral, and the loop of B0, Z1, Z2 comes out singular; with R1's
    # branch in the ring, the loop's equations held I3's state with a coefficient x - x = 0, so
    # the sparse path counted I3 among the storages the loop ties, made the wrong one (I3)
    # dependent and refused the model.
    bg = branches_on_two_nodes(with_r1)
    outputs = ["I1.p", "I3.f", "C1.e", "R2.e", "Se1.f", "Z1.e", "Z2.e"]
    fast = sparse_linearize(bg, outputs=outputs, dense=True)
    check(
        fast, ["I3.p", "C1.q"], ["u"], outputs,
        A=[[-2.0, -4.0], [0.5, 0.0]],
        B=[[1.0], [0.0]],
        C=[[0.0, 0.0],   # I1.p = 0
           [0.5, 0.0],   # i3 = p3/I3
           [0.0, 4.0],   # q/C1
           [2.0, 0.0],   # R2 i3 = R2 p3/I3
           [0.5, 0.0],   # Se1 -> B3: the flow of B3
           [0.0, 0.0],   # v1
           [0.0, 0.0]],  # v2
        D=np.zeros((7, 1)),
    )
    assert fast.notes == ()
    slow = derive_equations(bg, outputs=outputs).linearize()
    for key in "ABCD":
        np.testing.assert_allclose(getattr(fast, key), getattr(slow, key), rtol=1e-12, atol=1e-12, err_msg=key)
    np.testing.assert_allclose(sorted_eigenvalues(fast.A), [-1.0 - 1.0j, -1.0 + 1.0j], rtol=1e-12)


def five_branches_on_two_nodes():
    # C1, C3, I1, I2, I4, one branch each, between two nodes, with the half-arrows drawn at random
    return graph(
        [("Z1", "0"), ("Z2", "0"), ("O1", "1"), ("C1", "C", 1.0), ("O2", "1"), ("O3", "1"), ("I1", "I", 1.0),
         ("I2", "I", 1.0), ("I4", "I", 1.0), ("O5", "1"), ("C3", "C", 1.0), ("O4", "1")],
        [("O5", "Z2"), ("O5", "Z1"), ("C3", "O5"), ("O2", "Z2"), ("O3", "I2"), ("O4", "Z2"), ("O4", "I4"),
         ("O4", "Z1"), ("O2", "C1"), ("Z2", "O1"), ("O2", "Z1"), ("O1", "I1"), ("Z1", "O3"), ("O3", "Z2"),
         ("Z1", "O1")],
    )


def test_storages_tied_in_a_ring_of_branches_give_the_symbolic_paths_model() -> None:
    # Found by the descriptor-system oracle (test_oracle.py): the symbolic path makes C3 and I2
    # dependent (C3.q = -C1.q C3/C1, I2.p = 0) and keeps C1, I1, I4; the sparse path refused it.
    bg = five_branches_on_two_nodes()
    outputs = [f"{v}{n}" for n in range(1, 16) for v in "ef"] + ["C3.q", "I2.p"]
    fast = sparse_linearize(bg, outputs=outputs, dense=True)
    slow = derive_equations(bg, outputs=outputs).linearize()
    assert fast.states == slow.states == ("C1.q", "I1.p", "I4.p")
    for key in "ABCD":
        np.testing.assert_allclose(getattr(fast, key), getattr(slow, key), rtol=1e-12, atol=1e-12, err_msg=key)
    # the pencil of the graph has det(sE - A) of degree 3 with roots 0 and +-j (test_oracle.py)
    np.testing.assert_allclose(sorted_eigenvalues(fast.A), [-1.0j, 0.0, 1.0j], atol=1e-12)


def test_input_derivatives_come_in_the_order_the_symbolic_path_gives_them() -> None:
    # F2 (input v) and F1 (input u) each drive the common flow of a 1-junction with an inertia,
    # both joined at Z with R to ground. Each inertia is fixed by its source: p2 = L2 v, p1 = L1 u.
    # Z: the flows v and u go into R: e_Z = R (u + v). The sources' efforts:
    #   F1.e = e_Z + dp1/dt = R u + R v + L1 u',  F2.e = R u + R v + L2 v'
    # The inputs are v, u in element order; their derivatives are named as the outputs need them,
    # u' first (F1.e), on both paths. R = 1, L1 = 0.5, L2 = 2.
    bg = graph(
        [("F2", "Sf", "v"), ("w2", "1"), ("L2", "I", 2.0), ("F1", "Sf", "u"), ("w1", "1"), ("L1", "I", 0.5),
         ("R", "R", 1.0), ("Z", "0")],
        [("F2", "w2"), ("w2", "L2"), ("w2", "Z"), ("F1", "w1"), ("w1", "L1"), ("w1", "Z"), ("Z", "R")],
    )
    outputs = ["F1.e", "F2.e"]
    fast = sparse_linearize(bg, outputs=outputs, dense=True)
    check(
        fast, [], ["v", "u", "u'", "v'"], outputs,
        A=np.zeros((0, 0)), B=np.zeros((0, 4)), C=np.zeros((2, 0)),
        D=[[1.0, 1.0, 0.5, 0.0],
           [1.0, 1.0, 0.0, 2.0]],
    )
    slow = derive_equations(bg, outputs=outputs).linearize()
    assert slow.inputs == fast.inputs
    np.testing.assert_allclose(slow.D, fast.D, rtol=1e-12)


# -- when the sparse algebra cannot decide --------------------------------------------------------
def test_a_refusal_on_a_coefficient_that_may_be_rounding_is_derived_symbolically(monkeypatch, capfd) -> None:
    # With the sums of before, which kept x - x as a coefficient 0, the ring of branches above is
    # refused again, on that coefficient: the symbolic path decides, and the sparse algebra takes
    # its causality.
    import bondgraph.derive.sparse as sparse

    def keeping_zeros(self: sparse.LinearForm, other: object) -> sparse.LinearForm:
        out = sparse.LinearForm(self)
        for key, value in sparse._form(other).items():
            out[key] = out.get(key, 0.0) + value
        return out

    monkeypatch.setattr(sparse.LinearForm, "__add__", keeping_zeros)
    monkeypatch.setattr(sparse.LinearForm, "__radd__", keeping_zeros)
    monkeypatch.setattr(sparse, "_cancelled", lambda value, scale: False)
    bg = branches_on_two_nodes()
    outputs = ["I1.p", "I3.f", "C1.e"]
    got = sparse_linearize(bg, outputs=outputs)
    assert scipy.sparse.issparse(got.A)
    (note,) = got.notes
    assert note.startswith("sparse_linearize: SingularLoopError") and "may be rounding" in note
    assert "causality of the symbolic derivation (dependent: I1)" in note
    slow = derive_equations(bg, outputs=outputs).linearize()
    for key in "ABCD":
        np.testing.assert_allclose(cast(Any, getattr(got, key)).toarray(), getattr(slow, key), atol=1e-12)
    # and where the sparse algebra cannot decide under that causality either, the symbolic matrices
    monkeypatch.setattr(sparse, "_sparse_system", _undecided)
    got = sparse_linearize(bg, outputs=outputs, dense=True)
    assert got.notes == ("sparse_linearize: undecided on purpose; derived symbolically instead",)
    assert (got.states, got.inputs, got.outputs) == (slow.states, slow.inputs, slow.outputs)
    for key in "ABCD":
        np.testing.assert_allclose(getattr(got, key), getattr(slow, key), atol=1e-12)
    assert capfd.readouterr() == ("", "")


def _undecided(*args: object) -> LinearSystem:
    import bondgraph.derive.sparse as sparse

    raise sparse._UndecidedError("undecided on purpose")


def refused_models():
    conflict = graph([("V", "Se", "u"), ("J", "0"), ("W", "Se", "w")], [("V", "J"), ("J", "W")])
    # Se1 on O1, whose other bonds Z1 -> O1 -> Z2 a bare bond Z2 -> Z1 short-circuits
    shorted = graph(
        [("Z1", "0"), ("O1", "1"), ("Z2", "0"), ("Se1", "Se", "u")],
        [("Z1", "O1"), ("O1", "Z2"), ("Z2", "Z1"), ("Se1", "O1")],
    )
    unknown = graph([("V", "Se", "u"), ("J", "1"), ("R1", "R", "k"), ("C1", "C", 1.0)],
                    [("V", "J"), ("J", "R1"), ("J", "C1")])
    return {"CausalConflictError": conflict, "AlgebraicLoopError": shorted, "ParameterError": unknown}


@pytest.mark.parametrize("doubtful", [False, True], ids=["as found", "every coefficient doubtful"])
@pytest.mark.parametrize("kind", ["CausalConflictError", "AlgebraicLoopError", "ParameterError"])
def test_a_model_error_is_raised_and_not_derived_symbolically(kind: str, doubtful: bool, monkeypatch) -> None:
    import bondgraph
    import bondgraph.derive.sparse as sparse

    if doubtful:  # a refusal is then never trusted: the symbolic path must refuse it too
        monkeypatch.setattr(sparse, "_DOUBT", float("inf"))
    with pytest.raises(getattr(bondgraph.errors, kind)):
        sparse_linearize(refused_models()[kind])


def test_a_loop_singular_at_the_values_given_is_refused() -> None:
    # Z1, Z2 share one effort e (the bare bond Z2 -> Z1); GY1 and GY2, r = 0.5 each, turn it into
    # the flow e/r twice, and O1 needs f = e/r = e/r: a loop whose equations hold e - e = 0 for
    # r1 = r2, so e is free. The symbolic path keeps r1, r2 as symbols and derives the model
    # (test_oracle.py pins that); at these values no model exists.
    bg = graph(
        [("O1", "1"), ("Z1", "0"), ("Z2", "0"), ("GY1", "GY", 0.5), ("GY2", "GY", 0.5)],
        [("Z1", "GY1"), ("GY1", "O1"), ("O1", "GY2"), ("GY2", "Z2"), ("Z2", "Z1")],
    )
    with pytest.raises(AlgebraicLoopError, match="singular algebraic loop"):
        sparse_linearize(bg)


def test_a_dependent_inertia_behind_a_capacitor_held_at_zero() -> None:
    # Nodes Z1, Z2 (efforts v1, v2); bonds 1 Z2->O4, 2 O2->Z1, 3 O1->Z2, 4 I3->O4, 5 Z2->O3,
    # 6 O4->Z1, 7 I1->O3, 8 Z1->O3, 9 I4->Z1, 10 O1->C1, 11 O2->Z2, 12 O1->Z1; every value 1.
    #   O2, bare, both bonds out:           -v1 - v2 = 0, its flow g
    #   O3 (I1), both node bonds in:        e7 = -(v1 + v2) = 0, so dp1/dt = 0; its flow f7 = -p1
    #   O1 (C1), both node bonds out:       e10 = -(v1 + v2) = 0, so q1 = 0: C1 dependent, dq1/dt = 0
    #   O4 (I3), Z2 -> O4 -> Z1:            e4 = v1 - v2 = 2 v1 = dp3/dt; its flow f4 = -p3
    #   I4 on Z1:                           dp4/dt = v1, f9 = -p4
    #   Z1: g - p3 + p1 - p4 + dq1/dt = 0,  Z2: g + p3 + p1 + dq1/dt = 0
    # so p4 = -2 p3 (I4 dependent, fixed through C1's rate), g = -(p1 + p3); dp4/dt = -2 dp3/dt
    # gives v1 = -4 v1: v1 = v2 = 0 and both states stay put, A = 0. The oracle's pencil agrees
    # (det(sE - A) = c s^2, test_oracle.py), and so does the symbolic path.
    bg = graph(
        [("C1", "C", 1.0), ("O2", "1"), ("O4", "1"), ("Z2", "0"), ("O3", "1"), ("I1", "I", 1.0), ("Z1", "0"),
         ("O1", "1"), ("I4", "I", 1.0), ("I3", "I", 1.0)],
        [("Z2", "O4"), ("O2", "Z1"), ("O1", "Z2"), ("I3", "O4"), ("Z2", "O3"), ("O4", "Z1"), ("I1", "O3"),
         ("Z1", "O3"), ("I4", "Z1"), ("O1", "C1"), ("O2", "Z2"), ("O1", "Z1")],
    )
    outputs = ["I4.p", "C1.q", "Z1.e", "O2.f", "O3.f", "O4.f", "I4.f"]
    check(
        sparse_linearize(bg, outputs=outputs, dense=True),
        ["I1.p", "I3.p"], [], outputs,
        A=np.zeros((2, 2)), B=np.zeros((2, 0)),
        C=[[0.0, -2.0],    # p4 = -2 p3
           [0.0, 0.0],     # q1 = 0
           [0.0, 0.0],     # v1 = 0
           [-1.0, -1.0],   # g = -(p1 + p3)
           [-1.0, 0.0],    # f7 = -p1
           [0.0, -1.0],    # f4 = -p3
           [0.0, 2.0]],    # f9 = -p4
        D=np.zeros((7, 0)),
    )
    fast, slow = sparse_linearize(bg, outputs=outputs, dense=True), derive_equations(bg, outputs=outputs).linearize()
    assert fast.states == slow.states
    for key in "ABCD":
        np.testing.assert_allclose(getattr(fast, key), getattr(slow, key), rtol=1e-12, atol=1e-12, err_msg=key)


@pytest.mark.parametrize("kind", ["TF", "GY"])
@pytest.mark.parametrize("value", [0.0, "k"], ids=["0", "k = 0"])
def test_a_two_port_of_modulus_zero_is_refused_on_both_paths(kind: str, value: object) -> None:
    # TF: f_b = m f_a and e_a = m e_b, so m = 0 cuts the graph in two and e_b = e_a / m has no value;
    # GY: f = e / r. The sparse path gave A = 0 (TF) or a ZeroDivisionError (GY).
    bg = graph(
        [("V", "Se", "u"), ("J", "1"), ("R1", "R", 1.0), ("T", kind, value), ("Z", "0" if kind == "TF" else "1"),
         ("C1", "C", 0.5)],
        [("V", "J"), ("J", "R1"), ("J", "T"), ("T", "Z"), ("Z", "C1")],
    )
    if value == "k":
        bg.set_parameter("k", 0.0)
    for derive in (lambda: sparse_linearize(bg), lambda: derive_equations(bg).linearize()):
        with pytest.raises(ParameterError, match=f"element 'T' \\({kind}\\): expected a nonzero modulus, found 0"):
            derive()


def test_a_value_that_is_a_parameter_name() -> None:
    # value: k with k = 2 (the sparse path raised AttributeError: a bare name replaced by its
    # number is a float, not an expression). RC: dq/dt = (u - q/C)/R, R = 2, C = 0.5: A = -1.
    bg = graph(
        [("V", "Se", "u"), ("J", "1"), ("R1", "R", "k"), ("C1", "C", 0.5)], [("V", "J"), ("J", "R1"), ("J", "C1")]
    )
    bg.set_parameter("k", 2.0)
    check(sparse_linearize(bg, dense=True), ["C1.q"], ["u"], [], A=[[-1.0]], B=[[0.5]], C=np.zeros((0, 1)),
          D=np.zeros((0, 1)))
