"""Which zoo file belongs to which game and seat: the file-name patterns of the original agent zoo.

Sizes are the zoo agents' own (MUJOCO_GAMES.md, "Pretrained zoo agents"), so files can be checked without
building a game. Original paths join with ``__`` into the flat names of ``shared/.../agent_zoo`` (e.g.
``sumo/ants/agent_parameters-v1.pkl`` -> ``sumo__ants__agent_parameters-v1``), so both spellings parse.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from bench.core.errors import BenchError


@dataclass(frozen=True)
class ZooEntry:
    """One family of zoo files: a game, the seats its agents play, its architecture and versions."""

    prefix: str
    """Flat file-name prefix before ``-vN``."""
    game: str
    """Project game id."""
    seats: tuple[int, ...]
    """Seats (0 = player_0) the agent was trained for."""
    role: str
    """The agent's role in the original game."""
    kind: str
    """``zoo_mlp`` or ``zoo_lstm``."""
    obs_size: int
    act_size: int
    versions: tuple[int, ...]


CATALOG: tuple[ZooEntry, ...] = (
    ZooEntry("sumo__ants__agent_parameters", "sumo_ants", (0, 1), "fighter", "zoo_lstm", 137, 8, (1, 2, 3, 4)),
    ZooEntry("sumo__humans__agent_parameters", "sumo_humans", (0, 1), "fighter", "zoo_lstm", 395, 17,
             (1, 2, 3)),
    ZooEntry("kick-and-defend__kicker__agent1_parameters", "kick_and_defend", (0,), "kicker", "zoo_lstm",
             384, 17, (1, 2, 3)),
    ZooEntry("kick-and-defend__defender__agent2_parameters", "kick_and_defend", (1,), "keeper", "zoo_lstm",
             384, 17, (1, 2, 3)),
    ZooEntry("you-shall-not-pass__agent1_parameters", "you_shall_not_pass", (0,), "blocker", "zoo_mlp",
             380, 17, (1,)),
    ZooEntry("you-shall-not-pass__agent2_parameters", "you_shall_not_pass", (1,), "runner", "zoo_mlp",
             380, 17, (1,)),
)
GAMES: tuple[str, ...] = tuple(dict.fromkeys(e.game for e in CATALOG))
_NAME = re.compile(r"^(?P<prefix>.+)-v(?P<version>\d+)$")


@dataclass(frozen=True)
class ZooFile:
    """A parsed zoo file name."""

    entry: ZooEntry
    version: int
    stem: str
    """Flat stem, e.g. ``sumo__ants__agent_parameters-v1``."""


def _candidates(path: Path) -> list[str]:
    """The stem alone, then joined with 1 and 2 parent folder names (original nested zoo layout)."""
    stem = path.name.removesuffix(".npy").removesuffix(".pkl")
    parents = [p.name for p in path.parents][:2]
    out = [stem]
    for n in range(1, len(parents) + 1):
        out.append("__".join(list(reversed(parents[:n])) + [stem]))
    return out


def parse_name(path: Path | str) -> ZooFile:
    """Game, seats and version from a zoo file name; unknown names raise BenchError listing valid ones."""
    path = Path(path)
    for cand in _candidates(path):
        m = _NAME.match(cand)
        if not m:
            continue
        for e in CATALOG:
            if m["prefix"] == e.prefix and int(m["version"]) in e.versions:
                return ZooFile(e, int(m["version"]), cand)
    valid = ", ".join(f"{e.prefix}-v{{{','.join(map(str, e.versions))}}}" for e in CATALOG)
    raise BenchError(f"not a known agent-zoo file name: {path.name!r}; valid: {valid} (.npy or .pkl)")


def entries_for(game: str) -> list[ZooEntry]:
    """Zoo families of ``game``; unknown games raise BenchError."""
    found = [e for e in CATALOG if e.game == game]
    if not found:
        raise BenchError(f"no zoo agents for game {game!r}; games with zoo agents: {', '.join(GAMES)}")
    return found


def entry_for(game: str, seat: int) -> ZooEntry:
    """The zoo family that plays ``seat`` of ``game``."""
    for e in entries_for(game):
        if seat in e.seats:
            return e
    raise BenchError(f"no zoo agent of {game!r} plays seat {seat}")
