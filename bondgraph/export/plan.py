"""What every exporter needs from state equations, checked once before anything is written."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import sympy

from ..derive.equations import StateEquations
from ..errors import ModelError
from ..expr import TIME
from ..model import model_text_problem
from ..numeric import check_equations, parameter_values
from ..variables import qualified, unit_of
from .names import identifiers, model_identifier

__all__ = ["Plan", "Quantity", "prepare"]


@dataclass(frozen=True)
class Quantity:
    """One state, input, output, parameter or loop unknown: its engine name, symbol, unit and value."""

    name: str
    symbol: sympy.Symbol | None
    unit: str | None = None
    value: float | None = None


@dataclass(frozen=True)
class Plan:
    """The equations of a model, ready to print: the symbols in a fixed order, every parameter valued.

    ``fx, fz, gx, gz`` are the dense Jacobians of the right-hand side and of
    the loop residuals by the states and the loop unknowns; the state
    Jacobian of a model with loops is ``fx - fz gz^-1 gx``.
    """

    name: str
    ident: str
    description: str
    states: tuple[Quantity, ...]
    inputs: tuple[Quantity, ...]
    outputs: tuple[Quantity, ...]
    parameters: tuple[Quantity, ...]
    unknowns: tuple[Quantity, ...]
    rhs: tuple[sympy.Expr, ...]
    ys: tuple[sympy.Expr, ...]
    gs: tuple[sympy.Expr, ...]
    fx: sympy.Matrix
    fz: sympy.Matrix
    gx: sympy.Matrix
    gz: sympy.Matrix

    def identifiers(self, keywords: Iterable[str]) -> tuple[dict[str, str], tuple[str, ...]]:
        """Identifiers of the names (parameters, states, inputs, unknowns) and, apart, of the outputs.

        An output may share its name with a state (``theta``): it gets an
        identifier of its own all the same.
        """
        words = frozenset(keywords)
        names = identifiers([q.name for group in (self.parameters, self.states, self.inputs, self.unknowns)
                             for q in group], words)
        outputs: list[str] = []
        for q in self.outputs:
            outputs.append(identifiers([q.name], words, [*names.values(), *outputs])[q.name])
        return names, tuple(outputs)


def prepare(eqs: StateEquations, what: str) -> Plan:
    """The plan of ``eqs``, or a clear error when ``what`` (e.g. ``"export to C"``) cannot be done.

    Raises
    ------
    ModelError
        When the model's name or description holds a character that no
        target can carry (see :func:`bondgraph.model.model_text_problem`),
        the equations need the time derivative of an input, or hold a
        symbol that is neither a state, an input, a parameter nor time.
    ParameterError
        When a parameter has no value (an export needs every default).
    """
    check_equations(eqs, linear=False)
    model = eqs.model
    for text, label in ((model.name, "model name"), (model.description, "model description")):
        # BondGraph() checked both; this catches a name set afterwards (bg.name = ...)
        problem = (model_text_problem(text, label, one_line=label == "model name") if isinstance(text, str)
                   else f"{label}: expected text, found {type(text).__name__}")
        if problem:
            raise ModelError(f"cannot {what}: {problem}")
    if eqs.input_derivatives or eqs.derivative_symbols:
        raise ModelError(
            f"model {eqs.model.name!r}: cannot {what}: the equations need the time derivative of "
            f"{', '.join(eqs.input_derivatives)} (an improper input-output map); give the model a storage "
            "or a resistor that removes the derivative causality"
        )
    values = parameter_values(eqs)  # a ParameterError naming every parameter without a value
    known = {TIME, *eqs.state_symbols, *eqs.input_symbols, *eqs.algebraic, *values}
    stray = sorted(
        {s.name for e in (*eqs.rhs, *eqs.output_rhs, *eqs.residuals) for s in e.free_symbols} - {s.name for s in known}
    )
    if stray:
        raise ModelError(f"model {eqs.model.name!r}: cannot {what}: the equations hold {', '.join(stray)}, "
                         "which is neither a state, an input nor a parameter")
    jac = eqs.jacobians
    return Plan(
        name=model.name,
        ident=model_identifier(model.name),
        description=model.description,
        states=tuple(Quantity(n, s, unit_of(model, n)) for n, s in zip(eqs.states, eqs.state_symbols)),
        inputs=tuple(Quantity(n, s, _input_unit(eqs, n)) for n, s in zip(eqs.inputs, eqs.input_symbols)),
        outputs=tuple(Quantity(n, None, unit_of(model, n)) for n in eqs.outputs),
        parameters=tuple(Quantity(s.name, s, None, values[s]) for s in eqs.parameters),
        unknowns=tuple(Quantity(z.name, z) for z in eqs.algebraic),
        rhs=tuple(eqs.rhs),
        ys=tuple(eqs.output_rhs),
        gs=tuple(eqs.residuals),
        fx=sympy.Matrix(jac.A),
        fz=sympy.Matrix(jac.Az),
        gx=sympy.Matrix(jac.Gx),
        gz=sympy.Matrix(jac.Gz),
    )


def _input_unit(eqs: StateEquations, name: str) -> str | None:
    """The unit of an input: the effort or flow of the source it drives, when that has a domain."""
    model = eqs.model
    for element in model.elements:
        if element.input == name:
            quantity = element.spec.fixed_role
            return unit_of(model, qualified(element.name, quantity)) if quantity else None
    return None
