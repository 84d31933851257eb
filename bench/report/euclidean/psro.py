"""Games 6-7 without a pure equilibrium: PSRO's mixtures against PATROL's and MM-FATROL's pure outputs.

The seed's Section 5 argues that a fixed pool of pure policies stays exploitable where no pure Nash
equilibrium exists. This table tests it instead of quoting it. The measure must treat pure and mixed outputs
alike, so it is the exploitability relative to the game's *mixed* value V* (``exploit.mixed_solve``: game 6
V* = -22500, x mixing +-50; game 7 V* = -5/4, x mixing +-sqrt(3/2)): for player 0 ``max_y E f(sigma_x, y) -
V*``, for player 1 ``V* - min_x E f(x, sigma_y)``, and their sum, the NashConv of the output pair. (The spec's
``gap_x`` against the pure V_x cannot separate mixtures on game 7: any mixture of x = +-1 beats V_x = 0.)

Per game and method: the mean over seeds with a 95% percentile bootstrap interval (``scipy.stats.bootstrap``,
seeded), or "n < 5" with fewer than 5 seeds (``bench.report.paired.MIN_PAIRS``); per game, PSRO's NashConv minus each pure method's, paired by
seed, with its interval and a verdict in words. Aggregation (``games67``) and the table view (``view``) are
pure functions of the loaded frames; the renderer only writes what ``view`` returns.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np
import pandas as pd

from bench.core import exploit
from bench.core.game_learner import game_kwargs
from bench.report.euclidean.curves import MAIN_K
from bench.report.paired import BOOTSTRAP_SEED, MIN_PAIRS, RESAMPLES, join_values, mean_interval, split_values
from games.euclidean import function_game

GAMES = ("euclidean_6", "euclidean_7")
METHODS = ("psro", "patrol", "mmfatrol")
BASELINES = ("patrol", "mmfatrol")
LABELS = {"psro": "PSRO (mixture)", "patrol": "PATROL", "mmfatrol": "MM-FATROL"}
TITLE = "Games 6-7: exploitability of PSRO's mixtures vs PATROL's and MM-FATROL's outputs"
ROBUSTNESS_NOTE = ("PSRO's outputs are mixtures, scored exactly (best response to the mixture) against the same "
                   "pure values V_x, V_y; a mixture can beat them (game 7: gap 0), so the games 6-7 table "
                   "measures every method against the game's mixed value instead.")


def _final_rows(metrics: pd.DataFrame, run_ids: pd.Series) -> pd.DataFrame:
    """The last metric row of every run in ``run_ids``."""
    mine = metrics[metrics["run_id"].isin(list(run_ids))]
    return mine.sort_values("iteration").groupby("run_id", sort=False).tail(1).set_index("run_id")


def run_exploitability(game: str, row: pd.Series) -> tuple[float, float]:
    """Exploitability relative to the mixed value per seat of one run's final output: PSRO's rows carry it
    (computed from the exact mixture), a pure output is one action with weight 1."""
    if "mixed_exploit_x" in row and not pd.isna(row.get("mixed_exploit_x")):
        return float(row["mixed_exploit_x"]), float(row["mixed_exploit_y"])
    if any(pd.isna(row.get(f"out_{p}_action")) for p in (0, 1)):  # a run that recorded no actions
        return math.nan, math.nan
    d = function_game(**game_kwargs(game, {}))
    return tuple(exploit.mixed_exploitability(d, p, np.array([float(row[f"out_{p}_action"])]), np.ones(1))
                 for p in (0, 1))  # type: ignore[return-value]


def games67(runs: pd.DataFrame, metrics: pd.DataFrame, resamples: int = RESAMPLES,
            seed: int = BOOTSTRAP_SEED) -> pd.DataFrame:
    """One row per game x method: seeds, per-seat exploitability and NashConv (mean, interval); PSRO's rows
    also hold the paired NashConv difference to each baseline (``vs_<baseline>_*``)."""
    if runs.empty or "defense" not in runs:
        return pd.DataFrame()
    chosen = runs[runs["game"].isin(GAMES) & runs["defense"].isin(METHODS)]
    chosen = chosen[(chosen["defense"] == "psro") | (chosen["K"] == MAIN_K)]
    out = []
    for game in sorted(set(chosen["game"])):
        per_seed: dict[str, pd.Series] = {}
        for method in METHODS:
            sub = chosen[(chosen["game"] == game) & (chosen["defense"] == method)]
            if sub.empty:
                continue
            finals = _final_rows(metrics, sub["run_id"])
            values = pd.DataFrame([run_exploitability(game, finals.loc[rid]) for rid in sub["run_id"]
                                   if rid in finals.index], columns=["x", "y"],
                                  index=[s for s, rid in zip(sub["seed"], sub["run_id"]) if rid in finals.index])
            values = values.dropna()
            if values.empty:
                continue
            values["nashconv"] = values["x"] + values["y"]
            per_seed[method] = values["nashconv"]
            row: dict[str, Any] = {"game": game, "defense": method, "seeds": len(values),
                                   "updates_mean": float(sub["final_updates"].mean()) if "final_updates" in sub
                                   else math.nan}
            for col in ("x", "y", "nashconv"):
                row[f"{col}_mean"], row[f"{col}_lo"], row[f"{col}_hi"] = mean_interval(values[col].to_numpy(),
                                                                                     resamples, seed)
                row[f"{col}_per_seed"] = join_values(values.sort_index()[col])
            out.append(row)
        for row in out:
            if row["game"] == game and row["defense"] == "psro":
                for base in BASELINES:
                    if base in per_seed and "psro" in per_seed:
                        row.update(paired_difference(per_seed["psro"], per_seed[base], f"vs_{base}", resamples, seed))
    return pd.DataFrame(out)


def paired_difference(a: pd.Series, b: pd.Series, prefix: str, resamples: int, seed: int) -> dict[str, Any]:
    """Mean of ``a - b`` over the seeds both have, with scipy's paired bootstrap interval (none below MIN_PAIRS)."""
    common = sorted(set(a.index) & set(b.index))
    diff = (a.loc[common].to_numpy(dtype=float) - b.loc[common].to_numpy(dtype=float)) if common else np.array([])
    mean, lo, hi = mean_interval(diff, resamples, seed)
    return {f"{prefix}_pairs": len(common), f"{prefix}_diff": mean, f"{prefix}_lo": lo, f"{prefix}_hi": hi}


def verdict(rec: dict[str, Any], base: str) -> str:
    """Which way the paired NashConv difference comes out, in words."""
    pairs = rec.get(f"vs_{base}_pairs", 0)
    if not pairs or (isinstance(pairs, float) and math.isnan(pairs)):
        return f"no seeds shared with {LABELS[base]}"
    lo, hi, diff = rec[f"vs_{base}_lo"], rec[f"vs_{base}_hi"], rec[f"vs_{base}_diff"]
    if int(pairs) < MIN_PAIRS:
        return (f"n < {MIN_PAIRS} pairs, no interval: {'lower' if diff < 0 else 'not lower'} than {LABELS[base]} "
                f"on average over its {int(pairs)}")
    if hi < 0:
        return f"lower than {LABELS[base]} (interval excludes 0)"
    if lo > 0:
        return f"higher than {LABELS[base]} (interval excludes 0)"
    return f"not distinguishable from {LABELS[base]} (interval covers 0)"


# -- the table view ----------------------------------------------------------------------------------
def _num(value: float) -> str:
    if value is None or math.isnan(value):
        return "—"
    return f"{value:,.0f}" if abs(value) >= 1000 else f"{value:.3g}"


def cell(rec: dict[str, Any], col: str) -> str:
    """``mean [lo, hi]``, or below MIN_PAIRS seeds ``mean (n < 5; per seed: a, b)``."""
    mean, lo, hi = rec[f"{col}_mean"], rec[f"{col}_lo"], rec[f"{col}_hi"]
    if math.isnan(mean):
        return "—"
    if not math.isnan(lo):
        return f"{_num(mean)} [{_num(lo)}, {_num(hi)}]"
    values = ", ".join(_num(v) for v in split_values(rec.get(f"{col}_per_seed")))
    return f"{_num(mean)} (n < {MIN_PAIRS}; per seed: {values})"


def view(frame: pd.DataFrame) -> tuple[pd.DataFrame, str, tuple[str, ...]]:
    """The formatted table, its caption and notes (the notes say plainly which way it comes out)."""
    rows = [{"Game": r["game"], "Method": LABELS[r["defense"]], "Seeds": str(r["seeds"]),
             "Exploitability, player 0": cell(r, "x"), "Exploitability, player 1": cell(r, "y"),
             "NashConv": cell(r, "nashconv"), "Policy updates (mean)": _num(r.get("updates_mean", math.nan))}
            for r in frame.to_dict("records")]
    caption = ("Exploitability relative to the game's mixed value V* (grid double oracle: game 6 V* = -22500, "
               "game 7 V* = -1.25), of the final outputs: PSRO's meta-Nash mixture, PATROL's mean-best and "
               f"MM-FATROL's maximin pure policies (K = {MAIN_K}). Mean over seeds [95% percentile bootstrap "
               f"interval]; 'n < {MIN_PAIRS}' where fewer than {MIN_PAIRS} seeds (no interval). Per-seed values: "
               "in the CSV's *_per_seed columns.")
    notes = []
    for rec in frame[frame["defense"] == "psro"].to_dict("records"):
        parts = [f"{verdict(rec, b)}: NashConv difference {_num(rec.get(f'vs_{b}_diff', math.nan))} "
                 f"[{_num(rec.get(f'vs_{b}_lo', math.nan))}, {_num(rec.get(f'vs_{b}_hi', math.nan))}] over "
                 f"{int(rec.get(f'vs_{b}_pairs', 0) or 0)} paired seeds" for b in BASELINES if f"vs_{b}_pairs" in rec]
        if parts:
            notes.append(f"{rec['game']}: PSRO's mixture is " + "; ".join(parts) + ".")
    return pd.DataFrame(rows), caption, tuple(notes)
