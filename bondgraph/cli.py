"""The ``bondgraph`` command: check, equations, simulate, analyze, draw, reproduce.

This is the only module that prints. Errors from bondgraph become one line on
stderr and exit code 2 (``--debug`` shows the traceback); a ``check`` whose
results differ from the file's ``expected`` block exits with 1. It uses the
public names of ``bondgraph`` only; ``reproduce`` imports the tilt-mechanism
application, :mod:`bondgraph.tilt`, when it runs.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import traceback
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn

import numpy as np
import sympy

import bondgraph as bgt

__all__ = ["main"]

EXAMPLES = {
    "check": "bondgraph check models/rlc_series.yaml",
    "equations": "bondgraph equations rlc_series --coordinates coenergy --format latex",
    "simulate": "bondgraph simulate rlc_series --t 5 --input 'u_V=heaviside(t)' --csv out.csv",
    "analyze": "bondgraph analyze rlc_series --input u_V --output C1.e --step step.png",
    "draw": "bondgraph draw rlc_series -o rlc.png",
    "reproduce": "bondgraph reproduce --format json",
    "models": "bondgraph models",
}


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _model_argument(text: str) -> Path:
    path = Path(text)
    if path.exists() or text.endswith((".yaml", ".yml")) or "/" in text:
        return path
    if text in bgt.model_names():
        return bgt.model_path(text)
    return path


def _load(text: str) -> tuple[bgt.BondGraph, Path]:
    path = _model_argument(text)
    if not path.exists():
        raise bgt.ModelFileError(
            f"{text}: no such file, and no bundled model of that name "
            f"(bundled: {', '.join(bgt.model_names())})"
        )
    return bgt.load(path), path


def _pairs(items: Sequence[str] | None, what: str, parse: Callable[[str, str], Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for item in items or ():
        name, sep, value = item.partition("=")
        if not sep or not name.strip():
            raise bgt.ParameterError(f"{what} {item!r}: expected NAME=VALUE")
        out[name.strip()] = parse(value.strip(), f"{what} {name.strip()!r}")
    return out


def _number(text: str, where: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise bgt.ParameterError(f"{where}: expected a number, found {text!r}") from None
    if not math.isfinite(value):
        raise bgt.ParameterError(f"{where}: expected a finite number, found {text!r}")
    return value


def _signal(text: str, where: str) -> str:
    bgt.parse_expression(text, where=where, allowed=())
    return text


def _positive(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive number, found {text!r}") from None
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive number, found {text!r}")
    return value


def _complex_pairs(values: np.ndarray) -> list[list[float]]:
    return [[float(z.real), float(z.imag)] for z in values]


def _matrix_text(name: str, matrix: np.ndarray, rows: Sequence[str], cols: Sequence[str]) -> str:
    if matrix.size == 0:
        return f"{name} = []"
    width = max(12, *(len(c) + 1 for c in cols))
    head = " " * 10 + "".join(f"{c:>{width}}" for c in cols)
    body = [f"{r:>10}" + "".join(f"{v:>{width}.6g}" for v in line) for r, line in zip(rows, matrix)]
    return f"{name} =\n" + "\n".join([head, *body])


def _equations(args: argparse.Namespace) -> tuple[bgt.StateEquations, Path]:
    bg, path = _load(args.model)
    outputs = args.outputs if getattr(args, "outputs", None) else None
    return bgt.derive_equations(bg, outputs=outputs, coordinates=getattr(args, "coordinates", "energy")), path


# -- commands ---------------------------------------------------------------------
def cmd_check(args: argparse.Namespace, out: Callable[[str], None]) -> int:
    path = _model_argument(args.model)
    expected = bgt.io.load_expected(path) if path.exists() else None
    try:
        bg, path = _load(args.model)
        causality = bgt.assign_causality(bg)
    except bgt.CausalConflictError as error:
        out(f"{path}: causal conflict: {error}")
        if expected and expected.get("error") == "causal_conflict":
            out("matches the expected causal conflict")
            return 0
        raise
    out(f"{path}: {len(bg.elements)} elements, {len(bg.bonds)} bonds")
    out(causality.summary())
    eqs = bgt.derive_equations(bg)
    out(eqs.report())
    if not expected:
        return 0
    mismatches = bgt.io.compare_expected(eqs, expected)
    for line in mismatches:
        out(f"MISMATCH {line}")
    out("matches the expected block" if not mismatches else f"{len(mismatches)} mismatch(es)")
    return 1 if mismatches else 0


def cmd_equations(args: argparse.Namespace, out: Callable[[str], None]) -> int:
    eqs, path = _equations(args)
    if args.format == "latex":
        out(eqs.latex(standalone=args.standalone))
        return 0
    lin, note = _try_linearize(eqs)
    if args.format == "json":
        out(json.dumps(_equations_json(eqs, lin, note), indent=2))
        return 0
    out(f"{eqs.model.name} ({path})")
    out(eqs.causality.summary())
    out(eqs.report())
    out("")
    for name, rhs in zip(eqs.states, eqs.rhs):
        out(f"d({name})/dt = {sympy.sstr(rhs)}")
    for name, expression in zip(eqs.outputs, eqs.output_rhs):
        out(f"{name} = {sympy.sstr(expression)}")
    if lin is None:
        out(f"\n(no numeric matrices: {note})")
        return 0
    out("")
    out(_matrix_text("A", lin.A, lin.states, lin.states))
    out(_matrix_text("B", lin.B, lin.states, lin.inputs))
    if lin.outputs:
        out(_matrix_text("C", lin.C, lin.outputs, lin.states))
        out(_matrix_text("D", lin.D, lin.outputs, lin.inputs))
    if eqs.order:
        report = bgt.stability(lin)
        out("\neigenvalues:")
        for z in report.eigenvalues:
            out(f"  {z.real:.10g} {'+' if z.imag >= 0 else '-'} {abs(z.imag):.10g}j")
        out(f"equilibrium: {report.classification}")
    return 0


def _try_linearize(eqs: bgt.StateEquations) -> tuple[Any, str]:
    try:
        return eqs.linearize(), ""
    except bgt.ParameterError as error:
        return None, str(error)


def _equations_json(eqs: bgt.StateEquations, lin: Any, note: str) -> dict[str, Any]:
    data: dict[str, Any] = {
        "model": eqs.model.name,
        "coordinates": eqs.coordinates,
        "states": list(eqs.states),
        "inputs": list(eqs.inputs),
        "outputs": list(eqs.outputs),
        "equations": {n: sympy.sstr(r) for n, r in zip(eqs.states, eqs.rhs)},
        "output_equations": {n: sympy.sstr(r) for n, r in zip(eqs.outputs, eqs.output_rhs)},
        "causality": {
            "integral": list(eqs.causality.integral),
            "dependent": list(eqs.causality.dependent),
            "arbitrary": list(eqs.causality.arbitrary),
        },
        "parameters": {str(k): v for k, v in eqs.parameters.items()},
    }
    if lin is None:
        data["note"] = note
        return data
    data.update(
        A=lin.A.tolist(), B=lin.B.tolist(), C=lin.C.tolist(), D=lin.D.tolist(),
        matrix_inputs=list(lin.inputs),
        eigenvalues=_complex_pairs(lin.eigenvalues()),
    )
    return data


def cmd_simulate(args: argparse.Namespace, out: Callable[[str], None]) -> int:
    eqs, _ = _equations(args)
    x0 = _pairs(args.x0, "--x0", _number)
    inputs = _pairs(args.input, "--input", _signal)
    _progress("simulating ...")
    result = bgt.simulate(eqs, args.t, x0=x0 or None, u=inputs or None, method=args.method)
    _progress(f"done ({len(result.t)} points, {result.method})")
    table = result.to_table()
    if args.csv:
        _write_csv(Path(args.csv), table)
    if args.plot:
        bgt.render.plot_time_series(result, Path(args.plot))
    out(f"method: {result.method} ({result.method_reason})")
    final = {name: float(values[-1]) for name, values in table.items()}
    for name, value in final.items():
        out(f"{name:>14} = {value:.10g}")
    return 0


def _write_csv(path: Path, table: dict[str, np.ndarray]) -> None:
    names = list(table)
    rows = np.column_stack([table[n] for n in names])
    with path.open("w", encoding="utf-8") as handle:
        handle.write(",".join(names) + "\n")
        for row in rows:
            handle.write(",".join(f"{v:.12g}" for v in row) + "\n")


def cmd_analyze(args: argparse.Namespace, out: Callable[[str], None]) -> int:
    eqs, _ = _equations(args)
    lin = eqs.linearize()
    report = bgt.stability(lin)
    out(f"{eqs.model.name}: {eqs.order} states, equilibrium {report.classification}")
    for z, zeta, wn in zip(report.eigenvalues, report.damping_ratios, report.natural_frequencies):
        out(f"  eigenvalue {z.real:.8g} {'+' if z.imag >= 0 else '-'} {abs(z.imag):.8g}j"
            f"   damping {zeta:.4g}   natural frequency {wn:.6g} rad/s")
    if not lin.inputs or not lin.outputs:
        return 0
    tf = bgt.transfer_function(lin, input=args.input, output=args.output)
    out(f"transfer function {args.input or lin.inputs[0]} -> {args.output or lin.outputs[0]}:")
    text = str(tf).strip().split("\n\n", 1)
    out(text[-1].rstrip())
    try:
        metrics = bgt.step_metrics(lin, input=args.input, output=args.output, settling=args.settling)
    except bgt.BondGraphError as error:
        out(f"step metrics: {error}")
    else:
        out(f"step: settling time {metrics.settling_time:.6g} s ({100 * args.settling:g} % band), "
            f"peak time {metrics.peak_time:.6g} s, overshoot {metrics.overshoot:.6g} %, "
            f"rise time {metrics.rise_time:.6g} s, steady state {metrics.steady_state:.6g}")
    if args.bode or args.step:
        if args.bode:
            bgt.render.plot_bode(bgt.frequency_response(lin, input=args.input, output=args.output), Path(args.bode))
        if args.step:
            response = bgt.analysis.step_response(lin, input=args.input, output=args.output)
            bgt.render.plot_step(response.t, response.y, Path(args.step), title=f"{eqs.model.name}: step response")
    return 0


def cmd_draw(args: argparse.Namespace, out: Callable[[str], None]) -> int:
    bg, _ = _load(args.model)
    target = Path(args.output)
    if target.suffix == ".dot":
        target.write_text(bgt.render.to_dot(bg), encoding="utf-8")
    else:
        if target.suffix not in (".png", ".svg"):
            raise bgt.ParameterError(f"-o {args.output}: expected a .png, .svg or .dot file")
        bgt.render.release(bgt.render.draw(bg, path=target))
    out(f"wrote {target}")
    return 0


def cmd_reproduce(args: argparse.Namespace, out: Callable[[str], None]) -> int:
    import bondgraph.tilt  # the paper's reproduction: an application, loaded for this command only

    _progress("reproducing the tilt-mechanism paper ...")
    reproduction = bondgraph.tilt.reproduce(k_theta=args.k_theta, settling=args.settling)
    out(reproduction.to_json() if args.format == "json" else reproduction.report(notes=not args.no_notes))
    if args.plots:
        for written in bondgraph.tilt.paper_figures(Path(args.plots), reproduction):
            out(f"wrote {written}")
    return 0


def cmd_models(args: argparse.Namespace, out: Callable[[str], None]) -> int:
    for name in bgt.model_names():
        out(f"{name:28} {bgt.model_path(name)}")
    return 0


def _progress(text: str) -> None:
    if sys.stderr.isatty():
        print(text, file=sys.stderr, flush=True)


# -- argument parsing ---------------------------------------------------------------
def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="bondgraph",
        description="Bond graphs: causality, state equations, simulation and analysis of model files.",
        epilog="example: " + EXAMPLES["equations"],
    )
    parser.add_argument("--debug", action="store_true", help="show the traceback of an error")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True

    def command(name: str, help_text: str) -> argparse.ArgumentParser:
        return sub.add_parser(name, help=help_text, description=help_text, epilog="example: " + EXAMPLES[name])

    model_help = "a model file, or the name of a bundled model (see `bondgraph models`)"
    check = command("check", "validate a model file, show its causality, compare with its expected block")
    check.add_argument("model", help=model_help)

    equations = command("equations", "state and output equations, A, B, C, D and eigenvalues")
    equations.add_argument("model", help=model_help)
    equations.add_argument("--format", choices=("text", "latex", "json"), default="text")
    equations.add_argument("--coordinates", choices=("energy", "coenergy"), default="energy")
    equations.add_argument("--outputs", nargs="+", metavar="NAME", help="outputs such as I15.f, C1.e, f3")
    equations.add_argument("--standalone", action="store_true", help="with --format latex: a whole .tex document")

    simulate = command("simulate", "simulate a model and print the final values")
    simulate.add_argument("model", help=model_help)
    simulate.add_argument("--t", type=_positive, required=True, metavar="END", help="end time, s")
    simulate.add_argument("--x0", nargs="+", metavar="NAME=V", help="initial states (others 0)")
    simulate.add_argument("--input", nargs="+", metavar="NAME=EXPR", help="inputs as numbers or formulas of t")
    simulate.add_argument("--outputs", nargs="+", metavar="NAME")
    simulate.add_argument("--coordinates", choices=("energy", "coenergy"), default="energy")
    simulate.add_argument("--method", default=None, help="solve_ivp method (default: chosen by stiffness)")
    simulate.add_argument("--csv", metavar="FILE", help="write the time series as CSV")
    simulate.add_argument("--plot", metavar="FILE", help="plot the time series (.png or .svg)")

    analyze = command("analyze", "eigenvalues and stability, transfer function and step metrics")
    analyze.add_argument("model", help=model_help)
    analyze.add_argument("--input", metavar="U")
    analyze.add_argument("--output", metavar="Y")
    analyze.add_argument("--outputs", nargs="+", metavar="NAME", help="outputs to derive")
    analyze.add_argument("--coordinates", choices=("energy", "coenergy"), default="energy")
    analyze.add_argument("--settling", type=float, default=0.02, help="settling band (0.02 or 0.05)")
    analyze.add_argument("--bode", metavar="FILE", help="write a Bode plot")
    analyze.add_argument("--step", metavar="FILE", help="write a step-response plot")

    draw = command("draw", "draw the causal bond graph (.png, .svg) or write Graphviz DOT (.dot)")
    draw.add_argument("model", help=model_help)
    draw.add_argument("-o", "--output", required=True, metavar="FILE")

    reproduce = command("reproduce", "reproduce the numbers of the tilt-mechanism paper from its bond graphs")
    reproduce.add_argument("--format", choices=("text", "json"), default="text")
    reproduce.add_argument("--plots", metavar="DIR", help="write the paper's figures as PNG files")
    reproduce.add_argument("--k-theta", type=_positive, default=10.0, help="reference and sensor scaling K_theta")
    reproduce.add_argument("--settling", type=float, default=0.02, help="settling band (0.02 or 0.05)")
    reproduce.add_argument("--no-notes", action="store_true", help="leave the notes out of the table")

    command("models", "list the bundled models")
    return parser


COMMANDS = {
    "check": cmd_check,
    "equations": cmd_equations,
    "simulate": cmd_simulate,
    "analyze": cmd_analyze,
    "draw": cmd_draw,
    "reproduce": cmd_reproduce,
    "models": cmd_models,
}


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit code.

    Examples
    --------
    >>> main(["models"]) == 0  # doctest: +ELLIPSIS
    dc_motor ...
    True
    """
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as stop:
        return int(stop.code or 0)
    try:
        return COMMANDS[args.command](args, print)
    except bgt.BondGraphError as error:
        if args.debug:
            traceback.print_exc()
        first = str(error).splitlines()
        text = first[0] if len(first) == 1 else f"{first[0]} {'; '.join(line.strip() for line in first[1:])}"
        print(f"bondgraph {args.command}: {text}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # the reader went away (`bondgraph ... | head`): stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as error:
        if args.debug:
            traceback.print_exc()
        print(f"bondgraph {args.command}: {error.filename or ''}: {error.strerror}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
