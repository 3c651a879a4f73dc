"""Models built from components against the same models written flat.

A transmission line of n library segments (``transmission_line_segment``:
series R and L, shunt C and G; four elements and two junctions each) fed by a
voltage source and ended by a load resistor, written once as a model file with
``components:`` and once built flat in Python, element by element. Each is loaded, given its
causality and its sparse A, B; the two must give the same matrices. Target:
loading the composed file costs at most twice building the flat graph in
Python at n = 5000 (30 002 elements), so composition is no reason to write
models flat. (A flat file of n = 1000 segments already passes the 50 000
YAML nodes of one file: the composed file of n = 5000 is 5000 lines.)

Usage (from the repository root)::

    python benchmarks/bench_components.py
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import bondgraph as bgt  # noqa: E402

SIZES = (100, 1000, 5000)


def composed(n: int) -> str:
    uses = "".join(f"  - {{name: s{i}, model: transmission_line_segment}}\n" for i in range(n))
    bonds = ["  - [E, s0.in]"] + [f"  - [s{i}.out, s{i + 1}.in]" for i in range(n - 1)]
    bonds.append(f"  - [s{n - 1}.out, RL]")
    return (f"name: line{n}\ncomponents:\n{uses}elements:\n  - {{name: E, type: Se, input: E}}\n"
            "  - {name: RL, type: R, value: 50.0}\nbonds:\n" + "\n".join(bonds) + "\n")


def flat(n: int) -> bgt.BondGraph:
    """The same line built element by element in Python (a flat file of n = 1000 would pass the YAML node limit)."""
    values = dict(bgt.library.component("transmission_line_segment").parameters)
    bg = bgt.BondGraph(f"line{n}").add("E", "Se", input="E").add("RL", "R", value=50.0)
    previous = "E"
    for i in range(n):
        bg.add(f"s{i}_Js", "1").add(f"s{i}_R", "R", value=values["R"]).add(f"s{i}_L", "I", value=values["L"])
        bg.add(f"s{i}_Jn", "0").add(f"s{i}_C", "C", value=values["C"]).add(f"s{i}_Gs", "R", value=1 / values["G"])
        for tail, head in [("Js", "R"), ("Js", "L"), ("Js", "Jn"), ("Jn", "C"), ("Jn", "Gs")]:
            bg.connect(f"s{i}_{tail}", f"s{i}_{head}")
        bg.connect(previous, f"s{i}_Js")
        previous = f"s{i}_Jn"
    bg.connect(previous, "RL")
    return bg


def timed(build: object) -> tuple[float, float, float, bgt.linear.LinearSystem]:
    start = time.perf_counter()
    bg = build() if callable(build) else None
    loaded = time.perf_counter() - start
    assert isinstance(bg, bgt.BondGraph)
    start = time.perf_counter()
    bgt.assign_causality(bg)
    causal = time.perf_counter() - start
    start = time.perf_counter()
    system = bgt.sparse_linearize(bg)
    return loaded, causal, time.perf_counter() - start, system


def main() -> int:
    bgt.load_model("tilt_mechanism_components")  # warm up: imports, the library folder
    print(f"{'n':>6} {'elements':>9} {'flat build':>10} {'load parts':>11} {'ratio':>6} "
          f"{'causality':>10} {'sparse flat':>12} {'sparse parts':>13}  same A")
    missed = 0
    with tempfile.TemporaryDirectory() as name:
        folder = Path(name)
        for n in SIZES:
            (folder / f"parts{n}.yaml").write_text(composed(n))
            flat_load, _, flat_sparse, flat_system = timed(lambda n=n: flat(n))
            parts_load, causal, sparse, parts_system = timed(lambda n=n: bgt.load(folder / f"parts{n}.yaml"))
            difference = abs(flat_system.A - parts_system.A).max()
            same = difference <= 1e-12 * abs(flat_system.A).max() and flat_system.B.shape == parts_system.B.shape
            ratio = parts_load / flat_load
            ok = same and (n < 5000 or ratio <= 2.0)
            missed += not ok
            print(f"{n:6d} {6 * n + 2:9d} {flat_load:9.3f}s {parts_load:10.3f}s {ratio:6.2f} {causal:9.3f}s "
                  f"{flat_sparse:11.3f}s {sparse:12.3f}s  {'yes' if same else 'NO'}{'' if ok else '  MISSED'}")
    return 1 if missed else 0


if __name__ == "__main__":
    raise SystemExit(main())
