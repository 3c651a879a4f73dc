"""Correctness of the benchmark model generators (not timings).

The expected matrices are derived by hand from the junction equations of
the ladder, never taken from the engine's own output.
"""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest
import sympy

import bondgraph
from benchmarks.models import (
    chain,
    chain_storage_names,
    compliance_value,
    inertia_value,
    mesh,
    mesh_counts,
    resistance_value,
)

# chain(4), by hand. States x = [p1, q2, p3, q4]; f_k = p_k / I_k, e_k = q_k / C_k.
#   s1 (1-junction, common flow p1/I1):  u - dp1/dt - R1 p1/I1 - q2/C2 = 0
#   s2 (0-junction, common effort q2/C2): p1/I1 - dq2/dt - p3/I3 = 0
#   s3 (1-junction, common flow p3/I3):  q2/C2 - dp3/dt - R3 p3/I3 - q4/C4 = 0
#   s4 (0-junction, common effort q4/C4): p3/I3 - dq4/dt - q4/(C4 RL) = 0
I1, I3, R1, R3, C2, C4, RL = 1.01, 1.03, 0.301, 0.303, 0.52, 0.54, 1.0
CHAIN4_A = np.array([
    [-R1 / I1, -1 / C2, 0.0, 0.0],
    [1 / I1, 0.0, -1 / I3, 0.0],
    [0.0, 1 / C2, -R3 / I3, -1 / C4],
    [0.0, 0.0, 1 / I3, -1 / (C4 * RL)],
])
CHAIN4_B = np.array([[1.0], [0.0], [0.0], [0.0]])


def expected_chain_a(n: int) -> np.ndarray:
    """The tridiagonal A of chain(n), row by row from the junction at each storage."""
    a = np.zeros((n, n))
    for k in range(1, n + 1):
        row = k - 1
        if k % 2:  # inertia on a 1-junction: efforts from the neighbouring compliances
            a[row, row] = -resistance_value(k) / inertia_value(k)
            if k > 1:
                a[row, row - 1] = 1 / compliance_value(k - 1)
            if k < n:
                a[row, row + 1] = -1 / compliance_value(k + 1)
        else:  # compliance on a 0-junction: flows from the neighbouring inertias
            a[row, row - 1] = 1 / inertia_value(k - 1)
            if k < n:
                a[row, row + 1] = -1 / inertia_value(k + 1)
    last = n - 1
    if n % 2:  # the load resistor in series with the last inertia
        a[last, last] -= 1.0 / inertia_value(n)
    else:  # the load resistor across the last compliance
        a[last, last] -= 1.0 / compliance_value(n)
    return a


def state_names(n: int) -> tuple[str, ...]:
    return tuple(f"{name}.p" if name.startswith("I") else f"{name}.q" for name in chain_storage_names(n))


@pytest.mark.parametrize("n", [1, 2, 3, 4, 7, 12])
def test_chain_order_and_state_order(n: int) -> None:
    eqs = bondgraph.derive_equations(chain(n))
    assert eqs.order == n
    assert eqs.states == state_names(n)
    assert eqs.inputs == ("u",)
    assert eqs.causality.outcome == "integral"


def test_chain4_a_matrix_entrywise() -> None:
    system = bondgraph.derive_equations(chain(4)).linearize()
    assert system.A.shape == (4, 4)
    np.testing.assert_allclose(system.A, CHAIN4_A, rtol=1e-12, atol=0)
    np.testing.assert_allclose(system.B, CHAIN4_B, rtol=1e-12, atol=0)


def test_chain4_symbolic_rhs() -> None:
    eqs = bondgraph.derive_equations(chain(4))
    p1, q2, p3, q4 = eqs.state_symbols
    (u,) = eqs.input_symbols
    s = {name: sympy.Symbol(name, real=True) for name in ("I1", "I3", "R1", "R3", "C2", "C4", "RL")}
    expected = [
        u - s["R1"] * p1 / s["I1"] - q2 / s["C2"],
        p1 / s["I1"] - p3 / s["I3"],
        q2 / s["C2"] - s["R3"] * p3 / s["I3"] - q4 / s["C4"],
        p3 / s["I3"] - q4 / (s["C4"] * s["RL"]),
    ]
    for found, wanted in zip(eqs.rhs, expected, strict=True):
        assert sympy.simplify(found - wanted) == 0


def test_chain4_numbers_only_has_same_a_and_no_parameters() -> None:
    eqs = bondgraph.derive_equations(chain(4, symbolic=False))
    assert dict(eqs.parameters) == {}
    np.testing.assert_allclose(eqs.linearize().A, CHAIN4_A, rtol=1e-12, atol=0)


@pytest.mark.parametrize("n", [5, 8])
def test_chain_a_is_the_hand_tridiagonal(n: int) -> None:
    system = bondgraph.derive_equations(chain(n)).linearize()
    np.testing.assert_allclose(system.A, expected_chain_a(n), rtol=1e-12, atol=0)
    assert np.count_nonzero(np.triu(system.A, 2)) == 0
    assert np.count_nonzero(np.tril(system.A, -2)) == 0


def test_expected_chain_a_matches_the_written_out_chain4() -> None:
    np.testing.assert_allclose(expected_chain_a(4), CHAIN4_A, rtol=1e-15)


def test_chain_rejects_bad_size() -> None:
    with pytest.raises(ValueError, match="n >= 1"):
        chain(0)


@pytest.mark.parametrize(("rows", "cols"), [(1, 2), (2, 2), (2, 3), (3, 3)])
def test_mesh_order_is_storage_count_and_passive(rows: int, cols: int) -> None:
    bg = mesh(rows, cols)
    counts = mesh_counts(rows, cols)
    kinds = [e.kind for e in bg.elements]
    assert kinds.count("C") == counts["C"]
    assert kinds.count("I") == counts["I"]
    eqs = bondgraph.derive_equations(bg)
    assert eqs.order == counts["C"] + counts["I"] == counts["states"]
    assert eqs.causality.outcome == "integral"
    assert eqs.dependent == () and eqs.loops == ()
    eigenvalues = eqs.linearize().eigenvalues()
    assert len(eigenvalues) == counts["states"]
    assert np.all(eigenvalues.real < 0)


def test_mesh_has_loops_in_its_junction_structure() -> None:
    bg = mesh(2, 2)
    junctions = {e.name for e in bg.elements if e.kind in ("0", "1")}
    skeleton = nx.Graph((b.tail, b.head) for b in bg.bonds if {b.tail, b.head} <= junctions)
    assert len(nx.cycle_basis(skeleton)) == 1


def test_mesh_1x2_by_hand() -> None:
    # Nodes a = n_0_0, b = n_0_1 (C_a = 0.51, C_b = 0.52, G_a = 2.01, G_b = 2.02);
    # one edge h_0_0 with Lh = 1.01, Rh = 0.302; source resistance Rs = 0.301.
    # States [qa, qb, p]: ea = qa/Ca, eb = qb/Cb, i = p/L, source current (u - ea)/Rs.
    #   dqa/dt = (u - ea)/Rs - ea/Ga - i
    #   dqb/dt = i - eb/Gb
    #   dp/dt  = ea - Rh i - eb
    ca, cb, ga, gb, lh, rh, rs = 0.51, 0.52, 2.01, 2.02, 1.01, 0.302, 0.301
    a = np.array([
        [-1 / (ca * rs) - 1 / (ca * ga), 0.0, -1 / lh],
        [0.0, -1 / (cb * gb), 1 / lh],
        [1 / ca, -1 / cb, -rh / lh],
    ])
    b = np.array([[1 / rs], [0.0], [0.0]])
    system = bondgraph.derive_equations(mesh(1, 2)).linearize()
    assert system.states == ("C_0_0.q", "C_0_1.q", "Lh_0_0.p")
    np.testing.assert_allclose(system.A, a, rtol=1e-12, atol=0)
    np.testing.assert_allclose(system.B, b, rtol=1e-12, atol=0)


def test_generator_examples_run() -> None:
    import doctest

    import benchmarks.common
    import benchmarks.models

    for module in (benchmarks.models, benchmarks.common):
        failures, _ = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
        assert failures == 0, module.__name__


def test_cubic_chain_of_four_has_the_hand_written_right_hand_side() -> None:
    from benchmarks.models import cubic_chain

    model = bondgraph.derive_equations(cubic_chain(4)).numeric()
    assert tuple(model.states) == ("I1.p", "C2.q", "I3.p", "C4.q")
    p1, q2, p3, q4, u = 0.3, -0.7, 1.1, 0.4, 2.0
    e2 = q2 / C2 + 0.5 * q2**3  # the springs' stiffnesses are the linear chain's 1/C
    e4 = q4 / C4 + 0.5 * q4**3
    expected = [u - R1 * p1 / I1 - e2, p1 / I1 - p3 / I3, e2 - R3 * p3 / I3 - e4, p3 / I3 - e4 / RL]
    np.testing.assert_allclose(model.rhs(0.0, np.array([p1, q2, p3, q4]), np.array([u])), expected, rtol=1e-13)
