"""A name -> lazy entry point registry, shared by defenses, attacks, executors and the policy plugins
(Gymnasium-style ``module:attr``).

A registry may also read a package entry-point group (``importlib.metadata``, the packaging standard pytest
and Gymnasium plugins use): packages above the engine (the zoo, the published adversaries) declare their spec
schemes, starting points and policy kinds in ``pyproject.toml``, so the engine names none of them and a plugin
package registers itself by being installed.
"""
from __future__ import annotations

import importlib
from importlib.metadata import entry_points
from typing import Generic, TypeVar

from bench.core.errors import BenchError

T = TypeVar("T")


def group_entries(group: str) -> dict[str, str]:
    """``name -> module:attr`` of every installed entry point of ``group`` (empty where none is installed)."""
    return {ep.name: ep.value for ep in entry_points(group=group)}


class Registry(Generic[T]):
    """Maps names to ``module:attr`` strings and imports them only when asked for; with ``group``, the
    installed entry points of that group are registered too, on first lookup."""

    def __init__(self, what: str, group: str | None = None) -> None:
        self.what = what
        self.group = group
        self._entries: dict[str, str] = {}
        self._group_read = False

    def register(self, name: str, entry_point: str) -> None:
        """Add ``name``; names are unique."""
        if name in self._entries:
            raise ValueError(f"{self.what} {name!r} is already registered")
        self._entries[name] = entry_point

    def _read_group(self) -> None:
        if self.group and not self._group_read:
            self._group_read = True
            for name, value in group_entries(self.group).items():
                self._entries.setdefault(name, value)

    def names(self) -> list[str]:
        """All registered names, sorted."""
        self._read_group()
        return sorted(self._entries)

    def load(self, name: str) -> T:
        """The object registered as ``name``; unknown names raise BenchError listing the valid ones."""
        self._read_group()
        if name not in self._entries:
            raise BenchError(f"unknown {self.what} {name!r}; valid: {', '.join(self.names())}")
        module, _, attr = self._entries[name].partition(":")
        loaded = importlib.import_module(module)
        return getattr(loaded, attr) if attr else loaded
