"""Graphviz DOT text of a causal bond graph.

One node per element (labelled ``kind:name``), one edge per bond in the
direction of its half-arrow (labelled with the bond number). Every edge is
drawn with ``dir=both``: the head end carries the half-arrow
(``arrowhead="lnormal"``), and the causal stroke is a ``tee`` at the end of
the element that receives the effort: ``arrowtail="tee"`` when that is the
tail, ``arrowhead="teelnormal"`` when it is the head. Storages in derivative
causality and resistors given an arbitrary causality are coloured orange.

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

from ..derive.causality import Causality, causality_or_reason
from ..model import BondGraph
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


def to_dot(bg: BondGraph, causality: Causality | None = None, *, show_values: bool = False) -> str:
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
    for element in bg.elements:
        colour = f", fontcolor={quote(HIGHLIGHT)}" if element.name in marked else ""
        value = value_text(element) if show_values else ""
        label = f"{element.label()} {value}" if value else element.label()
        lines.append(f"  {quote(element.name)} [label={quote(label)}{colour}];")
    for bond in bg.bonds:
        end = None if causality is None else causality.stroke[bond.number]
        head = "teelnormal" if end == bond.head else "lnormal"
        tail = "tee" if end == bond.tail else "none"
        lit = {bond.tail, bond.head, f"bond {bond.number}"} & marked
        colour = f", color={quote(HIGHLIGHT)}" if lit else ""
        lines.append(
            f"  {quote(bond.tail)} -> {quote(bond.head)} [label={quote(str(bond.number))}, dir=both, "
            f"arrowhead={quote(head)}, arrowtail={quote(tail)}{colour}];"
        )
    lines.append("}")
    return "\n".join(lines) + "\n"
