"""The tape that compiles large models: its rates, outputs and sparse Jacobian against lambdify and
the symbolic Jacobian, its linear systems against ``linearize``, the sparse choices against the dense
ones, and simulations against independent references."""

from __future__ import annotations

import numpy as np
import pytest
import sympy
from scipy.integrate import solve_ivp

import bondgraph
from benchmarks.models import chain
from bondgraph.expr import TIME
from bondgraph.numeric import (
    affine_by_tape,
    parameter_values,
    sparse_jacobian_of,
    tape_linearization,
)
from bondgraph.numeric.compiled import lambdified
from bondgraph.numeric.tape import tape_of
from bondgraph.simulation.choice import (
    _decay_bound,
    _regular_solver,
    choose_method,
    is_linear_time_invariant,
    start_eigenvalues,
)

BUNDLED = ["dc_motor", "nonlinear_spring", "pendulum", "quarter_car", "rlc_series", "tilt_mechanism",
           "tilt_mechanism_position"]
STIFFNESS, HARDENING = "k", 0.5


def hardening_chain(n: int) -> bondgraph.BondGraph:
    """``chain(n)`` with each compliance ``C{k}`` a spring ``e = k_C{k} q + k3 q^3``."""
    bg = chain(n)
    for element in list(bg.elements):
        if element.kind == "C":
            name = f"k_{element.name}"
            bg = bg.with_element(element.name, value=None, law=f"{name}*q + k3*q**3",
                                 params={name: 1.0 / float(element.value), "k3": HARDENING})
    return bg


def equations(which: str) -> bondgraph.StateEquations:
    if which == "hardening_chain6":
        return bondgraph.derive_equations(hardening_chain(6))
    if which == "chain6":
        return bondgraph.derive_equations(chain(6))
    return bondgraph.derive_equations(bondgraph.load_model(which))


MODELS = ["hardening_chain6", "chain6", *BUNDLED]
SLOW_FIXTURES = ("large",)  # marks its users slow (tests/conftest.py): it compiles a chain of 240 storages


@pytest.fixture(autouse=True)
def every_model_on_the_tape(monkeypatch: pytest.MonkeyPatch) -> None:
    """Compile the small models here on the tape too (by default they are lambdified)."""
    monkeypatch.setattr(bondgraph.numeric.tape, "TAPE_STATES", 0)


def points(eqs: bondgraph.StateEquations, count: int = 4) -> list[tuple[float, np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(7)
    width = len(eqs.input_symbols) + len(eqs.derivative_symbols)
    return [(float(rng.uniform(0, 2)), rng.uniform(-1.5, 1.5, len(eqs.states)), rng.uniform(-1, 1, width))
            for _ in range(count)]


def plain(eqs: bondgraph.StateEquations, rows: object) -> object:
    """The rows lambdified as before the tape, at the model's own parameter values."""
    values = parameter_values(eqs)
    us = [*eqs.input_symbols, *eqs.derivative_symbols]
    exprs = [e.xreplace(values) for e in rows]  # type: ignore[attr-defined]
    return lambdified(exprs, list(eqs.state_symbols), us, (len(exprs),))


def symbolic_jacobian(eqs: bondgraph.StateEquations, time: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
    values: dict[sympy.Basic, float] = dict(parameter_values(eqs))
    values.update(zip(eqs.state_symbols, x))
    values.update(zip([*eqs.input_symbols, *eqs.derivative_symbols], u))
    values[TIME] = time
    return np.array(eqs.jacobians.A.xreplace(values).tolist(), dtype=float).reshape(len(x), len(x))


@pytest.mark.parametrize("which", MODELS)
def test_the_tape_holds_every_model_here(which: str) -> None:
    assert tape_of(equations(which)) is not None


@pytest.mark.parametrize("which", MODELS)
def test_rates_and_outputs_agree_with_lambdify_to_round_off(which: str) -> None:
    eqs = equations(which)
    model = eqs.numeric()
    rates, outputs = plain(eqs, eqs.rhs), plain(eqs, eqs.output_rhs)
    for time, x, u in points(eqs):
        np.testing.assert_allclose(model.rhs(time, x, u), rates(time, x, u), rtol=1e-13, atol=1e-13)  # type: ignore[operator]
        np.testing.assert_allclose(model.output(time, x, u), outputs(time, x, u), rtol=1e-13, atol=1e-13)  # type: ignore[operator]


@pytest.mark.parametrize("which", MODELS)
def test_sparse_and_dense_jacobians_agree_with_the_symbolic_one(which: str) -> None:
    eqs = equations(which)
    model = eqs.numeric()
    sparse = sparse_jacobian_of(model)
    assert sparse is not None
    for time, x, u in points(eqs):
        exact = symbolic_jacobian(eqs, time, x, u)
        np.testing.assert_allclose(sparse(time, x, u).toarray(), exact, rtol=1e-12, atol=1e-13)
        np.testing.assert_allclose(model.jacobian(time, x, u), exact, rtol=1e-12, atol=1e-13)


def test_the_sparse_jacobian_of_a_chain_is_banded() -> None:
    eqs = bondgraph.derive_equations(hardening_chain(40))
    matrix = sparse_jacobian_of(eqs.numeric())(0.0, np.full(40, 0.3), np.array([1.0]))  # type: ignore[misc]
    rows, cols = matrix.nonzero()
    assert np.max(np.abs(rows - cols)) == 1
    np.testing.assert_allclose(matrix.toarray(), symbolic_jacobian(eqs, 0.0, np.full(40, 0.3), np.array([1.0])),
                               rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("which", MODELS)
def test_the_tapes_linearity_agrees_with_the_symbolic_jacobian(which: str) -> None:
    eqs = equations(which)
    variables = {*eqs.state_symbols, *eqs.input_symbols, *eqs.derivative_symbols}
    jac = eqs.jacobians
    symbolic = not any(e.has(TIME) for e in (*eqs.rhs, *eqs.output_rhs)) and not any(
        entry.free_symbols & variables for m in (jac.A, jac.B, jac.C, jac.D) for entry in m.todok().values()
    )
    assert affine_by_tape(eqs) is symbolic
    assert is_linear_time_invariant(eqs) is symbolic


def test_a_jump_is_never_affine_on_the_tape() -> None:
    bg = bondgraph.BondGraph("kink").add("V", "Se", input="u").add("J", "1")
    bg.add("R1", "R", law="2*f + 0.1*sign(f)").add("C1", "C", value=0.5)
    for a, b in [("V", "J"), ("J", "R1"), ("J", "C1")]:
        bg.connect(a, b)
    eqs = bondgraph.derive_equations(bg)
    assert affine_by_tape(eqs) is False  # the slope of sign is 0 on either side, yet it jumps


@pytest.mark.parametrize("which", [w for w in MODELS if w not in ("hardening_chain6", "nonlinear_spring", "pendulum")])
def test_the_tapes_linear_system_is_linearize(which: str) -> None:
    eqs = equations(which)
    a, b, c, d, f0, y0 = tape_linearization(eqs, parameter_values(eqs))  # type: ignore[misc]
    system = eqs.linearize()
    for fast, exact in ((a, system.A), (b, system.B), (c, system.C), (d, system.D)):
        np.testing.assert_allclose(fast, np.asarray(exact, dtype=float), rtol=1e-13, atol=1e-14)
    assert not np.any(f0) and not np.any(y0)


def test_the_control_path_matches_the_exact_response_of_linearize() -> None:
    import control

    eqs = bondgraph.derive_equations(chain(30))
    result = bondgraph.simulate(eqs, 5.0, u={"u": 1.0})
    assert result.method == "control"
    system = eqs.linearize()
    plant = control.ss(np.asarray(system.A), np.asarray(system.B), np.asarray(system.C), np.asarray(system.D))
    exact = control.forced_response(plant, result.t, np.ones((1, result.t.size)), np.zeros(30), return_x=True)
    np.testing.assert_allclose(result.x, exact.states, rtol=1e-10, atol=1e-12)


# -- the choices for a large sparse Jacobian ------------------------------------------------------

@pytest.fixture(scope="module")
def large() -> tuple[bondgraph.numeric.NumericModel, object]:
    eqs = bondgraph.derive_equations(hardening_chain(240))
    model = eqs.numeric()
    return model, sparse_jacobian_of(model)(0.0, np.full(240, 0.2), np.array([1.0]))  # type: ignore[misc]


def test_the_largest_eigenvalue_by_arpack_is_the_dense_one(large: tuple[object, object]) -> None:
    _, matrix = large
    dense = np.linalg.eigvals(matrix.toarray())  # type: ignore[attr-defined]
    assert np.max(np.abs(start_eigenvalues(matrix))) == pytest.approx(np.max(np.abs(dense)), rel=1e-10)


def test_the_decay_bound_bounds_the_fastest_decay(large: tuple[object, object]) -> None:
    _, matrix = large
    fastest = float(np.max(-np.linalg.eigvals(matrix.toarray()).real, initial=0.0))  # type: ignore[attr-defined]
    assert fastest <= _decay_bound(matrix) + 1e-12
    method, reason = choose_method(matrix, 1.0)
    assert method == choose_method(matrix.toarray(), 1.0)[0] == "RK45"  # type: ignore[attr-defined]
    assert "at most" in reason
    assert choose_method(matrix, 1e5)[0] == choose_method(matrix.toarray(), 1e5)[0] == "Radau"  # type: ignore[attr-defined]


def test_the_sparse_steady_state_is_the_dense_one(large: tuple[object, object]) -> None:
    _, matrix = large
    dense = matrix.toarray()  # type: ignore[attr-defined]
    assert np.linalg.cond(dense) < 1e8
    solve = _regular_solver(matrix)
    assert solve is not None
    rate = np.linspace(-1.0, 1.0, dense.shape[0])
    np.testing.assert_allclose(solve(rate), np.linalg.solve(dense, rate), rtol=1e-9, atol=1e-12)


def test_a_singular_sparse_jacobian_gives_no_steady_state() -> None:
    from scipy.sparse import csr_matrix

    singular = np.diag(np.r_[np.ones(299), 0.0])
    singular[0, 1] = 1.0
    assert _regular_solver(csr_matrix(singular)) is None


# -- simulations against independent references ---------------------------------------------------

def hardening_rates(n: int) -> object:
    """The rates of ``hardening_chain(n)`` (``n`` even, input 1) written by hand: the momenta of I1,
    I3 ... and the charges of C2, C4 ..., interleaved."""
    assert n % 2 == 0
    inertia = np.array([1.0 + 0.01 * k for k in range(1, n + 1, 2)])
    resistance = np.array([0.3 + 0.001 * k for k in range(1, n + 1, 2)])
    stiffness = np.array([1.0 / (0.5 + 0.01 * k) for k in range(2, n + 1, 2)])

    def rates(t: float, x: np.ndarray) -> np.ndarray:
        p, q = x[0::2], x[1::2]
        flow = p / inertia  # of each 1-junction
        effort = stiffness * q + HARDENING * q**3  # of each 0-junction
        out = np.empty_like(x)
        out[0::2] = np.r_[1.0, effort[:-1]] - effort - resistance * flow
        out[1::2] = flow - np.r_[flow[1:], effort[-1] / 1.0]  # the last node feeds RL = 1
        return out

    return rates


@pytest.mark.slow
def test_a_hardening_chain_matches_a_hand_written_right_hand_side() -> None:
    eqs = bondgraph.derive_equations(hardening_chain(4))
    assert list(eqs.states) == ["I1.p", "C2.q", "I3.p", "C4.q"]
    times = np.linspace(0.0, 6.0, 61)
    x0 = np.array([0.0, 0.5, -0.3, 0.8])
    reference = solve_ivp(hardening_rates(4), (0.0, 6.0), x0, method="DOP853", t_eval=times,  # type: ignore[arg-type]
                          rtol=1e-12, atol=1e-14)
    result = bondgraph.simulate(eqs, times, x0=x0, u={"u": 1.0})
    assert result.method == "RK45"
    np.testing.assert_allclose(result.x, reference.y, rtol=1e-6, atol=1e-7)
    stiff = bondgraph.simulate(eqs, times, x0=x0, u={"u": 1.0}, method="Radau", rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(stiff.x, reference.y, rtol=1e-7, atol=1e-8)


@pytest.mark.slow
def test_a_large_hardening_chain_uses_the_sparse_jacobian_in_radau() -> None:
    n = 240
    eqs = bondgraph.derive_equations(hardening_chain(n))
    times = np.linspace(0.0, 0.5, 6)
    result = bondgraph.simulate(eqs, times, u={"u": 1.0}, method="Radau", rtol=1e-9, atol=1e-11)
    reference = solve_ivp(hardening_rates(n), (0.0, 0.5), np.zeros(n), method="DOP853", t_eval=times,  # type: ignore[arg-type]
                          rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(result.x, reference.y, rtol=1e-6, atol=1e-8)
    assert result.stats["njev"] >= 1


def test_an_rc_step_on_the_tape_is_the_closed_form() -> None:
    bg = bondgraph.BondGraph("rc").add("V", "Se", input="u").add("J", "1")
    bg.add("R1", "R", value=2.0).add("C1", "C", value=0.25)
    for a, b in [("V", "J"), ("J", "R1"), ("J", "C1")]:
        bg.connect(a, b)
    eqs = bondgraph.derive_equations(bg, outputs=["C1.e"])
    times = np.linspace(0.0, 2.0, 21)
    result = bondgraph.simulate(eqs, times, u={"u": "sin(t)"})
    tau, w = 0.5, 1.0  # v' = (sin t - v)/tau: the forced response plus the transient
    steady = (np.sin(w * times) - w * tau * np.cos(w * times)) / (1 + (w * tau) ** 2)
    exact = steady + w * tau / (1 + (w * tau) ** 2) * np.exp(-times / tau)
    np.testing.assert_allclose(result["C1.e"], exact, rtol=1e-6, atol=1e-8)



@pytest.mark.slow
def test_small_models_are_lambdified_and_large_ones_compiled_on_the_tape(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(bondgraph.numeric.tape, "TAPE_STATES", 40)
    small = bondgraph.derive_equations(hardening_chain(39)).numeric()
    large = bondgraph.derive_equations(hardening_chain(40)).numeric()
    assert sparse_jacobian_of(small) is None  # lambdified: quicker per call for a few states
    assert sparse_jacobian_of(large) is not None
