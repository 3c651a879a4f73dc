"""Fuzzed model files: the loader only ever loads or raises ModelFileError with a place.

The mutations (deleted keys, wrong types, swapped and retargeted bonds,
duplicated items and lines, changed kinds, huge numbers, truncation, unicode
and control characters, re-indentation, random bytes) live in
``scripts/fuzz_loader.py``, which runs the same check for as many cases as
asked; here a fixed seed and a bounded number of cases.
"""

from __future__ import annotations

import random
from pathlib import Path

import pytest
import yaml
from helpers import module_from_file

from bondgraph import ModelFileError, load, loads

ROOT = Path(__file__).resolve().parent.parent
MODELS = sorted((ROOT / "models").glob("*.yaml"))
CASES_PER_MODEL = 30


FUZZ = module_from_file(ROOT / "scripts" / "fuzz_loader.py", "fuzz_loader", register=True)


@pytest.mark.parametrize("path", MODELS, ids=[p.stem for p in MODELS])
def test_mutated_models_load_or_fail_with_a_place(path: Path) -> None:
    text = path.read_text(encoding="utf-8")
    rng = random.Random(f"{path.name}-1")  # a fixed seed for each file
    outcomes = {"loaded": 0, "refused": 0, "finding": 0}
    findings = []
    for _ in range(CASES_PER_MODEL):
        case = FUZZ.make_case(path.name, text, rng)
        result, finding = FUZZ.check(case)
        outcomes[result] += 1
        if finding is not None:
            findings.append(f"{finding.case.mutation}: {finding.problem}")
    assert not findings, "\n".join(findings)
    assert outcomes["refused"] > 0  # the mutations do hit the checks


@pytest.mark.parametrize("path", MODELS, ids=[p.stem for p in MODELS])
def test_every_truncation_of_a_model_loads_or_fails_with_a_place(path: Path) -> None:
    text = path.read_text(encoding="utf-8")
    for cut in range(0, len(text), max(1, len(text) // 40)):
        case = FUZZ.Case(path.name, f"truncated at {cut}", text[:cut])
        finding = FUZZ.check(case)[1]
        assert finding is None, (cut, finding.problem if finding else None)


def test_each_mutation_kind_is_exercised() -> None:
    rng = random.Random(5)
    text = MODELS[0].read_text(encoding="utf-8")
    for mutate in FUZZ.DATA_MUTATIONS:
        data = yaml.safe_load(text)
        mutate(data, rng)
        finding = FUZZ.check(FUZZ.Case("x", mutate.__name__, yaml.safe_dump(data)))[1]
        assert finding is None, finding
    for mutate_text in FUZZ.TEXT_MUTATIONS:
        mutated, _ = mutate_text(text, rng)
        assert FUZZ.check(FUZZ.Case("x", mutate_text.__name__, mutated))[1] is None
    raw, _ = FUZZ.random_bytes(text, rng)
    assert FUZZ.check(FUZZ.Case("x", "bytes", raw))[1] is None


def test_random_bytes_in_a_file_name_the_file_and_line(tmp_path: Path) -> None:
    target = tmp_path / "garbled.yaml"
    target.write_bytes(MODELS[0].read_bytes().replace(b"elements:", b"elements:\xff\xfe", 1))
    with pytest.raises(ModelFileError) as caught:
        load(target)
    line = MODELS[0].read_text(encoding="utf-8").split("elements:")[0].count("\n") + 1
    assert str(caught.value).startswith(f"{target} line {line}: expected UTF-8")


def test_swapped_bond_ends_give_a_graph_or_a_placed_error() -> None:
    text = (ROOT / "models" / "dc_motor.yaml").read_text(encoding="utf-8")
    swapped = text.replace("  - [GY1, Jm]", "  - [Jm, GY1]")
    with pytest.raises(ModelFileError) as caught:
        loads(swapped, path="dc.yaml")
    assert "element 'GY1'" in str(caught.value) and "one bond in and one bond out" in str(caught.value)
    assert str(caught.value).startswith("dc.yaml line ")


@pytest.mark.slow
def test_the_script_runs_from_the_command_line(capsys: pytest.CaptureFixture[str]) -> None:
    status = FUZZ.main(["40", "--seed", "3"])
    out = capsys.readouterr().out
    assert status == 0, out
    assert "40 cases" in out and "0 findings" in out
