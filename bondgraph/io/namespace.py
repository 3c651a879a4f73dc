"""One namespace for the names a model file defines, checked at load time.

Element names, shared parameters (``parameters:``), local parameters
(``params:`` of an element), inputs (``input:`` of a source, or the name of a
source given neither value nor input), auxiliary states and outputs that are
plain names all live in one namespace: an expression reads a name without
saying which of them it means. A name defined as two different things is a
clash, reported at the later definition's line and naming the earlier one
with its line.

The same name may still be defined twice as one thing:

* an input that drives several sources;
* a source named after its own input (``{name: F, type: Se, input: F}``,
  or a source with neither value nor input);
* an element whose parameter is the shared parameter of its name
  (``parameters: {R1: 100}`` and ``{name: R1, type: R, value: R1}``);
* local parameters of one name in two elements, with any values: each is
  its element's own constant (``A.K`` and ``B.K``);
* a local parameter named like a shared parameter: inside its element the
  local one is read, elsewhere the shared one;
* an output that is an auxiliary state.

Names that expressions cannot use as names are refused too: ``eN`` / ``fN``
for a bond N of the model (outputs read them as bond N's effort and flow).
A Python keyword or a function name (``exp``) is no name of a parameter, an
input or a state at all, which the grammar of names says
(:func:`bondgraph.element_checks.parameter_name_problem`) for models built in
Python and read from files alike.

The derivation keeps its own checks (:mod:`bondgraph.derive.symbols`) for
models built in Python; a model file is refused here first, with lines.

Examples
--------
>>> found = clashes([
...     Definition("input", "u", 3, owner="V"),
...     Definition("local parameter", "u", 7, owner="R", value=1.0),
... ], bonds=3)
>>> found
[(7, 'u', "local parameter 'u' of element 'R' clashes with input 'u' of element 'V' (line 3); rename one of them")]
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from ..elements import Element
from ..variables import EFFORT, FLOW, QUANTITIES, bond_variable, qualified

__all__ = ["Definition", "clashes"]

_KINDS = ("element", "parameter", "local parameter", "input", "auxiliary state", "output", "component")
# Kinds whose names are read as plain names in expressions (an element's name is read dotted, X.e).
_READ_PLAIN = frozenset({"parameter", "local parameter", "input", "auxiliary state"})


@dataclass(frozen=True)
class Definition:
    """One name a model file defines, where, and as what.

    Attributes
    ----------
    kind : str
        ``"element"``, ``"parameter"``, ``"local parameter"``, ``"input"``,
        ``"auxiliary state"`` or ``"output"``.
    name : str
        The name.
    line : int
        The line of the definition.
    owner : str
        The element a local parameter or an input belongs to ("" otherwise).
    value : object
        A local parameter's value; for an element, the :class:`Element`.
    """

    kind: str
    name: str
    line: int
    owner: str = ""
    value: object = None

    def __post_init__(self) -> None:
        if self.kind not in _KINDS:
            raise ValueError(f"Definition kind: expected one of {', '.join(_KINDS)}, found {self.kind!r}")

    def text(self) -> str:
        """``"local parameter 'u' of element 'R'"``."""
        owned = f" of element {self.owner!r}" if self.owner else ""
        return f"{self.kind} {self.name!r}{owned}"


def clashes(definitions: Iterable[Definition], bonds: int) -> list[tuple[int, str, str]]:
    """Every clash among ``definitions``: (line, name, message), in the order of the lines.

    A definition is compared with every earlier one (by line) of the same
    name; the first clash is reported at its line. ``bonds`` is the number of
    bonds of the model (``e1`` ... ``f<bonds>`` are bond variables).
    """
    ordered = sorted(enumerate(definitions), key=lambda item: (item[1].line, item[0]))
    # per name, the first definition of each sort: the later ones of a sort clash or not alike,
    # so a name defined many times costs no more than a few comparisons each time
    seen: dict[str, dict[tuple[object, ...], Definition]] = {}
    found: list[tuple[int, str, str]] = []
    for _, definition in ordered:
        reserved = _reserved(definition, bonds)
        earlier_ones = seen.setdefault(definition.name, {})
        if reserved:
            found.append((definition.line, definition.name, reserved))
        else:
            for earlier in earlier_ones.values():
                message = _clash(earlier, definition)
                if message:
                    found.append((definition.line, definition.name, message))
                    break
        earlier_ones.setdefault(_sort(definition), definition)
    return found


def _sort(definition: Definition) -> tuple[object, ...]:
    """What decides whether ``definition`` may share its name: equal sorts clash with the same others."""
    if definition.kind == "element" and isinstance(definition.value, Element):
        element = definition.value
        return (definition.kind, element.input, element.parameter)
    return (definition.kind,)


def _reserved(definition: Definition, bonds: int) -> str:
    """Why expressions cannot read ``definition``'s name as a name ("" if they can)."""
    if definition.kind not in _READ_PLAIN:
        return ""
    name = definition.name
    bond = bond_variable(name, bonds)
    if bond is not None:
        quantity, number = bond
        return (
            f"{definition.text()} clashes with the {QUANTITIES[quantity]} of bond {number} "
            f"(an output reads {name} as that bond variable); rename it"
        )
    return ""


def _clash(earlier: Definition, later: Definition) -> str:
    """The message when ``later`` may not share its name with ``earlier`` ("" when it may)."""
    if _compatible(earlier, later) or _compatible(later, earlier):
        return ""
    where = f"{later.text()} clashes with {earlier.text()} (line {earlier.line})"
    lines = f"line {earlier.line}" if earlier.line == later.line else f"lines {earlier.line} and {later.line}"
    kinds = {earlier.kind, later.kind}
    if kinds == {"auxiliary state"}:
        return f"{later.text()} is defined twice ({lines}); rename one"
    if kinds == {"output"}:
        return f"{later.text()} is listed twice ({lines}); list it once"
    if "output" in kinds:
        other = earlier if later.kind == "output" else later
        if other.kind == "element":
            effort, flow = qualified(other.name, EFFORT), qualified(other.name, FLOW)
            return f"{where}: an output names a variable of an element, {effort} or {flow}"
        return (
            f"{where}: the output would shadow the {other.kind} of that name; an output is a state, "
            "a bond variable or an expression of them (and the results have every input already)"
        )
    return f"{where}; rename one of them"


def _compatible(a: Definition, b: Definition) -> bool:
    """True when ``a`` and ``b`` define their common name as one thing."""
    if a.kind == "input" and b.kind == "input":
        return True  # one input driving several sources
    if a.kind == "element" and b.kind == "input" and isinstance(a.value, Element):
        return a.value.input == a.name  # a source named after its own input
    if a.kind == "element" and b.kind == "parameter" and isinstance(a.value, Element):
        parameter = a.value.parameter
        return isinstance(parameter, str) and parameter.strip() == a.name  # {name: R1, value: R1}
    if a.kind == "local parameter" and b.kind in ("local parameter", "parameter"):
        return True  # each element's own constant (A.K), which hides a shared one inside its element
    return a.kind == "auxiliary state" and b.kind == "output"  # the output is the state
