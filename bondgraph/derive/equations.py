"""Symbolic state equations: the result of the derivation, and the function that derives them."""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Mapping, Sequence, Set
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING, NamedTuple

import sympy

from ..bulk import paused_collector
from ..checks import check_distinct, check_instance, check_names, shorten
from ..elements import FrozenMap
from ..errors import ModelError, SingularityWarning
from ..expr import TIME
from ..functions import function_of, nodes
from ..model import BondGraph
from ..variables import owner_of
from . import budget
from .arguments import check_model, check_storages
from .causality import Causality, warn_open_ports
from .core import AlgebraicLoop, DependentStorage, check_coordinates, substitute_choosing
from .derivatives import derivative
from .domains import DomainGuard, domain_guards
from .located import located, locations
from .switching import Switching, switchings
from .symbolic import SympyAlgebra
from .symbols import coenergy_name

if TYPE_CHECKING:
    from ..linear import LinearSystem
    from ..numeric import NumericModel
    from .hamiltonian import PortHamiltonian

__all__ = [
    "Jacobians", "StateEquations", "SymbolicMatrices", "causality_used", "derive_equations", "vanishing_denominators",
]

_EMPTY = sympy.ImmutableMatrix(0, 1, [])


class SymbolicMatrices(NamedTuple):
    """``A, B, C, D`` as sympy matrices (see :meth:`StateEquations.symbolic_matrices`)."""

    A: sympy.ImmutableMatrix
    B: sympy.ImmutableMatrix
    C: sympy.ImmutableMatrix
    D: sympy.ImmutableMatrix


@dataclass(frozen=True)
class Jacobians:
    """Symbolic Jacobians of state equations, each row differentiated by its own symbols only.

    Attributes
    ----------
    A, B : sympy.ImmutableSparseMatrix
        ``d(rhs)/dx`` and ``d(rhs)/du`` (inputs, then input derivatives).
    C, D : sympy.ImmutableSparseMatrix
        ``d(outputs)/dx`` and ``d(outputs)/du``.
    Az, Cz : sympy.ImmutableSparseMatrix
        ``d(rhs)/dz`` and ``d(outputs)/dz`` for the implicit loop unknowns ``z``.
    Gx, Gu, Gz : sympy.ImmutableSparseMatrix
        The loop residuals' Jacobians by states, inputs and unknowns.
    """

    A: sympy.ImmutableSparseMatrix
    B: sympy.ImmutableSparseMatrix
    C: sympy.ImmutableSparseMatrix
    D: sympy.ImmutableSparseMatrix
    Az: sympy.ImmutableSparseMatrix
    Cz: sympy.ImmutableSparseMatrix
    Gx: sympy.ImmutableSparseMatrix
    Gu: sympy.ImmutableSparseMatrix
    Gz: sympy.ImmutableSparseMatrix


def jacobian(rows: Sequence[sympy.Expr], columns: Sequence[sympy.Symbol]) -> sympy.ImmutableSparseMatrix:
    """``d(rows)/d(columns)``, differentiating each row only by the symbols it has.

    ``sign`` and ``abs`` are differentiated away from their kink (see
    :func:`bondgraph.derive.derivatives.derivative`).
    """
    index = {c: j for j, c in enumerate(columns)}
    entries = {}
    for i, row in enumerate(rows):
        for symbol, value in _row_derivatives(row, index.keys()).items():
            if value != 0:
                entries[i, index[symbol]] = value
    return sympy.ImmutableSparseMatrix(len(rows), len(columns), entries)


def _row_derivatives(row: sympy.Expr, columns: Set[sympy.Basic]) -> dict[sympy.Basic, sympy.Expr]:
    """The derivatives of ``row`` by each of ``columns`` it holds, term by term.

    A term linear in a column (``-q/(C R)``) gives its coefficient at once;
    only the other terms go through sympy's differentiation, which is what
    keeps the Jacobian of a large linear model cheap.
    """
    found: dict[sympy.Basic, list[sympy.Expr]] = {}
    for term in sympy.Add.make_args(row):
        for symbol in term.free_symbols & columns:
            coefficient = budget.coefficient(term, symbol)
            found.setdefault(symbol, []).append(derivative(term, symbol) if coefficient is None else coefficient)
    return {symbol: sympy.Add(*parts) for symbol, parts in found.items()}


def jacobians_of(eqs: StateEquations) -> Jacobians:
    """All the Jacobians of ``eqs`` (see :attr:`StateEquations.jacobians`)."""
    xs = list(eqs.state_symbols)
    us = [*eqs.input_symbols, *eqs.derivative_symbols]
    zs = list(eqs.algebraic)
    rhs, ys, gs = list(eqs.rhs), list(eqs.output_rhs), list(eqs.residuals)
    return Jacobians(
        A=jacobian(rhs, xs), B=jacobian(rhs, us), C=jacobian(ys, xs), D=jacobian(ys, us),
        Az=jacobian(rhs, zs), Cz=jacobian(ys, zs),
        Gx=jacobian(gs, xs), Gu=jacobian(gs, us), Gz=jacobian(gs, zs),
    )


@dataclass(frozen=True)
class StateEquations:
    """Symbolic state equations ``dx/dt = f(x, u, t)``, ``y = g(x, u, t)``.

    Attributes
    ----------
    model : BondGraph
        A frozen snapshot of the model the equations were derived from.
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
        The parameter symbols and their values (None: symbolic only): shared
        parameters (``R3``, a component's ``motor.K``), the elements whose
        value is a number (named after the element) and the elements' own
        constants (``A.K`` for the key ``K`` of element A's ``params``). A
        parameter written as an expression of others stands as that
        expression, so the names it holds are here instead.
    coordinates : str
        ``"energy"`` (``X.p``, ``X.q``) or ``"coenergy"`` (``X.f``, ``X.e``).
    dependent : tuple of DependentStorage
    loops : tuple of AlgebraicLoop
    input_derivatives : tuple of str
        Inputs whose time derivative appears (as the symbol ``u'``).
    mass_matrix : sympy.ImmutableMatrix or None
        The matrix M of ``M r = phi`` solved for the rates ``r`` of the
        dependent storages (in the order of ``dependent``) when those rates
        and the states' rates hold each other (reflected inertias); one row
        per dependent storage. None when nothing had to be solved.
    algebraic : tuple of sympy.Symbol
        Unknowns of nonlinear algebraic loops that have no closed form; they
        appear in ``rhs`` and are fixed by ``residuals = 0``, solved by Newton
        iteration at each evaluation of the numeric model.
    residuals : sympy.ImmutableMatrix
        The loop equations ``g(t, x, u, z) = 0`` for ``algebraic``.
    inverted : tuple of str
        Elements whose law is evaluated the other way numerically (a strictly
        monotone law with no closed-form inverse): its unknown is among
        ``algebraic``.
    singular_where : tuple of sympy.Expr
        Denominators of the right-hand side that depend on the states and can
        vanish: the equations are singular where one of them is zero (a
        :class:`~bondgraph.errors.SingularityWarning` says so when deriving).
    element_values : mapping of str to sympy.Expr
        The parameter of each element whose kind restricts the numbers it may
        take (:attr:`~bondgraph.elements.ElementKind.admissible`: a positive
        capacitance or inertia, a resistance of 0 or more, a nonzero modulus),
        checked once numbers are given.
    domains : tuple of DomainGuard
        The functions of the equations defined on part of the real line only
        (``sqrt``, ``log``, ...), with the law each came from: a numeric model
        that leaves one of them raises :class:`~bondgraph.errors.DomainError`.
    switching : tuple of Switching
        The points where a law is not smooth in the states, inputs or loop
        unknowns (``sign``, ``heaviside``, ``abs``, ``min``, ``max`` of one of
        them), with the law each came from: such a model is never taken as
        linear and time-invariant.
    jacobians : Jacobians
        The symbolic Jacobians, computed once on first use.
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
    inverted: tuple[str, ...] = ()
    singular_where: tuple[sympy.Expr, ...] = ()
    domains: tuple[DomainGuard, ...] = ()
    switching: tuple[Switching, ...] = ()
    element_values: Mapping[str, sympy.Expr] = field(default_factory=dict, repr=False)

    @property
    def order(self) -> int:
        return len(self.states)

    @property
    def coupled(self) -> tuple[str, ...]:
        """Storages made dependent after SCAP had left them integral (:attr:`Causality.coupled`)."""
        return self.causality.coupled

    @property
    def kept_integral(self) -> tuple[str, ...]:
        """Storages kept integral against the element order (:attr:`Causality.kept_integral`)."""
        return self.causality.kept_integral

    @cached_property
    def jacobians(self) -> Jacobians:
        """The symbolic Jacobians of the right-hand side, outputs and loop equations (once)."""
        return jacobians_of(self)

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
            lines.append(f"dependent storage {dep.name}: {dep} {locations(self.model, [dep.name])}".rstrip())
        for name in self.coupled:
            lines.append(
                f"{name} made dependent: a loop of junctions ties it to other storages without "
                "resistance (SCAP had left it integral, and the loop was singular)"
            )
        if self.mass_matrix is not None:
            rates = ", ".join(f"d({dep.variable})/dt" for dep in self.dependent)
            lines.append(f"rates {rates} solved from M r = phi with M = {sympy.sstr(self.mass_matrix)}")
        for loop in self.loops:
            how = "nonlinear, solved by Newton iteration for" if loop.implicit else "solved exactly for"
            where = locations(self.model, loop.elements)
            line = f"algebraic loop at {', '.join(loop.elements)}: {how} {', '.join(loop.variables)} {where}"
            lines.append(line.rstrip())
        for name in self.inverted:
            lines.append(f"law of {name} inverted numerically (strictly monotone, no closed-form inverse)")
        for switch in self.switching:
            lines.append(f"nonsmooth: {switch.describe()}")
        for name in self.kept_integral:
            lines.append(
                f"{name} kept integral: in element order it was dependent, and the equations "
                "divided by an expression of the states that can vanish"
            )
        for denominator in self.singular_where:
            lines.append(
                f"singular where {sympy.sstr(denominator)} = 0: the state equations divide by it "
                "(choose which storages are integral with prefer=, or keep the mass matrix)"
            )
        if self.input_derivatives:
            lines.append(
                f"needs the time derivative of {', '.join(self.input_derivatives)}: "
                "the input-output map is improper"
            )
        return "\n".join(lines)

    def symbolic_matrices(self) -> SymbolicMatrices:
        """``A, B, C, D`` as sympy matrices of the parameters: the Jacobians of the equations.

        For a linear model they are its matrices; for a nonlinear one they
        still hold the states (evaluate them at an operating point, or use
        :meth:`linearize`).

        Examples
        --------
        >>> from bondgraph import BondGraph, derive_equations
        >>> bg = BondGraph().add("V", "Se", input="u").add("J", "1")
        >>> _ = bg.add("R1", "R", value=2.0).add("L1", "I", value=0.5)
        >>> for a, b in [("V", "J"), ("J", "R1"), ("J", "L1")]:
        ...     _ = bg.connect(a, b)
        >>> derive_equations(bg).symbolic_matrices().A
        Matrix([[-R1/L1]])
        """
        jac = self.jacobians
        return SymbolicMatrices(*(sympy.ImmutableMatrix(m) for m in (jac.A, jac.B, jac.C, jac.D)))

    def latex(self, **options: object) -> str:
        """The state and output equations and the A, B, C, D matrices in LaTeX.

        One ``aligned`` block; see :func:`bondgraph.render.latex.equations_latex`
        for its rows and options.
        """
        from ..render.latex import equations_latex

        return equations_latex(self, **options)  # type: ignore[arg-type]

    @located
    def linearize(
        self, at: Mapping[str, float] | None = None, parameters: Mapping[str, float] | None = None,
        *, side: str | None = None,
    ) -> LinearSystem:
        """Numeric ``A, B, C, D``: exact for a linear model, else the Jacobian at ``at``.

        See :func:`bondgraph.numeric.linearize` (and its ``side``, at the
        switching point of a nonsmooth law).
        """
        from ..numeric import linearize

        if at is None and parameters is None and side is None:
            return self._linear_system
        return linearize(self, at, parameters, side=side)

    @cached_property
    def _linear_system(self) -> LinearSystem:
        from ..numeric import linearize

        return linearize(self, None, None)

    @located
    def numeric(self, parameters: Mapping[str, float] | None = None) -> NumericModel:
        """A lambdified right-hand side for scipy and python-control.

        See :func:`bondgraph.numeric.numeric_model`.
        """
        from ..numeric import numeric_model

        return numeric_model(self, parameters)

    def port_hamiltonian(self) -> PortHamiltonian:
        """The port-Hamiltonian form ``dx/dt = (J - R) dH/dx + G u``, ``y = G^T dH/dx``.

        See :func:`bondgraph.derive.hamiltonian.port_hamiltonian`; a model
        that has no such form (a nonlinear resistor law, an implicit
        algebraic loop, ...) raises a ModelError that says why.
        """
        from .hamiltonian import port_hamiltonian

        return port_hamiltonian(self)

    def _repr_latex_(self) -> str:
        return "$$" + self.latex() + "$$"

    def __repr__(self) -> str:
        return (
            f"StateEquations({self.model.name!r}, states={list(self.states)}, "
            f"inputs={list(self.inputs)}, outputs={list(self.outputs)})"
        )


@located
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
        A causality from :func:`assign_causality`, used as given; if not
        given, the one :func:`assign_causality` returns (SCAP's, chosen again
        where a loop of junctions ties storages, a resistor law works one way,
        or another choice of dependent storages keeps the equations regular).
    coordinates : {"energy", "coenergy"}
        States as energy variables (``X.p``, ``X.q``) or as co-energy
        variables (``X.f = X.p/X``, ``X.e = X.q/X``; linear storages only).
    prefer : sequence of str
        Storages to offer integral causality first.

    Returns
    -------
    StateEquations
        With a frozen snapshot of ``bg``: changing ``bg`` afterwards changes
        nothing in it.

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
    check_model("derive_equations", bg)
    check_coordinates(coordinates)
    if causality is not None:
        check_instance(causality, "derive_equations: causality", Causality, "a Causality from assign_causality",
                       field="causality")
    prefer = check_storages("derive_equations", bg, prefer)
    model = bg.validate().snapshot()
    given = outputs is not None
    wanted = list(check_names(outputs, "derive_equations: outputs", field="outputs")) if given else list(model.outputs)
    check_distinct("outputs" if given else "the model's outputs", wanted, where="derive_equations")
    if causality is None:
        warn_open_ports(model)
    with paused_collector():  # sympy's expressions hold no reference cycles for it to find
        eqs = _chosen(model, wanted, causality, coordinates, prefer)
    if eqs.singular_where:
        shown = ", ".join(shorten(sympy.sstr(d), 80) for d in eqs.singular_where)
        warnings.warn(
            SingularityWarning(
                f"model {model.name!r}: the state equations divide by {shown}, which depends on the "
                "states and can be zero; the model is singular there (see the report of the equations)",
                [sympy.sstr(d) for d in eqs.singular_where],
            ),
            stacklevel=2,
        )
    return eqs


def causality_used(
    model: BondGraph, prefer: Sequence[str] = (), fixed: Mapping[str, str] | None = None
) -> Causality:
    """The causality :func:`derive_equations` uses for ``model`` (a validated snapshot) with ``prefer``.

    SCAP's assignment, with the resistors whose law works one way only fixed
    so (and the elements of ``fixed``), chosen again where a loop of
    junctions turns out singular (:func:`~bondgraph.derive.core.substitute_choosing`)
    or where another choice of dependent storages keeps the equations regular:
    the equations of the model's own outputs are derived for it.
    """
    with paused_collector():
        return _chosen(model, list(model.outputs), None, "energy", prefer, fixed).causality


def _chosen(
    model: BondGraph,
    wanted: list[str],
    causality: Causality | None,
    coordinates: str,
    prefer: Sequence[str],
    fixed: Mapping[str, str] | None = None,
) -> StateEquations:
    """The equations under ``causality``, or under the causality the derivation chooses if None."""
    eqs = _derive(model, wanted, causality, coordinates, prefer, fixed)
    if eqs.singular_where and causality is None and not prefer:
        # Another choice of dependent storages may keep the equations regular everywhere
        # (an inertia behind a modulated transformer): try each dependent storage as integral.
        for storage in eqs.causality.dependent:
            other = _derive(model, wanted, None, coordinates, (storage,), fixed)
            if not other.singular_where:
                kept = dataclasses.replace(other.causality, kept_integral=(storage,))
                return dataclasses.replace(other, causality=kept)
    return eqs


def _derive(
    model: BondGraph,
    wanted: list[str],
    causality: Causality | None,
    coordinates: str,
    prefer: Sequence[str],
    fixed: Mapping[str, str] | None,
) -> StateEquations:
    aux = [a.name for a in model.aux_states]
    laws = SympyAlgebra(model, aux)
    causality, chosen_algebra, found = substitute_choosing(
        model, causality, wanted, laws.with_states, prefer=prefer,
        fixed=lambda: {**laws.one_way_resistors(), **(fixed or {})},
    )
    assert isinstance(chosen_algebra, SympyAlgebra)
    algebra = chosen_algebra
    rhs, ys = list(found.rates), list(found.outputs)
    names = list(found.states)
    symbols = [algebra.table.states[n] for n in names]
    implicit = algebra.implicit
    origins = algebra.origins
    if coordinates == "coenergy":
        names, symbols, rhs, ys, implicit, mapping = _to_coenergy(model, algebra, names, symbols, rhs, ys, implicit)
        origins = {node.xreplace(mapping): origin for node, origin in origins.items()}
    residuals = [g for _, gs in implicit for g in gs]
    singular_where = vanishing_denominators(
        rhs, [*symbols, *(z for zs, _ in implicit for z in zs)], algebra.table.values
    )
    zs = [z for zs, _ in implicit for z in zs]
    variables = {TIME, *symbols, *algebra.table.inputs.values(), *algebra.input_rates.values(), *zs}
    domains = domain_guards(rhs + ys + residuals, variables, origins)
    switching = switchings(rhs + ys + residuals, variables - {TIME}, origins)
    used = set().union(*(e.free_symbols for e in rhs + ys + residuals))
    input_rates = {name: symbol for name, symbol in algebra.input_rates.items() if symbol in used}
    return StateEquations(
        model=causality.model,
        causality=causality,
        states=tuple(names),
        inputs=tuple(algebra.table.inputs),
        outputs=tuple(wanted),
        state_symbols=tuple(symbols),
        input_symbols=tuple(algebra.table.inputs.values()),
        rhs=sympy.ImmutableMatrix(rhs) if rhs else _EMPTY,
        output_rhs=sympy.ImmutableMatrix(ys) if ys else _EMPTY,
        parameters=FrozenMap(_used_parameters(algebra, used)),
        coordinates=coordinates,
        dependent=found.dependent,
        loops=found.loops,
        input_derivatives=tuple(input_rates),
        mass_matrix=None if found.mass is None else sympy.ImmutableMatrix(found.mass),
        derivative_symbols=tuple(input_rates.values()),
        algebraic=tuple(z for zs, _ in implicit for z in zs),
        residuals=sympy.ImmutableMatrix(residuals) if residuals else _EMPTY,
        inverted=tuple(algebra.inverted),
        singular_where=singular_where,
        domains=domains,
        switching=switching,
        element_values=FrozenMap(algebra.element_values()),
    )


def vanishing_denominators(
    rows: Sequence[sympy.Expr],
    states: Sequence[sympy.Symbol],
    values: Mapping[sympy.Symbol, float | None] | None = None,
) -> tuple[sympy.Expr, ...]:
    """Denominators in ``rows`` that depend on ``states`` and are not shown to keep one sign.

    Parameters are taken as positive when deciding (masses, lengths, resistances);
    when that does not settle it, the parameters' ``values`` are used, with
    each function of bounded range replaced by its range (``sin`` and ``cos``
    by [-1, 1]: ``3 - sin(theta)`` never vanishes).

    Examples
    --------
    >>> import sympy
    >>> theta, p, m, l = sympy.symbols("theta p m l", real=True)
    >>> vanishing_denominators([p / (m * l * sympy.cos(theta)), p / (1 + sympy.sin(theta)**2)], [theta, p])
    (cos(theta),)
    """
    state_set = set(states)
    found: dict[sympy.Expr, None] = {}
    for row in rows:
        for power in row.atoms(sympy.Pow):
            base, exponent = power.as_base_exp()
            if not (exponent.is_negative and base.free_symbols & state_set):
                continue
            for factor in sympy.Mul.make_args(budget.factor(base)):
                factor = factor.as_base_exp()[0]  # cos(theta)**2 vanishes where cos(theta) does
                if not factor.free_symbols & state_set or _keeps_its_sign(factor, state_set):
                    continue
                if values is None or not _bounded_away_from_zero(factor, state_set, values):
                    found.setdefault(factor, None)
    return tuple(found)




def _keeps_its_sign(expression: sympy.Expr, states: set[sympy.Symbol]) -> bool:
    positive = {s: sympy.Dummy(s.name, positive=True) for s in expression.free_symbols - states}
    value = expression.xreplace(positive)
    return bool(value.is_positive or value.is_negative)


#: The functions whose values lie in a bounded range (``sin``, ``cos``, ``tanh`` ...).
_BOUNDED = nodes(lambda f: f.bounds is not None)


def _bounded_away_from_zero(
    expression: sympy.Expr, states: set[sympy.Symbol], values: Mapping[sympy.Symbol, float | None]
) -> bool:
    """True when interval arithmetic over every state value shows ``expression`` is never 0."""
    numbers = {s: values[s] for s in expression.free_symbols - states if values.get(s) is not None}
    if expression.free_symbols - states - numbers.keys():
        return False
    everywhere = sympy.AccumBounds(-sympy.oo, sympy.oo)
    bounded = expression.xreplace({s: sympy.Float(v) for s, v in numbers.items()}).replace(
        lambda e: isinstance(e, _BOUNDED), lambda e: sympy.AccumBounds(*function_of(e).bounds)  # type: ignore[union-attr, misc]
    )
    try:
        value = bounded.xreplace({s: everywhere for s in states})
    except (TypeError, ValueError, NotImplementedError):
        return False
    if isinstance(value, sympy.AccumBounds):
        return bool(value.min > 0 or value.max < 0)
    return bool(value.is_number and value.is_extended_real and value != 0 and value.is_finite)


def _to_coenergy(
    model: BondGraph,
    algebra: SympyAlgebra,
    states: list[str],
    symbols: list[sympy.Symbol],
    rhs: list[sympy.Expr],
    ys: list[sympy.Expr],
    implicit: list[tuple[tuple[sympy.Symbol, ...], tuple[sympy.Expr, ...]]],
) -> tuple[list[str], list[sympy.Symbol], list[sympy.Expr], list[sympy.Expr], list, dict[sympy.Symbol, sympy.Expr]]:
    """Storage states as co-energy variables ``X.e = X.q/C``, ``X.f = X.p/I``, and the replacement of the states."""
    aux = {a.name for a in model.aux_states}
    new_names, new_symbols, scale = [], [], {}
    for name, symbol in zip(states, symbols):
        if name in aux:
            new_names.append(name)
            new_symbols.append(symbol)
            continue
        element = model.element(owner_of(name))
        if element.law is not None:
            raise ModelError(
                f"element {element.name!r}: co-energy coordinates need a linear storage law, "
                f"found {element.law!r}; use energy coordinates",
                element=element.name,
            )
        coname = coenergy_name(element)
        cosymbol = sympy.Symbol(coname, real=True)
        new_names.append(coname)
        new_symbols.append(cosymbol)
        scale[symbol] = (algebra.parameter(element), cosymbol)
    mapping = {s: k * z for s, (k, z) in scale.items()}
    implicit = [(zs, tuple(g.xreplace(mapping) for g in gs)) for zs, gs in implicit]
    out = []
    for symbol, expression in zip(symbols, rhs):
        converted = expression.xreplace(mapping)
        out.append(budget.expand(converted / scale[symbol][0]) if symbol in scale else converted)
    return new_names, new_symbols, out, [y.xreplace(mapping) for y in ys], implicit, mapping


def _used_parameters(algebra: SympyAlgebra, used: set[sympy.Basic]) -> dict[sympy.Symbol, float | None]:
    """The parameters among the symbols ``used`` by the equations, with their values, in the table's order."""
    values = algebra.table.values
    return {s: values[s] for s in values if s in used}
