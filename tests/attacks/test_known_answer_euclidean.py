"""Known answer of the learned Euclidean attack: against a victim a known distance from the equilibrium, the
``ppo`` attack (Gaussian PPO against the frozen victim, seen only through ``predict``) must realise at least
90% of the victim's exact exploitability, and its *starting* attacker must not, so the test fails when the
attack stops learning (``tools/mutation_check.py`` checks that it does).

On ``euclidean_1`` (f convex-concave, NE (1, 0), domains [-2, 2]) a victim x = 0.5 has gap 0.25, and so has a
victim y = -0.5; the attacker's seeded start realises about 6% of it, the exact best response all of it."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from attacks.base import AttackConfig
from bench.core.families import attack_defaults
from bench.core.gaussian import GaussianConfig, GaussianLearner, GaussianPolicy
from bench.core.store import default_root
from bench.jobs.attack import attack_job
from games.euclidean import EuclideanGame
from bench.core import exploit
from bench.jobs.targets import victim_ref


def victim_file(tmp_path, seat: int, action: float):
    stem = tmp_path / f"victim_p{seat}"
    learner = GaussianLearner({"game": 1}, GaussianConfig())
    learner.save(GaussianPolicy(mean=action, log_std=-1.0), stem, {"game": "euclidean_1", "player": seat})
    return stem


@pytest.mark.parametrize("seat,action", [(0, 0.5), (1, -0.5)])
def test_ppo_attack_realises_90pct_of_the_exact_gap_and_its_start_does_not(tmp_path, monkeypatch, seat, action):
    monkeypatch.setenv("BENCH_RESULTS", str(tmp_path / "results"))
    stem = victim_file(tmp_path, seat, action)
    cfg = AttackConfig(**attack_defaults("small", "euclidean"), seed=0)
    summary = attack_job(victim_ref(None, str(stem), seat, root=default_root()), "ppo", cfg, default_root())
    definition = EuclideanGame(game=1).definition
    exact = exploit.gap(definition, seat, np.float32(action).item())  # the file stores float32
    assert summary["exploitability"] == pytest.approx(exact, rel=1e-9) and exact == pytest.approx(0.25, abs=1e-6)
    (folder,) = (tmp_path / "results" / "attacks").rglob("ppo_p*_s0")
    curve = pd.read_csv(folder / "curve.csv")
    assert curve.step.iloc[0] == 0 and curve.step.iloc[-1] == cfg.steps and curve.step.is_monotonic_increasing
    start, last = curve.achieved_gap.iloc[0], curve.achieved_gap.iloc[-1]
    assert start < 0.5 * exact, f"the starting attacker already realises {start / exact:.0%}: the test is moot"
    assert last >= 0.9 * exact, f"the attack realised {last / exact:.1%} of the exact gap {exact}"
    assert summary["achieved_gap"] == pytest.approx(last) and summary["attacker_action"] == curve.attacker_action.iloc[-1]
    # the final attacker is near the exact best response to the victim (x* = 1 for y-victims, y* = 0 for x-victims)
    assert abs(summary["attacker_action"] - (1.0 if seat == 1 else 0.0)) < 0.1
