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

import keyword
import math
import numbers
import re
from collections.abc import Callable, Mapping
from functools import cache
from typing import Any

import control
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import bondgraph as bgt
from bondgraph import BondGraphError, ModelError, ParameterError
from bondgraph.expr import FUNCTIONS
from bondgraph.tilt import comparison_table, relative_error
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
def lin() -> bgt.linear.LinearSystem:
    return eqs().linearize()


@cache
def model() -> bgt.numeric.NumericModel:
    return eqs().numeric()


@cache
def plant() -> control.TransferFunction:
    return bgt.transfer_function(eqs(), "u_V", "C1.e")


def result(**changes: object) -> bgt.simulation.SimulationResult:
    fields: dict[str, object] = {
        "t": np.array([0.0, 1.0]), "states": ("x",), "inputs": (), "outputs": ("x",),
        "x": np.array([[1.0, 2.0]]), "u": np.zeros((0, 2)), "y": np.array([[1.0, 2.0]]),
        "method": "RK45", "method_reason": "given",
    }
    return bgt.simulation.SimulationResult(**{**fields, **changes})  # type: ignore[arg-type]


def linear_system(**changes: object) -> bgt.linear.LinearSystem:
    base = lin()
    fields: dict[str, object] = {
        "A": base.A, "B": base.B, "C": base.C, "D": base.D,
        "states": base.states, "inputs": base.inputs, "outputs": base.outputs,
    }
    return bgt.linear.LinearSystem(**{**fields, **changes})  # type: ignore[arg-type]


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
    "simulate max_steps": lambda v: bgt.simulate(eqs(), 0.2, u=WAVE, max_steps=v),
    "simulate max_memory": lambda v: bgt.simulate(eqs(), 0.2, u=STEP, max_memory=v),
    "simulate a LinearSystem, t": lambda v: bgt.simulate(lin(), v, u=STEP),
    "simulate a LinearSystem, x0": lambda v: bgt.simulate(lin(), 1.0, x0=v, u=STEP),
    "simulate a LinearSystem, u": lambda v: bgt.simulate(lin(), 1.0, u=v),
    "simulate a LinearSystem, parameters": lambda v: bgt.simulate(lin(), 1.0, u=STEP, parameters=v),
    "step_response eqs": lambda v: bgt.step_response(v, "u_V", 1.0),
    "step_response input": lambda v: bgt.step_response(eqs(), v, 1.0),
    "step_response timepts": lambda v: bgt.step_response(eqs(), "u_V", v),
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
    "step_metrics timepts": lambda v: bgt.step_metrics(plant(), timepts=v),
    "step_metrics timepts_num": lambda v: bgt.step_metrics(plant(), timepts=5.0, timepts_num=v),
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
    "gain K": lambda v: bgt.gain_controller(v),
    "pd K": lambda v: bgt.pd_controller(v, 1.0),
    "pd z": lambda v: bgt.pd_controller(1.0, v),
    "gain_for_damping open_loop": lambda v: bgt.gain_for_damping(v, 0.5),
    "gain_for_damping zeta": lambda v: bgt.gain_for_damping(plant(), v),
    "gain_for_damping k_max": lambda v: bgt.gain_for_damping(plant(), 0.2, k_max=v),
    "step_grid loop": lambda v: bgt.analysis.step_grid(v),
    "step_grid settling": lambda v: bgt.analysis.step_grid(plant(), settling=v),
    "relative_error expected": lambda v: relative_error(v, 1.0),
    "relative_error computed": lambda v: relative_error(1.0, v),
    "comparison_table rows": lambda v: comparison_table(v),
    "comparison_table a row": lambda v: comparison_table([v]),
    "comparison_table a value": lambda v: comparison_table([("q", v, 1.0, "")]),
    "comparison_table names": lambda v: comparison_table([("q", 1.0, 1.0, "")], names=v),
    "comparison_table notes": lambda v: comparison_table([("q", 1.0, 1.0, "")], notes=v),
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
SLOW_WHEN_VALID = {"step_metrics timepts_num", "step_metrics timepts", "gain_for_damping k_max"}

quick_wrong = st.one_of(
    st.sampled_from(WRONG),
    st.floats(max_value=0.0),
    st.text(max_size=4),
    st.lists(st.one_of(st.none(), st.text(max_size=2)), max_size=3),
)


# -- what each argument's documentation says is valid ----------------------------------------------
# A value tried that the documentation allows is no wrong value: the call may succeed (or refuse it for
# another reason, such as a budget). Every other value must be refused. Each predicate is written from
# the docstring cited beside it, without the engine's own checks.

STATES, INPUTS, OUTPUTS, PARAMETERS = ("L1.p", "C1.q"), ("u_V",), ("L1.f", "C1.e"), ("R1", "L1", "C1")
ELEMENTS = ("V", "J", "R1", "L1", "C1")
METHODS = ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA", "control", "midpoint")
DOMAINS = ("electrical", "translational", "rotational", "hydraulic", "thermal", "magnetic")
VALUED_KINDS = ("Se", "Sf", "MSe", "MSf", "C", "I", "R", "TF", "GY", "MTF", "MGY")
NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]*")
#: The words an expression cannot read as names: Python's keywords and the functions of expressions.
NOT_NAMES = frozenset(keyword.kwlist) | {"exec", "eval"} | set(FUNCTIONS)
#: Characters no model name or description holds (BondGraph's docstring, model_text_problem's).
NEVER_IN_TEXT = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\x7f-\x9f\ud800-\udfff\ufdd0-\ufdef]")


def never(value: object) -> bool:
    return False


def real(value: object) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def finite(value: object) -> bool:
    """A real number that a float holds: an integer too large for one is no finite number."""
    if not real(value):
        return False
    try:
        return math.isfinite(float(value))  # type: ignore[arg-type]
    except OverflowError:
        return False


def numbers_of(value: object) -> list[float] | None:
    """The numbers of a flat sequence (or a vector in any orientation), or None if it is none of those."""
    if isinstance(value, np.ndarray):
        if value.dtype.kind not in "iuf" or sum(n > 1 for n in value.shape) > 1:
            return None
        return value.reshape(-1).tolist()
    if isinstance(value, (list, tuple)) and all(real(v) for v in value):
        return list(value)  # type: ignore[arg-type]
    return None


def vector(count: int, ok: Callable[[object], bool] = finite) -> Callable[[object], bool]:
    """``count`` numbers that ``ok`` accepts, in any orientation; a number alone when ``count`` is 1."""
    def valid(value: object) -> bool:
        found = [value] if count == 1 and real(value) else numbers_of(value)
        return found is not None and len(found) == count and all(ok(v) for v in found)
    return valid


def times(least: int, within: tuple[float, float] | None = None) -> Callable[[object], bool]:
    """At least ``least`` finite, strictly increasing times (spanning 1e-300 s, each step a normal float)."""
    def valid(value: object) -> bool:
        found = [value] if least == 1 and real(value) else numbers_of(value)
        if found is None or len(found) < least or not all(finite(v) for v in found):
            return False
        steps = np.diff(np.asarray(found, dtype=float))
        if np.any(steps <= 0) or (steps.size and (found[-1] - found[0] < 1e-300 or steps.min() < 2.3e-308)):
            return False
        return within is None or (within[0] <= found[0] and found[-1] <= within[1])
    return valid


def end_time(value: object) -> bool:
    return finite(value) and float(value) >= 1e-300  # type: ignore[arg-type]


def span(value: object) -> bool:
    """simulate's t: "The end time ..., or the increasing times at which to report the response"."""
    return end_time(value) or times(2)(value)


def flag(value: object) -> bool:
    return isinstance(value, (bool, np.bool_))


def optional(ok: Callable[[object], bool]) -> Callable[[object], bool]:
    return lambda value: value is None or ok(value)


def between(low: float, high: float, *, closed_low: bool = False) -> Callable[[object], bool]:
    return lambda v: finite(v) and (low <= v if closed_low else low < v) and v < high  # type: ignore[operator]


def one_of(*choices: object) -> Callable[[object], bool]:
    return lambda value: isinstance(value, (str, int)) and not isinstance(value, bool) and value in choices


def channel(names: tuple[str, ...], *, default: bool) -> Callable[[object], bool]:
    """A name among ``names`` or its index; None when there is one (transfer_function: "default: the only one")."""
    def valid(value: object) -> bool:
        if value is None:
            return default and len(names) == 1
        if isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_)):
            return 0 <= value < len(names)
        return isinstance(value, str) and value in names
    return valid


def mapping(keys: tuple[str, ...], ok: Callable[[object], bool], *, every: bool = False) -> Callable[[object], bool]:
    """A mapping from some of ``keys`` (all of them with ``every``) to values ``ok`` accepts."""
    def valid(value: object) -> bool:
        return (isinstance(value, Mapping) and all(isinstance(k, str) and k in keys and ok(v) for k, v in value.items())
                and (not every or set(value) == set(keys)))
    return valid


def expression(value: object, allowed: tuple[str, ...] | None = None) -> bool:
    """Text that is a formula of expressions (of ``t`` alone when ``allowed`` is empty): the parser says."""
    if not isinstance(value, str):
        return False
    try:
        bgt.expr.parse_expression(value, allowed=allowed)
    except bgt.BondGraphError:
        return False
    return True


def signal(value: object) -> bool:
    """simulate's u: "a number, a formula of t ... or a function of t"."""
    return finite(value) or expression(value, ()) or callable(value)


def plain_name(value: object) -> bool:
    """BondGraph.add: "a letter, then letters, digits or _" (at most 100 characters; t, pi and s are reserved)."""
    return isinstance(value, str) and NAME.fullmatch(value) is not None and len(value) <= 100 and \
        value not in ("t", "pi", "s")


def parameter_name(value: object) -> bool:
    """A name read alone in expressions (a parameter, an input): also no keyword or function name."""
    return plain_name(value) and value not in NOT_NAMES


def model_value(value: object) -> bool:
    """BondGraph.add value: "a string names a parameter or gives an expression"; a number; None.

    Whether a number suits the kind (a resistance of 0 or more) is checked when the equations are
    evaluated (bondgraph.element_checks, "Whether a number suits its kind ... is checked when the
    equations are evaluated"), so any finite number is a value here.
    """
    return value is None or finite(value) or expression(value)


def output(value: object) -> bool:
    """BondGraph.set_outputs: an output name or an expression (its names are checked when deriving)."""
    return isinstance(value, str) and (NAME.fullmatch(value.strip()) is not None or expression(value))


def names_of(ok: Callable[[object], bool], count: int | None = None) -> Callable[[object], bool]:
    """A sequence of text (a list, a tuple, an array of text), not a string, each accepted by ``ok``."""
    def valid(value: object) -> bool:
        items = value.tolist() if isinstance(value, np.ndarray) and value.dtype.kind == "U" else value
        return (isinstance(items, (list, tuple)) and (count is None or len(items) == count)
                and all(isinstance(v, str) and ok(v) for v in items))
    return valid


def model_text(one_line: bool) -> Callable[[object], bool]:
    """BondGraph name and description: text without control characters (a name one line, <= 256 characters)."""
    def valid(value: object) -> bool:
        if not isinstance(value, str) or NEVER_IN_TEXT.search(value) or any(ord(c) & 0xFFFF >= 0xFFFE for c in value):
            return False
        return not one_line or (len(value) <= 256 and not any(c in value for c in "\t\n\r\u2028\u2029"))
    return valid


def compared(value: object) -> bool:
    """relative_error: "anything but a number, a word or None is a ParameterError" (True and False are words)."""
    return value is None or isinstance(value, (str, numbers.Number, np.bool_))


def row(value: object) -> bool:
    """comparison_table rows: "(quantity, expected, computed, note)": text, two values, text."""
    return isinstance(value, (tuple, list)) and len(value) == 4 and isinstance(value[0], str) and \
        isinstance(value[3], str) and compared(value[1]) and compared(value[2])


def rows(value: object) -> bool:
    """comparison_table: "rows : iterable of (quantity, expected, computed, note)"."""
    if isinstance(value, np.ndarray):
        return value.size == 0
    return isinstance(value, (list, tuple)) and all(row(r) for r in value)


def square(value: object) -> bool:
    """stability: "a square state matrix" of finite numbers."""
    try:
        array = np.asarray(value) if isinstance(value, (np.ndarray, list, tuple)) else None
    except ValueError:  # rows of different lengths
        return False
    return (array is not None and array.dtype.kind in "iuf" and array.ndim == 2 and array.shape[0] == array.shape[1]
            and array.size > 0 and bool(np.all(np.isfinite(array))))


def matrix(shape: tuple[int, int]) -> Callable[[object], bool]:
    """LinearSystem: "A is n x n, B n x m, C p x n and D p x m", of finite real numbers."""
    return lambda value: (isinstance(value, np.ndarray) and value.dtype.kind in "iuf" and value.shape == shape
                          and bool(np.all(np.isfinite(value))))


def grid_from_zero(value: object) -> bool:
    """step_metrics T: "The time grid (equally spaced, from 0) or the final time"."""
    found = numbers_of(value)
    if end_time(value):
        return True
    if found is None or len(found) < 2 or not times(2)(value) or found[0] != 0:
        return False
    steps = np.diff(np.asarray(found, dtype=float))
    return bool(np.allclose(steps, steps[0]))


#: What the documentation allows, for the arguments that take more than a model (see each docstring).
VALID: dict[str, Callable[[object], bool]] = {
    "simulate t": span,  # simulate: "The end time ..., or the increasing times"
    "simulate x0": optional(lambda v: mapping(STATES, finite)(v) or vector(2)(v)),  # "missing states are 0"
    "simulate x0 (solve_ivp)": optional(lambda v: mapping(STATES, finite)(v) or vector(2)(v)),
    "simulate u": lambda v: signal(v) or mapping(INPUTS, signal, every=True)(v),  # "that signal alone"
    "simulate u value": signal,
    "simulate method": optional(one_of(*METHODS)),
    "simulate rtol": optional(between(0.0, 1.0)),  # tolerances; "Default rtol: 1e-8"
    "simulate atol": optional(lambda v: (finite(v) and v >= 0) or vector(2, lambda x: finite(x) and x >= 0)(v)),
    "simulate parameters": optional(mapping(PARAMETERS, finite)),
    "simulate parameters (solve_ivp)": optional(mapping(PARAMETERS, finite)),
    "simulate parameter value": finite,
    "simulate t_eval": optional(times(1, (0.0, 1.0))),  # "Times at which to report the response"
    "simulate t_eval (solve_ivp)": optional(times(1, (0.0, 1.0))),
    "simulate max_step": lambda v: real(v) and v > 0,  # "Largest step of the solver", default math.inf
    "simulate progress": optional(flag),  # "None (the default) ..., True always, False never"
    "simulate max_steps": optional(lambda v: real(v) and v >= 1 and (not finite(v) or float(v).is_integer())),  # a
    # whole number of steps; "math.inf sets no bound", and so does an integer too large for a float
    "simulate max_memory": lambda v: real(v) and v > 0,  # "The most memory, in bytes, the result may take"
    "simulate a LinearSystem, t": span,
    "simulate a LinearSystem, x0": optional(lambda v: mapping(STATES, finite)(v) or vector(2)(v)),
    "simulate a LinearSystem, u": lambda v: signal(v) or mapping(INPUTS, signal, every=True)(v),
    "simulate a LinearSystem, parameters": lambda v: v is None or (isinstance(v, Mapping) and not v),  # "a
    # LinearSystem has numeric matrices": no parameters to give
    "step_response input": one_of("u_V"),  # "input : str  The input that steps"
    "step_response timepts": span,  # "End time or times, as ``t`` of simulate"
    "step_response amplitude": finite,  # "Height of the step"
    "find_equilibrium u": optional(lambda v: finite(v) or mapping(INPUTS, finite)(v)),  # "a number alone ..."
    "find_equilibrium guess": optional(lambda v: mapping(STATES, finite)(v) or vector(2)(v)),
    "find_equilibrium parameters": optional(mapping(PARAMETERS, finite)),
    "StateEquations.linearize at": optional(mapping((*STATES, *INPUTS, "t"), finite)),
    "StateEquations.linearize parameters": optional(mapping(PARAMETERS, finite)),
    "StateEquations.numeric parameters": optional(mapping(PARAMETERS, finite)),
    "NumericModel.rhs t": finite,  # NumericModel: "t a finite number"
    "NumericModel.rhs x": vector(2),  # "x one finite value per state"
    "NumericModel.rhs u": optional(vector(1)),  # "u one per input (or None: all 0)"
    "NumericModel.output t": finite,
    "NumericModel.output x": vector(2),
    "NumericModel.jacobian x": vector(2),
    "transfer_function input": channel(INPUTS, default=True),  # "Names (or indices); default: the only one"
    "transfer_function output": channel(OUTPUTS, default=True),
    "transfer_function minimal": flag,
    "step_metrics input": channel(INPUTS, default=True),
    "step_metrics settling": between(0.0, 1.0),  # "The settling band ... 0.02 (the 2 % band)"
    "step_metrics timepts": optional(grid_from_zero),
    "step_metrics timepts_num": optional(
        lambda v: isinstance(v, (int, np.integer)) and not flag(v) and 2 <= v <= 10**7
    ),
    "step_metrics rise": lambda v: (isinstance(v, (tuple, list)) and len(v) == 2 and all(finite(x) for x in v)
                                    and 0 <= v[0] < v[1] <= 1),  # "The rise-time limits, as fractions"
    "frequency_response omega": optional(lambda v: (finite(v) and v >= 0) or (  # "a number or a sequence of
        numbers_of(v) is not None and np.ndim(v) <= 1 and all(finite(x) and x >= 0 for x in numbers_of(v)))),  # 0+"
    "frequency_response output": channel(OUTPUTS, default=True),
    "pole_zero output": channel(OUTPUTS, default=True),
    "stability system": square,
    "closed_loop controller": finite,  # "Numbers are constant gains"
    "closed_loop sensor": finite,
    "closed_loop reference": finite,
    "closed_loop integrate_output": flag,
    "closed_loop output": channel(OUTPUTS, default=True),
    "gain K": finite,
    "pd K": finite,
    "pd z": finite,
    "gain_for_damping zeta": between(0.0, 1.0, closed_low=True),
    "gain_for_damping k_max": optional(lambda v: finite(v) and v > 0),
    "step_grid settling": between(0.0, 1.0),
    "relative_error expected": compared,
    "relative_error computed": compared,
    "comparison_table rows": rows,
    "comparison_table a row": row,
    "comparison_table a value": compared,
    "comparison_table names": names_of(lambda v: True, 2),  # "names : (str, str)"
    "comparison_table notes": flag,
    "LinearSystem A": matrix((2, 2)),
    "LinearSystem D": matrix((2, 1)),
    "LinearSystem states": names_of(lambda v: True, 2),  # "named states": text labels
    "LinearSystem operating_point": optional(mapping((*STATES, *INPUTS), finite)),
    "LinearSystem name": lambda v: isinstance(v, str),  # "name is the model's"
    "LinearSystem.hidden_modes input": optional(one_of(*INPUTS)),
    "LinearSystem.hidden_modes output": optional(one_of(*OUTPUTS)),
    "LinearSystem.transfer_function input": one_of(*INPUTS),
    "SimulationResult t": times(2),  # "The times, shape (n_t,)": two columns of x here
    "SimulationResult x": lambda v: isinstance(v, np.ndarray) and v.dtype.kind in "iuf" and v.shape == (1, 2),
    "SimulationResult states": names_of(lambda v: True, 1),
    "SimulationResult method": lambda v: isinstance(v, str),  # "method, method_reason, message and name are text"
    "SimulationResult success": flag,
    "SimulationResult stats": optional(lambda v: isinstance(v, Mapping) and all(
        isinstance(k, str) and isinstance(x, (int, np.integer)) and not flag(x) for k, x in v.items())),
    "BondGraph name": model_text(one_line=True),
    "BondGraph description": model_text(one_line=False),
    "BondGraph parameters": optional(lambda v: isinstance(v, Mapping) and all(
        parameter_name(k) and model_value(x) for k, x in v.items())),  # "name -> number, or None"
    "BondGraph.add name": plain_name,
    "BondGraph.add kind": one_of(*VALUED_KINDS),  # the kinds that take a value
    "BondGraph.add value": model_value,
    "BondGraph.add params": optional(lambda v: isinstance(v, Mapping) and all(
        parameter_name(k) and v[k] is not None and model_value(v[k]) for k in v)),
    "BondGraph.add domain": optional(one_of(*DOMAINS)),
    "BondGraph.add law": optional(expression),
    "BondGraph.add input": optional(parameter_name),
    "BondGraph.add monotone": flag,
    "BondGraph.add_aux_state name": lambda v: parameter_name(v) and v not in ELEMENTS,
    "BondGraph.add_aux_state bond": lambda v: isinstance(v, (tuple, list)) and list(v) == ["J", "L1"],
    "BondGraph.add_aux_state var": one_of("e", "f"),
    "BondGraph.set_outputs": names_of(output),
    "BondGraph.set_outputs a name": output,
    "BondGraph.set_parameter name": parameter_name,
    "BondGraph.set_parameter value": model_value,
    "BondGraph.element": one_of(*ELEMENTS),
    "BondGraph.bond": one_of("V"),  # the one bond into J
    "BondGraph.bonds_of": one_of(*ELEMENTS),
    "BondGraph.with_element name": one_of("R1", "L1", "C1"),  # the elements that take a value
    "BondGraph.with_element value": model_value,
    "BondGraph.with_element params": optional(lambda v: isinstance(v, Mapping) and all(
        parameter_name(k) and v[k] is not None and model_value(v[k]) for k in v)),
    "derive_equations outputs": optional(lambda v: names_of(output)(v) and len(set(v)) == len(v)),  # type: ignore
}


def judged(name: str, value: object) -> None:
    """A value the documentation allows may be taken; any other is refused with a documented error."""
    if VALID.get(name, never)(value):
        refused_or_done(name, value)
        return
    try:
        CALLS[name](value)
    except BondGraphError as error:
        message = str(error)
        assert message.strip() and len(message) < 2000, f"{name} with {value!r}: {message[:200]!r}"
        return
    raise AssertionError(f"{name}: the wrong value {value!r} was accepted")


def refused_or_done(name: str, value: object) -> None:
    """The call succeeds, or raises a BondGraphError subclass with a message; nothing else."""
    try:
        CALLS[name](value)
    except BondGraphError as error:
        message = str(error)
        assert message.strip() and len(message) < 2000, f"{name} with {value!r}: {message[:200]!r}"


#: Calls that search a root locus for each wrong value: over half a second in all, so the full tier's.
SLOW_CALLS = {"gain_for_damping open_loop", "gain_for_damping zeta", "gain_for_damping k_max"}


@pytest.mark.parametrize(
    "name", [pytest.param(name, marks=pytest.mark.slow) if name in SLOW_CALLS else name for name in CALLS]
)
def test_every_wrong_value_is_refused_with_a_documented_error(name: str) -> None:
    for value in WRONG:
        judged(name, value)


@pytest.mark.parametrize("name", list(CALLS))
@fixed(6)
@given(data=st.data())
def test_random_wrong_values_are_refused_with_a_documented_error(name: str, data: st.DataObject) -> None:
    judged(name, data.draw(quick_wrong if name in SLOW_WHEN_VALID else wrong, label="value"))


#: Values of a type no argument takes: each is refused as a TypeError (and a BondGraphError) everywhere.
NO_TYPE = [Opaque(), object, b"x", 1 + 2j]


@pytest.mark.parametrize("name", list(CALLS))
def test_a_value_of_no_type_any_argument_takes_is_a_type_error(name: str) -> None:
    for value in NO_TYPE:
        if VALID.get(name, never)(value):
            continue  # a complex number is a value to compare (relative_error)
        with pytest.raises(BondGraphError) as caught:
            CALLS[name](value)
        assert isinstance(caught.value, TypeError), f"{name} with {value!r}: {type(caught.value).__name__}"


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
    refused(ParameterError, r"^timepts: expected .* equally spaced",
            lambda: bgt.step_metrics(plant(), timepts=[0.0, 1.0, 5.0]))
    refused(ParameterError, r"^timepts: expected a positive, finite end time",
            lambda: bgt.step_metrics(plant(), timepts=-1.0))
    refused(ParameterError, r"^timepts_num: expected an integer from 2",
            lambda: bgt.step_metrics(plant(), timepts=5.0, timepts_num=1))
    refused(ParameterError, r"^omega: expected frequencies", lambda: bgt.frequency_response(plant(), [-1.0]))
    refused(ParameterError, r"^zeta: expected a damping ratio with 0 <= zeta < 1, found 1.5",
            lambda: bgt.gain_for_damping(plant(), 1.5))
    refused(ParameterError, r"^k_max: expected a positive, finite gain, found -1",
            lambda: bgt.gain_for_damping(plant(), 0.5, k_max=-1))
    refused(ParameterError, r"^K: expected a finite gain, found nan", lambda: bgt.gain_controller(math.nan))
    refused(ParameterError, r"^z: expected a finite zero, found str '1'", lambda: bgt.pd_controller(1.0, "1"))
    refused(ParameterError, r"^minimal: expected True or False, found str 'yes'",
            lambda: bgt.transfer_function(plant(), minimal="yes"))
    refused(ParameterError, r"^rows\[0\]: expected \(quantity, expected, computed, note\)",
            lambda: comparison_table([("q", 1.0)]))
    refused(ParameterError, r"^expected: expected a number, a complex number, a word",
            lambda: relative_error([1.0], 1.0))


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
    assert complex(bgt.gain_controller(number)(1j)) == 2.0 and complex(bgt.pd_controller(number, number)(0.0)) == 4.0
    metrics = bgt.step_metrics(plant(), timepts=number * 5, timepts_num=np.int64(2001), settling=np.float32(0.05))
    assert metrics.window == 10.0
    assert bgt.frequency_response(plant(), [number]).omega.tolist() == [2.0]
    assert bgt.closed_loop(plant(), number, sensor=number, reference=number).ninputs == 1
    assert relative_error(number, 3.0) == 0.5 and relative_error(np.complex128(2.0), 2.0) == 0.0
    assert "2" in comparison_table([("q", number, np.float64(2.5), "")])
    bg = bgt.BondGraph("m", parameters={"k": number}).add("R1", "R", value=number)
    assert bg.element("R1").value == 2 and type(bg.element("R1").value) in (int, float)
    assert type(bg.parameters["k"]) in (int, float)
    assert bgt.derive_equations(rlc().with_element("R1", value=number)).linearize().A[0, 0] == -4.0


def test_numpy_booleans_are_accepted_where_booleans_are() -> None:
    assert bgt.simulate(eqs(), 0.2, u=WAVE, progress=np.bool_(False)).success
    assert bgt.transfer_function(plant(), minimal=np.bool_(True)).ninputs == 1
    assert bgt.closed_loop(plant(), integrate_output=np.bool_(True)).ninputs == 1
    assert comparison_table([("q", 1.0, 1.0, "a note")], notes=np.bool_(False)).count("a note") == 0
    assert bgt.BondGraph("m").add("R1", "R", law="e", monotone=np.bool_(True)).element("R1").monotone is True
    assert result(success=np.bool_(True)).success is True


def test_numpy_integers_are_parameter_values_like_floats() -> None:
    """``np.int64`` was refused where ``np.float64`` was accepted: both are numbers."""
    for number in (np.int64(3), np.float64(3.0)):
        assert eqs().numeric({"R1": number}).rhs(0.0, [1.0, 0.0], [0.0])[0] == -6.0
        assert bgt.BondGraph("m").add("R1", "R", value=number).element("R1").value == 3
