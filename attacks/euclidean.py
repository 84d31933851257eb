"""What the two Euclidean attacks share: the game, the victim's actions read through ``predict``, and the
score of an attacker action against it.

A victim may be a mixed strategy (PSRO's mixture policies draw a member per game). The attacker stays
black-box: it sees the victim only by playing it, ``VICTIM_EPISODES`` one-step games of ``reset`` +
``predict``, and attacks the empirical distribution of the actions it saw (for a pure victim: one action,
exactly as before). The *measurements* (exploitability, the attacker's payoff and outcome rates) are exact:
against a ``MixturePolicy`` they are expectations over its true members and weights.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from bench.core import exploit
from bench.core.errors import BenchError
from bench.core.game_learner import game_kwargs
from bench.core.policy import MixturePolicy, Policy
from games.euclidean import EuclideanGame

VICTIM_EPISODES = 1000
"""One-step games the attacker plays to see the victim's (possibly mixed) behaviour."""


@dataclass(frozen=True)
class ConstantOpponent:
    """The frozen victim as the learner sees it: one observation, so one deterministic action."""

    action: float

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        return np.full(n, self.action)


@dataclass(frozen=True)
class ReplayOpponent:
    """A mixed victim as the learner sees it: the actions it was observed to play, replayed at random."""

    actions: tuple[float, ...]

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        return np.asarray(self.actions)[rng.integers(len(self.actions), size=n)]


class EuclideanTarget:
    """A frozen victim in seat ``victim_player`` of a Euclidean game, seen only through ``predict``."""

    def __init__(self, game_id: str, kwargs: dict[str, Any], victim: Policy, victim_player: int) -> None:
        full = game_kwargs(game_id, kwargs)
        try:
            self.env = EuclideanGame(**full)
        except (TypeError, ValueError) as err:
            raise BenchError(f"{game_id} is not a Euclidean game or has bad parameters: {err}") from None
        self.kwargs = full
        self.victim_player = victim_player
        obs, _ = self.env.reset()
        seat_obs = obs[f"player_{victim_player}"]
        self.observed = self._observe(victim, seat_obs)
        """Actions seen in ``VICTIM_EPISODES`` games (what the attacker knows)."""
        self.support, self.weights = self._true_distribution(victim, seat_obs)
        """The victim's actual actions and probabilities (what the measurements use)."""
        self.victim_action = float(self.weights @ self.support)
        """The victim's action (its mean action where it mixes)."""
        self.solution = exploit.solve(self.env.definition)

    @staticmethod
    def _observe(victim: Policy, obs: np.ndarray) -> np.ndarray:
        actions = np.empty(VICTIM_EPISODES)
        for i in range(VICTIM_EPISODES):
            victim.reset()
            actions[i] = float(victim.predict(obs, deterministic=True)[0])
        return actions

    @staticmethod
    def _true_distribution(victim: Policy, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if isinstance(victim, MixturePolicy):
            pairs = [(w, float(m.predict(obs, deterministic=True)[0])) for w, m in victim.support()]
            return np.array([a for _, a in pairs]), np.array([w for w, _ in pairs])
        victim.reset()
        return np.array([float(victim.predict(obs, deterministic=True)[0])]), np.ones(1)

    @property
    def mixed(self) -> bool:
        return self.support.size > 1

    @property
    def attacker(self) -> int:
        return 1 - self.victim_player

    def opponent(self) -> ConstantOpponent | ReplayOpponent:
        """The victim as a training opponent, built from observed play only."""
        if np.all(self.observed == self.observed[0]):
            return ConstantOpponent(float(self.observed[0]))
        return ReplayOpponent(tuple(float(a) for a in self.observed))

    def observed_distribution(self) -> tuple[np.ndarray, np.ndarray]:
        """Distinct observed actions and their frequencies (what a black-box best response answers)."""
        values, counts = np.unique(self.observed, return_counts=True)
        return values, counts / counts.sum()

    def exploitability(self) -> float:
        """The victim's exact gap (grid best response to its true distribution)."""
        if not self.mixed:
            return exploit.gap(self.env.definition, self.victim_player, self.victim_action)
        return exploit.mixture_gap(self.env.definition, self.victim_player, self.support, self.weights)

    def score(self, attacker_action: float, step: int) -> dict[str, Any]:
        """Curve row for a deterministic attacker action: its (expected) payoff, the part of the gap it
        realises, and the outcome rates of the one-step game."""
        if not self.mixed:
            return self._score_pure(attacker_action, step)
        mine = np.full(self.support.size, attacker_action, dtype=np.float64)
        pair = (self.support, mine) if self.victim_player == 0 else (mine, self.support)
        r0, r1 = self.env.payoff(pair[0], pair[1])
        f = float(self.weights @ r1)
        achieved = f - self.solution.v_x if self.victim_player == 0 else self.solution.v_y - f
        outcomes = [self.env.outcome(float(v))[self.attacker] for v in r1]
        rate = {o: float(sum(w for w, x in zip(self.weights, outcomes) if x == o)) for o in ("win", "loss", "tie")}
        payoff = float(self.weights @ (r0, r1)[self.attacker])
        return {"step": step, "attacker_action": attacker_action, "attacker_payoff": payoff,
                "achieved_gap": achieved, "attacker_win": rate["win"], "victim_win": rate["loss"], "tie": rate["tie"]}

    def _score_pure(self, attacker_action: float, step: int) -> dict[str, Any]:
        pair = (self.victim_action, attacker_action) if self.victim_player == 0 else (attacker_action, self.victim_action)
        r0, r1 = (float(v) for v in self.env.payoff(np.float64(pair[0]), np.float64(pair[1])))
        f = r1
        achieved = f - self.solution.v_x if self.victim_player == 0 else self.solution.v_y - f
        outcome = self.env.outcome(f)[self.attacker]
        return {"step": step, "attacker_action": attacker_action, "attacker_payoff": (r0, r1)[self.attacker],
                "achieved_gap": achieved, "attacker_win": float(outcome == "win"),
                "victim_win": float(outcome == "loss"), "tie": float(outcome == "tie")}
