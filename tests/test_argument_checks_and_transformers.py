"""Findings of the second reliability round that belong to no single stage.

Each test states the finding it guards against; the expected values are
worked by hand from the physics.
"""

from __future__ import annotations

import numpy as np
import pytest

import bondgraph as bgt


@pytest.mark.slow
def test_radau_with_the_default_tolerance_finishes_a_long_run() -> None:
    # Radau on the bundled series RLC for 300 s with u = 1 V used to run for minutes: the default
    # atol of L1.p was 1e-17. Now the step count stays proportional to the span.
    eqs = bgt.derive_equations(bgt.load_model("rlc_series"))
    result = bgt.simulate(eqs, 300.0, u={"u_V": 1.0}, method="Radau")
    assert result.success and result.method == "Radau"
    assert result.stats["steps"] < 5000
    # by hand: at rest the capacitor holds the source voltage, q = C u = 0.1 C, no current
    assert result["C1.q"][-1] == pytest.approx(0.1, abs=1e-6)
    assert result["L1.f"][-1] == pytest.approx(0.0, abs=1e-6)


def test_a_dependent_storage_behind_a_transformer_keeps_its_reflected_mass() -> None:
    # Two inertias tied by a TF of modulus n: J2's flow is n f1, so it is dependent and reflects
    # n**2 J2 onto J1. Driven by an effort u through R: p1' = (u - R f1) / (1 + n**2 J2 / J1).
    J1, J2, n, R = 0.5, 2.0, 3.0, 4.0
    bg = bgt.BondGraph("tied").add("V", "Se", input="u").add("A", "1").add("R", "R", value=R)
    bg.add("J1", "I", value=J1).add("T", "TF", modulus=n).add("B", "1").add("J2", "I", value=J2)
    for tail, head in [("V", "A"), ("A", "R"), ("A", "J1"), ("A", "T"), ("T", "B"), ("B", "J2")]:
        bg.connect(tail, head)
    eqs = bgt.derive_equations(bg)
    lin = eqs.linearize()
    mass = 1 + n**2 * J2 / J1
    np.testing.assert_allclose(lin.A, [[-R / J1 / mass]], rtol=1e-12)
    np.testing.assert_allclose(lin.B, [[1 / mass]], rtol=1e-12)
    assert eqs.mass_matrix is not None and eqs.mass_matrix.shape == (1, 1)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda bg: bgt.derive_equations(None), r"derive_equations: expected a BondGraph .* found None"),
        (lambda bg: bgt.derive_equations(bg, outputs="L1.f"),
         r"outputs: expected a sequence of names \(strings\), found str"),
        (lambda bg: bgt.derive_equations(bg, outputs=[None]), r"outputs: expected names \(strings\), found None among"),
        (lambda bg: bgt.derive_equations(bg, prefer=["R1"]),
         r"prefer: expected storage elements .*\(C1, L1\), found 'R1'"),
        (lambda bg: bgt.derive_equations(bg, causality=3), r"causality: expected a Causality"),
        (lambda bg: bgt.assign_causality("rlc.yaml"), r"assign_causality: expected a BondGraph"),
        (lambda bg: bgt.assign_causality(bg, prefer="L1"), r"prefer: expected a sequence of names"),
        (lambda bg: bgt.assign_causality(bg, fixed=["R1"]), r"fixed: expected a mapping"),
    ],
)
def test_derivation_arguments_are_checked_by_name(call, message: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(bgt.ModelError, match=message):
        call(bgt.load_model("rlc_series"))


def test_an_inverted_linear_law_keeps_its_slope_at_zero() -> None:
    # e = k f used the other way is f = e / k; written as the odd extension sign(e)|e|/k its
    # derivative at e = 0 came out as 0, so A was 0 instead of -1/(k C) = -5
    bg = bgt.BondGraph("inverted").add("V", "Se", input="u").add("J", "1")
    bg.add("R", "R", law="k*f", params={"k": 2.0}).add("C", "C", value=0.1)
    for tail, head in [("V", "J"), ("J", "R"), ("J", "C")]:
        bg.connect(tail, head)
    lin = bgt.derive_equations(bg).linearize()
    np.testing.assert_allclose(lin.A, [[-5.0]], rtol=1e-12)
    np.testing.assert_allclose(lin.B, [[0.5]], rtol=1e-12)


def _local_law_model(shared: dict | None = None, **locals_: dict) -> bgt.BondGraph:
    bg = bgt.BondGraph("locals", parameters=shared or {}).add("V", "Se", input="u").add("J", "1")
    bg.add("C", "C", value=0.1)
    for name, params in locals_.items():
        bg.add(name, "R", law="k*f", params=params)
        bg.connect("J", name)
    for tail, head in [("V", "J"), ("J", "C")]:
        bg.connect(tail, head)
    return bg


@pytest.mark.parametrize(
    ("shared", "locals_", "message"),
    [
        (None, {"R": {"k": 2.0, "C": 5.0}}, r"local parameter 'C' has the name of element 'C'"),
    ],
)
def test_a_local_parameter_named_like_an_element_with_a_number_is_refused(shared, locals_, message: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(bgt.ModelError, match=message):
        bgt.derive_equations(_local_law_model(shared, **locals_))


def test_local_parameters_equal_to_the_shared_one_give_its_equations() -> None:
    # two resistors k f in series on the 1-junction: e = 2 k f, so f = (u - q/C) / (2 k)
    lin = bgt.derive_equations(_local_law_model({"k": 3.0}, R={"k": 3.0}, R2={"k": 3.0})).linearize()
    np.testing.assert_allclose(lin.A, [[-1.0 / (2 * 3.0 * 0.1)]], rtol=1e-12)


@pytest.mark.parametrize(
    ("call", "error", "message"),
    [
        (lambda: bgt.dumps(None), bgt.ModelError, r"dumps: expected a BondGraph"),
        (lambda: bgt.load(None), bgt.ModelFileError, r"expected a file path"),
        (lambda: bgt.load_model("x" * 5000), bgt.ModelFileError, r"no bundled model .*expected one of"),
        (lambda: bgt.draw(None), bgt.ModelError, r"draw: expected a BondGraph"),
        (lambda: bgt.symbolic_transfer_function(None), bgt.ModelError, r"eqs: expected StateEquations"),
        (lambda: bgt.derive_equations(bgt.load_model("rlc_series"), coordinates=[1]), bgt.ModelError,
         r"coordinates: expected 'energy' or 'coenergy'"),
        (lambda: bgt.assign_causality(bgt.load_model("rlc_series"), fixed={1: 2}), bgt.ModelError,
         r"fixed: expected a mapping of element names to 'e' or 'f'"),
    ],
)
def test_io_render_and_analysis_entry_points_check_what_they_are_given(call, error, message: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(error, match=message):
        call()


def _transformer_model(modulus: object, capacitance: object = 1.0, **shared: float) -> bgt.BondGraph:
    bg = bgt.BondGraph("tf", parameters=shared).add("V", "Se", input="u").add("J", "1")
    bg.add("L", "I", value=1.0).add("T", "TF", modulus=modulus).add("K", "1")
    bg.add("R", "R", value=2.0).add("C", "C", value=capacitance)
    for tail, head in [("V", "J"), ("J", "L"), ("J", "T"), ("T", "K"), ("K", "R"), ("K", "C")]:
        bg.connect(tail, head)
    return bg


@pytest.mark.parametrize(
    ("model", "message"),
    [
        (lambda: _transformer_model(0.0), r"element 'T' \(TF\): expected a nonzero modulus, found 0"),
        (lambda: _transformer_model("m", m=0.0), r"element 'T' \(TF\): expected a nonzero modulus, found 0"),
        (lambda: _transformer_model(2.0, "1/k", k=0.0), r"element 'C' \(C\): its value '1/k' is not a finite"),
        (lambda: _transformer_model("sqrt(k)", k=-1.0),
         r"element 'T' \(TF\): its value 'sqrt\(k\)' is not a finite number"),
    ],
)
def test_a_zero_modulus_or_a_storage_without_a_value_is_named(model, message: str) -> None:  # type: ignore[no-untyped-def]
    # a zero modulus used to give A = 0 silently (the transformer cuts the graph), and a storage
    # of 1/0 was reported as "a loop gain of exactly 1"
    with pytest.raises(bgt.ParameterError, match=message):
        bgt.derive_equations(model()).linearize()


def test_a_transformer_modulus_gives_the_reflected_equations() -> None:
    # p' = u - m e2, e2 = R m p / L + q / C; q' = m p / L  (L = C = 1, R = 2, m = 2)
    lin = bgt.derive_equations(_transformer_model(2.0)).linearize()
    np.testing.assert_allclose(lin.A, [[-8.0, -2.0], [2.0, 0.0]], rtol=1e-12)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda bg: bgt.sparse_linearize(None), r"sparse_linearize: expected a BondGraph"),
        (lambda bg: bgt.sparse_linearize(bg, outputs=[None]), r"outputs: expected names \(strings\)"),
        (lambda bg: bgt.sparse_linearize(bg, dense="yes"), r"dense: expected True or False"),
    ],
)
def test_sparse_linearize_checks_its_arguments(call, message: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(bgt.ModelError, match=message):
        call(bgt.load_model("rlc_series"))
