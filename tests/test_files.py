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


# -- every file written goes through the atomic writer, never over an input ------------------------------

def test_a_symlink_to_the_model_is_refused_as_an_output(model: Path, capsys: pytest.CaptureFixture[str]) -> None:
    before = model.read_bytes()
    link = model.parent / "out.csv"
    link.symlink_to(model)
    for argv in (["simulate", str(model), "--t", "1", "--input", "u_V=1", "--csv", str(link)],
                 ["draw", str(model), "-o", str(model.parent / "picture.dot")]):
        if argv[0] == "draw":
            (model.parent / "picture.dot").symlink_to(model)
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert "would overwrite the input file" in err and len(err.strip().splitlines()) == 1
    assert model.read_bytes() == before and link.is_symlink()


def test_a_bundled_model_named_by_name_is_never_written_over(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import bondgraph

    copy = tmp_path / "rlc_series.yaml"  # stands in for the installed file
    shutil.copy(MODELS / "rlc_series.yaml", copy)
    before = copy.read_bytes()
    monkeypatch.setattr(bondgraph.library, "model_path", lambda name: copy)
    monkeypatch.chdir(tmp_path)
    assert main(["simulate", "rlc_series", "--t", "1", "--input", "u_V=1", "--csv", str(copy)]) == 2
    assert "would overwrite the input file" in capsys.readouterr().err
    assert copy.read_bytes() == before


@pytest.mark.slow
def test_every_file_the_command_writes_goes_through_the_atomic_writer(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """With the writer replaced by one that only records, no command leaves a file."""
    import bondgraph.io.files

    seen: list[str] = []

    def record(files: dict[object, object], inputs: object = ()) -> None:
        seen.extend(Path(str(path)).name for path in files)

    monkeypatch.setattr(bondgraph.io.files, "write_files", record)
    monkeypatch.chdir(tmp_path)
    commands = [
        ["simulate", "rlc_series", "--t", "1", "--input", "u_V=1", "--csv", "t.csv", "--plot", "t.svg"],
        ["analyze", "rlc_series", "--input", "u_V", "--output", "C1.e", "--bode", "b.png", "--step", "s.pdf"],
        ["draw", "rlc_series", "-o", "d.png"],
        ["draw", "rlc_series", "-o", "d.dot"],
    ]
    for argv in commands:
        assert main(argv) == 0, capsys.readouterr().err
    assert sorted(seen) == ["b.png", "d.dot", "d.png", "s.pdf", "t.csv", "t.svg"]
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_the_paper_figures_go_through_the_atomic_writer(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import bondgraph.io.files
    import bondgraph.tilt.figures

    seen: list[str] = []
    monkeypatch.setattr(bondgraph.io.files, "write_files",
                        lambda files, inputs=(): seen.extend(Path(p).name for p in files))
    folder = tmp_path / "figures"
    written = bondgraph.tilt.figures.paper_figures(folder)
    assert sorted(seen) == sorted(p.name for p in written) and len(seen) == 6
    assert list(folder.iterdir()) == []


def test_a_new_file_gets_the_usual_permissions_and_a_replaced_one_keeps_its_own(tmp_path: Path) -> None:
    mask = os.umask(0o022)
    try:
        fresh, kept = tmp_path / "new.csv", tmp_path / "kept.csv"
        kept.write_text("old\n")
        kept.chmod(0o640)
        for target in (fresh, kept):
            write_atomically(target, lambda path: path.write_text("t\n"))
        assert fresh.stat().st_mode & 0o777 == 0o644  # not the 0o600 of a temporary file
        assert kept.stat().st_mode & 0o777 == 0o640 and kept.read_text() == "t\n"
    finally:
        os.umask(mask)


def test_writing_to_a_symlink_replaces_the_file_it_points_to_and_keeps_the_link(tmp_path: Path) -> None:
    real, link = tmp_path / "real.csv", tmp_path / "link.csv"
    real.write_text("old\n")
    link.symlink_to(real)
    write_atomically(link, lambda path: path.write_text("new\n"))
    assert link.is_symlink() and real.read_text() == "new\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.csv", "real.csv"]


LIMITED = """
import resource, sys
resource.setrlimit(resource.RLIMIT_FSIZE, ({size}, {size}))
from bondgraph.cli import main
sys.exit(main(sys.argv[1:]))
"""


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="RLIMIT_FSIZE as on Linux")
@pytest.mark.parametrize("kind", ["csv", "png"])
def test_a_file_size_limit_leaves_no_partial_file_and_names_the_file(tmp_path: Path, kind: str) -> None:
    import subprocess

    target = tmp_path / f"out.{kind}"
    if kind == "csv":
        argv = ["simulate", "rlc_series", "--t", "5", "--input", "u_V=1", "--csv", str(target)]
    else:
        argv = ["draw", "tilt_mechanism_paper", "-o", str(target)]
    script = LIMITED.format(size=4096)  # far below the file's size
    done = subprocess.run([sys.executable, "-c", script, *argv], capture_output=True, text=True, timeout=300,
                          cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in done.stderr, done.stderr
    assert f"{target}: cannot write the file (File too large)" in lines[0]
    assert list(tmp_path.iterdir()) == []  # neither the file nor a temporary


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="RLIMIT_FSIZE as on Linux")
def test_a_file_size_limit_keeps_the_old_file(tmp_path: Path) -> None:
    import subprocess

    target = tmp_path / "out.csv"
    target.write_text("old\n")
    script = LIMITED.format(size=4096)
    argv = ["simulate", "rlc_series", "--t", "5", "--input", "u_V=1", "--csv", str(target)]
    done = subprocess.run([sys.executable, "-c", script, *argv], capture_output=True, text=True, timeout=300)
    assert done.returncode == 2 and "out.csv: cannot write the file" in done.stderr
    assert target.read_text() == "old\n" and sorted(p.name for p in tmp_path.iterdir()) == ["out.csv"]
