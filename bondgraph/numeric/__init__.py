"""Numbers out of symbolic state equations: linear systems and compiled models (a tape or lambdify).

One module per job: :mod:`.values` (the parameter values, checked),
:mod:`.compiled` (the one lambdify path), :mod:`.tape` (the tape and its
forward slopes), :mod:`.guards` (a law outside its domain, a singular
point), :mod:`.loops` (the damped Newton of algebraic loops and the table of
its constants), :mod:`.core` (the :class:`NumericModel`), :mod:`.model`
(:func:`numeric_model`), :mod:`.parametric` (models compiled once with
their parameters as arguments), :mod:`.once` (what is compiled once per
equations), :mod:`.linearization` (the linear system at a point) and
:mod:`.exact` (the exact response of a linear system).
"""

from .compiled import checked
from .core import NumericModel, sparse_jacobian_of, unchecked
from .linearization import linearize
from .model import numeric_model
from .parametric import ParametricModel, parametric_model
from .tape import TAPE_STATES, affine_by_tape, tape_linearization
from .values import check_equations, parameter_values

__all__ = [
    "TAPE_STATES",
    "NumericModel",
    "ParametricModel",
    "affine_by_tape",
    "check_equations",
    "checked",
    "linearize",
    "numeric_model",
    "parameter_values",
    "parametric_model",
    "sparse_jacobian_of",
    "tape_linearization",
    "unchecked",
]
