# (A, B, C, D, G, X: the names control theory gives them.)
"""Symbolic transfer functions: ``C (s I - A)^{-1} B + D`` of the state equations, exactly, in sympy."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import sympy

from ..derive import budget
from ..derive.equations import StateEquations
from ..errors import ModelError
from ..expr import TIME
from ..numeric import check_equations, parameter_values
from .channels import pick

__all__ = ["s", "symbolic_transfer_function"]

#: The Laplace variable of :func:`symbolic_transfer_function`.
s = sympy.Symbol("s")


def symbolic_transfer_function(
    eqs: StateEquations,
    input: str | None = None,
    output: str | None = None,
    *,
    values: bool | Mapping[str, float] = False,
) -> sympy.Expr:
    """``C (s I - A)^{-1} B + D`` in the Laplace variable :data:`s`, exactly.

    ``A, B, C, D`` are the symbolic Jacobians of ``eqs.rhs`` and
    ``eqs.output_rhs``; the result is exact for linear models. It is computed
    from two fraction-free determinants, ``det(s I - A + B C)`` and
    ``det(s I - A)`` (the matrix determinant lemma), and brought to one
    fraction with ``sympy.cancel``: a polynomial numerator over a polynomial
    denominator, each grouped by powers of ``s``, with the product of
    parameters common to all its terms taken out. With symbols for the
    parameters, a model too large for this within seconds is refused (give
    ``values=True``); with numbers, any size is formed. When
    the model needs the time derivative ``u'`` of the input, ``u'`` enters as
    ``s u`` (zero initial conditions).

    Parameters
    ----------
    eqs : StateEquations
    input, output : str, optional
        Default: the only one.
    values : bool or mapping of str to float
        ``True`` substitutes the model's parameter values (a mapping: with
        these overrides); the coefficients are then floats and the
        denominator is monic.

    Returns
    -------
    sympy.Expr

    Raises
    ------
    ModelError
        If the model is not linear in its states and inputs, an input or
        output name is unknown, a parameter is called ``s``, or (without
        ``values``) the symbolic result is too large to form.
    ParameterError
        With ``values``, if a parameter has no value.

    Examples
    --------
    >>> import bondgraph as bgt
    >>> bg = bgt.loads('''
    ... elements:
    ...   - {name: V, type: Se, input: u}
    ...   - {name: J, type: "1"}
    ...   - {name: R, type: R, value: 2.0}
    ...   - {name: L, type: I, value: 0.5}
    ... bonds: [[V, J], [J, R], [J, L]]
    ... outputs: [L.f]
    ... ''')
    >>> eqs = bgt.derive_equations(bg)
    >>> symbolic_transfer_function(eqs)
    1/(L*s + R)
    >>> symbolic_transfer_function(eqs, values=True)
    2.0/(s + 4.0)
    """
    check_equations(eqs, linear=False)
    if not isinstance(values, (bool, Mapping)):
        raise ModelError(f"values: expected True, False or a mapping of parameter values, found {values!r}")
    u = eqs.input_symbols[pick("input", input, list(eqs.inputs))]
    y_index = pick("output", output, list(eqs.outputs))
    clash = sorted({str(x) for x in (*eqs.parameters, *eqs.state_symbols) if str(x) == s.name})
    if clash:
        raise ModelError(
            f"model {eqs.model.name!r}: a parameter or state is called 's', the Laplace variable "
            "of the transfer function; rename it"
        )
    xs = list(eqs.state_symbols)
    jac = eqs.jacobians
    columns = [*eqs.input_symbols, *eqs.derivative_symbols]
    u_column = columns.index(u)
    derivative = dict(zip(eqs.input_derivatives, eqs.derivative_symbols, strict=True)).get(u.name)
    du_column = None if derivative is None else columns.index(derivative)
    A = sympy.Matrix(jac.A)
    B = _input_column(jac.B, u_column, du_column)
    C = sympy.Matrix(jac.C[y_index, :]) if xs else sympy.zeros(1, 0)
    D = _input_column(jac.D[y_index, :], u_column, du_column)
    _check_linear(eqs, (A, B, C, D))
    if values is not False:
        overrides = values if isinstance(values, Mapping) else None
        exact = {k: sympy.Rational(repr(v)) for k, v in parameter_values(eqs, overrides).items()}
        A, B, C, D = (M.xreplace(exact) for M in (A, B, C, D))
    n = len(xs)
    if not n:
        return _tidy(sympy.cancel(sympy.together(D[0, 0])), numeric=values is not False)
    # G = C (sI - A)^-1 B + D = (det(sI - A + B C) - det(sI - A)) / det(sI - A) + D, by the
    # matrix determinant lemma: two fraction-free determinants of polynomial matrices, then one
    # cancellation of polynomials, instead of cancelling the nested fractions of a solve
    open_loop = s * sympy.eye(n) - A
    if values is False:
        _within_budget(eqs, open_loop + B * C)
    scales = [_row_denominator([*open_loop.row(i), *(B[i, 0] * C).row(0)]) for i in range(n)]
    scaled = sympy.diag(*scales)
    closed = _polynomial(scaled * (open_loop + B * C))
    opened = _polynomial(scaled * open_loop)
    den = _determinant(opened)
    num = _determinant(closed) - den
    G = sympy.cancel(num / den + D[0, 0]) if D[0, 0] != 0 else sympy.cancel(num / den)
    return _tidy(G, numeric=values is not False)


_MATRIX_TERMS = 600
"""Most terms (estimated over common denominators) in ``s I - A + B C`` for a transfer function
with symbols: past it the determinants take many seconds (about 3000 terms: 9 s; 330: 0.5 s)."""


def _row_denominator(entries: Sequence[sympy.Expr]) -> sympy.Expr:
    """The least common multiple of the denominators of ``entries``: it makes the row polynomial."""
    return sympy.lcm_list([sympy.denom(sympy.together(e)) for e in entries])


def _polynomial(matrix: sympy.Matrix) -> sympy.Matrix:
    return matrix.applyfunc(lambda e: sympy.expand(sympy.cancel(e)))


def _determinant(entries: sympy.Matrix) -> sympy.Expr:
    """The determinant of a matrix of polynomials, fraction-free (Bareiss over a polynomial ring)."""
    from sympy.polys.matrices import DomainMatrix

    domain_matrix = DomainMatrix.from_Matrix(entries)
    return domain_matrix.domain.to_sympy(domain_matrix.det())


def _within_budget(eqs: StateEquations, matrix: sympy.Matrix) -> None:
    """Refuse a symbolic determinant too large to expand: its cost grows steeply with the terms.

    The terms of the entries brought over common denominators are estimated
    before anything is expanded.
    """
    terms = sum(budget.expanded_terms(entry, _MATRIX_TERMS) for entry in matrix if entry != 0)
    if terms > _MATRIX_TERMS:
        raise ModelError(
            f"model {eqs.model.name!r}: a symbolic transfer function of these {matrix.rows} states is "
            f"too large to form (about {terms} terms in s I - A + B C over common denominators, at most "
            f"{_MATRIX_TERMS}); give values=True for numeric coefficients, or use "
            "transfer_function(eqs.linearize())"
        )


def _input_column(block: sympy.MatrixBase, u: int, derivative: int | None) -> sympy.Matrix:
    """The column of input ``u`` (plus ``s`` times that of its derivative) of a Jacobian block."""
    column = sympy.Matrix(block[:, u])
    if derivative is not None:
        column = column + s * sympy.Matrix(block[:, derivative])
    return column


def _check_linear(eqs: StateEquations, matrices: Sequence[sympy.Matrix]) -> None:
    if eqs.switching:
        raise ModelError(
            f"model {eqs.model.name!r}: a symbolic transfer function needs equations linear in the states and "
            f"inputs, but {eqs.switching[0].describe()}; linearize at an operating point away from it and use "
            "transfer_function(eqs.linearize(at=...)) instead", element=eqs.switching[0].element or "",
        )
    variables = {*eqs.state_symbols, *eqs.input_symbols, *eqs.derivative_symbols, TIME}
    found = set()
    for matrix in matrices:
        found |= matrix.free_symbols & variables
    if found:
        names = ", ".join(sorted(str(v) for v in found))
        raise ModelError(
            f"model {eqs.model.name!r}: a symbolic transfer function needs equations linear in the "
            f"states and inputs, but the Jacobians depend on {names}; linearize at an operating "
            "point and use transfer_function(eqs.linearize(at=...)) instead"
        )


def _tidy(G: sympy.Expr, numeric: bool) -> sympy.Expr:
    """A polynomial in ``s`` over a polynomial in ``s``.

    Symbolic: the monomial common to all terms of the numerator and of the
    denominator is taken out, and the terms are grouped by powers of ``s``.
    Numeric: the denominator is monic and the coefficients are floats.
    """
    num, den = sympy.fraction(G)
    if numeric:
        pn, pd = sympy.Poly(num, s), sympy.Poly(den, s)
        lead = pd.LC()

        def build(p: sympy.Poly) -> sympy.Expr:
            terms = []
            for (k,), c in p.terms():
                c = c / lead
                terms.append((c if c == 1 else sympy.Float(c, 15)) * s**k)
            return sympy.Add(*terms)

        return build(pn) / build(pd)
    cn, num = _monomial_content(sympy.expand(num))
    cd, den = _monomial_content(sympy.expand(den))
    top = _by_powers(num)
    if top and top[max(top)].could_extract_minus_sign():
        cn, top = -cn, {k: -c for k, c in top.items()}
    bottom = _by_powers(den)

    def polynomial(coefficients: dict[int, sympy.Expr]) -> sympy.Expr:
        return sympy.Add(*(c * s**k for k, c in coefficients.items()))

    return (cn / cd) * polynomial(top) / polynomial(bottom)


def _monomial_content(expr: sympy.Expr) -> tuple[sympy.Expr, sympy.Expr]:
    """``(m, rest)`` with ``expr = m * rest`` and ``m`` the symbol powers (not ``s``) every term has."""
    terms = sympy.Add.make_args(expr)
    common: dict[sympy.Basic, sympy.Expr] | None = None
    for term in terms:
        _, monomial = term.as_coeff_Mul()
        powers = {
            base: exponent
            for base, exponent in monomial.as_powers_dict().items()
            if base.is_Symbol and base != s and exponent.is_Integer and exponent > 0
        }
        common = powers if common is None else {b: min(e, powers[b]) for b, e in common.items() if b in powers}
        if not common:
            return sympy.Integer(1), expr
    content = sympy.Mul(*(b**e for b, e in (common or {}).items()))
    return content, sympy.Add(*(term / content for term in terms))


def _by_powers(expr: sympy.Expr) -> dict[int, sympy.Expr]:
    """The coefficients of ``expr``, a polynomial in ``s``, by power."""
    found = sympy.collect(expr, s, evaluate=False)
    coefficients: dict[int, sympy.Expr] = {}
    for key, value in found.items():
        power = sympy.degree(key, s) if key != 1 else 0
        coefficients[int(power)] = coefficients.get(int(power), sympy.Integer(0)) + value
    return coefficients
