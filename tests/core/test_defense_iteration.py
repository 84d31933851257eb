"""``Defense.fresh_state`` and ``Defense.iteration`` are the loop's own steps: driving them by hand (as ``bench
perf --defense-costs`` does, on two executors from one state) lands on the state ``Defense.train`` checkpoints."""
import json
import time

import numpy as np

from bench.core.exec.executors import make_executor
from bench.core.game_learner import make_learner
from bench.core.store import Run, default_root, run_path
from bench.jobs.training import build_config, train
from defenses import DEFENSES


def test_iterations_by_hand_reach_the_trained_runs_checkpoint(tmp_path, monkeypatch):
    monkeypatch.setenv("BENCH_RESULTS", str(tmp_path))
    cfg = build_config("euclidean_1", "patrol", 0, "smoke", {"max_iterations": 4, "stop_rule": "budget"})
    rid, _ = train(cfg, default_root())
    run = Run(run_path(default_root(), rid))
    pointer = json.loads(run.file("checkpoint.json").read_text())
    saved = json.loads((run.path / pointer["folder"] / "state.json").read_text())

    defense = DEFENSES.load(cfg.defense)(cfg)
    learner = make_learner(cfg.game, cfg.game_kwargs, cfg.learner, defense.algo)
    executor = make_executor("serial")
    try:
        state = defense.fresh_state(learner)
        tic = time.perf_counter()
        costs = [defense.iteration(t, state, learner, executor) for t in range(cfg.max_iterations)]
        wall = time.perf_counter() - tic
    finally:
        executor.close()
        learner.close()
    assert state.iterations == cfg.max_iterations == saved["iteration"] + 1
    np.testing.assert_array_equal(state.matrix, np.array(saved["matrix"]))
    # every PATROL iteration trains and re-estimates its pools: both spans measured, inside the loop's wall time
    assert all(c.train_s > 0 and c.eval_s > 0 for c in costs)
    assert sum(c.train_s + c.eval_s for c in costs) <= wall
    # a PATROL iteration updates every member of both pools once; its costs are what the trained run's rows add up
    assert [c.updates for c in costs] == [2 * cfg.defense_cfg.pool_size] * cfg.max_iterations
    rows = [json.loads(line)["metrics"] for line in run.file("rows.jsonl").read_text().splitlines()]
    for key in ("updates", "train_samples", "eval_samples"):
        assert [r[key] for r in rows] == list(np.cumsum([getattr(c, key) for c in costs])), key
