"""The model files that ship with bondgraph: bundled models and the component library.

*Bundled models* (RLC circuit, DC motor, quarter car ...) are whole models:
:func:`model_names`, :func:`model_path`, :func:`load_model`. *Parts* of the
component library (DC motor, gear pair, pipe ...) are models with power
ports, in the ``components`` folder: a model file uses one as
``{name: motor, model: dc_motor}`` under ``components:``, Python code with
:meth:`BondGraph.add_component`; :func:`names`, :func:`path`,
:func:`component`, :func:`info`. ``bondgraph components`` lists them on the
command line.

They live in ``bondgraph/models`` of an installed package, or in ``models/``
next to the package in a source checkout.

Examples
--------
>>> from bondgraph import BondGraph, library
>>> "rlc_series" in library.model_names()
True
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

from .compose import Port
from .io.bundled import component_names, component_path, model_names, model_path
from .io.schema import load
from .model import BondGraph

__all__ = ["model_names", "model_path", "load_model", "Part", "names", "path", "component", "info"]


# -- bundled models -----------------------------------------------------------


def load_model(name: str) -> BondGraph:
    """Load bundled model ``name``.

    Examples
    --------
    >>> load_model("rlc_series")
    BondGraph('rlc_series', 5 elements, 4 bonds)
    """
    return load(model_path(name))


# -- parts of the component library -------------------------------------------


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


#: The names of the library's parts, sorted (``"dc_motor" in names()``).
names = component_names

#: The model file of part ``name`` (``path("dc_motor")``); a ModelFileError lists the parts when there is none.
path = component_path


def component(name: str) -> BondGraph:
    """Part ``name`` as a bond graph with ports, ready for :meth:`BondGraph.add_component`.

    Raises
    ------
    ModelFileError
        If the library has no part of that name (the message lists them).
    """
    bg = load(path(name))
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
