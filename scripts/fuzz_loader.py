"""Fuzz the model-file loader with mutated copies of the example models.

Every mutated text must either load, giving a structurally valid bond graph,
or raise ModelFileError whose every problem names the file and a line; any
other exception, or a message without a place, is a finding.

Usage::

    python scripts/fuzz_loader.py [N] [--seed S] [--models DIR] [--show K]

runs N cases (default 2000) spread over the ``*.yaml`` files of DIR
(default: the ``models`` folder next to this script's folder), prints one
line per finding (at most K of them, default 20) and a summary, and exits
with status 1 if there was any finding.
"""

from __future__ import annotations

import argparse
import random
import re
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from bondgraph import ModelFileError, loads

ROOT = Path(__file__).resolve().parent.parent
WHERE = "fuzzed.yaml"
_PLACE = re.compile(rf"^{re.escape(WHERE)} line \d+: ")

_WEIRD_VALUES: tuple[Any, ...] = (
    None, True, False, 0, -1, 3.5, 1e308, -1e308, 10**400, float("inf"), float("nan"), "", " ",
    "x" * 300, "Ω≈ç√∫", "\u202e\u0000", "1/0", "__import__('os')", "R1", [], [1, [2, [3]]],
    {}, {"a": {"b": 1}}, ["V", "J", "K"], "0", "1", 10**18,
)
_WEIRD_TEXT = (
    "\x00", "\x07", "\ufeff", "\ud800", "\u202e", "Ω", "💥", "\t", "\r", "\n", "{", "}", "[", "]", ":", "- ",
    "&a ", "*a", "!!python/object:os.system ", "!!binary ", "? ", "|", ">", "'", '"', "#", "%YAML 1.1\n",
    "---\n", "...\n", "<<: ", "~", ".nan", "1e999", "9" * 500,
)


@dataclass(frozen=True)
class Case:
    """One fuzz case: the mutated text and how it was made."""

    source: str
    mutation: str
    text: str | bytes


@dataclass(frozen=True)
class Finding:
    """A case whose outcome breaks the loader's promise."""

    case: Case
    problem: str


# -- mutations of the parsed data --------------------------------------------------------
def _containers(data: Any) -> Iterator[Any]:
    stack = [data]
    while stack:
        item = stack.pop()
        if isinstance(item, (dict, list)):
            yield item
            stack.extend(item.values() if isinstance(item, dict) else item)


def _pick_container(data: Any, rng: random.Random, want: type | None = None) -> Any:
    found = [c for c in _containers(data) if (want is None or isinstance(c, want)) and c]
    return rng.choice(found) if found else None


def delete_key(data: Any, rng: random.Random) -> str:
    target = _pick_container(data, rng, dict)
    if target is None:
        return "nothing to delete"
    key = rng.choice(list(target))
    del target[key]
    return f"deleted key {key!r}"


def wrong_type(data: Any, rng: random.Random) -> str:
    target = _pick_container(data, rng)
    if target is None:
        return "nothing to change"
    key = rng.choice(list(target)) if isinstance(target, dict) else rng.randrange(len(target))
    value = rng.choice(_WEIRD_VALUES)
    target[key] = value
    return f"set {key!r} to {value!r:.40}"


def swap_bond_ends(data: Any, rng: random.Random) -> str:
    bonds = data.get("bonds") if isinstance(data, dict) else None
    if not isinstance(bonds, list) or not bonds:
        return "no bonds"
    i = rng.randrange(len(bonds))
    if isinstance(bonds[i], list):
        bonds[i] = list(reversed(bonds[i]))
    j = rng.randrange(len(bonds))
    bonds[i], bonds[j] = bonds[j], bonds[i]
    return f"reversed bond {i + 1}, swapped with bond {j + 1}"


def retarget_bond(data: Any, rng: random.Random) -> str:
    bonds = data.get("bonds") if isinstance(data, dict) else None
    elements = data.get("elements") if isinstance(data, dict) else None
    if not isinstance(bonds, list) or not bonds or not isinstance(elements, list) or not elements:
        return "no bonds"
    i = rng.randrange(len(bonds))
    element = rng.choice(elements)
    name = element.get("name") if isinstance(element, dict) else "X"
    if isinstance(bonds[i], list) and bonds[i]:
        bonds[i][rng.randrange(len(bonds[i]))] = name
    return f"bond {i + 1} now ends at {name!r}"


def duplicate_item(data: Any, rng: random.Random) -> str:
    target = _pick_container(data, rng, list)
    if target is None:
        return "no list"
    i = rng.randrange(len(target))
    target.insert(rng.randrange(len(target) + 1), target[i])
    return f"duplicated list item {i + 1}"


def change_kind(data: Any, rng: random.Random) -> str:
    elements = data.get("elements") if isinstance(data, dict) else None
    if not isinstance(elements, list) or not elements:
        return "no elements"
    element = rng.choice(elements)
    if isinstance(element, dict):
        element["type"] = rng.choice(["Se", "Sf", "C", "I", "R", "TF", "GY", "MTF", "0", "1", "De", "Df", 7, "Q"])
        return f"element {element.get('name')!r} is now a {element['type']!r}"
    return "element is not a mapping"


def huge_number(data: Any, rng: random.Random) -> str:
    target = _pick_container(data, rng, dict)
    if target is None:
        return "nothing to change"
    key = rng.choice(list(target))
    target[key] = rng.choice([10**rng.randrange(300, 4000), -(10**400), 1.7e308, 5e-324, 2**1023 * 1.9])
    return f"huge number at {key!r}"


DATA_MUTATIONS: Sequence[Callable[[Any, random.Random], str]] = (
    delete_key, wrong_type, swap_bond_ends, retarget_bond, duplicate_item, change_kind, huge_number,
)


# -- mutations of the text -----------------------------------------------------------------
def truncate(text: str, rng: random.Random) -> tuple[str, str]:
    cut = rng.randrange(len(text) + 1)
    return text[:cut], f"truncated at {cut}"


def duplicate_line(text: str, rng: random.Random) -> tuple[str, str]:
    if not text:
        return text, "nothing to change"
    lines = text.splitlines(keepends=True)
    i = rng.randrange(len(lines))
    lines.insert(i + 1, lines[i])
    return "".join(lines), f"duplicated line {i + 1}"


def delete_line(text: str, rng: random.Random) -> tuple[str, str]:
    if not text:
        return text, "nothing to change"
    lines = text.splitlines(keepends=True)
    i = rng.randrange(len(lines))
    del lines[i]
    return "".join(lines), f"deleted line {i + 1}"


def insert_text(text: str, rng: random.Random) -> tuple[str, str]:
    at = rng.randrange(len(text) + 1)
    piece = rng.choice(_WEIRD_TEXT)
    return text[:at] + piece + text[at:], f"inserted {piece[:12]!r} at {at}"


def flip_characters(text: str, rng: random.Random) -> tuple[str, str]:
    if not text:
        return text, "nothing to change"
    chars = list(text)
    for _ in range(rng.randint(1, 5)):
        i = rng.randrange(len(chars))
        chars[i] = chr(rng.choice([rng.randrange(32, 127), rng.randrange(0, 0x3000)]))
    return "".join(chars), "flipped characters"


def indent_shift(text: str, rng: random.Random) -> tuple[str, str]:
    if not text:
        return text, "nothing to change"
    lines = text.splitlines(keepends=True)
    i = rng.randrange(len(lines))
    lines[i] = " " * rng.randint(1, 7) + lines[i] if rng.random() < 0.5 else lines[i].lstrip()
    return "".join(lines), f"re-indented line {i + 1}"


TEXT_MUTATIONS: Sequence[Callable[[str, random.Random], tuple[str, str]]] = (
    truncate, duplicate_line, delete_line, insert_text, flip_characters, indent_shift,
)


def random_bytes(text: str, rng: random.Random) -> tuple[bytes, str]:
    data = bytearray(text.encode("utf-8"))
    for _ in range(rng.randint(1, 8)):
        data.insert(rng.randrange(len(data) + 1), rng.randrange(256))
    return bytes(data), "inserted random bytes"


# -- running ------------------------------------------------------------------------------------
def make_case(source: str, text: str, rng: random.Random) -> Case:
    """One random mutation (or a few stacked) of ``text``."""
    choice = rng.random()
    if choice < 0.45:
        data = yaml.safe_load(text)
        done = [rng.choice(DATA_MUTATIONS)(data, rng) for _ in range(rng.randint(1, 3))]
        return Case(source, "; ".join(done), yaml.safe_dump(data, sort_keys=rng.random() < 0.5, allow_unicode=True))
    if choice < 0.9:
        mutated, done = text, []
        for _ in range(rng.randint(1, 3)):
            mutated, what = rng.choice(TEXT_MUTATIONS)(mutated, rng)
            done.append(what)
        return Case(source, "; ".join(done), mutated)
    data_bytes, what = random_bytes(text, rng)
    return Case(source, what, data_bytes)


def check(case: Case) -> tuple[str, Finding | None]:
    """Load the case: ``("loaded" | "refused", None)``, or ``("finding", Finding)``."""
    try:
        bg = loads(case.text, path=WHERE)  # type: ignore[arg-type]
    except ModelFileError as error:
        unplaced = [p for p in error.problems if not _PLACE.match(p)]
        if unplaced:
            return "finding", Finding(case, f"a message names no line: {unplaced[0][:200]!r}")
        return "refused", None
    except Exception as error:  # exactly what the fuzzer looks for
        return "finding", Finding(case, f"{type(error).__name__}: {str(error)[:200]}")
    problems = bg.problems()
    if problems:
        return "finding", Finding(case, f"loaded a graph with structural problems: {problems[0]}")
    return "loaded", None


def cases(n: int, seed: int, models: Path) -> Iterator[Case]:
    """``n`` cases spread evenly over the model files, in a fixed order for a seed."""
    rng = random.Random(seed)
    sources = [(p.name, p.read_text(encoding="utf-8")) for p in sorted(models.glob("*.yaml"))]
    if not sources:
        raise SystemExit(f"no *.yaml files in {models}")
    for i in range(n):
        name, text = sources[i % len(sources)]
        yield make_case(name, text, rng)


def run(n: int, seed: int = 0, models: Path = ROOT / "models") -> tuple[list[Finding], dict[str, int]]:
    """Run ``n`` cases; return the findings and how the cases ended."""
    findings: list[Finding] = []
    outcome = {"loaded": 0, "refused": 0, "finding": 0}
    for case in cases(n, seed, models):
        result, finding = check(case)
        outcome[result] += 1
        if finding is not None:
            findings.append(finding)
    return findings, outcome


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("n", nargs="?", type=int, default=2000, help="number of cases")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--models", type=Path, default=ROOT / "models")
    parser.add_argument("--show", type=int, default=20, help="findings to print")
    args = parser.parse_args(argv)
    start = time.perf_counter()
    findings, outcome = run(args.n, args.seed, args.models)
    for finding in findings[: args.show]:
        print(f"{finding.case.source}: {finding.case.mutation}: {finding.problem}")
    took = time.perf_counter() - start
    print(f"{args.n} cases in {took:.1f} s: {outcome['loaded']} loaded, {outcome['refused']} refused, "
          f"{outcome['finding']} findings")
    return 1 if findings else 0


if __name__ == "__main__":
    sys.exit(main())
