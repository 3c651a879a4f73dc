"""The result of a simulation: :class:`SimulationResult`, the time series by name."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import TYPE_CHECKING

import numpy as np

from ..checks import check_flag, check_integer, check_mapping, check_matrix, check_names, check_text, check_times
from ..elements import FrozenMap
from ..errors import ModelError

if TYPE_CHECKING:
    import control
    import pandas

__all__ = ["SimulationResult"]


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """A simulated time response.

    Attributes
    ----------
    t : numpy.ndarray
        The times, shape ``(n_t,)``: finite and increasing.
    states, inputs, outputs : tuple of str
        Names of the rows of ``x``, ``u`` and ``y``. ``inputs`` includes the
        input derivatives (``u'``) when the model needs them.
    x : numpy.ndarray
        States, shape ``(n_states, n_t)``.
    u : numpy.ndarray
        Inputs, shape ``(n_inputs, n_t)``.
    y : numpy.ndarray
        Outputs, shape ``(n_outputs, n_t)``.
    method : str
        The solver used (a :func:`scipy.integrate.solve_ivp` method, or
        ``"control"`` for the exact response of a linear model by the matrix exponential).
    method_reason : str
        Why that solver was used.
    success : bool
    message : str
        The solver's message.
    name : str
        The model's name.
    stats : mapping of str to int
        The solver's statistics: ``nfev`` (right-hand side evaluations),
        ``njev`` (Jacobians), ``nlu`` (LU decompositions) and ``steps``
        (accepted steps, -1 when the report times hide them); empty for the
        exact linear response. After the default RK45 switched to LSODA
        (see :attr:`method_reason`) they are the totals, and each part's
        are kept as ``RK45.nfev``, ``LSODA.nfev``, ...

    The result is read-only: its arrays cannot be written, also after
    pickling or copying it. The arguments are checked: ``x``, ``u`` and ``y``
    must have one row per name and one column per time (else a
    :class:`~bondgraph.errors.ModelError`), and hold real numbers (else a
    :class:`~bondgraph.errors.ParameterError`); ``method``,
    ``method_reason``, ``message`` and ``name`` are text, which the result
    records as given.

    Examples
    --------
    >>> import numpy as np
    >>> from bondgraph.simulation import SimulationResult
    >>> r = SimulationResult(np.array([0.0, 1.0]), ("x",), (), ("x",), np.array([[1.0, 2.0]]),
    ...                      np.zeros((0, 2)), np.array([[1.0, 2.0]]), "RK45", "given")
    >>> r["x"].tolist(), list(r.to_table())
    ([1.0, 2.0], ['t', 'x'])
    """

    t: np.ndarray
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    x: np.ndarray
    u: np.ndarray
    y: np.ndarray
    method: str
    method_reason: str
    success: bool = True
    message: str = ""
    name: str = "model"
    stats: Mapping[str, int] = field(default_factory=dict)

    def __post_init__(self) -> None:
        where = "SimulationResult"
        t = np.array(check_times(self.t, f"{where} t", least=1))  # a copy: the caller's array stays the caller's
        if np.ndim(self.t) > 1:
            raise ModelError(f"{where} t: expected one row of times, found shape {np.shape(self.t)}")
        values: dict[str, object] = {"t": t}
        for label, rows in (("states", "x"), ("inputs", "u"), ("outputs", "y")):
            names = check_names(getattr(self, label), f"{where} {label}")
            values[label] = names
            values[rows] = check_matrix(
                getattr(self, rows), f"{where} {rows}", (len(names), t.size), finite=False,
                what=f" (one row per name of {label}, one column per time)",
            )
        for label in ("method", "method_reason", "message", "name"):
            values[label] = check_text(getattr(self, label), f"{where} {label}", error=ModelError)
        values["success"] = check_flag(self.success, f"{where} success")
        stats = check_mapping(self.stats, f"{where} stats")
        values["stats"] = FrozenMap({k: check_integer(v, f"{where} stats[{k!r}]") for k, v in stats.items()})
        for label, value in values.items():
            if isinstance(value, np.ndarray):
                value.setflags(write=False)
            object.__setattr__(self, label, value)

    def __reduce__(self) -> tuple[type[SimulationResult], tuple[object, ...]]:
        """Pickled as its fields: unpickling makes it again, read-only."""
        return type(self), tuple(getattr(self, f.name) for f in fields(self))

    @property
    def names(self) -> tuple[str, ...]:
        """Every name that ``result[name]`` accepts, each once: ``t``, states, inputs, outputs."""
        seen: dict[str, None] = {"t": None}
        for name in (*self.states, *self.inputs, *self.outputs):
            seen.setdefault(name, None)
        return tuple(seen)

    def __getitem__(self, name: str) -> np.ndarray:
        """The time series of a state, input or output (or ``"t"``) by name."""
        if name == "t":
            return self.t
        for names, rows in ((self.outputs, self.y), (self.states, self.x), (self.inputs, self.u)):
            if name in names:
                return rows[names.index(name)]
        raise KeyError(
            f"{name!r} is not a state, input or output of the simulation of {self.name!r}; "
            f"expected one of {', '.join(self.names)}"
        )

    def __contains__(self, name: object) -> bool:
        return name in self.names

    def to_table(self) -> dict[str, np.ndarray]:
        """Columns by name, ``"t"`` first, then states, inputs and outputs (each name once)."""
        return {name: self[name] for name in self.names}

    def to_pandas(self) -> pandas.DataFrame:
        """The table as a :class:`pandas.DataFrame` indexed by row number."""
        try:
            import pandas
        except ImportError:  # pragma: no cover - depends on the environment
            raise ImportError(
                "SimulationResult.to_pandas needs pandas, which is not installed; "
                "install it (pip install pandas) or use to_table()"
            ) from None
        return pandas.DataFrame(self.to_table())

    def to_control(self) -> control.TimeResponseData:
        """The response as :class:`control.TimeResponseData`, with the signal names."""
        import control

        return control.TimeResponseData(
            self.t,
            self.y,
            states=self.x,
            inputs=self.u if self.inputs else None,
            output_labels=list(self.outputs),
            state_labels=list(self.states),
            input_labels=list(self.inputs) if self.inputs else None,
            sysname=self.name,
            success=self.success,
            message=self.message,
        )

    def __repr__(self) -> str:
        span = f"t from {self.t[0]:g} to {self.t[-1]:g}" if self.t.size else "no times"
        return (
            f"SimulationResult({self.name!r}, {self.t.size} times, {span}, "
            f"states={list(self.states)}, inputs={list(self.inputs)}, "
            f"outputs={list(self.outputs)}, method={self.method!r})"
        )

