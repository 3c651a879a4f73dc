"""The exceptions raised by bondgraph, in one tree.

::

    BondGraphError (ValueError)      anything bondgraph refuses
    ├── ModelError                   bad structure: unknown kind, duplicate name,
    │                                wrong port count, dangling or parallel bond
    ├── ModelFileError               file, YAML or expression problems (with line)
    ├── CausalConflictError          sources or fixed laws that contradict each other
    ├── AlgebraicLoopError           an algebraic loop that cannot be solved
    ├── ParameterError               missing or non-finite numeric values
    ├── DomainError                  equations evaluated where they are not defined:
    │                                a law outside its domain (sqrt of a negative),
    │                                a division by zero, an overflow
    └── BudgetError                  a simulation or study past its budget of steps
                                     or memory (max_steps=, max_memory=)

Every message says what was expected, what was found, and where.

``OpenPortWarning`` (a ``UserWarning``) says that ports of components are
joined to nothing.

``SingularityWarning`` (a ``UserWarning``) says that derived equations have a
state-dependent denominator that can vanish: the model is singular there.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

__all__ = [
    "BondGraphError",
    "ModelError",
    "ModelFileError",
    "CausalConflictError",
    "AlgebraicLoopError",
    "ParameterError",
    "DomainError",
    "BudgetError",
    "SingularityWarning",
    "OpenPortWarning",
]


class BondGraphError(ValueError):
    """Base class of every error bondgraph raises on purpose.

    Parameters
    ----------
    message : str
        One line saying what was expected, what was found and where.
    problems : sequence of str, optional
        When several problems were collected before raising, each of them.
    """

    def __init__(self, message: str, problems: Sequence[str] = ()) -> None:
        super().__init__(message)
        self.message = message
        self.problems: tuple[str, ...] = tuple(problems) or (message,)

    @classmethod
    def collected(cls, problems: Iterable[str], what: str = "model") -> BondGraphError:
        """Build one error out of several collected problems."""
        items = list(problems)
        if len(items) == 1:
            return cls(items[0], items)
        text = f"{len(items)} problems in the {what}:\n" + "\n".join(f"  - {p}" for p in items)
        return cls(text, items)


class ModelError(BondGraphError):
    """The bond graph's structure is not valid."""


class ModelFileError(BondGraphError):
    """A model file, its YAML or one of its expressions is not valid.

    Attributes
    ----------
    path : str or None
        The file, when the text came from one.
    line : int or None
        The 1-based line of the first problem, when known.
    """

    def __init__(
        self,
        message: str,
        problems: Sequence[str] = (),
        path: str | None = None,
        line: int | None = None,
    ) -> None:
        super().__init__(message, problems)
        self.path = path
        self.line = line


class CausalConflictError(BondGraphError):
    """Causality cannot be assigned: two fixed causalities contradict each other.

    Attributes
    ----------
    junction : str
        The element where the contradiction shows.
    elements : tuple of str
        The sources (or fixed-causality elements) that contradict each other.
    path : str
        The causal path, e.g. ``"E1 -> TF1 -> J <- E2"``.
    """

    def __init__(
        self,
        message: str,
        junction: str = "",
        elements: Sequence[str] = (),
        path: str = "",
    ) -> None:
        super().__init__(message)
        self.junction = junction
        self.elements = tuple(elements)
        self.path = path


class AlgebraicLoopError(BondGraphError):
    """An algebraic loop is singular, or a numeric loop solve did not converge.

    Attributes
    ----------
    variables : tuple of str
        The loop variables.
    """

    def __init__(self, message: str, variables: Sequence[str] = ()) -> None:
        super().__init__(message)
        self.variables = tuple(variables)


class ParameterError(BondGraphError):
    """A numeric value is missing or not finite.

    Attributes
    ----------
    names : tuple of str
        The parameters, inputs or states that are missing or bad.
    """

    def __init__(self, message: str, names: Sequence[str] = ()) -> None:
        super().__init__(message)
        self.names = tuple(names)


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
        self, message: str, element: str = "", law: str = "", value: float = math.nan, time: float = math.nan
    ) -> None:
        super().__init__(message)
        self.element = element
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
        The argument that sets the budget: ``"max_steps"`` or ``"max_memory"``.
    limit : float
        Its value (steps, or bytes).
    needed : float
        The steps taken, or the bytes estimated, when the budget was met.
    detail : str
        What happened, without the advice on raising the budget.
    """

    def __init__(
        self, message: str, budget: str = "", limit: float = math.nan, needed: float = math.nan, detail: str = ""
    ) -> None:
        super().__init__(message)
        self.budget = budget
        self.limit = limit
        self.needed = needed
        self.detail = detail or message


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
