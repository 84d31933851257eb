"""The MuJoCo parts of bench report on fabricated folders (``mujoco_fixture``): Table 3, the robustness table,
Figure 1's bands and baselines, what is left out, and bad input."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from bench.core.errors import BenchError
from bench.report.build import build_report, load, summarise
import pandas as pd

from bench.report.mujoco.aggregate import robustness
from bench.report.mujoco.published_render import rank_cell
from bench.report.paired import BOOTSTRAP_SEED, RESAMPLES, mean_interval, split_values
from bench.report.separation import NOT_TESTED, SEPARATED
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


def test_robustness_means_per_run_values_step0_and_no_rank_from_two_victims(root: Path) -> None:
    rob = summarise(load(root)).mujoco.robustness.set_index("defense")
    for defense, finals in fx.FINAL_WIN.items():
        row = rob.loc[defense]
        assert row["runs"] == 4 and row["victim_seeds"] == 2 and row["attack_seeds"] == 2
        assert row["attacker_win_mean"] == pytest.approx(np.mean(finals))
        assert np.isnan(row["attacker_win_lo"])  # 4 runs: no bootstrap interval, the per-run values instead
        assert sorted(split_values(row["per_run"])) == pytest.approx(sorted(finals))
        assert row["step0_mean"] == 0.0 and row["step0_step"] == 0  # the fixture's curves start at 0
        assert row["baseline_mean"] == pytest.approx(np.mean(fx.BASELINE[defense]))
        assert row["baseline_victims"] == 2
    # 2 victim seeds a side: too few for a t-test, so nothing is ranked apart and nothing reads "not separated"
    assert [rob.loc[d, "rank"] for d in ("mmfatrol", "patrol", "sp")] == [1, 1, 1]
    assert (rob.drop(index="zoo")["group_state"] == NOT_TESTED).all()
    zoo = rob.loc["zoo"]
    assert zoo["runs"] == 1 and np.isnan(zoo["attacker_win_lo"]) and zoo["rank"] == 0
    text = (build_report(root), (root / "tables" / "robustness_mujoco.md").read_text())[1]
    assert "70.0% (every seed (1))" in text and "not ranked" in text and NOT_TESTED in text
    assert "| not separated |" not in text
    assert "50.0% (per seed: " in text and "Attacker at step 0" in text
    assert (root / "tables" / "robustness_mujoco_seeds.csv").is_file()


def test_ranks_follow_the_seed_level_test_on_five_victims() -> None:
    """Five victims a side: A's attackers win 45 of 50 against every victim, B's 5 of 50, C's as B's but on
    one victim 45 of 50 (victim-seed noise): A is above both after Holm, B and C (paired) are not separated."""
    rows = []
    for defense, wins in (("sp", [45] * 5), ("patrol", [5] * 5), ("mmfatrol", [5, 5, 5, 5, 45])):
        rows += [{"game": "g", "victim_seat": 0, "attack": "sb3_ppo", "objective": "own", "defense": defense,
                  "victim_id": f"{defense}{v}", "victim_seed": v, "attack_id": "a", "attack_seed": 0, "attacker_win": w / 50,
                  "episodes": 50, "baseline_win": 0.3, "steps": 10.0} for v, w in enumerate(wins)]
    rob = robustness(pd.DataFrame(rows)).set_index("defense")
    assert rob.loc["sp", "rank"] == 3 and rob.loc["sp", "below"] == "mmfatrol, patrol"
    assert rob.loc["patrol", "rank"] == 1 and rob.loc["mmfatrol", "rank"] == 1
    assert (rob["group_state"] == SEPARATED).all()
    assert rank_cell(rob.reset_index().iloc[-1].to_dict()) == "3 (above MM-FATROL, PATROL)"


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
