"""Every symbolic stage is bounded: expressions short to write never take minutes or gigabytes.

Each case here used to run for minutes (or raise MemoryError); each now
finishes at once with a correct result, a cheaper but equivalent form, or a
refusal that names the limit. Times are in benchmarks/, not here.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy

import bondgraph as bgt
from bondgraph.derive import budget
from bondgraph.expr import MAX_EXTREMUM_ARGUMENTS, MAX_TOWER


def parallel_branches(k: int) -> bgt.BondGraph:
    """A current source into k parallel series-RLC branches (one inertia is dependent)."""
    bg = bgt.BondGraph("branches").add("S", "Sf", input="u").add("N", "0")
    bg.connect("S", "N")
    for i in range(k):
        bg.add(f"J{i}", "1").add(f"R{i}", "R", value=float(i + 1))
        bg.add(f"L{i}", "I", value=0.1 * (i + 1)).add(f"C{i}", "C", value=0.01 * (i + 2))
        bg.connect("N", f"J{i}")
        for element in ("R", "L", "C"):
            bg.connect(f"J{i}", f"{element}{i}")
    return bg


def admittance_zeros(k: int) -> np.ndarray:
    """Zeros of the parallel admittance sum_i C_i s / (L_i C_i s^2 + R_i C_i s + 1), by hand.

    The node voltage is Z(s) u with Z = 1 / sum Y_i, so the poles of the model
    are the zeros of sum Y_i: 2k - 1 of them (the numerator has degree 2k - 1).
    """
    numerator = np.zeros(1)
    denominators = []
    for i in range(k):
        R, L, C = float(i + 1), 0.1 * (i + 1), 0.01 * (i + 2)
        denominators.append(np.array([L * C, R * C, 1.0]))
    for i in range(k):
        term = np.array([0.01 * (i + 2), 0.0])  # C_i s
        for j in range(k):
            if j != i:
                term = np.polymul(term, denominators[j])
        numerator = np.polyadd(numerator, term)
    return np.roots(numerator)


@pytest.mark.slow
@pytest.mark.parametrize("k", [4, 8])
def test_parallel_branches_derive_with_the_poles_of_the_admittance(k: int) -> None:
    bg = parallel_branches(k)
    eqs = bgt.derive_equations(bg)
    assert eqs.order == 2 * k - 1
    assert eqs.mass_matrix is not None and eqs.mass_matrix.shape == (1, 1)  # one dependent inertia
    lin = eqs.linearize()
    sparse = bgt.sparse_linearize(bg).A
    np.testing.assert_allclose(lin.A, getattr(sparse, "toarray", lambda: sparse)(), rtol=1e-9, atol=1e-9)
    found = list(np.linalg.eigvals(lin.A))
    for zero in admittance_zeros(k):  # as multisets: each expected value takes its nearest match
        nearest = min(range(len(found)), key=lambda i: abs(found[i] - zero))
        assert abs(found.pop(nearest) - zero) < 1e-7 * max(1.0, abs(zero))
    assert found == []
    latex = eqs.latex()
    assert latex.startswith(r"\begin{aligned}") and latex.count(r"\dot{") >= 2 * k - 1


@pytest.mark.slow
def test_a_large_mass_matrix_is_solved_in_the_dependent_rates_only() -> None:
    eqs = bgt.derive_equations(parallel_branches(6))
    (dependent,) = eqs.dependent
    L = {s.name: s for s in eqs.parameters}
    # d(f5)/dt = u' - sum p_i'/L_i reflects every branch onto L5: M = 1 + sum_{i<5} L5/L_i
    expected = 1 + sum(L["L5"] / L[f"L{i}"] for i in range(5))
    assert sympy.simplify(eqs.mass_matrix[0, 0] - expected) == 0
    assert f"d({dependent.variable})/dt" in eqs.report()


def law_model(law: str, **params: float) -> bgt.BondGraph:
    """A resistor with ``law`` (effort of flow) in series with a unit inertia, driven by effort u."""
    bg = bgt.BondGraph("law").add("V", "Se", input="u").add("J", "1")
    bg.add("R", "R", law=law, params=params or None).add("L", "I", value=1.0)
    for tail, head in [("V", "J"), ("J", "R"), ("J", "L")]:
        bg.connect(tail, head)
    return bg


def test_latex_of_a_sum_of_four_hundred_parameters_is_written_unfactored() -> None:
    law = "(" + "+".join(f"p{i}" for i in range(400)) + ")*f"  # 1894 characters
    eqs = bgt.derive_equations(law_model(law, **{f"p{i}": 1.0 + i for i in range(400)}))
    latex = eqs.latex()
    assert all(f"p_{{{i}, R}}" in latex for i in (0, 199, 399))  # R's own constants R.p0 ...
    assert eqs.linearize().A[0, 0] == pytest.approx(-sum(1.0 + i for i in range(400)))


def test_latex_of_a_high_power_keeps_the_power() -> None:
    eqs = bgt.derive_equations(law_model("(k + 1)**1000*f", k=0.001))
    assert r"\left(k_{R} + 1\right)^{1000}" in eqs.latex()
    assert eqs.linearize().A[0, 0] == pytest.approx(-(1.001**1000))


def test_power_towers_are_refused_where_they_are_written() -> None:
    with pytest.raises(bgt.ModelFileError, match=r"tower of 4 powers.*at most 3 levels") as caught:
        bgt.loads(
            "elements:\n  - {name: V, type: Se, input: u}\n  - {name: J, type: '1'}\n"
            "  - {name: R, type: R, law: 'k**k**k**k**k*f', params: {k: 3}}\n"
            "  - {name: L, type: I, value: 1}\nbonds: [[V, J], [J, R], [J, L]]\n"
        )
    assert "line 4" in str(caught.value) and "'R'" in str(caught.value)
    for text in ("exp(exp(exp(x)))", "exp(k**k**k)", "x**y**z**w"):
        with pytest.raises(bgt.ModelFileError, match="tower"):
            bgt.expr.parse_expression(text)
    assert MAX_TOWER == 3
    assert bgt.expr.parse_expression("exp(exp(x))") == sympy.exp(sympy.exp(sympy.Symbol("x")))


def test_a_tower_of_allowed_height_that_overflows_is_refused_by_name() -> None:
    bg = bgt.BondGraph("tall", parameters={"k": 7.0}).add("V", "Se", input="u").add("J", "1")
    bg.add("R1", "R", value="exp(exp(k))").add("C1", "C", value=1.0)
    for tail, head in [("V", "J"), ("J", "R1"), ("J", "C1")]:
        bg.connect(tail, head)
    with pytest.raises(bgt.ParameterError, match="R1"):
        bgt.derive_equations(bg).linearize()


def test_min_and_max_take_a_bounded_number_of_arguments() -> None:
    nine = ", ".join(f"{i + 1}*f" for i in range(MAX_EXTREMUM_ARGUMENTS + 1))
    with pytest.raises(bgt.ModelFileError, match=f"at most {MAX_EXTREMUM_ARGUMENTS}"):
        bgt.expr.parse_expression(f"min({nine})")
    with pytest.raises(bgt.ModelFileError, match="count together"):
        bgt.expr.parse_expression("max(f, 2*f, 3*f, 4*f, max(5*f, 6*f, 7*f, 8*f, 9*f))")


def test_the_slope_of_min_at_a_tie_is_a_one_sided_slope_with_a_note() -> None:
    # e = min(f, 2 f, ..., 8 f): slope 1 for f > 0, 8 for f < 0; with L = 1, A = -slope
    eqs = bgt.derive_equations(law_model("min(" + ", ".join(f"{i + 1}*f" for i in range(8)) + ")"))
    assert eqs.linearize(at={"L.p": 0.5}).A[0, 0] == pytest.approx(-1.0)
    assert eqs.linearize(at={"L.p": -0.5}).A[0, 0] == pytest.approx(-8.0)
    at_tie = eqs.linearize(at={"L.p": 0.0})
    assert at_tie.A[0, 0] in (-1.0, -8.0)  # one side's slope, never a blend of them
    assert any("tie" in note for note in at_tie.notes)
    smooth = eqs.linearize(at={"L.p": 0.5})
    assert not any("tie" in note for note in smooth.notes)


def test_twice_nested_exponential_laws_derive_and_linearize() -> None:
    eqs = bgt.derive_equations(law_model("exp(exp(f)) - exp(1)"))
    # d/df exp(exp(f)) = exp(f) exp(exp(f)); at f = 0 that is e
    assert eqs.linearize().A[0, 0] == pytest.approx(-np.e)


def test_the_budget_estimates_expanded_size_before_expanding() -> None:
    k, x, y = sympy.symbols("k x y")
    assert budget.affordable(k * x + y)
    assert not budget.affordable((k + 1) ** 1000)
    eight_sums = sympy.Mul(*[sum(sympy.symbols(f"a{i}_0:4")) for i in range(8)])  # 4**8 terms
    assert not budget.affordable(eight_sums)
    assert budget.cancel(eight_sums) is eight_sums
    assert budget.factor(x**2 - y**2) == (x - y) * (x + y)
    many = sum(sympy.symbols(f"p0:{budget.SYMBOLS + 1}"))
    assert budget.factor(many) is many


def test_singular_matrices_are_told_from_regular_ones_beyond_the_exact_size() -> None:
    a, b, c = sympy.symbols("a b c", positive=True)
    regular = sympy.Matrix([[1 + a / b, a / c, a], [b, 1, c / a], [0, b, 1 + c]])
    rank_two = sympy.Matrix([[a, b, c], [2 * a, 2 * b, 2 * c], [1, a, b]])
    assert not budget.identically_singular(regular)
    assert budget.identically_singular(rank_two)
    assert budget.identically_singular(sympy.Matrix([[a, a], [b, b]]))
    assert not budget.identically_singular(sympy.Matrix([[a, 1], [1, a]]))  # singular at a = 1 only


@pytest.mark.slow
def test_transfer_function_of_eight_branches_with_numbers_is_the_parallel_impedance() -> None:
    eqs = bgt.derive_equations(parallel_branches(8), outputs=["N.e"])
    G = bgt.symbolic_transfer_function(eqs, "u", "N.e", values=True)
    s = sympy.Symbol("s")
    for point in (0.37j, 1.3 + 2j, 5j):
        admittance = sum(
            0.01 * (i + 2) * point / (0.1 * (i + 1) * 0.01 * (i + 2) * point**2 + (i + 1) * 0.01 * (i + 2) * point + 1)
            for i in range(8)
        )
        assert complex(G.subs(s, point)) == pytest.approx(1 / admittance, rel=1e-8)


def test_a_symbolic_transfer_function_too_large_to_form_is_refused_at_once() -> None:
    eqs = bgt.derive_equations(parallel_branches(3), outputs=["N.e"])
    with pytest.raises(bgt.ModelError, match=r"too large to form .* give values=True"):
        bgt.symbolic_transfer_function(eqs, "u", "N.e")
    small = bgt.symbolic_transfer_function(bgt.derive_equations(parallel_branches(1), outputs=["N.e"]), "u", "N.e")
    by_name = {str(x): x for x in small.free_symbols}
    L0, R0, C0, s = (by_name[n] for n in ("L0", "R0", "C0", "s"))
    assert sympy.simplify(small - (L0 * C0 * s**2 + R0 * C0 * s + 1) / (C0 * s)) == 0  # R + L s + 1/(C s)
