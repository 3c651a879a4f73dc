"""Compile state equations with numeric parameter values: :func:`numeric_model`."""

from __future__ import annotations

import functools
from collections.abc import Mapping

from ..derive.equations import StateEquations
from ..derive.located import located
from .core import NumericModel, checked_model, compiled_model
from .parametric import rebound
from .values import parameter_values

__all__ = ["numeric_model"]


@located
def numeric_model(eqs: StateEquations, parameters: Mapping[str, float] | None = None) -> NumericModel:
    """Compile the state equations of ``eqs`` with numeric parameter values.

    Equations of :data:`~bondgraph.numeric.tape.TAPE_STATES` states or more made of sums, products,
    powers and the elementary functions (with ``abs`` and ``sign``), without
    algebraic loops, are compiled on a tape: every distinct subexpression once, evaluated by a few numpy calls
    over all the rows, with a sparse Jacobian carried forward on the same
    tape (:func:`sparse_jacobian_of` gives it; ``jacobian`` gives it dense).
    A model of a thousand storages compiles in a fraction of a second. Other
    equations, and smaller models, are lambdified.

    Nonlinear algebraic loops without a closed form (``eqs.algebraic``) are
    solved by Newton iteration inside every call, started from zero each
    time, so a call never depends on the calls before it; the Jacobian is the
    total one, ``f_x - f_z g_z^{-1} g_x``.

    The model pickles as ``eqs`` and ``parameters``, and is compiled again
    when unpickled (in another process too).
    """
    values = parameter_values(eqs, parameters)
    given = {name: float(v) for name, v in (parameters or {}).items()}  # checked: finite numbers
    return checked_model(
        compiled_model(eqs, values), eqs.model.name,
        origin=(numeric_model, (eqs, given or None)), rebind=functools.partial(rebound, eqs, given or None),
    )
