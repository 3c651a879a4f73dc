"""Parameter sweeps: runs per second of bondgraph.studies.sweep on each executor.

Two models:

* the tilt mechanism (``load_model("tilt_mechanism")``, linear, 3 states): a
  1 V step over 2 s reported at 201 times, swept over the armature resistance
  R3. Its runs take the exact response (one matrix exponential per run,
  batched); with ``--metrics`` each run also gets its step metrics
  (python-control, one call per run);
* the pendulum (``load_model("pendulum")``, nonlinear, 2 states): released
  from theta = 1 rad, 1 s reported at 21 times, swept over the length l.
  Each run is a DOP853 solve at rtol 1e-10 (the method simulate chooses for
  a model without resistors).

Each is run serially, on a process pool (one worker per core) and on a Dask
LocalCluster (one single-threaded worker process per core), and for
comparison as a loop of independent ``bondgraph.simulate`` calls (which
substitute the parameters and compile again every run). The datasets of
every executor are checked to be identical. Each model is first run once in
this process (its equations compiled), as a second study would find it; the
"cores used" column is the CPU time of this process and its pool workers over
the wall time (on a machine shared with other jobs it shows how much of the
cores the study actually got). Target: the process pool at
least 1.6 times the serial rate for the 1000-run pendulum sweep on 2 cores.

Usage (from the repository root)::

    python benchmarks/bench_studies.py [--runs 1000] [--loop-runs 40] [--no-dask] [--metrics]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path
from typing import Any

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import numpy as np


def _rate(runs: int, seconds: float) -> str:
    return f"{runs / seconds:,.0f}" if runs / seconds >= 100 else f"{runs / seconds:,.1f}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--runs", type=int, default=1000)
    parser.add_argument("--loop-runs", type=int, default=40, help="runs of the simulate() loop, for comparison")
    parser.add_argument("--no-dask", action="store_true")
    parser.add_argument("--metrics", action="store_true", help="also time the tilt sweep with step metrics")
    options = parser.parse_args(argv)

    import xarray as xr

    import bondgraph as bgt
    from bondgraph.studies import sweep

    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
    print(f"{cores} cores; load average {os.getloadavg()[0]:.2f} at the start; {options.runs} runs per sweep")
    client: Any = None
    if not options.no_dask:
        from distributed import Client, LocalCluster

        cluster = LocalCluster(n_workers=cores, threads_per_worker=1, processes=True, dashboard_address=None)
        client = Client(cluster)

    cases: list[tuple[str, Any, dict[str, Any], dict[str, Any]]] = []
    tilt = bgt.derive_equations(bgt.load_model("tilt_mechanism"))
    pendulum = bgt.derive_equations(bgt.load_model("pendulum"))
    cases.append(("tilt step (linear, exact)", tilt, {"R3": np.linspace(10.0, 25.0, options.runs)},
                  {"t": np.linspace(0.0, 2.0, 201), "u": {"E": 1.0}, "eigenvalues": True}))
    if options.metrics:
        cases.append(("tilt step + step metrics", tilt, {"R3": np.linspace(10.0, 25.0, options.runs)},
                      {"t": np.linspace(0.0, 2.0, 201), "u": {"E": 1.0}, "metrics": ["settling_time", "overshoot"]}))
    cases.append(("pendulum (nonlinear, DOP853)", pendulum, {"l": np.linspace(0.5, 2.0, options.runs)},
                  {"t": np.linspace(0.0, 1.0, 21), "x0": {"theta": 1.0}}))

    rows = []
    for title, eqs, grid, settings in cases:
        executors: list[tuple[str, Any]] = [("serial", "serial"), (f"processes ({cores})", "processes")]
        if client is not None:
            executors.append((f"dask LocalCluster ({cores} workers)", client))
        reference = None
        serial_rate = None
        first = {name: values[:1] for name, values in grid.items()}
        sweep(eqs, first, progress=False, executor="serial", **settings)  # compiles the equations in this process
        for label, executor in executors:
            start, before = time.perf_counter(), os.times()
            ds = sweep(eqs, grid, progress=False, executor=executor, **settings)
            seconds, after = time.perf_counter() - start, os.times()
            cpu = sum(getattr(after, f) - getattr(before, f)
                      for f in ("user", "system", "children_user", "children_system"))
            assert ds.attrs["complete"] and ds.attrs["failed"] == 0, ds.attrs
            data = ds.drop_attrs() if hasattr(ds, "drop_attrs") else ds.copy()
            data.attrs = {}
            if reference is None:
                reference, serial_rate = data, options.runs / seconds
                same = "reference"
            else:
                xr.testing.assert_identical(reference, data)
                same = "identical"
            rate = options.runs / seconds
            speedup = "" if serial_rate is None else f"{rate / serial_rate:.2f}"
            used = "-" if executor is client else f"{cpu / seconds:.2f}"
            rows.append((title, label, f"{seconds:.2f}", _rate(options.runs, seconds), speedup, used, same))
            print(" | ".join(rows[-1]), flush=True)
        # the naive loop: simulate() per run, parameters substituted and compiled every time
        name = next(iter(grid))
        values = next(iter(grid.values()))[: options.loop_runs]
        start = time.perf_counter()
        for value in values:
            bgt.simulate(eqs, settings["t"], settings.get("x0"), settings.get("u"), parameters={name: float(value)})
        seconds = time.perf_counter() - start
        rows.append((title, "loop of simulate() calls", f"{seconds:.2f} ({len(values)} runs)",
                     _rate(len(values), seconds), f"{(len(values) / seconds) / serial_rate:.2f}", "-", "-"))
        print(" | ".join(rows[-1]), flush=True)
    if client is not None:
        client.close()
        cluster.close()

    print()
    print("| model | executor | seconds | runs/s | vs serial | cores used (CPU s / wall s) | same dataset |")
    print("|---|---|---|---|---|---|---|")
    for row in rows:
        print("| " + " | ".join(row) + " |")
    pool = [r for r in rows if r[0].startswith("pendulum") and r[1].startswith("processes")]
    if pool:
        ratio = float(pool[0][4])
        print(f"\ntarget: process pool >= 1.6 x serial for the pendulum sweep: {ratio:.2f} "
              f"({'met' if ratio >= 1.6 else 'NOT met'})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
