"""Where the model files that ship with bondgraph are: the bundled models and the component library.

They live in ``bondgraph/models`` of an installed package, or in ``models/``
next to the package in a source checkout; the component library (parts with
power ports, see :mod:`bondgraph.library`) in their ``components`` folder.
This module finds files by name and reads none, so the reader of model
files can resolve a component's library name without loading anything.
"""

from __future__ import annotations

from pathlib import Path

from ..checks import refusal, shown
from ..errors import ModelFileError

__all__ = ["model_names", "model_path", "component_names", "component_path"]


def _folders() -> list[Path]:
    package = Path(__file__).resolve().parent.parent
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


def component_names() -> list[str]:
    """Names of the library's components, sorted.

    Examples
    --------
    >>> "dc_motor" in component_names()
    True
    """
    return sorted({p.stem for folder in _folders() for p in (folder / "components").glob("*.yaml")})


def component_path(name: str) -> Path:
    """The model file of library component ``name`` (``"dc_motor"``).

    Raises
    ------
    ModelFileError
        If the library has no component of that name (the message lists them).
    ParameterTypeError
        If ``name`` is not text (also a TypeError).

    Examples
    --------
    >>> component_path("dc_motor").parent.name
    'components'
    """
    return _find(name, component_names(), "components", "library component")
