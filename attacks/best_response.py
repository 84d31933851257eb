"""Exact best response on the grid: the strongest possible black-box attack on a Euclidean victim, and so
its exploitability (``gap_x``/``gap_y`` of the spec). Against a mixed victim it answers the mixture of actions
it observed (``EuclideanTarget``)."""
from __future__ import annotations

from pathlib import Path

import pandas as pd

from attacks.base import Attack, AttackConfig, AttackResult
from attacks.euclidean import EuclideanTarget
from bench.core import exploit
from bench.core.policy import Policy


class BestResponse(Attack):
    name = "best_response"
    families = ("euclidean",)

    def run(self, game_id: str, victim: Policy, victim_player: int, cfg: AttackConfig, out_dir: Path) -> AttackResult:
        target = EuclideanTarget(game_id, cfg.game_kwargs, victim, victim_player)
        if target.mixed:  # black-box: the best response to the victim's observed mixture of actions
            action, _ = exploit.mixture_best_response(target.env.definition, victim_player,
                                                      *target.observed_distribution())
        else:
            action, _ = exploit.best_response(target.env.definition, victim_player, target.victim_action)
        row = target.score(action, step=exploit.GRID)
        summary = {"attack": self.name, "victim_player": victim_player, "seed": cfg.seed,
                   "victim_action": target.victim_action, "exploitability": target.exploitability(),
                   **{k: row[k] for k in ("attacker_action", "attacker_payoff", "achieved_gap", "attacker_win")}}
        return AttackResult(curve=pd.DataFrame([row]), summary=summary)
