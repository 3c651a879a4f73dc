"""The sparse numeric path agrees with the symbolic one to round-off."""

import numpy as np
import pytest
from helpers import graph

from bondgraph import ModelError, derive_equations, load_model, model_names, simulate, sparse_linearize

LINEAR = [n for n in model_names() if n not in ("pendulum", "nonlinear_spring")]


@pytest.mark.parametrize("name", LINEAR)
@pytest.mark.parametrize("coordinates", ["energy", "coenergy"])
def test_sparse_and_symbolic_paths_agree_on_every_linear_model(name, coordinates):
    bg = load_model(name)
    fast = sparse_linearize(bg, coordinates=coordinates, dense=True)
    slow = derive_equations(bg, coordinates=coordinates).linearize()
    assert (fast.states, fast.inputs, fast.outputs) == (slow.states, slow.inputs, slow.outputs)
    for key in "ABCD":
        np.testing.assert_allclose(getattr(fast, key), getattr(slow, key), rtol=1e-12, atol=1e-12)


def loop_and_dependent_storage():
    # two inertias on one shaft (one dependent) and two resistors in series (one loop)
    return graph(
        [("T", "Se", "u"), ("w", "1"), ("J1", "I", 1.0), ("J2", "I", 3.0), ("A", "0"), ("C1", "C", 0.5),
         ("K", "1"), ("R1", "R", 1.0), ("R2", "R", 2.0), ("B", "0"), ("C2", "C", 0.25)],
        [("T", "w"), ("w", "J1"), ("w", "J2"), ("w", "A"), ("A", "C1"), ("A", "K"), ("K", "R1"), ("K", "R2"),
         ("K", "B"), ("B", "C2")],
    )


def test_sparse_path_solves_loops_and_dependent_storages_like_the_symbolic_one():
    bg = loop_and_dependent_storage()
    outputs = ["J2.p", "R1.f", "w.f"]
    fast = sparse_linearize(bg, outputs=outputs, dense=True)
    slow = derive_equations(bg, outputs=outputs).linearize()
    for key in "ABCD":
        np.testing.assert_allclose(getattr(fast, key), getattr(slow, key), rtol=1e-12, atol=1e-12)


def test_source_imposed_dependency_in_the_sparse_path():
    elements = [("V", "Se", "u"), ("J", "0"), ("C1", "C", 0.5), ("R1", "R", 2.0)]
    bg = graph(elements, [("V", "J"), ("J", "C1"), ("J", "R1")])
    fast = sparse_linearize(bg, outputs=["V.f"], dense=True)
    assert fast.inputs == ("u", "u'")
    np.testing.assert_allclose(fast.D, [[0.5, 0.5]])  # i = C du/dt + u/R


def test_matrices_are_sparse_by_default():
    lin = sparse_linearize(load_model("quarter_car"))
    assert hasattr(lin.A, "tocsr") and lin.A.nnz == 10  # the nonzeros of the hand-derived A


def test_nonlinear_models_are_refused_with_a_pointer_to_the_symbolic_path():
    with pytest.raises(ModelError, match="linearize"):
        sparse_linearize(load_model("pendulum"))
    with pytest.raises(ModelError, match="linear"):
        sparse_linearize(load_model("nonlinear_spring"))


def test_sparse_linear_simulation_matches_the_dense_one():
    lin = sparse_linearize(load_model("quarter_car"))
    dense = sparse_linearize(load_model("quarter_car"), dense=True)
    bump = {"u_vr": "heaviside(t) - heaviside(t - 0.05)"}
    fast = simulate(lin, 1.0, u=bump, max_step=0.01)
    assert fast.method == "BDF"
    exact = simulate(dense, 1.0, u=bump, method="Radau", t_eval=fast.t, rtol=1e-10, atol=1e-12, max_step=0.01)
    scale = np.max(np.abs(exact.x), axis=1, keepdims=True)
    assert np.max(np.abs(fast.x - exact.x) / scale) < 1e-4
