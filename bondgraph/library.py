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
from pathlib import Path
from typing import TYPE_CHECKING

from .checks import refusal, shown
from .errors import ModelFileError

if TYPE_CHECKING:
    from .compose import Port
    from .model import BondGraph

__all__ = ["model_names", "model_path", "load_model", "Part", "names", "path", "component", "info"]


def _folders() -> list[Path]:
    package = Path(__file__).resolve().parent
    return [folder for folder in (package / "models", package.parent / "models") if folder.is_dir()]


def _find(name: object, names: list[str], folder: str, what: str) -> Path:
    """The file of ``name`` under each model folder's ``folder``, or a ModelFileError listing ``names``.

    A ``name`` that is not text is a :class:`~bondgraph.errors.ParameterTypeError` (a TypeError).
    """
    if not isinstance(name, str):
        raise refusal("name", f"the name of a {what} (text)", name, wrong=True)
    if name in names:
        for root in _folders():
            candidate = root / folder / f"{name}.yaml"
            if candidate.is_file():
                return candidate
    raise ModelFileError(f"no {what} {shown(name)}; expected one of {', '.join(names) or '(none found)'}")


# -- bundled models -----------------------------------------------------------


def model_names() -> list[str]:
    """Names of the bundled models, sorted.

    Examples
    --------
    >>> "rlc_series" in model_names()
    True
    """
    return sorted({p.stem for folder in _folders() for p in folder.glob("*.yaml")})


def model_path(name: str) -> Path:
    """The file of bundled model ``name`` (``"rlc_series"``).

    Raises
    ------
    ModelFileError
        If there is no bundled model of that name (the message lists them).
    ParameterTypeError
        If ``name`` is not text (also a TypeError).

    Examples
    --------
    >>> model_path("rlc_series").name
    'rlc_series.yaml'
    """
    return _find(name, model_names(), ".", "bundled model")


def load_model(name: str) -> BondGraph:
    """Load bundled model ``name``.

    Examples
    --------
    >>> load_model("rlc_series")
    BondGraph('rlc_series', 5 elements, 4 bonds)
    """
    from .io.schema import load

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


def names() -> list[str]:
    """The names of the library's parts, sorted.

    Examples
    --------
    >>> "dc_motor" in names()
    True
    """
    return sorted({p.stem for folder in _folders() for p in (folder / "components").glob("*.yaml")})


def path(name: str) -> Path:
    """The model file of part ``name`` (``"dc_motor"``).

    Raises
    ------
    ModelFileError
        If the library has no part of that name (the message lists them).
    ParameterTypeError
        If ``name`` is not text (also a TypeError).

    Examples
    --------
    >>> path("dc_motor").parent.name
    'components'
    """
    return _find(name, names(), "components", "library component")


def component(name: str) -> BondGraph:
    """Part ``name`` as a bond graph with ports, ready for :meth:`BondGraph.add_component`.

    Raises
    ------
    ModelFileError
        If the library has no part of that name (the message lists them).
    """
    from .io.schema import load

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
