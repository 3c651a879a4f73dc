"""Laws with a jump or a kink in a state are never linear: every path integrates them.

The Coulomb oscillator (a mass m on a spring of stiffness k with dry
friction ``F sign(v)``, from x0 at rest) has a closed form: each half cycle
is a cosine of period 2 pi sqrt(m/k) about the offset +-F/k against the
motion, so the amplitude falls by 2F/k every half cycle. With m = 1, k = 1,
F = 0.1, x0 = 1: x = 0.1 + 0.9 cos t on [0, pi] and x = -0.1 + 0.7 cos t on
[pi, 2 pi], so x(pi) = -0.8 and x(2 pi) = 0.6, where the frictionless
oscillator is back at 1. With k = 4 the period is pi, the fall 0.05 per half
cycle: x(2 pi) = 1 - 4 * 0.05 = 0.8.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from bondgraph import BondGraph, derive_equations, monte_carlo, simulate, sweep, symbolic_transfer_function
from bondgraph.errors import BudgetError, ModelError, ParameterError
from bondgraph.simulation.choice import is_linear_time_invariant

FRICTION = 0.1
TOLERANCE = 2e-2  # a sign law integrated without events: the steps at each stop of the mass
TIMES = np.linspace(0.0, 2 * math.pi, 201)


def coulomb_oscillator() -> BondGraph:
    """Mass M = 1 kg, spring K of compliance 1 m/N (k = 1/K), dry friction Rf = F sign(v)."""
    bg = BondGraph("coulomb")
    bg.add("v", "1").add("M", "I", value=1.0).add("K", "C", value=1.0)
    bg.add("Rf", "R", law="F*sign(f)", params={"F": FRICTION})
    for a, b in [("v", "M"), ("v", "K"), ("v", "Rf")]:
        bg.connect(a, b)
    return bg


def closed_form(t: np.ndarray, k: float = 1.0) -> np.ndarray:
    """Position of the Coulomb oscillator from x0 = 1 at rest, half cycle by half cycle (m = 1)."""
    omega, fall = math.sqrt(k), 2 * FRICTION / k
    x = np.empty_like(t)
    half = np.floor(t * omega / math.pi).astype(int)
    for n in np.unique(half):
        amplitude, against = 1.0 - n * fall, (-1.0) ** n  # x > 0 at the start of even half cycles
        offset = against * FRICTION / k
        here = half == n
        x[here] = offset + (against * amplitude - offset) * np.cos(omega * t[here] - n * math.pi) * against**2
    return x


X0 = {"M.p": 0.0, "K.q": 1.0}


@pytest.fixture(scope="module")
def oscillator():  # type: ignore[no-untyped-def]
    return derive_equations(coulomb_oscillator(), outputs=["K.q"])


def test_the_closed_form_is_right_at_its_extremes() -> None:
    """The check of the check: x(pi) = -(1 - 0.2), x(2 pi) = 0.6; with k = 4, x(2 pi) = 0.8."""
    assert closed_form(np.array([0.0, math.pi, 2 * math.pi])) == pytest.approx([1.0, -0.8, 0.6])
    assert closed_form(np.array([math.pi / 2, math.pi, 2 * math.pi]), k=4.0) == pytest.approx([-0.95, 0.9, 0.8])


def test_the_derivation_records_the_friction_law_as_a_jump(oscillator) -> None:  # type: ignore[no-untyped-def]
    (switch,) = oscillator.switching
    assert (switch.element, switch.function, switch.jumps) == ("Rf", "sign", True)
    assert str(switch.switching) == "M.p/M"
    assert "nonsmooth" in oscillator.report() and "'Rf'" in oscillator.report()


@pytest.mark.slow
@pytest.mark.parametrize("method", [None, "midpoint"])
def test_the_coulomb_oscillator_loses_its_amplitude(oscillator, method) -> None:  # type: ignore[no-untyped-def]
    result = simulate(oscillator, TIMES, x0=X0, method=method)
    x = result["K.q"]
    np.testing.assert_allclose(x, closed_form(TIMES), atol=TOLERANCE)
    assert x.min() == pytest.approx(-0.8, abs=TOLERANCE) and x[-1] == pytest.approx(0.6, abs=TOLERANCE)
    reason = result.method_reason
    assert "exact response" not in reason and "linear, time-invariant" not in reason and "one matrix" not in reason
    assert "nonsmooth" in reason and "'Rf'" in reason and "sign(M.p/M)" in reason


@pytest.mark.slow
def test_a_sweep_and_a_monte_carlo_study_integrate_the_friction(oscillator) -> None:  # type: ignore[no-untyped-def]
    compliances = [1.0, 0.25]  # k = 1 and k = 4
    swept = sweep(oscillator, {"K": compliances}, t=TIMES, x0=X0, executor="serial")
    drawn = monte_carlo(oscillator, {"K": lambda rng, n: np.array(compliances)}, t=TIMES, x0=X0, n=2,
                        executor="serial")
    for compliance, k in zip(compliances, (1.0, 4.0)):
        x = swept["K.q"].sel(K=compliance).values
        np.testing.assert_allclose(x, closed_form(TIMES, k), atol=TOLERANCE)
    for run, k in enumerate((1.0, 4.0)):
        x = drawn["K.q"].isel(run=run).values
        np.testing.assert_allclose(x, closed_form(TIMES, k), atol=TOLERANCE)
    assert swept["K.q"].values[:, -1] == pytest.approx([0.6, 0.8], abs=TOLERANCE)


# -- which models are linear -----------------------------------------------------------------------------


def damped(law: str, **params: float) -> BondGraph:
    """A mass on a spring with a resistor of law ``law`` on the common flow."""
    bg = BondGraph("damped").add("F", "Se", input="u").add("v", "1").add("M", "I", value=1.0)
    bg.add("K", "C", value=1.0).add("R1", "R", law=law, params=params)
    for a, b in [("F", "v"), ("v", "M"), ("v", "K"), ("v", "R1")]:
        bg.connect(a, b)
    return bg


@pytest.mark.parametrize(
    ("law", "function", "jumps"),
    [("c*sign(f)", "sign", True), ("c*heaviside(f)", "heaviside", True), ("c*abs(f) + f", "abs", False),
     ("min(f, c) + f", "min", False), ("max(f, -c) + f", "max", False)],
)
def test_a_law_with_a_kink_or_jump_in_a_state_is_not_linear(law: str, function: str, jumps: bool) -> None:
    eqs = derive_equations(damped(law, c=0.5))
    assert not is_linear_time_invariant(eqs)
    assert [(s.element, s.function, s.jumps) for s in eqs.switching] == [("R1", function, jumps)]


@pytest.mark.parametrize("law", ["abs(c)*f", "max(c, 2)*f + sign(c)*f"])
def test_a_kink_of_constants_only_is_smooth(law: str) -> None:
    eqs = derive_equations(damped(law, c=-0.5))
    assert eqs.switching == () and is_linear_time_invariant(eqs)


def test_a_symbolic_transfer_function_of_a_nonsmooth_law_is_refused() -> None:
    eqs = derive_equations(damped("c*sign(f)", c=0.5), outputs=["v.f"])
    with pytest.raises(ModelError, match=r"element 'R1'.*sign\(M\.p/M\)") as caught:
        symbolic_transfer_function(eqs)
    assert caught.value.element == "R1"
    assert symbolic_transfer_function(derive_equations(damped("c*f", c=0.5), outputs=["v.f"])) != 0


def test_a_smooth_model_is_still_linear() -> None:
    bg = damped("c*f", c=0.5)
    assert is_linear_time_invariant(derive_equations(bg))
    result = simulate(derive_equations(bg), 1.0, u={"u": 1.0})
    assert result.method == "control"


# -- linearizing at a switching point -----------------------------------------------------------------------


def dashpot(law: str) -> BondGraph:
    """A mass M = 2 kg with a resistor of law ``law``: dp/dt = -law(p/2)."""
    bg = BondGraph("dashpot").add("v", "1").add("M", "I", value=2.0).add("R1", "R", law=law)
    bg.connect("v", "M")
    bg.connect("v", "R1")
    return bg


def test_linearizing_at_the_kink_of_abs_takes_the_side_it_is_told_and_says_so() -> None:
    """0.3|v| + 0.5 v with v = p/2: slope -(0.5 + 0.3)/2 = -0.4 on the right, -(0.5 - 0.3)/2 = -0.1 on the left."""
    eqs = derive_equations(dashpot("0.3*abs(f) + 0.5*f"))
    right, left = eqs.linearize(at={"M.p": 0.0}, side="right"), eqs.linearize(at={"M.p": 0.0}, side="left")
    assert right.A[0, 0] == pytest.approx(-0.4) and left.A[0, 0] == pytest.approx(-0.1)
    assert any("right side" in note and "abs(M.p/M)" in note and "'R1'" in note for note in right.notes)
    assert any("left side" in note for note in left.notes)
    assert eqs.linearize(at={"M.p": 0.0}).A[0, 0] == pytest.approx(-0.25)  # the mean, as its note says
    assert eqs.linearize(at={"M.p": 2.0}, side="left").notes == ()  # away from the kink: no side to take


def test_linearizing_at_the_jump_of_sign_is_refused_unless_told_the_side(oscillator) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ParameterError, match=r"element 'Rf'.*sign\(M\.p/M\).*jumps.*side=") as caught:
        oscillator.linearize(at={"M.p": 0.0, "K.q": 1.0})
    assert caught.value.element == "Rf"
    for side in ("right", "left"):  # F sign(v) is constant on either side: only the spring is left
        system = oscillator.linearize(at={"M.p": 0.0, "K.q": 1.0}, side=side)
        np.testing.assert_allclose(system.A, [[0.0, -1.0], [1.0, 0.0]])
        assert any(f"{side} side" in note and "sign(M.p/M)" in note for note in system.notes)
    away = oscillator.linearize(at={"M.p": 0.5, "K.q": 1.0})  # off the jump: slope 0, nothing to say
    np.testing.assert_allclose(away.A, [[0.0, -1.0], [1.0, 0.0]])
    assert away.notes == ()
    with pytest.raises(ParameterError, match="side"):
        oscillator.linearize(at={"M.p": 0.5}, side="up")


def test_the_element_of_a_nonsmooth_modulus_and_of_a_law_in_coenergy_variables_is_named() -> None:
    coenergy = derive_equations(coulomb_oscillator(), coordinates="coenergy")
    assert [(s.element, str(s.switching)) for s in coenergy.switching] == [("Rf", "M.f")]
    bg = BondGraph("gear").add("F", "Se", input="u").add("J", "1").add("M", "I", value=1.0)
    bg.add("T", "MTF", modulus="1 + 0.5*sign(theta)").add("w", "1").add("m", "I", value=3.0)
    for a, b in [("F", "J"), ("J", "M"), ("J", "T"), ("T", "w"), ("w", "m")]:
        bg.connect(a, b)
    (switch,) = derive_equations(bg.add_aux_state("theta", ("J", "M"))).switching
    assert (switch.element, switch.function, str(switch.switching)) == ("T", "sign", "theta")
    assert "the modulus '1 + 0.5*sign(theta)' of element 'T'" in switch.describe()


@pytest.mark.slow
def test_a_mass_stuck_under_dry_friction_stops_the_solver_with_the_law_named() -> None:
    """The mass sticks at t = 5 pi (x = 0.1 + ... inside the band |x| <= F/k): RK45 then chatters on sign(v).

    Its budget of steps stops it, and the error names the law that jumps and its switching function.
    """
    eqs = derive_equations(coulomb_oscillator())
    with pytest.raises(BudgetError) as caught:
        simulate(eqs, 30.0, x0={"K.q": 1.0, "M.p": 0.0}, max_steps=3000)
    message = str(caught.value)
    assert "the law 'F*sign(f)' of element 'Rf' has sign(M.p/M), which jumps where M.p/M = 0" in message
    assert "chatter" in message and caught.value.budget == "max_steps" and caught.value.needed == 3000
    assert caught.value.detail in message
