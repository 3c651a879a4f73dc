"""Studies of a model over many parameter values: sweeps and Monte Carlo, serial, in processes or on Dask.

- :mod:`~bondgraph.studies.sweeps`: :func:`sweep` (a grid) and :func:`monte_carlo` (drawn parameter sets);
- :mod:`~bondgraph.studies.plan`: the parameter sets and the shared settings, checked before any run;
- :mod:`~bondgraph.studies.runs`: a chunk of runs, compiled once per process;
- :mod:`~bondgraph.studies.executors`: serial, a process pool, an Executor, a Dask Client;
- :mod:`~bondgraph.studies.dataset`: the ``xarray.Dataset`` of the results;
- :mod:`~bondgraph.studies.sensitivities`: :func:`sensitivity` (forward sensitivity equations) and :func:`sobol`;
- :mod:`~bondgraph.studies.fitting`: :func:`fit` (least squares against measured outputs) and
  :func:`read_data` (measurements from a CSV file).

xarray is needed for the results; dask only when a Client or a scheduler
address is given.
"""

from .fitting import FitResult, fit, read_data
from .sensitivities import Sensitivity, SobolIndices, sensitivity, sobol
from .sweeps import monte_carlo, sweep

__all__ = ["monte_carlo", "sweep", "sensitivity", "Sensitivity", "sobol", "SobolIndices", "fit", "FitResult",
           "read_data"]
