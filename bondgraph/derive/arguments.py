"""Checks of the arguments of the derivation's public functions that need the model itself.

The checks of values and names are those of :mod:`bondgraph.checks`; each
refusal names the function and the argument, and says what was expected and
what was found.
"""

from __future__ import annotations

from typing import Any

from ..checks import check_instance, check_names
from ..errors import ModelError
from ..model import BondGraph

__all__ = ["check_model", "check_storages"]


def check_model(where: str, bg: Any) -> BondGraph:
    """``bg`` itself when it is a :class:`BondGraph`; else a ModelTypeError naming ``where``.

    Examples
    --------
    >>> check_model("draw", None)
    Traceback (most recent call last):
    ...
    bondgraph.errors.ModelTypeError: draw: expected a BondGraph (from BondGraph(...) or load()), found None
    """
    return check_instance(bg, where, BondGraph, "a BondGraph (from BondGraph(...) or load())", field="bg")


def check_storages(where: str, bg: BondGraph, prefer: Any) -> list[str]:
    """``prefer`` as a list of the model's storage elements; else a ModelError naming the others."""
    names = list(check_names(prefer, f"{where}: prefer", field="prefer"))
    if not names:
        return names
    storages = {e.name for e in bg.elements if e.spec.is_storage}
    unknown = [n for n in names if n not in storages]
    if unknown:
        raise ModelError.about(
            "prefer",
            f"expected storage elements of model {bg.name!r} ({', '.join(sorted(storages)) or 'none'}), "
            f"found {', '.join(map(repr, unknown))}",
            where=where,
            names=unknown,
        )
    return names
