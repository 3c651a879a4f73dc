"""The camera tilt mechanism: a 2 s step simulation and the cost of one right-hand side call.

The model is ``models/tilt_mechanism_paper.yaml`` (the bond graph with two
gyrators r1, r2 in a loop, parameter values of the paper's Table II). In
co-energy variables ``x = [f2, f8, f15]`` (motor current, motor speed, load
speed) its state equations are, written out by hand::

    df2/dt  = -(R3/I2) f2 + ((r2 - r1)/I2) f8 + E/I2
    df8/dt  = -((r2 - r1)/I8) f2 - ((R9 + m1^2 R12)/I8) f8 + (m1 R12/(I8 m2)) f15
    df15/dt = (m1 R12/(m2 I15)) f8 - ((R12 + m2^2 R16)/(m2^2 I15)) f15

that is ``dx/dt = A x + B u`` with ``B = [1/I2, 0, 0]``. This script checks
that the engine derives the same A and B (entry by entry), then times

* a 2 s simulation of a 1 V step with ``bondgraph.simulate`` (default
  settings; also the exact linear response, and scipy ``solve_ivp`` on the
  lambdified and on the hand-written right-hand side);
* one call of the lambdified right-hand side ``eqs.numeric().rhs(t, x, u)``
  against one call of the hand-written numpy ``A @ x + B @ u``.

Targets: the step simulation <= 50 ms; lambdified / hand-written time per
call <= 2.

Usage (from the repository root)::

    python benchmarks/bench_tilt.py [--calls 20000] [--repeats 7]
"""

from __future__ import annotations

import argparse
import functools
import sys
import time
import timeit
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import numpy as np

from benchmarks.common import ROOT, Clock, Target, machine_report, table, targets_table

MODEL = ROOT / "models" / "tilt_mechanism_paper.yaml"
END = 2.0
STEP = 1.0  # volts

# Table II of the paper.
I2, R3, R1_GY, R2_GY = 9.35e-3, 17.0, 0.0436, -0.0436
I8, R9, M1, R12, M2, I15, R16 = 1.6e-6, 1.4e-6, 1.0, 0.002, 0.02778, 0.0056, 0.00305


def hand_matrices() -> tuple[np.ndarray, np.ndarray]:
    """A and B of equations (17)-(19), co-energy states [f2, f8, f15], input E."""
    a = np.array([
        [-R3 / I2, (R2_GY - R1_GY) / I2, 0.0],
        [-(R2_GY - R1_GY) / I8, -(R9 + M1**2 * R12) / I8, M1 * R12 / (I8 * M2)],
        [0.0, M1 * R12 / (M2 * I15), -(R12 + M2**2 * R16) / (M2**2 * I15)],
    ])
    b = np.array([[1.0 / I2], [0.0], [0.0]])
    return a, b


def hand_rhs_function() -> Callable[[float, np.ndarray, np.ndarray], np.ndarray]:
    """``rhs(t, x, u) = A x + B u``, written by hand with numpy."""
    a, b = hand_matrices()

    def rhs(t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        return a @ x + b @ u

    return rhs


def simulate_function() -> Callable[..., Any] | None:
    """``bondgraph.simulate`` if the package has it (function or module), else None."""
    import bondgraph

    found = getattr(bondgraph, "simulate", None)
    if found is not None and not callable(found):
        found = getattr(found, "simulate", None)
    if found is None:
        try:
            from bondgraph.simulation import simulate as found
        except ImportError:
            return None
    return found


CPU_TIMES: dict[str, float] = {}
"""CPU seconds (``process_time``) of the fastest run of each timed action, by label."""


def best_time(action: Callable[[], Any], repeats: int, label: str = "") -> tuple[float, Any]:
    """The fastest of ``repeats`` runs of ``action`` (wall seconds) and its last result.

    The CPU time of the fastest run is kept in :data:`CPU_TIMES` under ``label``.
    """
    best, value = float("inf"), None
    for _ in range(repeats):
        clock = Clock()
        value = action()
        wall, cpu = clock.read()
        if wall < best:
            best = wall
            CPU_TIMES[label] = cpu
    return best, value


def per_call(function: Callable[[float, np.ndarray, np.ndarray], np.ndarray], x: np.ndarray, u: np.ndarray,
             calls: int, repeats: int, timer: Callable[[], float] = time.perf_counter) -> float:
    """Seconds per call of ``function(0.0, x, u)``, best of ``repeats`` loops of ``calls``."""
    loops = timeit.repeat(lambda: function(0.0, x, u), number=calls, repeat=repeats, timer=timer)
    return min(loops) / calls


RHS_STATE = (0.1, 20.0, 0.5)
"""Where one right-hand side call is timed: motor current, motor speed, load speed."""


def rhs_call_times(rhs: Callable[[float, np.ndarray, np.ndarray], np.ndarray], calls: int,
                   repeats: int) -> dict[str, tuple[float, float]]:
    """Seconds per call of ``rhs`` and of the hand-written right-hand side, by clock.

    Both are called at :data:`RHS_STATE` with the step input; the result maps
    ``"wall"`` and ``"cpu"`` to ``(rhs seconds per call, hand-written seconds per call)``.
    """
    hand = hand_rhs_function()
    x, u = np.array(RHS_STATE), np.array([STEP])
    np.testing.assert_allclose(rhs(0.0, x, u), hand(0.0, x, u), rtol=1e-9)
    times: dict[str, tuple[float, float]] = {}
    for clock, timer in (("wall", time.perf_counter), ("cpu", time.process_time)):
        times[clock] = (per_call(rhs, x, u, calls, repeats, timer), per_call(hand, x, u, calls, repeats, timer))
    return times


def check_against_hand(eqs: Any) -> float:
    """Largest relative difference between the engine's A, B and the hand-written ones."""
    system = eqs.linearize()
    a, b = hand_matrices()
    if system.states != ("I2.f", "I8.f", "I15.f") or system.inputs != ("E",):
        raise SystemExit(
            f"expected states I2.f, I8.f, I15.f and input E; found {system.states}, {system.inputs}"
        )
    scale = max(np.max(np.abs(a)), 1.0)
    worst = max(float(np.max(np.abs(system.A - a))) / scale, float(np.max(np.abs(system.B - b))) / np.max(b))
    if worst > 1e-9:
        raise SystemExit(f"the engine's A, B differ from equations (17)-(19) by {worst:.3g} (relative)")
    return worst


def simulation_rows(eqs_co: Any, eqs_energy: Any, repeats: int) -> list[tuple[str, float, str]]:
    """(what, seconds, note) for each way of simulating the 2 s step."""
    rows: list[tuple[str, float, str]] = []
    simulate = simulate_function()
    if simulate is not None:
        for label, eqs in (("co-energy", eqs_co), ("energy", eqs_energy)):
            what = f"bondgraph simulate, defaults, {label} states"
            seconds, result = best_time(functools.partial(simulate, eqs, END, u={"E": STEP}), repeats, what)
            rows.append((what, seconds,
                         f"method {result.method}; {len(result.t)} points; includes lambdify"))
        what = "bondgraph simulate, method='control' (exact linear)"
        exact = functools.partial(simulate, eqs_co, END, u={"E": STEP}, method="control")
        seconds, result = best_time(exact, repeats, what)
        rows.append((what, seconds,
                     f"{len(result.t)} points; includes linearize"))
    what = "eqs.numeric() (lambdify rhs, output, Jacobian)"
    seconds, model = best_time(eqs_co.numeric, repeats, what)
    rows.append((what, seconds, "co-energy"))
    u = np.array([STEP])
    a, _ = hand_matrices()
    hand = hand_rhs_function()
    sources: list[tuple[str, RightHandSide, Callable[[float, np.ndarray], np.ndarray]]] = [
        ("lambdified", model.rhs, lambda t, x: model.jacobian(t, x, u)),
        ("hand-written", hand, lambda t, x: a),
    ]
    for label, rhs, jac in sources:
        for method in ("RK45", "Radau", "LSODA"):
            what = f"solve_ivp {method}, {label} rhs (rtol 1e-6)"
            seconds, solution = best_time(_solver(rhs, jac, method, u), repeats, what)
            rows.append((what, seconds,
                         f"{solution.nfev} rhs calls, {len(solution.t)} steps"))
    return rows


RightHandSide = Callable[[float, np.ndarray, np.ndarray], np.ndarray]


def _solver(rhs: RightHandSide, jac: Callable[[float, np.ndarray], np.ndarray], method: str,
            u: np.ndarray) -> Callable[[], Any]:
    """A call of solve_ivp over the 2 s step from rest (the Jacobian for implicit methods)."""
    from scipy.integrate import solve_ivp

    options: dict[str, Any] = {"jac": jac} if method != "RK45" else {}

    def run() -> Any:
        return solve_ivp(lambda t, x: rhs(t, x, u), (0.0, END), np.zeros(3), method=method,
                         rtol=1e-6, atol=1e-9, **options)

    return run


def final_value_check(eqs_co: Any) -> str:
    """The load speed after 2 s against the steady state -A^-1 B u (the slowest pole is -70/s)."""
    simulate = simulate_function()
    a, b = hand_matrices()
    steady = float((-np.linalg.solve(a, b) * STEP)[2, 0])
    if simulate is None:
        return f"steady-state load speed {steady:.6g} rad/s (no bondgraph.simulate to compare)"
    found = float(simulate(eqs_co, END, u={"E": STEP})["I15.f"][-1])
    return f"load speed at t = 2 s: {found:.9g} rad/s; steady state -A^-1 B u: {steady:.9g} rad/s"


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--calls", type=int, default=20_000, help="right-hand side calls per timing loop")
    parser.add_argument("--repeats", type=int, default=7, help="repeats; the best is kept")
    args = parser.parse_args(argv)
    print(machine_report(), flush=True)

    start = time.perf_counter()
    import bondgraph

    imported = time.perf_counter() - start
    bg = bondgraph.load(MODEL)
    derive_co, eqs_co = best_time(
        lambda: bondgraph.derive_equations(bg, coordinates="coenergy"), args.repeats
    )
    derive_energy, eqs_energy = best_time(lambda: bondgraph.derive_equations(bg), args.repeats)
    worst = check_against_hand(eqs_co)
    print(f"\nimport bondgraph {imported:.3f} s (in this process); derive_equations: co-energy "
          f"{derive_co * 1e3:.1f} ms, energy {derive_energy * 1e3:.1f} ms")
    print(f"engine A, B = equations (17)-(19) by hand: largest relative difference {worst:.2e}")
    simulate_step_warm = simulate_function()
    if simulate_step_warm is not None:  # first calls import scipy/control and fill caches
        simulate_step_warm(eqs_co, 0.01, u={"E": STEP})
        simulate_step_warm(eqs_co, 0.01, u={"E": STEP}, method="control")

    rows = simulation_rows(eqs_co, eqs_energy, args.repeats)
    print(f"\n## 2 s step of {STEP:g} V: best of {args.repeats}\n")
    shown = [[w, f"{s * 1e3:.2f}", f"{CPU_TIMES.get(w, float('nan')) * 1e3:.2f}", n] for w, s, n in rows]
    print(table(["what", "wall ms", "cpu ms", "note"], shown))
    print("\n" + final_value_check(eqs_co))

    per = rhs_call_times(eqs_co.numeric().rhs, args.calls, args.repeats)
    print(f"\n## one right-hand side call: best of {args.repeats} loops of {args.calls}\n")
    print(table(["right-hand side", "wall us per call", "cpu us per call"],
                [["eqs.numeric().rhs(t, x, u) (lambdified)", *(f"{per[c][0] * 1e6:.2f}" for c in per)],
                 ["hand-written A @ x + B @ u", *(f"{per[c][1] * 1e6:.2f}" for c in per)],
                 ["ratio", *(f"{per[c][0] / per[c][1]:.2f}" for c in per)]]))

    what = "bondgraph simulate, defaults, co-energy states"
    user_call = next((s for w, s, _ in rows if w == what), None)
    targets = [
        Target("tilt 2 s step with bondgraph.simulate (defaults), wall", 50.0,
               None if user_call is None else user_call * 1e3, "ms"),
        Target("tilt 2 s step with bondgraph.simulate (defaults), cpu", 50.0,
               CPU_TIMES[what] * 1e3 if what in CPU_TIMES else None, "ms"),
        Target("lambdified rhs / hand-written rhs, per call, wall", 2.0, per["wall"][0] / per["wall"][1], ""),
        Target("lambdified rhs / hand-written rhs, per call, cpu", 2.0, per["cpu"][0] / per["cpu"][1], ""),
    ]
    print("\n## targets\n")
    print(targets_table(targets))
    return 0


if __name__ == "__main__":
    sys.exit(main())
