"""The symbols of a model: parameters, states, inputs, and element expressions."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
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
    _given: dict[str, sympy.Expr] = field(default_factory=dict, repr=False)  # shared parameters, resolved
    _own: dict[str, dict[str, sympy.Expr]] = field(default_factory=dict, repr=False)  # elements' constants
    _resolving: list[str] = field(default_factory=list, repr=False)  # the definitions being parsed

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
        """Refuse names that would read as two things: an expression names a thing without saying which.

        An element's own constants (its ``params``) are its own symbols
        (``A.K``), so they clash with no other element's; inside the element a
        key hides the shared parameter of its name. A key is still refused
        when it is the name of an input, of an auxiliary state, or of another
        element whose value is a number (whose symbol is its name).
        """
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
        for name in bg.parameters:
            if name in self.inputs:
                problems.append(f"parameter {name!r} has the same name as an input")
            elif numeric_element(name):
                problems.append(
                    f"parameter {name!r} has the same name as element {name!r}, whose value "
                    "is a number: rename one of them"
                )
        aux = {a.name for a in bg.aux_states}
        for element in (e for e in bg.elements if e.params):
            for key in element.params:
                if key in self.inputs:
                    problems.append(
                        f"element {element.name!r}: local parameter {key!r} has the name of an input; rename one"
                    )
                if key in aux:
                    problems.append(
                        f"element {element.name!r}: local parameter {key!r} has the name of an auxiliary state; "
                        "rename one"
                    )
                if key != element.name and numeric_element(key):
                    problems.append(
                        f"element {element.name!r}: local parameter {key!r} has the name of element {key!r}, "
                        "whose value is a number (its parameter's symbol); rename one"
                    )
        for name in sorted(aux):
            if name in self.inputs:
                problems.append(f"auxiliary state {name!r} has the name of an input; rename one")
            if name in bg.parameters:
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

    def parameter(self, name: str) -> sympy.Expr:
        """What the parameter ``name`` is in the equations, recording its value.

        A parameter given as a number (or None: no value) is the symbol of its
        name; an element's own constant is the symbol ``A.K``
        (:meth:`~bondgraph.elements.Element.constant_name`). A parameter given
        as an expression of other names is that expression: ``n: 2*g`` puts
        ``2*g`` where ``n`` is written, so that the equations hold ``g``, which
        is then set, swept and fitted like any parameter.
        """
        known = self._given.get(name)
        if known is not None:
            return known
        own = self.bg.constant(name)
        if own is not None:
            return self._constants(own[0])[own[1]]
        symbol = sympy.Symbol(name, real=True)
        if symbol in self.values:  # an element's own symbol (its value is a number), or one with no value
            return symbol
        value = self._value_of_name(name, self.bg.parameters.get(name), f"parameter {name!r}")
        self._given[name] = value
        return value

    def number(self, name: str) -> float | None:
        """The value of the parameter ``name`` as a number, or None when it has none."""
        return _number_or_none(self.parameter(name), self.values)

    def _value_of_name(self, name: str, raw: float | str | None, where: str) -> sympy.Expr:
        """The symbol ``name`` with the value ``raw`` recorded, or the expression ``raw`` if it names others."""
        symbol = sympy.Symbol(name, real=True)
        if not isinstance(raw, str):
            self.values[symbol] = None if raw is None else float(raw)
            return symbol
        if name in self._resolving:
            chain = [*self._resolving[self._resolving.index(name):], name]
            raise ModelError(
                f"{where}: its expression leads back to it ({' -> '.join(chain)}); expected a number "
                "or an expression of other parameters"
            )
        self._resolving.append(name)
        try:
            expression = self.expression(raw, where)
        finally:
            self._resolving.pop()
        if expression.free_symbols:
            return expression
        self.values[symbol] = _number_or_none(expression, self.values)
        return symbol

    def _constants(self, element: Element) -> dict[str, sympy.Expr]:
        """The element's own constants by key: the symbol ``A.K`` of each, or its expression."""
        found = self._own.get(element.name)
        if found is None:
            found = {}
            for key, raw in element.params.items():
                name = element.constant_name(key)
                found[key] = self._value_of_name(name, raw, f"element {element.name!r} parameter {key!r}")
            self._own[element.name] = found
        return found

    def expression(
        self,
        text: str,
        where: str,
        local: Mapping[str, sympy.Basic] | None = None,
        element: Element | None = None,
    ) -> sympy.Expr:
        """Parse ``text``; unknown names become (symbolic) parameters.

        ``element``: the text is one of that element's, which reads its own
        constants (``params``) by their keys, before the shared parameters,
        and which an error about the text names. ``local`` names come before
        both (a law's argument).
        """
        expression, _, names = self._parse(text, where, local, element)
        return self._resolve(expression, names, where, element.name if element is not None else "")

    def _parse(
        self,
        text: str,
        where: str,
        local: Mapping[str, sympy.Basic] | None,
        element: Element | None,
    ) -> tuple[sympy.Expr, tuple[str, ...], dict[str, sympy.Basic]]:
        """``text`` parsed with the known names; also the names it writes, and the names known."""
        names = dict(self.names)
        if element is not None and element.params:
            names.update(self._constants(element))
        names.update(local or {})
        expression, used = parse_expression_names(text, names=names, where=where)
        return expression, used, names

    def _resolve(
        self, expression: sympy.Expr, names: Mapping[str, sympy.Basic], where: str, element: str = ""
    ) -> sympy.Expr:
        """``expression`` with each symbol ``names`` does not hold made a parameter or a co-energy."""
        replacements = {
            s: self.parameter(s.name) if self._is_parameter_name(s.name) else self._variable(s.name, where, element)
            for s in expression.free_symbols
            if isinstance(s, sympy.Symbol) and s.name not in names and s != TIME
        }
        return expression.xreplace(replacements) if replacements else expression

    def _is_parameter_name(self, name: str) -> bool:
        """Plain names are parameters; so are dotted ones that name one.

        Those are a component's (``motor.K``, ``motor.La``) and an element's
        own constants (``A.K``).
        """
        bg = self.bg
        return "." not in name or name in bg.parameters or name in bg or bg.constant(name) is not None

    def _variable(self, name: str, where: str, of: str = "") -> sympy.Expr:
        """A dotted name: the co-energy of an integral storage (``L.f`` = ``L.p/L``), else an error.

        A dotted name is never a parameter: parameters are plain names. ``of``
        is the element whose expression it is in, which an error names.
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
                    raise ModelError(f"element {element.name!r} ({element.kind}): expected a value, found none",
                                     element=element.name)
                return state / parameter
            raise ModelError(
                f"{where}: {name!r} is the co-energy of {owner!r}, which is not a state here (its "
                "causality is derivative); expected a state, an input or a parameter",
                element=of, names=[name, owner],
            )
        known = ", ".join(self.names) or "none"
        raise ModelError(
            f"{where}: {name!r} names no state, input or integral storage's co-energy; "
            f"expected one of: {known} (or a plain parameter name)",
            element=of, names=[name],
        )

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
        return self.expression(value, where, element=element)

    def law(self, element: Element, law_field: str) -> tuple[sympy.Expr, sympy.Symbol]:
        """Parse the element's law ``law_field``; return it with its argument's symbol."""
        text = getattr(element, law_field)
        variable = element.spec.law_arguments[law_field]
        symbol = sympy.Dummy(variable, real=True)
        expression = self.expression(text, f"element {element.name!r} law", local={variable: symbol}, element=element)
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
        expression, used, names = self._parse(getattr(element, law_field), where, {variable: argument}, element)
        if any("." in name for name in used):
            return None
        return self._resolve(expression, names, where, element.name)


def _number_or_none(expression: sympy.Expr, values: Mapping[sympy.Symbol, float | None]) -> float | None:
    known = {s: v for s, v in values.items() if v is not None}
    result = sympy.sympify(expression.xreplace(known))  # a lone symbol becomes a float
    return float(result) if result.is_number else None
