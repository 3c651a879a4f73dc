"""Three multi-domain mechanisms against equations derived by hand (Lagrange, Newton, circuit laws).

Every expected value below comes from the hand derivations in this docstring, written out as
plain numpy/scipy code; nothing is taken from the engine's output.

1. Pendulum on a cart
---------------------
Cart of mass M at position x on a horizontal line, pushed by a force F (damping bx to the ground).
A rigid bob of mass m, centre at distance l from the pivot on the cart and moment of inertia Jb
about its centre (Jb = 0: the point mass), angle theta from the downward vertical (pivot damping
bth). With c = cos(theta), s = sin(theta) the bob's centre is at (x + l s, -l c), so

    v_x = xdot + l c thetadot,      v_y = l s thetadot,
    T = 1/2 M xdot^2 + 1/2 m (v_x^2 + v_y^2) + 1/2 Jb thetadot^2
      = 1/2 (M + m) xdot^2 + m l c xdot thetadot + 1/2 (m l^2 + Jb) thetadot^2,
    V = -m g l c.

Lagrange's equations, with the generalised forces F - bx xdot and -bth thetadot:

    (M + m) xddot + m l c thetaddot - m l s thetadot^2 = F - bx xdot
    m l c xddot + (m l^2 + Jb) thetaddot + m g l s   = -bth thetadot

The mass matrix [[M + m, m l c], [m l c, m l^2 + Jb]] has determinant
M (m l^2 + Jb) + m Jb + m^2 l^2 s^2 > 0: the motion is regular at every angle. Without damping and
force, the energy T + V and the horizontal momentum (M + m) xdot + m l c thetadot are conserved.

Bond graph: Se F -> 1-junction Jx (xdot) with the cart's I and the damper Rx; 1-junction Jth
(thetadot) with the bob's rotary I (when Jb > 0) and the damper Rth; MTF Tx (l cos(theta)) from
Jth into a 0-junction Zx, which also receives Jx and feeds the bob's horizontal I (flows add:
v_x = xdot + l c thetadot); MTF Ty (l sin(theta)) from Jth into a 1-junction Jy with the bob's
vertical I and gravity, an Se of value m g with its half-arrow pointing into it. x and theta are
auxiliary states integrating the flows of Jx and Jth. The states are momenta of the integral
storages; each is a known function of (theta, xdot, thetadot):

    cart.p = M xdot,                 d/dt = M xddot
    bob_x.p = m (xdot + l c thetadot), d/dt = m (xddot + l c thetaddot - l s thetadot^2)
    bob_y.p = m l s thetadot,        d/dt = m l (s thetaddot + c thetadot^2)
    bob_rot.p = Jb thetadot,         d/dt = Jb thetaddot

With Jb > 0, (cart.p, bob_rot.p) or (bob_x.p, bob_rot.p) are regular states. With the point mass
(Jb = 0) the angular junction has no storage: the states must be two of cart.p, bob_x.p, bob_y.p,
and every such pair is singular somewhere (the map from (xdot, thetadot) has determinant
M m l c, m^2 l s or M m l s). That variant is kept as a strict xfail.

2. Slider-crank started from rest
---------------------------------
The full slider-crank (not the Scotch yoke): crank of radius r and inertia J at angle theta,
massless connecting rod of length L = n r, frictionless slider of mass m. The slider's position
and its derivatives, with D = sqrt(n^2 - s^2):

    x(theta)   = r (c + D)
    x'(theta)  = -r s (1 + c / D)
    x''(theta) = -r c - r ((c^2 - s^2) / D + s^2 c^2 / D^3)

The slider's velocity is x' omega: an MTF of modulus x'(theta) from the crank's 1-junction to the
slider's. With T = 1/2 (J + m x'^2) omega^2 and the generalised force tau:

    (J + m x'^2) omegadot + m x' x'' omega^2 = tau

and under a constant torque the work done equals the kinetic energy:
1/2 (J + m x'(theta)^2) omega^2 = tau (theta - theta0) from rest at theta0.

From rest (omega = 0) the angular acceleration is tau / (J + m x'^2): tau / J at theta = 0, where
the modulus vanishes. The states are crank.p = J omega (d/dt = J omegadot) or, if the slider is
integral, slider.p = m x' omega (d/dt = m (x'' omega^2 + x' omegadot)), and theta.
Linearised at rest, with f = J (tau - m x' x'' omega^2) / (J + m x'^2) = d(crank.p)/dt and
omega = p / J (the omega^2 term has zero derivative at omega = 0):

    df/dp = 0,  df/dtheta = -2 J tau m x' x'' / (J + m x'^2)^2,  df/dtau = J / (J + m x'^2),
    d(theta)/dt = p / J.

Deriving the slider-crank is the slow part of this file (a few seconds per element order), so
friction is left out.

3. Separately excited DC machine
--------------------------------
Field circuit: source Vf, resistance Rf, inductance Lf (flux linkage lf = Lf i_f). Armature: source
Va, resistance Ra, inductance La (la = La i_a). Rotor: inertia J (element Jr, p = J omega),
friction b. The machine is an MGY of modulus K i_f between the armature's 1-junction and the
rotor's: back-emf K i_f omega, torque K i_f i_a. A modulus may name a state, so it is written K*Lf.p/Lf. By
Kirchhoff and Newton:

    Lf di_f/dt = Vf - Rf i_f
    La di_a/dt = Va - Ra i_a - K i_f omega
    J domega/dt = K i_f i_a - b omega

In steady state i_f = Vf/Rf and omega = K i_f Va / (Ra b + (K i_f)^2).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from bondgraph import BondGraph, StateEquations, derive_equations, simulate
from bondgraph.errors import DomainError, ModelError, SingularityWarning

# The expected failures divide by zero inside the lambdified right-hand side; every test asserts
# finiteness (or the engine's own DomainError) itself, so numpy's warnings only add noise.
pytestmark = pytest.mark.filterwarnings("ignore:divide by zero:RuntimeWarning",
                                        "ignore:invalid value:RuntimeWarning")

ORDERS = ("file", "reversed")
SLOW_FIXTURES = ("cart_eqs", "point_mass_eqs", "crank_eqs")  # derivations of seconds: their users are slow
Row = tuple[str, str, dict[str, object]]


def build(name: str, parameters: dict[str, float], elements: list[Row], bonds: list[tuple[str, str]],
          aux: list[tuple[str, tuple[str, str]]], order: str) -> BondGraph:
    """The bond graph with elements and bonds in file order, or both lists reversed."""
    if order == "reversed":
        elements, bonds = elements[::-1], bonds[::-1]
    bg = BondGraph(name, parameters=parameters)
    for element, kind, fields in elements:
        bg.add(element, kind, **fields)  # type: ignore[arg-type]
    for tail, head in bonds:
        bg.connect(tail, head)
    for state, bond in aux:
        bg.add_aux_state(state, bond)
    return bg


def quietly(bg: BondGraph) -> StateEquations:
    """derive_equations, recording (not raising) a SingularityWarning."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SingularityWarning)
        return derive_equations(bg)


# =============================================================================================
# 1. Pendulum on a cart
# =============================================================================================
CART = {"M": 2.0, "m": 0.5, "l": 0.8, "g": 9.81, "Jb": 0.02, "bx": 0.0, "bth": 0.0}
DAMPING = {"bx": 0.3, "bth": 0.05}


def cart_pendulum(order: str, point_mass: bool = False) -> BondGraph:
    elements: list[Row] = [
        ("F", "Se", {"input": "F"}), ("Jx", "1", {}), ("cart", "I", {"value": "M"}), ("Rx", "R", {"value": "bx"}),
        ("Jth", "1", {}), ("bob_rot", "I", {"value": "Jb"}), ("Rth", "R", {"value": "bth"}),
        ("Tx", "MTF", {"modulus": "l*cos(theta)"}), ("Zx", "0", {}), ("bob_x", "I", {"value": "m"}),
        ("Ty", "MTF", {"modulus": "l*sin(theta)"}), ("Jy", "1", {}), ("bob_y", "I", {"value": "m"}),
        ("G", "Se", {"value": "m*g"}),
    ]
    bonds = [("F", "Jx"), ("Jx", "cart"), ("Jx", "Rx"), ("Jx", "Zx"), ("Jth", "bob_rot"), ("Jth", "Rth"),
             ("Jth", "Tx"), ("Tx", "Zx"), ("Zx", "bob_x"), ("Jth", "Ty"), ("Ty", "Jy"), ("Jy", "bob_y"),
             ("Jy", "G")]
    parameters = dict(CART)
    if point_mass:
        elements = [row for row in elements if row[0] != "bob_rot"]
        bonds = [bond for bond in bonds if "bob_rot" not in bond]
        del parameters["Jb"]
    return build("cart_pendulum", parameters, elements, bonds, [("x", ("Jx", "cart")), ("theta", ("Jth", "Tx"))],
                 order)


def cart_mass_matrix(theta: float, p: dict[str, float]) -> np.ndarray:
    M, m, ell, Jb = p["M"], p["m"], p["l"], p.get("Jb", 0.0)
    c = math.cos(theta)
    return np.array([[M + m, m * ell * c], [m * ell * c, m * ell**2 + Jb]])


def cart_accelerations(theta: float, xdot: float, thetadot: float, F: float, p: dict[str, float]) -> np.ndarray:
    """(xddot, thetaddot) from Lagrange's equations."""
    m, ell, g = p["m"], p["l"], p["g"]
    s = math.sin(theta)
    forces = np.array([F - p["bx"] * xdot + m * ell * s * thetadot**2, -m * g * ell * s - p["bth"] * thetadot])
    return np.linalg.solve(cart_mass_matrix(theta, p), forces)


def cart_lagrange(t: float, y: np.ndarray, F: float, p: dict[str, float]) -> np.ndarray:
    """Lagrange's equations as a first-order system in (x, theta, xdot, thetadot)."""
    _, theta, xdot, thetadot = y
    return np.concatenate([[xdot, thetadot], cart_accelerations(theta, xdot, thetadot, F, p)])


def cart_momenta(theta: float, p: dict[str, float]) -> dict[str, np.ndarray]:
    """Each storage's momentum as a row vector acting on (xdot, thetadot)."""
    M, m, ell, Jb = p["M"], p["m"], p["l"], p.get("Jb", 0.0)
    c, s = math.cos(theta), math.sin(theta)
    return {"cart.p": np.array([M, 0.0]), "bob_x.p": np.array([m, m * ell * c]),
            "bob_y.p": np.array([0.0, m * ell * s]), "bob_rot.p": np.array([0.0, Jb])}


def cart_state(states: tuple[str, ...], x: float, theta: float, xdot: float, thetadot: float,
               p: dict[str, float]) -> np.ndarray:
    rows = cart_momenta(theta, p)
    values = {"x": x, "theta": theta, **{name: float(row @ [xdot, thetadot]) for name, row in rows.items()}}
    return np.array([values[name] for name in states])


def cart_velocities(states: tuple[str, ...], x: np.ndarray, p: dict[str, float]) -> tuple[np.ndarray, np.ndarray]:
    """(xdot, thetadot) from the engine's momenta, solving the two momentum relations above."""
    theta = x[states.index("theta")]
    momenta = [i for i, name in enumerate(states) if name.endswith(".p")]
    assert len(momenta) == 2, states
    xdot, thetadot = np.empty_like(theta), np.empty_like(theta)
    for k, angle in enumerate(theta):
        rows = cart_momenta(float(angle), p)
        matrix = np.array([rows[states[i]] for i in momenta])
        xdot[k], thetadot[k] = np.linalg.solve(matrix, x[momenta, k])
    return xdot, thetadot


def cart_expected_rhs(states: tuple[str, ...], theta: float, xdot: float, thetadot: float, F: float,
                      p: dict[str, float]) -> np.ndarray:
    """The derivative of each engine state, from Lagrange's accelerations by hand."""
    M, m, ell, Jb = p["M"], p["m"], p["l"], p.get("Jb", 0.0)
    c, s = math.cos(theta), math.sin(theta)
    xddot, thetaddot = cart_accelerations(theta, xdot, thetadot, F, p)
    rates = {
        "x": xdot, "theta": thetadot, "cart.p": M * xddot,
        "bob_x.p": m * (xddot + ell * c * thetaddot - ell * s * thetadot**2),
        "bob_y.p": m * ell * (s * thetaddot + c * thetadot**2), "bob_rot.p": Jb * thetaddot,
    }
    return np.array([rates[name] for name in states])


def cart_energy(theta: np.ndarray, xdot: np.ndarray, thetadot: np.ndarray, p: dict[str, float]) -> np.ndarray:
    m, ell, g = p["m"], p["l"], p["g"]
    kinetic = [0.5 * v @ cart_mass_matrix(float(a), p) @ v for a, v in zip(theta, np.stack([xdot, thetadot], 1))]
    return np.array(kinetic) - m * g * ell * np.cos(theta)


# (x, theta, xdot, thetadot, F): the hanging and horizontal positions, inverted, and general points
CART_POINTS = [
    (0.0, 0.0, 0.3, 2.0, 1.5),
    (0.2, math.pi / 2, -0.4, 3.0, -2.0),
    (0.2, -math.pi / 2, 0.7, -1.5, 0.5),
    (-0.1, math.pi, 0.5, -1.0, 0.0),
    (0.3, 2.5, 1.0, 4.0, 3.0),
    (0.0, 1.0, 0.0, 0.0, 0.0),
    (1.0, -0.7, -0.2, 0.6, -1.0),
]


@pytest.fixture(scope="module", params=ORDERS)
def cart_eqs(request: pytest.FixtureRequest) -> StateEquations:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a SingularityWarning fails the derivation
        return derive_equations(cart_pendulum(request.param))


def test_cart_pendulum_is_derived_without_a_division_that_can_vanish(cart_eqs: StateEquations) -> None:
    assert cart_eqs.singular_where == ()
    assert set(cart_eqs.states) >= {"x", "theta"} and len(cart_eqs.states) == 4
    assert "bob_rot.p" in cart_eqs.states  # the only storage whose momentum fixes thetadot regularly


@pytest.mark.parametrize("damped", [False, True])
def test_cart_pendulum_rhs_matches_lagrange(cart_eqs: StateEquations, damped: bool) -> None:
    p = {**CART, **DAMPING} if damped else CART
    model = cart_eqs.numeric(parameters=DAMPING if damped else None)
    for x, theta, xdot, thetadot, F in CART_POINTS:
        state = cart_state(cart_eqs.states, x, theta, xdot, thetadot, p)
        found = model.rhs(0.0, state, np.array([F]))
        want = cart_expected_rhs(cart_eqs.states, theta, xdot, thetadot, F, p)
        np.testing.assert_allclose(found, want, rtol=1e-10, atol=1e-10, err_msg=f"theta = {theta}")


def simulate_cart(eqs: StateEquations, times: np.ndarray, y0: tuple[float, float, float, float], F: float,
                  p: dict[str, float], parameters: dict[str, float] | None = None) -> np.ndarray:
    """The engine's response as rows (x, theta, xdot, thetadot)."""
    x0 = dict(zip(eqs.states, cart_state(eqs.states, *y0, p)))
    result = simulate(eqs, times, x0=x0, u={"F": F}, parameters=parameters, rtol=1e-11, atol=1e-12)
    assert result.success
    xdot, thetadot = cart_velocities(eqs.states, result.x, p)
    return np.stack([result["x"], result["theta"], xdot, thetadot])


def test_cart_pendulum_spins_through_the_horizontal_as_lagrange_says(cart_eqs: StateEquations) -> None:
    """From hanging with thetadot = 9 rad/s the bob goes over the top: theta passes pi/2, pi, 3 pi/2."""
    times = np.linspace(0.0, 3.0, 301)
    y0 = (0.0, 0.0, 0.0, 9.0)
    engine = simulate_cart(cart_eqs, times, y0, 0.0, CART)
    hand = solve_ivp(cart_lagrange, (0.0, 3.0), y0, t_eval=times, args=(0.0, CART), method="DOP853",
                     rtol=1e-12, atol=1e-12).y
    assert hand[1].max() > 2 * math.pi  # at least one full turn, so it crossed pi/2 several times
    np.testing.assert_allclose(engine, hand, rtol=1e-7, atol=1e-7)
    _, theta, xdot, thetadot = engine
    energy = cart_energy(theta, xdot, thetadot, CART)
    assert np.max(np.abs(energy - energy[0])) < 1e-8 * abs(energy[0])
    momentum = (CART["M"] + CART["m"]) * xdot + CART["m"] * CART["l"] * np.cos(theta) * thetadot
    np.testing.assert_allclose(momentum, CART["m"] * CART["l"] * 9.0, rtol=1e-9)  # m l thetadot(0)


def test_damped_cart_pendulum_swings_past_the_horizontal_as_lagrange_says(cart_eqs: StateEquations) -> None:
    """With both dampers and a constant push F = 2 N: it swings past theta = pi/2 and back below 0."""
    p = {**CART, **DAMPING}
    times = np.linspace(0.0, 4.0, 401)
    y0 = (0.0, 0.3, 0.0, 6.0)
    engine = simulate_cart(cart_eqs, times, y0, 2.0, p, parameters=DAMPING)
    hand = solve_ivp(cart_lagrange, (0.0, 4.0), y0, t_eval=times, args=(2.0, p), method="DOP853",
                     rtol=1e-12, atol=1e-12).y
    assert hand[1].max() > math.pi / 2 + 0.1 and hand[1].min() < 0.0
    np.testing.assert_allclose(engine, hand, rtol=1e-7, atol=1e-7)


@pytest.fixture(scope="module", params=ORDERS)
def point_mass_eqs(request: pytest.FixtureRequest) -> StateEquations:
    return quietly(cart_pendulum(request.param, point_mass=True))


def test_point_mass_cart_pendulum_matches_lagrange_away_from_the_axes(point_mass_eqs: StateEquations) -> None:
    """Where neither cos(theta) nor sin(theta) vanishes, whichever two momenta are states."""
    p = {k: v for k, v in CART.items() if k != "Jb"}
    model = point_mass_eqs.numeric()
    for x, theta, xdot, thetadot, F in [(0.0, 0.4, 0.3, 2.0, 1.5), (0.3, 2.5, 1.0, 4.0, 3.0),
                                        (1.0, -0.7, -0.2, 0.6, -1.0), (0.0, 1.2, 0.0, 0.0, 0.0)]:
        state = cart_state(point_mass_eqs.states, x, theta, xdot, thetadot, p)
        found = model.rhs(0.0, state, np.array([F]))
        want = cart_expected_rhs(point_mass_eqs.states, theta, xdot, thetadot, F, p)
        np.testing.assert_allclose(found, want, rtol=1e-9, atol=1e-9, err_msg=f"theta = {theta}")


def test_point_mass_cart_pendulum_refuses_the_axes_instead_of_answering_wrongly(
        point_mass_eqs: StateEquations) -> None:
    """On an axis the chosen momenta do not determine the motion: 0/0 in floating point.

    cos(pi/2) is 6e-17 in floating point, so the division is finite and wrong (8.219 instead of
    2.48 by hand for d(cart.p)/dt in file order): the numeric model must refuse it.
    """
    p = {k: v for k, v in CART.items() if k != "Jb"}
    model = point_mass_eqs.numeric()
    assert point_mass_eqs.singular_where
    theta = math.pi / 2 if "cart.p" in point_mass_eqs.states else 0.0
    state = cart_state(point_mass_eqs.states, 0.1, theta, 0.3, 2.0, p)
    with pytest.raises(DomainError, match="singular"):
        model.rhs(0.0, state, np.array([1.5]))


@pytest.mark.xfail(strict=True, raises=DomainError, reason=(
    "point mass: the angular 1-junction has no storage, so the states are two of cart.p, bob_x.p, "
    "bob_y.p, and every pair divides by cos(theta) or sin(theta); the engine refuses the axes "
    "(DomainError). A regular form needs the generalised momenta "
    "((M + m) xdot + m l c thetadot, m l c xdot + m l^2 thetadot), which are no element's state"))
def test_point_mass_cart_pendulum_is_regular_on_the_axes(point_mass_eqs: StateEquations) -> None:
    p = {k: v for k, v in CART.items() if k != "Jb"}
    model = point_mass_eqs.numeric()
    for theta in (0.0, math.pi / 2):
        x, xdot, thetadot, F = 0.1, 0.3, 2.0, 1.5
        with np.errstate(all="ignore"):
            found = model.rhs(0.0, cart_state(point_mass_eqs.states, x, theta, xdot, thetadot, p), np.array([F]))
        want = cart_expected_rhs(point_mass_eqs.states, theta, xdot, thetadot, F, p)
        np.testing.assert_allclose(found, want, rtol=1e-9, atol=1e-9, err_msg=f"theta = {theta}")
    assert point_mass_eqs.singular_where == ()


# =============================================================================================
# 2. Slider-crank
# =============================================================================================
CRANK = {"r": 0.1, "n": 3.0, "J": 0.01, "m": 0.5}
TAU = 2.0


def slider_crank(order: str) -> BondGraph:
    elements: list[Row] = [
        ("tau", "Se", {"input": "tau"}), ("w", "1", {}), ("crank", "I", {"value": "J"}),
        ("rod", "MTF", {"modulus": "-r*sin(theta)*(1 + cos(theta)/sqrt(n**2 - sin(theta)**2))"}),
        ("v", "1", {}), ("slider", "I", {"value": "m"}),
    ]
    bonds = [("tau", "w"), ("w", "crank"), ("w", "rod"), ("rod", "v"), ("v", "slider")]
    return build("slider_crank", CRANK, elements, bonds, [("theta", ("w", "crank"))], order)


def crank_x(theta: float) -> tuple[float, float, float]:
    """x, x', x'' of the slider by hand."""
    r, n = CRANK["r"], CRANK["n"]
    c, s = math.cos(theta), math.sin(theta)
    d = math.sqrt(n**2 - s**2)
    return r * (c + d), -r * s * (1 + c / d), -r * c - r * ((c**2 - s**2) / d + s**2 * c**2 / d**3)


def crank_omegadot(theta: float, omega: float, tau: float) -> float:
    J, m = CRANK["J"], CRANK["m"]
    _, dx, ddx = crank_x(theta)
    return (tau - m * dx * ddx * omega**2) / (J + m * dx**2)


def crank_lagrange(t: float, y: np.ndarray, tau: float) -> list[float]:
    theta, omega = y
    return [omega, crank_omegadot(theta, omega, tau)]


def crank_state(states: tuple[str, ...], theta: float, omega: float) -> np.ndarray:
    values = {"theta": theta, "crank.p": CRANK["J"] * omega, "slider.p": CRANK["m"] * crank_x(theta)[1] * omega}
    return np.array([values[name] for name in states])


def crank_omega(states: tuple[str, ...], x: np.ndarray) -> np.ndarray:
    if "crank.p" in states:
        return x[states.index("crank.p")] / CRANK["J"]
    theta = x[states.index("theta")]
    return x[states.index("slider.p")] / (CRANK["m"] * np.array([crank_x(float(a))[1] for a in theta]))


def test_the_hand_derivatives_of_the_slider_position_agree_with_each_other() -> None:
    """x' and x'' against central differences of x: a check of the hand algebra, not of the engine."""
    h = 1e-5
    for theta in (0.0, 0.4, 1.0, math.pi / 2, 2.5, 4.0):
        _, dx, ddx = crank_x(theta)
        assert dx == pytest.approx((crank_x(theta + h)[0] - crank_x(theta - h)[0]) / (2 * h), abs=1e-9)
        assert ddx == pytest.approx((crank_x(theta + h)[1] - crank_x(theta - h)[1]) / (2 * h), abs=1e-9)
    assert crank_x(0.0)[0] == pytest.approx(CRANK["r"] + CRANK["n"] * CRANK["r"])  # r + L at top dead centre


@pytest.fixture(scope="module")
def crank_eqs() -> dict[str, StateEquations]:
    """In either order the crank stays integral and nothing can vanish: no SingularityWarning."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", SingularityWarning)
        found = {order: derive_equations(slider_crank(order)) for order in ORDERS}
    assert all(eqs.singular_where == () for eqs in found.values())
    return found


@pytest.mark.parametrize("order", ORDERS)
def test_slider_crank_starts_from_rest_with_the_hand_angular_acceleration(
        crank_eqs: dict[str, StateEquations], order: str) -> None:
    eqs = crank_eqs[order]
    model = eqs.numeric()
    J, m = CRANK["J"], CRANK["m"]
    for theta in (0.0, math.pi, 0.5, 1.0, math.pi / 2, 2.5, -2.0):
        dx = crank_x(theta)[1]
        found = model.rhs(0.0, crank_state(eqs.states, theta, 0.0), np.array([TAU]))
        assert np.all(np.isfinite(found))
        omegadot = TAU / (J + m * dx**2)
        rates = {"theta": 0.0, "crank.p": J * omegadot, "slider.p": m * dx * omegadot}
        np.testing.assert_allclose(found, [rates[name] for name in eqs.states], rtol=1e-10, atol=1e-12)
    assert crank_omegadot(0.0, 0.0, TAU) == pytest.approx(TAU / J)
    # and in motion, against the full Lagrange equation
    for theta, omega in [(1.0, 30.0), (0.0, -12.0), (2.2, 5.0)]:
        _, dx, ddx = crank_x(theta)
        omegadot = crank_omegadot(theta, omega, TAU)
        rates = {"theta": omega, "crank.p": J * omegadot, "slider.p": m * (ddx * omega**2 + dx * omegadot)}
        found = model.rhs(0.0, crank_state(eqs.states, theta, omega), np.array([TAU]))
        np.testing.assert_allclose(found, [rates[name] for name in eqs.states], rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("order", ORDERS)
def test_slider_crank_default_linearization_at_rest(crank_eqs: dict[str, StateEquations], order: str) -> None:
    eqs = crank_eqs[order]
    J, m = CRANK["J"], CRANK["m"]
    lin = eqs.linearize()  # at all states and inputs 0: theta = 0, where the modulus vanishes
    assert lin.states == ("crank.p", "theta")
    np.testing.assert_allclose(lin.A, [[0.0, 0.0], [1 / J, 0.0]], atol=1e-12)
    np.testing.assert_allclose(lin.B, [[1.0], [0.0]], atol=1e-12)
    theta = 1.0
    _, dx, ddx = crank_x(theta)
    inertia = J + m * dx**2
    lin = eqs.linearize(at={"theta": theta, "tau": TAU})
    want_A = [[0.0, -2 * J * TAU * m * dx * ddx / inertia**2], [1 / J, 0.0]]
    np.testing.assert_allclose(lin.A, want_A, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(lin.B, [[J / inertia], [0.0]], rtol=1e-10)


SIMULATE_CASES = [
    pytest.param("file", 0.0, id="file-theta0=0"),
    pytest.param("file", 1.0, id="file-theta0=1"),
    pytest.param("reversed", 0.0, id="reversed-theta0=0"),
]


@pytest.mark.parametrize(("order", "theta0"), SIMULATE_CASES)
def test_slider_crank_default_simulation_from_rest(crank_eqs: dict[str, StateEquations], order: str,
                                                   theta0: float) -> None:
    """One second under a constant torque from rest: about a dozen turns, through every dead centre."""
    eqs = crank_eqs[order]
    times = np.linspace(0.0, 1.0, 101)
    result = simulate(eqs, times, x0={"theta": theta0}, u={"tau": TAU})  # default method and tolerances
    assert result.success and np.all(np.isfinite(result.x))
    hand = solve_ivp(crank_lagrange, (0.0, 1.0), [theta0, 0.0], t_eval=times, args=(TAU,), method="DOP853",
                     rtol=1e-12, atol=1e-12).y
    assert hand[0, -1] - theta0 > 20 * math.pi
    theta, omega = result["theta"], crank_omega(eqs.states, result.x)
    np.testing.assert_allclose(theta, hand[0], rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(omega, hand[1], rtol=1e-5, atol=1e-5)
    inertia = CRANK["J"] + CRANK["m"] * np.array([crank_x(float(a))[1] for a in theta]) ** 2
    np.testing.assert_allclose(0.5 * inertia * omega**2, TAU * (theta - theta0), rtol=1e-5, atol=1e-6)


# =============================================================================================
# 3. DC machine with a field-dependent MGY
# =============================================================================================
DC = {"Rf": 40.0, "Lf": 2.0, "Ra": 0.5, "La": 0.01, "Jr": 0.05, "b": 0.01, "K": 0.9}


def dc_machine(order: str, modulus: str = "K*Lf.p/Lf") -> BondGraph:
    elements: list[Row] = [
        ("Vf", "Se", {"input": "Vf"}), ("Jf", "1", {}), ("Rf", "R", {"value": DC["Rf"]}),
        ("Lf", "I", {"value": DC["Lf"]}),
        ("Va", "Se", {"input": "Va"}), ("Ja", "1", {}), ("Ra", "R", {"value": DC["Ra"]}),
        ("La", "I", {"value": DC["La"]}),
        ("G", "MGY", {"modulus": modulus}), ("Jm", "1", {}), ("Jr", "I", {"value": DC["Jr"]}),
        ("b", "R", {"value": DC["b"]}),
    ]
    bonds = [("Vf", "Jf"), ("Jf", "Rf"), ("Jf", "Lf"), ("Va", "Ja"), ("Ja", "Ra"), ("Ja", "La"), ("Ja", "G"),
             ("G", "Jm"), ("Jm", "Jr"), ("Jm", "b")]
    return build("dc_machine", {"K": DC["K"]}, elements, bonds, [], order)


def dc_hand(t: float, y: np.ndarray, Vf: float, Va: float) -> list[float]:
    """Kirchhoff and Newton in (i_f, i_a, omega)."""
    i_f, i_a, omega = y
    return [(Vf - DC["Rf"] * i_f) / DC["Lf"],
            (Va - DC["Ra"] * i_a - DC["K"] * i_f * omega) / DC["La"],
            (DC["K"] * i_f * i_a - DC["b"] * omega) / DC["Jr"]]


DC_SCALE = {"Lf.p": DC["Lf"], "La.p": DC["La"], "Jr.p": DC["Jr"]}  # momentum = inductance/inertia * flow


@pytest.fixture(scope="module", params=ORDERS)
def dc_eqs(request: pytest.FixtureRequest) -> StateEquations:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return derive_equations(dc_machine(request.param))


def test_dc_machine_rhs_entry_by_entry(dc_eqs: StateEquations) -> None:
    assert sorted(dc_eqs.states) == sorted(DC_SCALE) and sorted(dc_eqs.inputs) == ["Va", "Vf"]
    model = dc_eqs.numeric()
    rng = np.random.default_rng(3)
    points = [(2.5, 0.0, 0.0, 100.0, 60.0), (0.0, 50.0, 10.0, 100.0, 0.0), (1.0, 100.0, 20.0, 0.0, 0.0)]
    points += [tuple(v) for v in rng.uniform(-30.0, 30.0, size=(5, 5))]
    for i_f, i_a, omega, Vf, Va in points:
        flows = {"Lf.p": i_f, "La.p": i_a, "Jr.p": omega}
        state = np.array([DC_SCALE[name] * flows[name] for name in dc_eqs.states])
        u = np.array([{"Vf": Vf, "Va": Va}[name] for name in dc_eqs.inputs])
        found = model.rhs(0.0, state, u)
        rates = dict(zip(("Lf.p", "La.p", "Jr.p"), dc_hand(0.0, np.array([i_f, i_a, omega]), Vf, Va)))
        for k, name in enumerate(dc_eqs.states):
            assert found[k] == pytest.approx(DC_SCALE[name] * rates[name], rel=1e-12, abs=1e-10), name
    # one point written out: i_f = 0.5, i_a = 100, omega = 20, no sources:
    # dlf/dt = -40*0.5 = -20, dla/dt = -0.5*100 - 0.9*0.5*20 = -59, dp/dt = 0.9*0.5*100 - 0.01*20 = 44.8
    state = np.array([{"Lf.p": 1.0, "La.p": 1.0, "Jr.p": 1.0}[name] for name in dc_eqs.states])
    found = dict(zip(dc_eqs.states, model.rhs(0.0, state, np.zeros(2))))
    assert found == pytest.approx({"Lf.p": -20.0, "La.p": -59.0, "Jr.p": 44.8}, rel=1e-12)


def test_dc_machine_linearization_by_hand(dc_eqs: StateEquations) -> None:
    """Jacobian of the hand equations in (lf, la, p) at i_f = 2, i_a = 30, omega = 15."""
    i_f, i_a, omega = 2.0, 30.0, 15.0
    Lf, La, Jr, K = DC["Lf"], DC["La"], DC["Jr"], DC["K"]
    at = {"Lf.p": Lf * i_f, "La.p": La * i_a, "Jr.p": Jr * omega, "Vf": 80.0, "Va": 40.0}
    lin = dc_eqs.linearize(at=at)
    want = {
        ("Lf.p", "Lf.p"): -DC["Rf"] / Lf, ("Lf.p", "La.p"): 0.0, ("Lf.p", "Jr.p"): 0.0,
        ("La.p", "Lf.p"): -K * omega / Lf, ("La.p", "La.p"): -DC["Ra"] / La, ("La.p", "Jr.p"): -K * i_f / Jr,
        ("Jr.p", "Lf.p"): K * i_a / Lf, ("Jr.p", "La.p"): K * i_f / La, ("Jr.p", "Jr.p"): -DC["b"] / Jr,
    }
    for (row, column), value in want.items():
        found = lin.A[lin.states.index(row), lin.states.index(column)]
        assert found == pytest.approx(value, rel=1e-12, abs=1e-12), (row, column)
    for row in lin.states:
        for source in lin.inputs:
            expected = 1.0 if (row, source) in (("Lf.p", "Vf"), ("La.p", "Va")) else 0.0
            assert lin.B[lin.states.index(row), lin.inputs.index(source)] == pytest.approx(expected, abs=1e-12)


def test_dc_machine_start_up_against_the_hand_equations(dc_eqs: StateEquations) -> None:
    """Both sources switched on at t = 0 from rest; the field builds up while the rotor starts."""
    Vf, Va = 100.0, 60.0
    times = np.linspace(0.0, 1.5, 301)
    result = simulate(dc_eqs, times, u={"Vf": Vf, "Va": Va}, rtol=1e-10, atol=1e-10)
    hand = solve_ivp(dc_hand, (0.0, 1.5), [0.0, 0.0, 0.0], t_eval=times, args=(Vf, Va), method="LSODA",
                     rtol=1e-11, atol=1e-11).y
    for k, name in enumerate(("Lf.p", "La.p", "Jr.p")):
        np.testing.assert_allclose(result[name] / DC_SCALE[name], hand[k], rtol=1e-6, atol=1e-6, err_msg=name)
    # steady state by hand: i_f = Vf/Rf, omega = K i_f Va / (Ra b + (K i_f)^2), i_a = b omega / (K i_f)
    i_f = Vf / DC["Rf"]
    omega = DC["K"] * i_f * Va / (DC["Ra"] * DC["b"] + (DC["K"] * i_f) ** 2)
    assert result["Lf.p"][-1] / DC["Lf"] == pytest.approx(i_f, rel=1e-9)
    assert result["Jr.p"][-1] / DC["Jr"] == pytest.approx(omega, rel=1e-7)
    assert result["La.p"][-1] / DC["La"] == pytest.approx(DC["b"] * omega / (DC["K"] * i_f), rel=1e-6)


def test_a_modulus_may_name_the_field_current() -> None:
    eqs = derive_equations(dc_machine("file", modulus="K*Lf.f"))
    assert eqs.states == ("Lf.p", "La.p", "Jr.p") and eqs.inputs == ("Vf", "Va")
    found = eqs.numeric().rhs(0.0, np.array([1.0, 1.0, 1.0]), np.zeros(2))
    # Lf.p = La.p = Jr.p = 1: i_f = 0.5, i_a = 100, omega = 20, as in the written-out point above
    np.testing.assert_allclose(found, [-20.0, -59.0, 44.8], rtol=1e-12)


def test_a_modulus_naming_a_variable_that_is_no_state_is_refused_by_name() -> None:
    with pytest.raises(ModelError, match=r"'Ra.f' names no state, input"):
        derive_equations(dc_machine("file", modulus="K*Ra.f"))
