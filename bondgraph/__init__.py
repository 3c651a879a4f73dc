"""bondgraph: bond-graph modelling, causality, state equations and analysis."""

from .causality import Causality, assign_causality
from .elements import KINDS, Element
from .errors import (
    AlgebraicLoopError,
    BondGraphError,
    CausalConflictError,
    ModelError,
    ModelFileError,
    ParameterError,
)
from .model import AuxState, Bond, BondGraph

__all__ = [
    "BondGraph",
    "Bond",
    "AuxState",
    "Element",
    "KINDS",
    "Causality",
    "assign_causality",
    "BondGraphError",
    "ModelError",
    "ModelFileError",
    "CausalConflictError",
    "AlgebraicLoopError",
    "ParameterError",
]
