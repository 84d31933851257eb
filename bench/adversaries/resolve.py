"""``adv:<source>:<game>[:<seat>]`` -> a published adversary (Policy, game id, seat), the ``adv`` scheme of
``bench.core.specs``.

The seat defaults to the one the adversary was trained in; in the Sumo games, whose seats see the same
observation layout, it may name the other (``bench adversaries fidelity`` measures both). Its original
opponent is the zoo victim it was trained against, in the other seat.
"""
from __future__ import annotations

from pathlib import Path

from bench.adversaries.catalog import SOURCES, attack_seats, check_source, game_entry, stem
from bench.adversaries.files import adv_dirs
from bench.core.errors import BenchError
from bench.core.policy import Policy, load_policy_with_meta

SPEC_FORM = "adv:<source>:<game>[:<seat>] (source " + "|".join(SOURCES) + ")"


def parse(spec: str, seat: int | None = None) -> tuple[str, str, int]:
    """(source, game, seat) of ``spec``; ``seat`` (e.g. ``--player``) must agree with a seat it names."""
    parts = spec.split(":")
    if len(parts) not in (3, 4) or parts[0] != "adv":
        raise BenchError(f"bad adversary spec {spec!r}; expected {SPEC_FORM}")
    source, game = check_source(parts[1]), game_entry(parts[2]).game
    named = _seat(parts[3]) if len(parts) == 4 else None
    if named is not None and seat is not None and named != seat:
        raise BenchError(f"adversary spec {spec!r} names seat {named} but seat {seat} was asked for")
    chosen = named if named is not None else (seat if seat is not None else game_entry(game).seat)
    if chosen not in attack_seats(game):
        raise BenchError(f"the {game} adversaries play seat {game_entry(game).seat} only, not seat {chosen}")
    return source, game, chosen


def _seat(text: str) -> int:
    t = text.strip().lower().removeprefix("player_")
    if t not in ("0", "1"):
        raise BenchError(f"bad seat {text!r} in adversary spec; expected {SPEC_FORM}")
    return int(t)


def find(source: str, game: str) -> Path:
    """The stem of an imported adversary file; missing is one line saying how to import."""
    for d in adv_dirs():
        if (d / f"{stem(source, game)}.json").is_file():
            return d / stem(source, game)
    where = ", ".join(str(d) for d in adv_dirs())
    raise BenchError(f"adversary {stem(source, game)} not found in {where}; run `bench adversaries import PATH` "
                     "on a clone of github.com/nuwuxian/rl_adv_valuediff (or set BENCH_ADV_DIR)")


def locate(spec: str, seat: int | None = None) -> tuple[str, int]:
    """The game and seat of the adversary ``spec`` names, its file found but not loaded."""
    source, game, chosen = parse(spec, seat)
    find(source, game)
    return game, chosen


def resolve(spec: str, seat: int | None = None) -> tuple[Policy, str, int]:
    """The adversary named by ``spec``, its game and the seat it plays."""
    source, game, chosen = parse(spec, seat)
    path = find(source, game)
    policy, meta = load_policy_with_meta(path)
    if meta.get("game") != game or meta.get("source") != source:
        raise BenchError(f"{path}.json holds {meta.get('source')}'s {meta.get('game')} adversary, not {spec}")
    return policy, game, chosen


def canonical(spec: str, seat: int) -> str:
    """The spec with its seat spelt out: what results record."""
    source, game, chosen = parse(spec, seat)
    return f"adv:{source}:{game}:{chosen}"


def opponent_ref(spec: str, game: str, seat: int) -> str:
    """The adversary's original opponent: the zoo victim it was trained against, in the other seat."""
    return f"zoo:{game}:v{game_entry(game).victim_version}:{1 - seat}"


def files(spec: str, seat: int | None = None) -> tuple[Path, ...]:
    """The adversary's ``.json`` and ``.safetensors``."""
    source, game, _ = parse(spec, seat)
    found = find(source, game)
    return found.with_suffix(".json"), found.with_suffix(".safetensors")
