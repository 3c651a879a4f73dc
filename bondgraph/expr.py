"""Safe parsing of the formulas written in model files.

Constitutive laws, transformer moduli, source signals and parameter values
arrive as text. This module turns that text into sympy expressions with its
own tokenizer and precedence-climbing parser: the text is never handed to
``eval``, ``exec``, ``compile``, ``ast``, ``sympify`` or ``parse_expr``.

Grammar (loosest binding first)::

    expression := term (("+" | "-") term)*
    term       := unary (("*" | "/") unary)*
    unary      := ("+" | "-") unary | power
    power      := primary (("**" | "^") unary)?
    primary    := number | name | name "(" arguments ")" | "(" expression ")"

``**`` is right-associative and binds tighter than a unary sign on its left,
as in Python. Names may contain dots (``I8.p``). ``t`` is :data:`TIME`,
``pi`` is :data:`sympy.pi`; every other name is a plain symbol (``E`` and
``I`` are element names in bond graphs, not constants).

The parser is bounded: the text may hold at most :data:`MAX_LENGTH`
characters, nest at most :data:`MAX_DEPTH` levels, and no power, literal or
function argument may become so large that sympy would spend long
evaluating it.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Collection, Mapping
from typing import NamedTuple, NoReturn

import sympy

from .checks import KEYWORDS, shown
from .errors import ModelFileError
from .functions import FUNCTIONS, Function, Growth
from .variables import outermost

__all__ = [
    "MAX_DEPTH",
    "MAX_EXPONENT",
    "MAX_EXTREMUM_ARGUMENTS",
    "MAX_LENGTH",
    "MAX_TOWER",
    "TIME",
    "expression_names",
    "parse_expression",
    "parse_expression_names",
    "rename_names",
]

#: The time symbol; ``t`` in an expression always means this.
TIME = sympy.Symbol("t")
#: Longest expression text accepted, in characters.
MAX_LENGTH = 2000
#: Deepest nesting of parentheses, unary signs, powers and calls.
MAX_DEPTH = 50
#: Largest absolute numeric exponent (a larger constant power is refused too
#: when its result would lie outside 1e-300 .. 1e300).
MAX_EXPONENT = 1000
#: Most arguments of one ``min`` or ``max`` (nested calls of the same one count together):
#: sympy compares every pair of symbolic arguments whenever the expression is rebuilt.
MAX_EXTREMUM_ARGUMENTS = 8
#: Most levels of a power tower whose exponents hold symbols (``k**k**k`` and
#: ``exp(exp(x))`` have three): a taller one outgrows even arbitrary-precision floats.
MAX_TOWER = 3

_MAX_POWER_LOG10 = 300.0
_MAX_VALUE_LOG10 = 308.0
_MAX_LISTED = 20
_NONFINITE = (sympy.nan, sympy.zoo, sympy.oo, -sympy.oo)


_MAX_GROWING_ARGUMENT = 709.0  # exp(709.8) is the largest double
_FORBIDDEN_CALLS = frozenset(
    {
        "eval",
        "exec",
        "compile",
        "open",
        "input",
        "getattr",
        "setattr",
        "delattr",
        "globals",
        "locals",
        "vars",
        "breakpoint",
        "help",
        "type",
        "print",
    }
)

_NUMBER = re.compile(r"(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_.]*")
_WORD_TAIL = re.compile(r"[A-Za-z0-9_.]*")
_SPACE = frozenset(" \t\r\n")
_OPERATORS = {"+": "+", "-": "-", "/": "/", "^": "**", "(": "(", ")": ")", ",": ","}
_HINTS = {
    "[": "subscripts are not allowed",
    "]": "subscripts are not allowed",
    "=": "assignments and comparisons are not allowed",
    "<": "comparisons are not allowed",
    ">": "comparisons are not allowed",
    "'": "strings are not allowed",
    '"': "strings are not allowed",
    "#": "comments are not allowed",
    ";": "only one expression is allowed",
    ":": "lambdas, slices and annotations are not allowed",
}
_ALLOWED_TEXT = "numbers, names, + - * / ** ^, parentheses and function calls"
_OPERAND = "expected a number, a name, a function call or '('"


class _Token(NamedTuple):
    kind: str
    text: str
    start: int
    problem: str = ""
    advice: str = ""


class _Value(NamedTuple):
    expr: sympy.Expr
    const: bool
    start: int
    end: int


def _listing(items: Collection[str]) -> str:
    """Sorted, comma-separated, truncated list of names."""
    ordered = sorted(items)
    shown = ", ".join(ordered[:_MAX_LISTED])
    hidden = len(ordered) - _MAX_LISTED
    return f"{shown} (and {hidden} more)" if hidden > 0 else shown


def _prefix(where: str) -> str:
    return f"{where}: " if where else ""


def _error_token(text: str, start: int) -> _Token:
    """Describe the character at ``start`` that no token can begin with."""
    char = text[start]
    if char == ".":
        tail = _WORD_TAIL.match(text, start + 1)
        piece = text[start : tail.end() if tail else start + 1]
        problem = f"attribute access {shown(piece)}" if len(piece) > 1 else "stray '.'"
        advice = "'.' may only appear inside a number or a name such as 'I8.p'"
        return _Token("error", piece, start, problem, advice)
    if not char.isascii():
        return _Token(
            "error",
            char,
            start,
            f"non-ASCII character {shown(char)} (U+{ord(char):04X})",
            f"expected only ASCII: {_ALLOWED_TEXT}",
        )
    hint = _HINTS.get(char, "")
    advice = f"{hint}; expected {_ALLOWED_TEXT}" if hint else f"expected {_ALLOWED_TEXT}"
    return _Token("error", char, start, f"character {shown(char)} is not allowed", advice)


def _number_token(text: str, start: int) -> _Token | None:
    """Read a number at ``start``, or an error token if it runs into letters."""
    match = _NUMBER.match(text, start)
    if match is None:
        return None
    tail = _WORD_TAIL.match(text, match.end())
    if tail is not None and tail.end() > match.end():
        piece = text[start : tail.end()]
        return _Token(
            "error",
            piece,
            start,
            f"malformed number {shown(piece)}",
            "expected digits with an optional '.' and exponent such as '1.5e-3' (write '2*x' for a product)",
        )
    return _Token("number", match.group(), start)


def _tokenize(text: str) -> list[_Token]:
    """Split ``text`` into tokens; the first bad piece ends the list as an error token."""
    tokens: list[_Token] = []
    i, size = 0, len(text)
    while i < size:
        char = text[i]
        if char in _SPACE:
            i += 1
            continue
        token: _Token | None
        if char.isascii() and (char.isdigit() or (char == "." and text[i + 1 : i + 2].isdigit())):
            token = _number_token(text, i)
        elif char.isascii() and (char.isalpha() or char == "_"):
            match = _NAME.match(text, i)
            token = _Token("name", match.group(), i) if match else None
        elif text.startswith("**", i):
            token = _Token("**", "**", i)
        elif char == "*":
            token = _Token("*", "*", i)
        elif char in _OPERATORS:
            token = _Token(_OPERATORS[char], char, i)
        else:
            token = None
        if token is None:
            token = _error_token(text, i)
        tokens.append(token)
        if token.kind == "error":
            return tokens
        i += len(token.text)
    tokens.append(_Token("end", "", size))
    return tokens


def _log10_abs(number: sympy.Expr) -> float:
    """``log10(|number|)`` of a sympy number; ``inf`` when it is not finite."""
    if any(number is bad for bad in _NONFINITE):
        return math.inf
    if number.is_zero:
        return -math.inf
    if isinstance(number, sympy.Rational):
        return math.log10(abs(int(number.p))) - math.log10(int(number.q))
    value = abs(float(number))
    if value == 0.0 or math.isinf(value):
        _, _, exponent, bits = number._mpf_
        return float((exponent + bits) * math.log10(2.0))
    return math.log10(value)


def _approximate(expr: sympy.Expr) -> sympy.Expr | None:
    """A numeric approximation of a constant expression, or None."""
    if expr.is_Number:
        return expr
    try:
        approx = expr.evalf(15)
    except (ArithmeticError, TypeError, ValueError):
        return None
    return approx if approx.is_number else None


def _complex_value(approx: sympy.Expr) -> complex:
    """``complex(approx)``; a rational or float is read directly, without the evalf that sympy's conversion runs."""
    if isinstance(approx, (sympy.Rational, sympy.Float)):
        return complex(float(approx))
    return complex(approx)


def _log10_magnitude(approx: sympy.Expr) -> float | None:
    """``log10`` of the larger of the real and imaginary parts, or None."""
    if approx.is_Number:
        return _log10_abs(approx)
    real, imag = approx.as_real_imag()
    if not (real.is_Number and imag.is_Number):
        return None
    return max(_log10_abs(real), _log10_abs(imag))


def _extremum(function: Callable[..., sympy.Expr], exprs: list[sympy.Expr]) -> sympy.Expr:
    """``Min`` or ``Max`` of symbolic arguments, canonicalised cheaply.

    sympy's own evaluation compares every pair of symbolic arguments, which
    takes seconds for a few dozen; here nested calls are flattened, constant
    arguments folded into one and duplicates dropped, and the rest is left
    unevaluated.
    """
    flat: list[sympy.Expr] = []
    for expr in exprs:
        flat.extend(expr.args if expr.func is function else (expr,))
    constants = [expr for expr in flat if expr.is_number]
    symbolic = [expr for expr in flat if not expr.is_number]
    folded = [function(*constants)] if len(constants) > 1 else constants
    unique = list(dict.fromkeys(folded + symbolic))
    return unique[0] if len(unique) == 1 else function(*unique, evaluate=False)


def _tower_height(expr: sympy.Expr) -> int:
    """Levels of the tallest power tower in ``expr`` whose exponents are not constants (``x`` is 1)."""
    if expr.is_Pow and not expr.exp.is_number:
        return 1 + _tower_height(expr.exp)
    if isinstance(expr, sympy.exp) and not expr.args[0].is_number:
        return 1 + _tower_height(expr.args[0])
    if expr.is_Atom:
        return 1
    return max((_tower_height(arg) for arg in expr.args), default=1)


def _as_sympy(value: object) -> sympy.Expr:
    """A ``names`` entry as a sympy object (plain ints and floats are converted)."""
    if isinstance(value, sympy.Basic):
        return value
    if isinstance(value, int) and not isinstance(value, bool):
        return sympy.Integer(value)
    if isinstance(value, float):
        return sympy.Float(value)
    raise TypeError(f"names must map to sympy objects, got {type(value).__name__}")


class _Parser:
    """Recursive-descent parser over the token list of one expression."""

    def __init__(
        self,
        text: str,
        names: Mapping[str, sympy.Basic] | None,
        allowed: Collection[str] | None,
        where: str,
    ) -> None:
        self.text = text
        self.names = names or {}
        self.allowed = allowed
        self.where = where
        self.tokens = _tokenize(text)
        self.pos = 0
        self.depth = 0
        self.used: dict[str, None] = {}

    def fail(self, problem: str, start: int, advice: str) -> NoReturn:
        """Raise a ModelFileError that quotes the text and gives the column."""
        message = f"{_prefix(self.where)}{problem} at column {start + 1} of {shown(self.text)}; {advice}"
        raise ModelFileError(message)

    def piece(self, value: _Value) -> str:
        return shown(self.text[value.start : value.end], 40)

    def peek(self) -> _Token:
        token = self.tokens[self.pos]
        if token.kind == "error":
            self.fail(token.problem, token.start, token.advice)
        return token

    def advance(self) -> _Token:
        token = self.peek()
        self.pos += 1
        return token

    def enter(self, start: int) -> None:
        self.depth += 1
        if self.depth > MAX_DEPTH:
            self.fail(
                f"nesting deeper than {MAX_DEPTH} levels",
                start,
                f"expected at most {MAX_DEPTH} nested parentheses, signs, powers and calls",
            )

    def leave(self) -> None:
        self.depth -= 1

    def parse(self) -> _Value:
        value = self.expression()
        token = self.peek()
        if token.kind == ")":
            self.fail("unmatched ')'", token.start, "expected an operator or the end of the expression")
        if token.kind == ",":
            self.fail(
                "',' outside a function call",
                token.start,
                "expected an operator or the end of the expression",
            )
        if token.kind != "end":
            self.unexpected(token, "expected an operator or the end of the expression")
        approx = _approximate(value.expr) if value.const else None
        complex_constant = approx is not None and approx.as_real_imag()[1] != 0
        if value.expr.has(sympy.I) or complex_constant:
            found = f"has the complex value {sympy.sstr(approx)}" if complex_constant else "holds the imaginary unit"
            self.fail(
                f"{self.piece(value)} {found}",
                value.start,
                "expected a real expression (the square root or logarithm of a negative constant is not)",
            )
        return value

    def unexpected(self, token: _Token, advice: str) -> NoReturn:
        """Refuse a token that cannot stand where it is, naming Python keywords as such."""
        if token.kind == "name" and token.text in KEYWORDS:
            self.fail(
                f"{shown(token.text)} is a Python keyword, not an operator or a name", token.start, advice
            )
        self.fail(f"unexpected {shown(token.text)}", token.start, advice)

    def checked(self, expr: sympy.Expr, const: bool, start: int, end: int) -> _Value:
        """Wrap a result, refusing values that are not finite or too large."""
        value = _Value(expr, const, start, end)
        if any(expr is bad for bad in _NONFINITE):
            self.fail(
                f"{self.piece(value)} is not finite", start, "expected an expression with a finite value"
            )
        if expr.is_Number and _log10_abs(expr) > _MAX_VALUE_LOG10:
            self.fail(
                f"the value of {self.piece(value)} is too large",
                start,
                f"expected numbers below 1e{int(_MAX_VALUE_LOG10)}",
            )
        return value

    def expression(self) -> _Value:
        first = self.term()
        terms, const = [first.expr], first.const
        last = first
        while (token := self.peek()).kind in ("+", "-"):
            self.advance()
            last = self.term()
            terms.append(last.expr if token.kind == "+" else -last.expr)
            const = const and last.const
        if len(terms) == 1:
            return first
        return self.checked(sympy.Add(*terms), const, first.start, last.end)

    def term(self) -> _Value:
        first = self.unary()
        factors, const = [first.expr], first.const
        last = first
        while (token := self.peek()).kind in ("*", "/"):
            self.advance()
            last = self.unary()
            if token.kind == "*":
                factors.append(last.expr)
            else:
                factors.append(self.reciprocal(last, token))
            const = const and last.const
        if len(factors) == 1:
            return first
        return self.checked(sympy.Mul(*factors), const, first.start, last.end)

    def reciprocal(self, divisor: _Value, slash: _Token) -> sympy.Expr:
        if divisor.expr.is_Number and divisor.expr.is_zero:
            self.fail(
                f"division by zero ({self.piece(divisor)})",
                slash.start,
                "expected a divisor that is not zero",
            )
        return sympy.Pow(divisor.expr, -1)

    def unary(self) -> _Value:
        token = self.peek()
        if token.kind not in ("+", "-"):
            return self.power()
        self.advance()
        self.enter(token.start)
        operand = self.unary()
        self.leave()
        expr = operand.expr if token.kind == "+" else -operand.expr
        return _Value(expr, operand.const, token.start, operand.end)

    def power(self) -> _Value:
        base = self.primary()
        token = self.peek()
        if token.kind != "**":
            return base
        self.advance()
        self.enter(token.start)
        exponent = self.unary()
        self.leave()
        return self.raise_power(base, exponent)

    def raise_power(self, base: _Value, exponent: _Value) -> _Value:
        whole = _Value(base.expr, False, base.start, exponent.end)
        if exponent.const:
            power = self.small_exponent(exponent)
            if base.const:
                self.check_constant_power(base, power, whole)
        result = sympy.Pow(base.expr, exponent.expr)
        self.check_tower(result, whole)
        if result.is_Pow and result.exp.is_Number and abs(result.exp) > MAX_EXPONENT:
            self.fail(
                f"the power {self.piece(whole)} has exponent {result.exp}",
                base.start,
                f"expected exponents of at most {MAX_EXPONENT} in absolute value",
            )
        return self.checked(result, base.const and exponent.const, base.start, exponent.end)

    def small_exponent(self, exponent: _Value) -> complex:
        """The value of a constant exponent, refused beyond MAX_EXPONENT."""
        approx = _approximate(exponent.expr)
        magnitude = None if approx is None else _log10_magnitude(approx)
        if approx is None or magnitude is None:
            self.fail(
                f"the exponent {self.piece(exponent)} cannot be evaluated",
                exponent.start,
                "expected a numeric or symbolic exponent",
            )
        if magnitude > math.log10(MAX_EXPONENT) + 1.0 or abs(_complex_value(approx)) > MAX_EXPONENT:
            self.fail(
                f"the exponent {self.piece(exponent)} is too large",
                exponent.start,
                f"expected an exponent of at most {MAX_EXPONENT} in absolute value",
            )
        return _complex_value(approx)

    def check_constant_power(self, base: _Value, power: complex, whole: _Value) -> None:
        """Refuse ``a ** b`` of two constants whose result would be huge or tiny."""
        approx = _approximate(base.expr)
        magnitude = None if approx is None else _log10_magnitude(approx)
        if magnitude is None:
            self.fail(
                f"the base {self.piece(base)} cannot be evaluated", base.start, "expected a numeric base"
            )
        if magnitude == -math.inf:
            if power.real < 0:
                self.fail(
                    f"division by zero in {self.piece(whole)}",
                    whole.start,
                    "expected a non-negative power of zero",
                )
            return
        size = power.real * magnitude
        if power.imag and approx is not None:
            base_value = _complex_value(approx)
            size -= power.imag * math.atan2(base_value.imag, base_value.real) / math.log(10.0)
        if abs(size) > _MAX_POWER_LOG10:
            self.fail(
                f"the power {self.piece(whole)} would be about 1e{size:.0f}",
                whole.start,
                f"expected a result between 1e-{int(_MAX_POWER_LOG10)} and 1e{int(_MAX_POWER_LOG10)}",
            )

    def primary(self) -> _Value:
        token = self.peek()
        if token.kind == "name":
            self.advance()
            if self.peek().kind == "(":
                return self.refuse_call(self.call(token))
            return self.name(token)
        if token.kind == "number":
            self.advance()
            return self.refuse_call(self.number(token))
        if token.kind == "(":
            return self.refuse_call(self.group())
        if token.kind == "end":
            self.fail("missing operand", token.start, _OPERAND)
        if token.kind == ")" and self.pos > 0 and self.tokens[self.pos - 1].kind == "(":
            self.fail("empty parentheses '()'", token.start - 1, _OPERAND)
        self.unexpected(token, _OPERAND)

    def refuse_call(self, value: _Value) -> _Value:
        token = self.peek()
        if token.kind == "(":
            self.fail(
                f"{self.piece(value)} is not a function name and cannot be called",
                token.start,
                "expected an operator before '(' (write '2*(x)' for a product)",
            )
        return value

    def group(self) -> _Value:
        opening = self.advance()
        self.enter(opening.start)
        inner = self.expression()
        closing = self.peek()
        if closing.kind != ")":
            self.unclosed(opening, closing, "expected an operator or ')'")
        self.advance()
        self.leave()
        return _Value(inner.expr, inner.const, opening.start, closing.start + 1)

    def unclosed(self, opening: _Token, found: _Token, advice: str) -> NoReturn:
        if found.kind == "end":
            self.fail("unclosed '('", opening.start, "expected a matching ')'")
        self.unexpected(found, advice)

    def number(self, token: _Token) -> _Value:
        value = float(token.text)
        if not math.isfinite(value):
            self.fail(
                f"number {shown(token.text)} is not finite",
                token.start,
                "expected a number below about 1.8e308",
            )
        end = token.start + len(token.text)
        if any(mark in token.text for mark in ".eE"):
            return _Value(sympy.Float(value), True, token.start, end)
        return _Value(sympy.Integer(int(token.text)), True, token.start, end)

    def check_name(self, token: _Token) -> None:
        name = token.text
        if "__" in name:
            self.fail(
                f"name {shown(name)} contains '__'",
                token.start,
                "expected a name without double underscores (attribute access is not allowed)",
            )
        if name.endswith(".") or ".." in name:
            self.fail(
                f"name {shown(name)} has an empty part after a '.'",
                token.start,
                "expected a name such as 'I8.p'",
            )
        # after a '.', a keyword is a part of a hierarchical name (the port 'gear.in'), never read as one
        head = outermost(name)
        if head in KEYWORDS:
            inside = f" in {shown(name)}" if head != name else ""
            self.fail(
                f"{shown(head)}{inside} is a Python keyword, not a name",
                token.start,
                "expected a name that is not a Python keyword",
            )
        if name in FUNCTIONS:
            self.fail(
                f"function {shown(name)} used without arguments",
                token.start,
                f"expected '(' after it, as in '{name}(x)'",
            )

    def name(self, token: _Token) -> _Value:
        self.check_name(token)
        name = token.text
        end = token.start + len(name)
        if name == "t":
            return _Value(TIME, False, token.start, end)
        if name == "pi":
            return _Value(sympy.pi, True, token.start, end)
        self.used.setdefault(name, None)
        if name in self.names:
            found = _as_sympy(self.names[name])
            return _Value(found, not found.free_symbols, token.start, end)
        if self.allowed is not None and name not in self.allowed:
            known = set(self.allowed) | set(self.names) | {"t", "pi"}
            self.fail(f"unknown name {shown(name)}", token.start, f"allowed: {_listing(known)}")
        return _Value(sympy.Symbol(name), False, token.start, end)

    def function(self, token: _Token) -> Function:
        name = token.text
        if name in FUNCTIONS:
            return FUNCTIONS[name]
        if name in _FORBIDDEN_CALLS or name in KEYWORDS or "__" in name:
            self.fail(
                f"{shown(name)} is not an allowed function", token.start, f"allowed: {_listing(FUNCTIONS)}"
            )
        self.fail(f"unknown function {shown(name)}", token.start, f"allowed: {_listing(FUNCTIONS)}")

    def arguments(self) -> tuple[list[_Value], _Token]:
        opening = self.advance()
        self.enter(opening.start)
        args: list[_Value] = []
        if self.peek().kind != ")":
            args.append(self.expression())
            while self.peek().kind == ",":
                self.advance()
                args.append(self.expression())
        closing = self.peek()
        if closing.kind != ")":
            self.unclosed(opening, closing, "expected an operator, ',' or ')'")
        self.advance()
        self.leave()
        return args, closing

    def call(self, token: _Token) -> _Value:
        record = self.function(token)
        function = record.symbolic
        args, closing = self.arguments()
        whole = _Value(sympy.S.Zero, False, token.start, closing.start + 1)
        self.check_arity(token, record, len(args))
        for arg in args:
            if arg.const:
                self.check_argument(record, arg)
        exprs = [arg.expr for arg in args]
        const = all(arg.const for arg in args)
        if record.variadic:
            self.check_extremum(token, function, exprs)
        try:
            symbolic_extremum = record.variadic and not const
            result = _extremum(function, exprs) if symbolic_extremum else function(*exprs)
        except (ArithmeticError, TypeError, ValueError) as exc:
            self.fail(
                f"{self.piece(whole)} cannot be evaluated ({exc})",
                token.start,
                "expected arguments for which the function is defined",
            )
        self.check_tower(result, whole)
        return self.checked(result, const, whole.start, whole.end)

    def check_tower(self, result: sympy.Expr, whole: _Value) -> None:
        height = _tower_height(result)
        if height > MAX_TOWER:
            self.fail(
                f"{self.piece(whole)} is a tower of {height} powers with symbols in their exponents",
                whole.start,
                f"expected at most {MAX_TOWER} levels (a**b**c, exp(exp(x))); a taller one outgrows any float",
            )

    def check_extremum(self, token: _Token, function: Callable[..., sympy.Expr], exprs: list[sympy.Expr]) -> None:
        count = sum(len(e.args) if e.func is function else 1 for e in exprs)
        if count > MAX_EXTREMUM_ARGUMENTS:
            self.fail(
                f"{token.text}() of {count} arguments (nested {token.text}() calls count together)",
                token.start,
                f"expected at most {MAX_EXTREMUM_ARGUMENTS}; write a long piecewise law as a sum of "
                "shorter pieces",
            )

    def check_arity(self, token: _Token, record: Function, count: int) -> None:
        low, high = record.arity
        if low <= count and (high is None or count <= high):
            return
        if high is None:
            wanted = f"at least {low} arguments"
        elif low == high:
            wanted = f"exactly {low} argument{'s' if low != 1 else ''}"
        else:
            wanted = f"{low} to {high} arguments"
        self.fail(
            f"{token.text}() called with {count} argument{'s' if count != 1 else ''}",
            token.start,
            f"expected {wanted}",
        )

    def check_growth(self, function: str, growth: Growth, arg: _Value, value: complex) -> None:
        """Refuse an argument for which a function that grows (exp, sinh ...) would overflow a double."""
        part, symmetric = growth
        size = value.real if part == "real" else value.imag
        if size > _MAX_GROWING_ARGUMENT or (symmetric and -size > _MAX_GROWING_ARGUMENT):
            limit = f"{_MAX_GROWING_ARGUMENT:.0f}"
            bounds = f"between -{limit} and {limit}" if symmetric else f"at most {limit}"
            self.fail(
                f"{function}({self.text[arg.start : arg.end]}) would overflow",
                arg.start,
                f"expected the {part} part of the argument of {function}() to be {bounds}",
            )

    def check_argument(self, record: Function, arg: _Value) -> None:
        """Refuse a constant argument so large that evaluating the function would be slow."""
        function = record.name
        approx = _approximate(arg.expr)
        magnitude = None if approx is None else _log10_magnitude(approx)
        if approx is None or magnitude is None or magnitude > _MAX_VALUE_LOG10:
            self.fail(
                f"the argument {self.piece(arg)} of {function}() is too large or not finite",
                arg.start,
                f"expected a finite argument below 1e{int(_MAX_VALUE_LOG10)}",
            )
        if record.growth is not None:
            self.check_growth(function, record.growth, arg, _complex_value(approx))


def _parser(
    text: str,
    names: Mapping[str, sympy.Basic] | None,
    allowed: Collection[str] | None,
    where: str,
) -> _Parser:
    """Check the text's type and length, then build a parser for it."""
    if not isinstance(text, str):
        raise ModelFileError(f"{_prefix(where)}expected an expression as text, got {type(text).__name__}")
    if len(text) > MAX_LENGTH:
        raise ModelFileError(
            f"{_prefix(where)}expression is {len(text)} characters long;"
            f" expected at most {MAX_LENGTH} characters"
        )
    if not text.strip():
        raise ModelFileError(
            f"{_prefix(where)}empty expression; expected a number, a name or a formula such as 'k*q'"
        )
    return _Parser(text, names, allowed, where)


def parse_expression(
    text: str,
    *,
    names: Mapping[str, sympy.Basic] | None = None,
    allowed: Collection[str] | None = None,
    where: str = "",
) -> sympy.Expr:
    """Parse a formula from a model file into a sympy expression.

    Parameters
    ----------
    text : str
        The formula, e.g. ``"k*q + k3*q**3"``. At most :data:`MAX_LENGTH`
        characters.
    names : mapping of str to sympy.Basic, optional
        Objects to use for names; other names become ``sympy.Symbol(name)``.
    allowed : collection of str, optional
        When given, every name must be in ``names``, in ``allowed``, or be
        ``t`` or ``pi``. ``t`` and ``pi`` always mean :data:`TIME` and
        ``sympy.pi``, whatever ``names`` holds.
    where : str, optional
        Where the text comes from, e.g. ``"element 'K' law"``; put in front
        of every error message.

    Returns
    -------
    sympy.Expr
        The expression. ``t`` is :data:`TIME` and ``pi`` is ``sympy.pi``.

    Raises
    ------
    ModelFileError
        If the text is empty, too long, nested too deeply, not well formed,
        uses a character, name or function outside the whitelist, or holds a
        number or power that is not finite or too large. The message quotes
        the offending piece and gives its 1-based column.

    Examples
    --------
    >>> parse_expression("k*q + k3*q**3")
    k*q + k3*q**3
    >>> parse_expression("-x^2 + I8.p/I8")
    -x**2 + I8.p/I8
    >>> parse_expression("2*heaviside(t - 1)").subs(TIME, 1)
    2
    >>> parse_expression("m*g", names={"g": sympy.Float(9.81)})
    9.81*m
    >>> parse_expression("2**100000")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    bondgraph.errors.ModelFileError: the exponent '100000' is too large at column 4 of '2**100000'; ...
    """
    return _parser(text, names, allowed, where).parse().expr


def parse_expression_names(
    text: str,
    *,
    names: Mapping[str, sympy.Basic] | None = None,
    where: str = "",
) -> tuple[sympy.Expr, tuple[str, ...]]:
    """Parse a formula as :func:`parse_expression` does, and list its names as :func:`expression_names` does.

    One parse gives both, for a caller that decides from the names written
    whether the expression suits it.

    Parameters
    ----------
    text : str
        The formula.
    names : mapping of str to sympy.Basic, optional
        Objects to use for names, as for :func:`parse_expression`.
    where : str, optional
        Where the text comes from, for error messages.

    Returns
    -------
    tuple
        The expression, and each free name the text writes, once, in order of
        first use (``t``, ``pi`` and function names left out; names found in
        ``names`` included).

    Examples
    --------
    >>> parse_expression_names("k*q + I8.p/I8 + sin(t)")
    (k*q + sin(t) + I8.p/I8, ('k', 'q', 'I8.p', 'I8'))
    """
    parser = _parser(text, names, None, where)
    expression = parser.parse().expr
    return expression, tuple(parser.used)


def expression_names(text: str, *, where: str = "") -> tuple[str, ...]:
    """List the free names a formula uses, in order of first use.

    ``t``, ``pi`` and function names are left out. The text is fully
    checked, exactly as by :func:`parse_expression`.

    Parameters
    ----------
    text : str
        The formula.
    where : str, optional
        Where the text comes from, for error messages.

    Returns
    -------
    tuple of str
        Each name once.

    Raises
    ------
    ModelFileError
        If the text is not a valid expression.

    Examples
    --------
    >>> expression_names("I8.p/I8 + A*sin(w*t + pi) + w")
    ('I8.p', 'I8', 'A', 'w')
    """
    parser = _parser(text, None, None, where)
    parser.parse()
    return tuple(parser.used)


_WHOLE_NAME = re.compile(r"(?<![A-Za-z0-9_.])[A-Za-z_][A-Za-z0-9_.]*")
_CALL = re.compile(r"\s*\(")


def rename_names(text: str, rename: Callable[[str], str]) -> str:
    """``text`` with every free name ``x`` written ``rename(x)``; all else kept as written.

    Function names (a name followed by ``(``), ``t``, ``pi`` and numbers are
    left alone, so ``1e3`` and ``sin(x)`` stay what they are. The text is not
    checked again: give it text that :func:`expression_names` accepts (a
    model file's expressions are checked when the file is read).

    Examples
    --------
    >>> rename_names("k*sin (w*t) + L.p/L + 1.5e-3 + pi", lambda name: "motor." + name)
    'motor.k*sin (motor.w*t) + motor.L.p/motor.L + 1.5e-3 + pi'
    """

    def one(match: re.Match[str]) -> str:
        name = match.group()
        called = _CALL.match(text, match.end()) is not None
        return name if called or name in ("t", "pi") else rename(name)

    return _WHOLE_NAME.sub(one, text)
