"""Models built from components: files, Python, names, round trips, messages and refusals.

The expected matrices are written from the physics of each example (a mass
on a spring, two masses joined by a spring), never taken from the engine.
"""

from __future__ import annotations

import os
import pickle
import re
import warnings
from pathlib import Path

import numpy as np
import pytest

import bondgraph
from bondgraph import (
    BondGraph,
    ModelError,
    ModelFileError,
    assign_causality,
    derive_equations,
    dumps,
    load,
    loads,
    sparse_linearize,
)
from bondgraph.errors import CausalConflictError, OpenPortWarning

SPRING = """\
name: spring
description: A linear spring to ground, seen from one end.
parameters: {k: 100.0}
elements:
  - {name: J, type: "0", domain: translational}
  - {name: C, type: C, value: 1/k}
bonds: [[J, C]]
ports:
  - {name: end, at: J, domain: translational, power: in}
"""

CELL = """\
name: cell
description: A mass on a spring to ground; ports a and b at the mass's velocity.
parameters: {m: 2.0, k: 50.0}
components:
  - {name: sp, model: spring.yaml, parameters: {k: k}}
elements:
  - {name: J, type: "1", domain: translational}
  - {name: m, type: I, value: m}
bonds: [[J, m], [J, sp.end]]
ports:
  - {name: a, at: J, domain: translational}
  - {name: b, at: J, domain: translational}
"""

CHAIN = """\
name: chain
description: Two cells joined by a coupling spring kc.
parameters: {kc_k: 10.0}
components:
  - {name: c1, model: cell.yaml}
  - {name: c2, model: parts/../cell.yaml, parameters: {m: 3.0, k: 20.0}}
elements:
  - {name: Z, type: "0", domain: translational}
  - {name: kc, type: C, value: 1/kc_k}
bonds: [[c1.b, Z], [Z, kc], [Z, c2.a]]
ports:
  - {name: in, at: c1.a, domain: translational, power: in}
"""

TOP = """\
name: top
components:
  - {name: chain, model: chain.yaml, parameters: {kc_k: 12.0, c1.m: 4.0}}
elements:
  - {name: F, type: Se, input: F, domain: translational}
bonds: [[F, chain.in]]
outputs: [chain.c2.m.f, chain.in.f, chain.kc.e]
"""


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    for name, text in {"spring.yaml": SPRING, "cell.yaml": CELL, "chain.yaml": CHAIN, "top.yaml": TOP}.items():
        (tmp_path / name).write_text(text)
    (tmp_path / "parts").mkdir()
    return tmp_path


def _entries(eqs: bondgraph.StateEquations, expected: dict[str, dict[str, float]], matrix: str) -> None:
    """Compare ``matrix`` of ``eqs.linearize()`` entry by entry, rows and columns by name."""
    system = eqs.linearize()
    rows = {"A": eqs.states, "B": eqs.states, "C": eqs.outputs, "D": eqs.outputs}[matrix]
    columns = {"A": eqs.states, "B": eqs.inputs, "C": eqs.states, "D": eqs.inputs}[matrix]
    found = getattr(system, matrix)
    want = np.zeros(found.shape)
    for row, entries in expected.items():
        for column, value in entries.items():
            want[rows.index(row), columns.index(column)] = value
    np.testing.assert_allclose(found, want, rtol=1e-12, atol=1e-14)


# -- the three-level hierarchy --------------------------------------------------------
def test_a_three_level_hierarchy_gives_the_equations_of_its_physics(folder: Path) -> None:
    """dp1 = F - k1 x1 - kc xc, dx1 = p1/m1, dxc = p1/m1 - p2/m2, dp2 = kc xc - k2 x2, dx2 = p2/m2,
    with m1 = 4 and kc = 12 (the top's overrides), k1 = 50 (the cell's default, passed to its spring),
    m2 = 3 and k2 = 20 (the chain's overrides of c2)."""
    eqs = derive_equations(load(folder / "top.yaml"))
    p1, x1, xc, p2, x2 = "chain.c1.m.p", "chain.c1.sp.C.q", "chain.kc.q", "chain.c2.m.p", "chain.c2.sp.C.q"
    assert set(eqs.states) == {p1, x1, xc, p2, x2}
    m1, k1, kc, m2, k2 = 4.0, 50.0, 12.0, 3.0, 20.0
    _entries(eqs, {
        p1: {x1: -k1, xc: -kc},
        x1: {p1: 1 / m1},
        xc: {p1: 1 / m1, p2: -1 / m2},
        p2: {xc: kc, x2: -k2},
        x2: {p2: 1 / m2},
    }, "A")
    _entries(eqs, {p1: {"F": 1.0}}, "B")
    _entries(eqs, {"chain.c2.m.f": {p2: 1 / m2}, "chain.in.f": {p1: 1 / m1}, "chain.kc.e": {xc: kc}}, "C")


def test_a_three_level_hierarchy_dumps_to_its_structure_and_reloads_to_the_same_equations(folder: Path) -> None:
    bg = load(folder / "top.yaml")
    text = dumps(bg)
    assert "components:\n  - {name: chain, model: \"chain.yaml\", parameters: {kc_k: 12.0, c1.m: 4.0}}" in text
    assert "chain.c1" not in text.split("components:")[1].split("outputs:")[0].replace("c1.m", "")
    assert "  - [F, chain.in]" in text
    (folder / "again.yaml").write_text(text)
    again = load(folder / "again.yaml")
    assert again == bg and dumps(again) == text
    first, second = derive_equations(bg).linearize(), derive_equations(again).linearize()
    for name in "ABCD":
        np.testing.assert_array_equal(getattr(first, name), getattr(second, name))
    chain = dumps(load(folder / "chain.yaml"))
    assert "  - {name: c2, model: \"parts/../cell.yaml\", parameters: {m: 3.0, k: 20.0}}" in chain
    assert "ports:\n  - {name: in, at: c1.a, domain: translational, power: in}" in chain


def test_the_sparse_path_gives_the_same_matrices(folder: Path) -> None:
    bg = load(folder / "top.yaml")
    dense, sparse = derive_equations(bg).linearize(), sparse_linearize(bg, dense=True)
    assert dense.states == sparse.states
    for name in "ABCD":
        np.testing.assert_allclose(getattr(sparse, name), getattr(dense, name), rtol=1e-12)


def test_hierarchical_names_and_origins(folder: Path) -> None:
    bg = load(folder / "top.yaml")
    assert "chain.c2.sp.C" in bg and bg.element("chain.c2.sp.C").value == "1/chain.c2.sp.k"
    assert bg.parameters["chain.c2.sp.k"] == "chain.c2.k" and bg.parameters["chain.c2.k"] == 20.0
    assert bg.origins["chain.c2.sp.C"].endswith("spring.yaml line 6")
    assert bg.origins["F"].endswith("top.yaml line 5")
    assert [c.name for c in bg.components] == ["chain"] and bg.depth == 3
    assert bg.set_parameter("chain.c2.k", 25.0).parameters["chain.c2.k"] == 25.0


# -- Python ---------------------------------------------------------------------------
def _spring(k: float = 100.0) -> BondGraph:
    spring = BondGraph("spring", parameters={"k": k}).add("J", "0").add("C", "C", value="1/k")
    spring.connect("J", "C")
    return spring.expose("end", "J", domain="translational", power="in")


def _oscillator(spring: BondGraph, **overrides: float) -> BondGraph:
    bg = BondGraph("oscillator").add("F", "Se", input="F").add("J", "1").add("m", "I", value=2.0)
    bg.connect("F", "J")
    bg.connect("J", "m")
    bg.add_component("k1", spring, parameters=overrides, source="spring.yaml")
    bg.connect("J", "k1.end")
    return bg


def test_a_component_built_in_python_gives_the_mass_spring_equations() -> None:
    """m dv/dt = F - k x, dx/dt = v: A = [[0, -k], [1/m, 0]] in (p, q) with k = 50, m = 2."""
    eqs = derive_equations(_oscillator(_spring(), k=50.0), outputs=["k1.end.e", "k1.C.e"])
    _entries(eqs, {"m.p": {"k1.C.q": -50.0}, "k1.C.q": {"m.p": 0.5}}, "A")
    _entries(eqs, {"k1.end.e": {"k1.C.q": 50.0}, "k1.C.e": {"k1.C.q": 50.0}}, "C")


def test_python_models_dump_with_their_components(tmp_path: Path) -> None:
    (tmp_path / "spring.yaml").write_text(dumps(_spring()))
    bg = _oscillator(_spring(), k=50.0)
    text = dumps(bg)
    assert "  - {name: k1, model: \"spring.yaml\", parameters: {k: 50.0}}" in text
    (tmp_path / "osc.yaml").write_text(text)
    again = load(tmp_path / "osc.yaml")
    assert dumps(again) == text
    # a file lists components first: the same elements and bonds, in that order
    assert set(again.elements) == set(bg.elements) and len(again.bonds) == len(bg.bonds)
    first, second = derive_equations(bg).linearize(), derive_equations(again).linearize()
    order = [second.states.index(name) for name in first.states]
    np.testing.assert_array_equal(second.A[np.ix_(order, order)], first.A)
    np.testing.assert_array_equal(second.B[order], first.B)
    built_in_file_order = BondGraph("oscillator").add_component("k1", _spring(), parameters={"k": 50.0},
                                                                  source="spring.yaml")
    built_in_file_order.add("F", "Se", input="F").add("J", "1").add("m", "I", value=2.0)
    for tail, head in [("F", "J"), ("J", "m"), ("J", "k1.end")]:
        built_in_file_order.connect(tail, head)
    assert again == built_in_file_order


def test_a_component_without_a_file_is_not_dumped_silently() -> None:
    bg = BondGraph("osc").add("J", "1").add("m", "I", value=1.0)
    bg.connect("J", "m")
    bg.add_component("k1", _spring()).connect("J", "k1.end")
    with pytest.raises(ModelError, match="built in Python and has no file"):
        dumps(bg)


def test_an_element_of_a_component_changed_by_hand_is_not_dumped_as_the_component() -> None:
    bg = _oscillator(_spring())
    changed = bg.with_element("k1.C", value=0.5)
    with pytest.raises(ModelError, match=r"'k1\.C' is not as component 'k1'.*set_parameter"):
        dumps(changed)
    assert "parameters: {k: 7.0}" in dumps(bg.copy().set_parameter("k1.k", 7.0))


def test_snapshots_copies_and_pickles_keep_the_hierarchy() -> None:
    bg = _oscillator(_spring(), k=50.0)
    for other in (bg.snapshot(), bg.copy(), pickle.loads(pickle.dumps(bg))):
        assert other == bg
        assert [c.name for c in other.components] == ["k1"] and other.port_ends == bg.port_ends
    assert _oscillator(_spring(), k=51.0) != bg


@pytest.mark.parametrize(
    ("build", "message"),
    [
        (lambda bg: bg.connect("J", "k1.C"), r"'k1\.C' is not a port of component 'k1'.*expected one of end"),
        (lambda bg: bg.connect("J", "k1.nothing"), r"not a port of component 'k1'"),
        (lambda bg: bg.add("Jx", "1").connect("k1.end", "Jx"),
         r"port 'k1\.end' is already joined by bond 4"),
        (lambda bg: bg.add_component("k2", _spring(), parameters={"kk": 1.0}),
         r"parameters 'kk' are not parameters of the component; expected some of k"),
        (lambda bg: bg.add_component("m", _spring()), r"component 'm' \(spring\): the name is already used"),
        (lambda bg: bg.add_component("k2", BondGraph("flat").add("J", "1")), r"expected a bond graph with ports"),
        (lambda bg: bg.add("k1", "R", value=1.0), r"the name is already used by a component"),
        (lambda bg: bg.set_parameter("k1", 1.0), r"the name is already used by a component"),
        (lambda bg: bg.add_component("k2", "spring.yaml"), r"expected a BondGraph with ports, found str"),
    ],
)
def test_python_refusals_name_what_was_expected(build, message: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ModelError, match=message):
        build(_oscillator(_spring()))


def test_ports_of_different_domains_or_the_wrong_direction_are_refused() -> None:
    shaft = BondGraph("shaft").add("J", "1").add("Jr", "I", value=1.0)
    shaft.connect("J", "Jr")
    shaft.expose("w", "J", domain="rotational", power="in")
    bg = BondGraph("m").add_component("a", _spring()).add_component("b", shaft)
    with pytest.raises(ModelError, match=r"joins 'b\.w' \(rotational\) to 'a\.end' \(translational\)"):
        bg.connect("b.w", "a.end")
    bg.add("V", "Se", domain="electrical")
    with pytest.raises(ModelError, match=r"joins 'V' \(electrical\) to 'b\.w' \(rotational\)"):
        bg.connect("V", "b.w")
    bg.add("T", "Se")
    with pytest.raises(ModelError, match=r"port 'b\.w' takes power in .* write the bond the other way round"):
        bg.connect("b.w", "T")
    bg.connect("T", "b.w")


def test_expose_checks_where_the_port_is() -> None:
    bg = BondGraph("m").add("J", "1")
    with pytest.raises(ModelError, match=r"port 'p': at: expected an element of model 'm'"):
        bg.expose("p", "K")
    with pytest.raises(ModelError, match=r"unknown domain 'acoustic'"):
        bg.expose("p", "J", domain="acoustic")
    with pytest.raises(ModelError, match=r"power: expected 'in'"):
        bg.expose("p", "J", power="both")
    with pytest.raises(ModelError, match=r"already used by an element"):
        bg.expose("J", "J")


def test_components_nest_only_so_deep() -> None:
    from bondgraph.compose import MAX_COMPONENT_DEPTH

    inner = _spring()
    for level in range(MAX_COMPONENT_DEPTH - 1):
        inner = BondGraph(f"level{level}").add_component("c", inner).expose("end", "c.end")
    assert inner.depth == MAX_COMPONENT_DEPTH - 1
    BondGraph("fits").add_component("c", inner)
    deeper = BondGraph("deeper").add_component("c", inner).expose("end", "c.end")
    with pytest.raises(ModelError, match=f"nest deeper than {MAX_COMPONENT_DEPTH} levels"):
        BondGraph("top").add_component("c", deeper)


def test_the_flattened_size_is_bounded(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(bondgraph.compose, "MAX_FLAT_ELEMENTS", 5)
    bg = BondGraph("m").add_component("a", _spring()).add_component("b", _spring())
    with pytest.raises(ModelError, match="would have 6 elements once flattened; expected at most 5"):
        bg.add_component("c", _spring())
    assert len(bg) == 4  # nothing half-built


# -- model files: refusals, all reported together ---------------------------------------
def _problems(path: Path) -> list[str]:
    with pytest.raises(ModelFileError) as caught:
        load(path)
    return list(caught.value.problems)


def test_a_cycle_of_components_is_refused_with_the_chain(folder: Path) -> None:
    (folder / "a.yaml").write_text("components: [{name: b, model: b.yaml}]\nelements: []\nbonds: []\n")
    (folder / "b.yaml").write_text("components: [{name: a, model: a.yaml}]\nelements: []\nbonds: []\n")
    (folder / "self.yaml").write_text("components: [{name: me, model: self.yaml}]\nelements: []\nbonds: []\n")
    assert any("the component uses itself: a.yaml -> b.yaml -> a.yaml" in p for p in _problems(folder / "a.yaml"))
    assert any("the component uses itself: self.yaml -> self.yaml" in p for p in _problems(folder / "self.yaml"))


def test_paths_out_of_the_models_folder_are_refused_unless_allowed(folder: Path, tmp_path_factory) -> None:  # type: ignore[no-untyped-def]
    outside = tmp_path_factory.mktemp("elsewhere")
    (outside / "spring.yaml").write_text(SPRING)
    (folder / "parts" / "link.yaml").symlink_to(outside / "spring.yaml")
    uses = {
        "absolute": str(outside / "spring.yaml"),
        "dotdot": f"../{outside.name}/spring.yaml",
        "symlink": "parts/link.yaml",
    }
    for key, reference in uses.items():
        (folder / f"{key}.yaml").write_text(
            f"components: [{{name: sp, model: {reference!r}}}]\nelements: [{{name: J, type: '1'}}, "
            "{name: m, type: I, value: 1.0}]\nbonds: [[J, m], [J, sp.end]]\n"
        )
        (problem,) = _problems(folder / f"{key}.yaml")
        assert f"{key}.yaml line 1: component 'sp': model" in problem
        why = "absolute path is refused" if key == "absolute" else "outside the model's folder"
        assert why in problem
        assert len(load(folder / f"{key}.yaml", allow_outside=True)) == 4
    with pytest.raises(ModelFileError, match="this text has none"):
        loads("components: [{name: s, model: spring.yaml}]\nelements: []\nbonds: []\n")


def test_every_problem_of_a_composed_model_is_reported_with_its_file_and_line(folder: Path) -> None:
    (folder / "broken.yaml").write_text(SPRING.replace("value: 1/k", "value: 1/k +"))
    (folder / "bad.yaml").write_text(
        "components:\n"
        "  - {name: s1, model: spring.yaml, parameters: {kk: 2.0}}\n"
        "  - {name: s2, model: broken.yaml}\n"
        "  - {name: s3, model: nothing.yaml}\n"
        "  - {name: s4, model: no_such_part}\n"
        "  - {name: s5, model: spring.yaml}\n"
        "elements:\n"
        "  - {name: J, type: '1'}\n"
        "  - {name: m, type: I, value: 1.0}\n"
        "bonds: [[J, m], [J, s5.start]]\n"
    )
    problems = _problems(folder / "bad.yaml")
    expected = [
        "bad.yaml line 2: component 's1' (spring): parameters 'kk' are not parameters of the component",
        "bad.yaml line 3: component 's2' (broken.yaml): ",
        "broken.yaml line 6: element 'C' value:",
        "bad.yaml line 4: component 's3' (nothing.yaml): ",
        "bad.yaml line 5: component 's4': model 'no_such_part': expected a library component",
        "bad.yaml line 10: bond 'J' -> 's5.start': 's5.start' is not a port of component 's5' (spring)",
        "expected one of end",
    ]
    text = "\n".join(problems)
    for piece in expected:
        assert piece in text, f"{piece!r} missing from:\n{text}"
    assert "cannot read the file" in text  # nothing.yaml does not exist


def test_a_component_that_is_never_joined_is_an_error(folder: Path) -> None:
    (folder / "lonely.yaml").write_text(
        "components: [{name: sp, model: spring.yaml}]\nelements: [{name: J, type: '1'}, "
        "{name: m, type: I, value: 1.0}]\nbonds: [[J, m]]\n"
    )
    problems = _problems(folder / "lonely.yaml")
    assert any("lonely.yaml line 1: component 'sp' (spring)" in p and "none of its ports end is joined" in p
               for p in problems)
    assert any("element 'sp.J' (0): a junction needs at least 2 bonds, found 1 (defined at" in p for p in problems)


def test_open_ports_are_reported_as_a_warning(folder: Path) -> None:
    bg = load(folder / "cell.yaml")
    mass = BondGraph("two").add("F", "Se").add_component("c", bg)
    mass.connect("F", "c.a")
    with pytest.warns(OpenPortWarning, match=r"ports c\.b of its components are joined to no bond") as record:
        assign_causality(mass)
    assert record[0].message.ports == ("c.b",)  # type: ignore[union-attr]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assign_causality(load(folder / "top.yaml"))


# -- messages in the hierarchy's terms ---------------------------------------------------
def test_a_conflict_inside_components_names_them_with_file_and_line(folder: Path) -> None:
    (folder / "flow.yaml").write_text(
        "name: flow\nelements:\n  - {name: J, type: '1'}\n  - {name: S, type: Sf, input: u}\n"
        "bonds: [[S, J]]\nports: [{name: out, at: J, power: out}]\n"
    )
    (folder / "clash.yaml").write_text(
        "components:\n  - {name: src, model: flow.yaml}\n  - {name: c, model: cell.yaml}\n"
        "elements:\n  - {name: V, type: Sf, input: v}\n"
        "bonds: [[src.out, c.a], [V, c.b]]\n"
    )
    with pytest.raises(CausalConflictError) as caught:
        derive_equations(load(folder / "clash.yaml"))
    message = caught.value.message
    assert "src.S" in message and "causal path" in message
    assert "src.S: flow.yaml line 4, component src at clash.yaml line 2" in message
    assert "src.J: flow.yaml line 3, component src at clash.yaml line 2" in message


def test_a_dependent_storage_inside_a_component_is_reported_with_its_file_and_line(folder: Path) -> None:
    (folder / "pair.yaml").write_text(
        "components:\n  - {name: c, model: cell.yaml}\n"
        "elements:\n  - {name: F, type: Se}\n  - {name: J, type: '1'}\n  - {name: m0, type: I, value: 1.0}\n"
        "bonds: [[F, J], [J, m0], [J, c.a]]\n"
    )
    with pytest.warns(OpenPortWarning):
        bg = load(folder / "pair.yaml")
        causality = assign_causality(bg, prefer=["m0"])
        eqs = derive_equations(bg, prefer=["m0"])
    assert causality.dependent == ("c.m",)
    assert "dependent storage c.m (derivative causality, set by" in causality.summary()
    assert "[c.m: cell.yaml line 8, component c at pair.yaml line 2]" in causality.summary()
    assert "dependent storage c.m: c.m.p = " in eqs.report()
    assert "[c.m: cell.yaml line 8, component c at pair.yaml line 2]" in eqs.report()


def test_loading_reads_each_component_file_once(folder: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from bondgraph.io import schema

    read: list[str] = []
    original = schema.read_text
    monkeypatch.setattr(schema, "read_text", lambda path: read.append(os.path.basename(path)) or original(path))
    load(folder / "top.yaml")
    assert sorted(read) == ["cell.yaml", "chain.yaml", "spring.yaml", "top.yaml"]


def test_a_model_that_multiplies_out_is_refused_once_it_passes_the_size_limit(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Ten uses of ten uses of ... a spring: refused once past the size limit, each file read once."""
    from bondgraph.io import schema

    monkeypatch.setattr(bondgraph.compose, "MAX_FLAT_ELEMENTS", 5000)
    (tmp_path / "l0.yaml").write_text(SPRING.replace(", power: in", ""))
    for level in range(1, 6):
        uses = "".join(f"  - {{name: c{j}, model: l{level - 1}.yaml}}\n" for j in range(10))
        bonds = "".join(f"  - [J, c{j}.end]\n" for j in range(10))
        (tmp_path / f"l{level}.yaml").write_text(
            f"components:\n{uses}elements: [{{name: J, type: '0'}}]\nbonds:\n{bonds}ports: [{{name: end, at: J}}]\n"
        )
    assert len(load(tmp_path / "l2.yaml")) == 211
    read: list[str] = []
    original = schema.read_text
    monkeypatch.setattr(schema, "read_text", lambda path: read.append(os.path.basename(path)) or original(path))
    problems = _problems(tmp_path / "l5.yaml")
    assert re.search(r"component 'c2' \(l3\): the model would have 6333 elements once flattened; expected at most 5000",
                     problems[0])
    assert sorted(read) == [f"l{i}.yaml" for i in range(6)]


def _readme_block(after: str, language: str) -> str:
    text = (Path(__file__).resolve().parent.parent / "README.md").read_text(encoding="utf-8")
    start = text.index(f"```{language}\n", text.index(after)) + len(language) + 4
    return text[start : text.index("```", start)]


def test_the_readmes_component_examples_run_as_written(capsys: pytest.CaptureFixture[str]) -> None:
    exec(compile(_readme_block("The same in Python, with a part of your own", "python"), "README.md", "exec"), {})
    assert capsys.readouterr().out.splitlines()[0] == "('motor.La.p', 'motor.Jr.p', 'shaft.C.q')"
    shown = loads(_readme_block("## Models from components", "yaml"))
    shipped = bondgraph.load_model("tilt_mechanism_components")
    np.testing.assert_array_equal(derive_equations(shown).linearize().A, derive_equations(shipped).linearize().A)


def test_numeric_errors_name_the_file_and_line_of_a_components_element(folder: Path) -> None:
    bg = load(folder / "top.yaml").set_parameter("chain.c2.sp.k", 0.0)  # the spring's compliance 1/k
    eqs = derive_equations(bg)
    for attempt in (eqs.linearize, lambda: bondgraph.simulate(eqs, 1.0)):
        with pytest.raises(bondgraph.ParameterError, match=r"element 'chain\.c2\.sp\.C' .*"
                           r"\[chain\.c2\.sp\.C: spring\.yaml line 6, component sp at cell\.yaml line 5, "
                           r"component c2 at chain\.yaml line 6, component chain at top\.yaml line 3\]"):
            attempt()
