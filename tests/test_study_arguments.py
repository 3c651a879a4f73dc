"""Studies refuse what they cannot run before the first run, naming the argument and what it was.

Scheduler addresses are checked before any connection; inputs a process pool
cannot receive are named; samplers must return real, finite numbers; data
come from regular files within a size limit, with one rule for the time
column. An interrupted study says so, and its pool stops at once.
"""

from __future__ import annotations

import math
import multiprocessing
import os
import time
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np
import pytest

import bondgraph
from bondgraph import ModelFileError, ParameterError, monte_carlo, sweep
from bondgraph.studies import executors

pytest.importorskip("xarray")


@pytest.fixture(scope="module")
def rlc() -> bondgraph.StateEquations:
    return bondgraph.derive_equations(bondgraph.load_model("rlc_series"))


def rlc_step(resistance: float, t: np.ndarray | float) -> Any:
    """The capacitor voltage of the series RLC (L = 0.5 H, C = 0.1 F) after a 1 V step, by hand.

    With a = R/(2L) and w = sqrt(1/(LC) - a^2): v(t) = 1 - exp(-a t) (cos(w t) + a/w sin(w t)).
    """
    a = resistance / (2 * 0.5)
    w = math.sqrt(1 / (0.5 * 0.1) - a * a)
    return 1.0 - np.exp(-a * t) * (np.cos(w * t) + a / w * np.sin(w * t))


def one_volt(t: float) -> float:  # a function pickle can send: defined at the top of a module
    return 1.0


# -- scheduler addresses ----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("address", "message"),
    [
        ("tcp://127.0.0.1:abc", r"executor 'tcp://127.0.0.1:abc': expected a port from 1 to 65535 .* found 'abc'"),
        ("tcp://127.0.0.1:99999", r"found '99999'"),
        ("tcp://127.0.0.1", r"expected HOST:PORT, found no port"),
        ("tcp://:8786", r"expected a host name or an IP address before :PORT, found none"),
        ("dask://", r"executor 'dask://': expected a host name"),
        ("inproc://", r"executor 'inproc://': .* found the scheme 'inproc'; .*Client of your own"),
        ("tls://127.0.0.1:8786", r"found the scheme 'tls'"),
        ("ws://host:0", r"found '0'"),
        ("tcp://127.0.0.1:8786/x", r"found '8786/x'"),
        ("udp://127.0.0.1:8786", r"found the scheme 'udp'"),
        ("DASK://127.0.0.1:8786", r"found the scheme 'DASK'"),
    ],
)
def test_a_malformed_address_is_refused_before_any_connection(rlc, monkeypatch, address, message):
    distributed = pytest.importorskip("distributed")

    def no_client(*args: object, **kwargs: object) -> None:
        raise AssertionError("a connection was tried")

    monkeypatch.setattr(distributed, "Client", no_client)
    with pytest.raises(ParameterError, match=message) as caught:
        sweep(rlc, {"R1": [1.0, 2.0]}, 1.0, u={"u_V": 1.0}, executor=address, timeout=1.0)
    assert caught.value.names == ("executor",)


def test_the_address_parser_reads_the_forms_a_scheduler_has():
    read = executors.scheduler_address
    assert read("dask://127.0.0.1:8786") == "tcp://127.0.0.1:8786"
    assert read("tcp://scheduler.example.org:8786") == "tcp://scheduler.example.org:8786"
    assert read("tcp://localhost:1") == "tcp://localhost:1"
    assert read("ws://[::1]:65535") == "ws://[::1]:65535"
    with pytest.raises(ParameterError, match=r"--executor 'x://y': expected a Dask scheduler address"):
        read("x://y", "--executor")


# -- inputs a process pool cannot receive ------------------------------------------------------------
def test_a_lambda_input_for_a_process_pool_is_refused_before_any_run(rlc, monkeypatch):
    def no_pool(*args: object, **kwargs: object) -> None:
        raise AssertionError("a pool was started")

    monkeypatch.setattr(executors, "ProcessPoolExecutor", no_pool)
    with pytest.raises(ParameterError, match=r"u\['u_V'\]: executor 'processes' sends the study to its workers "
                                             r"pickled, and the function .*<lambda> cannot be pickled"):
        sweep(rlc, {"R1": [1.0, 2.0]}, 1.0, u={"u_V": lambda t: 1.0}, executor="processes")
    with pytest.raises(ParameterError, match=r"^u: executor 'ThreadPoolExecutor' .*<lambda> cannot be pickled"), \
            ThreadPoolExecutor(1) as pool:
        sweep(rlc, {"R1": [1.0, 2.0]}, 1.0, u=lambda t: [1.0], executor=pool, method="RK45")


@pytest.mark.slow
def test_with_no_executor_named_a_lambda_input_runs_in_this_process(rlc):
    """Ten integrated runs would go to a pool; with a lambda they run here, and match the closed form."""
    resistances = np.linspace(1.0, 3.0, 10)
    t = np.linspace(0.0, 1.0, 11)
    study = sweep(rlc, {"R1": resistances}, t, u={"u_V": lambda time: 1.0}, method="RK45", rtol=1e-10, atol=1e-12)
    assert study.attrs["executor"] == "serial" and study.attrs["complete"] is True
    expected = np.array([rlc_step(r, t) for r in resistances])
    np.testing.assert_allclose(study["C1.e"].values, expected, atol=1e-7)


def test_an_input_defined_at_module_level_still_goes_to_a_pool(rlc):
    study = sweep(rlc, {"R1": [1.0, 2.0]}, np.linspace(0.0, 1.0, 5), u={"u_V": one_volt}, method="RK45",
                  executor=ThreadPoolExecutor(1))
    assert study.attrs["complete"] is True and study.attrs["executor"] == "ThreadPoolExecutor"


# -- samplers ----------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("sampler", "found"),
    [
        (lambda rng, n: ["1"] * n, r"found an array of <U1 \(first str '1'\)"),
        (lambda rng, n: np.full(n, 1.0 + 2.0j), r"found an array of complex128 \(first \(1\+2j\)\)"),
        (lambda rng, n: np.full(n, 2.0 + 0.0j), r"found an array of complex128"),
        (lambda rng, n: np.ones(n, dtype=bool), r"found an array of bool"),
        (lambda rng, n: np.ones((n, 2)), r"found an array of shape \(3, 2\)"),
        (lambda rng, n: np.ones((1, n)), r"found an array of shape \(1, 3\)"),
        (lambda rng, n: np.ones(n + 1), r"found an array of shape \(4,\)"),
        (lambda rng, n: 1.0, r"found 1.0"),
        (lambda rng, n: None, r"found None"),
        (lambda rng, n: np.array([1.0, "x", 2.0], dtype=object), r"found str 'x' among them"),
        (lambda rng, n: [1.0, math.nan, 2.0], r"found nan \(draw 1 of 3; 1 not finite\)"),
        (lambda rng, n: np.full(n, math.inf), r"found inf \(draw 0 of 3; 3 not finite\)"),
        (lambda rng, n: 1 / 0, r"drawing 3 values raised ZeroDivisionError: division by zero"),
    ],
)
def test_a_sampler_must_return_real_finite_numbers(rlc, sampler, found):
    with pytest.raises(ParameterError, match=r"distributions\['R1'\]: .*" + found) as caught:
        monte_carlo(rlc, {"R1": sampler}, 1.0, u={"u_V": 1.0}, n=3, seed=1, executor="serial")
    assert caught.value.names == ("R1",)


def test_a_distribution_whose_rvs_misbehaves_is_named_too(rlc):
    class Complex:
        def rvs(self, size: int, random_state: np.random.Generator) -> np.ndarray:
            return random_state.normal(2.0, 0.1, size) + 1j

    with pytest.raises(ParameterError, match=r"distributions\['R1'\]: .*complex128"):
        monte_carlo(rlc, {"R1": Complex()}, 1.0, u={"u_V": 1.0}, n=3, seed=1, executor="serial")


def test_real_samples_are_used_as_drawn(rlc):
    """A sampler of integers and one of floats: the runs' coordinates are the drawn values."""
    study = monte_carlo(rlc, {"R1": lambda rng, n: np.arange(1, n + 1), "C1": lambda rng, n: [0.1] * n},
                        np.linspace(0.0, 1.0, 5), u={"u_V": 1.0}, n=3, seed=1, executor="serial")
    assert study["R1"].values.tolist() == [1.0, 2.0, 3.0] and study["C1"].values.tolist() == [0.1] * 3
    np.testing.assert_allclose(study["C1.e"].values[1], rlc_step(2.0, np.linspace(0.0, 1.0, 5)), atol=1e-9)


# -- interrupts ------------------------------------------------------------------------------------------
def test_a_study_says_whether_it_was_interrupted(rlc):
    def stop(done: int, total: int) -> None:
        raise KeyboardInterrupt

    t = np.linspace(0.0, 0.5, 6)
    stopped = sweep(rlc, {"R1": [1.0, 2.0, 3.0]}, t, u={"u_V": "sin(t)"}, executor="serial", progress=stop)
    assert stopped.attrs["interrupted"] is True and stopped.attrs["complete"] is False
    whole = sweep(rlc, {"R1": [1.0, 2.0]}, t, u={"u_V": "sin(t)"}, executor="serial")
    assert whole.attrs["interrupted"] is False and whole.attrs["complete"] is True


@pytest.mark.slow
@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="a pool of one core is not used")
def test_an_interrupted_pool_ends_its_workers_at_once(rlc):
    """The workers ignore Ctrl-C; interrupted after the first chunk, none is left running its own."""
    def stop(done: int, total: int) -> None:
        raise KeyboardInterrupt

    before = set(multiprocessing.active_children())
    study = sweep(rlc, {"R1": np.linspace(1.0, 2.0, 64)}, 50.0, u={"u_V": "sin(t)"}, executor="processes",
                  progress=stop)
    assert study.attrs["interrupted"] is True and 0 < study.attrs["runs_done"] < 64
    # A worker is gone once the system has reaped it: give that a moment, far less than a chunk takes (10 s).
    left = set(multiprocessing.active_children()) - before
    for _ in range(40):
        if not left:
            break
        time.sleep(0.05)
        left = set(multiprocessing.active_children()) - before
    assert left == set()


# -- measured data -------------------------------------------------------------------------------------
def test_read_data_reads_numbers_and_gaps(tmp_path):
    path = tmp_path / "m.csv"
    path.write_text("\ufeff Time , C1.e\n0, 0\n\n0.5,\n1 ,nan\n1.5,0.75\n")
    frame = bondgraph.studies.read_data(path)
    assert list(frame.columns) == ["Time", "C1.e"]
    assert frame["Time"].tolist() == [0.0, 0.5, 1.0, 1.5]
    values = frame["C1.e"].to_numpy()
    assert values[0] == 0.0 and np.isnan(values[1]) and np.isnan(values[2]) and values[3] == 0.75


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (b"", r"m.csv: expected a line naming the columns .* found an empty file"),
        (b"t,C1.e\n0,caf\xe9\n", r"m.csv line 2: expected UTF-8 text, found byte 0xe9"),
        (b"t,,C1.e\n", r"m.csv line 1: column 2 has no name"),
        (b"t,time,C1.e\n", r"m.csv line 1: the columns 't', 'time' are all named as times"),
        (b't,C1.e\n0,"1\n', r"m.csv line \d: expected CSV"),
        (b"t,C1.e\n0,1e999\n", r"m.csv line 2, column 'C1.e': expected a finite number, found '1e999'"),
        (b"t,C1.e\n0,--1\n", r"m.csv line 2, column 'C1.e': expected a number, found '--1'"),
        (b"t,C1.e\n0\n", r"m.csv line 2: expected 2 cells \(t, C1.e\), found 1"),
    ],
)
def test_read_data_refuses_a_bad_file_naming_line_and_column(tmp_path, content, message):
    path = tmp_path / "m.csv"
    path.write_bytes(content)
    with pytest.raises(ModelFileError, match=message) as caught:
        bondgraph.studies.read_data(path)
    assert caught.value.path == str(path)


def test_read_data_refuses_what_is_no_regular_file_within_the_limit(tmp_path):
    read = bondgraph.studies.read_data
    path = tmp_path / "m.csv"
    path.write_text("t,C1.e\n0,0\n1,1\n")
    assert len(read(path, max_bytes=15)) == 2  # 15 bytes
    with pytest.raises(ModelFileError, match=r"expected a data file of at most 14 bytes, found 15 bytes"):
        read(path, max_bytes=14)
    with pytest.raises(ParameterError, match=r"max_bytes: expected a positive number of bytes"):
        read(path, max_bytes=0)
    with pytest.raises(ModelFileError, match=r"expected a data file, found a directory"):
        read(tmp_path)
    with pytest.raises(ModelFileError, match=r"cannot read the file \(No such file or directory\)"):
        read(tmp_path / "none.csv")
    with pytest.raises(ModelFileError, match=r"expected a file path, found one with a NUL character"):
        read(str(tmp_path / "a\0b.csv"))
    if hasattr(os, "mkfifo"):
        os.mkfifo(tmp_path / "fifo.csv")
        with pytest.raises(ModelFileError, match=r"expected a regular data file, found a pipe or device"):
            read(tmp_path / "fifo.csv")


def test_a_model_path_with_a_nul_is_a_model_file_error(tmp_path):
    with pytest.raises(ModelFileError, match=r"expected a file path, found one with a NUL character"):
        bondgraph.load(str(tmp_path / "a\0b.yaml"))


def test_fit_names_the_cell_that_is_no_number_in_a_dataframe(rlc):
    pandas = pytest.importorskip("pandas")
    t = np.linspace(0.0, 1.0, 5)
    frame = pandas.DataFrame({"t": t, "C1.e": ["0", "0.1", "abc", "0.3", "0.4"]})
    with pytest.raises(ParameterError, match=r"fit: data\['C1.e'\]: row 2 \(time 0.5\): expected a number, "
                                             r"found str 'abc'$"):
        bondgraph.fit(rlc, frame, {"R1": (1.0, 3.0)}, ["C1.e"], u={"u_V": 1.0})
    frame = pandas.DataFrame({"t": t, "C1.e": ["0", "0.1", "0.2", "0.3", "0.4"]})
    with pytest.raises(ParameterError, match=r"row 0 \(time 0\): expected a number, found str '0' "
                                             r"\(a number written as text"):
        bondgraph.fit(rlc, frame, {"R1": (1.0, 3.0)}, ["C1.e"], u={"u_V": 1.0})


def test_fit_takes_the_time_from_a_column_of_any_case_and_refuses_two(rlc):
    pandas = pytest.importorskip("pandas")
    t = np.linspace(0.0, 3.0, 31)
    found = bondgraph.fit(rlc, pandas.DataFrame({"TIME": t, "C1.e": rlc_step(2.5, t)}), {"R1": (0.5, 3.0)},
                          ["C1.e"], u={"u_V": 1.0})
    assert abs(found.estimates["R1"] - 2.5) < 1e-4
    with pytest.raises(ParameterError, match=r"the columns 't', 'Time' are all named as times"):
        bondgraph.fit(rlc, pandas.DataFrame({"t": t, "Time": t, "C1.e": rlc_step(2.5, t)}), {"R1": (0.5, 3.0)},
                      ["C1.e"], u={"u_V": 1.0})
