"""bench report on fabricated run folders: known answers for the aggregation, the files it writes, its errors.

The fixture writes run folders in the store's layout (``config.json``, ``metrics.csv``, ``timings.csv``,
``summary.json`` shaped like ``defenses.measure.summary``, ``attacks/<name>/{summary.json,curve.csv}``) with costs
chosen by hand, so every expected number below is computed from the fixture's inputs, not from the report.
"""
from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest

from bench.core.errors import BenchError
from bench.core.schedule import policy_updates, theorem1_bound
from bench.report.build import build_report, load, summarise
from bench.report.euclidean.aggregate import k_sweep, robustness, table1
from bench.report.euclidean.curves import convergence
from bench.report.basics import mean_std
from bench.report.paired import split_values

PATIENCE = 3
TOL = 0.05
Attack = tuple[str, int, int, float, int]
"""(attack, victim_player, seed, achieved_gap, curve steps)."""


# -- fixture generator ---------------------------------------------------------------------------------
def _step_updates(defense: str, t: int, k: int, c: int, a: int, m: int | None, step: int | None) -> int:
    if step is not None:
        return step
    if defense == "mmfatrol":
        return policy_updates(t, c, a, m, k)
    return 2 * k if defense == "patrol" else 2


def _rows(defense: str, k: int, iterations: int, at: int | None, sched: tuple[int, int, int | None],
          step: int | None, gaps: tuple[float, float]) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """Metric and timing rows: in tolerance for the last PATIENCE iterations up to ``at``; wall = 0.01 s/update."""
    rows, timings, updates = [], [], 0
    for t in range(iterations):
        updates += _step_updates(defense, t, k, *sched, step)
        in_tol = at is not None and t > at - PATIENCE
        distance = 0.02 if in_tol else 0.5 / (1 + 0.1 * t) + 0.1
        rows.append({"iteration": t, "kind": "full", "updates": updates, "train_samples": 100 * updates,
                     "eval_samples": 16 * (t + 1), "out_0": 0, "out_1": 0, "value_0": 0.0, "value_1": 0.0,
                     "distance": distance, "gap_x": gaps[0], "gap_y": gaps[1], "in_tol": in_tol})
        timings.append({"iteration": t, "wall_s": 0.01 * updates, "train_s": 0.008 * updates, "eval_s": 0.002 * updates})
    return rows, timings


def _write_attacks(folder: Path, attacks: list[Attack]) -> None:
    for name, player, seed, achieved, steps in attacks:
        sub = folder / "attacks" / f"{name}_p{player}_s{seed}"
        sub.mkdir(parents=True)
        (sub / "summary.json").write_text(json.dumps({"attack": name, "victim_player": player, "seed": seed,
                                                      "exploitability": 1.0, "attacker_payoff": achieved,
                                                      "achieved_gap": achieved}))
        curve = [{"step": 100 * i, "attacker_payoff": achieved * (i + 1) / steps, "achieved_gap": achieved * (i + 1) / steps,
                  "attacker_win": 0.5, "victim_win": 0.5, "tie": 0.0} for i in range(steps)]
        pd.DataFrame(curve).to_csv(sub / "curve.csv", index=False)


def write_run(root: Path, game: str, defense: str, seed: int, *, k: int = 4, at: int | None = None,
              at_other: int | None | str = "same", iterations: int | None = None, c: int = 10, a: int = 1, m: int | None = None, step: int | None = None,
              gaps: tuple[float, float] = (0.1, 0.2), attacks: list[Attack] | None = None,
              finished: bool = True) -> Path:
    """One fabricated run folder; ``at`` is the convergence iteration of the method's own output rule (None:
    never converged), ``at_other`` that of the other rule (default: the same)."""
    iterations = iterations or (at + 1 if at is not None else 30)
    at_other = at if at_other == "same" else at_other
    folder = root / "runs" / f"{game}-{defense}-k{k}-s{seed}"
    folder.mkdir(parents=True)
    config = {"game": game, "defense": defense, "seed": seed, "preset": "smoke", "max_iterations": 100,
              "convergence_tol": TOL, "convergence_patience": PATIENCE, "learner": {}, "game_kwargs": {},
              "defense_cfg": {"pool_size": k, "window": c, "acceleration": a, "speed_limit": m}}
    (folder / "config.json").write_text(json.dumps(config))
    rows, timings = _rows(defense, k, iterations, at, (c, a, m), step, gaps)
    pd.DataFrame(rows).to_csv(folder / "metrics.csv", index=False)
    pd.DataFrame(timings).to_csv(folder / "timings.csv", index=False)
    summary: dict[str, Any] = {"game": game, "defense": defense, "seed": seed, "pool_size": k if defense in
                               ("patrol", "mmfatrol") else 1, "iterations": iterations, "converged": at is not None,
                               "converged_at": at, "criterion": {"tol": TOL, "patience": PATIENCE},
                               "final": {**rows[-1], **timings[-1]}}
    def conv(when: int | None) -> dict[str, Any]:
        if when is None:
            return {"converged": False, "converged_at": None}
        return {"converged": True, "converged_at": when,
                "to_convergence": {**rows[when], **timings[when], "iterations": when + 1}}

    own, other = ("maximin", "mean") if defense == "mmfatrol" else ("mean", "maximin")
    summary["rules"] = {own: conv(at), other: conv(at_other)}
    if at is not None:
        summary["to_convergence"] = {**rows[at], **timings[at], "iterations": at + 1}
    if finished:
        (folder / "summary.json").write_text(json.dumps(summary))
    _write_attacks(folder, attacks or [])
    return folder


def table1_case(root: Path) -> None:
    """euclidean_1, 8 updates per PATROL iteration: its mean-best output converges at 20 and 30 iterations and
    never on seed 2 (40 iterations, censored at 320 updates); its maximin output at 15, 25, 35. MM-FATROL (4
    updates per iteration) converges at 10, 20, 30. A K = 2 run and an unfinished run must not count."""
    write_run(root, "euclidean_1", "patrol", 0, at=19, at_other=14, step=8)
    write_run(root, "euclidean_1", "patrol", 1, at=29, at_other=24, step=8)
    write_run(root, "euclidean_1", "patrol", 2, at=None, at_other=34, iterations=40, step=8)
    write_run(root, "euclidean_1", "mmfatrol", 0, at=9, step=4)
    write_run(root, "euclidean_1", "mmfatrol", 1, at=19, step=4)
    write_run(root, "euclidean_1", "mmfatrol", 2, at=29, step=4)
    write_run(root, "euclidean_1", "mmfatrol", 9, k=2, at=2, step=1)
    write_run(root, "euclidean_1", "mmfatrol", 3, at=5, step=1, finished=False)


# -- known answers -----------------------------------------------------------------------------------
def test_mean_std_of_hand_made_numbers() -> None:
    assert mean_std([20.0, 30.0]) == pytest.approx((25.0, math.sqrt(50.0)))
    assert mean_std([7.0]) == (7.0, 0.0)


def test_table1_known_answer_with_a_censored_run_and_the_maximin_control(tmp_path: Path) -> None:
    table1_case(tmp_path)
    data = load(tmp_path)
    assert data.skipped == 1 and len(data.runs) == 7
    row = table1(data.runs).set_index("game").loc["euclidean_1"]
    assert (row["patrol_converged"], row["patrol_seeds"]) == (2, 3)
    assert (row["patrol_maximin_converged"], row["mmfatrol_converged"]) == (3, 3)
    assert row["patrol_updates_mean"] == pytest.approx(240.0)  # (160 + 240 + 320 censored) / 3: counted
    assert row["patrol_maximin_updates_mean"] == pytest.approx(200.0)  # (120 + 200 + 280) / 3
    assert row["mmfatrol_updates_mean"] == pytest.approx(80.0)  # (40 + 80 + 120) / 3
    assert row["total_updates"] == pytest.approx(1 - 80 / 240) and row["total_updates_status"] == "at least"
    assert row["output_rule_updates"] == pytest.approx(1 - 200 / 240)
    assert row["schedule_updates"] == pytest.approx(1 - 80 / 200) and row["schedule_updates_status"] == "exact"
    assert row["schedule_updates_pairs"] == 3
    assert row["total_wall_s"] == pytest.approx(1 - 0.8 / 2.4)
    assert math.isnan(row["schedule_updates_lo"])  # 3 pairs: no interval, the per-seed values instead
    assert split_values(row["schedule_updates_per_seed"]) == pytest.approx([1 - 40 / 120, 1 - 80 / 200, 1 - 120 / 280])
    # MM-FATROL converges at 10, 20, 30 iterations, the control at 15, 25, 35: measured, not arithmetic
    assert row["iterations_diff"] == -5 and split_values(row["iterations_diff_per_seed"]) == [-5, -5, -5]
    assert row["schedule_same_iterations"] == 0 and not row["schedule_updates_arithmetic"]
    assert not row["schedule_no_convergence"] and not row["total_no_convergence"]
    assert bool(row["m_unrestricted"]) and math.isnan(row["theorem1_bound"])  # n/a: the theorem needs a finite m
    assert row["seed_reported"] == "37.3% to 55.6%"


def same_iteration_case(root: Path, converge: bool = True) -> None:
    """euclidean_3: PATROL's two outputs and MM-FATROL converge on the same iteration per seed (12, 20, 16),
    so MM-FATROL's schedule part is its schedule's arithmetic; ``converge=False``: no run converges."""
    for seed, at in enumerate((11, 19, 15)):
        write_run(root, "euclidean_3", "patrol", seed, at=at if converge else None, iterations=at + 1)
        write_run(root, "euclidean_3", "mmfatrol", seed, at=at if converge else None, iterations=at + 1)


def test_same_convergence_iteration_makes_the_schedule_part_arithmetic(tmp_path: Path) -> None:
    same_iteration_case(tmp_path)
    build_report(tmp_path)
    row = table1(load(tmp_path).runs).iloc[0]
    assert row["schedule_same_iterations"] == 3 and bool(row["schedule_updates_arithmetic"])
    assert row["schedule_updates"] == pytest.approx(row["schedule_implied"])  # measured = counted, exactly
    assert not row["schedule_wall_s_arithmetic"]  # wall seconds are measured whatever the iterations
    text = (tmp_path / "tables" / "table1_reductions.md").read_text()
    assert f"{row['schedule_updates'] * 100:.1f}%, schedule arithmetic at the convergence iteration" in text
    assert "0 on every pair (3)" in text and "1 of 1 games (euclidean_3)" in text and "[" not in text.split("\n")[4]


def test_runs_that_never_converged_print_no_convergence(tmp_path: Path) -> None:
    same_iteration_case(tmp_path, converge=False)
    build_report(tmp_path)
    row = table1(load(tmp_path).runs).iloc[0]
    assert row["schedule_no_convergence"] and row["total_no_convergence"]
    reductions = (tmp_path / "tables" / "table1_reductions.md").read_text()
    assert reductions.count("no convergence") >= 4 and "schedule arithmetic at" not in reductions.split("\n")[4]
    assert "at run end" in (tmp_path / "tables" / "table1.md").read_text()


def test_theorem1_uses_configured_speed_limit(tmp_path: Path) -> None:
    write_run(tmp_path, "euclidean_5", "patrol", 0, at=199, at_other=179, step=8)
    write_run(tmp_path, "euclidean_5", "patrol", 1, at=199, at_other=219, iterations=230, step=8)
    write_run(tmp_path, "euclidean_5", "mmfatrol", 0, at=119, c=100, m=10)
    write_run(tmp_path, "euclidean_5", "mmfatrol", 1, at=139, c=100, m=10)
    row = table1(load(tmp_path).runs).iloc[0]
    assert not bool(row["m_unrestricted"]) and row["m"] == 10 and not bool(row["divides"])  # 11 does not divide 100
    assert row["theorem1_bound"] == pytest.approx(theorem1_bound(100, 1, 10, 4, 130.0, 200.0))  # n: the control
    spent = sum(policy_updates(t, 100, 1, 10, 4) for n in (120, 140) for t in range(n))
    assert row["schedule_implied"] == pytest.approx(1 - spent / (2 * 4 * (180 + 220)))  # per pair, summed
    expected = np.mean([sum(policy_updates(t, 100, 1, 10, 4) for t in range(n)) for n in (120, 140)])
    assert row["mmfatrol_updates_mean"] == pytest.approx(expected)


def test_k_sweep_pairs_by_seed_and_counts_unconverged_runs(tmp_path: Path) -> None:
    for k, mm_at in ((2, 4), (3, None)):
        for seed in (0, 1):
            write_run(tmp_path, "euclidean_1", "patrol", seed, k=k, at=9, step=2 * k)
            write_run(tmp_path, "euclidean_1", "mmfatrol", seed, k=k, at=mm_at, step=k)
    write_run(tmp_path, "euclidean_1", "patrol", 0, k=5, at=9, step=10)
    write_run(tmp_path, "euclidean_1", "mmfatrol", 0, k=5, at=4, step=5)
    sweep = k_sweep(load(tmp_path).runs).set_index("K")
    assert sweep.loc[2, "total_updates"] == pytest.approx(1 - (5 * 2) / (10 * 4))
    assert sweep.loc[2, "total_updates_status"] == "exact"
    # never converged: counted at its 30 iterations x 3 updates, so the reduction is a bound, not a dash
    assert sweep.loc[3, "mmfatrol_converged"] == 0 and sweep.loc[3, "total_updates_status"] == "at most"
    assert sweep.loc[3, "total_updates"] == pytest.approx(1 - 90 / 60)
    assert sweep.loc[5, "total_updates_pairs"] == 1 and math.isnan(sweep.loc[5, "total_updates_lo"])


def test_robustness_gaps_and_ppo_attacks(tmp_path: Path) -> None:
    write_run(tmp_path, "euclidean_1", "sp", 0, at=9, gaps=(0.2, 0.4), attacks=[("ppo", 0, 0, 0.1, 3), ("ppo", 1, 0, 0.3, 3)])
    write_run(tmp_path, "euclidean_1", "sp", 1, at=9, gaps=(0.4, 0.8), attacks=[("ppo", 0, 0, 0.2, 3),
                                                                                  ("best_response", 0, 0, 9.0, 3)])
    data = load(tmp_path)
    row = robustness(data.euclidean.runs, data.euclidean.attacks).iloc[0]
    assert row["gap_x_mean"] == pytest.approx(0.3) and row["gap_y_mean"] == pytest.approx(0.6)
    assert row["ppo_gap_p0"] == pytest.approx(0.15) and row["ppo_attacks_p0"] == 2
    assert row["ppo_gap_p1"] == pytest.approx(0.3) and row["ppo_attacks_p1"] == 1


def test_convergence_carries_stopped_runs_forward(tmp_path: Path) -> None:
    write_run(tmp_path, "euclidean_1", "patrol", 0, at=4)
    write_run(tmp_path, "euclidean_1", "patrol", 1, at=None, iterations=12)
    data = load(tmp_path)
    conv = convergence(data.euclidean.metrics, data.euclidean.runs)
    assert len(conv) == 12 and (conv["units"] == 2).all()
    last = conv.iloc[-1]
    assert last["min"] == pytest.approx(0.02)  # the run that stopped at 5 iterations, carried forward
    assert last["max"] == pytest.approx(0.5 / (1 + 0.1 * 11) + 0.1)


# -- end to end and errors ----------------------------------------------------------------------------
def full_results(root: Path) -> None:
    """Two games, main runs with attacks, a K sweep, SP, an unconverged and an unfinished run."""
    for game, c, m in (("euclidean_1", 10, None), ("euclidean_5", 100, 10)):
        for seed in (0, 1):
            attacks: list[Attack] = [("ppo", p, s, 0.1 * (p + 1) + 0.01 * s, 4 + s) for p in (0, 1) for s in (0, 1)]
            write_run(root, game, "sp", seed, at=15 + seed, attacks=attacks)
            for k in (2, 3, 4):
                write_run(root, game, "patrol", seed, k=k, at=30 + 5 * seed, attacks=attacks if k == 4 else None)
                write_run(root, game, "mmfatrol", seed, k=k, at=20 + 3 * seed, c=c, m=m, attacks=attacks if k == 4 else None)
    write_run(root, "euclidean_5", "patrol", 7, at=None, iterations=50)
    write_run(root, "euclidean_5", "patrol", 8, at=None, finished=False)


def test_build_report_writes_every_file(tmp_path: Path) -> None:
    full_results(tmp_path)
    written = build_report(tmp_path)
    names = {p.relative_to(tmp_path).as_posix() for p in written}
    tables = {f"tables/{s}.{e}" for s in ("table1", "table1_reductions", "robustness", "k_sweep")
              for e in ("md", "csv", "tex")}
    tables |= {f"tables/{s}_seeds.csv" for s in ("table1", "table1_reductions", "k_sweep")}
    figures = {f"figures/{s}.{e}" for s in ("figure2_k_sweep", "convergence", "attack_curves") for e in ("png", "pdf")}
    assert names == tables | figures | {"tables/report.md", "index.html", "euclidean.html"}
    assert all(p.is_file() and p.stat().st_size > 0 for p in written)
    report = (tmp_path / "tables" / "report.md").read_text()
    assert "within 5% of the domain half-width for 3 consecutive iterations" in report
    assert "../figures/figure2_k_sweep.png" in report and "1 unfinished runs skipped" in report
    assert "PATROL" in report and "MM-FATROL" in report and "37.3% to 55.6%" in report
    assert "PATROL, maximin output (control)" in (tmp_path / "tables" / "table1.md").read_text()
    assert "n/a (m unrestricted)" in (tmp_path / "tables" / "table1_reductions.md").read_text()
    assert r"\begin{tabular}" in (tmp_path / "tables" / "table1.tex").read_text()
    t1 = pd.read_csv(tmp_path / "tables" / "table1.csv")
    assert list(t1["game"]) == ["euclidean_1", "euclidean_5"] and list(t1["patrol_seeds"]) == [2, 3]


def test_bench_report_defaults_to_results_root(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The command reads BENCH_RESULTS once and passes it down (``build_report`` itself has no default)."""
    from bench.cli.report import report

    table1_case(tmp_path)
    monkeypatch.setenv("BENCH_RESULTS", str(tmp_path))
    report(None, False)
    assert (tmp_path / "tables" / "report.md").is_file()


def test_summarise_is_pure_on_loaded_frames(tmp_path: Path) -> None:
    table1_case(tmp_path)
    data = load(tmp_path)
    before = data.runs.copy()
    first, second = summarise(data), summarise(data)
    pd.testing.assert_frame_equal(first.euclidean.table1, second.euclidean.table1)
    pd.testing.assert_frame_equal(data.runs, before)


def test_no_finished_runs_is_an_error(tmp_path: Path) -> None:
    with pytest.raises(BenchError, match="no finished runs under"):
        build_report(tmp_path)
    write_run(tmp_path, "euclidean_1", "patrol", 0, at=3, finished=False)
    with pytest.raises(BenchError, match=r"no finished runs under .*1 unfinished"):
        build_report(tmp_path)


@pytest.mark.parametrize("text", ["{not json", json.dumps({"game": "euclidean_1"})])
def test_corrupt_summary_names_the_file(tmp_path: Path, text: str) -> None:
    folder = write_run(tmp_path, "euclidean_1", "patrol", 0, at=3)
    (folder / "summary.json").write_text(text)
    with pytest.raises(BenchError, match=r"corrupt file .*summary\.json"):
        build_report(tmp_path)


def test_corrupt_attack_summary_names_the_file(tmp_path: Path) -> None:
    folder = write_run(tmp_path, "euclidean_1", "patrol", 0, at=3, attacks=[("ppo", 0, 0, 0.1, 2)])
    (folder / "attacks" / "ppo_p0_s0" / "summary.json").write_text("[")
    with pytest.raises(BenchError, match=r"corrupt file .*ppo_p0_s0.*summary\.json"):
        load(tmp_path)


def test_mixed_mmfatrol_schedules_are_an_error(tmp_path: Path) -> None:
    write_run(tmp_path, "euclidean_1", "patrol", 0, at=9)
    write_run(tmp_path, "euclidean_1", "mmfatrol", 0, at=9, c=10)
    write_run(tmp_path, "euclidean_1", "mmfatrol", 1, at=9, c=20)
    with pytest.raises(BenchError, match="mix schedules"):
        table1(load(tmp_path).runs)


def test_latex_without_jinja2_falls_back_to_plain_tabular(monkeypatch: pytest.MonkeyPatch) -> None:
    from bench.report.writers import tabular
    monkeypatch.setitem(sys.modules, "jinja2", None)  # makes ``import jinja2`` raise ImportError
    text = tabular(pd.DataFrame({"Game": ["euclidean_1"], "Gap": ["0.1 ± 0.02"]}))
    assert text.startswith(r"\begin{tabular}{ll}") and r"euclidean\_1 & 0.1 $\pm$ 0.02 \\" in text


def test_a_folder_of_zoo_victim_attacks_alone_gets_its_report(tmp_path: Path) -> None:
    """No run, one finished attack on the zoo runner: Figure 1 and the robustness table still come out; an
    attack in flight alone (no summary) is still 'no finished runs'."""
    from tests.report.mujoco_fixture import write_attack

    folder = tmp_path / "attacks" / "zoo_you_shall_not_pass_v1"
    folder.mkdir(parents=True)
    (folder / "sb3_ppo_p1_s0__d1").mkdir()
    with pytest.raises(BenchError, match="no finished runs under"):
        build_report(tmp_path)
    write_attack(folder, "sb3_ppo_p1_s1__d1", {
        "attack": "sb3_ppo", "objective": "own", "victim_seat": 1, "attack_seed": 1, "baseline_win": 0.44,
        "defense": "zoo", "game": "you_shall_not_pass", "samples": 2000, "train_s": 4.0, "eval_s": 1.0},
        [0.02, 0.1, 0.5])
    written = {p.relative_to(tmp_path).as_posix() for p in build_report(tmp_path)}
    assert {"figures/figure1_you_shall_not_pass.png", "tables/robustness_mujoco.md"} <= written
    assert "50.0%" in (tmp_path / "tables" / "robustness_mujoco.md").read_text()
