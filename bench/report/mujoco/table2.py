"""Table 2: the cost of PATROL and MM-FATROL on the MuJoCo games, to the stopping rule and at a fixed budget.

MuJoCo games have no reference point, so there is no "cost to convergence": a run's cost is counted to where
the shared reference-free stop rule ended it (a run that reached its budget first is censored there, as in
Table 1) and, separately, at a fixed budget of iterations that every paired run reached, where the two
schedules are compared on equal terms. Runs pair by seed; reductions are ``bench.report.paired``'s. Beside
each measured reduction of updates and evaluation samples sits what the schedule gives by counting alone at
the same iterations (``bench.report.arithmetic``): where the two agree, the figure is arithmetic, not a
measured speed-up.
"""
from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from bench.core.errors import BenchError
from bench.report.arithmetic import cell_arithmetic, schedule_of, update_arithmetic
from bench.report.basics import mean_std
from bench.report.paired import BOOTSTRAP_SEED, RESAMPLES, paired_reduction

METHODS = ("patrol", "mmfatrol")
TABLE2_COSTS = ("iterations", "updates", "train_samples", "eval_samples", "wall_s")
SEED_TABLE2 = "above 10% on every game; 25.5% on SumoAnts"
"""The seed paper's Table 2 reductions, quoted as text beside ours (never computed)."""


def _by_seed(sub: pd.DataFrame, game: str, method: str) -> pd.DataFrame:
    if sub["seed"].duplicated().any():
        raise BenchError(f"{method} has several runs per seed on {game}; pairing needs one")
    return sub.set_index("seed").sort_index()


def budget_costs(metrics: pd.DataFrame, run_ids: pd.Series, iterations: int) -> pd.DataFrame:
    """Cumulative costs of each run after exactly ``iterations`` iterations (its row ``iterations - 1``)."""
    rows = metrics[metrics["run_id"].isin(list(run_ids)) & (metrics["iteration"] == iterations - 1)]
    out = rows.set_index("run_id")[[c for c in TABLE2_COSTS if c != "iterations"]].astype(float)
    out["iterations"] = float(iterations)
    return out


def _method_fields(prefix: str, frame: pd.DataFrame) -> dict[str, Any]:
    row: dict[str, Any] = {}
    for cost in TABLE2_COSTS:
        row[f"{prefix}_{cost}_mean"], row[f"{prefix}_{cost}_std"] = mean_std(frame[cost])
    return row


def table2_row(game: str, k: int, runs: pd.DataFrame, metrics: pd.DataFrame, resamples: int,
               seed: int) -> dict[str, Any]:
    """One (game, K) line: both methods to the stop rule and at the common budget, with paired reductions."""
    arms = {m: _by_seed(runs[runs["defense"] == m], game, m) for m in METHODS}
    seeds = arms["patrol"].index.intersection(arms["mmfatrol"].index)
    row: dict[str, Any] = {"game": game, "K": k, "pairs": len(seeds), "seed_reported": SEED_TABLE2}
    budget = int(min(arms[m].loc[seeds, "final_iterations"].min() for m in METHODS)) if len(seeds) else 0
    row["budget_iterations"] = budget
    for count in ("stop_abstained", "stop_windows"):  # windows the stop rule found too noisy to judge, of all
        values = runs[runs["defense"].isin(METHODS)].get(count, pd.Series(dtype=float))
        row[count] = float(values.sum()) if values.notna().all() and len(values) else np.nan
    for m in METHODS:
        at_stop = pd.DataFrame({c: arms[m].loc[seeds, f"final_{c}"].astype(float) for c in TABLE2_COSTS})
        at_stop["censored"] = (arms[m].loc[seeds, "stop_reason"] != "stable").to_numpy()
        ids = arms[m].loc[seeds, "run_id"]
        at_budget = budget_costs(metrics, ids, budget).reindex(ids.to_numpy()).set_axis(seeds).dropna()
        row[f"{m}_stopped"] = int((~at_stop["censored"]).sum())
        row.update(_method_fields(f"{m}_stop", at_stop))
        row.update(_method_fields(f"{m}_budget", at_budget))
        arms[m] = (at_stop, at_budget)
    (pa_stop, pa_budget), (mm_stop, mm_budget) = arms["patrol"], arms["mmfatrol"]
    row.update(arithmetic_fields(schedule_of(runs[runs["defense"] == "mmfatrol"]), k, mm_stop["iterations"],
                                 pa_stop["iterations"], budget))
    no = np.zeros(len(seeds), dtype=bool)
    for cost in TABLE2_COSTS[1:]:
        row.update(paired_reduction(mm_stop[cost].to_numpy(), pa_stop[cost].to_numpy(), mm_stop["censored"].to_numpy(),
                                    pa_stop["censored"].to_numpy(), resamples, seed).fields(f"stop_{cost}"))
        if len(mm_budget) == len(seeds) == len(pa_budget):
            row.update(paired_reduction(mm_budget[cost].to_numpy(), pa_budget[cost].to_numpy(), no, no, resamples,
                                        seed).fields(f"budget_{cost}"))
    return row


def arithmetic_fields(sched: tuple[int, int, int | None] | None, k: int, r: pd.Series, n: pd.Series,
                      budget: int) -> dict[str, float]:
    """The schedule's arithmetic for updates and evaluation samples, to the stop (the pairs' own iterations)
    and at the common budget (both arms at ``budget`` iterations)."""
    at_budget = [float(budget)] * len(r)
    return {"stop_updates_arithmetic": update_arithmetic(sched, k, r, n),
            "stop_eval_samples_arithmetic": cell_arithmetic(sched, k, r, n),
            "budget_updates_arithmetic": update_arithmetic(sched, k, at_budget, at_budget),
            "budget_eval_samples_arithmetic": cell_arithmetic(sched, k, at_budget, at_budget)}


def table2(runs: pd.DataFrame, metrics: pd.DataFrame, resamples: int = RESAMPLES,
           seed: int = BOOTSTRAP_SEED) -> pd.DataFrame:
    """Table 2 over the MuJoCo runs (``runs`` already restricted to that family), one line per game and K."""
    if runs.empty:
        return pd.DataFrame()
    both = runs[runs["defense"].isin(METHODS)]
    lines = []
    for (game, k), sub in both.groupby(["game", "K"], sort=True):
        if set(METHODS) <= set(sub["defense"]):
            lines.append(table2_row(str(game), int(k), sub, metrics, resamples, seed))
    return pd.DataFrame(lines)
