"""State equations by ordered causal substitution.

Every bond variable is computed once, by the element that the causality says
computes it, in dependency order. Algebraic loops (cycles among bond
variables) are solved over their own loop variables only; storages in
derivative causality are eliminated by solving for the state derivatives they
couple (the reflected-inertia, or mass-matrix, system).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from types import MappingProxyType
from typing import TYPE_CHECKING

import networkx as nx
import sympy
from sympy.polys.solvers import PolyNonlinearError
from sympy.solvers.solveset import NonlinearError

from .causality import EFFORT, Causality, assign_causality
from .elements import Element
from .errors import AlgebraicLoopError, ModelError
from .expr import TIME
from .model import Bond, BondGraph
from .symbols import SymbolTable, coenergy_name, state_name

if TYPE_CHECKING:
    from .numeric import LinearSystem, NumericModel

__all__ = ["StateEquations", "DependentStorage", "AlgebraicLoop", "derive_equations"]

Node = tuple[str, int]  # ("e" | "f", bond number)
_Rule = tuple[list[Node], Callable[[list[sympy.Expr]], sympy.Expr]]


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
    constraint: sympy.Expr
    inputs: tuple[str, ...] = ()

    def __str__(self) -> str:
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
    solution: tuple[sympy.Expr, ...]
    implicit: bool = False


@dataclass(frozen=True)
class StateEquations:
    """Symbolic state equations ``dx/dt = f(x, u, t)``, ``y = g(x, u, t)``.

    Attributes
    ----------
    model : BondGraph
    causality : Causality
    states, inputs, outputs : tuple of str
        Names, in the order of the rows of ``rhs``, the inputs, and the rows
        of ``output_rhs``.
    state_symbols, input_symbols : tuple of sympy.Symbol
    rhs : sympy.ImmutableMatrix
        The state derivatives.
    output_rhs : sympy.ImmutableMatrix
        The outputs.
    parameters : mapping of sympy.Symbol to float or None
        The parameter symbols and their values (None: symbolic only).
    coordinates : str
        ``"energy"`` (``X.p``, ``X.q``) or ``"coenergy"`` (``X.f``, ``X.e``).
    dependent : tuple of DependentStorage
    loops : tuple of AlgebraicLoop
    input_derivatives : tuple of str
        Inputs whose time derivative appears (as the symbol ``u'``).
    mass_matrix : sympy.ImmutableMatrix or None
        The matrix M of ``M dx/dt = phi`` solved to eliminate dependent
        storages (the reflected inertias), when there were any.
    algebraic : tuple of sympy.Symbol
        Unknowns of nonlinear algebraic loops that have no closed form; they
        appear in ``rhs`` and are fixed by ``residuals = 0``, solved by Newton
        iteration at each evaluation of the numeric model.
    residuals : sympy.ImmutableMatrix
        The loop equations ``g(t, x, u, z) = 0`` for ``algebraic``.
    """

    model: BondGraph
    causality: Causality
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    state_symbols: tuple[sympy.Symbol, ...]
    input_symbols: tuple[sympy.Symbol, ...]
    rhs: sympy.ImmutableMatrix
    output_rhs: sympy.ImmutableMatrix
    parameters: Mapping[sympy.Symbol, float | None]
    coordinates: str = "energy"
    dependent: tuple[DependentStorage, ...] = ()
    loops: tuple[AlgebraicLoop, ...] = ()
    input_derivatives: tuple[str, ...] = ()
    mass_matrix: sympy.ImmutableMatrix | None = None
    derivative_symbols: tuple[sympy.Symbol, ...] = field(default=(), repr=False)
    algebraic: tuple[sympy.Symbol, ...] = ()
    residuals: sympy.ImmutableMatrix = field(default_factory=lambda: sympy.ImmutableMatrix(0, 1, []))

    @property
    def order(self) -> int:
        return len(self.states)

    def equation(self, state: str) -> sympy.Expr:
        """The right-hand side of ``d(state)/dt``."""
        return self.rhs[self.states.index(state)]

    def output(self, name: str) -> sympy.Expr:
        """The expression of output ``name``."""
        return self.output_rhs[self.outputs.index(name)]

    def report(self) -> str:
        """What the derivation did: order, dependent storages, loops."""
        lines = [f"{self.order} states ({self.coordinates} variables): {', '.join(self.states)}"]
        for dep in self.dependent:
            lines.append(f"dependent storage {dep.name}: {dep}")
        if self.mass_matrix is not None:
            lines.append(f"eliminated by solving M dx/dt = phi with M = {sympy.sstr(self.mass_matrix)}")
        for loop in self.loops:
            how = "nonlinear, solved by Newton iteration for" if loop.implicit else "solved exactly for"
            lines.append(f"algebraic loop at {', '.join(loop.elements)}: {how} {', '.join(loop.variables)}")
        if self.input_derivatives:
            lines.append(
                f"needs the time derivative of {', '.join(self.input_derivatives)}: "
                "the input-output map is improper"
            )
        return "\n".join(lines)

    def latex(self, **options: object) -> str:
        """The state and output equations and the A, B, C, D matrices in LaTeX."""
        from .latex import equations_latex

        return equations_latex(self, **options)  # type: ignore[arg-type]

    def linearize(
        self, at: Mapping[str, float] | None = None, parameters: Mapping[str, float] | None = None
    ) -> LinearSystem:
        """Numeric ``A, B, C, D``: exact for a linear model, else the Jacobian at ``at``.

        See :func:`bondgraph.numeric.linearize`.
        """
        from .numeric import linearize

        return linearize(self, at, parameters)

    def numeric(self, parameters: Mapping[str, float] | None = None) -> NumericModel:
        """A lambdified right-hand side for scipy and python-control.

        See :func:`bondgraph.numeric.numeric_model`.
        """
        from .numeric import numeric_model

        return numeric_model(self, parameters)

    def _repr_latex_(self) -> str:
        return "$$" + self.latex() + "$$"

    def __repr__(self) -> str:
        return (
            f"StateEquations({self.model.name!r}, states={list(self.states)}, "
            f"inputs={list(self.inputs)}, outputs={list(self.outputs)})"
        )


def derive_equations(
    bg: BondGraph,
    outputs: Sequence[str] | None = None,
    causality: Causality | None = None,
    *,
    coordinates: str = "energy",
    prefer: Sequence[str] = (),
) -> StateEquations:
    """Derive the state equations of ``bg``.

    Parameters
    ----------
    bg : BondGraph
    outputs : sequence of str, optional
        ``X.e``/``X.f`` (effort/flow on the bond of 1-port ``X``, or the
        common effort/flow of junction ``X``), ``eN``/``fN`` (bond N), state,
        dependent-storage or auxiliary names. Default: the model's outputs, or
        the states.
    causality : Causality, optional
        A causality from :func:`assign_causality`; assigned if not given.
    coordinates : {"energy", "coenergy"}
        States as energy variables (``X.p``, ``X.q``) or as co-energy
        variables (``X.f = X.p/X``, ``X.e = X.q/X``; linear storages only).
    prefer : sequence of str
        Storages to offer integral causality first.

    Returns
    -------
    StateEquations

    Examples
    --------
    >>> from bondgraph import BondGraph, derive_equations
    >>> bg = BondGraph().add("V", "Se", input="u").add("J", "1")
    >>> _ = bg.add("R1", "R", value=2.0).add("L1", "I", value=0.5)
    >>> for a, b in [("V", "J"), ("J", "R1"), ("J", "L1")]:
    ...     _ = bg.connect(a, b)
    >>> eqs = derive_equations(bg, outputs=["L1.f"])
    >>> eqs.states, eqs.outputs
    (('L1.p',), ('L1.f',))
    >>> eqs.linearize().A.tolist()
    [[-4.0]]
    """
    if coordinates not in ("energy", "coenergy"):
        raise ModelError(f"coordinates: expected 'energy' or 'coenergy', found {coordinates!r}")
    if causality is None:  # assign_causality validates the graph
        causality = assign_causality(bg, prefer=prefer, fixed=_one_way_resistors(bg))
    elif causality.model is not bg:
        raise ModelError("the causality given belongs to another bond graph")
    else:
        bg.validate()
    storage = {name: bg.element(name) for name in causality.integral}
    state_names = [state_name(e) for e in storage.values()] + [a.name for a in bg.aux_states]
    table = SymbolTable.of(bg, state_names)
    deriver = _Deriver(bg, causality, table)
    return deriver.run(list(outputs) if outputs is not None else list(bg.outputs), coordinates)


def _one_way_resistors(bg: BondGraph) -> dict[str, str]:
    """Resistors whose law can only be evaluated in the direction it is written."""
    table = SymbolTable.of(bg, [])
    fixed = {}
    for element in bg.elements:
        text = element.law or element.conductance_law
        if element.kind != "R" or text is None:
            continue
        variable = "f" if element.law is not None else "e"
        law, symbol = table.law(element, variable, text)
        if _invert(law, symbol) is None:
            fixed[element.name] = EFFORT if element.law is not None else "f"
    return fixed


def _invert(law: sympy.Expr, symbol: sympy.Symbol) -> Callable[[sympy.Expr], sympy.Expr] | None:
    """A function y -> x with law(x) = y, if the law has one real inverse."""
    target = sympy.Dummy("y", real=True)
    try:
        roots = sympy.solve(sympy.Eq(law, target), symbol)
    except (NotImplementedError, ValueError):
        return None
    if len(roots) != 1:
        return None
    (root,) = roots
    return lambda y: root.xreplace({target: y})


class _Deriver:
    def __init__(self, bg: BondGraph, causality: Causality, table: SymbolTable) -> None:
        self.bg = bg
        self.causality = causality
        self.table = table
        self.bonds = {b.number: b for b in bg.bonds}
        self.elements = {e.name: e for e in bg.elements}
        self.at: dict[str, list[Bond]] = {name: [] for name in self.elements}
        for bond in bg.bonds:
            self.at[bond.tail].append(bond)
            self.at[bond.head].append(bond)
        self.values: dict[Node, sympy.Expr] = {}
        self.state_names = list(table.states)
        self.udot: dict[str, sympy.Symbol] = {}
        self.dependent: list[DependentStorage] = []
        self.loops: list[AlgebraicLoop] = []
        self._params: dict[str, sympy.Expr | None] = {}
        self._single: dict[str, Bond] = {}
        self.implicit: list[tuple[tuple[sympy.Symbol, ...], tuple[sympy.Expr, ...]]] = []

    @cached_property
    def xdot(self) -> dict[str, sympy.Symbol]:
        """The unknown state derivatives, for eliminating dependent storages."""
        return {name: sympy.Symbol(f"{name}'", real=True) for name in self.table.states}

    # -- per-element rules ------------------------------------------------------
    def zero(self) -> sympy.Expr:
        return sympy.Integer(0)

    def total(self, terms: list[sympy.Expr]) -> sympy.Expr:
        return sympy.Add(*terms)

    def param(self, element: Element) -> sympy.Expr:
        if element.name not in self._params:
            self._params[element.name] = self.table.value_of(element)
        value = self._params[element.name]
        if value is None:
            raise ModelError(f"element {element.name!r} ({element.kind}): expected a value, found none")
        return value

    def rule(self, node: Node) -> _Rule:
        var, number = node
        bond = self.bonds[number]
        who = self.causality.effort_setter[number] if var == "e" else self.causality.stroke[number]
        element = self.elements[who]
        kind = element.kind
        sign = 1 if bond.head == who else -1
        if kind in ("Se", "Sf", "MSe", "MSf"):
            return [], lambda _: self.source(element)
        if kind in ("De", "Df"):
            return [], lambda _: self.zero()
        if kind in ("C", "I", "R"):
            return self.one_port(element, var, bond, sign)
        if kind in ("0", "1"):
            return self.junction(element, var, bond)
        return self.two_port(element, var, bond)

    def source(self, element: Element) -> sympy.Expr:
        if element.input is not None:
            return self.table.inputs[element.input]
        return self.param(element)

    def one_port(self, element: Element, var: str, bond: Bond, sign: int) -> _Rule:
        kind = element.kind
        other: Node = ("f" if var == "e" else "e", bond.number)
        if kind == "R":
            return [other], lambda v: self.resistor(element, var, sign, v[0])
        integral = (kind, var) in (("C", "e"), ("I", "f"))
        if integral:
            state = self.table.states[state_name(element)]
            out = self.storage_law(element, state)
            return [], lambda _: out if kind == "C" else sign * out
        return [other], lambda v: self.dependent_storage(element, sign, v[0])

    def storage_law(self, element: Element, energy: sympy.Expr) -> sympy.Expr:
        if element.law is not None:
            variable = "q" if element.kind == "C" else "p"
            law, symbol = self.table.law(element, variable, element.law)
            return law.xreplace({symbol: energy})
        return energy / self.param(element)

    def inverse_storage_law(self, element: Element, coenergy: sympy.Expr) -> sympy.Expr:
        if element.law is not None:
            variable = "q" if element.kind == "C" else "p"
            law, symbol = self.table.law(element, variable, element.law)
            inverse = _invert(law, symbol)
            if inverse is None:
                raise ModelError(
                    f"element {element.name!r}: it is in derivative causality, so its law "
                    f"{element.law!r} must be inverted, and it has no unique inverse"
                )
            return inverse(coenergy)
        return self.param(element) * coenergy

    def resistor(self, element: Element, var: str, sign: int, given: sympy.Expr) -> sympy.Expr:
        if var == "e":  # resistance form: e = law(f_in)
            flow_in = sign * given
            if element.law is not None:
                law, symbol = self.table.law(element, "f", element.law)
                return law.xreplace({symbol: flow_in})
            if element.conductance_law is not None:
                law, symbol = self.table.law(element, "e", element.conductance_law)
                return _inverse_or_fail(element, law, symbol)(flow_in)
            return self.param(element) * flow_in
        if element.conductance_law is not None:
            law, symbol = self.table.law(element, "e", element.conductance_law)
            return sign * law.xreplace({symbol: given})
        if element.law is not None:
            law, symbol = self.table.law(element, "f", element.law)
            return sign * _inverse_or_fail(element, law, symbol)(given)
        return sign * given / self.param(element)

    def dependent_storage(self, element: Element, sign: int, given: sympy.Expr) -> sympy.Expr:
        """A storage in derivative causality: energy variable fixed, its rate returned."""
        coenergy = given if element.kind == "C" else sign * given
        energy = self.inverse_storage_law(element, coenergy)
        if energy.free_symbols & (set(self.xdot.values()) | set(self.udot.values())):
            raise ModelError(
                f"element {element.name!r}: derivative causality behind another derivative "
                "causality needs second derivatives; add a compliance or resistance"
            )
        needed = tuple(sorted(n for n, s in self.table.inputs.items() if energy.has(s)))
        self.dependent.append(DependentStorage(element.name, state_name(element), energy, needed))
        rate = self.time_derivative(energy)
        return rate if element.kind == "I" else sign * rate

    def time_derivative(self, expression: sympy.Expr) -> sympy.Expr:
        terms = [sympy.diff(expression, TIME)]
        for name, symbol in self.table.states.items():
            if expression.has(symbol):
                terms.append(sympy.diff(expression, symbol) * self.xdot[name])
        for name, symbol in self.table.inputs.items():
            if expression.has(symbol):
                dot = self.udot.setdefault(name, sympy.Symbol(f"{name}'", real=True))
                terms.append(sympy.diff(expression, symbol) * dot)
        return sympy.Add(*terms)

    def junction(self, element: Element, var: str, bond: Bond) -> _Rule:
        bonds = self.at[element.name]
        common = "e" if element.kind == "0" else "f"
        single = self.single_bond(element.name, _role_of(common))
        if var == common:  # the common variable, set by the single bond
            return [(common, single.number)], lambda v: v[0]
        others = [b for b in bonds if b.number != bond.number]
        signs = [1 if b.head == element.name else -1 for b in others]
        own = 1 if bond.head == element.name else -1
        return [(var, b.number) for b in others], lambda v: -own * self.total(
            [s * x for s, x in zip(signs, v)]
        )

    def single_bond(self, name: str, role: str) -> Bond:
        """The bond that sets a junction's common variable."""
        if name not in self._single:
            self._single[name] = next(b for b in self.at[name] if self.causality.role(b, name) == role)
        return self._single[name]

    def two_port(self, element: Element, var: str, bond: Bond) -> _Rule:
        a, b = sorted(self.at[element.name], key=lambda x: x.head != element.name)
        m = self.param(element)
        is_a = bond.number == a.number
        if element.kind in ("TF", "MTF"):  # e_a = m e_b, f_b = m f_a
            far = b if is_a else a
            if var == "e":
                return [("e", far.number)], (lambda v: m * v[0]) if is_a else (lambda v: v[0] / m)
            return [("f", far.number)], (lambda v: v[0] / m) if is_a else (lambda v: m * v[0])
        far = b if is_a else a  # GY: e_a = r f_b, e_b = r f_a
        if var == "e":
            return [("f", far.number)], lambda v: m * v[0]
        return [("e", far.number)], lambda v: v[0] / m

    # -- evaluation in dependency order ---------------------------------------
    def evaluate(self, wanted: Iterable[Node]) -> None:
        """Compute ``wanted`` and what they depend on, strongly connected components first.

        An iterative Tarjan search over the bond-variable dependencies: each
        component comes out after everything it depends on, so it is
        evaluated on the spot; a component of more than one variable (or a
        variable that depends on itself) is an algebraic loop.
        """
        rules: dict[Node, _Rule] = {}
        index: dict[Node, int] = {}
        low: dict[Node, int] = {}
        on_stack: set[Node] = set()
        stack: list[Node] = []
        for root in wanted:
            if root in self.values or root in index:
                continue
            work: list[tuple[Node, int]] = [(root, 0)]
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

    def finish(self, component: list[Node], rules: Mapping[Node, _Rule]) -> None:
        if len(component) == 1:
            (node,) = component
            deps, build = rules[node]
            if node not in deps:
                self.values[node] = build([self.values[d] for d in deps])
                return
        members = set(component)
        loop = nx.DiGraph()
        loop.add_nodes_from(sorted(component, key=lambda n: (n[1], n[0])))
        for node in component:
            loop.add_edges_from((dep, node) for dep in rules[node][0] if dep in members)
        self.solve_loop(loop, rules)

    def solve_loop(self, loop: nx.DiGraph, rules: Mapping[Node, _Rule]) -> None:
        cuts = self.loop_cuts(loop)
        unknowns = {node: self.unknown(node) for node in cuts}
        self.values.update(unknowns)
        cut_free = loop.copy()
        cut_free.remove_edges_from([(u, v) for u, v in loop.edges if v in cuts])
        for node in nx.topological_sort(cut_free):
            if node not in cuts:
                deps, build = rules[node]
                self.values[node] = build([self.values[d] for d in deps])
        residuals = []
        for node in cuts:
            deps, build = rules[node]
            residuals.append(unknowns[node] - build([self.values[d] for d in deps]))
        names = [f"{n[0]}{n[1]}" for n in cuts]
        implicit = False
        try:
            solution, _ = self.solve_linear(residuals, list(unknowns.values()), names, "algebraic loop")
        except _NonlinearSystemError:
            solution, implicit = self.solve_nonlinear(residuals, list(unknowns.values()), names)
        mapping = self.loop_mapping(list(unknowns.values()), solution)
        for node in loop.nodes:
            self.values[node] = self.substitute(self.values[node], mapping)
        chosen = tuple(self.arbitrary_at(loop)) or tuple(names)
        self.loops.append(AlgebraicLoop(chosen, tuple(names), tuple(solution), implicit))

    def solve_nonlinear(
        self, residuals: list[sympy.Expr], unknowns: list[sympy.Expr], names: list[str]
    ) -> tuple[list[sympy.Expr], bool]:
        """A closed form when sympy finds one cheaply, else named unknowns solved numerically."""
        if len(unknowns) == 1 and sympy.count_ops(residuals[0]) <= _CHEAP_SOLVE_OPS:
            try:
                roots = sympy.solve(residuals[0], unknowns[0])
            except (NotImplementedError, ValueError):
                roots = []
            if len(roots) == 1:
                return [roots[0]], False
        symbols = [sympy.Symbol(f"z_{name}", real=True) for name in names]
        named = dict(zip(unknowns, symbols))
        self.implicit.append((tuple(symbols), tuple(r.xreplace(named) for r in residuals)))
        return symbols, True

    def loop_mapping(self, unknowns: list[sympy.Expr], solution: list[sympy.Expr]) -> dict[sympy.Expr, sympy.Expr]:
        return dict(zip(unknowns, solution))

    def unknown(self, node: Node) -> sympy.Expr:
        return sympy.Dummy(f"{node[0]}{node[1]}")

    def substitute(self, value: sympy.Expr, mapping: Mapping[sympy.Expr, sympy.Expr]) -> sympy.Expr:
        return value.xreplace(mapping)

    def solve_linear(
        self, residuals: list[sympy.Expr], unknowns: list[sympy.Expr], names: list[str], what: str
    ) -> tuple[list[sympy.Expr], sympy.Matrix]:
        """Solve ``residuals = 0`` for ``unknowns``; return the solution and the matrix."""
        try:
            matrix, vector = sympy.linear_eq_to_matrix(residuals, unknowns)
        except _NONLINEAR:
            raise _NonlinearSystemError(
                f"nonlinear {what} in {', '.join(names)}: no symbolic solution is available", names
            ) from None
        if sympy.simplify(matrix.det()) == 0:
            raise singular(what, names)
        return [sympy.cancel(x) for x in matrix.LUsolve(vector)], matrix

    def arbitrary_at(self, loop: nx.DiGraph) -> list[str]:
        numbers = {n for _, n in loop.nodes}
        found = []
        for name in self.causality.arbitrary:
            if name.startswith("bond "):
                if int(name.split()[1]) in numbers:
                    found.append(name)
            elif self.at[name][0].number in numbers:
                found.append(name)
        return found

    def loop_cuts(self, loop: nx.DiGraph) -> list[Node]:
        cuts: list[Node] = []
        for name in self.arbitrary_at(loop):
            if name.startswith("bond "):
                node: Node = ("f", int(name.split()[1]))
            else:
                bond = self.at[name][0]
                setter_is_r = self.causality.effort_setter[bond.number] == name
                node = ("f" if setter_is_r else "e", bond.number)
            if node in loop:
                cuts.append(node)
        remaining = loop.copy()
        remaining.remove_nodes_from(cuts)
        while True:
            try:
                cycle = nx.find_cycle(remaining)
            except nx.NetworkXNoCycle:
                return sorted(cuts, key=lambda n: (n[1], n[0]))
            node = max((u for u, _ in cycle), key=lambda n: (remaining.degree(n), -n[1]))
            cuts.append(node)
            remaining.remove_node(node)

    # -- assembling -------------------------------------------------------------
    def run(self, outputs: list[str], coordinates: str) -> StateEquations:
        state_nodes = self.state_nodes()
        output_targets = [self.output_target(name) for name in outputs]
        wanted = list(state_nodes.values()) + [t for t in output_targets if isinstance(t, tuple)]
        self.evaluate(wanted)
        raw = [self.state_rate(name, node) for name, node in state_nodes.items()]
        rhs, mass = self.eliminate_derivatives(raw)
        solved = dict(zip(self.xdot.values(), rhs))
        ys = []
        for target in output_targets:
            value = self.values[target] if isinstance(target, tuple) else target
            ys.append(value.xreplace(solved) if solved else value)
        states = list(self.table.states)
        symbols = list(self.table.states.values())
        if coordinates == "coenergy":
            states, symbols, rhs, ys = self.to_coenergy(states, symbols, rhs, ys)
        inputs = list(self.table.inputs)
        parameters = self.collect_parameters(rhs + ys + [g for _, gs in self.implicit for g in gs])
        return StateEquations(
            model=self.bg,
            causality=self.causality,
            states=tuple(states),
            inputs=tuple(inputs),
            outputs=tuple(outputs),
            state_symbols=tuple(symbols),
            input_symbols=tuple(self.table.inputs.values()),
            rhs=sympy.ImmutableMatrix(rhs) if rhs else sympy.ImmutableMatrix(0, 1, []),
            output_rhs=sympy.ImmutableMatrix(ys) if ys else sympy.ImmutableMatrix(0, 1, []),
            parameters=MappingProxyType(parameters),
            coordinates=coordinates,
            dependent=tuple(self.dependent),
            loops=tuple(self.loops),
            input_derivatives=tuple(self.udot),
            mass_matrix=None if mass is None else sympy.ImmutableMatrix(mass),
            derivative_symbols=tuple(self.udot.values()),
            algebraic=tuple(z for symbols, _ in self.implicit for z in symbols),
            residuals=sympy.ImmutableMatrix([g for _, eqs in self.implicit for g in eqs])
            if self.implicit
            else sympy.ImmutableMatrix(0, 1, []),
        )

    def state_nodes(self) -> dict[str, Node]:
        nodes: dict[str, Node] = {}
        for name in self.causality.integral:
            element = self.elements[name]
            bond = self.at[name][0]
            nodes[state_name(element)] = ("e" if element.kind == "I" else "f", bond.number)
        for aux in self.bg.aux_states:
            nodes[aux.name] = (aux.var, self.bg.bond(*aux.bond).number)
        return nodes

    def state_rate(self, name: str, node: Node) -> sympy.Expr:
        value = self.values[node]
        element = self.elements.get(name.rsplit(".", 1)[0]) if "." in name else None
        if element is not None and element.kind == "C":
            return value if self.bonds[node[1]].head == element.name else -value
        return value

    def eliminate_derivatives(
        self, raw: list[sympy.Expr]
    ) -> tuple[list[sympy.Expr], sympy.Matrix | None]:
        if not self.dependent:
            return raw, None
        xdots = list(self.xdot.values())
        wanted = set(xdots)
        involved = [i for i, expr in enumerate(raw) if expr.free_symbols & wanted]
        if not involved:
            return raw, None
        unknown = set()
        for i in involved:
            unknown |= raw[i].free_symbols & wanted
        rows = sorted(set(involved) | {xdots.index(s) for s in unknown})
        symbols = [xdots[i] for i in rows]
        equations = [symbols[k] - raw[i] for k, i in enumerate(rows)]
        names = [f"d({self.state_names[i]})/dt" for i in rows]
        solution, matrix = self.solve_linear(equations, symbols, names, "mass-matrix system of the dependent storages")
        out = list(raw)
        for k, i in enumerate(rows):
            out[i] = solution[k]
        return out, matrix

    def output_target(self, name: str) -> Node | sympy.Expr:
        if name in self.table.states:
            return self.table.states[name]
        for dep in self.dependent_names():
            if name == dep:
                return self.dependent_variable(name)
        base, _, var = name.rpartition(".")
        if base in self.elements and var in ("e", "f"):
            element = self.elements[base]
            bonds = self.at[base]
            if element.spec.ports == 1:
                return (var, bonds[0].number)
            if (element.kind == "0" and var == "e") or (element.kind == "1" and var == "f"):
                return (var, bonds[0].number)
        if name[:1] in ("e", "f") and name[1:].isdigit() and int(name[1:]) in self.bonds:
            return (name[0], int(name[1:]))
        raise ModelError(
            f"output {name!r}: expected a state ({', '.join(self.table.states) or 'none'}), "
            "X.e or X.f of a 1-port, J.e of a 0-junction, J.f of a 1-junction, or eN/fN of bond N"
        )

    def dependent_names(self) -> list[str]:
        return [state_name(self.elements[n]) for n in self.causality.dependent]

    def dependent_variable(self, name: str) -> sympy.Expr:
        element = self.elements[name.rsplit(".", 1)[0]]
        bond = self.at[element.name][0]
        node: Node = ("f" if element.kind == "I" else "e", bond.number)
        self.evaluate([node])
        sign = 1 if bond.head == element.name else -1
        given = self.values[node]
        return self.inverse_storage_law(element, given if element.kind == "C" else sign * given)

    def to_coenergy(
        self,
        states: list[str],
        symbols: list[sympy.Symbol],
        rhs: list[sympy.Expr],
        ys: list[sympy.Expr],
    ) -> tuple[list[str], list[sympy.Symbol], list[sympy.Expr], list[sympy.Expr]]:
        new_names, new_symbols, scale = [], [], {}
        for name, symbol in zip(states, symbols):
            element = self.elements.get(name.rsplit(".", 1)[0])
            if element is None or element.kind not in ("C", "I") or name in {a.name for a in self.bg.aux_states}:
                new_names.append(name)
                new_symbols.append(symbol)
                continue
            if element.law is not None:
                raise ModelError(
                    f"element {element.name!r}: co-energy coordinates need a linear storage law, "
                    f"found {element.law!r}; use energy coordinates"
                )
            coname = coenergy_name(element)
            cosymbol = sympy.Symbol(coname, real=True)
            new_names.append(coname)
            new_symbols.append(cosymbol)
            scale[symbol] = (self.param(element), cosymbol)
        mapping = {s: k * z for s, (k, z) in scale.items()}
        self.implicit = [(zs, tuple(g.xreplace(mapping) for g in gs)) for zs, gs in self.implicit]
        out = []
        for symbol, expression in zip(symbols, rhs):
            converted = expression.xreplace(mapping)
            out.append(sympy.expand(converted / scale[symbol][0]) if symbol in scale else converted)
        return new_names, new_symbols, out, [y.xreplace(mapping) for y in ys]

    def collect_parameters(self, expressions: list[sympy.Expr]) -> dict[sympy.Symbol, float | None]:
        used: set[sympy.Symbol] = set()
        for expression in expressions:
            used |= {s for s in expression.free_symbols if isinstance(s, sympy.Symbol)}
        order = list(self.table.values)
        return {s: self.table.values[s] for s in order if s in used}


_NONLINEAR = (NonlinearError, PolyNonlinearError)
_CHEAP_SOLVE_OPS = 80  # residuals larger than this are not given to sympy.solve


class _NonlinearSystemError(AlgebraicLoopError):
    """A loop whose equations are not linear in its unknowns."""


def singular(what: str, names: Sequence[str]) -> AlgebraicLoopError:
    """The error for a loop whose equations have no unique solution."""
    return AlgebraicLoopError(
        f"singular {what} in {', '.join(names)}: the loop gain is exactly 1, so its equations "
        "have no unique solution; check for negative or ideal elements",
        names,
    )


def _role_of(common: str) -> str:
    """The role a junction has on the bond that sets its common variable."""
    return "f" if common == "e" else EFFORT


def _inverse_or_fail(
    element: Element, law: sympy.Expr, symbol: sympy.Symbol
) -> Callable[[sympy.Expr], sympy.Expr]:
    inverse = _invert(law, symbol)
    if inverse is None:
        raise ModelError(f"element {element.name!r}: its law cannot be inverted for the causality it needs")
    return inverse
