"""The exceptions raised by bondgraph, in one tree.

::

    BondGraphError (ValueError)      anything bondgraph refuses
    ├── ModelError                   bad structure: unknown kind, duplicate name,
    │   │                            wrong port count, dangling or parallel bond
    │   └── ModelTypeError           (also an ArgumentTypeError) not a model, not
    │                                names, where one is expected
    ├── ModelFileError               file, YAML or expression problems (with line)
    ├── CausalConflictError          sources or fixed laws that contradict each other
    ├── AlgebraicLoopError           an algebraic loop that cannot be solved
    ├── ParameterError               a wrong value: missing, not finite, out of range
    │   └── ParameterTypeError       (also an ArgumentTypeError) a value of the wrong
    │                                type: text or a list where a number is expected
    ├── DomainError                  equations evaluated where they are not defined:
    │                                a law outside its domain (sqrt of a negative),
    │                                a division by zero, an overflow
    ├── BudgetError                  a simulation or a study past its budget of steps
    │                                or memory (max_steps=, max_memory=)
    └── ArgumentTypeError (also TypeError)   an argument of the wrong type, most
                                     often raised as ModelTypeError or ParameterTypeError

An argument of the wrong type is a :class:`TypeError` as well, as Python's own
functions make it, and still a :class:`BondGraphError` (so ``except
BondGraphError`` catches it) of the class it always was. A wrong value of the
right type is a :class:`ValueError`.

Every message says what was expected, what was found, and where. Every error
also carries what it is about as fields, each empty when it does not apply,
so that a program (the command line, the notes on where a component's
element is defined) reads them instead of the message:

``argument``
    The Python argument the error is about (``"max_steps"``, ``"u"``, ``"t"``).
``detail``
    The message without the Python spelling of ``argument`` (the
    ``argument: `` the message begins with) and without ``advice``: what a
    front end that names the argument its own way (a command-line flag) shows
    after its own name for it.
``advice``
    The Python advice the message ends with (``give u={name: ...}``), which a
    front end replaces by its own.
``element``
    The element the error is about.
``names``
    The names the error is about: parameters, inputs, states, elements.
``path``, ``line``
    The file and the 1-based line, when the problem is in a file.

``OpenPortWarning`` (a ``UserWarning``) says that ports of components are
joined to nothing.

``SingularityWarning`` (a ``UserWarning``) says that derived equations have a
state-dependent denominator that can vanish: the model is singular there.

Examples
--------
>>> error = ParameterError.about("rtol", "expected a number between 0 and 1, found 2", names=["rtol"])
>>> str(error), error.argument, error.detail
('rtol: expected a number between 0 and 1, found 2', 'rtol', 'expected a number between 0 and 1, found 2')
>>> wrong = ParameterTypeError.about("t", "expected a finite end time, found str 'x'")
>>> isinstance(wrong, TypeError), isinstance(wrong, ParameterError), isinstance(wrong, ValueError)
(True, True, True)
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any, TypeVar

__all__ = [
    "BondGraphError",
    "ModelError",
    "ModelFileError",
    "CausalConflictError",
    "AlgebraicLoopError",
    "ParameterError",
    "DomainError",
    "BudgetError",
    "ArgumentTypeError",
    "ModelTypeError",
    "ParameterTypeError",
    "SingularityWarning",
    "OpenPortWarning",
]

_E = TypeVar("_E", bound="BondGraphError")


class BondGraphError(ValueError):
    """Base class of every error bondgraph raises on purpose.

    Parameters
    ----------
    message : str
        One line saying what was expected, what was found and where.
    problems : sequence of str, optional
        When several problems were collected before raising, each of them.
    argument, detail, advice, element, names, path, line
        What the error is about (see :mod:`bondgraph.errors`); each
        defaults to empty (``line`` to None). ``detail`` defaults to the
        message.
    """

    def __init__(
        self,
        message: str,
        problems: Sequence[str] = (),
        *,
        argument: str = "",
        detail: str = "",
        advice: str = "",
        element: str = "",
        names: Iterable[str] = (),
        path: str | None = "",
        line: int | None = None,
    ) -> None:
        super().__init__(message)
        self.message = message
        self.problems: tuple[str, ...] = tuple(problems) or (message,)
        self.argument = argument
        self.detail = detail or message
        self.advice = advice
        self.element = element
        self.names: tuple[str, ...] = tuple(names)
        self.path = path or ""
        self.line = line

    @classmethod
    def about(cls: type[_E], argument: str, detail: str, *, where: str = "", advice: str = "", **fields: Any) -> _E:
        """The error about ``argument``: ``"{where}: {argument}: {detail}; {advice}"``.

        ``where`` (the function, or the model) and ``advice`` are left out when
        empty; the fields ``argument``, ``detail`` and ``advice`` are set, and
        any other field given.
        """
        message = f"{where}: " if where else ""
        message += f"{argument}: {detail}" + (f"; {advice}" if advice else "")
        return cls(message, argument=argument, detail=detail, advice=advice, **fields)

    @classmethod
    def collected(cls: type[_E], problems: Iterable[str], what: str = "model", **fields: Any) -> _E:
        """Build one error out of several collected problems."""
        items = list(problems)
        if len(items) == 1:
            return cls(items[0], items, **fields)
        text = f"{len(items)} problems in the {what}:\n" + "\n".join(f"  - {p}" for p in items)
        return cls(text, items, **fields)


class ModelError(BondGraphError):
    """The bond graph's structure is not valid."""


class ModelFileError(BondGraphError):
    """A model file, its YAML or one of its expressions is not valid.

    Attributes
    ----------
    path : str
        The file, when the text came from one ("" otherwise).
    line : int or None
        The 1-based line of the first problem, when known.
    """

    def __init__(
        self,
        message: str,
        problems: Sequence[str] = (),
        path: str | None = None,
        line: int | None = None,
        **fields: Any,
    ) -> None:
        super().__init__(message, problems, path=path, line=line, **fields)


class CausalConflictError(BondGraphError):
    """Causality cannot be assigned: two fixed causalities contradict each other.

    Attributes
    ----------
    junction : str
        The element where the contradiction shows.
    elements : tuple of str
        The sources (or fixed-causality elements) that contradict each other.
    path : str
        The causal path, e.g. ``"E1 -> TF1 -> J <- E2"`` (for this error
        ``path`` is the causal path: causality has no file).
    names : tuple of str
        Every element on the causal path, once each.
    """

    def __init__(
        self,
        message: str,
        junction: str = "",
        elements: Sequence[str] = (),
        path: str = "",
        **fields: Any,
    ) -> None:
        super().__init__(message, path=path, **fields)
        self.junction = junction
        self.elements = tuple(elements)


class AlgebraicLoopError(BondGraphError):
    """An algebraic loop is singular, or a numeric loop solve did not converge.

    Attributes
    ----------
    variables : tuple of str
        The loop variables.
    """

    def __init__(self, message: str, variables: Sequence[str] = (), **fields: Any) -> None:
        super().__init__(message, **fields)
        self.variables = tuple(variables)


class ParameterError(BondGraphError):
    """A value is wrong: missing, not finite, or out of its range.

    Attributes
    ----------
    names : tuple of str
        The parameters, inputs or states that are missing or bad.
    """

    def __init__(self, message: str, names: Iterable[str] = (), **fields: Any) -> None:
        super().__init__(message, names=names, **fields)


class DomainError(BondGraphError):
    """The numeric equations were evaluated where they are not defined.

    A law was given a value outside its domain (the square root of a negative
    effort), or the right-hand side divided by zero or overflowed. The result
    would have been NaN or infinite; it is refused instead of passed on.

    Attributes
    ----------
    element : str
        The element whose law left its domain ("" when no law is to blame).
    law : str
        That law, as written in the model.
    value : float
        The value that left the domain.
    time : float
        The time of the evaluation.
    """

    def __init__(
        self,
        message: str,
        element: str = "",
        law: str = "",
        value: float = math.nan,
        time: float = math.nan,
        **fields: Any,
    ) -> None:
        super().__init__(message, element=element, **fields)
        self.law = law
        self.value = value
        self.time = time


class BudgetError(BondGraphError):
    """A simulation or a study would go past its budget of solver steps or of memory.

    A solver that keeps stepping without reaching the end of its span stops
    after ``max_steps`` steps; a result, a parameter grid or a sample that
    would take more than ``max_memory`` bytes is refused before it is
    allocated. The message says which budget, what was reached or estimated,
    and how to raise it (the budgets are described in
    :mod:`bondgraph.simulation.budget`).

    Attributes
    ----------
    budget : str
        The argument that sets the budget: ``"max_steps"`` or ``"max_memory"``
        (``argument`` too).
    limit : float
        Its value (steps, or bytes).
    needed : float
        The steps taken, or the bytes estimated, when the budget was met.
    detail : str
        What happened, without the advice on raising the budget.
    """

    def __init__(
        self,
        message: str,
        budget: str = "",
        limit: float = math.nan,
        needed: float = math.nan,
        detail: str = "",
        **fields: Any,
    ) -> None:
        fields.setdefault("argument", budget)
        super().__init__(message, detail=detail, **fields)
        self.budget = budget
        self.limit = limit
        self.needed = needed


class ArgumentTypeError(BondGraphError, TypeError):
    """An argument of the wrong type: text, None, a list or a mapping where something else is expected.

    It is a :class:`TypeError`, as Python's own functions make a wrong type,
    and a :class:`BondGraphError`. Most are raised as one of its two kinds,
    which keep the class such a refusal always had: :class:`ParameterTypeError`
    for a value (a ParameterError) and :class:`ModelTypeError` for what is
    not a model or not names (a ModelError). A wrong value of the right type
    is a ValueError only.
    """


class ParameterTypeError(ArgumentTypeError, ParameterError):
    """A value of the wrong type (a ParameterError and a TypeError): ``simulate(eqs, "1")``."""


class ModelTypeError(ArgumentTypeError, ModelError):
    """Not a model, or not names, where one is expected (a ModelError and a TypeError)."""


#: The kind of :class:`ArgumentTypeError` each error class is raised as, for a wrong type.
_TYPED: dict[type[BondGraphError], type[BondGraphError]] = {
    ParameterError: ParameterTypeError,
    ModelError: ModelTypeError,
    BondGraphError: ArgumentTypeError,
}


def wrong_type(error: type[BondGraphError]) -> type[BondGraphError]:
    """The class to raise for a wrong type where ``error`` is raised for a wrong value.

    Examples
    --------
    >>> wrong_type(ModelError).__name__, wrong_type(ParameterError).__name__
    ('ModelTypeError', 'ParameterTypeError')
    """
    if issubclass(error, ArgumentTypeError):
        return error
    for kind, typed in _TYPED.items():
        if issubclass(error, kind):
            return typed
    return error


class SingularityWarning(UserWarning):
    """The state equations divide by an expression of the states that can be zero.

    Attributes
    ----------
    denominators : tuple of str
        The denominators, as text.
    """

    def __init__(self, message: str, denominators: Sequence[str] = ()) -> None:
        super().__init__(message)
        self.denominators = tuple(denominators)


class OpenPortWarning(UserWarning):
    """Ports of the model's components are joined to no bond.

    An open port adds nothing to its junction: at a 1-junction no effort, at
    a 0-junction no flow, as if it were ended by a zero source. That is
    sometimes meant (an unloaded shaft end) and often a forgotten bond.

    Attributes
    ----------
    ports : tuple of str
        The open ports (``"gear.out"``).
    """

    def __init__(self, message: str, ports: Sequence[str] = ()) -> None:
        super().__init__(message)
        self.ports = tuple(ports)
