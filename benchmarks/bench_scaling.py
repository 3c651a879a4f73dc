"""How each stage of the pipeline scales with the size of the model.

Runs the ladder ``chain(N)`` of :mod:`benchmarks.models` through every stage,
each size in its own process, and prints a phase x size table, the growth
exponent of each phase between the two largest sizes measured, and the
performance targets with their verdicts.

Paths measured:

* symbolic, N = 10 ... 1000: build, assign_causality, derive_equations,
  linearize (numeric A, B), simulate 1 s of a unit step, LaTeX;
* N = 200 from model-file text: loads + assign_causality + derive_equations +
  linearize, the everyday "load and get A, B" path;
* numeric, N = 10 ... 100 000: build, assign_causality, and the numeric A, B
  (``bondgraph.sparse_linearize`` when it exists, else
  derive_equations + linearize through sympy); a size whose predicted time
  exceeds the budget is skipped with a note;
* the mesh of :func:`benchmarks.models.mesh` at a few sizes;
* ``import bondgraph`` in a fresh interpreter.

Usage (from the repository root)::

    python benchmarks/bench_scaling.py            # everything (about 10-20 min)
    python benchmarks/bench_scaling.py --quick    # small sizes only (about 1 min)
    python benchmarks/bench_scaling.py --max-n 300
    python benchmarks/bench_scaling.py --profile latex --n 300   # cProfile of one phase
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks.common import (
    ROOT,
    Clock,
    RunResult,
    Target,
    best_of,
    emit,
    format_seconds,
    growth_exponent,
    machine_report,
    predict,
    run_worker,
    spawn_worker,
    table,
    targets_table,
    timed,
)

SYMBOLIC_SIZES = (10, 30, 100, 300, 1000)
NUMERIC_SIZES = (10, 100, 1000, 3000, 10_000, 30_000, 100_000)
MESH_SIZES = ((3, 3), (5, 5), (10, 10), (20, 20))
QUICK_SYMBOLIC = (10, 30, 100)
QUICK_NUMERIC = (10, 100, 1000, 10_000)
QUICK_MESH = ((3, 3), (5, 5))
SYMBOLIC_PHASES = ("build", "causality", "equations", "linearize", "simulate", "latex")
NUMERIC_PHASES = ("build", "causality", "linearize")
MESH_PHASES = ("build", "causality", "equations", "linearize", "sparse")
NUMERIC_BUDGET = 60.0
"""Seconds: a numeric-path size whose A, B is predicted to take longer is skipped."""


# -- the phases, run inside a worker process -------------------------------------------
def simulate_step(eqs: Any, end: float) -> Any:
    """Simulate a unit step on every input for ``end`` seconds.

    Uses ``bondgraph.simulate`` when the package has it, else
    :func:`scipy.integrate.solve_ivp` on the lambdified right-hand side.
    """
    import numpy as np

    import bondgraph

    function = getattr(bondgraph, "simulate", None)
    if function is not None and not callable(function):  # the module, not the function
        function = getattr(function, "simulate", None)
    if function is None:
        try:
            from bondgraph.simulation import simulate as function
        except ImportError:
            function = None
    if function is not None:
        return function(eqs, end, u={name: 1.0 for name in eqs.inputs})
    from scipy.integrate import solve_ivp

    model = eqs.numeric()
    ones = np.ones(len(model.inputs))
    return solve_ivp(lambda t, x: model.rhs(t, x, ones), (0.0, end), np.zeros(len(model.states)))


def numeric_linearize(bg: Any, causality: Any) -> tuple[Any, str]:
    """The numeric A, B of ``bg``: the sparse path if the package has one, else through sympy."""
    import bondgraph
    import bondgraph.numeric

    function = getattr(bondgraph.numeric, "sparse_linearize", None)
    if function is None:
        try:
            from bondgraph import sparse_linearize as function
        except ImportError:
            function = None
    if function is not None:
        return function(bg, causality=causality), "sparse"
    eqs = bondgraph.derive_equations(bg, causality=causality)
    return eqs.linearize(), "sympy"


def warm_up(symbolic: bool) -> None:
    """Run a 2-storage chain through the pipeline once, untimed.

    The first call of many sympy and scipy functions in a process pays for
    lazy imports and caches; the tables are about how the cost grows with the
    model, so every worker pays that once, before it measures.
    """
    import bondgraph
    from benchmarks.models import chain

    bg = chain(2)
    causality = bondgraph.assign_causality(bg)
    numeric_linearize(bg, causality)
    if symbolic:
        eqs = bondgraph.derive_equations(bg, causality=causality)
        eqs.linearize()
        simulate_step(eqs, 0.1)
        eqs.latex()
        bondgraph.loads(bondgraph.dumps(bg))


def worker_symbolic(n: int, skip: Sequence[str]) -> None:
    import bondgraph
    from benchmarks.models import chain

    warm_up(True)
    bg = timed("build", lambda: chain(n))
    causality = timed("causality", lambda: bondgraph.assign_causality(bg))
    eqs = timed("equations", lambda: bondgraph.derive_equations(bg, causality=causality))
    if "linearize" not in skip:
        timed("linearize", eqs.linearize)
    if "simulate" not in skip:
        timed("simulate", lambda: simulate_step(eqs, 1.0))
    if "latex" not in skip:
        text = timed("latex", eqs.latex)
        emit("latex_chars", None, chars=len(text))


def worker_numeric(n: int, skip: Sequence[str]) -> None:
    import bondgraph
    from benchmarks.models import chain

    warm_up(False)
    bg = timed("build", lambda: chain(n))
    causality = timed("causality", lambda: bondgraph.assign_causality(bg))
    if "linearize" not in skip:
        clock = Clock()
        system, how = numeric_linearize(bg, causality)
        emit("linearize", *clock.read(), method=how, shape=list(system.A.shape))


def worker_target200(n: int, skip: Sequence[str]) -> None:
    import bondgraph
    from benchmarks.models import chain

    warm_up(True)
    text = bondgraph.dumps(chain(n))
    clock = Clock()
    bg = timed("load", lambda: bondgraph.loads(text))
    causality = timed("causality", lambda: bondgraph.assign_causality(bg))
    eqs = timed("equations", lambda: bondgraph.derive_equations(bg, causality=causality))
    timed("linearize", eqs.linearize)
    emit("total", *clock.read())


def worker_mesh(n: int, skip: Sequence[str], cols: int) -> None:
    import numpy as np

    import bondgraph
    from benchmarks.models import mesh

    warm_up(True)
    bg = timed("build", lambda: mesh(n, cols))
    causality = timed("causality", lambda: bondgraph.assign_causality(bg))
    emit("states", None, states=causality.order, outcome=causality.outcome)
    if "equations" not in skip:
        eqs = timed("equations", lambda: bondgraph.derive_equations(bg, causality=causality))
        system = timed("linearize", eqs.linearize)
        emit("max_real_eigenvalue", None, value=float(np.max(np.linalg.eigvals(system.A).real)))
    if "sparse" not in skip:
        clock = Clock()
        _, how = numeric_linearize(bg, causality)
        emit("sparse", *clock.read(), method=how)


def worker_import() -> None:
    clock = Clock()
    import bondgraph  # noqa: F401

    loaded = {name: name in sys.modules for name in ("sympy", "networkx", "scipy", "control", "matplotlib")}
    emit("import", *clock.read(), **loaded)


WORKERS: dict[str, Callable[..., None]] = {
    "symbolic": worker_symbolic,
    "numeric": worker_numeric,
    "target200": worker_target200,
}


# -- the parent: sizes, skipping, tables ---------------------------------------------------
def spawn(kind: str, n: int, timeout: float, skip: Sequence[str] = (), cols: int | None = None) -> RunResult:
    """Run one worker of this script (``kind`` at size ``n``) in a fresh process."""
    options: dict[str, object] = {"n": n}
    if cols is not None:
        options["cols"] = cols
    if skip:
        options["skip"] = ",".join(skip)
    return spawn_worker(Path(__file__).resolve(), kind, timeout, **options)


def repeats_for(n: int) -> int:
    """Small sizes are repeated (best of 3): their times are short and noisy."""
    return 3 if n <= 100 else 1


def guess_time(results: dict[int, RunResult], phases: Sequence[str], n: int) -> float | None:
    """Predicted seconds of ``phases`` together at size ``n``, from the two largest sizes run."""
    known = {m: total(r, phases) for m, r in results.items()}
    known = {m: t for m, t in known.items() if t is not None}
    if len(known) < 2:
        return None
    return predict(list(known), list(known.values()), n)  # type: ignore[arg-type]


def report_line(label: str, result: RunResult, phases: Sequence[str], started: float) -> None:
    done = ", ".join(f"{p} {format_seconds(result.seconds.get(p))}" for p in phases if p in result.seconds)
    print(f"  {label}: {done} (peak {result.peak_mb:.0f} MB, {time.perf_counter() - started:.1f} s wall)"
          + ("" if result.status == "ok" else f" [{result.status}]"), flush=True)
    missing = [p for p in phases if p not in result.seconds and p not in result.extra.get("skipped", {})]
    if result.status != "ok" and missing:
        print(f"  note: {label}: {result.status} before {', '.join(missing)}", flush=True)


def run_symbolic(sizes: Sequence[int], timeout: float) -> dict[int, RunResult]:
    """The symbolic chain; a phase predicted to take longer than ``timeout`` is skipped."""
    results: dict[int, RunResult] = {}
    for n in sizes:
        skip = []
        for phase in ("linearize", "simulate", "latex"):
            guess = guess_time(results, (phase,), n)
            if guess is not None and guess > timeout:
                print(f"  note: symbolic N={n}: {phase} skipped, predicted {guess:.0f} s > {timeout:.0f} s",
                      flush=True)
                skip.append(phase)
        started = time.perf_counter()
        results[n] = best_of(spawn("symbolic", n, timeout, skip) for _ in range(repeats_for(n)))
        report_line(f"symbolic N={n}", results[n], SYMBOLIC_PHASES, started)
    return results


def run_numeric(sizes: Sequence[int], timeout: float) -> dict[int, RunResult]:
    """The numeric path; A, B is skipped where its predicted time exceeds the budget."""
    results: dict[int, RunResult] = {}
    for n in sizes:
        skip: list[str] = []
        guess = guess_time(results, ("linearize",), n)
        if guess is not None and guess > NUMERIC_BUDGET:
            print(f"  note: numeric N={n}: A, B skipped (predicted {guess:.0f} s > {NUMERIC_BUDGET:.0f} s)",
                  flush=True)
            skip.append("linearize")
        elif results and all("linearize" not in r.seconds for r in results.values()):
            skip.append("linearize")
        guess = guess_time(results, ("build", "causality"), n)
        if guess is not None and guess > 4 * NUMERIC_BUDGET:
            print(f"  note: numeric N={n} skipped (build + causality predicted {guess:.0f} s)", flush=True)
            continue
        started = time.perf_counter()
        results[n] = best_of(spawn("numeric", n, max(timeout, 4 * NUMERIC_BUDGET), skip)
                             for _ in range(repeats_for(n)))
        report_line(f"numeric N={n}", results[n], NUMERIC_PHASES, started)
    return results


def run_mesh(sizes: Sequence[tuple[int, int]], timeout: float) -> dict[int, RunResult]:
    """The mesh, keyed by its number of states."""
    from benchmarks.models import mesh_counts

    results: dict[int, RunResult] = {}
    for rows, cols in sizes:
        states = mesh_counts(rows, cols)["states"]
        skip: list[str] = []
        guess = guess_time(results, ("equations", "linearize"), states)
        if guess is not None and guess > timeout:
            print(f"  note: mesh {rows}x{cols}: symbolic path skipped (predicted {guess:.0f} s)", flush=True)
            skip.append("equations")
        started = time.perf_counter()
        runs = [spawn("mesh", rows, timeout, skip, cols=cols) for _ in range(repeats_for(states))]
        results[states] = best_of(runs)
        eigen = results[states].extra.get("max_real_eigenvalue", {}).get("value")
        report_line(f"mesh {rows}x{cols} ({states} states, max Re(eig) {eigen})", results[states],
                    MESH_PHASES, started)
    return results


def phase_table(results: dict[int, RunResult], phases: Sequence[str], clock: str, label: str = "N") -> str:
    sizes = sorted(results)
    rows = []
    for phase in phases:
        times = [results[n].clock(clock).get(phase) for n in sizes]
        exponent = growth_exponent(sizes, times)
        rows.append([phase, *map(format_seconds, times), "-" if exponent is None else f"{exponent:.2f}"])
    rows.append(["peak MB", *(f"{results[n].peak_mb:.0f}" for n in sizes), ""])
    return table([f"phase ({clock} s)", *(f"{label}={n}" for n in sizes), "exponent"], rows)


def exponent_of(results: dict[int, RunResult], phase: str, clock: str) -> tuple[float | None, str]:
    sizes = sorted(n for n in results if phase in results[n].clock(clock))
    exponent = growth_exponent(sizes, [results[n].clock(clock)[phase] for n in sizes])
    return exponent, (f"N={sizes[-2]} -> {sizes[-1]}" if len(sizes) >= 2 else "")


def total(result: RunResult | None, phases: Sequence[str], clock: str = "wall") -> float | None:
    if result is None or any(p not in result.clock(clock) for p in phases):
        return None
    return sum(result.clock(clock)[p] for p in phases)


def with_total(results: dict[int, RunResult], phases: Sequence[str]) -> dict[int, RunResult]:
    """The same results with a pseudo-phase ``total``: the sum of ``phases``, for both clocks."""
    out = {}
    for n, r in results.items():
        seconds, cpu = dict(r.seconds), dict(r.cpu)
        for mapping, clock in ((seconds, "wall"), (cpu, "cpu")):
            value = total(r, phases, clock)
            if value is not None:
                mapping["total"] = value
        out[n] = RunResult(seconds, r.extra, r.peak_mb, r.status, cpu)
    return out


def build_targets(symbolic: dict[int, RunResult], numeric: dict[int, RunResult], target200: RunResult | None,
                  imports: RunResult | None, clock: str) -> list[Target]:
    def get(result: RunResult | None, phase: str) -> float | None:
        return None if result is None else result.clock(clock).get(phase)

    pipeline = ("build", "causality", "equations", "linearize")
    big = numeric.get(100_000)
    big_total = total(big, NUMERIC_PHASES, clock)
    targets = [
        Target("chain N=200: loads + causality + equations + numeric A, B", 1.0, get(target200, "total")),
        Target("chain N=1000 symbolic: build + causality + equations + numeric A, B", 10.0,
               total(symbolic.get(1000), pipeline, clock)),
        Target("chain N=1000 LaTeX", 5.0, get(symbolic.get(1000), "latex")),
        Target("chain N=100000 numeric: build + causality + A, B", 10.0, big_total,
               note="" if big is None or "linearize" in big.seconds else "A, B not measured (too slow)"),
        Target("chain N=100000 numeric: peak memory", 2048.0,
               None if big_total is None or big is None else big.peak_mb, "MB"),
    ]
    numeric_total = with_total(numeric, NUMERIC_PHASES)
    for label, source, phase, limit in (
        ("growth exponent: causality", numeric, "causality", 1.2),
        ("growth exponent: numeric path (build + causality + A, B)", numeric_total, "total", 1.2),
        ("growth exponent: symbolic equations", symbolic, "equations", 1.5),
        ("growth exponent: symbolic linearize (A, B)", symbolic, "linearize", 1.5),
        ("growth exponent: LaTeX", symbolic, "latex", 1.5),
    ):
        exponent, where = exponent_of(source, phase, clock)
        targets.append(Target(label, limit, exponent, "", where))
    targets.append(Target("import bondgraph (fresh interpreter)", 1.0, get(imports, "import")))
    return targets


def run_all(args: argparse.Namespace) -> dict[str, Any]:
    print(machine_report(), flush=True)
    cap = args.max_n or math.inf
    symbolic_sizes = [n for n in (QUICK_SYMBOLIC if args.quick else SYMBOLIC_SIZES) if n <= cap]
    numeric_sizes = [n for n in (QUICK_NUMERIC if args.quick else NUMERIC_SIZES) if n <= cap]
    mesh_sizes = QUICK_MESH if args.quick else MESH_SIZES
    here = str(Path(__file__).resolve())

    print("\n# import bondgraph (fresh interpreter, best of 5)", flush=True)
    env = {"PYTHONPATH": str(ROOT)}
    imports = best_of(run_worker([sys.executable, here, "--worker", "import"], 60, env=env) for _ in range(5))
    print(f"  import: {format_seconds(imports.seconds.get('import'))} s "
          f"(loads {dict(imports.extra.get('import', {}))})", flush=True)
    target200 = None
    if cap >= 200:
        print("\n# chain N=200 from model-file text (best of 3)", flush=True)
        started = time.perf_counter()
        target200 = best_of(spawn("target200", 200, args.timeout) for _ in range(3))
        report_line("N=200", target200, ("load", "causality", "equations", "linearize", "total"), started)
    print("\n# symbolic chain", flush=True)
    symbolic = run_symbolic(symbolic_sizes, args.timeout)
    print("\n# numeric chain", flush=True)
    numeric = run_numeric(numeric_sizes, args.timeout)
    print("\n# mesh", flush=True)
    meshes = run_mesh(mesh_sizes, args.timeout)

    for clock in (args.clock,) if args.clock != "both" else ("wall", "cpu"):
        print(f"\n## symbolic chain: {clock} seconds per phase\n")
        print(phase_table(symbolic, SYMBOLIC_PHASES, clock))
        print(f"\n## numeric chain: {clock} seconds per phase\n")
        print(phase_table(with_total(numeric, NUMERIC_PHASES), (*NUMERIC_PHASES, "total"), clock))
        print(f"\n## mesh: {clock} seconds per phase (size = number of states)\n")
        print(phase_table(meshes, MESH_PHASES, clock, label="states"))
    methods = sorted({str(r.extra["linearize"].get("method")) for r in numeric.values()
                      if "linearize" in r.extra})
    print(f"\n(numeric A, B computed by: {', '.join(methods) or 'not measured'})")
    if target200 is not None:
        print("\n## chain N=200 from model-file text\n")
        rows = [[k, format_seconds(v), format_seconds(target200.cpu.get(k))]
                for k, v in target200.seconds.items()]
        print(table(["phase", "wall s", "cpu s"], rows))
    verdicts = {}
    for clock in ("wall", "cpu"):
        verdicts[clock] = build_targets(symbolic, numeric, target200, imports, clock)
        print(f"\n## targets ({clock}-clock time)\n")
        print(targets_table(verdicts[clock]))
    print("\nat the end: " + machine_report().splitlines()[2])
    return {
        "symbolic": {n: r.__dict__ for n, r in symbolic.items()},
        "numeric": {n: r.__dict__ for n, r in numeric.items()},
        "mesh": {n: r.__dict__ for n, r in meshes.items()},
        "target200": None if target200 is None else target200.__dict__,
        "import": imports.__dict__,
        "targets": {clock: [t.__dict__ for t in found] for clock, found in verdicts.items()},
    }


# -- profiling one phase -------------------------------------------------------------------
def profile(phase: str, n: int, limit: int = 30) -> None:
    """cProfile one phase of the symbolic chain at size ``n`` (the phases before it are run first)."""
    import cProfile
    import pstats

    import bondgraph
    from benchmarks.models import chain

    bg = chain(n)
    steps: dict[str, Callable[[], Any]] = {}
    state: dict[str, Any] = {}
    steps["build"] = lambda: chain(n)
    steps["causality"] = lambda: bondgraph.assign_causality(bg)
    state["causality"] = bondgraph.assign_causality(bg)
    steps["equations"] = lambda: bondgraph.derive_equations(bg, causality=state["causality"])
    steps["numeric_linearize"] = lambda: numeric_linearize(bg, state["causality"])
    if phase in ("linearize", "simulate", "latex"):
        eqs = bondgraph.derive_equations(bg, causality=state["causality"])
        steps["linearize"] = eqs.linearize
        steps["simulate"] = lambda: simulate_step(eqs, 1.0)
        steps["latex"] = eqs.latex
    if phase not in steps:
        raise SystemExit(f"--profile: expected one of build, causality, equations, linearize, simulate, "
                         f"latex, numeric_linearize; found {phase!r}")
    profiler = cProfile.Profile()
    start = time.perf_counter()
    profiler.runcall(steps[phase])
    print(f"{phase} at N={n}: {time.perf_counter() - start:.3f} s (under cProfile)\n")
    stats = pstats.Stats(profiler, stream=sys.stdout).strip_dirs()
    stats.sort_stats("cumulative").print_stats(limit)
    stats.sort_stats("tottime").print_stats(15)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="small sizes only")
    parser.add_argument("--max-n", type=int, default=None, help="largest chain size to run")
    parser.add_argument("--timeout", type=float, default=600.0, help="seconds allowed per worker run")
    parser.add_argument("--clock", choices=("wall", "cpu", "both"), default="both",
                        help="which time the phase tables show (targets are given for both)")
    parser.add_argument("--json", type=Path, default=None, help="also write the raw results here")
    parser.add_argument("--profile", default=None, help="cProfile this phase (with --n)")
    parser.add_argument("--worker", default=None, help=argparse.SUPPRESS)
    parser.add_argument("--n", type=int, default=300)
    parser.add_argument("--cols", type=int, default=None, help=argparse.SUPPRESS)
    parser.add_argument("--skip", default="", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    skip = [s for s in args.skip.split(",") if s]
    if args.worker == "import":
        worker_import()
    elif args.worker == "mesh":
        worker_mesh(args.n, skip, args.cols or args.n)
    elif args.worker is not None:
        WORKERS[args.worker](args.n, skip)
    elif args.profile:
        profile(args.profile, args.n)
    else:
        results = run_all(args)
        if args.json:
            args.json.write_text(json.dumps(results, indent=1, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
