"""The results of a study as an ``xarray.Dataset``: one variable per recorded quantity, runs along named dims.

- each output (or state) asked for: dims ``(*run dims, "time")``;
- ``final_state``: ``(*run dims, "state")``; ``eigenvalues``: ``(*run dims, "mode")`` (complex);
- each step metric: ``(*run dims, "output")``;
- ``error``: ``(*run dims)``, the message of a failed run ("" for a run that succeeded).

The run dims are the swept parameters of a full grid, or ``"run"`` (zipped
grids, Monte Carlo), with the parameter values as coordinates along it.
Attributes: the model's name, the values of the parameters not swept, the
bondgraph version, whether every run ran (``complete``), whether the study was
stopped by an interrupt (``interrupted``: Ctrl-C), how many failed.
"""

from __future__ import annotations

import sys
from collections.abc import Mapping
from typing import Any

import numpy as np

from .executors import Outcome
from .plan import Plan, Task

__all__ = ["to_dataset"]


def _version() -> str:
    package = sys.modules.get("bondgraph")
    return str(getattr(package, "__version__", "unknown"))


def to_dataset(task: Task, plan: Plan, outcome: Outcome, kind: str, extra: Mapping[str, Any] | None = None) -> Any:
    """The dataset of one study."""
    import xarray as xr

    dims, shape = plan.dims, plan.shape
    times = np.asarray(task.times, dtype=float)
    variables: dict[str, Any] = {}
    for j, name in enumerate(task.outputs):
        variables[name] = ((*dims, "time"), outcome.outputs[:, j, :].reshape(*shape, times.size))
    if task.final_state:
        variables["final_state"] = ((*dims, "state"), outcome.final.reshape(*shape, len(task.eqs.states)))
    if task.eigenvalues:
        variables["eigenvalues"] = ((*dims, "mode"), outcome.eigenvalues.reshape(*shape, len(task.eqs.states)))
    for k, metric in enumerate(task.metrics):
        variables[metric] = ((*dims, "output"), outcome.metrics[:, :, k].reshape(*shape, len(task.outputs)))
    variables["error"] = (dims, np.array(outcome.errors, dtype=str).reshape(shape))
    coords: dict[str, Any] = {name: value for name, value in plan.coords.items()}
    coords["time"] = ("time", times)
    if task.final_state:
        coords["state"] = ("state", list(task.eqs.states))
    if task.eigenvalues:
        coords["mode"] = ("mode", np.arange(len(task.eqs.states)))
    if task.metrics:
        coords["output"] = ("output", list(task.outputs))
    failed = int(sum(1 for e, ran in zip(outcome.errors, outcome.ran) if ran and e))
    attrs: dict[str, Any] = {
        "study": kind,
        "model": task.eqs.model.name,
        "swept_parameters": list(task.swept),
        "fixed_parameters": dict(task.fixed),
        "inputs": repr(task.u),
        "bondgraph_version": _version(),
        "runs": int(outcome.ran.size),
        "runs_done": int(outcome.ran.sum()),
        "failed": failed,
        "complete": bool(outcome.complete and outcome.ran.all()),
        "interrupted": bool(outcome.interrupted),
        "executor": outcome.executor,
        "method": task.method or ("exact (matrix exponential)" if task.exact else "chosen per run as simulate does"),
        **dict(extra or {}),
    }
    return xr.Dataset(variables, coords=coords, attrs=attrs)
