"""The geometry of a bond-graph drawing, with no plotting library.

Two layers, each usable on its own:

* :func:`layout` places the elements: junctions and two-ports on a straight
  main row (the *spine*), 1-ports hung above and below their junction,
  branches of the junction structure on rows of their own;
* :func:`drawing_geometry` turns the layout and the causality into pure
  geometry (line segments and text boxes in data coordinates), so it can be
  tested, or drawn by any means (:mod:`bondgraph.render.plots` draws it with
  matplotlib).

Drawing conventions (as in the bond-graph literature and 20-sim):

* each bond is a line with a half-arrow (one barb, on the left side of the
  line seen from tail to head) at its head, pointing the way of positive
  power;
* the causal stroke is a short line across the bond at the end of the
  element that receives the effort (and so sets the flow);
* storages in derivative causality and resistors given an arbitrary
  causality (the ones that break an algebraic loop) are drawn in orange;
  :attr:`DrawingGeometry.legend` says what the orange marks of a drawing
  mean;
* a model made of components is drawn at its top level unless asked for
  flat: each component one box, labelled ``motor : dc_motor``, with its
  ports marked on the edge where their bonds meet it and named inside
  (:class:`PortGeometry`);
* a bond between elements that are not on one row or one column is drawn
  as an orthogonal polyline (an L or a Z) that leaves and enters the labels
  on a side, beside the other bonds of that side, so that the causal
  strokes and half-arrows of bonds that meet at one junction stay apart.

Examples
--------
>>> from bondgraph import BondGraph
>>> from bondgraph.render.layout import drawing_geometry
>>> bg = BondGraph("rc").add("E", "Se").add("J", "1").add("R", "R", value=1.0)
>>> _ = bg.connect("E", "J"); _ = bg.connect("J", "R")
>>> geometry = drawing_geometry(bg)
>>> [(b.number, b.stroke_end) for b in geometry.bonds]
[(1, 'J'), (2, 'R')]
>>> geometry.element("E").label, geometry.element("J").label
('Se:E', '1')
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from itertools import pairwise

import networkx as nx

from ..checks import shorten
from ..compose import Component, Port
from ..derive.assignment import causality_or_reason
from ..derive.causality import Causality
from ..elements import Element, kind_of
from ..errors import ModelError
from ..model import Bond, BondGraph
from ..variables import qualified
from .hierarchy import LevelBond, top_level

__all__ = [
    "CHAR_WIDTH",
    "HIGHLIGHT",
    "SMALL",
    "TEXT_HEIGHT",
    "LEGEND_TEXT",
    "SPREAD",
    "VALUE_SIZE",
    "BondGeometry",
    "DrawingGeometry",
    "ElementGeometry",
    "PortGeometry",
    "component_box",
    "component_title",
    "drawing_geometry",
    "label_box",
    "layout",
    "value_text",
]

Point = tuple[float, float]
Box = tuple[float, float, float, float]  # x0, y0, x1, y1

HIGHLIGHT = "#ff8c00"
"""The colour of non-preferred causality (derivative storage, arbitrary R)."""

CHAR_WIDTH = 0.12  # estimated width of one character of a label, data units
TEXT_HEIGHT = 0.3  # estimated height of a label, data units
SMALL = 0.65  # size of the small texts (junction names, bond numbers) relative to labels
ROW = 1.2  # distance between rows
MIN_COLUMN = 1.6  # smallest distance between columns
GAP = 0.06  # room left between a label and the end of a bond line
BARB = 0.2  # length of the half-arrow barb
STROKE = 0.11  # half length of the causal stroke
VALUE_SIZE = 0.8  # size of the parameter values written beside the labels, relative to labels
VALUE_GAP = 0.1  # room between a label and its value
SPREAD = 0.42  # distance between the ends of bonds that leave one side of a label
_MARGIN = 0.08  # extra room around a label when looking for a free place
_MIN_LINE = 0.4  # shortest visible bond line between a 1-port and its junction
_VALUE_CHARS = 48  # longest value text written beside a label


# -- layout ------------------------------------------------------------------
def _is_junction(kind: str) -> bool:
    spec = kind_of(kind)
    return spec is not None and spec.is_junction


def label_box(kind: str, name: str, at: Point = (0.0, 0.0), *, value: str = "") -> Box:
    """The estimated box ``(x0, y0, x1, y1)`` of an element's label centred at ``at``.

    A 1-port or two-port shows ``kind:name``; a junction shows ``0`` or
    ``1`` with its name in small text at the lower right. Each character is
    taken as :data:`CHAR_WIDTH` wide and a line as :data:`TEXT_HEIGHT` high.
    A ``value`` (see :func:`value_text`) is written to the right of a
    1-port's or two-port's label, in text :data:`VALUE_SIZE` as large.

    Examples
    --------
    >>> label_box("I", "I8", (1.0, 2.0))
    (0.76, 1.85, 1.24, 2.15)
    >>> label_box("R", "R1", value="= 2.0")
    (-0.24, -0.15, 0.82, 0.15)
    """
    x, y = at
    half = TEXT_HEIGHT / 2
    if not _is_junction(kind):
        width = CHAR_WIDTH * len(f"{kind}:{name}")
        right = x + width / 2
        if value:
            right += VALUE_GAP + CHAR_WIDTH * VALUE_SIZE * len(value)
        return _round_box((x - width / 2, y - half, right, y + half))
    sub_left = x + CHAR_WIDTH / 2 + 0.02
    sub_width = CHAR_WIDTH * SMALL * len(name)
    sub_low = y - 0.1 - SMALL * half
    return _round_box((x - CHAR_WIDTH / 2, min(y - half, sub_low), sub_left + sub_width, y + half))


_LAW_RESULT = {"q": "e", "p": "f", "f": "e", "e": "f"}  # a law's argument -> the variable it gives


def _number(value: float | str) -> str:
    if isinstance(value, str):
        return value
    text = format(float(value), ".4g")
    return text if any(c in text for c in ".einf") else text + ".0"


def value_text(element: Element) -> str:
    """The parameter of ``element`` as written beside its label (``"= 2.0"``), or ``""``.

    A number or expression is written ``= value``, a source's input ``= u``,
    a law with its variables (``e(q) = k*q + k3*q**3``), followed by the
    element's own parameters. Texts longer than 48 characters are cut with
    ``...``. A junction, or an element with no parameter, gets ``""``.

    Examples
    --------
    >>> from bondgraph.elements import Element
    >>> value_text(Element("R1", "R", value=2.0)), value_text(Element("C1", "C", value=6.666666e-06))
    ('= 2.0', '= 6.667e-06')
    >>> value_text(Element("K", "C", law="k*q", params={"k": 4.0}))
    'e(q) = k*q; k = 4.0'
    >>> value_text(Element("V", "Se", input="u_V")), value_text(Element("J", "1"))
    ('= u_V', '')
    """
    spec = element.spec
    if spec.is_junction:
        return ""
    parts = []
    for field_name, argument in spec.law_arguments.items():
        law = getattr(element, field_name, None)
        if law:
            parts.append(f"{_LAW_RESULT.get(argument, 'y')}({argument}) = {law}")
    if not parts:
        parameter = element.parameter
        if parameter is not None:
            parts.append(f"= {_number(parameter)}")
        elif element.input:
            parts.append(f"= {element.input}")
    text = "; ".join(parts)
    if element.params:
        own = ", ".join(f"{key} = {_number(value)}" for key, value in element.params.items())
        text = f"{text}; {own}" if text else own
    return shorten(text, _VALUE_CHARS)


def _round_box(box: Box) -> Box:
    return (round(box[0], 9), round(box[1], 9), round(box[2], 9), round(box[3], 9))


def _overlap(a: Box, b: Box) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def _grow(box: Box, by: float) -> Box:
    return (box[0] - by, box[1] - by, box[2] + by, box[3] + by)


def _has(kind: str, flag: str) -> bool:
    """True when ``kind`` is an element kind with ``flag`` (``is_driven``); a component's node has none."""
    spec = kind_of(kind)
    return spec is not None and bool(getattr(spec, flag))


@dataclass(frozen=True)
class _Node:
    """A node to place: an element (its label box from its kind and name) or a component (its own box)."""

    name: str
    kind: str
    size: Box | None = None  # a component's box around (0, 0)


class _Sketch:
    """What the layout places: nodes, the bonds between them, and the room each takes."""

    def __init__(self, name: str, nodes: Sequence[_Node], bonds: Sequence[Bond], values: Mapping[str, str]) -> None:
        self.name = name
        self.elements = tuple(nodes)
        self.bonds = tuple(bonds)
        self.values = dict(values)
        self.nodes = {n.name: n for n in nodes}
        self._of: dict[str, list[Bond]] = {n.name: [] for n in nodes}
        for bond in bonds:
            self._of[bond.tail].append(bond)
            if bond.head != bond.tail:
                self._of[bond.head].append(bond)

    @classmethod
    def of(cls, bg: BondGraph, values: Mapping[str, str]) -> _Sketch:
        return cls(bg.name, [_Node(e.name, e.kind) for e in bg.elements], bg.bonds, values)

    def bonds_of(self, name: str) -> tuple[Bond, ...]:
        return tuple(self._of[name])

    def box(self, name: str, at: Point = (0.0, 0.0)) -> Box:
        node = self.nodes[name]
        if node.size is None:
            return label_box(node.kind, name, at, value=self.values.get(name, ""))
        x, y = at
        x0, y0, x1, y1 = node.size
        return _round_box((x + x0, y + y0, x + x1, y + y1))


class _Placer:
    """Places the elements of one connected part of a graph, avoiding overlaps."""

    def __init__(self, bg: _Sketch, names: Sequence[str], column: float) -> None:
        self.bg = bg
        self.names = list(names)
        self.index = {e.name: i for i, e in enumerate(bg.elements)}
        self.kind = {e.name: e.kind for e in bg.elements}
        self.column = column
        self.whole = nx.Graph()
        self.whole.add_nodes_from(self.names)
        for bond in bg.bonds:
            if bond.tail in self.whole and bond.head in self.whole and bond.tail != bond.head:
                self.whole.add_edge(bond.tail, bond.head)
        self.structure = [n for n in self.names if self._is_structure(n)]
        self.pos: dict[str, Point] = {}
        self.side: dict[str, int] = {}
        self.chain_ends: dict[str, tuple[bool, bool]] = {}  # name -> (first, last) of its row
        self.taken: list[Box] = []
        self.branches = 0

    def _is_structure(self, name: str) -> bool:
        kind = self.kind[name]
        return _is_junction(kind) or _has(kind, "is_two_port") or self.whole.degree(name) >= 2

    def _sorted(self, names: Iterable[str]) -> list[str]:
        return sorted(names, key=self.index.__getitem__)

    def _box(self, name: str, at: Point) -> Box:
        return self.bg.box(name, at)

    def _free(self, name: str, at: Point) -> bool:
        box = _grow(self._box(name, at), _MARGIN)
        return not any(_overlap(box, other) for other in self.taken)

    def _claim(self, name: str, at: Point) -> None:
        self.pos[name] = (round(at[0], 9), round(at[1], 9))
        self.taken.append(self._box(name, at))

    # -- the junction structure
    def _bfs(self, graph: nx.Graph, start: str) -> tuple[dict[str, int], dict[str, str]]:
        """Distances and predecessors, visiting neighbours in element order."""
        depth, before = {start: 0}, {}
        queue = deque([start])
        while queue:
            node = queue.popleft()
            for other in self._sorted(graph.neighbors(node)):
                if other not in depth:
                    depth[other] = depth[node] + 1
                    before[other] = node
                    queue.append(other)
        return depth, before

    def _farthest(self, depth: Mapping[str, int]) -> str:
        most = max(depth.values())
        return self._sorted(n for n, d in depth.items() if d == most)[0]

    def _path(self, graph: nx.Graph, start: str, end: str) -> list[str]:
        _, before = self._bfs(graph, start)
        path = [end]
        while path[-1] != start:
            path.append(before[path[-1]])
        return path[::-1]

    def _spine(self, core: nx.Graph) -> list[str]:
        sources = [n for n in self.names if _has(self.kind[n], "is_driven")]
        start = self.structure[0]
        for source in sources:
            linked = self._sorted(n for n in self.whole.neighbors(source) if n in core)
            if linked:
                start = linked[0]
                break
        from_start, _ = self._bfs(core, start)
        one = self._farthest(from_start)
        other = self._farthest(self._bfs(core, one)[0])
        path = self._path(core, one, other)
        if from_start[path[0]] > from_start[path[-1]]:
            path.reverse()
        return path

    def _place_row(self, nodes: Sequence[str], x: float, y: float, side: int) -> None:
        for i, node in enumerate(nodes):
            self._claim(node, (x + i * self.column, y))
            self.side[node] = side
            self.chain_ends[node] = (i == 0, i == len(nodes) - 1)

    def _row_fits(self, nodes: Sequence[str], x: float, y: float) -> bool:
        return all(self._free(n, (x + i * self.column, y)) for i, n in enumerate(nodes))

    def _corridor(self, x: float, y0: float, y1: float) -> Box:
        low, high = sorted((y0, y1))
        return (x - 0.15, low + TEXT_HEIGHT, x + 0.15, high - TEXT_HEIGHT)

    def _place_branch(self, parent: str, chain: Sequence[str], core: nx.Graph) -> None:
        first = chain[0]
        anchors = [n for n in core.neighbors(first) if n in self.pos]
        x = round(sum(self.pos[n][0] for n in anchors) / len(anchors) / self.column) * self.column
        px, py = self.pos[parent]
        straight = len(anchors) == 1
        home = self.side[parent]
        if home:
            sides = (home, -home)
        else:
            sides = (-1, 1) if self.branches % 2 == 0 else (1, -1)
            self.branches += 1
        limit = 2 * len(self.names) + 4
        for step in range(2 if straight else 1, limit):
            for side in sides:
                y = py + side * step * ROW
                corridor = self._corridor(px, py, y) if straight else None
                if corridor and any(_overlap(corridor, t) for t in self.taken):
                    continue
                if self._row_fits(chain, x, y):
                    if corridor:
                        self.taken.append(corridor)
                    self._place_row(chain, x, y, side)
                    return
        low = min(b[1] for b in self.taken) - 2 * ROW
        self._place_row(chain, x, low, sides[0])

    def _place_structure(self) -> None:
        core = self.whole.subgraph(self.structure)
        spine = self._spine(core)
        self._place_row(spine, 0.0, 0.0, 0)
        queue = deque(spine)
        while queue:
            parent = queue.popleft()
            for node in self._sorted(core.neighbors(parent)):
                if node in self.pos:
                    continue
                rest = core.subgraph(n for n in self.structure if n not in self.pos)
                chain = self._path(rest, node, self._farthest(self._bfs(rest, node)[0]))
                self._place_branch(parent, chain, core)
                queue.extend(chain)

    # -- the 1-ports
    def _slots(self, node: str, port: str) -> list[Point]:
        x, y = self.pos[node]
        side = self.side.get(node) or 1
        first, last = self.chain_ends.get(node, (False, False))
        dx, half = self.column, self.column / 2
        slots: list[Point] = []
        source = _has(self.kind[port], "is_driven")
        if first and source:
            slots.append((x - dx, y))
        slots += [(x, y + side * ROW), (x, y - side * ROW)]
        if last:
            slots.append((x + dx, y))
        if first and not source:
            slots.append((x - dx, y))
        for s in (side, -side):
            slots += [(x + half, y + s * ROW), (x - half, y + s * ROW)]
        return slots

    def _fits(self, node: str, port: str, at: Point) -> bool:
        """``port`` fits at ``at``, with a visible piece of bond line to ``node``."""
        if not self._free(port, at):
            return False
        (x0, y0), (x1, y1) = self.pos[node], at
        length = math.hypot(x1 - x0, y1 - y0)
        if length == 0:
            return False
        ux, uy = (x1 - x0) / length, (y1 - y0) / length
        cut = _exit(self._box(node, (x0, y0)), (x0, y0), (ux, uy))
        cut += _exit(self._box(port, at), at, (-ux, -uy))
        return length - cut - 2 * GAP >= _MIN_LINE

    def _nearest_free(self, node: str, port: str) -> Point:
        x, y = self.pos[node]
        half = self.column / 2
        for radius in range(1, 4 * len(self.names) + 8):
            ring = [
                (x + i * half, y + j * ROW)
                for i in range(-radius, radius + 1)
                for j in range(-radius, radius + 1)
                if max(abs(i), abs(j)) == radius
            ]
            ring.sort(key=lambda p: (math.hypot(p[0] - x, p[1] - y), -p[1], p[0]))
            for at in ring:
                if self._fits(node, port, at):
                    return at
        raise AssertionError("no free place found")  # pragma: no cover - the rings grow past every label

    def _place_ports(self) -> None:
        owners = sorted(self.pos, key=lambda n: list(self.pos).index(n))
        for node in owners:
            ports = [b.other(node) for b in self.bg.bonds_of(node)]
            for port in ports:
                if port in self.pos or port not in self.whole:
                    continue
                at = next((s for s in self._slots(node, port) if self._fits(node, port, s)), None)
                self._claim(port, at or self._nearest_free(node, port))

    def run(self) -> dict[str, Point]:
        if self.structure:
            self._place_structure()
            self._place_ports()
        for i, name in enumerate(self._sorted(n for n in self.names if n not in self.pos)):
            self._claim(name, (i * self.column, 0.0))
        return self.pos


def _parts(bg: _Sketch) -> list[list[str]]:
    """The connected parts of the graph, each in element order, in order of their first element."""
    order = [e.name for e in bg.elements]
    graph = nx.Graph()
    graph.add_nodes_from(order)
    graph.add_edges_from((b.tail, b.head) for b in bg.bonds)
    seen: set[str] = set()
    parts = []
    for name in order:
        if name not in seen:
            part = nx.node_connected_component(graph, name)
            seen |= part
            parts.append([n for n in order if n in part])
    return parts


def _column(bg: _Sketch) -> float:
    """Room for the widest right part of a label next to the widest left part, and a bond between."""
    boxes = [bg.box(e.name) for e in bg.elements]
    left = max((-b[0] for b in boxes), default=0.0)
    right = max((b[2] for b in boxes), default=0.0)
    return max(MIN_COLUMN, round(left + right + 0.7, 6))


def _values(bg: BondGraph, show: bool) -> dict[str, str]:
    if not show:
        return {}
    return {e.name: text for e in bg.elements if (text := value_text(e))}


def layout(bg: BondGraph, *, show_values: bool = False) -> dict[str, Point]:
    """Place the elements of ``bg`` for drawing: name -> ``(x, y)``.

    The junctions and two-ports on the longest path through the junction
    structure (found from the first source's junction) form the main row,
    from left to right; the first source sits to the left of it. Every
    1-port hangs above or below its junction (alternately, then beside it);
    branches of the junction structure get rows of their own, below or above
    the row they leave from. Parts of the graph that are not bonded to each
    other are stacked downwards. No two labels (as estimated by
    :func:`label_box`) overlap, and the same graph always gets the same
    positions.

    Parameters
    ----------
    bg : BondGraph
        The model; it need not be valid.
    show_values : bool
        Keep room for each element's parameter (:func:`value_text`) to the
        right of its label.

    Returns
    -------
    dict of str to (float, float)
        Positions in data units, in element order.

    Examples
    --------
    >>> from bondgraph import BondGraph
    >>> from bondgraph.render.layout import layout
    >>> bg = BondGraph().add("E", "Se").add("J", "1").add("L", "I", value=1.0)
    >>> _ = bg.add("R", "R", value=2.0)
    >>> for tail, head in [("E", "J"), ("J", "L"), ("J", "R")]:
    ...     _ = bg.connect(tail, head)
    >>> layout(bg)
    {'E': (-1.6, 0.0), 'J': (0.0, 0.0), 'L': (0.0, 1.2), 'R': (0.0, -1.2)}
    """
    return _place(_Sketch.of(bg, _values(bg, show_values)))


def _place(sketch: _Sketch) -> dict[str, Point]:
    """The positions of the nodes of ``sketch`` (see :func:`layout`)."""
    column = _column(sketch)
    positions: dict[str, Point] = {}
    bottom = None
    for part in _parts(sketch):
        placed = _Placer(sketch, part, column).run()
        boxes = [sketch.box(n, p) for n, p in placed.items()]
        top = max(b[3] for b in boxes)
        shift = 0.0 if bottom is None else bottom - ROW - top
        for name, (x, y) in placed.items():
            positions[name] = (x, round(y + shift, 9))
        bottom = min(b[1] for b in boxes) + shift
    return {e.name: positions[e.name] for e in sketch.elements}


# -- geometry ----------------------------------------------------------------
@dataclass(frozen=True)
class PortGeometry:
    """A port of a component, marked on the edge of its box and named inside it.

    Attributes
    ----------
    name : str
        The port's name (``shaft``).
    label : str
        How a bond end names it (``motor.shaft``).
    side : str
        The edge of the box it is on: ``"N"``, ``"E"``, ``"S"`` or ``"W"``.
    point : (float, float)
        The mark on the edge, where the bond meets the box.
    text_position : (float, float)
        The anchor of its name, just inside the box.
    align : str
        How the name sits at ``text_position``: ``"left"``, ``"right"`` or
        ``"center"`` (horizontally; always centred vertically).
    box : (float, float, float, float)
        The estimated room of its name.
    domain, power : str or None
        As the component declares them.
    bond : int or None
        The bond joined there, or None for a port that no bond of this
        level joins (drawn as an open mark).
    """

    name: str
    label: str
    side: str
    point: Point
    text_position: Point
    align: str
    box: Box
    domain: str | None
    power: str | None
    bond: int | None


@dataclass(frozen=True)
class ElementGeometry:
    """How one element is drawn.

    Attributes
    ----------
    name, kind : str
        The element.
    label : str
        The main text: ``kind:name`` (``I:I8``, ``TF:m1``), or ``0`` / ``1``
        for a junction.
    sublabel : str
        Small text beside the main one: a junction's name, else ``""``.
    position : (float, float)
        Centre of the main text.
    box : (float, float, float, float)
        ``(x0, y0, x1, y1)``: the estimated room of all its text.
    highlight : bool
        True for a storage in derivative causality or a resistor given an
        arbitrary causality.
    value : str
        The parameter written to the right of the label (``"= 2.0"``, see
        :func:`value_text`), or ``""`` when values are not shown.
    model : str
        For a component drawn as one box (the top level of a model made of
        components): the component's model name (``dc_motor``); the label
        is then ``"motor : dc_motor"``, the box is the drawn frame, and
        ``kind`` is ``""``. ``""`` for an element.
    ports : tuple of PortGeometry
        A component's ports, marked on the edge of its box; empty for an element.
    """

    name: str
    kind: str
    label: str
    sublabel: str
    position: Point
    box: Box
    highlight: bool
    value: str = ""
    model: str = ""
    ports: tuple[PortGeometry, ...] = ()

    @property
    def is_component(self) -> bool:
        """True for a component drawn as one box."""
        return bool(self.model)

    def port(self, name: str) -> PortGeometry:
        """The port ``name`` of a component's box."""
        for item in self.ports:
            if item.name == name:
                return item
        raise ModelError(f"expected a port named {name!r} on the box of {self.name!r}; there is none")

    @property
    def text(self) -> str:
        """The label with its value, as read: ``"R:R1 = 2.0"``."""
        return f"{self.label} {self.value}" if self.value else self.label


@dataclass(frozen=True)
class BondGeometry:
    """How one bond is drawn.

    Attributes
    ----------
    number : int
        The bond number.
    tail, head : str
        The elements at the two ends; the half-arrow points at ``head``.
    start, end : (float, float)
        The ends of the drawn line, at the tail and at the head; both stop
        short of the labels.
    barb : ((float, float), (float, float))
        The half-arrow: from the tip (``end``) back to the end of the barb,
        on the left of the line seen from tail to head (along the last
        segment of :attr:`points`).
    stroke : ((float, float), (float, float)) or None
        The causal stroke across the line at the stroke end (across the
        first or last segment), or None when causality could not be
        assigned.
    stroke_end : str or None
        The element at the stroke end (it receives the effort).
    number_position : (float, float)
        Where the bond number is written: beside the middle of the longest
        segment, on the right unless that side is taken.
    highlight : bool
        True when the bond belongs to a highlighted element or was itself
        given an arbitrary causality.
    points : tuple of (float, float)
        The drawn polyline from ``start`` to ``end``: two points for a
        straight bond, three or four for a bond routed round a corner.
    """

    number: int
    tail: str
    head: str
    start: Point
    end: Point
    barb: tuple[Point, Point]
    stroke: tuple[Point, Point] | None
    stroke_end: str | None
    number_position: Point
    highlight: bool
    points: tuple[Point, ...] = field(default=())

    def __post_init__(self) -> None:
        if not self.points:
            object.__setattr__(self, "points", (self.start, self.end))

    @property
    def segments(self) -> tuple[tuple[Point, Point], ...]:
        """The line pieces of :attr:`points`, from the tail end to the head end."""
        return tuple(pairwise(self.points))

    @property
    def routed(self) -> bool:
        """True when the bond is drawn round a corner (more than one segment)."""
        return len(self.points) > 2


#: What the orange marks of a drawing mean, by the kind of mark.
LEGEND_TEXT = {
    "derivative": "storage in derivative causality (no state of its own)",
    "resistor": "resistor with arbitrary causality (breaks an algebraic loop)",
    "bond": "bond with arbitrary causality (breaks an algebraic loop)",
}


@dataclass(frozen=True)
class DrawingGeometry:
    """A bond graph drawing as plain geometry in data units.

    Attributes
    ----------
    name : str
        The model's name.
    elements : tuple of ElementGeometry
        In element order.
    bonds : tuple of BondGeometry
        In bond order.
    causality : Causality or None
        The causality drawn, or None when it could not be assigned.
    conflict : str or None
        Why there are no causal strokes (the causal conflict), or None.
    bounds : (float, float, float, float)
        ``(x0, y0, x1, y1)`` around everything drawn.
    inside : tuple of (str, str)
        ``(name, kind)`` of the elements in non-preferred causality that are
        inside a component drawn as one box (the box is drawn orange, and
        the legend names them); empty for a flat drawing.
    """

    name: str
    elements: tuple[ElementGeometry, ...]
    bonds: tuple[BondGeometry, ...]
    causality: Causality | None
    conflict: str | None
    bounds: Box
    inside: tuple[tuple[str, str], ...] = ()

    def element(self, name: str) -> ElementGeometry:
        """The geometry of element ``name``."""
        for item in self.elements:
            if item.name == name:
                return item
        raise ModelError(f"expected an element named {name!r} in the drawing of {self.name!r}; there is none")

    def bond(self, number: int) -> BondGeometry:
        """The geometry of bond ``number``."""
        for item in self.bonds:
            if item.number == number:
                return item
        raise ModelError(f"expected bond {number} in the drawing of {self.name!r}; there is none")

    @property
    def highlighted(self) -> tuple[str, ...]:
        """The names of the highlighted elements, in element order."""
        return tuple(e.name for e in self.elements if e.highlight)

    @property
    def derivative(self) -> tuple[str, ...]:
        """The storages drawn in derivative causality (orange), in element order."""
        own = [e.name for e in self.elements if e.highlight and _has(e.kind, "is_storage")]
        return tuple(own + [name for name, kind in self.inside if _has(kind, "is_storage")])

    @property
    def legend(self) -> tuple[tuple[str, str], ...]:
        """``(mark, explanation)`` for each kind of orange mark the drawing has; empty when none.

        The marks are ``"derivative"`` (storages in derivative causality),
        ``"resistor"`` and ``"bond"`` (arbitrary causality in an algebraic
        loop); the explanation is :data:`LEGEND_TEXT` followed by the names
        (``"storage in derivative causality (...): I15"``).
        """
        resistors = tuple(
            [e.name for e in self.elements if e.highlight and _has(e.kind, "is_resistor")]
            + [name for name, kind in self.inside if _has(kind, "is_resistor")]
        )
        arbitrary = () if self.causality is None else self.causality.arbitrary
        bonds = tuple(a for a in arbitrary if a.startswith("bond "))
        found = (("derivative", self.derivative), ("resistor", resistors), ("bond", bonds))
        return tuple((mark, f"{LEGEND_TEXT[mark]}: {', '.join(names)}") for mark, names in found if names)


def _exit(box: Box, centre: Point, direction: Point) -> float:
    """Distance from ``centre`` along unit ``direction`` to the edge of ``box``."""
    distances = []
    for axis in (0, 1):
        d = direction[axis]
        if abs(d) > 1e-12:
            edge = box[2 + axis] if d > 0 else box[axis]
            distances.append((edge - centre[axis]) / d)
    return max(0.0, min(distances)) if distances else 0.0


def _unit(p: Point, q: Point) -> Point:
    length = math.hypot(q[0] - p[0], q[1] - p[1]) or 1.0
    return ((q[0] - p[0]) / length, (q[1] - p[1]) / length)


def _ends(
    points: Sequence[Point], stroke_at_head: bool | None
) -> tuple[tuple[Point, Point], tuple[Point, Point] | None]:
    """The half-arrow at the last point and the causal stroke at the first or last point."""
    end = points[-1]
    ux, uy = _unit(points[-2], end)
    back, out = BARB * math.cos(math.radians(30)), BARB * math.sin(math.radians(30))
    barb = (end, (end[0] - back * ux - out * uy, end[1] - back * uy + out * ux))
    if stroke_at_head is None:
        return barb, None
    if stroke_at_head:
        (cx, cy), (vx, vy) = end, (ux, uy)
    else:
        (cx, cy), (vx, vy) = points[0], _unit(points[0], points[1])
    return barb, ((cx - STROKE * vy, cy + STROKE * vx), (cx + STROKE * vy, cy - STROKE * vx))


def _bond_geometry(
    bond_number: int,
    tail: ElementGeometry,
    head: ElementGeometry,
    stroke_end: str | None,
    highlight: bool,
    pull: float = 0.0,
    shift: float = 0.0,
) -> BondGeometry:
    """A straight bond from label to label; ``pull`` keeps its ends further from the labels.

    ``shift`` moves the line sideways (to its right), for a second bond
    between the same two nodes.
    """
    (x0, y0), (x1, y1) = tail.position, head.position
    length = math.hypot(x1 - x0, y1 - y0) or 1.0
    ux, uy = (x1 - x0) / length, (y1 - y0) / length
    nx_, ny_ = -uy, ux  # the left of the line, seen from tail to head
    if shift:
        x0, y0, x1, y1 = x0 - shift * nx_, y0 - shift * ny_, x1 - shift * nx_, y1 - shift * ny_
    cut0 = _exit(tail.box, (x0, y0), (ux, uy)) + _gap(tail) + pull
    cut1 = _exit(head.box, (x1, y1), (-ux, -uy)) + _gap(head) + pull
    if cut0 + cut1 > 0.8 * length:  # labels too close: keep a visible piece of line
        scale = 0.8 * length / (cut0 + cut1)
        cut0, cut1 = cut0 * scale, cut1 * scale
    start = (x0 + cut0 * ux, y0 + cut0 * uy)
    end = (x1 - cut1 * ux, y1 - cut1 * uy)
    barb, stroke = _ends((start, end), None if stroke_end is None else stroke_end == head.name)
    middle = ((start[0] + end[0]) / 2, (start[1] + end[1]) / 2)
    offset = 0.16
    number_at = (middle[0] - offset * nx_, middle[1] - offset * ny_)
    return _geometry(bond_number, tail, head, (start, end), barb, stroke, stroke_end, number_at, highlight)


def _geometry(
    number: int,
    tail: ElementGeometry,
    head: ElementGeometry,
    points: Sequence[Point],
    barb: tuple[Point, Point],
    stroke: tuple[Point, Point] | None,
    stroke_end: str | None,
    number_at: Point,
    highlight: bool,
) -> BondGeometry:
    rounded = tuple(_round_point(p) for p in points)
    return BondGeometry(
        number=number,
        tail=tail.name,
        head=head.name,
        start=rounded[0],
        end=rounded[-1],
        barb=(_round_point(barb[0]), _round_point(barb[1])),
        stroke=None if stroke is None else (_round_point(stroke[0]), _round_point(stroke[1])),
        stroke_end=stroke_end,
        number_position=_round_point(number_at),
        highlight=highlight,
        points=rounded,
    )


def _round_point(p: Point) -> Point:
    return (round(p[0], 9), round(p[1], 9))


# -- routing of bonds round corners ---------------------------------------------------------
_SIDE = {"E": (1.0, 0.0), "W": (-1.0, 0.0), "N": (0.0, 1.0), "S": (0.0, -1.0)}
_OPPOSITE = {"E": "W", "W": "E", "N": "S", "S": "N"}
_END_LEG = 0.3  # shortest first and last segment of a routed bond (room for the stroke and barb)
_CLEAR = 0.1  # room kept between a routed bond and the labels it passes
_PARALLEL = 0.24  # closest two parallel bond segments may run side by side
_NEAR_END = 0.22  # closest a routed bond may pass the end of another bond
_MARK_CLEAR = 0.08  # closest a causal stroke or half-arrow may come to another bond
_NUMBER = (0.1, 0.1)  # half width and height of the room of a bond number


def _manhattan(p: Point, q: Point) -> float:
    return round(abs(p[0] - q[0]) + abs(p[1] - q[1]), 9)


def _aligned(p: Point, q: Point) -> bool:
    return abs(p[0] - q[0]) < 1e-9 or abs(p[1] - q[1]) < 1e-9


def _side_of(p: Point, q: Point) -> str:
    """The side of a label at ``p`` that an axis-aligned line to ``q`` leaves from."""
    if abs(p[1] - q[1]) < 1e-9:
        return "E" if q[0] > p[0] else "W"
    return "N" if q[1] > p[1] else "S"


def _gap(element: ElementGeometry) -> float:
    """Room between a label and the end of a bond; more at a component's box, for the mark of its port."""
    return GAP + PORT_ROOM if element.is_component else GAP


def _anchor(element: ElementGeometry, side: str, offset: float) -> Point:
    """Where a bond leaving ``side`` of ``element``'s label, ``offset`` along that side, starts."""
    x, y = element.position
    x0, y0, x1, y1 = element.box
    gap = _gap(element)
    if side == "E":
        return (x1 + gap, y + offset)
    if side == "W":
        return (x0 - gap, y + offset)
    if side == "N":
        return (x + offset, y1 + gap)
    return (x + offset, y0 - gap)


def _segment_hits_box(p: Point, q: Point, box: Box) -> bool:
    """True when the axis-aligned or slanted segment ``p q`` meets ``box`` (Liang-Barsky)."""
    t0, t1 = 0.0, 1.0
    dx, dy = q[0] - p[0], q[1] - p[1]
    for step, low, high, start in ((dx, box[0], box[2], p[0]), (dy, box[1], box[3], p[1])):
        if abs(step) < 1e-12:
            if start < low or start > high:
                return False
            continue
        a, b = (low - start) / step, (high - start) / step
        if a > b:
            a, b = b, a
        t0, t1 = max(t0, a), min(t1, b)
        if t0 > t1:
            return False
    return True


def _cross(o: Point, a: Point, b: Point) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _crosses(p: Point, q: Point, r: Point, s: Point) -> bool:
    """True when segments ``p q`` and ``r s`` cross at a point inside both."""
    d1, d2 = _cross(r, s, p), _cross(r, s, q)
    d3, d4 = _cross(p, q, r), _cross(p, q, s)
    return d1 * d2 < -1e-12 and d3 * d4 < -1e-12


def _distance_to_segment(point: Point, p: Point, q: Point) -> float:
    dx, dy = q[0] - p[0], q[1] - p[1]
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0 else max(0.0, min(1.0, ((point[0] - p[0]) * dx + (point[1] - p[1]) * dy) / length2))
    return math.hypot(point[0] - p[0] - t * dx, point[1] - p[1] - t * dy)


def _segment_distance(p: Point, q: Point, r: Point, s: Point) -> float:
    if _crosses(p, q, r, s):
        return 0.0
    return min(
        _distance_to_segment(p, r, s), _distance_to_segment(q, r, s),
        _distance_to_segment(r, p, q), _distance_to_segment(s, p, q),
    )


def _side_by_side(p: Point, q: Point, r: Point, s: Point) -> bool:
    """True when two axis-aligned segments run along each other closer than :data:`_PARALLEL`."""
    for axis in (0, 1):
        other = 1 - axis
        if abs(p[other] - q[other]) < 1e-9 and abs(r[other] - s[other]) < 1e-9:  # both along ``axis``
            if abs(p[other] - r[other]) >= _PARALLEL:
                return False
            low, high = sorted((p[axis], q[axis]))
            low2, high2 = sorted((r[axis], s[axis]))
            return min(high, high2) - max(low, low2) > -0.05
    return False


class _Router:
    """Routes the bonds between elements that share no row or column, round the other bonds."""

    def __init__(self, elements: Sequence[ElementGeometry], steps: Mapping[str, float] | None = None) -> None:
        self.elements = list(elements)
        self.steps = dict(steps or {})  # a component's box -> the spacing of bonds along its top and bottom
        self.used: dict[tuple[str, str], list[float]] = {}
        self.segments: list[tuple[Point, Point]] = []
        self.marks: list[tuple[Point, Point]] = []
        self.ends: list[Point] = []
        self.numbers: list[Point] = []

    def occupy(self, bond: BondGeometry, tail: ElementGeometry, head: ElementGeometry) -> None:
        """Record a drawn bond: its segments, its ends, its number and the sides it uses."""
        self.segments.extend(bond.segments)
        self.marks.extend([bond.barb] + ([bond.stroke] if bond.stroke is not None else []))
        self.ends.extend((bond.start, bond.end))
        self.numbers.append(bond.number_position)
        points = bond.points
        if len(points) == 2 and not _aligned(tail.position, head.position):
            return
        first, last = _side_of(points[0], points[1]), _side_of(points[-1], points[-2])
        for element, side, point in ((tail, first, points[0]), (head, last, points[-1])):
            along = point[1] - element.position[1] if side in "EW" else point[0] - element.position[0]
            self.used.setdefault((element.name, side), []).append(round(along, 9))

    def _offsets(self, element: ElementGeometry, side: str, toward: int) -> list[float]:
        """Where along ``side`` a bond may leave ``element``, the side nearest ``toward`` first.

        Beside a junction's small label, one :data:`SPREAD` either way of
        the middle; along the top or bottom of a wider label, as far as its
        text goes; along the top or bottom of a component's box, every
        ``steps`` (room for the port names) as far as the box goes; on the
        left or right of a label or box, the middle only.
        """
        if element.is_component and side in "NS":
            step = self.steps.get(element.name, SPREAD)
            half = (element.box[2] - element.box[0]) / 2 - step / 2
            wanted = [0.0]
            for k in range(1, 8):
                if k * step > half:
                    break
                wanted += [toward * k * step, -toward * k * step]
            taken = self.used.get((element.name, side), [])
            return [o for o in wanted if all(abs(o - t) > 0.6 * step for t in taken)]
        if _is_junction(element.kind):
            step = SPREAD
        elif side in "NS":
            step = min(SPREAD, 0.8 * (element.box[2] - element.box[0]) / 2)
        else:
            step = 0.0
        wanted = [0.0] + ([toward * step, -toward * step] if step else [])
        taken = self.used.get((element.name, side), [])
        return [o for o in wanted if all(abs(o - t) > 0.6 * SPREAD for t in taken)]

    def _shape(self, shape: str, a: Point, b: Point, sx: int, sy: int) -> list[Point] | None:
        """The points of an L (``HV``, ``VH``) or Z (``VHV``, ``HVH``) route from anchor ``a`` to ``b``."""
        if shape == "HV":
            corner = (b[0], a[1])
            legs = ((corner[0] - a[0]) * sx, (b[1] - corner[1]) * sy)
            points = [a, corner, b]
        elif shape == "VH":
            corner = (a[0], b[1])
            legs = ((corner[1] - a[1]) * sy, (b[0] - corner[0]) * sx)
            points = [a, corner, b]
        elif shape == "VHV":
            middle = (a[1] + b[1]) / 2
            legs = ((middle - a[1]) * sy, (b[1] - middle) * sy)
            points = [a, (a[0], middle), (b[0], middle), b]
        else:
            middle = (a[0] + b[0]) / 2
            legs = ((middle - a[0]) * sx, (b[0] - middle) * sx)
            points = [a, (middle, a[1]), (middle, b[1]), b]
        if min(legs) < _END_LEG:
            return None
        # drop the middle points of a Z whose ends line up: a straight line
        clean = [points[0]]
        for point in points[1:]:
            if math.hypot(point[0] - clean[-1][0], point[1] - clean[-1][1]) > 1e-9:
                clean.append(point)
        if len(clean) == 4 and _aligned(clean[0], clean[3]):
            clean = [clean[0], clean[3]]
        return clean

    def _score(
        self,
        points: Sequence[Point],
        a: ElementGeometry,
        b: ElementGeometry,
        stroke_at_head: bool | None,
        crossing: bool = False,
    ) -> float | None:
        """How bad a route looks (lower is better), or None when it collides.

        A route may not pass through a label, run along another bond, or come
        near another bond's causal stroke or half-arrow; it may cross
        another bond only when ``crossing`` (at a high cost).
        """
        segments = list(pairwise(points))
        for i, (p, q) in enumerate(segments):
            for element in self.elements:
                if (element is a and i == 0) or (element is b and i == len(segments) - 1):
                    continue
                if _segment_hits_box(p, q, _grow(element.box, _CLEAR)):
                    return None
        crossings = 0
        for p, q in segments:
            for r, s in self.segments:
                if _side_by_side(p, q, r, s):
                    return None
                if _crosses(p, q, r, s):
                    if not crossing:
                        return None
                    crossings += 1
            if any(_distance_to_segment(end, p, q) < _NEAR_END for end in self.ends):
                return None
            if any(_segment_distance(p, q, r, s) < _MARK_CLEAR for r, s in self.marks):
                return None
        barb, stroke = _ends(points, stroke_at_head)
        for r, s in [barb] + ([stroke] if stroke is not None else []):
            if any(_segment_distance(r, s, u, v) < _MARK_CLEAR for u, v in [*self.segments, *self.marks]):
                return None
        hidden = sum(
            _segment_hits_box(p, q, (x - _NUMBER[0], y - _NUMBER[1], x + _NUMBER[0], y + _NUMBER[1]))
            for p, q in segments
            for x, y in self.numbers
        )
        length = sum(math.hypot(q[0] - p[0], q[1] - p[1]) for p, q in segments)
        return (len(points) - 2) + 3.0 * crossings + 4.0 * hidden + 0.05 * length

    def route(self, a: ElementGeometry, b: ElementGeometry, stroke_at_head: bool | None) -> list[Point] | None:
        """The best orthogonal route from ``a`` to ``b``, or None when every one collides.

        Routes that cross no other bond are preferred to any that does.
        """
        for crossing in (False, True):
            found = self._best(a, b, stroke_at_head, crossing)
            if found is not None:
                return found
        return None

    def _best(
        self, a: ElementGeometry, b: ElementGeometry, stroke_at_head: bool | None, crossing: bool
    ) -> list[Point] | None:
        (xa, ya), (xb, yb) = a.position, b.position
        sx, sy = (1 if xb > xa else -1), (1 if yb > ya else -1)
        horizontal, vertical = ("E" if sx > 0 else "W"), ("N" if sy > 0 else "S")
        best: tuple[float, list[Point], tuple[str, float], tuple[str, float]] | None = None
        shapes = (
            ("HV", horizontal, _OPPOSITE[vertical]),
            ("VH", vertical, _OPPOSITE[horizontal]),
            ("VHV", vertical, _OPPOSITE[vertical]),
            ("HVH", horizontal, _OPPOSITE[horizontal]),
        )
        for shape, side_a, side_b in shapes:
            toward_a = sy if side_a in "EW" else sx
            toward_b = -sy if side_b in "EW" else -sx
            for offset_a in self._offsets(a, side_a, toward_a):
                for offset_b in self._offsets(b, side_b, toward_b):
                    points = self._shape(shape, _anchor(a, side_a, offset_a), _anchor(b, side_b, offset_b), sx, sy)
                    if points is None:
                        continue
                    score = self._score(points, a, b, stroke_at_head, crossing)
                    if score is None:
                        continue
                    score += 0.6 * (offset_a != 0) + 0.6 * (offset_b != 0)
                    if best is None or score < best[0] - 1e-9:
                        best = (score, points, (side_a, offset_a), (side_b, offset_b))
        return None if best is None else best[1]

    def number_position(self, points: Sequence[Point], own: Sequence[tuple[Point, Point]]) -> Point:
        """Beside the middle of the longest segment, on the right of the bond if that side is free."""
        order = sorted(
            range(len(points) - 1),
            key=lambda i: (-round(math.hypot(points[i + 1][0] - points[i][0], points[i + 1][1] - points[i][1]), 6), i),
        )
        first: Point | None = None
        for i in order:
            p, q = points[i], points[i + 1]
            ux, uy = _unit(p, q)
            middle = ((p[0] + q[0]) / 2, (p[1] + q[1]) / 2)
            for side in (1.0, -1.0):  # right, then left
                at = (middle[0] + side * 0.16 * uy, middle[1] - side * 0.16 * ux)
                first = first or at
                room = (at[0] - _NUMBER[0], at[1] - _NUMBER[1], at[0] + _NUMBER[0], at[1] + _NUMBER[1])
                if any(_segment_hits_box(r, s, room) for r, s in [*self.segments, *own]):
                    continue
                if any(_overlap(room, e.box) for e in self.elements):
                    continue
                if any(math.hypot(at[0] - x, at[1] - y) < 2 * _NUMBER[0] for x, y in self.numbers):
                    continue
                return at
        assert first is not None
        return first


def _routed_geometry(
    number: int,
    tail: ElementGeometry,
    head: ElementGeometry,
    points: Sequence[Point],
    stroke_end: str | None,
    highlight: bool,
    router: _Router,
) -> BondGeometry:
    barb, stroke = _ends(points, None if stroke_end is None else stroke_end == head.name)
    own = list(pairwise(points)) + [barb] + ([stroke] if stroke else [])
    number_at = router.number_position(points, own)
    return _geometry(number, tail, head, points, barb, stroke, stroke_end, number_at, highlight)


def drawing_geometry(
    bg: BondGraph, causality: Causality | None = None, *, show_values: bool = False, flat: bool = False
) -> DrawingGeometry:
    """The geometry of the causal bond-graph drawing of ``bg``, with no plotting library.

    Parameters
    ----------
    bg : BondGraph
        The model.
    causality : Causality, optional
        The causality to draw; by default :func:`bondgraph.assign_causality`
        of ``bg``. When that raises a causal conflict (or the graph is not
        valid), the drawing has no strokes and ``conflict`` says why.
    show_values : bool
        Give each element its parameter (:func:`value_text`, in
        ``ElementGeometry.value``), with room for it to the right of the label.
    flat : bool
        For a model made of components: draw every element of the flattened
        graph, with its hierarchical name (``motor.La``). By default such a
        model is drawn at its top level: its own elements, and each
        component as one box (:attr:`ElementGeometry.model`) labelled
        ``"motor : dc_motor"`` with its ports marked and named on the edge
        (:attr:`ElementGeometry.ports`), the bonds reaching them at the
        ports. A model without components is drawn the same either way.

    Returns
    -------
    DrawingGeometry
        Bonds between elements on one row or one column are straight; the
        others are routed round a corner (an L, or a Z through the gap
        between two rows or columns), leaving and entering the labels beside
        the other bonds of the same side (:data:`SPREAD` apart). When no
        such route is free of the other labels and bonds, the bond is drawn
        straight, with its ends kept further from the labels.

    Raises
    ------
    ModelError
        If ``causality`` names, for some bond, an element at neither end.

    Examples
    --------
    A source on an inertia: the stroke of the inertia's bond is at the
    inertia (integral causality), the barb at the head end.

    >>> from bondgraph import BondGraph
    >>> from bondgraph.render.layout import drawing_geometry
    >>> bg = BondGraph().add("F", "Se").add("J", "1").add("L", "I", value=1.0)
    >>> _ = bg.connect("F", "J"); _ = bg.connect("J", "L")
    >>> g = drawing_geometry(bg)
    >>> g.bond(2).stroke_end, g.bond(2).barb[0] == g.bond(2).end
    ('L', True)
    >>> g.highlighted, g.conflict, g.legend
    ((), None, ())
    >>> drawing_geometry(bg, show_values=True).element("L").text
    'I:L = 1.0'
    """
    causality, conflict = causality_or_reason(bg, causality)
    marked: set[str] = set()
    if causality is not None:
        marked = set(causality.dependent) | set(causality.arbitrary)
    if flat or not bg.components:
        return _flat_geometry(bg, causality, conflict, marked, show_values)
    return _top_geometry(bg, causality, conflict, marked, show_values)


def _is_marked(element: Element, marked: set[str]) -> bool:
    return element.name in marked and (element.spec.is_storage or element.spec.is_resistor)


def _element_geometry(element: Element, at: Point, value: str, marked: set[str]) -> ElementGeometry:
    junction = _is_junction(element.kind)
    value = "" if junction else value
    return ElementGeometry(
        name=element.name,
        kind=element.kind,
        label=element.kind if junction else element.label(),
        sublabel=element.name if junction else "",
        position=at,
        box=label_box(element.kind, element.name, at, value=value),
        highlight=_is_marked(element, marked),
        value=value,
    )


def _flat_geometry(
    bg: BondGraph, causality: Causality | None, conflict: str | None, marked: set[str], show_values: bool
) -> DrawingGeometry:
    """Every element of ``bg`` (components flattened, with their hierarchical names)."""
    values = _values(bg, show_values)
    sketch = _Sketch.of(bg, values)
    positions = _place(sketch)
    elements = [_element_geometry(e, positions[e.name], values.get(e.name, ""), marked) for e in bg.elements]
    strokes = {b.number: None if causality is None else causality.stroke[b.number] for b in bg.bonds}
    bonds = _draw_bonds(sketch.bonds, elements, strokes, marked)
    return DrawingGeometry(
        name=bg.name,
        elements=tuple(elements),
        bonds=tuple(bonds),
        causality=causality,
        conflict=conflict,
        bounds=_bounds(elements, bonds),
    )


def _draw_bonds(
    bonds: Sequence[Bond],
    elements: Sequence[ElementGeometry],
    strokes: Mapping[int, str | None],
    marked: set[str],
    steps: Mapping[str, float] | None = None,
    loops: Mapping[int, bool | None] | None = None,
) -> list[BondGeometry]:
    """The geometry of ``bonds`` between the placed ``elements``, in bond order.

    ``strokes`` gives each bond's stroke end (a node name, or None);
    ``steps`` the spacing of the bonds along the top and bottom of a
    component's box; ``loops`` the stroke end (at the head: True) of each
    bond from a component's box to itself.
    """
    by_name = {e.name: e for e in elements}
    router = _Router(elements, steps or {})
    drawn: dict[int, BondGeometry] = {}
    corners = []
    pairs: dict[frozenset[str], int] = {}
    for bond in bonds:
        stroke_end = strokes[bond.number]
        tail, head = by_name[bond.tail], by_name[bond.head]
        lit = f"bond {bond.number}" in marked or any(
            e.highlight and not e.is_component for e in (tail, head)
        )
        if bond.tail == bond.head:
            drawn[bond.number] = _loop_geometry(bond.number, tail, (loops or {}).get(bond.number), lit, router)
            router.occupy(drawn[bond.number], tail, head)
        elif _aligned(tail.position, head.position):
            pair = frozenset((bond.tail, bond.head))
            twin = pairs.get(pair, 0)
            pairs[pair] = twin + 1
            drawn[bond.number] = _bond_geometry(bond.number, tail, head, stroke_end, lit, shift=0.3 * twin)
            router.occupy(drawn[bond.number], tail, head)
        else:
            corners.append((bond, stroke_end, lit))
    corners.sort(key=lambda c: _manhattan(by_name[c[0].tail].position, by_name[c[0].head].position))
    for bond, stroke_end, lit in corners:  # the shortest first: they have the fewest ways round
        tail, head = by_name[bond.tail], by_name[bond.head]
        points = router.route(tail, head, None if stroke_end is None else stroke_end == head.name)
        if points is None:
            geometry = _bond_geometry(bond.number, tail, head, stroke_end, lit, pull=0.2)
        else:
            geometry = _routed_geometry(bond.number, tail, head, points, stroke_end, lit, router)
        drawn[bond.number] = geometry
        router.occupy(geometry, tail, head)
    return [drawn[bond.number] for bond in bonds]


# -- components drawn as boxes ---------------------------------------------------------
PORT_SIZE = 0.75  # size of the port names inside a component's box, relative to labels
PORT_PAD = 0.06  # room between a component's box edge and the port names inside it
PORT_ROOM = 0.07  # extra room between a component's box and the ends of its bonds, for the port marks
PORT_MARK = 0.045  # half size of the mark of a port on the edge of a box
_LOOP = 0.5  # how far a bond from a component's box back to itself rises above the box


def _port_text_width(name: str) -> float:
    return CHAR_WIDTH * PORT_SIZE * len(name)


def component_title(component: Component) -> str:
    """The label of a component's box: ``"motor : dc_motor"`` (the use, then the component's model)."""
    return f"{component.name} : {component.model.name}"


def component_box(component: Component) -> Box:
    """The box of ``component`` centred at ``(0, 0)``: its title in the middle, room for port names round it.

    The port names (in text :data:`PORT_SIZE` as large as the labels) go inside
    the edges: on the left and right beside the title, at the top and the
    bottom above and below it.

    Examples
    --------
    >>> from bondgraph import BondGraph
    >>> from bondgraph.compose import Component
    >>> part = BondGraph("spring").add("J", "0").add("C", "C", value=1.0)
    >>> _ = part.connect("J", "C"); _ = part.expose("end", "J")
    >>> component_box(Component("s", part.snapshot(), {}))
    (-0.99, -0.495, 0.99, 0.495)
    """
    names = [p.name for p in component.ports] or [""]
    title = CHAR_WIDTH * len(component_title(component))
    side = max(_port_text_width(n) for n in names) + 2 * PORT_PAD
    half_width = max(title / 2 + side, 0.6)
    half_height = TEXT_HEIGHT / 2 + PORT_SIZE * TEXT_HEIGHT + 2 * PORT_PAD
    return _round_box((-half_width, -half_height, half_width, half_height))


def _port_step(component: Component) -> float:
    """How far apart bonds join the top or bottom of ``component``'s box: room for the port names."""
    widest = max((_port_text_width(p.name) for p in component.ports), default=0.0)
    return round(max(SPREAD, widest + 0.15), 9)


def _loop_geometry(
    number: int, element: ElementGeometry, stroke_at_head: bool | None, highlight: bool, router: _Router
) -> BondGeometry:
    """A bond from a component's box back to it (one port to another): a loop over its top."""
    x = element.position[0]
    top = element.box[3] + _gap(element)
    step = router.steps.get(element.name, SPREAD) / 2
    points = [(x - step, top), (x - step, top + _LOOP), (x + step, top + _LOOP), (x + step, top)]
    barb, stroke = _ends(points, stroke_at_head)
    stroke_end = None if stroke_at_head is None else element.name
    number_at = (x, top + _LOOP + 0.16)
    return _geometry(number, element, element, points, barb, stroke, stroke_end, number_at, highlight)


def _edge_point(box: Box, point: Point) -> tuple[str, Point]:
    """The side of ``box`` nearest ``point``, and ``point`` moved onto it."""
    x0, y0, x1, y1 = box
    x, y = min(max(point[0], x0), x1), min(max(point[1], y0), y1)
    sides = {"W": abs(point[0] - x0), "E": abs(point[0] - x1), "S": abs(point[1] - y0), "N": abs(point[1] - y1)}
    side = min(sides, key=lambda k: (sides[k], "NSEW".index(k)))
    at = {"W": (x0, y), "E": (x1, y), "S": (x, y0), "N": (x, y1)}[side]
    return side, _round_point(at)


def _port_geometry(
    element: ElementGeometry, port: Port, side: str, at: Point, bond: int | None
) -> PortGeometry:
    x0, y0, x1, y1 = element.box
    width, height = _port_text_width(port.name), PORT_SIZE * TEXT_HEIGHT
    x, y = at
    if side in "WE":
        left = x0 + PORT_PAD if side == "W" else x1 - PORT_PAD - width
        anchor = (x0 + PORT_PAD, y) if side == "W" else (x1 - PORT_PAD, y)
        align = "left" if side == "W" else "right"
    else:
        y = y1 - PORT_PAD - height / 2 if side == "N" else y0 + PORT_PAD + height / 2
        left, anchor, align = x - width / 2, (x, y), "center"
    box = (left, y - height / 2, left + width, y + height / 2)
    return PortGeometry(
        name=port.name,
        label=qualified(element.name, port.name),
        side=side,
        point=_round_point(at),
        text_position=_round_point(anchor),
        align=align,
        box=_round_box(box),
        domain=port.domain,
        power=port.power,
        bond=bond,
    )


def _free_spots(element: ElementGeometry, step: float) -> list[tuple[str, Point]]:
    """Places on the edge of a component's box for a port no bond joins: bottom, top, left, right."""
    x, y = element.position
    x0, y0, x1, y1 = element.box
    half = (x1 - x0) / 2 - step / 2
    offsets = [0.0] + [o for k in range(1, 8) if k * step <= half for o in (-k * step, k * step)]
    spots = [("S", (x + o, y0)) for o in offsets] + [("N", (x + o, y1)) for o in offsets]
    return [*spots, ("W", (x0, y)), ("E", (x1, y))]


def _ports_of(
    element: ElementGeometry, component: Component, bonds: Sequence[LevelBond], drawn: Mapping[int, BondGeometry]
) -> tuple[PortGeometry, ...]:
    """The ports of ``component`` on the edge of its box: where their bonds meet it, the others where free."""
    step = _port_step(component)
    placed: dict[str, PortGeometry] = {}
    for bond in bonds:
        geometry = drawn[bond.number]
        ends = ((bond.tail, bond.tail_port, geometry.start), (bond.head, bond.head_port, geometry.end))
        for end, port_name, point in ends:
            port = component.port(port_name) if end == element.name and port_name else None
            if port is None or port.name in placed:
                continue
            side, at = _edge_point(element.box, point)
            placed[port.name] = _port_geometry(element, port, side, at, bond.number)
    for port in component.ports:
        if port.name in placed:
            continue
        for side, at in _free_spots(element, step):
            near = [p for p in placed.values() if p.side == side]
            room = step if side in "NS" else TEXT_HEIGHT
            if all(math.hypot(at[0] - p.point[0], at[1] - p.point[1]) > 0.9 * room for p in near):
                placed[port.name] = _port_geometry(element, port, side, at, None)
                break
        else:  # every spot taken: the bottom middle
            placed[port.name] = _port_geometry(element, port, "S", (element.position[0], element.box[1]), None)
    return tuple(placed[p.name] for p in component.ports)


def _top_geometry(
    bg: BondGraph, causality: Causality | None, conflict: str | None, marked: set[str], show_values: bool
) -> DrawingGeometry:
    """The top level of ``bg``: its own elements, and each component as one box with its ports."""
    level = top_level(bg)
    values = _values(bg, show_values)
    nodes = [
        _Node(n.name, n.kind) if n.component is None else _Node(n.name, n.kind, component_box(n.component))
        for n in level.nodes
    ]
    sketch = _Sketch(bg.name, nodes, level.bonds, values)
    positions = _place(sketch)
    inside = [(e.name, e.kind) for e in bg.elements if e.name in level.owner and level.owner[e.name] != e.name]
    lit_inside = {name for name, _ in inside if _is_marked(bg.element(name), marked)}
    inner = bg.inner_bonds
    lit_bonds = {  # the components with a bond inside in arbitrary causality
        level.node_of(b.tail) for b in bg.bonds if b.number in inner and f"bond {b.number}" in marked
    }
    elements = []
    for node in level.nodes:
        at = positions[node.name]
        if node.component is None:
            elements.append(_element_geometry(bg.element(node.name), at, values.get(node.name, ""), marked))
            continue
        own = {name for name, _ in inside if level.owner[name] == node.name}
        elements.append(
            ElementGeometry(
                name=node.name,
                kind="",
                label=component_title(node.component),
                sublabel="",
                position=at,
                box=sketch.box(node.name, at),
                highlight=bool(own & lit_inside) or node.name in lit_bonds,
                model=node.component.model.name,
            )
        )
    strokes: dict[int, str | None] = {}
    loops: dict[int, bool | None] = {}
    for bond in level.bonds:
        end = None if causality is None else causality.stroke[bond.number]
        strokes[bond.number] = None if end is None else level.node_of(end)
        if bond.tail == bond.head:
            loops[bond.number] = None if end is None else end == bg.bonds[bond.number - 1].head
    steps = {n.name: _port_step(n.component) for n in level.nodes if n.component is not None}
    bonds = _draw_bonds(level.bonds, elements, strokes, marked, steps, loops)
    drawn = {b.number: b for b in bonds}
    for i, element in enumerate(elements):
        component = level.nodes[i].component
        if component is not None:
            ports = _ports_of(element, component, level.bonds, drawn)
            elements[i] = replace(element, ports=ports)
    return DrawingGeometry(
        name=bg.name,
        elements=tuple(elements),
        bonds=tuple(bonds),
        causality=causality,
        conflict=conflict,
        bounds=_bounds(elements, bonds),
        inside=tuple((name, kind) for name, kind in inside if name in lit_inside),
    )


def _bounds(elements: Sequence[ElementGeometry], bonds: Sequence[BondGeometry]) -> Box:
    if not elements:
        return (-1.0, -1.0, 1.0, 1.0)
    xs = [v for e in elements for v in (e.box[0], e.box[2])]
    ys = [v for e in elements for v in (e.box[1], e.box[3])]
    for b in bonds:
        x, y = b.number_position
        xs += [x - 0.15, x + 0.15]
        ys += [y - 0.12, y + 0.12]
        xs += [p[0] for p in b.points]
        ys += [p[1] for p in b.points]
    return (round(min(xs), 9), round(min(ys), 9), round(max(xs), 9), round(max(ys), 9))
