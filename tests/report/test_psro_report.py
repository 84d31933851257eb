"""The games 6-7 table (PSRO's mixtures vs pure outputs) on hand-made frames with closed-form answers."""
import math

import pandas as pd
import pytest

from bench.report.euclidean.psro import games67, verdict, view


def frames(psro_x: list[float], patrol_seeds: int = 5, mm_seeds: int = 1):
    """Game 6 and 7 runs: PATROL / MM-FATROL output the pure pairs (6, 0) and (1, 0); PSRO rows carry their
    mixture's exploitability (x as given, y = 0)."""
    runs, metrics = [], []

    def add(game, defense, seed, k, row):
        rid = f"{game}__{defense}__K{k}__s{seed}"
        runs.append({"run_id": rid, "game": game, "defense": defense, "seed": seed, "K": k,
                     "final_updates": 500.0 if defense == "psro" else 3200.0})
        metrics.append({"run_id": rid, "iteration": 0, "out_0_action": 0.0, "out_1_action": 0.5})  # overwritten
        metrics.append({"run_id": rid, "iteration": 9, **row})

    for game, pair in (("euclidean_6", (6.0, 0.0)), ("euclidean_7", (1.0, 0.0))):
        for s in range(patrol_seeds):
            add(game, "patrol", s, 4, {"out_0_action": pair[0], "out_1_action": pair[1]})
        add(game, "patrol", 0, 2, {"out_0_action": -50.0, "out_1_action": 50.0})  # a K-sweep run: left out
        for s in range(mm_seeds):
            add(game, "mmfatrol", s, 4, {"out_0_action": pair[0], "out_1_action": pair[1]})
        for s, x in enumerate(psro_x):
            add(game, "psro", s, 6, {"out_0_action": 0.3, "out_1_action": 0.0, "mixed_exploit_x": x,
                                     "mixed_exploit_y": 0.0})
    return pd.DataFrame(runs), pd.DataFrame(metrics)


def test_pure_outputs_are_scored_against_the_mixed_value():
    table = games67(*frames([0.1, 0.2, 0.3, 0.15, 0.25]), resamples=200).set_index(["game", "defense"])
    # game 6 at (6, 0): max_y f(6, y) = -108 and min_x f(x, 0) = -147500, against V* = -22500
    six = table.loc[("euclidean_6", "patrol")]
    assert six["seeds"] == 5
    assert six["x_mean"] == pytest.approx(22392, rel=1e-6) and six["y_mean"] == pytest.approx(125000, rel=1e-6)
    assert six["x_lo"] == six["x_mean"] == six["x_hi"]  # identical seeds: a zero-width interval is the truth here
    # game 7 at (1, 0): max_y -(y - 1)^2 = 0 and min_x (x^2 - 1)^2 - x^2 = -5/4, against V* = -5/4
    seven = table.loc[("euclidean_7", "patrol")]
    assert seven["x_mean"] == pytest.approx(1.25, abs=1e-6) and seven["y_mean"] == pytest.approx(0.0, abs=1e-6)
    psro = table.loc[("euclidean_7", "psro")]
    assert psro["x_mean"] == pytest.approx(0.2) and psro["x_lo"] < 0.2 < psro["x_hi"]
    assert psro["updates_mean"] == 500 and seven["updates_mean"] == 3200
    assert psro["vs_patrol_pairs"] == 5 and psro["vs_patrol_diff"] == pytest.approx(0.2 - 1.25, abs=1e-6)
    assert psro["vs_patrol_hi"] < 0
    mm = table.loc[("euclidean_7", "mmfatrol")]
    assert mm["seeds"] == 1 and math.isnan(mm["x_lo"])


def test_the_notes_say_which_way_it_comes_out():
    table = games67(*frames([0.1, 0.2, 0.3, 0.15, 0.25]), resamples=200)
    rec = table[(table["game"] == "euclidean_7") & (table["defense"] == "psro")].iloc[0].to_dict()
    assert verdict(rec, "patrol") == "lower than PATROL (interval excludes 0)"
    assert verdict(rec, "mmfatrol").startswith("n < 5 pairs, no interval: lower than MM-FATROL")
    worse = games67(*frames([5.0, 6.0, 7.0, 5.5, 6.5]), resamples=200)
    rec = worse[(worse["game"] == "euclidean_7") & (worse["defense"] == "psro")].iloc[0].to_dict()
    assert verdict(rec, "patrol") == "higher than PATROL (interval excludes 0)"
    frame, caption, notes = view(table)
    assert "147,392 (n < 5; per seed: 147,392)" in frame[frame["Method"] == "MM-FATROL"].iloc[0]["NashConv"]
    assert any(n.startswith("euclidean_7: PSRO's mixture is lower than PATROL") for n in notes)
    assert "mixed value" in caption
    four = games67(*frames([0.1, 0.2, 0.3, 0.4], patrol_seeds=4), resamples=200).set_index(["game", "defense"])
    assert math.isnan(four.loc[("euclidean_7", "psro"), "x_lo"])  # 4 seeds: no interval, however it varies


def test_no_psro_runs_gives_no_psro_verdict():
    runs, metrics = frames([])
    table = games67(runs, metrics, resamples=200)
    assert set(table["defense"]) == {"patrol", "mmfatrol"}
    assert view(table)[2] == ()
