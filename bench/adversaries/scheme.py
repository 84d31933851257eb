"""The ``adv`` scheme of ``bench.core.specs``: ``adv:<source>:<game>[:<seat>]`` (see ``resolve``)."""
from __future__ import annotations

from pathlib import Path

from bench.adversaries import resolve as _r
from bench.core.policy import Policy


class AdvScheme:
    def resolve(self, spec: str, seat: int | None = None) -> tuple[Policy, str, int]:
        return _r.resolve(spec, seat)

    def locate(self, spec: str, seat: int | None = None) -> tuple[str, int]:
        return _r.locate(spec, seat)

    def files(self, spec: str, seat: int | None = None) -> tuple[Path, ...]:
        """The adversary's ``.json`` and ``.safetensors``."""
        source, game, _ = _r.parse(spec, seat)
        stem = _r.find(source, game)
        return stem.with_suffix(".json"), stem.with_suffix(".safetensors")

    def canonical(self, spec: str, seat: int) -> str:
        return _r.canonical(spec, seat)

    def opponent_ref(self, spec: str, game: str, seat: int) -> str:
        return _r.opponent_ref(spec, game, seat)


SCHEME = AdvScheme()
