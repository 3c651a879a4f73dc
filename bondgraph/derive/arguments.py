"""Checks of the arguments of the derivation's public functions.

Each refusal is a :class:`~bondgraph.errors.ModelError` that names the
function and the argument, and says what was expected and what was found.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from ..errors import ModelError
from ..model import BondGraph

__all__ = ["check_distinct", "check_model", "check_names", "check_storages"]


def _found(value: Any) -> str:
    text = repr(value)
    return f"{type(value).__name__} {text if len(text) <= 60 else text[:57] + '...'}"


def check_model(where: str, bg: Any) -> BondGraph:
    """``bg`` itself when it is a :class:`BondGraph`; else a ModelError."""
    if not isinstance(bg, BondGraph):
        raise ModelError(f"{where}: expected a BondGraph (from BondGraph(...) or load()), found {_found(bg)}")
    return bg


def check_names(where: str, argument: str, names: Any) -> list[str]:
    """``names`` as a list when it is a sequence of strings (not one string); else a ModelError."""
    if isinstance(names, (str, bytes)) or not isinstance(names, Sequence):
        raise ModelError(f"{where}: {argument} expected a list of names, found {_found(names)}")
    odd = [n for n in names if not isinstance(n, str)]
    if odd:
        raise ModelError(f"{where}: {argument} expected names (text), found {_found(odd[0])} among them")
    return list(names)


def check_distinct(where: str, argument: str, names: Sequence[str]) -> list[str]:
    """``names`` as a list when no name is given twice; else a ModelError naming the first repeated one.

    >>> check_distinct("derive_equations", "outputs", ["C1.e", "L1.f", "C1.e"])
    Traceback (most recent call last):
    ...
    bondgraph.errors.ModelError: derive_equations: outputs expected each name once, found 'C1.e' 2 times
    """
    seen: dict[str, int] = {}
    for name in names:
        seen[name] = seen.get(name, 0) + 1
    repeated = [name for name, count in seen.items() if count > 1]
    if repeated:
        raise ModelError(f"{where}: {argument} expected each name once, found "
                         + ", ".join(f"{name!r} {seen[name]} times" for name in repeated))
    return list(names)


def check_storages(where: str, bg: BondGraph, prefer: Any) -> list[str]:
    """``prefer`` as a list of the model's storage elements; else a ModelError naming the others."""
    names = check_names(where, "prefer", prefer)
    if not names:
        return names
    storages = {e.name for e in bg.elements if e.spec.is_storage}
    unknown = [n for n in names if n not in storages]
    if unknown:
        raise ModelError(
            f"{where}: prefer expected storage elements of model {bg.name!r} "
            f"({', '.join(sorted(storages)) or 'none'}), found {', '.join(map(repr, unknown))}"
        )
    return names
