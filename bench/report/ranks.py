"""Exact rate intervals and ranks that count only separations, shared by the MuJoCo aggregation
(``bench.report.mujoco.aggregate``), the published adversaries' measure (``bench.report.mujoco.published``)
and the transfer table (``bench.report.mujoco.transfer``), so that each imports them from below and none
imports another.

A defense's rank is 1 + the number of defenses whose attacker win rate a hierarchical bootstrap over victim
seeds and episodes (``bench.report.separation``) puts below its own; reference victims (zoo agents, policy
files) are shown beside the defenses, never ranked.
"""
from __future__ import annotations

import math

import pandas as pd
from scipy import stats

from bench.report.basics import defense_key, game_key
from bench.report.paired import BOOTSTRAP_SEED, RESAMPLES
from bench.report.separation import pooled, separation

CONFIDENCE = 0.95
REFERENCES = ("zoo", "file")
"""Victims that are no defense's output (zoo agents, policy files): shown beside the defenses, never ranked."""


def rate_interval(k: int, n: int, confidence: float = CONFIDENCE) -> tuple[float, float, float]:
    """``k / n`` with its exact (Clopper-Pearson) interval; NaNs for ``n = 0``."""
    if n <= 0:
        return math.nan, math.nan, math.nan
    ci = stats.binomtest(int(k), int(n)).proportion_ci(confidence_level=confidence)
    return k / n, float(ci.low), float(ci.high)


GROUP = ["game", "victim_seat", "attack", "objective"]


def rank(frame: pd.DataFrame, attacks: pd.DataFrame, resamples: int = RESAMPLES,
         seed: int = BOOTSTRAP_SEED) -> pd.DataFrame:
    """Per game, seat, attack and objective: ``rank`` = 1 + the defenses separated below this one
    (``bench.report.separation``), ``below`` / ``above`` the defenses separated from it on either side, and
    ``separated_any`` whether the group has any separation. Reference victims (REFERENCES) get rank 0, last."""
    parts = []
    for key, sub in frame.groupby(GROUP, sort=False):
        mine = attacks[(attacks[GROUP] == pd.Series(key, index=GROUP)).all(axis=1)]
        ranked = sub[~sub["defense"].isin(REFERENCES)].copy()
        counts = {d: pooled(mine[mine["defense"] == d]) for d in ranked["defense"]}
        below: dict[str, list[str]] = {d: [] for d in counts}
        above: dict[str, list[str]] = {d: [] for d in counts}
        for a in counts:
            for b in counts:
                test = separation(*counts[a], *counts[b], resamples, seed) if a != b else None
                if test is not None and test.separated and test.diff > 0:  # b's rate is below a's
                    below[a].append(b)
                    above[b].append(a)
        ranked["rank"] = [1 + len(below[d]) for d in ranked["defense"]]
        ranked["below"] = [", ".join(sorted(below[d], key=defense_key)) for d in ranked["defense"]]
        ranked["above"] = [", ".join(sorted(above[d], key=defense_key)) for d in ranked["defense"]]
        ranked["separated_any"] = any(below.values())
        ranked = ranked.assign(_d=ranked["defense"].map(defense_key)).sort_values(
            ["rank", "attacker_win_mean", "_d"]).drop(columns="_d")
        refs = sub[sub["defense"].isin(REFERENCES)].assign(rank=0, below="", above="", separated_any=False)
        parts.append(pd.concat([ranked, refs]))
    out = pd.concat(parts, ignore_index=True)
    order = out["game"].map(game_key).tolist()
    return out.assign(_g=order, _r=out["rank"].replace(0, len(out) + 1)).sort_values(
        ["_g", "victim_seat", "attack", "objective", "_r"], kind="stable").drop(columns=["_g", "_r"]).reset_index(drop=True)
