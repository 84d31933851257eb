"""The loop's parts (growth, schedule, opponents, stale cells, mixture outputs) leave the four pool
defenses' rows and victims bit-identical to the loop before the parts existed.

The fixtures in ``fixtures/loop_rows`` were written by the loop of commit 67a1001 (the issue-12 loop, before
the refactor for PSRO) with the configurations below; regenerate them only for a deliberate change of rows.
"""
import hashlib
from pathlib import Path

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
    assert run.file("metrics.csv").read_text() == (FIXTURES / f"{case}.csv").read_text()
    victims = [hashlib.sha256((run.victims / f"player_{p}.safetensors").read_bytes()).hexdigest() for p in (0, 1)]
    assert victims == (FIXTURES / f"{case}.victims").read_text().split()
