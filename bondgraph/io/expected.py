"""The ``expected`` block of a model file, and its comparison with the derived model.

A model file may carry the results worked out by hand (``expected:``);
``bondgraph check`` reads them with :func:`load_expected` and reports every
difference :func:`compare_expected` finds.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from ..checks import MESSAGE_CHARS, shorten, shown
from ..derive.equations import StateEquations, derive_equations
from ..errors import BondGraphError, ModelFileError
from .yamlsafe import Lines, parse_document, read_text

__all__ = ["EXPECTED_KEYS", "compare_expected", "load_expected"]

#: The keys an ``expected`` block may hold.
EXPECTED_KEYS = ("at", "error", "order", "states", "inputs", "A", "B", "eigenvalues", "transfer_functions",
                 "causality")
_CAUSALITY_KEYS = ("conflict", "dependent_storage", "arbitrary_R")
_TRANSFER_KEYS = ("input", "output", "num", "den")
_ERRORS = ("causal_conflict",)  # the values of ``error:`` (null: none)
_MAX_LISTED = 50


def load_expected(path: str | os.PathLike[str]) -> Mapping[str, Any] | None:
    """The ``expected`` block of a model file, or None when it has none.

    The file is read with the same limits as :func:`bondgraph.load`, but the
    model itself is not checked. The block's shape is: every key known, and
    each value of the type :func:`compare_expected` compares.

    Raises
    ------
    ModelFileError
        When the block is not a mapping, has an unknown key, or a value of the
        wrong shape; every problem names the file, the line and the key.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from bondgraph.io import load_expected
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "m.yaml"
    >>> _ = target.write_text("elements: []\\nbonds: []\\nexpected: {order: 2}\\n")
    >>> load_expected(target)
    {'order': 2}
    >>> _ = target.write_text("elements: []\\nbonds: []\\nexpected: {order: two}\\n")
    >>> load_expected(target)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    bondgraph.errors.ModelFileError: ...m.yaml line 3: expected.order: expected a whole number >= 0, found 'two'
    """
    where = str(path)
    lines = Lines()
    document = parse_document(read_text(path), where, lines)
    if not isinstance(document, Mapping) or document.get("expected") is None:
        return None
    expected = document["expected"]
    checker = _Checker(where, lines, lines.line(document, "expected") or lines.root)
    checker.block(expected)
    checker.raise_problems()
    return expected


class _Checker:
    """Checks the shape of an ``expected`` block, collecting every problem with its line."""

    def __init__(self, where: str, lines: Lines, line: int) -> None:
        self.where = where
        self.lines = lines
        self.line = line
        self.problems: list[tuple[int, str]] = []

    def problem(self, line: int | None, key: str, wanted: str, found: object) -> None:
        self.problems.append((line or self.line, f"{key}: expected {wanted}, found {shown(found)}"))

    def raise_problems(self) -> None:
        if not self.problems:
            return
        ordered = sorted(self.problems, key=lambda p: p[0])
        texts = [shorten(f"{self.where} line {line}: {text}", MESSAGE_CHARS, keep_end=True) for line, text in ordered]
        if len(texts) == 1:
            message = texts[0]
        else:
            shown = texts[:_MAX_LISTED]
            more = f"\n  ... and {len(texts) - len(shown)} more" if len(texts) > len(shown) else ""
            message = (f"{len(texts)} problems in the expected block of {self.where}:\n"
                       + "\n".join(f"  - {t}" for t in shown) + more)
        raise ModelFileError(message, texts, path=self.where, line=ordered[0][0])

    def block(self, expected: object) -> None:
        if not isinstance(expected, Mapping):
            self.problem(self.line, "expected", f"a mapping of {', '.join(EXPECTED_KEYS)}", expected)
            return
        self.keys(expected, "expected", EXPECTED_KEYS)
        checks: dict[str, tuple[str, Callable[[Any], bool]]] = {
            "error": (f"null or {', '.join(_ERRORS)}", lambda v: v is None or v in _ERRORS),
            "order": ("a whole number >= 0", _count),
            "states": ("a list of state names", _names),
            "inputs": ("a list of input names", _names),
            "A": ("a matrix: a list of rows of numbers, all rows as long", _matrix),
            "B": ("a matrix: a list of rows of numbers, all rows as long", _matrix),
            "eigenvalues": ("a list of [real, imaginary] pairs of numbers", _pairs),
            "at": ("a mapping of state or input names to numbers",
                   lambda v: isinstance(v, Mapping) and all(isinstance(k, str) and _number(x) for k, x in v.items())),
        }
        for key, (wanted, ok) in checks.items():
            if key in expected and not ok(expected[key]):
                self.problem(self.lines.line(expected, key, self.line), f"expected.{key}", wanted, expected[key])
        self.causality(expected)
        self.transfer_functions(expected)

    def keys(self, mapping: Mapping[Any, Any], label: str, allowed: tuple[str, ...]) -> None:
        for key in mapping:
            if key not in allowed:
                self.problems.append((
                    self.lines.line(mapping, key, self.line) or self.line,
                    f"{label}: unknown key {shown(key)}; expected one of {', '.join(allowed)}",
                ))

    def causality(self, expected: Mapping[str, Any]) -> None:
        if "causality" not in expected:
            return
        block = expected["causality"]
        line = self.lines.line(expected, "causality", self.line)
        if not isinstance(block, Mapping):
            self.problem(line, "expected.causality", f"a mapping of {', '.join(_CAUSALITY_KEYS)}", block)
            return
        self.keys(block, "expected.causality", _CAUSALITY_KEYS)
        checks: dict[str, tuple[str, Callable[[Any], bool]]] = {
            "conflict": ("true or false", lambda v: isinstance(v, bool)),
            "dependent_storage": ("a list of element names", _names),
            "arbitrary_R": ("a whole number >= 0", _count),
        }
        for key, (wanted, ok) in checks.items():
            if key in block and not ok(block[key]):
                self.problem(self.lines.line(block, key, line), f"expected.causality.{key}", wanted, block[key])

    def transfer_functions(self, expected: Mapping[str, Any]) -> None:
        if "transfer_functions" not in expected or expected["transfer_functions"] is None:
            return
        cases = expected["transfer_functions"]
        line = self.lines.line(expected, "transfer_functions", self.line)
        wanted = "a list of {input: U, output: Y, num: [numbers], den: [numbers]}"
        if not isinstance(cases, list):
            self.problem(line, "expected.transfer_functions", wanted, cases)
            return
        for index, case in enumerate(cases):
            here = self.lines.line(cases, index, line)
            label = f"expected.transfer_functions item {index + 1}"
            if not isinstance(case, Mapping):
                self.problem(here, label, "{input: U, output: Y, num: [numbers], den: [numbers]}", case)
                continue
            self.keys(case, label, _TRANSFER_KEYS)
            for key in _TRANSFER_KEYS:
                if key not in case:
                    self.problems.append((here or self.line, f"{label}: expected the key {key!r}; it has none"))
            for key in ("input", "output"):
                if key in case and not (isinstance(case[key], str) and case[key].strip()):
                    self.problem(self.lines.line(case, key, here), f"{label} {key}", "a name", case[key])
            for key in ("num", "den"):
                if key in case and not _polynomial(case[key]):
                    self.problem(self.lines.line(case, key, here), f"{label} {key}",
                                 "a non-empty list of numbers, not all 0", case[key])


def _number(value: object) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _count(value: object) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and value >= 0


def _names(value: object) -> bool:
    return isinstance(value, list) and all(isinstance(x, str) and x.strip() for x in value)


def _matrix(value: object) -> bool:
    if not isinstance(value, list) or not all(isinstance(row, list) for row in value):
        return False
    return len({len(row) for row in value}) <= 1 and all(_number(x) for row in value for x in row)


def _pairs(value: object) -> bool:
    return isinstance(value, list) and all(
        isinstance(pair, list) and len(pair) == 2 and all(_number(x) for x in pair) for pair in value
    )


def _polynomial(value: object) -> bool:
    return isinstance(value, list) and bool(value) and all(_number(x) for x in value) and any(x != 0 for x in value)


def compare_expected(eqs: StateEquations, expected: Mapping[str, Any]) -> list[str]:
    """Where the derived model differs from a file's ``expected`` block: one line per mismatch.

    The keys compared (each only when given): ``order``, ``states`` (in any
    order; A and B are compared in that order), ``inputs``, ``A`` and ``B``
    (linearized at ``at`` when given), ``eigenvalues`` (``[re, im]`` pairs),
    ``causality.dependent_storage``, ``causality.arbitrary_R`` and
    ``transfer_functions`` (``{input, output, num, den}``, compared at two
    complex frequencies). Numbers agree within a relative 1e-8. An
    ``error: causal_conflict`` block is a mismatch, since ``eqs`` exists.

    Parameters
    ----------
    eqs : StateEquations
        The equations derived from the file's model.
    expected : mapping
        The block, as :func:`load_expected` reads it.

    Returns
    -------
    list of str
        Empty when everything matches.

    Examples
    --------
    >>> from bondgraph import derive_equations, load_model
    >>> eqs = derive_equations(load_model("rlc_series"))
    >>> compare_expected(eqs, {"order": 2, "A": [[-4.0, -10.0], [2.0, 0.0]]})
    []
    >>> compare_expected(eqs, {"order": 3, "eigenvalues": [[-2.0, 4.0], [-2.0, -4.0]]})
    ['order: expected 3, found 2']
    """
    found: list[str] = []
    if expected.get("error") == "causal_conflict":
        return ["expected a causal conflict, found none"]
    if "order" in expected and expected["order"] != eqs.order:
        found.append(f"order: expected {expected['order']}, found {eqs.order}")
    states = expected.get("states")
    if states is not None and sorted(states) != sorted(eqs.states):
        found.append(f"states: expected {states}, found {list(eqs.states)}")
        return found
    if "inputs" in expected and list(expected["inputs"]) != list(eqs.inputs):
        found.append(f"inputs: expected {expected['inputs']}, found {list(eqs.inputs)}")
    lin = eqs.linearize(at=expected.get("at"))
    order = [eqs.states.index(s) for s in states] if states else list(range(eqs.order))
    for key, matrix in (("A", lin.A[np.ix_(order, order)]), ("B", lin.B[order, :])):
        if key not in expected:
            continue
        wanted = np.array(expected[key], float) if expected[key] else np.zeros((0, 0))  # rows of numbers
        if wanted.shape != matrix.shape and not (wanted.size == matrix.size == 0):
            found.append(f"{key}: expected a {_shape(wanted.shape)} matrix {expected[key]}, "
                         f"found {_shape(matrix.shape)} {matrix.tolist()}")
        elif wanted.size and not np.allclose(matrix, wanted, rtol=1e-8, atol=1e-10):
            found.append(f"{key}: expected {expected[key]}, found {matrix.tolist()}")
    if "eigenvalues" in expected:
        wanted_z = sorted((complex(a, b) for a, b in expected["eigenvalues"]), key=lambda z: (z.real, z.imag))
        eigenvalues = lin.eigenvalues()
        if len(wanted_z) != len(eigenvalues):
            found.append(f"eigenvalues: expected {len(wanted_z)} ({wanted_z}), "
                         f"found {len(eigenvalues)} ({eigenvalues.tolist()})")
        elif not np.allclose(eigenvalues, wanted_z, rtol=1e-8, atol=1e-10):
            found.append(f"eigenvalues: expected {wanted_z}, found {eigenvalues.tolist()}")
    causality = expected.get("causality") or {}
    dependent = list(eqs.causality.dependent)
    if causality.get("conflict") is True:
        found.append("causality: expected a conflict, found none")
    if "dependent_storage" in causality and list(causality["dependent_storage"]) != dependent:
        found.append(f"dependent storage: expected {causality['dependent_storage']}, found {dependent}")
    if "arbitrary_R" in causality and causality["arbitrary_R"] != len(eqs.causality.arbitrary):
        found.append(f"arbitrary R: expected {causality['arbitrary_R']}, found {len(eqs.causality.arbitrary)}")
    for case in expected.get("transfer_functions") or ():
        found += _compare_transfer(eqs, lin, case)
    return found


def _compare_transfer(eqs: StateEquations, lin: Any, case: Mapping[str, Any]) -> list[str]:
    """The mismatch of one expected transfer function (none, or one line)."""
    channel = f"transfer function {case['input']} -> {case['output']}"
    try:
        if case["output"] not in eqs.outputs:
            system = derive_equations(eqs.model, outputs=[case["output"]]).linearize()
        else:
            system = lin
        tf = system.transfer_function(case["input"], case["output"])
    except BondGraphError as error:  # an input or output the model does not have
        return [f"{channel}: {error}"]
    for s in (0.7 + 1.3j, -0.2 + 3j):
        want = np.polyval(case["num"], s) / np.polyval(case["den"], s)
        if not np.isclose(complex(tf(s)), want, rtol=1e-8):
            return [f"{channel} differs at s = {s}"]
    return []


def _shape(shape: tuple[int, ...]) -> str:
    return "x".join(str(n) for n in shape)
