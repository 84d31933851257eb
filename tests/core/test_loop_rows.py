"""The loop's parts (growth, schedule, opponents, stale cells, mixture outputs) leave the four pool
defenses' rows and victims as the loop before the parts existed wrote them, except one deliberate change:
payoff estimation re-plays only the cells of changed members, so MM-FATROL's minimax iterations count 1/K of
a full iteration's evaluation samples (one row, then one column, instead of two K x K matrices), while its
matrices, and so every other column and its victims, stay the same (Euclidean play is deterministic).

The fixtures in ``fixtures/loop_rows`` were written by the loop of commit 67a1001 (the issue-12 loop, before
the refactor for PSRO) with the configurations below; regenerate them only for a deliberate change of rows.
``<case>.victims.json`` holds the victims' float32 tensors of those runs (their files' sha256 were the stored
``<case>.victims`` hashes, which this machine still reproduced byte for byte when the tensors were written).

Tolerance: stored goldens come from another machine, and floating-point results differ across CPUs and BLAS
builds (an AMD EPYC differed in the 16th-17th significant digit). So float columns of the rows are compared with
rtol 1e-9 and atol 1e-12 (GOLDEN_RTOL / GOLDEN_ATOL; the differences seen were below 2.4e-14 relative and
4.5e-16 absolute), the victims' float32 tensors with rtol 1e-6 (a few float32 ulps) and atol 1e-9, and every
other column (kinds, counts, selected members, flags) exactly. Exact equality of two runs on one machine, the
determinism promise, is ``tests/core/test_defenses.py``'s.
"""
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from safetensors.numpy import load_file

from bench.core.store import Run, default_root, run_path
from bench.jobs.training import build_config, train

FIXTURES = Path(__file__).parent / "fixtures" / "loop_rows"
CASES = {"sp": ("sp", {}), "sp_random": ("sp", {"defense.opponent": "random"}),
         "sp_a3c": ("sp_a3c", {"learner.a3c_workers": 1}), "patrol": ("patrol", {}),
         "mmfatrol": ("mmfatrol", {"defense.window": 5})}
GOLDEN_RTOL, GOLDEN_ATOL = 1e-9, 1e-12
VICTIM_RTOL, VICTIM_ATOL = 1e-6, 1e-9


def assert_rows_close(new: pd.DataFrame, old: pd.DataFrame) -> None:
    """``new`` has ``old``'s columns and rows: floats within the golden tolerance, everything else equal."""
    assert list(new.columns) == list(old.columns) and len(new) == len(old)
    for col in old.columns:
        if old[col].dtype.kind == "f":
            np.testing.assert_allclose(new[col].to_numpy(float), old[col].to_numpy(float), rtol=GOLDEN_RTOL,
                                       atol=GOLDEN_ATOL, err_msg=col)
        else:
            assert new[col].tolist() == old[col].tolist(), col


def assert_victims_close(victims: Path, case: str) -> None:
    """Both victims' tensors equal the stored ones within the float32 tolerance (names, dtypes, shapes exact)."""
    stored = json.loads((FIXTURES / f"{case}.victims.json").read_text())
    for player, tensors in stored.items():
        got = load_file(victims / f"{player}.safetensors")
        assert sorted(got) == sorted(tensors), player
        for name, want in tensors.items():
            assert str(got[name].dtype) == want["dtype"] and list(got[name].shape) == want["shape"], name
            np.testing.assert_allclose(got[name].reshape(-1), np.asarray(want["values"], dtype=want["dtype"]),
                                       rtol=VICTIM_RTOL, atol=VICTIM_ATOL, err_msg=f"{player}/{name}")


@pytest.mark.parametrize("case", sorted(CASES))
def test_rows_and_victims_match_the_loop_before_the_refactor(case, tmp_path, monkeypatch):
    monkeypatch.setenv("BENCH_RESULTS", str(tmp_path))
    defense, over = CASES[case]
    cfg = build_config("euclidean_1", defense, 0, "smoke", {"max_iterations": 12, "stop_rule": "budget", **over})
    rid, _ = train(cfg, default_root())
    run = Run(run_path(default_root(), rid))
    new, old = pd.read_csv(run.file("metrics.csv")), pd.read_csv(FIXTURES / f"{case}.csv")
    if case != "mmfatrol":
        assert_rows_close(new, old)
    else:
        _assert_only_minimax_evaluation_shrinks(new, old, pool_size=cfg.defense_cfg.pool_size)
    assert_victims_close(run.victims, case)


def test_a_golden_float_off_by_1e_6_relative_fails() -> None:
    """The tolerance is tight enough to catch a real change: one value moved by 1e-6 relative is refused."""
    old = pd.read_csv(FIXTURES / "sp.csv")
    new = old.copy()
    new.loc[5, "value_0"] *= 1 + 1e-6
    with pytest.raises(AssertionError, match="value_0"):
        assert_rows_close(new, old)
    new = old.copy()
    new.loc[3, "value_0"] *= 1 + 1e-13  # a cross-machine difference is accepted
    assert_rows_close(new, old)


def _assert_only_minimax_evaluation_shrinks(new: pd.DataFrame, old: pd.DataFrame, pool_size: int) -> None:
    same = [c for c in old.columns if c != "eval_samples"]
    assert_rows_close(new[same], old[same])
    per_new, per_old = new["eval_samples"].diff().fillna(new["eval_samples"]), old["eval_samples"].diff()
    minimax = (old["kind"] == "minimax").to_numpy()
    assert minimax.sum() >= 2
    assert (per_new[minimax] * pool_size == per_old[minimax]).all()
    assert (per_new[~minimax][1:] == per_old[~minimax][1:]).all()
    assert new["eval_samples"].iloc[0] == old["eval_samples"].iloc[0]
