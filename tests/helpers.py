"""Small builders shared by the tests."""

from __future__ import annotations

import importlib.util
import os
import sys
from collections.abc import Iterable, Sequence
from types import ModuleType

from bondgraph import BondGraph


def graph(elements: Iterable[Sequence[object]], bonds: Iterable[tuple[str, str]], name: str = "t") -> BondGraph:
    """``elements`` as (name, kind[, value]) rows; ``bonds`` as (tail, head)."""
    bg = BondGraph(name)
    for row in elements:
        name_, kind, *rest = row
        value = rest[0] if rest else None
        if kind in ("Se", "Sf", "MSe", "MSf") and isinstance(value, str):
            bg.add(str(name_), str(kind), input=value)
        else:
            bg.add(str(name_), str(kind), value=value)  # type: ignore[arg-type]
    for tail, head in bonds:
        bg.connect(tail, head)
    return bg


def module_from_file(path: str | os.PathLike[str], name: str, *, register: bool = False) -> ModuleType:
    """The Python file ``path`` imported as the module ``name`` (kept in ``sys.modules`` when ``register``).

    A module whose dataclasses or pickled functions look themselves up by name must be registered.
    """
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    if register:
        sys.modules.setdefault(name, module)
    spec.loader.exec_module(module)
    return module
