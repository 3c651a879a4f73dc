"""A kind written in this one file with ``register_kind`` works everywhere, because the table carries it all.

The kind ``Cmu`` is a storage whose co-energy is a chemical potential of its
amount ``q``: ``mu = RT*log(K*q)``, with the constants ``RT`` and ``K`` given
by each element in ``params``. Its law is not defined at ``q = 0``, so the
kind states where its stored energy is zero: ``q = 1/K``, where ``mu = 0``.

The circuit: an effort source ``E`` (input ``u``), a linear resistor ``R1``
and one ``Cmu`` element ``A`` on a 1-junction (common flow ``dq/dt``). By hand
(the efforts round the junction sum to zero, ``u = R1 dq/dt + mu``):

    dq/dt = (u - RT log(K q)) / R1
    equilibrium at u = E:  q* = exp(E/RT) / K
    A = d(dq/dt)/dq at q* = -RT / (R1 q*),  B = 1/R1
    H(q) = integral of RT log(K s) ds from 1/K to q = RT (q log(K q) - q) + RT/K,  dH/dq = mu
    dq/dt = -(1/R1) mu + (1/R1) u:  J = 0, R = 1/R1, G = 1/R1 (the output G mu is the source's flow E.f)

with RT = 2.5, K = 3, R1 = 2 and E = 1: q* = exp(0.4)/3.
"""

from __future__ import annotations

import ctypes
import math
import re
import shutil
import subprocess
import zipfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from helpers import module_from_file

import bondgraph as bgt
from bondgraph import BondGraph, ModelError, ParameterError
from bondgraph.elements import (
    KINDS,
    CausalRule,
    ElementKind,
    JunctionLaw,
    StorageLaw,
    ValueRule,
    register_kind,
    unregister_kind,
)

RT, K, R1, E = 2.5, 3.0, 2.0, 1.0
Q_STAR = math.exp(E / RT) / K
KIND = "Cmu"


def rate(q: float, u: float = E) -> float:
    """dq/dt by hand."""
    return (u - RT * math.log(K * q)) / R1


def energy(q: float) -> float:
    """H(q) by hand, zero at q = 1/K."""
    return RT * (q * math.log(K * q) - q) + RT / K


@pytest.fixture(scope="module")
def kind() -> Iterator[ElementKind]:
    registered = register_kind(ElementKind(
        KIND, 1, CausalRule.STORAGE, StorageLaw("q", "e"), "chemical potential store, mu = RT*log(K*q)",
        fields=frozenset({"law"}), energy="q", coenergy="e", law_arguments={"law": "q"},
        default_laws={"law": "RT*log(K*q)"},
        energy_reference="1/K",
    ))
    yield registered
    unregister_kind(KIND)


def cell() -> BondGraph:
    bg = BondGraph("cell").add("E", "Se", input="u").add("j", "1").add("R1", "R", value=R1)
    bg.add("A", KIND, params={"RT": RT, "K": K})
    for tail, head in [("E", "j"), ("j", "R1"), ("j", "A")]:
        bg.connect(tail, head)
    return bg


@pytest.fixture(scope="module")
def eqs(kind: ElementKind) -> bgt.StateEquations:
    return bgt.derive_equations(cell())


POINTS = (0.2, Q_STAR, 1.5)


def test_a_storage_kind_takes_its_variables_from_its_law_and_its_admissible_values_from_its_rule(
    linear_kind: str,
) -> None:
    assert (KINDS[linear_kind].energy, KINDS[linear_kind].coenergy) == ("q", "e")
    assert KINDS[linear_kind].state_name("C1") == "C1.q"
    assert KINDS[linear_kind].admissible is KINDS["C"].admissible  # positive, as a C's


def test_causality_and_the_symbolic_derivation(eqs: bgt.StateEquations) -> None:
    causality = bgt.assign_causality(eqs.model)
    assert causality.integral == ("A",) and causality.dependent == () and causality.stroke == eqs.causality.stroke
    assert eqs.states == ("A.q",) and eqs.inputs == ("u",)
    model = eqs.numeric()
    for q in POINTS:
        assert model.rhs(0.0, np.array([q]), np.array([E]))[0] == pytest.approx(rate(q), rel=1e-13, abs=1e-15)


def test_linearize_at_the_equilibrium(eqs: bgt.StateEquations) -> None:
    assert rate(Q_STAR) == pytest.approx(0.0, abs=1e-15)
    lin = eqs.linearize(at={"A.q": Q_STAR, "u": E})
    np.testing.assert_allclose(lin.A, [[-RT / (R1 * Q_STAR)]], rtol=1e-13)
    np.testing.assert_allclose(lin.B, [[1.0 / R1]], rtol=1e-13)
    found = bgt.find_equilibrium(eqs, {"u": E}, guess=[1.0])
    assert found["A.q"] == pytest.approx(Q_STAR, rel=1e-10)


def test_the_sparse_derivation_refuses_the_law_by_name(eqs: bgt.StateEquations) -> None:
    """The sparse path is for linear models: the kind's law is refused as such, not with a crash."""
    with pytest.raises(ModelError, match=r"element 'A' has a nonlinear law.*derive_equations\(\.\.\.\)\.linearize"):
        bgt.sparse_linearize(eqs.model)


def test_the_port_hamiltonian_energy_is_finite_and_its_gradient_is_the_law(eqs: bgt.StateEquations) -> None:
    form = eqs.port_hamiltonian()
    (q,) = form.state_symbols
    values = {s: v for s, v in form.parameters.items()}
    for at in POINTS:
        point = {**values, q: at}
        assert float(form.H.subs(point)) == pytest.approx(energy(at), rel=1e-13)
        assert float(form.grad_H[0].subs(point)) == pytest.approx(RT * math.log(K * at), rel=1e-13, abs=1e-15)
    assert float(form.H.subs({**values, q: 1.0 / K})) == pytest.approx(0.0, abs=1e-15)
    assert float(form.J[0, 0]) == 0.0
    assert float(form.R[0, 0].subs(values)) == pytest.approx(1.0 / R1)
    assert float(form.G[0, 0].subs(values)) == pytest.approx(1.0 / R1)
    assert form.outputs == ("E.f",)


def test_two_elements_of_the_kind_with_the_same_constants(kind: ElementKind) -> None:
    """A and B in series share the flow: dq_A/dt = dq_B/dt = (u - RT log(K q_A) - RT log(K q_B)) / R1."""
    bg = cell().add("B", KIND, params={"RT": RT, "K": K})
    bg.connect("j", "B")
    eqs = bgt.derive_equations(bg)
    assert eqs.states == ("A.q", "B.q")
    for qa, qb in ((0.2, 0.9), (Q_STAR, 1.4)):
        both = (E - RT * math.log(K * qa) - RT * math.log(K * qb)) / R1
        np.testing.assert_allclose(eqs.numeric().rhs(0.0, np.array([qa, qb]), np.array([E])), [both, both],
                                   rtol=1e-13)
    form = eqs.port_hamiltonian()
    point = {**form.parameters, **dict(zip(form.state_symbols, (0.3, 0.8)))}
    assert float(form.H.subs(point)) == pytest.approx(energy(0.3) + energy(0.8), rel=1e-13)


K_B = 5.0  # B's own K, beside A's K = 3


def energy_of(q: float, k: float) -> float:
    """H(q) by hand for an element whose constant is ``k``, zero at q = 1/k."""
    return RT * (q * math.log(k * q) - q) + RT / k


def test_two_elements_of_the_kind_with_different_constants_coexist(kind: ElementKind, tmp_path: Path) -> None:
    """A has K = 3 and B has K = 5: each law reads its own K, in every form the model takes.

    In series they share the flow: dq_A/dt = dq_B/dt = (u - RT log(3 q_A) - RT log(5 q_B)) / R1, and
    H = H_A(q_A) + H_B(q_B), each zero at its own reference 1/K.
    """
    bg = cell().add("B", KIND, params={"RT": RT, "K": K_B})
    bg.connect("j", "B")
    eqs = bgt.derive_equations(bg)
    assert {"A.K", "B.K"} <= {str(s) for s in eqs.parameters}
    assert "K_{A}" in eqs.latex() and "K_{B}" in eqs.latex()

    def both(qa: float, qb: float) -> float:
        return (E - RT * math.log(K * qa) - RT * math.log(K_B * qb)) / R1

    points = ((0.2, 0.9), (Q_STAR, 1.4))
    again = bgt.derive_equations(bgt.loads(bgt.dumps(bg))).numeric()
    (path,) = bgt.export_code(eqs, tmp_path / "pair.py")
    exported = module_from_file(path, "pair_export")
    for qa, qb in points:
        expected = [both(qa, qb), both(qa, qb)]
        np.testing.assert_allclose(eqs.numeric().rhs(0.0, np.array([qa, qb]), np.array([E])), expected, rtol=1e-13)
        np.testing.assert_allclose(again.rhs(0.0, np.array([qa, qb]), np.array([E])), expected, rtol=1e-13)
        np.testing.assert_allclose(exported.rhs(0.0, [qa, qb], [E]), expected, rtol=1e-13)
    form = eqs.port_hamiltonian()
    point = {**form.parameters, **dict(zip(form.state_symbols, (0.3, 0.8)))}
    assert float(form.H.subs(point)) == pytest.approx(energy_of(0.3, K) + energy_of(0.8, K_B), rel=1e-13)
    zero = {**form.parameters, **dict(zip(form.state_symbols, (1.0 / K, 1.0 / K_B)))}
    assert float(form.H.subs(zero)) == pytest.approx(0.0, abs=1e-15)

def test_a_written_law_outside_its_domain_at_zero_is_refused_not_nan() -> None:
    """A plain C given the same law has its energy referred to q = 0, where log is not finite: refused, named."""
    bg = BondGraph("plain").add("E", "Se", input="u").add("j", "1").add("R1", "R", value=R1)
    bg.add("A", "C", law="RT*log(K*q)", params={"RT": RT, "K": K})
    for tail, head in [("E", "j"), ("j", "R1"), ("j", "A")]:
        bg.connect(tail, head)
    with pytest.raises(ModelError, match=r"element 'A' \(C\): its law 'RT\*log\(K\*q\)' is not finite at the "
                                         r"reference q = 0 of its stored energy"):
        bgt.derive_equations(bg).port_hamiltonian()


def test_dump_and_load_keep_the_element(eqs: bgt.StateEquations) -> None:
    text = bgt.dumps(eqs.model)
    assert f'type: "{KIND}"' in text
    again = bgt.loads(text)
    assert again.element("A") == eqs.model.element("A")
    model = bgt.derive_equations(again).numeric()
    assert model.rhs(0.0, np.array([0.7]), np.array([E]))[0] == pytest.approx(rate(0.7), rel=1e-13)


def test_the_drawing_shows_the_element_and_its_law(eqs: bgt.StateEquations, tmp_path: Path) -> None:
    from bondgraph.render.layout import drawing_geometry, value_text

    geometry = drawing_geometry(eqs.model, show_values=True)
    assert geometry.element("A").label == f"{KIND}:A"
    assert geometry.derivative == () and geometry.causality is not None
    assert value_text(eqs.model.element("A")) == "e(q) = RT*log(K*q); RT = 2.5, K = 3.0"
    figure = bgt.draw(eqs.model, path=tmp_path / "cell.svg")
    assert (tmp_path / "cell.svg").read_text().lstrip().startswith("<?xml")
    import matplotlib.pyplot as plt

    plt.close(figure)


GCC = shutil.which("gcc") or shutil.which("cc")


@pytest.mark.skipif(GCC is None, reason="no C compiler on this machine")
def test_the_c_export_compiles_and_computes_the_rate(eqs: bgt.StateEquations, tmp_path: Path) -> None:
    _header, source = bgt.export_code(eqs, tmp_path / "cell.c")
    library = tmp_path / "cell.so"
    subprocess.run([GCC, "-std=c99", "-Wall", "-Werror", "-O2", "-shared", "-fPIC", "-o", str(library),
                    str(source), "-lm"], check=True, capture_output=True)
    lib = ctypes.CDLL(str(library))
    defaults = np.ctypeslib.as_array((ctypes.c_double * len(eqs.parameters)).in_dll(lib, "cell_parameter_defaults"))
    function = lib.cell_rhs
    pointer = np.ctypeslib.ndpointer(dtype=np.float64, flags="C_CONTIGUOUS")
    function.restype = ctypes.c_int
    function.argtypes = [ctypes.c_double, pointer, pointer, pointer, pointer]
    for q in POINTS:
        out = np.zeros(1)
        assert function(0.0, np.array([q]), np.array([E]), np.ascontiguousarray(defaults), out) == 0
        assert out[0] == pytest.approx(rate(q), rel=1e-13, abs=1e-15)


def test_the_python_export_imports_and_computes_the_rate(eqs: bgt.StateEquations, tmp_path: Path) -> None:
    (path,) = bgt.export_code(eqs, tmp_path / "cell.py")
    module = module_from_file(path, "cell_export")
    assert module.STATES == ("A.q",)
    for q in POINTS:
        assert module.rhs(0.0, [q], [E])[0] == pytest.approx(rate(q), rel=1e-13, abs=1e-15)


def test_the_modelica_export_writes_the_rate(eqs: bgt.StateEquations, tmp_path: Path) -> None:
    """The text's own expression, read back with Python's arithmetic, is the rate by hand."""
    (path,) = bgt.export_code(eqs, tmp_path / "cell.mo")
    text = path.read_text()
    declared = dict(re.findall(r"parameter Real (\w+) = ([^ ]+) ", text))
    (expression,) = re.findall(r"der\(A_q\) = (.*);", text)
    for q in POINTS:
        names = {**{k: float(v) for k, v in declared.items()}, "A_q": q, "u": E, "log": math.log}
        assert eval(expression.replace("^", "**"), {"__builtins__": {}}, names) == pytest.approx(rate(q), rel=1e-13,
                                                                                                 abs=1e-15)


@pytest.mark.skipif(GCC is None, reason="no C compiler on this machine")
def test_the_fmu_settles_at_the_equilibrium(eqs: bgt.StateEquations, tmp_path: Path) -> None:
    fmpy = pytest.importorskip("fmpy", reason="fmpy (the test extra) simulates the FMUs")
    (path,) = bgt.export_code(eqs, tmp_path / "cell.fmu", kind="me")
    with zipfile.ZipFile(path) as archive:
        assert "modelDescription.xml" in archive.namelist()
    signal = np.array([(0.0, E), (10.0, E)], dtype=[("time", float), ("u", float)])
    got = fmpy.simulate_fmu(str(path), start_time=0.0, stop_time=10.0, output_interval=0.5, solver="CVode",
                            relative_tolerance=1e-10, start_values={"A.q": 0.2}, input=signal, output=["A.q"])
    assert got["A.q"][0] == pytest.approx(0.2)
    assert got["A.q"][-1] == pytest.approx(Q_STAR, rel=1e-7)  # 25 time constants R1 q*/RT after the start


# -- each field of the table, and the consumers that read it -------------------------------------------------------
class LinearStorage(StorageLaw):
    """A storage law of its own class: the consumers read what the kind states, not the class."""


@pytest.fixture
def linear_kind() -> Iterator[str]:
    register_kind(ElementKind("Clin", 1, CausalRule.STORAGE, LinearStorage("q", "e"), "linear C of its own law"))
    yield "Clin"
    unregister_kind("Clin")


def series(storage: str, value: Any = 0.5) -> BondGraph:
    bg = BondGraph("rc").add("E", "Se", input="u").add("j", "1").add("R1", "R", value=R1)
    bg.add("C1", storage, value=value)
    for tail, head in [("E", "j"), ("j", "R1"), ("j", "C1")]:
        bg.connect(tail, head)
    return bg


def test_a_storage_law_of_its_own_class_writes_its_sparse_rows(linear_kind: str) -> None:
    """dq/dt = (u - q/C)/R: A = -1/(R C), B = 1/R (it crashed the sparse junction structure with a bare ValueError)."""
    system = bgt.sparse_linearize(series(linear_kind), outputs=["C1.e"], dense=True)
    np.testing.assert_allclose(system.A, [[-1.0 / (R1 * 0.5)]], rtol=1e-15)
    np.testing.assert_allclose(system.B, [[1.0 / R1]], rtol=1e-15)
    np.testing.assert_allclose(system.C, [[1.0 / 0.5]], rtol=1e-15)
    coenergy = bgt.sparse_linearize(series(linear_kind), coordinates="coenergy", dense=True)
    assert coenergy.states == ("C1.e",)
    np.testing.assert_allclose(coenergy.A, [[-1.0 / (R1 * 0.5)]], rtol=1e-15)
    np.testing.assert_allclose(coenergy.B, [[1.0 / (R1 * 0.5)]], rtol=1e-15)


def test_a_kind_states_which_values_it_admits_and_every_consumer_reads_it() -> None:
    """A capacitance that must exceed 1e-3: refused alike by the numeric model, the sparse path and a sweep."""
    rule = ValueRule(lambda v: v > 1e-3, "a capacitance above 1e-3", " (a smaller one is a short circuit here)")
    register_kind(ElementKind("Cmin", 1, CausalRule.STORAGE, StorageLaw("q", "e"), "bounded C", admissible=rule))
    try:
        message = r"element 'C1' \(Cmin\): expected a capacitance above 1e-3, found 0.0005 \(a smaller one"
        with pytest.raises(ParameterError, match=message):
            bgt.sparse_linearize(series("Cmin", 5e-4))
        with pytest.raises(ParameterError, match=message):
            bgt.derive_equations(series("Cmin", 5e-4)).numeric()
        eqs = bgt.derive_equations(series("Cmin", "c").set_parameter("c", 1.0))
        with pytest.raises(ParameterError, match=r"1 give element 'C1' such a value \(element 'C1' \(Cmin\): "
                                                 r"expected a capacitance above 1e-3, found 0.0005"):
            bgt.sweep(eqs, {"c": [1.0, 5e-4]}, t=[0.0, 0.1], u={"u": 1.0})
        np.testing.assert_allclose(bgt.sparse_linearize(series("Cmin", 2e-3), dense=True).A, [[-1.0 / (R1 * 2e-3)]])
    finally:
        unregister_kind("Cmin")


def test_a_source_kind_that_restricts_its_value_is_checked_like_a_storage() -> None:
    """A supply whose voltage must be positive: the numeric model refuses -3 V by the kind's words."""
    from bondgraph.elements import SourceLaw

    rule = ValueRule(lambda v: v > 0.0, "a positive supply voltage")
    register_kind(ElementKind("Vs", 1, CausalRule.EFFORT_SOURCE, SourceLaw(), "supply", frozenset({"value"}),
                              admissible=rule))
    try:
        def supplied(volts: str) -> BondGraph:
            bg = BondGraph("supply").add("V", "Vs", value=volts).add("j", "1").add("R1", "R", value=R1)
            bg.add("C1", "C", value=0.5).set_parameter("v0", 3.0)
            for tail, head in [("V", "j"), ("j", "R1"), ("j", "C1")]:
                bg.connect(tail, head)
            return bg

        model = bgt.derive_equations(supplied("v0")).numeric()
        assert model.rhs(0.0, np.array([0.5]))[0] == pytest.approx((3.0 - 0.5 / 0.5) / R1)  # (v0 - q/C)/R
        with pytest.raises(ParameterError, match=r"element 'V' \(Vs\): expected a positive supply voltage, found -3"):
            bgt.derive_equations(supplied("v0")).numeric(parameters={"v0": -3.0})
    finally:
        unregister_kind("Vs")


@dataclass(frozen=True)
class CommonFlow:
    """A 1-junction's law of a class of its own (not a JunctionLaw): the causal rule says what it is."""

    common: str = "f"

    def rule(self, element: Any, target: Any, ports: Any, ctx: Any) -> Any:
        return JunctionLaw("f").rule(element, target, ports, ctx)


def test_a_junction_takes_the_causal_code_of_its_rule() -> None:
    """A series R, L, C on a 1-junction kind of its own law: the causality and equations of the built-in 1."""
    register_kind(ElementKind("S1", None, CausalRule.ONE_JUNCTION, CommonFlow(), "series junction", frozenset()))
    try:
        def rlc(junction: str) -> BondGraph:
            bg = BondGraph("rlc").add("E", "Se", input="u").add("j", junction).add("R1", "R", value=R1)
            bg.add("L1", "I", value=0.25).add("C1", "C", value=0.5)
            for tail, head in [("E", "j"), ("j", "R1"), ("j", "L1"), ("j", "C1")]:
                bg.connect(tail, head)
            return bg

        assert KINDS["S1"].common == "f"
        mine, built_in = bgt.assign_causality(rlc("S1")), bgt.assign_causality(rlc("1"))
        # L1 (integral) sets the common flow; every other element sets its effort, the junction L1's
        assert dict(mine.effort_setter) == {1: "E", 2: "R1", 3: "j", 4: "C1"} == dict(built_in.effort_setter)
        # by hand: dp/dt = u - R p/L - q/C, dq/dt = p/L
        lin = bgt.derive_equations(rlc("S1")).linearize()
        np.testing.assert_allclose(lin.A, [[-R1 / 0.25, -1 / 0.5], [1 / 0.25, 0.0]], rtol=1e-15)
    finally:
        unregister_kind("S1")


@pytest.mark.parametrize(
    ("kind", "message"),
    [
        (ElementKind("Xs", 2, CausalRule.STORAGE, StorageLaw("q", "e"), "two-port storage"),
         r"a kind of rule 'storage' expected 1 ports, found 2"),
        (ElementKind("Xj", 1, CausalRule.ZERO_JUNCTION, JunctionLaw("e"), "one-port junction", frozenset()),
         r"a kind of rule '0-junction' expected None \(junction\) ports, found 1"),
        (ElementKind("Xc", 1, CausalRule.STORAGE, JunctionLaw("e"), "storage of a junction's law"),
         r"a storage expected a StorageLaw, found JunctionLaw"),
        (ElementKind("Xv", 1, CausalRule.STORAGE, StorageLaw("q", "e"), "mislabelled", energy="p", coenergy="f"),
         r"expected the energy and co-energy variables of its law \('q', 'e'\), found \('p', 'f'\)"),
        (ElementKind("Xk", None, CausalRule.ONE_JUNCTION, JunctionLaw("e"), "wrong common", frozenset()),
         r"a 1-junction expected a law of common variable 'f', found 'e'"),
        (ElementKind("Xr", 1, CausalRule.STORAGE, StorageLaw("q", "e"), "no reference", energy_reference=" "),
         r"energy_reference expected an expression as text, found ' '"),
    ],
)
def test_a_kind_whose_table_row_contradicts_itself_is_refused(kind: ElementKind, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        register_kind(kind)
    assert kind.name not in KINDS
