"""The table of element kinds: ports, causality class and what each one holds.

Elements are data, not classes: a kind is a row of :data:`KINDS`, and an
element of a model is an :class:`Element` record naming its kind.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import Enum
from types import MappingProxyType

__all__ = ["Causality", "ElementKind", "Element", "FrozenMap", "KINDS", "kind_of"]


class Causality(Enum):
    """How an element's ports take causality."""

    EFFORT_SOURCE = "effort source"  # gives e on its bond: stroke away from it
    FLOW_SOURCE = "flow source"  # gives f on its bond: stroke at it
    STORAGE = "storage"  # C or I: integral preferred
    FREE = "free"  # R: resistance or conductance
    TRANSFORMER = "transformer"  # exactly one stroke at the element
    GYRATOR = "gyrator"  # both strokes at the element or both away
    ZERO_JUNCTION = "0-junction"  # exactly one stroke at the junction
    ONE_JUNCTION = "1-junction"  # exactly one stroke away from the junction


@dataclass(frozen=True)
class ElementKind:
    """One row of the element table.

    Attributes
    ----------
    name : str
        The kind as written in a model (``"Se"``, ``"0"`` ...).
    ports : int or None
        Number of bonds; ``None`` for junctions (two or more).
    causality : Causality
        The causality class.
    description : str
        What the element is.
    """

    name: str
    ports: int | None
    causality: Causality
    description: str

    @property
    def is_junction(self) -> bool:
        return self.ports is None

    @property
    def is_source(self) -> bool:
        return self.causality in (Causality.EFFORT_SOURCE, Causality.FLOW_SOURCE)

    @property
    def is_two_port(self) -> bool:
        return self.ports == 2


def _table(*rows: ElementKind) -> Mapping[str, ElementKind]:
    return MappingProxyType({row.name: row for row in rows})


KINDS: Mapping[str, ElementKind] = _table(
    ElementKind("Se", 1, Causality.EFFORT_SOURCE, "effort source"),
    ElementKind("Sf", 1, Causality.FLOW_SOURCE, "flow source"),
    ElementKind("MSe", 1, Causality.EFFORT_SOURCE, "modulated effort source"),
    ElementKind("MSf", 1, Causality.FLOW_SOURCE, "modulated flow source"),
    ElementKind("C", 1, Causality.STORAGE, "capacitive storage, e = q/C"),
    ElementKind("I", 1, Causality.STORAGE, "inertial storage, f = p/I"),
    ElementKind("R", 1, Causality.FREE, "resistor, e = R f"),
    ElementKind("TF", 2, Causality.TRANSFORMER, "transformer, e_a = m e_b, f_b = m f_a"),
    ElementKind("GY", 2, Causality.GYRATOR, "gyrator, e_a = r f_b, e_b = r f_a"),
    ElementKind("MTF", 2, Causality.TRANSFORMER, "modulated transformer"),
    ElementKind("MGY", 2, Causality.GYRATOR, "modulated gyrator"),
    ElementKind("0", None, Causality.ZERO_JUNCTION, "0-junction: common effort"),
    ElementKind("1", None, Causality.ONE_JUNCTION, "1-junction: common flow"),
    ElementKind("De", 1, Causality.FLOW_SOURCE, "effort detector (draws no flow)"),
    ElementKind("Df", 1, Causality.EFFORT_SOURCE, "flow detector (takes no effort)"),
)

_ALIASES = {"0": "0", "1": "1", 0: "0", 1: "1"}


def kind_of(kind: object) -> ElementKind | None:
    """Return the table row for ``kind`` (``0``/``1`` may be ints), or None."""
    key = _ALIASES.get(kind, kind) if isinstance(kind, (str, int)) else None
    return KINDS.get(key) if isinstance(key, str) else None


class FrozenMap(dict):
    """A read-only dict: hashable, picklable and copyable, unlike ``MappingProxyType``."""

    def _refuse(self, *args: object, **kwargs: object) -> None:
        raise TypeError("element parameters are read-only; use BondGraph.with_element to change them")

    __setitem__ = __delitem__ = clear = pop = popitem = setdefault = update = _refuse  # type: ignore[assignment]

    def __hash__(self) -> int:  # type: ignore[override]
        return hash(tuple(sorted(self.items(), key=repr)))

    def __reduce__(self) -> tuple[type, tuple[dict]]:
        return FrozenMap, (dict(self),)

    def __copy__(self) -> FrozenMap:
        return self

    def __deepcopy__(self, memo: dict) -> FrozenMap:
        return self


@dataclass(frozen=True)
class Element:
    """One element of a bond graph.

    Attributes
    ----------
    name : str
        Unique name; also the symbol of its parameter when ``value`` is a number.
    kind : str
        A key of :data:`KINDS`.
    value : float, str or None
        The parameter: a number, or a parameter name / expression. For sources,
        a constant value.
    input : str or None
        For sources: the input symbol that drives them.
    law : str or None
        A constitutive law as text: C ``e = law(q)``, I ``f = law(p)``,
        R ``e = law(f)``.
    conductance_law : str or None
        For R: the law written as ``f = law(e)``.
    modulus : str or None
        For MTF/MGY: the modulus expression; for MSe/MSf the signal expression.
    params : mapping
        Parameters local to this element's expressions.
    """

    name: str
    kind: str
    value: float | str | None = None
    input: str | None = None
    law: str | None = None
    conductance_law: str | None = None
    modulus: str | None = None
    params: Mapping[str, float | str] = field(default_factory=lambda: FrozenMap())

    @property
    def spec(self) -> ElementKind:
        return KINDS[self.kind]

    def label(self) -> str:
        """``kind:name``, as drawn on a bond graph (``I:I8``)."""
        return f"{self.kind}:{self.name}"
