"""``learner.log_std_init``: where a fresh MuJoCo policy's action noise starts, and only a fresh one's."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from bench.core.errors import BenchError
from bench.core.game_learner import make_learner
from bench.core.sb3.settings import SB3Config

ZOO_DIR = Path(__file__).resolve().parents[2] / ".." / "shared" / "reference" / "gym_compete" / "agent_zoo"
SHORT = {"max_cycles": 20}


@pytest.mark.parametrize("arch", ["mlp", "lstm"])
def test_fresh_policies_start_at_the_configured_log_std(arch):
    learner = make_learner("sumo_ants", SHORT, SB3Config(n_envs=1, n_steps=16, arch=arch, log_std_init=-2.0))
    policy = learner.new_policy(0, 3)
    assert np.all(policy.weights["log_std"] == np.float32(-2.0))
    assert learner.describe(policy, 0)["std"] == pytest.approx(np.exp(-2.0), rel=1e-6)
    default = make_learner("sumo_ants", SHORT, SB3Config(n_envs=1, n_steps=16, arch=arch)).new_policy(0, 3)
    assert np.all(default.weights["log_std"] == 0.0)  # SB3's own start
    same = {k: v for k, v in policy.weights.items() if k != "log_std"}
    assert all(np.array_equal(v, default.weights[k]) for k, v in same.items())  # nothing else moves


def test_a_zoo_start_keeps_the_zoo_agents_noise(monkeypatch):
    name = "sumo__ants__agent_parameters-v1.npy"
    if not (ZOO_DIR / name).is_file():
        pytest.skip(f"shared zoo file {ZOO_DIR / name} not available")
    monkeypatch.setenv("BENCH_ZOO_DIR", str(ZOO_DIR))
    learner = make_learner("sumo_ants", SHORT, SB3Config(n_envs=1, n_steps=16, init="zoo:v1", log_std_init=-2.0))
    std = learner.describe(learner.new_policy(0, 3), 0)["std"]
    assert std == pytest.approx(0.1246, abs=1e-3)  # the zoo agent's own std, not exp(-2) = 0.135


@pytest.mark.parametrize("bad", [float("nan"), float("inf")])
def test_a_non_finite_log_std_init_is_one_error(bad):
    with pytest.raises(BenchError, match="log_std_init"):
        SB3Config(log_std_init=bad)


@pytest.mark.parametrize("preset", ["smoke", "small", "paper"])
def test_the_mujoco_presets_start_fresh_policies_at_log_std_minus_2(preset):
    from bench.jobs.training import build_config

    cfg = build_config("sumo_ants", "sp", 0, preset, {"learner.init": None})
    assert cfg.learner.init is None and cfg.learner.log_std_init == -2.0
