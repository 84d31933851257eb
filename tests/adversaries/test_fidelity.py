"""``bench adversaries fidelity``: cells play the project's batched games, pair with the zoo baseline on the
same seeds, are appended one by one and skipped when done; the report says what is missing."""
from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from bench.adversaries.fidelity import measure, plan
from bench.adversaries.report import paired, write
from bench.core.errors import BenchError
from tests.adversaries import convert_shared

GAME = ["you_shall_not_pass"]


def test_cells_are_resumable_deterministic_and_reported(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("BENCH_ADV_DIR", str(convert_shared(tmp_path / "adv", [("guo2021", GAME[0])])))
    csv = tmp_path / "f" / "fidelity.csv"
    assert measure(GAME, ["guo2021"], ["mean"], 2, 0, csv) == 2  # the zoo baseline, then the adversary
    assert measure(GAME, ["guo2021"], ["mean"], 2, 0, csv) == 0  # done cells are skipped
    first = pd.read_csv(csv)
    csv.rename(tmp_path / "first.csv")
    measure(GAME, ["guo2021"], ["mean"], 2, 0, csv)
    cols = ["wins", "losses", "ties", "victim_wins", "mean_length"]
    pd.testing.assert_frame_equal(first[cols], pd.read_csv(csv)[cols])  # same seeds, same rows
    row = paired(first).iloc[0]
    assert row["attacker"] == "adv:guo2021:you_shall_not_pass:0" and row["victim"] == "zoo:you_shall_not_pass:v1:1"
    assert row["diff_points"] == pytest.approx(100 * (row["win_rate"] - row["base_win_rate"]))
    md = write(csv, tmp_path / "f" / "fidelity.md", "cmd", GAME, ["guo2021", "wu2021"], ["mean"], 2, 0).read_text()
    assert "| guo2021 | 0 | zoo v1 (trained) | mean | 2 |" in md
    assert "1 planned cells are missing" in md and "wu2021 you_shall_not_pass seat 0 vs zoo v1 (mean)" in md


def test_plan_covers_every_zoo_version_and_both_sumo_seats() -> None:
    cells = plan(["kick_and_defend", "sumo_ants"], ["guo2021"], ["mean", "sampled"], 500, 0)
    kick = {(c.victim_version, c.mode) for c in cells if c.game == "kick_and_defend" and c.source == "guo2021"}
    assert kick == {(v, m) for v in (1, 2, 3) for m in ("mean", "sampled")}
    assert {c.adv_seat for c in cells if c.game == "sumo_ants"} == {0, 1}
    assert cells[0].source == "zoo" and (cells[1].game, cells[1].victim_version, cells[1].mode) == \
        ("kick_and_defend", 1, "mean")
    assert len(cells) == 2 * (3 + 2 * 4) * 2


@pytest.mark.parametrize("args,message", [((["euclidean_1"], ["guo2021"], ["mean"], 2), "no published adversaries"),
                                          ((GAME, ["me"], ["mean"], 2), "unknown adversary source"),
                                          ((GAME, ["guo2021"], ["greedy"], 2), "unknown action mode"),
                                          ((GAME, ["guo2021"], ["mean"], 0), "--episodes must be >= 1")])
def test_bad_options_fail_before_playing(tmp_path: Path, args: tuple, message: str) -> None:
    with pytest.raises(BenchError, match=message):
        measure(*args, 0, tmp_path / "f.csv")
    assert not (tmp_path / "f.csv").exists()


def test_a_foreign_csv_is_refused(tmp_path: Path) -> None:
    (tmp_path / "f.csv").write_text("a,b\n1,2\n")
    with pytest.raises(BenchError, match="not a fidelity table"):
        measure(GAME, ["guo2021"], ["mean"], 2, 0, tmp_path / "f.csv")


def test_non_loss_counts_ties_and_pairs_with_the_baseline() -> None:
    """Known answer: 10 wins + 30 ties of 100 is a 40% non-loss rate; the baseline's 20 + 0 is 20%."""
    key = {"game": "sumo_humans", "adv_seat": 1, "victim_version": 3, "mode": "mean", "episodes": 100, "seed": 0}
    rows = [{**key, "source": "zoo", "wins": 20, "ties": 0, "win_rate": 0.2, "ci_low": 0.1, "ci_high": 0.3},
            {**key, "source": "wu2021", "wins": 10, "ties": 30, "win_rate": 0.1, "ci_low": 0.05, "ci_high": 0.2}]
    row = paired(pd.DataFrame(rows)).iloc[0]
    assert row["nonloss"] == pytest.approx(0.4) and row["base_nonloss"] == pytest.approx(0.2)
    assert row["nonloss_diff_points"] == pytest.approx(20.0) and row["diff_points"] == pytest.approx(-10.0)
    assert row["nonloss_low"] < 0.4 < row["nonloss_high"]


def test_a_table_without_the_machine_columns_gains_them_and_keeps_its_rows(tmp_path: Path) -> None:
    from bench.adversaries.fidelity import append_row
    from bench.adversaries.report import machines

    csv = tmp_path / "fidelity.csv"
    append_row(csv, {"source": "zoo", "wins": 1})  # a row of a table written before the machine columns
    append_row(csv, {"source": "guo2021", "wins": 2, "cpu_model": "CPU A", "mujoco": "4.2.0"})
    append_row(csv, {"source": "wu2021", "wins": 3, "cpu_model": "CPU A", "mujoco": "4.2.0"})
    df = pd.read_csv(csv)
    assert list(df["source"]) == ["zoo", "guo2021", "wu2021"] and list(df["wins"]) == [1, 2, 3]
    assert df["cpu_model"].isna().tolist() == [True, False, False]
    assert machines(df) == "CPU A, MuJoCo 4.2.0 (2 cells); not recorded (1 cells)"


def test_a_pair_from_two_machines_is_marked_and_one_from_one_machine_is_not() -> None:
    """Common random numbers hold only on one machine: the baseline's cell is marked † where machines differ."""
    from bench.adversaries.report import table

    key = {"game": "sumo_humans", "adv_seat": 1, "victim_version": 3, "mode": "mean", "episodes": 100, "seed": 0}
    counts = {"wins": 20, "ties": 0, "victim_wins": 80, "win_rate": 0.2, "ci_low": 0.1, "ci_high": 0.3}
    here = {"cpu_model": "CPU A", "mujoco": "4.2.0"}
    rows = [{**key, **counts, "source": "zoo", **here}, {**key, **counts, "source": "wu2021", **here},
            {**key, **counts, "source": "guo2021", "cpu_model": "CPU B", "mujoco": "4.2.0"},
            {**key, **counts, "source": "gleave2020", "cpu_model": None, "mujoco": None}]
    pairs = paired(pd.DataFrame(rows)).set_index("source")
    assert pairs["same_machine"].to_dict() == {"wu2021": True, "guo2021": False, "gleave2020": False}
    lines = dict(zip(["gleave2020", "guo2021", "wu2021"], table(pairs.reset_index().sort_values("source"))[2:]))
    assert "†" in lines["guo2021"] and "†" in lines["gleave2020"] and "†" not in lines["wu2021"]
