"""Drawings for reports: text kept as text, parameter values, the legend of the orange marks,
and bonds routed round corners so that the marks at a junction stay apart."""

from __future__ import annotations

import html
import math
import re
import sys
from itertools import combinations
from pathlib import Path

import pytest
from hypothesis import given
from strategies import build, fixed, graph_specs

import bondgraph
from bondgraph import BondGraph, ModelError
from bondgraph.elements import Element
from bondgraph.render import draw, drawing_geometry, svg, to_dot, value_text
from bondgraph.render.layout import BondGeometry, DrawingGeometry, layout

ROOT = Path(__file__).resolve().parent.parent
MODELS = ROOT / "models"
TEXT = re.compile(r"<text\b[^>]*>([^<]*)</text>")

Point = tuple[float, float]
Segment = tuple[Point, Point]


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    if "matplotlib.pyplot" in sys.modules:
        sys.modules["matplotlib.pyplot"].close("all")


def model(name: str) -> BondGraph:
    return bondgraph.load(MODELS / f"{name}.yaml")


def svg_texts(text: str) -> list[str]:
    return [html.unescape(t.strip()) for t in TEXT.findall(text)]


def crowded() -> BondGraph:
    """A 0-junction with six capacitors round it: four of the bonds cannot be straight."""
    bg = BondGraph("crowded").add("E", "Se").add("J", "0")
    bg.connect("E", "J")
    for k in range(6):
        bg.add(f"C{k}", "C", value=1.0)
        bg.connect("J", f"C{k}")
    return bg


def point_to_segment(p: Point, segment: Segment) -> float:
    (x0, y0), (x1, y1) = segment
    dx, dy = x1 - x0, y1 - y0
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0 else max(0.0, min(1.0, ((p[0] - x0) * dx + (p[1] - y0) * dy) / length2))
    return math.hypot(p[0] - x0 - t * dx, p[1] - y0 - t * dy)


def segment_distance(a: Segment, b: Segment) -> float:
    def orient(p: Point, q: Point, r: Point) -> float:
        return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])

    (p, q), (r, s) = a, b
    if orient(r, s, p) * orient(r, s, q) < 0 and orient(p, q, r) * orient(p, q, s) < 0:
        return 0.0
    return min(point_to_segment(p, b), point_to_segment(q, b), point_to_segment(r, a), point_to_segment(s, a))


def marks(bond: BondGeometry) -> list[Segment]:
    """The half-arrow and the causal stroke of a bond."""
    return [bond.barb] + ([bond.stroke] if bond.stroke is not None else [])


def inside(point: Point, box: tuple[float, float, float, float]) -> bool:
    return box[0] < point[0] < box[2] and box[1] < point[1] < box[3]


def segment_meets_box(segment: Segment, box: tuple[float, float, float, float], steps: int = 50) -> bool:
    (x0, y0), (x1, y1) = segment
    return any(inside((x0 + (x1 - x0) * k / steps, y0 + (y1 - y0) * k / steps), box) for k in range(steps + 1))


def check_routes(geometry: DrawingGeometry) -> None:
    """Every bond is axis-aligned or routed orthogonally, clear of the other labels, with its marks at its ends."""
    for bond in geometry.bonds:
        if bond.routed:
            for (x0, y0), (x1, y1) in bond.segments:
                assert abs(x0 - x1) < 1e-9 or abs(y0 - y1) < 1e-9, bond
            for segment in bond.segments:
                for element in geometry.elements:
                    if element.name not in (bond.tail, bond.head):
                        assert not segment_meets_box(segment, element.box), (bond.number, element.name)
        assert bond.points[0] == bond.start and bond.points[-1] == bond.end
        assert bond.barb[0] == bond.end
        if bond.stroke is not None:
            at_head = bond.stroke_end == bond.head
            centre = ((bond.stroke[0][0] + bond.stroke[1][0]) / 2, (bond.stroke[0][1] + bond.stroke[1][1]) / 2)
            assert math.dist(centre, bond.end if at_head else bond.start) < 1e-6
            (lx0, ly0), (lx1, ly1) = bond.segments[-1] if at_head else bond.segments[0]
            (sx0, sy0), (sx1, sy1) = bond.stroke
            assert abs((sx1 - sx0) * (lx1 - lx0) + (sy1 - sy0) * (ly1 - ly0)) < 1e-6 * math.dist(*bond.stroke)


def marks_apart_at_each_element(geometry: DrawingGeometry) -> dict[str, float]:
    """For each element, the closest approach of the marks of one of its bonds to another of its bonds."""
    closest: dict[str, float] = {}
    for element in geometry.elements:
        bonds = [b for b in geometry.bonds if element.name in (b.tail, b.head)]
        for one, other in combinations(bonds, 2):
            gap = min(
                segment_distance(m, s)
                for a, b in ((one, other), (other, one))
                for m in marks(a)
                for s in [*b.segments, *marks(b)]
            )
            closest[element.name] = min(closest.get(element.name, math.inf), gap)
    return closest


# -- text stays text ---------------------------------------------------------------------
def test_svg_keeps_labels_and_bond_numbers_as_text() -> None:
    bg = model("tilt_mechanism_paper")
    texts = svg_texts(svg(bg))
    for element in bg.elements:
        wanted = element.kind if element.spec.is_junction else element.label()
        assert wanted in texts, element.name
        if element.spec.is_junction:
            assert element.name in texts  # the junction's name beside its 0 or 1
    assert {str(b.number) for b in bg.bonds} <= set(texts)
    numbers_off = svg_texts(svg(bg, show_numbers=False))
    assert not {str(b.number) for b in bg.bonds if b.number > 1} & set(numbers_off)


@pytest.mark.slow
def test_drawing_files_in_every_format(tmp_path: Path) -> None:
    bg = model("rlc_series")
    draw(bg, path=tmp_path / "g.png")
    draw(bg, path=tmp_path / "g.svg", show_values=True)
    draw(bg, path=tmp_path / "g.pdf", title="series RLC")
    assert (tmp_path / "g.png").read_bytes().startswith(b"\x89PNG\r\n\x1a\n")
    assert (tmp_path / "g.pdf").read_bytes().startswith(b"%PDF")
    texts = svg_texts((tmp_path / "g.svg").read_text(encoding="utf-8"))
    assert {"Se:V", "R:R1", "= 2.0", "I:L1", "= 0.5"} <= set(texts)
    with pytest.raises(ModelError, match=r"\.png, \.svg or \.pdf.*'\.eps'"):
        draw(bg, path=tmp_path / "g.eps")
    assert not (tmp_path / "g.eps").exists()


# -- parameter values ----------------------------------------------------------------------
def test_value_texts() -> None:
    assert value_text(Element("R1", "R", value=2.0)) == "= 2.0"
    assert value_text(Element("I8", "I", value=1.6e-6)) == "= 1.6e-06"
    assert value_text(Element("Jp", "I", value="m*l**2")) == "= m*l**2"
    assert value_text(Element("T", "MTF", modulus="l*sin(theta)")) == "= l*sin(theta)"
    assert value_text(Element("V", "Se", input="u_V")) == "= u_V"
    assert value_text(Element("G", "Se", value="m*g")) == "= m*g"
    assert value_text(Element("K", "C", law="k*q + k3*q**3", params={"k": 4.0, "k3": 1.0})) == (
        "e(q) = k*q + k3*q**3; k = 4.0, k3 = 1.0"
    )
    assert value_text(Element("B", "R", conductance_law="g*e")) == "f(e) = g*e"
    assert value_text(Element("J", "1")) == "" and value_text(Element("D", "De")) == ""
    long = value_text(Element("X", "R", law="a*f + " * 20 + "f"))
    assert len(long) == 48 and long.endswith("...")


def test_values_are_written_beside_the_labels() -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    bg = model("rlc_series")
    plain = drawing_geometry(bg)
    assert all(e.value == "" for e in plain.elements)
    geometry = drawing_geometry(bg, show_values=True)
    assert geometry.element("R1").value == "= 2.0" and geometry.element("R1").text == "R:R1 = 2.0"
    assert geometry.element("V").text == "Se:V = u_V" and geometry.element("J").text == "1"
    # the value widens the room the layout keeps, to the right of the label
    wide, narrow = geometry.element("C1").box, plain.element("C1").box
    assert wide[2] > narrow[2] + 0.4 and wide[1:2] == narrow[1:2]
    figure = draw(bg, show_values=True, show_numbers=False)
    canvas = FigureCanvasAgg(figure)
    canvas.draw()
    renderer = canvas.get_renderer()
    ax = figure.axes[0]
    texts = {t.get_text(): t for t in ax.texts}
    for name, value in (("R:R1", "= 2.0"), ("I:L1", "= 0.5"), ("C:C1", "= 0.1"), ("Se:V", "= u_V")):
        label, written = texts[name].get_window_extent(renderer), texts[value].get_window_extent(renderer)
        assert label.x1 < written.x0 < label.x1 + 10  # just right of the label, on its line
        assert abs((label.y0 + label.y1) / 2 - (written.y0 + written.y1) / 2) < 2
    # the written values stay inside the room the layout kept for them
    inverse = ax.transData.inverted()
    for element in geometry.elements:
        if element.value:
            (x0, y0), (x1, y1) = inverse.transform(texts[element.value].get_window_extent(renderer).get_points())
            box = element.box
            assert box[0] <= x0 and x1 <= box[2] and box[1] - 0.02 <= y0 and y1 <= box[3] + 0.02, element.name
    assert "= 2.0" not in [t.get_text() for t in draw(bg).axes[0].texts]


def test_layout_with_values_keeps_labels_apart() -> None:
    for name in ("tilt_mechanism_paper", "quarter_car", "nonlinear_spring", "pendulum"):
        geometry = drawing_geometry(model(name), show_values=True)
        boxes = [e.box for e in geometry.elements]
        for a, b in combinations(boxes, 2):
            assert not (a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]), name
        assert layout(model(name), show_values=True) == {e.name: e.position for e in geometry.elements}


def test_dot_with_values() -> None:
    text = to_dot(model("rlc_series"), show_values=True)
    assert '"R1" [label="R:R1 = 2.0"];' in text and '"J" [label="1:J"];' in text
    assert '"R1" [label="R:R1"];' in to_dot(model("rlc_series"))


# -- the legend of the orange marks --------------------------------------------------------------
@pytest.mark.slow
def test_legend_only_when_a_storage_is_in_derivative_causality(tmp_path: Path) -> None:
    rigid = model("tilt_mechanism_rigid")
    geometry = drawing_geometry(rigid)
    assert geometry.derivative == ("I15",)
    assert [mark for mark, _ in geometry.legend] == ["derivative"]
    assert geometry.legend[0][1].endswith(": I15")
    figure = draw(rigid)
    legend = figure.axes[0].get_legend()
    assert legend is not None
    (entry,) = [t.get_text() for t in legend.get_texts()]
    assert "derivative causality" in entry and "I15" in entry
    assert legend.get_lines()[0].get_color() == "#ff8c00"
    assert any("derivative causality" in t for t in svg_texts(svg(rigid)))
    assert draw(rigid, legend=False).axes[0].get_legend() is None
    assert not any("derivative" in t for t in svg_texts(svg(rigid, legend=False)))
    for name in ("tilt_mechanism_paper", "rlc_series", "quarter_car"):
        bg = model(name)
        assert drawing_geometry(bg).legend == ()
        assert draw(bg).axes[0].get_legend() is None
        assert not any("causality" in t for t in svg_texts(svg(bg)))


def test_legend_names_an_arbitrary_resistor() -> None:
    bg = BondGraph("loop")
    for name, kind in (("C1", "C"), ("C2", "C"), ("R1", "R"), ("R2", "R")):
        bg.add(name, kind, value=1.0)
    bg.add("A", "0").add("B", "0").add("J", "1")
    for tail, head in (("A", "C1"), ("B", "C2"), ("A", "J"), ("J", "B"), ("J", "R1"), ("J", "R2")):
        bg.connect(tail, head)
    geometry = drawing_geometry(bg)
    assert geometry.derivative == ()
    assert [mark for mark, _ in geometry.legend] == ["resistor"]
    assert geometry.legend[0][1].endswith(": R1")


def test_legend_sits_below_the_drawing() -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    figure = draw(model("tilt_mechanism_rigid"), show_numbers=False)
    canvas = FigureCanvasAgg(figure)
    canvas.draw()
    renderer = canvas.get_renderer()
    ax = figure.axes[0]
    legend = ax.get_legend().get_window_extent(renderer)
    lowest = min(t.get_window_extent(renderer).y0 for t in ax.texts)
    assert legend.y1 <= lowest and legend.y0 >= 0
    assert legend.x0 >= 0 and legend.x1 <= figure.bbox.width


# -- bonds round corners ---------------------------------------------------------------------------
def test_gyrator_loop_of_the_tilt_mechanism_is_routed_round_the_corners() -> None:
    geometry = drawing_geometry(model("tilt_mechanism_paper"))
    routed = [b.number for b in geometry.bonds if b.routed]
    assert routed == [6, 7]  # r2 -> Je and Jm -> r2, the two bonds of the second gyrator
    check_routes(geometry)
    # the routed bonds meet Je and Jm beside the others, not at a corner of their labels
    for junction, number in (("Je", 6), ("Jm", 7)):
        bond = geometry.bond(number)
        routed_end = bond.end if bond.head == junction else bond.start
        ends = [
            b.end if b.head == junction else b.start
            for b in geometry.bonds
            if junction in (b.tail, b.head) and b.number != number
        ]
        assert len(ends) == 4
        assert min(math.dist(routed_end, p) for p in ends) > 0.25
    closest = marks_apart_at_each_element(geometry)
    assert closest["Je"] > 0.05 and closest["Jm"] > 0.05 and closest["r2"] > 0.05


def test_the_diagonal_drawing_would_have_merged_the_marks() -> None:
    # what the routing avoids: the straight diagonal r2 -> Je ends where bond 4's stroke is
    from bondgraph.render.layout import _bond_geometry

    geometry = drawing_geometry(model("tilt_mechanism_paper"))
    straight = _bond_geometry(6, geometry.element("r2"), geometry.element("Je"), "Je", False)
    bond4 = geometry.bond(4)
    assert min(segment_distance(m, s) for m in marks(straight) for s in [*bond4.segments, *marks(bond4)]) < 0.06
    assert min(segment_distance(m, s) for m in marks(geometry.bond(6)) for s in [*bond4.segments, *marks(bond4)]) > 0.1


def test_crowded_junction_keeps_its_marks_apart() -> None:
    geometry = drawing_geometry(crowded())
    assert sum(b.routed for b in geometry.bonds) >= 2
    check_routes(geometry)
    assert marks_apart_at_each_element(geometry)["J"] > 0.05


def test_routed_bond_numbers_stay_clear_of_the_lines() -> None:
    geometry = drawing_geometry(model("tilt_mechanism_paper"))
    for bond in geometry.bonds:
        x, y = bond.number_position
        room = (x - 0.08, y - 0.08, x + 0.08, y + 0.08)
        for other in geometry.bonds:
            for segment in other.segments:
                assert not segment_meets_box(segment, room), (bond.number, other.number)
    x0, y0, x1, y1 = geometry.bounds
    assert all(x0 <= x <= x1 and y0 <= y <= y1 for b in geometry.bonds for x, y in b.points)


@pytest.mark.slow
@fixed(40)
@given(graph_specs(max_junctions=5, max_loops=3))
def test_random_graphs_route_cleanly(spec) -> None:  # type: ignore[no-untyped-def]
    geometry = drawing_geometry(build(spec))
    check_routes(geometry)
    assert drawing_geometry(build(spec)) == geometry
