# (A, B, C, D: the names control theory gives them.)
"""Choosing one channel of a system: the input and output by name, as a python-control system.

A *system* is any of

- a :class:`~bondgraph.StateEquations` (linearized first with
  ``eqs.linearize()``, i.e. at the zero operating point),
- a :class:`~bondgraph.linear.LinearSystem`,
- a python-control ``StateSpace`` or ``TransferFunction``.

Inputs and outputs are chosen by name (``input="u_V"``, ``output="L1.f"``)
or index; when the system has only one, it is the default. Every function
of :mod:`bondgraph.analysis` goes through :func:`channel` or :func:`pick`.

Examples
--------
>>> pick("input", None, ["u"]), pick("output", "C.e", ["L.f", "C.e"])
(0, 1)
>>> pick("output", None, ["L.f", "C.e"])
Traceback (most recent call last):
...
bondgraph.errors.ModelError: output: the system has 2 outputs (L.f, C.e); name one with output=...
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, TypeAlias

import numpy as np

from ..checks import describe, refusal
from ..derive.equations import StateEquations
from ..errors import ModelError, ModelTypeError
from ..linear import LinearSystem, control_names, ss2tf
from ..variables import derivative_name

if TYPE_CHECKING:
    import control
    from numpy.typing import ArrayLike

    System: TypeAlias = StateEquations | LinearSystem | control.StateSpace | control.TransferFunction
    LTI: TypeAlias = control.StateSpace | control.TransferFunction

__all__ = ["Channel", "PoleZero", "channel", "frozen", "linear", "pick", "pole_zero", "sort_complex", "ss2tf"]

Channel: TypeAlias = str | int | None
"""An input or output: its name, its index, or None for the only one."""


def frozen(values: ArrayLike, dtype: type = complex) -> np.ndarray:
    """``values`` as a flat read-only array (results are immutable)."""
    array: np.ndarray = np.array(values, dtype=dtype).reshape(-1)
    array.setflags(write=False)
    return array


def sort_complex(values: ArrayLike) -> np.ndarray:
    """``values`` as a flat read-only complex array, sorted by real part, then imaginary part."""
    items = np.asarray(values, dtype=complex).reshape(-1)
    return frozen(sorted(items, key=lambda z: (z.real, z.imag)))


def pick(kind: str, wanted: Channel, names: Sequence[str]) -> int:
    """The index of ``wanted`` among ``names``; the only one when ``wanted`` is None."""
    listed = ", ".join(names) if names else "none"
    if wanted is None:
        if len(names) == 1:
            return 0
        if not names:
            raise ModelError.about(kind, f"the system has no {kind}s", advice=f"give the model some {kind}s")
        raise ModelError.about(kind, f"the system has {len(names)} {kind}s ({listed})",
                               advice=f"name one with {kind}=...")
    if isinstance(wanted, (int, np.integer)) and not isinstance(wanted, bool):
        if 0 <= wanted < len(names):
            return int(wanted)
        raise ModelError.about(kind, f"expected an index from 0 to {len(names) - 1} ({listed}), found {wanted}")
    if isinstance(wanted, str) and wanted in names:
        return list(names).index(wanted)
    kind_of_error = ModelError if isinstance(wanted, (str, int, np.integer)) else ModelTypeError
    found = repr(wanted) if isinstance(wanted, (str, int, np.integer)) else describe(wanted)
    raise kind_of_error.about(kind, f"expected one of {listed}, found {found}")


def linear(system: StateEquations | LinearSystem) -> LinearSystem:
    """``system`` as a LinearSystem: StateEquations are linearized at the zero operating point."""
    return system.linearize() if isinstance(system, StateEquations) else system


def channel(system: object, input: Channel, output: Channel) -> LTI:
    """The single-input single-output python-control system from ``input`` to ``output``."""
    import control

    if isinstance(system, (StateEquations, LinearSystem)):
        return _linear_channel(linear(system), input, output)
    if isinstance(system, (control.StateSpace, control.TransferFunction)):
        i = pick("input", input, list(system.input_labels))
        j = pick("output", output, list(system.output_labels))
        if system.ninputs == 1 and system.noutputs == 1:
            return system
        return system[j, i]
    raise refusal("system", "a StateEquations, a LinearSystem or a python-control StateSpace or TransferFunction",
                  system, error=ModelError, wrong=True)


def _linear_channel(lin: LinearSystem, input: Channel, output: Channel) -> LTI:
    """One channel of a LinearSystem; an input's derivative channel is folded in as ``s G'``."""
    import control

    derivatives = {derivative_name(u) for u in lin.inputs}
    proper_inputs = [u for u in lin.inputs if u not in derivatives]
    if isinstance(input, str) and input in derivatives:
        proper_inputs = list(lin.inputs)
    i = lin.inputs.index(proper_inputs[pick("input", input, proper_inputs)])
    j = pick("output", output, list(lin.outputs))
    sub = _ss(lin, i, j)
    dot = derivative_name(lin.inputs[i])
    if dot not in lin.inputs:
        return sub
    derivative = _ss(lin, lin.inputs.index(dot), j)
    return ss2tf(sub) + control.tf([1.0, 0.0], [1.0]) * ss2tf(derivative)


def _ss(lin: LinearSystem, i: int, j: int) -> control.StateSpace:
    import control

    n, m, p = len(lin.states), len(lin.inputs), len(lin.outputs)
    return control.ss(
        np.reshape(lin.A, (n, n)),
        np.reshape(lin.B, (n, m))[:, [i]],
        np.reshape(lin.C, (p, n))[[j], :],
        np.reshape(lin.D, (p, m))[[j]][:, [i]],
        states=control_names(lin.states),
        inputs=control_names([lin.inputs[i]]),
        outputs=control_names([lin.outputs[j]]),
        name=control_names([f"{lin.name}: {lin.inputs[i]} -> {lin.outputs[j]}"])[0],
    )


@dataclass(frozen=True, eq=False)
class PoleZero:
    """The poles and zeros of one channel, each sorted by real then imaginary part."""

    poles: np.ndarray
    zeros: np.ndarray



def pole_zero(system: System, *, input: Channel = None, output: Channel = None) -> PoleZero:
    """The poles and zeros of one channel (``control.poles`` / ``control.zeros``).

    The poles are those of the realization (every eigenvalue of ``A`` for a
    state-space system), with nothing cancelled.

    Examples
    --------
    >>> import control
    >>> pz = pole_zero(control.tf([1.0, 3.0], [1.0, 3.0, 2.0]))
    >>> pz.poles.real.tolist(), pz.zeros.real.tolist()
    ([-2.0, -1.0], [-3.0])
    """
    import control

    sub = channel(system, input, output)
    return PoleZero(poles=sort_complex(control.poles(sub)), zeros=sort_complex(control.zeros(sub)))
