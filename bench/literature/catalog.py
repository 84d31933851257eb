"""Which literature victim is which: the two repositories' folders, games, methods, seats and file names.

PATROL's folders are ``<method>/<Game>-v0/[party_<p>/]<run>/`` (``model`` + ``obs_rms``): ``party_p`` is seat p
(gym-compete's agent order, which is this suite's: in YouShallNotPass agent 0 is the blocker); a self-play run
with no party folder is one policy trained in both seats. The retrained victims' folders are
``<attack folder>/<Game>/<timestamp>-<seed>/<Game>[Humans]-v0.{npy,pkl}``; the victim is the zoo agent that the
attack's adversary was trained against (``bench.adversaries.catalog``: its version and the other seat).
"""
from __future__ import annotations

from dataclasses import dataclass

from bench.adversaries.catalog import game_entry
from bench.core.errors import BenchError

PATROL = "patrol2023"
RETRAINED = "retrained"
SOURCES = (PATROL, RETRAINED)
PATROL_DIR = ("MuJoCo", "victim-agents")
RETRAINED_DIR = ("MuJoCo", "retrained-victim")
PATROL_FOLDERS = {"you_shall_not_pass": "YouShallNotPassHumans-v0", "sumo_ants": "SumoAnts-v0",
                  "sumo_humans": "SumoHumans-v0"}
"""Game id -> PATROL's game folder (there is no KickAndDefend victim)."""
RETRAINED_FOLDERS = {"kick_and_defend": "KickAndDefend", "sumo_ants": "SumoAnts", "sumo_humans": "SumoHumans",
                     "you_shall_not_pass": "YouShallNotPass"}
ATTACK_FOLDERS = {"guo2021": "our_attack", "gleave2020": "ucb"}
"""Adversary source (``adv:`` names) -> the folder of victims retrained against it."""
SEEDS = (0, 1, 2)
SELFPLAY_RUNS = {"selfplay": "lr_1e-4", "selfplay-lr5e-3": "lr_5e-3"}
"""Self-play method names -> the learning-rate prefix of their run folder; ``selfplay`` is the run with
PATROL's own learning rate (1e-4), the only one outside SumoAnts."""


@dataclass(frozen=True)
class LitVictim:
    """One importable victim: where it comes from and which seats it plays."""

    source: str
    game: str
    name: str
    """PATROL: the method (``minimax``, ``selfplay``, ``selfplay-lr5e-3``); retrained: ``<adversary>:<seed>``."""
    seats: tuple[int, ...]

    def stem(self, seat: int) -> str:
        """File stem: PATROL's seats are separate policies (one file each) unless the run is shared."""
        base = f"{self.source}__{self.game}__{self.name.replace(':', '__')}"
        return f"{base}__p{seat}" if self.source == PATROL and not self.shared() else base

    def shared(self) -> bool:
        """One policy for both seats (PATROL's Sumo self-play runs)."""
        return self.source == PATROL and self.name.startswith("selfplay") and self.game != "you_shall_not_pass"

    def spec(self, seat: int) -> str:
        return f"lit:{self.source}:{self.game}:{self.name}:{seat}"


def patrol_victims() -> list[LitVictim]:
    out = []
    for game in PATROL_FOLDERS:
        methods = ["minimax", "selfplay"] + (["selfplay-lr5e-3"] if game == "sumo_ants" else [])
        out += [LitVictim(PATROL, game, m, (0, 1)) for m in methods]
    return out


def retrained_victims() -> list[LitVictim]:
    return [LitVictim(RETRAINED, game, f"{adv}:{seed}", (victim_seat(game),))
            for game in RETRAINED_FOLDERS for adv in ATTACK_FOLDERS for seed in SEEDS]


def victim_seat(game: str) -> int:
    """The seat of a retrained victim: the one its adversary attacked."""
    return 1 - game_entry(game).seat


def victim_version(game: str) -> int:
    """The zoo version a retrained victim started from (the adversaries' trained-against victim)."""
    return game_entry(game).victim_version


def victims() -> list[LitVictim]:
    return patrol_victims() + retrained_victims()


def find_victim(source: str, game: str, name: str) -> LitVictim:
    """The catalog entry, or a one-line BenchError listing what exists."""
    for v in victims():
        if (v.source, v.game, v.name) == (source, game, name):
            return v
    known = sorted({f"{v.source}:{v.game}:{v.name}" for v in victims() if v.source == source}) or list(SOURCES)
    raise BenchError(f"no literature victim {source}:{game}:{name}; known: {', '.join(known)}")
