"""The symbols of a model: parameters, states, inputs, and element expressions."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import sympy

from ..elements import Element
from ..errors import ModelError
from ..expr import TIME, parse_expression_names
from ..model import BondGraph
from ..variables import owner_of

__all__ = ["SymbolTable", "state_name", "coenergy_name"]


def state_name(element: Element) -> str:
    """``X.q`` for a C, ``X.p`` for an I."""
    return element.spec.state_name(element.name)


def coenergy_name(element: Element) -> str:
    """``X.e`` for a C, ``X.f`` for an I."""
    return element.spec.coenergy_name(element.name)


@dataclass
class SymbolTable:
    """Maps the names of a model to sympy symbols and records parameter values."""

    bg: BondGraph
    states: dict[str, sympy.Symbol]
    inputs: dict[str, sympy.Symbol]
    values: dict[sympy.Symbol, float | None]

    @classmethod
    def of(cls, bg: BondGraph, state_names: list[str], *, symbolic: bool = True) -> SymbolTable:
        """The table of ``bg`` with these states (``symbolic=False``: names only, for numeric work)."""
        states: dict[str, Any] = (
            {name: sympy.Symbol(name, real=True) for name in state_names}
            if symbolic
            else dict.fromkeys(state_names)
        )
        inputs: dict[str, sympy.Symbol] = {}
        for element in bg.elements:
            if element.input is not None:
                inputs.setdefault(element.input, sympy.Symbol(element.input, real=True))
        table = cls(bg, states, inputs, {})
        table._check_clashes()
        return table

    def _check_clashes(self) -> None:
        problems = []
        bg = self.bg

        # elements whose name is their parameter's symbol, among the names that can clash (one pass)
        candidates = set(self.inputs).union(bg.parameters)
        candidates.update(key for e in bg.elements if e.params for key in e.params)
        numeric = {
            e.name for e in bg.elements if e.name in candidates and isinstance(e.value, (int, float))
        } if candidates else set()
        numeric_element = numeric.__contains__

        for name in self.inputs:
            if numeric_element(name):
                problems.append(
                    f"element {name!r}: its name is its parameter's symbol, but {name!r} is also an input"
                )
        for name in self.bg.parameters:
            if name in self.inputs:
                problems.append(f"parameter {name!r} has the same name as an input")
            elif numeric_element(name):
                problems.append(
                    f"parameter {name!r} has the same name as element {name!r}, whose value "
                    "is a number: rename one of them"
                )
        aux = {a.name for a in self.bg.aux_states}
        local_values: dict[str, tuple[str, object]] = {}
        for element in (e for e in self.bg.elements if e.params):
            for key, value in element.params.items():
                if key in self.inputs:
                    problems.append(
                        f"element {element.name!r}: local parameter {key!r} has the name of an input; rename one"
                    )
                if key in aux:
                    problems.append(
                        f"element {element.name!r}: local parameter {key!r} has the name of an auxiliary state; "
                        "rename one"
                    )
                if not isinstance(value, (int, float)):
                    continue  # an expression parameter is substituted into its own element only
                shared = self.bg.parameters.get(key, value)
                if key in self.bg.parameters and shared != value:
                    problems.append(
                        f"element {element.name!r}: local parameter {key!r} = {value!r} differs from the "
                        f"shared parameter {key!r} = {shared!r}; rename one"
                    )
                if key != element.name and numeric_element(key):
                    problems.append(
                        f"element {element.name!r}: local parameter {key!r} has the name of element {key!r}, "
                        "whose value is a number (its parameter's symbol); rename one"
                    )
                first = local_values.setdefault(key, (element.name, value))
                if first[1] != value:  # numeric local parameters share one symbol
                    problems.append(
                        f"element {element.name!r}: local parameter {key!r} = {value!r} differs from the one "
                        f"of element {first[0]!r} ({first[1]!r}); rename one"
                    )
        for name in sorted(aux):
            if name in self.inputs:
                problems.append(f"auxiliary state {name!r} has the name of an input; rename one")
            if name in self.bg.parameters:
                problems.append(f"auxiliary state {name!r} has the name of a parameter; rename one")
            if numeric_element(name):
                problems.append(
                    f"auxiliary state {name!r} has the name of element {name!r}, whose value is a number "
                    "(its parameter's symbol); rename one"
                )
        if problems:
            raise ModelError.collected(problems)

    @property
    def names(self) -> dict[str, sympy.Basic]:
        """Names an expression may use: states, inputs, shared parameters."""
        found: dict[str, sympy.Basic] = {}
        found.update(self.states)
        found.update(self.inputs)
        return found

    def parameter(self, name: str) -> sympy.Symbol:
        """The symbol of a shared parameter, recording its value (resolving expressions)."""
        symbol = sympy.Symbol(name, real=True)
        if symbol not in self.values:
            raw = self.bg.parameters.get(name)
            self.values[symbol] = None
            if isinstance(raw, (int, float)):
                self.values[symbol] = float(raw)
            elif isinstance(raw, str):
                expression = self.expression(raw, f"parameter {name!r}")
                self.values[symbol] = _number_or_none(expression, self.values)
        return symbol

    def expression(
        self,
        text: str,
        where: str,
        local: Mapping[str, sympy.Basic] | None = None,
        params: Mapping[str, float | str] | None = None,
    ) -> sympy.Expr:
        """Parse ``text``; unknown names become (symbolic) parameters."""
        expression, _, names = self._parse(text, where, local, params)
        return self._resolve(expression, names, where)

    def _parse(
        self,
        text: str,
        where: str,
        local: Mapping[str, sympy.Basic] | None,
        params: Mapping[str, float | str] | None,
    ) -> tuple[sympy.Expr, tuple[str, ...], dict[str, sympy.Basic]]:
        """``text`` parsed with the known names; also the names it writes, and the names known."""
        names = dict(self.names)
        for key, raw in (params or {}).items():
            names[key] = self._local_parameter(key, raw, where)
        names.update(local or {})
        expression, used = parse_expression_names(text, names=names, where=where)
        return expression, used, names

    def _resolve(self, expression: sympy.Expr, names: Mapping[str, sympy.Basic], where: str) -> sympy.Expr:
        """``expression`` with each symbol ``names`` does not hold made a parameter or a co-energy."""
        replacements = {
            s: self.parameter(s.name) if self._is_parameter_name(s.name) else self._variable(s.name, where)
            for s in expression.free_symbols
            if isinstance(s, sympy.Symbol) and s.name not in names and s != TIME
        }
        return expression.xreplace(replacements) if replacements else expression

    def _is_parameter_name(self, name: str) -> bool:
        """Plain names are parameters; so are a component's (``motor.K``, ``motor.La``), which are dotted."""
        return "." not in name or name in self.bg.parameters or name in self.bg

    def _variable(self, name: str, where: str) -> sympy.Expr:
        """A dotted name: the co-energy of an integral storage (``L.f`` = ``L.p/L``), else an error.

        A dotted name is never a parameter: parameters are plain names.
        """
        owner = owner_of(name)
        element = next((e for e in self.bg.elements if e.name == owner), None)
        if element is not None and element.spec.is_storage and coenergy_name(element) == name:
            state = self.states.get(state_name(element))
            if state is not None:
                if element.law is not None:
                    law, symbol = self.law(element, "law")
                    return law.xreplace({symbol: state})
                parameter = self.value_of(element)
                if parameter is None:
                    raise ModelError(f"element {element.name!r} ({element.kind}): expected a value, found none")
                return state / parameter
            raise ModelError(
                f"{where}: {name!r} is the co-energy of {owner!r}, which is not a state here (its "
                "causality is derivative); expected a state, an input or a parameter"
            )
        known = ", ".join(self.names) or "none"
        raise ModelError(
            f"{where}: {name!r} names no state, input or integral storage's co-energy; "
            f"expected one of: {known} (or a plain parameter name)"
        )

    def _local_parameter(self, key: str, raw: float | str, where: str) -> sympy.Basic:
        if isinstance(raw, (int, float)):
            symbol = sympy.Symbol(key, real=True)
            known = self.values.get(symbol)
            if symbol in self.values and known is not None and known != float(raw):
                raise ModelError(
                    f"{where}: local parameter {key!r} = {raw} clashes with another value "
                    f"{known} of the same name; rename one of them"
                )
            self.values[symbol] = float(raw)
            return symbol
        return self.expression(raw, f"{where} parameter {key!r}")

    def value_of(self, element: Element) -> sympy.Expr | None:
        """The element's parameter as an expression (its own name if a number)."""
        value = element.parameter
        if value is None:
            return None
        where = f"element {element.name!r} value"
        if isinstance(value, (int, float)):
            symbol = sympy.Symbol(element.name, real=True)
            self.values[symbol] = float(value)
            return symbol
        return self.expression(value, where, params=element.params)

    def law(self, element: Element, law_field: str) -> tuple[sympy.Expr, sympy.Symbol]:
        """Parse the element's law ``law_field``; return it with its argument's symbol."""
        text = getattr(element, law_field)
        variable = element.spec.law_arguments[law_field]
        symbol = sympy.Dummy(variable, real=True)
        expression = self.expression(
            text, f"element {element.name!r} law", local={variable: symbol}, params=element.params
        )
        return expression, symbol

    def law_at(self, element: Element, law_field: str, argument: sympy.Symbol) -> sympy.Expr | None:
        """The element's law ``law_field`` parsed with ``argument`` for its variable, or None.

        This is :meth:`law` with its symbol then replaced by ``argument``, in
        one parse instead of two constructions of the expression, for a symbol
        (a state) that can enter the law only where its variable is written.
        None when it might enter elsewhere too: through a name with a dot (a
        state, or an integral storage's co-energy, whose laws may hold it), or
        through a local parameter given as an expression.
        """
        if not all(isinstance(raw, (int, float)) for raw in element.params.values()):
            return None
        variable = element.spec.law_arguments[law_field]
        where = f"element {element.name!r} law"
        expression, used, names = self._parse(getattr(element, law_field), where, {variable: argument}, element.params)
        if any("." in name for name in used):
            return None
        return self._resolve(expression, names, where)


def _number_or_none(expression: sympy.Expr, values: Mapping[sympy.Symbol, float | None]) -> float | None:
    known = {s: v for s, v in values.items() if v is not None}
    result = sympy.sympify(expression.xreplace(known))  # a lone symbol becomes a float
    return float(result) if result.is_number else None
