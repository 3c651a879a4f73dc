"""The exact response of a linear system ``dx/dt = A x + B u``: matrix exponentials and modes.

Between two report times the inputs are taken linear (held, when they do
not change), and the step is exact: ``x(t + h) = Ad x(t) + B0 u(t) + B1
u(t + h)`` with ``Ad``, ``B0``, ``B1`` blocks of the exponential of one
augmented matrix (:func:`hold_matrices`). Stacks of systems (one per run of
a study) are stepped at once. :func:`modes` gives the response to held
inputs as a sum of exponentials, for evaluating it at many times at once.
Simulation, studies, sensitivities and step grids all take it from here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["LONG_STEP", "Modes", "expm_stack", "hold_matrices", "linear_response", "modes"]

_TAYLOR_DEGREE = 14

#: A step ``h`` with ``|A h|`` (the 1-norm) above this is not taken: its exponential is NaN. The
#: terms of ``exp(A h)`` overflow there, or its squarings lose every digit to round-off.
LONG_STEP = 1e20


def expm_stack(matrices: np.ndarray) -> np.ndarray:
    """``expm`` of each matrix of a stack ``(runs, k, k)``: scaling and squaring of a Taylor polynomial.

    Each matrix is scaled by its own power of two to a 1-norm of at most 1/2
    (the remainder of the degree-14 polynomial is then below 1e-19 of the
    result), and squared back. numpy's stacked matrix products only: no
    BLAS threads, which on a busy machine cost more than the work on small
    matrices; and each matrix's result is the same whatever stack it is in.
    A matrix of :data:`_BLAS` rows or more is ``scipy.linalg.expm``'s (its
    Pade approximant needs about half the products), one matrix at a time.

    Examples
    --------
    >>> expm_stack(np.array([[[0.0, 1.0], [0.0, 0.0]]])).tolist()   # exp of a nilpotent matrix: I + N
    [[[1.0, 1.0], [0.0, 1.0]]]
    """
    stack = np.asarray(matrices, dtype=float)
    runs, k = stack.shape[0], stack.shape[-1]
    if runs == 0 or k == 0:
        return np.broadcast_to(np.eye(k), stack.shape).copy()
    if k >= _BLAS:  # large matrices: scipy's Pade approximant, fewer products, each matrix on its own
        from scipy.linalg import expm

        return np.stack([expm(matrix) for matrix in stack])
    norms = np.abs(stack).sum(axis=1).max(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        powers = np.where(norms > 0.5, np.ceil(np.log2(norms / 0.5)), 0.0)
    powers = np.nan_to_num(powers, nan=0.0, posinf=0.0).astype(int)
    scaled = stack / np.ldexp(1.0, powers)[:, None, None]
    eye = np.eye(k)
    result = eye + scaled / _TAYLOR_DEGREE
    for j in range(_TAYLOR_DEGREE - 1, 0, -1):  # Horner: I + X (I + X/2 (I + X/3 (...)))
        result = eye + (scaled @ result) / j
    for squaring in range(int(powers.max(initial=0))):
        left = powers > squaring
        result[left] = result[left] @ result[left]
    return result


def hold_matrices(
    a: np.ndarray, b: np.ndarray, steps: np.ndarray, *, held: bool = False
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``Ad, B0, B1`` of steps ``h`` of ``dx/dt = A x + B u`` with ``u`` linear over each step.

    ``x(t + h) = Ad x(t) + B0 u(t) + B1 u(t + h)``, exactly: the blocks of
    ``expm([[A h, B h, 0], [0, 0, I], [0, 0, 0]])``. For inputs held over
    the step, ``B0 + B1`` is the zero-order hold ``int_0^h exp(A s) ds B``:
    with ``held``, ``B0`` is that, from the smaller ``expm([[A h, B h], [0,
    0]])``, and ``B1`` is 0. A step longer than :data:`LONG_STEP` allows
    gives NaN.

    Parameters
    ----------
    a : numpy.ndarray
        A stack ``(runs, n, n)``.
    b : numpy.ndarray
        A stack ``(runs, n, m)``.
    steps : numpy.ndarray
        One step per run, ``(runs,)``.

    Examples
    --------
    >>> ad, b0, b1 = hold_matrices(np.array([[[-1.0]]]), np.array([[[1.0]]]), np.array([1.0]))
    >>> round(float(ad[0, 0, 0]), 6), round(float(b0[0, 0, 0] + b1[0, 0, 0]), 6)   # e^-1, 1 - e^-1
    (0.367879, 0.632121)
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    runs, n, m = a.shape[0], a.shape[1], b.shape[2]
    h = np.asarray(steps, dtype=float).reshape(runs, 1, 1)
    width = n + m if held else n + 2 * m
    block = np.zeros((runs, width, width))
    block[:, :n, :n] = a * h
    block[:, :n, n:n + m] = b * h
    if not held:
        block[:, n:n + m, n + m:] = np.eye(m)
    exponential = expm_stack(block)
    too_long = np.abs(a * h).sum(axis=1).max(axis=1, initial=0.0) > LONG_STEP
    exponential[too_long] = np.nan
    ad = exponential[:, :n, :n]
    if held:
        return ad, exponential[:, :n, n:], np.zeros((runs, n, m))
    b1 = exponential[:, :n, n + m:]
    return ad, exponential[:, :n, n:n + m] - b1, b1


def linear_response(a: np.ndarray, b: np.ndarray, x0: np.ndarray, times: np.ndarray, u: np.ndarray) -> np.ndarray:
    """The states at ``times`` of ``dx/dt = A x + B u``, ``x(times[0]) = x0``, ``u`` linear between the times.

    Parameters
    ----------
    a : numpy.ndarray
        ``(runs, n, n)``: a stack of systems, stepped at once.
    b : numpy.ndarray
        ``(runs, n, m)``.
    x0 : numpy.ndarray
        ``(n,)``, or ``(runs, n)``.
    times : numpy.ndarray
        ``(k,)``, increasing. Equally spaced times (to 1e-9 relative) cost
        one matrix exponential per run; others one per run and interval.
    u : numpy.ndarray
        The inputs at ``times``: ``(m, k)``, or ``(runs, m, k)``.

    Returns
    -------
    numpy.ndarray
        ``(runs, n, k)``. A response that overflows holds infinities or NaN.

    Examples
    --------
    >>> x = linear_response(np.array([[[-1.0]]]), np.array([[[1.0]]]), np.zeros(1), np.linspace(0.0, 1.0, 3),
    ...                     np.ones((1, 3)))
    >>> np.round(x[0, 0], 6).tolist()   # 1 - exp(-t)
    [0.0, 0.393469, 0.632121]
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    times = np.asarray(times, dtype=float).reshape(-1)
    runs, n, m, k = a.shape[0], a.shape[1], b.shape[2], times.size
    given = np.asarray(u, dtype=float)
    inputs = np.broadcast_to(given if given.ndim == 3 else given.reshape(1, m, k), (runs, m, k))
    out = np.empty((runs, n, k))
    out[:, :, 0] = np.broadcast_to(np.asarray(x0, dtype=float), (runs, n))
    if k < 2:
        return out
    steps = np.diff(times)
    uniform = bool(np.allclose(steps, steps.mean(), rtol=1e-9, atol=0.0))
    held = bool(np.all(inputs == inputs[:, :, :1]))  # the same inputs at every time: a zero-order hold
    with np.errstate(all="ignore"):  # an unstable system overflows: the caller sees the infinities
        if uniform:
            ad, b0, b1 = hold_matrices(a, b, np.full(runs, steps.mean()), held=held)
            stepped = [(ad, b0, b1)] * (k - 1)
        else:
            every = hold_matrices(np.repeat(a, k - 1, axis=0), np.repeat(b, k - 1, axis=0), np.tile(steps, runs),
                                  held=held)
            shaped = [part.reshape(runs, k - 1, *part.shape[1:]) for part in every]
            stepped = [(shaped[0][:, i], shaped[1][:, i], shaped[2][:, i]) for i in range(k - 1)]
        if uniform and held:  # one matrix steps z = [x; u]: [[Ad, B0], [0, I]], the exponential itself
            step = np.zeros((runs, n + m, n + m))
            step[:, :n, :n], step[:, :n, n:], step[:, n:, n:] = stepped[0][0], stepped[0][1], np.eye(m)
            z = np.concatenate([out[:, :, 0], inputs[:, :, 0]], axis=1)
            for i in range(k - 1):
                z = _times(step, z)
                out[:, :, i + 1] = z[:, :n]
            return out
        if uniform:  # the inputs' part of every step at once: B0 u(t_i) + B1 u(t_i+1)
            ad, b0, b1 = stepped[0]
            drive = np.einsum("rnm,rmk->rnk", b0, inputs[:, :, :-1]) + np.einsum("rnm,rmk->rnk", b1, inputs[:, :, 1:])
        else:
            drive = np.stack([_times(b0, inputs[:, :, i]) + _times(b1, inputs[:, :, i + 1])
                              for i, (_, b0, b1) in enumerate(stepped)], axis=2)
        x = out[:, :, 0]
        for i, (ad, _, _) in enumerate(stepped):
            x = _times(ad, x) + drive[:, :, i]
            out[:, :, i + 1] = x
    return out


_BLAS = 64  # from this many states on, a matrix times a vector is BLAS's; below, numpy's products


def _times(matrices: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """Each matrix of a stack times its vector; the result of each depends on its own matrix and vector only.

    Small ones by numpy's elementwise products (no BLAS threads, which on a
    busy machine cost more than the work), large ones by BLAS.
    """
    if matrices.shape[1] >= _BLAS:
        return np.matmul(matrices, vectors[:, :, None])[:, :, 0]
    return (matrices * vectors[:, None, :]).sum(axis=2)


@dataclass(frozen=True)
class Modes:
    """``x(t) = steady + Re(vectors @ (weights * exp(values t)))``: the response to held inputs by modes.

    Attributes
    ----------
    values : numpy.ndarray
        The eigenvalues of A.
    vectors : numpy.ndarray
        Its eigenvectors, as columns.
    weights : numpy.ndarray
        ``x0 - steady`` in the basis of the eigenvectors.
    steady : numpy.ndarray
        The steady state ``-A^-1 b``.
    """

    values: np.ndarray
    vectors: np.ndarray
    weights: np.ndarray
    steady: np.ndarray

    def state(self, time: float) -> np.ndarray:
        """``x(time)``."""
        with np.errstate(over="ignore", invalid="ignore"):
            return (self.vectors @ (self.weights * np.exp(self.values * time))).real + self.steady


_SINGULAR_A = 1e12  # A with a condition number above this has no steady state to work from


def modes(a: np.ndarray, b: np.ndarray, x0: np.ndarray, *, conditioning: float = 1e8) -> Modes | None:
    """The modes of ``dx/dt = A x + b`` (``b`` held) from ``x0``; None where they do not serve.

    None when A is singular to round-off (a condition number above 1e12) or
    its eigenvectors are nearly dependent (their matrix has a condition
    number above ``conditioning``): repeated poles. Cheaper than matrix
    exponentials for the response at many times, or for many small
    systems one at a time.

    Examples
    --------
    >>> found = modes(np.array([[-2.0]]), np.array([2.0]), np.zeros(1))
    >>> round(float(found.state(1.0)[0]), 6)   # 1 - exp(-2)
    0.864665
    """
    a = np.asarray(a, dtype=float)
    b, x0 = np.asarray(b, dtype=float).reshape(-1), np.asarray(x0, dtype=float).reshape(-1)
    if a.size == 0:
        empty = np.zeros(0, dtype=complex)
        return Modes(empty, np.zeros((0, 0), dtype=complex), empty, np.zeros(0))
    if np.linalg.cond(a) > _SINGULAR_A:
        return None
    values, vectors = np.linalg.eig(a)
    if np.linalg.cond(vectors) > conditioning:
        return None
    steady = -np.linalg.solve(a, b)
    weights = np.linalg.solve(vectors, (x0 - steady).astype(complex))
    return Modes(values, vectors, weights, steady)
