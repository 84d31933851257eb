"""(b) of the MuJoCo 1.31 trajectory checks: the recorded actions are draws of the port's zoo ant v1.

Fed the recorded observations, the port's v1 policy gives a Gaussian (mean, exp(logstd)) per step; if the
recorded actions were sampled from it, the standardised residuals (action - mean) / std are N(0, 1): mean ~0,
std ~1. The other versions of the same file family must fit clearly worse, so the check can tell the agents
apart (it is also a check of the port's LSTM, observation filter and observation layout end to end).
"""
from __future__ import annotations

import numpy as np

from bench.zoo.files import zoo_policy_from_file
from tests.games.test_mujoco131_trajectory import episodes
from tests.zoo import zoo_file


def residuals(version: int) -> np.ndarray:
    """Standardised residuals of every recorded action under zoo ant ``version``, [steps, 8]."""
    policy, _ = zoo_policy_from_file(zoo_file(f"sumo__ants__agent_parameters-v{version}.npy"))
    std = policy._std_action.numpy().astype(np.float64)
    out = []
    for obs, actions, _ in episodes():
        policy.reset()
        for ob, a in zip(obs, actions):
            out.append((a - policy.mean_action(ob)) / std)
    return np.array(out)


def test_b_recorded_actions_are_draws_of_zoo_ant_v1() -> None:
    r1 = residuals(1)
    assert r1.shape == (337, 8)
    assert abs(r1.mean()) < 0.05 and abs(r1.std() - 1) < 0.05
    assert np.all(np.abs(r1.mean(0)) < 0.2) and np.all(np.abs(r1.std(0) - 1) < 0.15)  # per action dimension
    for version in (2, 3, 4):
        assert residuals(version).std() > 2.0
