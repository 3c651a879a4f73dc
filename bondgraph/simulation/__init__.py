"""Time responses of state equations: simulation, step responses and equilibria.

* :mod:`~bondgraph.simulation.signals` turns the inputs a caller gives
  (numbers, formulas of ``t``, functions) into one function of time;
* :mod:`~bondgraph.simulation.solvers` integrates the equations
  (:func:`simulate`, :func:`step_response`): solve_ivp with a method chosen
  by stiffness, or the exact linear response with python-control;
* :mod:`~bondgraph.simulation.result` holds the time series
  (:class:`SimulationResult`);
* :mod:`~bondgraph.simulation.equilibrium` solves ``f(x, u) = 0``
  (:func:`find_equilibrium`).

scipy and python-control are imported only when a simulation runs.
"""

from .equilibrium import find_equilibrium
from .result import SimulationResult
from .solvers import simulate, step_response

__all__ = ["SimulationResult", "find_equilibrium", "simulate", "step_response"]
