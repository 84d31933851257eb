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

import math

import pandas as pd

from bench.report.basics import defense_key
from bench.report.iqm import improvement_interval, iqm_interval
from bench.report.paired import BOOTSTRAP_SEED, MIN_PAIRS, RESAMPLES, join_values, mean_interval
from bench.core.outcomes import rate_interval
from bench.report.ranks import REFERENCES, rank

def objective(mode: str) -> str:
    """The ``objective`` the shared ranking sees for these rows (the adversary stands in their ``attack``
    column): the action mode played, so the two modes are never pooled."""
    return f"published, {mode} actions"


def _row(key: tuple, sub: pd.DataFrame, resamples: int, seed: int) -> dict:
    game, seat, adversary, mode, defense = key
    per_victim = sub.groupby("victim_id", sort=True)[["adversary_wins", "opponent_wins", "episodes"]].sum()
    rates = per_victim["adversary_wins"] / per_victim["episodes"]
    opp = per_victim["opponent_wins"] / per_victim["episodes"]
    mean, lo, hi = mean_interval(rates.to_numpy(), resamples, seed)
    omean, olo, ohi = mean_interval(opp.to_numpy(), resamples, seed)
    if defense in REFERENCES:  # one victim: its exact interval over the pooled episodes
        n = int(per_victim["episodes"].sum())
        mean, lo, hi = rate_interval(int(per_victim["adversary_wins"].sum()), n)
        omean, olo, ohi = rate_interval(int(per_victim["opponent_wins"].sum()), n)
    return {"game": game, "victim_seat": int(seat), "attack": adversary, "objective": objective(mode),
            "defense": defense, "victims": len(per_victim), "episodes_min": int(per_victim["episodes"].min()),
            "episodes_max": int(per_victim["episodes"].max()), "attacker_win_mean": mean, "attacker_win_lo": lo,
            "attacker_win_hi": hi, "per_seed": join_values(rates), "baseline_mean": omean, "baseline_lo": olo,
            "baseline_hi": ohi, "baseline_per_seed": join_values(opp), "diff_points": 100 * (mean - omean)}


def published(transfer: pd.DataFrame, resamples: int = RESAMPLES, seed: int = BOOTSTRAP_SEED) -> pd.DataFrame:
    """One row per game, victim seat, adversary (column ``attack``) and defense, ranked within each game, seat
    and adversary; empty without transfer rows."""
    if transfer.empty:
        return pd.DataFrame()
    keys = ["game", "victim_seat", "adversary", "action_mode", "defense"]
    frame = pd.DataFrame([_row(k, sub, resamples, seed) for k, sub in transfer.groupby(keys, sort=True)])
    return rank(frame, units(transfer))


def units(transfer: pd.DataFrame) -> pd.DataFrame:
    """The transfer rows as the ranking's units: the adversary as ``attack``, the mode as ``objective``."""
    return transfer.assign(attack=transfer["adversary"], objective=transfer["action_mode"].map(objective),
                           attacker_win=transfer["adversary_rate"])


# -- aggregates over games x victims (rliable's estimators, ``bench.report.iqm``) ------------------------------
TASK = ["game", "victim_seat", "adversary"]


def _scores(transfer: pd.DataFrame) -> dict[tuple[str, str], pd.DataFrame]:
    """Per (action mode, defense): victim seeds x tasks (game, seat, adversary) of the adversary's win rate,
    only the seeds every task has. Reference victims are no defense's output and are left out."""
    ranked = transfer[~transfer["defense"].isin(REFERENCES)]
    out = {}
    for (mode, defense), sub in ranked.groupby(["action_mode", "defense"], sort=True):
        table = sub.pivot_table(index="victim_seed", columns=TASK, values="adversary_rate", aggfunc="mean")
        out[(str(mode), str(defense))] = table.dropna()
    return out


def _bounds(n: int, estimate: tuple[float, float, float]) -> tuple[float, float, float]:
    """No interval below ``MIN_PAIRS`` victim seeds: a bootstrap over fewer cannot stand for seed noise."""
    return estimate if n >= MIN_PAIRS else (estimate[0], math.nan, math.nan)


def aggregate_tables(transfer: pd.DataFrame, resamples: int = RESAMPLES, seed: int = BOOTSTRAP_SEED
                     ) -> dict[str, pd.DataFrame]:
    """``aggregates``: per action mode and defense the IQM of the attacker win rate over victim seeds x tasks;
    ``improvement``: per mode and defense pair, the probability that a's victims are harder to attack (a lower
    adversary win rate) than b's. Empty frames without transfer rows."""
    if transfer.empty:
        return {"aggregates": pd.DataFrame(), "improvement": pd.DataFrame()}
    scores = _scores(transfer)
    rows = [{"action_mode": m, "defense": d, "victims": len(s), "tasks": s.shape[1],
             **dict(zip(("iqm", "iqm_lo", "iqm_hi"), _bounds(len(s), iqm_interval(s.to_numpy(), resamples, seed))))}
            for (m, d), s in sorted(scores.items(), key=lambda kv: (kv[0][0], defense_key(kv[0][1]))) if len(s)]
    pairs = []
    for mode in sorted({m for m, _ in scores}):
        names = sorted((d for m, d in scores if m == mode and len(scores[(m, d)])), key=defense_key)
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                x, y = scores[(mode, a)], scores[(mode, b)]
                common = x.columns.intersection(y.columns)
                n = min(len(x), len(y))
                est = improvement_interval(-x[common].to_numpy(), -y[common].to_numpy(), resamples, seed)
                pairs.append({"action_mode": mode, "a": a, "b": b, "victims_a": len(x), "victims_b": len(y),
                              "tasks": len(common), **dict(zip(("p_harder", "p_lo", "p_hi"), _bounds(n, est)))})
    return {"aggregates": pd.DataFrame(rows), "improvement": pd.DataFrame(pairs)}
