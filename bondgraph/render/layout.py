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
  causality (the ones that break an algebraic loop) are drawn in orange.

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
from dataclasses import dataclass

import networkx as nx

from ..derive.causality import Causality, causality_or_reason
from ..elements import KINDS, kind_of
from ..errors import ModelError
from ..model import BondGraph

__all__ = [
    "CHAR_WIDTH",
    "HIGHLIGHT",
    "SMALL",
    "TEXT_HEIGHT",
    "BondGeometry",
    "DrawingGeometry",
    "ElementGeometry",
    "drawing_geometry",
    "label_box",
    "layout",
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
_MARGIN = 0.08  # extra room around a label when looking for a free place
_MIN_LINE = 0.4  # shortest visible bond line between a 1-port and its junction


# -- layout ------------------------------------------------------------------
def _is_junction(kind: str) -> bool:
    spec = kind_of(kind)
    return spec is not None and spec.is_junction


def label_box(kind: str, name: str, at: Point = (0.0, 0.0)) -> Box:
    """The estimated box ``(x0, y0, x1, y1)`` of an element's label centred at ``at``.

    A 1-port or two-port shows ``kind:name``; a junction shows ``0`` or
    ``1`` with its name in small text at the lower right. Each character is
    taken as :data:`CHAR_WIDTH` wide and a line as :data:`TEXT_HEIGHT` high.

    Examples
    --------
    >>> label_box("I", "I8", (1.0, 2.0))
    (0.76, 1.85, 1.24, 2.15)
    """
    x, y = at
    half = TEXT_HEIGHT / 2
    if not _is_junction(kind):
        width = CHAR_WIDTH * len(f"{kind}:{name}")
        return _round_box((x - width / 2, y - half, x + width / 2, y + half))
    sub_left = x + CHAR_WIDTH / 2 + 0.02
    sub_width = CHAR_WIDTH * SMALL * len(name)
    sub_low = y - 0.1 - SMALL * half
    return _round_box((x - CHAR_WIDTH / 2, min(y - half, sub_low), sub_left + sub_width, y + half))


def _round_box(box: Box) -> Box:
    return (round(box[0], 9), round(box[1], 9), round(box[2], 9), round(box[3], 9))


def _overlap(a: Box, b: Box) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def _grow(box: Box, by: float) -> Box:
    return (box[0] - by, box[1] - by, box[2] + by, box[3] + by)


class _Placer:
    """Places the elements of one connected part of a graph, avoiding overlaps."""

    def __init__(self, bg: BondGraph, names: Sequence[str], column: float) -> None:
        self.bg = bg
        self.names = list(names)
        self.index = {e.name: i for i, e in enumerate(bg.elements)}
        self.kind = {e.name: e.kind for e in bg.elements}
        self.column = column
        self.whole = nx.Graph()
        self.whole.add_nodes_from(self.names)
        for bond in bg.bonds:
            if bond.tail in self.whole and bond.head in self.whole:
                self.whole.add_edge(bond.tail, bond.head)
        self.structure = [n for n in self.names if self._is_structure(n)]
        self.pos: dict[str, Point] = {}
        self.side: dict[str, int] = {}
        self.chain_ends: dict[str, tuple[bool, bool]] = {}  # name -> (first, last) of its row
        self.taken: list[Box] = []
        self.branches = 0

    def _is_structure(self, name: str) -> bool:
        kind = self.kind[name]
        return _is_junction(kind) or KINDS[kind].is_two_port or self.whole.degree(name) >= 2

    def _sorted(self, names: Iterable[str]) -> list[str]:
        return sorted(names, key=self.index.__getitem__)

    def _free(self, name: str, at: Point) -> bool:
        box = _grow(label_box(self.kind[name], name, at), _MARGIN)
        return not any(_overlap(box, other) for other in self.taken)

    def _claim(self, name: str, at: Point) -> None:
        self.pos[name] = (round(at[0], 9), round(at[1], 9))
        self.taken.append(label_box(self.kind[name], name, at))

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
        sources = [n for n in self.names if KINDS[self.kind[n]].is_driven]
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
        source = KINDS[self.kind[port]].is_driven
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
        cut = _exit(label_box(self.kind[node], node, (x0, y0)), (x0, y0), (ux, uy))
        cut += _exit(label_box(self.kind[port], port, at), at, (-ux, -uy))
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


def _parts(bg: BondGraph) -> list[list[str]]:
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


def _column(bg: BondGraph) -> float:
    widest = max((label_box(e.kind, e.name)[2] * 2 for e in bg.elements), default=0.0)
    return max(MIN_COLUMN, round(widest + 0.7, 6))


def layout(bg: BondGraph) -> dict[str, Point]:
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
    column = _column(bg)
    positions: dict[str, Point] = {}
    bottom = None
    for part in _parts(bg):
        placed = _Placer(bg, part, column).run()
        boxes = [label_box(bg.element(n).kind, n, p) for n, p in placed.items()]
        top = max(b[3] for b in boxes)
        shift = 0.0 if bottom is None else bottom - ROW - top
        for name, (x, y) in placed.items():
            positions[name] = (x, round(y + shift, 9))
        bottom = min(b[1] for b in boxes) + shift
    return {e.name: positions[e.name] for e in bg.elements}


# -- geometry ----------------------------------------------------------------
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
    """

    name: str
    kind: str
    label: str
    sublabel: str
    position: Point
    box: Box
    highlight: bool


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
        The drawn line, from the tail end to the head end; both stop short
        of the labels.
    barb : ((float, float), (float, float))
        The half-arrow: from the tip (``end``) back to the end of the barb,
        on the left of the line seen from tail to head.
    stroke : ((float, float), (float, float)) or None
        The causal stroke across the line at the stroke end, or None when
        causality could not be assigned.
    stroke_end : str or None
        The element at the stroke end (it receives the effort).
    number_position : (float, float)
        Where the bond number is written: near the middle, on the right.
    highlight : bool
        True when the bond belongs to a highlighted element or was itself
        given an arbitrary causality.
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
    """

    name: str
    elements: tuple[ElementGeometry, ...]
    bonds: tuple[BondGeometry, ...]
    causality: Causality | None
    conflict: str | None
    bounds: Box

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


def _exit(box: Box, centre: Point, direction: Point) -> float:
    """Distance from ``centre`` along unit ``direction`` to the edge of ``box``."""
    distances = []
    for axis in (0, 1):
        d = direction[axis]
        if abs(d) > 1e-12:
            edge = box[2 + axis] if d > 0 else box[axis]
            distances.append((edge - centre[axis]) / d)
    return max(0.0, min(distances)) if distances else 0.0


def _bond_geometry(
    bond_number: int,
    tail: ElementGeometry,
    head: ElementGeometry,
    stroke_end: str | None,
    highlight: bool,
) -> BondGeometry:
    (x0, y0), (x1, y1) = tail.position, head.position
    length = math.hypot(x1 - x0, y1 - y0) or 1.0
    ux, uy = (x1 - x0) / length, (y1 - y0) / length
    nx_, ny_ = -uy, ux  # the left of the line, seen from tail to head
    cut0 = _exit(tail.box, tail.position, (ux, uy)) + GAP
    cut1 = _exit(head.box, head.position, (-ux, -uy)) + GAP
    if cut0 + cut1 > 0.8 * length:  # labels too close: keep a visible piece of line
        scale = 0.8 * length / (cut0 + cut1)
        cut0, cut1 = cut0 * scale, cut1 * scale
    start = (x0 + cut0 * ux, y0 + cut0 * uy)
    end = (x1 - cut1 * ux, y1 - cut1 * uy)
    back, out = BARB * math.cos(math.radians(30)), BARB * math.sin(math.radians(30))
    barb = (end, (end[0] - back * ux + out * nx_, end[1] - back * uy + out * ny_))
    stroke = None
    if stroke_end is not None:
        cx, cy = end if stroke_end == head.name else start
        stroke = ((cx + STROKE * nx_, cy + STROKE * ny_), (cx - STROKE * nx_, cy - STROKE * ny_))
    middle = ((start[0] + end[0]) / 2, (start[1] + end[1]) / 2)
    offset = 0.16
    number_at = (middle[0] - offset * nx_, middle[1] - offset * ny_)
    return BondGeometry(
        number=bond_number,
        tail=tail.name,
        head=head.name,
        start=_round_point(start),
        end=_round_point(end),
        barb=(_round_point(barb[0]), _round_point(barb[1])),
        stroke=None if stroke is None else (_round_point(stroke[0]), _round_point(stroke[1])),
        stroke_end=stroke_end,
        number_position=_round_point(number_at),
        highlight=highlight,
    )


def _round_point(p: Point) -> Point:
    return (round(p[0], 9), round(p[1], 9))


def drawing_geometry(bg: BondGraph, causality: Causality | None = None) -> DrawingGeometry:
    """The geometry of the causal bond-graph drawing of ``bg``, with no plotting library.

    Parameters
    ----------
    bg : BondGraph
        The model.
    causality : Causality, optional
        The causality to draw; by default :func:`bondgraph.assign_causality`
        of ``bg``. When that raises a causal conflict (or the graph is not
        valid), the drawing has no strokes and ``conflict`` says why.

    Returns
    -------
    DrawingGeometry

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
    >>> g.highlighted, g.conflict
    ((), None)
    """
    causality, conflict = causality_or_reason(bg, causality)
    positions = layout(bg)
    marked: set[str] = set()
    if causality is not None:
        marked = set(causality.dependent) | set(causality.arbitrary)
    elements = []
    for element in bg.elements:
        at = positions[element.name]
        junction = _is_junction(element.kind)
        elements.append(
            ElementGeometry(
                name=element.name,
                kind=element.kind,
                label=element.kind if junction else element.label(),
                sublabel=element.name if junction else "",
                position=at,
                box=label_box(element.kind, element.name, at),
                highlight=element.name in marked and (element.spec.is_storage or element.spec.is_resistor),
            )
        )
    by_name = {e.name: e for e in elements}
    bonds = []
    for bond in bg.bonds:
        stroke_end = None if causality is None else causality.stroke[bond.number]
        lit = f"bond {bond.number}" in marked or any(
            by_name[n].highlight for n in (bond.tail, bond.head)
        )
        bonds.append(_bond_geometry(bond.number, by_name[bond.tail], by_name[bond.head], stroke_end, lit))
    return DrawingGeometry(
        name=bg.name,
        elements=tuple(elements),
        bonds=tuple(bonds),
        causality=causality,
        conflict=conflict,
        bounds=_bounds(elements, bonds),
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
    return (round(min(xs), 9), round(min(ys), 9), round(max(xs), 9), round(max(ys), 9))
