"""Ordered causal substitution, written once over an algebra.

Every bond variable is computed once, by the element that the causality says
computes it, with the law the element table gives its kind, in dependency
order (an iterative Tarjan search). A strongly connected set of bond
variables is an algebraic loop: it is solved over its cut variables only.
Storages in derivative causality get a named rate each; once every state's
rate is known in terms of them, one linear system in those rates alone is
solved (the reflected-inertia, or mass-matrix, system), so its size is the
number of dependent storages.

What a value is, and how to add, differentiate and solve, is the algebra's
business: :mod:`bondgraph.derive.symbolic` works in sympy expressions,
:mod:`bondgraph.derive.sparse` in sparse linear forms with numbers.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any, Protocol

import networkx as nx

from ..checks import refusal
from ..elements import BondEnd, Element, Rule, StorageLaw, Variable, opposite
from ..errors import AlgebraicLoopError, CausalConflictError, ModelError
from ..model import BondGraph
from ..variables import BOND_QUANTITIES, bond_variable, port_variable
from .causality import Causality, scap
from .symbols import state_name

__all__ = [
    "Algebra",
    "DependentStorage",
    "AlgebraicLoop",
    "NonlinearSystemError",
    "SingularLoopError",
    "Substituted",
    "substitute_causally",
    "substitute_choosing",
    "singular",
]


class NonlinearSystemError(AlgebraicLoopError):
    """A system of loop or mass-matrix equations that is not linear in its unknowns."""


class SingularLoopError(AlgebraicLoopError):
    """A linear algebraic loop with no unique solution, and the storages whose states it ties.

    Attributes
    ----------
    storages : tuple of str
        Storages in integral causality whose states enter the loop's equations:
        coupled without resistance, one of them should be dependent.
    """

    def __init__(self, message: str, variables: Sequence[str], storages: Sequence[str]) -> None:
        super().__init__(message, variables)
        self.storages = tuple(storages)


class Algebra(Protocol):
    """The values the substitution computes with, and the operations it needs."""

    def zero(self) -> Any: ...

    def total(self, terms: list[Any]) -> Any: ...

    def parameter(self, element: Element) -> Any: ...

    def source(self, element: Element) -> Any: ...

    def state(self, name: str) -> Any: ...

    def apply(self, element: Element, law_field: str, argument: Any) -> Any: ...

    def apply_inverse(self, element: Element, law_field: str, value: Any) -> Any: ...

    def rate(self, state: str) -> Any:
        """The unknown ``d(state)/dt``."""

    def rates_in(self, value: Any) -> set[str]:
        """The states whose unknown rate ``value`` contains."""

    def time_derivative(self, value: Any) -> Any:
        """``d(value)/dt`` through the state rates and input derivatives."""

    def has_derivatives(self, value: Any) -> bool:
        """True when ``value`` holds state rates or input derivatives."""

    def has_unknowns(self, value: Any) -> bool:
        """True when ``value`` holds loop unknowns not yet solved."""

    def inputs_in(self, value: Any) -> tuple[str, ...]: ...

    def states_in(self, value: Any) -> set[str]: ...

    def unknown(self, variable: Variable | str) -> Any: ...

    def substitute(self, value: Any, pairs: Sequence[tuple[Any, Any]]) -> Any: ...

    def solved(self, pairs: Sequence[tuple[Any, Any]]) -> None:
        """A loop's unknowns are now ``pairs``' values: put them in what the algebra keeps of its own.

        That is the residuals of laws inverted numerically inside the loop,
        which were written while the loop's unknowns were still unknown.
        """

    def settle(self, value: Any) -> Any:
        """``value`` with terms that cancel removed (so that cancelled unknowns are gone)."""

    def combine(self, text: str, expression: Any, values: Mapping[Any, Any]) -> Any:
        """An output expression (parsed from ``text``) with its bond variables' and states' ``values``."""

    def solve_linear(
        self, residuals: list[Any], unknowns: list[Any], names: list[str], what: str
    ) -> tuple[list[Any], Any]:
        """Solve ``residuals = 0``; raise :class:`NonlinearSystemError` if not linear."""

    def solve_nonlinear(
        self, residuals: list[Any], unknowns: list[Any], names: list[str]
    ) -> tuple[list[Any], bool]:
        """A solution, and True when it is implicit (found numerically later)."""


@dataclass(frozen=True)
class DependentStorage:
    """A storage in derivative causality and the constraint that fixes it.

    Attributes
    ----------
    name : str
        The storage element.
    variable : str
        Its energy variable (``J2.p``).
    constraint : sympy.Expr
        The energy variable as a function of the states and inputs.
    inputs : tuple of str
        Inputs whose time derivative the model needs because of it.
    """

    name: str
    variable: str
    constraint: Any
    inputs: tuple[str, ...] = ()

    def __str__(self) -> str:
        import sympy

        text = f"{self.variable} = {sympy.sstr(self.constraint)}"
        if self.inputs:
            text += f" (needs d/dt of {', '.join(self.inputs)})"
        return text


@dataclass(frozen=True)
class AlgebraicLoop:
    """An algebraic loop and how it was solved.

    Attributes
    ----------
    elements : tuple of str
        The arbitrary choices (resistors or bonds) inside the loop.
    variables : tuple of str
        The loop variables solved for (bond variables such as ``f5``).
    solution : tuple of sympy.Expr
        Their values in terms of states and inputs; for an implicit loop the
        unknowns ``z_...`` themselves, found numerically (see
        :attr:`StateEquations.residuals`).
    implicit : bool
        True when the loop is nonlinear and solved by Newton iteration
        inside the right-hand side.
    """

    elements: tuple[str, ...]
    variables: tuple[str, ...]
    solution: tuple[Any, ...]
    implicit: bool = False


@dataclass(frozen=True)
class Substituted:
    """What the substitution found, in the algebra's values.

    Attributes
    ----------
    states : tuple of str
        Integral storages' energy variables, then auxiliary states.
    rates : tuple
        ``d(state)/dt`` for each state, dependent storages eliminated.
    outputs : tuple
        The value of each output asked for.
    mass : object or None
        The matrix of the mass-matrix system, when one was solved.
    dependent : tuple of DependentStorage
    loops : tuple of AlgebraicLoop
    """

    states: tuple[str, ...]
    rates: tuple[Any, ...]
    outputs: tuple[Any, ...]
    mass: Any
    dependent: tuple[DependentStorage, ...]
    loops: tuple[AlgebraicLoop, ...]


def check_coordinates(coordinates: str) -> None:
    """Refuse anything but ``"energy"`` or ``"coenergy"`` state coordinates."""
    if not isinstance(coordinates, str) or coordinates not in ("energy", "coenergy"):
        raise refusal("coordinates", "'energy' or 'coenergy'", coordinates, error=ModelError,
                      wrong=not isinstance(coordinates, str))


def causality_of(
    model: BondGraph,
    causality: Causality | None,
    *,
    prefer: Sequence[str] = (),
    fixed: Callable[[], Mapping[str, str]] | None = None,
) -> Causality:
    """``causality`` if it belongs to ``model``; SCAP's (with ``fixed()`` laws) if None."""
    if causality is None:
        return scap(model, prefer, fixed() if fixed else None)
    if not causality.model.same_as(model):
        raise ModelError(
            f"the causality given belongs to another bond graph: expected one of model {model.name!r} "
            f"as it is now, found one of {causality.model.name!r} with "
            f"{len(causality.model)} elements and {len(causality.model.bonds)} bonds"
        )
    return causality


def substitute_choosing(
    model: BondGraph,
    causality: Causality | None,
    outputs: Sequence[str],
    algebra_for: Callable[[list[str]], Algebra],
    *,
    prefer: Sequence[str] = (),
    fixed: Callable[[], Mapping[str, str]] | None = None,
) -> tuple[Causality, Algebra, Substituted]:
    """Substitute under ``causality`` (assigned if None), choosing again where SCAP was greedy.

    SCAP can give integral causality to storages that a loop of junctions
    couples without resistance (capacitors in parallel through junctions): the
    loop then turns out singular. Then one of the storages it ties (the last
    by name, so the choice does not depend on the element order) is made
    dependent and the causality assigned again, until the loop is gone. This
    is the one place where that choice is made: both derivations substitute
    through it, and :func:`bondgraph.assign_causality` returns what it chose.

    Returns
    -------
    tuple
        The causality used (its ``coupled`` the storages made dependent this
        way), its algebra, and what the substitution found.
    """
    given = causality is not None
    base = dict(fixed()) if fixed is not None else {}
    causality = causality_of(model, causality, prefer=prefer, fixed=lambda: base)
    chosen: dict[str, str] = {}
    first: SingularLoopError | None = None
    while True:
        states = [state_name(model.element(n)) for n in causality.integral] + [a.name for a in model.aux_states]
        algebra = algebra_for(states)
        try:
            found = substitute_causally(model, causality, algebra, outputs)
        except SingularLoopError as error:
            first = first or error
            candidates = sorted(set(error.storages) - set(chosen))
            if given or not candidates:
                raise first from None
            storage = candidates[-1]
            role = model.element(storage).spec.integral_role
            chosen[storage] = opposite(role or "e")
            try:
                causality = scap(model, prefer, {**base, **chosen})
            except CausalConflictError:
                raise first from None
        except AlgebraicLoopError:
            if first is None:
                raise
            raise first from None  # choosing again did not help: the singular loop is the cause
        else:
            if chosen:
                kept = tuple(n for n in causality.fixed if n not in chosen)
                causality = replace(causality, fixed=kept, coupled=tuple(chosen))
            return causality, algebra, found


def _second_derivatives(element: Element) -> ModelError:
    return ModelError(
        f"element {element.name!r}: derivative causality behind another derivative "
        "causality needs second derivatives; add a compliance or resistance",
        element=element.name,
    )


def singular(what: str, names: Sequence[str]) -> AlgebraicLoopError:
    """The error for a loop whose equations have no unique solution."""
    return AlgebraicLoopError(
        f"singular {what} in {', '.join(names)}: the loop gain is exactly 1, so its equations "
        "have no unique solution; check for negative or ideal elements, a source short-circuited "
        "by bare bonds, or a ring of junctions whose common effort or flow nothing fixes",
        names,
    )


@dataclass(frozen=True)
class _StateTarget:
    name: str


@dataclass(frozen=True)
class _DependentTarget:
    element: str


@dataclass(frozen=True)
class _ExpressionTarget:
    """An output written as an expression of states, inputs, bond variables and parameters."""

    text: str
    expression: Any  # sympy.Expr
    parts: tuple[tuple[Any, Variable | _StateTarget | _DependentTarget], ...]


_Target = Variable | _StateTarget | _DependentTarget | _ExpressionTarget


def substitute_causally(
    model: BondGraph, causality: Causality, algebra: Algebra, outputs: Sequence[str]
) -> Substituted:
    """Evaluate the state rates and ``outputs`` of ``model`` under ``causality`` in ``algebra``.

    Parameters
    ----------
    model : BondGraph
        A validated model (a snapshot).
    causality : Causality
        Its causality.
    algebra : Algebra
        The values to compute with.
    outputs : sequence of str
        Output names (see :func:`bondgraph.derive_equations`).

    Returns
    -------
    Substituted
    """
    return _Substitution(model, causality, algebra).run(list(outputs))


class _Substitution:
    """One run of the substitution; it is also the context the element laws see."""

    def __init__(self, model: BondGraph, causality: Causality, algebra: Algebra) -> None:
        self.model = model
        self.causality = causality
        self.algebra = algebra
        self.elements = {e.name: e for e in model.elements}
        self.values: dict[Variable, Any] = {}
        self.derivative_storages: list[DependentStorage] = []
        self.loops: list[AlgebraicLoop] = []
        self._ports = _ports(model, causality)
        self.states = [state_name(self.elements[n]) for n in causality.integral] + [
            a.name for a in model.aux_states
        ]
        self._dependent_bonds = {port.bond for name in causality.dependent for port in self._ports[name]}
        self._deferred: list[tuple[Element, Any, Any]] = []
        self._dependent_rates: dict[str, Any] = {}  # energy variable -> d/dt of its constraint
        self._rate_values: dict[str, Any] = {}  # state or dependent energy variable -> its rate
        self._negative: Callable[[Any], Any] | None = getattr(algebra, "negative", None)

    # -- the context of the element laws ----------------------------------------
    def parameter(self, element: Element) -> Any:
        return self.algebra.parameter(element)

    def source(self, element: Element) -> Any:
        return self.algebra.source(element)

    def zero(self) -> Any:
        return self.algebra.zero()

    def total(self, terms: list[Any]) -> Any:
        return self.algebra.total(terms)

    def negative(self, value: Any) -> Any:
        """``-1 * value``, by the algebra's ``negative`` when it has one (a faster way to the same value)."""
        return -1 * value if self._negative is None else self._negative(value)

    def state(self, element: Element) -> Any:
        return self.algebra.state(state_name(element))

    def apply(self, element: Element, law_field: str, argument: Any) -> Any:
        return self.algebra.apply(element, law_field, argument)

    def apply_inverse(self, element: Element, law_field: str, value: Any) -> Any:
        return self.algebra.apply_inverse(element, law_field, value)

    def dependent(self, element: Element, energy: Any) -> Any:
        """Record a storage in derivative causality; return the rate of its energy.

        Inside an algebraic loop the energy may still hold the loop's unknowns
        (two capacitors tied through junctions that also carry an inertia's
        flow): its rate is then a placeholder, formed once the loop is solved
        (:meth:`resolve_deferred`), when the unknowns may have cancelled.
        """
        if self.algebra.has_derivatives(energy):
            raise _second_derivatives(element)
        if self.algebra.has_unknowns(energy):
            placeholder = self.algebra.unknown(f"d({state_name(element)})/dt")
            self._deferred.append((element, energy, placeholder))
            return placeholder
        return self._rate_of_dependent(element, energy)

    def _rate_of_dependent(self, element: Element, energy: Any) -> Any:
        """The storage's rate: named, and solved with the others once every state's rate is known."""
        needed = self.algebra.inputs_in(energy)
        name = state_name(element)
        self.derivative_storages.append(DependentStorage(element.name, name, energy, needed))
        rate = self.algebra.time_derivative(energy)
        if not self.algebra.rates_in(rate):
            return rate  # no state's rate in it (held at zero, or driven by inputs): nothing to solve
        self._dependent_rates[name] = rate
        return self.algebra.rate(name)

    def resolve_deferred(self, pairs: list[tuple[Any, Any]]) -> list[tuple[Any, Any]]:
        """The rates of the storages deferred in a loop, now that its unknowns are ``pairs``."""
        resolved: list[tuple[Any, Any]] = []
        for element, energy, placeholder in self._deferred:
            settled = self.algebra.settle(self.algebra.substitute(self.algebra.substitute(energy, pairs), resolved))
            if self.algebra.has_derivatives(settled):
                raise _second_derivatives(element)
            if self.algebra.has_unknowns(settled):
                raise self._tied_to_loop(element)
            resolved.append((placeholder, self._rate_of_dependent(element, settled)))
        self._deferred.clear()
        return resolved

    def _tied_to_loop(self, element: Element) -> AlgebraicLoopError:
        one_way = [n for n in self.causality.fixed if self.elements[n].spec.is_resistor]
        cause = (
            f"; its causality is forced by the law of {', '.join(one_way)}, which is not strictly "
            "monotone and so works one way only"
            if one_way
            else ""
        )
        return AlgebraicLoopError(
            f"element {element.name!r} ({element.kind}) is in derivative causality and its "
            "energy depends on the unknowns of an algebraic loop, so its rate cannot be "
            f"formed without losing a term{cause}. Expected a dependent storage fixed by "
            "states and inputs only: give the loop a resistance or compliance of its own, "
            "or a monotone law",
            (element.name, *one_way),
        )

    # -- rules ------------------------------------------------------------------
    def ports(self, name: str) -> list[BondEnd]:
        return self._ports[name]

    def rule(self, variable: Variable) -> Rule:
        if variable.var == "e":
            who = self.causality.effort_setter[variable.bond]
        else:
            who = self.causality.stroke[variable.bond]
        element = self.elements[who]
        return element.spec.law.rule(element, variable, self.ports(who), self)

    # -- evaluation in dependency order ---------------------------------------
    def evaluate(self, wanted: Iterable[Variable]) -> None:
        """Compute ``wanted`` and what they depend on, strongly connected components first.

        An iterative Tarjan search over the bond-variable dependencies: each
        component comes out after everything it depends on, so it is
        evaluated on the spot; a component of more than one variable (or a
        variable that depends on itself) is an algebraic loop.
        """
        rules: dict[Variable, Rule] = {}
        index: dict[Variable, int] = {}
        low: dict[Variable, int] = {}
        on_stack: set[Variable] = set()
        stack: list[Variable] = []
        for root in wanted:
            if root in self.values or root in index:
                continue
            work: list[tuple[Variable, int]] = [(root, 0)]
            while work:
                node, position = work.pop()
                if position == 0:
                    index[node] = low[node] = len(index)
                    stack.append(node)
                    on_stack.add(node)
                    rules[node] = self.rule(node)
                deps = rules[node][0]
                descended = False
                while position < len(deps):
                    dep = deps[position]
                    position += 1
                    if dep not in index:
                        if dep in self.values:
                            continue
                        work.append((node, position))
                        work.append((dep, 0))
                        descended = True
                        break
                    if dep in on_stack:
                        low[node] = min(low[node], index[dep])
                if descended:
                    continue
                if low[node] == index[node]:
                    component = []
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        component.append(member)
                        if member == node:
                            break
                    self.finish(component, rules)
                if work:
                    parent = work[-1][0]
                    low[parent] = min(low[parent], low[node])

    def finish(self, component: list[Variable], rules: Mapping[Variable, Rule]) -> None:
        if len(component) == 1:
            (node,) = component
            deps, build = rules[node]
            if node not in deps:
                self.values[node] = build([self.values[d] for d in deps])
                return
        members = set(component)
        loop = nx.DiGraph()
        loop.add_nodes_from(sorted(component, key=_order))
        for node in component:
            loop.add_edges_from((dep, node) for dep in rules[node][0] if dep in members)
        self.solve_loop(loop, rules)

    def solve_loop(self, loop: nx.DiGraph, rules: Mapping[Variable, Rule]) -> None:
        cuts = self.loop_cuts(loop)
        unknowns = [self.algebra.unknown(node) for node in cuts]
        self.values.update(zip(cuts, unknowns))
        cut_free = loop.copy()
        cut_free.remove_edges_from([(u, v) for u, v in loop.edges if v in set(cuts)])
        for node in nx.topological_sort(cut_free):
            if node not in cuts:
                deps, build = rules[node]
                self.values[node] = build([self.values[d] for d in deps])
        residuals = []
        for node, unknown in zip(cuts, unknowns):
            deps, build = rules[node]
            residuals.append(unknown - build([self.values[d] for d in deps]))
        names = [str(n) for n in cuts]
        implicit = False
        try:
            solution, _ = self.algebra.solve_linear(residuals, unknowns, names, "algebraic loop")
        except NonlinearSystemError:
            solution, implicit = self.algebra.solve_nonlinear(residuals, unknowns, names)
        except AlgebraicLoopError as error:
            tied = set().union(*(self.algebra.states_in(r) for r in residuals))
            storages = [n for n in self.causality.integral if state_name(self.elements[n]) in tied]
            raise SingularLoopError(str(error), error.variables, storages) from None
        pairs = list(zip(unknowns, solution))
        self.algebra.solved(pairs)  # before the deferred rates, which may hold what it settles
        rates = self.resolve_deferred(pairs)
        for node in loop.nodes:
            self.values[node] = self.algebra.substitute(self.algebra.substitute(self.values[node], pairs), rates)
        solution = [self.algebra.substitute(value, rates) for value in solution]
        chosen = tuple(c.label for c in self.choices_in(loop)) or tuple(names)
        self.loops.append(AlgebraicLoop(chosen, tuple(names), tuple(solution), implicit))

    def choices_in(self, loop: nx.DiGraph) -> list:
        numbers = {v.bond for v in loop.nodes}
        return [c for c in self.causality.choices if c.bond in numbers]

    def loop_cuts(self, loop: nx.DiGraph) -> list[Variable]:
        """The loop's unknowns: the variable each free choice receives, then one per remaining cycle."""
        cuts: list[Variable] = []
        for choice in self.choices_in(loop):
            if choice.element is None:
                node = Variable("f", choice.bond)
            else:
                node = Variable(opposite(self.causality.role(choice.bond, choice.element)), choice.bond)
            if node in loop:
                cuts.append(node)
        remaining = loop.copy()
        remaining.remove_nodes_from(cuts)
        while True:
            try:
                cycle = nx.find_cycle(remaining)
            except nx.NetworkXNoCycle:
                return sorted(cuts, key=_order)
            # Not on a dependent storage's bond: its energy must come out free of the loop's
            # unknowns, and a cut elsewhere lets ties such as e3 = z - (z - q2/C2) cancel.
            node = max(
                (u for u, _ in cycle),
                key=lambda n: (n.bond not in self._dependent_bonds, remaining.degree(n), -n.bond),
            )
            cuts.append(node)
            remaining.remove_node(node)

    # -- assembling -------------------------------------------------------------
    def run(self, outputs: list[str]) -> Substituted:
        rate_variables = self.rate_variables()
        targets = [self.output_target(name) for name in outputs]
        wanted = [v for v, _ in rate_variables] + [self.bond_variable_of(t) for t in targets]
        for target in targets:
            if isinstance(target, _ExpressionTarget):
                wanted += [self.bond_variable_of(part) for _, part in target.parts]
        # every dependent storage too, so that one no equation needs is still checked
        wanted += [self.dependent_rate_variable(name) for name in self.causality.dependent]
        # and both variables of every free choice: each algebraic loop is solved, so that one
        # no equation needs (a short-circuited source) is still found singular
        wanted += [Variable(var, c.bond) for c in self.causality.choices for var in ("e", "f")]
        self.evaluate(v for v in wanted if v is not None)
        raw = [sign * self.values[v] for v, sign in rate_variables]
        rates, mass = self.eliminate_rates(raw)
        ys = [self.substitute_rates(self.output_value(t)) for t in targets]
        return Substituted(
            states=tuple(self.states),
            rates=tuple(rates),
            outputs=tuple(ys),
            mass=mass,
            dependent=tuple(self.derivative_storages),
            loops=tuple(self.loops),
        )

    def rate_variables(self) -> list[tuple[Variable, int]]:
        """For each state, the bond variable that is its rate, and the sign to apply."""
        found = []
        for name in self.causality.integral:
            element = self.elements[name]
            law = element.spec.law
            assert isinstance(law, StorageLaw)
            (port,) = self.ports(name)
            found.append((Variable(opposite(law.coenergy), port.bond), law.rate_sign(port)))
        for aux in self.model.aux_states:
            found.append((Variable(aux.var, self.model.bond(*aux.bond).number), 1))
        return found

    def dependent_rate_variable(self, name: str) -> Variable:
        element = self.elements[name]
        (port,) = self.ports(name)
        return Variable(opposite(element.spec.coenergy or "e"), port.bond)

    def eliminate_rates(self, raw: list[Any]) -> tuple[list[Any], Any]:
        """The states' rates, with the dependent storages' rates solved (the mass-matrix system).

        A state's rate holds the rates of dependent storages, and a dependent
        storage's rate is the time derivative of its constraint, which holds
        the states' rates. Putting the first into the second leaves one linear
        system in the dependent storages' rates only: its size is the number
        of dependent storages, not of states, which keeps it small and its
        solution short.
        """
        self._rate_values = dict(zip(self.states, raw))
        if not self._dependent_rates:
            return raw, None
        names = list(self._dependent_rates)
        through_states = {
            name: self.substitute_rates(rate, only=self.states) for name, rate in self._dependent_rates.items()
        }
        coupled = any(self.algebra.rates_in(value) for value in through_states.values())
        if coupled:
            unknowns = [self.algebra.rate(name) for name in names]
            equations = [
                self.algebra.total([unknown, through_states[name] * -1])
                for unknown, name in zip(unknowns, names)
            ]
            solution, matrix = self.algebra.solve_linear(
                equations, unknowns, [f"d({name})/dt" for name in names],
                "mass-matrix system of the dependent storages",
            )
        else:
            solution, matrix = [through_states[name] for name in names], None
        self._rate_values.update(zip(names, solution))
        rates = [self.substitute_rates(rate, only=names) for rate in raw]
        self._rate_values.update(zip(self.states, rates))
        return rates, matrix

    def substitute_rates(self, value: Any, only: Sequence[str] | None = None) -> Any:
        """``value`` with the rates it holds (of states and dependent storages) replaced by their values."""
        found = self.algebra.rates_in(value) if self._dependent_rates else set()
        if only is not None:
            found &= set(only)
        if not found:
            return value
        return self.algebra.substitute(
            value, [(self.algebra.rate(name), self._rate_values[name]) for name in sorted(found)]
        )

    def output_target(self, name: str) -> _Target:
        plain = self.plain_target(name)
        if plain is not None:
            return plain
        import sympy

        from ..expr import TIME, parse_expression

        expected = (
            f"expected a state ({', '.join(self.states) or 'none'}), "
            "X.e or X.f of a 1-port, J.e of a 0-junction, J.f of a 1-junction, eN/fN of bond N, "
            "or an expression of these, the inputs and the parameters (\"K1.q - K2.q\")"
        )

        def refused(detail: str) -> ModelError:  # about the output named, which the caller may have given itself
            return ModelError(f"output {name!r}: {detail}", names=[name], detail=detail)

        try:
            expression = parse_expression(name, where=f"output {name!r}")
        except ValueError as error:
            raise refused(f"{expected}; {error}") from None
        if isinstance(expression, sympy.Symbol):
            raise refused(expected)
        parts, unknown = [], []
        inputs = {e.input for e in self.model.elements if e.input is not None}
        for symbol in sorted(expression.free_symbols - {TIME}, key=str):
            target = self.plain_target(symbol.name)
            if target is not None:
                parts.append((symbol, target))
            elif symbol.name not in inputs and not self._is_parameter(symbol.name):
                unknown.append(symbol.name)
        if unknown:
            raise refused(f"{expected}; found {', '.join(map(repr, unknown))}, which the model does not have")
        return _ExpressionTarget(name, expression, tuple(parts))

    def _is_parameter(self, name: str) -> bool:
        element = self.elements.get(name)
        if name in self.model.parameters or (element is not None and element.parameter is not None):
            return True
        return self.model.constant(name) is not None  # an element's own constant, A.K

    def plain_target(self, name: str) -> Variable | _StateTarget | _DependentTarget | None:
        if name in self.states:
            return _StateTarget(name)
        for storage in self.causality.dependent:
            if name == state_name(self.elements[storage]):
                return _DependentTarget(storage)
        port = port_variable(name)
        if port is not None and port.quantity in BOND_QUANTITIES:
            base, var = port
            element = self.elements.get(base)
            port_bond = self.model.port_bond(base) if element is None else None
            if port_bond is not None:  # a component's port: the variable of the bond joined there
                return Variable(var, port_bond.number)
            if element is None and base in self.model.ports_inside:  # an open port: its junction's variable
                element = self.elements[self.model.ports_inside[base]]
                if not element.spec.is_junction:
                    return None
            if element is not None:
                bonds = self.model.bonds_of(base)
                if element.spec.is_one_port or element.spec.common == var:
                    return Variable(var, bonds[0].number)
        bond = bond_variable(name, len(self.model.bonds))
        return None if bond is None else Variable(*bond)

    def bond_variable_of(self, target: _Target) -> Variable | None:
        if isinstance(target, _ExpressionTarget):
            return None
        if isinstance(target, Variable):
            return target
        if isinstance(target, _DependentTarget):
            element = self.elements[target.element]
            (port,) = self.ports(target.element)
            return Variable(element.spec.coenergy or "e", port.bond)
        return None

    def output_value(self, target: _Target) -> Any:
        if isinstance(target, _ExpressionTarget):
            values = {symbol: self.output_value(part) for symbol, part in target.parts}
            return self.algebra.combine(target.text, target.expression, values)
        if isinstance(target, _StateTarget):
            return self.algebra.state(target.name)
        variable = self.bond_variable_of(target)
        assert variable is not None
        if isinstance(target, _DependentTarget):
            element = self.elements[target.element]
            law = element.spec.law
            assert isinstance(law, StorageLaw)
            (port,) = self.ports(target.element)
            return law.energy_from(element, port, self.values[variable], self)
        return self.values[variable]


def _ports(model: BondGraph, causality: Causality) -> dict[str, list[BondEnd]]:
    """Every element's ports in bond order, in one pass over the bonds."""
    found: dict[str, list[BondEnd]] = {e.name: [] for e in model.elements}
    setter = causality.effort_setter
    for bond in model.bonds:
        by = setter[bond.number]
        found[bond.tail].append(BondEnd(bond.number, -1, "e" if by == bond.tail else "f"))
        found[bond.head].append(BondEnd(bond.number, 1, "e" if by == bond.head else "f"))
    return found


def _order(variable: Variable) -> tuple[int, str]:
    return (variable.bond, variable.var)
