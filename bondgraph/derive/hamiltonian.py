"""The port-Hamiltonian form of state equations: ``dx/dt = (J - R) dH/dx + G u``, ``y = G^T dH/dx``.

:func:`port_hamiltonian` (and :meth:`StateEquations.port_hamiltonian`) reads
the form from the derived equations:

* ``H`` is the energy stored in the model, up to a constant: for each
  storage the integral of its co-energy variable over its energy variable,
  from the reference point its kind states
  (:attr:`~bondgraph.elements.ElementKind.energy_reference`, inside the
  law's domain) to the state: ``q**2/(2 C)`` for a linear C, ``p**2/(2 I)``
  for an I, ``integrate(law(s), (s, 0, q))`` for a nonlinear law of C,
  ``RT*(q*log(K*q) - q + 1/K)`` for ``e = RT*log(K*q)`` with the reference
  ``1/K``; dependent storages included, their energy variable given by the
  states. Only ``dH/dx`` enters the form, so the constant is immaterial.
* The right-hand side of a junction structure with resistors, transformers
  and gyrators (modulated ones too) is linear in the co-energies
  ``e = dH/dx`` and the inputs: ``f = M e + G u``. The co-energies are
  replaced by symbols of their own, and ``M`` and ``G`` are read as the
  coefficients, after checking that nothing else is left (the remainder is
  exactly 0 and the coefficients hold no co-energy nor input). Then
  ``J = (M - M^T)/2`` and ``R = -(M + M^T)/2``.
* An auxiliary state (an angle, the integral of a flow) stores no energy: its
  column of ``M`` multiplies ``dH/dx = 0`` and is chosen as minus the
  transpose of its row, so that ``J`` is skew-symmetric and ``R`` has no row
  for it.

Refused, with the reason (a :class:`~bondgraph.errors.ModelError`): nonlinear
algebraic loops left implicit, co-energy coordinates, dependent storages
whose energy needs an input's derivative or a nonlinear law, and rates that
are not linear in the co-energies and inputs (a nonlinear resistor law, a
modulus that depends on a storage's state, a source of fixed value or one
modulated by the states, which acts as no input).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import sympy

from ..errors import ModelError
from ..model import BondGraph
from ..variables import owner_of
from .equations import jacobian
from .symbols import SymbolTable

if TYPE_CHECKING:
    from .equations import StateEquations

__all__ = ["PortHamiltonian", "port_hamiltonian"]


@dataclass(frozen=True)
class PortHamiltonian:
    """``dx/dt = (J(x) - R(x)) dH/dx + G(x) u``, ``y = G(x)^T dH/dx``.

    Attributes
    ----------
    states, inputs : tuple of str
        The names of ``x`` and ``u``, as in the state equations.
    outputs : tuple of str
        The power-conjugate outputs ``y``, one per input: the flow on the bond
        of an effort source (``V.f``), the effort on that of a flow source
        (``S.e``), signed so that ``y^T u`` is the power the sources deliver.
    state_symbols, input_symbols : tuple of sympy.Symbol
    H : sympy.Expr
        The stored energy, a function of the states.
    grad_H : sympy.ImmutableMatrix
        ``dH/dx``, one row per state: the co-energies (the effort of each C,
        the flow of each I).
    J : sympy.ImmutableMatrix
        The interconnection, skew-symmetric.
    R : sympy.ImmutableMatrix
        The dissipation, symmetric (positive semidefinite for passive resistors).
    G : sympy.ImmutableMatrix
        The input matrix, one column per input.
    parameters : mapping of sympy.Symbol to float or None
        The parameter values of the equations.
    equations : StateEquations
        The equations the form was read from.
    """

    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    state_symbols: tuple[sympy.Symbol, ...]
    input_symbols: tuple[sympy.Symbol, ...]
    H: sympy.Expr
    grad_H: sympy.ImmutableMatrix
    J: sympy.ImmutableMatrix
    R: sympy.ImmutableMatrix
    G: sympy.ImmutableMatrix
    parameters: Mapping[sympy.Symbol, float | None] = field(repr=False)
    equations: StateEquations = field(repr=False, compare=False)

    @property
    def output_rhs(self) -> sympy.ImmutableMatrix:
        """``y = G^T dH/dx``, one row per input."""
        return sympy.ImmutableMatrix(self.G.T * self.grad_H)

    @property
    def rhs(self) -> sympy.ImmutableMatrix:
        """``(J - R) dH/dx + G u``: the state equations' right-hand side, rebuilt from the form."""
        u = sympy.ImmutableMatrix(list(self.input_symbols)) if self.input_symbols else sympy.zeros(0, 1)
        return sympy.ImmutableMatrix((self.J - self.R) * self.grad_H + self.G * u)

    def latex(self) -> str:
        """``H``, ``J``, ``R``, ``G`` and the outputs in LaTeX, in the symbols of the state equations.

        One ``aligned`` block, the model's names written as in
        :meth:`StateEquations.latex`.
        """
        from ..render.latex import symbol_names

        names = symbol_names(self.equations)

        def tex(value: sympy.Basic) -> str:
            return sympy.latex(value, symbol_names=names, mat_delim="[")

        rows = [
            r"\dot{x} &= \left(J - R\right) \nabla H + G u,\quad y = G^\top \nabla H",
            f"H &= {tex(self.H)}",
            rf"\nabla H &= {tex(self.grad_H)}",
            f"J &= {tex(self.J)}",
            f"R &= {tex(self.R)}",
        ]
        if self.inputs:
            rows.append(f"G &= {tex(self.G)}")
            outputs = ", ".join(rf"\mathrm{{{_escaped(name)}}}" for name in self.outputs)
            rows.append(rf"y &= \left[{outputs}\right]^\top")
        return "\\begin{aligned}\n" + " \\\\\n".join(rows) + "\n\\end{aligned}"

    def __repr__(self) -> str:
        return f"PortHamiltonian(states={list(self.states)}, inputs={list(self.inputs)}, outputs={list(self.outputs)})"


def _escaped(name: str) -> str:
    return name.replace("_", r"\_")


def port_hamiltonian(eqs: StateEquations) -> PortHamiltonian:
    """The port-Hamiltonian form of ``eqs`` (see the module docstring for what is refused)."""
    name = eqs.model.name
    where = f"model {name!r}: port-Hamiltonian form"
    if eqs.coordinates != "energy":
        raise ModelError(
            f"{where}: the states are co-energy variables; derive the equations with "
            "coordinates='energy' (the form needs the energy variables q and p as states)"
        )
    if eqs.algebraic:
        unknowns = ", ".join(str(z) for z in eqs.algebraic)
        raise ModelError(
            f"{where}: the equations keep unknowns that are solved numerically ({unknowns}: a nonlinear "
            "algebraic loop, or a law inverted numerically), so the rates are no explicit functions of the "
            "co-energies"
        )
    if eqs.derivative_symbols:
        raise ModelError(
            f"{where}: a dependent storage needs the derivative of input {', '.join(eqs.input_derivatives)}, "
            "which is no input of the form G u"
        )
    model = eqs.model
    aux = {a.name for a in model.aux_states}
    table = SymbolTable.of(model, list(eqs.states))
    x = list(eqs.state_symbols)
    u = list(eqs.input_symbols)
    storages = [i for i, s in enumerate(eqs.states) if s not in aux]
    coenergies: dict[int, sympy.Expr] = {}
    linear: dict[int, sympy.Expr] = {}  # the storage's parameter, for a linear law
    references: dict[int, sympy.Expr] = {}  # the state's value where the storage's energy is zero
    energy = sympy.Integer(0)
    for i in storages:
        element = model.element(owner_of(eqs.states[i]))
        law, parameter = _storage_law(table, element.name, model, where)
        references[i] = _reference(table, element.name, model, law, set(x), where)
        if law is not None:
            phi, argument = law
            coenergies[i] = phi.xreplace({argument: x[i]})
        else:
            assert parameter is not None
            coenergies[i] = x[i] / parameter
            linear[i] = parameter
        energy += _energy(law, parameter, references[i], x[i])
    for dependent in eqs.dependent:
        element = model.element(dependent.name)
        law, parameter = _storage_law(table, element.name, model, where)
        if law is not None:
            raise ModelError(
                f"{where}: the dependent storage {element.name!r} has the nonlinear law {element.law!r}; "
                "its energy is then no quadratic form of the states, and the rates are not read as linear in "
                "the gradient of H here; give it a linear law or make it integral (derive_equations(prefer=...))",
                element=element.name,
            )
        constraint = sympy.sympify(dependent.constraint)
        if constraint.free_symbols & set(u):
            raise ModelError(
                f"{where}: the dependent storage {element.name!r} is fixed by an input ({dependent}); its energy "
                "is then no function of the states alone",
                element=element.name,
            )
        reference = _reference(table, element.name, model, None, set(x), where)
        energy += _energy(None, parameter, reference, constraint)
    H = sympy.expand(energy) if not any(i not in linear for i in storages) else energy
    if eqs.dependent:
        terms = sympy.Add.make_args(H)
        grad = [sympy.Add(*(sympy.diff(t, xi) for t in terms if xi in t.free_symbols)) for xi in x]
    else:  # the derivative of the integral of a law is the law
        grad = [coenergies.get(i, sympy.Integer(0)) for i in range(len(x))]
    z = [sympy.Dummy(f"e_{eqs.states[i]}", real=True) for i in range(len(x))]
    rates = [sympy.sympify(r) for r in eqs.rhs]
    if eqs.dependent:
        rates = _in_gradient_quadratic(rates, H, x, z, storages, where)
    else:
        rates = _in_gradient(rates, x, z, coenergies, linear, references, storages, eqs.states, where)
    M, G = _coefficients(rates, z, u, storages, eqs.states, where)
    n = len(x)
    for a in (i for i in range(n) if i not in storages):  # no energy: its column is free, chosen skew
        for i in range(n):
            M[i, a] = -M[a, i] if i in storages else sympy.Integer(0)
    J = sympy.ImmutableMatrix(n, n, lambda i, j: _half(M[i, j] - M[j, i]))
    R = sympy.ImmutableMatrix(n, n, lambda i, j: _half(-(M[i, j] + M[j, i])))
    return PortHamiltonian(
        states=eqs.states,
        inputs=eqs.inputs,
        outputs=_conjugate_outputs(model, eqs.inputs),
        state_symbols=tuple(x),
        input_symbols=tuple(u),
        H=H,
        grad_H=sympy.ImmutableMatrix(n, 1, [sympy.cancel(g) for g in grad]),
        J=J,
        R=R,
        G=sympy.ImmutableMatrix(G),
        parameters=eqs.parameters,
        equations=eqs,
    )


def _half(value: sympy.Expr) -> sympy.Expr:
    return sympy.Integer(0) if value == 0 else sympy.cancel(value / 2)


def _storage_law(
    table: SymbolTable, element_name: str, model: BondGraph, where: str
) -> tuple[tuple[sympy.Expr, sympy.Symbol] | None, sympy.Expr | None]:
    """``((law, its argument), None)`` for a storage with a law, ``(None, parameter)`` for a linear one."""
    element = model.element(element_name)
    if element.law is not None:
        return table.law(element, "law"), None
    parameter = table.value_of(element)
    if parameter is None:
        raise ModelError(f"{where}: element {element.name!r} ({element.kind}) has no value", element=element.name)
    return None, parameter


def _reference(
    table: SymbolTable,
    element_name: str,
    model: BondGraph,
    law: tuple[sympy.Expr, sympy.Symbol] | None,
    states: set[sympy.Symbol],
    where: str,
) -> sympy.Expr:
    """The value of the storage's energy variable at which its stored energy is zero, as its kind states it.

    Refused when it depends on the states or inputs, or lies outside the
    domain of the storage's law (the law is not finite and real there).
    """
    element = model.element(element_name)
    spec = element.spec
    text = spec.energy_reference
    reference = table.expression(text, f"{where}: element {element.name!r} energy reference", element=element)
    moving = sorted(str(s) for s in reference.free_symbols & (states | set(table.inputs.values())))
    if moving:
        raise ModelError(
            f"{where}: element {element.name!r} ({element.kind}): expected an energy reference of constants, "
            f"found {text!r}, which depends on {', '.join(moving)}"
        )
    if law is not None:
        phi, argument = law
        at = phi.xreplace({argument: reference})
        if at.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo) or at.is_finite is False or at.is_extended_real is False:
            raise ModelError(
                f"{where}: element {element.name!r} ({element.kind}): its law {element.law!r} is "
                f"not finite at the reference {spec.energy} = {text} of its stored energy (found "
                f"{sympy.sstr(at)}); expected a kind whose energy_reference lies inside the law's domain"
            )
    return reference


def _energy(
    law: tuple[sympy.Expr, sympy.Symbol] | None, parameter: sympy.Expr | None, reference: sympy.Expr, at: sympy.Expr
) -> sympy.Expr:
    """The integral of the co-energy over the energy variable from ``reference`` to ``at``.

    ``(at**2 - reference**2) / (2 parameter)`` for a linear law; for a
    nonlinear one, sympy's integral of the law (left unevaluated if sympy
    finds no closed form: its gradient is still the law).
    """
    if law is None:
        assert parameter is not None
        return (at**2 - reference**2) / (2 * parameter) if reference != 0 else at**2 / (2 * parameter)
    phi, argument = law
    s = sympy.Dummy("s", real=True)
    return sympy.integrate(phi.xreplace({argument: s}), (s, reference, at))


def _in_gradient(
    rates: list[sympy.Expr], x: list[sympy.Symbol], z: list[sympy.Symbol], coenergies: Mapping[int, sympy.Expr],
    linear: Mapping[int, sympy.Expr], references: Mapping[int, sympy.Expr], storages: Sequence[int],
    states: Sequence[str], where: str,
) -> list[sympy.Expr]:
    """The rates with each storage's co-energy replaced by its symbol ``z``.

    A linear storage's state is ``parameter * z``; a nonlinear one's must
    appear through its law only: with ``r`` its energy reference (inside the
    law's domain) and ``c = (f - f(x=r)) / (phi(x) - phi(r))`` free of ``x``,
    ``f = c z + f(x=r) - c phi(r)``.
    """
    out = []
    for row, rate in enumerate(rates):
        rate = rate.xreplace({x[i]: linear[i] * z[i] for i in storages if i in linear})
        for i in storages:
            if i in linear or x[i] not in rate.free_symbols:
                continue
            phi = coenergies[i]
            at_reference = rate.xreplace({x[i]: references[i]})
            phi_reference = phi.xreplace({x[i]: references[i]})
            coefficient = sympy.cancel((rate - at_reference) / (phi - phi_reference))
            if x[i] in coefficient.free_symbols:
                raise ModelError(
                    f"{where}: the rate of {states[row]} is {sympy.sstr(rates[row])}, in which the state {states[i]} "
                    f"appears otherwise than through its co-energy {sympy.sstr(phi)}: the rate is not linear in "
                    "the gradient of H (a modulus or a law that depends on a storage's state)"
                )
            rate = coefficient * z[i] + at_reference - coefficient * phi_reference
        out.append(rate)
    return out


def _in_gradient_quadratic(
    rates: list[sympy.Expr], H: sympy.Expr, x: list[sympy.Symbol], z: list[sympy.Symbol],
    storages: Sequence[int], where: str,
) -> list[sympy.Expr]:
    """The rates in ``z = dH/dx`` of a quadratic ``H = x^T Q x / 2``: ``x = Q^-1 z`` over the storages."""
    xs = [x[i] for i in storages]
    Q = sympy.hessian(H, xs)
    if Q.free_symbols & set(x):
        raise ModelError(f"{where}: the stored energy {sympy.sstr(H)} is not a quadratic form of the states")
    det = sympy.cancel(Q.det())
    if det == 0:
        raise ModelError(f"{where}: the stored energy {sympy.sstr(H)} is degenerate (its Hessian is singular)")
    solved = Q.LUsolve(sympy.Matrix([z[i] for i in storages]))
    replace = {xi: sympy.cancel(v) for xi, v in zip(xs, solved, strict=True)}
    return [r.xreplace(replace) for r in rates]


def _coefficients(
    rates: list[sympy.Expr], z: list[sympy.Symbol], u: list[sympy.Symbol], storages: Sequence[int],
    states: Sequence[str], where: str,
) -> tuple[sympy.Matrix, sympy.Matrix]:
    """``M`` (columns of the storages) and ``G`` with ``rates = M z + G u`` exactly, or a ModelError."""
    n = len(rates)
    zs = [z[i] for i in storages]
    variables = set(zs) | set(u)
    M = sympy.zeros(n, n)
    G = sympy.zeros(n, len(u))
    expanded = [sympy.expand(rate) for rate in rates]
    derivatives = jacobian(expanded, [*zs, *u])  # term by term: cheap for the linear terms
    for (row, column), value in derivatives.todok().items():
        if column < len(zs):
            M[row, storages[column]] = sympy.cancel(value)
        else:
            G[row, column - len(zs)] = sympy.cancel(value)
    for row, rate in enumerate(expanded):
        coefficients = [M[row, i] for i in storages] + list(G.row(row))
        if any(c.free_symbols & variables for c in coefficients):
            raise ModelError(
                f"{where}: the rate of {states[row]} is not linear in the co-energies and the inputs "
                f"({sympy.sstr(rate)}); a nonlinear resistor law, or a modulus that depends on them, "
                "is not of the form (J - R) grad H + G u"
            )
        linear = sum(M[row, i] * z[i] for i in storages) + sum(G[row, k] * uk for k, uk in enumerate(u))
        rest = sympy.cancel(rate - linear)
        if rest != 0:
            raise ModelError(
                f"{where}: the rate of {states[row]} has the term {sympy.sstr(rest)}, which is no co-energy times "
                "a coefficient of the junction structure and no input: a source of fixed value, a source "
                "modulated by the states or the time, or a potential that is not a storage; give such a "
                "source an input, or model the potential as a C"
            )
    return M, G


def _conjugate_outputs(model: BondGraph, inputs: Sequence[str]) -> tuple[str, ...]:
    """For each input the sum of its sources' power-conjugate variables, signed as power into the model."""
    names = []
    for name in inputs:
        terms = []
        for element in model.elements:
            if element.input != name:
                continue
            role = element.spec.fixed_role
            variable = "f" if role == "e" else "e"
            (bond,) = model.bonds_of(element.name)
            sign = "" if bond.tail == element.name else "-"
            terms.append(f"{sign}{element.name}.{variable}")
        text = " + ".join(terms).replace("+ -", "- ")
        names.append(text or name)
    return tuple(names)

