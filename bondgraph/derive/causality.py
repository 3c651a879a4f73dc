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

This is the first assignment only: where the derivation chooses again
(storages that a ring of junctions ties, a resistor law that works one way,
the dependent storages whose elimination stays regular), the causality a user
sees is the one it chose (:mod:`bondgraph.derive.assignment`).
"""

from __future__ import annotations

import warnings
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from operator import attrgetter

import numpy as np

from ..bulk import paused_collector
from ..elements import KINDS, CausalCode, CausalRule, FrozenMap
from ..errors import CausalConflictError, ModelError, OpenPortWarning
from ..model import Bond, BondGraph
from ..variables import EFFORT, FLOW
from .located import locations

__all__ = ["BondMap", "Causality", "Choice", "EFFORT", "FLOW", "scap", "warn_open_ports"]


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
        Elements given a fixed causality because their law works one way only
        (or because the caller fixed it).
    paths : mapping of str to tuple of str
        For each dependent storage and each arbitrary choice, the causal path
        that decided it (element names, from the origin to the element).
    coupled : tuple of str
        Storages made dependent after SCAP had left them integral: a loop of
        junctions ties them to other storages without resistance, and the
        loop was singular.
    kept_integral : tuple of str
        Storages kept integral against the element order, because the other
        choice divides by an expression of the states that can vanish.
    """

    model: BondGraph
    effort_setter: Mapping[int, str]
    stroke: Mapping[int, str]
    integral: tuple[str, ...]
    dependent: tuple[str, ...]
    choices: tuple[Choice, ...]
    paths: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    fixed: tuple[str, ...] = ()
    coupled: tuple[str, ...] = ()
    kept_integral: tuple[str, ...] = ()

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
        """A few lines: states, dependent storages (and why), algebraic loops."""
        lines = [f"order {self.order}: integral storages {', '.join(self.integral) or '(none)'}"]
        for name in self.dependent:
            where = locations(self.model, [name])
            if name in self.coupled:
                why = "a loop of junctions ties it to other storages without resistance"
            else:
                why = "set by " + " -> ".join(self.paths.get(name, ()))
            lines.append(f"dependent storage {name} (derivative causality, {why}) {where}".rstrip())
        for name in self.kept_integral:
            lines.append(
                f"integral storage {name} (kept integral against the element order: the other choice "
                f"divides by an expression of the states that can vanish) {locations(self.model, [name])}".rstrip()
            )
        for name in self.arbitrary:
            lines.append(f"algebraic loop broken at {name} {locations(self.model, [name])}".rstrip())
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


_PLAIN, _SINGLE_FLOW, _SINGLE_EFFORT, _TRANSFORMER, _GYRATOR, _FIXED = (
    int(code) for code in (
        CausalCode.NONE, CausalCode.SINGLE_FLOW, CausalCode.SINGLE_EFFORT,
        CausalCode.PASS, CausalCode.TURN, CausalCode.FIXED,
    )
)
"""The codes of the element table (:class:`~bondgraph.elements.CausalCode`), as plain integers for the loop."""
_NONE = -1


class _Solver:
    """SCAP's bookkeeping on integers: elements and bonds by position, an undo trail.

    ``setter[j]`` is the position of the element that sets the effort of
    bond ``j`` (``_NONE`` while it is free); ``efforts[x]`` and ``flows[x]``
    count the bonds of element ``x`` on which it sets the effort and the
    flow. The bonds of element ``x`` are ``adjacent[first[x]:first[x + 1]]``.
    """

    def __init__(self, bg: BondGraph) -> None:
        self.bg = bg
        elements = bg.elements
        self.names: list[str] = list(map(attrgetter("name"), elements))
        self.kinds: list[str] = list(map(attrgetter("kind"), elements))
        self.specs = {kind: KINDS[kind] for kind in set(self.kinds)}
        tail_array, head_array = bg.end_positions()
        count, n_bonds = len(elements), len(tail_array)
        self.tails: list[int] = tail_array.tolist()
        self.heads: list[int] = head_array.tolist()
        ends = np.empty(2 * n_bonds, dtype=np.int64)
        ends[0::2], ends[1::2] = tail_array, head_array
        self.adjacent: list[int] = (np.argsort(ends, kind="stable") >> 1).tolist()
        first = np.zeros(count + 1, dtype=np.int64)
        np.cumsum(np.bincount(ends, minlength=count), out=first[1:])
        self.first: list[int] = first.tolist()
        self.setter = [_NONE] * n_bonds
        self.cause_by = [_NONE] * n_bonds  # the element whose choice or rule set the bond
        self.cause_from = [_NONE] * n_bonds  # the bond whose causality implied it
        self.efforts = [0] * count
        self.flows = [0] * count
        self.fixed: dict[int, str] = {}
        self.trail: list[int] = []
        codes = {kind: int(spec.causal_code) for kind, spec in self.specs.items()}
        self.code = bytearray(map(codes.__getitem__, self.kinds))
        self.tables = (
            self.setter, self.tails, self.heads, self.code, self.first, self.adjacent,
            self.efforts, self.flows, self.cause_by, self.cause_from, self.trail.append,
        )

    def index(self, names: Sequence[str]) -> list[int]:
        """The positions of ``names`` (a few: a dict of all names is built for them)."""
        if not names:
            return []
        position = {name: i for i, name in enumerate(self.names)}
        return [position[name] for name in names]

    def fix(self, x: int, role: str) -> None:
        """Element ``x`` takes only causality ``role`` on its bond."""
        self.fixed[x] = role
        if self.code[x] == _PLAIN and self.first[x + 1] - self.first[x] == 1:
            self.code[x] = _FIXED

    def other(self, j: int, x: int) -> int:
        """The element at the other end of bond ``j`` from ``x``."""
        tail = self.tails[j]
        return self.heads[j] if tail == x else tail

    def role(self, j: int, x: int) -> str | None:
        by = self.setter[j]
        if by == _NONE:
            return None
        return EFFORT if by == x else FLOW

    def assign(self, i: int, by: int, who: int, trigger: int = _NONE) -> None:
        """Let element ``by`` set the effort on bond ``i`` (decided by ``who``); propagate."""
        queue = [(i, by, who, trigger)]
        setter, tails, heads, code, first, adjacent, efforts, flows, cause_by, cause_from, push = self.tables
        implied, extend, add = self._implied, queue.extend, queue.append
        position = 0
        while position < len(queue):
            j, by, who, trigger = queue[position]
            position += 1
            current = setter[j]
            if current != _NONE:
                if current != by:
                    raise _ConflictError(self.names[who], (j,), "its bond is already given the other causality")
                continue
            tail, head = tails[j], heads[j]
            setter[j] = by
            cause_by[j] = who
            cause_from[j] = trigger
            push(j)
            if by == tail:
                efforts[tail] += 1
                flows[head] += 1
            else:
                flows[tail] += 1
                efforts[head] += 1
            # a junction or two-port whose own rule set this bond has already given its other bonds
            # their roles (queued): asking it again finds nothing new, so only the far end is asked
            own = who if trigger != _NONE else _NONE
            for end in (tail, head):
                kind = code[end]
                if not kind or end == own:
                    continue
                if kind > _SINGLE_EFFORT:
                    extend(implied(end, j))
                    continue
                # a junction: the common rule, inline because it is most of the work
                low, high = first[end], first[end + 1]
                single = flows[end] if kind == _SINGLE_FLOW else efforts[end]
                free = high - low - efforts[end] - flows[end]
                if single > 1 or not free or (not single and free > 1):
                    if single > 1 or not (free or single):
                        raise self._junction_conflict(end)
                    continue
                # the remaining bonds take the other role than the single one, or the last bond takes it
                if (kind == _SINGLE_FLOW) == (single == 1):
                    for k in adjacent[low:high]:
                        if setter[k] == _NONE:
                            add((k, end, end, j))
                else:
                    for k in adjacent[low:high]:
                        if setter[k] == _NONE:
                            add((k, heads[k] if tails[k] == end else tails[k], end, j))

    def _junction_conflict(self, x: int) -> _ConflictError:
        """Why junction ``x`` cannot take the causality its bonds now have (more than one, or no, single bond)."""
        code = self.code[x]
        bonds = self.adjacent[self.first[x]:self.first[x + 1]]
        single = FLOW if code == _SINGLE_FLOW else EFFORT
        clash = [j for j in bonds if self.role(j, x) == single]
        if clash:
            return _ConflictError(self.names[x], clash, f"more than one bond sets the {self._common(x)}")
        return _ConflictError(self.names[x], bonds, f"no bond sets the {self._common(x)}")

    def _implied(self, x: int, trigger: int) -> list[tuple[int, int, int, int]]:
        """What the rule of two-port or fixed one-port ``x`` implies now that bond ``trigger`` is set."""
        code, setter = self.code[x], self.setter
        bonds = self.adjacent[self.first[x]:self.first[x + 1]]
        if code in (_TRANSFORMER, _GYRATOR):
            free_bonds = [j for j in bonds if setter[j] == _NONE]
            if len(free_bonds) != 1:
                return []
            (j,) = free_bonds
            sets_effort = (setter[trigger] == x) == (code == _GYRATOR)
            return [(j, x if sets_effort else self.other(j, x), x, trigger)]
        if self.role(trigger, x) != self.fixed[x]:
            reason = "its bond is forced into the opposite of its fixed causality"
            raise _ConflictError(self.names[x], (trigger,), reason)
        return []

    def _common(self, x: int) -> str:
        return _common(self.bg.element(self.names[x]).spec.common)

    def undo(self, mark: int) -> None:
        trail, setter, tails, heads = self.trail, self.setter, self.tails, self.heads
        efforts, flows = self.efforts, self.flows
        while len(trail) > mark:
            j = trail.pop()
            tail, head = tails[j], heads[j]
            if setter[j] == tail:
                efforts[tail] -= 1
                flows[head] -= 1
            else:
                flows[tail] -= 1
                efforts[head] -= 1
            setter[j] = _NONE

    def trial(self, i: int, by: int, who: int) -> bool:
        mark = len(self.trail)
        try:
            self.assign(i, by, who)
        except _ConflictError:
            self.undo(mark)
            return False
        return True

    def origin(self, i: int) -> list[str]:
        """The chain of elements whose choices forced bond ``i``, origin first."""
        chain: list[str] = []
        seen: set[int] = set()
        while i != _NONE and i not in seen:
            seen.add(i)
            who, i = self.cause_by[i], self.cause_from[i]
            if who != _NONE and (not chain or chain[-1] != self.names[who]):
                chain.append(self.names[who])
        return chain[::-1]


def _common(common: str | None) -> str:
    return "common effort" if common == EFFORT else "common flow"


def scap(bg: BondGraph, prefer: Sequence[str] = (), fixed: Mapping[str, str] | None = None) -> Causality:
    """SCAP's assignment of causality to every bond of ``bg``, a validated snapshot.

    Parameters
    ----------
    bg : BondGraph
        The model, validated and frozen (``bg.validate().snapshot()``).
    prefer : sequence of str, optional
        Storages to offer integral causality first, before the others in
        element order.
    fixed : mapping of str to str, optional
        Elements whose causality is fixed: name -> ``"e"`` (it sets the
        effort on its bond) or ``"f"``. For a resistor whose law works one
        way only, ``"e"`` is the resistance form ``e = law(f)``.

    Raises
    ------
    ModelError
        If ``fixed`` names an element the model does not have.
    CausalConflictError
        If fixed causalities contradict each other; the message names the
        junction, the elements and the causal path.
    """
    with paused_collector():
        return _assign(bg, prefer, fixed)


def _assign(bg: BondGraph, prefer: Sequence[str], fixed: Mapping[str, str] | None) -> Causality:
    solver = _Solver(bg)
    names, kinds, specs = solver.names, solver.kinds, solver.specs
    fixed = dict(fixed or {})
    unknown = sorted(set(fixed) - set(names)) if fixed else []
    if unknown:
        raise ModelError(f"fixed causality given for unknown element(s) {', '.join(unknown)}")
    fixed_roles = {kind: spec.fixed_role for kind, spec in specs.items() if spec.fixed_role is not None}
    sources = [x for x, kind in enumerate(kinds) if kind in fixed_roles]
    for x in sources:
        solver.fix(x, fixed_roles[kinds[x]])
    chosen_fixed = solver.index(list(fixed))
    for x, role in zip(chosen_fixed, fixed.values()):
        solver.fix(x, role)

    for x in sources + chosen_fixed:  # steps 1 and 2: sources, then fixed laws
        _fix(solver, x)

    integral_roles = {kind: spec.integral_role or EFFORT for kind, spec in specs.items() if spec.is_storage}
    resistor_kinds = {kind for kind, spec in specs.items() if spec.is_resistor}
    storages = [x for x, kind in enumerate(kinds) if kind in integral_roles]
    prefers_effort = {x: integral_roles[kinds[x]] == EFFORT for x in storages}
    preferred = [x for x in solver.index(prefer) if x in prefers_effort]
    ranked = preferred + [x for x in storages if x not in set(preferred)] if preferred else storages
    resistors = [x for x, kind in enumerate(kinds) if kind in resistor_kinds]
    decisions = _Decisions(solver, ranked, [prefers_effort[x] for x in ranked], resistors)
    chosen = _choose(solver, decisions)

    setter, first, adjacent = solver.setter, solver.first, solver.adjacent
    integral, dependent = [], []
    paths: dict[str, tuple[str, ...]] = {}
    for x in storages:
        i = adjacent[first[x]]
        if (setter[i] == x) == prefers_effort[x]:
            integral.append(names[x])
        else:
            dependent.append(names[x])
            paths[names[x]] = (*solver.origin(i), names[x])
    is_resistor = set(resistors)
    choices = []
    for position in chosen:
        if position >= decisions.storages:
            i, x, _ = decisions.at(position)
            at_resistor = x in is_resistor and adjacent[first[x]] == i
            choice = Choice(i + 1, names[x] if at_resistor else None)
            choices.append(choice)
            paths[choice.label] = (names[x],)

    tails, heads = solver.tails, solver.heads
    return Causality(
        model=bg,
        effort_setter=BondMap([names[x] for x in setter]),
        stroke=BondMap([names[h if x == t else t] for x, t, h in zip(setter, tails, heads)]),
        integral=tuple(integral),
        dependent=tuple(dependent),
        choices=tuple(choices),
        paths=FrozenMap(paths),
        fixed=tuple(fixed),
    )


class _Decisions:
    """SCAP's free choices in order: storages (step 3), resistors (step 4), then every bond (step 5).

    Decision ``p`` offers a bond (``bonds[p]``, or bond ``p - len(bonds)``
    in step 5) to an element, which sets its
    effort in the preferred option: integral causality for a storage,
    resistance causality for a resistor, the tail for a bond.
    """

    def __init__(self, solver: _Solver, storages: list[int], prefers_effort: list[bool], resistors: list[int]) -> None:
        self.solver = solver
        self.elements = storages + resistors
        self.prefers_effort = prefers_effort + [True] * len(resistors)
        first, adjacent = solver.first, solver.adjacent
        self.bonds = [adjacent[first[x]] for x in self.elements]
        self.storages = len(storages)
        self.total = len(self.elements) + len(solver.tails)

    def at(self, position: int) -> tuple[int, int, int]:
        """Decision ``position``: its bond, its element, and the element that sets the effort if preferred."""
        known = len(self.bonds)
        if position >= known:
            i = position - known
            tail = self.solver.tails[i]
            return i, tail, tail
        i, x = self.bonds[position], self.elements[position]
        return i, x, x if self.prefers_effort[position] else self.solver.other(i, x)


MAX_BACKTRACKS = 10_000


def _choose(solver: _Solver, decisions: _Decisions) -> list[int]:
    """Make the free choices of SCAP in order, backtracking when one leads to a dead end.

    Each decision offers its preferred role first. Propagation almost always
    settles a choice for good; only when a later bond can take neither role
    (possible around loops of junctions) are earlier choices revisited.
    Returns the positions of the decisions that were free choices.
    """
    stack: list[tuple[int, int, int]] = []  # (position, option taken, trail mark)
    position, first_option, backtracks = 0, 0, 0
    setter, known, total = solver.setter, decisions.bonds, decisions.total
    offered = len(known)
    while position < total:
        if first_option == 0:
            if position >= offered:  # step 5: on to the next free bond, if any
                try:
                    position = offered + setter.index(_NONE, position - offered)
                except ValueError:
                    break
            elif setter[known[position]] != _NONE:
                position += 1
                continue
        i, x, by = decisions.at(position)
        for option in range(first_option, 2):
            mark = len(solver.trail)
            if solver.trial(i, by if option == 0 else solver.other(i, by), x):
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
                raise _dead_end(solver.names[x], "no assignment of the free choices satisfies every junction")
            if backtracks > MAX_BACKTRACKS:
                raise _dead_end(solver.names[x], f"no causality found after {MAX_BACKTRACKS} backtracks")
    return [p for p, _, _ in stack]


def _dead_end(name: str, reason: str) -> CausalConflictError:
    return CausalConflictError(
        f"causal conflict near {name!r}: {reason}; the junction structure over-constrains the bonds "
        "(a loop of junctions with no storage or resistor to take the remaining causality); "
        "add a storage or a resistor to the loop",
        junction=name,
        elements=(name,),
        path=name,
        names=(name,),
    )


def _fix(solver: _Solver, x: int) -> None:
    i = solver.adjacent[solver.first[x]]
    by = x if solver.fixed[x] == EFFORT else solver.other(i, x)
    try:
        solver.assign(i, by, x)
    except _ConflictError as conflict:
        raise _conflict_error(solver, conflict, solver.names[x]) from None


def _conflict_error(solver: _Solver, conflict: _ConflictError, newcomer: str) -> CausalConflictError:
    at, element = conflict.at, solver.bg.element
    if element(at).spec.is_one_port:  # a fixed element forced the wrong way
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
    hint = _hint({element(n).spec.rule for n in origins}, set(left + right), solver.bg)
    return CausalConflictError(
        f"causal conflict at {junction!r}: {conflict.reason} (causal path {path}); "
        f"the fixed causalities of {' and '.join(repr(o) for o in origins)} contradict each other. {hint}",
        junction=junction,
        elements=origins,
        path=path,
        names=dict.fromkeys([junction, *left, *reversed(right)]),
    )


def _hint(rules: set[CausalRule], on_path: set[str], bg: BondGraph) -> str:
    through_gyrator = any(bg.element(n).spec.rule is CausalRule.GYRATOR for n in on_path)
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


def warn_open_ports(bg: BondGraph) -> None:
    """An :class:`~bondgraph.errors.OpenPortWarning` when ports of the components are joined to nothing.

    The stages that assign causality (:func:`~bondgraph.assign_causality`,
    :func:`~bondgraph.derive_equations`, :func:`~bondgraph.sparse_linearize`)
    warn once, at the caller's line.
    """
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
            stacklevel=4,  # this function, the stage, its error-locating wrapper, the caller
        )
