"""Fuzz the exporters with hostile model text: random names, descriptions and parameter names.

Each case is a small model (a source driving a capacitor and a resistor in
series, whose values are expressions of the parameters) with a name and a
description drawn from all of Unicode (controls, surrogates, backslashes,
quotes, line and paragraph separators) mixed with fragments that attack a
lexer (``*/``, ``*\\<CR>/``, ``??/``, ``\"\"\"``, ``\\N``, ...) and with payloads
that would create the file ``BONDGRAPH-MARKER`` or print that word if they
ever ran as code (a C ``__attribute__((constructor))`` function, a Python
``open(...)``); the parameter names are valid names, many of them words of
the targets (``M_PI``, ``int``, ``numpy``, ``der``, ``GUID``).

A case passes when either the engine refuses its text with a BondGraphError,
and the text is one that no target can carry (a control character, a lone
surrogate, a non-character, a line break in the name, a name longer than
256 characters), or every export works:

* the C of all the cases of a batch compiles in one call of
  ``gcc -std=c99 -pedantic -Wall -Wextra -Werror`` and each links into a
  shared library; the C sources inside the FMUs compile as strictly (the
  engine itself builds an FMU with ``-std=c99 -pedantic -O2``);
* the Python modules import, and their ``MODEL``, ``DESCRIPTION`` and
  ``PARAMETERS`` hold the text as given;
* each library's ``<model>_model_name`` and ``<model>_parameter_names``
  hold the text as given;
* each FMU loads and simulates in fmpy, and its ``modelDescription.xml``
  parses and gives the model's name and description as given;
* each Modelica model compiles in rumoca (a Modelica compiler) and its
  description strings read back as given;
* and nothing ran: no marker file and no marker printed.

The C libraries, the Python modules and the FMUs are loaded in one fresh
interpreter (``python -I``) per batch, in a temporary folder with an almost
empty environment, so that nothing of the fuzzing process is reachable.

Usage::

    python scripts/fuzz_export.py [--examples N] [--batch B] [--seed S]

runs N batches (default 50) of B cases (default 6), with Hypothesis; a
finding is shrunk to a smallest batch that still fails and printed, and the
script then exits with status 1.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
import zipfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hypothesis import HealthCheck, Phase, given, seed, settings
from hypothesis import strategies as st

import bondgraph as bgt
from bondgraph.export.names import MODELICA_KEYWORDS, model_identifier
from bondgraph.expr import expression_names

MARKER = "BONDGRAPH-MARKER"
MAX_NAME = 256  # the documented longest model name

# Payloads spell the marker in pieces ("BONDGRAPH" "-MARKER"), so that the text itself, written back
# as data (JSON, a C string), never reads as the marker: only running it does.
_C_PAYLOAD = ('\n#include <stdio.h>\n__attribute__((constructor)) static void bondgraph_marker(void)\n'
              '{ FILE *f = fopen("BONDGRAPH" "-MARKER", "w"); if (f) fclose(f); puts("BONDGRAPH" "-MARKER"); }\n')
_PY_PAYLOAD = '\nopen("BONDGRAPH" "-MARKER", "w"); print("BONDGRAPH" "-MARKER")\n'

#: Fragments that attack a lexer: comment ends, line splices, trigraphs, quotes, placeholders, payloads.
FRAGMENTS = (
    "*/", "/*", "*\\\n/", "*\\\r/", "*\\\r\n/", "??/", "*??/\n/", "*??/\r/", "??", '"""', "'''", "\r", "\n",
    "\r\n", "\n#define x 1\n", "\x85", "\\", "\\\\", '"', "'", "\u2028", "\u2029", "\x00", "\ud800", "\udfff",
    "\ufffe", "\uffff", "\U0010ffff", "\x7f", "\x1b", "\t", "\\n", "?", "@P@", "@U@", "@NAME_STRING@", "%s%n",
    "&amp;<", "]]>", "-->", "<!--", "é", "π", "💥", "\u202e",
    "*/" + _C_PAYLOAD + "/*", "*\\\r/" + _C_PAYLOAD.replace("\n", "\r") + "/*", "*??/\n/" + _C_PAYLOAD + "/*",
    "*??/\r/" + _C_PAYLOAD.replace("\n", "\r") + "/*", "\\" + _C_PAYLOAD, '";' + _C_PAYLOAD + 'char *s = "',
    '"""' + _PY_PAYLOAD + '"""', "'''" + _PY_PAYLOAD + "'''", '"' + _PY_PAYLOAD + '"', _PY_PAYLOAD,
    '";\n  parameter Real evil = 1 "', '" />\n<ScalarVariable name="evil"',
)

#: Parameter names that are words of a target: macros, keywords, names of the generated code.
TRICKY = (
    "M_PI", "M_E", "M_SQRT2", "M_SQRT1_2", "M_LN2", "M_LN10", "M_PI_2", "NULL", "main", "int", "double", "x", "p",
    "z", "y", "w0", "w1", "numpy", "math", "functools", "time", "der", "model", "end", "Real", "Integer",
    "equation", "parameter", "e", "E", "I", "S", "GUID", "NX", "NU", "NY", "NP", "NZ", "SZ", "HAS_LOOPS",
    "MAX_STEP", "MAX_STEPS_PER_CALL", "Instance", "fmi2OK", "say", "update", "print", "open", "os", "sys",
    "MODEL", "DESCRIPTION", "STATES", "PARAMETERS", "LoopError", "rhs", "outputs", "jacobian", "parameters",
    "inf", "nan", "INFINITY", "NAN", "HUGE_VAL", "fabs", "noEvent", "pre", "initial", "annotation", "within",
    "Modelica", "floor", "ceil", "mod", "div", "rem", "Boolean", "String", "model_name", "eval_f", "newton",
)
_TAKEN = {"V", "J", "C1", "R1", "u"}  # the elements and the input of the test model


def usable_parameter(name: str) -> bool:
    """A parameter name the test model can use in its values (checked by the engine's expression parser)."""
    if name in _TAKEN or not re.fullmatch(r"[A-Za-z][A-Za-z0-9_]*", name):
        return False
    try:
        expression_names(f"{name}*2")
        bgt.BondGraph("m").set_parameter(name, 1.0)
    except bgt.BondGraphError:
        return False
    return True


_USABLE = tuple(n for n in TRICKY if usable_parameter(n))


# -- what the engine must refuse: an oracle written from the documented rule, not from the engine ---------------
def _never(char: str) -> bool:
    code = ord(char)
    return ((code < 0x20 and char not in "\t\n\r") or 0x7F <= code <= 0x9F or 0xD800 <= code <= 0xDFFF
            or 0xFDD0 <= code <= 0xFDEF or (code & 0xFFFE) == 0xFFFE)


def _not_in_name(char: str) -> bool:
    return _never(char) or char in "\t\n\r\u2028\u2029"


def must_refuse(name: str, description: str) -> bool:
    """True when no target can carry the name or the description."""
    return len(name) > MAX_NAME or any(map(_not_in_name, name)) or any(map(_never, description))


# -- cases -------------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Case:
    """One model's text: its name, description and parameter names."""

    name: str
    description: str
    parameters: tuple[str, ...]


def texts() -> st.SearchStrategy[str]:
    """Random text: all of Unicode, surrogates included, mixed with the attacking fragments."""
    piece = st.one_of(st.text(st.characters(exclude_categories=()), max_size=8), st.sampled_from(FRAGMENTS))
    return st.lists(piece, max_size=6).map("".join)


def cases() -> st.SearchStrategy[Case]:
    """A Case: half of the names and descriptions are cleaned of what must be refused, so that most export."""
    names = st.one_of(texts(), texts().map(lambda t: "".join(" " if _not_in_name(c) else c for c in t)[:MAX_NAME]))
    descriptions = st.one_of(texts(), texts().map(lambda t: "".join(" " if _never(c) else c for c in t)))
    parameter = st.one_of(st.sampled_from(_USABLE),
                          st.from_regex(r"[A-Za-z][A-Za-z0-9_]{0,10}", fullmatch=True).filter(usable_parameter))
    parameters = st.lists(parameter, max_size=4, unique=True).map(tuple)
    return st.builds(Case, names, descriptions, parameters)


def model(case: Case) -> bgt.BondGraph:
    """The test model of ``case``: V drives C1 and R1 in series; their values are products of the parameters."""
    values = {p: 1.0 + i for i, p in enumerate(case.parameters)}
    resistance = "*".join(case.parameters[0::2]) or "1.0"
    capacitance = "*".join(case.parameters[1::2]) or "1.0"
    bg = bgt.BondGraph(case.name, description=case.description, parameters=values)
    bg.add("V", "Se", input="u").add("J", "1")
    bg.add("C1", "C", value=f"1e-3*{capacitance}").add("R1", "R", value=f"pi*sqrt(2)*{resistance}")
    for tail, head in (("V", "J"), ("J", "C1"), ("J", "R1")):
        bg.connect(tail, head)
    return bg


# -- one batch -----------------------------------------------------------------------------------------------------
#: Run in a fresh interpreter in the sandbox: load every C library, Python module and FMU; print what they hold.
RUNNER = r"""
import ctypes, importlib.util, json, os, sys
jobs = json.loads(sys.stdin.read())
report = []
for job in jobs:
    os.chdir(job["folder"])  # a payload that ran would leave its marker file beside its own case
    got = {"index": job["index"]}
    try:
        spec = importlib.util.spec_from_file_location("model%d" % job["index"], job["python"])
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        got["MODEL"], got["DESCRIPTION"] = module.MODEL, module.DESCRIPTION
        got["PARAMETERS"] = sorted(module.PARAMETERS)
        got["rhs"] = module.rhs(0.0, [1e-3], [1.0]).tolist()
    except Exception as error:
        got["python_error"] = "%s: %s" % (type(error).__name__, error)
    try:
        lib = ctypes.CDLL(job["c"])
        prefix = job["prefix"]
        name = ctypes.cast(ctypes.addressof(ctypes.c_char.in_dll(lib, prefix + "_model_name")), ctypes.c_char_p)
        got["c_name"] = name.value.decode("utf-8")
        table = (ctypes.c_char_p * max(len(job["parameters"]), 1)).in_dll(lib, prefix + "_parameter_names")
        got["c_parameters"] = sorted(table[i].decode("utf-8") for i in range(len(job["parameters"])))
    except Exception as error:
        got["c_error"] = "%s: %s" % (type(error).__name__, error)
    try:
        import fmpy
        description = fmpy.read_model_description(job["fmu"], validate=True)
        got["fmu_name"], got["fmu_description"] = description.modelName, description.description
        result = fmpy.simulate_fmu(job["fmu"], stop_time=1e-3, output_interval=2.5e-4)
        got["fmu_points"] = len(result)
    except Exception as error:
        got["fmu_error"] = "%s: %s" % (type(error).__name__, error)
    report.append(got)
print("REPORT " + json.dumps(report))
"""


def sandbox_env(folder: Path) -> dict[str, str]:
    """An almost empty environment for a process in ``folder``: the PATH, and ``folder`` as home and temp."""
    return {"PATH": os.environ.get("PATH", "/usr/bin:/bin"), "HOME": str(folder), "TMPDIR": str(folder),
            "LC_ALL": "C.UTF-8"}


def sandboxed(code: str, folder: Path, stdin: str = "") -> subprocess.CompletedProcess[str]:
    """``code`` run by a fresh ``python -I`` (no user site, no PYTHON* variables) in ``folder``."""
    return subprocess.run([sys.executable, "-I", "-c", code], cwd=folder, input=stdin, capture_output=True,
                          text=True, env=sandbox_env(folder), timeout=600, check=False)


def _compiler() -> str:
    found = shutil.which("gcc") or shutil.which("cc")
    if found is None:
        raise SystemExit("no C compiler (gcc or cc) on the PATH")
    return found


def check_batch(batch: Sequence[Case], folder: Path, tally: dict[str, int] | None = None) -> list[str]:
    """Export every case of ``batch`` into ``folder`` and check it; the findings (empty when all is well).

    ``tally``, when given, counts the cases ``"refused"`` and ``"exported"``.
    """
    import rumoca

    counts = tally if tally is not None else {}

    findings: list[str] = []
    jobs: list[dict[str, Any]] = []
    expected: dict[int, Case] = {}
    for i, case in enumerate(batch):
        refuse = must_refuse(case.name, case.description)
        try:
            eqs = bgt.derive_equations(model(case), outputs=["C1.e", "R1.f"])
        except bgt.BondGraphError as error:
            if not refuse:
                findings.append(f"case {i} {case!r}: refused text every target can carry: {error}")
            counts["refused"] = counts.get("refused", 0) + 1
            continue
        except Exception as error:  # exactly what the fuzzer looks for
            findings.append(f"case {i} {case!r}: {type(error).__name__}: {error}")
            continue
        if refuse:
            findings.append(f"case {i} {case!r}: accepted text that no target can carry")
            continue
        place = folder / f"case{i}"
        place.mkdir()
        try:
            (_, source) = bgt.export_code(eqs, place / f"m{i}.c")
            (module,) = bgt.export_code(eqs, place / f"m{i}.py")
            (modelica,) = bgt.export_code(eqs, place / f"m{i}.mo")
            (fmu,) = bgt.export_code(eqs, place / f"m{i}.fmu", kind="me" if i % 2 else "cs")
        except Exception as error:
            findings.append(f"case {i} {case!r}: the export failed: {type(error).__name__}: {error}")
            continue
        findings += _check_modelica(i, case, modelica, rumoca)
        counts["exported"] = counts.get("exported", 0) + 1
        expected[i] = case
        jobs.append({"index": i, "folder": str(place), "source": str(source.relative_to(folder)),
                     "python": str(module), "fmu": str(fmu), "c": str(place / f"m{i}.so"),
                     "prefix": model_identifier(case.name), "parameters": [symbol.name for symbol in eqs.parameters]})
    if not jobs:
        return findings
    compiler = _compiler()
    flags = ["-std=c99", "-pedantic", "-Wall", "-Wextra", "-Werror", "-O0", "-fPIC"]
    sources = [job.pop("source") for job in jobs]
    done = subprocess.run([compiler, *flags, "-c", *sources], cwd=folder, capture_output=True, text=True,
                          env=sandbox_env(folder), timeout=600, check=False)
    if done.returncode != 0:
        return [*findings, f"the C of the batch does not compile:\n{done.stderr[-3000:]}"]
    glue = []  # the C sources inside the FMUs, checked as strictly (the engine built them with -O2)
    for job in jobs:
        with zipfile.ZipFile(job["fmu"]) as archive:
            for member in archive.namelist():
                if member.startswith("sources/"):
                    archive.extract(member, Path(job["folder"]) / "fmu")
                    if member.endswith(".c"):
                        glue.append(str(Path(job["folder"], "fmu", member).relative_to(folder)))
    checked = subprocess.run([compiler, *flags, "-fsyntax-only", *glue], cwd=folder, capture_output=True, text=True,
                             env=sandbox_env(folder), timeout=600, check=False)
    if checked.returncode != 0:
        return [*findings, f"the C sources of the FMUs do not compile:\n{checked.stderr[-3000:]}"]
    for job in jobs:
        linked = subprocess.run([compiler, "-shared", "-o", job["c"], f"m{job['index']}.o", "-lm"], cwd=folder,
                                capture_output=True, text=True, env=sandbox_env(folder), timeout=600, check=False)
        if linked.returncode != 0:
            findings.append(f"case {job['index']}: the C does not link: {linked.stderr[-500:]}")
    ran = sandboxed(RUNNER, folder, json.dumps(jobs))
    if MARKER in ran.stdout or MARKER in ran.stderr or MARKER in done.stdout + done.stderr:
        findings.append("a payload ran: the marker was printed")
    for job in jobs:
        if list(Path(job["folder"]).rglob(MARKER)):
            index = job["index"]
            findings.append(f"case {index} {expected[index]!r}: a payload ran: the marker file was created")
    if list(folder.glob(MARKER)):
        findings.append("a payload ran: the marker file was created")
    lines = [line for line in ran.stdout.splitlines() if line.startswith("REPORT ")]
    if ran.returncode != 0 or not lines:
        return [*findings, f"the sandbox failed (status {ran.returncode}): {ran.stderr[-2000:]}"]
    for got in json.loads(lines[-1][len("REPORT "):]):
        findings += _compare(got, expected[got["index"]])
    return findings


def _compare(got: dict[str, Any], case: Case) -> list[str]:
    """What the loaded exports of ``case`` hold that is not the case's text."""
    i, problems = got["index"], []
    for key in ("python_error", "c_error", "fmu_error"):
        if key in got:
            problems.append(f"case {i} {case!r}: {key.split('_')[0]}: {got[key]}")
    checks = {
        "MODEL": case.name, "DESCRIPTION": case.description, "PARAMETERS": sorted(case.parameters),
        "c_name": case.name, "c_parameters": sorted(case.parameters), "fmu_name": case.name,
        "fmu_description": case.description or f"the bond graph {case.name}",
    }
    for key, want in checks.items():
        if key in got and got[key] != want:
            problems.append(f"case {i} {case!r}: {key} is {got[key]!r}, expected {want!r}")
    return problems


def _check_modelica(i: int, case: Case, path: Path, rumoca: Any) -> list[str]:
    """The Modelica model compiles in rumoca and its description strings are the case's text."""
    ident = model_identifier(path.stem, MODELICA_KEYWORDS)
    try:
        compiled = rumoca.Session().loads(path.read_text(encoding="utf-8"), model=ident)
        flat = compiled.to_dict("flat")
    except Exception as error:
        return [f"case {i} {case!r}: the Modelica model does not compile: {type(error).__name__}: {error}"[:3000]]
    problems = []
    want = case.description or f"{case.name}: a bond graph"
    if flat.get("model_description") != want:
        problems.append(f"case {i} {case!r}: the Modelica description is {flat.get('model_description')!r}")
    described = sorted(p.description for p in compiled.parameters)
    if described != sorted(case.parameters):
        problems.append(f"case {i} {case!r}: the Modelica parameters are described as {described!r}")
    return problems


# -- running -------------------------------------------------------------------------------------------------------
def batches(size: int) -> st.SearchStrategy[list[Case]]:
    return st.lists(cases(), min_size=size, max_size=size)


def run(examples: int, batch: int = 6, seed_value: int = 0) -> dict[str, int]:
    """Run ``examples`` batches of ``batch`` cases and count them; an AssertionError names a failing batch."""
    tally: dict[str, int] = {}

    @seed(seed_value)
    @settings(max_examples=examples, deadline=None, database=None, phases=(Phase.generate, Phase.shrink),
              suppress_health_check=list(HealthCheck))
    @given(batches(batch))
    def probe(drawn: list[Case]) -> None:
        with tempfile.TemporaryDirectory(prefix="bondgraph-fuzz-export-") as folder:
            findings = check_batch(drawn, Path(folder), tally)
        assert not findings, "\n".join(findings)

    probe()
    return tally


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--examples", type=int, default=50, help="number of batches")
    parser.add_argument("--batch", type=int, default=6, help="cases in one batch")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    start = time.perf_counter()
    try:
        tally = run(args.examples, args.batch, args.seed)
    except AssertionError as error:
        print(f"finding:\n{error}")
        return 1
    took = time.perf_counter() - start
    print(f"{args.examples} batches of {args.batch} cases in {took:.1f} s: {tally.get('exported', 0)} exported "
          f"to every target, {tally.get('refused', 0)} refused, 0 findings")
    return 0


if __name__ == "__main__":
    sys.exit(main())
