"""Where a model file's ``components:`` come from: the component library or files beside it.

A ``model:`` reference is either a library name (``dc_motor``: a file of
``bondgraph/models/components``, see :mod:`bondgraph.library`; else a
bundled model) or a path relative to the file that uses it
(``parts/motor.yaml``). A path must stay inside the folder of the model
being loaded (the top file): absolute paths, ``..`` leaving that folder and
symbolic links pointing out of it are refused unless the caller allows it
(``load(path, allow_outside=True)``), so that a model file downloaded from
somewhere cannot make the loader read any file of the machine.

Every file is read once per load (:class:`Loading` keeps it, or its problems), and a
component that uses itself, directly or through others, is refused with the
chain of files named; so are components nested deeper than
:data:`~bondgraph.compose.MAX_COMPONENT_DEPTH` levels (:meth:`Loading.nesting`
gives the whole chain). A reference with a control character (a NUL byte,
written ``"\\0"`` in YAML) is refused before any file is looked at.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from ..checks import shorten
from ..compose import MAX_COMPONENT_DEPTH

if TYPE_CHECKING:
    from ..model import BondGraph

__all__ = ["Loading", "Reference", "Use", "resolve"]

_CONTROL = re.compile("[\x00-\x1f\x7f]")
_SHOWN = 120  # characters of one reference in the chain of a nesting too deep


@dataclass(frozen=True)
class Reference:
    """A resolved ``model:`` reference: the file to read, and how to show it."""

    file: Path
    key: str  # the real path: what the cycle check and the cache compare
    shown: str  # the reference as written, for messages and dump


@dataclass
class Loading:
    """One call of :func:`bondgraph.load`: the top folder, the files being read, those read."""

    root: Path | None
    allow_outside: bool = False
    stack: tuple[str, ...] = ()
    shown: tuple[str, ...] = ()
    cache: dict[str, BondGraph] = field(default_factory=dict)
    failed: dict[str, tuple[str, ...]] = field(default_factory=dict)  # a file's problems, reported once read
    resolved: dict[tuple[str, str], Reference | str] = field(default_factory=dict)  # (text, folder): once
    uses: tuple[Use, ...] = ()  # how the file being read was reached from the top file

    def inside(self, reference: Reference, use: Use) -> Loading:
        """The state while ``reference`` is read, reached by ``use`` (both join the chains)."""
        return Loading(self.root, self.allow_outside, (*self.stack, reference.key),
                       (*self.shown, reference.shown), self.cache, self.failed, self.resolved, (*self.uses, use))

    def cycle(self, reference: Reference) -> str | None:
        """The chain of files, when reading ``reference`` now would go round in a circle."""
        if reference.key not in self.stack:
            return None
        start = self.stack.index(reference.key)
        return " -> ".join((*self.shown[start:], reference.shown))

    def too_deep(self) -> bool:
        """Whether a component used by the file being read would nest deeper than the limit.

        The top file is level 0, so a component it uses is at level 1, as
        :attr:`~bondgraph.model.BondGraph.depth` counts.
        """
        return len(self.stack) > MAX_COMPONENT_DEPTH

    def nesting(self, use: Use) -> str:
        """The whole chain of components from the top file to ``use`` (the use one level too deep)."""
        return " -> ".join(str(link) for link in (*self.uses, use))


@dataclass(frozen=True)
class Use:
    """One link of a chain of components: file ``where`` uses ``reference`` as ``component`` on ``line``."""

    where: str
    line: int
    component: str
    reference: str

    def __str__(self) -> str:
        """``"top.yaml line 5 component 'motor' (parts/motor.yaml)"``."""
        return f"{self.where} line {self.line} component {self.component} ({shorten(self.reference, _SHOWN)})"


def resolve(text: str, using: str, loading: Loading) -> Reference | str:
    """The file ``text`` names, seen from the file ``using``; or why it is refused (a message)."""
    key = (text, str(Path(using).parent))
    if key not in loading.resolved:
        loading.resolved[key] = _resolve(text, using, loading)
    return loading.resolved[key]


def _resolve(text: str, using: str, loading: Loading) -> Reference | str:
    from ..library import model_names, model_path
    from ..library import names as component_names
    from ..library import path as component_path

    control = _CONTROL.search(text)
    if control is not None:
        return (
            f"model {text!r}: expected a library name or a path, found the control character "
            f"{control.group()!r} in it"
        )
    if "/" not in text and "\\" not in text and not text.endswith((".yaml", ".yml")):
        if text in component_names():
            path = component_path(text)
        elif text in model_names():
            path = model_path(text)
        else:
            return (
                f"model {text!r}: expected a library component ({', '.join(component_names())}), a bundled "
                "model or a path ending in .yaml relative to this file"
            )
        return Reference(path, str(path.resolve()), text)
    given = Path(text)
    if given.is_absolute() and not loading.allow_outside:
        return f"model {text!r}: an absolute path is refused; give a path relative to this file"
    if using == "<text>" and not given.is_absolute():
        return f"model {text!r}: a path is relative to the using file, and this text has none (give loads a path)"
    file = given if given.is_absolute() else Path(using).parent / given
    real = Path(os.path.realpath(file))
    if not loading.allow_outside and loading.root is not None:
        root = Path(os.path.realpath(loading.root))
        if root != real and root not in real.parents:
            return (
                f"model {text!r}: the file {real} is outside the model's folder {root}; "
                "load(..., allow_outside=True) allows it"
            )
    return Reference(file, str(real), text)
