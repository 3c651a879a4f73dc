"""State equations and matrices as compact LaTeX, in the model's own symbols."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import sympy
from sympy.printing.conventions import split_super_sub
from sympy.printing.latex import LatexPrinter

from ..derive import budget
from ..variables import split_name, underived

if TYPE_CHECKING:
    from ..derive.equations import StateEquations

__all__ = ["equations_latex", "symbol_names"]


def _name(name: str) -> str:
    """A name in LaTeX; a hierarchical one (``motor.R3``) with its components upright: motor.R_3."""
    path, own = split_name(name)
    text = sympy.latex(sympy.Symbol(own))
    return rf"\mathrm{{{path}.}}{text}" if path else text


def _subscripted(name: str) -> str:
    base, var = split_name(name)
    if not base:
        return _name(name)
    return f"{var}_{{{_name(base)}}}"


def _dotted(name: str) -> str:
    base, var = split_name(name)
    if not base:
        return r"\dot{" + _name(name) + "}"
    return rf"\dot{{{var}}}_{{{_name(base)}}}"


def _collected(
    expression: sympy.Expr,
    positions: dict[sympy.Symbol, int],
    write: Callable[[sympy.Expr], str],
    factor: Callable[[sympy.Expr], sympy.Expr],
) -> str:
    """``a x + b u`` with each coefficient factored, in the order of ``positions``.

    ``write`` gives the LaTeX of an expression in the model's names.

    An expression too large to expand and factor within the budget of
    :mod:`bondgraph.derive.budget` is written as it stands, and so is one
    that is not a sum of the variables times coefficients.
    """
    if not budget.affordable(expression):
        return write(expression)
    parts = _linear_parts(expression, positions)
    if parts is None:
        parts = _collected_parts(expression, positions)
    if parts is None:
        return write(expression)
    keys = sorted((key for key in parts if key != 1), key=positions.__getitem__)
    text = ""
    for key in keys + ([sympy.Integer(1)] if 1 in parts else []):
        coefficient = factor(parts[key])
        negative = coefficient.could_extract_minus_sign()
        magnitude = -coefficient if negative else coefficient
        if key == 1:
            term = write(magnitude)
        elif magnitude == 1:
            term = write(key)
        else:
            factor_text = write(magnitude)
            if magnitude.is_Add:
                factor_text = rf"\left({factor_text}\right)"
            term = f"{factor_text} {write(key)}"
        text += (" - " if negative else " + ") + term if text else ("- " if negative else "") + term
    return text or "0"


def _collected_parts(
    expression: sympy.Expr, positions: dict[sympy.Symbol, int]
) -> dict[sympy.Expr, sympy.Expr] | None:
    """The coefficient of each variable (and of 1) in ``expand(expression)``, by ``sympy.collect``.

    None when the expanded form holds no variable, is not a sum or product,
    or holds a variable otherwise than to the first power.
    """
    expanded = sympy.expand(expression)
    variables = sorted(expanded.free_symbols & positions.keys(), key=positions.__getitem__)
    if not variables or (not expanded.is_Add and not expanded.is_Mul and not expanded.is_Symbol):
        return None
    parts = sympy.collect(expanded, variables, evaluate=False)
    if any(key != 1 and key not in positions for key in parts):
        return None
    return parts


def _linear_parts(
    expression: sympy.Expr, positions: dict[sympy.Symbol, int]
) -> dict[sympy.Expr, sympy.Expr] | None:
    """What :func:`_collected_parts` gives, found without sympy for a sum of plain monomials.

    A sum of products of numbers and integer powers of symbols is its own
    expansion, and ``sympy.collect`` files each of its terms under the first
    variable (in the order of ``positions``) that the term holds. Done here
    in one pass over the terms when each term holds that variable to the
    first power; None otherwise, for sympy to decide.
    """
    if not (expression.is_Add or expression.is_Mul or expression.is_Symbol):
        return None
    found: dict[sympy.Expr, list[sympy.Expr]] = {}
    for term in sympy.Add.make_args(expression):
        if not budget.is_monomial(term):
            return None
        factors = sympy.Mul.make_args(term)
        held = [f for f in factors if (f.base if f.is_Pow else f) in positions]
        if not held:
            found.setdefault(sympy.Integer(1), []).append(term)
            continue
        first = min(held, key=lambda f: positions[f.base if f.is_Pow else f])
        if first.is_Pow:
            return None  # collected under a power of the variable: not a linear form
        found.setdefault(first, []).append(budget.coefficient(term, first))
    if len(found) == 1 and 1 in found:
        return None  # no variable
    return {key: sympy.Add(*terms) for key, terms in found.items()}


def _memoized(operation: Callable[[sympy.Expr], sympy.Expr]) -> Callable[[sympy.Expr], sympy.Expr]:
    """``operation`` computed once per distinct expression (A repeats the equations' coefficients)."""
    done: dict[sympy.Expr, sympy.Expr] = {}

    def once(expression: sympy.Expr) -> sympy.Expr:
        if expression not in done:
            done[expression] = operation(expression)
        return done[expression]

    return once


def _constant(element: str, key: str) -> str:
    r"""An element's own constant ``A.K`` as ``K_{A}``; ``motor.R.k3`` as ``k_{3, \mathrm{motor.}R}``."""
    base, supers, subs = split_super_sub(key)
    if supers:  # k__2: the constant's own name whole, then the element
        return f"{{{sympy.latex(sympy.Symbol(key))}}}_{{{_name(element)}}}"
    below = [sympy.latex(sympy.Symbol(sub)) for sub in subs] + [_name(element)]
    return f"{sympy.latex(sympy.Symbol(base))}_{{{', '.join(below)}}}"


def symbol_names(eqs: StateEquations) -> dict[sympy.Symbol, str]:
    """LaTeX for every state, input, input-derivative and dotted parameter symbol of ``eqs``.

    A component's parameter is written with its path upright (``motor.K``),
    an element's own constant with the element as subscript (``K_{A}``).
    """
    names = {}
    for symbol in eqs.parameters:
        if "." in symbol.name:
            own = eqs.model.constant(symbol.name)
            names[symbol] = _name(symbol.name) if own is None else _constant(own[0].name, own[1])
    names.update({s: _subscripted(s.name) for s in eqs.state_symbols})
    names.update({s: _name(s.name) for s in eqs.input_symbols})
    for symbol in eqs.derivative_symbols:
        names[symbol] = r"\dot{" + sympy.latex(sympy.Symbol(underived(symbol.name) or symbol.name)) + "}"
    return names


DENSE_LIMIT = 12
"""Matrices with more rows or columns than this are written as their nonzero entries."""


def _matrix(
    name: str,
    matrix: sympy.Matrix,
    names: dict[sympy.Symbol, str],
    write: Callable[[sympy.Expr], str],
    factor: Callable[[sympy.Expr], sympy.Expr],
) -> str:
    """One row of the ``aligned`` block: ``A &= [...]``, or the nonzero entries of a large matrix.

    The entries are factored for reading; a large matrix's are visited
    through its nonzero entries only.
    """
    if max(matrix.shape) <= DENSE_LIMIT:
        return f"{name} &= " + sympy.latex(matrix.applyfunc(factor), symbol_names=names, mat_delim="[")
    factored = ((i, j, factor(value)) for (i, j), value in sorted(matrix.todok().items()))
    entries = [f"{name}_{{{i + 1},{j + 1}}} = {write(value)}" for i, j, value in factored if value != 0]
    shape = f"{name} &\\in \\mathbb{{R}}^{{{matrix.rows} \\times {matrix.cols}}}"
    return shape + " \\text{ with nonzero entries } " + (",\\ ".join(entries) or "(none)")


def _jacobians(eqs: StateEquations) -> dict[str, sympy.Matrix]:
    """The A, B, C, D blocks that exist, from the equations' own Jacobians."""
    jac = eqs.jacobians
    has_inputs = bool(eqs.input_symbols or eqs.derivative_symbols)
    wanted = {
        "A": eqs.order > 0,
        "B": eqs.order > 0 and has_inputs,
        "C": eqs.order > 0 and len(eqs.output_rhs) > 0,
        "D": has_inputs and len(eqs.output_rhs) > 0,
    }
    return {key: getattr(jac, key) for key, keep in wanted.items() if keep}


class _Printer(LatexPrinter):
    """sympy's LaTeX printer with the model's names, spelling each symbol once.

    One printer writes the whole block: a large model prints the same
    symbols thousands of times, and building a printer or splitting a name
    into its sub- and superscripts each time is most of the cost.
    """

    def __init__(self, names: dict[sympy.Symbol, str]) -> None:
        super().__init__({"symbol_names": names})
        self._spelt: dict[tuple[sympy.Symbol, str], str] = {}

    def _print_Symbol(self, expr: sympy.Symbol, style: str = "plain") -> str:
        key = (expr, style)
        if key not in self._spelt:
            self._spelt[key] = super()._print_Symbol(expr, style)
        return self._spelt[key]


def equations_latex(eqs: StateEquations, *, matrices: bool = True, standalone: bool = False) -> str:
    r"""LaTeX of the state equations, the outputs and (optionally) A, B, C, D.

    Parameters
    ----------
    eqs : StateEquations
    matrices : bool
        Also give the Jacobian matrices (exact for linear models).
    standalone : bool
        A complete document that ``pdflatex`` compiles.

    Returns
    -------
    str
        Without ``standalone``: one amsmath ``aligned`` environment, from
        ``\begin{aligned}`` to ``\end{aligned}``, and nothing else. It is
        math-mode content: put it inside one display, ``$$ ... $$``,
        ``\[ ... \]`` or ``\begin{equation*} ... \end{equation*}`` (the
        notebook display, ``StateEquations._repr_latex_``, wraps it in
        ``$$``). Its rows, separated by ``\\``, are in this order: one row
        ``\dot{x} &= ...`` per state, one row ``y &= ...`` per output, one
        row ``0 &= ...`` per algebraic residual, then (with ``matrices``)
        one row per matrix that exists, ``A &= \left[\begin{matrix} ...
        \end{matrix}\right]``, then B, C and D. A matrix larger than
        :data:`DENSE_LIMIT` rows or columns is a row ``A &\in
        \mathbb{R}^{n \times n} \text{ with nonzero entries } A_{1,2} =
        ..., ...``. There is no ``$``, ``\[`` or other display inside it.

        With ``standalone``: an ``article`` document (amsmath) with the model
        name as a section and the same ``aligned`` block inside one ``\[ ... \]``.

    Examples
    --------
    >>> from bondgraph import BondGraph, derive_equations
    >>> bg = BondGraph().add("V", "Se", input="u").add("J", "1").add("R", "R", value=1.0)
    >>> _ = bg.add("L", "I", value=2.0)
    >>> for a, b in [("V", "J"), ("J", "R"), ("J", "L")]:
    ...     _ = bg.connect(a, b)
    >>> eqs = derive_equations(bg, outputs=["L.f"])
    >>> print(eqs.latex(matrices=False))
    \begin{aligned}
    \dot{p}_{L} &= - \frac{R}{L} p_{L} + u \\
    f_{L} &= \frac{1}{L} p_{L}
    \end{aligned}
    >>> print(eqs.latex())
    \begin{aligned}
    \dot{p}_{L} &= - \frac{R}{L} p_{L} + u \\
    f_{L} &= \frac{1}{L} p_{L} \\
    A &= \left[\begin{matrix}- \frac{R}{L}\end{matrix}\right] \\
    B &= \left[\begin{matrix}1\end{matrix}\right] \\
    C &= \left[\begin{matrix}\frac{1}{L}\end{matrix}\right] \\
    D &= \left[\begin{matrix}0\end{matrix}\right]
    \end{aligned}
    >>> eqs._repr_latex_() == "$$" + eqs.latex() + "$$"
    True
    """
    names = symbol_names(eqs)
    write = _Printer(names).doprint
    variables = [*eqs.state_symbols, *eqs.input_symbols, *eqs.derivative_symbols]
    positions = {symbol: k for k, symbol in enumerate(variables)}
    factor = _memoized(budget.factor)  # A holds the coefficients of the equations again
    rows = [
        rf"{_dotted(s.name)} &= {_collected(rhs, positions, write, factor)}"
        for s, rhs in zip(eqs.state_symbols, eqs.rhs)
    ]
    for name, expression in zip(eqs.outputs, eqs.output_rhs):
        rows.append(f"{_subscripted(name)} &= {_collected(expression, positions, write, factor)}")
    rows.extend(f"0 &= {write(g)}" for g in eqs.residuals)
    if matrices:
        rows.extend(_matrix(key, value, names, write, factor) for key, value in _jacobians(eqs).items())
    aligned = "\\begin{aligned}\n" + " \\\\\n".join(rows) + "\n\\end{aligned}"
    if not standalone:
        return aligned
    return (
        "\\documentclass{article}\n\\usepackage{amsmath}\n\\usepackage{amssymb}\n\\begin{document}\n"
        f"\\section*{{{_escaped(eqs.model.name)}}}\n"
        f"\\[\n{aligned}\n\\]\n\\end{{document}}\n"
    )


def _escaped(text: str) -> str:
    for char in "\\{}$&#^_%~":
        text = text.replace(char, "\\" + char if char not in "\\^~" else " ")
    return text
