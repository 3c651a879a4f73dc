"""Graphviz DOT text of a causal bond graph.

One node per element (labelled ``kind:name``), one edge per bond in the
direction of its half-arrow (labelled with the bond number). Every edge is
drawn with ``dir=both``: the head end carries the half-arrow
(``arrowhead="lnormal"``), and the causal stroke is a ``tee`` at the end of
the element that receives the effort: ``arrowtail="tee"`` when that is the
tail, ``arrowhead="teelnormal"`` when it is the head. Storages in derivative
causality and resistors given an arbitrary causality are coloured orange.

A model made of components is written at its top level (each component one
``shape=box`` node, the ports named at the ends of its edges), or, with
``flat=True``, flattened with one ``subgraph cluster_<name>`` per component.

No Graphviz program is needed to make the text; render it with
``dot -Tsvg model.dot`` or any DOT viewer.

Examples
--------
>>> from bondgraph import BondGraph
>>> from bondgraph.render import to_dot
>>> bg = BondGraph("rl").add("E", "Se").add("J", "1").add("L", "I", value=1.0)
>>> _ = bg.connect("E", "J"); _ = bg.connect("L", "J")
>>> print(to_dot(bg))
digraph "rl" {
  rankdir=LR;
  node [shape=plaintext, fontname="Helvetica"];
  edge [fontname="Helvetica", fontsize=10];
  "E" [label="Se:E"];
  "J" [label="1:J"];
  "L" [label="I:L"];
  "E" -> "J" [label="1", dir=both, arrowhead="teelnormal", arrowtail="none"];
  "L" -> "J" [label="2", dir=both, arrowhead="lnormal", arrowtail="tee"];
}
"""

from __future__ import annotations

from collections.abc import Callable

from ..derive.assignment import causality_or_reason
from ..derive.causality import Causality
from ..elements import Element
from ..model import Bond, BondGraph
from .hierarchy import Cluster, clusters, owners, top_level
from .layout import HIGHLIGHT, value_text

__all__ = ["quote", "to_dot"]


def quote(text: str) -> str:
    """``text`` as a DOT quoted string (backslashes, quotes and line breaks escaped).

    Examples
    --------
    >>> print(quote('say "hi"'))
    "say \\"hi\\""
    """
    escaped = text.replace("\\", "\\\\").replace('"', '\\"')
    escaped = escaped.replace("\r\n", "\\n").replace("\n", "\\n").replace("\r", "\\n")
    return f'"{escaped}"'


def to_dot(
    bg: BondGraph, causality: Causality | None = None, *, show_values: bool = False, flat: bool = False
) -> str:
    """The causal bond graph ``bg`` as Graphviz DOT text.

    Parameters
    ----------
    bg : BondGraph
        The model.
    causality : Causality, optional
        The strokes to show; by default :func:`bondgraph.assign_causality`
        of ``bg``. When causality cannot be assigned (a causal conflict),
        the edges carry no strokes and a comment line gives the reason.
    show_values : bool
        Add each element's parameter to its label (``R:R1 = 2.0``, see
        :func:`~bondgraph.render.layout.value_text`).
    flat : bool
        For a model made of components: every element of the flattened
        graph (``motor.La``), the elements of each component inside a
        ``subgraph cluster_<name>`` labelled ``"motor : dc_motor"``
        (``cluster_motor.gear`` within it for a component inside it). By
        default such a model is written at its top level: its own elements,
        each component as one box node (``shape=box``), and the bonds
        between them, an end at a component labelled with its port
        (``headlabel="v"``). A model without components is written the
        same either way.

    Returns
    -------
    str
        A ``digraph``: nodes in element order, one edge line per bond in
        bond order, ending with a newline. The same graph gives the same
        text.

    Raises
    ------
    ModelError
        If ``causality`` puts a stroke at an element that is at neither end
        of a bond.

    Examples
    --------
    >>> from bondgraph import BondGraph
    >>> from bondgraph.render import to_dot
    >>> bg = BondGraph("r").add("E", "Se").add("J", "0").add("R", "R", value=2.0)
    >>> _ = bg.connect("E", "J"); _ = bg.connect("J", "R")
    >>> [line for line in to_dot(bg).splitlines() if "->" in line][1]
    '  "J" -> "R" [label="2", dir=both, arrowhead="teelnormal", arrowtail="none"];'
    """
    causality, problem = causality_or_reason(bg, causality)
    marked = set() if causality is None else set(causality.dependent) | set(causality.arbitrary)
    lines = [f"digraph {quote(bg.name)} {{"]
    if problem is not None:
        lines.append(f"  // no causal strokes: {' '.join(problem.split())}")
    lines += [
        "  rankdir=LR;",
        '  node [shape=plaintext, fontname="Helvetica"];',
        '  edge [fontname="Helvetica", fontsize=10];',
    ]

    def node(element: Element, indent: str = "  ") -> str:
        colour = f", fontcolor={quote(HIGHLIGHT)}" if element.name in marked else ""
        value = value_text(element) if show_values else ""
        label = f"{element.label()} {value}" if value else element.label()
        return f"{indent}{quote(element.name)} [label={quote(label)}{colour}];"

    def edge(bond: Bond, tail: str, head: str, ports: tuple[str | None, str | None] = (None, None)) -> str:
        end = None if causality is None else causality.stroke[bond.number]
        arrowhead = "teelnormal" if end == bond.head else "lnormal"
        arrowtail = "tee" if end == bond.tail else "none"
        lit = {bond.tail, bond.head, f"bond {bond.number}"} & marked
        colour = f", color={quote(HIGHLIGHT)}" if lit else ""
        named = "".join(
            f", {where}label={quote(port)}" for where, port in zip(("tail", "head"), ports, strict=True) if port
        )
        return (
            f"  {quote(tail)} -> {quote(head)} [label={quote(str(bond.number))}, dir=both, "
            f"arrowhead={quote(arrowhead)}, arrowtail={quote(arrowtail)}{named}{colour}];"
        )

    if not bg.components:
        lines += [node(element) for element in bg.elements]
        lines += [edge(bond, bond.tail, bond.head) for bond in bg.bonds]
    elif flat:
        inside = set(owners(bg))
        lines += [node(element) for element in bg.elements if element.name not in inside]
        for cluster in clusters(bg):
            lines += _cluster(bg, cluster, node, "  ")
        lines += [edge(bond, bond.tail, bond.head) for bond in bg.bonds]
    else:
        level = top_level(bg)
        inner_marked = {level.node_of(name) for name in marked if name in level.owner}
        for item in level.nodes:
            if item.component is None:
                lines.append(node(bg.element(item.name)))
                continue
            colour = f", color={quote(HIGHLIGHT)}" if item.name in inner_marked else ""
            title = f"{item.name} : {item.component.model.name}"
            lines.append(f"  {quote(item.name)} [shape=box, label={quote(title)}{colour}];")
        flat_bonds = bg.bonds
        for bond in level.bonds:
            lines.append(edge(flat_bonds[bond.number - 1], bond.tail, bond.head, (bond.tail_port, bond.head_port)))
    lines.append("}")
    return "\n".join(lines) + "\n"


def _cluster(bg: BondGraph, cluster: Cluster, node: Callable[[Element, str], str], indent: str) -> list[str]:
    """The ``subgraph cluster_<path>`` of one component: its own elements, then the components within it."""
    lines = [
        f"{indent}subgraph {quote('cluster_' + cluster.path)} {{",
        f"{indent}  label={quote(cluster.label)};",
        f'{indent}  style=rounded; color="gray50"; fontname="Helvetica";',
    ]
    lines += [node(bg.element(name), indent + "  ") for name in cluster.elements if name in bg]
    for child in cluster.children:
        lines += _cluster(bg, child, node, indent + "  ")
    lines.append(f"{indent}}}")
    return lines
