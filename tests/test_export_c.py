"""Standalone C: compiled with the machine's compiler, called through ctypes, compared with the numeric model."""

from __future__ import annotations

import ctypes
import functools
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import bondgraph as bgt

GCC = shutil.which("gcc") or shutil.which("cc")
pytestmark = pytest.mark.skipif(GCC is None, reason="no C compiler on this machine")


def loop_model() -> bgt.BondGraph:
    """A voltage source, an inductor and a capacitor, discharged through a linear resistor in series with a
    cubic one: q/C = R1 i + a i^3 is a nonlinear algebraic loop, solved by Newton inside every evaluation."""
    bg = bgt.BondGraph("cubic_loop", description="An RLC circuit whose resistor has a cubic law in series")
    bg.add("E", "Se", input="E", domain="electrical").add("J1", "1")
    bg.add("L1", "I", value=0.5, domain="electrical").add("J0", "0")
    bg.add("C1", "C", value=1.0, domain="electrical").add("J2", "1")
    bg.add("R1", "R", value=1.0, domain="electrical").add("Rn", "R", law="a*f**3", params={"a": 1.0},
                                                           domain="electrical")
    for tail, head in [("E", "J1"), ("J1", "L1"), ("J1", "J0"), ("J0", "C1"), ("J0", "J2"), ("J2", "R1"),
                       ("J2", "Rn")]:
        bg.connect(tail, head)
    return bg


@functools.cache
def equations(name: str) -> bgt.StateEquations:
    """The state equations of a bundled model or of the loop model, derived once (they are immutable)."""
    if name == "cubic_loop":
        eqs = bgt.derive_equations(loop_model(), outputs=["Rn.f", "C1.e", "L1.f"])
        assert eqs.algebraic, "the test model must keep an implicit loop"
        return eqs
    return bgt.derive_equations(bgt.load_model(name))


MODELS = ("tilt_mechanism", "pendulum", "cubic_loop")

#: The scale of each state at the random points.
SCALES = {"tilt_mechanism": [1e-3, 1e-6, 1e-3], "pendulum": [2.0, 2.0], "cubic_loop": [1.0, 3.0]}


class Compiled:
    """The exported C of a model, compiled into a shared library and called through ctypes."""

    def __init__(self, eqs: bgt.StateEquations, folder: Path) -> None:
        self.eqs = eqs
        header, source = bgt.export_code(eqs, folder / "model.c")
        self.header, self.source = header.read_text(), source.read_text()
        library = folder / "model.so"
        subprocess.run([GCC, "-std=c99", "-pedantic", "-Wall", "-Wextra", "-Werror", "-O2", "-shared", "-fPIC",
                        "-o", str(library), str(source), "-lm"], check=True, capture_output=True)
        self.lib = ctypes.CDLL(str(library))
        prefix = eqs.model.name
        self.n, self.m, self.ny = len(eqs.states), len(eqs.inputs), len(eqs.outputs)
        self.np = len(eqs.parameters)
        self.defaults = np.ctypeslib.as_array((ctypes.c_double * max(self.np, 1)).in_dll(
            self.lib, f"{prefix}_parameter_defaults"))[: self.np].copy()
        self.functions = {what: getattr(self.lib, f"{prefix}_{what}") for what in
                          ("rhs", "outputs", "jacobian", "solve_loops")}
        pointer = np.ctypeslib.ndpointer(dtype=np.float64, flags="C_CONTIGUOUS")
        for function in self.functions.values():
            function.restype = ctypes.c_int
            function.argtypes = [ctypes.c_double, pointer, pointer, pointer, pointer]

    def call(self, what: str, t: float, x: np.ndarray, u: np.ndarray, p: np.ndarray | None = None
             ) -> tuple[int, np.ndarray]:
        size = {"rhs": self.n, "outputs": self.ny, "jacobian": self.n * self.n,
                "solve_loops": len(self.eqs.algebraic)}[what]
        out = np.zeros(max(size, 1))
        params = self.defaults if p is None else p
        code = self.functions[what](t, np.ascontiguousarray(x, dtype=float),
                                    np.ascontiguousarray(u if len(u) else np.zeros(1), dtype=float),
                                    np.ascontiguousarray(params if len(params) else np.zeros(1), dtype=float), out)
        return code, out[:size]


@pytest.fixture(scope="module", params=[pytest.param(n, marks=[pytest.mark.slow] if n == "cubic_loop" else [])
                                         for n in MODELS])
def compiled(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Compiled:
    return Compiled(equations(request.param), tmp_path_factory.mktemp(request.param))


def points(compiled: Compiled, count: int = 25, seed: int = 7):
    rng = np.random.default_rng(seed)
    scales = np.array(SCALES[compiled.eqs.model.name])
    for _ in range(count):
        yield (float(rng.uniform(0, 2)), rng.normal(size=compiled.n) * scales, rng.normal(size=compiled.m))


def close(got: np.ndarray, want: np.ndarray, rtol: float = 1e-12) -> float:
    """The largest error relative to the largest value (asserted below ``rtol``)."""
    scale = max(float(np.max(np.abs(want), initial=0.0)), 1e-300)
    error = float(np.max(np.abs(np.asarray(got) - np.asarray(want)), initial=0.0)) / scale
    assert error <= rtol, f"relative error {error:.3g}: {got} != {want}"
    return error


def test_rhs_outputs_and_jacobian_match_the_numeric_model(compiled: Compiled) -> None:
    model = compiled.eqs.numeric()
    for t, x, u in points(compiled):
        arguments = (t, x, u if compiled.m else None)
        for what, want in (("rhs", model.rhs(*arguments)), ("outputs", model.output(*arguments)),
                           ("jacobian", model.jacobian(*arguments).reshape(-1))):
            code, got = compiled.call(what, t, x, u)
            assert code == 0
            close(got, want)


def test_parameters_are_tunable_at_run_time(compiled: Compiled) -> None:
    names = [s.name for s in compiled.eqs.parameters]
    changed = compiled.defaults * 1.5
    model = compiled.eqs.numeric(dict(zip(names, changed.tolist())))
    for t, x, u in points(compiled, 5, seed=11):
        code, got = compiled.call("rhs", t, x, u, changed)
        assert code == 0
        close(got, model.rhs(t, x, u if compiled.m else None))


def test_the_header_names_every_quantity_by_its_engine_name(compiled: Compiled) -> None:
    eqs = compiled.eqs
    upper = eqs.model.name.upper()
    assert f"#define {upper}_NX {len(eqs.states)}" in compiled.header
    for name in (*eqs.states, *eqs.inputs, *eqs.outputs, *(s.name for s in eqs.parameters)):
        assert f"/* {name}" in compiled.header
    assert "sympy" not in compiled.source and "#include <math.h>" in compiled.source


def test_the_loop_unknown_solves_its_residual() -> None:
    eqs = equations("cubic_loop")
    # q/C = R1 i + a i^3 with C = R1 = a = 1: at q = 2 the current is 1 (the output Rn.f)
    model = eqs.numeric()
    assert model.output(0.0, np.array([0.0, 2.0]), np.array([0.0]))[0] == pytest.approx(1.0, rel=1e-12)


def test_a_result_that_is_not_finite_gives_its_return_code(compiled: Compiled) -> None:
    zeros = np.zeros(max(compiled.np, 1))
    _, x, u = next(points(compiled, 1))
    code, _ = compiled.call("rhs", 0.0, x + 1.0, u, zeros)  # every parameter 0: the equations divide by 0
    assert code in (1, 2)


@pytest.mark.slow
def test_two_loops_and_no_inputs(tmp_path: Path) -> None:
    """A capacitor discharged through two branches, each a linear and a cubic resistor in series: two
    unknowns solved together by Newton, and a model without inputs (u may be NULL)."""
    bg = bgt.BondGraph("two_loops").add("J0", "0").add("C1", "C", value=1.0)
    bg.add("J1", "1").add("R1", "R", value=1.0).add("Rn", "R", law="a*f**3", params={"a": 1.0})
    bg.add("J3", "1").add("R3", "R", value=2.0).add("Rm", "R", law="b*f**3", params={"b": 0.5})
    for tail, head in [("J0", "C1"), ("J0", "J1"), ("J1", "R1"), ("J1", "Rn"), ("J0", "J3"), ("J3", "R3"),
                       ("J3", "Rm")]:
        bg.connect(tail, head)
    eqs = bgt.derive_equations(bg, outputs=["Rn.f", "Rm.f"])
    assert len(eqs.algebraic) == 2 and eqs.inputs == ()
    compiled = Compiled(eqs, tmp_path)
    model = eqs.numeric()
    for q in (0.5, 2.0, -3.0, 10.0):
        x = np.array([q])
        for what, want in (("rhs", model.rhs(0.0, x)), ("outputs", model.output(0.0, x)),
                           ("jacobian", model.jacobian(0.0, x).reshape(-1))):
            code, got = compiled.call(what, 0.0, x, np.zeros(0))
            assert code == 0
            close(got, want)
    code, z = compiled.call("solve_loops", 0.0, np.array([2.0]), np.zeros(0))
    assert code == 0 and z[0] == pytest.approx(1.0, rel=1e-12)  # 2 = i + i^3 at i = 1
