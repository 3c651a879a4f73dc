"""State equations and matrices as compact LaTeX, in the model's own symbols."""

from __future__ import annotations

from typing import TYPE_CHECKING

import sympy

if TYPE_CHECKING:
    from .equations import StateEquations

__all__ = ["equations_latex", "symbol_names"]


def _subscripted(name: str) -> str:
    base, _, var = name.rpartition(".")
    if not base:
        return sympy.latex(sympy.Symbol(name))
    return f"{var}_{{{sympy.latex(sympy.Symbol(base))}}}"


def symbol_names(eqs: StateEquations) -> dict[sympy.Symbol, str]:
    """LaTeX for every state, input and input-derivative symbol of ``eqs``."""
    names = {s: _subscripted(s.name) for s in eqs.state_symbols}
    names.update({s: sympy.latex(sympy.Symbol(s.name)) for s in eqs.input_symbols})
    for symbol in eqs.derivative_symbols:
        names[symbol] = r"\dot{" + sympy.latex(sympy.Symbol(symbol.name.rstrip("'"))) + "}"
    return names


def _matrix(matrix: sympy.Matrix, names: dict[sympy.Symbol, str]) -> str:
    return sympy.latex(matrix, symbol_names=names, mat_delim="[")


def _jacobians(eqs: StateEquations) -> dict[str, sympy.Matrix]:
    xs = sympy.Matrix(eqs.state_symbols)
    us = sympy.Matrix(list(eqs.input_symbols) + list(eqs.derivative_symbols))
    out: dict[str, sympy.Matrix] = {}
    if eqs.order:
        out["A"] = eqs.rhs.jacobian(xs)
        if len(us):
            out["B"] = eqs.rhs.jacobian(us)
    if len(eqs.output_rhs):
        if eqs.order:
            out["C"] = eqs.output_rhs.jacobian(xs)
        if len(us):
            out["D"] = eqs.output_rhs.jacobian(us)
    return out


def equations_latex(eqs: StateEquations, *, matrices: bool = True, standalone: bool = False) -> str:
    """LaTeX of the state equations, the outputs and (optionally) A, B, C, D.

    Parameters
    ----------
    eqs : StateEquations
    matrices : bool
        Also give the Jacobian matrices (exact for linear models).
    standalone : bool
        A complete document that ``pdflatex`` compiles.

    Examples
    --------
    >>> from bondgraph import BondGraph, derive_equations
    >>> bg = BondGraph().add("V", "Se", input="u").add("J", "1").add("R", "R", value=1.0)
    >>> _ = bg.add("L", "I", value=2.0)
    >>> for a, b in [("V", "J"), ("J", "R"), ("J", "L")]:
    ...     _ = bg.connect(a, b)
    >>> print(derive_equations(bg).latex(matrices=False))
    \\begin{aligned}
    \\dot{p}_{L} &= - \\frac{R p_{L}}{L} + u
    \\end{aligned}
    """
    names = symbol_names(eqs)
    rows = [
        rf"\dot{{{_subscripted(s.name)}}} &= {sympy.latex(rhs, symbol_names=names)}"
        for s, rhs in zip(eqs.state_symbols, eqs.rhs)
    ]
    for name, expression in zip(eqs.outputs, eqs.output_rhs):
        rows.append(f"{_subscripted(name)} &= {sympy.latex(expression, symbol_names=names)}")
    aligned = "\\begin{aligned}\n" + " \\\\\n".join(rows) + "\n\\end{aligned}"
    blocks = [f"{key} = {_matrix(value, names)}" for key, value in _jacobians(eqs).items()] if matrices else []
    shown = "\\[\n" + ",\\quad\n".join(blocks) + "\n\\]" if blocks else ""
    if not standalone:
        return aligned + ("\n" + shown if shown else "")
    return (
        "\\documentclass{article}\n\\usepackage{amsmath}\n\\begin{document}\n"
        f"\\section*{{{sympy.latex(sympy.Symbol(eqs.model.name))}}}\n"
        f"\\[\n{aligned}\n\\]\n{shown}\n\\end{{document}}\n"
    )
