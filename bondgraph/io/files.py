"""Writing files so that nothing is lost: complete or not at all, never over an input.

A file is written to a temporary file in its own folder and renamed into
place only once complete, so a failed run leaves the old file (or none) and
never a truncated one.

Examples
--------
>>> import pathlib, tempfile
>>> target = pathlib.Path(tempfile.mkdtemp()) / "out.csv"
>>> write_atomically(target, lambda path: path.write_text("t,x\\n0,1\\n"))
>>> target.read_text()
't,x\\n0,1\\n'
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Callable, Iterable
from pathlib import Path

from ..errors import BondGraphError

__all__ = ["refuse_overwriting", "write_atomically"]


def write_atomically(path: str | os.PathLike[str], write: Callable[[Path], object]) -> None:
    """Call ``write`` on a temporary file beside ``path``, then rename it to ``path``.

    Raises
    ------
    BondGraphError
        If the file cannot be written (the message names it); nothing is left behind.
    """
    target = Path(path)
    folder = target.parent if str(target.parent) else Path(".")
    try:
        handle, name = tempfile.mkstemp(dir=folder, prefix=f".{target.name}.", suffix=target.suffix)
    except OSError as error:
        raise BondGraphError(f"{target}: cannot write the file ({error.strerror})") from None
    os.close(handle)
    temporary = Path(name)
    try:
        write(temporary)
        os.replace(temporary, target)
    except OSError as error:
        raise BondGraphError(f"{target}: cannot write the file ({error.strerror})") from None
    finally:
        with contextlib.suppress(FileNotFoundError):
            temporary.unlink()


def refuse_overwriting(
    outputs: Iterable[str | os.PathLike[str] | None], inputs: Iterable[str | os.PathLike[str]]
) -> None:
    """Raise if an output path is one of the input files (before anything runs).

    Examples
    --------
    >>> refuse_overwriting(["out.csv"], ["model.yaml"])
    >>> refuse_overwriting(["./model.yaml"], ["model.yaml"])
    Traceback (most recent call last):
    ...
    bondgraph.errors.BondGraphError: ./model.yaml: the output would overwrite the input file model.yaml; ...
    """
    given = [Path(p) for p in inputs]
    for output in outputs:
        if output is None:
            continue
        for source in given:
            if _same(Path(output), source):
                raise BondGraphError(
                    f"{output}: the output would overwrite the input file {source}; "
                    "write it under another name"
                )


def _same(a: Path, b: Path) -> bool:
    try:
        if a.exists() and b.exists():
            return os.path.samefile(a, b)
        return a.resolve() == b.resolve()
    except OSError:
        return False
