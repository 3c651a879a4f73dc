"""Drawings of models made of components: the top level (one box per component, its ports on the
edge), the flattened graph, Graphviz clusters, and the command line's ``draw --flat`` and
``components``."""

import html
import re
from itertools import combinations

import pytest

import bondgraph
from bondgraph import BondGraph
from bondgraph.cli import EXAMPLES, build_parser, main
from bondgraph.library import model_names
from bondgraph.render import draw, drawing_geometry, release, svg, to_dot
from bondgraph.render.hierarchy import clusters, top_level


# -- components built here, so that the tests need no library file -------------------------
def spring():
    part = BondGraph("spring", parameters={"k": 100.0, "c": 0.5}).add("J", "0").add("Jd", "1")
    part.add("C", "C", value="1/k").add("R", "R", value="c")
    for tail, head in [("J", "Jd"), ("Jd", "C"), ("Jd", "R")]:
        part.connect(tail, head)
    part.expose("a", "J", domain="translational", power="in")
    part.expose("b", "J", domain="translational", power="out")
    return part


def mass():
    part = BondGraph("mass", parameters={"m": 1.0}).add("Jv", "1").add("m", "I", value="m")
    part.connect("Jv", "m")
    part.expose("contact", "Jv", domain="translational", power="in")
    return part


def axle():
    """A component made of components: a hub mass on a tyre spring."""
    part = BondGraph("axle").add("Jw", "1").add_component("tyre", spring()).add_component("hub", mass())
    part.connect("Jw", "tyre.a")
    part.connect("tyre.b", "hub.contact")
    part.add("Rw", "R", value=0.1).connect("Jw", "Rw")
    part.expose("top", "Jw", domain="translational", power="in")
    return part


def quarter_car():
    """A force on a body mass, a suspension spring to the wheel (an axle), and a spare mass."""
    bg = BondGraph("quarter").add("F", "Se", input="F").add("J1", "1").add("m1", "I", value=250.0)
    bg.connect("F", "J1")
    bg.connect("J1", "m1")
    bg.add_component("susp", spring(), parameters={"k": 16000.0})
    bg.connect("J1", "susp.a")
    bg.add("J2", "1")
    bg.connect("susp.b", "J2")
    bg.add_component("wheel", axle())
    bg.connect("J2", "wheel.top")
    bg.add_component("spare", mass())
    bg.connect("J2", "spare.contact")
    return bg


def with_open_port():
    """A spring whose second end is left open."""
    bg = BondGraph("open").add("F", "Se", input="F").add("J", "1").add("m", "I", value=1.0)
    bg.connect("F", "J")
    bg.connect("J", "m")
    bg.add_component("k1", spring())
    bg.connect("J", "k1.a")
    return bg


def rl():
    bg = BondGraph("rl").add("E", "Se", input="E").add("J", "1").add("L", "I", value=1.0)
    bg.add("R", "R", value=2.0)
    for tail, head in [("E", "J"), ("J", "L"), ("J", "R")]:
        bg.connect(tail, head)
    return bg


def inside(inner, outer, slack=1e-9):
    return (inner[0] >= outer[0] - slack and inner[1] >= outer[1] - slack
            and inner[2] <= outer[2] + slack and inner[3] <= outer[3] + slack)


def overlap(a, b):
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def title_box(element):
    from bondgraph.render.layout import CHAR_WIDTH, TEXT_HEIGHT

    x, y = element.position
    half = CHAR_WIDTH * len(element.label) / 2
    return (x - half, y - TEXT_HEIGHT / 2, x + half, y + TEXT_HEIGHT / 2)


def on_edge(point, box):
    x, y = point
    x0, y0, x1, y1 = box
    near = lambda a, b: abs(a - b) < 1e-6  # noqa: E731
    return ((near(x, x0) or near(x, x1)) and y0 - 1e-6 <= y <= y1 + 1e-6) or (
        (near(y, y0) or near(y, y1)) and x0 - 1e-6 <= x <= x1 + 1e-6
    )


# -- the top level ------------------------------------------------------------------------
def test_the_top_level_has_one_box_per_component_and_no_element_of_one():
    bg = quarter_car()
    geometry = drawing_geometry(bg)
    names = [e.name for e in geometry.elements]
    assert sorted(names) == sorted(["F", "J1", "m1", "J2", "susp", "wheel", "spare"])
    assert not any("." in name for name in names)
    boxes = {e.name: e for e in geometry.elements if e.is_component}
    assert set(boxes) == {"susp", "wheel", "spare"}
    assert boxes["susp"].label == "susp : spring" and boxes["susp"].model == "spring"
    assert boxes["wheel"].label == "wheel : axle"  # the nested tyre and hub stay inside its box
    assert [p.name for p in boxes["susp"].ports] == ["a", "b"]
    assert [p.name for p in boxes["wheel"].ports] == ["top"]
    assert [p.name for p in boxes["spare"].ports] == ["contact"]
    assert [e.name for e in geometry.elements if not e.is_component and e.ports] == []


def test_the_top_level_keeps_the_bonds_between_top_elements_and_ports():
    bg = quarter_car()
    geometry = drawing_geometry(bg)
    shown = {b.number: (b.tail, b.head) for b in geometry.bonds}
    outside = {n for n in range(1, len(bg.bonds) + 1) if n not in bg.inner_bonds}
    assert set(shown) == outside
    assert shown[bg.port_bond("susp.a").number] == ("J1", "susp")
    assert shown[bg.port_bond("susp.b").number] == ("susp", "J2")
    assert shown[bg.port_bond("wheel.top").number] == ("J2", "wheel")
    causality = bondgraph.assign_causality(bg)
    for bond in geometry.bonds:  # the strokes of the flat graph, at the node that shows their element
        flat_end = causality.stroke[bond.number]
        assert bond.stroke is not None
        assert bond.stroke_end == top_level(bg).node_of(flat_end)


def test_each_port_is_on_its_box_edge_where_its_bond_ends_and_named_inside():
    geometry = drawing_geometry(quarter_car())
    for box in (e for e in geometry.elements if e.is_component):
        title = title_box(box)
        for port in box.ports:
            assert on_edge(port.point, box.box), (box.name, port)
            assert inside(port.box, box.box), (box.name, port)
            assert not overlap(port.box, title), (box.name, port)
            assert port.bond is not None
            bond = geometry.bond(port.bond)
            end = bond.start if bond.tail == box.name else bond.end
            assert abs(end[0] - port.point[0]) + abs(end[1] - port.point[1]) < 0.25, (port, end)
        for one, other in combinations(box.ports, 2):
            assert not overlap(one.box, other.box), (one, other)


@pytest.mark.filterwarnings("ignore::bondgraph.errors.OpenPortWarning")
def test_no_labels_or_boxes_overlap_at_the_top_level():
    for bg in (quarter_car(), with_open_port()):
        geometry = drawing_geometry(bg)
        for one, other in combinations(geometry.elements, 2):
            assert not overlap(one.box, other.box), (one.name, other.name)
        for element in geometry.elements:
            assert inside(element.box, geometry.bounds)


@pytest.mark.filterwarnings("ignore::bondgraph.errors.OpenPortWarning")
def test_an_open_port_is_marked_open_on_a_free_edge():
    geometry = drawing_geometry(with_open_port())
    box = geometry.element("k1")
    a, b = box.port("a"), box.port("b")
    assert a.bond is not None and b.bond is None
    assert on_edge(b.point, box.box) and not overlap(a.box, b.box)


def test_a_storage_in_derivative_causality_inside_a_box_lights_the_box_and_is_named():
    # two masses rigidly on one junction: the second is in derivative causality
    bg = BondGraph("rigid").add("F", "Se", input="F").add("J", "1").add("m0", "I", value=1.0)
    bg.connect("F", "J")
    bg.connect("J", "m0")
    bg.add_component("extra", mass())
    bg.connect("J", "extra.contact")
    geometry = drawing_geometry(bg)
    flat = drawing_geometry(bg, flat=True)
    assert flat.derivative in (("extra.m",), ("m0",))
    lit = flat.derivative[0]
    assert geometry.derivative == flat.derivative
    assert geometry.element("extra").highlight == (lit == "extra.m")
    assert [mark for mark, _ in geometry.legend] == ["derivative"]


# -- flat=True ----------------------------------------------------------------------------
def test_flat_draws_every_element_with_its_hierarchical_name():
    bg = quarter_car()
    geometry = drawing_geometry(bg, flat=True)
    assert [e.name for e in geometry.elements] == [e.name for e in bg.elements]
    assert {"susp.C", "wheel.tyre.C", "wheel.hub.m", "spare.m"} <= {e.name for e in geometry.elements}
    assert geometry.element("wheel.hub.m").label == "I:wheel.hub.m"
    assert not any(e.is_component for e in geometry.elements)
    assert len(geometry.bonds) == len(bg.bonds)


def test_a_model_without_components_draws_the_same_either_way():
    bg = rl()
    assert drawing_geometry(bg) == drawing_geometry(bg, flat=True)
    assert svg(bg) == svg(bg, flat=True)
    assert to_dot(bg) == to_dot(bg, flat=True)
    assert "subgraph" not in to_dot(bg)
    geometry = drawing_geometry(bg)
    assert {e.name: e.position for e in geometry.elements} == {
        "E": (-1.6, 0.0), "J": (0.0, 0.0), "L": (0.0, 1.2), "R": (0.0, -1.2)
    }
    assert all(not e.ports and not e.is_component for e in geometry.elements)


@pytest.mark.parametrize("name", [n for n in model_names() if n.startswith(("rlc", "dc_motor", "quarter"))])
def test_bundled_flat_models_draw_the_same_either_way(name):
    bg = bondgraph.load_model(name)
    if bg.components:
        pytest.skip("made of components")
    assert drawing_geometry(bg) == drawing_geometry(bg, flat=True)


# -- pictures ------------------------------------------------------------------------------
def svg_texts(text):
    found = re.findall(r"<text\b[^>]*>(.*?)</text>", text, flags=re.DOTALL)
    return [html.unescape(re.sub(r"<[^>]+>", "", t)).strip() for t in found]


def test_the_svg_writes_the_box_titles_and_port_names_as_text():
    bg = quarter_car()
    top = svg(bg)
    for text in ["susp : spring", "wheel : axle", "spare : mass", "contact", "top"]:
        assert text in top
    flat = svg(bg, flat=True)
    assert "susp : spring" not in flat and "I:wheel.hub.m" in flat
    assert svg(quarter_car()) == top  # the same graph, the same picture


@pytest.mark.slow
def test_draw_writes_the_top_level_and_the_flat_graph(tmp_path):
    bg = quarter_car()
    for flat in (False, True):
        path = tmp_path / f"q{flat}.png"
        release(draw(bg, path=path, flat=flat))
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# -- Graphviz -------------------------------------------------------------------------------
def test_dot_top_level_has_a_box_per_component_and_names_the_ports():
    text = to_dot(quarter_car())
    assert '"susp" [shape=box, label="susp : spring"];' in text
    assert '"wheel" [shape=box, label="wheel : axle"];' in text
    assert "subgraph" not in text and "wheel.hub" not in text
    assert re.search(r'"J1" -> "susp" \[[^]]*headlabel="a"', text)
    assert re.search(r'"susp" -> "J2" \[[^]]*taillabel="b"', text)


def test_dot_flat_has_one_cluster_per_component_nested_as_they_are():
    bg = quarter_car()
    text = to_dot(bg, flat=True)
    for cluster in ["cluster_susp", "cluster_wheel", "cluster_wheel.tyre", "cluster_wheel.hub", "cluster_spare"]:
        assert f'subgraph "{cluster}" {{' in text
    assert 'label="tyre : spring";' in text and 'label="wheel : axle";' in text
    lines = text.splitlines()
    start = lines.index('  subgraph "cluster_wheel" {')
    depth, end = 0, start
    for end in range(start, len(lines)):
        depth += lines[end].count("{") - lines[end].count("}")
        if depth == 0:
            break
    block = "\n".join(lines[start : end + 1])
    assert 'subgraph "cluster_wheel.tyre"' in block and '"wheel.hub.m"' in block and '"susp.C"' not in block
    assert text.count("->") == len(bg.bonds)
    assert text.count("{") == text.count("}")
    tree = clusters(bg)
    assert [c.path for c in tree] == ["susp", "wheel", "spare"]
    assert [c.path for c in tree[1].children] == ["wheel.tyre", "wheel.hub"]


# -- the command line ------------------------------------------------------------------------
def run(argv, capsys):
    code = main(argv)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


@pytest.fixture
def model_file(tmp_path):
    """A model file with two components, each in a file of its own."""
    (tmp_path / "spring.yaml").write_text(bondgraph.dumps(spring()), encoding="utf-8")
    (tmp_path / "mass.yaml").write_text(bondgraph.dumps(mass()), encoding="utf-8")
    text = """\
name: pair
convention_version: 1
elements:
  - {name: F, type: Se, input: F}
  - {name: J, type: "1"}
  - {name: m0, type: I, value: 2.0}
components:
  - {name: k1, model: spring.yaml, parameters: {k: 50.0}}
  - {name: load, model: mass.yaml}
bonds: [[F, J], [J, m0], [J, k1.a], [k1.b, load.contact]]
"""
    path = tmp_path / "pair.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def test_cli_draw_the_top_level_and_flat(model_file, tmp_path, capsys):
    top, flat = tmp_path / "top.svg", tmp_path / "flat.svg"
    assert run(["draw", str(model_file), "-o", str(top)], capsys)[0] == 0
    assert run(["draw", str(model_file), "-o", str(flat), "--flat"], capsys)[0] == 0
    top_texts, flat_texts = svg_texts(top.read_text()), svg_texts(flat.read_text())
    assert "k1 : spring" in top_texts and "load : mass" in top_texts and "contact" in top_texts
    assert not any(t.startswith("C:k1.") for t in top_texts)
    assert "C:k1.C" in flat_texts and "I:load.m" in flat_texts and "k1 : spring" not in flat_texts


def test_cli_draw_dot_top_level_and_flat_clusters(model_file, tmp_path, capsys):
    top, flat = tmp_path / "top.dot", tmp_path / "flat.dot"
    code, out, _ = run(["draw", str(model_file), "-o", str(top)], capsys)
    assert code == 0 and f"wrote {top}" in out
    assert run(["draw", "--flat", str(model_file), "-o", str(flat)], capsys)[0] == 0
    assert '"k1" [shape=box, label="k1 : spring"];' in top.read_text()
    text = flat.read_text()
    assert 'subgraph "cluster_k1" {' in text and 'subgraph "cluster_load" {' in text
    assert 'label="k1 : spring";' in text


def test_cli_draw_png_flat(model_file, tmp_path, capsys):
    png = tmp_path / "flat.png"
    assert run(["draw", str(model_file), "-o", str(png), "--flat"], capsys)[0] == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def a_part(name):
    description = "A spring and a damper in parallel.  Both ends are ports."
    return bondgraph.library.Part(name, description, spring().ports, {"k": 100.0, "c": 0.5})


def test_cli_components_lists_the_library(monkeypatch, capsys):
    monkeypatch.setattr(bondgraph.library, "names", lambda: ["spring"])
    monkeypatch.setattr(bondgraph.library, "info", a_part)
    code, out, err = run(["components"], capsys)
    assert code == 0 and err == ""
    lines = out.splitlines()
    assert lines[0].split() == ["spring", "A", "spring", "and", "a", "damper", "in", "parallel."]
    assert "  ports: a (translational, power in), b (translational, power out)" in lines
    assert "  parameters: k = 100, c = 0.5" in lines


def test_cli_components_shows_one_and_refuses_an_unknown_name(capsys):
    names = bondgraph.library.names()
    if not names:
        pytest.skip("no library components")
    code, out, _ = run(["components", names[0]], capsys)
    assert code == 0 and out.startswith(names[0]) and "  ports: " in out
    code, _, err = run(["components", "no_such_part"], capsys)
    assert code == 2 and err.startswith("bondgraph components: ") and len(err.strip().splitlines()) == 1


def test_cli_components_lists_every_library_part(capsys):
    names = bondgraph.library.names()
    code, out, _ = run(["components"], capsys)
    assert code == 0
    listed = [line.split()[0] for line in out.splitlines() if line and not line.startswith((" ", "use "))]
    assert listed == names


def test_the_components_example_parses():
    assert build_parser().parse_args(EXAMPLES["components"].split()[1:]).command == "components"
    assert build_parser().parse_args(["draw", "m.yaml", "-o", "x.png", "--flat"]).flat is True
