"""The same file gives byte-identical equations and LaTeX, in any process.

Python randomises the hash of strings in every process (PYTHONHASHSEED);
anything that iterates over a set or a dict built from hashes could change
the order of terms, states or messages from one run to the next. Three
processes with different hash seeds must print exactly the same thing.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
import sympy

from bondgraph import assign_causality, derive_equations, load, loads

ROOT = Path(__file__).resolve().parent.parent
MODELS = ("tilt_mechanism_paper.yaml", "quarter_car.yaml", "tilt_mechanism_rigid.yaml")
SEEDS = ("0", "1", "12345")

SCRIPT = textwrap.dedent(
    """
    import sys
    import sympy
    from bondgraph import ModelFileError, assign_causality, derive_equations, load, loads

    for path in sys.argv[1:]:
        bg = load(path)
        print("==", path)
        print(assign_causality(bg).summary())
        for coordinates in ("energy", "coenergy"):
            eqs = derive_equations(bg, coordinates=coordinates)
            print(eqs.states, eqs.inputs, eqs.outputs)
            print(sympy.srepr(eqs.rhs))
            print(sympy.srepr(eqs.output_rhs))
            print([(sympy.srepr(k), v) for k, v in eqs.parameters.items()])
            print(eqs.report())
            print(eqs.latex())
            print(eqs.linearize().A.tolist())
    try:
        loads("elements: [{name: A, type: Q}, {name: A, type: R}, {name: B, type: C, law: 'x +* 2'}]\\n"
              "bonds: [[A, Z], [Y, A]]\\n", path="bad.yaml")
    except ModelFileError as error:
        print(error)
    """
)


def start(seed: str) -> subprocess.Popen[str]:
    """A process that prints everything derived from the models, with this hash seed."""
    env = {**os.environ, "PYTHONHASHSEED": seed, "PYTHONPATH": str(ROOT)}
    paths = [str(ROOT / "models" / name) for name in MODELS]
    return subprocess.Popen(
        [sys.executable, "-c", SCRIPT, *paths], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )


@pytest.mark.slow
@pytest.mark.slow
def test_equations_and_latex_are_identical_across_hash_seeds() -> None:
    processes = {seed: start(seed) for seed in SEEDS}  # all three at once
    outputs = {}
    for seed, process in processes.items():
        out, err = process.communicate(timeout=300)
        assert process.returncode == 0, err
        outputs[seed] = out
    first = outputs[SEEDS[0]]
    assert "tilt_mechanism_paper" in first and "quarter_car" in first and "problems in the model file" in first
    for seed in SEEDS[1:]:
        assert outputs[seed] == first, f"PYTHONHASHSEED={seed} printed something else"


def test_the_same_file_twice_in_one_process_gives_the_same_equations() -> None:
    path = ROOT / "models" / "tilt_mechanism_paper.yaml"
    first, second = derive_equations(load(path)), derive_equations(load(path))
    assert sympy.srepr(first.rhs) == sympy.srepr(second.rhs)
    assert first.latex() == second.latex()
    assert first.states == second.states == ("I2.p", "I8.p", "I15.p")


def test_causality_does_not_depend_on_anything_but_the_file() -> None:
    text = (ROOT / "models" / "quarter_car.yaml").read_text(encoding="utf-8")
    results = {tuple(sorted(assign_causality(loads(text)).effort_setter.items())) for _ in range(3)}
    assert len(results) == 1
