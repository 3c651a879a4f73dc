"""The default method of ``simulate`` against the fastest of scipy's methods, on nonlinear models.

Each model of :data:`CASES` is simulated with the defaults of
:func:`bondgraph.simulate` (report times on a grid of 201) and its error is
measured against a reference (DOP853 at ``rtol = 1e-12``, or Radau at
``rtol = 1e-12`` where DOP853 would take more than a million evaluations),
as the largest deviation of a state over the grid divided by that state's
largest size. Each of scipy's RK45, DOP853, LSODA, Radau and BDF is then
given the same right-hand side (and the model's Jacobian), without the
checks ``simulate`` adds, with ``rtol`` from ``1e-3`` down to ``1e-12``
(and ``atol = rtol/1000`` of each state's size) until its error is at most
the default's; the fastest wall time among them is the baseline. Target:
the default takes at most 3 times the baseline on every model (15 in
``benchmarks/run.py``).

Only smooth laws: models with friction, relays or rectifiers (laws with a
kink or a jump) switch between modes, which the solvers here do not locate.

Usage (from the repository root)::

    python benchmarks/bench_stiffness.py            # the table, in the Markdown of RESULTS.md
    python benchmarks/bench_stiffness.py --repeats 1
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import numpy as np

from bondgraph import BondGraph, derive_equations, simulate

METHODS = ("RK45", "DOP853", "LSODA", "Radau", "BDF")
TOLERANCES = tuple(10.0 ** -k for k in range(3, 13))
LIMIT = 3.0
"""The most the default may take, as a multiple of the fastest scipy method at its accuracy."""
MAX_EVALUATIONS = 200_000
"""A scipy method that needs more right-hand side evaluations than this at a tolerance is not timed there."""
POINTS = 201


@dataclass(frozen=True)
class Case:
    """One model: its bond graph, span, initial state and inputs."""

    name: str
    build: Callable[[], BondGraph]
    span: float
    x0: Mapping[str, float] = field(default_factory=dict)
    u: Mapping[str, object] = field(default_factory=dict)


Elements = list[tuple[Any, ...]]
"""``(name, kind)`` or ``(name, kind, fields)`` for :meth:`BondGraph.add`."""


def _graph(name: str, elements: Elements, bonds: list[tuple[str, str]]) -> BondGraph:
    bg = BondGraph(name)
    for element, kind, *fields in elements:
        bg.add(element, kind, **(fields[0] if fields else {}))
    for tail, head in bonds:
        bg.connect(tail, head)
    return bg


def cube_root_tank() -> BondGraph:
    """A tank whose level is the cube root of its volume, fed at a rate u, draining through an orifice."""
    return _graph("cube_root_tank", [
        ("Q", "Sf", {"input": "u"}), ("J", "0"),
        ("T", "C", {"law": "rg*(q/A)**(1/3)", "params": {"A": 2.0, "rg": 9.81}}),
        ("O", "R", {"conductance_law": "Cd*sqrt(e)", "params": {"Cd": 0.5}}),
    ], [("Q", "J"), ("J", "T"), ("J", "O")])


def orifice_tank() -> BondGraph:
    """A prismatic tank (pressure q/C) fed at a rate u, draining through an orifice f = Cd sqrt(e)."""
    return _graph("orifice_tank", [
        ("Q", "Sf", {"input": "u"}), ("J", "0"), ("T", "C", {"value": 2.0}),
        ("O", "R", {"conductance_law": "Cd*sqrt(e)", "params": {"Cd": 0.3}}),
    ], [("Q", "J"), ("J", "T"), ("J", "O")])


def pendulum(damping: float | None) -> Callable[[], BondGraph]:
    """A pendulum (inertia m l^2, gravity torque m g l sin(theta)), with viscous damping or without."""
    def build() -> BondGraph:
        elements: Elements = [
            ("J", "1"), ("M", "I", {"value": 1.0}),
            ("G", "C", {"law": "mgl*sin(q)", "params": {"mgl": 9.81}}),
        ]
        bonds = [("J", "M"), ("J", "G")]
        if damping is not None:
            elements.append(("B", "R", {"value": damping}))
            bonds.append(("J", "B"))
        return _graph("pendulum" if damping is None else "damped_pendulum", elements, bonds)
    return build


def duffing() -> BondGraph:
    """A forced Duffing oscillator: x'' + 0.2 x' - x + x^3 = 0.3 cos(1.2 t) (a double well)."""
    return _graph("duffing", [
        ("F", "Se", {"input": "u"}), ("J", "1"), ("M", "I", {"value": 1.0}),
        ("K", "C", {"law": "-q + q**3"}), ("B", "R", {"value": 0.2}),
    ], [("F", "J"), ("J", "M"), ("J", "K"), ("J", "B")])


def van_der_pol(mu: float) -> Callable[[], BondGraph]:
    """Van der Pol's oscillator as a circuit: L = C = 1 and a resistor e = mu (f^3/3 - f)."""
    def build() -> BondGraph:
        return _graph(f"van_der_pol_{mu:g}", [
            ("J", "1"), ("L", "I", {"value": 1.0}), ("C", "C", {"value": 1.0}),
            ("N", "R", {"law": "mu*(f**3/3 - f)", "params": {"mu": mu}}),
        ], [("J", "L"), ("J", "C"), ("J", "N")])
    return build


def cubic_chain() -> BondGraph:
    from benchmarks.models import cubic_chain as chain

    return chain(6)


def cascade() -> BondGraph:
    """Three vessels in a row, joined by nonlinear restrictions f = k (e + e^3) with k = 1e4, 1e2 and 1.

    The first vessel starts full; the rates of the three exchanges span four decades.
    """
    elements: Elements = []
    bonds: list[tuple[str, str]] = []
    for i in range(1, 4):
        elements += [(f"N{i}", "0"), (f"V{i}", "C", {"value": 1.0})]
        bonds.append((f"N{i}", f"V{i}"))
    for i, k in enumerate((1e4, 1e2), start=1):
        elements += [(f"K{i}", "1"), (f"R{i}", "R", {"conductance_law": "k*(e + e**3)", "params": {"k": k}})]
        bonds += [(f"N{i}", f"K{i}"), (f"K{i}", f"N{i + 1}"), (f"K{i}", f"R{i}")]
    elements.append(("R3", "R", {"conductance_law": "k*(e + e**3)", "params": {"k": 1.0}}))
    bonds.append(("N3", "R3"))
    return _graph("cascade", elements, bonds)


def nonlinear_rlc() -> BondGraph:
    """A series RLC with a hardening capacitor, a saturating inductor and a cubic resistor, driven by a sine."""
    return _graph("nonlinear_rlc", [
        ("V", "Se", {"input": "u"}), ("J", "1"),
        ("L", "I", {"law": "p/L0 + a*p**3", "params": {"L0": 0.5, "a": 2.0}}),
        ("C", "C", {"law": "q/C0 + b*q**3", "params": {"C0": 0.1, "b": 5.0}}),
        ("R", "R", {"law": "R0*f + c*f**3", "params": {"R0": 0.5, "c": 0.1}}),
    ], [("V", "J"), ("J", "L"), ("J", "C"), ("J", "R")])


def junction_rc() -> BondGraph:
    """A capacitor charged through a resistor and clamped by an exponential (Shockley) junction."""
    return _graph("junction_rc", [
        ("V", "Se", {"input": "u"}), ("S", "1"), ("Rs", "R", {"value": 1.0}), ("N", "0"),
        ("C", "C", {"value": 1.0}),
        ("D", "R", {"conductance_law": "Is*(exp(e/Vt) - 1)", "params": {"Is": 1e-6, "Vt": 0.05}}),
    ], [("V", "S"), ("S", "Rs"), ("S", "N"), ("N", "C"), ("N", "D")])


FEED = 0.1 * 0.5 * math.sqrt(9.81 / 2.0 ** (1 / 3))

CASES: tuple[Case, ...] = (
    Case("cube-root tank settling low (grows stiff)", cube_root_tank, 20.0, {"T.q": 1.0}, {"u": FEED}),
    Case("cube-root tank settling higher", cube_root_tank, 20.0, {"T.q": 1.0}, {"u": 3 * FEED}),
    Case("orifice tank filling and draining", orifice_tank, 50.0, {"T.q": 4.0}, {"u": "0.2 + 0.1*sin(t)"}),
    Case("pendulum released at 170 deg (no loss)", pendulum(None), 20.0, {"G.q": 170 * math.pi / 180}),
    Case("damped pendulum", pendulum(0.3), 20.0, {"G.q": 3.0}),
    Case("forced Duffing oscillator", duffing, 50.0, {"K.q": 1.0}, {"u": "0.3*cos(1.2*t)"}),
    Case("Van der Pol, mu = 5", van_der_pol(5.0), 30.0, {"C.q": 2.0}),
    Case("Van der Pol, mu = 200 (stiff on its slow branches)", van_der_pol(200.0), 400.0, {"C.q": 2.0}),
    Case("cubic-spring chain, 6 storages, unit step", cubic_chain, 20.0, {}, {}),
    Case("stiff cascade of three vessels", cascade, 10.0, {"V1.q": 1.0}),
    Case("nonlinear RLC driven by a sine", nonlinear_rlc, 20.0, {}, {"u": "sin(3*t)"}),
    Case("RC clamped by an exponential junction", junction_rc, 10.0, {}, {"u": "2*sin(t)"}),
)


# -- measuring ------------------------------------------------------------------------------------
class _TooMuchError(Exception):
    """A solver needed more evaluations than it is allowed."""


def _inputs(eqs: Any, case: Case) -> dict[str, Any]:
    return dict(case.u) if case.u else {name: 1.0 for name in eqs.inputs}


def _problem(eqs: Any, case: Case) -> tuple[Callable[..., np.ndarray], Callable[..., Any], np.ndarray]:
    """The model's right-hand side and Jacobian as functions of ``(t, x)``, and the initial state."""
    from bondgraph.numeric.core import unchecked
    from bondgraph.simulation.signals import input_function
    from bondgraph.simulation.solvers import initial_state

    model = unchecked(eqs.numeric())
    inputs = input_function(eqs.inputs, _inputs(eqs, case), eqs.model.name)
    rhs, jacobian = model.rhs, model.jacobian
    return (lambda t, x: rhs(t, x, inputs(t))), (lambda t, x: jacobian(t, x, inputs(t))), \
        initial_state(eqs.states, case.x0, eqs.model.name)


def _solve(fun: Callable[..., np.ndarray], jac: Callable[..., Any], x0: np.ndarray, span: float, method: str,
           rtol: float, atol: Any, times: np.ndarray, most: float = MAX_EVALUATIONS) -> np.ndarray | None:
    """The states at ``times`` by ``method``, or None if it fails; _TooMuchError past ``most`` evaluations."""
    from scipy.integrate import solve_ivp

    calls = 0

    def counted(t: float, x: np.ndarray) -> np.ndarray:
        nonlocal calls
        calls += 1
        if calls > most:
            raise _TooMuchError
        return fun(t, x)

    options: dict[str, Any] = {"jac": jac} if method in ("Radau", "BDF", "LSODA") else {}
    try:
        with np.errstate(all="ignore"):
            solution = solve_ivp(counted, (0.0, span), x0, method=method, rtol=rtol, atol=atol, t_eval=times,
                                 **options)
    except _TooMuchError:
        raise
    except (ValueError, ArithmeticError):
        return None
    if not solution.success or solution.y.shape[1] != times.size or not np.all(np.isfinite(solution.y)):
        return None
    return np.asarray(solution.y)


def _error(x: np.ndarray, reference: np.ndarray) -> float:
    """The largest deviation of a state over the grid, over that state's largest size."""
    size = np.maximum(np.max(np.abs(reference), axis=1), 1e-300)
    return float(np.max(np.max(np.abs(x - reference), axis=1) / size))


def _best_time(action: Callable[[], Any], repeats: int) -> tuple[float, float]:
    """The wall and CPU seconds of the run of ``action`` with the least wall time, of ``repeats``."""
    best = (math.inf, math.inf)
    for _ in range(repeats):
        wall, cpu = time.perf_counter(), time.process_time()
        action()
        best = min(best, (time.perf_counter() - wall, time.process_time() - cpu))
    return best


def measure(case: Case, repeats: int = 3) -> dict[str, Any]:
    """The default's method, time and error, and each scipy method's loosest rtol at that error and its time."""
    eqs = derive_equations(case.build())
    times = np.linspace(0.0, case.span, POINTS)
    u = _inputs(eqs, case)
    fun, jac, x0 = _problem(eqs, case)
    try:
        reference: np.ndarray | None = _solve(fun, jac, x0, case.span, "DOP853", 1e-12, 1e-16, times, most=1_000_000)
    except _TooMuchError:
        reference = None
    source = "DOP853"
    if reference is None:
        reference, source = _solve(fun, jac, x0, case.span, "Radau", 1e-12, 1e-16, times, most=math.inf), "Radau"
    assert reference is not None, f"{case.name}: no reference"

    def default() -> Any:
        return simulate(eqs, case.span, x0=dict(case.x0), u=u, t_eval=times)

    result = default()  # untimed: compiles the model
    error = _error(np.asarray(result.x), reference)
    out: dict[str, Any] = {
        "case": case.name, "states": len(eqs.states), "method": result.method, "reason": result.method_reason,
        "nfev": result.stats.get("nfev"), "error": error, "reference": source,
        "methods": {},
    }
    out["default_s"], out["default_cpu"] = _best_time(default, repeats)
    size = np.max(np.abs(reference), axis=1)
    for method in METHODS:
        for rtol in TOLERANCES:
            atol = 1e-3 * rtol * np.maximum(size, 1e-12)
            try:
                x = _solve(fun, jac, x0, case.span, method, rtol, atol, times)
            except _TooMuchError:  # a tighter tolerance needs more
                break
            if x is None:
                continue
            found = _error(x, reference)
            if found <= error:
                def again(m: str = method, r: float = rtol, a: np.ndarray = atol) -> Any:
                    return _solve(fun, jac, x0, case.span, m, r, a, times)

                seconds, cpu = _best_time(again, repeats)
                out["methods"][method] = {"rtol": rtol, "error": found, "seconds": seconds, "cpu": cpu}
                break
    fastest = min(out["methods"].items(), key=lambda item: item[1]["seconds"], default=None)
    out["fastest"] = None if fastest is None else fastest[0]
    out["fastest_s"] = None if fastest is None else fastest[1]["seconds"]
    out["fastest_cpu"] = None if fastest is None else fastest[1]["cpu"]
    out["ratio"] = None if fastest is None else out["default_s"] / fastest[1]["seconds"]
    return out


def markdown(rows: list[dict[str, Any]]) -> str:
    """The table of RESULTS.md."""
    lines = ["| model | default method | its error | default wall | fastest scipy (rtol) | its wall | ratio |",
             "|---|---|---|---|---|---|---|"]
    for row in rows:
        fastest = row["fastest"]
        chosen = f"{fastest} ({row['methods'][fastest]['rtol']:.0e})" if fastest else "none reached it"
        method = row["method"] + (" (switched from RK45)" if row["reason"].startswith("switched") else "")
        ratio = f"{row['ratio']:.2f}x" if row["ratio"] is not None else "-"
        fastest_s = f"{row['fastest_s'] * 1e3:.1f} ms" if row["fastest_s"] is not None else "-"
        lines.append(f"| {row['case']} | {method} | {row['error']:.1e} | {row['default_s'] * 1e3:.1f} ms | "
                     f"{chosen} | {fastest_s} | {ratio} |")
    return "\n".join(lines)


def worker(repeats: int) -> None:
    """Inside ``benchmarks/run.py``: each model's default and fastest times, as ``<k>.default`` and ``<k>.fastest``."""
    from benchmarks.common import emit

    for k, case in enumerate(CASES, start=1):
        row = measure(case, max(1, repeats))
        emit(f"{k}.default", row["default_s"], row["default_cpu"], method=row["method"])
        if row["fastest"] is not None:
            emit(f"{k}.fastest", row["fastest_s"], row["fastest_cpu"], method=row["fastest"],
                 rtol=row["methods"][row["fastest"]]["rtol"])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=3, help="best of this many runs of each timing")
    args = parser.parse_args(argv)
    rows = []
    for case in CASES:
        row = measure(case, args.repeats)
        rows.append(row)
        print(f"{case.name}: {row['method']} {row['default_s'] * 1e3:.1f} ms, error {row['error']:.1e}; "
              f"fastest {row['fastest']} {row['fastest_s'] and row['fastest_s'] * 1e3:.1f} ms; "
              f"ratio {row['ratio']}", file=sys.stderr, flush=True)
    print(markdown(rows))
    worst = max((row["ratio"] for row in rows if row["ratio"] is not None), default=math.inf)
    print(f"\nworst ratio {worst:.2f}x (target <= {LIMIT:g}x)")
    return 0 if worst <= LIMIT else 1


if __name__ == "__main__":
    raise SystemExit(main())
