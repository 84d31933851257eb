"""The positive control's table: rates with exact intervals, the paired difference by episode, McNemar's test,
the pooled seeds; and its plan, zoo victim first, cheapest game first."""
from __future__ import annotations

from pathlib import Path

import pytest

from bench.core.errors import BenchError
from bench.literature.control import cells, compare, table, victim_spec, write_report


def _record(name: str, outcomes: str) -> dict:
    wins = outcomes.count("w")
    return {"game": "you_shall_not_pass", "adversary": "guo2021", "victim_name": name,
            "victim": victim_spec("you_shall_not_pass", name), "episodes": len(outcomes), "wins": wins,
            "ties": outcomes.count("t"), "adv_outcomes": outcomes, "seconds": 1.0, "load_1min": 0.0,
            "git_commit": "x", "cpu_model": "test"}


def test_paired_difference_and_mcnemar_count_episodes_by_seed() -> None:
    zoo = _record("zoo", "w" * 10 + "l" * 10)
    ret = _record("guo2021:0", "l" * 9 + "w" + "l" * 9 + "w")  # wins episode 9 (as the zoo) and episode 19
    out = compare(zoo, [ret])
    assert out["diff_points"] == pytest.approx(40.0) and out["discordant"] == "9/1"
    assert out["mcnemar_p"] == pytest.approx(2 * 11 / 2 ** 10)  # two-sided: P(X >= 9) + P(X <= 1), X ~ Bin(10, 1/2)
    assert out["diff_low"] < 40 < out["diff_high"]
    elsewhere = _record("guo2021:0", "l" * 18 + "ww")
    assert compare(zoo, [elsewhere])["discordant"] == "10/2"  # same rate, other episodes: pairing by episode


def test_table_pools_the_seeds_and_write_report_needs_cells(tmp_path: Path) -> None:
    recs = [_record("zoo", "w" * 8 + "l" * 2)] + [_record(f"guo2021:{s}", "w" * s + "l" * (10 - s)) for s in (0, 1, 2)]
    df = table(recs)
    assert list(df["victim"])[0] == "zoo:you_shall_not_pass:v1:1" and len(df) == 5
    pooled = df.iloc[-1]
    assert pooled["victim"].startswith("retrained, 3 seeds") and pooled["adv_win_rate"] == pytest.approx(0.1)
    assert pooled["diff_points"] == pytest.approx(70.0)
    with pytest.raises(BenchError, match="no cells"):
        write_report(tmp_path, 500, 0, "sampled")


def test_plan_puts_the_zoo_victim_first_and_refuses_unknown_names() -> None:
    plan = cells(["sumo_ants"], ["guo2021"])
    assert plan[0] == ("sumo_ants", "guo2021", "zoo") and len(plan) == 4
    with pytest.raises(BenchError, match="no retrained victims"):
        cells(["rock_paper_scissors"])
    with pytest.raises(BenchError, match="no victims retrained against"):
        cells(["sumo_ants"], ["wu2021"])


def test_crossplay_plan_pairs_minimax_and_selfplay_both_ways() -> None:
    from bench.literature.crossplay import plan

    cells_ = plan(("you_shall_not_pass",))
    assert len(cells_) == 2 + 2 * 3
    assert ("you_shall_not_pass", "zoo:you_shall_not_pass:v1:0", "lit:retrained:you_shall_not_pass:guo2021:0:1") \
        in cells_
    mm, sp = "lit:patrol2023:you_shall_not_pass:minimax", "lit:patrol2023:you_shall_not_pass:selfplay"
    assert {(o, v) for _, o, v in cells_} >= {(f"{sp}:0", f"{mm}:1"), (f"{mm}:0", f"{sp}:1"), (f"{mm}:0", f"{mm}:1")}
    with pytest.raises(BenchError, match="unknown game"):
        plan(("chess",))
