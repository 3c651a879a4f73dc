"""Cases short to write that used to take minutes: each stage timed, in its own process.

Each case runs in a fresh interpreter (warmed up on a small model first, so
that imports are not counted) with a timeout, so a regression shows
as a timeout here rather than a hung test suite. Targets: the current source
into k = 8 parallel series-RLC branches derives in under 1 s; every other
case finishes each stage in under 5 s.

Usage (from the repository root)::

    python benchmarks/bench_budgets.py
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TIMEOUT = 120.0

_WORKER = textwrap.dedent(
    """
    import json, sys, time
    import bondgraph as bgt

    def branches(k):
        bg = bgt.BondGraph("branches").add("S", "Sf", input="u").add("N", "0")
        bg.connect("S", "N")
        for i in range(k):
            bg.add(f"J{i}", "1").add(f"R{i}", "R", value=float(i + 1))
            bg.add(f"L{i}", "I", value=0.1 * (i + 1)).add(f"C{i}", "C", value=0.01 * (i + 2))
            bg.connect("N", f"J{i}")
            for e in "RLC":
                bg.connect(f"J{i}", f"{e}{i}")
        return bg

    def law(text, **params):
        bg = bgt.BondGraph("law").add("V", "Se", input="u").add("J", "1")
        bg.add("R", "R", law=text, params=params or None).add("L", "I", value=1.0)
        for tail, head in [("V", "J"), ("J", "R"), ("J", "L")]:
            bg.connect(tail, head)
        return bg

    warm = bgt.derive_equations(branches(2))  # imports and sympy's caches, not part of the case
    warm.linearize(); warm.latex()
    case = json.loads(sys.argv[1])
    if case["kind"] == "branches":
        bg = branches(case["k"])
    else:
        bg = law(case["law"], **case.get("params", {}))
    out = {}
    t = time.perf_counter(); eqs = bgt.derive_equations(bg); out["derive"] = time.perf_counter() - t
    t = time.perf_counter(); eqs.linearize(); out["linearize"] = time.perf_counter() - t
    t = time.perf_counter(); eqs.latex(); out["latex"] = time.perf_counter() - t
    print("RESULT " + json.dumps(out))
    """
)

CASES = [
    ("parallel RLC branches, k = 3", {"kind": "branches", "k": 3}),
    ("parallel RLC branches, k = 5", {"kind": "branches", "k": 5}),
    ("parallel RLC branches, k = 8", {"kind": "branches", "k": 8}),
    ("parallel RLC branches, k = 12", {"kind": "branches", "k": 12}),
    ("min() of 8 arguments", {"kind": "law", "law": "min(" + ", ".join(f"{i + 1}*f" for i in range(8)) + ")"}),
    ("exp(exp(f))", {"kind": "law", "law": "exp(exp(f))"}),
    ("sum of 400 parameters", {
        "kind": "law",
        "law": "(" + "+".join(f"p{i}" for i in range(400)) + ")*f",
        "params": {f"p{i}": 1.0 + i for i in range(400)},
    }),
    ("(k + 1)**1000", {"kind": "law", "law": "(k + 1)**1000*f", "params": {"k": 0.001}}),
]


def run(case: dict) -> dict | str:
    try:
        done = subprocess.run(
            [sys.executable, "-c", _WORKER, json.dumps(case)],
            cwd=ROOT, capture_output=True, text=True, timeout=TIMEOUT, check=False,
        )
    except subprocess.TimeoutExpired:
        return f"timeout after {TIMEOUT:.0f} s"
    for line in done.stdout.splitlines():
        if line.startswith("RESULT "):
            return json.loads(line[len("RESULT "):])
    return (done.stderr.strip().splitlines() or ["no output"])[-1]


def main() -> int:
    print(f"{'case':34} {'derive':>9} {'linearize':>10} {'latex':>9}  verdict")
    failed = 0
    for label, case in CASES:
        found = run(case)
        if isinstance(found, str):
            print(f"{label:34} {found}")
            failed += 1
            continue
        limit = 1.0 if case.get("k") == 8 else 5.0
        ok = found["derive"] < limit and max(found.values()) < 5.0
        failed += not ok
        print(
            f"{label:34} {found['derive']:8.3f}s {found['linearize']:9.3f}s {found['latex']:8.3f}s  "
            f"{'met' if ok else 'MISSED'}"
        )
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
