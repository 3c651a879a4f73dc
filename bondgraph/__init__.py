"""bondgraph: bond-graph modelling, causality, state equations and analysis.

The pipeline runs one way; every stage returns a new immutable result::

    load(path) / BondGraph(...)      -> BondGraph
    assign_causality(bg)             -> Causality
    derive_equations(bg)             -> StateEquations  (sympy)
        .latex()                     -> str
        .linearize(at)               -> LinearSystem    (numpy A, B, C, D)
        .numeric()                   -> NumericModel    (lambdified f(t, x, u))

then ``simulate``, ``step_metrics``, ``transfer_function``, ``stability``,
``closed_loop`` and the other names of :data:`__all__`. The subpackages
:mod:`bondgraph.io`, :mod:`bondgraph.simulation`, :mod:`bondgraph.analysis`
and :mod:`bondgraph.render` hold the rest of each job. The camera
tilt-mechanism paper is an application of these names, imported on its own:
``from bondgraph.tilt import reproduce``.

Each name is imported from its module the first time it is used, so
``import bondgraph`` stays quick and loads neither scipy, python-control nor
matplotlib.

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

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .analysis import (
        closed_loop,
        comparison_table,
        frequency_response,
        gain,
        gain_for_damping,
        pd,
        pole_zero,
        relative_error,
        stability,
        step_grid,
        step_metrics,
        symbolic_transfer_function,
        transfer_function,
    )
    from .compose import Component, Port
    from .derive import (
        AlgebraicLoop,
        Causality,
        DependentStorage,
        StateEquations,
        assign_causality,
        derive_equations,
        sparse_linearize,
    )
    from .derive.hamiltonian import PortHamiltonian
    from .elements import KINDS, Element
    from .errors import (
        AlgebraicLoopError,
        BondGraphError,
        BudgetError,
        CausalConflictError,
        DomainError,
        ModelError,
        ModelFileError,
        OpenPortWarning,
        ParameterError,
        SingularityWarning,
    )
    from .export import export
    from .expr import parse_expression
    from .io import dump, load, load_model, loads, model_names, model_path
    from .linear import LinearSystem
    from .model import AuxState, Bond, BondGraph
    from .numeric import NumericModel
    from .render import draw
    from .simulation import SimulationResult, find_equilibrium, simulate, step_response
    from .studies import FitResult, Sensitivity, SobolIndices, fit, monte_carlo, sensitivity, sobol, sweep

__version__ = "0.1.0"

#: Each public name and the module it is imported from on first use.
_LAZY: dict[str, str] = {
    "AlgebraicLoop": ".derive",
    "AlgebraicLoopError": ".errors",
    "AuxState": ".model",
    "Bond": ".model",
    "Component": ".compose",
    "Port": ".compose",
    "PortHamiltonian": ".derive.hamiltonian",
    "FitResult": ".studies",
    "Sensitivity": ".studies",
    "SobolIndices": ".studies",
    "fit": ".studies",
    "monte_carlo": ".studies",
    "sensitivity": ".studies",
    "sobol": ".studies",
    "sweep": ".studies",
    "BondGraph": ".model",
    "BondGraphError": ".errors",
    "BudgetError": ".errors",
    "CausalConflictError": ".errors",
    "Causality": ".derive",
    "DependentStorage": ".derive",
    "DomainError": ".errors",
    "Element": ".elements",
    "KINDS": ".elements",
    "LinearSystem": ".linear",
    "ModelError": ".errors",
    "ModelFileError": ".errors",
    "NumericModel": ".numeric",
    "ParameterError": ".errors",
    "SimulationResult": ".simulation",
    "SingularityWarning": ".errors",
    "OpenPortWarning": ".errors",
    "StateEquations": ".derive",
    "assign_causality": ".derive",
    "closed_loop": ".analysis",
    "comparison_table": ".analysis",
    "derive_equations": ".derive",
    "draw": ".render",
    "dump": ".io",
    "export": ".export",
    "find_equilibrium": ".simulation",
    "frequency_response": ".analysis",
    "gain": ".analysis",
    "gain_for_damping": ".analysis",
    "load": ".io",
    "load_model": ".io",
    "loads": ".io",
    "model_names": ".io",
    "model_path": ".io",
    "parse_expression": ".expr",
    "pd": ".analysis",
    "pole_zero": ".analysis",
    "relative_error": ".analysis",
    "simulate": ".simulation",
    "sparse_linearize": ".derive",
    "stability": ".analysis",
    "step_grid": ".analysis",
    "step_metrics": ".analysis",
    "step_response": ".simulation",
    "symbolic_transfer_function": ".analysis",
    "transfer_function": ".analysis",
}

#: The subpackages, imported on first use as attributes (``bondgraph.render.draw``).
_SUBPACKAGES = ("analysis", "checks", "io", "library", "render", "simulation", "studies")

__all__ = [
    "AlgebraicLoop",
    "AlgebraicLoopError",
    "AuxState",
    "Bond",
    "BondGraph",
    "BondGraphError",
    "BudgetError",
    "CausalConflictError",
    "Causality",
    "Component",
    "DependentStorage",
    "DomainError",
    "Element",
    "FitResult",
    "KINDS",
    "LinearSystem",
    "ModelError",
    "ModelFileError",
    "NumericModel",
    "OpenPortWarning",
    "ParameterError",
    "Port",
    "PortHamiltonian",
    "Sensitivity",
    "SimulationResult",
    "SingularityWarning",
    "SobolIndices",
    "StateEquations",
    "assign_causality",
    "closed_loop",
    "comparison_table",
    "derive_equations",
    "draw",
    "dump",
    "export",
    "find_equilibrium",
    "fit",
    "frequency_response",
    "gain",
    "gain_for_damping",
    "load",
    "load_model",
    "loads",
    "model_names",
    "model_path",
    "monte_carlo",
    "parse_expression",
    "pd",
    "pole_zero",
    "relative_error",
    "sensitivity",
    "simulate",
    "sobol",
    "sparse_linearize",
    "stability",
    "step_grid",
    "step_metrics",
    "step_response",
    "sweep",
    "symbolic_transfer_function",
    "transfer_function",
]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name], __name__), name)
    elif name in _SUBPACKAGES:
        value = importlib.import_module(f".{name}", __name__)
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value  # the next look-up finds it without coming here
    return value


def __dir__() -> list[str]:
    return list(__all__)
