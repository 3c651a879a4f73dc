"""Messages in the hierarchy's terms: where an element of a component is defined.

An element copied from a component has a hierarchical name (``motor.La``)
and an origin (the component's file and line). When an error of the
derivation is about such an element (its fields ``element`` and ``names``,
the elements of a causal conflict, the variables of an algebraic loop), the
file and line are added to its message, with the chain of component uses
that brought it in::

    ... dependent storage motor.Jr ... [motor.Jr: dc_motor.yaml line 9, component motor at drive.yaml line 5]

The message is never read back: what an error is about is in its fields.

Examples
--------
>>> import pathlib, tempfile
>>> from bondgraph import load
>>> folder = pathlib.Path(tempfile.mkdtemp())
>>> _ = (folder / "mass.yaml").write_text(
...     "elements: [{name: J, type: '1'}, {name: m, type: I, value: 2.0}]\\n"
...     "bonds: [[J, m]]\\nports: [{name: end, at: J}]\\n")
>>> _ = (folder / "two.yaml").write_text(
...     "components: [{name: a, model: mass.yaml}]\\n"
...     "elements: [{name: J, type: '1'}, {name: m, type: I, value: 1.0}]\\n"
...     "bonds: [[J, m], [J, a.end]]\\n")
>>> print(locations(load(folder / "two.yaml"), ["a.m"]))
[a.m: mass.yaml line 1, component a at two.yaml line 1]
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any, TypeVar

from ..errors import AlgebraicLoopError, BondGraphError, CausalConflictError
from ..model import BondGraph
from ..variables import port_variable, split_outermost

__all__ = ["locations", "located", "defined_at"]

_F = TypeVar("_F", bound=Callable[..., Any])


def defined_at(model: BondGraph, name: str) -> str | None:
    """``"dc_motor.yaml line 9, component motor at drive.yaml line 5"`` for element ``motor.Jr``; else None."""
    if "." not in name or name not in model.origins:
        return None
    uses = []
    graph, rest = model, name
    while "." in rest:
        head, rest = split_outermost(rest)
        use = next((c for c in graph.components if c.name == head), None)
        if use is None:
            break
        if use.where:
            uses.append(f"component {head} at {_short(use.where)}")
        graph = use.model
    return ", ".join([_short(model.origins[name]), *reversed(uses)])


def locations(model: BondGraph, names: Iterable[str]) -> str:
    """The bracketed origins of the elements of components among ``names`` ("" when there is none).

    A name may be an element (``motor.La``) or one of its variables
    (``motor.La.p``); each element is listed once, in the order given.
    """
    if not model.components:
        return ""
    found: dict[str, str] = {}
    for token in names:
        for name in _candidates(token):
            if name in model and name not in found:
                where = defined_at(model, name)
                if where:
                    found[name] = where
                break
    return "[" + "; ".join(f"{name}: {where}" for name, where in found.items()) + "]" if found else ""


def about(error: BondGraphError) -> tuple[str, ...]:
    """The names ``error`` is about: its element and names, a conflict's elements, a loop's variables."""
    names = [error.element, *error.names]
    if isinstance(error, CausalConflictError):
        names += [error.junction, *error.elements]
    if isinstance(error, AlgebraicLoopError):
        names += list(error.variables)
    return tuple(dict.fromkeys(name for name in names if name))


def located(function: _F) -> _F:
    """Add the origins of component elements to the messages of the errors ``function`` raises.

    The model is the first argument, or the ``model`` of a result given first.
    """

    @functools.wraps(function)
    def run(*args: Any, **kwargs: Any) -> Any:
        try:
            return function(*args, **kwargs)
        except BondGraphError as error:
            model = args[0] if args and isinstance(args[0], BondGraph) else getattr(args[0], "model", None)
            if isinstance(model, BondGraph) and model.components:
                _annotate(error, model)
            raise

    return run  # type: ignore[return-value]


def _annotate(error: BondGraphError, model: BondGraph) -> None:
    if getattr(error, "_located", False):
        return
    note = locations(model, about(error))
    if not note:
        return
    single = error.problems == (error.message,)
    error.message = f"{error.message} {note}"
    if single:
        error.problems = (error.message,)
    error.args = (error.message, *error.args[1:])
    error._located = True  # type: ignore[attr-defined]


def _candidates(token: str) -> Iterable[str]:
    """``motor.Jr.p`` may name the element ``motor.Jr``: the token, then without its last part."""
    yield token
    variable = port_variable(token)
    if variable is not None:
        yield variable.owner


def _short(where: str) -> str:
    """``/long/path/dc_motor.yaml line 9`` as ``dc_motor.yaml line 9``."""
    file, _, line = where.rpartition(" line ")
    return f"{Path(file).name} line {line}" if file else where
