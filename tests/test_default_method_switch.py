"""The default method of simulate watches its steps and switches to an implicit one when the model grows stiff.

The model: a tank whose level ``(q/A)**(1/3)`` (pressure ``rg`` times it)
drains through an orifice ``f = Cd*sqrt(e)`` and is fed at a constant rate
``u``. At the start (``q = 1``) it is slow, ``d(dq/dt)/dq = -0.23 1/s``, so
the method chosen at the start is RK45; it settles at the small volume
``q* = A (u / (Cd sqrt(rg)))**6``, where the slope of the outflow is
``-(1/6) u / q*``: RK45 is held there at steps of ``3/|lambda|``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from bondgraph import BondGraph, derive_equations, load_model, simulate

A, RG, CD = 2.0, 9.81, 0.5
FEED = 0.1 * CD * math.sqrt(RG / A ** (1 / 3))  # a tenth of the outflow at q = 1
SETTLED = A * (FEED / (CD * math.sqrt(RG))) ** 6  # outflow = feed: 1e-6 of the start


def tank() -> BondGraph:
    bg = BondGraph("tank").add("Q", "Sf", input="u").add("J", "0")
    bg.add("T", "C", law="rg*(q/A)**(1/3)", params={"A": A, "rg": RG})
    bg.add("O", "R", conductance_law="Cd*sqrt(e)", params={"Cd": CD})
    for tail, head in [("Q", "J"), ("J", "T"), ("J", "O")]:
        bg.connect(tail, head)
    return bg


def reference(times: np.ndarray) -> np.ndarray:
    """The tank's volume by LSODA at rtol 1e-10 on the rate written out by hand."""

    def rate(t: float, q: np.ndarray) -> np.ndarray:
        return FEED - CD * np.sqrt(RG * np.cbrt(q / A))

    solution = solve_ivp(rate, (0.0, float(times[-1])), [1.0], method="LSODA", rtol=1e-10, atol=1e-14,
                         t_eval=times)
    assert solution.success
    return np.asarray(solution.y[0])


def test_the_settled_volume_is_a_millionth_of_the_start() -> None:
    assert math.isclose(SETTLED, 1e-6, rel_tol=1e-12)


def test_a_tank_that_grows_stiff_switches_to_lsoda_and_finishes_in_few_evaluations() -> None:
    """RK45 alone takes over 600 000 evaluations to t = 15 (it stops at its budget of steps here)."""
    eqs = derive_equations(tank())
    result = simulate(eqs, 20.0, x0={"T.q": 1.0}, u={"u": FEED}, max_steps=5000)
    assert result.method == "LSODA"
    assert result.method_reason.startswith("switched from RK45 to LSODA at t = ")
    assert "stiff" in result.method_reason and "the step fell to" in result.method_reason
    assert "at the start, not stiff" in result.method_reason
    stats = result.stats
    assert stats["nfev"] <= 20_000
    assert stats["nfev"] == stats["RK45.nfev"] + stats["LSODA.nfev"] > stats["RK45.nfev"] > 0
    assert stats["steps"] == stats["RK45.steps"] + stats["LSODA.steps"] == result.t.size - 1
    assert np.all(np.diff(result.t) > 0)  # the switch's time once
    assert result.t[0] == 0.0 and result.t[-1] == 20.0
    expected = reference(result.t)
    assert np.max(np.abs(result["T.q"] - expected)) < 1e-5
    assert result["T.q"][-1] == pytest.approx(SETTLED, rel=1e-4)


def test_a_switch_keeps_the_report_times_on_both_sides() -> None:
    times = np.linspace(0.0, 20.0, 41)
    result = simulate(derive_equations(tank()), 20.0, x0={"T.q": 1.0}, u={"u": FEED}, t_eval=times, max_steps=5000)
    assert result.method == "LSODA"
    switched = float(result.method_reason.split("at t = ")[1].split(":")[0])
    assert 0.0 < switched < 20.0
    np.testing.assert_array_equal(result.t, times)
    assert np.max(np.abs(result["T.q"] - reference(times))) < 1e-5
    assert result.stats["steps"] == -1 and result.stats["nfev"] <= 20_000


def test_a_method_given_by_the_caller_is_not_switched() -> None:
    """RK45 named by the caller stays RK45: here it spends the budget of steps."""
    from bondgraph.errors import BudgetError

    with pytest.raises(BudgetError, match="RK45"):
        simulate(derive_equations(tank()), 20.0, x0={"T.q": 1.0}, u={"u": FEED}, method="RK45", max_steps=1000)


def test_a_smooth_model_that_is_not_stiff_keeps_rk45_and_its_numbers() -> None:
    """The series RLC (L = 0.5, R = 2, C = 0.1) driven by sin(3 t).

    Its charge is checked against the closed form of the forced response:
    dp/dt = sin(3t) - 4 p - 10 q, dq/dt = 2 p, i.e. q'' + 4 q' + 20 q = 2 sin(3 t).
    """
    eqs = derive_equations(load_model("rlc_series"))
    times = np.linspace(0.0, 8.0, 81)
    chosen = simulate(eqs, 8.0, u={"u_V": "sin(3*t)"}, t_eval=times)
    given = simulate(eqs, 8.0, u={"u_V": "sin(3*t)"}, t_eval=times, method="RK45")
    assert chosen.method == "RK45" and chosen.method_reason.startswith("not stiff")
    assert "switched" not in chosen.method_reason
    np.testing.assert_array_equal(chosen.x, given.x)
    assert set(chosen.stats) == {"nfev", "njev", "nlu", "steps"}
    # the particular solution a sin 3t + b cos 3t: (20 - 9) a - 12 b = 2, 12 a + (20 - 9) b = 0
    a, b = np.linalg.solve([[11.0, -12.0], [12.0, 11.0]], [2.0, 0.0])
    # the homogeneous part exp(-2t) (c1 cos 4t + c2 sin 4t) from q(0) = 0, q'(0) = 2 p(0) = 0
    c1 = -b
    c2 = -(3 * a - 2 * c1) / 4
    q = a * np.sin(3 * times) + b * np.cos(3 * times) + np.exp(-2 * times) * (
        c1 * np.cos(4 * times) + c2 * np.sin(4 * times))
    assert np.max(np.abs(chosen["C1.q"] - q)) < 1e-7


def test_a_fast_oscillator_held_by_accuracy_is_not_switched() -> None:
    """A lightly damped hardening spring over 15 periods: many short steps, none held by stability."""
    bg = BondGraph("duffing").add("J", "1").add("M", "I", value=1.0).add("K", "C", law="100*q + 50*q**3")
    bg.add("B", "R", value=0.05)
    for head in ("M", "K", "B"):
        bg.connect("J", head)
    result = simulate(derive_equations(bg), 10.0, x0={"K.q": 1.0})
    assert result.method == "RK45" and "switched" not in result.method_reason


def test_the_benchmark_judges_each_nonlinear_model_by_its_ratio_to_the_fastest_scipy_method() -> None:
    from benchmarks import run
    from benchmarks.bench_stiffness import CASES
    from benchmarks.common import RunResult

    seconds = {"1.default": 0.03, "1.fastest": 0.01, "2.default": 0.05, "2.fastest": 0.01}
    measured = run.Measurement([RunResult(seconds, {}, 100.0, "ok", dict(seconds))], 600.0)
    rows = run.stiffness_rows(run.Rows({"stiffness": measured}, "cpu"))
    assert len(rows) == len(CASES) >= 12
    assert [run.verdict(row) for row in rows[:3]] == ["met", "MISSED by 1.67x", "MISSED (failed)"]
    assert all(row.number == 15 and row.limit == 3.0 for row in rows)
