"""The command line checks its own options and names them: ``--param``, ``--points``, ``--executor``, the data file.

Each refusal is exit code 2 with one line on stderr that names the option as
it was written; nothing is run and nothing is written. A data file is read
only if it is a regular file within the size limit; an interrupted sweep
writes the runs it has and exits 130.
"""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import bondgraph
from bondgraph.cli import main

SWEEP = ["sweep", "rlc_series", "--t", "1", "--input", "u_V=1", "--executor", "serial", "--quiet"]
FIT = ["fit", "rlc_series"]


def run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    code = main(argv)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def refused(argv: list[str], capsys: pytest.CaptureFixture[str], *pieces: str) -> str:
    """Run ``argv``; it must exit 2 with one line on stderr holding every piece."""
    code, out, err = run(argv, capsys)
    assert code == 2, (code, out, err)
    assert err.count("\n") == 1, err
    for piece in pieces:
        assert piece in err, f"{piece!r} not in {err!r}"
    return err


def rlc_step(resistance: float, t: np.ndarray) -> np.ndarray:
    """The capacitor voltage of the series RLC (L = 0.5 H, C = 0.1 F) after a 1 V step, by hand.

    L C v'' + R C v' + v = 1: with a = R/(2L) and w = sqrt(1/(LC) - a^2),
    v(t) = 1 - exp(-a t) (cos(w t) + a/w sin(w t)).
    """
    a = resistance / (2 * 0.5)
    w = math.sqrt(1 / (0.5 * 0.1) - a * a)
    return 1.0 - np.exp(-a * t) * (np.cos(w * t) + a / w * np.sin(w * t))


def write_csv(path: Path, header: str, t: np.ndarray, y: np.ndarray) -> Path:
    path.write_text(header + "\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(t, y)))
    return path


# -- options given twice --------------------------------------------------------------------------------
def test_a_parameter_swept_twice_is_refused(capsys, tmp_path):
    target = tmp_path / "out.nc"
    refused([*SWEEP, "--param", "R1=1:2:3", "--param", "R1=4:5:2", "--out", str(target)], capsys,
            "--param 'R1=4:5:2': R1 is given twice (also --param 'R1=1:2:3')")
    assert not target.exists()


def test_a_parameter_fitted_twice_is_refused(capsys, tmp_path):
    data = write_csv(tmp_path / "m.csv", "t,C1.e", np.linspace(0, 1, 5), rlc_step(2.0, np.linspace(0, 1, 5)))
    refused([*FIT, str(data), "--param", "R1=0.1:10", "--param", "R1=1:2", "--input", "u_V=1"], capsys,
            "--param 'R1=1:2': R1 is given twice (also --param 'R1=0.1:10')")


@pytest.mark.parametrize("option", ["--input", "--x0"])
def test_an_input_or_initial_state_given_twice_is_refused(option, capsys):
    first, second = ("u_V=1", "u_V=2") if option == "--input" else ("C1.q=1", "C1.q=2")
    argv = ["simulate", "rlc_series", "--t", "1", "--input", "u_V=1"] if option == "--x0" else \
        ["simulate", "rlc_series", "--t", "1"]
    refused([*argv, option, first, option, second], capsys, f"{option} {second!r}: ", "is given twice")


def test_a_fitted_output_named_twice_is_refused(capsys, tmp_path):
    data = write_csv(tmp_path / "m.csv", "t,C1.e", np.linspace(0, 1, 5), rlc_step(2.0, np.linspace(0, 1, 5)))
    refused([*FIT, str(data), "--param", "R1=1:3", "--input", "u_V=1", "--outputs", "C1.e", "--outputs", "C1.e"],
            capsys, "--outputs 'C1.e': the output is given twice")


def test_the_library_refuses_an_output_fitted_twice():
    eqs = bondgraph.derive_equations(bondgraph.load_model("rlc_series"))
    t = np.linspace(0.0, 1.0, 5)
    with pytest.raises(bondgraph.ParameterError, match=r"'C1\.e' is named twice"):
        bondgraph.fit(eqs, {"C1.e": rlc_step(2.0, t)}, {"R1": (1.0, 3.0)}, ["C1.e", "C1.e"], u={"u_V": 1.0}, t=t)


# -- values of the options, in the options' terms ------------------------------------------------------------
@pytest.mark.parametrize("points", ["-5", "0", "1", "2.5", "many"])
def test_points_must_be_a_whole_number_of_at_least_two(points, capsys):
    refused([*SWEEP, "--param", "R1=1:2:2", "--points", points], capsys,
            "argument --points: expected a whole number of time points, at least 2", repr(points))


@pytest.mark.parametrize("count", ["0", "-3", "2.5"])
def test_a_count_of_values_must_be_a_whole_number_of_at_least_one(count, capsys):
    refused([*SWEEP, "--param", f"R1=1:2:{count}"], capsys,
            f"--param 'R1=1:2:{count}': expected a whole COUNT of 1 or more")


@pytest.mark.parametrize(
    ("address", "piece"),
    [
        ("tcp://127.0.0.1:abc", "expected a port from 1 to 65535 after the host, found 'abc'"),
        ("tcp://127.0.0.1:70000", "found '70000'"),
        ("tcp://127.0.0.1:0", "found '0'"),
        ("tcp://127.0.0.1", "expected HOST:PORT, found no port"),
        ("dask://", "expected a host name or an IP address before :PORT, found none"),
        ("inproc://", "found the scheme 'inproc'"),
        ("tls://127.0.0.1:8786", "found the scheme 'tls'"),
        ("tcp://[nonsense]:8786", "expected an IPv6 address"),
        ("tcp://bad host:8786", "expected a host name or an IP address"),
    ],
)
def test_a_malformed_scheduler_address_is_refused_before_any_connection(address, piece, capsys):
    err = refused([*SWEEP, "--param", "R1=1:2:2", "--executor", address], capsys, f"--executor {address!r}: ", piece)
    assert "executor:" not in err and "Traceback" not in err


def test_an_unknown_swept_parameter_is_named_by_its_option(capsys):
    err = refused([*SWEEP, "--param", "R9=1:2:3"], capsys,
                  "--param 'R9=1:2:3': R9 is not a parameter of model 'rlc_series'", "C1, L1, R1")
    assert "grid" not in err


def test_an_unknown_metric_is_named_by_its_option(capsys):
    err = refused([*SWEEP, "--param", "R1=1:2:2", "--metric", "speed"], capsys,
                  "--metric 'speed': expected one of settling_time")
    assert "metrics:" not in err


def test_fit_bounds_and_names_are_checked_in_the_options_terms(capsys, tmp_path):
    data = write_csv(tmp_path / "m.csv", "t,C1.e", np.linspace(0, 1, 5), rlc_step(2.0, np.linspace(0, 1, 5)))
    err = refused([*FIT, str(data), "--param", "R9=0.1:10", "--input", "u_V=1"], capsys,
                  "--param 'R9=0.1:10': R9 is not a parameter of model 'rlc_series'")
    assert "fit: fit:" not in err
    err = refused([*FIT, str(data), "--param", "R1=10:0.1", "--input", "u_V=1"], capsys,
                  "--param 'R1=10:0.1': expected LOWER below UPPER, found 10 and 0.1")
    assert "parameters[" not in err
    refused([*FIT, str(data), "--param", "R1=1:3", "--input", "u_V=1", "--outputs", "L1.f"], capsys,
            f"--outputs 'L1.f': the data file {data} has no column 'L1.f'; its columns are 't', 'C1.e'")


# -- the data file ------------------------------------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
def test_a_fifo_as_data_file_is_refused_without_blocking(tmp_path):
    pipe = tmp_path / "fifo.csv"
    os.mkfifo(pipe)
    done = subprocess.run(
        [sys.executable, "-m", "bondgraph.cli", *FIT, str(pipe), "--param", "R1=0.1:10", "--input", "u_V=1"],
        capture_output=True, text=True, timeout=60,
    )
    assert done.returncode == 2, done.stderr
    assert done.stderr == f"bondgraph fit: {pipe}: expected a regular data file, found a pipe or device\n"


def test_a_data_file_past_the_limit_is_refused_by_its_size_without_reading_it(capsys, tmp_path):
    huge = tmp_path / "huge.csv"
    with huge.open("wb") as stream:  # sparse: a gigabyte that takes no disk
        stream.write(b"t,C1.e\n0,0\n")
        stream.truncate(1 << 30)
    refused([*FIT, str(huge), "--param", "R1=0.1:10", "--input", "u_V=1"], capsys,
            f"{huge}: expected a data file of at most {bondgraph.studies.fitting.MAX_DATA_BYTES} bytes, "
            f"found {1 << 30} bytes")


def test_a_data_file_without_a_time_column_says_so(capsys, tmp_path):
    data = write_csv(tmp_path / "m.csv", "x,C1.e", np.linspace(0, 1, 5), rlc_step(2.0, np.linspace(0, 1, 5)))
    err = refused([*FIT, str(data), "--param", "R1=0.1:10", "--input", "u_V=1"], capsys,
                  f"{data} line 1: expected a time column named t or time, found the columns 'x', 'C1.e'")
    assert "output 'x'" not in err


def test_a_cell_that_is_no_number_is_named_by_line_column_and_value(capsys, tmp_path):
    data = tmp_path / "m.csv"
    data.write_text("t,C1.e\n0,0\n0.25,0.1\n\n0.5,abc\n0.75,0.3\n")
    refused([*FIT, str(data), "--param", "R1=0.1:10", "--input", "u_V=1"], capsys,
            f"{data} line 5, column 'C1.e': expected a number, found 'abc'")
    data.write_text("t,C1.e\n0,0\n0.5,inf\n")
    refused([*FIT, str(data), "--param", "R1=0.1:10", "--input", "u_V=1"], capsys,
            f"{data} line 3, column 'C1.e': expected a finite number, found 'inf'")
    data.write_text("t,C1.e\n0,0\n0.5,0.1,7\n")
    refused([*FIT, str(data), "--param", "R1=0.1:10", "--input", "u_V=1"], capsys,
            f"{data} line 3: expected 2 cells (t, C1.e), found 3")
    data.write_text("t,C1.e,C1.e\n0,0,0\n")
    refused([*FIT, str(data), "--param", "R1=0.1:10", "--input", "u_V=1"], capsys,
            f"{data} line 1: the column 'C1.e' is named twice")


@pytest.mark.slow
@pytest.mark.parametrize("header", ["T", "Time", "TIME"])
def test_one_rule_finds_the_time_column_for_the_command_line_and_the_library(header, capsys, tmp_path):
    """Data of R1 = 1.5 by the closed form: the command line and fit() on the same table both find 1.5."""
    t = np.linspace(0.0, 3.0, 61)
    data = write_csv(tmp_path / "m.csv", f"{header},C1.e", t, rlc_step(1.5, t))
    code, out, err = run([*FIT, str(data), "--param", "R1=0.5:3", "--input", "u_V=1"], capsys)
    assert code == 0, err
    line = next(x for x in out.splitlines() if x.strip().startswith("R1 = "))
    assert abs(float(line.split("=")[1].split()[0]) - 1.5) < 1e-4
    frame = bondgraph.studies.read_data(data)
    eqs = bondgraph.derive_equations(bondgraph.load_model("rlc_series"))
    found = bondgraph.fit(eqs, frame, {"R1": (0.5, 3.0)}, ["C1.e"], u={"u_V": 1.0})
    assert abs(found.estimates["R1"] - 1.5) < 1e-4


# -- an interrupted sweep -------------------------------------------------------------------------------------
#: The command line in a child process, which reports each chunk of runs done on stderr (so that the
#: test knows when to press Ctrl-C); everything else is the command as installed.
CHILD = textwrap.dedent("""
    import sys
    from bondgraph.studies import executors

    advance = executors._Progress.advance

    def reporting(self, runs):
        advance(self, runs)
        print(f"@@runs done {self.done}", file=sys.stderr, flush=True)

    executors._Progress.advance = reporting
    from bondgraph.cli import main
    sys.exit(main(sys.argv[1:]))
""")


@pytest.mark.slow
@pytest.mark.skipif(sys.platform.startswith("win"), reason="needs SIGINT")
def test_an_interrupted_sweep_writes_the_runs_done_and_exits_130(tmp_path):
    xarray = pytest.importorskip("xarray")
    target = tmp_path / "partial.nc"
    argv = ["sweep", "rlc_series", "--param", "R1=1:2:400", "--t", "50", "--input", "u_V=sin(t)",
            "--executor", "serial", "--quiet", "--out", str(target)]
    child = subprocess.Popen([sys.executable, "-c", CHILD, *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True)
    try:
        assert child.stderr is not None
        seen = [child.stderr.readline() for _ in range(1)]
        while seen[-1] and not seen[-1].startswith("@@runs done"):  # the first run is done (400 take minutes)
            seen.append(child.stderr.readline())
        assert seen[-1].startswith("@@runs done"), "".join(seen)
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=60)
    finally:
        child.kill()
        child.wait()
    assert child.returncode == 130, (out, err)
    assert "bondgraph sweep: interrupted after " in err and f"{target} holds them" in err
    assert "(interrupted: the runs done so far)" in out and f"wrote {target}" in out
    with xarray.open_dataset(target, engine="scipy") as study:
        done = int(study.attrs["runs_done"])
        assert study.attrs["complete"] == 0 and study.attrs["interrupted"] == 1
        assert 1 <= done < 400 and study.attrs["runs"] == 400
        errors = study["error"].values
        assert (errors[:done] == "").all() and all(str(e).startswith("not run") for e in errors[done:])
        assert np.isfinite(study["C1.e"].values[:done]).all() and np.isnan(study["C1.e"].values[done:]).all()


@pytest.mark.slow
def test_a_sweep_that_lost_a_worker_writes_its_runs_and_exits_2(tmp_path, capsys, monkeypatch):
    """A study that came back incomplete without an interrupt (a worker died): written, and an error."""
    xarray = pytest.importorskip("xarray")
    real = bondgraph.sweep

    def losing(*args: object, **kwargs: object) -> object:
        def stop(done: int, total: int) -> None:
            raise KeyboardInterrupt

        study = real(*args, **{**kwargs, "progress": stop})
        study.attrs["interrupted"] = False  # what a lost worker leaves: incomplete, not interrupted
        return study

    monkeypatch.setattr(bondgraph, "sweep", losing)
    target = tmp_path / "partial.nc"
    code, out, err = run(["sweep", "rlc_series", "--t", "1", "--input", "u_V=sin(t)", "--executor", "serial",
                          "--quiet", "--param", "R1=1:2:3", "--out", str(target)], capsys)
    assert code == 2 and "(a worker was lost: the runs done so far)" in out
    assert err == f"bondgraph sweep: a worker of the study was lost after 1 of 3 runs; {target} holds them\n"
    with xarray.open_dataset(target, engine="scipy") as study:
        assert study.attrs["runs_done"] == 1 and study.attrs["complete"] == 0
