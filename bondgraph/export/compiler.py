"""The machine's C compiler: found before anything is written, and run on generated sources."""

from __future__ import annotations

import os
import shlex
import shutil
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path

from ..errors import ModelError

__all__ = ["compile_shared", "find_compiler", "shared_suffix"]


def find_compiler(what: str) -> list[str]:
    """The command of the C compiler: ``$CC`` if set, else ``cc``, ``gcc`` or ``clang`` on the PATH.

    Raises
    ------
    ModelError
        When there is none (``what`` says what needed it).
    """
    given = os.environ.get("CC", "").strip()
    candidates = [shlex.split(given)] if given else [["cc"], ["gcc"], ["clang"]]
    for command in candidates:
        found = shutil.which(command[0]) if command else None
        if found:
            return [found, *command[1:]]
    raise ModelError(
        f"cannot {what}: no C compiler found ({'CC=' + given if given else 'cc, gcc and clang'} not on the PATH); "
        "install one, or set CC to its command"
    )


def shared_suffix() -> str:
    """The file suffix of a shared library on this platform."""
    return ".dylib" if sys.platform == "darwin" else ".dll" if sys.platform == "win32" else ".so"


def compile_shared(compiler: Sequence[str], sources: Sequence[Path], output: Path, what: str,
                   include: Sequence[Path] = ()) -> None:
    """Compile ``sources`` (C99, ``-pedantic``) into the shared library ``output``.

    A ModelError carries the compiler's words when it fails.
    """
    command = [*compiler, "-std=c99", "-pedantic", "-O2", "-shared", "-fPIC", "-fvisibility=default",
               *(f"-I{folder}" for folder in include), "-o", str(output), *map(str, sources), "-lm"]
    try:
        done = subprocess.run(command, capture_output=True, text=True, timeout=300, check=False)
    except (OSError, subprocess.TimeoutExpired) as error:
        raise ModelError(f"cannot {what}: the C compiler did not run ({error})") from None
    if done.returncode != 0:
        tail = "\n".join((done.stderr or done.stdout).strip().splitlines()[-12:])
        raise ModelError(f"cannot {what}: the C compiler failed ({shlex.join(command)}):\n{tail}")
