"""Rendering of the MuJoCo report's inference: the defense comparisons behind every rank
(``comparisons_mujoco``), the field's aggregates over games x victims (``aggregates_mujoco``, its table and
figure), and the pre-registered hypotheses' verdicts (``hypotheses_kick_and_defend``). Formats and draws ``bench.report.ranks.comparisons`` and ``bench.report.mujoco.published
.aggregate_tables``' rows; computes no statistic.
"""
from __future__ import annotations

import math
from typing import Any

import pandas as pd
from matplotlib.figure import Figure

from bench.report.fmt import DASH, Table, label, pct
from bench.report.files import new_figure
from bench.report.mujoco.preregistered import CORRECTION, EACH, MARGIN
from bench.report.paired import MIN_PAIRS, RESAMPLES
from bench.report.separation import ALPHA, IDENTICAL, METHOD, NOT_SEPARATED, NOT_TESTED, POWER, SEPARATED

COMPARISONS_STEM = "comparisons_mujoco"
AGGREGATES_STEM = "aggregates_mujoco"
HYPOTHESES_STEM = "hypotheses_kick_and_defend"
AGGREGATES_TITLE = ("Aggregates over games x victims: interquartile mean of the published adversaries' win rate, "
                    "and the probability of being harder to attack")


def _points(value: float) -> str:
    return DASH if math.isnan(value) else f"{100 * value:+.1f}"


def _interval(rec: dict[str, Any]) -> str:
    if math.isnan(rec["lo"]):
        return DASH
    return f"{_points(rec['diff'])} [{_points(rec['lo'])}, {_points(rec['hi'])}]"


def _p(value: float) -> str:
    return DASH if math.isnan(value) else f"{value:.3f}"


def _state(rec: dict[str, Any]) -> str:
    """The comparison's reading, with the direction where separated."""
    if rec["state"] != SEPARATED:
        return str(rec["state"])
    low, high = (rec["b"], rec["a"]) if rec["diff"] > 0 else (rec["a"], rec["b"])
    return f"separated: {label(low)} harder to attack than {label(high)}"


def comparisons_table(tests: pd.DataFrame) -> Table:
    """One line per defense pair of each group the ranks tested (attacks and published adversaries)."""
    lines = [{"Game": r["game"], "Victim seat": f"player_{r['victim_seat']}",
              "Attack": f"{r['attack']} ({r['objective']})", "Pair (a vs b)": f"{label(r['a'])} vs {label(r['b'])}",
              "n (a / b victim seeds)": f"{r['n_a']} / {r['n_b']}", "Test": r["test"],
              "a − b (points) [95% t interval]": (_interval(r) if not math.isnan(r["lo"])
                                                  else f"{_points(r['diff'])} (no test)"),
              "p (Holm)": _p(r["p_holm"]), "p (uncorrected)": _p(r["p"]),
              "Min. detectable (points)": DASH if math.isnan(r["mdd"]) else f"{100 * r['mdd']:.1f}",
              "Result": _state(r) + (f" ({r['note']})" if r["note"] else ""), "Family": r["family"]}
             for r in tests.to_dict("records")]
    notes = (f"Method: {METHOD}. The unit is one victim seed (its attack runs or its transfer episodes pooled "
             "into one rate); episodes are never resampled apart from their seed, whose rate already carries them.",
             f"p (Holm): Holm's step-down correction over the pairs of the family named in the last column; "
             f"separated where it is below {ALPHA}. The interval is the uncorrected 95% t interval of the difference.",
             f"Min. detectable: the difference a two-sided test at alpha {ALPHA} (uncorrected) finds with "
             f"{POWER:.0%} power at these seeds, from the measured between-seed SD (floored at the episodes' "
             "binomial noise) and the episodes per seed.",
             f"'{NOT_TESTED}': too few victim seeds on a side for a t-test; '{IDENTICAL}': the paired runs "
             f"exported byte-identical victims (SHA-256 of victims/*.safetensors, or the hash each victim's .json "
             "recorded when its weights were written), so there is nothing to test; "
             f"'{NOT_SEPARATED}': tested, corrected p at or above {ALPHA}. 'victims not committed': the weights "
             "and their recorded hash are absent, so identity could not be checked.")
    return Table(COMPARISONS_STEM, "Defense comparisons on the MuJoCo games: every tested pair behind the ranks",
                 pd.DataFrame(lines), tests, "Each pair of defenses per game, seat, attack (or published adversary "
                 "and action mode) and objective.", notes)


def _ci(point: float, lo: float, hi: float, n: int) -> str:
    if math.isnan(lo):
        return f"{pct(point)} (n = {n} < {MIN_PAIRS}, no interval)"
    return f"{pct(point)} [{pct(lo)}, {pct(hi)}]"


def aggregates_table(aggregates: pd.DataFrame, improvement: pd.DataFrame) -> Table:
    """IQM lines per action mode and defense, then the probability of improvement per pair."""
    lines = [{"Actions": r["action_mode"], "Line": f"IQM attacker win rate: {label(r['defense'])}",
              "Victim seeds x tasks": f"{r['victims']} x {r['tasks']}",
              "Estimate [95% stratified bootstrap]": _ci(r["iqm"], r["iqm_lo"], r["iqm_hi"], int(r["victims"]))}
             for r in aggregates.to_dict("records")]
    lines += [{"Actions": r["action_mode"], "Line": f"P({label(r['a'])} harder to attack than {label(r['b'])})",
               "Victim seeds x tasks": f"{r['victims_a']} / {r['victims_b']} x {r['tasks']}",
               "Estimate [95% stratified bootstrap]": _ci(r["p_harder"], r["p_lo"], r["p_hi"],
                                                          min(int(r["victims_a"]), int(r["victims_b"])))}
              for r in improvement.to_dict("records")]
    notes = ("Tasks: game x victim seat x published adversary; scores: the adversary's win rate against each "
             "victim seed (transfer_robustness). IQM: the mean of the middle 50% of all victim-seed x task scores "
             "(lower: harder to attack). P(a harder to attack than b): per task the probability that a random "
             "victim of a concedes a lower rate than one of b (ties count half), averaged over tasks; 50% is no "
             "difference.",
             f"Intervals: percentile, stratified bootstrap (each task's victim seeds redrawn independently), "
             f"{RESAMPLES} resamples, seeded; only from {MIN_PAIRS} victim seeds a defense. The estimators are "
             "rliable's (Agarwal et al. 2021), computed by bench.report.iqm: rliable itself does not import "
             "with this project's pandas.")
    data = pd.concat([aggregates.assign(kind="iqm"), improvement.assign(kind="probability_of_improvement")],
                     ignore_index=True)
    return Table(AGGREGATES_STEM, AGGREGATES_TITLE, pd.DataFrame(lines), data, "Reference victims (the zoo agent) "
                 "are no defense's output and are left out.", notes)


def aggregates_figure(aggregates: pd.DataFrame, improvement: pd.DataFrame) -> Figure:
    """Left: IQM per defense (a point, its interval where there is one), one colour per action mode; right:
    the probability of improvement per pair, with the 50% line."""
    fig, (left, right) = new_figure(2, cols=2, size=(5.2, 3.6))
    for j, (mode, sub) in enumerate(aggregates.groupby("action_mode", sort=True)):
        xs = [i + 0.15 * j for i in range(len(sub))]
        err = [(sub["iqm"] - sub["iqm_lo"]).fillna(0), (sub["iqm_hi"] - sub["iqm"]).fillna(0)]
        left.errorbar(xs, sub["iqm"], yerr=err, fmt="o", capsize=3, label=f"{mode} actions")
        left.set_xticks(range(len(sub)), [label(d) for d in sub["defense"]])
    left.set(title="IQM of the adversaries' win rate", ylabel="attacker win rate (lower: harder)", ylim=(-0.02, 1.02))
    left.legend(fontsize="x-small")
    if len(improvement):
        names = [f"{label(a)} vs {label(b)} ({m})" for a, b, m in
                 zip(improvement["a"], improvement["b"], improvement["action_mode"])]
        err = [(improvement["p_harder"] - improvement["p_lo"]).fillna(0),
               (improvement["p_hi"] - improvement["p_harder"]).fillna(0)]
        right.errorbar(improvement["p_harder"], range(len(names)), xerr=err, fmt="o", capsize=3)
        right.set_yticks(range(len(names)), names, fontsize="x-small")
        right.axvline(0.5, color="0.5", linestyle=":")
    right.set(title="P(a harder to attack than b)", xlabel="probability", xlim=(-0.02, 1.02))
    fig.suptitle("Aggregates over games x victims (no interval below "
                 f"{MIN_PAIRS} victim seeds a defense)", fontsize="small")
    return fig


def hypotheses_table(frame: pd.DataFrame) -> Table:
    """The pre-registered hypotheses' verdicts (``bench.report.mujoco.preregistered``) per action mode."""
    lines = [{"Actions": r["action_mode"], "Hypothesis": r["hypothesis"], "Claim": r["claim"], "Test": r["test"],
              "Seeds": r["seeds"], "Estimate (points)": _points(r["estimate"]),
              f"{100 * (1 - 2 * EACH):.1f}% interval (points)": (DASH if math.isnan(r["lo"]) else
                                                                 f"[{_points(r['lo'])}, {_points(r['hi'])}]"),
              "Verdict": r["verdict"]} for r in frame.to_dict("records")]
    notes = (f"Correction: {CORRECTION}; each bound is one-sided at that level, so the interval shown is the "
             f"{100 * (1 - 2 * EACH):.1f}% two-sided one. Estimate: the defense's mean adversary win rate over its "
             "victim seeds minus the zoo kicker's (H1, H2), or PATROL's minus MM-FATROL's paired by seed (H3).",
             "Verdicts: H1 supported where the lower bound is above 0, rejected where the upper is below 0; H2 "
             f"supported where the upper bound is below +{100 * MARGIN:.0f}, rejected where the lower is above it; "
             f"H3 supported where the interval lies inside ±{100 * MARGIN:.0f}, rejected where it lies wholly "
             "beyond; otherwise inconclusive.",
             "Seeds 0-2 are the ones whose figures suggested H1; a verdict from them alone is no test of it. The "
             "registered test is the run with 10 seeds a defense.")
    return Table(HYPOTHESES_STEM, "Pre-registered hypotheses on KickAndDefend (Gleave et al.'s adversary)",
                 pd.DataFrame(lines), frame, "Tested on the victim seeds present (results/kad_small/README.md "
                 "states the hypotheses).", notes)
