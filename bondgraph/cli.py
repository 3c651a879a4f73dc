"""The ``bondgraph`` command: check, equations, simulate, analyze, draw, reproduce, models, components.

This is the only module that prints. Errors from bondgraph become one line on
stderr (several collected problems: one per line) and exit code 2
(``--debug``, before or after the command, shows the traceback); a ``check``
whose results differ from the file's ``expected`` block exits with 1, and only
then (a malformed ``expected`` block is an error, 2). A failure bondgraph did
not foresee is one line too, with exit code 3. Warnings raised while a command
runs are collected: bondgraph's own (a singular model) are shown as one line
each after a command that succeeds; the others (numpy's overflow and divide
warnings, the libraries') only with ``--debug``. Messages
name the command's options (``--input``, ``--output``) where the library names
its keyword arguments, and no number is printed as ``nan`` or ``inf``: a metric
that does not exist is said in words. It uses the public names of
``bondgraph`` only; ``reproduce`` imports the tilt-mechanism application,
:mod:`bondgraph.tilt`, when it runs.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import sys
import traceback
import warnings
from collections.abc import Callable, Iterable, Sequence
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
    "components": "bondgraph components",
    "export": "bondgraph export rlc_series --to fmu --kind cs -o rlc.fmu",
    "sweep": "bondgraph sweep rlc_series --param R1=1:5:9 --t 5 --input u_V=1 --outputs C1.e --out sweep.nc",
    "fit": "bondgraph fit rlc_series measured.csv --param R1=0.1:10 --input u_V=1",
}


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _model_argument(text: str) -> Path:
    path = Path(text)
    if path.exists() or text.endswith((".yaml", ".yml")) or "/" in text:
        return path
    if text in bgt.library.model_names():
        return bgt.library.model_path(text)
    return path


def _load(text: str) -> tuple[bgt.BondGraph, Path]:
    path = _model_argument(text)
    if not path.exists():
        raise bgt.ModelFileError(
            f"{text}: no such file, and no bundled model of that name "
            f"(bundled: {', '.join(bgt.library.model_names())})"
        )
    return bgt.load(path), path


def split_list(text: str) -> list[str]:
    """``text`` split on the commas that are outside parentheses and brackets, each part stripped.

    So one option value can hold several names or expressions.

    Examples
    --------
    >>> split_list("K1.q - K2.q, atan2(K1.q, K2.q),C1.e")
    ['K1.q - K2.q', 'atan2(K1.q, K2.q)', 'C1.e']
    >>> split_list("u_V=max(t, 1)")
    ['u_V=max(t, 1)']
    """
    parts: list[str] = []
    current: list[str] = []
    depth = 0
    for char in text:
        if char in "([{":
            depth += 1
        elif char in ")]}":
            depth = max(0, depth - 1)
        if char == "," and depth == 0:
            parts.append("".join(current).strip())
            current = []
        else:
            current.append(char)
    parts.append("".join(current).strip())
    return [part for part in parts if part]


def _listed(values: Sequence[str] | None, option: str = "", expected: str = "names or expressions") -> list[str]:
    """The values of a repeatable option, each split with :func:`split_list`.

    With ``option``, a value that lists nothing (``--outputs ""``) is refused.
    """
    parts: list[str] = []
    for value in values or ():
        found = split_list(value)
        if not found and option:
            raise bgt.ParameterError(f"{option} {value!r}: expected {expected}, found nothing")
        parts += found
    return parts


def _pairs(items: Sequence[str] | None, what: str, parse: Callable[[str, str], Any]) -> dict[str, Any]:
    """``NAME=VALUE`` items of option ``what``, each value parsed; a name given twice is refused."""
    out: dict[str, Any] = {}
    written: dict[str, str] = {}
    for item in _listed(items, what, "NAME=VALUE"):
        name, sep, value = item.partition("=")
        if not sep or not name.strip():
            raise bgt.ParameterError(f"{what} {item!r}: expected NAME=VALUE")
        _once(name.strip(), item, written, what)
        out[name.strip()] = parse(value.strip(), f"{what} {name.strip()!r}")
    return out


def _once(name: str, item: str, written: dict[str, str], option: str) -> None:
    """Record that ``item`` of ``option`` gives ``name``; refuse it if an earlier item gave it already.

    Examples
    --------
    >>> written = {}
    >>> _once("R1", "R1=1:2:3", written, "--param")
    >>> _once("R1", "R1=4:5:2", written, "--param")
    Traceback (most recent call last):
    ...
    bondgraph.errors.ParameterError: --param 'R1=4:5:2': R1 is given twice (also --param 'R1=1:2:3'); ...
    """
    if name in written:
        raise bgt.ParameterError(
            f"{option} {item!r}: {name} is given twice (also {option} {written[name]!r}); give each name once",
            [name],
        )
    written[name] = item


def _number(text: str, where: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise bgt.ParameterError(f"{where}: expected a number, found {text!r}") from None
    if not math.isfinite(value):
        raise bgt.ParameterError(f"{where}: expected a finite number, found {text!r}")
    return value


def _signal(text: str, where: str) -> str:
    bgt.expr.parse_expression(text, where=where, allowed=())
    return text


def _file_name(text: str, what: str = "file") -> str:
    """A file option's value: not empty."""
    if not text.strip():
        raise argparse.ArgumentTypeError(f"expected a {what} name, found {text!r}")
    return text


def _folder_name(text: str) -> str:
    """A folder option's value: not empty."""
    return _file_name(text, "folder")


#: The most values one option may ask the command line to make: ``--points``, a ``--param`` COUNT.
def _points(text: str) -> int:
    """A number of time points: a whole number of at least 2 (the start and the end).

    How many a study can hold is its memory budget's to say (``--max-memory``).
    """
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 2:
        raise argparse.ArgumentTypeError(f"expected a whole number of time points, at least 2, found {text!r}")
    return value


def _positive(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive number, found {text!r}") from None
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive number, found {text!r}")
    return value


def _end_time(text: str) -> float:
    """``--t``: a positive end time, long enough to be cut into report times (see ``check_end_time``)."""
    value = _positive(text)
    try:
        return bgt.simulation.budget.check_end_time(value, "t")
    except bgt.ParameterError as error:
        raise argparse.ArgumentTypeError(error.detail) from None


def _max_steps(text: str) -> float | None:
    """``--max-steps``: a whole number of solver steps (or inf)."""
    try:
        return bgt.simulation.budget.check_max_steps(float(text), "--max-steps")
    except (ValueError, bgt.ParameterError):
        raise argparse.ArgumentTypeError(f"expected a whole number of steps of at least 1, found {text!r}") from None


def _max_memory(text: str) -> float:
    """``--max-memory``: a positive number of bytes (or inf)."""
    try:
        return bgt.simulation.budget.check_max_memory(float(text), "--max-memory")
    except (ValueError, bgt.ParameterError):
        raise argparse.ArgumentTypeError(f"expected a positive number of bytes, found {text!r}") from None


#: The command line's flag for each argument of the library it passes a value to, by command.
_FLAGS: dict[str, dict[str, str]] = {
    "simulate": {"t": "--t", "x0": "--x0", "u": "--input", "method": "--method", "outputs": "--outputs",
                 "max_steps": "--max-steps", "max_memory": "--max-memory"},
    "sweep": {"t": "--t", "u": "--input", "outputs": "--outputs", "max_steps": "--max-steps",
              "max_memory": "--max-memory"},
    "fit": {"u": "--input", "outputs": "--outputs"},
    "analyze": {"input": "--input", "output": "--output", "outputs": "--outputs", "settling": "--settling"},
    "export": {"to": "--to", "kind": "--kind", "step": "--step", "outputs": "--outputs"},
    "equations": {"outputs": "--outputs"},
}

#: What the command line advises where the library advises a Python caller, by argument.
_ADVICE: dict[str, str] = {
    "u": "give each with --input NAME=EXPR (a number or a formula of t)",
    "input": "name one with --input NAME",
    "output": "name one with --output NAME",
    "method": "or leave --method out, for one chosen for the model",
    "to": "or give --to c, python, fmu or modelica",
    "step": "give --step only with --kind cs",
    "max_steps": "raise it with --max-steps N (default {MAX_STEPS}, {MAX_IMPLICIT_STEPS} for Radau, BDF and midpoint)",
    "max_memory": "raise it with --max-memory BYTES (default {MAX_MEMORY})",
}


def _in_cli_terms(error: BaseException, command: str | None) -> str:
    """The message of ``error`` in the command line's terms, written from its fields.

    An error about an argument the command sets by a flag names the flag
    instead (``--step: expected ...``), and the command line's advice
    replaces the library's to a Python caller; a budget's error says which
    flag raises the budget. Anything else is its message as it is.

    Examples
    --------
    >>> error = bgt.ParameterError.about("u", "model 'm': no value for input(s) u_V", advice="give u={...}")
    >>> _in_cli_terms(error, "simulate")
    "--input: model 'm': no value for input(s) u_V; give each with --input NAME=EXPR (a number or a formula of t)"
    >>> error = bgt.errors.BudgetError("m: 20000 steps; raise max_steps=", "max_steps", 20000, 20000, "m: 20000 steps")
    >>> _in_cli_terms(error, "simulate")
    'm: 20000 steps; raise it with --max-steps N (default 50000, 20000 for Radau, BDF and midpoint)'
    >>> _in_cli_terms(error, "analyze")
    'm: 20000 steps; raise max_steps='
    """
    if not isinstance(error, bgt.BondGraphError):
        return str(error)
    flag = _FLAGS.get(command or "", {}).get(error.argument)
    if flag is None:
        return error.message
    budget = bgt.simulation.budget
    advice = _ADVICE.get(error.argument, "").format(
        MAX_STEPS=budget.MAX_STEPS, MAX_IMPLICIT_STEPS=budget.MAX_IMPLICIT_STEPS, MAX_MEMORY=budget.MAX_MEMORY
    )
    if isinstance(error, bgt.errors.BudgetError):
        return f"{error.detail}; {advice}"
    text = f"{flag}: {error.detail}"
    return f"{text}; {advice}" if error.advice and advice else text


def _band(text: str) -> float:
    """A settling band: a fraction between 0 and 1 (0.02 for 2 %)."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not 0.0 < value < 1.0:  # also NaN
        raise argparse.ArgumentTypeError(f"expected a fraction between 0 and 1 (0.02: a 2 % band), found {text!r}")
    return value


def _complex_pairs(values: np.ndarray) -> list[list[float | None]]:
    return [[_finite_or_none(z.real), _finite_or_none(z.imag)] for z in values]


def _finite_or_none(value: Any) -> float | None:
    """``value`` as a float, or None for None, NaN and infinities."""
    if value is None:
        return None
    number = float(value)
    return number if math.isfinite(number) else None


def _json_ready(data: Any) -> Any:
    """``data`` with every NaN or infinity replaced by None (``null``), so that the JSON is valid."""
    if isinstance(data, float):
        return data if math.isfinite(data) else None
    if isinstance(data, dict):
        return {key: _json_ready(value) for key, value in data.items()}
    if isinstance(data, (list, tuple)):
        return [_json_ready(value) for value in data]
    return data


def _number_text(value: Any, spec: str, missing: str) -> str:
    """``value`` formatted with ``spec``, or the words ``missing`` for None, NaN or infinity.

    Examples
    --------
    >>> _number_text(0.25, ".3g", "none"), _number_text(float("nan"), ".3g", "none"), _number_text(None, "g", "-")
    ('0.25', 'none', '-')
    """
    number = _finite_or_none(value)
    return missing if number is None else format(number + 0.0, spec)  # + 0.0: no "-0"


def _eigenvalue_text(z: complex, digits: int) -> str:
    return f"{z.real:.{digits}g} {'+' if z.imag >= 0 else '-'} {abs(z.imag):.{digits}g}j"


def _matrix_text(name: str, matrix: np.ndarray, rows: Sequence[str], cols: Sequence[str]) -> str:
    if matrix.size == 0:
        return f"{name} = []"
    width = max(12, *(len(c) + 1 for c in cols))
    head = " " * 10 + "".join(f"{c:>{width}}" for c in cols)
    body = [
        f"{r:>10}" + "".join(f"{_number_text(v, '.6g', 'undefined'):>{width}}" for v in line)
        for r, line in zip(rows, matrix)
    ]
    return f"{name} =\n" + "\n".join([head, *body])


def _equations(args: argparse.Namespace) -> tuple[bgt.StateEquations, Path]:
    """The model's equations, with the outputs of ``--outputs`` (names or expressions, passed on as text).

    For ``analyze``, an ``--output`` that is not among them is derived too.
    """
    bg, path = _load(args.model)
    outputs: list[str] | None = _listed(getattr(args, "outputs", None), "--outputs") or None
    wanted = getattr(args, "output", None)
    if wanted:
        known = outputs if outputs is not None else list(bg.outputs)
        if wanted not in known:
            outputs = [*known, wanted]
    try:
        return bgt.derive_equations(bg, outputs=outputs, coordinates=getattr(args, "coordinates", "energy")), path
    except bgt.ModelError as error:
        if wanted and error.names == (wanted,):  # the output --output names is not one of the model
            raise bgt.ModelError(f"--output {wanted!r}: {error.detail}") from None
        raise


# -- commands ---------------------------------------------------------------------
def cmd_check(args: argparse.Namespace, out: Callable[[str], None]) -> int:
    path = _model_argument(args.model)
    expected = bgt.io.load_expected(path) if path.exists() else None
    try:
        bg, path = _load(args.model)
        causality = bgt.assign_causality(bg)
    except bgt.errors.CausalConflictError as error:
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
    try:
        mismatches = bgt.io.compare_expected(eqs, expected)
    except bgt.BondGraphError as error:  # e.g. an operating point `at` naming no state
        raise bgt.ModelFileError(f"{path}: expected block: {error}", path=str(path)) from None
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
        out(json.dumps(_json_ready(_equations_json(eqs, lin, note)), indent=2, allow_nan=False))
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
            out(f"  {_eigenvalue_text(z, 10)}")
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
    plot = _picture(args.plot, "--plot")
    _progress(args, "simulating ...")
    try:
        result = bgt.simulate(
            eqs, args.t, x0=x0 or None, u=inputs or None, method=args.method, progress=False if args.quiet else None,
            max_steps=args.max_steps, max_memory=args.max_memory,
        )
    except bgt.errors.BudgetError:
        raise
    except bgt.BondGraphError as error:
        raise _naming_large_values(error, args.t, inputs, x0) from None
    _progress(args, f"done ({len(result.t)} points, {result.method})")
    table = result.to_table()
    if args.csv:
        _write_csv(Path(args.csv), table, eqs.model.files)
    if plot is not None:
        # The variables asked for with --outputs, else the states.
        names = list(result.outputs) if _listed(args.outputs) else list(result.states)
        bgt.render.plot_time_series(
            result, plot, names, title=_simulation_title(eqs.model.name, inputs, x0),
            units=bgt.render.units_of(eqs.model, names),
        )
    out(f"method: {result.method} ({result.method_reason})")
    final = {name: float(values[-1]) for name, values in table.items()}
    for name, value in final.items():
        out(f"{name:>14} = {_number_text(value, '.10g', 'not finite (the solution diverged)')}")
    return 0


#: An input or initial value at least this large is named when the solution stops being finite.
LARGE = 1e100


def _naming_large_values(
    error: bgt.BondGraphError, end: float, inputs: dict[str, str], x0: dict[str, float]
) -> bgt.BondGraphError:
    """``error``, naming the largest ``--input`` or ``--x0`` when the solution overflowed and one is huge.

    The solution overflowed when the error is a :class:`~bondgraph.errors.DomainError`: the equations
    were evaluated where they divide by zero or overflow, or the solution stopped being finite.

    Examples
    --------
    >>> error = bgt.errors.DomainError("model 'm': d(x)/dt is not finite at t = 0.1")
    >>> text = str(_naming_large_values(error, 1.0, {"u_V": "1e300*sin(t)", "w": "2"}, {}))
    >>> text.split("; ")[1]
    '--input u_V=1e300*sin(t) reaches 8.41e+299 on [0, 1]: the solution overflows (a float holds at most 1.8e+308)'
    """
    if not isinstance(error, bgt.errors.DomainError):
        return error
    sizes = {f"--input {name}={text}": _largest(text, end) for name, text in inputs.items()}
    sizes.update({f"--x0 {name}={value:g}": abs(value) for name, value in x0.items()})
    if not sizes or max(sizes.values()) < LARGE:
        return error
    option = max(sizes, key=lambda key: sizes[key])
    span = f" on [0, {end:g}]" if option.startswith("--input") else ""
    return bgt.BondGraphError(
        f"{error}; {option} reaches {sizes[option]:.3g}{span}: the solution overflows "
        "(a float holds at most 1.8e+308)"
    )


def _largest(text: str, end: float) -> float:
    """The largest magnitude of the signal ``text`` at 11 times over [0, end] (0 if it cannot be told)."""
    try:
        expression = bgt.expr.parse_expression(text, allowed=())
        time = [symbol for symbol in expression.free_symbols if str(symbol) == "t"]
        values = [abs(complex(expression.subs({s: float(t) for s in time}).evalf()))
                  for t in np.linspace(0.0, end, 11)]
    except (bgt.BondGraphError, TypeError, ValueError, ArithmeticError):
        return 0.0
    return max((v for v in values if math.isfinite(v)), default=0.0)


def _picture(text: str | None, option: str) -> Path | None:
    """The path of a picture option, checked before any work: its suffix must be one of ``FORMATS``."""
    if text is None:
        return None
    path = Path(text)
    if path.suffix.lower() not in bgt.render.FORMATS:
        raise bgt.ParameterError(f"{option} {text}: expected a {_suffixes(bgt.render.FORMATS)} file")
    return path


def _suffixes(suffixes: Iterable[str]) -> str:
    """``".png, .svg or .pdf"``: the suffixes in words."""
    listed = list(suffixes)
    return listed[0] if len(listed) == 1 else f"{', '.join(listed[:-1])} or {listed[-1]}"


def _simulation_title(model: str, inputs: dict[str, str], x0: dict[str, float]) -> str:
    """``"rlc_series: response to u_V = heaviside(t)"``; a free response names its initial state.

    Examples
    --------
    >>> _simulation_title("rlc_series", {"u_V": "heaviside(t)"}, {})
    'rlc_series: response to u_V = heaviside(t)'
    >>> _simulation_title("rlc_series", {}, {"C1.q": 0.1})
    'rlc_series: free response from C1.q = 0.1'
    """
    if inputs:
        return f"{model}: response to {', '.join(f'{name} = {value}' for name, value in inputs.items())}"
    if x0:
        return f"{model}: free response from {', '.join(f'{name} = {value:g}' for name, value in x0.items())}"
    return f"{model}: free response"


def _write_csv(path: Path, table: dict[str, np.ndarray], inputs: Sequence[Path]) -> None:
    names = list(table)
    rows = np.column_stack([table[n] for n in names])

    def write(temporary: Path) -> None:
        with temporary.open("w", encoding="utf-8") as handle:
            handle.write(",".join(names) + "\n")
            for row in rows:
                handle.write(",".join(_number_text(v, ".12g", "") for v in row) + "\n")

    bgt.io.files.write_atomically(path, write, inputs=inputs)


def _hidden_modes(lin: bgt.linear.LinearSystem, source: str, target: str) -> list[complex]:
    """The eigenvalues the channel cannot excite or see (none when the test does not apply)."""
    if source not in lin.inputs or target not in lin.outputs or len(lin.states) > 500:
        return []
    found = lin.hidden_modes(source, target)
    return sorted({*found["uncontrollable"].tolist(), *found["unobservable"].tolist()}, key=lambda z: (z.real, z.imag))


def cmd_analyze(args: argparse.Namespace, out: Callable[[str], None]) -> int:
    bode, step = _picture(args.bode, "--bode"), _picture(args.step, "--step")
    eqs, _ = _equations(args)
    lin = eqs.linearize()
    report = bgt.stability(lin)
    out(f"{eqs.model.name}: {eqs.order} states, equilibrium {report.classification}")
    for z, zeta, wn in zip(report.eigenvalues, report.damping_ratios, report.natural_frequencies):
        damping = _number_text(zeta, ".4g", "undefined (eigenvalue 0)")
        out(f"  eigenvalue {_eigenvalue_text(z, 8)}   damping {damping}   "
            f"natural frequency {_number_text(wn, '.6g', 'undefined')} rad/s")
    if not lin.inputs or not lin.outputs:
        out(f"(no transfer function or step response: the model has no {'inputs' if not lin.inputs else 'outputs'})")
        return 0
    source, target = args.input or lin.inputs[0], args.output or lin.outputs[0]
    channel = f"{source} -> {target}"
    hidden = _hidden_modes(lin, source, target)
    tf = bgt.transfer_function(lin, input=args.input, output=args.output, minimal=bool(hidden))
    if hidden:
        out(f"modes {channel} cannot excite or see (left out of its transfer function and step metrics): "
            + ", ".join(_eigenvalue_text(z, 6) for z in hidden))
    out(f"transfer function {channel}:")
    text = str(tf).strip().split("\n\n", 1)
    out(text[-1].rstrip())
    metrics = None
    try:
        metrics = bgt.step_metrics(lin, input=args.input, output=args.output, settling=args.settling)
    except bgt.BondGraphError as error:
        out(f"step metrics: {_in_cli_terms(error, 'analyze')}")
    else:
        out(f"step response {channel}:")
        out("\n".join(f"  {name:<14}{text}" for name, text in step_lines(metrics, args.settling)))
    if bode is not None:
        frequencies = bgt.frequency_response(lin, input=args.input, output=args.output)
        bgt.render.plot_bode(frequencies, bode, input=source, output=target)
    if step is not None:
        # Over the window the metrics were read from, so that the settling time is in the picture.
        window = _finite_or_none(getattr(metrics, "window", None)) or _step_window(report.eigenvalues)
        response = bgt.step_response(lin, source, timepts=np.linspace(0.0, window, 2001))
        bgt.render.plot_step(response.t, response[target], step, title=f"step response: {channel}", ylabel=target,
                             metrics=metrics)
    return 0


def _step_window(eigenvalues: Any) -> float:
    """The span of a step picture when the step metrics give none: ten time constants of the slowest mode, or 1 s."""
    rates = [abs(z) for z in eigenvalues if abs(z) > 0.0]
    return 10.0 / min(rates) if rates else 1.0


def _metric(metrics: Any, name: str) -> float | None:
    return _finite_or_none(getattr(metrics, name, None))


def _reason(metrics: Any, name: str, default: str) -> str:
    """Why metric ``name`` does not exist: the reason the metrics carry, if any, else ``default``."""
    reasons = getattr(metrics, "reasons", None)
    if isinstance(reasons, dict) and reasons.get(name):
        return str(reasons[name])
    return default


def step_lines(metrics: Any, settling: float) -> list[tuple[str, str]]:
    """The step metrics as (name, text) pairs, in words where a metric does not exist.

    Accepts a metric given as a float (NaN or infinity where it does not
    exist) or as None; never writes ``nan`` or ``inf``.

    Examples
    --------
    >>> from types import SimpleNamespace as Metrics
    >>> m = Metrics(settling_time=None, peak_time=float("inf"), overshoot=float("nan"), rise_time=0.5,
    ...             steady_state=1.0)
    >>> for name, text in step_lines(m, 0.02):
    ...     print(f"{name}: {text}")
    settling time: not settled within the window (2 % band)
    peak time: none (no overshoot)
    overshoot: no overshoot (monotone response)
    rise time: 0.5 s
    steady state: 1
    """
    band = f"{100 * settling:g} % band"
    steady = _metric(metrics, "steady_state")
    if steady is None:
        why = "undefined (no finite final value)"
        return [("settling time", why), ("peak time", why), ("overshoot", why), ("rise time", why),
                ("steady state", _reason(metrics, "steady_state", why))]
    if steady == 0.0:
        # The band, the overshoot and the rise limits are fractions of the final value: none exist.
        why = "undefined (relative to a steady state of 0)"
        peak = _metric(metrics, "peak_time")
        peak_text = "none" if peak is None else f"{peak:.6g} s"
        value = _metric(metrics, "peak")
        if peak is not None and value is not None:
            peak_text += f" (peak value {value:.6g})"
        return [("settling time", why), ("peak time", peak_text), ("overshoot", why),
                ("rise time", why), ("steady state", "0")]
    settling_time = _metric(metrics, "settling_time")
    overshoot = _metric(metrics, "overshoot")
    peak = _metric(metrics, "peak_time")
    rise = _metric(metrics, "rise_time")
    if settling_time is None:
        settled = f"{_reason(metrics, 'settling_time', 'not settled within the window')} ({band})"
    else:
        settled = f"{settling_time:.6g} s ({band})"
    if overshoot is None or overshoot <= 0.0:
        shot = (_reason(metrics, "overshoot", "no overshoot (monotone response)") if overshoot is None
                else "none (0 %: never above the steady state)")
        peak_text = _reason(metrics, "peak_time", "none (no overshoot)")
    else:
        shot = f"{overshoot:.6g} %"
        peak_text = _reason(metrics, "peak_time", "none") if peak is None else f"{peak:.6g} s"
    rise_text = _reason(metrics, "rise_time", "undefined") if rise is None else f"{rise:.6g} s"
    return [("settling time", settled), ("peak time", peak_text), ("overshoot", shot),
            ("rise time", rise_text), ("steady state", f"{steady:.6g}")]


def cmd_export(args: argparse.Namespace, out: Callable[[str], None]) -> int:
    eqs, _ = _equations(args)
    written = bgt.export_code(eqs, args.file, to=args.to, kind=args.kind, step=args.step)
    out("wrote " + ", ".join(str(path) for path in written))
    return 0


def _grid(
    items: Sequence[str] | None, max_memory: float = math.inf
) -> tuple[dict[str, np.ndarray], dict[str, str]]:
    """``--param NAME=START:STOP:COUNT`` (evenly spaced) or ``NAME=V1;V2;...``, each repeated for a parameter.

    Also each name's item as written, for messages. A name given twice is refused, and a COUNT too large
    for ``max_memory`` before its values are made.
    """
    grid: dict[str, np.ndarray] = {}
    written: dict[str, str] = {}
    for item in items or ():
        name, sep, text = item.partition("=")
        where = f"--param {item!r}"
        if not sep or not name.strip() or not text.strip():
            raise bgt.ParameterError(f"{where}: expected NAME=START:STOP:COUNT or NAME=V1;V2;...")
        _once(name.strip(), item, written, "--param")
        if ":" in text:
            parts = text.split(":")
            if len(parts) != 3:
                raise bgt.ParameterError(f"{where}: expected START:STOP:COUNT, found {text!r}")
            start, stop = (_number(p, where) for p in parts[:2])
            count = _number(parts[2], where)
            if count != int(count) or count < 1:
                raise bgt.ParameterError(f"{where}: expected a whole COUNT of 1 or more, found {parts[2]!r}")
            _refuse_large(count, where, max_memory)
            grid[name.strip()] = np.linspace(start, stop, int(count))
        else:
            grid[name.strip()] = np.array([_number(v, where) for v in text.split(";")])
    if not grid:
        raise bgt.ParameterError("expected at least one --param NAME=START:STOP:COUNT to sweep")
    return grid, written


def _bounds(items: Sequence[str] | None) -> tuple[dict[str, tuple[float, float]], dict[str, str]]:
    """``--param NAME=LOWER:UPPER`` of ``fit``, with LOWER below UPPER; also each name's item as written."""
    bounds: dict[str, tuple[float, float]] = {}
    written: dict[str, str] = {}
    for item in items or ():
        name, sep, text = item.partition("=")
        low, colon, high = text.partition(":")
        where = f"--param {item!r}"
        if not sep or not colon or not name.strip():
            raise bgt.ParameterError(f"{where}: expected NAME=LOWER:UPPER")
        _once(name.strip(), item, written, "--param")
        lower, upper = _number(low, where), _number(high, where)
        if not lower < upper:
            raise bgt.ParameterError(f"{where}: expected LOWER below UPPER, found {lower:g} and {upper:g}")
        bounds[name.strip()] = (lower, upper)
    if not bounds:
        raise bgt.ParameterError("expected at least one --param NAME=LOWER:UPPER to fit")
    return bounds, written


def _known_parameters(eqs: bgt.StateEquations, written: dict[str, str]) -> None:
    """Each ``--param`` names a parameter of the model (the library's rule, with the option in the message)."""
    for name, item in written.items():
        bgt.studies.sensitivities.parameter_symbols(eqs, [name], f"--param {item!r}")


def _refuse_large(count: float, where: str, max_memory: float) -> None:
    """Refuse ``count`` numbers of an option that would not fit ``max_memory`` (the study holds more)."""
    budget = bgt.simulation.budget
    budget.refuse_memory(budget.FLOAT * count, max_memory, f"{where}: an array of {count:.0f} values", "")


def _executor(text: str | None) -> object:
    """``--executor``: serial, processes, or a Dask scheduler's address (checked before any connection)."""
    if text is None or text in ("serial", "processes"):
        return text
    if "://" in text:
        bgt.studies.executors.scheduler_address(text, "--executor")
        return text
    raise bgt.ParameterError(f"--executor {text!r}: expected serial, processes or dask://HOST:PORT")


def _metrics(values: Sequence[str] | None) -> list[str] | None:
    """``--metric`` names, each a step metric a study records."""
    names = _listed(values, "--metric", "metric names")
    known = bgt.studies.plan.METRICS
    for name in names:
        if name not in known:
            raise bgt.ParameterError(f"--metric {name!r}: expected one of {', '.join(known)}", [name])
    return names or None


def cmd_sweep(args: argparse.Namespace, out: Callable[[str], None]) -> int:
    """Sweep; stopped early, the runs done so far are written all the same.

    The exit code is then 130 after an interrupt (Ctrl-C), 2 after a worker
    was lost (each with one line on stderr saying how many runs were done).
    """
    grid, written = _grid(args.param, args.max_memory)
    inputs = _pairs(args.input, "--input", _signal)
    metrics = _metrics(args.metric)
    executor = _executor(args.executor)
    if args.out is not None and Path(args.out).suffix.lower() not in (".nc", ".csv"):
        raise bgt.ParameterError(f"--out {args.out}: expected a .nc (netCDF) or .csv file")
    eqs, _ = _equations(args)
    _known_parameters(eqs, written)
    _refuse_large(args.points, f"--points {args.points}", args.max_memory)
    times = np.linspace(0.0, args.t, args.points)
    _progress(args, f"sweeping {int(np.prod([len(v) for v in grid.values()]))} runs ...")
    study = bgt.sweep(eqs, grid, times, u=inputs or None, outputs=list(eqs.outputs) or None, metrics=metrics,
                      executor=executor, progress=False if args.quiet else None,
                      max_steps=args.max_steps, max_memory=args.max_memory)
    if args.out is not None:
        target = Path(args.out)
        if target.suffix.lower() == ".nc":
            stored = study.copy()  # netCDF attributes are numbers or text: lists and mappings go as JSON
            stored.attrs = {k: int(v) if isinstance(v, bool) else v if isinstance(v, (str, int, float))
                            else json.dumps(v, default=str) for k, v in study.attrs.items()}
            bgt.io.files.write_atomically(target, lambda path: stored.to_netcdf(path, engine="scipy"),
                                          inputs=eqs.model.files)
        else:
            runs = set(study["error"].dims) | {"time"}  # one row per run and time; states and modes left out
            kept = [v for v in study.data_vars if set(study[v].dims) <= runs]
            frame = study[kept].to_dataframe().reset_index()
            bgt.io.files.write_atomically(target, lambda path: frame.to_csv(path, index=False),
                                          inputs=eqs.model.files)
        out(f"wrote {target}")
    failed = int(study.attrs.get("failed", 0))
    interrupted = bool(study.attrs.get("interrupted", False))
    stopped = "" if study.attrs.get("complete", True) else (
        " (interrupted: the runs done so far)" if interrupted else " (a worker was lost: the runs done so far)")
    out(f"{eqs.model.name}: {study.attrs.get('runs_done', '?')} of {study.attrs.get('runs', '?')} runs, "
        f"{failed} failed{stopped}")
    for name in eqs.outputs:
        if name in study and "time" in study[name].dims:
            final = study[name].isel(time=-1)
            out(f"  {name} at t = {args.t:g}: from {float(final.min()):.6g} to {float(final.max()):.6g}")
    for name in metrics or ():
        if name in study:
            out(f"  {name}: from {float(study[name].min()):.6g} to {float(study[name].max()):.6g}")
    if not study.attrs.get("complete", True):
        held = f"; {args.out} holds them" if args.out else ""
        done = f"{study.attrs.get('runs_done', 0)} of {study.attrs.get('runs', '?')} runs"
        if interrupted:
            print(f"bondgraph sweep: interrupted after {done}{held}", file=sys.stderr)
            return INTERRUPTED
        print(f"bondgraph sweep: a worker of the study was lost after {done}{held}", file=sys.stderr)
        return 2
    return 0


def cmd_fit(args: argparse.Namespace, out: Callable[[str], None]) -> int:
    bounds, written = _bounds(args.param)
    inputs = _pairs(args.input, "--input", _signal)
    data = bgt.studies.read_data(args.data)
    time = bgt.studies.fitting.time_column(data.columns, args.data)
    columns = [str(c) for c in data.columns if c != time]
    wanted = _listed(args.outputs, "--outputs")
    for i, name in enumerate(wanted):
        if name in wanted[:i]:
            raise bgt.ParameterError(f"--outputs {name!r}: the output is given twice; give each once", [name])
        if name not in columns:
            raise bgt.ParameterError(
                f"--outputs {name!r}: the data file {args.data} has no column {name!r}; its columns are "
                f"{', '.join(repr(str(c)) for c in data.columns)}", [name],
            )
    wanted = wanted or columns
    if not wanted:
        raise bgt.ModelFileError(f"{args.data}: expected a column of measured outputs besides the time {time!r}, "
                                 "found none", path=args.data)
    eqs, _ = _equations(args)
    _known_parameters(eqs, written)
    missing = [name for name in wanted if name not in eqs.outputs]
    if missing:
        try:
            eqs = bgt.derive_equations(eqs.model, outputs=[*eqs.outputs, *missing])
        except bgt.BondGraphError as error:
            raise bgt.ParameterError(
                f"{args.data}: the column(s) {', '.join(repr(c) for c in missing)} are no output of model "
                f"{eqs.model.name!r} and cannot be derived as outputs ({error}); name the columns to fit with "
                "--outputs", missing,
            ) from None
    result = bgt.fit(eqs, data, bounds, outputs=wanted, u=inputs or None)
    out(result.summary())
    return 0


def cmd_draw(args: argparse.Namespace, out: Callable[[str], None]) -> int:
    bg, _ = _load(args.model)
    target = Path(args.output)
    if target.suffix == ".dot":
        text = bgt.render.to_dot(bg, flat=args.flat)
        bgt.io.files.write_atomically(target, lambda path: path.write_text(text, encoding="utf-8"), inputs=bg.files)
    else:
        if target.suffix.lower() not in bgt.render.FORMATS:
            raise bgt.ParameterError(f"-o {args.output}: expected a {_suffixes([*bgt.render.FORMATS, '.dot'])} file")
        bgt.render.release(bgt.render.draw(bg, path=target, flat=args.flat))
    out(f"wrote {target}")
    return 0


def cmd_reproduce(args: argparse.Namespace, out: Callable[[str], None]) -> int:
    import bondgraph.tilt  # the paper's reproduction: an application, loaded for this command only

    _progress(args, "reproducing the tilt-mechanism paper ...")
    reproduction = bondgraph.tilt.reproduce(k_theta=args.k_theta, settling=args.settling)
    if args.format == "json":
        out(reproduction.to_json())
    else:
        out(reproduction.report(notes=not args.no_notes, width=REPORT_WIDTH))
    if args.plots:
        for written in bondgraph.tilt.paper_figures(Path(args.plots), reproduction):
            out(f"wrote {written}")
    return 0


def cmd_models(args: argparse.Namespace, out: Callable[[str], None]) -> int:
    for name in bgt.library.model_names():
        out(f"{name:28} {bgt.library.model_path(name)}")
    return 0


def _first_sentence(text: str, width: int = 72) -> str:
    """The first sentence of ``text`` on one line, cut to ``width`` characters.

    Examples
    --------
    >>> _first_sentence("Belt drive of the camera.  The 0-junction Jb ...")
    'Belt drive of the camera.'
    >>> _first_sentence("Open tank with vertical walls: the pressure at its bottom ...")
    'Open tank with vertical walls'
    """
    words = " ".join(text.split())
    sentence = re.split(r"(?<=[.:;])\s", words, maxsplit=1)[0].rstrip(":;") if words else "(no description)"
    return sentence if len(sentence) <= width else sentence[: width - 3].rstrip() + "..."


def _parameter_text(value: float | str | None) -> str:
    if value is None:
        return "symbolic"
    return format(value, ".6g") if isinstance(value, (int, float)) else str(value)


def _port_text(port: Any) -> str:
    """``"shaft (rotational, power out)"``: a port of a library component as listed."""
    power = {"in": "power in", "out": "power out"}.get(port.power or "", "power either way")
    return f"{port.name} ({port.domain or 'any domain'}, {power})"


def cmd_components(args: argparse.Namespace, out: Callable[[str], None]) -> int:
    names = [args.name] if args.name else bgt.library.names()
    for i, name in enumerate(names):
        part = bgt.library.info(name)
        ports = ", ".join(_port_text(p) for p in part.ports) or "none"
        parameters = ", ".join(f"{k} = {_parameter_text(v)}" for k, v in part.parameters.items()) or "none"
        if args.name:
            out(f"{name} ({bgt.library.path(name)})")
            for line in _wrapped(" ".join(part.description.split()) or "(no description)", "  "):
                out(line)
        else:
            if i:
                out("")
            out(f"{name:24} {_first_sentence(part.description)}")
        out(f"  ports: {ports}")
        out(f"  parameters: {parameters}")
    if not args.name:
        out("")
        out("use one in a model file under components: ({name: motor, model: dc_motor}); "
            "`bondgraph components NAME` shows all of one")
    return 0


def _wrapped(text: str, indent: str) -> list[str]:
    import textwrap

    return textwrap.wrap(text, width=REPORT_WIDTH, initial_indent=indent, subsequent_indent=indent)


def _progress(args: argparse.Namespace, text: str) -> None:
    """A progress line on stderr, when it is a terminal and ``--quiet`` was not given."""
    if not getattr(args, "quiet", False) and sys.stderr.isatty():
        print(text, file=sys.stderr, flush=True)


#: The exit code of an interrupted command (128 + SIGINT, as a shell reports it).
INTERRUPTED = 130

#: The width ``bondgraph reproduce`` fits its table into (a 100-column terminal).
REPORT_WIDTH = 100


def _error_lines(error: BaseException, command: str | None = None) -> list[str]:
    """The message of ``error`` in the command line's terms, one problem per line."""
    lines = [line for line in _in_cli_terms(error, command).splitlines() if line.strip()]
    return lines or [type(error).__name__]


# -- argument parsing ---------------------------------------------------------------
def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="bondgraph",
        description="Bond graphs: causality, state equations, simulation and analysis of model files.",
        epilog="example: " + EXAMPLES["equations"],
    )
    _global_options(parser, None)
    # The same options after the command; SUPPRESS keeps the main parser's value when they are not repeated.
    common = _Parser(add_help=False)
    _global_options(common, argparse.SUPPRESS)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True

    def command(name: str, help_text: str) -> argparse.ArgumentParser:
        return sub.add_parser(
            name, help=help_text, description=help_text, epilog="example: " + EXAMPLES[name], parents=[common]
        )

    model_help = "a model file, or the name of a bundled model (see `bondgraph models`)"
    outputs_help = (
        "outputs to derive: names such as I15.f, C1.e, f3 or expressions of them; "
        "repeat the option or separate them with commas"
    )
    check = command("check", "validate a model file, show its causality, compare with its expected block")
    check.add_argument("model", help=model_help)

    equations = command("equations", "state and output equations, A, B, C, D and eigenvalues")
    equations.add_argument("model", help=model_help)
    equations.add_argument("--format", choices=("text", "latex", "json"), default="text")
    equations.add_argument("--coordinates", choices=("energy", "coenergy"), default="energy")
    equations.add_argument("--outputs", action="append", metavar="NAMES", help=outputs_help)
    equations.add_argument("--standalone", action="store_true", help="with --format latex: a whole .tex document")

    simulate = command("simulate", "simulate a model and print the final values")
    simulate.add_argument("model", help=model_help)
    simulate.add_argument("--t", type=_end_time, required=True, metavar="END", help="end time, s")
    simulate.add_argument("--x0", action="append", metavar="NAME=V",
                          help="an initial state (others 0); repeat the option, or separate with commas")
    simulate.add_argument("--input", action="append", metavar="NAME=EXPR",
                          help="an input as a number or a formula of t; repeat the option for each input")
    simulate.add_argument("--outputs", action="append", metavar="NAMES", help=outputs_help)
    simulate.add_argument("--coordinates", choices=("energy", "coenergy"), default="energy")
    simulate.add_argument("--method", default=None,
                          help="solve_ivp method, control or midpoint (default: chosen by stiffness)")
    simulate.add_argument("--csv", type=_file_name, metavar="FILE", help="write the time series as CSV")
    simulate.add_argument("--plot", type=_file_name, metavar="FILE",
                          help="plot the time series of the --outputs, else of the states (.png, .svg or .pdf)")
    _budget_options(simulate)

    analyze = command("analyze", "eigenvalues and stability, transfer function and step metrics")
    analyze.add_argument("model", help=model_help)
    analyze.add_argument("--input", metavar="U", help="the input of the channel (needed when there are several)")
    analyze.add_argument("--output", metavar="Y",
                         help="the output of the channel: a name or an expression (derived if not an output yet)")
    analyze.add_argument("--outputs", action="append", metavar="NAMES", help=outputs_help)
    analyze.add_argument("--coordinates", choices=("energy", "coenergy"), default="energy")
    analyze.add_argument("--settling", type=_band, default=0.02, help="settling band (0.02 or 0.05)")
    analyze.add_argument("--bode", type=_file_name, metavar="FILE", help="write a Bode plot (.png, .svg or .pdf)")
    analyze.add_argument("--step", type=_file_name, metavar="FILE",
                         help="write a step-response plot with its metrics marked (.png, .svg or .pdf)")

    draw = command("draw", "draw the causal bond graph (.png, .svg, .pdf) or write Graphviz DOT (.dot)")
    draw.add_argument("model", help=model_help)
    draw.add_argument("-o", "--output", type=_file_name, required=True, metavar="FILE")
    draw.add_argument("--flat", action="store_true",
                      help="for a model made of components: draw every element of the flattened graph "
                           "(by default each component is one box with its ports; in .dot, one cluster each)")

    reproduce = command("reproduce", "reproduce the numbers of the tilt-mechanism paper from its bond graphs")
    reproduce.add_argument("--format", choices=("text", "json"), default="text")
    reproduce.add_argument("--plots", type=_folder_name, metavar="DIR", help="write the paper's figures as PNG files")
    reproduce.add_argument("--k-theta", type=_positive, default=10.0, help="reference and sensor scaling K_theta")
    reproduce.add_argument("--settling", type=_band, default=0.02, help="settling band (0.02 or 0.05)")
    reproduce.add_argument("--no-notes", action="store_true",
                           help="leave out the notes (with them, each is wrapped under its row)")

    export = command("export", "write the state equations as C, a Python module, an FMI 2.0 FMU or Modelica")
    export.add_argument("model", help=model_help)
    export.add_argument("-o", "--output", dest="file", type=_file_name, required=True, metavar="FILE",
                        help="the file to write (.c/.h, .py, .fmu or .mo)")
    export.add_argument("--to", choices=("c", "python", "fmu", "modelica"), default=None,
                        help="the target (default: from the suffix of -o)")
    export.add_argument("--kind", choices=("me", "cs"), default="me",
                        help="for an FMU: Model Exchange (me) or Co-Simulation with RK4 inside (cs)")
    export.add_argument("--step", type=_positive, default=None, metavar="H",
                        help="for a Co-Simulation FMU: the largest internal step, s")
    export.add_argument("--outputs", action="append", metavar="NAMES", help=outputs_help)
    export.add_argument("--coordinates", choices=("energy", "coenergy"), default="energy")

    sweep = command("sweep", "simulate over a grid of parameter values (runs on one core, a process pool or Dask)")
    sweep.add_argument("model", help=model_help)
    sweep.add_argument("--param", action="append", metavar="NAME=START:STOP:COUNT",
                       help="a parameter and its values (or NAME=V1;V2;...); repeat for a grid")
    sweep.add_argument("--t", type=_end_time, required=True, metavar="END", help="end time, s")
    sweep.add_argument("--points", type=_points, default=201,
                       help="time points from 0 to END (default 201)")
    sweep.add_argument("--input", action="append", metavar="NAME=EXPR", help="an input, as for simulate")
    sweep.add_argument("--outputs", action="append", metavar="NAMES", help=outputs_help)
    sweep.add_argument("--metric", action="append", metavar="NAME",
                       help="a step metric per run (settling_time, overshoot, rise_time, peak_time, steady_state)")
    sweep.add_argument("--executor", default=None, metavar="WHERE",
                       help="serial, processes (the default for many runs) or dask://HOST:PORT")
    sweep.add_argument("--out", type=_file_name, metavar="FILE", help="write the results (.nc netCDF or .csv)")
    _budget_options(sweep, " of each run")

    fit = command("fit", "fit parameters to measured outputs (a CSV with a t column and one column per output)")
    fit.add_argument("model", help=model_help)
    fit.add_argument("data", help="the measurements: a CSV file (at most 20 MB) with a t or time column "
                                  "(in any case) and one column per output")
    fit.add_argument("--param", action="append", metavar="NAME=LOWER:UPPER", help="a parameter to fit and its bounds")
    fit.add_argument("--input", action="append", metavar="NAME=EXPR", help="an input of the experiment")
    fit.add_argument("--outputs", action="append", metavar="NAMES",
                     help="the columns to fit (default: every column but the time)")

    command("models", "list the bundled models")
    components = command("components", "list the library's components (parts with power ports) for components:")
    components.add_argument("name", nargs="?", default=None, metavar="NAME",
                            help="show one component: its whole description, ports and parameters")
    return parser


def _budget_options(parser: argparse.ArgumentParser, runs: str = "") -> None:
    """``--max-steps`` and ``--max-memory``: the budgets of ``simulate(max_steps=, max_memory=)``."""
    budget = bgt.simulation.budget
    parser.add_argument("--max-steps", type=_max_steps, default=None, metavar="N",
                        help=f"the most steps of the solver{runs} (default {budget.MAX_STEPS}, "
                             f"{budget.MAX_IMPLICIT_STEPS} for Radau, BDF and midpoint)")
    parser.add_argument("--max-memory", type=_max_memory, default=budget.MAX_MEMORY, metavar="BYTES",
                        help=f"the most memory of the results, in bytes (default {budget.MAX_MEMORY}, 1 GiB)")


def _global_options(parser: argparse.ArgumentParser, default: Any) -> None:
    """``--debug`` and ``--quiet``, accepted before and after the command."""
    given = {} if default is None else {"default": default}
    parser.add_argument("--debug", action="store_true", help="show the traceback of an error", **given)
    parser.add_argument("--quiet", action="store_true", help="print no progress messages or progress bar",
                        **given)


COMMANDS = {
    "check": cmd_check,
    "equations": cmd_equations,
    "simulate": cmd_simulate,
    "analyze": cmd_analyze,
    "draw": cmd_draw,
    "reproduce": cmd_reproduce,
    "models": cmd_models,
    "components": cmd_components,
    "export": cmd_export,
    "sweep": cmd_sweep,
    "fit": cmd_fit,
}


#: The options that name a file the command writes (besides ``-o`` of draw and export).
_OUTPUT_OPTIONS = ("csv", "plot", "bode", "step", "out")


def _refuse_overwriting_the_model(args: argparse.Namespace) -> None:
    """Every file the command writes, checked against every file it reads, before anything runs.

    The outputs are the file options (``--csv``, ``--plot``, ``--bode``,
    ``--step``, ``--out``, ``-o``); the inputs are the model file (a bundled
    model too), every component file it uses (the model is read to find
    them) and the data file of ``fit``. An output that is one of them, also
    through a symbolic link, that is the same file as another output, or
    that is not a regular file or a new one is refused (see
    :mod:`bondgraph.io.files`). The writes check again, and an export checks
    the ``.h`` beside a ``.c`` before it generates any code.
    """
    outputs = [getattr(args, name, None) for name in _OUTPUT_OPTIONS]
    if args.command == "draw":
        outputs.append(args.output)
    if args.command == "export":
        outputs.append(args.file)
    outputs = [output for output in outputs if isinstance(output, str)]
    model = getattr(args, "model", None)
    if not outputs or model is None:
        return
    inputs = [args.data] if isinstance(getattr(args, "data", None), str) else []
    if _model_argument(model).exists():
        bg, source = _load(model)
        inputs += [source, *bg.files]
    bgt.io.files.refuse_overwriting(outputs, inputs)


class _Warnings:
    """The warnings of one command, each once (at most :attr:`LIMIT`), shown after it as one line each."""

    LIMIT = 20

    def __init__(self) -> None:
        self.seen: dict[tuple[str, str], tuple[type[Warning], str, str, int]] = {}

    def show(self, message: Warning | str, category: type[Warning], filename: str, lineno: int,
             file: Any = None, line: str | None = None) -> None:
        text = " ".join(str(message).split())
        key = (category.__name__, text)
        if key not in self.seen and len(self.seen) < self.LIMIT:
            self.seen[key] = (category, text, filename, lineno)

    def report(self, command: str, debug: bool, succeeded: bool) -> None:
        """bondgraph's own warnings after a command that succeeded; every warning with ``--debug``."""
        for category, raw, filename, lineno in self.seen.values():
            text = raw
            if debug:
                print(f"bondgraph {command}: warning: {category.__name__} at {filename}:{lineno}: {text}",
                      file=sys.stderr)
            elif succeeded and category.__module__.split(".")[0] == "bondgraph":
                print(f"bondgraph {command}: warning: {text}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit code.

    0: done; 1: ``check`` found a mismatch with the expected block; 2: an error
    (its one line on stderr); 3: a failure bondgraph did not foresee (one line
    too; ``--debug`` shows its traceback); 130: interrupted.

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
        return stop.code if isinstance(stop.code, int) else (0 if stop.code is None else 2)
    collected = _Warnings()
    succeeded = False
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("default")
            warnings.showwarning = collected.show
            _refuse_overwriting_the_model(args)
            code = COMMANDS[args.command](args, print)
        succeeded = True
        return code
    except bgt.BondGraphError as error:
        _fail(args, collected)
        first, *rest = _error_lines(error, args.command)
        print(f"bondgraph {args.command}: {first}", file=sys.stderr)
        for line in rest:  # several collected problems: one per line
            print(line, file=sys.stderr)
        return 2
    except BrokenPipeError:  # the reader went away (`bondgraph ... | head`): stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        succeeded = True
        return 0
    except OSError as error:
        _fail(args, collected)
        where = f"{error.filename}: " if error.filename else ""
        print(f"bondgraph {args.command}: {where}{error.strerror or error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"bondgraph {args.command}: interrupted", file=sys.stderr)
        return INTERRUPTED
    except Exception as error:  # a failure bondgraph did not foresee: still one line, never a traceback
        _fail(args, collected)
        text = " ".join(str(error).split()) or "(no message)"
        print(
            f"bondgraph {args.command}: unexpected {type(error).__name__}: {bgt.checks.shorten(text, 300)} "
            "(a bug in bondgraph; --debug shows where)",
            file=sys.stderr,
        )
        return 3
    finally:
        if succeeded:
            collected.report(args.command, args.debug, succeeded=True)


def _fail(args: argparse.Namespace, collected: _Warnings) -> None:
    """Before the error line: with ``--debug``, the warnings and the traceback."""
    if args.debug:
        collected.report(args.command, debug=True, succeeded=False)
        traceback.print_exc()


if __name__ == "__main__":
    sys.exit(main())
