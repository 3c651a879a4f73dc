"""The fast paths for large models give what the ordinary paths give, to round-off.

``sparse_linearize`` takes the A, B, C, D of a model whose storages are all
integral and which has no algebraic loop from its junction structure as one
sparse system (``bondgraph/derive/structure.py``); every other model goes
through the ordered substitution. Here both are run on the same models (the
bundled ones, the benchmark generators and random graphs) and compared entry
by entry, names and order included; the ladder is also checked against its
A written out by hand. Speed must never cost correctness.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from strategies import build, fixed, graph_specs, passive_specs
from test_benchmark_models import expected_chain_a

import bondgraph.derive.sparse as sparse_path
from benchmarks.models import chain, chain_arrays, coupled_loops, mesh
from bondgraph import BondGraph, BondGraphError, derive_equations, load, sparse_linearize

MODELS = sorted((Path(__file__).resolve().parent.parent / "models").glob("*.yaml"))


def by_substitution(bg: BondGraph, **options: object):
    """``sparse_linearize`` with the junction-structure path turned off."""
    original = sparse_path._from_structure
    sparse_path._from_structure = lambda *args, **kwargs: None
    try:
        return sparse_linearize(bg, dense=True, **options)
    finally:
        sparse_path._from_structure = original


def from_structure(bg: BondGraph, **options: object):
    """``sparse_linearize`` with the junction-structure path, which must apply."""
    taken = []
    original = sparse_path._from_structure

    def spy(*args: object, **kwargs: object):
        found = original(*args, **kwargs)
        taken.append(found is not None)
        return found

    sparse_path._from_structure = spy
    try:
        system = sparse_linearize(bg, dense=True, **options)
    finally:
        sparse_path._from_structure = original
    assert taken == [True], "the junction-structure path did not apply"
    return system


def assert_same(fast, slow) -> None:
    assert (fast.states, fast.inputs, fast.outputs) == (slow.states, slow.inputs, slow.outputs)
    for key in "ABCD":
        got, want = np.asarray(getattr(fast, key)), np.asarray(getattr(slow, key))
        assert got.shape == want.shape, key
        scale = max(1.0, float(np.abs(want).max(initial=0.0)))
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-13 * scale, err_msg=key)


def all_bond_variables(bg: BondGraph) -> list[str]:
    return [f"{v}{b.number}" for b in bg.bonds for v in "ef"]


@pytest.mark.parametrize("coordinates", [pytest.param("energy", marks=pytest.mark.slow), "coenergy"])
def test_the_ladder_of_2001_storages_is_the_hand_derived_tridiagonal_a(coordinates: str) -> None:
    system = from_structure(chain_arrays(2001), coordinates=coordinates)
    a = expected_chain_a(2001)
    if coordinates == "coenergy":  # x = (p/I, q/C): A' = S^-1 A S with S the storages' parameters
        from benchmarks.models import chain_values

        values = chain_values(2001)
        scale = np.array([values[name] for name in (s.split(".")[0] for s in system.states)])
        a = a * scale[None, :] / scale[:, None]
    np.testing.assert_allclose(system.A, a, rtol=1e-13, atol=1e-15)
    b = np.zeros((2001, 1))
    b[0, 0] = 1.0
    np.testing.assert_allclose(system.B, b * (1.0 if coordinates == "energy" else 1 / 1.01), rtol=1e-14)


@pytest.mark.parametrize(
    "bg", [chain(7), chain(8), chain_arrays(9), mesh(3, 4), mesh(1, 5)], ids=lambda bg: bg.name
)
@pytest.mark.parametrize("coordinates", ["energy", "coenergy"])
def test_generated_models_give_the_substitutions_matrices(bg: BondGraph, coordinates: str) -> None:
    outputs = all_bond_variables(bg) + [e.name + ".e" for e in bg.elements if e.spec.is_one_port][:5]
    assert_same(from_structure(bg, outputs=outputs, coordinates=coordinates),
                by_substitution(bg, outputs=outputs, coordinates=coordinates))


@pytest.mark.parametrize("path", MODELS, ids=[p.stem for p in MODELS])
def test_bundled_models_give_the_same_matrices_on_both_paths(path: Path) -> None:
    bg = load(path)
    outputs = [*bg.outputs, *all_bond_variables(bg)]
    for coordinates in ("energy", "coenergy"):
        try:
            slow = by_substitution(bg, outputs=outputs, coordinates=coordinates)
        except BondGraphError as error:  # nonlinear models: refused by both, with one error
            with pytest.raises(type(error)):
                sparse_linearize(bg, outputs=outputs, coordinates=coordinates)
            return
        assert_same(sparse_linearize(bg, outputs=outputs, coordinates=coordinates, dense=True), slow)


@pytest.mark.slow
def test_models_outside_the_fast_path_are_left_to_the_substitution() -> None:
    loops = coupled_loops(2)  # an algebraic loop
    assert sparse_path._from_structure(loops.snapshot(), [], None, "energy") is None
    system = sparse_linearize(loops, dense=True)
    np.testing.assert_allclose(system.A, derive_equations(loops).linearize().A, rtol=1e-12)
    shaft = BondGraph("shaft").add("T", "Se").add("w", "1").add("J1", "I", value=1.0).add("J2", "I", value=3.0)
    for a, b in [("T", "w"), ("w", "J1"), ("w", "J2")]:
        shaft.connect(a, b)
    assert sparse_path._from_structure(shaft.snapshot(), [], None, "energy") is None  # J2 is dependent
    np.testing.assert_allclose(sparse_linearize(shaft, dense=True).A, [[0.0]])
    # T = dp1/dt + dp2/dt with p2 = (J2 / J1) p1: dp1/dt = T / (1 + 3)
    np.testing.assert_allclose(sparse_linearize(shaft, dense=True).B, [[0.25]])


def test_an_output_expression_is_left_to_the_substitution() -> None:
    bg = chain(4)
    system = sparse_linearize(bg, outputs=["C2.q - C4.q"], dense=True)
    np.testing.assert_allclose(system.C, [[0.0, 1.0, 0.0, -1.0]])


def _compare_random(spec) -> None:
    bg = build(spec)
    outputs = all_bond_variables(bg)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            slow = by_substitution(bg, outputs=outputs)
        except BondGraphError as error:
            with pytest.raises(type(error)):
                sparse_linearize(bg, outputs=outputs)
            return
        assert_same(sparse_linearize(bg, outputs=outputs, dense=True), slow)
        slow = by_substitution(bg, outputs=outputs, coordinates="coenergy")
        assert_same(sparse_linearize(bg, outputs=outputs, dense=True, coordinates="coenergy"), slow)


@pytest.mark.slow
@fixed(max_examples=60)
@given(passive_specs(with_sources=True))
def test_random_passive_graphs_agree_on_both_paths(spec) -> None:
    _compare_random(spec)


@pytest.mark.slow
@fixed(max_examples=40)
@given(graph_specs(kinds=("C", "I", "R", "Se", "Sf", "De", "Df"), max_junctions=5, max_loops=1))
def test_random_trees_with_transformers_gyrators_and_detectors_agree_on_both_paths(spec) -> None:
    _compare_random(spec)


@fixed(max_examples=15)
@given(passive_specs(with_sources=True, shape="tree"))
def test_random_trees_agree_with_the_symbolic_path(spec) -> None:
    bg = build(spec)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            symbolic = derive_equations(bg).linearize()
        except BondGraphError:
            return
        assert_same(sparse_linearize(bg, dense=True), symbolic)


def test_causal_paths_longer_than_the_limit_are_left_to_the_substitution(monkeypatch) -> None:
    import bondgraph.derive.structure as structure

    bg = chain(6)
    monkeypatch.setattr(structure, "MAX_CAUSAL_DEPTH", 1)  # the ladder's paths are longer than one step
    assert sparse_path._from_structure(bg.snapshot(), [], None, "energy") is None
    np.testing.assert_allclose(sparse_linearize(bg, dense=True).A, expected_chain_a(6), rtol=1e-13, atol=1e-15)
