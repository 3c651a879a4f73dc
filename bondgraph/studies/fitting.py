"""Fitting a bond graph's parameters to measured time series.

:func:`fit` adjusts parameters within bounds so that the simulated outputs
match measured ones in the least-squares sense
(:func:`scipy.optimize.least_squares`, trust-region reflective). The
Jacobian of the residuals is the output sensitivities ``dy/dp`` of
:mod:`bondgraph.studies.sensitivities`, integrated with the response itself,
so no finite differences are taken. The standard errors come from that
Jacobian at the solution, ``cov = s^2 (J^T J)^-1`` with
``s^2 = RSS / (m - k)``, and the confidence intervals from Student's t.

The measurements come as a DataFrame, a mapping or an array, or from a CSV
file read by :func:`read_data` (a regular file of at most
:data:`MAX_DATA_BYTES` bytes, every cell a number or empty). One rule,
:func:`time_column`, says which column holds the times, for a DataFrame and
a file alike.
"""

from __future__ import annotations

import array
import csv
import io
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..checks import check_array, check_integer, check_names, check_real, check_times, describe, is_real, shown
from ..derive.equations import StateEquations
from ..errors import BondGraphError, BudgetError, ModelError, ModelFileError, ParameterError
from ..io.reading import decode_utf8, read_limited
from ..simulation.budget import FLOAT, MAX_MEMORY, Budget, refuse_memory
from .sensitivities import Compiled, check_bounds, check_sensitivity_model, compile_sensitivities, frozen_array

__all__ = ["MAX_DATA_BYTES", "TIME_COLUMNS", "FitResult", "fit", "read_data", "time_column"]

#: The names of a time column, in any case (``t``, ``T``, ``time``, ``Time``).
TIME_COLUMNS = ("t", "time")
#: The largest data file :func:`read_data` reads (20 MB, about a million rows of a few columns).
MAX_DATA_BYTES = 20_000_000
#: Copies of the residuals' Jacobian (data values x parameters) a fit holds at once: the sensitivities
#: weighted and scaled, the values kept, and least_squares' own (the scaled Jacobian, its SVD, products).
_JACOBIAN_COPIES = 8


@dataclass(frozen=True, eq=False)
class FitResult:
    """Parameters estimated from measured outputs.

    Attributes
    ----------
    parameters, outputs : tuple of str
    estimates : mapping of str to float
    standard_errors : mapping of str to float
        From ``cov = s^2 (J^T J)^-1`` at the solution; infinite for a
        parameter the data do not determine (``J^T J`` singular).
    confidence_intervals : mapping of str to (float, float)
        ``estimate -/+ t(level, m - k) * standard error``.
    level : float
        Of the confidence intervals (0.95).
    covariance : numpy.ndarray
        ``(k, k)``, in the order of ``parameters``.
    t : numpy.ndarray
        The data's times.
    residuals : numpy.ndarray
        Simulated minus measured outputs at the solution, ``(n_t, n_y)``,
        NaN where the data had none.
    rss : float
        The sum of the squared (weighted) residuals.
    dof : int
        Degrees of freedom, ``m - k`` (data points less parameters).
    success : bool
    status : int
        :func:`scipy.optimize.least_squares`'s status (``> 0``: converged).
    message : str
    nfev, njev : int
        Evaluations of the residuals (simulations) and of the Jacobian.
    at_bounds : tuple of str
        Parameters that ended on one of their bounds (their intervals then
        mean little).
    """

    parameters: tuple[str, ...]
    outputs: tuple[str, ...]
    estimates: Mapping[str, float]
    standard_errors: Mapping[str, float]
    confidence_intervals: Mapping[str, tuple[float, float]]
    level: float
    covariance: np.ndarray
    t: np.ndarray
    residuals: np.ndarray
    rss: float
    dof: int
    success: bool
    status: int
    message: str
    nfev: int
    njev: int
    at_bounds: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        for name in ("covariance", "t", "residuals"):
            object.__setattr__(self, name, frozen_array(getattr(self, name)))
        for name in ("estimates", "standard_errors", "confidence_intervals"):
            object.__setattr__(self, name, dict(getattr(self, name)))

    @property
    def correlation(self) -> np.ndarray:
        """The correlation matrix of the estimates (NaN where a standard error is 0 or infinite)."""
        se = np.sqrt(np.diag(self.covariance))
        with np.errstate(divide="ignore", invalid="ignore"):
            out = self.covariance / np.outer(se, se)
        return np.where(np.isfinite(out), out, np.nan)

    def summary(self) -> str:
        """One line per parameter: estimate, standard error, interval."""
        lines = [f"fit of {', '.join(self.outputs)}: rss {self.rss:.4g}, {self.dof} degrees of freedom, "
                 f"{self.message}"]
        for name in self.parameters:
            low, high = self.confidence_intervals[name]
            note = " (at a bound)" if name in self.at_bounds else ""
            lines.append(f"  {name} = {self.estimates[name]:.6g} +/- {self.standard_errors[name]:.3g}  "
                         f"{round(100 * self.level)} % interval [{low:.6g}, {high:.6g}]{note}")
        return "\n".join(lines)

    def __repr__(self) -> str:
        shown = ", ".join(f"{k}={v:.6g}" for k, v in self.estimates.items())
        return f"FitResult({shown}, success={self.success})"


# -- the data ---------------------------------------------------------------------------------------
def time_column(columns: Iterable[Any], where: str = "data") -> Any:
    """The one of ``columns`` that holds the times, or None: the column named ``t`` or ``time``, in any case.

    Raises
    ------
    ParameterError
        When two columns are both named so (``t`` and ``Time``).

    Examples
    --------
    >>> time_column(["T", "C1.e"]), time_column(["C1.e", "Time"]), time_column(["C1.e"])
    ('T', 'Time', None)
    """
    found = [c for c in columns if str(c).strip().lower() in TIME_COLUMNS]
    if len(found) > 1:
        detail = (f"the columns {', '.join(repr(str(c)) for c in found)} are all named as times (t or time, "
                  "in any case); expected one time column")
        raise ParameterError(f"{where}: {detail}", [str(c) for c in found], detail=detail)
    return found[0] if found else None


def read_data(path: str | os.PathLike[str], *, max_bytes: int = MAX_DATA_BYTES) -> Any:
    """Measurements from a CSV file, as a ``pandas.DataFrame`` for :func:`fit`.

    The first line names the columns: a time column (``t`` or ``time``, in
    any case, see :func:`time_column`) and one column per output. Every other
    line holds one number per column, or nothing where a value is missing
    (NaN); blank lines are skipped.

    Parameters
    ----------
    path : str or path-like
        A regular file (a FIFO or a device is refused without being opened)
        of UTF-8 text.
    max_bytes : int
        The largest file read, :data:`MAX_DATA_BYTES` (20 MB) unless raised.

    Raises
    ------
    ModelFileError
        Naming the file, and the line and column where that applies: a file
        that cannot be read, is not a regular file or is larger than
        ``max_bytes``; no time column; a column named twice or not at all; a
        line with too many or too few cells; a cell that is not a finite
        number.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "measured.csv"
    >>> _ = path.write_text("T,C1.e\\n0,0\\n0.5,\\n1,0.6\\n")
    >>> read_data(path)
         T  C1.e
    0  0.0   0.0
    1  0.5   NaN
    2  1.0   0.6
    >>> _ = path.write_text("t,C1.e\\n0,0\\n0.5,abc\\n")
    >>> read_data(path)
    Traceback (most recent call last):
    ...
    bondgraph.errors.ModelFileError: ...measured.csv line 3, column 'C1.e': expected a number, found 'abc'
    """
    import pandas

    limit = check_integer(max_bytes, "max_bytes", "a positive number of bytes", lambda v: v > 0)
    where = str(path)
    text = decode_utf8(read_limited(path, limit, "data file"), where)
    reader = csv.reader(io.StringIO(text, newline=""), strict=True)
    names: list[str] | None = None
    columns: list[array.array[float]] = []
    try:
        for row in reader:
            if not row or (len(row) == 1 and not row[0].strip()):
                continue  # a blank line
            if names is None:
                names = _header(row, where, reader.line_num)
                columns = [array.array("d") for _ in names]
                continue
            line = reader.line_num
            if len(row) != len(names):
                raise ModelFileError(
                    f"{where} line {line}: expected {len(names)} cells ({', '.join(names)}), found {len(row)}",
                    path=where, line=line,
                )
            for name, column, cell in zip(names, columns, row, strict=True):
                try:
                    value = float(cell)
                except ValueError:  # empty, or not a number
                    value = _cell(cell, where, line, name)
                if value - value != 0.0:  # NaN or an infinity
                    value = _cell(cell, where, line, name)
                column.append(value)
    except csv.Error as error:
        raise ModelFileError(f"{where} line {reader.line_num}: expected CSV, found {error}", path=where,
                             line=reader.line_num) from None
    if names is None:
        raise ModelFileError(f"{where}: expected a line naming the columns (t and the outputs), found an empty file",
                             path=where, line=1)
    return pandas.DataFrame({name: np.frombuffer(column, dtype=float) if len(column) else np.zeros(0)
                             for name, column in zip(names, columns, strict=True)}, columns=names)


def _header(row: list[str], where: str, line: int) -> list[str]:
    """The column names of a data file's first line: each named once, and one of them the time."""
    names = [cell.strip() for cell in row]
    empty = [i + 1 for i, name in enumerate(names) if not name]
    if empty:
        raise ModelFileError(f"{where} line {line}: column {empty[0]} has no name; expected a name for each column",
                             path=where, line=line)
    twice = sorted({name for name in names if names.count(name) > 1})
    if twice:
        raise ModelFileError(f"{where} line {line}: the column {twice[0]!r} is named twice; expected each once",
                             path=where, line=line)
    try:
        found = time_column(names, where)
    except ParameterError as error:
        raise ModelFileError(f"{where} line {line}: {error.detail}", path=where, line=line) from None
    if found is None:
        raise ModelFileError(
            f"{where} line {line}: expected a time column named t or time, found the columns "
            f"{', '.join(repr(n) for n in names)}", path=where, line=line,
        )
    return names


def _cell(text: str, where: str, line: int, column: str) -> float:
    """One cell of a data file: a finite number, or NaN for an empty cell or one that says nan."""
    cell = text.strip()
    if not cell:
        return math.nan
    try:
        value = float(cell)
    except ValueError:
        value = None
    if value is None or math.isinf(value):
        expected = "a finite number" if value is not None else "a number"
        raise ModelFileError(f"{where} line {line}, column {column!r}: expected {expected}, found {shown(cell, 42)}",
                             path=where, line=line)
    return value


def _numbers(values: Any, argument: str, times: np.ndarray | None = None) -> Any:
    """A column of a DataFrame, with None read as NaN; a cell that is not a number is named by its row (and time).

    Text that reads as a number is refused too (with a hint), but the cell
    named is the first one that does not read as a number, if there is one.
    """
    raw = np.asarray(values)
    if raw.dtype.kind != "O" or raw.ndim != 1:
        return raw
    unreadable = text = None
    for row, value in enumerate(raw.tolist()):
        if is_real(value) or value is None:
            continue
        if isinstance(value, str):
            try:
                float(value)
            except ValueError:
                unreadable = (row, value)
                break
            text = text or (row, value)
        else:
            unreadable = (row, value)
            break
    bad = unreadable or text
    if bad is None:
        return np.array([math.nan if v is None else v for v in raw.tolist()], dtype=float)
    row, value = bad
    at = f"row {row}" + ("" if times is None or row >= times.size else f" (time {times[row]:g})")
    hint = "" if unreadable else " (a number written as text: convert the column, e.g. with pandas.to_numeric)"
    raise ParameterError(f"{argument}: {at}: expected a number, found {describe(value)}{hint}", [argument])


def _read_data(
    eqs: StateEquations, data: object, outputs: object, t: object, where: str
) -> tuple[np.ndarray, tuple[str, ...], np.ndarray]:
    """``times, outputs, values (n_t, n_y)`` from a DataFrame, a mapping or arrays; NaN marks no datum."""
    model_outputs = tuple(eqs.outputs)
    wanted = None if outputs is None else ((outputs,) if isinstance(outputs, str)
                                           else check_names(outputs, f"{where}: outputs"))
    if wanted is not None:
        unknown = [n for n in wanted if n not in model_outputs]
        if unknown:
            raise ModelError(
                f"{where}: {', '.join(unknown)} {'is' if len(unknown) == 1 else 'are'} not an output of model "
                f"{eqs.model.name!r}; its outputs are {', '.join(model_outputs) or '(none)'}"
            )
        if not wanted:
            raise ModelError(f"{where}: outputs: expected at least one output name, found none")
        twice = [n for i, n in enumerate(wanted) if n in wanted[:i]]
        if twice:
            raise ParameterError(f"{where}: outputs: {twice[0]!r} is named twice; expected each output once",
                                 [twice[0]])
    columns: dict[str, np.ndarray]
    if hasattr(data, "columns") and hasattr(data, "index"):  # a pandas DataFrame
        frame: Any = data
        names = [str(c) for c in frame.columns]
        times_in = time_column(frame.columns, f"{where}: data")
        if t is not None:
            raise ParameterError(f"{where}: t: the times are in the DataFrame (a column t or time, or its index); "
                                 "give them once", ["t"])
        if times_in is not None:
            raw_times: Any = _numbers(frame[times_in].to_numpy(), f"{where}: data[{str(times_in)!r}]")
            names = [n for n in names if n != str(times_in)]
        else:
            raw_times = np.asarray(frame.index)
        times = check_times(raw_times, f"{where}: data times",
                            expected="at least 2 finite, increasing times (a column t or time, or the index)")
        columns = {str(c): _numbers(frame[c].to_numpy(), f"{where}: data[{str(c)!r}]", times)
                   for c in frame.columns if str(c) in names}
    elif isinstance(data, Mapping):
        if t is None:
            raise ParameterError(f"{where}: t: expected the times of the data, found None", ["t"])
        times = check_times(t, f"{where}: t")
        columns = {str(k): v for k, v in data.items()}
        names = list(columns)
    else:
        if t is None:
            raise ParameterError(f"{where}: t: expected the times of the data (or a DataFrame with them), "
                                 f"found None", ["t"])
        times = check_times(t, f"{where}: t")
        rows = wanted if wanted is not None else model_outputs
        try:
            array = np.asarray(data, dtype=float)
        except (TypeError, ValueError):
            raise ParameterError(f"{where}: data: expected a DataFrame, a mapping of output names to values or "
                                 f"an array, found {describe(data)}", ["data"]) from None
        if array.ndim == 1:
            array = array.reshape(-1, 1)
        if array.ndim != 2 or array.shape != (times.size, len(rows)):
            raise ParameterError(
                f"{where}: data: expected shape ({times.size}, {len(rows)}): one row per time and one column per "
                f"output ({', '.join(rows)}), found shape {array.shape}", ["data"],
            )
        columns = {name: array[:, j] for j, name in enumerate(rows)}
        names = list(rows)
    if wanted is None:
        strangers = [n for n in names if n not in model_outputs]
        if strangers:
            raise ModelError(
                f"{where}: data column(s) {', '.join(strangers)} {'is' if len(strangers) == 1 else 'are'} not "
                f"an output of model {eqs.model.name!r} (its outputs are {', '.join(model_outputs)}); name the "
                "outputs to fit with outputs=[...], or derive the equations with those outputs"
            )
        wanted = tuple(names)
    missing = [n for n in wanted if n not in columns]
    if missing:
        raise ModelError(
            f"{where}: the data have no column for output(s) {', '.join(missing)}; their columns are "
            f"{', '.join(names) or '(none)'}"
        )
    values = np.empty((times.size, len(wanted)))
    for j, name in enumerate(wanted):
        column = check_array(columns[name], f"{where}: data[{name!r}]", times.size, finite=False)
        if np.any(np.isinf(column)):
            raise ParameterError(f"{where}: data[{name!r}]: expected finite values (NaN for none), found inf", [name])
        if not np.any(np.isfinite(column)):
            raise ParameterError(f"{where}: data[{name!r}]: no values (all NaN)", [name])
        values[:, j] = column
    return times, tuple(wanted), values


def _weights(sigma: object, outputs: tuple[str, ...], where: str) -> np.ndarray:
    """One positive weight ``1/sigma`` per output."""
    if sigma is None:
        return np.ones(len(outputs))
    if isinstance(sigma, Mapping):
        unknown = [k for k in sigma if k not in outputs]
        missing = [k for k in outputs if k not in sigma]
        if unknown or missing:
            raise ParameterError(
                f"{where}: sigma: expected one value for each fitted output ({', '.join(outputs)})"
                + (f"; {', '.join(map(str, unknown))} not fitted" if unknown else "")
                + (f"; none for {', '.join(missing)}" if missing else ""), [*map(str, unknown), *missing],
            )
        values = [sigma[k] for k in outputs]
    else:
        values = [sigma] * len(outputs)
    return np.array([1.0 / check_real(v, f"{where}: sigma[{name!r}]", "a positive number", lambda s: s > 0)
                     for name, v in zip(outputs, values, strict=True)])


def _initial(
    compiled: Compiled, boxes: Mapping[str, tuple[float, float]], initial: object, where: str
) -> np.ndarray:
    """The starting point: given, else the model's value when inside the bounds, else the middle."""
    names = list(boxes)
    given: dict[str, float] = {}
    if initial is not None:
        if not isinstance(initial, Mapping):
            raise ParameterError(f"{where}: initial: expected a mapping of the fitted parameters to values, found "
                                 f"{describe(initial)}", ["initial"])
        unknown = [k for k in initial if k not in boxes]
        if unknown:
            raise ParameterError(f"{where}: initial: {', '.join(map(str, unknown))} not among the fitted parameters "
                                 f"({', '.join(names)})", [str(k) for k in unknown])
        given = {k: check_real(v, f"{where}: initial[{k!r}]", names=[k]) for k, v in initial.items()}
    start = []
    for name, value in zip(names, compiled.nominal, strict=True):
        low, high = boxes[name]
        if name in given:
            if not low <= given[name] <= high:
                raise ParameterError(f"{where}: initial[{name!r}] = {given[name]:g} is outside its bounds "
                                     f"({low:g}, {high:g})", [name])
            start.append(given[name])
        elif low < value < high:
            start.append(float(value))
        else:
            start.append(0.5 * (low + high))
    return np.array(start)


# -- the fit ----------------------------------------------------------------------------------------
def fit(
    eqs: StateEquations,
    data: Any,
    bounds: Mapping[str, tuple[float, float]],
    outputs: Sequence[str] | None = None,
    *,
    u: Any = None,
    t: Sequence[float] | np.ndarray | None = None,
    x0: Mapping[str, float] | Sequence[float] | np.ndarray | None = None,
    initial: Mapping[str, float] | None = None,
    sigma: float | Mapping[str, float] | None = None,
    parameters: Mapping[str, float] | None = None,
    level: float = 0.95,
    rtol: float = 1e-9,
    max_steps: float | None = None,
    max_memory: float = MAX_MEMORY,
) -> FitResult:
    """Estimate the parameters named in ``bounds`` from measured outputs by least squares.

    Parameters
    ----------
    eqs : StateEquations
    data : pandas.DataFrame, mapping or array
        The measurements: a DataFrame with a time column (``t`` or
        ``time``) or a time index and one column per output; or a mapping
        of output names to values with ``t``; or an array ``(n_t, n_y)``
        (or ``(n_t,)``) in the order of ``outputs`` with ``t``. NaN marks a
        missing value.
    bounds : mapping of str to (float, float)
        The parameters to estimate (names of ``eqs.parameters``, such as an
        element's own constant ``A.K``), each with its bounds ``lower < upper``.
    outputs : sequence of str, optional
        The outputs to fit; default every column of the data (each must
        then be an output of ``eqs``). With ``outputs`` given, other columns
        are left alone.
    u : inputs, as for :func:`bondgraph.simulate` (those of the experiment).
    t : array_like, optional
        The times, when ``data`` is not a DataFrame.
    x0 : the initial state at t = 0 (or at the first time, if earlier); default 0.
    initial : mapping of str to float, optional
        Starting values; default the model's values (the middle of the
        bounds for a value outside them).
    sigma : float or mapping of str to float, optional
        The measurement noise of each output, which weighs its residuals
        (needed when outputs of different units are fitted together). The
        standard errors are scaled by the spread of the weighted residuals
        either way, ``s^2 = RSS / (m - k)``.
    parameters : mapping of str to float, optional
        Values of the other parameters that replace the model's own.
    level : float
        Of the confidence intervals (default 0.95).
    rtol : float
        Relative tolerance of each simulation (default 1e-9).
    max_steps : int, optional
        The most steps the solver of each simulation may take (default as for :func:`bondgraph.simulate`).
    max_memory : float
        The most memory, in bytes, the fit may take (default ``2**30``, 1
        GiB): the response and its sensitivities at the data's times, and the
        residuals' Jacobian (one row per data value, one column per
        parameter) with the copies least squares makes of it, estimated
        before the first simulation.

    Raises
    ------
    ModelError
        Data columns that are not outputs, outputs without a column (named),
        implicit algebraic loops, input derivatives.
    ParameterError
        Unknown parameters, bounds with lower >= upper, a starting value
        outside its bounds, bad data, times or noise levels. All checked
        before any simulation.
    BudgetError
        A fit past ``max_memory`` (checked before any simulation), or a
        simulation past ``max_steps``.
    """
    from scipy.optimize import least_squares
    from scipy.stats import t as student

    from ..simulation.signals import input_function
    from ..simulation.solvers import initial_state

    where = "fit"
    eqs = check_sensitivity_model(eqs, where)
    boxes = check_bounds(eqs, bounds, where)
    budget = Budget.checked(max_steps, max_memory)
    times, fitted, measured = _read_data(eqs, data, outputs, t, where)
    weights = _weights(sigma, fitted, where)
    level = check_real(level, f"{where}: level", "a number between 0 and 1", lambda v: 0 < v < 1)
    rtol = check_real(rtol, f"{where}: rtol", "a number between 0 and 1", lambda v: 0 < v < 1)
    compiled = compile_sensitivities(eqs, list(boxes), list(fitted), parameters, where=where)
    start = _initial(compiled, boxes, initial, where)
    for j, name in enumerate(boxes):  # each bound, the others at the start: a negative resistance is named
        for bound in boxes[name]:
            corner = start.copy()
            corner[j] = bound
            compiled.check_values(corner, where)
    state = initial_state(eqs.states, x0, eqs.model.name)
    inputs = input_function(eqs.inputs, u, eqs.model.name)
    mask = np.isfinite(measured)
    count, k = int(mask.sum()), len(boxes)
    if count <= k:
        raise ParameterError(f"{where}: {count} data values for {k} parameters: expected more values than "
                             "parameters", ["data"])
    jacobian_bytes = FLOAT * measured.size * (_JACOBIAN_COPIES * k + 4)  # and the data, residuals, mask
    refuse_memory(
        compiled.solve_bytes(times.size) + jacobian_bytes, budget.max_memory,
        f"{where} of model {eqs.model.name!r}: {measured.size} data values ({times.size} times x {len(fitted)} "
        f"outputs) by {k} parameters: the response, its sensitivities and the residuals' Jacobian",
        "give fewer data values",
    )
    span = (min(0.0, float(times[0])), float(times[-1]))
    lower = np.array([b[0] for b in boxes.values()])
    upper = np.array([b[1] for b in boxes.values()])
    scale = np.where(start != 0.0, np.abs(start), upper - lower)  # the optimizer sees values of order 1
    cache: dict[str, Any] = {}

    def solved(theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        p = np.clip(theta * scale, lower, upper)
        if cache.get("p") is None or not np.array_equal(cache["p"], p):
            found = compiled.solve(p, times, span, state, inputs, rtol=rtol, budget=budget)
            y, dy = found[3], found[4]
            assert dy is not None
            cache.update(p=p.copy(), y=y, dy=dy)
        return cache["y"], cache["dy"]

    def residual(theta: np.ndarray) -> np.ndarray:
        y, _ = solved(theta)
        return ((y - measured) * weights)[mask]

    def jacobian(theta: np.ndarray) -> np.ndarray:
        _, dy = solved(theta)
        return (dy * weights[None, :, None] * scale[None, None, :])[mask]

    try:
        solution = least_squares(residual, start / scale, jac=jacobian, bounds=(lower / scale, upper / scale),
                                 method="trf", x_scale=1.0)
    except BudgetError as error:  # the same budget, said of the fit
        detail = f"{where}: a simulation of the fit stopped: {error.detail}"
        raise BudgetError(f"{where}: a simulation of the fit stopped: {error.message}", error.budget, error.limit,
                          error.needed, detail) from None
    except BondGraphError as error:
        raise BondGraphError(f"{where}: a simulation failed during the fit: {error.message}") from None
    estimate = np.clip(solution.x * scale, lower, upper)
    y, dy = solved(estimate / scale)
    r = ((y - measured) * weights)[mask]
    jac = (dy * weights[None, :, None])[mask]  # by the parameters themselves
    rss = float(r @ r)
    dof = count - k
    s2 = rss / dof
    normal = jac.T @ jac
    singular = np.linalg.matrix_rank(normal) < k  # a parameter the data do not determine
    covariance = np.full((k, k), np.inf) if singular else s2 * np.linalg.inv(normal)
    se = np.sqrt(np.abs(np.diag(covariance)))
    quantile = float(student.ppf(0.5 + level / 2, dof))
    names = list(boxes)
    residuals = np.where(mask, y - measured, np.nan)
    at_bounds = tuple(name for name, active in zip(names, solution.active_mask, strict=True) if active != 0)
    return FitResult(
        parameters=tuple(names), outputs=fitted,
        estimates={n: float(v) for n, v in zip(names, estimate, strict=True)},
        standard_errors={n: float(v) for n, v in zip(names, se, strict=True)},
        confidence_intervals={
            n: (float(v - quantile * e), float(v + quantile * e)) if math.isfinite(e) else (-math.inf, math.inf)
            for n, v, e in zip(names, estimate, se, strict=True)
        },
        level=level, covariance=covariance, t=times, residuals=residuals, rss=rss, dof=dof,
        success=bool(solution.success), status=int(solution.status), message=str(solution.message),
        nfev=int(solution.nfev), njev=int(solution.njev or 0), at_bounds=at_bounds,
    )
