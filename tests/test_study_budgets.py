"""Studies estimate their memory before they allocate it, and their runs keep the simulations' step budget.

A sweep grid, a Monte Carlo sample, a Sobol sample, the sensitivities of a
long report grid and a fit's Jacobian are each estimated from their sizes
before anything of that size is made, and refused past ``max_memory`` with
the estimate in the message; the runs of every study stop at ``max_steps``.
The cases that used to allocate gigabytes run in an interpreter whose
address space is capped, each under a time limit that only stops a case
which would hang; that a case is refused before it allocates is told by
the peak memory of the interpreter, not by its time.
"""

from __future__ import annotations

import numpy as np
import pytest
from limits import run_cases, within

import bondgraph as bgt
from bondgraph.errors import BudgetError

GB = 10**9
SLOW_FIXTURES = ("capped",)  # marks its users slow (tests/conftest.py): a fresh interpreter runs the cases
SETUP = """
import numpy as np
import bondgraph as bgt
rlc = bgt.derive_equations(bgt.load_model("rlc_series"))
grid = np.linspace(1.0, 2.0, 1000)
"""

CASES = """
@case
def sweep_of_a_1000_cubed_grid():
    return bgt.sweep(rlc, {"R1": grid, "L1": grid / 2, "C1": grid / 10}, 5.0, u=1.0).attrs["runs"]

@case
def sweep_of_a_1000_squared_grid_at_201_times():
    return bgt.sweep(rlc, {"R1": grid, "L1": grid / 2}, np.linspace(0.0, 5.0, 201), u=1.0).attrs["runs"]

@case
def monte_carlo_of_1e9_runs():
    return bgt.monte_carlo(rlc, {"R1": lambda rng, k: rng.uniform(1.0, 2.0, k)}, 5.0, u=1.0, n=10**9).attrs["runs"]

@case
def sobol_of_2_to_the_30_samples():
    return bgt.sobol(rlc, {"R1": (1.0, 3.0)}, output="C1.e", t=1.0, u=1.0, n=2**30).runs

@case
def sensitivity_at_1e7_times():
    return bgt.sensitivity(rlc, ["R1"], np.linspace(0.0, 1.0, 10**7), u={"u_V": 1.0}).t.size

@case
def fit_of_3e6_data_values():
    times = np.linspace(0.0, 5.0, 3 * 10**6)
    data = {"C1.e": 1.0 - np.exp(-2.0 * times)}
    return bgt.fit(rlc, data, {"R1": (1.0, 3.0), "C1": (0.05, 0.2)}, t=times, u={"u_V": 1.0}).estimates
"""


@pytest.fixture(scope="module")
def capped() -> dict[str, dict[str, object]]:
    return run_cases(SETUP, CASES, seconds=20.0, memory=3 * GB)


def _refused(found: dict[str, object]) -> str:
    assert found.get("error") == "BudgetError", found
    assert found["budget"] == "max_memory" and found["limit"] == 2**30
    assert float(found["peak_bytes"]) < 1 * GB  # refused before allocating
    return str(found["message"])


def per_run(swept: int, times: int, outputs: int, states: int) -> int:
    """The documented estimate of a run of a study, in bytes: 8 per number, 1024 for a failed run's message."""
    numbers = 4 * swept + 2 * outputs * times + 3 * states + 1
    return 8 * numbers + 4 * 256


def test_a_1000_cubed_sweep_is_refused_before_its_grid_is_built(capped: dict[str, dict[str, object]]) -> None:
    message = _refused(capped["sweep_of_a_1000_cubed_grid"])
    needed = 10**9 * per_run(3, 1001, 2, 2)  # 33208 bytes a run: 1001 times of L1.f and C1.e
    assert capped["sweep_of_a_1000_cubed_grid"]["needed"] == needed
    assert "1000000000 runs of 2 output(s) at 1001 report times" in message and "33.2 TB" in message


def test_a_1000_squared_sweep_is_refused_with_its_estimate(capped: dict[str, dict[str, object]]) -> None:
    message = _refused(capped["sweep_of_a_1000_squared_grid_at_201_times"])
    assert capped["sweep_of_a_1000_squared_grid_at_201_times"]["needed"] == 10**6 * per_run(2, 201, 2, 2)
    assert "7.58 GB" in message and "raise max_memory=" in message


def test_a_monte_carlo_of_1e9_runs_is_refused_before_anything_is_drawn(capped: dict[str, dict[str, object]]) -> None:
    message = _refused(capped["monte_carlo_of_1e9_runs"])
    assert capped["monte_carlo_of_1e9_runs"]["needed"] == 10**9 * per_run(1, 1001, 2, 2)
    assert message.startswith("monte_carlo of model 'rlc_series': 1000000000 runs")


def test_a_sobol_sample_too_large_is_refused_before_it_is_sampled(capped: dict[str, dict[str, object]]) -> None:
    message = _refused(capped["sobol_of_2_to_the_30_samples"])
    # 3 * 2**30 runs of one parameter (2 numbers each), the base sequence (4 a sample), and SALib's bootstrap:
    # 100 resamples of the index and 7 arrays, 8 bytes each, a base sample
    n = 2**30
    assert capped["sobol_of_2_to_the_30_samples"]["needed"] == 8 * (3 * n * 2 + 4 * n) + n * 8 * 8 * 100
    assert "n = 1073741824 base samples (3221225472 runs of 1 parameters)" in message


def test_sensitivities_at_too_many_times_are_refused_before_the_solve(capped: dict[str, dict[str, object]]) -> None:
    message = _refused(capped["sensitivity_at_1e7_times"])
    # z = [x, S] of 2 + 2 numbers, kept twice; t; x; y and dy/dp (2 outputs x 2) twice: 19 numbers and 300 bytes
    # a time, and LSODA's 4 x 4 matrices (6 numbers an element)
    assert capped["sensitivity_at_1e7_times"]["needed"] == 10**7 * (8 * 19 + 300) + 6 * 8 * 16
    assert "sensitivity equations (2 states x 1 parameters and 2 outputs) at 10000000 report times" in message


def test_a_fit_too_large_for_its_jacobian_is_refused_before_any_simulation(
    capped: dict[str, dict[str, object]],
) -> None:
    message = _refused(capped["fit_of_3e6_data_values"])
    assert "3000000 data values (3000000 times x 1 outputs) by 2 parameters" in message
    assert "the residuals' Jacobian" in message


# -- the budgets as arguments, in this process -----------------------------------------------------
@pytest.fixture(scope="module")
def spring() -> bgt.StateEquations:
    return bgt.derive_equations(bgt.load_model("nonlinear_spring"))


@pytest.fixture(scope="module")
def rlc() -> bgt.StateEquations:
    return bgt.derive_equations(bgt.load_model("rlc_series"))


def test_max_memory_raises_the_budget_of_a_study(rlc: bgt.StateEquations) -> None:
    grid = {"R1": np.linspace(1.0, 2.0, 100)}
    needed = 100 * per_run(1, 1001, 2, 2)
    with pytest.raises(BudgetError) as caught:
        bgt.sweep(rlc, grid, 20.0, u=1.0, max_memory=needed - 1)
    assert caught.value.needed == needed
    study = bgt.sweep(rlc, grid, 20.0, u=1.0, max_memory=needed)
    assert study.attrs["runs"] == 100 and study.attrs["failed"] == 0
    final = study["C1.e"].isel(time=-1).values
    np.testing.assert_allclose(final, 1.0, atol=1e-6)  # charged to the 1 V of the source: e^(-R t / 2L) < 3e-9


def test_every_run_of_a_study_stops_at_its_step_budget(spring: bgt.StateEquations) -> None:
    with within(30.0):
        study = bgt.sweep(spring, {"K.k": [4.0, 5.0]}, 10.0, u={"F": 1e300}, method="LSODA", max_steps=200,
                          executor="serial")
    errors = study["error"].values.tolist()
    assert all("spent its budget of 200 steps" in e for e in errors), errors
    with within(30.0):
        drawn = bgt.monte_carlo(spring, {"K.k": lambda rng, n: rng.uniform(3.0, 5.0, n)}, 10.0, u={"F": 1e300},
                                n=2, method="LSODA", max_steps=200, executor="serial", seed=1)
    assert drawn.attrs["failed"] == 2


def test_sensitivities_fits_and_sobol_stop_at_their_step_budget(spring: bgt.StateEquations) -> None:
    forced = {"F": 1e300}  # the solver cannot advance: each of these used to run on
    with within(30.0), pytest.raises(BudgetError, match=r"sensitivity equations.*budget of 200 steps"):
        bgt.sensitivity(spring, ["K.k"], 10.0, u=forced, max_steps=200)
    times = np.linspace(0.0, 10.0, 11)
    with within(30.0), pytest.raises(BudgetError, match=r"^fit: a simulation of the fit stopped") as caught:
        bgt.fit(spring, {"K.q": np.zeros(11)}, {"K.k": (3.0, 5.0)}, t=times, u=forced, max_steps=200)
    assert caught.value.budget == "max_steps" and caught.value.needed == 200
    with within(30.0), pytest.raises(BudgetError, match="budget of 200 steps"):
        bgt.sobol(spring, {"K.k": (3.0, 5.0)}, output="K.q", t=10.0, u=forced, n=8, max_steps=200)
