"""Derive the same ladder with other Python bond-graph packages and compare the times.

Peers: BondGraphTools 0.4.6 and the package ``bondgraph`` 0.2.0 from the
package index. Each is installed into its own virtual environment under
``benchmarks/.peers/`` (never into the environment of this project: the
second one is also imported as ``bondgraph``). For every size N the script
writes nothing to the project; it runs one driver process per package, in an
order that rotates from size to size, each with a timeout:

* the driver builds ``chain(N)`` of :mod:`benchmarks.models` with that
  package's own API (the same elements, bonds, directions and one symbol per
  parameter), runs the package once on a 2-storage chain to warm up, then
  times building the model and deriving its state equations;
* for small N it also evaluates the A matrix at the chain's values, so the
  script can check that all packages derived the same model.

What "derive" covers for each package:

* this project: ``derive_equations(bg)`` (causality + equations);
* BondGraphTools: ``model.constitutive_relations`` (it reduces the whole
  model to its implicit relations);
* bondgraph 0.2.0: ``graph.get_state_equations()`` (causality + equations).

Usage (from the repository root)::

    python benchmarks/compare_peers.py [--sizes 10,20,50,100,200] [--timeout 120]

This is a script, not a test; nothing in the test suite needs the peers.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks.common import ROOT, RunResult, format_seconds, machine_report, run_worker, table

PEERS_DIR = Path(__file__).resolve().parent / ".peers"
CHECK_LIMIT = 50  # check the A matrices for N up to this


@dataclass(frozen=True)
class Peer:
    """A package to compare: its pip requirement, import name and driver code."""

    key: str
    label: str
    requirement: str
    module: str
    driver: str


# The values of chain(n) (benchmarks.models), written out again here because a
# peer's driver must not import anything from this project.
_COMMON = r'''
import json, sys, time
N = int(sys.argv[1])
CHECK = int(sys.argv[2])

def values(n):
    out = {}
    for k in range(1, n + 1):
        if k % 2:
            out[f"I{k}"] = 1.0 + 0.01 * k
            out[f"R{k}"] = 0.3 + 0.001 * k
        else:
            out[f"C{k}"] = 0.5 + 0.01 * k
    out["RL"] = 1.0
    return out

def states(n):
    return [f"I{k}.p" if k % 2 else f"C{k}.q" for k in range(1, n + 1)]

def emit(**record):
    record = {"phase": "run", "seconds": record["derive"], **record}
    print("RESULT " + json.dumps(record), flush=True)
'''

_BGT = _COMMON + r'''
import sympy as sp
import BondGraphTools as bgt
from importlib import metadata

def chain(n):
    model = bgt.new(name=f"chain{n}")
    source = bgt.new("Se", name="E")
    bgt.add(model, source)
    previous = source
    for k in range(1, n + 1):
        if k % 2:
            junction = bgt.new("1", name=f"s{k}")
            inertia = bgt.new("I", name=f"I{k}", value=sp.Symbol(f"I{k}"))
            resistor = bgt.new("R", name=f"R{k}", value=sp.Symbol(f"R{k}"))
            bgt.add(model, junction, inertia, resistor)
            bgt.connect(previous, junction)
            bgt.connect(junction, inertia)
            bgt.connect(junction, resistor)
        else:
            junction = bgt.new("0", name=f"s{k}")
            compliance = bgt.new("C", name=f"C{k}", value=sp.Symbol(f"C{k}"))
            bgt.add(model, junction, compliance)
            bgt.connect(previous, junction)
            bgt.connect(junction, compliance)
        previous = junction
    load = bgt.new("R", name="RL", value=sp.Symbol("RL"))
    bgt.add(model, load)
    bgt.connect(previous, load)
    return model

def a_matrix(model, relations, n):
    """A in the order I1.p, C2.q, ... from the implicit relations dx_i - f_i(x, u) = 0."""
    numbers = {sp.Symbol(k): v for k, v in values(n).items()}
    order = {}
    for key, (component, variable) in model.state_vars.items():
        order[key] = states(n).index(f"{component.name}.{variable[0]}")
    a = [[0.0] * n for _ in range(n)]
    for relation in relations:
        relation = sp.expand(relation.xreplace(numbers))
        (dx,) = [s for s in relation.free_symbols if s.name.startswith("dx_")]
        row = order["x_" + dx.name[3:]]
        rate = sp.expand(-(relation - relation.coeff(dx) * dx) / relation.coeff(dx))
        for key, column in order.items():
            a[row][column] = float(rate.coeff(sp.Symbol(key)))
    return a

model = chain(2)
model.constitutive_relations
start = time.perf_counter()
model = chain(N)
built = time.perf_counter() - start
start, cpu = time.perf_counter(), time.process_time()
relations = model.constitutive_relations
derived, derived_cpu = time.perf_counter() - start, time.process_time() - cpu
emit(build=built, derive=derived, derive_cpu=derived_cpu, states=len(model.state_vars),
     version=metadata.version("BondGraphTools"), where=bgt.__file__,
     A=a_matrix(model, relations, N) if N <= CHECK else None)
'''

_BG020 = _COMMON + r'''
import sympy as sp
import bondgraph
from importlib import metadata
from bondgraph.core import Bond, BondGraph
from bondgraph.elements import Element_C, Element_I, Element_R, Source_effort
from bondgraph.junctions import JunctionEqualEffort, JunctionEqualFlow

def chain(n):
    graph = BondGraph()
    previous = Source_effort("E", sp.Symbol("u"))
    for k in range(1, n + 1):
        if k % 2:
            junction = JunctionEqualFlow(f"s{k}")
            graph.add(Bond(previous, junction))
            graph.add(Bond(junction, Element_I(f"I{k}", sp.Symbol(f"I{k}"), sp.Symbol(f"I{k}.p"))))
            graph.add(Bond(junction, Element_R(f"R{k}", sp.Symbol(f"R{k}"))))
        else:
            junction = JunctionEqualEffort(f"s{k}")
            graph.add(Bond(previous, junction))
            graph.add(Bond(junction, Element_C(f"C{k}", sp.Symbol(f"C{k}"), sp.Symbol(f"C{k}.q"))))
        previous = junction
    graph.add(Bond(previous, Element_R("RL", sp.Symbol("RL"))))
    return graph

def a_matrix(equations, n):
    numbers = {sp.Symbol(k): v for k, v in values(n).items()}
    names = states(n)
    a = [[0.0] * n for _ in range(n)]
    for state, rate in equations.items():
        rate = sp.expand(rate.xreplace(numbers))
        for column, name in enumerate(names):
            a[names.index(state.name)][column] = float(rate.coeff(sp.Symbol(name)))
    return a

chain(2).get_state_equations()
start = time.perf_counter()
graph = chain(N)
built = time.perf_counter() - start
start, cpu = time.perf_counter(), time.process_time()
equations = graph.get_state_equations()
derived, derived_cpu = time.perf_counter() - start, time.process_time() - cpu
emit(build=built, derive=derived, derive_cpu=derived_cpu, states=len(equations),
     version=metadata.version("bondgraph"), where=bondgraph.__path__[0],
     A=a_matrix(equations, N) if N <= CHECK else None)
'''

_SELF = _COMMON + r'''
import bondgraph
from benchmarks.models import chain

bondgraph.derive_equations(chain(2))
start = time.perf_counter()
bg = chain(N)
built = time.perf_counter() - start
start, cpu = time.perf_counter(), time.process_time()
eqs = bondgraph.derive_equations(bg)
derived, derived_cpu = time.perf_counter() - start, time.process_time() - cpu
emit(build=built, derive=derived, derive_cpu=derived_cpu, states=eqs.order, version=bondgraph.__version__,
     where=bondgraph.__path__[0], A=eqs.linearize().A.tolist() if N <= CHECK else None)
'''

SELF = Peer("self", "this project", "", "bondgraph", _SELF)
PEERS = (
    Peer("bgt", "BondGraphTools 0.4.6", "BondGraphTools==0.4.6", "BondGraphTools", _BGT),
    Peer("bg020", "bondgraph 0.2.0", "bondgraph==0.2.0", "bondgraph", _BG020),
)


# -- environments ---------------------------------------------------------------------------
def python_of(peer: Peer, peers_dir: Path) -> Path:
    if peer is SELF:
        return Path(sys.executable)
    return peers_dir / peer.key / "bin" / "python"


def has_module(python: Path, module: str) -> bool:
    if not python.exists():
        return False
    probe = subprocess.run([str(python), "-c", f"import {module}"], capture_output=True, cwd=python.parent,
                           env=_clean_env(), timeout=300)
    return probe.returncode == 0


def ensure_environment(peer: Peer, peers_dir: Path, install: bool) -> bool:
    """Create the peer's virtual environment and install it there, unless it is already done."""
    python = python_of(peer, peers_dir)
    if has_module(python, peer.module):
        return True
    if not install:
        print(f"  {peer.label}: not installed in {python.parent.parent} (run without --no-install)")
        return False
    print(f"  {peer.label}: creating {peers_dir / peer.key}, installing {peer.requirement} ...", flush=True)
    subprocess.run([sys.executable, "-m", "venv", str(peers_dir / peer.key)], check=True)
    done = subprocess.run([str(python), "-m", "pip", "install", "-q", peer.requirement],
                          capture_output=True, text=True, env=_clean_env())
    if done.returncode != 0:
        print(f"  {peer.label}: pip install failed: {done.stderr.strip().splitlines()[-1:]}")
        return False
    return has_module(python, peer.module)


def _clean_env() -> dict[str, str]:
    """The environment for a peer: without PYTHONPATH, so this project's package is not visible."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    env.setdefault("MPLBACKEND", "Agg")
    return env


def write_drivers(peers_dir: Path, peers: Sequence[Peer]) -> dict[str, Path]:
    folder = peers_dir / "drivers"
    folder.mkdir(parents=True, exist_ok=True)
    paths = {}
    for peer in peers:
        path = folder / f"{peer.key}.py"
        path.write_text(peer.driver)
        paths[peer.key] = path
    return paths


# -- running ----------------------------------------------------------------------------------
def run_driver(peer: Peer, script: Path, n: int, peers_dir: Path, timeout: float) -> RunResult:
    python = python_of(peer, peers_dir)
    command = [str(python), str(script), str(n), str(CHECK_LIMIT)]
    if peer is SELF:
        return run_worker(command, timeout, env={"PYTHONPATH": str(ROOT)})
    env = _clean_env()
    return run_worker(command, timeout, env=env, cwd=peers_dir, replace_env=True)


def parse(result: RunResult) -> dict[str, Any]:
    """The driver's RESULT record: build, derive (seconds), states, version, where, A."""
    return dict(result.extra.get("run", {}))


def a_difference(a: object, b: object) -> float | None:
    import numpy as np

    if a is None or b is None:
        return None
    first, second = np.array(a, dtype=float), np.array(b, dtype=float)
    if first.shape != second.shape:
        return float("inf")
    scale = max(float(np.max(np.abs(first))), 1.0)
    return float(np.max(np.abs(first - second))) / scale


def compare(sizes: Sequence[int], timeout: float, peers_dir: Path, install: bool) -> list[list[str]]:
    available = [SELF] + [p for p in PEERS if ensure_environment(p, peers_dir, install)]
    scripts = write_drivers(peers_dir, available)
    timed_out: set[str] = set()
    seen: set[str] = set()
    rows = []
    for index, n in enumerate(sizes):
        order = available[index % len(available):] + available[: index % len(available)]
        found: dict[str, dict[str, Any]] = {}
        status: dict[str, str] = {}
        for peer in order:
            if peer.key in timed_out:
                status[peer.key] = "skipped (timed out at a smaller N)"
                continue
            started = time.perf_counter()
            result = run_driver(peer, scripts[peer.key], n, peers_dir, timeout)
            record = parse(result)
            if result.status != "ok" or "derive" not in record:
                status[peer.key] = "timeout" if result.status == "timeout" else result.status
                if result.status == "timeout":
                    timed_out.add(peer.key)
            else:
                found[peer.key] = record
                status[peer.key] = "ok"
            if peer.key in found and peer.key not in seen:
                seen.add(peer.key)
                print(f"  {peer.label}: version {record.get('version')} imported from {record.get('where')}")
            print(f"  N={n} {peer.label}: {status[peer.key]}"
                  + (f", derive {format_seconds(float(record['derive']))} s wall, "
                     f"{format_seconds(float(record['derive_cpu']))} s cpu" if peer.key in found else "")
                  + f" ({time.perf_counter() - started:.1f} s wall)", flush=True)
        rows.append(result_row(n, available, found, status))
    return rows


def result_row(n: int, peers: Sequence[Peer], found: dict[str, dict[str, Any]],
               status: dict[str, str]) -> list[str]:
    own = found.get("self")
    row = [str(n)]
    for peer in peers:
        record = found.get(peer.key)
        if record:
            wall, cpu = float(record["derive"]), float(record["derive_cpu"])
            row.append(f"{format_seconds(wall)} ({format_seconds(cpu)})")
        else:
            row.append(status.get(peer.key, "-"))
    for peer in peers[1:]:
        record = found.get(peer.key)
        if record and own:
            row.append(f"{float(record['derive_cpu']) / float(own['derive_cpu']):.3g}")
        else:
            row.append("-")
    checks = []
    for peer in peers[1:]:
        record = found.get(peer.key)
        difference = a_difference(own.get("A") if own else None, record.get("A") if record else None)
        if difference is not None:
            checks.append(f"{peer.key} {'same A' if difference < 1e-9 else f'A differs by {difference:.2g}'}")
    row.append("; ".join(checks) or "-")
    return row


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sizes", default="10,20,50,100,200", help="comma-separated chain sizes")
    parser.add_argument("--timeout", type=float, default=120.0, help="seconds allowed per driver run")
    parser.add_argument("--peers-dir", type=Path, default=PEERS_DIR, help="where the peer environments live")
    parser.add_argument("--no-install", action="store_true", help="use only peers already installed")
    parser.add_argument("--json", type=Path, default=None, help="also write the table rows here")
    args = parser.parse_args(argv)
    sizes = [int(s) for s in args.sizes.split(",") if s.strip()]
    print(machine_report(), flush=True)
    print(f"\npeers under {args.peers_dir}", flush=True)
    rows = compare(sizes, args.timeout, args.peers_dir, not args.no_install)
    peers = [SELF] + [p for p in PEERS if has_module(python_of(p, args.peers_dir), p.module)]
    header = ["N", *(f"{p.label}: wall s (cpu s)" for p in peers),
              *(f"{p.label} / this (cpu)" for p in peers[1:]), "A check"]
    print("\n## derive equations (one fresh process per run, after a warm-up)\n")
    print(table(header, rows))
    print("\nat the end: " + machine_report().splitlines()[2])
    if args.json:
        args.json.write_text(json.dumps({"header": header, "rows": rows}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
