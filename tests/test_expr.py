"""Tests of the whitelisted expression parser, bondgraph.expr."""

from __future__ import annotations

import re

import pytest
import sympy
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from limits import counted
from sympy.core.cache import clear_cache

from bondgraph.errors import ModelFileError
from bondgraph.expr import (
    MAX_DEPTH,
    MAX_EXPONENT,
    MAX_LENGTH,
    TIME,
    expression_names,
    parse_expression,
)
from bondgraph.functions import FUNCTIONS

a, b, c, k, k3, q, x, y, z = sympy.symbols("a b c k k3 q x y z")
theta, ell = sympy.symbols("theta l")


def rejects(text: str, pattern: str, **kwargs: object) -> ModelFileError:
    with pytest.raises(ModelFileError, match=pattern) as info:
        parse_expression(text, **kwargs)  # type: ignore[arg-type]
    return info.value


class TestValues:
    @pytest.mark.parametrize(
        ("text", "expected"),
        [
            ("k*q + k3*q**3", k * q + k3 * q**3),
            ("-x**2", -(x**2)),
            ("-2**2", sympy.Integer(-4)),
            ("(-2)**2", sympy.Integer(4)),
            ("2**3**2", sympy.Integer(512)),
            ("8/4/2", sympy.Integer(1)),
            ("1-2-3", sympy.Integer(-4)),
            ("2*3+4*5", sympy.Integer(26)),
            ("2*(3+4)*5", sympy.Integer(70)),
            ("a^2", a**2),
            ("a^b^c", a ** (b**c)),
            ("2**-1", sympy.Rational(1, 2)),
            ("x**-y", x ** (-y)),
            ("2*-3", sympy.Integer(-6)),
            ("+x", x),
            ("x - -y", x + y),
            ("--x", x),
            ("a/b*c", a * c / b),
            ("a-b+c", a - b + c),
            ("l*sin(theta)", ell * sympy.sin(theta)),
            ("pi*t", sympy.pi * TIME),
            ("E*I + e", sympy.Symbol("E") * sympy.Symbol("I") + sympy.Symbol("e")),
            ("I8.p/I8", sympy.Symbol("I8.p") / sympy.Symbol("I8")),
            ("Jr.f*_k", sympy.Symbol("Jr.f") * sympy.Symbol("_k")),
            (" \tx\n + 1 ", x + 1),
        ],
    )
    def test_parses_to(self, text: str, expected: sympy.Expr) -> None:
        assert parse_expression(text) == expected

    @pytest.mark.parametrize(
        ("text", "value"),
        [("3", 3), (".5", 0.5), ("1.5e-3", 0.0015), ("1E3", 1000.0), ("2.", 2.0), ("1.e2", 100.0)],
    )
    def test_numbers(self, text: str, value: float) -> None:
        parsed = parse_expression(text)
        assert parsed.is_Number
        assert float(parsed) == value
        assert isinstance(parsed, sympy.Integer) == ("." not in text and "e" not in text.lower())

    def test_integers_stay_exact(self) -> None:
        assert parse_expression("1/3") == sympy.Rational(1, 3)
        assert isinstance(parse_expression("2**3**2"), sympy.Integer)

    @pytest.mark.parametrize(
        ("text", "expected"),
        [
            ("sin(x)", sympy.sin(x)),
            ("cos(x)", sympy.cos(x)),
            ("tan(x)", sympy.tan(x)),
            ("asin(x)", sympy.asin(x)),
            ("acos(x)", sympy.acos(x)),
            ("atan(x)", sympy.atan(x)),
            ("atan2(y, x)", sympy.atan2(y, x)),
            ("sinh(x)", sympy.sinh(x)),
            ("cosh(x)", sympy.cosh(x)),
            ("tanh(x)", sympy.tanh(x)),
            ("exp(-x)", sympy.exp(-x)),
            ("log(x)", sympy.log(x)),
            ("sqrt(x)", sympy.sqrt(x)),
            ("abs(x)", sympy.Abs(x)),
            ("sign(x)", sympy.sign(x)),
            ("min(a, b, c)", sympy.Min(a, b, c)),
            ("max(a, b)", sympy.Max(a, b)),
            ("max(x, 2, 3)", sympy.Max(x, 3)),
            ("min(min(x, y), z)", sympy.Min(x, y, z)),
            ("max(x, x)", x),
            ("max(1, 2)", sympy.Integer(2)),
            ("heaviside(x)", sympy.Heaviside(x, 1)),
            ("heaviside(0)", sympy.Integer(1)),
            ("abs(-3)", sympy.Integer(3)),
        ],
    )
    def test_functions(self, text: str, expected: sympy.Expr) -> None:
        assert parse_expression(text) == expected

    def test_function_table(self) -> None:
        assert set(FUNCTIONS) == {
            "sin",
            "cos",
            "tan",
            "asin",
            "acos",
            "atan",
            "atan2",
            "sinh",
            "cosh",
            "tanh",
            "exp",
            "log",
            "sqrt",
            "abs",
            "sign",
            "min",
            "max",
            "heaviside",
        }
        with pytest.raises(TypeError):
            FUNCTIONS["eval"] = eval  # type: ignore[index]

    def test_step_starts_at_its_time(self) -> None:
        step = parse_expression("2*heaviside(t-0.1)")
        assert step.subs(TIME, 0.05) == 0
        assert step.subs(TIME, 0.1) == 2
        assert step.subs(TIME, 0.2) == 2

    def test_time_symbol(self) -> None:
        assert sympy.Symbol("t") == TIME
        assert parse_expression("t") is TIME

    def test_names_mapping(self) -> None:
        state = sympy.Symbol("x_state", real=True)
        parsed = parse_expression("k*x", names={"x": state, "k": sympy.Float(2.0)})
        assert parsed == 2.0 * state
        assert parse_expression("t + pi", names={"t": x, "pi": y}) == TIME + sympy.pi

    def test_mapped_constants_are_checked_like_literals(self) -> None:
        g = {"g": sympy.Float(10.0)}
        assert parse_expression("g**2", names=g) == sympy.Float(100.0)
        rejects("g**400", r"the power 'g\*\*400' would be about 1e400", names=g)
        rejects("exp(g*100)", r"exp\(g\*100\) would overflow", names=g)

    def test_allowed_names_pass(self) -> None:
        parsed = parse_expression("k*q + sin(pi*t)", names={"q": x}, allowed={"k"})
        assert parsed == k * x + sympy.sin(sympy.pi * TIME)

    def test_deterministic(self) -> None:
        text = "k*q + k3*q**3 - max(a, b)/sqrt(c) + heaviside(t - 1)"
        assert sympy.srepr(parse_expression(text)) == sympy.srepr(parse_expression(text))

    def test_limits_are_inclusive(self) -> None:
        assert parse_expression("(" * MAX_DEPTH + "x" + ")" * MAX_DEPTH) == x
        assert parse_expression("-" * MAX_DEPTH + "x") == x
        assert parse_expression(f"x**{MAX_EXPONENT}") == x**MAX_EXPONENT
        assert parse_expression("10**300") == sympy.Integer(10) ** 300
        assert parse_expression("x" * MAX_LENGTH) == sympy.Symbol("x" * MAX_LENGTH)

    def test_complex_constants_are_refused(self) -> None:
        for text in ("sqrt(-1)", "sin(sqrt(-1)*700)"):
            with pytest.raises(ModelFileError, match="expected a real expression"):
                parse_expression(text)


class TestNames:
    def test_first_use_order_without_constants_or_functions(self) -> None:
        text = "I8.p/I8 + A*sin(w*t + pi) + w + e"
        assert expression_names(text) == ("I8.p", "I8", "A", "w", "e")

    def test_no_names(self) -> None:
        assert expression_names("2*sin(pi*t)") == ()

    def test_checks_the_text(self) -> None:
        with pytest.raises(ModelFileError, match=r"column 3 .*element 'K' law|element 'K' law.*column 3"):
            expression_names("x y", where="element 'K' law")


WHERE = "models/x.yaml line 7, element 'K' law"


class TestRejections:
    @pytest.mark.parametrize(
        ("text", "pattern"),
        [
            ("x.__class__", r"name 'x\.__class__' contains '__' at column 1"),
            ("().__class__", r"empty parentheses '\(\)' at column 1"),
            ("(x).__class__", r"attribute access '\.__class__' at column 4"),
            ("x .y", r"attribute access '\.y' at column 3"),
            ("x + .", r"stray '\.' at column 5"),
            ("__import__('os')", r"'__import__' is not an allowed function at column 1"),
            ("eval(x)", r"'eval' is not an allowed function at column 1 of 'eval\(x\)'; allowed: abs, acos"),
            ("exec(x)", r"'exec' is not an allowed function"),
            ("open(x)", r"'open' is not an allowed function"),
            (
                "2*foo(x)",
                r"unknown function 'foo' at column 3 of '2\*foo\(x\)'; allowed: abs, acos, .*heaviside",
            ),
            ("(x)(y)", r"'\(x\)' is not a function name and cannot be called at column 4"),
            ("2(x)", r"'2' is not a function name .* at column 2"),
            ("x y", r"unexpected 'y' at column 3.*expected an operator or the end"),
            ("x)", r"unmatched '\)' at column 2"),
            ("x +", r"missing operand at column 4.*expected a number"),
            ("x * / y", r"unexpected '/' at column 5"),
            ("(x+1", r"unclosed '\(' at column 1.*expected a matching '\)'"),
            ("sin(x", r"unclosed '\(' at column 4"),
            ("sin(x y)", r"unexpected 'y' at column 7.*expected an operator, ',' or '\)'"),
            ("x,y", r"',' outside a function call at column 2"),
            ("sin(x,)", r"unexpected '\)' at column 7"),
            ("sin(x, y)", r"sin\(\) called with 2 arguments at column 1.*expected exactly 1 argument"),
            ("sin()", r"sin\(\) called with 0 arguments.*expected exactly 1 argument"),
            ("atan2(x)", r"atan2\(\) called with 1 argument.*expected exactly 2 arguments"),
            ("min(x)", r"min\(\) called with 1 argument.*expected at least 2 arguments"),
            ("sin + 1", r"function 'sin' used without arguments at column 1"),
            ("lambda x: x", r"'lambda' is a Python keyword, not a name at column 1"),
            ("import os", r"'import' is a Python keyword"),
            ("x if y else z", r"'if' is a Python keyword.* at column 3"),
            ("not x", r"'not' is a Python keyword"),
            ("x and y", r"'and' is a Python keyword"),
            ("x or y", r"'or' is a Python keyword"),
            ("class", r"'class' is a Python keyword"),
            ("def", r"'def' is a Python keyword"),
            ("return", r"'return' is a Python keyword"),
            ("yield", r"'yield' is a Python keyword"),
            ("for", r"'for' is a Python keyword"),
            ("eval", r"'eval' is a Python keyword"),
            ("exec + 1", r"'exec' is a Python keyword"),
            ("if.p", r"'if' in 'if\.p' is a Python keyword"),
            ("x.", r"name 'x\.' has an empty part"),
            ("a..b", r"name 'a\.\.b' has an empty part"),
            ("2x", r"malformed number '2x' at column 1.*write '2\*x'"),
            ("1.2.3", r"malformed number '1\.2\.3'"),
            ("1e", r"malformed number '1e'"),
            ("1e999", r"number '1e999' is not finite at column 1"),
            ("1" * 400, r"number '1111.*'\.\.\. is not finite"),
            ("1/0", r"division by zero \('0'\) at column 2"),
            ("x/(y-y)", r"division by zero \('\(y-y\)'\) at column 2"),
            ("0**-1", r"division by zero in '0\*\*-1' at column 1"),
            ("log(0)", r"'log\(0\)' is not finite at column 1"),
            ("tan(pi/2)", r"'tan\(pi/2\)' is not finite"),
            ("min(sqrt(-1), 1)", r"'min\(sqrt\(-1\), 1\)' cannot be evaluated"),
        ],
    )
    def test_rejected(self, text: str, pattern: str) -> None:
        rejects(text, pattern)

    @pytest.mark.parametrize(
        ("text", "char", "column"),
        [
            ("'x'", "'", 1),
            ('"x"', '"', 1),
            ("x[0]", "[", 2),
            ("x]", "]", 2),
            ("{x}", "{", 1),
            ("}", "}", 1),
            ("a; b", ";", 2),
            ("a: b", ":", 2),
            ("a = b", "=", 3),
            ("a == b", "=", 3),
            ("x@y", "@", 2),
            ("!x", "!", 1),
            ("x\\y", "\\", 2),
            ("x # comment", "#", 3),
            ("x & y", "&", 3),
            ("x | y", "|", 3),
            ("~x", "~", 1),
            ("x % 2", "%", 3),
            ("x < y", "<", 3),
            ("x > y", ">", 3),
            ("$x", "$", 1),
            ("x`", "`", 2),
            ("x?", "?", 2),
        ],
    )
    def test_characters(self, text: str, char: str, column: int) -> None:
        rejects(text, rf"character {re.escape(repr(char))} is not allowed at column {column}")

    @pytest.mark.parametrize(
        ("text", "column"), [("é", 1), ("x·y", 2), ("x²", 2), ("x\u00a0+ 1", 2), ("٣", 1)]
    )
    def test_non_ascii(self, text: str, column: int) -> None:
        rejects(text, rf"non-ASCII character .* \(U\+[0-9A-F]{{4}}\) at column {column}")

    def test_where_is_in_the_message(self) -> None:
        error = rejects("k*q )", r"unmatched '\)' at column 5", where=WHERE)
        assert error.message.startswith(WHERE + ": ")
        assert "'k*q )'" in error.message

    def test_unknown_name_lists_what_is_allowed(self) -> None:
        rejects(
            "k*q + p",
            r"element 'K' law: unknown name 'p' at column 7 .*; allowed: k, pi, q, t$",
            names={"q": x},
            allowed=["k"],
            where="element 'K' law",
        )

    def test_allowed_listing_is_truncated(self) -> None:
        allowed = [f"p{i:02d}" for i in range(30)]
        error = rejects("zz", r"unknown name 'zz'.*\(and 12 more\)", allowed=allowed)
        assert "p00, p01" in error.message
        assert "p25" not in error.message

    @pytest.mark.parametrize("text", ["", "   ", "\n\t"])
    def test_empty(self, text: str) -> None:
        rejects(text, r"^element 'K' law: empty expression; expected", where="element 'K' law")

    def test_not_text(self) -> None:
        rejects(3, r"expected an expression as text, got int")  # type: ignore[arg-type]

    def test_too_long(self) -> None:
        rejects(
            "x" * (MAX_LENGTH + 1),
            rf"{WHERE}: expression is 2001 characters long; expected at most 2000",
            where=WHERE,
        )

    def test_fifty_megabytes_rejected_at_once(self) -> None:
        # refused by its length alone: no more work than for a text one character too long
        counts, messages = [], []
        for length in (MAX_LENGTH + 1, 50_000_000, MAX_LENGTH + 1):
            text = "(" * length
            with counted() as work, pytest.raises(ModelFileError) as caught:
                parse_expression(text)
            counts.append(work.calls)
            messages.append(caught.value.message)
        assert counts[1] == counts[2], counts  # the first one warms what the refusal uses
        assert "expression is 50000000 characters long; expected at most 2000 characters" in messages[1]

    @pytest.mark.parametrize(
        "text",
        [
            "(" * (MAX_DEPTH + 1) + "x" + ")" * (MAX_DEPTH + 1),
            "-" * (MAX_DEPTH + 1) + "x",
            "sin(" * (MAX_DEPTH + 1) + "x" + ")" * (MAX_DEPTH + 1),
            "**".join(["x"] * (MAX_DEPTH + 2)),
            "(" * 1000,
            "-" * 1999 + "x",
        ],
    )
    def test_too_deep(self, text: str) -> None:
        rejects(text, rf"nesting deeper than {MAX_DEPTH} levels at column \d+")

    @pytest.mark.parametrize(
        ("text", "pattern"),
        [
            ("9**9**9**9", r"the exponent '9\*\*9' is too large at column 7"),
            ("2**100000", r"the exponent '100000' is too large at column 4.*at most 1000"),
            ("10.0**400", r"the power '10\.0\*\*400' would be about 1e400 at column 1"),
            ("10**301", r"the power '10\*\*301' would be about 1e301"),
            ("0.01**-600", r"the power '0\.01\*\*-600' would be about 1e1200"),
            ("10**-400", r"would be about 1e-400"),
            ("(2*pi)**999", r"the power '\(2\*pi\)\*\*999' would be about 1e797"),
            ("x**100000", r"the exponent '100000' is too large at column 4"),
            (f"x**{MAX_EXPONENT + 1}", r"the exponent '1001' is too large"),
            ("x**(-2000)", r"the exponent '\(-2000\)' is too large"),
            ("x**(1000*pi)", r"the exponent '\(1000\*pi\)' is too large"),
            ("(x**1000)**1000", r"the power '\(x\*\*1000\)\*\*1000' has exponent 1000000"),
            ("sqrt(-1)**100000", r"the exponent '100000' is too large"),
            ("(-1)**(sqrt(-1)*-1000)", r"would be about 1e1364"),
            ("1e300*1e300", r"the value of '1e300\*1e300' is too large at column 1"),
            ("exp(1000.0)", r"exp\(1000\.0\) would overflow at column 5"),
            ("exp(exp(exp(1000.0)))", r"exp\(1000\.0\) would overflow at column 13"),
            ("exp(exp(10))", r"exp\(exp\(10\)\) would overflow"),
            ("cosh(-800)", r"cosh\(-800\) would overflow"),
            ("sin(sqrt(-1)*1e308)", r"sin\(sqrt\(-1\)\*1e308\) would overflow.*imaginary part"),
            ("sin(exp(709)*exp(709))", r"the argument 'exp\(709\)\*exp\(709\)' of sin\(\) is too large"),
            ("sin(sin(sqrt(-1)*700))", r"sin\(sin\(sqrt\(-1\)\*700\)\) would overflow"),
        ],
    )
    def test_huge_values(self, text: str, pattern: str) -> None:
        # refused from the sizes of its parts, never computed: a few thousand calls (at most about
        # 7 000 with empty caches), where working out 9**9**9**9 or exp(exp(exp(1000))) would not end
        clear_cache()
        with counted() as work:
            rejects(text, pattern)
        assert work.calls < 20_000


class TestSpeed:
    def test_long_expression_is_parsed_in_linear_work(self) -> None:
        """Twice the text, about twice the calls (1.7 times, with sympy's caches emptied first): linear
        work, where a parser that rescans what it has read would make four times as many."""
        pieces = ["k1*x", "k2*y**2", "sin(w*t)", "exp(-x/tau)", "max(x, y)", "(a - b)/c", "I8.p/I8", "0.5"]

        def calls(length: int) -> int:
            text = ""
            while len(text) < length - 20:
                text += pieces[len(text) % len(pieces)] + ("+", "-", "*")[len(text) % 3]
            clear_cache()
            with counted() as work:
                parse_expression(text + "1")
            return work.calls

        parse_expression("k*q + sin(x)")
        growth = calls(MAX_LENGTH) / calls(MAX_LENGTH // 2)
        assert growth < 3.0, f"{MAX_LENGTH} characters took {growth:.2f} times the calls of {MAX_LENGTH // 2}"


SYMBOLS = {name: sympy.Symbol(name) for name in ("x", "y", "k3", "I8.p", "Jr.f", "E")}
POINT = {
    SYMBOLS["x"]: sympy.Float("0.731"),
    SYMBOLS["y"]: sympy.Float("-1.291"),
    SYMBOLS["k3"]: sympy.Float("2.117"),
    SYMBOLS["I8.p"]: sympy.Float("0.389"),
    SYMBOLS["Jr.f"]: sympy.Float("-0.573"),
    SYMBOLS["E"]: sympy.Float("1.613"),
    TIME: sympy.Float("0.257"),
}
ATOM, POWER, UNARY, PRODUCT, SUM = 5, 4, 3, 2, 1
Node = tuple[str, sympy.Expr, int]


def _wrap(node: Node, minimum: int) -> str:
    text, _, precedence = node
    return text if precedence >= minimum else f"({text})"


def _binary(parts: tuple[Node, str, Node]) -> Node:
    left, op, right = parts
    if op in "+-":
        text = f"{_wrap(left, SUM)} {op} {_wrap(right, PRODUCT)}"
        return text, left[1] + right[1] if op == "+" else left[1] - right[1], SUM
    text = f"{_wrap(left, PRODUCT)}{op}{_wrap(right, UNARY)}"
    return text, left[1] * right[1] if op == "*" else left[1] / right[1], PRODUCT


def _negate(node: Node) -> Node:
    return "-" + _wrap(node, UNARY), -node[1], UNARY


def _power(parts: tuple[Node, int, str]) -> Node:
    base, exponent, op = parts
    return f"{base[0]}{op}{exponent}", base[1] ** sympy.Integer(exponent), POWER


def _call(parts: tuple[str, Node]) -> Node:
    name, arg = parts
    return f"{name}({arg[0]})", FUNCTIONS[name].symbolic(arg[1]), ATOM


def _call2(parts: tuple[str, Node, Node]) -> Node:
    name, first, second = parts
    function = FUNCTIONS[name].symbolic
    if name == "atan2" or (first[1].is_number and second[1].is_number):
        expected = function(first[1], second[1])
    else:
        expected = function(first[1], second[1], evaluate=False)
    return f"{name}({first[0]}, {second[0]})", expected, ATOM


_leaves = st.one_of(
    st.integers(0, 20).map(lambda i: (str(i), sympy.Integer(i), ATOM)),
    st.sampled_from(["0.5", "1.5e-3", ".25", "2.0", "3e2"]).map(lambda s: (s, sympy.Float(float(s)), ATOM)),
    st.sampled_from(sorted(SYMBOLS)).map(lambda n: (n, SYMBOLS[n], ATOM)),
    st.just(("t", TIME, ATOM)),
    st.just(("pi", sympy.pi, ATOM)),
)


def _extend(children: st.SearchStrategy[Node]) -> st.SearchStrategy[Node]:
    return st.one_of(
        st.tuples(children, st.sampled_from(["+", "-", "*", "/"]), children).map(_binary),
        children.map(_negate),
        st.tuples(_leaves, st.integers(-2, 3), st.sampled_from(["**", "^"])).map(_power),
        st.tuples(st.sampled_from(["sin", "cos", "atan", "abs", "tanh"]), children).map(_call),
        st.tuples(st.sampled_from(["max", "min", "atan2"]), children, children).map(_call2),
    )


_expressions = st.recursive(_leaves, _extend, max_leaves=12)


def _value(expr: sympy.Expr) -> complex:
    return complex(expr.xreplace(POINT).evalf(30))


@pytest.mark.slow
@settings(
    max_examples=100, deadline=None, database=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
@given(_expressions)
def test_round_trip(node: Node) -> None:
    text, expected, _ = node
    assume(not expected.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo))
    expected_value = _value(expected)
    assume(abs(expected_value) < 1e12)
    parsed = parse_expression(text)
    if parsed != expected:
        assert abs(_value(parsed) - expected_value) <= 1e-9 * max(1.0, abs(expected_value)), text


@pytest.mark.parametrize(
    ("text", "found"),
    [
        ("sqrt(-1)", "complex value 1.0*I"),
        ("log(-2)", "complex value 0.693147180559945 + 3.14159265358979*I"),
        ("asin(2)", "complex value"),
        ("2*sqrt(-4)*x", "imaginary unit"),
    ],
)
def test_a_complex_constant_is_refused_where_it_is_written(text: str, found: str) -> None:
    with pytest.raises(ModelFileError, match=re.escape(found)) as caught:
        parse_expression(text, where="element 'T' modulus")
    assert str(caught.value).startswith("element 'T' modulus: ") and "expected a real expression" in str(caught.value)


def test_real_constants_built_from_complex_steps_are_kept() -> None:
    assert parse_expression("sqrt(-1)**2") == -1
    assert parse_expression("acos(0.5)") == pytest.approx(float(sympy.pi / 3))


def test_a_keyword_after_a_dot_is_part_of_a_hierarchical_name() -> None:
    """A component's port may be called ``in`` (``gear.in.f``); only a name's first part is read as Python."""
    expression = parse_expression("gear.in.f + 2*belt.if")
    assert {s.name for s in expression.free_symbols} == {"gear.in.f", "belt.if"}
    assert expression_names("gear.in.f") == ("gear.in.f",)
