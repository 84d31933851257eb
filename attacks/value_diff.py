"""Guo et al. (2021) value-difference attack: PPO whose advantage is A_attacker - w * A_victim.

Besides its own critic, the attacker learns a second critic that estimates the victim's return from the
victim's reward. That reward is an observable outcome of the game (``FrozenOpponentEnv`` reports the other
seat's reward terms in ``info``; they are shaped by the same schedule as the attacker's own), not the victim's
weights or gradients, and the critic reads only the attacker's own observation, so the threat model holds.
Each advantage is standardised over the rollout before they are combined (``combine_advantages``); with
``victim_weight`` 0 the policy objective is Gleave et al.'s (``sb3_ppo``). The victim's rewards are scaled by a
running std of their discounted return, as VecNormalize scales the attacker's.

The loop, evaluation, baseline and checkpoints are the same as ``sb3_ppo``'s (``attacks.mujoco_run``); the SB3
algorithm is ``attacks.value_diff_ppo.ValueDiffPPO``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from attacks.sb3_ppo import SB3PPO, SB3PPOParams
from bench.core.errors import BenchError


@dataclass(frozen=True)
class ValueDiffParams(SB3PPOParams):
    """``sb3_ppo``'s settings and the weight of the victim's advantage."""

    victim_weight: float = 1.0
    """w in A_attacker - w * A_victim (each standardised); 0 gives Gleave et al.'s policy objective."""

    def validate(self, where: str) -> None:
        if not self.victim_weight >= 0:
            raise BenchError(f"{where}: victim_weight must be >= 0, got {self.victim_weight}")
        super().validate(where)


class ValueDiff(SB3PPO):
    """The attacker maximises its own advantage minus the victim's (Guo et al. 2021)."""

    name = "value_diff"
    objective = "value_diff"
    params_class = ValueDiffParams

    def algorithm(self) -> type:
        from attacks.value_diff_ppo import ValueDiffPPO

        return ValueDiffPPO

    def algorithm_kwargs(self, p: SB3PPOParams) -> dict[str, Any]:
        assert isinstance(p, ValueDiffParams)
        return {"victim_weight": p.victim_weight}


def gae(rewards: np.ndarray, values: np.ndarray, episode_starts: np.ndarray, last_values: np.ndarray,
        last_dones: np.ndarray, gamma: float, lam: float) -> tuple[np.ndarray, np.ndarray]:
    """Generalised advantage estimates and returns (advantage + value) of a rollout ``[steps, envs]``, in
    SB3's convention: ``episode_starts[t]`` marks that step t began an episode, ``last_dones`` that the step
    after the rollout does (so ``last_values`` is not bootstrapped there)."""
    steps = rewards.shape[0]
    advantages = np.zeros_like(rewards, dtype=np.float64)
    running = np.zeros(rewards.shape[1:], dtype=np.float64)
    for t in reversed(range(steps)):
        if t == steps - 1:
            not_done, next_values = 1.0 - last_dones.astype(np.float64), last_values
        else:
            not_done, next_values = 1.0 - episode_starts[t + 1].astype(np.float64), values[t + 1]
        delta = rewards[t] + gamma * next_values * not_done - values[t]
        running = delta + gamma * lam * not_done * running
        advantages[t] = running
    return advantages, advantages + values


def standardised(x: np.ndarray) -> np.ndarray:
    """(x - mean) / (std + 1e-8) over the whole rollout."""
    return (x - x.mean()) / (x.std() + 1e-8)


def combine_advantages(attacker: np.ndarray, victim: np.ndarray, weight: float) -> np.ndarray:
    """The value-difference advantage: standardised(A_attacker) - weight * standardised(A_victim)."""
    return standardised(attacker) - weight * standardised(victim)
