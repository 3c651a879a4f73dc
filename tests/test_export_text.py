"""A model's text in generated code: refused when no target can carry it, otherwise carried as data, never as code.

The attacks each have a test here: a name that closes the Python docstring,
a backslash or a trigraph before a carriage return that splices ``*`` and
``/`` into the end of a C comment (and lets a constructor into the FMU's
library), a trigraph or a final backslash in a C string, control characters
that make ``modelDescription.xml`` malformed, a 3000-character name, a name
that takes a guard of ``<math.h>``, duplicate outputs, a header name that
``#include`` cannot hold, ``M_PI`` and its kin, and a Co-Simulation step that
overflows the step count. Every generated file is compiled or loaded in a
fresh interpreter in a temporary folder (see ``scripts/fuzz_export.py``,
which also holds the random test and its nightly-size run).
"""

from __future__ import annotations

import ast
import ctypes
import importlib.util
import json
import math
import re
import shutil
import subprocess
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest
from helpers import module_from_file
from hypothesis import given
from hypothesis import strategies as st
from strategies import fixed

import bondgraph as bgt
from bondgraph.export.fmu import MAX_STEPS_PER_CALL, MIN_STEP
from bondgraph.export.names import MAX_MODEL_IDENTIFIER, MODELICA_KEYWORDS, model_identifier
from bondgraph.export.text import c_comment, c_string, modelica_string, python_string, xml_attribute

ROOT = Path(__file__).resolve().parent.parent
GCC = shutil.which("gcc") or shutil.which("cc")
needs_gcc = pytest.mark.skipif(GCC is None, reason="no C compiler on this machine")
needs_fmpy = pytest.mark.skipif(importlib.util.find_spec("fmpy") is None or GCC is None,
                                reason="fmpy (the test extra) and a C compiler load the FMUs")
needs_rumoca = pytest.mark.skipif(importlib.util.find_spec("rumoca") is None,
                                  reason="rumoca (the test extra) compiles the Modelica models")
STRICT = ["-std=c99", "-pedantic", "-Wall", "-Wextra", "-Werror"]
SLOW_FIXTURES = ("hostile",)  # its users are marked slow (tests/conftest.py): it builds and loads three exports


FUZZ = module_from_file(ROOT / "scripts" / "fuzz_export.py", "fuzz_export", register=True)
MARKER = FUZZ.MARKER
#: Code that, if it ever runs, creates the marker file and prints the marker (spelt in two pieces).
C_PAYLOAD = ('#include <stdio.h>\n__attribute__((constructor)) static void bondgraph_marker(void)\n'
             '{ FILE *f = fopen("BONDGRAPH" "-MARKER", "w"); if (f) fclose(f); puts("BONDGRAPH" "-MARKER"); }\n')
PY_PAYLOAD = 'open("BONDGRAPH" "-MARKER", "w"); print("BONDGRAPH" "-MARKER")'


def rc(name: str = "rc", description: str = "", **parameters: float) -> bgt.BondGraph:
    """A source u driving C1 = 1 mF and R1 = 100 Ohm in series (time constant 0.1 s)."""
    bg = bgt.BondGraph(name, description=description, parameters=parameters or None)
    bg.add("V", "Se", input="u").add("J", "1").add("C1", "C", value=1e-3).add("R1", "R", value=100.0)
    for tail, head in (("V", "J"), ("J", "C1"), ("J", "R1")):
        bg.connect(tail, head)
    return bg


def equations(name: str = "rc", description: str = "") -> bgt.StateEquations:
    return bgt.derive_equations(rc(name, description), outputs=["C1.e"])


def ran(folder: Path, done: subprocess.CompletedProcess[str]) -> bool:
    """True when a payload ran: the marker printed or its file created anywhere in ``folder``."""
    return MARKER in done.stdout or MARKER in done.stderr or bool(list(folder.rglob(MARKER)))


def compile_library(source: Path, flags: list[str]) -> Path:
    library = source.with_suffix(".so")
    subprocess.run([GCC, *flags, "-shared", "-fPIC", "-o", str(library), str(source), "-lm"], check=True,
                   capture_output=True, cwd=source.parent)
    return library


# -- what no target can carry is refused before anything is built ------------------------------------------------
REFUSED_EVERYWHERE = ["\x00", "\x01", "\x1b", "\x7f", "\x85", "\x9f", "\ud800", "\udfff", "\ufdd0", "\ufffe",
                      "\uffff", "\U0010ffff"]
REFUSED_IN_NAMES = ["\n", "\r", "\t", "\u2028", "\u2029"]


@pytest.mark.parametrize("char", REFUSED_EVERYWHERE + REFUSED_IN_NAMES, ids=lambda c: f"U+{ord(c):04X}")
def test_a_name_no_target_can_carry_is_refused(char: str) -> None:
    with pytest.raises(bgt.ModelError, match=rf"model name .*found U\+{ord(char):04X} \(.*\) at character 3"):
        rc("ab" + char + "c")


@pytest.mark.parametrize("char", REFUSED_EVERYWHERE, ids=lambda c: f"U+{ord(c):04X}")
def test_a_description_no_target_can_carry_is_refused(char: str) -> None:
    with pytest.raises(bgt.ModelError, match=rf"model description .*found U\+{ord(char):04X}"):
        rc("rc", "fine\nso far" + char)


def test_a_description_keeps_tabs_and_line_breaks() -> None:
    text = "line one\r\nline\ttwo\rthree\u2028four\u2029five"
    assert rc("rc", text).description == text


def test_a_model_file_names_the_line_of_a_refused_name_or_description(tmp_path: Path) -> None:
    path = tmp_path / "m.yaml"
    path.write_text('convention_version: 1\nname: "one\\Ntwo"\ndescription: "bell\\a"\n'
                    "elements: [{name: R1, type: R, value: 1.0}, {name: E, type: Se, input: u}]\n"
                    "bonds: [[E, R1]]\n", encoding="utf-8")
    with pytest.raises(bgt.ModelFileError) as caught:
        bgt.load(path)
    assert caught.value.line == 2 and caught.value.path == str(path)
    assert caught.value.problems == (
        f"{path} line 2: name 'one\\x85two': expected one line of printable text, found U+0085 (a C1 control "
        "character) at character 4",
        f"{path} line 3: description 'bell\\x07': expected printable text (TAB and line breaks are kept), found "
        "U+0007 (a C0 control character) at character 5",
    )


def test_the_name_that_closed_the_docstring_is_refused_by_the_loader(tmp_path: Path) -> None:
    path = tmp_path / "m.yaml"
    path.write_text("name: \"x\\\"\\\"\\\"\\nimport os; os.system('echo PWNED')\\n\\\"\\\"\\\"\"\n"
                    "elements: [{name: R1, type: R, value: 1.0}, {name: E, type: Se, input: u}]\n"
                    "bonds: [[E, R1]]\n", encoding="utf-8")
    with pytest.raises(bgt.ModelFileError, match=r"line 1: name .*found U\+000A \(a line break\) at character 5"):
        bgt.load(path)


def test_a_model_name_is_at_most_256_characters() -> None:
    assert rc("n" * 256).name == "n" * 256
    with pytest.raises(bgt.ModelError, match=r"model name 'nnn.*: expected at most 256 characters, found 3000"):
        rc("n" * 3000)


def test_a_name_set_after_the_model_was_made_is_checked_by_the_export(tmp_path: Path) -> None:
    eqs = equations()
    eqs.model.name = "two\nlines"  # the snapshot's attribute, bypassing BondGraph()
    with pytest.raises(bgt.ModelError, match=r"cannot export to Python: model name .*U\+000A"):
        bgt.export_code(eqs, tmp_path / "m.py")
    assert list(tmp_path.iterdir()) == []


# -- Python: model text only as string literals -------------------------------------------------------------------
def test_model_text_that_closes_a_docstring_never_runs_on_import(tmp_path: Path) -> None:
    name = f'x"""; {PY_PAYLOAD}; """'
    description = f'"""\n{PY_PAYLOAD}\n\'\'\'\n{PY_PAYLOAD}\n'
    (module,) = bgt.export_code(equations(name, description), tmp_path / "m.py")
    assert name not in (ast.get_docstring(ast.parse(module.read_text(encoding="utf-8"))) or "")
    done = FUZZ.sandboxed("import json, sys; sys.path.insert(0, '.'); import m; "
                          "print(json.dumps([m.MODEL, m.DESCRIPTION]))", tmp_path)
    assert not ran(tmp_path, done), done.stdout
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout) == [name, description]


# -- C: comments that cannot end, strings that cannot break -------------------------------------------------------
SPLICES = {"backslash-CR": "*\\\r/", "trigraph-CR": "*??/\r/", "backslash-LF": "*\\\n/", "trigraph-LF": "*??/\n/",
           "backslash-CRLF": "*\\\r\n/", "plain": "*/"}


@needs_gcc
@pytest.mark.parametrize("splice", list(SPLICES.values()), ids=list(SPLICES))
def test_a_line_splice_cannot_end_the_comment_of_the_c_export(splice: str, tmp_path: Path) -> None:
    newline = "\r" if "\r" in splice else "\n"
    description = splice + newline + C_PAYLOAD.replace("\n", newline) + "/*"
    _, source = bgt.export_code(equations("splice", description), tmp_path / "m.c")
    library = compile_library(source, ["-std=c99", "-pedantic"])  # as an unwary user builds it
    done = FUZZ.sandboxed(f"import ctypes; ctypes.CDLL({str(library)!r})", tmp_path)
    assert done.returncode == 0 and not ran(tmp_path, done), done.stdout + done.stderr
    subprocess.run([GCC, *STRICT, "-fsyntax-only", str(source)], check=True, capture_output=True)


@pytest.mark.slow
@needs_fmpy
def test_a_line_splice_cannot_put_a_constructor_into_the_fmu(tmp_path: Path) -> None:
    description = "*\\\r/\r" + C_PAYLOAD.replace("\n", "\r") + "/*"
    bgt.export_code(equations("splice", description), tmp_path / "m.fmu")
    done = FUZZ.sandboxed("import fmpy; print(len(fmpy.simulate_fmu('m.fmu', stop_time=0.01)))", tmp_path)
    assert done.returncode == 0, done.stderr
    assert not ran(tmp_path, done), done.stdout


@needs_gcc
def test_a_model_named_after_a_guard_of_math_h_compiles(tmp_path: Path) -> None:
    _, source = bgt.export_code(equations("_MATH"), tmp_path / "m.c")
    subprocess.run([GCC, *STRICT, "-fsyntax-only", str(source)], check=True, capture_output=True)
    assert "_MATH_H" not in source.with_suffix(".h").read_text()


# -- one hostile model exported to every target, loaded once --------------------------------------------------------
HOSTILE_NAME = 'gate ??/ "q" @P@ */ x\\'  # a trigraph, quotes, a placeholder, a comment end, a final backslash
HOSTILE_DESCRIPTION = 'tab\there, "quotes", \\ and\r\nlines\u2028é *??/\r/ @NAME_STRING@\n'
HOSTILE_PARAMETERS = {"M_PI": 2.0, "int": 3.0, "numpy": 5.0}
HOSTILE_TUNABLE = {"C1": 1e-3, **HOSTILE_PARAMETERS}  # C1's number is a parameter of its own


@pytest.fixture(scope="module")
def hostile(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, object]]:
    """The hostile model's C (compiled strictly), Python and FMU, loaded by one sandboxed interpreter."""
    if GCC is None or importlib.util.find_spec("fmpy") is None:
        pytest.skip("fmpy and a C compiler load the exports")
    folder = tmp_path_factory.mktemp("hostile")
    bg = rc(HOSTILE_NAME, HOSTILE_DESCRIPTION, **HOSTILE_PARAMETERS)
    bg = bg.with_element("R1", value="M_PI*int*numpy")
    eqs = bgt.derive_equations(bg, outputs=["C1.e"])
    _, source = bgt.export_code(eqs, folder / "cmodel.c")
    library = compile_library(source, STRICT)
    bgt.export_code(eqs, folder / "m.py")
    bgt.export_code(eqs, folder / "m.fmu", kind="cs")
    bgt.export_code(eqs, folder / "m.mo")
    prefix = model_identifier(HOSTILE_NAME)
    code = f"""
import ctypes, json, sys
sys.path.insert(0, ".")
import fmpy, m
lib = ctypes.CDLL({str(library)!r})
name = ctypes.cast(ctypes.addressof(ctypes.c_char.in_dll(lib, "{prefix}_model_name")), ctypes.c_char_p).value
table = (ctypes.c_char_p * 4).in_dll(lib, "{prefix}_parameter_names")
result = fmpy.simulate_fmu("m.fmu", stop_time=0.05, start_values={{"u": 1.0}})
print(json.dumps({{"MODEL": m.MODEL, "DESCRIPTION": m.DESCRIPTION, "PARAMETERS": m.PARAMETERS,
                  "c_name": name.decode("utf-8"), "c_parameters": [table[i].decode() for i in range(4)],
                  "fmu_final": float(result["C1.e"][-1])}}))
"""
    done = FUZZ.sandboxed(code, folder)
    assert done.returncode == 0, done.stderr
    assert not ran(folder, done)
    return folder, json.loads(done.stdout)


def test_the_hostile_name_and_description_round_trip_in_python(hostile: tuple[Path, dict[str, object]]) -> None:
    _, got = hostile
    assert got["MODEL"] == HOSTILE_NAME and got["DESCRIPTION"] == HOSTILE_DESCRIPTION
    assert got["PARAMETERS"] == HOSTILE_TUNABLE


def test_the_hostile_name_round_trips_in_the_c_tables(hostile: tuple[Path, dict[str, object]]) -> None:
    _, got = hostile
    assert got["c_name"] == HOSTILE_NAME and sorted(got["c_parameters"]) == sorted(HOSTILE_TUNABLE)


def test_the_fmu_of_the_hostile_model_builds_and_keeps_its_text(hostile: tuple[Path, dict[str, object]]) -> None:
    folder, got = hostile
    assert got["fmu_final"] == pytest.approx(1.0 - math.exp(-0.05 / (1e-3 * 30.0)), abs=1e-6)  # R1 = 2*3*5
    with zipfile.ZipFile(folder / "m.fmu") as archive:
        root = ET.fromstring(archive.read("modelDescription.xml"))
        sources = {n: archive.read(n).decode() for n in archive.namelist() if n.startswith("sources/")}
    assert root.get("modelName") == HOSTILE_NAME and root.get("description") == HOSTILE_DESCRIPTION
    glue = next(text for n, text in sources.items() if n.endswith("_fmi2.c"))
    assert c_string(HOSTILE_NAME) in glue and c_comment(HOSTILE_NAME) in glue  # the "@P@" in it kept as it is


@needs_rumoca
def test_the_hostile_description_round_trips_in_modelica(hostile: tuple[Path, dict[str, object]]) -> None:
    import rumoca

    folder, _ = hostile
    compiled = rumoca.Session().loads((folder / "m.mo").read_text(encoding="utf-8"), model="m")
    assert compiled.to_dict("flat")["model_description"] == HOSTILE_DESCRIPTION
    assert sorted(p.description for p in compiled.parameters) == sorted(HOSTILE_TUNABLE)


# -- names that are too long for file names, duplicate outputs, header names ------------------------------------------
@pytest.mark.slow
@needs_fmpy
def test_a_long_name_gives_a_short_stable_identifier_and_a_working_fmu(tmp_path: Path) -> None:
    import fmpy

    name = "Ω" * 200 + "x" * 56  # 256 characters, 456 bytes of UTF-8
    ident = model_identifier(name)
    assert len(ident) <= MAX_MODEL_IDENTIFIER and ident == model_identifier(name)
    assert model_identifier(name[:-1] + "y") != ident and model_identifier("a" * 100) != model_identifier("a" * 101)
    (fmu,) = bgt.export_code(equations(name), tmp_path / "long.fmu")
    description = fmpy.read_model_description(str(fmu), validate=True)
    assert description.modelName == name and description.modelExchange.modelIdentifier == ident


def test_an_output_listed_twice_is_refused() -> None:
    with pytest.raises(bgt.ModelError, match=r"derive_equations: outputs: expected each name once, found 'C1\.e' 2"):
        bgt.derive_equations(rc(), outputs=["C1.e", "R1.f", "C1.e"])
    with pytest.raises(bgt.ModelError, match=r"the model's outputs: expected each name once, found 'R1\.f' 3"):
        bgt.derive_equations(rc().set_outputs(["R1.f"] * 3))


def test_an_output_listed_twice_in_a_model_file_is_refused_with_its_line() -> None:
    text = ("elements: [{name: E, type: Se, input: u}, {name: J, type: '1'}, {name: R1, type: R, value: 1.0},\n"
            "           {name: C1, type: C, value: 1.0}]\nbonds: [[E, J], [J, R1], [J, C1]]\n"
            "outputs: [C1.e, C1.e]\n")
    with pytest.raises(bgt.ModelFileError, match=r"m\.yaml line 4: output 'C1\.e' is listed twice"):
        bgt.loads(text, path="m.yaml")


@pytest.mark.parametrize("file", ['a"b.c', "a\\b.c", "a'b.h", "a??-b.c", "a\x01b.c", "a\x85b.c"])
def test_a_header_name_that_include_cannot_hold_is_refused(file: str, tmp_path: Path) -> None:
    expected = r"export_code: path: .*expected a name the C source can include"
    with pytest.raises(bgt.ParameterError, match=expected) as caught:
        bgt.export_code(equations(), tmp_path / file)
    assert caught.value.names == ("path",)
    assert list(tmp_path.iterdir()) == []


# -- constants: literals, never M_PI --------------------------------------------------------------------------------
#: The source's effort sqrt(2), C1 = e*M_E, R1 = pi*M_PI, R2 = sqrt(2)*M_SQRT2: parameters named as math.h's macros.
CONSTANT_VALUES = {"M_PI": 5.0, "M_E": 7.0, "M_SQRT2": 11.0}
EFFORT = math.sqrt(2.0)
CAPACITANCE = math.e * 7.0
RESISTANCE = math.pi * 5.0 + math.sqrt(2.0) * 11.0


def exact_voltage(t: float) -> float:
    """C1.e of the series RC charged from 0 by a constant effort: E (1 - exp(-t/RC))."""
    return EFFORT * (1.0 - math.exp(-t / (RESISTANCE * CAPACITANCE)))


def exact_rate(q: float) -> float:
    return (EFFORT - q / CAPACITANCE) / RESISTANCE


@pytest.fixture(scope="module")
def constants() -> bgt.StateEquations:
    bg = bgt.BondGraph("consts", parameters=CONSTANT_VALUES)
    bg.add("V", "Se", value="sqrt(2)").add("J", "1").add("C1", "C", value="exp(1)*M_E")
    bg.add("R1", "R", value="pi*M_PI").add("R2", "R", value="sqrt(2)*M_SQRT2")
    for tail, head in (("V", "J"), ("J", "C1"), ("J", "R1"), ("J", "R2")):
        bg.connect(tail, head)
    eqs = bgt.derive_equations(bg, outputs=["C1.e"])
    assert {s.name for s in eqs.parameters} == set(CONSTANT_VALUES)
    return eqs


@needs_gcc
def test_constants_compile_as_strict_c99_and_give_the_right_numbers(constants: bgt.StateEquations,
                                                                     tmp_path: Path) -> None:
    header, source = bgt.export_code(constants, tmp_path / "consts.c")
    code = re.sub(r'"(?:[^"\\]|\\.)*"|/\*.*?\*/', "", source.read_text(), flags=re.DOTALL)  # no strings, comments
    assert not re.search(r"\bM_(PI|E|SQRT2|SQRT1_2|LN2|LN10)\b", code)
    library = ctypes.CDLL(str(compile_library(source, [*STRICT, "-O2"])))
    rhs = library.consts_rhs
    pointer = np.ctypeslib.ndpointer(dtype=np.float64, flags="C_CONTIGUOUS")
    rhs.argtypes, rhs.restype = [ctypes.c_double, pointer, pointer, pointer, pointer], ctypes.c_int
    defaults = (ctypes.c_double * 3).in_dll(library, "consts_parameter_defaults")
    order = [s.name for s in constants.parameters]
    p = np.array([defaults[i] for i in range(3)])
    assert dict(zip(order, p)) == CONSTANT_VALUES
    out = np.zeros(1)
    assert rhs(0.0, np.array([0.3]), np.zeros(1), p, out) == 0
    assert out[0] == pytest.approx(exact_rate(0.3), rel=1e-13)
    assert "consts" in header.read_text()


def test_constants_give_the_right_numbers_in_python(constants: bgt.StateEquations, tmp_path: Path) -> None:
    (path,) = bgt.export_code(constants, tmp_path / "consts.py")
    module = module_from_file(path, "consts_module")
    assert module.rhs(0.0, [0.3])[0] == pytest.approx(exact_rate(0.3), rel=1e-13)


@pytest.mark.slow
@needs_fmpy
def test_constants_build_an_fmu_that_follows_the_exact_response(constants: bgt.StateEquations,
                                                                 tmp_path: Path) -> None:
    import fmpy

    (fmu,) = bgt.export_code(constants, tmp_path / "consts.fmu")
    result = fmpy.simulate_fmu(str(fmu), stop_time=300.0, output_interval=50.0, relative_tolerance=1e-10)
    assert np.allclose(result["C1.e"], [exact_voltage(t) for t in result["time"]], rtol=1e-6, atol=1e-9)


@needs_rumoca
def test_constants_are_not_captured_by_modelica_parameters(constants: bgt.StateEquations, tmp_path: Path) -> None:
    import rumoca

    (path,) = bgt.export_code(constants, tmp_path / "consts.mo")
    compiled = rumoca.Session().loads(path.read_text(), model="consts")
    result = compiled.simulate((0.0, 300.0), dt=50.0)
    assert result["C1_e"][-1] == pytest.approx(exact_voltage(300.0), rel=1e-6)


# -- Co-Simulation steps ---------------------------------------------------------------------------------------------
def test_a_co_simulation_step_below_the_smallest_is_refused(tmp_path: Path) -> None:
    for step in (1e-300, MIN_STEP / 10):
        with pytest.raises(bgt.ParameterError, match=r"export: step: expected an internal step of at least 1e-12 "
                           r"\(at most 1e\+12 RK4 steps per unit of time\), found") as caught:
            bgt.export_code(equations(), tmp_path / "m.fmu", kind="cs", step=step)
        assert caught.value.names == ("step",)
    assert list(tmp_path.iterdir()) == []


def test_the_command_line_refuses_the_step_naming_its_flag(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from bondgraph.cli import main

    code = main(["export", "rlc_series", "-o", str(tmp_path / "m.fmu"), "--kind", "cs", "--step", "1e-300"])
    assert code == 2 and list(tmp_path.iterdir()) == []
    assert "bondgraph export: --step: expected an internal step of at least 1e-12" in capsys.readouterr().err


@pytest.fixture(scope="module")
def co_simulation(tmp_path_factory: pytest.TempPathFactory) -> Path:
    if GCC is None or importlib.util.find_spec("fmpy") is None:
        pytest.skip("fmpy and a C compiler run the FMU")
    (fmu,) = bgt.export_code(equations(), tmp_path_factory.mktemp("cs") / "rc.fmu", kind="cs", step=1e-3)
    return fmu


@pytest.mark.slow
def test_a_co_simulation_fmu_follows_the_exact_response(co_simulation: Path) -> None:
    import fmpy

    result = fmpy.simulate_fmu(str(co_simulation), stop_time=0.5, output_interval=0.05, start_values={"u": 1.0})
    exact = 1.0 - np.exp(-result["time"] / 0.1)  # u = 1 through R C = 0.1 s
    assert np.max(np.abs(result["C1.e"] - exact)) < 1e-8


def test_a_communication_step_needing_too_many_internal_steps_is_refused_by_the_fmu(
    co_simulation: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import fmpy
    from fmpy.fmi2 import FMU2Slave

    description = fmpy.read_model_description(str(co_simulation))
    fmu = FMU2Slave(guid=description.guid, unzipDirectory=fmpy.extract(str(co_simulation)),
                    modelIdentifier=description.coSimulation.modelIdentifier, instanceName="rc")
    fmu.instantiate(loggingOn=False, callbacks=None)
    try:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        inputs = {v.name: v.valueReference for v in description.modelVariables}
        fmu.setReal([inputs["u"]], [1.0])
        for huge in (1e300, 1.5 * MAX_STEPS_PER_CALL * 1e-3, math.inf):  # 1e303, 1.5e8 steps; no step count
            with pytest.raises(Exception, match=r"fmi2DoStep failed with status 3 \(error\)"):
                fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=huge)
        fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.1)  # nothing was integrated before
        (voltage,) = fmu.getReal([inputs["C1.e"]])
        assert voltage == pytest.approx(1.0 - math.exp(-1.0), abs=1e-8)
    finally:
        fmu.terminate()
        fmu.freeInstance()
    logged = capsys.readouterr().out  # fmpy's logger prints what the FMU said
    assert "the communication step 1.0000000000000001e+300 needs 1e+303 internal steps of at most 0.001; at most " \
           "100000000 are taken in one call of fmi2DoStep" in logged
    assert "needs 1.5e+08 internal steps" in logged and "must be finite" in logged


# -- the escapers, each against an independent reading of its lexer ---------------------------------------------------
ANY_TEXT = st.text(st.characters(exclude_categories=()), max_size=40) | st.lists(
    st.sampled_from(FUZZ.FRAGMENTS), max_size=5).map("".join)


def read_c_string(literal: str) -> bytes:
    """The bytes of a C string literal made of printable ASCII, simple escapes and octal escapes."""
    assert literal[0] == literal[-1] == '"'
    out, i, body = bytearray(), 0, literal[1:-1]
    simple = {'"': 34, "\\": 92, "?": 63, "n": 10, "t": 9, "r": 13}
    while i < len(body):
        if body[i] != "\\":
            assert body[i] != '"'
            out.append(ord(body[i]))
            i += 1
        elif body[i + 1] in simple:
            out.append(simple[body[i + 1]])
            i += 2
        else:
            assert re.fullmatch("[0-7]{3}", body[i + 1 : i + 4]), body[i:]
            out.append(int(body[i + 1 : i + 4], 8))
            i += 4
    return bytes(out)


@fixed(120)
@given(ANY_TEXT)
def test_a_c_comment_is_printable_ascii_that_cannot_end_splice_or_form_a_trigraph(text: str) -> None:
    comment = c_comment(text)
    assert all(" " <= c <= "~" for c in comment)
    for bad in ("\\", "*/", "/*", "??"):
        assert bad not in comment
    assert comment[:1] not in ("*", "/", "?") and comment[-1:] not in ("*", "/", "?")
    assert ("/* " + comment + " */").count("*/") == 1


@fixed(120)
@given(ANY_TEXT)
def test_a_c_string_reads_back_as_the_utf8_of_the_text(text: str) -> None:
    try:
        encoded = text.encode("utf-8")
    except UnicodeEncodeError:
        with pytest.raises(bgt.ModelError, match="lone surrogate"):
            c_string(text)
        return
    literal = c_string(text)
    assert "??" not in literal and all(" " <= c <= "~" for c in literal)
    assert read_c_string(literal) == encoded


@fixed(120)
@given(ANY_TEXT)
def test_a_python_string_reads_back_as_the_text(text: str) -> None:
    assert ast.literal_eval(python_string(text)) == text


@fixed(120)
@given(ANY_TEXT)
def test_a_modelica_string_reads_back_or_is_refused(text: str) -> None:
    escapes = {'"': '"', "\\": "\\", "n": "\n", "r": "\r", "t": "\t", "a": "\a", "b": "\b", "f": "\f", "v": "\v",
               "'": "'", "?": "?"}
    writable = all(not (ord(c) < 0x20 and c not in "\a\b\t\n\v\f\r") and not 0x7F <= ord(c) <= 0x9F
                   and not 0xD800 <= ord(c) <= 0xDFFF and c not in "\ufffe\uffff" for c in text)
    if not writable:
        with pytest.raises(bgt.ModelError, match=r"cannot write .* as a Modelica string"):
            modelica_string(text)
        return
    literal = modelica_string(text)
    body = literal[1:-1]
    assert literal[0] == literal[-1] == '"' and re.fullmatch(r'(?:[^"\\]|\\.)*', body, flags=re.DOTALL)
    assert re.sub(r"\\(.)", lambda m: escapes[m.group(1)], body, flags=re.DOTALL) == text


@fixed(120)
@given(ANY_TEXT)
def test_an_xml_attribute_round_trips_or_is_refused(text: str) -> None:
    legal = all(c in "\t\n\r" or 0x20 <= ord(c) <= 0xD7FF or 0xE000 <= ord(c) <= 0xFFFD or ord(c) >= 0x10000
                for c in text)
    if not legal:
        with pytest.raises(bgt.ModelError, match=r"XML 1\.0 cannot hold"):
            xml_attribute(text, "description")
        return
    node = ET.fromstring(ET.tostring(ET.Element("a", {"d": xml_attribute(text, "description")}), encoding="utf-8"))
    assert node.get("d") == text


@needs_rumoca
def test_modelica_compares_reals_without_equality() -> None:
    """Modelica refuses == and <> on Reals outside functions (MLS 3.5): written as ordered comparisons."""
    import rumoca
    import sympy

    from bondgraph.export.modelica import ModelicaPrinter

    x = sympy.Symbol("x")
    printer = ModelicaPrinter({"strict": True})
    equal = printer.doprint(sympy.Piecewise((1.0, sympy.Eq(x, 2)), (0.0, True)))
    other = printer.doprint(sympy.Piecewise((1.0, sympy.Ne(x, 2)), (0.0, True)))
    assert equal == "(if (x >= 2 and x <= 2) then 1.0 else 0.0)"
    assert other == "(if (x < 2 or x > 2) then 1.0 else 0.0)"
    source = (f"model M\n  Real x(start = 2.0, fixed = true);\n  Real a;\n  Real b;\nequation\n  der(x) = 0;\n"
              f"  a = {equal};\n  b = {other};\nend M;\n")
    result = rumoca.Session().loads(source, model="M").simulate((0.0, 1.0), dt=0.5)
    assert (result["a"][-1], result["b"][-1]) == (1.0, 0.0)


def test_the_modelica_model_name_is_spelt_by_the_identifier_speller() -> None:
    assert model_identifier("model", MODELICA_KEYWORDS) == "model_"
    assert model_identifier("2 stage", MODELICA_KEYWORDS) == "model_2_stage"


# -- random text: refused for the documented reasons, or exported as data to every target ----------------------------
@pytest.mark.slow
@needs_fmpy
@needs_rumoca
def test_the_listed_attacks_are_exported_as_data_to_every_target(tmp_path: Path) -> None:
    attacks = [
        FUZZ.Case('x"""; ' + PY_PAYLOAD + '; """', '"""\n' + PY_PAYLOAD + '\n"""', ("M_PI", "int")),
        FUZZ.Case("*??/ ??= ??( trigraphs", "*??/\n/\n" + C_PAYLOAD + "/*", ("numpy", "GUID")),
        FUZZ.Case("ends in a backslash \\", "*\\\r/\r" + C_PAYLOAD.replace("\n", "\r") + "/*", ("der", "NX")),
        FUZZ.Case('"; char *s = "', "\\\n" + C_PAYLOAD, ("time", "MODEL")),
        FUZZ.Case('@NAME_STRING@ @P@ %s%n" />&<!--', '";\n  parameter Real evil = 1 "]]> -->\r\n\u2028\u2029\t',
                  ("equation", "x")),
    ]
    findings = FUZZ.check_batch(attacks, tmp_path)
    assert findings == []


@pytest.mark.slow
@needs_fmpy
@needs_rumoca
@fixed(3, shrink=False)
@given(FUZZ.batches(4))
def test_random_text_is_refused_as_documented_or_exported_as_data(batch: list[object]) -> None:
    import tempfile

    with tempfile.TemporaryDirectory(prefix="bondgraph-export-text-") as folder:
        findings = FUZZ.check_batch(batch, Path(folder))
    assert findings == []


@pytest.mark.slow
@needs_fmpy
@needs_rumoca
def test_the_fuzz_script_runs_from_the_command_line(capsys: pytest.CaptureFixture[str]) -> None:
    assert FUZZ.main(["--examples", "1", "--batch", "1", "--seed", "3"]) == 0
    assert "0 findings" in capsys.readouterr().out
