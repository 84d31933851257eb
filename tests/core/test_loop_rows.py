"""The loop's parts (growth, schedule, opponents, stale cells, mixture outputs) leave the four pool
defenses' rows and victims bit-identical to the loop before the parts existed, except one deliberate change:
payoff estimation re-plays only the cells of changed members, so MM-FATROL's minimax iterations count 1/K of
a full iteration's evaluation samples (one row, then one column, instead of two K x K matrices), while its
matrices, and so every other column and its victims, stay the same (Euclidean play is deterministic).

The fixtures in ``fixtures/loop_rows`` were written by the loop of commit 67a1001 (the issue-12 loop, before
the refactor for PSRO) with the configurations below; regenerate them only for a deliberate change of rows.
"""
import hashlib
from pathlib import Path

import pandas as pd
import pytest

from bench.core.store import Run, run_path
from bench.jobs import build_config, train

FIXTURES = Path(__file__).parent / "fixtures" / "loop_rows"
CASES = {"sp": ("sp", {}), "sp_random": ("sp", {"defense.opponent": "random"}),
         "sp_a3c": ("sp_a3c", {"learner.a3c_workers": 1}), "patrol": ("patrol", {}),
         "mmfatrol": ("mmfatrol", {"defense.window": 5})}


@pytest.mark.parametrize("case", sorted(CASES))
def test_rows_and_victims_match_the_loop_before_the_refactor(case, tmp_path, monkeypatch):
    monkeypatch.setenv("BENCH_RESULTS", str(tmp_path))
    defense, over = CASES[case]
    cfg = build_config("euclidean_1", defense, 0, "smoke", {"max_iterations": 12, "stop_rule": "budget", **over})
    rid, _ = train(cfg)
    run = Run(run_path(rid))
    if case != "mmfatrol":
        assert run.file("metrics.csv").read_text() == (FIXTURES / f"{case}.csv").read_text()
    else:
        _assert_only_minimax_evaluation_shrinks(run, pool_size=cfg.defense_cfg.pool_size)
    victims = [hashlib.sha256((run.victims / f"player_{p}.safetensors").read_bytes()).hexdigest() for p in (0, 1)]
    assert victims == (FIXTURES / f"{case}.victims").read_text().split()


def _assert_only_minimax_evaluation_shrinks(run: Run, pool_size: int) -> None:
    new = pd.read_csv(run.file("metrics.csv"))
    old = pd.read_csv(FIXTURES / "mmfatrol.csv")
    same = [c for c in old.columns if c != "eval_samples"]
    pd.testing.assert_frame_equal(new[same], old[same])
    per_new, per_old = new["eval_samples"].diff().fillna(new["eval_samples"]), old["eval_samples"].diff()
    minimax = (old["kind"] == "minimax").to_numpy()
    assert minimax.sum() >= 2
    assert (per_new[minimax] * pool_size == per_old[minimax]).all()
    assert (per_new[~minimax][1:] == per_old[~minimax][1:]).all()
    assert new["eval_samples"].iloc[0] == old["eval_samples"].iloc[0]
