"""The model files that ship with bondgraph (the tilt mechanism, RLC, DC motor ...)."""

from __future__ import annotations

from pathlib import Path

from .errors import ModelFileError
from .model import BondGraph
from .modelfile import load

__all__ = ["model_names", "model_path", "load_model"]


def _folders() -> list[Path]:
    here = Path(__file__).resolve().parent
    return [folder for folder in (here / "models", here.parent / "models") if folder.is_dir()]


def model_names() -> list[str]:
    """Names of the bundled models, sorted.

    Examples
    --------
    >>> "tilt_mechanism_paper" in model_names()
    True
    """
    return sorted({p.stem for folder in _folders() for p in folder.glob("*.yaml")})


def model_path(name: str) -> Path:
    """The file of bundled model ``name`` (``"tilt_mechanism_paper"``)."""
    for folder in _folders():
        candidate = folder / f"{name}.yaml"
        if candidate.is_file():
            return candidate
    raise ModelFileError(
        f"no bundled model {name!r}; expected one of {', '.join(model_names()) or '(none found)'}"
    )


def load_model(name: str) -> BondGraph:
    """Load bundled model ``name``.

    Examples
    --------
    >>> load_model("rlc_series")
    BondGraph('rlc_series', 5 elements, 4 bonds)
    """
    return load(model_path(name))
