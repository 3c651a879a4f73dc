"""The order of the elements and of the bonds never changes whether a model derives, nor its equations.

A source E drives, through one 1-junction, a capacitor C and two resistors
in series. One resistor's law ``e = f + f**5`` has no closed-form inverse:
whichever resistor the causality lets fix the current, the current is the
unknown of an algebraic loop, and the quintic law may be inverted
numerically inside it. Both orders must give the same right-hand side.

By hand: the one current ``f = dq/dt`` solves ``E - q/C = R1(f) + R2(f)``,
found here by bisection (scipy's ``brentq``), independently of the engine.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import sympy
from scipy.optimize import brentq

from bondgraph import BondGraph, derive_equations

C = 0.5
POINTS = [(0.3, 1.0), (-0.5, 2.0), (1.2, -1.5)]  # (q, E)

LINEAR_AND_QUINTIC = (
    (("V", "Se", {"input": "E"}), ("J", "1", {}), ("R1", "R", {"value": 2.0}),
     ("R2", "R", {"law": "f + f**5"}), ("C", "C", {"value": C})),
    lambda f: 2.0 * f + (f + f**5),
)
CUBIC_AND_QUINTIC = (
    (("V", "Se", {"input": "E"}), ("J", "1", {}), ("R1", "R", {"law": "f + f**3"}),
     ("R2", "R", {"law": "f + f**5"}), ("C", "C", {"value": C})),
    lambda f: (f + f**3) + (f + f**5),
)
BONDS = (("V", "J"), ("J", "R1"), ("J", "R2"), ("J", "C"))


def build(elements, bonds) -> BondGraph:  # type: ignore[no-untyped-def]
    bg = BondGraph("order")
    for name, kind, fields in elements:
        bg.add(name, kind, **fields)
    for tail, head in bonds:
        bg.connect(tail, head)
    return bg


def current(resistors, q: float, e: float) -> float:  # type: ignore[no-untyped-def]
    """The f with ``resistors(f) = E - q/C``: both laws increase, so it is the one root in a wide bracket."""
    return brentq(lambda f: resistors(f) - (e - q / C), -10.0, 10.0, xtol=1e-14, rtol=1e-14)


def check_every_order(orders, resistors) -> int:  # type: ignore[no-untyped-def]
    """Derive each (elements, bonds) order; each gives equations in known names, all with one rhs."""
    distinct = {}
    for elements, bonds in orders:
        eqs = derive_equations(build(elements, bonds))
        assert eqs.states == ("C.q",)
        names = {*eqs.state_symbols, *eqs.input_symbols, *eqs.parameters, *eqs.algebraic}
        left = set().union(*(row.free_symbols for row in [*eqs.rhs, *eqs.residuals])) - names
        assert not left, ([e[0] for e in elements], bonds, left)
        distinct.setdefault(sympy.srepr((eqs.rhs, eqs.residuals)), eqs)
    for eqs in distinct.values():
        model = eqs.numeric()
        for q, e in POINTS:
            rate = model.rhs(0.0, np.array([q]), np.array([e]))[0]
            assert rate == pytest.approx(current(resistors, q, e), rel=1e-10, abs=1e-12)
    return len(distinct)


@pytest.mark.slow
def test_a_linear_resistor_before_or_after_a_numerically_inverted_one_gives_one_rhs() -> None:
    elements, resistors = LINEAR_AND_QUINTIC
    orders = [(p, BONDS) for p in itertools.permutations(elements)]
    orders += [(elements, b) for b in itertools.permutations(BONDS)]
    assert check_every_order(orders, resistors) >= 2  # both resistors fix the current in some order


@pytest.mark.slow
def test_two_nonlinear_resistors_in_any_element_order_give_one_rhs() -> None:
    """Here the loop itself is solved numerically, around the quintic law inverted inside it."""
    elements, resistors = CUBIC_AND_QUINTIC
    orders = [(p, BONDS) for p in itertools.permutations(elements)]
    check_every_order(orders, resistors)
