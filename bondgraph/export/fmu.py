"""FMI 2.0 FMUs: ``modelDescription.xml``, the generated C with its FMI glue, and the compiled binary.

Variables keep the engine's names (``E``, ``I15.f``, ``I2.p``; ``der(I2.p)``
for a derivative) under the flat naming convention; the C identifier each
one has in the sources is in its description. Value references follow the
layout of the glue's buffer: states, derivatives, inputs, outputs,
parameters. A state that is also an output (``theta``) is one variable with
causality ``output``. Parameters are tunable. The FMU declares no event
indicators: a law that switches (``heaviside(t - 1)``, ``sign(f)``) is
integrated as it stands, without telling the importer where it switches.
"""

from __future__ import annotations

import hashlib
import io
import math
import sys
import tempfile
import uuid
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

from ..checks import check_real
from ..derive.equations import StateEquations
from ..errors import BondGraphError, ModelError, ParameterError
from ..variables import RATES, port_variable, qualified, unit_of
from .c import c_sources
from .compiler import compile_shared, find_compiler, shared_suffix
from .fmi2 import DECLARATIONS, GLUE
from .names import C_KEYWORDS
from .plan import Plan, Quantity
from .text import c_comment, c_string, fill, xml_attribute

__all__ = ["MAX_STEPS_PER_CALL", "MIN_STEP", "build_fmu", "model_description", "platform_folder"]

_DEFAULT_STEP = 1e-3

#: The smallest internal step of a Co-Simulation FMU: one unit of model time in at most 1e12 RK4 steps.
#: (A step of 1e-300 would never move a time of order 1 in double precision.)
MIN_STEP = 1e-12

#: The most internal steps one call of ``fmi2DoStep`` takes; a communication step that needs more is
#: refused by the FMU with ``fmi2Error``.
MAX_STEPS_PER_CALL = 100_000_000


def platform_folder() -> str:
    """The folder of ``binaries/`` for this machine (``linux64``, ``darwin64``, ``win64``)."""
    bits = "64" if sys.maxsize > 2**32 else "32"
    if sys.platform.startswith("linux"):
        return "linux" + bits
    if sys.platform == "darwin":
        return "darwin" + bits
    if sys.platform == "win32":
        return "win" + bits
    raise ModelError(f"cannot export an FMU: the platform {sys.platform!r} has no FMI 2.0 binary folder")


def internal_step(eqs: StateEquations, step: float | None) -> float:
    """The largest RK4 step of a Co-Simulation FMU: ``step``, or a tenth of the fastest time constant.

    Raises
    ------
    ParameterError
        When ``step`` is not a positive finite number of at least
        :data:`MIN_STEP`.
    ModelError
        When no ``step`` is given and the fastest time constant of the
        model would need a default step below :data:`MIN_STEP`.
    """
    if step is not None:
        value = check_real(step, "export: step", "a positive step", lambda v: v > 0, field="step")
        if value < MIN_STEP:
            raise ParameterError.about(
                "step", f"expected an internal step of at least {MIN_STEP:g} (at most {1 / MIN_STEP:.0e} RK4 "
                f"steps per unit of time), found {value!r}", where="export", names=["step"])
        return value
    try:
        eigenvalues = eqs.linearize().eigenvalues()
    except (BondGraphError, ArithmeticError, ValueError):
        return _DEFAULT_STEP
    fastest = max((abs(complex(v)) for v in eigenvalues), default=0.0)
    if not math.isfinite(fastest) or fastest <= 0.0:
        return _DEFAULT_STEP
    chosen = min(_DEFAULT_STEP, 0.1 / fastest)
    if chosen < MIN_STEP:
        raise ModelError(
            f"model {eqs.model.name!r}: cannot export a Co-Simulation FMU: its fastest eigenvalue ({fastest:.3g}) "
            f"needs internal steps of {chosen:.3g}, below the smallest of {MIN_STEP:g}; export a Model Exchange FMU "
            "(kind='me'), whose importer chooses the steps, or give step= explicitly")
    return chosen


def _derivative_unit(eqs: StateEquations, name: str) -> str | None:
    """``der(X.p)`` is an effort and ``der(X.q)`` a flow, in the domain of ``X``."""
    state = port_variable(name)
    if state is None or state.quantity not in RATES:
        return None
    return unit_of(eqs.model, qualified(state.owner, RATES[state.quantity]))


def model_description(eqs: StateEquations, plan: Plan, kind: str, guid: str, sources: list[str],
                      step: float) -> bytes:
    """The text of ``modelDescription.xml``."""
    names, outputs = plan.identifiers(C_KEYWORDS)
    n, m, ny = len(plan.states), len(plan.inputs), len(plan.outputs)
    root = ET.Element("fmiModelDescription", {
        "fmiVersion": "2.0",
        "modelName": plan.name,
        "guid": guid,
        "description": plan.description or f"the bond graph {plan.name}",
        "generationTool": "bondgraph",
        "variableNamingConvention": "flat",
        "numberOfEventIndicators": "0",
    })
    common = {"modelIdentifier": plan.ident, "canNotUseMemoryManagementFunctions": "true",
              "canGetAndSetFMUstate": "false", "canSerializeFMUstate": "false",
              "providesDirectionalDerivative": "false"}
    if kind == "me":
        element = ET.SubElement(root, "ModelExchange", {**common, "completedIntegratorStepNotNeeded": "true"})
    else:
        element = ET.SubElement(root, "CoSimulation", {
            **common, "canHandleVariableCommunicationStepSize": "true", "canInterpolateInputs": "false",
            "maxOutputDerivativeOrder": "0"})
    files = ET.SubElement(element, "SourceFiles")
    for source in sources:
        ET.SubElement(files, "File", {"name": source})

    state_outputs = {q.name for q in plan.states} & {q.name for q in plan.outputs}
    units: dict[str, None] = {}
    rows: list[tuple[dict[str, str], dict[str, str]]] = []  # (ScalarVariable attributes, Real attributes)

    def real(unit: str | None, **attributes: str) -> dict[str, str]:
        if unit:
            units.setdefault(unit, None)
            attributes["unit"] = unit
        return attributes

    def described(q: Quantity, ident: str, what: str) -> str:
        return f"{what} {q.name} (C: {ident})" + (f" [{q.unit}]" if q.unit else "")

    for i, q in enumerate(plan.states):
        causality = "output" if q.name in state_outputs else "local"
        rows.append(({"name": q.name, "valueReference": str(i), "causality": causality,
                      "variability": "continuous", "initial": "exact",
                      "description": described(q, names[q.name], "state")},
                     real(q.unit, start="0.0")))
    for i, q in enumerate(plan.states):
        rows.append(({"name": f"der({q.name})", "valueReference": str(n + i), "causality": "local",
                      "variability": "continuous", "description": f"the time derivative of {q.name}"},
                     real(_derivative_unit(eqs, q.name), derivative=str(i + 1))))
    for i, q in enumerate(plan.inputs):
        rows.append(({"name": q.name, "valueReference": str(2 * n + i), "causality": "input",
                      "variability": "continuous", "description": described(q, names[q.name], "input")},
                     real(q.unit, start="0.0")))
    output_rows: dict[str, int] = {}
    for i, q in enumerate(plan.outputs):
        if q.name in state_outputs:
            continue
        output_rows[q.name] = len(rows)
        rows.append(({"name": q.name, "valueReference": str(2 * n + m + i), "causality": "output",
                      "variability": "continuous", "description": described(q, outputs[i], "output")},
                     real(q.unit)))
    for i, q in enumerate(plan.parameters):
        rows.append(({"name": q.name, "valueReference": str(2 * n + m + ny + i), "causality": "parameter",
                      "variability": "tunable", "description": described(q, names[q.name], "parameter")},
                     {"start": repr(float(q.value))}))  # type: ignore[arg-type]

    if units:
        definitions = ET.SubElement(root, "UnitDefinitions")
        for unit in units:
            ET.SubElement(definitions, "Unit", {"name": unit})
    ET.SubElement(root, "DefaultExperiment", {"startTime": "0.0", "stopTime": "1.0", "stepSize": repr(step)})
    variables = ET.SubElement(root, "ModelVariables")
    for attributes, value in rows:
        ET.SubElement(ET.SubElement(variables, "ScalarVariable", attributes), "Real", value)

    structure = ET.SubElement(root, "ModelStructure")
    index = {attributes["name"]: k + 1 for k, (attributes, _) in enumerate(rows) if attributes["name"] in
             {q.name for q in plan.outputs} and attributes["causality"] == "output"}
    derivatives = [n + i + 1 for i in range(n)]
    output_indices = sorted(index[q.name] for q in plan.outputs if q.name in index)
    if output_indices:
        block = ET.SubElement(structure, "Outputs")
        for k in output_indices:
            ET.SubElement(block, "Unknown", {"index": str(k)})
    if derivatives:
        block = ET.SubElement(structure, "Derivatives")
        for k in derivatives:
            ET.SubElement(block, "Unknown", {"index": str(k)})
    initial = sorted({*derivatives, *(output_rows[name] + 1 for name in output_rows)})
    if initial:
        block = ET.SubElement(structure, "InitialUnknowns")
        for k in initial:
            ET.SubElement(block, "Unknown", {"index": str(k)})
    for node in root.iter():  # every name, unit and description: checked as XML 1.0 text
        for key, text in node.attrib.items():
            xml_attribute(text, f"{node.tag} {key}")
    ET.indent(root)
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8") + b"\n"


def build_fmu(eqs: StateEquations, plan: Plan, kind: str, step: float | None) -> bytes:
    """The bytes of the ``.fmu`` archive: generated, compiled with the machine's C compiler, zipped."""
    what = f"export the FMU of {plan.name!r}"
    compiler = find_compiler(what)
    folder = platform_folder()
    if kind == "me" and step is not None:
        raise ParameterError.about(
            "step", "a Model Exchange FMU has no internal step (the importer integrates)", where="export",
            advice="give step only with kind='cs'", names=["step"])
    max_step = internal_step(eqs, step)
    header_name, source_name = f"{plan.ident}_model.h", f"{plan.ident}_model.c"
    header, source = c_sources(plan, header_name)
    digest = hashlib.sha256("\0".join([kind, header, source, repr(max_step)]).encode()).hexdigest()
    guid = "{" + str(uuid.uuid5(uuid.NAMESPACE_URL, "bondgraph:" + digest)) + "}"
    glue = fill(GLUE, {"HEADER": header_name, "GUID": guid, "P": plan.ident, "U": plan.ident.upper(),
                       "NAME_COMMENT": c_comment(plan.name), "NAME_STRING": c_string(plan.name),
                       "MAX_STEP": repr(max_step), "MAX_STEPS_PER_CALL": f"{MAX_STEPS_PER_CALL:.1f}"})
    glue_name = f"{plan.ident}_fmi2.c"
    texts = {header_name: header, source_name: source, "bondgraph_fmi2.h": DECLARATIONS, glue_name: glue}
    description = model_description(eqs, plan, kind, guid, [source_name, glue_name], max_step)
    binary_name = plan.ident + shared_suffix()
    with tempfile.TemporaryDirectory(prefix="bondgraph-fmu-") as work:
        build = Path(work)
        for name, text in texts.items():
            (build / name).write_text(text, encoding="utf-8")
        compile_shared(compiler, [build / source_name, build / glue_name], build / binary_name, what)
        binary = (build / binary_name).read_bytes()
    archive = io.BytesIO()
    members = {"modelDescription.xml": description, **{f"sources/{k}": v.encode() for k, v in texts.items()},
               f"binaries/{folder}/{binary_name}": binary}
    with zipfile.ZipFile(archive, "w", zipfile.ZIP_DEFLATED) as fmu:
        for name, data in members.items():  # fixed dates: the same model gives the same archive
            info = zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            fmu.writestr(info, data)
    return archive.getvalue()
