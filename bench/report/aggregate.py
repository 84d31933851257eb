"""Pure aggregation: tidy frames in, numeric result frames out (no I/O, no plotting, no formatting).

Every statistic of the report is computed here, once, so it can be checked against hand-made runs: costs
to convergence as mean ± std over the seeds that converged (unconverged seeds are counted, never averaged
in), the measured reduction ``1 - cost_mmfatrol / cost_patrol`` on those means with a seeded bootstrap
interval over seeds, the seed paper's Theorem 1 bound beside it, exact exploitability of the output
policies, and the curves behind the figures.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any, Iterable, Sequence

import numpy as np
import pandas as pd

from bench.core.errors import BenchError
from bench.core.schedule import theorem1_bound
from bench.report.load import COSTS, ReportData

MAIN_K = 4
"""The pool size of the main runs (the seed's K = 4); other K are the Figure 2 sweep."""
SWEEP_DEFENSES = ("patrol", "mmfatrol")
"""The two methods Table 1 and Figure 2 compare; their runs exist at several K."""
DEFENSE_ORDER = ("mmfatrol", "patrol", "sp", "sp_a3c")
SEED_REPORTED = "37.3% to 55.6%"
"""The seed paper's Table 1 reduction range, quoted as text beside our measurement (never computed)."""
RESAMPLES = 2000
CONFIDENCE = 0.95
BOOTSTRAP_SEED = 0


@dataclass(frozen=True)
class Aggregates:
    """Everything the renderer draws or tabulates; numeric, so the CSV files keep full precision."""

    table1: pd.DataFrame
    robustness: pd.DataFrame
    k_sweep: pd.DataFrame
    convergence: pd.DataFrame
    attack_curves: pd.DataFrame
    criteria: list[tuple[float, int]]
    runs: int
    skipped: int


# -- small statistics ------------------------------------------------------------------------------
def mean_std(values: Iterable[float]) -> tuple[float, float]:
    """Mean and sample std (ddof=1; 0 for a single value, NaN for none) of the non-NaN values."""
    arr = np.asarray(list(values), dtype=float)
    arr = arr[~np.isnan(arr)]
    if arr.size == 0:
        return math.nan, math.nan
    if arr.size == 1 or np.ptp(arr) == 0:  # exact 0, not float noise, for identical values
        return float(arr.mean()), 0.0
    return float(arr.mean()), float(arr.std(ddof=1))


def reduction(mmfatrol: Sequence[float], patrol: Sequence[float]) -> float:
    """``1 - mean(mmfatrol) / mean(patrol)``; NaN when either method has no converged seed."""
    mm, pa = np.asarray(mmfatrol, dtype=float), np.asarray(patrol, dtype=float)
    if mm.size == 0 or pa.size == 0 or pa.mean() == 0:
        return math.nan
    return float(1.0 - mm.mean() / pa.mean())


def bootstrap_reduction(mmfatrol: Sequence[float], patrol: Sequence[float], resamples: int = RESAMPLES,
                        seed: int = BOOTSTRAP_SEED, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Percentile bootstrap interval of :func:`reduction`, resampling each method's seeds independently
    (the two methods' runs are independent samples); seeded so the report is reproducible."""
    mm, pa = np.asarray(mmfatrol, dtype=float), np.asarray(patrol, dtype=float)
    if mm.size == 0 or pa.size == 0:
        return math.nan, math.nan
    rng = np.random.default_rng(seed)
    mm_means = rng.choice(mm, size=(resamples, mm.size), replace=True).mean(axis=1)
    pa_means = rng.choice(pa, size=(resamples, pa.size), replace=True).mean(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        stats = 1.0 - mm_means / pa_means
    stats = stats[np.isfinite(stats)]
    if stats.size == 0:
        return math.nan, math.nan
    tail = (1.0 - confidence) / 2 * 100
    lo, hi = np.percentile(stats, [tail, 100 - tail])
    return float(lo), float(hi)


def effective_speed_limit(r: float, c: int, a: int) -> int:
    """The m an unrestricted schedule has reached by iteration ``r``: ``((r - 1) // c) * a``."""
    return int(math.floor((r - 1) / c)) * a


# -- ordering and selection ------------------------------------------------------------------------
def game_key(game: str) -> tuple[str, int]:
    """Natural order of game ids (``euclidean_2`` before ``euclidean_10``)."""
    match = re.match(r"^(.*?)(\d+)$", game)
    return (match.group(1), int(match.group(2))) if match else (game, -1)


def games(frame: pd.DataFrame) -> list[str]:
    return sorted({str(g) for g in frame["game"]}, key=game_key) if "game" in frame else []


def defense_key(defense: str) -> tuple[int, str]:
    return (DEFENSE_ORDER.index(defense) if defense in DEFENSE_ORDER else len(DEFENSE_ORDER), defense)


def main_runs(runs: pd.DataFrame, main_k: int = MAIN_K) -> pd.DataFrame:
    """The runs of Table 1 and the robustness table: PATROL / MM-FATROL at ``main_k``, other defenses at any K
    (so the K sweep's extra runs never leak into the main comparison)."""
    return runs[~runs["defense"].isin(SWEEP_DEFENSES) | (runs["K"] == main_k)]


def criteria(runs: pd.DataFrame) -> list[tuple[float, int]]:
    """The distinct convergence criteria (tol, patience) of the runs, for the tables' caption."""
    pairs = {(float(t), int(p)) for t, p in zip(runs["tol"], runs["patience"]) if not (pd.isna(t) or pd.isna(p))}
    return sorted(pairs)


# -- Table 1 -----------------------------------------------------------------------------------------
def schedule_of(mm_runs: pd.DataFrame) -> tuple[int, int, int | None] | None:
    """The (c, a, m) shared by a game's MM-FATROL runs; mixed schedules make one bound meaningless."""
    if mm_runs.empty:
        return None
    found = {(int(c), int(a), None if pd.isna(m) else int(m)) for c, a, m in zip(mm_runs["c"], mm_runs["a"], mm_runs["m"])}
    if len(found) > 1:
        raise BenchError(f"MM-FATROL runs of {mm_runs['game'].iloc[0]} mix schedules (c, a, m): {sorted(found, key=str)}")
    return found.pop()


def theorem1_fields(mm_runs: pd.DataFrame, k: int, r: float, n: float) -> dict[str, Any]:
    """Theorem 1 with the runs' c, a, m, K and measured mean r (MM-FATROL) and n (PATROL) iterations;
    for an unrestricted m the effective m reached by iteration r is used (and flagged for a footnote)."""
    sched = schedule_of(mm_runs)
    out: dict[str, Any] = {"c": math.nan, "a": math.nan, "m": math.nan, "m_unrestricted": False,
                           "theorem1_m": math.nan, "theorem1_bound": math.nan}
    if sched is None:
        return out
    c, a, m = sched
    out.update(c=c, a=a, m=math.nan if m is None else m, m_unrestricted=m is None)
    if math.isnan(r) or math.isnan(n):
        return out
    m_used = effective_speed_limit(r, c, a) if m is None else m
    out.update(theorem1_m=m_used, theorem1_bound=theorem1_bound(c, a, m_used, k, r, n))
    return out


def method_costs(frame: pd.DataFrame, method: str) -> dict[str, Any]:
    """Converged/seeds counts and mean ± std of every cost to convergence over the converged seeds."""
    sub = frame[frame["defense"] == method]
    done = sub[sub["converged"].astype(bool)]
    row: dict[str, Any] = {f"{method}_converged": len(done), f"{method}_seeds": len(sub)}
    for cost in COSTS:
        row[f"{method}_{cost}_mean"], row[f"{method}_{cost}_std"] = mean_std(done[f"conv_{cost}"])
    return row


def converged_costs(frame: pd.DataFrame, method: str, cost: str) -> np.ndarray:
    sub = frame[(frame["defense"] == method) & frame["converged"].astype(bool)]
    return sub[f"conv_{cost}"].to_numpy(dtype=float)


def reduction_fields(frame: pd.DataFrame, cost: str, resamples: int, seed: int) -> dict[str, float]:
    """Measured reduction of one cost, with its bootstrap interval."""
    mm, pa = converged_costs(frame, "mmfatrol", cost), converged_costs(frame, "patrol", cost)
    lo, hi = bootstrap_reduction(mm, pa, resamples, seed)
    return {f"reduction_{cost}": reduction(mm, pa), f"reduction_{cost}_lo": lo, f"reduction_{cost}_hi": hi}


def table1_row(game: str, frame: pd.DataFrame, k: int, resamples: int, seed: int) -> dict[str, Any]:
    """One game of Table 1, from its PATROL and MM-FATROL runs at pool size ``k``."""
    row: dict[str, Any] = {"game": game, "K": k}
    for method in SWEEP_DEFENSES:
        row.update(method_costs(frame, method))
    for cost in ("updates", "wall_s"):
        row.update(reduction_fields(frame, cost, resamples, seed))
    row.update(theorem1_fields(frame[frame["defense"] == "mmfatrol"], k,
                               row["mmfatrol_iterations_mean"], row["patrol_iterations_mean"]))
    row.update(bootstrap_resamples=resamples, seed_reported=SEED_REPORTED)
    return row


def table1(runs: pd.DataFrame, main_k: int = MAIN_K, resamples: int = RESAMPLES,
           seed: int = BOOTSTRAP_SEED) -> pd.DataFrame:
    """Table 1: per game, PATROL vs MM-FATROL at ``main_k`` (one row per game, numeric)."""
    main = runs[runs["defense"].isin(SWEEP_DEFENSES) & (runs["K"] == main_k)]
    return pd.DataFrame([table1_row(g, main[main["game"] == g], main_k, resamples, seed) for g in games(main)])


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
    """Figure 2's data: per game and K, MM-FATROL's reduction in policy updates against PATROL (on means
    over converged seeds, NaN where either never converged), with its bootstrap interval and counts."""
    sweep = runs[runs["defense"].isin(SWEEP_DEFENSES)]
    rows = []
    for game in games(sweep):
        in_game = sweep[sweep["game"] == game]
        for k in sorted({int(v) for v in in_game["K"]}):
            sub = in_game[in_game["K"] == k]
            counts = {f"{m}_{c}": v for m in SWEEP_DEFENSES for c, v in
                      (("converged", int(sub[(sub["defense"] == m)]["converged"].astype(bool).sum())),
                       ("seeds", int((sub["defense"] == m).sum())))}
            fields = reduction_fields(sub, "updates", resamples, seed)
            rows.append({"game": game, "K": k, "reduction": fields["reduction_updates"],
                         "reduction_lo": fields["reduction_updates_lo"],
                         "reduction_hi": fields["reduction_updates_hi"], **counts})
    return pd.DataFrame(rows)


# -- curves ----------------------------------------------------------------------------------------------
BAND_COLUMNS = ("mean", "min", "max", "units")


def band(frame: pd.DataFrame, keys: Sequence[str], x: str, y: str, unit: str) -> pd.DataFrame:
    """Mean and min-max of ``y`` over units (runs, attack seeds) per group, aligned on ``x``; a unit that
    stopped early is carried forward with its last value, so a converged run keeps counting."""
    parts = []
    data = frame.dropna(subset=[y])
    for group, sub in data.groupby(list(keys), sort=False):
        wide = sub.pivot_table(index=x, columns=unit, values=y, aggfunc="last").sort_index().ffill()
        stats = pd.DataFrame({x: wide.index.to_numpy(), "mean": wide.mean(axis=1).to_numpy(),
                              "min": wide.min(axis=1).to_numpy(), "max": wide.max(axis=1).to_numpy(),
                              "units": wide.notna().sum(axis=1).to_numpy()})
        for key, value in zip(keys, group):
            stats.insert(list(keys).index(key), key, value)
        parts.append(stats)
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(columns=[*keys, x, *BAND_COLUMNS])


def convergence(metrics: pd.DataFrame, runs: pd.DataFrame, main_k: int = MAIN_K) -> pd.DataFrame:
    """Distance to the reference point over iterations per game x defense (main runs only)."""
    if "distance" not in metrics.columns:
        return pd.DataFrame(columns=["game", "defense", "iteration", *BAND_COLUMNS])
    mine = metrics[metrics["run_id"].isin(main_runs(runs, main_k)["run_id"])]
    return band(mine, ("game", "defense"), "iteration", "distance", "run_id")


def attack_curves(curves: pd.DataFrame, runs: pd.DataFrame, main_k: int = MAIN_K) -> pd.DataFrame:
    """Achieved gap over attack steps per game x defense x attack x victim seat, over attack seeds (and
    victim seeds) of the main runs."""
    keys = ("game", "defense", "attack", "victim_player")
    if "achieved_gap" not in curves.columns or curves.empty:
        return pd.DataFrame(columns=[*keys, "step", *BAND_COLUMNS])
    mine = curves[curves["run_id"].isin(main_runs(runs, main_k)["run_id"])]
    mine = mine.assign(unit=mine["run_id"].astype(str) + "/" + mine["attack_id"].astype(str))
    return band(mine, keys, "step", "achieved_gap", "unit")


def summarise(data: ReportData, main_k: int = MAIN_K, resamples: int = RESAMPLES,
              seed: int = BOOTSTRAP_SEED) -> Aggregates:
    """Every aggregate of the report, from the loaded frames."""
    runs = data.runs
    return Aggregates(table1=table1(runs, main_k, resamples, seed), robustness=robustness(runs, data.attacks, main_k),
                      k_sweep=k_sweep(runs, resamples, seed), convergence=convergence(data.metrics, runs, main_k),
                      attack_curves=attack_curves(data.curves, runs, main_k), criteria=criteria(runs),
                      runs=len(runs), skipped=data.skipped)
