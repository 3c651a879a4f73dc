"""Every simulation runs under a budget of solver steps and of memory (``max_steps=``, ``max_memory=``).

Each case here used to run on with its memory growing, allocate gigabytes,
or answer with a misleading message. A case that could run away is run
under a time limit (and, where it could allocate, in a fresh interpreter
whose address space is capped), so that it fails instead of hanging when
the budgets are missing; the limits are hang guards, ten times and more the
time a case takes. How much work a case did is told by counts (steps, reads
of the inputs), never by its time.
"""

from __future__ import annotations

import inspect
import math

import numpy as np
import pytest
from limits import run_cases, within

import bondgraph as bgt
from bondgraph import ParameterError
from bondgraph.errors import BudgetError
from bondgraph.simulation import budget

GB = 10**9
SLOW_FIXTURES = ("capped",)  # marks its users slow (tests/conftest.py): a fresh interpreter runs the cases


@pytest.fixture(scope="module")
def spring() -> bgt.StateEquations:
    return bgt.derive_equations(bgt.load_model("nonlinear_spring"))  # m = 1, k = 4, k3 = 1, b = 0.2


@pytest.fixture(scope="module")
def rlc() -> bgt.StateEquations:
    return bgt.derive_equations(bgt.load_model("rlc_series"))  # R = 2, L = 0.5, C = 0.1


# -- cases that allocate or run away: in a capped interpreter ---------------------------------------
SETUP = """
import numpy as np
import bondgraph as bgt
rlc = bgt.derive_equations(bgt.load_model("rlc_series"))
spring = bgt.derive_equations(bgt.load_model("nonlinear_spring"))
"""

CASES = """
@case
def midpoint_over_1e7_s():
    r = bgt.simulate(rlc, 1e7, u={"u_V": 1.0}, method="midpoint", progress=False)
    gaps = np.diff(r.t)
    return {"times": int(r.t.size), "gaps": [float(gaps.min()), float(gaps.max())], "steps": int(r.stats["steps"]),
            "final": r.x[:, -1].tolist()}

def refusal(simulation, force):
    # the BudgetError of simulation(u), and the times at which it read its input, of value force
    reads = []
    def counting(t):
        reads.append(float(t))
        return force
    try:
        simulation({"F": counting})
    except bgt.errors.BudgetError as error:
        return {"budget": error.budget, "needed": error.needed, "message": error.message, "reads": reads}
    return {"reads": reads}

@case
def midpoint_newton_over_1e4_s():
    return refusal(lambda u: bgt.simulate(spring, 1e4, u=u, method="midpoint", progress=False), 1.0)

@case
def t_eval_of_2e7_times():
    return bgt.simulate(rlc, 1.0, u={"u_V": "sin(t)"}, t_eval=np.linspace(0.0, 1.0, 2 * 10**7), progress=False).t.size

@case
def lsoda_forced_at_1e300():
    return refusal(lambda u: bgt.simulate(spring, 10.0, u=u, method="LSODA", progress=False), 1e300)

@case
def exact_response_reported_from_1e6_s():
    times = np.linspace(1e6, 1e6 + 1.0, 11)
    return bgt.simulate(rlc, 1e6 + 1.0, u={"u_V": "sin(t)"}, method="control", t_eval=times).t.size
"""


@pytest.fixture(scope="module")
def capped() -> dict[str, dict[str, object]]:
    return run_cases(SETUP, CASES, seconds=20.0, memory=3 * GB)


def test_the_midpoint_rule_stores_only_a_bounded_grid_of_report_times(capped: dict[str, dict[str, object]]) -> None:
    found = capped["midpoint_over_1e7_s"]
    assert "value" in found, found
    value = found["value"]
    assert isinstance(value, dict)
    # 10**4 report intervals of 1000 s each, every one of the same whole number of steps, no longer than the
    # default step 2 pi / (100 |lambda|) with |lambda| = sqrt(20) (s^2 + 4 s + 20): at least 1e7 / h steps.
    assert value["times"] == 10_001
    np.testing.assert_allclose(value["gaps"], [1000.0, 1000.0], rtol=1e-9)
    h = 2 * math.pi / (100 * math.sqrt(20))
    assert value["steps"] % 10_000 == 0 and value["steps"] >= 1e7 / h
    np.testing.assert_allclose(value["final"], [0.0, 0.1], atol=1e-9)  # at rest, q = C u: a fixed point of the rule
    assert found["peak_bytes"] < 1 * GB  # where every step used to be kept: 711 million of them


def test_the_midpoint_steps_are_refused_before_the_first_one(capped: dict[str, dict[str, object]]) -> None:
    found = capped["midpoint_newton_over_1e4_s"]["value"]
    assert isinstance(found, dict) and "budget" in found, found
    # h = 2 pi / (100 * 2) (|lambda| = 2 at rest): ceil(1e4 / h) = 318310 steps, reported as 9948 intervals of
    # ceil(318310 / 10**4) = 32 steps each.
    assert found["budget"] == "max_steps" and found["needed"] == 32 * 9948
    assert "318336 steps" in str(found["message"]) and "max_steps=" in str(found["message"])
    assert found["reads"] and set(found["reads"]) == {0.0}  # the input was read at the start only: no step


def test_report_times_too_many_to_hold_are_refused_before_any_work(capped: dict[str, dict[str, object]]) -> None:
    found = capped["t_eval_of_2e7_times"]
    assert found.get("error") == "BudgetError", found
    # 6 rows (t, L1.p, C1.q, u_V, L1.f, C1.e): the documented estimate, 2 x 8 bytes a number and 300 a time
    needed = 2 * 10**7 * (2 * 8 * 6 + 300)
    assert found["budget"] == "max_memory" and found["needed"] == needed and found["limit"] == 2**30
    assert "7.92 GB" in str(found["message"]) and "t_eval" in str(found["message"])
    assert float(found["peak_bytes"]) < 0.8 * GB  # the 160 MB of t_eval and the interpreter: nothing more


def test_a_solver_that_does_not_advance_stops_at_the_default_budget(capped: dict[str, dict[str, object]]) -> None:
    found = capped["lsoda_forced_at_1e300"]["value"]
    assert isinstance(found, dict) and "budget" in found, found
    assert found["budget"] == "max_steps" and found["needed"] == budget.MAX_STEPS == 50_000
    message = str(found["message"])
    assert "LSODA" in message and "reached only t = 0 of [0, 10]" in message and "raise max_steps=" in message
    # the work the budget allowed: the rates (each reads the input once) about once a step, never unbounded
    assert budget.MAX_STEPS <= len(found["reads"]) <= 2 * budget.MAX_STEPS


def test_the_steps_of_the_exact_response_before_its_first_report_time_are_counted(
    capped: dict[str, dict[str, object]],
) -> None:
    found = capped["exact_response_reported_from_1e6_s"]
    assert found.get("error") == "BudgetError", found
    # from t = 0 to t = 1e6 in steps of the report times' spacing, 0.1 s: 1e7 steps
    assert found["budget"] == "max_steps" and found["needed"] == 1e7
    assert "give report times from t = 0" in str(found["message"])


# -- the step budget: exact counts, in this process ---------------------------------------------------
def test_max_steps_allows_exactly_that_many_steps(spring: bgt.StateEquations) -> None:
    options = {"u": {"F": "sin(t)"}, "method": "RK45", "progress": False}
    needed = bgt.simulate(spring, 5.0, **options).stats["steps"]  # the solver's own record of its steps
    assert bgt.simulate(spring, 5.0, max_steps=needed, **options).stats["steps"] == needed
    with pytest.raises(BudgetError, match=f"spent its budget of {needed - 1} steps") as caught:
        bgt.simulate(spring, 5.0, max_steps=needed - 1, **options)
    assert caught.value.budget == "max_steps" and caught.value.limit == needed - 1


@pytest.mark.parametrize("method", ["BDF", "Radau", "LSODA"])
def test_every_solve_ivp_method_is_stopped_by_its_budget(spring: bgt.StateEquations, method: str) -> None:
    # A hardening spring forced at 1e100: the cubic force makes the solution oscillate ever faster.
    with within(20.0), pytest.raises(BudgetError) as caught:
        bgt.simulate(spring, 10.0, u={"F": 1e100}, method=method, progress=False, max_steps=300)
    assert caught.value.needed == 300 and "reached only t = " in caught.value.message


def test_step_response_passes_the_budgets_on(spring: bgt.StateEquations) -> None:
    with within(20.0), pytest.raises(BudgetError, match="budget of 200 steps"):
        bgt.step_response(spring, "F", 10.0, amplitude=1e300, method="LSODA", max_steps=200)


@pytest.mark.slow
def test_the_steps_kept_without_report_times_count_against_the_memory_budget(spring: bgt.StateEquations) -> None:
    options = {"u": {"F": "sin(t)"}, "method": "RK45", "progress": False, "max_memory": 50_000}
    with pytest.raises(BudgetError, match="keeps each of its steps when no report times are given") as caught:
        bgt.simulate(spring, 50.0, **options)
    # 2 states and 7 rows: 2 x 8 + 160 bytes of solve_ivp's record, and 2 x 8 x 7 + 300 of the result, a step
    assert caught.value.budget == "max_memory" and caught.value.needed <= 50_000
    assert caught.value.needed > 50_000 - (2 * 8 + 160 + 2 * 8 * 7 + 300)
    kept = bgt.simulate(spring, 50.0, t_eval=np.linspace(0.0, 50.0, 11), **options)  # no step is kept then
    assert kept.t.size == 11


@pytest.mark.slow
def test_an_implicit_solver_s_matrices_are_counted_before_it_starts() -> None:
    n = 300
    system = bgt.linear.LinearSystem(-np.eye(n), np.ones((n, 1)), np.eye(1, n), np.zeros((1, 1)),
                              tuple(f"x{i}" for i in range(n)), ("u",), ("y",))
    with pytest.raises(BudgetError, match="the 300 x 300 matrices of Radau") as caught:
        bgt.simulate(system, 1.0, u=1.0, method="Radau", t_eval=[0.5, 1.0], max_memory=2e6)
    assert caught.value.needed > 6 * 8 * n * n  # the Jacobian, the identity, the LU factors, real and complex
    explicit = bgt.simulate(system, 1.0, u=1.0, method="RK45", t_eval=[0.5, 1.0], max_memory=2e6)
    np.testing.assert_allclose(explicit["y"], 1 - np.exp(-explicit.t), rtol=1e-6)  # dx/dt = -x + 1


def test_the_budget_arguments_are_checked_and_documented(rlc: bgt.StateEquations) -> None:
    for bad in (0, -1, 2.5, float("nan"), "many", True):
        with pytest.raises(ParameterError, match="max_steps"):
            bgt.simulate(rlc, 1.0, u=1.0, max_steps=bad)
    for bad in (0, -5.0, float("nan"), "1 GB"):
        with pytest.raises(ParameterError, match="max_memory"):
            bgt.simulate(rlc, 1.0, u=1.0, max_memory=bad)
    assert bgt.simulate(rlc, 1.0, u=1.0, max_steps=math.inf, max_memory=math.inf).t.size == 1001
    signature = inspect.signature(bgt.simulate)
    assert signature.parameters["max_steps"].default is None  # each method's own default
    assert [budget.default_steps(m) for m in ("RK45", "DOP853", "LSODA", "Radau", "BDF", "midpoint")] == [
        50_000, 50_000, 50_000, 20_000, 20_000, 20_000]
    assert signature.parameters["max_memory"].default == 2**30
    for function in (bgt.simulate, bgt.sweep, bgt.monte_carlo, bgt.sensitivity, bgt.sobol, bgt.fit):
        assert {"max_steps", "max_memory"} <= set(inspect.signature(function).parameters), function
        assert "max_steps" in (function.__doc__ or "") or function is bgt.monte_carlo, function


# -- spans too short or too long: the real reason -----------------------------------------------------
def test_a_subnormal_end_time_is_refused_for_what_it_is(rlc: bgt.StateEquations) -> None:
    for method in (None, "LSODA", "Radau", "midpoint"):
        with within(20.0), pytest.raises(ParameterError, match="subnormal floats") as caught:
            bgt.simulate(rlc, 1e-320, u=1.0, method=method, progress=False)
        assert caught.value.names == ("t",) and "1e-320" in caught.value.message
    with pytest.raises(ParameterError, match="subnormal steps"):
        bgt.simulate(rlc, [0.0, 1e-320], u=1.0)
    short = bgt.simulate(rlc, 1e-300, u=1.0)  # the shortest span taken: report times of full precision
    np.testing.assert_allclose(short["L1.p"][-1], 1e-300, rtol=1e-9)  # p = u t at the start


def test_a_stable_model_over_a_span_too_long_for_its_steps_says_so(rlc: bgt.StateEquations) -> None:
    with pytest.raises(bgt.BondGraphError) as caught:
        bgt.simulate(rlc, 1e308, u=1.0)
    message = caught.value.message
    assert "unstable" not in message and "steps is 1e+305 s long" in message
    assert "slowest mode decays as exp(-2 t)" in message and "give a shorter span" in message  # Re lambda = -2


def test_an_unstable_model_says_when_it_overflows() -> None:
    growth = bgt.linear.LinearSystem(np.array([[1.0]]), np.ones((1, 1)), np.ones((1, 1)), np.zeros((1, 1)),
                              ("x",), ("u",), ("y",))
    with pytest.raises(bgt.BondGraphError, match=r"unstable \(eigenvalue 1\).*after about t = 710 s"):
        bgt.simulate(growth, 1000.0, x0=[1.0], u=0.0)  # exp(t) passes 1.8e308 at t = ln(1.8e308) = 709.8


def test_an_implicit_solver_whose_step_underflows_fails_with_a_bondgraph_error(spring: bgt.StateEquations) -> None:
    with within(20.0), pytest.raises(bgt.BondGraphError, match="the solver Radau failed at t ="):
        bgt.simulate(spring, 10.0, u={"F": 1e300}, method="Radau", progress=False)
