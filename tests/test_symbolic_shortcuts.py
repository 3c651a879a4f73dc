"""The fast paths of the symbolic stages give what the general sympy route gives.

Each shortcut (LaTeX of a linear form without ``expand`` and ``collect``, a
monomial left as its own factoring, a Jacobian entry read off a product, one
LaTeX printer for the whole block, the fraction-free solution of coupled
algebraic loops) is checked against sympy's own operation on many
expressions, and the results on the benchmark models against matrices derived
by hand (nodal analysis of the resistive ladder, the junction equations of the
chain). No timings here.
"""

from __future__ import annotations

import random

import pytest
import sympy

import bondgraph
from benchmarks.models import chain, coupled_loops
from bondgraph.derive import budget
from bondgraph.derive.equations import jacobian
from bondgraph.derive.symbolic import fraction_free_solution
from bondgraph.render import latex as render

SYMBOLS = (
    *sympy.symbols("a b c R1 I1 C2", real=True),
    *sympy.symbols("x y", positive=True),
    sympy.Symbol("z"),
    sympy.Symbol("motor.K", real=True),
)
NUMBERS = (
    sympy.Integer(1), sympy.Integer(-1), sympy.Integer(2), sympy.Rational(-3, 2), sympy.Rational(7, 3),
    sympy.Float(0.5), sympy.Float(-2.25), sympy.Float(1.0), sympy.Float(-1.0),
)
OTHERS = (sympy.sin(SYMBOLS[0]), sympy.sqrt(SYMBOLS[3]), SYMBOLS[0] + SYMBOLS[4], sympy.pi, sympy.sqrt(2))


def random_monomial(rng: random.Random, exponents: tuple[int, ...] = (1, 1, 1, -1, 2, -2)) -> sympy.Expr:
    factors = [rng.choice(NUMBERS)] if rng.random() < 0.7 else []
    factors += [rng.choice(SYMBOLS) ** rng.choice(exponents) for _ in range(rng.randint(0, 4))]
    return sympy.Mul(*factors)


def random_term(rng: random.Random) -> sympy.Expr:
    """A monomial, sometimes times a function, a sum or an irrational number."""
    term = random_monomial(rng)
    return term * rng.choice(OTHERS) if rng.random() < 0.3 else term


def random_sum(rng: random.Random, terms: int = 5) -> sympy.Expr:
    return sympy.Add(*(random_term(rng) for _ in range(rng.randint(1, terms))))


def random_linear_form(rng: random.Random, variables: tuple[sympy.Symbol, ...]) -> sympy.Expr:
    """Coefficients times variables (now and then squared, inverted, twice, or times a function)."""
    terms = []
    for _ in range(rng.randint(1, 6)):
        term = random_monomial(rng, (1, -1, 2)).xreplace({v: 2 for v in variables})
        if rng.random() < 0.8:
            term *= rng.choice(variables) ** rng.choice((1, 1, 1, 1, 1, 1, 2, -1))
        if rng.random() < 0.1:
            term *= rng.choice(variables)
        if rng.random() < 0.1:
            term *= rng.choice(OTHERS)
        terms.append(term)
    return sympy.Add(*terms)


# -- budget: monomials, their factoring and their coefficients ---------------------------------
@pytest.mark.slow
def test_a_monomial_is_its_own_factoring() -> None:
    rng = random.Random(1)
    for _ in range(600):
        monomial = random_monomial(rng, (1, -1, 2, -2, 3))
        assert budget.is_monomial(monomial)
        assert sympy.srepr(budget.factor(monomial)) == sympy.srepr(sympy.factor(monomial))


@pytest.mark.parametrize("expression", [
    sympy.sin(SYMBOLS[0]), SYMBOLS[0] + 1, sympy.sqrt(SYMBOLS[1]), SYMBOLS[1] ** SYMBOLS[2],
    2 * SYMBOLS[0] * (SYMBOLS[1] + 1), sympy.sqrt(2) * SYMBOLS[0], sympy.pi, sympy.I * SYMBOLS[0],
])
def test_what_is_not_a_monomial(expression: sympy.Expr) -> None:
    assert not budget.is_monomial(expression)


def test_factoring_still_factors_a_sum() -> None:
    a, b = SYMBOLS[:2]
    assert budget.factor(a * b + a) == a * (b + 1)


@pytest.mark.slow
def test_the_coefficient_of_a_factor_is_the_independent_part() -> None:
    rng = random.Random(2)
    checked = 0
    for _ in range(800):
        term = random_term(rng)
        for symbol in sorted(term.free_symbols, key=str):
            coefficient = budget.coefficient(term, symbol)
            independent, dependent = term.as_independent(symbol, as_Add=False)
            if coefficient is None:
                assert dependent != symbol
                continue
            checked += 1
            assert dependent == symbol
            assert sympy.srepr(coefficient) == sympy.srepr(independent)
    assert checked > 300


def test_a_factor_elsewhere_in_the_term_has_no_coefficient() -> None:
    x = SYMBOLS[6]
    assert budget.coefficient(x * sympy.sin(x), x) is None
    assert budget.coefficient(x**2, x) is None
    assert budget.coefficient(x, x) == 1
    assert budget.coefficient(-3 * x / 2, x) == sympy.Rational(-3, 2)


def test_the_expanded_size_of_a_sum_of_monomials_counts_its_terms() -> None:
    a, b, c = SYMBOLS[:3]
    assert budget.expanded_terms(a / b + 2 * c - b**2 / c) == 3
    assert budget.expanded_terms(a / (b + c) + c) == 4  # the sum in the denominator multiplies


# -- Jacobians ----------------------------------------------------------------------------------
def test_jacobian_rows_match_sympy_differentiation() -> None:
    rng = random.Random(3)
    columns = list(SYMBOLS[:6])
    rows = [random_sum(rng) for _ in range(30)]
    found = jacobian(rows, columns)
    expected = sympy.Matrix(rows).jacobian(columns)
    for i in range(len(rows)):
        for j in range(len(columns)):
            assert sympy.expand(found[i, j] - expected[i, j]) == 0


# -- LaTeX ----------------------------------------------------------------------------------------
@pytest.mark.slow
def test_linear_parts_are_what_collect_finds() -> None:
    rng = random.Random(4)
    variables = SYMBOLS[5:]
    positions = {symbol: k for k, symbol in enumerate(variables)}
    shortcut = 0
    for _ in range(400):
        expression = random_linear_form(rng, variables)
        fast = render._linear_parts(expression, positions)
        general = render._collected_parts(expression, positions)
        if fast is None:
            continue
        shortcut += 1
        assert general is not None
        assert fast.keys() == general.keys()
        for key in fast:
            assert sympy.srepr(fast[key]) == sympy.srepr(general[key])
    assert shortcut > 100


def test_linear_parts_leave_powers_of_a_variable_to_sympy() -> None:
    x, y = SYMBOLS[6], SYMBOLS[7]
    positions = {x: 0, y: 1}
    assert render._linear_parts(x**2 + y, positions) is None
    assert render._linear_parts(x / y + 1, positions) == {x: 1 / y, sympy.Integer(1): 1}
    assert render._linear_parts(y / x, positions) is None  # filed under 1/x by collect


@pytest.mark.slow
def test_one_printer_writes_what_sympy_latex_writes() -> None:
    rng = random.Random(5)
    names = {SYMBOLS[6]: r"q_{C}", SYMBOLS[-1]: r"\mathrm{motor.}K"}
    printer = render._Printer(names)
    for _ in range(200):
        expression = random_sum(rng)
        assert printer.doprint(expression) == sympy.latex(expression, symbol_names=names)


def test_a_large_matrix_lists_its_nonzero_entries_row_by_row() -> None:
    rng = random.Random(6)
    size = render.DENSE_LIMIT + 3
    entries = {(rng.randrange(size), rng.randrange(size)): random_monomial(rng) for _ in range(40)}
    entries = {key: value for key, value in entries.items() if value != 0}
    matrix = sympy.ImmutableSparseMatrix(size, size, entries)
    printer = render._Printer({})
    text = render._matrix("A", matrix, {}, printer.doprint, budget.factor)
    expected = [
        f"A_{{{i + 1},{j + 1}}} = {sympy.latex(budget.factor(matrix[i, j]))}"
        for i in range(size) for j in range(size) if matrix[i, j] != 0
    ]
    assert text.endswith(" \\text{ with nonzero entries } " + ",\\ ".join(expected))


def chain_rates_by_hand(n: int) -> list[sympy.Expr]:
    """The junction equations of ``chain(n)``: storage k on junction s_k, RL on the last."""
    u = sympy.Symbol("u", real=True)
    states, values = [], []
    for k in range(1, n + 1):
        kind = "I" if k % 2 else "C"
        state = sympy.Symbol(f"{kind}{k}.{'p' if k % 2 else 'q'}", real=True)
        states.append(state)
        values.append(state / sympy.Symbol(f"{kind}{k}", real=True))  # I: flow, C: effort
    RL = sympy.Symbol("RL", real=True)
    rates = []
    for k in range(1, n + 1):
        before = u if k == 1 else values[k - 2]
        after = values[k] if k < n else 0
        if k % 2:  # 1-junction: the effort in drives the inertia, its resistor and the next node
            R = sympy.Symbol(f"R{k}", real=True)
            loss = R * values[k - 1] + (RL * values[k - 1] if k == n else 0)
            rates.append(before - loss - after)
        else:  # 0-junction: the flow in feeds the compliance and the next cell
            rates.append(before - after - (values[k - 1] / RL if k == n else 0))
    return rates


@pytest.mark.parametrize("n", [2, 5, 14])
def test_the_chain_latex_is_its_junction_equations(n: int) -> None:
    eqs = bondgraph.derive_equations(chain(n))
    names = render.symbol_names(eqs)
    variables = [*eqs.state_symbols, *eqs.input_symbols]
    text = eqs.latex()
    for rate in chain_rates_by_hand(n):
        parts = sympy.collect(sympy.expand(rate), variables, evaluate=False)
        terms = []
        for key in [v for v in variables if v in parts] + ([1] if 1 in parts else []):
            coefficient = sympy.factor(parts[key])
            sign = "- " if coefficient.could_extract_minus_sign() else "+ "
            magnitude = -coefficient if sign == "- " else coefficient
            written = names.get(key, sympy.latex(key)) if key != 1 else ""
            factor = sympy.latex(magnitude, symbol_names=names)
            shown = written if magnitude == 1 and key != 1 else f"{factor} {written}"
            terms.append(sign + shown.strip())
        row = " ".join(terms).removeprefix("+ ")
        assert f" &= {row}" in text
    A = eqs.symbolic_matrices().A
    expected = sympy.Matrix(chain_rates_by_hand(n)).jacobian(list(eqs.state_symbols))
    assert expected.applyfunc(sympy.expand) == A


def test_the_chain_latex_lists_its_band_of_a() -> None:
    n = render.DENSE_LIMIT + 2
    eqs = bondgraph.derive_equations(chain(n))
    text = eqs.latex()
    A = sympy.Matrix(chain_rates_by_hand(n)).jacobian(list(eqs.state_symbols))
    names = render.symbol_names(eqs)
    listed = [
        f"A_{{{i + 1},{j + 1}}} = {sympy.latex(sympy.factor(A[i, j]), symbol_names=names)}"
        for i in range(n) for j in range(n) if A[i, j] != 0
    ]
    assert f"A &\\in \\mathbb{{R}}^{{{n} \\times {n}}} \\text{{ with nonzero entries }} " + ",\\ ".join(listed) in text


# -- the fraction-free solution of coupled loops ---------------------------------------------------
@pytest.mark.slow
def test_fraction_free_solution_solves_the_system() -> None:
    rng = random.Random(7)
    a, b, c, d = sympy.symbols("a b c d", positive=True)
    pool = [a, b, c, d, 1 / a, a / b, 2, sympy.Rational(1, 3), a + b, 1 / (c + d)]
    for size in (1, 3, 4):
        for _ in range(5):
            matrix = sympy.Matrix(size, size, lambda i, j: rng.choice(pool) + (3 if i == j else 0))
            vector = sympy.Matrix(size, 1, lambda i, j: rng.choice(pool))
            point = exact_values(matrix.free_symbols | vector.free_symbols, rng)
            if matrix.xreplace(point).det() == 0:
                continue
            solution = fraction_free_solution(matrix, vector)
            assert solution is not None
            residual = matrix * sympy.Matrix(solution) - vector
            assert residual.xreplace(point) == sympy.zeros(size, 1)


@pytest.mark.parametrize("entry", [sympy.Float(0.5), sympy.sin(sympy.Symbol("t")), sympy.sqrt(2)])
def test_fraction_free_solution_leaves_inexact_entries_to_elimination(entry: sympy.Expr) -> None:
    x = sympy.Symbol("x")
    matrix = sympy.Matrix([[entry + x, 1, 0], [1, 2, 1], [0, 1, 3]])
    assert fraction_free_solution(matrix, sympy.Matrix([x, 0, 1])) is None


def test_the_common_monomial_of_the_solution_is_divided_out() -> None:
    a, b, c = sympy.symbols("a b c", positive=True)
    matrix = sympy.Matrix([[1 / a, 1 / b, 0], [0, 1 / b, 1 / c], [1 / a, 0, 1 / c]])
    solution = fraction_free_solution(matrix, sympy.Matrix([1, 1, 1]))
    assert solution is not None
    assert [sympy.cancel(x) for x in solution] == [a / 2, b / 2, c / 2]
    assert all(sympy.fraction(x)[1] == 2 for x in solution)  # a*b*c is gone from every term


def ladder_rates_by_hand(loops: int) -> tuple[list[sympy.Expr], list[sympy.Symbol]]:
    """Nodal analysis of ``coupled_loops(loops)``: the node potentials between Ca and Cb, solved.

    L carries the source current i = p/L through R0 into node 0 at Va = qa/Ca;
    series resistors Rs_k join node k-1 to node k, shunt resistors Rp_k go
    from node k to ground; the last node (loops + 1) is Cb's, at Vb = qb/Cb.
    KCL at the inner nodes 1..loops is a tridiagonal conductance system.
    """
    real = {"real": True}
    p, qa, qb, u = (sympy.Symbol(name, **real) for name in ("L.p", "Ca.q", "Cb.q", "u"))
    L, R0, Ca, Cb = (sympy.Symbol(name, **real) for name in ("L", "R0", "Ca", "Cb"))
    Rs = [sympy.Symbol(f"Rs{k}", **real) for k in range(1, loops + 2)]
    Rp = [sympy.Symbol(f"Rp{k}", **real) for k in range(1, loops + 2)]
    Va, Vb = qa / Ca, qb / Cb
    G = sympy.zeros(loops, loops)
    injected = sympy.zeros(loops, 1)
    for k in range(loops):
        G[k, k] = 1 / Rs[k] + 1 / Rp[k] + 1 / Rs[k + 1]
        if k > 0:
            G[k, k - 1] = -1 / Rs[k]
        if k + 1 < loops:
            G[k, k + 1] = -1 / Rs[k + 1]
    injected[0] += Va / Rs[0]
    injected[loops - 1] += Vb / Rs[loops]
    V = list(G.LUsolve(injected))
    current = p / L
    rates = [
        u - R0 * current - Va,
        current - (Va - V[0]) / Rs[0],
        (V[-1] - Vb) / Rs[loops] - Vb / Rp[loops],
    ]
    return rates, [p, qa, qb]


def exact_values(symbols: set[sympy.Symbol], rng: random.Random) -> dict[sympy.Symbol, sympy.Rational]:
    return {s: sympy.Rational(rng.randint(1, 40), rng.randint(1, 40)) for s in sorted(symbols, key=str)}


@pytest.mark.parametrize("loops", [1, pytest.param(2, marks=pytest.mark.slow)])
def test_small_ladders_match_nodal_analysis_exactly(loops: int) -> None:
    eqs = bondgraph.derive_equations(coupled_loops(loops))
    rates, states = ladder_rates_by_hand(loops)
    assert list(eqs.state_symbols) == states
    A = eqs.symbolic_matrices().A
    expected = sympy.Matrix(rates).jacobian(states)
    rng = random.Random(loops)
    for _ in range(4):
        point = exact_values(A.free_symbols | expected.free_symbols, rng)
        assert A.xreplace(point) == expected.xreplace(point)


@pytest.mark.slow
@pytest.mark.parametrize("loops", [3, 4])
def test_larger_ladders_solved_fraction_free_match_nodal_analysis(loops: int) -> None:
    eqs = bondgraph.derive_equations(coupled_loops(loops))
    assert [loop.variables for loop in eqs.loops] and len(eqs.loops[0].variables) == loops
    rates, states = ladder_rates_by_hand(loops)
    A = eqs.symbolic_matrices().A
    expected = sympy.Matrix(rates).jacobian(states)
    rng = random.Random(loops)
    for _ in range(4):  # rational functions equal at exact random points: each entry compared exactly
        point = exact_values(A.free_symbols | expected.free_symbols, rng)
        assert A.xreplace(point) == expected.xreplace(point)
    B = eqs.symbolic_matrices().B
    assert sympy.Matrix([1, 0, 0]) == B


def test_the_ladder_solution_is_polynomials_over_one_denominator() -> None:
    eqs = bondgraph.derive_equations(coupled_loops(4))
    (loop,) = eqs.loops
    denominators = {sympy.fraction(x)[1] for x in loop.solution}
    assert len(denominators) == 1
    (denominator,) = denominators
    assert denominator.is_Add and all(budget.is_monomial(t) for t in denominator.args)
    assert not eqs.singular_where
