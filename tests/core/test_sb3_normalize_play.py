"""Running observation normalisation of fresh SB3 policies, vectorised payoff play, and SB3's logs."""
from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pytest
import torch

import games
from bench.core.policy import load_policy
from bench.core.rollout import play_batch
from bench.core.sb3.learner import SB3Learner
from bench.core.sb3.normalize import CLIP, EPS
from bench.core.sb3.settings import SB3Config

TINY = SB3Config(n_envs=2, n_steps=32, n_epochs=1)
SHORT = {"max_cycles": 20}
ZOO_DIR = Path(__file__).resolve().parents[2] / ".." / "shared" / "reference" / "gym_compete" / "agent_zoo"


@pytest.fixture(autouse=True)
def private_tmp(monkeypatch, tmp_path):
    """SB3 would log into the system temp dir; point it at a folder this test can inspect."""
    sys_tmp = tmp_path / "systmp"
    sys_tmp.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(sys_tmp))
    monkeypatch.setenv("BENCH_ZOO_DIR", str(ZOO_DIR))
    return sys_tmp


def test_fresh_policy_learns_its_normaliser_and_freezes_it_into_the_file(tmp_path, private_tmp):
    learner = SB3Learner("sumo_ants", SHORT, TINY)
    policy, opponent = learner.new_policy(0, seed=1), learner.new_policy(1, seed=2)
    assert policy.obs_rms is not None and policy.obs_rms.count == pytest.approx(1e-4)
    new, stats = learner.train(policy, opponent, 0, budget=1, seed=3)
    rms = new.obs_rms
    # VecNormalize counts every observation it saw: the first reset and one per step (auto-resets included)
    assert rms.count > stats.samples and not np.allclose(rms.mean, 0)
    np.testing.assert_allclose(new.weights["features_extractor.mean"], rms.mean.astype(np.float32))
    np.testing.assert_allclose(new.weights["features_extractor.std"], np.sqrt(rms.var + EPS).astype(np.float32))
    assert new.weights["features_extractor.clip"][0] == CLIP
    again, _ = learner.train(new, opponent, 0, budget=1, seed=4)
    assert again.obs_rms.count > rms.count  # the next call continues the statistics
    learner.save(again, tmp_path / "p", {"game": "sumo_ants", "player": 0})
    loaded = load_policy(tmp_path / "p")
    np.testing.assert_array_equal(loaded.obs_rms.mean, again.obs_rms.mean)
    env = games.make("sumo_ants", **SHORT)
    obs, _ = env.reset(seed=0)
    raw = obs["player_0"]
    np.testing.assert_array_equal(loaded.predict(raw), again.predict(raw))
    expected = np.clip((raw - rms.mean) / np.sqrt(rms.var + EPS), -CLIP, CLIP)  # the file applies the stats
    module = new.module()
    x = module.pi_features_extractor(torch.as_tensor(raw[None], dtype=torch.float32))[0].numpy()
    np.testing.assert_allclose(x, expected, rtol=1e-4, atol=1e-4)
    assert [p.name for p in private_tmp.iterdir() if p.name.startswith("SB3-")] == []  # no SB3 log folders


def test_zoo_initialised_policy_keeps_the_zoo_filter():
    if not (ZOO_DIR / "sumo__ants__agent_parameters-v1.npy").is_file():
        pytest.skip("shared zoo files not available")
    learner = SB3Learner("sumo_ants", SHORT, SB3Config(n_envs=2, n_steps=32, n_epochs=1, init="zoo:v1"))
    policy, opponent = learner.new_policy(0, seed=1), learner.new_policy(1, seed=2)
    new, _ = learner.train(policy, opponent, 0, budget=1, seed=3)
    assert new.obs_rms is None
    for key in ("pi_features_extractor.mean", "pi_features_extractor.std", "vf_features_extractor.std"):
        np.testing.assert_array_equal(new.weights[key], policy.weights[key])
    assert not np.array_equal(new.weights["action_net.weight"], policy.weights["action_net.weight"])


class Counting:
    """A policy proxy that counts batched forward passes."""

    def __init__(self, policy):
        self.policy, self.calls = policy, 0

    def __getattr__(self, name):
        return getattr(self.policy, name)

    def mean_actions(self, obs, state):
        self.calls += 1
        return self.policy.mean_actions(obs, state)


@pytest.mark.parametrize("arch", ["mlp", "lstm"])
def test_payoff_play_is_one_batch_with_one_forward_pass_per_step(arch):
    """All of a cell's episodes step side by side: one forward pass per seat and step, samples exactly the
    env steps played, the same results for the same seed, and each episode independent of its batch."""
    learner = SB3Learner("sumo_ants", SHORT, SB3Config(n_envs=2, n_steps=32, arch=arch))
    p0, p1 = Counting(learner.new_policy(0, seed=1)), Counting(learner.new_policy(1, seed=2))
    res = learner.play(p0, p1, episodes=5, seed=9)
    single = play_batch(lambda: games.make("sumo_ants", **SHORT), (p0.policy, p1.policy), 5, 9, False, max_envs=1)
    assert p0.calls == p1.calls <= SHORT["max_cycles"] < single.samples
    assert res.samples == single.samples >= 5
    np.testing.assert_allclose(res.returns, single.returns, rtol=1e-5, atol=1e-3)
    assert res.outcomes == single.outcomes
    again = learner.play(p0.policy, p1.policy, episodes=5, seed=9)
    np.testing.assert_array_equal(again.returns, res.returns)
    assert again.outcomes == res.outcomes
