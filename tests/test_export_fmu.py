"""FMI 2.0 FMUs: valid by fmpy's checks, and simulated by fmpy as bondgraph simulates the equations."""

from __future__ import annotations

import functools
import shutil
import xml.etree.ElementTree as ET
import zipfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from test_export_c import MODELS, equations

import bondgraph as bgt
from bondgraph.export.compiler import shared_suffix
from bondgraph.export.fmu import platform_folder

fmpy = pytest.importorskip("fmpy", reason="fmpy (the test extra) simulates the FMUs")
validation = pytest.importorskip("fmpy.validation")
pytestmark = [
    pytest.mark.skipif(shutil.which("gcc") is None and shutil.which("cc") is None,
                       reason="no C compiler on this machine"),
    pytest.mark.slow,  # every test compiles FMUs
]

#: Each model's span, initial state and constant inputs.
CASES = {
    "tilt_mechanism": (0.4, {}, {"E": 1.0}),
    "pendulum": (2.0, {"theta": 1.0}, {}),
    "cubic_loop": (3.0, {"C1.q": 2.0}, {"E": 0.5}),
}


CASES_AND_KINDS = [pytest.param(name, kind, id=f"{name}-{kind}") for name in MODELS for kind in ("me", "cs")]


@pytest.fixture(scope="module")
def fmu(tmp_path_factory: pytest.TempPathFactory) -> Callable[[str, str], Path]:
    """``fmu(name, kind)``: the model's FMU, exported and compiled once for the module."""
    folder = tmp_path_factory.mktemp("fmus")
    built: dict[tuple[str, str], Path] = {}

    def get(name: str, kind: str) -> Path:
        if (name, kind) not in built:
            step = 2e-4 if kind == "cs" and name != "tilt_mechanism" else None
            (built[name, kind],) = bgt.export_code(equations(name), folder / f"{name}-{kind}.fmu", kind=kind, step=step)
        return built[name, kind]

    return get


@pytest.mark.parametrize(("name", "kind"), CASES_AND_KINDS)
def test_the_fmu_is_valid(fmu: Callable[[str, str], Path], name: str, kind: str) -> None:
    path = fmu(name, kind)
    assert validation.validate_fmu(str(path)) == []
    description = fmpy.read_model_description(str(path), validate=True)
    identifier = description.coSimulation.modelIdentifier if kind == "cs" else description.modelExchange.modelIdentifier
    assert identifier == name
    with zipfile.ZipFile(path) as archive:
        members = set(archive.namelist())
    assert f"binaries/{platform_folder()}/{name}{shared_suffix()}" in members
    assert {f"sources/{name}_model.c", f"sources/{name}_model.h", f"sources/{name}_fmi2.c"} <= members


@functools.cache
def reference(name: str) -> bgt.simulation.SimulationResult:
    """The engine's own simulation of a case, accurate enough to judge the FMUs by: the exact response of the
    linear tilt mechanism (DOP853 loses 1e-6 on its stiff modes), DOP853 at rtol 1e-12 for the others."""
    span, x0, inputs = CASES[name]
    grid = np.linspace(0.0, span, 41)
    eqs = equations(name)
    if name == "tilt_mechanism":
        result = bgt.simulate(eqs, grid, x0=x0, u=inputs)
        assert result.method == "control"
        return result
    return bgt.simulate(eqs, grid, x0=x0, u=inputs or None, method="DOP853", rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize(("name", "kind"), CASES_AND_KINDS)
def test_the_fmu_simulates_as_the_engine(fmu: Callable[[str, str], Path], name: str, kind: str) -> None:
    path = fmu(name, kind)
    eqs = equations(name)
    span, x0, inputs = CASES[name]
    grid = np.linspace(0.0, span, 41)
    want = reference(name)
    signal = None
    if inputs:
        signal = np.array([(0.0, *inputs.values()), (span, *inputs.values())],
                          dtype=[("time", float), *((n, float) for n in inputs)])
    got = fmpy.simulate_fmu(str(path), start_time=0.0, stop_time=span, output_interval=span / 40,
                            step_size=span / 40 if kind == "cs" else None, solver="CVode",
                            relative_tolerance=1e-11, start_values=x0, input=signal,
                            output=[*dict.fromkeys([*eqs.outputs, *eqs.states])])
    assert np.allclose(got["time"], grid, atol=1e-12)
    for variable in (*eqs.outputs, *eqs.states):
        scale = float(np.max(np.abs(want[variable])))
        error = float(np.max(np.abs(got[variable] - want[variable]))) / scale
        assert error < 1e-6, f"{name} ({kind}) {variable}: relative error {error:.3g}"


def test_the_description_keeps_the_engine_names_and_values(fmu: Callable[[str, str], Path]) -> None:
    path = fmu("tilt_mechanism", "me")
    eqs = equations("tilt_mechanism")
    with zipfile.ZipFile(path) as archive:
        root = ET.fromstring(archive.read("modelDescription.xml"))
    variables = {v.get("name"): v for v in root.iter("ScalarVariable")}
    assert set(variables) == {*eqs.states, *(f"der({s})" for s in eqs.states), *eqs.inputs, *eqs.outputs,
                              *(s.name for s in eqs.parameters)}
    assert root.get("description", "").startswith("Camera tilt mechanism")
    assert variables["E"].get("causality") == "input"
    assert variables["I15.f"].get("causality") == "output"
    assert variables["der(I2.p)"].find("Real").get("derivative") == str(list(variables).index("I2.p") + 1)
    for symbol, value in eqs.parameters.items():
        v = variables[symbol.name]
        assert (v.get("causality"), v.get("variability")) == ("parameter", "tunable")
        assert float(v.find("Real").get("start")) == value


def test_the_description_gives_the_units_of_the_domains(fmu: Callable[[str, str], Path]) -> None:
    path = fmu("cubic_loop", "cs")
    with zipfile.ZipFile(path) as archive:
        root = ET.fromstring(archive.read("modelDescription.xml"))
    units = {v.get("name"): v.find("Real").get("unit") for v in root.iter("ScalarVariable")}
    assert units == {"L1.p": "V s", "C1.q": "C", "der(L1.p)": "V", "der(C1.q)": "A", "E": "V", "Rn.f": "A",
                     "C1.e": "V", "L1.f": "A", "Rn.a": None, "C1": None, "L1": None, "R1": None}
    assert {u.get("name") for u in root.iter("Unit")} == {"V s", "C", "V", "A"}
    assert "(C: L1_p)" in next(v for v in root.iter("ScalarVariable") if v.get("name") == "L1.p").get("description")


@pytest.mark.parametrize("kind", ["me", "cs"])
def test_a_tuned_parameter_changes_the_simulation(fmu: Callable[[str, str], Path], kind: str) -> None:
    path = fmu("pendulum", kind)
    eqs = equations("pendulum")
    grid = np.linspace(0.0, 1.0, 21)
    want = bgt.simulate(eqs, grid, x0={"theta": 0.5}, parameters={"g": 1.62}, method="DOP853", rtol=1e-12,
                        atol=1e-14)
    got = fmpy.simulate_fmu(str(path), stop_time=1.0, output_interval=0.05, step_size=0.05 if kind == "cs" else None,
                            relative_tolerance=1e-11, start_values={"theta": 0.5, "g": 1.62}, output=["theta"])
    assert np.max(np.abs(got["theta"] - want["theta"])) < 1e-6
