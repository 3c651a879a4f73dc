"""What is compiled once per state equations and process, and kept while the equations live."""

from __future__ import annotations

import threading
import weakref
from collections.abc import Callable
from typing import Generic, TypeVar

__all__ = ["PerEquations"]

T = TypeVar("T")


class PerEquations(Generic[T]):
    """A cache of one value per equations object, dropped when the equations are.

    State equations are immutable but not hashable (they hold mappings), so
    the entries are keyed by the object itself through a weak reference: a
    value is given back only for the very object it was made for, and leaves
    with it. Safe across threads; two threads that make the same value at
    once keep the first.

    Examples
    --------
    >>> class Equations:
    ...     pass
    >>> made = PerEquations()
    >>> eqs = Equations()
    >>> made.get(eqs, lambda: [1]) is made.get(eqs, lambda: [2])
    True
    """

    def __init__(self) -> None:
        self._entries: dict[int, tuple[weakref.ref[object], T]] = {}
        self._lock = threading.Lock()

    def _found(self, owner: object) -> tuple[bool, T | None]:
        entry = self._entries.get(id(owner))
        if entry is not None and entry[0]() is owner:
            return True, entry[1]
        return False, None

    def get(self, owner: object, make: Callable[[], T]) -> T:
        """The value kept for ``owner``, made by ``make()`` the first time."""
        with self._lock:
            found, value = self._found(owner)
        if found:
            return value  # type: ignore[return-value]
        made = make()
        with self._lock:
            found, value = self._found(owner)
            if found:
                return value  # type: ignore[return-value]
            key = id(owner)
            self._entries[key] = (weakref.ref(owner), made)
            weakref.finalize(owner, self._entries.pop, key, None)
        return made
