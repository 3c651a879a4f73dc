"""Causality that does not depend on the order in which elements are listed.

Two capacitors C1 and C2 sit in parallel branches between nodes Z1 and Z2, a
capacitor C4 runs from Z1 to ground and a resistor R from Z2 to ground.
C1 and C2 share one voltage v12 = v(Z1) - v(Z2), so only one of them can be
a state. By hand (KCL at Z1 and Z2, KVL round each branch), with v4 the
voltage of C4:

    C4 dv4/dt        = -(v4 - v12)/R
    (C1 + C2) dv12/dt = (v4 - v12)/R

In some element orders SCAP gives both C1 and C2 integral causality and the
loop of junctions turns out singular; the engine must then make one of them
dependent itself.
"""

from __future__ import annotations

import itertools
import random

import numpy as np
import pytest

from bondgraph import BondGraph, assign_causality, derive_equations, sparse_linearize
from bondgraph.derive.causality import scap
from bondgraph.errors import AlgebraicLoopError
from bondgraph.render.layout import drawing_geometry

C1, C2, C4, R = 1.0, 2.0, 4.0, 0.5
EXPECTED = np.array([[-1 / (R * C4), 1 / (R * C4)], [1 / (R * (C1 + C2)), -1 / (R * (C1 + C2))]])

ELEMENTS = [("Z1", "0", None), ("Z2", "0", None), ("O1", "1", None), ("C1", "C", C1),
            ("O2", "1", None), ("C2", "C", C2), ("C4", "C", C4), ("R", "R", R)]
BONDS = [("Z1", "O1"), ("O1", "Z2"), ("O1", "C1"), ("Z1", "O2"), ("O2", "Z2"), ("O2", "C2"),
         ("Z1", "C4"), ("Z2", "R")]


def circuit(order: tuple[int, ...]) -> BondGraph:
    bg = BondGraph("branches")
    for i in order:
        name, kind, value = ELEMENTS[i]
        bg.add(name, kind, value=value)
    for tail, head in BONDS:
        bg.connect(tail, head)
    return bg


def voltages(states: tuple[str, ...], a: np.ndarray) -> np.ndarray:
    """A over (v4, v12), whichever of C1.e and C2.e is the state (they are the same voltage)."""
    names = ["v12" if s in ("C1.e", "C2.e") else s for s in states]
    assert sorted(names) == ["C4.e", "v12"], states
    index = [names.index("C4.e"), names.index("v12")]
    return a[np.ix_(index, index)]


ORDERS = random.Random(11).sample(list(itertools.permutations(range(len(ELEMENTS)))), 40)


@pytest.mark.parametrize("order", [tuple(range(len(ELEMENTS))), *ORDERS[:39]])
def test_every_element_order_gives_the_hand_derived_matrix(order: tuple[int, ...]) -> None:
    eqs = derive_equations(circuit(order), coordinates="coenergy")
    np.testing.assert_allclose(voltages(eqs.states, eqs.linearize().A), EXPECTED, rtol=1e-12, atol=1e-14)
    assert len(eqs.dependent) == 1 and eqs.dependent[0].name in ("C1", "C2")
    lin = sparse_linearize(circuit(order), coordinates="coenergy", dense=True)
    np.testing.assert_allclose(voltages(lin.states, lin.A), EXPECTED, rtol=1e-12, atol=1e-14)


def test_the_file_order_where_scap_is_greedy_says_what_it_chose() -> None:
    """In file order SCAP makes C4 dependent and keeps C1 and C2: the engine chooses again."""
    bg = circuit(tuple(range(len(ELEMENTS))))
    greedy = scap(bg.validate().snapshot())
    assert greedy.integral == ("C1", "C2") and greedy.dependent == ("C4",)
    eqs = derive_equations(bg)
    assert eqs.coupled == ("C2",) and eqs.causality.dependent == ("C2",)
    assert eqs.causality.integral == ("C1", "C4")
    assert "C2 made dependent" in eqs.report()
    assert assign_causality(bg) == eqs.causality  # the causality a user sees is the one the equations use


def test_a_given_causality_is_used_as_given() -> None:
    """A causality the caller gives is not changed behind their back: SCAP's greedy one is reported singular."""
    bg = circuit(tuple(range(len(ELEMENTS))))
    with pytest.raises(AlgebraicLoopError, match="singular"):
        derive_equations(bg, causality=scap(bg.validate().snapshot()))
    given = assign_causality(bg)
    assert derive_equations(bg, causality=given).causality is given


def modulated_pair() -> BondGraph:
    """A torque on inertia J1 (shaft angle theta) drives J2 through an MTF of modulus cos(theta).

    With J1 integral, J2 is dependent and the mass matrix J1 + J2 cos(theta)**2 never vanishes.
    With J2 integral (prefer=), J1's speed is J2's divided by cos(theta): singular at theta = pi/2.
    """
    bg = BondGraph("linkage").add("T", "Se", input="tau").add("J1s", "1").add("J1", "I", value=1.0)
    bg.add("M", "MTF", modulus="cos(theta)").add("J2s", "1").add("J2", "I", value=2.0).add("B", "R", value=0.1)
    for tail, head in [("T", "J1s"), ("J1s", "J1"), ("J1s", "M"), ("M", "J2s"), ("J2s", "J2"), ("J2s", "B")]:
        bg.connect(tail, head)
    bg.add_aux_state("theta", ("J1s", "J1"))
    return bg


def test_a_denominator_that_can_vanish_is_reported_and_warned_once() -> None:
    import warnings

    import sympy

    from bondgraph.errors import SingularityWarning

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        safe = derive_equations(modulated_pair())
    assert safe.causality.dependent == ("J2",) and safe.singular_where == ()
    with pytest.warns(SingularityWarning, match=r"cos\(theta\)") as caught:
        risky = derive_equations(modulated_pair(), prefer=["J2"])
    assert len(caught) == 1 and caught[0].message.denominators == ("cos(theta)",)  # type: ignore[union-attr]
    assert risky.singular_where == (sympy.cos(sympy.Symbol("theta", real=True)),)
    assert "singular where cos(theta) = 0" in risky.report()


@pytest.mark.slow
def test_the_storage_whose_elimination_stays_regular_is_kept_integral_in_any_order() -> None:
    """Listing J2 first makes SCAP keep J2 and divide by cos(theta); the engine keeps J1 instead.

    With J1 integral, J2's momentum is p2 = J2 cos(theta) p1/J1. At rest (p1 = 0) the damper
    carries nothing and d(p2)/dt = J2 cos(theta) d(p1)/dt / J1, which the MTF reflects back as
    cos(theta) times that, so by hand d(p1)/dt (1 + J2 cos(theta)**2 / J1) = tau.
    """
    import warnings

    reordered = BondGraph("linkage").add("J2", "I", value=2.0).add("T", "Se", input="tau")
    reordered.add("J1s", "1").add("J1", "I", value=1.0).add("M", "MTF", modulus="cos(theta)")
    reordered.add("J2s", "1").add("B", "R", value=0.1)
    for tail, head in [("T", "J1s"), ("J1s", "J1"), ("J1s", "M"), ("M", "J2s"), ("J2s", "J2"), ("J2s", "B")]:
        reordered.connect(tail, head)
    reordered.add_aux_state("theta", ("J1s", "J1"))
    assert scap(reordered.validate().snapshot()).integral == ("J2",)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        eqs = derive_equations(reordered)
        seen = drawing_geometry(reordered)  # drawn as assign_causality gives it
    assert eqs.causality.integral == ("J1",) and eqs.kept_integral == ("J1",)
    assert seen.causality == eqs.causality and seen.derivative == ("J2",)  # the storage the equations eliminate
    assert "integral storage J1 (kept integral against the element order" in assign_causality(reordered).summary()
    assert eqs.singular_where == () and "J1 kept integral" in eqs.report()
    for theta in (0.0, 1.0, 1.5707963267948966):  # through theta = pi/2, where J1 = J2/cos would fail
        dp, dtheta = eqs.numeric().rhs(0.0, np.array([0.0, theta]), np.array([3.0]))
        assert dp == pytest.approx(3.0 / (1.0 + 2.0 * np.cos(theta) ** 2)) and dtheta == pytest.approx(0.0)
