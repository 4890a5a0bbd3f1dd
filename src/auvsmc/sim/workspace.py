"""Output arrays reused across runs: :class:`Workspace` (batch runs that keep only metrics)."""

from __future__ import annotations

from collections.abc import Callable, Hashable
from typing import Any, TypeVar

__all__ = ["Workspace"]

_Arrays = TypeVar("_Arrays")


class Workspace:
    """Output arrays reused across runs of one shape (batch runs that keep only metrics).

    Reusing them saves the page faults of fresh allocations (about a tenth of a run); the
    signals of a result computed into a workspace are overwritten by the next run. Each
    family's engine keys its arrays by its name and the run's sizes.
    """

    def __init__(self) -> None:
        self.arrays: dict[Hashable, Any] = {}

    def get(self, key: Hashable, make: Callable[[], _Arrays]) -> _Arrays:
        """The arrays stored under ``key``, made by ``make()`` the first time."""
        if key not in self.arrays:
            self.arrays[key] = make()
        arrays: _Arrays = self.arrays[key]
        return arrays
