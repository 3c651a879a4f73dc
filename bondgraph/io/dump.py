"""Bond graphs as model-file text: :func:`dump`, which :func:`bondgraph.loads` reads back."""

from __future__ import annotations

import math

import yaml

from ..derive.arguments import check_model
from ..model import BondGraph
from .schema import CONVENTION_VERSION
from .yamlsafe import reads_as_text

__all__ = ["dump"]


def dump(bg: BondGraph) -> str:
    """Write ``bg`` as YAML model-file text; :func:`loads` reads it back.

    Numbers are written so that any YAML reader reads them as numbers
    (``1.0e-06``, never ``1e-06``).

    Examples
    --------
    >>> from bondgraph import BondGraph, dump, loads
    >>> bg = BondGraph("lc").add("L", "I", value=1e-6).add("J", "0").add("C", "C", value=2.0)
    >>> _ = bg.connect("J", "L"); _ = bg.connect("J", "C")
    >>> print(dump(bg), end="")
    name: "lc"
    convention_version: 1
    elements:
      - {name: L, type: "I", value: 1.0e-06}
      - {name: J, type: "0"}
      - {name: C, type: "C", value: 2.0}
    bonds:
      - [J, L]
      - [J, C]
    >>> dump(loads(dump(bg))) == dump(bg)
    True
    """
    check_model("dump", bg)
    lines = [f"name: {_quote(bg.name)}"]
    if bg.description:
        lines.append(f"description: {_quote(bg.description)}")
    lines.append(f"convention_version: {CONVENTION_VERSION}")
    if bg.parameters:
        lines.append("parameters: {" + ", ".join(f"{_name(k)}: {_quote(v)}" for k, v in bg.parameters.items()) + "}")
    lines.append("elements:")
    for element in bg.elements:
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
    lines.extend(f"  - [{_name(b.tail)}, {_name(b.head)}]" for b in bg.bonds)
    if bg.aux_states:
        lines.append("aux_states:")
        for aux in bg.aux_states:
            tail, head = (_name(end) for end in aux.bond)
            lines.append(f"  - {{name: {_name(aux.name)}, rate: {{bond: [{tail}, {head}], var: {aux.var}}}}}")
    if bg.outputs:
        lines.append("outputs: [" + ", ".join(_quote(o) for o in bg.outputs) + "]")
    return "\n".join(lines) + "\n"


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
