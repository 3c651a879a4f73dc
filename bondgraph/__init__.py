"""bondgraph: bond-graph modelling, causality, state equations and analysis.

The pipeline runs one way; every stage returns a new immutable result::

    load(path) / BondGraph(...)      -> BondGraph
    assign_causality(bg)             -> Causality
    derive_equations(bg)             -> StateEquations  (sympy)
        .latex()                     -> str
        .linearize(at)               -> LinearSystem    (numpy A, B, C, D)
        .numeric()                   -> NumericModel    (lambdified f(t, x, u))

Examples
--------
>>> import bondgraph as bgt
>>> bg = bgt.loads('''
... elements:
...   - {name: V, type: Se, input: u}
...   - {name: J, type: "1"}
...   - {name: R, type: R, value: 2.0}
...   - {name: L, type: I, value: 0.5}
...   - {name: C, type: C, value: 0.1}
... bonds: [[V, J], [J, R], [J, L], [J, C]]
... ''')
>>> eqs = bgt.derive_equations(bg)
>>> eqs.states
('L.p', 'C.q')
>>> eqs.linearize().A.tolist()
[[-4.0, -10.0], [2.0, 0.0]]
"""

from .causality import Causality, assign_causality
from .elements import KINDS, Element
from .equations import AlgebraicLoop, DependentStorage, StateEquations, derive_equations
from .errors import (
    AlgebraicLoopError,
    BondGraphError,
    CausalConflictError,
    ModelError,
    ModelFileError,
    ParameterError,
)
from .model import AuxState, Bond, BondGraph
from .modelfile import dump, load, loads
from .numeric import LinearSystem, NumericModel

__version__ = "0.1.0"

__all__ = [
    "BondGraph",
    "Bond",
    "AuxState",
    "Element",
    "KINDS",
    "load",
    "loads",
    "dump",
    "Causality",
    "assign_causality",
    "StateEquations",
    "DependentStorage",
    "AlgebraicLoop",
    "derive_equations",
    "LinearSystem",
    "NumericModel",
    "BondGraphError",
    "ModelError",
    "ModelFileError",
    "CausalConflictError",
    "AlgebraicLoopError",
    "ParameterError",
]
