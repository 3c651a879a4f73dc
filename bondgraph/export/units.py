"""The unit of a state, input or output name, from the domain of its element (or bond)."""

from __future__ import annotations

import re

from ..elements import DOMAINS
from ..model import BondGraph

__all__ = ["unit_of"]

_PORT_VARIABLE = re.compile(r"(.+)\.([pqef])")
_BOND_VARIABLE = re.compile(r"([ef])([0-9]+)")


def unit_of(bg: BondGraph, name: str) -> str | None:
    """The unit of ``name`` (``X.p``, ``X.q``, ``X.e``, ``X.f``, ``eN``, ``fN``), or None.

    ``X`` gives its own domain, or that of its bonds' other ends when it has
    none and they agree; a bond variable takes the domain of either end.

    >>> from bondgraph import BondGraph
    >>> bg = BondGraph().add("V", "Se", input="u", domain="electrical").add("J", "1")
    >>> _ = bg.add("L1", "I", value=0.5, domain="electrical")
    >>> _ = bg.connect("V", "J"), bg.connect("J", "L1")
    >>> [unit_of(bg, n) for n in ("L1.p", "J.f", "e1", "theta")]
    ['V s', 'A', 'V', None]
    """
    port = _PORT_VARIABLE.fullmatch(name)
    bond = _BOND_VARIABLE.fullmatch(name)
    domain: str | None = None
    if port and port.group(1) in bg:
        quantity = port.group(2)
        element = port.group(1)
        domain = bg.element(element).domain
        if domain is None:
            around = {bg.element(b.other(element)).domain for b in bg.bonds_of(element)} - {None}
            domain = around.pop() if len(around) == 1 else None
    elif bond and 1 <= int(bond.group(2)) <= len(bg.bonds):
        quantity = bond.group(1)
        ends = bg.bonds[int(bond.group(2)) - 1]
        domain = bg.element(ends.tail).domain or bg.element(ends.head).domain
    if domain is None or domain not in DOMAINS:
        return None
    return DOMAINS[domain][quantity]
