"""The Euclidean curves: distance to the reference point over iterations, and the attacks' achieved gap over
attack steps, as bands (``bench.report.bands``) over the main runs; and which runs are the main ones.

Pure functions of the loaded frames, like ``bench.report.euclidean.aggregate``.
"""
from __future__ import annotations

import pandas as pd

from bench.report.bands import BAND_COLUMNS, band

MAIN_K = 4
"""The pool size of the main runs (the seed's K = 4); other K are the Figure 2 sweep."""
SWEEP_DEFENSES = ("patrol", "mmfatrol")
"""The two methods Table 1 and Figure 2 compare; their runs exist at several K."""


def main_runs(runs: pd.DataFrame, main_k: int = MAIN_K) -> pd.DataFrame:
    """The runs of Table 1 and the robustness table: PATROL / MM-FATROL at ``main_k``, other defenses at any K
    (so the K sweep's extra runs never leak into the main comparison)."""
    return runs[~runs["defense"].isin(SWEEP_DEFENSES) | (runs["K"] == main_k)]


# -- curves ----------------------------------------------------------------------------------------------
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


