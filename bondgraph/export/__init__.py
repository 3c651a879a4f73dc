"""Exporters: state equations as standalone C, standalone Python, an FMI 2.0 FMU, or Modelica.

``export(eqs, path)`` chooses the target from the file's suffix:

=============  ==========================================================  ==========
suffix         what is written                                             module
=============  ==========================================================  ==========
``.c``/``.h``  a C99 pair, libm only: rhs, outputs, Jacobian, loop solve   ``c``
``.py``        one module needing numpy only                               ``python``
``.fmu``       an FMI 2.0 FMU (Model Exchange or Co-Simulation), compiled  ``fmu``
``.mo``        a flat Modelica model                                       ``modelica``
=============  ==========================================================  ==========
"""

from __future__ import annotations

import inspect
import os
import sys
import types
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol, cast

from .api import export as _export

if TYPE_CHECKING:
    from ..derive.equations import StateEquations

__all__ = ["export"]


class _Export(Protocol):
    def __call__(
        self, eqs: StateEquations, path: str | os.PathLike[str], *, to: str | None = None, kind: str = "me",
        step: float | None = None,
    ) -> tuple[Path, ...]: ...


class _CallableModule(types.ModuleType):
    """This package, callable as the function :func:`bondgraph.export.api.export`.

    ``bondgraph.export`` names both the package and the function. Python binds
    the attribute of ``bondgraph`` to the package as soon as any of its
    modules is imported, so the package itself is the function: whatever was
    imported first, ``bondgraph.export(eqs, path)`` exports.
    """

    def __call__(self, *args: Any, **kwargs: Any) -> tuple[Path, ...]:
        return _export(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
__signature__ = inspect.signature(_export)
__doc__ = (__doc__ or "") + "\n" + inspect.cleandoc(_export.__doc__ or "")

#: ``export(eqs, path, *, to=None, kind="me", step=None)``: this package, called as the function
#: :func:`bondgraph.export.api.export` (see the docstring above).
export: _Export = cast(_Export, sys.modules[__name__])
