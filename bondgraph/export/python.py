"""Standalone Python: one module needing numpy only (no sympy, no bondgraph).

The module has ``rhs(t, x, u, p)``, ``outputs(t, x, u, p)``,
``jacobian(t, x, u, p)`` and ``solve_loops(t, x, u, p)``; ``u`` and ``p``
may be left out (inputs 0, the model's parameter values), and ``p`` may be
an array in the order of ``PARAMETERS`` or a mapping of some parameter
names to values. A loop that Newton cannot solve raises ``LoopError``.
The model's name and description are ``MODEL`` and ``DESCRIPTION``: like
every name, they are written as string literals only, never into the
module's docstring or a comment.
"""

from __future__ import annotations

from collections.abc import Iterable

import sympy
from sympy.printing.numpy import NumPyPrinter

from ..numeric import loops
from .plan import Plan
from .printing import Printed, array_symbols, print_rows
from .text import fill, python_string

__all__ = ["python_module"]


def _function(name: str, printed: Printed, size: tuple[int, ...], places: list[tuple[int, ...]], doc: str) -> str:
    body = [f'    """{doc}"""']
    body += [f"    {n} = {code}" for n, code in printed.temporaries]
    body.append(f"    out = numpy.zeros({size!r})")
    body += [f"    out[{', '.join(map(str, place))}] = {code}" for place, code in zip(places, printed.rows)]
    body.append("    return out")
    return f"def {name}(t, x, u, p, z):\n" + "\n".join(body) + "\n"


def _strings(texts: Iterable[str]) -> str:
    """A tuple of Python string literals."""
    items = [python_string(t) for t in texts]
    return "(" + ", ".join(items) + ("," if len(items) == 1 else "") + ")"


def _entries(matrix: sympy.Matrix) -> tuple[list[sympy.Expr], list[tuple[int, ...]]]:
    found = [(matrix[i, j], (i, j)) for i in range(matrix.rows) for j in range(matrix.cols) if matrix[i, j] != 0]
    return [e for e, _ in found], [p for _, p in found]


def python_module(plan: Plan) -> str:
    """The text of the module."""
    mapping = array_symbols(plan)
    printer = NumPyPrinter({"fully_qualified_modules": True, "strict": True})
    n, k = len(plan.states), len(plan.unknowns)

    def function(name: str, rows: list[sympy.Expr], size: tuple[int, ...],
                 places: list[tuple[int, ...]] | None, doc: str) -> str:
        printed = print_rows(rows, mapping, printer, "Python", plan.name)
        return _function(name, printed, size, [(i,) for i in range(len(rows))] if places is None else places, doc)

    blocks = [
        function("_f", list(plan.rhs), (n,), None, "The state derivatives."),
        function("_h", list(plan.ys), (len(plan.ys),), None, "The outputs."),
        function("_fx", _entries(plan.fx)[0], (n, n), _entries(plan.fx)[1], "d(rhs)/dx, z held."),
    ]
    if k:
        blocks += [
            function("_g", list(plan.gs), (k,), None, "The loop residuals."),
            function("_gz", _entries(plan.gz)[0], (k, k), _entries(plan.gz)[1], "d(residuals)/dz."),
            function("_gx", _entries(plan.gx)[0], (k, n), _entries(plan.gx)[1], "d(residuals)/dx."),
            function("_fz", _entries(plan.fz)[0], (n, k), _entries(plan.fz)[1], "d(rhs)/dz."),
        ]
    imports = sorted({module for module in printer.module_imports if module != "numpy"} | {"math"})
    units = {q.name: q.unit for g in (plan.states, plan.inputs, plan.outputs) for q in g if q.unit}
    header = [
        '"""State equations of a bond graph, exported by bondgraph. Needs numpy only.',
        "",
        "MODEL is the model's name and DESCRIPTION its description. rhs(t, x, u=None, p=None),",
        "outputs(...), jacobian(...) (the total d(rhs)/dx through the algebraic loops) and",
        "solve_loops(...). x in the order of STATES, u of INPUTS; p an array in the order of",
        "PARAMETERS or a mapping of parameter names to values (default: the model's).",
        '"""',
        "",
        *(f"import {m}" for m in imports),
        "",
        "import numpy",
        "",
        f"MODEL = {python_string(plan.name)}",
        f"DESCRIPTION = {python_string(plan.description)}",
        f"STATES = {_strings(q.name for q in plan.states)}",
        f"INPUTS = {_strings(q.name for q in plan.inputs)}",
        f"OUTPUTS = {_strings(q.name for q in plan.outputs)}",
        f"UNKNOWNS = {_strings(q.name for q in plan.unknowns)}",
        "#: The parameters and the model's values, in the order of the array p.",
        f"PARAMETERS = {{{', '.join(f'{python_string(q.name)}: {float(q.value)!r}' for q in plan.parameters)}}}",  # type: ignore[arg-type]
        f"UNITS = {{{', '.join(f'{python_string(k)}: {python_string(v)}' for k, v in units.items())}}}",
        "",
        "",
        "",
    ]
    return "\n".join(header) + "\n\n".join(blocks) + "\n\n" + fill(
        _RUNTIME, {"LOOPS": "True" if k else "False", **loops.NEWTON.literals()}
    )


_RUNTIME = r'''_HAS_LOOPS = @LOOPS@


class LoopError(ArithmeticError):
    """Newton iteration found no solution of the model's algebraic loops."""


def parameters(values=None):
    """The parameter array: the model's values, with ``values`` (a mapping by name, or an array) instead."""
    p = numpy.array(list(PARAMETERS.values()), dtype=float)
    if values is None:
        return p
    if hasattr(values, "items"):
        names = list(PARAMETERS)
        for name, value in values.items():
            if name not in PARAMETERS:
                raise KeyError(f"{name!r} is not a parameter of {MODEL}; expected one of {', '.join(names)}")
            p[names.index(name)] = float(value)
        return p
    given = numpy.asarray(values, dtype=float).reshape(-1)
    if given.size != p.size:
        raise ValueError(f"p: expected {p.size} parameter values, found {given.size}")
    return given


def _arguments(x, u, p):
    x = numpy.asarray(x, dtype=float).reshape(-1)
    u = numpy.zeros(max(len(INPUTS), 1)) if u is None or not INPUTS else numpy.asarray(u, dtype=float).reshape(-1)
    return x, u, parameters(p)


def _norm(r):
    return float(numpy.linalg.norm(r)) if numpy.all(numpy.isfinite(r)) else math.inf


def _newton(t, x, u, p, z):
    with numpy.errstate(all="ignore"):
        r = _g(t, x, u, p, z)
        norm = _norm(r)
        for _ in range(@NEWTON_MAX_ITERATIONS@):
            if not math.isfinite(norm):
                return None
            slope = _gz(t, x, u, p, z)
            if not numpy.all(numpy.isfinite(slope)):
                return None
            step = numpy.linalg.lstsq(slope, -r, rcond=None)[0]
            scale = 1.0
            for _ in range(@NEWTON_CUTS@):
                trial = z + scale * step
                r_trial = _g(t, x, u, p, trial)
                norm_trial = _norm(r_trial)
                enough = max(norm, @NEWTON_FLOOR@) * (1.0 - @NEWTON_DECREASE@ * scale)
                if math.isfinite(norm_trial) and norm_trial < enough:
                    break
                scale *= @NEWTON_BACKTRACK@
            else:
                return z if norm <= @NEWTON_RESIDUAL@ else None
            z, r, norm = trial, r_trial, norm_trial
            if numpy.linalg.norm(scale * step) <= @NEWTON_STEP@ * (1.0 + numpy.linalg.norm(z)) or norm == 0.0:
                return z
    return None


def _bracketed(t, x, u, p):
    def g(value):
        with numpy.errstate(all="ignore"):
            return float(_g(t, x, u, p, numpy.array([value]))[0])

    width = @NEWTON_BRACKET_WIDTH@
    for _ in range(@NEWTON_BRACKET_WIDENINGS@):
        if width > @NEWTON_BRACKET_WIDEST@:
            break
        low, high = -width, width
        g_low, g_high = g(low), g(high)
        if math.isfinite(g_low) and math.isfinite(g_high) and g_low * g_high <= 0.0:
            if g_low == 0.0 or g_high == 0.0:
                return numpy.array([low if g_low == 0.0 else high])
            for _ in range(@NEWTON_BISECTIONS@):
                middle = 0.5 * (low + high)
                if middle <= low or middle >= high:
                    break
                g_middle = g(middle)
                if g_middle == 0.0:
                    return numpy.array([middle])
                if not math.isfinite(g_middle):
                    return None
                if (g_middle < 0.0) == (g_low < 0.0):
                    low, g_low = middle, g_middle
                else:
                    high = middle
            return numpy.array([0.5 * (low + high)])
        width *= @NEWTON_BRACKET_GROWTH@
    return None


def _solve(t, x, u, p):
    if not _HAS_LOOPS:
        return numpy.zeros(0)
    z = _newton(t, x, u, p, numpy.zeros(len(UNKNOWNS)))
    if z is None and len(UNKNOWNS) == 1:
        z = _bracketed(t, x, u, p)
    if z is None:
        raise LoopError(f"{MODEL}: no solution found for {', '.join(UNKNOWNS)} at t = {t} (state {list(x)})")
    return z


def solve_loops(t, x, u=None, p=None):
    """The unknowns of the nonlinear algebraic loops (UNKNOWNS), by damped Newton from 0."""
    x, u, p = _arguments(x, u, p)
    return _solve(t, x, u, p)


def rhs(t, x, u=None, p=None):
    """dx/dt, in the order of STATES."""
    x, u, p = _arguments(x, u, p)
    return _f(t, x, u, p, _solve(t, x, u, p))


def outputs(t, x, u=None, p=None):
    """The outputs, in the order of OUTPUTS."""
    x, u, p = _arguments(x, u, p)
    return _h(t, x, u, p, _solve(t, x, u, p))


def jacobian(t, x, u=None, p=None):
    """d(dx/dt)/dx: through the loops, fx - fz gz^-1 gx."""
    x, u, p = _arguments(x, u, p)
    z = _solve(t, x, u, p)
    out = _fx(t, x, u, p, z)
    if _HAS_LOOPS:
        out = out - _fz(t, x, u, p, z) @ numpy.linalg.solve(_gz(t, x, u, p, z), _gx(t, x, u, p, z))
    return out
'''
