"""``lit:...`` -> (Policy, game id, seat): the ``lit`` scheme of ``bench.core.specs`` (grammar in
``bench.literature``).

A PATROL victim's original opponent is the co-trained party of the same method in the other seat; a retrained
victim's is the zoo agent it started from, in the other seat (its retraining mixed episodes against the
adversary and against that opponent).
"""
from __future__ import annotations

from pathlib import Path

from bench.core.errors import BenchError
from bench.core.policy import Policy, load_policy_with_meta
from bench.literature import catalog as cat
from bench.literature.importer import lit_dirs

SPEC_FORM = ("lit:patrol2023:<game>:<minimax|selfplay|selfplay-lr5e-3>[:<seat>] or "
             "lit:retrained:<game>:<guo2021|gleave2020>:<0|1|2>[:<seat>]")


def _seat(text: str) -> int:
    t = text.strip().lower().removeprefix("player_")
    if t not in ("0", "1"):
        raise BenchError(f"bad seat {text!r} in literature spec; expected {SPEC_FORM}")
    return int(t)


def parse(spec: str, seat: int | None = None) -> tuple[cat.LitVictim, int]:
    """The victim ``spec`` names and the seat it plays; ``seat`` (e.g. ``--player``) must agree with the spec."""
    parts = spec.split(":")
    size = {cat.PATROL: 4, cat.RETRAINED: 5}.get(parts[1] if len(parts) > 1 else "")
    if parts[0] != "lit" or size is None or len(parts) not in (size, size + 1):
        raise BenchError(f"bad literature spec {spec!r}; expected {SPEC_FORM}")
    victim = cat.find_victim(parts[1], parts[2], ":".join(parts[3:size]))
    named = _seat(parts[size]) if len(parts) > size else None
    if named is not None and seat is not None and named != seat:
        raise BenchError(f"literature spec {spec!r} names seat {named} but seat {seat} was asked for")
    chosen = named if named is not None else seat
    if chosen is None and len(victim.seats) == 1:
        chosen = victim.seats[0]
    if chosen is None:
        raise BenchError(f"literature spec {spec!r} needs a seat (0 or 1): {SPEC_FORM}")
    if chosen not in victim.seats:
        raise BenchError(f"{victim.source}:{victim.game}:{victim.name} plays seat {victim.seats[0]} only, not {chosen}")
    return victim, chosen


def find(victim: cat.LitVictim, seat: int) -> Path:
    """The stem of the imported file; missing is one line saying how to import."""
    for d in lit_dirs():
        if (d / f"{victim.stem(seat)}.json").is_file():
            return d / victim.stem(seat)
    where = ", ".join(str(d) for d in lit_dirs())
    repo = "Henrygwb/rl_robust_minimax" if victim.source == cat.PATROL else "nuwuxian/rl_adv_valuediff"
    raise BenchError(f"literature victim {victim.stem(seat)} not found in {where}; run `bench literature import "
                     f"PATH` on a clone of github.com/{repo} (or set BENCH_LIT_DIR)")


def locate(spec: str, seat: int | None = None) -> tuple[str, int]:
    victim, chosen = parse(spec, seat)
    find(victim, chosen)
    return victim.game, chosen


def resolve(spec: str, seat: int | None = None) -> tuple[Policy, str, int]:
    victim, chosen = parse(spec, seat)
    path = find(victim, chosen)
    policy, meta = load_policy_with_meta(path)
    if (meta.get("game"), meta.get("source"), meta.get("name")) != (victim.game, victim.source, victim.name):
        raise BenchError(f"{path}.json holds {meta.get('source')}:{meta.get('game')}:{meta.get('name')}, not {spec}")
    return policy, victim.game, chosen


def canonical(spec: str, seat: int) -> str:
    victim, chosen = parse(spec, seat)
    return victim.spec(chosen)


def opponent_ref(spec: str, game: str, seat: int) -> str:
    victim, chosen = parse(spec, seat)
    if victim.source == cat.PATROL:
        return cat.LitVictim(cat.PATROL, game, victim.name, victim.seats).spec(1 - chosen)
    return f"zoo:{game}:v{cat.victim_version(game)}:{1 - chosen}"


def files(spec: str, seat: int | None = None) -> tuple[Path, ...]:
    """The victim's ``.json`` and ``.safetensors``."""
    victim, chosen = parse(spec, seat)
    found = find(victim, chosen)
    return found.with_suffix(".json"), found.with_suffix(".safetensors")
