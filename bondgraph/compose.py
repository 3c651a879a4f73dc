"""Components: bond graphs used as parts of other bond graphs, joined at their power ports.

A component is an ordinary :class:`~bondgraph.model.BondGraph` with
:attr:`~bondgraph.model.BondGraph.ports`. Using it in a model
(:meth:`~bondgraph.model.BondGraph.add_component`) copies its elements,
bonds, parameters and auxiliary states into the model under hierarchical
names (``motor.La``, parameter ``motor.K``, state ``motor.La.p``), so every
stage after it (causality, equations, simulation) works on one flat graph;
the model keeps the :class:`Component` record so that it is written back
with its ``components:`` and drawn with a box per component.

This module holds the records (:class:`Port`, :class:`Component`) and the
copying itself; the graph calls it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

from .checks import name_problem, shown
from .elements import Element, FrozenMap
from .errors import ModelFileError
from .expr import expression_names, rename_names
from .variables import DOMAINS, qualified

if TYPE_CHECKING:
    from .model import BondGraph

__all__ = [
    "POWER_DIRECTIONS", "MAX_COMPONENT_DEPTH", "MAX_FLAT_ELEMENTS", "Port", "Component", "Copy", "copy_component",
    "unknown_override_names", "unknown_overrides",
]

POWER_DIRECTIONS = ("in", "out")
#: Components within components within ... at most this deep.
MAX_COMPONENT_DEPTH = 16
#: A composed model flattens to at most this many elements.
MAX_FLAT_ELEMENTS = 200_000


@dataclass(frozen=True)
class Port:
    """A power port of a component: where a bond from outside attaches.

    Attributes
    ----------
    name : str
        The port's name (``shaft``); a using model bonds to ``motor.shaft``.
    at : str
        The element the outside bond joins (a junction, or a TF/GY whose
        other bond is inside), or a port of an inner component (``gear.in``).
    domain : str or None
        ``electrical``, ``rotational``, ``translational``, ``hydraulic``,
        ``thermal`` (or ``magnetic``); bonding two ports of different
        domains is refused.
    power : str or None
        ``"in"``: the outside bond's half-arrow points into the component;
        ``"out"``: it points out. None: either.
    """

    name: str
    at: str
    domain: str | None = None
    power: str | None = None

    def problems(self) -> list[str]:
        """What is wrong with the record itself (not with where it attaches)."""
        found = []
        problem = name_problem(self.name, "port", reserved=False)
        if problem:
            found.append(problem)
        if not isinstance(self.at, str) or not self.at:
            found.append(f"port {shown(self.name)}: at: expected an element name, found {shown(self.at)}")
        if self.domain is not None and self.domain not in DOMAINS:
            found.append(
                f"port {shown(self.name)}: unknown domain {shown(self.domain)}; expected one of {', '.join(DOMAINS)}"
            )
        if self.power is not None and self.power not in POWER_DIRECTIONS:
            found.append(
                f"port {shown(self.name)}: power: expected 'in' (the half-arrow points into the component) or "
                f"'out', found {shown(self.power)}"
            )
        return found


@dataclass(frozen=True)
class Component:
    """One use of a component in a model.

    Attributes
    ----------
    name : str
        The name of this use (``motor``): the prefix of its elements.
    model : BondGraph
        The component's own graph (a frozen snapshot), with its ports.
    parameters : mapping
        The overrides of its parameters given by the using model, as given
        (a number, or an expression in the using model's names).
    source : str or None
        How a model file names it: a library name or a path relative to the
        using file. None for a component built in Python.
    where : str or None
        The file and line of the use (``tilt.yaml line 5``), when loaded.
    """

    name: str
    model: BondGraph
    parameters: Mapping[str, float | str | None]
    source: str | None = None
    where: str | None = None

    @property
    def ports(self) -> tuple[Port, ...]:
        return self.model.ports

    def port(self, name: str) -> Port | None:
        return next((p for p in self.model.ports if p.name == name), None)


@dataclass(frozen=True)
class Copy:
    """What :func:`copy_component` makes of a component, ready to be added to a graph."""

    parameters: dict[str, float | str | None]
    elements: list[Element]
    bonds: list[tuple[str, str]]
    aux: list[tuple[str, tuple[str, str], str]]
    origins: dict[str, str]
    ports: dict[str, str]  # "motor.shaft" -> the flat element it joins ("motor.Jm")


def copy_component(name: str, model: BondGraph, overrides: Mapping[str, float | str | None]) -> Copy:
    """The elements, bonds and parameters of ``model`` renamed under ``name``.

    Overrides replace the component's parameter values as given (they are
    expressions in the using model's names, so they are not renamed); an
    override that names no parameter of the component is the caller's to
    refuse (see :func:`unknown_overrides`).

    Examples
    --------
    >>> from bondgraph import BondGraph
    >>> part = BondGraph("spring", parameters={"k": 2.0}).add("J", "0").add("C", "C", value="1/k")
    >>> _ = part.connect("J", "C"); _ = part.expose("end", "J")
    >>> made = copy_component("s", part, {"k": "k_top"})
    >>> made.parameters, [e.name for e in made.elements], made.elements[1].value, made.ports
    ({'s.k': 'k_top'}, ['s.J', 's.C'], '1/s.k', {'s.end': 's.J'})
    """
    prefix = qualified(name, "")  # every name of the copy is qualified by the use's name

    def rename(text: str) -> str:  # every name a component's expressions use is its own
        return prefix + text

    def expression(value: float | str | None, keep: frozenset[str] = frozenset()) -> float | str | None:
        if not isinstance(value, str):
            return value
        return rename_names(value, lambda n: n if n in keep else rename(n))

    parameters = {prefix + key: overrides[key] if key in overrides else expression(value)
                  for key, value in model.parameters.items()}
    elements = []
    for element in model.elements:
        # an element's own constants keep their keys (motor.R's k is the constant motor.R.k)
        own = frozenset(element.params)
        keep = frozenset(element.spec.law_arguments.values()) | own
        elements.append(Element(  # not dataclasses.replace: this runs for every element of every use
            name=prefix + element.name,
            kind=element.kind,
            value=expression(element.value, own),
            input=None if element.input is None else rename(element.input),
            law=expression(element.law, keep),  # type: ignore[arg-type]
            conductance_law=expression(element.conductance_law, keep),  # type: ignore[arg-type]
            modulus=expression(element.modulus, own),  # type: ignore[arg-type]
            params=FrozenMap({k: expression(v) for k, v in element.params.items()}) if element.params
            else element.params,
            monotone=element.monotone,
            domain=element.domain,
        ))
    bonds = [(prefix + b.tail, prefix + b.head) for b in model.bonds]
    aux = [(prefix + a.name, (prefix + a.bond[0], prefix + a.bond[1]), a.var) for a in model.aux_states]
    origins = {prefix + key: text for key, text in model.origins.items()}
    ports = {prefix + port.name: prefix + model.port_element(port.name) for port in model.ports}
    return Copy(parameters, elements, bonds, aux, origins, ports)


def unknown_overrides(model: BondGraph, overrides: Mapping[str, object]) -> list[str]:
    """The override names that are no parameter of ``model``."""
    return [key for key in overrides if key not in model.parameters]


def unknown_override_names(using: BondGraph, overrides: Mapping[str, object]) -> dict[str, tuple[str, ...]]:
    """For each override given as an expression, the names in it that the using model does not define.

    An override is written in the names of the model that uses the component
    (``K: "2*Kt"``): its parameters (its own and its components', such as
    ``gear.ratio``), its elements and its inputs; ``t`` and ``pi`` are not
    names. A name the model does not define would become a parameter without
    a value, and the component's parameter with it, so it is refused where the
    override is written.

    Examples
    --------
    >>> from bondgraph import BondGraph
    >>> top = BondGraph("top", parameters={"Kt": 0.1})
    >>> unknown_override_names(top, {"K": "2*Kt", "Ra": "Rt + 1", "La": 0.01})
    {'Ra': ('Rt',)}
    """
    known = set(using.parameters)
    for element in using.elements:
        known.add(element.name)
        if element.input is not None:
            known.add(element.input)
    found: dict[str, tuple[str, ...]] = {}
    for key, value in overrides.items():
        if not isinstance(value, str):
            continue
        try:
            names = expression_names(value)
        except ModelFileError:  # not an expression: refused on its own, where it is read
            continue
        unknown = tuple(name for name in names if name not in known)
        if unknown:
            found[key] = unknown
    return found
