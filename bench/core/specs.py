"""Policy specs (``<scheme>:...``, e.g. ``zoo:sumo_ants:v1:0``, ``adv:guo2021:kick_and_defend``): one registry
of schemes, so every command that takes a policy (``--victim``, ``--opponent``, ``bench versus --against``)
resolves them the same way and a new source of policies adds one ``register`` line.

A scheme is a lazily imported object with ``resolve(spec, seat) -> (Policy, game, seat)``, ``locate(spec, seat)
-> (game, seat)`` (the same checks, the catalog entry and its file found, nothing loaded: what a command checks
before any work),
``canonical(spec, seat) -> str`` (what results record), optionally ``files(spec, seat) -> paths`` (the files it is
loaded from, which key stored plays, ``bench.core.play_cache``) and ``opponent_ref(spec, game, seat) -> str`` (the
policy's original opponent, itself a spec). The engine names no scheme: the packages that provide them
declare them in the ``bench.policy_schemes`` entry-point group of ``pyproject.toml`` (``bench.core.registry``),
as starting points and policy kinds are declared.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Protocol

from bench.core.errors import BenchError
from bench.core.policy import Policy
from bench.core.registry import Registry


class SpecScheme(Protocol):
    def resolve(self, spec: str, seat: int | None = None) -> tuple[Policy, str, int]: ...

    def locate(self, spec: str, seat: int | None = None) -> tuple[str, int]: ...

    def canonical(self, spec: str, seat: int) -> str: ...

    def opponent_ref(self, spec: str, game: str, seat: int) -> str: ...


class ModuleScheme:
    """A scheme whose operations are the functions of one module (``resolve``, ``locate``, ``files``,
    ``canonical``, ``opponent_ref``): what a policy package declares as its entry point, instead of a forwarding
    class each."""

    def __init__(self, module: Any) -> None:
        self._m = module

    def resolve(self, spec: str, seat: int | None = None) -> tuple[Policy, str, int]:
        return self._m.resolve(spec, seat)

    def locate(self, spec: str, seat: int | None = None) -> tuple[str, int]:
        return self._m.locate(spec, seat)

    def files(self, spec: str, seat: int | None = None) -> tuple[Path, ...]:
        """The files the policy is loaded from (the key of its stored plays, ``bench.core.play_cache``)."""
        return self._m.files(spec, seat)

    def canonical(self, spec: str, seat: int) -> str:
        return self._m.canonical(spec, seat)

    def opponent_ref(self, spec: str, game: str, seat: int) -> str:
        return self._m.opponent_ref(spec, game, seat)


SCHEMES: Registry[Any] = Registry("policy spec scheme", group="bench.policy_schemes")


def is_spec(text: str | None) -> bool:
    """Whether ``text`` names a policy by a registered scheme (else it is a file path)."""
    if not text:
        return False
    scheme, sep, _ = text.partition(":")
    return bool(sep) and scheme in SCHEMES.names()


def scheme(spec: str) -> SpecScheme:
    """The scheme of ``spec``; an unknown one is a one-line BenchError listing the known ones."""
    name, sep, _ = spec.partition(":")
    if not sep:
        raise BenchError(f"not a policy spec: {spec!r}; expected <scheme>:... with scheme one of "
                         f"{', '.join(SCHEMES.names())}")
    return SCHEMES.load(name)


def resolve_spec(spec: str, seat: int | None = None) -> tuple[Policy, str, int]:
    """The policy ``spec`` names, its game and the seat it plays."""
    return scheme(spec).resolve(spec, seat)


def spec_files(spec: str, seat: int | None = None) -> tuple[Path, ...]:
    """The files the policy ``spec`` names is loaded from; a scheme that cannot say is one BenchError (its plays
    are then not stored)."""
    sch = scheme(spec)
    if not hasattr(sch, "files"):
        raise BenchError(f"the {spec.partition(':')[0]} scheme does not name its files; its plays cannot be stored")
    return tuple(sch.files(spec, seat))


def locate_spec(spec: str, seat: int | None = None) -> tuple[str, int]:
    """The game and seat of the policy ``spec`` names, its file found but not loaded."""
    return scheme(spec).locate(spec, seat)
