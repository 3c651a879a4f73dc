"""Writing files so that nothing is lost: complete or not at all, never over an input.

Every file bondgraph writes (an export, a table, a plot, a drawing, a study's
results) goes through :func:`write_files`, or :func:`write_atomically` for one
file, and the same rules hold for all of them.

* Before anything is written, every output path is checked
  (:func:`refuse_overwriting`). It must be a file name (no NUL character,
  not too long for the file system, in an existing folder) that names a
  regular file or nothing yet. It must not be one of the input files (the
  model file and every component file it was read from, a data file):
  compared as the same file (``os.path.samefile``, so a hard link too) or
  as the same resolved path, through symbolic links, also when the output
  does not exist yet. And no two outputs of a set may be one file.
* A symbolic link to a regular file, or to nothing yet, is followed: the
  file it points to is replaced and the link is kept. A link to a
  directory, a device, a FIFO or a socket is refused like the node itself,
  and such a node is never opened, so a FIFO cannot block the write.
* Each file is written to a temporary file beside its target and renamed
  into place only when every file of the set is complete. Until the whole
  set is in place, the old contents of each replaced file are kept (as a
  hard link beside it); if a rename fails, the files already renamed are
  put back. The set is written all or nothing, and no temporary file stays
  behind.
* A replaced file keeps its permissions; a new one gets those of any new
  file (``0o666`` less the umask).

A refused path raises a :class:`~bondgraph.errors.ParameterError`, a failed
write a :class:`~bondgraph.errors.BondGraphError`; both name the file and
the reason.

Examples
--------
>>> import pathlib, tempfile
>>> folder = pathlib.Path(tempfile.mkdtemp())
>>> write_atomically(folder / "out.csv", lambda path: path.write_text("t,x\\n0,1\\n"))
>>> (folder / "out.csv").read_text()
't,x\\n0,1\\n'
>>> [p.name for p in write_files({folder / "m.h": b"/* h */", folder / "m.c": b"/* c */"})]
['m.h', 'm.c']
>>> write_files({folder / "new.csv": b"t\\n", folder / "out.csv": b"t\\n"}, inputs=[folder / "out.csv"])
Traceback (most recent call last):
...
bondgraph.errors.ParameterError: .../out.csv: the output would overwrite the input file .../out.csv; ...
>>> sorted(p.name for p in folder.iterdir())  # nothing written, not even new.csv
['m.c', 'm.h', 'out.csv']
"""

from __future__ import annotations

import contextlib
import errno
import os
import secrets
import shutil
import stat
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TypeVar

from ..checks import shown, shown_text
from ..errors import BondGraphError, ParameterError, ParameterTypeError

__all__ = ["Content", "refuse_overwriting", "write_atomically", "write_files"]

#: What :func:`write_files` writes into a file: its bytes, or a function that writes the file at the path it is given.
Content = bytes | Callable[[Path], object]

_Name = TypeVar("_Name", bound="str | os.PathLike[str]")  # a file name: text or a path

_SHOWN = 200  # characters of a path shown as they are in a message
_KEPT = 40  # characters of the target's name in the name of a temporary file beside it


def write_files(files: Mapping[_Name, Content], *, inputs: Iterable[str | os.PathLike[str]] = ()) -> tuple[Path, ...]:
    """Write a set of files all or nothing, never over an input; return their paths.

    Parameters
    ----------
    files : mapping
        Each path to write, with its content: bytes, or a function called
        with the path of a new, empty temporary file beside the target that
        writes the file there (``lambda path: frame.to_csv(path)``).
    inputs : iterable of path, optional
        The files the outputs were made from (the model file, its component
        files, a data file): none of them is written over.

    Returns
    -------
    tuple of Path
        The paths as given, in order.

    Raises
    ------
    ParameterError
        Before anything is written, for a path that is not a file name, not
        a regular file or a new one, one of ``inputs``, or the same file as
        another path of the set (see the module's rules).
    BondGraphError
        A file cannot be written or renamed into place. Every file of the
        set then keeps its old contents (or stays absent), and no temporary
        file is left.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (folder / "m.h").write_bytes(b"old")
    >>> (folder / "m.c").mkdir()
    >>> write_files({folder / "m.h": b"new", folder / "m.c": b"new"})
    Traceback (most recent call last):
    ...
    bondgraph.errors.ParameterError: .../m.c: expected a regular file or a new file name, found a directory
    >>> (folder / "m.h").read_bytes()
    b'old'
    """
    if not isinstance(files, Mapping):
        raise ParameterError(f"write_files: expected a mapping of paths to contents, found {shown(files, 60)}")
    targets = _targets(list(files), inputs)
    contents = list(files.values())
    for target, content in zip(targets, contents):
        if not isinstance(content, bytes) and not callable(content):
            raise ParameterError(
                f"{target.shown}: expected bytes or a function that writes the file, found {shown(content, 60)}"
            )
    temporaries: dict[int, Path] = {}
    backups: dict[int, Path] = {}
    try:
        for i, (target, content) in enumerate(zip(targets, contents)):
            temporaries[i] = _temporary(target)
            _fill(temporaries[i], content, target)
        if len(targets) > 1:  # one rename replaces one file atomically; a set keeps the old files until it is in
            for i, target in enumerate(targets):
                if target.exists:
                    backups[i] = _backup(target)
        _rename_all(targets, temporaries, backups)
    finally:
        for leftover in (*temporaries.values(), *backups.values()):
            with contextlib.suppress(OSError):
                leftover.unlink()
    return tuple(target.given for target in targets)


def write_atomically(
    path: str | os.PathLike[str], write: Content, *, inputs: Iterable[str | os.PathLike[str]] = ()
) -> None:
    """Write one file with :func:`write_files`: ``write`` is its bytes or a function that writes it.

    The function is called on a temporary file beside ``path``, which is
    renamed to ``path`` once complete. When ``path`` is a symbolic link to
    a regular file, that file is replaced and the link is kept.

    Raises
    ------
    ParameterError
        Before anything is written, for a path that is not a regular file or
        a new one, or that is one of ``inputs``.
    BondGraphError
        If the file cannot be written (the message names it); nothing is left behind.
    """
    write_files({path: write}, inputs=inputs)


def refuse_overwriting(
    outputs: Iterable[str | os.PathLike[str] | None], inputs: Iterable[str | os.PathLike[str]] = ()
) -> None:
    """Raise if an output path breaks a rule of this module; nothing is written or opened.

    The check :func:`write_files` makes first, for a command that wants to
    refuse before it runs. ``None`` among ``outputs`` (an option not given)
    is skipped.

    Raises
    ------
    ParameterError
        For an output that is not a file name, names something other than a
        regular file, is one of ``inputs`` (through symbolic links too), or
        is the same file as another output.

    Examples
    --------
    >>> refuse_overwriting(["out.csv", None], ["model.yaml"])
    >>> refuse_overwriting(["./model.yaml"], ["model.yaml"])
    Traceback (most recent call last):
    ...
    bondgraph.errors.ParameterError: ./model.yaml: the output would overwrite the input file model.yaml; ...
    >>> refuse_overwriting(["a.png", "./a.png"])
    Traceback (most recent call last):
    ...
    bondgraph.errors.ParameterError: ./a.png and a.png are one file; expected a different file for each output
    >>> refuse_overwriting(["/dev/null"])
    Traceback (most recent call last):
    ...
    bondgraph.errors.ParameterError: /dev/null: expected a regular file or a new file name, found a character device
    """
    _targets([output for output in outputs if output is not None], inputs)


# -- the checks ------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class _Target:
    """One output path, checked: the file that is replaced and how to name it."""

    given: Path  # as the caller named it
    shown: str  # the path as messages show it
    real: Path  # the file replaced: the one a symbolic link points to, else ``given``
    exists: bool
    mode: int | None  # the permissions of the file replaced
    identity: tuple[str, tuple[int, int] | None]  # resolved path, and (device, inode) when the file exists


def _targets(outputs: Iterable[object], inputs: Iterable[str | os.PathLike[str]]) -> list[_Target]:
    """Every output checked against the rules, the inputs and the outputs before it."""
    sources = [(os.fspath(path), _identity(path)) for path in inputs]
    targets: list[_Target] = []
    for output in outputs:
        target = _target(output)
        for name, identity in sources:
            if _same(target.identity, identity):
                raise ParameterError(
                    f"{target.shown}: the output would overwrite the input file {shown_text(name, _SHOWN)}; "
                    "write it under another name"
                )
        for other in targets:
            if _same(target.identity, other.identity):
                raise ParameterError(
                    f"{target.shown} and {other.shown} are one file; expected a different file for each output"
                )
        targets.append(target)
    return targets


def _target(output: object) -> _Target:
    """``output`` checked as a path to write, with the file it would replace."""
    if not isinstance(output, (str, os.PathLike)) or not isinstance(os.fspath(output), str):
        raise ParameterTypeError(f"expected a file name (text or a pathlib.Path), found {shown(output, 60)}")
    text: str = os.fspath(output)
    label = shown_text(text, _SHOWN)
    if not text.strip():
        raise ParameterError(f"expected a file name, found {text!r}")
    if "\0" in text:
        raise ParameterError(
            f"{label}: expected a file name without NUL characters, found one at character {text.index(chr(0)) + 1}"
        )
    given = Path(text)
    if text.endswith(tuple(filter(None, (os.sep, os.altsep)))) or given.name in ("", ".", ".."):
        raise ParameterError(f"{label}: expected a file name, found the name of a folder")
    try:
        node = os.lstat(given)
    except FileNotFoundError:
        node = None
    except OSError as error:
        raise _refused(label, text, error) from None
    link = node is not None and stat.S_ISLNK(node.st_mode)
    try:
        info = os.stat(given) if link else node
    except FileNotFoundError:  # a link to nothing yet: the file it names is created
        info = None
    except OSError as error:
        raise _refused(label, text, error) from None
    resolved = os.path.realpath(given)
    real = Path(resolved) if link else given
    if info is not None and not stat.S_ISREG(info.st_mode):
        found = _kind(info.st_mode)
        found = f"a symbolic link to {found} ({shown_text(resolved, _SHOWN)})" if link else found
        raise ParameterError(f"{label}: expected a regular file or a new file name, found {found}")
    folder = real.parent
    try:
        is_folder = stat.S_ISDIR(os.stat(folder).st_mode)
    except FileNotFoundError:
        raise ParameterError(
            f"{label}: expected a file in an existing folder, found no folder {shown_text(str(folder), _SHOWN)}"
        ) from None
    except OSError as error:
        raise _refused(label, text, error) from None
    if not is_folder:
        raise ParameterError(
            f"{label}: expected a file in a folder, found that {shown_text(str(folder), _SHOWN)} is not one"
        )
    identity = (resolved, None if info is None else (info.st_dev, info.st_ino))
    mode = None if info is None else stat.S_IMODE(info.st_mode)
    return _Target(given, label, real, info is not None, mode, identity)


def _identity(path: str | os.PathLike[str]) -> tuple[str, tuple[int, int] | None]:
    """An input file's resolved path, and its (device, inode) when it exists."""
    text = os.fsdecode(path)
    if "\0" in text:  # no file has this name: nothing can be written over through it
        return text, None
    try:
        info = os.stat(text)
    except OSError:
        return os.path.realpath(text), None
    return os.path.realpath(text), (info.st_dev, info.st_ino)


def _same(a: tuple[str, tuple[int, int] | None], b: tuple[str, tuple[int, int] | None]) -> bool:
    return a[0] == b[0] or (a[1] is not None and a[1] == b[1])


def _kind(mode: int) -> str:
    """What a node that is not a regular file is, in words."""
    for test, words in ((stat.S_ISDIR, "a directory"), (stat.S_ISCHR, "a character device"),
                        (stat.S_ISBLK, "a block device"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
                        (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return words
    return "a special file"


def _refused(shown: str, text: str, error: OSError) -> ParameterError:
    """The error for a path the system refuses to look at (too long, a loop of links, not in a folder)."""
    if error.errno == errno.ENAMETOOLONG:
        longest = max((len(os.fsencode(part)) for part in Path(text).parts), default=0)
        size = f"a name of {longest} bytes" if longest > 255 else f"a path of {len(os.fsencode(text))} bytes"
        return ParameterError(
            f"{shown}: expected a file name the file system can hold, found one too long for it ({size})"
        )
    if error.errno == errno.ELOOP:
        return ParameterError(f"{shown}: expected a file, found a loop of symbolic links")
    return ParameterError(f"{shown}: cannot write the file ({error.strerror or error})")


# -- the writing -----------------------------------------------------------------------------------------
def _failed(target: _Target, error: OSError, note: str = "") -> BondGraphError:
    return BondGraphError(f"{target.shown}: cannot write the file ({error.strerror or error}){note}")


def _temporary(target: _Target) -> Path:
    """A new, empty file beside ``target``, created with the umask's permissions."""
    try:
        for candidate in _beside(target.real, target.real.suffix[:20]):
            try:
                handle = os.open(candidate, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
            except FileExistsError:
                continue
            os.close(handle)
            return candidate
        raise FileExistsError(errno.EEXIST, "no free name for a temporary file")
    except OSError as error:
        raise _failed(target, error) from None


def _fill(temporary: Path, content: Content, target: _Target) -> None:
    """Write ``content`` into the temporary file, with the permissions of the file it replaces."""
    try:
        if isinstance(content, bytes):
            temporary.write_bytes(content)
        else:
            content(temporary)
        if target.mode is not None:
            os.chmod(temporary, target.mode)
    except OSError as error:
        raise _failed(target, error) from None


def _backup(target: _Target) -> Path:
    """A second name for the file ``target`` replaces, beside it, keeping its old contents."""
    try:
        for candidate in _beside(target.real, ".old"):
            try:
                os.link(target.real, candidate)
            except FileExistsError:
                continue
            except OSError:  # a file system without hard links: a copy keeps the contents
                with open(candidate, "xb") as copy, open(target.real, "rb") as old:
                    shutil.copyfileobj(old, copy)
                shutil.copymode(target.real, candidate)
            return candidate
        raise FileExistsError(errno.EEXIST, "no free name for a copy of the old file")
    except OSError as error:
        raise _failed(target, error, "; nothing was written") from None


def _rename_all(targets: list[_Target], temporaries: dict[int, Path], backups: dict[int, Path]) -> None:
    """Rename every temporary into place; if one fails, put back those already renamed."""
    done: list[int] = []
    try:
        for i, target in enumerate(targets):
            os.replace(temporaries[i], target.real)
            del temporaries[i]
            done.append(i)
    except BaseException as error:
        kept = _put_back([targets[i] for i in done], [backups.pop(i, None) for i in done])
        if isinstance(error, OSError):
            note = "; the files written before it were put back" if done and not kept else ""
            if kept:
                note = "; " + "; ".join(kept)
            raise _failed(targets[len(done)], error, note) from None
        raise


def _put_back(targets: list[_Target], backups: list[Path | None]) -> list[str]:
    """Restore each target's old contents (or remove a new file); what could not be restored, in words."""
    problems = []
    for target, backup in reversed(list(zip(targets, backups))):
        try:
            if backup is None:
                os.unlink(target.real)
            else:
                os.replace(backup, target.real)
        except OSError as error:
            problems.append(
                f"{target.shown} could not be put back ({error.strerror or error})"
                + (f": its old contents are in {shown_text(str(backup), _SHOWN)}" if backup is not None else "")
            )
    return problems


def _beside(target: Path, ending: str) -> Iterator[Path]:
    """Names for a hidden file beside ``target``, short enough for any file system."""
    for _ in range(100):
        yield target.parent / f".{target.name[:_KEPT]}.{secrets.token_hex(4)}{ending}"
