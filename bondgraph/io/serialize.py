"""Bond graphs as model-file text: :func:`dumps` returns it, :func:`dump` writes it to a file.

:func:`bondgraph.loads` and :func:`bondgraph.load` read it back.
"""

from __future__ import annotations

import math
import os

import yaml

from ..compose import copy_component
from ..derive.arguments import check_model
from ..errors import ModelError
from ..model import BondGraph
from ..variables import outermost, qualified, split_outermost
from .files import write_atomically
from .schema import CONVENTION_VERSION
from .yamlsafe import reads_as_text

__all__ = ["dump", "dumps"]


def dumps(bg: BondGraph) -> str:
    """``bg`` as YAML model-file text; :func:`~bondgraph.loads` reads it back.

    Numbers are written so that any YAML reader reads them as numbers
    (``1.0e-06``, never ``1e-06``).

    Examples
    --------
    >>> from bondgraph import BondGraph, dumps, loads
    >>> bg = BondGraph("lc").add("L", "I", value=1e-6).add("J", "0").add("C", "C", value=2.0)
    >>> _ = bg.connect("J", "L"); _ = bg.connect("J", "C")
    >>> print(dumps(bg), end="")
    name: "lc"
    convention_version: 1
    elements:
      - {name: L, type: "I", value: 1.0e-06}
      - {name: J, type: "0"}
      - {name: C, type: "C", value: 2.0}
    bonds:
      - [J, L]
      - [J, C]
    >>> dumps(loads(dumps(bg))) == dumps(bg)
    True
    """
    check_model("dumps", bg)
    inner = {c.name for c in bg.components}

    def own(name: str) -> bool:
        return outermost(name) not in inner

    lines = [f"name: {_quote(bg.name)}"]
    if bg.description:
        lines.append(f"description: {_quote(bg.description)}")
    lines.append(f"convention_version: {CONVENTION_VERSION}")
    parameters = {k: v for k, v in bg.parameters.items() if own(k)}
    if parameters:
        lines.append("parameters: {" + ", ".join(f"{_name(k)}: {_quote(v)}" for k, v in parameters.items()) + "}")
    if bg.components:
        lines.append("components:")
        lines.extend(_component_lines(bg))
    lines.append("elements:")
    for element in (e for e in bg.elements if own(e.name)):
        fields = [f"name: {_name(element.name)}", f"type: {_quote(element.kind)}"]
        for key in ("value", "input", "law", "conductance_law", "modulus"):
            item = getattr(element, key)
            if item is not None:
                fields.append(f"{key}: {_quote(item)}")
        if element.monotone:
            fields.append("monotone: true")
        if element.domain is not None:
            fields.append(f"domain: {_quote(element.domain)}")
        if element.params:
            params = ", ".join(f"{_name(k)}: {_quote(v)}" for k, v in element.params.items())
            fields.append("params: {" + params + "}")
        lines.append("  - {" + ", ".join(fields) + "}")
    lines.append("bonds:")
    for bond in bg.bonds:
        if bond.number not in bg.inner_bonds:
            tail, head = bg.port_ends.get(bond.number, (bond.tail, bond.head))
            lines.append(f"  - [{_name(tail)}, {_name(head)}]")
    if bg.ports:
        lines.append("ports:")
        for port in bg.ports:
            fields = [f"name: {_name(port.name)}", f"at: {_name(port.at)}"]
            fields += [f"{key}: {getattr(port, key)}" for key in ("domain", "power") if getattr(port, key)]
            lines.append("  - {" + ", ".join(fields) + "}")
    aux_states = [aux for aux in bg.aux_states if own(aux.name)]
    if aux_states:
        lines.append("aux_states:")
        for aux in aux_states:
            tail, head = (_name(end) for end in aux.bond)
            lines.append(f"  - {{name: {_name(aux.name)}, rate: {{bond: [{tail}, {head}], var: {aux.var}}}}}")
    if bg.outputs:
        lines.append("outputs: [" + ", ".join(_quote(o) for o in bg.outputs) + "]")
    return "\n".join(lines) + "\n"


def dump(bg: BondGraph, path: str | os.PathLike[str]) -> None:
    """Write ``bg`` as a model file at ``path`` (the text of :func:`dumps`); :func:`~bondgraph.load` reads it back.

    The file is written completely or not at all, and never over a file the
    model was read from (:attr:`BondGraph.files`), by the one writer
    :mod:`bondgraph.io.files`. A component the model uses is written as its
    reference (``model: parts/motor.yaml``), relative to the file that
    named it: write the model beside that file for the reference to hold.

    Raises
    ------
    ModelError
        If the model cannot be written as a file (see :func:`dumps`).
    ParameterError
        If ``path`` is not a regular file or a new file name, or is a file
        the model was read from; nothing is written.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from bondgraph import dump, load, load_model
    >>> file = pathlib.Path(tempfile.mkdtemp()) / "rlc.yaml"
    >>> dump(load_model("rlc_series"), file)
    >>> load(file)
    BondGraph('rlc_series', 5 elements, 4 bonds)
    """
    text = dumps(bg)
    write_atomically(path, text.encode("utf-8"), inputs=bg.files)


def _component_lines(bg: BondGraph) -> list[str]:
    """Each component as its use: the reference and the parameters that differ from its defaults."""
    lines = []
    elements = {e.name: e for e in bg.elements}
    for use in bg.components:
        if use.source is None:
            raise ModelError(
                f"dumps: component {use.name!r} ({use.model.name}) was built in Python and has no file; "
                "expected add_component(..., source='parts/motor.yaml') naming a file that holds it"
            )
        defaults = copy_component(use.name, use.model, {}).parameters
        current = {split_outermost(key)[1]: bg.parameters[key] for key in defaults}  # keys inside the use
        overrides = {key: value for key, value in current.items() if value != defaults[qualified(use.name, key)]}
        made = copy_component(use.name, use.model, overrides)
        changed = [e.name for e in made.elements if elements.get(e.name) != e]
        if changed:
            raise ModelError(
                f"dumps: element {changed[0]!r} is not as component {use.name!r} ({use.source}) defines it "
                "(changed with with_element?); a model file holds the component as its file says: change "
                f"its parameters instead (set_parameter({qualified(use.name, split_outermost(changed[0])[1])!r}, ...))"
            )
        fields = [f"name: {_name(use.name)}", f"model: {_quote(use.source)}"]
        if overrides:
            fields.append("parameters: {" + ", ".join(f"{_name(k)}: {_quote(v)}" for k, v in overrides.items()) + "}")
        lines.append("  - {" + ", ".join(fields) + "}")
    return lines


def _name(name: str) -> str:
    """A name as written in a file: bare, unless YAML would read it as something else (``on``, ``null``)."""
    return name if reads_as_text(name) else _quote(name)


def _quote(value: object) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return repr(value)
    if isinstance(value, float):
        return _float_text(value)
    return yaml.safe_dump(str(value), default_style='"', width=10_000).strip()


def _float_text(value: float) -> str:
    """A float as YAML 1.1 readers read it back: always a '.', a signed exponent."""
    if math.isnan(value):
        return ".nan"
    if math.isinf(value):
        return ".inf" if value > 0 else "-.inf"
    text = repr(value)
    mantissa, e, exponent = text.partition("e")
    if "." not in mantissa:
        mantissa += ".0"
    if e and exponent[0] not in "+-":
        exponent = "+" + exponent
    return mantissa + (f"e{exponent}" if e else "")
