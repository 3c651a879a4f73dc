"""Linear state-space systems with named signals: the result of linearizing a bond graph.

Both derivations produce them (the symbolic one through
:func:`bondgraph.numeric.linearize`, the sparse one directly), and analysis,
simulation and rendering read them. numpy only; python-control is imported
when :meth:`LinearSystem.to_control` is called.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING

import numpy as np
import sympy

from .checks import check_matrix, check_names, check_numbers, check_text, describe, shown
from .errors import ModelError, ModelTypeError, ParameterError

if TYPE_CHECKING:
    import control

__all__ = ["LinearSystem", "control_names", "ss2tf"]


@dataclass(frozen=True, eq=False)
class LinearSystem:
    """``dx/dt = A x + B u``, ``y = C x + D u`` with named states, inputs and outputs.

    For a nonlinear model, the matrices are the Jacobians at ``operating_point``
    and ``x``, ``u``, ``y`` are deviations from it. ``name`` is the model's
    (python-control systems made from it carry it). ``notes`` says how the
    derivatives were taken where they are not unique there (a kink of
    ``abs``, an entry with no value, replaced by a difference quotient).

    The arguments are checked: ``A`` is n x n, ``B`` n x m, ``C`` p x n and
    ``D`` p x m for n states, m inputs and p outputs (else a
    :class:`~bondgraph.errors.ModelError` naming the matrix), of finite real
    numbers (else a :class:`~bondgraph.errors.ParameterError`). The dense
    matrices are kept as read-only copies, also after pickling or copying;
    scipy.sparse matrices (from :func:`~bondgraph.sparse_linearize`) are
    kept as they are.

    Examples
    --------
    >>> import numpy as np
    >>> from bondgraph.linear import LinearSystem
    >>> sys = LinearSystem(np.array([[-1.0]]), np.array([[1.0]]), np.eye(1), np.zeros((1, 1)),
    ...                    ("x",), ("u",), ("x",))
    >>> sys.eigenvalues()
    array([-1.+0.j])
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    operating_point: Mapping[str, float] | None = None
    notes: tuple[str, ...] = ()
    name: str = "linear system"

    def __post_init__(self) -> None:
        names = {label: check_names(getattr(self, label), label) for label in ("states", "inputs", "outputs")}
        n, m, p = (len(names[label]) for label in ("states", "inputs", "outputs"))
        values: dict[str, object] = dict(names)
        for label, shape, rows, columns in (
            ("A", (n, n), "states", "states"), ("B", (n, m), "states", "inputs"),
            ("C", (p, n), "outputs", "states"), ("D", (p, m), "outputs", "inputs"),
        ):
            values[label] = _matrix(getattr(self, label), label, shape, rows, columns)
        if self.operating_point is not None:
            known = [*names["states"], *names["inputs"]]
            point = check_numbers(self.operating_point, "operating_point", known, "among the states and inputs")
            values["operating_point"] = MappingProxyType(point)
        values["notes"] = check_names(self.notes, "notes")
        check_text(self.name, "name", error=ModelError)
        for label, checked in values.items():
            object.__setattr__(self, label, checked)

    def __reduce__(self) -> tuple[type[LinearSystem], tuple[object, ...]]:
        """Pickled as its fields: unpickling makes it again, read-only."""
        point = None if self.operating_point is None else dict(self.operating_point)
        return type(self), (self.A, self.B, self.C, self.D, self.states, self.inputs, self.outputs,
                            point, self.notes, self.name)

    def eigenvalues(self) -> np.ndarray:
        """Eigenvalues of A, sorted by real part then imaginary part."""
        a = self.A.toarray() if hasattr(self.A, "toarray") else self.A
        if a.shape[0] > 5000:
            raise ParameterError(
                f"A is {a.shape[0]} x {a.shape[0]}: too large for all eigenvalues at once; "
                "use scipy.sparse.linalg.eigs on A for a few of them"
            )
        values = np.linalg.eigvals(a) if a.size else np.zeros(0, complex)
        return np.array(sorted(values.astype(complex), key=lambda z: (z.real, z.imag)))

    def hidden_modes(self, input: str | None = None, output: str | None = None) -> dict[str, np.ndarray]:
        """The eigenvalues of A that the inputs cannot excite or the outputs cannot see.

        The Popov-Belevitch-Hautus test: ``lambda`` is uncontrollable when
        ``[A - lambda I, B]`` loses rank, unobservable when ``[A - lambda I; C]``
        does. A transfer function or step response does not have these modes
        (an auxiliary position that only integrates a velocity, for instance);
        ``minimal=True`` of :func:`bondgraph.transfer_function` removes them.

        Parameters
        ----------
        input, output : str, optional
            One input and one output; default: all of them.

        Returns
        -------
        dict
            ``{"uncontrollable": ..., "unobservable": ...}``, arrays of eigenvalues.

        Examples
        --------
        >>> import numpy as np
        >>> lin = LinearSystem(np.array([[-1.0, 0.0], [1.0, 0.0]]), np.array([[1.0], [0.0]]),
        ...                    np.array([[1.0, 0.0]]), np.zeros((1, 1)), ("v", "x"), ("F",), ("v",))
        >>> lin.hidden_modes()["unobservable"]   # x integrates v, and v does not show it
        array([0.+0.j])
        """
        a = np.asarray(self.A.toarray() if hasattr(self.A, "toarray") else self.A, dtype=float)
        b = np.asarray(self.B.toarray() if hasattr(self.B, "toarray") else self.B, dtype=float)
        c = np.asarray(self.C.toarray() if hasattr(self.C, "toarray") else self.C, dtype=float)
        if input is not None:
            b = b[:, [_index("input", input, self.inputs)]]
        if output is not None:
            c = c[[_index("output", output, self.outputs)], :]
        n = a.shape[0]
        if n > 500:
            raise ParameterError(f"A is {n} x {n}: too large for the mode-by-mode rank test")
        scale = max(1.0, float(np.max(np.abs(a), initial=0.0)))
        found: dict[str, list[complex]] = {"uncontrollable": [], "unobservable": []}
        for value in self.eigenvalues():
            shifted = a - value * np.eye(n)
            tests = (("uncontrollable", np.hstack([shifted, b])), ("unobservable", np.vstack([shifted, c])))
            for kind, matrix in tests:
                singular = np.linalg.svd(matrix, compute_uv=False)
                if singular.size < n or singular[n - 1] <= 1e-9 * scale:
                    found[kind].append(complex(value))
        return {kind: np.array(values, dtype=complex) for kind, values in found.items()}

    def to_control(self) -> control.StateSpace:
        """The python-control ``StateSpace``, with the same names.

        python-control does not allow ``.`` in signal names, so ``I8.p``
        becomes ``I8_p`` there (and ``u'`` becomes ``u_dot``).
        """
        import control

        return control.ss(
            self.A, self.B, self.C, self.D,
            states=control_names(self.states),
            inputs=control_names(self.inputs),
            outputs=control_names(self.outputs),
            name=control_names([self.name])[0],
        )

    def transfer_function(self, input: str, output: str) -> control.TransferFunction:
        """The transfer function from one input to one output, with their names."""

        sub = self.to_control()[_index("output", output, self.outputs), _index("input", input, self.inputs)]
        sub.name = control_names([f"{self.name}: {input} -> {output}"])[0]
        return ss2tf(sub)

    def _repr_latex_(self) -> str:
        def matrix(name: str, value: np.ndarray) -> str:
            dense = value.toarray() if hasattr(value, "toarray") else value
            return f"{name} = " + sympy.latex(sympy.Matrix(dense).evalf(6), mat_delim="[")

        blocks = [matrix(k, getattr(self, k)) for k in ("A", "B", "C", "D")]
        return "$$" + ",\\quad ".join(blocks) + "$$"

    def __repr__(self) -> str:
        return (
            f"LinearSystem(states={list(self.states)}, inputs={list(self.inputs)}, "
            f"outputs={list(self.outputs)})"
        )


def _index(kind: str, wanted: object, names: Sequence[str]) -> int:
    """The position of the name ``wanted`` among ``names``, else a ModelError listing them."""
    if isinstance(wanted, str) and wanted in names:
        return list(names).index(wanted)
    found = shown(wanted) if isinstance(wanted, str) else describe(wanted)
    error = ModelError if isinstance(wanted, str) else ModelTypeError
    raise error.about(kind, f"expected one of {', '.join(names) or '(none)'}, found {found}")


def _matrix(value: object, label: str, shape: tuple[int, int], rows: str, columns: str) -> object:
    """``value`` as a read-only float array of ``shape`` (a scipy.sparse matrix is checked, not copied)."""
    expected = f"a {shape[0]} x {shape[1]} matrix (one row per name of {rows}, one column per name of {columns})"
    if hasattr(value, "tocsr"):  # scipy.sparse
        found = tuple(value.shape)  # type: ignore[attr-defined]
        data = np.asarray(value.data)  # type: ignore[attr-defined]
        if found != shape:
            raise ModelError(f"{label}: expected {expected}, found a sparse matrix of shape {found}")
        if data.dtype.kind not in "iuf" or not np.all(np.isfinite(data)):
            raise ParameterError(f"{label}: expected finite real numbers in the sparse matrix", [label])
        return value
    array = check_matrix(value, label, shape, expected=expected)
    array.setflags(write=False)
    return array


def control_names(names: Sequence[str]) -> list[str]:
    """Signal names python-control accepts: ``X.p`` -> ``X_p``, ``u'`` -> ``u_dot``."""
    return [name.replace(".", "_").replace("'", "_dot") for name in names]


def ss2tf(system: control.StateSpace) -> control.TransferFunction:
    """``control.ss2tf`` of a one-input one-output system, round-off trimmed.

    The conversion leaves round-off (about 1e-16 relative) where numerator
    coefficients are zero: leading ones would read as spurious zeros far out
    (and make scipy warn about badly conditioned coefficients), a trailing one
    as a DC gain of 1e-16 instead of 0. Both are set to zero.
    """
    import control
    from scipy.signal import BadCoefficients

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", BadCoefficients)
        tf = control.ss2tf(system)
    num = np.asarray(tf.num[0][0], dtype=float)
    den = np.asarray(tf.den[0][0], dtype=float)
    tol = 1e-12 * max(float(np.max(np.abs(num), initial=0.0)), float(np.max(np.abs(den), initial=0.0)))
    num = np.where(np.abs(num) <= tol, 0.0, num)  # a zero at s = 0 stays exactly there
    keep = 0
    while keep < len(num) - 1 and num[keep] == 0.0:
        keep += 1
    return control.tf(
        num[keep:], den, tf.dt, inputs=system.input_labels, outputs=system.output_labels, name=system.name
    )
