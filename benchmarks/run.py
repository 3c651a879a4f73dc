"""Every performance target in one table: the command to run before a change lands.

Each measurement runs in a fresh Python process (a worker) that first runs a
tiny model of the same kind through the same calls, untimed, and is stopped
after ``--timeout`` seconds. The report gives the machine, the package
versions, the load average at the start and at the end, and one table:
target | limit | measured | verdict. Verdicts use CPU time
(``time.process_time``) unless ``--clock wall``; the other clock is shown in
parentheses.

Usage (from the repository root)::

    python benchmarks/run.py --quick            # every target but 2 and 14, each size once
    python benchmarks/run.py --full             # everything, best of 3 below 10 s
    python benchmarks/run.py --full --peers-json peers.json
    python benchmarks/run.py --quick --strict   # exit 1 when a target is missed
    python benchmarks/run.py --quick --only 5,7 --json results.json
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import re
import sys
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks import bench_scaling
from benchmarks.common import (
    BENCHMARK_PACKAGES,
    Clock,
    RunResult,
    cpu_model,
    emit,
    format_seconds,
    load_average,
    load_text,
    memory_gb,
    package_versions,
    peak_memory_bytes,
    spawn_worker,
    table,
    timed,
)

HERE = Path(__file__).resolve()
QUICK_NUMERIC = (30_000, 100_000)
FULL_NUMERIC = (10_000, 30_000, 100_000, 1_000_000)
TARGET_N = 100_000
"""The numeric chain size of target 1."""
LARGE_N = 1_000_000
"""The numeric chain size of target 2 (full mode only)."""
MESH_SIDES = (10, 20)
SYMBOLIC_N = 1000
PEERS_N = 200
REPEAT_BELOW = 10.0
"""Seconds: in full mode a measurement that took less is repeated (best of 3)."""
KB = 1024
RHS_CALLS, RHS_REPEATS = 5000, 5
"""Target 12's right-hand side timing: the best of 5 loops of 5000 calls (each clock)."""
NUMERIC_PHASES = ("build", "causality", "linearize")
PHASE_LABELS = {"build": "build", "causality": "causality", "linearize": "A, B"}
PEERS_COMMAND = "python benchmarks/compare_peers.py --sizes 10,20,50,100,200 --timeout 900 --json peers.json"


# == inside a worker =========================================================================
def chain_builder() -> tuple[Callable[[int], Any], str]:
    """``benchmarks.models.chain_arrays`` (the bulk builder) if it exists, else ``chain``."""
    from benchmarks import models

    bulk = getattr(models, "chain_arrays", None)
    if bulk is not None:
        return bulk, "chain_arrays"
    return models.chain, "chain"


def phase_with_memory(phase: str, action: Callable[[], Any]) -> Any:
    """Like :func:`timed`, and also reports how much the peak resident memory grew during the phase."""
    before = peak_memory_bytes()
    clock = Clock()
    value = action()
    wall, cpu = clock.read()
    emit(phase, wall, cpu, peak_growth_bytes=peak_memory_bytes() - before)
    return value


def worker_numeric(n: int) -> None:
    """Targets 1-4: build, causality and the sparse A, B of a chain of ``n`` storages, no sympy asked for."""
    import bondgraph

    build, name = chain_builder()
    warm = build(2)
    bondgraph.sparse_linearize(warm, causality=bondgraph.assign_causality(warm))
    bg = phase_with_memory("build", lambda: build(n))
    causality = phase_with_memory("causality", lambda: bondgraph.assign_causality(bg))
    system = phase_with_memory("linearize", lambda: bondgraph.sparse_linearize(bg, causality=causality))
    emit("facts", None, builder=name, shape=list(system.A.shape), sympy_loaded="sympy" in sys.modules)


def worker_latex(n: int) -> None:
    """Target 5: ``eqs.latex()`` of the symbolic chain (the equations derived beforehand, untimed)."""
    import bondgraph
    from benchmarks.models import chain

    bondgraph.derive_equations(chain(2)).latex()
    eqs = bondgraph.derive_equations(chain(n))
    text = timed("latex", eqs.latex)
    emit("facts", None, chars=len(text))


def worker_mesh(rows: int, cols: int) -> None:
    """Target 6: ``derive_equations`` of the mesh, its causality assigned beforehand."""
    import bondgraph
    from benchmarks.models import mesh

    warm = mesh(2, 2)
    bondgraph.derive_equations(warm, causality=bondgraph.assign_causality(warm))
    bg = mesh(rows, cols)
    causality = bondgraph.assign_causality(bg)
    eqs = timed("equations", lambda: bondgraph.derive_equations(bg, causality=causality))
    emit("facts", None, states=eqs.order)


def worker_loops(loops: int) -> None:
    """Target 7: ``derive_equations(coupled_loops(loops))`` (the build is timed apart)."""
    import bondgraph
    from benchmarks.models import coupled_loops

    bondgraph.derive_equations(coupled_loops(1))
    bg = timed("build", lambda: coupled_loops(loops))
    eqs = timed("equations", lambda: bondgraph.derive_equations(bg))
    emit("facts", None, states=eqs.order)


def unit_step(eqs: Any) -> dict[str, float]:
    """A unit step on every input of ``eqs``."""
    return {name: 1.0 for name in eqs.inputs}


def worker_cubic(n: int) -> None:
    """Target 10: derive the cubic chain and simulate 1 s of a unit step with the defaults."""
    import bondgraph
    from benchmarks.models import cubic_chain

    warm = bondgraph.derive_equations(cubic_chain(2))
    bondgraph.simulate(warm, 1.0, u=unit_step(warm))
    bg = cubic_chain(n)
    eqs = timed("equations", lambda: bondgraph.derive_equations(bg))
    result = timed("simulate", lambda: bondgraph.simulate(eqs, 1.0, u=unit_step(eqs)))
    emit("facts", None, method=str(result.method), points=len(result.t))


def exact_response(system: Any, times: Any) -> Any:
    """``control.forced_response`` of the matrices of ``system`` to a unit step on every input."""
    import control
    import numpy as np

    plant = control.ss(system.A, system.B, system.C, system.D)
    return control.forced_response(plant, times, np.ones((len(system.inputs), len(times))))


def worker_linear_simulation(n: int) -> None:
    """Target 11: ``simulate`` of the linear chain against the exact response from given matrices.

    Two separate derivations: one gives the matrices (computed before any
    timing), the other is what ``simulate`` gets, so nothing it would compute
    itself (its own linearization included) is cached for it.
    """
    import bondgraph
    from benchmarks.models import chain

    warm = bondgraph.derive_equations(chain(2))
    exact_response(bondgraph.derive_equations(chain(2)).linearize(),
                   bondgraph.simulate(warm, 1.0, u=unit_step(warm)).t)
    system = bondgraph.derive_equations(chain(n)).linearize()
    eqs = bondgraph.derive_equations(chain(n))
    result = timed("simulate", lambda: bondgraph.simulate(eqs, 1.0, u=unit_step(eqs)))
    timed("exact", lambda: exact_response(system, result.t))
    emit("facts", None, method=str(result.method), points=len(result.t))


def worker_tilt(calls: int) -> None:
    """Target 12: the tilt mechanism's 2 s step with ``simulate`` defaults, and one rhs call against numpy.

    The warm-up is a 3-storage chain in co-energy states (not the tilt model
    itself, so nothing compiled for it can be reused); the timed simulation
    gets freshly derived equations.
    """
    import bondgraph
    from benchmarks import bench_tilt
    from benchmarks.models import chain

    warm = bondgraph.derive_equations(chain(3), coordinates="coenergy")
    bondgraph.simulate(warm, bench_tilt.END, u=unit_step(warm))
    eqs = bondgraph.derive_equations(bondgraph.load(bench_tilt.MODEL), coordinates="coenergy")
    result = timed("simulate", lambda: bondgraph.simulate(eqs, bench_tilt.END, u={"E": bench_tilt.STEP}))
    emit("facts", None, method=str(result.method), points=len(result.t))
    per = bench_tilt.rhs_call_times(eqs.numeric().rhs, calls, RHS_REPEATS)
    emit("rhs_lambdified", per["wall"][0], per["cpu"][0])
    emit("rhs_hand", per["wall"][1], per["cpu"][1])


def worker_stiffness(repeats: int) -> None:
    """Target 15: each nonlinear model's default simulation against the fastest scipy method at its accuracy."""
    from benchmarks import bench_stiffness

    bench_stiffness.worker(repeats)


HEAVY_MODULES = ("sympy", "numpy", "scipy", "networkx", "control", "matplotlib")


def worker_import(_: int) -> None:
    """Target 13: ``import bondgraph``; then, apart, the first use of ``bondgraph.derive_equations``.

    A package that defers its imports to the first attribute access meets the
    import target while the user still waits on first use, so that is timed too.
    """
    clock = Clock()
    import bondgraph

    emit("import", *clock.read())
    loaded = [name for name in HEAVY_MODULES if name in sys.modules]
    clock = Clock()
    bondgraph.derive_equations  # noqa: B018 (an attribute access that may import the engine)
    emit("first_use", *clock.read())
    emit("facts", None, loaded_by_import=",".join(loaded) or "none",
         loaded_by_first_use=",".join(n for n in HEAVY_MODULES if n in sys.modules and n not in loaded) or "none")


WORKERS: dict[str, Callable[[int], None]] = {
    "import": worker_import,
    "numeric": worker_numeric,
    "latex": worker_latex,
    "loops": worker_loops,
    "cubic": worker_cubic,
    "linear_simulation": worker_linear_simulation,
    "tilt": worker_tilt,
    "stiffness": worker_stiffness,
}


# == the plan: which workers run ===============================================================
@dataclass(frozen=True)
class Job:
    """One measurement: a worker of ``script`` of the given ``kind``, with its options."""

    key: str
    label: str
    targets: tuple[int, ...]
    script: Path
    kind: str
    options: Mapping[str, object] = field(default_factory=dict)


def numeric_sizes(full: bool) -> tuple[int, ...]:
    """The numeric chain sizes run: target 3's exponent is over the two largest."""
    return FULL_NUMERIC if full else QUICK_NUMERIC


def plan(full: bool) -> list[Job]:
    """Every job of a quick or a full run, in the order they run."""
    scaling = Path(bench_scaling.__file__).resolve()
    jobs = [Job(f"numeric-{n}", f"numeric chain N={n}", (1, 2, 3, 4), HERE, "numeric", {"n": n})
            for n in numeric_sizes(full)]
    jobs += [
        Job("latex", f"LaTeX of the symbolic chain N={SYMBOLIC_N}", (5,), HERE, "latex", {"n": SYMBOLIC_N}),
        *(Job(f"mesh-{r}", f"mesh {r}x{r}: derive_equations", (6,), HERE, "mesh", {"n": r, "cols": r})
          for r in MESH_SIDES),
        Job("loops", "derive_equations(coupled_loops(4))", (7,), HERE, "loops", {"n": 4}),
        Job("symbolic", f"symbolic chain N={SYMBOLIC_N}", (8,), scaling, "symbolic",
            {"n": SYMBOLIC_N, "skip": "simulate,latex"}),
        Job("target200", "chain N=200 from model-file text", (9,), scaling, "target200", {"n": 200}),
        Job("cubic", f"cubic chain N={SYMBOLIC_N}: derive + simulate", (10,), HERE, "cubic", {"n": SYMBOLIC_N}),
        Job("linear_simulation", f"linear chain N={SYMBOLIC_N}: simulate / exact", (11,), HERE,
            "linear_simulation", {"n": SYMBOLIC_N}),
        Job("tilt", "tilt mechanism", (12,), HERE, "tilt", {"n": RHS_CALLS}),
        Job("import", "import bondgraph", (13,), HERE, "import"),
        Job("stiffness", "nonlinear models: default method / fastest scipy method", (15,), HERE, "stiffness",
            {"n": 3 if full else 1}),
    ]
    return jobs


# == measurements in the parent ================================================================
@dataclass
class Measurement:
    """Every run of one job (one, or three in full mode) and the timeout each had."""

    runs: list[RunResult]
    timeout: float

    def complete(self, phases: Sequence[str]) -> list[RunResult]:
        """The runs that reported every one of ``phases``."""
        return [run for run in self.runs if all(p in run.seconds for p in phases)]

    def failure(self, phases: Sequence[str]) -> str | None:
        """Why no run reported all of ``phases`` ("timed out after S s", an error), or None."""
        if self.complete(phases):
            return None
        for run in self.runs:
            if run.status == "timeout":
                return f"timed out after {self.timeout:g} s"
            if run.status != "ok":
                return run.status
        return "not measured (the worker did not report " + ", ".join(phases) + ")"

    def best(self, phases: Sequence[str], clock: str) -> RunResult | None:
        """The complete run with the least total of ``phases`` on ``clock``."""
        runs = self.complete(phases)
        return min(runs, key=lambda run: total(run, phases, clock)) if runs else None

    def fastest(self, phase: str, clock: str) -> float | None:
        """The least time of ``phase`` on ``clock`` over the runs."""
        values = [run.clock(clock)[phase] for run in self.runs if phase in run.clock(clock)]
        return min(values) if values else None

    def facts(self) -> Mapping[str, Any]:
        """What the worker reported besides times (the ``facts`` record of its first run that has one)."""
        return next((run.extra["facts"] for run in self.runs if "facts" in run.extra), {})


def total(run: RunResult, phases: Sequence[str], clock: str) -> float:
    """The sum of ``phases`` of ``run`` on ``clock``."""
    return sum(run.clock(clock)[p] for p in phases)


def longest_phase(run: RunResult) -> float:
    """The longest wall-clock phase of a run (0 if it reported none)."""
    return max(run.seconds.values(), default=0.0)


def measure(job: Job, timeout: float, repeat: bool) -> Measurement:
    """Run ``job`` once, and twice more when ``repeat`` and its longest phase took under 10 s."""
    runs = [spawn_worker(job.script, job.kind, timeout, **job.options)]
    if repeat and runs[0].status == "ok" and longest_phase(runs[0]) < REPEAT_BELOW:
        runs += [spawn_worker(job.script, job.kind, timeout, **job.options) for _ in range(2)]
    return Measurement(runs, timeout)


def progress(started: float, job: Job, measurement: Measurement) -> None:
    """One line on stderr: the job, what its best run reported, and the time so far."""
    times: dict[str, float] = {}
    for run in measurement.runs:
        for phase, seconds in run.cpu.items():
            times[phase] = min(seconds, times.get(phase, math.inf))
    shown = ", ".join(f"{p} {format_seconds(t)}" for p, t in times.items()) or "nothing reported"
    statuses = sorted({run.status for run in measurement.runs} - {"ok"})
    note = f" [{'; '.join(statuses)}]" if statuses else ""
    print(f"[{time.perf_counter() - started:6.1f} s] {job.label} (cpu s, best of {len(measurement.runs)}): "
          f"{shown}{note}", file=sys.stderr, flush=True)


def run_jobs(jobs: Sequence[Job], timeout: float, repeat: bool) -> dict[str, Measurement]:
    """Every job, one after the other (the machine is shared: no two at once)."""
    started = time.perf_counter()
    results = {}
    for job in jobs:
        results[job.key] = measure(job, timeout, repeat)
        progress(started, job, results[job.key])
    return results


# == rows and verdicts (pure) ====================================================================
@dataclass(frozen=True)
class Row:
    """One row of the report. ``limit`` None: a row that only informs (a phase of a target above it)."""

    number: int
    target: str
    limit: float | None = None
    unit: str = "s"
    value: float | None = None
    other: float | None = None
    clocked: bool = True
    failure: str | None = None
    text: str | None = None


def verdict(row: Row) -> str:
    """``met``, ``MISSED by Nx``, ``MISSED (timed out)``, ``not run``, or nothing for an information row.

    Examples
    --------
    >>> verdict(Row(1, "t", limit=5.0, value=4.0))
    'met'
    >>> verdict(Row(1, "t", limit=5.0, value=12.5))
    'MISSED by 2.5x'
    >>> verdict(Row(1, "t", limit=5.0, failure="timed out after 600 s"))
    'MISSED (timed out)'
    """
    if row.limit is None:
        return ""
    if row.failure is not None and row.failure.startswith("not run"):
        return "not run"
    if row.failure is not None and row.failure.startswith("timed out"):
        return "MISSED (timed out)"
    if row.failure is not None:
        return "MISSED (failed)"
    if row.value is None:
        return "not measured"
    if row.value <= row.limit:
        return "met"
    return f"MISSED by {row.value / row.limit:.3g}x"


def missed(row: Row) -> bool:
    """Whether ``row`` is a target that was not met (missed, timed out, failed or not measured)."""
    return verdict(row) not in ("", "met", "not run")


def other_clock(clock: str) -> str:
    return "wall" if clock == "cpu" else "cpu"


def measured_text(row: Row, clock: str) -> str:
    """The measured cell: the value on the judging clock, the other clock in parentheses.

    Examples
    --------
    >>> measured_text(Row(1, "t", limit=5.0, value=4.0, other=4.5), "cpu")
    '4 s cpu (4.5 s wall)'
    >>> measured_text(Row(4, "m", limit=1.0, unit="KB", value=0.25, clocked=False), "cpu")
    '0.25 KB'
    """
    if row.failure is not None:
        return row.failure
    if row.text is not None:
        return row.text
    if row.value is None:
        return "-"
    unit = f" {row.unit}" if row.unit else ""
    if not row.clocked:
        return f"{format_seconds(row.value)}{unit}"
    shown = f"{format_seconds(row.value)}{unit} {clock}"
    if row.other is not None:
        shown += f" ({format_seconds(row.other)}{unit} {other_clock(clock)})"
    return shown


def limit_text(row: Row) -> str:
    if row.limit is None:
        return ""
    return f"<= {row.limit:g} {row.unit}".strip()


def report_table(rows: Sequence[Row], clock: str) -> str:
    """The one table of the report: target | limit | measured | verdict."""
    return table(["target", "limit", "measured", "verdict"],
                 [[row.target, limit_text(row), measured_text(row, clock), verdict(row)] for row in rows])


def growth(t1: float, t2: float, n1: float, n2: float) -> float:
    """The growth exponent ``log(t2/t1) / log(n2/n1)``.

    Examples
    --------
    >>> round(growth(1.0, 10.0, 100, 1000), 6)
    1.0
    """
    return math.log(t2 / t1) / math.log(n2 / n1)


# -- building the rows from measurements ----------------------------------------------------
class Rows:
    """Turns the measurements into rows, judging by ``clock``; a missing measurement is "not run"."""

    def __init__(self, results: Mapping[str, Measurement], clock: str) -> None:
        self.results = results
        self.clock = clock

    def both(self, measurement: Measurement, phases: Sequence[str]) -> tuple[float, float] | None:
        """The total of ``phases`` of the best run on the judging clock, and the same run's other clock."""
        run = measurement.best(phases, self.clock)
        if run is None:
            return None
        return total(run, phases, self.clock), total(run, phases, other_clock(self.clock))

    def time_row(self, number: int, target: str, limit: float | None, key: str, phases: Sequence[str],
              scale: float = 1.0, unit: str = "s") -> Row:
        """A row for the total time of ``phases`` of measurement ``key`` (times ``scale``, e.g. 1000 for ms)."""
        measurement = self.results.get(key)
        if measurement is None:
            return Row(number, target, limit, unit, failure="not run")
        found = self.both(measurement, phases)
        if found is None:
            return Row(number, target, limit, unit, failure=measurement.failure(phases))
        return Row(number, target, limit, unit, found[0] * scale, found[1] * scale)

    def ratio(self, number: int, target: str, limit: float, key: str, top: str, bottom: str) -> Row:
        """A row for the ratio of the fastest ``top`` to the fastest ``bottom`` of measurement ``key``."""
        measurement = self.results.get(key)
        if measurement is None:
            return Row(number, target, limit, "", failure="not run")
        failure = measurement.failure((top, bottom))
        if failure is not None:
            return Row(number, target, limit, "", failure=failure)
        values = []
        for clock in (self.clock, other_clock(self.clock)):
            numerator, denominator = measurement.fastest(top, clock), measurement.fastest(bottom, clock)
            values.append(None if not numerator or not denominator else numerator / denominator)
        return Row(number, target, limit, "", values[0], values[1])

    def exponent(self, number: int, target: str, limit: float, first: Row, second: Row, n1: float,
                 n2: float) -> Row:
        """A growth-exponent row from two timed rows at sizes ``n1 < n2``."""
        for row in (first, second):
            if row.failure is not None:
                return Row(number, target, limit, "", failure=row.failure)
        if not first.value or not second.value:
            return Row(number, target, limit, "", failure="not measured")
        other = None
        if first.other and second.other:
            other = growth(first.other, second.other, n1, n2)
        return Row(number, target, limit, "", growth(first.value, second.value, n1, n2), other)


def numeric_rows(rows: Rows, full: bool) -> list[Row]:
    """Targets 1-4: the numeric chain, its phases, its growth and its memory per storage."""
    sizes = numeric_sizes(full)
    totals = {n: rows.time_row(3, f"   numeric chain N={n}: build + causality + A, B", None, f"numeric-{n}",
                               NUMERIC_PHASES) for n in sizes}
    out = [replace(totals[TARGET_N], number=1, target=f"1. {totals[TARGET_N].target.strip()}", limit=5.0),
           *numeric_phase_rows(rows, TARGET_N, 1)]
    if full:
        out += [replace(totals[LARGE_N], number=2, target=f"2. {totals[LARGE_N].target.strip()}", limit=60.0),
                *numeric_phase_rows(rows, LARGE_N, 2), peak_row(rows, LARGE_N)]
    n1, n2 = sizes[-2:]
    out.append(rows.exponent(3, f"3. growth exponent of the numeric path, N={n1} -> {n2}", 1.1,
                             totals[n1], totals[n2], n1, n2))
    out += [totals[n] for n in sizes if n not in (TARGET_N, LARGE_N)]
    return out + memory_rows(rows, sizes[-1])


def numeric_phase_rows(rows: Rows, n: int, number: int) -> list[Row]:
    """Information rows under target 1 (and 2): each phase on its own."""
    return [rows.time_row(number, f"   {PHASE_LABELS[phase]}", None, f"numeric-{n}", (phase,))
            for phase in NUMERIC_PHASES]


def peak_row(rows: Rows, n: int) -> Row:
    """Target 2's memory: the peak resident memory of the worker at N = 1 000 000, in GB."""
    target, measurement = f"2. numeric chain N={n}: peak memory", rows.results.get(f"numeric-{n}")
    if measurement is None:
        return Row(2, target, 8.0, "GB", clocked=False, failure="not run")
    failure = measurement.failure(NUMERIC_PHASES)
    if failure is not None:
        return Row(2, target, 8.0, "GB", clocked=False, failure=failure)
    return Row(2, target, 8.0, "GB", max(run.peak_mb for run in measurement.runs) / 1024, clocked=False)


def memory_rows(rows: Rows, n: int) -> list[Row]:
    """Target 4: the growth of the peak resident memory during each phase, per storage, in KB."""
    measurement = rows.results.get(f"numeric-{n}")
    out = []
    for phase in NUMERIC_PHASES:
        target = f"4. peak memory growth per storage, {PHASE_LABELS[phase]}, N={n}"
        if measurement is None:
            out.append(Row(4, target, 1.0, "KB", clocked=False, failure="not run"))
            continue
        growths = [run.extra[phase]["peak_growth_bytes"] for run in measurement.runs
                   if "peak_growth_bytes" in run.extra.get(phase, {})]
        if not growths:
            out.append(Row(4, target, 1.0, "KB", clocked=False, failure=measurement.failure((phase,))))
            continue
        out.append(Row(4, target, 1.0, "KB", max(growths) / KB / n, clocked=False))
    return out


def symbolic_rows(rows: Rows) -> list[Row]:
    """Targets 5-9: LaTeX, the mesh's growth, the coupled loops, the symbolic chain, N=200 from text."""
    from benchmarks.models import mesh_counts

    small, large = (mesh_counts(r, r)["states"] for r in MESH_SIDES)
    mesh_small = rows.time_row(6, f"   mesh {MESH_SIDES[0]}x{MESH_SIDES[0]} ({small} states): derive_equations",
                            None, f"mesh-{MESH_SIDES[0]}", ("equations",))
    mesh_large = rows.time_row(6, f"   mesh {MESH_SIDES[1]}x{MESH_SIDES[1]} ({large} states): derive_equations",
                            None, f"mesh-{MESH_SIDES[1]}", ("equations",))
    pipeline = ("build", "causality", "equations", "linearize")
    return [
        rows.time_row(5, f"5. LaTeX of the symbolic chain N={SYMBOLIC_N} (eqs.latex())", 3.0, "latex", ("latex",)),
        rows.exponent(6, f"6. growth exponent of derive_equations(mesh), {small} -> {large} states", 1.3,
                      mesh_small, mesh_large, small, large),
        mesh_small,
        mesh_large,
        rows.time_row(7, "7. derive_equations(coupled_loops(4))", 1.0, "loops", ("equations",)),
        rows.time_row(8, f"8. symbolic chain N={SYMBOLIC_N}: build + causality + equations + linearize", 10.0,
                   "symbolic", pipeline),
        rows.time_row(9, "9. chain N=200: loads(dump) + causality + equations + linearize", 1.0, "target200",
                   ("total",)),
    ]


def simulation_rows(rows: Rows) -> list[Row]:
    """Targets 10-12: the cubic chain, simulate against the exact response, the tilt mechanism."""
    return [
        rows.time_row(10, f"10. cubic chain N={SYMBOLIC_N}: derive_equations + simulate 1 s", 3.0, "cubic",
                   ("equations", "simulate")),
        rows.ratio(11, f"11. linear chain N={SYMBOLIC_N}: simulate / exact response from A, B, C, D", 2.0,
                   "linear_simulation", "simulate", "exact"),
        rows.time_row(11, "    simulate(eqs, 1.0, u) (eqs derived beforehand)", None, "linear_simulation",
                   ("simulate",)),
        rows.time_row(11, "    control.forced_response(control.ss(A, B, C, D), result.t, U)", None,
                   "linear_simulation", ("exact",)),
        rows.time_row(12, "12. tilt mechanism: 2 s step with simulate defaults", 50.0, "tilt", ("simulate",),
                   scale=1000.0, unit="ms"),
        rows.ratio(12, "12. tilt mechanism: lambdified rhs / hand-written rhs, per call", 2.0, "tilt",
                   "rhs_lambdified", "rhs_hand"),
        rows.time_row(13, "13. import bondgraph (fresh interpreter)", 1.0, "import", ("import",)),
        rows.time_row(13, "    then the first bondgraph.derive_equations access (lazy imports)", None, "import",
                      ("first_use",)),
    ]


def stiffness_rows(rows: Rows) -> list[Row]:
    """Target 15: on each nonlinear model, the default's time over the fastest scipy method's at its accuracy."""
    from benchmarks.bench_stiffness import CASES, LIMIT

    return [rows.ratio(15, f"15. {case.name}: default / fastest scipy at its error", LIMIT, "stiffness",
                       f"{k}.default", f"{k}.fastest") for k, case in enumerate(CASES, start=1)]


# -- target 14: the peers, read from compare_peers.py's JSON -----------------------------------
CELL = re.compile(r"^\s*([0-9.eE+-]+)\s*\(\s*([0-9.eE+-]+)\s*\)\s*$")
"""A compare_peers.py time cell: ``wall (cpu)``."""


def peer_times(cell: str) -> dict[str, float] | None:
    """``{"wall": w, "cpu": c}`` from a cell ``"w (c)"``, or None for a status such as ``timeout``.

    Examples
    --------
    >>> peer_times("0.0885 (0.0881)")
    {'wall': 0.0885, 'cpu': 0.0881}
    >>> peer_times("timeout") is None
    True
    """
    match = CELL.match(cell)
    return None if match is None else {"wall": float(match.group(1)), "cpu": float(match.group(2))}


def peer_columns(header: Sequence[str]) -> dict[str, int]:
    """Package label -> column index of its time cells (``"<label>: wall s (cpu s)"``)."""
    return {name.split(": wall")[0]: index for index, name in enumerate(header) if ": wall" in name}


def timed_out_at(rows: Sequence[Sequence[str]], column: int) -> str | None:
    """The N (first cell) of the first row whose cell in ``column`` is ``timeout``."""
    return next((row[0] for row in rows if row[column].strip() == "timeout"), None)


def read_peers(path: Path | None) -> Mapping[str, Any] | str | None:
    """compare_peers.py's JSON at ``path`` (None without a path), or why it could not be read."""
    if path is None:
        return None
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError) as error:
        return f"could not read {path}: {error}"
    if not isinstance(data, dict) or "header" not in data or "rows" not in data:
        return f"{path} is not the JSON of compare_peers.py --json (no header and rows)"
    return data


def peer_rows(data: Mapping[str, Any] | str | None, clock: str, timeout: float, n: int = PEERS_N) -> list[Row]:
    """Target 14: each peer's time over this project's at N=``n``, from compare_peers.py's JSON."""
    if data is None:
        return [Row(14, "14. peers: derive equations", failure=f"not run ({PEERS_COMMAND})")]
    if isinstance(data, str):
        return [Row(14, "14. peers: derive equations", text=data)]
    columns = peer_columns(data["header"])
    own_label = "this project"
    row = next((r for r in data["rows"] if str(r[0]) == str(n)), None)
    if row is None or own_label not in columns:
        return [Row(14, "14. peers: derive equations", failure=f"no N={n} row for this project in the JSON")]
    own = peer_times(row[columns[own_label]])
    out = []
    for label, column in columns.items():
        if label == own_label:
            continue
        out.append(Row(14, f"14. {label} / this, derive equations, N={n}",
                       text=peer_ratio_text(row[column], own, clock, timeout,
                                            timed_out_at(data["rows"], column))))
    return out


def peer_ratio_text(cell: str, own: Mapping[str, float] | None, clock: str, timeout: float,
                    timed_out_n: str | None) -> str:
    """The measured cell of a peer: ``ratio (peer s / this s)``, or the timeout and the ratio it implies.

    Examples
    --------
    >>> peer_ratio_text("10 (8)", {"wall": 0.1, "cpu": 0.08}, "cpu", 900, None)
    '100 (8 s / 0.08 s cpu)'
    >>> peer_ratio_text("timeout", {"wall": 0.1, "cpu": 0.09}, "cpu", 900, "200")
    'timed out after 900 s (ratio >= 10000)'
    """
    theirs = peer_times(cell)
    if own is None:
        return f"this project: {cell}"
    if theirs is not None:
        return (f"{format_seconds(theirs[clock] / own[clock])} "
                f"({format_seconds(theirs[clock])} s / {format_seconds(own[clock])} s {clock})")
    if timed_out_n is not None:
        where = "" if cell.strip() == "timeout" else f" at N={timed_out_n}"
        return f"timed out after {timeout:g} s{where} (ratio >= {format_seconds(timeout / own[clock])})"
    return cell


# -- the whole report ---------------------------------------------------------------------------
def all_rows(results: Mapping[str, Measurement], clock: str, full: bool,
             peers: Mapping[str, Any] | str | None, peers_timeout: float) -> list[Row]:
    """Every row of the report, in target order; target 2 only in full mode, 14 in full mode or when given."""
    rows = Rows(results, clock)
    out = numeric_rows(rows, full) + symbolic_rows(rows) + simulation_rows(rows)
    if full or peers is not None:
        out += peer_rows(peers, clock, peers_timeout)
    return out + stiffness_rows(rows)


def machine_facts() -> dict[str, Any]:
    """Date, CPU, cores, RAM, Python and package versions, load average now."""
    return {
        "date": time.strftime("%Y-%m-%d %H:%M:%S %Z"),
        "cpu": cpu_model(),
        "cores": os.cpu_count(),
        "ram_gb": memory_gb(),
        "python": platform.python_version(),
        "executable": sys.executable,
        "packages": package_versions(BENCHMARK_PACKAGES),
        "load_start": list(load_average()),
    }


def header_text(facts: Mapping[str, Any], mode: str, clock: str, timeout: float) -> str:
    """The lines above the table: what ran, where, and how loaded the machine was."""
    ram = f"{facts['ram_gb']:.1f} GB RAM" if facts.get("ram_gb") else "RAM unknown"
    packages = ", ".join(f"{k} {v}" for k, v in facts["packages"].items())
    return "\n".join([
        f"benchmarks/run.py --{mode}: verdicts by {clock} time; timeout {timeout:g} s per measurement",
        f"date: {facts['date']}",
        f"machine: {facts['cpu']}, {facts['cores']} cores, {ram}",
        f"python: {facts['python']} ({facts['executable']})",
        f"packages: {packages}",
        f"at the start: {load_text(facts['load_start'])}",
        f"at the end:   {load_text(facts['load_end'])} ({facts['elapsed_s']:.0f} s wall in all)",
    ])


def notes(results: Mapping[str, Measurement]) -> list[str]:
    """Facts the workers reported that explain the rows (which builder, which solver, ...)."""
    lines = []
    for key, measurement in results.items():
        facts = dict(measurement.facts())
        if facts:
            lines.append(f"- {key}: " + ", ".join(f"{k} {v}" for k, v in facts.items()))
    return lines


def selected(jobs: Iterable[Job], only: set[int] | None) -> list[Job]:
    """The jobs needed by the targets in ``only`` (all when None)."""
    return [job for job in jobs if only is None or set(job.targets) & only]


def parse_only(text: str | None) -> set[int] | None:
    """``"5,7"`` -> ``{5, 7}``; None or empty -> None (every target)."""
    if not text:
        return None
    return {int(part) for part in text.split(",") if part.strip()}


def arguments(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter,
                                     epilog=__doc__.split("\n\n", 2)[2])
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument("--quick", action="store_true", help="every target but 2 and 14, each once (the default)")
    mode.add_argument("--full", action="store_true", help="every target; best of 3 for anything under 10 s")
    parser.add_argument("--clock", choices=("cpu", "wall"), default="cpu", help="the time verdicts use")
    parser.add_argument("--timeout", type=float, default=600.0, help="seconds allowed per measurement")
    parser.add_argument("--strict", action="store_true", help="exit 1 when a target is missed")
    parser.add_argument("--json", type=Path, default=None, help="write the raw results here")
    parser.add_argument("--peers-json", type=Path, default=None,
                        help="the JSON written by compare_peers.py --json (target 14, full mode)")
    parser.add_argument("--peers-timeout", type=float, default=900.0,
                        help="the --timeout that compare_peers.py ran with (for a peer that timed out)")
    parser.add_argument("--only", default=None, help="only these targets, by number: 5,7")
    parser.add_argument("--worker", default=None, help=argparse.SUPPRESS)
    parser.add_argument("--n", type=int, default=0, help=argparse.SUPPRESS)
    parser.add_argument("--cols", type=int, default=None, help=argparse.SUPPRESS)
    return parser.parse_args(argv)


def write_json(path: Path, facts: Mapping[str, Any], results: Mapping[str, Measurement], rows: Sequence[Row],
               clock: str) -> None:
    """The machine, every run of every measurement and every row with its verdict."""
    data = {
        "machine": facts,
        "clock": clock,
        "measurements": {key: {"timeout": m.timeout, "runs": [asdict(run) for run in m.runs]}
                         for key, m in results.items()},
        "rows": [{**asdict(row), "measured": measured_text(row, clock), "verdict": verdict(row)} for row in rows],
    }
    path.write_text(json.dumps(data, indent=1, default=str))


def report(args: argparse.Namespace) -> int:
    """Run the jobs, print the report, write the JSON; the exit status (1 only for a miss under --strict)."""
    started = time.perf_counter()
    facts = machine_facts()
    only = parse_only(args.only)
    results = run_jobs(selected(plan(args.full), only), args.timeout, repeat=args.full)
    peers = read_peers(args.peers_json)
    rows = [row for row in all_rows(results, args.clock, args.full, peers, args.peers_timeout)
            if only is None or row.number in only]
    facts["load_end"] = list(load_average())
    facts["elapsed_s"] = time.perf_counter() - started
    print(header_text(facts, "full" if args.full else "quick", args.clock, args.timeout))
    print()
    print(report_table(rows, args.clock))
    found = notes(results)
    if found:
        print("\n" + "\n".join(found))
    if args.json:
        write_json(args.json, facts, results, rows, args.clock)
    return 1 if args.strict and any(missed(row) for row in rows) else 0


def main(argv: Sequence[str] | None = None) -> int:
    args = arguments(argv)
    if args.worker == "mesh":
        worker_mesh(args.n, args.cols or args.n)
    elif args.worker is not None:
        WORKERS[args.worker](args.n)
    else:
        return report(args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
