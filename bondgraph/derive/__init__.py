"""From a bond graph to its equations: causality, then ordered causal substitution.

``causality``, ``assignment``
    SCAP, in time linear in the number of bonds; :func:`assign_causality`,
    SCAP's assignment as the derivation chooses it (the causality the
    equations use).
``core``
    The substitution, written once over an algebra: every bond variable is
    computed by the element the causality names, with its kind's law from
    the element table, in dependency order; loops and dependent storages are
    solved over their own unknowns only.
``symbolic``, ``equations``
    The sympy algebra, and :func:`derive_equations` with its result
    :class:`StateEquations`.
``sparse``
    The sparse linear-form algebra, and :func:`sparse_linearize` (numeric
    ``A, B, C, D`` of large linear models).

This package imports the model, the element table and sympy; never the
numeric, simulation, analysis or rendering packages (except lazily, for the
result types it returns).
"""

from .assignment import assign_causality, causality_or_reason
from .causality import Causality, Choice
from .core import AlgebraicLoop, DependentStorage
from .equations import Jacobians, StateEquations, derive_equations
from .sparse import sparse_linearize

__all__ = [
    "AlgebraicLoop",
    "Causality",
    "Choice",
    "DependentStorage",
    "Jacobians",
    "StateEquations",
    "assign_causality",
    "causality_or_reason",
    "derive_equations",
    "sparse_linearize",
]
