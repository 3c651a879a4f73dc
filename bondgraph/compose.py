"""Components: bond graphs used as parts of other bond graphs, joined at their power ports.

A component is an ordinary :class:`~bondgraph.model.BondGraph` with
:attr:`~bondgraph.model.BondGraph.ports`. Using it in a model
(:meth:`~bondgraph.model.BondGraph.add_component`) copies its elements,
bonds, parameters and auxiliary states into the model under hierarchical
names (``motor.La``, parameter ``motor.K``, state ``motor.La.p``), so every
stage after it (causality, equations, simulation) works on one flat graph;
the model keeps the :class:`Component` record so that it is written back
with its ``components:`` and drawn with a box per component.

This module holds the records (:class:`Port`, :class:`Component`, the
:class:`Hierarchy` of one graph), the rules of joining ports and of using a
component, and the copying itself. The graph keeps its flat elements and
bonds and asks its hierarchy about everything that concerns components.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Generic, Protocol, TypeVar

from .checks import name_problem, shown
from .element_checks import Problem, value_problem
from .elements import Element, FrozenMap
from .errors import ModelError, ModelFileError
from .expr import expression_names, rename_names
from .variables import DOMAINS, outermost, qualified, split_outermost

__all__ = [
    "POWER_DIRECTIONS", "MAX_COMPONENT_DEPTH", "MAX_FLAT_ELEMENTS", "Port", "Component", "Copy", "Hierarchy", "Part",
    "copy_component", "unknown_override_names", "unknown_overrides",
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


class _Ends(Protocol):
    """A bond, as composing reads it."""

    @property
    def tail(self) -> str: ...

    @property
    def head(self) -> str: ...


class _Aux(Protocol):
    """An auxiliary state, as composing reads it."""

    @property
    def name(self) -> str: ...

    @property
    def bond(self) -> tuple[str, str]: ...

    @property
    def var(self) -> str: ...


class Part(Protocol):
    """What composing reads of a bond graph (a :class:`~bondgraph.model.BondGraph`)."""

    @property
    def name(self) -> str: ...

    @property
    def source(self) -> str | None: ...

    @property
    def parameters(self) -> Mapping[str, float | str | None]: ...

    @property
    def elements(self) -> tuple[Element, ...]: ...

    @property
    def bonds(self) -> Sequence[_Ends]: ...

    @property
    def aux_states(self) -> Sequence[_Aux]: ...

    @property
    def origins(self) -> Mapping[str, str]: ...

    @property
    def ports(self) -> tuple[Port, ...]: ...

    @property
    def depth(self) -> int: ...

    @property
    def files(self) -> tuple[Path, ...]: ...

    def port_element(self, name: str) -> str: ...

    def __len__(self) -> int: ...


G = TypeVar("G", bound=Part)


@dataclass(frozen=True)
class Component(Generic[G]):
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
    model: G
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


def copy_component(name: str, model: Part, overrides: Mapping[str, float | str | None]) -> Copy:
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


def unknown_overrides(model: Part, overrides: Mapping[str, object]) -> list[str]:
    """The override names that are no parameter of ``model``."""
    return [key for key in overrides if key not in model.parameters]


def unknown_override_names(using: Part, overrides: Mapping[str, object]) -> dict[str, tuple[str, ...]]:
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


class Hierarchy(Generic[G]):
    """The hierarchy of one bond graph: the components it uses, its own ports, and the bonds that join ports.

    A model built from components is stored flat (``motor.La``), so every
    stage after it works on one graph; this record keeps what the flat
    graph does not say, for :func:`bondgraph.dump`, the drawings and
    messages. Its graph asks it whether a bond may join the ends it names
    (:meth:`join_problems`), whether a component may be used
    (:meth:`use_problems`) or a port declared (:meth:`expose_problems`),
    and records each use, port and joined bond.

    Attributes
    ----------
    components : dict
        Name of the use -> its :class:`Component`, in the order added.
    ports : list of Port
        The graph's own ports.
    port_elements : dict
        Every port of a component used (``"motor.shaft"``) -> the flat
        element it joins (``"motor.Jm"``).
    port_ends : dict
        Bond number -> its ends as written, for the bonds that join ports.
    joined : dict
        Port label -> the number of the bond joined there.
    inner_bonds : set of int
        The numbers of the bonds copied from components.
    """

    def __init__(self) -> None:
        self.components: dict[str, Component[G]] = {}
        self.ports: list[Port] = []
        self.port_elements: dict[str, str] = {}
        self.port_ends: dict[int, tuple[str, str]] = {}
        self.joined: dict[str, int] = {}
        self.inner_bonds: set[int] = set()

    def copy(self) -> Hierarchy[G]:
        """A copy that changes on its own."""
        made: Hierarchy[G] = Hierarchy()
        made.components, made.ports = dict(self.components), list(self.ports)
        made.port_elements, made.port_ends, made.joined = (
            dict(self.port_elements), dict(self.port_ends), dict(self.joined)
        )
        made.inner_bonds = set(self.inner_bonds)
        return made

    def same_as(self, other: Hierarchy[G]) -> bool:
        """The same ports, port bonds and uses (by name, source and overrides)."""
        return (
            self.ports == other.ports
            and self.port_ends == other.port_ends
            and [(c.name, c.source, dict(c.parameters)) for c in self.components.values()]
            == [(c.name, c.source, dict(c.parameters)) for c in other.components.values()]
        )

    @property
    def depth(self) -> int:
        """How deep components nest: 0 for a flat graph."""
        return max((1 + c.model.depth for c in self.components.values()), default=0)

    def files(self) -> list[Path]:
        """The files of the components used, nested ones too, each once, in order."""
        return list(dict.fromkeys(path for use in self.components.values() for path in use.model.files))

    def port(self, label: str) -> Port:
        """The port ``"motor.shaft"`` of a component (or ``"shaft"``, one of the graph's own)."""
        owner, rest = split_outermost(label)
        found = None
        if owner in self.components and rest:
            found = next((p for p in self.components[owner].ports if p.name == rest), None)
        elif not rest:
            found = next((p for p in self.ports if p.name == label), None)
        if found is None:
            raise ModelError(f"expected a port named {shown(label)}; there is none", names=[label])
        return found

    def port_element(self, name: str) -> str:
        """The element an own port ``name`` joins (through inner components' ports)."""
        port = self.port(name)
        return self.port_elements.get(port.at, port.at)

    def element_at(self, end: str) -> str:
        """The flat element a bond end names: the one a component's port joins, else ``end`` itself."""
        return self.port_elements.get(end, end)

    def open_ports(self) -> tuple[str, ...]:
        """The ports of used components that no bond joins and no own port passes up."""
        passed = {p.at for p in self.ports}
        return tuple(label for label in self.port_elements if label not in self.joined and label not in passed)

    def join_problems(self, tail: str, head: str, domain_of: Callable[[str], str | None]) -> list[str]:
        """Why a bond ``tail -> head`` may not join the ports (or elements) it names.

        ``domain_of`` gives the domain declared at an end that is no port (a
        plain element's own, None for a two-port, which joins two domains).
        """
        problems: list[str] = []
        if not self.components:
            return problems
        where = f"bond {tail!r} -> {head!r}"
        for end in (tail, head):
            owner = self.components.get(outermost(end))
            if owner is None:
                continue
            if end == owner.name or split_outermost(end)[1] not in {p.name for p in owner.ports}:
                ports = ", ".join(p.name for p in owner.ports) or "none"
                problems.append(
                    f"{where}: {end!r} is not a port of component {owner.name!r} ({owner.model.name}); "
                    f"a bond reaches into a component only at a port: expected one of {ports}"
                )
                continue
            used = self.joined.get(end)
            if used is not None:
                problems.append(f"{where}: port {end!r} is already joined by bond {used}; a port takes one bond")
            power = self.port(end).power
            if (power == "in" and end != head) or (power == "out" and end != tail):
                way = "into" if power == "in" else "out of"
                problems.append(
                    f"{where}: port {end!r} takes power {power} (the half-arrow points {way} component "
                    f"{owner.name!r}); write the bond the other way round"
                )
        domains = [(end, self.port(end).domain if end in self.port_elements else domain_of(end))
                   for end in (tail, head)]
        at_port = any(end in self.port_elements for end in (tail, head))
        if at_port and all(domain is not None for _, domain in domains) and domains[0][1] != domains[1][1]:
            (a, da), (b, db) = domains
            problems.append(f"{where}: joins {a!r} ({da}) to {b!r} ({db}); expected two ends of one domain")
        return problems

    def note_bond(self, number: int, labels: tuple[str, str], ends: tuple[str, str]) -> None:
        """Record bond ``number``, written between ``labels``, that joins the elements ``ends``."""
        if labels != ends:
            self.port_ends[number] = labels
            self.joined.update((label, number) for label in labels if label in self.port_elements)

    def use_problems(
        self, name: str, component: G, given: Mapping[str, object], *, taken: bool, model: str, size: int
    ) -> list[Problem]:
        """Why ``component`` may not be used as ``name`` (with the overrides ``given``) in a graph.

        ``taken``: the name is an element's, a component's or a parameter's
        of the graph ``model``, which has ``size`` elements.
        """
        where = f"component {name!r} ({component.name})"
        problems: list[Problem] = []
        if taken:
            problems.append(Problem("name", f"{where}: the name is already used in model {model!r}"))
        if not component.ports:
            problems.append(Problem(
                "component", f"{where}: expected a bond graph with ports (see expose), found one with none"
            ))
        unknown = unknown_overrides(component, given)
        if unknown:
            known = ", ".join(component.parameters) or "none"
            problems.append(Problem(
                "parameters",
                f"{where}: parameters {', '.join(map(repr, unknown))} are not parameters of the component; "
                f"expected some of {known}",
            ))
        for key, value in given.items():
            problem = value_problem(value, f"{where} parameter {key!r}") if key not in unknown else None
            if problem:
                problems.append(problem._replace(field="parameters", key=key))
        if component.depth + 1 > MAX_COMPONENT_DEPTH:
            problems.append(Problem(
                "component", f"{where}: components nest deeper than {MAX_COMPONENT_DEPTH} levels"
            ))
        if size + len(component) > MAX_FLAT_ELEMENTS:
            problems.append(Problem(
                "component",
                f"{where}: the model would have {size + len(component)} elements once flattened; "
                f"expected at most {MAX_FLAT_ELEMENTS}",
            ))
        return problems

    def use(self, use: Component[G], made: Copy, inner_bonds: Iterable[int]) -> None:
        """Record ``use``, copied as ``made`` with its bonds numbered ``inner_bonds`` in the graph."""
        self.inner_bonds.update(inner_bonds)
        self.port_elements.update(made.ports)
        self.components[use.name] = use

    def expose_problems(self, port: Port, model: str, is_element: Callable[[str], bool]) -> list[str]:
        """Why ``port`` may not be declared in the graph ``model`` (``is_element`` tells its element names)."""
        problems = port.problems()
        if problems:
            return problems
        name, at = port.name, port.at
        if any(p.name == name for p in self.ports):
            problems.append(f"port {name!r}: the name is already used by another port")
        if is_element(name) or name in self.components:
            problems.append(f"port {name!r}: the name is already used by an element or component")
        if not is_element(at) and at not in self.port_elements:
            inner = ", ".join(self.port_elements) or "none"
            problems.append(
                f"port {name!r}: at: expected an element of model {model!r} or a port of one of its "
                f"components ({inner}), found {at!r}"
            )
        elif not is_element(at):
            problems += [text for text in self.join_problems(at, at, lambda end: None) if "already joined" in text]
            inner_domain = self.port(at).domain
            if port.domain is not None and inner_domain is not None and port.domain != inner_domain:
                problems.append(f"port {name!r} ({port.domain}) passes up port {at!r} of domain {inner_domain}")
        elif "." in at:
            problems.append(f"port {name!r}: at {at!r} is inside a component: expected one of its ports")
        return problems

    def unjoined_uses(self) -> list[tuple[str, str]]:
        """The components none of whose ports is joined to the graph: ``(name, message)`` each."""
        open_ports = set(self.open_ports())
        found = []
        for use in self.components.values():
            labels = [qualified(use.name, p.name) for p in use.ports]
            if all(label in open_ports for label in labels):
                at = f" ({use.where})" if use.where else ""
                found.append((
                    use.name,
                    f"component {use.name!r} ({use.model.name}){at}: none of its ports "
                    f"{', '.join(p.name for p in use.ports)} is joined to the model; expected at least one bond",
                ))
        return found
