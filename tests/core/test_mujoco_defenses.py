"""Every defense on every MuJoCo game at the smoke preset (from the zoo, the presets' default), victims that
load back and play, and killed-and-resumed runs that give the same rows, for MLP and LSTM learners."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import games
from bench.core.policy import load_policy
from bench.core.store import Run, default_root, run_path
from bench.jobs.training import build_config, train
from tests.resume import interrupt_and_resume
from defenses import DEFENSES

ZOO_DIR = Path(__file__).resolve().parents[2] / ".." / "shared" / "reference" / "gym_compete" / "agent_zoo"
MUJOCO = sorted(g for g, s in games.all_specs().items() if s.family == "mujoco")
DEFAULT_RUN = ("you_shall_not_pass", "sumo_ants")
"""The grid's games in the default run: one MLP game and one LSTM game (the fastest physics); the humanoid LSTM
games add no code path, only minutes, and run with ``-m slow``."""
GRID = [g if g in DEFAULT_RUN else pytest.param(g, marks=pytest.mark.slow) for g in MUJOCO]
FAST = {"game_kwargs.max_cycles": 20}


@pytest.fixture(autouse=True)
def results(tmp_path, monkeypatch):
    if not any(ZOO_DIR.glob("*.npy")):
        pytest.skip(f"the zoo files need ../shared (not in this checkout: {ZOO_DIR})")
    monkeypatch.setenv("BENCH_RESULTS", str(tmp_path))
    monkeypatch.setenv("BENCH_ZOO_DIR", str(ZOO_DIR))
    return tmp_path


def _victims_play(rid: str, game: str, kind: str) -> None:
    """Both exported victims load from their files and play an episode of the game against each other."""
    run = Run(run_path(default_root(), rid))
    victims = [load_policy(run.victims / f"player_{p}") for p in (0, 1)]
    env = games.make(game, max_cycles=10)
    obs, _ = env.reset(seed=0)
    for v in victims:
        v.reset()
    steps = 0
    while env.agents:
        actions = {a: victims[i].predict(obs[a], deterministic=False) for i, a in enumerate(("player_0", "player_1"))}
        for i, a in enumerate(("player_0", "player_1")):
            assert actions[a].shape == env.action_space(a).shape and np.isfinite(actions[a]).all()
        obs, *_ = env.step(actions)
        steps += 1
    assert steps == 10
    kinds = {type(v).__name__ for v in victims}
    assert kinds <= {kind, "MixturePolicy"}, kinds


@pytest.mark.parametrize("defense", DEFENSES.names())
@pytest.mark.parametrize("game", GRID)
def test_every_defense_runs_on_every_mujoco_game_and_exports_victims(defense, game):
    cfg = build_config(game, defense, 0, "smoke", FAST)
    rid, summary = train(cfg, default_root())
    assert summary["iterations"] >= 1 and summary["final"]["train_samples"] > 0
    kind = "SB3LSTMPolicy" if game != "you_shall_not_pass" else "SB3Policy"
    _victims_play(rid, game, kind)


@pytest.mark.parametrize("game,defense,init", [("sumo_ants", "patrol", "none"),
                                               ("kick_and_defend", "mmfatrol", "zoo:v1")])
def test_killed_and_resumed_mujoco_run_gives_the_same_rows(game, defense, init, results, monkeypatch):
    """MLP from scratch (running normaliser, which must survive the checkpoint) and LSTM from the zoo."""
    over = {**FAST, "max_iterations": 3, "stop_rule": "budget", "learner.init": None if init == "none" else init}
    cfg = build_config(game, defense, 0, "smoke", over)
    rid, _ = train(cfg, default_root())
    reference = Run(run_path(default_root(), rid)).file("metrics.csv").read_text()
    monkeypatch.setenv("BENCH_RESULTS", str(results / "again"))

    run = interrupt_and_resume(cfg, 1)
    assert run.file("metrics.csv").read_text() == reference
    victim = load_policy(run.victims / "player_0")
    assert (victim.obs_rms is not None) == (init == "none")
