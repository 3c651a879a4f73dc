"""Every argument is checked: a wrong one is a documented error that names it.

The public functions and the methods users call refuse wrong types and
values (None, text, lists, mappings with bad values, NaN, infinities,
negative or huge numbers, arrays of the wrong shape, arbitrary objects) with
a :class:`~bondgraph.BondGraphError` subclass whose message says what was
expected and what was found: a ParameterError for a bad number or value, a
ModelError for something that is not a model. numpy numbers are numbers.

The model is the bundled series RLC circuit: states L1.p, C1.q, input u_V,
outputs L1.f, C1.e, ``A = [[-4, -10], [2, 0]]``.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from functools import cache
from typing import Any

import control
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import bondgraph as bgt
from bondgraph import BondGraphError, ModelError, ParameterError
from tests.strategies import fixed

NAMES = ("L1.p", "C1.q", "u_V", "R1", "C1", "t", "x", "")


class Opaque:
    """An object that is nothing bondgraph knows."""

    def __repr__(self) -> str:
        return "<opaque>"


#: Wrong types and values, each tried on every argument below.
WRONG: list[object] = [
    None, "", "ab", "L1.p", b"x", [], [None], [1], [[1, 2], [3]], (1, 2, 3), {}, {"L1.p": None},
    {"L1.p": "x"}, {"nosuch": 1.0}, {1: 2.0}, {"u_V": [1]}, math.nan, math.inf, -math.inf, -1.0, -5, 0, 0.0,
    1e308, 10**400, -(10**400), True, np.bool_(False), 1 + 2j, Opaque(), object, np.float64("nan"),
    np.int64(-3), np.zeros((3, 3)), np.zeros(0), np.array([np.nan, 1.0]), np.array(["a", "b"]),
    np.ones((2, 2, 2)), [1.0, None], [1.0, 10**400],
]

wrong = st.one_of(
    st.sampled_from(WRONG),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(10**30), max_value=10**30),
    st.text(max_size=4),
    st.lists(st.one_of(st.none(), st.floats(), st.text(max_size=2)), max_size=3),
    st.dictionaries(
        st.sampled_from(NAMES),
        st.one_of(st.none(), st.text(max_size=2), st.floats(), st.lists(st.integers(), max_size=2)),
        max_size=2,
    ),
    st.tuples(st.integers(0, 3), st.integers(0, 3)).map(np.ones),
)


@cache
def eqs() -> bgt.StateEquations:
    return bgt.derive_equations(bgt.load_model("rlc_series"))


@cache
def lin() -> bgt.LinearSystem:
    return eqs().linearize()


@cache
def model() -> bgt.NumericModel:
    return eqs().numeric()


@cache
def plant() -> control.TransferFunction:
    return bgt.transfer_function(eqs(), "u_V", "C1.e")


def result(**changes: object) -> bgt.SimulationResult:
    fields: dict[str, object] = {
        "t": np.array([0.0, 1.0]), "states": ("x",), "inputs": (), "outputs": ("x",),
        "x": np.array([[1.0, 2.0]]), "u": np.zeros((0, 2)), "y": np.array([[1.0, 2.0]]),
        "method": "RK45", "method_reason": "given",
    }
    return bgt.SimulationResult(**{**fields, **changes})  # type: ignore[arg-type]


def linear_system(**changes: object) -> bgt.LinearSystem:
    base = lin()
    fields: dict[str, object] = {
        "A": base.A, "B": base.B, "C": base.C, "D": base.D,
        "states": base.states, "inputs": base.inputs, "outputs": base.outputs,
    }
    return bgt.LinearSystem(**{**fields, **changes})  # type: ignore[arg-type]


def rlc() -> bgt.BondGraph:
    return bgt.load_model("rlc_series")


STEP = {"u_V": 1.0}  # constant: the exact linear response, quick whatever the span
WAVE = {"u_V": "sin(3*t)"}  # solve_ivp

#: Each public function or method with one argument replaced by the value given.
CALLS: dict[str, Callable[[Any], object]] = {
    "simulate eqs": lambda v: bgt.simulate(v, 1.0, u=STEP),
    "simulate t": lambda v: bgt.simulate(eqs(), v, u=STEP),
    "simulate x0": lambda v: bgt.simulate(eqs(), 1.0, x0=v, u=STEP),
    "simulate x0 (solve_ivp)": lambda v: bgt.simulate(eqs(), 0.2, x0=v, u=WAVE),
    "simulate u": lambda v: bgt.simulate(eqs(), 0.2, u=v),
    "simulate u value": lambda v: bgt.simulate(eqs(), 0.2, u={"u_V": v}),
    "simulate method": lambda v: bgt.simulate(eqs(), 0.2, u=STEP, method=v),
    "simulate rtol": lambda v: bgt.simulate(eqs(), 0.2, u=WAVE, rtol=v),
    "simulate atol": lambda v: bgt.simulate(eqs(), 0.2, u=WAVE, atol=v),
    "simulate parameters": lambda v: bgt.simulate(eqs(), 0.2, u=STEP, parameters=v),
    "simulate parameters (solve_ivp)": lambda v: bgt.simulate(eqs(), 0.2, u=WAVE, parameters=v),
    "simulate parameter value": lambda v: bgt.simulate(eqs(), 0.2, u=WAVE, parameters={"R1": v}),
    "simulate t_eval": lambda v: bgt.simulate(eqs(), 1.0, u=STEP, t_eval=v),
    "simulate t_eval (solve_ivp)": lambda v: bgt.simulate(eqs(), 1.0, u=WAVE, t_eval=v),
    "simulate max_step": lambda v: bgt.simulate(eqs(), 1.0, u=STEP, max_step=v),
    "simulate progress": lambda v: bgt.simulate(eqs(), 0.2, u=WAVE, progress=v),
    "simulate a LinearSystem, t": lambda v: bgt.simulate(lin(), v, u=STEP),
    "simulate a LinearSystem, x0": lambda v: bgt.simulate(lin(), 1.0, x0=v, u=STEP),
    "simulate a LinearSystem, u": lambda v: bgt.simulate(lin(), 1.0, u=v),
    "simulate a LinearSystem, parameters": lambda v: bgt.simulate(lin(), 1.0, u=STEP, parameters=v),
    "step_response eqs": lambda v: bgt.step_response(v, "u_V", 1.0),
    "step_response input": lambda v: bgt.step_response(eqs(), v, 1.0),
    "step_response t": lambda v: bgt.step_response(eqs(), "u_V", v),
    "step_response amplitude": lambda v: bgt.step_response(eqs(), "u_V", 1.0, amplitude=v),
    "find_equilibrium eqs": lambda v: bgt.find_equilibrium(v),
    "find_equilibrium u": lambda v: bgt.find_equilibrium(eqs(), v),
    "find_equilibrium guess": lambda v: bgt.find_equilibrium(eqs(), STEP, guess=v),
    "find_equilibrium parameters": lambda v: bgt.find_equilibrium(eqs(), STEP, parameters=v),
    "StateEquations.linearize at": lambda v: eqs().linearize(at=v),
    "StateEquations.linearize parameters": lambda v: eqs().linearize(parameters=v),
    "StateEquations.numeric parameters": lambda v: eqs().numeric(parameters=v),
    "NumericModel.rhs t": lambda v: model().rhs(v, np.zeros(2), np.zeros(1)),
    "NumericModel.rhs x": lambda v: model().rhs(0.0, v, np.zeros(1)),
    "NumericModel.rhs u": lambda v: model().rhs(0.0, np.zeros(2), v),
    "NumericModel.output t": lambda v: model().output(v, np.zeros(2), np.zeros(1)),
    "NumericModel.output x": lambda v: model().output(0.0, v, np.zeros(1)),
    "NumericModel.jacobian x": lambda v: model().jacobian(0.0, v, np.zeros(1)),
    "transfer_function system": lambda v: bgt.transfer_function(v),
    "transfer_function input": lambda v: bgt.transfer_function(eqs(), v, "C1.e"),
    "transfer_function output": lambda v: bgt.transfer_function(eqs(), "u_V", v),
    "transfer_function minimal": lambda v: bgt.transfer_function(eqs(), "u_V", "C1.e", minimal=v),
    "step_metrics system": lambda v: bgt.step_metrics(v),
    "step_metrics input": lambda v: bgt.step_metrics(eqs(), input=v, output="C1.e"),
    "step_metrics settling": lambda v: bgt.step_metrics(plant(), settling=v),
    "step_metrics T": lambda v: bgt.step_metrics(plant(), T=v),
    "step_metrics T_num": lambda v: bgt.step_metrics(plant(), T=5.0, T_num=v),
    "step_metrics rise": lambda v: bgt.step_metrics(plant(), rise=v),
    "frequency_response system": lambda v: bgt.frequency_response(v),
    "frequency_response omega": lambda v: bgt.frequency_response(plant(), v),
    "frequency_response output": lambda v: bgt.frequency_response(eqs(), [1.0], output=v),
    "pole_zero system": lambda v: bgt.pole_zero(v),
    "pole_zero output": lambda v: bgt.pole_zero(eqs(), output=v),
    "stability system": lambda v: bgt.stability(v),
    "closed_loop plant": lambda v: bgt.closed_loop(v),
    "closed_loop controller": lambda v: bgt.closed_loop(plant(), v),
    "closed_loop sensor": lambda v: bgt.closed_loop(plant(), sensor=v),
    "closed_loop reference": lambda v: bgt.closed_loop(plant(), reference=v),
    "closed_loop integrate_output": lambda v: bgt.closed_loop(plant(), integrate_output=v),
    "closed_loop output": lambda v: bgt.closed_loop(eqs(), output=v),
    "gain K": lambda v: bgt.gain(v),
    "pd K": lambda v: bgt.pd(v, 1.0),
    "pd z": lambda v: bgt.pd(1.0, v),
    "gain_for_damping open_loop": lambda v: bgt.gain_for_damping(v, 0.5),
    "gain_for_damping zeta": lambda v: bgt.gain_for_damping(plant(), v),
    "gain_for_damping k_max": lambda v: bgt.gain_for_damping(plant(), 0.2, k_max=v),
    "step_grid loop": lambda v: bgt.step_grid(v),
    "step_grid settling": lambda v: bgt.step_grid(plant(), settling=v),
    "relative_error expected": lambda v: bgt.relative_error(v, 1.0),
    "relative_error computed": lambda v: bgt.relative_error(1.0, v),
    "comparison_table rows": lambda v: bgt.comparison_table(v),
    "comparison_table a row": lambda v: bgt.comparison_table([v]),
    "comparison_table a value": lambda v: bgt.comparison_table([("q", v, 1.0, "")]),
    "comparison_table names": lambda v: bgt.comparison_table([("q", 1.0, 1.0, "")], names=v),
    "comparison_table notes": lambda v: bgt.comparison_table([("q", 1.0, 1.0, "")], notes=v),
    "LinearSystem A": lambda v: linear_system(A=v),
    "LinearSystem D": lambda v: linear_system(D=v),
    "LinearSystem states": lambda v: linear_system(states=v),
    "LinearSystem operating_point": lambda v: linear_system(operating_point=v),
    "LinearSystem name": lambda v: linear_system(name=v),
    "LinearSystem.hidden_modes input": lambda v: lin().hidden_modes(v),
    "LinearSystem.hidden_modes output": lambda v: lin().hidden_modes(output=v),
    "LinearSystem.transfer_function input": lambda v: lin().transfer_function(v, "C1.e"),
    "SimulationResult t": lambda v: result(t=v),
    "SimulationResult x": lambda v: result(x=v),
    "SimulationResult states": lambda v: result(states=v),
    "SimulationResult method": lambda v: result(method=v),
    "SimulationResult success": lambda v: result(success=v),
    "SimulationResult stats": lambda v: result(stats=v),
    "BondGraph name": lambda v: bgt.BondGraph(v),
    "BondGraph description": lambda v: bgt.BondGraph("m", description=v),
    "BondGraph parameters": lambda v: bgt.BondGraph("m", parameters=v),
    "BondGraph.add name": lambda v: bgt.BondGraph("m").add(v, "R", value=1.0),
    "BondGraph.add kind": lambda v: bgt.BondGraph("m").add("R1", v, value=1.0),
    "BondGraph.add value": lambda v: bgt.BondGraph("m").add("R1", "R", value=v),
    "BondGraph.add params": lambda v: bgt.BondGraph("m").add("R1", "R", value="k", params=v),
    "BondGraph.add domain": lambda v: bgt.BondGraph("m").add("R1", "R", value=1.0, domain=v),
    "BondGraph.add law": lambda v: bgt.BondGraph("m").add("R1", "R", law=v),
    "BondGraph.add input": lambda v: bgt.BondGraph("m").add("S", "Se", input=v),
    "BondGraph.add monotone": lambda v: bgt.BondGraph("m").add("R1", "R", law="e", monotone=v),
    "BondGraph.connect tail": lambda v: rlc().connect(v, "J"),
    "BondGraph.connect head": lambda v: rlc().connect("J", v),
    "BondGraph.add_aux_state name": lambda v: rlc().add_aux_state(v, ("J", "L1")),
    "BondGraph.add_aux_state bond": lambda v: rlc().add_aux_state("theta", v),
    "BondGraph.add_aux_state var": lambda v: rlc().add_aux_state("theta", ("J", "L1"), v),
    "BondGraph.set_outputs": lambda v: rlc().set_outputs(v),
    "BondGraph.set_outputs a name": lambda v: rlc().set_outputs([v]),
    "BondGraph.set_parameter name": lambda v: rlc().set_parameter(v, 1.0),
    "BondGraph.set_parameter value": lambda v: rlc().set_parameter("k", v),
    "BondGraph.element": lambda v: rlc().element(v),
    "BondGraph.bond": lambda v: rlc().bond(v, "J"),
    "BondGraph.bonds_of": lambda v: rlc().bonds_of(v),
    "BondGraph.with_element name": lambda v: rlc().with_element(v, value=1.0),
    "BondGraph.with_element value": lambda v: rlc().with_element("R1", value=v),
    "BondGraph.with_element params": lambda v: rlc().with_element("R1", params=v),
    "BondGraph.same_as": lambda v: rlc().same_as(v),
    "derive_equations bg": lambda v: bgt.derive_equations(v),
    "derive_equations outputs": lambda v: bgt.derive_equations(rlc(), outputs=v),
}

#: Arguments for which a valid value drawn at random may take long (a grid of millions of points): these
#: draw from values that are wrong, or valid and quick, only.
SLOW_WHEN_VALID = {"step_metrics T_num", "step_metrics T", "gain_for_damping k_max"}

quick_wrong = st.one_of(
    st.sampled_from(WRONG),
    st.floats(max_value=0.0),
    st.text(max_size=4),
    st.lists(st.one_of(st.none(), st.text(max_size=2)), max_size=3),
)


def refused_or_done(name: str, value: object) -> None:
    """The call succeeds, or raises a BondGraphError subclass with a message; nothing else."""
    try:
        CALLS[name](value)
    except BondGraphError as error:
        message = str(error)
        assert message.strip() and len(message) < 2000, f"{name} with {value!r}: {message[:200]!r}"


@pytest.mark.parametrize("name", list(CALLS))
def test_every_wrong_value_is_refused_with_a_documented_error(name: str) -> None:
    for value in WRONG:
        refused_or_done(name, value)


@pytest.mark.parametrize("name", list(CALLS))
@fixed(6)
@given(data=st.data())
def test_random_wrong_values_are_refused_with_a_documented_error(name: str, data: st.DataObject) -> None:
    refused_or_done(name, data.draw(quick_wrong if name in SLOW_WHEN_VALID else wrong, label="value"))


# -- the cases met in use, each with its message ------------------------------------------------------


def refused(kind: type[BondGraphError], pattern: str, call: Callable[[], object]) -> BondGraphError:
    with pytest.raises(kind) as info:
        call()
    assert re.search(pattern, str(info.value)), str(info.value)
    return info.value


def test_a_state_given_none_is_named() -> None:
    error = refused(ParameterError, r"x0\['L1.p'\]: expected a finite number, found None",
                    lambda: bgt.simulate(eqs(), 1.0, x0={"L1.p": None}, u=STEP))
    assert error.names == ("L1.p",)  # type: ignore[attr-defined]


def test_text_for_the_initial_state_is_refused() -> None:
    refused(ParameterError, r"x0: expected 2 values \(L1.p, C1.q\), found str 'ab'",
            lambda: bgt.simulate(eqs(), 1.0, x0="ab", u=STEP))


WRONG_SHAPES = [
    (np.zeros((3, 3)), r"an array of shape \(3, 3\)"),
    (np.zeros((2, 2)), r"an array of shape \(2, 2\)"),
    ([1.0], "1 value"),
    ([[1.0, 2.0], [3.0]], "list"),
]


@pytest.mark.parametrize(("x0", "found"), WRONG_SHAPES)
def test_an_initial_state_of_the_wrong_shape_is_refused(x0: object, found: str) -> None:
    refused(ParameterError, rf"initial state x0: expected 2 values \(L1.p, C1.q\), found {found}",
            lambda: bgt.simulate(eqs(), 1.0, x0=x0, u=STEP))
    assert bgt.simulate(eqs(), 1.0, x0=np.array([[0.1], [0.2]]), u=STEP).x[:, 0].tolist() == [0.1, 0.2]


def test_no_time_span_is_refused() -> None:
    refused(ParameterError, r"^t: expected a positive, finite end time or at least 2 .*found None",
            lambda: bgt.simulate(eqs(), None, u=STEP))


@pytest.mark.parametrize("t", [-1.0, 0.0, math.inf, math.nan, -np.float64(2.0)])
def test_an_end_time_that_is_not_positive_and_finite_is_refused(t: float) -> None:
    refused(ParameterError, r"^t: expected a positive, finite end time, found", lambda: bgt.simulate(eqs(), t, u=STEP))


@pytest.mark.parametrize("t", [[0.0, 1.0, 0.5], [0.0, math.inf], [1.0], np.zeros((2, 3))])
def test_times_that_do_not_increase_are_refused(t: object) -> None:
    refused(ParameterError, r"^t: expected .*increasing times", lambda: bgt.simulate(eqs(), t, u=STEP))


def test_an_operating_point_with_text_is_refused() -> None:
    refused(ParameterError, r"at\['L1.p'\]: expected a finite number, found str 'x'",
            lambda: eqs().linearize(at={"L1.p": "x"}))


def test_unknown_names_are_listed_with_the_names_expected() -> None:
    refused(ParameterError, r"C1.x is not among the states and inputs .*expected some of L1.p, C1.q, u_V, t",
            lambda: eqs().linearize(at={"C1.x": 1.0}))
    refused(ParameterError, r"Cx \(not a parameter of this model\)", lambda: eqs().numeric({"Cx": 1.0}))
    refused(ParameterError, r"initial state x0: C1.x is not among the states; expected some of L1.p, C1.q",
            lambda: bgt.simulate(eqs(), 1.0, x0={"C1.x": 1.0}, u=STEP))
    refused(ParameterError, r"Vin .*not inputs", lambda: bgt.simulate(eqs(), 1.0, u={"u_V": 1.0, "Vin": 2.0}))
    refused(ModelError, r"output: expected one of L1.f, C1.e, found 'C1.x'",
            lambda: bgt.transfer_function(eqs(), "u_V", "C1.x"))


def test_report_times_out_of_order_are_refused() -> None:
    for u in (STEP, WAVE):
        refused(ParameterError, r"t_eval: expected finite, increasing times within \[0, 1\], found \[0.5, 0.1\]",
                lambda u=u: bgt.simulate(eqs(), 1.0, u=u, t_eval=[0.5, 0.1]))
    refused(ParameterError, r"t_eval: expected finite, increasing times within \[0, 1\], found times from 0.5 to 2",
            lambda: bgt.simulate(eqs(), 1.0, u=WAVE, t_eval=[0.5, 2.0]))


@pytest.mark.parametrize("atol", [-1, -1e-9, math.nan, "tight", [1e-9, -1.0]])
def test_a_negative_or_unreadable_absolute_tolerance_is_refused(atol: object) -> None:
    refused(ParameterError, r"^atol: expected a number of 0 or more, or one such number per state, found",
            lambda: bgt.simulate(eqs(), 1.0, u=WAVE, atol=atol))


def test_one_absolute_tolerance_per_state() -> None:
    refused(ParameterError, r"atol: expected 2 values \(L1.p, C1.q\), found 3 values",
            lambda: bgt.simulate(eqs(), 1.0, u=WAVE, atol=[1e-9] * 3))
    assert bgt.simulate(eqs(), 0.5, u=WAVE, atol=np.array([1e-9, 1e-10])).success


@pytest.mark.parametrize("rtol", [0, 0.0, -1e-6, 1.0, math.inf, None])
def test_a_relative_tolerance_out_of_range_is_refused(rtol: object) -> None:
    if rtol is None:
        assert bgt.simulate(eqs(), 0.2, u=WAVE, rtol=rtol).success  # None: the default
        return
    refused(ParameterError, rf"^rtol: expected a number between 0 and 1, found {rtol}",
            lambda: bgt.simulate(eqs(), 1.0, u=WAVE, rtol=rtol))


def test_a_list_as_parameters_is_refused() -> None:
    for call in (lambda: eqs().numeric(parameters=[1]), lambda: eqs().linearize(parameters=[1])):
        refused(ParameterError, r"parameters: expected a mapping of parameter names to numbers, or None, found list",
                call)
    refused(ParameterError, r"parameters: expected a mapping of names to values, or None, found list",
            lambda: bgt.simulate(eqs(), 1.0, u=STEP, parameters=[1]))


def test_a_parameter_given_none_or_text_is_named() -> None:
    refused(ParameterError, r"expected finite numbers, found R1=None", lambda: eqs().numeric({"R1": None}))
    refused(ParameterError, r"parameters\['R1'\]: expected a finite number, found str 'x'",
            lambda: bgt.simulate(eqs(), 1.0, u=STEP, parameters={"R1": "x"}))


def test_outputs_that_are_not_names_are_refused() -> None:
    refused(ModelError, r"outputs.*expected names.*found None among them",
            lambda: bgt.derive_equations(rlc(), outputs=[None]))
    refused(ModelError, r"outputs: expected names \(strings\), found None among them",
            lambda: rlc().set_outputs([None]))


def test_something_that_is_not_a_model_is_refused() -> None:
    refused(ModelError, r"expected a BondGraph.*found None", lambda: bgt.derive_equations(None))
    refused(ModelError, r"^eqs: expected StateEquations \(from derive_equations\) or a LinearSystem, found None",
            lambda: bgt.simulate(None, 1.0))
    refused(ModelError, r"^eqs: expected StateEquations .*found str 'rlc_series'",
            lambda: bgt.find_equilibrium("rlc_series"))
    refused(ModelError, r"^system: expected a StateEquations, a LinearSystem or a python-control .*found dict",
            lambda: bgt.transfer_function({"A": 1}))
    refused(ModelError, r"stability: expected a square state matrix, found shape \(3,\)",
            lambda: bgt.stability([1.0, 2.0, 3.0]))
    refused(ModelError, r"^controller: expected a number \(a constant gain\), a python-control system",
            lambda: bgt.closed_loop(plant(), "PID"))


def test_the_numeric_model_checks_its_arguments() -> None:
    rhs = model().rhs
    refused(ParameterError, r"rhs: t: expected a finite time, found None", lambda: rhs(None, np.zeros(2)))
    refused(ParameterError, r"rhs: x: expected 2 values \(L1.p, C1.q\), found 3 values", lambda: rhs(0.0, np.zeros(3)))
    refused(ParameterError, r"rhs: x: expected 2 values .* found an array of shape \(2, 2\)",
            lambda: rhs(0.0, np.zeros((2, 2))))
    refused(ParameterError, r"rhs: x: expected finite numbers, found C1.q = nan", lambda: rhs(0.0, [0.0, math.nan]))
    refused(ParameterError, r"rhs: u: expected 1 value \(u_V\), found 2 values", lambda: rhs(0.0, np.zeros(2), [1, 2]))
    refused(ParameterError, r"jacobian: x: expected 2 values .*found None among them",
            lambda: model().jacobian(0.0, [None, 1.0]))
    refused(ParameterError, r"output: t: expected a finite time, found inf", lambda: model().output(math.inf, [0, 0]))
    assert rhs(0, [1, 2], [3]).tolist() == rhs(0.0, np.array([1.0, 2.0]), np.array([3.0])).tolist()


def test_numeric_arguments_of_the_analysis_are_checked() -> None:
    refused(ParameterError, r"^settling: expected a settling band between 0 and 1",
            lambda: bgt.step_metrics(plant(), settling=2))
    refused(ParameterError, r"^rise: expected rise limits", lambda: bgt.step_metrics(plant(), rise=(0.9, 0.1)))
    refused(ParameterError, r"^T: expected .* equally spaced", lambda: bgt.step_metrics(plant(), T=[0.0, 1.0, 5.0]))
    refused(ParameterError, r"^T: expected a positive, finite end time", lambda: bgt.step_metrics(plant(), T=-1.0))
    refused(ParameterError, r"^T_num: expected an integer from 2", lambda: bgt.step_metrics(plant(), T=5.0, T_num=1))
    refused(ParameterError, r"^omega: expected frequencies", lambda: bgt.frequency_response(plant(), [-1.0]))
    refused(ParameterError, r"^zeta: expected a damping ratio with 0 <= zeta < 1, found 1.5",
            lambda: bgt.gain_for_damping(plant(), 1.5))
    refused(ParameterError, r"^k_max: expected a positive, finite gain, found -1",
            lambda: bgt.gain_for_damping(plant(), 0.5, k_max=-1))
    refused(ParameterError, r"^K: expected a finite gain, found nan", lambda: bgt.gain(math.nan))
    refused(ParameterError, r"^z: expected a finite zero, found str '1'", lambda: bgt.pd(1.0, "1"))
    refused(ParameterError, r"^minimal: expected True or False, found str 'yes'",
            lambda: bgt.transfer_function(plant(), minimal="yes"))
    refused(ParameterError, r"^rows\[0\]: expected \(quantity, expected, computed, note\)",
            lambda: bgt.comparison_table([("q", 1.0)]))
    refused(ParameterError, r"^expected: expected a number, a complex number, a word",
            lambda: bgt.relative_error([1.0], 1.0))


def test_results_check_their_shapes() -> None:
    refused(ModelError, r"^A: expected a 2 x 2 matrix \(one row per name of states, one column per name of states\), "
            r"found shape \(3, 3\)", lambda: linear_system(A=np.zeros((3, 3))))
    refused(ParameterError, r"^B: expected finite numbers, found nan",
            lambda: linear_system(B=np.array([[math.nan], [0.0]])))
    refused(ModelError, r"^SimulationResult x: expected shape \(1, 2\) \(one row per name of states",
            lambda: result(x=np.zeros((2, 2))))
    refused(ModelError, r"^SimulationResult states: expected a sequence of names", lambda: result(states="x"))


# -- numpy numbers are numbers ------------------------------------------------------------------------

NUMPY_NUMBERS = [np.int64(2), np.int32(2), np.float32(2.0), np.float64(2.0), np.uint8(2)]


@pytest.mark.parametrize("number", NUMPY_NUMBERS, ids=lambda n: type(n).__name__)
def test_numpy_numbers_are_accepted_where_numbers_are(number: Any) -> None:
    expected = eqs().numeric({"R1": 2.0}).rhs(0.0, np.array([1.0, 2.0]), np.array([2.0]))
    assert eqs().numeric({"R1": number}).rhs(0.0, np.array([1.0, 2.0]), np.array([2.0])).tolist() == expected.tolist()
    assert model().rhs(number, [number, number], [number]).tolist() == model().rhs(2.0, [2.0, 2.0], [2.0]).tolist()
    assert eqs().linearize(at={"L1.p": number}, parameters={"R1": number}).A.tolist() == [[-4.0, -10.0], [2.0, 0.0]]
    reference = bgt.simulate(eqs(), 2.0, x0={"L1.p": 2.0}, u={"u_V": 2.0})
    given = bgt.simulate(eqs(), number, x0={"L1.p": number}, u={"u_V": number}, parameters={"R1": number})
    np.testing.assert_allclose(given.y, reference.y)
    solved = bgt.simulate(eqs(), 0.5, u={"u_V": number}, method="RK45", rtol=number / 1e9, atol=number / 1e12,
                          max_step=number)
    assert solved.success
    assert bgt.step_response(eqs(), "u_V", number, amplitude=number).y.shape[0] == 2
    assert bgt.find_equilibrium(eqs(), {"u_V": number}) == pytest.approx({"L1.p": 0.0, "C1.q": 0.1 * float(number)})
    assert bgt.find_equilibrium(eqs(), number) == pytest.approx({"L1.p": 0.0, "C1.q": 0.1 * float(number)})
    assert complex(bgt.gain(number)(1j)) == 2.0 and complex(bgt.pd(number, number)(0.0)) == 4.0
    assert bgt.step_metrics(plant(), T=number * 5, T_num=np.int64(2001), settling=np.float32(0.05)).window == 10.0
    assert bgt.frequency_response(plant(), [number]).omega.tolist() == [2.0]
    assert bgt.closed_loop(plant(), number, sensor=number, reference=number).ninputs == 1
    assert bgt.relative_error(number, 3.0) == 0.5 and bgt.relative_error(np.complex128(2.0), 2.0) == 0.0
    assert "2" in bgt.comparison_table([("q", number, np.float64(2.5), "")])
    bg = bgt.BondGraph("m", parameters={"k": number}).add("R1", "R", value=number)
    assert bg.element("R1").value == 2 and type(bg.element("R1").value) in (int, float)
    assert type(bg.parameters["k"]) in (int, float)
    assert bgt.derive_equations(rlc().with_element("R1", value=number)).linearize().A[0, 0] == -4.0


def test_numpy_booleans_are_accepted_where_booleans_are() -> None:
    assert bgt.simulate(eqs(), 0.2, u=WAVE, progress=np.bool_(False)).success
    assert bgt.transfer_function(plant(), minimal=np.bool_(True)).ninputs == 1
    assert bgt.closed_loop(plant(), integrate_output=np.bool_(True)).ninputs == 1
    assert bgt.comparison_table([("q", 1.0, 1.0, "a note")], notes=np.bool_(False)).count("a note") == 0
    assert bgt.BondGraph("m").add("R1", "R", law="e", monotone=np.bool_(True)).element("R1").monotone is True
    assert result(success=np.bool_(True)).success is True


def test_numpy_integers_are_parameter_values_like_floats() -> None:
    """``np.int64`` was refused where ``np.float64`` was accepted: both are numbers."""
    for number in (np.int64(3), np.float64(3.0)):
        assert eqs().numeric({"R1": number}).rhs(0.0, [1.0, 0.0], [0.0])[0] == -6.0
        assert bgt.BondGraph("m").add("R1", "R", value=number).element("R1").value == 3
