"""The function table (bondgraph.functions): its records against sympy and numpy, and its readers.

Each record is checked against independent sources: its numpy function
against its sympy function at random points of its domain, its slope against
central differences and against sympy's derivative, its kink, domain,
monotonicity, range and growth against the numbers numpy computes, its C
spelling against numpy once compiled. Then every stage that reads the table
is checked to accept exactly the table's functions, and the sources to list
function names, and form difference quotients, in one place only.
"""

from __future__ import annotations

import ctypes
import functools
import math
import re
import shutil
import subprocess
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import pytest
import sympy

import bondgraph
from bondgraph import BondGraph, derive_equations
from bondgraph.derive.derivatives import derivative
from bondgraph.derive.domains import restricted_nodes
from bondgraph.derive.equations import vanishing_denominators
from bondgraph.errors import ModelFileError
from bondgraph.export.modelica import ModelicaPrinter
from bondgraph.export.names import C_KEYWORDS, MODELICA_KEYWORDS
from bondgraph.export.printing import C99Printer
from bondgraph.expr import parse_expression
from bondgraph.functions import (
    CENTRAL_STEP,
    CORNER,
    DECREASING,
    EACH_INCREASING,
    FORWARD_STEP,
    FUNCTIONS,
    INCREASING,
    STEP,
    TIE,
    Domain,
    Function,
    Quotient,
    difference_quotient,
    difference_step,
    function_of,
)
from bondgraph.numeric import numeric_model, parameter_values, tape_linearization

PACKAGE = Path(bondgraph.__file__).resolve().parent
RNG_SEED = 26
X, Y, Z = sympy.symbols("x y z", real=True)
ALL = sorted(FUNCTIONS)
ONE_ARGUMENT = [name for name in ALL if FUNCTIONS[name].arity == (1, 1)]


def arguments_of(function: Function) -> int:
    """How many arguments the checks give: the fewest, and three for a function of any number."""
    return 3 if function.variadic else function.arity[0]


def inside(function: Function, count: int, rng: np.random.Generator, margin: float = 0.0) -> np.ndarray:
    """``count`` random points strictly inside the domain (``margin`` away from its ends)."""
    domain = function.domain
    if domain is None:
        return rng.uniform(-3.0, 3.0, count)
    low = domain.low + margin if math.isfinite(domain.low) else -3.0
    high = domain.high - margin if math.isfinite(domain.high) else low + 5.0
    return rng.uniform(low + 1e-3, high - 1e-3, count)


def wide(function: Function) -> np.ndarray:
    """Points spread over the whole domain, out to a million where it is unbounded."""
    domain = function.domain
    if domain is None:
        return np.concatenate([np.linspace(-10.0, 10.0, 2001), [-1e6, -1e3, 1e3, 1e6]])
    if math.isinf(domain.high):
        start = [] if domain.strict else [domain.low]
        return np.concatenate([start, domain.low + np.logspace(-8, 6, 400)])
    return np.linspace(domain.low, domain.high, 2001)


def sympy_value(function: Function, point: Sequence[float]) -> float:
    value = complex(function.symbolic(*(sympy.Float(v) for v in point)).evalf(30))
    assert value.imag == 0.0
    return value.real


@pytest.mark.parametrize("name", ALL)
def test_each_numpy_function_agrees_with_its_sympy_function_inside_its_domain(name: str) -> None:
    function = FUNCTIONS[name]
    rng = np.random.default_rng(RNG_SEED)
    columns = [inside(function, 25, rng) for _ in range(arguments_of(function))]
    for point in zip(*columns):
        expected = sympy_value(function, point)
        assert float(function.numeric(*point)) == pytest.approx(expected, rel=1e-12, abs=1e-15), point


@pytest.mark.parametrize("name", [n for n in ALL if FUNCTIONS[n].kink in (CORNER, STEP)])
def test_the_value_at_a_kink_is_sympy_s(name: str) -> None:
    function = FUNCTIONS[name]
    assert float(function.numeric(0.0)) == sympy_value(function, [0.0])


SLOPED = [name for name in ALL if FUNCTIONS[name].slope is not None]


@pytest.mark.parametrize("name", SLOPED)
def test_each_slope_agrees_with_a_central_difference_and_with_sympy(name: str) -> None:
    function = FUNCTIONS[name]
    assert function.slope is not None
    points = inside(function, 25, np.random.default_rng(RNG_SEED), margin=0.05)
    points = points[np.abs(points) > 1e-3]  # off the kinks at 0
    if name == "tan":
        points = points[np.abs(points) < 1.3]  # off the poles
    values = function.numeric(points)
    slopes = function.slope(points, values)
    h = 1e-6 * (1.0 + np.abs(points))
    central = (function.numeric(points + h) - function.numeric(points - h)) / (2 * h)
    np.testing.assert_allclose(slopes, central, rtol=1e-6, atol=1e-8)
    d = sympy.diff(function.symbolic(X), X)
    by_sympy = [float(d.subs(X, sympy.Float(p)).evalf()) for p in points]
    np.testing.assert_allclose(slopes, by_sympy, rtol=1e-12, atol=1e-15)


def one_sided_slopes(value: Callable[[float], float], at: float, h: float = 1e-7) -> tuple[float, float]:
    return (value(at) - value(at - h)) / h, (value(at + h) - value(at)) / h


@pytest.mark.parametrize("name", ALL)
def test_the_kink_is_where_the_slope_or_the_value_jumps(name: str) -> None:
    function = FUNCTIONS[name]
    if function.kink is None:  # smooth: one-sided slopes agree inside the domain
        rest = (0.7,) * (arguments_of(function) - 1)
        for a in inside(function, 5, np.random.default_rng(RNG_SEED), margin=0.05):
            left, right = one_sided_slopes(lambda v: float(function.numeric(v, *rest)), float(a))
            assert left == pytest.approx(right, rel=1e-4, abs=1e-4)
        return
    if function.kink == TIE:  # min(x, 0.5, 2) and max(x, 0.5, -2) at x = 0.5
        other = 2.0 if name == "min" else -2.0
        left, right = one_sided_slopes(lambda v: float(function.numeric(v, 0.5, other)), 0.5)
        assert {round(left), round(right)} == {0, 1}
        return
    h = 1e-9
    before, after = float(function.numeric(-h)), float(function.numeric(h))
    if function.kink == CORNER:  # continuous, the slope jumps from -1 to 1
        assert before == pytest.approx(after, abs=1e-8)
        assert one_sided_slopes(lambda v: float(function.numeric(v)), 0.0) == pytest.approx((-1.0, 1.0))
    else:  # STEP: the value jumps, the slope is 0 on either side
        assert abs(after - before) >= 1.0
        assert one_sided_slopes(lambda v: float(function.numeric(v)), 0.5) == (0.0, 0.0)
    assert function.slope is not None and float(function.slope(np.float64(0.0), function.numeric(0.0))) == 0.0


@pytest.mark.parametrize("name", ONE_ARGUMENT)
def test_the_domain_is_where_the_function_is_real(name: str) -> None:
    function = FUNCTIONS[name]
    with np.errstate(all="ignore"):
        values = function.numeric(wide(function))
        assert np.all(~np.isnan(values))
        domain = function.domain
        if domain is None:
            return
        outside = [domain.low - 1e-9, domain.low - 1.0]
        if math.isfinite(domain.high):
            outside += [domain.high + 1e-9, domain.high + 1.0]
        assert np.all(np.isnan(function.numeric(np.array(outside))))
        ends = [e for e in (domain.low, domain.high) if math.isfinite(e)]
        assert all(np.isfinite(function.numeric(e)) != domain.strict for e in ends)


def test_a_domain_reads_as_its_condition_and_contains_what_it_says() -> None:
    positive, unit = Domain(0.0, strict=True), Domain(-1.0, 1.0)
    assert (positive.text, unit.text, Domain(high=2.0).text) == ("x > 0", "-1 <= x <= 1", "x <= 2")
    assert [positive.contains(v) for v in (0.0, 1e-300, math.inf, math.nan)] == [False, True, True, False]
    assert unit.contains(np.array([-1.0, 1.0, 1.5])).tolist() == [True, True, False]
    k = sympy.Symbol("k", positive=True)
    assert positive.surely_contains(k) and not positive.surely_contains(k - 1)
    assert unit.surely_contains(sympy.Rational(1, 2)) and not unit.surely_contains(k / (1 + k))


@pytest.mark.parametrize("name", ONE_ARGUMENT)
def test_the_monotonicity_is_that_of_the_numbers(name: str) -> None:
    function = FUNCTIONS[name]
    with np.errstate(all="ignore"):
        points = wide(function)
        points = points[np.abs(points) <= 10.0]
        steps = np.diff(function.numeric(points))
    if function.monotone == INCREASING:
        assert np.all(steps > 0)
    elif function.monotone == DECREASING:
        assert np.all(steps < 0)
    else:  # neither strictly increasing nor strictly decreasing on its domain
        assert function.monotone is None
        assert np.any(steps <= 0) and np.any(steps >= 0)


@pytest.mark.parametrize("name", [n for n in ALL if FUNCTIONS[n].monotone == EACH_INCREASING])
def test_min_and_max_increase_in_each_argument(name: str) -> None:
    function = FUNCTIONS[name]
    grid = np.linspace(-2.0, 2.0, 41)
    for other in (-1.0, 0.3, 1.5):
        for values in (function.numeric(grid, other), function.numeric(other, grid)):
            assert np.all(np.diff(values) >= 0) and np.any(np.diff(values) > 0)


@pytest.mark.parametrize("name", ALL)
def test_the_bounds_hold_and_are_reached(name: str) -> None:
    function = FUNCTIONS[name]
    points = wide(function)
    with np.errstate(all="ignore"):
        if function.arity == (1, 1):
            values = function.numeric(points)
        else:
            few = np.concatenate([points[:: max(1, points.size // 60)], points[-4:]])  # the far ends too
            first, second = np.meshgrid(few, few)
            values = function.numeric(first.ravel(), second.ravel(), *([0.25] * (arguments_of(function) - 2)))
    values = values[np.isfinite(values) | np.isinf(values)]
    if function.bounds is None:
        assert np.max(np.abs(values)) > 10.0
        return
    low, high = (float(b) for b in function.bounds)
    assert np.all(values >= low) and np.all(values <= high)
    assert np.min(values) == pytest.approx(low, abs=2e-3) and np.max(values) == pytest.approx(high, abs=2e-3)


@pytest.mark.parametrize("name", [n for n in ONE_ARGUMENT if FUNCTIONS[n].domain is None and FUNCTIONS[n].kink is None])
def test_the_growth_is_where_a_double_overflows(name: str) -> None:
    function = FUNCTIONS[name]
    growth = function.growth
    with np.errstate(all="ignore"):
        for part, unit in (("real", 1.0), ("imaginary", 1j)):
            for side in (1.0, -1.0):
                assert np.isfinite(function.numeric(side * 700.0 * unit))
                grows = growth is not None and growth.part == part and (side > 0 or growth.both_sides)
                assert np.isfinite(function.numeric(side * 720.0 * unit)) != grows, (part, side)


# -- the readers of the table ---------------------------------------------------------------------


def written(name: str) -> str:
    arguments = ["x", "y", "z"][: arguments_of(FUNCTIONS[name])]
    return f"{name}({', '.join(arguments)})"


@pytest.mark.parametrize("name", ALL)
def test_the_parser_builds_each_function_of_the_table(name: str) -> None:
    function = FUNCTIONS[name]
    symbols = sympy.symbols("x y z")[: arguments_of(function)]
    built = parse_expression(written(name))
    expected = function.symbolic(*symbols, evaluate=False) if function.variadic else function.symbolic(*symbols)
    assert built == expected
    assert function_of(built) is function or (name == "sqrt" and built.is_Pow)


@pytest.mark.parametrize("name", ["asinh", "acosh", "atanh", "erf", "floor", "ceiling", "log10", "cbrt", "gamma",
                                  "Abs", "Heaviside", "Min", "fabs", "pow"])
def test_the_parser_refuses_every_other_function_and_lists_the_table(name: str) -> None:
    with pytest.raises(ModelFileError) as caught:
        parse_expression(f"{name}(x)")
    assert f"unknown function {name!r}" in caught.value.message
    assert caught.value.message.endswith("allowed: " + ", ".join(sorted(FUNCTIONS)))


def c_library(tmp: Path) -> ctypes.CDLL:
    """Every function of the table, as C99Printer writes it, compiled into ``f_<name>(x, y, z)``."""
    compiler = shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")
    if compiler is None:
        pytest.skip("no C compiler")
    printer = C99Printer({"strict": True})
    lines = ["#include <math.h>"]
    for name in ALL:
        function = FUNCTIONS[name]
        node = function.symbolic(*(X, Y, Z)[: arguments_of(function)])
        lines.append(f"double f_{name}(double x, double y, double z) {{ return {printer.doprint(node)}; }}")
    source, library = tmp / "table.c", tmp / "table.so"
    source.write_text("\n".join(lines) + "\n")
    subprocess.run([compiler, "-std=c99", "-pedantic", "-Werror", "-shared", "-fPIC", "-o", str(library),
                    str(source), "-lm"], check=True, capture_output=True)
    return ctypes.CDLL(str(library))


def test_the_c_spellings_compute_the_numpy_values(tmp_path: Path) -> None:
    library = c_library(tmp_path)
    rng = np.random.default_rng(RNG_SEED)
    for name in ALL:
        function = FUNCTIONS[name]
        compiled = getattr(library, f"f_{name}")
        compiled.restype, compiled.argtypes = ctypes.c_double, [ctypes.c_double] * 3
        count = arguments_of(function)
        columns = [np.concatenate([inside(function, 12, rng), [0.0] if function.domain is None else []])
                   for _ in range(count)]
        for point in zip(*columns):
            padded = [*point, 0.0, 0.0][:3]
            assert compiled(*padded) == pytest.approx(float(function.numeric(*point)), rel=1e-14, abs=1e-300), name


#: The built-in mathematical functions of the Modelica Language Specification 3.5 (sections 3.7.1-3.7.3).
MODELICA_BUILT_INS = frozenset([
    "abs", "sign", "sqrt", "div", "mod", "rem", "ceil", "floor", "integer", "min", "max", "sum", "product",
    "sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sinh", "cosh", "tanh", "exp", "log", "log10",
])


@pytest.mark.parametrize("name", ALL)
def test_the_exporters_spell_each_function_of_the_table(name: str) -> None:
    function = FUNCTIONS[name]
    node = function.symbolic(*(X, Y, Z)[: arguments_of(function)])
    arguments = ["x", "y", "z"][: arguments_of(function)]
    assert C99Printer({"strict": True}).doprint(node) == function.spell(function.c, arguments)
    modelica = ModelicaPrinter({"strict": True}).doprint(node)
    assert modelica == function.spell(function.modelica, arguments)
    assert not re.search(r"\*\*|\?|fabs|fmin|fmax|pow\(", modelica)
    called = set(re.findall(r"([A-Za-z_]\w*)\(", modelica))
    assert called <= MODELICA_BUILT_INS and called <= MODELICA_KEYWORDS
    assert set(re.findall(r"([A-Za-z_]\w*)\(", function.c)) <= C_KEYWORDS  # no model name may take them


OTHERS = {"b": 0.4, "c": -0.3}  # the arguments after the first of a law of several


def derived(name: str, first: str, params: dict[str, float]) -> bondgraph.StateEquations:
    """A flow source filling a C whose law is ``name(first, b, c ...)``; its output C1.e is the law at the state."""
    count = arguments_of(FUNCTIONS[name])
    others = list(OTHERS)[: count - 1]
    law = f"{name}({', '.join([first, *others])})"
    bg = BondGraph("law").add("S", "Sf", input="u").add("J", "0")
    bg.add("C1", "C", law=law, params={**params, **{k: OTHERS[k] for k in others}})
    bg.connect("S", "J")
    bg.connect("J", "C1")
    return derive_equations(bg, outputs=["C1.e"])


@pytest.mark.parametrize("name", ALL)
def test_the_numeric_model_evaluates_each_function_of_the_table_as_numpy_does(name: str) -> None:
    function = FUNCTIONS[name]
    model = numeric_model(derived(name, "q", {}))
    rest = list(OTHERS.values())[: arguments_of(function) - 1]
    for q in inside(function, 6, np.random.default_rng(RNG_SEED)):
        expected = float(function.numeric(q, *rest))
        assert float(model.output(0.0, np.array([q]), np.array([0.0]))[0]) == pytest.approx(expected, rel=1e-13)


@pytest.mark.parametrize("name", ALL)
def test_the_tape_holds_the_functions_of_one_argument_with_the_table_s_slopes(name: str) -> None:
    function = FUNCTIONS[name]
    eqs = derived(name, "q + a", {"a": 1.0})
    values = dict(parameter_values(eqs))
    at = 0.6  # inside every domain
    values[sympy.Symbol("C1.a", real=True)] = at  # the element's own constant a
    found = tape_linearization(eqs, values)
    # functions of several arguments, and a step that holds its value at 0 as a second argument, are lambdified
    if function.slope is None or (function.node is not None and len(function.symbolic(X).args) > 1):
        assert found is None
        return
    assert found is not None
    _, _, c, _, _, outputs = found
    assert outputs[0] == pytest.approx(float(function.numeric(at)), rel=1e-14)
    assert c[0, 0] == pytest.approx(float(sympy.diff(function.symbolic(X), X).subs(X, at)), rel=1e-12)


@pytest.mark.parametrize("name", ALL)
def test_a_domain_guard_stands_for_each_restricted_function_and_no_other(name: str) -> None:
    function = FUNCTIONS[name]
    e = sympy.Symbol("e", real=True)
    node = function.symbolic(*(e, Y, Z)[: arguments_of(function)])
    found = restricted_nodes(node, {e})
    assert found == ([] if function.domain is None else [(node, e, function.domain)])


def test_the_readme_lists_the_functions_of_the_table() -> None:
    text = (PACKAGE.parent / "README.md").read_text(encoding="utf-8")
    listed = re.search(r"and the functions\s+`([a-z0-9 ]+)`", text)
    assert listed is not None and listed.group(1).split() == list(FUNCTIONS)


def test_functions_the_parser_refuses_have_no_domain_guard() -> None:
    e = sympy.Symbol("e", real=True)
    assert restricted_nodes(sympy.acosh(e) + sympy.atanh(e) + sympy.acoth(e), {e}) == []


def test_a_bounded_function_in_a_denominator_is_shown_never_to_vanish() -> None:
    """tanh lies in (-1, 1), atan in (-pi/2, pi/2), sign in [-1, 1]: these denominators keep their sign."""
    theta, k = sympy.symbols("theta k", real=True)
    never = [1 / (2 + sympy.tanh(theta)), 1 / (2 - sympy.atan(theta)), 1 / (k + sympy.sign(theta))]
    assert vanishing_denominators(never, [theta], {k: 1.5}) == ()
    can = [1 / (1 - sympy.atan(theta)), 1 / (k - sympy.cos(theta))]  # atan(1.56) = 1, cos(0.72) = 0.75
    assert vanishing_denominators(can, [theta], {k: 0.75}) == (1 - sympy.atan(theta), k - sympy.cos(theta))


def test_derivatives_take_the_table_s_kinks() -> None:
    v = sympy.Symbol("v", real=True)
    assert derivative(sympy.Max(v, 2 * v - 1), v).subs(v, 1) in (1, 2)  # one-sided at the tie, never 3/2
    assert derivative(sympy.sign(v) * v, v).subs(v, 2) == 1


# -- difference quotients ---------------------------------------------------------------------------


def test_the_difference_step_is_relative_away_from_zero_and_absolute_near_it() -> None:
    assert difference_step(0.0) == CENTRAL_STEP
    assert difference_step(-999.0) == pytest.approx(1000.0 * CENTRAL_STEP)
    assert difference_step(9.0, FORWARD_STEP) == pytest.approx(10.0 * FORWARD_STEP)


def test_the_difference_quotients_of_a_cubic_have_their_closed_forms() -> None:
    """For x**3 at 2 with step h: central 12 + h**2, forward 12 + 6h + h**2, backward 12 - 6h + h**2."""
    h = 0.5
    ahead, centre, behind = 2.5**3, 8.0, 1.5**3
    assert difference_quotient(ahead, centre, behind, h) == Quotient(12.25, "central")
    assert difference_quotient(ahead, centre, None, h) == Quotient(15.25, "forward")
    assert difference_quotient(None, centre, behind, h) == Quotient(9.25, "backward")
    assert difference_quotient(None, centre, None, h) is None
    assert difference_quotient(ahead, None, behind, h) is None  # not defined at the point itself
    x, half = sympy.Symbol("x"), sympy.S.Half
    symbolic = difference_quotient((x + half) ** 3, x**3, (x - half) ** 3, half)
    assert symbolic is not None and sympy.expand(symbolic.slope) == 3 * x**2 + half**2
    arrays = difference_quotient(np.array([ahead, 2.0]), np.array([centre, 1.0]), None, h)
    assert arrays is not None and arrays.slope.tolist() == [15.25, 2.0]


# -- one place ---------------------------------------------------------------------------------------


@functools.cache
def sources() -> list[tuple[Path, str]]:
    """Every module of the package but the table, without the lines of its examples (``>>>``, ``...``)."""
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        if path != PACKAGE / "functions.py":
            lines = path.read_text(encoding="utf-8").splitlines()
            found.append((path, "\n".join(line for line in lines if not line.lstrip().startswith((">>>", "...")))))
    return found


#: A central difference quotient or a step of one written out: ``/ (2 * step)``, ``1e-6 * (1.0 + abs(x))``.
FORMED = re.compile(r"/\s*\(\s*2(\.0)?\s*\*\s*step\b|\*\s*\(\s*1(\.0)?\s*\+\s*(abs|sympy\.Abs)\(")
_NAMES = "|".join(sorted(FUNCTIONS, key=len, reverse=True))
_NODES = "|".join(sorted({f.node.__name__ for f in FUNCTIONS.values() if f.node is not None} | {"sqrt"}))
#: A table function's name as a string, three of them in a row of words, a table function's sympy class.
QUOTED = re.compile(rf"""(?<![\w.])["']({_NAMES})["']""")
WORDS = re.compile(rf"\b({_NAMES})(\s+({_NAMES})){{2,}}\b")
CLASSES = re.compile(rf"\bsympy\.({_NODES})\b")


def test_difference_quotients_are_formed_in_one_place() -> None:
    found = [f"{path.relative_to(PACKAGE)}:{text.count(chr(10), 0, match.start()) + 1}"
             for path, text in sources() for match in FORMED.finditer(text)]
    assert not found, "difference quotients formed outside bondgraph/functions.py: " + ", ".join(found)


def test_function_names_are_listed_in_one_place() -> None:
    """No module but the table names three functions of it: as strings, in words, or as sympy classes."""
    found = []
    for path, text in sources():
        strings = set(QUOTED.findall(text))
        referenced = set(CLASSES.findall(text))
        if len(strings) >= 3 or len(referenced) >= 3 or WORDS.search(text):
            found.append(f"{path.relative_to(PACKAGE)}: {sorted(strings | referenced)}")
    assert not found, "function names listed outside bondgraph/functions.py:\n" + "\n".join(found)


def test_the_one_place_checks_find_what_they_look_for() -> None:
    listed = '_KINKS = (sympy.Abs, sympy.sign, sympy.Heaviside)\nwords = "sin cos tan"\nnames = {"exp": 1, "log": 2}\n'
    assert set(CLASSES.findall(listed)) == {"Abs", "sign", "Heaviside"}
    assert WORDS.search(listed)
    assert set(QUOTED.findall(listed)) == {"exp", "log"}
    assert FORMED.search("(ahead - behind) / (2 * step)") and FORMED.search("step = 1e-7 * (1.0 + abs(x[j]))")
    assert FORMED.search("_STEP * (1 + sympy.Abs(symbol))") and not FORMED.search("difference_step(x0)")
