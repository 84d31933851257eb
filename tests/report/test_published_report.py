"""The published adversaries in the MuJoCo report, from small synthetic transfer files (no play): Figure 1's
"published adversaries" panel, the robustness table's column and its companion table, and ranks only where
the hierarchical bootstrap separates two defenses."""
from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest
from scipy import stats

from bench.report.build import build_report, load, summarise
from bench.report.mujoco.published import published
from bench.report.mujoco.render import figure1, mujoco_figures
from bench.report.mujoco.transfer import load_transfer
from bench.report.separation import NOT_SEPARATED, SEPARATED
from tests.report import mujoco_fixture as fx

EPISODES = 50
ZOO_WINS, ZOO_OPPONENT_WINS = 40, 20
"""The zoo victim's reference: the adversary wins 40 of 50, the zoo agent 20 of 50."""


def write_transfer(root: Path, run: str, defense: str, seed: int, source: str, wins: int, opponent_wins: int,
                   game: str = fx.GAME) -> Path:
    """A ``transfer/1`` record as ``bench adversaries transfer`` writes it (the fields the report reads)."""
    record = {"format": "transfer/1", "run_id": run, "game": game, "defense": defense, "run_seed": seed,
              "adversary": f"adv:{source}:{game}", "adversary_seat": 0, "victim_seat": 1, "episodes": EPISODES,
              "seed": 0, "game_kwargs": {}, "adversary_result": {"wins": wins},
              "original_opponent": {"policy": "victims/player_0", "result": {"wins": opponent_wins}},
              "zoo_victim": {"policy": f"zoo:{game}:v1:1", "adversary_result": {"wins": ZOO_WINS},
                             "zoo_opponent_result": {"wins": ZOO_OPPONENT_WINS}}}
    path = root / "runs" / run / "transfer" / f"{source}.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(record))
    return path


WINS = {"guo2021": {"sp": (30, 34), "patrol": (20, 22), "mmfatrol": (10, 12)},
        "wu2021": {"sp": (5, 7), "patrol": (6, 8), "mmfatrol": (4, 4)}}
"""Adversary wins of 50 per (source, defense), victim seeds 0 and 1; the original opponent wins 15 each."""


@pytest.fixture()
def root(tmp_path: Path) -> Path:
    fx.mujoco_results(tmp_path)
    for source, per_defense in WINS.items():
        for defense, wins in per_defense.items():
            for seed, w in enumerate(wins):
                write_transfer(tmp_path, fx.run_id(defense, seed), defense, seed, source, w, 15)
    return tmp_path


def test_figure1_has_a_published_adversaries_panel_with_per_seed_points_and_exact_intervals(root: Path) -> None:
    agg = summarise(load(root)).mujoco
    fig = figure1(agg.figure1, agg.baselines, fx.GAME, agg.transfer)
    (panel,) = [ax for ax in fig.axes if "published adversaries" in ax.get_title()]
    series = {c.get_label(): c for c in panel.containers}
    assert set(series) == {"guo2021", "wu2021", "original opponent"}
    points = sorted(series["guo2021"].lines[0].get_ydata())  # 3 defenses x 2 seeds, then the zoo victim
    assert points == pytest.approx(sorted([w / EPISODES for ws in WINS["guo2021"].values() for w in ws]
                                          + [ZOO_WINS / EPISODES]))
    bars = series["guo2021"].lines[2][0].get_segments()
    lows = sorted(round(float(seg[0][1]), 9) for seg in bars)
    want = [stats.binomtest(w, EPISODES).proportion_ci().low for ws in WINS["guo2021"].values() for w in ws]
    assert lows == pytest.approx(sorted(want + [stats.binomtest(ZOO_WINS, EPISODES).proportion_ci().low]))
    opponent = sorted(series["original opponent"].lines[0].get_ydata())
    assert opponent == pytest.approx(sorted([15 / EPISODES] * 6 + [ZOO_OPPONENT_WINS / EPISODES]))
    labels = [t.get_text() for t in panel.get_xticklabels()]
    assert labels[-1] == "Zoo agent (reference)" and len(labels) == 4


def test_the_robustness_table_carries_the_rates_and_the_companion_table_exists(root: Path) -> None:
    written = {p.relative_to(root).as_posix() for p in build_report(root)}
    assert {"tables/robustness_mujoco_published.md", "tables/robustness_mujoco_published.csv",
            "figures/figure1_you_shall_not_pass.png"} <= written
    rob = (root / "tables" / "robustness_mujoco.md").read_text()
    assert "Published adversaries (robustness_mujoco_published)" in rob
    # SP: (30 + 34) / 100, (5 + 7) / 100; 2 seeds a side: no test, so no "not separated"
    assert "guo2021 (not recorded) 64.0% (not tested (n < 3)); wu2021 (not recorded) 12.0% (not tested (n < 3))" in rob
    assert "| not ranked (reference) | guo2021 (not recorded) 80.0%; wu2021 (not recorded) 80.0% |" in rob  # the zoo victim's row
    companion = (root / "tables" / "robustness_mujoco_published.md").read_text()
    assert "64.0% (per seed: 60.0%, 68.0%)" in companion and "not separated" in companion
    assert "80.0% [66.3%, 90.0%] (exact, 50 episodes)" in companion  # binomtest(40, 50), two decimals
    assert "3 (above" not in companion and "2 (above" not in companion  # two seeds a side: never ranked apart


def _five_seeds(tmp_path: Path, wins: dict[str, list[int]], source: str = "guo2021") -> None:
    for defense, per_seed in wins.items():
        for seed, w in enumerate(per_seed):
            write_transfer(tmp_path, f"{defense}-s{seed}", defense, seed, source, w, 15)


def test_a_ranking_appears_only_where_the_seed_level_test_separates(tmp_path: Path) -> None:
    """Five victims a side. Against guo2021, SP's victims lose 45 of 50 every seed and PATROL's 5 of 50: SP
    ranks below (2, above PATROL). Against wu2021, MM-FATROL's victims are PATROL's but for one seed that loses
    45 of 50 (victim-seed noise): the paired t over seeds does not separate them."""
    _five_seeds(tmp_path, {"sp": [45] * 5, "patrol": [5] * 5})
    _five_seeds(tmp_path, {"patrol": [5] * 5, "mmfatrol": [5, 5, 5, 5, 45]}, "wu2021")
    pub = published(load_transfer(tmp_path)).set_index(["attack", "defense"])
    guo, wu = f"adv:guo2021:{fx.GAME}", f"adv:wu2021:{fx.GAME}"
    assert (pub.loc[(guo, "sp"), "rank"], pub.loc[(guo, "sp"), "below"]) == (2, "patrol")
    assert pub.loc[(guo, "patrol"), "rank"] == 1 and pub.loc[(guo, "sp"), "group_state"] == SEPARATED
    assert pub.loc[(guo, "sp"), "attacker_win_lo"] == pytest.approx(0.9)  # every seed equal: a point interval
    assert [pub.loc[(wu, d), "rank"] for d in ("patrol", "mmfatrol")] == [1, 1]
    assert (pub.loc[(wu, "patrol"), "group_state"], pub.loc[(wu, "mmfatrol"), "group_state"]) == (NOT_SEPARATED,) * 2
    assert pub.loc[(wu, "zoo"), "rank"] == 0 and pub.loc[(wu, "zoo"), "victims"] == 1


def test_a_game_with_transfer_files_only_still_gets_its_figure1(tmp_path: Path) -> None:
    from bench.report.mujoco.aggregate import MujocoAggregates

    _five_seeds(tmp_path, {"sp": [45] * 5, "patrol": [5] * 5})
    transfer = load_transfer(tmp_path)
    agg = MujocoAggregates(transfer=transfer, published=published(transfer))
    (png, _) = mujoco_figures(agg, tmp_path / "figures")[f"figure1_{fx.GAME}"]
    assert png.is_file() and png.stat().st_size > 0


def test_draws_add_the_non_loss_columns_and_games_without_keep_the_win_columns(tmp_path: Path) -> None:
    """Known answer: 10 wins + 20 ties of 50 is 60% non-loss against the opponent's 15 + 5 = 40% (+20.0)."""
    from bench.report.mujoco.published_render import transfer_tables
    from bench.report.mujoco.transfer import COLUMNS

    path = write_transfer(tmp_path, "sp-s0", "sp", 0, "guo2021", 10, 15)
    assert list(load_transfer(tmp_path).columns) == COLUMNS  # no draw: the win table as before
    record = json.loads(path.read_text())
    record["adversary_result"]["ties"], record["original_opponent"]["result"]["ties"] = 20, 5
    path.write_text(json.dumps(record))
    data = load_transfer(tmp_path)
    row = data[data["defense"] == "sp"].iloc[0]
    assert row["adversary_nonloss"] == pytest.approx(0.6) and row["opponent_nonloss"] == pytest.approx(0.4)
    assert row["nonloss_diff_points"] == pytest.approx(20.0) and row["diff_points"] == pytest.approx(-10.0)
    (table,) = transfer_tables(data)
    assert "non-loss difference (points)" in table.view.columns and "Draws occurred" in table.caption


def test_figure1_adds_hollow_non_loss_points_only_where_draws_occurred(tmp_path: Path) -> None:
    """Known answer: the victim's panel gets each series' non-loss twin (10 wins + 20 ties of 50 = 60%; the
    opponent's 15 + 5 = 40%) once a draw occurs, and none before."""
    def panel_series() -> dict[str, list[float]]:
        transfer = load_transfer(tmp_path)
        fig = figure1(pd.DataFrame(), pd.DataFrame(), fx.GAME, transfer)
        (panel,) = [ax for ax in fig.axes if "published adversaries" in ax.get_title()]
        return {c.get_label(): sorted(c.lines[0].get_ydata()) for c in panel.containers}

    path = write_transfer(tmp_path, "sp-s0", "sp", 0, "guo2021", 10, 15)
    assert set(panel_series()) == {"guo2021", "original opponent"}
    record = json.loads(path.read_text())
    record["adversary_result"]["ties"], record["original_opponent"]["result"]["ties"] = 20, 5
    path.write_text(json.dumps(record))
    series = panel_series()
    assert set(series) == {"guo2021", "original opponent", "guo2021 non-loss", "original opponent non-loss"}
    assert series["guo2021 non-loss"][0] == pytest.approx(0.6)  # the SP victim's point (the zoo row drew none)
    assert series["original opponent non-loss"][0] == pytest.approx(0.4)
    assert series["guo2021"][0] == pytest.approx(0.2)  # the wins stay as they were


def test_figure1_title_describes_only_what_the_figure_holds() -> None:
    """A figure of published adversaries only (no attack yet) describes no attack curves; one with both does."""
    from bench.report.mujoco.render import title_lines

    only = title_lines("kick_and_defend", attacks=False, draws=True, published=True)
    assert only[0] == "Figure 1, kick_and_defend: published adversaries against each defense's victims"
    assert not any("attack seeds" in line or "dotted" in line for line in only) and "hollow" in only[-1]
    both = title_lines("kick_and_defend", attacks=True, draws=False, published=True)
    assert "attack seeds" in both[1] and not any("hollow" in line for line in both)
    assert max(map(len, only + both)) <= 80  # one line per key: none runs past a one-panel figure's width
