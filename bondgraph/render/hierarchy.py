"""The levels of a bond graph built from components, as the drawings show them.

A :class:`~bondgraph.model.BondGraph` is stored flat (``motor.La``,
``motor.Je``); its :attr:`~bondgraph.model.BondGraph.components` say which
elements came from which component. This module reads that back:

* :func:`top_level`: the graph as its author wrote it: the elements of its
  own, one node per component, and the bonds between them, each end that
  joins a component naming the port;
* :func:`clusters`: the tree of components (components within components),
  each with the flat names of the elements directly its own, for the
  Graphviz clusters of a flat drawing.

Examples
--------
>>> from bondgraph import BondGraph
>>> from bondgraph.render.hierarchy import top_level
>>> part = BondGraph("spring", parameters={"k": 2.0}).add("J", "0").add("C", "C", value="1/k")
>>> _ = part.connect("J", "C"); _ = part.expose("end", "J", power="in")
>>> bg = BondGraph("m").add("F", "Se").add_component("k1", part)
>>> _ = bg.connect("F", "k1.end")
>>> level = top_level(bg)
>>> [(n.name, n.component is not None) for n in level.nodes]
[('F', False), ('k1', True)]
>>> [(b.number, b.tail, b.head, b.tail_port, b.head_port) for b in level.bonds]
[(2, 'F', 'k1', None, 'end')]
"""

from __future__ import annotations

from dataclasses import dataclass

from ..compose import Component
from ..model import Bond, BondGraph
from ..variables import qualified, split_name, split_outermost

__all__ = ["Cluster", "Level", "LevelBond", "LevelNode", "clusters", "members", "owners", "top_level"]


def members(component: Component) -> list[str]:
    """The flat names of every element ``component`` brought in (nested ones too), in its element order."""
    return [qualified(component.name, element.name) for element in component.model.elements]


def owners(bg: BondGraph) -> dict[str, str]:
    """Flat element name -> the name of the top-level component it belongs to (own elements are left out)."""
    found: dict[str, str] = {}
    for component in bg.components:
        for name in members(component):
            if name in bg:
                found[name] = component.name
    return found


@dataclass(frozen=True)
class LevelNode:
    """One node of the top level: an element of the graph's own, or a component (``component`` set)."""

    name: str
    kind: str
    component: Component | None = None


@dataclass(frozen=True)
class LevelBond(Bond):
    """A bond of the top level; ``tail_port`` / ``head_port`` name the port at a component end, else None."""

    tail_port: str | None = None
    head_port: str | None = None


@dataclass(frozen=True)
class Level:
    """The top level of a graph: its nodes in element order, its bonds in bond order."""

    nodes: tuple[LevelNode, ...]
    bonds: tuple[LevelBond, ...]
    owner: dict[str, str]  # flat element -> the node that shows it (itself, or its component)

    def node_of(self, element: str) -> str:
        """The node that shows flat element ``element``."""
        return self.owner.get(element, element)


def top_level(bg: BondGraph) -> Level:
    """The top level of ``bg``: each component one node, the bonds copied from components left out.

    The nodes come in the order of the flat elements, a component where its
    first element is; each bond keeps its number.
    """
    owner = owners(bg)
    uses = {c.name: c for c in bg.components}
    nodes: list[LevelNode] = []
    seen: set[str] = set()
    for element in bg.elements:
        name = owner.get(element.name)
        if name is None:
            nodes.append(LevelNode(element.name, element.kind))
        elif name not in seen:
            seen.add(name)
            nodes.append(LevelNode(name, "", uses[name]))
    inner = bg.inner_bonds
    bonds = []
    for bond in bg.bonds:
        if bond.number in inner:
            continue
        labels = bg.port_ends.get(bond.number, (bond.tail, bond.head))
        ports = [_port_name(bg, label) for label in labels]
        bonds.append(
            LevelBond(bond.number, owner.get(bond.tail, bond.tail), owner.get(bond.head, bond.head), *ports)
        )
    shown = {name: name for name in (e.name for e in bg.elements) if name not in owner}
    return Level(tuple(nodes), tuple(bonds), {**shown, **owner})


def _port_name(bg: BondGraph, label: str) -> str | None:
    """``"v"`` for the bond end ``"motor.v"`` written at a component's port, else None."""
    if label in bg.ports_inside:
        return split_outermost(label)[1]
    return None


@dataclass(frozen=True)
class Cluster:
    """A component in the tree of a flat drawing.

    Attributes
    ----------
    path : str
        Its hierarchical name (``motor``, ``drive.motor``): the prefix of its elements.
    model : str
        The component's model name (``dc_motor``).
    elements : tuple of str
        The flat names of the elements directly its own (not of the components within it).
    children : tuple of Cluster
        The components within it.
    """

    path: str
    model: str
    elements: tuple[str, ...]
    children: tuple[Cluster, ...]

    @property
    def label(self) -> str:
        """``"motor : dc_motor"``: the name of the use, then the component's model."""
        return f"{split_name(self.path)[1]} : {self.model}"


def clusters(bg: BondGraph, prefix: str = "") -> tuple[Cluster, ...]:
    """The components of ``bg`` as a tree, their element names flat (prefixed by ``prefix``)."""
    found = []
    for component in bg.components:
        path = prefix + component.name
        inner = owners(component.model)
        own = tuple(qualified(path, e.name) for e in component.model.elements if e.name not in inner)
        found.append(Cluster(path, component.model.name, own, clusters(component.model, qualified(path, ""))))
    return tuple(found)
