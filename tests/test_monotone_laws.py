"""Laws evaluated the other way: monotone laws invert for both signs, numerically when they must.

Every expected value is worked by hand from the physics (closed forms), or by
numpy's own root finders on the law itself, never taken from the engine.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from bondgraph import BondGraph, ModelError, derive_equations, simulate


def tank(law: str, *, capacitance: float = 2.0, conductance: bool = False) -> BondGraph:
    """A tank (C1) draining through a restriction R1 on one 0-junction.

    With q the stored volume, the pressure is e = q/C and the outflow f solves
    law(f) = e (or f = law(e) for a conductance law); dq/dt = -f.
    """
    bg = BondGraph("tank").add("J", "0").add("C1", "C", value=capacitance)
    if conductance:
        bg.add("R1", "R", conductance_law=law)
    else:
        bg.add("R1", "R", law=law)
    bg.connect("J", "C1")
    bg.connect("J", "R1")
    return bg


POINTS = (-3.0, -0.7, 0.0, 0.4, 2.5, 8.0)


def rates(bg: BondGraph) -> Callable[[float], float]:
    """dq/dt of the tank at charge q, from one derivation."""
    eqs = derive_equations(bg)
    assert eqs.states == ("C1.q",)
    rhs = eqs.numeric().rhs
    return lambda q: float(rhs(0.0, np.array([q]))[0])


@pytest.mark.slow
def test_an_orifice_drains_and_fills_with_the_right_sign() -> None:
    """e = k f |f|: f = sign(e) sqrt(|e|/k), for flow out and back in."""
    bg = tank("k*f*abs(f)", capacitance=2.0)
    rate = rates(bg.with_element("R1", params={"k": 0.5}))
    for q in POINTS:
        e = q / 2.0
        assert rate(q) == pytest.approx(-math.copysign(math.sqrt(abs(e) / 0.5), e), abs=1e-12)


@pytest.mark.slow
def test_the_orifice_tank_empties_as_the_closed_form_says() -> None:
    """dq/dt = -sqrt(q/(C k)): sqrt(q) = sqrt(q0) - t / (2 sqrt(C k)) until empty."""
    bg = tank("k*f*abs(f)").with_element("R1", params={"k": 0.5})
    t = np.linspace(0.0, 1.5, 16)
    result = simulate(derive_equations(bg), t, x0={"C1.q": 4.0}, rtol=1e-10, atol=1e-12, method="RK45")
    expected = (2.0 - t / (2.0 * math.sqrt(2.0 * 0.5))) ** 2
    np.testing.assert_allclose(result["C1.q"], expected, rtol=1e-6, atol=1e-9)


@pytest.mark.parametrize(
    ("law", "flow_of"),
    [
        ("f**3", np.cbrt),
        pytest.param("sinh(f)", np.arcsinh, marks=pytest.mark.slow),
        pytest.param("sign(f)*f**2", lambda e: np.sign(e) * np.sqrt(np.abs(e)), marks=pytest.mark.slow),
        ("2*f + f**3", lambda e: _real_root([1.0, 0.0, 2.0, -e])),
        ("f + f**5", None),
    ],
)
def test_strictly_monotone_resistor_laws_invert_for_both_signs(law: str, flow_of: object) -> None:
    bg = tank(law, capacitance=1.0)
    eqs = derive_equations(bg)
    assert eqs.order == 1 and eqs.causality.integral == ("C1",)
    rate = rates(bg)
    for q in POINTS:
        f = -rate(q)
        if flow_of is None:  # no closed form: the flow must satisfy the law itself
            assert f + f**5 == pytest.approx(q, abs=1e-10)
        else:
            assert f == pytest.approx(float(flow_of(q)), abs=1e-10)  # type: ignore[operator]


def _real_root(coefficients: list[float]) -> float:
    roots = np.roots(coefficients)
    return float(roots[np.argmin(abs(roots.imag))].real)


@pytest.mark.slow
def test_a_conductance_law_with_sign_and_abs_simulates_with_an_implicit_method() -> None:
    """f = sign(e) sqrt(|e|): dq/dt = -sqrt(q/C); the Jacobian must not hold DiracDelta."""
    bg = tank("sign(e)*sqrt(abs(e))", capacitance=1.0, conductance=True)
    eqs = derive_equations(bg)
    assert not eqs.jacobians.A.has(math.nan) and "DiracDelta" not in str(eqs.jacobians.A)
    t = np.linspace(0.0, 1.0, 11)
    result = simulate(eqs, t, x0={"C1.q": 1.0}, method="Radau", rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(result["C1.q"], (1.0 - t / 2.0) ** 2, rtol=1e-6)


@pytest.mark.slow
def test_two_orifices_in_series_share_one_flow() -> None:
    """e = 9 across k1 = 1 and k2 = 9 in series: (k1 + k2) f |f| = 9, so f = 3/sqrt(10).

    No storage sits between the orifices: the flow is an algebraic loop through
    two square-root laws, which Newton started at zero cannot leave the domain of.
    """
    bg = BondGraph("orifices").add("J0", "0").add("C1", "C", value=1.0).add("J1", "1")
    bg.add("R1", "R", law="f*abs(f)").add("R2", "R", law="9*f*abs(f)")
    for a, b in [("J0", "C1"), ("J0", "J1"), ("J1", "R1"), ("J1", "R2")]:
        bg.connect(a, b)
    eqs = derive_equations(bg, outputs=["R1.f"])
    model = eqs.numeric()
    assert model.output(0.0, np.array([9.0]))[0] == pytest.approx(3.0 / math.sqrt(10.0), rel=1e-10)
    assert model.output(0.0, np.array([-9.0]))[0] == pytest.approx(-3.0 / math.sqrt(10.0), rel=1e-10)
    assert model.rhs(0.0, np.array([9.0]))[0] == pytest.approx(-3.0 / math.sqrt(10.0), rel=1e-10)


def series_springs(cubic_first: bool) -> BondGraph:
    """A mass M = 2 between two springs in series (one force F on a 0-junction).

    K1: F = q1 + 2 q1**3 (hardening), K2: F = q2 / c2 with c2 = 0.5. Bonds point
    from the junction, so dp/dt = F and dq1/dt + dq2/dt = -p/M.
    """
    bg = BondGraph("springs").add("J", "0").add("M", "I", value=2.0)
    springs = [("K1", {"law": "q + 2*q**3"}), ("K2", {"value": 0.5})]
    for name, fields in springs if cubic_first else springs[::-1]:
        bg.add(name, "C", **fields)  # type: ignore[arg-type]
    for other in ("M", "K1", "K2"):
        bg.connect("J", other)
    return bg


def test_a_cubic_spring_in_series_integral_or_dependent_gives_the_same_motion() -> None:
    """Hand-derived rates at p = 0.6 and a force F = q1 + 2 q1**3 with q1 = 0.3.

    Either spring may be the dependent one; with q1 the integral one,
    dq1/dt (1 + c2 (1 + 6 q1**2)) = -p/M; with q2 = c2 F the integral one,
    dq2/dt (1 + 1/(c2 (1 + 6 q1**2))) = -p/M. Both give dp/dt = F.
    """
    p, q1, c2, mass = 0.6, 0.3, 0.5, 2.0
    force = q1 + 2 * q1**3
    slope = 1 + 6 * q1**2
    first = derive_equations(series_springs(cubic_first=True))
    assert first.states == ("M.p", "K1.q")
    dp, dq1 = first.numeric().rhs(0.0, np.array([p, q1]))
    assert dp == pytest.approx(force) and dq1 == pytest.approx(-p / mass / (1 + c2 * slope))
    second = derive_equations(series_springs(cubic_first=False))
    assert second.states == ("M.p", "K2.q")
    dp, dq2 = second.numeric().rhs(0.0, np.array([p, c2 * force]))
    assert dp == pytest.approx(force, rel=1e-9)
    assert dq2 == pytest.approx(-p / mass / (1 + 1 / (c2 * slope)), rel=1e-9)
    # the same motion: dq1/dt = dq2/dt / (c2 * slope) from q2 = c2 F(q1)
    assert dq2 / (c2 * slope) == pytest.approx(-p / mass / (1 + c2 * slope), rel=1e-9)


def test_a_law_that_is_not_monotone_keeps_its_causality_and_says_why() -> None:
    """e = f**3 - 3 f has three flows for small e: it can only be evaluated as written."""
    bg = tank("f**3 - 3*f", capacitance=1.0)
    with pytest.raises(Exception, match="R1") as raised:
        derive_equations(bg)
    assert "monotone" in str(raised.value) or "fixed causalit" in str(raised.value)


def test_a_storage_law_that_is_not_monotone_is_refused_in_derivative_causality() -> None:
    bg = BondGraph("springs").add("J", "0").add("M", "I", value=1.0)
    bg.add("K2", "C", value=0.5).add("K1", "C", law="q**3 - q")
    for other in ("M", "K2", "K1"):
        bg.connect("J", other)
    with pytest.raises(ModelError, match=r"K1.*not strictly monotone"):
        derive_equations(bg)


WIGGLY = "f + f*exp(-f**2)/4"  # slope 1 + (1 - 2 f^2) exp(-f^2)/4 >= 1 - exp(-1.5)/2 > 0.88


def declared_tank(law: str, monotone: bool) -> BondGraph:
    bg = BondGraph("tank").add("J", "0").add("C1", "C", value=2.0).add("R1", "R", law=law, monotone=monotone)
    bg.connect("J", "C1")
    bg.connect("J", "R1")
    return bg


@pytest.mark.slow
def test_a_law_declared_monotone_is_inverted_where_sympy_cannot_show_it() -> None:
    from scipy.optimize import brentq

    with pytest.raises(Exception, match="R1"):
        derive_equations(declared_tank(WIGGLY, monotone=False))
    rate = rates(declared_tank(WIGGLY, monotone=True))
    for q in POINTS:
        flow = brentq(lambda f, q=q: f + f * math.exp(-f * f) / 4 - q / 2.0, -20.0, 20.0, xtol=1e-14)
        assert rate(q) == pytest.approx(-flow, abs=1e-10)


@pytest.mark.slow
def test_a_monotone_declaration_that_samples_contradict_is_refused() -> None:
    with pytest.raises(ModelError, match=r"'R1'.*declared strictly monotone, but it gives"):
        derive_equations(declared_tank("f - 2*sin(f)", monotone=True))


def test_a_monotone_declaration_needs_a_law_and_survives_the_file() -> None:
    from bondgraph import dumps, loads

    with pytest.raises(ModelError, match="monotone: true declares a law"):
        BondGraph().add("R1", "R", value=2.0, monotone=True)
    text = dumps(declared_tank(WIGGLY, monotone=True))
    assert "monotone: true" in text
    assert loads(text).element("R1").monotone is True
