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

from .analysis import (
    closed_loop,
    frequency_response,
    gain,
    gain_for_damping,
    pd,
    pole_zero,
    stability,
    step_metrics,
    symbolic_transfer_function,
    transfer_function,
)
from .derive import AlgebraicLoop, DependentStorage, StateEquations, derive_equations
from .derive.causality import Causality, assign_causality
from .derive.sparse import sparse_linearize
from .elements import KINDS, Element
from .errors import (
    AlgebraicLoopError,
    BondGraphError,
    CausalConflictError,
    ModelError,
    ModelFileError,
    ParameterError,
)
from .figures import paper_figures
from .library import load_model, model_names, model_path
from .model import AuxState, Bond, BondGraph
from .modelfile import dump, load, loads
from .numeric import LinearSystem, NumericModel
from .report import Reproduction, Row, reproduce
from .simulate import SimulationResult, find_equilibrium, simulate, step_response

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
    "sparse_linearize",
    "simulate",
    "step_response",
    "SimulationResult",
    "find_equilibrium",
    "transfer_function",
    "symbolic_transfer_function",
    "step_metrics",
    "stability",
    "closed_loop",
    "gain",
    "pd",
    "gain_for_damping",
    "frequency_response",
    "pole_zero",
    "reproduce",
    "Reproduction",
    "Row",
    "paper_figures",
    "load_model",
    "model_names",
    "model_path",
    "BondGraphError",
    "ModelError",
    "ModelFileError",
    "CausalConflictError",
    "AlgebraicLoopError",
    "ParameterError",
]
