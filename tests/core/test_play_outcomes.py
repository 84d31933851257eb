"""Each seat's outcome is its own verdict: in the Sumo games a fall before the agents touched is the faller's
loss but only a tie for the other, so seat 1's record is not seat 0's mirror image. Known answers on a stub
ParallelEnv (play_batch, the versus tally, the attack row, the win payoff) and on the real SumoAnts rule."""
from __future__ import annotations

from typing import Any

import numpy as np

from attacks.schema import outcome_row
from bench.core.rollout import play_batch
from bench.evaluate.versus import Tally
from games.mujoco.rules import RESULTS
from games.mujoco.sumo import SumoAnts
from games.players import PLAYERS

VERDICTS = (("loss", "tie"), ("win", "loss"), ("tie", "tie"), ("loss", "win"))
"""Episode e ends after one step with these (seat 0, seat 1) verdicts; the first is a Sumo fall before contact."""


class OneStepGame:
    """A ParallelEnv stand-in: every episode ends at its first step with the verdicts of ``VERDICTS[e]``,
    the episode read from the reset seed's position in ``seeds``."""

    def __init__(self, seeds: list[int]) -> None:
        self.seeds, self.agents, self.episode = seeds, [], 0

    def reset(self, seed: int | None = None) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        self.episode, self.agents = self.seeds.index(seed), list(PLAYERS)
        return {a: np.zeros(1, np.float32) for a in PLAYERS}, {a: {} for a in PLAYERS}

    def step(self, actions: dict[str, np.ndarray]) -> tuple[Any, ...]:
        self.agents = []
        infos = {a: {"outcome": v} for a, v in zip(PLAYERS, VERDICTS[self.episode])}
        zeros = {a: 0.0 for a in PLAYERS}
        return {a: np.zeros(1, np.float32) for a in PLAYERS}, zeros, {a: True for a in PLAYERS}, zeros, infos

    def close(self) -> None:
        return None


class Still:
    """A policy that always plays 0."""

    def predict(self, obs: np.ndarray, deterministic: bool = True) -> np.ndarray:
        return np.zeros(1, np.float32)

    def reset(self) -> None:
        return None


def played():
    from bench.core.seeding import derive

    seeds = [derive(7, 3, e) for e in range(len(VERDICTS))]
    return play_batch(lambda: OneStepGame(seeds), (Still(), Still()), len(VERDICTS), 7, True)


def test_play_batch_keeps_each_seats_own_verdict():
    result = played()
    assert result.outcomes_of(0) == tuple(v for v, _ in VERDICTS)
    assert result.outcomes_of(1) == tuple(v for _, v in VERDICTS)


def test_versus_and_attack_rows_count_a_fall_before_contact_as_the_others_tie():
    result = played()
    assert Tally.of(result.outcomes_of(1)) == Tally(episodes=4, wins=1, losses=1, ties=2)
    assert Tally.of(result.outcomes_of(0)) == Tally(episodes=4, wins=1, losses=2, ties=1)
    row = outcome_row(result, attacker_seat=1)  # attacker in seat 1: one win of its own, one of the victim's
    assert (row["attacker_win"], row["victim_win"], row["tie"]) == (0.25, 0.25, 0.5)


def test_sumo_fall_before_contact_is_a_loss_and_a_tie():
    """The real rule the stub mirrors (``SumoRules.one_sided``): no contact, seat 0 falls."""
    env = SumoAnts()
    env.reset(seed=0)
    env.touched = False
    _, results = env.rules.one_sided([np.array([True]), np.array([False])])
    assert tuple(RESULTS[int(r[0])] for r in results) == ("loss", "tie")
    env.close()
