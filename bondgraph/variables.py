"""The names of a bond graph's variables, and their units.

The grammar, written here and nowhere else:

* ``X.e``, ``X.f``: the effort and the flow at ``X``: on the bond of a
  1-port, the common variable of a junction, or the bond joined at a port
  of a component (``gear.out.f``);
* ``X.p``, ``X.q``: the momentum and the displacement of storage ``X``, the
  states of an I and a C;
* ``eN``, ``fN``: the effort and the flow of bond ``N`` (counted from 1, in
  ASCII digits);
* ``u'``: the time derivative of ``u`` (an input, or a state);
* hierarchical names: a name of a component used as ``motor`` is
  ``motor.La``, so ``motor.La.p`` is the momentum of ``motor.La``: a
  variable's owner is everything before its last dot.

The unit of a variable is that of its quantity in the physical domain of
its element (:data:`DOMAINS`).

Examples
--------
>>> qualified("motor.La", MOMENTUM), split_name("motor.La.p"), port_variable("motor.La.p")
('motor.La.p', ('motor.La', 'p'), PortVariable(owner='motor.La', quantity='p'))
>>> bond_name(EFFORT, 12), bond_variable("e12", bonds=20), bond_variable("e12", bonds=3), bond_variable("e²", bonds=3)
('e12', ('e', 12), None, None)
>>> derivative_name("u"), underived("u'"), underived("u")
("u'", 'u', None)
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from types import MappingProxyType
from typing import Any, NamedTuple, Protocol

__all__ = [
    "BOND_QUANTITIES",
    "DISPLACEMENT",
    "DOMAINS",
    "EFFORT",
    "FLOW",
    "MOMENTUM",
    "QUANTITIES",
    "RATES",
    "PortVariable",
    "bond_name",
    "bond_variable",
    "derivative_name",
    "outermost",
    "owner_of",
    "port_variable",
    "qualified",
    "quantity_of",
    "split_name",
    "split_outermost",
    "underived",
    "unit_of",
]

#: The quantities: the last part of ``X.e``, ``X.f``, ``X.p``, ``X.q``, and the letter of ``eN``, ``fN``.
EFFORT, FLOW, MOMENTUM, DISPLACEMENT = "e", "f", "p", "q"
#: The quantities of a bond: its effort and its flow.
BOND_QUANTITIES = (EFFORT, FLOW)
#: Each quantity in words.
QUANTITIES: Mapping[str, str] = MappingProxyType(
    {MOMENTUM: "momentum", DISPLACEMENT: "displacement", EFFORT: "effort", FLOW: "flow"}
)
#: The quantity of the rate of each state quantity: ``d(X.p)/dt`` is an effort, ``d(X.q)/dt`` a flow.
RATES: Mapping[str, str] = MappingProxyType({MOMENTUM: EFFORT, DISPLACEMENT: FLOW})

#: Physical domains and the units of their effort, flow, momentum and displacement.
DOMAINS: Mapping[str, Mapping[str, str]] = MappingProxyType({
    "electrical": MappingProxyType({"e": "V", "f": "A", "p": "V s", "q": "C"}),
    "translational": MappingProxyType({"e": "N", "f": "m/s", "p": "N s", "q": "m"}),
    "rotational": MappingProxyType({"e": "N m", "f": "rad/s", "p": "N m s", "q": "rad"}),
    "hydraulic": MappingProxyType({"e": "Pa", "f": "m³/s", "p": "Pa s/m³", "q": "m³"}),
    "thermal": MappingProxyType({"e": "K", "f": "W/K", "p": "K s", "q": "J/K"}),
    "magnetic": MappingProxyType({"e": "A", "f": "V", "p": "A s", "q": "Wb"}),
})

_SEPARATOR = "."
_DERIVATIVE = "'"
_BOND = re.compile(r"([ef])([0-9]+)")


def qualified(owner: str, name: str) -> str:
    """``name`` inside ``owner``: a variable of an element (``C1.q``), a name of a component (``motor.La``)."""
    return f"{owner}{_SEPARATOR}{name}"


def split_name(name: str) -> tuple[str, str]:
    """``(owner, last part)`` of a hierarchical name; the owner is ``""`` for a plain name.

    >>> split_name("motor.La.p"), split_name("theta")
    (('motor.La', 'p'), ('', 'theta'))
    """
    owner, _, last = name.rpartition(_SEPARATOR)
    return owner, last


def owner_of(name: str) -> str:
    """Everything before the last dot: the element of ``X.q``, the component of ``motor.La``."""
    return split_name(name)[0]


def split_outermost(name: str) -> tuple[str, str]:
    """``(first part, the rest)`` of a hierarchical name: the outermost component and the name inside it.

    >>> split_outermost("drive.motor.La"), split_outermost("theta")
    (('drive', 'motor.La'), ('theta', ''))
    """
    head, _, rest = name.partition(_SEPARATOR)
    return head, rest


def outermost(name: str) -> str:
    """The first part of a hierarchical name: the top-level component of ``drive.motor.La``."""
    return split_outermost(name)[0]


class PortVariable(NamedTuple):
    """A variable written ``owner.quantity`` (``C1.e``, ``L1.p``, ``gear.out.f``)."""

    owner: str
    quantity: str


def port_variable(name: str) -> PortVariable | None:
    """``name`` read as ``X.e``, ``X.f``, ``X.p`` or ``X.q``, or None.

    Which ``X`` the model has is the caller's to check.

    >>> port_variable("J.f"), port_variable("J.x"), port_variable("theta"), port_variable(".e")
    (PortVariable(owner='J', quantity='f'), None, None, None)
    """
    owner, last = split_name(name)
    return PortVariable(owner, last) if owner and last in QUANTITIES else None


def bond_name(quantity: str, number: int) -> str:
    """The name of the effort (``e``) or flow (``f``) of bond ``number``: ``e3``."""
    return f"{quantity}{number}"


def bond_variable(name: str, bonds: int) -> tuple[str, int] | None:
    """``name`` read as ``eN`` or ``fN``: ``(quantity, N)`` for a bond ``N`` from 1 to ``bonds``, or None."""
    match = _BOND.fullmatch(name)
    if match is None or not 1 <= int(match.group(2)) <= bonds:
        return None
    return match.group(1), int(match.group(2))


def derivative_name(name: str) -> str:
    """The name of the time derivative of ``name``: ``u'``."""
    return name + _DERIVATIVE


def underived(name: str) -> str | None:
    """The name whose time derivative ``name`` is (``u`` for ``u'``), or None."""
    return name[: -len(_DERIVATIVE)] if name.endswith(_DERIVATIVE) else None


def quantity_of(name: str) -> str | None:
    """The quantity of a variable name: ``"p"``, ``"q"``, ``"e"``, ``"f"``, or None.

    ``X.p`` is a momentum, ``X.q`` a displacement (or charge), ``X.e`` and
    ``eN`` efforts, ``X.f`` and ``fN`` flows; anything else (an auxiliary
    state such as an angle, an input) is a quantity of its own (None).

    >>> [quantity_of(n) for n in ("I8.p", "C1.q", "J.e", "f12", "theta")]
    ['p', 'q', 'e', 'f', None]
    """
    port = port_variable(name)
    if port is not None:
        return port.quantity
    match = _BOND.fullmatch(name)
    return match.group(1) if match else None


class _Model(Protocol):
    """What :func:`unit_of` reads of a :class:`~bondgraph.BondGraph`."""

    @property
    def bonds(self) -> Sequence[Any]: ...

    def __contains__(self, name: object) -> bool: ...

    def element(self, name: str) -> Any: ...

    def bonds_of(self, name: str) -> Sequence[Any]: ...


def unit_of(bg: _Model, name: str) -> str | None:
    """The unit of variable ``name`` of ``bg`` (``X.p``, ``X.q``, ``X.e``, ``X.f``, ``eN``, ``fN``), or None.

    ``X`` gives its own domain, or that of its bonds' other ends when it has
    none and they agree; a bond variable takes the domain of either end.

    >>> from bondgraph import BondGraph
    >>> bg = BondGraph().add("V", "Se", input="u", domain="electrical").add("J", "1")
    >>> _ = bg.add("L1", "I", value=0.5, domain="electrical")
    >>> _ = bg.connect("V", "J"), bg.connect("J", "L1")
    >>> [unit_of(bg, n) for n in ("L1.p", "J.f", "e1", "theta")]
    ['V s', 'A', 'V', None]
    """
    port = port_variable(name)
    bond = bond_variable(name, len(bg.bonds))
    domain: str | None = None
    if port is not None and port.owner in bg:
        quantity, element = port.quantity, port.owner
        domain = bg.element(element).domain
        if domain is None:
            around = {bg.element(b.other(element)).domain for b in bg.bonds_of(element)} - {None}
            domain = around.pop() if len(around) == 1 else None
    elif bond is not None:
        quantity, number = bond
        ends = bg.bonds[number - 1]
        domain = bg.element(ends.tail).domain or bg.element(ends.head).domain
    if domain is None or domain not in DOMAINS:
        return None
    return DOMAINS[domain][quantity]
