"""An element's ``params`` are its own constants: ``A.K`` in the equations, in every study, in LaTeX.

Two elements may each have a ``K`` of their own value, for written and
default laws alike; inside its element a key hides the shared parameter of
its name; the keys ``e``, ``f``, ``p``, ``q`` (the element's variables) are
refused. Every expected value here is worked out by hand from the junction
laws.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy

import bondgraph as bgt
from bondgraph import BondGraph, ModelError, ModelFileError, derive_equations
from bondgraph.elements import CausalRule, ElementKind, ResistorLaw, register_kind, unregister_kind


def S(name: str) -> sympy.Symbol:
    return sympy.Symbol(name, real=True)


def two_resistors(shared: dict[str, float] | None = None, b_params: dict[str, float] | None = None) -> BondGraph:
    """E -> 1[A: e = K f, B: e = K f, L] with A's K = 1 and B's K = 2 (or ``b_params``)."""
    bg = BondGraph("two", parameters=shared or {}).add("V", "Se", input="E").add("J", "1")
    bg.add("A", "R", law="K*f", params={"K": 1.0})
    bg.add("B", "R", law="K*f", params={"K": 2.0} if b_params is None else b_params)
    bg.add("L", "I", value=0.5)
    for tail, head in [("V", "J"), ("J", "A"), ("J", "B"), ("J", "L")]:
        bg.connect(tail, head)
    return bg


def test_two_resistors_each_with_its_own_k_carry_the_current_e_over_one_plus_two() -> None:
    eqs = derive_equations(two_resistors(), outputs=["L.f"])
    assert dict(eqs.parameters) == {S("A.K"): 1.0, S("B.K"): 2.0, S("L"): 0.5}
    # one current f = p/L through both: dp/dt = E - (K_A + K_B) p/L
    p = S("L.p")
    assert sympy.simplify(eqs.rhs[0] - (S("E") - (S("A.K") + S("B.K")) * p / S("L"))) == 0
    assert eqs.linearize().A[0, 0] == pytest.approx(-(1.0 + 2.0) / 0.5)
    rest = bgt.find_equilibrium(eqs, {"E": 6.0})
    assert rest["L.p"] / 0.5 == pytest.approx(6.0 / (1.0 + 2.0))


def test_two_capacitors_with_their_own_cx_in_series() -> None:
    """E -> 1[C1: e = q/Cx (Cx = 2), C2: e = q/Cx (Cx = 0.5), R = 1]: one current through both."""
    bg = BondGraph("series").add("V", "Se", input="E").add("J", "1")
    bg.add("C1", "C", law="q/Cx", params={"Cx": 2.0}).add("C2", "C", law="q/Cx", params={"Cx": 0.5})
    bg.add("R", "R", value=1.0)
    for tail, head in [("V", "J"), ("J", "C1"), ("J", "C2"), ("J", "R")]:
        bg.connect(tail, head)
    eqs = derive_equations(bg)
    assert eqs.states == ("C1.q", "C2.q")
    assert {s.name: v for s, v in eqs.parameters.items()} == {"C1.Cx": 2.0, "C2.Cx": 0.5, "R": 1.0}
    # f = (E - q1/2 - q2/0.5)/R: at q1 = 1, q2 = 0.25, E = 3 both efforts are 0.5 and f = 2
    np.testing.assert_allclose(eqs.numeric().rhs(0.0, np.array([1.0, 0.25]), np.array([3.0])), [2.0, 2.0])
    # the series capacitance 1/(1/2 + 1/0.5) = 0.4 with R = 1: the modes 0 (charge shared) and -1/0.4
    np.testing.assert_allclose(sorted(eqs.linearize().eigenvalues().real), [-2.5, 0.0], atol=1e-12)


@pytest.mark.slow
def test_sweeping_one_elements_k_changes_that_element_only() -> None:
    """From rest, f(t) = E/(K_A + K_B) (1 - exp(-(K_A + K_B) t/L)), with K_B = 2 throughout."""
    eqs = derive_equations(two_resistors(), outputs=["L.f"])
    times = np.linspace(0.0, 0.4, 5)
    data = bgt.sweep(eqs, {"A.K": [1.0, 4.0]}, times, u={"E": 6.0})
    for k_a in (1.0, 4.0):
        total = k_a + 2.0
        want = 6.0 / total * (1.0 - np.exp(-total * times / 0.5))
        np.testing.assert_allclose(data["L.f"].sel({"A.K": k_a}).values, want, rtol=1e-6, atol=1e-9)


def test_simulate_set_parameter_and_fit_name_an_elements_constant_alike() -> None:
    eqs = derive_equations(two_resistors(), outputs=["L.f"])
    # the steady current E/(K_A + K_B) with K_B = 2: set by simulate(parameters=...) or on the model
    assert bgt.find_equilibrium(eqs, {"E": 6.0}, parameters={"B.K": 4.0})["L.p"] == pytest.approx(0.5 * 6.0 / 5.0)
    changed = two_resistors().set_parameter("B.K", 4.0)
    assert changed.element("B").params == {"K": 4.0} and changed.element("A").params == {"K": 1.0}
    again = derive_equations(changed)
    assert again.linearize().A[0, 0] == pytest.approx(-(1.0 + 4.0) / 0.5)
    # measured with K_B = 4 (the closed form above); the fit finds it within its bounds
    times = np.linspace(0.0, 1.0, 21)
    measured = {"L.f": 6.0 / 5.0 * (1.0 - np.exp(-5.0 * times / 0.5))}
    found = bgt.fit(eqs, measured, {"B.K": (0.5, 10.0)}, u={"E": 6.0}, t=times)
    assert found.parameters == ("B.K",)
    assert found.estimates["B.K"] == pytest.approx(4.0, rel=1e-5)


def test_a_local_key_hides_the_shared_parameter_inside_its_element_only() -> None:
    """Shared K = 5: A reads its own K = 1, B (no params) the shared one, so f = E/(1 + 5)."""
    eqs = derive_equations(two_resistors({"K": 5.0}, b_params={}))
    assert {s.name: v for s, v in eqs.parameters.items()} == {"A.K": 1.0, "K": 5.0, "L": 0.5}
    assert bgt.find_equilibrium(eqs, {"E": 6.0})["L.p"] / 0.5 == pytest.approx(6.0 / (1.0 + 5.0))


def test_both_derivations_read_an_elements_own_value_before_the_shared_one() -> None:
    """R's value names k: its own k = 2 hides the shared k = 3, which R2 reads, so dp/dt = E - (2 + 3) p/0.5."""
    bg = BondGraph("hidden", parameters={"k": 3.0}).add("V", "Se", input="E").add("J", "1")
    bg.add("R", "R", value="k", params={"k": 2.0}).add("R2", "R", value="k").add("L", "I", value=0.5)
    for tail, head in [("V", "J"), ("J", "R"), ("J", "R2"), ("J", "L")]:
        bg.connect(tail, head)
    np.testing.assert_allclose(derive_equations(bg).linearize().A, [[-10.0]], rtol=1e-12)
    np.testing.assert_allclose(bgt.sparse_linearize(bg).A.toarray(), [[-10.0]], rtol=1e-12)


def test_a_model_file_gives_two_elements_the_same_key_with_different_values() -> None:
    text = """name: two
parameters: {K: 5.0}
elements:
  - {name: V, type: Se, input: E}
  - {name: J, type: "1"}
  - {name: A, type: R, law: "K*f", params: {K: 1.0}}
  - {name: B, type: R, law: "K*f", params: {K: 2.0}}
  - {name: L, type: I, value: 0.5}
bonds: [[V, J], [J, A], [J, B], [J, L]]
outputs: ["A.K*A.f"]
"""
    bg = bgt.loads(text, path="two.yaml")
    eqs = derive_equations(bg)
    assert {s.name for s in eqs.parameters} == {"A.K", "B.K", "L"}  # the shared K is hidden in both
    # the output A.K * A.f is A's effort, K_A p/L = 1 * 0.3/0.5 at p = 0.3
    assert eqs.numeric().output(0.0, np.array([0.3]), np.array([0.0]))[0] == pytest.approx(0.6)
    assert bgt.loads(bgt.dumps(bg), path="again.yaml") == bg


@pytest.mark.parametrize("key", ["e", "f", "p", "q"])
def test_a_key_named_like_a_variable_of_the_element_is_refused(key: str) -> None:
    words = f"element 'A' parameter name {key!r}: expected a name other than e, f, p, q"
    with pytest.raises(ModelError, match=words):
        BondGraph().add("A", "R", law="K*f", params={"K": 1.0, key: 2.0})
    with pytest.raises(ModelError, match=words):
        two_resistors().with_element("A", params={key: 2.0})
    text = f'elements:\n  - {{name: A, type: R, law: "K*f", params: {{K: 1.0, {key}: 2.0}}}}\nbonds: []\n'
    with pytest.raises(ModelFileError) as caught:
        bgt.loads(text, path="m.yaml")
    assert caught.value.line == 2 and words in str(caught.value)


def test_the_latex_of_an_elements_constant_has_the_element_as_subscript() -> None:
    latex = derive_equations(two_resistors()).latex(matrices=False)
    assert r"K_{A}" in latex and r"K_{B}" in latex
    spring = derive_equations(bgt.load_model("nonlinear_spring")).latex(matrices=False)
    assert r"k_{K} q_{K}" in spring and r"k_{3, K} q_{K}^{3}" in spring


def test_a_component_elements_constant_is_named_by_its_path() -> None:
    """Two uses of a drag part, e = c f at its 1-junction, in series on E -> 1[L]: dp/dt = E - (c1 + c2) p/L."""
    part = BondGraph("drag").add("J", "1").add("R", "R", law="c*f", params={"c": 0.5})
    part.connect("J", "R")
    part.expose("end", "J")
    bg = BondGraph("train").add("V", "Se", input="E").add("J", "1").add("L", "I", value=2.0)
    bg.add_component("d1", part).add_component("d2", part)
    for tail, head in [("V", "J"), ("J", "L"), ("J", "d1.end"), ("J", "d2.end")]:
        bg.connect(tail, head)
    assert bg.element("d1.R").law == "c*f" and bg.element("d1.R").params == {"c": 0.5}
    eqs = derive_equations(bg)
    assert {s.name: v for s, v in eqs.parameters.items()} == {"L": 2.0, "d1.R.c": 0.5, "d2.R.c": 0.5}
    assert eqs.linearize(parameters={"d2.R.c": 1.5}).A[0, 0] == pytest.approx(-(0.5 + 1.5) / 2.0)


def test_a_default_law_takes_each_elements_own_constants() -> None:
    """Two diodes of one kind, f = Is (exp(e/Vt) - 1), across one capacitor: dq/dt = -(f1 + f2) at e = q/C."""
    name = "Dlocal"
    register_kind(ElementKind(
        name, 1, CausalRule.FREE, ResistorLaw(), "exponential diode", fields=frozenset({"conductance_law"}),
        law_arguments={"conductance_law": "e"}, default_laws={"conductance_law": "Is*(exp(e/Vt) - 1)"},
    ))
    try:
        bg = BondGraph("diodes").add("J", "0").add("C1", "C", value=2.0)
        bg.add("D1", name, params={"Is": 1e-3, "Vt": 0.5}).add("D2", name, params={"Is": 4e-3, "Vt": 0.25})
        for tail, head in [("J", "C1"), ("J", "D1"), ("J", "D2")]:
            bg.connect(tail, head)
        eqs = derive_equations(bg)
    finally:
        unregister_kind(name)
    assert {s.name for s in eqs.parameters} == {"C1", "D1.Is", "D1.Vt", "D2.Is", "D2.Vt"}
    e = 0.6 / 2.0
    want = -(1e-3 * (math.exp(e / 0.5) - 1.0) + 4e-3 * (math.exp(e / 0.25) - 1.0))
    assert eqs.numeric().rhs(0.0, np.array([0.6]))[0] == pytest.approx(want, rel=1e-12)
