"""The Gaussian learner's closed-form maths against torch autograd, and its policy files."""
import math

import numpy as np
import pytest
import torch

from bench.core.errors import BenchError
from bench.core.gaussian import (GaussianConfig, GaussianLearner, GaussianPolicy, adam_step, log_prob,
                                 ppo_gradient)
from bench.core.policy import load_policy, read_policy_files


def torch_ppo_grad(actions, logp_old, adv, mean, log_std, clip):
    m = torch.tensor(mean, dtype=torch.float64, requires_grad=True)
    s = torch.tensor(log_std, dtype=torch.float64, requires_grad=True)
    dist = torch.distributions.Normal(m, s.exp())
    a = torch.tensor(actions)
    ratio = (dist.log_prob(a) - torch.tensor(logp_old)).exp()
    adv_t = torch.tensor(adv)
    loss = -torch.min(ratio * adv_t, ratio.clamp(1 - clip, 1 + clip) * adv_t).mean()
    loss.backward()
    return m.grad.item(), s.grad.item()


def test_log_prob_matches_torch():
    a = np.linspace(-3, 3, 7)
    ref = torch.distributions.Normal(0.5, math.exp(-0.3)).log_prob(torch.tensor(a)).numpy()
    assert np.allclose(log_prob(a, 0.5, -0.3), ref)


@pytest.mark.parametrize("shift", [0.0, 0.3, -0.4])
def test_ppo_gradient_matches_autograd(shift):
    rng = np.random.default_rng(0)
    actions = rng.normal(0.2, 1.0, 500)
    logp_old = log_prob(actions, 0.2, 0.0)
    adv = rng.normal(size=500)
    ours = ppo_gradient(actions, logp_old, adv, 0.2 + shift, shift / 2, 0.2)
    assert ours == pytest.approx(torch_ppo_grad(actions, logp_old, adv, 0.2 + shift, shift / 2, 0.2), rel=1e-9)


def test_adam_matches_torch():
    p = torch.tensor([0.5, -0.1], dtype=torch.float64, requires_grad=True)
    opt = torch.optim.Adam([p], lr=1e-2)
    ours, state = np.array([0.5, -0.1]), np.zeros(5)
    for g in ([1.0, -2.0], [0.5, 0.1], [-3.0, 1.0]):
        opt.zero_grad()
        p.grad = torch.tensor(g, dtype=torch.float64)
        opt.step()
        ours = adam_step(ours, np.array(g), state, np.array([1e-2, 1e-2]))
    assert np.allclose(ours, p.detach().numpy())


def test_training_moves_towards_the_best_response():
    learner = GaussianLearner({"game": 1}, GaussianConfig(n_steps=128, lr=1e-2))
    policy, opponent = GaussianPolicy(-1.0, 0.0), GaussianPolicy(0.0, -5.0)
    for i in range(30):
        policy, stats = learner.train(policy, opponent, 0, 2, seed=i)
    # against y = 0, player 0 minimises x^2 - 2x: best response x = 1
    assert abs(policy.mean - 1.0) < 0.2
    assert stats.samples == 2 * 8 * 128


def test_invalid_config():
    with pytest.raises(BenchError):
        GaussianConfig(lr=-1)
    with pytest.raises(BenchError):
        GaussianConfig(n_steps=10, minibatches=3)


def test_policy_file_round_trip_and_corruption(tmp_path):
    learner = GaussianLearner({"game": 2}, GaussianConfig())
    policy = learner.new_policy(1, seed=3)
    learner.save(policy, tmp_path / "p", {"game": "euclidean_2", "player": 1})
    tensors, meta = read_policy_files(tmp_path / "p")
    assert set(tensors) == {"mean", "log_std"} and tensors["mean"].shape == (1,)
    assert meta["kind"] == "gaussian" and len(meta["sha256"]) == 64
    loaded = load_policy(tmp_path / "p")
    assert loaded.predict(np.zeros(1))[0] == pytest.approx(policy.mean, rel=1e-6)
    blob = bytearray((tmp_path / "p.safetensors").read_bytes())
    blob[-1] ^= 0xFF
    (tmp_path / "p.safetensors").write_bytes(bytes(blob))
    with pytest.raises(BenchError, match="sha256"):
        load_policy(tmp_path / "p")
    (tmp_path / "p.json").write_text("{not json")
    with pytest.raises(BenchError, match="corrupt"):
        load_policy(tmp_path / "p")
    with pytest.raises(BenchError, match="missing"):
        load_policy(tmp_path / "absent")
