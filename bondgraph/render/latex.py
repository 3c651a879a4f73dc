"""State equations and matrices as compact LaTeX, in the model's own symbols."""

from __future__ import annotations

from typing import TYPE_CHECKING

import sympy

from ..derive import budget

if TYPE_CHECKING:
    from ..derive.equations import StateEquations

__all__ = ["equations_latex", "symbol_names"]


def _name(name: str) -> str:
    """A name in LaTeX; a hierarchical one (``motor.R3``) with its components upright: motor.R_3."""
    path, _, own = name.rpartition(".")
    text = sympy.latex(sympy.Symbol(own))
    return rf"\mathrm{{{path}.}}{text}" if path else text


def _subscripted(name: str) -> str:
    base, _, var = name.rpartition(".")
    if not base:
        return _name(name)
    return f"{var}_{{{_name(base)}}}"


def _dotted(name: str) -> str:
    base, _, var = name.rpartition(".")
    if not base:
        return r"\dot{" + _name(name) + "}"
    return rf"\dot{{{var}}}_{{{_name(base)}}}"


def _collected(expression: sympy.Expr, variables: list[sympy.Symbol], names: dict[sympy.Symbol, str]) -> str:
    """``a x + b u`` with each coefficient factored, in the order of ``variables``.

    An expression too large to expand and factor within the budget of
    :mod:`bondgraph.derive.budget` is written as it stands.
    """
    if not budget.affordable(expression):
        return sympy.latex(expression, symbol_names=names)
    expanded = sympy.expand(expression)
    present = expanded.free_symbols
    variables = [v for v in variables if v in present]
    if not variables or (not expanded.is_Add and not expanded.is_Mul and not expanded.is_Symbol):
        return sympy.latex(expression, symbol_names=names)
    parts = sympy.collect(expanded, variables, evaluate=False)
    if any(key != 1 and key not in variables for key in parts):
        return sympy.latex(expression, symbol_names=names)
    text = ""
    for key in [v for v in variables if v in parts] + ([sympy.Integer(1)] if 1 in parts else []):
        coefficient = budget.factor(parts[key])
        negative = coefficient.could_extract_minus_sign()
        magnitude = -coefficient if negative else coefficient
        if key == 1:
            term = sympy.latex(magnitude, symbol_names=names)
        elif magnitude == 1:
            term = names.get(key, sympy.latex(key))
        else:
            factor = sympy.latex(magnitude, symbol_names=names)
            if magnitude.is_Add:
                factor = rf"\left({factor}\right)"
            term = f"{factor} {names.get(key, sympy.latex(key))}"
        text += (" - " if negative else " + ") + term if text else ("- " if negative else "") + term
    return text or "0"


def symbol_names(eqs: StateEquations) -> dict[sympy.Symbol, str]:
    """LaTeX for every state, input and input-derivative symbol of ``eqs``."""
    names = {s: _name(s.name) for s in eqs.parameters if "." in s.name}  # a component's (motor.K)
    names.update({s: _subscripted(s.name) for s in eqs.state_symbols})
    names.update({s: _name(s.name) for s in eqs.input_symbols})
    for symbol in eqs.derivative_symbols:
        names[symbol] = r"\dot{" + sympy.latex(sympy.Symbol(symbol.name.rstrip("'"))) + "}"
    return names


DENSE_LIMIT = 12
"""Matrices with more rows or columns than this are written as their nonzero entries."""


def _matrix(name: str, matrix: sympy.Matrix, names: dict[sympy.Symbol, str]) -> str:
    """One row of the ``aligned`` block: ``A &= [...]``, or the nonzero entries of a large matrix."""
    if max(matrix.shape) <= DENSE_LIMIT:
        return f"{name} &= " + sympy.latex(matrix, symbol_names=names, mat_delim="[")
    entries = [
        f"{name}_{{{i + 1},{j + 1}}} = {sympy.latex(matrix[i, j], symbol_names=names)}"
        for i in range(matrix.rows)
        for j in range(matrix.cols)
        if matrix[i, j] != 0
    ]
    shape = f"{name} &\\in \\mathbb{{R}}^{{{matrix.rows} \\times {matrix.cols}}}"
    return shape + " \\text{ with nonzero entries } " + (",\\ ".join(entries) or "(none)")


def _jacobians(eqs: StateEquations) -> dict[str, sympy.Matrix]:
    """The A, B, C, D blocks that exist, from the equations' own Jacobians, factored for reading."""
    jac = eqs.jacobians
    has_inputs = bool(eqs.input_symbols or eqs.derivative_symbols)
    wanted = {
        "A": eqs.order > 0,
        "B": eqs.order > 0 and has_inputs,
        "C": eqs.order > 0 and len(eqs.output_rhs) > 0,
        "D": has_inputs and len(eqs.output_rhs) > 0,
    }
    return {key: getattr(jac, key).applyfunc(budget.factor) for key, keep in wanted.items() if keep}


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
    variables = [*eqs.state_symbols, *eqs.input_symbols, *eqs.derivative_symbols]
    rows = [
        rf"{_dotted(s.name)} &= {_collected(rhs, variables, names)}"
        for s, rhs in zip(eqs.state_symbols, eqs.rhs)
    ]
    for name, expression in zip(eqs.outputs, eqs.output_rhs):
        rows.append(f"{_subscripted(name)} &= {_collected(expression, variables, names)}")
    rows.extend(f"0 &= {sympy.latex(g, symbol_names=names)}" for g in eqs.residuals)
    if matrices:
        rows.extend(_matrix(key, value, names) for key, value in _jacobians(eqs).items())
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
