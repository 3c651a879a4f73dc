"""The table of element kinds: what every kind of bond-graph element is.

Elements are data, not classes. A kind is a row of :data:`KINDS`: its ports,
the fields a model may give it, its causality rule (and with it the code by
which SCAP propagates causality through it), the numbers its value may take,
the reference point of its stored energy, and its constitutive equations (a
:class:`Law`: the rule the ordered substitution evaluates and the rows it
writes into the sparse junction structure). The causality solver, both
derivations, the numeric checks of values, the port-Hamiltonian form, the
drawings and the model file read this table; nothing else says what a kind
means. An element of a model is an :class:`Element` record naming its kind.

A new kind with a new law on existing ports is one :class:`ElementKind`
given to :func:`register_kind`.

Examples
--------
>>> from bondgraph.elements import KINDS
>>> KINDS["C"].energy, KINDS["C"].coenergy, KINDS["C"].rule
('q', 'e', <CausalRule.STORAGE: 'storage'>)
>>> KINDS["MTF"].modulated, KINDS["TF"].is_two_port
(True, True)
>>> KINDS["0"].causal_code, KINDS["GY"].causal_code
(<CausalCode.SINGLE_FLOW: 1>, <CausalCode.TURN: 4>)
>>> KINDS["C"].admissible.expected, KINDS["R"].admissible.expected, KINDS["C"].energy_reference
('a positive value', 'a resistance of 0 or more', '0')
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from enum import Enum, IntEnum
from types import MappingProxyType
from typing import Any, NamedTuple, Protocol

import numpy as np

from .variables import EFFORT, FLOW, bond_name, qualified

__all__ = [
    "CausalCode",
    "CausalRule",
    "Element",
    "ElementKind",
    "FrozenMap",
    "KINDS",
    "Law",
    "LawContext",
    "BondEnd",
    "PortBatch",
    "SparseRows",
    "ValueRule",
    "Variable",
    "kind_of",
    "register_kind",
    "unregister_kind",
]


def opposite(var: str) -> str:
    """``"f"`` for ``"e"`` and back."""
    return FLOW if var == EFFORT else EFFORT


class CausalCode(IntEnum):
    """What an element does in SCAP's propagation when one of its bonds takes a causality.

    The causality solver keeps one code per element (a byte) and reads it
    from the element's :attr:`CausalRule.code`; ``FIXED`` it gives itself to
    a one-port whose causality is fixed (a source, a law that works one way).
    """

    NONE = 0  # implies nothing for its other bonds (storages, resistors, sources)
    SINGLE_FLOW = 1  # a 0-junction: exactly one bond on which it does not set the effort
    SINGLE_EFFORT = 2  # a 1-junction: exactly one bond on which it sets the effort
    PASS = 3  # a transformer: the other bond takes the causality on, unchanged
    TURN = 4  # a gyrator: the other bond takes the causality turned round
    FIXED = 5  # a one-port that refuses the other causality


class CausalRule(Enum):
    """How an element's ports take causality."""

    EFFORT_SOURCE = "effort source"  # gives e on its bond: stroke away from it
    FLOW_SOURCE = "flow source"  # gives f on its bond: stroke at it
    STORAGE = "storage"  # C or I: integral preferred
    FREE = "free"  # R: resistance or conductance
    TRANSFORMER = "transformer"  # exactly one stroke at the element
    GYRATOR = "gyrator"  # both strokes at the element or both away
    ZERO_JUNCTION = "0-junction"  # exactly one stroke at the junction
    ONE_JUNCTION = "1-junction"  # exactly one stroke away from the junction

    @property
    def code(self) -> CausalCode:
        """The code by which SCAP propagates causality through an element of this rule."""
        return _CODES.get(self, CausalCode.NONE)

    @property
    def common(self) -> str | None:
        """A junction rule's common variable (``"e"`` at a 0-junction, ``"f"`` at a 1-junction)."""
        return _COMMONS.get(self)

    @property
    def fixed_role(self) -> str | None:
        """``"e"`` or ``"f"`` for the rules of fixed causality (sources, detectors)."""
        return _FIXED_ROLES.get(self)


_CODES = {
    CausalRule.ZERO_JUNCTION: CausalCode.SINGLE_FLOW,
    CausalRule.ONE_JUNCTION: CausalCode.SINGLE_EFFORT,
    CausalRule.TRANSFORMER: CausalCode.PASS,
    CausalRule.GYRATOR: CausalCode.TURN,
}
_COMMONS = {CausalRule.ZERO_JUNCTION: EFFORT, CausalRule.ONE_JUNCTION: FLOW}
_FIXED_ROLES = {CausalRule.EFFORT_SOURCE: EFFORT, CausalRule.FLOW_SOURCE: FLOW}
_PORTS = {
    CausalRule.ZERO_JUNCTION: None,
    CausalRule.ONE_JUNCTION: None,
    CausalRule.TRANSFORMER: 2,
    CausalRule.GYRATOR: 2,
}
"""The ports each rule is for (a junction has two or more, ``None``); every other rule is for one-ports."""


class Variable(NamedTuple):
    """One bond variable: the effort (``"e"``) or flow (``"f"``) of bond ``bond``."""

    var: str
    bond: int

    def __str__(self) -> str:
        return bond_name(self.var, self.bond)


class BondEnd(NamedTuple):
    """Where a bond meets an element, with its orientation and causality.

    Attributes
    ----------
    bond : int
        The bond number.
    sign : int
        +1 when the half-arrow points at the element (power in), else -1.
    sets : str
        ``"e"`` when the element sets the bond's effort, ``"f"`` when it sets the flow.
    """

    bond: int
    sign: int
    sets: str


Rule = tuple[list[Variable], Callable[[list[Any]], Any]]


class LawContext(Protocol):
    """What a :class:`Law` may ask of the derivation that evaluates it.

    Values are whatever the derivation's algebra works in (sympy expressions,
    sparse linear forms); laws combine them with ``+``, ``-``, ``*``, ``/``.
    """

    def parameter(self, element: Element) -> Any: ...

    def source(self, element: Element) -> Any: ...

    def zero(self) -> Any: ...

    def total(self, terms: list[Any]) -> Any: ...

    def negative(self, value: Any) -> Any:
        """``-1 * value``."""

    def state(self, element: Element) -> Any: ...

    def apply(self, element: Element, law_field: str, argument: Any) -> Any: ...

    def apply_inverse(self, element: Element, law_field: str, value: Any) -> Any: ...

    def dependent(self, element: Element, energy: Any) -> Any: ...


class PortBatch(NamedTuple):
    """The ports of every element of one kind, as arrays; an element's ports are next to each other.

    Attributes
    ----------
    owner : numpy.ndarray of int
        The position of the element in the model.
    bond : numpy.ndarray of int
        The position of the bond (its number less one).
    sign : numpy.ndarray of float
        +1 where the half-arrow points at the element, else -1.
    sets_effort : numpy.ndarray of bool
        True where the element sets the bond's effort.
    """

    owner: np.ndarray
    bond: np.ndarray
    sign: np.ndarray
    sets_effort: np.ndarray


class SparseRows(Protocol):
    """The sparse system of bond variables that a law writes its rows into.

    Variable ``2 j`` is the effort and ``2 j + 1`` the flow of the bond at
    position ``j``. With every storage integral and no algebraic loop, each
    variable is computed by one element from other variables, a state or an
    input: ``w = L w + X x + U u`` (:mod:`bondgraph.derive.structure`).
    """

    element_count: int
    """The number of elements of the model."""

    def parameters(self, owners: np.ndarray) -> np.ndarray:
        """The numeric parameter of each element ``owners`` names, checked against its kind's admissible values."""

    def link(self, rows: np.ndarray, columns: np.ndarray, values: np.ndarray) -> None:
        """``w[rows] += values * w[columns]``: entries of ``L``."""

    def from_states(self, rows: np.ndarray, owners: np.ndarray, values: np.ndarray) -> None:
        """``w[rows] += values * x[owners]``, ``x[k]`` the state of storage ``k``: entries of ``X``."""

    def rates(self, variables: np.ndarray, signs: np.ndarray, owners: np.ndarray, parameters: np.ndarray) -> None:
        """The storages ``owners`` (of parameters ``parameters``) have ``signs * w[variables]`` as their rates."""

    def drive(self, variable: int, owner: int) -> None:
        """``w[variable] +=`` the input that drives source ``owner``: entries of ``U``."""

    def decline(self) -> None:
        """The model is not one for these rows: the ordered substitution derives it."""


class Law(Protocol):
    """The constitutive equations of a kind, as the derivations evaluate them.

    ``rule`` says which bond variables ``target`` is computed from, and how:
    the ordered substitution evaluates it in either algebra. A law may also
    write its elements' rows into the sparse junction structure,
    ``write_rows(rows: SparseRows, ports: PortBatch)``; a model with a kind
    whose law has no ``write_rows`` is derived by the ordered substitution.
    """

    def rule(self, element: Element, target: Variable, ports: Sequence[BondEnd], ctx: LawContext) -> Rule: ...


@dataclass(frozen=True)
class SourceLaw:
    """Se, Sf, MSe, MSf: the bond variable the source sets is its value or input."""

    def rule(self, element: Element, target: Variable, ports: Sequence[BondEnd], ctx: LawContext) -> Rule:
        return [], lambda _: ctx.source(element)

    def write_rows(self, rows: SparseRows, ports: PortBatch) -> None:
        """The variable each source sets is its input (a constant value adds no row)."""
        variables = 2 * ports.bond + np.where(ports.sets_effort, 0, 1)
        for variable, owner in zip(variables.tolist(), ports.owner.tolist()):
            rows.drive(variable, owner)


@dataclass(frozen=True)
class DetectorLaw:
    """De, Df: the detector draws no flow (De) or takes no effort (Df)."""

    def rule(self, element: Element, target: Variable, ports: Sequence[BondEnd], ctx: LawContext) -> Rule:
        return [], lambda _: ctx.zero()

    def write_rows(self, rows: SparseRows, ports: PortBatch) -> None:
        """No row: the variable a detector sets is zero."""


def _flow_sign(port: BondEnd, var: str) -> int:
    """Flows are signed by the bond's orientation; efforts are not."""
    return port.sign if var == FLOW else 1


@dataclass(frozen=True)
class StorageLaw:
    """C (``e = q/C``) and I (``f = p/I``), or ``law(energy)``.

    In integral causality the co-energy variable comes from the state; in
    derivative causality the energy is fixed by the co-energy the graph
    imposes, and its time derivative is returned.
    """

    energy: str
    coenergy: str

    def rule(self, element: Element, target: Variable, ports: Sequence[BondEnd], ctx: LawContext) -> Rule:
        (port,) = ports
        out_sign = _flow_sign(port, target.var)
        if target.var == self.coenergy:
            value = self.coenergy_of(element, ctx.state(element), ctx)
            return [], lambda _: out_sign * value
        given = Variable(self.coenergy, port.bond)
        in_sign = _flow_sign(port, given.var)

        def build(values: list[Any]) -> Any:
            return out_sign * ctx.dependent(element, self.energy_of(element, in_sign * values[0], ctx))

        return [given], build

    def energy_from(self, element: Element, port: BondEnd, coenergy_on_bond: Any, ctx: LawContext) -> Any:
        """The energy variable fixed by the co-energy variable on the bond."""
        return self.energy_of(element, _flow_sign(port, self.coenergy) * coenergy_on_bond, ctx)

    def rate_sign(self, port: BondEnd) -> int:
        """The sign that turns the rate variable on the bond into ``d(energy)/dt``."""
        return _flow_sign(port, opposite(self.coenergy))

    def write_rows(self, rows: SparseRows, ports: PortBatch) -> None:
        """In integral causality the co-energy variable is the state over the parameter; the other is the rate."""
        parameter = rows.parameters(ports.owner)
        sign = ports.sign
        coenergy, rate = (0, 1) if self.coenergy == EFFORT else (1, 0)
        rows.from_states(2 * ports.bond + coenergy, ports.owner, (sign if coenergy else 1.0) / parameter)
        rows.rates(2 * ports.bond + rate, sign if rate else np.ones(len(sign)), ports.owner, parameter)

    @staticmethod
    def coenergy_of(element: Element, energy: Any, ctx: LawContext) -> Any:
        if element.law is not None:
            return ctx.apply(element, "law", energy)
        return energy / ctx.parameter(element)

    @staticmethod
    def energy_of(element: Element, coenergy: Any, ctx: LawContext) -> Any:
        if element.law is not None:
            return ctx.apply_inverse(element, "law", coenergy)
        return ctx.parameter(element) * coenergy


@dataclass(frozen=True)
class ResistorLaw:
    """R: ``e = R f_in``, or ``e = law(f_in)``, or ``f_in = conductance_law(e)``."""

    def rule(self, element: Element, target: Variable, ports: Sequence[BondEnd], ctx: LawContext) -> Rule:
        (port,) = ports
        given = Variable(opposite(target.var), port.bond)
        if target.var == EFFORT:
            return [given], lambda v: self.effort(element, port.sign * v[0], ctx)
        return [given], lambda v: port.sign * self.flow(element, v[0], ctx)

    @staticmethod
    def write_rows(rows: SparseRows, ports: PortBatch) -> None:
        """``e = R sign f``, or ``f = sign e / R``; a resistance of 0 in conductance causality is declined."""
        resistance = rows.parameters(ports.owner)
        sets_effort, sign, bond = ports.sets_effort, ports.sign, ports.bond
        if np.any(~sets_effort & (resistance == 0.0)):
            rows.decline()
            return
        divisor = np.where(sets_effort, 1.0, np.where(resistance == 0.0, 1.0, resistance))
        rows.link(2 * bond + np.where(sets_effort, 0, 1), 2 * bond + np.where(sets_effort, 1, 0),
                  np.where(sets_effort, resistance * sign, sign / divisor))

    @staticmethod
    def effort(element: Element, flow_in: Any, ctx: LawContext) -> Any:
        if element.law is not None:
            return ctx.apply(element, "law", flow_in)
        if element.conductance_law is not None:
            return ctx.apply_inverse(element, "conductance_law", flow_in)
        return ctx.parameter(element) * flow_in

    @staticmethod
    def flow(element: Element, effort: Any, ctx: LawContext) -> Any:
        if element.conductance_law is not None:
            return ctx.apply(element, "conductance_law", effort)
        if element.law is not None:
            return ctx.apply_inverse(element, "law", effort)
        return effort / ctx.parameter(element)


def _far_bonds(ports: PortBatch) -> np.ndarray:
    """For each port of a batch of two-ports, the bond of the element's other port (they are next to each other)."""
    far = np.empty(len(ports.bond), dtype=np.int64)
    far[0::2], far[1::2] = ports.bond[1::2], ports.bond[0::2]
    return far


def _ends(ports: Sequence[BondEnd], target: Variable) -> tuple[bool, BondEnd]:
    """Whether ``target`` is on bond a (the one pointing in), and the port at the far end."""
    a = next(p for p in ports if p.sign > 0)
    b = next(p for p in ports if p.sign < 0)
    is_a = target.bond == a.bond
    return is_a, (b if is_a else a)


@dataclass(frozen=True)
class TransformerLaw:
    """TF, MTF with bond a in and bond b out: ``e_a = m e_b``, ``f_b = m f_a``."""

    def rule(self, element: Element, target: Variable, ports: Sequence[BondEnd], ctx: LawContext) -> Rule:
        is_a, far = _ends(ports, target)
        m = ctx.parameter(element)
        scale_up = is_a == (target.var == EFFORT)  # e_a from e_b, or f_b from f_a
        return [Variable(target.var, far.bond)], (lambda v: m * v[0]) if scale_up else (lambda v: v[0] / m)

    @staticmethod
    def write_rows(rows: SparseRows, ports: PortBatch) -> None:
        """On bond a (pointing in): ``e_a = m e_b``, ``f_a = f_b / m``; on b: ``f_b = m f_a``, ``e_b = e_a / m``."""
        if not len(ports.bond):
            return
        modulus = rows.parameters(ports.owner)
        own = np.where(ports.sets_effort, 0, 1)
        up = (ports.sign > 0) == ports.sets_effort
        rows.link(2 * ports.bond + own, 2 * _far_bonds(ports) + own, np.where(up, modulus, 1.0 / modulus))


@dataclass(frozen=True)
class GyratorLaw:
    """GY, MGY: ``e_a = r f_b``, ``e_b = r f_a``."""

    def rule(self, element: Element, target: Variable, ports: Sequence[BondEnd], ctx: LawContext) -> Rule:
        _, far = _ends(ports, target)
        m = ctx.parameter(element)
        if target.var == EFFORT:
            return [Variable(FLOW, far.bond)], lambda v: m * v[0]
        return [Variable(EFFORT, far.bond)], lambda v: v[0] / m

    @staticmethod
    def write_rows(rows: SparseRows, ports: PortBatch) -> None:
        """``e_x = r f_far``, ``f_x = e_far / r``."""
        if not len(ports.bond):
            return
        modulus = rows.parameters(ports.owner)
        sets_effort = ports.sets_effort
        rows.link(2 * ports.bond + np.where(sets_effort, 0, 1), 2 * _far_bonds(ports) + np.where(sets_effort, 1, 0),
                  np.where(sets_effort, modulus, 1.0 / modulus))


@dataclass(frozen=True)
class JunctionLaw:
    """0 (common effort, signed flows sum to 0) and 1 (common flow, signed efforts sum to 0)."""

    common: str

    def rule(self, element: Element, target: Variable, ports: Sequence[BondEnd], ctx: LawContext) -> Rule:
        if target.var == self.common:  # set by the one bond on which the junction receives it
            single = next(p for p in ports if p.sets != self.common)
            return [Variable(self.common, single.bond)], lambda v: v[0]
        others = [p for p in ports if p.bond != target.bond]
        own = next(p.sign for p in ports if p.bond == target.bond)
        return [Variable(target.var, p.bond) for p in others], lambda v: _signed(
            -own, ctx.total([_signed(p.sign, x, ctx) for p, x in zip(others, v)]), ctx
        )

    def write_rows(self, rows: SparseRows, ports: PortBatch) -> None:
        """Every other bond's common variable is the single bond's; the single bond's other variable balances theirs."""
        if not len(ports.bond):
            return
        owner, bond, sign = ports.owner, ports.bond, ports.sign
        effort_common = self.common == EFFORT
        # the single bond brings the common variable in: the junction does not set it there
        single = ports.sets_effort != effort_common
        single_bond = np.full(rows.element_count, -1)
        single_sign = np.zeros(rows.element_count)
        single_bond[owner[single]] = bond[single]
        single_sign[owner[single]] = sign[single]
        common = 0 if effort_common else 1
        others = ~single
        from_single = single_bond[owner[others]]
        rows.link(2 * bond[others] + common, 2 * from_single + common, np.ones(int(others.sum())))
        # -sign_s * sum(sign_p * var_p)
        rows.link(2 * from_single + 1 - common, 2 * bond[others] + 1 - common,
                  -single_sign[owner[others]] * sign[others])


def _signed(sign: int, value: Any, ctx: LawContext) -> Any:
    """``sign * value`` for a sign of 1 or -1."""
    return sign * value if sign > 0 else ctx.negative(value)


def _positive(value: Any) -> Any:
    return value > 0.0


def _not_negative(value: Any) -> Any:
    return value >= 0.0


def _nonzero(value: Any) -> Any:
    return value != 0.0


@dataclass(frozen=True)
class ValueRule:
    """Which numbers the parameter of a kind may be, and what a refusal says.

    Attributes
    ----------
    admits : callable or None
        ``admits(value)`` is true for a number the parameter may be; it is
        applied element-wise to numpy arrays too. None admits every number.
    expected : str
        What the parameter must be, for messages (``"a positive value"``).
    advice : str
        Appended to a refusal (how to write what was meant instead).

    Examples
    --------
    >>> from bondgraph.elements import KINDS, Element
    >>> KINDS["C"].admissible.problem(Element("C1", "C", value=-2.0), -2.0)
    "element 'C1' (C): expected a positive value, found -2"
    >>> KINDS["TF"].admissible.problem(Element("T", "TF", value=3.0), 3.0) is None
    True
    """

    admits: Callable[[Any], Any] | None
    expected: str
    advice: str = ""

    def problem(self, element: Element, value: float) -> str | None:
        """Why ``value`` cannot be the parameter of ``element``, or None if it can."""
        if self.admits is None or self.admits(value):
            return None
        return f"element {element.name!r} ({element.kind}): expected {self.expected}, found {value:g}{self.advice}"

    def admitted(self, values: np.ndarray) -> np.ndarray:
        """For each of ``values``, whether the parameter may be it."""
        if self.admits is None:
            return np.ones(np.shape(values), dtype=bool)
        return np.asarray(self.admits(values), dtype=bool)


POSITIVE = ValueRule(_positive, "a positive value")
"""Capacitances and inertias."""
NOT_NEGATIVE = ValueRule(
    _not_negative, "a resistance of 0 or more", ' (write an active element as a law, e.g. law: "-R*f")'
)
"""Resistances: 0 is no friction; an active element is written as a law."""
NONZERO = ValueRule(_nonzero, "a nonzero modulus")
"""Transformer and gyrator moduli: 0 would cut the graph in two, and the half not driven would have no equations."""
ANY_NUMBER = ValueRule(None, "a number")
"""Sources and every other kind."""


def _default_values(rule: CausalRule, ports: int | None) -> ValueRule:
    """The admissible values of a kind that states none: by its causal rule and its ports."""
    if rule is CausalRule.STORAGE:
        return POSITIVE
    if rule is CausalRule.FREE:
        return NOT_NEGATIVE
    return NONZERO if ports == 2 else ANY_NUMBER


@dataclass(frozen=True)
class ElementKind:
    """One row of the element table.

    Attributes
    ----------
    name : str
        The kind as written in a model (``"Se"``, ``"0"`` ...).
    ports : int or None
        Number of bonds; ``None`` for junctions (two or more).
    rule : CausalRule
        How its bonds take causality.
    law : Law
        Its constitutive equations.
    description : str
        What the element is.
    fields : frozenset of str
        The fields a model may give it (``value``, ``input``, ``law``,
        ``conductance_law``, ``modulus``).
    energy, coenergy : str or None
        For storages: the energy variable (``q``, ``p``) and the co-energy
        variable on the bond (``e``, ``f``).
    law_arguments : mapping of str to str
        For each law field, the name of its argument (C ``law`` in ``q``).
    modulated : bool
        The parameter is an expression that may vary with the states, inputs
        or time (MTF, MGY, MSe, MSf).
    parameter_field : str
        The field that holds the parameter (``value``, or ``modulus``).
    default_laws : mapping of str to str
        Laws the kind itself gives (``{"conductance_law": "Is*(exp(e/Vt) - 1)"}``):
        an element of the kind that gives neither a value nor a law gets them,
        and supplies their parameters in ``params``.
    admissible : ValueRule
        The numbers its parameter may be, once numbers are given (checked by
        the numeric model, the sparse derivation and the studies). By
        default from its rule: a storage's positive, a resistor's 0 or more,
        a two-port's nonzero, any other's any number.
    energy_reference : str
        For storages: the value of the energy variable at which the stored
        energy is zero, an expression of the element's parameters. The
        port-Hamiltonian ``H`` integrates the co-energy from there, so it is
        the stored energy up to a constant; the reference must lie inside
        the domain of the law (``"1/K"`` for ``e = RT*log(K*q)``, where
        ``q = 0`` is not). ``"0"`` for C and I.

    For a storage, ``energy`` and ``coenergy`` default to those of its
    :class:`StorageLaw`.
    """

    name: str
    ports: int | None
    rule: CausalRule
    law: Law
    description: str
    fields: frozenset[str] = frozenset({"value"})
    energy: str | None = None
    coenergy: str | None = None
    law_arguments: Mapping[str, str] = field(default_factory=lambda: MappingProxyType({}))
    modulated: bool = False
    parameter_field: str = "value"
    default_laws: Mapping[str, str] = field(default_factory=lambda: MappingProxyType({}))
    admissible: ValueRule = None  # type: ignore[assignment]  # None: from the rule (see _default_values)
    energy_reference: str = "0"

    def __post_init__(self) -> None:
        if self.admissible is None:
            object.__setattr__(self, "admissible", _default_values(self.rule, self.ports))
        if self.rule is CausalRule.STORAGE:
            for name in ("energy", "coenergy"):
                if getattr(self, name) is None:
                    object.__setattr__(self, name, getattr(self.law, name, None))

    @property
    def is_junction(self) -> bool:
        return self.ports is None

    @property
    def is_one_port(self) -> bool:
        return self.ports == 1

    @property
    def is_two_port(self) -> bool:
        return self.ports == 2

    @property
    def is_source(self) -> bool:
        """A source of effort or flow, or a detector (both have fixed causality)."""
        return self.rule in (CausalRule.EFFORT_SOURCE, CausalRule.FLOW_SOURCE)

    @property
    def is_driven(self) -> bool:
        """A source that an input symbol can drive."""
        return "input" in self.fields

    @property
    def is_storage(self) -> bool:
        return self.rule is CausalRule.STORAGE

    @property
    def is_resistor(self) -> bool:
        return self.rule is CausalRule.FREE

    @property
    def fixed_role(self) -> str | None:
        """``"e"`` or ``"f"`` for kinds whose causality is fixed (sources, detectors)."""
        return self.rule.fixed_role

    @property
    def integral_role(self) -> str | None:
        """What a storage sets on its bond in integral causality (C the effort, I the flow)."""
        return self.coenergy

    @property
    def common(self) -> str | None:
        """A junction's common variable."""
        return self.rule.common

    @property
    def causal_code(self) -> CausalCode:
        """How SCAP propagates causality through an element of this kind."""
        return self.rule.code

    def state_name(self, element: str) -> str:
        """``X.q`` for a C named X, ``X.p`` for an I."""
        assert self.energy is not None, "a storage's"
        return qualified(element, self.energy)

    def coenergy_name(self, element: str) -> str:
        """``X.e`` for a C named X, ``X.f`` for an I."""
        assert self.coenergy is not None, "a storage's"
        return qualified(element, self.coenergy)


_SOURCE = frozenset({"value", "input", "modulus"})
_TWO_PORT = frozenset({"value", "modulus"})

_KINDS: dict[str, ElementKind] = {}
KINDS: Mapping[str, ElementKind] = MappingProxyType(_KINDS)
"""Every element kind by name, read-only; :func:`register_kind` adds to it."""


def register_kind(kind: ElementKind) -> ElementKind:
    """Add a kind to :data:`KINDS` (for example a 1-port with a law of its own).

    Raises
    ------
    ValueError
        If the name is taken, the kind is not a 1-, 2- or n-port, its ports
        do not fit its causal rule (junctions have ``None``, transformers and
        gyrators 2, the others 1), a storage's law is not a
        :class:`StorageLaw` with its energy and co-energy variables, or a
        junction's law has another common variable than its rule.

    Examples
    --------
    A diode: a resistor kind whose law the kind gives (elements give only
    its parameters), registered once:

    >>> from bondgraph.elements import KINDS, ElementKind, CausalRule, ResistorLaw, register_kind
    >>> _ = register_kind(ElementKind(
    ...     "Dexp", 1, CausalRule.FREE, ResistorLaw(), "exponential diode",
    ...     fields=frozenset({"conductance_law"}), law_arguments={"conductance_law": "e"},
    ...     default_laws={"conductance_law": "Is*(exp(e/Vt) - 1)"}))
    >>> "Dexp" in KINDS
    True
    >>> unregister_kind("Dexp")
    """
    if not isinstance(kind, ElementKind):
        raise TypeError(f"expected an ElementKind, found {type(kind).__name__}")
    if kind.name in _KINDS:
        raise ValueError(f"element kind {kind.name!r} exists already")
    if kind.ports not in (None, 1, 2):
        raise ValueError(f"element kind {kind.name!r}: expected 1, 2 or None (junction) ports, found {kind.ports!r}")
    ports = _PORTS.get(kind.rule, 1)
    if kind.ports != ports:
        raise ValueError(
            f"element kind {kind.name!r}: a kind of rule {kind.rule.value!r} expected "
            f"{'None (junction)' if ports is None else ports} ports, found {kind.ports!r}"
        )
    if kind.is_storage:
        law = kind.law
        if not isinstance(law, StorageLaw):
            raise ValueError(
                f"element kind {kind.name!r}: a storage expected a StorageLaw, found {type(law).__name__}"
            )
        if (kind.energy, kind.coenergy) != (law.energy, law.coenergy):
            raise ValueError(
                f"element kind {kind.name!r}: expected the energy and co-energy variables of its law "
                f"({law.energy!r}, {law.coenergy!r}), found ({kind.energy!r}, {kind.coenergy!r})"
            )
    if kind.is_junction and getattr(kind.law, "common", kind.common) != kind.common:
        raise ValueError(
            f"element kind {kind.name!r}: a {kind.rule.value} expected a law of common variable "
            f"{kind.common!r}, found {getattr(kind.law, 'common', None)!r}"
        )
    if not isinstance(kind.admissible, ValueRule):
        raise ValueError(f"element kind {kind.name!r}: admissible expected a ValueRule, found {kind.admissible!r}")
    if not isinstance(kind.energy_reference, str) or not kind.energy_reference.strip():
        raise ValueError(
            f"element kind {kind.name!r}: energy_reference expected an expression as text, "
            f"found {kind.energy_reference!r}"
        )
    unknown = sorted(set(kind.default_laws) - set(kind.law_arguments))
    if unknown:
        raise ValueError(
            f"element kind {kind.name!r}: default laws {unknown} have no argument in law_arguments"
        )
    _KINDS[kind.name] = kind
    return kind


def unregister_kind(name: str) -> None:
    """Remove a kind added by :func:`register_kind` (the built-in kinds stay).

    Raises
    ------
    ValueError
        For a built-in kind or a name that is not registered.
    """
    if name in _BUILT_IN:
        raise ValueError(f"element kind {name!r} is built in and cannot be removed")
    if name not in _KINDS:
        raise ValueError(f"expected a registered element kind, found {name!r}")
    del _KINDS[name]


for _kind in (
    ElementKind("Se", 1, CausalRule.EFFORT_SOURCE, SourceLaw(), "effort source", _SOURCE),
    ElementKind("Sf", 1, CausalRule.FLOW_SOURCE, SourceLaw(), "flow source", _SOURCE),
    ElementKind("MSe", 1, CausalRule.EFFORT_SOURCE, SourceLaw(), "modulated effort source", _SOURCE, modulated=True),
    ElementKind("MSf", 1, CausalRule.FLOW_SOURCE, SourceLaw(), "modulated flow source", _SOURCE, modulated=True),
    ElementKind(
        "C", 1, CausalRule.STORAGE, StorageLaw("q", "e"), "capacitive storage, e = q/C",
        frozenset({"value", "law"}), "q", "e", MappingProxyType({"law": "q"}),
    ),
    ElementKind(
        "I", 1, CausalRule.STORAGE, StorageLaw("p", "f"), "inertial storage, f = p/I",
        frozenset({"value", "law"}), "p", "f", MappingProxyType({"law": "p"}),
    ),
    ElementKind(
        "R", 1, CausalRule.FREE, ResistorLaw(), "resistor, e = R f",
        frozenset({"value", "law", "conductance_law"}),
        law_arguments=MappingProxyType({"law": "f", "conductance_law": "e"}),
    ),
    ElementKind("TF", 2, CausalRule.TRANSFORMER, TransformerLaw(), "transformer, e_a = m e_b, f_b = m f_a", _TWO_PORT),
    ElementKind("GY", 2, CausalRule.GYRATOR, GyratorLaw(), "gyrator, e_a = r f_b, e_b = r f_a", _TWO_PORT),
    ElementKind(
        "MTF", 2, CausalRule.TRANSFORMER, TransformerLaw(), "modulated transformer", _TWO_PORT,
        modulated=True, parameter_field="modulus",
    ),
    ElementKind(
        "MGY", 2, CausalRule.GYRATOR, GyratorLaw(), "modulated gyrator", _TWO_PORT,
        modulated=True, parameter_field="modulus",
    ),
    ElementKind("0", None, CausalRule.ZERO_JUNCTION, JunctionLaw(EFFORT), "0-junction: common effort", frozenset()),
    ElementKind("1", None, CausalRule.ONE_JUNCTION, JunctionLaw(FLOW), "1-junction: common flow", frozenset()),
    ElementKind("De", 1, CausalRule.FLOW_SOURCE, DetectorLaw(), "effort detector (draws no flow)", frozenset()),
    ElementKind("Df", 1, CausalRule.EFFORT_SOURCE, DetectorLaw(), "flow detector (takes no effort)", frozenset()),
):
    register_kind(_kind)
_BUILT_IN = frozenset(_KINDS)

_ALIASES: dict[object, str] = {"0": "0", "1": "1", 0: "0", 1: "1"}


def kind_of(kind: object) -> ElementKind | None:
    """Return the table row for ``kind`` (``0``/``1`` may be ints), or None."""
    if isinstance(kind, bool) or not isinstance(kind, (str, int)):
        return None
    key = _ALIASES.get(kind, kind)
    return KINDS.get(key) if isinstance(key, str) else None


class FrozenMap(dict):
    """A read-only dict: hashable, picklable and copyable, unlike ``MappingProxyType``."""

    def _refuse(self, *args: object, **kwargs: object) -> None:
        raise TypeError("this mapping is read-only (element parameters change with BondGraph.with_element)")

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
        The element's own constants (a number, an expression, or None for a
        symbol without a value), read by name in its value and laws only:
        each numeric one is the symbol :meth:`constant_name` (``A.K``), so two
        elements may each have a ``K`` with its own value, and inside the
        element a key hides a shared parameter of that name.
    monotone : bool
        The law is declared strictly monotone, for a law whose monotonicity
        sympy cannot show; it is still checked at sample points.
    domain : str or None
        The physical domain of the element's bonds (a key of
        :data:`bondgraph.variables.DOMAINS`),
        which gives the units of its variables in plots.
    """

    name: str
    kind: str
    value: float | str | None = None
    input: str | None = None
    law: str | None = None
    conductance_law: str | None = None
    modulus: str | None = None
    params: Mapping[str, float | str] = FrozenMap()  # read-only, so one empty map serves every element
    monotone: bool = False
    domain: str | None = None

    @property
    def spec(self) -> ElementKind:
        return KINDS[self.kind]

    @property
    def parameter(self) -> float | str | None:
        """The raw parameter text or number, from the field the kind keeps it in."""
        primary = getattr(self, self.spec.parameter_field)
        return primary if primary is not None else self.modulus

    def label(self) -> str:
        """``kind:name``, as drawn on a bond graph (``I:I8``)."""
        return f"{self.kind}:{self.name}"

    def constant_name(self, key: str) -> str:
        """The name of the element's own constant ``key`` (a key of ``params``): ``A.K``.

        The equations hold it as a symbol of that name, and ``set_parameter``,
        ``simulate(parameters=...)``, sweeps and fits name it so; in a
        component it is ``motor.R.k``. It is never the name of a variable of
        the element (``A.e``, ``A.f``, ``A.p``, ``A.q``): those keys are refused.

        >>> Element("A", "R", law="K*f", params={"K": 2.0}).constant_name("K")
        'A.K'
        """
        return qualified(self.name, key)
