"""Outputs written as expressions of states, inputs, bond variables and parameters.

The model is the two-mass oscillator of tests/test_step_window.py: F drives M1
(momentum p1); spring K1 (charge q1, compliance 0.5) couples it to M2 (p2, 2.0)
held by spring K2 (q2, 0.25) and damper B (3.0); x2 integrates M2's velocity.
By hand: the damper's power is B.e*B.f = B v2^2 with v2 = p2/M2; the stretch of
K1 minus that of K2 is q1 - q2; 2 v1 + F = 2 p1/M1 + F.
"""

from __future__ import annotations

import numpy as np
import pytest
from test_step_window import two_masses

from bondgraph import ModelError, derive_equations, dumps, loads, simulate, sparse_linearize

OUTPUTS = ["x2", "K1.q - K2.q", "B.e*B.f", "2*M1.f + F"]


def test_expression_outputs_follow_the_hand_formulas() -> None:
    eqs = derive_equations(two_masses(), outputs=OUTPUTS)
    model = eqs.numeric()
    rng = np.random.default_rng(3)
    for _ in range(5):
        x = rng.uniform(-1.0, 1.0, len(eqs.states))
        u = rng.uniform(-1.0, 1.0, 1)
        s = dict(zip(eqs.states, x))
        expected = [s["x2"], s["K1.q"] - s["K2.q"], 3.0 * (s["M2.p"] / 2.0) ** 2, 2 * s["M1.p"] / 1.0 + u[0]]
        np.testing.assert_allclose(model.output(0.0, x, u), expected, rtol=1e-12)


def test_the_sparse_path_takes_linear_expressions() -> None:
    lin = sparse_linearize(two_masses(), outputs=["K1.q - K2.q", "2*M1.f + F"], dense=True)
    column = {name: i for i, name in enumerate(lin.states)}
    want_c = np.zeros((2, len(lin.states)))
    want_c[0, column["K1.q"]], want_c[0, column["K2.q"]] = 1.0, -1.0
    want_c[1, column["M1.p"]] = 2.0 / 1.0
    np.testing.assert_allclose(lin.C, want_c)
    np.testing.assert_allclose(lin.D, [[0.0], [1.0]])
    with pytest.raises(ModelError, match="not a linear combination"):
        sparse_linearize(two_masses(), outputs=["B.e*B.f"])


def test_expression_outputs_in_a_model_file_and_in_a_simulation() -> None:
    text = dumps(two_masses()).replace("outputs: []", "") + "outputs: [x2, \"K1.q - K2.q\"]\n"
    bg = loads(text)
    assert bg.outputs == ("x2", "K1.q - K2.q")
    eqs = derive_equations(bg)
    result = simulate(eqs, np.linspace(0.0, 2.0, 21), u={"F": 1.0})
    np.testing.assert_allclose(result["K1.q - K2.q"], result["K1.q"] - result["K2.q"], atol=1e-12)


@pytest.mark.parametrize(("output", "named"), [("K1.q - x9", "'x9'"), ("C9.e + 1", "'C9.e'")])
def test_an_expression_with_a_name_the_model_lacks_is_refused_by_name(output: str, named: str) -> None:
    with pytest.raises(ModelError, match=f"found {named}, which the model does not have"):
        derive_equations(two_masses(), outputs=[output])
