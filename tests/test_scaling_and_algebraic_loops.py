"""Numerical robustness: bad scaling, singular and solvable algebraic loops, bad values.

Every expected matrix here is derived by hand from the bond graph (written
out next to each test), never taken from the engine.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from helpers import graph

from bondgraph import BondGraph, ModelFileError, ParameterError, derive_equations, loads, sparse_linearize
from bondgraph.errors import AlgebraicLoopError
from bondgraph.numeric import linearize

# -- a badly scaled hydraulic model -------------------------------------------------------
# Two tanks joined by a pipe, fed by a pump flow u:
#
#   Sf:Q --> 0:p1 --> C:C1            tank 1, V1 = C1.q, p1 = V1/C1
#              |
#              v
#            1:Qp --> I:Ip, R:Rp      pipe: inertance Ip, resistance Rp, flow Q = Ip.p/Ip
#              |
#              v
#            0:p2 --> C:C2, R:Ro      tank 2 and its outlet valve Ro
#
# dV1/dt = u - Q               = u - Gamma/Ip
# dG/dt  = p1 - Rp Q - p2      = V1/C1 - Rp Gamma/Ip - V2/C2
# dV2/dt = Q - p2/Ro           = Gamma/Ip - V2/(C2 Ro)
C1, C2, IP, RP, RO = 2.0e-6, 1.0e-6, 1.0e2, 1.0e4, 2.0e4

TANKS = f"""
name: two_tanks
elements:
  - {{name: Q,  type: Sf, input: u}}
  - {{name: p1, type: "0"}}
  - {{name: C1, type: C, value: {C1!r}}}
  - {{name: Qp, type: "1"}}
  - {{name: Ip, type: I, value: {IP!r}}}
  - {{name: Rp, type: R, value: {RP!r}}}
  - {{name: p2, type: "0"}}
  - {{name: C2, type: C, value: {C2!r}}}
  - {{name: Ro, type: R, value: {RO!r}}}
bonds: [[Q, p1], [p1, C1], [p1, Qp], [Qp, Ip], [Qp, Rp], [Qp, p2], [p2, C2], [p2, Ro]]
"""


def test_badly_scaled_tanks_have_the_hand_derived_matrices() -> None:
    eqs = derive_equations(loads(TANKS))
    assert eqs.states == ("C1.q", "Ip.p", "C2.q")
    assert eqs.causality.outcome == "integral"  # no spurious dependency or loop from tiny values
    system = eqs.linearize()
    expected_a = np.array(
        [
            [0.0, -1.0 / IP, 0.0],
            [1.0 / C1, -RP / IP, -1.0 / C2],
            [0.0, 1.0 / IP, -1.0 / (C2 * RO)],
        ]
    )
    np.testing.assert_allclose(system.A, expected_a, rtol=1e-12, atol=0.0)  # entries from 1e-2 to 1e6
    np.testing.assert_array_equal(system.A == 0, expected_a == 0)
    np.testing.assert_allclose(system.B, [[1.0], [0.0], [0.0]], rtol=1e-12, atol=0.0)


def test_badly_scaled_tanks_have_the_hand_derived_eigenvalues() -> None:
    # det(sI - A) = s^3 + (c + g) s^2 + (c g + a d + a b) s + a b g with
    # a = 1/Ip, b = 1/C1, c = Rp/Ip, d = 1/C2, g = 1/(C2 Ro):
    # s^3 + 150 s^2 + 20000 s + 250000
    a, b, c, d, g = 1 / IP, 1 / C1, RP / IP, 1 / C2, 1 / (C2 * RO)
    coefficients = [1.0, c + g, c * g + a * d + a * b, a * b * g]
    np.testing.assert_allclose(coefficients, [1.0, 150.0, 20000.0, 250000.0], rtol=1e-12)
    expected = np.sort_complex(np.roots(coefficients))
    found = np.sort_complex(derive_equations(loads(TANKS)).linearize().eigenvalues())
    np.testing.assert_allclose(found, expected, rtol=1e-9)
    assert np.all(found.real < 0)


def test_a_badly_scaled_dependent_tank_is_eliminated_not_declared_singular() -> None:
    # Two tanks on one pressure node: C2 is dependent, q2 = (C2/C1) q1, and
    # (1 + C2/C1) dq1/dt = u - q1/(C1 Ro): A = -1/((C1 + C2) Ro), B = C1/(C1 + C2).
    text = TANKS.replace("[p1, Qp], [Qp, Ip], [Qp, Rp], [Qp, p2], [p2, C2], [p2, Ro]", "[p1, C2], [p1, Ro]")
    text = "\n".join(
        line for line in text.splitlines() if not any(f"name: {n}," in line for n in ("Qp", "Ip", "Rp", "p2"))
    )
    eqs = derive_equations(loads(text))
    assert eqs.states == ("C1.q",) and [d.name for d in eqs.dependent] == ["C2"]
    system = eqs.linearize()
    np.testing.assert_allclose(system.A, [[-1.0 / ((C1 + C2) * RO)]], rtol=1e-12)
    np.testing.assert_allclose(system.B, [[C1 / (C1 + C2)]], rtol=1e-12)


# -- algebraic loops --------------------------------------------------------------------------
def series_resistors(order: tuple[str, ...], r1: object = 1.0, r2: object = 3.0) -> BondGraph:
    """C1 - 0a - 1 (R1, R2 in series) - 0b - C2, the elements in the given order.

    i = (e1 - e2)/(R1 + R2) on the 1-junction, with e1 = q1/C1 and e2 = q2/C2;
    dq1/dt = -i (C1 gives flow away through 0a), dq2/dt = +i.
    """
    rows = {
        "C1": ("C1", "C", 2.0), "a": ("a", "0"), "J": ("J", "1"), "R1": ("R1", "R", r1),
        "R2": ("R2", "R", r2), "b": ("b", "0"), "C2": ("C2", "C", 0.5),
    }
    bonds = [("a", "C1"), ("a", "J"), ("J", "b"), ("b", "C2"), ("J", "R1"), ("J", "R2")]
    return graph([rows[name] for name in order], bonds, name="series")


SERIES_ORDERS = [
    ("C1", "a", "J", "R1", "R2", "b", "C2"),
    ("C1", "a", "J", "R2", "R1", "b", "C2"),
    ("R2", "C2", "b", "J", "a", "C1", "R1"),
]


@pytest.mark.parametrize("order", SERIES_ORDERS, ids=["R1 first", "R2 first", "reversed"])
def test_two_series_resistors_between_capacitors(order: tuple[str, ...]) -> None:
    # C1 = 2, C2 = 0.5, R1 + R2 = 4: A = [[-1/(C1 Rs), 1/(C2 Rs)], [1/(C1 Rs), -1/(C2 Rs)]]
    eqs = derive_equations(series_resistors(order))
    assert len(eqs.loops) == 1 and len(eqs.causality.arbitrary) == 1
    index = [eqs.states.index(s) for s in ("C1.q", "C2.q")]
    a = eqs.linearize().A[np.ix_(index, index)]
    np.testing.assert_allclose(a, [[-1 / 8, 1 / 2], [1 / 8, -1 / 2]], rtol=1e-12, atol=1e-15)


def test_the_arbitrary_resistor_differs_between_orders() -> None:
    chosen = {derive_equations(series_resistors(o)).causality.arbitrary for o in SERIES_ORDERS}
    assert {("R1",), ("R2",)} <= chosen


def tee(order: tuple[str, ...]) -> BondGraph:
    """C1 - 0a - 1a(R1) - 0m(R3 to ground) - 1b(R2) - 0b - C2.

    Node m: (e1 - em) G1 = em G3 + (em - e2) G2, so em = (G1 e1 + G2 e2)/(G1 + G2 + G3);
    dq1/dt = -G1 (e1 - em), dq2/dt = G2 (em - e2).
    """
    rows = {
        "C1": ("C1", "C", 1.0), "a": ("a", "0"), "1a": ("Ja", "1"), "R1": ("R1", "R", 1.0),
        "m": ("m", "0"), "R3": ("R3", "R", 4.0), "1b": ("Jb", "1"), "R2": ("R2", "R", 2.0),
        "b": ("b", "0"), "C2": ("C2", "C", 2.0),
    }
    bonds = [("a", "C1"), ("a", "Ja"), ("Ja", "R1"), ("Ja", "m"), ("m", "R3"), ("m", "Jb"), ("Jb", "R2"),
             ("Jb", "b"), ("b", "C2")]
    return graph([rows[name] for name in order], bonds, name="tee")


TEE_ORDERS = [
    ("C1", "a", "1a", "R1", "m", "R3", "1b", "R2", "b", "C2"),
    ("R3", "C1", "a", "1a", "R1", "m", "1b", "R2", "b", "C2"),
    ("R2", "R3", "R1", "C2", "b", "1b", "m", "1a", "a", "C1"),
]


def tee_matrix() -> list[list[Fraction]]:
    g1, g2, g3 = Fraction(1), Fraction(1, 2), Fraction(1, 4)
    c1, c2 = Fraction(1), Fraction(2)
    gs = g1 + g2 + g3
    return [
        [-g1 * (g2 + g3) / (gs * c1), g1 * g2 / (gs * c2)],
        [g1 * g2 / (gs * c1), -g2 * (g1 + g3) / (gs * c2)],
    ]


@pytest.mark.parametrize("order", TEE_ORDERS, ids=["R1 first", "R3 first", "reversed"])
def test_a_tee_of_three_resistors_between_capacitors(order: tuple[str, ...]) -> None:
    expected = tee_matrix()
    assert expected == [[Fraction(-3, 7), Fraction(1, 7)], [Fraction(2, 7), Fraction(-5, 28)]]
    eqs = derive_equations(tee(order), outputs=["m.e"])
    assert len(eqs.loops) == 1 and len(eqs.causality.arbitrary) == 1
    index = [eqs.states.index(s) for s in ("C1.q", "C2.q")]
    system = eqs.linearize()
    np.testing.assert_allclose(system.A[np.ix_(index, index)], np.array(expected, dtype=float), rtol=1e-12)
    # the node effort em = (G1 e1 + G2 e2)/Gs = (q1/C1 + 0.5 q2/C2)/1.75
    np.testing.assert_allclose(system.C[0, index], [1 / 1.75, 0.5 / (2 * 1.75)], rtol=1e-12)


def test_the_tee_loop_is_broken_at_different_resistors() -> None:
    chosen = {derive_equations(tee(o)).causality.arbitrary for o in TEE_ORDERS}
    assert len(chosen) >= 2


def test_resistances_that_cancel_tie_the_capacitors_and_say_so() -> None:
    """R1 = R and R2 = -R: no net resistance between C1 and C2, which are then in parallel.

    By hand: (R1 + R2) i = 0 = e1 - e2, so q2 = C2 q1 / C1; the charge q1 + q2 is kept,
    so (1 + C2/C1) dq1/dt = 0.
    """
    import sympy

    bg = series_resistors(SERIES_ORDERS[0], r1="R", r2="-R")
    eqs = derive_equations(bg)
    assert eqs.states == ("C1.q",) and [d.name for d in eqs.dependent] == ["C2"]
    q1, c1, c2 = sympy.symbols("C1.q C1 C2", real=True)
    assert sympy.simplify(eqs.dependent[0].constraint - c2 * q1 / c1) == 0
    assert eqs.rhs[0] == 0 and "C2 made dependent" in eqs.report()


def test_a_loop_of_gain_exactly_one_is_an_algebraic_loop_error() -> None:
    # a source across R1 = R and R2 = -R in series: (R1 + R2) i = u has no solution, and
    # there is no storage to choose differently
    bg = BondGraph("short").add("V", "Se", input="u").add("J", "1")
    bg.add("R1", "R", value="R").add("R2", "R", value="-R")
    for tail, head in [("V", "J"), ("J", "R1"), ("J", "R2")]:
        bg.connect(tail, head)
    with pytest.raises(AlgebraicLoopError) as caught:
        derive_equations(bg, outputs=["J.f"])
    assert caught.value.variables
    assert "singular" in str(caught.value)


def test_a_negative_resistance_is_refused_by_name_not_met_as_a_division_by_zero() -> None:
    bg = series_resistors(SERIES_ORDERS[0], r1=1.0, r2=-1.0)
    with pytest.raises(ParameterError, match=r"element 'R2' \(R\): expected a resistance of 0 or more, found -1"):
        derive_equations(bg).linearize()
    with pytest.raises(ParameterError, match="'R2'"):
        sparse_linearize(bg)


@pytest.mark.parametrize(("kind", "name"), [("C", "C1"), ("I", "L1")])
def test_a_storage_of_value_zero_is_refused_by_name(kind: str, name: str) -> None:
    bg = BondGraph("zero").add("V", "Se", input="u").add("J", "1").add("R1", "R", value=1.0)
    bg.add(name, kind, value=0.0)
    for tail, head in [("V", "J"), ("J", "R1"), ("J", name)]:
        bg.connect(tail, head)
    with pytest.raises(ParameterError, match=f"element '{name}' \\({kind}\\): expected a positive value, found 0"):
        derive_equations(bg).numeric()
    with pytest.raises(ParameterError, match=f"'{name}'"):
        sparse_linearize(bg)


def test_a_singular_loop_in_a_file_names_its_variables() -> None:
    text = """
parameters: {R: 2.0}
elements:
  - {name: V, type: Se, input: u}
  - {name: J, type: "1"}
  - {name: R1, type: R, value: R}
  - {name: R2, type: R, value: "-R"}
bonds: [[V, J], [J, R1], [J, R2]]
outputs: [J.f]
"""
    with pytest.raises(AlgebraicLoopError) as caught:
        derive_equations(loads(text))
    assert all(isinstance(v, str) and v for v in caught.value.variables)


# -- missing and bad values ---------------------------------------------------------------------
def test_a_missing_parameter_value_is_listed() -> None:
    text = """
elements:
  - {name: V, type: Se, input: u}
  - {name: J, type: "1"}
  - {name: R1, type: R, value: k_missing}
  - {name: L1, type: I, value: 0.5}
bonds: [[V, J], [J, R1], [J, L1]]
"""
    eqs = derive_equations(loads(text))
    with pytest.raises(ParameterError) as caught:
        eqs.linearize()
    assert "k_missing" in caught.value.names and "k_missing" in str(caught.value)
    with pytest.raises(ParameterError) as caught:
        eqs.numeric()
    assert "k_missing" in caught.value.names


def test_a_parameter_given_as_null_is_listed() -> None:
    text = """
parameters: {k: null, m: 2.0}
elements:
  - {name: V, type: Se, input: u}
  - {name: J, type: "1"}
  - {name: R1, type: R, value: k}
  - {name: L1, type: I, value: m}
bonds: [[V, J], [J, R1], [J, L1]]
"""
    with pytest.raises(ParameterError) as caught:
        derive_equations(loads(text)).linearize()
    assert caught.value.names == ("k",)


def test_an_override_that_is_not_finite_is_refused() -> None:
    eqs = derive_equations(loads(TANKS))
    with pytest.raises(ParameterError, match="finite"):
        linearize(eqs, parameters={"Rp": float("nan")})


@pytest.mark.parametrize("written", [".nan", ".NaN", ".inf", "-.inf", "+.inf", "1e400", "-1.0e+999"])
@pytest.mark.parametrize("where", ["value", "parameter", "local parameter"])
def test_non_finite_numbers_in_a_file_name_the_element_and_line(written: str, where: str) -> None:
    value, params, local = "1.0", "", ""
    if where == "value":
        value = written
    elif where == "parameter":
        value, params = "k", f"parameters: {{k: {written}}}\n"
    else:
        value, local = "k", f", params: {{k: {written}}}"
    text = (
        f"{params}elements:\n"
        "  - {name: J, type: '1'}\n"
        f"  - {{name: R1, type: R, value: {value}{local}}}\n"
        "  - {name: L1, type: I, value: 2.0}\n"
        "bonds: [[J, R1], [J, L1]]\n"
    )
    with pytest.raises(ModelFileError) as caught:
        loads(text, path="values.yaml")
    error = caught.value
    line = 1 if where == "parameter" else 3
    assert error.line == line and str(error).startswith(f"values.yaml line {line}: ")
    assert ("parameter 'k'" if where == "parameter" else "'R1'") in str(error)
    assert "finite" in str(error)


@pytest.mark.parametrize(("name", "value", "k"), [("C1", "1/k", 0.0), ("R1", "exp(exp(k))", 7.0)])
def test_an_element_value_that_is_not_finite_is_refused_by_name(name: str, value: str, k: float) -> None:
    bg = BondGraph("values", parameters={"k": k}).add("V", "Se", input="u").add("J", "1")
    bg.add("R1", "R", value=value if name == "R1" else 1.0).add("C1", "C", value=value if name == "C1" else 1.0)
    for tail, head in [("V", "J"), ("J", "R1"), ("J", "C1")]:
        bg.connect(tail, head)
    with pytest.raises(ParameterError, match=f"element '{name}'.*is not a finite number"):
        derive_equations(bg).linearize()
    with pytest.raises(ParameterError, match=f"element '{name}'.*is not a finite number"):
        sparse_linearize(bg)
