"""Causality assignment by SCAP, in time linear in the number of bonds.

SCAP (Karnopp & Rosenberg) gives causality in this order, propagating the
junction, transformer and gyrator rules after every choice:

1. sources (fixed causality), in element order;
2. elements whose law can only be evaluated one way (fixed causality of the
   second kind);
3. storages, integral causality preferred, in element order (or in the order
   the caller prefers); storages that propagation forced the other way are
   *dependent* (derivative causality);
4. resistors still free: resistance causality, each one an algebraic loop;
5. bonds still free (junction to junction): an arbitrary choice each.

On every bond one end sets the effort and the other end (the *stroke* end)
sets the flow.
"""

from __future__ import annotations

import warnings
from collections import deque
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from operator import attrgetter

from ..bulk import paused_collector
from ..elements import EFFORT, FLOW, CausalRule, FrozenMap
from ..elements import opposite as _opposite
from ..errors import CausalConflictError, ModelError, OpenPortWarning
from ..model import Bond, BondGraph
from .arguments import check_model, check_storages
from .located import located, locations

__all__ = ["BondMap", "Causality", "Choice", "assign_causality", "causality_or_reason", "EFFORT", "FLOW"]


@dataclass(frozen=True)
class Choice:
    """A free causal choice that closes an algebraic loop.

    Attributes
    ----------
    bond : int
        The bond whose causality was chosen.
    element : str or None
        The resistor given an arbitrary causality, or None for a bond between
        two junctions.
    """

    bond: int
    element: str | None = None

    @property
    def label(self) -> str:
        """The resistor's name, or ``"bond N"``."""
        return self.element if self.element is not None else f"bond {self.bond}"


@dataclass(frozen=True)
class Causality:
    """The causal bond graph: which end of every bond sets the effort.

    Attributes
    ----------
    model : BondGraph
        A frozen snapshot of the graph this causality belongs to.
    effort_setter : mapping of int to str
        Bond number -> the element that sets the bond's effort.
    stroke : mapping of int to str
        Bond number -> the element at the stroke end (it receives the
        effort and sets the flow).
    integral : tuple of str
        Storages in integral causality, in element order: the states.
    dependent : tuple of str
        Storages in derivative causality.
    choices : tuple of Choice
        The free choices (an arbitrary resistor, or a bond), one for each
        algebraic loop.
    fixed : tuple of str
        Elements given a fixed causality because their law works one way only.
    paths : mapping of str to tuple of str
        For each dependent storage and each arbitrary choice, the causal path
        that decided it (element names, from the origin to the element).
    """

    model: BondGraph
    effort_setter: Mapping[int, str]
    stroke: Mapping[int, str]
    integral: tuple[str, ...]
    dependent: tuple[str, ...]
    choices: tuple[Choice, ...]
    paths: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    fixed: tuple[str, ...] = ()

    @property
    def arbitrary(self) -> tuple[str, ...]:
        """The labels of :attr:`choices`: resistors by name, other bonds as ``"bond N"``."""
        return tuple(choice.label for choice in self.choices)

    def role(self, bond: Bond | int, element: str) -> str:
        """``"e"`` if ``element`` sets the effort on ``bond``, else ``"f"``."""
        number = bond if isinstance(bond, int) else bond.number
        return EFFORT if self.effort_setter[number] == element else FLOW

    @property
    def order(self) -> int:
        """Number of independent storage states."""
        return len(self.integral)

    @property
    def outcome(self) -> str:
        """``"integral"``, ``"dependent"``, ``"loops"`` or ``"dependent+loops"``."""
        parts = [name for name, on in (("dependent", self.dependent), ("loops", self.arbitrary)) if on]
        return "+".join(parts) or "integral"

    def summary(self) -> str:
        """A few lines: states, dependent storages, algebraic loops."""
        lines = [f"order {self.order}: integral storages {', '.join(self.integral) or '(none)'}"]
        for name in self.dependent:
            via = " -> ".join(self.paths.get(name, ()))
            where = locations(self.model, name)
            lines.append(f"dependent storage {name} (derivative causality, set by {via}) {where}".rstrip())
        for name in self.arbitrary:
            lines.append(f"algebraic loop broken at {name} {locations(self.model, name)}".rstrip())
        return "\n".join(lines)

    def __repr__(self) -> str:
        return (
            f"Causality({self.model.name!r}, outcome={self.outcome!r}, "
            f"integral={list(self.integral)}, dependent={list(self.dependent)}, "
            f"arbitrary={list(self.arbitrary)})"
        )


class BondMap(Mapping[int, str]):
    """Bond number -> element name for bonds ``1 .. n``, held as one tuple of names.

    A dict of a million bonds costs about a hundred bytes an entry; this costs
    eight. It reads like the dict it stands for (``c.stroke[3]``,
    ``dict(c.effort_setter)``) and compares equal to one with the same items.
    """

    __slots__ = ("_names",)

    def __init__(self, names: Sequence[str]) -> None:
        self._names = tuple(names)

    def __getitem__(self, number: int) -> str:
        index = getattr(number, "__index__", None)
        position = index() if index is not None else 0
        if 1 <= position <= len(self._names):
            return self._names[position - 1]
        raise KeyError(number)

    def __contains__(self, number: object) -> bool:
        index = getattr(number, "__index__", None)
        return index is not None and 1 <= index() <= len(self._names)

    def __iter__(self) -> Iterator[int]:
        return iter(range(1, len(self._names) + 1))

    def __len__(self) -> int:
        return len(self._names)

    def values(self) -> tuple[str, ...]:  # type: ignore[override]
        """The names, in bond order."""
        return self._names

    def __eq__(self, other: object) -> bool:
        if isinstance(other, BondMap):
            return self._names == other._names
        return isinstance(other, Mapping) and dict(self.items()) == dict(other.items())

    def __hash__(self) -> int:
        return hash(self._names)

    def __reduce__(self) -> tuple[type, tuple[tuple[str, ...]]]:
        return BondMap, (self._names,)

    def __repr__(self) -> str:
        return repr(dict(self.items()))


class _ConflictError(Exception):
    def __init__(self, at: str, bonds: Sequence[int], reason: str) -> None:
        super().__init__(reason)
        self.at = at
        self.bonds = tuple(bonds)
        self.reason = reason


class _Solver:
    """Bond roles with per-element counters and an undo trail."""

    def __init__(self, bg: BondGraph) -> None:
        self.bg = bg
        self.bonds = bg.bonds
        self.elements = {e.name: e for e in bg.elements}
        self.at: dict[str, list[int]] = {name: [] for name in self.elements}
        self.ends: list[tuple[str, str]] = list(map(attrgetter("tail", "head"), self.bonds))
        at = self.at
        for i, (tail, head) in enumerate(self.ends):
            at[tail].append(i)
            at[head].append(i)
        self.setter: list[str | None] = [None] * len(self.bonds)
        self.cause: list[tuple[str, int | None]] = [("", None)] * len(self.bonds)
        self.count: dict[str, list[int]] = {name: [0, 0] for name in self.elements}  # [#E, #F]
        self.fixed: dict[str, str] = {}
        self.trail: list[int] = []
        # what each element's rule needs, read once from the element table
        self.single: dict[str, str] = {}  # junction -> the role of its single bond
        self.two_port: dict[str, CausalRule] = {}
        self.one_port: set[str] = set()
        specs = {e.kind: e.spec for e in self.elements.values()}
        singles = {kind: _opposite(spec.common or EFFORT) for kind, spec in specs.items() if spec.is_junction}
        two_ports = {k: s.rule for k, s in specs.items() if s.rule in (CausalRule.TRANSFORMER, CausalRule.GYRATOR)}
        one_ports = {kind for kind, spec in specs.items() if spec.ports == 1}
        for name, element in self.elements.items():
            kind = element.kind
            if kind in singles:
                self.single[name] = singles[kind]
            elif kind in two_ports:
                self.two_port[name] = two_ports[kind]
            elif kind in one_ports:
                self.one_port.add(name)

    def role(self, i: int, name: str) -> str | None:
        setter = self.setter[i]
        if setter is None:
            return None
        return EFFORT if setter == name else FLOW

    def assign(self, i: int, name: str, role: str, cause: tuple[str, int | None]) -> None:
        """Give bond ``i`` the causality in which ``name`` has ``role``; propagate."""
        queue: deque[tuple[int, str, str, tuple[str, int | None]]] = deque([(i, name, role, cause)])
        setter, ends, count, causes, implied = self.setter, self.ends, self.count, self.cause, self._implied
        single, two_port, fixed = self.single, self.two_port, self.fixed  # the ends whose rule may imply more
        push, pop, extend = self.trail.append, queue.popleft, queue.extend
        while queue:
            j, who, what, why = pop()
            current = setter[j]
            if current is not None:
                if (current == who) != (what == EFFORT):
                    raise _ConflictError(who, (j,), "its bond is already given the other causality")
                continue
            tail, head = ends[j]
            by = who if what == EFFORT else head if who == tail else tail
            setter[j] = by
            causes[j] = why
            push(j)
            if by == tail:
                count[tail][0] += 1
                count[head][1] += 1
            else:
                count[tail][1] += 1
                count[head][0] += 1
            # a junction or two-port whose own rule set this bond has already given its other bonds
            # their roles (queued): asking it again finds nothing new, so only the far end is asked
            own = who if why[1] is not None and why[0] == who else None
            if tail != own and (tail in single or tail in two_port or tail in fixed):
                extend(implied(tail, j))
            if head != own and (head in single or head in two_port or head in fixed):
                extend(implied(head, j))

    def _implied(self, name: str, trigger: int) -> list[tuple[int, str, str, tuple[str, int | None]]]:
        single = self.single.get(name)
        if single is not None:
            n_e, n_f = self.count[name]
            bonds = self.at[name]
            free = len(bonds) - n_e - n_f
            n_single = n_f if single == FLOW else n_e
            if n_single > 1:
                clash = [j for j in bonds if self.role(j, name) == single]
                common = self.elements[name].spec.common
                raise _ConflictError(name, clash, f"more than one bond sets the {_common(common)}")
            if free == 0:
                if n_single == 0:
                    common = self.elements[name].spec.common
                    raise _ConflictError(name, bonds, f"no bond sets the {_common(common)}")
                return []
            why = (name, trigger)
            setter = self.setter
            if n_single == 1:
                other = _opposite(single)
                return [(j, name, other, why) for j in bonds if setter[j] is None]
            if free == 1:
                return [(j, name, single, why) for j in bonds if setter[j] is None]
            return []
        rule = self.two_port.get(name)
        if rule is not None:
            bonds = self.at[name]
            setter = self.setter
            if sum(setter[j] is None for j in bonds) != 1:
                return []
            known = self.role(trigger, name)
            assert known is not None
            wanted = _opposite(known) if rule is CausalRule.TRANSFORMER else known
            return [(j, name, wanted, (name, trigger)) for j in bonds if setter[j] is None]
        if name in self.fixed and name in self.one_port and self.role(trigger, name) != self.fixed[name]:
            raise _ConflictError(name, (trigger,), "its bond is forced into the opposite of its fixed causality")
        return []

    def undo(self, mark: int) -> None:
        while len(self.trail) > mark:
            j = self.trail.pop()
            by = self.setter[j]
            for end in self.ends[j]:
                self.count[end][0 if by == end else 1] -= 1
            self.setter[j] = None

    def trial(self, i: int, name: str, role: str, cause: tuple[str, int | None]) -> bool:
        mark = len(self.trail)
        try:
            self.assign(i, name, role, cause)
        except _ConflictError:
            self.undo(mark)
            return False
        return True

    def origin(self, i: int | None) -> list[str]:
        """The chain of elements whose choices forced bond ``i``, origin first."""
        chain: list[str] = []
        seen: set[int] = set()
        while i is not None and i not in seen:
            seen.add(i)
            who, i = self.cause[i]
            if who and (not chain or chain[-1] != who):
                chain.append(who)
        return chain[::-1]


def _common(common: str | None) -> str:
    return "common effort" if common == EFFORT else "common flow"


@located
def assign_causality(
    bg: BondGraph,
    *,
    prefer: Sequence[str] = (),
    fixed: Mapping[str, str] | None = None,
) -> Causality:
    """Assign causality to every bond of ``bg`` with SCAP.

    Parameters
    ----------
    bg : BondGraph
        The model; it is validated first.
    prefer : sequence of str, optional
        Storages to offer integral causality first, before the others in
        element order. Use it to choose which storage becomes dependent.
    fixed : mapping of str to str, optional
        Resistors whose law can only be evaluated one way: name ->
        ``"e"`` (resistance form, e = law(f)) or ``"f"`` (conductance form).

    Returns
    -------
    Causality

    Raises
    ------
    ModelError
        If the graph is not valid.
    CausalConflictError
        If fixed causalities contradict each other; the message names the
        junction, the elements and the causal path.

    Examples
    --------
    Two inertias on one shaft: the second is dependent.

    >>> from bondgraph import BondGraph, assign_causality
    >>> bg = BondGraph().add("T", "Se").add("w", "1")
    >>> _ = bg.add("J1", "I", value=1.0).add("J2", "I", value=3.0)
    >>> for a, b in [("T", "w"), ("w", "J1"), ("w", "J2")]:
    ...     _ = bg.connect(a, b)
    >>> c = assign_causality(bg)
    >>> c.integral, c.dependent, c.outcome
    (('J1',), ('J2',), 'dependent')
    """
    check_model("assign_causality", bg)
    prefer = check_storages("assign_causality", bg, prefer)
    if fixed is not None and (
        not isinstance(fixed, Mapping)
        or not all(isinstance(k, str) and v in (EFFORT, FLOW) for k, v in fixed.items())
    ):
        raise ModelError(f"assign_causality: fixed expected a mapping of element names to 'e' or 'f', found {fixed!r}")
    bg = bg.validate().snapshot()
    _warn_open_ports(bg)
    with paused_collector():
        return _assign(bg, prefer, fixed)


def _assign(bg: BondGraph, prefer: Sequence[str], fixed: Mapping[str, str] | None) -> Causality:
    solver = _Solver(bg)
    fixed = dict(fixed or {})
    unknown = sorted(set(fixed) - set(solver.elements))
    if unknown:
        raise ModelError(f"fixed causality given for unknown element(s) {', '.join(unknown)}")
    kinds = {e.kind: e.spec for e in bg.elements}
    fixed_roles = {kind: spec.fixed_role for kind, spec in kinds.items() if spec.fixed_role is not None}
    sources = [e.name for e in bg.elements if e.kind in fixed_roles]
    for name in sources:
        solver.fixed[name] = fixed_roles[solver.elements[name].kind]
    solver.fixed.update(fixed)

    for name in sources:  # steps 1 and 2: sources, then fixed laws
        _fix(solver, name)
    for name in fixed:
        _fix(solver, name)

    integral_roles = {kind: spec.integral_role or EFFORT for kind, spec in kinds.items() if spec.is_storage}
    resistors = {kind for kind, spec in kinds.items() if spec.is_resistor}
    storages = [e.name for e in bg.elements if e.kind in integral_roles]
    role_of = {name: integral_roles[solver.elements[name].kind] for name in storages}
    preferred_set = set(prefer)
    ranked = [n for n in prefer if n in role_of] + [n for n in storages if n not in preferred_set]
    at = solver.at
    decisions = [(at[n][0], n, role_of[n], False) for n in ranked]  # step 3
    decisions += [(at[e.name][0], e.name, EFFORT, True) for e in bg.elements if e.kind in resistors]  # step 4
    decisions += [(i, tail, EFFORT, True) for i, (tail, _) in enumerate(solver.ends)]  # step 5
    chosen = _choose(solver, decisions)

    integral, dependent = [], []
    paths: dict[str, tuple[str, ...]] = {}
    for name in storages:
        (i,) = at[name]
        if (solver.setter[i] == name) == (role_of[name] == EFFORT):
            integral.append(name)
        else:
            dependent.append(name)
            paths[name] = (*solver.origin(i), name)
    choices = []
    for position in chosen:
        i, name, _, counts = decisions[position]
        if counts:
            at_resistor = solver.elements[name].kind in resistors and at[name] == [i]
            choice = Choice(i + 1, name if at_resistor else None)
            choices.append(choice)
            paths[choice.label] = (name,)

    setter = solver.setter
    return Causality(
        model=bg,
        effort_setter=BondMap(setter),  # type: ignore[arg-type]
        stroke=BondMap([head if by == tail else tail for by, (tail, head) in zip(setter, solver.ends)]),
        integral=tuple(integral),
        dependent=tuple(dependent),
        choices=tuple(choices),
        paths=FrozenMap(paths),
        fixed=tuple(fixed),
    )


MAX_BACKTRACKS = 10_000


def _choose(solver: _Solver, decisions: list[tuple[int, str, str, bool]]) -> list[int]:
    """Make the free choices of SCAP in order, backtracking when one leads to a dead end.

    Each decision offers its preferred role first. Propagation almost always
    settles a choice for good; only when a later bond can take neither role
    (possible around loops of junctions) are earlier choices revisited.
    Returns the positions of the decisions that were free choices.
    """
    stack: list[tuple[int, int, int]] = []  # (position, option taken, trail mark)
    position, first_option, backtracks = 0, 0, 0
    while position < len(decisions):
        i, name, preferred, _ = decisions[position]
        if solver.setter[i] is not None and first_option == 0:
            position += 1
            continue
        for option in range(first_option, 2):
            mark = len(solver.trail)
            if solver.trial(i, name, preferred if option == 0 else _opposite(preferred), (name, None)):
                stack.append((position, option, mark))
                position, first_option = position + 1, 0
                break
        else:
            backtracks += 1
            while stack:
                previous, option, mark = stack.pop()
                solver.undo(mark)
                if option == 0:
                    position, first_option = previous, 1
                    break
            else:
                raise _dead_end(solver, name, "no assignment of the free choices satisfies every junction")
            if backtracks > MAX_BACKTRACKS:
                raise _dead_end(solver, name, f"no causality found after {MAX_BACKTRACKS} backtracks")
    return [p for p, _, _ in stack]


def _dead_end(solver: _Solver, name: str, reason: str) -> CausalConflictError:
    return CausalConflictError(
        f"causal conflict near {name!r}: {reason}; the junction structure over-constrains the bonds "
        "(a loop of junctions with no storage or resistor to take the remaining causality); "
        "add a storage or a resistor to the loop",
        junction=name,
        elements=(name,),
        path=name,
    )


def _fix(solver: _Solver, name: str) -> None:
    (i,) = solver.at[name]
    role = solver.fixed[name]
    try:
        solver.assign(i, name, role, (name, None))
    except _ConflictError as conflict:
        raise _conflict_error(solver, conflict, name) from None


def _conflict_error(solver: _Solver, conflict: _ConflictError, newcomer: str) -> CausalConflictError:
    at = conflict.at
    if solver.elements[at].spec.is_one_port:  # a fixed element forced the wrong way
        chain = solver.origin(conflict.bonds[0])
        left, junction, right = chain, (chain[-1] if chain else at), [at]
    else:
        chains = [[n for n in solver.origin(j) if n != at] for j in conflict.bonds]
        chains = [c for c in chains if c]
        left = chains[0] if chains else []
        right = chains[-1] if len(chains) > 1 else [newcomer]
        left, junction, right = [*left, at], at, right
    path = " -> ".join(left) + " <- " + " <- ".join(reversed(right))
    origins = list(dict.fromkeys([left[0], right[0]]))
    hint = _hint({solver.elements[n].spec.rule for n in origins}, set(left + right), solver)
    return CausalConflictError(
        f"causal conflict at {junction!r}: {conflict.reason} (causal path {path}); "
        f"the fixed causalities of {' and '.join(repr(o) for o in origins)} contradict each other. {hint}",
        junction=junction,
        elements=origins,
        path=path,
    )


def _hint(rules: set[CausalRule], on_path: set[str], solver: _Solver) -> str:
    through_gyrator = any(solver.elements[n].spec.rule is CausalRule.GYRATOR for n in on_path)
    note = " (an effort source behind a gyrator acts as a flow source, and back)" if through_gyrator else ""
    return _advice(rules) + note


def _advice(rules: set[CausalRule]) -> str:
    efforts = CausalRule.EFFORT_SOURCE in rules
    flows = CausalRule.FLOW_SOURCE in rules
    if efforts and not flows:
        return (
            "Two ideal effort sources fix the same effort: add an internal resistance "
            "(or a compliance) between them, or remove one."
        )
    if flows and not efforts:
        return (
            "Two ideal flow sources fix the same flow: add a parallel resistance "
            "(or an inertia) between them, or remove one."
        )
    if CausalRule.FREE in rules:
        return "A resistor whose law works one way only is forced the other way: rewrite its law or the model."
    return "Remove one of the sources, or put a storage or resistance between them."


def _check_causality(bg: BondGraph, causality: Causality) -> None:
    problems = []
    for bond in bg.bonds:
        end = causality.stroke.get(bond.number)
        if end not in (bond.tail, bond.head):
            problems.append(
                f"bond {bond.number} ({bond.tail} -> {bond.head}): expected the stroke at "
                f"{bond.tail!r} or {bond.head!r}, found {end!r}"
            )
    if problems:
        raise ModelError.collected(
            [f"the causality given does not belong to model {bg.name!r}: {p}" for p in problems]
        )


def causality_or_reason(
    bg: BondGraph, causality: Causality | None = None
) -> tuple[Causality | None, str | None]:
    """``causality`` checked against ``bg`` (or assigned), or None and why not, for drawings."""
    if causality is not None:
        _check_causality(bg, causality)
        return causality, None
    try:
        return assign_causality(bg), None
    except CausalConflictError as error:
        return None, str(error)
    except ModelError as error:
        return None, f"causality not assigned: {error}"


def _warn_open_ports(bg: BondGraph) -> None:
    """An :class:`~bondgraph.errors.OpenPortWarning` when ports of the components are joined to nothing."""
    found = bg.open_ports()
    if found:
        shown = ", ".join(found[:10]) + (f" and {len(found) - 10} more" if len(found) > 10 else "")
        warnings.warn(
            OpenPortWarning(
                f"model {bg.name!r}: ports {shown} of its components are joined to no bond; an open port adds "
                "nothing to its junction (no effort at a 1-junction, no flow at a 0-junction): bond it, or "
                "end it with a source of value 0 to say so",
                found,
            ),
            stacklevel=3,
        )
