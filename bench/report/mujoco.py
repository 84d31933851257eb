"""Aggregation of the MuJoCo results: Figure 1 (attack curves), Table 3 (cross-play) and the robustness table.

Pure functions of ``bench.report.mujoco_load``'s frames. The unit of Figure 1 and the robustness table is one
attack run: a victim seed x an attack seed. Every mean carries its number of runs and a 95% interval:

- a win rate over battles (Table 3): the exact Clopper-Pearson interval, ``scipy.stats.binomtest(k,
  n).proportion_ci()``; battles of all seed pairs of a defense pair are pooled, so the interval is over
  battles, not over training seeds (the table says so);
- a mean over attack runs (robustness): ``scipy.stats.bootstrap`` (percentile, seeded) over the runs' final
  attacker win rates; fewer than 2 runs give no interval (NaN), which the table writes as ``n < 2``;
- Figure 1: a mean line with the min-max band over the runs, the seed's presentation (the legend gives n).

The ranking orders defenses by mean final attacker win rate (lower: more robust) per game, seat, attack and
objective, and says whether each is separated from the next by non-overlapping intervals.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd
from scipy import stats

from bench.report.aggregate import band, defense_key, game_key
from bench.report.mujoco_load import MujocoData
from bench.report.paired import BOOTSTRAP_SEED, RESAMPLES

CONFIDENCE = 0.95
REFERENCES = ("zoo", "file")
"""Victims that are no defense's output (zoo agents, policy files): shown beside the defenses, never ranked."""
CURVE_KEYS = ("game", "victim_seat", "defense", "attack", "objective")
"""One Figure-1 line per these keys (attack and objective apart: they are different threat levels)."""


@dataclass(frozen=True)
class MujocoAggregates:
    """What the renderer draws or tabulates for the MuJoCo games."""

    figure1: pd.DataFrame = field(default_factory=pd.DataFrame)
    """Attacker win rate over attack steps: CURVE_KEYS, step, mean, min, max, units."""
    baselines: pd.DataFrame = field(default_factory=pd.DataFrame)
    """Original-opponent win rate per game, seat and defense: mean, min, max, victims."""
    table3: pd.DataFrame = field(default_factory=pd.DataFrame)
    """Cross-play: per game, preset and ordered defense pair, pooled counts and Clopper-Pearson intervals."""
    robustness: pd.DataFrame = field(default_factory=pd.DataFrame)
    """Final attacker win rate per game, seat, attack, objective and defense: n, mean, bootstrap interval, rank."""
    attacks_in_flight: int = 0
    videos: tuple[str, ...] = ()
    """Videos made by ``bench render`` (paths relative to the results root), linked from the HTML page."""


# -- intervals ---------------------------------------------------------------------------------------------
def rate_interval(k: int, n: int, confidence: float = CONFIDENCE) -> tuple[float, float, float]:
    """``k / n`` with its exact (Clopper-Pearson) interval; NaNs for ``n = 0``."""
    if n <= 0:
        return math.nan, math.nan, math.nan
    ci = stats.binomtest(int(k), int(n)).proportion_ci(confidence_level=confidence)
    return k / n, float(ci.low), float(ci.high)


def mean_interval(values: np.ndarray, resamples: int = RESAMPLES, seed: int = BOOTSTRAP_SEED,
                  confidence: float = CONFIDENCE) -> tuple[float, float, float]:
    """Mean and percentile-bootstrap interval over runs; no interval (NaN) from fewer than 2 runs, and a
    zero-width one where every run gave the same value (the bootstrap distribution is a point)."""
    values = np.asarray(values, dtype=float)
    values = values[~np.isnan(values)]
    if values.size == 0:
        return math.nan, math.nan, math.nan
    mean = float(values.mean())
    if values.size < 2:
        return mean, math.nan, math.nan
    if np.ptp(values) == 0:
        return mean, mean, mean
    res = stats.bootstrap((values,), np.mean, n_resamples=resamples, confidence_level=confidence,
                          method="percentile", random_state=np.random.default_rng(seed))
    return mean, float(res.confidence_interval.low), float(res.confidence_interval.high)


# -- Figure 1 ----------------------------------------------------------------------------------------------
def figure1(curves: pd.DataFrame) -> pd.DataFrame:
    """Attacker win rate over steps, mean and min-max over attack runs (victim seed x attack seed)."""
    if curves.empty:
        return pd.DataFrame(columns=[*CURVE_KEYS, "step", "mean", "min", "max", "units"])
    unit = curves["victim_id"].astype(str) + "/" + curves["attack_id"].astype(str)
    return band(curves.assign(unit=unit), CURVE_KEYS, "step", "attacker_win", "unit")


def baselines(attacks: pd.DataFrame) -> pd.DataFrame:
    """The original opponent's win rate against each victim (one value per victim run: its attack seeds
    share it), then mean, min and max over victims per game, seat and defense."""
    columns = ["game", "victim_seat", "defense", "mean", "min", "max", "victims"]
    known = attacks.dropna(subset=["baseline_win"])
    if known.empty:
        return pd.DataFrame(columns=columns)
    per_victim = known.groupby(["game", "victim_seat", "defense", "victim_id"], sort=True)["baseline_win"].mean()
    out = per_victim.groupby(level=[0, 1, 2]).agg(["mean", "min", "max", "count"]).reset_index()
    return out.rename(columns={"count": "victims"})[columns]


# -- robustness --------------------------------------------------------------------------------------------
def robustness(attacks: pd.DataFrame, resamples: int = RESAMPLES, seed: int = BOOTSTRAP_SEED) -> pd.DataFrame:
    """Per game, victim seat, attack, objective and defense: the final attacker win rate over attack runs
    (mean, bootstrap interval, n, victim seeds, attack seeds), the original opponent's, and the ranking."""
    if attacks.empty:
        return pd.DataFrame()
    rows = []
    for (game, seat, attack, objective, defense), sub in attacks.groupby(
            ["game", "victim_seat", "attack", "objective", "defense"], sort=True):
        mean, lo, hi = mean_interval(sub["attacker_win"].to_numpy(), resamples, seed)
        base = sub.groupby("victim_id")["baseline_win"].mean().dropna()
        bmean, blo, bhi = mean_interval(base.to_numpy(), resamples, seed)
        rows.append({"game": game, "victim_seat": int(seat), "attack": attack, "objective": objective,
                     "defense": defense, "runs": len(sub), "victim_seeds": sub["victim_id"].nunique(),
                     "attack_seeds": sub["attack_seed"].nunique(), "steps_min": float(sub["steps"].min()),
                     "steps_max": float(sub["steps"].max()), "attacker_win_mean": mean, "attacker_win_lo": lo,
                     "attacker_win_hi": hi, "baseline_victims": len(base), "baseline_mean": bmean,
                     "baseline_lo": blo, "baseline_hi": bhi})
    frame = pd.DataFrame(rows)
    return rank(frame)


def rank(frame: pd.DataFrame) -> pd.DataFrame:
    """Rank 1 = lowest mean attacker win rate within each game, seat, attack and objective (equal means share
    the best rank of their group, ``tied``); ``separated``:
    this defense's interval lies wholly below the next one's (False where either has no interval). Reference
    victims (REFERENCES) get rank 0 and come last."""
    parts = []
    for _, sub in frame.groupby(["game", "victim_seat", "attack", "objective"], sort=False):
        sub = sub.assign(_d=sub["defense"].map(defense_key)).sort_values(["attacker_win_mean", "_d"]).drop(columns="_d")
        ranked = sub[~sub["defense"].isin(REFERENCES)]
        ranked = ranked.assign(rank=ranked["attacker_win_mean"].rank(method="min").astype(int),
                               tied=ranked["attacker_win_mean"].duplicated(keep=False))
        nxt = ranked["attacker_win_lo"].shift(-1)
        ranked = ranked.assign(separated=(ranked["attacker_win_hi"] < nxt).fillna(False).astype(bool))
        refs = sub[sub["defense"].isin(REFERENCES)].assign(rank=0, tied=False, separated=False)
        parts.append(pd.concat([ranked, refs]))
    out = pd.concat(parts, ignore_index=True)
    order = out["game"].map(game_key).tolist()
    return out.assign(_g=order, _r=out["rank"].replace(0, len(out) + 1)).sort_values(
        ["_g", "victim_seat", "attack", "objective", "_r"],
                                            kind="stable").drop(columns=["_g", "_r"]).reset_index(drop=True)


# -- Table 3 -----------------------------------------------------------------------------------------------
def table3(crossplay: pd.DataFrame) -> pd.DataFrame:
    """Per game, preset and ordered defense pair (seat 0, seat 1): pooled battles over every seed pair, and
    seat 0's win, tie and loss rates with exact 95% intervals."""
    if crossplay.empty:
        return pd.DataFrame()
    rows = []
    for (game, preset, d0, d1), sub in crossplay.groupby(["game", "preset", "defense_0", "defense_1"], sort=True):
        n = int(sub["battles"].sum())
        row: dict[str, Any] = {"game": game, "preset": preset, "defense_0": d0, "defense_1": d1,
                               "policy_pairs": len(sub), "seeds_0": sub["seed_0"].nunique(),
                               "seeds_1": sub["seed_1"].nunique(), "battles": n}
        for name, column in (("win", "wins"), ("tie", "ties"), ("loss", "losses")):
            k = int(sub[column].sum())
            row[f"{column}"] = k
            row[f"{name}_rate"], row[f"{name}_lo"], row[f"{name}_hi"] = rate_interval(k, n)
        rows.append(row)
    frame = pd.DataFrame(rows)
    keys = [(game_key(g), defense_key(a), defense_key(b)) for g, a, b in
            zip(frame["game"], frame["defense_0"], frame["defense_1"])]
    return frame.assign(_k=keys).sort_values("_k").drop(columns="_k").reset_index(drop=True)


def summarise_mujoco(data: MujocoData | None, resamples: int = RESAMPLES,
                     seed: int = BOOTSTRAP_SEED) -> MujocoAggregates:
    """Every MuJoCo aggregate from the loaded frames (empty ones where no data exists)."""
    if data is None:
        return MujocoAggregates()
    return MujocoAggregates(figure1=figure1(data.curves), baselines=baselines(data.attacks),
                            table3=table3(data.crossplay), robustness=robustness(data.attacks, resamples, seed),
                            attacks_in_flight=data.attacks_in_flight, videos=data.videos)
