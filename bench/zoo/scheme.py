"""The ``zoo`` scheme of ``bench.core.specs``: ``zoo:<game>:v<N>[:<seat>]`` (see ``bench.zoo.resolve``)."""
from __future__ import annotations

from pathlib import Path

from bench.core.policy import Policy
from bench.zoo.resolve import locate_victim, parse_victim_spec, resolve_victim


class ZooScheme:
    def resolve(self, spec: str, seat: int | None = None) -> tuple[Policy, str, int]:
        return resolve_victim(spec, seat)

    def locate(self, spec: str, seat: int | None = None) -> tuple[str, int]:
        game, chosen, _ = locate_victim(spec, seat)
        return game, chosen

    def files(self, spec: str, seat: int | None = None) -> tuple[Path, ...]:
        """The file(s) the agent is loaded from (a converted one: its ``.json`` and ``.safetensors``)."""
        _, _, path = locate_victim(spec, seat)
        return (path, path.with_suffix(".safetensors")) if path.suffix == ".json" else (path,)

    def canonical(self, spec: str, seat: int) -> str:
        """``zoo:<game>:v<N>``, as attack results have always recorded a zoo victim."""
        game, version, _ = parse_victim_spec(spec, seat)
        return f"zoo:{game}:v{version}"

    def opponent_ref(self, spec: str, game: str, seat: int) -> str:
        """The zoo agent of the same version in the other seat."""
        _, version, _ = parse_victim_spec(spec, seat)
        return f"zoo:{game}:v{version}:{1 - seat}"


SCHEME = ZooScheme()
