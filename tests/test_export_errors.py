"""Exports that cannot be done are refused before anything is written; names are spelt for each target."""

from __future__ import annotations

import shutil
import subprocess
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import pytest
from test_export_c import equations

import bondgraph as bgt
from bondgraph import library
from bondgraph.export.names import C_KEYWORDS, PYTHON_KEYWORDS, identifiers

GCC = shutil.which("gcc") or shutil.which("cc")


def unvalued() -> bgt.StateEquations:
    bg = bgt.BondGraph("unvalued", parameters={"k": None}).add("E", "Se", input="E").add("J", "1")
    bg.add("R1", "R", value=2.0).add("L1", "I", value="k")
    for tail, head in [("E", "J"), ("J", "R1"), ("J", "L1")]:
        bg.connect(tail, head)
    return bgt.derive_equations(bg)


def improper() -> bgt.StateEquations:
    """A voltage source straight across a capacitor: its current is C dE/dt."""
    bg = bgt.BondGraph("improper").add("E", "Se", input="E").add("J", "0")
    bg.add("C1", "C", value=1e-3).add("R1", "R", value=2.0)
    for tail, head in [("E", "J"), ("J", "C1"), ("J", "R1")]:
        bg.connect(tail, head)
    eqs = bgt.derive_equations(bg, outputs=["E.f"])
    assert eqs.input_derivatives == ("E",)
    return eqs


def drive() -> bgt.StateEquations:
    """A DC motor from the library twisting a spring named after a C keyword: names with dots and keywords."""
    bg = bgt.BondGraph("drive", parameters={"double": 2e-4}).add("E", "Se", input="E", domain="electrical")
    bg.add_component("motor", library.component("dc_motor"))
    bg.add("J", "1").add("int", "C", value="double", domain="rotational")
    for tail, head in [("E", "motor.v"), ("motor.shaft", "J"), ("J", "int")]:
        bg.connect(tail, head)
    return bgt.derive_equations(bg, outputs=["motor.Jr.f", "int.e"])


@pytest.mark.parametrize("suffix", [".c", ".py", ".mo", ".fmu"])
def test_a_parameter_without_a_value_is_refused_and_nothing_is_written(suffix: str, tmp_path: Path) -> None:
    target = tmp_path / f"model{suffix}"
    with pytest.raises(bgt.ParameterError, match=r"no value for parameter.*k") as caught:
        bgt.export_code(unvalued(), target)
    assert caught.value.names == ("k",)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("suffix", [".h", ".py", ".mo", ".fmu"])
def test_an_input_derivative_is_refused(suffix: str, tmp_path: Path) -> None:
    with pytest.raises(bgt.ModelError, match="time derivative of E"):
        bgt.export_code(improper(), tmp_path / f"model{suffix}")
    assert list(tmp_path.iterdir()) == []


def test_without_a_c_compiler_an_fmu_is_refused_and_the_old_file_is_kept(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    target = tmp_path / "tilt.fmu"
    target.write_bytes(b"old")
    monkeypatch.setenv("CC", str(tmp_path / "no-such-compiler"))
    with pytest.raises(bgt.ModelError, match="no C compiler"):
        bgt.export_code(equations("tilt_mechanism"), target)
    assert target.read_bytes() == b"old" and sorted(p.name for p in tmp_path.iterdir()) == ["tilt.fmu"]


def test_a_compiler_that_fails_leaves_the_old_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    target = tmp_path / "pendulum.fmu"
    target.write_bytes(b"old")
    monkeypatch.setenv("CC", shutil.which("false") or "false")
    with pytest.raises(bgt.ModelError, match="the C compiler failed"):
        bgt.export_code(equations("pendulum"), target, kind="cs")
    assert target.read_bytes() == b"old"


def test_targets_kinds_and_steps_that_are_not_offered_are_refused(tmp_path: Path) -> None:
    eqs = equations("pendulum")
    with pytest.raises(bgt.ParameterError, match=r"suffix '\.txt'"):
        bgt.export_code(eqs, tmp_path / "model.txt")
    with pytest.raises(bgt.ParameterError, match="one of 'c', 'python'"):
        bgt.export_code(eqs, tmp_path / "model.c", to="fortran")
    with pytest.raises(bgt.ParameterError, match=r"'me'.*'cs'"):
        bgt.export_code(eqs, tmp_path / "model.fmu", kind="both")
    with pytest.raises(bgt.ParameterError, match="no internal step"):
        bgt.export_code(eqs, tmp_path / "model.fmu", kind="me", step=1e-3)
    with pytest.raises(bgt.ParameterError, match="positive step"):
        bgt.export_code(eqs, tmp_path / "model.fmu", kind="cs", step=-1.0)
    with pytest.raises(bgt.ModelError, match="StateEquations"):
        bgt.export_code(eqs.linearize(), tmp_path / "model.c")  # type: ignore[arg-type]
    assert list(tmp_path.iterdir()) == []
    (path,) = bgt.export_code(eqs, tmp_path / "anything.txt", to="python")
    assert path.name == "anything.txt"


def test_identifiers_are_consistent_and_distinct() -> None:
    names = ["motor.La.p", "motor_La_p", "int", "I2.p", "K1.q - K2.q", "9x", "for"]
    c = identifiers(names, C_KEYWORDS)
    assert c == {"motor.La.p": "motor_La_p", "motor_La_p": "motor_La_p_2", "int": "int_", "I2.p": "I2_p",
                 "K1.q - K2.q": "K1_q___K2_q", "9x": "_9x", "for": "for_"}
    assert identifiers(names, C_KEYWORDS) == c
    assert identifiers(["for"], PYTHON_KEYWORDS) == {"for": "for_"}


@pytest.mark.slow
@pytest.mark.skipif(GCC is None, reason="no C compiler on this machine")
def test_dotted_names_and_keywords_compile_in_c_and_stay_named_in_the_fmu(tmp_path: Path) -> None:
    eqs = drive()
    header, source = bgt.export_code(eqs, tmp_path / "drive.h")
    text = header.read_text()
    assert "#define DRIVE_X_motor_La_p 0  /* motor.La.p [V s] */" in text
    assert "#define DRIVE_X_int_q 2  /* int.q [rad] */" in text
    assert "#define DRIVE_P_double_ " in text
    subprocess.run([GCC, "-std=c99", "-pedantic", "-Wall", "-Werror", "-c", "-o", str(tmp_path / "drive.o"),
                    str(source)], check=True, capture_output=True)
    (fmu,) = bgt.export_code(eqs, tmp_path / "drive.fmu")
    with zipfile.ZipFile(fmu) as archive:
        root = ET.fromstring(archive.read("modelDescription.xml"))
    variables = {v.get("name"): v for v in root.iter("ScalarVariable")}
    assert {"motor.La.p", "der(motor.La.p)", "int.q", "motor.Jr.f", "int.e", "double", "motor.K"} <= set(variables)
    assert variables["motor.La.p"].get("description") == "state motor.La.p (C: motor_La_p) [V s]"
    (module,) = bgt.export_code(eqs, tmp_path / "drive.py")
    compile(module.read_text(), str(module), "exec")
    (modelica,) = bgt.export_code(eqs, tmp_path / "drive.mo")
    assert "  Real int_q(start = 0.0, fixed = true) \"int.q [rad]\";" in modelica.read_text()
