"""The model files that ship with bondgraph (RLC circuit, DC motor, quarter car ...), loaded by name.

Where they are is :mod:`bondgraph.io.bundled`.
"""

from __future__ import annotations

from ..model import BondGraph
from .bundled import model_path
from .schema import load

__all__ = ["load_model"]


def load_model(name: str) -> BondGraph:
    """Load bundled model ``name``.

    Examples
    --------
    >>> load_model("rlc_series")
    BondGraph('rlc_series', 5 elements, 4 bonds)
    """
    return load(model_path(name))
