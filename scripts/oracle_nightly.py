#!/usr/bin/env python3
"""The descriptor-system oracle of tests/test_oracle.py over many more random linear bond graphs.

Each graph is derived on the symbolic path (``derive_equations(bg).linearize()``) and on the
sparse path (``sparse_linearize(bg)``), and both are compared with the descriptor system
``E z' = A z + B u`` assembled straight from the laws of the elements and junctions: refused
exactly when the pencil is singular, the pencil's order and finite eigenvalues, and the transfer
functions from every input to every bond variable and storage at three frequencies (see the
docstring of tests/test_oracle.py). The graphs are split evenly over the families of
tests/test_oracle.py (junction graphs, networks, storage rings); half are derived in co-energy
coordinates, and in half every other value is a model parameter. A result right to within 1000
times the tolerance but not within it is listed as imprecise ("precision"), not as wrong.

Usage::

    python scripts/oracle_nightly.py [COUNT] [--seed N] [--values generic|drawn] [--limit SECONDS]

COUNT (default 5000) graphs in all. ``--values generic`` (the default) redraws every value, as the
tests do; ``drawn`` keeps the strategies' round values (0.5, 2.0, ...), with which loops of
two-ports of gain exactly one occur. A graph that takes longer than ``--limit`` seconds (default
60) is reported as slow and skipped.

Prints how many graphs had each outcome, then every disagreement with its graph, the known ones
(pinned as xfail in tests/test_oracle.py) marked as such. Exits with status 1 when a disagreement
that is not known was found, 0 otherwise.
"""

from __future__ import annotations

import argparse
import signal
import sys
import time
import warnings
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from types import FrameType

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

from hypothesis import HealthCheck, Phase, given, seed, settings
from hypothesis import strategies as st
from strategies import GraphSpec, revalued
from test_oracle import KINDS_OF_DISAGREEMENT, STRATEGIES, DisagreementError, examine, known


class _SlowError(Exception):
    pass


def _alarm(signum: int, frame: FrameType | None) -> None:
    raise _SlowError


@dataclass
class Family:
    """What the graphs of one family gave."""

    outcomes: Counter[str] = field(default_factory=Counter)
    found: list[DisagreementError] = field(default_factory=list)
    slow: list[tuple[GraphSpec, str]] = field(default_factory=list)


def run_family(name: str, count: int, first_seed: int, generic: bool, limit: float) -> Family:
    """Examine ``count`` graphs of one family."""
    family = Family()

    @seed(first_seed)
    @settings(
        max_examples=count, deadline=None, database=None, phases=(Phase.generate,),
        suppress_health_check=list(HealthCheck),
    )
    @given(STRATEGIES[name](), st.integers(0, 2**32 - 1), st.sampled_from(["energy", "coenergy"]), st.booleans())
    def one(spec: GraphSpec, value_seed: int, coordinates: str, named: bool) -> None:
        if generic:
            spec = revalued(spec, value_seed)
        signal.setitimer(signal.ITIMER_REAL, limit)
        try:
            verdict, more = examine(spec, coordinates, named)
        except _SlowError:
            family.slow.append((spec, coordinates))
            family.outcomes["slower than the limit"] += 1
            return
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
        pencil = "regular" if verdict.order is not None else "singular"
        family.outcomes[f"{pencil} pencil: symbolic {verdict.outcomes[0]}, sparse {verdict.outcomes[1]}"] += 1
        family.found.extend(more)

    one()
    return family


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("count", nargs="?", type=int, default=5000, help="graphs in all (default 5000)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the first family (default 0)")
    parser.add_argument("--values", choices=("generic", "drawn"), default="generic")
    parser.add_argument("--limit", type=float, default=60.0, help="seconds per graph (default 60)")
    args = parser.parse_args(argv)
    if args.count < 1:
        parser.error(f"count: expected a positive number of graphs, found {args.count}")
    warnings.simplefilter("ignore")
    signal.signal(signal.SIGALRM, _alarm)
    families = list(STRATEGIES)
    shares = [args.count // len(families) + (k < args.count % len(families)) for k in range(len(families))]
    started = time.perf_counter()
    total: Counter[str] = Counter()
    found: list[tuple[str, DisagreementError]] = []
    slow: list[tuple[str, GraphSpec, str]] = []
    for k, (name, share) in enumerate(zip(families, shares)):
        if not share:
            continue
        t0 = time.perf_counter()
        family = run_family(name, share, args.seed + k, args.values == "generic", args.limit)
        total.update(family.outcomes)
        found += [(name, d) for d in family.found]
        slow += [(name, spec, coordinates) for spec, coordinates in family.slow]
        print(f"{name}: {sum(family.outcomes.values())} graphs in {time.perf_counter() - t0:.1f} s", flush=True)
    print(f"\n{sum(total.values())} graphs ({args.values} values, seed {args.seed}) "
          f"in {time.perf_counter() - started:.1f} s")
    for outcome, n in sorted(total.items(), key=lambda item: -item[1]):
        print(f"  {n:6d}  {outcome}")
    unknown = [(name, d) for name, d in found if not known(d)]
    print(f"\n{len(found)} disagreements ({len(found) - len(unknown)} known)")
    for kind, meaning in KINDS_OF_DISAGREEMENT.items():
        n = sum(1 for _, d in found if d.kind == kind)
        if n:
            print(f"  {n:6d}  {kind}: {meaning}")
    for name, d in found:
        mark = "known" if known(d) else "NEW"
        print(f"\n[{mark}] {name}, {d.kind}: {d}")
    for name, spec, coordinates in slow:
        print(f"\n[slow] {name}, {coordinates} coordinates: more than {args.limit:g} s: {spec!r}")
    return 1 if unknown else 0


if __name__ == "__main__":
    sys.exit(main())
