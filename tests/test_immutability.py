"""Results keep the model they were derived from, and numeric models keep no hidden state."""

from __future__ import annotations

import numpy as np
import pytest

from bondgraph import BondGraph, ModelError, assign_causality, derive_equations, sparse_linearize


def rc() -> BondGraph:
    """A source charging C1 = 0.5 through R1 = 2: dq/dt = (u - q/C1)/R1 = u/2 - q."""
    bg = BondGraph("rc").add("V", "Se", input="u").add("J", "1")
    bg.add("R1", "R", value=2.0).add("C1", "C", value=0.5)
    for a, b in [("V", "J"), ("J", "R1"), ("J", "C1")]:
        bg.connect(a, b)
    return bg


def test_changing_the_graph_after_deriving_changes_nothing_derived() -> None:
    bg = rc()
    causality = assign_causality(bg)
    eqs = derive_equations(bg, outputs=["C1.e"])
    before = (len(eqs.model), len(eqs.model.bonds), eqs.rhs, eqs.linearize().A.tolist())
    bg.add("L1", "I", value=1.0)
    bg.connect("J", "L1")
    bg.set_parameter("k", 3.0)
    assert len(bg) == 5 and len(bg.bonds) == 4
    assert (len(eqs.model), len(eqs.model.bonds), eqs.rhs, eqs.linearize().A.tolist()) == before
    assert before[3] == [[-1.0]]  # dq/dt = u/2 - q, by hand
    assert len(causality.model) == 4 and "L1" not in causality.model
    assert "L1" not in eqs.model and eqs.model.parameters == {}


def test_snapshots_refuse_changes_and_say_what_to_do() -> None:
    eqs = derive_equations(rc())
    assert eqs.model.frozen and eqs.causality.model.frozen
    with pytest.raises(ModelError, match=r"frozen snapshot.*copy"):
        eqs.model.add("X", "R", value=1.0)
    with pytest.raises(ModelError, match="frozen snapshot"):
        eqs.model.connect("J", "V")
    changeable = eqs.model.copy()
    changeable.add("X", "R", value=1.0)
    assert len(changeable) == 5 and len(eqs.model) == 4


def test_a_causality_of_the_same_model_is_accepted_and_of_another_refused() -> None:
    bg = rc()
    causality = assign_causality(bg)
    assert derive_equations(bg, causality=causality).states == ("C1.q",)
    assert sparse_linearize(bg, causality=causality, dense=True).A.tolist() == [[-1.0]]
    bg.add("R2", "R", value=1.0)
    bg.connect("J", "R2")
    with pytest.raises(ModelError, match="another bond graph"):
        derive_equations(bg, causality=causality)


def several_roots() -> BondGraph:
    """C1 discharging through R1 = 1 in series with Rn: e = f**3 - 3 f.

    The loop current i solves q = i + i**3 - 3 i = i**3 - 2 i, which has three
    real roots for |q| < 1.088: the answer must not depend on earlier calls.
    """
    bg = BondGraph("roots").add("J0", "0").add("C1", "C", value=1.0).add("J1", "1")
    bg.add("R1", "R", value=1.0).add("Rn", "R", law="f**3 - 3*f")
    for a, b in [("J0", "C1"), ("J0", "J1"), ("J1", "R1"), ("J1", "Rn")]:
        bg.connect(a, b)
    return bg


def test_the_numeric_model_gives_the_same_answer_whatever_was_called_before() -> None:
    eqs = derive_equations(several_roots(), outputs=["R1.f"])
    assert eqs.algebraic, "expected a loop solved numerically"
    model = eqs.numeric()
    fresh = model.rhs(0.0, np.array([0.1])).copy()
    i = -fresh[0]
    assert i**3 - 2 * i == pytest.approx(0.1, abs=1e-10)  # a true root of the loop equation
    for q in (3.0, -3.0, 0.9, -0.9):
        model.rhs(0.0, np.array([q]))
        model.jacobian(0.0, np.array([q]))
    assert model.rhs(0.0, np.array([0.1])).tolist() == fresh.tolist()
    again = eqs.numeric().rhs(0.0, np.array([0.1]))
    assert again.tolist() == fresh.tolist()


def test_the_jacobians_are_computed_once_and_shared() -> None:
    eqs = derive_equations(rc(), outputs=["C1.e"])
    assert eqs.jacobians is eqs.jacobians
    assert eqs.linearize() is eqs.linearize()
    a = eqs.linearize().A
    with pytest.raises(ValueError):
        a[0, 0] = 5.0  # the shared result is read-only
    assert eqs.jacobians.A.shape == (1, 1) and eqs.jacobians.B.shape == (1, 1)


def test_results_round_trip_through_pickle_and_deepcopy_and_stay_read_only() -> None:
    import copy
    import pickle

    import pytest

    from bondgraph import derive_equations, load_model, simulate

    eqs = derive_equations(load_model("rlc_series"))
    for result in (eqs.causality, eqs, eqs.linearize(), simulate(eqs, 1.0, u={"u_V": 1.0})):
        for other in (pickle.loads(pickle.dumps(result)), copy.deepcopy(result)):
            assert type(other) is type(result)
    again = pickle.loads(pickle.dumps(eqs))
    assert again.rhs == eqs.rhs and again.states == eqs.states
    assert (again.linearize().A == eqs.linearize().A).all()
    with pytest.raises(TypeError):
        again.parameters[next(iter(again.parameters))] = 1.0  # type: ignore[index]
