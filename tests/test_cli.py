"""The command line, in-process (main(argv) -> int) and once as the installed script."""

import contextlib
import functools
import html
import io
import json
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import bondgraph
from bondgraph import derive_equations, load_model
from bondgraph.cli import EXAMPLES, build_parser, main
from bondgraph.library import model_names


def run(argv, capsys):
    code = main(argv)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


@functools.cache
def reproduced(*options: str) -> tuple[int, str]:
    """The exit code and output of ``bondgraph reproduce OPTIONS``, run once per options (it takes seconds)."""
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        code = main(["reproduce", *options])
    return code, printed.getvalue()


def step_metrics_printed(out):
    """The ``name: text`` lines under ``step response ...:`` in the output of ``analyze``."""
    lines = out.splitlines()
    start = next(k for k, line in enumerate(lines) if line.startswith("step response"))
    return {line[2:16].strip(): line[16:].strip() for line in lines[start + 1 : start + 6]}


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
    assert "A &= \\left[" in out and "B &= \\left[" in out and "\\dot{p}_{L_{1}}" in out
    assert out.count("\\[") == 1 and out.count("\\begin{aligned}") == 1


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


@pytest.mark.slow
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


def svg_texts(path):
    """The text of every ``<text>`` element of an SVG file (matplotlib keeps text as text)."""
    found = re.findall(r"<text\b[^>]*>(.*?)</text>", path.read_text(encoding="utf-8"), flags=re.DOTALL)
    return [html.unescape(re.sub(r"<[^>]+>", "", text)).strip() for text in found]


@pytest.mark.slow
def test_draw_pdf(capsys, tmp_path):
    pdf = tmp_path / "g.pdf"
    code, out, _ = run(["draw", "rlc_series", "-o", str(pdf)], capsys)
    assert code == 0 and f"wrote {pdf}" in out
    assert pdf.read_bytes()[:4] == b"%PDF"


def test_simulate_plots_only_the_outputs_asked_for(capsys, tmp_path):
    svg = tmp_path / "x.svg"
    argv = ["simulate", "rlc_series", "--t", "3", "--input", "u_V=heaviside(t)", "--plot", str(svg),
            "--outputs", "C1.e"]
    assert run(argv, capsys)[0] == 0
    texts = svg_texts(svg)
    assert "C1.e" in texts
    assert not any("L1.p" in text or "C1.q" in text for text in texts)
    assert "rlc_series: response to u_V = heaviside(t)" in texts


@pytest.mark.slow
def test_simulate_plots_the_states_without_outputs(capsys, tmp_path):
    svg = tmp_path / "x.svg"
    argv = ["simulate", "rlc_series", "--t", "3", "--x0", "C1.q=0.1", "--input", "u_V=0", "--plot", str(svg)]
    assert run(argv, capsys)[0] == 0
    texts = svg_texts(svg)
    assert "L1.p" in texts and "C1.q" in texts and "C1.e" not in texts and "L1.f" not in texts
    assert "rlc_series: response to u_V = 0" in texts


@pytest.mark.slow
def test_analyze_step_plot_marks_the_metrics(capsys, tmp_path):
    svg, bode = tmp_path / "s.svg", tmp_path / "b.svg"
    argv = ["analyze", "rlc_series", "--input", "u_V", "--output", "C1.e", "--step", str(svg), "--bode", str(bode)]
    code, out, _ = run(argv, capsys)
    assert code == 0
    printed = step_metrics_printed(out)["settling time"].split()[0]  # "1.8676"
    texts = svg_texts(svg)
    assert "step response: u_V -> C1.e" in texts and "C1.e" in texts  # the title and the y label
    settling = [text for text in texts if text.startswith("settling time ")]
    assert len(settling) == 1 and settling[0].endswith(" s")
    assert abs(float(settling[0].split()[2]) - float(printed)) < 1e-3
    assert any(text.startswith("peak ") and "overshoot" in text for text in texts)
    assert any(text.startswith("steady state ") for text in texts)
    assert "Bode plot: u_V -> C1.e" in svg_texts(bode)


@pytest.mark.slow
def test_analyze_step_plot_leaves_out_metrics_that_do_not_exist(capsys, tmp_path):
    svg = tmp_path / "s.svg"
    code, out, _ = run(["analyze", "rlc_series", "--output", "L1.f", "--step", str(svg)], capsys)
    assert code == 0 and "undefined" in step_metrics_printed(out)["settling time"]
    texts = svg_texts(svg)
    assert not any(text.startswith("settling time") for text in texts)
    assert "step response: u_V -> L1.f" in texts


@pytest.mark.parametrize(("quiet", "expected"), [([], None), (["--quiet"], False)])
def test_quiet_turns_the_progress_bar_off(quiet, expected, capsys, monkeypatch):
    seen = []
    simulate = bondgraph.simulate

    def spy(*args, **kwargs):
        seen.append(kwargs.get("progress", "not given"))
        return simulate(*args, **kwargs)

    monkeypatch.setattr(bondgraph, "simulate", spy)
    code, _, _ = run([*quiet, "simulate", "rlc_series", "--t", "1", "--input", "u_V=sin(t)"], capsys)
    assert code == 0 and seen == [expected]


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
        (["draw", "rlc_series", "-o", "x.jpg"], "expected a .png, .svg, .pdf or .dot"),
        (["simulate", "rlc_series", "--t", "1", "--input", "u_V=1", "--plot", "x.gif"], "--plot x.gif: expected a"),
        (["analyze", "rlc_series", "--output", "C1.e", "--step", "s.jpg"], "--step s.jpg: expected a .png"),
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


@pytest.mark.slow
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
    assert "step response u_V -> C1.e:" in out
    metrics = step_metrics_printed(out)
    assert metrics["steady state"] == "1" and metrics["overshoot"].endswith(" %")
    assert metrics["settling time"].endswith("s (2 % band)")


@pytest.mark.slow
def test_reproduce_json_and_text(capsys):
    code, out = reproduced("--format", "json")
    assert code == 0
    rows = json.loads(out)
    assert rows[0]["quantity"] == "gear ratio N = N1 N2 (sec. 2.1)" and rows[0]["paper"] == 36.0009
    pair = next(r for r in rows if r["quantity"] == "bond graph: eigenvalue pair (sec. 3.2)")
    assert pair["paper"] == [-1731.09481, 621.594]
    assert [round(x, 4) for x in pair["engine"]] == [-1731.0948, 621.594]
    code, out = reproduced("--no-notes", "--k-theta", "10")
    lines = out.splitlines()
    assert code == 0 and lines[0] == "Tilt mechanism, bond graph of Fig. 10 (co-energy variables):"
    assert lines[4].startswith("  eigenvalues: -1731.094810-621.594016j")
    assert lines[6].split()[:1] == ["quantity"] and set(lines[7]) == {"-", " "}
    # one row per quantity, each starting at the margin (a long quantity continues indented)
    starts = [line for line in lines[8:] if line and not line.startswith(" ")]
    assert len(starts) == len(rows)
    assert all(row["note"] not in out for row in rows if len(row["note"]) > 40)


# -- messages and options in the command line's terms ------------------------------------------------


def test_missing_input_names_the_input_option(capsys):
    code, _, err = run(["simulate", "rlc_series", "--t", "1"], capsys)
    assert code == 2 and "--input NAME=EXPR" in err and "u=" not in err and "u_V" in err


def test_missing_output_names_the_output_option(capsys):
    code, _, err = run(["analyze", "rlc_series", "--input", "u_V"], capsys)
    assert code == 2 and "name one with --output NAME" in err and "output=" not in err
    code, _, err = run(["analyze", "dc_motor", "--output", "Jr.f"], capsys)
    assert code == 2 and "name one with --input NAME" in err and "input=" not in err


def test_method_errors_name_the_method_option(capsys):
    code, _, err = run(["simulate", "rlc_series", "--t", "1", "--input", "u_V=1", "--method", "foo"], capsys)
    assert code == 2 and err.count("--method") == 2 and "None" not in err
    code, _, err = run(["simulate", "nonlinear_spring", "--t", "1", "--input", "F=1", "--method", "control"], capsys)
    assert code == 2 and "--method: 'control' needs a linear, time-invariant model" in err
    assert "linearize(at=" not in err


@pytest.mark.parametrize("where", ["before", "after"])
def test_debug_and_quiet_go_before_or_after_the_command(where, capsys):
    words = ["simulate", "rlc_series", "--t", "1"]
    argv = ["--debug", "--quiet", *words] if where == "before" else [*words, "--debug", "--quiet"]
    args = build_parser().parse_args(argv)
    assert args.debug and args.quiet
    code, _, err = run(argv, capsys)
    assert code == 2 and "Traceback" in err and err.rstrip().splitlines()[-1].startswith("bondgraph simulate:")
    plain = build_parser().parse_args(words)
    assert not plain.debug and not plain.quiet
    assert build_parser().parse_args(["--quiet", "models"]).quiet


def test_options_with_values_leave_the_model_alone(capsys):
    argv = ["simulate", "--x0", "C1.q=0.1", "rlc_series", "--t", "1", "--input", "u_V=0", "--x0", "L1.p=0"]
    args = build_parser().parse_args(argv)
    assert args.model == "rlc_series" and args.x0 == ["C1.q=0.1", "L1.p=0"]
    code, out, _ = run(argv, capsys)
    assert code == 0 and "C1.q" in out
    # several inputs: one flag each, or separated by commas outside parentheses
    code, out, _ = run(["simulate", "dc_motor", "--t", "1", "--input", "u_V=1", "--input", "u_TL=0"], capsys)
    assert code == 0
    code, again, _ = run(["simulate", "dc_motor", "--t", "1", "--input", "u_V=1, u_TL=min(t, 0)"], capsys)
    assert code == 0 and again == out


def test_several_problems_are_one_per_line(capsys, tmp_path):
    path = tmp_path / "two.yaml"
    path.write_text(
        "name: two\nconvention_version: 1\nelements:\n  - {name: V, type: Sx}\n  - {name: J, type: '1'}\n"
        "  - {name: R1, type: Q, value: 2.0}\nbonds: [[V, J], [J, R1]]\n"
    )
    code, _, err = run(["check", str(path)], capsys)
    lines = err.rstrip().splitlines()
    assert code == 2 and lines[0].startswith("bondgraph check: 2 problems")
    assert len(lines) == 3 and "'Sx'" in lines[1] and "'Q'" in lines[2]
    assert all(line.lstrip().startswith("- ") for line in lines[1:]) and "; -" not in err


@pytest.mark.slow
def test_reproduce_fits_a_100_column_terminal(capsys):
    for options in ((), ("--no-notes", "--k-theta", "10")):
        code, out = reproduced(*options)
        assert code == 0
        long = [line for line in out.splitlines() if len(line) > 100]
        assert not long, long[:3]


@pytest.mark.slow
def test_reproduce_notes_are_under_their_rows(capsys):
    code, out = reproduced()
    text = " ".join(line.strip() for line in out.splitlines())
    assert code == 0 and "the printed 36.0009 drops a 0 (no effect on any result)" in text


class _Recorded(bondgraph.BondGraphError):
    pass


@pytest.fixture
def recorded_outputs(monkeypatch):
    """Record the ``outputs`` the command passes to derive_equations, then stop."""
    seen = []

    def derive(bg, outputs=None, **options):
        seen.append(outputs)
        raise _Recorded("recorded")

    monkeypatch.setattr(bondgraph, "derive_equations", derive)
    return seen


def test_output_expressions_are_passed_on_as_text(recorded_outputs, capsys):
    argv = ["equations", "rlc_series", "--outputs", "C1.q - L1.p, atan2(C1.q, L1.p)", "--outputs", "f2"]
    code, _, err = run(argv, capsys)
    assert code == 2 and "recorded" in err
    assert recorded_outputs == [["C1.q - L1.p", "atan2(C1.q, L1.p)", "f2"]]
    run(["simulate", "rlc_series", "--t", "1", "--outputs", "(C1.q + L1.p) / 2"], capsys)
    assert recorded_outputs[-1] == ["(C1.q + L1.p) / 2"]
    # analyze derives its --output too, after the model's own outputs
    run(["analyze", "rlc_series", "--input", "u_V", "--output", "C1.e - L1.f"], capsys)
    assert recorded_outputs[-1] == ["L1.f", "C1.e", "C1.e - L1.f"]
    run(["analyze", "rlc_series", "--output", "C1.e"], capsys)
    assert recorded_outputs[-1] is None


# -- no nan or inf in what the command prints -------------------------------------------------------

NAN_OR_INF = re.compile(r"(?i)(?<![\w.])[-+]?(nan|inf|infinity)(?![\w])")


def readme_cli_examples():
    """The commands of README.md's command-line section."""
    text = (Path(__file__).resolve().parent.parent / "README.md").read_text(encoding="utf-8")
    section = text.split("## Command line", 1)[1].split("\n## ", 1)[0]
    block = section.split("```sh", 1)[1].split("```", 1)[0]
    return [line.split("#", 1)[0].strip() for line in block.strip().splitlines()]


def test_the_pattern_finds_nan_and_inf():
    assert all(NAN_OR_INF.search(t) for t in ["x = nan", "-inf s", "NaN,", "peak Infinity", "(inf)"])
    assert not any(NAN_OR_INF.search(t) for t in ["information", "infinite", "finance", "u_inf"])


@pytest.mark.slow
@pytest.mark.parametrize("command", readme_cli_examples())
def test_readme_cli_examples_print_no_nan_or_inf(command, capsys, tmp_path, monkeypatch, models_dir):
    monkeypatch.chdir(tmp_path)
    words = [w.replace("models/", f"{models_dir}/", 1) if w.startswith("models/") else w
             for w in shlex.split(command)]
    assert words[0] == "bondgraph"
    code, out, err = run(words[1:], capsys)
    assert code == 0, err
    assert not NAN_OR_INF.search(out + err), (out + err)[:2000]


def model_cases():
    for name in model_names():
        eqs = derive_equations(load_model(name))
        inputs = [f"{u}=heaviside(t)" for u in eqs.inputs]
        yield name, ["check", name]
        for coordinates in ("energy", "coenergy"):
            for fmt in ("text", "latex", "json"):
                yield name, ["equations", name, "--coordinates", coordinates, "--format", fmt]
        yield name, ["simulate", name, "--t", "5", *(f"--input={u}" for u in inputs)]
        for u in eqs.inputs or [None]:
            for y in eqs.outputs or [None]:
                yield name, ["analyze", name, *(["--input", u] if u else []), *(["--output", y] if y else [])]


MODEL_CASES = list(model_cases())


@pytest.mark.parametrize(("name", "argv"), MODEL_CASES, ids=[" ".join(a) for _, a in MODEL_CASES])
def test_every_command_on_every_bundled_model_prints_no_nan_or_inf(name, argv, capsys):
    code, out, err = run(argv, capsys)
    # refusals (co-energy coordinates of a nonlinear storage) are fine; a crash is not
    assert code in (0, 1, 2) and "Traceback" not in err
    assert not NAN_OR_INF.search(out + err), (out + err)[:2000]
    if argv[0] == "equations" and "json" in argv and code == 0:
        json.loads(out)


# -- errors that tell the truth: one line, the right exit code, no traceback or warning -----------------

def assert_one_line(err: str) -> None:
    """Exactly one line on stderr, with neither a traceback nor a Python warning."""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err and "Warning:" not in err and "Warning " not in err, err


def with_expected(models_dir: Path, tmp_path: Path, old: str, new: str) -> Path:
    text = (models_dir / "rlc_series.yaml").read_text()
    assert old in text
    path = tmp_path / "m.yaml"
    path.write_text(text.replace(old, new))
    return path


MALFORMED_EXPECTED = [
    ("order: 2", "order: two", "line 20: expected.order: expected a whole number >= 0, found 'two'"),
    ("order: 2", "order: true", "expected.order: expected a whole number >= 0, found True"),
    ("A: [[-4.0, -10.0], [2.0, 0.0]]", "A: [[-4.0, -10.0], [2.0]]", "expected.A: expected a matrix"),
    ("A: [[-4.0, -10.0], [2.0, 0.0]]", "A: abc", "expected.A: expected a matrix"),
    ("states: [L1.p, C1.q]", "states: L1.p", "expected.states: expected a list of state names"),
    ("eigenvalues: [[-2.0, 4.0], [-2.0, -4.0]]", "eigenvalues: [-2.0, 4.0]",
     "expected.eigenvalues: expected a list of [real, imaginary] pairs"),
    ("order: 2", "order: 2\n  eigenvalue: [[1, 2]]", "expected: unknown key 'eigenvalue'; expected one of"),
    ("- {input: u_V, output: C1.e, num: [20.0], den: [1.0, 4.0, 20.0]}",
     "- {input: u_V, output: C1.e, num: [20.0]}", "expected.transfer_functions item 2: expected the key 'den'"),
    ("causality: {conflict: false,", "causality: {conflict: 0,", "expected.causality.conflict: expected true or false"),
    ("error: null", "error: conflict", "expected.error: expected null or causal_conflict"),
    ("order: 2", "order: 2\n  at: {x: 1}", "expected block: operating point at: x is not among the states"),
]


@pytest.mark.parametrize(("old", "new", "words"), MALFORMED_EXPECTED, ids=[c[2][:40] for c in MALFORMED_EXPECTED])
def test_check_exits_2_on_a_malformed_expected_block(old, new, words, capsys, tmp_path, models_dir):
    path = with_expected(models_dir, tmp_path, old, new)
    code, _, err = run(["check", str(path)], capsys)
    assert code == 2, err
    assert_one_line(err)
    assert err.startswith(f"bondgraph check: {path}") and words in err, err


def test_check_exits_2_on_an_expected_block_that_is_not_a_mapping(capsys, tmp_path, models_dir):
    text = (models_dir / "rlc_series.yaml").read_text()
    path = tmp_path / "m.yaml"
    path.write_text(text.split("expected:")[0] + "expected: [1, 2]\n")
    code, _, err = run(["check", str(path)], capsys)
    assert code == 2 and "expected: expected a mapping of at, error, order" in err
    assert_one_line(err)


@pytest.mark.parametrize(
    ("old", "new", "mismatch"),
    [
        ("A: [[-4.0, -10.0], [2.0, 0.0]]", "A: [[1, 2, 3], [1, 2, 3], [1, 2, 3]]", "MISMATCH A: expected a 3x3 matrix"),
        ("eigenvalues: [[-2.0, 4.0], [-2.0, -4.0]]", "eigenvalues: [[-2.0, 4.0], [-2.0, -4.0], [1, 0]]",
         "MISMATCH eigenvalues: expected 3"),
        ("- {input: u_V, output: C1.e,", "- {input: u_X, output: C1.e,", "MISMATCH transfer function u_X -> C1.e"),
    ],
)
def test_check_exits_1_only_for_a_real_mismatch(old, new, mismatch, capsys, tmp_path, models_dir):
    code, out, err = run(["check", str(with_expected(models_dir, tmp_path, old, new))], capsys)
    assert code == 1 and mismatch in out and err == "", (out, err)


def test_a_huge_input_the_solution_can_hold_simulates(capsys):
    code, out, err = run(["simulate", "rlc_series", "--t", "1", "--input", "u_V=1e100"], capsys)
    assert code == 0 and err == ""
    assert "C1.e = 1.139672085e+100" in out


def test_an_input_that_makes_the_solution_overflow_is_named(capsys):
    code, _, err = run(["simulate", "nonlinear_spring", "--t", "1", "--input", "F=1e100"], capsys)
    assert code == 2
    assert_one_line(err)
    assert "--input F=1e100 reaches 1e+100 on [0, 1]: the solution overflows" in err


def test_an_initial_state_that_makes_the_solution_overflow_is_named(capsys):
    code, _, err = run(["simulate", "rlc_series", "--t", "1", "--input", "u_V=1", "--x0", "C1.q=1e308"], capsys)
    assert code == 2 and "--x0 C1.q=1e+308 reaches 1e+308" in err
    assert_one_line(err)


@pytest.mark.parametrize(("k_theta", "words"), [
    ("1e308", "coefficients that are not finite"),
    pytest.param("1e-300", "cannot be computed in floating point", marks=pytest.mark.slow),
])
def test_reproduce_with_a_k_theta_out_of_range_is_one_line(k_theta, words, capsys):
    code, out, err = run(["reproduce", "--k-theta", k_theta], capsys)
    assert code == 2 and out == ""
    assert_one_line(err)
    assert err.startswith("bondgraph reproduce: ") and "K_θ = " in err and words in err, err


@pytest.mark.slow
def test_reproduce_out_of_range_in_a_fresh_process_prints_no_warning_or_traceback():
    """numpy's RuntimeWarning used to come before a LinAlgError's traceback."""
    command = [sys.executable, "-m", "bondgraph.cli", "reproduce", "--k-theta", "1e-300"]
    done = subprocess.run(command, capture_output=True, text=True, timeout=300,
                          env={**__import__("os").environ, "PYTHONWARNINGS": "always"})
    assert done.returncode == 2, done.stderr
    assert_one_line(done.stderr)


NOISY = """
import sys, warnings
import bondgraph
from bondgraph.cli import main

derive = bondgraph.derive_equations

def noisy(*args, **kwargs):
    warnings.warn("overflow encountered in multiply", RuntimeWarning, stacklevel=1)
    if FAIL:
        raise bondgraph.errors.DomainError("the equations overflow")
    return derive(*args, **kwargs)

bondgraph.derive_equations = noisy
sys.exit(main(sys.argv[1:]))
"""


def run_noisy(fail, *argv):
    """The command in a fresh process (Python's own warning display), derive_equations warning first."""
    script = NOISY.replace("FAIL", str(fail))
    done = subprocess.run([sys.executable, "-c", script, *argv], capture_output=True, text=True, timeout=300)
    return done.returncode, done.stdout, done.stderr


@pytest.mark.slow
def test_a_library_warning_before_an_error_is_not_printed():
    code, _, err = run_noisy(True, "equations", "rlc_series")
    assert code == 2 and err == "bondgraph equations: the equations overflow\n"


@pytest.mark.slow
def test_a_library_warning_of_a_command_that_succeeds_is_not_printed():
    code, out, err = run_noisy(False, "equations", "rlc_series")
    assert code == 0 and "d(L1.p)/dt" in out and err == ""


@pytest.mark.slow
def test_debug_shows_the_warnings():
    code, _, err = run_noisy(True, "--debug", "equations", "rlc_series")
    assert code == 2 and "warning: RuntimeWarning at " in err and "overflow encountered in multiply" in err
    assert "Traceback" in err and err.rstrip().splitlines()[-1] == "bondgraph equations: the equations overflow"


def test_a_singular_model_is_one_clean_warning_line(capsys, tmp_path):
    path = tmp_path / "sing.yaml"
    path.write_text(
        "elements:\n  - {name: V, type: Se, input: u}\n  - {name: J, type: '1'}\n  - {name: L, type: I, value: 1.0}\n"
        "  - {name: R, type: R, law: 'f/(1 + x)'}\nbonds: [[V, J], [J, L], [J, R]]\n"
        "aux_states:\n  - {name: x, rate: {bond: [J, L]}}\n"
    )
    code, out, err = run(["equations", str(path)], capsys)
    assert code == 0 and "d(L.p)/dt" in out
    assert err.startswith("bondgraph equations: warning: model 'sing': the state equations divide by x + 1")
    assert_one_line(err)
    assert "eqs.report()" not in err


def test_an_unforeseen_failure_is_one_line_and_exit_3(monkeypatch, capsys):
    def broken(*args, **kwargs):
        raise KeyError("C1.q")

    monkeypatch.setattr(bondgraph, "derive_equations", broken)
    code, _, err = run(["equations", "rlc_series"], capsys)
    assert code == 3
    assert_one_line(err)
    assert err.startswith("bondgraph equations: unexpected KeyError: 'C1.q' (a bug in bondgraph")
    code, _, err = run(["equations", "rlc_series", "--debug"], capsys)
    assert code == 3 and "Traceback" in err


def test_an_interrupt_is_one_line_and_exit_130(monkeypatch, capsys):
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(bondgraph, "derive_equations", interrupted)
    code, _, err = run(["equations", "rlc_series"], capsys)
    assert code == 130 and err == "bondgraph equations: interrupted\n"


# -- a fuzz-like loop: bad values of every option give exit 2 and one line on stderr ------------------

NUMBERS = ["nan", "inf", "-inf", "-1", "0", "1e308", "", "nosuch"]
NAMES = ["nan", "inf", "", "nosuch", "C9.e", "1e308*("]
FILES = ["", "x.jpg", "nosuch"]


def bad_arguments():
    yield ["components", "nosuch"]
    yield ["export", "rlc_series", "-o", "rlc.txt"]
    yield ["export", "rlc_series", "-o", "rlc.fmu", "--kind", "both"]
    yield ["export", "nosuch", "-o", "x.py"]
    yield ["sweep", "rlc_series", "--t", "1", "--input", "u_V=1"]
    yield ["sweep", "rlc_series", "--t", "1", "--param", "R1=1:2", "--input", "u_V=1"]
    yield ["sweep", "rlc_series", "--t", "1", "--param", "nosuch=1:2:3", "--input", "u_V=1"]
    yield ["fit", "rlc_series", "/no/such/data.csv", "--param", "R1=0.1:10", "--input", "u_V=1"]
    yield ["fit", "rlc_series", "/no/such/data.csv", "--input", "u_V=1"]
    for v in ["nan", "inf", "-1", "1e308", "", "nosuch", "/no/such/dir/m.yaml"]:
        yield ["check", v]
        yield ["equations", v]
        yield ["draw", v, "-o", "x.png"]
        yield ["simulate", v, "--t", "1"]
        yield ["analyze", v]
    for v in NAMES:
        yield ["equations", "rlc_series", "--outputs", v]
        yield ["simulate", "rlc_series", "--t", "1", "--input", "u_V=1", "--outputs", v]
        yield ["simulate", "rlc_series", "--t", "1", "--input", f"u_V={v}"]
        yield ["simulate", "rlc_series", "--t", "1", "--input", f"{v}=1"]
        yield ["simulate", "rlc_series", "--t", "1", "--input", "u_V=1", "--x0", f"{v}=1"]
        yield ["simulate", "rlc_series", "--t", "1", "--input", "u_V=1", "--method", v]
        yield ["analyze", "rlc_series", "--input", v, "--output", "C1.e"]
        yield ["analyze", "rlc_series", "--input", "u_V", "--output", v]
    for v in ["text", "yaml", ""]:
        yield ["equations", "rlc_series", "--format", v + "x"]
        yield ["equations", "rlc_series", "--coordinates", v]
        yield ["reproduce", "--format", v + "x"]
    for v in NUMBERS:
        yield ["simulate", "rlc_series", "--t", v, "--input", "u_V=1"]
        yield ["simulate", "rlc_series", "--t", "1", "--input", "u_V=1", "--x0", f"C1.q={v}"] if v not in (
            "-1", "0", "1e308") else ["simulate", "rlc_series", "--t", "1", "--input", "u_V=1", "--x0", f"C1.q={v}x"]
        yield ["analyze", "rlc_series", "--input", "u_V", "--output", "C1.e", "--settling", v]
        yield ["reproduce", "--settling", v]
        if v not in ("1e308",):  # 1e308 takes a few seconds: tested on its own above
            yield ["reproduce", "--k-theta", v]
    for v in FILES:
        yield ["simulate", "rlc_series", "--t", "1", "--input", "u_V=1", "--plot", v]
        yield ["analyze", "rlc_series", "--input", "u_V", "--output", "C1.e", "--bode", v]
        yield ["analyze", "rlc_series", "--input", "u_V", "--output", "C1.e", "--step", v]
        yield ["draw", "rlc_series", "-o", v]
    yield ["simulate", "rlc_series", "--t", "1", "--input", "u_V=1", "--csv", ""]
    yield ["simulate", "rlc_series", "--t", "1", "--input", "u_V=1", "--csv", "/no/such/dir/out.csv"]
    yield ["simulate", "rlc_series", "--t", "1", "--input", "u_V=1", "--x0", ""]
    yield ["reproduce", "--plots", ""]
    yield ["models", "nosuch"]


BAD_ARGUMENTS = list(bad_arguments())


@pytest.mark.parametrize("argv", BAD_ARGUMENTS, ids=[" ".join(map(repr, a)) for a in BAD_ARGUMENTS])
def test_bad_argument_values_are_exit_2_and_one_line(argv, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _, err = run(argv, capsys)
    assert code == 2, (code, err)
    assert_one_line(err)
    assert err.startswith(f"bondgraph {argv[0]}: ") or err.startswith("bondgraph: error: "), err
    assert list(tmp_path.iterdir()) == []


def test_the_loop_covers_every_command():
    assert {argv[0] for argv in BAD_ARGUMENTS} == set(EXAMPLES)


def test_export_writes_each_target_and_names_what_it_wrote(tmp_path, capsys):
    for name in ("rlc.py", "rlc.c", "rlc.mo"):
        code, out, err = run(["export", "rlc_series", "-o", str(tmp_path / name)], capsys)
        assert code == 0 and err == "" and out.startswith("wrote ")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rlc.c", "rlc.h", "rlc.mo", "rlc.py"]
    modelica = (tmp_path / "rlc.mo").read_text()  # the series RLC: L dp/dt = u - R p/L - q/C, dq/dt = p/L
    assert "der(L1_p) = u_V - L1_p*R1/L1 - C1_q/C1;" in modelica and "der(C1_q) = L1_p/L1;" in modelica


def test_export_refuses_an_unknown_suffix_in_the_commands_terms(tmp_path, capsys):
    code, _, err = run(["export", "rlc_series", "-o", str(tmp_path / "rlc.txt")], capsys)
    assert code == 2 and "--to c, python, fmu or modelica" in err and "to='c'" not in err
    assert not list(tmp_path.iterdir())


def test_export_never_overwrites_the_model_file(tmp_path, capsys):
    model = tmp_path / "m.py"
    model.write_text(Path(bondgraph.library.model_path("rlc_series")).read_text())
    code, _, err = run(["export", str(model), "-o", str(model)], capsys)
    assert code == 2 and "would overwrite the input file" in err


@pytest.mark.slow
def test_sweep_runs_a_grid_and_writes_it(tmp_path, capsys):
    """R1 from 1 to 3 in 3 values of the series RLC driven by 1 V: the capacitor reaches 1 V in every run."""
    target = tmp_path / "sweep.csv"
    code, out, err = run(["sweep", "rlc_series", "--param", "R1=1:3:3", "--t", "40", "--input", "u_V=1",
                          "--outputs", "C1.e", "--executor", "serial", "--out", str(target)], capsys)
    assert code == 0, err
    assert "3 runs, 0 failed" in out
    rows = target.read_text().splitlines()
    assert rows[0] == "R1,time,C1.e,error" and len(rows) == 1 + 3 * 201
    finals = [float(r.split(",")[2]) for r in rows[1:] if r.split(",")[1] == "40.0"]
    assert np.allclose(finals, 1.0, atol=1e-3)


@pytest.mark.slow
def test_fit_recovers_a_resistance_from_a_csv(tmp_path, capsys):
    """Data made from R1 = 2 (the model's own value is changed first): the fit finds 2 within its interval."""
    eqs = derive_equations(load_model("rlc_series"), outputs=["C1.e"])
    t = np.linspace(0.0, 5.0, 101)
    result = bondgraph.simulate(eqs, t, u={"u_V": 1.0}, parameters={"R1": 3.0})
    data = tmp_path / "measured.csv"
    data.write_text("t,C1.e\n" + "\n".join(f"{float(a)!r},{float(b)!r}" for a, b in zip(t, result["C1.e"])) + "\n")
    code, out, err = run(["fit", "rlc_series", str(data), "--param", "R1=0.1:10", "--input", "u_V=1"], capsys)
    assert code == 0, err
    line = next(x for x in out.splitlines() if x.strip().startswith("R1 = "))
    assert abs(float(line.split("=")[1].split()[0]) - 3.0) < 1e-4
