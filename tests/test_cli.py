"""The command line, in-process (main(argv) -> int) and once as the installed script."""

import json
import shutil
import subprocess
import sys

import numpy as np
import pytest

from bondgraph import derive_equations, load_model
from bondgraph.cli import EXAMPLES, build_parser, main


def run(argv, capsys):
    code = main(argv)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_check_passes_on_a_model_with_an_expected_block(capsys, models_dir):
    code, out, _ = run(["check", str(models_dir / "dc_motor.yaml")], capsys)
    assert code == 0 and "matches the expected block" in out


def test_check_exits_1_on_a_mismatch(capsys, tmp_path, models_dir):
    text = (models_dir / "rlc_series.yaml").read_text().replace("A: [[-4.0, -10.0]", "A: [[-4.0, -11.0]")
    path = tmp_path / "wrong.yaml"
    path.write_text(text)
    code, out, _ = run(["check", str(path)], capsys)
    assert code == 1 and "MISMATCH A" in out


def test_equations_json_matches_the_api(capsys):
    code, out, _ = run(["equations", "tilt_mechanism_paper", "--format", "json", "--coordinates", "coenergy"], capsys)
    assert code == 0
    data = json.loads(out)
    lin = derive_equations(load_model("tilt_mechanism_paper"), coordinates="coenergy").linearize()
    assert data["states"] == ["I2.f", "I8.f", "I15.f"]
    np.testing.assert_allclose(data["A"], lin.A)
    np.testing.assert_allclose(data["B"], lin.B)
    eig = [complex(a, b) for a, b in data["eigenvalues"]]
    np.testing.assert_allclose(eig, lin.eigenvalues())
    assert round(eig[2].real, 4) == -70.1949


def test_standalone_latex_document_contains_the_matrices(capsys):
    code, out, _ = run(["equations", "rlc_series", "--format", "latex", "--standalone"], capsys)
    assert code == 0
    assert out.startswith("\\documentclass") and out.rstrip().endswith("\\end{document}")
    assert "A = \\left[" in out and "B = \\left[" in out and "\\dot{p}_{L_{1}}" in out


def test_text_equations_show_eigenvalues_and_class(capsys):
    code, out, _ = run(["equations", "rlc_series"], capsys)
    assert code == 0 and "stable focus" in out and "-2 + 4j" in out


def test_simulate_writes_csv_with_the_analytic_capacitor_voltage(capsys, tmp_path):
    csv = tmp_path / "out.csv"
    code, _, _ = run(["simulate", "rlc_series", "--t", "3", "--input", "u_V=1", "--csv", str(csv)], capsys)
    assert code == 0
    data = np.genfromtxt(csv, delimiter=",", names=True)
    t = data["t"]
    # underdamped RLC step: v_C = 1 - exp(-2t) (cos 4t + 0.5 sin 4t)
    want = 1 - np.exp(-2 * t) * (np.cos(4 * t) + 0.5 * np.sin(4 * t))
    np.testing.assert_allclose(data["C1e"], want, atol=1e-6)


def test_analyze_prints_eigenvalues_and_step_metrics(capsys, tmp_path):
    step = tmp_path / "step.png"
    argv = ["analyze", "tilt_conventional", "--input", "E", "--output", "wo.f", "--step", str(step)]
    code, out, _ = run(argv, capsys)
    assert code == 0 and "stable node" in out and "-1818.0676" in out
    assert step.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_draw_png_and_dot(capsys, tmp_path):
    png, dot = tmp_path / "g.png", tmp_path / "g.dot"
    assert run(["draw", "tilt_mechanism_rigid", "-o", str(png)], capsys)[0] == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert run(["draw", "tilt_mechanism_rigid", "-o", str(dot)], capsys)[0] == 0
    assert dot.read_text().startswith("digraph")


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["check", "/no/such/file.yaml"], "no such file"),
        (["check", "."], "found a directory"),
        (["nosuch"], "invalid choice"),
        (["equations", "rlc_series", "--bogus"], "unrecognized arguments"),
        (["simulate", "rlc_series", "--t", "-1"], "expected a positive number"),
        (["simulate", "rlc_series", "--t", "abc"], "expected a positive number"),
        (["simulate", "rlc_series", "--t", "1", "--input", "u_V=__import__('os')"], "--input"),
        (["simulate", "rlc_series", "--t", "1", "--input", "u_V=().__class__"], "--input"),
        (["draw", "rlc_series", "-o", "x.jpg"], "expected a .png, .svg or .dot"),
    ],
)
def test_bad_input_is_one_line_on_stderr_and_exit_2(argv, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _, err = run(argv, capsys)
    assert code == 2
    assert message in err and len(err.strip().splitlines()) == 1
    assert "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_not_yaml_is_a_clear_error(capsys, tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("elements: [unclosed\n")
    code, _, err = run(["check", str(path)], capsys)
    assert code == 2 and "bad.yaml" in err and "not valid YAML" in err


def test_installed_console_script_runs():
    exe = shutil.which("bondgraph", path=str(__import__("pathlib").Path(sys.executable).parent))
    if exe is None:
        pytest.skip("the console script is not installed in this environment")
    command = [exe, "equations", "rlc_series", "--format", "json"]
    done = subprocess.run(command, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0
    assert json.loads(done.stdout)["A"] == [[-4.0, -10.0], [2.0, 0.0]]


def test_every_example_parses_and_names_no_paper_model():
    parser = build_parser()
    for command, example in EXAMPLES.items():
        words = example.split()
        assert words[:2] == ["bondgraph", command]
        assert parser.parse_args([w.strip("'") for w in words[1:]]).command == command
        assert command == "reproduce" or "tilt" not in example, example


def test_analyze_the_neutral_example(capsys, tmp_path):
    # 20/(s^2 + 4 s + 20): poles -2 +/- 4j, zeta 0.4472, omega_n sqrt(20), unit steady state
    argv = ["analyze", "rlc_series", "--input", "u_V", "--output", "C1.e"]
    code, out, _ = run(argv, capsys)
    assert code == 0 and "stable focus" in out
    assert "eigenvalue -2 + 4j   damping 0.4472   natural frequency 4.47214 rad/s" in out
    assert "steady state 1" in out


def test_reproduce_json_and_text(capsys):
    code, out, _ = run(["reproduce", "--format", "json"], capsys)
    assert code == 0
    rows = json.loads(out)
    assert rows[0]["quantity"] == "gear ratio N = N1 N2 (sec. 2.1)" and rows[0]["paper"] == 36.0009
    pair = next(r for r in rows if r["quantity"] == "bond graph: eigenvalue pair (sec. 3.2)")
    assert pair["paper"] == [-1731.09481, 621.594]
    assert [round(x, 4) for x in pair["engine"]] == [-1731.0948, 621.594]
    code, out, _ = run(["reproduce", "--no-notes", "--k-theta", "10"], capsys)
    lines = out.splitlines()
    assert code == 0 and lines[0] == "Tilt mechanism, bond graph of Fig. 10 (co-energy variables):"
    assert lines[4].startswith("  eigenvalues: -1731.094810-621.594016j")
    assert lines[6].split()[:1] == ["quantity"] and len(lines) == 7 + len(rows) + 1
