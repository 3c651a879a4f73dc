"""The linear system of state equations: exact if they are linear, else their Jacobians at a point."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence

import numpy as np
import sympy

from ..checks import check_numbers, refusal
from ..derive.derivatives import kink_note
from ..derive.equations import StateEquations
from ..derive.located import located
from ..derive.switching import Switching
from ..errors import AlgebraicLoopError, ParameterError
from ..expr import TIME
from ..functions import difference_quotient, difference_step
from ..linear import LinearSystem
from .compiled import lambdified
from .loops import LoopSolver
from .values import parameter_values

__all__ = ["SIDES", "linearize"]

def _operating_point(
    eqs: StateEquations, at: Mapping[str, float] | None, extra_inputs: Sequence[sympy.Symbol]
) -> dict[sympy.Symbol, float]:
    by_name = {s.name: s for s in (*eqs.state_symbols, *eqs.input_symbols, *extra_inputs)}
    if at is not None and not isinstance(at, Mapping):
        raise refusal("operating point at", "a mapping of state and input names (and t) to numbers, or None", at,
                      argument="at", wrong=True)
    numbers = check_numbers(at, "operating point at", [*by_name, "t"], "among the states and inputs (or t)")
    point: dict[sympy.Symbol, float] = {symbol: numbers.get(name, 0.0) for name, symbol in by_name.items()}
    point[TIME] = numbers.get("t", 0.0)
    return point


def _evaluate_derivatives(
    matrix: sympy.ImmutableSparseMatrix,
    at: Mapping[sympy.Basic, float],
    what: str,
    rows: Sequence[sympy.Expr],
    columns: Sequence[sympy.Symbol],
    notes: list[str],
) -> np.ndarray:
    """The Jacobian ``d(rows)/d(columns)`` at ``at``; an entry with no value there becomes a difference.

    An entry has no value where the derivative is not defined (``sqrt(abs(v))``
    at ``v = 0``, ``abs(v)`` times a vanishing factor's infinite slope): the
    difference quotient of the row itself is used then, central where the row
    is defined on both sides, one-sided where it is not, and ``notes`` says so.
    """
    out = np.zeros(matrix.shape)
    for (i, j), entry in matrix.todok().items():
        value = sympy.sympify(entry.xreplace(at))
        where = f"{what}[{i}, {j}]"
        if value.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo) and not rows[i].xreplace(at).has(
            sympy.zoo, sympy.nan, sympy.oo, -sympy.oo
        ):
            out[i, j] = _difference(rows[i], columns[j], at, where, notes)
        else:
            out[i, j] = _to_float(value, where)
    return out


_UNDEFINED_SIDE = {"central": "", "forward": " (the row is not defined below)",
                   "backward": " (the row is not defined above)"}


def _difference(
    row: sympy.Expr, column: sympy.Symbol, at: Mapping[sympy.Basic, float], where: str, notes: list[str]
) -> float:
    x0 = float(at[column])
    step = difference_step(x0)

    def value(x: float) -> float | None:
        number = complex(sympy.sympify(row.xreplace({**at, column: x})).evalf())
        return number.real if math.isfinite(abs(number)) and number.imag == 0.0 else None

    quotient = difference_quotient(value(x0 + step), value(x0), value(x0 - step), step)
    if quotient is None:
        return _to_float(sympy.nan, where)
    slope, how = quotient.slope, f"a {quotient.side} difference{_UNDEFINED_SIDE[quotient.side]}"
    notes.append(
        f"{where} = d/d({column}) has no value at the operating point ({column} = {x0:.6g}): "
        f"{how} with step {step:.1e} gives {slope:.6g}"
    )
    return slope


def _to_float(value: sympy.Basic, where: str) -> float:
    value = sympy.sympify(value)
    if value.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo):
        raise AlgebraicLoopError(
            f"{where}: a denominator vanishes at these parameter values; an algebraic loop or "
            "a dependent-storage system is singular there (a loop gain of exactly 1)"
        )
    try:
        number = float(value)
    except TypeError:
        names = sorted(str(s) for s in value.free_symbols)
        raise ParameterError(f"{where}: no numeric value for {', '.join(names)}", names) from None
    if not math.isfinite(number):
        raise ParameterError(f"{where}: the value is {number}, expected a finite number")
    return number


#: The sides of a switching point :func:`linearize` may be told to take.
SIDES = {"right": "its switching function just above 0", "left": "its switching function just below 0"}


@located
def linearize(
    eqs: StateEquations,
    at: Mapping[str, float] | None = None,
    parameters: Mapping[str, float] | None = None,
    *,
    side: str | None = None,
) -> LinearSystem:
    """The linear system of ``eqs``: exact if linear, else the Jacobian at ``at``.

    Parameters
    ----------
    eqs : StateEquations
    at : mapping of str to float, optional
        State and input values (and ``t``); missing ones are 0.
    parameters : mapping of str to float, optional
        Values that replace the model's own.
    side : {"right", "left"}, optional
        Where the operating point is at a switching point of a nonsmooth law
        (:attr:`StateEquations.switching`: ``sign(v)`` at ``v = 0``), the
        side whose slopes to take: ``"right"`` takes every such function as
        it is where its switching function is just above 0 (``abs(v)`` as
        ``v``, ``sign(v)`` as 1), ``"left"`` just below (``-v``, -1). Without
        it, a kink (``abs``, ``min``, ``max``) takes the slope the notes of
        the result name, and a jump (``sign``, ``heaviside``) is refused.

    Raises
    ------
    ParameterError
        If a parameter has no value, a value is not a finite number (numpy's
        count), ``at`` or ``parameters`` is not a mapping, or names something
        the model does not have; if the operating point is at the jump of a
        law and no ``side`` is given, or ``side`` is not one of the two.
    """
    if side is not None and side not in SIDES:
        raise refusal("linearize: side", f"one of {', '.join(map(repr, SIDES))} or None", side, argument="side",
                      wrong=not isinstance(side, str))
    values: dict[sympy.Basic, float] = dict(parameter_values(eqs, parameters))
    extra = list(eqs.derivative_symbols)
    values.update(_operating_point(eqs, at, extra))
    states = list(eqs.state_symbols)
    inputs = list(eqs.input_symbols) + extra
    if eqs.algebraic:
        values.update(zip(eqs.algebraic, _loop_values(eqs, values, states, inputs)))
    switched = [switch for switch in eqs.switching if switch.point.at(values)]
    notes: list[str] = []
    if side is None:
        _refuse_jumps(eqs, [switch for switch in switched if switch.jumps and _jumps_here(eqs, switch, values)], values)
        notes = [kink_note(switch.point.node) for switch in switched]
    elif switched:
        eqs, notes = _on_side(eqs, switched, side)
    jac = eqs.jacobians
    rhs, ys, gs = list(eqs.rhs), list(eqs.output_rhs), list(eqs.residuals)
    a, b, c, d = (
        _evaluate_derivatives(m, values, name, rows, columns, notes)
        for m, name, rows, columns in (
            (jac.A, "A", rhs, states), (jac.B, "B", rhs, inputs), (jac.C, "C", ys, states), (jac.D, "D", ys, inputs)
        )
    )
    if eqs.algebraic:
        zs = list(eqs.algebraic)
        gz = _evaluate_derivatives(jac.Gz, values, "dg/dz", gs, zs, notes)
        gx = _evaluate_derivatives(jac.Gx, values, "dg/dx", gs, states, notes)
        gu = _evaluate_derivatives(jac.Gu, values, "dg/du", gs, inputs, notes)
        try:
            dz_dx, dz_du = -np.linalg.solve(gz, gx), -np.linalg.solve(gz, gu)
        except np.linalg.LinAlgError:
            raise AlgebraicLoopError(
                f"model {eqs.model.name!r}: the algebraic loop in {', '.join(map(str, zs))} is singular "
                "at the operating point (its Jacobian dg/dz is not invertible there)",
                [str(z) for z in zs],
            ) from None
        fz = _evaluate_derivatives(jac.Az, values, "df/dz", rhs, zs, notes)
        hz = _evaluate_derivatives(jac.Cz, values, "dy/dz", ys, zs, notes)
        a, b, c, d = a + fz @ dz_dx, b + fz @ dz_du, c + hz @ dz_dx, d + hz @ dz_du
    for matrix in (a, b, c, d):
        matrix.setflags(write=False)
    return LinearSystem(
        A=a, B=b, C=c, D=d,
        states=eqs.states,
        inputs=eqs.inputs + tuple(s.name for s in extra),
        outputs=eqs.outputs,
        operating_point={str(k): values[k] for k in (*states, *inputs)},
        notes=tuple(notes),
        name=eqs.model.name,
    )


def _jumps_here(eqs: StateEquations, switch: Switching, values: Mapping[sympy.Basic, float]) -> bool:
    """True when a row of ``eqs`` takes different values on the two sides of ``switch`` at ``values``.

    ``sign(v)*sqrt(abs(v))`` holds a jump, yet is continuous at ``v = 0``: its
    slope there is found as where a slope has no value.
    """
    node = switch.point.node
    right, left = switch.point.branch("right"), switch.point.branch("left")
    if right is None or left is None:
        return True
    for row in (*eqs.rhs, *eqs.output_rhs, *eqs.residuals):
        if row.has(node):
            above = complex(sympy.sympify(row.xreplace({node: right}).xreplace(values)).evalf())
            below = complex(sympy.sympify(row.xreplace({node: left}).xreplace(values)).evalf())
            if above != below:  # NaN included
                return True
    return False


def _refuse_jumps(eqs: StateEquations, jumps: Sequence[Switching], values: Mapping[sympy.Basic, float]) -> None:
    """Refuse an operating point at the jump of a law: the slope there is not a number."""
    if not jumps:
        return
    first = jumps[0]
    variables = {*eqs.state_symbols, *eqs.input_symbols, *eqs.derivative_symbols, *eqs.algebraic}
    point = ", ".join(f"{s} = {values[s]:.6g}" for s in sorted(first.switching.free_symbols & variables, key=str))
    raise ParameterError(
        f"linearize: model {eqs.model.name!r}: at the operating point ({point}) {first.describe()}: the law has "
        "no slope there; give side='right' or side='left' to take the slopes on one side, or another point",
        ["at", "side", *([first.element] if first.element else [])], element=first.element or "",
        argument="at",
    )


def _on_side(eqs: StateEquations, switched: Sequence[Switching], side: str) -> tuple[StateEquations, list[str]]:
    """``eqs`` with each law at its switching point replaced by its expression on ``side``, and notes that say so."""
    branches, notes = {}, []
    for switch in switched:
        branch = switch.point.branch(side)
        if branch is None:
            if switch.jumps:
                raise ParameterError(
                    f"linearize: model {eqs.model.name!r}: {switch.describe()} at the operating point, and its "
                    f"sides are not one expression each; linearize at another point", ["at", "side"],
                    element=switch.element or "", argument="side",
                )
            notes.append(kink_note(switch.point.node))
            continue
        branches[switch.point.node] = branch
        notes.append(
            f"{switch.describe()}: taken on its {side} side ({SIDES[side]}), as {sympy.sstr(branch)}"
        )
    if not branches:
        return eqs, notes
    rows = {name: sympy.ImmutableMatrix(getattr(eqs, name).xreplace(branches)) if getattr(eqs, name).shape[0]
            else getattr(eqs, name) for name in ("rhs", "output_rhs", "residuals")}
    return dataclasses.replace(eqs, **rows), notes


def _loop_values(
    eqs: StateEquations, values: Mapping[sympy.Basic, float], states: list[sympy.Symbol], inputs: list[sympy.Symbol]
) -> np.ndarray:
    """The unknowns of the implicit loops at the operating point, by Newton iteration."""
    zs = list(eqs.algebraic)
    known = {k: v for k, v in values.items() if k not in set(states) | set(inputs) and k != TIME}
    gs = [g.xreplace(known) for g in eqs.residuals]
    gz = [entry.xreplace(known) for entry in eqs.jacobians.Gz.tolist() for entry in entry]
    uz = inputs + zs
    solver = LoopSolver(
        lambdified(gs, states, uz, (len(zs),)),
        lambdified(gz, states, uz, (len(zs), len(zs))),
        len(inputs), [z.name for z in zs],
    )
    x = np.array([values[s] for s in states])
    u = np.array([values[s] for s in inputs])
    return solver.solve(float(values[TIME]), x, u)


