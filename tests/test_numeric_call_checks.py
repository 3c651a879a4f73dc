"""The per-call checks of a compiled model: a quick path for arguments that are already right.

``eqs.numeric().rhs(t, x, u)`` passes a flat float64 ``x`` (and ``u``) of the
right length with finite values on as it is, and sends anything else through
the full check. These tests hold the quick path to the full one: the same
numbers for the same values however they are given, and the same refusals
for arguments that are not right, including the ones that look right at
first sight (a float64 array of another shape, a NaN, an infinity, values
whose sum overflows). The expected numbers are the state equations written
out by hand.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_benchmark_models import expected_chain_a

import bondgraph
from benchmarks.models import chain
from bondgraph import ParameterError, derive_equations, load_model
from bondgraph.errors import DomainError
from bondgraph.numeric import NumericModel, unchecked
from bondgraph.numeric.compiled import SUMMED

# rlc_series, by hand: x = [p, q] (L1.p, C1.q), u = [u_V], L1 = 0.5, R1 = 2, C1 = 0.1.
#   dp/dt = u - R1 p/L1 - q/C1 = u - 4 p - 10 q,   dq/dt = p/L1 = 2 p
#   outputs: L1.f = p/L1 = 2 p,  C1.e = q/C1 = 10 q;  d(rhs)/dx = [[-4, -10], [2, 0]]
X, U = (1.0, 0.5), (3.0,)
RATES = [3.0 - 4.0 - 5.0, 2.0]


def rates(p: float, q: float, u: float) -> list[float]:
    return [u - 4.0 * p - 10.0 * q, 2.0 * p]


@pytest.fixture(scope="module")
def rlc() -> bondgraph.numeric.NumericModel:
    return derive_equations(load_model("rlc_series")).numeric()


@pytest.fixture(scope="module")
def unit_rlc() -> bondgraph.numeric.NumericModel:
    """rlc_series with L1 = C1 = 1 and R1 = 0: dp/dt = u - q, dq/dt = p (no factor to overflow on)."""
    return derive_equations(load_model("rlc_series")).numeric({"L1": 1.0, "R1": 0.0, "C1": 1.0})


@pytest.fixture(scope="module")
def long_chain() -> tuple[int, bondgraph.numeric.NumericModel]:
    """A chain with more states than the quick finiteness test sums (still lambdified, not on a tape)."""
    n = SUMMED + 1
    return n, derive_equations(chain(n)).numeric()


def test_the_quick_path_gives_the_equations_written_by_hand(rlc: bondgraph.numeric.NumericModel) -> None:
    x, u = np.array(X), np.array(U)
    assert rlc.rhs(0.0, x, u).tolist() == pytest.approx(RATES, rel=1e-15)
    assert rlc.output(0.0, x, u).tolist() == pytest.approx([2.0, 5.0], rel=1e-15)
    np.testing.assert_allclose(rlc.jacobian(0.0, x, u), [[-4.0, -10.0], [2.0, 0.0]], rtol=1e-15)
    assert rlc.rhs(0.0, x).tolist() == pytest.approx(rates(*X, 0.0), rel=1e-15)  # u None: every input 0


@pytest.mark.parametrize("x", [list(X), tuple(X), np.array(X).reshape(2, 1), np.array(X).reshape(1, 2),
                               np.array([2, 1]) / 2, np.array(X, dtype=np.float32), np.array(X, dtype=">f8"),
                               np.array([1, 0])])
def test_any_accepted_form_of_x_gives_the_same_numbers_as_the_quick_path(rlc: NumericModel, x) -> None:
    values = np.asarray(x, dtype=float).reshape(-1)
    quick = rlc.rhs(0.0, values.copy(), np.array(U))
    assert rlc.rhs(0.0, x, list(U)).tolist() == quick.tolist() == pytest.approx(rates(*values, 3.0), rel=1e-15)


def test_the_result_is_a_new_array_and_the_arguments_are_left_alone(rlc: bondgraph.numeric.NumericModel) -> None:
    x, u = np.array(X), np.array(U)
    first, second = rlc.rhs(0.0, x, u), rlc.rhs(0.0, x, u)
    assert first is not second and not np.shares_memory(first, x) and not np.shares_memory(first, second)
    first[:] = 99.0
    assert second.tolist() == pytest.approx(RATES) and x.tolist() == list(X) and u.tolist() == list(U)
    assert rlc.rhs(0.0, x).tolist() == pytest.approx(rates(*X, 0.0))  # the inputs left at 0 stay 0


@pytest.mark.parametrize(("x", "message"), [
    (np.zeros(3), r"rhs: x: expected 2 values \(L1.p, C1.q\), found 3 values"),
    (np.zeros(1), r"rhs: x: expected 2 values \(L1.p, C1.q\), found 1 value"),
    (np.zeros(0), r"rhs: x: expected 2 values \(L1.p, C1.q\), found 0 values"),
    (np.zeros((2, 2)), r"rhs: x: expected 2 values .*found an array of shape \(2, 2\)"),
    (np.zeros((1, 3)), r"rhs: x: expected 2 values .*found 3 values \(shape \(1, 3\)\)"),
    (np.float64(1.0), r"rhs: x: expected 2 values .*found 1 value"),
    (np.array([1.0, math.nan]), r"rhs: x: expected finite numbers, found C1.q = nan"),
    (np.array([math.inf, 0.0]), r"rhs: x: expected finite numbers, found L1.p = inf"),
    (np.array([math.inf, -math.inf]), r"found L1.p = inf, C1.q = -inf"),  # their sum is NaN
    (np.array([True, False]), r"rhs: x: expected 2 values .*found an array of bool"),
    (np.array([1.0, 2.0j]), r"rhs: x: expected 2 values .*found an array of complex128"),
    (np.array([1.0, None]), r"rhs: x: expected 2 values .*found None among them"),
])
def test_a_wrong_x_is_refused_however_close_it_looks(rlc: bondgraph.numeric.NumericModel, x, message: str) -> None:
    with pytest.raises(ParameterError, match=message):
        rlc.rhs(0.0, x, np.array(U))


@pytest.mark.parametrize(("u", "message"), [
    (np.zeros(2), r"rhs: u: expected 1 value \(u_V\), found 2 values"),
    (np.zeros(0), r"rhs: u: expected 1 value \(u_V\), found 0 values"),
    (np.array([math.nan]), r"rhs: u: expected finite numbers, found u_V = nan"),
    (np.array([-math.inf]), r"rhs: u: expected finite numbers, found u_V = -inf"),
    (np.array([1j]), r"rhs: u: expected 1 value .*complex128"),
])
def test_a_wrong_u_is_refused_however_close_it_looks(rlc: bondgraph.numeric.NumericModel, u, message: str) -> None:
    with pytest.raises(ParameterError, match=message):
        rlc.rhs(0.0, np.array(X), u)


@pytest.mark.parametrize("t", [math.nan, math.inf, np.float64(math.nan), None, "0"])
def test_a_wrong_time_is_refused(rlc: bondgraph.numeric.NumericModel, t) -> None:
    with pytest.raises(ParameterError, match=r"rhs: t: expected a finite time"):
        rlc.rhs(t, np.array(X), np.array(U))


def test_finite_values_whose_sum_overflows_are_accepted(unit_rlc: bondgraph.numeric.NumericModel) -> None:
    """The quick test sums the values; a sum beyond the floats must not refuse finite ones."""
    big = 1e308  # big + big overflows
    assert unit_rlc.rhs(0.0, np.array([big, big]), np.array([0.0])).tolist() == [-big, big]  # [u - q, p]
    assert unit_rlc.rhs(0.0, np.array([1.0, 2.0]), np.array([big])).tolist() == [big - 2.0, 1.0]
    # Rates whose sum overflows: 1.5e308 each, both finite.
    assert unit_rlc.rhs(0.0, np.array([1.5e308, -1.5e308]), np.array([0.0])).tolist() == [1.5e308, 1.5e308]


def test_a_rate_beyond_the_floats_is_still_refused(unit_rlc: bondgraph.numeric.NumericModel) -> None:
    for rhs in (unit_rlc.rhs, unchecked(unit_rlc).rhs):
        with np.errstate(over="ignore"), pytest.raises(DomainError, match=r"d\(L1.p\)/dt is not finite"):
            rhs(0.0, np.array([0.0, -1.7e308]), np.array([1e308]))  # u - q = 2.7e308


def test_a_model_without_inputs_ignores_them() -> None:
    """The pendulum, by hand: dp/dt = -m g l sin(theta), d(theta)/dt = p/(m l^2), m = l = 1, g = 9.81."""
    model = derive_equations(load_model("pendulum")).numeric()
    expected = [-9.81 * math.sin(0.5), 2.0]
    for u in (None, np.zeros(0), np.array([7.0]), [1.0, 2.0]):
        assert model.rhs(0.0, np.array([2.0, 0.5]), u).tolist() == pytest.approx(expected, rel=1e-15)
    with pytest.raises(ParameterError, match=r"rhs: u: expected no inputs \(None\), or real numbers"):
        model.rhs(0.0, np.array([2.0, 0.5]), "u")


def test_a_long_state_gives_the_ladder_by_hand_and_refuses_its_last_nan(
    long_chain: tuple[int, bondgraph.numeric.NumericModel],
) -> None:
    n, model = long_chain
    x = np.linspace(-1.0, 1.0, n)
    np.testing.assert_allclose(model.rhs(0.0, x, np.zeros(1)), expected_chain_a(n) @ x, rtol=1e-12, atol=1e-15)
    assert model.rhs(0.0, x, np.zeros(1)).tolist() == model.rhs(0.0, x.tolist(), [0]).tolist()
    big = np.full(n, 1e307)  # its sum overflows; each rate stays finite
    assert np.all(np.isfinite(model.rhs(0.0, big, np.zeros(1))))
    for bad in (math.nan, math.inf):
        x_bad = x.copy()
        x_bad[-1] = bad
        with pytest.raises(ParameterError, match=rf"rhs: x: expected finite numbers, found \S+ = {bad}"):
            model.rhs(0.0, x_bad, np.zeros(1))
    with pytest.raises(ParameterError, match=rf"rhs: x: expected {n} values .*found {n + 1} values"):
        model.rhs(0.0, np.zeros(n + 1), np.zeros(1))


def test_a_law_with_a_domain_gives_the_same_numbers_however_x_is_given() -> None:
    """A tank drained through R1 with f = sqrt(e): dq/dt = sqrt(u - q/C) with C = 1."""
    bg = bondgraph.BondGraph("tank").add("P", "Se", input="u").add("J", "1").add("T", "C", value=1.0)
    bg.add("R1", "R", conductance_law="sqrt(e)")
    for tail, head in [("P", "J"), ("J", "T"), ("J", "R1")]:
        bg.connect(tail, head)
    rhs = derive_equations(bg).numeric().rhs
    assert rhs(0.0, np.array([1.0]), np.array([5.0])).tolist() == rhs(0, [1], [5]).tolist() == [2.0]
    with pytest.raises(DomainError, match=r"law 'sqrt\(e\)' of element 'R1'"):
        rhs(0.0, np.array([1.0]), np.array([0.0]))
