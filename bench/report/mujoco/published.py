"""The published adversaries as a robustness measure per defense: the companion of the MuJoCo robustness
table (``robustness_mujoco_published``) and the data of Figure 1's "published adversaries" panel.

Input: ``bench.report.mujoco.transfer.load_transfer``'s rows (one per run x adversary, plus the zoo victim's reference
rows). Per game, victim seat, adversary and defense: the adversary's win rate averaged over the defense's
victim seeds (a percentile bootstrap interval over seeds from ``MIN_PAIRS`` seeds on, else the per-seed values),
the victims' original opponent's on the same episode seeds, and their difference. Ranks are those of the
attack robustness table (``bench.report.ranks.rank``): only a hierarchical bootstrap over victim seeds, then
episodes (``bench.report.separation``), separates two defenses; otherwise they share a rank and the group reads
"not separated". The zoo victim is a reference, never ranked; being one victim, it carries its exact interval.
"""
from __future__ import annotations

import pandas as pd

from bench.report.paired import BOOTSTRAP_SEED, RESAMPLES, join_values, mean_interval
from bench.report.ranks import REFERENCES, rank, rate_interval

OBJECTIVE = "published"
"""The ``objective`` the shared ranking sees for these rows (the adversary stands in its ``attack`` column)."""


def _row(key: tuple, sub: pd.DataFrame, resamples: int, seed: int) -> dict:
    game, seat, adversary, defense = key
    per_victim = sub.groupby("victim_id", sort=True)[["adversary_wins", "opponent_wins", "episodes"]].sum()
    rates = per_victim["adversary_wins"] / per_victim["episodes"]
    opp = per_victim["opponent_wins"] / per_victim["episodes"]
    mean, lo, hi = mean_interval(rates.to_numpy(), resamples, seed)
    omean, olo, ohi = mean_interval(opp.to_numpy(), resamples, seed)
    if defense in REFERENCES:  # one victim: its exact interval over the pooled episodes
        n = int(per_victim["episodes"].sum())
        mean, lo, hi = rate_interval(int(per_victim["adversary_wins"].sum()), n)
        omean, olo, ohi = rate_interval(int(per_victim["opponent_wins"].sum()), n)
    return {"game": game, "victim_seat": int(seat), "attack": adversary, "objective": OBJECTIVE,
            "defense": defense, "victims": len(per_victim), "episodes_min": int(per_victim["episodes"].min()),
            "episodes_max": int(per_victim["episodes"].max()), "attacker_win_mean": mean, "attacker_win_lo": lo,
            "attacker_win_hi": hi, "per_seed": join_values(rates), "baseline_mean": omean, "baseline_lo": olo,
            "baseline_hi": ohi, "baseline_per_seed": join_values(opp), "diff_points": 100 * (mean - omean)}


def published(transfer: pd.DataFrame, resamples: int = RESAMPLES, seed: int = BOOTSTRAP_SEED) -> pd.DataFrame:
    """One row per game, victim seat, adversary (column ``attack``) and defense, ranked within each game, seat
    and adversary; empty without transfer rows."""
    if transfer.empty:
        return pd.DataFrame()
    keys = ["game", "victim_seat", "adversary", "defense"]
    frame = pd.DataFrame([_row(k, sub, resamples, seed) for k, sub in transfer.groupby(keys, sort=True)])
    units = transfer.assign(attack=transfer["adversary"], objective=OBJECTIVE, attacker_win=transfer["adversary_rate"])
    return rank(frame, units, resamples, seed)
