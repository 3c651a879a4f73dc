"""Small builders shared by the tests."""

from __future__ import annotations

from collections.abc import Iterable, Sequence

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
