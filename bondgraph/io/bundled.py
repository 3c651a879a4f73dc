"""Where the model files that ship with bondgraph are: the bundled models and the component library.

They live in ``bondgraph/models`` of an installed package, or in ``models/``
next to the package in a source checkout; the component library (parts with
power ports, see :mod:`bondgraph.library`) in their ``components`` folder.
This module finds files by name and reads none, so the reader of model
files can resolve a component's library name without loading anything.
"""

from __future__ import annotations

from pathlib import Path

from ..checks import shown
from ..errors import ModelFileError

__all__ = ["model_names", "model_path", "component_names", "component_path"]


def _folders() -> list[Path]:
    package = Path(__file__).resolve().parent.parent
    return [folder for folder in (package / "models", package.parent / "models") if folder.is_dir()]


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

    Examples
    --------
    >>> model_path("rlc_series").name
    'rlc_series.yaml'
    """
    if not isinstance(name, str) or name not in model_names():
        raise ModelFileError(
            f"no bundled model {shown(name)}; expected one of {', '.join(model_names()) or '(none found)'}"
        )
    for folder in _folders():
        candidate = folder / f"{name}.yaml"
        if candidate.is_file():
            return candidate
    raise ModelFileError(
        f"no bundled model {name!r}; expected one of {', '.join(model_names()) or '(none found)'}"
    )


def component_names() -> list[str]:
    """Names of the library's components, sorted.

    Examples
    --------
    >>> "dc_motor" in component_names()
    True
    """
    return sorted({p.stem for folder in _folders() for p in (folder / "components").glob("*.yaml")})


def component_path(name: str) -> Path:
    """The file of library component ``name`` (``"dc_motor"``).

    Examples
    --------
    >>> component_path("dc_motor").parent.name
    'components'
    """
    for folder in _folders():
        candidate = folder / "components" / f"{name}.yaml"
        if isinstance(name, str) and name in component_names() and candidate.is_file():
            return candidate
    raise ModelFileError(
        f"no library component {shown(name)}; expected one of {', '.join(component_names()) or '(none)'}"
    )
