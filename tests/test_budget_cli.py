"""The command line's budgets: ``--max-steps``, ``--max-memory``, and an end time ``--t`` too short to cut.

A sweep that used to allocate gigabytes runs in an interpreter whose address
space is capped, under a time limit; the others run here, under a time limit.
The time limits only stop a case that would hang; that a sweep is refused
before it allocates is told by the peak memory of the interpreter.
"""

from __future__ import annotations

import pytest
from limits import run_cases, within

from bondgraph.cli import main

GB = 10**9
SLOW_FIXTURES = ("capped",)  # marks its users slow (tests/conftest.py): a fresh interpreter runs the cases
SETUP = """
import contextlib, io
from bondgraph.cli import main

def sweep(*options):
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        code = main(["sweep", "rlc_series", "--t", "5", "--input", "u_V=1", *options])
    return {"code": code, "err": err.getvalue()}
"""
CASES = """
@case
def a_1000_squared_grid():
    return sweep("--param", "R1=1:2:1000", "--param", "L1=0.5:1:1000")

@case
def a_count_of_1e9_values():
    return sweep("--param", "R1=1:2:1e9")

@case
def points_1e9():
    return sweep("--param", "R1=1:2:3", "--points", "1000000000")
"""


@pytest.fixture(scope="module")
def capped() -> dict[str, dict[str, object]]:
    return run_cases(SETUP, CASES, seconds=20.0, memory=3 * GB)


def _refused(found: dict[str, object]) -> str:
    value = found.get("value")
    assert isinstance(value, dict), found
    assert float(found["peak_bytes"]) < 1 * GB  # refused before allocating
    assert value["code"] == 2 and "raise it with --max-memory BYTES (default 1073741824)" in value["err"]
    return str(value["err"])


def test_a_sweep_too_large_is_refused_in_the_command_line_s_terms(capped: dict[str, dict[str, object]]) -> None:
    assert "1000000 runs of 2 output(s) at 201 report times" in _refused(capped["a_1000_squared_grid"])  # --points
    assert "an array of 1000000000 values needs about 8 GB" in _refused(capped["a_count_of_1e9_values"])
    assert "--points 1000000000: an array of 1000000000 values" in _refused(capped["points_1e9"])


def test_the_command_line_names_its_own_flags(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["simulate", "rlc_series", "--t", "1e-320", "--input", "u_V=1"]) == 2
    assert "argument --t: expected a finite end time of at least 1e-300 s" in capsys.readouterr().err
    with within(20.0):
        code = main(["simulate", "nonlinear_spring", "--t", "10", "--input", "F=1e300", "--method", "LSODA",
                     "--max-steps", "300"])
    error = capsys.readouterr().err
    assert code == 2 and "spent its budget of 300 steps" in error
    assert error.rstrip().endswith("raise it with --max-steps N (default 50000, 20000 for Radau, BDF and midpoint)")
    assert main(["sweep", "rlc_series", "--param", "R1=1:2:3", "--t", "1e-320", "--input", "u_V=1"]) == 2
    assert "argument --t: expected a finite end time of at least 1e-300 s" in capsys.readouterr().err
    assert main(["simulate", "rlc_series", "--t", "1", "--input", "u_V=1", "--max-memory", "-1"]) == 2
    assert "argument --max-memory: expected a positive number of bytes, found '-1'" in capsys.readouterr().err
