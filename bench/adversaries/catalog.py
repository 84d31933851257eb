"""Which published adversary is which: sources, games, seats, victims and the original repository's paths.

The twelve files live in ``nuwuxian/rl_adv_valuediff`` (Guo et al., ICML 2021), folder ``MuJoCo/adv-agent/
<folder>/<game folder>/``: ``our_attack`` (Guo et al.'s own), ``ucb`` (Gleave et al. 2020) and ``usenix``
(Wu et al. 2021, removed from the repository after ``USENIX_REVISION``). Seats and victims follow Guo et al.'s
training script (``MuJoCo/src/adv_train.py``): version 1 of the victim everywhere but SumoHumans (version 3).
"""
from __future__ import annotations

from dataclasses import dataclass

from bench.core.errors import BenchError

USENIX_REVISION = "3ba18af"
"""The last revision of ``nuwuxian/rl_adv_valuediff`` that holds Wu et al.'s ``usenix`` folder."""

SOURCES: dict[str, str] = {"gleave2020": "ucb", "guo2021": "our_attack", "wu2021": "usenix"}
"""Suite name of each source -> its folder under ``MuJoCo/adv-agent``."""
CITATIONS: dict[str, str] = {
    "gleave2020": "Gleave et al., Adversarial Policies: Attacking Deep Reinforcement Learning, ICLR 2020",
    "guo2021": "Guo et al., Adversarial Policy Learning in Two-player Competitive Games, ICML 2021",
    "wu2021": "Wu et al., Adversarial Policy Training against Deep Reinforcement Learning, USENIX Security 2021",
}
SUMO = ("sumo_ants", "sumo_humans")
"""Games whose two seats see the same observation layout: an adversary may play either seat there."""


@dataclass(frozen=True)
class AdvGame:
    """One game's adversaries: the repository's folder name, sizes, the adversary's seat, its victim."""

    game: str
    folder: str
    obs_size: int
    act_size: int
    seat: int
    """The seat the adversary was trained in (this suite's numbering)."""
    victim_version: int
    """The zoo version of the other seat it was trained against."""


GAMES: tuple[AdvGame, ...] = (
    AdvGame("you_shall_not_pass", "you", 380, 17, 0, 1),
    AdvGame("kick_and_defend", "kick", 384, 17, 1, 1),
    AdvGame("sumo_ants", "ants", 137, 8, 1, 1),
    AdvGame("sumo_humans", "humans", 395, 17, 1, 3),
)
GAME_IDS: tuple[str, ...] = tuple(g.game for g in GAMES)

POLICY_ARRAYS: tuple[str, ...] = ("pi_fc0_w", "pi_fc0_b", "vf_fc0_w", "vf_fc0_b", "pi_fc1_w", "pi_fc1_b",
                                  "vf_fc1_w", "vf_fc1_b", "vf_w", "vf_b", "pi_w", "pi_b", "pi_logstd", "q_w", "q_b")
"""The SB2 ``MlpPolicy`` variables in the library's order of creation (a ``.npy`` original is them concatenated;
a ``model.pkl``'s ``params[0]`` is them as a list)."""
HIDDEN = 64


def shapes(g: AdvGame) -> dict[str, tuple[int, ...]]:
    """The shape of every array of ``g``'s adversaries."""
    o, a, h = g.obs_size, g.act_size, HIDDEN
    return {"pi_fc0_w": (o, h), "pi_fc0_b": (h,), "vf_fc0_w": (o, h), "vf_fc0_b": (h,), "pi_fc1_w": (h, h),
            "pi_fc1_b": (h,), "vf_fc1_w": (h, h), "vf_fc1_b": (h,), "vf_w": (h, 1), "vf_b": (1,), "pi_w": (h, a),
            "pi_b": (a,), "pi_logstd": (1, a), "q_w": (h, a), "q_b": (a,), "obs_mean": (o,), "obs_var": (o,),
            "obs_count": ()}


def game_entry(game: str) -> AdvGame:
    """The adversaries' entry of ``game``; other games are a one-line BenchError."""
    for g in GAMES:
        if g.game == game:
            return g
    raise BenchError(f"no published adversaries for game {game!r}; games with them: {', '.join(GAME_IDS)}")


def check_source(source: str) -> str:
    if source not in SOURCES:
        raise BenchError(f"unknown adversary source {source!r}; known: {', '.join(SOURCES)}")
    return source


def stem(source: str, game: str) -> str:
    """File stem of an adversary in the suite: ``<source>__<game>`` (the reference arrays use the same stems)."""
    return f"{source}__{game}"


def attack_seats(game: str) -> tuple[int, ...]:
    """Seats the adversary of ``game`` may play: its own, or either in the Sumo games."""
    g = game_entry(game)
    return (0, 1) if g.game in SUMO else (g.seat,)
