"""The port-Hamiltonian form of bond graphs: structure, hand-derived examples, and the energy balance.

``dx/dt = (J - R) dH/dx + G u`` and ``y = G^T dH/dx``: J skew-symmetric, R
symmetric positive semidefinite, ``(J - R) Q = A`` (Q the Hessian of H, A the
Jacobian of the rates), and ``dH/dt = -grad H^T R grad H + y^T u`` along simulated
trajectories of the bundled models and of random RLC ladders. Every bundled model
has the form but those listed in :data:`WITHOUT_FORM`, which are refused with their
reason: a model that loses its form fails here.
"""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest
import sympy
from scipy.integrate import simpson

import bondgraph
from bondgraph import BondGraph, derive_equations, load_model, simulate
from bondgraph.derive.hamiltonian import PortHamiltonian
from bondgraph.errors import ModelError


def _derive(bg: BondGraph, outputs: list[str] | None = None) -> bondgraph.StateEquations:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # singularity warnings of some bundled models are not the point here
        return derive_equations(bg, outputs=outputs)


#: The bundled models that have no port-Hamiltonian form, with words of the reason the engine gives.
#: Every other bundled model must have the form: a model that loses it fails the tests below.
WITHOUT_FORM = {
    "pendulum": "no co-energy times a coefficient of the junction structure",  # gravity: a potential, not a C
}
WITH_FORM = [name for name in bondgraph.library.model_names() if name not in WITHOUT_FORM]


def with_form(*slow: str) -> list[object]:
    """:data:`WITH_FORM` as parameters, those named in ``slow`` marked slow."""
    return [pytest.param(name, marks=[pytest.mark.slow] if name in slow else []) for name in WITH_FORM]


def _form(name: str) -> tuple[bondgraph.StateEquations, PortHamiltonian]:
    eqs = _derive(load_model(name))
    return eqs, eqs.port_hamiltonian()  # a ModelError here is a lost form: the test fails


def _values(form: PortHamiltonian) -> dict[sympy.Symbol, float]:
    missing = [str(s) for s, v in form.parameters.items() if v is None]
    assert not missing, f"symbolic parameters without values: {missing}"
    return {s: float(v) for s, v in form.parameters.items() if v is not None}


def _is_zero(expression: sympy.Expr) -> bool:
    return sympy.simplify(expression) == 0


# -- structure, for every bundled model that has the form ----------------------------------
def test_every_bundled_model_but_the_listed_ones_has_the_form() -> None:
    assert set(WITHOUT_FORM) <= set(bondgraph.library.model_names())
    assert WITH_FORM and set(WITH_FORM) | set(WITHOUT_FORM) == set(bondgraph.library.model_names())


@pytest.mark.parametrize("name", sorted(WITHOUT_FORM))
def test_the_listed_models_are_refused_with_their_reason(name: str) -> None:
    with pytest.raises(ModelError, match=WITHOUT_FORM[name]):
        _derive(load_model(name)).port_hamiltonian()


@pytest.mark.parametrize("name", with_form("tilt_mechanism_rigid"))
def test_structure_of_the_bundled_models(name: str) -> None:
    eqs, form = _form(name)
    n = len(eqs.states)
    assert form.states == eqs.states and form.inputs == eqs.inputs
    assert form.J.shape == form.R.shape == (n, n) and form.G.shape == (n, len(eqs.inputs))
    assert all(_is_zero(v) for v in form.J + form.J.T), "J is not skew-symmetric"
    assert all(_is_zero(v) for v in form.R - form.R.T), "R is not symmetric"
    for rebuilt, rate in zip(form.rhs, eqs.rhs, strict=True):
        assert _is_zero(rebuilt - rate)
    assert all(_is_zero(g - sympy.diff(form.H, x)) for g, x in zip(form.grad_H, eqs.state_symbols, strict=True))
    values = _values(form)
    rng = np.random.default_rng(3)
    for _ in range(3):  # R may depend on auxiliary states: check it at a few of them
        at = {**values, **{x: float(v) for x, v in zip(eqs.state_symbols, rng.normal(size=n), strict=True)}}
        r = np.array(form.R.xreplace(at).evalf(), dtype=float)
        assert np.linalg.eigvalsh(r).min() >= -1e-12 * max(1.0, np.abs(r).max()), "R is not positive semidefinite"


@pytest.mark.parametrize("name", with_form("tilt_mechanism_rigid"))
def test_j_minus_r_times_the_hessian_is_the_jacobian_a(name: str) -> None:
    """``A = (J - R) Q`` with Q the Hessian of H, plus the derivatives of J - R and G where they vary.

    For a linear model A and Q are constant; for a nonlinear storage (the hardening spring) A and Q
    depend on the states and the identity holds at every state.
    """
    eqs, form = _form(name)
    states = list(eqs.state_symbols)
    A = eqs.symbolic_matrices().A
    Q = sympy.hessian(form.H, states)
    structure = form.J - form.R
    for j, x in enumerate(states):
        column = structure * Q[:, j] + sympy.diff(structure, x) * form.grad_H
        if eqs.input_symbols:
            column += sympy.diff(form.G, x) * sympy.Matrix(eqs.input_symbols)
        for i in range(A.rows):
            assert _is_zero(column[i] - A[i, j]), (name, i, j, column[i], A[i, j])


@pytest.mark.slow
def test_refusals_say_why() -> None:
    pendulum = _derive(load_model("pendulum"))
    with pytest.raises(ModelError, match="no co-energy"):
        pendulum.port_hamiltonian()
    bg = BondGraph("quadratic_damper").add("F", "Se", input="F").add("J", "1")
    bg.add("M", "I", value=1.0).add("B", "R", law="c*f*abs(f)", params={"c": 0.3})
    for tail, head in [("F", "J"), ("J", "M"), ("J", "B")]:
        bg.connect(tail, head)
    with pytest.raises(ModelError, match="not linear in the co-energies"):
        _derive(bg).port_hamiltonian()
    soft = BondGraph("soft").add("J", "0").add("C1", "C", value=1.0).add("R1", "R", law="f + f**5")
    soft.connect("J", "C1")
    soft.connect("J", "R1")  # the resistor's flow is the law's inverse, which has no closed form
    implicit = _derive(soft)
    assert implicit.algebraic
    with pytest.raises(ModelError, match="solved numerically"):
        implicit.port_hamiltonian()
    coenergy = derive_equations(load_model("rlc_series"), coordinates="coenergy")
    with pytest.raises(ModelError, match="co-energy variables"):
        coenergy.port_hamiltonian()


# -- hand-derived forms ---------------------------------------------------------------------
def series_rlc() -> BondGraph:
    bg = BondGraph("rlc").add("V", "Se", input="u_V").add("J", "1")
    bg.add("R1", "R", value=2.0).add("L1", "I", value=0.5).add("C1", "C", value=0.1)
    for tail, head in [("V", "J"), ("J", "R1"), ("J", "L1"), ("J", "C1")]:
        bg.connect(tail, head)
    return bg


def test_series_rlc_by_hand() -> None:
    # One current i = p/L through all: dp/dt = u - R i - q/C, dq/dt = i.
    # H = p^2/(2L) + q^2/(2C), grad H = (i, v_C): M = [[-R, -1], [1, 0]].
    form = _derive(series_rlc()).port_hamiltonian()
    p, q, R, L, C, u = sympy.symbols("L1.p C1.q R1 L1 C1 u_V", real=True)
    assert _is_zero(form.H - (p**2 / (2 * L) + q**2 / (2 * C)))
    assert sympy.Matrix([[0, -1], [1, 0]]) == form.J
    assert sympy.Matrix([[R, 0], [0, 0]]) == form.R
    assert sympy.Matrix([[1], [0]]) == form.G
    assert list(form.grad_H) == [p / L, q / C]
    assert form.outputs == ("V.f",) and _is_zero(form.output_rhs[0] - p / L)
    assert form.input_symbols == (u,)


def mass_spring_damper() -> BondGraph:
    bg = BondGraph("msd", parameters={"m": 2.0, "k": 50.0, "b": 0.4})
    bg.add("F", "Se", input="F").add("J", "1")
    bg.add("M", "I", value="m").add("K", "C", value="1/k").add("B", "R", value="b")
    for tail, head in [("F", "J"), ("J", "M"), ("J", "K"), ("J", "B")]:
        bg.connect(tail, head)
    return bg


def test_mass_spring_damper_by_hand() -> None:
    # v = p/m, spring force k q: dp/dt = F - b v - k q, dq/dt = v; H = p^2/(2m) + k q^2/2.
    form = _derive(mass_spring_damper()).port_hamiltonian()
    p, q, m, k, b = sympy.symbols("M.p K.q m k b", real=True)
    assert form.states == ("M.p", "K.q")
    assert _is_zero(form.H - (p**2 / (2 * m) + k * q**2 / 2))
    assert [sympy.simplify(g) for g in form.grad_H] == [p / m, k * q]
    assert sympy.Matrix([[0, -1], [1, 0]]) == form.J
    assert sympy.Matrix([[b, 0], [0, 0]]) == form.R
    assert sympy.Matrix([[1], [0]]) == form.G
    assert form.outputs == ("F.f",)


def test_nonlinear_spring_energy_is_the_integral_of_its_law() -> None:
    # e = k q + k3 q^3: the energy is k q^2/2 + k3 q^4/4, and its gradient the law.
    _, form = _form("nonlinear_spring")
    q, k, k3 = sympy.symbols("K.q K.k K.k3", real=True)  # the spring K's own constants
    p, M, B = sympy.symbols("M.p M B", real=True)
    assert _is_zero(form.H - (p**2 / (2 * M) + k * q**2 / 2 + k3 * q**4 / 4))
    assert _is_zero(form.grad_H[1] - (k * q + k3 * q**3))
    assert sympy.Matrix([[0, -1], [1, 0]]) == form.J and sympy.Matrix([[B, 0], [0, 0]]) == form.R


def test_reversed_source_bond_gives_a_negative_output_and_the_form_is_immutable() -> None:
    form = _derive(load_model("dc_motor")).port_hamiltonian()
    bg = load_model("dc_motor")
    (bond,) = bg.bonds_of("TL")
    assert bond.head == "TL" and form.outputs[1] == "-TL.f"  # the load torque takes power out
    with pytest.raises(dataclasses.FrozenInstanceError):
        form.H = sympy.Integer(0)  # type: ignore[misc]


def test_latex_uses_the_engine_symbol_names() -> None:
    from bondgraph.render.latex import symbol_names

    eqs = _derive(series_rlc())
    text = eqs.port_hamiltonian().latex()
    names = symbol_names(eqs)
    assert text.startswith("\\begin{aligned}") and "\\nabla H" in text and "G &=" in text
    assert names[eqs.state_symbols[0]] in text and names[eqs.state_symbols[1]] in text


# -- the energy balance along simulated trajectories ----------------------------------------
def ladder(sections: int, seed: int) -> BondGraph:
    """A random RLC ladder: a source, then per section a series R-L and a shunt C (with a leak R)."""
    rng = np.random.default_rng(seed)
    bg = BondGraph(f"ladder{sections}_{seed}").add("V", "Se", input="u")
    previous = "V"
    for k in range(sections):
        series, shunt = f"S{k}", f"P{k}"
        bg.add(series, "1").add(f"R{k}", "R", value=float(rng.uniform(0.2, 2.0)))
        bg.add(f"L{k}", "I", value=float(rng.uniform(0.2, 2.0)))
        bg.add(shunt, "0").add(f"C{k}", "C", value=float(rng.uniform(0.2, 2.0)))
        bg.connect(previous, series)
        bg.connect(series, f"R{k}")
        bg.connect(series, f"L{k}")
        bg.connect(series, shunt)
        bg.connect(shunt, f"C{k}")
        if rng.uniform() < 0.5:
            bg.add(f"G{k}", "R", value=float(rng.uniform(1.0, 10.0)))
            bg.connect(shunt, f"G{k}")
        previous = shunt
    return bg


def _balance(eqs: bondgraph.StateEquations, seed: int) -> None:
    """H(T) - H(0) = integral of (-grad H^T R grad H + y^T u) dt, and y is what the sources see."""
    form = eqs.port_hamiltonian()
    values = _values(form)
    x, u = list(eqs.state_symbols), list(eqs.input_symbols)
    numbers = {s: sympy.Float(v) for s, v in values.items()}
    def vectorised(expression: sympy.Expr) -> object:
        return sympy.lambdify([x, u], sympy.sympify(expression).xreplace(numbers), modules="numpy")

    H = vectorised(form.H)
    power = vectorised(-(form.grad_H.T * form.R * form.grad_H)[0] + (
        (form.output_rhs.T * sympy.Matrix(u))[0] if u else 0))
    conjugate = [vectorised(y) for y in form.output_rhs]
    rates = np.abs(np.linalg.eigvals(eqs.linearize().A))
    end = min(3.0, 300.0 / max(1.0, float(rates.max(initial=1.0))))
    times = end * np.linspace(0.0, 1.0, 2001) ** 2  # finer at the start, where a random state decays fast
    rng = np.random.default_rng(seed)
    signals = {name: f"{rng.uniform(0.5, 2):.3f}*sin({rng.uniform(1, 5):.3f}*t) + {rng.uniform(-1, 1):.3f}"
               for name in eqs.inputs}
    x0 = rng.normal(size=len(x))
    with_outputs = derive_equations(eqs.model, outputs=list(form.outputs)) if u else eqs
    result = simulate(with_outputs, times, x0=x0, u=signals, method="DOP853", rtol=1e-11, atol=1e-12)

    def along(function: object) -> np.ndarray:
        value = function(list(result.x), list(result.u))  # type: ignore[operator]
        return np.broadcast_to(np.asarray(value, dtype=float), times.shape)

    energy, power_in = along(H), along(power)
    change, integral = energy[-1] - energy[0], simpson(power_in, x=times)
    scale = float(simpson(np.abs(power_in), x=times) + np.abs(energy).max())
    assert abs(change - integral) <= 1e-6 * scale, (eqs.model.name, change, integral)
    if u:
        seen = np.array([along(y) for y in conjugate])
        np.testing.assert_allclose(seen, result.y, rtol=1e-9, atol=1e-9 * max(1.0, float(np.abs(seen).max())))


@pytest.mark.parametrize("name", with_form("quarter_car", "tilt_mechanism", "tilt_mechanism_components",
                                           "tilt_mechanism_paper", "tilt_mechanism_position", "tilt_mechanism_rigid"))
def test_energy_balance_of_the_bundled_models(name: str) -> None:
    eqs, _ = _form(name)
    _balance(eqs, seed=len(name))


@pytest.mark.parametrize(("sections", "seed"), [(1, 0), (2, 1), (3, 2), pytest.param(4, 3, marks=pytest.mark.slow)])
def test_energy_balance_of_random_ladders(sections: int, seed: int) -> None:
    eqs = _derive(ladder(sections, seed))
    form = eqs.port_hamiltonian()
    assert len(eqs.states) == 2 * sections and not form.J.free_symbols & set(eqs.state_symbols)
    values = _values(form)
    r = np.array(form.R.xreplace(values), dtype=float)
    assert np.linalg.eigvalsh(r).min() >= -1e-12
    _balance(eqs, seed)
