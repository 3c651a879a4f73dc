"""Reading a file a user names: a regular file only, and never more of it than a limit.

A path given on a command line or to a function may name anything: a
directory, a FIFO that blocks its reader forever, a device that never ends
(``/dev/zero``), a file of gigabytes. :func:`read_limited` refuses all but a
regular file, without opening anything else, refuses a file larger than its
limit by its size, and reads at most ``limit + 1`` bytes of a file that grows
while it is read. Model files and data files are both read through it.

Examples
--------
>>> import pathlib, tempfile
>>> path = pathlib.Path(tempfile.mkdtemp()) / "data.csv"
>>> _ = path.write_text("t,x\\n0,1\\n")
>>> read_limited(path, 100, "data file")
b't,x\\n0,1\\n'
>>> read_limited(path, 4, "data file")
Traceback (most recent call last):
...
bondgraph.errors.ModelFileError: ...data.csv: expected a data file of at most 4 bytes, found 8 bytes
>>> read_limited(path.parent, 100, "data file")
Traceback (most recent call last):
...
bondgraph.errors.ModelFileError: ...: expected a data file, found a directory
"""

from __future__ import annotations

import os
import stat

from ..errors import ModelFileError

__all__ = ["decode_utf8", "read_limited"]

#: Opening with O_NONBLOCK: should the file be replaced by a FIFO after it was looked at, opening it
#: does not wait for a writer (and the FIFO is then refused).
_OPEN_FLAGS = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0) | getattr(os, "O_BINARY", 0)


def read_limited(path: str | os.PathLike[str], limit: int, what: str) -> bytes:
    """The bytes of the regular file ``path``, if it holds at most ``limit`` of them.

    Parameters
    ----------
    path : str or path-like
        The file; a symbolic link is followed.
    limit : int
        The most bytes the file may hold.
    what : str
        What the file should be, for messages (``"model file"``, ``"data file"``).

    Raises
    ------
    ModelFileError
        For a path that is not text or holds a NUL character, a file that does
        not exist or cannot be read, a directory, a FIFO, a socket or a device
        (never opened), or a file of more than ``limit`` bytes (never read
        past the limit). The message names the file; ``error.path`` is it.
    """
    if not isinstance(path, (str, os.PathLike)):
        raise ModelFileError(f"expected a file path (text or a pathlib.Path), found {type(path).__name__}")
    where = str(path)
    if "\0" in where:
        raise ModelFileError(f"{where!r}: expected a file path, found one with a NUL character", path=where)
    try:
        info = os.stat(path)
        if stat.S_ISDIR(info.st_mode):
            raise ModelFileError(f"{where}: expected a {what}, found a directory", path=where)
        _refuse_special(info, where, what)
        if info.st_size > limit:
            raise ModelFileError(
                f"{where}: expected a {what} of at most {limit} bytes, found {info.st_size} bytes", path=where
            )
        handle = os.open(path, _OPEN_FLAGS)
        with os.fdopen(handle, "rb") as stream:
            _refuse_special(os.fstat(stream.fileno()), where, what)  # replaced since it was looked at
            data = stream.read(limit + 1)
    except OSError as error:
        raise ModelFileError(f"{where}: cannot read the file ({error.strerror or error})", path=where) from None
    if len(data) > limit:
        raise ModelFileError(f"{where}: expected a {what} of at most {limit} bytes, found more", path=where)
    return data


def _refuse_special(info: os.stat_result, where: str, what: str) -> None:
    """Refuse anything but a regular file: a FIFO or a device would block or never end."""
    if not stat.S_ISREG(info.st_mode):
        raise ModelFileError(f"{where}: expected a regular {what}, found a pipe or device", path=where)


def decode_utf8(data: bytes, where: str) -> str:
    """``data`` as UTF-8 text (a byte-order mark is dropped); else an error naming the line of the bad byte.

    Examples
    --------
    >>> decode_utf8(b"t,x\\n0,caf\\xe9\\n", "data.csv")
    Traceback (most recent call last):
    ...
    bondgraph.errors.ModelFileError: data.csv line 2: expected UTF-8 text, found byte 0xe9 (invalid continuation byte)
    """
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        line = data.count(b"\n", 0, error.start) + 1
        raise ModelFileError(
            f"{where} line {line}: expected UTF-8 text, found byte 0x{data[error.start]:02x} ({error.reason})",
            path=where,
            line=line,
        ) from None
