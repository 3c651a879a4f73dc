"""The benchmark runner's report (benchmarks/run.py) on made-up results: no timing, no workers."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from benchmarks import run
from benchmarks.common import RunResult

ROOT = Path(__file__).resolve().parent.parent


def result(cpu: dict[str, float], *, wall_factor: float = 1.5, status: str = "ok", peak_mb: float = 100.0,
           extra: dict[str, dict[str, object]] | None = None) -> RunResult:
    """A worker's report with the given CPU seconds and wall = ``wall_factor`` x CPU."""
    wall = {phase: seconds * wall_factor for phase, seconds in cpu.items()}
    return RunResult(wall, extra or {}, peak_mb, status, dict(cpu))


def numeric(n: int, build: float, causality: float, linearize: float, growth_kb: float,
            peak_mb: float = 100.0) -> run.Measurement:
    """A numeric-chain measurement whose every phase grew the peak memory by ``growth_kb`` per storage."""
    extra = {p: {"peak_growth_bytes": int(growth_kb * 1024 * n)} for p in run.NUMERIC_PHASES}
    return run.Measurement([result({"build": build, "causality": causality, "linearize": linearize},
                                   extra=extra, peak_mb=peak_mb)], 600.0)


def one(cpu: dict[str, float], **options: object) -> run.Measurement:
    return run.Measurement([result(cpu, **options)], 600.0)  # type: ignore[arg-type]


def made_up_results() -> dict[str, run.Measurement]:
    """Every quick measurement: some targets met, some missed, one timed out."""
    return {
        "numeric-30000": numeric(30_000, 0.4, 0.2, 0.4, 0.5),
        "numeric-100000": numeric(100_000, 2.0, 1.0, 2.0, 2.0),
        "latex": run.Measurement([result({}, status="timeout")], 600.0),
        "mesh-10": one({"equations": 1.0}),
        "mesh-20": one({"equations": 4.14}),
        "loops": one({"build": 0.001, "equations": 0.5}),
        "symbolic": one({"build": 1.0, "causality": 1.0, "equations": 2.0, "linearize": 1.0}),
        "target200": one({"total": 0.8}),
        "cubic": run.Measurement([result({}, status="error: ModelError: bad law")], 600.0),
        "linear_simulation": one({"simulate": 3.0, "exact": 1.0}),
        "tilt": one({"simulate": 0.04, "rhs_lambdified": 3e-6, "rhs_hand": 2e-6}),
        "import": one({"import": 0.5, "first_use": 1.5}),
    }


def rows_by_target(rows: list[run.Row]) -> dict[str, run.Row]:
    return {row.target.strip(): row for row in rows}


def find(rows: list[run.Row], start: str) -> run.Row:
    return next(row for row in rows if row.target.strip().startswith(start))


# -- verdicts -----------------------------------------------------------------------------------
@pytest.mark.parametrize(("row", "expected"), [
    (run.Row(1, "t", 5.0, value=5.0), "met"),
    (run.Row(1, "t", 5.0, value=10.0), "MISSED by 2x"),
    (run.Row(3, "t", 1.1, "", value=1.43), "MISSED by 1.3x"),
    (run.Row(1, "t", 5.0, failure="timed out after 600 s"), "MISSED (timed out)"),
    (run.Row(1, "t", 5.0, failure="error: ValueError: x"), "MISSED (failed)"),
    (run.Row(1, "t", 5.0, failure="not run"), "not run"),
    (run.Row(1, "t", 5.0), "not measured"),
    (run.Row(1, "   build", None, value=3.0), ""),
])
def test_verdict(row: run.Row, expected: str) -> None:
    assert run.verdict(row) == expected


def test_missed_counts_timeouts_failures_and_unmeasured_but_not_information_or_not_run() -> None:
    assert run.missed(run.Row(1, "t", 5.0, value=6.0))
    assert run.missed(run.Row(1, "t", 5.0, failure="timed out after 600 s"))
    assert run.missed(run.Row(1, "t", 5.0))
    assert not run.missed(run.Row(1, "t", 5.0, value=1.0))
    assert not run.missed(run.Row(1, "t", 5.0, failure="not run"))
    assert not run.missed(run.Row(1, "t", None, value=99.0))


def test_measured_text_shows_the_judging_clock_first() -> None:
    row = run.Row(1, "t", 5.0, value=4.0, other=6.0)
    assert run.measured_text(row, "cpu") == "4 s cpu (6 s wall)"
    assert run.measured_text(row, "wall") == "4 s wall (6 s cpu)"
    assert run.measured_text(run.Row(4, "m", 1.0, "KB", value=0.5, clocked=False), "cpu") == "0.5 KB"
    assert run.measured_text(run.Row(1, "t", 5.0, failure="timed out after 600 s"), "cpu") == \
        "timed out after 600 s"


def test_report_table_has_the_four_columns_and_one_line_per_row() -> None:
    rows = [run.Row(1, "1. a target", 5.0, value=10.0, other=12.0), run.Row(1, "   a phase", None, value=1.0)]
    lines = run.report_table(rows, "cpu").splitlines()
    assert [c.strip() for c in lines[0].strip("|").split("|")] == ["target", "limit", "measured", "verdict"]
    assert len(lines) == 2 + len(rows)
    assert "<= 5 s" in lines[2] and "10 s cpu (12 s wall)" in lines[2] and "MISSED by 2x" in lines[2]
    assert lines[3].rstrip().endswith("|")


# -- measurements -> rows ---------------------------------------------------------------------------
def test_measurement_best_keeps_one_run_and_failure_names_the_timeout() -> None:
    slow = result({"a": 2.0, "b": 2.0})
    fast = result({"a": 2.5, "b": 0.5})
    measurement = run.Measurement([slow, fast], 300.0)
    assert measurement.best(("a", "b"), "cpu") is fast
    assert measurement.failure(("a", "b")) is None
    broken = run.Measurement([result({"a": 1.0}, status="timeout")], 300.0)
    assert broken.best(("a", "b"), "cpu") is None
    assert broken.failure(("a", "b")) == "timed out after 300 s"


def test_quick_rows_from_made_up_results() -> None:
    rows = run.all_rows(made_up_results(), "cpu", full=False, peers=None, peers_timeout=900.0)
    first = find(rows, "1. numeric chain N=100000")
    assert first.value == pytest.approx(5.0) and first.other == pytest.approx(7.5)
    assert run.verdict(first) == "met"
    exponent = find(rows, "3. growth exponent")
    assert exponent.value == pytest.approx(math.log(5.0 / 1.0) / math.log(100_000 / 30_000))
    assert run.verdict(exponent).startswith("MISSED by")
    memory = [row for row in rows if row.number == 4]
    assert [row.value for row in memory] == pytest.approx([2.0, 2.0, 2.0])
    assert all(run.verdict(row) == "MISSED by 2x" for row in memory)
    mesh = find(rows, "6. growth exponent")
    assert mesh.value == pytest.approx(math.log(4.14) / math.log(1160 / 280))
    assert run.measured_text(find(rows, "5. LaTeX"), "cpu") == "timed out after 600 s"
    assert run.verdict(find(rows, "10. cubic chain")) == "MISSED (failed)"
    assert find(rows, "11. linear chain").value == pytest.approx(3.0)
    assert find(rows, "12. tilt mechanism: 2 s step").value == pytest.approx(40.0)
    assert find(rows, "12. tilt mechanism: lambdified").value == pytest.approx(1.5)
    assert not any(row.number in (2, 14) for row in rows)


def test_rows_of_a_measurement_not_run_say_so() -> None:
    rows = run.all_rows({}, "wall", full=True, peers=None, peers_timeout=900.0)
    judged = [row for row in rows if row.limit is not None]
    assert judged and all(run.verdict(row) == "not run" for row in judged)
    peers = find(rows, "14.")
    assert "compare_peers.py" in run.measured_text(peers, "wall")


def test_full_rows_have_the_large_chain_and_its_peak_memory() -> None:
    results = made_up_results()
    results["numeric-1000000"] = numeric(1_000_000, 20.0, 10.0, 20.0, 0.1, peak_mb=9216.0)
    rows = run.all_rows(results, "cpu", full=True, peers=None, peers_timeout=900.0)
    assert run.verdict(find(rows, "2. numeric chain N=1000000: build")) == "met"
    peak = find(rows, "2. numeric chain N=1000000: peak memory")
    assert peak.value == pytest.approx(9.0) and run.verdict(peak) == "MISSED by 1.12x"
    assert "N=100000 -> 1000000" in find(rows, "3. growth").target
    assert all("N=1000000" in row.target for row in rows if row.number == 4)


def peers_json() -> dict[str, object]:
    """compare_peers.py's JSON: the header and the rows it writes."""
    header = ["N", "this project: wall s (cpu s)", "BondGraphTools 0.4.6: wall s (cpu s)",
              "bondgraph 0.2.0: wall s (cpu s)", "BondGraphTools 0.4.6 / this (cpu)", "bondgraph 0.2.0 / this (cpu)",
              "A check"]
    rows = [["100", "0.09 (0.08)", "timeout", "20 (19)", "-", "238", "-"],
            ["200", "0.2 (0.18)", "skipped (timed out at a smaller N)", "90 (90)", "-", "500", "-"]]
    return {"header": header, "rows": rows}


def test_peer_rows_give_the_ratio_or_the_bound_a_timeout_implies() -> None:
    rows = run.peer_rows(peers_json(), "cpu", 900.0)
    texts = {row.target: run.measured_text(row, "cpu") for row in rows}
    assert texts["14. bondgraph 0.2.0 / this, derive equations, N=200"].startswith("500 (90 s / 0.18 s cpu)")
    assert texts["14. BondGraphTools 0.4.6 / this, derive equations, N=200"] == \
        "timed out after 900 s at N=100 (ratio >= 5000)"
    assert all(run.verdict(row) == "" for row in rows)


def test_peer_rows_from_a_file_that_is_not_the_peers_json_say_so(tmp_path: Path) -> None:
    path = tmp_path / "peers.json"
    path.write_text("[1, 2]")
    rows = run.peer_rows(run.read_peers(path), "cpu", 900.0)
    assert "not the JSON of compare_peers.py" in run.measured_text(rows[0], "cpu")
    assert "could not read" in str(run.read_peers(tmp_path / "missing.json"))
    path.write_text(json.dumps(peers_json()))
    assert run.read_peers(path) == peers_json()


# -- the command ----------------------------------------------------------------------------------
def test_strict_exits_1_on_a_miss_and_the_report_is_one_table(monkeypatch: pytest.MonkeyPatch,
                                                               capsys: pytest.CaptureFixture[str],
                                                               tmp_path: Path) -> None:
    monkeypatch.setattr(run, "run_jobs", lambda jobs, timeout, repeat: made_up_results())
    assert run.main(["--quick"]) == 0
    assert run.main(["--quick", "--strict", "--json", str(tmp_path / "r.json")]) == 1
    out = capsys.readouterr().out
    assert "| target" in out and "load average" in out and "numpy" in out
    saved = json.loads((tmp_path / "r.json").read_text())
    assert {"machine", "clock", "measurements", "rows"} <= set(saved)
    assert any(row["verdict"] == "MISSED (timed out)" for row in saved["rows"])


def test_strict_exits_0_when_every_selected_target_is_met(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(run, "run_jobs", lambda jobs, timeout, repeat: made_up_results())
    assert run.main(["--quick", "--strict", "--only", "8,9"]) == 0


def test_help_works_as_a_script() -> None:
    done = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "run.py"), "--help"], capture_output=True,
                          text=True, timeout=60, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    for option in ("--quick", "--full", "--strict", "--json", "--clock", "--timeout", "--peers-json"):
        assert option in done.stdout
