"""The MuJoCo parts of bench report on fabricated folders (``mujoco_fixture``): Table 3, the robustness table,
Figure 1's bands and baselines, what is left out, and bad input."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from bench.core.errors import BenchError
from bench.report import build_report, load, summarise
from bench.report.mujoco import mean_interval
from bench.report.paired import BOOTSTRAP_SEED, RESAMPLES
from tests.report import mujoco_fixture as fx


@pytest.fixture()
def root(tmp_path: Path) -> Path:
    fx.mujoco_results(tmp_path)
    return tmp_path


def test_table3_pools_seed_pairs_with_exact_intervals(root: Path) -> None:
    t3 = summarise(load(root)).mujoco.table3.set_index(["defense_0", "defense_1"])
    assert len(t3) == 9
    cell = t3.loc[("sp", "patrol")]
    assert (cell["battles"], cell["wins"], cell["ties"], cell["losses"], cell["policy_pairs"]) == (40, 18, 0, 22, 4)
    ci = stats.binomtest(18, 40).proportion_ci()
    assert cell["win_rate"] == pytest.approx(18 / 40)
    assert (cell["win_lo"], cell["win_hi"]) == pytest.approx((ci.low, ci.high))
    other = t3.loc[("mmfatrol", "sp")]
    assert (other["wins"], other["ties"], other["losses"]) == (20, 4, 16)
    assert other["tie_lo"] == pytest.approx(stats.binomtest(4, 40).proportion_ci().low)


def test_robustness_means_intervals_n_and_ranking(root: Path) -> None:
    rob = summarise(load(root)).mujoco.robustness.set_index("defense")
    for defense, finals in fx.FINAL_WIN.items():
        row = rob.loc[defense]
        assert row["runs"] == 4 and row["victim_seeds"] == 2 and row["attack_seeds"] == 2
        assert row["attacker_win_mean"] == pytest.approx(np.mean(finals))
        res = stats.bootstrap((np.array(finals),), np.mean, n_resamples=RESAMPLES, method="percentile",
                              random_state=np.random.default_rng(BOOTSTRAP_SEED))
        assert (row["attacker_win_lo"], row["attacker_win_hi"]) == pytest.approx(
            (res.confidence_interval.low, res.confidence_interval.high))
        assert row["baseline_mean"] == pytest.approx(np.mean(fx.BASELINE[defense]))
        assert row["baseline_victims"] == 2
    assert [rob.loc[d, "rank"] for d in ("mmfatrol", "patrol", "sp")] == [1, 2, 3]
    assert bool(rob.loc["mmfatrol", "separated"])  # [0, 5%] lies below PATROL's [10%, 30%]
    zoo = rob.loc["zoo"]
    assert zoo["runs"] == 1 and np.isnan(zoo["attacker_win_lo"]) and zoo["rank"] == 0
    text = (build_report(root), (root / "tables" / "robustness_mujoco.md").read_text())[1]
    assert "70.0% (n < 2)" in text and "not ranked" in text and "50.0% [" in text and "(n = 4)" in text


def test_mean_interval_edge_cases() -> None:
    assert np.isnan(mean_interval(np.array([])) [0])
    mean, lo, hi = mean_interval(np.array([0.3]))
    assert mean == 0.3 and np.isnan(lo) and np.isnan(hi)
    assert mean_interval(np.array([0.2, 0.2, 0.2])) == (pytest.approx(0.2),) * 3


def test_figure1_bands_and_baselines(root: Path) -> None:
    agg = summarise(load(root)).mujoco
    band = agg.figure1.set_index(["defense", "step"])
    sp_final = band.loc[("sp", 2000)]
    assert (sp_final["mean"], sp_final["min"], sp_final["max"], sp_final["units"]) == pytest.approx((0.5, 0.2, 0.8, 4))
    assert band.loc[("sp", 1000), "mean"] == pytest.approx(0.25)
    base = agg.baselines.set_index("defense")
    assert (base.loc["sp", "mean"], base.loc["sp", "min"], base.loc["sp", "max"]) == pytest.approx((0.2, 0.1, 0.3))
    assert agg.attacks_in_flight == 1


def test_report_writes_the_mujoco_files(root: Path) -> None:
    names = {p.relative_to(root).as_posix() for p in build_report(root)}
    for stem in ("table3", "robustness_mujoco", "table2"):
        assert {f"tables/{stem}.{e}" for e in ("md", "csv", "tex")} <= names
    assert {"figures/figure1_you_shall_not_pass.png", "figures/figure1_you_shall_not_pass.pdf", "index.html"} <= names
    report = (root / "tables" / "report.md").read_text()
    assert "Table 3" in report and "../figures/figure1_you_shall_not_pass.png" in report
    assert "1 attack runs in flight were left out" in report


def test_stale_pairings_are_left_out(root: Path) -> None:
    fx.crossplay(root, "sp", 0, "sp", 9, 10, 0)  # seat 1 from a run that does not exist
    t3 = summarise(load(root)).mujoco.table3.set_index(["defense_0", "defense_1"])
    assert t3.loc[("sp", "sp"), "battles"] == 40


def test_corrupt_eval_and_attack_files_are_one_clear_error(root: Path) -> None:
    path = fx.crossplay(root, "sp", 0, "sp", 1, 5, 1)
    data = json.loads(path.read_text())
    path.write_text(json.dumps({**data, "wins": 9}))
    with pytest.raises(BenchError, match=r"corrupt eval file .*wins \+ ties \+ losses != battles"):
        load(root)
    path.write_text("{")
    with pytest.raises(BenchError, match="corrupt file"):
        load(root)
    path.write_text(json.dumps(data))
    summary = root / "runs" / fx.run_id("sp", 0) / "attacks" / "sb3_ppo_p1_s0__d1" / "summary.json"
    record = json.loads(summary.read_text())
    del record["victim_seat"], record["victim_player"]
    summary.write_text(json.dumps(record))
    with pytest.raises(BenchError, match="missing key 'victim_seat' or 'victim_player'"):
        load(root)
