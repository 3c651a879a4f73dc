"""Nothing lost: outputs are written whole or not at all, never over an input, reads never block,
and report times never move the initial state."""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

from bondgraph import BondGraph, BondGraphError, ModelFileError, derive_equations, load, simulate
from bondgraph.cli import main
from bondgraph.io.files import write_atomically

MODELS = Path(__file__).resolve().parent.parent / "models"


@pytest.fixture
def model(tmp_path: Path) -> Path:
    target = tmp_path / "m.yaml"
    shutil.copy(MODELS / "rlc_series.yaml", target)
    return target


@pytest.mark.parametrize("flag", ["--csv", "--plot"])
def test_a_simulation_never_writes_over_its_model(model: Path, flag: str, capsys: pytest.CaptureFixture[str]) -> None:
    before = model.read_bytes()
    assert main(["simulate", str(model), "--t", "1", "--input", "u_V=1", flag, str(model)]) == 2
    assert "would overwrite the input file" in capsys.readouterr().err
    assert model.read_bytes() == before


def test_a_drawing_never_writes_over_its_model(model: Path) -> None:
    before = model.read_bytes()
    assert main(["draw", str(model), "-o", str(model)]) == 2
    assert model.read_bytes() == before


def test_a_refused_picture_leaves_no_table_behind(model: Path) -> None:
    table = model.parent / "out.csv"
    assert main(["simulate", str(model), "--t", "1", "--input", "u_V=1", "--csv", str(table),
                 "--plot", str(model.parent / "p.txt")]) == 2
    assert not table.exists()


def test_a_failed_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path: Path) -> None:
    target = tmp_path / "out.csv"
    target.write_text("old\n")

    def half_then_fail(path: Path) -> None:
        path.write_text("half")
        raise BondGraphError("stopped half way")

    with pytest.raises(BondGraphError, match="half way"):
        write_atomically(target, half_then_fail)
    assert target.read_text() == "old\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.csv"]


def test_a_csv_is_complete_when_it_appears(model: Path) -> None:
    table = model.parent / "out.csv"
    assert main(["simulate", str(model), "--t", "1", "--input", "u_V=1", "--csv", str(table)]) == 0
    lines = table.read_text().splitlines()
    assert lines[0].startswith("t,") and len(lines) > 2
    assert sorted(p.name for p in model.parent.iterdir()) == ["m.yaml", "out.csv"]


@pytest.mark.skipif(sys.platform.startswith("win") or not hasattr(os, "mkfifo"), reason="needs FIFOs")
def test_a_pipe_is_refused_without_blocking(tmp_path: Path) -> None:
    pipe = tmp_path / "pipe.yaml"
    os.mkfifo(pipe)
    with pytest.raises(ModelFileError, match="expected a regular model file, found a pipe or device"):
        load(pipe)


def rc() -> BondGraph:
    bg = BondGraph("rc").add("V", "Se", input="u").add("J", "1").add("R1", "R", value=1.0).add("C1", "C", value=0.1)
    for tail, head in [("V", "J"), ("J", "R1"), ("J", "C1")]:
        bg.connect(tail, head)
    return bg


@pytest.mark.parametrize("how", ["linear system", "default", "control", "RK45"])
def test_report_times_after_the_start_do_not_move_the_initial_state(how: str) -> None:
    """q = C u (1 - exp(-t/(R C))) from rest at t = 0, reported from t = 0.5 on."""
    eqs = derive_equations(rc())
    system = eqs.linearize() if how == "linear system" else eqs
    method = {"control": "control", "RK45": "RK45"}.get(how)
    times = np.linspace(0.5, 1.0, 6)
    result = simulate(system, 1.0, u={"u": 1.0}, t_eval=times, method=method)
    np.testing.assert_allclose(result["C1.q"], 0.1 * (1 - np.exp(-times / 0.1)), rtol=1e-7)


@pytest.mark.parametrize("bad", [[float("nan")], [0.6, 0.5], [2.0]])
def test_report_times_are_checked(bad: list[float]) -> None:
    with pytest.raises(BondGraphError, match="t_eval: expected finite, increasing times within"):
        simulate(derive_equations(rc()), 1.0, u={"u": 1.0}, t_eval=bad)
