"""Results survive pickle and copy.deepcopy: the same behaviour, and still read-only.

A bond graph, its causality, its state equations, the numeric model, the
linear system and a simulation result can be saved, sent to another process
and copied. The numeric model holds compiled functions; it travels as the
equations and parameter values it was made from and is compiled again on
arrival.
"""

from __future__ import annotations

import copy
import dataclasses
import multiprocessing
import pickle
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from functools import cache
from typing import Any

import numpy as np
import pytest

from bondgraph import (
    BondGraph,
    ModelError,
    ParameterError,
    StateEquations,
    derive_equations,
    load_model,
    simulate,
    sparse_linearize,
)
from bondgraph.derive import Causality
from bondgraph.linear import LinearSystem
from bondgraph.numeric import NumericModel
from bondgraph.simulation import SimulationResult
from bondgraph.simulation.solvers import linear_numeric

X = np.array([0.3, -0.2])  # a point of the rlc_series model: L1.p, C1.q
U = np.array([1.5])  # u_V


def pickled(value: Any) -> Any:
    return pickle.loads(pickle.dumps(value))


ROUND_TRIPS: dict[str, Callable[[Any], Any]] = {"pickle": pickled, "deepcopy": copy.deepcopy}


@cache
def rlc() -> StateEquations:
    return derive_equations(load_model("rlc_series"))


@cache
def response() -> SimulationResult:
    return simulate(rlc(), 2.0, x0={"L1.p": 0.1}, u={"u_V": "sin(3*t)"})


def rhs_at(model: NumericModel, x: list[float], u: list[float]) -> list[float]:
    """Run in a worker process: the rates of ``model`` at ``x``, ``u``."""
    return model.rhs(0.0, np.array(x), np.array(u)).tolist()


def assert_read_only(array: np.ndarray) -> None:
    assert isinstance(array, np.ndarray) and not array.flags.writeable
    if array.size:
        with pytest.raises(ValueError, match="read-only"):
            array[(0,) * array.ndim] = 1.0


@pytest.mark.parametrize("trip", ROUND_TRIPS)
def test_a_bond_graph_round_trips_and_a_snapshot_stays_frozen(trip: str) -> None:
    bg = load_model("rlc_series")
    again = ROUND_TRIPS[trip](bg)
    assert type(again) is BondGraph and again.same_as(bg) and again == bg
    assert [str(b) for b in again.bonds] == [str(b) for b in bg.bonds]
    again.add("R9", "R", value=1.0)  # a graph one builds can still be changed, and only the copy changes
    assert "R9" in again and "R9" not in bg
    frozen = ROUND_TRIPS[trip](bg.snapshot())
    assert frozen.frozen and frozen.same_as(bg) and hash(frozen) == hash(bg.snapshot())
    with pytest.raises(ModelError, match="frozen snapshot"):
        frozen.add("R9", "R", value=1.0)
    with pytest.raises(ModelError, match="frozen snapshot"):
        frozen.set_parameter("k", 2.0)
    with pytest.raises(TypeError):
        frozen.element("R1").params["k"] = 1.0  # type: ignore[index]


@pytest.mark.parametrize("trip", ROUND_TRIPS)
def test_a_causality_round_trips(trip: str) -> None:
    causality = rlc().causality
    again = ROUND_TRIPS[trip](causality)
    assert type(again) is Causality
    for field in dataclasses.fields(causality):
        if field.name != "model":
            assert getattr(again, field.name) == getattr(causality, field.name), field.name
    assert again.model.frozen and again.model.same_as(causality.model)
    with pytest.raises(dataclasses.FrozenInstanceError):
        again.integral = ()  # type: ignore[misc]
    for mapping in (again.effort_setter, again.stroke, again.paths):
        with pytest.raises(TypeError):
            mapping[1] = "J"  # type: ignore[index]
    assert derive_equations(load_model("rlc_series"), causality=again).rhs == rlc().rhs


@pytest.mark.parametrize("trip", ROUND_TRIPS)
def test_state_equations_round_trip(trip: str) -> None:
    eqs = rlc()
    again = ROUND_TRIPS[trip](eqs)
    assert type(again) is StateEquations
    assert again.rhs == eqs.rhs and again.output_rhs == eqs.output_rhs
    assert (again.states, again.inputs, again.outputs) == (eqs.states, eqs.inputs, eqs.outputs)
    assert again.model.frozen
    np.testing.assert_array_equal(again.linearize().A, eqs.linearize().A)
    assert again.numeric().rhs(0.0, X, U).tolist() == eqs.numeric().rhs(0.0, X, U).tolist()
    with pytest.raises(TypeError):
        again.parameters[next(iter(again.parameters))] = 1.0  # type: ignore[index]
    with pytest.raises(dataclasses.FrozenInstanceError):
        again.states = ()  # type: ignore[misc]


def nonlinear_loop() -> BondGraph:
    """A capacitor discharging through R1 in series with a cubic resistor: a loop solved by Newton iteration."""
    bg = BondGraph("loop").add("J0", "0").add("C1", "C", value=1.0).add("J1", "1")
    bg.add("R1", "R", value=1.0).add("Rn", "R", law="a*f**3", params={"a": 1.0})
    for a, b in [("J0", "C1"), ("J0", "J1"), ("J1", "R1"), ("J1", "Rn")]:
        bg.connect(a, b)
    return bg


def numeric_models() -> dict[str, Callable[[], tuple[NumericModel, np.ndarray, np.ndarray | None]]]:
    return {
        "rlc": lambda: (rlc().numeric(), X, U),
        "rlc, R1 = 3": lambda: (rlc().numeric({"R1": np.int64(3)}), X, U),
        "nonlinear loop (Newton)": lambda: (derive_equations(nonlinear_loop(), outputs=["R1.f"]).numeric(),
                                            np.array([2.0]), None),
        "linear system": lambda: (linear_numeric(rlc().linearize()), X, U),
        "sparse linear system": lambda: (linear_numeric(sparse_linearize(load_model("rlc_series"))), X, U),
    }


@pytest.mark.parametrize("trip", ROUND_TRIPS)
@pytest.mark.parametrize("which", list(numeric_models()))
def test_a_numeric_model_round_trips_and_computes_the_same(which: str, trip: str) -> None:
    model, x, u = numeric_models()[which]()
    again = ROUND_TRIPS[trip](model)
    assert type(again) is NumericModel
    assert (again.states, again.inputs, again.outputs) == (model.states, model.inputs, model.outputs)
    for function in ("rhs", "output", "jacobian"):
        mine, theirs = getattr(model, function)(0.0, x, u), getattr(again, function)(0.0, x, u)
        mine, theirs = (np.asarray(v.toarray() if hasattr(v, "toarray") else v) for v in (mine, theirs))
        np.testing.assert_array_equal(theirs, mine, err_msg=function)
    with pytest.raises(dataclasses.FrozenInstanceError):
        again.rhs = model.rhs  # type: ignore[misc]
    with pytest.raises(ParameterError, match="x: expected"):
        again.rhs(0.0, np.zeros(len(model.states) + 1), u)  # the copy still checks its arguments


def test_a_pickled_numeric_model_is_compiled_again_from_its_equations() -> None:
    model = rlc().numeric({"R1": 3.0})
    function, arguments = model.__reduce__()
    assert arguments[0] is rlc() and arguments[1] == {"R1": 3.0}
    assert function(*arguments).rhs(0.0, X, U).tolist() == model.rhs(0.0, X, U).tolist()
    assert pickled(model).rhs(0.0, X, U).tolist() != rlc().numeric().rhs(0.0, X, U).tolist()  # R1 is kept


def decay(t: float, x: np.ndarray, u: np.ndarray | None = None) -> np.ndarray:
    return -np.asarray(x, dtype=float)


def test_a_numeric_model_built_from_functions_of_ones_own_pickles_them() -> None:
    model = NumericModel(("x",), (), ("x",), decay, decay, decay)
    assert model.origin is None
    assert pickled(model).rhs(0.0, np.array([2.0])).tolist() == [-2.0]
    with pytest.raises((pickle.PicklingError, AttributeError)):  # a lambda cannot be pickled, as in Python
        pickle.dumps(NumericModel(("x",), (), ("x",), lambda t, x, u: -x, decay, decay))


@pytest.mark.slow
def test_a_numeric_model_computes_the_same_in_another_process() -> None:
    model = rlc().numeric({"C1": 0.2})
    expected = model.rhs(0.0, X, U).tolist()
    with ProcessPoolExecutor(max_workers=1, mp_context=multiprocessing.get_context("spawn")) as pool:
        assert pool.submit(rhs_at, model, X.tolist(), U.tolist()).result(timeout=120) == expected


@pytest.mark.parametrize("trip", ROUND_TRIPS)
@pytest.mark.parametrize("which", ["linearize", "linearize at a point", "sparse", "sparse dense"])
def test_a_linear_system_round_trips_and_stays_read_only(which: str, trip: str) -> None:
    lin = {
        "linearize": lambda: rlc().linearize(),
        "linearize at a point": lambda: rlc().linearize(at={"L1.p": 0.5, "u_V": 1.0}, parameters={"R1": 3.0}),
        "sparse": lambda: sparse_linearize(load_model("rlc_series")),
        "sparse dense": lambda: sparse_linearize(load_model("rlc_series"), dense=True),
    }[which]()
    again = ROUND_TRIPS[trip](lin)
    assert type(again) is LinearSystem
    for name in ("A", "B", "C", "D"):
        mine, theirs = getattr(lin, name), getattr(again, name)
        dense = np.asarray(theirs.toarray() if hasattr(theirs, "toarray") else theirs)
        np.testing.assert_array_equal(dense, np.asarray(mine.toarray() if hasattr(mine, "toarray") else mine))
        if not hasattr(theirs, "toarray"):
            assert_read_only(theirs)
    assert (again.states, again.inputs, again.outputs, again.notes, again.name) == (
        lin.states, lin.inputs, lin.outputs, lin.notes, lin.name)
    assert again.operating_point == lin.operating_point
    if again.operating_point is not None:
        with pytest.raises(TypeError):
            again.operating_point["L1.p"] = 1.0  # type: ignore[index]
    np.testing.assert_array_equal(again.eigenvalues(), lin.eigenvalues())
    with pytest.raises(dataclasses.FrozenInstanceError):
        again.A = lin.A  # type: ignore[misc]


def test_a_linear_system_keeps_read_only_copies_of_the_arrays_it_is_given() -> None:
    a = np.array([[-1.0]])
    lin = LinearSystem(a, np.ones((1, 1)), np.ones((1, 1)), np.zeros((1, 1)), ["x"], ["u"], ["x"])
    a[0, 0] = 5.0  # the caller's array stays the caller's
    assert lin.A[0, 0] == -1.0 and lin.states == ("x",)
    assert_read_only(lin.A)


@pytest.mark.parametrize("trip", ROUND_TRIPS)
def test_a_simulation_result_round_trips_and_stays_read_only(trip: str) -> None:
    result = response()
    again = ROUND_TRIPS[trip](result)
    assert type(again) is SimulationResult
    for name in ("t", "x", "u", "y"):
        np.testing.assert_array_equal(getattr(again, name), getattr(result, name))
        assert_read_only(getattr(again, name))
    for name in ("states", "inputs", "outputs", "method", "method_reason", "success", "message", "name"):
        assert getattr(again, name) == getattr(result, name), name
    assert dict(again.stats) == dict(result.stats) and again.stats["nfev"] > 0
    with pytest.raises(TypeError):
        again.stats["nfev"] = 0  # type: ignore[index]
    np.testing.assert_array_equal(again["C1.e"], result["C1.e"])
    assert_read_only(again["C1.e"])
    with pytest.raises(dataclasses.FrozenInstanceError):
        again.t = result.t  # type: ignore[misc]


def test_a_result_of_the_exact_linear_response_round_trips() -> None:
    result = simulate(rlc(), 1.0, u={"u_V": 1.0})
    assert result.method == "control"
    again = pickled(result)
    np.testing.assert_array_equal(again.y, result.y)
    assert_read_only(again.y)
    assert_read_only(again.u)


def test_a_result_keeps_read_only_copies_of_the_arrays_it_is_given() -> None:
    t, x = np.array([0.0, 1.0]), np.array([[1.0, 2.0]])
    result = SimulationResult(t, ["x"], [], ["x"], x, np.zeros((0, 2)), x, "RK45", "given", stats={"nfev": 3})
    t[0], x[0, 0] = 9.0, 9.0
    assert result.t[0] == 0.0 and result.x[0, 0] == 1.0 and result.states == ("x",)
    for array in (result.t, result.x, result.u, result.y):
        assert_read_only(array)
