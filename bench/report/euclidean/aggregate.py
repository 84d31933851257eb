"""The Euclidean aggregation: tidy frames in, numeric result frames out (no I/O, no plotting, no formatting).

Every statistic of the Euclidean tables and figures is computed here (or in ``curves`` and ``psro`` beside
it), once, so it can be checked against hand-made runs. Table 1 compares three *arms* paired by seed: PATROL
(its own mean-best output), PATROL judged by the maximin output (the control: same training, MM-FATROL's
output rule), and MM-FATROL. So MM-FATROL's reduction splits
into the part its output rule explains (control vs PATROL) and the part its update schedule explains
(MM-FATROL vs control). Unconverged runs are counted at their budget (``bench.report.paired``), never
dropped. The seed paper's Theorem 1 bound sits beside the reduction its schedule implies exactly.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Iterable

import numpy as np
import pandas as pd

from bench.core.errors import BenchError
from bench.core.schedule import theorem1_bound
from bench.report.arithmetic import schedule_of, update_arithmetic
from bench.report.basics import defense_key, game_key, mean_std
from bench.report.euclidean.curves import MAIN_K, SWEEP_DEFENSES, attack_curves, convergence, main_runs
from bench.report.euclidean.load import EuclideanData
from bench.report.euclidean.psro import games67
from bench.report.paired import BOOTSTRAP_SEED, RESAMPLES, join_values, paired_difference, paired_reduction
from bench.report.runs import COSTS

SEED_REPORTED = "37.3% to 55.6%"
"""The seed paper's Table 1 reduction range, quoted as text beside our measurement (never computed)."""
ARMS: dict[str, tuple[str, str]] = {"patrol": ("patrol", "mean"), "patrol_maximin": ("patrol", "maximin"),
                                    "mmfatrol": ("mmfatrol", "maximin")}
"""Table 1's arms: (defense whose runs it reads, output rule that judges convergence)."""
COMPARISONS: dict[str, tuple[str, str]] = {"total": ("mmfatrol", "patrol"), "output_rule": ("patrol_maximin", "patrol"),
                                           "schedule": ("mmfatrol", "patrol_maximin")}
"""Reductions 1 - cost(a) / cost(b): MM-FATROL's whole reduction, and its two parts."""
COMPARED_COSTS = ("updates", "wall_s")


@dataclass(frozen=True)
class EuclideanAggregates:
    """Everything the Euclidean renderer draws or tabulates; numeric, so the CSV files keep full precision."""

    table1: pd.DataFrame
    robustness: pd.DataFrame
    k_sweep: pd.DataFrame
    convergence: pd.DataFrame
    attack_curves: pd.DataFrame
    criteria: list[tuple[float, int]]
    psro: pd.DataFrame = field(default_factory=pd.DataFrame)
    """Games 6-7: PSRO's mixtures vs PATROL's and MM-FATROL's outputs (``bench.report.euclidean.psro``)."""
    seeds: dict[str, pd.DataFrame] = field(default_factory=dict)
    """Per table stem, the per-seed values behind it (written to ``<stem>_seeds.csv``)."""


# -- ordering and selection ------------------------------------------------------------------------
def games(frame: pd.DataFrame) -> list[str]:
    return sorted({str(g) for g in frame["game"]}, key=game_key) if "game" in frame else []


def criteria(runs: pd.DataFrame) -> list[tuple[float, int]]:
    """The distinct convergence criteria (tol, patience) of the runs, for the tables' caption."""
    if runs.empty:
        return []
    pairs = {(float(t), int(p)) for t, p in zip(runs["tol"], runs["patience"]) if not (pd.isna(t) or pd.isna(p))}
    return sorted(pairs)


# -- Table 1 -----------------------------------------------------------------------------------------
def arm_costs(frame: pd.DataFrame, arm: str) -> pd.DataFrame:
    """One arm's runs indexed by seed: ``censored`` and, per cost, the cost to convergence under the arm's
    rule, or the run's final cost where it never converged (a lower bound of the true cost)."""
    defense, rule = ARMS[arm]
    sub = frame[frame["defense"] == defense]
    if f"{rule}_converged" not in sub.columns:
        raise BenchError(f"{defense} runs of {frame['game'].iloc[0]} predate per-rule convergence; rerun them")
    done = sub[f"{rule}_converged"].astype(bool).to_numpy()
    out = pd.DataFrame({"seed": sub["seed"].astype(int).to_numpy(), "censored": ~done})
    for cost in COSTS:
        out[cost] = np.where(done, sub[f"{rule}_conv_{cost}"].to_numpy(dtype=float), sub[f"final_{cost}"].to_numpy(dtype=float))
    if out["seed"].duplicated().any():
        raise BenchError(f"{defense} has several runs per seed on {frame['game'].iloc[0]}; pairing needs one")
    return out.set_index("seed").sort_index()


def arm_fields(arm: str, costs: pd.DataFrame) -> dict[str, Any]:
    """Converged/total and mean ± std of every cost over all seeds, censored runs at their budget."""
    row: dict[str, Any] = {f"{arm}_converged": int((~costs["censored"]).sum()), f"{arm}_seeds": len(costs)}
    for cost in COSTS:
        row[f"{arm}_{cost}_mean"], row[f"{arm}_{cost}_std"] = mean_std(costs[cost])
    return row


NO_CONVERGENCE_SHARE = 0.5
"""A comparison whose arm converged in fewer than this share of its paired seeds is "no convergence": a ratio
of costs at budget is not a reduction to convergence."""


def comparison_fields(arms: dict[str, pd.DataFrame], resamples: int, seed: int) -> dict[str, Any]:
    """Every paired reduction of Table 1 (or Figure 2) between arms that share seeds, with what makes each
    readable: ``_same_iterations`` (pairs whose arms converged on the same iteration: there the update
    reduction is the schedule's arithmetic, exact, with no interval) and ``_no_convergence``."""
    row: dict[str, Any] = {}
    for name, (a, b) in COMPARISONS.items():
        seeds = arms[a].index.intersection(arms[b].index)
        ca, cb = arms[a].loc[seeds], arms[b].loc[seeds]
        same = int((ca["iterations"].to_numpy() == cb["iterations"].to_numpy()).sum())
        converged = min(int((~ca["censored"]).sum()), int((~cb["censored"]).sum()))
        row[f"{name}_same_iterations"] = same
        row[f"{name}_no_convergence"] = bool(len(seeds) == 0 or converged < NO_CONVERGENCE_SHARE * len(seeds))
        for cost in COMPARED_COSTS:
            res = paired_reduction(ca[cost].to_numpy(), cb[cost].to_numpy(), ca["censored"].to_numpy(),
                                   cb["censored"].to_numpy(), resamples, seed)
            row.update(res.fields(f"{name}_{cost}"))
            row[f"{name}_{cost}_arithmetic"] = bool(cost == "updates" and len(seeds) and same == len(seeds))
    return row


def iteration_fields(arms: dict[str, pd.DataFrame], resamples: int, seed: int) -> dict[str, Any]:
    """The measured thing behind the schedule part: iterations to convergence of MM-FATROL and of its control,
    paired by seed, and their difference (mean, interval from ``MIN_PAIRS`` pairs where it varies, per seed)."""
    mm, ctl = arms["mmfatrol"], arms["patrol_maximin"]
    seeds = mm.index.intersection(ctl.index)
    a, b = mm.loc[seeds, "iterations"].to_numpy(), ctl.loc[seeds, "iterations"].to_numpy()
    mean, lo, hi = paired_difference(a, b, resamples, seed)
    return {"iterations_diff": mean, "iterations_diff_lo": lo, "iterations_diff_hi": hi,
            "iterations_diff_pairs": len(seeds), "iterations_diff_per_seed": join_values(a - b),
            "iterations_mmfatrol_per_seed": join_values(a), "iterations_control_per_seed": join_values(b)}


def paired_arithmetic(sched: tuple[int, int, int | None] | None, k: int, mm: pd.DataFrame,
                      control: pd.DataFrame) -> float:
    """The update reduction of MM-FATROL's schedule by counting alone, at each pair's convergence iterations
    (``bench.report.arithmetic``); where r_i = n_i on every pair it is exactly the measured schedule part."""
    seeds = mm.index.intersection(control.index)
    return update_arithmetic(sched, k, mm.loc[seeds, "iterations"], control.loc[seeds, "iterations"])


def theorem1_fields(sched: tuple[int, int, int | None] | None, k: int, r: float, n: float) -> dict[str, Any]:
    """Theorem 1 beside the truth, for mean iterations ``r`` (MM-FATROL) and ``n`` (the maximin control, so
    both are judged by the same output rule and the comparison is the schedule's alone): the seed's bound
    (NaN where m is unrestricted: the theorem needs a finite m), and the reduction the schedule implies,
    counted exactly (``paired_arithmetic``). ``divides``: whether (m + 1) divides c, the condition under which the proof's count of
    one full update in m + 1 stable-phase iterations is exact."""
    out: dict[str, Any] = {"c": math.nan, "a": math.nan, "m": math.nan, "m_unrestricted": False,
                           "theorem1_r": r, "theorem1_n": n, "theorem1_bound": math.nan,
                           "divides": False}
    if sched is None:
        return out
    c, a, m = sched
    out.update(c=c, a=a, m=math.nan if m is None else m, m_unrestricted=m is None,
               divides=m is not None and c % (m + 1) == 0)
    if math.isnan(r) or math.isnan(n):
        return out
    if m is not None:
        out["theorem1_bound"] = theorem1_bound(c, a, m, k, r, n)
    return out


def table1_row(game: str, frame: pd.DataFrame, k: int, resamples: int, seed: int) -> dict[str, Any]:
    """One game of Table 1, from its PATROL and MM-FATROL runs at pool size ``k``."""
    arms = {arm: arm_costs(frame, arm) for arm in ARMS}
    row: dict[str, Any] = {"game": game, "K": k}
    for arm, costs in arms.items():
        row.update(arm_fields(arm, costs))
    row.update(comparison_fields(arms, resamples, seed))
    row.update(iteration_fields(arms, resamples, seed))
    sched = schedule_of(frame[frame["defense"] == "mmfatrol"])
    row.update(theorem1_fields(sched, k, row["mmfatrol_iterations_mean"], row["patrol_maximin_iterations_mean"]))
    row["schedule_implied"] = paired_arithmetic(sched, k, arms["mmfatrol"], arms["patrol_maximin"])
    machine = {c: frame[c].astype(float) if c in frame else pd.Series(dtype=float) for c in ("load5", "cpus")}
    row.update(bootstrap_resamples=resamples, seed_reported=SEED_REPORTED, load5_mean=float(machine["load5"].mean()),
               cpus=float(machine["cpus"].max()))
    return row


def table1(runs: pd.DataFrame, main_k: int = MAIN_K, resamples: int = RESAMPLES,
           seed: int = BOOTSTRAP_SEED) -> pd.DataFrame:
    """Table 1: per game, the three arms at ``main_k`` (one row per game, numeric)."""
    main = runs[runs["defense"].isin(SWEEP_DEFENSES) & (runs["K"] == main_k)]
    playable = [g for g in games(main) if set(SWEEP_DEFENSES) <= set(main[main["game"] == g]["defense"])]
    return pd.DataFrame([table1_row(g, main[main["game"] == g], main_k, resamples, seed) for g in playable])


def arm_seeds(runs: pd.DataFrame) -> pd.DataFrame:
    """The per-seed values behind Table 1 and Figure 2: per game, K, arm and seed, whether the arm converged
    and each cost to convergence (or at the run's end where it never did)."""
    sweep = runs[runs["defense"].isin(SWEEP_DEFENSES)]
    parts = []
    for game in games(sweep):
        for k, sub in sweep[sweep["game"] == game].groupby("K", sort=True):
            if set(SWEEP_DEFENSES) <= set(sub["defense"]):
                parts += [arm_costs(sub, arm).reset_index().assign(game=game, K=int(k), arm=arm) for arm in ARMS]
    if not parts:
        return pd.DataFrame()
    out = pd.concat(parts, ignore_index=True)
    return out[["game", "K", "arm", "seed", "censored", *COSTS]]


# -- robustness ----------------------------------------------------------------------------------------
def attack_gaps(attacks: pd.DataFrame, run_ids: Iterable[str], attack: str) -> dict[str, Any]:
    """Mean achieved gap of ``attack`` per victim player over the given runs' attacks (NaN where none)."""
    mine = attacks[attacks["run_id"].isin(list(run_ids)) & (attacks["attack"] == attack)]
    row: dict[str, Any] = {}
    for player in (0, 1):
        hits = mine[mine["victim_player"].astype(int) == player]["achieved_gap"].astype(float)
        row[f"{attack}_gap_p{player}"] = float(hits.mean()) if len(hits) else math.nan
        row[f"{attack}_attacks_p{player}"] = len(hits)
    return row


def robustness(runs: pd.DataFrame, attacks: pd.DataFrame, main_k: int = MAIN_K, attack: str = "ppo") -> pd.DataFrame:
    """Per game x defense: exact exploitability of the final output policies (mean ± std over seeds, every
    finished seed, converged or not) and the mean gap the ``attack`` realised against them."""
    main = main_runs(runs, main_k)
    rows = []
    for game in games(main):
        in_game = main[main["game"] == game]
        for defense in sorted(set(in_game["defense"]), key=defense_key):
            sub = in_game[in_game["defense"] == defense]
            row: dict[str, Any] = {"game": game, "defense": defense, "seeds": len(sub)}
            for gap in ("gap_x", "gap_y"):
                row[f"{gap}_mean"], row[f"{gap}_std"] = mean_std(sub[f"final_{gap}"])
            rows.append({**row, **attack_gaps(attacks, sub["run_id"], attack)})
    return pd.DataFrame(rows)


# -- Figure 2 ------------------------------------------------------------------------------------------
def k_sweep(runs: pd.DataFrame, resamples: int = RESAMPLES, seed: int = BOOTSTRAP_SEED) -> pd.DataFrame:
    """Figure 2's data: per game and K, MM-FATROL's paired reductions in policy updates (total, and the
    schedule's part against the maximin control), with intervals, pair counts and converged/total per arm."""
    sweep = runs[runs["defense"].isin(SWEEP_DEFENSES)]
    rows = []
    for game in games(sweep):
        in_game = sweep[sweep["game"] == game]
        for k in sorted({int(v) for v in in_game["K"]}):
            sub = in_game[in_game["K"] == k]
            if not set(SWEEP_DEFENSES) <= set(sub["defense"]):
                continue
            arms = {arm: arm_costs(sub, arm) for arm in ARMS}
            row: dict[str, Any] = {"game": game, "K": k}
            for arm, costs in arms.items():
                row.update({f"{arm}_converged": int((~costs["censored"]).sum()), f"{arm}_seeds": len(costs)})
            arithmetic = paired_arithmetic(schedule_of(sub[sub["defense"] == "mmfatrol"]), k, arms["mmfatrol"],
                                             arms["patrol_maximin"])
            rows.append({**row, **comparison_fields(arms, resamples, seed), **iteration_fields(arms, resamples, seed),
                         "schedule_implied": arithmetic})
    return pd.DataFrame(rows)


def summarise(data: EuclideanData, main_k: int = MAIN_K, resamples: int = RESAMPLES,
              seed: int = BOOTSTRAP_SEED) -> EuclideanAggregates:
    """Every Euclidean aggregate, from the loaded frames: Table 1, the K sweep, robustness, the games 6-7 table
    and the curves (these games have a reference point)."""
    runs = data.runs
    return EuclideanAggregates(table1=table1(runs, main_k, resamples, seed),
                               robustness=robustness(runs, data.attacks, main_k),
                               k_sweep=k_sweep(runs, resamples, seed),
                               convergence=convergence(data.metrics, runs, main_k),
                               attack_curves=attack_curves(data.curves, runs, main_k), criteria=criteria(runs),
                               psro=games67(runs, data.metrics, resamples, seed), seeds=seed_frames(runs, main_k))


def seed_frames(runs: pd.DataFrame, main_k: int) -> dict[str, pd.DataFrame]:
    """Table 1's and Figure 2's per-seed values, by table stem."""
    arms = arm_seeds(runs)
    return {"table1": arms[arms["K"] == main_k] if len(arms) else arms, "k_sweep": arms}
