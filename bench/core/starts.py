"""Starting points of learners (``learner.init``), registered by name with lazy entry points.

A starting point turns a fresh template policy of a seat into that seat's starting policy. The engine names
none: the packages that provide them (``bench.zoo`` sits above the engine) declare them in the ``bench.starts``
entry-point group of ``pyproject.toml``; one is imported only when a run asks for it, and handed to the learner
as one explicit argument.
"""
from __future__ import annotations

from typing import Any

from bench.core.errors import BenchError
from bench.core.registry import Registry

STARTS: Registry[Any] = Registry("starting point", group="bench.starts")


def make_start(game: str, init: str | None) -> Any:
    """The starting point named by ``init`` (``<source>:v<N>``, e.g. ``zoo:v1``) for ``game``; None for none."""
    if init is None:
        return None
    source, sep, _ = init.partition(":")
    if not sep:
        raise BenchError(f"learner.init must be none or '<source>:v<N>' (e.g. zoo:v1), got {init!r}")
    return STARTS.load(source)(game, init)
