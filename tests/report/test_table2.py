"""Table 2 (MuJoCo costs to the stop rule and at a fixed budget) on hand-made runs with known answers."""
import json
from pathlib import Path

import pytest

from bench.report.build import build_report, load, summarise
from tests.report.test_report import write_run


def _stopped(folder: Path, reason: str) -> None:
    path = folder / "summary.json"
    summary = json.loads(path.read_text())
    summary["stop"] = {"rule": "stable", "tol": 0.02, "patience": 20, "reason": reason}
    path.write_text(json.dumps(summary))


def mujoco_case(root: Path) -> None:
    """sumo_ants, K = 2. PATROL: 4 updates per iteration, stopped by the rule at 30 and 20 iterations.
    MM-FATROL: 2 per iteration, stopped at 25, and at its budget of 40 (censored)."""
    for seed, (method, step, iterations, reason) in enumerate([("patrol", 4, 30, "stable"), ("patrol", 4, 20, "stable")]):
        _stopped(write_run(root, "sumo_ants", method, seed, k=2, iterations=iterations, step=step), reason)
    for seed, (iterations, reason) in enumerate([(25, "stable"), (40, "budget")]):
        _stopped(write_run(root, "sumo_ants", "mmfatrol", seed, k=2, iterations=iterations, step=2), reason)
    write_run(root, "euclidean_1", "patrol", 0, at=9)  # a Euclidean run stays out of Table 2
    write_run(root, "euclidean_1", "mmfatrol", 0, at=9)


def test_table2_known_answer(tmp_path: Path) -> None:
    mujoco_case(tmp_path)
    agg = summarise(load(tmp_path))
    row = agg.mujoco.table2.set_index("game").loc["sumo_ants"]
    assert row["K"] == 2 and row["pairs"] == 2 and row["budget_iterations"] == 20
    assert (row["patrol_stopped"], row["mmfatrol_stopped"]) == (2, 1)
    assert row["patrol_stop_updates_mean"] == pytest.approx(100.0)  # (120 + 80) / 2
    assert row["mmfatrol_stop_updates_mean"] == pytest.approx(65.0)  # (50 + 80) / 2, the budget run counted
    assert row["stop_updates"] == pytest.approx(1 - 65 / 100) and row["stop_updates_status"] == "at most"
    assert row["budget_updates"] == pytest.approx(0.5) and row["budget_updates_status"] == "exact"
    assert row["budget_wall_s"] == pytest.approx(0.5) and row["mmfatrol_budget_eval_samples_mean"] == 320
    assert list(agg.euclidean.table1["game"]) == ["euclidean_1"]  # MuJoCo runs are not in Table 1


def test_report_writes_table2_files(tmp_path: Path) -> None:
    mujoco_case(tmp_path)
    build_report(tmp_path)
    text = (tmp_path / "tables" / "table2.md").read_text()
    assert "sumo_ants" in text and "25.5% on SumoAnts" in text and "≤ 35.0%" in text
    assert "table2.csv" in (tmp_path / "tables" / "report.md").read_text()


def test_table2_prints_the_schedule_arithmetic_beside_each_reduction(tmp_path: Path) -> None:
    """K = 2, c = 10, a = 1, m unrestricted at the common budget of 20 iterations: the updates the schedule
    spends are counted from ``policy_updates``, the cells as K^2 + K per update."""
    from bench.core.schedule import policy_updates

    mujoco_case(tmp_path)
    row = summarise(load(tmp_path)).mujoco.table2.iloc[0]
    mm = sum(policy_updates(t, 10, 1, None, 2) for t in range(20))
    assert row["budget_updates_arithmetic"] == pytest.approx(1 - mm / (4 * 20))
    assert row["budget_eval_samples_arithmetic"] == pytest.approx(1 - (4 + 2 * mm) / (4 + 2 * 80))
    build_report(tmp_path)
    text = (tmp_path / "tables" / "table2.md").read_text()
    assert "schedule arithmetic (exact)" in text and f"{(1 - mm / 80) * 100:.1f}%" in text
    assert "at 20 iterations (costs at budget)" in text and "to the stop rule" in text


def test_table2_leaves_out_the_stop_lines_where_no_run_stopped(tmp_path: Path) -> None:
    for seed in (0, 1):
        _stopped(write_run(tmp_path, "sumo_ants", "patrol", seed, k=2, iterations=12, step=4), "budget")
        _stopped(write_run(tmp_path, "sumo_ants", "mmfatrol", seed, k=2, iterations=12, step=2), "budget")
    build_report(tmp_path)
    text = (tmp_path / "tables" / "table2.md").read_text()
    assert "| to the stop rule" not in text and "No run stopped by the reference-free stop rule on sumo_ants" in text
    assert "50.0% (every seed (2))" in text  # 2 pairs: the per-seed values (here equal), no interval
