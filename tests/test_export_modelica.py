"""Modelica: a flat model whose structure follows the state equations (simulated only where omc exists)."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest
from test_export_c import MODELS, equations

import bondgraph as bgt

IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


@pytest.mark.parametrize("name", MODELS)
def test_the_model_has_one_equation_per_state_loop_and_output(name: str, tmp_path: Path) -> None:
    eqs = equations(name)
    (path,) = bgt.export_code(eqs, tmp_path / f"{name}.mo")
    text = path.read_text()
    lines = text.splitlines()
    assert lines[0].startswith(f"model {name} ") and lines[-1] == f"end {name};"
    body = lines[lines.index("equation") + 1 : -1]
    assert sum(line.lstrip().startswith("der(") for line in body) == len(eqs.states)
    assert sum(line.lstrip().startswith("0 = ") for line in body) == len(eqs.algebraic)
    for symbol, value in eqs.parameters.items():
        assert any(re.fullmatch(rf"  parameter Real \w+ = {re.escape(repr(value))} \"{re.escape(symbol.name)}\";", line)
                   for line in lines), symbol
    declared = re.findall(r"^  (?:parameter |input |output )?Real (\w+)", text, flags=re.MULTILINE)
    assert len(declared) == len(set(declared)) == (
        len(eqs.parameters) + len(eqs.inputs) + len(eqs.outputs) + len(eqs.states) + len(eqs.algebraic))
    assert all(IDENTIFIER.match(d) for d in declared)
    equations_text = "\n".join(body)
    assert "**" not in equations_text and "fabs" not in equations_text and "pow(" not in equations_text
    for state in eqs.states:  # the engine's names are kept as descriptions
        assert f'"{state}' in text


def test_names_that_are_not_modelica_identifiers_are_spelt_as_identifiers(tmp_path: Path) -> None:
    eqs = equations("pendulum")  # the output theta is also a state
    (path,) = bgt.export_code(eqs, tmp_path / "pendulum.mo")
    text = path.read_text()
    assert "  output Real theta_2 \"theta\";" in text and "  theta_2 = theta;" in text
    assert "der(Jp_p) = -g*l*m*sin(theta);" in text


def test_omc_checks_the_model(tmp_path: Path) -> None:
    omc = shutil.which("omc")
    if omc is None:
        pytest.skip("OpenModelica's omc is not installed here: only the structure of the model is checked")
    (path,) = bgt.export_code(equations("cubic_loop"), tmp_path / "cubic_loop.mo")
    script = tmp_path / "check.mos"
    script.write_text(f'loadFile("{path}"); getErrorString();\n'
                      'simulate(cubic_loop, stopTime=1.0); getErrorString();\n')
    done = subprocess.run([omc, str(script)], cwd=tmp_path, capture_output=True, text=True, timeout=300, check=False)
    assert "The simulation finished successfully" in done.stdout, done.stdout + done.stderr
