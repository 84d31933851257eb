"""The SB3 policies' module-free inference path (``mean_actions`` on the actor's weights) against the SB3 module,
batch by batch and through the recurrent state, as rows restart episodes and leave the batch. The MLP gives the
module's floats exactly. The LSTM runs in numpy as an explicit cell instead of the module's oneDNN LSTM, for
speed, so its floats differ in the last bits and the two float32 runs drift apart through the carried state:
over ``STEPS`` steps the means stay within ``MEANS_ATOL`` (about 1.5e-6 seen over seeds) and the state within
``STATE_ATOL`` (c, an unbounded running sum, about 6e-6); the module itself is about 1e-6 from a float64 LSTM
after as many steps."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch

from bench.core.sb3.learner import SB3Learner
from bench.core.sb3.settings import SB3Config

ZOO_DIR = Path(__file__).resolve().parents[2] / ".." / "shared" / "reference" / "gym_compete" / "agent_zoo"
ZOO_FILE = "sumo__ants__agent_parameters-v1.npy"
MEANS_ATOL, STATE_ATOL = 5e-6, 2e-5
STEPS = 60
RESTART, LEAVE = 20, 40
"""Steps at which row 2 starts a new episode (state back to zeros) and row 1's episode ends (the batch
shrinks, the other rows keep their state)."""


def module_mean_actions(policy, obs, state):
    """The actor run through the SB3 module, as SB3 runs it to act (eval mode, no grad); state (h, c) is
    nn.LSTM's [1, N, 128]."""
    module = policy.module()
    with torch.no_grad():
        x = torch.as_tensor(np.asarray(obs, np.float32))
        if state is None:
            latent = module.mlp_extractor.forward_actor(module.extract_features(x, module.pi_features_extractor))
            return module.action_net(latent).numpy(), None
        out, state = module.lstm_actor(module.pi_features_extractor(x).unsqueeze(0), state)
        return module.action_net(module.mlp_extractor.forward_actor(out[0])).numpy(), state


@pytest.mark.parametrize("arch,init", [("mlp", None), ("lstm", None), ("lstm", "zoo:v1")])
def test_mean_actions_match_the_module(monkeypatch, arch, init):
    if init is not None:
        if not (ZOO_DIR / ZOO_FILE).is_file():
            pytest.skip("shared zoo file for sumo_ants not available")
        monkeypatch.setenv("BENCH_ZOO_DIR", str(ZOO_DIR))
    learner = SB3Learner("sumo_ants", {"max_cycles": 20}, SB3Config(arch=arch, init=init))
    policy = learner.new_policy(0, seed=3)
    rng = np.random.default_rng(0)
    ours = policy.initial_state(5)
    theirs = None if ours is None else tuple(torch.zeros(1, 5, policy.hidden) for _ in ours)
    assert torch.is_grad_enabled()  # the default mode: the path must not depend on it
    worst_means = worst_state = 0.0
    for t in range(STEPS):
        if t == RESTART and ours is not None:
            ours = policy.reset_rows(ours, np.array([2]))
            for part in theirs:
                part[:, 2] = 0.0
        if t == LEAVE:
            keep = np.array([0, 2, 3, 4])
            ours = policy.select_rows(ours, keep)
            theirs = None if theirs is None else tuple(s[:, keep] for s in theirs)
        obs = rng.normal(scale=3.0, size=(4 if t >= LEAVE else 5, policy.obs_size))  # scale 3: some clipped
        means, ours = policy.mean_actions(obs, ours)
        want, theirs = module_mean_actions(policy, obs, theirs)
        assert means.shape == want.shape
        if ours is None:
            assert np.array_equal(means, want)
            continue
        worst_means = max(worst_means, float(np.abs(means - want).max()))
        worst_state = max(worst_state, *(float(np.abs(a - b[0].numpy()).max()) for a, b in zip(ours, theirs)))
    assert worst_means <= MEANS_ATOL and worst_state <= STATE_ATOL
