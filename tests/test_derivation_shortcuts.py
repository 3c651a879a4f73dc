"""The fast paths of the symbolic derivation: a law parsed at its state, sums and products negated directly.

Each gives the equations, origins and checks the general path gives.
"""

import random

import pytest
import sympy

from bondgraph import BondGraph, derive_equations
from bondgraph.derive.domains import LawOrigin, restricted_nodes
from bondgraph.derive.symbolic import SympyAlgebra
from bondgraph.derive.symbols import SymbolTable
from bondgraph.errors import ModelFileError
from bondgraph.expr import _complex_value, parse_expression, parse_expression_names


def S(name):
    return sympy.Symbol(name, real=True)


def hardening_ladder(law="2.0*q + 0.5*q**3", params=None, parameters=None):
    """``u -> 1[I1, R1] -> 0[C2 with law] -> 1[I3, R3] -> RL``: two inertias around one spring."""
    bg = BondGraph("ladder", parameters=parameters or {})
    bg.add("E", "Se", input="u").add("s1", "1").add("I1", "I", value=1.5).add("R1", "R", value=0.3)
    bg.add("s2", "0").add("C2", "C", law=law, params=params or {})
    bg.add("s3", "1").add("I3", "I", value=2.5).add("R3", "R", value=0.7).add("RL", "R", value=1.0)
    for a, b in [("E", "s1"), ("s1", "I1"), ("s1", "R1"), ("s1", "s2"), ("s2", "C2"), ("s2", "s3"),
                 ("s3", "I3"), ("s3", "R3"), ("s3", "RL")]:
        bg.connect(a, b)
    return bg


def ladder_rates(spring_effort):
    """The ladder's rates written by hand from the junction laws, with the spring's effort given."""
    p1, p3, u = S("I1.p"), S("I3.p"), S("u")
    f1, f3 = p1 / S("I1"), p3 / S("I3")
    return [u - S("R1") * f1 - spring_effort, f1 - f3, spring_effort - S("R3") * f3 - S("RL") * f3]


def test_a_hardening_spring_gives_the_rates_written_by_hand():
    eqs = derive_equations(hardening_ladder())
    q = S("C2.q")
    assert eqs.states == ("I1.p", "C2.q", "I3.p")
    assert list(eqs.rhs) == ladder_rates(sympy.Float(2.0) * q + sympy.Float(0.5) * q**3)


@pytest.mark.parametrize(
    ("law", "params", "effort"),
    [
        # a state named in the law: parsed the two-step way, it still means that state
        ("2.0*q + 0.1*I1.p", None, lambda q: sympy.Float(2.0) * q + sympy.Float(0.1) * S("I1.p")),
        # a local parameter given as an expression of a shared one
        ("k*q", {"k": "3*a"}, lambda q: 3 * S("a") * q),
        # numeric local parameters are the element's own symbols
        ("k*q + k3*q**3", {"k": 4.0, "k3": 1.0}, lambda q: S("C2.k") * q + S("C2.k3") * q**3),
    ],
)
def test_laws_with_states_or_parameters_give_the_rates_written_by_hand(law, params, effort):
    eqs = derive_equations(hardening_ladder(law, params, parameters={"a": 2.0}))
    assert list(eqs.rhs) == ladder_rates(effort(S("C2.q")))


def table_and_spring(law, params=None):
    bg = hardening_ladder(law, params, parameters={"a": 2.0})
    table = SymbolTable.of(bg.validate(), ["I1.p", "C2.q", "I3.p"])
    return table, bg.element("C2"), table.states["C2.q"]


LAWS = [
    "2.0*q + 0.5*q**3",
    "0.1*q + 0.2*q + 0.3*q",  # floats that combine, in the order written
    "q*q/q + 1.5e-3",
    "(q + 1)**2 - q**2",
    "k*q + k3*q**3",
    "sin(k - q) + abs(k - q) + sign(q - k)",
    "sqrt(q**2 + 1) + log(1 + q**2) + q**0.5 + q**(1/3)",
    "tanh(q/k) + exp(-q) + 2**q",
    "min(q, k) + max(q, 2.0)",
    "heaviside(q - k)*q + t*q + u",
    "q - q + 5.0",
    "-(-q)**3/k",
]


@pytest.mark.parametrize("law", LAWS)
def test_parsing_at_the_state_equals_parsing_then_substituting(law):
    table, spring, state = table_and_spring(law)
    two_step, symbol = table.law(spring, "law")
    direct = table.law_at(spring, "law", state)
    assert direct is not None
    assert sympy.srepr(direct) == sympy.srepr(two_step.xreplace({symbol: state}))


@pytest.mark.parametrize(("law", "params"), [("2.0*q + I1.p", None), ("k*q", {"k": "3*a"})])
def test_a_law_that_may_hold_its_state_otherwise_is_not_parsed_at_it(law, params):
    table, spring, state = table_and_spring(law, params)
    assert table.law_at(spring, "law", state) is None


def test_a_restricted_function_of_a_law_parsed_at_the_state_keeps_its_origin():
    eqs = derive_equations(hardening_ladder("q + sqrt(q + 4.0)"))
    q = S("C2.q")
    (guard,) = eqs.domains
    assert guard.node == sympy.sqrt(q + sympy.Float(4.0))
    assert guard.condition == "x >= 0"
    assert guard.origin == LawOrigin("C2", "q + sqrt(q + 4.0)")


def test_restricted_nodes_come_in_sympy_order_and_only_where_the_domain_can_be_left():
    e, k = S("e"), S("k")
    expression = sympy.sqrt(e) + sympy.log(e) + e**3 + 1 / e + sympy.sqrt(k) + sympy.asin(e / 2)
    expected = sorted(
        [(sympy.sqrt(e), e, "x >= 0"), (sympy.log(e), e, "x > 0"), (sympy.asin(e / 2), e / 2, "-1 <= x <= 1")],
        key=lambda found: sympy.default_sort_key(found[0]),
    )
    assert [(node, argument, domain.text) for node, argument, domain in restricted_nodes(expression, {e})] == expected


def test_parse_expression_names_gives_the_expression_and_the_names_written():
    a, b = sympy.Symbol("a"), sympy.Symbol("b")
    expression, names = parse_expression_names("b*sin(t) + a.x/a + b", names={"a": a})
    assert expression == b * sympy.sin(sympy.Symbol("t")) + sympy.Symbol("a.x") / a + b
    assert names == ("b", "a.x", "a")


@pytest.mark.parametrize(
    ("number", "expected"),
    [
        (sympy.Integer(-7), complex(-7.0)),
        (sympy.Rational(1, 3), complex(1 / 3)),
        (sympy.Float(0.1), complex(0.1)),
        (sympy.sqrt(2), complex(2**0.5)),
        (sympy.I + 1, complex(1.0, 1.0)),
    ],
)
def test_complex_value_of_a_constant(number, expected):
    assert _complex_value(number) == expected


@pytest.mark.parametrize("text", ["q**1000", "q**(-1000)", "q**(1999/2)", "2.0**q", "q**0.5"])
def test_exponents_within_the_limit_are_accepted(text):
    parse_expression(text)


@pytest.mark.parametrize("text", ["q**1001", "q**(-1000.5)", "q**(2003/2)", "2**1000", "10.0**400"])
def test_exponents_and_powers_beyond_the_limit_are_refused(text):
    with pytest.raises(ModelFileError, match=r"too large|would be about"):
        parse_expression(text)


def test_a_spring_in_integral_causality_has_its_law_parsed_once_at_its_state(monkeypatch):
    two_step = []
    original = SymbolTable.law

    def law(self, element, law_field):
        two_step.append(element.name)
        return original(self, element, law_field)

    monkeypatch.setattr(SymbolTable, "law", law)
    derive_equations(hardening_ladder())
    assert two_step == []
    derive_equations(hardening_ladder("2.0*q + 0.1*I1.p"))
    assert two_step == ["C2"]


def test_a_spring_with_an_offset_gives_the_rates_written_by_hand():
    # the junctions subtract the spring's effort: its sum is negated term by term, constant first
    q = S("C2.q")
    eqs = derive_equations(hardening_ladder("0.25 + 2.0*q - 0.5*q**3"))
    assert list(eqs.rhs) == ladder_rates(sympy.Float(0.25) + sympy.Float(2.0) * q - sympy.Float(0.5) * q**3)


def drawn_expressions(count, kind, seed=7):
    """``count`` expressions of sympy class ``kind`` drawn from sums, products, functions and powers."""
    x, y, z, k, w = S("x"), S("y"), S("z"), S("k"), sympy.Symbol("w")
    generator = random.Random(seed)
    atoms = [x, y, z, k, w, sympy.Integer(3), sympy.Rational(1, 2), sympy.Float(0.1), sympy.Float(-2.5)]
    unary = [sympy.sin, sympy.sqrt, sympy.Abs, sympy.exp, lambda a: a**2, lambda a: a**-1, lambda a: -a]
    drawn = []
    while len(drawn) < count:
        expr = generator.choice(atoms)
        for _ in range(generator.randint(1, 6)):
            other = generator.choice(atoms)
            step = generator.randrange(4)
            if step == 0:
                expr = expr + other
            elif step == 1:
                expr = expr - other * generator.choice(atoms)
            elif step == 2:
                expr = expr * other
            else:
                expr = generator.choice(unary)(expr) * other
        if isinstance(expr, kind):
            drawn.append(expr)
    return drawn


def sums():
    """Sums of every kind of term a derivation meets, and some it should leave to sympy."""
    x, y, z, k = S("x"), S("y"), S("z"), S("k")
    plain = sympy.Symbol("w")
    fixed = [
        x + 2, x - sympy.Float(2.5), 2 * x + 3 * y, -x - y, x * y - sympy.Float(3.0) * z,
        sympy.sqrt(2) * x + 1, 2**x - 1, 1 / sympy.sqrt(2) + x, sympy.sin(x) - sympy.Abs(y),
        sympy.Min(x, y) + 1, x / 2 - y / 3, sympy.Float(-1.0) * x + sympy.Float(1.0) * y,
        sympy.oo + x, x + sympy.I, x * (y + 1) + z, sympy.Mul(2, x + y, evaluate=False) + z,
        sympy.Add(x, x, evaluate=False), k * x**3 / (1 + y**2) - sympy.exp(-x) + plain,
        sympy.Rational(-7, 3) + x * y * z - sympy.Float(1e-300) * x**2, sympy.pi + x, sympy.E * x - y,
    ]
    return fixed + drawn_expressions(120, sympy.Add)


@pytest.mark.slow
def test_a_negated_sum_is_the_one_sympy_forms():
    algebra = SympyAlgebra(hardening_ladder().validate(), [])
    for total in sums():
        assert sympy.srepr(algebra.negative(total)) == sympy.srepr(-1 * total), total


def products():
    """Products of every kind of factor a derivation meets, and some it should leave to sympy."""
    x, y, k = S("x"), S("y"), S("k")
    fixed = [
        2 * x, -x, sympy.Float(-1.5) * x * y, sympy.Float(2.0) * x**3, k * x / y, x * sympy.sin(y),
        sympy.sqrt(2) * x, 2**x * y, sympy.I * x, sympy.oo * x, -sympy.Rational(3, 4) * x * (x + y),
        sympy.Mul(2, x + y, evaluate=False), sympy.exp(x) * y, sympy.Abs(x) / k, (-2) ** x * y, sympy.E * x,
    ]
    return fixed + drawn_expressions(120, sympy.Mul, seed=11)


@pytest.mark.slow
def test_a_negated_product_is_the_one_sympy_forms():
    algebra = SympyAlgebra(hardening_ladder().validate(), [])
    for product in products():
        assert sympy.srepr(algebra.negative(product)) == sympy.srepr(-1 * product), product
