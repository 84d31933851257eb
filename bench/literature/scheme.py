"""The ``lit`` scheme of ``bench.core.specs`` (grammar in ``bench.literature``, logic in ``resolve``)."""
from __future__ import annotations

from bench.core.policy import Policy
from bench.literature import resolve as _r


class LitScheme:
    def resolve(self, spec: str, seat: int | None = None) -> tuple[Policy, str, int]:
        return _r.resolve(spec, seat)

    def locate(self, spec: str, seat: int | None = None) -> tuple[str, int]:
        return _r.locate(spec, seat)

    def canonical(self, spec: str, seat: int) -> str:
        return _r.canonical(spec, seat)

    def opponent_ref(self, spec: str, game: str, seat: int) -> str:
        return _r.opponent_ref(spec, game, seat)


SCHEME = LitScheme()
