"""One damped Newton, one table of constants: the numeric model, the exported C and Python code read it."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np
import pytest
from helpers import module_from_file

import bondgraph as bgt
from bondgraph.errors import AlgebraicLoopError, BondGraphError
from bondgraph.numeric import loops


def cubic_loop() -> bgt.StateEquations:
    """q/C = R1 i + a i^3 around a loop of a linear and a cubic resistor: one nonlinear unknown, Rn.f."""
    bg = bgt.BondGraph("cubic_loop")
    bg.add("E", "Se", input="E").add("J1", "1").add("L1", "I", value=0.5).add("J0", "0")
    bg.add("C1", "C", value=1.0).add("J2", "1").add("R1", "R", value=1.0)
    bg.add("Rn", "R", law="a*f**3", params={"a": 1.0})
    for tail, head in [("E", "J1"), ("J1", "L1"), ("J1", "J0"), ("J0", "C1"), ("J0", "J2"), ("J2", "R1"),
                       ("J2", "Rn")]:
        bg.connect(tail, head)
    eqs = bgt.derive_equations(bg, outputs=["Rn.f"])
    assert eqs.algebraic, "the model must keep its implicit loop"
    return eqs


EQS = cubic_loop()

#: Each constant and where the templates write it, as a pattern whose group is the number.
PYTHON = {
    "max_iterations": r"for _ in range\((\S+)\):\n\s+if not math.isfinite\(norm\)",
    "cuts": r"for _ in range\((\S+)\):\n\s+trial = ",
    "floor": r"max\(norm, (\S+)\)",
    "decrease": r"\(1\.0 - (\S+) \* scale\)",
    "backtrack": r"scale \*= (\S+)\n",
    "residual": r"return z if norm <= (\S+) else None",
    "step": r"<= (\S+) \* \(1\.0 \+ numpy\.linalg\.norm\(z\)\)",
    "bracket_width": r"width = (\S+)\n",
    "bracket_widenings": r"for _ in range\((\S+)\):\n\s+if width > ",
    "bracket_widest": r"if width > (\S+):",
    "bracket_growth": r"width \*= (\S+)\n",
    "bisections": r"for _ in range\((\S+)\):\n\s+middle = ",
}
C = {
    "max_iterations": r"iteration < (\S+);",
    "cuts": r"cut < (\S+);",
    "floor": r"fmax\(norm, (\S+)\)",
    "decrease": r"\(1\.0 - (\S+) \* scale\)",
    "backtrack": r"scale \*= (\S+);",
    "residual": r"return norm <= (\S+) \?",
    "step": r"<= (\S+) \* \(1\.0 \+ sqrt\(size\)\)",
    "bracket_width": r"double width = (\S+);",
    "bracket_widenings": r"widening < (\S+) &&",
    "bracket_widest": r"width <= (\S+);",
    "bracket_growth": r"width \*= (\S+)\)",
    "bisections": r"i < (\S+); \+\+i\) \{\n\s+double middle",
}


def written(text: str, patterns: dict[str, str]) -> dict[str, float]:
    found = {}
    for name, pattern in patterns.items():
        matches = re.findall(pattern, text)
        assert len(matches) == 1, f"{name}: {matches}"
        found[name] = float(matches[0])
    return found


def table(constants: loops.NewtonConstants) -> dict[str, float]:
    return {name: float(getattr(constants, name)) for name in PYTHON}


def exported(tmp_path: Path, suffix: str) -> str:
    (path,) = [p for p in bgt.export_code(EQS, tmp_path / f"model{suffix}") if p.suffix == suffix]
    return path.read_text()


def test_every_constant_of_the_exported_newton_is_in_the_table() -> None:
    assert set(PYTHON) == set(C) == {f.name for f in dataclasses.fields(loops.NewtonConstants)} - {"imaginary"}


def test_the_exported_python_and_c_write_the_numbers_of_the_table(tmp_path: Path) -> None:
    assert written(exported(tmp_path, ".py"), PYTHON) == table(loops.NEWTON)
    assert written(exported(tmp_path, ".c"), C) == table(loops.NEWTON)


def test_a_change_of_the_table_changes_all_three(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    changed = loops.NewtonConstants(
        max_iterations=0, cuts=17, backtrack=0.25, decrease=3e-4, floor=1e-290, residual=2e-11, step=5e-13,
        bracket_width=3.0, bracket_growth=4.0, bracket_widenings=0, bracket_widest=1e100, bisections=999,
    )
    monkeypatch.setattr(loops, "NEWTON", changed)
    assert written(exported(tmp_path, ".py"), PYTHON) == table(changed)
    assert written(exported(tmp_path, ".c"), C) == table(changed)
    # No iteration and no bracket: the loop cannot be solved, by the engine nor by the exported module.
    with pytest.raises(AlgebraicLoopError):
        EQS.numeric().rhs(0.0, np.array([0.0, 2.0]), np.array([0.0]))
    module = module_from_file(tmp_path / "model.py", "cubic_loop_changed")
    with pytest.raises(module.LoopError):
        module.solve_loops(0.0, [0.0, 2.0])
    spring = bgt.derive_equations(bgt.load_model("nonlinear_spring"))
    with pytest.raises(BondGraphError, match="did not converge in 0 Newton iterations"):
        bgt.simulate(spring, 0.1, u={"F": 0.0}, method="midpoint", x0=[0.1] * len(spring.states), progress=False)


@pytest.mark.parametrize("charge", [2.0, -0.5, 50.0, 1e4])
def test_the_engine_and_the_exported_module_find_the_same_loop_unknown(charge: float, tmp_path: Path) -> None:
    (path,) = bgt.export_code(EQS, tmp_path / "model.py")
    module = module_from_file(path, "cubic_loop_same")
    state = np.array([0.0, charge])
    exported_z = float(module.solve_loops(0.0, state, [0.0])[0])
    engine_z = float(EQS.numeric().output(0.0, state, np.array([0.0]))[0])
    # By hand: the current i of i + i^3 = q (one real root), by numpy's roots of the cubic.
    roots = np.roots([1.0, 0.0, 1.0, -charge])
    by_hand = float(roots[np.argmin(np.abs(roots.imag))].real)
    assert engine_z == pytest.approx(by_hand, rel=1e-12)
    assert exported_z == pytest.approx(engine_z, rel=1e-13, abs=1e-300)
