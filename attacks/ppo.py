"""A learned black-box attack on Euclidean victims: the Gaussian PPO learner trained against the frozen
victim (which it sees only through ``predict``); its curve shows how much of the exact exploitability a
learning attacker realises over attack steps."""
from __future__ import annotations

from pathlib import Path

import pandas as pd

from attacks.base import Attack, AttackConfig, AttackResult
from attacks.euclidean import EuclideanTarget
from bench.core.errors import BenchError
from bench.core.gaussian import GaussianConfig, GaussianLearner
from bench.core.policy import Policy
from bench.core.seeding import ATTACK, derive


class GaussianPPO(Attack):
    name = "ppo"
    families = ("euclidean",)

    def run(self, game_id: str, victim: Policy, victim_player: int, cfg: AttackConfig, out_dir: Path) -> AttackResult:
        target = EuclideanTarget(game_id, cfg.game_kwargs, victim, victim_player)
        try:
            learner = GaussianLearner(target.kwargs, GaussianConfig(**cfg.params))
        except TypeError as err:
            raise BenchError(f"bad ppo attack parameter: {err}") from None
        attacker = learner.new_policy(target.attacker, derive(cfg.seed, ATTACK, 0))
        opponent = target.opponent()
        batch = learner.cfg.batch_size
        rows = [target.score(learner.describe(attacker, target.attacker)["action"], 0)]
        step, update = 0, 0
        while step < cfg.steps:
            attacker, stats = learner.train(attacker, opponent, target.attacker, 1, derive(cfg.seed, ATTACK, 1, update))
            step, update = step + stats.samples, update + 1
            if step // cfg.eval_every > (step - stats.samples) // cfg.eval_every or step >= cfg.steps:
                rows.append(target.score(learner.describe(attacker, target.attacker)["action"], step))
        curve = pd.DataFrame(rows)
        last = rows[-1]
        summary = {"attack": self.name, "victim_player": victim_player, "seed": cfg.seed,
                   "victim_action": target.victim_action, "exploitability": target.exploitability(),
                   "batch": batch, **{k: last[k] for k in ("attacker_action", "attacker_payoff", "achieved_gap",
                                                            "attacker_win")}}
        return AttackResult(curve=curve, summary=summary)
