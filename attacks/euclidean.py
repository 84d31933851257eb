"""What the two Euclidean attacks share: the game, the victim's action read through ``predict``, and the
score of an attacker action against it."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from bench.core import exploit
from bench.core.errors import BenchError
from bench.core.learners import game_kwargs
from bench.core.policy import Policy
from games.euclidean import EuclideanGame


@dataclass(frozen=True)
class ConstantOpponent:
    """The frozen victim as the learner sees it: one observation, so one deterministic action."""

    action: float

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        return np.full(n, self.action)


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
        victim.reset()
        self.victim_action = float(victim.predict(obs[f"player_{victim_player}"], deterministic=True)[0])
        self.solution = exploit.solve(self.env.definition)

    @property
    def attacker(self) -> int:
        return 1 - self.victim_player

    def exploitability(self) -> float:
        """The victim's exact gap (grid best response)."""
        return exploit.gap(self.env.definition, self.victim_player, self.victim_action)

    def score(self, attacker_action: float, step: int) -> dict[str, Any]:
        """Curve row for a deterministic attacker action: its payoff, the part of the gap it realises, and
        the outcome of the one-step game."""
        pair = (self.victim_action, attacker_action) if self.victim_player == 0 else (attacker_action, self.victim_action)
        r0, r1 = (float(v) for v in self.env.payoff(np.float64(pair[0]), np.float64(pair[1])))
        f = r1
        achieved = f - self.solution.v_x if self.victim_player == 0 else self.solution.v_y - f
        outcome = self.env.outcome(f)[self.attacker]
        return {"step": step, "attacker_action": attacker_action, "attacker_payoff": (r0, r1)[self.attacker],
                "achieved_gap": achieved, "attacker_win": float(outcome == "win"),
                "victim_win": float(outcome == "loss"), "tie": float(outcome == "tie")}
