"""The sympy algebra of the substitution: values are sympy expressions.

Laws are parsed once per element and inverted at most once
(:mod:`bondgraph.derive.inverse`); a law that is not strictly monotone is
reported as one-way, so the causality can respect it. A monotone law with no
closed-form inverse becomes an unknown solved numerically, and unknowns
solved numerically are differentiated implicitly when a dependent storage
needs their rate.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import sympy
from sympy.core.add import _addsort
from sympy.core.parameters import global_parameters
from sympy.polys.matrices import DomainMatrix
from sympy.polys.monomials import monomial_min
from sympy.polys.solvers import PolyNonlinearError
from sympy.solvers.solveset import NonlinearError

from ..elements import Element
from ..errors import ModelError
from ..expr import TIME
from ..functions import nonsmooth_points
from ..model import BondGraph
from ..variables import EFFORT, FLOW, derivative_name
from . import budget
from .budget import identically_singular
from .core import NonlinearSystemError, singular
from .derivatives import derivative
from .domains import LawOrigin, restricted_nodes
from .inverse import Inverse, NotMonotoneError, invert
from .symbols import SymbolTable

__all__ = ["SympyAlgebra", "fraction_free_solution"]

_NONLINEAR = (NonlinearError, PolyNonlinearError)
_CHEAP_SOLVE_OPS = 80  # residuals larger than this are not given to sympy.solve
_SMALL_SYSTEM = 2  # loops with more unknowns are solved without sympy.cancel


class SympyAlgebra:
    """Values as sympy expressions over the model's state, input and parameter symbols.

    Parameters
    ----------
    model : BondGraph
    states : sequence of str
        The state names (integral storages' energy variables, auxiliary states).
    """

    def __init__(self, model: BondGraph, states: Sequence[str]) -> None:
        self.model = model
        self.table = SymbolTable.of(model, list(states))
        self._parameters: dict[str, sympy.Expr | None] = {}
        self._laws: dict[tuple[str, str], tuple[sympy.Expr, sympy.Symbol]] = {}
        self._inverses: dict[tuple[str, str], Inverse | None] = {}
        self._rates: dict[str, sympy.Symbol] = {}
        self._rate_of: dict[sympy.Symbol, str] = {}
        self.input_rates: dict[str, sympy.Symbol] = {}
        self._unknowns: set[sympy.Symbol] = set()
        self.implicit: list[tuple[tuple[sympy.Symbol, ...], tuple[sympy.Expr, ...]]] = []
        self.inverted: list[str] = []  # elements whose law is inverted numerically
        self._group: dict[sympy.Symbol, int] = {}
        self._group_rates: dict[int, dict[sympy.Symbol, sympy.Expr]] = {}
        self.origins: dict[sympy.Expr, LawOrigin] = {}  # restricted-domain and nonsmooth subexpressions by law
        self._restricted: dict[tuple[sympy.Expr, sympy.Symbol], tuple[sympy.Expr, ...]] = {}
        self._nonsmooth: dict[tuple[sympy.Expr, sympy.Symbol], tuple[sympy.Expr, ...]] = {}

    def with_states(self, states: Sequence[str]) -> SympyAlgebra:
        """A fresh algebra for ``states`` that keeps the laws already parsed and inverted."""
        algebra = SympyAlgebra(self.model, states)
        algebra.table.values.update(self.table.values)
        state_symbols = set(algebra.table.states.values())
        for key, (law, symbol) in self._laws.items():
            if not law.free_symbols & state_symbols:
                algebra._laws[key] = (law, symbol)
                if key in self._inverses:
                    algebra._inverses[key] = self._inverses[key]
        return algebra

    # -- laws -------------------------------------------------------------------
    def law(self, element: Element, law_field: str) -> tuple[sympy.Expr, sympy.Symbol]:
        """The element's law as a sympy expression, with its argument's symbol."""
        key = (element.name, law_field)
        if key not in self._laws:
            self._laws[key] = self.table.law(element, law_field)
        return self._laws[key]

    def inverse(self, element: Element, law_field: str) -> Inverse | None:
        """How to evaluate the law the other way, or None if it is not strictly monotone."""
        key = (element.name, law_field)
        if key not in self._inverses:
            try:
                self._inverses[key] = invert(*self.law(element, law_field), declared=element.monotone)
            except NotMonotoneError as error:
                text = getattr(element, law_field)
                raise ModelError(f"element {element.name!r} ({element.kind}): its law {text!r} is {error}",
                                 element=element.name) from None
        return self._inverses[key]

    def one_way_resistors(self) -> dict[str, str]:
        """Resistors whose law can only be evaluated in the direction it is written."""
        fixed = {}
        for element in self.model.elements:
            if not element.spec.is_resistor:
                continue
            law_field = "law" if element.law is not None else "conductance_law"
            if getattr(element, law_field, None) is None:
                continue
            if self.inverse(element, law_field) is None:
                fixed[element.name] = EFFORT if law_field == "law" else FLOW
        return fixed

    # -- the algebra -------------------------------------------------------------
    def zero(self) -> sympy.Expr:
        return sympy.Integer(0)

    def total(self, terms: list[sympy.Expr]) -> sympy.Expr:
        return sympy.Add(*terms)

    def negative(self, value: sympy.Expr) -> sympy.Expr:
        """``-1 * value``: a sum negated term by term and a product by its coefficient, as sympy would."""
        negated = _negated_sum(value) if value.is_Add else _negated_product(value) if value.is_Mul else None
        return -1 * value if negated is None else negated

    def parameter(self, element: Element) -> sympy.Expr:
        if element.name not in self._parameters:
            self._parameters[element.name] = self.table.value_of(element)
            self._note_value(element, self._parameters[element.name])
        value = self._parameters[element.name]
        if value is None:
            raise ModelError(f"element {element.name!r} ({element.kind}): expected a value, found none",
                             element=element.name)
        return value

    def _note_value(self, element: Element, value: sympy.Expr | None) -> None:
        """Remember the element whose value or modulus each nonsmooth function of ``value`` comes from."""
        if value is None or value.is_Symbol:
            return
        points = nonsmooth_points([value], value.free_symbols)
        if points:
            primary = element.spec.parameter_field
            field = primary if getattr(element, primary) is not None else "modulus"
            origin = LawOrigin(element.name, str(element.parameter), field=field)
            for point in points:
                self.origins.setdefault(point.node, origin)

    def element_values(self) -> dict[str, sympy.Expr]:
        """The parameter of each element used whose kind restricts its values (its ``admissible`` rule)."""
        specs = {name: self.model.element(name).spec for name in self._parameters}
        return {
            name: value for name, value in self._parameters.items()
            if value is not None and specs[name].admissible.admits is not None
        }

    def source(self, element: Element) -> sympy.Expr:
        if element.input is not None:
            return self.table.inputs[element.input]
        return self.parameter(element)

    def state(self, name: str) -> sympy.Expr:
        return self.table.states[name]

    def apply(self, element: Element, law_field: str, argument: sympy.Expr) -> sympy.Expr:
        origin = LawOrigin(element.name, str(getattr(element, law_field)))
        if isinstance(argument, sympy.Symbol) and (element.name, law_field) not in self._laws:
            # a law at a state, parsed with the state in place: its expression is built once, not twice
            value = self.table.law_at(element, law_field, argument)
            if value is not None:
                for node, _, _ in restricted_nodes(value, {argument}):
                    self.origins.setdefault(node, origin)
                for point in nonsmooth_points([value], value.free_symbols):
                    self.origins.setdefault(point.node, origin)
                return value
        law, symbol = self.law(element, law_field)
        self._note_origins(law, symbol, argument, origin)
        return law.xreplace({symbol: argument})

    def _note_origins(self, law: sympy.Expr, symbol: sympy.Symbol, argument: sympy.Expr, origin: LawOrigin) -> None:
        """Remember which law each restricted-domain and nonsmooth function of the equations comes from."""
        key = (law, symbol)
        if key not in self._restricted:
            self._restricted[key] = tuple(node for node, _, _ in restricted_nodes(law, {symbol}))
            self._nonsmooth[key] = tuple({p.node: None for p in nonsmooth_points([law], law.free_symbols)})
        for node in self._restricted[key]:
            self.origins.setdefault(node.xreplace({symbol: argument}), origin)
        for node in self._nonsmooth[key]:
            placed = node.xreplace({symbol: argument})  # sign(-v) is -sign(v): note the calls it holds
            for point in nonsmooth_points([placed], placed.free_symbols):
                self.origins.setdefault(point.node, origin)

    def apply_inverse(self, element: Element, law_field: str, value: sympy.Expr) -> sympy.Expr:
        inverse = self.inverse(element, law_field)
        if inverse is None:
            text = getattr(element, law_field)
            raise ModelError(
                f"element {element.name!r} ({element.kind}): its causality needs the inverse of its "
                f"{law_field.replace('_', ' ')} {text!r}, which is not strictly monotone, so it has "
                "no unique inverse; give a monotone law, or change the model so that the law is "
                "evaluated the way it is written",
                element=element.name,
            )
        if not inverse.numeric:
            text = str(getattr(element, law_field))
            self._note_origins(inverse.root, inverse.target, value, LawOrigin(element.name, text, inverted=True))
            return inverse(value)
        law, symbol = self.law(element, law_field)
        unknown = sympy.Symbol(f"z_{element.name}{'' if law_field == 'law' else '_e'}", real=True)
        self.inverted.append(element.name)
        self._note_origins(law, symbol, unknown, LawOrigin(element.name, str(getattr(element, law_field))))
        self._add_implicit((unknown,), (law.xreplace({symbol: unknown}) - value,))
        return unknown

    def _add_implicit(self, unknowns: tuple[sympy.Symbol, ...], residuals: tuple[sympy.Expr, ...]) -> None:
        if set(unknowns) & self._unknowns:
            raise ModelError(f"unknowns {', '.join(map(str, unknowns))} are introduced twice")
        self._unknowns.update(unknowns)
        for z in unknowns:
            self._group[z] = len(self.implicit)
        self.implicit.append((unknowns, residuals))

    def rate(self, state: str) -> sympy.Symbol:
        if state not in self._rates:
            symbol = sympy.Symbol(derivative_name(state), real=True)
            self._rates[state] = symbol
            self._rate_of[symbol] = state
        return self._rates[state]

    def rates_in(self, value: sympy.Expr) -> set[str]:
        if not self._rate_of:
            return set()
        return {self._rate_of[s] for s in value.free_symbols if s in self._rate_of}

    def time_derivative(self, value: sympy.Expr) -> sympy.Expr:
        """``d(value)/dt``; unknowns solved numerically are differentiated implicitly."""
        terms = [derivative(value, TIME)]
        symbols = value.free_symbols
        for name, symbol in self.table.states.items():
            if symbol in symbols:
                terms.append(derivative(value, symbol) * self.rate(name))
        for name, symbol in self.table.inputs.items():
            if symbol in symbols:
                dot = self.input_rates.setdefault(name, sympy.Symbol(derivative_name(name), real=True))
                terms.append(derivative(value, symbol) * dot)
        for z in sorted(symbols & self._group.keys(), key=str):
            terms.append(derivative(value, z) * self._implicit_rate(z))
        return sympy.Add(*terms)

    def _implicit_rate(self, z: sympy.Symbol) -> sympy.Expr:
        """``dz/dt`` from ``g(t, x, u, z) = 0``: ``-g_z^{-1} dg/dt`` with z held."""
        group = self._group[z]
        if group not in self._group_rates:
            unknowns, residuals = self.implicit[group]
            gz = sympy.Matrix([[derivative(g, w) for w in unknowns] for g in residuals])
            held = self._group_rates.setdefault(group, {})
            held.update({w: sympy.Integer(0) for w in unknowns})  # the explicit part holds z fixed
            explicit = sympy.Matrix([self.time_derivative(g) for g in residuals])
            rates = gz.LUsolve(-explicit)
            held.update(dict(zip(unknowns, rates)))
        return self._group_rates[group][z]

    def has_derivatives(self, value: sympy.Expr) -> bool:
        symbols = value.free_symbols
        return any(s in self._rate_of for s in symbols) or any(
            s in symbols for s in self.input_rates.values()
        )

    def has_unknowns(self, value: sympy.Expr) -> bool:
        """True for loop unknowns not yet solved (those solved numerically can be differentiated).

        An unknown solved numerically whose residual still holds such an
        unknown (a law inverted inside a loop not yet solved) counts as one.
        """
        symbols = value.free_symbols
        pending = self._unknowns - self._group.keys()
        if symbols & pending:
            return True
        groups = {self._group[z] for z in symbols if z in self._group}
        return any(r.free_symbols & pending for g in groups for r in self.implicit[g][1])

    def inputs_in(self, value: sympy.Expr) -> tuple[str, ...]:
        symbols = value.free_symbols
        return tuple(sorted(n for n, s in self.table.inputs.items() if s in symbols))

    def states_in(self, value: sympy.Expr) -> set[str]:
        symbols = value.free_symbols
        return {n for n, s in self.table.states.items() if s in symbols}

    def unknown(self, variable: Any) -> sympy.Expr:
        symbol = sympy.Dummy(str(variable))
        self._unknowns.add(symbol)
        return symbol

    def substitute(self, value: sympy.Expr, pairs: Sequence[tuple[Any, Any]]) -> sympy.Expr:
        return value.xreplace(dict(pairs)) if pairs else value

    def solved(self, pairs: Sequence[tuple[Any, Any]]) -> None:
        """Put a loop's solution into the residuals of the laws inverted numerically inside it.

        Such a residual was written with the loop's unknowns in it; left so,
        the numeric model would meet them as names it does not know. The
        groups of unknowns that then hold one another's (the loop's own, when
        it is solved numerically too, and the inverted laws') become one
        system, solved and differentiated together.
        """
        solution = dict(pairs)
        unknowns = set(solution)
        touched = [g for g, (_, gs) in enumerate(self.implicit) if any(r.free_symbols & unknowns for r in gs)]
        if not touched:
            return
        for g in touched:
            zs, gs = self.implicit[g]
            self.implicit[g] = (zs, tuple(r.xreplace(solution) for r in gs))
        first = touched[0]  # the groups from here on were made while this loop was evaluated
        joined = set(touched) | {
            self._group[z] for value in solution.values() for z in value.free_symbols
            if z in self._group and self._group[z] >= first
        }
        if len(joined) > 1:
            self._join(sorted(joined))

    def _join(self, groups: list[int]) -> None:
        """Make the implicit groups ``groups`` one, in the place of the first."""
        zs = tuple(z for g in groups for z in self.implicit[g][0])
        gs = tuple(r for g in groups for r in self.implicit[g][1])
        kept = [item for g, item in enumerate(self.implicit) if g not in groups[1:]]
        kept[groups[0]] = (zs, gs)
        self.implicit = kept
        self._group = {z: g for g, (members, _) in enumerate(self.implicit) for z in members}
        self._group_rates.clear()  # formed again from the joined system when asked

    def combine(self, text: str, expression: sympy.Expr, values: Mapping[Any, sympy.Expr]) -> sympy.Expr:
        local = {symbol.name: value for symbol, value in values.items()}
        return self.table.expression(text, f"output {text!r}", local=local)

    def settle(self, value: sympy.Expr) -> sympy.Expr:
        return budget.cancel(budget.expand(value)) if value.free_symbols & self._unknowns else value

    def solve_linear(
        self, residuals: list[sympy.Expr], unknowns: list[sympy.Expr], names: list[str], what: str
    ) -> tuple[list[sympy.Expr], sympy.Matrix]:
        try:
            matrix, vector = sympy.linear_eq_to_matrix(residuals, unknowns)
        except _NONLINEAR:
            raise NonlinearSystemError(
                f"nonlinear {what} in {', '.join(names)}: no symbolic solution is available", names
            ) from None
        if identically_singular(matrix):
            raise singular(what, names)
        if len(unknowns) <= _SMALL_SYSTEM:
            return [budget.cancel(x) for x in matrix.LUsolve(vector)], matrix
        fraction_free = fraction_free_solution(matrix, vector)
        if fraction_free is not None:
            return fraction_free, matrix
        # Elimination without cancelling the rational functions it builds: cancelling is what
        # costs (minutes for four coupled loops), and the uncancelled form evaluates stably.
        return list(matrix.LUsolve(vector)), matrix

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
        self._add_implicit(tuple(symbols), tuple(r.xreplace(named) for r in residuals))
        return symbols, True


def _negated_sum(total: sympy.Add) -> sympy.Expr | None:
    """``-1 * total`` for a sum of plain terms, or None for sympy to form.

    sympy distributes the ``-1`` over the terms and adds the negated terms
    again: that sum splits each into its coefficient and the rest, builds
    the product anew and sorts. Here each term is built once, as that sum
    builds it (``-c`` times the rest), and the terms are sorted as it sorts
    them; a sum holding anything else (infinities, terms that repeat, sums
    or numeric powers among its terms) is left to sympy.
    """
    if not (total.is_commutative and global_parameters.evaluate and global_parameters.distribute):
        return None
    constant: sympy.Expr = sympy.S.Zero
    terms: list[sympy.Expr] = []
    rests: set[sympy.Expr] = set()
    for term in total.args:
        if term.is_Number:
            if not (term.is_Rational or term.is_Float) or constant is not sympy.S.Zero:
                return None
            constant = -term
            continue
        coefficient, rest = term.as_coeff_Mul()
        if not (coefficient.is_Rational or coefficient.is_Float) or rest in rests:
            return None
        if rest.is_Add or rest.is_Order or rest.is_Number or (rest.is_Pow and rest.base.is_Number):
            return None
        rests.add(rest)
        coefficient = -coefficient
        if coefficient is sympy.S.One:
            terms.append(rest)
        elif rest.is_Mul:
            terms.append(rest._new_rawargs(coefficient, *rest.args))
        else:
            terms.append(sympy.Mul(coefficient, rest))
    _addsort(terms)
    if constant is not sympy.S.Zero:
        terms.insert(0, constant)
    return sympy.Add._exec_constructor_postprocessors(sympy.Add._from_args(terms, True))


def _negated_product(product: sympy.Mul) -> sympy.Expr | None:
    """``-1 * product`` for a product of plain factors, or None for sympy to form.

    sympy multiplies the factors anew with ``-1``, which for plain factors
    (symbols, functions, powers of anything but a number) only negates the
    coefficient: what the product's own negation does without multiplying.
    """
    if not (product.is_commutative and global_parameters.evaluate and global_parameters.distribute):
        return None
    coefficient, rest = product.as_coeff_Mul()
    if not (coefficient.is_Rational or coefficient.is_Float):
        return None
    for factor in sympy.Mul.make_args(rest):
        if factor.is_Number or factor.is_Add or factor.is_Order or factor is sympy.I:
            return None
        if factor.is_Pow and factor.base.is_Number:
            return None
    return -product


def fraction_free_solution(matrix: sympy.Matrix, vector: sympy.Matrix) -> list[sympy.Expr] | None:
    """The solution of ``matrix x = vector`` as polynomials over one common denominator.

    Each row is first multiplied by the denominators of its entries, so that
    every entry is a polynomial with integer coefficients; fraction-free
    (Bareiss) elimination then divides exactly at each step, and its
    numerators and denominator stay polynomials of the size of a
    determinant, where Gaussian elimination nests fractions in fractions
    (a tree ten times larger with each coupled loop). None when an entry is
    not a rational function of symbols with rational coefficients (floats,
    ``sin(theta)``, ``sqrt(2)``): those are left to Gaussian elimination.

    ``matrix`` must be square and regular.
    """
    augmented = DomainMatrix.from_Matrix(matrix.row_join(vector))
    if not _exact_rational(augmented.domain):
        return None
    _, polynomial = augmented.clear_denoms_rowwise(convert=True)
    n = matrix.cols
    numerators, denominator = polynomial[:, :n].solve_den(polynomial[:, n:])
    ring = polynomial.domain
    tops = [numerators[i, 0].element for i in range(n)]
    if ring.is_PolynomialRing:
        denominator, *tops = _without_common_monomial([denominator, *tops])
    common = ring.to_sympy(denominator)
    return [ring.to_sympy(top) / common for top in tops]


def _without_common_monomial(polynomials: list[Any]) -> list[Any]:
    """``polynomials`` (sparse, of one ring) divided by the monomial that all their terms share.

    Clearing each row's denominators multiplies it by parameters that the
    elimination then carries into every term (``Ca**3*Cb**3*Rp4**3 ...``).
    """
    monomials = [m for p in polynomials for m in p.itermonoms()]
    common = monomial_min(*monomials) if monomials else ()
    if not any(common):
        return polynomials
    one = polynomials[0].ring.domain.one
    return [p.quo_term((common, one)) for p in polynomials]


def _exact_rational(domain: Any) -> bool:
    """True for the rationals and the polynomials or rational functions over them in plain symbols."""
    if domain.is_ZZ or domain.is_QQ:
        return True
    if not (domain.is_PolynomialRing or domain.is_FractionField):
        return False
    return (domain.domain.is_ZZ or domain.domain.is_QQ) and all(g.is_Symbol for g in domain.symbols)
