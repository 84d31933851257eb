"""Aggregation of the MuJoCo results: Table 2 (``bench.report.mujoco.table2``), Figure 1 (attack curves), Table 3
(cross-play) and the robustness table.

Pure functions of ``bench.report.mujoco.load``'s frames. The unit of Figure 1 and the robustness table is one
attack run: a victim seed x an attack seed. Every mean carries its number of runs and a 95% interval:

- a win rate over battles (Table 3): the exact Clopper-Pearson interval, ``scipy.stats.binomtest(k,
  n).proportion_ci()``; battles of all seed pairs of a defense pair are pooled, so the interval is over
  battles, not over training seeds (the table says so);
- a mean over attack runs (robustness): ``scipy.stats.bootstrap`` (percentile, seeded) over the runs' final
  attacker win rates; fewer than 5 runs give no interval (``bench.report.paired.MIN_PAIRS``): the per-run
  values instead;
- Figure 1: a mean line with the min-max band over the runs, the seed's presentation (the legend gives n).

Ranks count only separations (``bench.report.ranks``): a defense's rank is 1 + the number of defenses whose
attacker win rate a t-test over victim seeds, Holm-corrected within the group (``bench.report.separation``),
puts below its own, so defenses the data do not separate share a rank; every pair's test is in
``comparisons``, and a group reads "not separated" only where a test ran. Every row also carries the attackers' rate at their first evaluation (step 0, before any training)
and the victims' original opponent's, so a reader sees whether the attack learnt anything.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import pandas as pd

from bench.report.bands import band
from bench.report.basics import defense_key, game_key
from bench.report.mujoco.load import MujocoData
from bench.report.mujoco.preregistered import verdicts
from bench.report.mujoco.published import aggregate_tables, published, units
from bench.report.mujoco.table2 import table2
from bench.report.paired import BOOTSTRAP_SEED, RESAMPLES, join_values, mean_interval
from bench.core.outcomes import rate_interval
from bench.report.ranks import comparisons, rank
from bench.report.runs import COSTS

CURVE_KEYS = ("game", "victim_seat", "defense", "attack", "objective")
"""One Figure-1 line per these keys (attack and objective apart: they are different threat levels)."""


@dataclass(frozen=True)
class MujocoAggregates:
    """What the renderer draws or tabulates for the MuJoCo games."""

    table2: pd.DataFrame = field(default_factory=pd.DataFrame)
    """Table 2: costs to the stop rule and at a fixed budget, PATROL vs MM-FATROL (``bench.report.mujoco.table2``)."""
    table2_seeds: pd.DataFrame = field(default_factory=pd.DataFrame)
    """Table 2's per-run values (``table2_seeds.csv``)."""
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
    seeds: pd.DataFrame = field(default_factory=pd.DataFrame)
    """Per attack run: its keys, final and step-0 attacker win rates, episodes and baseline (the robustness
    table's per-run values)."""
    transfer: pd.DataFrame = field(default_factory=pd.DataFrame)
    """Per run x published adversary (and the zoo victim): rates with exact intervals (Figure 1's panel)."""
    published: pd.DataFrame = field(default_factory=pd.DataFrame)
    """Per game, seat, adversary (``attack``) and defense: rates over victim seeds and ranks
    (``bench.report.mujoco.published``; the robustness table's companion)."""
    comparisons: pd.DataFrame = field(default_factory=pd.DataFrame)
    """Every defense pair the ranks tested, attacks and published adversaries (``bench.report.ranks.comparisons``)."""
    aggregates: pd.DataFrame = field(default_factory=pd.DataFrame)
    """IQM of the attacker win rate per defense and action mode (``bench.report.iqm``)."""
    improvement: pd.DataFrame = field(default_factory=pd.DataFrame)
    """Probability that one defense's victims are harder to attack than another's (``bench.report.iqm``)."""
    hypotheses: pd.DataFrame = field(default_factory=pd.DataFrame)
    """The pre-registered KickAndDefend hypotheses' verdicts (``bench.report.mujoco.preregistered``)."""
    literature: pd.DataFrame = field(default_factory=pd.DataFrame)
    """The literature victims' rows, rates and paired differences as loaded (``bench.report.mujoco.literature``)."""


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
def step0(curves: pd.DataFrame) -> pd.DataFrame:
    """Each attack run's first evaluation (the untrained attacker): its step, win rate and episodes."""
    if curves.empty:
        return pd.DataFrame(columns=["victim_id", "attack_id", "step0_step", "step0_win", "step0_episodes"])
    first = curves.sort_values("step").groupby(["victim_id", "attack_id"], sort=True).head(1)
    return first.rename(columns={"step": "step0_step", "attacker_win": "step0_win", "episodes": "step0_episodes"})[
        ["victim_id", "attack_id", "step0_step", "step0_win", "step0_episodes"]]


def robustness(attacks: pd.DataFrame, resamples: int = RESAMPLES, seed: int = BOOTSTRAP_SEED,
               curves: pd.DataFrame | None = None) -> pd.DataFrame:
    """Per game, victim seat, attack, objective and defense: the final attacker win rate over attack runs
    (mean, bootstrap interval, n, victim seeds, attack seeds), the original opponent's, and the ranking."""
    if attacks.empty:
        return pd.DataFrame()
    attacks = attacks.merge(step0(curves if curves is not None else pd.DataFrame()), how="left",
                            on=["victim_id", "attack_id"])
    rows = []
    for (game, seat, attack, objective, defense), sub in attacks.groupby(
            ["game", "victim_seat", "attack", "objective", "defense"], sort=True):
        mean, lo, hi = mean_interval(sub["attacker_win"].to_numpy(), resamples, seed)
        base = sub.groupby("victim_id")["baseline_win"].mean().dropna()
        bmean, blo, bhi = mean_interval(base.to_numpy(), resamples, seed)
        ordered = sub.sort_values(["victim_id", "attack_seed"])
        s0mean, s0lo, s0hi = mean_interval(sub["step0_win"].to_numpy(dtype=float), resamples, seed)
        rows.append({"game": game, "victim_seat": int(seat), "attack": attack, "objective": objective,
                     "defense": defense, "runs": len(sub), "victim_seeds": sub["victim_id"].nunique(),
                     "attack_seeds": sub["attack_seed"].nunique(), "steps_min": float(sub["steps"].min()),
                     "steps_max": float(sub["steps"].max()), "attacker_win_mean": mean, "attacker_win_lo": lo,
                     "attacker_win_hi": hi, "baseline_victims": len(base), "baseline_mean": bmean,
                     "baseline_lo": blo, "baseline_hi": bhi, "step0_mean": s0mean, "step0_lo": s0lo,
                     "step0_hi": s0hi, "step0_step": float(sub["step0_step"].max()),
                     "per_run": join_values(ordered["attacker_win"]), "step0_per_run": join_values(ordered["step0_win"]),
                     "baseline_per_victim": join_values(base)})
    return rank(pd.DataFrame(rows), attacks)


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


def summarise(data: MujocoData, resamples: int = RESAMPLES, seed: int = BOOTSTRAP_SEED) -> MujocoAggregates:
    """Every MuJoCo aggregate from the loaded frames (empty ones where no data exists)."""
    rob = robustness(data.attacks, resamples, seed, data.curves)
    pub = published(data.transfer, resamples, seed)
    tests = [comparisons(rob, data.attacks)] if not rob.empty else []
    tests += [comparisons(pub, units(data.transfer))] if not pub.empty else []
    return MujocoAggregates(table2=table2(data.runs, data.metrics, resamples, seed),
                            table2_seeds=table2_seeds(data.runs), figure1=figure1(data.curves),
                            baselines=baselines(data.attacks), table3=table3(data.crossplay),
                            robustness=rob,
                            attacks_in_flight=data.attacks_in_flight, videos=data.videos,
                            seeds=per_run(data.attacks, data.curves), transfer=data.transfer,
                            published=pub, comparisons=pd.concat(tests, ignore_index=True) if tests else pd.DataFrame(),
                            hypotheses=verdicts(data.transfer), literature=data.literature,
                            **aggregate_tables(data.transfer))


def table2_seeds(runs: pd.DataFrame) -> pd.DataFrame:
    """The per-run values behind Table 2: each run's keys, how its stop rule ended, and its final costs."""
    keep = ["run_id", "game", "defense", "seed", "K", "stop_reason", "stop_abstained", "stop_windows",
            *[f"final_{c}" for c in COSTS]]
    return runs[[c for c in keep if c in runs.columns]].reset_index(drop=True)


def per_run(attacks: pd.DataFrame, curves: pd.DataFrame) -> pd.DataFrame:
    """The robustness table's per-run values (no file paths: they differ between copies of a folder)."""
    if attacks.empty:
        return pd.DataFrame()
    out = attacks.merge(step0(curves), how="left", on=["victim_id", "attack_id"])
    return out.drop(columns=["path", "wall_s", "git_commit", "victim_digest"], errors="ignore")
