"""SP-A3C on the MuJoCo games through the shared defense loop: `bench run` on SumoAnts (the zoo LSTMs as the
starting point, the smoke preset) and one iteration on each other game; the exported victims load and play."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import games
from bench.core.policy import load_policy
from bench.core.store import Run, default_root, run_path
from bench.jobs.training import build_config, train
from tests.resume import interrupt_and_resume

ZOO_DIR = Path(__file__).resolve().parents[2] / ".." / "shared" / "reference" / "gym_compete" / "agent_zoo"


@pytest.fixture(autouse=True)
def zoo(tmp_path, monkeypatch):
    if not ZOO_DIR.is_dir():
        pytest.skip(f"shared zoo files {ZOO_DIR} not available")
    monkeypatch.setenv("BENCH_RESULTS", str(tmp_path / "results"))
    monkeypatch.setenv("BENCH_ZOO_DIR", str(ZOO_DIR))


def assert_victims_play(victims: Path, game: str, kinds: set[str]) -> None:
    """Both victims load from their files, say they were trained by A3C, and play a whole short episode."""
    pols = [load_policy(victims / f"player_{p}") for p in (0, 1)]
    for p in (0, 1):
        meta = json.loads((victims / f"player_{p}.json").read_text())
        assert meta["learner"] == "sb3_a3c" and meta["kind"] in kinds and meta["origin"].startswith("zoo:v1")
    env = games.make(game, max_cycles=20)
    obs, _ = env.reset(seed=0)
    for pol in pols:
        pol.reset()
    steps = 0
    while env.agents:
        actions = {a: pols[i].predict(obs[a], deterministic=False) for i, a in enumerate(("player_0", "player_1"))}
        for i, a in enumerate(actions):
            assert actions[a].shape == env.action_space(a).shape and np.all(np.isfinite(actions[a]))
        obs, *_ = env.step(actions)
        steps += 1
    assert 1 <= steps <= 20


def test_bench_run_sp_a3c_on_sumo_ants(tmp_path):
    env = {**os.environ, "COLUMNS": "200"}
    out = subprocess.run([sys.executable, "-m", "bench.cli", "run", "--defense", "sp_a3c", "--game", "sumo_ants",
                          "--preset", "smoke"], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stdout + out.stderr
    (run_dir,) = (tmp_path / "results" / "runs").iterdir()
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["iterations"] == 2 and summary["final"]["train_samples"] == 2 * 2 * 64
    assert_victims_play(run_dir / "victims", "sumo_ants", {"sb3_lstm"})


@pytest.mark.parametrize("game,kind", [("you_shall_not_pass", "sb3_mlp"), ("kick_and_defend", "sb3_lstm"),
                                       ("sumo_humans", "sb3_lstm")])
def test_sp_a3c_runs_on_every_other_mujoco_game(game, kind):
    cfg = build_config(game, "sp_a3c", 0, "smoke", {"max_iterations": 1})
    rid, summary = train(cfg, default_root())
    assert summary["iterations"] == 1 and summary["final"]["train_samples"] == 2 * 64
    assert_victims_play(Run(run_path(default_root(), rid)).victims, game, {kind})


def test_sp_a3c_with_one_worker_repeats_and_resumes(tmp_path, monkeypatch):
    """``a3c_workers=1``: a run killed after its first iteration and resumed writes the rows of an
    uninterrupted run (whose workers were other processes)."""
    cfg = build_config("sumo_ants", "sp_a3c", 0, "smoke", {"learner.a3c_workers": 1, "game_kwargs.max_cycles": 20,
                                                         "eval_episodes": 1})
    rid, _ = train(cfg, default_root())
    reference = Run(run_path(default_root(), rid)).file("metrics.csv").read_text()
    monkeypatch.setenv("BENCH_RESULTS", str(tmp_path / "again"))

    run = interrupt_and_resume(cfg, 1)
    assert run.file("metrics.csv").read_text() == reference
