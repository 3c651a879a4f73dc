"""What a model file's ``components:`` may name and say, refused at load with the file and the line.

A reference with a NUL or another control character, a nesting deeper than
the limit (its whole chain named), an override expression naming nothing
the using model defines; and the end of a long nested message, which says
what is wrong, is kept.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from bondgraph import ModelFileError, load
from bondgraph.cli import main
from bondgraph.compose import MAX_COMPONENT_DEPTH

ENDS = """elements:
  - {name: S, type: Se, input: u}
  - {name: J, type: "1"}
  - {name: L, type: R, value: 1}
bonds: [[S, m.v], [m.shaft, J], [J, L]]
"""


def write(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.write_text(text)
    return path


@pytest.mark.parametrize(("escape", "shown"), [("\\0", "'\\x00'"), ("\\x01", "'\\x01'"), ("\\n", "'\\n'")])
def test_a_control_character_in_a_component_path_is_refused_with_file_and_line(tmp_path, escape, shown):
    top = write(tmp_path, "top.yaml", f'name: top\ncomponents:\n  - {{name: m, model: "a{escape}b.yaml"}}\n' + ENDS)
    with pytest.raises(ModelFileError) as caught:
        load(top)
    first = caught.value.problems[0]
    assert first.startswith(f"{top} line 3: component 'm': model ") and f"found the control character {shown}" in first
    assert caught.value.path == str(top) and caught.value.line == 3


def _chain(folder: Path, levels: int) -> Path:
    """Files c0.yaml ... c{levels}.yaml, each using the next as component 'sub': c0 nests ``levels`` deep."""
    for i in range(levels + 1):
        uses = f"components:\n  - {{name: sub, model: c{i + 1}.yaml}}\n" if i < levels else ""
        bonds = "[[J, R], [J, sub.p]]" if i < levels else "[[J, R]]"
        elements = "elements:\n  - {name: J, type: '1'}\n  - {name: R, type: R, value: 1}\n"
        write(folder, f"c{i}.yaml", f"name: c{i}\n{uses}{elements}bonds: {bonds}\nports:\n  - {{name: p, at: J}}\n")
    return folder / "c0.yaml"


def test_components_nest_as_deep_as_the_limit_and_no_deeper_with_the_whole_chain_named(tmp_path):
    (tmp_path / "fits").mkdir()
    assert load(_chain(tmp_path / "fits", MAX_COMPONENT_DEPTH)).depth == MAX_COMPONENT_DEPTH
    top = _chain(tmp_path, MAX_COMPONENT_DEPTH + 1)
    with pytest.raises(ModelFileError) as caught:
        load(top)
    message = str(caught.value)
    assert message.startswith(f"{top} line 3: components nest deeper than {MAX_COMPONENT_DEPTH} levels "
                              f"(expected at most {MAX_COMPONENT_DEPTH}): ")
    links = message.split(": ", 2)[2].split(" -> ")
    assert len(links) == MAX_COMPONENT_DEPTH + 1
    for i, link in enumerate(links):  # every file of the chain, the line that uses the next, and the next
        where = top if i == 0 else tmp_path / f"c{i}.yaml"
        assert link == f"{where} line 3 component 'sub' (c{i + 1}.yaml)"
    assert caught.value.problems == (message,) and caught.value.line == 3


def test_the_end_of_a_long_nested_problem_is_kept(tmp_path):
    """A problem eight files down: the message keeps where it starts and the reason at its end."""
    top = _chain(tmp_path, 8)
    text = (tmp_path / "c8.yaml").read_text().replace("type: R,", "type: Q,")
    (tmp_path / "c8.yaml").write_text(text)
    with pytest.raises(ModelFileError) as caught:
        load(top)
    message = caught.value.problems[0]
    assert len(message) <= 400 and message.startswith(f"{top} line 3: component 'sub' (c1.yaml): ")
    tail = message[-150:]
    assert "c8.yaml line 4: element 'R': unknown kind 'Q'; expected one of Se," in tail and " ... " in message


@pytest.mark.parametrize(
    ("component", "line", "expected"),
    [
        ('  - {name: m, model: dc_motor, parameters: {K: "Kt*2"}}\n', 3,
         "component 'm' parameter 'K': 'Kt*2' names 'Kt', which model 'top' does not define"),
        ('  - {name: m, model: dc_motor, parameters: {Ra: "K + Rb"}}\n', 3,
         "component 'm' parameter 'Ra': 'K + Rb' names 'K', 'Rb', which model 'top' does not define"),
        ('  - name: m\n    model: dc_motor\n    parameters:\n      La: 0.01\n      K: "Kt*2"\n', 7,
         "component 'm' parameter 'K': 'Kt*2' names 'Kt', which model 'top' does not define"),
    ],
)
def test_an_override_naming_nothing_the_model_defines_is_refused_at_load(tmp_path, component, line, expected):
    top = write(tmp_path, "top.yaml", "name: top\ncomponents:\n" + component + ENDS)
    with pytest.raises(ModelFileError) as caught:
        load(top)
    assert caught.value.problems == (f"{top} line {line}: {expected}; expected its parameters, elements or inputs",)
    assert caught.value.line == line


def test_check_refuses_an_unknown_name_in_an_override(tmp_path, capsys):
    top = write(tmp_path, "top.yaml", 'name: top\ncomponents:\n  - {name: m, model: dc_motor, '
                                      'parameters: {K: "Kt*2"}}\n' + ENDS)
    assert main(["check", str(top)]) == 2
    err = capsys.readouterr().err
    assert err == (f"bondgraph check: {top} line 3: component 'm' parameter 'K': 'Kt*2' names 'Kt', which model "
                   "'top' does not define; expected its parameters, elements or inputs\n")


def test_overrides_may_name_the_using_models_parameters_components_and_elements(tmp_path):
    """K = 2 Kt, Ra = g.br + 10 (another component's parameter), La = L/100 (an element's value, L = 1)."""
    top = write(tmp_path, "top.yaml", """name: top
parameters: {Kt: 0.05}
components:
  - {name: m, model: dc_motor, parameters: {K: "2*Kt", Ra: "g.br + 10", La: "L/100"}}
  - {name: g, model: dc_motor}
elements:
  - {name: S, type: Se, input: u}
  - {name: S2, type: Se, input: u2}
  - {name: J, type: "1"}
  - {name: L, type: R, value: 1}
  - {name: J2, type: "1"}
  - {name: L2, type: R, value: 1}
bonds: [[S, m.v], [m.shaft, J], [J, L], [S2, g.v], [g.shaft, J2], [J2, L2]]
""")
    bg = load(top)
    assert bg.parameters["m.K"] == "2*Kt" and bg.parameters["m.Ra"] == "g.br + 10"
