"""Drawings of causal bond graphs (bondgraph.render.layout, .plots) and their DOT text (.dot)."""

from __future__ import annotations

import html
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

os.environ.setdefault("MPLBACKEND", "Agg")

import bondgraph
from bondgraph import BondGraph, ModelError, assign_causality
from bondgraph.render import DrawingGeometry, draw, drawing_geometry, svg, to_dot
from bondgraph.render.dot import quote
from bondgraph.render.layout import layout

ROOT = Path(__file__).resolve().parent.parent
MODELS = ROOT / "models"
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


# -- helpers -------------------------------------------------------------------
def chain(size: int = 60) -> BondGraph:
    """Se -> 1[I, R] -> 0[C] -> 1[I, R] -> ... with exactly ``size`` elements."""
    bg = BondGraph("chain").add("E", "Se")
    previous, k = "E", 0
    while len(bg) < size:
        k += 1
        one = f"J{k}"
        bg.add(one, "1")
        bg.connect(previous, one)
        for name, kind in ((f"I{k}", "I"), (f"R{k}", "R")):
            if len(bg) < size:
                bg.add(name, kind, value=1.0)
                bg.connect(one, name)
        if len(bg) + 2 <= size:
            zero = f"Z{k}"
            bg.add(zero, "0").add(f"C{k}", "C", value=1.0)
            bg.connect(one, zero)
            bg.connect(zero, f"C{k}")
            previous = zero
        elif len(bg) < size:
            bg.add(f"C{k}", "C", value=1.0)
            bg.connect(one, f"C{k}")
    return bg


def estimated_box(bg: BondGraph, name: str, at: tuple[float, float]) -> tuple[float, float, float, float]:
    """The label ``kind:name`` as 0.12 per character by 0.3, centred at ``at`` (a generous estimate)."""
    element = bg.element(name)
    width = 0.12 * len(f"{element.kind}:{element.name}")
    return (at[0] - width / 2, at[1] - 0.15, at[0] + width / 2, at[1] + 0.15)


def overlapping(boxes: dict[str, tuple[float, float, float, float]]) -> list[tuple[str, str]]:
    names = list(boxes)
    found = []
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            p, q = boxes[a], boxes[b]
            if p[0] < q[2] and q[0] < p[2] and p[1] < q[3] and q[1] < p[3]:
                found.append((a, b))
    return found


def distance(p: tuple[float, float], q: tuple[float, float]) -> float:
    return math.hypot(p[0] - q[0], p[1] - q[1])


def midpoint(segment: tuple[tuple[float, float], tuple[float, float]]) -> tuple[float, float]:
    (x0, y0), (x1, y1) = segment
    return ((x0 + x1) / 2, (y0 + y1) / 2)


def three_element() -> BondGraph:
    """E (Se) -> J (1) <- L (I): worked by hand below."""
    bg = BondGraph("three").add("E", "Se").add("J", "1").add("L", "I", value=0.5)
    bg.connect("E", "J")  # bond 1
    bg.connect("L", "J")  # bond 2, pointing into the junction
    return bg


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    if "matplotlib.pyplot" in sys.modules:
        sys.modules["matplotlib.pyplot"].close("all")


# -- strokes and half-arrows on the models ------------------------------------------
MODEL_NAMES = ["tilt_mechanism_paper", "tilt_mechanism_rigid", "quarter_car"]


@pytest.mark.parametrize("model", MODEL_NAMES)
def test_strokes_sit_at_the_end_causality_gives(model: str) -> None:
    bg = bondgraph.load(MODELS / f"{model}.yaml")
    causality = assign_causality(bg)
    geometry = drawing_geometry(bg)
    assert [b.number for b in geometry.bonds] == [b.number for b in bg.bonds]
    for bond in geometry.bonds:
        assert bond.stroke_end == causality.stroke[bond.number], bond
        assert bond.stroke is not None
        owner = geometry.element(bond.stroke_end).position
        other = geometry.element(bond.head if bond.stroke_end == bond.tail else bond.tail).position
        centre = midpoint(bond.stroke)
        assert distance(centre, owner) < distance(centre, other), bond
        # the stroke crosses the line at its end: perpendicular to the end segment, centred on the end
        (sx0, sy0), (sx1, sy1) = bond.stroke
        at_head = bond.stroke_end == bond.head
        (lx0, ly0), (lx1, ly1) = bond.segments[-1] if at_head else bond.segments[0]
        assert abs((sx1 - sx0) * (lx1 - lx0) + (sy1 - sy0) * (ly1 - ly0)) < 1e-9
        assert distance(centre, bond.end if at_head else bond.start) < 1e-9


@pytest.mark.parametrize("model", MODEL_NAMES)
def test_half_arrow_is_at_the_head_on_the_left(model: str) -> None:
    bg = bondgraph.load(MODELS / f"{model}.yaml")
    geometry = drawing_geometry(bg)
    for bond in geometry.bonds:
        tip, back = bond.barb
        head = geometry.element(bond.head).position
        tail = geometry.element(bond.tail).position
        assert tip == bond.end
        assert distance(tip, head) < distance(tip, tail)
        assert distance(back, head) < distance(back, tail)
        # back along the last segment, at 30 degrees, to the left of tail -> head
        (x0, y0), (x1, y1) = bond.segments[-1]
        ux, uy = x1 - x0, y1 - y0
        vx, vy = back[0] - tip[0], back[1] - tip[1]
        cross = ux * vy - uy * vx
        dot = ux * vx + uy * vy
        assert cross > 0 and dot < 0
        assert math.degrees(math.atan2(cross, -dot)) == pytest.approx(30.0)


def test_strokes_of_the_models_worked_by_hand() -> None:
    # Se: stroke away from the source; Sf: at the source; I in integral
    # causality: at the I; I in derivative causality: away from it.
    paper = drawing_geometry(bondgraph.load(MODELS / "tilt_mechanism_paper.yaml"))
    assert paper.bond(1).stroke_end == "Je"  # E -> Je
    assert paper.bond(2).stroke_end == "I2"  # Je -> I2
    assert paper.bond(15).stroke_end == "I15"  # Jl -> I15
    rigid = drawing_geometry(bondgraph.load(MODELS / "tilt_mechanism_rigid.yaml"))
    assert rigid.bond(11).stroke_end == "Jl"  # Jl -> I15, I15 dependent
    car = drawing_geometry(bondgraph.load(MODELS / "quarter_car.yaml"))
    assert car.bond(1).stroke_end == "Vr"  # Vr -> Jt, flow source


def test_only_the_dependent_inertia_of_the_rigid_model_is_highlighted() -> None:
    rigid = drawing_geometry(bondgraph.load(MODELS / "tilt_mechanism_rigid.yaml"))
    assert rigid.highlighted == ("I15",)
    assert [b.number for b in rigid.bonds if b.highlight] == [11]
    for model in ("tilt_mechanism_paper", "quarter_car"):
        assert drawing_geometry(bondgraph.load(MODELS / f"{model}.yaml")).highlighted == ()


def test_a_resistor_in_an_algebraic_loop_is_highlighted() -> None:
    # Two R's in series between two C's on one 1-junction: one loop, the
    # first R (in element order) gets the arbitrary causality.
    bg = BondGraph("loop")
    for name, kind in (("C1", "C"), ("C2", "C"), ("R1", "R"), ("R2", "R")):
        bg.add(name, kind, value=1.0)
    bg.add("A", "0").add("B", "0").add("J", "1")
    for tail, head in (("A", "C1"), ("B", "C2"), ("A", "J"), ("J", "B"), ("J", "R1"), ("J", "R2")):
        bg.connect(tail, head)
    geometry = drawing_geometry(bg)
    assert geometry.highlighted == tuple(assign_causality(bg).arbitrary) == ("R1",)


def test_labels_junctions_and_two_ports() -> None:
    geometry = drawing_geometry(bondgraph.load(MODELS / "tilt_mechanism_paper.yaml"))
    assert geometry.element("I8").label == "I:I8"
    assert geometry.element("m1").label == "TF:m1"
    assert geometry.element("r2").label == "GY:r2"
    assert (geometry.element("Jb").label, geometry.element("Jb").sublabel) == ("0", "Jb")
    assert (geometry.element("Je").label, geometry.element("Je").sublabel) == ("1", "Je")


def test_bond_lines_stop_short_of_the_labels() -> None:
    geometry = drawing_geometry(bondgraph.load(MODELS / "quarter_car.yaml"))
    for bond in geometry.bonds:
        for point in (bond.start, bond.end):
            for element in (geometry.element(bond.tail), geometry.element(bond.head)):
                x0, y0, x1, y1 = element.box
                assert not (x0 < point[0] < x1 and y0 < point[1] < y1), (bond, element.name)


def test_conflict_is_drawn_without_strokes() -> None:
    bg = BondGraph("shorted").add("E1", "Se").add("E2", "Se").add("J", "0").add("R", "R", value=1.0)
    for tail in ("E1", "E2"):
        bg.connect(tail, "J")
    bg.connect("J", "R")
    geometry = drawing_geometry(bg)
    assert geometry.causality is None
    assert geometry.conflict is not None and "E1" in geometry.conflict and "E2" in geometry.conflict
    assert all(b.stroke is None and b.stroke_end is None for b in geometry.bonds)
    assert draw(bg).axes  # still draws, with a note
    assert "tee" not in to_dot(bg)
    assert to_dot(bg).splitlines()[1].startswith("  // no causal strokes: ")


def test_causality_of_another_model_is_refused() -> None:
    other = assign_causality(bondgraph.load(MODELS / "rlc_series.yaml"))
    bg = bondgraph.load(MODELS / "quarter_car.yaml")
    with pytest.raises(ModelError, match="bond 1"):
        drawing_geometry(bg, other)
    with pytest.raises(ModelError, match="bond 1"):
        to_dot(bg, other)


def test_given_causality_is_drawn() -> None:
    bg = BondGraph("gear").add("T", "Se").add("w", "1").add("J1", "I", value=1.0).add("J2", "I", value=3.0)
    for tail, head in (("T", "w"), ("w", "J1"), ("w", "J2")):
        bg.connect(tail, head)
    preferred = assign_causality(bg, prefer=["J2"])
    geometry = drawing_geometry(bg, preferred)
    assert geometry.highlighted == ("J1",)
    assert geometry.bond(2).stroke_end == "w" and geometry.bond(3).stroke_end == "J2"


# -- files ---------------------------------------------------------------------------
def test_draw_writes_png(tmp_path: Path) -> None:
    target = tmp_path / "x.png"
    figure = draw(bondgraph.load(MODELS / "quarter_car.yaml"), path=target, title="quarter car")
    data = target.read_bytes()
    assert data.startswith(PNG_SIGNATURE)
    assert len(data) > 5000
    assert figure.axes[0].get_title() == "quarter car"


def test_draw_writes_svg(tmp_path: Path) -> None:
    target = tmp_path / "x.svg"
    draw(bondgraph.load(MODELS / "tilt_mechanism_rigid.yaml"), path=target, show_numbers=False)
    text = target.read_text(encoding="utf-8")
    assert text.startswith("<?xml") or "<svg" in text
    assert "<svg" in text and text.rstrip().endswith("</svg>")


def test_draw_refuses_other_suffixes(tmp_path: Path) -> None:
    target = tmp_path / "x.jpg"
    with pytest.raises(ModelError, match=r"\.png, \.svg or \.pdf"):
        draw(bondgraph.load(MODELS / "rlc_series.yaml"), path=target)
    assert not target.exists()


def test_draw_into_given_axes() -> None:
    import matplotlib.pyplot as plt

    figure, (left, right) = plt.subplots(1, 2, figsize=(10, 3))
    assert draw(bondgraph.load(MODELS / "rlc_series.yaml"), ax=right) is figure
    texts = [t.get_text() for t in right.texts]
    assert "Se:V" in texts or any(t.startswith("Se:") for t in texts)
    assert not left.texts


def test_svg_text_is_deterministic() -> None:
    bg = bondgraph.load(MODELS / "tilt_mechanism_paper.yaml")
    text = svg(bg)
    assert text.startswith("<?xml") and "<svg" in text
    assert svg(bg) == text


# -- layout --------------------------------------------------------------------------
def test_chain_of_60_has_no_overlapping_labels() -> None:
    bg = chain(60)
    assert len(bg) == 60
    positions = layout(bg)
    assert list(positions) == [e.name for e in bg.elements]
    assert len(set(positions.values())) == 60
    boxes = {name: estimated_box(bg, name, at) for name, at in positions.items()}
    assert overlapping(boxes) == []
    geometry = drawing_geometry(bg)
    assert overlapping({e.name: e.box for e in geometry.elements}) == []


def test_chain_keeps_the_junctions_on_one_straight_row() -> None:
    bg = chain(60)
    positions = layout(bg)
    spine = [e.name for e in bg.elements if e.kind in ("0", "1")]
    assert {positions[n][1] for n in spine} == {positions[spine[0]][1]}
    xs = [positions[n][0] for n in spine]
    assert xs == sorted(xs) and len(set(xs)) == len(xs)
    assert positions["E"][1] == positions["J1"][1] and positions["E"][0] < positions["J1"][0]
    # the I and R of each 1-junction hang above and below it
    for k in range(1, 12):
        (x, y) = positions[f"J{k}"]
        assert positions[f"I{k}"][0] == x and positions[f"R{k}"][0] == x
        assert (positions[f"I{k}"][1] - y) * (positions[f"R{k}"][1] - y) < 0


def test_layout_is_deterministic() -> None:
    first = layout(chain(60))
    assert layout(chain(60)) == first
    model = bondgraph.load(MODELS / "tilt_mechanism_paper.yaml")
    assert layout(model) == layout(bondgraph.load(MODELS / "tilt_mechanism_paper.yaml"))
    assert drawing_geometry(model) == drawing_geometry(model)


@pytest.mark.slow
def test_rendered_labels_do_not_overlap() -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    bg = chain(60)
    figure = draw(bg, show_numbers=False)
    canvas = FigureCanvasAgg(figure)
    canvas.draw()
    renderer = canvas.get_renderer()
    ax = figure.axes[0]
    inverse = ax.transData.inverted()
    by_position: dict[tuple[float, float], list[tuple[float, float, float, float]]] = {}
    for text in ax.texts:
        (x0, y0), (x1, y1) = inverse.transform(text.get_window_extent(renderer).get_points())
        by_position.setdefault(text.get_position(), []).append((x0, y0, x1, y1))
    boxes = {f"text {i}": box for i, box in enumerate(b for group in by_position.values() for b in group)}
    assert len(boxes) == 60 + 23  # every label, and the names of the 23 junctions
    assert overlapping(boxes) == []
    # the drawn text stays inside the estimate the layout used
    geometry = drawing_geometry(bg)
    for element in geometry.elements:
        x0, y0, x1, y1 = element.box
        for text in ax.texts:
            if text.get_text() in (element.label, element.sublabel) and _near(text, element):
                (a0, b0), (a1, b1) = inverse.transform(text.get_window_extent(renderer).get_points())
                assert x0 - 0.02 <= a0 and a1 <= x1 + 0.02 and y0 - 0.02 <= b0 and b1 <= y1 + 0.02


def _near(text: object, element: object) -> bool:
    x, y = text.get_position()  # type: ignore[attr-defined]
    ex, ey = element.position  # type: ignore[attr-defined]
    return abs(x - ex) < 0.2 and abs(y - ey) < 0.2


def test_layout_of_separate_parts_and_crowded_junctions() -> None:
    bg = BondGraph("parts").add("E", "Se").add("J", "0")
    for k in range(6):
        bg.add(f"C{k}", "C", value=1.0)
    bg.connect("E", "J")
    for k in range(6):
        bg.connect("J", f"C{k}")
    bg.add("F", "Sf").add("R", "R", value=1.0)
    bg.connect("F", "R")  # a second part: a source straight on a resistor
    bg.add("lonely", "C", value=1.0)  # not bonded at all
    positions = layout(bg)
    assert len(set(positions.values())) == len(bg)
    assert overlapping({n: estimated_box(bg, n, p) for n, p in positions.items()}) == []
    # parts are stacked downwards, in element order
    assert positions["F"][1] < min(positions[f"C{k}"][1] for k in range(6))
    assert positions["lonely"][1] < positions["F"][1]


@st.composite
def trees(draw_: st.DrawFn) -> BondGraph:
    """Random junction trees with 1-ports, bonded from a source."""
    size = draw_(st.integers(1, 12))
    bg = BondGraph("tree").add("S", "Se").add("N0", draw_(st.sampled_from(["0", "1", "TF"])))
    bg.connect("S", "N0")
    nodes = ["N0"]
    degree = {"N0": 1}
    for k in range(1, size):
        open_nodes = [n for n in nodes if bg.element(n).kind not in ("TF", "GY") or degree[n] < 2]
        parent = draw_(st.sampled_from(open_nodes))
        kind = draw_(st.sampled_from(["0", "1", "0", "1", "GY"]))
        bg.add(f"N{k}", kind)
        bg.connect(parent, f"N{k}")
        degree[parent] += 1
        degree[f"N{k}"] = 1
        nodes.append(f"N{k}")
    ports = 0
    for node in nodes:
        want = draw_(st.integers(0, 4))
        if bg.element(node).kind in ("TF", "GY"):
            want = max(0, 2 - degree[node])
        elif degree[node] == 1:
            want = max(want, 1)
        for _ in range(want):
            name = f"P{ports}"
            ports += 1
            bg.add(name, draw_(st.sampled_from(["C", "I", "R", "MSe"])), value=None)
            bg.connect(node, name)
    return bg


@settings(max_examples=40, deadline=None)
@given(trees())
def test_layout_never_overlaps_labels(bg: BondGraph) -> None:
    positions = layout(bg)
    assert len(set(positions.values())) == len(bg)
    assert overlapping({n: estimated_box(bg, n, p) for n, p in positions.items()}) == []
    assert layout(bg) == positions


# -- DOT -------------------------------------------------------------------------------
EDGE = re.compile(r'^  "([^"]+)" -> "([^"]+)" \[(.*)\];$')
NODE = re.compile(r'^  "([^"]+)" \[label="([^"]*)"(.*)\];$')


def parse_dot(text: str) -> tuple[dict[str, str], list[tuple[str, str, dict[str, str]]]]:
    lines = text.splitlines()
    assert re.match(r'^digraph "[^"]*" \{$', lines[0]) and lines[-1] == "}"
    body = "\n".join(lines)
    assert body.count("{") == body.count("}") == 1
    nodes, edges = {}, []
    for line in lines[1:-1]:
        if (match := EDGE.match(line)) is not None:
            attributes = dict(re.findall(r'(\w+)=("[^"]*"|\w+)', match.group(3)))
            edges.append((match.group(1), match.group(2), {k: v.strip('"') for k, v in attributes.items()}))
        elif (match := NODE.match(line)) is not None:
            assert match.group(1) not in nodes
            nodes[match.group(1)] = match.group(2)
        else:
            assert (line.startswith("  ") and line.endswith(";")) or line.startswith("  //"), line
    return nodes, edges


def test_dot_of_three_elements_by_hand() -> None:
    # Bond 1, E -> J: an effort source sets the effort, so the stroke is
    # away from it, at J (the head). The 1-junction then needs exactly one
    # other bond to set its flow: bond 2, L -> J, with its stroke away from
    # J, at L (the tail); that is also the I's integral causality.
    nodes, edges = parse_dot(to_dot(three_element()))
    assert nodes == {"E": "Se:E", "J": "1:J", "L": "I:L"}
    assert edges == [
        ("E", "J", {"label": "1", "dir": "both", "arrowhead": "teelnormal", "arrowtail": "none"}),
        ("L", "J", {"label": "2", "dir": "both", "arrowhead": "lnormal", "arrowtail": "tee"}),
    ]


@pytest.mark.parametrize("model", MODEL_NAMES)
def test_dot_has_every_element_and_bond_once(model: str) -> None:
    bg = bondgraph.load(MODELS / f"{model}.yaml")
    text = to_dot(bg)
    assert "digraph" in text
    nodes, edges = parse_dot(text)
    assert nodes == {e.name: f"{e.kind}:{e.name}" for e in bg.elements}
    assert [(t, h, a["label"]) for t, h, a in edges] == [(b.tail, b.head, str(b.number)) for b in bg.bonds]
    assert sum("->" in line for line in text.splitlines()) == len(bg.bonds)
    causality = assign_causality(bg)
    for (_, head, attributes), bond in zip(edges, bg.bonds, strict=True):
        at_head = causality.stroke[bond.number] == head
        assert attributes["arrowhead"] == ("teelnormal" if at_head else "lnormal")
        assert attributes["arrowtail"] == ("none" if at_head else "tee")
    assert to_dot(bg) == text


def test_dot_highlights_the_dependent_inertia() -> None:
    text = to_dot(bondgraph.load(MODELS / "tilt_mechanism_rigid.yaml"))
    coloured = [line for line in text.splitlines() if "#ff8c00" in line]
    assert coloured == [
        '  "I15" [label="I:I15", fontcolor="#ff8c00"];',
        '  "Jl" -> "I15" [label="11", dir=both, arrowhead="lnormal", arrowtail="tee", color="#ff8c00"];',
    ]


def test_dot_quotes_names() -> None:
    assert quote('a "b" \\ c\nd') == '"a \\"b\\" \\\\ c\\nd"'
    bg = three_element()
    bg.name = 'my "model"\nv2'
    first = to_dot(bg).splitlines()[0]
    assert first == 'digraph "my \\"model\\"\\nv2" {'


# -- import cost ---------------------------------------------------------------------
@pytest.mark.slow
def test_import_does_not_load_matplotlib() -> None:
    code = "import bondgraph, bondgraph.render, sys; print('matplotlib' in sys.modules)"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    assert done.stdout.strip() == "False"


def test_geometry_is_plain_data() -> None:
    geometry = drawing_geometry(three_element())
    assert isinstance(geometry, DrawingGeometry)
    with pytest.raises(AttributeError):
        geometry.name = "other"  # type: ignore[misc]
    assert geometry.bond(2).stroke_end == "L" and geometry.bond(1).stroke_end == "J"
    with pytest.raises(ModelError, match="bond 9"):
        geometry.bond(9)


# -- plots ---------------------------------------------------------------------------
def fake_result() -> object:
    """A simulation result with one state or output of every kind of quantity."""
    import numpy as np

    from bondgraph.simulation import SimulationResult

    t = np.linspace(0.0, 2.0, 41)
    states = ("L1.p", "C1.q", "theta")
    outputs = ("L1.f", "C1.e", "e2", "f3")
    x = np.vstack([np.sin(t), 1 - np.cos(t), t])
    y = np.vstack([2 * np.sin(t), 10 * (1 - np.cos(t)), np.cos(t), -np.sin(t)])
    u = np.ones((1, t.size))
    return SimulationResult(t, states, ("u_V",), outputs, x, u, y, "RK45", "test", name="rlc")


def panels(figure: object) -> list[tuple[str, list[str]]]:
    """(y label, legend entries) of each panel, top to bottom."""
    rows = []
    for ax in figure.axes:  # type: ignore[attr-defined]
        legend = ax.get_legend()
        rows.append((ax.get_ylabel(), [t.get_text() for t in legend.get_texts()] if legend else []))
    return rows


def svg_texts(text: str) -> list[str]:
    return [html.unescape(t.strip()) for t in re.findall(r"<text\b[^>]*>([^<]*)</text>", text)]


def test_time_series_has_one_panel_per_quantity() -> None:
    from bondgraph.render.plots import _time_series_figure

    result = fake_result()
    figure = _time_series_figure(result)
    assert panels(figure) == [
        ("momentum p", ["L1.p"]),
        ("displacement q", ["C1.q"]),
        ("theta", ["theta"]),
        ("flow f", ["L1.f", "f3"]),
        ("effort e", ["C1.e", "e2"]),
    ]
    axes = figure.axes
    assert axes[0].get_title() == "rlc: response to u_V"
    assert [ax.get_xlabel() for ax in axes] == ["", "", "", "", "time t [s]"]
    assert all(ax.get_shared_x_axes().joined(axes[0], ax) for ax in axes)
    lines = {line.get_label(): line for ax in axes for line in ax.get_lines()}
    assert list(lines["f3"].get_ydata()) == list(result["f3"])  # type: ignore[index]


def test_time_series_units_titles_and_chosen_names() -> None:
    from bondgraph.render.plots import _time_series_figure

    result = fake_result()
    units = {"e": "V", "flow": "A", "C1.q": "C", "theta": "rad", "e2": "N m"}
    figure = _time_series_figure(result, units=units, title="series RLC")
    assert figure.axes[0].get_title() == "series RLC"
    assert panels(figure) == [
        ("momentum p", ["L1.p"]),
        ("displacement q [C]", ["C1.q"]),
        ("theta [rad]", ["theta"]),
        ("flow f [A]", ["L1.f", "f3"]),
        ("effort e [V]", ["C1.e"]),
        ("effort e [N m]", ["e2"]),  # an effort in other units gets a panel of its own
    ]
    chosen = _time_series_figure(result, ["C1.e", "e2", "C1.e"])
    assert panels(chosen) == [("effort e", ["C1.e", "e2"])]
    with pytest.raises(ModelError, match=r"'nope' is not a state, input or output.*C1\.e"):
        _time_series_figure(result, ["C1.e", "nope"])


@pytest.mark.slow
@pytest.mark.parametrize("suffix", [".png", ".svg", ".pdf"])
def test_every_plot_writes_every_format(tmp_path: Path, suffix: str) -> None:
    import numpy as np

    from bondgraph.render import plot_bode, plot_step, plot_time_series

    omega = np.logspace(-1, 2, 30)
    shape = {"omega": omega, "magnitude_db": -20 * np.log10(omega), "phase_deg": -90 + 0 * omega}
    response = type("Response", (), shape)
    t = np.linspace(0, 5, 50)
    written = [
        plot_time_series(fake_result(), tmp_path / f"ts{suffix}", ["C1.e", "L1.f"], units={"e": "V"}),
        plot_step(t, 1 - np.exp(-t), str(tmp_path / f"step{suffix}"), metrics={"settling_time": 3.9}),
        plot_bode(response, tmp_path / f"bode{suffix}", input="u_V", output="C1.e"),
    ]
    assert written == [tmp_path / f"ts{suffix}", tmp_path / f"step{suffix}", tmp_path / f"bode{suffix}"]
    for path in written:
        data = Path(path).read_bytes()
        if suffix == ".png":
            assert data.startswith(PNG_SIGNATURE)
        elif suffix == ".pdf":
            assert data.startswith(b"%PDF") and b"%%EOF" in data[-64:]
        else:
            texts = svg_texts(data.decode("utf-8"))
            assert "time t [s]" in texts or "frequency [rad/s]" in texts
    if suffix != ".png":  # the same picture gives the same file
        again = plot_step(t, 1 - np.exp(-t), tmp_path / f"again{suffix}", metrics={"settling_time": 3.9})
        assert again.read_bytes() == (tmp_path / f"step{suffix}").read_bytes()
    if suffix == ".svg":
        assert {"rlc: response to u_V", "effort e [V]", "flow f", "C1.e", "L1.f"} <= set(
            svg_texts((tmp_path / "ts.svg").read_text(encoding="utf-8"))
        )
        assert {"Bode plot: u_V -> C1.e", "magnitude [dB]", "phase [deg]"} <= set(
            svg_texts((tmp_path / "bode.svg").read_text(encoding="utf-8"))
        )
        assert "settling time 3.9 s" in svg_texts((tmp_path / "step.svg").read_text(encoding="utf-8"))


def test_plots_refuse_other_suffixes(tmp_path: Path) -> None:
    import numpy as np

    from bondgraph.render import plot_step, plot_time_series

    with pytest.raises(ModelError, match=r"expected a file name ending in \.png, \.svg or \.pdf, found '\.jpg'"):
        plot_time_series(fake_result(), tmp_path / "x.jpg")
    with pytest.raises(ModelError, match=r"found 'no suffix'"):
        plot_step(np.arange(3.0), np.arange(3.0), tmp_path / "x")
    assert list(tmp_path.iterdir()) == []


def test_step_marks_sit_at_the_metrics() -> None:
    import numpy as np

    from bondgraph.render.plots import _step_figure

    t = np.linspace(0, 4, 401)
    y = 1 - np.exp(-2 * t) * np.cos(5 * t)
    metrics = {"settling_time": 1.87, "peak_time": 0.62, "peak": 1.21, "overshoot": 21.0, "steady_state": 1.0}
    figure = _step_figure(t, y, title="rlc: step u_V -> C1.e", ylabel="C1.e [V]", metrics=metrics)
    ax = figure.axes[0]
    assert (ax.get_title(), ax.get_ylabel(), ax.get_xlabel()) == ("rlc: step u_V -> C1.e", "C1.e [V]", "time t [s]")
    lines = {line.get_label(): line for line in ax.get_lines()}
    settling = lines["settling time 1.87 s"]
    assert list(settling.get_xdata()) == [1.87, 1.87]
    peak = lines["peak 1.21 at 0.62 s, overshoot 21 %"]
    assert (list(peak.get_xdata()), list(peak.get_ydata())) == ([0.62], [1.21])
    assert peak.get_marker() == "o" and peak.get_linestyle() == "None"
    steady = lines["steady state 1"]
    assert list(steady.get_ydata()) == [1.0, 1.0] and steady.get_linestyle() == "--"
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert legend == ["response", "steady state 1", "settling time 1.87 s", "peak 1.21 at 0.62 s, overshoot 21 %"]


def test_step_marks_skip_what_does_not_exist() -> None:
    import numpy as np

    from bondgraph.render.plots import _step_figure

    t = np.linspace(0, 4, 41)
    y = 1 - np.exp(-t)
    bare = _step_figure(t, y).axes[0]
    assert bare.get_title() == "step response" and bare.get_legend() is None and len(bare.get_lines()) == 1
    metrics = {"settling_time": None, "peak_time": None, "peak": None, "overshoot": None, "steady_state": 1.0}
    ax = _step_figure(t, y, metrics=metrics).axes[0]
    assert [line.get_label() for line in ax.get_lines()] == ["response", "steady state 1"]
    # attributes (as in StepMetrics) work too; NaN means "does not exist"; a peak with no value is read off y
    metrics_object = type("M", (), {"settling_time": float("nan"), "peak_time": 2.0, "steady_state": None})()
    ax = _step_figure(t, y, metrics=metrics_object).axes[0]
    (line,) = [line for line in ax.get_lines() if line.get_label().startswith("peak")]
    assert line.get_xdata()[0] == 2.0 and line.get_ydata()[0] == pytest.approx(np.interp(2.0, t, y))
    assert not any(line.get_label().startswith(("settling", "steady")) for line in ax.get_lines())
    band = _step_figure(t, y, metrics={"steady_state": 2.0, "settling_band": 0.02}).axes[0]
    (patch,) = band.patches
    assert patch.get_label() == "±2 % band"
    assert patch.get_y() == pytest.approx(1.96) and patch.get_height() == pytest.approx(0.08)
    with pytest.raises(ModelError, match="step metric 'peak'"):
        _step_figure(t, y, metrics={"peak": "high"})


def test_bode_names_its_channel() -> None:
    import numpy as np

    from bondgraph.render.plots import _bode_figure

    omega = np.logspace(-1, 2, 20)
    response = type("Response", (), {"omega": omega, "magnitude_db": 0 * omega, "phase_deg": 0 * omega})
    magnitude, phase = _bode_figure(response, input="E", output="I15.f").axes
    assert magnitude.get_title() == "Bode plot: E -> I15.f"
    assert (magnitude.get_ylabel(), phase.get_ylabel(), phase.get_xlabel()) == (
        "magnitude [dB]", "phase [deg]", "frequency [rad/s]"
    )
    assert magnitude.get_xscale() == "log"
    assert _bode_figure(response).axes[0].get_title() == "Bode plot"
    assert _bode_figure(response, title="motor", input="E").axes[0].get_title() == "motor"
