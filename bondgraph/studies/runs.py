"""One chunk of runs, in whichever process is given it: the equations compiled once, re-parameterised per run.

:func:`evaluate` is what every executor calls. The first chunk of a study in a
process compiles its equations (:func:`bondgraph.numeric.parametric_model`:
the parameters are arguments) and keeps them under the study's token; every
later chunk binds its parameter values only.

A linear, time-invariant model with constant inputs is not integrated: its
matrices are evaluated per run from functions of the parameters, the
eigenvalues of a chunk come from one :func:`numpy.linalg.eigvals` of the
stack, and the response to the held ``B u + f0`` is exact, all runs stepped
at once (:func:`bondgraph.numeric.exact.linear_response`). Any other model is solved
by the same solver as :func:`bondgraph.simulate` would choose, with the same
tolerances. Each run is computed alone, so a run's numbers do not depend on
the chunk it was in nor on the executor.
"""

from __future__ import annotations

import math
import pickle
import threading
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import sympy

from ..linear import LinearSystem
from ..numeric.compiled import lambdified
from ..numeric.exact import linear_response
from ..numeric.once import PerEquations
from ..numeric.parametric import ParametricModel, parametric_model
from ..simulation.budget import MAX_MEMORY, Budget
from ..simulation.signals import input_function
from ..simulation.solvers import _finite_jacobian, _simulate_ivp, linear_overflow, simulate
from .plan import Task

__all__ = ["Chunk", "Evaluator", "evaluate", "evaluate_payload", "evaluator"]


@dataclass
class Chunk:
    """The results of runs ``start .. start + done - 1`` (``done`` is short of the chunk after a fail-fast stop)."""

    start: int
    done: int
    outputs: np.ndarray  # (runs, outputs, times)
    final: np.ndarray  # (runs, states)
    eigenvalues: np.ndarray  # (runs, states), complex
    metrics: np.ndarray  # (runs, outputs, metrics)
    errors: list[str]


_CACHE: dict[str, Evaluator] = {}
_LOCK = threading.Lock()


def evaluator(task: Task) -> Evaluator:
    """The compiled study of ``task`` in this process (made on first use)."""
    with _LOCK:
        found = _CACHE.get(task.token)
        if found is None:
            if len(_CACHE) > 8:  # a long-lived worker: forget the oldest studies
                _CACHE.pop(next(iter(_CACHE)))
            found = _CACHE[task.token] = Evaluator(task)
        return found


def evaluate(task: Task, start: int, values: np.ndarray) -> Chunk:
    """The runs ``start, start + 1, ...`` with the swept parameters ``values[i]``."""
    return evaluator(task).chunk(start, np.asarray(values, dtype=float))


def evaluate_payload(token: str, payload: bytes, start: int, values: np.ndarray) -> Chunk:
    """:func:`evaluate` for an executor that sends the study with every chunk: unpickled once per process."""
    with _LOCK:
        found = _CACHE.get(token)
    if found is None:
        found = evaluator(pickle.loads(payload))
    return found.chunk(start, np.asarray(values, dtype=float))


_LINEAR: PerEquations[Callable[..., Any]] = PerEquations()


def _linear_functions(eqs: Any, symbols: Sequence[sympy.Symbol]) -> Callable[..., Any]:
    """:func:`_compile_linear` of ``eqs``, once per equations and process."""
    return _LINEAR.get(eqs, lambda: _compile_linear(eqs, symbols))


def _compile_linear(eqs: Any, symbols: Sequence[sympy.Symbol]) -> Callable[..., Any]:
    """``(A, B, C, D, f0, y0)`` of a linear, time-invariant model as one function of the parameters."""
    jac = eqs.jacobians
    zero = {s: 0 for s in (*eqs.state_symbols, *eqs.input_symbols, *eqs.derivative_symbols)}
    f0 = sympy.Matrix([e.xreplace(zero) for e in eqs.rhs])
    y0 = sympy.Matrix([e.xreplace(zero) for e in eqs.output_rhs])
    parts = [sympy.Matrix(m) for m in (jac.A, jac.B, jac.C, jac.D)] + [f0, y0]
    shapes = [p.shape for p in parts]
    flat = [entry for part in parts for entry in part]
    function = lambdified(flat, [], [], (len(flat),), symbols)
    no_states = np.zeros(0)

    def matrices(vector: np.ndarray) -> list[np.ndarray]:
        values = function(0.0, no_states, None, np.asarray(vector, dtype=float))
        out, k = [], 0
        for rows, columns in shapes:
            out.append(values[k:k + rows * columns].reshape(rows, columns))
            k += rows * columns
        return out

    return matrices


class Evaluator:
    """The study of one :class:`~bondgraph.studies.plan.Task`, compiled in this process."""

    def __init__(self, task: Task) -> None:
        self.task = task
        eqs = task.eqs
        self.eqs = eqs
        self.symbols = list(eqs.parameters)
        order = [s.name for s in self.symbols]
        self.base = np.array([task.fixed.get(name, math.nan) for name in order], dtype=float)
        self.where = np.array([order.index(name) for name in task.swept], dtype=int)
        self.inputs = eqs.inputs + tuple(s.name for s in eqs.derivative_symbols)
        self.rows = [("y", eqs.outputs.index(o)) if o in eqs.outputs else ("x", eqs.states.index(o))
                     for o in task.outputs]
        self.lossless = not any(e.spec.is_resistor for e in eqs.model.elements)
        self.parametric: ParametricModel | None = None
        self.matrices: Callable[..., Any] | None = None
        if task.exact:
            self.matrices = _linear_functions(eqs, self.symbols)
            assert task.held is not None
            self.u = np.array([task.held[name] for name in self.inputs], dtype=float)
        elif task.method != "midpoint":
            self.parametric = parametric_model(eqs)
        self.signal = input_function(self.inputs, task.u, eqs.model.name)

    def vector(self, row: np.ndarray) -> np.ndarray:
        vector = self.base.copy()
        vector[self.where] = row
        return vector

    def _empty(self, start: int, runs: int) -> Chunk:
        task = self.task
        n, k, r = len(self.eqs.states), len(task.times), len(task.outputs)
        return Chunk(
            start=start, done=0,
            outputs=np.full((runs, r, k), math.nan), final=np.full((runs, n), math.nan),
            eigenvalues=np.full((runs, n), complex(math.nan, math.nan)),
            metrics=np.full((runs, r, len(task.metrics)), math.nan), errors=[""] * runs,
        )

    def chunk(self, start: int, values: np.ndarray) -> Chunk:
        values = values.reshape(values.shape[0], -1)
        out = self._empty(start, values.shape[0])
        if self.matrices is not None:
            self._exact(values, out)
            return out
        for i, row in enumerate(values):
            try:
                self._integrate(self.vector(row), i, out)
            except Exception as error:  # a failed run is recorded, not fatal
                out.errors[i] = _message(error)
                out.outputs[i], out.final[i] = math.nan, math.nan
                out.eigenvalues[i], out.metrics[i] = complex(math.nan, math.nan), math.nan
                if self.task.fail_fast:
                    out.done = i + 1
                    return out
            out.done = i + 1
        return out

    # -- a nonlinear (or not constant-input) model: the solver simulate chooses --------------------
    def _integrate(self, vector: np.ndarray, i: int, out: Chunk) -> None:
        task, eqs = self.task, self.eqs
        options = task.options
        budget = Budget.checked(options.get("max_steps"), options.get("max_memory", MAX_MEMORY))
        if self.parametric is None:  # the midpoint rule: simulate itself, at these parameters
            result = simulate(
                eqs, task.times, task.x0, task.u, method=task.method, rtol=options["rtol"], atol=options["atol"],
                parameters=dict(zip((s.name for s in self.symbols), vector.tolist())), max_step=options["max_step"],
                progress=False, max_steps=budget.max_steps, max_memory=budget.max_memory,
            )
            model = None
        else:
            model = self.parametric.bind(vector)
            result = _simulate_ivp(
                model, eqs.model.name, task.times, task.x0, task.u, task.method, options["rtol"], options["atol"],
                None, options["max_step"], lossless=self.lossless, progress=False, budget=budget,
            )
        x, y = np.asarray(result.x, dtype=float), np.asarray(result.y, dtype=float)
        for j, (kind, index) in enumerate(self.rows):
            out.outputs[i, j] = (y if kind == "y" else x)[index]
        out.final[i] = x[:, -1]
        if task.eigenvalues and x.shape[0]:
            model = model or parametric_model(eqs).bind(vector)
            t0 = float(task.times[0])
            jacobian: Any = _finite_jacobian(model, t0, np.asarray(task.x0, dtype=float), self.signal(t0))
            dense = jacobian.toarray() if hasattr(jacobian, "toarray") else np.asarray(jacobian, dtype=float)
            out.eigenvalues[i] = np.linalg.eigvals(dense)

    # -- linear, time-invariant, constant inputs: exact, batched ---------------------------------------
    def _exact(self, values: np.ndarray, out: Chunk) -> None:
        assert self.matrices is not None
        task, eqs = self.task, self.eqs
        runs, n = values.shape[0], len(eqs.states)
        times = np.asarray(task.times, dtype=float)
        steps = np.diff(times)
        parts = [self.matrices(self.vector(row)) for row in values]
        a = np.array([p[0] for p in parts]).reshape(runs, n, n)
        held = np.zeros((runs, n, 1))  # B u + f0 per run: dx/dt = A x + held
        for i, (_, b_i, _, _, f0, _) in enumerate(parts):
            held[i, :, 0] = (b_i @ self.u if b_i.size else np.zeros(n)) + f0.reshape(-1)
        states = linear_response(a, held, np.asarray(task.x0, dtype=float), times, np.ones((1, times.size)))
        eigenvalues = np.linalg.eigvals(a) if n else np.zeros((runs, 0), dtype=complex)
        for i, (_, b_i, c_i, d_i, _, y0) in enumerate(parts):
            try:
                x = states[i]
                if not np.all(np.isfinite(x)):
                    span = float(times[-1] - times[0]) if times.size > 1 else 0.0
                    longest = float(steps.max(initial=0.0))  # the longest step: one exp(M h) each
                    raise ArithmeticError("the linear response is not finite: " + linear_overflow(a[i], span, longest))
                for j, (kind, index) in enumerate(self.rows):
                    if kind == "x":
                        out.outputs[i, j] = x[index]
                    else:
                        row = (c_i[index][:, None] * x).sum(axis=0) if n else np.zeros(times.size)
                        constant = float((d_i[index] * self.u).sum()) + float(y0.reshape(-1)[index])
                        out.outputs[i, j] = row + constant
                out.final[i] = x[:, -1]
                out.eigenvalues[i] = eigenvalues[i]
                if task.metrics:
                    self._metrics(a[i], b_i, c_i, d_i, i, out)
            except Exception as error:
                out.errors[i] = _message(error)
                out.outputs[i], out.final[i] = math.nan, math.nan
                out.eigenvalues[i], out.metrics[i] = complex(math.nan, math.nan), math.nan
                if task.fail_fast:
                    out.done = i + 1
                    return
            out.done = i + 1

    def _metrics(self, a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray, i: int, out: Chunk) -> None:
        from ..analysis import step_metrics

        task, eqs = self.task, self.eqs
        n = len(eqs.states)
        rows_c = np.array([c[index] if kind == "y" else np.eye(n)[index] for kind, index in self.rows])
        rows_d = np.array([d[index] if kind == "y" else np.zeros(len(self.inputs)) for kind, index in self.rows])
        system = LinearSystem(a, b, rows_c.reshape(len(self.rows), n), rows_d.reshape(len(self.rows), len(self.inputs)),
                              eqs.states, self.inputs, task.outputs, name=eqs.model.name)
        for j, name in enumerate(task.outputs):
            metrics = step_metrics(system, input=task.metrics_input or eqs.inputs[0], output=name)
            for k, metric in enumerate(task.metrics):
                value = getattr(metrics, metric)
                out.metrics[i, j, k] = math.nan if value is None else float(value)


def _message(error: BaseException) -> str:
    text = str(error) or type(error).__name__
    return text if type(error).__module__.startswith("bondgraph") else f"{type(error).__name__}: {text}"
