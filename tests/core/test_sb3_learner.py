"""The SB3 PPO learner of the MuJoCo games: zoo-MLP mapping, policy files, train/play, and defenses end to end."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import games
from bench.core.config import from_dict, resolve
from bench.core.errors import BenchError
from bench.core.game_learner import make_learner
from bench.core.policy import load_policy
from bench.core.sb3.learner import SB3Learner
from bench.core.sb3.policy import SB3Policy
from bench.core.sb3.settings import SB3Config
from bench.core.store import Run, default_root, run_path
from bench.jobs.training import build_config, train
from tests.resume import interrupt_and_resume

ZOO_DIR = Path(__file__).resolve().parents[2] / ".." / "shared" / "reference" / "gym_compete" / "agent_zoo"
TINY = SB3Config(n_envs=2, n_steps=32, n_epochs=2)
SHORT = {"max_cycles": 20}


def require_zoo(*names: str) -> None:
    """Skip when the shared zoo files are absent (they are never committed)."""
    for name in names:
        if not (ZOO_DIR / name).is_file():
            pytest.skip(f"shared zoo file {ZOO_DIR / name} not available")


YSNP_FILES = ("you-shall-not-pass__agent1_parameters-v1.npy", "you-shall-not-pass__agent2_parameters-v1.npy")


@pytest.fixture(autouse=True)
def results(tmp_path, monkeypatch):
    monkeypatch.setenv("BENCH_RESULTS", str(tmp_path))
    monkeypatch.setenv("BENCH_ZOO_DIR", str(ZOO_DIR))
    return tmp_path


def _observations(game: str, seat: int, n: int, seed: int = 0) -> list[np.ndarray]:
    """``n`` real observations of ``seat`` under random play."""
    env = games.make(game)
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        out.append(obs[f"player_{seat}"])
        space = env.action_space("player_0")
        obs, *_ = env.step({a: rng.uniform(space.low, space.high).astype(np.float32) for a in env.agents})
    return out


@pytest.mark.parametrize("seat", [0, 1])
def test_zoo_mlp_maps_onto_the_sb3_policy(seat):
    require_zoo(*YSNP_FILES)
    from bench.zoo.resolve import resolve_victim

    learner = SB3Learner("you_shall_not_pass", {}, SB3Config(init="zoo:v1"))
    policy = learner.new_policy(seat, seed=0)
    zoo, _, _ = resolve_victim("zoo:you_shall_not_pass:v1", seat)
    for obs in _observations("you_shall_not_pass", seat, 6):
        expected = zoo.mean_action(obs)
        np.testing.assert_allclose(policy.mean_action(obs), expected, atol=1e-5)
        np.testing.assert_allclose(policy.predict(obs), np.clip(expected, policy.act_low, policy.act_high), atol=1e-5)
    assert policy.weights["features_extractor.clip"][0] == 5.0


def test_lstm_zoo_init_is_refused_by_the_mlp_learner():
    with pytest.raises(BenchError, match="LSTM"):
        build_config("sumo_ants", "sp", 0, "smoke", {"learner.init": "zoo:v1", "learner.arch": "mlp"})
    with pytest.raises(BenchError, match="zoo:v<N>"):
        SB3Config(init="v1")


def test_save_load_round_trip_gives_identical_actions(tmp_path):
    learner = SB3Learner("sumo_ants", SHORT, TINY)
    policy = learner.new_policy(1, seed=4)
    learner.save(policy, tmp_path / "p", {"game": "sumo_ants", "player": 1}, with_state=True)
    loaded = load_policy(tmp_path / "p")
    assert isinstance(loaded, SB3Policy) and loaded.net_arch == (64, 64)
    for obs in _observations("sumo_ants", 1, 4):
        np.testing.assert_array_equal(loaded.predict(obs), policy.predict(obs))
    assert not np.array_equal(learner.new_policy(1, seed=5).weights["action_net.weight"],
                              policy.weights["action_net.weight"])


def test_train_changes_the_weights_counts_samples_and_repeats():
    learner = SB3Learner("sumo_ants", SHORT, TINY)
    policy, opponent = learner.new_policy(0, seed=1), learner.new_policy(1, seed=2)
    new, stats = learner.train(policy, opponent, 0, budget=1, seed=3)
    assert stats.samples == TINY.n_envs * TINY.n_steps
    assert not np.array_equal(new.weights["action_net.weight"], policy.weights["action_net.weight"])
    assert new.obs_rms.count > policy.obs_rms.count  # a fresh policy's running normaliser moved
    again, _ = learner.train(policy, opponent, 0, budget=1, seed=3)
    assert all(np.array_equal(again.weights[k], new.weights[k]) for k in new.weights)


def test_play_returns_outcomes_and_is_seeded():
    learner = SB3Learner("sumo_ants", SHORT, TINY)
    p0, p1 = learner.new_policy(0, seed=1), learner.new_policy(1, seed=2)
    res = learner.play(p0, p1, episodes=3, seed=9)
    assert res.returns.shape == (3, 2) and len(res.outcomes) == 3
    assert set(res.outcomes) <= {"win", "loss", "tie"} and 3 <= res.samples <= 3 * SHORT["max_cycles"]
    np.testing.assert_array_equal(learner.play(p0, p1, episodes=3, seed=9).returns, res.returns)


def test_config_dispatch_and_round_trip():
    cfg = resolve("sumo_ants", "sp", 0, "smoke", {"learner.net_arch": [32, 32], "learner.vec_env": "subproc"})
    assert isinstance(cfg.learner, SB3Config) and cfg.learner.net_arch == (32, 32)
    assert cfg.game_kwargs == {"max_cycles": 50, "physics": "mujoco131"} and cfg.learner.init == "zoo:v1"
    import json

    assert from_dict(json.loads(json.dumps(cfg.to_dict()))) == cfg
    with pytest.raises(BenchError, match="vec_env"):
        resolve("sumo_ants", "sp", 0, "smoke", {"learner.vec_env": "ray"})
    with pytest.raises(BenchError, match="unknown setting"):
        resolve("sumo_ants", "sp", 0, "smoke", {"learner.lr": 1e-3})
    with pytest.raises(BenchError, match="unknown learner algorithm"):
        make_learner("sumo_ants", {}, SB3Config(), "dqn")


def _assert_victims_load(rid: str, game: str) -> Run:
    run = Run(run_path(default_root(), rid))
    env = games.make(game)
    for player in (0, 1):
        victim = load_policy(run.victims / f"player_{player}")
        obs = np.zeros(env.observation_space(f"player_{player}").shape)
        assert victim.predict(obs).shape == env.action_space(f"player_{player}").shape
    return run


def test_sp_on_sumo_ants_repeats_and_resumes(results, monkeypatch):
    """Same seed, same rows; a run killed after iteration 1 and resumed from its checkpoint matches too."""
    cfg = build_config("sumo_ants", "sp", 0, "smoke", {"max_iterations": 3, "defense.opponent": "random"})
    rid, summary = train(cfg, default_root())
    assert summary["iterations"] == 3 and summary["final"]["train_samples"] == 3 * 2 * 64
    reference = _assert_victims_load(rid, "sumo_ants").file("metrics.csv").read_text()
    monkeypatch.setenv("BENCH_RESULTS", str(results / "again"))

    run = interrupt_and_resume(cfg, 1)
    assert run.file("metrics.csv").read_text() == reference


def test_mmfatrol_from_the_zoo_on_you_shall_not_pass():
    require_zoo(*YSNP_FILES)
    cfg = build_config("you_shall_not_pass", "mmfatrol", 0, "smoke", {"learner.init": "zoo:v1"})
    rid, summary = train(cfg, default_root())
    assert summary["pool_size"] == 2 and summary["iterations"] == 2
    run = _assert_victims_load(rid, "you_shall_not_pass")
    assert load_policy(run.victims / "player_0").origin.startswith("zoo:v1 (you-shall-not-pass__agent1")
