"""A law evaluated outside its domain is refused by name, never passed on as NaN.

The models are a tank (C = 1) filled from a pressure source through a
resistor, on one 1-junction: the resistor's effort is ``e = u - q``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from bondgraph import BondGraph, derive_equations, simulate
from bondgraph.errors import DomainError


def tank(**resistor: object) -> BondGraph:
    bg = BondGraph("tank").add("P", "Se", input="u").add("J", "1").add("T", "C", value=1.0)
    bg.add("R1", "R", **resistor)
    for tail, head in [("P", "J"), ("J", "T"), ("J", "R1")]:
        bg.connect(tail, head)
    return bg


def test_a_square_root_of_a_negative_effort_names_the_element_the_law_and_the_value() -> None:
    eqs = derive_equations(tank(conductance_law="sqrt(e)"))
    rhs = eqs.numeric().rhs
    assert rhs(0.0, np.array([1.0]), np.array([5.0]))[0] == pytest.approx(2.0)  # sqrt(5 - 1)
    with pytest.raises(DomainError, match=r"law 'sqrt\(e\)' of element 'R1'.*found -1 at t = 0") as caught:
        rhs(0.0, np.array([1.0]), np.array([0.0]))
    assert (caught.value.element, caught.value.law, caught.value.value) == ("R1", "sqrt(e)", -1.0)
    assert "sign(x)*sqrt(abs(x))" in str(caught.value)


def test_a_simulation_stops_where_the_law_leaves_its_domain() -> None:
    """dq/dt = sqrt(3 - q), q(0) = 1: sqrt(3 - q) = sqrt(2) - t/2 reaches 0 at t = 2 sqrt(2).

    The law is not defined beyond, where the solver must step: it says so there.
    """
    eqs = derive_equations(tank(conductance_law="sqrt(e)"))
    with pytest.raises(DomainError, match="R1") as caught:
        simulate(eqs, 10.0, u={"u": 3.0}, x0={"T.q": 1.0})
    assert 2.6 < caught.value.time <= 2 * math.sqrt(2) + 1e-6
    early = simulate(eqs, 2.0, u={"u": 3.0}, x0={"T.q": 1.0}, rtol=1e-10, atol=1e-12)
    assert early["T.q"][-1] == pytest.approx(3.0 - (math.sqrt(2) - 1.0) ** 2, rel=1e-8)


def test_a_closed_form_inverse_with_a_smaller_domain_is_named_as_the_inverse() -> None:
    """R's law e = exp(f) - 1 is evaluated the other way, f = log(1 + e), defined for e > -1."""
    eqs = derive_equations(tank(law="exp(f) - 1"))
    rhs = eqs.numeric().rhs
    assert rhs(0.0, np.array([1.0]), np.array([2.0]))[0] == pytest.approx(math.log(2.0))
    with pytest.raises(DomainError, match=r"inverse of the law 'exp\(f\) - 1' of element 'R1'"):
        rhs(0.0, np.array([4.0]), np.array([0.0]))  # e = -4


@pytest.mark.slow
def test_a_law_valid_for_both_signs_has_no_domain_to_guard() -> None:
    eqs = derive_equations(tank(conductance_law="sign(e)*sqrt(abs(e))"))
    assert eqs.domains == ()
    assert eqs.numeric().rhs(0.0, np.array([4.0]), np.array([0.0]))[0] == pytest.approx(-2.0)


def test_an_overflow_is_refused_with_the_rate_that_is_not_finite() -> None:
    bg = BondGraph("stiff").add("P", "Se", input="u").add("J", "1").add("T", "C", law="exp(q)")
    bg.add("R1", "R", value=1.0)
    for tail, head in [("P", "J"), ("J", "T"), ("J", "R1")]:
        bg.connect(tail, head)
    rhs = derive_equations(bg).numeric().rhs
    with np.errstate(over="ignore"), pytest.raises(DomainError, match=r"d\(T.q\)/dt is not finite"):
        rhs(0.0, np.array([1000.0]), np.array([0.0]))


def friction_mass(law: str) -> BondGraph:
    bg = BondGraph("friction").add("F", "Se", input="u").add("J", "1").add("M", "I", value=2.0)
    bg.add("B", "R", law=law)
    for tail, head in [("F", "J"), ("J", "M"), ("J", "B")]:
        bg.connect(tail, head)
    return bg


@pytest.mark.slow
def test_linearizing_at_a_kink_says_which_derivative_it_took() -> None:
    """dp/dt = u - c v |v| - b v with v = p/M: at rest the slope of c v |v| is 0 from both sides."""
    eqs = derive_equations(friction_mass("0.3*f*abs(f) + 0.5*f"))
    at_rest = eqs.linearize(at={"M.p": 0.0})
    assert at_rest.A[0, 0] == pytest.approx(-0.5 / 2.0)
    assert any("abs(M.p/M) is at its kink" in note for note in at_rest.notes)
    moving = eqs.linearize(at={"M.p": 2.0})  # v = 1: slope of c v|v| is 2 c |v| = 0.6
    assert moving.A[0, 0] == pytest.approx(-(0.6 + 0.5) / 2.0) and moving.notes == ()


@pytest.mark.slow
def test_a_derivative_with_no_value_at_the_point_is_replaced_by_a_difference_and_said() -> None:
    """sign(v) sqrt(|v|) has an infinite slope at v = 0: the secant slope over +-h is used."""
    eqs = derive_equations(friction_mass("0.5*f + sign(f)*sqrt(abs(f))"))
    lin = eqs.linearize(at={"M.p": 0.0})
    step = 1e-6
    secant = -(0.5 * step / 2.0 + math.sqrt(step / 2.0)) / step  # (f(h) - f(-h)) / 2h, f odd
    assert lin.A[0, 0] == pytest.approx(secant, rel=1e-6)
    assert any("central difference" in note and "A[0, 0]" in note for note in lin.notes)


@pytest.mark.slow
@pytest.mark.parametrize("method", [None, "Radau", "BDF"])
def test_a_jacobian_with_no_value_at_the_start_does_not_poison_the_simulation(method: str | None) -> None:
    """From rest, d/dp of sign(v) sqrt(|v|) is 0/0: the solvers get difference quotients instead.

    By hand, M dv/dt = u - sign(v) sqrt(|v|) - 0.5 v with M = 2, u = 1, v(0) = 0.
    """
    from scipy.integrate import solve_ivp

    eqs = derive_equations(friction_mass("0.5*f + sign(f)*sqrt(abs(f))"))
    times = np.linspace(0.0, 10.0, 21)
    result = simulate(eqs, times, u={"u": 1.0}, method=method, rtol=1e-8, atol=1e-10)
    hand = solve_ivp(lambda t, v: [(1.0 - np.sign(v[0]) * np.sqrt(abs(v[0])) - 0.5 * v[0]) / 2.0],
                     (0.0, 10.0), [0.0], t_eval=times, rtol=1e-11, atol=1e-12, method="DOP853").y[0]
    np.testing.assert_allclose(result["M.p"] / 2.0, hand, rtol=1e-5, atol=1e-6)
