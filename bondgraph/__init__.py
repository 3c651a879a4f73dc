"""bondgraph: bond-graph modelling, causality, state equations and analysis.

The pipeline runs one way; every stage returns a new immutable result::

    load(path) / BondGraph(...)      -> BondGraph
    assign_causality(bg)             -> Causality
    derive_equations(bg)             -> StateEquations  (sympy)
        .latex()                     -> str
        .linearize(at)               -> LinearSystem    (numpy A, B, C, D)
        .numeric()                   -> NumericModel    (lambdified f(t, x, u))

then ``simulate``, ``step_metrics``, ``transfer_function``, ``stability``,
``closed_loop`` and the other names of :data:`__all__`: the model, reading
and writing it, the stages, simulation, the analyses, the studies, the
controllers, and the errors a caller catches. Each name is one concept.
The result types and the rest of each job stay in their modules
(:mod:`bondgraph.errors` holds every error and warning,
:mod:`bondgraph.derive` the causality and equations, :mod:`bondgraph.linear`,
:mod:`bondgraph.io`, :mod:`bondgraph.library`, :mod:`bondgraph.simulation`,
:mod:`bondgraph.analysis`, :mod:`bondgraph.studies`, :mod:`bondgraph.render`,
:mod:`bondgraph.export`), reached as attributes (``bondgraph.errors.BudgetError``).
The camera tilt-mechanism paper is an application of these names, imported
on its own: ``from bondgraph.tilt import reproduce``.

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
        frequency_response,
        gain_controller,
        gain_for_damping,
        pd_controller,
        pole_zero,
        stability,
        step_metrics,
        symbolic_transfer_function,
        transfer_function,
    )
    from .derive import StateEquations, assign_causality, derive_equations, sparse_linearize
    from .errors import BondGraphError, ModelError, ModelFileError, ParameterError
    from .export import export_code
    from .io import dump, dumps, load, loads
    from .library import load_model
    from .model import BondGraph
    from .render import draw
    from .simulation import find_equilibrium, simulate, step_response
    from .studies import fit, monte_carlo, sensitivity, sobol, sweep

__version__ = "0.1.0"

#: Each public name and the module it is imported from on first use.
_LAZY: dict[str, str] = {
    "BondGraph": ".model",
    "BondGraphError": ".errors",
    "ModelError": ".errors",
    "ModelFileError": ".errors",
    "ParameterError": ".errors",
    "StateEquations": ".derive",
    "assign_causality": ".derive",
    "closed_loop": ".analysis",
    "derive_equations": ".derive",
    "draw": ".render",
    "dump": ".io",
    "dumps": ".io",
    "export_code": ".export",
    "find_equilibrium": ".simulation",
    "fit": ".studies",
    "frequency_response": ".analysis",
    "gain_controller": ".analysis",
    "gain_for_damping": ".analysis",
    "load": ".io",
    "load_model": ".library",
    "loads": ".io",
    "monte_carlo": ".studies",
    "pd_controller": ".analysis",
    "pole_zero": ".analysis",
    "sensitivity": ".studies",
    "simulate": ".simulation",
    "sobol": ".studies",
    "sparse_linearize": ".derive",
    "stability": ".analysis",
    "step_metrics": ".analysis",
    "step_response": ".simulation",
    "sweep": ".studies",
    "symbolic_transfer_function": ".analysis",
    "transfer_function": ".analysis",
}

#: The modules, imported on first use as attributes (``bondgraph.errors.BudgetError``).
_SUBPACKAGES = (
    "analysis", "checks", "compose", "derive", "elements", "errors", "export", "expr", "functions", "io",
    "library", "linear", "model", "numeric", "render", "simulation", "studies", "variables",
)

__all__ = [
    "BondGraph",
    "BondGraphError",
    "ModelError",
    "ModelFileError",
    "ParameterError",
    "StateEquations",
    "assign_causality",
    "closed_loop",
    "derive_equations",
    "draw",
    "dump",
    "dumps",
    "export_code",
    "find_equilibrium",
    "fit",
    "frequency_response",
    "gain_controller",
    "gain_for_damping",
    "load",
    "load_model",
    "loads",
    "monte_carlo",
    "pd_controller",
    "pole_zero",
    "sensitivity",
    "simulate",
    "sobol",
    "sparse_linearize",
    "stability",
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
