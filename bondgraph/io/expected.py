"""The ``expected`` block of a model file, and its comparison with the derived model.

A model file may carry the results worked out by hand (``expected:``);
``bondgraph check`` reads them with :func:`load_expected` and reports every
difference :func:`compare_expected` finds.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..derive.equations import StateEquations, derive_equations
from .yamlsafe import Lines, parse_document, read_text

__all__ = ["compare_expected", "load_expected"]


def load_expected(path: str | os.PathLike[str]) -> Mapping[str, Any] | None:
    """The ``expected`` block of a model file, or None when it has none.

    The file is read with the same limits as :func:`bondgraph.load`, but the
    model itself is not checked.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from bondgraph.io import load_expected
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "m.yaml"
    >>> _ = target.write_text("elements: []\\nbonds: []\\nexpected: {order: 2}\\n")
    >>> load_expected(target)
    {'order': 2}
    """
    where = str(path)
    document = parse_document(read_text(path), where, Lines())
    expected = document.get("expected")
    return expected if isinstance(expected, Mapping) else None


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
        if key in expected and not np.allclose(matrix, np.array(expected[key], float), rtol=1e-8, atol=1e-10):
            found.append(f"{key}: expected {expected[key]}, found {matrix.tolist()}")
    if "eigenvalues" in expected:
        wanted = sorted((complex(a, b) for a, b in expected["eigenvalues"]), key=lambda z: (z.real, z.imag))
        if not np.allclose(lin.eigenvalues(), wanted, rtol=1e-8, atol=1e-10):
            found.append(f"eigenvalues: expected {wanted}, found {lin.eigenvalues().tolist()}")
    causality = expected.get("causality") or {}
    dependent = list(eqs.causality.dependent)
    if "dependent_storage" in causality and list(causality["dependent_storage"]) != dependent:
        found.append(f"dependent storage: expected {causality['dependent_storage']}, found {dependent}")
    if "arbitrary_R" in causality and causality["arbitrary_R"] != len(eqs.causality.arbitrary):
        found.append(f"arbitrary R: expected {causality['arbitrary_R']}, found {len(eqs.causality.arbitrary)}")
    for case in expected.get("transfer_functions") or ():
        outputs = list(eqs.outputs)
        if case["output"] not in outputs:
            eqs_tf = derive_equations(eqs.model, outputs=[case["output"]])
            system = eqs_tf.linearize()
        else:
            system = lin
        tf = system.transfer_function(case["input"], case["output"])
        for s in (0.7 + 1.3j, -0.2 + 3j):
            want = np.polyval(case["num"], s) / np.polyval(case["den"], s)
            if not np.isclose(complex(tf(s)), want, rtol=1e-8):
                found.append(f"transfer function {case['input']} -> {case['output']} differs at s = {s}")
                break
    return found
