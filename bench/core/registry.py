"""A name -> lazy entry point registry, shared by defenses and attacks (Gymnasium-style ``module:attr``)."""
from __future__ import annotations

import importlib
from typing import Generic, TypeVar

from bench.core.errors import BenchError

T = TypeVar("T")


class Registry(Generic[T]):
    """Maps names to ``module:attr`` strings and imports them only when asked for."""

    def __init__(self, what: str) -> None:
        self.what = what
        self._entries: dict[str, str] = {}

    def register(self, name: str, entry_point: str) -> None:
        """Add ``name``; names are unique."""
        if name in self._entries:
            raise ValueError(f"{self.what} {name!r} is already registered")
        self._entries[name] = entry_point

    def names(self) -> list[str]:
        """All registered names, sorted."""
        return sorted(self._entries)

    def load(self, name: str) -> T:
        """The object registered as ``name``; unknown names raise BenchError listing the valid ones."""
        if name not in self._entries:
            raise BenchError(f"unknown {self.what} {name!r}; valid: {', '.join(self.names())}")
        module, _, attr = self._entries[name].partition(":")
        return getattr(importlib.import_module(module), attr)
