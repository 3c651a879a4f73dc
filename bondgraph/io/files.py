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
import errno
import os
import secrets
import stat
from collections.abc import Callable, Iterable
from pathlib import Path

from ..errors import BondGraphError

__all__ = ["refuse_overwriting", "write_atomically"]


def write_atomically(path: str | os.PathLike[str], write: Callable[[Path], object]) -> None:
    """Call ``write`` on a temporary file beside ``path``, then rename it to ``path``.

    The new file gets the permissions of the file it replaces, or those of any
    new file (``0o666`` less the umask). When ``path`` is a symbolic link, the
    file it points to is replaced and the link is kept.

    Raises
    ------
    BondGraphError
        If the file cannot be written (the message names it); nothing is left behind.
    """
    given = Path(path)
    target = Path(os.path.realpath(given)) if given.is_symlink() else given
    folder = target.parent if str(target.parent) else Path(".")
    try:
        temporary = _create_beside(folder, target)
    except OSError as error:
        raise BondGraphError(f"{given}: cannot write the file ({error.strerror or error})") from None
    try:
        write(temporary)
        with contextlib.suppress(FileNotFoundError):
            os.chmod(temporary, stat.S_IMODE(os.stat(target).st_mode))  # keep the old file's permissions
        os.replace(temporary, target)
    except OSError as error:
        raise BondGraphError(f"{given}: cannot write the file ({error.strerror or error})") from None
    finally:
        with contextlib.suppress(FileNotFoundError):
            temporary.unlink()


def _create_beside(folder: Path, target: Path) -> Path:
    """A new, empty file in ``folder`` named after ``target``, created with the umask's permissions."""
    for _ in range(100):
        candidate = folder / f".{target.name}.{secrets.token_hex(4)}{target.suffix}"
        try:
            handle = os.open(candidate, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:
            continue
        os.close(handle)
        return candidate
    raise FileExistsError(errno.EEXIST, "no free name for a temporary file", str(folder))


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
