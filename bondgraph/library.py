"""The component library: ready-made parts with power ports (DC motor, gear pair, pipe ...).

Each part is a model file of ``bondgraph/models/components`` with a
``ports:`` list; a model file uses one as ``{name: motor, model: dc_motor}``
under ``components:``, Python code with :meth:`BondGraph.add_component`.
``bondgraph components`` lists them on the command line.

Examples
--------
>>> from bondgraph import BondGraph, library
>>> "dc_motor" in library.names()
True
>>> motor = library.component("dc_motor")
>>> [(p.name, p.domain, p.power) for p in motor.ports]
[('v', 'electrical', 'in'), ('shaft', 'rotational', 'out')]
>>> bg = BondGraph("drive").add("E", "Se", input="E")
>>> _ = bg.add_component("motor", motor, parameters={"K": 0.05})
>>> _ = bg.connect("E", "motor.v")
>>> bg.parameters["motor.K"]
0.05
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from .compose import Port
from .io.bundled import component_names, component_path
from .io.schema import load
from .model import BondGraph

__all__ = ["Part", "names", "path", "component", "info"]


@dataclass(frozen=True)
class Part:
    """What a library part is: its description, ports and default parameters."""

    name: str
    description: str
    ports: tuple[Port, ...]
    parameters: dict[str, float | str | None]

    def text(self) -> str:
        """A few lines for a listing: the description, then the ports and the parameters."""
        ports = ", ".join(
            f"{p.name} ({p.domain or 'any domain'}{', power ' + p.power if p.power else ''})" for p in self.ports
        )
        parameters = ", ".join(f"{k} = {v}" for k, v in self.parameters.items()) or "none"
        return f"{self.name}: {self.description.strip()}\n  ports: {ports}\n  parameters: {parameters}"


def names() -> list[str]:
    """The names of the library's parts, sorted."""
    return component_names()


def path(name: str) -> Path:
    """The model file of part ``name``."""
    return component_path(name)


def component(name: str) -> BondGraph:
    """Part ``name`` as a bond graph with ports, ready for :meth:`BondGraph.add_component`.

    Raises
    ------
    ModelFileError
        If the library has no part of that name (the message lists them).
    """
    bg = load(component_path(name))
    bg.source = name
    return bg


def info(name: str) -> Part:
    """Part ``name``'s description, ports and default parameters.

    Examples
    --------
    >>> info("dc_motor").parameters["K"]
    0.0436
    """
    bg = component(name)
    return Part(name, bg.description, bg.ports, dict(bg.parameters))
