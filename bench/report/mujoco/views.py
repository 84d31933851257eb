"""Table views of the MuJoCo results: Table 2 (costs), Table 3 (cross-play) and the robustness table, with the
published adversaries' companion and transfer tables (``bench.report.mujoco.published_render``).

Each view formats ``bench.report.mujoco.aggregate``'s numeric rows; it computes no statistic. Every format (md,
csv, tex, html) is written from the one ``Table`` each view returns.
"""
from __future__ import annotations

from typing import Any

import pandas as pd

from bench.report.basics import defense_key
from bench.report.fmt import COST_TITLES, DASH, SHOWN_COSTS, Table, interval_note, pct, pm, reduction_cell
from bench.report.mujoco.aggregate import MujocoAggregates
from bench.report.mujoco.literature_render import literature_tables
from bench.report.mujoco.published_render import (ci, label, published_table, rank_cell, robustness_column,
                                                  transfer_tables)
from bench.report.paired import MIN_PAIRS, RESAMPLES, split_values
from bench.report.mujoco.stats_render import aggregates_table, comparisons_table, hypotheses_table
from bench.report.separation import METHOD, NOT_SEPARATED


def _rate(rec: dict[str, Any], name: str) -> str:
    return f"{pct(rec[f'{name}_rate'])} [{pct(rec[f'{name}_lo'])}, {pct(rec[f'{name}_hi'])}]"


def table3_cell(rec: dict[str, Any]) -> str:
    """Seat 0's win / tie / loss rates with their exact intervals, and the battles they pool."""
    return (f"W {_rate(rec, 'win')} · T {_rate(rec, 'tie')} · L {_rate(rec, 'loss')} "
            f"({rec['battles']:,} battles, {rec['policy_pairs']} policy pairs)")


def table3_table(agg: MujocoAggregates) -> Table:
    """The cross-play matrix: a line per game, preset and seat-0 defense, a column per seat-1 defense."""
    t3 = agg.table3
    seconds = sorted(set(t3["defense_1"]), key=defense_key) if len(t3) else []
    lines = []
    for (game, preset, d0), sub in (t3.groupby(["game", "preset", "defense_0"], sort=False) if len(t3) else []):
        cells = {r["defense_1"]: table3_cell(r) for r in sub.to_dict("records")}
        lines.append({"Game": game, "Preset": preset, "Seat 0 (player_0) ↓ / seat 1 (player_1) →": label(d0),
                      **{label(d): cells.get(d, DASH) for d in seconds}})
    notes = ("Each cell: method i's seat-0 output policies (the line) against method j's seat-1 output policies "
             "(the column): seat 0's win (W), tie (T) and loss (L) rates. The battles of a defense pair are split "
             "evenly over all its seed pairs (victim run i x victim run j, both seats' exported outputs) and pooled.",
             "Brackets: exact 95% Clopper-Pearson intervals over battles (scipy.stats.binomtest(k, n).proportion_ci()); "
             "they treat the pooled battles as independent, so they do not include the variation between training "
             "seeds. The seed's Table 3 plays 1200 battles per pair (preset paper).")
    return Table("table3", "Table 3: cross-play of the defenses' output policies on the MuJoCo games",
                 pd.DataFrame(lines), t3, "Played by `bench eval` (battles through the learners' vectorised play).",
                 notes)


def robustness_table(agg: MujocoAggregates) -> Table:
    lines = []
    for r in agg.robustness.to_dict("records"):
        steps = (f"{r['steps_max']:,.0f}" if r["steps_min"] == r["steps_max"]
                 else f"{r['steps_min']:,.0f}–{r['steps_max']:,.0f}")
        lines.append({"Game": r["game"], "Victim seat": f"player_{r['victim_seat']}",
                      "Attack": f"{r['attack']} ({r['objective']})", "Defense": label(r["defense"]),
                      "Runs (victims x attack seeds)": f"{r['runs']} ({r['victim_seeds']} x {r['attack_seeds']})",
                      "Attack steps": steps,
                      "Attacker at step 0": ci(r["step0_mean"], r["step0_lo"], r["step0_hi"], int(r["runs"]),
                                                 split_values(r.get("step0_per_run"))),
                      "Final attacker win rate": ci(r["attacker_win_mean"], r["attacker_win_lo"], r["attacker_win_hi"],
                                                    int(r["runs"]), split_values(r.get("per_run"))),
                      "Original opponent": ci(r["baseline_mean"], r["baseline_lo"], r["baseline_hi"],
                                              int(r["baseline_victims"]), split_values(r.get("baseline_per_victim"))),
                      "Rank (1 = most robust)": rank_cell(r)})
        if not agg.published.empty:
            lines[-1]["Published adversaries (robustness_mujoco_published)"] = robustness_column(
                agg, r["game"], int(r["victim_seat"]), r["defense"])
    notes = ("Final attacker win rate: the attacker's win rate at its last evaluation, mean over attack runs "
             f"(victim seeds x attack seeds); from {MIN_PAIRS} runs a 95% percentile bootstrap interval over runs, "
             "below that the per-run values. Attacker at step 0: the same attackers' first evaluation, before any "
             "training. Original opponent: the victim's co-trained opponent (the other seat of its run; the zoo agent "
             "for a zoo victim) against the victim. An attack that ends near its step-0 rate and below the original "
             "opponent learnt nothing that a reader should call an attack.",
             f"Rank: 1 + the number of defenses separated below this one by a {METHOD} (per-seed rates: each "
             "victim seed's attack runs pooled). Defenses the data do not separate share a rank; "
             f"'{NOT_SEPARATED}': pairs were tested and none is separated. Each pair's n, test, corrected p, interval "
             "and minimum detectable difference: comparisons_mujoco. Per-run values: robustness_mujoco_seeds.csv.",
             *(("Published adversaries: each published adversary's win rate against this defense's victims (mean "
                "over victim seeds, per action mode) and its rank among the defenses by the same test; intervals, the "
                "original opponent and the zoo reference in robustness_mujoco_published.",)
               if not agg.published.empty else ()))
    in_flight = (f" {agg.attacks_in_flight} attack runs in flight were left out." if agg.attacks_in_flight else "")
    return Table("robustness_mujoco", "Robustness on the MuJoCo games: final attacker win rate per defense",
                 pd.DataFrame(lines), agg.robustness, "Black-box adversarial policies against each defense's "
                 f"exported victims (threat model of Gleave et al. 2020).{in_flight}", notes, agg.seeds)


def mujoco_tables(agg: MujocoAggregates) -> list[Table]:
    """The MuJoCo tables that have data, in the report's order (Table 2, Table 3, robustness, its companion,
    the defense comparisons behind both, the IQM aggregates, the pre-registered hypotheses, the per-victim
    transfer table, the literature defenses)."""
    out = [table2_table(agg)] if not agg.table2.empty else []
    if not agg.table3.empty:
        out.append(table3_table(agg))
    if not agg.robustness.empty:
        out.append(robustness_table(agg))
    if not agg.published.empty:
        out.append(published_table(agg))
    if not agg.comparisons.empty:
        out.append(comparisons_table(agg.comparisons))
    if not agg.aggregates.empty:
        out.append(aggregates_table(agg.aggregates, agg.improvement))
    if not agg.hypotheses.empty:
        out.append(hypotheses_table(agg.hypotheses))
    return out + transfer_tables(agg.transfer) + literature_tables(agg.literature)


# -- Table 2 -----------------------------------------------------------------------------------------------
def _table2_lines(rec: dict[str, Any], basis: str) -> list[dict[str, str]]:
    """PATROL, MM-FATROL, the measured reduction and the schedule's arithmetic, on one basis (``stop`` or
    ``budget``)."""
    budget = int(rec["budget_iterations"])
    censored_any = any(rec[f"{m}_stopped"] < rec["pairs"] for m in ("patrol", "mmfatrol"))
    name = (f"at {budget} iterations (costs at budget)" if basis == "budget" else "to the stop rule"
            + (" (≥: some runs reached their budget first)" if censored_any else ""))
    head = {"Game": rec["game"], "K": str(rec["K"]), "Basis": name}
    lines = []
    for m in ("patrol", "mmfatrol"):
        line = {**head, "Line": label(m), "Stopped by rule": f"{rec[f'{m}_stopped']}/{rec['pairs']}"}
        censored = basis == "stop" and rec[f"{m}_stopped"] < rec["pairs"]
        line.update({COST_TITLES[c]: ("≥ " if censored else "") + pm(rec[f"{m}_{basis}_{c}_mean"],
                                                                      rec[f"{m}_{basis}_{c}_std"]) for c in SHOWN_COSTS})
        lines.append(line)
    measured = {**head, "Line": "reduction, measured (paired)", "Stopped by rule": DASH, "Iterations": DASH}
    measured.update({COST_TITLES[c]: reduction_cell(rec, f"{basis}_{c}") if f"{basis}_{c}" in rec else DASH
                     for c in SHOWN_COSTS[1:]})
    arith = {**head, "Line": "schedule arithmetic (exact)", "Stopped by rule": DASH, "Iterations": DASH,
             "Policy updates": pct(rec[f"{basis}_updates_arithmetic"]),
             "Eval samples": pct(rec[f"{basis}_eval_samples_arithmetic"]), "Wall s": DASH}
    return lines + [measured, arith]


def _abstain_note(rec: dict[str, Any]) -> str:
    """How often the stop rule could not judge: its noise tolerance was above its resolution of the span."""
    return (f"{rec['game']}: the stop rule abstained in {int(rec['stop_abstained'])} of {int(rec['stop_windows'])} "
            "windows of PATROL's and MM-FATROL's runs, where its tolerance (stop_noise standard errors of the pool "
            "values) exceeded stop_resolution of the payoff span: a stop there could hide a drift of that size.")


def table2_table(agg: MujocoAggregates) -> Table:
    """Table 2: per MuJoCo game and K, the costs at the common budget (and to the stop rule where any run
    stopped by it), each measured reduction with the schedule's arithmetic beside it."""
    lines: list[dict[str, str]] = []
    stopped_nowhere = []
    for rec in agg.table2.to_dict("records"):
        lines += _table2_lines(rec, "budget")
        if rec["patrol_stopped"] + rec["mmfatrol_stopped"]:
            lines += _table2_lines(rec, "stop")
        else:
            stopped_nowhere.append(str(rec["game"]))
    notes = ["Costs at budget: cumulative costs after the largest number of iterations every paired run reached; "
             "mean ± std over seeds; eval samples are evaluation MuJoCo env steps (train samples: in the CSV); wall "
             "seconds cover training and payoff estimation only.",
             "Reduction, measured: 1 − mean(MM-FATROL) / mean(PATROL), paired by seed. Schedule arithmetic: what "
             "MM-FATROL's schedule saves by counting alone at the same iterations: policy updates, and evaluation "
             "samples as if every payoff cell cost the same env steps (K² cells at the start, then K per member "
             "trained, in both methods). Where measured and arithmetic agree, the figure is the schedule's "
             "arithmetic, not a measured speed-up.",
             interval_note(RESAMPLES),
             "Seed reports: " + (str(agg.table2["seed_reported"].iloc[0]) if len(agg.table2) else DASH)
             + " (the seed paper's Table 2, quoted, not computed)."]
    if stopped_nowhere:
        notes.append(f"No run stopped by the reference-free stop rule on {', '.join(stopped_nowhere)}: every run "
                     "reached its budget, so the 'to the stop rule' lines are left out there.")
    notes += [_abstain_note(rec) for rec in agg.table2.to_dict("records") if rec.get("stop_windows", 0) > 0]
    return Table("table2", "Table 2: cost of PATROL vs MM-FATROL on the MuJoCo games", pd.DataFrame(lines),
                 agg.table2, "No reference point exists on these games: costs are at a fixed budget and, where any "
                 "run stopped by the rule, to the stop rule.", tuple(notes), agg.table2_seeds)
