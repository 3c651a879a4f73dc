"""Parameter sweeps and Monte Carlo studies: their datasets, their numbers, their executors, their refusals."""

from __future__ import annotations

import math
import operator
import pickle
import socket
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np
import pytest

import bondgraph as bgt
from bondgraph.errors import BondGraphError, ParameterError
from bondgraph.numeric import numeric_model, parametric_model
from bondgraph.studies import monte_carlo, sweep
from bondgraph.studies.plan import Plan, fixed_values, task_for
from bondgraph.studies.runs import Chunk, evaluate

xr = pytest.importorskip("xarray")
stats = pytest.importorskip("scipy.stats")

TIMES = np.linspace(0.0, 2.0, 21)
SLOW_FIXTURES = ("cluster",)  # marks its users slow (tests/conftest.py): it starts a dask cluster


def rc(r: float = 2.0, c: float = 0.25) -> bgt.BondGraph:
    bg = bgt.BondGraph("rc").add("V", "Se", input="u").add("J", "1")
    bg.add("R1", "R", value=r).add("C1", "C", value=c)
    for tail, head in [("V", "J"), ("J", "R1"), ("J", "C1")]:
        bg.connect(tail, head)
    return bg


def log_capacitor() -> bgt.StateEquations:
    """dq/dt = (u - log(q + a))/R1: with a <= 0 the law is outside its domain at q = 0."""
    bg = bgt.BondGraph("logc", parameters={"a": 1.0}).add("V", "Se", input="u").add("J", "1")
    bg.add("R1", "R", value=1.0).add("C1", "C", law="log(q + a)")
    for tail, head in [("V", "J"), ("J", "R1"), ("J", "C1")]:
        bg.connect(tail, head)
    return bgt.derive_equations(bg, outputs=["C1.e"])


@pytest.fixture(scope="module")
def tilt() -> bgt.StateEquations:
    return bgt.derive_equations(bgt.load_model("tilt_mechanism"))


@pytest.fixture(scope="module")
def pendulum() -> bgt.StateEquations:
    return bgt.derive_equations(bgt.load_model("pendulum"))


@pytest.fixture(scope="module")
def cluster() -> Iterator[Any]:
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as lc, \
            distributed.Client(lc) as client:
        yield client


# -- the dataset ------------------------------------------------------------------------------------
def test_a_grid_sweep_has_one_dim_per_parameter_then_time(tilt: bgt.StateEquations) -> None:
    ds = sweep(tilt, {"R3": [10, 17, 25], "R16": [0.002, 0.003]}, t=TIMES, u={"E": 1.0}, outputs=["I15.f"],
               executor="serial")
    assert ds["I15.f"].dims == ("R3", "R16", "time")
    assert ds["I15.f"].shape == (3, 2, 21)
    assert ds["R3"].values.tolist() == [10.0, 17.0, 25.0]
    assert ds["R16"].values.tolist() == [0.002, 0.003]
    np.testing.assert_array_equal(ds["time"].values, TIMES)
    assert ds["final_state"].dims == ("R3", "R16", "state")
    assert list(ds["state"].values) == list(tilt.states)
    assert ds.attrs["model"] == "tilt_mechanism"
    assert ds.attrs["fixed_parameters"]["I15"] == 0.0056 and "R3" not in ds.attrs["fixed_parameters"]
    assert ds.attrs["bondgraph_version"] == bgt.__version__
    assert ds.attrs["complete"] is True and ds.attrs["failed"] == 0
    assert (ds["error"].values == "").all()
    frame = ds.to_dataframe()
    assert len(frame) == 3 * 2 * 21 * len(tilt.states)  # broadcast over time and state
    assert ds.drop_dims(["R16", "time", "state"]).to_pandas() is not None


def test_a_zipped_sweep_has_one_run_dim_with_the_parameters_along_it(tilt: bgt.StateEquations) -> None:
    ds = sweep(tilt, {"R3": [10, 17, 25], "R16": [0.002, 0.003, 0.004]}, t=TIMES, u={"E": 1.0}, zipped=True,
               executor="serial")
    assert ds["I15.f"].dims == ("run", "time")
    assert ds["R16"].dims == ("run",) and ds["R16"].values.tolist() == [0.002, 0.003, 0.004]
    assert ds.to_dataframe().shape[0] == 3 * 21 * len(tilt.states)


def test_monte_carlo_draws_every_set_up_front_from_one_generator(tilt: bgt.StateEquations) -> None:
    ds = monte_carlo(tilt, {"R3": stats.norm(17, 0.5), "R16": stats.uniform(0.002, 0.001)}, t=TIMES, u={"E": 1.0},
                     n=7, seed=42, executor="serial")
    assert ds["I15.f"].dims == ("run", "time") and ds.sizes["run"] == 7
    rng = np.random.default_rng(42)  # the documented order: parameter by parameter, n values each
    r3 = stats.norm(17, 0.5).rvs(size=7, random_state=rng)
    r16 = stats.uniform(0.002, 0.001).rvs(size=7, random_state=rng)
    np.testing.assert_array_equal(ds["R3"].values, r3)
    np.testing.assert_array_equal(ds["R16"].values, r16)
    assert ds.attrs["seed"] == 42
    again = monte_carlo(tilt, {"R3": stats.norm(17, 0.5), "R16": stats.uniform(0.002, 0.001)}, t=TIMES,
                        u={"E": 1.0}, n=7, seed=42, executor="serial")
    xr.testing.assert_identical(ds, again)


# -- the numbers --------------------------------------------------------------------------------------
def test_an_rc_sweep_is_the_closed_form_charge() -> None:
    eqs = bgt.derive_equations(rc(), outputs=["C1.e"])
    ds = sweep(eqs, {"R1": [1.0, 2.0], "C1": [0.1, 0.5]}, t=TIMES, u={"u": 3.0}, eigenvalues=True,
               executor="serial")
    for r in (1.0, 2.0):
        for c in (0.1, 0.5):
            expected = 3.0 * (1.0 - np.exp(-TIMES / (r * c)))  # v_C = u (1 - exp(-t / RC))
            np.testing.assert_allclose(ds["C1.e"].sel(R1=r, C1=c).values, expected, rtol=1e-12, atol=1e-12)
            assert ds["eigenvalues"].sel(R1=r, C1=c).values[0] == pytest.approx(-1.0 / (r * c))
            assert float(ds["final_state"].sel(R1=r, C1=c).values[0]) == pytest.approx(c * expected[-1])


@pytest.mark.slow
def test_tilt_runs_equal_single_simulate_calls(tilt: bgt.StateEquations) -> None:
    ds = sweep(tilt, {"R3": [10.0, 25.0], "K": [0.03, 0.05]}, t=TIMES, u={"E": 1.0}, executor="serial",
               metrics=["settling_time", "overshoot", "steady_state"], eigenvalues=True)
    for r3, k in [(10.0, 0.03), (25.0, 0.05)]:
        single = bgt.simulate(tilt, TIMES, u={"E": 1.0}, parameters={"R3": r3, "K": k})
        run = ds.sel(R3=r3, K=k)
        np.testing.assert_allclose(run["I15.f"].values, single["I15.f"], rtol=1e-9, atol=1e-12)
        lin = tilt.linearize(parameters={"R3": r3, "K": k})
        metrics = bgt.step_metrics(lin, input="E", output="I15.f")
        assert float(run["settling_time"].sel(output="I15.f")) == pytest.approx(metrics.settling_time)
        assert float(run["steady_state"].sel(output="I15.f")) == pytest.approx(metrics.steady_state)
        np.testing.assert_allclose(np.sort_complex(run["eigenvalues"].values), np.sort_complex(lin.eigenvalues()))


def test_pendulum_runs_equal_single_simulate_calls(pendulum: bgt.StateEquations) -> None:
    times = np.linspace(0.0, 1.0, 11)
    ds = sweep(pendulum, {"l": [0.5, 2.0]}, t=times, x0={"theta": 1.0}, executor="serial")
    for length in (0.5, 2.0):
        single = bgt.simulate(pendulum, times, x0={"theta": 1.0}, parameters={"l": length})
        np.testing.assert_allclose(ds["theta"].sel(l=length).values, single["theta"], rtol=1e-8, atol=1e-10)
    # a slower pendulum swings back more slowly: theta(1 s) of l = 2 m is still larger
    assert float(ds["theta"].sel(l=2.0)[-1]) > float(ds["theta"].sel(l=0.5)[-1])


def test_with_parameters_reuses_the_compiled_equations(tilt: bgt.StateEquations) -> None:
    model = tilt.numeric()
    changed = model.with_parameters({"R3": 20.0})
    fresh = numeric_model(tilt, {"R3": 20.0})
    x, u = np.array([0.01, 0.0, 0.02]), np.array([1.0])
    np.testing.assert_allclose(changed.rhs(0.0, x, u), fresh.rhs(0.0, x, u), rtol=1e-12)
    np.testing.assert_allclose(changed.jacobian(0.0, x, u), fresh.jacobian(0.0, x, u), rtol=1e-12)
    assert parametric_model(tilt) is parametric_model(tilt)  # compiled once
    with pytest.raises(ParameterError, match="R99"):
        model.with_parameters({"R99": 1.0})


# -- executors -----------------------------------------------------------------------------------------
def _without_executor(ds: Any) -> Any:
    out = ds.copy()
    out.attrs.pop("executor")
    return out


@pytest.mark.slow
def test_serial_processes_threads_and_dask_give_identical_results(
    pendulum: bgt.StateEquations, tilt: bgt.StateEquations, cluster: Any
) -> None:
    times = np.linspace(0.0, 0.5, 6)
    grid = {"l": [0.5, 1.0, 1.5], "m": [1.0, 2.0]}
    serial = sweep(pendulum, grid, t=times, x0={"theta": 0.5}, executor="serial", eigenvalues=True)
    for executor in ("processes", ThreadPoolExecutor(2), cluster):
        other = sweep(pendulum, grid, t=times, x0={"theta": 0.5}, executor=executor, eigenvalues=True)
        xr.testing.assert_identical(_without_executor(serial), _without_executor(other))
    study = {"R3": stats.norm(17, 0.5)}
    mc = monte_carlo(tilt, study, t=TIMES, u={"E": 1.0}, n=12, seed=3, executor="serial")
    for executor in ("processes", cluster):
        other = monte_carlo(tilt, study, t=TIMES, u={"E": 1.0}, n=12, seed=3, executor=executor)
        xr.testing.assert_identical(_without_executor(mc), _without_executor(other))


@pytest.mark.slow
def test_everything_sent_to_a_worker_round_trips(tilt: bgt.StateEquations, cluster: Any) -> None:
    bg = bgt.load_model("tilt_mechanism")
    model = tilt.numeric().with_parameters({"R3": 20.0})
    x, u = np.array([0.01, 0.0, 0.02]), np.array([1.0])
    plan = Plan(("R3",), np.array([[12.0], [20.0]]), ("run",), (2,), {})
    fixed = fixed_values(tilt, ("R3",), None)
    task = task_for(tilt, plan, fixed, t=TIMES, x0=None, u={"E": 1.0}, outputs=None, metrics=None,
                    metrics_input=None, final_state=True, eigenvalues=True, method=None, rtol=None, atol=None,
                    max_step=math.inf, fail_fast=False)
    chunk = evaluate(task, 0, plan.values)
    for value in (bg, tilt, model, task, chunk):
        assert type(pickle.loads(pickle.dumps(value))) is type(value)
    assert pickle.loads(pickle.dumps(bg)).elements == bg.elements
    assert pickle.loads(pickle.dumps(tilt)).rhs == tilt.rhs
    np.testing.assert_array_equal(pickle.loads(pickle.dumps(model)).rhs(0.0, x, u), model.rhs(0.0, x, u))
    np.testing.assert_array_equal(pickle.loads(pickle.dumps(chunk)).outputs, chunk.outputs)
    # through a real cluster of two processes
    assert cluster.submit(bgt.derive_equations, bg).result().rhs == tilt.rhs
    remote = cluster.submit(operator.methodcaller("with_parameters", {"R3": 20.0}), tilt.numeric()).result()
    np.testing.assert_array_equal(remote.rhs(0.0, x, u), model.rhs(0.0, x, u))
    far: Chunk = cluster.submit(evaluate, task, 0, plan.values).result()
    np.testing.assert_array_equal(far.outputs, chunk.outputs)
    np.testing.assert_array_equal(far.eigenvalues, chunk.eigenvalues)


@pytest.mark.slow
def test_a_scheduler_that_does_not_answer_is_a_clear_error(tilt: bgt.StateEquations) -> None:
    pytest.importorskip("distributed")
    with socket.socket() as probe:  # a port with nothing listening
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    with pytest.raises(BondGraphError, match=f"no Dask scheduler answered at tcp://127.0.0.1:{port} within 1 s"):
        sweep(tilt, {"R3": [10.0]}, t=TIMES, u={"E": 1.0}, executor=f"dask://127.0.0.1:{port}", timeout=1.0)


# -- failures, fail_fast, interrupts -------------------------------------------------------------------
def test_a_failed_run_is_recorded_and_the_others_go_on() -> None:
    eqs = log_capacitor()
    ds = sweep(eqs, {"a": [1.0, -1.0, 2.0]}, t=np.linspace(0.0, 1.0, 11), u={"u": 1.0}, executor="serial")
    errors = ds["error"].values.tolist()
    assert errors[0] == "" and errors[2] == ""
    assert "outside its domain" in errors[1] and "log" in errors[1]
    assert np.isnan(ds["C1.e"].sel(a=-1.0).values).all()
    assert np.isfinite(ds["C1.e"].sel(a=2.0).values).all()
    assert ds.attrs["failed"] == 1 and ds.attrs["complete"] is True
    # C1.e(0) = log(a): the outputs of the runs that worked start there
    assert float(ds["C1.e"].sel(a=2.0)[0]) == pytest.approx(math.log(2.0))


def test_fail_fast_raises_at_the_first_failed_run() -> None:
    with pytest.raises(BondGraphError, match=r"run 1 \(a = -1\) failed: .*outside its domain"):
        sweep(log_capacitor(), {"a": [1.0, -1.0, 2.0]}, t=np.linspace(0.0, 1.0, 11), u={"u": 1.0},
              executor="serial", fail_fast=True)


def test_an_interrupt_returns_the_runs_done_so_far(pendulum: bgt.StateEquations) -> None:
    def interrupt_after_three(done: int, total: int) -> None:
        if done >= 3:
            raise KeyboardInterrupt

    times = np.linspace(0.0, 0.5, 6)
    ds = sweep(pendulum, {"l": [0.5, 1.0, 1.5, 2.0, 2.5, 3.0]}, t=times, x0={"theta": 0.5}, executor="serial",
               progress=interrupt_after_three)
    assert ds.attrs["complete"] is False and ds.attrs["runs_done"] == 3
    assert np.isfinite(ds["theta"].isel(l=slice(0, 3)).values).all()
    assert np.isnan(ds["theta"].isel(l=slice(3, None)).values).all()
    assert all(e.startswith("not run") for e in ds["error"].values[3:])


@pytest.mark.slow
def test_an_interrupt_stops_a_process_pool_too(pendulum: bgt.StateEquations) -> None:
    def interrupt(done: int, total: int) -> None:
        if done >= 10:
            raise KeyboardInterrupt

    ds = sweep(pendulum, {"l": np.linspace(0.5, 2.0, 60)}, t=np.linspace(0.0, 0.5, 6), x0={"theta": 0.5},
               executor="processes", progress=interrupt)
    assert ds.attrs["complete"] is False and 10 <= ds.attrs["runs_done"] < 60
    done = ds["error"].values == ""
    assert done.sum() == ds.attrs["runs_done"]
    assert np.isfinite(ds["theta"].values[done]).all() and np.isnan(ds["theta"].values[~done]).all()


def test_a_lost_worker_returns_the_runs_done_so_far(pendulum: bgt.StateEquations) -> None:
    """A pool whose worker dies under the third chunk: the runs of the chunks done are kept, marked incomplete."""
    from concurrent.futures import ThreadPoolExecutor
    from concurrent.futures.process import BrokenProcessPool

    class Dying(ThreadPoolExecutor):
        submitted = 0

        def submit(self, fn, /, *args, **kwargs):  # type: ignore[no-untyped-def,override]
            Dying.submitted += 1
            if Dying.submitted == 3:
                def die() -> None:
                    raise BrokenProcessPool("a child process terminated abruptly")
                return super().submit(die)
            return super().submit(fn, *args, **kwargs)

    with Dying(max_workers=1) as pool, pytest.warns(RuntimeWarning, match="a worker of the study was lost"):
        ds = sweep(pendulum, {"l": np.linspace(0.5, 2.0, 40)}, t=np.linspace(0.0, 0.5, 6), x0={"theta": 0.5},
                   executor=pool)
    done = ds["error"].values == ""
    assert ds.attrs["complete"] is False and 0 < done.sum() == ds.attrs["runs_done"] < 40
    assert np.isfinite(ds["theta"].values[done]).all() and np.isnan(ds["theta"].values[~done]).all()


# -- refusals before any run -----------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("grid", "options", "message"),
    [
        ({"R99": [1.0]}, {}, r"R99 is not a parameter of model 'tilt_mechanism'; its parameters are I2, R3, K"),
        ({"R3": []}, {}, r"grid\['R3'\]: the grid is empty"),
        ({"R3": [1.0, 2.0], "R16": [0.1]}, {"zipped": True}, r"values of one length .* R3: 2, R16: 1"),
        ({"R3": [10.0, -1.0]}, {}, r"1 of 2 runs give values .* element 'R3'.*resistance of 0 or more"),
        ({"R3": [10.0]}, {"outputs": ["I99.f"]}, r"I99.f is neither an output nor a state .* outputs are I15.f"),
        ({"R3": [10.0]}, {"metrics": ["speed"]}, r"speed not known"),
        ({"R3": [10.0]}, {"executor": "somewhere"}, r"executor: expected 'serial', 'processes'"),
    ],
)
def test_bad_input_is_refused_before_any_run(
    tilt: bgt.StateEquations, grid: dict[str, list[float]], options: dict[str, Any], message: str
) -> None:
    with pytest.raises(ParameterError, match=message):
        sweep(tilt, grid, t=TIMES, u={"E": 1.0}, **{"executor": "serial", **options})


def test_monte_carlo_counts_impossible_samples_or_draws_them_again(tilt: bgt.StateEquations) -> None:
    wide = {"I15": stats.norm(0.0056, 0.004)}  # P(I15 <= 0) = Phi(-1.4) = 8 %
    with pytest.raises(ParameterError, match=r"\d+ of 200 parameter sets give values .* element 'I15'.*truncate=True"):
        monte_carlo(tilt, wide, t=TIMES, u={"E": 1.0}, n=200, seed=1, executor="serial")
    ds = monte_carlo(tilt, wide, t=TIMES, u={"E": 1.0}, n=200, seed=1, truncate=True, executor="serial")
    assert (ds["I15"].values > 0).all() and ds.attrs["redrawn_rounds"] >= 1
    assert ds.attrs["failed"] == 0
    with pytest.raises(ParameterError, match="not a parameter"):
        monte_carlo(tilt, {"Q": stats.norm(1, 1)}, t=TIMES, u={"E": 1.0}, n=3, seed=1)


@pytest.mark.slow
def test_the_batched_matrix_exponential_is_scipys_and_independent_of_its_stack() -> None:
    from scipy.linalg import expm

    from bondgraph.numeric.exact import expm_stack

    rng = np.random.default_rng(0)
    stack = rng.normal(size=(12, 4, 4)) * rng.uniform(0.01, 300.0, size=(12, 1, 1))
    stack -= 3.0 * np.abs(stack).max(axis=(1, 2))[:, None, None] * np.eye(4)  # stable, stiff
    ours = expm_stack(stack)
    for i in range(12):
        reference = expm(stack[i])
        assert np.max(np.abs(ours[i] - reference)) <= 1e-11 * max(1.0, np.abs(reference).max())
    np.testing.assert_array_equal(expm_stack(stack[3:7])[1], ours[4])
