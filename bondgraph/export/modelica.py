"""Modelica: one flat ``model`` with its parameters (and their values), states, inputs and outputs.

Every name becomes a Modelica identifier (``I2.p`` -> ``I2_p``) and keeps
its engine name as the description string. An implicit algebraic loop is
written as it is, ``0 = g(x, z, u)``: the Modelica tool solves it.
"""

from __future__ import annotations

from typing import ClassVar

import sympy

from ..expr import TIME
from .names import MODELICA_KEYWORDS, model_identifier
from .plan import Plan, Quantity
from .printing import C99Printer, print_rows
from .text import modelica_string

__all__ = ["ModelicaPrinter", "modelica_model"]


class ModelicaPrinter(C99Printer):
    """The C99 printer, with Modelica's spelling where the two languages differ.

    Powers are ``a^b``, ``abs``, ``sign``, ``min``, ``max`` are Modelica's
    built-in functions, and a piecewise expression is ``if ... then ... else``.
    Constants are literals, as in C: Modelica has no ``M_PI``.
    """

    printmethod = "_modelicacode"
    language = "Modelica"
    reserved_words: ClassVar[set[str]] = set()  # the identifiers are Modelica's already

    def _print_Pow(self, expr: sympy.Pow) -> str:
        precedence = sympy.printing.precedence.precedence(expr)
        if expr.exp == sympy.S.Half:
            return f"sqrt({self._print(expr.base)})"
        return f"{self.parenthesize(expr.base, precedence)}^{self.parenthesize(expr.exp, precedence)}"

    def _print_Abs(self, expr: sympy.Abs) -> str:
        return f"abs({self._print(expr.args[0])})"

    def _print_sign(self, expr: sympy.sign) -> str:
        return f"sign({self._print(expr.args[0])})"

    def _print_Min(self, expr: sympy.Min) -> str:
        return self._nested("min", list(expr.args))

    def _print_Max(self, expr: sympy.Max) -> str:
        return self._nested("max", list(expr.args))

    def _nested(self, name: str, args: list[sympy.Expr]) -> str:
        if len(args) == 1:
            return self._print(args[0])
        return f"{name}({self._print(args[0])}, {self._nested(name, args[1:])})"

    def _print_Piecewise(self, expr: sympy.Piecewise) -> str:
        text = ""
        for value, condition in reversed(expr.args):
            if condition == sympy.true and not text:
                text = self._print(value)
            else:
                text = f"(if {self._print(condition)} then {self._print(value)} else {text or '0.0'})"
        return text

    def _print_Heaviside(self, expr: sympy.Heaviside) -> str:
        return self._print(expr.rewrite(sympy.Piecewise))

    def _print_And(self, expr: sympy.And) -> str:
        return "(" + " and ".join(self._print(a) for a in expr.args) + ")"

    def _print_Or(self, expr: sympy.Or) -> str:
        return "(" + " or ".join(self._print(a) for a in expr.args) + ")"

    def _print_Relational(self, expr: sympy.core.relational.Relational) -> str:
        """Modelica compares Reals with ``<``, ``<=``, ``>``, ``>=`` only (no ``==``, and ``<>`` for ``!=``)."""
        if expr.rel_op in ("==", "!="):
            a, b = (self.parenthesize(arg, sympy.printing.precedence.PRECEDENCE["Relational"]) for arg in expr.args)
            if expr.rel_op == "==":
                return f"({a} >= {b} and {a} <= {b})"
            return f"({a} < {b} or {a} > {b})"
        return str(super()._print_Relational(expr))

    def _print_Not(self, expr: sympy.Not) -> str:
        return f"(not {self._print(expr.args[0])})"


def _described(q: Quantity) -> str:
    return modelica_string(q.name + (f" [{q.unit}]" if q.unit else ""))


def modelica_model(plan: Plan, name: str | None = None) -> str:
    """The text of the ``.mo`` file: ``model <name> ... end <name>;``."""
    names, outputs = plan.identifiers(MODELICA_KEYWORDS)
    model = model_identifier(plan.name if name is None else name, MODELICA_KEYWORDS)
    mapping: dict[sympy.Basic, sympy.Basic] = {TIME: sympy.Symbol("time")}
    for group in (plan.states, plan.inputs, plan.parameters, plan.unknowns):
        mapping.update({q.symbol: sympy.Symbol(names[q.name]) for q in group})
    printer = ModelicaPrinter({"strict": True})

    def rows(expressions: tuple[sympy.Expr, ...]) -> list[str]:
        return print_rows(list(expressions), mapping, printer, "Modelica", plan.name, cse=False).rows

    lines = [f"model {model} {modelica_string(plan.description or plan.name + ': a bond graph')}"]
    lines += [f"  parameter Real {names[q.name]} = {float(q.value)!r} {_described(q)};"  # type: ignore[arg-type]
              for q in plan.parameters]
    lines += [f"  input Real {names[q.name]} {_described(q)};" for q in plan.inputs]
    lines += [f"  output Real {ident} {_described(q)};" for q, ident in zip(plan.outputs, outputs)]
    lines += [f"  Real {names[q.name]}(start = 0.0, fixed = true) {_described(q)};" for q in plan.states]
    lines += [f"  Real {names[q.name]}(start = 0.0) {modelica_string('unknown of an algebraic loop ' + q.name)};"
              for q in plan.unknowns]
    lines.append("equation")
    lines += [f"  der({names[q.name]}) = {code};" for q, code in zip(plan.states, rows(plan.rhs))]
    lines += [f"  0 = {code};" for code in rows(plan.gs)]
    lines += [f"  {ident} = {code};" for ident, code in zip(outputs, rows(plan.ys))]
    info = modelica_string("Generated by bondgraph from the bond graph " + plan.name)
    lines.append(f"  annotation(Documentation(info = {info}));")
    lines.append(f"end {model};")
    return "\n".join(lines) + "\n"
