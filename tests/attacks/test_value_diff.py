"""Guo et al.'s value-difference attack: its GAE is SB3's, its advantage is A_att - w A_vic of standardised
advantages, with w = 0 it trains exactly as Gleave et al.'s attack, and its victim critic learns the victim's
return (measured: explained variance 0.57-0.68 after 4 updates over seeds 0-2 against a motionless runner)."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from attacks.base import AttackConfig
from attacks.value_diff_ppo import combine_advantages, gae, standardised
from bench.core.policy import read_policy_files
from bench.jobs.attack import attack_job
from bench.jobs.targets import victim_ref
from tests.attacks.helpers import fake_run, tiny


@pytest.fixture()
def results(tmp_path, monkeypatch):
    monkeypatch.setenv("BENCH_RESULTS", str(tmp_path))
    return tmp_path


def test_gae_is_sb3s():
    import gymnasium
    import torch
    from stable_baselines3.common.buffers import RolloutBuffer

    rng = np.random.default_rng(0)
    steps, envs, gamma, lam = 7, 3, 0.97, 0.9
    rewards, values = rng.normal(size=(steps, envs)), rng.normal(size=(steps, envs))
    starts = rng.random((steps, envs)) < 0.3
    last_values, last_dones = rng.normal(size=envs), np.array([True, False, False])
    space = gymnasium.spaces.Box(-1, 1, (1,))
    buffer = RolloutBuffer(steps, space, space, n_envs=envs, gamma=gamma, gae_lambda=lam)
    for t in range(steps):
        buffer.add(np.zeros((envs, 1)), np.zeros((envs, 1)), rewards[t], starts[t], torch.as_tensor(values[t]),
                   torch.zeros(envs))
    buffer.compute_returns_and_advantage(torch.as_tensor(last_values), last_dones)
    adv, returns = gae(rewards, values, starts, last_values, last_dones, gamma, lam)
    np.testing.assert_allclose(adv, buffer.advantages, rtol=1e-5, atol=1e-5)
    np.testing.assert_allclose(returns, buffer.returns, rtol=1e-5, atol=1e-5)


def test_the_advantage_is_the_attackers_minus_the_victims():
    att, vic = np.array([1.0, 2.0, 3.0, 6.0]), np.array([0.0, 0.0, 10.0, 0.0])
    np.testing.assert_allclose(combine_advantages(att, vic, 0.0), standardised(att))
    combined = combine_advantages(att, vic, 1.0)
    np.testing.assert_allclose(combined, standardised(att) - standardised(vic))
    assert combined[2] < standardised(att)[2]  # a step good for the victim is worse for the attacker
    assert abs(standardised(vic).mean()) < 1e-12 and abs(standardised(vic).std() - 1) < 1e-6


def test_with_weight_zero_it_trains_as_gleaves_attack(results):
    """One PPO update each: the same policy up to float rounding (PPO re-standardises per minibatch, which
    the whole-rollout standardisation does not change beyond the 1e-8 in its std)."""
    run = fake_run(results)
    weights = []
    for attack, params in (("sb3_ppo", {}), ("value_diff", {"victim_weight": 0.0}), ("value_diff", {})):
        summary = attack_job(victim_ref(run.id, None, None, root=results), attack,
                             AttackConfig(**tiny(steps=256, episodes=2, **params)), results)
        tensors, _ = read_policy_files(run.path / "attacks" / summary["attack_id"] / "attacker")
        weights.append(tensors)
    gap = [max(float(np.abs(w[k] - weights[0][k]).max()) for k in weights[0]) for w in weights[1:]]
    print(f"\nmax weight difference to sb3_ppo after one update: w=0 {gap[0]:.2e}, w=1 {gap[1]:.2e}")
    assert gap[0] < 1e-4 and gap[1] > 10 * max(gap[0], 1e-6)


def test_the_victim_critic_learns_the_victims_return(results):
    run = fake_run(results)
    summary = attack_job(victim_ref(run.id, None, None, root=results), "value_diff",
                         AttackConfig(**tiny(steps=1024, episodes=2), seed=0), results)
    curve = pd.read_csv(run.path / "attacks" / summary["attack_id"] / "curve.csv")
    print(f"\nvictim critic explained variance per update: {list(curve.victim_value_ev.round(3))}")
    assert np.isnan(curve.victim_value_ev[0]) and curve.victim_value_ev.iloc[-1] > 0.4
