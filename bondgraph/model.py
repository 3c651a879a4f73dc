"""The bond graph itself: elements and bonds on a networkx directed graph."""

from __future__ import annotations

import os
import re
from collections import Counter
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, replace
from operator import attrgetter
from pathlib import Path
from types import MappingProxyType
from typing import Any

import networkx as nx
import numpy as np

from .bulk import Columns, checked_columns, paused_collector
from .checks import check_instance, check_names, describe, is_hierarchical_name, name_problem, refusal, shown
from .compose import Component, Hierarchy, Port, copy_component
from .element_checks import (
    CHANGEABLE,
    Problem,
    element_problems,
    made_element,
    output_problem,
    parameter_name_problem,
    plain,
    refused,
    value_problem,
)
from .elements import KINDS, Element, FrozenMap, kind_of
from .errors import ModelError
from .variables import split_name

__all__ = ["Bond", "AuxState", "BondGraph"]


@dataclass(frozen=True, slots=True)
class Bond:
    """A bond, numbered from 1 in the order it was connected.

    The half-arrow points from ``tail`` to ``head``: positive power flows
    that way.
    """

    number: int
    tail: str
    head: str

    def other(self, name: str) -> str:
        """The element at the other end from ``name``."""
        return self.head if name == self.tail else self.tail

    def points_at(self, name: str) -> bool:
        """True when the half-arrow points at ``name``."""
        return self.head == name

    def __str__(self) -> str:
        return f"bond {self.number} ({self.tail} -> {self.head})"


@dataclass(frozen=True)
class AuxState:
    """A state that is not a storage variable: ``d(name)/dt`` = a bond's flow or effort.

    Attributes
    ----------
    name : str
        The state's name (``theta``).
    bond : tuple of str
        The bond as ``(tail, head)``.
    var : str
        ``"f"`` (the usual case: an angle from an angular velocity) or ``"e"``.
    """

    name: str
    bond: tuple[str, str]
    var: str = "f"


#: The longest model name, in characters. A name is a title: every export keeps it whole (in the
#: Python module, the C name table, the FMU's model description), and the identifiers and file names
#: made from it are shortened on their own (see :func:`bondgraph.export.names.model_identifier`).
MAX_MODEL_NAME_CHARS = 256

# What no export can carry: the C0 controls (TAB, LF and CR apart), DEL, the C1 controls (U+0085,
# YAML's "\N", among them), lone surrogates and the 66 non-characters of Unicode.
_NON_CHARACTERS = "\ufdd0-\ufdef" + "".join(chr(plane + 0xFFFE) + chr(plane + 0xFFFF)
                                             for plane in range(0, 0x110000, 0x10000))
_NEVER = "\x00-\x08\x0b\x0c\x0e-\x1f\x7f-\x9f\ud800-\udfff" + _NON_CHARACTERS
_REFUSED_IN_TEXT = re.compile(f"[{_NEVER}]")
_REFUSED_IN_NAME = re.compile(f"[{_NEVER}\t\n\r\u2028\u2029]")


def _character(char: str) -> str:
    """One character as a message names it: ``U+0085 (a C1 control character)``."""
    code = ord(char)
    kind = (
        "NUL" if code == 0
        else "a tab" if char == "\t"
        else "a line break" if char in "\n\r"
        else "a C0 control character" if code < 0x20
        else "DEL" if code == 0x7F
        else "a C1 control character" if code < 0xA0
        else "a line separator" if code == 0x2028
        else "a paragraph separator" if code == 0x2029
        else "a lone surrogate" if 0xD800 <= code <= 0xDFFF
        else "a non-character"
    )
    return f"U+{code:04X} ({kind})"


def model_text_problem(text: str, what: str, *, one_line: bool) -> str | None:
    r"""Why ``text`` cannot be the model's name (``one_line``) or description; None if it can.

    Every export carries both: as a C string and a C comment, a Python string,
    an XML attribute and a Modelica string. None of them can hold NUL, the C0
    and C1 control characters, DEL, a lone surrogate or a non-character
    (U+FFFE, U+FFFF, ...); a description may hold TAB and line breaks, a name
    neither (nor U+2028 or U+2029), and a name is at most
    :data:`MAX_MODEL_NAME_CHARS` characters.

    Examples
    --------
    >>> model_text_problem("RLC circuit \\ 2", "model name", one_line=True) is None
    True
    >>> print(model_text_problem("RLC\ncircuit", "model name", one_line=True))
    model name 'RLC\ncircuit': expected one line of printable text, found U+000A (a line break) at character 4
    >>> print(model_text_problem("two\nlines\x85", "model description", one_line=False))
    model description 'two\nlines\x85': expected printable text (TAB and line breaks are kept),
    found U+0085 (a C1 control character) at character 10
    """
    found = (_REFUSED_IN_NAME if one_line else _REFUSED_IN_TEXT).search(text)
    quoted = shown(text)
    if found is not None:
        expected = "one line of printable text" if one_line else "printable text (TAB and line breaks are kept)"
        return (f"{what} {quoted}: expected {expected}, found {_character(found.group())} "
                f"at character {found.start() + 1}")
    if one_line and len(text) > MAX_MODEL_NAME_CHARS:
        return f"{what} {quoted}: expected at most {MAX_MODEL_NAME_CHARS} characters, found {len(text)}"
    return None


def _text_problems(*given: tuple[str, object]) -> list[Problem]:
    """Each of ``given`` (what it is, its value) must be a string: a name or a bond end."""
    return [Problem(label, f"{label}: expected a name (a string), found {describe(value)}", True)
            for label, value in given if not isinstance(value, str)]


class BondGraph:
    """A bond graph: named elements joined by bonds with half-arrows.

    Build it with :meth:`add` and :meth:`connect`, or read it from a model
    file with :func:`bondgraph.load`. Elements and bonds keep the order in
    which they were added; bonds are numbered from 1 in that order.

    Parameters
    ----------
    name : str
        The model's name.
    description : str
        Free text.
    parameters : mapping, optional
        Parameters shared by all elements: name -> number, or None to keep
        it symbolic.

    Examples
    --------
    A series RLC circuit, every element on one 1-junction:

    >>> from bondgraph import BondGraph
    >>> bg = BondGraph("rlc")
    >>> bg.add("V", "Se", input="u_V").add("J", "1")
    BondGraph('rlc', 2 elements, 0 bonds)
    >>> _ = bg.add("R1", "R", value=2.0).add("L1", "I", value=0.5).add("C1", "C", value=0.1)
    >>> for other in ("R1", "L1", "C1"):
    ...     _ = bg.connect("J", other)
    >>> _ = bg.connect("V", "J")
    >>> [str(b) for b in bg.bonds][:2]
    ['bond 1 (J -> R1)', 'bond 2 (J -> L1)']
    """

    def __init__(
        self,
        name: str = "model",
        *,
        description: str = "",
        parameters: Mapping[str, float | str | None] | None = None,
    ) -> None:
        problems = _text_problems(("model name", name))
        if not isinstance(description, str):
            problems.append(Problem("description", f"model description: expected text, found {describe(description)}",
                                    True))
        for text, what in ((name, "model name"), (description, "model description")):
            problem = model_text_problem(text, what, one_line=what == "model name") if isinstance(text, str) else None
            if problem:
                problems.append(Problem(what, problem))
        if parameters is not None and not isinstance(parameters, Mapping):
            problems.append(Problem(
                "parameters",
                f"model parameters: expected a mapping of names to numbers, expressions or None, found "
                f"{describe(parameters)}",
                True,
            ))
        if problems:
            raise refused(problems)
        self.name = name
        self.description = description
        # The one storage state: the networkx graph (its bonds in number order as the graph attribute
        # "bonds"), or the columns of from_arrays, of which the graph is made when something needs it.
        self._state: nx.DiGraph | Columns = _networkx_graph((), [])
        self._parameters: dict[str, float | str | None] = {}
        self._aux: list[AuxState] = []
        self._outputs: list[str] = []
        self._hierarchy: Hierarchy[BondGraph] = Hierarchy()  # the components used, the ports (see compose)
        self._origins: dict[str, str] = {}  # element -> "file line N" where it is defined
        self.source: str | None = None  # how a model file names this graph as a component
        self._files: tuple[Path, ...] = ()  # the files this graph itself was read from (see files)
        self._frozen = False
        self._shared = False  # a snapshot shares the networkx graph until the next change
        self._read: dict[str, Any] = {}  # what was read of the state (elements, bonds, end positions), until a change
        self._valid = False  # validate() found no problem since the last change
        for key, value in (parameters or {}).items():
            self.set_parameter(key, value)

    @classmethod
    def from_arrays(
        cls,
        names: Sequence[str],
        kinds: Sequence[str | int],
        tails: Sequence[str | int],
        heads: Sequence[str | int],
        *,
        values: Sequence[float | str | None] | np.ndarray | None = None,
        inputs: Sequence[str | None] | None = None,
        name: str = "model",
        description: str = "",
        parameters: Mapping[str, float | str | None] | None = None,
    ) -> BondGraph:
        """A bond graph from columns: the fast way to build a large generated model.

        The result is the graph that :meth:`add` (for each element, in order)
        and :meth:`connect` (for each bond, in order) would build, but every
        entry is checked in one pass and the graph is made in bulk. Elements
        given this way have a kind, a value and an input; give laws, local
        parameters or domains with :meth:`with_element` afterwards, or build
        those elements with :meth:`add`.

        Parameters
        ----------
        names : sequence of str
            Element names, unique.
        kinds : sequence of str
            One kind per element (``"Se"``, ``"1"``, ``"I"`` ...).
        tails, heads : sequence of str or int
            One entry per bond: the element the half-arrow leaves and the one
            it points at, by name or by position in ``names``.
        values : sequence or numpy array, optional
            One per element: a number, a parameter name or expression, or
            None. In a float array, NaN stands for no value (a junction's).
        inputs : sequence of str or None, optional
            One per element: the input that drives a source, or None.
        name, description, parameters
            As for :class:`BondGraph`.

        Raises
        ------
        ModelError
            Listing the problems found (up to 20), each named by position and
            element or bond; no graph is made.

        Examples
        --------
        >>> from bondgraph import BondGraph
        >>> bg = BondGraph.from_arrays(
        ...     ["V", "J", "R1", "L1"], ["Se", "1", "R", "I"], [0, 1, 1], [1, 2, 3],
        ...     values=[None, None, 2.0, 0.5], inputs=["u", None, None, None], name="rl")
        >>> bg
        BondGraph('rl', 4 elements, 3 bonds)
        >>> [str(b) for b in bg.bonds]
        ['bond 1 (V -> J)', 'bond 2 (J -> R1)', 'bond 3 (J -> L1)']
        """
        bg = cls(name, description=description, parameters=parameters)
        bg._state, bg._valid = checked_columns(names, kinds, tails, heads, values=values, inputs=inputs)
        return bg

    @property
    def _graph(self) -> nx.DiGraph:
        """The networkx graph; a graph held as columns becomes its networkx graph here, once.

        The numeric path (causality, the junction structure, sparse A, B)
        reads only the elements and the bonds' end positions, which the
        columns are. A networkx graph costs about two kilobytes per storage
        and most of a large model's build time, and the bond records another
        0.3, so they are made only when something asks for them (a lookup by
        name, a change, a drawing).
        """
        state = self._state
        if isinstance(state, Columns):
            with paused_collector():  # millions of small objects, none in a reference cycle
                state = self._state = _networkx_graph(state.elements, self.bonds)
        return state

    @property
    def _bonds(self) -> list[Bond]:
        """The bonds in number order, as the networkx graph keeps them (to append to)."""
        bonds: list[Bond] = self._graph.graph["bonds"]
        return bonds

    def _refuse_if_frozen(self) -> None:
        """Raise on a snapshot: what a result was derived from never changes."""
        if self._frozen:
            raise ModelError(
                f"model {self.name!r} is a frozen snapshot (the model a result was derived from); "
                "expected a change to a BondGraph you built, found one to a snapshot: use .copy()"
            )

    def _changing(self) -> None:
        """Called before every change: refuse it on a snapshot, else stop sharing."""
        self._refuse_if_frozen()
        graph = self._graph  # a graph held as columns becomes its networkx graph: the change goes through it
        self._read = {}
        self._valid = False
        if self._shared:
            self._state = _copied(graph)
            self._shared = False

    def snapshot(self) -> BondGraph:
        """A frozen copy: results keep it, so later changes to this graph do not reach them.

        Taking a snapshot costs O(1); the first change after it copies the graph.

        Examples
        --------
        >>> bg = BondGraph("m").add("V", "Se")
        >>> frozen = bg.snapshot()
        >>> _ = bg.add("R", "R", value=1.0)
        >>> len(bg), len(frozen)
        (2, 1)
        """
        if self._frozen:
            return self
        clone = self._clone()
        clone._state = self._state  # columns never change; a networkx graph is copied here at the next change
        clone._read, clone._valid, clone._frozen = self._read, self._valid, True
        self._shared = not isinstance(self._state, Columns)
        return clone

    def _same_bonds(self, other: BondGraph) -> bool:
        """The bonds are the same (of two graphs with the same elements); compared as positions when in columns."""
        mine, theirs = self._state, other._state
        if isinstance(mine, Columns) and isinstance(theirs, Columns):
            return mine is theirs or (np.array_equal(mine.tails, theirs.tails)
                                      and np.array_equal(mine.heads, theirs.heads))
        return self.bonds == other.bonds

    @property
    def frozen(self) -> bool:
        """True for a snapshot, which cannot be changed."""
        return self._frozen

    def same_as(self, other: BondGraph) -> bool:
        """True when ``other`` has the same elements, bonds, parameters, states and outputs."""
        check_instance(other, "same_as", BondGraph, "a BondGraph", field="other")
        return other is self or (
            self.name == other.name
            and self.description == other.description
            and self.elements == other.elements
            and self._same_bonds(other)
            and self._parameters == other._parameters
            and self._aux == other._aux
            and self._outputs == other._outputs
            and self._hierarchy.same_as(other._hierarchy)
        )

    # -- building -----------------------------------------------------------
    def set_parameter(self, name: str, value: float | str | None) -> BondGraph:
        """Set a parameter (a number, an expression text, or None: symbolic) and return the graph.

        ``name`` is a shared parameter (``k``, or a component's ``motor.K``),
        or an element's own constant (``A.K`` for the key ``K`` of element
        A's ``params``), which is then changed in that element only.
        """
        self._changing()
        local = self.constant(name)
        if local is not None:
            element, key = local
            problem = value_problem(value, f"element {element.name!r} parameter {key!r}")
            if problem:
                raise refused([problem])
            params = FrozenMap({**element.params, key: plain(value)})
            self._graph.nodes[element.name]["element"] = replace(element, params=params)
            return self
        inherited = is_hierarchical_name(name) and name in self._parameters  # a component's (motor.K)
        text = None if inherited else parameter_name_problem(name, "parameter")
        problems = [Problem("name", text, not isinstance(name, str))] if text else []
        if isinstance(name, str) and name in self._hierarchy.components:
            problems.append(Problem("name", f"parameter {name!r}: the name is already used by a component"))
        problem = value_problem(value, f"parameter {shown(name)}")
        if problem:
            problems.append(problem._replace(field="value"))
        if problems:
            raise refused(problems)
        self._parameters[name] = plain(value)  # type: ignore[assignment]
        return self

    def add(
        self,
        name: str,
        kind: str | int,
        *,
        value: float | str | None = None,
        input: str | None = None,
        law: str | None = None,
        conductance_law: str | None = None,
        modulus: str | float | None = None,
        params: Mapping[str, float | str] | None = None,
        monotone: bool = False,
        domain: str | None = None,
    ) -> BondGraph:
        """Add an element and return the graph (so calls can be chained).

        Parameters
        ----------
        name : str
            Unique name: a letter, then letters, digits or ``_``.
        kind : str
            One of ``Se Sf MSe MSf C I R TF GY MTF MGY 0 1 De Df``.
        value : float or str, optional
            The element's parameter (C, I, R, TF, GY) or a source's constant
            value or signal expression; a string names a parameter or gives an
            expression. Whether a number suits the kind (a capacitance is
            positive, a resistance not negative, a modulus not zero) is checked
            when the equations are evaluated, where a parameter's value is
            known too.
        input : str, optional
            For a source: the input symbol that drives it. A source with
            neither value nor input is driven by an input named after it.
        law, conductance_law : str, optional
            A nonlinear constitutive law (see :class:`~bondgraph.elements.Element`).
        modulus : str or float, optional
            For MTF/MGY: the modulus expression.
        params : mapping, optional
            The element's own constants, read by their keys in its value and
            laws: each number is the symbol ``name.key`` (``A.K``), which is
            how equations, studies and :meth:`set_parameter` name it. A key
            hides a shared parameter of its name inside the element; ``e``,
            ``f``, ``p`` and ``q`` are refused (``A.e`` ... are variables).
        monotone : bool, optional
            Declare the law (or conductance law) strictly monotone, so that it
            can be evaluated the other way where sympy cannot show it is; the
            declaration is checked at sample points.
        domain : str, optional
            The physical domain (``"electrical"``, ``"translational"``,
            ``"rotational"``, ``"hydraulic"``, ``"thermal"``, ``"magnetic"``):
            plots give its variables their units.

        Raises
        ------
        ModelError
            For an unknown kind, a bad or duplicate name, or a bad value, with
            the words the model file uses (see :mod:`bondgraph.element_checks`);
            a :class:`~bondgraph.errors.ModelTypeError` (also a TypeError) when
            a field is of the wrong type.
        """
        self._changing()
        fields = {"name": name, "value": value, "input": input, "law": law, "conductance_law": conductance_law,
                  "modulus": modulus, "params": params, "monotone": monotone, "domain": domain}
        problems = element_problems(kind, fields)
        if isinstance(name, str) and name in self._graph:
            problems.append(Problem("name", f"element {name!r}: the name is already used by another element"))
        elif isinstance(name, str) and name in self._hierarchy.components:
            problems.append(Problem("name", f"element {name!r}: the name is already used by a component"))
        if problems:
            raise refused(problems)
        spec = kind_of(kind)
        assert spec is not None
        element = made_element(spec, fields)
        self._graph.add_node(element.name, element=element)
        return self

    def connect(self, tail: str, head: str) -> Bond:
        """Join two elements by a bond whose half-arrow points at ``head``.

        Returns
        -------
        Bond
            The new bond, numbered after the ones before it.

        Raises
        ------
        ModelError
            For an unknown element, a bond from an element to itself, or a
            second bond between the same two elements.
        """
        self._changing()
        wrong = _text_problems(("bond tail", tail), ("bond head", head))
        if wrong:
            raise refused(wrong)
        labels = (tail, head)
        problems = self._hierarchy.join_problems(tail, head, self._domain_of)
        if problems:
            raise ModelError.collected(problems)
        tail, head = map(self._hierarchy.element_at, labels)
        for end in (tail, head):
            if end not in self._graph:
                problems.append(f"bond {labels[0]!r} -> {labels[1]!r}: unknown element {end!r}")
        if tail == head:
            problems.append(f"bond {tail!r} -> {head!r}: a bond must join two different elements")
        elif self._graph.has_edge(tail, head) or self._graph.has_edge(head, tail):
            problems.append(
                f"bond {tail!r} -> {head!r}: {tail!r} and {head!r} are already bonded; "
                "to join them twice, insert a 0- or 1-junction"
            )
        if problems:
            raise ModelError.collected(problems)
        bond = Bond(len(self._bonds) + 1, tail, head)
        self._bonds.append(bond)
        self._graph.add_edge(tail, head, bond=bond)
        self._hierarchy.note_bond(bond.number, labels, (tail, head))
        return bond

    def _domain_of(self, end: str) -> str | None:
        """The domain declared by element ``end`` (None for a TF or GY, which joins two domains, or no element)."""
        if end in self._graph and not self.element(end).spec.is_two_port:
            return self.element(end).domain
        return None

    # -- components ---------------------------------------------------------
    def add_component(
        self,
        name: str,
        component: BondGraph,
        *,
        parameters: Mapping[str, float | str | None] | None = None,
        source: str | None = None,
        where: str | None = None,
    ) -> BondGraph:
        """Use ``component`` (a bond graph with ports) as a part of this one, under ``name``.

        Its elements, parameters and auxiliary states are copied in under
        hierarchical names (``motor.La``, ``motor.K``); bonds reach it at its
        ports (``connect("E", "motor.v")``).

        Parameters
        ----------
        name : str
            The name of this use: a letter, then letters, digits or ``_``.
        component : BondGraph
            A graph with :attr:`ports` (see :meth:`expose`), from Python,
            :func:`bondgraph.load` or :func:`bondgraph.library.component`.
        parameters : mapping, optional
            Values for some of the component's parameters: a number, None
            (symbolic) or an expression in this graph's names (``"Kt"``).
            Later, ``set_parameter("motor.K", ...)`` changes one as well.
        source : str, optional
            How a model file names the component (a library name or a path
            relative to the file); :func:`bondgraph.dump` writes it. Default:
            the component's own :attr:`source`. It is text only: the files
            the component was read from are its :attr:`files`, which become
            this graph's too.
        where : str, optional
            The file and line of this use, named in messages.

        Raises
        ------
        ModelError
            For a name already used, a graph without ports, an override of a
            parameter the component does not have, or a model beyond the
            limits of depth (:data:`~bondgraph.compose.MAX_COMPONENT_DEPTH`)
            and size (:data:`~bondgraph.compose.MAX_FLAT_ELEMENTS`).

        Examples
        --------
        A spring as a component, and a mass pulling on it:

        >>> from bondgraph import BondGraph
        >>> spring = BondGraph("spring", parameters={"k": 100.0}).add("J", "0").add("C", "C", value="1/k")
        >>> _ = spring.connect("J", "C"); _ = spring.expose("end", "J", domain="translational", power="in")
        >>> bg = BondGraph("oscillator").add("J", "1").add("m", "I", value=2.0)
        >>> _ = bg.connect("J", "m")
        >>> _ = bg.add_component("k1", spring, parameters={"k": 50.0}).connect("J", "k1.end")
        >>> [e.name for e in bg.elements], dict(bg.parameters)
        (['J', 'm', 'k1.J', 'k1.C'], {'k1.k': 50.0})
        """
        self._changing()
        given = dict(parameters or {}) if parameters is None or isinstance(parameters, Mapping) else None
        text = name_problem(name, "component")
        problems = [Problem("name", text, not isinstance(name, str))] if text else []
        if not isinstance(component, BondGraph):
            raise refusal(f"component {shown(name)}", "a BondGraph with ports", component, error=ModelError,
                          argument="component", wrong=True)
        if given is None:
            raise refusal(f"component {shown(name)}: parameters",
                          "a mapping of the component's parameters to numbers or expressions", parameters,
                          error=ModelError, argument="parameters", wrong=True)
        if source is not None and not isinstance(source, str):
            problems.append(Problem("source", f"component {shown(name)}: source: expected text, found {shown(source)}",
                                    True))
        if not problems:
            taken = name in self._graph or name in self._hierarchy.components or name in self._parameters
            problems += self._hierarchy.use_problems(name, component, given, taken=taken, model=self.name,
                                                     size=len(self))
        if problems:
            raise refused(problems)
        made = copy_component(name, component, given)
        for element in made.elements:
            self._graph.add_node(element.name, element=element)
        self._parameters.update(made.parameters)
        first = len(self._bonds) + 1
        for tail, head in made.bonds:  # the component's own bonds, checked when it was built
            bond = Bond(len(self._bonds) + 1, tail, head)
            self._bonds.append(bond)
            self._graph.add_edge(tail, head, bond=bond)
        self._aux += [AuxState(*aux) for aux in made.aux]
        self._origins.update(made.origins)
        use = Component(
            name, component.snapshot(), FrozenMap(given), source if source is not None else component.source, where
        )
        self._hierarchy.use(use, made, range(first, len(self._bonds) + 1))
        return self

    def expose(
        self, name: str, at: str, *, domain: str | None = None, power: str | None = None
    ) -> BondGraph:
        """Declare a power port ``name`` at element ``at``: this graph can then be a component.

        Parameters
        ----------
        name : str
            The port's name; a model using this graph as ``motor`` bonds to
            ``motor.<name>``.
        at : str
            A junction, a TF or GY whose other bond is inside, or a port of
            an inner component (``"gear.in"``: the port passes up).
        domain : str, optional
            ``electrical``, ``rotational``, ``translational``, ``hydraulic``,
            ``thermal`` or ``magnetic``.
        power : str, optional
            ``"in"`` (outside bonds point into this graph here) or ``"out"``.

        Examples
        --------
        >>> from bondgraph import BondGraph
        >>> load = BondGraph("load").add("J", "1").add("m", "I", value=1.0)
        >>> _ = load.connect("J", "m")
        >>> load.expose("rod", "J", domain="translational", power="in").ports
        (Port(name='rod', at='J', domain='translational', power='in'),)
        """
        self._changing()
        port = Port(name, at, domain, power)
        problems = self._hierarchy.expose_problems(port, self.name, self._graph.__contains__)
        if problems:
            raise ModelError.collected(problems)
        self._hierarchy.ports.append(port)
        return self

    @property
    def ports(self) -> tuple[Port, ...]:
        """The power ports of this graph (see :meth:`expose`)."""
        return tuple(self._hierarchy.ports)

    @property
    def components(self) -> tuple[Component[BondGraph], ...]:
        """The components this graph uses, in the order they were added."""
        return tuple(self._hierarchy.components.values())

    @property
    def origins(self) -> Mapping[str, str]:
        """Where each element read from a file is defined: name -> ``"file line N"``."""
        return MappingProxyType(self._origins)

    @property
    def port_ends(self) -> Mapping[int, tuple[str, str]]:
        """The bonds that join ports: bond number -> its ends as written (``("E", "motor.v")``)."""
        return MappingProxyType(self._hierarchy.port_ends)

    @property
    def ports_inside(self) -> Mapping[str, str]:
        """Every port of the components used: label (``"motor.shaft"``) -> the element it joins."""
        return MappingProxyType(self._hierarchy.port_elements)

    @property
    def inner_bonds(self) -> frozenset[int]:
        """The numbers of the bonds copied from components."""
        return frozenset(self._hierarchy.inner_bonds)

    @property
    def depth(self) -> int:
        """How deep components nest in this graph: 0 for a flat one."""
        return self._hierarchy.depth

    def note_origin(self, name: str, where: str) -> None:
        """Record where element ``name`` is defined (``"model.yaml line 7"``), for messages."""
        self._origins[name] = where

    @property
    def files(self) -> tuple[Path, ...]:
        """The files this graph was read from: its model file, then every component file, resolved.

        Absolute paths with symbolic links resolved, each once: the file
        :func:`bondgraph.load` read, then the files of the components it
        uses, nested ones too (a library component's file as well).
        :func:`bondgraph.export_code` and the ``bondgraph`` command never write
        over any of them. A graph built in Python has none of its own; it
        has those of the components it uses that were read from files
        (:meth:`add_component` takes them from the component graph, not from
        its ``source`` text, which only says how a model file names it).
        Snapshots and copies keep them.

        Examples
        --------
        >>> import bondgraph as bgt
        >>> bgt.load_model("rlc_series").files[0].name
        'rlc_series.yaml'
        >>> bgt.BondGraph("built").files
        ()
        """
        return tuple(dict.fromkeys([*self._files, *self._hierarchy.files()]))

    def note_file(self, path: str | os.PathLike[str]) -> None:
        """Record that this graph was read from file ``path`` (see :attr:`files`); the loader calls it."""
        self._refuse_if_frozen()
        real = Path(os.path.realpath(path))
        if real not in self._files:
            self._files += (real,)

    def port(self, label: str) -> Port:
        """The port ``"motor.shaft"`` of a component (or ``"shaft"``, one of this graph's own)."""
        if not isinstance(label, str):
            raise refusal("port", "a port name (text)", label, error=ModelError, argument="label", wrong=True)
        return self._hierarchy.port(label)

    def port_element(self, name: str) -> str:
        """The element an own port ``name`` joins (through inner components' ports)."""
        self.port(name)  # refuses a label that is not text
        return self._hierarchy.port_element(name)

    def port_bond(self, label: str) -> Bond | None:
        """The bond joined at port ``label`` (``"gear.out"``), or None if it is open."""
        number = self._hierarchy.joined.get(label) if isinstance(label, str) else None
        return None if number is None else self.bonds[number - 1]

    def open_ports(self) -> tuple[str, ...]:
        """The ports of used components that no bond joins and no own port passes up."""
        return self._hierarchy.open_ports()

    def add_aux_state(self, name: str, bond: tuple[str, str], var: str = "f") -> BondGraph:
        """Add a state ``name`` whose rate is the flow (or effort) on ``bond``.

        Examples
        --------
        The load angle of a shaft as the integral of its speed:

        >>> bg = BondGraph().add("T", "Se").add("J", "1").add("Jl", "I", value=2.0)
        >>> _ = bg.connect("T", "J"); _ = bg.connect("J", "Jl")
        >>> bg.add_aux_state("theta", ("J", "Jl")).aux_states[0].name
        'theta'
        """
        self._changing()
        text = parameter_name_problem(name, "auxiliary state")
        problems = [Problem("name", text, not isinstance(name, str))] if text else []
        where = f"auxiliary state {shown(name)}"
        if not isinstance(var, str) or var not in ("e", "f"):
            problems.append(Problem("var", f"{where}: var must be 'e' or 'f', found {shown(var)}",
                                    not isinstance(var, str)))
        if (isinstance(bond, (str, bytes)) or not isinstance(bond, (tuple, list)) or len(bond) != 2
                or not all(isinstance(end, str) for end in bond)):
            problems.append(Problem(
                "bond", f"{where}: expected a bond as [tail, head] (two element names), found {describe(bond)}",
                not isinstance(bond, (tuple, list)) or not all(isinstance(end, str) for end in bond),
            ))
            raise refused(problems)
        if not self._graph.has_edge(*bond):
            problems.append(Problem("bond", f"{where}: expected an existing bond [tail, head], found {list(bond)!r}"))
        if name in self._graph or any(a.name == name for a in self._aux):
            problems.append(Problem("name", f"{where}: the name is already used"))
        if problems:
            raise refused(problems)
        self._aux.append(AuxState(name, (bond[0], bond[1]), var))
        return self

    def set_outputs(self, outputs: Iterable[str]) -> BondGraph:
        """Set the default outputs: ``X.e``, ``X.f``, states, auxiliary states or expressions of them.

        A sequence of text (a list, a tuple, an array of text), each an output
        name or an expression (see :func:`bondgraph.expr.parse_expression`);
        the names an expression uses are checked when the equations are
        derived, when the model has all its elements.
        """
        self._changing()
        names = list(check_names(outputs, "outputs", expected="a sequence of output names (strings)"))
        problems = [Problem("outputs", text) for text in map(output_problem, names) if text]
        if problems:
            raise refused(problems)
        self._outputs = names
        return self

    # -- reading ------------------------------------------------------------
    @property
    def elements(self) -> tuple[Element, ...]:
        """The elements, in insertion order."""
        found: tuple[Element, ...] | None = self._read.get("elements")
        if found is None:
            state = self._state
            found = self._read["elements"] = (
                state.elements if isinstance(state, Columns)
                else tuple(element for _, element in state.nodes(data="element"))
            )
        return found

    @property
    def bonds(self) -> tuple[Bond, ...]:
        """The bonds, in number order."""
        found: tuple[Bond, ...] | None = self._read.get("bonds")
        if found is None:
            state = self._state
            found = self._read["bonds"] = (
                _bonds_at(state) if isinstance(state, Columns) else tuple(state.graph["bonds"])
            )
        return found

    def end_positions(self) -> tuple[np.ndarray, np.ndarray]:
        """Each bond's tail and head as positions in :attr:`elements`: two read-only integer arrays.

        Bond ``k`` (numbered from 1) joins ``elements[tails[k - 1]]`` to
        ``elements[heads[k - 1]]``. This is the graph in the form array code
        wants (an incidence matrix, a sparse system); it is kept until the
        next change.

        Examples
        --------
        >>> bg = BondGraph().add("V", "Se").add("J", "1").add("R", "R", value=2.0)
        >>> _ = bg.connect("V", "J"), bg.connect("J", "R")
        >>> tails, heads = bg.end_positions()
        >>> tails.tolist(), heads.tolist()
        ([0, 1], [1, 2])
        """
        found: tuple[np.ndarray, np.ndarray] | None = self._read.get("positions")
        if found is None:
            state = self._state
            if isinstance(state, Columns):
                found = (state.tails, state.heads)
            else:
                index = {element.name: position for position, element in enumerate(self.elements)}
                bonds = self.bonds
                tails = np.fromiter((index[b.tail] for b in bonds), dtype=np.int64, count=len(bonds))
                heads = np.fromiter((index[b.head] for b in bonds), dtype=np.int64, count=len(bonds))
                tails.flags.writeable = heads.flags.writeable = False
                found = (tails, heads)
            self._read["positions"] = found
        return found

    @property
    def parameters(self) -> Mapping[str, float | str | None]:
        """The shared parameters (a read-only view: a snapshot's never changes)."""
        return MappingProxyType(self._parameters)

    @property
    def aux_states(self) -> tuple[AuxState, ...]:
        return tuple(self._aux)

    @property
    def outputs(self) -> tuple[str, ...]:
        return tuple(self._outputs)

    @property
    def graph(self) -> nx.DiGraph:
        """A frozen copy of the underlying networkx graph: elements as node data, bonds as edge data."""
        made = self._graph.copy()
        del made.graph["bonds"]  # the order of the bonds, which the bonds' numbers give
        return nx.freeze(made)

    def element(self, name: str) -> Element:
        """The element called ``name``."""
        node = self._graph.nodes.get(name) if isinstance(name, str) else None
        if node is not None:
            return node["element"]
        if not isinstance(name, str):
            raise refusal("element", "an element name (text)", name, error=ModelError, argument="name", wrong=True)
        raise ModelError(f"expected an element named {shown(name)}; there is none", element=name)

    def constant(self, name: str) -> tuple[Element, str] | None:
        """The element and key whose own constant ``name`` is (``"A.K"``: element A, key K), or None.

        See :meth:`~bondgraph.elements.Element.constant_name`.
        """
        owner, key = split_name(name) if isinstance(name, str) else ("", "")
        node = self._graph.nodes.get(owner)
        if node is None or key not in node["element"].params:
            return None
        return node["element"], key

    def bond(self, tail: str, head: str) -> Bond:
        """The bond from ``tail`` to ``head``."""
        wrong = _text_problems(("bond tail", tail), ("bond head", head))
        if wrong:
            raise refused(wrong)
        data = self._graph.get_edge_data(tail, head)
        if data is None:
            raise ModelError(f"expected a bond {tail!r} -> {head!r}; there is none")
        return data["bond"]

    def bonds_of(self, name: str) -> tuple[Bond, ...]:
        """The bonds at element ``name``, in number order."""
        self.element(name)  # refuses a name that is not an element
        found = [d["bond"] for *_, d in self._graph.in_edges(name, data=True)]
        found += [d["bond"] for *_, d in self._graph.out_edges(name, data=True)]
        return tuple(sorted(found, key=lambda b: b.number))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, BondGraph) and self.same_as(other)

    def __hash__(self) -> int:
        if not self._frozen:
            raise TypeError("a BondGraph that can change is not hashable; hash its .snapshot()")
        return hash((self.name, self.elements, self.bonds))

    def __contains__(self, name: object) -> bool:
        return name in self._graph

    def __iter__(self) -> Iterator[Element]:
        return iter(self.elements)

    def __len__(self) -> int:
        state = self._state  # a graph being built asks its length after every add: O(1) either way
        return len(state.elements) if isinstance(state, Columns) else state.number_of_nodes()

    def __repr__(self) -> str:
        state = self._state
        count = len(state.tails) if isinstance(state, Columns) else len(state.graph["bonds"])
        return f"BondGraph({self.name!r}, {len(self)} elements, {count} bonds)"

    def _repr_svg_(self) -> str:
        """The causal bond-graph drawing, for notebooks."""
        from .render import svg  # matplotlib only when a drawing is asked for

        return svg(self)

    def with_element(self, name: str, **changes: object) -> BondGraph:
        """A copy with element ``name`` changed (``value=...``, ``law=...``).

        The element that results is checked as :meth:`add` checks one, with
        the same words: a TF takes no law, a value and a law are not given
        together, a source given an input takes no value. To replace a field
        by another, give the old one as None (``value=None, law="f**3"``; a
        source driven by its own input, given a value, needs ``input=None``).
        An element keeps its name and kind (build another graph to change
        those).

        Examples
        --------
        >>> bg = BondGraph("m").add("R1", "R", value=2.0)
        >>> bg.with_element("R1", value=None, law="f**3").element("R1").law
        'f**3'
        >>> bg.with_element("R1", law="f**3")
        Traceback (most recent call last):
        ...
        bondgraph.errors.ModelError: element 'R1': give either a value or a law, not both
        """
        old = self.element(name)
        problems = [
            Problem(key, f"element {name!r}: cannot change {shown(key)}; expected some of {', '.join(CHANGEABLE)}")
            for key in changes if key not in CHANGEABLE
        ]
        fields: dict[str, object] = {"name": old.name, **{key: getattr(old, key) for key in CHANGEABLE}}
        fields.update((key, item) for key, item in changes.items() if key in CHANGEABLE)
        problems += element_problems(old.kind, fields, name_given=False)
        if problems:
            raise refused(problems)
        clone = self.copy()
        clone._changing()
        clone._graph.nodes[name]["element"] = made_element(old.spec, fields)
        return clone

    def copy(self) -> BondGraph:
        """An independent copy that can be changed (also of a snapshot)."""
        clone = self._clone()
        state = self._state  # columns never change: the copy makes its own networkx graph when it changes
        clone._state = state if isinstance(state, Columns) else _copied(state)
        return clone

    def _clone(self) -> BondGraph:
        """A new graph with copies of everything but the storage state, which the caller gives it."""
        clone = BondGraph(self.name, description=self.description)
        for key in ("_aux", "_outputs"):
            setattr(clone, key, list(getattr(self, key)))
        for key in ("_parameters", "_origins"):
            setattr(clone, key, dict(getattr(self, key)))
        clone._hierarchy = self._hierarchy.copy()
        clone.source = self.source
        clone._files = self._files
        return clone

    # -- validation ---------------------------------------------------------
    def problems(self) -> list[str]:
        """Every structural problem of the graph, as messages (empty if none)."""
        return [text for _, text in self.problems_by_name()]

    def problems_by_name(self) -> list[tuple[str, str]]:
        """Every structural problem of the graph, with the element or component it is about: ``(name, message)``.

        Examples
        --------
        >>> BondGraph("m").add("C1", "C", value=1.0).problems_by_name()
        [('C1', "element 'C1' (C): a 1-port needs exactly 1 bond, found 0")]
        """
        found = self._hierarchy.unjoined_uses()
        outs = Counter(map(attrgetter("tail"), self.bonds))
        ins = Counter(map(attrgetter("head"), self.bonds))
        ports = {kind: spec.ports for kind, spec in KINDS.items()}
        for element in self.elements:
            incoming = ins[element.name]
            outgoing = outs[element.name]
            count = ports[element.kind]
            if count is None:
                bad = incoming + outgoing < 2
            else:
                bad = incoming + outgoing != 1 if count == 1 else count == 2 and (incoming, outgoing) != (1, 1)
            if bad:
                found.append((element.name, _degree_problem(element, incoming, outgoing)))
        return found

    def validate(self) -> BondGraph:
        """Raise :class:`ModelError` listing every structural problem; return self if none."""
        if self._valid:
            return self
        found = self.problems()
        if found:
            raise ModelError.collected(found)
        self._valid = True
        return self


def _degree_problem(element: Element, incoming: int, outgoing: int) -> str:
    """Why ``element`` has the wrong number of bonds for its kind."""
    spec = element.spec
    where = f"element {element.name!r} ({element.kind})"
    total = incoming + outgoing
    if spec.is_junction:
        return f"{where}: a junction needs at least 2 bonds, found {total}"
    if spec.is_one_port:
        return f"{where}: a 1-port needs exactly 1 bond, found {total}"
    return (
        f"{where}: a two-port needs exactly one bond in and one bond out "
        f"(power through it), found {incoming} in and {outgoing} out"
    )


def _networkx_graph(elements: Iterable[Element], bonds: Sequence[Bond]) -> nx.DiGraph:
    """The graph :meth:`BondGraph.add` and :meth:`BondGraph.connect` would make, made in bulk.

    Elements are node data (``"element"``), bonds edge data (``"bond"``),
    and the graph attribute ``"bonds"`` lists the bonds in number order.
    """
    graph = nx.DiGraph(bonds=list(bonds))
    graph.add_nodes_from((element.name, {"element": element}) for element in elements)
    graph.add_edges_from((bond.tail, bond.head, {"bond": bond}) for bond in bonds)
    return graph


def _copied(graph: nx.DiGraph) -> nx.DiGraph:
    """A copy of a model's networkx graph that can change on its own (its list of bonds too)."""
    made = graph.copy()
    made.graph["bonds"] = list(graph.graph["bonds"])
    return made


def _bonds_at(columns: Columns) -> tuple[Bond, ...]:
    """Bond records numbered from 1, their ends named from the positions in the columns' elements."""
    names = [e.name for e in columns.elements]
    new, set_field = object.__new__, object.__setattr__
    bonds = []
    for number, tail, head in zip(range(1, len(columns.tails) + 1), columns.tails.tolist(), columns.heads.tolist()):
        bond = new(Bond)
        set_field(bond, "number", number)
        set_field(bond, "tail", names[tail])
        set_field(bond, "head", names[head])
        bonds.append(bond)
    return tuple(bonds)
