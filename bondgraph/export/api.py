"""``export_code``: one entry point for every target, checked before anything is written."""

from __future__ import annotations

import os
from pathlib import Path

from ..checks import check_text, describe
from ..derive.equations import StateEquations
from ..errors import ParameterError, ParameterTypeError
from ..io.files import refuse_overwriting, write_files
from ..numeric import check_equations
from .plan import prepare
from .text import c_include_problem

__all__ = ["TARGETS", "export_code"]

#: The targets and the file suffixes that choose them.
TARGETS = {"c": (".c", ".h"), "python": (".py",), "fmu": (".fmu",), "modelica": (".mo",)}
_WHAT = {"c": "export to C", "python": "export to Python", "fmu": "export an FMU", "modelica": "export to Modelica"}


def export_code(
    eqs: StateEquations,
    path: str | os.PathLike[str],
    *,
    to: str | None = None,
    kind: str = "me",
    step: float | None = None,
) -> tuple[Path, ...]:
    """Write ``eqs`` as standalone code or an FMU, and return the path(s) written.

    The command line is meant to be
    ``bondgraph export MODEL --to c|python|fmu|modelica [--kind me|cs] -o FILE``,
    a call of this function with the derived equations of ``MODEL``.

    Parameters
    ----------
    eqs : StateEquations
        From :func:`~bondgraph.derive_equations`. Every parameter needs a
        value: it becomes the default of a parameter that stays tunable at
        run time.
    path : str or path-like
        The file to write. ``to="c"`` writes a ``.c`` and a ``.h`` of the
        same stem, side by side, whichever of the two is named. No file
        written may be one the model was read from (its model file or a
        component file, :attr:`~bondgraph.BondGraph.files`, also through a
        symbolic link), or anything but a regular file or a new one.
    to : {"c", "python", "fmu", "modelica"}, optional
        The target; by default chosen from the suffix (``.c``/``.h``,
        ``.py``, ``.fmu``, ``.mo``).
    kind : {"me", "cs"}
        For an FMU: Model Exchange (the importer integrates) or
        Co-Simulation (a fixed-step RK4 inside the FMU).
    step : float, optional
        For a Co-Simulation FMU: the largest internal RK4 step. Default:
        a tenth of the time constant of the fastest eigenvalue at the
        origin, at most 1e-3.

    Returns
    -------
    tuple of Path
        The files written (the ``.h`` and the ``.c`` for C; one file otherwise).

    Raises
    ------
    ParameterError
        A parameter has no value; ``to``, ``kind`` or ``step`` is not one
        that is offered (a Co-Simulation step is at least
        :data:`~bondgraph.export.fmu.MIN_STEP`); for C, the header's file
        name cannot stand in ``#include "..."`` (a quote, a backslash,
        ``??``, a control character); or a file to write is refused (one the
        model was read from, a directory, a device, a FIFO, a name with a NUL
        character or too long for the file system), before any code is
        generated.
    ModelError
        The model's name or description holds what no target can carry
        (control characters, see :func:`bondgraph.model.model_text_problem`),
        the equations need the time derivative of an input (``u'``), hold a
        function the target cannot write, or no C compiler is found for an FMU.
    BondGraphError
        A file cannot be written. Nothing is written unless every check
        passed and the code was generated (and, for an FMU, compiled), and
        the files are written all or nothing: the ``.h`` and the ``.c`` of
        a C export both, or neither (see :func:`bondgraph.io.files.write_files`).

    Examples
    --------
    >>> import bondgraph as bgt, tempfile, pathlib
    >>> eqs = bgt.derive_equations(bgt.load_model("rlc_series"))
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> [p.name for p in bgt.export_code(eqs, folder / "rlc.py")]
    ['rlc.py']
    >>> [p.name for p in bgt.export_code(eqs, folder / "rlc.c")]
    ['rlc.h', 'rlc.c']
    """
    check_equations(eqs, linear=False)
    text = os.fspath(path) if isinstance(path, (str, os.PathLike)) else None
    if not isinstance(text, str):
        raise ParameterTypeError(f"export_code: path: expected a file name, found {describe(path)}", ["path"])
    target = Path(text)
    chosen = _target(target, to)
    kind = check_text(kind, "export_code: kind", "'me' or 'cs'")
    if kind not in ("me", "cs"):
        raise ParameterError(
            f"export_code: kind: expected 'me' (Model Exchange) or 'cs' (Co-Simulation), found {kind!r}", ["kind"]
        )
    inputs = eqs.model.files
    paths = _paths(text, chosen)
    if chosen == "c":
        found = c_include_problem(paths[0].name)
        if found:
            raise ParameterError(f"export_code: path: {str(target)[:200]!r}: expected a name the C source can include "
                                 f"as #include \"...\", found {found} in {paths[0].name!r}", ["path"])
    try:
        refuse_overwriting(paths, inputs)  # before the code is generated (an FMU compiled)
    except ParameterError as error:
        if len(paths) == 1:
            raise
        raise ParameterError(f"{error} (an export to C writes a .h and a .c of one name)", ["path"]) from None
    plan = prepare(eqs, _WHAT[chosen])
    files: dict[Path, bytes]
    if chosen == "c":
        from .c import c_sources

        header, source = paths
        h_text, c_text = c_sources(plan, header.name)
        files = {header: h_text.encode(), source: c_text.encode()}
    elif chosen == "python":
        from .python import python_module

        files = {target: python_module(plan).encode()}
    elif chosen == "modelica":
        from .modelica import modelica_model

        files = {target: modelica_model(plan, target.stem).encode()}
    else:
        from .fmu import build_fmu

        files = {target: build_fmu(eqs, plan, kind, step)}
    return write_files(files, inputs=inputs)  # checked again: all or nothing, never over an input


def _paths(text: str, chosen: str) -> tuple[Path, ...]:
    """The files an export to ``chosen`` writes: for C the ``.h`` and the ``.c`` beside it."""
    path = Path(text)
    if text.endswith(tuple(filter(None, (os.sep, os.altsep)))) or path.name in ("", ".", ".."):
        raise ParameterError(f"export_code: path: expected a file name, found the folder name {text!r}", ["path"])
    return (path.with_suffix(".h"), path.with_suffix(".c")) if chosen == "c" else (path,)


def _target(path: Path, to: str | None) -> str:
    if to is not None:
        to = check_text(to, "export_code: to", "one of 'c', 'python', 'fmu', 'modelica'")
        if to not in TARGETS:
            raise ParameterError.about("to", f"expected one of {', '.join(map(repr, TARGETS))}, found {to!r}",
                                       where="export_code", names=["to"])
        return to
    suffix = path.suffix.lower()
    for name, suffixes in TARGETS.items():
        if suffix in suffixes:
            return name
    raise ParameterError.about(
        "to", f"{path}: cannot tell the target from the suffix {suffix or '(none)'!r}; use .c, .h, .py, .fmu or .mo",
        where="export_code", advice="or give to='c', 'python', 'fmu' or 'modelica'", names=["to"],
    )
