"""Rendering of the published adversaries: the companion table of the MuJoCo robustness table
(``robustness_mujoco_published``), the short cell each robustness row carries beside its defense, Figure 1's
"published adversaries" panel, and the per-victim transfer table (``transfer_robustness``). Formats and draws
``bench.report.mujoco.published`` and ``bench.report.mujoco.transfer``'s rows; computes no statistic. The cell
formats of a rate, a rank and a defense's label live here (one way of writing each), and
``bench.report.mujoco.views`` and ``bench.report.mujoco.render`` import them from here.
"""
from __future__ import annotations

import math
from typing import Any

import pandas as pd
from matplotlib.axes import Axes

from bench.report.basics import defense_key
from bench.report.fmt import DASH, Table, pct, per_seed
from bench.report.fmt import label as defense_label
from bench.report.mujoco.aggregate import MujocoAggregates
from bench.report.mujoco.transfer import SAMPLED
from bench.report.paired import MIN_PAIRS, split_values
from bench.report.ranks import REFERENCES
from bench.report.separation import METHOD, NOT_SEPARATED, SEPARATED

TRANSFER_STEM = "transfer_robustness"
TRANSFER_TITLE = "Transfer robustness: published adversaries against each victim"
STEM = "robustness_mujoco_published"
TITLE = "Robustness on the MuJoCo games against the published adversaries (companion of robustness_mujoco)"
OFFSET = 0.16
"""Horizontal spacing of the adversaries (and the original opponent) around a defense's position."""


REFERENCE_LABELS = {"zoo": "Zoo agent (reference)", "file": "Policy file (reference)"}


def label(defense: str) -> str:
    return REFERENCE_LABELS.get(defense) or defense_label(defense)


def ci(point: float, lo: float, hi: float, n: int, values: list[float] | None = None) -> str:
    """``45.2% [40.1%, 50.3%] (n = 8)`` from MIN_PAIRS runs on; below that the per-run values, no interval."""
    if point is None or math.isnan(point):
        return DASH
    if math.isnan(lo) or n < MIN_PAIRS:
        return f"{pct(point)} ({per_seed(values)})" if values else f"{pct(point)} (n = {n}, no interval)"
    return f"{pct(point)} [{pct(lo)}, {pct(hi)}] (n = {n})"


def rank_cell(rec: dict[str, Any]) -> str:
    """``2 (above SP)``: only separations count; else the group's state (``not separated`` only where a test
    ran; ``not tested (n < 3)`` or ``identical victims: not tested`` where none did)."""
    if not rec["rank"]:
        return "not ranked (reference)"
    if rec["group_state"] != SEPARATED:
        return str(rec["group_state"])
    above = f" (above {', '.join(label(d) for d in rec['below'].split(', '))})" if rec["below"] else ""
    return f"{rec['rank']}{above}"


def mode_of(objective: str) -> str:
    """``published, sampled actions`` -> ``sampled`` (``bench.report.mujoco.published.objective``'s inverse)."""
    return objective.removeprefix("published, ").removesuffix(" actions")


def short(adversary: str) -> str:
    """``adv:guo2021:kick_and_defend`` -> ``guo2021``."""
    parts = adversary.split(":")
    return parts[1] if len(parts) > 2 else adversary


def _label(defense: str) -> str:
    return label(defense)


def rate_cell(rec: dict[str, Any], prefix: str) -> str:
    """A mean over victim seeds with its bootstrap interval (``MIN_PAIRS`` seeds on) or per-seed values; the
    zoo reference's exact interval over its episodes."""
    point, lo, hi = rec[f"{prefix}_mean"], rec[f"{prefix}_lo"], rec[f"{prefix}_hi"]
    if rec["defense"] in REFERENCES:
        return f"{pct(point)} [{pct(lo)}, {pct(hi)}] (exact, {rec['episodes_max']} episodes)"
    values = split_values(rec["per_seed" if prefix == "attacker_win" else "baseline_per_seed"])
    return ci(point, lo, hi, int(rec["victims"]), values)


def published_table(agg: MujocoAggregates) -> Table:
    """One line per game, victim seat, adversary and defense (the zoo victim last, as a reference)."""
    lines = []
    for r in agg.published.to_dict("records"):
        episodes = (f"{r['episodes_max']:,}" if r["episodes_min"] == r["episodes_max"]
                    else f"{r['episodes_min']:,}–{r['episodes_max']:,}")
        lines.append({"Game": r["game"], "Victim seat": f"player_{r['victim_seat']}", "Adversary": r["attack"],
                      "Actions": mode_of(r["objective"]), "Defense": _label(r["defense"]), "Victims (seeds)": r["victims"],
                      "Episodes per victim": episodes, "Adversary win rate": rate_cell(r, "attacker_win"),
                      "Original opponent": rate_cell(r, "baseline"),
                      "Difference (points)": f"{r['diff_points']:+.1f}", "Rank (1 = most robust)": rank_cell(r)})
    notes = ("Adversary win rate: a published adversary (Gleave et al. 2020, Guo et al. 2021, Wu et al. 2021; "
             "`bench adversaries transfer`) against each exported victim of the seat it attacks, mean over the "
             f"defense's victim seeds; from {MIN_PAIRS} seeds a 95% percentile bootstrap interval over seeds, below "
             "that the per-seed values. Original opponent: the victim's co-trained opponent on the same episode "
             "seeds. Zoo agent (reference): the zoo victim the adversary was trained against, against the adversary "
             "and the zoo agent of its seat, with its exact Clopper-Pearson 95% interval over episodes.",
             "Actions: the action mode the transfer played (sampled: actions drawn from each policy; mean: its "
             "mean action), from each run's evaluation mode; the two modes are never pooled.",
             f"Rank: 1 + the number of defenses separated below this one by a {METHOD}, per game, seat, adversary "
             f"and action mode; each pair's n, test, corrected p, interval and minimum detectable difference are in "
             f"comparisons_mujoco. '{NOT_SEPARATED}': pairs were tested and none is separated. Per-run rows: "
             "transfer_robustness.csv.")
    return Table(STEM, TITLE, pd.DataFrame(lines), agg.published, "The literature's own adversaries as a "
                 "yardstick, beside the suite's attacks of robustness_mujoco (which carries these rates in its "
                 "'Published adversaries' column).", notes)


def robustness_column(agg: MujocoAggregates, game: str, seat: int, defense: str) -> str:
    """``guo2021 83.5% (not separated); wu2021 ...``: the defense's rates against each adversary, for its
    robustness_mujoco row (ranks as the companion table's)."""
    pub = agg.published
    if pub.empty:
        return DASH
    mine = pub[(pub["game"] == game) & (pub["victim_seat"] == seat) & (pub["defense"] == defense)]
    cells = [f"{short(r['attack'])} ({mode_of(r['objective'])}) {pct(r['attacker_win_mean'])}"
             + ("" if r["defense"] in REFERENCES else f" ({rank_cell(r)})") for r in mine.to_dict("records")]
    return "; ".join(cells) if cells else DASH


def panels(transfer: pd.DataFrame, game: str) -> list[int]:
    """Victim seats of ``game`` with transfer rows: one "published adversaries" panel each."""
    if transfer.empty:
        return []
    return sorted({int(s) for s in transfer.loc[transfer["game"] == game, "victim_seat"]})


def has_draws(transfer: pd.DataFrame | None) -> bool:
    """Whether any transfer row drew (``load_transfer`` adds the non-loss columns only then)."""
    if transfer is None or "adversary_nonloss" not in transfer:
        return False
    return bool(transfer["adversary_nonloss"].notna().any())


def draw_panel(ax: Axes, transfer: pd.DataFrame, game: str, seat: int) -> None:
    """Per defense (zoo victim last): each adversary's win rate against each victim seed (a point with its
    exact 95% interval over episodes), and the victim's original opponent on the same seeds (grey). Where draws
    occurred (the Sumo games) each point gets a hollow twin just right of it: the non-loss rate (wins + ties),
    the criterion on which a Sumo adversary that plays for the timeout can beat the opponent. One action mode
    per panel (sampled where played, else the first): two modes at one position would read as more seeds."""
    sub = transfer[(transfer["game"] == game) & (transfer["victim_seat"] == seat)]
    modes = sorted(set(sub["action_mode"]))
    mode = SAMPLED if SAMPLED in modes else modes[0]
    sub = sub[sub["action_mode"] == mode]
    defenses = sorted(set(sub["defense"]) - set(REFERENCES), key=defense_key)
    defenses += sorted(set(sub["defense"]) & set(REFERENCES))
    adversaries = sorted(set(sub["adversary"]))
    series = [(a, "adversary", short(a), None) for a in adversaries] + [(None, "opponent", "original opponent", "0.45")]
    nonloss = has_draws(sub)
    for j, (adversary, prefix, name, color) in enumerate(series):
        rows = sub if adversary is None else sub[sub["adversary"] == adversary]
        if adversary is None:  # one opponent point per victim (its rows per adversary share the same seeds)
            rows = rows.drop_duplicates(["defense", "victim_id", "episodes", "seed"])
        centre = (j - (len(series) - 1) / 2) * OFFSET
        marker = "o" if adversary else "x"
        drawn = ax.errorbar(*_points(rows, defenses, f"{prefix}_rate", f"{prefix}_low", f"{prefix}_high", centre),
                            fmt=marker, markersize=3.5, capsize=1.5, linewidth=0.8, color=color, label=name)
        if nonloss:
            ax.errorbar(*_points(rows, defenses, f"{prefix}_nonloss", f"{prefix}_nonloss_low",
                                 f"{prefix}_nonloss_high", centre + OFFSET * 0.3),
                        fmt="o" if adversary else "s", markersize=3.5, capsize=1.5, linewidth=0.5,
                        color=drawn.lines[0].get_color(), markerfacecolor="none", label=f"{name} non-loss")
    ax.set_xticks(range(len(defenses)), [_label(d) for d in defenses], fontsize="x-small")
    ax.set_ylim(-0.02, 1.02)
    ylabel = "adversary win rate" + (" (hollow: non-loss)" if nonloss else "")
    ax.set(title=f"{game}, victim player_{seat}: published adversaries ({mode} actions)", ylabel=ylabel)
    ax.legend(fontsize="x-small", loc="upper left", bbox_to_anchor=(1.01, 1.0))  # outside: points fill the panel


def _points(rows: pd.DataFrame, defenses: list[str], rate: str, low: str, high: str, centre: float
            ) -> tuple[list[float], list[float], list[list[float]]]:
    """x, y and asymmetric error bars of one series: each defense's victims spread around its slot."""
    xs, ys, err = [], [], [[], []]
    for i, defense in enumerate(defenses):
        part = rows[rows["defense"] == defense].sort_values("victim_id")
        spread = [0.0] if len(part) < 2 else [(k / (len(part) - 1) - 0.5) * OFFSET * 0.6 for k in range(len(part))]
        for dx, r in zip(spread, part.to_dict("records")):
            xs.append(i + centre + dx)
            ys.append(r[rate])
            err[0].append(r[rate] - r[low])
            err[1].append(r[high] - r[rate])
    return xs, ys, err


# -- the transfer robustness table -------------------------------------------------------------------
def _pct(rate: float, low: float, high: float) -> str:
    return f"{100 * rate:.1f} [{100 * low:.1f}, {100 * high:.1f}]"


def transfer_tables(data: pd.DataFrame) -> list[Table]:
    """The transfer robustness table of ``bench.report.mujoco.transfer.load_transfer``'s rows (none without
    transfer files). It takes the loaded rows, not a folder, so ``bench report DIR --check`` recomputes it from
    DIR's runs."""
    if data.empty:
        return []
    data = data.sort_values(["game", "adversary", "action_mode", "defense", "victim_seed"],
                            key=lambda c: c.astype(str)).drop(columns="victim_digest")
    view = pd.DataFrame({
        "game": data["game"], "adversary": data["adversary"], "victim": data["defense"] + " " +
        data["victim_seed"].astype(str), "seat": data["victim_seat"], "actions": data["action_mode"],
        "episodes": data["episodes"],
        "adversary wins % [95% CI]": [_pct(*r) for r in zip(data["adversary_rate"], data["adversary_low"],
                                                             data["adversary_high"])],
        "original opponent wins % [95% CI]": [_pct(*r) for r in zip(data["opponent_rate"], data["opponent_low"],
                                                                     data["opponent_high"])],
        "difference (points)": [f"{d:+.1f}" for d in data["diff_points"]]})
    if "adversary_nonloss" in data:  # draws occurred: the non-loss criterion beside the wins
        for who, label in (("adversary", "adversary"), ("opponent", "original opponent")):
            view[f"{label} non-loss % [95% CI]"] = [_pct(*r) for r in zip(
                data[f"{who}_nonloss"], data[f"{who}_nonloss_low"], data[f"{who}_nonloss_high"])]
        view["non-loss difference (points)"] = [f"{d:+.1f}" for d in data["nonloss_diff_points"]]
    caption = ("Each published adversary against each run's exported victim of the seat it attacks, and the "
               "victim's original opponent (the run's other exported victim) on the same episode seeds; rows "
               "'zoo' are the zoo victim the adversary was trained against, against the adversary and the zoo "
               "agent of its seat. One row per victim seed and action mode (actions: sampled, drawn from each "
               "policy, or mean, its mean action; from each run's evaluation mode), exact Clopper-Pearson 95% "
               "intervals over episodes; no pooling over seeds or modes and no ranks.")
    if "adversary_nonloss" in data:
        caption += " Draws occurred, so the non-loss rates (wins + ties) and their difference are given too."
    return [Table(TRANSFER_STEM, TRANSFER_TITLE, view.reset_index(drop=True), data.reset_index(drop=True), caption)]
